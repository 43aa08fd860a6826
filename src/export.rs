//! `dpna render`: a run's frames, rendered headless and written as numbered PNGs (and,
//! optionally, an animated GIF). Encoding runs on a second thread while the next frame renders.
//! [`SteppedExport`] makes the same files a frame per call, with no threads, for a browser.

use crate::headless::{GifWriter, HeadlessError, HeadlessRenderer, encode_png};
use crate::render::Camera2D;
use crate::render::scene::{Frame, FrameMode, Layers, build_scene, fit_camera, time_frames};
use crate::sim::Run;
use glam::Vec2;
use std::path::{Path, PathBuf};
use std::sync::mpsc;

/// What to export.
#[derive(Debug, Clone)]
pub struct ExportOptions {
    /// Frame size, px.
    pub width: u32,
    /// Frame height, px.
    pub height: u32,
    /// Displacements or time.
    pub mode: FrameMode,
    /// Frames per second (time mode, and the GIF's rate).
    pub fps: f64,
    /// Layers (None: the mode's default).
    pub layers: Option<Layers>,
    /// Directory for frame_0000.png, ... (None: no PNGs).
    pub out_dir: Option<PathBuf>,
    /// Animated GIF to write (atomically, once every frame is in).
    pub gif: Option<PathBuf>,
    /// Set from another thread to stop the export early ([`ExportError::Cancelled`]).
    pub cancel: Option<std::sync::Arc<std::sync::atomic::AtomicBool>>,
}

/// Time spent, for `dpna bench` figures and the CLI's summary.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct ExportStats {
    /// Frames written.
    pub frames: usize,
    /// Scene building + render + readback, s (render thread).
    pub render_s: f64,
    /// PNG/GIF encoding and writing, s (encoder thread, overlapped with rendering).
    pub encode_s: f64,
    /// Wall clock, s.
    pub wall_s: f64,
    /// Wall clock until the first frame was read back, s: device setup is done before, but
    /// the software rasterizer compiles each shader at its first draw, here.
    pub first_frame_s: f64,
}

impl ExportStats {
    /// Frames per second over the whole export.
    pub fn fps(&self) -> f64 {
        self.frames as f64 / self.wall_s.max(1e-9)
    }
}

/// What can go wrong while exporting.
#[derive(Debug, thiserror::Error)]
pub enum ExportError {
    /// Rendering or encoding failed.
    #[error(transparent)]
    Headless(#[from] HeadlessError),
    /// [`ExportOptions::cancel`] was set.
    #[error("export cancelled")]
    Cancelled,
    /// The encoder thread could not be started.
    #[error("cannot start the encoder thread: {0}")]
    Thread(#[source] std::io::Error),
    /// Writing a file failed.
    #[error("cannot write {path}: {cause}")]
    Io {
        /// The file.
        path: PathBuf,
        /// Why.
        cause: std::io::Error,
    },
}

fn io_err(path: &Path) -> impl FnOnce(std::io::Error) -> ExportError + '_ {
    move |cause| ExportError::Io {
        path: path.to_path_buf(),
        cause,
    }
}

/// Checks every output of `opts` before any work starts: the frame directory is created (or
/// must be a directory) and a frame can be written in it, the GIF's path is not a directory
/// and can be written. Leaves no file behind (the directory stays).
pub fn check_outputs(opts: &ExportOptions) -> Result<(), ExportError> {
    if let Some(dir) = &opts.out_dir {
        if dir.exists() && !dir.is_dir() {
            return Err(refused(
                dir,
                std::io::ErrorKind::NotADirectory,
                "it exists and is not a directory",
            ));
        }
        std::fs::create_dir_all(dir).map_err(io_err(dir))?;
        let first = frame_path(dir, 0);
        crate::atomic_file::check_writable(&first).map_err(io_err(&first))?;
    }
    if let Some(gif) = &opts.gif {
        check_file_output(gif)?;
    }
    Ok(())
}

/// Checks that `path` can be written as a file: not a directory, its directory exists and
/// takes a new file. Leaves nothing behind.
pub fn check_file_output(path: &Path) -> Result<(), ExportError> {
    if path.is_dir() {
        return Err(refused(
            path,
            std::io::ErrorKind::IsADirectory,
            "it is a directory, not a file name",
        ));
    }
    crate::atomic_file::check_writable(path).map_err(io_err(path))
}

/// The error for an output `path` refused before any work, with `why`.
fn refused(path: &Path, kind: std::io::ErrorKind, why: &str) -> ExportError {
    ExportError::Io {
        path: path.to_path_buf(),
        cause: std::io::Error::new(kind, why),
    }
}

/// Frame `i`'s file in `dir`: `frame_0000.png`, ...
pub fn frame_path(dir: &Path, i: usize) -> PathBuf {
    dir.join(format!("frame_{i:04}.png"))
}

/// A byte buffer shared between the GIF encoder (which owns its writer) and its caller.
#[derive(Clone, Default)]
struct SharedBytes(std::sync::Arc<std::sync::Mutex<Vec<u8>>>);

impl SharedBytes {
    fn take(&self) -> Vec<u8> {
        std::mem::take(&mut *self.0.lock().unwrap_or_else(|e| e.into_inner()))
    }
}

impl std::io::Write for SharedBytes {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        self.0
            .lock()
            .unwrap_or_else(|e| e.into_inner())
            .extend_from_slice(buf);
        Ok(buf.len())
    }

