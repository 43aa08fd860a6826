//! The time plots of a tracked run, defined once: which quantities each plot shows, their
//! names, the paper's figure or equation, and how each is read from a [`TrackSample`]. The
//! app's plots panel (egui_plot) and `dpna figure` (plotters, PNG or SVG) both draw
//! [`time_plots`], so a curve is added or renamed here and nowhere else.

use crate::sim::TrackSample;
use crate::world::World;

/// One quantity of the run against time.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Quantity {
    /// x_e, the tracking error along the robot's heading (eq. 16).
    ErrorX,
    /// y_e, the tracking error to the robot's left (eq. 16).
    ErrorY,
    /// alpha_e, the heading error, rad (eq. 16).
    ErrorAlpha,
    /// s1 = x_e, the first sliding surface (eq. 20).
    S1,
    /// s2 = alpha_e + atan(v_r y_e / kappa), the second sliding surface, rad (eq. 20).
    S2,
    /// V = y_e^2 / 2, the Lyapunov function of the lateral error (eq. 19).
    Lyapunov,
    /// v, the commanded forward speed.
    Speed,
    /// omega, the commanded turn rate, rad/s.
    TurnRate,
    /// V_R, the right wheel's speed (eq. 17).
    RightWheel,
    /// V_L, the left wheel's speed (eq. 18).
    LeftWheel,
    /// The robot's heading alpha(t), rad.
    Heading,
    /// The reference's heading alpha_r(t), rad.
    ReferenceHeading,
    /// The robot's x.
    X,
    /// The robot's y.
    Y,
    /// Moving obstacle i's x (0-based index).
    MoverX(usize),
    /// Moving obstacle i's y (0-based index).
    MoverY(usize),
}

/// What a quantity is measured in: each plot draws one y axis per unit, so that lengths are
/// never read against an angle's scale.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Unit {
    /// The world's length unit (`units` in the world file; cm for the paper's worlds).
    Length,
    /// The world's length unit, squared (V = y_e²/2).
    Area,
    /// Radians.
    Angle,
    /// The world's length unit per second.
    Speed,
    /// Radians per second.
    TurnRate,
}

impl Unit {
    /// Its symbol, with `length` the world's length unit: `cm`, `cm²`, `rad`, `cm/s`, `rad/s`.
    pub fn symbol(self, length: &str) -> String {
        match self {
            Unit::Length => length.to_owned(),
            Unit::Area => format!("{length}²"),
            Unit::Angle => "rad".to_owned(),
            Unit::Speed => format!("{length}/s"),
            Unit::TurnRate => "rad/s".to_owned(),
        }
    }
}

impl Quantity {
    /// What it is measured in.
    pub fn unit(self) -> Unit {
        match self {
            Quantity::ErrorAlpha
            | Quantity::S2
            | Quantity::Heading
            | Quantity::ReferenceHeading => Unit::Angle,
            Quantity::Lyapunov => Unit::Area,
            Quantity::Speed | Quantity::RightWheel | Quantity::LeftWheel => Unit::Speed,
            Quantity::TurnRate => Unit::TurnRate,
            Quantity::ErrorX
            | Quantity::ErrorY
            | Quantity::S1
            | Quantity::X
            | Quantity::Y
            | Quantity::MoverX(_)
            | Quantity::MoverY(_) => Unit::Length,
        }
    }

    /// Its symbol alone, for an axis label (`x_e`, `ω`; `x` for every x coordinate).
    pub fn symbol(self) -> String {
        match self {
            Quantity::S1 => "s1".into(),
            Quantity::S2 => "s2".into(),
            Quantity::Lyapunov => "V".into(),
            Quantity::Heading => "α".into(),
            Quantity::ReferenceHeading => "α_r".into(),
            Quantity::X | Quantity::MoverX(_) => "x".into(),
            Quantity::Y | Quantity::MoverY(_) => "y".into(),
            q => q.label(),
        }
    }

