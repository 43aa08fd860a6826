//! The world model: obstacles, start and goals, and every robot, planner and controller
//! parameter, as read from (and written to) the TOML world files of DESIGN.md section 2.
//!
//! Units: world units (whatever the file's `units` label says) and seconds; angles in the file
//! are degrees, inside the program radians. World frame: x right, y up.

pub mod budget;
pub mod examples;
mod file;
pub mod params;
mod raw;
mod validate;

pub use file::{load_world, parse_world, read_world_text, save_world, world_text, world_to_toml};
pub use params::Parameters;

use glam::Vec2;
use serde::{Deserialize, Serialize};

/// An obstacle's outline, in world coordinates.
#[derive(Debug, Clone, PartialEq)]
pub enum Shape {
    /// A disc.
    Circle {
        /// Centre.
        center: Vec2,
        /// Radius (> 0).
        radius: f32,
    },
    /// An axis-aligned rectangle.
    Rect {
        /// Lower-left corner.
        min: Vec2,
        /// Upper-right corner.
        max: Vec2,
    },
    /// A simple (non self-intersecting) polygon, convex or not, in either orientation.
    Polygon(Vec<Vec2>),
}

impl Shape {
    /// The same shape moved by `offset`.
    pub fn translated(&self, offset: Vec2) -> Shape {
        match self {
            Shape::Circle { center, radius } => Shape::Circle {
                center: *center + offset,
                radius: *radius,
            },
            Shape::Rect { min, max } => Shape::Rect {
                min: *min + offset,
                max: *max + offset,
            },
            Shape::Polygon(v) => Shape::Polygon(v.iter().map(|p| *p + offset).collect()),
        }
    }

    /// Axis-aligned bounding box `(min, max)`.
    pub fn aabb(&self) -> (Vec2, Vec2) {
        match self {
            Shape::Circle { center, radius } => (*center - *radius, *center + *radius),
            Shape::Rect { min, max } => (*min, *max),
            Shape::Polygon(v) => v.iter().fold(
                (Vec2::splat(f32::INFINITY), Vec2::splat(f32::NEG_INFINITY)),
                |(lo, hi), p| (lo.min(*p), hi.max(*p)),
            ),
        }
    }

    /// Euclidean distance from `p` to the shape (0 inside it).
    #[inline]
    pub fn distance_to_point(&self, p: Vec2) -> f32 {
        match self {
            Shape::Circle { center, radius } => ((p - *center).length() - radius).max(0.0),
            Shape::Rect { min, max } => {
                let d = (*min - p).max(p - *max).max(Vec2::ZERO);
                d.length()
            }
            Shape::Polygon(v) => {
                if crate::geom::point_in_polygon(p, v) {
                    return 0.0;
                }
                (0..v.len())
                    .map(|i| crate::geom::point_segment_distance(p, v[i], v[(i + 1) % v.len()]))
                    .fold(f32::INFINITY, f32::min)
            }
        }
    }
}

/// How a moving obstacle runs along its path.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum MotionMode {
    /// Back and forth between the path's ends.
    #[default]
    PingPong,
    /// To the end, then jump back to the first point.
    Loop,
    /// To the end, then stay there.
    Once,
}

/// An obstacle translated along a polyline at constant speed.
#[derive(Debug, Clone, PartialEq)]
pub struct MovingObstacle {
    /// The shape at t = 0 (its reference point is `path[0]`).
    pub shape: Shape,
    /// The polyline its reference point follows.
    pub path: Vec<Vec2>,
    /// Speed along the path, units/s.
    pub speed: f32,
    /// What happens at the end of the path.
    pub mode: MotionMode,
}

impl MovingObstacle {
    /// Total length of the path.
    pub fn path_length(&self) -> f32 {
        self.path.windows(2).map(|w| (w[1] - w[0]).length()).sum()
    }

