//! The interactive desktop application (feature `gui`): a world view drawn by the shared
//! [`crate::render::Renderer`] inside an egui paint callback, a timeline over the run, an
//! inspector of the displacement on screen, the parameters, editing tools with undo, files,
//! plots and a teaching panel.
//!
//! Frames: the world is y up in world units; the view's [`Camera2D`] maps it to physical
//! pixels (y down) of the view rectangle; egui points are pixels / `pixels_per_point`.
//!
//! Stepping through a run is indexing into the [`Run`]: any edit replans at once with
//! [`simulate`] (milliseconds for the paper's worlds).

pub mod actions;
mod classic_teach;
mod files;
pub mod history;
mod panels;
mod plots;
pub mod predict;
pub mod split;
mod stats;
pub use stats::FrameStatsOptions;
mod teach;
pub mod timeline;
mod view;
#[cfg(target_arch = "wasm32")]
pub mod web;
mod worker;

use std::path::PathBuf;

use glam::Vec2;

use actions::Menu;
use history::EditHistory;
use timeline::Timeline;

use crate::planner::PlannerKind;
use crate::render::Camera2D;
use crate::render::scene::{Frame, FrameMode, Layer, Layers};
use crate::sim::{Run, Simulation, replan_from, simulate};
use crate::world::{World, WorldError, parse_world, world_to_toml};

#[cfg(not(target_arch = "wasm32"))]
pub use files::export_dir;
pub use files::{ExportSettings, recovery_path};
pub use timeline::decisive_displacements;

/// The built-in default world (the paper's S1).
pub const DEFAULT_WORLD: &str = crate::world::examples::S1;

/// The application id used for eframe's storage directory.
pub const APP_ID: &str = "dpna";

/// Editing and navigation tools of the world view.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum Tool {
    /// Click an obstacle or a candidate to select it.
    Select,
    /// Drag to pan the view.
    Pan,
    /// Drag a rectangle obstacle.
    Rect,
    /// Drag a circle obstacle from its centre.
    Circle,
    /// Click the corners of a polygon obstacle; Enter or double-click closes it.
    Polygon,
    /// Click or drag to place the start.
    Start,
    /// Click or drag to place the (final) goal.
    Goal,
}

impl Tool {
    /// Every tool, in toolbar order.
    pub const ALL: [Tool; 7] = [
        Tool::Select,
        Tool::Pan,
        Tool::Rect,
        Tool::Circle,
        Tool::Polygon,
        Tool::Start,
        Tool::Goal,
    ];

    /// Label shown in the toolbar.
    pub fn label(self) -> &'static str {
        match self {
            Tool::Select => "Select",
            Tool::Pan => "Pan",
            Tool::Rect => "Rect",
            Tool::Circle => "Circle",
            Tool::Polygon => "Polygon",
            Tool::Start => "Start",
            Tool::Goal => "Goal",
        }
    }

    /// Keyboard shortcut of the tool.
    pub fn key(self) -> egui::Key {
        match self {
            Tool::Select => egui::Key::S,
            Tool::Pan => egui::Key::H,
            Tool::Rect => egui::Key::R,
            Tool::Circle => egui::Key::C,
            Tool::Polygon => egui::Key::P,
            Tool::Start => egui::Key::B,
            Tool::Goal => egui::Key::G,
        }
    }
}

/// Which panel the right-hand column shows.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum SideTab {
    /// Figures of the displacement and the candidate table.
    Inspector,
    /// Planner, controller and robot parameters.
    Parameters,
    /// Plain-language explanation with the paper's equations.
    Teach,
}

/// An action that would lose unsaved changes and waits for the user's answer.
#[derive(Debug, Clone, PartialEq)]
pub enum Pending {
    /// Start a new, empty world.
    New,
    /// Open this file.
    Open(PathBuf),
    /// Open this world (an example, a share link, a file picked or dropped in a browser), at
    /// this displacement when one is given.
    Load(Box<World>, Option<usize>),
    /// Show the open-path dialog.
    OpenDialog,
    /// Close the window.
    Quit,
}

/// What the path dialog is for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PathPurpose {
    /// Open a world file.
    Open,
    /// Save the world (Save As).
    Save,
    /// Export the view as a PNG.
    ExportPng,
    /// Export the run's motion as an animated GIF.
    ExportGif,
}

/// What is kept between sessions with eframe's storage.
#[derive(Debug, Clone, serde::Serialize, serde::Deserialize)]
#[serde(default)]
pub struct Persisted {
    /// Names of the layers switched on.
    pub layers: Vec<String>,
    /// The world file last opened or saved.
    pub last_path: Option<PathBuf>,
    /// The planner in use.
    pub planner: String,
    /// Playback speed (simulated seconds per second).
    pub speed: f32,
    /// Right-hand panel tab.
    pub tab: SideTab,
    /// Whether the plots panel is shown.
    pub show_plots: bool,
    /// Whether the plots are popped out into a window of their own.
    pub plots_window: bool,
    /// The plots it shows ([`crate::curves::TimePlot::id`]s).
    pub plots_shown: Vec<String>,
    /// Tool in use.
    pub tool: Tool,
    /// In a browser, which has no files: the world on screen, as TOML.
    pub last_world: Option<String>,
    /// Whether that world had changes not saved (downloaded).
    pub last_world_dirty: bool,
    /// In a browser: the displacement shown, reopened with that world (a link's own `m`
    /// wins).
    pub last_displacement: Option<usize>,
    /// Every layer this version knew when it saved `layers`: a layer added since is shown
    /// as its default says (empty: saved before this list, by a version without the planner
    /// and ghost layers).
    pub known_layers: Vec<String>,
    /// The projector scale of every text, the map's included ([`DpnaApp::ui_scale`]).
    pub ui_scale: f32,
    /// The dark theme (else the light one).
    pub dark: bool,
}

impl Default for Persisted {
    fn default() -> Self {
        Self {
            layers: layer_names(Layers::displacement_default()),
            last_path: None,
            planner: PlannerKind::Dpna.name().to_owned(),
            speed: 1.0,
            tab: SideTab::Inspector,
            show_plots: true,
            plots_window: false,
            plots_shown: plots::default_shown(),
            tool: Tool::Select,
            last_world: None,
            last_world_dirty: false,
            last_displacement: None,
            known_layers: Vec::new(),
            ui_scale: 1.0,
            dark: true,
        }
    }
}

