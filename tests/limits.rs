//! Every accepted input ends in bounded time and memory (`dpna::world::budget`), outputs are
//! checked before any work and written atomically, and no command leaves anything in the
//! temporary directory. The reproducers of a fuzzing campaign, one test each, then a property
//! test over parameters anywhere in their accepted ranges.

mod common;

use dpna::planner::PlannerKind;
use dpna::sim::{Run, TrackSample};
use dpna::world::budget::{self, RunBudget};
use dpna::world::{World, WorldError, load_world, parse_world};
use proptest::prelude::*;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// S1's room with one box; tables are appended by each test.
const BASE: &str = r#"name = "limits"
units = "cm"
bounds = { min = [0.0, 0.0], max = [40.0, 30.0] }
start = { position = [5.0, 5.0], heading_deg = 45.0 }
goal = [30.0, 25.0]

[[obstacles]]
rect = { min = [12.0, 0.0], max = [15.0, 16.0] }
"#;

fn world(tables: &str) -> Result<World, WorldError> {
    parse_world(&format!("{BASE}{tables}"), "limits.toml")
}

fn refused(tables: &str) -> WorldError {
    world(tables).expect_err("the world must be refused")
}

/// A scratch directory under cargo's own temporary folder, empty, removed by the caller.
fn scratch(name: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("limits-{name}"));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn dpna(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_dpna"))
        .args(args)
        .output()
        .unwrap()
}

/// Exit status 2, nothing on stdout, exactly one line on stderr containing `says`.
fn assert_one_line_error(out: &Output, says: &str) {
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    assert!(out.stdout.is_empty());
    assert_eq!(stderr.lines().count(), 1, "one line: {stderr}");
    assert!(stderr.starts_with("error: "), "{stderr}");
    assert!(stderr.contains(says), "{stderr} should say {says:?}");
}

#[test]
fn a_tiny_dt_is_refused_with_its_limit_at_its_line() {
    let e = refused("\n[controller]\ndt = 1e-30\n");
    assert_eq!((e.line, e.column), (Some(11), Some(1)), "{e}");
    assert!(
        e.message
            .contains("up to infinitely many control steps (at most 200000)"),
        "{e}"
    );
    // Just inside the step limit (5.08 s of reference and settling at dt = 26 us), 300
    // displacements would keep 7.4 GiB of samples: refused, with what fits.
    let e = refused("\n[controller]\ndt = 2.6e-5\n");
    assert!(
        e.message.contains("lower max_displacements to at most 20"),
        "{e}"
    );
    let ok = world("\n[controller]\ndt = 2.6e-5\n\n[planner]\nmax_displacements = 20\n").unwrap();
    let b = RunBudget::of(&ok);
    assert!(b.steps_per_displacement > 190_000 && b.steps_per_displacement <= 200_000);
}

#[test]
fn a_tiny_speed_or_a_huge_wheel_base_is_refused() {
    let e = refused("\n[controller]\nreference_speed = 1e-6\n");
    assert!(e.message.contains("(at most 200000)"), "{e}");
    let e = refused("\n[robot]\nwheel_base = 1e5\n");
    assert_eq!(e.line, Some(10), "{e}");
    assert!(e.message.contains("a half turn at"), "{e}");
    let e = refused("\n[robot]\nmax_wheel_speed = 1e-7\n");
    assert!(e.message.contains("(at most 200000)"), "{e}");
}

#[test]
fn the_ga_maximum_is_refused_and_its_ceiling_accepted() {
    let e = refused("\n[planner]\nga_population = 10000\nga_generations = 100000\n");
    assert_eq!(e.line, Some(12), "points at ga_generations: {e}");
    assert!(
        e.message
            .contains("J (H + 1) = 1000010000 points per displacement (at most 500000)"),
        "{e}"
    );
    // At the ceiling, each record keeps 500000 evaluated points (26 MB): 19 displacements fit.
    let at_ceiling =
        "\n[planner]\nga_population = 1000\nga_generations = 499\nmax_displacements = 19\n";
    assert_eq!(
        RunBudget::of(&world(at_ceiling).unwrap()).evaluations,
        500_000
    );
    let e = refused(&at_ceiling.replace("499", "500"));
    assert!(e.message.contains("J (H + 1) = 501000"), "{e}");
}

