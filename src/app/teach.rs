//! The teaching panel: what happens in the displacement on screen, in plain sentences, with
//! the paper's equation numbers and the numbers that go into them.

use egui::RichText;

use super::DpnaApp;
use super::view::fmt_f;
use crate::planner::Displacement;
use crate::planner::eval::MoverVerdict;
use crate::world::World;

/// The explanation of displacement `d` of a run of `world`, one paragraph per step.
pub fn explain(
    world: &World,
    planner: crate::planner::PlannerKind,
    d: &Displacement,
) -> Vec<(String, String)> {
    if let Some(step) = &d.classic {
        return super::classic_teach::explain(world, d, step);
    }
    let p = &world.planner;
    let k = d.scan.ranges.len();
    let l = d.obstacle_points.len();
    // DPNA evaluates the goal too when it lies within r_d (the GA's individuals may land on
    // it by chance: not counted apart).
    let goal_is_candidate =
        d.ga.is_none() && d.candidates.last().is_some_and(|c| c.point == d.goal);
    let alpha = if l > 0 { 1.0 } else { 0.0 };
    let mut out = vec![
        (
            "1. Scan and delimiting polygon (eq. 3-4)".to_owned(),
            match d.planned_from {
                None => format!(
                    "The robot stands at u_R = ({:.2}, {:.2}) and turns its n = {} sensors q = {} \
                     times: K = n·q = {} rays of range d_max = {:.2}. Their end points \
                     s_k = min(d_k, d_max) outline the delimiting polygon DP, the free space it \
                     can see.",
                    d.position.x, d.position.y, p.sensors, p.rotations, k, p.max_range
                ),
                Some(from) => format!(
                    "Continuous motion: on its way to u_R = ({:.2}, {:.2}), the robot scanned at \
                     ({:.2}, {:.2}) with its n = {} sensors q = {} times (K = {} rays of range \
                     d_max = {:.2}). The DP shown is that scan seen from u_R: each ray from u_R \
                     ends where it leaves the scan's polygon, at most {:.2} away (d_max less the \
                     distance between the two points).",
                    d.position.x,
                    d.position.y,
                    from.x,
                    from.y,
                    p.sensors,
                    p.rotations,
                    k,
                    p.max_range,
                    d.scan.max_range
                ),
            },
        ),
        (
            "2. Virtual polygon and obstacle points (eq. 5-6)".to_owned(),
            format!(
                "r_pv = d_max·(1 − ε) = {:.2}·(1 − {:.2}) = {:.2}. Rays shorter than r_pv hit \
                 something: their end points are the L = {} obstacle points u^O, so α = {}.",
                p.max_range, p.epsilon, d.virtual_radius, l, alpha
            ),
        ),
        candidates_step(p, planner, d, goal_is_candidate),
    ];
    let infinite = d
        .candidates
        .iter()
        .filter(|c| !c.terms.b.is_finite())
        .count();
    let revisits = d.candidates.iter().filter(|c| c.terms.revisited).count();
    let by_movers = d
        .candidates
        .iter()
        .filter(|c| c.terms.moving_conflict())
        .count();
    let unchecked = d
        .candidates
        .iter()
        .filter(|c| c.terms.mover == MoverVerdict::Unchecked)
        .count();
    let movers = if d.movers.is_empty() {
        String::new()
    } else {
        format!(
            " {} sensed (where they are, how fast they go) and predicted straight on for \
             {:.1} s: B = ∞ also where the motion to a candidate would meet one ({}, drawn in \
             orange{}).{}",
            counted(d.movers.len(), "moving obstacle is", "moving obstacles are"),
            d.prediction_horizon,
            counted(by_movers, "candidate", "candidates"),
            if unchecked > 0 {
                format!(
                    "; checked in order of F up to the first safe one, the {unchecked} with a \
                     larger F are not checked"
                )
            } else {
                String::new()
            },
            match d.evasion {
                crate::planner::Evasion::None => "",
                crate::planner::Evasion::Evaded => {
                    " One would reach the robot where it stands, so the candidate that keeps \
                     clearest of it is chosen, wherever the goal is."
                }
                crate::planner::Evasion::NothingSafe => {
                    " One would reach the robot where it stands and no candidate is safe: the \
                     robot drives to the goal if that motion touches no mover, else flees to the \
                     candidate of largest predicted gap."
                }
                crate::planner::Evasion::Detoured => {
                    " One rules out a candidate nearer the goal: the least F of the others \
                     wins, and the point it leads to will not count as a revisit (a mover, not \
                     a trap, sent the robot there)."
                }
                crate::planner::Evasion::Waited => {
                    " One rules out the way nearer the goal and no safe candidate leads there, \
                     while the robot stands clear: it waits where it is for the mover to pass \
                     (no local objective), then scans again."
                }
            }
        )
    };
    let printed = p.reading == crate::world::Reading::Paper;
    out.push((
        "4. Evaluation (eq. 9-14)".to_owned(),
        if printed {
            format!(
                "Each candidate gets F = d^of + α/d^O + α·B·C, eq. 9 as printed (reading = \
                 \"paper\"): the distance to the goal ({:.2}, {:.2}), a repulsion from the \
                 nearest obstacle point, and α·B·C with B = 0 inside the DP and ∞ outside (eq. \
                 13, no body check) and C = 1 or T = {} (eq. 14). Inside the DP α·B·C = 0, so C \
                 has no effect: a revisit costs nothing. Here {} candidates have B = ∞ and {} \
                 are revisits.{movers}",
                d.goal.x, d.goal.y, p.revisit_penalty, infinite, revisits
            )
        } else {
            format!(
            "Each candidate gets F = {} + α/d^O + α·C + B: the distance to the goal ({:.2}, {:.2}){}, \
             a repulsion from the nearest obstacle point, C = {} per earlier position within r_d \
             (else 1), and B = ∞ outside the DP or on an unsafe path. Here {} candidates have \
             B = ∞ and {} are revisits.{movers}",
            if d.routed { "d_route" } else { "d^of" },
            d.goal.x,
            d.goal.y,
            if d.routed { " through the map" } else { "" },
            if d.routed {
                format!("r_d = {} (while routing, not T)", p.search_radius)
            } else {
                format!("T = {}", p.revisit_penalty)
            },
            infinite,
            revisits
        )
        },
    ));
    if d.routed {
        out.push((
            "Trapped: the route through the map (beyond the paper)".to_owned(),
            format!(
                "Earlier in this leg the robot was found trapped: the escape rule was spent \
                 (r_d grown {} times) and still every safe point was a revisit, a trap whose \
                 way out leads back through places it had visited, as in a trap inside a trap, \
                 where the revisit penalty C = T only moves it around inside; or it had come no \
                 nearer the goal for as many displacements as a way round the world takes, \
                 each to a new place (round a spiral and out again), which the revisit penalty \
                 does not see. Since then F's attraction \
                 is d_route, the distance to the goal through a map of every obstacle point \
                 sensed so far (cells blocked within R + s_m of one, unseen space free), and \
                 the earlier positions count only from then on, each visit costing r_d instead \
                 of T (enough to move on, not enough to leave the route). d_route has no local minimum: \
                 the chosen point lies on the way out (the orange route, memory layer){}.",
                p.escape_growth,
                if d.route.is_empty() {
                    "; here the map has no way to the goal, so every point costs its d^of \
                     plus the longest route"
                } else {
                    ""
                }
            ),
        ));
    }
    match d.chosen_candidate() {
        Some(c) => {
            let t = c.terms;
            let d_o = if t.d_o.is_finite() {
                format!("{:.2}", t.d_o)
            } else {
                "∞".into()
            };
            // C as the rule has it: 1, or the penalty times the visits.
            let per_visit = if d.routed { "r_d" } else { "T" };
            let c_text = if printed {
                // C in {1, T} (eq. 14).
                if t.visits > 0 {
                    p.revisit_penalty.to_string()
                } else {
                    "1".to_owned()
                }
            } else if t.visits > 0 {
                format!("{per_visit}·{}", t.visits)
            } else {
                "1".to_owned()
            };
            let b_text = if t.b == 0.0 {
                "0".to_owned()
            } else {
                fmt_f(t.b)
            };
            let equation = if printed {
                format!(
                    "F = {:.2} + {}/{} + {}·{}·{} = {}",
                    t.d_of,
                    alpha,
                    d_o,
                    alpha,
                    b_text,
                    c_text,
                    fmt_f(t.f)
                )
            } else {
                format!(
                    "F = {:.2} + {}/{} + {}·{} + {} = {}",
                    t.attraction(),
                    alpha,
                    d_o,
                    alpha,
                    c_text,
                    b_text,
                    fmt_f(t.f)
                )
            };
            // Who chose: the goal override, an evasion from a mover, or argmin F (in the
            // grown disk when the escape rule grew it).
            let who = if c.point == d.goal && t.f.is_finite() {
                "u_lo = the goal: it lies within r_d and is safe, so it is taken whatever the \
                 other candidates' F (the goal override, beyond the paper)"
                    .to_owned()
            } else {
                match d.evasion {
                    crate::planner::Evasion::Evaded => {
                        "u_lo = the candidate that keeps clearest of the moving obstacles (an \
                         evasion, not argmin F)"
                            .to_owned()
                    }
                    crate::planner::Evasion::NothingSafe => {
                        "u_lo = the goal if its motion touches no mover, else the candidate of \
                         largest predicted gap (nothing is safe: a flight, not argmin F)"
                            .to_owned()
                    }
                    crate::planner::Evasion::Waited => {
                        "no u_lo: a moving obstacle blocks the way nearer the goal, so the robot \
                         waits where it stands"
                            .to_owned()
                    }
                    crate::planner::Evasion::Detoured => {
                        "u_lo = argmin F among the candidates the moving obstacles leave (one \
                         nearer the goal is ruled out by a mover)"
                            .to_owned()
                    }
                    crate::planner::Evasion::None if d.escape_steps > 0 => format!(
                        "u_lo = argmin F over the disk the escape rule grew to r_d = {:.2}",
                        d.search_radius
                    ),
                    crate::planner::Evasion::None => "u_lo = argmin F".to_owned(),
                }
            };
            out.push((
                "5. Choice (eq. 9)".to_owned(),
                format!(
                    "{who} = ({:.2}, {:.2}): {equation} for the chosen point.",
                    c.point.x, c.point.y
                ),
            ));
            out.push(("Why this point".to_owned(), decision_text(d)));
            out.push(("Units in F".to_owned(), units_text(world, &t)));
            out.push((
                "The other reading of F".to_owned(),
                other_reading_text(world, d),
            ));
            let c_ = &world.controller;
            let reference = match c_.motion {
                crate::world::Motion::Stop => format!(
                    "A reference runs from u_R to u_lo at v_r = {:.2}, stopping there (eq. 15)",
                    c_.reference_speed
                ),
                crate::world::Motion::Continuous => {
                    let limits = crate::sim::continuous_limits(world);
                    let planned = match d.planned_from {
                        Some(p) => format!(
                            "this displacement was planned on the move, from ({:.2}, {:.2}), \
                             with that scan seen from u_R(m); ",
                            p.x, p.y
                        ),
                        None => "this displacement was planned at rest at u_R(m); ".to_owned(),
                    };
                    format!(
                        "Continuous motion (beyond the paper): {planned}the reference drives \
                         through u_lo on an arc of bounded curvature onto the next segment \
                         (planned when this one began), at up to {:.2} (80 % of the wheel \
                         limit), slower near surfaces and on tight arcs",
                        limits.cruise
                    )
                }
            };
            out.push((
                "6. Motion (eq. 16-23)".to_owned(),
                format!(
                    "{reference}; the sliding mode controller \
                     (k1 = {}, k2 = {}, φ = {}, φ₂ = {}, κ = {}) drives s1 = x_e and \
                     s2 = α_e + atan(v_r·y_e/κ) to zero (eq. 20-23), turning the tracking error \
                     (x_e, y_e, α_e) into v and ω, then wheel speeds V_R, V_L (L = {}). \
                     Outcome: {:?}.",
                    c_.k1,
                    c_.k2,
                    c_.boundary_layer,
                    c_.boundary_layer_angle,
                    crate::sim::lateral_scale(world, crate::planner::PlannerKind::Dpna) as f32,
                    world.robot.wheel_base,
                    d.motion_end
                ),
            ));
        }
        None => out.push((
            "5. Choice".to_owned(),
            format!(
                "No local objective: the goal is within ξ = {} (eq. 15) or no candidate is safe.",
                p.tolerance
            ),
        )),
    }
    out
}

