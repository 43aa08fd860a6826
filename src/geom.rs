//! Small 2D geometry helpers shared by the world validation, the planner and the metrics.
//!
//! Everything is in the world frame: x to the right, y up, world units, angles in radians
//! counter-clockwise from +x.

use glam::Vec2;

/// Distance from point `p` to the segment `[a, b]`.
///
/// ```
/// use dpna::geom::point_segment_distance;
/// use glam::Vec2;
/// let d = point_segment_distance(Vec2::new(0.0, 1.0), Vec2::new(-1.0, 0.0), Vec2::new(1.0, 0.0));
/// assert!((d - 1.0).abs() < 1e-6);
/// ```
pub fn point_segment_distance(p: Vec2, a: Vec2, b: Vec2) -> f32 {
    point_segment_distance_squared(p, a, b).sqrt()
}

/// The square of [`point_segment_distance`] (no root: for comparing several).
fn point_segment_distance_squared(p: Vec2, a: Vec2, b: Vec2) -> f32 {
    let ab = b - a;
    let len2 = ab.length_squared();
    let t = if len2 > 0.0 {
        ((p - a).dot(ab) / len2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    (a + ab * t - p).length_squared()
}

/// Distance between the segments `[a, b]` and `[c, d]` (0 where they cross or touch).
///
/// ```
/// use dpna::geom::segment_distance;
/// use glam::Vec2;
/// let (a, b) = (Vec2::new(0.0, 0.0), Vec2::new(2.0, 0.0));
/// assert_eq!(segment_distance(a, b, Vec2::new(1.0, -1.0), Vec2::new(1.0, 1.0)), 0.0);
/// let d = segment_distance(a, b, Vec2::new(3.0, 1.0), Vec2::new(5.0, 1.0));
/// assert!((d - 2f32.sqrt()).abs() < 1e-6);
/// ```
pub fn segment_distance(a: Vec2, b: Vec2, c: Vec2, d: Vec2) -> f32 {
    let side = |p: Vec2, q: Vec2, r: Vec2| (q - p).perp_dot(r - p);
    let (d1, d2) = (side(a, b, c), side(a, b, d));
    let (d3, d4) = (side(c, d, a), side(c, d, b));
    if d1 * d2 < 0.0 && d3 * d4 < 0.0 {
        return 0.0;
    }
    let squared = point_segment_distance_squared;
    squared(a, c, d)
        .min(squared(b, c, d))
        .min(squared(c, a, b))
        .min(squared(d, a, b))
        .sqrt()
}

/// Whether a closed polygon (vertices in order, last joined to first) crosses or touches
/// itself.
///
/// Non-adjacent edges must not touch; adjacent edges share exactly one vertex (so a repeated
/// vertex, a zero-length edge and a spike that runs back along its own edge all count). A
/// Shamos-Hoey sweep: O(n log n) to sort the vertices, then each vertex inserts or removes its
/// two edges in the list of edges the sweep line crosses, and only edges that become
/// neighbours in that list are tested. The first crossing from the left is always found
/// between neighbours, so the answer is exact. Orientations are computed in f64, where the
/// products of differences of f32 coordinates are exact.
pub fn polygon_self_intersects(vertices: &[Vec2]) -> bool {
    let n = vertices.len();
    if n < 3 {
        return false;
    }
    let v: Vec<[f64; 2]> = vertices.iter().map(|p| [p.x as f64, p.y as f64]).collect();
    let lex = |a: usize, b: usize| {
        v[a][0]
            .total_cmp(&v[b][0])
            .then(v[a][1].total_cmp(&v[b][1]))
    };
    let mut order: Vec<usize> = (0..n).collect();
    order.sort_unstable_by(|&a, &b| lex(a, b));
    if order.windows(2).any(|w| v[w[0]] == v[w[1]]) {
        return true;
    }
    // Edge e joins vertex e and vertex e + 1; its ends ordered left to right.
    let ends = |e: usize| {
        let (a, b) = (e, (e + 1) % n);
        if lex(a, b).is_lt() { (a, b) } else { (b, a) }
    };
    let orient = |a: usize, b: usize, c: usize| orient_f64(v[a], v[b], v[c]);
    let adjacent = |a: usize, b: usize| a.abs_diff(b) == 1 || a.abs_diff(b) == n - 1;
    // Whether edges a and b meet anywhere but at a vertex they share.
    let meet = |a: usize, b: usize| {
        let (a0, a1) = (a, (a + 1) % n);
        let (b0, b1) = (b, (b + 1) % n);
        if adjacent(a, b) {
            // The shared vertex s, and each edge's other end x and y: they overlap when x, s
            // and y are collinear with x and y on the same side of s.
            let (s, x, y) = if a1 == b0 { (a1, a0, b1) } else { (a0, a1, b0) };
            let (dx, dy) = (sub(v[x], v[s]), sub(v[y], v[s]));
            return orient(s, x, y) == 0.0 && dx[0] * dy[0] + dx[1] * dy[1] > 0.0;
        }
        segments_intersect_f64(v[a0], v[a1], v[b0], v[b1])
    };
    // Edges the sweep line crosses, bottom to top.
    let mut active: Vec<usize> = Vec::new();
    for &p in &order {
        let edges = [(p + n - 1) % n, p];
        // Edges ending at p leave first.
        for &e in &edges {
            if ends(e).1 != p {
                continue;
            }
            let i = active
                .iter()
                .position(|&a| a == e)
                .expect("an edge is active between its ends");
            active.remove(i);
            if i > 0 && i < active.len() && meet(active[i - 1], active[i]) {
                return true;
            }
        }
        for &e in &edges {
            let (left, right) = ends(e);
            if left != p {
                continue;
            }
            let mut touching = false;
            let i = active.partition_point(|&a| {
                let (l, r) = ends(a);
                let o = orient(l, r, p);
                if o != 0.0 {
                    return o > 0.0;
                }
                if adjacent(a, e) {
                    // Both edges start at p: order them by the other end.
                    let o = orient(l, r, right);
                    touching |= o == 0.0;
                    return o > 0.0;
                }
                // p lies on the line of an edge that spans it: on the edge itself.
                touching = true;
                false
            });
            if touching {
                return true;
            }
            active.insert(i, e);
            if (i > 0 && meet(active[i - 1], e)) || (i + 1 < active.len() && meet(e, active[i + 1]))
            {
                return true;
            }
        }
    }
    false
}

fn sub(a: [f64; 2], b: [f64; 2]) -> [f64; 2] {
    [a[0] - b[0], a[1] - b[1]]
}

/// Orientation of (a, b, c) in f64: > 0 counter-clockwise, < 0 clockwise, 0 collinear.
fn orient_f64(a: [f64; 2], b: [f64; 2], c: [f64; 2]) -> f64 {
    let (u, w) = (sub(b, a), sub(c, a));
    u[0] * w[1] - u[1] * w[0]
}

/// Whether the closed segments `[a, b]` and `[c, d]` meet, in f64 (touching counts).
fn segments_intersect_f64(a: [f64; 2], b: [f64; 2], c: [f64; 2], d: [f64; 2]) -> bool {
    let o1 = orient_f64(a, b, c);
    let o2 = orient_f64(a, b, d);
    let o3 = orient_f64(c, d, a);
    let o4 = orient_f64(c, d, b);
    let opposite = |x: f64, y: f64| (x > 0.0 && y < 0.0) || (x < 0.0 && y > 0.0);
    if opposite(o1, o2) && opposite(o3, o4) {
        return true;
    }
    let within = |p: [f64; 2], q: [f64; 2], r: [f64; 2]| {
        r[0] >= p[0].min(q[0])
            && r[0] <= p[0].max(q[0])
            && r[1] >= p[1].min(q[1])
            && r[1] <= p[1].max(q[1])
    };
    (o1 == 0.0 && within(a, b, c))
        || (o2 == 0.0 && within(a, b, d))
        || (o3 == 0.0 && within(c, d, a))
        || (o4 == 0.0 && within(c, d, b))
}

/// Signed area of a closed polygon (> 0 when its vertices run counter-clockwise).
pub fn polygon_signed_area(vertices: &[Vec2]) -> f32 {
    let n = vertices.len();
    (0..n)
        .map(|i| vertices[i].perp_dot(vertices[(i + 1) % n]))
        .sum::<f32>()
        * 0.5
}

/// Whether `p` lies inside the closed polygon (even-odd rule; points on an edge may go either way).
pub fn point_in_polygon(p: Vec2, vertices: &[Vec2]) -> bool {
    let n = vertices.len();
    let mut inside = false;
    let mut j = n - 1;
    for i in 0..n {
        let (a, b) = (vertices[i], vertices[j]);
        if (a.y > p.y) != (b.y > p.y) && p.x < (b.x - a.x) * (p.y - a.y) / (b.y - a.y) + a.x {
            inside = !inside;
        }
        j = i;
    }
    inside
}

/// Wraps an angle into `[0, 2*pi)`.
pub fn wrap_2pi(angle: f32) -> f32 {
    use std::f32::consts::TAU;
    // Fast path for the common case of an angle within one turn of the range.
    let a = if (-TAU..2.0 * TAU).contains(&angle) {
        if angle < 0.0 {
            angle + TAU
        } else if angle >= TAU {
            angle - TAU
        } else {
            angle
        }
    } else {
        angle.rem_euclid(TAU)
    };
    if a >= std::f32::consts::TAU { 0.0 } else { a }
}

/// Wraps an angle into `(-pi, pi]`.
pub fn wrap_pi(angle: f64) -> f64 {
    use std::f64::consts::TAU;
    // What rem_euclid gives, without its fmod where the angle is within one turn (a
    // heading difference, nearly always): there fmod returns the angle itself, exactly.
    let mut a = if (0.0..TAU).contains(&angle) {
        angle
    } else if angle < 0.0 && angle > -TAU {
        angle + TAU
    } else {
        angle.rem_euclid(TAU)
    };
    if a > std::f64::consts::PI {
        a -= std::f64::consts::TAU;
    }
    a
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn square_is_simple_and_bowtie_is_not() {
        let square = [
            Vec2::new(0.0, 0.0),
            Vec2::new(1.0, 0.0),
            Vec2::new(1.0, 1.0),
            Vec2::new(0.0, 1.0),
        ];
        assert!(!polygon_self_intersects(&square));
        let bowtie = [
            Vec2::new(0.0, 0.0),
            Vec2::new(1.0, 1.0),
            Vec2::new(1.0, 0.0),
            Vec2::new(0.0, 1.0),
        ];
        assert!(polygon_self_intersects(&bowtie));
        assert!((polygon_signed_area(&square) - 1.0).abs() < 1e-6);
        assert!(point_in_polygon(Vec2::new(0.5, 0.5), &square));
        assert!(!point_in_polygon(Vec2::new(1.5, 0.5), &square));
    }

    #[test]
    fn the_segment_distance_is_the_least_distance_of_their_points() {
        // Random segment pairs (some crossing, some parallel, some degenerate) against dense
        // sampling of both: never more than the sampled least distance, and within the
        // sampling's resolution of it.
        let mut rng = crate::rng::Rng::new(0x2545_f491_4f6c_dd1d, 0);
        let mut rand = move || rng.next_f32() * 8.0 - 4.0;
        let (mut crossing, mut apart) = (0, 0);
        for case in 0..300 {
            let a = Vec2::new(rand(), rand());
            let b = if case % 10 == 0 {
                a
            } else {
                Vec2::new(rand(), rand())
            };
            let c = Vec2::new(rand(), rand());
            let d = if case % 7 == 0 {
                c + (b - a) * 0.5
            } else {
                Vec2::new(rand(), rand())
            };
            let k = 200;
            let sampled = (0..=k)
                .flat_map(|i| (0..=k).map(move |j| (i, j)))
                .map(|(i, j)| {
                    let p = a.lerp(b, i as f32 / k as f32);
                    let q = c.lerp(d, j as f32 / k as f32);
                    (p - q).length()
                })
                .fold(f32::INFINITY, f32::min);
            let exact = segment_distance(a, b, c, d);
            let resolution = ((b - a).length() + (d - c).length()) / k as f32;
            assert!(exact <= sampled + 1e-5, "case {case}: {exact} > {sampled}");
            assert!(
                exact >= sampled - resolution,
                "case {case}: {exact} < {sampled}"
            );
            assert_eq!(exact, segment_distance(c, d, a, b), "case {case}");
            if exact == 0.0 {
                crossing += 1
            } else {
                apart += 1
            }
        }
        assert!(crossing > 20 && apart > 100, "{crossing} {apart}");
    }

    /// The definition, pair by pair: O(n^2), the oracle for the sweep.
    fn self_intersects_brute_force(vertices: &[Vec2]) -> bool {
        let n = vertices.len();
        let v: Vec<[f64; 2]> = vertices.iter().map(|p| [p.x as f64, p.y as f64]).collect();
        for i in 0..n {
            for j in (i + 1)..n {
                if v[i] == v[j] {
                    return true;
                }
                let (a0, a1, b0, b1) = (v[i], v[(i + 1) % n], v[j], v[(j + 1) % n]);
                if j == i + 1 || (i == 0 && j == n - 1) {
                    let (s, x, y) = if j == i + 1 {
                        (a1, a0, b1)
                    } else {
                        (a0, a1, b0)
                    };
                    let (dx, dy) = (sub(x, s), sub(y, s));
                    if orient_f64(s, x, y) == 0.0 && dx[0] * dy[0] + dx[1] * dy[1] > 0.0 {
                        return true;
                    }
                } else if segments_intersect_f64(a0, a1, b0, b1) {
                    return true;
                }
            }
        }
        false
    }

    #[test]
    fn sweep_agrees_with_the_pairwise_definition_on_random_polygons() {
        // Small integer grids make collinear edges, vertices on edges, vertical edges and
        // repeated points common: the degenerate cases a sweep gets wrong.
        let mut rng = crate::rng::Rng::new(7, 0);
        let (mut simple, mut crossing) = (0, 0);
        for case in 0..40_000 {
            let n = 3 + (case % 8);
            let grid = [3.0, 5.0, 9.0][case % 3];
            let poly: Vec<Vec2> = (0..n)
                .map(|_| {
                    Vec2::new(
                        (rng.next_f32() * grid).floor(),
                        (rng.next_f32() * grid).floor(),
                    )
                })
                .collect();
            let expected = self_intersects_brute_force(&poly);
            assert_eq!(polygon_self_intersects(&poly), expected, "{poly:?}");
            if expected { crossing += 1 } else { simple += 1 }
        }
        // Both answers occur often enough for the comparison to mean something.
        assert!(
            simple > 2_000 && crossing > 2_000,
            "{simple} simple, {crossing} crossing"
        );
    }

    #[test]
    fn large_star_polygons_are_simple_until_one_vertex_crosses() {
        let mut rng = crate::rng::Rng::new(11, 0);
        let n = 5_000;
        let mut star: Vec<Vec2> = (0..n)
            .map(|i| {
                let a = i as f32 / n as f32 * std::f32::consts::TAU;
                Vec2::from_angle(a) * (50.0 + 40.0 * rng.next_f32())
            })
            .collect();
        assert!(!polygon_self_intersects(&star));
        // One vertex pulled across the centre and out of the far side crosses the boundary.
        star[10] = -star[10] * 3.0;
        assert!(polygon_self_intersects(&star));
        assert!(self_intersects_brute_force(&star));
    }

    #[test]
    fn spikes_and_repeated_vertices_count_as_touching() {
        let v = |x: f32, y: f32| Vec2::new(x, y);
        // A thin needle out of the top edge is fine; one that runs back along itself is not.
        let needle = [
            v(0.0, 0.0),
            v(4.0, 0.0),
            v(4.0, 4.0),
            v(2.1, 4.0),
            v(2.0, 6.0),
            v(1.9, 4.0),
            v(0.0, 4.0),
        ];
        assert!(!polygon_self_intersects(&needle));
        let spike = [
            v(0.0, 0.0),
            v(4.0, 0.0),
            v(4.0, 4.0),
            v(2.0, 4.0),
            v(2.0, 6.0),
            v(2.0, 4.5),
            v(0.0, 4.0),
        ];
        assert!(polygon_self_intersects(&spike));
        // Two squares joined at one corner (figure eight through a repeated vertex).
        let eight = [
            v(0.0, 0.0),
            v(1.0, 0.0),
            v(1.0, 1.0),
            v(2.0, 1.0),
            v(2.0, 2.0),
            v(1.0, 2.0),
            v(1.0, 1.0),
            v(0.0, 1.0),
        ];
        assert!(polygon_self_intersects(&eight));
        // A vertex resting on a non-adjacent edge.
        let t = [
            v(0.0, 0.0),
            v(4.0, 0.0),
            v(4.0, 4.0),
            v(2.0, 0.0001),
            v(2.0, 0.0),
            v(0.0, 4.0),
        ];
        assert!(polygon_self_intersects(&t));
    }

    #[test]
    fn wrapping() {
        assert!((wrap_2pi(-0.5) - (std::f32::consts::TAU - 0.5)).abs() < 1e-5);
        assert!((wrap_pi(3.0 * std::f64::consts::PI) - std::f64::consts::PI).abs() < 1e-9);
    }

    #[test]
    fn wrap_pi_is_rem_euclid_bit_for_bit() {
        // The short cut within one turn gives exactly what rem_euclid gives, at the turn's
        // ends, at zero of either sign and far out too.
        use std::f64::consts::{PI, TAU};
        let slow = |angle: f64| {
            let mut a = angle.rem_euclid(TAU);
            if a > PI {
                a -= TAU;
            }
            a
        };
        let mut angles = vec![0.0, -0.0, PI, -PI, TAU, -TAU, 1e-300, -1e-300, 40.0, -40.0];
        angles.extend([TAU, -TAU, PI, -PI].iter().flat_map(|&a| {
            [
                f64::from_bits(a.to_bits() - 1),
                f64::from_bits(a.to_bits() + 1),
            ]
        }));
        angles.extend((0..2000).map(|i| (i as f64 - 1000.0) * 0.01337));
        for a in angles {
            assert_eq!(wrap_pi(a).to_bits(), slow(a).to_bits(), "{a}");
        }
    }
}
