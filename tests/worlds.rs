//! Every world in worlds/: it loads, saves and loads back identical, and both planners reach
//! the goal without touching anything along the whole tracked trajectory (checked with the
//! independent geometry of tests/common).

mod common;

use dpna::planner::{Evasion, PlannerKind};
use dpna::sim::{RunStatus, simulate};
use dpna::world::{Escape, Reading, World, load_world, parse_world, world_to_toml};

fn worlds() -> Vec<(String, World)> {
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/worlds");
    let mut v: Vec<_> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .collect();
    v.sort();
    assert!(
        v.len() >= 9,
        "the paper's six worlds and the teaching worlds"
    );
    v.into_iter()
        .map(|p| (p.display().to_string(), load_world(&p).unwrap()))
        .collect()
}

#[test]
fn the_paper_worlds_are_there_by_name() {
    for name in [
        "s1",
        "s2a",
        "s2b",
        "s3",
        "s4",
        "s1_dynamic",
        "u_trap",
        "corridor",
        "clutter",
    ] {
        let path = format!("{}/worlds/{name}.toml", env!("CARGO_MANIFEST_DIR"));
        load_world(&path).unwrap_or_else(|e| panic!("{e}"));
    }
    let s1 = load_world(concat!(env!("CARGO_MANIFEST_DIR"), "/worlds/s1.toml")).unwrap();
    assert_eq!(s1.start.position, glam::Vec2::new(5.0, 5.0));
    assert_eq!(s1.goals, vec![glam::Vec2::new(30.0, 25.0)]);
}

#[test]
fn save_then_load_is_identical() {
    for (path, w) in worlds() {
        let text = world_to_toml(&w);
        let back = parse_world(&text, "saved").unwrap_or_else(|e| panic!("{path}: {e}\n{text}"));
        assert_eq!(back, w, "{path}");
        let file = std::env::temp_dir().join(format!("dpna-roundtrip-{}.toml", std::process::id()));
        dpna::world::save_world(&w, &file).unwrap();
        assert_eq!(load_world(&file).unwrap(), w, "{path} via save_world");
        std::fs::remove_file(&file).unwrap();
    }
}

fn reaches_without_collision(kind: PlannerKind, only: Option<&[&str]>) {
    for (path, w) in worlds() {
        let stem = std::path::Path::new(&path)
            .file_stem()
            .unwrap()
            .to_string_lossy()
            .to_string();
        if only.is_some_and(|names| !names.contains(&stem.as_str())) {
            continue;
        }
        // A world of the printed reading shows where it fails (its own test below).
        if w.planner.reading == Reading::Paper {
            continue;
        }
        let run = simulate(&w, kind);
        assert_eq!(run.status, RunStatus::Reached, "{path} with {kind:?}");
        let last = run.trajectory.last().unwrap();
        let goal = w.final_goal();
        let dist =
            ((last.pose.x - goal.x as f64).powi(2) + (last.pose.y - goal.y as f64).powi(2)).sqrt();
        assert!(
            dist <= w.planner.tolerance as f64 + 1e-6,
            "{path}: {dist} from the goal"
        );
        let clearance = common::run_min_clearance(&run);
        assert!(
            clearance >= 0.0,
            "{path} with {kind:?}: min clearance {clearance}"
        );
        let lib = dpna::metrics::min_clearance(&run);
        assert!(
            (lib - clearance).abs() < 1e-3,
            "{path}: metrics {lib} vs independent {clearance}"
        );
    }
}

#[test]
fn dpna_reaches_every_world_without_collision() {
    reaches_without_collision(PlannerKind::Dpna, None);
}

/// Whether `w` starts off its reference (and corrects that in its first displacement).
fn corrects_first(w: &World) -> bool {
    let c = &w.controller;
    c.initial_x_e != 0.0 || c.initial_y_e != 0.0 || c.initial_alpha_e_deg != 0.0
}

