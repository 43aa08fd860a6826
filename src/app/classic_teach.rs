//! The Teach tab's and the inspector's page for a classic planner's period
//! ([`crate::planner::classic`]): its equations with this period's numbers.

use crate::planner::Displacement;
use crate::planner::classic::{ClassicStep, ClassicTrace, bug2};
use crate::world::World;

fn deg(a: f32) -> String {
    format!("{:.0}°", crate::geom::wrap_2pi(a).to_degrees())
}

fn vec(v: glam::Vec2) -> String {
    format!("({:.2}, {:.2})", v.x, v.y)
}

/// The sections of period `d` of a classic planner (title, text), in order.
pub fn explain(world: &World, d: &Displacement, step: &ClassicStep) -> Vec<(String, String)> {
    let p = &world.planner;
    let k = crate::sim::classic_kinematics(world);
    let mut out = vec![(
        "1. Scan (the same as DPNA's)".to_owned(),
        format!(
            "At u_R = {} heading α = {}, the robot's K = {} rays of range d_max = {:.2} sense \
             L = {} obstacle points within r_pv = {:.2}: everything this planner knows of the \
             world. It commands (v, w) for the next Δt_c = {} s; each period is one \
             displacement, so M counts periods.",
            vec(d.position),
            deg(d.heading),
            d.scan.len(),
            p.max_range,
            d.obstacle_count(),
            d.virtual_radius,
            p.classic_period
        ),
    )];
    match &step.trace {
        ClassicTrace::Apf(t) => {
            out.push((
                "2. The potential field (Khatib 1986)".to_owned(),
                format!(
                    "U = U_att + U_rep, lengths in robot radii R = {:.3}. U_att = ζ·d, conic (ζ = \
                     {}), quadratic only within ξ of the goal; each sensed point o at clearance \
                     ρ < ρ₀ = {:.2} R adds U_rep = w·η(1/ρ − 1/ρ₀)²/2 (η = {}, w = γ/π per ray). \
                     The heat map is U over the sensed free space; the small arrows are −∇U.",
                    world.robot.radius,
                    p.apf_attraction,
                    t.influence / world.robot.radius,
                    p.apf_repulsion
                ),
            ));
            out.push((
                "3. The forces here".to_owned(),
                format!(
                    "F_att = {} (|F_att| = {:.2}), F_rep = {} (|F_rep| = {:.2}), F = −∇U = {} \
                     (|F| = {:.2}), pointing at {}.",
                    vec(t.attraction),
                    t.attraction.length(),
                    vec(t.repulsion),
                    t.repulsion.length(),
                    vec(t.force),
                    t.force.length(),
                    deg(t.force.y.atan2(t.force.x))
                ),
            ));
        }
        ClassicTrace::Vfh(t) => {
            let valleys: Vec<String> = t
                .valleys
                .iter()
                .map(|(first, len)| {
                    format!(
                        "{}–{}",
                        deg(*first as f32 * t.sector),
                        deg((*first + len) as f32 * t.sector)
                    )
                })
                .collect();
            out.push((
                "2. The polar histogram (Borenstein & Koren 1991, VFH+)".to_owned(),
                format!(
                    "n = {} sectors of {:.1}°. Each sensed point at distance d has m = 1 − d/d_max \
                     and, enlarged by R + s_m = {:.3}, covers the sectors within asin((R + s_m)/d) \
                     of its bearing; the density is the largest m per sector, smoothed over l = {} \
                     sectors (smoothing only widens what is blocked). The wedges show it: red at \
                     or above τ = {}, green below.",
                    t.len(),
                    t.sector.to_degrees(),
                    k.radius + k.margin,
                    p.vfh_smoothing,
                    t.threshold
                ),
            ));
            out.push((
                "3. Valleys and the steering".to_owned(),
                format!(
                    "{} valley(s): {}. The goal lies at {} (sector {}). Candidates: a narrow \
                     valley's centre, or s_max/2 = {:.0}° inside a wide one's borders, or the \
                     goal's direction when it is free; the least 5·Δ(goal) + 2·Δ(heading) wins: \
                     {}. Speed V = V_max(1 − h_c) = {:.3}, h_c the density straight ahead.",
                    t.valleys.len(),
                    if valleys.is_empty() {
                        "none".to_owned()
                    } else {
                        valleys.join(", ")
                    },
                    deg((d.goal - d.position).to_angle()),
                    t.goal_sector,
                    0.5 * p.vfh_wide,
                    t.steer.map_or("no direction".to_owned(), deg),
                    t.speed
                ),
            ));
        }
        ClassicTrace::Dwa(t) => {
            let [v_lo, v_hi, w_lo, w_hi] = t.window;
            let admissible = t.rollouts.iter().filter(|r| r.score.is_finite()).count();
            out.push((
                "2. The dynamic window (Fox, Burgard & Thrun 1997)".to_owned(),
                format!(
                    "From (v, w) = ({:.3}, {:.2}) the robot reaches, within Δt_c under a = {:.3} \
                     and 2a/L = {:.2}: v from {:.3} to {:.3}, w from {:.2} to {:.2}. Of its {} × {} \
                     samples, {} keep both wheels within V = {:.3}.",
                    t.now.v,
                    t.now.w,
                    k.accel,
                    k.turn_accel(),
                    v_lo,
                    v_hi,
                    w_lo,
                    w_hi,
                    p.dwa_v_samples,
                    p.dwa_w_samples,
                    t.rollouts.len(),
                    k.cruise
                ),
            ));
            out.push((
                "3. Rollouts and the score".to_owned(),
                format!(
                    "Each pair is rolled out over T_h = {} s; dist is the arc length before the \
                     body comes within s_m of a sensed point; it is admissible when the robot \
                     can still stop before that, v·Δt_c + v²/(2a) ≤ dist: {} of {}. G = α·heading \
                     + β·dist + γ·velocity (α = {}, β = {}, γ = {}; each term from 0 to 1). {}",
                    t.horizon,
                    admissible,
                    t.rollouts.len(),
                    p.dwa_heading,
                    p.dwa_clearance,
                    p.dwa_velocity,
                    match t.chosen {
                        Some(i) => {
                            let r = &t.rollouts[i];
                            format!(
                                "The best: (v, w) = ({:.3}, {:.2}), G = {:.3}, dist = {}.",
                                r.command.v,
                                r.command.w,
                                r.score,
                                if r.dist.is_finite() {
                                    format!("{:.3}", r.dist)
                                } else {
                                    "no collision within T_h".to_owned()
                                }
                            )
                        }
                        None => "No pair is admissible.".to_owned(),
                    }
                ),
            ));
        }
        ClassicTrace::Bug2(t) => {
            out.push((
                "2. The m-line (Lumelsky & Stepanov 1987)".to_owned(),
                format!(
                    "The m-line runs from where the leg began, {}, to the goal {}. Along it the \
                     robot heads for the goal until a sensed point lies in its corridor nearer \
                     than R + d_w + its braking distance: a hit point H.",
                    vec(t.m_line.0),
                    vec(t.m_line.1)
                ),
            ));
            out.push((
                "3. Mode now".to_owned(),
                match t.mode {
                    bug2::Mode::ToGoal => format!(
                        "Along the m-line{}.",
                        t.leave.map_or(String::new(), |l| format!(
                            ", since it left the boundary at {}",
                            vec(l)
                        ))
                    ),
                    bug2::Mode::Following => format!(
                        "Following the boundary with the obstacle on the right, d_w = {:.3} beyond \
                         the body, since H = {}{}. It leaves where it meets the m-line nearer to \
                         the goal than H with the way free; meeting H again, it gives up.",
                        p.bug_wall_distance.unwrap_or(0.5 * world.robot.radius),
                        t.hit.map_or("?".to_owned(), vec),
                        t.wall.map_or(String::new(), |w| format!(
                            ", keeping off the point {}",
                            vec(w)
                        ))
                    ),
                },
            ));
        }
    }
    out.push((
        "4. The command".to_owned(),
        match step.command {
            Some(c) => format!(
                "(v, w) = ({:.3}, {:.2}) for Δt_c, within the same limits as DPNA's continuous \
                 motion (|v| + L|w|/2 ≤ {:.3}, accelerations a and 2a/L), and no faster than the \
                 robot can stop before a sensed point on this arc. The SMC tracks that arc; it \
                 ends at the star. Outcome: {:?}.",
                c.v, c.w, k.cruise, d.motion_end
            ),
            None if step.stalled => format!(
                "None: the robot stayed within R/2 for {} periods, the oscillation of a local \
                 minimum. The run ends stuck here.",
                crate::planner::classic::STALL_PERIODS
            ),
            None => "None: nothing to command (F vanishes, no valley, no admissible pair, or H \
                     met again). The run ends stuck here."
                .to_owned(),
        },
    ));
    out
}

#[cfg(test)]
mod tests {
    use crate::planner::PlannerKind;

    #[test]
    fn every_classic_page_gives_its_equations_and_this_periods_numbers() {
        let path = concat!(env!("CARGO_MANIFEST_DIR"), "/worlds/s1.toml");
        let world = crate::world::load_world(path).unwrap();
        for (kind, says) in [
            (PlannerKind::Apf, "Khatib"),
            (PlannerKind::Vfh, "polar histogram"),
            (PlannerKind::Dwa, "dynamic window"),
            (PlannerKind::Bug2, "m-line"),
        ] {
            let run = crate::sim::simulate(&world, kind);
            let d = &run.displacements[run.displacements.len() / 2];
            let step = d.classic.as_ref().expect("a classic period");
            let page = super::explain(&world, d, step);
            let text: String = page.iter().map(|(t, b)| format!("{t}\n{b}\n")).collect();
            assert!(text.contains(says), "{kind:?}: {text}");
            let c = step.command.expect("moving mid-run");
            assert!(text.contains(&format!("{:.3}", c.v)), "{kind:?}: {text}");
            assert_eq!(page.len(), 4, "{kind:?}");
        }
    }
}
