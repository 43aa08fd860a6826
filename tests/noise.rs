//! Sensor noise (`[sensing]`): the scan reads noisy ranges and missed echoes, the same seed
//! gives the same run and another seed another, and without `[sensing]` nothing changes.

use dpna::planner::PlannerKind;
use dpna::world::{World, load_world};

fn world(name: &str) -> World {
    load_world(format!("{}/worlds/{name}", env!("CARGO_MANIFEST_DIR"))).unwrap()
}

#[test]
fn the_same_seed_gives_the_same_run_and_another_seed_another() {
    let noisy = world("s1_noise.toml");
    assert!(!noisy.sensing.is_exact());
    let a = dpna::sim::simulate(&noisy, PlannerKind::Dpna);
    let b = dpna::sim::simulate(&noisy, PlannerKind::Dpna);
    assert_eq!(a.waypoints, b.waypoints);
    let mut other = noisy.clone();
    other.sensing.seed = 2;
    let c = dpna::sim::simulate(&other, PlannerKind::Dpna);
    assert_ne!(a.waypoints, c.waypoints);
    // The noisy scan is not the exact one: the DP and u^O the planner saw differ.
    let exact = dpna::sim::simulate(&world("s1.toml"), PlannerKind::Dpna);
    assert_ne!(
        a.displacements[0].scan.ranges,
        exact.displacements[0].scan.ranges
    );
    // And still no contact on the way.
    for run in [&a, &c] {
        assert_ne!(run.status, dpna::sim::RunStatus::Collided);
    }
}

#[test]
fn without_sensing_the_paper_worlds_are_unchanged() {
    // A world written with a zero-noise [sensing] table runs exactly as without one.
    let s1 = world("s1.toml");
    assert!(s1.sensing.is_exact());
    let text = dpna::world::world_to_toml(&s1);
    assert!(
        !text.contains("[sensing]"),
        "no table written for exact sensors"
    );
    let with_table = dpna::world::parse_world(
        &format!("{text}\n[sensing]\nrange_noise = 0.0\ndropout = 0.0\nseed = 99\n"),
        "s1.toml",
    )
    .unwrap();
    let a = dpna::sim::simulate(&s1, PlannerKind::Dpna);
    let b = dpna::sim::simulate(&with_table, PlannerKind::Dpna);
    assert_eq!(a.waypoints, b.waypoints);
    // A noisy world's table is written and read back the same.
    let noisy = world("s1_noise.toml");
    let back = dpna::world::parse_world(&dpna::world::world_to_toml(&noisy), "n.toml").unwrap();
    assert_eq!(back.sensing, noisy.sensing);
}
