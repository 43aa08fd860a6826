//! What the robot remembers of the obstacles it has sensed, and the route it takes out of a
//! trap (beyond the paper; DESIGN.md section 4, ARCHITECTURE.md "Traps").
//!
//! The paper's memory is the list of earlier positions u_R(l): C = T near them (eq. 14). That
//! gets the robot out of one trap (the penalised inside makes the way back the cheapest), but
//! not out of a trap inside a trap: the way out of the inner one leads back through the outer
//! one, whose every place was visited on the way in, so every safe choice is a revisit and the
//! robot fills the inner trap with visits instead (see [`Escape`]).
//!
//! [`ObstacleMap`] keeps every static obstacle point the scans have hit, on a grid over the
//! world: a cell is blocked when its centre lies within R + s_m of a sensed point (the same
//! clearance B asks of a candidate's segment). Nothing unseen is blocked: the map is
//! optimistic. [`Route`] is the map's distance to the goal through free cells (Dijkstra,
//! 8-connected), d_route; when the robot is trapped ([`trapped`], or [`stalled`]: a leg that
//! comes no nearer the goal for a way round the world, [`Escape::Map`]), F's attraction d^of is
//! replaced by d_route, which has no local minimum: the robot drives out the way it came and
//! around the traps, and every new scan refines the map.

use super::SensedMover;
use super::heap::SmallestFirst;
use crate::sensing::Scan;
use crate::world::Escape;
use crate::world::budget::MAX_ROUTE_POINTS;
use glam::Vec2;
use std::collections::BinaryHeap;

/// Most cells of a map: the cell grows beyond R/3 in worlds larger than this many cells
/// (1.3 MB of map and distances at most; a route then costs about what one round of
/// [`crate::world::budget::MAX_EVALUATIONS`] evaluations does).
pub const MAX_CELLS: usize = 1 << 18;

/// What the robot remembers of the sensed obstacles: a grid of blocked cells.
#[derive(Debug, Clone, PartialEq)]
pub struct ObstacleMap {
    /// Lower-left corner of cell (0, 0).
    origin: Vec2,
    /// Side of a cell, world units.
    cell: f32,
    nx: usize,
    ny: usize,
    /// Cells whose centre lies within `clearance` of a sensed static point.
    blocked: Vec<bool>,
    /// R + s_m: how far from a sensed point the robot's centre must stay.
    clearance: f32,
}

impl ObstacleMap {
    /// An empty map of the box `lo`..`hi` for a robot of radius `radius` keeping `clearance`
    /// (R + s_m) to every surface: cells of R/3, larger when the box would need more than
    /// [`MAX_CELLS`].
    pub fn new(lo: Vec2, hi: Vec2, radius: f32, clearance: f32) -> Self {
        let size = (hi - lo).max(Vec2::splat(radius));
        let mut cell = (radius / 3.0).max(f32::MIN_POSITIVE);
        let area_cells = (size.x as f64 / cell as f64) * (size.y as f64 / cell as f64);
        if !area_cells.is_finite() || area_cells > MAX_CELLS as f64 {
            cell = ((size.x as f64 * size.y as f64 / MAX_CELLS as f64).sqrt() as f32) * 1.01;
        }
        let nx = ((size.x / cell).ceil() as usize).clamp(1, MAX_CELLS);
        let ny = ((size.y / cell).ceil() as usize).clamp(1, MAX_CELLS / nx);
        Self {
            origin: lo,
            cell,
            nx,
            ny,
            blocked: vec![false; nx * ny],
            clearance,
        }
    }

    /// An empty map of `world`'s extent, padded by the sensor range (the robot may drive
    /// and sense beyond its obstacles when the world has no bounds), for its robot.
    pub fn for_world(world: &crate::world::World) -> Self {
        let (lo, hi) = world.extent();
        let pad = Vec2::splat(world.planner.max_range.min((hi - lo).max_element()));
        let r = world.robot.radius;
        Self::new(lo - pad, hi + pad, r, r + world.planner.margin(r))
    }

    /// The map after the scans of `displacements` (what the robot remembered at the last).
    pub fn after(world: &crate::world::World, displacements: &[super::Displacement]) -> Self {
        let mut map = Self::for_world(world);
        for d in displacements {
            map.add_scan(&d.scan, &d.movers);
        }
        map
    }