/// A projector scale within 0.5 to 3 (1 when not a number).
pub(crate) fn clamp_scale(s: f32) -> f32 {
    if s.is_finite() {
        s.clamp(0.5, 3.0)
    } else {
        1.0
    }
}

fn layer_names(layers: Layers) -> Vec<String> {
    Layer::ALL
        .iter()
        .filter(|l| layers.has(**l))
        .map(|l| l.name().to_owned())
        .collect()
}

fn layers_from_names(names: &[String]) -> Layers {
    Layer::ALL
        .iter()
        .filter(|l| names.iter().any(|n| n == l.name()))
        .fold(Layers::NONE, |s, l| s.with(*l))
}

/// An in-progress mouse gesture in the view.
#[derive(Debug, Clone, PartialEq)]
pub(crate) enum Gesture {
    /// Dragging out a rectangle or circle from the first world point to the second.
    Shape(Vec2, Vec2),
    /// Dragging the start.
    Start,
    /// Dragging the goal.
    Goal,
}

/// The whole application state. Build it with [`DpnaApp::new`]; draw it with
/// [`DpnaApp::show`] (what [`eframe::App::ui`] calls, and what tests drive).
pub struct DpnaApp {
    /// The world being edited and simulated.
    pub world: World,
    /// The file it came from or was last saved to.
    pub path: Option<PathBuf>,
    /// Unsaved changes exist.
    pub dirty: bool,
    /// Planner in use.
    pub planner: PlannerKind,
    /// The current run of `world` with `planner`.
    pub run: Run,
    /// The run's displacements a rule beyond F's terms decided
    /// ([`timeline::decisive_displacements`]), found once per run for the timeline's ticks
    /// and its Decisions menu.
    pub(crate) decisions: Vec<(usize, &'static str)>,
    /// The projector scale: every text of the window and of the map (axes, labels, legend)
    /// at this multiple of its size (Ctrl+= / Ctrl+- / Ctrl+0), from 0.5 to 3.
    pub ui_scale: f32,
    /// The dark theme of the window (else the light one); the map is drawn light in both,
    /// as its exports are.
    pub dark: bool,
    /// The world's parameters as it was opened (or made): what the Parameters tab's reset
    /// restores.
    pub opened_parameters: crate::world::Parameters,
    /// Notes pinned to world points (a lesson's), drawn with the view and exported with it.
    pub pinned_notes: Vec<crate::world::Note>,
    /// A lesson's view box, to show at the next frame.
    pub(crate) pending_view: Option<crate::world::Bounds>,
    /// File > Export's options (the PNG's scale, the GIF's size, rate and layers).
    pub export_settings: files::ExportSettings,
    /// Under the path dialog's field: why Browse… did nothing (no file dialog here).
    #[cfg(not(target_arch = "wasm32"))]
    pub(crate) path_note: Option<String>,
    /// Predict mode, when on: the guesses so far ([`predict`]).
    pub predict: Option<predict::Predict>,
    /// The run before the last edit, parameter change, planner switch, undo or redo: drawn
    /// as a ghost on the `ghost` layer to compare with, its differences in the status bar.
    pub ghost: Option<Run>,
    /// The split view (V): a second run beside this one, stepped with it; None: one view.
    pub split: Option<split::Split>,
    /// The world as it was when the user chose Discard to open another: a file picked
    /// afterwards ([`Self::open_picked`]) opens without a second question while the world is
    /// still this one.
    pub discarded_for_open: Option<World>,
    /// Layers drawn in the view.
    pub layers: Layers,
    /// Show measured wall-clock times (planning ms). Snapshot tests turn it off: timings
    /// differ from run to run.
    pub show_timings: bool,
    /// Where the view is in the run (displacement, time, playback).
    pub timeline: Timeline,
    /// Active tool.
    pub tool: Tool,
    /// Selected static obstacle.
    pub selected_obstacle: Option<usize>,
    /// Selected candidate of the displacement on screen.
    pub selected_candidate: Option<usize>,
    /// Candidate under the cursor.
    pub hovered_candidate: Option<usize>,
    /// Undo and redo of the edited world.
    pub history: EditHistory,
    /// Last rejected edit or failed file operation, shown in red.
    pub error: Option<String>,
    /// Last informational message.
    pub info: Option<String>,
    /// A message that waits for OK (a share link that cannot be opened): title and text.
    pub notice: Option<(String, String)>,
    /// Whether the renderer draws the field layer (not on WebGL2, which has no storage
    /// buffers): the layer list says so when it does not.
    pub field_drawn: bool,
    /// Right-hand panel tab.
    pub tab: SideTab,
    /// Plots panel shown.
    pub show_plots: bool,
    /// The plots shown in a window of their own (popped out) instead of the pane under the map.
    pub plots_window: bool,
    /// The plots it shows ([`crate::curves::TimePlot::id`]s, in the panel's order).
    pub plots_shown: Vec<String>,
    /// Shortcut overlay shown.
    pub show_help: bool,
    /// Candidate table sort column and direction (ascending).
    pub sort: (usize, bool),
    /// Action waiting for the save/discard answer.
    pub pending: Option<Pending>,
    /// Text of the path dialog, when shown, and what it is for.
    pub path_dialog: Option<(String, PathPurpose)>,
    /// How long a frame that asks for a replan waits for it before going on with the old
    /// run and a spinner (the replan runs on a background thread either way). Tests set it
    /// high, to see every edit's plan at once.
    pub replan_wait: std::time::Duration,
    /// A recovered world offered at start.
    pub recovery_offer: Option<World>,
    /// Where the autosave goes (None: no autosave).
    pub recovery_file: Option<PathBuf>,
    /// The view's rectangle in egui points, as last drawn.
    pub view_rect: Option<egui::Rect>,
    pub(crate) camera: Option<Camera2D>,
    pub(crate) fit_request: bool,
    pub(crate) gesture: Option<Gesture>,
    pub(crate) polygon: Vec<Vec2>,
    pub(crate) last_autosave: f64,
    pub(crate) allow_close: bool,
    pub(crate) cursor_world: Option<Vec2>,
    /// A `--frame-stats` session in progress.
    pub(crate) frame_stats: Option<stats::FrameStats>,
    /// A `--frame-stats` session has ended (a page stays open after it).
    pub(crate) measured: bool,
    pub(crate) replanner: worker::Replanner,
    pub(crate) export: Option<worker::ExportJob>,
    /// The displacement to show once the replan in progress lands (a link's `m=`).
    pub(crate) show_after_replan: Option<usize>,
    /// The page's state, in a browser.
    #[cfg(target_arch = "wasm32")]
    pub(crate) web: web::WebState,
    /// The title last sent to the window.
    shown_title: String,
}

impl DpnaApp {
    /// A new application on `world` (loaded from `path`, if any). `recovery_file` is where
    /// unsaved work is autosaved; an existing readable one there is offered back.
    pub fn new(world: World, path: Option<PathBuf>, recovery_file: Option<PathBuf>) -> Self {
        let planner = PlannerKind::Dpna;
        let run = simulate(&world, planner);
        let decisions = timeline::decisive_displacements(&run);
        let recovery_offer = recovery_file
            .as_ref()
            .and_then(|p| std::fs::read_to_string(p).ok())
            .and_then(|t| parse_world(&t, "recovery").ok());
        let mut app = Self {
            opened_parameters: world.parameters(),
            world,
            path,
            dirty: false,
            planner,
            run,
            decisions,
            export_settings: files::ExportSettings::default(),
            pinned_notes: Vec::new(),
            pending_view: None,
            #[cfg(not(target_arch = "wasm32"))]
            path_note: None,
            predict: None,
            ui_scale: 1.0,
            dark: true,
            ghost: None,
            split: None,
            discarded_for_open: None,
            layers: Layers::displacement_default(),
            show_timings: true,
            timeline: Timeline::default(),
            tool: Tool::Select,
            selected_obstacle: None,
            selected_candidate: None,
            hovered_candidate: None,
            history: EditHistory::default(),
            error: None,
            info: None,
            notice: None,
            field_drawn: true,
            tab: SideTab::Inspector,
            show_plots: true,
            plots_window: false,
            plots_shown: plots::default_shown(),
            show_help: false,
            sort: (0, true),
            pending: None,
            path_dialog: None,
            recovery_offer,
            recovery_file,
            view_rect: None,
            camera: None,
            fit_request: true,
            gesture: None,
            polygon: Vec::new(),
            last_autosave: 0.0,
            allow_close: false,
            cursor_world: None,
            frame_stats: None,
            measured: false,
            replan_wait: std::time::Duration::from_millis(12),
            replanner: worker::Replanner::default(),
            export: None,
            show_after_replan: None,
            #[cfg(target_arch = "wasm32")]
            web: web::WebState::default(),
            shown_title: String::new(),
        };
        app.clamp_timeline();
        app
    }