    fn flush(&mut self) -> std::io::Result<()> {
        Ok(())
    }
}

/// The frames of `mode` for `run`.
pub fn frames_of(run: &Run, mode: FrameMode, fps: f64) -> Vec<Frame> {
    match mode {
        FrameMode::Displacements => (0..run.displacements.len())
            .map(Frame::Displacement)
            .collect(),
        FrameMode::Time => time_frames(run, fps).into_iter().map(Frame::Time).collect(),
    }
}

/// The layers of `mode` when none are named: everything but the rays for displacements, the
/// motion set for time frames.
pub fn default_layers(mode: FrameMode) -> Layers {
    match mode {
        FrameMode::Displacements => Layers::displacement_default(),
        FrameMode::Time => Layers::motion_default(),
    }
}

/// What every export of `opts` draws: the layers, the frames, the frame size and the one
/// camera they share.
fn frame_plan(run: &Run, opts: &ExportOptions) -> (Layers, Vec<Frame>, Vec2, Camera2D) {
    let layers = opts.layers.unwrap_or(default_layers(opts.mode));
    let size = Vec2::new(opts.width as f32, opts.height as f32);
    let camera = fit_camera(run, layers, size);
    (layers, frames_of(run, opts.mode, opts.fps), size, camera)
}

/// Checks that `dir` can take output files: created if missing, a file can be written in it.
pub fn check_dir_output(dir: &Path) -> Result<(), ExportError> {
    check_outputs(&ExportOptions {
        width: 16,
        height: 16,
        mode: FrameMode::Displacements,
        fps: 1.0,
        layers: None,
        out_dir: Some(dir.to_path_buf()),
        gif: None,
        cancel: None,
    })
}