/// `n` and what it counts, in words: `one` after 1, `many` after any other number.
fn counted(n: usize, one: &str, many: &str) -> String {
    format!("{n} {}", if n == 1 { one } else { many })
}

/// Step 3: where the candidates come from. DPNA's N samples in the r_d disk (eq. 7-8), or
/// DPNA-GA's individuals (ref. [17]); r_d and N as the escape rule grew them.
fn candidates_step(
    p: &crate::world::PlannerParams,
    planner: crate::planner::PlannerKind,
    d: &Displacement,
    goal_is_candidate: bool,
) -> (String, String) {
    let n = d.candidates.len();
    let grown = if d.escape_steps > 0 {
        let why = if matches!(
            d.evasion,
            crate::planner::Evasion::Evaded | crate::planner::Evasion::NothingSafe
        ) {
            "nothing within r_d was safe from a mover coming, or every safe point was a revisit"
        } else {
            "every safe point was a revisit"
        };
        // The GA's population is J whatever r_d: only DPNA's N grows.
        let n_too = match d.ga {
            None => format!("N = {} and ", p.candidates),
            Some(_) => String::new(),
        };
        format!(
            " (the file's {n_too}r_d = {:.2}, grown {} times by 1.5× because {why})",
            p.search_radius, d.escape_steps
        )
    } else {
        String::new()
    };
    match &d.ga {
        None => (
            "3. Candidates (eq. 7-8)".to_owned(),
            format!(
                "N = {} points are spread over the disk of radius r_d = {:.2} around u_R{grown}{}.{}",
                n - usize::from(goal_is_candidate),
                d.search_radius,
                if goal_is_candidate {
                    "; the goal lies within r_d, so it is evaluated too (one more candidate)"
                } else {
                    ""
                },
                if planner == crate::planner::PlannerKind::DpnaGa {
                    " DPNA-GA runs no GA where a mover threatens the robot: its evasion ranks \
                     DPNA's samples by their predicted gaps, as DPNA's does."
                } else {
                    ""
                }
            ),
        ),
        Some(trace) => (
            "3. Candidates (DPNA-GA, ref. [17])".to_owned(),
            format!(
                "A genetic algorithm searches the disk of radius r_d = {:.2} around u_R{grown} \
                 for the least F: J = {} points at random in it (the goal among them when it \
                 lies within r_d), then H = {} generations, each of binary tournaments, \
                 arithmetic crossover at Rc = {:.0} % and Gaussian mutation at Rm = {:.0} % per \
                 coordinate, the best point carried over. {n} individuals are evaluated (the \
                 best carried over is not evaluated again); the best F went from {} to {}.",
                d.search_radius,
                p.ga_population,
                trace.generations.len().saturating_sub(1),
                p.ga_crossover_rate * 100.0,
                p.ga_mutation_rate * 100.0,
                best_f_text(trace.best_f.first()),
                best_f_text(trace.best_f.last()),
            ),
        ),
    }
}

