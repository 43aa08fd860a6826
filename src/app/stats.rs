//! `dpna gui WORLD --frame-stats N`: a scripted session that measures the application's frame
//! time in its real window. Every layer is on, the field included; each frame steps to the next
//! displacement (so every frame draws a new scene), and every 8th frame also edits the world
//! (an obstacle moves by 0.1 world units, then back), which replans. After N measured frames
//! it prints the figures and closes.
//!
//! The frame time is the interval between the starts of consecutive frames while the app
//! repaints continuously without vsync: the UI, the scene, egui's tessellation, rendering and
//! presentation, everything a user waits for.
//!
//! With `--bare` the same window draws nothing at all (egui-wgpu still clears and presents
//! it): the floor of the machine, against which the app's figures can be read.

use web_time::Instant;

use super::DpnaApp;
use crate::render::scene::Layers;

/// Frames run before measuring (shader compilation, first layouts).
const WARM_UP: usize = 20;
/// Every this many frames, an edit (and so a replan) happens.
const EDIT_EVERY: usize = 8;

/// What `dpna gui --frame-stats N [--bare]` asks for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct FrameStatsOptions {
    /// Frames to measure (after a warm-up).
    pub frames: usize,
    /// Measure an empty window instead of the app.
    pub bare: bool,
}

/// One measured frame.
#[derive(Debug, Clone, Copy, Default)]
struct Sample {
    /// From this frame's start to the next one's, ms.
    interval_ms: f64,
    /// Time spent in the app's `ui` (including the replan when there was one), ms.
    ui_ms: f64,
    /// The frame replanned after an edit.
    replanned: bool,
    /// That replan's run was on screen by the end of the same frame.
    replan_in_frame: bool,
    /// A replan was still running on its thread when the frame's `ui` ended.
    replan_running: bool,
    /// The displacement the frame showed.
    displacement: usize,
}

/// State of a `--frame-stats` session.
#[derive(Debug)]
pub struct FrameStats {
    target: usize,
    frame: usize,
    last_start: Option<(Instant, Sample)>,
    samples: Vec<Sample>,
    nudged: bool,
    adapter: String,
    /// Measure an empty window instead of the app (see the module docs).
    pub bare: bool,
}

/// The figures of a finished session.
#[derive(Debug, Clone, PartialEq)]
pub struct FrameReport {
    /// Measured frames.
    pub frames: usize,
    /// Median frame time, ms.
    pub median_ms: f64,
    /// 95th percentile frame time, ms.
    pub p95_ms: f64,
    /// Median time in `ui`, ms.
    pub ui_median_ms: f64,
    /// Frames that replanned.
    pub replans: usize,
    /// Median frame time of the frames that replanned, ms.
    pub replan_median_ms: f64,
    /// Slowest frame that replanned, ms.
    pub replan_max_ms: f64,
    /// Edits whose new plan was on screen in the frame of the edit.
    pub replans_in_frame: usize,
    /// Frames slower than twice the median (the stalls a projector shows).
    pub stalls: usize,
    /// Of those, the frames whose `ui` alone took more than the median frame.
    pub stalls_in_ui: usize,
    /// Of those, the frames that ended with a replan running on its thread.
    pub stalls_with_replan: usize,
    /// The displacements those frames showed (each once, in order).
    pub stall_displacements: Vec<usize>,
}

fn percentile(v: &[f64], q: f64) -> f64 {
    if v.is_empty() {
        return f64::NAN;
    }
    let mut v = v.to_vec();
    v.sort_by(f64::total_cmp);
    v[((v.len() - 1) as f64 * q).round() as usize]
}

impl FrameStats {
    /// A session that measures `frames` frames on the adapter named `adapter`; `bare`: of
    /// an empty window.
    pub fn new(frames: usize, adapter: String, bare: bool) -> Self {
        Self {
            target: frames.max(1),
            frame: 0,
            last_start: None,
            samples: Vec::new(),
            nudged: false,
            adapter,
            bare,
        }
    }

    /// Whether every frame has been measured.
    pub fn done(&self) -> bool {
        self.samples.len() >= self.target
    }

    /// Runs the script for this frame and records the previous one; returns whether this
    /// frame edits the world.
    pub fn begin_frame(&mut self, app: &mut DpnaApp) -> (Instant, bool) {
        let now = self.next_frame();
        app.layers = Layers::all();
        app.timeline.mode = super::FrameMode::Displacements;
        let n = app.run.displacements.len().max(1);
        app.go_to_displacement((app.timeline.displacement + 1) % n);
        let edit = self.frame.is_multiple_of(EDIT_EVERY) && !app.world.obstacles.is_empty();
        if edit {
            let mut w = app.world.clone();
            let dx = if self.nudged { -0.1 } else { 0.1 };
            self.nudged = !self.nudged;
            w.obstacles[0] = w.obstacles[0].translated(glam::Vec2::new(dx, 0.0));
            app.apply_edit(w, None);
        }
        (now, edit)
    }