    /// Where world point `w` is on screen (egui points), once the view has been drawn.
    pub fn world_to_screen(&self, ctx: &egui::Context, w: Vec2) -> Option<egui::Pos2> {
        let rect = self.view_rect?;
        let s = self.camera?.world_to_screen(w) / ctx.pixels_per_point();
        Some(rect.min + egui::vec2(s.x, s.y))
    }

    /// Saves the world to `path` (atomically) and makes it the current file.
    pub fn save_to(&mut self, path: PathBuf) {
        files::save_to(self, path);
    }

    /// Opens the world file `path` without asking (errors are shown in the status bar).
    pub fn open_path(&mut self, path: PathBuf) {
        files::open(self, path);
    }

    /// The built-in S1 world.
    pub fn default_world() -> World {
        parse_world(DEFAULT_WORLD, "worlds/s1.toml").expect("the built-in world is valid")
    }

    /// Applies what was persisted last time.
    pub fn restore(&mut self, p: &Persisted) {
        self.layers = layers_from_names(&p.layers);
        // Layers added since the settings were saved: as their default says.
        let new_since = |l: &Layer| {
            if p.known_layers.is_empty() {
                matches!(l, Layer::Planner | Layer::Ghost)
            } else {
                !p.known_layers.iter().any(|n| n == l.name())
            }
        };
        for l in Layer::ALL.iter().filter(|l| new_since(l)) {
            if Layers::displacement_default().has(*l) {
                self.layers = self.layers.with(*l);
            }
        }
        self.ui_scale = clamp_scale(p.ui_scale);
        self.dark = p.dark;
        if let Some(k) = PlannerKind::parse(&p.planner)
            && k != self.planner
        {
            self.planner = k;
            self.replan();
        }
        self.timeline.speed = p.speed.clamp(0.1, 20.0);
        self.tab = p.tab;
        self.show_plots = p.show_plots;
        self.plots_window = p.plots_window;
        self.plots_shown = p.plots_shown.clone();
        self.tool = p.tool;
    }

    /// What to persist.
    pub fn persisted(&self) -> Persisted {
        Persisted {
            layers: layer_names(self.layers),
            known_layers: layer_names(Layers::all()),
            ui_scale: self.ui_scale,
            dark: self.dark,
            last_path: self.path.clone(),
            planner: self.planner.name().to_owned(),
            speed: self.timeline.speed,
            tab: self.tab,
            show_plots: self.show_plots,
            plots_window: self.plots_window,
            plots_shown: self.plots_shown.clone(),
            tool: self.tool,
            last_world: cfg!(target_arch = "wasm32").then(|| world_to_toml(&self.world)),
            last_world_dirty: self.dirty,
            last_displacement: cfg!(target_arch = "wasm32").then_some(self.timeline.displacement),
        }
    }

    /// Re-runs the planner on the current world, on a background thread; the result shows
    /// in this frame when it comes within [`Self::replan_wait`], else in a later one.
    pub fn replan(&mut self) {
        let (world, planner) = (self.world.clone(), self.planner);
        self.replanner.request(Simulation::new(world, planner));
        self.poll_replan(self.replan_wait);
        if let Some(s) = &mut self.split {
            s.request(&self.world);
            s.poll(self.replan_wait);
        }
    }

