//! The split view (V): two runs side by side, stepped together. The left half is the run
//! being edited, with every tool; the right half is the run it is compared with: the
//! previous run (before the last edit or parameter change, the ghost's run), or the same
//! world planned by another planner (recomputed after every edit, on its own worker). Both
//! halves share one camera (a pan or zoom in either moves both) and show the same moment
//! ([`same_moment`]: displacement m, or against a classic planner's control periods the one
//! under way at m's time; or the same time t), each clamped to its own run; each has its own
//! numbers above it: M, path length, time and status, and for the displacement on screen
//! u_lo, F, r_d and N.

use egui::{Rect, RichText, Sense, UiBuilder};
use glam::Vec2;

use super::{DpnaApp, FrameMode, worker};
use crate::planner::PlannerKind;
use crate::render::scene::{Frame, Layers, build_scene_with};
use crate::sim::{Run, Simulation};

/// What the right half of the split view shows.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CompareWith {
    /// The run before the last edit or parameter change (the ghost's run).
    Previous,
    /// The same world planned by another planner.
    Planner(PlannerKind),
}

impl CompareWith {
    /// How the picker names it.
    pub fn label(self) -> String {
        match self {
            CompareWith::Previous => "the previous run".to_owned(),
            CompareWith::Planner(k) => format!("{} on this world", k.label()),
        }
    }
}

/// The split view's state: what is compared, and the other planner's run.
pub struct Split {
    /// What the right half shows.
    pub with: CompareWith,
    /// The other planner's run of the world on screen (None while it is computed, and when
    /// comparing with the previous run).
    pub(crate) run: Option<Run>,
    /// Computes `run` off the UI thread.
    worker: worker::Replanner,
    /// The world `run` is (being) planned for: a replan of the same world (a switch of the
    /// left half's planner) asks nothing new.
    planned_for: Option<crate::world::World>,
}

impl std::fmt::Debug for Split {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Split")
            .field("with", &self.with)
            .field("run", &self.run.as_ref().map(|r| r.planner))
            .finish_non_exhaustive()
    }
}

impl Split {
    /// A split view comparing with `with`.
    pub(crate) fn new(with: CompareWith) -> Self {
        Self {
            with,
            run: None,
            worker: worker::Replanner::default(),
            planned_for: None,
        }
    }

    /// Asks for the other planner's run of `world` (nothing to do for the previous run, or
    /// when it is the world already asked for).
    pub(crate) fn request(&mut self, world: &crate::world::World) {
        if let CompareWith::Planner(k) = self.with
            && self.planned_for.as_ref() != Some(world)
        {
            self.planned_for = Some(world.clone());
            self.worker.request(Simulation::new(world.clone(), k));
        }
    }

    /// Takes the other planner's run when it is ready, waiting up to `wait`.
    pub(crate) fn poll(&mut self, wait: std::time::Duration) {
        if let Some(run) = self.worker.poll(wait) {
            self.run = Some(run);
        }
    }

    /// Whether the other run is being computed.
    pub fn busy(&self) -> bool {
        self.worker.busy()
    }
}

impl DpnaApp {
    /// Turns the split view on, comparing with `with`, or off (`None`).
    pub fn set_split(&mut self, with: Option<CompareWith>) {
        self.split = with.map(|w| {
            let mut s = Split::new(w);
            s.request(&self.world);
            s.poll(self.replan_wait);
            s
        });
        self.fit_request = true;
    }

    /// The run the split view's right half shows, when there is one to show.
    pub fn split_run(&self) -> Option<&Run> {
        let split = self.split.as_ref()?;
        match split.with {
            CompareWith::Previous => self.ghost.as_ref(),
            CompareWith::Planner(_) => split.run.as_ref(),
        }
    }
}

/// `frame` of `run` as the same moment of `other`. Between DPNA and DPNA-GA (or two runs of
/// one planner), displacement m is displacement m: both plan one local objective per
/// displacement. A classic planner's "displacements" are its control periods, many more and
/// shorter: against one, displacement m of `run` is the last of `other`'s that began by the
/// time m did. A time is the same time. Each is clamped to `other`.
pub fn same_moment(frame: Frame, run: &Run, other: &Run) -> Frame {
    let last = other.displacements.len().saturating_sub(1);
    match frame {
        Frame::Displacement(m)
            if run.planner.classic().is_some() != other.planner.classic().is_some() =>
        {
            let t = run.displacements.get(m).map_or(0.0, |d| d.time);
            let began = other.displacements.partition_point(|d| d.time <= t);
            Frame::Displacement(began.saturating_sub(1).min(last))
        }
        Frame::Displacement(m) => Frame::Displacement(m.min(last)),
        Frame::Time(t) => Frame::Time(t.clamp(0.0, other.duration())),
    }
}

