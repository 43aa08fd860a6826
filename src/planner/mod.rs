//! Local planners: DPNA (the paper, section III) and DPNA-GA (ref. \[17\], the baseline), and
//! the classic reactive planners a lecture compares them with ([`classic`]).
//!
//! Both share one displacement pipeline: scan -> delimiting polygon DP (eq. 3-4) -> virtual
//! polygon r_pv and obstacle points u^O (eq. 5-6) -> candidate points in the r_d disk (eq. 7-8)
//! evaluated by F (eq. 9-14, read as in DESIGN.md section 4) -> local objective u_lo(m). They
//! differ only in how candidates are produced: DPNA evaluates N fixed sample points, DPNA-GA
//! evolves a population. Each call returns a full [`Displacement`] record.

pub mod classic;
mod dpna;
pub mod eval;
mod ga;
mod heap;
pub mod memory;
pub mod moving;

pub use eval::{Evaluator, SafetyTable, Terms};
pub use moving::{Evasion, MoverCheck, SensedMover};

use crate::control::ReferenceLimits;
use crate::sensing::Scan;
use crate::world::{PlannerParams, RobotParams};
use glam::Vec2;
use heap::SmallestFirst;
use serde::Serialize;
use std::collections::BinaryHeap;

/// Which planner picks the local objective (or, for the classics, the command).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum PlannerKind {
    /// The paper's planner: N candidates, the smallest F wins.
    #[default]
    Dpna,
    /// The genetic-algorithm baseline of ref. \[17\].
    DpnaGa,
    /// The artificial potential field ([`classic::apf`]).
    Apf,
    /// The vector field histogram ([`classic::vfh`]).
    Vfh,
    /// The dynamic window approach ([`classic::dwa`]).
    Dwa,
    /// Bug2 ([`classic::bug2`]).
    Bug2,
}

impl PlannerKind {
    /// Every planner, in the order the bench and the app list them.
    pub const ALL: [PlannerKind; 6] = [
        PlannerKind::Dpna,
        PlannerKind::DpnaGa,
        PlannerKind::Apf,
        PlannerKind::Vfh,
        PlannerKind::Dwa,
        PlannerKind::Bug2,
    ];

