//! Progress on stderr, for `run`, every study and `estimate`: on a terminal an `indicatif` bar
//! (stage, share done, variants done, variant-steps per second, ETA); otherwise one plain line
//! every [`PLAIN_INTERVAL`] (logs of cluster jobs; [`INTERVAL_ENV`] changes it); nothing with
//! `--quiet`.
//!
//! The share done comes from the engines' progress hook ([`crate::engine::progress`]): the
//! variant-steps integrated over the variant-steps announced. A run announces one batch at a
//! time, so its bar also moves within a batch (per block of 64 variants on the CPU, per
//! sub-batch on the GPU). A study names its stages ([`stage`]); each stage's share and ETA
//! start from zero. A reporter polls the counters from its own thread every 100 ms: the
//! engines' loops only bump two atomics.
//!
//! A task that integrates nothing (`estimate`, [`Bar::task`]) names stages that count their own
//! units ([`stage_counting`]: bytes read, segments transformed, files written), bumped on the
//! same counters ([`crate::engine::progress::stepped`]); its rate is per stage, in those units.
//!
//! ETA is `elapsed · (1 - f) / f` for the share `f` done, shown once `f` is at least 1 % and a
//! second has passed (before that it reads `ETA ...` rather than a made-up `0s`).

use crate::engine::progress::{counts, Counts};
use indicatif::{ProgressBar, ProgressStyle};
use std::io::IsTerminal;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex, Weak};
use std::time::{Duration, Instant};

/// Seconds between two plain lines when stderr is not a terminal (s).
pub const PLAIN_INTERVAL: f64 = 5.0;

/// Environment variable that sets the seconds between two plain lines instead of
/// [`PLAIN_INTERVAL`] (a positive number; for logs that want more or fewer lines, and tests).
pub const INTERVAL_ENV: &str = "FRFSWEEP_PROGRESS_INTERVAL";

/// The seconds between two plain lines: [`INTERVAL_ENV`] when it holds a positive number,
/// else [`PLAIN_INTERVAL`] (s).
pub fn plain_interval() -> f64 {
    std::env::var(INTERVAL_ENV)
        .ok()
        .and_then(|v| v.trim().parse::<f64>().ok())
        .filter(|v| *v > 0.0 && v.is_finite())
        .unwrap_or(PLAIN_INTERVAL)
}

/// What a task's stage counts ([`stage_counting`]): the unit of its done / total and its rate.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Unit {
    /// Items of the named kind (`segments`, `files`).
    Count(&'static str),
    /// Bytes, shown in MB (10^6 bytes).
    Bytes,
}

impl Unit {
    /// `done/total unit` and the rate per second in this unit.
    fn describe(self, done: u64, total: u64, per_second: f64) -> String {
        match self {
            Unit::Count(name) => {
                let digits = if per_second >= 100.0 { 0 } else { 1 };
                format!("{done}/{total} {name}, {per_second:.digits$} {name}/s")
            }
            Unit::Bytes => format!(
                "{:.1}/{:.1} MB, {:.1} MB/s",
                done as f64 / 1e6,
                total as f64 / 1e6,
                per_second / 1e6
            ),
        }
    }
}

/// What the share done is measured against.
#[derive(Debug, Clone, Copy)]
enum Mode {
    /// A run of `total` variants: finished batches plus the share of the batch in flight.
    Run { total: usize },
    /// A study: the variant-steps announced since the stage began.
    Study,
    /// A task of its own units ([`stage_counting`]): the units counted since the stage began
    /// over the stage's total.
    Task,
}

#[derive(Debug, Clone)]
struct State {
    stage: String,
    /// Counters when the stage (study) or batch (run) began.
    origin: Counts,
    /// When the stage began.
    since: Instant,
    /// Run: variants finished before the batch in flight.
    done_before: usize,
    /// Study: the stage's variants when it declared them ([`stage_of`]); task: the stage's
    /// units ([`stage_counting`]).
    declared: Option<u64>,
    /// Task: what the stage counts.
    unit: Option<Unit>,
}

struct Shared {
    name: String,
    mode: Mode,
    state: Mutex<State>,
    bar: Option<ProgressBar>,
    plain: bool,
    stop: AtomicBool,
    closed: AtomicBool,
    start: Instant,
    /// Counters at the start, for the overall rate.
    first: Counts,
    /// Run: variants finished before this invocation (a resumed run).
    resumed: usize,
}

/// The reporter studies name their stages on ([`stage`]).
static CURRENT: Mutex<Option<Weak<Shared>>> = Mutex::new(None);

/// A progress reporter; stops (and clears its bar) when finished or dropped.
pub struct Bar {
    shared: Arc<Shared>,
    ticker: Option<std::thread::JoinHandle<()>>,
}

/// One reading of the progress.
#[derive(Debug, Clone, PartialEq)]
pub struct Reading {
    /// Share done, 0..=1.
    pub fraction: f64,
    /// Variants finished (of the run, or of the stage; a task: the stage's units done).
    pub variants_done: u64,
    /// Variants in all (of the run, or announced in the stage; a task: the stage's units).
    pub variants_total: u64,
    /// Variant-steps per wall second since the reporter started (a task: the stage's units per
    /// second of the stage).
    pub rate: f64,
    /// Seconds left, when there is enough to extrapolate from.
    pub eta: Option<f64>,
}

