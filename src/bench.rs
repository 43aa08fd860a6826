//! Measuring the planners from the outside: scaling sweeps (time per displacement against N, K
//! and the number of obstacles) and the side-by-side world comparison of `dpna bench`, with a
//! per-planner summary (BARN's success criterion).
//!
//! Nothing here changes what the planner does. The sweep times the pieces of one displacement
//! by calling them one after another, exactly as [`crate::planner::plan`] does:
//! [`SensorWorld::scan`] (the scan), [`Evaluator::new`] (DP points and the safety table),
//! [`Evaluator::evaluate_polar`] on N sunflower points (candidate evaluation), and then the
//! whole [`crate::planner::plan`] (DPNA and DPNA-GA) on the same prepared scan.
//!
//! All timings are wall clock, taken sequentially in one process, after warm-up passes; each
//! figure is the mean over the probe positions of the median over repeats at that position.

#[cfg(feature = "render")]
pub mod plot;
pub mod shortest;

use crate::planner::{self, Evaluator, PlanInput, PlannerKind};
use crate::report::{self, BenchReport, BenchRow, FailureCounts, PlannerSummary, fmt_opt};
use crate::rng::Rng;
use crate::sensing::SensorWorld;
use crate::sim;
use crate::world::{Bounds, Motion, PlannerParams, RobotParams, Shape, Start, World};
use glam::Vec2;
use serde::Serialize;
use std::hint::black_box;
use web_time::Instant;

/// BARN's success criterion: the run ends within this distance of the goal (world units, m
/// in BARN) and never touches an obstacle.
pub const SUCCESS_GOAL_DISTANCE: f64 = 1.0;

/// What one sweep varies.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum SweepParameter {
    /// N, candidates per displacement.
    Candidates,
    /// K = n*q, scan rays.
    Rays,
    /// Number of random discs in the world.
    Obstacles,
}

impl SweepParameter {
    /// Short name (`N`, `K`, `obstacles`).
    pub fn symbol(self) -> &'static str {
        match self {
            SweepParameter::Candidates => "N",
            SweepParameter::Rays => "K",
            SweepParameter::Obstacles => "obstacles",
        }
    }
}

/// How to run the scaling sweeps.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SweepConfig {
    /// N values (at K = `base_rays`, `base_obstacles` discs).
    pub candidates: Vec<usize>,
    /// K values (at N = `base_candidates`, `base_obstacles` discs).
    pub rays: Vec<usize>,
    /// Obstacle counts (at N = `base_candidates`, K = `base_rays`).
    pub obstacles: Vec<usize>,
    /// N while another parameter varies.
    pub base_candidates: usize,
    /// K while another parameter varies.
    pub base_rays: usize,
    /// Obstacle count while another parameter varies.
    pub base_obstacles: usize,
    /// Side of the square world, world units.
    pub world_size: f32,
    /// Robot positions probed per pass (the figures are means over them).
    pub positions: usize,
    /// Timed passes per point (the median is reported).
    pub repeats: usize,
    /// Untimed passes before them.
    pub warmup: usize,
    /// Seed of the obstacle field and the probe positions.
    pub seed: u64,
}

impl Default for SweepConfig {
    fn default() -> Self {
        Self {
            candidates: vec![100, 300, 1000, 3000, 10000],
            rays: vec![36, 100, 360, 1000, 3600],
            obstacles: vec![10, 100, 1000, 10000],
            base_candidates: 1000,
            base_rays: 360,
            base_obstacles: 1000,
            world_size: 320.0,
            positions: 16,
            repeats: 5,
            warmup: 1,
            seed: 1,
        }
    }
}

/// Median timings of one sweep point, microseconds per displacement.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SweepPoint {
    /// Value of the swept parameter.
    pub value: usize,
    /// N in force.
    pub candidates: usize,
    /// K in force.
    pub rays: usize,
    /// Obstacles in the world.
    pub obstacles: usize,
    /// Mean L (obstacle points within r_pv) over the probe positions.
    pub obstacle_points: f64,
    /// The scan (`SensorWorld::scan`), not part of `planning_time_ms`.
    pub scan_us: f64,
    /// `Evaluator::new`: DP points and the safety table.
    pub safety_us: f64,
    /// F at the N candidates and the choice of the smallest.
    pub evaluation_us: f64,
    /// The whole DPNA `planner::plan` (what `planning_time_ms` adds up).
    pub plan_us: f64,
    /// The whole DPNA-GA `planner::plan` on the same scan (J*(H+1) evaluations).
    pub plan_ga_us: f64,
}

