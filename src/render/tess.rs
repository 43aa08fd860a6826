//! CPU tessellation of [`DrawData`] into screen-pixel triangle quads for `shaders/shapes.wgsl`,
//! plus the geometry helpers it needs (dashes, ear clipping).

use glam::Vec2;

use super::camera::Camera2D;
use super::draw::{DrawData, MarkerShape, Primitive, Radius, Rgba, Stroke};

/// Shape kinds understood by `shaders/shapes.wgsl` (keep both in sync).
pub mod kind {
    /// Plain filled triangle, no AA.
    pub const FILL: u32 = 0;
    /// Capsule segment: params (length, half width).
    pub const SEGMENT: u32 = 1;
    /// Disc: params (radius, outline width).
    pub const DISC: u32 = 2;
    /// Ring: params (radius, width, dash, gap).
    pub const RING: u32 = 3;
    /// Circle marker.
    pub const M_CIRCLE: u32 = 4;
    /// Cross marker.
    pub const M_CROSS: u32 = 5;
    /// Plus marker.
    pub const M_PLUS: u32 = 6;
    /// Asterisk marker.
    pub const M_ASTERISK: u32 = 7;
    /// Star marker.
    pub const M_STAR: u32 = 8;
    /// Square marker.
    pub const M_SQUARE: u32 = 9;
}

/// Which fragment entry point of `shapes.wgsl` (and so which pipeline) draws a shape kind.
/// Each draw call holds one class only.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum ShapeClass {
    /// [`kind::FILL`]: `fs_fill`.
    Fill,
    /// [`kind::SEGMENT`]: `fs_segment`.
    Segment,
    /// [`kind::DISC`] and [`kind::M_CIRCLE`]: `fs_disc`.
    Disc,
    /// [`kind::RING`]: `fs_ring`.
    Ring,
    /// [`kind::M_CROSS`], [`kind::M_PLUS`], [`kind::M_ASTERISK`]: `fs_bars`.
    Bars,
    /// [`kind::M_STAR`]: `fs_star`.
    Star,
    /// [`kind::M_SQUARE`]: `fs_square`.
    Square,
    /// [`DrawData::background`]: `fs_fill` without blending.
    Background,
}

impl ShapeClass {
    /// Every class, in pipeline order.
    pub const ALL: [ShapeClass; 8] = [
        ShapeClass::Fill,
        ShapeClass::Segment,
        ShapeClass::Disc,
        ShapeClass::Ring,
        ShapeClass::Bars,
        ShapeClass::Star,
        ShapeClass::Square,
        ShapeClass::Background,
    ];

    /// The class of a [`kind`] value.
    pub fn of_kind(k: u32) -> Self {
        match k {
            kind::FILL => ShapeClass::Fill,
            kind::SEGMENT => ShapeClass::Segment,
            kind::DISC | kind::M_CIRCLE => ShapeClass::Disc,
            kind::RING => ShapeClass::Ring,
            kind::M_STAR => ShapeClass::Star,
            kind::M_SQUARE => ShapeClass::Square,
            _ => ShapeClass::Bars,
        }
    }

    /// Name of its fragment entry point in `shapes.wgsl`.
    pub fn entry_point(self) -> &'static str {
        match self {
            ShapeClass::Fill | ShapeClass::Background => "fs_fill",
            ShapeClass::Segment => "fs_segment",
            ShapeClass::Disc => "fs_disc",
            ShapeClass::Ring => "fs_ring",
            ShapeClass::Bars => "fs_bars",
            ShapeClass::Star => "fs_star",
            ShapeClass::Square => "fs_square",
        }
    }
}

/// One vertex of `shapes.wgsl` (44 bytes).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
pub struct ShapeVertex {
    /// Screen position, px (y down).
    pub pos: [f32; 2],
    /// Shape-local coordinates, px.
    pub local: [f32; 2],
    /// Main colour, straight sRGB RGBA8.
    pub color: [u8; 4],
    /// Secondary (outline) colour, straight sRGB RGBA8.
    pub color2: [u8; 4],
    /// Kind-specific parameters (see [`kind`]).
    pub params: [f32; 4],
    /// One of [`kind`].
    pub kind: u32,
}