    /// Position of the reference point at time `t` (seconds).
    pub fn position_at(&self, t: f64) -> Vec2 {
        let len = self.path_length() as f64;
        if self.path.len() < 2 || len <= 0.0 {
            return self.path[0];
        }
        let travelled = (self.speed as f64 * t.max(0.0)).max(0.0);
        let s = match self.mode {
            MotionMode::Once => travelled.min(len),
            MotionMode::Loop => travelled.rem_euclid(len),
            MotionMode::PingPong => {
                let r = travelled.rem_euclid(2.0 * len);
                if r <= len { r } else { 2.0 * len - r }
            }
        };
        let mut remaining = s as f32;
        for w in self.path.windows(2) {
            let seg = (w[1] - w[0]).length();
            if remaining <= seg {
                return if seg > 0.0 {
                    w[0] + (w[1] - w[0]) * (remaining / seg)
                } else {
                    w[0]
                };
            }
            remaining -= seg;
        }
        *self.path.last().expect("path has points")
    }

    /// The obstacle's shape at time `t`.
    pub fn shape_at(&self, t: f64) -> Shape {
        self.shape.translated(self.position_at(t) - self.path[0])
    }

    /// Distance from `p` to the obstacle at time `t` (0 inside), without building its shape
    /// there: what the simulation asks at every control step.
    pub fn distance_at(&self, p: Vec2, t: f64) -> f32 {
        self.shape
            .distance_to_point(p - (self.position_at(t) - self.path[0]))
    }
}

/// A note pinned to a world point in a lesson ([`Lesson::notes`]).
#[derive(Debug, Clone, PartialEq)]
pub struct Note {
    /// Where it is pinned.
    pub at: Vec2,
    /// What it says.
    pub text: String,
}

/// A lesson's view (`[lesson]` in a world file, beyond the world itself): what `dpna render
/// LESSON` renders and the app opens on. DESIGN.md section 7's lesson files.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Lesson {
    /// The displacement shown, m.
    pub displacement: usize,
    /// The layers, as `--layers` writes them (`"all,-rays"`); None: the displacement default.
    /// Checked against the layer names where they are known (`dpna check`, the renderer).
    pub layers: Option<String>,
    /// The world box shown (None: the whole world).
    pub view: Option<Bounds>,
    /// The planner's name (`dpna`, `dwa`, ...; None: DPNA).
    pub planner: Option<String>,
    /// Open in predict mode.
    pub predict: bool,
    /// Open in the split view beside this planner's run of the world (a planner's name, as
    /// `planner`); None: one view.
    pub compare: Option<String>,
    /// Notes pinned to world points, drawn with the view and exported with it.
    pub notes: Vec<Note>,
}

/// Most notes one lesson may pin.
pub const MAX_NOTES: usize = 100;
/// Most characters of one note.
pub const MAX_NOTE_CHARS: usize = 500;

/// Rectangular bounds of the world; when present they are walls the sensors see.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Bounds {
    /// Lower-left corner.
    pub min: Vec2,
    /// Upper-right corner.
    pub max: Vec2,
}

impl Bounds {
    /// Distance from `p` (inside) to the nearest wall; negative outside.
    pub fn inner_distance(&self, p: Vec2) -> f32 {
        (p.x - self.min.x)
            .min(self.max.x - p.x)
            .min(p.y - self.min.y)
            .min(self.max.y - p.y)
    }
}

/// The robot's start pose.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Start {
    /// u_R(0).
    pub position: Vec2,
    /// Initial heading alpha(0), degrees (as in the file).
    pub heading_deg: f32,
}

/// The Khepera II (or any differential-drive disc robot).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RobotParams {
    /// Body radius R (Khepera II: 55 mm diameter).
    pub radius: f32,
    /// L, distance between the wheels (eq. 1, 17, 18).
    pub wheel_base: f32,
    /// Saturation of |V_R| and |V_L|, units/s.
    pub max_wheel_speed: f32,
}

impl Default for RobotParams {
    fn default() -> Self {
        Self {
            radius: 2.75,
            wheel_base: 5.3,
            max_wheel_speed: 20.0,
        }
    }
}

/// How the N candidate points are placed in the r_d disk (eq. 7-8).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum Sampler {
    /// Deterministic sunflower (Fibonacci) spiral rotated by the seed: even coverage.
    #[default]
    Sunflower,
    /// Seeded uniform random points in the disk.
    Uniform,
}