    /// The name used on the command line and in JSON (`dpna`, `dpna-ga`, `apf`, `vfh`, `dwa`,
    /// `bug2`).
    pub fn name(self) -> &'static str {
        match self {
            PlannerKind::Dpna => "dpna",
            PlannerKind::DpnaGa => "dpna-ga",
            PlannerKind::Apf => "apf",
            PlannerKind::Vfh => "vfh",
            PlannerKind::Dwa => "dwa",
            PlannerKind::Bug2 => "bug2",
        }
    }

    /// The name on screen ("DPNA-GA", "APF").
    pub fn label(self) -> &'static str {
        match self {
            PlannerKind::Dpna => "DPNA",
            PlannerKind::DpnaGa => "DPNA-GA",
            PlannerKind::Apf => "APF",
            PlannerKind::Vfh => "VFH",
            PlannerKind::Dwa => "DWA",
            PlannerKind::Bug2 => "Bug2",
        }
    }

    /// Parses a [`Self::name`] (`ga` also stands for `dpna-ga`).
    pub fn parse(s: &str) -> Option<Self> {
        if s == "ga" {
            return Some(PlannerKind::DpnaGa);
        }
        Self::ALL.into_iter().find(|k| k.name() == s)
    }

    /// The classic planner this is, None for DPNA and DPNA-GA.
    pub fn classic(self) -> Option<classic::Classic> {
        match self {
            PlannerKind::Dpna | PlannerKind::DpnaGa => None,
            PlannerKind::Apf => Some(classic::Classic::Apf),
            PlannerKind::Vfh => Some(classic::Classic::Vfh),
            PlannerKind::Dwa => Some(classic::Classic::Dwa),
            PlannerKind::Bug2 => Some(classic::Classic::Bug2),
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
    /// The body touched an obstacle: the run ended there ([`crate::sim::Contact`]).
    Collided,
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
    /// When the leg routes through the map ([`memory`]): the route from u_R(m) to the goal
    /// along d_route, as the planner saw it (empty otherwise, and when the map has no way).
    pub route: Vec<Vec2>,
    /// Whether F's attraction was d_route (the leg routes), not d^of.
    pub routed: bool,
    /// u_R(l), l < m, of the current goal leg: the centres of the C penalty (eq. 14).
    pub earlier_positions: Vec<Vec2>,
    /// Every evaluated candidate (DPNA: the N samples, then the goal if within r_d;
    /// DPNA-GA: every individual evaluated, or, when a mover threatens the robot where it
    /// stands, DPNA's, which the evasion ranks for both planners).
    pub candidates: Vec<Candidate>,
    /// Index of u_lo(m) in `candidates`, None when every F is infinite (stuck).
    pub chosen: Option<usize>,
    /// The safety table the B term used (also drawn by the evaluation-field shader).
    pub safety: SafetyTable,
    /// The GA's generations (DPNA-GA only, and not in an evasion: no GA runs there).
    pub ga: Option<GaTrace>,
    /// Planner wall-clock time for this displacement, s (in a simulation, with the map's
    /// upkeep and route, [`memory`], and a first plan that found the robot trapped).
    pub planning_time_s: f64,
    /// The moving obstacles sensed at the scan (where they were, how fast they went).
    pub movers: Vec<SensedMover>,
    /// How far ahead the movers were predicted, s (0: none was near).
    pub prediction_horizon: f32,
    /// The limits of the reference the robot drives to u_lo(m) by: the stop mode's, or
    /// faster ones when a mover threatens it where it stands ([`moving::evasion_limits`]).
    pub limits: ReferenceLimits,
    /// How long the robot waits where it stands for a mover to pass, s, when it waits
    /// ([`Evasion::Waited`]; 0 otherwise).
    pub wait_s: f32,
    /// What the planner did about a mover threatening the robot where it stood.
    pub evasion: Evasion,
    /// How the motion towards u_lo(m) ended.
    pub motion_end: MotionEnd,
    /// Where the robot stopped: u_R(m+1) (in continuous motion: where it was when the
    /// displacement's reference ended, in the arc through u_lo(m)).
    pub arrival: Option<Vec2>,
    /// Where the robot was when the scan of this plan was taken, when that is not u_R(m):
    /// continuous motion plans displacement m from u_lo(m-1) while the robot drives there
    /// (the scan is [`crate::sensing::Scan::seen_from`] u_R(m)). None: planned at u_R(m).
    pub planned_from: Option<Vec2>,
    /// A classic planner's control period ([`classic`]): its command and internals. Its
    /// local objective (the one candidate) is where the commanded arc ends.
    pub classic: Option<classic::ClassicStep>,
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
    /// Whether it is the last goal: the run ends there, so the motion to it is checked against
    /// the movers without the stay after it ([`MoverCheck::ending_at`]).
    pub last_goal: bool,
    /// u_R(l), l < m, of the current leg.
    pub earlier_positions: &'a [Vec2],
    /// The scan taken at u_R(m).
    pub scan: Scan,
    /// The moving obstacles sensed at the scan.
    pub movers: &'a [SensedMover],
    /// How the robot will move to the chosen point (the same reference the simulation
    /// drives): what a candidate's motion is checked against the movers by.
    pub limits: ReferenceLimits,
    /// The map's distance to the goal when the leg routes ([`memory`]; None: d^of).
    pub route: Option<std::sync::Arc<memory::Route>>,
    /// u^O when `scan` is a scan seen from another point than where it was taken
    /// ([`crate::sensing::Scan::seen_from`]): the surfaces that scan hit, within r_pv of
    /// u_R. The edges of its shadows bound the DP seen from here (B's body check keeps the
    /// body inside, as in every scan) but are no obstacle points. None: the DP points within
    /// r_pv (eq. 5-6).
    pub obstacle_points: Option<Vec<Vec2>>,
}

/// Plans one displacement with `kind`: evaluates candidates and picks u_lo(m).
///
/// Escape rule (beyond the paper, DESIGN.md section 4): when every safe candidate is a revisit
/// (C = T), r_d and N grow by 1.5x (r_d at most r_pv) up to `escape_growth` times; when a
/// moving obstacle corners the robot ([`Evasion::NothingSafe`]), to the last of those steps at
/// once (each step between would be a whole evaluation, every candidate checked).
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
    let obstacle_points = input
        .obstacle_points
        .clone()
        .unwrap_or_else(|| input.scan.obstacle_points(r_pv));
    let mut r_d = params.search_radius;
    let mut n = params.candidates as usize;
    let mut steps = 0;
    // A mover threatening the robot where it stands: it leaves faster than it cruises.
    let margin = eval::MOVER_MARGIN * robot.radius;
    let threatened = !input.movers.is_empty()
        && MoverCheck::new(
            input.movers,
            input.scan.origin,
            input.heading,
            input.limits,
            robot.radius,
            r_d,
        )
        .standing_clearance()
            < margin;
    let limits = if threatened {
        moving::evasion_limits(input.limits, robot.max_wheel_speed)
    } else {
        input.limits
    };
    let (evaluator, candidates, chosen, ga, evasion) = loop {
        let evaluator = Evaluator::new(
            &input.scan,
            &obstacle_points,
            input.goal,
            input.earlier_positions,
            params,
            robot,
            r_d,
        )
        .with_movers(
            MoverCheck::new(
                input.movers,
                input.scan.origin,
                input.heading,
                limits,
                robot.radius,
                r_d,
            )
            .ending_at(input.last_goal.then_some(input.goal))
            // B asks only whether a motion keeps the margin; the evasion finds the exact
            // gaps of the candidates it ranks.
            .deciding(margin),
        )
        .with_route(input.route.clone());
        // A mover reaches the robot where it stands, within this round's stay.
        let threatened_here = evaluator
            .movers()
            .is_some_and(|check| check.standing_clearance() < margin);
        // An evasion ranks by the predicted gap, not by F: DPNA-GA's too ranks DPNA's N
        // samples over the whole disk, with no GA run (its population would gather where F
        // is least, in a coming mover's way, and every individual's check costs a sweep).
        let evolves = kind == PlannerKind::DpnaGa && !threatened_here;
        // The evasion has its candidates ranked by their gaps already (over those clear of
        // static obstacles, which in the printed reading are not all that F leaves).
        let ranked_by_gap = threatened_here && params.reading != crate::world::Reading::Paper;
        let (mut candidates, chosen, ga) = if evolves {
            let (c, i, trace) = ga::choose(&evaluator, params, input.index);
            (c, i, Some(trace))
        } else {
            // The classics command a motion per period ([`classic::step`], driven by the
            // simulation); asked for candidates, they get DPNA's. An evasion ranks every
            // candidate by its gap; otherwise argmin F is all that is asked, and the check
            // can stop at the first safe one.
            let checking = if threatened_here {
                dpna::Checking::Every
            } else {
                dpna::Checking::InOrderOfF
            };
            let (c, i) = dpna::choose(&evaluator, n, params, input.index, checking);
            (c, i, None)
        };
        // Goal in reach: when the goal is a candidate with finite F, it is the local objective
        // (not in the printed reading, where argmin F decides).
        let printed = params.reading == crate::world::Reading::Paper;
        let goal_pick = candidates
            .iter()
            .position(|c| !printed && c.point == input.goal && c.terms.f.is_finite());
        let chosen = goal_pick.or(chosen);
        // The escape rule is ours: the printed reading has none.
        let room_to_grow = |steps: u32, r_d: f32| steps < params.escape_growth && r_d < r_pv;
        let may_grow = !printed && room_to_grow(steps, r_d);
        // Nothing safe within r_d from a mover coming ([`Evasion::NothingSafe`]): look
        // farther too, without ranking what is not safe here.
        let cornered = threatened_here && candidates.iter().all(|c| !c.terms.f.is_finite());
        let (chosen, evasion) = if cornered && may_grow {
            (chosen, Evasion::NothingSafe)
        } else {
            evade(
                &evaluator,
                &mut candidates,
                chosen,
                ranked_by_gap,
                input.goal,
                robot,
            )
        };
        let all_revisits = chosen.is_some_and(|i| candidates[i].terms.revisited);
        if may_grow && (all_revisits || cornered) {
            // One step; cornered, to the last step at once.
            loop {
                steps += 1;
                r_d = (r_d * 1.5).min(r_pv);
                n = n * 3 / 2;
                if !(cornered && room_to_grow(steps, r_d)) {
                    break;
                }
            }
            continue;
        }
        break (evaluator, candidates, chosen, ga, evasion);
    };
    let (chosen, evasion, wait_s) = wait_for_movers(
        &evaluator,
        &candidates,
        (chosen, evasion),
        input.goal,
        r_d,
        robot,
    );
    let prediction_horizon = evaluator.movers().map_or(0.0, MoverCheck::horizon);
    let route = evaluator
        .route()
        .map_or_else(Vec::new, |r| r.path_from(input.scan.origin));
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
        route,
        routed: input.route.is_some(),
        earlier_positions: input.earlier_positions.to_vec(),
        candidates,
        chosen,
        safety: evaluator.into_safety(),
        ga,
        planning_time_s: started.elapsed().as_secs_f64(),
        movers: input.movers.to_vec(),
        prediction_horizon,
        wait_s,
        limits,
        evasion,
        motion_end: MotionEnd::NotDriven,
        arrival: None,
        planned_from: None,
        classic: None,
        scan: input.scan,
    }
}

