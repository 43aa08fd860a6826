//! The long-lived scene renderer: pipelines and GPU buffers only; per-frame content comes in
//! as [`DrawData`].

use egui_wgpu::wgpu;
use glam::Vec2;

use super::camera::Camera2D;
use super::draw::{DrawData, Primitive};
use super::field::{DISK_SIDES, FieldGrid, FieldLayer, FieldRegion, FieldUniform};
use super::tess::{DrawCmd, Mesh, ShapeClass, ShapeVertex, tessellate};

/// Source of `shaders/shapes.wgsl`.
pub const SHAPES_WGSL: &str = include_str!("../../shaders/shapes.wgsl");
/// Source of `shaders/field.wgsl`.
pub const FIELD_WGSL: &str = include_str!("../../shaders/field.wgsl");

/// Size of the Rust `Globals`, the uniform block `Globals` of `shapes.wgsl` and `field.wgsl` (a test
/// compares it with the shaders' layout).
pub const GLOBALS_SIZE: usize = std::mem::size_of::<Globals>();

/// Uniform block shared by both shaders (`Globals` in the WGSL files).
#[repr(C)]
#[derive(Clone, Copy, Debug, bytemuck::Pod, bytemuck::Zeroable)]
struct Globals {
    screen_to_clip: [[f32; 4]; 4],
    view_proj: [[f32; 4]; 4],
}

/// A GPU buffer that grows (to the next power of two) when data outgrows it.
pub(crate) struct GrowBuffer {
    /// The current buffer (replaced when it grows).
    pub(crate) buffer: wgpu::Buffer,
    usage: wgpu::BufferUsages,
    label: &'static str,
}

impl GrowBuffer {
    /// An empty buffer of `size` bytes (at least 16) for `usage` (plus `COPY_DST`).
    pub(crate) fn new(
        device: &wgpu::Device,
        label: &'static str,
        usage: wgpu::BufferUsages,
        size: u64,
    ) -> Self {
        let usage = usage | wgpu::BufferUsages::COPY_DST;
        Self {
            buffer: device.create_buffer(&wgpu::BufferDescriptor {
                label: Some(label),
                size: size.max(16),
                usage,
                mapped_at_creation: false,
            }),
            usage,
            label,
        }
    }

    /// Uploads `bytes` (padded to 4 bytes); returns true when the buffer was reallocated.
    pub(crate) fn write(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        bytes: &[u8],
    ) -> bool {
        let needed = (bytes.len() as u64).next_multiple_of(4).max(16);
        let mut grown = false;
        if needed > self.buffer.size() {
            self.buffer = device.create_buffer(&wgpu::BufferDescriptor {
                label: Some(self.label),
                size: needed.next_power_of_two(),
                usage: self.usage,
                mapped_at_creation: false,
            });
            grown = true;
        }
        if !bytes.is_empty() {
            if bytes.len().is_multiple_of(4) {
                queue.write_buffer(&self.buffer, 0, bytes);
            } else {
                let mut padded = bytes.to_vec();
                padded.resize(bytes.len().next_multiple_of(4), 0);
                queue.write_buffer(&self.buffer, 0, &padded);
            }
        }
        grown
    }
}

/// The field layer's pipeline, shared by every view.
struct FieldPipeline {
    pipeline: wgpu::RenderPipeline,
    layout: wgpu::BindGroupLayout,
}

impl FieldPipeline {
    /// The field's pipeline (bind group 0: `globals_layout`; bind group 1: its buffers).
    fn new(
        device: &wgpu::Device,
        globals_layout: &wgpu::BindGroupLayout,
        primitive: wgpu::PrimitiveState,
        targets: &[Option<wgpu::ColorTargetState>],
    ) -> Self {
        let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("dpna field.wgsl"),
            source: wgpu::ShaderSource::Wgsl(FIELD_WGSL.into()),
        });
        let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("dpna field layout"),
            entries: &[
                uniform_entry(0, wgpu::ShaderStages::VERTEX | wgpu::ShaderStages::FRAGMENT),
                storage_entry(1),
                storage_entry(2),
                storage_entry(3),
                storage_entry(4),
            ],
        });
        let pipeline_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("dpna field pipeline layout"),
            bind_group_layouts: &[Some(globals_layout), Some(&layout)],
            immediate_size: 0,
        });
        let pipeline = device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
            label: Some("dpna field pipeline"),
            layout: Some(&pipeline_layout),
            vertex: wgpu::VertexState {
                module: &module,
                entry_point: Some("vs_main"),
                compilation_options: Default::default(),
                buffers: &[],
            },
            primitive,
            depth_stencil: None,
            multisample: wgpu::MultisampleState::default(),
            fragment: Some(wgpu::FragmentState {
                module: &module,
                entry_point: Some("fs_main"),
                compilation_options: Default::default(),
                targets,
            }),
            multiview_mask: None,
            cache: None,
        });
        Self { pipeline, layout }
    }
}

