//! The JSON documents of DESIGN.md section 3 (`dpna plan --json`, `dpna bench --json`).
//! Non-finite figures are written as `null`, never as NaN or inf.

use crate::metrics;
use crate::sim::Run;
use serde::Serialize;

/// Tracking figures of `plan --json`.
#[derive(Debug, Clone, Serialize)]
pub struct TrackingReport {
    /// RMS of the position tracking error sqrt(x_e^2 + y_e^2).
    pub rms_error: f64,
    /// Its maximum.
    pub max_error: f64,
}

/// `dpna plan --json`.
#[derive(Debug, Clone, Serialize)]
pub struct PlanReport {
    /// World name.
    pub world: String,
    /// `dpna` or `dpna-ga`.
    pub planner: &'static str,
    /// `stop` or `continuous` (`[controller] motion`).
    pub motion: &'static str,
    /// `reached` | `stuck` | `max_displacements` | `collided`.
    pub status: &'static str,
    /// M, driven displacements.
    pub displacements: usize,
    /// u_R(0..M).
    pub waypoints: Vec<[f32; 2]>,
    /// Length of the tracked trajectory.
    pub path_length: f64,
    /// Minimum clearance along the tracked trajectory (null when nothing can be hit).
    pub min_clearance: Option<f64>,
    /// Planner wall-clock time, ms.
    pub planning_time_ms: f64,
    /// Tracking errors.
    pub tracking: TrackingReport,
    /// Distance from the final position to the last goal.
    pub final_goal_distance: f64,
    /// Displacements cut short by a moving obstacle (replanned from where the robot was).
    pub replans: usize,
    /// Simulated time, s.
    pub duration_s: f64,
    /// Displacements planned with d_route, after the robot was trapped
    /// ([`crate::planner::memory`]; 0 when no leg routed).
    pub routed: usize,
    /// The first contact, when the status is `collided` (absent otherwise).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub contact: Option<ContactReport>,
    /// `[t, x, y, heading_rad]`, one row every 20 ms of simulated time at most.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub trajectory: Option<Vec<[f64; 4]>>,
}

/// Where the body first overlapped something (`plan --json`'s `contact`).
#[derive(Debug, Clone, Serialize)]
pub struct ContactReport {
    /// Time of the first integration step with an overlap, s.
    pub time: f64,
    /// The robot's centre then.
    pub position: [f32; 2],
    /// `obstacle`, `moving_obstacle` or `bounds`.
    pub kind: &'static str,
    /// The obstacle's 0-based index in the world file's `obstacles` or `moving_obstacles`
    /// (absent for the bounds).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub obstacle: Option<usize>,
}

fn finite(x: f64) -> Option<f64> {
    x.is_finite().then_some(x)
}

/// Builds the `plan --json` document of `run`.
pub fn plan_report(run: &Run, with_trajectory: bool) -> PlanReport {
    let (rms, max) = metrics::tracking_error(run);
    let trajectory = with_trajectory.then(|| {
        let dt = run.world.controller.dt as f64;
        let every = ((0.02 / dt).floor() as usize).max(1);
        let last = run.trajectory.len() - 1;
        run.trajectory
            .iter()
            .enumerate()
            .filter(|(i, _)| i % every == 0 || *i == last)
            .map(|(_, s)| [s.t, s.pose.x, s.pose.y, s.pose.alpha])
            .collect()
    });
    PlanReport {
        world: run.world.name.clone(),
        planner: run.planner.name(),
        motion: run.motion().name(),
        status: run.status.name(),
        displacements: run.displacement_count(),
        waypoints: run.waypoints.iter().map(|p| [p.x, p.y]).collect(),
        path_length: metrics::path_length(run),
        min_clearance: finite(metrics::min_clearance(run)),
        planning_time_ms: run.planning_time_s() * 1e3,
        tracking: TrackingReport {
            rms_error: rms,
            max_error: max,
        },
        final_goal_distance: metrics::final_goal_distance(run),
        replans: run
            .displacements
            .iter()
            .filter(|d| d.motion_end == crate::planner::MotionEnd::Replanned)
            .count(),
        routed: run.displacements.iter().filter(|d| d.routed).count(),
        duration_s: run.duration(),
        contact: run.contact.map(|c| ContactReport {
            time: c.time,
            position: [c.position.x, c.position.y],
            kind: c.with.kind(),
            obstacle: c.with.index(),
        }),
        trajectory,
    }
}

/// One row of `dpna bench --json`.
#[derive(Debug, Clone, Serialize)]
pub struct BenchRow {
    /// World name.
    pub world: String,
    /// `dpna` or `dpna-ga`.
    pub planner: &'static str,
    /// Run status.
    pub status: &'static str,
    /// M.
    pub displacements: usize,
    /// Tracked path length.
    pub path_length: f64,
    /// Minimum clearance (null when nothing can be hit).
    pub min_clearance: Option<f64>,
    /// Median planning time over the repeats, ms.
    pub planning_time_ms: f64,
    /// How many repeats the median is over.
    pub repeats: usize,
    /// Distance from the final position to the last goal.
    pub final_goal_distance: f64,
    /// Median planning time per displacement, microseconds.
    pub time_per_displacement_us: f64,
    /// `stop` or `continuous`.
    pub motion: &'static str,
    /// t_opt: the shortest collision-free path for the robot's disc over its top speed, s
    /// ([`crate::bench::shortest`]; null when the grid finds no way).
    pub t_opt_s: Option<f64>,
    /// Simulated time until the robot first came within the success distance of the goal,
    /// s (BARN's time; null when it never did).
    pub time_s: Option<f64>,
    /// The time limit the run was held to, s (null: none).
    pub time_limit_s: Option<f64>,
    /// BARN's score: success x t_opt / clip(t, 2 t_opt, 8 t_opt) (0 for a failure or
    /// without t_opt).
    pub score: f64,
    /// Largest position tracking error sqrt(x_e^2 + y_e^2) of the run.
    pub max_tracking_error: f64,
}

