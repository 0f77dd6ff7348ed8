//! Abandoning the batch in flight (`run::request_abandon`: a second Ctrl-C in the CLI, Ctrl-C in
//! Python): the engine stops at its next progress point, the partial batch is never written,
//! the run directory holds only the finished batches and no manifest, and `--resume` then
//! gives the same bytes as a run that was never interrupted.
//!
//! One test in its own binary, not a module of `tests/main`: the stop flags are process-wide, so
//! no other run may share the process while it sets them.

use frfsweep::engine::progress;
use frfsweep::run::{self, RunOptions};
use frfsweep::sweep::SweepFile;
use frfsweep::Error;
use std::path::Path;

/// The nonlinear bench map (4,096 variants of 100,000 RK4 steps) in two batches.
const BATCH: usize = 2048;

fn options(out: &Path, resume: bool) -> RunOptions {
    RunOptions {
        out: Some(out.to_path_buf()),
        quiet: true,
        batch_size: BATCH,
        resume,
        ..Default::default()
    }
}

#[test]
fn abandoned_batch_is_not_written_and_resume_gives_the_same_bytes() {
    let file = SweepFile::load(Path::new("sweeps/bench-nonlinear-map.toml")).unwrap();
    assert_eq!(file.len(), 2 * BATCH);
    let engine = frfsweep::select::cpu(file.spec.integration.precision).unwrap();
    let tmp = tempfile::tempdir().unwrap();
    let (whole, cut) = (tmp.path().join("whole"), tmp.path().join("cut"));
    run::run_on(engine.as_ref(), &file, &options(&whole, false)).unwrap();

    // After the first batch is recorded, a watcher waits until the second one has integrated
    // some steps, then abandons it: the engine is stopped mid-batch, not between batches.
    let mut watcher = None;
    let result = run::run_on_observed(
        engine.as_ref(),
        &file,
        &options(&cut, false),
        &mut |done, _| {
            if done == BATCH && watcher.is_none() {
                let at = progress::counts().steps_done;
                watcher = Some(std::thread::spawn(move || loop {
                    let c = progress::counts();
                    if c.steps_done > at {
                        run::request_abandon();
                        return c.steps_done - at;
                    }
                    std::thread::sleep(std::time::Duration::from_micros(200));
                }));
            }
        },
    );
    let seen = watcher.expect("the first batch finished").join().unwrap();
    // the batch planned 2,048 x 100,000 steps; it was cut after `seen` of them
    let planned = BATCH as u64 * 100_000;
    eprintln!("abandoned after {seen} of {planned} variant-steps of the second batch");
    assert!(
        seen < planned,
        "the watcher saw the whole batch: nothing was abandoned"
    );
    match result {
        Err(Error::Interrupted { done, total, .. }) => assert_eq!((done, total), (1, 2)),
        other => panic!("expected Interrupted (1 of 2 batches), got {other:?}"),
    }
    assert!(
        !cut.join("manifest.json").exists(),
        "an abandoned run has no manifest"
    );
    let p: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(cut.join("progress.json")).unwrap()).unwrap();
    let finished = p["finished"].as_array().unwrap();
    assert_eq!(
        finished.len(),
        1,
        "only the first batch is recorded: {finished:?}"
    );
    assert_eq!(finished[0]["start"], 0);

    // resume computes the abandoned batch again: every array as the uninterrupted run's
    let s = run::run_on(engine.as_ref(), &file, &options(&cut, true)).unwrap();
    assert_eq!(s.variants, 2 * BATCH);
    let mut compared = 0;
    for e in std::fs::read_dir(&whole).unwrap() {
        let name = e.unwrap().file_name();
        if !name.to_string_lossy().ends_with(".npy") {
            continue;
        }
        let a = std::fs::read(whole.join(&name)).unwrap();
        let b = std::fs::read(cut.join(&name)).unwrap();
        assert!(a == b, "{name:?} differs after resume");
        compared += 1;
    }
    assert!(compared >= 5, "only {compared} arrays compared");
}
