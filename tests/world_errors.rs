//! One test per malformed world file in tests/invalid_worlds/: the error names the file, the
//! line of the broken key (or of its table) where the parser knows it, and the broken rule.
//! `dpna check` and `dpna plan` exit 2 and print nothing on stdout.

use std::process::Command;

fn check(name: &str, line: Option<usize>, rule: &str) {
    let path = format!(
        "{}/tests/invalid_worlds/{name}.toml",
        env!("CARGO_MANIFEST_DIR")
    );
    let err = dpna::world::load_world(&path).expect_err("the file is invalid");
    assert_eq!(err.path, path, "the error names the file");
    assert_eq!(err.line, line, "line of {err}");
    assert!(err.message.contains(rule), "{err} should say {rule:?}");
    for args in [
        vec!["check", path.as_str()],
        vec!["plan", path.as_str(), "--json"],
    ] {
        let out = Command::new(env!("CARGO_BIN_EXE_dpna"))
            .args(&args)
            .output()
            .unwrap();
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        assert!(out.stdout.is_empty(), "{args:?} printed on stdout");
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(stderr.contains(rule), "{args:?}: {stderr}");
    }
}

#[test]
fn absurd_max_displacements() {
    check(
        "absurd_max_displacements",
        Some(6),
        "planner max_displacements must be between 1 and 100000",
    );
}

#[test]
fn absurd_rotations() {
    check(
        "absurd_rotations",
        Some(6),
        "planner rotations must be between 1 and 3600",
    );
}

#[test]
fn binary() {
    check(
        "binary",
        Some(2),
        "not a text file (a NUL byte here): expected a TOML world file",
    );
}

#[test]
fn empty() {
    check(
        "empty",
        Some(1),
        "the file is empty: a world needs at least `name`, `start` and `goal`",
    );
}

#[test]
fn empty_goals() {
    check(
        "empty_goals",
        Some(3),
        "`goals` must list at least one point",
    );
}

#[test]
fn epsilon_too_big() {
    check(
        "epsilon_too_big",
        Some(6),
        "planner epsilon must lie in (0, 0.1] (paper, section III.B)",
    );
}

#[test]
fn epsilon_zero() {
    check(
        "epsilon_zero",
        Some(6),
        "planner epsilon must lie in (0, 0.1] (paper, section III.B)",
    );
}

#[test]
fn goal_and_goals() {
    check(
        "goal_and_goals",
        Some(4),
        "give either `goal` or `goals`, not both",
    );
}

#[test]
fn goal_in_obstacle() {
    check(
        "goal_in_obstacle",
        Some(3),
        "is inside or touching obstacle #1 (robot radius 2.75 counted)",
    );
}

#[test]
fn goal_outside_bounds() {
    check(
        "goal_outside_bounds",
        Some(4),
        "is outside the bounds or closer than the robot radius",
    );
}

#[test]
fn inf_value() {
    check(
        "inf_value",
        Some(5),
        "obstacle #1 circle center must be a finite number",
    );
}

#[test]
fn inverted_bounds() {
    check(
        "inverted_bounds",
        Some(2),
        "bounds are inverted or empty: need min < max on both axes",
    );
}

#[test]
fn inverted_rect() {
    check(
        "inverted_rect",
        Some(5),
        "obstacle #1 rect must have min < max on both axes",
    );
}

#[test]
fn missing_goal() {
    check(
        "missing_goal",
        Some(1),
        "missing `goal` (or `goals`): where should the robot go?",
    );
}

#[test]
fn missing_start() {
    check(
        "missing_start",
        Some(1),
        "invalid world file: missing field `start`",
    );
}

#[test]
fn moving_zero_speed() {
    check(
        "moving_zero_speed",
        Some(8),
        "moving obstacle #1 speed must be > 0",
    );
}

#[test]
fn nan_value() {
    check("nan_value", Some(3), "goal must be a finite number");
}

#[test]
fn negative_count() {
    check(
        "negative_count",
        Some(6),
        "invalid world file: invalid value: integer `-5`",
    );
}

#[test]
fn negative_radius() {
    check(
        "negative_radius",
        Some(5),
        "obstacle #1 circle radius must be > 0",
    );
}

#[test]
fn negative_speed() {
    check(
        "negative_speed",
        Some(6),
        "controller reference_speed must be a finite number > 0",
    );
}

#[test]
fn not_utf8() {
    check(
        "not_utf8",
        Some(1),
        "not a text file (invalid UTF-8 at byte 0): expected a TOML world file",
    );
}