/// A generation's best F for the Teach tab ("none finite" when every F was infinite).
fn best_f_text(f: Option<&f32>) -> String {
    match f {
        Some(f) if f.is_finite() => format!("{f:.3}"),
        _ => "none finite".to_owned(),
    }
}

/// The terms of F at a candidate, in one line: d^of (or d_route), alpha/d^O, alpha*C with the
/// visit count, B and F.
pub fn terms_line(t: &crate::planner::Terms) -> String {
    let attraction = match t.route() {
        Some(r) => format!("d_route = {r:.2}"),
        None => format!("d^of = {:.2}", t.d_of),
    };
    format!(
        "{attraction}, α/d^O = {:.3}, α·C = {:.2} ({} earlier position{} within r_d), B = {}, F = {}",
        t.repulsion,
        t.revisit,
        t.visits,
        if t.visits == 1 { "" } else { "s" },
        fmt_f(t.b),
        fmt_f(t.f)
    )
}

/// Why displacement `d` chose what it chose, against the candidate that would have won but
/// for the deciding rule ([`crate::planner::decision`]): one sentence, then both points'
/// terms.
pub fn decision_text(d: &Displacement) -> String {
    use crate::planner::DecidedBy;
    let (other, by) = crate::planner::decision(d);
    let at = |c: &crate::planner::Candidate| format!("({:.2}, {:.2})", c.point.x, c.point.y);
    let other_c = other.map(|i| &d.candidates[i]);
    let Some(chosen) = d.chosen_candidate() else {
        if by == DecidedBy::MoverWait {
            return format!(
                "A moving obstacle blocks the way nearer the goal and no safe candidate leads \
                 a quarter of r_d nearer: the robot waits {:.2} s where it stands, clear of it, \
                 for it to pass, then scans again.",
                d.wait_s
            );
        }
        return "Nothing was safe: every candidate has B = ∞ (outside the DP, on a path where \
                the body would touch a sensed surface, or meeting a moving obstacle)."
            .to_owned();
    };
    let (t, o) = (&chosen.terms, other_c.map(|c| &c.terms));
    let sentence = match (by, other_c, o) {
        (DecidedBy::Evasion, ..) => "A moving obstacle was predicted to reach the robot where it \
             stood: the evasion chose the point keeping the largest predicted gap, not argmin F."
            .to_owned(),
        (DecidedBy::GoalInReach, ..) => "The goal lies within r_d and is safe: the goal rule \
             chooses it, whatever F is elsewhere."
            .to_owned(),
        (DecidedBy::EscapeRule, ..) => format!(
            "The escape rule decided: every safe point within the file's r_d was a revisit, so \
             r_d grew to {:.2} and N to {} ({} times 1.5×).",
            d.search_radius,
            d.candidates.len(),
            d.escape_steps
        ),
        (DecidedBy::Route, ..) => "The leg routes through the map: F's attraction is d_route, \
             the way round every obstacle sensed so far, not the straight d^of."
            .to_owned(),
        (DecidedBy::RevisitPenalty, Some(c), Some(o)) => format!(
            "The revisit penalty decided: {} would have F = {:.2} without its α·C = {:.2}, less \
             than the chosen F = {:.2}; {} earlier position{} within r_d put it out of reach.",
            at(c),
            o.f - o.revisit,
            o.revisit,
            t.f,
            o.visits,
            if o.visits == 1 { "" } else { "s" }
        ),
        (DecidedBy::Repulsion, Some(c), Some(o)) => format!(
            "The repulsion decided: {} is nearer the goal ({:.2} against {:.2}) but nearer a \
             sensed surface too (α/d^O = {:.3} against {:.3}).",
            at(c),
            o.attraction(),
            t.attraction(),
            o.repulsion,
            t.repulsion
        ),
        (DecidedBy::Blocked, Some(c), Some(o)) => format!(
            "B decided: the points nearer the goal, such as {} ({:.2} from it against {:.2}), \
             have B = ∞ ({}).",
            at(c),
            o.attraction(),
            t.attraction(),
            if o.outside_dp {
                "outside the DP"
            } else if o.unsafe_path {
                "the body would touch a sensed surface on the way"
            } else {
                "its motion meets a moving obstacle"
            }
        ),
        _ => "The attraction decided: the chosen point is the nearest to the goal of all the \
              candidates."
            .to_owned(),
    };
    match other_c {
        Some(c) => format!(
            "{sentence} Chosen {}: {}. Against {}: {}.",
            at(chosen),
            terms_line(t),
            at(c),
            terms_line(&c.terms)
        ),
        None => format!("{sentence} Chosen {}: {}.", at(chosen), terms_line(t)),
    }
}

