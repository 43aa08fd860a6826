//! The evaluation function F (paper eq. 9-14, read as in DESIGN.md section 4):
//!
//! ```text
//! F_j = d_j^of + alpha/d_j^O + alpha*C_j + B_j
//! ```
//!
//! d^of: distance to the goal (eq. 10). d^O: distance to the nearest obstacle point u^O
//! (eq. 11). alpha = 1 if L > 0 else 0 (eq. 12). C = T if u_j lies within r_d of an earlier
//! position u_R(l), l < m, else 1 (eq. 14). B = +inf if u_j is outside the DP (eq. 13) or if the
//! straight segment u_R -> u_j is unsafe for the robot's body (our addition: the paper leaves
//! the robot's size out), else 0.
//!
//! Safety is answered in O(1) per candidate from a [`SafetyTable`]: for A directions around
//! u_R, the length one may drive keeping the robot disc clear of every sensed surface. The
//! evaluation-field shader reads the same table, so the field and the candidates agree.

use super::memory::Route;
use super::moving::{MoverCheck, Prediction};
use crate::sensing::Scan;
use crate::world::{PlannerParams, Reading, RobotParams};
use glam::Vec2;
use serde::Serialize;

/// The terms of F for one point (eq. 9-14).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Terms {
    /// d^of, distance to the goal (eq. 10).
    pub d_of: f32,
    /// d^O, distance to the nearest obstacle point (eq. 11); infinite when L = 0.
    pub d_o: f32,
    /// alpha/d^O, the repulsion term.
    pub repulsion: f32,
    /// alpha*C, the revisit term (alpha or alpha*T).
    pub revisit: f32,
    /// B: 0 or +inf (eq. 13 plus the body-safety check).
    pub b: f32,
    /// F itself.
    pub f: f32,
    /// Outside the delimiting polygon (one reason for B = inf).
    pub outside_dp: bool,
    /// The segment from u_R would bring the body too close to a sensed surface (the other).
    pub unsafe_path: bool,
    /// Within r_d of an earlier position (C = T).
    pub revisited: bool,
    /// How many earlier positions lie within r_d (C = T * visits when > 0).
    pub visits: u32,
    /// What the space-time check of moving obstacles found ([`super::moving`]):
    /// [`MoverVerdict::Conflict`] is one reason for B = inf.
    pub mover: MoverVerdict,
    /// The smallest predicted gap between the body and a moving obstacle over that motion
    /// (infinite when no mover is near, or when the motion was not checked,
    /// [`MoverVerdict::Unchecked`]), world units. Where B alone found it
    /// ([`super::moving::MoverCheck::deciding`]): below the margin ([`MOVER_MARGIN`] R, a
    /// conflict) a gap the motion comes to (the smallest is at most that), otherwise only
    /// known to be at least the margin. Where an evasion ranked by it: exact for the chosen
    /// one and every one that could have beaten it, for the others a gap below the chosen
    /// one's ([`super::moving::MoverCheck::predict_unless_below`]).
    pub mover_clearance: f32,
    /// How long that motion keeps clear of every mover, s (infinite: always), where the
    /// evasion ranked by it (when nothing was safe), exact as [`Self::mover_clearance`] is;
    /// infinite elsewhere (not looked for).
    pub time_to_contact: f32,
    /// d_route, the distance to the goal through the map of sensed obstacles, when the
    /// displacement routes ([`super::memory`]): F's attraction instead of d^of. Infinite when
    /// it does not (routed, it is always finite; an f32, not an Option: a candidate stays at 52 bytes,
    /// [`crate::world::budget::CANDIDATE_BYTES`]); see [`Self::route`].
    pub d_route: f32,
}

/// What the space-time check of moving obstacles found for one candidate's motion.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub enum MoverVerdict {
    /// No mover is near, or the motion keeps the margin from every predicted one (or the
    /// point is ruled out statically: outside the DP or an unsafe path, nothing to check).
    Clear,
    /// The motion would meet a moving obstacle where it is predicted to be then: B = inf.
    Conflict,
    /// Not checked (yet): the point is statically safe, so its F without the movers is
    /// finite. DPNA checks such candidates in order of F and stops at the first whose motion
    /// keeps clear (DPNA's choice); this one's F is not below that one's, so no mover could
    /// make it win.
    Unchecked,
}