    /// The cells holding a static obstacle point sensed in `displacements` (not inflated):
    /// what the robot remembers, as (lower-left corner, side) for the memory layer, each
    /// cell once.
    pub fn sensed_cells(
        world: &crate::world::World,
        displacements: &[super::Displacement],
    ) -> Vec<(Vec2, f32)> {
        let map = Self::for_world(world);
        let mut hit = vec![false; map.nx * map.ny];
        let mut cells = Vec::new();
        for d in displacements {
            for p in static_hits(&d.scan, &d.movers) {
                if let Some((x, y)) = map.cell_of(p)
                    && !hit[y * map.nx + x]
                {
                    hit[y * map.nx + x] = true;
                    let corner = map.origin + Vec2::new(x as f32, y as f32) * map.cell;
                    cells.push((corner, map.cell));
                }
            }
        }
        cells
    }

    /// Remembers the obstacle points `scan` hit, except those on a moving obstacle (they
    /// will not be there later). Whether a cell became blocked (else a route stays valid).
    pub fn add_scan(&mut self, scan: &Scan, movers: &[SensedMover]) -> bool {
        // Neighbouring rays often hit within a fraction of a cell of each other: such a point
        // adds nothing a cell's resolution can show.
        let close = (self.cell * 0.25).powi(2);
        let mut last: Option<Vec2> = None;
        let mut changed = false;
        for p in static_hits(scan, movers) {
            if last.is_some_and(|q| (q - p).length_squared() < close) {
                continue;
            }
            changed |= self.mark(p);
            last = Some(p);
        }
        changed
    }

    /// Blocks every cell whose centre lies within the clearance of `p`; whether one was free.
    fn mark(&mut self, p: Vec2) -> bool {
        let r = self.clearance;
        if !p.is_finite() {
            return false;
        }
        // Row by row: the cells whose centres lie within r, from the circle's chord.
        let q = (p - self.origin) / self.cell - 0.5;
        let rc = r / self.cell;
        let (y0, y1) = ((q.y - rc).ceil().max(0.0), (q.y + rc).floor());
        if y1 < y0 || y0 >= self.ny as f32 {
            return false;
        }
        let mut changed = false;
        for y in y0 as usize..=(y1 as usize).min(self.ny - 1) {
            let dy = y as f32 - q.y;
            let half = (rc * rc - dy * dy).max(0.0).sqrt();
            let (x0, x1) = ((q.x - half).ceil().max(0.0), (q.x + half).floor());
            if x1 < x0 || x0 >= self.nx as f32 {
                continue;
            }
            let row = y * self.nx;
            for cell in &mut self.blocked[row + x0 as usize..=row + (x1 as usize).min(self.nx - 1)]
            {
                changed |= !*cell;
                *cell = true;
            }
        }
        changed
    }

    /// The cell containing `p`, None outside the grid.
    fn cell_of(&self, p: Vec2) -> Option<(usize, usize)> {
        let q = (p - self.origin) / self.cell;
        (q.x >= 0.0 && q.y >= 0.0 && q.x < self.nx as f32 && q.y < self.ny as f32)
            .then_some((q.x as usize, q.y as usize))
    }

    fn center(&self, x: usize, y: usize) -> Vec2 {
        self.origin + (Vec2::new(x as f32, y as f32) + 0.5) * self.cell
    }

    /// Whether the cell containing `p` is blocked (outside the grid counts as blocked).
    pub fn is_blocked(&self, p: Vec2) -> bool {
        self.cell_of(p)
            .is_none_or(|(x, y)| self.blocked[y * self.nx + x])
    }

