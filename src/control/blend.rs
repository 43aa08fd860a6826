//! The reference of continuous motion (`[controller] motion = "continuous"`, beyond the paper):
//! the robot drives through the local objectives instead of stopping at each (eq. 15).
//!
//! The planned points u_R(m) = u_lo(m-1), u_lo(m), u_lo(m+1), ... form a polyline. At each
//! inner point the reference leaves the straight segment a tangent length b before the corner
//! and follows a circular arc tangent to both segments, radius rho = b / tan(|theta|/2) for a
//! turn theta, back onto the next segment b after it ([`Corner`]). Displacement m's reference
//! runs from the midpoint of the arc at u_R(m) (or from rest at u_R(m), with a turn on the
//! spot as in stop mode) to the midpoint of the arc at u_lo(m) (or to rest at u_lo(m)):
//! heading and position are continuous, the curvature is bounded by 1/rho, and the speed
//! profile ([`BlendedReference`]) accelerates at most `accel`, keeps every piece's speed cap
//! (curvature: the outer wheel stays within the cruise's share of the wheel limit; clearance:
//! slower near sensed surfaces) and brakes for what comes.

use super::{ReferenceLimits, ReferenceState};
use crate::geom::wrap_pi;

/// The turn at a planned point: the arc that joins the segment coming in with the one going
/// out.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Corner {
    /// The planned point, u_lo(m).
    pub point: (f64, f64),
    /// Direction of the segment coming in, radians.
    pub heading_in: f64,
    /// The turn from it to the segment going out, radians, in (-pi, pi) (positive: left).
    pub turn: f64,
    /// b: the arc starts this far before the point and ends this far after it.
    pub tangent: f64,
    /// Speed along the arc, units/s.
    pub speed: f64,
}

impl Corner {
    /// rho, the arc's radius (infinite for a straight corner).
    pub fn radius(&self) -> f64 {
        let half = 0.5 * self.turn.abs();
        if half < 1e-9 {
            f64::INFINITY
        } else {
            self.tangent / half.tan()
        }
    }

    /// The arc's start (on the segment coming in) and its end (on the one going out).
    pub fn ends(&self) -> ((f64, f64), (f64, f64)) {
        let (p, b) = (self.point, self.tangent);
        let h_out = self.heading_in + self.turn;
        (
            (
                p.0 - b * self.heading_in.cos(),
                p.1 - b * self.heading_in.sin(),
            ),
            (p.0 + b * h_out.cos(), p.1 + b * h_out.sin()),
        )
    }

    /// The point and heading at `fraction` (0 to 1) of the arc.
    pub fn at(&self, fraction: f64) -> ((f64, f64), f64) {
        let (start, end) = self.ends();
        let heading = self.heading_in + self.turn * fraction;
        let rho = self.radius();
        if !rho.is_finite() {
            let f = fraction;
            return (
                (
                    start.0 + (end.0 - start.0) * f,
                    start.1 + (end.1 - start.1) * f,
                ),
                heading,
            );
        }
        let side = self.turn.signum();
        // The centre lies rho to the turning side of the arc's start.
        let normal = self.heading_in + side * std::f64::consts::FRAC_PI_2;
        let centre = (start.0 + rho * normal.cos(), start.1 + rho * normal.sin());
        let radial = heading - side * std::f64::consts::FRAC_PI_2;
        (
            (centre.0 + rho * radial.cos(), centre.1 + rho * radial.sin()),
            heading,
        )
    }

    /// The arc's length.
    pub fn length(&self) -> f64 {
        let rho = self.radius();
        if rho.is_finite() {
            rho * self.turn.abs()
        } else {
            2.0 * self.tangent
        }
    }

    /// `n + 1` points evenly along the arc, its ends included.
    pub fn samples(&self, n: usize) -> Vec<(f64, f64)> {
        (0..=n).map(|i| self.at(i as f64 / n as f64).0).collect()
    }
}

/// The speed limits of continuous motion for a robot with wheel base `wheel_base`.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct ContinuousLimits {
    /// Top speed along a straight segment with room on both sides, units/s: 80 % of the wheel
    /// limit, the rest kept for the controller's corrections.
    pub cruise: f64,
    /// Acceleration and braking, units/s^2 (2 cruise per second, as in stop mode).
    pub accel: f64,
    /// L, the wheel base: on an arc of radius rho the outer wheel runs at v (1 + L/(2 rho)).
    pub wheel_base: f64,
    /// R, the body's radius: the clearance cap's unit ([`Self::near_surfaces`]).
    pub radius: f64,
    /// The stop mode's limits, for a start from rest (the turn on the spot) and a stop.
    pub stop: ReferenceLimits,
}