impl Terms {
    /// B = inf because the motion to this point would meet a moving obstacle where it is
    /// predicted to be then ([`MoverVerdict::Conflict`]).
    pub fn moving_conflict(&self) -> bool {
        self.mover == MoverVerdict::Conflict
    }

    /// The terms a classic planner's period records for where its arc ends, `end`: d^of and
    /// d^O to `points` (the rest of F is DPNA's and stays 0; F is d^of).
    pub fn of_motion(end: Vec2, goal: Vec2, points: &[Vec2]) -> Self {
        let d_of = end.distance(goal);
        Terms {
            d_of,
            d_o: points
                .iter()
                .map(|o| o.distance(end))
                .fold(f32::INFINITY, f32::min),
            repulsion: 0.0,
            revisit: 0.0,
            b: 0.0,
            f: d_of,
            outside_dp: false,
            unsafe_path: false,
            revisited: false,
            visits: 0,
            mover: MoverVerdict::Clear,
            mover_clearance: f32::INFINITY,
            time_to_contact: f32::INFINITY,
            d_route: f32::INFINITY,
        }
    }

    /// d_route, when the displacement routes.
    pub fn route(&self) -> Option<f32> {
        self.d_route.is_finite().then_some(self.d_route)
    }

    /// F's attraction term: d_route when routing, else d^of.
    pub fn attraction(&self) -> f32 {
        self.route().unwrap_or(self.d_of)
    }
}

/// For `bins` directions around u_R (bin b centred on world angle b*2pi/bins), the length one
/// can drive straight from u_R keeping the robot's disc clear of the sensed surfaces.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SafetyTable {
    /// A, the number of direction bins.
    pub bins: usize,
    /// Free length per bin (1e30 when nothing constrains it within r_d).
    pub free_len: Vec<f32>,
}

/// The gap a candidate's predicted motion keeps to every moving obstacle, in robot radii.
pub const MOVER_MARGIN: f32 = 0.5;

/// Value stored for "unconstrained" in the safety table (finite so GPUs read it cleanly).
pub const FREE: f32 = 1.0e30;

impl SafetyTable {
    /// A table that constrains nothing (one bin, free): what a classic planner's period
    /// records.
    pub fn unconstrained() -> Self {
        SafetyTable {
            bins: 1,
            free_len: vec![FREE],
        }
    }

    /// Bin of world angle `phi` ([`safety_bin`]).
    pub fn bin(&self, phi: f32) -> usize {
        safety_bin(phi, self.bins)
    }

    /// Whether driving `rho` along world angle `phi` is safe.
    pub fn is_safe(&self, phi: f32, rho: f32) -> bool {
        rho <= self.free_len[self.bin(phi)]
    }
}

/// F for one displacement, ready to evaluate any point.
pub struct Evaluator {
    origin: Vec2,
    goal: Vec2,
    alpha: f32,
    revisit_penalty: f32,
    r_d: f32,
    revisit_radius: f32,
    obstacle_x: Vec<f32>,
    obstacle_y: Vec<f32>,
    near_earlier: Vec<Vec2>,
    theta0: f32,
    /// The DP's vertices relative to u_R ([`crate::sensing::dp_offsets`]).
    dp_offsets: Vec<Vec2>,
    safety: SafetyTable,
    movers: Option<MoverCheck>,
    /// The gap a candidate's motion must keep to every predicted mover: half the robot's
    /// radius (a mover is predicted, not seen, over the displacement).
    mover_margin: f32,
    /// The map's distance to the goal, when the leg routes ([`super::memory`]).
    route: Option<std::sync::Arc<Route>>,
    /// How F is read ([`Reading`]).
    reading: Reading,
    /// The factor of alpha/d^O: 1, or R^2 ([`crate::world::Repulsion`]).
    repulsion_scale: f32,
}