/// Evasion (beyond the paper): when a moving obstacle is predicted to reach the robot where
/// it stands, standing still is not safe. Unless the goal itself is a safe choice, the
/// candidate whose motion keeps the largest predicted gap to every mover wins, wherever the
/// goal is; when no candidate is safe at all, the goal if its motion is predicted to touch no
/// mover (only to come within the margin), else among those clear of static obstacles the one
/// of largest predicted gap (then latest contact) is driven to (the record says so); when even
/// that one is predicted to meet a mover, they are ranked again with the stay after each motion
/// only as long as the next turn on the spot can take ([`MoverCheck::flight`]). Otherwise
/// `chosen` stands. The gaps it ranks by are found exactly first (the evaluator only decides
/// whether they keep the margin), unless `ranked`: the choice ranked the candidates clear of
/// static obstacles by their gaps already ([`dpna::Checking::Every`]).
fn evade(
    evaluator: &Evaluator,
    candidates: &mut [Candidate],
    chosen: Option<usize>,
    ranked: bool,
    goal: Vec2,
    robot: &RobotParams,
) -> (Option<usize>, Evasion) {
    let Some(check) = evaluator.movers() else {
        return (chosen, Evasion::None);
    };
    if check.standing_clearance() >= eval::MOVER_MARGIN * robot.radius {
        return (chosen, Evasion::None);
    }
    if let Some(i) = chosen
        && candidates[i].point == goal
        && candidates[i].terms.f.is_finite()
    {
        return (chosen, Evasion::None);
    }
    // B only decided which side of the margin each gap is on: the gaps the evasion ranks by
    // are found again, the safe candidates' or, when none is safe, those of the candidates
    // clear of static obstacles.
    let static_clear = |t: &Terms| !t.outside_dp && !t.unsafe_path;
    let finite = |t: &Terms| t.f.is_finite();
    // Safe ones: the largest predicted gap.
    if candidates.iter().any(|c| finite(&c.terms)) {
        if !ranked {
            find_gaps(check, candidates, &finite, goal);
        }
        let best = best_by(candidates, &finite, &|t| (t.mover_clearance, 0.0));
        return (best, Evasion::Evaded);
    }
    // None keeps the margin: the goal, if its motion is predicted clear of contact, ends the
    // run there (no stay after it to keep clear); else the largest gap, then the latest
    // predicted contact (time to act again).
    if !ranked {
        find_gaps(check, candidates, &static_clear, goal);
    }
    let goal_clear = candidates.iter().position(|c| {
        c.point == goal && static_clear(&c.terms) && c.terms.time_to_contact.is_infinite()
    });
    let flee = |candidates: &[Candidate]| {
        best_by(candidates, &static_clear, &|t| {
            (t.mover_clearance, t.time_to_contact)
        })
    };
    let mut fleeing = flee(candidates);
    // Even the best way out meets a mover within its motion and the stay of a whole
    // displacement: the flight ranks by the next turn's stay ([`MoverCheck::flight`]).
    if goal_clear.is_none() && fleeing.is_some_and(|i| candidates[i].terms.mover_clearance < 0.0) {
        find_gaps(&check.flight(), candidates, &static_clear, goal);
        fleeing = flee(candidates);
    }
    (goal_clear.or(fleeing).or(chosen), Evasion::NothingSafe)
}

/// How [`find_gaps`] found a candidate's predicted gap.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum GapFound {
    /// Not ranked: as B found it.
    NotRanked,
    /// Exactly, and the time to contact.
    Exact,
    /// Only a gap the motion comes to, below the largest found: it cannot win.
    Below,
}

/// The predicted gaps and times to contact of the candidates `ranked` picks, for a ranking
/// by the largest gap: exact where the candidate can still win, the goal's always (its time
/// to contact decides whether it ends the run). A branch and bound: the candidates in order
/// of an upper bound on their gap ([`MoverCheck::gap_bound`]), largest first; one whose
/// motion comes below the largest gap found so far cannot win
/// ([`MoverCheck::predict_unless_below`] stops there), and once the bound is below it
/// neither can any that follows (its gap is then the bound: one the motion comes to).
/// Returns how each candidate's gap was found.
fn find_gaps(
    check: &MoverCheck,
    candidates: &mut [Candidate],
    ranked: &dyn Fn(&Terms) -> bool,
    goal: Vec2,
) -> Vec<GapFound> {
    let mut how = vec![GapFound::NotRanked; candidates.len()];
    let mut largest = f32::NEG_INFINITY;
    // Largest bound first (the bound negated), ties by the lowest index; popped only as far
    // as the ranking goes (no sort of the many it skips).
    let mut order: BinaryHeap<SmallestFirst> = BinaryHeap::new();
    for (i, c) in candidates.iter_mut().enumerate() {
        if !ranked(&c.terms) {
            continue;
        }
        if c.point == goal {
            let found = check.predict_exact(c.point);
            largest = largest.max(found.clearance);
            c.terms.mover_clearance = found.clearance;
            c.terms.time_to_contact = found.time_to_contact;
            how[i] = GapFound::Exact;
        } else {
            order.push(SmallestFirst(-check.gap_bound(c.point), i));
        }
    }
    while let Some(SmallestFirst(negated, i)) = order.pop() {
        let c = &mut candidates[i];
        let bound = -negated;
        // A touch of room for the rounding between the bound and the sweep.
        if bound + 1e-4 < largest {
            // Neither this one nor any after it can win.
            for SmallestFirst(negated, i) in
                std::iter::once(SmallestFirst(negated, i)).chain(order.drain())
            {
                candidates[i].terms.mover_clearance = -negated;
                candidates[i].terms.time_to_contact = f32::INFINITY;
                how[i] = GapFound::Below;
            }
            break;
        }
        let found = check.predict_unless_below(c.point, largest);
        how[i] = if found.clearance >= largest {
            GapFound::Exact
        } else {
            GapFound::Below
        };
        largest = largest.max(found.clearance);
        c.terms.mover_clearance = found.clearance;
        c.terms.time_to_contact = found.time_to_contact;
    }
    how
}