impl Sampler {
    /// Both samplers, in the order the panel lists them.
    pub const ALL: [Sampler; 2] = [Sampler::Sunflower, Sampler::Uniform];

    /// The world file's name (`sunflower`, `uniform`).
    pub fn name(self) -> &'static str {
        match self {
            Sampler::Sunflower => "sunflower",
            Sampler::Uniform => "uniform",
        }
    }
}

/// What the planner does when the escape rule is spent (r_d grown `escape_growth` times or
/// to r_pv) and every safe candidate is still a revisit, or when the leg has come no nearer
/// the goal for a way round the world: the robot is trapped ([`crate::planner::memory`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum Escape {
    /// From then on in the leg, F's attraction d^of is the distance to the goal through the
    /// map of every obstacle point sensed so far (d_route), and the earlier positions are
    /// forgotten: the robot drives out of nested traps.
    #[default]
    Map,
    /// Only the growth of r_d and N (and the revisit penalty): the behaviour before the map,
    /// which leaves a trap inside a trap unsolved. With `escape_growth = 0`, the paper's.
    Grow,
}

impl Escape {
    /// Both, in the order the panel lists them.
    pub const ALL: [Escape; 2] = [Escape::Map, Escape::Grow];

    /// The world file's name (`map`, `grow`).
    pub fn name(self) -> &'static str {
        match self {
            Escape::Map => "map",
            Escape::Grow => "grow",
        }
    }
}

/// How the evaluation function F (eq. 9-14) is read.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum Reading {
    /// This project's reading (DESIGN.md section 4): the terms added, F = d^of + alpha/d^O +
    /// alpha C + B, with C = T per earlier position within r_d, B also infinite where the
    /// body would touch a sensed surface, the goal chosen when it is in reach, and the escape
    /// rule and the map when the robot is trapped.
    #[default]
    Sum,
    /// F exactly as printed: eq. 9's product, F = d^of + alpha/d^O + alpha B C, with B in
    /// {0, inf} by eq. 13 (the DP only: no body check) and C in {1, T} by eq. 14. Inside the
    /// DP, B = 0, so alpha B C = 0 and C has no effect; outside it F is infinite. No goal
    /// override, no escape rule, no map. Moving obstacles are predicted as in `sum` (the paper
    /// has no rule for them beyond the scan).
    Paper,
}

impl Reading {
    /// Both, in the order the panel lists them.
    pub const ALL: [Reading; 2] = [Reading::Sum, Reading::Paper];

    /// The world file's name (`sum`, `paper`).
    pub fn name(self) -> &'static str {
        match self {
            Reading::Sum => "sum",
            Reading::Paper => "paper",
        }
    }
}

/// How F's repulsion term is written.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum Repulsion {
    /// alpha / d^O, as printed: an inverse length added to the length d^of, so the balance of
    /// attraction and repulsion depends on the world's unit (a world in mm has 100 times less
    /// repulsion, relative to d^of, than the same world in cm; one in m 10 000 times more).
    #[default]
    Plain,
    /// alpha R^2 / d^O, with R the robot's radius: a length, so F has one unit and the same
    /// world written in mm, cm or m makes the same choices. Beyond the paper.
    Scaled,
}

impl Repulsion {
    /// Both, in the order the panel lists them.
    pub const ALL: [Repulsion; 2] = [Repulsion::Plain, Repulsion::Scaled];

    /// The world file's name (`plain`, `scaled`).
    pub fn name(self) -> &'static str {
        match self {
            Repulsion::Plain => "plain",
            Repulsion::Scaled => "scaled",
        }
    }

    /// The factor of alpha / d^O for a robot of radius `robot_radius`: 1, or R^2.
    pub fn scale(self, robot_radius: f32) -> f32 {
        match self {
            Repulsion::Plain => 1.0,
            Repulsion::Scaled => robot_radius * robot_radius,
        }
    }
}