impl Evaluator {
    /// Prepares F for the displacement whose scan is `scan`, with obstacle points `u_o`,
    /// goal `goal`, earlier positions `earlier` and search radius `r_d`.
    pub fn new(
        scan: &Scan,
        u_o: &[Vec2],
        goal: Vec2,
        earlier: &[Vec2],
        params: &PlannerParams,
        robot: &RobotParams,
        r_d: f32,
    ) -> Self {
        let origin = scan.origin;
        // The rays' directions, once for the DP's vertices and the safety table.
        let directions = scan.directions();
        let near_earlier = earlier
            .iter()
            .copied()
            .filter(|q| (*q - origin).length() < r_d + params.search_radius)
            .collect();
        Self {
            origin,
            goal,
            alpha: if u_o.is_empty() { 0.0 } else { 1.0 },
            revisit_penalty: params.revisit_penalty,
            r_d,
            revisit_radius: params.search_radius,
            obstacle_x: u_o.iter().map(|p| p.x).collect(),
            obstacle_y: u_o.iter().map(|p| p.y).collect(),
            near_earlier,
            // As `scan.dp_points()` writes them, less u_R.
            dp_offsets: directions
                .iter()
                .zip(&scan.ranges)
                .map(|(d, s)| (origin + *d * *s) - origin)
                .collect(),
            theta0: scan.theta0,
            safety: safety_table(
                scan,
                &directions,
                robot.radius,
                params.margin(robot.radius),
                r_d,
                true,
            ),
            movers: None,
            mover_margin: MOVER_MARGIN * robot.radius,
            route: None,
            reading: params.reading,
            repulsion_scale: params.repulsion.scale(robot.radius),
        }
    }

    /// The same F with d_route in place of d^of ([`super::memory::Route`]), and a revisit
    /// costing r_d per visit instead of T: d_route has no local minimum to escape, so a visit
    /// only has to outweigh a step along the route (T would throw the robot off it).
    pub fn with_route(mut self, route: Option<std::sync::Arc<Route>>) -> Self {
        if route.is_some() {
            self.revisit_penalty = self.revisit_radius;
        }
        self.route = route;
        self
    }

    /// The route in force, if the displacement routes.
    pub fn route(&self) -> Option<&Route> {
        self.route.as_deref()
    }

    /// The same F, with the space-time check of moving obstacles ([`MoverCheck`]) in B.
    pub fn with_movers(mut self, check: MoverCheck) -> Self {
        self.movers = (!check.is_empty()).then_some(check);
        self
    }

    /// The gap every motion must keep from a predicted mover, cm (B = inf below it).
    pub fn mover_margin(&self) -> f32 {
        self.mover_margin
    }

    /// The mover check in force, if any mover is near.
    pub fn movers(&self) -> Option<&MoverCheck> {
        self.movers.as_ref()
    }

    /// u_R(m).
    pub fn origin(&self) -> Vec2 {
        self.origin
    }

    /// Radius of the candidate disk in force (r_d, grown by the escape rule).
    pub fn search_radius(&self) -> f32 {
        self.r_d
    }

    /// The goal u^of.
    pub fn goal(&self) -> Vec2 {
        self.goal
    }

    /// The safety table (B's body check).
    pub fn into_safety(self) -> SafetyTable {
        self.safety
    }

    /// d^O: distance from `p` to the nearest obstacle point (infinite when L = 0).
    fn nearest_obstacle(&self, p: Vec2) -> f32 {
        #[cfg(target_arch = "x86_64")]
        {
            if std::arch::is_x86_feature_detected!("avx2") {
                // SAFETY: the CPU supports AVX2, checked just above.
                return unsafe { nearest_squared_avx2(&self.obstacle_x, &self.obstacle_y, p) }
                    .sqrt();
            }
        }
        nearest_squared(&self.obstacle_x, &self.obstacle_y, p).sqrt()
    }

    /// Every term of F at point `p` (eq. 9-14).
    pub fn evaluate(&self, p: Vec2) -> Terms {
        let d = p - self.origin;
        self.evaluate_polar(p, d.length(), d.y.atan2(d.x))
    }

    /// [`Self::evaluate`] for a point whose distance `rho` and world angle `phi` from u_R are
    /// already known (the sampler knows them; saves an atan2 per candidate).
    pub fn evaluate_polar(&self, p: Vec2, rho: f32, phi: f32) -> Terms {
        let mut terms = self.evaluate_static(p, rho, phi);
        self.check_movers(p, &mut terms);
        terms
    }

