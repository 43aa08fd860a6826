//! Property tests over random worlds (random discs, boxes and polygons, random valid robot,
//! planner and controller parameters, seeded by proptest): whatever the outcome (reached,
//! stuck or out of displacements), the robot never touches an obstacle along its tracked
//! trajectory (independent geometry of tests/common), nothing is NaN or infinite, the run
//! ends, and the JSON report parses.

mod common;

use dpna::planner::PlannerKind;
use proptest::prelude::*;
use std::fmt::Write as _;

#[derive(Debug, Clone)]
enum Obstacle {
    Circle(f64, f64, f64),
    Rect(f64, f64, f64, f64),
    /// Centre, radius, vertex count, rotation, per-vertex radius jitter in [-1, 1].
    Polygon(f64, f64, f64, usize, f64, Vec<f64>),
}

fn obstacle(size: f64, r: f64) -> impl Strategy<Value = Obstacle> {
    prop_oneof![
        (0.0..size, 0.0..size, 0.3 * r..4.0 * r).prop_map(|(x, y, rr)| Obstacle::Circle(x, y, rr)),
        (0.0..size, 0.0..size, 0.3 * r..5.0 * r, 0.3 * r..5.0 * r)
            .prop_map(|(x, y, w, h)| Obstacle::Rect(x, y, w, h)),
        (
            0.0..size,
            0.0..size,
            0.5 * r..4.0 * r,
            4usize..9,
            0.0..std::f64::consts::TAU,
            prop::collection::vec(-1.0..1.0f64, 9)
        )
            .prop_map(|(x, y, rr, n, rot, j)| Obstacle::Polygon(x, y, rr, n, rot, j)),
    ]
}

/// Appends the `[[obstacles]]` tables of `obstacles`, every length multiplied by `scale`.
fn write_obstacles(s: &mut String, obstacles: &[Obstacle], scale: f64) {
    for o in obstacles {
        let _ = writeln!(s, "[[obstacles]]");
        match o {
            Obstacle::Circle(x, y, rr) => {
                let _ = writeln!(
                    s,
                    "circle = {{ center = [{}, {}], radius = {} }}",
                    x * scale,
                    y * scale,
                    rr * scale
                );
            }
            Obstacle::Rect(x, y, w, h) => {
                let _ = writeln!(
                    s,
                    "rect = {{ min = [{}, {}], max = [{}, {}] }}",
                    x * scale,
                    y * scale,
                    (x + w) * scale,
                    (y + h) * scale
                );
            }
            Obstacle::Polygon(x, y, rr, n, rot, jitter) => {
                let pts: Vec<String> = (0..*n)
                    .map(|i| {
                        let a = rot + i as f64 * std::f64::consts::TAU / *n as f64;
                        let q = rr * (1.0 + 0.2 * jitter[i]);
                        format!(
                            "[{}, {}]",
                            (x + q * a.cos()) * scale,
                            (y + q * a.sin()) * scale
                        )
                    })
                    .collect();
                let _ = writeln!(s, "polygon = [{}]", pts.join(", "));
            }
        }
    }
}

/// The 1-based index that follows `marker` in a validation `message` ("obstacle #3 ...").
fn named(message: &str, marker: &str) -> Option<usize> {
    message
        .split(marker)
        .nth(1)?
        .split(|c: char| !c.is_ascii_digit())
        .next()?
        .parse()
        .ok()
}

#[allow(clippy::too_many_arguments)]
fn world_text(
    size: f64,
    bounded: bool,
    r: f64,
    planner: (u32, u32, f64, f64, f64, u32, f64, u64, bool),
    speed: f64,
    start: (f64, f64, f64),
    goal: (f64, f64),
    obstacles: &[Obstacle],
) -> String {
    let (sensors, rotations, range_factor, rd_factor, epsilon, candidates, tol, seed, uniform) =
        planner;
    let max_range = range_factor * r;
    let r_d = rd_factor * max_range * (1.0 - epsilon);
    let mut s = String::new();
    let _ = writeln!(s, "name = \"random\"");
    if bounded {
        let _ = writeln!(s, "bounds = {{ min = [0.0, 0.0], max = [{size}, {size}] }}");
    }
    let _ = writeln!(
        s,
        "start = {{ position = [{}, {}], heading_deg = {} }}",
        start.0, start.1, start.2
    );
    let _ = writeln!(s, "goal = [{}, {}]", goal.0, goal.1);
    let _ = writeln!(
        s,
        "[robot]\nradius = {r}\nwheel_base = {}\nmax_wheel_speed = {speed}",
        1.9 * r
    );
    let _ = writeln!(
        s,
        "[planner]\nsensors = {sensors}\nrotations = {rotations}\nmax_range = {max_range}\n\
         epsilon = {epsilon}\nsearch_radius = {r_d}\ncandidates = {candidates}\ntolerance = {}\n\
         max_displacements = 40\nseed = {seed}\nsampler = \"{}\"",
        tol * r,
        if uniform { "uniform" } else { "sunflower" }
    );
    let _ = writeln!(
        s,
        "[controller]\nreference_speed = {}\nboundary_layer = {}",
        0.5 * speed,
        0.02 * r
    );
    write_obstacles(&mut s, obstacles, 1.0);
    s
}

