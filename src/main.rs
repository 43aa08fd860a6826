//! The `dpna` command line (DESIGN.md section 3). Argument handling only: the work is in the
//! library.

use anyhow::{Context, Result};
use clap::{Parser, Subcommand};
use dpna::figure::FigureFormat;
use dpna::planner::PlannerKind;
use dpna::render::scene::FrameMode;
use dpna::world::{Motion, WorldError, load_world};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

#[derive(Parser)]
#[command(
    name = "dpna",
    version,
    about = "DPNA planning + sliding mode control: see, teach and measure sensor-based navigation"
)]
struct Cli {
    #[command(subcommand)]
    command: Option<Command>,
    /// World file to open in the GUI.
    world: Option<PathBuf>,
}

#[derive(Subcommand)]
enum Command {
    /// Open the interactive application.
    Gui {
        /// World file (default: the built-in S1).
        world: Option<PathBuf>,
        /// Measure instead: a 1280x720 window, every layer on, stepping one displacement per
        /// frame and editing (replanning) every 8th frame; prints frame times after N frames
        /// and closes.
        #[arg(long, value_name = "N", value_parser = clap::value_parser!(u32).range(1..=100000))]
        frame_stats: Option<u32>,
        /// With --frame-stats: measure an empty window of the same size instead (nothing
        /// drawn, only cleared and presented), the floor of this machine.
        #[arg(long, requires = "frame_stats")]
        bare: bool,
        /// stop (the paper: rest at every local objective) or continuous (drive through
        /// them); default: the world file's `[controller] motion`.
        #[arg(long, value_parser = parse_motion, requires = "world")]
        motion: Option<Motion>,
        /// The planner to open with: dpna, dpna-ga, apf, vfh, dwa or bug2 (default: the last
        /// session's).
        #[arg(long, value_parser = parse_planner)]
        planner: Option<PlannerKind>,
    },
    /// Plan and track one world; print a summary, or JSON with --json.
    Plan {
        /// World file.
        world: PathBuf,
        /// dpna, dpna-ga, apf, vfh, dwa or bug2.
        #[arg(long, default_value = "dpna", value_parser = parse_planner)]
        planner: PlannerKind,
        /// stop (the paper: rest at every local objective) or continuous (drive through
        /// them); default: the world file's `[controller] motion`.
        #[arg(long, value_parser = parse_motion)]
        motion: Option<Motion>,
        /// Print the JSON document of DESIGN.md section 3.
        #[arg(long)]
        json: bool,
        /// Leave the trajectory out of the JSON.
        #[arg(long)]
        no_trajectory: bool,
    },
    /// Render a run headless to PNG frames (and a GIF), without a display or a GPU.
    Render {
        /// World file.
        world: PathBuf,
        /// Directory for frame_0000.png, frame_0001.png, ...
        #[arg(long)]
        out: PathBuf,
        /// Frame size, WIDTHxHEIGHT.
        #[arg(long, default_value = "1280x720", value_parser = parse_size)]
        size: (u32, u32),
        /// One frame per displacement, or the motion over time.
        #[arg(long, value_enum, default_value_t = FrameMode::Displacements)]
        frames: FrameMode,
        /// Frames per second for --frames time and for the GIF.
        #[arg(long, default_value_t = 10.0, value_parser = parse_fps)]
        fps: f64,
        /// Also write an animated GIF.
        #[arg(long)]
        gif: Option<PathBuf>,
        /// Comma-separated layers (`all`, `-name` removes one); default depends on --frames.
        #[arg(long, value_parser = parse_layers)]
        layers: Option<dpna::render::scene::Layers>,
        /// dpna, dpna-ga, apf, vfh, dwa or bug2.
        #[arg(long, default_value = "dpna", value_parser = parse_planner)]
        planner: PlannerKind,
        /// stop (the paper: rest at every local objective) or continuous (drive through
        /// them); default: the world file's `[controller] motion`.
        #[arg(long, value_parser = parse_motion)]
        motion: Option<Motion>,
        /// png (rendered on the GPU, or on the CPU's lavapipe) or svg (vector files, the same
        /// scenes; no GPU needed, no GIF).
        #[arg(long, value_enum, default_value_t = FigureFormat::Png)]
        format: FigureFormat,
    },
    /// Write the paper's figure types for a world: the path with its displacements (Figs.
    /// 8-11), moving-obstacle frames (Fig. 12), the reference against the tracked path (Fig.
    /// 14) and plots against time: tracking errors (Fig. 15), sliding surfaces s1 and s2, the
    /// Lyapunov function V = y_e^2/2 (eq. 19), speeds and wheel speeds, headings and
    /// coordinates (Fig. 13).
    Figure {
        /// World file.
        world: PathBuf,
        /// Directory for path.png, errors.png, ... (created if missing).
        #[arg(long)]
        out: PathBuf,
        /// png or svg.
        #[arg(long, value_enum, default_value_t = FigureFormat::Png)]
        format: FigureFormat,
        /// Figure size, WIDTHxHEIGHT.
        #[arg(long, default_value = "1280x720", value_parser = parse_size)]
        size: (u32, u32),
        /// dpna, dpna-ga, apf, vfh, dwa or bug2.
        #[arg(long, default_value = "dpna", value_parser = parse_planner)]
        planner: PlannerKind,
        /// stop (the paper: rest at every local objective) or continuous (drive through
        /// them); default: the world file's `[controller] motion`.
        #[arg(long, value_parser = parse_motion)]
        motion: Option<Motion>,
    },
    /// Snapshot-test rendered frames: render each world's frames and compare them with the
    /// reference PNGs in --refs (WORLDSTEM_0000.png, ...). Prints a line per frame; on a
    /// mismatch writes NAME-actual.png and NAME-diff.png beside the reference and exits 1.
    Snapshot {
        /// World files.
        #[arg(required = true)]
        worlds: Vec<PathBuf>,
        /// Directory of the reference PNGs.
        #[arg(long, value_name = "DIR")]
        refs: PathBuf,
        /// Write the references (those missing or outside the tolerance) instead of failing.
        #[arg(long)]
        update: bool,
        /// Frame size, WIDTHxHEIGHT.
        #[arg(long, default_value = "640x360", value_parser = parse_size)]
        size: (u32, u32),
        /// One frame per displacement, or the motion over time.
        #[arg(long, value_enum, default_value_t = FrameMode::Displacements)]
        frames: FrameMode,
        /// Frames per second for --frames time.
        #[arg(long, default_value_t = 2.0, value_parser = parse_fps)]
        fps: f64,
        /// Comma-separated layers (`all`, `-name` removes one); default depends on --frames.
        #[arg(long, value_parser = parse_layers)]
        layers: Option<dpna::render::scene::Layers>,
        /// dpna, dpna-ga, apf, vfh, dwa or bug2.
        #[arg(long, default_value = "dpna", value_parser = parse_planner)]
        planner: PlannerKind,
        /// stop (the paper: rest at every local objective) or continuous (drive through
        /// them); default: the world file's `[controller] motion`.
        #[arg(long, value_parser = parse_motion)]
        motion: Option<Motion>,
        /// A pixel changes when a channel differs by more than this (0-255).
        #[arg(long, default_value_t = dpna::snapshot::Tolerance::default().noise)]
        noise: u8,
        /// A frame matches while at most this many pixels change.
        #[arg(long, default_value_t = dpna::snapshot::Tolerance::default().max_changed)]
        max_changed: usize,
    },
    /// Print a share link for a world file: the web page's URL, then `#world=` and the file
    /// compressed (raw DEFLATE, base64url), then `&m=N` with --m.
    Link {
        /// World file.
        world: PathBuf,
        /// The displacement the link opens at.
        #[arg(long, value_name = "N")]
        m: Option<usize>,
        /// The web page's URL (where `bash web/build.sh`'s site is served).
        #[arg(long, value_name = "URL", default_value = dpna::link::DEFAULT_BASE)]
        base: String,
    },
    /// Validate world files.
    Check {
        /// World files.
        #[arg(required = true)]
        worlds: Vec<PathBuf>,
    },
    /// DPNA against DPNA-GA, side by side in one run.
    Bench {
        /// World files (default: every worlds/*.toml).
        worlds: Vec<PathBuf>,
        /// Print JSON.
        #[arg(long)]
        json: bool,
        /// Repeats per world and planner, or per sweep point (the median is reported).
        #[arg(long, default_value_t = 5, value_parser = clap::value_parser!(u32).range(1..=1000))]
        repeats: u32,
        /// Scaling sweeps instead of worlds: time per displacement against N, K and the
        /// number of obstacles (generated worlds).
        #[arg(long, conflicts_with = "worlds")]
        sweep: bool,
        /// With --sweep: also write the log-log scaling plot to this PNG.
        #[arg(long, requires = "sweep", value_name = "FILE.png")]
        plot: Option<PathBuf>,
        /// Headless rendering speed instead: `dpna render` of each world (one frame per
        /// displacement, PNGs written to a temporary directory) with every layer, and with
        /// every layer but the field.
        #[arg(long, conflicts_with = "sweep")]
        render: bool,
        /// With --render: frame size, WIDTHxHEIGHT.
        #[arg(long, requires = "render", default_value = "1280x720", value_parser = parse_size)]
        size: (u32, u32),
        /// stop, continuous, or both (every world in each mode); default: each world file's.
        #[arg(long, value_parser = parse_motions)]
        motion: Option<Motions>,
        /// BARN's limit: a run slower than this many simulated seconds to the goal is a
        /// failure (BARN uses 100).
        #[arg(long, value_name = "SECONDS", value_parser = parse_time_limit)]
        time_limit: Option<f64>,
        /// The planners, comma-separated (dpna, dpna-ga, apf, vfh, dwa, bug2), or `all`;
        /// default: dpna,dpna-ga.
        #[arg(long, alias = "planner", value_parser = parse_planners, conflicts_with_all = ["sweep", "render"])]
        planners: Option<Planners>,
    },
}

