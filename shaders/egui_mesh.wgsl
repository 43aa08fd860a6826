// egui's triangle meshes (text, widgets, plots), drawn by `render::egui_paint::EguiPainter`.
//
// Frames: vertex positions are egui points (y down, origin top-left of the target); the
// target is `screen_size` points wide and high. Vertex colours are premultiplied sRGB-encoded
// RGBA (egui's Color32), textures (the font atlas) too; the output is blended with
// (One, OneMinusSrcAlpha) into a non-sRGB target, as egui does.
//
// Deliberately a single texture lookup and a multiply: egui-wgpu's own shader also carries
// dithering and a manual-filtering branch selected by a uniform, and a software rasterizer
// (lavapipe) runs every branch under a mask, which makes each egui pixel many times dearer.

struct Globals {
    screen_size: vec2<f32>,
    _pad: vec2<f32>,
};

@group(0) @binding(0) var<uniform> globals: Globals;
@group(1) @binding(0) var t_color: texture_2d<f32>;
@group(1) @binding(1) var s_color: sampler;

struct VertexOutput {
    @builtin(position) position: vec4<f32>,
    @location(0) uv: vec2<f32>,
    @location(1) color: vec4<f32>,
};

@vertex
fn vs_main(
    @location(0) pos: vec2<f32>,
    @location(1) uv: vec2<f32>,
    @location(2) color: vec4<f32>,
) -> VertexOutput {
    var out: VertexOutput;
    out.position = vec4<f32>(
        2.0 * pos.x / globals.screen_size.x - 1.0,
        1.0 - 2.0 * pos.y / globals.screen_size.y,
        0.0,
        1.0,
    );
    out.uv = uv;
    out.color = color;
    return out;
}

@fragment
fn fs_main(in: VertexOutput) -> @location(0) vec4<f32> {
    return in.color * textureSample(t_color, s_color, in.uv);
}
