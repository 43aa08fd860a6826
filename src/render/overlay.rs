//! Text and overlays through egui: labels, colour bar, legend, axes.
//!
//! [`EguiOverlay`] runs one egui pass over a painter (screen points = pixels, i.e.
//! `pixels_per_point = 1`), tessellates it and renders it with [`EguiPainter`] into the
//! same target, after the scene. Inside an eframe app the app's own egui pass already does
//! this; [`paint_labels`] and [`paint_colorbar`] work with any `egui::Painter`.
//!
//! The scene-builder helpers ([`add_axes`], [`add_legend`]) put grid, ticks and legend
//! swatches into a [`DrawData`] so they are drawn by the scene renderer exactly like the
//! items they explain.

use egui_wgpu::wgpu;
use glam::Vec2;

use super::camera::Camera2D;
use super::draw::{
    Anchor, DrawData, LabelPos, MarkerShape, Radius, Rgba, Stroke, TextLabel, colormap, to_color32,
};
use super::egui_paint::EguiPainter;

/// Where a scene's screen pixels land on an egui painter: point = `origin + px *
/// points_per_px`. Headless frames paint 1:1 ([`PxToPoints::IDENTITY`]); the window paints
/// into the view's rectangle at its pixels-per-point.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PxToPoints {
    /// Where pixel (0, 0) lands, points.
    pub origin: egui::Pos2,
    /// Points per pixel (1 / pixels_per_point).
    pub points_per_px: f32,
}

impl PxToPoints {
    /// One point per pixel from the painter's origin (headless).
    pub const IDENTITY: PxToPoints = PxToPoints {
        origin: egui::Pos2::ZERO,
        points_per_px: 1.0,
    };

    /// The point of screen pixel `px`.
    pub fn pos(&self, px: Vec2) -> egui::Pos2 {
        self.origin + egui::vec2(px.x, px.y) * self.points_per_px
    }
}

/// Paints `labels` with `painter`, placing world-anchored labels through `camera`, pixels
/// mapped by `to`: the one label painter of the window and of headless frames.
pub fn paint_labels(
    painter: &egui::Painter,
    labels: &[TextLabel],
    camera: &Camera2D,
    to: PxToPoints,
) {
    for l in labels {
        let p = match l.pos {
            LabelPos::World(w) => camera.world_to_screen(w),
            LabelPos::Screen(s) => s,
        };
        if !p.is_finite() {
            continue;
        }
        painter.text(
            to.pos(p),
            l.anchor.to_egui(),
            &l.text,
            egui::FontId::proportional(l.size_px * to.points_per_px),
            to_color32(l.color),
        );
    }
}

/// Paints a vertical colour bar of the map [`colormap`] in `rect` (screen px), labelled with
/// `ticks` values of the range `range` (bottom = `range[0]`) and a vertical title.
pub fn paint_colorbar(
    painter: &egui::Painter,
    rect: egui::Rect,
    range: [f32; 2],
    ticks: usize,
    title: &str,
    font_px: f32,
) {
    const STEPS: usize = 8;
    let mut mesh = egui::Mesh::default();
    for i in 0..=STEPS {
        let t = i as f32 / STEPS as f32;
        let y = rect.bottom() - t * rect.height();
        let c = to_color32(colormap(t));
        mesh.colored_vertex(egui::pos2(rect.left(), y), c);
        mesh.colored_vertex(egui::pos2(rect.right(), y), c);
        if i > 0 {
            let b = (2 * i) as u32;
            mesh.add_triangle(b - 2, b - 1, b + 1);
            mesh.add_triangle(b - 2, b + 1, b);
        }
    }
    painter.add(egui::Shape::mesh(mesh));
    let dark = egui::Color32::from_gray(40);
    painter.rect_stroke(
        rect,
        0.0,
        egui::Stroke::new(1.0, dark),
        egui::StrokeKind::Outside,
    );
    let font = egui::FontId::proportional(font_px);
    let n = ticks.max(2);
    let span = range[1] - range[0];
    let decimals = if span.abs() >= 20.0 {
        0
    } else if span.abs() >= 2.0 {
        1
    } else {
        2
    };
    let mut label_right = rect.right();
    for i in 0..n {
        let t = i as f32 / (n - 1) as f32;
        let y = rect.bottom() - t * rect.height();
        painter.line_segment(
            [
                egui::pos2(rect.right(), y),
                egui::pos2(rect.right() + 4.0, y),
            ],
            egui::Stroke::new(1.0, dark),
        );
        let r = painter.text(
            egui::pos2(rect.right() + 6.0, y),
            egui::Align2::LEFT_CENTER,
            format!("{:.*}", decimals, range[0] + t * span),
            font.clone(),
            dark,
        );
        label_right = label_right.max(r.right());
    }
    if !title.is_empty() {
        let galley = painter.layout_no_wrap(title.to_owned(), font, dark);
        let size = galley.size();
        // Rotated a quarter turn counter-clockwise, centred on the bar, right of the labels.
        let pos = egui::pos2(label_right + 6.0, rect.center().y + size.x * 0.5);
        painter.add(
            egui::epaint::TextShape::new(pos, galley, dark)
                .with_angle(-std::f32::consts::FRAC_PI_2),
        );
    }
}