/// Renders and writes every frame; `progress(done, total)` is called after each.
pub fn export(
    renderer: &mut HeadlessRenderer,
    run: &Run,
    opts: &ExportOptions,
    progress: &mut dyn FnMut(usize, usize),
) -> Result<ExportStats, ExportError> {
    let started = web_time::Instant::now();
    check_outputs(opts)?;
    let (layers, frames, size, camera) = frame_plan(run, opts);
    let (tx, rx) = mpsc::sync_channel::<(usize, image::RgbaImage)>(3);
    // Encoded frames' pixel buffers go back to the render thread for reuse.
    let (recycle_tx, recycle_rx) = mpsc::channel::<Vec<u8>>();
    let out_dir = opts.out_dir.clone();
    let gif_path = opts.gif.clone();
    let fps = opts.fps;
    let encoder = std::thread::Builder::new()
        .name("dpna encoder".into())
        .spawn(move || -> Result<(f64, Option<Vec<u8>>), ExportError> {
            let mut busy = 0.0;
            // The GIF is assembled in memory and written at the end with its errors checked (the
            // encoder writes its trailer when dropped, where errors would be lost).
            let gif_bytes = SharedBytes::default();
            let mut gif = match &gif_path {
                Some(_) => Some(GifWriter::new(gif_bytes.clone(), fps)?),
                None => None,
            };
            for (i, img) in rx {
                let t = web_time::Instant::now();
                if let Some(dir) = &out_dir {
                    // Atomic: a failed write (a full disk) leaves no truncated frame.
                    let path = frame_path(dir, i);
                    crate::atomic_file::write(&path, &encode_png(&img)?).map_err(io_err(&path))?;
                }
                match gif.as_mut() {
                    Some(g) => g.push(img)?,
                    None => {
                        let _ = recycle_tx.send(img.into_raw());
                    }
                }
                busy += t.elapsed().as_secs_f64();
            }
            // Finishing the GIF writes its trailer into the buffer.
            let gif = gif.take().map(|g| {
                drop(g);
                gif_bytes.take()
            });
            Ok((busy, gif))
        });
    let encoder = encoder.map_err(ExportError::Thread)?;
    let mut render_s = 0.0;
    let total = frames.len();
    let mut failure = None;
    // Two frames in flight: frame i renders on the device while frame i-1 is read back and
    // handed to the encoder, and while frame i+1's scene is built.
    let mut pending: Option<(usize, crate::headless::PendingFrame)> = None;
    let mut first_frame_s = 0.0;
    let mut finish = |pending: Option<(usize, crate::headless::PendingFrame)>,
                      renderer: &mut HeadlessRenderer,
                      render_s: &mut f64|
     -> Result<bool, ExportError> {
        let Some((i, frame)) = pending else {
            return Ok(true);
        };
        let t = web_time::Instant::now();
        let reuse = recycle_rx.try_recv().unwrap_or_default();
        let img = renderer.read_into(frame, reuse)?;
        *render_s += t.elapsed().as_secs_f64();
        if i == 0 {
            first_frame_s = started.elapsed().as_secs_f64();
        }
        if tx.send((i, img)).is_err() {
            return Ok(false); // the encoder stopped: its error is reported below
        }
        progress(i + 1, total);
        Ok(true)
    };
    for (i, frame) in frames.into_iter().enumerate() {
        if opts
            .cancel
            .as_ref()
            .is_some_and(|c| c.load(std::sync::atomic::Ordering::Relaxed))
        {
            failure = Some(ExportError::Cancelled);
            break;
        }
        let t = web_time::Instant::now();
        let scene = build_scene(run, frame, layers, size, Some(camera));
        let submitted = renderer.submit_scene(&scene, opts.width, opts.height);
        render_s += t.elapsed().as_secs_f64();
        let previous = pending.take();
        match submitted {
            Ok(f) => pending = Some((i, f)),
            Err(e) => {
                failure = Some(e.into());
                break;
            }
        }
        match finish(previous, renderer, &mut render_s) {
            Ok(true) => {}
            Ok(false) => break,
            Err(e) => {
                failure = Some(e);
                break;
            }
        }
    }
    if failure.is_none()
        && let Err(e) = finish(pending.take(), renderer, &mut render_s)
    {
        failure = Some(e);
    }
    drop(tx);
    let (mut encode_s, gif_bytes) = encoder.join().map_err(|_| {
        ExportError::Headless(HeadlessError::Readback("encoder thread panicked".into()))
    })??;
    if let Some(e) = failure {
        return Err(e);
    }
    // Only a complete export writes the GIF, atomically (a cancelled or failed one leaves an
    // earlier file of that name as it was).
    if let (Some(bytes), Some(path)) = (gif_bytes, &opts.gif) {
        let t = web_time::Instant::now();
        crate::atomic_file::write(path, &bytes).map_err(io_err(path))?;
        encode_s += t.elapsed().as_secs_f64();
    }
    Ok(ExportStats {
        frames: total,
        render_s,
        encode_s,
        wall_s: started.elapsed().as_secs_f64(),
        first_frame_s,
    })
}

