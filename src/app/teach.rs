//! The teaching panel: what happens in the displacement on screen, in plain sentences, with
//! the paper's equation numbers and the numbers that go into them.

use egui::RichText;

use super::DpnaApp;
use super::view::fmt_f;
use crate::planner::Displacement;
use crate::world::World;

/// The explanation of displacement `d` of a run of `world`, one paragraph per step.
pub fn explain(world: &World, d: &Displacement) -> Vec<(String, String)> {
    let p = &world.planner;
    let k = d.scan.ranges.len();
    let l = d.obstacle_points.len();
    let n = d.candidates.len();
    let alpha = if l > 0 { 1.0 } else { 0.0 };
    let mut out = vec![
        (
            "1. Scan and delimiting polygon (eq. 3-4)".to_owned(),
            format!(
                "The robot stands at u_R = ({:.2}, {:.2}) and turns its n = {} sensors q = {} times: \
                 K = n·q = {} rays of range d_max = {:.2}. Their end points s_k = min(d_k, d_max) \
                 outline the delimiting polygon DP, the free space it can see.",
                d.position.x, d.position.y, p.sensors, p.rotations, k, p.max_range
            ),
        ),
        (
            "2. Virtual polygon and obstacle points (eq. 5-6)".to_owned(),
            format!(
                "r_pv = d_max·(1 − ε) = {:.2}·(1 − {:.2}) = {:.2}. Rays shorter than r_pv hit \
                 something: their end points are the L = {} obstacle points u^O, so α = {}.",
                p.max_range, p.epsilon, d.virtual_radius, l, alpha
            ),
        ),
        (
            "3. Candidates (eq. 7-8)".to_owned(),
            format!(
                "N = {} points are spread over the disk of radius r_d = {:.2} around u_R{}.",
                n,
                d.search_radius,
                if d.escape_steps > 0 {
                    format!(
                        " (grown {} times by 1.5× because every safe point was a revisit)",
                        d.escape_steps
                    )
                } else {
                    String::new()
                }
            ),
        ),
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
        .filter(|c| c.terms.moving_conflict)
        .count();
    let movers = if d.movers.is_empty() {
        String::new()
    } else {
        format!(
            " {} moving obstacle(s) are sensed (where they are, how fast they go) and predicted \
             straight on for {:.1} s: B = ∞ also where the motion to a candidate would meet one \
             ({by_movers} candidates, drawn in orange).{}",
            d.movers.len(),
            d.prediction_horizon,
            match d.evasion {
                crate::planner::Evasion::None => "",
                crate::planner::Evasion::Evaded => {
                    " One would reach the robot where it stands, so the candidate that keeps \
                     clearest of it is chosen, wherever the goal is."
                }
                crate::planner::Evasion::NothingSafe => {
                    " One would reach the robot where it stands and no candidate is safe: the \
                     robot flees to the one whose predicted contact comes latest."
                }
            }
        )
    };
    out.push((
        "4. Evaluation (eq. 9-14)".to_owned(),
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
        ),
    ));
    if d.routed {
        out.push((
            "Trapped: the route through the map (beyond the paper)".to_owned(),
            format!(
                "Earlier in this leg the escape rule was spent (r_d grown {} times) and still \
                 every safe point was a revisit: the robot was in a trap whose way out leads \
                 back through places it had visited, as in a trap inside a trap, where the \
                 revisit penalty C = T only moves it around inside. Since then F's attraction \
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
            let c_text = if t.visits > 0 {
                format!("{per_visit}·{}", t.visits)
            } else {
                "1".to_owned()
            };
            let equation = format!(
                "F = {:.2} + {}/{} + {}·{} + {} = {}",
                t.attraction(),
                alpha,
                d_o,
                alpha,
                c_text,
                if t.b == 0.0 {
                    "0".to_owned()
                } else {
                    fmt_f(t.b)
                },
                fmt_f(t.f)
            );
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
                        "u_lo = the candidate whose predicted contact comes latest (nothing is \
                         safe: a flight, not argmin F)"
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
            out.push((
                "6. Motion (eq. 16-23)".to_owned(),
                format!(
                    "A reference runs from u_R to u_lo at v_r = {:.2}; the sliding mode controller \
                     (k1 = {}, k2 = {}, φ = {}, φ₂ = {}, κ = {}) drives s1 = x_e and \
                     s2 = α_e + atan(v_r·y_e/κ) to zero (eq. 20-23), turning the tracking error \
                     (x_e, y_e, α_e) into v and ω, then wheel speeds V_R, V_L (L = {}). \
                     Outcome: {:?}.",
                    world.controller.reference_speed,
                    world.controller.k1,
                    world.controller.k2,
                    world.controller.boundary_layer,
                    world.controller.boundary_layer_angle,
                    world.controller.lateral_scale,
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

/// Right panel, Teach tab.
pub(super) fn teach(app: &DpnaApp, ui: &mut egui::Ui) {
    let Some(d) = app.run.displacements.get(app.timeline.displacement) else {
        ui.label("No displacement.");
        return;
    };
    ui.heading(format!("What happens in displacement m = {}", d.index));
    for (title, text) in explain(&app.run.world, d) {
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
        let first = explain(&run.world, &run.displacements[0]);
        assert!(first[0].0.contains("eq. 3-4"), "{}", first[0].0);
        assert!(first[1].0.contains("eq. 5-6"), "{}", first[1].0);
        let choice = |d: &Displacement| {
            explain(&run.world, d)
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
        let text = explain(&run.world, d)
            .into_iter()
            .find(|(t, _)| t.starts_with("5. Choice"))
            .unwrap()
            .1;
        assert!(text.contains(&format!("T·{visits}")), "{text}");
    }
}
