//! The sliding mode controller of section IV (eq. 16-23).
//!
//! Tracking error in the robot frame (eq. 16):
//!
//! ```text
//! x_e =  cos(a)(x_r - x) + sin(a)(y_r - y)
//! y_e = -sin(a)(x_r - x) + cos(a)(y_r - y)
//! a_e = a_r - a
//! ```
//!
//! Differentiating with the kinematics of eq. 1 (v = (V_R + V_L)/2, w = (V_R - V_L)/L):
//!
//! ```text
//! x_e' =  y_e w - v + v_r cos(a_e)
//! y_e' = -x_e w + v_r sin(a_e)
//! a_e' =  w_r - w
//! ```
//!
//! Sliding surfaces (eq. 20): s1 = x_e, s2 = a_e + g with g = atan(c v_r y_e), c = 1/kappa.
//! The paper prints atan(v_r y_e), which is not free of units: kappa (units^2/s, default 1,
//! the printed form) lets a world in mm behave like the same world in cm. On s = 0,
//! a_e = -g and V = y_e^2/2 has V' = -v_r y_e sin(atan(c v_r y_e)) <= 0 (eq. 19).
//! Imposing s' = -k sat(s/phi) (eq. 21) with
//! s2' = w_r - w + dg/dv_r v_r' + dg/dy_e (v_r sin(a_e) - x_e w),
//! dg/dv_r = c y_e/q, dg/dy_e = c v_r/q, q = 1 + (c v_r y_e)^2, and solving for w and v:
//!
//! ```text
//! w = [w_r + c (y_e v_r' + v_r^2 sin(a_e))/q + k2 sat(s2/phi_2)] / [1 + c v_r x_e/q]
//! v = y_e w + v_r cos(a_e) + k1 sat(s1/phi)
//! ```
//!
//! s1 is a length and s2 an angle, so each has its boundary layer (phi in units, phi_2 in
//! rad); inside them the loops are proportional with gains k1/phi and k2/phi_2, which must
//! stay below about 1/dt for the discrete loop not to overshoot every step.
//! Near s = 0 the lateral error decays at the rate c v_r^2 (y_e' = -v_r sin(g)); a rate
//! close to 1/dt makes the discrete loop overshoot and the wheel speeds flip sign every step.
//!
//! The printed eq. 23 drops the -x_e w part of y_e' (it keeps only v_r sin(a_e)), which leaves
//! w on both sides; the form above is the exact solution. The denominator is kept >= 0.2 so a
//! large negative x_e cannot blow w up. Wheel speeds follow from eq. 17-18 and are saturated at
//! the wheel limit, scaling both together so the turn ratio is kept.

use super::{Pose, ReferenceState};
use crate::geom::wrap_pi;

/// Tracking error p_e = (x_e, y_e, alpha_e) of eq. 16.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct TrackingError {
    /// x_e, along the robot's heading.
    pub x: f64,
    /// y_e, to the robot's left.
    pub y: f64,
    /// alpha_e, wrapped into (-pi, pi].
    pub alpha: f64,
}

impl TrackingError {
    /// Eq. 16 for robot pose `p` and reference `r`.
    pub fn new(p: Pose, r: &ReferenceState) -> Self {
        let dx = r.x - p.x;
        let dy = r.y - p.y;
        let (s, c) = p.alpha.sin_cos();
        Self {
            x: c * dx + s * dy,
            y: -s * dx + c * dy,
            alpha: wrap_pi(r.alpha - p.alpha),
        }
    }

    /// Eq. 16 for robot pose `p` and a reference standing at `r`.
    pub fn between(p: Pose, r: Pose) -> Self {
        Self::new(
            p,
            &ReferenceState {
                x: r.x,
                y: r.y,
                alpha: r.alpha,
                ..ReferenceState::default()
            },
        )
    }
}

/// What the controller commands at one step.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ControlOutput {
    /// The tracking error it acted on.
    pub error: TrackingError,
    /// Sliding surfaces (s1, s2).
    pub surfaces: (f64, f64),
    /// Commanded v after wheel saturation.
    pub v: f64,
    /// Commanded w after wheel saturation.
    pub w: f64,
    /// V_R after saturation.
    pub v_right: f64,
    /// V_L after saturation.
    pub v_left: f64,
}

/// sat(x) = x clipped to [-1, 1].
fn sat(x: f64) -> f64 {
    x.clamp(-1.0, 1.0)
}

