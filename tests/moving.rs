//! Moving obstacles slower than the robot, with room to step aside, never touch it: random
//! open rooms with one to six movers (ping-pong, loop and once paths, speeds up to 0.8 of the
//! reference speed, start and goal off their paths), checked at every integration step with
//! the independent geometry of tests/common. Every run ends, and a run that touches anything
//! says `collided`.

mod common;

use dpna::planner::PlannerKind;
use proptest::prelude::*;
use std::fmt::Write as _;

/// Robot radius and reference speed of every generated world (S1's: cm, cm/s).
const R: f64 = 2.75;
const V_R: f64 = 5.0;
/// The room.
const W: f64 = 80.0;
const H: f64 = 50.0;

/// One mover: a disc of `radius` whose path crosses the straight route from start to goal at
/// `at` (a fraction of the way): `kind` 0 across it, 1 along it (head-on or overtaking), 2 a
/// square loop around that point; `speed` as a fraction of v_r, mode 0 ping-pong, 1 loop
/// (closed squares only), 2 once.
#[derive(Debug, Clone)]
struct Mover {
    center: (f64, f64),
    along: (f64, f64),
    radius: f64,
    speed: f64,
    square: bool,
    mode: usize,
}

fn mover(start: (f64, f64), goal: (f64, f64)) -> impl Strategy<Value = Mover> {
    (
        0.25..0.75f64,
        -3.0..3.0f64,
        0usize..3,
        6.0..16.0f64,
        -0.4..0.4f64,
        1.0..3.0f64,
        0.1..0.8f64,
        0usize..3,
    )
        .prop_map(move |(at, off, kind, half, skew, radius, speed, mode)| {
            let (dx, dy) = (goal.0 - start.0, goal.1 - start.1);
            let len = (dx * dx + dy * dy).sqrt();
            let (ux, uy) = (dx / len, dy / len);
            let center = (start.0 + dx * at - uy * off, start.1 + dy * at + ux * off);
            // Across the route (its normal, skewed), or along it.
            let (nx, ny) = (-uy + skew * ux, ux + skew * uy);
            let along = match kind {
                1 => (ux * half, uy * half),
                _ => (nx * half, ny * half),
            };
            // A `loop` on an open path jumps back to its start: no sensor can predict that, so
            // loops go round closed squares.
            let square = kind == 2;
            let mode = if mode == 1 && !square { 0 } else { mode };
            Mover {
                center,
                along,
                radius,
                speed,
                square,
                mode,
            }
        })
}

impl Mover {
    fn path(&self) -> Vec<(f64, f64)> {
        let (cx, cy) = self.center;
        let (ax, ay) = self.along;
        if self.square {
            vec![
                (cx - ax, cy - ay),
                (cx - ay, cy + ax),
                (cx + ax, cy + ay),
                (cx + ay, cy - ax),
                (cx - ax, cy - ay),
            ]
        } else {
            vec![(cx - ax, cy - ay), (cx + ax, cy + ay)]
        }
    }

    /// Distance from `p` to the region the mover's disc sweeps.
    fn swept_distance(&self, p: (f64, f64)) -> f64 {
        self.path()
            .windows(2)
            .map(|w| common::seg_dist(p.0, p.1, w[0].0, w[0].1, w[1].0, w[1].1))
            .fold(f64::INFINITY, f64::min)
            - self.radius
    }
}

/// The room every generated world is in, with its start, goal and sampling seed: the robot,
/// the planner and the controller as the property test sets them, no mover yet.
fn room(start: (f64, f64), goal: (f64, f64), seed: u64) -> String {
    let mut s = String::new();
    let _ = writeln!(s, "name = \"movers\"\nunits = \"cm\"");
    let _ = writeln!(s, "bounds = {{ min = [0.0, 0.0], max = [{W}, {H}] }}");
    let _ = writeln!(
        s,
        "start = {{ position = [{}, {}], heading_deg = 0.0 }}",
        start.0, start.1
    );
    let _ = writeln!(s, "goal = [{}, {}]", goal.0, goal.1);
    let _ = writeln!(
        s,
        "[robot]\nradius = {R}\nwheel_base = 5.3\nmax_wheel_speed = 20.0"
    );
    let _ = writeln!(
        s,
        "[planner]\nmax_range = 12.0\nsearch_radius = 4.0\nmax_displacements = 200\nseed = {seed}"
    );
    let _ = writeln!(s, "[controller]\nreference_speed = {V_R}");
    s
}

