//! The vector field histogram: J. Borenstein and Y. Koren, "The vector field histogram - fast
//! obstacle avoidance for mobile robots", IEEE Trans. Robotics and Automation 7(3), 1991; with
//! the obstacle enlargement and the candidate directions of VFH+ (I. Ulrich and J. Borenstein,
//! "VFH+: reliable obstacle avoidance for fast mobile robots", ICRA 1998).
//!
//! At each period, from the scan's points u^O around u_R:
//!
//! 1. the primary polar histogram: n = 360°/α sectors; a point at distance d and bearing β
//!    has magnitude m = a - b d with a = 1, b = 1/d_max (so m = 0 at d_max), and, enlarged by
//!    R + s_m (VFH+), covers every sector within asin((R + s_m)/d) of β; h_k is the largest m
//!    covering sector k (in [0, 1]);
//! 2. smoothing (VFH): h'_k = Σ_{|i|≤l} (l + 1 - |i|) h_{k+i} / Σ (l + 1 - |i|), and the density
//!    is max(h_k, h'_k): smoothing widens what is blocked, never opens it;
//! 3. valleys: runs of sectors with density below τ;
//! 4. the steering direction, among each valley's candidates (VFH+: its centre when it is
//!    narrower than s_max (an angle, `vfh_wide`), else the directions s_max/2 inside its borders, and the
//!    goal's direction when it lies inside), the one of least 5 Δ(c, goal) + 2 Δ(c, heading);
//! 5. the speed V = V_max (1 - h_c), h_c the density in the current heading (VFH).
//!
//! Not modelled: VFH+'s masked histogram (the turning circles) and its threshold hysteresis.

use super::{ClassicInput, Command};
use crate::world::PlannerParams;
use std::f32::consts::TAU;

/// The histogram of one period.
#[derive(Debug, Clone, PartialEq)]
pub struct VfhTrace {
    /// α, a sector's width, radians; sector k spans world angles [k α, (k + 1) α).
    pub sector: f32,
    /// h_k, the primary histogram.
    pub primary: Vec<f32>,
    /// max(h_k, h'_k), the density the valleys are read from.
    pub density: Vec<f32>,
    /// τ.
    pub threshold: f32,
    /// The valleys: (first sector, number of sectors), counter-clockwise, wrapping.
    pub valleys: Vec<(usize, usize)>,
    /// The sector of the goal's direction.
    pub goal_sector: usize,
    /// The chosen direction (world angle), None: no valley.
    pub steer: Option<f32>,
    /// V, the speed the density allows, units/s.
    pub speed: f32,
}

impl VfhTrace {
    /// The number of sectors n.
    pub fn len(&self) -> usize {
        self.density.len()
    }

    /// Whether there are no sectors (never: n >= 8).
    pub fn is_empty(&self) -> bool {
        self.density.is_empty()
    }

    /// The centre of sector k, world angle.
    pub fn centre(&self, k: usize) -> f32 {
        (k as f32 + 0.5) * self.sector
    }
}

/// The sector of world angle `a` among `n`.
fn sector_of(a: f32, n: usize) -> usize {
    ((crate::geom::wrap_2pi(a) / TAU * n as f32) as usize).min(n - 1)
}

/// Steps 1-3 and the goal's sector, for a robot at `origin` of enlargement radius `enlarge`.
pub fn histogram(
    origin: glam::Vec2,
    points: &[glam::Vec2],
    max_range: f32,
    enlarge: f32,
    params: &PlannerParams,
) -> (Vec<f32>, Vec<f32>, Vec<(usize, usize)>) {
    let n = sectors(params);
    let alpha = TAU / n as f32;
    let mut primary = vec![0.0f32; n];
    for o in points {
        let off = *o - origin;
        let d = off.length();
        if d >= max_range {
            continue;
        }
        let m = 1.0 - d / max_range;
        let beta = off.y.atan2(off.x);
        let spread = (enlarge / d.max(1e-6)).min(1.0).asin();
        // Every sector whose centre lies within the spread of beta (at least beta's own).
        let first = sector_of(beta - spread, n);
        let count = ((2.0 * spread / alpha).ceil() as usize + 1).min(n);
        for i in 0..=count {
            let k = (first + i) % n;
            let centre = (k as f32 + 0.5) * alpha;
            let gap = crate::geom::wrap_pi((centre - beta) as f64).abs() as f32;
            if gap <= spread || k == sector_of(beta, n) {
                primary[k] = primary[k].max(m);
            }
        }
    }
    let l = params.vfh_smoothing as i64;
    let weight_sum: f32 = (-l..=l).map(|i| (l + 1 - i.abs()) as f32).sum();
    let density: Vec<f32> = (0..n as i64)
        .map(|k| {
            let smoothed: f32 = (-l..=l)
                .map(|i| (l + 1 - i.abs()) as f32 * primary[(k + i).rem_euclid(n as i64) as usize])
                .sum::<f32>()
                / weight_sum;
            primary[k as usize].max(smoothed)
        })
        .collect();
    let free: Vec<bool> = density.iter().map(|h| *h < params.vfh_threshold).collect();
    (primary, density, valleys(&free))
}

/// n = 360°/α, at least 8.
pub fn sectors(params: &PlannerParams) -> usize {
    ((360.0 / params.vfh_sector).round() as usize).max(8)
}

