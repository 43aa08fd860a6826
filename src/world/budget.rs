//! What one run may cost, known before it starts: every limit that keeps an accepted world
//! within bounded time and memory, and the worst case each world's parameters imply.
//!
//! Validation (`world/validate.rs`) refuses a world whose worst case exceeds a limit, naming
//! the limit and the value; the simulation ([`crate::sim`]) caps each displacement's control
//! steps with the same [`RunBudget::steps_per_displacement`], so the bound holds even where the
//! estimate is loose. README's "Limits" section lists these figures.

use super::World;

/// Largest world file read, bytes (the shipped worlds are under 16 KiB).
pub const MAX_FILE_BYTES: u64 = 8 << 20;
/// Largest number of obstacles, static and moving together.
pub const MAX_OBSTACLES: usize = 100_000;
/// Largest number of moving obstacles (each is checked at every control step).
pub const MAX_MOVING_OBSTACLES: usize = 1_000;
/// Largest number of vertices of one polygon.
pub const MAX_POLYGON_VERTICES: usize = 100_000;
/// Largest number of points in all polygons and moving-obstacle paths together.
pub const MAX_TOTAL_VERTICES: usize = 1_000_000;
/// Largest |coordinate| (f32 keeps about 1e-3 resolution there).
pub const MAX_COORD: f64 = 1.0e6;
/// Largest K = n q.
pub const MAX_RAYS: usize = 36_000;
/// Largest N.
pub const MAX_CANDIDATES: u32 = 100_000;
/// Largest `max_displacements`.
pub const MAX_DISPLACEMENTS: u32 = 100_000;
/// Largest `escape_growth` (r_d and N grow by 1.5x at most this many times).
pub const MAX_ESCAPE_GROWTH: u32 = 10;
/// Largest number of points evaluated in one round of one displacement: N grown by the
/// escape rule (N 1.5^escape_growth) for DPNA, J (H + 1) for DPNA-GA.
pub const MAX_EVALUATIONS: u64 = 500_000;
/// Largest number of control steps one displacement may take (the turn, the segment and the
/// settling time, at dt each).
pub const MAX_STEPS_PER_DISPLACEMENT: u64 = 200_000;
/// Largest memory one run's trace may take, bytes: its trajectory samples and displacement
/// records. (The trajectory's vector may hold up to twice its length while it grows, so a
/// process stays within about twice this.)
pub const MAX_TRACE_BYTES: u64 = 512 << 20;

/// Bytes of one trajectory sample (`sim::TrackSample`; a test in `sim` keeps it true).
pub const SAMPLE_BYTES: u64 = 136;
/// Bytes of one evaluated candidate (`planner::Candidate`; `tests/limits.rs` keeps it true).
pub const CANDIDATE_BYTES: u64 = 52;
/// Most points of the route through the map a displacement record keeps
/// (`planner::memory::Route::path_from` thins longer ones).
pub const MAX_ROUTE_POINTS: usize = 64;
/// Bytes of one sensed moving obstacle in a record (`planner::SensedMover`, without a
/// polygon's points; `tests/limits.rs` keeps it true).
pub const MOVER_BYTES: u64 = 56;
/// Bytes a displacement record keeps per scan ray: s_k, at most one obstacle point u^O and
/// one safety-table bin (the table has max(K, 360) bins).
pub const RAY_BYTES: u64 = 4 + 8 + 4;
/// Bytes of one DWA rollout in a classic period's record (`planner::classic::dwa::Rollout`;
/// `tests/limits.rs` keeps it true).
pub const ROLLOUT_BYTES: u64 = 16;
/// Bytes a classic period's record keeps per VFH sector: the primary histogram and the density
/// (4 each), and at most one valley (16).
pub const SECTOR_BYTES: u64 = 24;
/// Bytes of a displacement record without its vectors.
pub const DISPLACEMENT_BASE_BYTES: u64 = 512;

