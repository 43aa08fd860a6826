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
    for o in obstacles {
        let _ = writeln!(s, "[[obstacles]]");
        match o {
            Obstacle::Circle(x, y, rr) => {
                let _ = writeln!(s, "circle = {{ center = [{x}, {y}], radius = {rr} }}");
            }
            Obstacle::Rect(x, y, w, h) => {
                let _ = writeln!(
                    s,
                    "rect = {{ min = [{x}, {y}], max = [{}, {}] }}",
                    x + w,
                    y + h
                );
            }
            Obstacle::Polygon(x, y, rr, n, rot, jitter) => {
                let pts: Vec<String> = (0..*n)
                    .map(|i| {
                        let a = rot + i as f64 * std::f64::consts::TAU / *n as f64;
                        let q = rr * (1.0 + 0.2 * jitter[i]);
                        format!("[{}, {}]", x + q * a.cos(), y + q * a.sin())
                    })
                    .collect();
                let _ = writeln!(s, "polygon = [{}]", pts.join(", "));
            }
        }
    }
    s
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

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, max_global_rejects: 100_000, ..ProptestConfig::default() })]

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
        let text = world_text(
            size,
            bounded,
            r,
            planner,
            speed,
            (start.0 * size, start.1 * size, start.2),
            (goal.0 * size, goal.1 * size),
            &obstacles,
        );
        // Worlds whose start or goal overlaps an obstacle (or polygons that cross) are invalid:
        // the loader rejects them, which the error tests cover.
        let world = dpna::world::parse_world(&text, "random");
        prop_assume!(world.is_ok());
        let world = world.unwrap();
        check_run(&world, PlannerKind::Dpna)?;
        check_run(&world, PlannerKind::DpnaGa)?;
    }
}