/// A generated world: its [`room`], then the movers.
fn world_text(movers: &[Mover], start: (f64, f64), goal: (f64, f64), seed: u64) -> String {
    let mut s = room(start, goal, seed);
    for m in movers {
        let (cx, cy) = m.path()[0];
        let path: Vec<String> = m
            .path()
            .iter()
            .map(|(x, y)| format!("[{x}, {y}]"))
            .collect();
        let mode = ["ping-pong", "loop", "once"][m.mode];
        let _ = writeln!(
            s,
            "[[moving_obstacles]]\ncircle = {{ center = [{cx}, {cy}], radius = {} }}\n\
             path = [{}]\nspeed = {}\nmode = \"{mode}\"",
            m.radius,
            path.join(", "),
            m.speed * V_R
        );
    }
    s
}

/// The movers whose paths stay inside the room and keep off the start and the goal by two
/// robot diameters.
fn placeable(movers: Vec<Mover>, start: (f64, f64), goal: (f64, f64)) -> Vec<Mover> {
    movers
        .into_iter()
        .filter(|m| {
            m.path().iter().all(|(x, y)| {
                *x > m.radius + 1.0
                    && *x < W - m.radius - 1.0
                    && *y > m.radius + 1.0
                    && *y < H - m.radius - 1.0
            }) && m.swept_distance(start) > 4.0 * R
                && m.swept_distance(goal) > 4.0 * R
        })
        .collect()
}

/// Minimum over the trajectory of the distance from the body to every mover (independent
/// geometry), and where.
fn mover_clearance(run: &dpna::sim::Run) -> (f64, f64) {
    let w = &run.world;
    let mut worst = (f64::INFINITY, 0.0);
    for s in &run.trajectory {
        for m in &w.moving_obstacles {
            let (ox, oy) = common::moving_offset(m, s.t);
            let d =
                common::shape_dist(&m.shape, ox, oy, s.pose.x, s.pose.y) - w.robot.radius as f64;
            if d < worst.0 {
                worst = (d, s.t);
            }
        }
    }
    worst
}

proptest! {
    #![proptest_config(common::proptest_config(24))]

    #[test]
    fn movers_slower_than_the_robot_never_touch_it(
        (start, goal, movers) in (12.0..H - 12.0, 12.0..H - 12.0).prop_flat_map(|(sy, gy)| {
            let (start, goal) = ((6.0, sy), (W - 6.0, gy));
            (Just(start), Just(goal), prop::collection::vec(mover(start, goal), 1..7))
        }),
        seed in any::<u64>(),
    ) {
        let movers = placeable(movers, start, goal);
        prop_assume!(!movers.is_empty());
        let text = world_text(&movers, start, goal, seed);
        let mut world = dpna::world::parse_world(&text, "movers.toml")
            .map_err(|e| TestCaseError::fail(format!("{e}\n{text}")))?;
        // In both motion modes: continuous motion stops at u_lo(m) when it senses a mover.
        for motion in dpna::world::Motion::ALL {
            world.controller.motion = motion;
            let run = dpna::sim::simulate(&world, PlannerKind::Dpna);
            let budget = dpna::world::budget::RunBudget::of(&world);
            prop_assert!(run.trajectory.len() as u64 <= budget.samples);
            let (clearance, at) = mover_clearance(&run);
            // For comparing planner rules by their near misses (far more of them than
            // grazes) and by the runs that do not arrive (a robot that never leaves touches
            // nothing): `DPNA_PRINT_CLEARANCE=1 ... -- --nocapture` prints every room's.
            if std::env::var_os("DPNA_PRINT_CLEARANCE").is_some() {
                println!(
                    "least mover clearance {motion:?} {} {clearance:.4}",
                    run.status.name()
                );
            }
            prop_assert!(
                clearance >= 0.0,
                "{motion:?}: a mover touches the robot at t = {at:.2} s (clearance {clearance:.3}), status {}\n{text}",
                run.status.name()
            );
            let walls = common::run_min_clearance(&run);
            prop_assert!(walls >= -1e-6, "{motion:?}: contact (clearance {walls}), status {}\n{text}", run.status.name());
            prop_assert_ne!(run.status.name(), "collided");
        }
    }
}

/// Found by the property above with a random seed (CI, 2026-12-17): four movers whose paths
/// cross around the robot corner it at t = 75 s (every candidate meets one), it flees 1.6 cm
/// and the square mover grazed it (clearance -0.005 cm at t = 77.23 s). Clear since the robot
/// waits for a mover that blocks its way, leaves a threatened place at the evasion limits and,
/// when nothing is safe, flees to the largest predicted gap.
#[test]
fn four_crossing_movers_do_not_touch_the_robot() {
    run_untouched(&four_movers_world(), "");
}