/// How the attraction and the repulsion of the chosen point compare, and why that depends
/// on the world's unit (or does not, with the scaled repulsion).
pub fn units_text(world: &World, t: &crate::planner::Terms) -> String {
    let unit = world.units.as_deref().unwrap_or("units");
    let share = if t.attraction() > 0.0 {
        100.0 * t.repulsion / t.attraction()
    } else {
        0.0
    };
    match world.planner.repulsion {
        crate::world::Repulsion::Plain => format!(
            "At the chosen point the repulsion α/d^O = {:.3} is {share:.2} % of the attraction \
             {:.2} {unit}. F adds an inverse length to a length, so that balance depends on the \
             unit the world is written in: the same world in a unit 10× smaller (cm to mm) gives \
             the repulsion 100× less weight, in one 100× larger (cm to m) 10 000× more. \
             [planner] repulsion = \"scaled\" writes it α·R²/d^O, a length, and the choice no \
             longer depends on the unit.",
            t.repulsion,
            t.attraction()
        ),
        crate::world::Repulsion::Scaled => format!(
            "The repulsion is written α·R²/d^O (repulsion = \"scaled\", R = {} {unit}): a \
             length like the attraction, so F has one unit and the same world in any unit makes \
             the same choices. At the chosen point it is {:.3} {unit}, {share:.2} % of the \
             attraction {:.2} {unit}.",
            world.robot.radius,
            t.repulsion,
            t.attraction()
        ),
    }
}