/// The world of `text`, made valid by dropping each obstacle the validator names (one on the
/// start or goal) rather than discarding the world, which would bias the sample towards empty
/// worlds. None when the world is invalid for another reason.
fn valid_world(
    text: &str,
    obstacles: &[Obstacle],
    rebuild: impl Fn(&[Obstacle]) -> String,
) -> Option<dpna::world::World> {
    let mut kept = obstacles.to_vec();
    let mut text = text.to_owned();
    loop {
        match dpna::world::parse_world(&text, "random") {
            Ok(w) => return Some(w),
            Err(e) => {
                kept.remove(named(&e.message, "obstacle #")? - 1);
                text = rebuild(&kept);
            }
        }
    }
}

fn check_run(world: &dpna::world::World, kind: PlannerKind) -> Result<(), TestCaseError> {
    let run = dpna::sim::simulate(world, kind);
    prop_assert!(run.displacements.len() <= world.planner.max_displacements as usize + 1);
    let clearance = common::run_min_clearance(&run);
    prop_assert!(clearance >= 0.0, "{kind:?}: min clearance {clearance}");
    for s in &run.trajectory {
        let c = &s.control;
        for v in [
            s.t,
            s.pose.x,
            s.pose.y,
            s.pose.alpha,
            c.v,
            c.w,
            c.v_right,
            c.v_left,
            c.error.x,
            c.error.y,
            c.error.alpha,
        ] {
            prop_assert!(v.is_finite(), "non-finite value in the trajectory");
        }
        prop_assert!(c.v_right.abs() <= world.robot.max_wheel_speed as f64 + 1e-6);
        prop_assert!(c.v_left.abs() <= world.robot.max_wheel_speed as f64 + 1e-6);
    }
    for d in &run.displacements {
        for cand in &d.candidates {
            let t = &cand.terms;
            prop_assert!(t.d_of.is_finite() && !t.f.is_nan() && !t.d_o.is_nan());
            prop_assert!(t.b == 0.0 || t.b == f32::INFINITY);
        }
        prop_assert!(d.scan.ranges.iter().all(|r| r.is_finite() && *r >= 0.0));
    }
    let json = serde_json::to_string(&dpna::report::plan_report(&run, true)).unwrap();
    let parsed: serde_json::Value = serde_json::from_str(&json).unwrap();
    prop_assert!(parsed["status"].is_string());
    prop_assert!(!json.contains("NaN") && !json.contains("inf"));
    Ok(())
}

