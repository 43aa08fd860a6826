//! The classic planners (APF, VFH, DWA, Bug2) on the paper's S1 and in an open world: each
//! reaches the goal without touching anything, through the same `Run` as DPNA's, and the CLI
//! selects them by name.

use dpna::planner::PlannerKind;
use dpna::sim::RunStatus;

mod common;

fn load(name: &str) -> dpna::world::World {
    dpna::world::load_world(format!("{}/worlds/{name}", env!("CARGO_MANIFEST_DIR"))).unwrap()
}

fn world_path(name: &str) -> String {
    format!("{}/worlds/{name}", env!("CARGO_MANIFEST_DIR"))
}

fn dpna() -> std::process::Command {
    std::process::Command::new(env!("CARGO_BIN_EXE_dpna"))
}

const CLASSICS: [PlannerKind; 4] = [
    PlannerKind::Apf,
    PlannerKind::Vfh,
    PlannerKind::Dwa,
    PlannerKind::Bug2,
];

fn check_reaches(world: &dpna::world::World, kind: PlannerKind) {
    let run = dpna::sim::simulate(world, kind);
    assert_eq!(run.status, RunStatus::Reached, "{kind:?} on {}", world.name);
    let clearance = common::run_min_clearance(&run);
    assert!(
        clearance >= 0.0,
        "{kind:?} on {}: clearance {clearance}",
        world.name
    );
    let end = run.trajectory.last().unwrap().pose;
    let goal = world.final_goal();
    let miss = ((end.x - goal.x as f64).powi(2) + (end.y - goal.y as f64).powi(2)).sqrt();
    assert!(
        miss <= world.planner.tolerance as f64 + 1e-6,
        "{kind:?}: {miss}"
    );
    // One displacement per period, each a classic step with its command.
    assert!(run.displacements.iter().all(|d| d.classic.is_some()));
    assert_eq!(run.waypoints.len(), run.displacement_count() + 1);
}

#[test]
fn every_classic_reaches_the_goal_of_s1() {
    let world = load("s1.toml");
    for kind in CLASSICS {
        check_reaches(&world, kind);
    }
}

#[test]
fn every_classic_reaches_the_goal_of_an_open_world() {
    let world = dpna::world::parse_world(
        "name = \"open\"\nstart = { position = [0.0, 0.0], heading_deg = 90.0 }\n\
         goal = [40.0, -15.0]\n[robot]\nmax_wheel_speed = 20.0\n",
        "open.toml",
    )
    .unwrap();
    for kind in CLASSICS {
        check_reaches(&world, kind);
    }
}

#[test]
fn apf_stalls_in_the_u_trap_where_dpna_escapes() {
    // The classic failure a lecture shows: the goal straight behind a U, APF's forces cancel.
    let world = load("u_trap.toml");
    let apf = dpna::sim::simulate(&world, PlannerKind::Apf);
    assert_eq!(apf.status, RunStatus::Stuck);
    let last = apf.displacements.last().unwrap().classic.as_ref().unwrap();
    assert!(last.command.is_none());
    assert_eq!(
        dpna::sim::simulate(&world, PlannerKind::Dpna).status,
        RunStatus::Reached
    );
}

#[test]
fn the_cli_plans_with_a_classic_by_name_and_refuses_an_unknown_one() {
    let out = dpna()
        .args(["plan", "--planner", "dwa", "--json", "--no-trajectory"])
        .arg(world_path("s1.toml"))
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let json: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(json["planner"], "dwa");
    assert_eq!(json["motion"], "continuous");
    assert_eq!(json["status"], "reached");
    let out = dpna()
        .args(["plan", "--planner", "rrt"])
        .arg(world_path("s1.toml"))
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("unknown planner `rrt`") && err.contains("bug2"),
        "{err}"
    );
}
