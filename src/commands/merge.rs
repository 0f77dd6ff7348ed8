//! `frfsweep merge SHARD_DIR... --out DIR`: joins the directories of `frfsweep run --shard I/N`
//! into the run directory an unsharded run would have written.
//!
//! Everything is checked before anything is written: the output is none of the shards and
//! inside none of them; every shard is finished, of one spec, batch size and shard count, and
//! given once; their batches were computed on engines that mix ([`rundir::check_engines`]); and
//! every batch file passes verification (size, CRC-32, C order, shape). The shards are only
//! read (under a shared lock when they have a lock file), the output is locked exclusively.

use crate::error::{Error, Result};
use crate::run::{self, rundir, store, RunSummary};
use crate::sweep::SweepFile;
use std::path::{Component, Path, PathBuf};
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

/// `p` made absolute and free of `.`, `..` and symbolic links, also where its tail does not
/// exist yet (the part that exists is canonicalized, the rest appended lexically).
fn resolve(p: &Path) -> Result<PathBuf> {
    let abs = if p.is_absolute() {
        p.to_path_buf()
    } else {
        std::env::current_dir()
            .map_err(|e| Error::io(p, e))?
            .join(p)
    };
    let mut existing = abs.clone();
    let mut rest: Vec<std::ffi::OsString> = vec![];
    loop {
        if let Ok(c) = existing.canonicalize() {
            let mut out = c;
            for r in rest.iter().rev() {
                match Path::new(r).components().next() {
                    Some(Component::ParentDir) => {
                        out.pop();
                    }
                    Some(Component::CurDir) | None => {}
                    _ => out.push(r),
                }
            }
            return Ok(out);
        }
        match (existing.file_name(), existing.parent()) {
            (Some(n), Some(parent)) => {
                rest.push(n.to_os_string());
                existing = parent.to_path_buf();
            }
            _ => {
                // `..` or the root: keep it for the lexical pass
                let last = existing.components().next_back();
                match (last, existing.parent()) {
                    (Some(c), Some(parent)) => {
                        rest.push(c.as_os_str().to_os_string());
                        existing = parent.to_path_buf();
                    }
                    _ => return Ok(abs),
                }
            }
        }
    }
}

/// Joins `shards` into `out`; `overwrite` replaces an earlier run there (the files frfsweep
/// wrote only, [`rundir::claim`]).
pub fn merge(shards: &[PathBuf], out: &Path, overwrite: bool) -> Result<RunSummary> {
    let t0 = Instant::now();
    if shards.is_empty() {
        return Err(Error::Other("give the shard directories to merge".into()));
    }
    check_outside_shards(shards, out)?;
    let mut locks = vec![];
    let mut first: Option<(PathBuf, store::Progress)> = None;
    let mut all: Vec<(PathBuf, store::Progress)> = vec![];
    let mut text = String::new();
    let mut name = String::new();
    for d in shards {
        locks.push(rundir::lock_shared(d)?);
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
        if let Some((fd, f)) = &first {
            check_compatible(d, &p, fd, f)?;
        } else {
            text = m["spec_text"].as_str().unwrap_or_default().to_string();
            name = m["spec_file"].as_str().unwrap_or("merged").to_string();
        }
        if all.iter().any(|(_, q)| q.shard.0 == p.shard.0) {
            return Err(Error::Other(format!(
                "{}: shard {} given twice",
                d.display(),
                p.shard.0
            )));
        }
        let want = store::shard_range(p.variants, p.shard);
        if p.range != (want.start, want.end) || !p.complete() {
            return Err(Error::Other(format!(
                "{}: shard {}/{} does not hold variants {}..{} in finished batches",
                d.display(),
                p.shard.0,
                p.shard.1,
                want.start,
                want.end
            )));
        }
        if first.is_none() {
            first = Some((d.clone(), p.clone()));
        }
        all.push((d.clone(), p));
    }
    let (_, f) = first.expect("at least one shard");
    let missing: Vec<usize> = (0..f.shard.1)
        .filter(|i| !all.iter().any(|(_, p)| p.shard.0 == *i))
        .collect();
    if !missing.is_empty() {
        return Err(Error::Other(format!(
            "shards {missing:?} of {} are missing",
            f.shard.1
        )));
    }
    let base = std::path::Path::new(&name)
        .parent()
        .unwrap_or(std::path::Path::new(""));
    let file = SweepFile::parse_in(&name, &text, base)?;
    if file.spec_hash() != f.spec_hash {
        return Err(Error::Other(
            "the shards' spec text does not match their hash".into(),
        ));
    }
    let (_, freqs) = run::layout(&file)?;
    verify_batches(&all, &freqs)?;
    let _lock = rundir::lock(out)?;
    rundir::claim(out, overwrite, true)?;
    std::fs::create_dir_all(out.join("batches")).map_err(|e| Error::io(out, e))?;
    let finished = copy_shards(&all, out)?;
    let mut progress = store::Progress::new(
        f.spec_hash.clone(),
        f.variants,
        f.batch_size,
        (0, 1),
        f.layout,
    );
    progress.finished = finished;
    store::write_progress(out, &progress)?;
    drop(locks);
    run::assemble(
        out,
        &file,
        &progress,
        &freqs,
        run::Invocation::default(),
        std::time::SystemTime::now(),
        t0,
    )
}