    /// Its legend text (the paper's symbol).
    pub fn label(self) -> String {
        match self {
            Quantity::ErrorX => "x_e".into(),
            Quantity::ErrorY => "y_e".into(),
            Quantity::ErrorAlpha => "α_e".into(),
            Quantity::S1 => "s1 = x_e".into(),
            Quantity::S2 => "s2 = α_e + atan(v_r·y_e/κ)".into(),
            Quantity::Lyapunov => "V = y_e²/2".into(),
            Quantity::Speed => "v".into(),
            Quantity::TurnRate => "ω".into(),
            Quantity::RightWheel => "V_R".into(),
            Quantity::LeftWheel => "V_L".into(),
            Quantity::Heading => "α (robot)".into(),
            Quantity::ReferenceHeading => "α_r (reference)".into(),
            Quantity::X => "robot x".into(),
            Quantity::Y => "robot y".into(),
            Quantity::MoverX(i) => format!("obstacle {} x", i + 1),
            Quantity::MoverY(i) => format!("obstacle {} y", i + 1),
        }
    }

    /// Its value at sample `s` of a run in `world`.
    pub fn of(self, s: &TrackSample, world: &World) -> f64 {
        let c = &s.control;
        let mover = |i: usize| world.moving_obstacles[i].position_at(s.t);
        match self {
            Quantity::ErrorX => c.error.x,
            Quantity::ErrorY => c.error.y,
            Quantity::ErrorAlpha => c.error.alpha,
            Quantity::S1 => c.surfaces.0,
            Quantity::S2 => c.surfaces.1,
            Quantity::Lyapunov => 0.5 * c.error.y * c.error.y,
            Quantity::Speed => c.v,
            Quantity::TurnRate => c.w,
            Quantity::RightWheel => c.v_right,
            Quantity::LeftWheel => c.v_left,
            Quantity::Heading => s.pose.alpha,
            Quantity::ReferenceHeading => s.reference.alpha,
            Quantity::X => s.pose.x,
            Quantity::Y => s.pose.y,
            Quantity::MoverX(i) => mover(i).x as f64,
            Quantity::MoverY(i) => mover(i).y as f64,
        }
    }
}

/// One plot against time: a file name, a title that names the paper's figure or equation,
/// and the curves.
#[derive(Debug, Clone, PartialEq)]
pub struct TimePlot {
    /// Its name: the file stem `dpna figure` writes (`errors` → `errors.png`).
    pub id: &'static str,
    /// The title, with the paper's figure or equations.
    pub title: &'static str,
    /// The world's length unit (`units`, or "units" when the world names none).
    pub length_unit: String,
    /// The curves, in legend order.
    pub curves: Vec<Quantity>,
}

/// One y axis of a [`TimePlot`]: the curves measured in one unit.
#[derive(Debug, Clone, PartialEq)]
pub struct PlotAxis {
    /// What its curves are measured in.
    pub unit: Unit,
    /// The unit's symbol (`cm`, `rad/s`).
    pub symbol: String,
    /// Its curves, in legend order.
    pub curves: Vec<Quantity>,
}

impl TimePlot {
    /// One axis per unit, in the order the units first appear among the curves.
    pub fn axes(&self) -> Vec<PlotAxis> {
        let mut axes: Vec<PlotAxis> = Vec::new();
        for &q in &self.curves {
            match axes.iter_mut().find(|a| a.unit == q.unit()) {
                Some(a) => a.curves.push(q),
                None => axes.push(PlotAxis {
                    unit: q.unit(),
                    symbol: q.unit().symbol(&self.length_unit),
                    curves: vec![q],
                }),
            }
        }
        axes
    }

    /// The y axis's label for a plot that draws every curve on one axis: each axis's
    /// [`PlotAxis::label`], `x_e, y_e [cm]; α_e [rad]`.
    pub fn y_label(&self) -> String {
        self.axes()
            .iter()
            .map(PlotAxis::label)
            .collect::<Vec<_>>()
            .join("; ")
    }
}