/// `1 min 05 s`, `12 s`, `2 h 03 min`.
pub fn clock(s: f64) -> String {
    let s = s.max(0.0).round() as u64;
    if s < 60 {
        format!("{s} s")
    } else if s < 3600 {
        format!("{} min {:02} s", s / 60, s % 60)
    } else {
        format!("{} h {:02} min", s / 3600, (s % 3600) / 60)
    }
}

impl Shared {
    fn reading(&self) -> Reading {
        let st = self.state.lock().map(|g| g.clone()).ok();
        let Some(st) = st else {
            return Reading {
                fraction: 0.0,
                variants_done: 0,
                variants_total: 0,
                rate: 0.0,
                eta: None,
            };
        };
        let now = counts();
        let c = now.since(st.origin);
        let share = |done: u64, of: u64| {
            if of == 0 {
                0.0
            } else {
                (done as f64 / of as f64).min(1.0)
            }
        };
        let (fraction, variants_done, variants_total) = match self.mode {
            Mode::Run { total } => {
                let batch = c.variants_expected.max(1) as f64;
                let within = share(c.steps_done, c.steps_expected) * batch;
                let done = st.done_before as f64 + within.min(c.variants_expected as f64);
                let variants = st.done_before as u64 + c.variants_done.min(c.variants_expected);
                let fraction = if total == 0 {
                    0.0
                } else {
                    (done / total as f64).min(1.0)
                };
                (fraction, variants, total as u64)
            }
            Mode::Study => match st.declared {
                Some(n) => (share(c.variants_done, n), c.variants_done.min(n), n),
                None => (
                    share(c.steps_done, c.steps_expected),
                    c.variants_done.min(c.variants_expected),
                    c.variants_expected,
                ),
            },
            Mode::Task => {
                let n = st.declared.unwrap_or(0);
                (share(c.steps_done, n), c.steps_done.min(n), n)
            }
        };
        let wall = self.start.elapsed().as_secs_f64().max(1e-9);
        let stage_wall = match self.mode {
            Mode::Run { .. } => wall,
            Mode::Study | Mode::Task => st.since.elapsed().as_secs_f64(),
        };
        let rate = match self.mode {
            Mode::Task => c.steps_done as f64 / stage_wall.max(1e-9),
            _ => now.since(self.first).steps_done as f64 / wall,
        };
        // a run's share includes what a resumed run had finished before: extrapolate from what
        // this invocation did
        let eta = match self.mode {
            Mode::Run { total } => {
                let start_share = self.resumed as f64 / total.max(1) as f64;
                let did = fraction - start_share;
                (did >= 0.01 && wall >= 1.0).then(|| wall * (1.0 - fraction) / did)
            }
            Mode::Study | Mode::Task => (fraction >= 0.01 && stage_wall >= 1.0)
                .then(|| stage_wall * (1.0 - fraction) / fraction),
        };
        Reading {
            fraction,
            variants_done,
            variants_total,
            rate,
            eta,
        }
    }

    fn line(&self) -> (String, String) {
        let r = self.reading();
        let (stage, unit) = self
            .state
            .lock()
            .map(|g| (g.stage.clone(), g.unit))
            .unwrap_or_default();
        let prefix = if stage.is_empty() {
            self.name.clone()
        } else {
            format!("{}: {stage}", self.name)
        };
        let eta = r
            .eta
            .map(|s| format!("ETA {}", clock(s)))
            .unwrap_or_else(|| "ETA ...".into());
        let msg = match unit {
            Some(u) => format!(
                "{}, {eta}",
                u.describe(r.variants_done, r.variants_total, r.rate)
            ),
            None => format!(
                "{}/{} variants, {:.2e} variant-steps/s, {eta}",
                r.variants_done, r.variants_total, r.rate
            ),
        };
        (prefix, msg)
    }

    fn tick(&self) {
        let (prefix, msg) = self.line();
        if let Some(b) = &self.bar {
            b.set_prefix(prefix);
            b.set_position((self.reading().fraction * 1000.0).round() as u64);
            b.set_message(msg);
        }
    }

    /// Clears the bar, or writes a plain log's last line; once.
    fn close(&self) {
        self.stop.store(true, Ordering::Relaxed);
        if self.closed.swap(true, Ordering::SeqCst) {
            return;
        }
        if let Some(b) = &self.bar {
            b.finish_and_clear();
        } else if self.plain && self.start.elapsed().as_secs_f64() >= plain_interval() {
            // a last line for a log that had periodic ones (a short run's summary says it all)
            self.plain_line();
        }
    }

    fn plain_line(&self) {
        let (prefix, msg) = self.line();
        let r = self.reading();
        eprintln!(
            "{prefix}: {:.0} % ({msg}), {} elapsed",
            100.0 * r.fraction,
            clock(self.start.elapsed().as_secs_f64())
        );
    }
}