#[test]
fn grown_candidates_have_a_ceiling() {
    // N = 100000 is accepted alone, but the escape rule grows it to 1.5^3 N = 337500; with
    // escape_growth = 10, to 5.8 million.
    world("\n[planner]\ncandidates = 100000\nmax_displacements = 30\n").unwrap();
    let e = refused("\n[planner]\ncandidates = 100000\nescape_growth = 10\n");
    assert!(e.message.contains("(at most 500000)"), "{e}");
}

#[test]
fn max_displacements_is_bounded_by_the_trace_budget_and_the_message_says_what_fits() {
    let e = refused("\n[planner]\nmax_displacements = 100000\n");
    assert_eq!(e.line, Some(11), "{e}");
    let fits: u32 = e
        .message
        .split("lower max_displacements to at most ")
        .nth(1)
        .and_then(|s| s.split(',').next())
        .and_then(|s| s.parse().ok())
        .unwrap_or_else(|| panic!("no suggestion in {e}"));
    let ok = world(&format!("\n[planner]\nmax_displacements = {fits}\n")).unwrap();
    assert!(RunBudget::of(&ok).trace_bytes <= budget::MAX_TRACE_BYTES);
    refused(&format!("\n[planner]\nmax_displacements = {}\n", fits + 1));
}

fn polygon_world(vertices: usize) -> String {
    let mut s = String::from(
        "name = \"big polygon\"\nstart = { position = [0.0, 0.0] }\ngoal = [300.0, 0.0]\n\n[[obstacles]]\npolygon = [",
    );
    for i in 0..vertices {
        let a = i as f64 / vertices as f64 * std::f64::consts::TAU;
        // A star: radius alternates, so every edge has a neighbour at a different angle.
        let r = if i % 2 == 0 { 100.0 } else { 90.0 };
        s.push_str(&format!(
            "[{:.4}, {:.4}],",
            150.0 + r * a.cos(),
            r * a.sin()
        ));
    }
    s.push_str("]\n");
    s
}

#[test]
fn a_100000_gon_is_checked_and_one_more_vertex_is_refused() {
    // The sweep checks it in O(n log n); the pairwise test took minutes.
    let w = parse_world(&polygon_world(100_000), "big.toml").unwrap();
    assert_eq!(w.obstacles.len(), 1);
    let e = parse_world(&polygon_world(100_001), "big.toml").unwrap_err();
    assert!(
        e.message
            .contains("polygon has 100001 points (at most 100000)"),
        "{e}"
    );
}

#[test]
fn too_many_obstacles_or_movers_are_refused() {
    let discs = |n: usize, table: &str, extra: &str| {
        let mut s = String::from(
            "name = \"many\"\nstart = { position = [-10.0, -10.0] }\ngoal = [-20.0, -10.0]\n",
        );
        for i in 0..n {
            s.push_str(&format!(
                "[[{table}]]\ncircle = {{ center = [{}.0, {}.0], radius = 0.1 }}\n{extra}",
                i % 1000,
                i / 1000
            ));
        }
        s
    };
    let e = parse_world(&discs(100_001, "obstacles", ""), "many.toml").unwrap_err();
    assert!(
        e.message
            .contains("too many obstacles: 100001 (at most 100000)"),
        "{e}"
    );
    let moving = discs(
        1_001,
        "moving_obstacles",
        "path = [[0.0, 0.0], [1.0, 0.0]]\nspeed = 1.0\n",
    );
    let e = parse_world(&moving, "many.toml").unwrap_err();
    assert!(
        e.message
            .contains("too many moving obstacles: 1001 (at most 1000)"),
        "{e}"
    );
}

