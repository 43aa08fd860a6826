//! `dpna figure`: the paper's figure types for one run, as PNG or SVG files.
//!
//! - `path`: the path with its displacements (Figs. 8-11), the scene at the run's end;
//! - `moving_1..4`: four moments of the motion among moving obstacles (Fig. 12), when the world
//!   has any;
//! - `tracking`: the reference against the tracked path, x against y (Fig. 14);
//! - one plot per [`crate::curves::time_plots`] entry: tracking errors (Fig. 15), sliding
//!   surfaces s1, s2, the Lyapunov function V = y_e^2/2 (eq. 19), speeds and wheel speeds,
//!   headings, coordinates against time (Fig. 13).
//!
//! Scenes come from the renderer's one scene description ([`build_scene`]): PNG through the
//! headless GPU renderer, SVG through [`crate::render::svg`]. Plots are drawn with `plotters`
//! on its bitmap or SVG backend, their text in egui's own font.

use crate::curves::{TimePlot, decimate, time_plots};
use crate::headless::{HeadlessError, HeadlessRenderer, encode_png};
use crate::render::scene::{Frame, Layer, Layers, build_scene};
use crate::render::svg::scene_to_svg;
use crate::sim::Run;
use glam::Vec2;
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::{Path, PathBuf};

/// The file format of every figure.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[cfg_attr(feature = "cli", derive(clap::ValueEnum))]
pub enum FigureFormat {
    /// Raster images.
    Png,
    /// Vector images.
    Svg,
}

impl FigureFormat {
    /// The file extension.
    pub fn extension(self) -> &'static str {
        match self {
            FigureFormat::Png => "png",
            FigureFormat::Svg => "svg",
        }
    }
}

