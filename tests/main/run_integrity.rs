//! A run directory that cannot be corrupted silently: one writer at a time, shards by variant
//! range that merge into the unsharded run, batches verified by checksum and recomputed on
//! resume, engines that do not mix refused, reused output directories refused, throughput of
//! the whole run after a resume.

use crate::common;
use common::ReplaceOnce;

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

fn bin() -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_frfsweep"));
    c.env_remove("RUST_BACKTRACE");
    c
}

/// Runs frfsweep: (success, stdout + stderr).
fn run(args: &[&str]) -> (bool, String) {
    let o = bin().args(args).output().unwrap();
    (
        o.status.success(),
        String::from_utf8_lossy(&o.stdout).into_owned() + &String::from_utf8_lossy(&o.stderr),
    )
}

/// Runs `file` as shards `0/n` .. `n-1/n` into `out(i)` with `extra` flags; the shard
/// directories.
fn run_shards(file: &str, n: usize, extra: &[&str], out: impl Fn(usize) -> String) -> Vec<String> {
    (0..n)
        .map(|i| {
            let dir = out(i);
            let shard = format!("{i}/{n}");
            let mut args = vec!["run", file, "--quiet", "--shard", &shard, "--out", &dir];
            args.extend_from_slice(extra);
            let (ok, msg) = run(&args);
            assert!(ok, "shard {i}: {msg}");
            dir
        })
        .collect()
}

/// The embedded default with `amps` x `freqs` variants, friction `friction` N, no figures.
fn small(dir: &Path, name: &str, amps: usize, freqs: usize, friction: f64) -> String {
    let p = dir.join(format!("{name}.toml"));
    std::fs::write(
        &p,
        frfsweep::sweep::DEFAULT_SWEEP
            .replace_once("steps = 6 }", &format!("steps = {amps} }}"))
            .replace_once("steps = 40 }", &format!("steps = {freqs} }}"))
            .replace_once("force = 40.0,", &format!("force = {friction:?},"))
            .replace_once(
                "formats = [\"npy\", \"csv\", \"png\", \"svg\"]",
                "formats = [\"npy\", \"csv\"]",
            ),
    )
    .unwrap();
    p.to_str().unwrap().to_string()
}

/// Every `.npy` at the top of a run directory: name and bytes.
fn arrays(dir: &Path) -> BTreeMap<String, Vec<u8>> {
    std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "npy"))
        .map(|p| {
            (
                p.file_name().unwrap().to_string_lossy().into_owned(),
                std::fs::read(&p).unwrap(),
            )
        })
        .collect()
}

/// Every file under `dir`, recursively: relative path and bytes.
fn tree(dir: &Path) -> BTreeMap<PathBuf, Vec<u8>> {
    let mut out = BTreeMap::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                stack.push(p);
            } else {
                out.insert(
                    p.strip_prefix(dir).unwrap().to_path_buf(),
                    std::fs::read(&p).unwrap(),
                );
            }
        }
    }
    out
}

/// [`tree`] without the lock file, whose content is the pid of the last process that took the
/// lock (a refused writer takes none, but a refused resume or run took it before refusing).
fn tree_unlocked(dir: &Path) -> BTreeMap<PathBuf, Vec<u8>> {
    let mut t = tree(dir);
    t.remove(Path::new("frfsweep.lock"));
    t
}

fn assert_same_arrays(a: &Path, b: &Path) {
    let (x, y) = (arrays(a), arrays(b));
    assert!(x.len() > 20, "{} arrays in {}", x.len(), a.display());
    assert_eq!(
        x.keys().collect::<Vec<_>>(),
        y.keys().collect::<Vec<_>>(),
        "{} vs {}",
        a.display(),
        b.display()
    );
    for (n, bytes) in &x {
        assert!(
            bytes == &y[n],
            "{n} differs: {} vs {}",
            a.display(),
            b.display()
        );
    }
}

fn manifest(dir: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(dir.join("manifest.json")).unwrap()).unwrap()
}

