//! The classic local planners a lecture compares DPNA with: the artificial potential field
//! ([`apf`]), the vector field histogram ([`vfh`]), the dynamic window approach ([`dwa`]) and
//! Bug2 ([`bug2`]).
//!
//! They are reactive: at every control period Δt_c (`classic_period`) each one reads the same
//! scan as DPNA (K rays, d_max, the sensed points u^O within r_pv) and commands a speed pair
//! (v, w) for the next period, which the simulation's sliding mode controller tracks as a
//! reference arc ([`crate::sim`]). So one period is one displacement of the [`crate::sim::Run`]:
//! its local objective is where the commanded arc ends, and every check, metric and the
//! "collided" status apply unchanged. Every planner drives under the same limits, those of
//! DPNA's continuous motion ([`Kinematics`]).
//!
//! A planner that has no motion to command (APF's force vanishes, VFH finds no valley, DWA no
//! admissible pair, Bug2 meets its hit point again), or whose robot has stayed within half a
//! radius for [`STALL_PERIODS`] periods (the oscillation around a local minimum), gives up:
//! the run ends stuck there.

pub mod apf;
pub mod bug2;
pub mod dwa;
pub mod vfh;

use crate::sensing::Scan;
use crate::world::PlannerParams;
use glam::Vec2;
use std::collections::VecDeque;

/// The motion limits every classic planner commands within: DPNA's continuous motion's
/// (cruise 0.8 V_max, acceleration 2 cruise per second), so that the comparison is fair.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Kinematics {
    /// Largest |v| + L |w| / 2 (both wheels within the cruise), units/s.
    pub cruise: f32,
    /// Largest change of v per second, units/s^2 (of w: 2 accel / L).
    pub accel: f32,
    /// L, the wheel base.
    pub wheel_base: f32,
    /// R, the body's radius.
    pub radius: f32,
    /// The clearance kept beyond R (the safety margin s_m).
    pub margin: f32,
    /// Δt_c, the control period, s.
    pub period: f32,
}

impl Kinematics {
    /// Largest |w|, rad/s: both wheels at the cruise, opposite ways.
    pub fn max_turn_rate(&self) -> f32 {
        2.0 * self.cruise / self.wheel_base
    }

    /// The fastest v from which the robot, holding it for one period and then braking at a,
    /// stops within `dist`: v Δt_c + v²/(2a) = dist (infinite `dist`: any).
    pub fn admissible_speed(&self, dist: f32) -> f32 {
        if dist.is_infinite() {
            return f32::INFINITY;
        }
        let (a, t) = (self.accel, self.period);
        a * (-t + (t * t + 2.0 * dist.max(0.0) / a).sqrt())
    }

    /// The fastest v that stops within `goal_distance` (braking at a) and reaches no farther
    /// than it in one period.
    pub fn stopping_speed(&self, goal_distance: f32) -> f32 {
        (2.0 * self.accel * goal_distance)
            .sqrt()
            .min(goal_distance / self.period)
    }

    /// Largest change of w per second, rad/s^2.
    pub fn turn_accel(&self) -> f32 {
        2.0 * self.accel / self.wheel_base
    }

    /// `c` within the acceleration limit from `now`, the wheel limit (v gives way to w), and
    /// slow enough to stop within `goal_distance` (and to reach no farther in one period).
    pub fn limit(&self, c: Command, now: Command, goal_distance: f32) -> Command {
        let dv = self.accel * self.period;
        let dw = self.turn_accel() * self.period;
        let w = c.w.clamp(now.w - dw, now.w + dw);
        let w_max = self.max_turn_rate();
        let w = w.clamp(-w_max, w_max);
        let wheel_room = (self.cruise - 0.5 * self.wheel_base * w.abs()).max(0.0);
        let stop = self.stopping_speed(goal_distance);
        let v =
            c.v.clamp(now.v - dv, now.v + dv)
                .clamp(0.0, wheel_room)
                .min(stop);
        Command { v, w }
    }
}

/// How far ahead along `direction` (a unit vector) from `from` the corridor of half-width
/// `half_width` first meets one of `points`, measured to the point (infinite: none).
pub fn free_ahead(from: Vec2, direction: Vec2, points: &[Vec2], half_width: f32) -> f32 {
    points
        .iter()
        .filter_map(|o| {
            let rel = *o - from;
            let along = rel.dot(direction);
            (along > 0.0 && rel.perp_dot(direction).abs() < half_width).then_some(along)
        })
        .fold(f32::INFINITY, f32::min)
}