#[test]
fn a_20_mb_file_and_dev_zero_are_refused_unread() {
    let dir = scratch("big-file");
    let path = dir.join("big.toml");
    let mut text = String::from(BASE);
    while text.len() < 20 << 20 {
        text.push_str("# padding padding padding padding padding padding padding padding\n");
    }
    std::fs::write(&path, &text).unwrap();
    let e = load_world(&path).unwrap_err();
    assert!(
        e.message
            .contains("larger than a world file may be (8388608 bytes)"),
        "{e}"
    );
    let e = parse_world(&text, "big.toml").unwrap_err();
    assert!(e.message.contains("8388608 bytes"), "{e}");
    std::fs::remove_dir_all(&dir).unwrap();
    if Path::new("/dev/zero").exists() {
        let e = load_world("/dev/zero").unwrap_err();
        assert!(e.message.contains("larger than a world file may be"), "{e}");
        assert_one_line_error(&dpna(&["check", "/dev/zero"]), "larger than a world file");
    }
}

#[test]
fn a_goal_where_a_moving_obstacle_comes_to_rest_is_refused() {
    let parked = "\n[[moving_obstacles]]\ncircle = { center = [30.0, 25.0], radius = 2.0 }\npath = [[30.0, 25.0]]\nspeed = 1.0\n";
    let e = refused(parked);
    assert!(e.message.contains("which comes to rest there"), "{e}");
    // A `once` path ending on the goal parks the obstacle there for ever.
    let once = "\n[[moving_obstacles]]\ncircle = { center = [30.0, 10.0], radius = 2.0 }\npath = [[30.0, 10.0], [30.0, 25.0]]\nspeed = 1.0\nmode = \"once\"\n";
    assert!(refused(once).message.contains("which comes to rest there"));
    // The same path back and forth leaves the goal free half of the time: accepted.
    world(&once.replace("\"once\"", "\"ping-pong\"")).unwrap();
}

