//! The one table of every robot, planner and controller parameter: key, the paper's symbol,
//! unit, help text, accepted range, the Parameters panel's drag step, and where the value lives.
//!
//! Validation (`world/validate.rs`), the app's Parameters panel, the TOML writer
//! ([`super::world_to_toml`]) and README's key list (checked by a test) all read [`PARAMS`], so
//! a range or a help text is changed here and nowhere else.

use super::budget::{MAX_CANDIDATES, MAX_COORD, MAX_DISPLACEMENTS, MAX_ESCAPE_GROWTH, MAX_RAYS};
use super::{
    ControllerParams, Escape, Motion, PlannerParams, Reading, Repulsion, RobotParams, Sampler,
    SensingParams,
};
use std::fmt::Write as _;

/// The robot, planner and controller values of a world, together: what [`PARAMS`] reads and
/// writes.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Parameters {
    /// `[robot]`.
    pub robot: RobotParams,
    /// `[planner]`.
    pub planner: PlannerParams,
    /// `[controller]`.
    pub controller: ControllerParams,
    /// `[sensing]`.
    pub sensing: SensingParams,
}

/// The world-file table a parameter is written in.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Section {
    /// `[robot]`: the Khepera II's body and wheels.
    Robot,
    /// `[planner]`: DPNA and DPNA-GA.
    Planner,
    /// `[controller]`: the sliding mode controller.
    Controller,
    /// `[sensing]`: sensor noise (beyond the paper).
    Sensing,
}

impl Section {
    /// Every section, in the world file's order.
    pub const ALL: [Section; 4] = [
        Section::Robot,
        Section::Planner,
        Section::Controller,
        Section::Sensing,
    ];
}

impl Section {
    /// The TOML table's name.
    pub fn table(self) -> &'static str {
        match self {
            Section::Robot => "robot",
            Section::Planner => "planner",
            Section::Controller => "controller",
            Section::Sensing => "sensing",
        }
    }
}

/// Who reads a parameter; the panel shows the GA's only while DPNA-GA is the planner, a
/// classic planner's only while it is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Reader {
    /// Both planners (or the robot, or the controller).
    All,
    /// DPNA-GA only (J, H, Rc, Rm).
    Ga,
    /// Every classic planner (the control period).
    Classic,
    /// The potential field only.
    Apf,
    /// The vector field histogram only.
    Vfh,
    /// The dynamic window approach only.
    Dwa,
    /// Bug2 only.
    Bug2,
}

impl Reader {
    /// Whether planner `kind` reads a parameter of this reader.
    pub fn reads_for(self, kind: crate::planner::PlannerKind) -> bool {
        use crate::planner::PlannerKind as K;
        match self {
            Reader::All => true,
            Reader::Ga => kind == K::DpnaGa,
            Reader::Classic => kind.classic().is_some(),
            Reader::Apf => kind == K::Apf,
            Reader::Vfh => kind == K::Vfh,
            Reader::Dwa => kind == K::Dwa,
            Reader::Bug2 => kind == K::Bug2,
        }
    }
}

