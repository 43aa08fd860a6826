//! The world view: the run's scene drawn by the shared renderer in an egui paint callback,
//! with pan, zoom, picking and the editing tools on top.
//!
//! Frames: `rect` is in egui points; the camera works in physical pixels of the view
//! (`(pos - rect.min) * pixels_per_point`); the world is y up.

use std::sync::Arc;

use egui::{Color32, PointerButton, Pos2, Sense, Stroke};
use glam::Vec2;

use super::{DpnaApp, FrameMode, Gesture, Tool};
use crate::planner::eval::MoverVerdict;
use crate::render::Camera2D;
use crate::render::callback::SceneCallback;
use crate::render::overlay::{self, PxToPoints};
use crate::render::scene::{Layer, Scene, build_scene_with, fit_camera_scaled};
use crate::world::Shape;

/// Pick radius for candidates and handles, in points.
const PICK_PT: f32 = 7.0;
const HIGHLIGHT: Color32 = Color32::from_rgb(255, 170, 0);
const PREVIEW: Color32 = Color32::from_rgb(20, 110, 220);

/// Maps between egui points of the view and the camera's pixels.
#[derive(Clone, Copy)]
struct ViewMap {
    rect: egui::Rect,
    ppp: f32,
    cam: Camera2D,
}

impl ViewMap {
    fn to_px(self, p: Pos2) -> Vec2 {
        Vec2::new(
            (p.x - self.rect.min.x) * self.ppp,
            (p.y - self.rect.min.y) * self.ppp,
        )
    }
    fn px_to_pt(self, s: Vec2) -> Pos2 {
        egui::pos2(
            self.rect.min.x + s.x / self.ppp,
            self.rect.min.y + s.y / self.ppp,
        )
    }
    fn world(self, p: Pos2) -> Vec2 {
        self.cam.screen_to_world(self.to_px(p))
    }
    fn pt(self, w: Vec2) -> Pos2 {
        self.px_to_pt(self.cam.world_to_screen(w))
    }
    /// A world length in points.
    fn len_pt(self, l: f32) -> f32 {
        self.cam.world_len_to_px(l) / self.ppp
    }
}

/// Closes the polygon being drawn, if it has at least three corners.
pub(super) fn close_polygon(app: &mut DpnaApp) {
    let mut pts = std::mem::take(&mut app.polygon);
    pts.dedup_by(|a, b| (*a - *b).length() < 1e-4);
    if pts.len() >= 3 {
        let mut w = app.world.clone();
        w.obstacles.push(Shape::Polygon(pts));
        if app.apply_edit(w, None) {
            app.selected_obstacle = Some(app.world.obstacles.len() - 1);
        }
    } else if !pts.is_empty() {
        app.error = Some("a polygon needs at least 3 corners".into());
    }
}

/// Index of the candidate nearest to `pos` within the pick radius.
fn pick_candidate(app: &DpnaApp, map: ViewMap, pos: Pos2) -> Option<usize> {
    if app.timeline.mode != FrameMode::Displacements || !app.layers.has(Layer::Candidates) {
        return None;
    }
    let d = app.run.displacements.get(app.timeline.displacement)?;
    d.candidates
        .iter()
        .enumerate()
        .map(|(i, c)| (i, map.pt(c.point).distance(pos)))
        .filter(|(_, dist)| *dist <= PICK_PT)
        .min_by(|a, b| a.1.total_cmp(&b.1))
        .map(|(i, _)| i)
}

/// Index of the static obstacle under `pos` (inside, or within the pick radius).
fn pick_obstacle(app: &DpnaApp, map: ViewMap, pos: Pos2) -> Option<usize> {
    let p = map.world(pos);
    let tol = PICK_PT / map.len_pt(1.0).max(1e-6);
    app.world
        .obstacles
        .iter()
        .enumerate()
        .map(|(i, o)| (i, o.distance_to_point(p)))
        .filter(|(_, d)| *d <= tol)
        .min_by(|a, b| a.1.total_cmp(&b.1))
        .map(|(i, _)| i)
}

fn shape_from_drag(tool: Tool, a: Vec2, b: Vec2) -> Option<Shape> {
    match tool {
        Tool::Rect => {
            let (min, max) = (a.min(b), a.max(b));
            ((max - min).min_element() > 1e-3).then_some(Shape::Rect { min, max })
        }
        Tool::Circle => {
            let r = (b - a).length();
            (r > 1e-3).then_some(Shape::Circle {
                center: a,
                radius: r,
            })
        }
        _ => None,
    }
}