    /// [`Self::evaluate_polar`] without the space-time check of moving obstacles: where a
    /// mover is near and nothing static rules `p` out, the terms are
    /// [`MoverVerdict::Unchecked`] until [`Self::check_movers`] checks them.
    pub fn evaluate_static(&self, p: Vec2, rho: f32, phi: f32) -> Terms {
        let d_of = (p - self.goal).length();
        let d_o = self.nearest_obstacle(p);
        let visits = if p == self.goal {
            0
        } else {
            self.near_earlier
                .iter()
                .filter(|q| (p - **q).length_squared() < self.revisit_radius * self.revisit_radius)
                .count()
        };
        let d_route = self.route.as_ref().map_or(f32::INFINITY, |r| r.distance(p));
        let sum = finite_part(
            if d_route.is_finite() { d_route } else { d_of },
            d_o,
            self.alpha,
            visits,
            self.revisit_penalty,
            self.reading,
            self.repulsion_scale,
        );
        let (outside_dp, unsafe_path) = b_tests(
            &self.dp_offsets,
            self.theta0,
            &self.safety.free_len,
            p - self.origin,
            rho,
            phi,
        );
        // The space-time check only where nothing static rules the point out already.
        let mover = if self.movers.is_some() && !outside_dp && !unsafe_path {
            MoverVerdict::Unchecked
        } else {
            MoverVerdict::Clear
        };
        let b = if blocked(self.reading, outside_dp, unsafe_path, false) {
            f32::INFINITY
        } else {
            0.0
        };
        Terms {
            d_of,
            d_o,
            repulsion: sum.repulsion,
            revisit: sum.revisit,
            b,
            f: sum.value + b,
            outside_dp,
            unsafe_path,
            revisited: visits > 0,
            visits: visits as u32,
            mover,
            mover_clearance: f32::INFINITY,
            time_to_contact: f32::INFINITY,
            d_route,
        }
    }

    /// The space-time check of moving obstacles for terms of `p` that
    /// [`Self::evaluate_static`] left [`MoverVerdict::Unchecked`]: the predicted gap, and
    /// B = inf where the motion comes within the margin of a mover (others are left as
    /// they are).
    pub fn check_movers(&self, p: Vec2, terms: &mut Terms) {
        let Some(check) = &self.movers else {
            return;
        };
        if terms.mover != MoverVerdict::Unchecked {
            return;
        }
        self.take_prediction(check.predict(p), terms);
    }

    /// B and F of `terms` from `predicted`, what the movers' check found of the motion to its
    /// point (exactly, or a gap it comes to below the margin): B = inf where it comes within
    /// the margin of a mover.
    pub fn take_prediction(&self, predicted: Prediction, terms: &mut Terms) {
        terms.mover_clearance = predicted.clearance;
        terms.time_to_contact = predicted.time_to_contact;
        terms.mover = if predicted.clearance < self.mover_margin {
            MoverVerdict::Conflict
        } else {
            MoverVerdict::Clear
        };
        if blocked(
            self.reading,
            terms.outside_dp,
            terms.unsafe_path,
            terms.moving_conflict(),
        ) {
            terms.b = f32::INFINITY;
            terms.f = f32::INFINITY;
        }
    }
}

/// d^O is floored at this before alpha/d^O, so that a point on an obstacle point gives a
/// large finite repulsion, not a division by zero. `shaders/field.wgsl` reads the same value
/// as `D_O_FLOOR` (a test compares them).
pub const D_O_FLOOR: f32 = 1e-4;

/// Whether B = inf under `reading`: outside the DP (eq. 13), or on a motion that meets a
/// predicted moving obstacle; and, in this project's reading only, where the body would touch
/// a sensed surface on the straight way there (the printed B is the DP test alone).
pub fn blocked(reading: Reading, outside_dp: bool, unsafe_path: bool, moving: bool) -> bool {
    outside_dp || moving || (reading == Reading::Sum && unsafe_path)
}

/// F at a point from its terms, under `reading`, with revisit penalty T: the planner's own
/// value when `reading` is the run's, and what the other reading would make of the same
/// candidate (the Teach tab's comparison). Not for a routed displacement (its attraction and
/// penalty are the map's).
pub fn f_under(t: &Terms, reading: Reading, revisit_penalty: f32) -> f32 {
    let alpha = if t.d_o.is_finite() { 1.0 } else { 0.0 };
    let revisit = match reading {
        Reading::Sum if t.visits > 0 => alpha * revisit_penalty * t.visits as f32,
        Reading::Sum => alpha,
        Reading::Paper => 0.0,
    };
    if blocked(reading, t.outside_dp, t.unsafe_path, t.moving_conflict()) {
        f32::INFINITY
    } else {
        t.d_of + t.repulsion + revisit
    }
}

