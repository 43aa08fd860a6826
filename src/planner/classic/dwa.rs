//! The dynamic window approach: D. Fox, W. Burgard and S. Thrun, "The dynamic window approach
//! to collision avoidance", IEEE Robotics & Automation Magazine 4(1), 1997.
//!
//! At each period:
//!
//! 1. the dynamic window: the (v, w) reachable within one period Δt_c from the speeds now
//!    under the acceleration limits (a for v, 2a/L for w), v in [0, V], |v| + L|w|/2 ≤ V (the
//!    wheels), sampled on an n_v × n_w grid;
//! 2. each pair is rolled out as a circular arc over the horizon; dist(v, w) is the arc length
//!    to the first pose where the body comes nearer than s_m to a sensed point (none: no
//!    collision); a pair is admissible when the robot can still stop before that pose:
//!    the paper's v ≤ sqrt(2 dist a), with the period it holds v first, v Δt_c + v²/(2a) ≤ dist;
//! 3. each admissible pair scores G = α heading + β dist + γ velocity, every term in [0, 1]:
//!    heading = 1 - |the goal's bearing less the heading| / π at the pose the robot would reach
//!    after this period and braking to rest (the paper's reading),
//!    dist = min(dist, V T_h) / (V T_h), velocity = v / V;
//! 4. the best pair is commanded for one period.
//!
//! The weights' defaults are equal (α = β = γ = 1; ours, set once and the same for every
//! world). Weighing the heading ten times the others (α = 2, β = γ = 0.2), with the heading
//! judged one period ahead, the robot turns on the spot to face a
//! goal behind a wall and stays there (S1), a local minimum that equal weights drive past.

use super::{ClassicInput, Command, distance_to_collision, drive};
use crate::world::PlannerParams;
use glam::Vec2;

/// One rolled-out pair.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Rollout {
    /// (v, w).
    pub command: Command,
    /// G; -inf when the pair is not admissible.
    pub score: f32,
    /// dist(v, w), the arc length before a collision (infinite: none within the horizon).
    pub dist: f32,
}

/// The window of one period.
#[derive(Debug, Clone, PartialEq)]
pub struct DwaTrace {
    /// The window: v from .0 to .1, w from .2 to .3.
    pub window: [f32; 4],
    /// The speeds now.
    pub now: Command,
    /// Every pair of the grid that the wheels allow.
    pub rollouts: Vec<Rollout>,
    /// The best admissible one, None: none is admissible.
    pub chosen: Option<usize>,
    /// T_h, s.
    pub horizon: f32,
    /// The velocity space the window lies in: v up to .0, |w| up to .1.
    pub limits: (f32, f32),
}

impl DwaTrace {
    /// The arc of rollout `i` from `from` heading `heading`, `n` + 1 points.
    pub fn arc(&self, i: usize, from: Vec2, heading: f32, n: usize) -> Vec<Vec2> {
        let c = self.rollouts[i].command;
        (0..=n)
            .map(|j| drive(from, heading, c, self.horizon * j as f32 / n as f32).0)
            .collect()
    }
}

/// The dynamic window from `now`: (v_lo, v_hi, w_lo, w_hi).
pub fn window(now: Command, k: &super::Kinematics) -> [f32; 4] {
    let dv = k.accel * k.period;
    let dw = k.turn_accel() * k.period;
    let w_max = k.max_turn_rate();
    [
        (now.v - dv).max(0.0),
        (now.v + dv).clamp(0.0, k.cruise),
        (now.w - dw).max(-w_max),
        (now.w + dw).min(w_max),
    ]
}

