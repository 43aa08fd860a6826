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

impl Quantity {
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
/// the y axis's label and the curves.
#[derive(Debug, Clone, PartialEq)]
pub struct TimePlot {
    /// Its name: the file stem `dpna figure` writes (`errors` → `errors.png`).
    pub id: &'static str,
    /// The title, with the paper's figure or equations.
    pub title: &'static str,
    /// The y axis: quantity and unit (`units` becomes the world's unit).
    pub y_label: String,
    /// The curves, in legend order.
    pub curves: Vec<Quantity>,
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
            y_label: format!("x_e, y_e [{unit}]; α_e [rad]"),
            curves: vec![Quantity::ErrorX, Quantity::ErrorY, Quantity::ErrorAlpha],
        },
        TimePlot {
            id: "surfaces",
            title: "Sliding surfaces s1, s2 (eq. 20)",
            y_label: format!("s1 [{unit}]; s2 [rad]"),
            curves: vec![Quantity::S1, Quantity::S2],
        },
        TimePlot {
            id: "lyapunov",
            title: "Lyapunov function V = y_e²/2 (eq. 19)",
            y_label: format!("V [{unit}²]"),
            curves: vec![Quantity::Lyapunov],
        },
        TimePlot {
            id: "speeds",
            title: "Speeds v, ω and wheel speeds V_R, V_L (eq. 17-18)",
            y_label: format!("v, V_R, V_L [{unit}/s]; ω [rad/s]"),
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
            y_label: "α [rad]".to_owned(),
            curves: vec![Quantity::Heading, Quantity::ReferenceHeading],
        },
        TimePlot {
            id: "coordinates",
            title: "Coordinates against time (Fig. 13)",
            y_label: format!("x, y [{unit}]"),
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