#[test]
fn polygon_self_intersecting() {
    check(
        "polygon_self_intersecting",
        Some(5),
        "obstacle #1 polygon is self-intersecting (or repeats a point)",
    );
}

#[test]
fn polygon_two_points() {
    check(
        "polygon_two_points",
        Some(5),
        "obstacle #1 polygon needs at least 3 points",
    );
}

#[test]
fn search_radius_too_big() {
    check(
        "search_radius_too_big",
        Some(7),
        "planner search_radius r_d = 9.5 must not exceed r_pv = max_range*(1-epsilon) = 9",
    );
}

#[test]
fn start_in_obstacle() {
    check(
        "start_in_obstacle",
        Some(2),
        "is inside or touching obstacle #1",
    );
}

#[test]
fn start_outside_bounds() {
    check(
        "start_outside_bounds",
        Some(3),
        "start [-5, 5] is outside the bounds",
    );
}

#[test]
fn start_touching_obstacle() {
    check(
        "start_touching_obstacle",
        Some(2),
        "start [10, 10] is inside or touching obstacle #1",
    );
}

#[test]
fn syntax_error() {
    check(
        "syntax_error",
        Some(3),
        "invalid world file: unclosed array",
    );
}

#[test]
fn two_shapes() {
    check(
        "two_shapes",
        Some(5),
        "obstacle #1 must have exactly one shape (`polygon`, `circle` or `rect`), found 2",
    );
}

#[test]
fn unknown_field() {
    check(
        "unknown_field",
        Some(4),
        "invalid world file: unknown field `colour`",
    );
}

#[test]
fn unknown_mode() {
    check(
        "unknown_mode",
        Some(9),
        "invalid world file: unknown variant `bounce`",
    );
}

#[test]
fn unknown_shape() {
    check(
        "unknown_shape",
        Some(6),
        "invalid world file: unknown field `triangle`",
    );
}

#[test]
fn wrong_type() {
    check(
        "wrong_type",
        Some(3),
        "invalid world file: invalid type: string \"far away\"",
    );
}

#[test]
fn zero_candidates() {
    check(
        "zero_candidates",
        Some(6),
        "planner candidates must be between 1 and 100000",
    );
}

#[test]
fn zero_dt() {
    check(
        "zero_dt",
        Some(6),
        "controller dt must lie in (0, 1] s, got 0",
    );
}

#[test]
fn negative_lateral_scale() {
    check(
        "negative_lateral_scale",
        Some(6),
        "controller lateral_scale must be a finite number > 0",
    );
}

#[test]
fn zero_robot_radius() {
    check(
        "zero_robot_radius",
        Some(6),
        "robot radius must be a finite number > 0",
    );
}

#[test]
fn zero_sensors() {
    check(
        "zero_sensors",
        Some(6),
        "planner sensors must be between 1 and 3600",
    );
}

#[test]
fn zero_wheel_speed() {
    check(
        "zero_wheel_speed",
        Some(6),
        "robot max_wheel_speed must be a finite number > 0",
    );
}

#[test]
fn too_many_rays() {
    check(
        "too_many_rays",
        Some(7),
        "planner sensors*rotations = K must be between 3 and 36000, got 72000",
    );
}

#[test]
fn too_few_rays() {
    check(
        "too_few_rays",
        Some(7),
        "planner sensors*rotations = K must be between 3 and 36000, got 2",
    );
}

#[test]
fn zero_max_range() {
    check(
        "zero_max_range",
        Some(6),
        "planner max_range must be a finite number > 0, got 0",
    );
}

#[test]
fn negative_tolerance() {
    check(
        "negative_tolerance",
        Some(6),
        "planner tolerance must be a finite number > 0, got -0.1",
    );
}

#[test]
fn zero_revisit_penalty() {
    check(
        "zero_revisit_penalty",
        Some(6),
        "planner revisit_penalty must be a finite number > 0, got 0",
    );
}

#[test]
fn negative_safety_margin() {
    check(
        "negative_safety_margin",
        Some(6),
        "planner safety_margin must be a finite number >= 0, got -1",
    );
}

#[test]
fn nan_moving_safety() {
    check(
        "nan_moving_safety",
        Some(6),
        "planner moving_safety must be a finite number >= 0, got NaN",
    );
}

#[test]
fn escape_growth_too_big() {
    check(
        "escape_growth_too_big",
        Some(6),
        "planner escape_growth must be between 0 and 10, got 11",
    );
}