/// One view's field buffers.
struct FieldBuffers {
    uniform: wgpu::Buffer,
    cells: GrowBuffer,
    cell_points: GrowBuffer,
    ranges: GrowBuffer,
    free_len: GrowBuffer,
    bind_group: wgpu::BindGroup,
    /// Vertices of the region's cover: 3 * DISK_SIDES for a disk, 6 for a rectangle.
    vertex_count: u32,
    /// The layer the buffers hold: an unchanged field (the app repainting for a hover, the
    /// motion frames of one displacement) is neither rebuilt nor uploaded again.
    uploaded: Option<FieldLayer>,
}

impl FieldBuffers {
    /// Empty buffers bound with `layout` ([`FieldPipeline`]'s).
    fn new(device: &wgpu::Device, layout: &wgpu::BindGroupLayout) -> Self {
        let storage = wgpu::BufferUsages::STORAGE;
        let uniform = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("dpna field uniform"),
            size: std::mem::size_of::<FieldUniform>() as u64,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let cells = GrowBuffer::new(device, "dpna field cells", storage, 256);
        let cell_points = GrowBuffer::new(device, "dpna field cell points", storage, 256);
        let ranges = GrowBuffer::new(device, "dpna field ranges", storage, 256);
        let free_len = GrowBuffer::new(device, "dpna field free_len", storage, 256);
        let bind_group = bind_group_of(
            device,
            layout,
            [
                &uniform,
                &cells.buffer,
                &cell_points.buffer,
                &ranges.buffer,
                &free_len.buffer,
            ],
        );
        Self {
            uniform,
            cells,
            cell_points,
            ranges,
            free_len,
            bind_group,
            vertex_count: 0,
            uploaded: None,
        }
    }

    /// A bind group of the buffers as they are now (they are replaced when they grow).
    fn make_bind_group(
        &self,
        device: &wgpu::Device,
        layout: &wgpu::BindGroupLayout,
    ) -> wgpu::BindGroup {
        bind_group_of(
            device,
            layout,
            [
                &self.uniform,
                &self.cells.buffer,
                &self.cell_points.buffer,
                &self.ranges.buffer,
                &self.free_len.buffer,
            ],
        )
    }

    /// Uploads `layer` unless these buffers hold it already.
    fn upload(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        layout: &wgpu::BindGroupLayout,
        layer: &FieldLayer,
    ) {
        if self.uploaded.as_ref() == Some(layer) {
            return;
        }
        let grid = FieldGrid::build(layer);
        let uniform = FieldUniform::from_layer(layer, &grid);
        queue.write_buffer(&self.uniform, 0, bytemuck::bytes_of(&uniform));
        self.vertex_count = match layer.region {
            FieldRegion::Disk => 3 * DISK_SIDES,
            FieldRegion::Rect { .. } => 6,
        };
        let points: Vec<[f32; 2]> = grid.points.iter().map(|p| p.to_array()).collect();
        let mut grown = false;
        grown |= self
            .cells
            .write(device, queue, bytemuck::cast_slice(&grid.cells));
        grown |= self
            .cell_points
            .write(device, queue, bytemuck::cast_slice(&points));
        grown |= self
            .ranges
            .write(device, queue, bytemuck::cast_slice(&layer.inputs.ranges));
        grown |= self
            .free_len
            .write(device, queue, bytemuck::cast_slice(&layer.inputs.free_len));
        if grown {
            self.bind_group = self.make_bind_group(device, layout);
        }
        self.uploaded = Some(layer.clone());
    }
}