impl ContinuousLimits {
    /// The fastest speed on an arc of radius `rho` that keeps the outer wheel within the
    /// cruise speed.
    pub fn on_arc(&self, rho: f64) -> f64 {
        if rho.is_finite() {
            self.cruise / (1.0 + 0.5 * self.wheel_base / rho)
        } else {
            self.cruise
        }
    }

    /// The speed cap where the body keeps `clearance` (beyond its radius R) to the nearest
    /// sensed surface: a quarter of the cruise at no clearance, the full cruise from one
    /// radius on (the tracking error grows with speed; the margin must hold it).
    pub fn near_surfaces(&self, clearance: f64) -> f64 {
        let share = (0.25 + 0.75 * (clearance / self.radius)).clamp(0.25, 1.0);
        self.cruise * share
    }
}

/// One piece of a blended path.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Piece {
    /// A straight piece from `from`, heading `heading`, `length` long.
    Line {
        from: (f64, f64),
        heading: f64,
        length: f64,
    },
    /// Part of a corner's arc, from `from` to `to` (fractions of it).
    Arc { corner: Corner, from: f64, to: f64 },
}

impl Piece {
    fn length(&self) -> f64 {
        match *self {
            Piece::Line { length, .. } => length,
            Piece::Arc { corner, from, to } => corner.length() * (to - from),
        }
    }

    /// Point, heading and curvature (signed, 1/units) at arc length `s` into the piece.
    fn at(&self, s: f64) -> ((f64, f64), f64, f64) {
        match *self {
            Piece::Line {
                from,
                heading,
                length,
            } => {
                let s = s.clamp(0.0, length);
                (
                    (from.0 + s * heading.cos(), from.1 + s * heading.sin()),
                    heading,
                    0.0,
                )
            }
            Piece::Arc { corner, from, to } => {
                let len = corner.length();
                let f = if len > 0.0 {
                    (from + s / len).clamp(from, to)
                } else {
                    to
                };
                let (p, h) = corner.at(f);
                let rho = corner.radius();
                let kappa = if rho.is_finite() {
                    corner.turn.signum() / rho
                } else {
                    0.0
                };
                (p, h, kappa)
            }
        }
    }
}

/// Displacement m's reference in continuous motion, sampled at the control step: index i is
/// the reference at tau = i dt.
#[derive(Debug, Clone, PartialEq)]
pub struct BlendedReference {
    states: Vec<ReferenceState>,
    dt: f64,
    /// Where it ends: u_lo(m) when it stops there, else the midpoint of the arc at u_lo(m).
    end: (f64, f64),
    /// Whether it ends at rest.
    stops: bool,
    /// How far past its end the next reference's first sample lies (the path goes on at the
    /// speed it ends with).
    carry: f64,
}

/// How displacement m's reference begins.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Entry {
    /// At rest at this pose (x, y, alpha): a turn on the spot first, then the segment.
    Rest((f64, f64), f64),
    /// Moving, in the middle of the arc at u_R(m), `carry` past it.
    Through(Corner, f64),
}

