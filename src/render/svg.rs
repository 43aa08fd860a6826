//! A [`Scene`] as an SVG document: the same [`DrawData`] the GPU renders, written as vector
//! shapes (`dpna render --format svg`, `dpna figure --format svg`), for papers and slides.
//!
//! Each primitive becomes one element in painter's order, in screen pixels (y down, as the
//! camera maps them): polylines as `<polyline>` with round caps and joins (dashes as
//! `stroke-dasharray`), discs and rings as `<circle>`, polygons as `<polygon>`, markers as
//! small paths of the shader's shapes, clip rectangles as `<clipPath>` groups, labels as
//! `<text>`, the colour bar as a gradient. The evaluation field, a per-pixel map, is the one
//! raster: a PNG `<image>` computed on the CPU by [`super::field::evaluate`] (the shader's
//! iso-lines and hatching are left out).

use super::draw::{Anchor, DrawData, LabelPos, MarkerShape, Primitive, Radius, Rgba, Stroke};
use super::field::{FieldLayer, FieldRegion, evaluate, region_rect};
use super::scene::Scene;
use super::{Camera2D, colormap};
use glam::Vec2;
use std::fmt::Write as _;

/// Screen pixels per field raster cell: fine enough for print, small enough for a file.
const FIELD_PX_PER_CELL: f32 = 2.0;

/// `scene`, built for a `width` x `height` frame, as an SVG document.
pub fn scene_to_svg(scene: &Scene, width: u32, height: u32) -> String {
    let mut w = SvgWriter::new(width, height);
    let data = &scene.data;
    if let Some(bg) = data.background {
        let _ = writeln!(
            w.out,
            r#"<rect x="0" y="0" width="{width}" height="{height}" {}/>"#,
            fill(bg)
        );
    }
    w.items(data, &scene.camera);
    w.labels(data, &scene.camera);
    if let Some(bar) = &scene.colorbar {
        w.colorbar(bar.rect, bar.range, &bar.title, scene.font_px * 0.92);
    }
    w.finish()
}

/// The document being written, and the ids of its clip paths.
struct SvgWriter {
    out: String,
    clips: usize,
    /// Whether a clip group is open.
    clipped: bool,
}

/// `#rrggbb` of a straight sRGB colour.
fn hex(c: Rgba) -> String {
    let u = |x: f32| (x.clamp(0.0, 1.0) * 255.0).round() as u8;
    format!("#{:02x}{:02x}{:02x}", u(c[0]), u(c[1]), u(c[2]))
}