impl PlotAxis {
    /// Its label: its quantities' symbols, each once, and the unit: `x_e, y_e [cm]`.
    pub fn label(&self) -> String {
        let mut names: Vec<String> = Vec::new();
        for q in &self.curves {
            if !names.contains(&q.symbol()) {
                names.push(q.symbol());
            }
        }
        format!("{} [{}]", names.join(", "), self.symbol)
    }
}

/// The time plots of a run in `world`, in the order the app and `dpna figure` show them:
/// tracking errors (Fig. 15), sliding surfaces, the Lyapunov function (eq. 19), speeds and
/// wheel speeds, headings, and coordinates with the moving obstacles' (Fig. 13).
pub fn time_plots(world: &World) -> Vec<TimePlot> {
    let unit = world
        .units
        .as_deref()
        .filter(|u| !u.trim().is_empty())
        .unwrap_or("units");
    let mut coordinates = vec![Quantity::X, Quantity::Y];
    for i in 0..world.moving_obstacles.len() {
        coordinates.extend([Quantity::MoverX(i), Quantity::MoverY(i)]);
    }
    vec![
        TimePlot {
            id: "errors",
            title: "Tracking errors x_e, y_e, α_e (Fig. 15, eq. 16)",
            length_unit: unit.to_owned(),
            curves: vec![Quantity::ErrorX, Quantity::ErrorY, Quantity::ErrorAlpha],
        },
        TimePlot {
            id: "surfaces",
            title: "Sliding surfaces s1, s2 (eq. 20)",
            length_unit: unit.to_owned(),
            curves: vec![Quantity::S1, Quantity::S2],
        },
        TimePlot {
            id: "lyapunov",
            title: "Lyapunov function V = y_e²/2 (eq. 19)",
            length_unit: unit.to_owned(),
            curves: vec![Quantity::Lyapunov],
        },
        TimePlot {
            id: "speeds",
            title: "Speeds v, ω and wheel speeds V_R, V_L (eq. 17-18)",
            length_unit: unit.to_owned(),
            curves: vec![
                Quantity::Speed,
                Quantity::TurnRate,
                Quantity::RightWheel,
                Quantity::LeftWheel,
            ],
        },
        TimePlot {
            id: "heading",
            title: "Heading α(t) of the robot and of the reference",
            length_unit: unit.to_owned(),
            curves: vec![Quantity::Heading, Quantity::ReferenceHeading],
        },
        TimePlot {
            id: "coordinates",
            title: "Coordinates against time (Fig. 13)",
            length_unit: unit.to_owned(),
            curves: coordinates,
        },
    ]
}

