//! Moving obstacles in the planner (beyond the paper, which plans against a static scan).
//!
//! What the robot knows of a moving obstacle is what it senses at the scan: its shape where it
//! is, and its velocity (two readings a control step apart). It predicts the obstacle straight
//! on at that velocity, and checks each candidate's whole motion against the prediction in
//! space and time: the turn on the spot, then the segment with its speed profile (the very
//! reference the controller will follow, [`ReferenceLimits`]), then a stay at u_lo as long as
//! the longest displacement, so that the next one can still leave (a point in a mover's lane
//! just before it passes is no place to stop). A candidate whose body (radius R plus the
//! safety margin) meets a predicted obstacle at the same time gets B = inf.
//!
//! Where the prediction breaks: an obstacle faster than the robot (it may come from anywhere
//! faster than the robot can leave), or one that turns or stops (its path is not straight
//! on). While driving, the simulation stops and replans when an obstacle closes in anyway.

use crate::control::ReferenceLimits;
use crate::world::Shape;
use glam::Vec2;
use serde::Serialize;

/// A moving obstacle as the robot senses it at the scan.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SensedMover {
    /// Its index in the world's moving obstacles.
    pub index: usize,
    /// Its outline where it is at the scan.
    #[serde(skip)]
    pub shape: Shape,
    /// Its velocity at the scan, units/s.
    #[serde(serialize_with = "vec2")]
    pub velocity: Vec2,
}

fn vec2<S: serde::Serializer>(v: &Vec2, s: S) -> Result<S::Ok, S::Error> {
    serde::Serialize::serialize(&[v.x, v.y], s)
}

/// How fast the prediction's doubt grows, as a fraction of the mover's speed: the planner keeps
/// `UNCERTAINTY |v| tau` more away from a mover predicted `tau` ahead, for one that turns
/// (a corner, a ping-pong end) before the robot's next scan sees it.
pub const UNCERTAINTY: f32 = 0.35;

impl SensedMover {
    /// Distance from `p` to the obstacle predicted `tau` seconds after the scan.
    pub fn distance_at(&self, p: Vec2, tau: f32) -> f32 {
        self.shape.distance_to_point(p - self.velocity * tau)
    }

    /// [`Self::distance_at`], less the prediction's doubt ([`UNCERTAINTY`]), which grows
    /// with `tau` up to `cap`.
    pub fn cautious_distance_at(&self, p: Vec2, tau: f32, cap: f32) -> f32 {
        self.distance_at(p, tau) - (UNCERTAINTY * self.velocity.length() * tau).min(cap)
    }

    /// Its predicted outline `tau` seconds after the scan.
    pub fn shape_at(&self, tau: f32) -> Shape {
        self.shape.translated(self.velocity * tau)
    }
}

/// The space-time check of one displacement: the movers that can matter, and how the robot
/// would move to a candidate.
#[derive(Debug, Clone)]
pub struct MoverCheck {
    movers: Vec<SensedMover>,
    origin: Vec2,
    heading: f64,
    limits: ReferenceLimits,
    radius: f32,
    /// The stay at u_lo that is checked too: as long as the longest displacement.
    tail: f32,
    /// The longest motion of a candidate in the r_d disk, plus the tail.
    horizon: f32,
}

impl MoverCheck {
    /// The check for a displacement from `origin` (heading `heading`, radians) whose
    /// candidates lie within `r_d`, for a robot of `radius`. Movers that cannot come within
    /// reach of the r_d disk within the horizon are left out (they cost nothing).
    pub fn new(
        movers: &[SensedMover],
        origin: Vec2,
        heading: f32,
        limits: ReferenceLimits,
        radius: f32,
        r_d: f32,
    ) -> Self {
        let longest = limits
            .reference(
                (origin.x as f64, origin.y as f64),
                heading as f64 + std::f64::consts::PI,
                (origin.x as f64 + r_d as f64, origin.y as f64),
            )
            .duration() as f32;
        let tail = longest;
        let horizon = longest + tail;
        let reach = r_d + radius;
        let movers = movers
            .iter()
            .filter(|m| {
                let travel = m.velocity.length() * horizon;
                m.shape.distance_to_point(origin) <= reach + travel + radius
            })
            .cloned()
            .collect();
        Self {
            movers,
            origin,
            heading: heading as f64,
            limits,
            radius,
            tail,
            horizon,
        }
    }

    /// Whether no mover can matter (the check is then free).
    pub fn is_empty(&self) -> bool {
        self.movers.is_empty()
    }

    /// How far ahead it looks, s: the longest candidate motion and the stay at its end.
    pub fn horizon(&self) -> f32 {
        self.horizon
    }

    /// The step between checked instants for movers of speed `u`: the robot (at most the
    /// cruise speed) and the mover close in by at most (v + u) dt between two instants, so a
    /// slack of (v + u) dt / 2 = R / 8 on the distance covers what lies between.
    fn step(&self, u: f32) -> (f32, f32) {
        let slack = self.radius / 8.0;
        let dt = 2.0 * slack / (self.limits.cruise as f32 + u).max(1e-6);
        (dt, slack)
    }

    /// The smallest predicted gap between the body and any mover over the motion to `p` and
    /// the stay there (negative: they would meet). Infinite when no mover matters.
    pub fn clearance(&self, p: Vec2) -> f32 {
        self.predict(p).0
    }

    /// How long the motion to `p` (and the stay there) keeps clear of every mover, s:
    /// infinite when it always does. What a robot with no safe choice flees by.
    pub fn time_to_contact(&self, p: Vec2) -> f32 {
        self.predict(p).1
    }

