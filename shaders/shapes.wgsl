// Scene shapes: every primitive (filled triangles, thick line segments, discs, rings and point
// markers) is a triangle quad in screen pixels; anti-aliasing is done here with signed distance
// functions (SDF), never with MSAA, so output is the same on every backend.
//
// Frames: `pos` is in screen pixels (y down, origin top-left of the viewport); `local` is in
// pixels relative to the shape (its centre, or the segment start along/across the segment).
// Colours are straight (non-premultiplied) sRGB-encoded RGBA; the output is premultiplied and
// blended with (One, OneMinusSrcAlpha) into a non-sRGB (gamma space) target, like egui.
//
// One fragment entry point per shape class (`render::tess::ShapeClass`), each a pipeline of
// its own: a software rasterizer (lavapipe) runs every branch of a switch under a mask, so a
// single shader would pay for the most expensive shape on every pixel.

struct Globals {
    screen_to_clip: mat4x4<f32>,
    view_proj: mat4x4<f32>,
};

@group(0) @binding(0) var<uniform> globals: Globals;

// Shape kinds (keep in sync with `render::tess::kind`).
const KIND_FILL: u32 = 0u;
const KIND_SEGMENT: u32 = 1u;
const KIND_DISC: u32 = 2u;
const KIND_RING: u32 = 3u;
const KIND_M_CIRCLE: u32 = 4u;
const KIND_M_CROSS: u32 = 5u;
const KIND_M_PLUS: u32 = 6u;
const KIND_M_ASTERISK: u32 = 7u;
const KIND_M_STAR: u32 = 8u;
const KIND_M_SQUARE: u32 = 9u;

const PI: f32 = 3.14159265358979;

struct VsIn {
    @location(0) pos: vec2<f32>,
    @location(1) local: vec2<f32>,
    @location(2) color: vec4<f32>,
    @location(3) color2: vec4<f32>,
    @location(4) params: vec4<f32>,
    @location(5) kind: u32,
};

struct VsOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) local: vec2<f32>,
    @location(1) @interpolate(flat) color: vec4<f32>,
    @location(2) @interpolate(flat) color2: vec4<f32>,
    @location(3) @interpolate(flat) params: vec4<f32>,
    @location(4) @interpolate(flat) kind: u32,
};

@vertex
fn vs_main(v: VsIn) -> VsOut {
    var o: VsOut;
    o.clip = globals.screen_to_clip * vec4<f32>(v.pos, 0.0, 1.0);
    o.local = v.local;
    o.color = v.color;
    o.color2 = v.color2;
    o.params = v.params;
    o.kind = v.kind;
    return o;
}

fn premul(c: vec4<f32>) -> vec4<f32> {
    return vec4<f32>(c.rgb * c.a, c.a);
}

// Pixel coverage of a shape whose SDF value (in px) at the pixel centre is d.
fn coverage(d: f32) -> f32 {
    return clamp(0.5 - d, 0.0, 1.0);
}

fn sd_box(p: vec2<f32>, half_size: vec2<f32>) -> f32 {
    let q = abs(p) - half_size;
    return length(max(q, vec2<f32>(0.0))) + min(max(q.x, q.y), 0.0);
}

// Distance to a segment through the origin along unit `dir`, half length h, minus half width.
fn sd_bar(p: vec2<f32>, dir: vec2<f32>, h: f32, half_w: f32) -> f32 {
    let t = clamp(dot(p, dir), -h, h);
    return length(p - dir * t) - half_w;
}

// Five-pointed star of outer radius r, inner/outer ratio rf, tip pointing up (p in y-up frame).
fn sd_star5(p_in: vec2<f32>, r: f32, rf: f32) -> f32 {
    let k1 = vec2<f32>(0.809016994375, -0.587785252292);
    let k2 = vec2<f32>(-k1.x, k1.y);
    var p = vec2<f32>(abs(p_in.x), p_in.y);
    p = p - 2.0 * max(dot(k1, p), 0.0) * k1;
    p = p - 2.0 * max(dot(k2, p), 0.0) * k2;
    p = vec2<f32>(abs(p.x), p.y - r);
    let ba = rf * vec2<f32>(-k1.y, k1.x) - vec2<f32>(0.0, 1.0);
    let h = clamp(dot(p, ba) / dot(ba, ba), 0.0, r);
    return length(p - ba * h) * sign(p.y * ba.x - p.x * ba.y);
}

