//! The command lines users script, on their success paths: what `check`, `plan --json`,
//! `render` and `bench --json` print and write, checked against the library's own run; and the
//! error position README shows.

use dpna::planner::PlannerKind;
use dpna::world::load_world;
use std::path::Path;
use std::process::{Command, Output};

const S1: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/worlds/s1.toml");

fn dpna(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_dpna"))
        .args(args)
        .output()
        .unwrap()
}

fn json(out: &Output) -> serde_json::Value {
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).expect("stdout is one JSON document")
}

#[test]
fn check_says_ok_and_warns_about_gains_with_exit_0() {
    let out = dpna(&["check", S1]);
    assert_eq!(out.status.code(), Some(0));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(stderr.starts_with("ok: "), "{stderr}");
    assert!(stderr.contains("S1: 4 obstacles, 0 moving"), "{stderr}");
    assert!(out.stdout.is_empty());

    // S2a in mm with the printed lateral law (kappa = 1): a warning, still exit 0.
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("cli-check");
    std::fs::create_dir_all(&dir).unwrap();
    let s2a =
        std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/worlds/s2a.toml")).unwrap();
    let literal: String = s2a
        .lines()
        .filter(|l| !l.trim_start().starts_with("lateral_scale"))
        .map(|l| format!("{l}\n"))
        .collect();
    let path = dir.join("s2a_mm.toml");
    std::fs::write(&path, literal).unwrap();
    let out = dpna(&["check", path.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(0));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        stderr.contains("warning: ")
            && stderr.contains("[controller] the lateral gain v_r^2/kappa = 10000 /s"),
        "{stderr}"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn plan_json_has_the_contract_fields_and_matches_the_library_run() {
    let doc = json(&dpna(&["plan", S1, "--json"]));
    let run = dpna::sim::simulate(&load_world(S1).unwrap(), PlannerKind::Dpna);
    assert_eq!(doc["world"], "S1");
    assert_eq!(doc["planner"], "dpna");
    assert_eq!(doc["status"], "reached");
    assert_eq!(doc["displacements"], run.displacement_count() as u64);
    let waypoints = doc["waypoints"].as_array().unwrap();
    assert_eq!(waypoints.len(), run.waypoints.len());
    let last = &waypoints[waypoints.len() - 1];
    let end = run.waypoints.last().unwrap();
    assert!((last[0].as_f64().unwrap() - end.x as f64).abs() < 1e-4);
    assert!((last[1].as_f64().unwrap() - end.y as f64).abs() < 1e-4);
    let length = doc["path_length"].as_f64().unwrap();
    assert!(
        (length - dpna::metrics::path_length(&run)).abs() < 1e-6,
        "{length}"
    );
    assert!(doc["min_clearance"].as_f64().unwrap() > 0.0);
    assert!(doc["planning_time_ms"].as_f64().unwrap() > 0.0);
    assert!(doc["tracking"]["rms_error"].as_f64().unwrap() < 0.01);
    assert!(doc["final_goal_distance"].as_f64().unwrap() <= 0.2);
    assert_eq!(doc["replans"], 0);
    assert!((doc["duration_s"].as_f64().unwrap() - run.duration()).abs() < 1e-6);
    // Trajectory rows are [t, x, y, alpha], starting at the start pose.
    let trajectory = doc["trajectory"].as_array().unwrap();
    assert!(trajectory.len() > 100);
    assert_eq!(trajectory[0].as_array().unwrap().len(), 4);
    assert_eq!(trajectory[0][1], 5.0);
    // --no-trajectory leaves it out, nothing else.
    let short = json(&dpna(&["plan", S1, "--json", "--no-trajectory"]));
    assert!(short.get("trajectory").is_none());
    assert_eq!(short["displacements"], doc["displacements"]);
    // DPNA-GA says so.
    let ga = json(&dpna(&[
        "plan",
        S1,
        "--json",
        "--planner",
        "dpna-ga",
        "--no-trajectory",
    ]));
    assert_eq!(ga["planner"], "dpna-ga");
}

#[test]
fn render_writes_one_frame_per_displacement_at_the_asked_size() {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("cli-render");
    let _ = std::fs::remove_dir_all(&dir);
    let gif = dir.with_extension("gif");
    let out = dpna(&[
        "render",
        S1,
        "--out",
        dir.to_str().unwrap(),
        "--size",
        "96x64",
        "--layers",
        "obstacles,robot",
        "--gif",
        gif.to_str().unwrap(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let run = dpna::sim::simulate(&load_world(S1).unwrap(), PlannerKind::Dpna);
    let mut names: Vec<String> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    let expected: Vec<String> = (0..run.displacements.len())
        .map(|i| format!("frame_{i:04}.png"))
        .collect();
    assert_eq!(names, expected);
    for name in &names {
        let img = image::open(dir.join(name)).unwrap();
        assert_eq!((img.width(), img.height()), (96, 64), "{name}");
    }
    let frames = image::codecs::gif::GifDecoder::new(std::io::BufReader::new(
        std::fs::File::open(&gif).unwrap(),
    ))
    .map(|d| image::AnimationDecoder::into_frames(d).count())
    .unwrap();
    assert_eq!(frames, names.len());
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        stderr.contains(&format!("wrote {} frames", names.len())),
        "{stderr}"
    );
    std::fs::remove_dir_all(&dir).unwrap();
    std::fs::remove_file(&gif).unwrap();
}

#[test]
fn bench_json_has_a_row_per_world_and_planner_and_a_summary() {
    let u_trap = concat!(env!("CARGO_MANIFEST_DIR"), "/worlds/u_trap.toml");
    let doc = json(&dpna(&["bench", S1, u_trap, "--repeats", "1", "--json"]));
    let rows = doc["results"].as_array().unwrap();
    let keys: Vec<(String, String)> = rows
        .iter()
        .map(|r| {
            (
                r["world"].as_str().unwrap().to_owned(),
                r["planner"].as_str().unwrap().to_owned(),
            )
        })
        .collect();
    let expected: Vec<(String, String)> = ["S1", "U trap"]
        .iter()
        .flat_map(|w| ["dpna", "dpna-ga"].map(|p| (w.to_string(), p.to_owned())))
        .collect();
    assert_eq!(keys, expected);
    for r in rows {
        assert_eq!(r["repeats"], 1);
        assert_eq!(r["status"], "reached", "{r}");
        let m = r["displacements"].as_f64().unwrap();
        let t = r["planning_time_ms"].as_f64().unwrap();
        let per = r["time_per_displacement_us"].as_f64().unwrap();
        assert!((per - 1e3 * t / m).abs() < 1e-6 * per.max(1.0), "{r}");
    }
    let s1 = &rows[0];
    assert_eq!(s1["displacements"], 10);
    assert!(doc["summary"].is_array() || doc["summary"].is_object());
}

#[test]
fn motion_overrides_the_world_file_in_plan_and_bench() {
    let stop = json(&dpna(&["plan", S1, "--json", "--no-trajectory"]));
    assert_eq!(stop["motion"], "stop");
    let through = json(&dpna(&[
        "plan",
        S1,
        "--motion",
        "continuous",
        "--json",
        "--no-trajectory",
    ]));
    assert_eq!(through["motion"], "continuous");
    assert_eq!(through["status"], "reached");
    let (t_stop, t_through) = (
        stop["duration_s"].as_f64().unwrap(),
        through["duration_s"].as_f64().unwrap(),
    );
    assert!(t_through < 0.6 * t_stop, "{t_through} s against {t_stop} s");
    // Both modes in one bench, with BARN's figures per row and per planner and motion.
    let doc = json(&dpna(&[
        "bench",
        S1,
        "--repeats",
        "1",
        "--motion",
        "both",
        "--time-limit",
        "100",
        "--json",
    ]));
    let rows = doc["results"].as_array().unwrap();
    let motions: Vec<&str> = rows.iter().map(|r| r["motion"].as_str().unwrap()).collect();
    assert_eq!(motions, ["stop", "stop", "continuous", "continuous"]);
    for r in rows {
        let (t_opt, t, score) = (
            r["t_opt_s"].as_f64().unwrap(),
            r["time_s"].as_f64().unwrap(),
            r["score"].as_f64().unwrap(),
        );
        assert!(
            (score - t_opt / t.clamp(2.0 * t_opt, 8.0 * t_opt)).abs() < 1e-9,
            "{r}"
        );
        assert_eq!(r["time_limit_s"], 100.0);
    }
    let summary = doc["summary"].as_array().unwrap();
    assert_eq!(summary.len(), 4);
    assert!(summary.iter().all(|s| s["mean_score"].as_f64().is_some()));
}

#[test]
fn a_bad_motion_or_time_limit_is_bad_input() {
    for args in [
        &["plan", S1, "--motion", "fast"][..],
        &["bench", S1, "--motion", "sometimes"],
        &["bench", S1, "--time-limit", "0"],
        &["bench", S1, "--time-limit", "inf"],
        &["gui", "--motion", "continuous"],
    ] {
        let out = dpna(args);
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        assert!(out.stdout.is_empty());
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(!stderr.contains("panicked"), "{stderr}");
    }
}

#[test]
fn an_error_names_the_line_and_column_readme_shows() {
    let path = "tests/invalid_worlds/goal_in_obstacle.toml";
    let out = Command::new(env!("CARGO_BIN_EXE_dpna"))
        .args(["check", path])
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert_eq!(
        String::from_utf8_lossy(&out.stderr),
        "error: tests/invalid_worlds/goal_in_obstacle.toml:3:8: goal [20, 20] is inside or touching obstacle #1 (robot radius 2.75 counted)\n"
    );
}

#[test]
fn snapshot_exits_0_on_a_match_1_on_a_mismatch_and_2_on_bad_input() {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("cli-snapshot");
    let _ = std::fs::remove_dir_all(&dir);
    let refs = dir.join("refs");
    let refs_arg = refs.to_str().unwrap();
    let small = ["--size", "160x90"];
    let out = dpna(&["snapshot", S1, "--refs", refs_arg]);
    assert_eq!(
        out.status.code(),
        Some(2),
        "no reference directory is bad input"
    );
    let out = dpna(
        &[
            &["snapshot", S1, "--refs", refs_arg, "--update"][..],
            &small,
        ]
        .concat(),
    );
    assert_eq!(out.status.code(), Some(0));
    let m = load_world(S1)
        .map(|w| dpna::sim::simulate(&w, PlannerKind::Dpna))
        .unwrap();
    let frames = m.displacements.len();
    let count = |suffix: &str| {
        std::fs::read_dir(&refs)
            .unwrap()
            .filter(|e| {
                let name = e.as_ref().unwrap().file_name();
                name.to_string_lossy().ends_with(suffix)
            })
            .count()
    };
    assert_eq!(count(".png"), frames, "one reference per displacement");
    let out = dpna(&[&["snapshot", S1, "--refs", refs_arg][..], &small].concat());
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stdout)
    );
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert_eq!(
        stdout.lines().filter(|l| l.starts_with("ok ")).count(),
        frames
    );

    // Another layer set is another picture: every frame fails, with its actual and diff.
    let args = [
        &["snapshot", S1, "--refs", refs_arg, "--layers", "obstacles"][..],
        &small,
    ]
    .concat();
    let out = dpna(&args);
    assert_eq!(out.status.code(), Some(1));
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert_eq!(
        stdout
            .lines()
            .filter(|l| l.starts_with("MISMATCH "))
            .count(),
        frames,
        "{stdout}"
    );
    assert_eq!((count("-actual.png"), count("-diff.png")), (frames, frames));
    // A match again cleans them up; a bad world is bad input.
    assert_eq!(
        dpna(&[&["snapshot", S1, "--refs", refs_arg][..], &small].concat())
            .status
            .code(),
        Some(0)
    );
    assert_eq!(count("-actual.png") + count("-diff.png"), 0);
    let out = dpna(&["snapshot", "no/such/world.toml", "--refs", refs_arg]);
    assert_eq!(out.status.code(), Some(2));
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn figure_writes_every_figure_type_and_svg_needs_no_gpu() {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("cli-figure");
    let _ = std::fs::remove_dir_all(&dir);
    let world = concat!(env!("CARGO_MANIFEST_DIR"), "/worlds/s1_initial_error.toml");
    let out = dpna(&[
        "figure",
        world,
        "--out",
        dir.to_str().unwrap(),
        "--format",
        "svg",
        "--size",
        "320x180",
    ]);
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let listed: Vec<String> = String::from_utf8_lossy(&out.stdout)
        .lines()
        .map(str::to_owned)
        .collect();
    for name in [
        "path",
        "tracking",
        "errors",
        "surfaces",
        "lyapunov",
        "speeds",
        "heading",
        "coordinates",
    ] {
        let path = dir.join(format!("{name}.svg"));
        assert!(
            listed.contains(&path.display().to_string()),
            "{name} not listed"
        );
        let text = std::fs::read_to_string(&path).unwrap();
        assert!(
            text.starts_with("<svg") && text.contains("</svg>"),
            "{name}"
        );
    }
    // An unknown format is a usage error.
    let out = dpna(&[
        "figure",
        world,
        "--out",
        dir.to_str().unwrap(),
        "--format",
        "pdf",
    ]);
    assert_eq!(out.status.code(), Some(2));
    std::fs::remove_dir_all(&dir).unwrap();
}