/// Wheel-speed sign changes of V_R in each displacement of `run`, the largest. A world with
/// an initial tracking error ([controller] initial_x_e, ...) corrects it in its first
/// displacement, a swing of the wheels each way (5 sign changes in s1_initial_error, where
/// chattering makes hundreds): that displacement is left out here, and
/// `the_initial_tracking_error_starts_as_written_and_converges` checks its convergence.
fn most_flips_in_one_displacement(run: &dpna::sim::Run) -> usize {
    let c = &run.world.controller;
    let corrects_first =
        c.initial_x_e != 0.0 || c.initial_y_e != 0.0 || c.initial_alpha_e_deg != 0.0;
    let mut flips = vec![0usize; run.displacements.len() + 1];
    for p in run.trajectory.windows(2) {
        if p[0].control.v_right.signum() != p[1].control.v_right.signum() {
            flips[p[1].displacement as usize] += 1;
        }
    }
    if corrects_first {
        flips[0] = 0;
    }
    flips.into_iter().max().unwrap_or(0)
}

/// The sliding mode controller does not chatter in any shipped world: V_R changes sign at most
/// 4 times in any one displacement (at its ends: the stop, the turn in place), and the
/// tracking error stays small. Before the controller read s2 as atan(v_r y_e / kappa), with
/// its own angle boundary layer, S2a flipped V_R in 1209 of 2221 steps.
#[test]
fn the_controller_does_not_chatter_in_any_world() {
    for (path, w) in worlds() {
        let run = simulate(&w, PlannerKind::Dpna);
        let t = &run.trajectory;
        let most = most_flips_in_one_displacement(&run);
        assert!(
            most <= 4,
            "{path}: V_R changes sign {most} times in one displacement"
        );
        assert!(
            w.controller.loop_warnings().is_empty(),
            "{path}: {:?}",
            w.controller.loop_warnings()
        );
        // Past the correction of an initial error (checked on its own).
        let skip = corrects_first(&w);
        let tracked: Vec<f64> = t
            .iter()
            .filter(|s| !(skip && s.displacement == 0))
            .map(|s| s.control.error.alpha)
            .collect();
        let rms_alpha = (tracked.iter().map(|a| a * a).sum::<f64>() / tracked.len() as f64).sqrt();
        assert!(rms_alpha < 0.02, "{path}: rms alpha_e {rms_alpha} rad");
    }
}

/// The same for the BARN worlds (in metres, with the Jackal), when the shared
/// benchmarks are beside the repository (as in CI): all 50.
#[test]
fn the_controller_does_not_chatter_in_barn_worlds() {
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/../shared/benchmarks/barn");
    let Ok(entries) = std::fs::read_dir(dir) else {
        eprintln!("skipped: no {dir}");
        return;
    };
    let mut paths: Vec<_> = entries
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .collect();
    paths.sort();
    assert_eq!(paths.len(), 50);
    for path in &paths {
        let w = load_world(path).unwrap();
        let run = simulate(&w, PlannerKind::Dpna);
        let most = most_flips_in_one_displacement(&run);
        assert!(
            most <= 4,
            "{}: {most} flips in one displacement",
            path.display()
        );
    }
}

/// The GA baseline on the paper's worlds. (On the teaching corridor it gets stuck: none of its
/// J*(H+1) = 310 individuals lands in the thin safe part of the disk; README says so.)
#[test]
fn dpna_ga_reaches_the_paper_worlds_without_collision() {
    reaches_without_collision(
        PlannerKind::DpnaGa,
        Some(&["s1", "s1_dynamic", "s2a", "s2b", "s3", "s4"]),
    );
}