/// Writes every frame of `opts` as an SVG file, `frame_0000.svg`, ... in `opts.out_dir`: the
/// same frames, layers and camera as [`export`]'s PNGs, as vector files
/// ([`crate::render::svg`]). Needs no GPU. `progress(done, total)` is called after each.
pub fn export_svg(
    run: &Run,
    opts: &ExportOptions,
    progress: &mut dyn FnMut(usize, usize),
) -> Result<usize, ExportError> {
    let Some(dir) = &opts.out_dir else {
        return Ok(0);
    };
    check_outputs(opts)?;
    let (layers, frames, size, camera) = frame_plan(run, opts);
    let total = frames.len();
    for (i, frame) in frames.into_iter().enumerate() {
        if opts
            .cancel
            .as_ref()
            .is_some_and(|c| c.load(std::sync::atomic::Ordering::Relaxed))
        {
            return Err(ExportError::Cancelled);
        }
        let scene = build_scene(run, frame, layers, size, Some(camera));
        let svg = crate::render::svg::scene_to_svg(&scene, opts.width, opts.height);
        let path = frame_path(dir, i).with_extension("svg");
        crate::atomic_file::write(&path, svg.as_bytes()).map_err(io_err(&path))?;
        progress(i + 1, total);
    }
    Ok(total)
}

/// An export advanced one frame at a time by its caller, with no threads and no waiting: what
/// a browser page runs, since it can neither block nor start threads (the page's File >
/// Export). The frames, camera, scenes and encoders are [`export`]'s (and File > Export
/// view's, for [`Self::view`]); only the pacing differs.
pub struct SteppedExport {
    source: Source,
    width: u32,
    height: u32,
    /// Frames submitted so far.
    next: usize,
    /// The frame submitted and not yet read.
    pending: Option<crate::headless::PendingFrame>,
    output: Output,
}

/// Where a stepped export's scenes come from.
enum Source {
    /// One scene, already built (the view as on screen).
    View(Box<crate::render::scene::Scene>),
    /// A run's frames through one camera.
    Run {
        run: Box<Run>,
        frames: Vec<Frame>,
        layers: Layers,
        camera: crate::render::Camera2D,
    },
}

/// What a stepped export encodes into.
enum Output {
    /// One PNG, once its frame is in.
    Png(Option<Vec<u8>>),
    /// An animated GIF assembled in memory.
    Gif {
        writer: Option<GifWriter<SharedBytes>>,
        bytes: SharedBytes,
    },
}

/// Where a [`SteppedExport`] stands after a step.
#[derive(Debug, PartialEq)]
pub enum ExportStep {
    /// `done` of `total` frames encoded.
    Working {
        /// Frames encoded.
        done: usize,
        /// Frames in all.
        total: usize,
    },
    /// Every frame is in: the file's bytes (PNG or GIF).
    Done(Vec<u8>),
}

impl SteppedExport {
    /// A PNG of `scene` (built for a `width` x `height` frame), as File > Export view writes.
    pub fn view(scene: crate::render::scene::Scene, width: u32, height: u32) -> Self {
        Self {
            source: Source::View(Box::new(scene)),
            width,
            height,
            next: 0,
            pending: None,
            output: Output::Png(None),
        }
    }

    /// An animated GIF of `run` at `fps`, `width` x `height`, with `layers` (None: the
    /// mode's default), as [`export`] writes with `mode` and `gif` set.
    pub fn gif(
        run: Run,
        mode: FrameMode,
        fps: f64,
        layers: Option<Layers>,
        width: u32,
        height: u32,
    ) -> Result<Self, ExportError> {
        let layers = layers.unwrap_or(default_layers(mode));
        let frames = frames_of(&run, mode, fps);
        let camera = fit_camera(&run, layers, Vec2::new(width as f32, height as f32));
        let bytes = SharedBytes::default();
        Ok(Self {
            source: Source::Run {
                run: Box::new(run),
                frames,
                layers,
                camera,
            },
            width,
            height,
            next: 0,
            pending: None,
            output: Output::Gif {
                writer: Some(GifWriter::new(bytes.clone(), fps)?),
                bytes,
            },
        })
    }