/// Input the user can fix that is found outside world files (an output path that cannot be
/// written): one error line and exit status 2, like a bad world file.
#[derive(Debug, thiserror::Error)]
#[error("{0}")]
struct BadInput(String);

/// lavapipe warns on every start when XDG_RUNTIME_DIR is unset (as in CI and containers). For
/// the commands that make a GPU context, this points it at a private directory of our own,
/// created before any thread exists and removed when `main` returns (also after an error or
/// a panic, which unwinds through it); other commands create nothing.
struct RuntimeDir(Option<PathBuf>);

impl RuntimeDir {
    fn for_gpu_commands() -> Self {
        if std::env::var_os("XDG_RUNTIME_DIR").is_some() {
            return Self(None);
        }
        let temp = std::env::temp_dir();
        remove_stale_runtime_dirs(&temp, Path::new("/proc"));
        let dir = temp.join(format!("dpna-runtime-{}", std::process::id()));
        if std::fs::create_dir_all(&dir).is_err() {
            return Self(None);
        }
        #[cfg(unix)]
        {
            use std::os::unix::fs::PermissionsExt;
            let _ = std::fs::set_permissions(&dir, std::fs::Permissions::from_mode(0o700));
        }
        // SAFETY: called in main before any other thread is started.
        unsafe { std::env::set_var("XDG_RUNTIME_DIR", &dir) };
        Self(Some(dir))
    }
}