/// The worst case of one world's run, from its parameters alone.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RunBudget {
    /// Most control steps one displacement can take (drive, settle, or hold).
    pub steps_per_displacement: u64,
    /// Most points evaluated in one round of a displacement (see [`MAX_EVALUATIONS`]).
    pub evaluations: u64,
    /// Most trajectory samples of a whole run: the start, then every displacement's steps.
    pub samples: u64,
    /// Most bytes of the trace: samples and displacement records.
    pub trace_bytes: u64,
}

/// The longest straight segment a displacement can drive: r_d grown by the escape rule, at
/// most r_pv (the goal pick and every candidate lie within that disk).
pub fn max_segment(world: &World) -> f64 {
    let p = &world.planner;
    let grown = p.search_radius as f64 * 1.5f64.powi(p.escape_growth as i32);
    grown.min(p.virtual_radius() as f64)
}

/// The share of the wheel speed limit V_max that a reference runs the wheels at, at most:
/// what is left of V_max is the controller's room to correct.
pub const WHEEL_SHARE: f64 = 0.8;

/// The fastest cruise a reference may have: [`WHEEL_SHARE`] of the wheel speed limit, the
/// cruise of continuous motion and of an evasion.
pub fn top_cruise(world: &World) -> f64 {
    WHEEL_SHARE * world.robot.max_wheel_speed as f64
}

/// Cruise speed of the reference: v_r, at most [`top_cruise`].
pub fn cruise_speed(world: &World) -> f64 {
    (world.controller.reference_speed as f64).min(top_cruise(world))
}

/// Turn rate of the reference on the spot: the wheels at [`WHEEL_SHARE`] of their limit in
/// opposite senses, w = 2 V / L.
pub fn turn_rate(world: &World) -> f64 {
    2.0 * top_cruise(world) / world.robot.wheel_base as f64
}

/// Longest time the reference of one displacement can take, s: a half turn (smoothstep, peak
/// rate 1.5 turn / T), then the longest segment with its ramps (acceleration 2 v).
///
/// In continuous motion ([`crate::control::blend`]) a displacement's path is at most 2.5
/// segments long (half the arc before it, the segment, half the arc after it, each arc no
/// longer than twice its tangent length), driven at no less than a quarter of the cruise c
/// (the clearance cap), or, on a tight arc, in less time than 1.4 L / c for a wheel base L,
/// or braking for the next stop in less than sqrt(r_d / a); with ramps of 2 c / a.
pub fn max_reference_duration(world: &World) -> f64 {
    let v = cruise_speed(world);
    let turn = 1.5 * std::f64::consts::PI / turn_rate(world);
    let stop = turn + max_segment(world) / v + 0.5;
    match world.controller.motion {
        super::Motion::Stop => stop,
        super::Motion::Continuous => {
            let c = top_cruise(world);
            let a = 2.0 * c;
            let segment = max_segment(world);
            let through = turn
                + 2.5 * segment / (0.25 * c)
                + 2.0 * 1.4 * world.robot.wheel_base as f64 / c
                + (segment / a).sqrt()
                + 2.0 * c / a;
            stop.max(through)
        }
    }
}

/// Settling time after the reference ends before a displacement times out, s.
pub fn settle_time(reference_duration: f64) -> f64 {
    (0.5 * reference_duration).max(2.0)
}