/// What one scene view needs from its prepare to its paint: the camera's uniform, the
/// tessellated scene and its buffers, and the field's.
struct View {
    globals: wgpu::Buffer,
    globals_bind_group: wgpu::BindGroup,
    vertices: GrowBuffer,
    indices: GrowBuffer,
    field: Option<FieldBuffers>,
    mesh: Mesh,
    viewport: [u32; 2],
}

impl View {
    fn new(
        device: &wgpu::Device,
        globals_layout: &wgpu::BindGroupLayout,
        field: Option<&FieldPipeline>,
    ) -> Self {
        let globals = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("dpna globals"),
            size: std::mem::size_of::<Globals>() as u64,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let globals_bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("dpna globals bind group"),
            layout: globals_layout,
            entries: &[wgpu::BindGroupEntry {
                binding: 0,
                resource: globals.as_entire_binding(),
            }],
        });
        Self {
            globals,
            globals_bind_group,
            vertices: GrowBuffer::new(device, "dpna vertices", wgpu::BufferUsages::VERTEX, 1 << 16),
            indices: GrowBuffer::new(device, "dpna indices", wgpu::BufferUsages::INDEX, 1 << 14),
            field: field.map(|f| FieldBuffers::new(device, &f.layout)),
            mesh: Mesh::default(),
            viewport: [1, 1],
        }
    }
}

/// The field's bind group: the uniform at binding 0, then the four storage buffers.
fn bind_group_of(
    device: &wgpu::Device,
    layout: &wgpu::BindGroupLayout,
    buffers: [&wgpu::Buffer; 5],
) -> wgpu::BindGroup {
    let entries: Vec<wgpu::BindGroupEntry<'_>> = buffers
        .into_iter()
        .enumerate()
        .map(|(i, b)| wgpu::BindGroupEntry {
            binding: i as u32,
            resource: b.as_entire_binding(),
        })
        .collect();
    device.create_bind_group(&wgpu::BindGroupDescriptor {
        label: Some("dpna field bind group"),
        layout,
        entries: &entries,
    })
}

/// Draws [`DrawData`] scenes. Create once per device and target format; call
/// [`Renderer::prepare`] then [`Renderer::paint`] every frame. Works the same in the window
/// (drawn by [`super::egui_paint::EguiPainter`] from egui-wgpu's `callback_resources`) and in
/// headless code.
///
/// No MSAA: anti-aliasing is analytic in the shaders, so output is deterministic.
pub struct Renderer {
    /// One pipeline per [`ShapeClass`], in `ShapeClass::ALL` order.
    shapes_pipelines: Vec<wgpu::RenderPipeline>,
    globals_layout: wgpu::BindGroupLayout,
    /// None where the device has no storage buffers in fragment shaders (WebGL2).
    field: Option<FieldPipeline>,
    /// The scene views prepared this frame (view 0 first; more are made as asked for).
    views: Vec<View>,
    target_format: wgpu::TextureFormat,
}

/// The most scene views one frame may draw (a split view draws two).
pub const MAX_VIEWS: usize = 4;

fn premultiplied_target(format: wgpu::TextureFormat) -> [Option<wgpu::ColorTargetState>; 1] {
    [Some(wgpu::ColorTargetState {
        format,
        blend: Some(wgpu::BlendState::PREMULTIPLIED_ALPHA_BLENDING),
        write_mask: wgpu::ColorWrites::ALL,
    })]
}

fn storage_entry(binding: u32) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry {
        binding,
        visibility: wgpu::ShaderStages::FRAGMENT,
        ty: wgpu::BindingType::Buffer {
            ty: wgpu::BufferBindingType::Storage { read_only: true },
            has_dynamic_offset: false,
            min_binding_size: None,
        },
        count: None,
    }
}

fn uniform_entry(binding: u32, visibility: wgpu::ShaderStages) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry {
        binding,
        visibility,
        ty: wgpu::BindingType::Buffer {
            ty: wgpu::BufferBindingType::Uniform,
            has_dynamic_offset: false,
            min_binding_size: None,
        },
        count: None,
    }
}