/// Removes the runtime directories in `temp` of earlier runs that are gone (killed before
/// `main` returned, so [`RuntimeDir`] could not remove its own): those whose process id has no
/// entry in `proc`. Nothing where `proc` does not exist (no procfs), nor what this user may
/// not remove.
fn remove_stale_runtime_dirs(temp: &Path, proc: &Path) {
    if !proc.is_dir() {
        return;
    }
    let Ok(entries) = std::fs::read_dir(temp) else {
        return;
    };
    for entry in entries.flatten() {
        let name = entry.file_name();
        let Some(pid) = name
            .to_str()
            .and_then(|n| n.strip_prefix("dpna-runtime-"))
            .filter(|pid| !pid.is_empty() && pid.bytes().all(|b| b.is_ascii_digit()))
        else {
            continue;
        };
        if !proc.join(pid).exists() {
            let _ = std::fs::remove_dir_all(entry.path());
        }
    }
}

impl Drop for RuntimeDir {
    fn drop(&mut self) {
        if let Some(dir) = &self.0 {
            let _ = std::fs::remove_dir_all(dir);
        }
    }
}

/// Whether `command` makes a GPU context (a window or the headless renderer).
fn uses_gpu(command: &Option<Command>) -> bool {
    matches!(
        command,
        None | Some(Command::Gui { .. })
            | Some(Command::Render {
                format: FigureFormat::Png,
                ..
            })
            | Some(Command::Figure {
                format: FigureFormat::Png,
                ..
            })
            | Some(Command::Snapshot { .. })
            | Some(Command::Bench { render: true, .. })
            | Some(Command::Bench { plot: Some(_), .. })
    )
}