    /// Frames in all.
    pub fn total(&self) -> usize {
        match &self.source {
            Source::View(_) => 1,
            Source::Run { frames, .. } => frames.len(),
        }
    }

    /// Encodes the frame read back last, if the device has it, and submits the next one:
    /// at most one frame each way per call, so a step costs one frame's encoding. Call it
    /// (say once per page frame) until it gives [`ExportStep::Done`].
    pub fn step(&mut self, renderer: &mut HeadlessRenderer) -> Result<ExportStep, ExportError> {
        let total = self.total();
        let mut done = self.next - usize::from(self.pending.is_some());
        if let Some(frame) = self.pending.take() {
            match renderer.try_read(frame)? {
                crate::headless::FrameRead::Pending(f) => {
                    self.pending = Some(f);
                    return Ok(ExportStep::Working { done, total });
                }
                crate::headless::FrameRead::Ready(img) => {
                    match &mut self.output {
                        Output::Png(png) => *png = Some(encode_png(&img)?),
                        Output::Gif { writer, .. } => {
                            if let Some(w) = writer {
                                w.push(img)?;
                            }
                        }
                    }
                    done += 1;
                }
            }
        }
        if self.next == total {
            return Ok(ExportStep::Done(match &mut self.output {
                Output::Png(png) => png.take().unwrap_or_default(),
                Output::Gif { writer, bytes } => {
                    // Dropping the encoder writes the GIF's trailer.
                    drop(writer.take());
                    bytes.take()
                }
            }));
        }
        let (w, h) = (self.width, self.height);
        let built;
        let scene = match &self.source {
            Source::View(scene) => scene.as_ref(),
            Source::Run {
                run,
                frames,
                layers,
                camera,
            } => {
                let size = Vec2::new(w as f32, h as f32);
                built = build_scene(run, frames[self.next], *layers, size, Some(*camera));
                &built
            }
        };
        self.pending = Some(renderer.submit_scene(scene, w, h)?);
        self.next += 1;
        Ok(ExportStep::Working { done, total })
    }
}

/// One row of `dpna bench --render`: `dpna render` of one world and layer set, repeated;
/// every figure is the median over the repeats.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct RenderBench {
    /// World name.
    pub world: String,
    /// Layer list, as `--layers` takes it.
    pub layers: String,
    /// Frame size, px.
    pub size: [u32; 2],
    /// Frames per export (one per displacement).
    pub frames: usize,
    /// Exports timed.
    pub repeats: usize,
    /// Frames per second over a whole export, end to end (PNG files written), with the
    /// renderer's shaders already compiled.
    pub fps: f64,
    /// The first frame of the first export (on a software rasterizer, shaders compile at
    /// their first draw: a fresh `dpna render` pays this once), ms.
    pub cold_first_frame_ms: f64,
    /// Scene building, render and readback per frame on the render thread, ms.
    pub render_ms_per_frame: f64,
    /// PNG encoding and writing per frame on the encoder thread (in parallel), ms.
    pub encode_ms_per_frame: f64,
    /// The adapter that rendered.
    pub adapter: String,
}