/// Log-log slopes (least squares fit of log t against log value) of one sweep.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Slopes {
    /// Of `scan_us`.
    pub scan: f64,
    /// Of `safety_us`.
    pub safety: f64,
    /// Of `evaluation_us`.
    pub evaluation: f64,
    /// Of `plan_us`.
    pub plan: f64,
    /// Of `plan_ga_us`.
    pub plan_ga: f64,
}

/// One sweep: a parameter, its points in increasing order, the fitted slopes.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Sweep {
    /// What varies.
    pub parameter: SweepParameter,
    /// `N`, `K` or `obstacles`.
    pub symbol: &'static str,
    /// The points, sorted by value.
    pub points: Vec<SweepPoint>,
    /// Log-log slopes over all the points.
    pub slopes: Slopes,
    /// Log-log slopes over the upper half of the points (the asymptotic growth, once fixed
    /// per-displacement costs no longer dominate).
    pub tail_slopes: Slopes,
}

/// `dpna bench --sweep --json`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SweepReport {
    /// The configuration measured.
    pub config: SweepConfig,
    /// The N, K and obstacle sweeps.
    pub sweeps: Vec<Sweep>,
}

/// A probe: where the robot scans from, its heading and goal.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Probe {
    position: Vec2,
    heading: f32,
    goal: Vec2,
}

/// A square world of side `size` with `count` seeded random discs (radius 0.2 to 0.6), none
/// overlapping the keep-out disc (robot radius + 1) around any probe position; and the probes.
fn sweep_world(count: usize, cfg: &SweepConfig) -> (World, Vec<Probe>) {
    let size = cfg.world_size;
    let robot = RobotParams::default();
    let mut rng = Rng::new(cfg.seed, 0xB0B5);
    // Probes on a coarse grid (jittered), away from the walls.
    let side = (cfg.positions as f32).sqrt().ceil().max(1.0) as usize;
    let cell = size * 0.8 / side as f32;
    let probes: Vec<Probe> = (0..cfg.positions)
        .map(|i| {
            let (cx, cy) = ((i % side) as f32, (i / side) as f32);
            let position = Vec2::new(
                size * 0.1 + (cx + 0.25 + 0.5 * rng.next_f32()) * cell,
                size * 0.1 + (cy + 0.25 + 0.5 * rng.next_f32()) * cell,
            );
            let heading = rng.next_f32() * std::f32::consts::TAU;
            let a = rng.next_f32() * std::f32::consts::TAU;
            let goal = (position + 50.0 * Vec2::new(a.cos(), a.sin()))
                .clamp(Vec2::splat(1.0), Vec2::splat(size - 1.0));
            Probe {
                position,
                heading,
                goal,
            }
        })
        .collect();
    let keep_out = robot.radius + 1.0;
    let mut obstacles = Vec::with_capacity(count);
    let mut disc_rng = Rng::new(cfg.seed, 0xD15C);
    while obstacles.len() < count {
        let center = Vec2::new(disc_rng.next_f32() * size, disc_rng.next_f32() * size);
        let radius = 0.2 + 0.4 * disc_rng.next_f32();
        if probes
            .iter()
            .all(|p| (p.position - center).length() > keep_out + radius)
        {
            obstacles.push(Shape::Circle { center, radius });
        }
    }
    let world = World {
        name: format!("sweep_{count}"),
        description: Some("generated scaling-sweep world".into()),
        units: None,
        bounds: Some(Bounds {
            min: Vec2::ZERO,
            max: Vec2::splat(size),
        }),
        start: Start {
            position: probes[0].position,
            heading_deg: 0.0,
        },
        goals: vec![probes[0].goal],
        robot,
        planner: PlannerParams::default(),
        controller: Default::default(),
        sensing: Default::default(),
        obstacles,
        moving_obstacles: Vec::new(),
        lesson: None,
    };
    (world, probes)
}

/// Sunflower offsets `(rho, phi)` of N points in the disk of radius `r_d` (the planner's
/// default sampler, without its per-displacement rotation).
fn sunflower(n: usize, r_d: f32) -> Vec<(f32, f32)> {
    const GOLDEN: f64 = 2.399_963_229_728_653;
    (0..n)
        .map(|j| {
            let rho = r_d * ((j as f32 + 0.5) / n as f32).sqrt();
            let phi = (j as f64 * GOLDEN).rem_euclid(std::f64::consts::TAU) as f32;
            (rho, phi)
        })
        .collect()
}