impl BlendedReference {
    /// The reference from `entry` to `target` (u_lo(m)), through `exit` (the corner at
    /// u_lo(m), None: stop there), with the straight part no faster than `line_speed`.
    pub fn new(
        entry: Entry,
        target: (f64, f64),
        exit: Option<Corner>,
        line_speed: f64,
        limits: &ContinuousLimits,
        dt: f64,
    ) -> Self {
        let mut states = Vec::new();
        let mut pieces: Vec<(Piece, f64)> = Vec::new();
        let (line_from, v0, s0) = match entry {
            Entry::Rest(from, alpha) => {
                // The turn on the spot towards the target, as in stop mode.
                let turn = limits.stop.reference(from, alpha, target);
                let steps = (turn.turn_time() / dt).ceil() as usize;
                for i in 0..steps {
                    states.push(turn.at(i as f64 * dt));
                }
                (from, 0.0, 0.0)
            }
            Entry::Through(corner, carry) => {
                pieces.push((
                    Piece::Arc {
                        corner,
                        from: 0.5,
                        to: 1.0,
                    },
                    corner.speed,
                ));
                (corner.ends().1, corner.speed, carry)
            }
        };
        let line_to = exit.map_or(target, |c| c.ends().0);
        let (dx, dy) = (line_to.0 - line_from.0, line_to.1 - line_from.1);
        let length = (dx * dx + dy * dy).sqrt();
        let heading = match (&entry, exit) {
            _ if length > 1e-9 => dy.atan2(dx),
            (_, Some(c)) => c.heading_in,
            (Entry::Through(c, _), None) => c.heading_in + c.turn,
            (Entry::Rest(_, alpha), None) => *alpha,
        };
        pieces.push((
            Piece::Line {
                from: line_from,
                heading,
                length,
            },
            line_speed,
        ));
        let v1 = match exit {
            Some(c) => {
                pieces.push((
                    Piece::Arc {
                        corner: c,
                        from: 0.0,
                        to: 0.5,
                    },
                    c.speed,
                ));
                c.speed
            }
            None => 0.0,
        };
        let starts: Vec<f64> = pieces
            .iter()
            .scan(0.0, |s, (p, _)| {
                let at = *s;
                *s += p.length();
                Some(at)
            })
            .collect();
        let total: f64 = pieces.iter().map(|(p, _)| p.length()).sum();
        let a = limits.accel;
        // The speed allowed at s: every piece's cap where it applies, braking for the caps
        // ahead and for the end speed.
        let allowed = |s: f64| {
            let mut v = (v1 * v1 + 2.0 * a * (total - s).max(0.0)).sqrt();
            for ((p, cap), &at) in pieces.iter().zip(&starts) {
                if at + p.length() > s {
                    v = v.min((cap * cap + 2.0 * a * (at - s).max(0.0)).sqrt());
                }
            }
            v
        };
        let state_at = |s: f64, v: f64, dv: f64| {
            let i = starts.partition_point(|&at| at <= s).saturating_sub(1);
            let (piece, _) = pieces[i];
            let ((x, y), alpha, kappa) = piece.at(s - starts[i]);
            ReferenceState {
                x,
                y,
                alpha,
                v,
                dv,
                w: v * kappa,
            }
        };
        // Semi-implicit steps of the speed profile: v grows by at most a dt, never beyond
        // what is allowed; s moves by v dt.
        let (mut s, mut v) = (s0.min(total), v0);
        // Headings are continued from the turn on the spot (no wrap between them).
        let unwrap = |st: ReferenceState, prev: Option<&ReferenceState>| match prev {
            Some(p) => ReferenceState {
                alpha: p.alpha + wrap_pi(st.alpha - p.alpha),
                ..st
            },
            None => st,
        };
        let stops = exit.is_none();
        let carry;
        loop {
            // What is allowed one step on: braking starts in time.
            let next_v = (v + a * dt).min(allowed(s + v * dt)).max(0.0);
            let dv = (next_v - v) / dt;
            let st = unwrap(state_at(s, v, dv), states.last());
            states.push(st);
            // Coming to rest: the last sample is the target itself, at rest.
            let step = 0.5 * (v + next_v) * dt;
            if s + step >= total || (stops && next_v <= 1e-9 && s > 0.0) {
                carry = s + step - total;
                break;
            }
            // A start from rest with no way to go (length 0) ends at once.
            if step <= 0.0 && total - s <= 1e-12 {
                carry = 0.0;
                break;
            }
            s += step;
            v = next_v;
        }
        let end = if stops {
            let last = unwrap(state_at(total, 0.0, 0.0), states.last());
            states.push(last);
            (last.x, last.y)
        } else {
            let st = state_at(total, v1, 0.0);
            (st.x, st.y)
        };
        Self {
            states,
            dt,
            end,
            stops,
            carry: carry.max(0.0),
        }
    }

    /// Time of the last sample, s.
    pub fn duration(&self) -> f64 {
        (self.states.len().saturating_sub(1)) as f64 * self.dt
    }

    /// The reference at `tau` (the nearest sample; the last one after the end).
    pub fn at(&self, tau: f64) -> ReferenceState {
        let i = ((tau / self.dt).round().max(0.0) as usize).min(self.states.len() - 1);
        self.states[i]
    }