/// What the other reading of F ([`crate::world::Reading`]) would choose at `d`, and the rule
/// that makes the difference.
pub fn other_reading_text(world: &World, d: &Displacement) -> String {
    use crate::planner::ReadingDifference as Why;
    let p = &world.planner;
    let (pick, why) = crate::planner::other_reading(d, p);
    let at = |i: Option<usize>| match i {
        Some(i) => {
            let c = &d.candidates[i];
            format!("({:.2}, {:.2})", c.point.x, c.point.y)
        }
        None => "nothing (no finite F)".to_owned(),
    };
    let printed = p.reading == crate::world::Reading::Paper;
    let (this, other) = if printed {
        (
            "the printed reading (paper)",
            "this project's sum (reading = \"sum\")",
        )
    } else {
        ("this project's sum", "F as printed (reading = \"paper\")")
    };
    // The same, starting a sentence.
    let other_cap = {
        let mut c = other.chars();
        c.next()
            .map(|f| f.to_uppercase().collect::<String>() + c.as_str())
            .unwrap_or_default()
    };
    let choice = at(pick);
    match why {
        Why::Same => format!(
            "{other_cap} chooses the same point here{}.",
            if printed {
                ""
            } else {
                ": its α·B·C is 0 inside the DP, so C has no effect, but no revisit is at stake"
            }
        ),
        Why::Routed => "This displacement routes through the map (beyond the paper): the printed \
             F has no map, no d_route and no escape rule to compare with."
            .to_owned(),
        Why::Evasion => format!(
            "An evasion from a moving obstacle chose, not argmin F; {other} would take {choice}."
        ),
        Why::EscapeRule => format!(
            "The escape rule grew r_d (beyond the paper; the printed reading has none); over \
             the same grown disk {other} would take {choice}."
        ),
        Why::BodyCheck if printed => format!(
            "The printed B is the DP test alone: the point chosen lies inside the DP, but the \
             robot's body would touch a sensed surface on the straight way there. {other_cap} \
             blocks it (B = ∞) and takes {choice}."
        ),
        Why::BodyCheck => format!(
            "{other_cap} would take {choice}: inside the DP, so its B = 0, but the body would touch \
             a sensed surface on the way; {this}'s B checks the body and blocks it."
        ),
        Why::RevisitHidden if printed => format!(
            "The printed α·B·C is 0 inside the DP, so C has no effect here: the point chosen \
             lies within r_d of an earlier position and costs nothing for it. {other_cap} adds \
             α·C = T per visit and takes {choice}."
        ),
        Why::RevisitHidden => format!(
            "The printed α·B·C is 0 inside the DP, so C has no effect here: {other} would take \
             {choice}, within r_d of an earlier position, where {this} adds α·C = T per visit."
        ),
        Why::GoalOverride => format!(
            "The goal override (beyond the paper) decides: {} the goal when it is in reach and \
             safe, whatever F; {other} takes {choice}.",
            if printed {
                "this project's sum takes"
            } else {
                "this run takes"
            }
        ),
        Why::Other => format!("{other_cap} ranks the candidates otherwise and takes {choice}."),
    }
}