/// The GA baseline among moving obstacles, in both motion modes: its population gathers where
/// F is least, which is in a coming mover's way, so its evasion ranks DPNA's samples over the
/// disk (it collided head-on before).
#[test]
fn dpna_ga_reaches_the_dynamic_worlds_without_collision() {
    for name in [
        "head_on",
        "gap_shutter",
        "overtake",
        "patrol_goal",
        "s1_dynamic",
    ] {
        let path = format!("{}/worlds/{name}.toml", env!("CARGO_MANIFEST_DIR"));
        let mut w = load_world(&path).unwrap();
        for motion in dpna::world::Motion::ALL {
            w.controller.motion = motion;
            let run = simulate(&w, PlannerKind::DpnaGa);
            assert_eq!(run.status, RunStatus::Reached, "{name}, {motion:?}");
            let clearance = common::run_min_clearance(&run);
            assert!(clearance >= 0.0, "{name}, {motion:?}: {clearance}");
        }
    }
}

#[test]
fn teaching_worlds_use_the_default_planner_settings() {
    let defaults = dpna::world::PlannerParams::default();
    for name in ["u_trap", "corridor", "clutter", "nested_trap"] {
        let w = load_world(format!("{}/worlds/{name}.toml", env!("CARGO_MANIFEST_DIR"))).unwrap();
        assert_eq!(w.planner, defaults, "{name} must not tune the planner");
    }
}

#[test]
fn the_dynamic_world_replans_around_its_moving_obstacle() {
    let w = load_world(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/worlds/s1_dynamic.toml"
    ))
    .unwrap();
    let run = simulate(&w, PlannerKind::Dpna);
    let replans = run
        .displacements
        .iter()
        .filter(|d| d.motion_end == dpna::planner::MotionEnd::Replanned)
        .count();
    assert!(
        replans >= 1,
        "the moving obstacle should force at least one replan"
    );
}

#[test]
fn a_new_goal_mid_run_replans_from_the_current_state() {
    let w = load_world(concat!(env!("CARGO_MANIFEST_DIR"), "/worlds/s2a.toml")).unwrap();
    let run = simulate(&w, PlannerKind::Dpna);
    let t = run.duration() * 0.4;
    let new_goal = glam::Vec2::new(1600.0, 1200.0);
    let resumed = dpna::sim::replan_from(&run, t, vec![new_goal]).run();
    assert_eq!(resumed.status, RunStatus::Reached);
    // The trace up to t is kept as it was.
    let i = run.sample_index_at(t);
    assert_eq!(resumed.trajectory[..=i], run.trajectory[..=i]);
    let last = resumed.trajectory.last().unwrap();
    assert!(((last.pose.x - 1600.0).powi(2) + (last.pose.y - 1200.0).powi(2)).sqrt() <= 5.0);
    assert!(common::run_min_clearance(&resumed) >= 0.0);
}

#[test]
fn goals_are_visited_in_order() {
    let mut w = load_world(concat!(env!("CARGO_MANIFEST_DIR"), "/worlds/s1.toml")).unwrap();
    let (first, second) = (glam::Vec2::new(35.0, 5.0), glam::Vec2::new(30.0, 25.0));
    w.goals = vec![first, second];
    let xi = w.planner.tolerance;
    let run = simulate(&w, PlannerKind::Dpna);
    assert_eq!(run.status, RunStatus::Reached);
    // The goal index never goes back, and both legs are planned.
    let legs: Vec<usize> = run.displacements.iter().map(|d| d.goal_index).collect();
    assert!(legs.windows(2).all(|p| p[0] <= p[1]), "{legs:?}");
    assert_eq!((legs[0], *legs.last().unwrap()), (0, 1));
    // Every displacement of the first leg plans towards the first goal, and the second leg
    // starts where the first goal was reached (within xi).
    let switch = legs.iter().position(|&g| g == 1).unwrap();
    assert!(run.displacements[..switch].iter().all(|d| d.goal == first));
    assert!(
        (run.displacements[switch].position - first).length() <= xi,
        "the second leg starts at {}, not at the first goal",
        run.displacements[switch].position
    );
    assert!(run.displacements[switch..].iter().all(|d| d.goal == second));
    assert!(common::run_min_clearance(&run) >= 0.0);
}