/// The finite part of F at one point (eq. 9 without B), term by term.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FinitePart {
    /// alpha s / d^O, s the repulsion's scale (1, or R^2); 0 when alpha = 0.
    pub repulsion: f32,
    /// alpha C, with C = T visits when visits > 0, else 1 (eq. 14); in the printed reading
    /// alpha B C, which is 0 wherever F is finite (B = 0).
    pub revisit: f32,
    /// d^of + alpha/d^O + alpha C.
    pub value: f32,
}

/// The one scalar F of the CPU (eq. 9-12, 14): from the goal distance `d_of`, the nearest
/// obstacle-point distance `d_o` (infinite when L = 0), alpha, the number of earlier positions
/// within the revisit radius, T, the reading, and the repulsion's scale `repulsion_scale`
/// (1 as printed, R^2 for [`crate::world::Repulsion::Scaled`]). [`Evaluator`] and the field's CPU mirror
/// (`render::field::evaluate`) both call it; `shaders/field.wgsl` writes the same sum.
pub fn finite_part(
    d_of: f32,
    d_o: f32,
    alpha: f32,
    visits: usize,
    revisit_penalty: f32,
    reading: Reading,
    repulsion_scale: f32,
) -> FinitePart {
    let repulsion = if alpha > 0.0 {
        alpha * repulsion_scale / d_o.max(D_O_FLOOR)
    } else {
        0.0
    };
    let revisit = match reading {
        Reading::Sum => {
            let c = if visits > 0 {
                revisit_penalty * visits as f32
            } else {
                1.0
            };
            alpha * c
        }
        // alpha B C with B = 0: F's finite part has no revisit term.
        Reading::Paper => 0.0,
    };
    FinitePart {
        repulsion,
        revisit,
        value: d_of + repulsion + revisit,
    }
}

/// Safety bin of world angle `phi` in a table of `bins` directions: `round(phi / (2 pi / A))
/// mod A` (bin b centred on world angle `b 2 pi / A`), as `shaders/field.wgsl` computes it.
pub fn safety_bin(phi: f32, bins: usize) -> usize {
    let step = std::f32::consts::TAU / bins as f32;
    ((phi / step).round() as i64).rem_euclid(bins as i64) as usize
}

/// B's two tests for the point `u_R + d` at distance `rho` and world angle `phi` from u_R
/// (eq. 13 and the body check): `(outside the DP whose vertices relative to u_R are
/// dp_offsets, unsafe by the table free_len)`. No rays means outside, no table unsafe, as in
/// the shader.
pub fn b_tests(
    dp_offsets: &[Vec2],
    theta0: f32,
    free_len: &[f32],
    d: Vec2,
    rho: f32,
    phi: f32,
) -> (bool, bool) {
    let outside_dp = !crate::sensing::dp_contains(dp_offsets, theta0, d, phi);
    let unsafe_path = free_len.is_empty() || rho > free_len[safety_bin(phi, free_len.len())];
    (outside_dp, unsafe_path)
}

/// Smallest squared distance from `p` to the points `(xs[i], ys[i])` (infinite when empty).
///
/// Eight independent lanes so the compiler keeps them in SIMD registers.
#[inline(always)]
fn nearest_squared(xs: &[f32], ys: &[f32], p: Vec2) -> f32 {
    const LANES: usize = 8;
    let mut lanes = [f32::INFINITY; LANES];
    let cx = xs.chunks_exact(LANES);
    let cy = ys.chunks_exact(LANES);
    let (rest_x, rest_y) = (cx.remainder(), cy.remainder());
    for (bx, by) in cx.zip(cy) {
        for l in 0..LANES {
            let dx = bx[l] - p.x;
            let dy = by[l] - p.y;
            let d2 = dx * dx + dy * dy;
            lanes[l] = if d2 < lanes[l] { d2 } else { lanes[l] };
        }
    }
    let mut best = lanes.iter().copied().fold(f32::INFINITY, f32::min);
    for (x, y) in rest_x.iter().zip(rest_y) {
        let dx = x - p.x;
        let dy = y - p.y;
        best = best.min(dx * dx + dy * dy);
    }
    best
}

/// [`nearest_squared`] compiled for AVX2 (8 floats per instruction).
///
/// # Safety
/// The CPU must support AVX2.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn nearest_squared_avx2(xs: &[f32], ys: &[f32], p: Vec2) -> f32 {
    nearest_squared(xs, ys, p)
}