    /// Takes the newest replan's run if it is ready, waiting at most `wait`.
    pub fn poll_replan(&mut self, wait: std::time::Duration) {
        if let Some(run) = self.replanner.poll(wait) {
            let point_of = |run: &Run, m: usize, i: usize| {
                run.displacements
                    .get(m)
                    .and_then(|d| d.candidates.get(i))
                    .map(|c| c.point)
            };
            let m = self.timeline.displacement;
            let selected = self
                .selected_candidate
                .and_then(|i| point_of(&self.run, m, i).map(|p| (i, p)));
            self.run = run;
            self.decisions = timeline::decisive_displacements(&self.run);
            // Guesses belong to the run they were made on.
            if let Some(p) = &mut self.predict {
                *p = predict::Predict::default();
            }
            self.clamp_timeline();
            // A selection stays only while the new run has the same candidate there.
            let same = selected.is_some_and(|(i, p)| {
                point_of(&self.run, self.timeline.displacement, i) == Some(p)
            });
            if !same {
                self.selected_candidate = None;
            }
            if let Some(m) = self.show_after_replan.take() {
                self.go_to_displacement(m);
            }
        }
    }

    /// Whether a replan is still running (the view shows the previous run meanwhile).
    pub fn replanning(&self) -> bool {
        self.replanner.busy()
    }

    /// Whether an export is running.
    pub fn exporting(&self) -> bool {
        self.export.is_some()
    }

    /// Starts exporting the view, as last drawn, to the PNG `path` (File > Export view).
    pub fn export_png(&mut self, path: PathBuf) {
        files::export_png(self, path);
    }

    /// Starts exporting the run's motion to the animated GIF `path` (File > Export run).
    pub fn export_gif(&mut self, path: PathBuf) {
        files::export_gif(self, path);
    }

    /// Asks a running GIF export to stop (its file is not written).
    pub fn cancel_export(&mut self) {
        if let Some(job) = &self.export
            && job.cancellable
        {
            job.progress
                .cancel
                .store(true, std::sync::atomic::Ordering::Relaxed);
        }
    }

    /// Waits up to `timeout` for a running export to finish and takes its outcome into
    /// `info` or `error`; returns whether none is running any more.
    pub fn wait_for_export(&mut self, timeout: std::time::Duration) -> bool {
        let end = web_time::Instant::now() + timeout;
        loop {
            files::poll_export(self);
            if !self.exporting() || web_time::Instant::now() >= end {
                return !self.exporting();
            }
            std::thread::sleep(std::time::Duration::from_millis(5));
        }
    }

    /// The plots panel alone (what the bottom panel shows).
    pub fn plots_panel(&mut self, ui: &mut egui::Ui) {
        plots::plots(self, ui);
    }

    fn clamp_timeline(&mut self) {
        self.timeline.clamp(&self.run);
        if let Some(c) = self.selected_candidate
            && self
                .run
                .displacements
                .get(self.timeline.displacement)
                .is_none_or(|d| c >= d.candidates.len())
        {
            self.selected_candidate = None;
        }
        if self
            .selected_obstacle
            .is_some_and(|i| i >= self.world.obstacles.len())
        {
            self.selected_obstacle = None;
        }
    }

    /// The frame the view draws.
    pub fn scene_frame(&self) -> Frame {
        self.timeline.frame()
    }

    /// Checks `world` by writing it as TOML and parsing it back (the rules of a world file).
    pub fn validate(world: &World) -> Result<World, WorldError> {
        parse_world(&world_to_toml(world), "edit")
    }

    /// Applies an edit: validated, recorded for undo (consecutive edits with the same
    /// `coalesce` key, e.g. one drag, make one undo step), then replanned. An invalid edit
    /// leaves the world as it was and shows why.
    pub fn apply_edit(&mut self, new: World, coalesce: Option<&'static str>) -> bool {
        match Self::validate(&new) {
            Ok(w) => {
                if w == self.world {
                    return true;
                }
                // A new edit (not the next step of the same drag or typed value): the run so
                // far becomes the ghost.
                if coalesce.is_none() || coalesce != self.history.coalescing() {
                    self.ghost = Some(self.run.clone());
                }
                self.history.push(&self.world, coalesce);
                self.world = w;
                self.dirty = true;
                self.error = None;
                self.replan();
                true
            }
            Err(e) => {
                self.error = Some(format!("edit rejected: {}", e.message));
                false
            }
        }
    }

    /// Ends the current coalesced edit (e.g. the mouse was released).
    pub fn end_edit(&mut self) {
        self.history.end_edit();
    }

    /// Undoes the last edit.
    pub fn undo(&mut self) {
        if self.history.undo(&mut self.world) {
            self.after_history();
        }
    }

    /// Redoes the last undone edit.
    pub fn redo(&mut self) {
        if self.history.redo(&mut self.world) {
            self.after_history();
        }
    }

    fn after_history(&mut self) {
        self.ghost = Some(self.run.clone());
        self.dirty = true;
        self.error = None;
        self.replan();
    }

    /// Moves the final goal to `p`. While the motion plays, the robot replans from where it
    /// is now ([`replan_from`]); otherwise the whole run is replanned.
    pub fn move_goal(&mut self, p: Vec2) {
        let mut w = self.world.clone();
        if let Some(g) = w.goals.last_mut() {
            *g = p;
        }
        if self.timeline.playing_motion() {
            match Self::validate(&w) {
                Ok(w) => {
                    self.history.push(&self.world, Some("goal"));
                    let goals = w.goals.clone();
                    self.world = w;
                    self.dirty = true;
                    self.error = None;
                    // The run on screen may predate an edit whose replan is still running:
                    // continue from its state, but in the world as it is now.
                    let (mut run, time) = (self.run.clone(), self.timeline.time);
                    run.world = self.world.clone();
                    self.replanner.request(replan_from(&run, time, goals));
                    self.poll_replan(self.replan_wait);
                }
                Err(e) => self.error = Some(format!("edit rejected: {}", e.message)),
            }
        } else {
            self.apply_edit(w, Some("goal"));
        }
    }

    /// Shows displacement `m` (clamped).
    pub fn go_to_displacement(&mut self, m: usize) {
        self.timeline.go_to(&self.run, m);
        self.selected_candidate = None;
    }

    /// Starts or pauses the motion.
    pub fn toggle_play(&mut self) {
        self.timeline.toggle_play(&self.run);
    }