impl RunBudget {
    /// The worst case of `world`'s run.
    pub fn of(world: &World) -> Self {
        let p = &world.planner;
        let dt = world.controller.dt as f64;
        let duration = max_reference_duration(world);
        // Driving: until the reference and its settling time are over (one step past each).
        let drive = ((duration + settle_time(duration)) / dt).ceil() + 2.0;
        let steps_per_displacement = if drive.is_finite() && drive < u64::MAX as f64 {
            drive as u64
        } else {
            u64::MAX
        };
        let grown_n = (p.candidates as f64 * 1.5f64.powi(p.escape_growth as i32)).ceil() as u64 + 1;
        let ga = p.ga_population as u64 * (p.ga_generations as u64 + 1);
        let evaluations = grown_n.max(ga);
        let m = p.max_displacements as u64;
        let samples = steps_per_displacement.saturating_mul(m).saturating_add(1);
        let rays = p.rays() as u64;
        let record = DISPLACEMENT_BASE_BYTES
            + evaluations * CANDIDATE_BYTES
            // The route through the map, while a leg routes.
            + MAX_ROUTE_POINTS as u64 * 8
            // The GA's trace: one index per individual, one best F per generation.
            + ga * 4
            + (p.ga_generations as u64 + 1) * 4
            + rays.max(360) * RAY_BYTES
            // A classic planner's period: DWA's rollouts, VFH's sectors (whichever runs).
            + (p.dwa_v_samples as u64 * p.dwa_w_samples as u64 * ROLLOUT_BYTES)
                .max(360 * SECTOR_BYTES)
            // Every moving obstacle may be sensed, with its outline.
            + world
                .moving_obstacles
                .iter()
                .map(|o| {
                    let points = match &o.shape {
                        super::Shape::Polygon(v) => v.len() as u64,
                        _ => 0,
                    };
                    MOVER_BYTES + points * 8
                })
                .sum::<u64>();
        // Each record also keeps the earlier positions of its leg: at most m of them.
        let records = record
            .saturating_mul(m)
            .saturating_add(m.saturating_mul(m) / 2 * 8);
        let trace_bytes = samples.saturating_mul(SAMPLE_BYTES).saturating_add(records);
        Self {
            steps_per_displacement,
            evaluations,
            samples,
            trace_bytes,
        }
    }
}

/// A world whose worst case exceeds a limit: the key that sets it, and why.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{message}")]
pub struct BudgetError {
    /// The world file's table of that key: `planner` or `controller`.
    pub table: &'static str,
    /// The key to change.
    pub key: &'static str,
    /// What exceeds which limit, with the values, and what to change.
    pub message: String,
}

/// Checks `world`'s worst case against every limit above; returns it when it fits.
/// Validation runs it on every world file; the app on every parameter edit.
pub fn check(world: &World) -> Result<RunBudget, BudgetError> {
    let b = RunBudget::of(world);
    if b.steps_per_displacement > MAX_STEPS_PER_DISPLACEMENT {
        let steps = if b.steps_per_displacement == u64::MAX {
            "infinitely many".to_owned()
        } else {
            b.steps_per_displacement.to_string()
        };
        return Err(BudgetError {
            table: "controller",
            key: "dt",
            message: format!(
                "one displacement may take up to {steps} control steps (at most {MAX_STEPS_PER_DISPLACEMENT}): its reference lasts up to {} s (a half turn at {} rad/s, then {} units at {} units/s) plus settling, at dt = {:?} s; raise dt or the speeds (reference_speed, max_wheel_speed), or lower wheel_base or search_radius",
                figure(max_reference_duration(world)),
                figure(turn_rate(world)),
                figure(max_segment(world)),
                figure(cruise_speed(world)),
                world.controller.dt,
            ),
        });
    }
    let p = &world.planner;
    if b.evaluations > MAX_EVALUATIONS {
        let ga = p.ga_population as u64 * (p.ga_generations as u64 + 1);
        return Err(if ga > MAX_EVALUATIONS {
            BudgetError {
                table: "planner",
                key: "ga_generations",
                message: format!(
                    "planner ga_population J = {} and ga_generations H = {} evaluate J (H + 1) = {ga} points per displacement (at most {MAX_EVALUATIONS})",
                    p.ga_population, p.ga_generations
                ),
            }
        } else {
            BudgetError {
                table: "planner",
                key: "candidates",
                message: format!(
                    "planner candidates N = {}, grown by the escape rule (1.5x up to escape_growth = {} times), evaluates up to {} points per displacement (at most {MAX_EVALUATIONS}); lower candidates or escape_growth",
                    p.candidates, p.escape_growth, b.evaluations
                ),
            }
        });
    }
    if b.trace_bytes > MAX_TRACE_BYTES {
        // The largest max_displacements that fits, for the message.
        let mut fits = world.clone();
        let (mut lo, mut hi) = (0u32, p.max_displacements);
        while lo < hi {
            let mid = lo + (hi - lo).div_ceil(2);
            fits.planner.max_displacements = mid;
            if RunBudget::of(&fits).trace_bytes <= MAX_TRACE_BYTES {
                lo = mid;
            } else {
                hi = mid - 1;
            }
        }
        return Err(BudgetError {
            table: "planner",
            key: "max_displacements",
            message: format!(
                "planner max_displacements = {}: a run may keep {} trajectory samples ({} control steps per displacement) and its displacement records, {} in all (at most {}); lower max_displacements to at most {lo}, or raise dt",
                p.max_displacements,
                b.samples,
                b.steps_per_displacement,
                human_bytes(b.trace_bytes),
                human_bytes(MAX_TRACE_BYTES),
            ),
        });
    }
    Ok(b)
}