/// What went wrong while making a figure.
#[derive(Debug, thiserror::Error)]
pub enum FigureError {
    /// Rendering a scene or encoding a PNG failed.
    #[error(transparent)]
    Render(#[from] HeadlessError),
    /// A PNG figure needs the headless renderer and none was given.
    #[error("PNG scenes need the headless renderer")]
    NoRenderer,
    /// plotters could not draw a plot.
    #[error("cannot draw the plot {figure}: {cause}")]
    Plot {
        /// The figure's name.
        figure: String,
        /// plotters' message.
        cause: String,
    },
    /// Writing a file failed.
    #[error("cannot write {path}: {cause}")]
    Io {
        /// The file.
        path: PathBuf,
        /// Why.
        cause: std::io::Error,
    },
}

/// One figure of a run: its file stem and what it shows.
#[derive(Debug, Clone, PartialEq)]
pub struct FigureSpec {
    /// The file stem (`path`, `errors`, ...).
    pub name: String,
    /// What it is.
    pub kind: FigureKind,
}

/// The kinds of figure.
#[derive(Debug, Clone, PartialEq)]
pub enum FigureKind {
    /// A scene at time t (s) with these layers.
    Scene {
        /// The moment shown.
        time: f64,
        /// The layers drawn.
        layers: Layers,
    },
    /// The reference against the tracked path (Fig. 14).
    Tracking,
    /// A plot against time.
    Time(TimePlot),
}

/// The layers of the path figure (Figs. 8-11): the world, the tracked path with the
/// displacements as circles, start, goal, the robot and the legend.
pub fn path_layers() -> Layers {
    [
        Layer::Grid,
        Layer::Obstacles,
        Layer::Moving,
        Layer::Robot,
        Layer::Waypoints,
        Layer::Trajectory,
        Layer::Endpoints,
        Layer::Legend,
    ]
    .into_iter()
    .fold(Layers::NONE, Layers::with)
}

/// Every figure `dpna figure` makes of `run`, in order.
pub fn figures_of(run: &Run) -> Vec<FigureSpec> {
    let end = run.duration();
    let mut v = vec![FigureSpec {
        name: "path".into(),
        kind: FigureKind::Scene {
            time: end,
            layers: path_layers(),
        },
    }];
    if !run.world.moving_obstacles.is_empty() {
        for i in 0..4 {
            v.push(FigureSpec {
                name: format!("moving_{}", i + 1),
                kind: FigureKind::Scene {
                    time: end * i as f64 / 3.0,
                    layers: Layers::motion_default(),
                },
            });
        }
    }
    v.push(FigureSpec {
        name: "tracking".into(),
        kind: FigureKind::Tracking,
    });
    for plot in time_plots(&run.world) {
        v.push(FigureSpec {
            name: plot.id.into(),
            kind: FigureKind::Time(plot),
        });
    }
    v
}

/// Makes one figure of `run` as the bytes of a `format` file, `size` px (the SVG's nominal
/// size). A PNG scene is rendered by `renderer`.
pub fn render_figure(
    run: &Run,
    spec: &FigureSpec,
    format: FigureFormat,
    size: (u32, u32),
    renderer: Option<&mut HeadlessRenderer>,
) -> Result<Vec<u8>, FigureError> {
    let plot_err = |cause: String| FigureError::Plot {
        figure: spec.name.clone(),
        cause,
    };
    match &spec.kind {
        FigureKind::Scene { time, layers } => {
            let px = Vec2::new(size.0 as f32, size.1 as f32);
            let scene = build_scene(run, Frame::Time(*time), *layers, px, None);
            match format {
                FigureFormat::Svg => Ok(scene_to_svg(&scene, size.0, size.1).into_bytes()),
                FigureFormat::Png => {
                    let r = renderer.ok_or(FigureError::NoRenderer)?;
                    Ok(encode_png(&r.render_scene(&scene, size.0, size.1)?)?)
                }
            }
        }
        FigureKind::Tracking => {
            plot_bytes(format, size, |root| draw_tracking(root, run)).map_err(plot_err)
        }
        FigureKind::Time(plot) => {
            plot_bytes(format, size, |root| draw_time(root, run, plot)).map_err(plot_err)
        }
    }
}

/// Writes every figure of `run` into `dir` as `NAME.png` or `NAME.svg`, each atomically, and
/// returns the paths written. `renderer` is needed for PNG (the scenes).
pub fn write_figures(
    run: &Run,
    dir: &Path,
    format: FigureFormat,
    size: (u32, u32),
    mut renderer: Option<&mut HeadlessRenderer>,
) -> Result<Vec<PathBuf>, FigureError> {
    let mut written = Vec::new();
    for spec in figures_of(run) {
        let bytes = render_figure(run, &spec, format, size, renderer.as_deref_mut())?;
        let path = dir.join(format!("{}.{}", spec.name, format.extension()));
        crate::atomic_file::write(&path, &bytes).map_err(|cause| FigureError::Io {
            path: path.clone(),
            cause,
        })?;
        written.push(path);
    }
    Ok(written)
}

/// The font family the plots' text is drawn in.
const FONT: &str = "sans-serif";

/// Registers egui's Ubuntu font as the plots' font (once).
fn register_font() {
    static ONCE: std::sync::Once = std::sync::Once::new();
    ONCE.call_once(|| {
        // The bytes are a font egui itself loads: it parses.
        let _ = plotters::style::register_font(
            FONT,
            FontStyle::Normal,
            epaint_default_fonts::UBUNTU_LIGHT,
        );
    });
}

/// Draws with `draw` on a `format` backend of `size` px and returns the file's bytes.
fn plot_bytes(
    format: FigureFormat,
    size: (u32, u32),
    draw: impl for<'a> Fn(DrawArea<'a>) -> Result<(), String>,
) -> Result<Vec<u8>, String> {
    register_font();
    match format {
        FigureFormat::Png => {
            let (w, h) = size;
            let mut rgb = vec![255u8; w as usize * h as usize * 3];
            {
                let root = BitMapBackend::with_buffer(&mut rgb, size).into_drawing_area();
                draw(DrawArea::Bitmap(root))?;
            }
            let img = image::RgbImage::from_raw(w, h, rgb).ok_or("short bitmap")?;
            encode_png(&image::DynamicImage::ImageRgb8(img).to_rgba8()).map_err(|e| e.to_string())
        }
        FigureFormat::Svg => {
            let mut text = String::new();
            {
                let root = SVGBackend::with_string(&mut text, size).into_drawing_area();
                draw(DrawArea::Svg(root))?;
            }
            Ok(text.into_bytes())
        }
    }
}

/// A plot's drawing area on either backend (the drawing code is generic over the two).
enum DrawArea<'a> {
    Bitmap(DrawingArea<BitMapBackend<'a>, Shift>),
    Svg(DrawingArea<SVGBackend<'a>, Shift>),
}

/// Line colours, in legend order (the first six of matplotlib's tab10, which print well).
const PALETTE: [RGBColor; 6] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(255, 127, 14),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
];

/// Points per curve at most: past this the curve is decimated (min and max per bucket).
const MAX_POINTS: usize = 4000;

/// `lo..hi` padded by 5 % (a flat series gets a unit span).
fn padded(lo: f64, hi: f64) -> std::ops::Range<f64> {
    if !(lo.is_finite() && hi.is_finite()) {
        return -1.0..1.0;
    }
    let pad = if hi - lo > 1e-12 {
        0.05 * (hi - lo)
    } else {
        0.5 * lo.abs().max(1.0)
    };
    (lo - pad)..(hi + pad)
}