/// One draw call of a tessellated frame, in painter's order.
#[derive(Clone, Debug, PartialEq)]
pub enum DrawCmd {
    /// Shapes of one class: a range of `Mesh::indices`, clipped to a screen rectangle (px)
    /// or not.
    Shapes {
        /// Index range.
        indices: std::ops::Range<u32>,
        /// Scissor rectangle, px.
        clip: Option<[Vec2; 2]>,
        /// The pipeline that draws them.
        class: ShapeClass,
    },
    /// The field layer.
    Field {
        /// Scissor rectangle, px.
        clip: Option<[Vec2; 2]>,
    },
}

/// Tessellated frame: an indexed triangle list and the draw calls over it.
#[derive(Clone, Debug, Default)]
pub struct Mesh {
    /// Vertices.
    pub vertices: Vec<ShapeVertex>,
    /// Triangle indices into `vertices`.
    pub indices: Vec<u32>,
    /// Draw calls in painter's order.
    pub cmds: Vec<DrawCmd>,
}

fn rgba8(c: Rgba) -> [u8; 4] {
    c.map(|x| (x.clamp(0.0, 1.0) * 255.0).round() as u8)
}

impl Mesh {
    /// Clears for reuse (keeps allocations).
    pub fn clear(&mut self) {
        self.vertices.clear();
        self.indices.clear();
        self.cmds.clear();
    }

    /// Appends a quad with corners `c` and local coordinates `l` (order: 0-1-2, 0-2-3).
    fn quad(&mut self, c: [Vec2; 4], l: [Vec2; 4], proto: ShapeVertex) {
        let base = self.vertices.len() as u32;
        for i in 0..4 {
            self.vertices.push(ShapeVertex {
                pos: c[i].to_array(),
                local: l[i].to_array(),
                ..proto
            });
        }
        self.indices
            .extend_from_slice(&[base, base + 1, base + 2, base, base + 2, base + 3]);
    }

    /// A centred sprite quad of half extent `ext` px.
    fn sprite(&mut self, center: Vec2, ext: f32, proto: ShapeVertex) {
        let o = [
            Vec2::new(-ext, -ext),
            Vec2::new(ext, -ext),
            Vec2::new(ext, ext),
            Vec2::new(-ext, ext),
        ];
        self.quad(o.map(|d| center + d), o, proto);
    }

    /// An annulus of quads around `center` covering radii `r - ext ..= r + ext` (px), for
    /// ring SDFs: only pixels near the ring are shaded, not its whole bounding square.
    fn ring_strip(&mut self, center: Vec2, r: f32, ext: f32, proto: ShapeVertex) {
        let n = ((std::f32::consts::TAU * r / 16.0).ceil() as usize).clamp(12, 1024);
        let half = std::f32::consts::PI / n as f32;
        // Grow the outer radius so the polygon's chords stay outside the circle r + ext.
        let ro = (r + ext) / half.cos();
        let ri = (r - ext).max(0.0);
        let base = self.vertices.len() as u32;
        for i in 0..n {
            let a = i as f32 * 2.0 * half;
            let d = Vec2::from_angle(a);
            for rad in [ri, ro] {
                let local = d * rad;
                self.vertices.push(ShapeVertex {
                    pos: (center + local).to_array(),
                    local: local.to_array(),
                    ..proto
                });
            }
        }
        for i in 0..n as u32 {
            let j = (i + 1) % n as u32;
            let (i0, o0, i1, o1) = (
                base + 2 * i,
                base + 2 * i + 1,
                base + 2 * j,
                base + 2 * j + 1,
            );
            self.indices.extend_from_slice(&[i0, o0, o1, i0, o1, i1]);
        }
    }

    /// Capsule segment a-b in px with full width `w`.
    pub fn segment(&mut self, a: Vec2, b: Vec2, w: f32, color: Rgba) {
        if !(a.is_finite() && b.is_finite() && w > 0.0) {
            return;
        }
        let len = (b - a).length();
        let dir = if len > 1e-6 { (b - a) / len } else { Vec2::X };
        let n = dir.perp();
        let hw = w * 0.5;
        // Coverage ends 0.5 px outside the stroke (shapes.wgsl); 0.25 px to spare.
        let ext = hw.max(0.5) + 0.75;
        let c = [
            a - dir * ext - n * ext,
            b + dir * ext - n * ext,
            b + dir * ext + n * ext,
            a - dir * ext + n * ext,
        ];
        let l = [
            Vec2::new(-ext, -ext),
            Vec2::new(len + ext, -ext),
            Vec2::new(len + ext, ext),
            Vec2::new(-ext, ext),
        ];
        let proto = ShapeVertex {
            color: rgba8(color),
            params: [len, hw, 0.0, 0.0],
            kind: kind::SEGMENT,
            ..Default::default()
        };
        self.quad(c, l, proto);
    }

