//! The 360 degree distance scan (paper eq. 3-4): K = n*q rays cast with parry2d against the
//! static obstacles (through a BVH), the moving obstacles where they are at the scan time, and
//! the world's bounds.

use crate::world::{Bounds, Shape, World};
use glam::Vec2;
use parry2d::bounding_volume::Aabb;
use parry2d::math::Pose;
use parry2d::partitioning::{Bvh, BvhBuildStrategy};
use parry2d::query::Ray;
use parry2d::shape::{Ball, ConvexPolygon, Cuboid, Polyline, SharedShape};

/// One obstacle as parry sees it: a shape in local coordinates and its pose.
#[derive(Clone)]
struct Collider {
    shape: SharedShape,
    pose: Pose,
}

fn is_convex(v: &[Vec2]) -> bool {
    let n = v.len();
    let mut sign = 0.0f32;
    for i in 0..n {
        let c = (v[(i + 1) % n] - v[i]).perp_dot(v[(i + 2) % n] - v[(i + 1) % n]);
        if c != 0.0 {
            if sign != 0.0 && c.signum() != sign {
                return false;
            }
            sign = c.signum();
        }
    }
    true
}

fn collider(shape: &Shape) -> Collider {
    match shape {
        Shape::Circle { center, radius } => Collider {
            shape: SharedShape::new(Ball::new(*radius)),
            pose: Pose::from_translation(*center),
        },
        Shape::Rect { min, max } => Collider {
            shape: SharedShape::new(Cuboid::new((*max - *min) * 0.5)),
            pose: Pose::from_translation((*min + *max) * 0.5),
        },
        Shape::Polygon(v) => {
            let convex = if is_convex(v) {
                ConvexPolygon::from_convex_hull(v)
            } else {
                None
            };
            match convex {
                Some(p) => Collider {
                    shape: SharedShape::new(p),
                    pose: Pose::identity(),
                },
                None => {
                    let n = v.len() as u32;
                    let indices = (0..n).map(|i| [i, (i + 1) % n]).collect();
                    Collider {
                        shape: SharedShape::new(Polyline::new(v.clone(), Some(indices))),
                        pose: Pose::identity(),
                    }
                }
            }
        }
    }
}

/// A 360 degree scan taken at `origin`: ray k points at `theta0 + k*gamma`.
#[derive(Debug, Clone, PartialEq)]
pub struct Scan {
    /// u_R at scan time.
    pub origin: Vec2,
    /// World angle of ray 0 (the robot heading), radians.
    pub theta0: f32,
    /// gamma = 2*pi/K, radians.
    pub gamma: f32,
    /// d_max.
    pub max_range: f32,
    /// s_k = min(d_k, d_max) for k = 0..K (eq. 3).
    pub ranges: Vec<f32>,
}

#[cfg(test)]
impl Scan {
    /// A test scan taken at the origin, ray 0 along +x, d_max = 10, with the given s_k.
    pub(crate) fn around_origin(ranges: Vec<f32>) -> Self {
        Self {
            origin: Vec2::ZERO,
            theta0: 0.0,
            gamma: std::f32::consts::TAU / ranges.len() as f32,
            max_range: 10.0,
            ranges,
        }
    }
}

impl Scan {
    /// K, the number of rays.
    pub fn len(&self) -> usize {
        self.ranges.len()
    }

    /// Whether the scan has no rays (never for a validated world).
    pub fn is_empty(&self) -> bool {
        self.ranges.is_empty()
    }

    /// Unit direction of ray k.
    pub fn direction(&self, k: usize) -> Vec2 {
        let a = self.theta0 + k as f32 * self.gamma;
        Vec2::new(a.cos(), a.sin())
    }

    /// u_k^DP, the delimiting polygon's vertex k (eq. 4).
    pub fn dp_point(&self, k: usize) -> Vec2 {
        self.origin + self.direction(k) * self.ranges[k]
    }

    /// Unit directions of all K rays, in order (one sin/cos, then exact rotations in f64).
    pub fn directions(&self) -> Vec<Vec2> {
        unit_circle(self.theta0 as f64, self.gamma as f64, self.len())
    }

    /// All DP vertices in ray order.
    pub fn dp_points(&self) -> Vec<Vec2> {
        self.directions()
            .iter()
            .zip(&self.ranges)
            .map(|(d, s)| self.origin + *d * *s)
            .collect()
    }