#[test]
fn a_second_writer_is_refused_with_the_holders_pid_and_racing_runs_never_mix() {
    let tmp = tempfile::tempdir().unwrap();
    let t = tmp.path();
    let (a, b) = (small(t, "a", 3, 40, 40.0), small(t, "b", 3, 40, 41.0));
    let (ra, rb) = (t.join("ref-a"), t.join("ref-b"));
    for (f, r) in [(&a, &ra), (&b, &rb)] {
        let (ok, msg) = run(&["run", f, "--quiet", "--out", r.to_str().unwrap()]);
        assert!(ok, "{msg}");
    }
    assert!(arrays(&ra)["gain_tire_force.npy"] != arrays(&rb)["gain_tire_force.npy"]);
    // a run holds the lock: a second one is refused at once, naming the holder
    let held = t.join("held");
    let mut first = bin()
        .args(["run", &a, "--quiet", "--batch-size", "8"])
        .args(["--out", held.to_str().unwrap()])
        .spawn()
        .unwrap();
    let t0 = Instant::now();
    while !held.join("progress.json").exists() {
        assert!(t0.elapsed() < Duration::from_secs(60));
        std::thread::sleep(Duration::from_millis(2));
    }
    let (ok, msg) = run(&["run", &b, "--quiet", "--out", held.to_str().unwrap()]);
    let running = first.try_wait().unwrap().is_none();
    assert!(first.wait().unwrap().success());
    if running {
        assert!(!ok, "{msg}");
        assert!(
            msg.contains(&format!(
                "in use by another frfsweep process (pid {})",
                first.id()
            )),
            "{msg}"
        );
    }
    assert_same_arrays(&held, &ra);
    // racing runs of two files into one directory: one wins, the other is refused
    for trial in 0..6 {
        let out = t.join(format!("race{trial}"));
        let spawn = |f: &str| {
            bin()
                .args(["run", f, "--quiet", "--out", out.to_str().unwrap()])
                .stdout(Stdio::null())
                .stderr(Stdio::piped())
                .spawn()
                .unwrap()
        };
        let (pa, pb) = (spawn(&a), spawn(&b));
        let (ida, idb) = (pa.id(), pb.id());
        let (oa, ob) = (
            pa.wait_with_output().unwrap(),
            pb.wait_with_output().unwrap(),
        );
        let winners = [oa.status.success(), ob.status.success()];
        assert_eq!(
            winners.iter().filter(|&&w| w).count(),
            1,
            "trial {trial}: exactly one run must finish"
        );
        let (reference, loser, winner_pid) = if winners[0] {
            (&ra, &ob, ida)
        } else {
            (&rb, &oa, idb)
        };
        let msg = String::from_utf8_lossy(&loser.stderr);
        assert!(
            msg.contains(&format!("(pid {winner_pid})")) || msg.contains("--overwrite replaces it"),
            "trial {trial}: {msg}"
        );
        assert_eq!(manifest(&out)["status"], "complete");
        assert_same_arrays(&out, reference);
    }
}

#[test]
fn sixteen_shards_of_a_map_with_one_batch_merge_into_the_unsharded_run() {
    // The README's recipe on a reduced copy of sweeps/amplitude-frequency-map.toml: 16 shards
    // with --resume (the default batch size: the whole map is one batch), then merge.
    let tmp = tempfile::tempdir().unwrap();
    let t = tmp.path();
    let map = t.join("map.toml");
    std::fs::write(
        &map,
        std::fs::read_to_string("sweeps/amplitude-frequency-map.toml")
            .unwrap()
            .replace_once("to = 0.05, steps = 32 }", "to = 0.05, steps = 4 }")
            .replace_once("to = 30.0, steps = 128 }", "to = 30.0, steps = 12 }")
            .replace_once("settle_time = 8.0 ", "settle_time = 1.0 ")
            .replace_once(
                "formats = [\"npy\", \"csv\", \"png\", \"svg\"]",
                "formats = [\"npy\", \"csv\"]",
            ),
    )
    .unwrap();
    let map = map.to_str().unwrap();
    let d = |n: &str| t.join(n).to_str().unwrap().to_string();
    let mut shards = vec![];
    for i in 0..16 {
        let (ok, msg) = run(&[
            "run",
            map,
            "--quiet",
            "--shard",
            &format!("{i}/16"),
            "--out",
            &d(&format!("shard-{i}")),
            "--resume",
        ]);
        assert!(ok, "shard {i}: {msg}");
        shards.push(d(&format!("shard-{i}")));
    }
    // 48 variants over 16 shards: three each, every shard non-empty, one batch each
    for (i, s) in shards.iter().enumerate() {
        let m = manifest(Path::new(s));
        assert_eq!(m["shard_variants"], serde_json::json!([3 * i, 3 * i + 3]));
        assert_eq!(m["batches"].as_array().unwrap().len(), 1);
    }
    let mut args: Vec<&str> = vec!["merge"];
    args.extend(shards.iter().map(|s| s.as_str()));
    let all = d("all");
    args.extend(["--out", &all]);
    let (ok, msg) = run(&args);
    assert!(ok, "{msg}");
    // the unsharded run in batches of the shards' size: the same bytes
    let (ok, msg) = run(&[
        "run",
        map,
        "--quiet",
        "--batch-size",
        "3",
        "--out",
        &d("whole3"),
    ]);
    assert!(ok, "{msg}");
    assert_same_arrays(Path::new(&all), Path::new(&d("whole3")));
    // and the unsharded run in one batch: a variant's bits do not depend on which variants
    // share its SIMD block (engine/block/road.rs), so the same bytes again
    let (ok, msg) = run(&["run", map, "--quiet", "--out", &d("whole")]);
    assert!(ok, "{msg}");
    assert_same_arrays(Path::new(&all), Path::new(&d("whole")));
    let m = manifest(Path::new(&all));
    assert_eq!(m["status"], "complete");
    assert_eq!(m["batches"].as_array().unwrap().len(), 16);
}

