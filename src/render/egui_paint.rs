//! Painting egui's output (text, widgets, plots) with our own pipeline instead of
//! egui-wgpu's, because egui-wgpu's fragment shader is very expensive on a software
//! rasterizer: measured on lavapipe at 1280x720, one translucent full-window rectangle costs
//! about 30 ms through egui-wgpu and about 1.2 ms through `shaders/egui_mesh.wgsl` (see that
//! file for why). On a GPU both are free; the pixels are the same up to texture filtering.
//!
//! Two users:
//! - [`crate::render::EguiOverlay`] (headless frames) owns an [`EguiPainter`] and feeds it
//!   every texture delta itself.
//! - The application window: egui-wgpu still owns the surface and the render pass, but the
//!   egui plugin [`TakeOver`] replaces the shapes of every pass by one paint callback
//!   ([`FrameCallback`]) that draws them, in egui's order, with the [`EguiPainter`] stored in
//!   egui-wgpu's callback resources (see [`install`]). Scene views inside the UI
//!   ([`crate::render::callback::SceneCallback`]) are drawn by it in their place in that
//!   order. Texture updates are copied from egui's output and queued until a frame is
//!   painted, so none is lost when a frame is not.

use std::ops::Range;
use std::sync::{Arc, Mutex};

use egui::epaint::{ImageData, ImageDelta, Primitive};
use egui::{ClippedPrimitive, TextureId};
use egui_wgpu::wgpu;

use super::callback::SceneCallback;
use super::renderer::{GrowBuffer, MAX_VIEWS, Renderer};

/// Source of `shaders/egui_mesh.wgsl`.
pub const EGUI_MESH_WGSL: &str = include_str!("../../shaders/egui_mesh.wgsl");

/// `Globals` of `shaders/egui_mesh.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Debug, bytemuck::Pod, bytemuck::Zeroable)]
struct Globals {
    /// The target's size in egui points.
    screen_size: [f32; 2],
    _pad: [f32; 2],
}

/// One texture on the GPU.
struct GpuTexture {
    texture: wgpu::Texture,
    bind_group: wgpu::BindGroup,
}

/// What [`EguiPainter::paint`] does, in order.
enum Draw {
    /// A mesh: `indices` into the index buffer (already offset to its vertices).
    Mesh {
        scissor: [u32; 4],
        indices: Range<u32>,
        texture: TextureId,
    },
    /// Scene view `view` prepared in the [`Renderer`], drawn into `viewport` (pixels).
    Scene {
        scissor: [u32; 4],
        viewport: [u32; 4],
        view: usize,
    },
}

/// Draws tessellated egui output ([`ClippedPrimitive`]s) into a non-sRGB target with
/// `shaders/egui_mesh.wgsl`. Holds the textures egui asked for (by [`TextureId`]) and one
/// frame's vertex and index buffers: call [`Self::set_texture`] for each texture delta, then
/// [`Self::prepare`], then [`Self::paint`].
pub struct EguiPainter {
    pipeline: wgpu::RenderPipeline,
    globals: wgpu::Buffer,
    globals_bind_group: wgpu::BindGroup,
    texture_layout: wgpu::BindGroupLayout,
    sampler_linear: wgpu::Sampler,
    sampler_nearest: wgpu::Sampler,
    textures: std::collections::HashMap<TextureId, GpuTexture>,
    vertices: GrowBuffer,
    indices: GrowBuffer,
    /// This frame's meshes, concatenated (kept between frames to reuse the allocation).
    cpu_vertices: Vec<egui::epaint::Vertex>,
    cpu_indices: Vec<u32>,
    draws: Vec<Draw>,
    target_px: [u32; 2],
    /// Textures to free before the next frame (see [`FrameCallback`]).
    to_free: Vec<TextureId>,
}