fn parse_size(s: &str) -> Result<(u32, u32), String> {
    let (w, h) = s
        .split_once(['x', 'X'])
        .ok_or_else(|| format!("size `{s}` is not WIDTHxHEIGHT (e.g. 1280x720)"))?;
    let w: u32 = w
        .trim()
        .parse()
        .map_err(|_| format!("bad width in `{s}`"))?;
    let h: u32 = h
        .trim()
        .parse()
        .map_err(|_| format!("bad height in `{s}`"))?;
    if !(16..=8192).contains(&w) || !(16..=8192).contains(&h) {
        return Err(format!("size `{s}`: each side must be between 16 and 8192"));
    }
    Ok((w, h))
}

fn parse_fps(s: &str) -> Result<f64, String> {
    let f: f64 = s
        .parse()
        .map_err(|_| format!("fps `{s}` is not a number"))?;
    if !(0.1..=240.0).contains(&f) {
        return Err(format!("fps must be between 0.1 and 240, got {f}"));
    }
    Ok(f)
}

/// A lesson's layers: its list, checked against the renderer's names, or the displacement
/// default.
fn lesson_layers(lesson: &dpna::world::Lesson) -> Result<dpna::render::scene::Layers, String> {
    match &lesson.layers {
        Some(list) => {
            dpna::render::scene::Layers::parse(list).map_err(|e| format!("[lesson] layers: {e}"))
        }
        None => Ok(dpna::render::scene::Layers::displacement_default()),
    }
}

/// `dpna render LESSON --out DIR`: the lesson's view as DIR/view.png.
fn render_lesson(
    w: &dpna::world::World,
    lesson: &dpna::world::Lesson,
    planner: PlannerKind,
    out: &std::path::Path,
    size: (u32, u32),
    format: FigureFormat,
) -> Result<ExitCode> {
    if format == FigureFormat::Svg {
        return Err(BadInput("a lesson renders its view as PNG (--format png)".into()).into());
    }
    let layers = lesson_layers(lesson).map_err(BadInput)?;
    dpna::export::check_dir_output(out).map_err(|e| BadInput(e.to_string()))?;
    let kind = lesson
        .planner
        .as_deref()
        .and_then(PlannerKind::parse)
        .unwrap_or(planner);
    let run = dpna::sim::simulate(w, kind);
    let scene = dpna::render::scene::lesson_scene(
        &run,
        lesson,
        layers,
        glam::Vec2::new(size.0 as f32, size.1 as f32),
    );
    let mut renderer = dpna::headless::HeadlessRenderer::new()?;
    let img = renderer.render_scene(&scene, size.0, size.1)?;
    let path = out.join("view.png");
    dpna::atomic_file::write(&path, &dpna::headless::encode_png(&img)?)
        .map_err(|e| anyhow::anyhow!("cannot write {}: {e}", path.display()))?;
    eprintln!(
        "wrote {} (the lesson's view: displacement {} of {}, {} notes)",
        path.display(),
        lesson
            .displacement
            .min(run.displacements.len().saturating_sub(1)),
        run.world.name,
        lesson.notes.len()
    );
    Ok(ExitCode::SUCCESS)
}

fn parse_layers(s: &str) -> Result<dpna::render::scene::Layers, String> {
    dpna::render::scene::Layers::parse(s)
}

fn parse_motion(s: &str) -> Result<Motion, String> {
    Motion::parse(s).ok_or_else(|| format!("unknown motion `{s}` (expected stop or continuous)"))
}

/// `bench --motion`'s modes: one, or both.
#[derive(Debug, Clone)]
struct Motions(Vec<Motion>);

fn parse_motions(s: &str) -> Result<Motions, String> {
    if s == "both" {
        return Ok(Motions(Motion::ALL.to_vec()));
    }
    Motion::parse(s)
        .map(|m| Motions(vec![m]))
        .ok_or_else(|| format!("unknown motion `{s}` (expected stop, continuous or both)"))
}

