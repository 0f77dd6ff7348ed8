//! Guarding a run directory: one writer at a time ([`lock`]), no silent reuse of a directory
//! that holds an earlier run ([`claim`]), and batches of one run from engines whose results
//! mix ([`check_engines`]).

use crate::error::{Error, Result};
use std::fs::{File, OpenOptions};
use std::io::{Read, Write};
use std::path::{Path, PathBuf};

/// Name of the lock file in a run directory. Its content is the holder's pid (for the
/// message a second writer gets); the lock itself is a kernel `flock` on it.
pub const LOCK_FILE: &str = "frfsweep.lock";

/// An exclusive lock on a run directory, held until dropped (or until the process ends,
/// however it ends: the kernel releases a `flock` with the last descriptor).
#[derive(Debug)]
pub struct DirLock {
    _file: File,
}

fn holder(path: &Path) -> String {
    // The holder writes its pid right after locking: retry briefly if we read in between.
    for _ in 0..20 {
        let mut s = String::new();
        if let Ok(mut f) = File::open(path) {
            let _ = f.read_to_string(&mut s);
        }
        if let Ok(pid) = s.trim().parse::<u32>() {
            return format!("pid {pid}");
        }
        std::thread::sleep(std::time::Duration::from_millis(10));
    }
    "pid unknown".into()
}

fn locked(dir: &Path, path: &Path) -> Error {
    Error::Locked {
        dir: dir.to_path_buf(),
        holder: holder(path),
    }
}

/// Locks `dir` (created if missing) exclusively, or fails at once with [`Error::Locked`]
/// naming the holder's pid.
///
/// `std::fs::File::try_lock` is `flock(LOCK_EX | LOCK_NB)` on Unix (`LockFileEx` on Windows):
/// the kernel drops it when the holder exits, SIGKILL included, so a killed run never leaves
/// a stale lock behind.
pub fn lock(dir: &Path) -> Result<DirLock> {
    std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, e))?;
    let path = dir.join(LOCK_FILE);
    let file = OpenOptions::new()
        .read(true)
        .write(true)
        .create(true)
        .truncate(false)
        .open(&path)
        .map_err(|e| Error::io(&path, e))?;
    match file.try_lock() {
        Ok(()) => {}
        Err(std::fs::TryLockError::WouldBlock) => return Err(locked(dir, &path)),
        Err(std::fs::TryLockError::Error(e)) => return Err(Error::io(&path, e)),
    }
    let write = |mut f: &File| -> std::io::Result<()> {
        f.set_len(0)?;
        f.write_all(format!("{}\n", std::process::id()).as_bytes())?;
        f.flush()
    };
    write(&file).map_err(|e| Error::io(&path, e))?;
    Ok(DirLock { _file: file })
}

/// A shared lock on a directory another process may be writing (a shard being merged): fails
/// with [`Error::Locked`] while a run holds it. Writes nothing: a directory without a lock
/// file (or a read-only one) is read unlocked.
pub fn lock_shared(dir: &Path) -> Result<Option<DirLock>> {
    let path = dir.join(LOCK_FILE);
    let Ok(file) = File::open(&path) else {
        return Ok(None);
    };
    match file.try_lock_shared() {
        Ok(()) => Ok(Some(DirLock { _file: file })),
        Err(std::fs::TryLockError::WouldBlock) => Err(locked(dir, &path)),
        Err(std::fs::TryLockError::Error(e)) => Err(Error::io(&path, e)),
    }
}

/// Top-level files that a run, a merge or `report` writes with fixed names.
const FIXED: &[&str] = &[
    "manifest.json",
    "progress.json",
    "variants.csv",
    "frf.csv",
    "analytic_comparison.csv",
    "report.md",
    "report.html",
    "lift_off_fraction.npy",
    "bump_stop_fraction.npy",
    "diverged_at.npy",
    "deflection_pdf.npy",
    "deflection_bin_edges.npy",
    "frf_frequency.npy",
];

/// Whether a top-level file name is one frfsweep writes in a run directory (arrays, tables,
/// figures, histories, manifests, and their `.tmp` while being written).
pub fn written_by_frfsweep(name: &str) -> bool {
    let name = name.strip_suffix(".tmp").unwrap_or(name);
    if FIXED.contains(&name) {
        return true;
    }
    let with = |ext: &str, prefixes: &[&str]| {
        name.strip_suffix(ext)
            .is_some_and(|stem| prefixes.iter().any(|p| stem.starts_with(p)))
    };
    with(
        ".npy",
        &[
            "axis_",
            "gain_",
            "phase_",
            "thd_",
            "peak_",
            "rms_",
            "h1_gain_",
            "h1_phase_",
            "h2_gain_",
            "coherence_",
        ],
    ) || with(".csv", &["history_"])
        || [".png", ".svg"].iter().any(|ext| {
            with(ext, &["bode_", "map_gain_", "map_h1_gain_"])
                || name.strip_suffix(ext) == Some("coherence")
                || name.strip_suffix(ext) == Some("deflection_pdf")
        })
}

/// Files the directory's manifest lists as its own (plain names only).
fn manifest_files(dir: &Path) -> Vec<String> {
    let Ok(text) = std::fs::read_to_string(dir.join("manifest.json")) else {
        return vec![];
    };
    let Ok(v) = serde_json::from_str::<serde_json::Value>(&text) else {
        return vec![];
    };
    v["files"]
        .as_array()
        .map(|a| {
            a.iter()
                .filter_map(|f| f.as_str())
                .filter(|f| !f.is_empty() && !f.contains(['/', '\\']) && *f != "." && *f != "..")
                .map(String::from)
                .collect()
        })
        .unwrap_or_default()
}

