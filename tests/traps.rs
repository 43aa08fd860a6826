//! Traps with a way out (issue 18): generated nested U traps of 2 and 3 levels, square
//! spirals with the goal inside, combs of dead-end slots and small mazes, each checked
//! solvable for the robot's disc plus a margin by a grid search here (independent geometry of
//! tests/common), must be escaped with the default settings: the goal reached within a
//! displacement budget that grows with the world's size, with no contact.

mod common;

use dpna::planner::PlannerKind;
use proptest::prelude::*;
use std::collections::VecDeque;
use std::fmt::Write as _;

/// Wall thickness, cm.
const WALL: f64 = 2.0;
/// The Khepera II's radius (the default robot), cm.
const R: f64 = 2.75;

/// A small seeded generator (the test's own, so worlds depend on proptest's seed only).
struct Lcg(u64);

impl Lcg {
    fn next(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }

    fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.next()
    }

    fn below(&mut self, n: usize) -> usize {
        ((self.next() * n as f64) as usize).min(n - 1)
    }
}

/// A generated world: its box, start, goal and wall rectangles.
#[derive(Debug, Clone)]
struct Trap {
    kind: &'static str,
    size: (f64, f64),
    start: (f64, f64),
    goal: (f64, f64),
    walls: Vec<[f64; 4]>,
}

impl Trap {
    fn toml(&self, max_displacements: usize) -> String {
        let mut s = format!(
            "name = \"generated {}\"\nunits = \"cm\"\nbounds = {{ min = [0.0, 0.0], max = [{}, {}] }}\n\
             start = {{ position = [{}, {}], heading_deg = 0.0 }}\ngoal = [{}, {}]\n\n\
             [planner]\nmax_displacements = {max_displacements}\n\n",
            self.kind,
            self.size.0,
            self.size.1,
            self.start.0,
            self.start.1,
            self.goal.0,
            self.goal.1
        );
        for w in &self.walls {
            let _ = writeln!(
                s,
                "[[obstacles]]\nrect = {{ min = [{}, {}], max = [{}, {}] }}",
                w[0], w[1], w[2], w[3]
            );
        }
        s
    }
}

/// U traps inside each other, all open towards the start, the goal behind the outermost.
fn nested(levels: usize, g: &mut Lcg) -> Trap {
    let gap = g.range(9.0, 13.0);
    let inner_half = g.range(8.0, 11.0);
    let inner_depth = g.range(15.0, 22.0);
    let step = gap + WALL;
    let outer_half = inner_half + (levels - 1) as f64 * step + WALL;
    let height = 2.0 * outer_half + 2.0 * g.range(14.0, 20.0);
    let cy = height / 2.0;
    let x_front = 22.0;
    // Level 0 is the outermost: its arms start at x_front, inner ones deeper.
    let outer_back = x_front + inner_depth + (levels - 1) as f64 * (2.0 * step);
    let mut walls = Vec::new();
    for i in 0..levels {
        let half = inner_half + (levels - 1 - i) as f64 * step;
        let front = x_front + i as f64 * step;
        let back = outer_back - i as f64 * step;
        walls.push([front, cy + half, back + WALL, cy + half + WALL]);
        walls.push([front, cy - half - WALL, back + WALL, cy - half]);
        walls.push([back, cy - half, back + WALL, cy + half]);
    }
    let width = outer_back + WALL + g.range(14.0, 22.0);
    Trap {
        kind: if levels == 2 {
            "nested U x2"
        } else {
            "nested U x3"
        },
        size: (width, height),
        start: (8.0, cy + g.range(-3.0, 3.0)),
        goal: (width - 7.0, cy + g.range(-3.0, 3.0)),
        walls,
    }
}

/// A square spiral wall around the goal; the robot starts outside.
fn spiral(g: &mut Lcg) -> Trap {
    let c = g.range(11.0, 14.0);
    let segments = 6 + g.below(3);
    let (mut x, mut y) = (0.0f64, 0.0f64);
    let mut pts = vec![(x, y)];
    for k in 0..segments {
        let len = ((k / 2) + 1) as f64 * c;
        match k % 4 {
            0 => x += len,
            1 => y += len,
            2 => x -= len,
            _ => y -= len,
        }
        pts.push((x, y));
    }
    let (lo_x, lo_y) = pts
        .iter()
        .fold((f64::MAX, f64::MAX), |a, p| (a.0.min(p.0), a.1.min(p.1)));
    let (hi_x, hi_y) = pts
        .iter()
        .fold((f64::MIN, f64::MIN), |a, p| (a.0.max(p.0), a.1.max(p.1)));
    let pad = 16.0;
    let (ox, oy) = (pad - lo_x, pad - lo_y);
    let h = WALL / 2.0;
    let walls = pts
        .windows(2)
        .map(|w| {
            let (a, b) = ((w[0].0 + ox, w[0].1 + oy), (w[1].0 + ox, w[1].1 + oy));
            [
                a.0.min(b.0) - h,
                a.1.min(b.1) - h,
                a.0.max(b.0) + h,
                a.1.max(b.1) + h,
            ]
        })
        .collect();
    let size = (hi_x - lo_x + 2.0 * pad, hi_y - lo_y + 2.0 * pad);
    Trap {
        kind: "spiral",
        size,
        start: (6.0, 6.0),
        goal: (ox + c / 2.0, oy + c / 2.0),
        walls,
    }
}