    /// The blocked cells, as (lower-left corner, side): what the memory layer draws.
    pub fn blocked_cells(&self) -> impl Iterator<Item = (Vec2, f32)> + '_ {
        let half = Vec2::splat(self.cell * 0.5);
        self.blocked
            .iter()
            .enumerate()
            .filter(|(_, b)| **b)
            .map(move |(i, _)| (self.center(i % self.nx, i / self.nx) - half, self.cell))
    }

    /// d_route to `goal` from every cell: Dijkstra over free cells, 8-connected, from the
    /// goal's cell (free even when blocked: the goal is where the run must end).
    pub fn route(&self, goal: Vec2) -> Route {
        self.route_near(goal, None)
    }

    /// [`Self::route`], settled only as far as a robot at `from.0` needs it: every cell
    /// whose d_route is at most that of `from.0`'s cell plus `from.1` (the farthest a
    /// candidate lies: r_pv) and three cell diagonals; the rest reads as unknown. A trap's route
    /// rarely needs the whole map, and Dijkstra stops there.
    pub fn route_near(&self, goal: Vec2, from: Option<(Vec2, f32)>) -> Route {
        let from_cell = from.and_then(|(p, _)| self.cell_of(p));
        // One diagonal more than `covers` asks: the first cell settled near `from.0` may be
        // a neighbour of its cell.
        let reach = from.map_or(0.0, |(_, r)| r) + 3.0 * self.cell * std::f32::consts::SQRT_2;
        let mut stop = f32::INFINITY;
        let mut dist = vec![f32::INFINITY; self.nx * self.ny];
        let mut heap = BinaryHeap::new();
        if let Some((gx, gy)) = self.cell_of(goal) {
            let i = gy * self.nx + gx;
            dist[i] = (self.center(gx, gy) - goal).length();
            heap.push(SmallestFirst(dist[i], i));
        }
        let diagonal = self.cell * std::f32::consts::SQRT_2;
        while let Some(SmallestFirst(d, i)) = heap.pop() {
            if d > dist[i] {
                continue;
            }
            if d > stop {
                break;
            }
            let (x, y) = ((i % self.nx) as isize, (i / self.nx) as isize);
            if stop.is_infinite()
                && from_cell.is_some_and(|(fx, fy)| {
                    (fx as isize - x).abs() <= 1 && (fy as isize - y).abs() <= 1
                })
            {
                stop = d + reach;
            }
            for (dx, dy) in NEIGHBOURS {
                let (u, v) = (x + dx, y + dy);
                if u < 0 || v < 0 || u >= self.nx as isize || v >= self.ny as isize {
                    continue;
                }
                let j = v as usize * self.nx + u as usize;
                if self.blocked[j] {
                    continue;
                }
                // A diagonal step may not cut a blocked corner.
                if dx != 0
                    && dy != 0
                    && (self.blocked[y as usize * self.nx + u as usize]
                        || self.blocked[v as usize * self.nx + x as usize])
                {
                    continue;
                }
                let step = if dx != 0 && dy != 0 {
                    diagonal
                } else {
                    self.cell
                };
                if d + step < dist[j] {
                    dist[j] = d + step;
                    heap.push(SmallestFirst(dist[j], j));
                }
            }
        }
        // Cells not settled (beyond `stop`) are unknown: their distances are only bounds.
        for d in &mut dist {
            if *d > stop {
                *d = f32::INFINITY;
            }
        }
        let longest = dist
            .iter()
            .copied()
            .filter(|d| d.is_finite())
            .fold(0.0, f32::max);
        Route {
            origin: self.origin,
            cell: self.cell,
            nx: self.nx,
            ny: self.ny,
            dist,
            goal,
            longest,
            settled_to: stop,
        }
    }
}

/// The points `scan` hit that are not on a moving obstacle sensed with it (what a map keeps:
/// a mover will not be there later), in ray order.
fn static_hits<'a>(scan: &'a Scan, movers: &'a [SensedMover]) -> impl Iterator<Item = Vec2> + 'a {
    scan.dp_points()
        .into_iter()
        .enumerate()
        .filter(|(k, _)| scan.is_hit(*k))
        .map(|(_, p)| p)
        .filter(move |p| {
            !movers
                .iter()
                .any(|m| m.shape.distance_to_point(*p) <= 1e-3 * scan.max_range)
        })
}

/// The eight neighbours of a cell.
const NEIGHBOURS: [(isize, isize); 8] = [
    (1, 0),
    (-1, 0),
    (0, 1),
    (0, -1),
    (1, 1),
    (1, -1),
    (-1, 1),
    (-1, -1),
];

/// The map's distance to the goal, d_route, from every cell.
#[derive(Debug, Clone, PartialEq)]
pub struct Route {
    origin: Vec2,
    cell: f32,
    nx: usize,
    ny: usize,
    dist: Vec<f32>,
    goal: Vec2,
    /// The largest finite distance: a point the map cannot route from costs more.
    longest: f32,
    /// Every cell with d_route up to this was settled ([`ObstacleMap::route_near`]; infinite:
    /// the whole map).
    settled_to: f32,
}