impl EguiPainter {
    /// Creates the pipeline for targets of `format` (non-sRGB: blending happens in gamma
    /// space, as egui expects).
    pub fn new(device: &wgpu::Device, format: wgpu::TextureFormat) -> Self {
        let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("dpna egui_mesh.wgsl"),
            source: wgpu::ShaderSource::Wgsl(EGUI_MESH_WGSL.into()),
        });
        let globals_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("dpna egui globals layout"),
            entries: &[wgpu::BindGroupLayoutEntry {
                binding: 0,
                visibility: wgpu::ShaderStages::VERTEX,
                ty: wgpu::BindingType::Buffer {
                    ty: wgpu::BufferBindingType::Uniform,
                    has_dynamic_offset: false,
                    min_binding_size: None,
                },
                count: None,
            }],
        });
        let texture_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("dpna egui texture layout"),
            entries: &[
                wgpu::BindGroupLayoutEntry {
                    binding: 0,
                    visibility: wgpu::ShaderStages::FRAGMENT,
                    ty: wgpu::BindingType::Texture {
                        sample_type: wgpu::TextureSampleType::Float { filterable: true },
                        view_dimension: wgpu::TextureViewDimension::D2,
                        multisampled: false,
                    },
                    count: None,
                },
                wgpu::BindGroupLayoutEntry {
                    binding: 1,
                    visibility: wgpu::ShaderStages::FRAGMENT,
                    ty: wgpu::BindingType::Sampler(wgpu::SamplerBindingType::Filtering),
                    count: None,
                },
            ],
        });
        let globals = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("dpna egui globals"),
            size: std::mem::size_of::<Globals>() as u64,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let globals_bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("dpna egui globals bind group"),
            layout: &globals_layout,
            entries: &[wgpu::BindGroupEntry {
                binding: 0,
                resource: globals.as_entire_binding(),
            }],
        });
        let layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("dpna egui pipeline layout"),
            bind_group_layouts: &[Some(&globals_layout), Some(&texture_layout)],
            immediate_size: 0,
        });
        // egui::epaint::Vertex: pos (2 x f32), uv (2 x f32), color (Color32, premultiplied).
        let attributes = wgpu::vertex_attr_array![0 => Float32x2, 1 => Float32x2, 2 => Unorm8x4];
        let pipeline = device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
            label: Some("dpna egui pipeline"),
            layout: Some(&layout),
            vertex: wgpu::VertexState {
                module: &module,
                entry_point: Some("vs_main"),
                compilation_options: Default::default(),
                buffers: &[Some(wgpu::VertexBufferLayout {
                    array_stride: std::mem::size_of::<egui::epaint::Vertex>() as u64,
                    step_mode: wgpu::VertexStepMode::Vertex,
                    attributes: &attributes,
                })],
            },
            primitive: wgpu::PrimitiveState {
                topology: wgpu::PrimitiveTopology::TriangleList,
                cull_mode: None,
                ..Default::default()
            },
            depth_stencil: None,
            multisample: wgpu::MultisampleState::default(),
            fragment: Some(wgpu::FragmentState {
                module: &module,
                entry_point: Some("fs_main"),
                compilation_options: Default::default(),
                // egui's blending: premultiplied colour; alpha accumulates coverage.
                targets: &[Some(wgpu::ColorTargetState {
                    format,
                    blend: Some(wgpu::BlendState {
                        color: wgpu::BlendComponent {
                            src_factor: wgpu::BlendFactor::One,
                            dst_factor: wgpu::BlendFactor::OneMinusSrcAlpha,
                            operation: wgpu::BlendOperation::Add,
                        },
                        alpha: wgpu::BlendComponent {
                            src_factor: wgpu::BlendFactor::OneMinusDstAlpha,
                            dst_factor: wgpu::BlendFactor::One,
                            operation: wgpu::BlendOperation::Add,
                        },
                    }),
                    write_mask: wgpu::ColorWrites::ALL,
                })],
            }),
            multiview_mask: None,
            cache: None,
        });
        let sampler = |filter: wgpu::FilterMode| {
            device.create_sampler(&wgpu::SamplerDescriptor {
                label: Some("dpna egui sampler"),
                mag_filter: filter,
                min_filter: filter,
                address_mode_u: wgpu::AddressMode::ClampToEdge,
                address_mode_v: wgpu::AddressMode::ClampToEdge,
                ..Default::default()
            })
        };
        let usage = wgpu::BufferUsages::VERTEX;
        Self {
            pipeline,
            globals,
            globals_bind_group,
            texture_layout,
            sampler_linear: sampler(wgpu::FilterMode::Linear),
            sampler_nearest: sampler(wgpu::FilterMode::Nearest),
            textures: Default::default(),
            vertices: GrowBuffer::new(device, "dpna egui vertices", usage, 1 << 16),
            indices: GrowBuffer::new(
                device,
                "dpna egui indices",
                wgpu::BufferUsages::INDEX,
                1 << 16,
            ),
            cpu_vertices: Vec::new(),
            cpu_indices: Vec::new(),
            draws: Vec::new(),
            target_px: [1, 1],
            to_free: Vec::new(),
        }
    }

    /// Applies one of egui's texture updates: a whole image (creates or replaces texture
    /// `id`) or a patch at `delta.pos` of an existing one. A patch of an unknown texture, or
    /// one that does not fit, is ignored (egui always sends the whole image first).
    pub fn set_texture(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        id: TextureId,
        delta: &ImageDelta,
    ) {
        let ImageData::Color(image) = &delta.image;
        let [w, h] = image.size.map(|s| s as u32);
        if w == 0 || h == 0 {
            return;
        }
        let origin = match delta.pos {
            Some([x, y]) => {
                let Some(t) = self.textures.get(&id) else {
                    return;
                };
                let size = t.texture.size();
                if x as u32 + w > size.width || y as u32 + h > size.height {
                    return;
                }
                wgpu::Origin3d {
                    x: x as u32,
                    y: y as u32,
                    z: 0,
                }
            }
            None => {
                let texture = device.create_texture(&wgpu::TextureDescriptor {
                    label: Some("dpna egui texture"),
                    size: wgpu::Extent3d {
                        width: w,
                        height: h,
                        depth_or_array_layers: 1,
                    },
                    mip_level_count: 1,
                    sample_count: 1,
                    dimension: wgpu::TextureDimension::D2,
                    format: wgpu::TextureFormat::Rgba8Unorm,
                    usage: wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::COPY_DST,
                    view_formats: &[],
                });
                let nearest = delta.options.magnification == egui::TextureFilter::Nearest;
                let bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
                    label: Some("dpna egui texture bind group"),
                    layout: &self.texture_layout,
                    entries: &[
                        wgpu::BindGroupEntry {
                            binding: 0,
                            resource: wgpu::BindingResource::TextureView(
                                &texture.create_view(&Default::default()),
                            ),
                        },
                        wgpu::BindGroupEntry {
                            binding: 1,
                            resource: wgpu::BindingResource::Sampler(if nearest {
                                &self.sampler_nearest
                            } else {
                                &self.sampler_linear
                            }),
                        },
                    ],
                });
                self.textures.insert(
                    id,
                    GpuTexture {
                        texture,
                        bind_group,
                    },
                );
                wgpu::Origin3d::ZERO
            }
        };
        let texture = &self.textures[&id].texture;
        queue.write_texture(
            wgpu::TexelCopyTextureInfo {
                texture,
                mip_level: 0,
                origin,
                aspect: wgpu::TextureAspect::All,
            },
            bytemuck::cast_slice(image.pixels.as_slice()),
            wgpu::TexelCopyBufferLayout {
                offset: 0,
                bytes_per_row: Some(4 * w),
                rows_per_image: Some(h),
            },
            wgpu::Extent3d {
                width: w,
                height: h,
                depth_or_array_layers: 1,
            },
        );
    }

    /// Forgets texture `id`.
    pub fn free_texture(&mut self, id: TextureId) {
        self.textures.remove(&id);
    }

    /// Uploads the meshes of `primitives` for a target of `target_px` pixels at
    /// `pixels_per_point`. The k-th paint callback that is a [`SceneCallback`] becomes a
    /// draw of the [`Renderer`]'s scene view k (which must already be prepared, with
    /// [`Renderer::prepare_view`] in the same order), for the first [`MAX_VIEWS`]; other
    /// callbacks are skipped.
    pub fn prepare(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        primitives: &[ClippedPrimitive],
        target_px: [u32; 2],
        pixels_per_point: f32,
    ) {
        self.target_px = target_px;
        self.draws.clear();
        let mut vertices = std::mem::take(&mut self.cpu_vertices);
        let mut indices = std::mem::take(&mut self.cpu_indices);
        vertices.clear();
        indices.clear();
        let mut scenes = 0;
        for p in primitives {
            let scissor = scissor_px(p.clip_rect, pixels_per_point, target_px);
            if scissor[2] == 0 || scissor[3] == 0 {
                if matches!(&p.primitive, Primitive::Callback(cb) if cb.callback.downcast_ref::<SceneCallback>().is_some())
                {
                    scenes += 1;
                }
                continue;
            }
            match &p.primitive {
                Primitive::Mesh(mesh) => {
                    if mesh.indices.is_empty() || !self.textures.contains_key(&mesh.texture_id) {
                        continue;
                    }
                    let start = indices.len() as u32;
                    // The indices are offset here rather than by a base vertex in the draw:
                    // WebGL2 has no base vertex.
                    let base = vertices.len() as u32;
                    vertices.extend_from_slice(&mesh.vertices);
                    indices.extend(mesh.indices.iter().map(|i| i + base));
                    self.draws.push(Draw::Mesh {
                        scissor,
                        indices: start..indices.len() as u32,
                        texture: mesh.texture_id,
                    });
                }
                Primitive::Callback(cb) => {
                    if cb.callback.downcast_ref::<SceneCallback>().is_none() {
                        continue;
                    }
                    // Counted before the clip test, as `scene_callbacks` counts them.
                    let view = scenes;
                    scenes += 1;
                    let v = scissor_px(cb.rect, pixels_per_point, target_px);
                    if view < MAX_VIEWS && v[2] > 0 && v[3] > 0 {
                        self.draws.push(Draw::Scene {
                            scissor,
                            viewport: v,
                            view,
                        });
                    }
                }
            }
        }
        self.vertices
            .write(device, queue, bytemuck::cast_slice(&vertices));
        self.indices
            .write(device, queue, bytemuck::cast_slice(&indices));
        self.cpu_vertices = vertices;
        self.cpu_indices = indices;
        let globals = Globals {
            screen_size: [
                target_px[0] as f32 / pixels_per_point,
                target_px[1] as f32 / pixels_per_point,
            ],
            _pad: [0.0; 2],
        };
        queue.write_buffer(&self.globals, 0, bytemuck::bytes_of(&globals));
    }

    /// Draws what [`Self::prepare`] uploaded into `pass` (whose target is the `target_px`
    /// given there), the scenes with `scene`. Leaves the viewport and scissor at the whole
    /// target.
    pub fn paint(&self, pass: &mut wgpu::RenderPass<'_>, scene: Option<&Renderer>) {
        let [tw, th] = self.target_px;
        let mut bound = false;
        for draw in &self.draws {
            match draw {
                Draw::Mesh {
                    scissor,
                    indices,
                    texture,
                } => {
                    let Some(t) = self.textures.get(texture) else {
                        continue;
                    };
                    if !bound {
                        pass.set_viewport(0.0, 0.0, tw as f32, th as f32, 0.0, 1.0);
                        pass.set_pipeline(&self.pipeline);
                        pass.set_bind_group(0, &self.globals_bind_group, &[]);
                        pass.set_vertex_buffer(0, self.vertices.buffer.slice(..));
                        pass.set_index_buffer(
                            self.indices.buffer.slice(..),
                            wgpu::IndexFormat::Uint32,
                        );
                        bound = true;
                    }
                    let [x, y, w, h] = *scissor;
                    pass.set_scissor_rect(x, y, w, h);
                    pass.set_bind_group(1, &t.bind_group, &[]);
                    pass.draw_indexed(indices.clone(), 0, 0..1);
                }
                Draw::Scene {
                    scissor,
                    viewport,
                    view,
                } => {
                    let Some(renderer) = scene else {
                        continue;
                    };
                    let [x, y, w, h] = *viewport;
                    pass.set_viewport(x as f32, y as f32, w as f32, h as f32, 0.0, 1.0);
                    renderer.paint_at(pass, *view, [x, y], *scissor);
                    bound = false;
                }
            }
        }
        pass.set_viewport(0.0, 0.0, tw as f32, th as f32, 0.0, 1.0);
        pass.set_scissor_rect(0, 0, tw, th);
    }
}