    /// Advances the playback clock by `dt` seconds of wall time.
    pub fn advance(&mut self, dt: f64) {
        self.timeline.advance(&self.run, dt);
    }

    /// Selects a planner and replans.
    pub fn set_planner(&mut self, k: PlannerKind) {
        if k != self.planner {
            self.ghost = Some(self.run.clone());
            self.planner = k;
            self.replan();
        }
    }

    /// Removes the selected obstacle.
    pub fn delete_selected(&mut self) {
        if let Some(i) = self.selected_obstacle
            && i < self.world.obstacles.len()
        {
            let mut w = self.world.clone();
            w.obstacles.remove(i);
            if self.apply_edit(w, None) {
                self.selected_obstacle = None;
            }
        }
    }

    /// Draws the whole application into `ui` (the window's root).
    pub fn show(&mut self, ui: &mut egui::Ui) {
        let ctx = ui.ctx().clone();
        #[cfg(target_arch = "wasm32")]
        web::begin_frame(self);
        self.poll_replan(std::time::Duration::ZERO);
        files::poll_export(self);
        if self.replanning() || self.exporting() {
            ctx.request_repaint_after(std::time::Duration::from_millis(30));
        }
        // The projector scale and the theme: egui's own zoom keys are ours (they scale the
        // map's text too, and F1 lists them).
        ctx.options_mut(|o| o.zoom_with_keyboard = false);
        if (ctx.zoom_factor() - self.ui_scale).abs() > 1e-4 {
            ctx.set_zoom_factor(self.ui_scale);
        }
        let theme = if self.dark {
            egui::Theme::Dark
        } else {
            egui::Theme::Light
        };
        if ctx.theme() != theme {
            ctx.set_theme(theme);
        }
        self.handle_keys(&ctx);
        if self.timeline.playing {
            let dt = ctx.input(|i| i.stable_dt).min(0.1) as f64;
            self.advance(dt);
            ctx.request_repaint();
        }
        self.handle_dropped_files(&ctx);
        self.autosave(&ctx);
        self.handle_close(&ctx);

        self.menu_bar(ui);
        self.status_bar(ui);
        timeline::timeline_panel(self, ui);
        if self.show_plots && self.plots_window {
            let mut open = true;
            egui::Window::new("Plots")
                .open(&mut open)
                .resizable(true)
                .default_size([960.0, 460.0])
                .min_size([320.0, 200.0])
                .show(ui.ctx(), |ui| plots::plots(self, ui));
            // Closing the window docks the plots again.
            self.plots_window &= open;
        } else if self.show_plots {
            egui::Panel::bottom("plots")
                .frame(panel_frame(ui))
                .resizable(true)
                .default_size(230.0)
                .min_size(160.0)
                .show(ui, |ui| plots::plots(self, ui));
        }
        egui::Panel::left("tools")
            .frame(panel_frame(ui))
            .resizable(true)
            .default_size(170.0)
            .show(ui, |ui| {
                egui::ScrollArea::vertical().show(ui, |ui| panels::tools_panel(self, ui));
            });
        egui::Panel::right("side")
            .frame(panel_frame(ui))
            .resizable(true)
            .default_size(360.0)
            .min_size(280.0)
            .show(ui, |ui| {
                ui.horizontal(|ui| {
                    ui.selectable_value(&mut self.tab, SideTab::Inspector, "Inspector");
                    ui.selectable_value(&mut self.tab, SideTab::Parameters, "Parameters");
                    ui.selectable_value(&mut self.tab, SideTab::Teach, "Teach");
                });
                ui.separator();
                egui::ScrollArea::vertical().show(ui, |ui| match self.tab {
                    SideTab::Inspector => panels::inspector(self, ui),
                    SideTab::Parameters => panels::parameters(self, ui),
                    SideTab::Teach => teach::teach(self, ui),
                });
            });
        if let Some(s) = &mut self.split {
            s.poll(std::time::Duration::ZERO);
            if s.busy() {
                ctx.request_repaint();
            }
        }
        egui::CentralPanel::no_frame().show(ui, |ui| {
            if self.split.is_some() {
                split::split_view(self, ui);
            } else {
                view::world_view(self, ui);
            }
        });

        files::dialogs(self, &ctx);
        if self.show_help {
            panels::help_overlay(self, &ctx);
        }
        // The title says what is on screen once it has been drawn (DESIGN.md section 7).
        let title = self.window_title();
        #[cfg(target_arch = "wasm32")]
        web::end_frame(self, &title);
        if title != self.shown_title {
            ctx.send_viewport_cmd(egui::ViewportCommand::Title(title.clone()));
            self.shown_title = title;
        }
    }

    /// The window title: `dpna: <world name>, m = <i> / <M>`, the displacement on screen and
    /// the run's number of displacements.
    pub fn window_title(&self) -> String {
        format!(
            "dpna: {}, m = {} / {}",
            self.world.name,
            self.timeline.displacement,
            self.run.displacement_count()
        )
    }

    /// Does the actions whose shortcuts were pressed ([`actions::ACTIONS`]).
    fn handle_keys(&mut self, ctx: &egui::Context) {
        if ctx.egui_wants_keyboard_input() {
            return;
        }
        for action in ctx.input_mut(actions::dispatch) {
            actions::perform(self, ctx, action);
        }
    }

    pub(crate) fn default_path_text(&self) -> String {
        self.path
            .as_ref()
            .map(|p| p.display().to_string())
            .unwrap_or_else(|| "world.toml".to_owned())
    }

    /// Runs `action` now, or asks first when there are unsaved changes.
    pub fn request(&mut self, action: Pending) {
        if self.dirty && action != Pending::OpenDialog {
            self.pending = Some(action);
        } else {
            self.perform(action);
        }
    }

    /// Runs `action` once the user chose to discard the unsaved changes. They are discarded
    /// only when a world replaces them (a file opened, a new world) or the window closes: a
    /// file dialog cancelled afterwards keeps them, and their unsaved marker.
    pub fn perform_discarding(&mut self, action: Pending) {
        match action {
            Pending::OpenDialog => {
                self.discarded_for_open = Some(self.world.clone());
                files::open_dialog(self);
            }
            other => self.perform(other),
        }
    }

