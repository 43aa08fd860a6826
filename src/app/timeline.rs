//! The timeline: which displacement or instant of the run is on screen, and playback.

use super::DpnaApp;
use crate::render::scene::{Frame, FrameMode};
use crate::sim::Run;

/// Where the view is in the run, and whether the motion plays.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Timeline {
    /// Displacement on screen, m.
    pub displacement: usize,
    /// Time on the timeline, s.
    pub time: f64,
    /// Whether the view shows displacement m's planning or the motion at `time`.
    pub mode: FrameMode,
    /// The motion is playing.
    pub playing: bool,
    /// Playback speed, simulated seconds per second.
    pub speed: f32,
}

impl Default for Timeline {
    fn default() -> Self {
        Self {
            displacement: 0,
            time: 0.0,
            mode: FrameMode::Displacements,
            playing: false,
            speed: 1.0,
        }
    }
}

impl Timeline {
    /// The frame the view draws.
    pub fn frame(&self) -> Frame {
        match self.mode {
            FrameMode::Displacements => Frame::Displacement(self.displacement),
            FrameMode::Time => Frame::Time(self.time),
        }
    }

    /// Keeps the position inside `run` (after a replan).
    pub fn clamp(&mut self, run: &Run) {
        let n = run.displacements.len();
        self.displacement = self.displacement.min(n.saturating_sub(1));
        self.time = self.time.clamp(0.0, run.duration());
    }

    /// Shows displacement `m` of `run` (clamped), paused, at its time.
    pub fn go_to(&mut self, run: &Run, m: usize) {
        let n = run.displacements.len();
        self.displacement = m.min(n.saturating_sub(1));
        self.mode = FrameMode::Displacements;
        self.playing = false;
        if let Some(d) = run.displacements.get(self.displacement) {
            self.time = d.time;
        }
    }

    /// Starts (from the displacement on screen, or from 0 at the end) or pauses the motion.
    pub fn toggle_play(&mut self, run: &Run) {
        self.playing = !self.playing;
        if self.playing {
            if self.mode == FrameMode::Displacements
                && let Some(d) = run.displacements.get(self.displacement)
            {
                self.time = d.time;
            }
            if self.time >= run.duration() {
                self.time = 0.0;
            }
            self.mode = FrameMode::Time;
        }
    }

    /// Advances the playback clock by `dt` seconds of wall time; stops at the run's end.
    pub fn advance(&mut self, run: &Run, dt: f64) {
        if !self.playing {
            return;
        }
        self.time += dt * self.speed as f64;
        if self.time >= run.duration() {
            self.time = run.duration();
            self.playing = false;
        }
        self.sync_to_time(run);
    }

    /// Shows the motion at time `t`.
    pub fn seek(&mut self, run: &Run, t: f64) {
        self.time = t;
        self.mode = FrameMode::Time;
        self.sync_to_time(run);
    }

    /// Makes the displacement follow the time.
    pub fn sync_to_time(&mut self, run: &Run) {
        let i = run.sample_index_at(self.time);
        if let Some(s) = run.trajectory.get(i) {
            let n = run.displacements.len();
            self.displacement = (s.displacement as usize).min(n.saturating_sub(1));
        }
    }

    /// Whether the motion plays at a time after its start (a goal moved now replans from
    /// the robot's state).
    pub fn playing_motion(&self) -> bool {
        self.playing && self.mode == FrameMode::Time && self.time > 0.0
    }
}

