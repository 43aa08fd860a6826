//! Work off the UI thread: replans (latest request wins) and exports (with progress).
//!
//! A frame never blocks on either. A replan is started on a thread and the frame that asked
//! for it waits at most [`super::DpnaApp::replan_wait`] for the result, so a usual replan
//! (about 1 ms of planning on S1) still shows in the same frame; a longer one shows a spinner
//! and lands in a later frame, while the view keeps the previous run.
//!
//! In a browser (wasm32) there are no threads: the replan is a [`Simulation`] advanced one
//! displacement at a time for at most the frame's wait (at least [`WEB_SLICE`]), so a long
//! one is split over frames and the page stays responsive.

use std::sync::Arc;
#[cfg(not(target_arch = "wasm32"))]
use std::sync::Mutex;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
#[cfg(not(target_arch = "wasm32"))]
use std::sync::mpsc::RecvTimeoutError;
#[cfg(not(target_arch = "wasm32"))]
use std::sync::mpsc::channel;
use std::sync::mpsc::{Receiver, Sender};
use std::time::Duration;

use crate::sim::{Run, Simulation};

/// The nice value of the app's background threads (replans, exports): below the UI's, so
/// that a long replan yields the cores to the frames. On two cores a replan at the same
/// priority as the frame's threads stalled the software rasterizer's (frames of 180 ms
/// instead of 25 while S1 dynamic replanned, `--frame-stats`).
#[cfg(target_os = "linux")]
const BACKGROUND_NICE: libc::c_int = 10;

/// Lowers the calling thread's priority to [`BACKGROUND_NICE`] (Linux; elsewhere nothing).
/// A failure leaves it as it was: the work still runs, at the same priority as the UI.
#[cfg(not(target_arch = "wasm32"))]
fn lower_this_threads_priority() {
    #[cfg(target_os = "linux")]
    // SAFETY: setpriority takes plain integers and has no memory-safety preconditions. On
    // Linux, PRIO_PROCESS with `who` = 0 sets the nice value of the calling thread alone.
    unsafe {
        libc::setpriority(libc::PRIO_PROCESS, 0, BACKGROUND_NICE);
    }
}

#[cfg(not(target_arch = "wasm32"))]
/// Runs `work` on a thread named `name`, at a lower priority than the UI's; where no thread
/// can be started (the system is out of them), runs it here instead, so the work is never
/// lost.
fn spawn_or_run(name: &str, work: impl FnOnce() + Send + 'static) {
    let slot = Arc::new(Mutex::new(Some(work)));
    let theirs = Arc::clone(&slot);
    let take = |s: &Mutex<Option<_>>| s.lock().ok().and_then(|mut w| w.take());
    let started = std::thread::Builder::new()
        .name(name.to_owned())
        .spawn(move || {
            lower_this_threads_priority();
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

#[cfg(not(target_arch = "wasm32"))]
/// A job producing a new [`Run`].
pub(crate) type ReplanJob = Box<dyn FnOnce() -> Run + Send + 'static>;

/// One replan at a time on a background thread, plus the newest request waiting behind it.
#[cfg(not(target_arch = "wasm32"))]
#[derive(Default)]
pub(crate) struct Replanner {
    running: Option<Receiver<Run>>,
    queued: Option<ReplanJob>,
}

#[cfg(not(target_arch = "wasm32"))]
impl Replanner {
    /// Asks for the run of `sim` (driven to its end on the replan thread); a request still
    /// queued (not started) is replaced by it.
    pub(crate) fn request(&mut self, sim: Simulation) {
        self.request_job(Box::new(move || sim.run()));
    }

    /// Asks for `job`; a request still queued (not started) is replaced by it.
    fn request_job(&mut self, job: ReplanJob) {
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
        let deadline = web_time::Instant::now() + wait;
        loop {
            let rx = self.running.as_ref()?;
            let left = deadline.saturating_duration_since(web_time::Instant::now());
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

/// The least time a frame in a browser gives a replan in progress, even when it asked not to
/// wait: enough for a few displacements of the paper's worlds, short enough for 30 frames/s.
#[cfg(target_arch = "wasm32")]
pub(crate) const WEB_SLICE: Duration = Duration::from_millis(16);

/// The newest requested replan, advanced a slice per frame on the page's only thread.
#[cfg(target_arch = "wasm32")]
#[derive(Default)]
pub(crate) struct Replanner {
    running: Option<Simulation>,
}

#[cfg(target_arch = "wasm32")]
impl Replanner {
    /// Asks for the run of `sim`; one in progress is dropped (the newest request wins).
    pub(crate) fn request(&mut self, sim: Simulation) {
        self.running = Some(sim);
    }

    /// Whether a replan is in progress.
    pub(crate) fn busy(&self) -> bool {
        self.running.is_some()
    }

    /// Advances the replan for up to `wait` (at least [`WEB_SLICE`]); returns its run once
    /// it has ended.
    pub(crate) fn poll(&mut self, wait: Duration) -> Option<Run> {
        let sim = self.running.as_mut()?;
        let deadline = web_time::Instant::now() + wait.max(WEB_SLICE);
        while sim.step_displacement() {
            if web_time::Instant::now() >= deadline {
                return None;
            }
        }
        self.running.take().map(Simulation::finish)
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
    /// A job whose work reports into its `progress` and sends its outcome on the returned
    /// sender (in a browser, the page steps it a frame at a time).
    pub(crate) fn new(label: String, cancellable: bool) -> (Self, Sender<Result<String, String>>) {
        let (tx, result) = std::sync::mpsc::channel();
        let job = Self {
            label,
            cancellable,
            progress: Arc::new(Progress::default()),
            result,
        };
        (job, tx)
    }

    /// Runs `work` on a thread; it reports into the returned job's progress.
    #[cfg(not(target_arch = "wasm32"))]
    pub(crate) fn spawn(
        label: String,
        cancellable: bool,
        work: impl FnOnce(&Progress) -> Result<String, String> + Send + 'static,
    ) -> Self {
        let (job, tx) = Self::new(label, cancellable);
        let shared = Arc::clone(&job.progress);
        spawn_or_run("dpna export", move || {
            let _ = tx.send(work(&shared));
        });
        job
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
        r.request_job(Box::new(move || {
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
        r.request(crate::sim::Simulation::new(newer, PlannerKind::Dpna));
        r.request(crate::sim::Simulation::new(newest, PlannerKind::Dpna));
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

    /// Background work runs below the UI's priority (see [`BACKGROUND_NICE`]).
    #[cfg(target_os = "linux")]
    #[test]
    fn background_threads_run_below_the_uis_priority() {
        // SAFETY: getpriority takes plain integers; PRIO_PROCESS with 0 is this thread.
        let nice = || unsafe { libc::getpriority(libc::PRIO_PROCESS, 0) };
        let (tx, rx) = channel();
        spawn_or_run("dpna test", move || {
            let _ = tx.send(nice());
        });
        let theirs = rx.recv_timeout(Duration::from_secs(10)).unwrap();
        assert!(theirs >= BACKGROUND_NICE, "nice {theirs}");
        assert!(theirs > nice(), "the UI's thread keeps its own priority");
    }

    #[test]
    fn a_panicking_job_does_not_stall_the_queue() {
        let mut r = Replanner::default();
        r.request_job(Box::new(|| panic!("planner bug")));
        r.request(crate::sim::Simulation::new(world(), PlannerKind::Dpna));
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