/// Times one sweep point: `params` in `world`, scanned from every probe.
fn measure_point(
    world: &World,
    probes: &[Probe],
    params: &PlannerParams,
    cfg: &SweepConfig,
) -> [f64; 6] {
    let sensors = SensorWorld::new(world);
    let robot = world.robot;
    let limits = crate::sim::reference_limits(world);
    let offsets = sunflower(params.candidates as usize, params.search_radius);
    let r_pv = params.virtual_radius();
    let per = probes.len().max(1) as f64;
    // samples[piece][probe]: one time per timed pass, s.
    let mut samples: Vec<[Vec<f64>; 5]> = vec![Default::default(); probes.len()];
    let mut l_total = 0.0;
    for pass in 0..cfg.warmup + cfg.repeats {
        for (pi, p) in probes.iter().enumerate() {
            let mut t_piece = [0.0f64; 5];
            let t = Instant::now();
            let scan = sensors.scan(p.position, p.heading, 0.0, params.rays(), params.max_range);
            t_piece[0] = t.elapsed().as_secs_f64();
            let u_o = scan.obstacle_points(r_pv);
            if pass == 0 {
                l_total += u_o.len() as f64;
            }
            let t = Instant::now();
            let e = Evaluator::new(
                &scan,
                &u_o,
                p.goal,
                &[],
                params,
                &robot,
                params.search_radius,
            );
            t_piece[1] = t.elapsed().as_secs_f64();
            let t = Instant::now();
            let origin = e.origin();
            let mut best = f32::INFINITY;
            for &(rho, phi) in &offsets {
                let point = origin + Vec2::new(rho * phi.cos(), rho * phi.sin());
                let f = e.evaluate_polar(point, rho, phi).f;
                if f < best {
                    best = f;
                }
            }
            black_box(best);
            t_piece[2] = t.elapsed().as_secs_f64();
            for (slot, kind) in [(3, PlannerKind::Dpna), (4, PlannerKind::DpnaGa)] {
                let input = PlanInput {
                    index: 0,
                    time: 0.0,
                    heading: p.heading,
                    goal: p.goal,
                    goal_index: 0,
                    last_goal: true,
                    earlier_positions: &[],
                    scan: scan.clone(),
                    movers: &[],
                    limits,
                    route: None,
                    obstacle_points: None,
                };
                let t = Instant::now();
                let d = planner::plan(kind, input, params, &robot);
                t_piece[slot] = t.elapsed().as_secs_f64();
                black_box(d);
            }
            if pass >= cfg.warmup {
                for (s, v) in samples[pi].iter_mut().zip(t_piece) {
                    s.push(v);
                }
            }
        }
    }
    // Per piece: the median over the repeats at each probe, then the mean over the probes, us.
    let mut out = [l_total / per, 0.0, 0.0, 0.0, 0.0, 0.0];
    for probe in &mut samples {
        for (piece, v) in probe.iter_mut().enumerate() {
            out[piece + 1] += report::median(v) * 1e6 / per;
        }
    }
    out
}

/// Least-squares slope of log(y) against log(x) over the pairs with x, y > 0 (0 when fewer
/// than two).
pub fn log_log_slope(xs: &[f64], ys: &[f64]) -> f64 {
    let pts: Vec<(f64, f64)> = xs
        .iter()
        .zip(ys)
        .filter(|(x, y)| **x > 0.0 && **y > 0.0)
        .map(|(x, y)| (x.ln(), y.ln()))
        .collect();
    if pts.len() < 2 {
        return 0.0;
    }
    let n = pts.len() as f64;
    let mx = pts.iter().map(|p| p.0).sum::<f64>() / n;
    let my = pts.iter().map(|p| p.1).sum::<f64>() / n;
    let sxx: f64 = pts.iter().map(|p| (p.0 - mx).powi(2)).sum();
    let sxy: f64 = pts.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum();
    if sxx == 0.0 { 0.0 } else { sxy / sxx }
}

fn slopes(points: &[SweepPoint]) -> Slopes {
    let xs: Vec<f64> = points.iter().map(|p| p.value as f64).collect();
    let fit = |f: fn(&SweepPoint) -> f64| {
        let ys: Vec<f64> = points.iter().map(f).collect();
        log_log_slope(&xs, &ys)
    };
    Slopes {
        scan: fit(|p| p.scan_us),
        safety: fit(|p| p.safety_us),
        evaluation: fit(|p| p.evaluation_us),
        plan: fit(|p| p.plan_us),
        plan_ga: fit(|p| p.plan_ga_us),
    }
}