/// `fill="..."` (with its opacity when not opaque).
fn fill(c: Rgba) -> String {
    if c[3] >= 1.0 {
        format!(r#"fill="{}""#, hex(c))
    } else {
        format!(r#"fill="{}" fill-opacity="{:.3}""#, hex(c), c[3].max(0.0))
    }
}

/// The stroke attributes of `s`, `width` px wide.
fn stroke_attrs(s: &Stroke, width: f32) -> String {
    let mut a = format!(
        r#"stroke="{}" stroke-width="{:.2}" stroke-linecap="round" stroke-linejoin="round""#,
        hex(s.color),
        width.max(0.1)
    );
    if s.color[3] < 1.0 {
        let _ = write!(a, r#" stroke-opacity="{:.3}""#, s.color[3].max(0.0));
    }
    if let Some(d) = s.dash {
        let _ = write!(
            a,
            r#" stroke-dasharray="{:.2} {:.2}""#,
            d.dash_px.max(0.1),
            d.gap_px.max(0.1)
        );
    }
    a
}

/// `x1,y1 x2,y2 ...` of screen points.
fn points(ps: impl Iterator<Item = Vec2>) -> String {
    let mut s = String::new();
    for p in ps {
        let _ = write!(s, "{:.2},{:.2} ", p.x, p.y);
    }
    s.pop();
    s
}

/// Text safe inside an element or attribute.
fn escape(text: &str) -> String {
    text.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

impl SvgWriter {
    fn new(width: u32, height: u32) -> Self {
        let mut out = String::new();
        let _ = writeln!(
            out,
            r#"<svg xmlns="http://www.w3.org/2000/svg" width="{width}" height="{height}" viewBox="0 0 {width} {height}" font-family="Ubuntu, 'DejaVu Sans', Arial, sans-serif">"#
        );
        Self {
            out,
            clips: 0,
            clipped: false,
        }
    }

    fn finish(mut self) -> String {
        self.close_clip();
        self.out.push_str("</svg>\n");
        self.out
    }

    fn close_clip(&mut self) {
        if self.clipped {
            self.out.push_str("</g>\n");
            self.clipped = false;
        }
    }

    fn items(&mut self, data: &DrawData, cam: &Camera2D) {
        let px = |r: Radius| match r {
            Radius::World(w) => cam.world_len_to_px(w),
            Radius::Px(p) => p,
        };
        for item in &data.items {
            match item {
                Primitive::Polyline {
                    points: ps,
                    closed,
                    stroke,
                } => {
                    if ps.len() < 2 {
                        continue;
                    }
                    let tag = if *closed { "polygon" } else { "polyline" };
                    let _ = writeln!(
                        self.out,
                        r#"<{tag} points="{}" fill="none" {}/>"#,
                        points(ps.iter().map(|p| cam.world_to_screen(*p))),
                        stroke_attrs(stroke, stroke.width_px)
                    );
                }
                Primitive::Disc {
                    center,
                    radius,
                    fill: f,
                    outline,
                } => {
                    let c = cam.world_to_screen(*center);
                    let r = px(*radius);
                    let _ = writeln!(
                        self.out,
                        r#"<circle cx="{:.2}" cy="{:.2}" r="{:.2}" {}/>"#,
                        c.x,
                        c.y,
                        r,
                        fill(*f)
                    );
                    if let Some(s) = outline {
                        // The band lies just inside the edge.
                        let w = s.width_px.min(r);
                        let solid = Stroke { dash: None, ..*s };
                        let _ = writeln!(
                            self.out,
                            r#"<circle cx="{:.2}" cy="{:.2}" r="{:.2}" fill="none" {}/>"#,
                            c.x,
                            c.y,
                            (r - 0.5 * w).max(0.0),
                            stroke_attrs(&solid, w)
                        );
                    }
                }
                Primitive::Ring {
                    center,
                    radius,
                    stroke,
                } => {
                    let c = cam.world_to_screen(*center);
                    let _ = writeln!(
                        self.out,
                        r#"<circle cx="{:.2}" cy="{:.2}" r="{:.2}" fill="none" {}/>"#,
                        c.x,
                        c.y,
                        px(*radius),
                        stroke_attrs(stroke, stroke.width_px)
                    );
                }
                Primitive::Polygon {
                    points: ps,
                    fill: f,
                    outline,
                } => {
                    if ps.len() < 3 {
                        continue;
                    }
                    let line = outline
                        .map(|s| stroke_attrs(&s, s.width_px))
                        .unwrap_or_default();
                    let _ = writeln!(
                        self.out,
                        r#"<polygon points="{}" {} {line}/>"#,
                        points(ps.iter().map(|p| cam.world_to_screen(*p))),
                        fill(*f)
                    );
                }
                Primitive::Marker {
                    pos,
                    shape,
                    size_px,
                    color,
                    outline,
                } => self.marker(
                    cam.world_to_screen(*pos),
                    *shape,
                    *size_px,
                    *color,
                    *outline,
                ),
                Primitive::Field(layer) => self.field(layer, cam),
                Primitive::Clip(rect) => {
                    self.close_clip();
                    if let Some([lo, hi]) = rect {
                        self.clips += 1;
                        let id = self.clips;
                        let _ = writeln!(
                            self.out,
                            r#"<clipPath id="clip{id}"><rect x="{:.2}" y="{:.2}" width="{:.2}" height="{:.2}"/></clipPath>"#,
                            lo.x,
                            lo.y,
                            (hi.x - lo.x).max(0.0),
                            (hi.y - lo.y).max(0.0)
                        );
                        let _ = writeln!(self.out, r#"<g clip-path="url(#clip{id})">"#);
                        self.clipped = true;
                    }
                }
            }
        }
        self.close_clip();
    }

    /// A marker as the shader draws it: `size` px across, bars 0.2 of it wide.
    fn marker(
        &mut self,
        c: Vec2,
        shape: MarkerShape,
        size: f32,
        color: Rgba,
        outline: Option<(f32, Rgba)>,
    ) {
        let h = size * 0.5;
        let edge = outline
            .map(|(w, oc)| format!(r#" stroke="{}" stroke-width="{:.2}""#, hex(oc), w.max(0.1)))
            .unwrap_or_default();
        let bars = |dirs: &[Vec2]| -> String {
            let w = (size * 0.2).max(1.0);
            let arm = h - 0.5 * w;
            let mut d = String::new();
            for dir in dirs {
                let (a, b) = (c - *dir * arm, c + *dir * arm);
                let _ = write!(d, "M{:.2},{:.2} L{:.2},{:.2} ", a.x, a.y, b.x, b.y);
            }
            format!(
                r#"<path d="{}" fill="none" stroke="{}" stroke-width="{w:.2}" stroke-linecap="round"/>"#,
                d.trim_end(),
                hex(color)
            )
        };
        let s = std::f32::consts::FRAC_1_SQRT_2;
        let element = match shape {
            MarkerShape::Circle => format!(
                r#"<circle cx="{:.2}" cy="{:.2}" r="{h:.2}" {}{edge}/>"#,
                c.x,
                c.y,
                fill(color)
            ),
            MarkerShape::Square => {
                let a = h * 0.8;
                format!(
                    r#"<rect x="{:.2}" y="{:.2}" width="{:.2}" height="{:.2}" {}{edge}/>"#,
                    c.x - a,
                    c.y - a,
                    2.0 * a,
                    2.0 * a,
                    fill(color)
                )
            }
            MarkerShape::Star => {
                // Five points up, the inner corners at 0.45 of the outer radius.
                let corners = (0..10).map(|i| {
                    let r = if i % 2 == 0 { h } else { 0.45 * h };
                    let a = std::f32::consts::FRAC_PI_2 + i as f32 * std::f32::consts::PI / 5.0;
                    c + Vec2::new(a.cos(), -a.sin()) * r + Vec2::new(0.0, 0.1 * h)
                });
                format!(
                    r#"<polygon points="{}" {}{edge}/>"#,
                    points(corners),
                    fill(color)
                )
            }
            MarkerShape::Cross => bars(&[Vec2::new(s, s), Vec2::new(s, -s)]),
            MarkerShape::Plus => bars(&[Vec2::X, Vec2::Y]),
            MarkerShape::Asterisk => bars(&[
                Vec2::Y,
                Vec2::new(0.866_025_4, 0.5),
                Vec2::new(0.866_025_4, -0.5),
            ]),
        };
        self.out.push_str(&element);
        self.out.push('\n');
    }

    /// The evaluation field as a raster image over its region: the colour map of F, revisited
    /// places greyed, blocked ones (B = inf) faint grey, as the shader colours them.
    fn field(&mut self, layer: &FieldLayer, cam: &Camera2D) {
        let (lo, hi) = region_rect(layer);
        let (a, b) = (cam.world_to_screen(lo), cam.world_to_screen(hi));
        let (min, max) = (a.min(b), a.max(b));
        let cells = ((max - min) / FIELD_PX_PER_CELL).ceil();
        if !(cells.x >= 1.0 && cells.y >= 1.0) || cells.x * cells.y > 4.0e6 {
            return;
        }
        let (nx, ny) = (cells.x as u32, cells.y as u32);
        let p = &layer.params;
        let span = (p.f_range[1] - p.f_range[0]).max(1e-6);
        let opacity = p.opacity.clamp(0.0, 1.0);
        let mut img = image::RgbaImage::new(nx, ny);
        for (x, y, px) in img.enumerate_pixels_mut() {
            let screen = min + (Vec2::new(x as f32, y as f32) + 0.5) * (max - min) / cells;
            let world = cam.screen_to_world(screen);
            if matches!(layer.region, FieldRegion::Disk) && (world - p.robot).length() > p.r_d {
                continue;
            }
            let v = evaluate(p, &layer.inputs, world);
            let u = |x: f32| (x.clamp(0.0, 1.0) * 255.0).round() as u8;
            *px = if v.blocked {
                image::Rgba([90, 90, 90, u(0.22 * opacity * 0.5)])
            } else {
                let c = colormap((v.f_finite - p.f_range[0]) / span);
                if v.revisited {
                    let luma = 0.299 * c[0] + 0.587 * c[1] + 0.114 * c[2];
                    let g = luma + (0.92 - luma) * 0.45;
                    image::Rgba([u(g), u(g), u(g), u(opacity * 0.8)])
                } else {
                    image::Rgba([u(c[0]), u(c[1]), u(c[2]), u(opacity)])
                }
            };
        }
        let Ok(png) = crate::headless::encode_png(&img) else {
            return;
        };
        let _ = writeln!(
            self.out,
            r#"<image x="{:.2}" y="{:.2}" width="{:.2}" height="{:.2}" preserveAspectRatio="none" href="data:image/png;base64,{}"/>"#,
            min.x,
            min.y,
            max.x - min.x,
            max.y - min.y,
            crate::link::base64_encode(&png)
        );
    }

    fn labels(&mut self, data: &DrawData, cam: &Camera2D) {
        for l in &data.labels {
            let p = match l.pos {
                LabelPos::World(w) => cam.world_to_screen(w),
                LabelPos::Screen(s) => s,
            };
            if !p.is_finite() || l.text.is_empty() {
                continue;
            }
            self.text(p, l.anchor, &l.text, l.size_px, l.color, None);
        }
    }

    /// One text line at `p` placed by `anchor` (the baseline set from the font size, since
    /// viewers differ on `dominant-baseline`), optionally turned by `rotate` degrees about `p`.
    fn text(
        &mut self,
        p: Vec2,
        anchor: Anchor,
        text: &str,
        size: f32,
        color: Rgba,
        rotate: Option<f32>,
    ) {
        use Anchor::*;
        let h = match anchor {
            LeftTop | LeftCenter | LeftBottom => "start",
            CenterTop | Center | CenterBottom => "middle",
            RightTop | RightCenter | RightBottom => "end",
        };
        let dy = match anchor {
            LeftTop | CenterTop | RightTop => 0.8 * size,
            LeftCenter | Center | RightCenter => 0.35 * size,
            LeftBottom | CenterBottom | RightBottom => -0.2 * size,
        };
        let turn = rotate
            .map(|a| format!(r#" transform="rotate({a:.1} {:.2} {:.2})""#, p.x, p.y))
            .unwrap_or_default();
        let _ = writeln!(
            self.out,
            r#"<text x="{:.2}" y="{:.2}" font-size="{:.2}" text-anchor="{h}" {}{turn}>{}</text>"#,
            p.x,
            p.y + dy,
            size,
            fill(color),
            escape(text)
        );
    }

    /// The colour bar of [`super::overlay::paint_colorbar`]: the map bottom to top, six
    /// ticks, the title turned a quarter.
    fn colorbar(&mut self, rect: [Vec2; 2], range: [f32; 2], title: &str, font: f32) {
        let (lo, hi) = (rect[0].min(rect[1]), rect[0].max(rect[1]));
        let mut stops = String::new();
        for i in 0..=8 {
            let t = i as f32 / 8.0;
            let _ = write!(
                stops,
                r#"<stop offset="{t:.3}" stop-color="{}"/>"#,
                hex(colormap(t))
            );
        }
        let _ = writeln!(
            self.out,
            r#"<defs><linearGradient id="colorbar" x1="0" y1="1" x2="0" y2="0">{stops}</linearGradient></defs>"#
        );
        let _ = writeln!(
            self.out,
            r##"<rect x="{:.2}" y="{:.2}" width="{:.2}" height="{:.2}" fill="url(#colorbar)" stroke="#282828" stroke-width="1"/>"##,
            lo.x,
            lo.y,
            hi.x - lo.x,
            hi.y - lo.y
        );
        let span = range[1] - range[0];
        let decimals = if span.abs() >= 20.0 {
            0
        } else if span.abs() >= 2.0 {
            1
        } else {
            2
        };
        let dark = [40.0 / 255.0, 40.0 / 255.0, 40.0 / 255.0, 1.0];
        let n = 6;
        for i in 0..n {
            let t = i as f32 / (n - 1) as f32;
            let y = hi.y - t * (hi.y - lo.y);
            let _ = writeln!(
                self.out,
                r##"<line x1="{:.2}" y1="{y:.2}" x2="{:.2}" y2="{y:.2}" stroke="#282828" stroke-width="1"/>"##,
                hi.x,
                hi.x + 4.0
            );
            let label = format!("{:.*}", decimals, range[0] + t * span);
            self.text(
                Vec2::new(hi.x + 6.0, y),
                Anchor::LeftCenter,
                &label,
                font,
                dark,
                None,
            );
        }
        if !title.is_empty() {
            let at = Vec2::new(hi.x + 6.0 + 4.0 * font, 0.5 * (lo.y + hi.y));
            self.text(at, Anchor::Center, title, font, dark, Some(-90.0));
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::render::draw::rgba8;

    fn scene(data: DrawData) -> Scene {
        Scene {
            data,
            camera: Camera2D::fit(Vec2::ZERO, Vec2::splat(10.0), Vec2::new(100.0, 100.0), 0.0),
            colorbar: None,
            font_px: 12.0,
        }
    }

    #[test]
    fn each_primitive_becomes_its_element_in_screen_pixels() {
        let mut d = DrawData::new();
        d.line(
            Vec2::ZERO,
            Vec2::splat(10.0),
            Stroke::dashed(2.0, rgba8(255, 0, 0, 1.0), 4.0, 3.0),
        );
        d.disc(
            Vec2::splat(5.0),
            Radius::World(1.0),
            rgba8(0, 0, 255, 0.5),
            None,
        );
        d.marker(
            Vec2::splat(5.0),
            MarkerShape::Cross,
            10.0,
            rgba8(0, 0, 0, 1.0),
            None,
        );
        d.label(
            LabelPos::Screen(Vec2::new(3.0, 4.0)),
            "a < b & c",
            11.0,
            rgba8(0, 0, 0, 1.0),
            Anchor::LeftTop,
        );
        let svg = scene_to_svg(&scene(d), 100, 100);
        // World (0,0) is the bottom-left corner, y down on screen.
        assert!(svg.contains(r#"points="0.00,100.00 100.00,0.00""#), "{svg}");
        assert!(
            svg.contains(r##"stroke="#ff0000""##)
                && svg.contains(r#"stroke-dasharray="4.00 3.00""#)
        );
        assert!(
            svg.contains(r##"r="10.00" fill="#0000ff" fill-opacity="0.500""##),
            "{svg}"
        );
        assert!(svg.contains("<path d=\"M"), "the cross's bars: {svg}");
        assert!(svg.contains(">a &lt; b &amp; c</text>"), "{svg}");
        assert!(svg.starts_with("<svg ") && svg.trim_end().ends_with("</svg>"));
    }
}