/// Among the candidates `ok` picks, the largest `key`, then the smallest F; the first of
/// equals (the GA evaluates a point more than once).
fn best_by(
    candidates: &[Candidate],
    ok: &dyn Fn(&Terms) -> bool,
    key: &dyn Fn(&Terms) -> (f32, f32),
) -> Option<usize> {
    let mut best: Option<usize> = None;
    for (i, c) in candidates.iter().enumerate().filter(|(_, c)| ok(&c.terms)) {
        let better = best.is_none_or(|b| {
            let (k, kb) = (key(&c.terms), key(&candidates[b].terms));
            k > kb || (k == kb && c.terms.f < candidates[b].terms.f)
        });
        if better {
            best = Some(i);
        }
    }
    best
}

/// Waiting (beyond the paper): where the robot stands clear of every mover and a mover rules
/// out a candidate nearer the goal (of those checked: DPNA checks in order of F, so one
/// that would have beaten the choice), a safe choice must bring the robot at least r_d/4 nearer
/// (or be the goal); else the robot waits where it stands (no local objective,
/// [`Evasion::Waited`]) until the best ruled-out candidate (least finite part of F) is
/// predicted clear, [`MoverCheck::wait_before`], and scans again: a mover's blockade passes,
/// while steps round it creep, lead away and leave revisits that push the robot farther off
/// later. When the safe choice does bring it nearer, it stands ([`Evasion::Detoured`]); so it
/// does when every mover near stands still (a `once` path's end): that blockade never passes.
/// Returns the choice, the evasion and the wait, s (0 when it does not wait).
fn wait_for_movers(
    evaluator: &Evaluator,
    candidates: &[Candidate],
    (chosen, evasion): (Option<usize>, Evasion),
    goal: Vec2,
    r_d: f32,
    robot: &RobotParams,
) -> (Option<usize>, Evasion, f32) {
    let Some(check) = evaluator.movers() else {
        return (chosen, evasion, 0.0);
    };
    let margin = eval::MOVER_MARGIN * robot.radius;
    if evasion != Evasion::None || check.standing_clearance() < margin {
        return (chosen, evasion, 0.0);
    }
    // The attraction where the robot stands (its motion is not what is asked).
    let here = evaluator
        .evaluate_static(evaluator.origin(), 0.0, 0.0)
        .attraction();
    let progress = chosen.is_some_and(|i| {
        let c = &candidates[i];
        c.point == goal || here - c.terms.attraction() >= r_d / 4.0
    });
    let finite_part = |t: &eval::Terms| t.attraction() + t.repulsion + t.revisit;
    let blocked = candidates
        .iter()
        .filter(|c| {
            let t = &c.terms;
            t.moving_conflict() && !t.outside_dp && !t.unsafe_path && t.attraction() < here
        })
        .min_by(|a, b| finite_part(&a.terms).total_cmp(&finite_part(&b.terms)));
    match blocked {
        // Movers that stand still (a `once` path's end) do not pass: a wait for them never
        // ends, so the robot takes its safe choice round them.
        Some(_) if !progress && check.all_standing() && chosen.is_some() => {
            (chosen, Evasion::Detoured, 0.0)
        }
        Some(best) if !progress => {
            let wait = check.wait_before(best.point, margin);
            (None, Evasion::Waited, wait.unwrap_or(check.stay()))
        }
        Some(_) => (chosen, Evasion::Detoured, 0.0),
        None => (chosen, evasion, 0.0),
    }
}

/// What decided displacement m's choice, the first rule that applies: what the Teach tab and
/// the inspector say beside the chosen point and the candidate it beat ([`decision`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum DecidedBy {
    /// No candidate had a finite F: nothing was safe.
    NothingSafe,
    /// A moving obstacle threatened the robot where it stood: the evasion chose.
    Evasion,
    /// A moving obstacle blocked the way nearer the goal: the robot waited, no objective
    /// ([`Evasion::Waited`]).
    MoverWait,
    /// The goal lay within r_d and was safe: it was chosen, whatever F elsewhere.
    GoalInReach,
    /// Every safe point within the file's r_d was a revisit: the escape rule grew r_d and N.
    EscapeRule,
    /// The leg routes through the map: d_route, not d^of, is F's attraction.
    Route,
    /// A safe revisit would have won but for its revisit penalty alpha*C.
    RevisitPenalty,
    /// A safe point nearer the goal lost on its repulsion alpha/d^O.
    Repulsion,
    /// Every point nearer the goal had B = inf (outside the DP, an unsafe path, a mover).
    Blocked,
    /// The chosen point is the nearest to the goal of all.
    Attraction,
}

impl DecidedBy {
    /// A few words for the inspector ("the revisit penalty").
    pub fn label(self) -> &'static str {
        match self {
            DecidedBy::NothingSafe => "nothing was safe",
            DecidedBy::Evasion => "the evasion from a mover",
            DecidedBy::MoverWait => "the wait for a mover",
            DecidedBy::GoalInReach => "the goal in reach",
            DecidedBy::EscapeRule => "the escape rule",
            DecidedBy::Route => "the route through the map",
            DecidedBy::RevisitPenalty => "the revisit penalty",
            DecidedBy::Repulsion => "the repulsion",
            DecidedBy::Blocked => "B (points nearer the goal blocked)",
            DecidedBy::Attraction => "the attraction",
        }
    }
}

