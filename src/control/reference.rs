//! The reference motion p_r(t) from u_R(m) to u_lo(m).
//!
//! The robot stops at every local objective (eq. 15), so each displacement's reference starts
//! and ends at rest: first a turn on the spot towards u_lo(m) (alpha_r eases from the current
//! heading to the segment's direction, w_r = alpha_r'), then the straight segment followed with
//! a trapezoidal speed profile (v_r ramps up to the cruise speed and back down to 0). Position,
//! heading and their rates are continuous, and the swept path is the segment the planner
//! checked for safety.

use crate::geom::wrap_pi;

/// Reference state at one instant.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ReferenceState {
    /// x_r.
    pub x: f64,
    /// y_r.
    pub y: f64,
    /// alpha_r.
    pub alpha: f64,
    /// v_r, reference linear speed.
    pub v: f64,
    /// v_r', its derivative.
    pub dv: f64,
    /// w_r, reference angular speed.
    pub w: f64,
}

/// The limits every displacement's reference is built with: what the simulation drives and
/// what the planner predicts a candidate's motion by (one source for both).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct ReferenceLimits {
    /// Cruise speed along the segment, units/s.
    pub cruise: f64,
    /// Acceleration of the speed ramps, units/s^2.
    pub accel: f64,
    /// Peak turn rate on the spot, rad/s.
    pub turn_rate: f64,
}

impl ReferenceLimits {
    /// The reference from `from` (heading `alpha0`) to `to` under these limits.
    pub fn reference(&self, from: (f64, f64), alpha0: f64, to: (f64, f64)) -> Reference {
        Reference::new(from, alpha0, to, self.cruise, self.accel, self.turn_rate)
    }

    /// How long the reference [`Self::reference`] would build takes: its turn on the spot
    /// and its whole duration, s, without the rest of it (what a bound on a motion needs).
    pub fn timing(&self, from: (f64, f64), alpha0: f64, to: (f64, f64)) -> (f64, f64) {
        let (dx, dy) = (to.0 - from.0, to.1 - from.1);
        let length = (dx * dx + dy * dy).sqrt();
        let turn = wrap_pi(direction(dx, dy, length, alpha0) - alpha0);
        let turn_time = turn_time(turn, self.turn_rate);
        let (_, ramp_time, cruise_time) = speed_profile(length, self.cruise, self.accel);
        (turn_time, duration(turn_time, ramp_time, cruise_time))
    }
}

/// The whole reference's duration: the turn, both ramps and the time at the peak speed.
fn duration(turn_time: f64, ramp_time: f64, cruise_time: f64) -> f64 {
    turn_time + 2.0 * ramp_time + cruise_time
}

/// The way's direction, or `alpha0` where it has no length.
fn direction(dx: f64, dy: f64, length: f64, alpha0: f64) -> f64 {
    if length > 1e-9 { dy.atan2(dx) } else { alpha0 }
}

/// How long a smoothstep turn by `turn` takes at a peak rate (1.5 turn / T) of `w_max`.
fn turn_time(turn: f64, w_max: f64) -> f64 {
    1.5 * turn.abs() / w_max
}

/// The speed profile along a straight part of `length`: its peak speed, the ramp time and the
/// time at the peak (a triangle, never reaching `v_max`, on a short one).
fn speed_profile(length: f64, v_max: f64, accel: f64) -> (f64, f64, f64) {
    let ramp_full = v_max / accel;
    if accel * ramp_full * ramp_full >= length {
        let t = (length / accel).sqrt();
        (accel * t, t, 0.0)
    } else {
        (
            v_max,
            ramp_full,
            (length - accel * ramp_full * ramp_full) / v_max,
        )
    }
}

/// Turn-then-drive reference between two points.
#[derive(Debug, Clone, PartialEq)]
pub struct Reference {
    from: (f64, f64),
    to: (f64, f64),
    alpha0: f64,
    turn: f64,
    turn_time: f64,
    length: f64,
    direction: f64,
    /// (cos, sin) of `direction`, once (the planner samples a reference many times).
    unit: (f64, f64),
    cruise: f64,
    accel: f64,
    ramp_time: f64,
    cruise_time: f64,
}

impl Reference {
    /// Reference from `from` (heading `alpha0`) to `to`, cruising at `v_max` with acceleration
    /// `accel` and turning at up to `w_max` rad/s.
    pub fn new(
        from: (f64, f64),
        alpha0: f64,
        to: (f64, f64),
        v_max: f64,
        accel: f64,
        w_max: f64,
    ) -> Self {
        let dx = to.0 - from.0;
        let dy = to.1 - from.1;
        let length = (dx * dx + dy * dy).sqrt();
        let direction = direction(dx, dy, length, alpha0);
        let turn = wrap_pi(direction - alpha0);
        // Smoothstep turn: peak rate 1.5 * turn / T  <= w_max.
        let turn_time = turn_time(turn, w_max);
        let (cruise, ramp_time, cruise_time) = speed_profile(length, v_max, accel);
        Self {
            from,
            to,
            alpha0,
            turn,
            turn_time,
            length,
            direction,
            unit: (direction.cos(), direction.sin()),
            cruise,
            accel,
            ramp_time,
            cruise_time,
        }
    }

