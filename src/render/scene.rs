//! The scene builder: a [`Run`] and a frame (one displacement, or one instant of the motion)
//! in, [`DrawData`] out. Used alike by headless export and by the application, so a PNG and
//! the window show the same picture.
//!
//! Frames: the world is y up in world units; the [`Camera2D`] maps it to screen pixels (y down).

use super::field::{FieldInputs, FieldLayer, FieldParams, FieldRegion};
use super::overlay::{Axes, PxToPoints, add_axes, add_legend};
use super::style::{FillStyle, INK, LegendFacts, MarkerStyle, Styles};
use super::{Anchor, Camera2D, DrawData, LabelPos, Radius, colormap};
use crate::planner::Displacement;
use crate::sim::Run;
use crate::world::{Shape, World};
use glam::Vec2;

/// One switchable layer of a frame.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[repr(u8)]
pub enum Layer {
    /// Grid, axes with units, title.
    Grid,
    /// Static obstacles.
    Obstacles,
    /// Moving obstacles at the frame's time, with their paths.
    Moving,
    /// The robot: body of its real radius, wheels, heading.
    Robot,
    /// The K scan rays.
    Rays,
    /// The delimiting polygon DP (dashed, Fig. 3).
    Dp,
    /// The virtual polygon: the circle of radius r_pv (Fig. 4).
    VirtualPolygon,
    /// Obstacle points u^O (asterisks).
    ObstaclePoints,
    /// The r_d search circle.
    SearchDisk,
    /// Candidates coloured by F (B = inf and revisits marked apart), with the colour bar.
    Candidates,
    /// The chosen local objective u_lo(m).
    Objective,
    /// Earlier positions u_R(l) with their r_d circles (the C penalty).
    History,
    /// What the robot remembers of the obstacles, and its route to the goal, while the leg
    /// routes through the map ([`crate::planner::memory`]).
    Memory,
    /// Waypoints u_R(0..M) as circles on the path (Figs. 6, 8).
    Waypoints,
    /// The SMC reference.
    Reference,
    /// The tracked trajectory.
    Trajectory,
    /// Start and goal(s).
    Endpoints,
    /// The evaluation field F(x, y) over the r_d disk.
    Field,
    /// A classic planner's internals: APF's potential and forces, VFH's polar histogram,
    /// DWA's rollouts, Bug2's m-line and hit and leave points ([`super::classic`]).
    Planner,
    /// The run to compare with (the app's previous run): its tracked path and waypoints,
    /// pale, under this run's ([`SceneOptions::ghost`]).
    Ghost,
    /// The legend.
    Legend,
}

impl Layer {
    /// Every layer, in drawing order of the legend.
    pub const ALL: [Layer; 21] = [
        Layer::Grid,
        Layer::Obstacles,
        Layer::Moving,
        Layer::Robot,
        Layer::Rays,
        Layer::Dp,
        Layer::VirtualPolygon,
        Layer::ObstaclePoints,
        Layer::SearchDisk,
        Layer::Candidates,
        Layer::Objective,
        Layer::History,
        Layer::Memory,
        Layer::Waypoints,
        Layer::Reference,
        Layer::Trajectory,
        Layer::Endpoints,
        Layer::Field,
        Layer::Planner,
        Layer::Ghost,
        Layer::Legend,
    ];

    /// The name used by `--layers` (`grid`, `obstacles`, ... `obstacle-points`, ...).
    pub fn name(self) -> &'static str {
        match self {
            Layer::Grid => "grid",
            Layer::Obstacles => "obstacles",
            Layer::Moving => "moving",
            Layer::Robot => "robot",
            Layer::Rays => "rays",
            Layer::Dp => "dp",
            Layer::VirtualPolygon => "vp",
            Layer::ObstaclePoints => "obstacle-points",
            Layer::SearchDisk => "search-disk",
            Layer::Candidates => "candidates",
            Layer::Objective => "objective",
            Layer::History => "history",
            Layer::Memory => "memory",
            Layer::Waypoints => "waypoints",
            Layer::Reference => "reference",
            Layer::Trajectory => "trajectory",
            Layer::Endpoints => "endpoints",
            Layer::Field => "field",
            Layer::Planner => "planner",
            Layer::Ghost => "ghost",
            Layer::Legend => "legend",
        }
    }
}

/// A set of layers.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Layers(u32);

impl Layers {
    /// No layer.
    pub const NONE: Layers = Layers(0);

    /// Every layer.
    pub fn all() -> Self {
        Layer::ALL.iter().fold(Self::NONE, |s, l| s.with(*l))
    }

    /// The default for displacement frames: everything but the scan rays.
    pub fn displacement_default() -> Self {
        Self::all().without(Layer::Rays)
    }

    /// The default for motion frames: the world, the robot, its paths and the current DP
    /// and objective (no candidates, field or history circles, which would stand still).
    pub fn motion_default() -> Self {
        Self::all()
            .without(Layer::Rays)
            .without(Layer::Candidates)
            .without(Layer::Field)
            .without(Layer::History)
            .without(Layer::ObstaclePoints)
            .without(Layer::VirtualPolygon)
    }

    /// This set plus `layer`.
    pub fn with(self, layer: Layer) -> Self {
        Layers(self.0 | 1 << layer as u8)
    }

    /// This set minus `layer`.
    pub fn without(self, layer: Layer) -> Self {
        Layers(self.0 & !(1 << layer as u8))
    }

    /// Whether `layer` is on.
    pub fn has(self, layer: Layer) -> bool {
        self.0 & (1 << layer as u8) != 0
    }

    /// Parses a comma-separated list of layer names; `all` stands for every layer, and a
    /// leading `-` removes a layer (`all,-field`). A list that selects nothing is an error.
    pub fn parse(list: &str) -> Result<Self, String> {
        let mut set = Self::NONE;
        for item in list.split(',').map(str::trim).filter(|s| !s.is_empty()) {
            let (remove, name) = match item.strip_prefix('-') {
                Some(n) => (true, n),
                None => (false, item),
            };
            if name == "all" {
                set = if remove { Self::NONE } else { Self::all() };
                continue;
            }
            let layer = Layer::ALL
                .iter()
                .find(|l| l.name() == name)
                .ok_or_else(|| {
                    let names: Vec<&str> = Layer::ALL.iter().map(|l| l.name()).collect();
                    format!("unknown layer `{name}` (known: all, {})", names.join(", "))
                })?;
            set = if remove {
                set.without(*layer)
            } else {
                set.with(*layer)
            };
        }
        if set == Self::NONE {
            return Err(format!(
                "the layer list `{list}` selects no layer: the frames would be blank (try `all`)"
            ));
        }
        Ok(set)
    }
}

