//! How each thing in a frame looks: one table ([`Styles`]) that the scene's layers draw with
//! and the legend shows, so a colour or a dash is changed here and nowhere else.
//!
//! Sizes are in px at scale `k` (1 at the reference frame size; [`Styles::at`] scales them).

use super::overlay::{LegendEntry, Swatch};
use super::scene::{Layer, Layers};
use super::{MarkerShape, Rgba, Stroke, colormap};
use crate::planner::PlannerKind;

const OBSTACLE: Rgba = [0.27, 0.27, 0.29, 1.0];
const MOVING: Rgba = [0.80, 0.35, 0.10, 0.9];
const DP_BLUE: Rgba = [0.12, 0.47, 0.71, 1.0];
const VP_PURPLE: Rgba = [0.58, 0.40, 0.74, 1.0];
const RD_ORANGE: Rgba = [1.0, 0.50, 0.05, 1.0];
const RED: Rgba = [0.84, 0.15, 0.16, 1.0];
const MAGENTA: Rgba = [0.93, 0.0, 0.93, 1.0];
const ROBOT_GREEN: Rgba = [0.17, 0.63, 0.17, 1.0];
/// Text and dark lines.
pub const INK: Rgba = [0.1, 0.1, 0.1, 1.0];
const GREY: Rgba = [0.45, 0.45, 0.45, 0.9];
const PALE: Rgba = [0.72, 0.72, 0.72, 1.0];
const REFERENCE: Rgba = [0.0, 0.55, 0.85, 0.9];
/// Where a displacement was planned on the move (continuous motion): teal.
const PLANNED_FROM: Rgba = [0.0, 0.6, 0.55, 1.0];

/// A point marker: its shape, its size in the scene and in the legend, colour and outline.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MarkerStyle {
    /// Shape.
    pub shape: MarkerShape,
    /// Size in the scene, px.
    pub size: f32,
    /// Size of its legend swatch, px (the legend's rows are smaller than some markers).
    pub legend_size: f32,
    /// Colour.
    pub color: Rgba,
    /// Outline: width (px) and colour.
    pub outline: Option<(f32, Rgba)>,
}

/// A filled shape: fill colour and optional outline.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FillStyle {
    /// Fill colour.
    pub fill: Rgba,
    /// Outline.
    pub outline: Option<Stroke>,
}

/// When a legend row is listed (besides its layer being on).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Shown {
    /// Always.
    Always,
    /// When the world has moving obstacles.
    WithMovers,
    /// When the run collided.
    WithContact,
    /// When the run routed through the map at some displacement.
    WithRoute,
    /// When a displacement was planned on the move, before u_R(m) (continuous motion).
    WithLookAhead,
    /// When DPNA or DPNA-GA planned the run (its candidates, F, r_d, revisits).
    WithCandidates,
    /// When this classic planner planned the run.
    WithPlanner(PlannerKind),
    /// When there is a run to compare with (the app's previous run).
    WithGhost,
}

/// What a frame's run holds, for the legend: which conditional rows it lists.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct LegendFacts {
    /// The world has moving obstacles.
    pub moving: bool,
    /// The run collided.
    pub contact: bool,
    /// The run routed through the map at some displacement.
    pub route: bool,
    /// A displacement was planned on the move.
    pub look_ahead: bool,
    /// The planner.
    pub planner: PlannerKind,
    /// A run to compare with is drawn.
    pub ghost: bool,
}

impl LegendFacts {
    /// The facts of `run`.
    pub fn of(run: &crate::sim::Run) -> Self {
        Self {
            moving: !run.world.moving_obstacles.is_empty(),
            contact: run.contact.is_some(),
            route: run.displacements.iter().any(|d| d.routed),
            look_ahead: run.displacements.iter().any(|d| d.planned_from.is_some()),
            planner: run.planner,
            ghost: false,
        }
    }
}

/// One row of the legend.
#[derive(Debug, Clone, PartialEq)]
pub struct LegendRow {
    /// The layer that draws it.
    pub layer: Layer,
    /// Its swatch: the style the layer draws with.
    pub swatch: Swatch,
    /// Its text.
    pub label: &'static str,
    /// When it is listed.
    pub shown: Shown,
}