#[test]
fn ga_population_one() {
    check(
        "ga_population_one",
        Some(6),
        "planner ga_population must be between 2 and 10000, got 1",
    );
}

#[test]
fn ga_zero_generations() {
    check(
        "ga_zero_generations",
        Some(6),
        "planner ga_generations must be between 1 and 100000, got 0",
    );
}

#[test]
fn ga_crossover_above_one() {
    check(
        "ga_crossover_above_one",
        Some(6),
        "planner ga_crossover_rate must lie in [0, 1], got 1.5",
    );
}

#[test]
fn ga_negative_mutation() {
    check(
        "ga_negative_mutation",
        Some(6),
        "planner ga_mutation_rate must lie in [0, 1], got -0.1",
    );
}

#[test]
fn dt_too_long() {
    check(
        "dt_too_long",
        Some(6),
        "controller dt must lie in (0, 1] s, got 2",
    );
}

#[test]
fn zero_area_polygon() {
    check(
        "zero_area_polygon",
        Some(5),
        "obstacle #1 polygon has zero area (its points lie on one line)",
    );
}

#[test]
fn moving_without_path() {
    check(
        "moving_without_path",
        Some(7),
        "moving obstacle #1 needs a `path` with at least one point",
    );
}

#[test]
fn start_in_moving_obstacle() {
    check(
        "start_in_moving_obstacle",
        Some(2),
        "start [1, 1] overlaps moving obstacle #1 at t = 0 (robot radius 2.75 counted)",
    );
}

#[test]
fn goal_where_mover_parks() {
    check(
        "goal_where_mover_parks",
        Some(3),
        "goal [20, 20] is inside or touching moving obstacle #1, which comes to rest there",
    );
}

/// Validation reads the parameter table: every key's value just outside its table range is
/// refused, at the key's own line, with the key named.
#[test]
fn every_parameter_out_of_its_table_range_is_refused_at_its_key() {
    use dpna::world::params::PARAMS;
    for spec in PARAMS {
        if spec.key == "seed" {
            continue;
        }
        // A choice: a name it does not have is refused at its key, the names listed.
        let mut defaults = dpna::world::Parameters::default();
        if matches!(
            (spec.field)(&mut defaults),
            dpna::world::params::Field::Choice(_)
        ) {
            let text = format!(
                "name = \"t\"\nstart = {{ position = [0.0, 0.0] }}\ngoal = [5.0, 0.0]\n\n[{}]\n# one key\n{} = \"teleport\"\n",
                spec.section.table(),
                spec.key
            );
            let e = dpna::world::parse_world(&text, "t.toml").expect_err(spec.key);
            assert_eq!(e.line, Some(7), "{}: {e}", spec.key);
            assert!(e.message.contains("teleport"), "{}: {e}", spec.key);
            continue;
        }
        let bad = spec.range.max * 2.0 + 1.0;
        let text = format!(
            "name = \"t\"\nstart = {{ position = [0.0, 0.0] }}\ngoal = [5.0, 0.0]\n\n[{}]\n# one key\n{} = {}\n",
            spec.section.table(),
            spec.key,
            if spec.range.max.fract() == 0.0 && spec.step == 1.0 {
                format!("{}", bad as u64)
            } else {
                format!("{bad:?}")
            }
        );
        let e = dpna::world::parse_world(&text, "t.toml").expect_err(spec.key);
        assert_eq!(e.line, Some(7), "{}: {e}", spec.key);
        assert!(e.message.contains(spec.key), "{}: {e}", spec.key);
    }
}

#[test]
fn initial_error_beyond_range() {
    check(
        "initial_error_beyond_range",
        Some(6),
        "an initial tracking error of 50 is farther than the sensor range d_max = 10",
    );
}

/// The robot starts 3 units ahead of the start (x_e = -3, heading 0): inside the obstacle.
#[test]
fn initial_error_into_obstacle() {
    check(
        "initial_error_into_obstacle",
        Some(5),
        "the robot's start (start less [controller] initial_x_e, initial_y_e) [8, 5] is inside or touching obstacle #1",
    );
}

#[test]
fn sensing_dropout_above_one() {
    check(
        "sensing_dropout_above_one",
        Some(7),
        "sensing dropout must lie in [0, 1], got 1.5",
    );
}

#[test]
fn sensing_unknown_key() {
    check("sensing_unknown_key", Some(6), "unknown field `noise`");
}
