// Evaluation-field layer: evaluates the planner's evaluation function F at every pixel of the
// search disk (radius r_d around the robot) or of a world rectangle, and paints it as a
// translucent colour map with iso-lines.
//
// Paper, eq. 9-14, as read in DESIGN.md section 4 (the terms are added, not multiplied):
//
//     F(p) = d_of(p) + alpha / d_O(p) + alpha * C(p) + B(p)
//
//   eq. 9-10  d_of = |p - u_of|                    distance to the goal
//   eq. 11    d_O  = min_i |p - u^O_i|             distance to the nearest obstacle point
//   eq. 12    alpha = 1 if L > 0 else 0            (passed in by the CPU)
//   eq. 13    B = 0 if p is inside the delimiting polygon DP and safe, +inf otherwise;
//             "inside DP": on u_R's side of the chord between the two neighbouring rays;
//             "safe": rho <= free_len[bin(phi)], the CPU's per-direction safety table
//   eq. 14    C = T * (number of earlier positions u_R(l) with |p - u_R(l)| < r_d), or 1 if none
//
// The eq. 11 and eq. 14 loops run over the pixel's grid cell only: `render::field::FieldGrid`
// lists per cell the obstacle points that can be nearest in it and the earlier positions that
// can be within the revisit radius (exact, not an approximation).
//
// This is the only copy of F on the GPU. `render::field::evaluate` is its CPU mirror, and both
// it and the planner compute F with `planner::eval::finite_part` and `b_tests`; the test
// `tests/field_agreement.rs` runs `cs_probe` below at the planner's candidates of every shipped
// world and compares the three.
//
// Derivatives (fwidth) are taken before any non-uniform branch or discard (WGSL uniformity).

struct Globals {
    screen_to_clip: mat4x4<f32>,
    view_proj: mat4x4<f32>,
};

struct FieldUniform {
    robot: vec2<f32>,        // u_R, world
    goal: vec2<f32>,         // u_of, world
    r_d: f32,                // search radius
    revisit_penalty: f32,    // T
    alpha: f32,              // 0 or 1
    theta0: f32,             // world angle of scan ray 0, radians
    f_min: f32,              // colour range
    f_max: f32,
    iso_spacing: f32,        // F units between iso-lines (<= 0: none)
    opacity: f32,            // 0..1
    rect_min: vec2<f32>,     // drawn region (world); the disk's bounding box for a disk
    rect_max: vec2<f32>,
    n_rays: u32,             // K
    n_bins: u32,             // A, safety table bins
    region_is_disk: u32,     // 1: clip to |p - u_R| <= r_d
    revisit_radius: f32,     // radius of C around earlier positions (the configured r_d)
    grid_dims: vec2<u32>,    // cells along x and y
    grid_origin: vec2<f32>,  // world position of the grid's lower-left corner
    grid_cell: vec2<f32>,    // cell size, world
    printed: u32,            // 1: F as printed (eq. 9's alpha*B*C, B the DP test alone)
    repulsion_scale: f32,    // the factor of alpha / d_O: 1, or R^2 (`world::Repulsion`)
};

@group(0) @binding(0) var<uniform> globals: Globals;
@group(1) @binding(0) var<uniform> field: FieldUniform;
// Per cell: offset and count of its obstacle points in `cell_points`, then of its earlier
// positions.
@group(1) @binding(1) var<storage, read> cells: array<vec4<u32>>;
@group(1) @binding(2) var<storage, read> cell_points: array<vec2<f32>>;
@group(1) @binding(3) var<storage, read> ranges: array<f32>;
@group(1) @binding(4) var<storage, read> free_len: array<f32>;

const TAU: f32 = 6.28318530717959;
// d_O is floored at this before alpha / d_O: `planner::eval::D_O_FLOOR` (a test compares them).
const D_O_FLOOR: f32 = 1e-4;

struct VsOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) world: vec2<f32>,
};

// Sides of the polygon drawn around a disk region; the CPU draws 3 * DISK_SIDES vertices.
const DISK_SIDES: u32 = 16u;

