//! Work off the UI thread: replans (latest request wins) and exports (with progress).
//!
//! A frame never blocks on either. A replan is started on a thread and the frame that asked
//! for it waits at most [`super::DpnaApp::replan_wait`] for the result, so a usual replan
//! (about 1 ms of planning on S1) still shows in the same frame; a longer one shows a spinner
//! and lands in a later frame, while the view keeps the previous run.

use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::mpsc::{Receiver, RecvTimeoutError, channel};
use std::sync::{Arc, Mutex};
use std::time::Duration;

use crate::sim::Run;

/// Runs `work` on a thread named `name`; where no thread can be started (the system is out of
/// them), runs it here instead, so the work is never lost.
fn spawn_or_run(name: &str, work: impl FnOnce() + Send + 'static) {
    let slot = Arc::new(Mutex::new(Some(work)));
    let theirs = Arc::clone(&slot);
    let take = |s: &Mutex<Option<_>>| s.lock().ok().and_then(|mut w| w.take());
    let started = std::thread::Builder::new()
        .name(name.to_owned())
        .spawn(move || {
            if let Some(w) = take(&theirs) {
                w();
            }
        });
    if started.is_err()
        && let Some(w) = take(&slot)
    {
        w();
    }
}

/// A job producing a new [`Run`].
pub(crate) type ReplanJob = Box<dyn FnOnce() -> Run + Send + 'static>;

/// One replan at a time on a background thread, plus the newest request waiting behind it.
#[derive(Default)]
pub(crate) struct Replanner {
    running: Option<Receiver<Run>>,
    queued: Option<ReplanJob>,
}

impl Replanner {
    /// Asks for `job`; a request still queued (not started) is replaced by it.
    pub(crate) fn request(&mut self, job: ReplanJob) {
        if self.running.is_some() {
            self.queued = Some(job);
        } else {
            self.start(job);
        }
    }

    fn start(&mut self, job: ReplanJob) {
        let (tx, rx) = channel();
        spawn_or_run("dpna replan", move || {
            let _ = tx.send(job());
        });
        self.running = Some(rx);
    }

    /// Whether a replan is running or queued.
    pub(crate) fn busy(&self) -> bool {
        self.running.is_some() || self.queued.is_some()
    }

    /// Waits up to `wait` for the newest requested run. Returns it when it is ready and no
    /// newer request is queued (an older result is dropped, and the newer job started).
    pub(crate) fn poll(&mut self, wait: Duration) -> Option<Run> {
        let deadline = std::time::Instant::now() + wait;
        loop {
            let rx = self.running.as_ref()?;
            let left = deadline.saturating_duration_since(std::time::Instant::now());
            let run = match rx.recv_timeout(left) {
                Ok(run) => run,
                Err(RecvTimeoutError::Timeout) => return None,
                // The job panicked: nothing to show; a queued request still runs.
                Err(RecvTimeoutError::Disconnected) => {
                    self.running = None;
                    let job = self.queued.take()?;
                    self.start(job);
                    continue;
                }
            };
            self.running = None;
            match self.queued.take() {
                None => return Some(run),
                Some(job) => self.start(job),
            }
        }
    }
}

/// Progress of a background job, shared with its thread.
#[derive(Debug, Default)]
pub(crate) struct Progress {
    /// Steps done.
    pub done: AtomicUsize,
    /// Steps in all (0 until known).
    pub total: AtomicUsize,
    /// Set by the UI to ask the job to stop.
    pub cancel: AtomicBool,
}

impl Progress {
    /// Fraction done, 0..=1.
    pub(crate) fn fraction(&self) -> f32 {
        let total = self.total.load(Ordering::Relaxed);
        if total == 0 {
            0.0
        } else {
            self.done.load(Ordering::Relaxed) as f32 / total as f32
        }
    }
}

/// An export running on a background thread.
pub(crate) struct ExportJob {
    /// What it writes, for the status bar.
    pub label: String,
    /// It watches `progress.cancel` (the status bar offers Cancel).
    pub cancellable: bool,
    /// Shared progress and cancel flag.
    pub progress: Arc<Progress>,
    /// The outcome: a message for the status bar, or an error.
    pub result: Receiver<Result<String, String>>,
}

impl ExportJob {
    /// Runs `work` on a thread; it reports into the returned job's progress.
    pub(crate) fn spawn(
        label: String,
        cancellable: bool,
        work: impl FnOnce(&Progress) -> Result<String, String> + Send + 'static,
    ) -> Self {
        let progress = Arc::new(Progress::default());
        let (tx, result) = channel();
        let shared = Arc::clone(&progress);
        spawn_or_run("dpna export", move || {
            let _ = tx.send(work(&shared));
        });
        Self {
            label,
            cancellable,
            progress,
            result,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::planner::PlannerKind;
    use crate::sim::simulate;

    fn world() -> crate::world::World {
        super::super::DpnaApp::default_world()
    }

    #[test]
    fn newest_request_wins_and_older_results_are_dropped() {
        let mut r = Replanner::default();
        let w = world();
        let (tx, rx) = channel::<()>();
        // A first job that waits until told to finish.
        let slow = w.clone();
        r.request(Box::new(move || {
            let _ = rx.recv();
            simulate(&slow, PlannerKind::Dpna)
        }));
        let mut newer = w.clone();
        newer.name = "newer".into();
        let newest = {
            let mut n = w.clone();
            n.name = "newest".into();
            n
        };
        r.request(Box::new(move || simulate(&newer, PlannerKind::Dpna)));
        r.request(Box::new(move || simulate(&newest, PlannerKind::Dpna)));
        assert!(r.busy());
        assert!(
            r.poll(Duration::ZERO).is_none(),
            "the first job is still waiting"
        );
        tx.send(()).unwrap();
        let run = r
            .poll(Duration::from_secs(60))
            .expect("the newest run arrives");
        assert_eq!(run.world.name, "newest");
        assert!(!r.busy());
        assert!(r.poll(Duration::ZERO).is_none());
    }

    #[test]
    fn a_panicking_job_does_not_stall_the_queue() {
        let mut r = Replanner::default();
        r.request(Box::new(|| panic!("planner bug")));
        let w = world();
        r.request(Box::new(move || simulate(&w, PlannerKind::Dpna)));
        let run = r.poll(Duration::from_secs(60));
        assert!(run.is_some());
    }

    #[test]
    fn export_job_reports_progress_and_result() {
        let job = ExportJob::spawn("test".into(), false, |p| {
            p.total.store(4, Ordering::Relaxed);
            p.done.store(4, Ordering::Relaxed);
            Ok("done".into())
        });
        let out = job.result.recv_timeout(Duration::from_secs(10)).unwrap();
        assert_eq!(out, Ok("done".into()));
        assert_eq!(job.progress.fraction(), 1.0);
    }
}
