//! Geometry written independently of the library's planner and world code, to check its
//! results: clearance of a point to each obstacle kind, and where a moving obstacle is.

#![allow(dead_code)]

use dpna::world::{MotionMode, MovingObstacle, Shape, World};

/// Distance from (px, py) to the segment (ax, ay)-(bx, by), in f64.
pub fn seg_dist(px: f64, py: f64, ax: f64, ay: f64, bx: f64, by: f64) -> f64 {
    let (vx, vy) = (bx - ax, by - ay);
    let len2 = vx * vx + vy * vy;
    let t = if len2 == 0.0 {
        0.0
    } else {
        (((px - ax) * vx + (py - ay) * vy) / len2).clamp(0.0, 1.0)
    };
    ((ax + t * vx - px).powi(2) + (ay + t * vy - py).powi(2)).sqrt()
}

/// Winding-number inside test.
fn inside(px: f64, py: f64, v: &[(f64, f64)]) -> bool {
    let mut winding = 0i32;
    for i in 0..v.len() {
        let (a, b) = (v[i], v[(i + 1) % v.len()]);
        let cross = (b.0 - a.0) * (py - a.1) - (px - a.0) * (b.1 - a.1);
        if a.1 <= py && b.1 > py && cross > 0.0 {
            winding += 1;
        } else if a.1 > py && b.1 <= py && cross < 0.0 {
            winding -= 1;
        }
    }
    winding != 0
}

/// Signed-free distance from a point to a shape offset by (ox, oy): 0 inside.
pub fn shape_dist(shape: &Shape, ox: f64, oy: f64, px: f64, py: f64) -> f64 {
    match shape {
        Shape::Circle { center, radius } => {
            (((center.x as f64 + ox - px).powi(2) + (center.y as f64 + oy - py).powi(2)).sqrt()
                - *radius as f64)
                .max(0.0)
        }
        Shape::Rect { min, max } => {
            let v = [
                (min.x as f64 + ox, min.y as f64 + oy),
                (max.x as f64 + ox, min.y as f64 + oy),
                (max.x as f64 + ox, max.y as f64 + oy),
                (min.x as f64 + ox, max.y as f64 + oy),
            ];
            poly_dist(&v, px, py)
        }
        Shape::Polygon(pts) => {
            let v: Vec<(f64, f64)> = pts
                .iter()
                .map(|p| (p.x as f64 + ox, p.y as f64 + oy))
                .collect();
            poly_dist(&v, px, py)
        }
    }
}

fn poly_dist(v: &[(f64, f64)], px: f64, py: f64) -> f64 {
    if inside(px, py, v) {
        return 0.0;
    }
    (0..v.len())
        .map(|i| {
            let (a, b) = (v[i], v[(i + 1) % v.len()]);
            seg_dist(px, py, a.0, a.1, b.0, b.1)
        })
        .fold(f64::INFINITY, f64::min)
}

/// Offset of a moving obstacle from its t = 0 pose at time t.
pub fn moving_offset(m: &MovingObstacle, t: f64) -> (f64, f64) {
    let p: Vec<(f64, f64)> = m.path.iter().map(|q| (q.x as f64, q.y as f64)).collect();
    let lens: Vec<f64> = p
        .windows(2)
        .map(|w| ((w[1].0 - w[0].0).powi(2) + (w[1].1 - w[0].1).powi(2)).sqrt())
        .collect();
    let total: f64 = lens.iter().sum();
    if total == 0.0 {
        return (0.0, 0.0);
    }
    let d = m.speed as f64 * t;
    let s = match m.mode {
        MotionMode::Once => d.min(total),
        MotionMode::Loop => d % total,
        MotionMode::PingPong => {
            let r = d % (2.0 * total);
            if r > total { 2.0 * total - r } else { r }
        }
    };
    let mut rest = s;
    for (i, l) in lens.iter().enumerate() {
        if rest <= *l {
            let f = if *l > 0.0 { rest / l } else { 0.0 };
            let x = p[i].0 + (p[i + 1].0 - p[i].0) * f;
            let y = p[i].1 + (p[i + 1].1 - p[i].1) * f;
            return (x - p[0].0, y - p[0].1);
        }
        rest -= l;
    }
    (p[p.len() - 1].0 - p[0].0, p[p.len() - 1].1 - p[0].1)
}

/// Clearance of the robot (centre (x, y) at time t): distance to the nearest surface minus R.
pub fn clearance(world: &World, x: f64, y: f64, t: f64) -> f64 {
    let mut d = f64::INFINITY;
    if let Some(b) = world.bounds {
        d = d
            .min(x - b.min.x as f64)
            .min(b.max.x as f64 - x)
            .min(y - b.min.y as f64)
            .min(b.max.y as f64 - y);
    }
    for s in &world.obstacles {
        d = d.min(shape_dist(s, 0.0, 0.0, x, y));
    }
    for m in &world.moving_obstacles {
        let (ox, oy) = moving_offset(m, t);
        d = d.min(shape_dist(&m.shape, ox, oy, x, y));
    }
    d - world.robot.radius as f64
}

/// Minimum clearance over a run's whole tracked trajectory.
pub fn run_min_clearance(run: &dpna::sim::Run) -> f64 {
    run.trajectory
        .iter()
        .map(|s| clearance(&run.world, s.pose.x, s.pose.y, s.t))
        .fold(f64::INFINITY, f64::min)
}

/// The proptest configuration of the simulation properties: `cases` cases from a fixed seed,
/// so CI is reproducible (a run that passes passes again), after the cases of the checked-in
/// regressions file. `DPNA_PROPTEST_SEED=<n>` runs seed n, `DPNA_PROPTEST_SEED=random` a
/// fresh one (to explore; a failure prints its case, which goes into a named test or the
/// regressions file by hand). Exploring neither reads nor writes that file: a failure it
/// wrote would be replayed first by every later seed, and every seed would fail on it.
pub fn proptest_config(cases: u32) -> proptest::test_runner::Config {
    let asked = std::env::var("DPNA_PROPTEST_SEED");
    let seed = match asked.as_deref() {
        Err(_) => 0,
        Ok("random") => {
            use std::hash::{BuildHasher, RandomState};
            RandomState::new().hash_one(std::process::id())
        }
        Ok(v) => v
            .parse()
            .expect("DPNA_PROPTEST_SEED must be unset, \"random\" or an integer"),
    };
    eprintln!("DPNA_PROPTEST_SEED={seed}");
    let mut config = proptest::test_runner::Config {
        cases,
        rng_seed: proptest::test_runner::RngSeed::Fixed(seed),
        ..proptest::test_runner::Config::default()
    };
    if asked.is_ok() {
        config.failure_persistence = None;
    }
    config
}
