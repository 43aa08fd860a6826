//! Bug2: V. J. Lumelsky and A. A. Stepanov, "Path-planning strategies for a point mobile
//! automaton moving amidst unknown obstacles of arbitrary shape", Algorithmica 2, 1987.
//!
//! The m-line runs from where the leg starts to the goal. The robot drives along it towards the
//! goal until a sensed point lies in its way (within the body's corridor, nearer than the wall
//! distance and its braking distance): that is a hit point H, and it follows the boundary with
//! the obstacle on its right (it turns left), keeping the wall distance from the nearest sensed
//! point of the same boundary (points nearer each other than the body's following width are
//! one boundary for it). It leaves the boundary where it meets the m-line again nearer to the goal than H with
//! the way to the goal free (the leave point), and goes on along the m-line. Meeting H again
//! before that, it concludes the goal cannot be reached (the run ends stuck there).

use super::{ClassicInput, Command, free_ahead};
use crate::world::PlannerParams;
use glam::Vec2;

/// What the robot does.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Mode {
    /// Along the m-line towards the goal.
    #[default]
    ToGoal,
    /// Along an obstacle's boundary, the obstacle on the right.
    Following,
}

/// Bug2's memory within one goal leg.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Bug2State {
    /// What the robot does now.
    pub mode: Mode,
    /// Where the m-line starts (the leg's first position) and the goal it was drawn to.
    pub m_line: Option<(Vec2, Vec2)>,
    /// The last hit point H.
    pub hit: Option<Vec2>,
    /// The last leave point.
    pub leave: Option<Vec2>,
    /// Whether the robot got farther than 2 R from H since the hit.
    left_hit: bool,
    /// The signed distance to the m-line at the last period.
    last_side: f32,
    /// The boundary point followed at the last period.
    wall: Option<Vec2>,
}

/// Bug2 at one period.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Bug2Trace {
    /// The mode after this period's decision.
    pub mode: Mode,
    /// The m-line (start, goal).
    pub m_line: (Vec2, Vec2),
    /// H, the last hit point.
    pub hit: Option<Vec2>,
    /// The last leave point.
    pub leave: Option<Vec2>,
    /// The boundary point followed (the nearest sensed point), while following.
    pub wall: Option<Vec2>,
    /// H was met again: the goal is unreachable.
    pub unreachable: bool,
}

/// The signed distance from `p` to the line through `a` and `b` (positive on its left).
fn side(a: Vec2, b: Vec2, p: Vec2) -> f32 {
    let d = b - a;
    let len = d.length();
    if len < 1e-9 {
        return 0.0;
    }
    d.perp_dot(p - a) / len
}