/// Moving the last goal while the robot is on its way there (the app's goal drag during
/// playback) keeps the goals already reached: the robot does not go back to goal 1.
#[test]
fn moving_a_goal_mid_run_keeps_the_goals_already_reached() {
    let mut w = load_world(concat!(env!("CARGO_MANIFEST_DIR"), "/worlds/s1.toml")).unwrap();
    let (first, second) = (glam::Vec2::new(35.0, 5.0), glam::Vec2::new(30.0, 25.0));
    w.goals = vec![first, second];
    let run = simulate(&w, PlannerKind::Dpna);
    // Two displacements into the second leg: away from the first goal.
    let on_second = run
        .displacements
        .iter()
        .filter(|d| d.goal_index == 1)
        .nth(2)
        .unwrap();
    assert!((on_second.position - first).length() > 2.0);
    let t = on_second.time + 0.5;
    let moved = glam::Vec2::new(28.0, 22.0);
    let resumed = dpna::sim::replan_from(&run, t, vec![first, moved]).run();
    assert_eq!(resumed.status, RunStatus::Reached);
    let later: Vec<_> = resumed
        .displacements
        .iter()
        .filter(|d| d.time >= t)
        .collect();
    assert!(!later.is_empty());
    assert!(
        later.iter().all(|d| d.goal_index == 1 && d.goal == moved),
        "after the edit every displacement heads for the moved second goal"
    );
    let end = resumed.trajectory.last().unwrap();
    assert!(((end.pose.x - 28.0).powi(2) + (end.pose.y - 22.0).powi(2)).sqrt() <= 0.2);
    assert!(common::run_min_clearance(&resumed) >= 0.0);
}

/// Every local objective of every shipped world, for both planners, is the goal (when it is
/// in reach with a finite F) or else the candidate of smallest finite F (the first of equals),
/// computed here apart from the planner's own choice; where a moving obstacle threatened the
/// robot where it stood, the evasion rule's choice instead: the safe candidate of largest
/// predicted gap, or, none being safe, the goal when its motion touches no mover, else the
/// one clear of static obstacles of largest predicted gap; where the robot waited for a
/// mover, none.
#[test]
fn every_choice_is_the_goal_in_reach_or_the_argmin_of_f() {
    for (path, w) in worlds() {
        for kind in [PlannerKind::Dpna, PlannerKind::DpnaGa] {
            let run = simulate(&w, kind);
            for d in &run.displacements {
                let finite = |c: &&dpna::planner::Candidate| c.terms.f.is_finite();
                let goal = d
                    .candidates
                    .iter()
                    .position(|c| c.point == d.goal && c.terms.f.is_finite());
                let mut argmin: Option<usize> = None;
                for (i, c) in d.candidates.iter().enumerate().filter(|(_, c)| finite(c)) {
                    if argmin.is_none_or(|b| c.terms.f < d.candidates[b].terms.f) {
                        argmin = Some(i);
                    }
                }
                let by =
                    |ok: &dyn Fn(&dpna::planner::Terms) -> bool,
                     key: &dyn Fn(&dpna::planner::Terms) -> (f32, f32)| {
                        let mut best: Option<usize> = None;
                        for (i, c) in d
                            .candidates
                            .iter()
                            .enumerate()
                            .filter(|(_, c)| ok(&c.terms))
                        {
                            let better = best.is_none_or(|b| {
                                let (k, kb) = (key(&c.terms), key(&d.candidates[b].terms));
                                k > kb || (k == kb && c.terms.f < d.candidates[b].terms.f)
                            });
                            if better {
                                best = Some(i);
                            }
                        }
                        best
                    };
                // The printed reading has no goal override.
                let printed = w.planner.reading == Reading::Paper;
                let expected = match d.evasion {
                    Evasion::None if printed => argmin,
                    Evasion::None => goal.or(argmin),
                    Evasion::Evaded => by(&|t| t.f.is_finite(), &|t| (t.mover_clearance, 0.0)),
                    // A mover ruled out nearer candidates: argmin F of what is left.
                    Evasion::Detoured => goal.or(argmin),
                    Evasion::Waited => None,
                    Evasion::NothingSafe => {
                        let static_clear =
                            |t: &dpna::planner::Terms| !t.outside_dp && !t.unsafe_path;
                        let goal_untouched = d.candidates.iter().position(|c| {
                            c.point == d.goal
                                && static_clear(&c.terms)
                                && c.terms.time_to_contact.is_infinite()
                        });
                        goal_untouched.or(by(&static_clear, &|t| {
                            (t.mover_clearance, t.time_to_contact)
                        }))
                    }
                };
                assert_eq!(
                    d.chosen, expected,
                    "{path} {kind:?} displacement {}",
                    d.index
                );
            }
        }
    }
}