    /// Whether ray k hit something before d_max.
    pub fn is_hit(&self, k: usize) -> bool {
        self.ranges[k] < self.max_range
    }

    /// Whether `p` lies strictly inside the delimiting polygon. The DP is star-shaped around
    /// the origin, so only the edge between the two rays around p's angle is tested: O(1).
    pub fn contains(&self, p: Vec2) -> bool {
        let d = p - self.origin;
        let offsets: Vec<Vec2> = (0..self.len())
            .map(|k| self.dp_point(k) - self.origin)
            .collect();
        dp_contains(&offsets, self.theta0, d, d.y.atan2(d.x))
    }

    /// u^O(m) (eq. 5-6): the DP points within `r_pv` of u_R, in ray order.
    pub fn obstacle_points(&self, r_pv: f32) -> Vec<Vec2> {
        self.dp_points()
            .into_iter()
            .zip(&self.ranges)
            .filter(|(_, s)| **s <= r_pv)
            .map(|(p, _)| p)
            .collect()
    }

    /// The surfaces this scan hit (DP vertices of rays with a hit) within `r` of `q`, in ray
    /// order.
    pub fn hits_within(&self, q: Vec2, r: f32) -> Vec<Vec2> {
        (0..self.len())
            .filter(|&k| self.is_hit(k))
            .map(|k| self.dp_point(k))
            .filter(|p| p.distance(q) <= r)
            .collect()
    }

    /// This scan's delimiting polygon as seen from `q`, a point inside it (continuous motion
    /// plans displacement m+1 from u_lo(m) with the scan taken on the way there): K rays from
    /// `q`, ray 0 at world angle `theta0`, each ending where it leaves the DP, at most
    /// d_max' = d_max - |q - origin|. Nothing beyond what this scan saw is assumed free: a
    /// ray ends on an obstacle surface, or on the edge of a shadow behind one (B's body check
    /// keeps the body inside the DP, as for any scan; the obstacle points of a plan from `q`
    /// are this scan's hits, [`crate::planner::PlanInput::obstacle_points`]); one that leaves
    /// through the far arc (at least d_max' away) is a ray with no hit.
    pub fn seen_from(&self, q: Vec2, theta0: f32) -> Scan {
        let k = self.len();
        let reach = (self.max_range - (q - self.origin).length()).max(0.0);
        let mut ranges = vec![reach; k];
        let gamma = self.gamma;
        // The far arc is a polygon of chords: its edges come up to this much nearer than
        // d_max. A ray that leaves within it of `reach` leaves through the arc: no hit.
        let arc = (reach - self.max_range * (1.0 - (0.5 * gamma).cos())).max(0.0);
        let points = self.dp_points();
        for i in 0..k {
            let (a, b) = (points[i] - q, points[(i + 1) % k] - q);
            // The rays from q whose direction lies between a and b (the shorter way).
            let (phi_a, phi_b) = (a.y.atan2(a.x), b.y.atan2(b.x));
            let sweep = crate::geom::wrap_pi((phi_b - phi_a) as f64) as f32;
            let start = if sweep >= 0.0 { phi_a } else { phi_b };
            let rel = crate::geom::wrap_2pi(start - theta0);
            let first = (rel / gamma).ceil() as usize;
            let last = ((rel + sweep.abs()) / gamma).floor() as usize;
            let edge = b - a;
            for j in first..=last.max(first) {
                let ray = j % k;
                let angle = theta0 + ray as f32 * gamma;
                let dir = Vec2::new(angle.cos(), angle.sin());
                // q + t dir = a + u edge: t = (a x edge) / (dir x edge), u = (a x dir) / (dir x edge).
                let den = dir.perp_dot(edge);
                if den.abs() < 1e-12 {
                    continue;
                }
                let t = a.perp_dot(edge) / den;
                let u = a.perp_dot(dir) / den;
                if t >= 0.0 && t < arc && (-1e-4..=1.0 + 1e-4).contains(&u) && t < ranges[ray] {
                    ranges[ray] = t;
                }
            }
        }
        Scan {
            origin: q,
            theta0,
            gamma,
            max_range: reach,
            ranges,
        }
    }
}