fn paint_shape(painter: &egui::Painter, map: ViewMap, shape: &Shape, stroke: Stroke) {
    match shape {
        Shape::Rect { min, max } => {
            let r = egui::Rect::from_two_pos(map.pt(*min), map.pt(*max));
            painter.rect_stroke(r, 0.0, stroke, egui::StrokeKind::Middle);
        }
        Shape::Circle { center, radius } => {
            painter.circle_stroke(map.pt(*center), map.len_pt(*radius), stroke);
        }
        Shape::Polygon(v) => {
            let pts: Vec<Pos2> = v.iter().map(|p| map.pt(*p)).collect();
            painter.add(egui::Shape::closed_line(pts, stroke));
        }
    }
}

/// Zooms `cam` about the cursor over `response` (wheel, pinch or Ctrl+wheel) and, when
/// `panning`, pans it by the drag; `rect` is the view's, in egui points.
pub(super) fn zoom_and_pan(
    ui: &egui::Ui,
    response: &egui::Response,
    rect: egui::Rect,
    cam: &mut Camera2D,
    panning: bool,
) {
    let ppp = ui.ctx().pixels_per_point();
    if let Some(pos) = response.hover_pos() {
        let (scroll, zoom) = ui.input(|i| (i.smooth_scroll_delta.y, i.zoom_delta()));
        let factor = zoom * (scroll * 0.002).exp();
        if (factor - 1.0).abs() > 1e-4 {
            let map = ViewMap {
                rect,
                ppp,
                cam: *cam,
            };
            cam.zoom_about(map.to_px(pos), factor);
        }
    }
    if panning {
        let d = response.drag_delta() * ppp;
        cam.pan(Vec2::new(d.x, d.y));
    }
}

/// Paints `scene` seen through `cam` into `rect` with `painter`: the scene through the shared
/// renderer, then its labels and overlay (legend, colour bar) in egui.
pub(super) fn paint_scene(
    painter: &egui::Painter,
    rect: egui::Rect,
    mut scene: Scene,
    cam: Camera2D,
) {
    // The white background is drawn by the scene renderer, opaque, not as an egui rectangle:
    // egui's shader costs several times ours per pixel on a software rasterizer.
    scene.data.background = Some([1.0; 4]);
    let labels = std::mem::take(&mut scene.data.labels);
    painter.add(SceneCallback::paint_callback(
        rect,
        Arc::new(std::mem::take(&mut scene.data)),
        cam,
    ));
    let to_points = PxToPoints {
        origin: rect.min,
        points_per_px: 1.0 / painter.ctx().pixels_per_point(),
    };
    overlay::paint_labels(painter, &labels, &cam, to_points);
    scene.paint_overlay(painter, to_points);
}