/// The timeline bar: first / previous / play / next / last, the displacement and time
/// sliders, the playback speed and what the view shows.
pub(super) fn timeline_panel(app: &mut DpnaApp, ui: &mut egui::Ui) {
    egui::Panel::bottom("timeline")
        .frame(super::panel_frame(ui))
        .show(ui, |ui| {
            ui.add_space(2.0);
            ui.horizontal(|ui| {
                let n = app.run.displacements.len();
                if ui.button("|<").on_hover_text("First (Home)").clicked() {
                    app.go_to_displacement(0);
                }
                if ui
                    .button("< Prev")
                    .on_hover_text("Previous displacement (Left arrow)")
                    .clicked()
                {
                    app.go_to_displacement(app.timeline.displacement.saturating_sub(1));
                }
                let play = if app.timeline.playing {
                    "Pause"
                } else {
                    "Play"
                };
                if ui
                    .button(play)
                    .on_hover_text("Play the tracked motion (Space)")
                    .clicked()
                {
                    app.toggle_play();
                }
                if ui
                    .button("Next >")
                    .on_hover_text("Next displacement (Right arrow)")
                    .clicked()
                {
                    app.go_to_displacement(app.timeline.displacement + 1);
                }
                if ui.button(">|").on_hover_text("Last (End)").clicked() {
                    app.go_to_displacement(usize::MAX);
                }
                ui.separator();
                // The same "m / M" as the window title and the map's (M: the displacements
                // driven), so the three never read differently.
                ui.label(
                    egui::RichText::new(format!(
                        "m = {} / {}",
                        app.timeline.displacement,
                        app.run.displacement_count()
                    ))
                    .monospace()
                    .strong(),
                )
                .on_hover_text(format!(
                    "displacement m on screen, of M = {} driven (records 0 to {})",
                    app.run.displacement_count(),
                    n.saturating_sub(1)
                ));
                let mut m = app.timeline.displacement;
                let r = ui.add(
                    egui::Slider::new(&mut m, 0..=n.saturating_sub(1))
                        .show_value(false)
                        .text("displacement"),
                );
                if r.changed() {
                    app.go_to_displacement(m);
                }
                mark_decisions(app, ui, &r, n);
                if let Some(m) = decisions_menu(app, ui) {
                    app.go_to_displacement(m);
                }
                ui.separator();
                let mut t = app.timeline.time;
                let dur = app.run.duration().max(1e-6);
                let r = ui.add(
                    egui::Slider::new(&mut t, 0.0..=dur)
                        .show_value(false)
                        .text(format!("t = {:6.2} s", app.timeline.time)),
                );
                if r.changed() {
                    app.timeline.seek(&app.run, t);
                }
                ui.separator();
                ui.label("speed");
                ui.add(
                    egui::DragValue::new(&mut app.timeline.speed)
                        .range(0.1..=20.0)
                        .speed(0.05)
                        .suffix("×"),
                );
                ui.separator();
                if let Some(c) = app.run.contact {
                    ui.colored_label(
                        egui::Color32::from_rgb(200, 30, 30),
                        format!(
                            "collision at t = {:.2} s with {}",
                            c.time,
                            c.with.describe()
                        ),
                    );
                    ui.separator();
                }
                ui.label(match app.timeline.mode {
                    FrameMode::Displacements => "showing: planning of m",
                    FrameMode::Time => "showing: motion at t",
                });
            });
            ui.add_space(2.0);
        });
}

/// The displacements whose choice a rule beyond F's terms decided, or that a moving obstacle
/// cut short: `(m, what)`, in order. What the timeline's Decisions menu lists, so that a
/// lecturer can jump to "where the robot turns back".
pub fn decisive_displacements(run: &Run) -> Vec<(usize, &'static str)> {
    use crate::planner::{DecidedBy, MotionEnd};
    run.displacements
        .iter()
        .filter_map(|d| {
            let (_, by) = crate::planner::decision(d);
            match by {
                DecidedBy::RevisitPenalty
                | DecidedBy::EscapeRule
                | DecidedBy::Evasion
                | DecidedBy::MoverWait
                | DecidedBy::Route
                | DecidedBy::NothingSafe => Some((d.index, by.label())),
                _ if d.motion_end == MotionEnd::Replanned => {
                    Some((d.index, "cut short by a moving obstacle"))
                }
                _ => None,
            }
        })
        .collect()
}

/// Marks on the displacement slider's rail (no value shown: the rail is the slider's width):
/// an orange tick under every decisive displacement ([`decisive_displacements`]), so a
/// lecturer sees where the robot turns back before opening the Decisions menu.
fn mark_decisions(app: &DpnaApp, ui: &egui::Ui, slider: &egui::Response, n: usize) {
    if n < 2 {
        return;
    }
    let rect = slider.rect;
    let width = ui.spacing().slider_width.min(rect.width());
    // The handle's centre runs between half a handle from each end of the rail.
    let handle = rect.height() / 2.5;
    let (x0, x1) = (rect.left() + handle, rect.left() + width - handle);
    let painter = ui.painter();
    let color = egui::Color32::from_rgb(230, 120, 0);
    for &(m, _) in &app.decisions {
        let x = x0 + (x1 - x0) * m as f32 / (n - 1) as f32;
        painter.line_segment(
            [
                egui::pos2(x, rect.bottom() - 3.0),
                egui::pos2(x, rect.bottom() + 1.0),
            ],
            egui::Stroke::new(2.0, color),
        );
    }
}

/// The Decisions menu: every decisive displacement, each a jump there. Returns the one
/// clicked.
fn decisions_menu(app: &DpnaApp, ui: &mut egui::Ui) -> Option<usize> {
    let mut jump = None;
    ui.menu_button("Decisions", |ui| {
        let events = &app.decisions;
        if events.is_empty() {
            ui.label("None: every choice was F's own (the attraction, the repulsion, B or the goal in reach).");
        }
        for &(m, what) in events {
            if ui.button(format!("m = {m}: {what}")).clicked() {
                jump = Some(m);
                ui.close();
            }
        }
    })
    .response
    .on_hover_text("Jump to a displacement that a rule beyond F's terms decided");
    jump
}