    /// (smallest predicted gap, first time it is negative) over the motion to `p`.
    fn predict(&self, p: Vec2) -> (f32, f32) {
        if self.movers.is_empty() {
            return (f32::INFINITY, f32::INFINITY);
        }
        let reference = self.limits.reference(
            (self.origin.x as f64, self.origin.y as f64),
            self.heading,
            (p.x as f64, p.y as f64),
        );
        let moving = reference.duration() as f32;
        let total = moving + self.tail;
        let u = self
            .movers
            .iter()
            .map(|m| m.velocity.length())
            .fold(0.0, f32::max);
        let (dt, slack) = self.step(u);
        let steps = ((total / dt).ceil() as usize).clamp(2, 4096);
        let (mut best, mut contact) = (f32::INFINITY, f32::INFINITY);
        for i in 0..=steps {
            let tau = total * i as f32 / steps as f32;
            let q = if tau >= moving {
                p
            } else {
                let r = reference.at(tau as f64);
                Vec2::new(r.x as f32, r.y as f32)
            };
            for m in &self.movers {
                let gap = m.cautious_distance_at(q, tau, self.radius) - self.radius - slack;
                if gap < 0.0 && contact.is_infinite() {
                    contact = tau;
                }
                best = best.min(gap);
            }
        }
        (best, contact)
    }

    /// The smallest predicted gap if the robot stays where it is for as long as a candidate's
    /// end must stay clear (the stay the check of [`Self::clearance`] promised at arrival).
    pub fn standing_clearance(&self) -> f32 {
        let u = self
            .movers
            .iter()
            .map(|m| m.velocity.length())
            .fold(0.0, f32::max);
        let (dt, slack) = self.step(u);
        let steps = ((self.tail / dt).ceil() as usize).clamp(2, 4096);
        let mut best = f32::INFINITY;
        for i in 0..=steps {
            let tau = self.tail * i as f32 / steps as f32;
            for m in &self.movers {
                best = best.min(
                    m.cautious_distance_at(self.origin, tau, self.radius) - self.radius - slack,
                );
            }
        }
        best
    }
}

/// What the planner did about moving obstacles in one displacement.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum Evasion {
    /// Nothing threatened the robot where it stood: the least F won.
    #[default]
    None,
    /// A mover was predicted to reach the robot where it stood: the candidate that keeps it
    /// clearest was chosen, wherever the goal is.
    Evaded,
    /// A mover was predicted to reach the robot and no candidate is clear of every obstacle
    /// and mover: among those clear of static obstacles, the one whose predicted contact comes
    /// latest was chosen.
    NothingSafe,
}

#[cfg(test)]
mod tests {
    use super::*;

    fn limits() -> ReferenceLimits {
        ReferenceLimits {
            cruise: 5.0,
            accel: 10.0,
            turn_rate: 6.0,
        }
    }

    fn disc(at: Vec2, velocity: Vec2) -> SensedMover {
        SensedMover {
            index: 0,
            shape: Shape::Circle {
                center: at,
                radius: 1.0,
            },
            velocity,
        }
    }

    #[test]
    fn a_mover_coming_head_on_blocks_the_way_ahead_not_the_way_aside() {
        // A disc 9 ahead, coming at 3 units/s: driving 4 ahead meets it, 4 to the side not.
        let m = [disc(Vec2::new(9.0, 0.0), Vec2::new(-3.0, 0.0))];
        let c = MoverCheck::new(&m, Vec2::ZERO, 0.0, limits(), 1.0, 4.0);
        assert!(!c.is_empty());
        assert!(c.clearance(Vec2::new(4.0, 0.0)) < 0.0);
        // Sideways it passes about 4 away: less the bodies' radii, the slack and the
        // prediction's doubt, still more than the gap the planner asks for (R / 2).
        let aside = c.clearance(Vec2::new(0.0, 4.0));
        assert!(aside > crate::planner::eval::MOVER_MARGIN, "{aside}");
        // Standing still it would be hit.
        assert!(c.standing_clearance() < 0.0);
    }

    #[test]
    fn a_mover_that_passes_behind_the_motion_is_no_conflict() {
        // The disc crosses x = 4 from below at 4 units/s, reaching y = 0 after 2.5 s; the
        // robot passes x = 4 after about 1 s, on its way to x = 9, and is gone.
        let m = [disc(Vec2::new(4.0, -10.0), Vec2::new(0.0, 4.0))];
        let c = MoverCheck::new(&m, Vec2::ZERO, 0.0, limits(), 1.0, 9.0);
        let passing = c.clearance(Vec2::new(9.0, 0.0));
        assert!(
            passing > 0.0,
            "{passing} at {}",
            c.time_to_contact(Vec2::new(9.0, 0.0))
        );
        assert_eq!(c.time_to_contact(Vec2::new(9.0, 0.0)), f32::INFINITY);
        // But stopping right in its lane, it would be hit while waiting there, about when
        // it gets there.
        assert!(c.clearance(Vec2::new(4.0, 0.0)) < 0.0);
        let contact = c.time_to_contact(Vec2::new(4.0, 0.0));
        assert!((1.0..2.5).contains(&contact), "{contact}");
    }

    #[test]
    fn far_or_slow_movers_are_left_out() {
        let m = [disc(Vec2::new(40.0, 0.0), Vec2::new(-1.0, 0.0))];
        let c = MoverCheck::new(&m, Vec2::ZERO, 0.0, limits(), 1.0, 4.0);
        assert!(c.is_empty());
        assert_eq!(c.clearance(Vec2::new(4.0, 0.0)), f32::INFINITY);
    }
}