/// The choice at `d` explained: the candidate that would have won but for the rule that
/// decided (the best revisit without its penalty, the safe point nearest the goal, the
/// nearest blocked one, else the best other F; None when there is none) and that rule.
pub fn decision(d: &Displacement) -> (Option<usize>, DecidedBy) {
    let chosen = d.chosen.map(|i| &d.candidates[i]);
    let elsewhere = |c: &Candidate| chosen.is_none_or(|x| x.point != c.point);
    let best_other = dpna::best_by(&d.candidates, |c| {
        if elsewhere(c) {
            c.terms.f
        } else {
            f32::INFINITY
        }
    });
    let Some(chosen) = chosen else {
        let rule = if d.evasion == Evasion::Waited {
            DecidedBy::MoverWait
        } else {
            DecidedBy::NothingSafe
        };
        return (best_other, rule);
    };
    let rule = if d.evasion.overrides_f() {
        Some(DecidedBy::Evasion)
    } else if chosen.point == d.goal && chosen.terms.f.is_finite() {
        Some(DecidedBy::GoalInReach)
    } else if d.escape_steps > 0 {
        Some(DecidedBy::EscapeRule)
    } else if d.routed {
        Some(DecidedBy::Route)
    } else {
        None
    };
    if let Some(rule) = rule {
        return (best_other, rule);
    }
    let t = &chosen.terms;
    let without_penalty = dpna::best_by(&d.candidates, |c| {
        if c.terms.revisited && elsewhere(c) {
            c.terms.f - c.terms.revisit
        } else {
            f32::INFINITY
        }
    });
    if let Some(i) = without_penalty {
        let c = &d.candidates[i].terms;
        if c.f - c.revisit < t.f - t.revisit {
            return (Some(i), DecidedBy::RevisitPenalty);
        }
    }
    let nearest = |safe: bool| {
        dpna::best_by(&d.candidates, |c| {
            if elsewhere(c) && c.terms.f.is_finite() == safe {
                c.terms.attraction()
            } else {
                f32::INFINITY
            }
        })
        .filter(|&i| d.candidates[i].terms.attraction() < t.attraction())
    };
    if let Some(i) = nearest(true) {
        return (Some(i), DecidedBy::Repulsion);
    }
    if let Some(i) = nearest(false) {
        return (Some(i), DecidedBy::Blocked);
    }
    (best_other, DecidedBy::Attraction)
}

/// Why the other reading of F ([`crate::world::Reading`]) chooses differently at a
/// displacement, the first rule that explains it; what the Teach tab says.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ReadingDifference {
    /// Both readings choose the same candidate.
    Same,
    /// The displacement routes through the map (the sum's): the printed F has no map.
    Routed,
    /// The goal override chose (sum), or would choose (the printed run's alternative).
    GoalOverride,
    /// An evasion from a moving obstacle chose, not argmin F.
    Evasion,
    /// The escape rule grew r_d (sum only).
    EscapeRule,
    /// The printed reading's choice is on a path where the body would touch a sensed
    /// surface: the printed B is the DP test alone.
    BodyCheck,
    /// The printed reading's choice is a revisit: alpha B C = 0 inside the DP, so C has no
    /// effect.
    RevisitHidden,
    /// The two rank the candidates otherwise.
    Other,
}