/// Builds the safety table of one scan.
///
/// What the scan proves free: along each ray k, the segment up to s_k. Between two neighbouring
/// rays (a wedge), an obstacle may reach nearer than either hit only with a corner poking in
/// between them. So the free region is taken as the star of wedges, wedge k spanning rays k and
/// k+1 out to `r_k = min(s_k, s_k+1)`, with a corner allowance of `2 r_k gamma`, which covers
/// any corner of 53 degrees or more (a corner of angle theta between two rays at distance d sits
/// at most `d gamma cot(theta/2)` nearer than the hits on its faces). A wedge whose rays saw
/// nothing is bounded at d_max: the robot's body stays inside what was seen.
///
/// The boundary of that star is made of arcs (each wedge at its radius) and radial steps (along
/// ray k+1, between the radii of wedges k and k+1). The disc of radius
/// `c = R + allowance + slack + margin` must stay clear of it; both pieces are handled exactly:
/// inside an arc's angular span the first contact is at `r - c`; a radial step is a capsule of
/// radius c around a segment pointing away from u_R, hit first by its side or its near end
/// (its far end never comes first). The margin is soft (never more than a quarter margin nearer
/// than the robot already is), and a slack of `r_d sin(delta/2)` covers every direction inside
/// a bin of width delta.
///
/// `ray_dirs` are the scan's ray directions ([`Scan::directions`]); `skip_held`: leave out the
/// geometry of a bin that the arcs hold below what a radial step could give it (exact; the
/// tests compare it with `false`).
fn safety_table(
    scan: &Scan,
    ray_dirs: &[Vec2],
    radius: f32,
    margin: f32,
    r_d: f32,
    skip_held: bool,
) -> SafetyTable {
    let k = scan.len();
    let bins = k.max(360);
    let delta = std::f32::consts::TAU / bins as f32;
    let slack = r_d * (delta * 0.5).sin();
    let mut free_len = vec![FREE; bins];
    let gamma = scan.gamma;
    let bin_dirs = bin_directions(bins, delta);
    // Required clearance for boundary at distance `dist` (soft margin, never more than we have).
    let clearance = |dist: f32| {
        let hard = radius + 2.0 * dist * gamma + slack;
        let soft = hard + margin;
        (soft.min(dist - 0.25 * margin)).max(hard.min(dist))
    };
    // Bin index range (unwrapped) whose centres lie within [a, b] (radians, a <= b).
    let bin_range = |a: f32, b: f32| ((a / delta).ceil() as i64, (b / delta).floor() as i64);
    let wedge_radii: Vec<f32> = (0..k)
        .map(|w| scan.ranges[w].min(scan.ranges[(w + 1) % k]))
        .collect();
    let wedge_radius = |w: usize| wedge_radii[w];

    for w in 0..k {
        let r = wedge_radius(w);
        let a0 = scan.theta0 + w as f32 * gamma;
        // The arc: first contact at r - c for every bin inside the wedge's span.
        let c = clearance(r);
        let t_arc = (r - c).max(0.0);
        if t_arc <= r_d {
            let (first, last) = bin_range(a0, a0 + gamma);
            for b in bins_from_to(first, last, bins) {
                free_len[b] = free_len[b].min(t_arc);
            }
        }
    }
    // Then the radial steps (the table is the least over every piece, in any order): no
    // direction meets a step's capsule nearer than lo - c, so a bin the arcs already hold
    // below that (less a rounding allowance) is left as it is, without its geometry.
    for w in 0..k {
        let a0 = scan.theta0 + w as f32 * gamma;
        let r = wedge_radius(w);
        // The radial step along ray w+1, from the nearer wedge radius to the farther.
        let next = wedge_radius((w + 1) % k);
        let lo = r.min(next);
        let hi = r.max(next);
        let c = clearance(lo);
        if lo - c > r_d {
            continue;
        }
        let u = ray_dirs[(w + 1) % k];
        let mut half_width = if lo > c {
            (c / lo).asin()
        } else {
            std::f32::consts::FRAC_PI_2
        };
        if lo > c && (lo * lo - c * c).sqrt() > r_d {
            // The tangent point lies beyond r_d: only directions whose first r_d of travel end
            // within c of the near end can matter.
            let cos_min = (lo * lo + r_d * r_d - c * c) / (2.0 * lo * r_d);
            if cos_min >= 1.0 {
                continue;
            }
            half_width = half_width.min(cos_min.max(-1.0).acos());
        }
        let beta = a0 + gamma;
        let first = ((beta - half_width) / delta).floor() as i64;
        let last = ((beta + half_width) / delta).ceil() as i64;
        let beyond = if skip_held {
            lo - c - (1e-4 * (lo + c) + 1e-6)
        } else {
            f32::NEG_INFINITY
        };
        for b in bins_from_to(first, last, bins) {
            if free_len[b] <= beyond {
                continue;
            }
            let v = bin_dirs[b];
            let cos = v.dot(u);
            if cos <= 0.0 {
                continue;
            }
            let sin = v.perp_dot(u).abs();
            // Near end: the circle of radius c around lo*u.
            let perp0 = lo * sin;
            let mut t0 = FREE;
            if perp0 < c {
                t0 = (lo * cos - (c * c - perp0 * perp0).sqrt()).max(0.0);
            }
            // Side: distance t*sin = c while the projection t*cos lies within [lo, hi].
            if sin > 0.0 {
                let t_side = c / sin;
                let along = t_side * cos;
                if along >= lo && along <= hi {
                    t0 = t0.min(t_side);
                }
            }
            if t0 < free_len[b] {
                free_len[b] = t0;
            }
        }
    }
    SafetyTable { bins, free_len }
}