/// Runs `world` with DPNA and asserts that no mover touches the robot at any integration step
/// ([`mover_clearance`]); `what` leads the message. Returns the run, for further checks.
fn run_untouched(world: &dpna::world::World, what: &str) -> dpna::sim::Run {
    let run = dpna::sim::simulate(world, PlannerKind::Dpna);
    let (clearance, at) = mover_clearance(&run);
    assert!(
        clearance >= 0.0,
        "{what}touched at t = {at:.2} s ({clearance:.3}), status {}",
        run.status.name()
    );
    run
}

/// The movers of [`four_movers_world`].
const FOUR_MOVERS: &str = r#"
[[moving_obstacles]]
circle = { center = [38.834494418254344, 5.636618925615204], radius = 1.4353709971179933 }
path = [[38.834494418254344, 5.636618925615204], [30.927478790424562, 13.811334949741532], [39.10219481455089, 21.718350577571314], [47.00921044238068, 13.543634553444988], [38.834494418254344, 5.636618925615204]]
speed = 1.8216351993749205
mode = "ping-pong"
[[moving_obstacles]]
circle = { center = [36.3543947037796, 9.934108092364577], radius = 2.004507091280663 }
path = [[36.3543947037796, 9.934108092364577], [34.97702965777115, 27.663410788018048]]
speed = 0.5
mode = "once"
[[moving_obstacles]]
circle = { center = [40.5295425318115, 5.819308659715395], radius = 1.9039778348508347 }
path = [[40.5295425318115, 5.819308659715395], [32.215486651167296, 16.705647506202233], [43.10182549765413, 25.019703386846437], [51.41588137829834, 14.133364540359603], [40.5295425318115, 5.819308659715395]]
speed = 2.3585183581481695
mode = "ping-pong"
[[moving_obstacles]]
circle = { center = [28.54660869617634, 7.623016425589254], radius = 2.52339891443793 }
path = [[28.54660869617634, 7.623016425589254], [27.941625835870507, 23.039657946998837]]
speed = 1.7588828044462101
mode = "ping-pong"
"#;

/// The room of FOUR_MOVERS, where the property test found it.
fn four_movers_world() -> dpna::world::World {
    found_room(
        (6.0, 18.868107420906238),
        (74.0, 13.474923867542833),
        4149823583210986651,
        FOUR_MOVERS,
    )
}

/// A [`room`] the property test found a case in, with its `movers` (world-file text).
fn found_room(start: (f64, f64), goal: (f64, f64), seed: u64, movers: &str) -> dpna::world::World {
    let text = room(start, goal, seed) + movers;
    dpna::world::parse_world(&text, "found.toml").unwrap()
}

/// Found by the property above (seed 346, 2026-12-21): the robot waits beside a loop corner
/// of the largest of five movers, which turns there towards it; nothing is safe, and with the
/// whole stay counted every way out looked as bad (the flight kept the least room; a graze of
/// -0.009 cm at t = 28.46 s in stop mode). Clear since a flight whose best way out is
/// predicted to meet a mover is ranked with the next turn's stay (`MoverCheck::flight`).
#[test]
fn five_movers_round_a_corner_do_not_touch_the_robot() {
    let mut world = five_movers_world();
    for motion in dpna::world::Motion::ALL {
        world.controller.motion = motion;
        let run = run_untouched(&world, &format!("{motion:?}: "));
        assert_eq!(run.status.name(), "reached", "{motion:?}");
    }
}

/// The movers of [`five_movers_world`].
const FIVE_MOVERS: &str = r#"
[[moving_obstacles]]
circle = { center = [45.34045057417756, 17.078702812088512], radius = 2.962174025225362 }
path = [[45.34045057417756, 17.078702812088512], [36.29151350028165, 26.429708893719685], [45.64251958191283, 35.47864596761559], [54.691456655808736, 26.127639885984415], [45.34045057417756, 17.078702812088512]]
speed = 3.708685582864131
mode = "loop"
[[moving_obstacles]]
circle = { center = [28.094091808720954, 19.524655444912046], radius = 1.3662913370655811 }
path = [[28.094091808720954, 19.524655444912046], [20.63691485104048, 28.512280837421496], [29.62454024354993, 35.969457795101974], [37.081717201230404, 26.98183240259252], [28.094091808720954, 19.524655444912046]]
speed = 1.7258925372796539
mode = "once"
[[moving_obstacles]]
circle = { center = [46.9641625407771, 13.716902892459814], radius = 1.194964022084826 }
path = [[46.9641625407771, 13.716902892459814], [39.038117824391826, 26.05180134404314], [51.373016275975154, 33.97784606042842], [59.29906099236043, 21.64294760884509], [46.9641625407771, 13.716902892459814]]
speed = 3.520316981133993
mode = "loop"
[[moving_obstacles]]
circle = { center = [31.543881463766052, 11.057814371811741], radius = 1.7679217349965974 }
path = [[31.543881463766052, 11.057814371811741], [35.14104751696295, 39.23578025490062]]
speed = 3.3942590956075342
mode = "ping-pong"
[[moving_obstacles]]
circle = { center = [38.147589833702376, 10.185851137774387], radius = 1.0727860874590691 }
path = [[38.147589833702376, 10.185851137774387], [28.10339646569583, 41.177828850146845]]
speed = 0.8245263655942421
mode = "once"
"#;

