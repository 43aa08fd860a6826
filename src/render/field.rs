//! Evaluation-field layer: the planner's evaluation function F drawn per pixel by
//! `shaders/field.wgsl` over the search disk (or a world rectangle).
//!
//! Inputs (all world frame, radians):
//! - [`FieldParams`]: robot `u_R`, goal, `r_d`, `T`, `alpha`, scan angle `theta0`, colour range,
//!   iso-line spacing, opacity;
//! - [`FieldInputs`]: obstacle points `u^O` (L), earlier positions `u_R(l), l < m`, the DP
//!   ranges `s_k` (K rays, ray k at `theta0 + k*gamma`, `gamma = 2*pi/K`) and the safety table
//!   `free_len` (A bins, bin b centred on world angle `b*2*pi/A`; a point at distance rho in
//!   that direction is safe iff `rho <= free_len[b]`).
//!
//! [`evaluate`] is the CPU mirror of the shader (same formula), for tests and for colouring
//! candidates consistently with the field.
//!
//! The shader does not loop over every `u^O` and every earlier position per pixel: a
//! [`FieldGrid`] built on the CPU lists, per cell of the drawn region, only the obstacle points
//! that can be nearest to some point of the cell and the earlier positions within the revisit
//! radius of it. Both lists are exact (no approximation of F), and short.

use crate::planner::eval::{b_tests, finite_part};
use glam::Vec2;

/// Scalar parameters of the field (see the module docs).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FieldParams {
    /// Robot position `u_R`, world.
    pub robot: Vec2,
    /// Goal `u_of`, world.
    pub goal: Vec2,
    /// Radius of the drawn disk: the candidate disk in force (r_d, grown by the planner's
    /// escape rule), world units.
    pub r_d: f32,
    /// Radius of the revisit penalty around each earlier position (the configured r_d).
    pub revisit_radius: f32,
    /// Revisit penalty `T` (once per earlier position within `revisit_radius`).
    pub revisit_penalty: f32,
    /// `alpha`: 1 if there are obstacle points (L > 0), else 0.
    pub alpha: f32,
    /// World angle of scan ray 0, radians.
    pub theta0: f32,
    /// F values mapped to the two ends of the colour map.
    pub f_range: [f32; 2],
    /// F units between iso-lines; 0 disables them.
    pub iso_spacing: f32,
    /// Opacity of the layer, `0..=1`.
    pub opacity: f32,
    /// How F is read (the printed reading has no revisit term and no body check).
    pub reading: crate::world::Reading,
    /// The factor of alpha/d^O: 1, or R^2 ([`crate::world::Repulsion`]).
    pub repulsion_scale: f32,
}

/// Array inputs of the field. Empty arrays are allowed (a dummy element is bound).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct FieldInputs {
    /// Obstacle points `u^O`, world.
    pub obstacles: Vec<Vec2>,
    /// Earlier robot positions `u_R(0..m)`, world.
    pub earlier: Vec<Vec2>,
    /// DP ranges `s_k`, K of them, world units.
    pub ranges: Vec<f32>,
    /// Safety table: free length per direction bin, A of them, world units.
    pub free_len: Vec<f32>,
}

/// Where the field is drawn.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum FieldRegion {
    /// The disk of radius `r_d` around the robot.
    Disk,
    /// A world rectangle.
    Rect {
        /// Lower-left corner, world.
        min: Vec2,
        /// Upper-right corner, world.
        max: Vec2,
    },
}

/// One evaluation-field layer of a frame.
#[derive(Clone, Debug, PartialEq)]
pub struct FieldLayer {
    /// Scalar parameters.
    pub params: FieldParams,
    /// Arrays.
    pub inputs: FieldInputs,
    /// Region drawn.
    pub region: FieldRegion,
}

/// The field at one point, as the shader computes it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FieldValue {
    /// `d_of + alpha/d_O + alpha*C` (F without the B term).
    pub f_finite: f32,
    /// `B = +inf` (outside the DP or unsafe).
    pub blocked: bool,
    /// `C = T` (within `r_d` of an earlier position).
    pub revisited: bool,
}

impl FieldValue {
    /// `F = d_of + alpha/d_O + alpha*C + B` (infinite when blocked).
    pub fn f(&self) -> f32 {
        if self.blocked {
            f32::INFINITY
        } else {
            self.f_finite
        }
    }
}

