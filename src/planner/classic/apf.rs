//! The artificial potential field: O. Khatib, "Real-time obstacle avoidance for manipulators
//! and mobile robots", Int. J. Robotics Research 5(1), 1986; the attractive potential as in
//! H. Choset et al., "Principles of Robot Motion", MIT Press 2005, ch. 4 (quadratic near the
//! goal, conic beyond: here quadratic within the goal tolerance ξ only, so that a wall near the
//! goal does not hold the robot short of it).
//!
//! Lengths are in robot radii R, so one set of gains serves a world in cm and one in m. With
//! ρ the clearance (|u - o| - R) / R to a sensed point o and ρ_0 the influence distance:
//!
//! - attraction U_att = ζ d²/(2 d*) for d = |u^of - u| / R ≤ d* = ξ/R, ζ (d - d*/2) beyond;
//! - repulsion U_rep = Σ_o w η (1/ρ - 1/ρ_0)² / 2 over the points with ρ < ρ_0, w = γ/π per
//!   ray (a sum over the scan approximates an integral over the sensed surface, so the field
//!   does not grow with K);
//! - the robot steers along F = -∇(U_att + U_rep) at the cruise; it stalls where F vanishes
//!   (a local minimum: the classic failure, drawn in the app).

use super::{ClassicInput, Command};
use crate::world::PlannerParams;
use glam::Vec2;

/// What the field did at one period.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ApfTrace {
    /// F_att at u_R (in units of ζ per R).
    pub attraction: Vec2,
    /// F_rep at u_R.
    pub repulsion: Vec2,
    /// Their sum, F.
    pub force: Vec2,
    /// ρ_0 in world units (the influence distance beyond the body).
    pub influence: f32,
}

/// The field's constants for one world.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Field {
    /// ζ, the attraction gain.
    pub zeta: f32,
    /// η, the repulsion gain.
    pub eta: f32,
    /// ρ_0, in robot radii.
    pub rho0: f32,
    /// R, world units.
    pub radius: f32,
    /// w = γ/π, each ray's weight.
    pub weight: f32,
    /// d*, where the attraction turns from quadratic to conic, in robot radii (ξ/R).
    pub quadratic: f32,
}

impl Field {
    /// The field of `params` for a robot of radius `radius` and a scan of angular step `gamma`.
    pub fn new(params: &PlannerParams, radius: f32, gamma: f32) -> Self {
        Self {
            zeta: params.apf_attraction,
            eta: params.apf_repulsion,
            rho0: params.apf_influence.unwrap_or(2.0 * radius) / radius,
            radius,
            weight: gamma / std::f32::consts::PI,
            quadratic: (params.tolerance / radius).max(1e-3),
        }
    }

    /// The clearance ρ (in R) from `u` to `o`, at least 0.05 (a point inside the body repels
    /// as hard as one almost touching it).
    fn clearance(&self, u: Vec2, o: Vec2) -> f32 {
        ((u.distance(o) - self.radius) / self.radius).max(0.05)
    }

    /// U(u) = U_att + U_rep.
    pub fn potential(&self, u: Vec2, goal: Vec2, points: &[Vec2]) -> f32 {
        let d = u.distance(goal) / self.radius;
        let q = self.quadratic;
        let attraction = if d <= q {
            0.5 * self.zeta * d * d / q
        } else {
            self.zeta * (d - 0.5 * q)
        };
        let repulsion: f32 = points
            .iter()
            .map(|o| self.clearance(u, *o))
            .filter(|rho| *rho < self.rho0)
            .map(|rho| 0.5 * self.weight * self.eta * (1.0 / rho - 1.0 / self.rho0).powi(2))
            .sum();
        attraction + repulsion
    }

    /// (F_att, F_rep) at `u`: minus the gradients of U_att and U_rep, per R.
    pub fn forces(&self, u: Vec2, goal: Vec2, points: &[Vec2]) -> (Vec2, Vec2) {
        let to_goal = (goal - u) / self.radius;
        let d = to_goal.length();
        let attraction = if d <= self.quadratic {
            self.zeta * to_goal / self.quadratic
        } else {
            self.zeta * to_goal / d
        };
        let mut repulsion = Vec2::ZERO;
        for o in points {
            let rho = self.clearance(u, *o);
            if rho < self.rho0 {
                let away = (u - *o).normalize_or_zero();
                repulsion +=
                    away * self.weight * self.eta * (1.0 / rho - 1.0 / self.rho0) / (rho * rho);
            }
        }
        (attraction, repulsion)
    }
}