/// The numbers above one half: the run's, then the displacement's (or the time's) on screen.
pub fn run_numbers(run: &Run, frame: Frame) -> [String; 2] {
    let units = run.world.units.as_deref().unwrap_or("units");
    let overall = format!(
        "{}: M = {}, {:.2} {units}, {:.2} s, {}",
        run.planner.label(),
        run.displacement_count(),
        crate::metrics::path_length(run),
        run.duration(),
        run.status.name()
    );
    let here = match frame {
        Frame::Displacement(m) => match run.displacements.get(m) {
            Some(d) => match d.chosen_candidate() {
                Some(c) => format!(
                    "m = {m}: u_lo = ({:.2}, {:.2}), F = {}, r_d = {:.2}, N = {}",
                    c.point.x,
                    c.point.y,
                    super::view::fmt_f(c.terms.f),
                    d.search_radius,
                    d.candidates.len()
                ),
                None => format!("m = {m}: no u_lo (every F infinite)"),
            },
            None => format!("m = {m}: not in this run"),
        },
        Frame::Time(t) => format!("t = {t:.2} s"),
    };
    [overall, here]
}

/// The split view in `ui`'s space: the run being edited on the left (every tool), the run
/// compared with on the right.
pub(super) fn split_view(app: &mut DpnaApp, ui: &mut egui::Ui) {
    let rect = ui.available_rect_before_wrap();
    let gap = 4.0;
    let half = (rect.width() - gap) / 2.0;
    let left = Rect::from_min_size(rect.min, egui::vec2(half, rect.height()));
    let right = Rect::from_min_size(
        egui::pos2(left.max.x + gap, rect.min.y),
        egui::vec2(half, rect.height()),
    );
    let frame = app.scene_frame();
    // Taken before the compared run is moved out of the app (the split view's layers).
    let layers = app.shown_layers();
    let mut left_ui = ui.new_child(UiBuilder::new().max_rect(left).id_salt("split_left"));
    header(&mut left_ui, Some(&app.run), frame, None);
    super::view::world_view(app, &mut left_ui);

    // The compared run is moved out of the app while it is drawn (no copy of it), then put
    // back.
    let split = app.split.take();
    let ghost = app.ghost.take();
    let mut with = split.as_ref().map(|s| s.with);
    let run = match with {
        Some(CompareWith::Previous) => ghost.as_ref(),
        Some(CompareWith::Planner(_)) => split.as_ref().and_then(|s| s.run.as_ref()),
        None => None,
    };
    let mut right_ui = ui.new_child(UiBuilder::new().max_rect(right).id_salt("split_right"));
    match run {
        Some(run) => {
            let moment = same_moment(frame, &app.run, run);
            header(&mut right_ui, Some(run), moment, Some(&mut with));
            other_view(app, &mut right_ui, run, moment, layers);
        }
        None if split.as_ref().is_some_and(Split::busy) => {
            picker(&mut right_ui, &mut with);
            right_ui.spinner();
        }
        None => header(&mut right_ui, None, frame, Some(&mut with)),
    }
    let changed = with != split.as_ref().map(|s| s.with);
    app.ghost = ghost;
    app.split = split;
    if changed {
        app.set_split(with);
    }
    ui.painter().vline(
        left.max.x + gap / 2.0,
        rect.y_range(),
        ui.visuals().widgets.noninteractive.bg_stroke,
    );
}

/// The picker of what the right half compares with.
fn picker(ui: &mut egui::Ui, with: &mut Option<CompareWith>) {
    ui.horizontal(|ui| {
        let name = ui.label("Compare with").id;
        let current = with.map(CompareWith::label).unwrap_or_default();
        egui::ComboBox::from_id_salt("split_with")
            .selected_text(current)
            .show_ui(ui, |ui| {
                let choices = std::iter::once(CompareWith::Previous)
                    .chain(PlannerKind::ALL.into_iter().map(CompareWith::Planner));
                for c in choices {
                    ui.selectable_value(with, Some(c), c.label());
                }
            })
            .response
            .labelled_by(name);
        if ui
            .small_button("Close")
            .on_hover_text("One view again (V)")
            .clicked()
        {
            *with = None;
        }
    });
}