/// A wall across the way with dead-end slots facing the start; a way round at one end.
fn comb(g: &mut Lcg) -> Trap {
    let slots = 3 + g.below(4);
    let slot = g.range(9.0, 13.0);
    let depth = g.range(10.0, 20.0);
    let height = slots as f64 * (slot + WALL) + WALL + 24.0;
    let x_wall = 26.0 + depth;
    let mut walls = vec![[x_wall, 0.0, x_wall + WALL, height - 20.0]];
    for i in 0..=slots {
        let y = 4.0 + i as f64 * (slot + WALL);
        walls.push([x_wall - depth, y, x_wall, y + WALL]);
    }
    let width = x_wall + WALL + 24.0;
    let mid = 4.0 + (slots as f64 / 2.0) * (slot + WALL);
    Trap {
        kind: "comb",
        size: (width, height),
        start: (7.0, mid),
        goal: (width - 8.0, mid),
        walls,
    }
}

/// A depth-first maze of n x n cells, start and goal in opposite corners.
fn maze(g: &mut Lcg) -> Trap {
    let n = 3 + g.below(2);
    let c = g.range(13.0, 16.0);
    // Open passages: right[x][y] between (x, y) and (x + 1, y), up[x][y] to (x, y + 1).
    let mut right = vec![vec![false; n]; n];
    let mut up = vec![vec![false; n]; n];
    let mut seen = vec![vec![false; n]; n];
    let mut stack = vec![(0usize, 0usize)];
    seen[0][0] = true;
    while let Some(&(x, y)) = stack.last() {
        let mut next = Vec::new();
        if x + 1 < n && !seen[x + 1][y] {
            next.push((x + 1, y));
        }
        if x > 0 && !seen[x - 1][y] {
            next.push((x - 1, y));
        }
        if y + 1 < n && !seen[x][y + 1] {
            next.push((x, y + 1));
        }
        if y > 0 && !seen[x][y - 1] {
            next.push((x, y - 1));
        }
        if next.is_empty() {
            stack.pop();
            continue;
        }
        let (u, v) = next[g.below(next.len())];
        match (u as isize - x as isize, v as isize - y as isize) {
            (1, 0) => right[x][y] = true,
            (-1, 0) => right[u][v] = true,
            (0, 1) => up[x][y] = true,
            _ => up[u][v] = true,
        }
        seen[u][v] = true;
        stack.push((u, v));
    }
    let h = WALL / 2.0;
    let mut walls = Vec::new();
    for x in 0..n {
        for y in 0..n {
            let (x0, y0) = (x as f64 * c, y as f64 * c);
            if x + 1 < n && !right[x][y] {
                walls.push([x0 + c - h, y0 - h, x0 + c + h, y0 + c + h]);
            }
            if y + 1 < n && !up[x][y] {
                walls.push([x0 - h, y0 + c - h, x0 + c + h, y0 + c + h]);
            }
        }
    }
    let size = n as f64 * c;
    // Keep the generated walls inside the bounds.
    for w in &mut walls {
        w[0] = w[0].max(0.0);
        w[1] = w[1].max(0.0);
        w[2] = w[2].min(size);
        w[3] = w[3].min(size);
    }
    Trap {
        kind: "maze",
        size: (size, size),
        start: (c / 2.0, c / 2.0),
        goal: (size - c / 2.0, size - c / 2.0),
        walls,
    }
}