/// The unit directions of a table's `bins` bins of width `delta` (what
/// [`crate::sensing::unit_circle`] gives from 0), made once per thread for each size (every
/// table of a run has the same).
fn bin_directions(bins: usize, delta: f32) -> std::rc::Rc<Vec<Vec2>> {
    thread_local! {
        static CACHE: std::cell::RefCell<Option<(usize, std::rc::Rc<Vec<Vec2>>)>> =
            const { std::cell::RefCell::new(None) };
    }
    CACHE.with_borrow_mut(|cache| match cache {
        Some((n, dirs)) if *n == bins => dirs.clone(),
        _ => {
            let dirs = std::rc::Rc::new(crate::sensing::unit_circle(0.0, delta as f64, bins));
            *cache = Some((bins, dirs.clone()));
            dirs
        }
    })
}

/// The bins `first..=last` of a table of `bins` (unwrapped indices, taken mod `bins`), one
/// division for the first and a wrap for the others.
fn bins_from_to(first: i64, last: i64, bins: usize) -> impl Iterator<Item = usize> {
    let start = first.rem_euclid(bins as i64) as usize;
    let count = (last - first + 1).max(0) as usize;
    (0..count).scan(start, move |b, _| {
        let here = *b;
        *b = if here + 1 == bins { 0 } else { here + 1 };
        Some(here)
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn terms_add_up_and_follow_the_paper() {
        // A wall at distance 3 straight ahead (rays within +-20 degrees of +x).
        let k = 72;
        let ranges: Vec<f32> = (0..k)
            .map(|i| {
                let a = i as f32 * 5.0f32.to_radians();
                if a.cos() > 20.0f32.to_radians().cos() {
                    3.0 / a.cos()
                } else {
                    10.0
                }
            })
            .collect();
        let scan = Scan::around_origin(ranges);
        let u_o = scan.obstacle_points(9.0);
        let robot = RobotParams {
            radius: 0.5,
            ..Default::default()
        };
        let params = PlannerParams {
            search_radius: 2.0,
            ..Default::default()
        };
        let earlier = [Vec2::new(-2.0, 0.0)];
        let e = Evaluator::new(
            &scan,
            &u_o,
            Vec2::new(10.0, 0.0),
            &earlier,
            &params,
            &robot,
            2.0,
        );
        // Free point up and to the right: F = d_of + 1/d_O + 1.
        let p = Vec2::new(0.5, 1.5);
        let t = e.evaluate(p);
        assert_eq!(t.b, 0.0);
        assert!(!t.revisited);
        assert!((t.f - (t.d_of + 1.0 / t.d_o + 1.0)).abs() < 1e-4);
        assert!((t.d_of - (p - Vec2::new(10.0, 0.0)).length()).abs() < 1e-5);
        // Behind the robot, near the earlier position: C = T.
        let back = e.evaluate(Vec2::new(-1.5, 0.0));
        assert!(back.revisited);
        assert_eq!(back.revisit, params.revisit_penalty);
        // Into the wall's safety zone: 2.8 ahead, the disc of radius 0.5 would touch the wall.
        let wall = e.evaluate(Vec2::new(2.8, 0.0));
        assert!(wall.unsafe_path && wall.b.is_infinite() && wall.f.is_infinite());
        // Beyond the wall: outside the DP.
        let beyond = Evaluator::new(&scan, &u_o, Vec2::new(10.0, 0.0), &[], &params, &robot, 5.0)
            .evaluate(Vec2::new(3.5, 0.0));
        assert!(beyond.outside_dp);
    }

    #[test]
    fn the_table_is_the_same_with_the_held_bins_left_out() {
        // Random scans of walls and gaps at every distance (some within the clearance),
        // headings, resolutions, radii, margins and r_d.
        let mut rng = crate::rng::Rng::new(7, 0);
        let mut constrained = 0;
        for case in 0..300 {
            let k = [72, 360, 500][case % 3];
            let mut range = 5.0;
            let ranges: Vec<f32> = (0..k)
                .map(|_| {
                    if rng.next_f32() < 0.08 {
                        range = 0.3 + 9.7 * rng.next_f32();
                    }
                    (range + 0.05 * rng.next_f32()).min(10.0)
                })
                .collect();
            let mut scan = Scan::around_origin(ranges);
            scan.theta0 = (rng.next_f32() - 0.5) * 20.0;
            let radius = 0.5 + 2.5 * rng.next_f32();
            let margin = radius * rng.next_f32();
            let r_d = 2.0 + 9.0 * rng.next_f32();
            let dirs = scan.directions();
            let pruned = safety_table(&scan, &dirs, radius, margin, r_d, true);
            let full = safety_table(&scan, &dirs, radius, margin, r_d, false);
            assert_eq!(pruned, full, "case {case}");
            constrained += (pruned.free_len.iter().filter(|&&f| f < FREE).count() > 0) as usize;
        }
        assert!(constrained > 250, "{constrained} tables constrain anything");
    }

    #[test]
    fn no_obstacles_means_pure_attraction() {
        let scan = Scan::around_origin(vec![10.0; 36]);
        let e = Evaluator::new(
            &scan,
            &[],
            Vec2::new(5.0, 5.0),
            &[Vec2::new(0.5, 0.5)],
            &PlannerParams::default(),
            &RobotParams::default(),
            4.0,
        );
        let t = e.evaluate(Vec2::new(1.0, 1.0));
        assert_eq!(t.repulsion, 0.0);
        assert_eq!(t.revisit, 0.0, "alpha = 0 switches C off (eq. 9, 12)");
        assert!((t.f - t.d_of).abs() < 1e-6);
    }

    #[test]
    fn the_revisit_term_counts_every_earlier_position_within_r_d_but_never_at_the_goal() {
        // A wall ahead so that alpha = 1; three earlier positions, two within r_d = 2 of the
        // probe point (-1, 0), one farther.
        let k = 72;
        let ranges: Vec<f32> = (0..k).map(|i| if i == 0 { 5.0 } else { 10.0 }).collect();
        let scan = Scan::around_origin(ranges);
        let u_o = scan.obstacle_points(9.0);
        assert!(!u_o.is_empty());
        let params = PlannerParams {
            search_radius: 2.0,
            revisit_penalty: 7.0,
            ..Default::default()
        };
        let earlier = [
            Vec2::new(-1.5, 0.0),
            Vec2::new(-1.0, 1.5),
            Vec2::new(-4.0, 0.0),
        ];
        let goal = Vec2::new(-1.2, 0.1);
        let e = Evaluator::new(
            &scan,
            &u_o,
            goal,
            &earlier,
            &params,
            &RobotParams::default(),
            2.0,
        );
        let t = e.evaluate(Vec2::new(-1.0, 0.0));
        assert_eq!(t.visits, 2);
        assert!(t.revisited);
        assert_eq!(t.revisit, 7.0 * 2.0, "alpha C = 1 * T * visits");
        assert!((t.f - (t.d_of + 1.0 / t.d_o + 14.0)).abs() < 1e-4);
        // Not revisited: C = 1.
        let fresh = e.evaluate(Vec2::new(1.0, 1.0));
        assert_eq!((fresh.visits, fresh.revisit), (0, 1.0));
        // The goal, though within r_d of two earlier positions, is never a revisit.
        let g = e.evaluate(goal);
        assert_eq!((g.visits, g.revisited, g.revisit), (0, false, 1.0));
    }
}