/// The scene views among `primitives`, in paint order: the k-th is the [`Renderer`]'s view k
/// (the first [`MAX_VIEWS`]).
fn scene_callbacks(primitives: &[ClippedPrimitive]) -> impl Iterator<Item = &SceneCallback> {
    primitives
        .iter()
        .filter_map(|p| match &p.primitive {
            Primitive::Callback(cb) => cb.callback.downcast_ref::<SceneCallback>(),
            Primitive::Mesh(_) => None,
        })
        .take(MAX_VIEWS)
}

/// `rect` (egui points) in pixels of a `target_px` target, as egui-wgpu rounds it:
/// `[x, y, width, height]`, clamped to the target.
fn scissor_px(rect: egui::Rect, pixels_per_point: f32, target_px: [u32; 2]) -> [u32; 4] {
    let round = |v: f32, max: u32| ((v * pixels_per_point).round().max(0.0) as u32).min(max);
    let x0 = round(rect.min.x, target_px[0]);
    let y0 = round(rect.min.y, target_px[1]);
    let x1 = round(rect.max.x, target_px[0]).max(x0);
    let y1 = round(rect.max.y, target_px[1]).max(y0);
    [x0, y0, x1 - x0, y1 - y0]
}

/// One texture change of egui's, in the order egui made them.
#[derive(Clone)]
enum TextureUpdate {
    Set(TextureId, ImageDelta),
    Free(TextureId),
}