/// The height of each half's header, points: the same on both sides, so that the two maps
/// have one size and the shared camera lines them up.
const HEADER_HEIGHT: f32 = 58.0;

/// One half's numbers (and, on the right, the picker), in [`HEADER_HEIGHT`]; a line too long
/// for the half is cut, whole on hover.
fn header(
    ui: &mut egui::Ui,
    run: Option<&Run>,
    frame: Frame,
    with: Option<&mut Option<CompareWith>>,
) {
    let top = ui.cursor().top();
    if let Some(with) = with {
        picker(ui, with);
    } else {
        ui.horizontal(|ui| {
            ui.add_space(2.0);
            ui.label(RichText::new("This run").strong());
            ui.weak("(the one you edit)");
        });
    }
    match run {
        Some(run) => {
            for line in run_numbers(run, frame) {
                ui.add(egui::Label::new(RichText::new(line).small()).truncate());
            }
        }
        None => {
            ui.add(egui::Label::new(
                "No previous run yet: edit the world or change a parameter, and the run \
                 before the change shows here.",
            ));
        }
    }
    let used = ui.cursor().top() - top;
    ui.add_space((HEADER_HEIGHT - used).max(0.0));
}

/// The right half's scene: `run` at `frame` with `layers`, through the shared camera; a drag
/// pans and the wheel zooms both halves.
fn other_view(app: &mut DpnaApp, ui: &mut egui::Ui, run: &Run, frame: Frame, layers: Layers) {
    let rect = ui.available_rect_before_wrap();
    let response = ui.allocate_rect(rect, Sense::click_and_drag());
    let ppp = ui.ctx().pixels_per_point();
    let size_px = Vec2::new(rect.width() * ppp, rect.height() * ppp).max(Vec2::ONE);
    let Some(mut cam) = app.camera else {
        return;
    };
    cam.viewport = size_px;
    super::view::zoom_and_pan(ui, &response, rect, &mut cam, response.dragged());
    if let Some(c) = app.camera.as_mut() {
        // The left half keeps its own viewport size.
        *c = crate::render::Camera2D {
            viewport: c.viewport,
            ..cam
        };
    }
    let mut options = app.scene_options(cam, app.ui_scale);
    // The ghost is the previous run itself when comparing with it: not drawn twice.
    options.ghost = None;
    let scene = build_scene_with(run, frame, layers, size_px, &options);
    super::view::paint_scene(&ui.painter_at(rect), rect, scene, cam);
    if app.timeline.mode == FrameMode::Time && response.hovered() {
        response.on_hover_text("the same time as the left half");
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::simulate;

    /// DPNA against DWA: displacement m is DWA's control period under way at m's time;
    /// DPNA against DPNA-GA: displacement m is m.
    #[test]
    fn the_same_moment_is_the_same_time_against_a_classic_planner() {
        let world = DpnaApp::default_world();
        let dpna = simulate(&world, PlannerKind::Dpna);
        let dwa = simulate(&world, PlannerKind::Dwa);
        let ga = simulate(&world, PlannerKind::DpnaGa);
        // The one under way: began by then, and the next one (if any) after.
        let under_way = |from: &Run, m: usize, to: &Run| {
            let Frame::Displacement(k) = same_moment(Frame::Displacement(m), from, to) else {
                panic!("a displacement");
            };
            let t = from.displacements[m].time;
            assert!(to.displacements[k].time <= t, "began by then");
            assert!(
                to.displacements.get(k + 1).is_none_or(|d| d.time > t),
                "the last one"
            );
            k
        };
        for m in 0..dpna.displacements.len() {
            under_way(&dpna, m, &dwa);
        }
        for k in 0..dwa.displacements.len() {
            under_way(&dwa, k, &dpna);
        }
        assert!(
            under_way(&dpna, 2, &dwa) > 2,
            "DWA's periods are shorter than displacements"
        );
        assert_eq!(
            same_moment(Frame::Displacement(5), &dpna, &ga),
            Frame::Displacement(5)
        );
        assert_eq!(
            same_moment(Frame::Displacement(10_000), &dpna, &ga),
            Frame::Displacement(ga.displacements.len() - 1)
        );
        assert_eq!(
            same_moment(Frame::Time(1e9), &dpna, &dwa),
            Frame::Time(dwa.duration())
        );
    }
}
