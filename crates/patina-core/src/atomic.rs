//! Files that appear whole or not at all: what bakes, exports and saves write through.
//!
//! An [`AtomicFile`] is written with no name (Linux's `O_TMPFILE`) and given its name only
//! when it is complete ([`AtomicFile::commit`]), so a process killed while writing, or a
//! write that fails (a full disk), leaves nothing behind. Where the system or the file
//! system cannot make unnamed files, it is a hidden temporary beside the target, removed
//! when the write fails, renamed over the target when it succeeds.

use std::fs::File;
use std::io::{self, Write};
use std::path::{Path, PathBuf};

/// A file being written, named `path` once committed.
pub struct AtomicFile {
    file: File,
    path: PathBuf,
    /// The hidden temporary's name, when the file has one (not unnamed).
    temp: Option<PathBuf>,
}

impl AtomicFile {
    /// Starts writing the file that will be `path`; its folder must exist.
    pub fn create(path: &Path) -> io::Result<AtomicFile> {
        let dir = folder(path);
        #[cfg(target_os = "linux")]
        if let Ok(file) = unnamed_in(dir) {
            return Ok(AtomicFile { file, path: path.to_path_buf(), temp: None });
        }
        let temp = temporary_name(path);
        let file = File::create(&temp)?;
        Ok(AtomicFile { file, path: path.to_path_buf(), temp: Some(temp) })
    }

    /// The file to write to (and seek in).
    pub fn file(&mut self) -> &mut File {
        &mut self.file
    }

    /// Names the finished file `path`, replacing what was there.
    pub fn commit(mut self) -> io::Result<()> {
        self.file.flush()?;
        let Some(temp) = self.temp.take() else { return self.name_unnamed() };
        std::fs::rename(&temp, &self.path).inspect_err(|_| {
            let _ = std::fs::remove_file(&temp);
        })
    }

    /// Links the unnamed file in as `path`: straight to it when nothing is there, else to
    /// a hidden temporary renamed over it.
    #[cfg(target_os = "linux")]
    fn name_unnamed(&mut self) -> io::Result<()> {
        use std::os::fd::AsRawFd;
        let source = format!("/proc/self/fd/{}", self.file.as_raw_fd());
        match link(&source, &self.path) {
            Err(e) if e.kind() == io::ErrorKind::AlreadyExists => {
                let temp = temporary_name(&self.path);
                let _ = std::fs::remove_file(&temp);
                link(&source, &temp)?;
                std::fs::rename(&temp, &self.path).inspect_err(|_| {
                    let _ = std::fs::remove_file(&temp);
                })
            }
            other => other,
        }
    }

    #[cfg(not(target_os = "linux"))]
    fn name_unnamed(&mut self) -> io::Result<()> {
        unreachable!("unnamed files are made on Linux only")
    }
}

impl Drop for AtomicFile {
    /// An uncommitted file is removed (an unnamed one vanishes with its descriptor).
    fn drop(&mut self) {
        if let Some(temp) = &self.temp {
            let _ = std::fs::remove_file(temp);
        }
    }
}

/// Writes `bytes` as the file `path`, whole or not at all.
pub fn write(path: &Path, bytes: &[u8]) -> io::Result<()> {
    write_pieces(path, &[bytes])
}

/// [`write`] of `pieces` one after the other.
pub fn write_pieces(path: &Path, pieces: &[impl AsRef<[u8]>]) -> io::Result<()> {
    let mut file = AtomicFile::create(path)?;
    for piece in pieces {
        file.file().write_all(piece.as_ref())?;
    }
    file.commit()
}

/// The folder `path` goes in.
fn folder(path: &Path) -> &Path {
    path.parent().filter(|p| !p.as_os_str().is_empty()).unwrap_or(Path::new("."))
}

/// A hidden name beside `path`, this process's own.
fn temporary_name(path: &Path) -> PathBuf {
    let name = path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
    folder(path).join(format!(".{name}.tmp-{}", std::process::id()))
}

/// An unnamed file in `dir`, readable by everyone once named (as `File::create` makes).
#[cfg(target_os = "linux")]
fn unnamed_in(dir: &Path) -> io::Result<File> {
    use std::os::unix::fs::OpenOptionsExt;
    std::fs::OpenOptions::new().read(true).write(true).mode(0o666).custom_flags(libc::O_TMPFILE).open(dir)
}

/// `linkat(source, target)` following `source`'s link (how an `O_TMPFILE` file is named).
#[cfg(target_os = "linux")]
fn link(source: &str, target: &Path) -> io::Result<()> {
    use std::ffi::CString;
    use std::os::unix::ffi::OsStrExt;
    let invalid = |_| io::Error::from(io::ErrorKind::InvalidInput);
    let (from, to) =
        (CString::new(source).map_err(invalid)?, CString::new(target.as_os_str().as_bytes()).map_err(invalid)?);
    // SAFETY: both are valid NUL-terminated paths; `linkat` only reads them.
    let done =
        unsafe { libc::linkat(libc::AT_FDCWD, from.as_ptr(), libc::AT_FDCWD, to.as_ptr(), libc::AT_SYMLINK_FOLLOW) };
    if done == 0 {
        Ok(())
    } else {
        Err(io::Error::last_os_error())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scratch(name: &str) -> PathBuf {
        let dir = std::env::temp_dir().join(format!("patina-atomic-{}-{name}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        dir
    }

    fn names(dir: &Path) -> Vec<String> {
        let mut names: Vec<String> =
            std::fs::read_dir(dir).unwrap().map(|e| e.unwrap().file_name().to_string_lossy().into_owned()).collect();
        names.sort();
        names
    }

    #[test]
    fn a_file_appears_whole_and_replaces_the_old_one() {
        let dir = scratch("whole");
        let path = dir.join("a.png");
        let mut file = AtomicFile::create(&path).unwrap();
        file.file().write_all(b"first").unwrap();
        assert!(names(&dir).is_empty(), "nothing is named before the commit");
        file.commit().unwrap();
        write(&path, b"second").unwrap();
        assert_eq!(std::fs::read(&path).unwrap(), b"second");
        assert_eq!(names(&dir), ["a.png"], "no temporary is left");
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn an_unfinished_file_leaves_nothing() {
        let dir = scratch("unfinished");
        let mut file = AtomicFile::create(&dir.join("b.exr")).unwrap();
        file.file().write_all(b"half").unwrap();
        drop(file);
        assert!(names(&dir).is_empty());
        assert!(AtomicFile::create(&dir.join("missing/c.png")).is_err(), "a missing folder is an error");
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