/// What a legend entry's swatch looks like.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Swatch {
    /// A short line sample.
    Line(Stroke),
    /// A marker of `size_px`, colour, optional outline (width, colour).
    Marker(MarkerShape, f32, Rgba, Option<(f32, Rgba)>),
    /// A filled box with optional outline.
    Fill(Rgba, Option<Stroke>),
    /// A small ring (circle outline).
    Ring(Stroke),
}

/// One legend row.
#[derive(Clone, Debug, PartialEq)]
pub struct LegendEntry {
    /// Swatch.
    pub swatch: Swatch,
    /// Text beside it.
    pub label: String,
}

/// Adds a legend box whose top-left corner is `top_left_px` (screen px), entries laid out in
/// `columns` columns, into `data` (swatches as scene primitives, text as labels).
/// Returns the legend's size in px.
pub fn add_legend(
    data: &mut DrawData,
    camera: &Camera2D,
    top_left_px: Vec2,
    entries: &[LegendEntry],
    columns: usize,
    font_px: f32,
    col_width_px: f32,
) -> Vec2 {
    let columns = columns.max(1);
    let rows = entries.len().div_ceil(columns);
    let row_h = font_px * 1.5;
    let pad = 6.0;
    let size = Vec2::new(
        col_width_px * columns as f32 + 2.0 * pad,
        row_h * rows as f32 + 2.0 * pad,
    );
    let w = |s: Vec2| camera.screen_to_world(s);
    data.rect(
        w(top_left_px + Vec2::new(0.0, size.y)),
        w(top_left_px + Vec2::new(size.x, 0.0)),
        [1.0, 1.0, 1.0, 0.92],
        Some(Stroke::solid(1.0, [0.75, 0.75, 0.75, 1.0])),
    );
    let sw = 26.0_f32;
    for (i, e) in entries.iter().enumerate() {
        let (col, row) = (i / rows, i % rows);
        let o = top_left_px + Vec2::new(pad + col as f32 * col_width_px, pad + row as f32 * row_h);
        let mid = o + Vec2::new(sw * 0.5 + 2.0, row_h * 0.5);
        match e.swatch {
            Swatch::Line(s) => {
                data.line(
                    w(mid - Vec2::new(sw * 0.5, 0.0)),
                    w(mid + Vec2::new(sw * 0.5, 0.0)),
                    s,
                );
            }
            Swatch::Marker(shape, size, color, outline) => {
                data.marker(w(mid), shape, size, color, outline);
            }
            Swatch::Fill(fill, outline) => {
                let h = Vec2::new(sw * 0.5, row_h * 0.32);
                data.rect(w(mid - h), w(mid + h), fill, outline);
            }
            Swatch::Ring(s) => {
                data.ring(w(mid), Radius::Px(row_h * 0.32), s);
            }
        }
        data.label(
            LabelPos::Screen(o + Vec2::new(sw + 8.0, row_h * 0.5)),
            e.label.clone(),
            font_px,
            [0.12, 0.12, 0.12, 1.0],
            Anchor::LeftCenter,
        );
    }
    size
}

/// A plot frame with grid, ticks and axis titles (see [`add_axes`]).
#[derive(Clone, Debug, PartialEq)]
pub struct Axes<'a> {
    /// Lower-left corner of the plotted world box.
    pub min: Vec2,
    /// Upper-right corner of the plotted world box.
    pub max: Vec2,
    /// Grid and tick spacing, world units.
    pub step: f32,
    /// Title under the x axis (e.g. `"x [cm]"`).
    pub x_title: &'a str,
    /// Title above the y axis.
    pub y_title: &'a str,
    /// Font size of ticks and titles, px.
    pub font_px: f32,
}