@vertex
fn vs_main(@builtin(vertex_index) vi: u32) -> VsOut {
    // A disk region is covered by a fan of DISK_SIDES triangles around u_R whose outer edges
    // stay outside the disk grown by its anti-aliasing margin; a rectangle by two triangles
    // (the later vertices collapse). world is affine in screen space on every triangle, so
    // derivatives (fwidth) agree across their shared edges.
    let tri = vi / 3u;
    let corner = vi % 3u;
    var w: vec2<f32>;
    if field.region_is_disk == 1u {
        let half = 3.14159265358979 / f32(DISK_SIDES);
        // World units per pixel: screen_to_clip scales px by 2/width, view_proj world by
        // 2*scale/width. The cover's inscribed circle is the disk grown by 2 px (its AA edge).
        let world_per_px = abs(globals.screen_to_clip[0][0] / globals.view_proj[0][0]);
        let r = (field.r_d + 2.0 * world_per_px) / cos(half) + 1e-6;
        let a = (f32(tri) + f32(corner) - 1.0) * 2.0 * half; // corners 1, 2: edge tri..tri+1
        w = select(field.robot + r * vec2<f32>(cos(a), sin(a)), field.robot, corner == 0u);
    } else {
        var quad = array<vec2<f32>, 6>(
            vec2<f32>(0.0, 0.0), vec2<f32>(1.0, 0.0), vec2<f32>(1.0, 1.0),
            vec2<f32>(0.0, 0.0), vec2<f32>(1.0, 1.0), vec2<f32>(0.0, 1.0),
        );
        let t = select(vec2<f32>(0.0), quad[min(vi, 5u)], vi < 6u);
        w = mix(field.rect_min, field.rect_max, t);
    }
    var o: VsOut;
    o.clip = globals.view_proj * vec4<f32>(w, 0.0, 1.0);
    o.world = w;
    return o;
}

// Same 9 stops as `render::draw::colormap` (viridis), sRGB-encoded.
fn colormap(t_in: f32) -> vec3<f32> {
    var lut = array<vec3<f32>, 9>(
        vec3<f32>(68.0, 1.0, 84.0), vec3<f32>(72.0, 40.0, 120.0), vec3<f32>(62.0, 73.0, 137.0),
        vec3<f32>(49.0, 104.0, 142.0), vec3<f32>(38.0, 130.0, 142.0), vec3<f32>(31.0, 158.0, 137.0),
        vec3<f32>(53.0, 183.0, 121.0), vec3<f32>(110.0, 206.0, 88.0), vec3<f32>(253.0, 231.0, 37.0),
    );
    let t = clamp(t_in, 0.0, 1.0) * 8.0;
    let i = min(u32(floor(t)), 7u);
    let f = t - f32(i);
    return mix(lut[i], lut[i + 1u], f) / 255.0;
}

struct FieldValue {
    f_finite: f32,   // d_of + alpha/d_O + alpha*C (F without B)
    f_plain: f32,    // d_of + alpha/d_O + alpha (C = 1), for the colour and iso-lines
    blocked: bool,   // B = +inf
    revisited: bool, // C = T
};

// Inside the drawn region, with the disk grown by `margin` (world units) for its AA edge.
fn in_region(p: vec2<f32>, margin: f32) -> bool {
    let in_rect = all(p >= field.rect_min) && all(p <= field.rect_max);
    let in_disk = field.region_is_disk == 0u || length(p - field.robot) <= field.r_d + margin;
    return in_rect && in_disk;
}

fn evaluate(p: vec2<f32>, margin: f32) -> FieldValue {
    // Pixels outside the region are discarded later; skip the loops for them (the loop bound
    // is then 0) without branching before the derivatives.
    let in_reg = in_region(p, margin);
    let g = clamp(vec2<i32>(floor((p - field.grid_origin) / field.grid_cell)), vec2<i32>(0),
        vec2<i32>(field.grid_dims) - 1);
    let cell = cells[u32(g.y) * field.grid_dims.x + u32(g.x)];
    let n_obstacles = select(0u, cell.y, in_reg);
    let n_earlier = select(0u, cell.w, in_reg);
    let d = p - field.robot;
    let rho = length(d);
    let phi = atan2(d.y, d.x);

    // eq. 9-10
    let d_of = length(p - field.goal);

    // eq. 11 (only used when alpha = 1)
    var d_o2 = 1e30;
    for (var i = 0u; i < n_obstacles; i = i + 1u) {
        let e = p - cell_points[cell.x + i];
        d_o2 = min(d_o2, dot(e, e));
    }
    let d_o = max(sqrt(d_o2), D_O_FLOOR);

    // eq. 14, T once per earlier position within the revisit radius; the goal is never a
    // revisit (as in the planner).
    var visits = 0u;
    let rr = field.revisit_radius * field.revisit_radius;
    for (var i = 0u; i < n_earlier; i = i + 1u) {
        let e = p - cell_points[cell.z + i];
        visits = visits + select(0u, 1u, dot(e, e) < rr);
    }
    visits = select(visits, 0u, all(p == field.goal));
    let revisited = visits > 0u;
    let c = select(1.0, field.revisit_penalty * f32(visits), revisited);

    // eq. 13: inside the star-shaped DP: on u_R's side of the edge between the two rays
    // around phi (`sensing::dp_contains`, the same formula).
    var inside = false;
    if field.n_rays > 0u {
        let k = field.n_rays;
        let gamma = TAU / f32(k);
        var rel = phi - field.theta0;
        rel = rel - floor(rel / TAU) * TAU;
        let k0 = min(u32(floor(rel / gamma)), k - 1u);
        let k1 = (k0 + 1u) % k;
        let t0 = field.theta0 + f32(k0) * gamma;
        let t1 = field.theta0 + f32(k1) * gamma;
        let a = ranges[k0] * vec2<f32>(cos(t0), sin(t0));
        let b = ranges[k1] * vec2<f32>(cos(t1), sin(t1));
        let edge = b - a;
        let cross_p = edge.x * (d.y - a.y) - edge.y * (d.x - a.x);
        let cross_o = edge.x * (-a.y) + edge.y * a.x;
        inside = rho == 0.0 || cross_p * cross_o > 0.0;
    }
    var safe = false;
    if field.n_bins > 0u {
        let a = i32(field.n_bins);
        var b = i32(round(phi / (TAU / f32(a)))) % a;
        b = (b + a) % a;
        safe = rho <= free_len[u32(b)];
    }

    // The printed reading: alpha*B*C = 0 wherever B = 0, and B is the DP test alone
    // (`planner::eval::finite_part` and `blocked`).
    let printed = field.printed == 1u;
    var v: FieldValue;
    let repulsion = field.alpha * field.repulsion_scale / d_o;
    v.f_finite = d_of + repulsion + select(field.alpha * c, 0.0, printed);
    v.f_plain = d_of + repulsion + select(field.alpha, 0.0, printed);
    v.blocked = !(inside & (safe | printed));
    v.revisited = revisited;
    return v;
}