/// One period: the best admissible pair of the window.
pub fn step(input: &ClassicInput<'_>, params: &PlannerParams) -> (Option<Command>, DwaTrace) {
    let k = input.kinematics;
    let [v_lo, v_hi, w_lo, w_hi] = window(input.now, &k);
    let horizon = params.dwa_horizon;
    // Samples close enough that no point slips between two (half a radius apart at most).
    let step = k.period.min(0.5 * k.radius / k.cruise).max(1e-4);
    let reach = k.cruise * horizon + k.radius + k.margin;
    let near: Vec<Vec2> = input
        .points
        .iter()
        .copied()
        .filter(|o| o.distance(input.position) <= reach)
        .collect();
    let grid = |lo: f32, hi: f32, n: u32, i: u32| {
        if n <= 1 {
            0.5 * (lo + hi)
        } else {
            lo + (hi - lo) * i as f32 / (n - 1) as f32
        }
    };
    let cap = k.cruise * horizon;
    let mut rollouts: Vec<Rollout> = Vec::new();
    let mut chosen: Option<usize> = None;
    for i in 0..params.dwa_v_samples {
        let v = grid(v_lo, v_hi, params.dwa_v_samples, i);
        for j in 0..params.dwa_w_samples {
            let w = grid(w_lo, w_hi, params.dwa_w_samples, j);
            // The wheels: |v| + L|w|/2 <= V (with a little slack for rounding).
            if v + 0.5 * k.wheel_base * w.abs() > k.cruise * 1.0001 {
                continue;
            }
            let c = Command { v, w };
            let dist =
                distance_to_collision(input.position, input.heading, c, &near, &k, (step, horizon));
            let admissible = v <= k.admissible_speed(dist);
            let score = if admissible {
                // Where the robot would be after this period and braking to rest (Fox et al.).
                let brake = v / k.accel;
                let (end, end_heading) = drive(input.position, input.heading, c, k.period + brake);
                let to_goal = input.goal - end;
                let off = crate::geom::wrap_pi((to_goal.y.atan2(to_goal.x) - end_heading) as f64)
                    .abs() as f32;
                let heading = 1.0 - off / std::f32::consts::PI;
                params.dwa_heading * heading
                    + params.dwa_clearance * dist.min(cap) / cap
                    + params.dwa_velocity * v / k.cruise
            } else {
                f32::NEG_INFINITY
            };
            if score > f32::NEG_INFINITY && chosen.is_none_or(|b: usize| score > rollouts[b].score)
            {
                chosen = Some(rollouts.len());
            }
            rollouts.push(Rollout {
                command: c,
                score,
                dist,
            });
        }
    }
    let command = chosen.map(|i| {
        let c = rollouts[i].command;
        // Within reach of the goal: no farther than it.
        Command {
            v: c.v.min(k.stopping_speed(input.goal_distance())),
            w: c.w,
        }
    });
    let trace = DwaTrace {
        window: [v_lo, v_hi, w_lo, w_hi],
        now: input.now,
        rollouts,
        chosen,
        horizon,
        limits: (k.cruise, k.max_turn_rate()),
    };
    (command, trace)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_window_under_known_limits_is_the_hand_computed_one() {
        // cruise 1, accel 2, L = 0.5, period 0.1: dv = 0.2, w_max = 4, dw = 8 * 0.1 = 0.8.
        let k = super::super::tests::kinematics();
        let w = window(Command { v: 0.5, w: 1.0 }, &k);
        let expected = [0.3, 0.7, 0.2, 1.8];
        assert!(
            w.iter().zip(expected).all(|(a, b)| (a - b).abs() < 1e-6),
            "{w:?}"
        );
        // At rest: v cannot go below 0; near the turn limit, w stops at w_max.
        let w = window(Command { v: 0.0, w: 3.9 }, &k);
        let expected = [0.0, 0.2, 3.1, 4.0];
        assert!(
            w.iter().zip(expected).all(|(a, b)| (a - b).abs() < 1e-6),
            "{w:?}"
        );
    }

    #[test]
    fn a_pair_heading_into_a_wall_is_not_admissible_and_the_best_turns_away() {
        // A wall across +x, 0.5 ahead of the centre (0.25 beyond the body); the goal beyond it.
        use super::super::tests::{input_at, open_scan, wall_across};
        let wall = wall_across(0.5, 1.0, 0.05);
        let scan = open_scan();
        let input = input_at(
            &scan,
            &wall,
            Command { v: 1.0, w: 0.0 },
            Vec2::new(3.0, 0.0),
        );
        let (command, trace) = step(&input, &PlannerParams::default());
        // Straight on, the body comes within s_m of the wall after 0.5 - 0.2625 = 0.2375;
        // one period at v = 1 and braking take 0.1 + 1 / (2 a) = 0.35 > 0.2375: not admissible.
        let straight = trace
            .rollouts
            .iter()
            .find(|r| r.command.w.abs() < 1e-6 && (r.command.v - 1.0).abs() < 1e-6)
            .expect("the straight pair at full speed");
        assert!((straight.dist - 0.2375).abs() < 1e-3, "{straight:?}");
        assert_eq!(straight.score, f32::NEG_INFINITY);
        let c = command.expect("an admissible pair");
        assert!(c.v < 1.0, "{c:?}");
    }
}