/// One period of Bug2.
pub fn step(
    input: &ClassicInput<'_>,
    params: &PlannerParams,
    state: &mut Bug2State,
) -> (Option<Command>, Bug2Trace) {
    let k = input.kinematics;
    let p = input.position;
    let goal = input.goal;
    let (start, _) = match state.m_line {
        Some(line) if line.1 == goal => line,
        _ => {
            *state = Bug2State {
                m_line: Some((p, goal)),
                ..Bug2State::default()
            };
            (p, goal)
        }
    };
    let wall = params.bug_wall_distance.unwrap_or(0.5 * k.radius);
    let half_width = k.radius + k.margin;
    let braking = input.now.v * input.now.v / (2.0 * k.accel);
    // A point in the corridor nearer than this is in the way.
    let lookahead = k.radius + wall + braking;
    let to_goal = (goal - p).normalize_or_zero();
    let now_side = side(start, goal, p);
    let mut unreachable = false;
    let mut followed = None;
    // In the way: nearer than the lookahead, and not beyond the goal.
    let blocked = |ahead: f32| ahead <= lookahead && ahead < input.goal_distance() + half_width;
    if state.mode == Mode::Following {
        let hit = state.hit.unwrap_or(p);
        state.left_hit |= p.distance(hit) > 2.0 * k.radius;
        let crossed = now_side == 0.0
            || now_side.signum() != state.last_side.signum()
            || now_side.abs() < 0.1 * k.radius;
        let nearer = p.distance(goal) < hit.distance(goal) - k.radius;
        if crossed && nearer && !blocked(free_ahead(p, to_goal, input.points, half_width)) {
            state.mode = Mode::ToGoal;
            state.leave = Some(p);
        } else if state.left_hit && p.distance(hit) < k.radius {
            unreachable = true;
        }
    }
    if state.mode == Mode::ToGoal && blocked(free_ahead(p, to_goal, input.points, half_width)) {
        state.mode = Mode::Following;
        state.hit = Some(p);
        state.left_hit = false;
        state.wall = None;
    }
    state.last_side = now_side;
    let (towards, speed) = match state.mode {
        Mode::ToGoal => (to_goal, k.cruise),
        Mode::Following => {
            // The same boundary as the last period: points nearer the last followed one than
            // the body's following width 2 (R + d_w) are one boundary for the body (it cannot
            // pass between them); farther ones (across a passable gap) are another's.
            let same = |o: &Vec2| {
                state
                    .wall
                    .is_none_or(|w| w.distance(*o) <= 2.0 * (k.radius + wall))
            };
            let nearest = input
                .points
                .iter()
                .copied()
                .filter(same)
                .min_by(|a, b| a.distance_squared(p).total_cmp(&b.distance_squared(p)));
            followed = nearest;
            state.wall = nearest;
            match nearest {
                // Nothing sensed any more: turn right, back towards where the boundary was.
                None => (Vec2::from_angle(input.heading - 0.5), 0.5 * k.cruise),
                Some(o) => {
                    let n = (p - o).normalize_or_zero();
                    // The tangent with the obstacle on the right, tilted towards the wall
                    // distance.
                    let tangent = Vec2::new(n.y, -n.x);
                    let error = ((p.distance(o) - k.radius - wall) / k.radius).clamp(-1.0, 1.0);
                    let mut d = (tangent - error * n).normalize_or_zero();
                    // Something ahead (an inner corner): turn further left until it is clear.
                    for _ in 0..8 {
                        if free_ahead(p, d, input.points, half_width) > lookahead {
                            break;
                        }
                        d = Vec2::from_angle(std::f32::consts::FRAC_PI_4).rotate(d);
                    }
                    (d, 0.5 * k.cruise)
                }
            }
        }
    };
    let trace = Bug2Trace {
        mode: state.mode,
        m_line: (start, goal),
        hit: state.hit,
        leave: state.leave,
        wall: followed,
        unreachable,
    };
    if unreachable {
        return (None, trace);
    }
    let command = input.steer(towards.y.atan2(towards.x), speed);
    (Some(command), trace)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::planner::classic::Command;

    fn input<'a>(
        p: Vec2,
        heading: f32,
        points: &'a [Vec2],
        scan: &'a crate::sensing::Scan,
    ) -> ClassicInput<'a> {
        ClassicInput {
            position: p,
            heading,
            now: Command::default(),
            goal: Vec2::new(10.0, 0.0),
            scan,
            points,
            kinematics: super::super::tests::kinematics(),
        }
    }

    #[test]
    fn it_hits_follows_with_the_obstacle_on_the_right_and_leaves_on_the_m_line() {
        let scan = crate::sensing::Scan::around_origin(vec![10.0; 360]);
        let params = PlannerParams::default();
        let mut state = Bug2State::default();
        // Free: along the m-line, straight at the goal.
        let (c, t) = step(&input(Vec2::ZERO, 0.0, &[], &scan), &params, &mut state);
        assert_eq!(t.mode, Mode::ToGoal);
        assert_eq!(t.m_line, (Vec2::ZERO, Vec2::new(10.0, 0.0)));
        assert!(c.unwrap().w.abs() < 1e-6);
        // A wall 0.3 ahead (R = 0.25, wall distance R/2): a hit; it turns left.
        let wall = super::super::tests::wall_across(2.3, 1.0, 0.1);
        let here = Vec2::new(2.0, 0.0);
        let (c, t) = step(&input(here, 0.0, &wall, &scan), &params, &mut state);
        assert_eq!((t.mode, t.hit), (Mode::Following, Some(here)));
        assert!(c.unwrap().w > 0.0, "{c:?}");
        // Past the wall's end, back on the m-line's other side nearer the goal, the way free:
        // it leaves there.
        let past = Vec2::new(3.0, -0.01);
        let (_, t) = step(&input(past, 0.0, &[], &scan), &params, &mut state);
        assert_eq!((t.mode, t.leave), (Mode::ToGoal, Some(past)));
    }

    #[test]
    fn meeting_the_hit_point_again_ends_it() {
        let scan = crate::sensing::Scan::around_origin(vec![10.0; 360]);
        let params = PlannerParams::default();
        let mut state = Bug2State::default();
        let wall = super::super::tests::wall_across(0.3, 1.0, 0.1);
        step(&input(Vec2::ZERO, 0.0, &wall, &scan), &params, &mut state);
        assert_eq!(state.mode, Mode::Following);
        // Round the obstacle (off the m-line) and back to H.
        step(
            &input(Vec2::new(0.0, 1.0), 0.0, &wall, &scan),
            &params,
            &mut state,
        );
        let (c, t) = step(
            &input(Vec2::new(0.0, 0.1), 0.0, &wall, &scan),
            &params,
            &mut state,
        );
        assert!(t.unreachable && c.is_none());
    }
}