#[test]
fn more_shards_than_variants_leave_empty_shards_that_merge() {
    let tmp = tempfile::tempdir().unwrap();
    let t = tmp.path();
    let f = small(t, "tiny", 1, 3, 40.0);
    let d = |n: &str| t.join(n).to_str().unwrap().to_string();
    let shards = run_shards(&f, 5, &[], |i| d(&format!("s{i}")));
    // shard i of 5 holds variants [3i/5, 3(i+1)/5): shards 0 and 2 are empty
    let sizes: Vec<u64> = shards
        .iter()
        .map(|s| {
            let v = &manifest(Path::new(s))["shard_variants"];
            v[1].as_u64().unwrap() - v[0].as_u64().unwrap()
        })
        .collect();
    assert_eq!(sizes, vec![0, 1, 0, 1, 1]);
    assert_eq!(manifest(Path::new(&shards[0]))["status"], "shard-complete");
    let mut args: Vec<&str> = vec!["merge"];
    args.extend(shards.iter().map(|s| s.as_str()));
    let m = d("m");
    args.extend(["--out", &m]);
    let (ok, msg) = run(&args);
    assert!(ok, "{msg}");
    let (ok, msg) = run(&["run", &f, "--quiet", "--batch-size", "1", "--out", &d("w")]);
    assert!(ok, "{msg}");
    assert_same_arrays(Path::new(&m), Path::new(&d("w")));
}

#[test]
fn merge_into_a_shard_or_inside_one_is_refused_and_the_shard_is_untouched() {
    let tmp = tempfile::tempdir().unwrap();
    let t = tmp.path();
    let f = small(t, "m", 2, 6, 40.0);
    let d = |n: &str| t.join(n).to_str().unwrap().to_string();
    run_shards(&f, 3, &["--batch-size", "2"], |i| d(&format!("s{i}")));
    let before = tree(&t.join("s1"));
    assert!(before.keys().any(|k| k.starts_with("batches")));
    let inside = t.join("s1").join("merged");
    let dotted = format!("{}/../s1", d("s0"));
    for out in [d("s1"), inside.to_str().unwrap().to_string(), dotted] {
        let (ok, msg) = run(&["merge", &d("s0"), &d("s1"), &d("s2"), "--out", &out]);
        assert!(!ok, "{msg}");
        assert!(
            msg.contains("shard") && msg.contains("outside every shard"),
            "{msg}"
        );
        assert!(
            tree(&t.join("s1")) == before,
            "the shard changed (--out {out})"
        );
    }
    assert!(!inside.exists());
    let (ok, msg) = run(&["merge", &d("s0"), &d("s1"), &d("s2"), "--out", &d("ok")]);
    assert!(ok, "{msg}");
    assert!(tree(&t.join("s1")) == before);
}