/// What the other reading of F would choose at `d` (planned with `params`): the candidate's
/// index (over the same candidates; none when nothing is finite) and the first rule that
/// explains the difference. Uses [`eval::f_under`], the planner's own F.
pub fn other_reading(
    d: &Displacement,
    params: &PlannerParams,
) -> (Option<usize>, ReadingDifference) {
    use crate::world::Reading;
    let other = match params.reading {
        Reading::Sum => Reading::Paper,
        Reading::Paper => Reading::Sum,
    };
    let t = params.revisit_penalty;
    let f = |c: &Candidate| eval::f_under(&c.terms, other, t);
    let goal_pick = d
        .candidates
        .iter()
        .position(|c| c.point == d.goal && f(c).is_finite());
    let pick = match other {
        Reading::Sum => goal_pick.or_else(|| dpna::best_by(&d.candidates, f)),
        Reading::Paper => dpna::best_by(&d.candidates, f),
    };
    let cand = |i: Option<usize>| i.map(|i| &d.candidates[i]);
    // Terms of the printed reading's choice (the run's own when it is the printed one).
    let printed_pick = match other {
        Reading::Paper => cand(pick),
        Reading::Sum => d.chosen_candidate(),
    };
    let reason = if d.routed {
        ReadingDifference::Routed
    } else if pick == d.chosen {
        ReadingDifference::Same
    } else if d.evasion.overrides_f() {
        ReadingDifference::Evasion
    } else if d.escape_steps > 0 {
        ReadingDifference::EscapeRule
    } else if printed_pick.is_some_and(|c| c.terms.unsafe_path) {
        ReadingDifference::BodyCheck
    } else if printed_pick.is_some_and(|c| c.terms.revisited) {
        ReadingDifference::RevisitHidden
    } else if goal_pick.is_some() && (pick == goal_pick || d.chosen == goal_pick) {
        ReadingDifference::GoalOverride
    } else {
        ReadingDifference::Other
    };
    (pick, reason)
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
        plan_among(scan, goal, earlier, params, kind, &[])
    }

    const LIMITS: ReferenceLimits = ReferenceLimits {
        cruise: 5.0,
        accel: 10.0,
        turn_rate: 6.0,
    };

    fn plan_among(
        scan: Scan,
        goal: Vec2,
        earlier: &[Vec2],
        params: &PlannerParams,
        kind: PlannerKind,
        movers: &[SensedMover],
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
            last_goal: true,
            earlier_positions: earlier,
            scan,
            movers,
            limits: LIMITS,
            route: None,
            obstacle_points: None,
        };
        plan(kind, input, params, &robot)
    }

    /// DPNA in open space (walls 9 away), goal 20 straight ahead, r_d = 4, N = 200, among
    /// `movers`.
    fn plan_in_the_open(movers: &[SensedMover]) -> Displacement {
        plan_in_the_open_by(PlannerKind::Dpna, movers)
    }

    /// [`plan_in_the_open`] by `kind`.
    fn plan_in_the_open_by(kind: PlannerKind, movers: &[SensedMover]) -> Displacement {
        plan_among(
            scan(9.0, None),
            Vec2::new(20.0, 0.0),
            &[],
            &params(4.0, 200, 0),
            kind,
            movers,
        )
    }

    /// A disc of radius 1 at `at` moving at `velocity`.
    fn mover(at: Vec2, velocity: Vec2) -> SensedMover {
        SensedMover {
            index: 0,
            shape: crate::world::Shape::Circle {
                center: at,
                radius: 1.0,
            },
            velocity,
        }
    }

    #[test]
    fn a_mover_coming_at_the_robot_is_evaded_sideways_by_both_planners() {
        // Open space, goal straight ahead; a disc 7 ahead comes head-on at 4 units/s.
        let goal = Vec2::new(20.0, 0.0);
        let coming = [mover(Vec2::new(7.0, 0.0), Vec2::new(-4.0, 0.0))];
        for kind in [PlannerKind::Dpna, PlannerKind::DpnaGa] {
            let calm = plan_with(scan(9.0, None), goal, &[], &params(4.0, 200, 0), kind);
            let ahead = calm.local_objective().unwrap();
            assert!(ahead.x > 3.0 && ahead.y.abs() < 1.0, "{kind:?}: {ahead}");
            let d = plan_in_the_open_by(kind, &coming);
            assert_eq!(d.evasion, Evasion::Evaded, "{kind:?}");
            // It leaves at the evasion's cruise, 0.8 of the wheel limit V_max = 20.
            assert_eq!(d.limits.cruise, 16.0, "{kind:?}");
            let c = d.chosen_candidate().unwrap();
            assert!(
                c.terms.f.is_finite() && c.terms.mover_clearance > 0.0,
                "{kind:?}"
            );
            assert!(
                c.point.y.abs() > 2.0,
                "{kind:?}: steps aside, got {}",
                c.point
            );
            // Every candidate straight ahead is ruled out by the mover, and said so.
            let blocked_ahead = d
                .candidates
                .iter()
                .filter(|c| c.point.x > 1.0 && c.point.y.abs() < 0.5)
                .all(|c| c.terms.moving_conflict() && c.terms.b.is_infinite());
            assert!(blocked_ahead, "{kind:?}");
            assert_eq!(d.movers.len(), 1);
            assert!(d.prediction_horizon > 1.0);
        }
        // The evasion is the same for both: DPNA-GA runs no GA there, and ranks DPNA's
        // samples as DPNA does.
        let (by_dpna, by_ga) = (
            plan_in_the_open_by(PlannerKind::Dpna, &coming),
            plan_in_the_open_by(PlannerKind::DpnaGa, &coming),
        );
        assert!(by_ga.ga.is_none());
        assert_eq!(by_ga.candidates, by_dpna.candidates);
        assert_eq!(by_ga.chosen, by_dpna.chosen);
        // Calm, the GA runs.
        let calm = plan_in_the_open_by(PlannerKind::DpnaGa, &[]);
        assert!(calm.ga.is_some());
    }

    #[test]
    fn a_mover_crossing_the_way_ahead_is_waited_for_then_passed_behind() {
        // Goal straight ahead; a disc crosses the way 2.5 ahead from below at 4 units/s. The
        // robot stands clear, every candidate that leads nearer meets the disc, those that
        // do not lead a quarter of r_d nearer: it waits, at the stop mode's limits.
        let crossing = mover(Vec2::new(2.5, -5.0), Vec2::new(0.0, 4.0));
        let d = plan_in_the_open(std::slice::from_ref(&crossing));
        assert_eq!(d.evasion, Evasion::Waited);
        assert_eq!(d.chosen, None);
        assert_eq!(d.limits, LIMITS);
        assert!(
            d.wait_s > 0.0 && d.wait_s <= d.prediction_horizon,
            "{}",
            d.wait_s
        );
        assert!(
            d.candidates
                .iter()
                .filter(|c| c.point.x > 1.0 && c.point.y.abs() < 1.0)
                .all(|c| c.terms.moving_conflict())
        );
        assert_eq!(decision(&d).1, DecidedBy::MoverWait);
        // After the wait, the disc as sensed then (moved on) no longer blocks: it goes ahead.
        let passed = SensedMover {
            shape: crossing.shape.translated(crossing.velocity * d.wait_s),
            ..crossing
        };
        let after = plan_in_the_open(&[passed]);
        assert_ne!(after.evasion, Evasion::Waited);
        let ahead = after.local_objective().unwrap();
        assert!(ahead.x > 3.0, "{ahead}");
    }

    #[test]
    fn movers_that_stand_still_in_the_way_are_not_waited_for() {
        // A row of `once` discs that have stopped 2.5 ahead, across the way: they rule out
        // every candidate that leads nearer, and the safe ones lead less than r_d/4 nearer.
        // A moving blockade would be waited for; this one never passes (the wait would last
        // to the end of the run), so the robot takes its safe choice.
        let row: Vec<SensedMover> = (0..5)
            .map(|i| SensedMover {
                index: i,
                ..mover(Vec2::new(2.5, 2.0 * i as f32 - 4.0), Vec2::ZERO)
            })
            .collect();
        let d = plan_in_the_open(&row);
        assert_eq!(d.evasion, Evasion::Detoured);
        assert_eq!(d.wait_s, 0.0);
        let aside = d.local_objective().unwrap();
        assert!(
            row.iter().all(|m| m.distance_at(aside, 0.0) > 0.5),
            "{aside}"
        );
    }

    #[test]
    fn a_slow_mover_ahead_is_detoured_round_by_argmin_f_of_the_rest() {
        // A disc 7 ahead comes at 1 unit/s: it rules out the straight way, not the robot's
        // place; the least F of the rest still leads well nearer, so the robot goes round.
        let slow = [mover(Vec2::new(7.0, 0.0), Vec2::new(-1.0, 0.0))];
        let d = plan_in_the_open(&slow);
        assert_eq!(d.evasion, Evasion::Detoured);
        assert!(!d.evasion.overrides_f());
        assert_eq!(d.limits, LIMITS);
        let argmin = dpna::best_by(&d.candidates, |c| c.terms.f);
        assert_eq!(d.chosen, argmin);
        let c = d.chosen_candidate().unwrap();
        assert!(c.point.x > 1.0 && c.point.y.abs() > 1.0, "{}", c.point);
        // Nearer the goal than the choice, a candidate ruled out by the mover alone.
        assert!(d.candidates.iter().any(|o| {
            o.terms.moving_conflict()
                && !o.terms.outside_dp
                && !o.terms.unsafe_path
                && o.terms.attraction() < c.terms.attraction()
        }));
    }

    #[test]
    fn a_mover_moving_away_changes_nothing() {
        let leaving = [mover(Vec2::new(-6.0, 0.0), Vec2::new(-3.0, 0.0))];
        let calm = plan_in_the_open(&[]);
        let d = plan_in_the_open(&leaving);
        assert_eq!(d.evasion, Evasion::None);
        assert_eq!(d.limits, LIMITS);
        assert_eq!(d.local_objective(), calm.local_objective());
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
    fn the_decision_names_the_runner_up_and_the_rule_that_chose() {
        // Open space, goal far ahead: the nearest point to the goal wins by attraction, and
        // the runner-up is the best other point.
        let goal = Vec2::new(20.0, 0.0);
        let d = plan_with(
            scan(9.0, None),
            goal,
            &[],
            &params(2.0, 300, 0),
            PlannerKind::Dpna,
        );
        let (runner, by) = decision(&d);
        let (c, r) = (d.chosen.unwrap(), runner.unwrap());
        assert_ne!(d.candidates[c].point, d.candidates[r].point);
        assert!(d.candidates[r].terms.f >= d.candidates[c].terms.f);
        assert!(d.candidates.iter().enumerate().all(|(i, x)| i == c
            || x.point == d.candidates[c].point
            || x.terms.f >= d.candidates[r].terms.f));
        assert_eq!(by, DecidedBy::Attraction);
        // A wall 3 ahead, the goal just beyond it: points straight ahead are nearer the goal
        // but nearer the wall; the repulsion decides.
        let d = plan_with(
            scan(10.0, Some(3.0)),
            Vec2::new(4.0, 0.0),
            &[],
            &params(2.5, 500, 0),
            PlannerKind::Dpna,
        );
        let (runner, by) = decision(&d);
        let (c, r) = (
            &d.candidates[d.chosen.unwrap()],
            &d.candidates[runner.unwrap()],
        );
        assert!(
            r.terms.d_of < c.terms.d_of && r.terms.d_o < c.terms.d_o,
            "{r:?} {c:?}"
        );
        assert_eq!(by, DecidedBy::Repulsion);
        // The goal in reach decides over any F.
        let d = plan_with(
            scan(10.0, Some(3.0)),
            Vec2::new(2.2, 0.0),
            &[],
            &params(2.5, 500, 3),
            PlannerKind::Dpna,
        );
        assert_eq!(decision(&d).1, DecidedBy::GoalInReach);
        // Earlier positions all around: the escape rule grew r_d.
        let d = plan_with(
            scan(10.0, None),
            Vec2::new(100.0, 0.0),
            &[Vec2::ZERO],
            &params(2.0, 400, 3),
            PlannerKind::Dpna,
        );
        assert_eq!(decision(&d).1, DecidedBy::EscapeRule);
        // Walls at 0.4 all round: nothing is safe.
        let d = plan_with(
            scan(0.4, None),
            Vec2::new(5.0, 0.0),
            &[],
            &params(2.0, 300, 3),
            PlannerKind::Dpna,
        );
        assert_eq!(decision(&d).1, DecidedBy::NothingSafe);
    }

    #[test]
    fn the_revisit_penalty_is_named_when_it_decides() {
        // An earlier position just ahead: the points ahead (nearer the goal) are revisits;
        // the chosen one lies outside the revisit disk, and the best revisit would have won
        // without its penalty.
        let goal = Vec2::new(20.0, 0.0);
        let earlier = [Vec2::new(3.0, 0.0)];
        let d = plan_with(
            scan(9.0, None),
            goal,
            &earlier,
            &params(4.0, 600, 0),
            PlannerKind::Dpna,
        );
        let (runner, by) = decision(&d);
        let c = &d.candidates[d.chosen.unwrap()];
        assert!(!c.terms.revisited);
        let r = &d.candidates[runner.unwrap()];
        assert!(r.terms.revisited, "the runner-up is a revisit: {r:?}");
        assert!(r.terms.f - r.terms.revisit < c.terms.f - c.terms.revisit);
        assert_eq!(by, DecidedBy::RevisitPenalty);
    }

    #[test]
    fn the_evasion_chooses_by_the_exact_gaps_of_every_candidate() {
        // B only decides the margin and the evasion stops finding a gap once it cannot win:
        // the choice must still be the one the exact gaps of every candidate give. A disc
        // coming head-on (safe candidates aside: the largest gap wins), the same nearer
        // (none safe: the goal if untouched, else the largest gap, then the latest contact)
        // and a large fast one from the side with another head-on (none safe, and even the
        // best way out is predicted to meet one: ranked again with the flight's short stay),
        // for both planners.
        let goal = Vec2::new(20.0, 0.0);
        let disc = |at: Vec2, velocity: Vec2, radius: f32| SensedMover {
            index: 0,
            shape: crate::world::Shape::Circle { center: at, radius },
            velocity,
        };
        let scenes = [
            vec![disc(Vec2::new(7.0, 0.0), Vec2::new(-4.0, 0.0), 1.0)],
            // Nearer: nothing keeps the margin, the best way out keeps a gap of about 0.1.
            vec![disc(Vec2::new(4.5, 0.0), Vec2::new(-4.0, 0.0), 1.0)],
            vec![
                disc(Vec2::new(0.0, 5.0), Vec2::new(0.0, -12.0), 3.0),
                disc(Vec2::new(5.0, 0.0), Vec2::new(-12.0, 0.0), 2.5),
            ],
        ];
        let mut seen = Vec::new();
        for movers in &scenes {
            for kind in [PlannerKind::Dpna, PlannerKind::DpnaGa] {
                let d = plan_in_the_open_by(kind, movers);
                let check = MoverCheck::new(
                    movers,
                    d.position,
                    d.heading,
                    d.limits,
                    0.5,
                    d.search_radius,
                )
                .ending_at(Some(goal));
                let exact = |check: &MoverCheck| -> Vec<moving::Prediction> {
                    d.candidates
                        .iter()
                        .map(|c| check.predict_exact(c.point))
                        .collect()
                };
                let (whole, flight) = (exact(&check), exact(&check.flight()));
                let best =
                    |gaps: &[moving::Prediction],
                     ok: &dyn Fn(&Candidate) -> bool,
                     key: &dyn Fn(&moving::Prediction) -> (f32, f32)| {
                        let mut best: Option<usize> = None;
                        for (i, c) in d.candidates.iter().enumerate().filter(|(_, c)| ok(c)) {
                            let better = best.is_none_or(|b| {
                                let (k, kb) = (key(&gaps[i]), key(&gaps[b]));
                                k > kb || (k == kb && c.terms.f < d.candidates[b].terms.f)
                            });
                            if better {
                                best = Some(i);
                            }
                        }
                        best
                    };
                let clear = |c: &Candidate| !c.terms.outside_dp && !c.terms.unsafe_path;
                let by_gap = |p: &moving::Prediction| (p.clearance, p.time_to_contact);
                let (expected, gaps) = match d.evasion {
                    Evasion::Evaded => (
                        best(&whole, &|c| c.terms.f.is_finite(), &|p| (p.clearance, 0.0)),
                        &whole,
                    ),
                    Evasion::NothingSafe => {
                        let untouched = d.candidates.iter().enumerate().position(|(i, c)| {
                            c.point == goal && clear(c) && whole[i].time_to_contact.is_infinite()
                        });
                        match (untouched, best(&whole, &clear, &by_gap)) {
                            // Even the best way out meets a mover with the whole stay: the
                            // flight's short stay ranks.
                            (None, Some(b)) if whole[b].clearance < 0.0 => {
                                (best(&flight, &clear, &by_gap), &flight)
                            }
                            (u, b) => (u.or(b), &whole),
                        }
                    }
                    other => panic!("{kind:?}: {other:?}"),
                };
                assert_eq!(d.chosen, expected, "{kind:?} {:?}", d.evasion);
                // The chosen one's gap is the exact one.
                let i = d.chosen.unwrap();
                assert_eq!(d.candidates[i].terms.mover_clearance, gaps[i].clearance);
                seen.push((d.evasion, std::ptr::eq(gaps, &flight)));
            }
        }
        // Each rule is met: the evasion, the flight with the whole stay, the short one.
        for rule in [
            (Evasion::Evaded, false),
            (Evasion::NothingSafe, false),
            (Evasion::NothingSafe, true),
        ] {
            assert!(seen.contains(&rule), "{rule:?} in {seen:?}");
        }
    }

    #[test]
    fn checking_in_order_of_f_chooses_what_checking_every_candidate_chooses() {
        use dpna::Checking;
        use eval::MoverVerdict;
        let robot = RobotParams {
            radius: 0.5,
            ..Default::default()
        };
        let params = params(4.0, 200, 0);
        let scan = scan(9.0, Some(7.0));
        let points = scan.obstacle_points(params.virtual_radius());
        let mut rng = crate::rng::Rng::new(11, 1);
        let mut r = |lo: f32, hi: f32| lo + (hi - lo) * rng.next_f32();
        let (mut left_out, mut nothing_safe, mut passed_over) = (0, 0, 0);
        for case in 0..60 {
            let movers: [SensedMover; 2] = std::array::from_fn(|_| {
                let at = Vec2::new(r(1.0, 8.0), r(-6.0, 6.0));
                mover(at, Vec2::new(r(-3.0, 3.0), r(-3.0, 3.0)))
            });
            // The goal far ahead, or within r_d (then it is always checked).
            let goal = if case % 3 == 0 {
                Vec2::new(r(1.0, 3.0), r(-2.0, 2.0))
            } else {
                Vec2::new(20.0, r(-5.0, 5.0))
            };
            let check = MoverCheck::new(&movers, scan.origin, 0.0, LIMITS, robot.radius, 4.0)
                .deciding(eval::MOVER_MARGIN * robot.radius);
            let e =
                Evaluator::new(&scan, &points, goal, &[], &params, &robot, 4.0).with_movers(check);
            let (every, best) = dpna::choose(&e, 200, &params, case, Checking::Every);
            let (lazy, chosen) = dpna::choose(&e, 200, &params, case, Checking::InOrderOfF);
            assert_eq!(chosen, best, "case {case}");
            assert!(
                every
                    .iter()
                    .all(|c| c.terms.mover != MoverVerdict::Unchecked)
            );
            for (all, some) in every.iter().zip(&lazy) {
                if some.terms.mover == MoverVerdict::Unchecked {
                    // Left out only where the movers could not make it win.
                    let least = chosen.map(|i| lazy[i].terms.f);
                    assert!(least.is_some_and(|f| some.terms.f >= f), "case {case}");
                    left_out += 1;
                } else {
                    // The same B and F; the gaps as each found them (the ranking's exact
                    // where one can win, B's only on the same side of the margin).
                    let margin = eval::MOVER_MARGIN * robot.radius;
                    let side = |t: &Terms| t.mover_clearance >= margin;
                    assert_eq!(side(&all.terms), side(&some.terms), "case {case}");
                    let without_gaps = |t: &Terms| Terms {
                        mover_clearance: 0.0,
                        time_to_contact: 0.0,
                        ..*t
                    };
                    assert_eq!(
                        without_gaps(&all.terms),
                        without_gaps(&some.terms),
                        "case {case}"
                    );
                }
            }
            // Checking stops at the first safe one (or the goal, checked first).
            let checked_safe = (0..lazy.len()).filter(|&i| {
                let t = &lazy[i].terms;
                t.mover == MoverVerdict::Clear && !t.outside_dp && !t.unsafe_path
            });
            for i in checked_safe {
                assert!(
                    Some(i) == chosen || lazy[i].point == goal,
                    "case {case}: {i}"
                );
            }
            nothing_safe += usize::from(chosen.is_none());
            // A mover ruled out a point of smaller F than the choice.
            passed_over +=
                usize::from(chosen.is_some() && lazy.iter().any(|c| c.terms.moving_conflict()));
        }
        assert!(left_out > 1000, "the cases leave checks out: {left_out}");
        assert!(
            passed_over > 10,
            "movers rule out better points: {passed_over}"
        );
        assert!(nothing_safe < 60, "the cases are not all cornered");
    }

    #[test]
    fn a_mover_cornering_the_robot_grows_r_d_to_the_last_step_at_once() {
        // A disc 7 ahead comes head-on at 4: nothing within r_d = 2 keeps clear of it,
        // something within 1.5 r_d = 3 does.
        let coming = [mover(Vec2::new(7.0, 0.0), Vec2::new(-4.0, 0.0))];
        let plan = |growth| {
            plan_among(
                scan(9.0, None),
                Vec2::new(20.0, 0.0),
                &[],
                &params(2.0, 200, growth),
                PlannerKind::Dpna,
                &coming,
            )
        };
        let one = plan(1);
        assert_eq!(
            (one.evasion, one.escape_steps, one.search_radius),
            (Evasion::Evaded, 1, 3.0)
        );
        // Allowed three steps, it takes the three at once (the disk of 3 is not evaluated).
        let three = plan(3);
        assert_eq!(
            (three.evasion, three.escape_steps, three.search_radius),
            (Evasion::Evaded, 3, 6.75)
        );
        assert_eq!(three.candidates.len(), 200 * 3 / 2 * 3 / 2 * 3 / 2);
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