impl Renderer {
    /// Creates pipelines for drawing into targets of `target_format` (use a non-sRGB format,
    /// e.g. `Rgba8Unorm` or `Bgra8Unorm`, for colours to match egui and the PNGs).
    pub fn new(device: &wgpu::Device, target_format: wgpu::TextureFormat) -> Self {
        let shapes_module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("dpna shapes.wgsl"),
            source: wgpu::ShaderSource::Wgsl(SHAPES_WGSL.into()),
        });
        let globals_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("dpna globals layout"),
            entries: &[uniform_entry(
                0,
                wgpu::ShaderStages::VERTEX | wgpu::ShaderStages::FRAGMENT,
            )],
        });
        let shapes_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("dpna shapes pipeline layout"),
            bind_group_layouts: &[Some(&globals_layout)],
            immediate_size: 0,
        });
        let attributes = wgpu::vertex_attr_array![
            0 => Float32x2, 1 => Float32x2, 2 => Unorm8x4, 3 => Unorm8x4, 4 => Float32x4, 5 => Uint32
        ];
        let vertex_layout = wgpu::VertexBufferLayout {
            array_stride: std::mem::size_of::<ShapeVertex>() as u64,
            step_mode: wgpu::VertexStepMode::Vertex,
            attributes: &attributes,
        };
        let primitive = wgpu::PrimitiveState {
            topology: wgpu::PrimitiveTopology::TriangleList,
            cull_mode: None,
            ..Default::default()
        };
        let targets = premultiplied_target(target_format);
        let opaque = [Some(wgpu::ColorTargetState {
            format: target_format,
            blend: None,
            write_mask: wgpu::ColorWrites::ALL,
        })];
        let shapes_pipelines = ShapeClass::ALL
            .iter()
            .map(|class| {
                device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
                    label: Some(class.entry_point()),
                    layout: Some(&shapes_layout),
                    vertex: wgpu::VertexState {
                        module: &shapes_module,
                        entry_point: Some("vs_main"),
                        compilation_options: Default::default(),
                        buffers: &[Some(vertex_layout.clone())],
                    },
                    primitive,
                    depth_stencil: None,
                    multisample: wgpu::MultisampleState::default(),
                    fragment: Some(wgpu::FragmentState {
                        module: &shapes_module,
                        entry_point: Some(class.entry_point()),
                        compilation_options: Default::default(),
                        targets: if *class == ShapeClass::Background {
                            &opaque
                        } else {
                            &targets
                        },
                    }),
                    multiview_mask: None,
                    cache: None,
                })
            })
            .collect();

        // The field layer reads storage buffers in its fragment shader, which WebGL2 does
        // not have: there the renderer draws every other layer and no field.
        let field = Self::supports_field_on(device)
            .then(|| FieldPipeline::new(device, &globals_layout, primitive, &targets));
        let first = View::new(device, &globals_layout, field.as_ref());
        Self {
            shapes_pipelines,
            globals_layout,
            field,
            views: vec![first],
            target_format,
        }
    }

    /// Whether `device` can draw the field layer (storage buffers in fragment shaders: WebGPU,
    /// Vulkan, Metal, DX12; not WebGL2).
    pub fn supports_field_on(device: &wgpu::Device) -> bool {
        device.limits().max_storage_buffers_per_shader_stage >= 4
    }

    /// Whether this renderer draws the field layer ([`Self::supports_field_on`]).
    pub fn draws_field(&self) -> bool {
        self.field.is_some()
    }

    /// The colour format this renderer's pipelines draw into.
    pub fn target_format(&self) -> wgpu::TextureFormat {
        self.target_format
    }

    /// Tessellates `data` for `camera` and uploads it (buffers grow as needed), as view 0.
    /// The camera's `viewport` must be the size, in pixels, of the viewport `paint` will
    /// draw into.
    pub fn prepare(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        data: &DrawData,
        camera: &Camera2D,
    ) {
        self.prepare_view(0, device, queue, data, camera);
    }

    /// Like [`Self::prepare`] for scene view `view` (below [`MAX_VIEWS`]; views are made as
    /// they are first asked for), so one frame can draw several scenes (a split view).
    pub fn prepare_view(
        &mut self,
        view: usize,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        data: &DrawData,
        camera: &Camera2D,
    ) {
        let view = view.min(MAX_VIEWS - 1);
        while self.views.len() <= view {
            let v = View::new(device, &self.globals_layout, self.field.as_ref());
            self.views.push(v);
        }
        let v = &mut self.views[view];
        let globals = Globals {
            screen_to_clip: camera.screen_to_clip().to_cols_array_2d(),
            view_proj: camera.view_proj().to_cols_array_2d(),
        };
        queue.write_buffer(&v.globals, 0, bytemuck::bytes_of(&globals));

        tessellate(data, camera, &mut v.mesh);
        v.vertices
            .write(device, queue, bytemuck::cast_slice(&v.mesh.vertices));
        v.indices
            .write(device, queue, bytemuck::cast_slice(&v.mesh.indices));
        v.viewport = [
            camera.viewport.x.round().max(1.0) as u32,
            camera.viewport.y.round().max(1.0) as u32,
        ];

        let layer = data.items.iter().find_map(|p| match p {
            Primitive::Field(layer) => Some(layer.as_ref()),
            _ => None,
        });
        if let (Some(layer), Some(pipeline), Some(buffers)) =
            (layer, self.field.as_ref(), v.field.as_mut())
        {
            buffers.upload(device, queue, &pipeline.layout, layer);
        }
    }

    /// Records the draw calls of the last prepared frame into `pass`, whose viewport starts
    /// at the target's origin (headless, or a full-window scene).
    pub fn paint(&self, pass: &mut wgpu::RenderPass<'_>) {
        let [vw, vh] = self.views[0].viewport;
        self.paint_at(pass, 0, [0, 0], [0, 0, vw, vh]);
    }

    /// Like [`Self::paint`] for scene view `view` (as prepared by [`Self::prepare_view`]) in
    /// a pass whose viewport starts at `origin_px` of the target (a scene inside an egui UI),
    /// so clip rectangles land in the right place; nothing is drawn outside `visible_px`
    /// (`[x, y, width, height]` of the target, which must lie inside it: egui's clip
    /// rectangle of the scene, clamped to the target). A view never prepared draws nothing.
    pub fn paint_at(
        &self,
        pass: &mut wgpu::RenderPass<'_>,
        view: usize,
        origin_px: [u32; 2],
        visible_px: [u32; 4],
    ) {
        let Some(v) = self.views.get(view) else {
            return;
        };
        let [vw, vh] = v.viewport;
        let [cx, cy, cw, ch] = visible_px;
        let scissor = |pass: &mut wgpu::RenderPass<'_>, clip: &Option<[Vec2; 2]>| -> bool {
            let (x0, y0, x1, y1) = match clip {
                None => (0, 0, vw, vh),
                Some([a, b]) => {
                    let lo = a.min(*b).max(Vec2::ZERO);
                    let hi = a.max(*b).min(Vec2::new(vw as f32, vh as f32));
                    (
                        lo.x.floor() as u32,
                        lo.y.floor() as u32,
                        hi.x.ceil().max(0.0) as u32,
                        hi.y.ceil().max(0.0) as u32,
                    )
                }
            };
            // In the target's pixels, inside what may be drawn.
            let (x0, y0) = ((origin_px[0] + x0).max(cx), (origin_px[1] + y0).max(cy));
            let (x1, y1) = (
                (origin_px[0] + x1).min(cx + cw),
                (origin_px[1] + y1).min(cy + ch),
            );
            if x1 <= x0 || y1 <= y0 {
                return false;
            }
            pass.set_scissor_rect(x0, y0, x1 - x0, y1 - y0);
            true
        };
        pass.set_bind_group(0, &v.globals_bind_group, &[]);
        for cmd in &v.mesh.cmds {
            match cmd {
                DrawCmd::Shapes {
                    indices,
                    clip,
                    class,
                } => {
                    if indices.is_empty() || !scissor(pass, clip) {
                        continue;
                    }
                    pass.set_pipeline(&self.shapes_pipelines[*class as usize]);
                    pass.set_vertex_buffer(0, v.vertices.buffer.slice(..));
                    pass.set_index_buffer(v.indices.buffer.slice(..), wgpu::IndexFormat::Uint32);
                    pass.draw_indexed(indices.clone(), 0, 0..1);
                }
                DrawCmd::Field { clip } => {
                    let (Some(pipeline), Some(buffers)) = (&self.field, &v.field) else {
                        continue;
                    };
                    if !scissor(pass, clip) {
                        continue;
                    }
                    pass.set_pipeline(&pipeline.pipeline);
                    pass.set_bind_group(1, &buffers.bind_group, &[]);
                    pass.draw(0..buffers.vertex_count, 0..1);
                }
            }
        }
        scissor(pass, &None);
    }
}
