//! Offscreen rendering: the same [`Renderer`] and [`EguiOverlay`] as the window, drawn into
//! an `Rgba8Unorm` texture (gamma-space colours, as egui and PNG expect), read back with rows
//! padded to 256 bytes, and encoded to PNG or GIF. Output is deterministic: no MSAA, no
//! dithering, fixed egui time, fixed PNG settings.

use std::io::Write;

use egui_wgpu::wgpu;
use glam::Vec2;

use crate::render::{Camera2D, DrawData, EguiOverlay, Renderer};

/// The texture format of headless frames (non-sRGB: stored values are sRGB-encoded colours).
pub const FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8Unorm;

/// Failures of headless rendering and encoding.
#[derive(Debug, thiserror::Error)]
pub enum HeadlessError {
    /// No GPU and no CPU (software) adapter.
    #[error(
        "no graphics adapter found (no GPU and no software Vulkan/GL driver); on Debian/Ubuntu \
         install the CPU Vulkan driver: apt-get install mesa-vulkan-drivers libvulkan1 ({0})"
    )]
    NoAdapter(String),
    /// The adapter refused to create a device.
    #[error("could not create a device on adapter {adapter}: {source}")]
    Device {
        /// Adapter name.
        adapter: String,
        /// wgpu's error.
        source: wgpu::RequestDeviceError,
    },
    /// Invalid frame size.
    #[error("invalid frame size {0}x{1} (each side must be 1..={2})")]
    Size(u32, u32, u32),
    /// Reading the frame back from the GPU failed.
    #[error("GPU readback failed: {0}")]
    Readback(String),
    /// PNG/GIF encoding failed.
    #[error("image encoding failed: {0}")]
    Encode(#[from] image::ImageError),
    /// Writing a file failed.
    #[error("I/O error: {0}")]
    Io(#[from] std::io::Error),
}

/// Readback buffers per target: frame i+1 renders while frame i is copied out.
const READBACK_SLOTS: usize = 2;

struct Target {
    size: [u32; 2],
    texture: wgpu::Texture,
    view: wgpu::TextureView,
    readback: [wgpu::Buffer; READBACK_SLOTS],
    /// The submission that last copied into each readback buffer, while not yet read: the
    /// buffer is then mapped or being mapped (wgpu 30 has no `map_state`).
    in_flight: [Option<wgpu::SubmissionIndex>; READBACK_SLOTS],
    /// Submissions made into each slot so far: a [`PendingFrame`] from an older one was
    /// retired when its slot was reused.
    generation: [u64; READBACK_SLOTS],
    next_slot: usize,
    padded_row: u32,
}

/// A frame submitted to the device and not yet read back ([`HeadlessRenderer::submit_with`]).
/// Read it with [`HeadlessRenderer::read`]; at most two may be pending at once (a third
/// submission waits for the oldest and discards it).
#[must_use = "read the frame with HeadlessRenderer::read"]
pub struct PendingFrame {
    buffer: wgpu::Buffer,
    slot: usize,
    generation: u64,
    submission: wgpu::SubmissionIndex,
    mapped: std::sync::mpsc::Receiver<Result<(), wgpu::BufferAsyncError>>,
    width: u32,
    height: u32,
    padded_row: u32,
}

/// What [`HeadlessRenderer::try_read`] found.
pub enum FrameRead {
    /// The frame's pixels.
    Ready(image::RgbaImage),
    /// Not on the host yet: the frame, to try again.
    Pending(PendingFrame),
}

/// Headless renderer: a device, the scene renderer, the egui overlay and a reusable target.
pub struct HeadlessRenderer {
    device: wgpu::Device,
    queue: wgpu::Queue,
    adapter_info: wgpu::AdapterInfo,
    scene: Renderer,
    overlay: EguiOverlay,
    target: Option<Target>,
    /// Background colour (straight sRGB RGBA) the frame is cleared to. Default: white.
    pub clear_color: [f32; 4],
}

impl HeadlessRenderer {
    /// Opens a device: a real GPU when there is one, otherwise the CPU adapter (lavapipe /
    /// llvmpipe). `WGPU_BACKEND` (e.g. `vulkan`, `gl`) restricts the backends.
    pub fn new() -> Result<Self, HeadlessError> {
        Self::open(false)
    }

    /// Opens a device on the CPU adapter (lavapipe) when there is one, else on whatever there
    /// is: what tests use, so reference images do not depend on the machine's GPU.
    pub fn new_cpu() -> Result<Self, HeadlessError> {
        Self::open(true)
    }

    fn open(cpu_first: bool) -> Result<Self, HeadlessError> {
        let instance =
            wgpu::Instance::new(wgpu::InstanceDescriptor::new_without_display_handle_from_env());
        let adapters = pollster::block_on(instance.enumerate_adapters(wgpu::Backends::all()));
        // Prefer discrete > integrated > virtual > other > CPU; ties by backend and name, so
        // the choice is stable.
        let rank = |t: wgpu::DeviceType| match t {
            wgpu::DeviceType::DiscreteGpu => 0,
            wgpu::DeviceType::IntegratedGpu => 1,
            wgpu::DeviceType::VirtualGpu => 2,
            wgpu::DeviceType::Other => 3,
            wgpu::DeviceType::Cpu => 4,
        };
        let rank = |t: wgpu::DeviceType| {
            if cpu_first && t == wgpu::DeviceType::Cpu {
                -1
            } else {
                rank(t)
            }
        };
        let backend_rank = |b: wgpu::Backend| match b {
            wgpu::Backend::Vulkan => 0,
            wgpu::Backend::Metal => 1,
            wgpu::Backend::Dx12 => 2,
            _ => 3,
        };
        let mut best: Option<(wgpu::Adapter, wgpu::AdapterInfo)> = None;
        for a in adapters {
            let info = a.get_info();
            let key = (
                rank(info.device_type),
                backend_rank(info.backend),
                info.name.clone(),
            );
            let better = best.as_ref().is_none_or(|(_, b)| {
                key < (rank(b.device_type), backend_rank(b.backend), b.name.clone())
            });
            if better {
                best = Some((a, info));
            }
        }
        let (adapter, adapter_info) = match best {
            Some(b) => b,
            None => {
                // Some platforms only answer request_adapter (e.g. GL without enumeration).
                let opts = wgpu::RequestAdapterOptions {
                    power_preference: wgpu::PowerPreference::HighPerformance,
                    force_fallback_adapter: false,
                    compatible_surface: None,
                    ..Default::default()
                };
                let a = pollster::block_on(instance.request_adapter(&opts))
                    .map_err(|e| HeadlessError::NoAdapter(e.to_string()))?;
                let info = a.get_info();
                (a, info)
            }
        };
        let limits = wgpu::Limits::downlevel_defaults().using_resolution(adapter.limits());
        let (device, queue) = pollster::block_on(adapter.request_device(&wgpu::DeviceDescriptor {
            label: Some("dpna headless"),
            required_limits: limits,
            ..Default::default()
        }))
        .map_err(|source| HeadlessError::Device {
            adapter: adapter_info.name.clone(),
            source,
        })?;
        Ok(Self::on_device(device, queue, adapter_info))
    }

    /// A renderer on a device opened elsewhere (a browser page's, shared with its window):
    /// frames are drawn offscreen as on a device of its own.
    pub fn on_device(
        device: wgpu::Device,
        queue: wgpu::Queue,
        adapter_info: wgpu::AdapterInfo,
    ) -> Self {
        let scene = Renderer::new(&device, FORMAT);
        let overlay = EguiOverlay::new(&device, FORMAT);
        Self {
            device,
            queue,
            adapter_info,
            scene,
            overlay,
            target: None,
            clear_color: [1.0, 1.0, 1.0, 1.0],
        }
    }

    /// The adapter in use (name, backend, device type).
    pub fn adapter_info(&self) -> &wgpu::AdapterInfo {
        &self.adapter_info
    }

    /// The device (to share with other renderers).
    pub fn device(&self) -> &wgpu::Device {
        &self.device
    }

    /// The device's queue.
    pub fn queue(&self) -> &wgpu::Queue {
        &self.queue
    }

    fn ensure_target(&mut self, w: u32, h: u32) -> Result<(), HeadlessError> {
        let max = self.device.limits().max_texture_dimension_2d;
        if w == 0 || h == 0 || w > max || h > max {
            return Err(HeadlessError::Size(w, h, max));
        }
        if self.target.as_ref().is_some_and(|t| t.size == [w, h]) {
            return Ok(());
        }
        let texture = self.device.create_texture(&wgpu::TextureDescriptor {
            label: Some("dpna headless target"),
            size: wgpu::Extent3d {
                width: w,
                height: h,
                depth_or_array_layers: 1,
            },
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format: FORMAT,
            usage: wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::COPY_SRC,
            view_formats: &[],
        });
        let view = texture.create_view(&wgpu::TextureViewDescriptor::default());
        let padded_row = (w * 4).next_multiple_of(wgpu::COPY_BYTES_PER_ROW_ALIGNMENT);
        let readback = std::array::from_fn(|_| {
            self.device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("dpna headless readback"),
                size: u64::from(padded_row) * u64::from(h),
                usage: wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ,
                mapped_at_creation: false,
            })
        });
        self.target = Some(Target {
            size: [w, h],
            texture,
            view,
            readback,
            in_flight: [None, None],
            generation: [0; READBACK_SLOTS],
            next_slot: 0,
            padded_row,
        });
        Ok(())
    }

    /// Renders one `width` x `height` frame: the scene, then `data`'s labels and `overlay`
    /// shapes (screen px) through egui. The camera's `center` and `scale` are used; its
    /// viewport is taken to be the frame size.
    pub fn render(
        &mut self,
        data: &DrawData,
        camera: &Camera2D,
        overlay: &[egui::Shape],
        width: u32,
        height: u32,
    ) -> Result<image::RgbaImage, HeadlessError> {
        self.render_with(data, camera, overlay, width, height, &mut |_| {})
    }

    /// Like [`Self::render`], and `paint` may add more egui shapes with the overlay painter
    /// (e.g. [`crate::render::overlay::paint_colorbar`]).
    pub fn render_with(
        &mut self,
        data: &DrawData,
        camera: &Camera2D,
        overlay: &[egui::Shape],
        width: u32,
        height: u32,
        paint: &mut dyn FnMut(&egui::Painter),
    ) -> Result<image::RgbaImage, HeadlessError> {
        let frame = self.submit_with(data, camera, overlay, width, height, paint)?;
        self.read(frame)
    }

    /// Renders `scene` (built for a `width` x `height` frame) with its overlay: the frame
    /// `dpna render`, File > Export and the snapshot tests make.
    pub fn render_scene(
        &mut self,
        scene: &crate::render::scene::Scene,
        width: u32,
        height: u32,
    ) -> Result<image::RgbaImage, HeadlessError> {
        let frame = self.submit_scene(scene, width, height)?;
        self.read(frame)
    }

    /// [`Self::render_scene`] without waiting for it ([`Self::submit_with`]).
    pub fn submit_scene(
        &mut self,
        scene: &crate::render::scene::Scene,
        width: u32,
        height: u32,
    ) -> Result<PendingFrame, HeadlessError> {
        self.submit_with(&scene.data, &scene.camera, &[], width, height, &mut |p| {
            scene.paint_overlay(p, crate::render::overlay::PxToPoints::IDENTITY)
        })
    }

    /// Records and submits one frame (as [`Self::render_with`]) without waiting for it: the
    /// device renders it while the caller prepares the next one. Get the pixels with
    /// [`Self::read`].
    pub fn submit_with(
        &mut self,
        data: &DrawData,
        camera: &Camera2D,
        overlay: &[egui::Shape],
        width: u32,
        height: u32,
        paint: &mut dyn FnMut(&egui::Painter),
    ) -> Result<PendingFrame, HeadlessError> {
        self.ensure_target(width, height)?;
        self.free_slot()?;
        let cam = Camera2D {
            viewport: Vec2::new(width as f32, height as f32),
            ..*camera
        };
        self.scene.prepare(&self.device, &self.queue, data, &cam);
        let mut encoder = self
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("dpna headless frame"),
            });
        self.overlay.prepare(
            &self.device,
            &self.queue,
            [width, height],
            &data.labels,
            &cam,
            overlay,
            paint,
        );
        let Some(target) = self.target.as_ref() else {
            return Err(HeadlessError::Readback("no target".into()));
        };
        let slot = target.next_slot;
        let c = self.clear_color.map(f64::from);
        {
            let mut pass = encoder
                .begin_render_pass(&wgpu::RenderPassDescriptor {
                    label: Some("dpna headless pass"),
                    color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                        view: &target.view,
                        depth_slice: None,
                        resolve_target: None,
                        ops: wgpu::Operations {
                            load: wgpu::LoadOp::Clear(wgpu::Color {
                                r: c[0],
                                g: c[1],
                                b: c[2],
                                a: c[3],
                            }),
                            store: wgpu::StoreOp::Store,
                        },
                    })],
                    depth_stencil_attachment: None,
                    timestamp_writes: None,
                    occlusion_query_set: None,
                    multiview_mask: None,
                })
                .forget_lifetime();
            self.scene.paint(&mut pass);
            self.overlay.paint(&mut pass);
        }
        encoder.copy_texture_to_buffer(
            wgpu::TexelCopyTextureInfo {
                texture: &target.texture,
                mip_level: 0,
                origin: wgpu::Origin3d::ZERO,
                aspect: wgpu::TextureAspect::All,
            },
            wgpu::TexelCopyBufferInfo {
                buffer: &target.readback[slot],
                layout: wgpu::TexelCopyBufferLayout {
                    offset: 0,
                    bytes_per_row: Some(target.padded_row),
                    rows_per_image: Some(height),
                },
            },
            wgpu::Extent3d {
                width,
                height,
                depth_or_array_layers: 1,
            },
        );
        let submission = self.queue.submit(Some(encoder.finish()));
        self.overlay.finish();
        let Some(target) = self.target.as_mut() else {
            return Err(HeadlessError::Readback("no target".into()));
        };
        target.in_flight[slot] = Some(submission.clone());
        target.generation[slot] += 1;
        target.next_slot = (slot + 1) % READBACK_SLOTS;
        let (tx, mapped) = std::sync::mpsc::channel();
        target.readback[slot]
            .slice(..)
            .map_async(wgpu::MapMode::Read, move |r| {
                let _ = tx.send(r);
            });
        Ok(PendingFrame {
            buffer: target.readback[slot].clone(),
            slot,
            generation: target.generation[slot],
            submission,
            mapped,
            width,
            height,
            padded_row: target.padded_row,
        })
    }

    /// Makes the next readback slot free: a frame still pending there is waited for and
    /// dropped (its [`PendingFrame`] then reads as an error).
    fn free_slot(&mut self) -> Result<(), HeadlessError> {
        let Some(target) = self.target.as_mut() else {
            return Ok(());
        };
        let slot = target.next_slot;
        // A frame never read: wait for its mapping (a failed wait keeps the slot in flight, to
        // be waited for again), then unmap before reuse.
        if let Some(submission) = target.in_flight[slot].clone() {
            self.device
                .poll(wgpu::PollType::Wait {
                    submission_index: Some(submission),
                    timeout: None,
                })
                .map_err(|e| HeadlessError::Readback(e.to_string()))?;
            target.readback[slot].unmap();
            target.in_flight[slot] = None;
        }
        Ok(())
    }

    /// Waits for a submitted frame and copies its pixels out.
    pub fn read(&mut self, frame: PendingFrame) -> Result<image::RgbaImage, HeadlessError> {
        self.read_into(frame, Vec::new())
    }

    /// Like [`Self::read`], writing into `pixels`' allocation (e.g. an image already
    /// encoded, via `RgbaImage::into_raw`), which saves a fresh 3.7 MB allocation and its
    /// page faults per 1280x720 frame.
    pub fn read_into(
        &mut self,
        frame: PendingFrame,
        pixels: Vec<u8>,
    ) -> Result<image::RgbaImage, HeadlessError> {
        let readback = |e: &dyn std::fmt::Display| HeadlessError::Readback(e.to_string());
        self.check_current(&frame)?;
        self.device
            .poll(wgpu::PollType::Wait {
                submission_index: Some(frame.submission.clone()),
                timeout: None,
            })
            .map_err(|e| readback(&e))?;
        let mapped = frame.mapped.recv().map_err(|e| readback(&e))?;
        self.copy_out(frame, mapped, pixels)
    }

    /// Like [`Self::read`] without waiting: the frame's pixels when the device has them,
    /// else the frame back, to ask again later (a browser maps buffers between its frames,
    /// so a page cannot wait).
    pub fn try_read(&mut self, frame: PendingFrame) -> Result<FrameRead, HeadlessError> {
        self.check_current(&frame)?;
        self.device
            .poll(wgpu::PollType::Poll)
            .map_err(|e| HeadlessError::Readback(e.to_string()))?;
        match frame.mapped.try_recv() {
            Ok(mapped) => Ok(FrameRead::Ready(self.copy_out(
                frame,
                mapped,
                Vec::new(),
            )?)),
            Err(std::sync::mpsc::TryRecvError::Empty) => Ok(FrameRead::Pending(frame)),
            Err(e) => Err(HeadlessError::Readback(e.to_string())),
        }
    }

    /// An error when `frame`'s slot was reused by a later submission: its buffer holds
    /// another frame now. (A frame whose target was replaced keeps its own buffer.)
    fn check_current(&self, frame: &PendingFrame) -> Result<(), HeadlessError> {
        if let Some(target) = &self.target
            && target.readback[frame.slot] == frame.buffer
            && target.generation[frame.slot] != frame.generation
        {
            return Err(HeadlessError::Readback(
                "frame retired: its readback buffer was reused by a later frame".into(),
            ));
        }
        Ok(())
    }

    /// Copies a mapped frame's rows out (dropping the row padding) and unmaps its buffer.
    fn copy_out(
        &mut self,
        frame: PendingFrame,
        mapped: Result<(), wgpu::BufferAsyncError>,
        mut pixels: Vec<u8>,
    ) -> Result<image::RgbaImage, HeadlessError> {
        let readback = |e: &dyn std::fmt::Display| HeadlessError::Readback(e.to_string());
        if let Err(e) = mapped {
            // A failed mapping leaves the buffer unmapped: nothing to unmap before reuse.
            if let Some(target) = self.target.as_mut()
                && target.readback[frame.slot] == frame.buffer
            {
                target.in_flight[frame.slot] = None;
            }
            return Err(readback(&e));
        }
        let (width, height) = (frame.width, frame.height);
        let row = (width * 4) as usize;
        pixels.clear();
        {
            let view = frame
                .buffer
                .slice(..)
                .get_mapped_range()
                .map_err(|e| readback(&e))?;
            if frame.padded_row as usize == row {
                pixels.extend_from_slice(&view);
            } else {
                pixels.reserve(row * height as usize);
                for chunk in view.chunks_exact(frame.padded_row as usize) {
                    pixels.extend_from_slice(&chunk[..row]);
                }
            }
        }
        frame.buffer.unmap();
        if let Some(target) = self.target.as_mut()
            && target.readback[frame.slot] == frame.buffer
        {
            target.in_flight[frame.slot] = None;
        }
        image::RgbaImage::from_raw(width, height, pixels)
            .ok_or_else(|| HeadlessError::Readback("short readback".into()))
    }
}