/// `bench --planners`: the planners to run, in the order given.
#[derive(Debug, Clone)]
struct Planners(Vec<PlannerKind>);

fn parse_planners(s: &str) -> Result<Planners, String> {
    if s == "all" {
        return Ok(Planners(PlannerKind::ALL.to_vec()));
    }
    let mut out = Vec::new();
    for name in s.split(',').map(str::trim) {
        let k = parse_planner(name)?;
        if !out.contains(&k) {
            out.push(k);
        }
    }
    Ok(Planners(out))
}

fn parse_time_limit(s: &str) -> Result<f64, String> {
    match s.parse::<f64>() {
        Ok(v) if v.is_finite() && v > 0.0 && v <= 1e9 => Ok(v),
        _ => Err(format!(
            "`{s}` is not a time limit in seconds (a number above 0)"
        )),
    }
}

/// `path` loaded, with the command line's motion in place of the file's when given (its
/// worst case checked again: continuous motion budgets more steps per displacement).
fn load_with(path: &Path, motion: Option<Motion>) -> Result<dpna::world::World> {
    let mut w = load_world(path)?;
    if let Some(m) = motion {
        w.controller.motion = m;
        within_budget(&w, path)?;
    }
    Ok(w)
}

/// Bad input when `world` (from `path`, with a motion from the command line) exceeds a limit.
fn within_budget(world: &dpna::world::World, path: &Path) -> Result<()> {
    dpna::world::budget::check(world).map_err(|e| {
        BadInput(format!(
            "{}: with --motion {}: [{}] {}: {e}",
            path.display(),
            world.controller.motion.name(),
            e.table,
            e.key
        ))
    })?;
    Ok(())
}

fn parse_planner(s: &str) -> Result<PlannerKind, String> {
    PlannerKind::parse(s).ok_or_else(|| {
        format!("unknown planner `{s}` (expected dpna, dpna-ga, apf, vfh, dwa or bug2)")
    })
}

fn main() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(c) => c,
        Err(e) if e.use_stderr() => {
            // One line, as for every other bad input: clap's first line names the problem.
            let text = e.render().to_string();
            let first = text.lines().next().unwrap_or("error: invalid arguments");
            eprintln!("{first} (see dpna --help)");
            return ExitCode::from(2);
        }
        Err(e) => {
            let _ = e.print();
            return ExitCode::SUCCESS;
        }
    };
    let _runtime_dir = uses_gpu(&cli.command).then(RuntimeDir::for_gpu_commands);
    match run(cli) {
        Ok(code) => code,
        Err(e) => {
            if let Some(w) = e.downcast_ref::<WorldError>() {
                eprintln!("error: {w}");
                return ExitCode::from(2);
            }
            if let Some(b) = e.downcast_ref::<BadInput>() {
                eprintln!("error: {b}");
                return ExitCode::from(2);
            }
            eprintln!("error: {e:#}");
            ExitCode::from(1)
        }
    }
}

#[cfg(feature = "gui")]
fn open_gui(
    world: Option<PathBuf>,
    planner: Option<PlannerKind>,
    frame_stats: Option<u32>,
    bare: bool,
    motion: Option<Motion>,
) -> Result<ExitCode> {
    let opened = match world {
        Some(p) => Some((load_with(&p, motion)?, p)),
        None => None,
    };
    let stats = frame_stats.map(|n| dpna::app::FrameStatsOptions {
        frames: n as usize,
        bare,
    });
    dpna::app::run_native(opened, planner, stats)
        .map_err(|e| anyhow::anyhow!("cannot open the window: {e}"))?;
    Ok(ExitCode::SUCCESS)
}

#[cfg(not(feature = "gui"))]
fn open_gui(
    world: Option<PathBuf>,
    planner: Option<PlannerKind>,
    frame_stats: Option<u32>,
    bare: bool,
    motion: Option<Motion>,
) -> Result<ExitCode> {
    let _ = (world, planner, frame_stats, bare, motion);
    anyhow::bail!(
        "this build has no GUI (feature `gui` off): use `dpna plan WORLD` (see README.md)"
    );
}

