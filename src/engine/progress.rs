//! The progress hook the engines bump: two process-wide atomic counters, read by the progress
//! reporter ([`crate::run::progress`]) from its own thread.
//!
//! Engines add the RK4 steps they finish between their hot loops (the block engine once per
//! checked chunk of a block, the scalar engines once per variant, the GPU once per dispatch),
//! and the variants as they finish; whoever plans work adds what it expects
//! ([`expect`]), so a reporter knows the fraction done as `done steps / expected steps`.
//! Relaxed atomics: a reader may see a count a few chunks old, never a torn one.
//!
//! A command that integrates nothing (`estimate`) bumps [`stepped`] with units of its own
//! stages (bytes parsed, segments transformed, files written; see
//! [`crate::run::progress::stage_counting`]).

use std::sync::atomic::{AtomicBool, AtomicU64, Ordering::Relaxed};

static STEPS_DONE: AtomicU64 = AtomicU64::new(0);
static VARIANTS_DONE: AtomicU64 = AtomicU64::new(0);
static STEPS_EXPECTED: AtomicU64 = AtomicU64::new(0);
static VARIANTS_EXPECTED: AtomicU64 = AtomicU64::new(0);
static ABANDON: AtomicBool = AtomicBool::new(false);

/// Asks the engines to abandon the batch in flight: each stops at its next progress point (the
/// block engine after its current checked chunk, the scalar engines before their next variant,
/// the GPU before its next dispatch) and the runner discards the batch
/// ([`crate::Error::Interrupted`]). What a second Ctrl-C, or Ctrl-C in Python, does.
pub fn abandon() {
    ABANDON.store(true, Relaxed);
}

/// Whether [`abandon`] was asked since the last [`clear_abandon`]: an engine that sees `true`
/// may stop early and return partial results, which the runner never writes.
#[inline]
pub fn abandoning() -> bool {
    ABANDON.load(Relaxed)
}

/// Clears [`abandon`]: the runner does so when a run starts.
pub fn clear_abandon() {
    ABANDON.store(false, Relaxed);
}

/// `steps` more variant-steps (RK4 steps summed over variants) integrated.
#[inline]
pub fn stepped(steps: u64) {
    STEPS_DONE.fetch_add(steps, Relaxed);
}

/// `variants` more variants finished.
#[inline]
pub fn finished(variants: u64) {
    VARIANTS_DONE.fetch_add(variants, Relaxed);
}

/// Work about to start: `variants` variants of `steps` variant-steps in all.
pub fn expect(variants: u64, steps: u64) {
    VARIANTS_EXPECTED.fetch_add(variants, Relaxed);
    STEPS_EXPECTED.fetch_add(steps, Relaxed);
}

/// The counters since the process started.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Counts {
    /// Variant-steps integrated.
    pub steps_done: u64,
    /// Variants finished.
    pub variants_done: u64,
    /// Variant-steps announced by [`expect`].
    pub steps_expected: u64,
    /// Variants announced by [`expect`].
    pub variants_expected: u64,
}

impl Counts {
    /// What happened since `earlier` (a snapshot of the same counters).
    pub fn since(self, earlier: Counts) -> Counts {
        Counts {
            steps_done: self.steps_done.saturating_sub(earlier.steps_done),
            variants_done: self.variants_done.saturating_sub(earlier.variants_done),
            steps_expected: self.steps_expected.saturating_sub(earlier.steps_expected),
            variants_expected: self
                .variants_expected
                .saturating_sub(earlier.variants_expected),
        }
    }
}

/// A snapshot of the counters.
pub fn counts() -> Counts {
    Counts {
        steps_done: STEPS_DONE.load(Relaxed),
        variants_done: VARIANTS_DONE.load(Relaxed),
        steps_expected: STEPS_EXPECTED.load(Relaxed),
        variants_expected: VARIANTS_EXPECTED.load(Relaxed),
    }
}