#[test]
fn resume_and_merge_on_another_engine_are_refused_naming_both() {
    let tmp = tempfile::tempdir().unwrap();
    let t = tmp.path();
    let f = small(t, "e", 1, 4, 40.0);
    let d = |n: &str| t.join(n).to_str().unwrap().to_string();
    let (ok, msg) = run(&["run", &f, "--quiet", "--engine", "cpu", "--out", &d("r")]);
    assert!(ok, "{msg}");
    let block = manifest(Path::new(&d("r")))["engine"]
        .as_str()
        .unwrap()
        .to_string();
    assert!(block.starts_with("block-f64-"), "{block}");
    assert_eq!(
        manifest(Path::new(&d("r")))["batches"][0]["precision"],
        "f64"
    );
    let before = tree_unlocked(&t.join("r"));
    let (ok, msg) = run(&[
        "run",
        &f,
        "--resume",
        "--engine",
        "cpu-reference",
        "--out",
        &d("r"),
    ]);
    assert!(!ok, "{msg}");
    assert!(
        msg.contains(&format!(
            "cannot resume on cpu-f64: {block} (f64) and cpu-f64 (f64) do not mix"
        )),
        "{msg}"
    );
    assert!(msg.contains("--engine cpu)"), "{msg}");
    assert!(
        tree_unlocked(&t.join("r")) == before,
        "a refused resume changed the directory"
    );
    // the same engine resumes (nothing to do: the same arrays)
    let (ok, msg) = run(&["run", &f, "--resume", "--engine", "cpu", "--out", &d("r")]);
    assert!(ok, "{msg}");
    // shards of two engines do not merge
    for (i, e) in [(0, "cpu"), (1, "cpu-reference")] {
        let (ok, msg) = run(&[
            "run",
            &f,
            "--quiet",
            "--engine",
            e,
            "--shard",
            &format!("{i}/2"),
            "--out",
            &d(&format!("s{i}")),
        ]);
        assert!(ok, "{msg}");
    }
    let (ok, msg) = run(&["merge", &d("s0"), &d("s1"), "--out", &d("m")]);
    assert!(!ok, "{msg}");
    assert!(
        msg.contains(&format!("{block} (f64) and cpu-f64 (f64) do not mix"))
            && msg.contains("engine family"),
        "{msg}"
    );
    assert!(!t.join("m").exists());
}

/// Corrupts a file in place: `how` is `flip`, `truncate` or `fortran`.
fn corrupt(p: &Path, how: &str) {
    let mut b = std::fs::read(p).unwrap();
    match how {
        "flip" => {
            let n = b.len();
            b[n - 13] ^= 0x10;
        }
        "truncate" => b.truncate(b.len() - 24),
        "fortran" => {
            let s = String::from_utf8_lossy(&b).into_owned();
            let i = s.find("'fortran_order': False").unwrap();
            b.splice(
                i..i + "'fortran_order': False".len(),
                b"'fortran_order': True ".iter().copied(),
            );
        }
        _ => unreachable!(),
    }
    std::fs::write(p, b).unwrap();
}

#[test]
fn bad_batches_are_named_recomputed_on_resume_and_refused_by_merge() {
    let tmp = tempfile::tempdir().unwrap();
    let t = tmp.path();
    let f = small(t, "c", 2, 6, 40.0);
    let d = |n: &str| t.join(n).to_str().unwrap().to_string();
    let (ok, msg) = run(&[
        "run",
        &f,
        "--quiet",
        "--batch-size",
        "3",
        "--out",
        &d("good"),
    ]);
    assert!(ok, "{msg}");
    let batch = |dir: &str, start: usize| {
        t.join(dir)
            .join("batches")
            .join(format!("batch_{start:09}.npy"))
    };
    for how in ["flip", "truncate", "fortran", "swap"] {
        let dir = format!("bad-{how}");
        let (ok, msg) = run(&["run", &f, "--quiet", "--batch-size", "3", "--out", &d(&dir)]);
        assert!(ok, "{msg}");
        let mut named = vec![batch(&dir, 3)];
        if how == "swap" {
            let (x, y) = (
                std::fs::read(batch(&dir, 3)).unwrap(),
                std::fs::read(batch(&dir, 6)).unwrap(),
            );
            assert_eq!(x.len(), y.len());
            std::fs::write(batch(&dir, 3), &y).unwrap();
            std::fs::write(batch(&dir, 6), &x).unwrap();
            named.push(batch(&dir, 6));
        } else {
            corrupt(&batch(&dir, 3), how);
        }
        let (ok, msg) = run(&[
            "run",
            &f,
            "--batch-size",
            "3",
            "--resume",
            "--out",
            &d(&dir),
        ]);
        assert!(ok, "{how}: {msg}");
        for p in &named {
            assert!(
                msg.contains(&format!("{}: bad batch file", p.display()))
                    && msg.contains("recomputing"),
                "{how}: {msg}"
            );
        }
        assert_same_arrays(Path::new(&d(&dir)), Path::new(&d("good")));
    }
    // merge names the bad file and writes nothing
    run_shards(&f, 2, &["--batch-size", "3"], |i| d(&format!("s{i}")));
    corrupt(&batch("s1", 9), "truncate");
    let (ok, msg) = run(&["merge", &d("s0"), &d("s1"), "--out", &d("m")]);
    assert!(!ok, "{msg}");
    assert!(
        msg.contains(&format!("{}: bad batch file", batch("s1", 9).display())),
        "{msg}"
    );
    assert!(!t.join("m").exists());
}