/// How a run is shown: the planning of each displacement, or the tracked motion over time.
/// The app's view, `dpna render --frames` and the export all take this one type.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[cfg_attr(feature = "cli", derive(clap::ValueEnum))]
pub enum FrameMode {
    /// One frame per displacement, showing what the planner saw and chose.
    Displacements,
    /// The SMC-tracked motion at a fixed frame rate (in the app: at the timeline's time).
    Time,
}

/// Which moment of a run a frame shows.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Frame {
    /// Displacement m at its scan: everything the planner saw and decided.
    Displacement(usize),
    /// The SMC-tracked motion at time t (seconds).
    Time(f64),
}

/// The colour bar of a frame (painted by egui over the scene).
#[derive(Debug, Clone, PartialEq)]
pub struct ColorBar {
    /// Screen rectangle (min, max) in px.
    pub rect: [Vec2; 2],
    /// F values at the bottom and top.
    pub range: [f32; 2],
    /// Title beside it.
    pub title: String,
}

/// A frame ready to render.
#[derive(Debug, Clone)]
pub struct Scene {
    /// The primitives and labels.
    pub data: DrawData,
    /// The camera they are to be seen through.
    pub camera: Camera2D,
    /// The colour bar, when candidates or the field are drawn.
    pub colorbar: Option<ColorBar>,
    /// Font size of the overlay, px.
    pub font_px: f32,
}

impl Scene {
    /// Paints the parts egui draws directly (the colour bar), pixels mapped by `to`; the
    /// labels are [`super::overlay::paint_labels`]'. The window and headless frames both call
    /// it.
    pub fn paint_overlay(&self, painter: &egui::Painter, to: PxToPoints) {
        if let Some(bar) = &self.colorbar {
            super::overlay::paint_colorbar(
                painter,
                egui::Rect::from_min_max(to.pos(bar.rect[0]), to.pos(bar.rect[1])),
                bar.range,
                6,
                &bar.title,
                self.font_px * 0.92 * to.points_per_px,
            );
        }
    }
}

/// A grid step of 1, 2 or 5 times a power of ten giving about `target` lines over `span`.
pub fn nice_step(span: f32, target: f32) -> f32 {
    let raw = (span / target).max(1e-12);
    let p = 10f32.powf(raw.log10().floor());
    [1.0, 2.0, 5.0, 10.0]
        .into_iter()
        .map(|m| m * p)
        .find(|s| *s >= raw)
        .unwrap_or(10.0 * p)
}

/// Layout of a frame of `size` px: the plot area and the right-hand column.
struct Layout {
    k: f32,
    font: f32,
    plot_min: Vec2,
    plot_max: Vec2,
    column_x: f32,
    column_w: f32,
}

fn layout(size: Vec2, legend: bool, text_scale: f32) -> Layout {
    let k = frame_scale(size) * text_scale.clamp(0.25, 4.0);
    let font = (13.0 * k).max(9.0);
    let column_w = if legend { font * 0.92 * 18.5 } else { 0.0 };
    let plot_min = Vec2::new(64.0, 44.0) * k;
    let plot_max = Vec2::new(
        size.x - column_w - if legend { 56.0 } else { 16.0 } * k,
        size.y - 52.0 * k,
    );
    Layout {
        k,
        font,
        plot_min,
        plot_max,
        column_x: plot_max.x + 18.0 * k,
        column_w,
    }
}

/// The scale of a frame's lines, markers and text for a frame `size` px tall, before any
/// projector scale: 1 at 720 px, within 0.4 and 3.
pub fn frame_scale(size: Vec2) -> f32 {
    (size.y / 720.0).clamp(0.4, 3.0)
}

/// The camera that fits `run`'s world into a frame of `size` px with `layers` (leaves room for
/// the legend column when it is on).
pub fn fit_camera(run: &Run, layers: Layers, size: Vec2) -> Camera2D {
    fit_camera_scaled(run, layers, size, 1.0)
}

/// [`fit_camera`] for a frame whose text is `text_scale` times its size (the app's projector
/// scale: the margins and the legend column grow with it).
pub fn fit_camera_scaled(run: &Run, layers: Layers, size: Vec2, text_scale: f32) -> Camera2D {
    let (lo, hi) = world_box(run);
    fit_camera_to(lo, hi, layers, size, text_scale)
}

fn world_box(run: &Run) -> (Vec2, Vec2) {
    match run.world.bounds {
        Some(b) => (b.min, b.max),
        None => {
            let (lo, hi) = run.world.extent();
            let pad = (hi - lo).max_element() * 0.03;
            (lo - pad, hi + pad)
        }
    }
}

/// The displacement whose record a frame shows, and the robot's pose (position, heading) and
/// the time at that frame.
fn frame_state(run: &Run, frame: Frame) -> (Option<&Displacement>, Vec2, f32, f64) {
    match frame {
        Frame::Displacement(m) => {
            let d = run
                .displacements
                .get(m.min(run.displacements.len().saturating_sub(1)));
            match d {
                Some(d) => (Some(d), d.position, d.heading, d.time),
                None => (None, run.waypoints[0], 0.0, 0.0),
            }
        }
        Frame::Time(t) => {
            let s = &run.trajectory[run.sample_index_at(t)];
            let d = run
                .displacements
                .iter()
                .rev()
                .find(|d| d.time <= s.t && d.index <= s.displacement as usize);
            (
                d,
                Vec2::new(s.pose.x as f32, s.pose.y as f32),
                s.pose.alpha as f32,
                s.t,
            )
        }
    }
}

/// Range of F over the displacement's fresh safe candidates (for the colour map).
/// The evaluation-field layer of displacement `d` (F over its r_d disk, coloured over
/// `f_range`), from the inputs the planner's [`crate::planner::Evaluator`] had.
pub fn field_layer(d: &Displacement, world: &World, f_range: [f32; 2]) -> FieldLayer {
    let planner = &world.planner;
    FieldLayer {
        params: FieldParams {
            robot: d.position,
            goal: d.goal,
            r_d: d.search_radius,
            revisit_radius: planner.search_radius,
            revisit_penalty: planner.revisit_penalty,
            alpha: if d.obstacle_points.is_empty() {
                0.0
            } else {
                1.0
            },
            theta0: d.scan.theta0,
            f_range,
            iso_spacing: nice_step(f_range[1] - f_range[0], 8.0),
            opacity: 0.8,
            reading: planner.reading,
            repulsion_scale: planner.repulsion.scale(world.robot.radius),
        },
        inputs: FieldInputs {
            obstacles: d.obstacle_points.clone(),
            earlier: d.earlier_positions.clone(),
            ranges: d.scan.ranges.clone(),
            free_len: d.safety.free_len.clone(),
        },
        region: FieldRegion::Disk,
    }
}