fn run(cli: Cli) -> Result<ExitCode> {
    match cli.command {
        None => open_gui(cli.world, None, None, false, None),
        Some(Command::Gui {
            world,
            frame_stats,
            bare,
            motion,
            planner,
        }) => open_gui(world.or(cli.world), planner, frame_stats, bare, motion),
        Some(Command::Plan {
            world,
            planner,
            motion,
            json,
            no_trajectory,
        }) => {
            let w = load_with(&world, motion)?;
            let run = dpna::sim::simulate(&w, planner);
            let report = dpna::report::plan_report(&run, !no_trajectory);
            if json {
                println!("{}", serde_json::to_string(&report)?);
            } else {
                print!("{report}");
            }
            Ok(ExitCode::SUCCESS)
        }
        Some(Command::Render {
            world,
            out,
            size,
            frames,
            fps,
            gif,
            layers,
            planner,
            motion,
            format,
        }) => {
            if format == FigureFormat::Svg && gif.is_some() {
                return Err(BadInput(
                    "--gif needs --format png (a GIF is made of rendered frames)".into(),
                )
                .into());
            }
            let w = load_with(&world, motion)?;
            // A lesson renders its view: its displacement, layers, camera and notes.
            if let Some(lesson) = w.lesson.clone() {
                return render_lesson(&w, &lesson, planner, &out, size, format);
            }
            let opts = dpna::export::ExportOptions {
                width: size.0,
                height: size.1,
                mode: frames,
                fps,
                layers,
                out_dir: Some(out.clone()),
                gif: gif.clone(),
                cancel: None,
            };
            // Outputs first: a path that cannot be written is bad input, found before the run.
            dpna::export::check_outputs(&opts).map_err(|e| BadInput(e.to_string()))?;
            let run = dpna::sim::simulate(&w, planner);
            if format == FigureFormat::Svg {
                let n = dpna::export::export_svg(&run, &opts, &mut |_, _| {})?;
                eprintln!("wrote {n} SVG frames to {}", out.display());
                return Ok(ExitCode::SUCCESS);
            }
            let mut renderer = dpna::headless::HeadlessRenderer::new()?;
            let bar = indicatif::ProgressBar::new(0);
            bar.set_style(
                indicatif::ProgressStyle::with_template("{bar:40} {pos}/{len} frames {elapsed}")
                    .expect("valid template"),
            );
            let stats = dpna::export::export(&mut renderer, &run, &opts, &mut |done, total| {
                bar.set_length(total as u64);
                bar.set_position(done as u64);
            })?;
            bar.finish_and_clear();
            let adapter = renderer.adapter_info();
            eprintln!(
                "wrote {} frames to {}{} in {:.2} s ({:.1} frames/s, first frame {:.0} ms with shader compilation; render+readback {:.1} ms/frame, encoding {:.1} ms/frame in parallel) on {} ({:?})",
                stats.frames,
                out.display(),
                gif.map_or(String::new(), |g| format!(" and {}", g.display())),
                stats.wall_s,
                stats.fps(),
                stats.first_frame_s * 1e3,
                stats.render_s * 1e3 / stats.frames.max(1) as f64,
                stats.encode_s * 1e3 / stats.frames.max(1) as f64,
                adapter.name,
                adapter.backend,
            );
            Ok(ExitCode::SUCCESS)
        }
        Some(Command::Figure {
            world,
            out,
            format,
            size,
            planner,
            motion,
        }) => {
            let w = load_with(&world, motion)?;
            dpna::export::check_dir_output(&out).map_err(|e| BadInput(e.to_string()))?;
            let run = dpna::sim::simulate(&w, planner);
            let mut renderer = match format {
                FigureFormat::Png => Some(dpna::headless::HeadlessRenderer::new()?),
                FigureFormat::Svg => None,
            };
            let written = dpna::figure::write_figures(&run, &out, format, size, renderer.as_mut())?;
            for path in &written {
                println!("{}", path.display());
            }
            eprintln!(
                "wrote {} figures of {} ({}, {} displacements) to {}",
                written.len(),
                run.world.name,
                run.status.name(),
                run.displacement_count(),
                out.display()
            );
            Ok(ExitCode::SUCCESS)
        }
        Some(Command::Snapshot {
            worlds,
            refs,
            update,
            size,
            frames,
            fps,
            layers,
            planner,
            motion,
            noise,
            max_changed,
        }) => snapshot(
            &worlds,
            &refs,
            update,
            size,
            (frames, fps, layers),
            (planner, motion),
            dpna::snapshot::Tolerance { noise, max_changed },
        ),
        Some(Command::Link { world, m, base }) => {
            // The file as written (comments kept), once it is known to load.
            let text = dpna::world::read_world_text(&world)?;
            dpna::world::parse_world(&text, &world.display().to_string())?;
            let url = dpna::link::link(&base, &text, m).map_err(|e| BadInput(e.to_string()))?;
            println!("{url}");
            Ok(ExitCode::SUCCESS)
        }
        Some(Command::Check { worlds }) => {
            let mut bad = 0;
            for path in &worlds {
                match load_world(path) {
                    Ok(w) if w.lesson.as_ref().is_some_and(|l| lesson_layers(l).is_err()) => {
                        let e = w.lesson.as_ref().map(lesson_layers).and_then(Result::err);
                        eprintln!("error: {}: {}", path.display(), e.unwrap_or_default());
                        bad += 1;
                    }
                    Ok(w) => {
                        eprintln!(
                            "ok: {} ({}: {} obstacles, {} moving)",
                            path.display(),
                            w.name,
                            w.obstacles.len(),
                            w.moving_obstacles.len()
                        );
                        for warning in w.controller.loop_warnings() {
                            eprintln!("warning: {}: [controller] {warning}", path.display());
                        }
                    }
                    Err(e) => {
                        eprintln!("error: {e}");
                        bad += 1;
                    }
                }
            }
            Ok(if bad == 0 {
                ExitCode::SUCCESS
            } else {
                ExitCode::from(2)
            })
        }
        Some(Command::Bench {
            sweep: true,
            json,
            repeats,
            plot,
            ..
        }) => {
            if let Some(path) = &plot {
                dpna::export::check_file_output(path).map_err(|e| BadInput(e.to_string()))?;
            }
            let cfg = dpna::bench::SweepConfig {
                repeats: repeats as usize,
                ..Default::default()
            };
            let report = dpna::bench::run_sweeps(&cfg, &mut |p, v| {
                eprintln!("sweep {} = {v}", p.symbol());
            });
            if let Some(path) = plot {
                dpna::bench::plot::write_png(&report, &path)
                    .context("no GPU adapter for the plot (headless rendering)")?;
                eprintln!("wrote {}", path.display());
            }
            if json {
                println!("{}", serde_json::to_string(&report)?);
            } else {
                print!("{report}");
            }
            Ok(ExitCode::SUCCESS)
        }
        Some(Command::Bench {
            render: true,
            worlds,
            json,
            repeats,
            size,
            ..
        }) => bench_render(worlds, json, repeats as usize, size),
        Some(Command::Bench {
            worlds,
            json,
            repeats,
            motion,
            time_limit,
            planners,
            ..
        }) => {
            let paths = if worlds.is_empty() {
                default_worlds()?
            } else {
                worlds
            };
            let mut loaded = Vec::new();
            for p in &paths {
                loaded.push(load_world(p)?);
            }
            let n = loaded.len();
            for (w, p) in loaded.iter().zip(&paths) {
                for m in motion.iter().flat_map(|m| &m.0) {
                    let mut w = w.clone();
                    w.controller.motion = *m;
                    within_budget(&w, p)?;
                }
            }
            let options = dpna::bench::CompareOptions {
                repeats: repeats as usize,
                motions: motion.map_or_else(Vec::new, |m| m.0),
                time_limit_s: time_limit,
                planners: planners.map_or_else(Vec::new, |p| p.0),
            };
            let report = dpna::bench::compare(&loaded, &options, &mut |i, name| {
                eprintln!("[{}/{n}] {name}", i + 1);
            });
            if json {
                println!("{}", serde_json::to_string(&report)?);
            } else {
                print!("{report}");
            }
            Ok(ExitCode::SUCCESS)
        }
    }
}