/// Every style of a frame at one scale.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Styles {
    /// Static obstacles.
    pub obstacle: FillStyle,
    /// The world's bounds (walls).
    pub bounds: Stroke,
    /// A moving obstacle at the frame's time.
    pub moving: FillStyle,
    /// A moving obstacle's path.
    pub moving_path: Stroke,
    /// A moving obstacle where the planner predicted it over the displacement (drawn fading,
    /// at five instants).
    pub predicted_mover: FillStyle,
    /// One scan ray.
    pub ray: Stroke,
    /// The delimiting polygon DP.
    pub dp: Stroke,
    /// The virtual polygon (circle of radius r_pv).
    pub virtual_polygon: Stroke,
    /// An obstacle point u^O.
    pub obstacle_point: MarkerStyle,
    /// The r_d circle.
    pub search_disk: Stroke,
    /// A candidate with finite F (its colour comes from the colour map; `color` is the
    /// legend's sample). Its size shrinks with the candidates' spacing, up to `size`.
    pub candidate: MarkerStyle,
    /// A candidate with B = inf; drawn at `size / candidate.size` of a candidate's size.
    pub blocked: MarkerStyle,
    /// A revisited candidate, C = T; sized as `blocked`.
    pub revisit: MarkerStyle,
    /// A candidate with B = inf because its motion meets a predicted moving obstacle; sized
    /// as `blocked`.
    pub mover_blocked: MarkerStyle,
    /// The first contact of a collided run.
    pub contact: MarkerStyle,
    /// The legend's key for the evaluation field.
    pub field_key: FillStyle,
    /// The local objective u_lo(m).
    pub objective: MarkerStyle,
    /// The line from u_R to u_lo.
    pub objective_line: Stroke,
    /// Where the robot was when displacement m was planned on the move (continuous motion).
    pub planned_from: MarkerStyle,
    /// The line from there to u_R(m), the point it planned from.
    pub planned_from_line: Stroke,
    /// The r_d circle around an earlier position.
    pub history: Stroke,
    /// A map cell where the robot sensed a static obstacle (the memory layer).
    pub memory: FillStyle,
    /// The route to the goal through the map.
    pub route: Stroke,
    /// A waypoint u_R(m) (ring of radius `waypoint_radius`).
    pub waypoint: Stroke,
    /// Radius of a waypoint's ring, px.
    pub waypoint_radius: f32,
    /// The tracked trajectory.
    pub trajectory: Stroke,
    /// The SMC reference.
    pub reference: Stroke,
    /// The robot's body.
    pub robot: FillStyle,
    /// Its wheels.
    pub wheel: Rgba,
    /// Its heading line.
    pub heading: Stroke,
    /// The start.
    pub start: MarkerStyle,
    /// A goal (its label in the same colour).
    pub goal: MarkerStyle,
    /// APF: the potential U's heat map (its legend swatch).
    pub apf_heat: FillStyle,
    /// APF: the force F at the robot, and -grad U over the sensed disk.
    pub apf_force: Stroke,
    /// APF: the attraction F_att at the robot.
    pub apf_attraction: Stroke,
    /// APF: the repulsion F_rep at the robot.
    pub apf_repulsion: Stroke,
    /// APF: where the field stalls the robot (a local minimum).
    pub local_minimum: MarkerStyle,
    /// VFH: a free sector of the polar histogram (density below τ).
    pub vfh_free: FillStyle,
    /// VFH: a blocked sector.
    pub vfh_blocked: FillStyle,
    /// VFH: the threshold τ on the histogram's scale.
    pub vfh_threshold: Stroke,
    /// VFH: the steering direction; DWA: the chosen rollout.
    pub steer: Stroke,
    /// VFH: the goal's direction.
    pub goal_direction: Stroke,
    /// DWA: an admissible rollout (coloured by its score G when drawn).
    pub dwa_rollout: Stroke,
    /// DWA: a rollout that is not admissible.
    pub dwa_inadmissible: Stroke,
    /// Bug2: the m-line from the leg's start to the goal.
    pub m_line: Stroke,
    /// Bug2: a hit point H.
    pub hit_point: MarkerStyle,
    /// Bug2: a leave point.
    pub leave_point: MarkerStyle,
    /// Bug2: the boundary point followed.
    pub followed: MarkerStyle,
    /// The run to compare with: its tracked path.
    pub ghost_path: Stroke,
    /// The run to compare with: its waypoints.
    pub ghost_waypoint: Stroke,
}

