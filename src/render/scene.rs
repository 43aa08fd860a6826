//! The scene builder: a [`Run`] and a frame (one displacement, or one instant of the motion)
//! in, [`DrawData`] out. Used alike by headless export and by the application, so a PNG and
//! the window show the same picture.
//!
//! Frames: the world is y up in world units; the [`Camera2D`] maps it to screen pixels (y down).

use super::field::{FieldInputs, FieldLayer, FieldParams, FieldRegion};
use super::overlay::{Axes, LegendEntry, Swatch, add_axes, add_legend};
use super::{Anchor, Camera2D, DrawData, LabelPos, MarkerShape, Radius, Rgba, Stroke, colormap};
use crate::planner::Displacement;
use crate::sim::Run;
use crate::world::{PlannerParams, Shape};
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
    /// The legend.
    Legend,
}

impl Layer {
    /// Every layer, in drawing order of the legend.
    pub const ALL: [Layer; 18] = [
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
        Layer::Waypoints,
        Layer::Reference,
        Layer::Trajectory,
        Layer::Endpoints,
        Layer::Field,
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
            Layer::Waypoints => "waypoints",
            Layer::Reference => "reference",
            Layer::Trajectory => "trajectory",
            Layer::Endpoints => "endpoints",
            Layer::Field => "field",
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
    /// Paints the parts egui draws directly (the colour bar).
    pub fn paint_overlay(&self, painter: &egui::Painter) {
        if let Some(bar) = &self.colorbar {
            super::overlay::paint_colorbar(
                painter,
                egui::Rect::from_min_max(
                    egui::pos2(bar.rect[0].x, bar.rect[0].y),
                    egui::pos2(bar.rect[1].x, bar.rect[1].y),
                ),
                bar.range,
                6,
                &bar.title,
                self.font_px * 0.92,
            );
        }
    }
}

const OBSTACLE: Rgba = [0.27, 0.27, 0.29, 1.0];
const MOVING: Rgba = [0.80, 0.35, 0.10, 0.9];
const DP_BLUE: Rgba = [0.12, 0.47, 0.71, 1.0];
const VP_PURPLE: Rgba = [0.58, 0.40, 0.74, 1.0];
const RD_ORANGE: Rgba = [1.0, 0.50, 0.05, 1.0];
const RED: Rgba = [0.84, 0.15, 0.16, 1.0];
const MAGENTA: Rgba = [0.93, 0.0, 0.93, 1.0];
const ROBOT_GREEN: Rgba = [0.17, 0.63, 0.17, 1.0];
const INK: Rgba = [0.1, 0.1, 0.1, 1.0];
const GREY: Rgba = [0.45, 0.45, 0.45, 0.9];
const PALE: Rgba = [0.72, 0.72, 0.72, 1.0];
const REFERENCE: Rgba = [0.0, 0.55, 0.85, 0.9];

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

fn layout(size: Vec2, legend: bool) -> Layout {
    let k = (size.y / 720.0).clamp(0.4, 3.0);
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

/// The camera that fits `run`'s world into a frame of `size` px with `layers` (leaves room for
/// the legend column when it is on).
pub fn fit_camera(run: &Run, layers: Layers, size: Vec2) -> Camera2D {
    let l = layout(size, layers.has(Layer::Legend));
    let (lo, hi) = world_box(run);
    Camera2D::fit_into(lo, hi, size, l.plot_min, l.plot_max)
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
pub fn field_layer(d: &Displacement, planner: &PlannerParams, f_range: [f32; 2]) -> FieldLayer {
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

fn shape(dd: &mut DrawData, s: &Shape, fill: Rgba, outline: Option<Stroke>) {
    match s {
        Shape::Circle { center, radius } => {
            dd.disc(*center, Radius::World(*radius), fill, outline);
        }
        Shape::Rect { min, max } => {
            dd.rect(*min, *max, fill, outline);
        }
        Shape::Polygon(v) => {
            dd.polygon(v, fill, outline);
        }
    }
}

fn robot_body(dd: &mut DrawData, p: Vec2, heading: f32, radius: f32, k: f32) {
    dd.disc(
        p,
        Radius::World(radius),
        [0.17, 0.63, 0.17, 0.55],
        Some(Stroke::solid(1.5 * k, ROBOT_GREEN)),
    );
    let fwd = Vec2::from_angle(heading);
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
        dd.polygon(&pts, [0.1, 0.25, 0.1, 1.0], None);
    }
    dd.line(
        p,
        p + fwd * radius * 1.35,
        Stroke::solid(2.2 * k, [0.05, 0.3, 0.05, 1.0]),
    );
    dd.disc(p, Radius::Px(2.5 * k), INK, None);
}

/// Builds frame `frame` of `run` with `layers`, for a target of `size` px seen through
/// `camera` (None: fit the world into the plot area).
pub fn build_scene(
    run: &Run,
    frame: Frame,
    layers: Layers,
    size: Vec2,
    camera: Option<Camera2D>,
) -> Scene {
    let w = &run.world;
    let l = layout(size, layers.has(Layer::Legend));
    let k = l.k;
    let camera = camera.unwrap_or_else(|| fit_camera(run, layers, size));
    let (d, robot, heading, time) = frame_state(run, frame);
    let mut dd = DrawData::new();
    let units = w.units.as_deref().unwrap_or("");
    let unit_suffix = if units.is_empty() {
        String::new()
    } else {
        format!(" [{units}]")
    };

    if layers.has(Layer::Grid) {
        let view_lo = camera.screen_to_world(Vec2::new(l.plot_min.x, l.plot_max.y));
        let view_hi = camera.screen_to_world(Vec2::new(l.plot_max.x, l.plot_min.y));
        let step = nice_step((view_hi - view_lo).max_element(), 8.0);
        let x_title = format!("x{unit_suffix}");
        let y_title = format!("y{unit_suffix}");
        add_axes(
            &mut dd,
            &camera,
            &Axes {
                min: view_lo,
                max: view_hi,
                step,
                x_title: &x_title,
                y_title: &y_title,
                font_px: l.font,
            },
        );
    }
    dd.clip(l.plot_min, l.plot_max);
    if let Some(b) = w.bounds {
        dd.closed_polyline(
            &[
                b.min,
                Vec2::new(b.max.x, b.min.y),
                b.max,
                Vec2::new(b.min.x, b.max.y),
            ],
            Stroke::solid(3.0 * k, OBSTACLE),
        );
    }
    if layers.has(Layer::Obstacles) {
        for s in &w.obstacles {
            shape(&mut dd, s, OBSTACLE, None);
        }
    }
    if layers.has(Layer::Moving) {
        for m in &w.moving_obstacles {
            dd.polyline(&m.path, Stroke::dashed(1.2 * k, MOVING, 4.0 * k, 4.0 * k));
            shape(
                &mut dd,
                &m.shape_at(time),
                [0.80, 0.35, 0.10, 0.75],
                Some(Stroke::solid(1.5 * k, MOVING)),
            );
        }
    }

    let mut colorbar = None;
    if let Some(d) = d {
        let range = f_range(d);
        if layers.has(Layer::History) {
            for q in &d.earlier_positions {
                dd.ring(
                    *q,
                    Radius::World(w.planner.search_radius),
                    Stroke::dashed(1.0 * k, [0.45, 0.45, 0.45, 0.8], 5.0 * k, 4.0 * k),
                );
            }
        }
        if layers.has(Layer::Field) {
            dd.field(field_layer(d, &w.planner, range));
        }
        if layers.has(Layer::Rays) {
            for i in 0..d.scan.len() {
                dd.line(
                    d.position,
                    d.scan.dp_point(i),
                    Stroke::solid(0.6 * k, [0.12, 0.47, 0.71, 0.25]),
                );
            }
        }
        if layers.has(Layer::Dp) {
            dd.closed_polyline(
                &d.scan.dp_points(),
                Stroke::dashed(1.4 * k, DP_BLUE, 6.0 * k, 4.0 * k),
            );
        }
        if layers.has(Layer::VirtualPolygon) {
            dd.ring(
                d.position,
                Radius::World(d.virtual_radius),
                Stroke::dashed(1.6 * k, VP_PURPLE, 0.1, 3.5 * k),
            );
        }
        if layers.has(Layer::SearchDisk) {
            dd.ring(
                d.position,
                Radius::World(d.search_radius),
                Stroke::solid(2.0 * k, RD_ORANGE),
            );
        }
        if layers.has(Layer::Candidates) {
            let t_of = |f: f32| (f - range[0]) / (range[1] - range[0]);
            // Markers shrink with the candidates' spacing so the field stays visible between.
            let spacing = camera.world_len_to_px(
                d.search_radius * (std::f32::consts::PI / d.candidates.len().max(1) as f32).sqrt(),
            );
            let size = (spacing * 0.75).clamp(2.5 * k, 6.5 * k);
            // B = inf first, in one batch: one draw call per marker shape, not per candidate.
            for c in d.candidates.iter().filter(|c| !c.terms.f.is_finite()) {
                dd.marker(c.point, MarkerShape::Cross, size * 0.8, GREY, None);
            }
            for c in d.candidates.iter().filter(|c| c.terms.f.is_finite()) {
                let t = &c.terms;
                if t.revisited {
                    dd.marker(c.point, MarkerShape::Circle, size * 0.8, PALE, None);
                } else {
                    dd.marker(
                        c.point,
                        MarkerShape::Circle,
                        size,
                        colormap(t_of(t.f)),
                        Some((0.8 * k, [1.0, 1.0, 1.0, 0.9])),
                    );
                }
            }
        }
        if layers.has(Layer::Candidates) || layers.has(Layer::Field) {
            colorbar = Some(ColorBar {
                rect: [
                    Vec2::new(l.column_x, l.plot_min.y),
                    Vec2::new(l.column_x + 14.0 * k, l.plot_min.y + 230.0 * k),
                ],
                range,
                title: "F = d_of + a/d_O + a*C + B".into(),
            });
        }
        if layers.has(Layer::ObstaclePoints) {
            for q in &d.obstacle_points {
                dd.marker(*q, MarkerShape::Asterisk, 7.0 * k, RED, None);
            }
        }
    }

    // Paths: the tracked trajectory and the reference up to the frame's time.
    let last = run.sample_index_at(time);
    let stride = (last / 4000).max(1);
    if layers.has(Layer::Reference) && last > 0 {
        let pts: Vec<Vec2> = run.trajectory[..=last]
            .iter()
            .step_by(stride)
            .map(|s| Vec2::new(s.reference.x as f32, s.reference.y as f32))
            .collect();
        dd.polyline(&pts, Stroke::dashed(1.4 * k, REFERENCE, 5.0 * k, 3.0 * k));
    }
    if layers.has(Layer::Trajectory) && last > 0 {
        let mut pts: Vec<Vec2> = run.trajectory[..=last]
            .iter()
            .step_by(stride)
            .map(|s| Vec2::new(s.pose.x as f32, s.pose.y as f32))
            .collect();
        pts.push(robot);
        dd.polyline(&pts, Stroke::solid(1.8 * k, INK));
    }
    let shown_waypoints = match frame {
        Frame::Displacement(_) => d.map_or(1, |d| d.index + 1),
        Frame::Time(_) => {
            // Waypoint i + 1 is where displacement i ended: when the next one was planned.
            let driven = run.displacements.iter().filter(|x| x.arrival.is_some());
            1 + driven
                .filter(|x| {
                    let done = run
                        .displacements
                        .get(x.index + 1)
                        .map_or(run.duration(), |n| n.time);
                    done <= time
                })
                .count()
        }
    };
    if layers.has(Layer::Waypoints) {
        for q in run.waypoints.iter().take(shown_waypoints) {
            dd.ring(*q, Radius::Px(4.5 * k), Stroke::solid(1.5 * k, INK));
        }
    }
    if layers.has(Layer::Endpoints) {
        dd.marker(
            w.start.position,
            MarkerShape::Square,
            10.0 * k,
            ROBOT_GREEN,
            Some((1.0 * k, INK)),
        );
        let many = w.goals.len() > 1;
        for (i, g) in w.goals.iter().enumerate() {
            dd.marker(*g, MarkerShape::Plus, 16.0 * k, RED, None);
            let text = if many {
                format!("goal {}", i + 1)
            } else {
                "goal".into()
            };
            dd.label(
                LabelPos::Screen(camera.world_to_screen(*g) + Vec2::new(0.0, 10.0 * k)),
                &text,
                l.font,
                RED,
                Anchor::CenterTop,
            );
        }
    }
    if layers.has(Layer::Robot) {
        robot_body(&mut dd, robot, heading, w.robot.radius, k);
    }
    if let Some(target) = d.and_then(|d| d.local_objective())
        && layers.has(Layer::Objective)
    {
        let from = d.map_or(robot, |d| d.position);
        dd.line(
            from,
            target,
            Stroke::dashed(1.2 * k, MAGENTA, 3.0 * k, 3.0 * k),
        );
        dd.marker(
            target,
            MarkerShape::Star,
            20.0 * k,
            MAGENTA,
            Some((1.2 * k, INK)),
        );
    }
    dd.no_clip();

    if layers.has(Layer::Grid) {
        let title = match (frame, d) {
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
                time,
                d.map_or(0, |d| d.index),
                run.displacement_count(),
                run.planner.name()
            ),
        };
        dd.label(
            LabelPos::Screen(Vec2::new((l.plot_min.x + l.plot_max.x) * 0.5, 12.0 * k)),
            &title,
            l.font * 1.2,
            INK,
            Anchor::CenterTop,
        );
    }
    if layers.has(Layer::Legend) {
        let entries = legend_entries(layers, k, w.moving_obstacles.is_empty());
        let top = if colorbar.is_some() {
            l.plot_min.y + 254.0 * k
        } else {
            l.plot_min.y
        };
        // Shrink the legend's font when its rows would run off the bottom of small frames.
        let available = size.y - top - 8.0 * k - 12.0;
        let font = (l.font * 0.92).min(available / (1.5 * entries.len().max(1) as f32));
        add_legend(
            &mut dd,
            &camera,
            Vec2::new(l.column_x - 4.0 * k, top),
            &entries,
            1,
            font.max(5.0),
            l.column_w,
        );
    }
    Scene {
        data: dd,
        camera,
        colorbar,
        font_px: l.font,
    }
}

fn trim(x: f32) -> String {
    let s = format!("{x:.3}");
    s.trim_end_matches('0').trim_end_matches('.').to_string()
}

fn legend_entries(layers: Layers, k: f32, no_moving: bool) -> Vec<LegendEntry> {
    let mut v: Vec<(Swatch, &str)> = Vec::new();
    let on = |l: Layer| layers.has(l);
    if on(Layer::Obstacles) {
        v.push((Swatch::Fill(OBSTACLE, None), "obstacle"));
    }
    if on(Layer::Moving) && !no_moving {
        v.push((
            Swatch::Fill(
                [0.80, 0.35, 0.10, 0.75],
                Some(Stroke::solid(1.5 * k, MOVING)),
            ),
            "moving obstacle, its path",
        ));
    }
    if on(Layer::Dp) {
        v.push((
            Swatch::Line(Stroke::dashed(1.4 * k, DP_BLUE, 6.0 * k, 4.0 * k)),
            "delimiting polygon DP (K rays)",
        ));
    }
    if on(Layer::VirtualPolygon) {
        v.push((
            Swatch::Line(Stroke::dashed(1.6 * k, VP_PURPLE, 0.1, 3.5 * k)),
            "virtual polygon r_pv",
        ));
    }
    if on(Layer::ObstaclePoints) {
        v.push((
            Swatch::Marker(MarkerShape::Asterisk, 8.0 * k, RED, None),
            "obstacle points u^O (L)",
        ));
    }
    if on(Layer::SearchDisk) {
        v.push((
            Swatch::Ring(Stroke::solid(2.0 * k, RD_ORANGE)),
            "search disk r_d",
        ));
    }
    if on(Layer::Candidates) {
        v.push((
            Swatch::Marker(
                MarkerShape::Circle,
                6.5 * k,
                colormap(0.4),
                Some((0.8 * k, [1.0; 4])),
            ),
            "candidate u_j, coloured by F",
        ));
        v.push((
            Swatch::Marker(MarkerShape::Cross, 6.0 * k, GREY, None),
            "B = inf (outside DP / unsafe)",
        ));
        v.push((
            Swatch::Marker(MarkerShape::Circle, 5.0 * k, PALE, None),
            "revisit: C = T",
        ));
    }
    if on(Layer::Field) {
        v.push((
            Swatch::Fill([0.8, 0.8, 0.8, 1.0], None),
            "field F(x, y); grey: C = T",
        ));
    }
    if on(Layer::Objective) {
        v.push((
            Swatch::Marker(MarkerShape::Star, 16.0 * k, MAGENTA, Some((1.0 * k, INK))),
            "local objective u_lo(m)",
        ));
    }
    if on(Layer::History) {
        v.push((
            Swatch::Ring(Stroke::dashed(
                1.0 * k,
                [0.45, 0.45, 0.45, 0.8],
                3.0 * k,
                2.0 * k,
            )),
            "r_d around earlier u_R(l)",
        ));
    }
    if on(Layer::Waypoints) {
        v.push((
            Swatch::Ring(Stroke::solid(1.5 * k, INK)),
            "waypoints u_R(0..m)",
        ));
    }
    if on(Layer::Trajectory) {
        v.push((
            Swatch::Line(Stroke::solid(1.8 * k, INK)),
            "tracked trajectory (SMC)",
        ));
    }
    if on(Layer::Reference) {
        v.push((
            Swatch::Line(Stroke::dashed(1.4 * k, REFERENCE, 5.0 * k, 3.0 * k)),
            "SMC reference",
        ));
    }
    if on(Layer::Robot) {
        v.push((
            Swatch::Fill(
                [0.17, 0.63, 0.17, 0.55],
                Some(Stroke::solid(1.5 * k, ROBOT_GREEN)),
            ),
            "robot (radius R), heading",
        ));
    }
    if on(Layer::Endpoints) {
        v.push((
            Swatch::Marker(
                MarkerShape::Square,
                9.0 * k,
                ROBOT_GREEN,
                Some((1.0 * k, INK)),
            ),
            "start",
        ));
        v.push((
            Swatch::Marker(MarkerShape::Plus, 13.0 * k, RED, None),
            "goal u_of",
        ));
    }
    v.into_iter()
        .map(|(swatch, label)| LegendEntry {
            swatch,
            label: label.to_owned(),
        })
        .collect()
}

/// The instants of a `time` export at `fps` frames per second, from 0 to the run's end.
pub fn time_frames(run: &Run, fps: f64) -> Vec<f64> {
    let n = (run.duration() * fps).floor() as usize;
    (0..=n).map(|i| i as f64 / fps).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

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
    fn nice_steps() {
        assert_eq!(nice_step(40.0, 8.0), 5.0);
        assert_eq!(nice_step(2000.0, 8.0), 500.0);
        assert_eq!(nice_step(10.0, 8.0), 2.0);
    }
}