/// The arc length along `c`'s arc from `from` before the body comes within s_m of one of
/// `points` (or, for a body already nearer, nearer than it is), sampled every `step` s up to `horizon` (infinite: never).
pub fn distance_to_collision(
    from: Vec2,
    heading: f32,
    c: Command,
    points: &[Vec2],
    k: &Kinematics,
    (step, horizon): (f32, f32),
) -> f32 {
    // A body already nearer than s_m may still move away: the limit is then where it is.
    let nearest = points
        .iter()
        .map(|o| o.distance(from))
        .fold(f32::INFINITY, f32::min);
    let keep = (k.radius + k.margin).min(nearest);
    let hits = |t: f32| {
        let (q, _) = drive(from, heading, c, t);
        points.iter().any(|o| o.distance_squared(q) < keep * keep)
    };
    let n = (horizon / step).ceil() as usize;
    for j in 1..=n {
        let t = (j as f32 * step).min(horizon);
        if hits(t) {
            // Between the last free sample and this one: bisect to the first contact.
            let (mut free, mut hit) = ((j - 1) as f32 * step, t);
            for _ in 0..12 {
                let mid = 0.5 * (free + hit);
                if hits(mid) {
                    hit = mid;
                } else {
                    free = mid;
                }
            }
            return c.v * free;
        }
    }
    f32::INFINITY
}

/// A speed pair (v, w) held for one control period.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Command {
    /// Linear speed, units/s.
    pub v: f32,
    /// Angular speed, rad/s (positive: to the left).
    pub w: f32,
}

/// The pose after driving `c` for `t` seconds from `from` heading `heading`: the exact arc
/// the simulation tracks ([`crate::control::arc`]).
pub fn drive(from: Vec2, heading: f32, c: Command, t: f32) -> (Vec2, f32) {
    let p = crate::control::arc(
        crate::control::Pose {
            x: from.x as f64,
            y: from.y as f64,
            alpha: heading as f64,
        },
        c.v as f64,
        c.w as f64,
        t as f64,
    );
    (Vec2::new(p.x as f32, p.y as f32), p.alpha as f32)
}

/// What one classic planner sees at a control period.
#[derive(Debug, Clone, Copy)]
pub struct ClassicInput<'a> {
    /// u_R, where the robot is.
    pub position: Vec2,
    /// Its heading alpha, radians.
    pub heading: f32,
    /// The speeds commanded in the last period (what the robot runs at).
    pub now: Command,
    /// u^of, the current goal.
    pub goal: Vec2,
    /// The scan taken here.
    pub scan: &'a Scan,
    /// u^O: the scan's hits within r_pv (the same points DPNA's F repels from).
    pub points: &'a [Vec2],
    /// The limits.
    pub kinematics: Kinematics,
}

impl ClassicInput<'_> {
    /// The command that turns towards world angle `towards` at up to `speed`: w proportional
    /// to the heading error (a quarter-second time constant), v falling with the error's
    /// cosine squared (none while it is above 90 degrees), then the acceleration and wheel
    /// limits and the stop at the goal ([`Kinematics::limit`]), and no faster than the robot
    /// can stop ([`Kinematics::admissible_speed`]) before its body, on this command's arc, comes within
    /// s_m of a sensed point: DWA's admissibility, applied to APF's, VFH's and Bug2's commands
    /// too (the same robot brakes the same way whatever plans its motion).
    pub fn steer(&self, towards: f32, speed: f32) -> Command {
        let k = self.kinematics;
        let error = crate::geom::wrap_pi((towards - self.heading) as f64) as f32;
        let w_max = k.max_turn_rate();
        let w = (4.0 * error).clamp(-w_max, w_max);
        let v = speed.min(k.cruise) * error.cos().max(0.0).powi(2);
        let mut c = k.limit(Command { v, w }, self.now, self.goal_distance());
        // Slower until the arc of this period and the braking after it keeps the body clear.
        let step = k.period.min(0.5 * k.radius / k.cruise).max(1e-4);
        let mut admissible = false;
        for _ in 0..8 {
            let horizon = k.period + c.v / k.accel;
            let dist = distance_to_collision(
                self.position,
                self.heading,
                c,
                self.points,
                &k,
                (step, horizon),
            );
            let allowed = k.admissible_speed(dist);
            if c.v <= allowed {
                admissible = true;
                break;
            }
            // At the slower speed the arc (the same w) bends more: check it again.
            c.v = allowed.min(0.99 * c.v);
        }
        if !admissible || c.v < 1e-3 * k.cruise {
            c.v = 0.0;
        }
        c
    }

    /// |u^of - u_R|.
    pub fn goal_distance(&self) -> f32 {
        self.position.distance(self.goal)
    }

    /// World angle from u_R to the goal.
    pub fn goal_bearing(&self) -> f32 {
        let d = self.goal - self.position;
        d.y.atan2(d.x)
    }
}