/// Why runs failed BARN's criterion, by cause.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize)]
pub struct FailureCounts {
    /// Status `stuck` (no candidate had a finite F) and not within the goal distance.
    pub stuck: usize,
    /// Status `max_displacements`, not within the goal distance.
    pub max_displacements: usize,
    /// Reached, but touched an obstacle on the way (min clearance < 0).
    pub collision: usize,
    /// Reached the goal distance, but later than the time limit.
    pub time_limit: usize,
    /// Anything else (reached, yet farther than the goal distance).
    pub other: usize,
}

/// One planner's figures over every world of a `dpna bench` run.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PlannerSummary {
    /// `dpna` or `dpna-ga`.
    pub planner: &'static str,
    /// `stop` or `continuous`.
    pub motion: &'static str,
    /// Worlds run.
    pub worlds: usize,
    /// Runs meeting the criterion: final goal distance <= `success_goal_distance` and
    /// min clearance >= 0.
    pub successes: usize,
    /// successes / worlds.
    pub success_rate: f64,
    /// Runs with min clearance < 0 (should be zero).
    pub collisions: usize,
    /// Mean tracked path length over the successes (null when none).
    pub mean_path_length: Option<f64>,
    /// Mean of the median planning times over the successes, ms (null when none).
    pub mean_planning_time_ms: Option<f64>,
    /// The criterion's goal distance, world units (1 m in BARN).
    pub success_goal_distance: f64,
    /// Failures by cause.
    pub failures: FailureCounts,
    /// Mean BARN score over every world (failures score 0; null when no world has t_opt).
    pub mean_score: Option<f64>,
    /// Median of time / t_opt over the successes (null when none).
    pub median_time_over_t_opt: Option<f64>,
    /// Largest tracking error over every run.
    pub max_tracking_error: f64,
}

/// `dpna bench --json`.
#[derive(Debug, Clone, Serialize)]
pub struct BenchReport {
    /// One row per world and planner.
    pub results: Vec<BenchRow>,
    /// One summary per planner over all the rows.
    pub summary: Vec<PlannerSummary>,
}

/// Median of `v` (0 when empty).
pub fn median(v: &mut [f64]) -> f64 {
    if v.is_empty() {
        return 0.0;
    }
    v.sort_by(f64::total_cmp);
    let n = v.len();
    if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    }
}

/// A bench row from one representative run and the planning times of all repeats (s), with
/// the world's t_opt (s) and the time limit in force.
pub fn bench_row(
    run: &Run,
    times_s: &mut [f64],
    t_opt_s: Option<f64>,
    time_limit_s: Option<f64>,
) -> BenchRow {
    let med = median(times_s);
    let m = run.displacements.len().max(1);
    let time_s = metrics::time_to_goal(run, crate::bench::SUCCESS_GOAL_DISTANCE);
    let mut row = BenchRow {
        world: run.world.name.clone(),
        planner: run.planner.name(),
        status: run.status.name(),
        displacements: run.displacement_count(),
        path_length: metrics::path_length(run),
        min_clearance: finite(metrics::min_clearance(run)),
        planning_time_ms: med * 1e3,
        repeats: times_s.len(),
        final_goal_distance: metrics::final_goal_distance(run),
        time_per_displacement_us: med * 1e6 / m as f64,
        motion: run.motion().name(),
        t_opt_s,
        time_s,
        time_limit_s,
        score: 0.0,
        max_tracking_error: metrics::tracking_error(run).1,
    };
    row.score = match (t_opt_s, time_s) {
        (Some(t_opt), Some(t)) => {
            crate::bench::shortest::barn_score(crate::bench::is_success(&row), t_opt, t)
        }
        _ => 0.0,
    };
    row
}

/// `0.123`, or `none` for a figure that does not exist (no clearance in an empty world).
pub fn fmt_opt(x: Option<f64>) -> String {
    x.map_or("none".into(), |v| format!("{v:.3}"))
}

/// The text summary `dpna plan` prints.
impl std::fmt::Display for PlanReport {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        writeln!(f, "world             {}", self.world)?;
        writeln!(f, "planner           {}", self.planner)?;
        writeln!(f, "status            {}", self.status)?;
        writeln!(f, "displacements M   {}", self.displacements)?;
        writeln!(f, "path length       {:.3}", self.path_length)?;
        writeln!(f, "min clearance     {}", fmt_opt(self.min_clearance))?;
        writeln!(f, "planning time     {:.3} ms", self.planning_time_ms)?;
        writeln!(
            f,
            "tracking error    rms {:.4}, max {:.4}",
            self.tracking.rms_error, self.tracking.max_error
        )?;
        writeln!(f, "goal distance     {:.3}", self.final_goal_distance)?;
        writeln!(f, "replans           {}", self.replans)?;
        writeln!(f, "simulated time    {:.2} s", self.duration_s)?;
        if let Some(c) = &self.contact {
            let what = match c.obstacle {
                Some(i) => format!("{} #{}", c.kind.replace('_', " "), i + 1),
                None => "the bounds".into(),
            };
            writeln!(
                f,
                "contact           {what} at t = {:.2} s, ({:.3}, {:.3})",
                c.time, c.position[0], c.position[1]
            )?;
        }
        Ok(())
    }
}
