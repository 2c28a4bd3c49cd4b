//! Following and stopping a bake from outside (the studio's background jobs): a caller hands
//! [`BakeControl`] — an optional cancel flag and an optional progress callback — and the baker
//! checks the flag before every texel of every layer, so a cancelled bake returns
//! [`super::BakeError::Cancelled`] within one texel's work per thread, and reports the fraction
//! done (weighted by the rays each layer casts) about 200 times over a bake.

use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};

/// A caller's handle on a running bake. The default follows nothing and never cancels.
#[derive(Clone, Copy, Default)]
pub struct BakeControl<'a> {
    /// Set (by another thread) to stop the bake.
    pub cancel: Option<&'a AtomicBool>,
    /// Called with the fraction done, 0–1, from the baker's worker threads.
    pub progress: Option<&'a (dyn Fn(f32) + Sync)>,
}

impl BakeControl<'_> {
    /// Whether the bake was asked to stop.
    pub fn cancelled(&self) -> bool {
        self.cancel.is_some_and(|c| c.load(Ordering::Relaxed))
    }
}

/// Work accounting of one bake: units are rays (a texel of a layer with `n` samples is `n`).
pub(super) struct Tracker<'a> {
    control: BakeControl<'a>,
    /// Planned units of the whole bake.
    total: u64,
    /// Units of the layers finished so far.
    finished: AtomicU64,
    /// Units done within the current layer.
    done: AtomicU64,
    /// The `done` at which progress is next reported.
    next_report: AtomicU64,
}

/// Reports per bake.
const REPORTS: u64 = 200;

impl<'a> Tracker<'a> {
    /// A tracker for a bake of `total` units.
    pub(super) fn new(control: BakeControl<'a>, total: u64) -> Tracker<'a> {
        Tracker {
            control,
            total: total.max(1),
            finished: AtomicU64::new(0),
            done: AtomicU64::new(0),
            next_report: AtomicU64::new(0),
        }
    }

    /// Whether to stop.
    pub(super) fn cancelled(&self) -> bool {
        self.control.cancelled()
    }

    /// One texel's `units` are done.
    pub(super) fn add(&self, units: u64) {
        let Some(report) = self.control.progress else {
            return;
        };
        let done = self.done.fetch_add(units, Ordering::Relaxed) + units;
        let next = self.next_report.load(Ordering::Relaxed);
        let finished = self.finished.load(Ordering::Relaxed);
        if finished + done >= next
            && self
                .next_report
                .compare_exchange(
                    next,
                    next + self.total / REPORTS,
                    Ordering::Relaxed,
                    Ordering::Relaxed,
                )
                .is_ok()
        {
            report(((finished + done) as f64 / self.total as f64).min(1.0) as f32);
        }
    }

    /// The bake is finished (it may run fewer bounce iterations than planned): reports 1.
    pub(super) fn finish(&self) {
        if let Some(report) = self.control.progress {
            report(1.0);
        }
    }

    /// A layer planned at `units` is finished (sparse layers evaluate fewer texels than planned).
    pub(super) fn layer_done(&self, units: u64) {
        let finished = self.finished.fetch_add(units, Ordering::Relaxed) + units;
        self.done.store(0, Ordering::Relaxed);
        self.next_report.store(finished, Ordering::Relaxed);
        if let Some(report) = self.control.progress {
            report((finished as f64 / self.total as f64).min(1.0) as f32);
        }
    }
}