/// K as n*q: 4 sensors when 4 divides K, else one sensor with K positions.
fn params_for(n: usize, k: usize) -> PlannerParams {
    let (sensors, rotations) = if k.is_multiple_of(4) {
        (4, k / 4)
    } else {
        (1, k)
    };
    PlannerParams {
        candidates: n as u32,
        sensors: sensors as u32,
        rotations: rotations as u32,
        ..PlannerParams::default()
    }
}

/// Runs the three scaling sweeps of `cfg`, sequentially. `progress` is told each point before
/// it is measured (parameter, value).
pub fn run_sweeps(
    cfg: &SweepConfig,
    progress: &mut dyn FnMut(SweepParameter, usize),
) -> SweepReport {
    let sorted = |v: &[usize]| {
        let mut v = v.to_vec();
        v.sort_unstable();
        v.dedup();
        v
    };
    let plan: [(SweepParameter, Vec<usize>); 3] = [
        (SweepParameter::Candidates, sorted(&cfg.candidates)),
        (SweepParameter::Rays, sorted(&cfg.rays)),
        (SweepParameter::Obstacles, sorted(&cfg.obstacles)),
    ];
    let base = sweep_world(cfg.base_obstacles, cfg);
    let mut sweeps = Vec::new();
    for (parameter, values) in plan {
        let mut points = Vec::new();
        for value in values {
            progress(parameter, value);
            let (n, k, obstacles) = match parameter {
                SweepParameter::Candidates => (value, cfg.base_rays, cfg.base_obstacles),
                SweepParameter::Rays => (cfg.base_candidates, value, cfg.base_obstacles),
                SweepParameter::Obstacles => (cfg.base_candidates, cfg.base_rays, value),
            };
            let own;
            let (world, probes) = if obstacles == cfg.base_obstacles {
                (&base.0, &base.1)
            } else {
                own = sweep_world(obstacles, cfg);
                (&own.0, &own.1)
            };
            let params = params_for(n, k);
            let [l, scan, safety, evaluation, plan_us, plan_ga] =
                measure_point(world, probes, &params, cfg);
            points.push(SweepPoint {
                value,
                candidates: n,
                rays: params.rays(),
                obstacles,
                obstacle_points: l,
                scan_us: scan,
                safety_us: safety,
                evaluation_us: evaluation,
                plan_us,
                plan_ga_us: plan_ga,
            });
        }
        sweeps.push(Sweep {
            parameter,
            symbol: parameter.symbol(),
            slopes: slopes(&points),
            tail_slopes: slopes(&points[points.len() / 2..]),
            points,
        });
    }
    SweepReport {
        config: cfg.clone(),
        sweeps,
    }
}

/// What `dpna bench` runs besides the worlds: how often, in which motion modes, and BARN's
/// time limit.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct CompareOptions {
    /// Timed repeats per world, planner and motion (the median planning time is reported).
    pub repeats: usize,
    /// The motion modes to run every world in (empty: each world file's own).
    pub motions: Vec<Motion>,
    /// A run slower than this to the goal (simulated s) fails, as in BARN (100 s).
    pub time_limit_s: Option<f64>,
    /// The planners to run (empty: DPNA and DPNA-GA).
    pub planners: Vec<PlannerKind>,
}

/// The planners asked for on every world, in every motion mode asked for, sequentially and
/// alternating, after one warm-up run each: the rows of `dpna bench` (with each world's t_opt
/// and BARN's score) and the summary per planner and motion. A classic planner, whose motion
/// is always continuous ([`sim::Run::motion`]), runs once per world. `progress` is told each
/// world (index, name) before it runs.
pub fn compare(
    worlds: &[World],
    options: &CompareOptions,
    progress: &mut dyn FnMut(usize, &str),
) -> BenchReport {
    let all = if options.planners.is_empty() {
        vec![PlannerKind::Dpna, PlannerKind::DpnaGa]
    } else {
        options.planners.clone()
    };
    let mut results = Vec::new();
    for (wi, world) in worlds.iter().enumerate() {
        progress(wi, &world.name);
        let t_opt = shortest::shortest_path(world).map(|p| shortest::optimal_time(world, &p));
        let motions = if options.motions.is_empty() {
            vec![world.controller.motion]
        } else {
            options.motions.clone()
        };
        for (mi, motion) in motions.into_iter().enumerate() {
            let mut w = world.clone();
            w.controller.motion = motion;
            let kinds: Vec<PlannerKind> = all
                .iter()
                .copied()
                .filter(|k| k.classic().is_none() || mi == 0)
                .collect();
            let mut runs: Vec<Option<sim::Run>> = vec![None; kinds.len()];
            let mut times = vec![Vec::new(); kinds.len()];
            for (i, k) in kinds.iter().enumerate() {
                runs[i] = Some(sim::simulate(&w, *k));
            }
            for _ in 0..options.repeats {
                for (i, k) in kinds.iter().enumerate() {
                    times[i].push(sim::simulate(&w, *k).planning_time_s());
                }
            }
            for i in 0..kinds.len() {
                let run = runs[i].take().expect("warm-up run");
                results.push(report::bench_row(
                    &run,
                    &mut times[i],
                    t_opt,
                    options.time_limit_s,
                ));
            }
        }
    }
    let summary = summarize(&results);
    BenchReport { results, summary }
}

