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
    let ab = b - a;
    let len2 = ab.length_squared();
    let t = if len2 > 0.0 {
        ((p - a).dot(ab) / len2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    (a + ab * t - p).length()
}

/// Orientation of the triangle (a, b, c): > 0 counter-clockwise, < 0 clockwise, 0 collinear.
fn orient(a: Vec2, b: Vec2, c: Vec2) -> f32 {
    (b - a).perp_dot(c - a)
}

/// Whether the closed segments `[a, b]` and `[c, d]` intersect (touching counts).
pub fn segments_intersect(a: Vec2, b: Vec2, c: Vec2, d: Vec2) -> bool {
    let o1 = orient(a, b, c);
    let o2 = orient(a, b, d);
    let o3 = orient(c, d, a);
    let o4 = orient(c, d, b);
    if ((o1 > 0.0 && o2 < 0.0) || (o1 < 0.0 && o2 > 0.0))
        && ((o3 > 0.0 && o4 < 0.0) || (o3 < 0.0 && o4 > 0.0))
    {
        return true;
    }
    let on = |p: Vec2, q: Vec2, r: Vec2, o: f32| {
        o == 0.0
            && r.x >= p.x.min(q.x)
            && r.x <= p.x.max(q.x)
            && r.y >= p.y.min(q.y)
            && r.y <= p.y.max(q.y)
    };
    on(a, b, c, o1) || on(a, b, d, o2) || on(c, d, a, o3) || on(c, d, b, o4)
}

/// Whether a closed polygon (vertices in order, last joined to first) crosses itself.
///
/// Non-adjacent edges must not touch; adjacent edges share exactly one vertex. Repeated
/// consecutive vertices count as self-intersection (a zero-length edge).
pub fn polygon_self_intersects(vertices: &[Vec2]) -> bool {
    let n = vertices.len();
    if n < 3 {
        return false;
    }
    for i in 0..n {
        if vertices[i] == vertices[(i + 1) % n] {
            return true;
        }
    }
    for i in 0..n {
        let (a, b) = (vertices[i], vertices[(i + 1) % n]);
        for j in (i + 1)..n {
            let adjacent = j == i + 1 || (i == 0 && j == n - 1);
            if adjacent {
                continue;
            }
            let (c, d) = (vertices[j], vertices[(j + 1) % n]);
            if segments_intersect(a, b, c, d) {
                return true;
            }
        }
    }
    false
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
    let mut a = angle.rem_euclid(std::f64::consts::TAU);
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
    fn wrapping() {
        assert!((wrap_2pi(-0.5) - (std::f32::consts::TAU - 0.5)).abs() < 1e-5);
        assert!((wrap_pi(3.0 * std::f64::consts::PI) - std::f64::consts::PI).abs() < 1e-9);
    }
}