/// The distance from `p` to the closed polygon `points` (its nearest edge).
pub fn boundary_distance(points: &[Vec2], p: Vec2) -> f32 {
    let k = points.len();
    (0..k)
        .map(|i| crate::geom::point_segment_distance(p, points[i], points[(i + 1) % k]))
        .fold(f32::INFINITY, f32::min)
}

/// Everything the distance sensors can see, prepared once per world.
pub struct SensorWorld {
    colliders: Vec<Collider>,
    bvh: Bvh,
    bounds: Option<Bounds>,
    moving: Vec<crate::world::MovingObstacle>,
    noise: crate::world::SensingParams,
}

impl SensorWorld {
    /// Builds the colliders and the BVH of the world's static obstacles.
    pub fn new(world: &World) -> Self {
        let colliders: Vec<Collider> = world.obstacles.iter().map(collider).collect();
        let aabbs: Vec<Aabb> = world
            .obstacles
            .iter()
            .map(|s| {
                let (lo, hi) = s.aabb();
                Aabb::new(lo, hi)
            })
            .collect();
        let bvh = Bvh::from_leaves(BvhBuildStrategy::Binned, &aabbs);
        Self {
            colliders,
            bvh,
            bounds: world.bounds,
            moving: world.moving_obstacles.clone(),
            noise: world.sensing,
        }
    }

    /// Distance along one ray to the first surface, at most `max_range`.
    fn cast(&self, ray: &Ray, max_range: f32, moving: &[Collider]) -> f32 {
        let mut best = max_range;
        if !self.colliders.is_empty()
            && let Some((_, toi)) = self.bvh.cast_ray(ray, best, |leaf, so_far| {
                let c = &self.colliders[leaf as usize];
                c.shape.cast_ray(&c.pose, ray, so_far, true)
            })
        {
            best = best.min(toi);
        }
        for c in moving {
            if let Some(toi) = c.shape.cast_ray(&c.pose, ray, best, true) {
                best = best.min(toi);
            }
        }
        if let Some(b) = self.bounds {
            best = best.min(ray_exit_box(ray.origin, ray.dir, b));
        }
        best.max(0.0)
    }

    /// The scan of eq. 3-4 from `origin`, ray 0 along `heading`, at time `t` (moving
    /// obstacles where they are then), read through the world's sensor noise (`[sensing]`):
    /// a ray that hits something at d reads min(d + e, d_max), at least 0, e normal with the
    /// standard deviation `range_noise`, or, with probability `dropout`, d_max (a missed echo);
    /// a ray that hits nothing reads d_max. The noise is drawn from the seed, the time and the
    /// origin, so the same seed gives the same run, whatever else scans.
    pub fn scan(&self, origin: Vec2, heading: f32, t: f64, rays: usize, max_range: f32) -> Scan {
        let moving: Vec<Collider> = self
            .moving
            .iter()
            .map(|m| collider(&m.shape_at(t)))
            .collect();
        let gamma = std::f32::consts::TAU / rays as f32;
        let theta0 = crate::geom::wrap_2pi(heading);
        let mut ranges: Vec<f32> = unit_circle(theta0 as f64, gamma as f64, rays)
            .into_iter()
            .map(|dir| self.cast(&Ray::new(origin, dir), max_range, &moving))
            .collect();
        let n = &self.noise;
        if !n.is_exact() {
            let stream = t.to_bits()
                ^ (u64::from(origin.x.to_bits()) << 32 | u64::from(origin.y.to_bits()))
                    .rotate_left(17);
            let mut rng = crate::rng::Rng::new(n.seed, stream);
            for s in &mut ranges {
                // Both draws for every ray, so that one ray's outcome does not shift the rest.
                let (dropped, e) = (rng.next_f32() < n.dropout, rng.normal() * n.range_noise);
                if *s < max_range {
                    *s = if dropped {
                        max_range
                    } else {
                        (*s + e).clamp(0.0, max_range)
                    };
                }
            }
        }
        Scan {
            origin,
            theta0,
            gamma,
            max_range,
            ranges,
        }
    }