/// Times `repeats` displacement-frame exports of `run` with `layers` at `width` x `height`,
/// writing PNGs into `dir` (overwritten each time), after one warm-up export whose first
/// frame gives the cold start cost (call it with a fresh renderer for that figure).
#[allow(clippy::too_many_arguments)]
pub fn bench_render(
    renderer: &mut HeadlessRenderer,
    run: &Run,
    world: &str,
    layers_name: &str,
    layers: Layers,
    (width, height): (u32, u32),
    repeats: usize,
    dir: &Path,
) -> Result<RenderBench, ExportError> {
    let opts = ExportOptions {
        width,
        height,
        mode: FrameMode::Displacements,
        fps: 10.0,
        layers: Some(layers),
        out_dir: Some(dir.to_path_buf()),
        gif: None,
        cancel: None,
    };
    let cold = export(renderer, run, &opts, &mut |_, _| {})?;
    let mut stats = Vec::new();
    for _ in 0..repeats.max(1) {
        stats.push(export(renderer, run, &opts, &mut |_, _| {})?);
    }
    let median = |mut v: Vec<f64>| crate::report::median(&mut v);
    let per_frame = |f: &dyn Fn(&ExportStats) -> f64| {
        median(
            stats
                .iter()
                .map(|s| f(s) * 1e3 / s.frames.max(1) as f64)
                .collect(),
        )
    };
    Ok(RenderBench {
        world: world.to_owned(),
        layers: layers_name.to_owned(),
        size: [width, height],
        frames: stats[0].frames,
        repeats: stats.len(),
        fps: median(stats.iter().map(ExportStats::fps).collect()),
        cold_first_frame_ms: cold.first_frame_s * 1e3,
        render_ms_per_frame: per_frame(&|s| s.render_s),
        encode_ms_per_frame: per_frame(&|s| s.encode_s),
        adapter: renderer.adapter_info().name.clone(),
    })
}

/// `dpna bench --render`: the rows of [`bench_render`] for every world of `worlds` and the
/// layer sets `all` and `all,-field`, each with a fresh renderer (so each row's cold start
/// includes shader compilation). Frames go to a private temporary directory, removed after
/// each row. `log` hears which row is running.
pub fn bench_render_worlds(
    worlds: &[crate::world::World],
    repeats: usize,
    size: (u32, u32),
    log: &mut dyn FnMut(&str),
) -> Result<RenderBenchTable, ExportError> {
    use crate::render::scene::Layer;
    let dir = std::env::temp_dir().join(format!("dpna-bench-render-{}", std::process::id()));
    let sets = [
        ("all", Layers::all()),
        ("all,-field", Layers::all().without(Layer::Field)),
    ];
    let mut rows = Vec::new();
    for world in worlds {
        let run = crate::sim::simulate(world, crate::planner::PlannerKind::Dpna);
        for (name, layers) in sets {
            let mut renderer = HeadlessRenderer::new()?;
            log(&format!("{} --layers {name}", world.name));
            let row = bench_render(
                &mut renderer,
                &run,
                &world.name,
                name,
                layers,
                size,
                repeats,
                &dir,
            );
            let _ = std::fs::remove_dir_all(&dir);
            rows.push(row?);
        }
    }
    Ok(RenderBenchTable { rows })
}

/// The rows of `dpna bench --render`; its `Display` is the text table.
#[derive(Debug, Clone, PartialEq)]
pub struct RenderBenchTable {
    /// One row per world and layer set.
    pub rows: Vec<RenderBench>,
}

impl std::fmt::Display for RenderBenchTable {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        writeln!(
            f,
            "{:<14} {:<11} {:>6} {:>8} {:>11} {:>10} {:>10}",
            "world", "layers", "frames", "frames/s", "render ms", "encode ms", "cold 1st"
        )?;
        for r in &self.rows {
            writeln!(
                f,
                "{:<14} {:<11} {:>6} {:>8.1} {:>11.1} {:>10.1} {:>8.0} ms",
                r.world,
                r.layers,
                r.frames,
                r.fps,
                r.render_ms_per_frame,
                r.encode_ms_per_frame,
                r.cold_first_frame_ms
            )?;
        }
        if let Some(r) = self.rows.first() {
            writeln!(
                f,
                "{}x{} on {}; medians of {} exports each; render ms: scene + render + readback per \
                 frame (render thread), encode ms: PNG per frame (encoder thread, in parallel)",
                r.size[0], r.size[1], r.adapter, r.repeats
            )?;
        }
        Ok(())
    }
}