/// Texture changes copied from egui's output by [`TakeOver`] and not yet applied by a
/// painted frame: shared between the plugin and every [`FrameCallback`], so that none is
/// lost when a frame is not painted.
#[derive(Clone, Default)]
struct PendingTextures(Arc<Mutex<Vec<TextureUpdate>>>);

/// The paint callback that [`TakeOver`] leaves as egui's only shape: every primitive of the
/// pass, drawn by the [`EguiPainter`] of the callback resources.
pub struct FrameCallback {
    primitives: Vec<ClippedPrimitive>,
    pixels_per_point: f32,
    pending: PendingTextures,
}

impl egui_wgpu::CallbackTrait for FrameCallback {
    fn prepare(
        &self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        screen: &egui_wgpu::ScreenDescriptor,
        _egui_encoder: &mut wgpu::CommandEncoder,
        resources: &mut egui_wgpu::CallbackResources,
    ) -> Vec<wgpu::CommandBuffer> {
        // Every scene view of the frame, each into its own view of the renderer.
        if let Some(renderer) = resources.get_mut::<Renderer>() {
            for (view, s) in scene_callbacks(&self.primitives).enumerate() {
                renderer.prepare_view(view, device, queue, &s.data, &s.camera);
            }
        }
        if let Some(painter) = resources.get_mut::<EguiPainter>() {
            // Frees wait for the frame after the one that asked for them (egui's rule).
            for id in std::mem::take(&mut painter.to_free) {
                painter.free_texture(id);
            }
            for update in std::mem::take(&mut *lock(&self.pending.0)) {
                match update {
                    TextureUpdate::Set(id, delta) => painter.set_texture(device, queue, id, &delta),
                    TextureUpdate::Free(id) => painter.to_free.push(id),
                }
            }
            painter.prepare(
                device,
                queue,
                &self.primitives,
                screen.size_in_pixels,
                self.pixels_per_point,
            );
        }
        Vec::new()
    }