/// CPU mirror of `shaders/field.wgsl`'s `evaluate` at world point `p` (eq. 9-14): the same
/// scalar F as the planner ([`finite_part`]) and the same B tests ([`b_tests`]), on the layer's
/// inputs.
pub fn evaluate(params: &FieldParams, inputs: &FieldInputs, p: Vec2) -> FieldValue {
    let d = p - params.robot;
    let d_o = inputs
        .obstacles
        .iter()
        .map(|q| (p - *q).length())
        .fold(f32::INFINITY, f32::min);
    let visits = if p == params.goal {
        0
    } else {
        inputs
            .earlier
            .iter()
            .filter(|q| (p - **q).length() < params.revisit_radius)
            .count()
    };
    let sum = finite_part(
        (p - params.goal).length(),
        d_o,
        params.alpha,
        visits,
        params.revisit_penalty,
        params.reading,
        params.repulsion_scale,
    );
    let (outside, unsafe_path) = b_tests(
        &crate::sensing::dp_offsets(&inputs.ranges, params.theta0),
        params.theta0,
        &inputs.free_len,
        d,
        d.length(),
        d.y.atan2(d.x),
    );
    FieldValue {
        f_finite: sum.value,
        blocked: crate::planner::eval::blocked(params.reading, outside, unsafe_path, false),
        revisited: visits > 0,
    }
}

/// Region the field is drawn over, as a world rectangle (a disk's bounding box).
pub fn region_rect(layer: &FieldLayer) -> (Vec2, Vec2) {
    match layer.region {
        FieldRegion::Disk => {
            let p = &layer.params;
            (p.robot - Vec2::splat(p.r_d), p.robot + Vec2::splat(p.r_d))
        }
        FieldRegion::Rect { min, max } => (min.min(max), min.max(max)),
    }
}

/// Sides of the polygon `shaders/field.wgsl` draws around a disk region (`DISK_SIDES` there).
pub const DISK_SIDES: u32 = 16;

/// Cells per side of a [`FieldGrid`] (at most; fewer when there are few points).
pub const GRID_CELLS: u32 = 24;

/// Per-cell candidate lists for the shader's eq. 11 (d_O) and eq. 14 (C) loops.
///
/// For a cell Q, with `maxd(Q, o)` / `mind(Q, o)` the largest / smallest distance from Q to a
/// point o: the nearest obstacle point of any p in Q is within `U = min_i maxd(Q, u^O_i)` of
/// p, so only the points with `mind(Q, u^O_i) <= U` are listed; an earlier position can be
/// within the revisit radius R of some p in Q only if `mind(Q, u_R(l)) < R`.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct FieldGrid {
    /// World position of the grid's lower-left corner.
    pub origin: Vec2,
    /// Cell size, world units.
    pub cell: Vec2,
    /// Cells along x and y.
    pub dims: [u32; 2],
    /// Per cell (row-major from the origin): offset and count of its obstacle points in
    /// `points`, then offset and count of its earlier positions.
    pub cells: Vec<[u32; 4]>,
    /// The listed points, cell after cell.
    pub points: Vec<Vec2>,
}

fn min_dist(lo: Vec2, hi: Vec2, q: Vec2) -> f32 {
    (q.clamp(lo, hi) - q).length()
}

fn max_dist(lo: Vec2, hi: Vec2, q: Vec2) -> f32 {
    (q - lo).abs().max((q - hi).abs()).length()
}

impl FieldGrid {
    /// Builds the grid over `layer`'s region, grown by 2 % for the anti-aliased edge. Pixels
    /// beyond it (the 1 px fringe of a disk under 25 px in radius) use the nearest edge cell,
    /// whose lists may then miss a nearer point: only their fringe colour can be off.
    pub fn build(layer: &FieldLayer) -> Self {
        let (lo, hi) = region_rect(layer);
        let pad = (hi - lo) * 0.02 + Vec2::splat(1e-6);
        let (lo, hi) = (lo - pad, hi + pad);
        let inputs = &layer.inputs;
        let n_points = inputs.obstacles.len() + inputs.earlier.len();
        // Finer cells only pay off with many points; keep at least one cell.
        let side = (((n_points as f32).sqrt() * 2.0).ceil() as u32).clamp(1, GRID_CELLS);
        let dims = [side, side];
        let cell = (hi - lo) / side as f32;
        let rr = layer.params.revisit_radius;
        let mut grid = FieldGrid {
            origin: lo,
            cell,
            dims,
            cells: Vec::with_capacity((side * side) as usize),
            points: Vec::new(),
        };
        for iy in 0..side {
            for ix in 0..side {
                let c_lo = lo + cell * Vec2::new(ix as f32, iy as f32);
                let c_hi = c_lo + cell;
                let upper = inputs
                    .obstacles
                    .iter()
                    .map(|q| max_dist(c_lo, c_hi, *q))
                    .fold(f32::INFINITY, f32::min);
                let obs_off = grid.points.len() as u32;
                grid.points.extend(
                    inputs
                        .obstacles
                        .iter()
                        .filter(|q| min_dist(c_lo, c_hi, **q) <= upper),
                );
                let ear_off = grid.points.len() as u32;
                grid.points.extend(
                    inputs
                        .earlier
                        .iter()
                        .filter(|q| min_dist(c_lo, c_hi, **q) < rr),
                );
                let end = grid.points.len() as u32;
                grid.cells
                    .push([obs_off, ear_off - obs_off, ear_off, end - ear_off]);
            }
        }
        grid
    }

