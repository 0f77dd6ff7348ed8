//! `frfsweep merge SHARD_DIR... --out DIR`: joins the directories of `frfsweep run --shard I/N`
//! into the run directory an unsharded run would have written, refusing shards of different
//! specs, batch sizes or shard counts, and missing or duplicated shards.

use crate::error::{Error, Result};
use crate::run::{self, store, RunSummary};
use crate::sweep::SweepFile;
use std::path::{Path, PathBuf};
use std::time::Instant;

fn manifest(dir: &Path) -> Result<serde_json::Value> {
    let p = dir.join("manifest.json");
    let text = std::fs::read_to_string(&p).map_err(|e| {
        Error::Other(format!(
            "{}: no shard manifest ({e}): is the shard finished?",
            dir.display()
        ))
    })?;
    serde_json::from_str(&text).map_err(|e| Error::Other(format!("{}: {e}", p.display())))
}

/// Joins `shards` into `out`.
pub fn merge(shards: &[PathBuf], out: &Path) -> Result<RunSummary> {
    let t0 = Instant::now();
    if shards.is_empty() {
        return Err(Error::Other("give the shard directories to merge".into()));
    }
    let mut first: Option<store::Progress> = None;
    let mut seen = Vec::new();
    let mut text = String::new();
    let mut name = String::new();
    for d in shards {
        let m = manifest(d)?;
        if m["status"] != "shard-complete" {
            return Err(Error::Other(format!(
                "{}: status is {}, not a finished shard",
                d.display(),
                m["status"]
            )));
        }
        let p = store::read_progress(d)?
            .ok_or_else(|| Error::Other(format!("{}: no progress.json", d.display())))?;
        if let Some(f) = &first {
            let why = if p.spec_hash != f.spec_hash {
                Some(format!("spec {} differs from {}", p.spec_hash, f.spec_hash))
            } else if p.batch_size != f.batch_size {
                Some(format!(
                    "batch size {} differs from {}",
                    p.batch_size, f.batch_size
                ))
            } else if p.shard.1 != f.shard.1 {
                Some(format!(
                    "it is one of {} shards, not {}",
                    p.shard.1, f.shard.1
                ))
            } else {
                None
            };
            if let Some(why) = why {
                return Err(Error::Other(format!(
                    "{}: cannot merge: {why}",
                    d.display()
                )));
            }
        } else {
            text = m["spec_text"].as_str().unwrap_or_default().to_string();
            name = m["spec_file"].as_str().unwrap_or("merged").to_string();
        }
        if seen.contains(&p.shard.0) {
            return Err(Error::Other(format!(
                "{}: shard {} given twice",
                d.display(),
                p.shard.0
            )));
        }
        for b in p.my_batches() {
            if !p.finished.contains(&b) || !store::batch_path(d, b).exists() {
                return Err(Error::Other(format!(
                    "{}: batch {b} is not finished",
                    d.display()
                )));
            }
        }
        seen.push(p.shard.0);
        first.get_or_insert(p);
    }
    let f = first.expect("at least one shard");
    let missing: Vec<usize> = (0..f.shard.1).filter(|i| !seen.contains(i)).collect();
    if !missing.is_empty() {
        return Err(Error::Other(format!(
            "shards {missing:?} of {} are missing",
            f.shard.1
        )));
    }
    let file = SweepFile::parse(&name, &text)?;
    if crate::run::writer::spec_hash(&file.source.text) != f.spec_hash {
        return Err(Error::Other(
            "the shards' spec text does not match their hash".into(),
        ));
    }
    crate::run::writer::prepare(out)?;
    std::fs::create_dir_all(out.join("batches")).map_err(|e| Error::io(out, e))?;
    for d in shards {
        for entry in std::fs::read_dir(d.join("batches")).map_err(|e| Error::io(d, e))? {
            let e = entry.map_err(|e| Error::io(d, e))?;
            let to = out.join("batches").join(e.file_name());
            std::fs::copy(e.path(), &to).map_err(|err| Error::io(&to, err))?;
        }
        for entry in std::fs::read_dir(d).map_err(|e| Error::io(d, e))? {
            let e = entry.map_err(|e| Error::io(d, e))?;
            let n = e.file_name().to_string_lossy().into_owned();
            if n.starts_with("history_") && n.ends_with(".csv") {
                let to = out.join(&n);
                std::fs::copy(e.path(), &to).map_err(|err| Error::io(&to, err))?;
            }
        }
    }
    let progress = store::Progress {
        shard: (0, 1),
        finished: (0..f.batches()).collect(),
        ..f
    };
    store::write_progress(out, &progress)?;
    let (_, freqs) = run::layout(&file)?;
    run::assemble(
        out,
        &file,
        &progress,
        &freqs,
        0.0,
        std::time::SystemTime::now(),
        t0,
    )
}