/// Planner parameters; names follow the paper.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PlannerParams {
    /// n, number of distance sensors.
    pub sensors: u32,
    /// q, scan positions per sensor: K = n*q rays, gamma = 360/(n*q) degrees.
    pub rotations: u32,
    /// d_max, sensor range.
    pub max_range: f32,
    /// epsilon, r_pv = d_max*(1 - epsilon), 0 < epsilon <= 0.1.
    pub epsilon: f32,
    /// r_d, radius of the candidate disk.
    pub search_radius: f32,
    /// N, number of candidates per displacement.
    pub candidates: u32,
    /// T, the revisit penalty of eq. 14.
    pub revisit_penalty: f32,
    /// xi, the tolerance of eq. 15 (also the goal tolerance).
    pub tolerance: f32,
    /// Upper bound on M.
    pub max_displacements: u32,
    /// Seed for every random choice (sampler rotation, GA).
    pub seed: u64,
    /// Extra clearance kept beyond the robot radius when checking a candidate's segment
    /// (world units). Absent: 5 % of the robot radius.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub safety_margin: Option<f32>,
    /// While driving, stop and replan when a moving obstacle comes nearer than this to the
    /// robot's body and is closing in (world units). Absent: the robot radius.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub moving_safety: Option<f32>,
    /// Candidate placement.
    pub sampler: Sampler,
    /// Escape rule: how many times r_d (and N) may grow by 1.5x within one displacement
    /// when every safe candidate is a revisit (C = T). 0 switches the rule off.
    pub escape_growth: u32,
    /// What a trapped robot does once the escape rule is spent (or its leg has stalled).
    pub escape: Escape,
    /// How F is read: this project's sum, or the printed product.
    pub reading: Reading,
    /// How F's repulsion is written: alpha/d^O (plain, the paper's) or alpha R^2/d^O.
    pub repulsion: Repulsion,
    /// DPNA-GA: population size J.
    pub ga_population: u32,
    /// DPNA-GA: generations H.
    pub ga_generations: u32,
    /// DPNA-GA: crossover rate Rc in [0, 1].
    pub ga_crossover_rate: f32,
    /// DPNA-GA: per-gene mutation probability in [0, 1].
    pub ga_mutation_rate: f32,
    /// The classic planners ([`crate::planner::classic`]): Δt_c, the control period, s.
    pub classic_period: f32,
    /// APF: ζ, the attraction gain.
    pub apf_attraction: f32,
    /// APF: η, the repulsion gain.
    pub apf_repulsion: f32,
    /// APF: ρ_0, the influence distance beyond the body (world units). Absent: 2 R.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub apf_influence: Option<f32>,
    /// VFH: α, the sector width, degrees.
    pub vfh_sector: f32,
    /// VFH: τ, the density threshold of a valley.
    pub vfh_threshold: f32,
    /// VFH: l, the smoothing half-width, sectors.
    pub vfh_smoothing: u32,
    /// VFH: s_max, the width from which a valley is wide, degrees.
    pub vfh_wide: f32,
    /// DWA: T_h, the rollout horizon, s.
    pub dwa_horizon: f32,
    /// DWA: n_v, samples of v across the window.
    pub dwa_v_samples: u32,
    /// DWA: n_w, samples of w across the window.
    pub dwa_w_samples: u32,
    /// DWA: α, the heading weight.
    pub dwa_heading: f32,
    /// DWA: β, the clearance weight.
    pub dwa_clearance: f32,
    /// DWA: γ, the velocity weight.
    pub dwa_velocity: f32,
    /// Bug2: the clearance kept from the boundary while following it (world units). Absent:
    /// R/2.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub bug_wall_distance: Option<f32>,
}