impl Route {
    /// d_route at `p`: the smallest (distance of a free cell around p's cell + the straight
    /// line from p to that cell's centre). A point no free cell near it routes from (inside
    /// a blocked region, or where the map has no way to the goal) costs the longest route
    /// plus its straight distance, d^of: worse than any routed point, still finite.
    pub fn distance(&self, p: Vec2) -> f32 {
        let q = (p - self.origin) / self.cell;
        let mut best = f32::INFINITY;
        if q.is_finite() {
            let (cx, cy) = (q.x.floor() as isize, q.y.floor() as isize);
            for y in cy - 1..=cy + 1 {
                for x in cx - 1..=cx + 1 {
                    if x < 0 || y < 0 || x >= self.nx as isize || y >= self.ny as isize {
                        continue;
                    }
                    let d = self.dist[y as usize * self.nx + x as usize];
                    if d.is_finite() {
                        let c = self.origin + (Vec2::new(x as f32, y as f32) + 0.5) * self.cell;
                        best = best.min(d + (p - c).length());
                    }
                }
            }
        }
        if best.is_finite() {
            best
        } else {
            self.longest + self.cell + (p - self.goal).length()
        }
    }

    /// Whether this route serves a robot at `p` whose candidates lie within `reach`: it was
    /// settled beyond every cell they could need.
    pub fn covers(&self, p: Vec2, reach: f32) -> bool {
        if self.settled_to.is_infinite() {
            return true;
        }
        let q = (p - self.origin) / self.cell;
        if !q.is_finite() || q.x < 0.0 || q.y < 0.0 {
            return false;
        }
        let (x, y) = (q.x as usize, q.y as usize);
        x < self.nx
            && y < self.ny
            && self.dist[y * self.nx + x] + reach + 2.0 * self.cell * std::f32::consts::SQRT_2
                <= self.settled_to
    }

    /// Whether the map has a way from `p` to the goal.
    pub fn reaches(&self, p: Vec2) -> bool {
        self.distance(p) <= self.longest + self.cell * 2.0
    }

    /// The route from `p` to the goal as a polyline of cell centres, steepest descent of
    /// d_route (empty when the map has no way from `p`), thinned to at most
    /// [`MAX_ROUTE_POINTS`] points.
    pub fn path_from(&self, p: Vec2) -> Vec<Vec2> {
        let q = (p - self.origin) / self.cell;
        if !q.is_finite() || !self.reaches(p) {
            return Vec::new();
        }
        let clamp = |v: f32, n: usize| (v.floor().max(0.0) as usize).min(n - 1);
        let (mut x, mut y) = (clamp(q.x, self.nx), clamp(q.y, self.ny));
        // Start from the best free cell around p.
        let mut best = (f32::INFINITY, x, y);
        for (dx, dy) in NEIGHBOURS.iter().chain(&[(0, 0)]) {
            let (u, v) = (x as isize + dx, y as isize + dy);
            if u >= 0 && v >= 0 && (u as usize) < self.nx && (v as usize) < self.ny {
                let d = self.dist[v as usize * self.nx + u as usize];
                if d < best.0 {
                    best = (d, u as usize, v as usize);
                }
            }
        }
        (x, y) = (best.1, best.2);
        let mut path = vec![p];
        let cap = self.nx + self.ny + self.dist.len().min(100_000);
        while path.len() < cap {
            let here = self.dist[y * self.nx + x];
            path.push(self.origin + (Vec2::new(x as f32, y as f32) + 0.5) * self.cell);
            let mut next = (here, x, y);
            for (dx, dy) in NEIGHBOURS {
                let (u, v) = (x as isize + dx, y as isize + dy);
                if u >= 0 && v >= 0 && (u as usize) < self.nx && (v as usize) < self.ny {
                    let d = self.dist[v as usize * self.nx + u as usize];
                    if d < next.0 {
                        next = (d, u as usize, v as usize);
                    }
                }
            }
            if next.0 >= here {
                break;
            }
            (x, y) = (next.1, next.2);
        }
        path.push(self.goal);
        // Only where it turns: a steepest descent on a grid runs in straight stretches.
        let mut corners = vec![path[0]];
        for w in path.windows(3) {
            let (a, b) = (w[1] - w[0], w[2] - w[1]);
            if a.perp_dot(b).abs() > 1e-3 * a.length() * b.length() {
                corners.push(w[1]);
            }
        }
        corners.push(*path.last().unwrap_or(&self.goal));
        path = corners;
        if path.len() > MAX_ROUTE_POINTS {
            let every = path.len().div_ceil(MAX_ROUTE_POINTS - 1);
            let last = path.len() - 1;
            path = path
                .iter()
                .enumerate()
                .filter(|(i, _)| i % every == 0 || *i == last)
                .map(|(_, p)| *p)
                .collect();
        }
        path
    }
}