/// Makes `dir` (locked by the caller) ready for a new run. A directory without a previous
/// run's marker (`manifest.json`, `progress.json`, `batches/`) is used as it is. One with a
/// marker is refused ([`Error::ReusedOutput`]) unless `overwrite`: then the files frfsweep
/// wrote there ([`written_by_frfsweep`], those the manifest lists, `batches/batch_*.npy`) are
/// removed, the manifest first and `progress.json` last, and anything else is left in place
/// (listed on stderr unless `quiet`).
pub fn claim(dir: &Path, overwrite: bool, quiet: bool) -> Result<()> {
    let markers: Vec<&str> = ["manifest.json", "progress.json", "batches"]
        .into_iter()
        .filter(|m| dir.join(m).exists())
        .collect();
    if markers.is_empty() {
        return Ok(());
    }
    if !overwrite {
        return Err(Error::ReusedOutput {
            dir: dir.to_path_buf(),
            found: markers.join(", "),
        });
    }
    let listed = manifest_files(dir);
    let remove = |p: PathBuf| -> Result<()> {
        match std::fs::remove_file(&p) {
            Ok(()) => Ok(()),
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(()),
            Err(e) => Err(Error::io(&p, e)),
        }
    };
    // The manifest first: from here on the directory no longer looks complete.
    remove(dir.join("manifest.json"))?;
    let mut kept = vec![];
    for entry in std::fs::read_dir(dir).map_err(|e| Error::io(dir, e))? {
        let entry = entry.map_err(|e| Error::io(dir, e))?;
        let name = entry.file_name().to_string_lossy().into_owned();
        let ty = entry.file_type().map_err(|e| Error::io(entry.path(), e))?;
        if name == LOCK_FILE || name == "progress.json" {
            continue;
        }
        if name == "batches" && ty.is_dir() {
            let b = entry.path();
            for e in std::fs::read_dir(&b).map_err(|e| Error::io(&b, e))? {
                let e = e.map_err(|e| Error::io(&b, e))?;
                let n = e.file_name().to_string_lossy().into_owned();
                let n0 = n.strip_suffix(".tmp").unwrap_or(&n);
                if e.file_type().is_ok_and(|t| t.is_file())
                    && n0.starts_with("batch_")
                    && n0.ends_with(".npy")
                {
                    remove(e.path())?;
                } else {
                    kept.push(format!("batches/{n}"));
                }
            }
            // Empty now unless something of the user's is in it.
            let _ = std::fs::remove_dir(&b);
            continue;
        }
        if ty.is_file() && (written_by_frfsweep(&name) || listed.contains(&name)) {
            remove(entry.path())?;
        } else {
            kept.push(name);
        }
    }
    remove(dir.join("progress.json"))?;
    if !kept.is_empty() && !quiet {
        kept.sort();
        eprintln!(
            "{}: --overwrite removed the earlier run's files and left {} entries frfsweep did not write: {}",
            dir.display(),
            kept.len(),
            kept.join(", ")
        );
    }
    Ok(())
}

/// Precision of an engine by its name (`f64` or `f32`), `fallback` when the name does not say.
pub fn precision_of(engine: &str, fallback: &str) -> String {
    let head = engine.split(" (").next().unwrap_or(engine);
    if head.split('-').any(|t| t == "f64") {
        "f64".into()
    } else if head.split('-').any(|t| t == "f32") {
        "f32".into()
    } else {
        fallback.into()
    }
}

/// The engine family of an engine name, the part of it whose results mix within a run:
/// the name without its parenthesised detail (GPU adapter, fallback reason) and, for the f64
/// block engine, without the instruction set (AVX-512, AVX2 and portable f64 blocks give the
/// same results to about 1e-14).
pub fn family(engine: &str) -> String {
    let head = engine.split(" (").next().unwrap_or(engine).trim();
    for isa in ["-avx512", "-avx2", "-portable"] {
        if let Some(base) = head.strip_suffix(isa) {
            if base == "block-f64" {
                return base.into();
            }
        }
    }
    head.into()
}

/// The `--engine` value that selects an engine family, for messages.
fn flag_for(family: &str) -> Option<&'static str> {
    if family.starts_with("block-") {
        Some("--engine cpu")
    } else if family == "cpu-f64" || family == "cpu-f32" {
        Some("--engine cpu-reference")
    } else if family.starts_with("gpu-") {
        Some("--engine gpu")
    } else {
        None
    }
}

/// Refuses to mix `now` with batches computed on `recorded` (engine, precision) unless they
/// are of one [`family`] and one precision. `context` starts the message
/// (`DIR: cannot resume`); `advice` ends it.
pub fn check_engines(
    context: &str,
    recorded: (&str, &str),
    now: (&str, &str),
    advice: &str,
) -> Result<()> {
    let (fr, fnow) = (family(recorded.0), family(now.0));
    if fr == fnow && recorded.1 == now.1 {
        return Ok(());
    }
    let why = if recorded.1 != now.1 {
        format!("{} against {} arithmetic", recorded.1, now.1)
    } else {
        format!("engine family {fr} against {fnow}")
    };
    let hint = match flag_for(&fr) {
        Some(flag) => format!("{advice} with the engine it started on ({flag})"),
        None => format!("{advice} with the engine it started on"),
    };
    Err(Error::EngineMismatch {
        context: context.into(),
        recorded: format!("{} ({})", recorded.0, recorded.1),
        now: format!("{} ({})", now.0, now.1),
        why,
        hint,
    })
}