/// What a classic planner computed in one period, for the screen and the Teach tab.
#[derive(Debug, Clone, PartialEq)]
pub enum ClassicTrace {
    /// The potential field's forces.
    Apf(apf::ApfTrace),
    /// The polar histogram and its valleys.
    Vfh(vfh::VfhTrace),
    /// The dynamic window and its rollouts.
    Dwa(dwa::DwaTrace),
    /// The m-line, the hit and leave points.
    Bug2(bug2::Bug2Trace),
}

/// One classic period: the command (None: the planner gives up) and why.
#[derive(Debug, Clone, PartialEq)]
pub struct ClassicStep {
    /// The speeds for the next period; None: nothing to command (the run ends stuck).
    pub command: Option<Command>,
    /// The planner's internals.
    pub trace: ClassicTrace,
    /// The robot stayed within half a radius for [`STALL_PERIODS`] periods.
    pub stalled: bool,
}

/// How many periods a robot may stay within half a radius before the planner gives up (a
/// local minimum's oscillation).
pub const STALL_PERIODS: usize = 60;

/// What a classic planner keeps from period to period within one goal leg.
#[derive(Debug, Clone, Default)]
pub struct ClassicMemory {
    /// Bug2's state machine.
    pub bug: bug2::Bug2State,
    /// The last [`STALL_PERIODS`] positions.
    recent: VecDeque<Vec2>,
}

impl ClassicMemory {
    /// Records `p`; true when the last [`STALL_PERIODS`] positions all lie within half a
    /// radius `r` of the oldest.
    fn stalled(&mut self, p: Vec2, r: f32) -> bool {
        self.recent.push_back(p);
        if self.recent.len() > STALL_PERIODS {
            self.recent.pop_front();
        }
        self.recent.len() == STALL_PERIODS && {
            let first = self.recent[0];
            self.recent.iter().all(|q| q.distance(first) <= 0.5 * r)
        }
    }
}

/// Which classic planner.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Classic {
    /// [`apf`].
    Apf,
    /// [`vfh`].
    Vfh,
    /// [`dwa`].
    Dwa,
    /// [`bug2`].
    Bug2,
}