/// The F values the colour map spans for displacement `d`: its finite, not revisited
/// candidates (or, when every safe one is a revisit, their F without the penalty).
pub fn f_range(d: &Displacement) -> [f32; 2] {
    let mut lo = f32::INFINITY;
    let mut hi = f32::NEG_INFINITY;
    for c in &d.candidates {
        if c.terms.f.is_finite() && !c.terms.revisited {
            lo = lo.min(c.terms.f);
            hi = hi.max(c.terms.f);
        }
    }
    if !lo.is_finite() {
        // Every safe candidate is a revisit: colour them by F without the penalty.
        for c in &d.candidates {
            if c.terms.f.is_finite() {
                let plain = c.terms.f - c.terms.revisit + 1.0;
                lo = lo.min(plain);
                hi = hi.max(plain);
            }
        }
    }
    if !lo.is_finite() {
        return [0.0, 1.0];
    }
    if hi - lo < 1e-3 {
        hi = lo + 1.0;
    }
    [lo, hi]
}

/// What every layer of one frame reads: the run, the frame's displacement and pose, the
/// layout, the camera and the styles.
struct FrameCtx<'a> {
    run: &'a Run,
    frame: Frame,
    layers: Layers,
    layout: Layout,
    camera: Camera2D,
    styles: Styles,
    /// The displacement whose record the frame shows.
    d: Option<&'a Displacement>,
    /// The run to compare with, drawn as a ghost.
    ghost: Option<&'a Run>,
    /// The robot's position and heading, and the time, at the frame.
    robot: Vec2,
    heading: f32,
    time: f64,
}

impl FrameCtx<'_> {
    fn on(&self, layer: Layer) -> bool {
        self.layers.has(layer)
    }
}

/// A layer drawn from the frame alone.
type DrawLayer = fn(&FrameCtx, &mut DrawData);
/// A layer drawn from the frame's displacement record.
type DrawDisplacementLayer = fn(&FrameCtx, &Displacement, &mut DrawData);

fn shape(dd: &mut DrawData, s: &Shape, style: FillStyle) {
    match s {
        Shape::Circle { center, radius } => {
            dd.disc(*center, Radius::World(*radius), style.fill, style.outline);
        }
        Shape::Rect { min, max } => {
            dd.rect(*min, *max, style.fill, style.outline);
        }
        Shape::Polygon(v) => {
            dd.polygon(v, style.fill, style.outline);
        }
    }
}

fn marker(dd: &mut DrawData, p: Vec2, m: MarkerStyle) {
    dd.marker(p, m.shape, m.size, m.color, m.outline);
}

/// Builds frame `frame` of `run` with `layers`, for a target of `size` px seen through
/// `camera` (None: fit the world into the plot area). Each layer is one function below, called
/// in drawing order; their looks are [`Styles`]'.
pub fn build_scene(
    run: &Run,
    frame: Frame,
    layers: Layers,
    size: Vec2,
    camera: Option<Camera2D>,
) -> Scene {
    build_scene_with(
        run,
        frame,
        layers,
        size,
        &SceneOptions {
            camera,
            ..SceneOptions::default()
        },
    )
}

/// What a frame may add to [`build_scene`]'s: the app's view passes all three.
#[derive(Debug, Clone, Copy)]
pub struct SceneOptions<'a> {
    /// The camera (None: fit the world into the plot area).
    pub camera: Option<Camera2D>,
    /// A run to compare with (the app's run before the last edit), drawn on the
    /// [`Layer::Ghost`] layer under this run's path.
    pub ghost: Option<&'a Run>,
    /// Every text, line and marker at this multiple of its size (the app's projector scale).
    pub text_scale: f32,
    /// Notes pinned to world points (a lesson's), drawn with the view whatever the layers.
    pub notes: &'a [crate::world::Note],
}

impl Default for SceneOptions<'_> {
    fn default() -> Self {
        Self {
            camera: None,
            ghost: None,
            text_scale: 1.0,
            notes: &[],
        }
    }
}

/// [`build_scene`] with `options`.
pub fn build_scene_with(
    run: &Run,
    frame: Frame,
    layers: Layers,
    size: Vec2,
    options: &SceneOptions,
) -> Scene {
    let (camera, ghost) = (options.camera, options.ghost);
    let layout = layout(size, layers.has(Layer::Legend), options.text_scale);
    let (d, robot, heading, time) = frame_state(run, frame);
    let ctx = FrameCtx {
        run,
        frame,
        layers,
        styles: Styles::at(layout.k),
        camera: camera.unwrap_or_else(|| fit_camera_scaled(run, layers, size, options.text_scale)),
        layout,
        d,
        ghost,
        robot,
        heading,
        time,
    };
    let mut dd = DrawData::new();
    if ctx.on(Layer::Grid) {
        grid(&ctx, &mut dd);
    }
    dd.clip(ctx.layout.plot_min, ctx.layout.plot_max);
    bounds(&ctx, &mut dd);
    let world_layers: [(Layer, DrawLayer); 2] =
        [(Layer::Obstacles, obstacles), (Layer::Moving, moving)];
    let displacement_layers: [(Layer, DrawDisplacementLayer); 10] = [
        (Layer::Moving, predicted_movers),
        (Layer::History, history),
        (Layer::Memory, memory),
        (Layer::Field, field),
        (Layer::Rays, rays),
        (Layer::Dp, dp),
        (Layer::VirtualPolygon, virtual_polygon),
        (Layer::SearchDisk, search_disk),
        (Layer::Candidates, candidates),
        (Layer::ObstaclePoints, obstacle_points),
    ];
    let path_layers: [(Layer, DrawLayer); 8] = [
        (Layer::Ghost, ghost_run),
        (Layer::Reference, reference),
        (Layer::Trajectory, trajectory),
        (Layer::Waypoints, waypoints),
        (Layer::Endpoints, endpoints),
        (Layer::Robot, robot_body),
        (Layer::Objective, objective),
        (Layer::Robot, contact),
    ];
    for (layer, draw) in world_layers {
        if ctx.on(layer) {
            draw(&ctx, &mut dd);
        }
    }
    let colorbar = d.and_then(|d| {
        // A classic planner's period has no candidates, F or r_d: its internals instead.
        let dpna_only = [
            Layer::History,
            Layer::Field,
            Layer::SearchDisk,
            Layer::Candidates,
        ];
        for (layer, draw) in displacement_layers {
            if ctx.on(layer) && !(d.classic.is_some() && dpna_only.contains(&layer)) {
                draw(&ctx, d, &mut dd);
            }
        }
        match &d.classic {
            Some(step) => {
                if !ctx.on(Layer::Planner) {
                    return None;
                }
                let range = super::classic::draw(
                    &super::classic::Frame {
                        d,
                        step,
                        world: &ctx.run.world,
                        styles: &ctx.styles,
                        k: ctx.layout.k,
                        camera: &ctx.camera,
                        corner: ctx.layout.plot_min,
                        font: ctx.layout.font,
                    },
                    &mut dd,
                );
                range.map(|(range, title)| classic_colorbar(&ctx, range, title))
            }
            None => colorbar(&ctx, d),
        }
    });
    for (layer, draw) in path_layers {
        if ctx.on(layer) {
            draw(&ctx, &mut dd);
        }
    }
    notes(&ctx, options.notes, &mut dd);
    dd.no_clip();
    if ctx.on(Layer::Grid) {
        title(&ctx, size, &mut dd);
    }
    if ctx.on(Layer::Legend) {
        legend(&ctx, colorbar.is_some(), size, &mut dd);
    }
    Scene {
        data: dd,
        camera: ctx.camera,
        colorbar,
        font_px: ctx.layout.font,
    }
}