@fragment
fn fs_main(in: VsOut) -> @location(0) vec4<f32> {
    // World units per pixel (the map is affine, so this is exact).
    let world_per_px = max(fwidth(in.world.x), 1e-9);
    let v = evaluate(in.world, world_per_px);
    // Iso-lines of the finite part; with the penalty removed so that lines continue across
    // the revisited region's edge.
    let f_plain = select(v.f_finite, v.f_plain, v.revisited);
    let spacing = max(field.iso_spacing, 1e-6);
    let iso = f_plain / spacing;
    let iso_w = fwidth(iso);
    let frag = in.clip.xy;
    // Anti-aliased disk edge.
    var edge = 1.0;
    if field.region_is_disk == 1u {
        edge = clamp((field.r_d - length(in.world - field.robot)) / world_per_px + 0.5, 0.0, 1.0);
    }

    let in_rect = all(in.world >= field.rect_min) && all(in.world <= field.rect_max);
    if !in_rect || edge <= 0.0 {
        discard;
    }
    let op = clamp(field.opacity, 0.0, 1.0) * edge;
    if v.blocked {
        // B = inf: faint diagonal hatch, nothing else.
        let h = fract((frag.x + frag.y) / 7.0);
        let a = clamp(1.0 - abs(h - 0.5) * 7.0 + 0.5, 0.0, 1.0) * 0.22 * op;
        if a <= 0.0 {
            discard;
        }
        let g = vec3<f32>(0.35);
        return vec4<f32>(g * a, a);
    }
    let t = (f_plain - field.f_min) / max(field.f_max - field.f_min, 1e-6);
    var rgb = colormap(t);
    if field.iso_spacing > 0.0 {
        let dist = abs(fract(iso + 0.5) - 0.5) / max(iso_w, 1e-6);
        let line = clamp(1.2 - dist, 0.0, 1.0);
        rgb = mix(rgb, vec3<f32>(1.0), 0.55 * line);
    }
    var a = op;
    if v.revisited {
        // C = T: greyed (luma kept) and lighter, so "revisited" reads apart from the map.
        let luma = dot(rgb, vec3<f32>(0.299, 0.587, 0.114));
        rgb = mix(vec3<f32>(luma), vec3<f32>(0.92), 0.45);
        a = op * 0.8;
    }
    return vec4<f32>(rgb * a, a);
}

// Probe: F at given world points by the same `evaluate` (for the agreement test). Out: (F
// without B, 1 if B = inf, 1 if C = T, 0). Points within r_d (+0.1 %) of u_R are in the region.
@group(2) @binding(0) var<storage, read> probe_points: array<vec2<f32>>;
@group(2) @binding(1) var<storage, read_write> probe_out: array<vec4<f32>>;

@compute @workgroup_size(64)
fn cs_probe(@builtin(global_invocation_id) id: vec3<u32>) {
    let i = id.x;
    if i >= arrayLength(&probe_points) {
        return;
    }
    let v = evaluate(probe_points[i], field.r_d * 1e-3);
    probe_out[i] = vec4<f32>(v.f_finite, select(0.0, 1.0, v.blocked),
        select(0.0, 1.0, v.revisited), 0.0);
}