/// What the escape rule's growth does, measured without the map (`escape = "grow"`): the
/// visit-counted revisit penalty alone gets the robot out of the U trap (the same 30
/// displacements without the growth), and the growth shortens the S corridor (109
/// displacements with it, 156 without).
#[test]
fn the_escape_rule_shortens_the_corridor_but_the_u_trap_needs_only_the_revisit_penalty() {
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/worlds");
    let count = |name: &str, escape: u32| {
        let mut w = load_world(format!("{dir}/{name}.toml")).unwrap();
        w.planner.escape_growth = escape;
        w.planner.escape = Escape::Grow;
        let run = simulate(&w, PlannerKind::Dpna);
        assert_eq!(
            run.status,
            RunStatus::Reached,
            "{name}, escape_growth {escape}"
        );
        (
            run.displacement_count(),
            run.displacements
                .iter()
                .map(|d| d.escape_steps)
                .sum::<u32>(),
        )
    };
    let (with, grown) = count("corridor", 3);
    let (without, _) = count("corridor", 0);
    assert!(grown > 0, "the rule acts in the corridor");
    assert!(
        without as f64 > 1.3 * with as f64,
        "{with} with the rule, {without} without"
    );
    assert_eq!(count("u_trap", 3).0, count("u_trap", 0).0);
}

/// A trap inside a trap: the growth and the revisit penalty alone leave the robot in the
/// inner trap; routing through the map once trapped (the default) gets it out, without a
/// contact, and only after the escape rule was spent.
#[test]
fn the_nested_trap_needs_the_map() {
    let mut w = load_world(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/worlds/nested_trap.toml"
    ))
    .unwrap();
    assert_eq!(w.planner, dpna::world::PlannerParams::default());
    let run = simulate(&w, PlannerKind::Dpna);
    assert_eq!(run.status, RunStatus::Reached);
    assert!(common::run_min_clearance(&run) >= 0.0);
    let first = run
        .displacements
        .iter()
        .position(|d| d.routed)
        .expect("the leg routes");
    assert!(first > 0, "the map is the last resort, not the first");
    assert!(run.displacements[first..].iter().all(|d| d.routed));
    assert!(
        run.displacements[first].route.len() >= 2,
        "the route out is recorded"
    );
    w.planner.escape = Escape::Grow;
    w.planner.max_displacements = 400;
    let stuck = simulate(&w, PlannerKind::Dpna);
    assert_eq!(stuck.status, RunStatus::MaxDisplacements);
    assert!(stuck.displacements.iter().all(|d| !d.routed));
    // Where it stays: inside the outer trap (x between its arms' start and back wall).
    let end = *stuck.waypoints.last().unwrap();
    assert!(end.x > 30.0 && end.x < 75.0, "{end}");
}