impl Default for PlannerParams {
    fn default() -> Self {
        Self {
            sensors: 8,
            rotations: 45,
            max_range: 10.0,
            epsilon: 0.1,
            search_radius: 4.0,
            candidates: 500,
            revisit_penalty: 1000.0,
            tolerance: 0.2,
            max_displacements: 300,
            seed: 1,
            safety_margin: None,
            moving_safety: None,
            sampler: Sampler::Sunflower,
            escape_growth: 3,
            escape: Escape::Map,
            reading: Reading::Sum,
            repulsion: Repulsion::Plain,
            ga_population: 10,
            ga_generations: 30,
            ga_crossover_rate: 0.8,
            ga_mutation_rate: 0.1,
            classic_period: 0.1,
            apf_attraction: 1.0,
            apf_repulsion: 1.0,
            apf_influence: None,
            vfh_sector: 5.0,
            vfh_threshold: 0.5,
            vfh_smoothing: 2,
            vfh_wide: 80.0,
            dwa_horizon: 1.5,
            dwa_v_samples: 7,
            dwa_w_samples: 21,
            dwa_heading: 1.0,
            dwa_clearance: 1.0,
            dwa_velocity: 1.0,
            bug_wall_distance: None,
        }
    }
}

impl PlannerParams {
    /// K = n*q, the number of scan rays.
    pub fn rays(&self) -> usize {
        self.sensors as usize * self.rotations as usize
    }

    /// r_pv = d_max (1 - epsilon), the virtual polygon's radius.
    pub fn virtual_radius(&self) -> f32 {
        self.max_range * (1.0 - self.epsilon)
    }

    /// The safety margin in force for a robot of radius `robot_radius`.
    pub fn margin(&self, robot_radius: f32) -> f32 {
        self.safety_margin.unwrap_or(0.05 * robot_radius)
    }
}

/// How the robot executes the plans: the paper's stop at every local objective, or driving
/// through them.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum Motion {
    /// The paper (eq. 15): the robot comes to rest within xi of u_lo(m), scans there, turns on
    /// the spot and drives the straight segment to u_lo(m+1).
    #[default]
    Stop,
    /// Beyond the paper: displacement m+1 is planned while the robot drives towards u_lo(m),
    /// from u_lo(m), and the reference joins the segments with circular arcs of bounded
    /// curvature, at a cruise speed from the wheel limit ([`crate::control::blend`]).
    Continuous,
}

impl Motion {
    /// Both, in the order the panel lists them.
    pub const ALL: [Motion; 2] = [Motion::Stop, Motion::Continuous];

    /// The world file's and the command line's name (`stop`, `continuous`).
    pub fn name(self) -> &'static str {
        match self {
            Motion::Stop => "stop",
            Motion::Continuous => "continuous",
        }
    }

    /// Parses `stop` / `continuous`.
    pub fn parse(s: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|m| m.name() == s)
    }
}

/// Sensor noise (beyond the paper, off by default): what the scan of eq. 3 reads when the
/// distance sensors are imperfect ([`crate::sensing::SensorWorld::scan`]).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SensingParams {
    /// Standard deviation of a ray's range error, world units (0: exact ranges).
    pub range_noise: f32,
    /// Probability that a ray returns d_max whatever it hits (a missed echo).
    pub dropout: f32,
    /// Seed of the noise: the same seed gives the same run, another seed another run.
    pub seed: u64,
}

impl Default for SensingParams {
    fn default() -> Self {
        Self {
            range_noise: 0.0,
            dropout: 0.0,
            seed: 1,
        }
    }
}

impl SensingParams {
    /// Whether the sensors are exact (the paper's, and every world file without `[sensing]`).
    pub fn is_exact(&self) -> bool {
        self.range_noise == 0.0 && self.dropout == 0.0
    }
}