/// Grid, ticks and axis titles (with the world's unit).
fn grid(ctx: &FrameCtx, dd: &mut DrawData) {
    let l = &ctx.layout;
    let units = ctx.run.world.units.as_deref().unwrap_or("");
    let suffix = if units.is_empty() {
        String::new()
    } else {
        format!(" [{units}]")
    };
    let view_lo = ctx
        .camera
        .screen_to_world(Vec2::new(l.plot_min.x, l.plot_max.y));
    let view_hi = ctx
        .camera
        .screen_to_world(Vec2::new(l.plot_max.x, l.plot_min.y));
    add_axes(
        dd,
        &ctx.camera,
        &Axes {
            min: view_lo,
            max: view_hi,
            step: nice_step((view_hi - view_lo).max_element(), 8.0),
            x_title: &format!("x{suffix}"),
            y_title: &format!("y{suffix}"),
            font_px: l.font,
        },
    );
}

/// The world's bounds, drawn whatever the layers (they are walls the sensors see).
fn bounds(ctx: &FrameCtx, dd: &mut DrawData) {
    if let Some(b) = ctx.run.world.bounds {
        let corners = [
            b.min,
            Vec2::new(b.max.x, b.min.y),
            b.max,
            Vec2::new(b.min.x, b.max.y),
        ];
        dd.closed_polyline(&corners, ctx.styles.bounds);
    }
}

fn obstacles(ctx: &FrameCtx, dd: &mut DrawData) {
    for s in &ctx.run.world.obstacles {
        shape(dd, s, ctx.styles.obstacle);
    }
}

/// Moving obstacles where they are at the frame's time, with their paths.
fn moving(ctx: &FrameCtx, dd: &mut DrawData) {
    for m in &ctx.run.world.moving_obstacles {
        dd.polyline(&m.path, ctx.styles.moving_path);
        shape(dd, &m.shape_at(ctx.time), ctx.styles.moving);
    }
}

/// Each moving obstacle the planner sensed at displacement m, where it predicted it over the
/// displacement (five instants up to the prediction horizon), fading with time.
fn predicted_movers(ctx: &FrameCtx, d: &Displacement, dd: &mut DrawData) {
    let base = ctx.styles.predicted_mover;
    for m in &d.movers {
        for i in 1..=5 {
            let fade = 1.0 - (i - 1) as f32 / 5.0;
            let tau = d.prediction_horizon * i as f32 / 5.0;
            let mut fill = base.fill;
            fill[3] *= fade;
            let outline = base.outline.map(|mut o| {
                o.color[3] *= fade;
                o
            });
            shape(dd, &m.shape_at(tau), FillStyle { fill, outline });
        }
    }
}

/// Where a collided run first touched something: from its time on, and in the frame of the
/// last displacement, whose motion the contact ended (that frame shows the planning, before
/// it).
fn contact(ctx: &FrameCtx, dd: &mut DrawData) {
    let Some(c) = ctx.run.contact else {
        return;
    };
    let last = matches!(ctx.frame, Frame::Displacement(_))
        && ctx
            .d
            .is_some_and(|d| d.index + 1 == ctx.run.displacements.len());
    if ctx.time >= c.time - 1e-9 || last {
        marker(dd, c.position, ctx.styles.contact);
    }
}

/// The r_d circle around every earlier position (the C penalty).
fn history(ctx: &FrameCtx, d: &Displacement, dd: &mut DrawData) {
    let r = ctx.run.world.planner.search_radius;
    for q in &d.earlier_positions {
        dd.ring(*q, Radius::World(r), ctx.styles.history);
    }
}

/// While the leg routes: the cells where the robot sensed a static obstacle so far, and its
/// route to the goal through them (d_route's steepest descent).
fn memory(ctx: &FrameCtx, d: &Displacement, dd: &mut DrawData) {
    if !d.routed {
        return;
    }
    let upto = (d.index + 1).min(ctx.run.displacements.len());
    let cells = crate::planner::memory::ObstacleMap::sensed_cells(
        &ctx.run.world,
        &ctx.run.displacements[..upto],
    );
    let st = ctx.styles.memory;
    for (corner, side) in cells {
        dd.rect(corner, corner + Vec2::splat(side), st.fill, st.outline);
    }
    if d.route.len() >= 2 {
        dd.polyline(&d.route, ctx.styles.route);
    }
}

/// The field F(x, y) over the r_d disk. Not while the leg routes: the shader's F has the
/// paper's attraction d^of, not d_route.
fn field(ctx: &FrameCtx, d: &Displacement, dd: &mut DrawData) {
    if d.routed {
        return;
    }
    dd.field(field_layer(d, &ctx.run.world, f_range(d)));
}