/// Right panel, Teach tab.
pub(super) fn teach(app: &DpnaApp, ui: &mut egui::Ui) {
    if app.predict_hides() {
        ui.heading("Predict first");
        ui.label(
            "Predict mode is on: click where you think the robot goes next; this page then \
             explains the planner's choice.",
        );
        return;
    }
    let Some(d) = app.run.displacements.get(app.timeline.displacement) else {
        ui.label("No displacement.");
        return;
    };
    match d.classic {
        Some(_) => ui.heading(format!(
            "What happens in {}'s period m = {}",
            app.run.planner.label(),
            d.index
        )),
        None => ui.heading(format!("What happens in displacement m = {}", d.index)),
    };
    for (title, text) in explain(&app.run.world, app.run.planner, d) {
        ui.add_space(4.0);
        ui.label(RichText::new(title).strong());
        ui.label(text);
    }
    ui.add_space(8.0);
    // Words, not arrow glyphs: egui's default fonts have none.
    ui.small("Step with the Left and Right arrow keys; F1 lists every key.");
}

#[cfg(test)]
mod tests {
    use super::*;

    fn run(name: &str) -> crate::sim::Run {
        let path = format!("{}/worlds/{name}.toml", env!("CARGO_MANIFEST_DIR"));
        let w = crate::world::load_world(path).unwrap();
        crate::sim::simulate(&w, crate::planner::PlannerKind::Dpna)
    }

    #[test]
    fn the_tab_names_the_papers_equations_and_who_chose() {
        let run = run("s1");
        let first = explain(&run.world, run.planner, &run.displacements[0]);
        assert!(first[0].0.contains("eq. 3-4"), "{}", first[0].0);
        assert!(first[1].0.contains("eq. 5-6"), "{}", first[1].0);
        let choice = |d: &Displacement| {
            explain(&run.world, run.planner, d)
                .into_iter()
                .find(|(t, _)| t.starts_with("5. Choice"))
                .unwrap()
                .1
        };
        assert!(choice(&run.displacements[0]).starts_with("u_lo = argmin F ="));
        let last = run.displacements.last().unwrap();
        assert_eq!(
            last.local_objective(),
            Some(last.goal),
            "S1 ends on the goal"
        );
        assert!(
            choice(last).contains("the goal override"),
            "{}",
            choice(last)
        );
    }

    #[test]
    fn the_printed_reading_writes_eq_9_as_printed_and_names_the_hidden_revisit() {
        let printed = run("u_trap_printed");
        let texts: Vec<Vec<(String, String)>> = printed
            .displacements
            .iter()
            .map(|d| explain(&printed.world, printed.planner, d))
            .collect();
        let evaluation = &texts[0][3].1;
        assert!(
            evaluation.contains("α·B·C, eq. 9 as printed"),
            "{evaluation}"
        );
        let choice = &texts[0][4].1;
        assert!(choice.contains("·0·1 = "), "B·C in the equation: {choice}");
        let later = &texts[10][4].1;
        assert!(later.contains("·0·1000 = "), "C = T, a number: {later}");
        let hidden = texts.iter().flatten().any(|(title, text)| {
            title == "The other reading of F"
                && text.starts_with("The printed α·B·C is 0 inside the DP, so C has no effect here")
        });
        assert!(hidden, "no displacement names the hidden revisit");
        // The sum's run says what the printed F would do instead, in the same words.
        let sum = run("u_trap");
        let any = sum.displacements.iter().any(|d| {
            other_reading_text(&sum.world, d).contains("F as printed (reading = \"paper\")")
        });
        assert!(any);
    }