    /// Opens a world the user picked in a file dialog that answers later (the browser's):
    /// without asking again when they chose Discard to open it and the world has not changed
    /// since, else asking first when there are unsaved changes.
    pub fn open_picked(&mut self, world: World) {
        let discarded = self.discarded_for_open.take();
        let action = Pending::Load(Box::new(world), None);
        if discarded.is_some_and(|d| d == self.world) {
            self.perform(action);
        } else {
            self.request(action);
        }
    }

    /// Runs `action` without asking.
    pub fn perform(&mut self, action: Pending) {
        match action {
            Pending::New => {
                let mut w = Self::default_world();
                w.name = "untitled".into();
                w.description = None;
                w.obstacles.clear();
                w.moving_obstacles.clear();
                self.load(w, None);
            }
            Pending::Open(p) => files::open(self, p),
            Pending::Load(w, m) => {
                let name = w.name.clone();
                self.load_at(*w, None, m);
                self.info = Some(format!("opened “{name}”"));
            }
            Pending::OpenDialog => {
                if self.dirty {
                    self.pending = Some(Pending::OpenDialog);
                } else {
                    files::open_dialog(self);
                }
            }
            Pending::Quit => self.allow_close = true,
        }
    }

    /// Replaces the world (a file opened, a new world), clearing history.
    pub fn load(&mut self, world: World, path: Option<PathBuf>) {
        self.load_at(world, path, None);
    }

    /// [`Self::load`], then shows displacement `m` (when given) once the new run lands: in
    /// this frame, or after a long replan in a later one.
    fn load_at(&mut self, world: World, path: Option<PathBuf>, m: Option<usize>) {
        self.show_after_replan = m;
        self.opened_parameters = world.parameters();
        self.world = world;
        self.path = path;
        self.dirty = false;
        self.history.clear();
        self.ghost = None;
        self.polygon.clear();
        self.selected_obstacle = None;
        self.selected_candidate = None;
        self.timeline = Timeline {
            speed: self.timeline.speed,
            ..Timeline::default()
        };
        self.error = None;
        self.fit_request = true;
        let opened = self.world.clone();
        self.apply_lesson(&opened);
        self.replan();
        files::clear_recovery(self);
    }

    /// A world file dropped on the window: opened by its path on desktop; in a browser its
    /// bytes are read and opened at a later frame, as a picked file is.
    fn handle_dropped_files(&mut self, ctx: &egui::Context) {
        let Some(file) = ctx.input(|i| i.raw.dropped_files.first().cloned()) else {
            return;
        };
        #[cfg(not(target_arch = "wasm32"))]
        {
            let p = file.path().to_path_buf();
            if !p.as_os_str().is_empty() {
                self.request(Pending::Open(p));
            }
        }
        #[cfg(target_arch = "wasm32")]
        web::read_dropped(self, file);
    }

    fn autosave(&mut self, ctx: &egui::Context) {
        let now = ctx.input(|i| i.time);
        if self.dirty && now - self.last_autosave > 5.0 {
            self.last_autosave = now;
            files::write_recovery(self);
        }
    }

    fn handle_close(&mut self, ctx: &egui::Context) {
        if self.allow_close {
            self.allow_close = false;
            self.dirty = false;
            files::clear_recovery(self);
            ctx.send_viewport_cmd(egui::ViewportCommand::Close);
            return;
        }
        if ctx.input(|i| i.viewport().close_requested()) && self.dirty {
            ctx.send_viewport_cmd(egui::ViewportCommand::CancelClose);
            self.pending = Some(Pending::Quit);
        }
    }

    fn menu_bar(&mut self, ui: &mut egui::Ui) {
        egui::Panel::top("menu")
            .frame(panel_frame(ui))
            .show(ui, |ui| {
                egui::MenuBar::new().ui(ui, |ui| {
                    for (title, menu) in [
                        ("File", Menu::File),
                        ("Edit", Menu::Edit),
                        ("View", Menu::View),
                        ("Help", Menu::Help),
                    ] {
                        ui.menu_button(title, |ui| {
                            actions::menu(self, ui, menu);
                            if menu == Menu::File {
                                ui.separator();
                                ui.menu_button("Examples", |ui| self.examples_menu(ui));
                            }
                        });
                    }
                    ui.separator();
                    let name = self
                        .path
                        .as_ref()
                        .and_then(|p| p.file_name())
                        .map(|n| n.to_string_lossy().into_owned())
                        .unwrap_or_else(|| "(built-in)".into());
                    ui.label(
                        egui::RichText::new(format!(
                            "{}{} — {}",
                            self.world.name,
                            if self.dirty { " •" } else { "" },
                            name
                        ))
                        .strong(),
                    );
                });
            });
    }

    /// File > Examples: the worlds of `worlds/`, built in.
    fn examples_menu(&mut self, ui: &mut egui::Ui) {
        for e in crate::world::examples::EXAMPLES {
            if ui.button(e.stem).clicked() {
                match parse_world(e.toml, e.stem) {
                    Ok(w) => self.request(Pending::Load(Box::new(w), None)),
                    Err(err) => self.error = Some(err.to_string()),
                }
            }
        }
    }

    /// Whether predict mode hides the choice of the displacement on screen: it is on, the
    /// view shows a displacement with a choice, and no guess was made there yet.
    pub fn predict_hides(&self) -> bool {
        let m = self.timeline.displacement;
        self.predict.as_ref().is_some_and(|p| p.at(m).is_none())
            && self.timeline.mode == FrameMode::Displacements
            && self
                .run
                .displacements
                .get(m)
                .is_some_and(|d| d.chosen.is_some())
    }

    /// The layers the view draws: [`Self::layers`], less u_lo(m), the candidates, the field
    /// and the ghost while predict mode hides the choice.
    pub fn shown_layers(&self) -> Layers {
        let shown = if self.predict_hides() {
            self.layers
                .without(Layer::Objective)
                .without(Layer::Candidates)
                .without(Layer::Field)
                .without(Layer::Ghost)
        } else {
            self.layers
        };
        self.split_view_layers(shown)
    }

    /// The layers the world is fitted to the view with: the split view's halves, half as
    /// wide, leave no room for the legend beside their maps.
    pub(crate) fn fit_layers(&self) -> Layers {
        self.split_view_layers(self.layers)
    }