fn rays(ctx: &FrameCtx, d: &Displacement, dd: &mut DrawData) {
    for i in 0..d.scan.len() {
        dd.line(d.position, d.scan.dp_point(i), ctx.styles.ray);
    }
}

fn dp(ctx: &FrameCtx, d: &Displacement, dd: &mut DrawData) {
    dd.closed_polyline(&d.scan.dp_points(), ctx.styles.dp);
}

fn virtual_polygon(ctx: &FrameCtx, d: &Displacement, dd: &mut DrawData) {
    let r = Radius::World(d.virtual_radius);
    dd.ring(d.position, r, ctx.styles.virtual_polygon);
}

fn search_disk(ctx: &FrameCtx, d: &Displacement, dd: &mut DrawData) {
    let r = Radius::World(d.search_radius);
    dd.ring(d.position, r, ctx.styles.search_disk);
}

/// Candidates: B = inf crossed, revisits pale, the rest coloured by F.
fn candidates(ctx: &FrameCtx, d: &Displacement, dd: &mut DrawData) {
    let st = &ctx.styles;
    let range = f_range(d);
    let t_of = |f: f32| (f - range[0]) / (range[1] - range[0]);
    // Markers shrink with the candidates' spacing so the field stays visible between.
    let spacing = ctx.camera.world_len_to_px(
        d.search_radius * (std::f32::consts::PI / d.candidates.len().max(1) as f32).sqrt(),
    );
    let k = ctx.layout.k;
    let size = (spacing * 0.75).clamp(2.5 * k, st.candidate.size);
    let muted = size * st.blocked.size / st.candidate.size;
    // B = inf first, in one batch: one draw call per marker shape, not per candidate; those
    // a predicted mover rules out in their own colour.
    for c in d.candidates.iter().filter(|c| !c.terms.f.is_finite()) {
        let b = if c.terms.moving_conflict() {
            st.mover_blocked
        } else {
            st.blocked
        };
        dd.marker(c.point, b.shape, muted, b.color, b.outline);
    }
    for c in d.candidates.iter().filter(|c| c.terms.f.is_finite()) {
        let (m, size, color) = if c.terms.revisited {
            (st.revisit, muted, st.revisit.color)
        } else {
            (st.candidate, size, colormap(t_of(c.terms.f)))
        };
        dd.marker(c.point, m.shape, size, color, m.outline);
    }
}

fn obstacle_points(ctx: &FrameCtx, d: &Displacement, dd: &mut DrawData) {
    for q in &d.obstacle_points {
        marker(dd, *q, ctx.styles.obstacle_point);
    }
}

/// The colour bar beside the plot, when candidates or the field are drawn.
fn colorbar(ctx: &FrameCtx, d: &Displacement) -> Option<ColorBar> {
    if !(ctx.on(Layer::Candidates) || ctx.on(Layer::Field)) {
        return None;
    }
    Some(ColorBar {
        rect: colorbar_rect(&ctx.layout),
        range: f_range(d),
        title: match ctx.run.world.planner.reading {
            crate::world::Reading::Sum => "F = d_of + a/d_O + a*C + B",
            crate::world::Reading::Paper => "F = d_of + a/d_O + a*B*C (as printed)",
        }
        .into(),
    })
}

/// The colour bar of a classic planner's values (APF's U, DWA's G) spanning `range`.
fn classic_colorbar(ctx: &FrameCtx, range: [f32; 2], title: &str) -> ColorBar {
    ColorBar {
        rect: colorbar_rect(&ctx.layout),
        range,
        title: title.to_owned(),
    }
}

/// Where a frame's colour bar goes: the top of the right-hand column.
fn colorbar_rect(l: &Layout) -> [Vec2; 2] {
    [
        Vec2::new(l.column_x, l.plot_min.y),
        Vec2::new(l.column_x + 14.0 * l.k, l.plot_min.y + 230.0 * l.k),
    ]
}

/// The index of the last trajectory sample at the frame's time, and a stride that keeps a
/// path under about 4000 points.
fn path_samples(ctx: &FrameCtx) -> (usize, usize) {
    let last = ctx.run.sample_index_at(ctx.time);
    (last, (last / 4000).max(1))
}

/// A lesson's notes: a pin at each point and its text beside it.
fn notes(ctx: &FrameCtx, notes: &[crate::world::Note], dd: &mut DrawData) {
    let (k, font) = (ctx.layout.k, ctx.layout.font);
    let pin = [0.85, 0.45, 0.0, 1.0];
    for n in notes {
        dd.marker(
            n.at,
            super::MarkerShape::Square,
            8.0 * k,
            pin,
            Some((1.0 * k, INK)),
        );
        let at = ctx.camera.world_to_screen(n.at) + Vec2::new(7.0, -5.0) * k;
        dd.label(LabelPos::Screen(at), &n.text, font, INK, Anchor::LeftBottom);
    }
}

/// The camera that shows the world box `lo`..`hi` in a frame of `size` px with `layers` (a
/// lesson's view).
pub fn fit_camera_to(lo: Vec2, hi: Vec2, layers: Layers, size: Vec2, text_scale: f32) -> Camera2D {
    let l = layout(size, layers.has(Layer::Legend), text_scale);
    Camera2D::fit_into(lo, hi, size, l.plot_min, l.plot_max)
}

/// A lesson's view of `run` ([`crate::world::Lesson`]): its displacement with `layers`, its
/// view box (or the whole world), its notes, in a frame of `size` px: what `dpna render
/// LESSON` writes.
pub fn lesson_scene(run: &Run, lesson: &crate::world::Lesson, layers: Layers, size: Vec2) -> Scene {
    let camera = lesson
        .view
        .map(|v| fit_camera_to(v.min, v.max, layers, size, 1.0));
    build_scene_with(
        run,
        Frame::Displacement(lesson.displacement),
        layers,
        size,
        &SceneOptions {
            camera,
            notes: &lesson.notes,
            ..SceneOptions::default()
        },
    )
}

/// The run to compare with: its whole tracked path and its waypoints, pale.
fn ghost_run(ctx: &FrameCtx, dd: &mut DrawData) {
    let Some(g) = ctx.ghost else { return };
    let stride = (g.trajectory.len() / 4000).max(1);
    let pts: Vec<Vec2> = g
        .trajectory
        .iter()
        .step_by(stride)
        .map(|s| Vec2::new(s.pose.x as f32, s.pose.y as f32))
        .collect();
    if pts.len() >= 2 {
        dd.polyline(&pts, ctx.styles.ghost_path);
    }
    let r = Radius::Px(0.8 * ctx.styles.waypoint_radius);
    for q in &g.waypoints {
        dd.ring(*q, r, ctx.styles.ghost_waypoint);
    }
}