    #[test]
    fn the_units_paragraph_gives_the_terms_share_and_names_the_scaled_option() {
        let s1 = run("s1");
        let d = &s1.displacements[3];
        let t = d.chosen_candidate().unwrap().terms;
        let text = units_text(&s1.world, &t);
        let share = format!("{:.2} %", 100.0 * t.repulsion / t.d_of);
        assert!(
            text.contains(&share) && text.contains("100× less"),
            "{text}"
        );
        assert!(text.contains("repulsion = \"scaled\""), "{text}");
        let mut w = s1.world.clone();
        w.planner.repulsion = crate::world::Repulsion::Scaled;
        assert!(units_text(&w, &t).contains("α·R²/d^O (repulsion = \"scaled\", R = 2.75 cm)"));
    }

    #[test]
    fn a_revisit_shows_c_as_the_penalty_times_the_visits() {
        // Without the map the nested trap fills with revisits: C = T·visits.
        let path = format!("{}/worlds/nested_trap.toml", env!("CARGO_MANIFEST_DIR"));
        let mut w = crate::world::load_world(path).unwrap();
        w.planner.escape = crate::world::Escape::Grow;
        w.planner.max_displacements = 80;
        let run = crate::sim::simulate(&w, crate::planner::PlannerKind::Dpna);
        let d = run
            .displacements
            .iter()
            .find(|d| d.chosen_candidate().is_some_and(|c| c.terms.visits > 1))
            .expect("the nested trap revisits");
        let visits = d.chosen_candidate().unwrap().terms.visits;
        let text = explain(&run.world, run.planner, d)
            .into_iter()
            .find(|(t, _)| t.starts_with("5. Choice"))
            .unwrap()
            .1;
        assert!(text.contains(&format!("T·{visits}")), "{text}");
    }

    #[test]
    fn n_counts_the_samples_and_says_when_the_goal_and_the_escape_rule_add_to_it() {
        let s1 = run("s1");
        let last = s1.displacements.last().unwrap();
        let text = &explain(&s1.world, s1.planner, last)[2].1;
        let n = s1.world.planner.candidates as usize;
        assert_eq!(last.candidates.len(), n + 1, "the goal is a candidate");
        assert!(text.starts_with(&format!("N = {n} points")), "{text}");
        assert!(text.contains("the goal lies within r_d"), "{text}");
        assert!(
            !explain(&s1.world, s1.planner, &s1.displacements[0])[2]
                .1
                .contains("goal")
        );
        // The corridor grows r_d and N by the escape rule: the file's values are named.
        let corridor = run("corridor");
        let grown = corridor
            .displacements
            .iter()
            .find(|d| d.escape_steps > 0 && d.local_objective() != Some(d.goal))
            .expect("the corridor grows r_d");
        let text = &explain(&corridor.world, corridor.planner, grown)[2].1;
        assert!(
            text.starts_with(&format!("N = {} points", grown.candidates.len())),
            "{text}"
        );
        assert!(
            text.contains(&format!(
                "the file's N = {}",
                corridor.world.planner.candidates
            )),
            "{text}"
        );
        assert!(text.contains("every safe point was a revisit"), "{text}");
        assert!(!text.contains("mover"), "{text}");
        // Head-on: a mover corners the robot, and r_d grows for that too.
        let head_on = run("head_on");
        let cornered = head_on
            .displacements
            .iter()
            .find(|d| d.escape_steps > 0 && d.evasion == crate::planner::Evasion::NothingSafe)
            .expect("the disc corners the robot once");
        let text = &explain(&head_on.world, head_on.planner, cornered)[2].1;
        assert!(text.contains("safe from a mover coming"), "{text}");
        // One disc, many candidates it rules out: the counts read as words do.
        let evaluation = &explain(&head_on.world, head_on.planner, cornered)[3].1;
        let ruled_out = cornered
            .candidates
            .iter()
            .filter(|c| c.terms.moving_conflict())
            .count();
        assert!(ruled_out > 1);
        for part in [
            "1 moving obstacle is sensed".to_owned(),
            format!("({ruled_out} candidates, drawn in orange"),
        ] {
            assert!(evaluation.contains(&part), "{part}: {evaluation}");
        }
    }