impl Bar {
    fn start(name: &str, mode: Mode, done_before: usize, quiet: bool) -> Self {
        let terminal = std::io::stderr().is_terminal();
        let bar = (!quiet && terminal).then(|| {
            let b = ProgressBar::new(1000);
            b.set_style(
                ProgressStyle::with_template("{prefix} [{bar:30}] {percent:>3}%  {msg}")
                    .expect("valid template")
                    .progress_chars("=> "),
            );
            b.set_prefix(name.to_string());
            b
        });
        let origin = counts();
        let shared = Arc::new(Shared {
            name: name.to_string(),
            mode,
            state: Mutex::new(State {
                stage: String::new(),
                origin,
                since: Instant::now(),
                done_before,
                declared: None,
                unit: None,
            }),
            bar,
            plain: !quiet && !terminal,
            stop: AtomicBool::new(false),
            closed: AtomicBool::new(false),
            start: Instant::now(),
            first: origin,
            resumed: done_before,
        });
        let ticker = (!quiet).then(|| {
            let s = shared.clone();
            let interval = plain_interval();
            let poll = Duration::from_secs_f64(interval.min(0.1));
            std::thread::spawn(move || {
                let mut last_plain = Instant::now();
                loop {
                    std::thread::sleep(poll);
                    if s.stop.load(Ordering::Relaxed) {
                        break;
                    }
                    if s.bar.is_some() {
                        s.tick();
                    } else if s.plain && last_plain.elapsed().as_secs_f64() >= interval {
                        s.plain_line();
                        last_plain = Instant::now();
                    }
                }
            })
        });
        if let Ok(mut g) = CURRENT.lock() {
            *g = Some(Arc::downgrade(&shared));
        }
        Self { shared, ticker }
    }

    /// A reporter for a run of `total` variants of which `done` are already finished (a
    /// resumed run).
    pub fn new(name: &str, total: usize, done: usize, quiet: bool) -> Self {
        Self::start(name, Mode::Run { total }, done, quiet)
    }

    /// A reporter for a study named `name`; its stages are named with [`stage`].
    pub fn study(name: &str, quiet: bool) -> Self {
        Self::start(name, Mode::Study, 0, quiet)
    }

    /// A reporter for a task named `name` that integrates nothing (`estimate`): its stages
    /// count their own units ([`stage_counting`]).
    pub fn task(name: &str, quiet: bool) -> Self {
        Self::start(name, Mode::Task, 0, quiet)
    }

    /// A run's batch begins, `done` variants being finished before it.
    pub fn begin_batch(&self, done: usize) {
        if let Ok(mut g) = self.shared.state.lock() {
            g.origin = counts();
            g.done_before = done;
        }
    }

    /// A run's batch finished: `done` variants in all. (The rate and share come from the
    /// engines' counters; the arguments past `done` are kept for the callers' convenience.)
    pub fn batch(&mut self, done: usize, _simulated: f64, _steps: u64, _seconds: f64) {
        self.begin_batch(done);
    }

    /// The progress now.
    pub fn reading(&self) -> Reading {
        self.shared.reading()
    }

    /// Stops the reporter and clears the bar (a plain log gets a last line).
    pub fn finish(&mut self) {
        self.shared.stop.store(true, Ordering::Relaxed);
        if let Some(t) = self.ticker.take() {
            let _ = t.join();
        }
        self.shared.close();
    }
}

impl Drop for Bar {
    fn drop(&mut self) {
        self.finish();
    }
}

/// Names the stage the current study is in (`"coarse grid"`, `"fine grid"`, ...): its share
/// and ETA start again from zero. Without a reporter (tests, `--quiet`) it does nothing.
pub fn stage(name: &str) {
    begin_stage(name, None);
}

/// [`stage`] for a stage of `variants` variants run in several pieces (EUSAMA chunks): its
/// share is the variants finished over `variants`.
pub fn stage_of(name: &str, variants: u64) {
    begin_stage(name, Some(variants));
}

/// Names the stage of the current task ([`Bar::task`]): `total` units of `unit`, counted as
/// the task bumps [`crate::engine::progress::stepped`]; its share, rate and ETA start again
/// from zero. Without a reporter it does nothing.
pub fn stage_counting(name: &str, unit: Unit, total: u64) {
    set_stage(name, Some(total), Some(unit));
}

fn begin_stage(name: &str, declared: Option<u64>) {
    set_stage(name, declared, None);
}

fn set_stage(name: &str, declared: Option<u64>, unit: Option<Unit>) {
    let cur = CURRENT
        .lock()
        .ok()
        .and_then(|g| g.as_ref().and_then(Weak::upgrade));
    if let Some(s) = cur {
        if let Ok(mut g) = s.state.lock() {
            g.stage = name.to_string();
            g.origin = counts();
            g.since = Instant::now();
            g.declared = declared;
            g.unit = unit;
        }
    }
}

/// Ends the current reporter (clears its bar) before a command prints its results on stdout.
pub fn finish_current() {
    let cur = CURRENT
        .lock()
        .ok()
        .and_then(|g| g.as_ref().and_then(Weak::upgrade));
    if let Some(s) = cur {
        s.close();
    }
}