fn draw_time(area: DrawArea<'_>, run: &Run, plot: &TimePlot) -> Result<(), String> {
    match area {
        DrawArea::Bitmap(root) => time_on(root, run, plot),
        DrawArea::Svg(root) => time_on(root, run, plot),
    }
}

fn draw_tracking(area: DrawArea<'_>, run: &Run) -> Result<(), String> {
    match area {
        DrawArea::Bitmap(root) => tracking_on(root, run),
        DrawArea::Svg(root) => tracking_on(root, run),
    }
}

/// The font size of a plot `h` px high: 720 px gets 18 px text.
fn font_px(h: u32) -> u32 {
    (h as f64 * 0.025).round().clamp(9.0, 60.0) as u32
}

/// One curve of a panel: its legend name, its colour's index in [`PALETTE`], its points.
type Curve = (String, usize, Vec<(f64, f64)>);

fn time_on<DB: DrawingBackend>(
    root: DrawingArea<DB, Shift>,
    run: &Run,
    plot: &TimePlot,
) -> Result<(), String>
where
    DB::ErrorType: 'static,
{
    let e = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
    let font = font_px(root.dim_in_pixel().1);
    root.fill(&WHITE).map_err(e)?;
    let title = format!("{}: {}", run.world.name, plot.title);
    let root = root.titled(&title, (FONT, font + 4)).map_err(e)?;
    // One panel per unit, stacked, sharing the time axis (labelled under the last one); a
    // curve keeps its colour from the plot's legend order.
    let axes = plot.axes();
    let panels = root.split_evenly((axes.len().max(1), 1));
    let colour = |q| plot.curves.iter().position(|&c| c == q).unwrap_or(0) % PALETTE.len();
    for (k, (axis, area)) in axes.iter().zip(panels).enumerate() {
        let last = k + 1 == axes.len();
        let curves: Vec<Curve> = axis
            .curves
            .iter()
            .map(|&q| {
                let points = decimate(&run.trajectory, |s| q.of(s, &run.world), MAX_POINTS);
                (
                    q.label(),
                    colour(q),
                    points.into_iter().map(|p| (p[0], p[1])).collect(),
                )
            })
            .collect();
        let (lo, hi) = curves
            .iter()
            .flat_map(|(_, _, ps)| ps.iter().map(|p| p.1))
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), y| {
                (a.min(y), b.max(y))
            });
        let mut chart = ChartBuilder::on(&area)
            .margin(font / 2)
            .margin_right(font)
            .x_label_area_size(if last { font * 3 } else { font * 3 / 2 })
            .y_label_area_size(font * 4)
            .build_cartesian_2d(0.0..run.duration().max(1e-3), padded(lo, hi))
            .map_err(e)?;
        let y_desc = axis.label();
        let mut mesh = chart.configure_mesh();
        mesh.y_desc(y_desc)
            .label_style((FONT, font))
            .light_line_style(RGBColor(235, 235, 235));
        if last {
            mesh.x_desc("t [s]");
        }
        mesh.draw().map_err(e)?;
        for (name, i, points) in curves {
            let style = PALETTE[i].stroke_width(2);
            chart
                .draw_series(LineSeries::new(points, style))
                .map_err(e)?
                .label(name)
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], style));
        }
        chart
            .configure_series_labels()
            .label_font((FONT, font))
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .position(SeriesLabelPosition::UpperRight)
            .draw()
            .map_err(e)?;
    }
    root.present().map_err(e)
}