/// Whether a row meets BARN's criterion: final goal distance <= [`SUCCESS_GOAL_DISTANCE`],
/// no collision (min clearance >= 0, or nothing to hit), and, under a time limit, there in
/// time.
pub fn is_success(row: &BenchRow) -> bool {
    row.status != "collided"
        && row.final_goal_distance <= SUCCESS_GOAL_DISTANCE
        && row.min_clearance.is_none_or(|c| c >= 0.0)
        && in_time(row)
}

/// Whether the row reached the goal distance within its time limit (always, without one).
fn in_time(row: &BenchRow) -> bool {
    row.time_limit_s
        .is_none_or(|limit| row.time_s.is_some_and(|t| t <= limit))
}

/// One summary per planner, in order of first appearance in `rows`.
pub fn summarize(rows: &[BenchRow]) -> Vec<PlannerSummary> {
    let mut groups: Vec<(&'static str, &'static str)> = Vec::new();
    for r in rows {
        if !groups.contains(&(r.planner, r.motion)) {
            groups.push((r.planner, r.motion));
        }
    }
    groups
        .into_iter()
        .map(|(planner, motion)| {
            let mine: Vec<&BenchRow> = rows
                .iter()
                .filter(|r| r.planner == planner && r.motion == motion)
                .collect();
            let ok: Vec<&&BenchRow> = mine.iter().filter(|r| is_success(r)).collect();
            let mean = |f: fn(&BenchRow) -> f64| {
                (!ok.is_empty()).then(|| ok.iter().map(|r| f(r)).sum::<f64>() / ok.len() as f64)
            };
            let mut failures = FailureCounts::default();
            for r in mine.iter().filter(|r| !is_success(r)) {
                match r.status {
                    "collided" => failures.collision += 1,
                    _ if r.min_clearance.is_some_and(|c| c < 0.0) => failures.collision += 1,
                    "stuck" => failures.stuck += 1,
                    "max_displacements" => failures.max_displacements += 1,
                    _ if r.final_goal_distance <= SUCCESS_GOAL_DISTANCE && !in_time(r) => {
                        failures.time_limit += 1
                    }
                    _ => failures.other += 1,
                }
            }
            let scored = mine.iter().any(|r| r.t_opt_s.is_some());
            let mut ratios: Vec<f64> = ok
                .iter()
                .filter_map(|r| Some(r.time_s? / r.t_opt_s?))
                .collect();
            PlannerSummary {
                planner,
                motion,
                mean_score: scored
                    .then(|| mine.iter().map(|r| r.score).sum::<f64>() / mine.len() as f64),
                median_time_over_t_opt: (!ratios.is_empty())
                    .then(|| crate::report::median(&mut ratios)),
                max_tracking_error: mine
                    .iter()
                    .map(|r| r.max_tracking_error)
                    .fold(0.0, f64::max),
                worlds: mine.len(),
                successes: ok.len(),
                success_rate: if mine.is_empty() {
                    0.0
                } else {
                    ok.len() as f64 / mine.len() as f64
                },
                collisions: mine
                    .iter()
                    .filter(|r| r.status == "collided" || r.min_clearance.is_some_and(|c| c < 0.0))
                    .count(),
                mean_path_length: mean(|r| r.path_length),
                mean_planning_time_ms: mean(|r| r.planning_time_ms),
                success_goal_distance: SUCCESS_GOAL_DISTANCE,
                failures,
            }
        })
        .collect()
}