#[test]
fn a_reused_out_is_refused_and_overwrite_clears_only_frfsweeps_files() {
    let tmp = tempfile::tempdir().unwrap();
    let t = tmp.path();
    // a 2-D map with figures first
    let two = t.join("two.toml");
    std::fs::write(
        &two,
        std::fs::read_to_string(small(t, "base", 2, 3, 40.0))
            .unwrap()
            .replace_once(
                "formats = [\"npy\", \"csv\"]",
                "formats = [\"npy\", \"png\", \"svg\"]",
            ),
    )
    .unwrap();
    let two = two.to_str().unwrap();
    let out = t.join("out");
    let o = out.to_str().unwrap();
    let (ok, msg) = run(&["run", two, "--quiet", "--out", o]);
    assert!(ok, "{msg}");
    assert_eq!(
        out.join("map_gain_tire_force.svg").exists(),
        cfg!(feature = "plot")
    );
    std::fs::write(out.join("notes.txt"), "mine").unwrap();
    std::fs::write(out.join("gain.txt"), "mine too").unwrap();
    let before = tree_unlocked(&out);
    let (ok, msg) = run(&["run", two, "--quiet", "--out", o]);
    assert!(!ok, "{msg}");
    assert!(
        msg.contains("holds an earlier frfsweep run")
            && msg.contains("`--resume` continues it, `--overwrite` replaces it"),
        "{msg}"
    );
    assert!(
        tree_unlocked(&out) == before,
        "a refused run changed the directory"
    );
    // --overwrite with one amplitude and no SVG: no stale array or figure, the user's files
    // kept
    let line = t.join("line.toml");
    std::fs::write(
        &line,
        std::fs::read_to_string(two)
            .unwrap()
            .replace_once(
                "log_range = { from = 0.002, to = 0.04, steps = 2 }",
                "values = [0.01]",
            )
            .replace_once(
                "formats = [\"npy\", \"png\", \"svg\"]",
                "formats = [\"npy\", \"png\"]",
            ),
    )
    .unwrap();
    let (ok, msg) = run(&["run", line.to_str().unwrap(), "--overwrite", "--out", o]);
    assert!(ok, "{msg}");
    assert!(msg.contains("gain.txt, notes.txt"), "{msg}");
    for e in std::fs::read_dir(&out).unwrap() {
        let n = e.unwrap().file_name().to_string_lossy().into_owned();
        assert!(!n.ends_with(".svg"), "stale figure {n} kept");
    }
    assert_eq!(
        std::fs::read_to_string(out.join("notes.txt")).unwrap(),
        "mine"
    );
    assert_eq!(
        std::fs::read_to_string(out.join("gain.txt")).unwrap(),
        "mine too"
    );
    let m = manifest(&out);
    assert_eq!(m["shape"], serde_json::json!([1, 3]));
    let mut listed: Vec<String> = m["files"]
        .as_array()
        .unwrap()
        .iter()
        .map(|f| f.as_str().unwrap().to_string())
        .collect();
    listed.extend(
        [
            "manifest.json",
            "progress.json",
            "frfsweep.lock",
            "batches",
            "notes.txt",
            "gain.txt",
        ]
        .map(String::from),
    );
    listed.sort();
    let mut present: Vec<String> = std::fs::read_dir(&out)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    present.sort();
    assert_eq!(present, listed);
    // --overwrite together with --resume is a usage error
    let (ok, msg) = run(&["run", two, "--resume", "--overwrite", "--out", o]);
    assert!(!ok && msg.contains("cannot be used with"), "{msg}");
}

