//! The shortest collision-free path for the robot's disc, for BARN's metric: t_opt is its
//! length over the top speed ([`optimal_time`]), and a run scores t_opt / clip(t, 2 t_opt,
//! 8 t_opt) ([`barn_score`]).
//!
//! Computed on a grid, any-angle: cells of R/10 (coarser only where the world would need more
//! than [`MAX_CELLS`]) are free when their centre keeps more than R from every static
//! obstacle and wall; Theta* (Nash, Daniel, Koenig and Felner, "Theta*: Any-Angle Path
//! Planning on Grids", AAAI 2007) searches them with straight lines of sight between any two
//! cells, checked every half cell. The path can be up to about a quarter cell shorter than the
//! exact one per contact (a line of sight is checked at samples), so t_opt is a slight lower
//! bound, as BARN's own (a grid path) is not. Moving obstacles are left out: t_opt is the
//! static layout's.

use crate::world::World;
use glam::Vec2;
use std::cmp::Reverse;
use std::collections::BinaryHeap;

/// Most grid cells of one search (about 4 MB of flags).
pub const MAX_CELLS: usize = 4_000_000;

/// The shortest path found: its points (start, turns, goals) and length.
#[derive(Debug, Clone, PartialEq)]
pub struct ShortestPath {
    /// Start, the cells where it turns, and each goal.
    pub points: Vec<Vec2>,
    /// Its length, world units.
    pub length: f64,
    /// The grid's cell size, world units.
    pub cell: f32,
}

struct Grid {
    min: Vec2,
    cell: f32,
    nx: usize,
    ny: usize,
    free: Vec<bool>,
}

impl Grid {
    fn new(world: &World) -> Self {
        let radius = world.robot.radius;
        let (lo, hi) = world.extent();
        let (min, max) = (
            lo - Vec2::splat(2.0 * radius),
            hi + Vec2::splat(2.0 * radius),
        );
        let size = max - min;
        let mut cell = radius / 10.0;
        let cells = |c: f32| ((size.x / c).ceil() as f64) * ((size.y / c).ceil() as f64);
        while cells(cell) > MAX_CELLS as f64 {
            cell *= 1.25;
        }
        let (nx, ny) = (
            (size.x / cell).ceil() as usize,
            (size.y / cell).ceil() as usize,
        );
        let mut free = vec![false; nx * ny];
        for j in 0..ny {
            for i in 0..nx {
                let p = min + Vec2::new((i as f32 + 0.5) * cell, (j as f32 + 0.5) * cell);
                let mut d = world.bounds.map_or(f32::INFINITY, |b| b.inner_distance(p));
                for s in &world.obstacles {
                    if d <= radius {
                        break;
                    }
                    d = d.min(s.distance_to_point(p));
                }
                free[j * nx + i] = d > radius;
            }
        }
        Self {
            min,
            cell,
            nx,
            ny,
            free,
        }
    }

    fn index_of(&self, p: Vec2) -> Option<usize> {
        let q = (p - self.min) / self.cell;
        if q.x < 0.0 || q.y < 0.0 {
            return None;
        }
        let (i, j) = (q.x as usize, q.y as usize);
        (i < self.nx && j < self.ny).then_some(j * self.nx + i)
    }

    fn centre(&self, k: usize) -> Vec2 {
        let (i, j) = (k % self.nx, k / self.nx);
        self.min + Vec2::new((i as f32 + 0.5) * self.cell, (j as f32 + 0.5) * self.cell)
    }

    fn is_free(&self, p: Vec2) -> bool {
        self.index_of(p).is_some_and(|k| self.free[k])
    }

    /// Whether every sample of `a -> b`, half a cell apart, lies in a free cell.
    fn line_of_sight(&self, a: Vec2, b: Vec2) -> bool {
        let n = ((b - a).length() / (0.5 * self.cell)).ceil().max(1.0) as usize;
        (0..=n).all(|i| self.is_free(a.lerp(b, i as f32 / n as f32)))
    }

    /// Whether cells `s` and `g` are joined by free cells (a flood fill: cheap, and it spares
    /// Theta* a search of every cell when there is no way).
    fn connected(&self, s: usize, g: usize) -> bool {
        let mut seen = vec![false; self.free.len()];
        let mut stack = vec![s];
        seen[s] = true;
        while let Some(k) = stack.pop() {
            if k == g {
                return true;
            }
            let (i, j) = (k % self.nx, k / self.nx);
            let mut push = |m: usize| {
                if self.free[m] && !seen[m] {
                    seen[m] = true;
                    stack.push(m);
                }
            };
            if i > 0 {
                push(k - 1);
            }
            if i + 1 < self.nx {
                push(k + 1);
            }
            if j > 0 {
                push(k - self.nx);
            }
            if j + 1 < self.ny {
                push(k + self.nx);
            }
        }
        false
    }