/// Fig. 15(a): the robot starts off its reference by [controller] initial_x_e = 1, initial_y_e
/// = 1, initial_alpha_e_deg = 30, and the sliding mode controller brings the three errors to
/// zero within the first displacement; a replan before the first motion keeps the error.
#[test]
fn the_initial_tracking_error_starts_as_written_and_converges() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/worlds/s1_initial_error.toml");
    let world = dpna::world::load_world(path).unwrap();
    let run = dpna::sim::simulate(&world, PlannerKind::Dpna);
    assert_eq!(run.status, dpna::sim::RunStatus::Reached);
    let e0 = run.trajectory[0].control.error;
    assert!(
        (e0.x - 1.0).abs() < 1e-5 && (e0.y - 1.0).abs() < 1e-5,
        "{e0:?}"
    );
    assert!((e0.alpha - 30f64.to_radians()).abs() < 1e-6, "{e0:?}");
    // The reference starts at the world's start; the robot does not.
    let s0 = run.trajectory[0];
    assert_eq!((s0.reference.x as f32, s0.reference.y as f32), (5.0, 5.0));
    assert!((s0.pose.x - 5.0).abs() > 0.5);
    let first_end = run.displacements[0].motion_end;
    assert_eq!(first_end, dpna::planner::MotionEnd::Arrived);
    let last_of_first = run
        .trajectory
        .iter()
        .rfind(|s| s.displacement == 0)
        .unwrap()
        .control
        .error;
    let size = |e: dpna::control::TrackingError| e.x.abs().max(e.y.abs()).max(e.alpha.abs());
    assert!(size(last_of_first) < 0.02, "{last_of_first:?}");
    // Without the keys, the same world starts on its reference.
    let mut plain = world.clone();
    plain.controller.initial_x_e = 0.0;
    plain.controller.initial_y_e = 0.0;
    plain.controller.initial_alpha_e_deg = 0.0;
    let e = dpna::sim::simulate(&plain, PlannerKind::Dpna).trajectory[0]
        .control
        .error;
    assert_eq!(size(e), 0.0);
    // Replanned at t = 0 (a goal moved before the robot did): the error is still there.
    let again = dpna::sim::replan_from(&run, 0.0, vec![]).run();
    let e = again.trajectory[1].control.error;
    assert!(size(e) > 0.5, "{e:?}");
}

/// The printed reading (eq. 9's alpha*B*C) against this project's sum, on the U trap with a
/// small body (worlds/u_trap_printed.toml): inside the DP alpha*B*C = 0, so the revisit
/// penalty never acts and the robot stays in the trap for all its displacements, without a
/// contact; the same world read as the sum is reached. The Teach tab's comparison names the
/// hidden revisit, and the F it compares with is the planner's own, for both readings.
#[test]
fn the_printed_reading_stays_in_the_u_trap_where_the_sum_gets_out() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/worlds/u_trap_printed.toml");
    let printed = load_world(path).unwrap();
    assert_eq!(printed.planner.reading, Reading::Paper);
    let mut sum = printed.clone();
    sum.planner.reading = Reading::Sum;
    let stuck = simulate(&printed, PlannerKind::Dpna);
    let out = simulate(&sum, PlannerKind::Dpna);
    assert_eq!(stuck.status, RunStatus::MaxDisplacements);
    assert!(
        common::run_min_clearance(&stuck) >= 0.0,
        "the small body touches nothing"
    );
    assert_eq!(out.status, RunStatus::Reached);
    // In the trap: the last positions are between the arms, short of the back wall.
    let last = *stuck.waypoints.last().unwrap();
    assert!(
        last.x > 20.0 && last.x < 38.0 && last.y > 14.0 && last.y < 36.0,
        "{last}"
    );
    // No escape rule, no map in the printed run.
    assert!(
        stuck
            .displacements
            .iter()
            .all(|d| d.escape_steps == 0 && !d.routed)
    );
    for (run, reading) in [(&stuck, Reading::Paper), (&out, Reading::Sum)] {
        for d in run.displacements.iter().filter(|d| !d.routed) {
            for c in &d.candidates {
                let f = dpna::planner::eval::f_under(
                    &c.terms,
                    reading,
                    run.world.planner.revisit_penalty,
                );
                assert!(
                    f == c.terms.f || (f - c.terms.f).abs() <= 1e-4 * f.abs(),
                    "{reading:?} m = {}: f_under {f} vs planner {}",
                    d.index,
                    c.terms.f
                );
            }
        }
    }
    let reasons: Vec<_> = stuck
        .displacements
        .iter()
        .map(|d| dpna::planner::other_reading(d, &printed.planner).1)
        .collect();
    assert!(
        reasons.contains(&dpna::planner::ReadingDifference::RevisitHidden),
        "{reasons:?}"
    );
}