/// The output must not be a shard nor lie inside one: writing it would destroy the shard.
fn check_outside_shards(shards: &[PathBuf], out: &Path) -> Result<()> {
    let out_abs = resolve(out)?;
    for d in shards {
        let d_abs = resolve(d)?;
        if out_abs.starts_with(&d_abs) {
            return Err(Error::Other(format!(
                "--out {} is {} shard {}: merge into a directory outside every shard",
                out.display(),
                if out_abs == d_abs {
                    "the"
                } else {
                    "inside the"
                },
                d.display()
            )));
        }
    }
    Ok(())
}

/// Shard `d` (its progress `p`) can join the first shard `fd` (its progress `f`): the same
/// spec, batch size, shard count, layout, and engine family and precision.
fn check_compatible(d: &Path, p: &store::Progress, fd: &Path, f: &store::Progress) -> Result<()> {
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
    } else if p.layout != f.layout || p.variants != f.variants {
        Some("its batch layout differs".into())
    } else {
        None
    };
    if let Some(why) = why {
        return Err(Error::Other(format!(
            "{}: cannot merge: {why}",
            d.display()
        )));
    }
    if let (Some(a), Some(b)) = (f.finished.first(), p.finished.first()) {
        rundir::check_engines(
            &format!(
                "cannot merge {} (computed on {}) with {}",
                d.display(),
                b.engine,
                fd.display()
            ),
            (&a.engine, &a.precision),
            (&b.engine, &b.precision),
            "rerun the shard",
        )?;
    }
    Ok(())
}

/// Every batch of every shard against the first batch's engine (shards of one engine may still
/// hold batches of another after a GPU fallback), and every batch file verified (size, CRC-32,
/// shape).
fn verify_batches(all: &[(PathBuf, store::Progress)], freqs: &[f64]) -> Result<()> {
    let reference = all
        .iter()
        .flat_map(|(_, p)| p.finished.first())
        .next()
        .cloned();
    for (d, p) in all {
        for b in &p.finished {
            if let Some(r) = &reference {
                rundir::check_engines(
                    &format!(
                        "cannot merge {}: variants {}..{} were computed on {}",
                        d.display(),
                        b.start,
                        b.end,
                        b.engine
                    ),
                    (&r.engine, &r.precision),
                    (&b.engine, &b.precision),
                    "rerun the shard",
                )?;
            }
            store::read_batch(d, b, &p.layout, freqs)?;
        }
    }
    Ok(())
}

/// Copies every shard's batch files and recorded histories into `out`; returns the batches.
fn copy_shards(all: &[(PathBuf, store::Progress)], out: &Path) -> Result<Vec<store::BatchRecord>> {
    let mut finished = vec![];
    for (d, p) in all {
        for b in &p.finished {
            let from = store::batch_path(d, b.start);
            let to = store::batch_path(out, b.start);
            let bytes = std::fs::read(&from).map_err(|e| Error::io(&from, e))?;
            crate::output::write_atomic(&to, |w| std::io::Write::write_all(w, &bytes))?;
            finished.push(b.clone());
        }
        for entry in std::fs::read_dir(d).map_err(|e| Error::io(d, e))? {
            let e = entry.map_err(|e| Error::io(d, e))?;
            let n = e.file_name().to_string_lossy().into_owned();
            if n.starts_with("history_") && n.ends_with(".csv") {
                let to = out.join(&n);
                let bytes = std::fs::read(e.path()).map_err(|err| Error::io(e.path(), err))?;
                crate::output::write_atomic(&to, |w| std::io::Write::write_all(w, &bytes))?;
            }
        }
    }
    Ok(finished)
}