#[test]
fn throughput_after_resume_covers_the_whole_run() {
    let tmp = tempfile::tempdir().unwrap();
    let t = tmp.path();
    let f = small(t, "tp", 2, 10, 40.0);
    let out = t.join("r");
    let o = out.to_str().unwrap();
    let (ok, msg) = run(&["run", &f, "--quiet", "--batch-size", "5", "--out", o]);
    assert!(ok, "{msg}");
    let m = manifest(&out);
    let batches = m["batches"].as_array().unwrap();
    assert_eq!(batches.len(), 4);
    let secs: f64 = batches
        .iter()
        .map(|b| b["integrate_seconds"].as_f64().unwrap())
        .sum();
    let whole = m["integrate_seconds"].as_f64().unwrap();
    assert!((whole - secs).abs() <= 1e-12 * secs, "{whole} vs {secs}");
    assert_eq!(m["this_invocation"]["batches"], 4);
    let rate = m["variant_steps_per_second"].as_f64().unwrap();
    assert!(rate > 1e5 && rate < 1e11, "{rate:e}");
    // drop two batches and resume: this invocation computes two, the manifest covers four
    let mut p: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("progress.json")).unwrap()).unwrap();
    let kept: Vec<serde_json::Value> = p["finished"].as_array().unwrap()[..2].to_vec();
    p["finished"] = serde_json::Value::Array(kept);
    std::fs::write(out.join("progress.json"), p.to_string()).unwrap();
    let resume = || {
        let (ok, msg) = run(&[
            "run",
            &f,
            "--quiet",
            "--batch-size",
            "5",
            "--resume",
            "--out",
            o,
        ]);
        assert!(ok, "{msg}");
    };
    resume();
    let m2 = manifest(&out);
    assert_eq!(m2["this_invocation"]["batches"], 2);
    let steps: u64 = m2["batches"]
        .as_array()
        .unwrap()
        .iter()
        .map(|b| b["variant_steps"].as_u64().unwrap())
        .sum();
    assert_eq!(m2["variant_steps"].as_u64().unwrap(), steps);
    assert_eq!(
        m2["this_invocation"]["variant_steps"].as_u64().unwrap(),
        steps
            - m2["batches"][0]["variant_steps"].as_u64().unwrap()
            - m2["batches"][1]["variant_steps"].as_u64().unwrap()
    );
    let rate2 = m2["variant_steps_per_second"].as_f64().unwrap();
    assert!(rate2 > 1e5 && rate2 < 1e11, "{rate2:e}");
    // resuming the finished run computes nothing and reports the same throughput
    resume();
    let m3 = manifest(&out);
    assert_eq!(m3["this_invocation"]["batches"], 0);
    assert!(m3["this_invocation"]["variant_steps_per_second"].is_null());
    assert_eq!(
        m3["variant_steps_per_second"],
        m2["variant_steps_per_second"]
    );
}

#[test]
fn engine_families_and_precisions() {
    use frfsweep::run::rundir::{check_engines, family, precision_of};
    assert_eq!(family("block-f64-avx512"), "block-f64");
    assert_eq!(family("block-f64-avx2"), "block-f64");
    assert_eq!(family("block-f32-avx512"), "block-f32-avx512");
    assert_eq!(family("gpu-f32 (NVIDIA H100, Vulkan)"), "gpu-f32");
    assert_eq!(
        family("cpu-f32-mirror (fell back from gpu-f32 (x, Vulkan): lost)"),
        "cpu-f32-mirror"
    );
    assert_eq!(precision_of("block-f64-avx2", "f32"), "f64");
    assert_eq!(precision_of("gpu-f32 (a-f64, b)", "f64"), "f32");
    assert_eq!(precision_of("custom", "f64"), "f64");
    let ok = |a: &str, b: &str| {
        check_engines(
            "x",
            (a, &precision_of(a, "f64")),
            (b, &precision_of(b, "f64")),
            "",
        )
        .is_ok()
    };
    assert!(ok("block-f64-avx512", "block-f64-avx2"));
    assert!(!ok("block-f64-avx512", "cpu-f64"));
    assert!(!ok("block-f64-avx512", "block-f32-avx512"));
    assert!(!ok("gpu-f32 (a, Vulkan)", "block-f32-avx512"));
    assert!(!ok("gpu-f32 (a, Vulkan)", "cpu-f32-mirror"));
    assert!(ok("gpu-f32 (a, Vulkan)", "gpu-f32 (b, Metal)"));
}

#[test]
fn names_frfsweep_writes() {
    use frfsweep::run::rundir::written_by_frfsweep;
    for n in [
        "gain_tire_force.npy",
        "axis_excitation_frequency.npy",
        "map_gain_body_acceleration.png",
        "bode_tire_force.svg",
        "coherence.png",
        "history_3.csv",
        "manifest.json.tmp",
        "report.html",
    ] {
        assert!(written_by_frfsweep(n), "{n}");
    }
    for n in [
        "notes.txt",
        "my.csv",
        "gain.txt",
        "data.npy",
        "coherence_x.png",
    ] {
        assert!(!written_by_frfsweep(n), "{n}");
    }
}