fn bench_render(
    worlds: Vec<PathBuf>,
    json: bool,
    repeats: usize,
    size: (u32, u32),
) -> Result<ExitCode> {
    let paths = if worlds.is_empty() {
        default_worlds()?
    } else {
        worlds
    };
    let mut loaded = Vec::new();
    for p in &paths {
        loaded.push(load_world(p)?);
    }
    let table = dpna::export::bench_render_worlds(&loaded, repeats, size, &mut |line| {
        eprintln!("{line}");
    })?;
    if json {
        println!("{}", serde_json::to_string(&table.rows)?);
    } else {
        print!("{table}");
    }
    Ok(ExitCode::SUCCESS)
}

/// `dpna snapshot`: every frame of every world against its reference; exit 1 on any failure.
fn snapshot(
    worlds: &[PathBuf],
    refs: &Path,
    update: bool,
    size: (u32, u32),
    (mode, fps, layers): (FrameMode, f64, Option<dpna::render::scene::Layers>),
    (planner, motion): (PlannerKind, Option<Motion>),
    tolerance: dpna::snapshot::Tolerance,
) -> Result<ExitCode> {
    use dpna::snapshot::{check_against, describe, render_frame};
    // Every world first: a bad file is bad input before anything is rendered.
    let mut loaded = Vec::new();
    for path in worlds {
        let stem = path
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_else(|| "world".to_owned());
        loaded.push((stem, load_with(path, motion)?));
    }
    if update {
        std::fs::create_dir_all(refs)
            .map_err(|e| BadInput(format!("cannot create {}: {e}", refs.display())))?;
    } else if !refs.is_dir() {
        return Err(BadInput(format!(
            "no reference directory {} (--update makes it and writes the references)",
            refs.display()
        ))
        .into());
    }
    let layers = layers.unwrap_or(dpna::export::default_layers(mode));
    let mut renderer = dpna::headless::HeadlessRenderer::new()?;
    let (mut failed, mut total) = (0, 0);
    for (stem, world) in &loaded {
        let run = dpna::sim::simulate(world, planner);
        for (i, frame) in dpna::export::frames_of(&run, mode, fps)
            .into_iter()
            .enumerate()
        {
            let img = render_frame(&mut renderer, &run, frame, layers, size)?;
            let reference = refs.join(format!("{stem}_{i:04}.png"));
            let verdict = check_against(&img, &reference, update, &tolerance)?;
            println!("{}", describe(&verdict, &reference, size, &tolerance));
            failed += usize::from(verdict.failed());
            total += 1;
        }
    }
    eprintln!(
        "{total} frames, {failed} failed{}",
        if update { " (references updated)" } else { "" }
    );
    Ok(if failed == 0 {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(1)
    })
}