    fn paint(
        &self,
        _info: egui::PaintCallbackInfo,
        pass: &mut wgpu::RenderPass<'static>,
        resources: &egui_wgpu::CallbackResources,
    ) {
        if let Some(painter) = resources.get::<EguiPainter>() {
            painter.paint(pass, resources.get::<Renderer>());
        }
    }
}

fn lock<T>(m: &Mutex<T>) -> std::sync::MutexGuard<'_, T> {
    m.lock().unwrap_or_else(|e| e.into_inner())
}

/// Puts an [`EguiPainter`] and the scene [`Renderer`] for `render_state`'s target format into
/// egui-wgpu's callback resources, and the [`TakeOver`] plugin that uses them into `ctx`.
pub fn install(render_state: &egui_wgpu::RenderState, ctx: &egui::Context) {
    let format = render_state.target_format;
    let painter = EguiPainter::new(&render_state.device, format);
    let renderer = Renderer::new(&render_state.device, format);
    {
        let mut egui_renderer = render_state.renderer.write();
        egui_renderer.callback_resources.insert(painter);
        egui_renderer.callback_resources.insert(renderer);
    }
    ctx.add_plugin(TakeOver::default());
}

/// An egui plugin that, at the end of every pass, tessellates egui's shapes itself and
/// replaces them with one [`FrameCallback`] that draws them (and the [`SceneCallback`]s among
/// them) with the [`EguiPainter`] put in place by [`install`], which adds the plugin. Texture changes still reach
/// egui-wgpu as well; the painter keeps its own copies.
#[derive(Default)]
pub struct TakeOver {
    pending: PendingTextures,
    /// Whether the painter has had the whole font atlas: a plugin added after the first pass
    /// missed egui's first (whole) atlas upload, so it sends one itself.
    font_sent: bool,
}