/// The runs of free sectors: (first, length), a run across sector 0 counted once.
fn valleys(free: &[bool]) -> Vec<(usize, usize)> {
    let n = free.len();
    if free.iter().all(|f| *f) {
        return vec![(0, n)];
    }
    // Start after a blocked sector, so that no run is split at 0.
    let start = (0..n).find(|&k| !free[k]).map_or(0, |k| k + 1);
    let mut out = Vec::new();
    let mut run: Option<(usize, usize)> = None;
    for i in 0..n {
        let k = (start + i) % n;
        match (free[k], &mut run) {
            (true, Some((_, len))) => *len += 1,
            (true, None) => run = Some((k, 1)),
            (false, r) => {
                if let Some(v) = r.take() {
                    out.push(v);
                }
            }
        }
    }
    out.extend(run);
    out
}

/// Angular distance in sectors between `a` and `b` among `n`.
fn sector_gap(a: usize, b: usize, n: usize) -> usize {
    let d = a.abs_diff(b);
    d.min(n - d)
}

/// One period: steer to the best valley's direction at the speed the density allows.
pub fn step(input: &ClassicInput<'_>, params: &PlannerParams) -> (Option<Command>, VfhTrace) {
    let k = input.kinematics;
    let (primary, density, valleys) = histogram(
        input.position,
        input.points,
        input.scan.max_range,
        k.radius + k.margin,
        params,
    );
    let n = density.len();
    let goal_sector = sector_of(input.goal_bearing(), n);
    let heading_sector = sector_of(input.heading, n);
    // s_max, in sectors.
    let wide = (params.vfh_wide / (360.0 / n as f32)).round().max(1.0) as usize;
    let mut best: Option<(usize, usize)> = None;
    for &(first, len) in &valleys {
        let mut candidates = Vec::new();
        if len == n {
            candidates.push(goal_sector);
        } else if len > wide {
            candidates.push((first + wide / 2) % n);
            candidates.push((first + len - 1 - wide / 2) % n);
            if (goal_sector + n - first) % n < len {
                candidates.push(goal_sector);
            }
        } else {
            candidates.push((first + len / 2) % n);
        }
        for c in candidates {
            let cost = 5 * sector_gap(c, goal_sector, n) + 2 * sector_gap(c, heading_sector, n);
            if best.is_none_or(|(_, b)| cost < b) {
                best = Some((c, cost));
            }
        }
    }
    let sector = TAU / n as f32;
    // The goal's own direction when it is the choice (not its sector's centre).
    let steer = best.map(|(c, _)| {
        if c == goal_sector {
            input.goal_bearing()
        } else {
            (c as f32 + 0.5) * sector
        }
    });
    let speed = k.cruise * (1.0 - density[heading_sector].min(1.0));
    let trace = VfhTrace {
        sector,
        primary,
        density,
        threshold: params.vfh_threshold,
        valleys,
        goal_sector,
        steer,
        speed,
    };
    let command = steer.map(|a| input.steer(a, speed.max(0.1 * k.cruise)));
    (command, trace)
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::Vec2;

    fn params() -> PlannerParams {
        PlannerParams {
            vfh_sector: 10.0,
            vfh_smoothing: 1,
            vfh_threshold: 0.5,
            ..PlannerParams::default()
        }
    }

    #[test]
    fn the_histogram_of_a_known_scan_is_the_hand_computed_one() {
        // 36 sectors of 10 degrees; d_max = 10; one point 2 ahead (+x, bearing 0), enlarged
        // by 1: spread asin(1/2) = 30 degrees, m = 1 - 2/10 = 0.8.
        let p = params();
        let (primary, density, valleys) =
            histogram(Vec2::ZERO, &[Vec2::new(2.0, 0.0)], 10.0, 1.0, &p);
        assert_eq!(primary.len(), 36);
        // Sector centres 5, 15, 25 degrees (and 355, 345, 335) lie within 30 degrees of 0.
        let covered: Vec<usize> = (0..36).filter(|k| primary[*k] > 0.0).collect();
        assert_eq!(covered, vec![0, 1, 2, 33, 34, 35]);
        assert!(covered.iter().all(|k| (primary[*k] - 0.8).abs() < 1e-6));
        // Smoothing with l = 1 (weights 1 2 1): sector 3 gets 0.8 / 4 = 0.2, below tau.
        assert!((density[3] - 0.2).abs() < 1e-6, "{}", density[3]);
        assert!((density[0] - 0.8).abs() < 1e-6);
        // One valley: sectors 3..=32.
        assert_eq!(valleys, vec![(3, 30)]);
    }

    #[test]
    fn valleys_wrap_through_sector_zero() {
        let free = [true, true, false, false, true, true, true, false, true];
        assert_eq!(valleys(&free), vec![(4, 3), (8, 3)]);
        assert_eq!(valleys(&[true; 5]), vec![(0, 5)]);
        assert!(valleys(&[false; 5]).is_empty());
    }

    #[test]
    fn it_steers_round_an_obstacle_on_the_way_to_the_goal() {
        // A wall across +x at distance 2, the goal beyond it: the choice is a valley's
        // direction off the wall, not straight at it.
        let p = params();
        use super::super::tests::{input_at, open_scan, wall_across};
        let wall = wall_across(2.0, 1.0, 0.1);
        let scan = open_scan();
        let input = input_at(&scan, &wall, Command::default(), Vec2::new(5.0, 0.0));
        let (command, trace) = step(&input, &p);
        let steer = trace.steer.expect("a valley");
        assert!(crate::geom::wrap_pi(steer as f64).abs() > 0.5, "{steer}");
        assert!(command.is_some());
        // Nothing in the way: straight at the goal, at full speed.
        let input = ClassicInput {
            points: &[],
            ..input
        };
        let (_, trace) = step(&input, &p);
        assert_eq!(trace.steer, Some(0.0));
        assert_eq!(trace.speed, input.kinematics.cruise);
    }
}