    /// The moving obstacles the robot senses from `origin` at time `t`: those within
    /// `max_range` of it, each where it is and with its velocity, measured as two readings
    /// `dt` apart (so a mover that just turned is seen going its new way only a step later).
    pub fn movers(
        &self,
        origin: Vec2,
        t: f64,
        dt: f64,
        max_range: f32,
    ) -> Vec<crate::planner::SensedMover> {
        self.moving
            .iter()
            .enumerate()
            .filter_map(|(index, m)| {
                let shape = m.shape_at(t);
                (shape.distance_to_point(origin) <= max_range).then(|| {
                    let before = m.position_at((t - dt).max(0.0));
                    let elapsed = (t - (t - dt).max(0.0)).max(1e-9);
                    let velocity = (m.position_at(t) - before) / elapsed as f32;
                    crate::planner::SensedMover {
                        index,
                        shape,
                        velocity,
                    }
                })
            })
            .collect()
    }
}

/// The DP's vertices relative to u_R, `s_k (cos, sin)(theta0 + k gamma)` with gamma = 2 pi / K,
/// in ray order: what [`dp_contains`] tests against.
pub fn dp_offsets(ranges: &[f32], theta0: f32) -> Vec<Vec2> {
    let gamma = std::f32::consts::TAU / ranges.len().max(1) as f32;
    unit_circle(theta0 as f64, gamma as f64, ranges.len())
        .into_iter()
        .zip(ranges)
        .map(|(u, s)| u * *s)
        .collect()
}

/// Whether the point `u_R + d` (world angle `phi` = atan2 of `d`, passed in because callers
/// usually know it) lies strictly inside the delimiting polygon whose vertices relative to u_R
/// are `offsets` ([`dp_offsets`]), eq. 13's "inside DP". The DP is star-shaped around u_R, so
/// only the edge between the two rays around `phi` is tested: `d` must lie on u_R's side of
/// it, O(1). No rays: outside.
///
/// The one inside test: the planner's [`crate::planner::Evaluator`], [`Scan::contains`] and
/// the field's CPU mirror call it, and `shaders/field.wgsl` writes the same formula.
pub fn dp_contains(offsets: &[Vec2], theta0: f32, d: Vec2, phi: f32) -> bool {
    let k = offsets.len();
    if k == 0 {
        return false;
    }
    if d.length_squared() == 0.0 {
        return true;
    }
    let gamma = std::f32::consts::TAU / k as f32;
    let rel = crate::geom::wrap_2pi(phi - theta0);
    let k0 = ((rel / gamma) as usize).min(k - 1);
    let a = offsets[k0];
    let b = offsets[(k0 + 1) % k];
    let edge = b - a;
    edge.perp_dot(d - a) * edge.perp_dot(-a) > 0.0
}

/// `n` unit vectors at angles `start + i*step`, by repeated rotation in f64 (about 1e-13
/// drift over 10^4 steps, far below f32 resolution): no trigonometry per element.
pub fn unit_circle(start: f64, step: f64, n: usize) -> Vec<Vec2> {
    let (s, c) = step.sin_cos();
    let (mut y, mut x) = start.sin_cos();
    (0..n)
        .map(|_| {
            let v = Vec2::new(x as f32, y as f32);
            (x, y) = (x * c - y * s, x * s + y * c);
            v
        })
        .collect()
}