/// The SMC reference up to the frame's time.
fn reference(ctx: &FrameCtx, dd: &mut DrawData) {
    let (last, stride) = path_samples(ctx);
    if last == 0 {
        return;
    }
    let pts: Vec<Vec2> = ctx.run.trajectory[..=last]
        .iter()
        .step_by(stride)
        .map(|s| Vec2::new(s.reference.x as f32, s.reference.y as f32))
        .collect();
    dd.polyline(&pts, ctx.styles.reference);
}

/// The tracked trajectory up to the frame's time, ending at the robot.
fn trajectory(ctx: &FrameCtx, dd: &mut DrawData) {
    let (last, stride) = path_samples(ctx);
    if last == 0 {
        return;
    }
    let mut pts: Vec<Vec2> = ctx.run.trajectory[..=last]
        .iter()
        .step_by(stride)
        .map(|s| Vec2::new(s.pose.x as f32, s.pose.y as f32))
        .collect();
    pts.push(ctx.robot);
    dd.polyline(&pts, ctx.styles.trajectory);
}

/// The waypoints reached by the frame: u_R(0..=m) at displacement m; at time t, those whose
/// displacement had ended (waypoint i + 1 is where displacement i ended).
fn waypoints(ctx: &FrameCtx, dd: &mut DrawData) {
    let run = ctx.run;
    let shown = match ctx.frame {
        Frame::Displacement(_) => ctx.d.map_or(1, |d| d.index + 1),
        Frame::Time(_) => {
            let driven = run.displacements.iter().filter(|x| x.arrival.is_some());
            1 + driven
                .filter(|x| {
                    let done = run
                        .displacements
                        .get(x.index + 1)
                        .map_or(run.duration(), |n| n.time);
                    done <= ctx.time
                })
                .count()
        }
    };
    let r = Radius::Px(ctx.styles.waypoint_radius);
    for q in run.waypoints.iter().take(shown) {
        dd.ring(*q, r, ctx.styles.waypoint);
    }
}

/// The start and the goal(s), numbered when there are several.
fn endpoints(ctx: &FrameCtx, dd: &mut DrawData) {
    let w = &ctx.run.world;
    let st = &ctx.styles;
    marker(dd, w.start.position, st.start);
    let many = w.goals.len() > 1;
    for (i, g) in w.goals.iter().enumerate() {
        marker(dd, *g, st.goal);
        let text = if many {
            format!("goal {}", i + 1)
        } else {
            "goal".into()
        };
        let at = ctx.camera.world_to_screen(*g) + Vec2::new(0.0, 10.0 * ctx.layout.k);
        dd.label(
            LabelPos::Screen(at),
            &text,
            ctx.layout.font,
            st.goal.color,
            Anchor::CenterTop,
        );
    }
}

/// The robot at the frame: body of its real radius, wheels, heading, centre.
fn robot_body(ctx: &FrameCtx, dd: &mut DrawData) {
    let (p, radius, st) = (ctx.robot, ctx.run.world.robot.radius, &ctx.styles);
    dd.disc(p, Radius::World(radius), st.robot.fill, st.robot.outline);
    let fwd = Vec2::from_angle(ctx.heading);
    let side = fwd.perp();
    for s in [-1.0f32, 1.0] {
        let c = p + side * s * radius * 0.82;
        let (hl, hw) = (radius * 0.42, radius * 0.12);
        let pts = [
            c - fwd * hl - side * hw,
            c + fwd * hl - side * hw,
            c + fwd * hl + side * hw,
            c - fwd * hl + side * hw,
        ];
        dd.polygon(&pts, st.wheel, None);
    }
    dd.line(p, p + fwd * radius * 1.35, st.heading);
    dd.disc(p, Radius::Px(2.5 * ctx.layout.k), INK, None);
}

/// The chosen local objective u_lo(m), with the line to it from u_R(m).
fn objective(ctx: &FrameCtx, dd: &mut DrawData) {
    let Some(d) = ctx.d else { return };
    let Some(target) = d.local_objective() else {
        return;
    };
    dd.line(d.position, target, ctx.styles.objective_line);
    marker(dd, target, ctx.styles.objective);
    // Planned on the move (continuous motion): where the robot was then.
    if let Some(from) = d.planned_from {
        dd.line(from, d.position, ctx.styles.planned_from_line);
        marker(dd, from, ctx.styles.planned_from);
    }
}

/// The title line: the displacement's figures, or the time.
fn title(ctx: &FrameCtx, size: Vec2, dd: &mut DrawData) {
    let (run, w, l) = (ctx.run, &ctx.run.world, &ctx.layout);
    let text = match (ctx.frame, ctx.d) {
        (Frame::Displacement(_), Some(d)) if d.classic.is_some() => format!(
            "{}: {} period m = {} (M = {})   K = {}, L = {}; {}",
            w.name,
            run.planner.label(),
            d.index,
            run.displacement_count(),
            d.scan.len(),
            d.obstacle_count(),
            d.classic
                .as_ref()
                .map_or(String::new(), super::classic::summary)
        ),
        (Frame::Displacement(_), Some(d)) => format!(
            "{}: displacement m = {} (M = {})   K = {}, L = {}, N = {}, r_d = {}{}",
            w.name,
            d.index,
            run.displacement_count(),
            d.scan.len(),
            d.obstacle_count(),
            d.candidates.len(),
            trim(d.search_radius),
            match d.chosen_candidate() {
                Some(c) => format!(", F(u_lo) = {:.2}", c.terms.f),
                None => ", no safe candidate".into(),
            }
        ),
        _ => format!(
            "{}: t = {:.2} s, displacement {} of {} ({} planner)",
            w.name,
            ctx.time,
            ctx.d.map_or(0, |d| d.index),
            run.displacement_count(),
            run.planner.name()
        ),
    };
    // Near the top edge, centred on the plot, but right of the y axis's title (centred on the
    // plot's left edge, which small frames' fonts bring up to this line) and within the frame:
    // moved right, or set smaller, as far as it must (about half an em a character).
    let units = ctx.run.world.units.as_deref().unwrap_or("");
    let y_title = if units.is_empty() {
        1
    } else {
        units.chars().count() + 4
    };
    let left = l.plot_min.x + 0.5 * (0.55 * l.font * y_title as f32) + 0.5 * l.font;
    let right = size.x - 4.0 * l.k;
    let chars = text.chars().count().max(1) as f32;
    let font = (l.font * 1.2).min((right - left) / (0.5 * chars));
    let half = 0.25 * font * chars;
    let centre = ((l.plot_min.x + l.plot_max.x) * 0.5)
        .max(left + half)
        .min(right - half);
    dd.label(
        LabelPos::Screen(Vec2::new(centre, 4.0 * l.k)),
        &text,
        font.max(6.0),
        INK,
        Anchor::CenterTop,
    );
}