/// `f` over `samples` as (t, value) points, at most about `max_points` of them: each bucket of
/// samples gives its minimum and its maximum, in time order, so short spikes (the tracking
/// error when a new local objective starts) stay visible. Every sample when there are few.
pub fn decimate(
    samples: &[TrackSample],
    f: impl Fn(&TrackSample) -> f64,
    max_points: usize,
) -> Vec<[f64; 2]> {
    if samples.len() <= max_points.max(2) {
        return samples.iter().map(|s| [s.t, f(s)]).collect();
    }
    let size = samples.len().div_ceil((max_points / 2).max(1));
    let mut out = Vec::with_capacity(max_points + 2);
    for chunk in samples.chunks(size) {
        let (mut lo, mut hi) = (0, 0);
        let (mut lo_v, mut hi_v) = (f(&chunk[0]), f(&chunk[0]));
        for (i, s) in chunk.iter().enumerate().skip(1) {
            let v = f(s);
            if v < lo_v {
                (lo, lo_v) = (i, v);
            }
            if v > hi_v {
                (hi, hi_v) = (i, v);
            }
        }
        let (first, second) = if lo <= hi {
            ((lo, lo_v), (hi, hi_v))
        } else {
            ((hi, hi_v), (lo, lo_v))
        };
        out.push([chunk[first.0].t, first.1]);
        if second.0 != first.0 {
            out.push([chunk[second.0].t, second.1]);
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::control::{ControlOutput, Pose, TrackingError};

    fn sample(t: f64, y_e: f64) -> TrackSample {
        TrackSample {
            t,
            pose: Pose::default(),
            reference: Pose::default(),
            control: ControlOutput {
                error: TrackingError {
                    x: 0.0,
                    y: y_e,
                    alpha: 0.0,
                },
                ..ControlOutput::default()
            },
            displacement: 0,
        }
    }

    #[test]
    fn decimation_keeps_a_one_sample_spike_and_time_order() {
        let samples: Vec<TrackSample> = (0..10_000)
            .map(|i| sample(i as f64 * 0.01, if i == 4321 { 5.0 } else { 0.0 }))
            .collect();
        let points = decimate(&samples, |s| s.control.error.y, 200);
        assert!(points.len() <= 202, "{} points", points.len());
        assert!(points.iter().any(|p| p[1] == 5.0), "the spike is lost");
        assert!(
            points.windows(2).all(|w| w[0][0] < w[1][0]),
            "not in time order"
        );
        assert_eq!(decimate(&samples[..50], |s| s.t, 200).len(), 50);
    }

    fn world(stem: &str) -> World {
        let e = crate::world::examples::find(stem).expect("a shipped world");
        crate::world::parse_world(e.toml, stem).expect("valid")
    }

    #[test]
    fn the_lyapunov_function_is_half_the_squared_lateral_error() {
        let w = world("s1");
        assert_eq!(Quantity::Lyapunov.of(&sample(0.0, -3.0), &w), 4.5);
        assert_eq!(Quantity::ErrorY.of(&sample(0.0, -3.0), &w), -3.0);
    }

    #[test]
    fn each_unit_gets_its_own_axis_in_first_appearance_order() {
        let plots = time_plots(&world("s1"));
        let plot = |id: &str| plots.iter().find(|p| p.id == id).expect(id).clone();
        let axes = plot("speeds").axes();
        let units: Vec<(Unit, &str)> = axes.iter().map(|a| (a.unit, a.symbol.as_str())).collect();
        assert_eq!(units, [(Unit::Speed, "cm/s"), (Unit::TurnRate, "rad/s")]);
        assert_eq!(
            axes[0].curves,
            [Quantity::Speed, Quantity::RightWheel, Quantity::LeftWheel]
        );
        assert_eq!(plot("errors").y_label(), "x_e, y_e [cm]; α_e [rad]");
        assert_eq!(plot("surfaces").y_label(), "s1 [cm]; s2 [rad]");
        assert_eq!(plot("lyapunov").y_label(), "V [cm²]");
        assert_eq!(plot("heading").y_label(), "α, α_r [rad]");
        let dynamic = time_plots(&world("s1_dynamic"));
        let coords = dynamic.last().expect("coordinates");
        assert_eq!(coords.axes().len(), 1);
        assert_eq!(coords.y_label(), "x, y [cm]");
        // Every curve is on exactly one axis.
        for p in &plots {
            let n: usize = p.axes().iter().map(|a| a.curves.len()).sum();
            assert_eq!(n, p.curves.len(), "{}", p.id);
        }
    }

    #[test]
    fn coordinates_name_every_moving_obstacle() {
        assert_eq!(
            time_plots(&world("s1")).last().map(|p| p.curves.len()),
            Some(2)
        );
        let w = world("s1_dynamic");
        let coords = time_plots(&w).pop().expect("a coordinates plot");
        assert_eq!(coords.curves.len(), 2 + 2 * w.moving_obstacles.len());
        assert_eq!(Quantity::MoverY(0).label(), "obstacle 1 y");
    }
}