/// Sliding mode controller parameters (eq. 16-23).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ControllerParams {
    /// k1, gain on s1 = x_e.
    pub k1: f32,
    /// k2, gain on s2 = alpha_e + atan(v_r y_e / kappa).
    pub k2: f32,
    /// phi, boundary layer of sat(s1/phi), units.
    pub boundary_layer: f32,
    /// phi_2, boundary layer of sat(s2/phi_2), rad (default 0.05). s2 is an angle, so it has
    /// its own layer: one phi for both (DESIGN.md's reading) gives a world in metres an angle
    /// loop of gain k2/phi far above 1/dt, and its wheels chatter. The discrete loop stays
    /// smooth while k1 dt / phi and k2 dt / phi_2 are below 1.
    pub boundary_layer_angle: f32,
    /// v_r, cruise speed of the reference, units/s.
    pub reference_speed: f32,
    /// Control and integration step, s.
    pub dt: f32,
    /// kappa, units^2/s: the paper's atan(v_r y_e) is read as atan(v_r y_e / kappa), so that
    /// the same motion can be written in any length unit. 1 (the default) is the printed
    /// form; a world in mm needs about 400 (the lateral gain v_r^2 / kappa must stay well
    /// below 1/dt, or the discrete loop chatters).
    pub lateral_scale: f32,
    /// x_e(0): how far the reference's start lies ahead of the robot at t = 0, units (eq. 16;
    /// 0, the default, starts the robot on its reference). With [`Self::initial_y_e`] and
    /// [`Self::initial_alpha_e_deg`] it shows the errors converging from a non-zero start, as
    /// in the paper's Fig. 15.
    pub initial_x_e: f32,
    /// y_e(0): how far the reference's start lies to the robot's left at t = 0, units.
    pub initial_y_e: f32,
    /// alpha_e(0): the reference's heading less the robot's at t = 0, degrees.
    pub initial_alpha_e_deg: f32,
    /// Stop at every local objective (the paper) or drive through them.
    pub motion: Motion,
}

impl Default for ControllerParams {
    fn default() -> Self {
        Self {
            k1: 2.0,
            k2: 4.0,
            boundary_layer: 0.05,
            boundary_layer_angle: 0.05,
            reference_speed: 5.0,
            dt: 0.01,
            lateral_scale: 1.0,
            initial_x_e: 0.0,
            initial_y_e: 0.0,
            initial_alpha_e_deg: 0.0,
            motion: Motion::Stop,
        }
    }
}

impl ControllerParams {
    /// What would make the discrete control loop overshoot at every step (and the wheels
    /// chatter), one plain sentence each; empty when nothing does. Inside the boundary
    /// layers the loops are proportional with gains k1/phi (along the path), k2/phi_2 (heading)
    /// and v_r^2/kappa (lateral); each must stay at most 1/dt.
    pub fn loop_warnings(&self) -> Vec<String> {
        // f32 throughout, so that the figures print as the world file writes them.
        let dt = self.dt;
        let v_r = self.reference_speed;
        let loops = [
            (
                "k1/phi",
                self.k1 / self.boundary_layer,
                "the along-path loop overshoots every step",
                format!("raise boundary_layer to at least k1*dt = {}", self.k1 * dt),
            ),
            (
                "k2/phi_2",
                self.k2 / self.boundary_layer_angle,
                "the heading loop overshoots every step",
                format!(
                    "raise boundary_layer_angle to at least k2*dt = {} rad",
                    self.k2 * dt
                ),
            ),
            (
                "the lateral gain v_r^2/kappa",
                v_r * v_r / self.lateral_scale,
                "the wheels chatter",
                format!("set lateral_scale to about v_r^2/25 = {}", v_r * v_r / 25.0),
            ),
        ];
        loops
            .into_iter()
            .filter(|(_, gain, ..)| gain * dt > 1.0)
            .map(|(name, gain, effect, fix)| {
                format!(
                    "{name} = {gain} /s is above 1/dt = {} /s: {effect}; {fix}",
                    1.0 / dt
                )
            })
            .collect()
    }
}

/// A whole world: what a world file holds, validated.
#[derive(Debug, Clone, PartialEq)]
pub struct World {
    /// Display name.
    pub name: String,
    /// Free text.
    pub description: Option<String>,
    /// Unit label for the axes ("cm", "m", ...).
    pub units: Option<String>,
    /// Optional walls.
    pub bounds: Option<Bounds>,
    /// Start pose.
    pub start: Start,
    /// Goals u^of visited in order (at least one). A file with `goal` has exactly one.
    pub goals: Vec<Vec2>,
    /// Robot body and wheels.
    pub robot: RobotParams,
    /// DPNA / DPNA-GA parameters.
    pub planner: PlannerParams,
    /// Sliding mode controller parameters.
    pub controller: ControllerParams,
    /// Sensor noise (`[sensing]`).
    pub sensing: SensingParams,
    /// Static obstacles.
    pub obstacles: Vec<Shape>,
    /// Moving obstacles.
    pub moving_obstacles: Vec<MovingObstacle>,
    /// The view of a lesson file (`[lesson]`); None for a plain world file.
    pub lesson: Option<Lesson>,
}

