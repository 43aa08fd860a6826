//! Figures of merit of a [`Run`]: path length, clearance, tracking error.

use crate::sim::Run;
use glam::Vec2;

/// Length of the tracked trajectory. (Folds from +0.0: `Iterator::sum` of no f64 gives -0.0,
/// which would print as `-0`.)
pub fn path_length(run: &Run) -> f64 {
    run.trajectory
        .windows(2)
        .map(|w| ((w[1].pose.x - w[0].pose.x).powi(2) + (w[1].pose.y - w[0].pose.y).powi(2)).sqrt())
        .fold(0.0, |a, b| a + b)
}

/// Minimum over the tracked trajectory of (distance to the nearest obstacle surface or wall,
/// moving obstacles where they are at that time) minus the robot radius. Infinite when the
/// world has nothing to hit. Negative means a collision.
pub fn min_clearance(run: &Run) -> f64 {
    let w = &run.world;
    run.trajectory
        .iter()
        .map(|s| {
            let p = Vec2::new(s.pose.x as f32, s.pose.y as f32);
            w.clearance_at(p, s.t) as f64 - w.robot.radius as f64
        })
        .fold(f64::INFINITY, f64::min)
}

/// Position tracking error over the motion: (rms, max) of sqrt(x_e^2 + y_e^2).
pub fn tracking_error(run: &Run) -> (f64, f64) {
    let errs: Vec<f64> = run
        .trajectory
        .iter()
        .skip(1)
        .map(|s| (s.control.error.x.powi(2) + s.control.error.y.powi(2)).sqrt())
        .collect();
    if errs.is_empty() {
        return (0.0, 0.0);
    }
    let rms = (errs.iter().map(|e| e * e).sum::<f64>() / errs.len() as f64).sqrt();
    (rms, errs.iter().copied().fold(0.0, f64::max))
}

/// Distance from the robot's final position to the last goal.
pub fn final_goal_distance(run: &Run) -> f64 {
    let s = run.trajectory.last().expect("a run has its start sample");
    let g = run.world.final_goal();
    ((s.pose.x - g.x as f64).powi(2) + (s.pose.y - g.y as f64).powi(2)).sqrt()
}

/// When the robot first came within `distance` of the last goal, on the last goal's leg
/// (BARN's time: its runs end there), s; None when it never did.
pub fn time_to_goal(run: &Run, distance: f64) -> Option<f64> {
    let g = run.world.final_goal();
    let last_leg = run.world.goals.len() - 1;
    let on_last_leg = |s: &crate::sim::TrackSample| {
        run.displacements
            .get(s.displacement as usize)
            .is_none_or(|d| d.goal_index == last_leg)
    };
    run.trajectory
        .iter()
        .find(|s| {
            ((s.pose.x - g.x as f64).powi(2) + (s.pose.y - g.y as f64).powi(2)).sqrt() <= distance
                && on_last_leg(s)
        })
        .map(|s| s.t)
}
