//! `patina manifest merge`: the `--json` manifests of a batch's shares (`--shard K/N`) joined
//! into one, its jobs in order, once the manifests are checked to be shares of one batch
//! with every job in exactly one of them.

use anyhow::{bail, Context, Result};
use serde_json::{Map, Value};
use std::io::Write;
use std::path::{Path, PathBuf};

/// What `patina manifest` does.
#[derive(clap::Subcommand)]
pub enum Command {
    /// Join the `--json` manifests of a batch's shares (`patina bake|export --shard K/N
    /// --json`) into one on stdout, the jobs in the batch's order; refused when a job is
    /// in two of them or in none (a share missing), or when they are not of one batch.
    Merge {
        /// The manifests, in any order.
        #[arg(required = true)]
        manifests: Vec<PathBuf>,
    },
}

/// Runs `command`.
pub fn exec(command: Command) -> Result<()> {
    match command {
        Command::Merge { manifests } => {
            let merged = merge(&manifests)?;
            outln!("{merged}");
            Ok(())
        }
    }
}

/// One manifest, read: its version, job count, list key (`bakes` or `exports`) and entries.
struct Share {
    path: PathBuf,
    patina: Value,
    jobs: u64,
    key: &'static str,
    entries: Vec<Value>,
}

fn read(path: &Path) -> Result<Share> {
    let bytes = std::fs::read(path).with_context(|| format!("cannot read {}", path.display()))?;
    let mut top: Map<String, Value> = serde_json::from_slice(&bytes)
        .with_context(|| format!("{}: not a Patina manifest (JSON object)", path.display()))?;
    let at = |what: &str| format!("{}: {what}", path.display());
    let jobs = top.get("jobs").and_then(Value::as_u64).with_context(|| {
        at("no `jobs` count: write it with `patina bake --json` or `patina export --json` (this version or later)")
    })?;
    let key = ["bakes", "exports"]
        .into_iter()
        .find(|k| top.contains_key(*k))
        .with_context(|| at("no `bakes` or `exports`"))?;
    let Some(Value::Array(entries)) = top.remove(key) else { bail!(at(&format!("`{key}` is not a list"))) };
    let patina = top.remove("patina").unwrap_or(Value::Null);
    Ok(Share { path: path.to_path_buf(), patina, jobs, key, entries })
}

/// The merged manifest of `paths`.
pub fn merge(paths: &[PathBuf]) -> Result<String> {
    let shares = paths.iter().map(|p| read(p)).collect::<Result<Vec<_>>>()?;
    let first = &shares[0];
    let mut by_job: Vec<Option<(Value, &Path)>> = vec![None; first.jobs as usize];
    for share in &shares {
        if share.jobs != first.jobs || share.key != first.key {
            bail!(
                "{} and {} are not shares of one batch: {} {} against {} {}",
                first.path.display(),
                share.path.display(),
                first.jobs,
                first.key,
                share.jobs,
                share.key
            );
        }
        for entry in &share.entries {
            let job = entry.get("job").and_then(Value::as_u64).filter(|&j| j >= 1 && j <= share.jobs);
            let job = job.with_context(|| {
                format!("{}: an entry without a job number in 1..={}", share.path.display(), share.jobs)
            })?;
            let slot = &mut by_job[job as usize - 1];
            if let Some((_, other)) = slot {
                bail!("job {job} is in both {} and {}: the shares overlap", other.display(), share.path.display());
            }
            *slot = Some((entry.clone(), &share.path));
        }
    }
    let missing: Vec<String> =
        (1..=first.jobs).filter(|&j| by_job[j as usize - 1].is_none()).map(|j| j.to_string()).collect();
    if !missing.is_empty() {
        let shown = missing.iter().take(20).cloned().collect::<Vec<_>>().join(", ");
        let more = if missing.len() > 20 { format!(" and {} more", missing.len() - 20) } else { String::new() };
        bail!("jobs in no manifest (a share missing or failed?): {shown}{more} ({} of {})", missing.len(), first.jobs);
    }
    let mut top = Map::new();
    top.insert("patina".into(), first.patina.clone());
    top.insert("jobs".into(), Value::from(first.jobs));
    top.insert("shard".into(), Value::Null);
    top.insert(first.key.into(), Value::Array(by_job.into_iter().flatten().map(|(e, _)| e).collect()));
    Ok(Value::Object(top).to_string())
}