    /// Index into `cells` of the cell holding `p` (clamped to the grid), as `field.wgsl`
    /// finds it; the CPU only needs it to test the lists.
    #[cfg(test)]
    fn cell_of(&self, p: Vec2) -> usize {
        let t = ((p - self.origin) / self.cell).floor();
        let ix = (t.x.max(0.0) as u32).min(self.dims[0] - 1);
        let iy = (t.y.max(0.0) as u32).min(self.dims[1] - 1);
        (iy * self.dims[0] + ix) as usize
    }

    /// `d_O(p)` (eq. 11) and the number of earlier positions within the revisit radius
    /// (eq. 14), from `p`'s cell only, as the shader computes them (for tests).
    #[cfg(test)]
    fn nearest_and_visits(&self, p: Vec2, revisit_radius: f32) -> (f32, usize) {
        let [o_off, o_n, e_off, e_n] = self.cells[self.cell_of(p)];
        let obstacles = &self.points[o_off as usize..(o_off + o_n) as usize];
        let earlier = &self.points[e_off as usize..(e_off + e_n) as usize];
        let d_o = obstacles
            .iter()
            .map(|q| (p - *q).length())
            .fold(1e30_f32, f32::min);
        let visits = earlier
            .iter()
            .filter(|q| (p - **q).length() < revisit_radius)
            .count();
        (d_o, visits)
    }
}

/// GPU layout of the field's uniform block (`FieldUniform` in `shaders/field.wgsl`).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, bytemuck::Pod, bytemuck::Zeroable)]
pub struct FieldUniform {
    /// `u_R`.
    pub robot: [f32; 2],
    /// Goal.
    pub goal: [f32; 2],
    /// `r_d`.
    pub r_d: f32,
    /// `T`.
    pub revisit_penalty: f32,
    /// `alpha`.
    pub alpha: f32,
    /// Angle of ray 0.
    pub theta0: f32,
    /// Colour range start.
    pub f_min: f32,
    /// Colour range end.
    pub f_max: f32,
    /// Iso-line spacing.
    pub iso_spacing: f32,
    /// Opacity.
    pub opacity: f32,
    /// Region rectangle min, world.
    pub rect_min: [f32; 2],
    /// Region rectangle max, world.
    pub rect_max: [f32; 2],
    /// K.
    pub n_rays: u32,
    /// A.
    pub n_bins: u32,
    /// 1 for a disk region.
    pub region_is_disk: u32,
    /// Revisit radius.
    pub revisit_radius: f32,
    /// [`FieldGrid::dims`].
    pub grid_dims: [u32; 2],
    /// [`FieldGrid::origin`].
    pub grid_origin: [f32; 2],
    /// [`FieldGrid::cell`].
    pub grid_cell: [f32; 2],
    /// 1: F as printed ([`crate::world::Reading::Paper`]).
    pub printed: u32,
    /// The factor of alpha/d^O (1, or R^2).
    pub repulsion_scale: f32,
}