/// Eq. 17-18 then saturation: (V_R, V_L) with |V| <= `limit`, scaled together.
pub fn saturate_wheels(v: f64, w: f64, wheel_base: f64, limit: f64) -> (f64, f64) {
    let vr = v + wheel_base * w / 2.0;
    let vl = v - wheel_base * w / 2.0;
    let m = vr.abs().max(vl.abs());
    if m > limit && m > 0.0 {
        (vr * limit / m, vl * limit / m)
    } else {
        (vr, vl)
    }
}

/// The controller's gains and the robot's wheel geometry.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SlidingModeController {
    /// k1.
    pub k1: f64,
    /// k2.
    pub k2: f64,
    /// phi, boundary layer of sat(s1/phi), units.
    pub phi: f64,
    /// phi_2, boundary layer of sat(s2/phi_2), rad.
    pub phi_angle: f64,
    /// kappa, units^2/s: s2 = alpha_e + atan(v_r y_e / kappa).
    pub kappa: f64,
    /// L, wheel base.
    pub wheel_base: f64,
    /// Wheel speed limit.
    pub max_wheel_speed: f64,
}

impl SlidingModeController {
    /// The control law (eq. 23, derived above) for pose `p` tracking `r`.
    pub fn control(&self, p: Pose, r: &ReferenceState) -> ControlOutput {
        let e = TrackingError::new(p, r);
        let c = 1.0 / self.kappa;
        let q = 1.0 + (c * r.v * e.y).powi(2);
        let s1 = e.x;
        let s2 = e.alpha + (c * r.v * e.y).atan();
        let denom = (1.0 + c * r.v * e.x / q).max(0.2);
        let w = (r.w
            + c * (e.y * r.dv + r.v * r.v * e.alpha.sin()) / q
            + self.k2 * sat(s2 / self.phi_angle))
            / denom;
        let v = e.y * w + r.v * e.alpha.cos() + self.k1 * sat(s1 / self.phi);
        let (v_right, v_left) = saturate_wheels(v, w, self.wheel_base, self.max_wheel_speed);
        ControlOutput {
            error: e,
            surfaces: (s1, s2),
            v: 0.5 * (v_right + v_left),
            w: (v_right - v_left) / self.wheel_base,
            v_right,
            v_left,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::super::{Reference, rk4_step};
    use super::*;

    fn ctrl() -> SlidingModeController {
        SlidingModeController {
            k1: 2.0,
            k2: 4.0,
            phi: 0.05,
            phi_angle: 0.05,
            kappa: 1.0,
            wheel_base: 5.3,
            max_wheel_speed: 20.0,
        }
    }

    /// Tracks `reference(t)` from `p0` for `duration`; returns the errors over time.
    fn track(
        c: &SlidingModeController,
        mut p: Pose,
        reference: impl Fn(f64) -> ReferenceState,
        duration: f64,
    ) -> Vec<ControlOutput> {
        let dt = 0.01;
        let mut out = Vec::new();
        let mut t = 0.0;
        while t < duration {
            let o = c.control(p, &reference(t));
            assert!(o.v_right.abs() <= c.max_wheel_speed + 1e-9);
            assert!(o.v_left.abs() <= c.max_wheel_speed + 1e-9);
            p = rk4_step(p, o.v_right, o.v_left, c.wheel_base, dt);
            out.push(o);
            t += dt;
        }
        out
    }

    fn norm(e: &TrackingError) -> f64 {
        (e.x * e.x + e.y * e.y).sqrt() + e.alpha.abs()
    }

    #[test]
    fn converges_on_a_straight_line_from_an_offset() {
        // r_d = 4: start 0.2 r_d to the side and 30 degrees off.
        let v_r = 5.0;
        let straight = |t: f64| ReferenceState {
            x: v_r * t,
            y: 0.0,
            alpha: 0.0,
            v: v_r,
            dv: 0.0,
            w: 0.0,
        };
        let p0 = Pose {
            x: 0.0,
            y: 0.8,
            alpha: 30f64.to_radians(),
        };
        let out = track(&ctrl(), p0, straight, 8.0);
        let first = norm(&out[0].error);
        let last = norm(&out.last().unwrap().error);
        assert!(first > 0.5);
        assert!(last < 1e-3, "final error {last}");
    }

    /// A circle of radius 10 followed at v_r = 4, lengths multiplied by `scale`.
    fn scaled_circle(scale: f64) -> impl Fn(f64) -> ReferenceState {
        let (v_r, radius) = (4.0 * scale, 10.0 * scale);
        let w_r = v_r / radius;
        move |t: f64| {
            let a = w_r * t;
            ReferenceState {
                x: radius * a.sin(),
                y: radius * (1.0 - a.cos()),
                alpha: a,
                v: v_r,
                dv: 0.0,
                w: w_r,
            }
        }
    }

    #[test]
    fn the_same_motion_in_cm_and_in_mm_with_kappa_scaled() {
        // Lengths x10 (cm -> mm): k1, phi, L, wheel limit x10, kappa x100, phi_2 unchanged.
        let cm = ctrl();
        let mm = SlidingModeController {
            k1: cm.k1 * 10.0,
            phi: cm.phi * 10.0,
            kappa: cm.kappa * 100.0,
            wheel_base: cm.wheel_base * 10.0,
            max_wheel_speed: cm.max_wheel_speed * 10.0,
            ..cm
        };
        let p0 = Pose {
            x: 0.0,
            y: -0.8,
            alpha: -30f64.to_radians(),
        };
        let p0_mm = Pose {
            x: 0.0,
            y: -8.0,
            ..p0
        };
        let a = track(&cm, p0, scaled_circle(1.0), 10.0);
        let b = track(&mm, p0_mm, scaled_circle(10.0), 10.0);
        for (a, b) in a.iter().zip(&b) {
            assert!(
                (a.error.y * 10.0 - b.error.y).abs() < 1e-6,
                "{a:?} vs {b:?}"
            );
            assert!((a.error.alpha - b.error.alpha).abs() < 1e-9);
            assert!((a.v_right * 10.0 - b.v_right).abs() < 1e-6);
        }
        // Without kappa the mm loop is a different (here: chattering) controller.
        let literal = SlidingModeController { kappa: 1.0, ..mm };
        let c = track(&literal, p0_mm, scaled_circle(10.0), 10.0);
        let flips = |o: &[ControlOutput]| {
            o.windows(2)
                .filter(|w| w[0].v_right.signum() != w[1].v_right.signum())
                .count()
        };
        // The first turn towards the circle reverses a wheel briefly, the same in both units.
        assert_eq!(flips(&a), flips(&b));
        assert!(flips(&b) <= 4, "{} sign flips", flips(&b));
        assert!(flips(&c) > 100, "{} sign flips", flips(&c));
    }

    #[test]
    fn converges_on_a_circle_from_an_offset() {
        // v_r = 4, radius 10.
        let circle = scaled_circle(1.0);
        let p0 = Pose {
            x: 0.0,
            y: -0.8,
            alpha: -30f64.to_radians(),
        };
        let out = track(&ctrl(), p0, circle, 10.0);
        let last = norm(&out.last().unwrap().error);
        assert!(last < 1e-3, "final error {last}");
    }

    #[test]
    fn lyapunov_function_does_not_increase_on_the_sliding_surface() {
        // Start on s = 0: x_e = 0 and alpha_e = -atan(v_r y_e), with y_e = 0.5.
        let v_r = 1.0;
        let y_e: f64 = 0.5;
        let alpha_e = -(v_r * y_e).atan();
        let reference = |t: f64| ReferenceState {
            x: v_r * t,
            y: 0.0,
            alpha: 0.0,
            v: v_r,
            dv: 0.0,
            w: 0.0,
        };
        // Reference at the origin with alpha_r = 0. The robot's heading is a = -alpha_e, and
        // it sits where the reference is at (0, y_e) in its frame: p = -R(a) (0, y_e).
        let a = -alpha_e;
        let p0 = Pose {
            x: a.sin() * y_e,
            y: -a.cos() * y_e,
            alpha: a,
        };
        let e0 = TrackingError::new(p0, &reference(0.0));
        assert!(e0.x.abs() < 1e-12 && (e0.y - y_e).abs() < 1e-12);
        let out = track(&ctrl(), p0, reference, 6.0);
        let mut prev = f64::INFINITY;
        for o in &out {
            let v = 0.5 * o.error.y * o.error.y;
            assert!(v <= prev + 1e-9, "V grew from {prev} to {v}");
            prev = v;
        }
        assert!(prev < 1e-4);
    }

    #[test]
    fn stops_at_the_end_of_a_turn_then_drive_reference() {
        let r = Reference::new((0.0, 0.0), 0.0, (0.0, 4.0), 5.0, 10.0, 4.0);
        let out = track(&ctrl(), Pose::default(), |t| r.at(t), r.duration() + 1.0);
        let e = out.last().unwrap().error;
        assert!((e.x * e.x + e.y * e.y).sqrt() < 0.05, "{e:?}");
    }

    #[test]
    fn wheel_saturation_keeps_the_turn_ratio() {
        let (vr, vl) = saturate_wheels(30.0, 4.0, 5.3, 20.0);
        assert!((vr.abs().max(vl.abs()) - 20.0).abs() < 1e-12);
        let (ur, ul) = (30.0 + 5.3 * 2.0, 30.0 - 5.3 * 2.0);
        assert!((vr / vl - ur / ul).abs() < 1e-12);
    }
}