impl egui::Plugin for TakeOver {
    fn debug_name(&self) -> &'static str {
        "dpna egui_paint::TakeOver"
    }

    fn output_hook(&mut self, ctx: &egui::Context, output: &mut egui::FullOutput) {
        let shapes = std::mem::take(&mut output.shapes);
        let primitives = ctx.tessellate(shapes, output.pixels_per_point);
        {
            let mut pending = lock(&self.pending.0);
            // Sorted, so that the textures are made in the same order every run.
            let font = TextureId::default();
            let whole_font = output
                .textures_delta
                .set
                .get(&font)
                .is_some_and(|ds| ds.iter().any(|d| d.is_whole()));
            if !self.font_sent && !whole_font {
                let image = ctx.fonts(|f| f.image());
                let options = egui::epaint::textures::TextureOptions::LINEAR;
                pending.push(TextureUpdate::Set(font, ImageDelta::full(image, options)));
            }
            self.font_sent = true;
            let mut sets: Vec<_> = output.textures_delta.set.iter().collect();
            sets.sort_by_key(|(id, _)| *id);
            for (id, deltas) in sets {
                pending.extend(deltas.iter().map(|d| TextureUpdate::Set(*id, d.clone())));
            }
            let mut frees: Vec<_> = output.textures_delta.free.iter().copied().collect();
            frees.sort();
            pending.extend(frees.into_iter().map(TextureUpdate::Free));
        }
        let screen = ctx.viewport_rect();
        output.shapes = vec![egui::epaint::ClippedShape {
            clip_rect: screen,
            transform_after_tessellation: egui::emath::TSTransform::IDENTITY,
            shape: egui::Shape::Callback(egui_wgpu::Callback::new_paint_callback(
                screen,
                FrameCallback {
                    primitives,
                    pixels_per_point: output.pixels_per_point,
                    pending: self.pending.clone(),
                },
            )),
        }];
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::render::{Camera2D, DrawData};
    use glam::Vec2;

    /// The CPU adapter (lavapipe), which CI installs.
    fn cpu() -> crate::headless::HeadlessRenderer {
        let Ok(h) = crate::headless::HeadlessRenderer::new_cpu() else {
            panic!("no CPU adapter: install mesa-vulkan-drivers (see .ci/run)");
        };
        h
    }

    /// A painter and a scene renderer for the `Rgba8Unorm` targets of [`paint_64x48`].
    fn painter_and_scene(device: &wgpu::Device) -> (EguiPainter, Renderer) {
        let format = wgpu::TextureFormat::Rgba8Unorm;
        (
            EguiPainter::new(device, format),
            Renderer::new(device, format),
        )
    }

    #[test]
    fn a_scene_reaching_past_the_target_is_clipped_to_it() {
        let h = cpu();
        let (device, queue) = (h.device(), h.queue());
        let (mut painter, mut scene) = painter_and_scene(device);
        // A 64x48 target; a 50x40-point scene view at (30, 20), 1.5 pixels per point, reaches
        // past its right and bottom edges (75x60 pixels from (45, 30)).
        let mut data = DrawData::new();
        data.background = Some([1.0, 0.0, 0.0, 1.0]);
        data.rect(
            Vec2::ZERO,
            Vec2::new(10.0, 10.0),
            [0.0, 0.0, 1.0, 1.0],
            None,
        );
        let camera = Camera2D::fit(Vec2::ZERO, Vec2::splat(10.0), Vec2::new(75.0, 60.0), 0.0);
        let rect = egui::Rect::from_min_size(egui::pos2(30.0, 20.0), egui::vec2(50.0, 40.0));
        scene.prepare(device, queue, &data, &camera);
        let primitives = [ClippedPrimitive {
            clip_rect: rect,
            primitive: Primitive::Callback(SceneCallback::paint_callback(
                rect,
                Arc::new(data),
                camera,
            )),
        }];
        let pixels = paint_64x48(device, queue, &mut painter, &scene, &primitives, 1.5);
        let at = |x: usize, y: usize| &pixels[(y * 64 + x) * 4..(y * 64 + x) * 4 + 3];
        // The scene fills the target from (45, 30) on (its background red, or its blue
        // square), and nothing of it lands outside: the rest stays the cleared white.
        for y in 0..48 {
            for x in 0..64 {
                let p = at(x, y);
                if x >= 46 && y >= 31 {
                    assert!(p == [255, 0, 0] || p == [0, 0, 255], "({x}, {y}) {p:?}");
                } else if x < 45 || y < 30 {
                    assert_eq!(p, [255, 255, 255], "({x}, {y}) outside the view");
                }
            }
        }
    }

    /// `primitives` painted by `painter` (scenes from `scene`) into a white 64x48 target at
    /// `pixels_per_point`: its RGBA pixels.
    fn paint_64x48(
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        painter: &mut EguiPainter,
        scene: &Renderer,
        primitives: &[ClippedPrimitive],
        pixels_per_point: f32,
    ) -> Vec<u8> {
        let format = wgpu::TextureFormat::Rgba8Unorm;
        painter.prepare(device, queue, primitives, [64, 48], pixels_per_point);
        let target = device.create_texture(&wgpu::TextureDescriptor {
            label: None,
            size: wgpu::Extent3d {
                width: 64,
                height: 48,
                depth_or_array_layers: 1,
            },
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format,
            usage: wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::COPY_SRC,
            view_formats: &[],
        });
        let readback = device.create_buffer(&wgpu::BufferDescriptor {
            label: None,
            size: 64 * 4 * 48,
            usage: wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ,
            mapped_at_creation: false,
        });
        let view = target.create_view(&Default::default());
        let scope = device.push_error_scope(wgpu::ErrorFilter::Validation);
        let mut encoder = device.create_command_encoder(&Default::default());
        {
            let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: None,
                color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                    view: &view,
                    depth_slice: None,
                    resolve_target: None,
                    ops: wgpu::Operations {
                        load: wgpu::LoadOp::Clear(wgpu::Color::WHITE),
                        store: wgpu::StoreOp::Store,
                    },
                })],
                ..Default::default()
            });
            painter.paint(&mut pass, Some(scene));
        }
        encoder.copy_texture_to_buffer(
            wgpu::TexelCopyTextureInfo {
                texture: &target,
                mip_level: 0,
                origin: wgpu::Origin3d::ZERO,
                aspect: wgpu::TextureAspect::All,
            },
            wgpu::TexelCopyBufferInfo {
                buffer: &readback,
                layout: wgpu::TexelCopyBufferLayout {
                    offset: 0,
                    bytes_per_row: Some(64 * 4),
                    rows_per_image: Some(48),
                },
            },
            wgpu::Extent3d {
                width: 64,
                height: 48,
                depth_or_array_layers: 1,
            },
        );
        let submission = queue.submit([encoder.finish()]);
        let error = pollster::block_on(scope.pop());
        assert!(error.is_none(), "{error:?}");
        readback
            .slice(..)
            .map_async(wgpu::MapMode::Read, |r| r.unwrap());
        device
            .poll(wgpu::PollType::Wait {
                submission_index: Some(submission),
                timeout: None,
            })
            .unwrap();
        readback.slice(..).get_mapped_range().unwrap().to_vec()
    }

    /// Two scene views in one frame (a split view): each draws its own scene in its own
    /// rectangle.
    #[test]
    fn two_scene_views_in_one_frame_each_draw_their_own_scene() {
        let h = cpu();
        let (device, queue) = (h.device(), h.queue());
        let (mut painter, mut scene) = painter_and_scene(device);
        let camera = Camera2D::fit(Vec2::ZERO, Vec2::splat(10.0), Vec2::new(32.0, 48.0), 0.0);
        let mut primitives = Vec::new();
        for (k, colour) in [[1.0, 0.0, 0.0, 1.0], [0.0, 0.0, 1.0, 1.0]]
            .into_iter()
            .enumerate()
        {
            let mut data = DrawData::new();
            data.background = Some(colour);
            scene.prepare_view(k, device, queue, &data, &camera);
            let rect =
                egui::Rect::from_min_size(egui::pos2(32.0 * k as f32, 0.0), egui::vec2(32.0, 48.0));
            primitives.push(ClippedPrimitive {
                clip_rect: rect,
                primitive: Primitive::Callback(SceneCallback::paint_callback(
                    rect,
                    Arc::new(data),
                    camera,
                )),
            });
        }
        assert_eq!(scene_callbacks(&primitives).count(), 2);
        let pixels = paint_64x48(device, queue, &mut painter, &scene, &primitives, 1.0);
        let at = |x: usize, y: usize| &pixels[(y * 64 + x) * 4..(y * 64 + x) * 4 + 3];
        for y in 0..48 {
            assert_eq!(at(5, y), [255, 0, 0], "left view at y = {y}");
            assert_eq!(at(58, y), [0, 0, 255], "right view at y = {y}");
        }
    }

    #[test]
    fn scissors_round_and_clamp_like_egui() {
        let r = egui::Rect::from_min_max(egui::pos2(-5.0, 10.2), egui::pos2(50.6, 400.0));
        assert_eq!(scissor_px(r, 1.0, [40, 300]), [0, 10, 40, 290]);
        assert_eq!(scissor_px(r, 2.0, [1000, 1000]), [0, 20, 101, 780]);
        let inverted = egui::Rect::from_min_max(egui::pos2(30.0, 30.0), egui::pos2(10.0, 10.0));
        assert_eq!(scissor_px(inverted, 1.0, [100, 100])[2], 0);
    }
}
