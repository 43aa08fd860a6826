//! Continuous motion (`[controller] motion = "continuous"`): the shipped worlds are reached
//! without contact and faster than in stop mode, the robot drives through the local
//! objectives, the blended reference stays in the region the scans saw free, and the tracking
//! error stays under the safety margin.

mod common;

use dpna::planner::{MotionEnd, PlannerKind};
use dpna::sim::simulate;
use dpna::world::{Motion, World, load_world};
use glam::Vec2;

fn world(stem: &str, motion: Motion) -> World {
    let mut w = load_world(format!("{}/worlds/{stem}.toml", env!("CARGO_MANIFEST_DIR"))).unwrap();
    w.controller.motion = motion;
    w
}

/// Every shipped world that stop mode reaches (all but the printed reading's U trap).
fn reached_worlds() -> Vec<String> {
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/worlds");
    let mut stems: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .filter_map(|e| {
            let p = e.unwrap().path();
            (p.extension()? == "toml").then(|| p.file_stem().unwrap().to_string_lossy().into())
        })
        .filter(|s: &String| s != "u_trap_printed")
        .collect();
    stems.sort();
    stems
}

#[test]
fn every_world_is_reached_without_contact_and_sooner_than_in_stop_mode() {
    for stem in reached_worlds() {
        let stop = simulate(&world(&stem, Motion::Stop), PlannerKind::Dpna);
        let w = world(&stem, Motion::Continuous);
        let run = simulate(&w, PlannerKind::Dpna);
        assert_eq!(run.status.name(), "reached", "{stem}");
        let clearance = common::run_min_clearance(&run);
        assert!(clearance >= 0.0, "{stem}: clearance {clearance}");
        assert!(
            run.duration() < stop.duration(),
            "{stem}: {} s continuous, {} s stop",
            run.duration(),
            stop.duration()
        );
        // The tracking error stays under the safety margin (past the correction of an
        // initial error, which the world sets on purpose).
        let margin = w.planner.margin(w.robot.radius) as f64;
        let corrects = w.controller.initial_x_e != 0.0 || w.controller.initial_y_e != 0.0;
        let worst = run
            .trajectory
            .iter()
            .filter(|s| !(corrects && s.displacement == 0))
            .map(|s| s.control.error.x.hypot(s.control.error.y))
            .fold(0.0, f64::max);
        assert!(
            worst < margin,
            "{stem}: tracking error {worst} >= margin {margin}"
        );
    }
}

#[test]
fn the_robot_drives_through_the_local_objectives() {
    let w = world("s1", Motion::Continuous);
    let run = simulate(&w, PlannerKind::Dpna);
    let m = run.displacement_count();
    // Every displacement but the last was planned on the move, from its u_R(m) = u_lo(m-1).
    let on_the_move: Vec<_> = run
        .displacements
        .iter()
        .filter(|d| d.planned_from.is_some())
        .collect();
    assert!(on_the_move.len() + 2 >= m, "{} of {m}", on_the_move.len());
    for d in &on_the_move {
        let previous = &run.displacements[d.index - 1];
        assert_eq!(Some(d.position), previous.local_objective());
        assert!(d.time >= previous.time);
    }
    // The reference rests only at the start and at the goal: the robot's speed stays up in
    // between (a stop at every u_lo, as in stop mode, would bring it to 0 M times).
    let v_max = 0.8 * w.robot.max_wheel_speed as f64;
    let (first, last) = (run.trajectory[0].t, run.duration());
    let slow = run
        .trajectory
        .iter()
        .filter(|s| s.t > first + 1.0 && s.t < last - 1.0)
        .filter(|s| s.control.v < 0.1 * v_max)
        .count();
    assert_eq!(slow, 0, "samples below a tenth of the cruise mid-run");
    assert!(
        run.displacements
            .iter()
            .filter(|d| d.motion_end != MotionEnd::NotDriven)
            .all(|d| d.motion_end == MotionEnd::Arrived)
    );
    // And in stop mode it does stop, once per displacement.
    let stop = simulate(&world("s1", Motion::Stop), PlannerKind::Dpna);
    assert!(stop.displacements.iter().all(|d| d.planned_from.is_none()));
}

/// Displacement m's reference runs from the middle of the arc at u_R(m) to the middle of the
/// arc at u_lo(m): every reference point must lie in the DP of displacement m-1, m or m+1
/// (where the arcs were checked), never in space no scan saw.
#[test]
fn the_blended_reference_stays_where_the_scans_saw_free_space() {
    for stem in ["s1", "s4", "clutter", "u_trap", "corridor"] {
        let run = simulate(&world(stem, Motion::Continuous), PlannerKind::Dpna);
        let ds = &run.displacements;
        for s in &run.trajectory[1..] {
            let m = s.displacement as usize;
            let p = Vec2::new(s.reference.x as f32, s.reference.y as f32);
            let seen = (m.saturating_sub(1)..=(m + 1).min(ds.len() - 1))
                .any(|i| ds[i].scan.contains(p) || ds[i].position.distance(p) < 1e-3);
            assert!(
                seen,
                "{stem}: reference at {p} (t = {:.2}) outside the DPs",
                s.t
            );
        }
    }
}

#[test]
fn stop_mode_is_the_default_and_unchanged_by_the_switch() {
    let w = world("s1", Motion::Stop);
    let default = load_world(concat!(env!("CARGO_MANIFEST_DIR"), "/worlds/s1.toml")).unwrap();
    assert_eq!(default.controller.motion, Motion::Stop);
    let a = simulate(&w, PlannerKind::Dpna);
    let b = simulate(&default, PlannerKind::Dpna);
    assert_eq!(a.waypoints, b.waypoints);
    assert_eq!(a.displacement_count(), 10, "the paper's S1 (M = 10)");
}
