//! Tracking: Khepera II kinematics (eq. 1), the reference motion between two planned points,
//! and the sliding mode controller (eq. 16-23).

pub mod blend;
mod reference;
mod smc;

pub use reference::{Reference, ReferenceLimits, ReferenceState};
pub use smc::{ControlOutput, SlidingModeController, TrackingError, saturate_wheels};

/// Robot pose p = (x, y, alpha): world frame, alpha in radians from +x.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Pose {
    /// x.
    pub x: f64,
    /// y.
    pub y: f64,
    /// alpha, heading.
    pub alpha: f64,
}

/// The pose after holding speeds (v, w) for `t` seconds from `from`: an exact arc, in the
/// chord form v t sinc(w t / 2) along alpha + w t / 2, which stays exact as w goes to 0 (the
/// radius form v / w loses every digit for a tiny w).
pub fn arc(from: Pose, v: f64, w: f64, t: f64) -> Pose {
    let half = 0.5 * w * t;
    let sinc = if half.abs() < 1e-6 {
        1.0 - half * half / 6.0
    } else {
        half.sin() / half
    };
    let chord = v * t * sinc;
    let along = from.alpha + half;
    Pose {
        x: from.x + chord * along.cos(),
        y: from.y + chord * along.sin(),
        alpha: from.alpha + w * t,
    }
}

/// Eq. 1: the time derivative of the pose for wheel speeds (V_R, V_L) and wheel base L.
pub fn kinematics(p: Pose, v_right: f64, v_left: f64, wheel_base: f64) -> Pose {
    let v = 0.5 * (v_right + v_left);
    Pose {
        x: v * p.alpha.cos(),
        y: v * p.alpha.sin(),
        alpha: (v_right - v_left) / wheel_base,
    }
}

/// One RK4 step of eq. 1 over `dt` with constant wheel speeds.
pub fn rk4_step(p: Pose, v_right: f64, v_left: f64, wheel_base: f64, dt: f64) -> Pose {
    let f = |q: Pose| kinematics(q, v_right, v_left, wheel_base);
    let add = |a: Pose, b: Pose, s: f64| Pose {
        x: a.x + b.x * s,
        y: a.y + b.y * s,
        alpha: a.alpha + b.alpha * s,
    };
    let k1 = f(p);
    let k2 = f(add(p, k1, dt / 2.0));
    let k3 = f(add(p, k2, dt / 2.0));
    let k4 = f(add(p, k3, dt));
    Pose {
        x: p.x + dt / 6.0 * (k1.x + 2.0 * k2.x + 2.0 * k3.x + k4.x),
        y: p.y + dt / 6.0 * (k1.y + 2.0 * k2.y + 2.0 * k3.y + k4.y),
        alpha: p.alpha + dt / 6.0 * (k1.alpha + 2.0 * k2.alpha + 2.0 * k3.alpha + k4.alpha),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rk4_drives_an_exact_circle() {
        // V_R != V_L: a circle of radius R = L/2 (V_R + V_L)/(V_R - V_L) = 0.5*1*3/1 = 1.5.
        let mut p = Pose::default();
        let period = std::f64::consts::TAU / 1.0; // w = (2 - 1)/1
        let steps = 1000;
        for _ in 0..steps {
            p = rk4_step(p, 2.0, 1.0, 1.0, period / steps as f64);
        }
        assert!(p.x.abs() < 1e-9 && p.y.abs() < 1e-9, "{p:?}");
        assert!((p.alpha - std::f64::consts::TAU).abs() < 1e-9);
    }
}