/// A classic planner's run: bounded, finite, and honest about contact (collided exactly
/// when the body overlapped something; reached only clear of everything).
fn check_classic_run(world: &dpna::world::World, kind: PlannerKind) -> Result<(), TestCaseError> {
    let run = dpna::sim::simulate(world, kind);
    prop_assert!(run.displacements.len() <= world.planner.max_displacements as usize + 1);
    let clearance = common::run_min_clearance(&run);
    let collided = run.status == dpna::sim::RunStatus::Collided;
    // The simulation's contact test and this one's round apart by far less than this.
    let tolerance = 1e-4 * world.robot.radius as f64;
    if collided {
        prop_assert!(
            clearance < tolerance,
            "{:?}: collided at clearance {}",
            kind,
            clearance
        );
    } else {
        prop_assert!(
            clearance > -tolerance,
            "{:?}: clearance {} but {:?}",
            kind,
            clearance,
            run.status
        );
    }
    for s in &run.trajectory {
        prop_assert!(s.pose.x.is_finite() && s.pose.y.is_finite() && s.control.v.is_finite());
        prop_assert!(s.control.v_right.abs() <= world.robot.max_wheel_speed as f64 + 1e-6);
        prop_assert!(s.control.v_left.abs() <= world.robot.max_wheel_speed as f64 + 1e-6);
    }
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig { max_global_rejects: 100_000, ..common::proptest_config(256) })]

    #[test]
    fn random_worlds_never_collide(
        size in 20.0..60.0f64,
        bounded in prop::bool::weighted(0.7),
        r in 0.5..3.0f64,
        planner in (4u32..17, 6u32..46, 3.0..8.0f64, 0.2..0.9f64, 0.01..0.1f64, 20u32..600, 0.02..0.3f64, any::<u64>(), any::<bool>()),
        speed in 5.0..30.0f64,
        start in (0.0..1.0f64, 0.0..1.0f64, -180.0..180.0f64),
        goal in (0.0..1.0f64, 0.0..1.0f64),
        obstacles in prop::collection::vec(obstacle(60.0, 3.0), 0..25),
    ) {
        let obstacles: Vec<Obstacle> = obstacles
            .into_iter()
            .map(|o| match o {
                Obstacle::Circle(x, y, rr) => Obstacle::Circle(x * size / 60.0, y * size / 60.0, rr * r / 3.0),
                Obstacle::Rect(x, y, w, h) => Obstacle::Rect(x * size / 60.0, y * size / 60.0, w * r / 3.0, h * r / 3.0),
                Obstacle::Polygon(x, y, rr, n, rot, j) => Obstacle::Polygon(x * size / 60.0, y * size / 60.0, rr * r / 3.0, n, rot, j),
            })
            .collect();
        // Start and goal clear of the walls (by 1.2 R), so that every world is valid.
        let inside = |u: f64| 1.2 * r + u * (size - 2.4 * r);
        let text = world_text(
            size,
            bounded,
            r,
            planner,
            speed,
            (inside(start.0), inside(start.1), start.2),
            (inside(goal.0), inside(goal.1)),
            &obstacles,
        );
        let world = valid_world(&text, &obstacles, |obstacles| world_text(
            size,
            bounded,
            r,
            planner,
            speed,
            (inside(start.0), inside(start.1), start.2),
            (inside(goal.0), inside(goal.1)),
            obstacles,
        ));
        let mut world = world.expect("a valid world once the obstacles on start or goal are gone");
        check_run(&world, PlannerKind::Dpna)?;
        check_run(&world, PlannerKind::DpnaGa)?;
        // The classics: one that reaches the goal never touched anything on the way, and one
        // that touched something says so.
        for kind in [PlannerKind::Apf, PlannerKind::Vfh, PlannerKind::Dwa, PlannerKind::Bug2] {
            check_classic_run(&world, kind)?;
        }
        // The same world driven through the local objectives.
        world.controller.motion = dpna::world::Motion::Continuous;
        if dpna::world::budget::check(&world).is_ok() {
            check_run(&world, PlannerKind::Dpna)?;
            check_run(&world, PlannerKind::DpnaGa)?;
        }
    }
}

/// A moving obstacle as generated: start point and direction of its path (in [0, 1] of the
/// room), path length factor, disc radius factor, speed as a share of the reference speed,
/// and its mode.
type Mover = (f64, f64, f64, f64, f64, f64, usize);

