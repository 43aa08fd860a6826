//! A scene view inside an egui UI: [`SceneCallback`] is the payload of an egui paint
//! callback that [`super::egui_paint::EguiPainter`] draws with the shared [`Renderer`] in
//! its place among egui's shapes (see [`super::egui_paint::TakeOver`]).
//!
//! Setup, once: [`super::egui_paint::install`] puts the painter and the renderer into
//! egui-wgpu's callback resources and the plugin into the egui context. Each frame: build a
//! `DrawData` and a camera whose viewport is the rectangle's size in **pixels**
//! (`rect.size() * pixels_per_point`), then
//! `ui.painter().add(SceneCallback::paint_callback(rect, data, camera))`. One renderer holds
//! one frame's buffers, so this draws one scene view per egui frame (the first).
//!
//! [`Renderer`]: super::renderer::Renderer

use std::sync::Arc;

use super::camera::Camera2D;
use super::draw::DrawData;

/// One scene to draw in an egui rectangle. Text labels of the `DrawData` are not drawn by
/// it: paint them with [`super::overlay::paint_labels`] on the same egui painter.
pub struct SceneCallback {
    /// What to draw.
    pub data: Arc<DrawData>,
    /// Camera; its viewport must be the callback rectangle's size in pixels.
    pub camera: Camera2D,
}

impl SceneCallback {
    /// Wraps a scene in an egui paint callback shape covering `rect` (egui points).
    pub fn paint_callback(
        rect: egui::Rect,
        data: Arc<DrawData>,
        camera: Camera2D,
    ) -> egui::PaintCallback {
        egui::PaintCallback {
            rect,
            callback: Arc::new(Self { data, camera }),
        }
    }
}