impl FieldUniform {
    /// Packs a layer's scalars, array lengths and its grid's geometry.
    pub fn from_layer(layer: &FieldLayer, grid: &FieldGrid) -> Self {
        let p = &layer.params;
        let (min, max) = region_rect(layer);
        let disk = u32::from(matches!(layer.region, FieldRegion::Disk));
        Self {
            robot: p.robot.to_array(),
            goal: p.goal.to_array(),
            r_d: p.r_d,
            revisit_penalty: p.revisit_penalty,
            alpha: p.alpha,
            theta0: p.theta0,
            f_min: p.f_range[0],
            f_max: p.f_range[1],
            iso_spacing: p.iso_spacing,
            opacity: p.opacity,
            rect_min: min.to_array(),
            rect_max: max.to_array(),
            n_rays: layer.inputs.ranges.len() as u32,
            n_bins: layer.inputs.free_len.len() as u32,
            region_is_disk: disk,
            revisit_radius: p.revisit_radius,
            grid_dims: grid.dims,
            grid_origin: grid.origin.to_array(),
            grid_cell: grid.cell.to_array(),
            printed: u32::from(p.reading == crate::world::Reading::Paper),
            repulsion_scale: p.repulsion_scale,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::planner::eval::safety_bin;
    use crate::sensing::{dp_contains, dp_offsets};
    use std::f32::consts::TAU;

    #[test]
    fn dp_contains_follows_the_chords_between_rays() {
        let inside =
            |ranges: &[f32], p: Vec2| dp_contains(&dp_offsets(ranges, 0.3), 0.3, p, p.y.atan2(p.x));
        let circle = vec![5.0; 360];
        for i in 0..50 {
            let u = Vec2::from_angle(i as f32 * 0.37 - 3.0);
            assert!(inside(&circle, u * 4.99), "{i}");
            assert!(!inside(&circle, u * 5.01), "{i}");
        }
        // Ray 2 of 8 (at theta0 + 90 degrees) is short: the edges meet there at range 2.
        let mut ranges = vec![5.0; 8];
        ranges[2] = 2.0;
        let u = Vec2::from_angle(0.3 + TAU / 4.0);
        assert!(inside(&ranges, u * 1.99) && !inside(&ranges, u * 2.01));
        assert!(inside(&ranges, Vec2::ZERO) && !inside(&[], Vec2::X));
    }

    #[test]
    fn safety_bin_wraps() {
        assert_eq!(safety_bin(0.0, 36), 0);
        assert_eq!(safety_bin(-0.01, 36), 0);
        assert_eq!(safety_bin(-TAU / 36.0, 36), 35);
        assert_eq!(safety_bin(TAU / 36.0 * 35.6, 36), 0);
    }

    #[test]
    fn evaluate_terms() {
        let params = FieldParams {
            robot: Vec2::ZERO,
            goal: Vec2::new(10.0, 0.0),
            r_d: 4.0,
            revisit_radius: 4.0,
            revisit_penalty: 1000.0,
            alpha: 1.0,
            theta0: 0.0,
            f_range: [0.0, 20.0],
            iso_spacing: 1.0,
            opacity: 0.8,
            reading: crate::world::Reading::Sum,
            repulsion_scale: 1.0,
        };
        let inputs = FieldInputs {
            obstacles: vec![Vec2::new(0.0, 5.0)],
            earlier: vec![Vec2::new(-6.0, 0.0)],
            ranges: vec![6.0; 90],
            free_len: vec![6.0; 72],
        };
        let v = evaluate(&params, &inputs, Vec2::new(2.0, 0.0));
        let expect = 8.0 + 1.0 / Vec2::new(2.0, -5.0).length() + 1.0;
        assert!(!v.blocked && !v.revisited && (v.f() - expect).abs() < 1e-4);
        let v = evaluate(&params, &inputs, Vec2::new(-3.0, 0.0));
        assert!(v.revisited && v.f() > 1000.0);
        let v = evaluate(&params, &inputs, Vec2::new(0.0, 6.5));
        assert!(v.blocked && v.f().is_infinite());
    }

    /// The grid's pruned lists give exactly the brute-force d_O and visit count everywhere
    /// in the region, on a scattered layout with many points.
    #[test]
    fn grid_lists_are_exact() {
        let mut rng = crate::rng::Rng::new(7, 0);
        let mut u = |lo: f32, hi: f32| lo + (hi - lo) * rng.next_f32();
        let params = FieldParams {
            robot: Vec2::new(1.0, -2.0),
            goal: Vec2::new(10.0, 0.0),
            r_d: 3.0,
            revisit_radius: 0.7,
            revisit_penalty: 1000.0,
            alpha: 1.0,
            theta0: 0.0,
            f_range: [0.0, 20.0],
            iso_spacing: 1.0,
            opacity: 0.8,
            reading: crate::world::Reading::Sum,
            repulsion_scale: 1.0,
        };
        let obstacles: Vec<Vec2> = (0..300)
            .map(|_| Vec2::new(u(-4.0, 6.0), u(-7.0, 3.0)))
            .collect();
        let earlier: Vec<Vec2> = (0..40)
            .map(|_| Vec2::new(u(-3.0, 5.0), u(-6.0, 2.0)))
            .collect();
        let layer = FieldLayer {
            params,
            inputs: FieldInputs {
                obstacles,
                earlier,
                ranges: vec![],
                free_len: vec![],
            },
            region: FieldRegion::Disk,
        };
        let grid = FieldGrid::build(&layer);
        assert!(grid.dims[0] > 1, "many points give a real grid");
        let listed = grid.points.len() as f32 / grid.cells.len() as f32;
        assert!(listed < 60.0, "lists are short: {listed} points per cell");
        for _ in 0..5000 {
            let p = params.robot + Vec2::new(u(-3.05, 3.05), u(-3.05, 3.05));
            let brute_d = layer
                .inputs
                .obstacles
                .iter()
                .map(|q| (p - *q).length())
                .fold(1e30_f32, f32::min);
            let brute_v = layer
                .inputs
                .earlier
                .iter()
                .filter(|q| (p - **q).length() < params.revisit_radius)
                .count();
            let (d, v) = grid.nearest_and_visits(p, params.revisit_radius);
            assert_eq!((d, v), (brute_d, brute_v), "at {p}");
        }
    }
}