    /// Where it ends (see [`Self::stops`]).
    pub fn target(&self) -> (f64, f64) {
        self.end
    }

    /// Whether it ends at rest (at u_lo(m)); otherwise it ends moving, in the middle of the
    /// arc at u_lo(m), and the next displacement's reference goes on from there.
    pub fn stops(&self) -> bool {
        self.stops
    }

    /// How far past the end the next reference's first sample lies, units.
    pub fn carry(&self) -> f64 {
        self.carry
    }

    /// Every sample, in order.
    pub fn states(&self) -> &[ReferenceState] {
        &self.states
    }
}

/// The corner at `point` from heading `heading_in` to `heading_out` with the longest tangent
/// length up to `max_tangent` that `clear` accepts (given the arc's samples), at the speed
/// the arc's radius, `speed_cap` and `clear`'s clearance allow; None when the turn is sharper
/// than [`MAX_TURN`] or no tangent length from the largest down to a hundredth of it is
/// accepted (then the robot stops at the point, as in stop mode).
///
/// `clear` returns the arc's clearance beyond the body (None: it leaves the region seen free).
pub fn corner(
    point: (f64, f64),
    heading_in: f64,
    heading_out: f64,
    max_tangent: f64,
    speed_cap: f64,
    limits: &ContinuousLimits,
    clear: &dyn Fn(&Corner) -> Option<f64>,
) -> Option<Corner> {
    let turn = wrap_pi(heading_out - heading_in);
    if turn.abs() > MAX_TURN || max_tangent <= 0.0 {
        return None;
    }
    let mut tangent = max_tangent;
    while tangent >= 0.01 * max_tangent {
        let mut c = Corner {
            point,
            heading_in,
            turn,
            tangent,
            speed: 0.0,
        };
        if let Some(clearance) = clear(&c) {
            c.speed = limits
                .on_arc(c.radius())
                .min(limits.near_surfaces(clearance))
                .min(speed_cap);
            return (c.speed > 0.0).then_some(c);
        }
        tangent *= 0.7;
    }
    None
}

/// The sharpest turn driven through, radians (120 degrees): sharper ones stop and turn on the
/// spot (an arc through them would be slow and wide).
pub const MAX_TURN: f64 = 2.0 * std::f64::consts::FRAC_PI_3;

#[cfg(test)]
mod tests {
    use super::*;

    fn limits() -> ContinuousLimits {
        ContinuousLimits {
            cruise: 1.6,
            accel: 3.2,
            wheel_base: 0.37,
            radius: 0.3,
            stop: ReferenceLimits {
                cruise: 0.5,
                accel: 1.0,
                turn_rate: 8.6,
            },
        }
    }

    fn right_angle(tangent: f64) -> Corner {
        Corner {
            point: (1.0, 0.0),
            heading_in: 0.0,
            turn: std::f64::consts::FRAC_PI_2,
            tangent,
            speed: 0.5,
        }
    }

    #[test]
    fn a_corner_arc_is_tangent_to_both_segments() {
        let c = right_angle(0.3);
        assert!((c.radius() - 0.3).abs() < 1e-12, "b / tan(45 deg)");
        let ((x0, y0), h0) = c.at(0.0);
        let ((x1, y1), h1) = c.at(1.0);
        assert!((x0 - 0.7).abs() < 1e-12 && y0.abs() < 1e-12 && h0 == 0.0);
        assert!((x1 - 1.0).abs() < 1e-12 && (y1 - 0.3).abs() < 1e-12);
        assert!((h1 - std::f64::consts::FRAC_PI_2).abs() < 1e-12);
        // The midpoint lies on the bisector, b tan(theta/4) from the corner.
        let ((xm, ym), _) = c.at(0.5);
        let d = ((xm - 1.0).powi(2) + ym.powi(2)).sqrt();
        assert!((d - 0.3 * (std::f64::consts::PI / 8.0).tan()).abs() < 1e-12);
        assert!((c.length() - 0.3 * std::f64::consts::FRAC_PI_2).abs() < 1e-12);
    }