/// One period: steer along F at the cruise (slower as F weakens below ζ); None where F
/// vanishes (below 1 % of ζ).
pub fn step(input: &ClassicInput<'_>, params: &PlannerParams) -> (Option<Command>, ApfTrace) {
    let k = input.kinematics;
    let field = Field::new(params, k.radius, input.scan.gamma);
    let (attraction, repulsion) = field.forces(input.position, input.goal, input.points);
    let force = attraction + repulsion;
    let trace = ApfTrace {
        attraction,
        repulsion,
        force,
        influence: field.rho0 * k.radius,
    };
    if force.length() < 0.01 * field.zeta {
        return (None, trace);
    }
    let speed = k.cruise * (force.length() / field.zeta).min(1.0);
    let command = input.steer(force.y.atan2(force.x), speed);
    (Some(command), trace)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn field() -> Field {
        Field {
            zeta: 1.0,
            eta: 1.0,
            rho0: 2.0,
            radius: 1.0,
            weight: 0.5,
            quadratic: 1.0,
        }
    }

    #[test]
    fn the_force_at_a_known_point_is_the_hand_computed_one() {
        let f = field();
        // Goal 4 R ahead: conic attraction, magnitude zeta along +x.
        // One point 2 R to the left: clearance rho = 1, inside rho0 = 2:
        // F_rep = w eta (1/1 - 1/2) / 1^2 = 0.25, pointing away (-y).
        let (att, rep) = f.forces(Vec2::ZERO, Vec2::new(4.0, 0.0), &[Vec2::new(0.0, 2.0)]);
        assert!((att - Vec2::new(1.0, 0.0)).length() < 1e-6, "{att}");
        assert!((rep - Vec2::new(0.0, -0.25)).length() < 1e-6, "{rep}");
        // Within R of the goal the attraction is linear: half a radius away, half of zeta.
        let (att, _) = f.forces(Vec2::ZERO, Vec2::new(0.5, 0.0), &[]);
        assert!((att - Vec2::new(0.5, 0.0)).length() < 1e-6, "{att}");
        // Beyond rho0 a point does not repel.
        let (_, rep) = f.forces(Vec2::ZERO, Vec2::new(4.0, 0.0), &[Vec2::new(0.0, 3.5)]);
        assert_eq!(rep, Vec2::ZERO);
    }

    #[test]
    fn lengths_are_in_robot_radii_and_the_attraction_is_linear_within_d_star() {
        // R = 2, d* = 0.5 R: the same field as R = 1 at twice the distances.
        let f = Field {
            radius: 2.0,
            quadratic: 0.5,
            ..field()
        };
        // The goal 8 away (4 R): conic, magnitude zeta. A point 4 away (2 R, clearance
        // (4 - 2) / 2 = 1 R): 0.5 w eta / 1 = 0.25.
        let (att, rep) = f.forces(Vec2::ZERO, Vec2::new(8.0, 0.0), &[Vec2::new(0.0, 4.0)]);
        assert!((att - Vec2::new(1.0, 0.0)).length() < 1e-6, "{att}");
        assert!((rep - Vec2::new(0.0, -0.25)).length() < 1e-6, "{rep}");
        // The goal 0.5 away: 0.25 R, half of d*: half of zeta.
        let (att, _) = f.forces(Vec2::ZERO, Vec2::new(0.5, 0.0), &[]);
        assert!((att - Vec2::new(0.5, 0.0)).length() < 1e-6, "{att}");
        // And U: 0.25 R from the goal, zeta d^2 / (2 d*) = 0.0625.
        assert!((f.potential(Vec2::ZERO, Vec2::new(0.5, 0.0), &[]) - 0.0625).abs() < 1e-6);
    }

    #[test]
    fn the_force_is_minus_the_potential_gradient() {
        let f = field();
        let points = [Vec2::new(1.0, 2.2), Vec2::new(2.5, -1.9)];
        let goal = Vec2::new(6.0, 1.0);
        let u = Vec2::new(0.7, 0.3);
        let h = 1e-3;
        let grad = Vec2::new(
            f.potential(u + Vec2::X * h, goal, &points)
                - f.potential(u - Vec2::X * h, goal, &points),
            f.potential(u + Vec2::Y * h, goal, &points)
                - f.potential(u - Vec2::Y * h, goal, &points),
        ) / (2.0 * h);
        let (att, rep) = f.forces(u, goal, &points);
        assert!(
            (att + rep + grad).length() < 1e-2,
            "{} vs {}",
            att + rep,
            -grad
        );
    }

    #[test]
    fn a_wall_straight_between_robot_and_goal_makes_a_local_minimum() {
        // The goal behind a wall: in front of its middle, attraction and repulsion cancel.
        let f = field();
        let wall = super::super::tests::wall_across(3.0, 4.0, 0.1);
        let goal = Vec2::new(6.0, 0.0);
        // Where |F| is smallest along the axis in front of the wall, it (nearly) vanishes.
        let smallest = (0..200)
            .map(|i| {
                let (a, r) = f.forces(Vec2::new(i as f32 * 0.01, 0.0), goal, &wall);
                (a + r).length()
            })
            .fold(f32::INFINITY, f32::min);
        assert!(smallest < 0.02, "{smallest}");
    }
}