impl Styles {
    /// The styles at scale `k`.
    pub fn at(k: f32) -> Self {
        Self {
            obstacle: FillStyle {
                fill: OBSTACLE,
                outline: None,
            },
            bounds: Stroke::solid(3.0 * k, OBSTACLE),
            moving: FillStyle {
                fill: [0.80, 0.35, 0.10, 0.75],
                outline: Some(Stroke::solid(1.5 * k, MOVING)),
            },
            moving_path: Stroke::dashed(1.2 * k, MOVING, 4.0 * k, 4.0 * k),
            predicted_mover: FillStyle {
                fill: [0.80, 0.35, 0.10, 0.22],
                outline: Some(Stroke::dashed(1.0 * k, MOVING, 3.0 * k, 3.0 * k)),
            },
            ray: Stroke::solid(0.6 * k, [0.12, 0.47, 0.71, 0.25]),
            dp: Stroke::dashed(1.4 * k, DP_BLUE, 6.0 * k, 4.0 * k),
            virtual_polygon: Stroke::dashed(1.6 * k, VP_PURPLE, 0.1, 3.5 * k),
            obstacle_point: MarkerStyle {
                shape: MarkerShape::Asterisk,
                size: 7.0 * k,
                legend_size: 8.0 * k,
                color: RED,
                outline: None,
            },
            search_disk: Stroke::solid(2.0 * k, RD_ORANGE),
            candidate: MarkerStyle {
                shape: MarkerShape::Circle,
                size: 6.5 * k,
                legend_size: 6.5 * k,
                color: colormap(0.4),
                outline: Some((0.8 * k, [1.0, 1.0, 1.0, 0.9])),
            },
            blocked: MarkerStyle {
                shape: MarkerShape::Cross,
                size: 0.8 * 6.5 * k,
                legend_size: 6.0 * k,
                color: GREY,
                outline: None,
            },
            revisit: MarkerStyle {
                shape: MarkerShape::Circle,
                size: 0.8 * 6.5 * k,
                legend_size: 5.0 * k,
                color: PALE,
                outline: None,
            },
            mover_blocked: MarkerStyle {
                shape: MarkerShape::Cross,
                size: 0.8 * 6.5 * k,
                legend_size: 6.0 * k,
                color: [0.90, 0.45, 0.0, 1.0],
                outline: None,
            },
            contact: MarkerStyle {
                shape: MarkerShape::Cross,
                size: 22.0 * k,
                legend_size: 12.0 * k,
                color: [0.85, 0.0, 0.0, 1.0],
                outline: None,
            },
            field_key: FillStyle {
                fill: [0.8, 0.8, 0.8, 1.0],
                outline: None,
            },
            objective: MarkerStyle {
                shape: MarkerShape::Star,
                size: 20.0 * k,
                legend_size: 16.0 * k,
                color: MAGENTA,
                outline: Some((1.2 * k, INK)),
            },
            objective_line: Stroke::dashed(1.2 * k, MAGENTA, 3.0 * k, 3.0 * k),
            planned_from: MarkerStyle {
                shape: MarkerShape::Plus,
                size: 16.0 * k,
                legend_size: 12.0 * k,
                color: PLANNED_FROM,
                outline: None,
            },
            planned_from_line: Stroke::dashed(1.2 * k, PLANNED_FROM, 2.0 * k, 2.0 * k),
            history: Stroke::dashed(1.0 * k, [0.45, 0.45, 0.45, 0.8], 5.0 * k, 4.0 * k),
            memory: FillStyle {
                fill: [0.95, 0.62, 0.15, 0.55],
                outline: None,
            },
            route: Stroke::dashed(2.0 * k, [0.85, 0.45, 0.0, 1.0], 6.0 * k, 3.0 * k),
            waypoint: Stroke::solid(1.5 * k, INK),
            waypoint_radius: 4.5 * k,
            trajectory: Stroke::solid(1.8 * k, INK),
            reference: Stroke::dashed(1.4 * k, REFERENCE, 5.0 * k, 3.0 * k),
            robot: FillStyle {
                fill: [0.17, 0.63, 0.17, 0.55],
                outline: Some(Stroke::solid(1.5 * k, ROBOT_GREEN)),
            },
            wheel: [0.1, 0.25, 0.1, 1.0],
            heading: Stroke::solid(2.2 * k, [0.05, 0.3, 0.05, 1.0]),
            start: MarkerStyle {
                shape: MarkerShape::Square,
                size: 10.0 * k,
                legend_size: 9.0 * k,
                color: ROBOT_GREEN,
                outline: Some((1.0 * k, INK)),
            },
            goal: MarkerStyle {
                shape: MarkerShape::Plus,
                size: 16.0 * k,
                legend_size: 13.0 * k,
                color: RED,
                outline: None,
            },
            apf_heat: FillStyle {
                fill: colormap(0.6),
                outline: None,
            },
            apf_force: Stroke::solid(2.6 * k, MAGENTA),
            apf_attraction: Stroke::solid(2.0 * k, ROBOT_GREEN),
            apf_repulsion: Stroke::solid(2.0 * k, RED),
            local_minimum: MarkerStyle {
                shape: MarkerShape::Cross,
                size: 18.0 * k,
                legend_size: 12.0 * k,
                color: MAGENTA,
                outline: None,
            },
            vfh_free: FillStyle {
                fill: [0.17, 0.63, 0.17, 0.45],
                outline: None,
            },
            vfh_blocked: FillStyle {
                fill: [0.84, 0.15, 0.16, 0.5],
                outline: None,
            },
            vfh_threshold: Stroke::dashed(1.2 * k, INK, 3.0 * k, 3.0 * k),
            steer: Stroke::solid(3.0 * k, MAGENTA),
            goal_direction: Stroke::dashed(1.4 * k, RED, 5.0 * k, 3.0 * k),
            dwa_rollout: Stroke::solid(1.2 * k, colormap(0.6)),
            dwa_inadmissible: Stroke::solid(0.8 * k, [0.6, 0.6, 0.6, 0.6]),
            m_line: Stroke::dashed(1.6 * k, [0.2, 0.2, 0.7, 1.0], 7.0 * k, 4.0 * k),
            hit_point: MarkerStyle {
                shape: MarkerShape::Cross,
                size: 14.0 * k,
                legend_size: 11.0 * k,
                color: RD_ORANGE,
                outline: None,
            },
            leave_point: MarkerStyle {
                shape: MarkerShape::Square,
                size: 10.0 * k,
                legend_size: 9.0 * k,
                color: [0.2, 0.2, 0.7, 1.0],
                outline: Some((1.0 * k, INK)),
            },
            followed: MarkerStyle {
                shape: MarkerShape::Circle,
                size: 9.0 * k,
                legend_size: 8.0 * k,
                color: RD_ORANGE,
                outline: Some((1.0 * k, INK)),
            },
            ghost_path: Stroke::dashed(2.4 * k, [0.45, 0.55, 0.85, 0.55], 6.0 * k, 3.0 * k),
            ghost_waypoint: Stroke::solid(1.2 * k, [0.45, 0.55, 0.85, 0.6]),
        }
    }