    /// `layers` as the split view's halves draw them: half as wide, no room for the legend.
    fn split_view_layers(&self, layers: Layers) -> Layers {
        if self.split.is_some() {
            layers.without(Layer::Legend)
        } else {
            layers
        }
    }

    /// What the view's scene adds to the run's (the ghost, the projector scale, the notes),
    /// seen through `camera`: the window and an export of it draw the same.
    pub(crate) fn scene_options(
        &self,
        camera: Camera2D,
        text_scale: f32,
    ) -> crate::render::scene::SceneOptions<'_> {
        crate::render::scene::SceneOptions {
            camera: Some(camera),
            ghost: self.ghost.as_ref(),
            text_scale,
            notes: &self.pinned_notes,
        }
    }

    /// The notes pinned to the view (a lesson's).
    pub fn notes(&self) -> &[crate::world::Note] {
        &self.pinned_notes
    }

    /// Opens on the view of the world on screen when it is a lesson, as [`Self::load`] does:
    /// for a lesson given at start (`dpna gui LESSON`), after the persisted settings, so that
    /// the lesson's layers, planner and split view win. A plain world is left as it is.
    pub fn open_lesson_view(&mut self) {
        if self.world.lesson.is_some() {
            let world = self.world.clone();
            self.apply_lesson(&world);
            self.replan();
        }
    }

    /// Opens on a lesson's view when `world` is a lesson ([`crate::world::Lesson`]): its
    /// displacement, layers, view box, planner, predict mode, split view and notes. A plain world clears
    /// the notes.
    fn apply_lesson(&mut self, world: &World) {
        let Some(l) = &world.lesson else {
            self.pinned_notes.clear();
            return;
        };
        self.show_after_replan = Some(self.show_after_replan.unwrap_or(l.displacement));
        if let Some(list) = &l.layers {
            match Layers::parse(list) {
                Ok(layers) => self.layers = layers,
                Err(e) => self.error = Some(format!("the lesson's layers: {e}")),
            }
        }
        if let Some(k) = l.planner.as_deref().and_then(PlannerKind::parse) {
            self.planner = k;
        }
        self.predict = l.predict.then(predict::Predict::default);
        let compare = l.compare.as_deref().and_then(PlannerKind::parse);
        self.set_split(compare.map(split::CompareWith::Planner));
        self.pinned_notes = l.notes.clone();
        self.pending_view = l.view;
    }

    /// The world as a lesson of the view on screen: the world, its parameters, the
    /// displacement, the layers, the world box seen, the planner, predict mode, the planner
    /// the split view compares with, and the notes.
    pub fn lesson_of_view(&self) -> World {
        let mut w = self.world.clone();
        let view = self.camera.map(|c| {
            let (a, b) = (c.screen_to_world(Vec2::ZERO), c.screen_to_world(c.viewport));
            crate::world::Bounds {
                min: a.min(b),
                max: a.max(b),
            }
        });
        w.lesson = Some(crate::world::Lesson {
            displacement: self.timeline.displacement,
            layers: Some(layer_names(self.layers).join(",")),
            view,
            planner: Some(self.planner.name().to_owned()),
            predict: self.predict.is_some(),
            compare: match self.split.as_ref().map(|s| s.with) {
                Some(split::CompareWith::Planner(k)) => Some(k.name().to_owned()),
                _ => None,
            },
            notes: self.pinned_notes.clone(),
        });
        w
    }

    /// Predict mode's guess `p` (a world point) for the displacement on screen; true when it
    /// was taken (predict mode hid the choice there).
    pub fn predict_at(&mut self, p: Vec2) -> bool {
        if !self.predict_hides() {
            return false;
        }
        let m = self.timeline.displacement;
        match (self.predict.as_mut(), self.run.displacements.get(m)) {
            // The candidates lie in the r_d disk: a click far outside it is no guess.
            (Some(_), Some(d)) if p.distance(d.position) > 1.25 * d.search_radius => {
                self.info = Some("predict: click inside the orange r_d disk".to_owned());
                false
            }
            (Some(pr), Some(d)) => {
                self.info = None;
                pr.guess(d, p).is_some()
            }
            _ => false,
        }
    }

    /// The differences from the ghost (the run before the last change), while the ghost
    /// layer is on: "vs previous: M +2, length -1.30 cm, time +0.40 s".
    pub fn compare_text(&self) -> Option<String> {
        let ghost = self.ghost.as_ref()?;
        if !self.layers.has(Layer::Ghost) {
            return None;
        }
        let units = self.world.units.as_deref().unwrap_or("units");
        let dm = self.run.displacement_count() as i64 - ghost.displacement_count() as i64;
        let dl = crate::metrics::path_length(&self.run) - crate::metrics::path_length(ghost);
        let dt = self.run.duration() - ghost.duration();
        let planner = if ghost.planner != self.run.planner {
            format!(" ({})", ghost.planner.name())
        } else {
            String::new()
        };
        Some(format!(
            "vs previous{planner}: M {dm:+}, length {dl:+.2} {units}, time {dt:+.2} s"
        ))
    }

    fn status_bar(&mut self, ui: &mut egui::Ui) {
        let mut cancel = false;
        egui::Panel::bottom("status")
            .frame(panel_frame(ui))
            .show(ui, |ui| {
                ui.horizontal(|ui| {
                    if let Some(job) = &self.export {
                        ui.add(
                            egui::ProgressBar::new(job.progress.fraction())
                                .desired_width(160.0)
                                .show_percentage(),
                        );
                        ui.label(&job.label);
                        if job.cancellable && ui.small_button("Cancel").clicked() {
                            cancel = true;
                        }
                        ui.separator();
                    }
                    if self.replanning() {
                        ui.spinner();
                        ui.label("replanning…");
                        ui.separator();
                    }
                    if let Some(e) = &self.error {
                        ui.colored_label(egui::Color32::from_rgb(200, 30, 30), e);
                    } else if let Some(i) = &self.info {
                        ui.label(i);
                    } else {
                        let timing = if self.show_timings {
                            format!(" · planning {:.2} ms", self.run.planning_time_s() * 1e3)
                        } else {
                            String::new()
                        };
                        ui.label(format!(
                            "{} · {} · M = {} · {:.2} s{timing}{}{}",
                            self.run.planner.name(),
                            self.run.status.name(),
                            self.run.displacement_count(),
                            self.run.duration(),
                            self.compare_text()
                                .map_or(String::new(), |t| format!(" · {t}")),
                            self.predict
                                .as_ref()
                                .map_or(String::new(), |p| format!(" · {}", p.summary())),
                        ));
                    }
                    ui.with_layout(egui::Layout::right_to_left(egui::Align::Center), |ui| {
                        ui.label("F1: shortcuts");
                        if let Some(p) = self.cursor_world {
                            ui.monospace(format!("x {:8.2}  y {:8.2}", p.x, p.y));
                        }
                    });
                });
            });
        if cancel {
            self.cancel_export();
        }
    }
}