#[test]
fn file_level_errors_name_a_position() {
    let e = parse_world("name = \"x\"\n\0\0", "nul.toml").unwrap_err();
    assert_eq!((e.line, e.column), (Some(2), Some(1)), "{e}");
    let e = parse_world("  \n", "empty.toml").unwrap_err();
    assert_eq!(e.line, Some(1), "{e}");
    let dir = scratch("utf8");
    let path = dir.join("bad.toml");
    std::fs::write(&path, b"name = \"ok\"\nstart = \xff\n").unwrap();
    let e = load_world(&path).unwrap_err();
    assert_eq!((e.line, e.column), (Some(2), Some(9)), "{e}");
    assert!(e.message.contains("invalid UTF-8 at byte 20"), "{e}");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn bad_outputs_are_refused_before_the_run_with_exit_2() {
    let dir = scratch("outputs");
    let s1 = concat!(env!("CARGO_MANIFEST_DIR"), "/worlds/s1.toml");
    let file = dir.join("a-file");
    std::fs::write(&file, b"x").unwrap();
    let gif_dir = dir.join("a-dir");
    std::fs::create_dir(&gif_dir).unwrap();
    let out = dir.join("frames");
    let out = out.to_str().unwrap();
    let cases = [
        (
            vec!["render", s1, "--out", file.to_str().unwrap()],
            "it exists and is not a directory",
        ),
        (
            vec![
                "render",
                s1,
                "--out",
                out,
                "--gif",
                gif_dir.to_str().unwrap(),
            ],
            "it is a directory, not a file name",
        ),
        (
            vec!["render", s1, "--out", out, "--gif", "/no/such/dir/x.gif"],
            "/no/such/dir/x.gif",
        ),
    ];
    for (args, says) in &cases {
        assert_one_line_error(&dpna(args), says);
    }
    if Path::new("/proc/self").exists() {
        assert_one_line_error(&dpna(&["render", s1, "--out", "/proc/dpna"]), "/proc/dpna");
    }
    // Nothing was rendered: the frame directory has no file.
    assert_eq!(std::fs::read_dir(out).map_or(0, |d| d.count()), 0);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn argument_errors_are_one_line() {
    let s1 = concat!(env!("CARGO_MANIFEST_DIR"), "/worlds/s1.toml");
    assert_one_line_error(&dpna(&["plan"]), "required");
    assert_one_line_error(&dpna(&["--bogus"]), "--bogus");
    assert_one_line_error(
        &dpna(&["render", s1, "--out", "x", "--size", "5x5"]),
        "between 16 and 8192",
    );
    assert_one_line_error(
        &dpna(&["render", s1, "--out", "x", "--layers", ""]),
        "selects no layer",
    );
    // --help is not an error: several lines on stdout, exit 0.
    let help = dpna(&["--help"]);
    assert_eq!(help.status.code(), Some(0));
    assert!(String::from_utf8_lossy(&help.stdout).lines().count() > 5);
}

/// Runs `args` with a private, empty TMPDIR and no XDG_RUNTIME_DIR; returns what it left.
fn left_in_tmp(name: &str, args: &[&str]) -> Vec<String> {
    let tmp = scratch(name);
    let out = Command::new(env!("CARGO_BIN_EXE_dpna"))
        .args(args)
        .env("TMPDIR", &tmp)
        .env_remove("XDG_RUNTIME_DIR")
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let left = std::fs::read_dir(&tmp)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    std::fs::remove_dir_all(&tmp).unwrap();
    left
}

#[test]
fn no_command_leaves_anything_in_the_temporary_directory() {
    let s1 = concat!(env!("CARGO_MANIFEST_DIR"), "/worlds/s1.toml");
    for args in [
        vec!["--version"],
        vec!["check", s1],
        vec!["plan", s1, "--json"],
    ] {
        assert_eq!(
            left_in_tmp("litter", &args),
            Vec::<String>::new(),
            "{args:?}"
        );
    }
}

#[test]
fn render_leaves_nothing_in_the_temporary_directory_and_no_partial_frame() {
    let s1 = concat!(env!("CARGO_MANIFEST_DIR"), "/worlds/s1.toml");
    let frames = scratch("frames");
    let out = frames.to_str().unwrap();
    // A render (it makes a GPU context, so a runtime directory) leaves no litter.
    let args = [
        "render", s1, "--out", out, "--size", "64x48", "--layers", "robot",
    ];
    assert_eq!(left_in_tmp("render-litter", &args), Vec::<String>::new());
    let count = std::fs::read_dir(&frames).unwrap().count();
    assert!(count >= 10, "{count} frames");
    // Make frame 3 unwritable (a directory takes its name): the export fails there, and
    // what it leaves is only whole frames, no temporary file and no partial PNG.
    std::fs::remove_dir_all(&frames).unwrap();
    std::fs::create_dir_all(frames.join("frame_0003.png")).unwrap();
    let failed = dpna(&args);
    assert_eq!(failed.status.code(), Some(1));
    let stderr = String::from_utf8_lossy(&failed.stderr);
    assert!(stderr.contains("frame_0003.png"), "{stderr}");
    for entry in std::fs::read_dir(&frames).unwrap() {
        let path = entry.unwrap().path();
        let name = path.file_name().unwrap().to_string_lossy().into_owned();
        assert!(!name.starts_with('.'), "temporary file left: {name}");
        if path.is_file() {
            image::open(&path).unwrap_or_else(|e| panic!("{name} is not a whole PNG: {e}"));
        }
    }
    std::fs::remove_dir_all(&frames).unwrap();
}

/// Heap bytes a run's trace holds (by length, as the budget counts them).
/// The vectors of a classic period's record.
fn classic_bytes(step: &dpna::planner::classic::ClassicStep) -> usize {
    use dpna::planner::classic::ClassicTrace;
    match &step.trace {
        ClassicTrace::Dwa(t) => {
            t.rollouts.len() * std::mem::size_of::<dpna::planner::classic::dwa::Rollout>()
        }
        ClassicTrace::Vfh(t) => (t.primary.len() + t.density.len()) * 4 + t.valleys.len() * 16,
        ClassicTrace::Apf(_) | ClassicTrace::Bug2(_) => 0,
    }
}

fn trace_bytes(run: &Run) -> u64 {
    let samples = run.trajectory.len() * std::mem::size_of::<TrackSample>();
    let records: usize = run
        .displacements
        .iter()
        .map(|d| {
            let ga = d.ga.as_ref().map_or(0, |g| {
                g.generations.iter().map(Vec::len).sum::<usize>() * 4 + g.best_f.len() * 4
            });
            budget::DISPLACEMENT_BASE_BYTES as usize
                + d.candidates.len() * std::mem::size_of::<dpna::planner::Candidate>()
                + d.scan.ranges.len() * 4
                + d.obstacle_points.len() * 8
                + d.safety.free_len.len() * 4
                + d.earlier_positions.len() * 8
                + d.route.len() * 8
                + ga
                + d.classic.as_ref().map_or(0, classic_bytes)
        })
        .sum();
    (samples + records) as u64
}

#[test]
fn the_budget_constants_cover_the_real_types() {
    assert!(std::mem::size_of::<TrackSample>() as u64 <= budget::SAMPLE_BYTES);
    assert!(std::mem::size_of::<dpna::planner::Candidate>() as u64 <= budget::CANDIDATE_BYTES);
    assert!(
        std::mem::size_of::<dpna::planner::classic::dwa::Rollout>() as u64 <= budget::ROLLOUT_BYTES
    );
    assert!(std::mem::size_of::<(usize, usize)>() as u64 + 8 <= budget::SECTOR_BYTES);
    assert!(std::mem::size_of::<dpna::planner::SensedMover>() as u64 <= budget::MOVER_BYTES);
}

/// Log-uniform in [lo, hi].
fn log_range(lo: f64, hi: f64) -> impl Strategy<Value = f64> {
    (lo.ln()..=hi.ln()).prop_map(f64::exp)
}

proptest! {
    #![proptest_config(common::proptest_config(24))]

    /// Any world `check` accepts, with its step and speed parameters anywhere in their
    /// accepted ranges (log-uniform, down to the floors the budget sets), plans to an end
    /// within its budget: no more displacements than max_displacements, no displacement
    /// longer than its step cap, no more samples or bytes than the budget. (max_displacements
    /// stays small so that each case runs in about a second in a debug build.)
    #[test]
    fn every_accepted_world_runs_within_its_budget(
        dt in log_range(1e-5, 1.0),
        reference_speed in log_range(1e-3, 1e3),
        max_wheel_speed in log_range(1e-2, 1e3),
        wheel_base in log_range(0.1, 1e3),
        search_radius in 0.5..9.0f64,
        candidates in 1u32..3000,
        escape_growth in 0u32..=10,
        max_displacements in 1u32..=6,
        planner in 0usize..6,
        ga_population in 2u32..=60,
        ga_generations in 1u32..=60,
    ) {
        let tables = format!(
            "\n[robot]\nwheel_base = {wheel_base}\nmax_wheel_speed = {max_wheel_speed}\n\n[planner]\nsearch_radius = {search_radius}\ncandidates = {candidates}\nescape_growth = {escape_growth}\nmax_displacements = {max_displacements}\nga_population = {ga_population}\nga_generations = {ga_generations}\n\n[controller]\ndt = {dt}\nreference_speed = {reference_speed}\n"
        );
        let w = match world(&tables) {
            Ok(w) => w,
            Err(e) => {
                // Refused: it names a limit (the budget), never anything else.
                prop_assert!(e.message.contains("at most"), "{}", e);
                return Ok(());
            }
        };
        let b = RunBudget::of(&w);
        // Every planner: DPNA, DPNA-GA and the classics (one period per displacement).
        let kind = PlannerKind::ALL[planner];
        let run = dpna::sim::simulate(&w, kind);
        prop_assert!(run.displacements.len() <= max_displacements as usize);
        prop_assert!(run.trajectory.len() as u64 <= b.samples);
        for d in 0..run.displacements.len() as u32 {
            let steps = run.trajectory.iter().filter(|s| s.displacement == d).count() as u64;
            prop_assert!(steps <= b.steps_per_displacement, "{} > {}", steps, b.steps_per_displacement);
        }
        for d in &run.displacements {
            prop_assert!(d.candidates.len() as u64 <= b.evaluations);
        }
        prop_assert!(trace_bytes(&run) <= b.trace_bytes);
    }
}