    #[test]
    fn the_gas_candidates_are_its_individuals_and_its_evasion_ranks_dpnas_samples() {
        let path = format!("{}/worlds/head_on.toml", env!("CARGO_MANIFEST_DIR"));
        let w = crate::world::load_world(path).unwrap();
        let run = crate::sim::simulate(&w, crate::planner::PlannerKind::DpnaGa);
        let p = &run.world.planner;
        let first = &run.displacements[0];
        let (title, text) = &explain(&run.world, run.planner, first)[2];
        assert!(title.contains("DPNA-GA"), "{title}");
        // J first, then J - 1 new ones a generation (the best is carried over).
        let evaluated = p.ga_population * (p.ga_generations + 1) - p.ga_generations;
        assert_eq!(first.candidates.len(), evaluated as usize);
        for part in [
            format!("J = {} points", p.ga_population),
            format!("H = {} generations", p.ga_generations),
            format!("{evaluated} individuals are evaluated"),
        ] {
            assert!(text.contains(&part), "{part}: {text}");
        }
        assert!(!text.contains("are spread"), "{text}");
        // Where the disc threatens the robot no GA runs: DPNA's samples are ranked.
        let evasion = run
            .displacements
            .iter()
            .find(|d| d.evasion == crate::planner::Evasion::Evaded)
            .expect("the GA's robot evades the disc");
        let (title, text) = &explain(&run.world, run.planner, evasion)[2];
        assert!(title.contains("eq. 7-8"), "{title}");
        assert!(
            text.starts_with(&format!(
                "N = {} points are spread",
                evasion.candidates.len()
            )),
            "{text}"
        );
        assert!(text.contains("DPNA-GA runs no GA"), "{text}");
        // DPNA's own samples are not explained away.
        let by_dpna = &explain(&run.world, crate::planner::PlannerKind::Dpna, evasion)[2].1;
        assert!(!by_dpna.contains("DPNA-GA"), "{by_dpna}");
    }

    #[test]
    fn a_plan_made_on_the_move_says_where_the_scan_was_taken() {
        let path = format!("{}/worlds/s1.toml", env!("CARGO_MANIFEST_DIR"));
        let mut w = crate::world::load_world(path).unwrap();
        w.controller.motion = crate::world::Motion::Continuous;
        let run = crate::sim::simulate(&w, crate::planner::PlannerKind::Dpna);
        let d = run
            .displacements
            .iter()
            .find(|d| d.planned_from.is_some())
            .unwrap();
        let from = d.planned_from.unwrap();
        let texts = explain(&run.world, run.planner, d);
        assert!(
            texts[0]
                .1
                .contains(&format!("scanned at ({:.2}, {:.2})", from.x, from.y)),
            "{}",
            texts[0].1
        );
        let motion = &texts
            .iter()
            .find(|(t, _)| t.starts_with("6. Motion"))
            .unwrap()
            .1;
        assert!(motion.starts_with("Continuous motion"), "{motion}");
        // At rest, stop mode's words.
        assert!(
            explain(&run.world, run.planner, &run.displacements[0])[0]
                .1
                .starts_with("The robot stands")
        );
    }

    #[test]
    fn why_this_point_names_the_rule_and_compares_the_terms() {
        let s1 = run("s1");
        let why = |d: &Displacement| decision_text(d);
        let last = s1.displacements.last().unwrap();
        assert!(
            why(last).starts_with("The goal lies within r_d"),
            "{}",
            why(last)
        );
        // Somewhere in S1 the repulsion or B keeps the robot off the straight way; every
        // text names both points' terms.
        let texts: Vec<String> = s1.displacements.iter().map(why).collect();
        assert!(
            texts
                .iter()
                .any(|t| t.starts_with("The repulsion decided") || t.starts_with("B decided")),
            "{texts:#?}"
        );
        for (d, t) in s1.displacements.iter().zip(&texts) {
            let c = d.chosen_candidate().unwrap();
            assert!(t.contains(&terms_line(&c.terms)), "{t}");
            assert!(t.contains(" Against "), "{t}");
        }
        // Where a mover blocked the way, the robot waited: the text says so and for how long.
        let waits: Vec<(String, f32)> = ["gap_shutter", "head_on", "overtake", "patrol_goal"]
            .into_iter()
            .flat_map(|w| run(w).displacements)
            .filter(|d| d.evasion == crate::planner::Evasion::Waited)
            .map(|d| (why(&d), d.wait_s))
            .collect();
        assert!(
            !waits.is_empty(),
            "no shipped dynamic world waits for a mover"
        );
        for (t, wait) in &waits {
            assert!(
                t.starts_with("A moving obstacle blocks the way")
                    && t.contains(&format!("waits {wait:.2} s")),
                "{t}"
            );
        }
        // The U trap turns back on its revisit penalty.
        let u = run("u_trap");
        assert!(
            u.displacements
                .iter()
                .any(|d| decision_text(d).starts_with("The revisit penalty decided")),
            "no displacement of the U trap names the revisit penalty"
        );
    }
}