    /// Polyline in px, solid or dashed. Points that change the line by less than
    /// [`SIMPLIFY_PX`] are dropped first (long tracked trajectories have thousands of
    /// sub-pixel steps).
    pub fn polyline_px(&mut self, pts: &[Vec2], closed: bool, stroke: &Stroke) {
        let pts = simplify_px(pts, SIMPLIFY_PX);
        match stroke.dash {
            Some(d) if d.dash_px > 0.0 && d.gap_px > 0.0 => {
                for piece in dash_polyline(&pts, closed, d.dash_px, d.gap_px) {
                    for w in piece.windows(2) {
                        self.segment(w[0], w[1], stroke.width_px, stroke.color);
                    }
                }
            }
            _ => {
                for w in pts.windows(2) {
                    self.segment(w[0], w[1], stroke.width_px, stroke.color);
                }
                if closed && pts.len() > 2 {
                    self.segment(pts[pts.len() - 1], pts[0], stroke.width_px, stroke.color);
                }
            }
        }
    }
}

/// Largest distance, px, between a polyline and its simplified version ([`simplify_px`]).
pub const SIMPLIFY_PX: f32 = 0.2;

/// Drops the points of a polyline (px) that lie within `tol` of the chord joining the kept
/// points around them, so that every dropped point is within `tol` of the result. Keeps the
/// first and the last point. Runs are capped at 64 points, so it is O(n).
pub fn simplify_px(pts: &[Vec2], tol: f32) -> Vec<Vec2> {
    const MAX_RUN: usize = 64;
    let dist_to_chord = |p: Vec2, a: Vec2, b: Vec2| -> f32 {
        let ab = b - a;
        let l2 = ab.length_squared();
        let t = if l2 > 0.0 {
            ((p - a).dot(ab) / l2).clamp(0.0, 1.0)
        } else {
            0.0
        };
        (a + ab * t - p).length()
    };
    let Some((&first, rest)) = pts.split_first() else {
        return Vec::new();
    };
    let mut out = vec![first];
    let mut anchor = 0; // index of the last kept point
    for j in 1..rest.len() {
        // Can the chord anchor -> j + 1 replace every point in between?
        let (a, b) = (pts[anchor], pts[j + 1]);
        let fits = j + 1 - anchor <= MAX_RUN
            && pts[anchor + 1..=j]
                .iter()
                .all(|p| dist_to_chord(*p, a, b) <= tol);
        if !fits {
            out.push(pts[j]);
            anchor = j;
        }
    }
    if pts.len() > 1 {
        out.push(pts[pts.len() - 1]);
    }
    out
}

/// Splits a polyline (px) into dashes: each returned piece is a sub-polyline of length
/// `dash` (the last may be shorter), consecutive pieces `gap` apart, measured along the line
/// and continuing around corners. A closed line also walks the closing edge.
pub fn dash_polyline(pts: &[Vec2], closed: bool, dash: f32, gap: f32) -> Vec<Vec<Vec2>> {
    let mut out = Vec::new();
    if pts.len() < 2 || dash <= 0.0 || gap < 0.0 {
        return out;
    }
    let mut path: Vec<Vec2> = pts.to_vec();
    if closed {
        path.push(pts[0]);
    }
    let period = dash + gap;
    let mut phase = 0.0_f32; // position within the current period
    let mut current: Vec<Vec2> = Vec::new();
    for w in path.windows(2) {
        let (a, b) = (w[0], w[1]);
        let len = (b - a).length();
        if len <= 0.0 {
            continue;
        }
        let dir = (b - a) / len;
        let mut t = 0.0_f32;
        while t < len {
            if phase < dash {
                // Inside a dash.
                if current.is_empty() {
                    current.push(a + dir * t);
                }
                let step = (dash - phase).min(len - t);
                t += step;
                phase += step;
                current.push(a + dir * t);
                if phase >= dash {
                    out.push(std::mem::take(&mut current));
                }
            } else {
                let step = (period - phase).min(len - t);
                t += step;
                phase += step;
                if phase >= period {
                    phase = 0.0;
                }
            }
        }
    }
    if current.len() >= 2 {
        out.push(current);
    }
    out
}