/// Adds a light grid every `axes.step` world units over the box, a frame around it, tick
/// labels left of and below the frame, and the axis titles.
pub fn add_axes(data: &mut DrawData, camera: &Camera2D, axes: &Axes<'_>) {
    let Axes {
        min,
        max,
        step,
        x_title,
        y_title,
        font_px,
    } = *axes;
    let grid = Stroke::solid(1.0, [0.0, 0.0, 0.0, 0.07]);
    let frame = Stroke::solid(1.0, [0.25, 0.25, 0.25, 1.0]);
    let tick_color = [0.2, 0.2, 0.2, 1.0];
    let tick_px = 4.0 / camera.scale;
    let first = |a: f32| (a / step).ceil() as i64;
    let last = |b: f32| (b / step).floor() as i64;
    for i in first(min.x)..=last(max.x) {
        let x = i as f32 * step;
        data.line(Vec2::new(x, min.y), Vec2::new(x, max.y), grid);
        data.line(Vec2::new(x, min.y), Vec2::new(x, min.y - tick_px), frame);
        data.label(
            LabelPos::World(Vec2::new(x, min.y - 1.5 * tick_px)),
            format_tick(x),
            font_px,
            tick_color,
            Anchor::CenterTop,
        );
    }
    for i in first(min.y)..=last(max.y) {
        let y = i as f32 * step;
        data.line(Vec2::new(min.x, y), Vec2::new(max.x, y), grid);
        data.line(Vec2::new(min.x, y), Vec2::new(min.x - tick_px, y), frame);
        data.label(
            LabelPos::World(Vec2::new(min.x - 1.5 * tick_px, y)),
            format_tick(y),
            font_px,
            tick_color,
            Anchor::RightCenter,
        );
    }
    data.closed_polyline(
        &[min, Vec2::new(max.x, min.y), max, Vec2::new(min.x, max.y)],
        frame,
    );
    let bl = camera.world_to_screen(min);
    let tr = camera.world_to_screen(max);
    if !x_title.is_empty() {
        data.label(
            LabelPos::Screen(Vec2::new((bl.x + tr.x) * 0.5, bl.y + font_px * 1.6)),
            x_title,
            font_px,
            tick_color,
            Anchor::CenterTop,
        );
    }
    if !y_title.is_empty() {
        data.label(
            LabelPos::Screen(Vec2::new(bl.x, tr.y - font_px * 0.6)),
            y_title,
            font_px,
            tick_color,
            Anchor::CenterBottom,
        );
    }
}

fn format_tick(v: f32) -> String {
    if (v - v.round()).abs() < 1e-4 {
        format!("{}", v.round() as i64)
    } else {
        format!("{v:.1}")
    }
}

/// egui pass for overlays and text, drawn into the scene's target by the same
/// [`EguiPainter`] as the application window. Long-lived: holds the egui context (fonts) and
/// the painter (font atlas texture).
pub struct EguiOverlay {
    ctx: egui::Context,
    painter: EguiPainter,
    to_free: Vec<egui::TextureId>,
}

impl EguiOverlay {
    /// Creates the egui context and painter for (non-sRGB) targets of `format`.
    pub fn new(device: &wgpu::Device, format: wgpu::TextureFormat) -> Self {
        Self {
            ctx: egui::Context::default(),
            painter: EguiPainter::new(device, format),
            to_free: Vec::new(),
        }
    }

    /// The egui context (e.g. to install fonts).
    pub fn context(&self) -> &egui::Context {
        &self.ctx
    }

    /// Runs one egui pass of `size_px` pixels (1 point = 1 pixel, time fixed at 0): paints
    /// `labels` (placed through `camera`), `shapes` (screen px) and whatever `paint` adds, then
    /// tessellates and uploads it. Call [`Self::paint`] afterwards, then [`Self::finish`].
    #[allow(clippy::too_many_arguments)]
    pub fn prepare(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        size_px: [u32; 2],
        labels: &[TextLabel],
        camera: &Camera2D,
        shapes: &[egui::Shape],
        paint: &mut dyn FnMut(&egui::Painter),
    ) {
        let mut input = egui::RawInput {
            screen_rect: Some(egui::Rect::from_min_size(
                egui::Pos2::ZERO,
                egui::vec2(size_px[0] as f32, size_px[1] as f32),
            )),
            max_texture_side: Some(device.limits().max_texture_dimension_2d as usize),
            time: Some(0.0),
            ..Default::default()
        };
        if let Some(v) = input.viewports.get_mut(&egui::ViewportId::ROOT) {
            v.native_pixels_per_point = Some(1.0);
        }
        let mut output = self.ctx.run_pass(input, |ctx| {
            let painter = ctx.layer_painter(egui::LayerId::background());
            paint_labels(&painter, labels, camera, PxToPoints::IDENTITY);
            painter.extend(shapes.iter().cloned());
            paint(&painter);
        });
        let jobs = self
            .ctx
            .tessellate(std::mem::take(&mut output.shapes), output.pixels_per_point);
        // Drain the texture delta (sorted for determinism): set now, free after painting.
        let mut sets: Vec<_> = std::mem::take(&mut output.textures_delta.set)
            .into_iter()
            .collect();
        sets.sort_by_key(|(id, _)| *id);
        for (id, deltas) in sets {
            for delta in deltas {
                self.painter.set_texture(device, queue, id, &delta);
            }
        }
        let mut frees: Vec<_> = std::mem::take(&mut output.textures_delta.free)
            .into_iter()
            .collect();
        frees.sort();
        self.to_free.extend(frees);
        self.painter
            .prepare(device, queue, &jobs, size_px, output.pixels_per_point);
    }

    /// Renders the prepared overlay into `pass` (which must target the size given to prepare).
    pub fn paint(&self, pass: &mut wgpu::RenderPass<'static>) {
        self.painter.paint(pass, None);
    }

    /// Frees textures egui asked to free; call after the frame was submitted.
    pub fn finish(&mut self) {
        for id in self.to_free.drain(..) {
            self.painter.free_texture(id);
        }
    }
}