// Fill (color) inside, outline band of width ow (color2) just inside the edge, AA at the edge.
fn shade_filled(d: f32, ow: f32, fill: vec4<f32>, outline: vec4<f32>) -> vec4<f32> {
    var c = premul(fill);
    if ow > 0.0 {
        let t = clamp(d + ow + 0.5, 0.0, 1.0);
        c = mix(c, premul(outline), t);
    }
    return c * coverage(d);
}

// Thin strokes keep a 1 px footprint and fade instead, so hairlines do not alias.
fn thin_alpha(width: f32) -> f32 {
    return clamp(width, 0.0, 1.0);
}

@fragment
fn fs_fill(in: VsOut) -> @location(0) vec4<f32> {
    return premul(in.color);
}

@fragment
fn fs_segment(in: VsOut) -> @location(0) vec4<f32> {
    // params: (length px, half width px, _, _); local = (along, across).
    let p = in.local;
    let prm = in.params;
    let dx = max(max(-p.x, p.x - prm.x), 0.0);
    let hw = max(prm.y, 0.5);
    let d = length(vec2<f32>(dx, p.y)) - hw;
    return premul(in.color) * coverage(d) * thin_alpha(2.0 * prm.y);
}

// Discs and circle markers.
@fragment
fn fs_disc(in: VsOut) -> @location(0) vec4<f32> {
    // params: (radius px, outline width px, _, _).
    let d = length(in.local) - in.params.x;
    return shade_filled(d, in.params.y, in.color, in.color2);
}

@fragment
fn fs_ring(in: VsOut) -> @location(0) vec4<f32> {
    // params: (radius px, width px, dash px, gap px); dash = 0: solid.
    let p = in.local;
    let prm = in.params;
    let r = prm.x;
    let radial = length(p) - r;
    var along = 0.0;
    if prm.z > 0.0 {
        let circ = 2.0 * PI * r;
        let period = prm.z + prm.w;
        let n = max(1.0, round(circ / period));
        let pa = circ / n;
        let da = prm.z * pa / period;
        let arc = (atan2(p.y, p.x) + PI) * r;
        let m = arc - floor(arc / pa) * pa;
        if m > da {
            along = min(m - da, pa - m);
        }
    }
    let hw = max(prm.y * 0.5, 0.5);
    let d = length(vec2<f32>(along, radial)) - hw;
    return premul(in.color) * coverage(d) * thin_alpha(prm.y);
}

// Cross, plus and asterisk markers (bars through the centre).
@fragment
fn fs_bars(in: VsOut) -> @location(0) vec4<f32> {
    // params: (half size px, outline width px, stroke width px, _).
    let p = in.local;
    let prm = in.params;
    let h = prm.x;
    let hw = max(prm.z * 0.5, 0.5);
    var d: f32;
    if in.kind == KIND_M_CROSS {
        let s = 0.70710678;
        d = min(sd_bar(p, vec2<f32>(s, s), h - hw, hw), sd_bar(p, vec2<f32>(s, -s), h - hw, hw));
    } else if in.kind == KIND_M_PLUS {
        d = min(sd_bar(p, vec2<f32>(1.0, 0.0), h - hw, hw), sd_bar(p, vec2<f32>(0.0, 1.0), h - hw, hw));
    } else {
        // Asterisk, six arms: vertical plus two at +-30 degrees from horizontal.
        d = min(sd_bar(p, vec2<f32>(0.0, 1.0), h - hw, hw),
            min(sd_bar(p, vec2<f32>(0.8660254, 0.5), h - hw, hw),
                sd_bar(p, vec2<f32>(0.8660254, -0.5), h - hw, hw)));
    }
    return shade_filled(d, prm.y, in.color, in.color2);
}

@fragment
fn fs_star(in: VsOut) -> @location(0) vec4<f32> {
    let p = in.local;
    let d = sd_star5(vec2<f32>(p.x, -p.y) + vec2<f32>(0.0, in.params.x * 0.1), in.params.x, 0.45);
    return shade_filled(d, in.params.y, in.color, in.color2);
}

@fragment
fn fs_square(in: VsOut) -> @location(0) vec4<f32> {
    let d = sd_box(in.local, vec2<f32>(in.params.x * 0.8));
    return shade_filled(d, in.params.y, in.color, in.color2);
}