impl eframe::App for DpnaApp {
    fn ui(&mut self, ui: &mut egui::Ui, _frame: &mut eframe::Frame) {
        let Some(mut stats) = self.frame_stats.take() else {
            self.show(ui);
            return;
        };
        if stats.bare {
            stats.bare_frame();
        } else {
            let (start, edited) = stats.begin_frame(self);
            self.show(ui);
            stats.end_frame(self, start, edited);
        }
        let ctx = ui.ctx().clone();
        if stats.done() {
            let size = ctx.input(|i| i.viewport().inner_rect.map(|r| r.size()));
            // A page has no viewport rectangle: its canvas is egui's content rectangle.
            let px = size.unwrap_or_else(|| ctx.content_rect().size()) * ctx.pixels_per_point();
            let summary = stats.summary(&self.world.name, px);
            // The scripted edits are not the user's: close without the unsaved-changes modal.
            self.dirty = false;
            #[cfg(not(target_arch = "wasm32"))]
            {
                println!("{summary}");
                ctx.send_viewport_cmd(egui::ViewportCommand::Close);
            }
            // A page cannot close itself: the figures go into its status element.
            #[cfg(target_arch = "wasm32")]
            web::frame_stats_done(&summary);
            self.measured = true;
            return;
        }
        ctx.request_repaint();
        self.frame_stats = Some(stats);
    }

    fn save(&mut self, storage: &mut dyn eframe::Storage) {
        // A measuring session leaves the user's settings alone.
        if self.frame_stats.is_none() && !self.measured {
            eframe::set_value(storage, APP_ID, &self.persisted());
        }
    }

    fn auto_save_interval(&self) -> std::time::Duration {
        // A page has no recovery file: the browser's storage is what keeps unsaved work.
        if cfg!(target_arch = "wasm32") {
            std::time::Duration::from_secs(3)
        } else {
            std::time::Duration::from_secs(30)
        }
    }

    fn clear_color(&self, visuals: &egui::Visuals) -> [f32; 4] {
        visuals.panel_fill.to_normalized_gamma_f32()
    }
}

/// The frame of every side panel: egui's, without its fill. The window is cleared to the
/// panel colour already ([`eframe::App::clear_color`]), and on a software rasterizer
/// (lavapipe) painting that fill again costs more than the rest of the UI together.
fn panel_frame(ui: &egui::Ui) -> egui::Frame {
    egui::Frame::side_top_panel(ui.style()).fill(egui::Color32::TRANSPARENT)
}

/// Prepares egui-wgpu and the egui context for the window: the shared scene
/// [`crate::render::Renderer`] and the [`crate::render::egui_paint::EguiPainter`] in the
/// callback resources, and the [`crate::render::egui_paint::TakeOver`] plugin that makes the
/// painter draw every frame (egui-wgpu's own shader is very slow on software rasterizers).
pub fn install_renderer(render_state: &egui_wgpu::RenderState, ctx: &egui::Context) {
    crate::render::egui_paint::install(render_state, ctx);
}

/// Opens the application window and runs until it closes. `opened` is the world given on the
/// command line with its path; without it the last world of the previous session is reopened
/// when it still loads, else the built-in S1. With `frame_stats: Some(options)` the window
/// is 1280x720 without vsync, runs the scripted measurement (`app::stats`) for its frames, prints
/// its figures and closes (the user's saved settings are neither read nor written).
#[cfg(not(target_arch = "wasm32"))]
pub fn run_native(
    opened: Option<(World, PathBuf)>,
    planner: Option<PlannerKind>,
    frame_stats: Option<FrameStatsOptions>,
) -> eframe::Result {
    let mut options = eframe::NativeOptions {
        viewport: egui::ViewportBuilder::default()
            .with_title("dpna — DPNA planner with sliding mode tracking")
            .with_inner_size([1400.0, 860.0])
            .with_min_inner_size([800.0, 500.0])
            .with_drag_and_drop(true),
        renderer: eframe::Renderer::Wgpu,
        ..Default::default()
    };
    if frame_stats.is_some() {
        options.viewport = options.viewport.with_inner_size([1280.0, 720.0]);
        options.persist_window = false;
        options.wgpu_options.surface.present_mode = egui_wgpu::wgpu::PresentMode::AutoNoVsync;
    }
    eframe::run_native(
        APP_ID,
        options,
        Box::new(move |cc| {
            let rs = cc
                .wgpu_render_state
                .as_ref()
                .ok_or("eframe started without a wgpu render state")?;
            install_renderer(rs, &cc.egui_ctx);
            let adapter = rs.adapter.get_info().name;
            let persisted = cc
                .storage
                .filter(|_| frame_stats.is_none())
                .and_then(|s| eframe::get_value::<Persisted>(s, APP_ID));
            let (world, path) = match opened {
                Some((w, p)) => (w, Some(p)),
                None => persisted
                    .as_ref()
                    .and_then(|p| p.last_path.clone())
                    .and_then(|p| crate::world::load_world(&p).ok().map(|w| (w, Some(p))))
                    .unwrap_or_else(|| (DpnaApp::default_world(), None)),
            };
            let recovery = recovery_path().filter(|_| frame_stats.is_none());
            let mut app = DpnaApp::new(world, path, recovery);
            if let Some(p) = &persisted {
                app.restore(p);
            }
            // A lesson given at start opens on its view, over the persisted settings.
            app.open_lesson_view();
            if let Some(k) = planner {
                app.set_planner(k);
            }
            app.frame_stats =
                frame_stats.map(|o| stats::FrameStats::new(o.frames, adapter, o.bare));
            Ok(Box::new(app))
        }),
    )
}