/// Ear-clipping triangulation of a simple polygon (either winding, concave allowed). Returns
/// index triples into `pts`. Self-intersecting input does not panic: once no ear is found the
/// rest is fanned.
pub fn triangulate(pts: &[Vec2]) -> Vec<[u32; 3]> {
    let n = pts.len();
    let mut tris = Vec::with_capacity(n.saturating_sub(2));
    if n < 3 {
        return tris;
    }
    let mut idx: Vec<usize> = (0..n).collect();
    if crate::geom::polygon_signed_area(pts) < 0.0 {
        idx.reverse();
    }
    let cross = |o: Vec2, a: Vec2, b: Vec2| (a - o).perp_dot(b - o);
    let inside = |p: Vec2, a: Vec2, b: Vec2, c: Vec2| {
        cross(a, b, p) >= 0.0 && cross(b, c, p) >= 0.0 && cross(c, a, p) >= 0.0
    };
    let mut guard = 0usize;
    let mut i = 0usize;
    while idx.len() > 3 {
        let m = idx.len();
        let (ip, ic, inx) = (idx[(i + m - 1) % m], idx[i % m], idx[(i + 1) % m]);
        let (a, b, c) = (pts[ip], pts[ic], pts[inx]);
        let convex = cross(a, b, c) > 0.0;
        let is_ear = convex
            && idx.iter().all(|&j| {
                j == ip
                    || j == ic
                    || j == inx
                    || pts[j] == a
                    || pts[j] == b
                    || pts[j] == c
                    || !inside(pts[j], a, b, c)
            });
        if is_ear {
            tris.push([ip as u32, ic as u32, inx as u32]);
            idx.remove(i % m);
            guard = 0;
            if i >= idx.len() {
                i = 0;
            }
        } else {
            i = (i + 1) % m;
            guard += 1;
            if guard > m {
                // Degenerate or self-intersecting: fan the remainder.
                for k in 1..idx.len() - 1 {
                    tris.push([idx[0] as u32, idx[k] as u32, idx[k + 1] as u32]);
                }
                return tris;
            }
        }
    }
    tris.push([idx[0] as u32, idx[1] as u32, idx[2] as u32]);
    tris
}

fn radius_px(r: Radius, cam: &Camera2D) -> f32 {
    match r {
        Radius::World(w) => cam.world_len_to_px(w),
        Radius::Px(p) => p,
    }
}

