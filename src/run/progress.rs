//! Progress on stderr: a bar (variants done/total, simulated seconds per wall second, ETA) on a
//! terminal; one plain line per batch otherwise (logs of cluster jobs); nothing with `--quiet`.

use indicatif::{ProgressBar, ProgressStyle};
use std::io::IsTerminal;
use std::time::Instant;

/// Progress reporter of one run.
pub struct Bar {
    name: String,
    total: usize,
    bar: Option<ProgressBar>,
    plain: bool,
    start: Instant,
    simulated: f64,
}

impl Bar {
    /// A reporter for `total` variants of which `done` are already finished (a resumed run).
    pub fn new(name: &str, total: usize, done: usize, quiet: bool) -> Self {
        let terminal = std::io::stderr().is_terminal();
        let bar = (!quiet && terminal).then(|| {
            let b = ProgressBar::new(total as u64);
            b.set_style(
                ProgressStyle::with_template(
                    "{prefix} [{bar:40}] {pos}/{len} variants  {msg}  ETA {eta}",
                )
                .expect("valid template")
                .progress_chars("=> "),
            );
            b.set_prefix(name.to_string());
            b.set_position(done as u64);
            b
        });
        Self {
            name: name.to_string(),
            total,
            bar,
            plain: !quiet && !terminal,
            start: Instant::now(),
            simulated: 0.0,
        }
    }

    /// A batch finished: `done` variants in all, `simulated` seconds simulated in it (summed over
    /// its variants), `steps` RK4 steps so far in `seconds` of integration.
    pub fn batch(&mut self, done: usize, simulated: f64, steps: u64, seconds: f64) {
        self.simulated += simulated;
        let wall = self.start.elapsed().as_secs_f64().max(1e-9);
        let rate = self.simulated / wall;
        let msg = format!(
            "{:.3e} simulated s per wall s, {:.3e} variant-steps/s",
            rate,
            steps as f64 / seconds.max(1e-9)
        );
        if let Some(b) = &self.bar {
            b.set_position(done as u64);
            b.set_message(msg);
        } else if self.plain {
            eprintln!(
                "{}: {done}/{} variants, {msg}, {wall:.1} s",
                self.name, self.total
            );
        }
    }

    /// Clears the bar.
    pub fn finish(&mut self) {
        if let Some(b) = self.bar.take() {
            b.finish_and_clear();
        }
    }
}