    /// The legend's rows, in order.
    pub fn legend_rows(&self) -> Vec<LegendRow> {
        let marker = |m: MarkerStyle| Swatch::Marker(m.shape, m.legend_size, m.color, m.outline);
        let fill = |f: FillStyle| Swatch::Fill(f.fill, f.outline);
        let row = |layer, swatch, label, shown| LegendRow {
            layer,
            swatch,
            label,
            shown,
        };
        vec![
            row(
                Layer::Obstacles,
                fill(self.obstacle),
                "obstacle",
                Shown::Always,
            ),
            row(
                Layer::Moving,
                fill(self.moving),
                "moving obstacle, its path",
                Shown::WithMovers,
            ),
            row(
                Layer::Moving,
                fill(self.predicted_mover),
                "mover as predicted over m",
                Shown::WithMovers,
            ),
            row(
                Layer::Dp,
                Swatch::Line(self.dp),
                "delimiting polygon DP (K rays)",
                Shown::Always,
            ),
            row(
                Layer::VirtualPolygon,
                Swatch::Line(self.virtual_polygon),
                "virtual polygon r_pv",
                Shown::Always,
            ),
            row(
                Layer::ObstaclePoints,
                marker(self.obstacle_point),
                "obstacle points u^O (L)",
                Shown::Always,
            ),
            row(
                Layer::SearchDisk,
                Swatch::Ring(self.search_disk),
                "search disk r_d",
                Shown::WithCandidates,
            ),
            row(
                Layer::Candidates,
                marker(self.candidate),
                "candidate u_j, coloured by F",
                Shown::WithCandidates,
            ),
            row(
                Layer::Candidates,
                marker(self.blocked),
                "B = inf (outside DP / unsafe)",
                Shown::WithCandidates,
            ),
            row(
                Layer::Candidates,
                marker(self.revisit),
                "revisit: C = T",
                Shown::WithCandidates,
            ),
            row(
                Layer::Candidates,
                marker(self.mover_blocked),
                "B = inf: meets a predicted mover",
                Shown::WithMovers,
            ),
            row(
                Layer::Field,
                fill(self.field_key),
                "field F(x, y); grey: C = T",
                Shown::WithCandidates,
            ),
            row(
                Layer::Objective,
                marker(self.objective),
                "local objective u_lo(m)",
                Shown::Always,
            ),
            row(
                Layer::History,
                Swatch::Ring(self.history),
                "r_d around earlier u_R(l)",
                Shown::WithCandidates,
            ),
            row(
                Layer::Memory,
                fill(self.memory),
                "remembered obstacle points (map)",
                Shown::WithRoute,
            ),
            row(
                Layer::Memory,
                Swatch::Line(self.route),
                "route through the map (d_route)",
                Shown::WithRoute,
            ),
            row(
                Layer::Objective,
                marker(self.planned_from),
                "planned here, on the move, from u_R(m)",
                Shown::WithLookAhead,
            ),
            row(
                Layer::Waypoints,
                Swatch::Ring(self.waypoint),
                "waypoints u_R(0..m)",
                Shown::Always,
            ),
            row(
                Layer::Trajectory,
                Swatch::Line(self.trajectory),
                "tracked trajectory (SMC)",
                Shown::Always,
            ),
            row(
                Layer::Reference,
                Swatch::Line(self.reference),
                "SMC reference",
                Shown::Always,
            ),
            row(
                Layer::Robot,
                fill(self.robot),
                "robot (radius R), heading",
                Shown::Always,
            ),
            row(Layer::Endpoints, marker(self.start), "start", Shown::Always),
            row(
                Layer::Endpoints,
                marker(self.goal),
                "goal u_of",
                Shown::Always,
            ),
            row(
                Layer::Robot,
                marker(self.contact),
                "first contact (collided)",
                Shown::WithContact,
            ),
            row(
                Layer::Ghost,
                Swatch::Line(self.ghost_path),
                "previous run (compare)",
                Shown::WithGhost,
            ),
            row(
                Layer::Ghost,
                Swatch::Ring(self.ghost_waypoint),
                "its waypoints",
                Shown::WithGhost,
            ),
            row(
                Layer::Planner,
                fill(self.apf_heat),
                "potential U = U_att + U_rep",
                Shown::WithPlanner(PlannerKind::Apf),
            ),
            row(
                Layer::Planner,
                Swatch::Line(self.apf_force),
                "force F = -grad U",
                Shown::WithPlanner(PlannerKind::Apf),
            ),
            row(
                Layer::Planner,
                Swatch::Line(self.apf_attraction),
                "attraction F_att",
                Shown::WithPlanner(PlannerKind::Apf),
            ),
            row(
                Layer::Planner,
                Swatch::Line(self.apf_repulsion),
                "repulsion F_rep",
                Shown::WithPlanner(PlannerKind::Apf),
            ),
            row(
                Layer::Planner,
                marker(self.local_minimum),
                "stalled: local minimum",
                Shown::WithPlanner(PlannerKind::Apf),
            ),
            row(
                Layer::Planner,
                fill(self.vfh_free),
                "polar histogram: free sector",
                Shown::WithPlanner(PlannerKind::Vfh),
            ),
            row(
                Layer::Planner,
                fill(self.vfh_blocked),
                "blocked sector (density >= tau)",
                Shown::WithPlanner(PlannerKind::Vfh),
            ),
            row(
                Layer::Planner,
                Swatch::Line(self.vfh_threshold),
                "threshold tau",
                Shown::WithPlanner(PlannerKind::Vfh),
            ),
            row(
                Layer::Planner,
                Swatch::Line(self.steer),
                "steering direction",
                Shown::WithPlanner(PlannerKind::Vfh),
            ),
            row(
                Layer::Planner,
                Swatch::Line(self.goal_direction),
                "goal direction",
                Shown::WithPlanner(PlannerKind::Vfh),
            ),
            row(
                Layer::Planner,
                Swatch::Line(self.dwa_rollout),
                "rollout (v, w), coloured by G",
                Shown::WithPlanner(PlannerKind::Dwa),
            ),
            row(
                Layer::Planner,
                Swatch::Line(self.dwa_inadmissible),
                "not admissible (cannot stop)",
                Shown::WithPlanner(PlannerKind::Dwa),
            ),
            row(
                Layer::Planner,
                Swatch::Line(self.steer),
                "chosen (v, w)",
                Shown::WithPlanner(PlannerKind::Dwa),
            ),
            row(
                Layer::Planner,
                Swatch::Line(self.m_line),
                "m-line (start to goal)",
                Shown::WithPlanner(PlannerKind::Bug2),
            ),
            row(
                Layer::Planner,
                marker(self.hit_point),
                "hit point H",
                Shown::WithPlanner(PlannerKind::Bug2),
            ),
            row(
                Layer::Planner,
                marker(self.leave_point),
                "leave point",
                Shown::WithPlanner(PlannerKind::Bug2),
            ),
            row(
                Layer::Planner,
                marker(self.followed),
                "boundary point followed",
                Shown::WithPlanner(PlannerKind::Bug2),
            ),
        ]
    }

    /// The legend of a frame that shows `layers`: the rows about moving obstacles only when
    /// the world has some, the contact's only when the run collided, the map's only when the
    /// run routed through it, the look-ahead's only when it planned on the move; DPNA's
    /// candidates, F and r_d for DPNA and DPNA-GA, a classic planner's internals for it.
    pub fn legend(&self, layers: Layers, facts: LegendFacts) -> Vec<LegendEntry> {
        let candidates = facts.planner.classic().is_none();
        self.legend_rows()
            .into_iter()
            .filter(|r| {
                layers.has(r.layer)
                    && match r.shown {
                        Shown::Always => true,
                        Shown::WithMovers => facts.moving,
                        Shown::WithContact => facts.contact,
                        Shown::WithRoute => facts.route,
                        Shown::WithLookAhead => facts.look_ahead,
                        Shown::WithCandidates => candidates,
                        Shown::WithPlanner(k) => facts.planner == k,
                        Shown::WithGhost => facts.ghost,
                    }
            })
            .map(|r| LegendEntry {
                swatch: r.swatch,
                label: r.label.to_owned(),
            })
            .collect()
    }
}