/// A number with 4 significant digits, in exponent form only when it is very large or small.
fn figure(x: f64) -> String {
    if x != 0.0 && !(1e-3..1e6).contains(&x.abs()) {
        format!("{x:.3e}")
    } else {
        format!("{}", (x * 1e4).round() / 1e4)
    }
}

/// Bytes as a short human figure ("1.5 GiB", "300 MiB", "12 KiB").
pub fn human_bytes(bytes: u64) -> String {
    const KIB: f64 = 1024.0;
    let b = bytes as f64;
    if b >= KIB * KIB * KIB {
        format!("{:.1} GiB", b / (KIB * KIB * KIB))
    } else if b >= KIB * KIB {
        format!("{:.0} MiB", b / (KIB * KIB))
    } else {
        format!("{:.0} KiB", b / KIB)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn s1() -> World {
        crate::world::parse_world(include_str!("../../worlds/s1.toml"), "s1.toml").unwrap()
    }

    #[test]
    fn the_default_world_is_far_inside_the_budget() {
        let w = s1();
        let b = RunBudget::of(&w);
        // S1: a half turn 0.78 s, at most 9 cm at 5 cm/s plus ramps: 3.1 s, settling 2 s.
        assert_eq!(b.steps_per_displacement, 511);
        assert!(b.trace_bytes < MAX_TRACE_BYTES / 10, "{}", b.trace_bytes);
    }

    #[test]
    fn a_tiny_step_or_speed_makes_displacements_long() {
        let mut w = s1();
        w.controller.dt = 1e-30;
        assert_eq!(RunBudget::of(&w).steps_per_displacement, u64::MAX);
        let mut w = s1();
        w.controller.reference_speed = 1e-6;
        assert!(RunBudget::of(&w).steps_per_displacement > MAX_STEPS_PER_DISPLACEMENT);
        let mut w = s1();
        w.robot.wheel_base = 1e30;
        assert!(RunBudget::of(&w).steps_per_displacement > MAX_STEPS_PER_DISPLACEMENT);
    }

    #[test]
    fn figures_read_well() {
        assert_eq!(figure(3.08051), "3.0805");
        assert_eq!(figure(1.4726e29), "1.473e29");
        assert_eq!(figure(2.5e-7), "2.500e-7");
        assert_eq!(figure(0.0), "0");
    }

    #[test]
    fn human_bytes_reads_well() {
        assert_eq!(human_bytes(3 << 29), "1.5 GiB");
        assert_eq!(human_bytes(300 << 20), "300 MiB");
        assert_eq!(human_bytes(12 << 10), "12 KiB");
    }
}
