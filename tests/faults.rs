//! Bakes that go wrong part way: killed at any moment, or out of disk space. Whatever was
//! written is whole, and nothing half-written or temporary is left.
// Test code: a panic is a failed test, so its helpers may unwrap (clippy.toml allows it
// in `#[test]` functions only).
#![allow(clippy::unwrap_used)]

mod common;

use std::path::Path;
use std::process::Command;
use std::time::{Duration, Instant};

/// The names in `dir`, hidden ones included, sorted.
fn names(dir: &Path) -> Vec<String> {
    let mut names: Vec<String> =
        std::fs::read_dir(dir).unwrap().map(|e| e.unwrap().file_name().to_string_lossy().into_owned()).collect();
    names.sort();
    names
}

/// `patina bake wood.ron --channel all` to `out` (its extension picks PNG or EXR).
fn bake(out: &Path) -> Command {
    let mut command = Command::new(env!("CARGO_BIN_EXE_patina"));
    command.current_dir(env!("CARGO_MANIFEST_DIR"));
    command.args(["bake", "graphs/wood.ron", "--channel", "all", "--size", "384", "-o"]).arg(out);
    command.stdout(std::process::Stdio::null()).stderr(std::process::Stdio::null());
    command
}

/// Kills the bake to `name` at eight moments of its run: every file left is the whole
/// file a finished bake writes, and no temporary is left.
fn killed_bakes_leave_whole_files_only(name: &str) {
    let dir = common::scratch("faults", name);
    let whole = dir.join("whole");
    std::fs::create_dir_all(&whole).unwrap();
    let start = Instant::now();
    assert!(bake(&whole.join(name)).status().unwrap().success());
    let full = start.elapsed();
    assert_eq!(names(&whole).len(), 7, "every channel: {:?}", names(&whole));
    let mut seen = Vec::new();
    for k in 1..=8u32 {
        let killed = dir.join(format!("killed{k}"));
        std::fs::create_dir_all(&killed).unwrap();
        let mut child = bake(&killed.join(name)).spawn().unwrap();
        std::thread::sleep(full * k / 9);
        let _ = child.kill();
        child.wait().unwrap();
        let left = names(&killed);
        for file in &left {
            let ours = std::fs::read(killed.join(file)).unwrap();
            let finished =
                std::fs::read(whole.join(file)).unwrap_or_else(|_| panic!("{file}: not a file a bake writes"));
            assert!(ours == finished, "{file}, killed at {k}/9 of the bake: not the whole file");
        }
        seen.push(left.len());
    }
    // The kills fell before, during and after the files were written.
    assert!(seen.iter().any(|&n| n < 7), "no kill came before the last file: {seen:?} ({full:?})");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_killed_png_bake_leaves_whole_files_only() {
    killed_bakes_leave_whole_files_only("wood.png");
}

#[test]
fn a_killed_exr_bake_leaves_whole_files_only() {
    killed_bakes_leave_whole_files_only("wood.exr");
}

#[test]
fn a_full_disk_is_an_error_naming_the_file_and_leaves_no_part() {
    // A 24 KiB file system of its own, in a mount namespace (`unshare`): root in CI, or
    // any user where unprivileged namespaces are allowed.
    if !Command::new("unshare").args(["-rm", "true"]).status().is_ok_and(|s| s.success()) {
        eprintln!("skipped: this machine allows no mount namespace (`unshare -rm`)");
        return;
    }
    let dir = common::scratch("faults", "full");
    let (full, whole) = (dir.join("full"), dir.join("whole"));
    std::fs::create_dir_all(&full).unwrap();
    std::fs::create_dir_all(&whole).unwrap();
    assert!(bake(&whole.join("wood.png")).status().unwrap().success());
    let patina = env!("CARGO_BIN_EXE_patina");
    // Inside the namespace: the bake, its exit, then each file left against the whole bake's.
    let script = format!(
        "mount -t tmpfs -o size=24k tmpfs '{f}' && '{patina}' bake graphs/wood.ron --channel all --size 384 \
         -o '{f}/wood.png'; echo \"exit $?\"; cd '{f}' && for n in $(ls -A); do \
         if cmp -s \"$n\" '{w}'/\"$n\"; then echo \"whole $n\"; else echo \"part $n\"; fi; done",
        f = full.display(),
        w = whole.display()
    );
    let start = Instant::now();
    let o = Command::new("unshare").args(["-rm", "sh", "-c", &script]).current_dir(env!("CARGO_MANIFEST_DIR")).output();
    let o = o.unwrap();
    assert!(start.elapsed() < Duration::from_secs(120));
    let (stdout, stderr) = (String::from_utf8_lossy(&o.stdout), String::from_utf8_lossy(&o.stderr));
    assert!(stdout.contains("exit 1"), "stdout: {stdout}\nstderr: {stderr}");
    assert!(stderr.contains("cannot write") && stderr.contains("No space left on device"), "{stderr}");
    assert!(!stderr.contains("panicked"), "{stderr}");
    // The files that fitted are whole; nothing of the one that did not, and no temporary.
    let left: Vec<&str> = stdout.lines().filter(|l| !l.starts_with("exit")).collect();
    assert!(left.len() < 7, "the disk did not fill: {left:?}");
    assert!(left.iter().all(|l| l.starts_with("whole wood_")), "{left:?}");
    std::fs::remove_dir_all(&dir).unwrap();
}