/// A world of the Khepera's room (40 x 30 cm) written at `scale` (0.01: metres, 1: cm, 10:
/// mm), with static `obstacles`, `movers`, `goals` in order and controller gains `k1`, `k2`.
fn dynamic_world_text(
    scale: f64,
    obstacles: &[Obstacle],
    movers: &[Mover],
    goals: &[(f64, f64)],
    (k1, k2): (f64, f64),
    seed: u64,
) -> String {
    let r = 2.75;
    let inside = |u: f64, side: f64| scale * (1.3 * r + u * (side - 2.6 * r));
    let mut s = String::new();
    let _ = writeln!(s, "name = \"dynamic\"");
    let _ = writeln!(
        s,
        "bounds = {{ min = [0.0, 0.0], max = [{}, {}] }}",
        40.0 * scale,
        30.0 * scale
    );
    let _ = writeln!(
        s,
        "start = {{ position = [{}, {}], heading_deg = 30.0 }}",
        5.0 * scale,
        5.0 * scale
    );
    let points: Vec<String> = goals
        .iter()
        .map(|g| format!("[{}, {}]", inside(g.0, 40.0), inside(g.1, 30.0)))
        .collect();
    let _ = writeln!(s, "goals = [{}]", points.join(", "));
    let _ = writeln!(
        s,
        "[robot]\nradius = {}\nwheel_base = {}\nmax_wheel_speed = {}",
        r * scale,
        5.3 * scale,
        20.0 * scale
    );
    let _ = writeln!(
        s,
        "[planner]\nmax_range = {}\nsearch_radius = {}\ntolerance = {}\nmax_displacements = 60\nseed = {seed}",
        10.0 * scale,
        4.0 * scale,
        0.2 * scale
    );
    // k1 (a speed), phi (a length) and v_r scale with the unit, kappa with its square: the
    // loop gains k1/phi and v_r^2/kappa stay as in cm.
    let _ = writeln!(
        s,
        "[controller]\nk1 = {}\nk2 = {k2}\nboundary_layer = {}\nreference_speed = {}\nlateral_scale = {}",
        k1 * scale,
        0.05 * scale,
        5.0 * scale,
        scale * scale
    );
    write_obstacles(&mut s, obstacles, scale);
    for &(x, y, dir, len, rr, speed, mode) in movers {
        let (x0, y0) = (inside(x, 40.0), inside(y, 30.0));
        let a = dir * std::f64::consts::TAU;
        let l = scale * (5.0 + 20.0 * len);
        let _ = writeln!(
            s,
            "[[moving_obstacles]]\ncircle = {{ center = [{x0}, {y0}], radius = {} }}\npath = [[{x0}, {y0}], [{}, {}]]\nspeed = {}\nmode = \"{}\"",
            scale * rr,
            x0 + l * a.cos(),
            y0 + l * a.sin(),
            speed * 5.0 * scale,
            ["ping-pong", "loop", "once"][mode]
        );
    }
    s
}

/// The world of `text`, valid: each static obstacle or moving obstacle the validator names
/// (on the start, on a goal, parked on a goal) is dropped, and the text rebuilt.
fn valid_dynamic_world(
    mut obstacles: Vec<Obstacle>,
    mut movers: Vec<Mover>,
    build: impl Fn(&[Obstacle], &[Mover]) -> String,
) -> dpna::world::World {
    loop {
        let text = build(&obstacles, &movers);
        match dpna::world::parse_world(&text, "dynamic") {
            Ok(w) => return w,
            Err(e) => {
                if let Some(k) = named(&e.message, "moving obstacle #") {
                    movers.remove(k - 1);
                } else if let Some(k) = named(&e.message, "obstacle #") {
                    obstacles.remove(k - 1);
                } else {
                    panic!("generated an invalid world: {e}\n{text}");
                }
            }
        }
    }
}

/// Clearance of the robot from the walls and static obstacles only (moving obstacles can
/// still run into the robot: issue 12).
fn static_clearance(run: &dpna::sim::Run) -> f64 {
    let mut world = run.world.clone();
    world.moving_obstacles.clear();
    run.trajectory
        .iter()
        .map(|s| common::clearance(&world, s.pose.x, s.pose.y, s.t))
        .fold(f64::INFINITY, f64::min)
}

fn check_dynamic_run(run: &dpna::sim::Run) -> Result<(), TestCaseError> {
    let w = &run.world;
    let budget = dpna::world::budget::RunBudget::of(w);
    prop_assert!(run.displacements.len() <= w.planner.max_displacements as usize);
    prop_assert!(run.trajectory.len() as u64 <= budget.samples);
    let legs: Vec<usize> = run.displacements.iter().map(|d| d.goal_index).collect();
    prop_assert!(
        legs.windows(2).all(|p| p[0] <= p[1]),
        "goals out of order: {:?}",
        legs
    );
    for s in &run.trajectory {
        prop_assert!(s.pose.x.is_finite() && s.pose.y.is_finite() && s.pose.alpha.is_finite());
        prop_assert!(s.control.v_right.abs() <= w.robot.max_wheel_speed as f64 + 1e-6);
    }
    let clearance = static_clearance(run);
    prop_assert!(
        clearance >= -1e-4 * w.robot.radius as f64,
        "touches a wall or static obstacle: clearance {}",
        clearance
    );
    let json = serde_json::to_string(&dpna::report::plan_report(run, false)).unwrap();
    prop_assert!(!json.contains("NaN"));
    Ok(())
}