/// Encodes an image as PNG (fixed settings: byte-identical output for identical pixels).
pub fn encode_png(img: &image::RgbaImage) -> Result<Vec<u8>, HeadlessError> {
    use image::ImageEncoder;
    let mut out = Vec::new();
    image::codecs::png::PngEncoder::new_with_quality(
        &mut out,
        image::codecs::png::CompressionType::Fast,
        // Paeth: within 2 % of Adaptive's size on our frames at about 60 % of its time.
        image::codecs::png::FilterType::Paeth,
    )
    .write_image(
        img.as_raw(),
        img.width(),
        img.height(),
        image::ExtendedColorType::Rgba8,
    )?;
    Ok(out)
}

/// Writes `img` as a PNG file, atomically.
pub fn save_png(img: &image::RgbaImage, path: &std::path::Path) -> Result<(), HeadlessError> {
    crate::atomic_file::write(path, &encode_png(img)?)?;
    Ok(())
}

/// An animated GIF being written frame by frame (repeats forever).
pub struct GifWriter<W: Write> {
    encoder: image::codecs::gif::GifEncoder<W>,
    delay: image::Delay,
}

impl<W: Write> GifWriter<W> {
    /// Starts a GIF on `writer` at `fps` frames per second.
    pub fn new(writer: W, fps: f64) -> Result<Self, HeadlessError> {
        use image::codecs::gif::{GifEncoder, Repeat};
        let mut encoder = GifEncoder::new_with_speed(writer, 10);
        encoder.set_repeat(Repeat::Infinite)?;
        let ms = (1000.0 / fps.max(0.01)).round().max(1.0) as u32;
        Ok(Self {
            encoder,
            delay: image::Delay::from_numer_denom_ms(ms, 1),
        })
    }

    /// Appends one frame.
    pub fn push(&mut self, frame: image::RgbaImage) -> Result<(), HeadlessError> {
        self.encoder
            .encode_frame(image::Frame::from_parts(frame, 0, 0, self.delay))?;
        Ok(())
    }
}

/// Writes `frames` as an animated GIF to `writer`, `fps` frames per second, repeating forever.
pub fn write_gif<W: Write>(
    writer: W,
    frames: &[image::RgbaImage],
    fps: u32,
) -> Result<(), HeadlessError> {
    let mut gif = GifWriter::new(writer, fps as f64)?;
    for f in frames {
        gif.push(f.clone())?;
    }
    Ok(())
}