impl World {
    /// The robot, planner, controller and sensing values, together ([`params::PARAMS`] reads
    /// them).
    pub fn parameters(&self) -> Parameters {
        Parameters {
            robot: self.robot,
            planner: self.planner,
            controller: self.controller,
            sensing: self.sensing,
        }
    }

    /// Where the robot stands at t = 0 and its heading alpha(0), rad: the start u_R(0) less the
    /// initial tracking error of `[controller]`. Eq. 16 solved for the robot's pose: alpha =
    /// alpha_r - alpha_e, and (x_e, y_e) is the reference's start in the robot's frame. With no
    /// initial error, the start itself.
    pub fn robot_start(&self) -> (Vec2, f64) {
        Self::robot_start_of(self.start, &self.controller)
    }

    /// [`Self::robot_start`] for a start and controller values (validation has no world yet).
    /// In f64, as the simulation's pose: with no initial error, exactly the start's.
    pub fn robot_start_of(start: Start, c: &ControllerParams) -> (Vec2, f64) {
        let alpha = (start.heading_deg as f64 - c.initial_alpha_e_deg as f64).to_radians();
        let (s, co) = alpha.sin_cos();
        let (x_e, y_e) = (c.initial_x_e as f64, c.initial_y_e as f64);
        let ahead = Vec2::new((co * x_e - s * y_e) as f32, (s * x_e + co * y_e) as f32);
        (start.position - ahead, alpha)
    }

    /// Replaces the robot, planner, controller and sensing values.
    pub fn set_parameters(&mut self, p: Parameters) {
        self.robot = p.robot;
        self.planner = p.planner;
        self.controller = p.controller;
        self.sensing = p.sensing;
    }

    /// The final goal.
    pub fn final_goal(&self) -> Vec2 {
        *self.goals.last().expect("validated worlds have a goal")
    }

    /// Distance from `p` to the nearest obstacle surface or wall at time `t`
    /// (moving obstacles where they are then). Infinite in an empty unbounded world.
    pub fn clearance_at(&self, p: Vec2, t: f64) -> f32 {
        let mut d = self.bounds.map_or(f32::INFINITY, |b| b.inner_distance(p));
        for s in &self.obstacles {
            d = d.min(s.distance_to_point(p));
        }
        for m in &self.moving_obstacles {
            d = d.min(m.distance_at(p, t));
        }
        d
    }

    /// What a disc of `radius` centred at `p` overlaps at time `t` (moving obstacles where
    /// they are then): the first of the bounds, the static obstacles and the moving ones, in
    /// that order. Touching (distance exactly `radius`) is not overlapping.
    pub fn contact_at(&self, p: Vec2, radius: f32, t: f64) -> Option<ContactWith> {
        if self.bounds.is_some_and(|b| b.inner_distance(p) < radius) {
            return Some(ContactWith::Bounds);
        }
        let near = |s: &Shape| {
            let (lo, hi) = s.aabb();
            p.x > lo.x - radius && p.x < hi.x + radius && p.y > lo.y - radius && p.y < hi.y + radius
        };
        if let Some(i) = self
            .obstacles
            .iter()
            .position(|s| near(s) && s.distance_to_point(p) < radius)
        {
            return Some(ContactWith::Obstacle(i));
        }
        self.moving_obstacles
            .iter()
            .position(|m| m.distance_at(p, t) < radius)
            .map(ContactWith::MovingObstacle)
    }

