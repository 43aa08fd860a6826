//! Local planners: DPNA (the paper, section III) and DPNA-GA (ref. \[17\], the baseline).
//!
//! Both share one displacement pipeline: scan -> delimiting polygon DP (eq. 3-4) -> virtual
//! polygon r_pv and obstacle points u^O (eq. 5-6) -> candidate points in the r_d disk (eq. 7-8)
//! evaluated by F (eq. 9-14, read as in DESIGN.md section 4) -> local objective u_lo(m). They
//! differ only in how candidates are produced: DPNA evaluates N fixed sample points, DPNA-GA
//! evolves a population. Each call returns a full [`Displacement`] record.

mod dpna;
pub mod eval;
mod ga;

pub use eval::{Evaluator, SafetyTable, Terms};

use crate::sensing::Scan;
use crate::world::{PlannerParams, RobotParams};
use glam::Vec2;
use serde::Serialize;

/// Which planner picks the local objective.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum PlannerKind {
    /// The paper's planner: N candidates, the smallest F wins.
    #[default]
    Dpna,
    /// The genetic-algorithm baseline of ref. \[17\].
    DpnaGa,
}

impl PlannerKind {
    /// The name used on the command line and in JSON (`dpna`, `dpna-ga`).
    pub fn name(self) -> &'static str {
        match self {
            PlannerKind::Dpna => "dpna",
            PlannerKind::DpnaGa => "dpna-ga",
        }
    }

    /// Parses `dpna` / `dpna-ga`.
    pub fn parse(s: &str) -> Option<Self> {
        match s {
            "dpna" => Some(PlannerKind::Dpna),
            "dpna-ga" | "ga" => Some(PlannerKind::DpnaGa),
            _ => None,
        }
    }
}

/// One evaluated candidate point u_j(m) with every term of F.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Candidate {
    /// u_j(m).
    pub point: Vec2,
    /// The terms of F_j and F_j itself.
    pub terms: Terms,
}

/// What the genetic algorithm did in one displacement (DPNA-GA only).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct GaTrace {
    /// The population of each generation (generation 0 is the initial one), as indices into
    /// [`Displacement::candidates`].
    pub generations: Vec<Vec<u32>>,
    /// Best finite F in each generation (infinite when none is finite).
    pub best_f: Vec<f32>,
}

/// How a displacement's motion ended (filled in by the simulation).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum MotionEnd {
    /// Not driven (the run ended at this displacement: stuck, or the goal was already reached).
    #[default]
    NotDriven,
    /// Reached u_lo(m) within xi.
    Arrived,
    /// Stopped early because a moving obstacle came within the safety distance; a new
    /// displacement was planned from there.
    Replanned,
    /// The controller's time budget ran out before reaching within xi.
    Timeout,
    /// No candidate was safe, but a moving obstacle may clear the way: the robot held its
    /// position for a moment and scanned again.
    Waited,
}

/// The full record of displacement m: everything the planner saw and decided.
#[derive(Debug, Clone, PartialEq)]
pub struct Displacement {
    /// m.
    pub index: usize,
    /// Time of the scan, s.
    pub time: f64,
    /// u_R(m), where the scan was taken.
    pub position: Vec2,
    /// Robot heading alpha at the scan, radians.
    pub heading: f32,
    /// The goal u^of the evaluation used (the current one of `goals`).
    pub goal: Vec2,
    /// Index of that goal in the world's goal list.
    pub goal_index: usize,
    /// The scan (eq. 3): s_k for each of the K rays; its DP points are the DP (eq. 4).
    pub scan: Scan,
    /// r_pv = d_max (1 - epsilon).
    pub virtual_radius: f32,
    /// u^O(m): DP points within r_pv (eq. 5-6). L = its length.
    pub obstacle_points: Vec<Vec2>,
    /// r_d actually used (grows under the escape rule).
    pub search_radius: f32,
    /// How many times the escape rule grew r_d and N in this displacement.
    pub escape_steps: u32,
    /// u_R(l), l < m, of the current goal leg: the centres of the C penalty (eq. 14).
    pub earlier_positions: Vec<Vec2>,
    /// Every evaluated candidate (DPNA: the N samples, then the goal if within r_d;
    /// DPNA-GA: every individual evaluated).
    pub candidates: Vec<Candidate>,
    /// Index of u_lo(m) in `candidates`, None when every F is infinite (stuck).
    pub chosen: Option<usize>,
    /// The safety table the B term used (also drawn by the evaluation-field shader).
    pub safety: SafetyTable,
    /// The GA's generations (DPNA-GA only).
    pub ga: Option<GaTrace>,
    /// Planner wall-clock time for this displacement, s.
    pub planning_time_s: f64,
    /// How the motion towards u_lo(m) ended.
    pub motion_end: MotionEnd,
    /// Where the robot stopped: u_R(m+1).
    pub arrival: Option<Vec2>,
}