proptest! {
    #![proptest_config(common::proptest_config(32))]

    /// Moving obstacles (ping-pong, loop and once paths up to 0.8 of the reference speed),
    /// one to three goals, controller gains anywhere in their chatter-free range, the same
    /// room in metres, centimetres and millimetres, and a replan towards the goals in reverse
    /// at a random time: every run ends within its budget, visits its goals in order, stays
    /// finite, and never touches a wall or static obstacle.
    #[test]
    fn dynamic_multi_goal_worlds_at_any_scale_end_in_order_and_clear_of_static_obstacles(
        scale in prop::sample::select(vec![0.01, 1.0, 10.0]),
        obstacles in prop::collection::vec(obstacle(40.0, 2.0), 0..10),
        movers in prop::collection::vec(
            (0.0..1.0f64, 0.0..1.0f64, 0.0..1.0f64, 0.0..1.0f64, 0.5..2.5f64, 0.1..0.8f64, 0usize..3),
            1..4,
        ),
        goals in prop::collection::vec((0.0..1.0f64, 0.0..1.0f64), 1..4),
        gains in (1.0..4.0f64, 1.0..4.5f64),
        replan_at in 0.05..0.95f64,
        seed in any::<u64>(),
        motion in prop::sample::select(dpna::world::Motion::ALL.to_vec()),
    ) {
        let mut world = valid_dynamic_world(obstacles, movers, |o, m| {
            dynamic_world_text(scale, o, m, &goals, gains, seed)
        });
        prop_assert!(world.controller.loop_warnings().is_empty());
        world.controller.motion = motion;
        prop_assume!(dpna::world::budget::check(&world).is_ok());
        let run = dpna::sim::simulate(&world, PlannerKind::Dpna);
        check_dynamic_run(&run)?;
        // Mid-run, the goals reversed: the trace up to then is kept, the rest replanned.
        let t = replan_at * run.duration();
        let mut reversed = world.goals.clone();
        reversed.reverse();
        let resumed = dpna::sim::replan_from(&run, t, reversed).run();
        let kept = run.sample_index_at(t) + 1;
        prop_assert_eq!(&resumed.trajectory[..kept], &run.trajectory[..kept]);
        check_dynamic_run(&resumed)?;
    }

    /// Liveness: with a corridor at least six robot radii wide from start to goal (obstacles
    /// anywhere else), DPNA reaches the goal. A planner that gives up, or wanders, fails.
    #[test]
    fn with_a_wide_open_corridor_the_goal_is_reached(
        obstacles in prop::collection::vec(obstacle(60.0, 3.0), 0..30),
        seed in any::<u64>(),
    ) {
        let r = 2.75;
        // Keep the obstacles whose every point is more than 3 R from the line y = 30.
        let away = |y: f64, extent: f64| (y - 30.0).abs() - extent > 3.0 * r;
        let kept: Vec<Obstacle> = obstacles
            .into_iter()
            .filter(|o| match o {
                Obstacle::Circle(_, y, rr) => away(*y, *rr),
                Obstacle::Rect(_, y, _, h) => away(*y, 0.0) && away(y + h, 0.0) && (y - 30.0).signum() == (y + h - 30.0).signum(),
                Obstacle::Polygon(_, y, rr, ..) => away(*y, 1.2 * rr),
            })
            .collect();
        let planner = (8, 45, 10.0 / r, 0.44, 0.1, 500, 0.2 / r, seed, false);
        let text = world_text(60.0, true, r, planner, 20.0, (6.0, 30.0, 0.0), (54.0, 30.0), &kept);
        let mut world = dpna::world::parse_world(&text, "corridor").expect("valid by construction");
        for motion in dpna::world::Motion::ALL {
            world.controller.motion = motion;
            let run = dpna::sim::simulate(&world, PlannerKind::Dpna);
            prop_assert_eq!(run.status, dpna::sim::RunStatus::Reached, "{} obstacles, {:?}", kept.len(), motion);
            prop_assert!(common::run_min_clearance(&run) >= 0.0);
        }
    }
}
