//! Following and stopping a long job from outside (the studio's background jobs, the CLI's
//! progress bars): a caller hands [`Control`] — an optional cancel flag and an optional progress
//! callback — to `prt::compute_with` or `bake::bake_with`, and the job checks the flag before
//! every vertex or texel, so a cancelled job returns its `Cancelled` error within one vertex's or
//! texel's work per thread, and reports the fraction done (weighted by the rays each phase
//! casts) about 200 times over a run ([`Tracker`]).
//!
//! Ground code: one control for every stage that runs long (docs/ARCHITECTURE.md, "Module map").

use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};

/// A caller's handle on a running job. The default follows nothing and never cancels.
#[derive(Clone, Copy, Default)]
pub struct Control<'a> {
    /// Set (by another thread) to stop the job.
    pub cancel: Option<&'a AtomicBool>,
    /// Called with the fraction done, 0–1, from the job's worker threads.
    pub progress: Option<&'a (dyn Fn(f32) + Sync)>,
}

impl Control<'_> {
    /// Whether the job was asked to stop.
    pub fn cancelled(&self) -> bool {
        self.cancel.is_some_and(|c| c.load(Ordering::Relaxed))
    }
}

/// Work accounting of one job: units are rays (a texel or vertex with `n` rays is `n`), done in
/// phases (a bake's layers, a transfer's shadowed pass and bounces).
pub struct Tracker<'a> {
    control: Control<'a>,
    /// Planned units of the whole job.
    total: u64,
    /// Units of the phases finished so far.
    finished: AtomicU64,
    /// Units done within the current phase.
    done: AtomicU64,
    /// The `done` at which progress is next reported.
    next_report: AtomicU64,
}

/// Reports per job.
const REPORTS: u64 = 200;

impl<'a> Tracker<'a> {
    /// A tracker for a job of `total` units.
    pub fn new(control: Control<'a>, total: u64) -> Tracker<'a> {
        Tracker {
            control,
            total: total.max(1),
            finished: AtomicU64::new(0),
            done: AtomicU64::new(0),
            next_report: AtomicU64::new(0),
        }
    }

    /// Whether to stop.
    pub fn cancelled(&self) -> bool {
        self.control.cancelled()
    }

    /// One item's `units` are done.
    pub fn add(&self, units: u64) {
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

    /// The job is finished (it may run fewer phases than planned, e.g. bounce iterations that
    /// converged): reports 1.
    pub fn finish(&self) {
        if let Some(report) = self.control.progress {
            report(1.0);
        }
    }

    /// A phase planned at `units` is finished (a sparse layer evaluates fewer texels than
    /// planned).
    pub fn phase_done(&self, units: u64) {
        let finished = self.finished.fetch_add(units, Ordering::Relaxed) + units;
        self.done.store(0, Ordering::Relaxed);
        self.next_report.store(finished, Ordering::Relaxed);
        if let Some(report) = self.control.progress {
            report((finished as f64 / self.total as f64).min(1.0) as f32);
        }
    }
}