/// `w` written in a unit `k` times larger (cm to m: k = 100): every length divided by k.
fn in_larger_unit(w: &World, k: f32) -> World {
    use dpna::world::Shape;
    let mut v = w.clone();
    let s = |p: glam::Vec2| p / k;
    if let Some(b) = v.bounds.as_mut() {
        b.min = s(b.min);
        b.max = s(b.max);
    }
    v.start.position = s(v.start.position);
    v.goals = v.goals.iter().map(|g| s(*g)).collect();
    v.obstacles = v
        .obstacles
        .iter()
        .map(|o| match o {
            Shape::Circle { center, radius } => Shape::Circle {
                center: s(*center),
                radius: radius / k,
            },
            Shape::Rect { min, max } => Shape::Rect {
                min: s(*min),
                max: s(*max),
            },
            Shape::Polygon(p) => Shape::Polygon(p.iter().map(|q| s(*q)).collect()),
        })
        .collect();
    v.robot.radius /= k;
    v.robot.wheel_base /= k;
    v.robot.max_wheel_speed /= k;
    v.planner.max_range /= k;
    v.planner.search_radius /= k;
    v.planner.tolerance /= k;
    v.controller.k1 /= k;
    v.controller.boundary_layer /= k;
    v.controller.reference_speed /= k;
    v.controller.lateral_scale /= k * k;
    v
}

/// F adds an inverse length to a length (alpha/d^O + d^of): S1 written in metres instead of
/// centimetres weighs the repulsion 10^4 times more and chooses other points. With `repulsion
/// = "scaled"` (alpha R^2/d^O, a length) the first displacements choose the same points in
/// both units.
#[test]
fn the_scaled_repulsion_makes_the_choice_independent_of_the_unit() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/worlds/s1.toml");
    let cm = load_world(path).unwrap();
    let first_choices = |w: &World, k: f32| -> Vec<glam::Vec2> {
        let mut sim = dpna::sim::Simulation::new(w.clone(), PlannerKind::Dpna);
        for _ in 0..3 {
            sim.step_displacement();
        }
        let run = sim.finish();
        run.displacements
            .iter()
            .filter_map(|d| d.chosen_candidate().map(|c| c.point * k))
            .collect()
    };
    let same = |a: &[glam::Vec2], b: &[glam::Vec2]| {
        a.len() == b.len() && a.iter().zip(b).all(|(p, q)| (*p - *q).length() < 1e-3)
    };
    let plain_cm = first_choices(&cm, 1.0);
    let plain_m = first_choices(&in_larger_unit(&cm, 100.0), 100.0);
    assert_eq!(plain_cm.len(), 3);
    assert!(
        !same(&plain_cm, &plain_m),
        "as printed, the unit changes the choice"
    );
    let mut scaled = cm.clone();
    scaled.planner.repulsion = dpna::world::Repulsion::Scaled;
    let scaled_cm = first_choices(&scaled, 1.0);
    let scaled_m = first_choices(&in_larger_unit(&scaled, 100.0), 100.0);
    assert!(same(&scaled_cm, &scaled_m), "{scaled_cm:?} vs {scaled_m:?}");
    // And the scaled repulsion is a different F from the plain one here.
    assert!(!same(&plain_cm, &scaled_cm));
}