/// Draws the world view and handles its input.
pub(super) fn world_view(app: &mut DpnaApp, ui: &mut egui::Ui) {
    let rect = ui.available_rect_before_wrap();
    let response = ui.allocate_rect(rect, Sense::click_and_drag());
    let ppp = ui.ctx().pixels_per_point();
    let size_px = Vec2::new(rect.width() * ppp, rect.height() * ppp).max(Vec2::ONE);

    let mut cam = match (app.camera, app.pending_view.take()) {
        // A lesson's view box, once.
        (_, Some(b)) => crate::render::scene::fit_camera_to(
            b.min,
            b.max,
            app.fit_layers(),
            size_px,
            app.ui_scale,
        ),
        (Some(c), None) if !app.fit_request => Camera2D {
            viewport: size_px,
            ..c
        },
        _ => fit_camera_scaled(&app.run, app.fit_layers(), size_px, app.ui_scale),
    };
    app.fit_request = false;

    // Pan with the middle or right button, or the pan tool.
    let panning = response.dragged_by(PointerButton::Middle)
        || response.dragged_by(PointerButton::Secondary)
        || (app.tool == Tool::Pan && response.dragged_by(PointerButton::Primary));
    zoom_and_pan(ui, &response, rect, &mut cam, panning);
    app.camera = Some(cam);
    app.view_rect = Some(rect);
    let map = ViewMap { rect, ppp, cam };

    let pointer = response.hover_pos().or(response.interact_pointer_pos());
    app.cursor_world = pointer.map(|p| map.world(p));
    app.hovered_candidate = response
        .hover_pos()
        .and_then(|p| pick_candidate(app, map, p));

    handle_tool(app, &response, map);

    // Draw: background, the scene through the shared renderer, then egui overlays.
    let painter = ui.painter_at(rect);
    let scene = build_scene_with(
        &app.run,
        app.scene_frame(),
        app.shown_layers(),
        size_px,
        &app.scene_options(cam, app.ui_scale),
    );
    paint_scene(&painter, rect, scene, cam);
    paint_overlays(app, &painter, map, pointer);
    // Predict mode: the guess at this displacement, and the candidate it stands for.
    if let Some(g) = app
        .predict
        .as_ref()
        .and_then(|p| p.at(app.timeline.displacement))
        && app.timeline.mode == FrameMode::Displacements
    {
        let color = egui::Color32::from_rgb(230, 120, 0);
        let at = map.pt(g.point);
        painter.circle_stroke(at, 7.0, egui::Stroke::new(2.0, color));
        if let Some(c) = app
            .run
            .displacements
            .get(app.timeline.displacement)
            .and_then(|d| d.candidates.get(g.candidate))
        {
            painter.line_segment([at, map.pt(c.point)], egui::Stroke::new(1.5, color));
        }
        painter.text(
            at + egui::vec2(9.0, -9.0),
            egui::Align2::LEFT_BOTTOM,
            "your guess",
            egui::FontId::proportional(13.0),
            color,
        );
    }

    if let Some(i) = app.hovered_candidate
        && let Some(c) = app
            .run
            .displacements
            .get(app.timeline.displacement)
            .and_then(|d| d.candidates.get(i))
    {
        let t = c.terms;
        response.on_hover_ui_at_pointer(|ui| {
            ui.label(egui::RichText::new(format!("candidate #{i}")).strong());
            ui.monospace(format!("u = ({:.2}, {:.2})", c.point.x, c.point.y));
            ui.monospace(format!("F      = {}", fmt_f(t.f)));
            ui.monospace(format!("d^of   = {:.3}", t.d_of));
            if let Some(r) = t.route() {
                ui.monospace(format!("d_route = {r:.3}"));
            }
            ui.monospace(format!("α/d^O  = {:.3}", t.repulsion));
            ui.monospace(format!("α·C    = {:.3}", t.revisit));
            ui.monospace(format!("B      = {}", fmt_f(t.b)));
            if t.outside_dp {
                ui.label("outside the DP (B = ∞)");
            }
            if t.unsafe_path {
                ui.label("unsafe path for the body (B = ∞)");
            }
            match t.mover {
                MoverVerdict::Conflict => {
                    ui.label(format!(
                        "meets a moving obstacle where it is predicted then (B = ∞; a gap of {:.2} or less)",
                        t.mover_clearance
                    ));
                }
                MoverVerdict::Unchecked => {
                    ui.label(
                        "not checked against the moving obstacles: its F without them is not \
                         below the chosen one's, so none could make it win",
                    );
                }
                MoverVerdict::Clear => {}
            }
        });
    } else if app.tool != Tool::Select && app.tool != Tool::Pan {
        ui.ctx().set_cursor_icon(egui::CursorIcon::Crosshair);
    } else if app.tool == Tool::Pan {
        ui.ctx().set_cursor_icon(egui::CursorIcon::Grab);
    }
}

/// F or B as text (∞ for infinite values).
pub(super) fn fmt_f(v: f32) -> String {
    if v.is_finite() {
        format!("{v:.3}")
    } else {
        "∞".into()
    }
}