/// Where a parameter's value lives, borrowed for reading or writing.
#[derive(Debug, PartialEq)]
pub enum Field<'a> {
    /// A real value (f32).
    Real(&'a mut f32),
    /// A real value that may be absent (a default derived from other values applies).
    OptionalReal(&'a mut Option<f32>),
    /// A count.
    Count(&'a mut u32),
    /// The random seed.
    Seed(&'a mut u64),
    /// One of a few named values (the sampler, the escape).
    Choice(Choice<'a>),
}

/// A parameter that is one of a few named values, borrowed.
#[derive(Debug, PartialEq)]
pub enum Choice<'a> {
    /// The candidate sampler.
    Sampler(&'a mut Sampler),
    /// What a trapped robot does.
    Escape(&'a mut Escape),
    /// How F is read.
    Reading(&'a mut Reading),
    /// How F's repulsion is written.
    Repulsion(&'a mut Repulsion),
    /// Stop at every local objective or drive through them.
    Motion(&'a mut Motion),
}

impl Choice<'_> {
    /// Every value's world-file name, in the panel's order.
    pub fn names(&self) -> Vec<&'static str> {
        match self {
            Choice::Sampler(_) => Sampler::ALL.iter().map(|s| s.name()).collect(),
            Choice::Escape(_) => Escape::ALL.iter().map(|e| e.name()).collect(),
            Choice::Reading(_) => Reading::ALL.iter().map(|r| r.name()).collect(),
            Choice::Repulsion(_) => Repulsion::ALL.iter().map(|r| r.name()).collect(),
            Choice::Motion(_) => Motion::ALL.iter().map(|m| m.name()).collect(),
        }
    }

    /// The index of the value held, in [`Self::names`].
    pub fn index(&self) -> usize {
        match self {
            Choice::Sampler(v) => Sampler::ALL.iter().position(|s| s == *v),
            Choice::Escape(v) => Escape::ALL.iter().position(|e| e == *v),
            Choice::Reading(v) => Reading::ALL.iter().position(|r| r == *v),
            Choice::Repulsion(v) => Repulsion::ALL.iter().position(|r| r == *v),
            Choice::Motion(v) => Motion::ALL.iter().position(|m| m == *v),
        }
        .unwrap_or(0)
    }

    /// The name of the value held.
    pub fn name(&self) -> &'static str {
        self.names()[self.index()]
    }

    /// Sets the value by its index in [`Self::names`] (out of range: unchanged).
    pub fn set_index(&mut self, i: usize) {
        match self {
            Choice::Sampler(v) => {
                if let Some(s) = Sampler::ALL.get(i) {
                    **v = *s;
                }
            }
            Choice::Escape(v) => {
                if let Some(e) = Escape::ALL.get(i) {
                    **v = *e;
                }
            }
            Choice::Reading(v) => {
                if let Some(r) = Reading::ALL.get(i) {
                    **v = *r;
                }
            }
            Choice::Repulsion(v) => {
                if let Some(r) = Repulsion::ALL.get(i) {
                    **v = *r;
                }
            }
            Choice::Motion(v) => {
                if let Some(m) = Motion::ALL.get(i) {
                    **v = *m;
                }
            }
        }
    }
}

/// The values a parameter accepts: `min < v` (or `min <= v`) and `v <= max`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Range {
    /// The lower bound.
    pub min: f64,
    /// Whether `min` itself is refused.
    pub min_open: bool,
    /// The upper bound (accepted).
    pub max: f64,
}

impl Range {
    /// `(min, max]`.
    pub const fn above(min: f64, max: f64) -> Range {
        Range {
            min,
            min_open: true,
            max,
        }
    }

    /// `[min, max]`.
    pub const fn within(min: f64, max: f64) -> Range {
        Range {
            min,
            min_open: false,
            max,
        }
    }

    /// Whether `v` is finite and lies in the range, compared in f32 as the values are kept
    /// (so `epsilon = 0.1` is the bound 0.1 itself).
    pub fn contains(&self, v: f64) -> bool {
        let (v, min, max) = (v as f32, self.min as f32, self.max as f32);
        v.is_finite() && (if self.min_open { v > min } else { v >= min }) && v <= max
    }

    /// The intersection of two ranges.
    pub fn and(self, other: Range) -> Range {
        let (min, min_open) = if other.min > self.min {
            (other.min, other.min_open)
        } else if other.min < self.min {
            (self.min, self.min_open)
        } else {
            (self.min, self.min_open || other.min_open)
        };
        Range {
            min,
            min_open,
            max: self.max.min(other.max),
        }
    }

    /// The smallest value a drag widget may set: `min`, or just above it when `min` is refused
    /// (10^-4: the panel's finest step).
    pub fn lowest(&self) -> f64 {
        if self.min_open {
            self.min + 1e-4
        } else {
            self.min
        }
    }

    /// `(0, 0.1]`, `[2, 10000]`, `(0, 1e6]`.
    pub fn interval(&self) -> String {
        let bound = |x: f64| {
            if x >= MAX_SEED {
                "2^64-1".to_owned()
            } else if x >= 1e6 {
                format!("{x:e}")
            } else {
                x.to_string()
            }
        };
        format!(
            "{}{}, {}]",
            if self.min_open { "(" } else { "[" },
            bound(self.min),
            bound(self.max)
        )
    }
}

/// A rule that ties a parameter's range to other parameters (K = n q, r_d <= r_pv).
#[derive(Debug, Clone, Copy)]
pub struct Coupling {
    /// The range given the other values.
    pub range: fn(&Parameters) -> Range,
    /// The error for a value outside it (`v` as read).
    pub message: fn(&Parameters, f64) -> String,
    /// What README's key list says it accepts, given the parameter's own range.
    pub accepted: fn(Range) -> String,
}

/// One parameter of a world file.
#[derive(Debug, Clone, Copy)]
pub struct Param {
    /// The table it is written in.
    pub section: Section,
    /// Its key in that table.
    pub key: &'static str,
    /// The paper's symbol (`r_d`, `d_max`, `ξ`), or the key where the paper has none.
    pub symbol: &'static str,
    /// A short name for the panel.
    pub label: &'static str,
    /// Its unit (`units` = the world's length unit), empty for a plain number.
    pub unit: &'static str,
    /// What it does, in one or two sentences (the panel's tooltip, README's key list).
    pub help: &'static str,
    /// The values a world file may give it.
    pub range: Range,
    /// The Parameters panel's drag speed.
    pub step: f64,
    /// Who reads it.
    pub reader: Reader,
    /// A further limit from other parameters.
    pub coupling: Option<Coupling>,
    /// For an optional value, what applies when it is absent (README's key list).
    pub absent: &'static str,
    /// Where its range comes from, when that is worth saying in an error (` (paper, ...)`).
    pub source: &'static str,
    /// Where the value lives.
    pub field: for<'a> fn(&'a mut Parameters) -> Field<'a>,
}

impl Param {
    /// Its value in `p`, as a number (None: an absent optional; a choice is its index).
    pub fn value(&self, p: &Parameters) -> Option<f64> {
        let mut copy = *p;
        match (self.field)(&mut copy) {
            Field::Real(v) => Some(*v as f64),
            Field::OptionalReal(v) => v.map(f64::from),
            Field::Count(v) => Some(*v as f64),
            Field::Seed(v) => Some(*v as f64),
            Field::Choice(c) => Some(c.index() as f64),
        }
    }

    /// The range it may take in `p`: its own, narrowed by its coupling.
    pub fn range_in(&self, p: &Parameters) -> Range {
        match self.coupling {
            Some(c) => self.range.and((c.range)(p)),
            None => self.range,
        }
    }

    /// Why `p`'s value is refused, or None when it is accepted (an absent optional is).
    pub fn check(&self, p: &Parameters) -> Option<String> {
        let v = self.value(p)?;
        let name = format!("{} {}", self.section.table(), self.key);
        if !self.range.contains(v) {
            let unit = if self.unit.is_empty() || self.unit == "units" {
                String::new()
            } else {
                format!(" {}", self.unit)
            };
            let integral = matches!(
                (self.field)(&mut p.clone()),
                Field::Count(_) | Field::Seed(_)
            );
            let r = self.range;
            let shown = format_value(v);
            return Some(if integral {
                format!(
                    "{name} must be between {} and {}, got {shown}",
                    r.min, r.max
                )
            } else if r.max >= MAX_COORD {
                let op = if r.min_open { ">" } else { ">=" };
                if v.is_finite() && v.abs() > MAX_COORD {
                    format!("{name} = {shown} is out of range (|value| <= {MAX_COORD})")
                } else {
                    format!("{name} must be a finite number {op} {}, got {shown}", r.min)
                }
            } else {
                format!(
                    "{name} must lie in {}{unit}{}, got {shown}",
                    r.interval(),
                    self.source
                )
            });
        }
        let c = self.coupling?;
        (!(c.range)(p).contains(v)).then(|| (c.message)(p, v))
    }
}

/// A value as the file wrote it (`0.1`, `NaN`, `72000`).
fn format_value(v: f64) -> String {
    if v.is_nan() {
        "NaN".into()
    } else {
        format!("{}", v as f32)
    }
}

/// The largest seed: any u64.
const MAX_SEED: f64 = u64::MAX as f64;

macro_rules! param {
    ($section:ident . $key:ident : $kind:ident, $symbol:expr, $label:expr, $unit:expr,
     $range:expr, $step:expr, $reader:ident, $help:expr $(, coupling = $c:expr)?
     $(, absent = $absent:expr)? $(, source = $source:expr)?) => {
        Param {
            section: Section::$section,
            key: stringify!($key),
            symbol: $symbol,
            label: $label,
            unit: $unit,
            help: $help,
            range: $range,
            step: $step,
            reader: Reader::$reader,
            coupling: param!(@coupling $($c)?),
            absent: param!(@text $($absent)?),
            source: param!(@text $($source)?),
            field: |p| param!(@field $kind, &mut param!(@table p, $section).$key),
        }
    };
    (@field Sampler, $v:expr) => { Field::Choice(Choice::Sampler($v)) };
    (@field Escape, $v:expr) => { Field::Choice(Choice::Escape($v)) };
    (@field Reading, $v:expr) => { Field::Choice(Choice::Reading($v)) };
    (@field Repulsion, $v:expr) => { Field::Choice(Choice::Repulsion($v)) };
    (@field Motion, $v:expr) => { Field::Choice(Choice::Motion($v)) };
    (@field $kind:ident, $v:expr) => { Field::$kind($v) };
    (@coupling) => { None };
    (@coupling $c:expr) => { Some($c) };
    (@text) => { "" };
    (@text $t:expr) => { $t };
    (@table $p:ident, Robot) => { $p.robot };
    (@table $p:ident, Planner) => { $p.planner };
    (@table $p:ident, Controller) => { $p.controller };
    (@table $p:ident, Sensing) => { $p.sensing };
}

/// K = n q must lie in [3, MAX_RAYS]: q's range given n.
const RAYS: Coupling = Coupling {
    range: |p| {
        let n = p.planner.sensors.max(1) as f64;
        Range::within((3.0 / n).ceil(), (MAX_RAYS as f64 / n).floor())
    },
    message: |p, _| {
        format!(
            "planner sensors*rotations = K must be between 3 and {MAX_RAYS}, got {}",
            p.planner.rays()
        )
    },
    accepted: |own| format!("{}, K = n·q ≤ {MAX_RAYS}", own.interval()),
};

/// r_d <= r_pv = d_max (1 - epsilon).
const SEARCH_IN_VIRTUAL: Coupling = Coupling {
    range: |p| Range::above(0.0, p.planner.virtual_radius() as f64),
    message: |p, v| {
        format!(
            "planner search_radius r_d = {} must not exceed r_pv = max_range*(1-epsilon) = {}",
            v as f32,
            p.planner.virtual_radius()
        )
    },
    accepted: |_| "(0, r_pv]".to_owned(),
};

/// An initial tracking error within the sensor range d_max: the robot starts where it senses
/// its reference's start.
const WITHIN_SENSOR_RANGE: Coupling = Coupling {
    range: |p| {
        let d = p.planner.max_range as f64;
        Range::within(-d, d)
    },
    message: |p, v| {
        format!(
            "an initial tracking error of {} is farther than the sensor range d_max = {}",
            v as f32, p.planner.max_range
        )
    },
    accepted: |_| "[-d_max, d_max]".to_owned(),
};

/// Every parameter, in the order the world file and the panel list them.
pub const PARAMS: &[Param] = &[
    param!(Robot.radius: Real, "R", "radius", "units", Range::above(0.0, MAX_COORD), 0.01, All,
        "Body radius of the disc robot (Khepera II: 2.75 cm)."),
    param!(Robot.wheel_base: Real, "L", "wheel base", "units", Range::above(0.0, MAX_COORD), 0.01, All,
        "Distance between the wheels (eq. 1, 17, 18)."),
    param!(Robot.max_wheel_speed: Real, "V_max", "max wheel speed", "units/s", Range::above(0.0, MAX_COORD), 0.1, All,
        "Saturation of |V_R| and |V_L|."),
    param!(Planner.sensors: Count, "n", "sensors", "", Range::within(1.0, 3600.0), 1.0, All,
        "Number of distance sensors around the robot (section III.A)."),
    param!(Planner.rotations: Count, "q", "rotations", "", Range::within(1.0, 3600.0), 1.0, All,
        "Scan positions per sensor: the robot turns q times, so K = n·q rays (at most 36000), γ = 360°/K.",
        coupling = RAYS),
    param!(Planner.max_range: Real, "d_max", "sensor range", "units", Range::above(0.0, MAX_COORD), 0.05, All,
        "Maximum range of a distance sensor; s_k = min(d_k, d_max) (eq. 3)."),
    param!(Planner.epsilon: Real, "ε", "epsilon", "", Range::above(0.0, 0.1), 0.001, All,
        "r_pv = d_max·(1 − ε), the virtual polygon's radius (eq. 4).",
        source = " (paper, section III.B)"),
    param!(Planner.search_radius: Real, "r_d", "search radius", "units", Range::above(0.0, MAX_COORD), 0.02, All,
        "Radius of the disk around u_R where the N candidates lie (eq. 7-8); at most r_pv.",
        coupling = SEARCH_IN_VIRTUAL),
    param!(Planner.candidates: Count, "N", "candidates", "", Range::within(1.0, MAX_CANDIDATES as f64), 1.0, All,
        "Number of candidate points per displacement (eq. 7-8)."),
    param!(Planner.revisit_penalty: Real, "T", "revisit penalty", "", Range::above(0.0, MAX_COORD), 1.0, All,
        "C = T when a candidate lies within r_d of an earlier position, else 1 (eq. 14)."),
    param!(Planner.tolerance: Real, "ξ", "tolerance", "units", Range::above(0.0, MAX_COORD), 0.01, All,
        "Goal tolerance: the goal is reached when closer than ξ (eq. 15)."),
    param!(Planner.max_displacements: Count, "M_max", "max displacements", "", Range::within(1.0, MAX_DISPLACEMENTS as f64), 1.0, All,
        "Upper bound on the number of displacements M."),
    param!(Planner.seed: Seed, "seed", "random seed", "", Range::within(0.0, MAX_SEED), 1.0, All,
        "Seed of every random choice (sampler rotation, GA)."),
    param!(Planner.safety_margin: OptionalReal, "s_m", "safety margin", "units", Range::within(0.0, MAX_COORD), 0.01, All,
        "Clearance kept beyond R along a candidate's segment; absent: 5 % of R.",
        absent = "0.05 R"),
    param!(Planner.moving_safety: OptionalReal, "s_mv", "moving safety", "units", Range::within(0.0, MAX_COORD), 0.05, All,
        "While driving, stop and replan when a moving obstacle the robot did not sense at the scan closes in nearer than this to the body; absent: R.",
        absent = "R"),
    param!(Planner.sampler: Sampler, "sampler", "sampler", "", Range::within(0.0, 1.0), 1.0, All,
        "How the N candidates are placed in the r_d disk: \"sunflower\" (even spiral) or \"uniform\" (seeded random)."),
    param!(Planner.escape_growth: Count, "e", "escape growth", "", Range::within(0.0, MAX_ESCAPE_GROWTH as f64), 1.0, All,
        "How many times r_d and N may grow by 1.5× in one displacement when every safe candidate is a revisit; 0 = off."),
    param!(Planner.escape: Escape, "escape", "escape when trapped", "", Range::within(0.0, 1.0), 1.0, All,
        "When the escape rule is spent and every safe candidate is still a revisit, or the leg has come no nearer the goal for a way round the world: \"map\" routes the rest of the leg by the distance to the goal through every obstacle point sensed so far (d_route replaces d_of in F, earlier positions forgotten); \"grow\" only grows r_d (the behaviour before, which nested traps defeat)."),
    param!(Planner.reading: Reading, "reading", "reading of F", "", Range::within(0.0, 1.0), 1.0, All,
        "How F (eq. 9-14) is read: \"sum\" adds the terms (F = d^of + α/d^O + α·C + B, with the body check, the goal override, the escape rule and the map); \"paper\" is eq. 9 as printed, F = d^of + α/d^O + α·B·C, where α·B·C = 0 inside the DP so C has no effect, B is the DP test alone, and there is no goal override, escape rule or map."),
    param!(Planner.repulsion: Repulsion, "repulsion", "repulsion term", "", Range::within(0.0, 1.0), 1.0, All,
        "How F's repulsion is written: \"plain\" is α/d^O as printed, an inverse length added to the length d^of, so its weight depends on the world's unit (100× less in mm than in cm); \"scaled\" is α·R²/d^O (R the robot radius), a length, so the same world in any unit makes the same choices."),
    param!(Planner.ga_population: Count, "J", "population", "", Range::within(2.0, 10_000.0), 1.0, Ga,
        "DPNA-GA population size."),
    param!(Planner.ga_generations: Count, "H", "generations", "", Range::within(1.0, 100_000.0), 1.0, Ga,
        "DPNA-GA generations."),
    param!(Planner.ga_crossover_rate: Real, "Rc", "crossover rate", "", Range::within(0.0, 1.0), 0.01, Ga,
        "DPNA-GA probability of crossover."),
    param!(Planner.ga_mutation_rate: Real, "Rm", "mutation rate", "", Range::within(0.0, 1.0), 0.01, Ga,
        "DPNA-GA per-gene mutation probability."),
    param!(Planner.classic_period: Real, "Δt_c", "control period", "s", Range::within(0.01, 1.0), 0.01, Classic,
        "APF, VFH, DWA and Bug2 command (v, w) once per period (at least one control step dt); each period is one displacement of the run."),
    param!(Planner.apf_attraction: Real, "ζ", "attraction gain", "", Range::above(0.0, MAX_COORD), 0.05, Apf,
        "APF: gain of the attractive potential (conic; quadratic within ξ of the goal)."),
    param!(Planner.apf_repulsion: Real, "η", "repulsion gain", "", Range::within(0.0, MAX_COORD), 0.05, Apf,
        "APF: gain of the repulsive potential η(1/ρ − 1/ρ₀)²/2 of each sensed point (ρ in robot radii)."),
    param!(Planner.apf_influence: OptionalReal, "ρ₀", "influence distance", "units", Range::above(0.0, MAX_COORD), 0.01, Apf,
        "APF: clearance beyond which a sensed point does not repel; absent: 2 R.",
        absent = "2 R"),
    param!(Planner.vfh_sector: Real, "α_s", "sector width", "°", Range::within(1.0, 45.0), 0.5, Vfh,
        "VFH: width of a sector of the polar histogram."),
    param!(Planner.vfh_threshold: Real, "τ", "valley threshold", "", Range::above(0.0, 1.0), 0.01, Vfh,
        "VFH: a sector whose obstacle density (0 to 1, 1 at the body) is below τ is free."),
    param!(Planner.vfh_smoothing: Count, "l", "smoothing", "sectors", Range::within(0.0, 20.0), 1.0, Vfh,
        "VFH: half-width of the histogram's smoothing window."),
    param!(Planner.vfh_wide: Real, "s_max", "wide valley", "°", Range::within(1.0, 360.0), 1.0, Vfh,
        "VFH: a valley wider than this is steered along s_max/2 inside its border (or at the goal within it)."),
    param!(Planner.dwa_horizon: Real, "T_h", "horizon", "s", Range::within(0.05, 10.0), 0.05, Dwa,
        "DWA: how far ahead each (v, w) is rolled out."),
    param!(Planner.dwa_v_samples: Count, "n_v", "v samples", "", Range::within(1.0, 100.0), 1.0, Dwa,
        "DWA: samples of v across the dynamic window."),
    param!(Planner.dwa_w_samples: Count, "n_w", "w samples", "", Range::within(1.0, 100.0), 1.0, Dwa,
        "DWA: samples of w across the dynamic window."),
    param!(Planner.dwa_heading: Real, "α_h", "heading weight", "", Range::within(0.0, MAX_COORD), 0.05, Dwa,
        "DWA: weight of the heading term (the goal's bearing after one period and braking)."),
    param!(Planner.dwa_clearance: Real, "β", "clearance weight", "", Range::within(0.0, MAX_COORD), 0.05, Dwa,
        "DWA: weight of the distance to the first collision along the arc."),
    param!(Planner.dwa_velocity: Real, "γ_v", "velocity weight", "", Range::within(0.0, MAX_COORD), 0.05, Dwa,
        "DWA: weight of the forward speed."),
    param!(Planner.bug_wall_distance: OptionalReal, "d_w", "wall distance", "units", Range::above(0.0, MAX_COORD), 0.01, Bug2,
        "Bug2: clearance kept from the boundary while following it; absent: R/2.",
        absent = "0.5 R"),
    param!(Controller.k1: Real, "k1", "gain k1", "units/s", Range::above(0.0, MAX_COORD), 0.05, All,
        "Gain on the sliding surface s1 = x_e (eq. 19-21)."),
    param!(Controller.k2: Real, "k2", "gain k2", "rad/s", Range::above(0.0, MAX_COORD), 0.05, All,
        "Gain on s2 = α_e + atan(v_r·y_e/κ) (eq. 19-21)."),
    param!(Controller.boundary_layer: Real, "φ", "boundary layer", "units", Range::above(0.0, MAX_COORD), 0.005, All,
        "Width of the boundary layer of sat(s1/φ) against chattering (eq. 22-23); keep k1·dt/φ below 1."),
    param!(Controller.boundary_layer_angle: Real, "φ₂", "angle boundary layer", "rad", Range::above(0.0, MAX_COORD), 0.005, All,
        "Width of the boundary layer of sat(s2/φ₂) (s2 is an angle); keep k2·dt/φ₂ below 1."),
    param!(Controller.reference_speed: Real, "v_r", "reference speed", "units/s", Range::above(0.0, MAX_COORD), 0.05, All,
        "Cruise speed of the reference trajectory."),
    param!(Controller.lateral_scale: Real, "κ", "lateral scale", "units²/s", Range::above(0.0, MAX_COORD), 0.5, All,
        "s2 = α_e + atan(v_r·y_e/κ): how hard a lateral error turns the robot. 1 is the paper's printed form; v_r²/κ must stay well below 1/dt (about 400 for a world in mm)."),
    param!(Controller.dt: Real, "dt", "control step", "s", Range::above(0.0, 1.0), 0.001, All,
        "Control and integration step."),
    param!(Controller.initial_x_e: Real, "x_e(0)", "initial error x_e", "units", Range::within(-MAX_COORD, MAX_COORD), 0.01, All,
        "Initial tracking error along the robot's heading (eq. 16): the robot starts this far behind the reference's start, so the errors converge from it as in Fig. 15; 0 starts on the reference.",
        coupling = WITHIN_SENSOR_RANGE),
    param!(Controller.initial_y_e: Real, "y_e(0)", "initial error y_e", "units", Range::within(-MAX_COORD, MAX_COORD), 0.01, All,
        "Initial tracking error to the robot's left (eq. 16): the robot starts this far to the right of the reference's start.",
        coupling = WITHIN_SENSOR_RANGE),
    param!(Controller.initial_alpha_e_deg: Real, "α_e(0)", "initial error α_e", "°", Range::within(-90.0, 90.0), 1.0, All,
        "Initial heading error (eq. 16): the reference's start heading less the robot's, degrees."),
    param!(Controller.motion: Motion, "motion", "motion", "", Range::within(0.0, 1.0), 1.0, All,
        "How the plans are driven: \"stop\" is the paper (the robot rests within ξ of every u_lo, scans, turns on the spot); \"continuous\" plans the next displacement from u_lo(m) while driving there and joins the segments with arcs of bounded curvature, at a cruise speed from the wheel limit (not v_r), slowed where clearance is small."),
    param!(Sensing.range_noise: Real, "σ_s", "range noise", "units", Range::within(0.0, MAX_COORD), 0.01, All,
        "Standard deviation of each ray's range error (beyond the paper; 0, the default, reads exact ranges). s_k = min(d_k + e_k, d_max), e_k normal, at least 0."),
    param!(Sensing.dropout: Real, "p_d", "dropout", "", Range::within(0.0, 1.0), 0.01, All,
        "Probability that a ray returns d_max whatever it hits (a missed echo); 0, the default, never."),
    param!(Sensing.seed: Seed, "seed_s", "noise seed", "", Range::within(0.0, MAX_SEED), 1.0, All,
        "Seed of the sensor noise: the same seed gives the same run, another seed another run."),
];

/// The parameters of one table, in order.
pub fn of(section: Section) -> impl Iterator<Item = &'static Param> {
    PARAMS.iter().filter(move |p| p.section == section)
}

/// The first refused value among `section`'s parameters: `(key, message)`.
pub fn check_section(p: &Parameters, section: Section) -> Option<(&'static str, String)> {
    of(section).find_map(|spec| spec.check(p).map(|m| (spec.key, m)))
}

/// A number as TOML writes it so that it reads back as the same f32 (`5.0`, `0.1`).
pub fn toml_number(x: f32) -> String {
    format!("{x:?}")
}

/// `section`'s table as TOML (header and one `key = value` line each; absent optionals left
/// out).
pub fn section_toml(p: &Parameters, section: Section) -> String {
    let mut s = format!("[{}]\n", section.table());
    for spec in of(section) {
        let mut copy = *p;
        let value = match (spec.field)(&mut copy) {
            Field::Real(v) => toml_number(*v),
            Field::OptionalReal(None) => continue,
            Field::OptionalReal(Some(v)) => toml_number(*v),
            Field::Count(v) => v.to_string(),
            Field::Seed(v) => v.to_string(),
            Field::Choice(c) => format!("\"{}\"", c.name()),
        };
        let _ = writeln!(s, "{} = {value}", spec.key);
    }
    s
}

/// README's key list: one Markdown row per parameter (key, symbol, unit, range, default, help).
pub fn markdown_table() -> String {
    let defaults = Parameters::default();
    let mut s = String::from(
        "| table | key | symbol | unit | accepted | default | what it does |\n|---|---|---|---|---|---|---|\n",
    );
    for p in PARAMS {
        let mut copy = defaults;
        let (accepted, default) = match ((p.field)(&mut copy), p.coupling) {
            (Field::Choice(c), _) => (c.names().join(", "), c.name().to_owned()),
            (Field::OptionalReal(None), _) => (p.range.interval(), p.absent.to_owned()),
            (_, Some(c)) => (
                (c.accepted)(p.range),
                p.value(&defaults).map_or("-".into(), format_value),
            ),
            (_, None) => (
                p.range.interval(),
                p.value(&defaults).map_or("-".into(), format_value),
            ),
        };
        let unit = if p.unit.is_empty() { "-" } else { p.unit };
        let _ = writeln!(
            s,
            "| {} | `{}` | {} | {unit} | {accepted} | {default} | {} |",
            p.section.table(),
            p.key,
            p.symbol,
            p.help.replace('|', "\\|")
        );
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_key_of_every_section_is_in_the_table_once() {
        // serde's view of each struct: the keys a file may write.
        let keys = |v: toml::Value| -> Vec<String> {
            v.as_table().expect("a table").keys().cloned().collect()
        };
        let full = PlannerParams {
            safety_margin: Some(0.1),
            moving_safety: Some(1.0),
            apf_influence: Some(0.5),
            bug_wall_distance: Some(0.2),
            ..Default::default()
        };
        for (section, mut serde_keys) in [
            (
                Section::Robot,
                keys(toml::Value::try_from(RobotParams::default()).unwrap()),
            ),
            (Section::Planner, keys(toml::Value::try_from(full).unwrap())),
            (
                Section::Controller,
                keys(toml::Value::try_from(ControllerParams::default()).unwrap()),
            ),
            (
                Section::Sensing,
                keys(toml::Value::try_from(SensingParams::default()).unwrap()),
            ),
        ] {
            let mut table: Vec<String> = of(section).map(|p| p.key.to_owned()).collect();
            table.sort();
            serde_keys.sort();
            assert_eq!(table, serde_keys, "{section:?}");
        }
    }

    #[test]
    fn defaults_are_accepted_and_each_bound_is_where_the_table_says() {
        let defaults = Parameters::default();
        for spec in PARAMS {
            assert_eq!(spec.check(&defaults), None, "{} default", spec.key);
            let set = |v: f64| {
                let mut p = defaults;
                match (spec.field)(&mut p) {
                    Field::Real(x) => *x = v as f32,
                    Field::OptionalReal(x) => *x = Some(v as f32),
                    Field::Count(x) => *x = v as u32,
                    Field::Seed(x) => *x = v as u64,
                    Field::Choice(_) => {}
                }
                p
            };
            let choice = matches!((spec.field)(&mut defaults.clone()), Field::Choice(_));
            if choice || spec.key == "seed" {
                continue;
            }
            let r = spec.range_in(&defaults);
            assert_eq!(
                spec.check(&set(r.max)).is_none(),
                r.max <= spec.range.max,
                "{}",
                spec.key
            );
            let step = if matches!((spec.field)(&mut defaults.clone()), Field::Count(_)) {
                1.0
            } else {
                r.max.abs() * 1e-3 + 1e-3
            };
            assert!(
                spec.check(&set(r.max + step)).is_some(),
                "{} above max",
                spec.key
            );
            assert_eq!(
                spec.check(&set(r.min)).is_some(),
                r.min_open,
                "{} at min",
                spec.key
            );
            if r.min - step >= 0.0 {
                assert!(
                    spec.check(&set(r.min - step)).is_some(),
                    "{} below min",
                    spec.key
                );
            }
        }
    }

    #[test]
    fn couplings_narrow_the_range() {
        let mut p = Parameters::default();
        p.planner.sensors = 8;
        let q = PARAMS.iter().find(|s| s.key == "rotations").unwrap();
        assert_eq!(
            q.range_in(&p),
            Range::within(1.0, 3600.0).and(Range::within(1.0, 4500.0))
        );
        p.planner.sensors = 1;
        assert_eq!(q.range_in(&p).min, 3.0);
        let rd = PARAMS.iter().find(|s| s.key == "search_radius").unwrap();
        assert!((rd.range_in(&p).max - 9.0).abs() < 1e-5);
        p.planner.search_radius = 9.5;
        assert!(rd.check(&p).unwrap().contains("must not exceed r_pv"));
    }

    #[test]
    fn written_sections_read_back_equal() {
        let mut p = Parameters::default();
        p.planner.safety_margin = Some(0.25);
        p.planner.sampler = Sampler::Uniform;
        p.controller.dt = 0.005;
        p.sensing.range_noise = 0.3;
        p.sensing.seed = 7;
        let text = Section::ALL.map(|s| section_toml(&p, s)).join("\n");
        let v: toml::Table = text.parse().unwrap();
        let back = Parameters {
            robot: v["robot"].clone().try_into().unwrap(),
            planner: v["planner"].clone().try_into().unwrap(),
            controller: v["controller"].clone().try_into().unwrap(),
            sensing: v["sensing"].clone().try_into().unwrap(),
        };
        assert_eq!(back, p);
    }

    #[test]
    fn readme_lists_the_table() {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("README.md");
        let readme = std::fs::read_to_string(&path).expect("README.md");
        let (begin, end) = ("<!-- params:begin -->\n", "<!-- params:end -->");
        let a = readme.find(begin).expect("README has the params markers") + begin.len();
        let b = readme.find(end).expect("README has the params end marker");
        let want = markdown_table();
        if readme[a..b] != want {
            if std::env::var_os("UPDATE_README").is_some() {
                let text = format!("{}{want}{}", &readme[..a], &readme[b..]);
                crate::atomic_file::write(&path, text.as_bytes()).expect("write README.md");
            } else {
                panic!(
                    "README's parameter list differs from PARAMS; rerun with UPDATE_README=1:\n{want}"
                );
            }
        }
    }
}