fn tracking_on<DB: DrawingBackend>(root: DrawingArea<DB, Shift>, run: &Run) -> Result<(), String>
where
    DB::ErrorType: 'static,
{
    let e = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
    let (w, h) = root.dim_in_pixel();
    let font = font_px(h);
    root.fill(&WHITE).map_err(e)?;
    let step = run.trajectory.len().div_ceil(MAX_POINTS).max(1);
    let samples = run.trajectory.iter().step_by(step);
    let reference: Vec<(f64, f64)> = samples
        .clone()
        .map(|s| (s.reference.x, s.reference.y))
        .collect();
    let tracked: Vec<(f64, f64)> = samples.map(|s| (s.pose.x, s.pose.y)).collect();
    let waypoints: Vec<(f64, f64)> = run
        .waypoints
        .iter()
        .map(|p| (p.x as f64, p.y as f64))
        .collect();
    // The world's box, widened on one axis so that a unit is as long on both (x against y).
    let (lo, hi) = match run.world.bounds {
        Some(b) => (b.min, b.max),
        None => run.world.extent(),
    };
    let (mut x, mut y) = (
        padded(lo.x as f64, hi.x as f64),
        padded(lo.y as f64, hi.y as f64),
    );
    let area_w = w.saturating_sub(font * 6).max(1) as f64;
    let area_h = h.saturating_sub(font * 6).max(1) as f64;
    let per_px = ((x.end - x.start) / area_w).max((y.end - y.start) / area_h);
    let (cx, cy) = (0.5 * (x.start + x.end), 0.5 * (y.start + y.end));
    x = (cx - 0.5 * per_px * area_w)..(cx + 0.5 * per_px * area_w);
    y = (cy - 0.5 * per_px * area_h)..(cy + 0.5 * per_px * area_h);
    let unit = run.world.units.as_deref().unwrap_or("units");
    let mut chart = ChartBuilder::on(&root)
        .caption(
            format!("{}: reference and tracked path (Fig. 14)", run.world.name),
            (FONT, font + 4),
        )
        .margin(font)
        .x_label_area_size(font * 3)
        .y_label_area_size(font * 3)
        .build_cartesian_2d(x, y)
        .map_err(e)?;
    chart
        .configure_mesh()
        .x_desc(format!("x [{unit}]"))
        .y_desc(format!("y [{unit}]"))
        .label_style((FONT, font))
        .light_line_style(RGBColor(235, 235, 235))
        .draw()
        .map_err(e)?;
    let reference_style = PALETTE[0].stroke_width(4);
    chart
        .draw_series(LineSeries::new(reference, reference_style))
        .map_err(e)?
        .label("reference (planned path)")
        .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], reference_style));
    let tracked_style = BLACK.stroke_width(1);
    chart
        .draw_series(LineSeries::new(tracked, tracked_style))
        .map_err(e)?
        .label("tracked by the SMC")
        .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], tracked_style));
    chart
        .draw_series(
            waypoints
                .into_iter()
                .map(|p| Circle::new(p, font / 3, BLACK.stroke_width(1))),
        )
        .map_err(e)?
        .label("displacements u_R(m)")
        .legend(|(x, y)| Circle::new((x + 10, y), 4, BLACK.stroke_width(1)));
    chart
        .configure_series_labels()
        .label_font((FONT, font))
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .position(SeriesLabelPosition::UpperLeft)
        .draw()
        .map_err(e)?;
    root.present().map_err(e)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn run(stem: &str) -> Run {
        let e = crate::world::examples::find(stem).expect("shipped");
        crate::sim::simulate(
            &crate::world::parse_world(e.toml, stem).expect("valid"),
            crate::planner::PlannerKind::Dpna,
        )
    }

    #[test]
    fn a_static_world_has_the_path_tracking_and_every_time_plot() {
        let names: Vec<String> = figures_of(&run("s1")).into_iter().map(|f| f.name).collect();
        assert_eq!(
            names,
            [
                "path",
                "tracking",
                "errors",
                "surfaces",
                "lyapunov",
                "speeds",
                "heading",
                "coordinates"
            ]
        );
    }

    #[test]
    fn a_world_with_movers_adds_four_frames_from_start_to_end() {
        let r = run("s1_dynamic");
        let times: Vec<f64> = figures_of(&r)
            .into_iter()
            .filter_map(|f| match f.kind {
                FigureKind::Scene { time, .. } if f.name.starts_with("moving_") => Some(time),
                _ => None,
            })
            .collect();
        assert_eq!(times.len(), 4);
        assert_eq!((times[0], times[3]), (0.0, r.duration()));
    }

    #[test]
    fn svg_plots_carry_the_title_and_every_curve_name() {
        let r = run("s1_initial_error");
        for spec in figures_of(&r) {
            if let FigureKind::Time(plot) = &spec.kind {
                let svg =
                    render_figure(&r, &spec, FigureFormat::Svg, (640, 360), None).expect("drawn");
                let text = String::from_utf8(svg).expect("utf-8");
                assert!(text.starts_with("<svg"), "{}", spec.name);
                for q in &plot.curves {
                    let label = q.label().replace('&', "&amp;").replace('<', "&lt;");
                    assert!(text.contains(&label), "{}: no {label}", spec.name);
                }
            }
        }
    }

    #[test]
    fn a_png_scene_without_a_renderer_is_an_error_not_a_panic() {
        let r = run("s1");
        let spec = &figures_of(&r)[0];
        assert!(matches!(
            render_figure(&r, spec, FigureFormat::Png, (64, 64), None),
            Err(FigureError::NoRenderer)
        ));
    }
}