/// One control period of `which`: reads `input`, updates `memory`, returns the command.
pub fn step(
    which: Classic,
    input: &ClassicInput<'_>,
    params: &PlannerParams,
    memory: &mut ClassicMemory,
) -> ClassicStep {
    let (command, trace) = match which {
        Classic::Apf => {
            let (c, t) = apf::step(input, params);
            (c, ClassicTrace::Apf(t))
        }
        Classic::Vfh => {
            let (c, t) = vfh::step(input, params);
            (c, ClassicTrace::Vfh(t))
        }
        Classic::Dwa => {
            let (c, t) = dwa::step(input, params);
            (c, ClassicTrace::Dwa(t))
        }
        Classic::Bug2 => {
            let (c, t) = bug2::step(input, params, &mut memory.bug);
            (c, ClassicTrace::Bug2(t))
        }
    };
    let stalled = memory.stalled(input.position, input.kinematics.radius);
    ClassicStep {
        command: if stalled { None } else { command },
        trace,
        stalled,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    pub(crate) fn kinematics() -> Kinematics {
        Kinematics {
            cruise: 1.0,
            accel: 2.0,
            wheel_base: 0.5,
            radius: 0.25,
            margin: 0.0125,
            period: 0.1,
        }
    }

    /// A straight wall across +x at `x`: a point every `step` for y from -half to half.
    pub(crate) fn wall_across(x: f32, half: f32, step: f32) -> Vec<Vec2> {
        let n = (half / step).round() as i32;
        (-n..=n).map(|i| Vec2::new(x, i as f32 * step)).collect()
    }

    /// A scan that hits nothing, for inputs whose sensed points are given apart.
    pub(crate) fn open_scan() -> Scan {
        Scan::around_origin(vec![10.0; 360])
    }

    /// The robot at the origin heading +x at speeds `now`, towards `goal`, sensing `points`.
    pub(crate) fn input_at<'a>(
        scan: &'a Scan,
        points: &'a [Vec2],
        now: Command,
        goal: Vec2,
    ) -> ClassicInput<'a> {
        ClassicInput {
            position: Vec2::ZERO,
            heading: 0.0,
            now,
            goal,
            scan,
            points,
            kinematics: kinematics(),
        }
    }

    #[test]
    fn drive_follows_exact_arcs() {
        let (p, a) = drive(Vec2::ZERO, 0.0, Command { v: 1.0, w: 0.0 }, 2.0);
        assert!((p - Vec2::new(2.0, 0.0)).length() < 1e-6 && a == 0.0);
        // A quarter circle of radius 1 to the left.
        let half_pi = std::f32::consts::FRAC_PI_2;
        let (p, a) = drive(Vec2::ZERO, 0.0, Command { v: 1.0, w: 1.0 }, half_pi);
        assert!((p - Vec2::new(1.0, 1.0)).length() < 1e-5, "{p}");
        assert!((a - half_pi).abs() < 1e-6);
        // A w of 1e-6 is a straight line, not a standstill (v/w = 1.6e6 would lose it in f32).
        let (p, _) = drive(Vec2::ZERO, -2.49, Command { v: 1.6, w: 1.07e-6 }, 0.1);
        let straight = Vec2::from_angle(-2.49) * 0.16;
        assert!((p - straight).length() < 1e-6, "{p} vs {straight}");
    }

    #[test]
    fn limits_hold_acceleration_wheels_and_the_stop_at_the_goal() {
        let k = kinematics();
        // From rest, v rises by at most accel * period.
        let c = k.limit(Command { v: 1.0, w: 0.0 }, Command::default(), 10.0);
        assert!((c.v - 0.2).abs() < 1e-6, "{c:?}");
        // Turning hard leaves less room for v: |v| + L|w|/2 <= cruise.
        let c = k.limit(Command { v: 1.0, w: 4.0 }, Command { v: 1.0, w: 4.0 }, 10.0);
        assert!((c.v - 0.0).abs() < 1e-6 && c.w == 4.0, "{c:?}");
        let c = k.limit(Command { v: 1.0, w: 2.0 }, Command { v: 1.0, w: 2.0 }, 10.0);
        assert!((c.v - 0.5).abs() < 1e-6, "{c:?}");
        // Near the goal: able to stop there, sqrt(2 a d) = sqrt(0.2), below d / period = 0.5.
        let c = k.limit(Command { v: 1.0, w: 0.0 }, Command { v: 1.0, w: 0.0 }, 0.05);
        assert!((c.v - 0.2f32.sqrt()).abs() < 1e-6, "{c:?}");
        // Nearer still: no farther than it in one period.
        let c = k.limit(Command { v: 1.0, w: 0.0 }, Command { v: 1.0, w: 0.0 }, 0.01);
        assert!((c.v - 0.1).abs() < 1e-6, "{c:?}");
    }

    #[test]
    fn the_admissible_speed_stops_within_the_distance_after_one_period() {
        let k = kinematics();
        // v 0.1 + v^2 / 4 = 0.35 at v = 1.
        assert!((k.admissible_speed(0.35) - 1.0).abs() < 1e-5);
        assert_eq!(k.admissible_speed(0.0), 0.0);
        assert_eq!(k.admissible_speed(f32::INFINITY), f32::INFINITY);
    }

    #[test]
    fn a_command_towards_a_wall_slows_so_that_the_body_stops_clear_of_it() {
        let k = kinematics();
        // A wall 0.6 ahead of the centre (0.35 beyond the body), the robot at full speed.
        let wall = wall_across(0.6, 1.0, 0.05);
        let scan = open_scan();
        let input = input_at(
            &scan,
            &wall,
            Command { v: 1.0, w: 0.0 },
            Vec2::new(3.0, 0.0),
        );
        let c = input.steer(0.0, 1.0);
        // The body may come 0.6 - 0.2625 = 0.3375 nearer: v 0.1 + v^2/4 <= 0.3375.
        assert!(
            c.v * k.period + c.v * c.v / (2.0 * k.accel) <= 0.3375 + 1e-4,
            "{c:?}"
        );
        assert!(c.v > 0.9, "{c:?}");
        // Already within s_m of the wall, it may still back off the wall's way: turn away.
        let near: Vec<Vec2> = wall.iter().map(|p| *p - Vec2::new(0.345, 0.0)).collect();
        let input = ClassicInput {
            points: &near,
            heading: std::f32::consts::PI,
            ..input
        };
        assert!(input.steer(std::f32::consts::PI, 1.0).v > 0.0);
    }

    #[test]
    fn a_robot_that_stays_put_stalls_one_that_moves_does_not() {
        let mut m = ClassicMemory::default();
        let still = (0..STALL_PERIODS)
            .map(|_| m.stalled(Vec2::ZERO, 1.0))
            .collect::<Vec<_>>();
        assert!(!still[STALL_PERIODS - 2] && still[STALL_PERIODS - 1]);
        let mut m = ClassicMemory::default();
        let moving =
            (0..2 * STALL_PERIODS).any(|i| m.stalled(Vec2::new(i as f32 * 0.02, 0.0), 1.0));
        assert!(!moving);
    }
}