/// Whether a disc of the robot's radius plus `margin` can get from start to goal: a
/// breadth-first search over a 0.5 cm grid of the places where it fits.
fn solvable(world: &dpna::world::World, trap: &Trap, margin: f64) -> bool {
    let h = 0.5;
    let (nx, ny) = ((trap.size.0 / h) as usize, (trap.size.1 / h) as usize);
    let fits = |i: usize, j: usize| {
        let (x, y) = ((i as f64 + 0.5) * h, (j as f64 + 0.5) * h);
        common::clearance(world, x, y, 0.0) >= margin
    };
    let cell = |p: (f64, f64)| {
        (
            ((p.0 / h) as usize).min(nx - 1),
            ((p.1 / h) as usize).min(ny - 1),
        )
    };
    let (s, g) = (cell(trap.start), cell(trap.goal));
    if !fits(s.0, s.1) || !fits(g.0, g.1) {
        return false;
    }
    let mut seen = vec![false; nx * ny];
    let mut queue = VecDeque::from([s]);
    seen[s.1 * nx + s.0] = true;
    while let Some((i, j)) = queue.pop_front() {
        if (i, j) == g {
            return true;
        }
        for (di, dj) in [(1isize, 0isize), (-1, 0), (0, 1), (0, -1)] {
            let (u, v) = (i as isize + di, j as isize + dj);
            if u < 0 || v < 0 || u >= nx as isize || v >= ny as isize {
                continue;
            }
            let (u, v) = (u as usize, v as usize);
            if !seen[v * nx + u] && fits(u, v) {
                seen[v * nx + u] = true;
                queue.push_back((u, v));
            }
        }
    }
    false
}

/// The displacement budget of a world: 6 displacements per r_d of its half perimeter (twice
/// what the longest generated run took when this was written: 157 of 653 at 12).
fn budget(trap: &Trap) -> usize {
    (6.0 * (trap.size.0 + trap.size.1) / 4.0).ceil() as usize
}

fn generate(kind: usize, seed: u64) -> Trap {
    let mut g = Lcg(seed ^ 0x9e37_79b9_7f4a_7c15);
    match kind {
        0 => nested(2, &mut g),
        1 => nested(3, &mut g),
        2 => spiral(&mut g),
        3 => comb(&mut g),
        _ => maze(&mut g),
    }
}

fn check(trap: &Trap) -> Result<(), TestCaseError> {
    let m_max = budget(trap);
    let text = trap.toml(m_max);
    let world = dpna::world::parse_world(&text, "generated")
        .map_err(|e| TestCaseError::fail(format!("{e}\n{text}")))?;
    prop_assume!(solvable(&world, trap, 0.1 * R));
    let run = dpna::sim::simulate(&world, PlannerKind::Dpna);
    let clearance = common::run_min_clearance(&run);
    prop_assert!(
        clearance >= 0.0,
        "{}: contact ({clearance})\n{text}",
        trap.kind
    );
    prop_assert_eq!(
        run.status,
        dpna::sim::RunStatus::Reached,
        "{}: M = {} of {}, ended {} cm from the goal\n{}",
        trap.kind,
        run.displacement_count(),
        m_max,
        dpna::metrics::final_goal_distance(&run),
        text
    );
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig { max_shrink_iters: 0, ..common::proptest_config(20) })]

    /// Every generated trap world with a way out is escaped, without a contact.
    #[test]
    fn trap_worlds_with_a_way_out_are_escaped(kind in 0usize..5, seed in any::<u64>()) {
        check(&generate(kind, seed))?;
    }
}

/// One of each kind, always (proptest picks kinds at random).
#[test]
fn one_world_of_each_kind_is_escaped() {
    for kind in 0..5 {
        let trap = generate(kind, 7);
        let world = dpna::world::parse_world(&trap.toml(budget(&trap)), "generated").unwrap();
        assert!(
            solvable(&world, &trap, 0.1 * R),
            "{} must be solvable",
            trap.kind
        );
        check(&trap).unwrap_or_else(|e| panic!("{e}"));
    }
}

/// Found by the property above with random seeds (2026-12-25: 6 of 200 seeds, all spirals): a
/// spiral the robot wound into, met the wall round the goal's innermost turn, went back up
/// the corridor's far lane (new places, so never trapped by the revisit test) and wound out
/// again, 260 displacements and 37 cm from the goal. Since a leg that comes no nearer the goal
/// for a way round the world routes through the map (`planner::memory::stalled`), it is
/// reached.
#[test]
fn a_spiral_the_robot_winds_out_of_again_is_escaped() {
    let trap = generate(2, 4_330_521_524_999_233_137);
    check(&trap).unwrap_or_else(|e| panic!("{e}"));
}

/// The checker itself: a U trap with its mouth closed has no way out.
#[test]
fn a_closed_trap_is_not_solvable() {
    let mut g = Lcg(1);
    let mut trap = nested(2, &mut g);
    let (w, h) = trap.size;
    // A wall from top to bottom in front of the goal.
    trap.walls.push([w - 14.0, 0.0, w - 12.0, h]);
    let world = dpna::world::parse_world(&trap.toml(100), "closed").unwrap();
    assert!(!solvable(&world, &trap, 0.1 * R));
}