    /// Drives `entry -> target (exit)` and checks continuity, speed and curvature limits.
    fn check(r: &BlendedReference, lim: &ContinuousLimits, dt: f64) {
        let s = r.states();
        // The last sample of a stop is the target at rest, one step after a crawl.
        let n = if r.stops() { s.len() - 1 } else { s.len() };
        for w in s[..n].windows(2) {
            let step = ((w[1].x - w[0].x).powi(2) + (w[1].y - w[0].y).powi(2)).sqrt();
            assert!(step <= lim.cruise * dt * 1.0001 + 1e-12, "step {step}");
            // Braking follows sqrt(v1^2 + 2 a s) sampled at dt: within 5 % of a.
            assert!(
                (w[1].v - w[0].v).abs() <= 1.05 * lim.accel * dt,
                "{:?} {:?}",
                w[0],
                w[1]
            );
            assert!((w[1].alpha - w[0].alpha).abs() < 0.2, "heading jumps");
        }
        for st in s {
            // The outer wheel within the cruise speed.
            assert!(st.v + 0.5 * lim.wheel_base * st.w.abs() <= lim.cruise + 1e-6 || st.v == 0.0);
        }
    }

    #[test]
    fn a_displacement_from_rest_through_a_corner_keeps_its_limits_and_ends_moving() {
        let lim = limits();
        let c = Corner {
            speed: lim.on_arc(0.3),
            ..right_angle(0.3)
        };
        let r = BlendedReference::new(
            Entry::Rest((0.0, 0.0), 0.0),
            (1.0, 0.0),
            Some(c),
            lim.cruise,
            &lim,
            0.01,
        );
        check(&r, &lim, 0.01);
        assert!(!r.stops());
        let last = r.states().last().unwrap();
        assert!((last.v - c.speed).abs() < 1e-9, "ends at the corner speed");
        let ((xm, ym), _) = c.at(0.5);
        assert!(((last.x - xm).powi(2) + (last.y - ym).powi(2)).sqrt() <= c.speed * 0.01 + 1e-9);
        // The next one goes on from the arc's middle, `carry` into it, and stops at (1, 1).
        let next = BlendedReference::new(
            Entry::Through(c, r.carry()),
            (1.0, 1.0),
            None,
            lim.cruise,
            &lim,
            0.01,
        );
        check(&next, &lim, 0.01);
        let first = next.states()[0];
        let gap = ((first.x - last.x).powi(2) + (first.y - last.y).powi(2)).sqrt();
        assert!(
            (gap - c.speed * 0.01).abs() < 0.2 * c.speed * 0.01,
            "one step on: {gap}"
        );
        let end = next.states().last().unwrap();
        assert!(next.stops() && end.v == 0.0);
        assert!((end.x - 1.0).abs() < 1e-9 && (end.y - 1.0).abs() < 1e-9);
    }

    #[test]
    fn a_slower_line_is_braked_for_and_a_clearance_cap_applies() {
        let lim = limits();
        let r = BlendedReference::new(
            Entry::Rest((0.0, 0.0), 0.0),
            (3.0, 0.0),
            None,
            0.6,
            &lim,
            0.01,
        );
        check(&r, &lim, 0.01);
        assert!(r.states().iter().all(|s| s.v <= 0.6 + 1e-9));
        assert!(r.states().iter().any(|s| s.v > 0.59));
        assert_eq!(lim.near_surfaces(0.0), 0.4);
        assert_eq!(lim.near_surfaces(0.3), 1.6);
    }

    #[test]
    fn a_corner_shrinks_until_it_is_clear_and_sharp_turns_stop() {
        let lim = limits();
        // Accepted only when the arc stays within 0.05 of the corner point.
        let clear = |c: &Corner| {
            let near = c
                .samples(8)
                .iter()
                .all(|p| ((p.0 - 1.0).powi(2) + p.1.powi(2)).sqrt() <= 0.2);
            near.then_some(0.1)
        };
        let c = corner((1.0, 0.0), 0.0, 1.0, 0.5, 9.0, &lim, &clear).unwrap();
        assert!(c.tangent < 0.2 && c.tangent > 0.05, "{}", c.tangent);
        assert!(c.speed <= lim.on_arc(c.radius()) && c.speed <= lim.near_surfaces(0.1));
        assert_eq!(
            corner((1.0, 0.0), 0.0, 2.5, 0.5, 9.0, &lim, &clear),
            None,
            "143 degrees: stop and turn"
        );
        assert_eq!(
            corner((1.0, 0.0), 0.0, 1.0, 0.5, 9.0, &lim, &|_| None),
            None
        );
    }
}