/// The text table `dpna bench` prints: one row per world, planner and motion, then the
/// summary.
impl std::fmt::Display for BenchReport {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        writeln!(
            f,
            "{:<14} {:<8} {:<10} {:<18} {:>4} {:>9} {:>9} {:>10} {:>9} {:>7} {:>7} {:>6} {:>8}",
            "world",
            "planner",
            "motion",
            "status",
            "M",
            "length",
            "clear",
            "plan ms",
            "us/disp",
            "t_opt",
            "time",
            "score",
            "repeats"
        )?;
        let secs = |x: Option<f64>| x.map_or("none".into(), |v| format!("{v:.1}"));
        for row in &self.results {
            writeln!(
                f,
                "{:<14} {:<8} {:<10} {:<18} {:>4} {:>9.2} {:>9} {:>10.3} {:>9.1} {:>7} {:>7} {:>6.3} {:>8}",
                row.world,
                row.planner,
                row.motion,
                row.status,
                row.displacements,
                row.path_length,
                fmt_opt(row.min_clearance),
                row.planning_time_ms,
                row.time_per_displacement_us,
                secs(row.t_opt_s),
                secs(row.time_s),
                row.score,
                row.repeats
            )?;
        }
        writeln!(f)?;
        let limit = self
            .results
            .first()
            .and_then(|r| r.time_limit_s)
            .map_or(String::new(), |l| format!(", within {l} s"));
        writeln!(
            f,
            "summary (success: final goal distance <= {SUCCESS_GOAL_DISTANCE} and min clearance >= 0{limit}; \
             score: BARN's, t_opt / clip(time, 2 t_opt, 8 t_opt), failures 0)"
        )?;
        writeln!(
            f,
            "{:<8} {:<10} {:>6} {:>8} {:>7} {:>6} {:>10} {:>10} {:>6} {:>8} {:>6} {:>6} {:>7} {:>9}",
            "planner",
            "motion",
            "worlds",
            "success",
            "rate",
            "coll",
            "mean len",
            "mean ms",
            "stuck",
            "max_disp",
            "slow",
            "other",
            "score",
            "t/t_opt"
        )?;
        for s in &self.summary {
            writeln!(
                f,
                "{:<8} {:<10} {:>6} {:>8} {:>6.1}% {:>6} {:>10} {:>10} {:>6} {:>8} {:>6} {:>6} {:>7} {:>9}",
                s.planner,
                s.motion,
                s.worlds,
                s.successes,
                100.0 * s.success_rate,
                s.collisions,
                fmt_opt(s.mean_path_length),
                fmt_opt(s.mean_planning_time_ms),
                s.failures.stuck,
                s.failures.max_displacements,
                s.failures.time_limit,
                s.failures.collision + s.failures.other,
                fmt_opt(s.mean_score),
                s.median_time_over_t_opt
                    .map_or("none".into(), |v| format!("{v:.2}"))
            )?;
        }
        Ok(())
    }
}