    /// Theta* from `from` to `to`: the path's points after `from`, or None when the goal's
    /// cell cannot be reached.
    fn search(&self, from: Vec2, to: Vec2) -> Option<(Vec<Vec2>, f64)> {
        let (s, g) = (self.index_of(from)?, self.index_of(to)?);
        if !self.free[s] || !self.free[g] || !self.connected(s, g) {
            return None;
        }
        let n = self.nx * self.ny;
        let pos = |k: usize| {
            if k == s {
                from
            } else if k == g {
                to
            } else {
                self.centre(k)
            }
        };
        let dist = |a: usize, b: usize| pos(a).distance(pos(b)) as f64;
        let mut cost = vec![f64::INFINITY; n];
        let mut parent = vec![usize::MAX; n];
        let mut closed = vec![false; n];
        let mut open = BinaryHeap::new();
        cost[s] = 0.0;
        parent[s] = s;
        let key = |c: f64| Reverse(c.to_bits());
        open.push((key(dist(s, g)), s));
        while let Some((_, k)) = open.pop() {
            if closed[k] {
                continue;
            }
            if k == g {
                let mut points = vec![to];
                let mut at = g;
                while parent[at] != at {
                    at = parent[at];
                    if at != s {
                        points.push(pos(at));
                    }
                }
                points.reverse();
                return Some((points, cost[g]));
            }
            closed[k] = true;
            let (i, j) = ((k % self.nx) as i64, (k / self.nx) as i64);
            for (di, dj) in [
                (-1, -1),
                (0, -1),
                (1, -1),
                (-1, 0),
                (1, 0),
                (-1, 1),
                (0, 1),
                (1, 1),
            ] {
                let (a, b) = (i + di, j + dj);
                if a < 0 || b < 0 || a >= self.nx as i64 || b >= self.ny as i64 {
                    continue;
                }
                let m = b as usize * self.nx + a as usize;
                if closed[m] || !self.free[m] {
                    continue;
                }
                // Theta*: straight from k's parent when it sees m, else through k.
                let p = parent[k];
                let (via, c) = if self.line_of_sight(pos(p), pos(m)) {
                    (p, cost[p] + dist(p, m))
                } else {
                    (k, cost[k] + dist(k, m))
                };
                if c < cost[m] {
                    cost[m] = c;
                    parent[m] = via;
                    open.push((key(c + dist(m, g)), m));
                }
            }
        }
        None
    }
}

/// The shortest path for `world`'s robot from its start through every goal in order, or None
/// when a goal cannot be reached on the grid.
pub fn shortest_path(world: &World) -> Option<ShortestPath> {
    let grid = Grid::new(world);
    let mut points = vec![world.start.position];
    let mut length = 0.0;
    let mut from = world.start.position;
    for &goal in &world.goals {
        let (leg, l) = grid.search(from, goal)?;
        points.extend(leg);
        length += l;
        from = goal;
    }
    Some(ShortestPath {
        points,
        length,
        cell: grid.cell,
    })
}

/// t_opt: the shortest path's length over the robot's top speed (`max_wheel_speed`), s.
pub fn optimal_time(world: &World, path: &ShortestPath) -> f64 {
    path.length / world.robot.max_wheel_speed as f64
}

/// BARN's score of a run: success x t_opt / clip(t, 2 t_opt, 8 t_opt), from 0 (a failure) to
/// 0.5 (at most twice the optimal time).
pub fn barn_score(success: bool, t_opt: f64, t: f64) -> f64 {
    if !success || t_opt <= 0.0 || !t.is_finite() {
        return 0.0;
    }
    t_opt / t.clamp(2.0 * t_opt, 8.0 * t_opt)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn world(extra: &str) -> World {
        crate::world::parse_world(
            &format!(
                "name = \"t\"\nstart = {{ position = [0.0, 0.0], heading_deg = 0.0 }}\n\
                 goal = [10.0, 0.0]\n[robot]\nradius = 0.5\nmax_wheel_speed = 2.0\n{extra}"
            ),
            "t.toml",
        )
        .unwrap()
    }

    #[test]
    fn an_open_world_is_the_straight_line() {
        let w = world("");
        let p = shortest_path(&w).unwrap();
        assert!((p.length - 10.0).abs() < 1e-4, "{}", p.length);
        assert_eq!(p.points, vec![Vec2::ZERO, Vec2::new(10.0, 0.0)]);
        assert!((optimal_time(&w, &p) - 5.0).abs() < 1e-4);
    }

    #[test]
    fn a_wall_is_passed_around_its_end_at_the_body_radius() {
        // A thin wall across the line from y = -3 to y = 2: the disc of radius 0.5 passes
        // its upper end at (5, 2.5), so the path is two tangent lines and a short arc,
        // a little longer than 2 sqrt(25 + 2.5^2) = 11.18 and shorter than around the
        // corner at 0.6 (2 sqrt(25 + 2.6^2) = 11.27).
        let w = world("[[obstacles]]\nrect = { min = [4.95, -3.0], max = [5.05, 2.0] }\n");
        let p = shortest_path(&w).unwrap();
        assert!(p.length > 11.18 && p.length < 11.27, "{}", p.length);
        assert!(p.points.iter().all(|q| q.y > -0.1), "goes over the top");
    }

    #[test]
    fn no_way_through_is_none() {
        // The goal in a closed box (the flood fill says so before any search).
        let w = world(
            "[[obstacles]]\nrect = { min = [7.0, -3.0], max = [13.0, -2.0] }\n\
             [[obstacles]]\nrect = { min = [7.0, 2.0], max = [13.0, 3.0] }\n\
             [[obstacles]]\nrect = { min = [7.0, -3.0], max = [8.0, 3.0] }\n\
             [[obstacles]]\nrect = { min = [12.0, -3.0], max = [13.0, 3.0] }\n",
        );
        assert_eq!(shortest_path(&w), None);
    }

    #[test]
    fn the_score_is_barns() {
        assert_eq!(barn_score(true, 5.0, 4.0), 0.5, "faster than 2 t_opt: 0.5");
        assert_eq!(barn_score(true, 5.0, 20.0), 0.25);
        assert_eq!(
            barn_score(true, 5.0, 100.0),
            0.125,
            "slower than 8 t_opt: 1/8"
        );
        assert_eq!(barn_score(false, 5.0, 10.0), 0.0);
    }
}