/// The legend of the layers on, below the colour bar when there is one.
fn legend(ctx: &FrameCtx, below_colorbar: bool, size: Vec2, dd: &mut DrawData) {
    let (l, k) = (&ctx.layout, ctx.layout.k);
    let entries = ctx.styles.legend(
        ctx.layers,
        LegendFacts {
            ghost: ctx.ghost.is_some(),
            ..LegendFacts::of(ctx.run)
        },
    );
    let top = if below_colorbar {
        l.plot_min.y + 254.0 * k
    } else {
        l.plot_min.y
    };
    // Shrink the legend's font when its rows would run off the bottom of small frames.
    let available = size.y - top - 8.0 * k - 12.0;
    let font = (l.font * 0.92).min(available / (1.5 * entries.len().max(1) as f32));
    add_legend(
        dd,
        &ctx.camera,
        Vec2::new(l.column_x - 4.0 * k, top),
        &entries,
        1,
        font.max(5.0),
        l.column_w,
    );
}

fn trim(x: f32) -> String {
    let s = format!("{x:.3}");
    s.trim_end_matches('0').trim_end_matches('.').to_owned()
}

/// The instants of a `time` export at `fps` frames per second, from 0, ending at the run's end.
pub fn time_frames(run: &Run, fps: f64) -> Vec<f64> {
    let end = run.duration();
    let n = (end * fps).floor() as usize;
    let mut times: Vec<f64> = (0..=n).map(|i| i as f64 / fps).collect();
    // The last frame shows the end: the robot at rest, or a collided run's contact.
    if times.last().is_some_and(|t| end - t > 1e-9) {
        times.push(end);
    }
    times
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::planner::PlannerKind;
    use crate::render::overlay::Swatch;
    use crate::render::{MarkerShape, Primitive};

    #[test]
    fn time_frames_end_with_the_run() {
        let path = concat!(env!("CARGO_MANIFEST_DIR"), "/worlds/s1.toml");
        let run = crate::sim::simulate(
            &crate::world::load_world(path).unwrap(),
            crate::planner::PlannerKind::Dpna,
        );
        let t = time_frames(&run, 4.0);
        assert_eq!((t[0], t[1]), (0.0, 0.25));
        assert_eq!(*t.last().unwrap(), run.duration());
        assert!(
            t.windows(2)
                .all(|w| w[1] > w[0] && w[1] - w[0] <= 0.25 + 1e-9)
        );
    }

    #[test]
    fn layer_lists_parse() {
        assert_eq!(Layers::parse("all").unwrap(), Layers::all());
        let l = Layers::parse("all,-field,-legend").unwrap();
        assert!(!l.has(Layer::Field) && !l.has(Layer::Legend) && l.has(Layer::Dp));
        let l = Layers::parse("robot, dp").unwrap();
        assert!(l.has(Layer::Robot) && l.has(Layer::Dp) && !l.has(Layer::Grid));
        assert!(
            Layers::parse("robot,nonsense")
                .unwrap_err()
                .contains("unknown layer")
        );
        for blank in ["", " , ", "all,-all", "-robot"] {
            assert!(
                Layers::parse(blank)
                    .unwrap_err()
                    .contains("selects no layer"),
                "{blank:?}"
            );
        }
    }

    #[test]
    fn a_collided_runs_last_displacement_frame_marks_the_contact() {
        // The contact ends the last displacement's motion, after its planning (the frame's
        // time): S1's run given one, half a second into that motion.
        let path = concat!(env!("CARGO_MANIFEST_DIR"), "/worlds/s1.toml");
        let mut run = crate::sim::simulate(
            &crate::world::load_world(path).unwrap(),
            crate::planner::PlannerKind::Dpna,
        );
        let last = run.displacements.len() - 1;
        let after = run
            .trajectory
            .iter()
            .find(|s| s.t >= run.displacements[last].time + 0.5)
            .expect("the last motion lasts half a second")
            .t;
        run.contact = Some(crate::sim::Contact {
            time: after,
            position: run.displacements[last].position,
            with: crate::world::ContactWith::Bounds,
        });
        let size = Vec2::new(320.0, 200.0);
        let style = Styles::at(layout(size, false, 1.0).k).contact;
        let at = run.displacements[last].position;
        // The legend shows the marker too (not at the contact, not at its size).
        let marks = |frame: Frame| {
            let scene = build_scene(&run, frame, Layers::all(), size, None);
            scene.data.items.iter().any(|p| {
                matches!(p, Primitive::Marker { pos, shape, size_px, color, .. }
                    if *pos == at && *shape == style.shape && *size_px == style.size
                        && *color == style.color)
            })
        };
        assert!(marks(Frame::Displacement(last)));
        assert!(!marks(Frame::Displacement(last - 1)));
        assert!(!marks(Frame::Time(after - 0.1)));
        assert!(marks(Frame::Time(after)));
    }

    #[test]
    fn nice_steps() {
        assert_eq!(nice_step(40.0, 8.0), 5.0);
        assert_eq!(nice_step(2000.0, 8.0), 500.0);
        assert_eq!(nice_step(10.0, 8.0), 2.0);
    }

    /// Whether `dd` holds a primitive drawn the way `swatch` shows it.
    fn draws(dd: &DrawData, swatch: &Swatch) -> bool {
        // A swatch in the colour map's middle stands for items coloured by the map (APF's U,
        // DWA's G): any colour, the rest of the style exact.
        let mapped = |c: &crate::render::Rgba| c[..3] == colormap(0.6)[..3];
        dd.items.iter().any(|p| match (swatch, p) {
            (Swatch::Line(s), Primitive::Polyline { stroke, .. }) if mapped(&s.color) => {
                stroke.width_px == s.width_px && stroke.dash == s.dash
            }
            (Swatch::Fill(f, o), Primitive::Polygon { outline, .. }) if mapped(f) => outline == o,
            // A circle (r_pv) is shown as a line sample.
            (Swatch::Line(s), Primitive::Polyline { stroke, .. })
            | (Swatch::Line(s), Primitive::Ring { stroke, .. })
            | (Swatch::Ring(s), Primitive::Ring { stroke, .. }) => stroke == s,
            (Swatch::Fill(f, o), Primitive::Disc { fill, outline, .. })
            | (Swatch::Fill(f, o), Primitive::Polygon { fill, outline, .. }) => {
                fill == f && outline == o
            }
            (Swatch::Fill(..), Primitive::Field(_)) => true,
            (
                Swatch::Marker(shape, _, color, outline),
                Primitive::Marker {
                    shape: s,
                    color: c,
                    outline: o,
                    ..
                },
            ) => {
                // Fresh candidates take their colour from the map; the rest are exact.
                s == shape
                    && o == outline
                    && (c == color || *shape == MarkerShape::Circle && outline.is_some())
            }
            _ => false,
        })
    }

    #[test]
    fn every_legend_row_is_drawn_by_its_layer_with_the_same_style() {
        // u_trap has revisits and blocked candidates; a moving obstacle shuttles across the
        // robot's way out of the trap (candidates it rules out), and the run is given a contact
        // to draw.
        let path = concat!(env!("CARGO_MANIFEST_DIR"), "/worlds/u_trap.toml");
        let mut world = crate::world::load_world(path).unwrap();
        let (start, goal) = (world.start.position, world.final_goal());
        let across = (goal - start).normalize_or_zero().perp() * 6.0;
        let centre = start + (goal - start) * 0.15;
        world.moving_obstacles.push(crate::world::MovingObstacle {
            shape: Shape::Circle {
                center: centre - across,
                radius: 0.5,
            },
            path: vec![centre - across, centre + across],
            speed: 2.0,
            mode: crate::world::MotionMode::PingPong,
        });
        let mut run = crate::sim::simulate(&world, crate::planner::PlannerKind::Dpna);
        run.contact = Some(crate::sim::Contact {
            time: 0.0,
            position: start,
            with: crate::world::ContactWith::Bounds,
        });
        // The memory layer draws only while a leg routes: the nested trap's run does.
        let nested = crate::world::load_world(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/worlds/nested_trap.toml"
        ))
        .unwrap();
        let nested = crate::sim::simulate(&nested, crate::planner::PlannerKind::Dpna);
        // Where a displacement was planned on the move: continuous motion's.
        let mut s1 =
            crate::world::load_world(concat!(env!("CARGO_MANIFEST_DIR"), "/worlds/s1.toml"))
                .unwrap();
        s1.controller.motion = crate::world::Motion::Continuous;
        let through = crate::sim::simulate(&s1, crate::planner::PlannerKind::Dpna);
        // Each classic planner on S1 (APF's local minimum: in the U trap, where it stalls).
        s1.controller.motion = crate::world::Motion::Stop;
        let u_trap =
            crate::world::load_world(concat!(env!("CARGO_MANIFEST_DIR"), "/worlds/u_trap.toml"))
                .unwrap();
        let classic = |k: PlannerKind, w: &World| crate::sim::simulate(w, k);
        let apf_stalled = classic(PlannerKind::Apf, &u_trap);
        assert_eq!(apf_stalled.status, crate::sim::RunStatus::Stuck);
        let classics: Vec<(PlannerKind, crate::sim::Run)> = PlannerKind::ALL
            .into_iter()
            .filter(|k| k.classic().is_some())
            .map(|k| (k, classic(k, &s1)))
            .collect();
        let size = Vec2::new(640.0, 360.0);
        let rows = Styles::at(layout(size, true, 1.0).k).legend_rows();
        let facts = |planner| LegendFacts {
            moving: true,
            contact: true,
            route: true,
            look_ahead: true,
            planner,
            ghost: true,
        };
        // Every row is listed for one planner or another when every layer is on; the
        // candidates' rows only for DPNA, a classic's only for it.
        let mut listed = std::collections::HashSet::new();
        for k in PlannerKind::ALL {
            let legend = Styles::at(1.0).legend(Layers::all(), facts(k));
            let has = |label: &str| legend.iter().any(|e| e.label == label);
            assert_eq!(
                has("candidate u_j, coloured by F"),
                k.classic().is_none(),
                "{k:?}"
            );
            assert_eq!(
                has("rollout (v, w), coloured by G"),
                k == PlannerKind::Dwa,
                "{k:?}"
            );
            listed.extend(legend.into_iter().map(|e| e.label));
        }
        assert_eq!(
            listed.len(),
            rows.len(),
            "every row is listed for some planner"
        );
        for crate::render::style::LegendRow {
            layer,
            swatch,
            label,
            shown,
        } in rows
        {
            let planner = match shown {
                crate::render::style::Shown::WithPlanner(k) => k,
                _ => PlannerKind::Dpna,
            };
            let layers = Layers::NONE.with(layer).with(Layer::Legend);
            let legend = Styles::at(layout(size, true, 1.0).k).legend(layers, facts(planner));
            assert!(legend.iter().any(|e| e.label == label), "{label} listed");
            // Some displacement's frame draws it (a revisit, a mover's conflict: not every one).
            let run = if layer == Layer::Memory {
                &nested
            } else if label.contains("on the move") {
                &through
            } else if label.contains("local minimum") {
                &apf_stalled
            } else if planner != PlannerKind::Dpna {
                &classics.iter().find(|(k, _)| *k == planner).unwrap().1
            } else {
                &run
            };
            // The ghost's rows need a run to compare with: S1's, beside the U trap's.
            let ghost = (layer == Layer::Ghost).then_some(&classics[0].1);
            let drawn_somewhere = (0..run.displacements.len()).any(|m| {
                let options = SceneOptions {
                    ghost,
                    ..SceneOptions::default()
                };
                let scene = build_scene_with(run, Frame::Displacement(m), layers, size, &options);
                // The legend's own swatches are primitives too: look only before them.
                let mut drawn = scene.data;
                let legend_start = drawn
                    .items
                    .iter()
                    .rposition(|p| matches!(p, Primitive::Clip(None)))
                    .unwrap();
                drawn.items.truncate(legend_start);
                draws(&drawn, &swatch)
            });
            assert!(
                drawn_somewhere,
                "{label}: {swatch:?} is not what {layer:?} draws"
            );
        }
    }
}