/// Whether a displacement that chose `revisited` after growing r_d `escape_steps` times (of
/// at most `escape_growth`), to `search_radius` (of at most `r_pv`), leaves the robot trapped:
/// the escape rule is spent and still every safe choice is a revisit. Under [`Escape::Map`]
/// the leg then routes through the map.
pub fn trapped(
    escape: Escape,
    revisited: bool,
    escape_steps: u32,
    escape_growth: u32,
    search_radius: f32,
    r_pv: f32,
) -> bool {
    escape == Escape::Map && revisited && (escape_steps >= escape_growth || search_radius >= r_pv)
}

/// Whether a leg that has left from `positions` (in order) for `goal` has stalled: its last
/// places, as many as the half perimeter of the world's `extent` over r_d (what a way round
/// the whole world takes), came no nearer the goal than the nearest place before them. A
/// trap too, one that the revisit penalty hides: every step is to a place not visited yet
/// (round a spiral's corridors and out again, back up the far lane of a wide corridor), so
/// the escape rule is never spent and [`trapped`] never says so, and the robot wanders
/// (generated spirals: 6 of 200 property-test seeds ran out of displacements). Under
/// [`Escape::Map`] the leg then routes through the map.
pub fn stalled(
    escape: Escape,
    positions: &[Vec2],
    goal: Vec2,
    extent: (Vec2, Vec2),
    r_d: f32,
) -> bool {
    let size = extent.1 - extent.0;
    let limit = ((size.x + size.y) / r_d.max(1e-6)).ceil();
    // A leg no longer than the limit cannot have stalled: no need to look for its nearest.
    if escape != Escape::Map || (positions.len() as f32) <= limit {
        return false;
    }
    let nearest = positions
        .iter()
        .enumerate()
        .min_by(|a, b| a.1.distance(goal).total_cmp(&b.1.distance(goal)))
        .map_or(0, |(i, _)| i);
    (positions.len() - 1 - nearest) as f32 >= limit
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_leg_stalls_once_half_the_perimeter_went_by_without_coming_nearer() {
        // A 40 x 20 world, r_d = 4: 15 places after the nearest one.
        let extent = (Vec2::ZERO, Vec2::new(40.0, 20.0));
        let goal = Vec2::new(40.0, 10.0);
        let mut leg = vec![Vec2::new(0.0, 10.0), Vec2::new(30.0, 10.0)];
        let away = |k: usize| Vec2::new(30.0 - k as f32, 10.0);
        leg.extend((1..15).map(away));
        assert!(!stalled(Escape::Map, &leg, goal, extent, 4.0), "14 after");
        leg.push(away(15));
        assert!(stalled(Escape::Map, &leg, goal, extent, 4.0), "15 after");
        assert!(
            !stalled(Escape::Grow, &leg, goal, extent, 4.0),
            "only with the map"
        );
        // Coming nearer than the nearest before starts the count again.
        leg.push(Vec2::new(31.0, 10.0));
        assert!(!stalled(Escape::Map, &leg, goal, extent, 4.0));
        // A place as near as the nearest is no nearer.
        let mut level: Vec<Vec2> = (0..16).map(|_| Vec2::new(30.0, 12.0)).collect();
        level.insert(0, Vec2::new(30.0, 8.0));
        assert!(stalled(Escape::Map, &level, goal, extent, 4.0));
        assert!(!stalled(Escape::Map, &[], goal, extent, 4.0));
    }

    fn walled() -> ObstacleMap {
        // A 30 x 30 box, R = 1.5 (cells of 0.5), a wall x = 15, y in [0, 24] sensed densely.
        let mut m = ObstacleMap::new(Vec2::ZERO, Vec2::splat(30.0), 1.5, 1.6);
        for i in 0..=240 {
            m.mark(Vec2::new(15.0, i as f32 * 0.1));
        }
        m
    }

    #[test]
    fn route_goes_around_what_was_sensed() {
        let m = walled();
        assert!(m.is_blocked(Vec2::new(15.0, 10.0)));
        // Cells of 0.5: the one around x = 16.2 has its centre 1.25 from the wall, within
        // R + s_m = 1.6; the one around x = 17 has it 2.25 away.
        assert!(m.is_blocked(Vec2::new(16.2, 10.0)), "within R + s_m");
        assert!(!m.is_blocked(Vec2::new(17.0, 10.0)));
        let goal = Vec2::new(25.0, 5.0);
        let r = m.route(goal);
        let from = Vec2::new(5.0, 5.0);
        // Around the wall's end at y = 24 (+ 1.6): at least the two straight legs.
        let around =
            (Vec2::new(15.0, 25.6) - from).length() + (goal - Vec2::new(15.0, 25.6)).length();
        let d = r.distance(from);
        // At most the 8-connected grid's bias (octile distance: up to 8 % on each leg here)
        // and the cells it snaps to at the start, the corner and the end.
        assert!(d > around * 0.99 && d < around * 1.15, "{d} vs {around}");
        // Where nothing was sensed, the route is the straight line (within the grid's bias).
        let near = Vec2::new(22.0, 8.0);
        assert!((r.distance(near) - (goal - near).length()).abs() < 0.5);
        let path = r.path_from(from);
        assert_eq!(path.first(), Some(&from));
        assert_eq!(path.last(), Some(&goal));
        assert!(path.iter().all(|p| !m.is_blocked(*p) || *p == from));
        assert!(path.iter().any(|p| p.y > 24.0), "over the wall's end");
        // d_route falls along the path.
        let ds: Vec<f32> = path[1..path.len() - 1]
            .iter()
            .map(|p| r.distance(*p))
            .collect();
        assert!(ds.windows(2).all(|w| w[1] < w[0]), "{ds:?}");
    }

    #[test]
    fn a_route_settled_near_the_robot_agrees_with_the_whole_one_there() {
        let m = walled();
        let goal = Vec2::new(25.0, 5.0);
        let whole = m.route(goal);
        let robot = Vec2::new(20.0, 20.0);
        let near = m.route_near(goal, Some((robot, 4.0)));
        assert!(near.covers(robot, 4.0) && whole.covers(robot, 4.0));
        for i in 0..=40 {
            let a = i as f32 * std::f32::consts::TAU / 40.0;
            let p = robot + Vec2::new(a.cos(), a.sin()) * 4.0 * (i % 4 + 1) as f32 / 4.0;
            assert_eq!(near.distance(p), whole.distance(p), "{p}");
        }
        assert_eq!(near.path_from(robot), whole.path_from(robot));
        // Behind the wall, far from the robot, it was not settled: it costs more than any
        // point the robot's candidates may be at.
        let far = Vec2::new(5.0, 5.0);
        assert!(!near.covers(far, 4.0));
        assert!(near.distance(far) > near.distance(robot) + 4.0);
    }

    #[test]
    fn a_closed_map_costs_more_than_any_route_but_stays_finite() {
        let mut m = ObstacleMap::new(Vec2::ZERO, Vec2::splat(30.0), 1.5, 1.6);
        for i in 0..=300 {
            m.mark(Vec2::new(15.0, i as f32 * 0.1));
        }
        let goal = Vec2::new(25.0, 5.0);
        let r = m.route(goal);
        let cut_off = Vec2::new(5.0, 5.0);
        assert!(!r.reaches(cut_off));
        assert!(r.path_from(cut_off).is_empty());
        let d = r.distance(cut_off);
        assert!(d.is_finite() && d > r.distance(Vec2::new(29.0, 29.0)));
        // Nearer the goal in a straight line still costs less among the unreachable.
        assert!(r.distance(Vec2::new(10.0, 5.0)) < d);
    }

    #[test]
    fn maps_stay_within_their_cell_budget() {
        let m = ObstacleMap::new(Vec2::ZERO, Vec2::splat(1.0e6), 0.01, 0.02);
        assert!(m.nx * m.ny <= MAX_CELLS, "{} x {}", m.nx, m.ny);
        assert!(m.cell >= 1.0e6 / 530.0);
        let tiny = ObstacleMap::new(Vec2::ZERO, Vec2::ZERO, 1.0, 1.0);
        assert!(tiny.nx >= 1 && tiny.ny >= 1);
    }

    #[test]
    fn trapped_only_when_the_escape_rule_is_spent() {
        let t = |e, rev, steps, rd| trapped(e, rev, steps, 3, rd, 9.0);
        assert!(t(Escape::Map, true, 3, 9.0));
        assert!(t(Escape::Map, true, 1, 9.0), "r_d reached r_pv");
        assert!(!t(Escape::Map, true, 2, 6.0), "growth left");
        assert!(!t(Escape::Map, false, 3, 9.0), "a new place was chosen");
        assert!(!t(Escape::Grow, true, 3, 9.0), "the earlier rule alone");
    }
}