/// Tessellates `data` as seen by `cam` into `mesh` (cleared first).
pub fn tessellate(data: &DrawData, cam: &Camera2D, mesh: &mut Mesh) {
    mesh.clear();
    let mut scratch: Vec<Vec2> = Vec::new();
    let mut clip: Option<[Vec2; 2]> = None;
    let mut field_done = false;
    let mut batch = Batch {
        start: 0,
        class: ShapeClass::Background,
    };
    if let Some(color) = data.background {
        let v = cam.viewport;
        let corners = [Vec2::ZERO, Vec2::new(v.x, 0.0), v, Vec2::new(0.0, v.y)];
        let proto = ShapeVertex {
            color: rgba8([color[0], color[1], color[2], 1.0]),
            kind: kind::FILL,
            ..Default::default()
        };
        mesh.quad(corners, [Vec2::ZERO; 4], proto);
        batch.flush(mesh, None);
    }
    for item in &data.items {
        match item {
            Primitive::Polyline {
                points,
                closed,
                stroke,
            } => {
                scratch.clear();
                scratch.extend(points.iter().map(|p| cam.world_to_screen(*p)));
                batch.switch(mesh, clip, ShapeClass::Segment);
                mesh.polyline_px(&scratch, *closed, stroke);
            }
            Primitive::Disc {
                center,
                radius,
                fill,
                outline,
            } => {
                let r = radius_px(*radius, cam);
                let ow = outline.map_or(0.0, |s| s.width_px);
                let proto = ShapeVertex {
                    color: rgba8(*fill),
                    color2: rgba8(outline.map_or(*fill, |s| s.color)),
                    params: [r, ow, 0.0, 0.0],
                    kind: kind::DISC,
                    ..Default::default()
                };
                batch.switch(mesh, clip, ShapeClass::Disc);
                mesh.sprite(cam.world_to_screen(*center), r + 0.75, proto);
            }
            Primitive::Ring {
                center,
                radius,
                stroke,
            } => {
                let r = radius_px(*radius, cam);
                let (dash, gap) = stroke.dash.map_or((0.0, 0.0), |d| (d.dash_px, d.gap_px));
                let proto = ShapeVertex {
                    color: rgba8(stroke.color),
                    params: [r, stroke.width_px, dash, gap],
                    kind: kind::RING,
                    ..Default::default()
                };
                let ext = stroke.width_px.max(1.0) * 0.5 + 0.75;
                batch.switch(mesh, clip, ShapeClass::Ring);
                let c = cam.world_to_screen(*center);
                if r > 4.0 * ext {
                    mesh.ring_strip(c, r, ext, proto);
                } else {
                    mesh.sprite(c, r + ext, proto);
                }
            }
            Primitive::Polygon {
                points,
                fill,
                outline,
            } => {
                scratch.clear();
                scratch.extend(points.iter().map(|p| cam.world_to_screen(*p)));
                batch.switch(mesh, clip, ShapeClass::Fill);
                let base = mesh.vertices.len() as u32;
                let c = rgba8(*fill);
                mesh.vertices.extend(scratch.iter().map(|p| ShapeVertex {
                    pos: p.to_array(),
                    color: c,
                    kind: kind::FILL,
                    ..Default::default()
                }));
                for t in triangulate(points) {
                    mesh.indices.extend(t.map(|i| base + i));
                }
                if let Some(s) = outline {
                    batch.switch(mesh, clip, ShapeClass::Segment);
                    mesh.polyline_px(&scratch, true, s);
                }
            }
            Primitive::Marker {
                pos,
                shape,
                size_px,
                color,
                outline,
            } => {
                let k = match shape {
                    MarkerShape::Circle => kind::M_CIRCLE,
                    MarkerShape::Cross => kind::M_CROSS,
                    MarkerShape::Plus => kind::M_PLUS,
                    MarkerShape::Asterisk => kind::M_ASTERISK,
                    MarkerShape::Star => kind::M_STAR,
                    MarkerShape::Square => kind::M_SQUARE,
                };
                let h = size_px * 0.5;
                let (ow, oc) = outline.unwrap_or((0.0, *color));
                let stroke_w = (size_px * 0.2).max(1.0);
                let proto = ShapeVertex {
                    color: rgba8(*color),
                    color2: rgba8(oc),
                    params: [h, ow, stroke_w, 0.0],
                    kind: k,
                    ..Default::default()
                };
                batch.switch(mesh, clip, ShapeClass::of_kind(k));
                mesh.sprite(cam.world_to_screen(*pos), h + 1.5, proto);
            }
            Primitive::Field(_) => {
                if !field_done {
                    batch.flush(mesh, clip);
                    mesh.cmds.push(DrawCmd::Field { clip });
                    field_done = true;
                }
            }
            Primitive::Clip(c) => {
                batch.flush(mesh, clip);
                clip = *c;
            }
        }
    }
    batch.flush(mesh, clip);
}

/// The draw call being filled: where its indices start and their class.
struct Batch {
    start: u32,
    class: ShapeClass,
}

impl Batch {
    /// Ends the current draw call (if it has any triangles) at the end of `mesh.indices`.
    fn flush(&mut self, mesh: &mut Mesh, clip: Option<[Vec2; 2]>) {
        let end = mesh.indices.len() as u32;
        if end > self.start {
            mesh.cmds.push(DrawCmd::Shapes {
                indices: self.start..end,
                clip,
                class: self.class,
            });
        }
        self.start = end;
    }