    /// Time at which the reference comes to rest at the target.
    pub fn duration(&self) -> f64 {
        duration(self.turn_time, self.ramp_time, self.cruise_time)
    }

    /// How long the turn on the spot takes, s.
    pub fn turn_time(&self) -> f64 {
        self.turn_time
    }

    /// The fastest it drives on the straight part (v_max, or less on a short one whose
    /// speed profile is a triangle).
    pub fn peak_speed(&self) -> f64 {
        self.cruise
    }

    /// Length of the straight part.
    pub fn length(&self) -> f64 {
        self.length
    }

    /// The target point.
    pub fn target(&self) -> (f64, f64) {
        self.to
    }

    /// p_r(t) and its rates, t from the start of this reference (clamped to [0, duration]).
    pub fn at(&self, t: f64) -> ReferenceState {
        let t = t.max(0.0);
        if t < self.turn_time {
            let tau = t / self.turn_time;
            let s = tau * tau * (3.0 - 2.0 * tau);
            let ds = 6.0 * tau * (1.0 - tau) / self.turn_time;
            return ReferenceState {
                x: self.from.0,
                y: self.from.1,
                alpha: self.alpha0 + self.turn * s,
                v: 0.0,
                dv: 0.0,
                w: self.turn * ds,
            };
        }
        let t = t - self.turn_time;
        let (s, v, dv) = if t < self.ramp_time {
            (0.5 * self.accel * t * t, self.accel * t, self.accel)
        } else if t < self.ramp_time + self.cruise_time {
            let tc = t - self.ramp_time;
            (
                0.5 * self.accel * self.ramp_time * self.ramp_time + self.cruise * tc,
                self.cruise,
                0.0,
            )
        } else {
            let td = (t - self.ramp_time - self.cruise_time).min(self.ramp_time);
            let s0 =
                0.5 * self.accel * self.ramp_time * self.ramp_time + self.cruise * self.cruise_time;
            let v = (self.cruise - self.accel * td).max(0.0);
            let dv = if td < self.ramp_time {
                -self.accel
            } else {
                0.0
            };
            (s0 + self.cruise * td - 0.5 * self.accel * td * td, v, dv)
        };
        let s = s.min(self.length);
        let (c, sn) = self.unit;
        ReferenceState {
            x: self.from.0 + c * s,
            y: self.from.1 + sn * s,
            alpha: self.alpha0 + self.turn,
            v,
            dv,
            w: 0.0,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ends_at_target_at_rest_and_is_continuous() {
        let r = Reference::new((0.0, 0.0), 0.0, (3.0, 4.0), 2.0, 4.0, 3.0);
        let end = r.at(r.duration());
        assert!((end.x - 3.0).abs() < 1e-9 && (end.y - 4.0).abs() < 1e-9);
        assert!(end.v.abs() < 1e-9);
        assert!((end.alpha - (4.0f64).atan2(3.0)).abs() < 1e-9);
        let mut prev = r.at(0.0);
        let dt = 1e-3;
        let mut t = dt;
        while t < r.duration() {
            let s = r.at(t);
            assert!(((s.x - prev.x).powi(2) + (s.y - prev.y).powi(2)).sqrt() <= 2.0 * dt + 1e-9);
            assert!((s.alpha - prev.alpha).abs() <= 3.0 * dt + 1e-9);
            assert!(s.v <= 2.0 + 1e-9);
            prev = s;
            t += dt;
        }
    }

    #[test]
    fn short_segments_use_a_triangle_profile() {
        let r = Reference::new((0.0, 0.0), 0.0, (0.1, 0.0), 2.0, 4.0, 3.0);
        let peak = r.at(r.duration() / 2.0);
        assert!(peak.v < 2.0);
        assert!((r.at(r.duration()).x - 0.1).abs() < 1e-9);
    }

    #[test]
    fn the_timing_is_the_references_own() {
        let limits = ReferenceLimits {
            cruise: 2.0,
            accel: 4.0,
            turn_rate: 3.0,
        };
        let mut rng = crate::rng::Rng::new(7, 1);
        for _ in 0..500 {
            let mut f = || 10.0 * (rng.next_f32() as f64 - 0.5);
            let (from, alpha0) = ((f(), f()), f());
            // Long, short (a triangle profile) and no way at all.
            for to in [(f(), f()), (from.0 + 0.01 * f(), from.1), from] {
                let r = limits.reference(from, alpha0, to);
                assert_eq!(
                    limits.timing(from, alpha0, to),
                    (r.turn_time(), r.duration()),
                    "{from:?} {alpha0} {to:?}"
                );
            }
        }
    }
}