    /// A world-space box that holds everything (bounds, obstacles, start, goals, paths).
    pub fn extent(&self) -> (Vec2, Vec2) {
        let mut lo = self.start.position.min(self.final_goal());
        let mut hi = self.start.position.max(self.final_goal());
        let mut grow = |a: Vec2, b: Vec2| {
            lo = lo.min(a);
            hi = hi.max(b);
        };
        if let Some(b) = self.bounds {
            grow(b.min, b.max);
        }
        for g in &self.goals {
            grow(*g, *g);
        }
        for s in &self.obstacles {
            let (a, b) = s.aabb();
            grow(a, b);
        }
        for m in &self.moving_obstacles {
            let (a, b) = m.shape.aabb();
            grow(a, b);
            for p in &m.path {
                let off = *p - m.path[0];
                grow(a + off, b + off);
            }
        }
        let r = self.robot.radius;
        (lo - r, hi + r)
    }
}

/// What the robot's body touched.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum ContactWith {
    /// A wall of the bounds.
    Bounds,
    /// Static obstacle i (0-based, in file order).
    Obstacle(usize),
    /// Moving obstacle i (0-based, in file order).
    MovingObstacle(usize),
}

impl ContactWith {
    /// `bounds`, `obstacle`, `moving_obstacle` (the JSON `kind`).
    pub fn kind(self) -> &'static str {
        match self {
            ContactWith::Bounds => "bounds",
            ContactWith::Obstacle(_) => "obstacle",
            ContactWith::MovingObstacle(_) => "moving_obstacle",
        }
    }

    /// The obstacle's 0-based index in its list (None for the bounds).
    pub fn index(self) -> Option<usize> {
        match self {
            ContactWith::Bounds => None,
            ContactWith::Obstacle(i) | ContactWith::MovingObstacle(i) => Some(i),
        }
    }

    /// `the bounds`, `obstacle #3`, `moving obstacle #1` (1-based, as world-file errors say).
    pub fn describe(self) -> String {
        match self {
            ContactWith::Bounds => "the bounds".into(),
            ContactWith::Obstacle(i) => format!("obstacle #{}", i + 1),
            ContactWith::MovingObstacle(i) => format!("moving obstacle #{}", i + 1),
        }
    }
}

/// An error in a world file: where it is and which rule it breaks.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{}", self.render())]
pub struct WorldError {
    /// The file (or `<string>`).
    pub path: String,
    /// 1-based line, where known.
    pub line: Option<usize>,
    /// 1-based column, where known.
    pub column: Option<usize>,
    /// The broken rule, in words.
    pub message: String,
}

impl WorldError {
    fn render(&self) -> String {
        match (self.line, self.column) {
            (Some(l), Some(c)) => format!("{}:{}:{}: {}", self.path, l, c, self.message),
            (Some(l), None) => format!("{}:{}: {}", self.path, l, self.message),
            _ => format!("{}: {}", self.path, self.message),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn loop_warnings_name_the_loop_that_overshoots() {
        assert!(ControllerParams::default().loop_warnings().is_empty());
        // S4 as it was (metres, one phi = 0.005 for both surfaces): both loops overshoot.
        let s4_before = ControllerParams {
            k1: 1.0,
            boundary_layer: 0.005,
            boundary_layer_angle: 0.005,
            reference_speed: 0.3,
            ..Default::default()
        };
        let w = s4_before.loop_warnings();
        assert_eq!(w.len(), 2, "{w:?}");
        assert!(
            w[0].contains("boundary_layer to at least k1*dt = 0.01"),
            "{}",
            w[0]
        );
        assert!(w[1].contains("boundary_layer_angle"), "{}", w[1]);
        // S2a as it was (mm, v_r = 100 mm/s, kappa = 1): the lateral loop.
        let s2a_before = ControllerParams {
            k1: 40.0,
            boundary_layer: 1.0,
            reference_speed: 100.0,
            ..Default::default()
        };
        let w = s2a_before.loop_warnings();
        assert_eq!(w.len(), 1, "{w:?}");
        assert!(
            w[0].contains("lateral_scale to about v_r^2/25 = 400"),
            "{}",
            w[0]
        );
        let s2a_now = ControllerParams {
            lateral_scale: 400.0,
            ..s2a_before
        };
        assert!(s2a_now.loop_warnings().is_empty());
    }
}