    /// Makes the next triangles part of a `class` draw call.
    fn switch(&mut self, mesh: &mut Mesh, clip: Option<[Vec2; 2]>, class: ShapeClass) {
        if class != self.class {
            self.flush(mesh, clip);
            self.class = class;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn poly_area(pts: &[Vec2], tris: &[[u32; 3]]) -> f32 {
        tris.iter()
            .map(|t| {
                let [a, b, c] = t.map(|i| pts[i as usize]);
                ((b - a).perp_dot(c - a) * 0.5).abs()
            })
            .sum()
    }

    #[test]
    fn ear_clipping_square_and_concave() {
        let sq = [
            Vec2::new(0.0, 0.0),
            Vec2::new(1.0, 0.0),
            Vec2::new(1.0, 1.0),
            Vec2::new(0.0, 1.0),
        ];
        let t = triangulate(&sq);
        assert_eq!(t.len(), 2);
        assert!((poly_area(&sq, &t) - 1.0).abs() < 1e-6);

        // L shape, clockwise: area 3.
        let mut l = vec![
            Vec2::new(0.0, 0.0),
            Vec2::new(2.0, 0.0),
            Vec2::new(2.0, 1.0),
            Vec2::new(1.0, 1.0),
            Vec2::new(1.0, 2.0),
            Vec2::new(0.0, 2.0),
        ];
        l.reverse();
        let t = triangulate(&l);
        assert_eq!(t.len(), 4);
        assert!((poly_area(&l, &t) - 3.0).abs() < 1e-5);
        // Every triangle is non-degenerate and inside the polygon (the L's notch is not
        // covered: its centroid test would fail for a triangle across it).
        for tri in &t {
            assert!(tri.iter().all(|&i| (i as usize) < l.len()));
            let [a, b, c] = tri.map(|i| l[i as usize]);
            assert!((b - a).perp_dot(c - a).abs() > 1e-6, "degenerate {tri:?}");
            let centroid = (a + b + c) / 3.0;
            assert!(
                crate::geom::point_in_polygon(centroid, &l),
                "{tri:?} outside"
            );
        }
    }

    #[test]
    fn ear_clipping_comb() {
        // A comb with 3 teeth: strongly concave.
        let pts: Vec<Vec2> = [
            (0.0, 0.0),
            (5.0, 0.0),
            (5.0, 3.0),
            (4.0, 3.0),
            (4.0, 1.0),
            (3.0, 1.0),
            (3.0, 3.0),
            (2.0, 3.0),
            (2.0, 1.0),
            (1.0, 1.0),
            (1.0, 3.0),
            (0.0, 3.0),
        ]
        .iter()
        .map(|&(x, y)| Vec2::new(x, y))
        .collect();
        let t = triangulate(&pts);
        assert_eq!(t.len(), pts.len() - 2);
        let expect = crate::geom::polygon_signed_area(&pts).abs();
        assert!((poly_area(&pts, &t) - expect).abs() < 1e-4);
    }

    #[test]
    fn ear_clipping_degenerate_input_gives_valid_indices_and_no_area_from_nothing() {
        let bow = [
            Vec2::new(0.0, 0.0),
            Vec2::new(1.0, 1.0),
            Vec2::new(1.0, 0.0),
            Vec2::new(0.0, 1.0),
        ];
        let t = triangulate(&bow);
        assert!(t.len() <= 2 && t.iter().flatten().all(|&i| i < 4), "{t:?}");
        assert!(triangulate(&bow[..2]).is_empty());
        let line = [
            Vec2::ZERO,
            Vec2::X,
            Vec2::new(2.0, 0.0),
            Vec2::new(3.0, 0.0),
        ];
        let t = triangulate(&line);
        assert!(t.iter().flatten().all(|&i| i < 4), "{t:?}");
        assert_eq!(poly_area(&line, &t), 0.0, "a line covers no area");
    }

    #[test]
    fn simplify_keeps_corners_and_drops_sub_pixel_steps() {
        // A straight run of 1000 tiny steps, a corner, and a second run.
        let mut pts: Vec<Vec2> = (0..=1000).map(|i| Vec2::new(i as f32 * 0.1, 0.0)).collect();
        pts.extend((1..=100).map(|i| Vec2::new(100.0, i as f32)));
        let s = simplify_px(&pts, 0.2);
        assert!(s.len() < 40, "{} points left", s.len());
        assert_eq!(s[0], pts[0]);
        assert_eq!(*s.last().unwrap(), *pts.last().unwrap());
        assert!(s.contains(&Vec2::new(100.0, 0.0)), "the corner is kept");
        // Every input point is within tolerance of the simplified line (a circle arc).
        let arc: Vec<Vec2> = (0..2000)
            .map(|i| Vec2::from_angle(i as f32 * 0.002) * 300.0)
            .collect();
        let s = simplify_px(&arc, 0.2);
        assert!(s.len() < arc.len() / 10);
        for p in &arc {
            let d = s
                .windows(2)
                .map(|w| {
                    let (a, b) = (w[0], w[1]);
                    let t = ((*p - a).dot(b - a) / (b - a).length_squared()).clamp(0.0, 1.0);
                    (a + (b - a) * t - *p).length()
                })
                .fold(f32::INFINITY, f32::min);
            assert!(d <= 0.2 + 1e-3, "{p} is {d} px away");
        }
        assert!(simplify_px(&[], 0.2).is_empty());
        assert_eq!(simplify_px(&[Vec2::ONE], 0.2), vec![Vec2::ONE]);
    }

    #[test]
    fn dashes_on_a_straight_line() {
        let d = dash_polyline(&[Vec2::ZERO, Vec2::new(100.0, 0.0)], false, 10.0, 5.0);
        assert_eq!(d.len(), 7);
        assert!((d[0][0].x - 0.0).abs() < 1e-4 && (d[0].last().unwrap().x - 10.0).abs() < 1e-4);
        assert!((d[1][0].x - 15.0).abs() < 1e-4);
        assert!((d[6].last().unwrap().x - 100.0).abs() < 1e-4);
    }

    #[test]
    fn dashes_continue_around_corners() {
        // 6 px then a corner then 6 px: dash 10 spans the corner (3 points).
        let pts = [Vec2::ZERO, Vec2::new(6.0, 0.0), Vec2::new(6.0, 6.0)];
        let d = dash_polyline(&pts, false, 10.0, 100.0);
        assert_eq!(d.len(), 1);
        assert_eq!(d[0].len(), 3);
        assert!((d[0][2] - Vec2::new(6.0, 4.0)).length() < 1e-4);
        // Closed square walks the closing edge too: perimeter 40, period 10 -> 4 dashes.
        let sq = [
            Vec2::ZERO,
            Vec2::new(10.0, 0.0),
            Vec2::new(10.0, 10.0),
            Vec2::new(0.0, 10.0),
        ];
        assert_eq!(dash_polyline(&sq, true, 5.0, 5.0).len(), 4);
    }

    #[test]
    fn field_position_is_recorded_in_painter_order() {
        use crate::render::field::{FieldInputs, FieldLayer, FieldParams, FieldRegion};
        let cam = Camera2D::fit(Vec2::ZERO, Vec2::splat(10.0), Vec2::new(100.0, 100.0), 0.0);
        let mut dd = DrawData::new();
        dd.line(
            Vec2::ZERO,
            Vec2::ONE,
            Stroke::solid(1.0, [0.0, 0.0, 0.0, 1.0]),
        );
        dd.field(FieldLayer {
            params: FieldParams {
                robot: Vec2::ZERO,
                goal: Vec2::ONE,
                r_d: 1.0,
                revisit_radius: 1.0,
                revisit_penalty: 10.0,
                alpha: 0.0,
                theta0: 0.0,
                f_range: [0.0, 1.0],
                iso_spacing: 0.0,
                opacity: 1.0,
                reading: crate::world::Reading::Sum,
                repulsion_scale: 1.0,
            },
            inputs: FieldInputs::default(),
            region: FieldRegion::Disk,
        });
        dd.marker(Vec2::ONE, MarkerShape::Star, 10.0, [1.0; 4], None);
        let mut mesh = Mesh::default();
        tessellate(&dd, &cam, &mut mesh);
        assert_eq!(
            mesh.cmds,
            vec![
                DrawCmd::Shapes {
                    indices: 0..6,
                    clip: None,
                    class: ShapeClass::Segment,
                },
                DrawCmd::Field { clip: None },
                DrawCmd::Shapes {
                    indices: 6..12,
                    clip: None,
                    class: ShapeClass::Star,
                },
            ]
        );
    }
}
