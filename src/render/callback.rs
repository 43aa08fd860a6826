//! Using the [`Renderer`] inside egui: an `egui_wgpu::CallbackTrait` that prepares and paints
//! a [`DrawData`] in a rectangle of an egui UI.
//!
//! Setup, once: `render_state.renderer.write().callback_resources.insert(Renderer::new(device,
//! render_state.target_format))`. Each frame: build a `DrawData` and a camera whose viewport
//! is the rectangle's size in **pixels** (`rect.size() * pixels_per_point`), then
//! `ui.painter().add(SceneCallback::paint_callback(rect, data, camera))`. One renderer holds one
//! frame's buffers, so this draws one scene view per egui frame.

use std::sync::Arc;

use egui_wgpu::wgpu;

use super::camera::Camera2D;
use super::draw::DrawData;
use super::renderer::Renderer;

/// An egui paint callback drawing one scene with the shared [`Renderer`] found in
/// `callback_resources`. Text labels of the `DrawData` are not drawn by it: paint them with
/// [`super::overlay::paint_labels`] on the same egui painter.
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
        egui_wgpu::Callback::new_paint_callback(rect, Self { data, camera })
    }
}

impl egui_wgpu::CallbackTrait for SceneCallback {
    fn prepare(
        &self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        _screen_descriptor: &egui_wgpu::ScreenDescriptor,
        _egui_encoder: &mut wgpu::CommandEncoder,
        callback_resources: &mut egui_wgpu::CallbackResources,
    ) -> Vec<wgpu::CommandBuffer> {
        if let Some(renderer) = callback_resources.get_mut::<Renderer>() {
            renderer.prepare(device, queue, &self.data, &self.camera);
        }
        Vec::new()
    }

    fn paint(
        &self,
        info: egui::PaintCallbackInfo,
        render_pass: &mut wgpu::RenderPass<'static>,
        callback_resources: &egui_wgpu::CallbackResources,
    ) {
        if let Some(renderer) = callback_resources.get::<Renderer>() {
            let vp = info.viewport_in_pixels();
            renderer.paint_at(
                render_pass,
                [vp.left_px.max(0) as u32, vp.top_px.max(0) as u32],
            );
        }
    }
}