impl Displacement {
    /// u_lo(m), the chosen local objective.
    pub fn local_objective(&self) -> Option<Vec2> {
        self.chosen.map(|i| self.candidates[i].point)
    }

    /// The chosen candidate.
    pub fn chosen_candidate(&self) -> Option<&Candidate> {
        self.chosen.map(|i| &self.candidates[i])
    }

    /// L, the number of obstacle points.
    pub fn obstacle_count(&self) -> usize {
        self.obstacle_points.len()
    }
}

/// What a planner needs to plan displacement m.
#[derive(Debug, Clone)]
pub struct PlanInput<'a> {
    /// m.
    pub index: usize,
    /// Scan time, s.
    pub time: f64,
    /// Robot heading at the scan, radians.
    pub heading: f32,
    /// Current goal u^of.
    pub goal: Vec2,
    /// Its index in the goal list.
    pub goal_index: usize,
    /// u_R(l), l < m, of the current leg.
    pub earlier_positions: &'a [Vec2],
    /// The scan taken at u_R(m).
    pub scan: Scan,
}

/// Plans one displacement with `kind`: evaluates candidates and picks u_lo(m).
///
/// Escape rule (beyond the paper, DESIGN.md section 4): when every safe candidate is a revisit
/// (C = T), r_d and N grow by 1.5x (r_d at most r_pv) up to `escape_growth` times.
/// Goal in reach: when the goal lies within r_d and its F is finite (inside the DP, safe
/// segment), it is chosen: the run ends there.
pub fn plan(
    kind: PlannerKind,
    input: PlanInput<'_>,
    params: &PlannerParams,
    robot: &RobotParams,
) -> Displacement {
    let started = web_time::Instant::now();
    let r_pv = params.virtual_radius();
    let obstacle_points = input.scan.obstacle_points(r_pv);
    let mut r_d = params.search_radius;
    let mut n = params.candidates as usize;
    let mut steps = 0;
    let (evaluator, candidates, chosen, ga) = loop {
        let evaluator = Evaluator::new(
            &input.scan,
            &obstacle_points,
            input.goal,
            input.earlier_positions,
            params,
            robot,
            r_d,
        );
        let (candidates, chosen, ga) = match kind {
            PlannerKind::Dpna => {
                let (c, i) = dpna::choose(&evaluator, n, params, input.index);
                (c, i, None)
            }
            PlannerKind::DpnaGa => {
                let (c, i, trace) = ga::choose(&evaluator, params, input.index);
                (c, i, Some(trace))
            }
        };
        // Goal in reach: when the goal is a candidate with finite F, it is the local objective.
        let goal_pick = candidates
            .iter()
            .position(|c| c.point == input.goal && c.terms.f.is_finite());
        let chosen = goal_pick.or(chosen);
        let all_revisits = chosen.is_some_and(|i| candidates[i].terms.revisited);
        if all_revisits && steps < params.escape_growth && r_d < r_pv {
            steps += 1;
            r_d = (r_d * 1.5).min(r_pv);
            n = n * 3 / 2;
            continue;
        }
        break (evaluator, candidates, chosen, ga);
    };
    Displacement {
        index: input.index,
        time: input.time,
        position: input.scan.origin,
        heading: input.heading,
        goal: input.goal,
        goal_index: input.goal_index,
        virtual_radius: r_pv,
        obstacle_points,
        search_radius: r_d,
        escape_steps: steps,
        earlier_positions: input.earlier_positions.to_vec(),
        candidates,
        chosen,
        safety: evaluator.into_safety(),
        ga,
        planning_time_s: started.elapsed().as_secs_f64(),
        motion_end: MotionEnd::NotDriven,
        arrival: None,
        scan: input.scan,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A scan at the origin that sees `range` in every direction except a wall `wall` ahead
    /// (rays within 20 degrees of +x), K = 360 (the body check's corner allowance 2 r gamma
    /// is then small: 0.1 at the wall).
    fn scan(range: f32, wall: Option<f32>) -> Scan {
        Scan::around_origin(
            (0..360)
                .map(|i| {
                    let a = (i as f32).to_radians();
                    match wall {
                        Some(w) if a.cos() > 20.0f32.to_radians().cos() => w / a.cos(),
                        _ => range,
                    }
                })
                .collect(),
        )
    }

    fn plan_with(
        scan: Scan,
        goal: Vec2,
        earlier: &[Vec2],
        params: &PlannerParams,
        kind: PlannerKind,
    ) -> Displacement {
        let robot = RobotParams {
            radius: 0.5,
            ..Default::default()
        };
        let input = PlanInput {
            index: 3,
            time: 0.0,
            heading: 0.0,
            goal,
            goal_index: 0,
            earlier_positions: earlier,
            scan,
        };
        plan(kind, input, params, &robot)
    }

    fn params(r_d: f32, n: u32, escape_growth: u32) -> PlannerParams {
        PlannerParams {
            search_radius: r_d,
            candidates: n,
            escape_growth,
            ..Default::default()
        }
    }

    #[test]
    fn the_goal_in_reach_wins_even_where_another_point_has_a_smaller_f() {
        // The goal sits 0.8 in front of a wall at 3: its repulsion is 1/0.8 = 1.25, and points
        // a little back from it have a smaller F (at (1.9, 0): 0.3 + 1/1.1 = 1.21), since the
        // repulsion falls faster than d_of grows while d_O < 1.
        let goal = Vec2::new(2.2, 0.0);
        for kind in [PlannerKind::Dpna, PlannerKind::DpnaGa] {
            let d = plan_with(scan(10.0, Some(3.0)), goal, &[], &params(2.5, 500, 3), kind);
            let chosen = d.chosen.expect("the goal is safe");
            assert_eq!(d.candidates[chosen].point, goal, "{kind:?}");
            let best = dpna::best_index(&d.candidates).unwrap();
            assert!(
                d.candidates[best].terms.f < d.candidates[chosen].terms.f,
                "{kind:?}: the goal must not be the argmin here, or this test shows nothing"
            );
        }
    }

    #[test]
    fn without_the_goal_in_reach_the_argmin_of_f_wins() {
        let goal = Vec2::new(20.0, 5.0);
        for kind in [PlannerKind::Dpna, PlannerKind::DpnaGa] {
            let d = plan_with(scan(10.0, Some(3.0)), goal, &[], &params(2.0, 500, 3), kind);
            let chosen = d.chosen.unwrap();
            let f = d.candidates[chosen].terms.f;
            assert!(d.candidates.iter().all(|c| c.terms.f >= f), "{kind:?}");
            assert_eq!(d.escape_steps, 0);
        }
    }

    #[test]
    fn the_escape_rule_grows_r_d_and_n_by_half_until_a_point_is_new() {
        // One earlier position at the robot: every point within r_d = 2 of it is a revisit
        // (the revisit radius is the file's r_d, 2). Growing once to r_d = 3 finds new ground.
        let goal = Vec2::new(100.0, 0.0);
        let here = [Vec2::ZERO];
        let d = plan_with(
            scan(10.0, None),
            goal,
            &here,
            &params(2.0, 400, 3),
            PlannerKind::Dpna,
        );
        assert_eq!(d.escape_steps, 1);
        assert_eq!(d.search_radius, 3.0);
        assert_eq!(d.candidates.len(), 600, "N x 1.5");
        let chosen = d.chosen_candidate().unwrap();
        assert!(!chosen.terms.revisited);
        assert!(chosen.point.length() > 2.0);
        // Switched off, the same displacement keeps r_d and picks a revisit.
        let off = plan_with(
            scan(10.0, None),
            goal,
            &here,
            &params(2.0, 400, 0),
            PlannerKind::Dpna,
        );
        assert_eq!((off.escape_steps, off.search_radius), (0, 2.0));
        assert_eq!(off.candidates.len(), 400);
        assert!(off.chosen_candidate().unwrap().terms.revisited);
    }

    #[test]
    fn the_escape_rule_stops_at_its_limit_and_at_r_pv() {
        // Earlier positions fill the disk of radius 8 around the robot: every point within
        // r_pv = 9 is a revisit.
        let mut earlier = Vec::new();
        for i in -8..=8 {
            for j in -8..=8 {
                let p = Vec2::new(i as f32, j as f32);
                if p.length() <= 8.0 {
                    earlier.push(p);
                }
            }
        }
        let goal = Vec2::new(100.0, 0.0);
        // Two steps allowed: 2 -> 3 -> 4.5, N 400 -> 600 -> 900, and still a revisit.
        let d = plan_with(
            scan(10.0, None),
            goal,
            &earlier,
            &params(2.0, 400, 2),
            PlannerKind::Dpna,
        );
        assert_eq!((d.escape_steps, d.search_radius), (2, 4.5));
        assert_eq!(d.candidates.len(), 900);
        assert!(d.chosen_candidate().unwrap().terms.revisited);
        // Ten allowed: r_d stops growing at r_pv = 9 (2, 3, 4.5, 6.75, 9).
        let d = plan_with(
            scan(10.0, None),
            goal,
            &earlier,
            &params(2.0, 400, 10),
            PlannerKind::Dpna,
        );
        assert_eq!((d.escape_steps, d.search_radius), (4, 9.0));
        assert_eq!(d.candidates.len(), 400 * 3 / 2 * 3 / 2 * 3 / 2 * 3 / 2);
    }

    #[test]
    fn nothing_safe_means_no_objective() {
        // Walls at 0.4 all around a robot of radius 0.5: no segment keeps the body clear.
        let d = plan_with(
            scan(0.4, None),
            Vec2::new(5.0, 0.0),
            &[],
            &params(2.0, 300, 3),
            PlannerKind::Dpna,
        );
        assert_eq!(d.chosen, None);
        assert!(d.candidates.iter().all(|c| c.terms.f.is_infinite()));
    }
}