/// The text tables `dpna bench --sweep` prints: per swept parameter, the time per
/// displacement at each value and the log-log slopes.
impl std::fmt::Display for SweepReport {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        writeln!(
            f,
            "time per displacement, us (median of {} repeats, mean over {} positions)",
            self.config.repeats, self.config.positions
        )?;
        for s in &self.sweeps {
            writeln!(f)?;
            writeln!(
                f,
                "{:>9} {:>6} {:>6} {:>9} {:>8} {:>10} {:>11} {:>10} {:>11} {:>8}",
                s.symbol, "N", "K", "obstacles", "L", "scan", "safety", "eval", "plan", "plan GA"
            )?;
            for p in &s.points {
                writeln!(
                    f,
                    "{:>9} {:>6} {:>6} {:>9} {:>8.1} {:>10.1} {:>11.1} {:>10.1} {:>11.1} {:>8.1}",
                    p.value,
                    p.candidates,
                    p.rays,
                    p.obstacles,
                    p.obstacle_points,
                    p.scan_us,
                    p.safety_us,
                    p.evaluation_us,
                    p.plan_us,
                    p.plan_ga_us
                )?;
            }
            let sl = s.slopes;
            writeln!(
                f,
                "log-log slope vs {}: scan {:.2}, safety {:.2}, eval {:.2}, plan {:.2}, plan GA {:.2}",
                s.symbol, sl.scan, sl.safety, sl.evaluation, sl.plan, sl.plan_ga
            )?;
            let sl = s.tail_slopes;
            writeln!(
                f,
                "  upper half of {}:      scan {:.2}, safety {:.2}, eval {:.2}, plan {:.2}, plan GA {:.2}",
                s.symbol, sl.scan, sl.safety, sl.evaluation, sl.plan, sl.plan_ga
            )?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tiny() -> SweepConfig {
        SweepConfig {
            candidates: vec![300, 30],
            rays: vec![72, 36],
            obstacles: vec![50, 5],
            base_candidates: 50,
            base_rays: 36,
            base_obstacles: 20,
            world_size: 60.0,
            positions: 2,
            repeats: 1,
            warmup: 0,
            seed: 3,
        }
    }

    #[test]
    fn small_sweeps_finish_sorted_and_finite() {
        let mut seen = 0;
        let r = run_sweeps(&tiny(), &mut |_, _| seen += 1);
        assert_eq!(seen, 6);
        assert_eq!(r.sweeps.len(), 3);
        for s in &r.sweeps {
            assert_eq!(s.points.len(), 2);
            assert!(s.points.windows(2).all(|w| w[0].value < w[1].value));
            for p in &s.points {
                for v in [
                    p.scan_us,
                    p.safety_us,
                    p.evaluation_us,
                    p.plan_us,
                    p.plan_ga_us,
                    p.obstacle_points,
                ] {
                    assert!(v.is_finite() && v >= 0.0, "{p:?}");
                }
            }
            let sl = s.tail_slopes;
            assert!(sl.plan.is_finite());
            let sl = s.slopes;
            for v in [sl.scan, sl.safety, sl.evaluation, sl.plan, sl.plan_ga] {
                assert!(v.is_finite());
            }
        }
        let k = &r.sweeps[1];
        assert_eq!(k.parameter, SweepParameter::Rays);
        assert_eq!((k.points[0].rays, k.points[1].rays), (36, 72));
        let o = &r.sweeps[2];
        assert_eq!((o.points[0].obstacles, o.points[1].obstacles), (5, 50));
        serde_json::to_string(&r).unwrap();
    }

    #[test]
    fn generated_world_has_the_count_and_free_probes() {
        let cfg = tiny();
        let (w, probes) = sweep_world(200, &cfg);
        assert_eq!(w.obstacles.len(), 200);
        assert_eq!(probes.len(), 2);
        for p in &probes {
            assert!(w.clearance_at(p.position, 0.0) > w.robot.radius);
        }
        assert_eq!(sweep_world(200, &cfg).0, w, "seeded");
    }

    #[test]
    fn slope_of_a_power_law() {
        let xs = [10.0, 100.0, 1000.0];
        let ys: Vec<f64> = xs.iter().map(|x: &f64| 3.0 * x.powf(1.5)).collect();
        assert!((log_log_slope(&xs, &ys) - 1.5).abs() < 1e-9);
        assert_eq!(log_log_slope(&[1.0], &[1.0]), 0.0);
    }

    fn row(planner: &'static str, status: &'static str, goal: f64, clear: Option<f64>) -> BenchRow {
        BenchRow {
            world: "w".into(),
            planner,
            status,
            displacements: 3,
            path_length: 10.0,
            min_clearance: clear,
            planning_time_ms: 2.0,
            repeats: 1,
            final_goal_distance: goal,
            time_per_displacement_us: 1.0,
            motion: "stop",
            t_opt_s: Some(5.0),
            time_s: (goal <= 1.0).then_some(20.0),
            time_limit_s: None,
            score: 0.0,
            max_tracking_error: 0.01,
        }
    }

    #[test]
    fn the_table_shows_the_planning_time_of_the_run_and_per_displacement() {
        let report = BenchReport {
            results: vec![BenchRow {
                time_per_displacement_us: 666.7,
                ..row("dpna", "reached", 0.5, Some(1.0))
            }],
            summary: Vec::new(),
        };
        let text = report.to_string();
        let mut lines = text.lines();
        let header: Vec<&str> = lines.next().unwrap().split_whitespace().collect();
        let cells: Vec<&str> = lines.next().unwrap().split_whitespace().collect();
        let at = |name: &str| header.iter().position(|h| *h == name).unwrap();
        // "plan ms" is two words in the header: the cells after it sit one to the left.
        assert_eq!(cells[at("plan")], "2.000", "{text}");
        assert_eq!(cells[at("us/disp") - 1], "666.7", "{text}");
    }

    #[test]
    fn compare_runs_every_motion_asked_for_and_holds_runs_to_the_time_limit() {
        let w = crate::world::parse_world(
            "name = \"open\"\nstart = { position = [0.0, 0.0], heading_deg = 0.0 }\n\
             goal = [30.0, 0.0]\n[robot]\nmax_wheel_speed = 20.0\n",
            "open.toml",
        )
        .unwrap();
        let options = CompareOptions {
            repeats: 1,
            motions: Motion::ALL.to_vec(),
            time_limit_s: None,
            planners: Vec::new(),
        };
        let r = compare(std::slice::from_ref(&w), &options, &mut |_, _| {});
        let groups: Vec<_> = r.summary.iter().map(|s| (s.planner, s.motion)).collect();
        assert_eq!(
            groups,
            [
                ("dpna", "stop"),
                ("dpna-ga", "stop"),
                ("dpna", "continuous"),
                ("dpna-ga", "continuous")
            ]
        );
        for row in &r.results {
            // t_opt: 30 units at 20 units/s.
            assert!((row.t_opt_s.unwrap() - 1.5).abs() < 1e-3, "{row:?}");
            let t = row.time_s.expect("reached");
            assert!(row.score > 0.0 && row.score <= 0.5);
            assert!((row.score - 1.5 / t.clamp(3.0, 12.0)).abs() < 1e-9);
        }
        let stop = &r.summary[0];
        let continuous = &r.summary[2];
        assert!(continuous.mean_score.unwrap() > stop.mean_score.unwrap());
        // A limit below every run's time: all fail, as too slow, and score 0.
        let strict = CompareOptions {
            time_limit_s: Some(0.5),
            ..options
        };
        let r = compare(std::slice::from_ref(&w), &strict, &mut |_, _| {});
        for s in &r.summary {
            assert_eq!((s.successes, s.failures.time_limit), (0, 1), "{s:?}");
            assert_eq!(s.mean_score, Some(0.0));
        }
    }

    #[test]
    fn every_planner_runs_once_per_motion_and_the_classics_once_and_all_reach_an_open_goal() {
        let w = crate::world::parse_world(
            "name = \"open\"\nstart = { position = [0.0, 0.0], heading_deg = 0.0 }\n\
             goal = [30.0, 10.0]\n[robot]\nmax_wheel_speed = 20.0\n",
            "open.toml",
        )
        .unwrap();
        let options = CompareOptions {
            repeats: 1,
            motions: Motion::ALL.to_vec(),
            time_limit_s: None,
            planners: PlannerKind::ALL.to_vec(),
        };
        let r = compare(std::slice::from_ref(&w), &options, &mut |_, _| {});
        let groups: Vec<_> = r.summary.iter().map(|s| (s.planner, s.motion)).collect();
        assert_eq!(
            groups,
            [
                ("dpna", "stop"),
                ("dpna-ga", "stop"),
                ("apf", "continuous"),
                ("vfh", "continuous"),
                ("dwa", "continuous"),
                ("bug2", "continuous"),
                ("dpna", "continuous"),
                ("dpna-ga", "continuous")
            ]
        );
        for row in &r.results {
            assert_eq!(row.status, "reached", "{row:?}");
            assert!(row.final_goal_distance <= 0.2, "{row:?}");
        }
    }

    #[test]
    fn summary_counts_match_the_rows() {
        let rows = vec![
            row("dpna", "reached", 0.1, Some(0.2)),
            row("dpna-ga", "reached", 0.1, Some(-0.01)),
            row("dpna", "stuck", 3.0, Some(0.1)),
            row("dpna-ga", "max_displacements", 5.0, None),
            row("dpna", "reached", 0.2, None),
            row("dpna-ga", "stuck", 0.5, Some(0.3)),
        ];
        let s = summarize(&rows);
        assert_eq!(s.len(), 2);
        let (d, g) = (&s[0], &s[1]);
        assert_eq!((d.planner, d.worlds, d.successes), ("dpna", 3, 2));
        assert_eq!((d.failures.stuck, d.collisions), (1, 0));
        assert!((d.success_rate - 2.0 / 3.0).abs() < 1e-12);
        assert_eq!(d.mean_path_length, Some(10.0));
        // A stuck run that still ended within 1 m of the goal counts as a success (BARN).
        assert_eq!((g.planner, g.worlds, g.successes), ("dpna-ga", 3, 1));
        assert_eq!(g.collisions, 1);
        assert_eq!(g.failures.collision, 1);
        assert_eq!(g.failures.max_displacements, 1);
        for x in &s {
            let f = &x.failures;
            assert_eq!(
                x.successes + f.stuck + f.max_displacements + f.collision + f.time_limit + f.other,
                x.worlds
            );
        }
        assert!(summarize(&[]).is_empty());
    }
}