/// Distance along a ray (unit `dir`) from `origin` inside the box to the box's boundary.
fn ray_exit_box(origin: Vec2, dir: Vec2, b: Bounds) -> f32 {
    let mut t = f32::INFINITY;
    for axis in 0..2 {
        let (o, d, lo, hi) = (origin[axis], dir[axis], b.min[axis], b.max[axis]);
        if d > 0.0 {
            t = t.min((hi - o) / d);
        } else if d < 0.0 {
            t = t.min((lo - o) / d);
        }
    }
    t.max(0.0)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::world::parse_world;

    fn world(extra: &str) -> World {
        parse_world(
            &format!(
                "name = \"t\"\nstart = {{ position = [0.0, 0.0] }}\ngoal = [5.0, 5.0]\n{extra}"
            ),
            "t",
        )
        .unwrap()
    }

    #[test]
    fn noisy_ranges_have_the_noise_and_the_dropouts_asked_for() {
        // Walls 8.5 to 12 away (a box round the origin), d_max 10: most rays hit.
        let bounds = "bounds = { min = [-8.5, -8.5], max = [8.5, 8.5] }\n";
        let exact = SensorWorld::new(&world(bounds));
        let noisy = SensorWorld::new(&world(&format!(
            "{bounds}[sensing]\nrange_noise = 0.1\ndropout = 0.1\nseed = 5\n"
        )));
        let (at, k) = (Vec2::new(0.0, 0.0), 36_000);
        let truth = exact.scan(at, 0.4, 1.5, k, 10.0);
        let read = noisy.scan(at, 0.4, 1.5, k, 10.0);
        let hits = truth.ranges.iter().filter(|t| **t < 10.0).count();
        let dropped = read
            .ranges
            .iter()
            .zip(&truth.ranges)
            .filter(|(s, t)| **t < 10.0 && **s == 10.0)
            .count() as f64
            / hits as f64;
        assert!(hits > k / 2);
        assert!((dropped - 0.1).abs() < 0.01, "dropout {dropped}");
        let errors: Vec<f64> = read
            .ranges
            .iter()
            .zip(&truth.ranges)
            .filter(|(s, t)| **s < 10.0 && **t < 9.5)
            .map(|(s, t)| (*s - *t) as f64)
            .collect();
        let mean = errors.iter().sum::<f64>() / errors.len() as f64;
        let sd =
            (errors.iter().map(|e| (e - mean).powi(2)).sum::<f64>() / errors.len() as f64).sqrt();
        assert!(
            mean.abs() < 0.005 && (sd - 0.1).abs() < 0.005,
            "mean {mean}, sd {sd}"
        );
        // The same seed, time and place read the same; another time reads otherwise.
        assert_eq!(noisy.scan(at, 0.4, 1.5, k, 10.0).ranges, read.ranges);
        assert_ne!(noisy.scan(at, 0.4, 1.6, k, 10.0).ranges, read.ranges);
        // A ray that hits nothing reads d_max, noise or not (errors near d_max are clipped
        // there, so the statistics above keep to ranges below 9.5).
        let open = SensorWorld::new(&world("[sensing]\nrange_noise = 0.5\n"));
        assert!(
            open.scan(at, 0.0, 0.0, 360, 10.0)
                .ranges
                .iter()
                .all(|s| *s == 10.0)
        );
    }

    #[test]
    fn rays_hit_circle_rect_polygon_and_bounds() {
        let w = world(
            "bounds = { min = [-20.0, -20.0], max = [20.0, 20.0] }\n\
             [[obstacles]]\ncircle = { center = [8.0, 0.0], radius = 2.0 }\n\
             [[obstacles]]\nrect = { min = [-1.0, 5.0], max = [1.0, 6.0] }\n\
             [[obstacles]]\npolygon = [[-9.0, -1.0], [-7.0, 0.0], [-9.0, 1.0], [-8.0, 0.0]]\n",
        );
        let s = SensorWorld::new(&w);
        let scan = s.scan(Vec2::ZERO, 0.0, 0.0, 4, 30.0);
        assert!((scan.ranges[0] - 6.0).abs() < 1e-4, "{:?}", scan.ranges);
        assert!((scan.ranges[1] - 5.0).abs() < 1e-4);
        assert!((scan.ranges[2] - 7.0).abs() < 1e-4, "concave polygon tip");
        assert!((scan.ranges[3] - 20.0).abs() < 1e-4, "bounds");
        let short = s.scan(Vec2::ZERO, 0.0, 0.0, 4, 5.5);
        assert_eq!(short.ranges[0], 5.5);
        assert!(!short.is_hit(0) && short.is_hit(1));
    }

    #[test]
    fn a_scan_seen_from_another_point_ends_where_the_first_one_did() {
        // A square room of half-side 2 around the origin, K = 360, d_max = 10: every ray
        // hits a wall. Seen from (1, 0): 1 to the right wall, 3 to the left one, 2 up.
        let k = 360;
        let ranges: Vec<f32> = (0..k)
            .map(|i| {
                let a = (i as f32).to_radians();
                2.0 / a.cos().abs().max(a.sin().abs())
            })
            .collect();
        let scan = Scan::around_origin(ranges);
        let seen = scan.seen_from(Vec2::new(1.0, 0.0), 0.0);
        assert_eq!(seen.origin, Vec2::new(1.0, 0.0));
        assert_eq!(seen.max_range, 9.0, "d_max less the distance moved");
        assert!((seen.ranges[0] - 1.0).abs() < 1e-3, "{}", seen.ranges[0]);
        assert!(
            (seen.ranges[180] - 3.0).abs() < 1e-3,
            "{}",
            seen.ranges[180]
        );
        assert!((seen.ranges[90] - 2.0).abs() < 1e-3, "{}", seen.ranges[90]);
        // Every end lies on the first scan's polygon: inside it, or on its boundary.
        for i in 0..k {
            let p = seen.dp_point(i);
            assert!(p.x.abs() <= 2.0 + 1e-3 && p.y.abs() <= 2.0 + 1e-3, "{p}");
            assert!((p.x.abs() - 2.0).abs() < 1e-3 || (p.y.abs() - 2.0).abs() < 1e-3);
        }
        // An open scan (nothing hit within 10): seen from 4 away, nothing within 6 either.
        let open = Scan::around_origin(vec![10.0; k]).seen_from(Vec2::new(4.0, 0.0), 1.0);
        assert!(open.ranges.iter().all(|r| *r == 6.0));
        assert!((0..k).all(|i| !open.is_hit(i)));
        // The room's walls are its boundary: (1.5, 0.5) is 0.5 from the right wall.
        assert!((boundary_distance(&scan.dp_points(), Vec2::new(1.5, 0.5)) - 0.5).abs() < 1e-3);
        // The surfaces hit within a radius of a point.
        let near = scan.hits_within(Vec2::new(1.5, 0.0), 0.6);
        assert!(!near.is_empty() && near.iter().all(|p| (p.x - 2.0).abs() < 1e-3));
    }

    #[test]
    fn dp_contains_is_the_star_polygon() {
        let scan = Scan {
            origin: Vec2::ZERO,
            theta0: 0.0,
            gamma: std::f32::consts::FRAC_PI_2,
            max_range: 10.0,
            ranges: vec![1.0, 1.0, 1.0, 1.0],
        };
        // A diamond with vertices at distance 1 on the axes.
        assert!(scan.contains(Vec2::new(0.4, 0.4)));
        assert!(!scan.contains(Vec2::new(0.6, 0.6)));
        assert!(scan.contains(Vec2::new(-0.2, -0.7)));
        assert!(!scan.contains(Vec2::new(-0.2, -0.9)));
    }

    #[test]
    fn moving_obstacle_is_sensed_where_it_is() {
        let w = world(
            "[[moving_obstacles]]\ncircle = { center = [5.0, 0.0], radius = 1.0 }\n\
             path = [[5.0, 0.0], [5.0, 10.0]]\nspeed = 1.0\n",
        );
        let s = SensorWorld::new(&w);
        assert!((s.scan(Vec2::ZERO, 0.0, 0.0, 4, 10.0).ranges[0] - 4.0).abs() < 1e-4);
        assert_eq!(s.scan(Vec2::ZERO, 0.0, 5.0, 4, 10.0).ranges[0], 10.0);
    }

    #[test]
    fn a_moving_obstacle_in_range_is_sensed_with_its_velocity() {
        // Up from (5, 0) at 1 unit/s, then back (ping-pong over 10 units).
        let w = world(
            "[[moving_obstacles]]\ncircle = { center = [5.0, 0.0], radius = 1.0 }\n\
             path = [[5.0, 0.0], [5.0, 10.0]]\nspeed = 1.0\n",
        );
        let s = SensorWorld::new(&w);
        let m = s.movers(Vec2::ZERO, 2.0, 0.01, 10.0);
        assert_eq!(m.len(), 1);
        assert!(
            (m[0].velocity - Vec2::new(0.0, 1.0)).length() < 1e-3,
            "{:?}",
            m[0].velocity
        );
        assert!((m[0].distance_at(Vec2::new(5.0, 4.0), 2.0)).abs() < 1e-3);
        // On its way back.
        let back = s.movers(Vec2::ZERO, 13.0, 0.01, 20.0);
        assert!((back[0].velocity - Vec2::new(0.0, -1.0)).length() < 1e-3);
        // Out of range: not sensed.
        assert!(s.movers(Vec2::new(-30.0, 0.0), 2.0, 0.01, 10.0).is_empty());
    }
}