    /// Records the previous frame of a bare session (this one draws nothing).
    pub fn bare_frame(&mut self) {
        let now = self.next_frame();
        self.last_start = Some((now, Sample::default()));
    }

    /// Starts a frame: records the previous one (after the warm-up); returns the time now.
    fn next_frame(&mut self) -> Instant {
        let now = Instant::now();
        if let Some((start, sample)) = self.last_start.take()
            && self.frame > WARM_UP
        {
            self.samples.push(Sample {
                interval_ms: (now - start).as_secs_f64() * 1e3,
                ..sample
            });
        }
        self.frame += 1;
        now
    }

    /// Records how long this frame's `ui` took, and whether its replan (if it edited) is
    /// already on screen.
    pub fn end_frame(&mut self, app: &DpnaApp, start: Instant, edited: bool) {
        let ui_ms = start.elapsed().as_secs_f64() * 1e3;
        self.last_start = Some((
            start,
            Sample {
                ui_ms,
                replanned: edited,
                replan_in_frame: edited && !app.replanning(),
                replan_running: app.replanning(),
                displacement: app.timeline.displacement,
                ..Sample::default()
            },
        ));
    }

    /// The figures so far.
    pub fn report(&self) -> FrameReport {
        let all: Vec<f64> = self.samples.iter().map(|s| s.interval_ms).collect();
        let ui: Vec<f64> = self.samples.iter().map(|s| s.ui_ms).collect();
        let replan: Vec<f64> = self
            .samples
            .iter()
            .filter(|s| s.replanned)
            .map(|s| s.interval_ms)
            .collect();
        let median_ms = percentile(&all, 0.5);
        let stalls: Vec<&Sample> = self
            .samples
            .iter()
            .filter(|s| s.interval_ms > 2.0 * median_ms)
            .collect();
        FrameReport {
            frames: all.len(),
            median_ms,
            p95_ms: percentile(&all, 0.95),
            ui_median_ms: percentile(&ui, 0.5),
            replans: replan.len(),
            replan_median_ms: percentile(&replan, 0.5),
            replan_max_ms: replan.iter().copied().fold(f64::NAN, f64::max),
            replans_in_frame: self.samples.iter().filter(|s| s.replan_in_frame).count(),
            stalls: stalls.len(),
            stalls_in_ui: stalls.iter().filter(|s| s.ui_ms > median_ms).count(),
            stalls_with_replan: stalls.iter().filter(|s| s.replan_running).count(),
            stall_displacements: {
                let mut m: Vec<usize> = stalls.iter().map(|s| s.displacement).collect();
                m.sort_unstable();
                m.dedup();
                m
            },
        }
    }

    /// One line for the terminal.
    pub fn summary(&self, world: &str, size: egui::Vec2) -> String {
        let r = self.report();
        if self.bare {
            return format!(
                "frame-stats: empty {}x{} window (nothing drawn, cleared and presented), {} \
                 frames on {}: frame time median {:.1} ms, p95 {:.1} ms",
                size.x.round(),
                size.y.round(),
                r.frames,
                self.adapter,
                r.median_ms,
                r.p95_ms
            );
        }
        format!(
            "frame-stats: {world}, {}x{} window, every layer, {} frames on {}: frame time median \
             {:.1} ms, p95 {:.1} ms (ui {:.1} ms); {} frames with an edit and replan: median \
             {:.1} ms, max {:.1} ms, new plan on screen in the same frame for {} of them; {} \
             frames over twice the median ({} with ui over the median, {} with a replan \
             running; at m = {:?})",
            size.x.round(),
            size.y.round(),
            r.frames,
            self.adapter,
            r.median_ms,
            r.p95_ms,
            r.ui_median_ms,
            r.replans,
            r.replan_median_ms,
            r.replan_max_ms,
            r.replans_in_frame,
            r.stalls,
            r.stalls_in_ui,
            r.stalls_with_replan,
            r.stall_displacements
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn percentiles() {
        let v = [5.0, 1.0, 3.0, 2.0, 4.0];
        assert_eq!(percentile(&v, 0.5), 3.0);
        assert_eq!(percentile(&v, 0.95), 5.0);
        assert!(percentile(&[], 0.5).is_nan());
    }

    #[test]
    fn script_steps_and_edits() {
        let mut app = DpnaApp::new(DpnaApp::default_world(), None, None);
        let before = app.world.obstacles[0].clone();
        let mut s = FrameStats::new(3, "test".into(), false);
        let mut edits = 0;
        // Run on to an even number of edits, so that they cancel out.
        while !s.done() || edits % 2 == 1 {
            let (t, e) = s.begin_frame(&mut app);
            edits += usize::from(e);
            s.end_frame(&app, t, e);
        }
        assert!(s.report().frames >= 3);
        assert!(edits >= 2 && app.layers == Layers::all());
        // Edits come in pairs that cancel out (a 0.1 unit move and back: exact in f32 for
        // S1's coordinates, checked here).
        assert_eq!(
            format!("{:?}", app.world.obstacles[0]),
            format!("{before:?}")
        );
    }
}