fn handle_tool(app: &mut DpnaApp, response: &egui::Response, map: ViewMap) {
    let primary_click = response.clicked_by(PointerButton::Primary);
    let pos = response.interact_pointer_pos();
    let near = |w: Vec2, p: Pos2| map.pt(w).distance(p) <= PICK_PT * 1.6;
    match app.tool {
        // Predict mode: a click where the choice is hidden is a guess.
        _ if primary_click && app.predict_hides() => {
            if let Some(p) = pos {
                app.predict_at(map.world(p));
            }
        }
        Tool::Select => {
            if response.drag_started_by(PointerButton::Primary)
                && let Some(p) = pos
            {
                if near(app.world.start.position, p) {
                    app.gesture = Some(Gesture::Start);
                } else if near(app.world.final_goal(), p) {
                    app.gesture = Some(Gesture::Goal);
                }
            }
            if primary_click && let Some(p) = pos {
                if let Some(c) = pick_candidate(app, map, p) {
                    app.selected_candidate = Some(c);
                } else {
                    app.selected_obstacle = pick_obstacle(app, map, p);
                }
            }
        }
        Tool::Rect | Tool::Circle => {
            if response.drag_started_by(PointerButton::Primary)
                && let Some(p) = pos
            {
                app.gesture = Some(Gesture::Shape(map.world(p), map.world(p)));
            }
            if let Some(Gesture::Shape(_, b)) = &mut app.gesture
                && let Some(p) = pos
            {
                *b = map.world(p);
            }
            if response.drag_stopped_by(PointerButton::Primary)
                && let Some(Gesture::Shape(a, b)) = app.gesture.take()
                && let Some(shape) = shape_from_drag(app.tool, a, b)
            {
                let mut w = app.world.clone();
                w.obstacles.push(shape);
                if app.apply_edit(w, None) {
                    app.selected_obstacle = Some(app.world.obstacles.len() - 1);
                }
            }
        }
        Tool::Polygon => {
            if response.double_clicked_by(PointerButton::Primary) {
                close_polygon(app);
            } else if primary_click && let Some(p) = pos {
                app.polygon.push(map.world(p));
            }
        }
        Tool::Start => {
            if (primary_click || response.dragged_by(PointerButton::Primary))
                && let Some(p) = pos
            {
                app.gesture = Some(Gesture::Start);
                move_start(app, map.world(p));
            }
        }
        Tool::Goal => {
            if (primary_click || response.dragged_by(PointerButton::Primary))
                && let Some(p) = pos
            {
                app.gesture = Some(Gesture::Goal);
                app.move_goal(map.world(p));
            }
        }
        Tool::Pan => {}
    }
    if app.tool == Tool::Select
        && response.dragged_by(PointerButton::Primary)
        && let Some(p) = pos
    {
        match app.gesture {
            Some(Gesture::Start) => move_start(app, map.world(p)),
            Some(Gesture::Goal) => app.move_goal(map.world(p)),
            _ => {}
        }
    }
    if response.drag_stopped() || primary_click {
        if !matches!(app.gesture, Some(Gesture::Shape(..))) {
            app.gesture = None;
        }
        app.end_edit();
    }
}

fn move_start(app: &mut DpnaApp, p: Vec2) {
    let mut w = app.world.clone();
    w.start.position = p;
    app.apply_edit(w, Some("start"));
}

fn paint_overlays(app: &DpnaApp, painter: &egui::Painter, map: ViewMap, pointer: Option<Pos2>) {
    if let Some(i) = app.selected_obstacle
        && let Some(o) = app.world.obstacles.get(i)
    {
        paint_shape(painter, map, o, Stroke::new(3.0, HIGHLIGHT));
    }
    if let Some(Gesture::Shape(a, b)) = app.gesture
        && let Some(s) = shape_from_drag(app.tool, a, b)
    {
        paint_shape(painter, map, &s, Stroke::new(2.0, PREVIEW));
    }
    if !app.polygon.is_empty() {
        let mut pts: Vec<Pos2> = app.polygon.iter().map(|p| map.pt(*p)).collect();
        if let Some(p) = pointer {
            pts.push(p);
        }
        painter.add(egui::Shape::line(pts.clone(), Stroke::new(2.0, PREVIEW)));
        for p in &pts[..app.polygon.len()] {
            painter.circle_filled(*p, 3.5, PREVIEW);
        }
    }
    if app.timeline.mode == FrameMode::Displacements
        && let Some(d) = app.run.displacements.get(app.timeline.displacement)
    {
        for (i, color) in [
            (app.hovered_candidate, Color32::from_rgb(0, 0, 0)),
            (app.selected_candidate, HIGHLIGHT),
        ] {
            if let Some(c) = i.and_then(|i| d.candidates.get(i)) {
                painter.circle_stroke(map.pt(c.point), 6.0, Stroke::new(2.0, color));
            }
        }
    }
    if matches!(app.tool, Tool::Select | Tool::Start | Tool::Goal) {
        for w in [app.world.start.position, app.world.final_goal()] {
            painter.circle_stroke(map.pt(w), PICK_PT * 1.6, Stroke::new(1.0, Color32::GRAY));
        }
    }
}