fn default_worlds() -> Result<Vec<PathBuf>> {
    let dir = Path::new("worlds");
    let mut v: Vec<PathBuf> = std::fs::read_dir(dir)
        .with_context(|| {
            format!(
                "cannot list {} (run from the repository root or name the worlds)",
                dir.display()
            )
        })?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .collect();
    v.sort();
    Ok(v)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn runtime_dirs_of_processes_that_are_gone_are_removed_and_no_others() {
        /// Removes the test's directory however the test ends.
        struct Scratch(PathBuf);
        impl Drop for Scratch {
            fn drop(&mut self) {
                let _ = std::fs::remove_dir_all(&self.0);
            }
        }
        let scratch =
            Scratch(std::env::temp_dir().join(format!("dpna-stale-test-{}", std::process::id())));
        let root = &scratch.0;
        let (temp, proc) = (root.join("tmp"), root.join("proc"));
        for d in [
            "dpna-runtime-11",
            "dpna-runtime-22",
            "dpna-runtime-",
            "dpna-runtime-3x",
            "other-44",
        ] {
            std::fs::create_dir_all(temp.join(d)).unwrap();
        }
        std::fs::create_dir_all(proc.join("22")).unwrap();
        remove_stale_runtime_dirs(&temp, &proc);
        let mut left: Vec<String> = std::fs::read_dir(&temp)
            .unwrap()
            .map(|e| e.unwrap().file_name().into_string().unwrap())
            .collect();
        left.sort();
        assert_eq!(
            left,
            [
                "dpna-runtime-",
                "dpna-runtime-22",
                "dpna-runtime-3x",
                "other-44"
            ]
        );
        // Without a procfs nothing is removed.
        remove_stale_runtime_dirs(&temp, &root.join("no-proc"));
        std::fs::create_dir_all(temp.join("dpna-runtime-55")).unwrap();
        remove_stale_runtime_dirs(&temp, &root.join("no-proc"));
        assert!(temp.join("dpna-runtime-55").is_dir());
    }
}