/// The room of FIVE_MOVERS, where the property test found it.
fn five_movers_world() -> dpna::world::World {
    found_room(
        (6.0, 26.550489074044247),
        (74.0, 22.603782151491792),
        207677537652161730,
        FIVE_MOVERS,
    )
}

/// A graze the planner did not avoid (seed 305 of the property above, 2026-12-23),
/// continuous motion: two slow discs rise side by side towards the top wall, 4.4 cm apart
/// (the robot is 5.5 wide). Threatened at t = 12.0 s, the evasion takes the safe point of
/// largest predicted gap, against the wall straight up their way (the prediction sees a clear
/// stay there, not the dead end); from t = 14.1 s nothing is safe. With the doubt in the
/// flight's ranking, a run of flights of a fraction of R each ended in a touch (-0.023 cm at
/// t = 17.24 s); ranked by the straight-on prediction alone, the flights get out.
#[test]
fn two_movers_rising_to_a_wall_do_not_pin_the_robot_there() {
    let mut world = found_room(
        (6.0, 36.826020096948284),
        (74.0, 26.496316341681815),
        5862820083469210078,
        RISING_TO_A_WALL,
    );
    world.controller.motion = dpna::world::Motion::Continuous;
    run_untouched(&world, "");
}

/// The movers of [`two_movers_rising_to_a_wall_do_not_pin_the_robot_there`].
const RISING_TO_A_WALL: &str = r#"
[[moving_obstacles]]
circle = { center = [44.43641198074608, 20.93726696569764], radius = 2.634360984729976 }
path = [[44.43641198074608, 20.93726696569764], [30.77285902606124, 30.007601835164024], [39.84319389552763, 43.67115478984886], [53.506746850212465, 34.60081992038248], [44.43641198074608, 20.93726696569764]]
speed = 2.125399072645623
mode = "ping-pong"
[[moving_obstacles]]
circle = { center = [44.3019857226602, 19.655866077340733], radius = 1 }
path = [[44.3019857226602, 19.655866077340733], [48.10851550591354, 44.71408956504327]]
speed = 1.4699814822551578
mode = "ping-pong"
[[moving_obstacles]]
circle = { center = [50.1245348573844, 16.038964026629834], radius = 1 }
path = [[50.1245348573844, 16.038964026629834], [54.307012961799664, 43.57203930531206]]
speed = 1.7755436958188353
mode = "once"
"#;

/// A goal edited while the robot drives among movers ([`dpna::sim::replan_from`]) resumes
/// with the revisit memory the run had: the places it left only because a mover came (an
/// evasion, a wait) are no revisits there either. Replanned at the scan after each such
/// displacement of head-on, with the goals unchanged, the next displacement counts the same
/// earlier positions as the run did, and so chooses the same local objective.
#[test]
fn a_replan_among_movers_keeps_the_revisit_memory_of_the_run() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/worlds/head_on.toml");
    let world = dpna::world::load_world(path).unwrap();
    let run = dpna::sim::simulate(&world, PlannerKind::Dpna);
    let d = &run.displacements;
    let after_evasion: Vec<usize> = (1..d.len())
        .filter(|&k| d[k - 1].evasion != dpna::planner::Evasion::None)
        .filter(|&k| d[k].goal_index == d[k - 1].goal_index)
        .collect();
    assert!(after_evasion.len() >= 2, "head-on evades and waits");
    for k in after_evasion {
        let mut resumed = dpna::sim::replan_from(&run, d[k].time, vec![]);
        resumed.step_displacement();
        let resumed = resumed.finish();
        let again = &resumed.displacements[k];
        assert_eq!(again.index, d[k].index);
        assert_eq!(again.position, d[k].position, "m = {k}");
        assert_eq!(again.earlier_positions, d[k].earlier_positions, "m = {k}");
        assert_eq!(again.local_objective(), d[k].local_objective(), "m = {k}");
    }
}
