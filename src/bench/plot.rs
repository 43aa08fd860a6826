//! The scaling plot of `dpna bench --sweep --plot FILE.png`: one log-log panel per sweep (time
//! per displacement against N, K and the obstacle count), one line per measured piece, built
//! as [`DrawData`] for the project's renderer (headless PNG via [`crate::headless`]).
//!
//! The camera maps world units to screen pixels one to one (world y up), so the layout is
//! computed in pixels and every data point is placed by its own log scale.

use super::{Sweep, SweepPoint, SweepReport};
use crate::render::overlay::{LegendEntry, Swatch, add_legend};
use crate::render::{Anchor, Camera2D, DrawData, LabelPos, MarkerShape, Rgba, Stroke};
use glam::Vec2;

const INK: Rgba = [0.12, 0.12, 0.12, 1.0];

/// One plotted series: its legend text, colour, dash and value.
struct Series {
    label: &'static str,
    color: Rgba,
    dashed: bool,
    marker: MarkerShape,
    value: fn(&SweepPoint) -> f64,
}

const SERIES: [Series; 5] = [
    Series {
        label: "DPNA plan() total (planning_time_ms)",
        color: [0.05, 0.05, 0.05, 1.0],
        dashed: false,
        marker: MarkerShape::Circle,
        value: |p| p.plan_us,
    },
    Series {
        label: "DPNA-GA plan() total (J=10, H=30)",
        color: [0.84, 0.15, 0.16, 1.0],
        dashed: true,
        marker: MarkerShape::Square,
        value: |p| p.plan_ga_us,
    },
    Series {
        label: "candidate evaluation (N x F)",
        color: [0.17, 0.63, 0.17, 1.0],
        dashed: false,
        marker: MarkerShape::Plus,
        value: |p| p.evaluation_us,
    },
    Series {
        label: "Evaluator::new (safety table)",
        color: [1.0, 0.50, 0.05, 1.0],
        dashed: false,
        marker: MarkerShape::Cross,
        value: |p| p.safety_us,
    },
    Series {
        label: "scan (K rays, not in plan time)",
        color: [0.12, 0.47, 0.71, 1.0],
        dashed: true,
        marker: MarkerShape::Asterisk,
        value: |p| p.scan_us,
    },
];

fn decade_label(e: i32, unit: &str) -> String {
    let v = 10f64.powi(e);
    let s = if e >= 6 {
        format!("{}M", 10i64.pow((e - 6) as u32))
    } else if e >= 3 {
        format!("{}k", 10i64.pow((e - 3) as u32))
    } else if e >= 0 {
        format!("{}", v as i64)
    } else {
        format!("{v}")
    };
    if unit.is_empty() {
        s
    } else {
        format!("{s} {unit}")
    }
}

/// Whole decades `[lo, hi]` (exponents) covering every positive value.
fn decades(values: impl Iterator<Item = f64>) -> (i32, i32) {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for v in values.filter(|v| *v > 0.0 && v.is_finite()) {
        lo = lo.min(v.log10());
        hi = hi.max(v.log10());
    }
    if !lo.is_finite() {
        return (0, 1);
    }
    let (lo, hi) = (lo.floor() as i32, hi.ceil() as i32);
    (lo, hi.max(lo + 1))
}

fn x_title(s: &Sweep, r: &SweepReport) -> String {
    let c = &r.config;
    match s.parameter {
        super::SweepParameter::Candidates => format!(
            "N, candidates per displacement  (K = {}, {} discs)",
            c.base_rays, c.base_obstacles
        ),
        super::SweepParameter::Rays => format!(
            "K = n*q, scan rays  (N = {}, {} discs)",
            c.base_candidates, c.base_obstacles
        ),
        super::SweepParameter::Obstacles => format!(
            "obstacles, discs in the world  (N = {}, K = {})",
            c.base_candidates, c.base_rays
        ),
    }
}

/// Renders [`scaling_plot`] headless (1600 x 620) and writes it to `path` as a PNG (atomically).
#[cfg(not(target_arch = "wasm32"))]
pub fn write_png(
    report: &SweepReport,
    path: &std::path::Path,
) -> Result<(), crate::headless::HeadlessError> {
    let (w, h) = (1600, 620);
    let (data, camera) = scaling_plot(report, w, h);
    let mut renderer = crate::headless::HeadlessRenderer::new()?;
    let img = renderer.render(&data, &camera, &[], w, h)?;
    crate::headless::save_png(&img, path)
}

/// Builds the plot of `report` for a `width` x `height` frame: the draw data and the camera
/// that goes with it (world units = pixels).
pub fn scaling_plot(report: &SweepReport, width: u32, height: u32) -> (DrawData, Camera2D) {
    let vp = Vec2::new(width as f32, height as f32);
    let camera = Camera2D {
        center: vp * 0.5,
        scale: 1.0,
        viewport: vp,
    };
    // Screen px (y down) -> world (y up).
    let w = |p: Vec2| Vec2::new(p.x, vp.y - p.y);
    let k = (height as f32 / 620.0).max(0.5);
    let font = 14.0 * k;
    let mut dd = DrawData::new();
    dd.rect(Vec2::ZERO, vp, [1.0, 1.0, 1.0, 1.0], None);

    let legend_w = 300.0 * k;
    let left = 78.0 * k;
    let gap = 62.0 * k;
    let top = 88.0 * k;
    let bottom = vp.y - 78.0 * k;
    let panels = report.sweeps.len().max(1) as f32;
    let panel_w = (vp.x - left - legend_w - 24.0 * k - gap * (panels - 1.0)) / panels;

    dd.label(
        LabelPos::Screen(Vec2::new((left + vp.x - legend_w) * 0.5, 14.0 * k)),
        "Time per displacement against N, K and obstacle count, log-log (per probe median of repeats, mean over probes)",
        font * 1.3,
        INK,
        Anchor::CenterTop,
    );

    // A common time axis across the panels, so the pieces compare at a glance.
    let (t_lo, t_hi) = decades(
        report
            .sweeps
            .iter()
            .flat_map(|s| s.points.iter())
            .flat_map(|p| SERIES.iter().map(move |se| (se.value)(p))),
    );
    let grid = Stroke::solid(1.0, [0.0, 0.0, 0.0, 0.09]);
    let minor = Stroke::solid(1.0, [0.0, 0.0, 0.0, 0.04]);
    let frame = Stroke::solid(1.2, [0.25, 0.25, 0.25, 1.0]);

    for (i, s) in report.sweeps.iter().enumerate() {
        let x0 = left + i as f32 * (panel_w + gap);
        let x1 = x0 + panel_w;
        let (v_lo, v_hi) = decades(s.points.iter().map(|p| p.value as f64));
        let sx =
            |v: f64| x0 + ((v.log10() - v_lo as f64) / (v_hi - v_lo) as f64) as f32 * (x1 - x0);
        let sy = |t: f64| {
            bottom - ((t.log10() - t_lo as f64) / (t_hi - t_lo) as f64) as f32 * (bottom - top)
        };
        // Grid: decades and their 2..9 multiples.
        for e in v_lo..=v_hi {
            let x = sx(10f64.powi(e));
            dd.line(w(Vec2::new(x, top)), w(Vec2::new(x, bottom)), grid);
            dd.line(
                w(Vec2::new(x, bottom)),
                w(Vec2::new(x, bottom + 5.0 * k)),
                frame,
            );
            dd.label(
                LabelPos::Screen(Vec2::new(x, bottom + 7.0 * k)),
                decade_label(e, ""),
                font,
                INK,
                Anchor::CenterTop,
            );
            if e < v_hi {
                for m in 2..10 {
                    let x = sx(m as f64 * 10f64.powi(e));
                    dd.line(w(Vec2::new(x, top)), w(Vec2::new(x, bottom)), minor);
                }
            }
        }
        for e in t_lo..=t_hi {
            let y = sy(10f64.powi(e));
            dd.line(w(Vec2::new(x0, y)), w(Vec2::new(x1, y)), grid);
            dd.line(w(Vec2::new(x0 - 5.0 * k, y)), w(Vec2::new(x0, y)), frame);
            dd.label(
                LabelPos::Screen(Vec2::new(x0 - 7.0 * k, y)),
                decade_label(e, ""),
                font,
                INK,
                Anchor::RightCenter,
            );
            if e < t_hi {
                for m in 2..10 {
                    let y = sy(m as f64 * 10f64.powi(e));
                    dd.line(w(Vec2::new(x0, y)), w(Vec2::new(x1, y)), minor);
                }
            }
        }
        dd.closed_polyline(
            &[
                w(Vec2::new(x0, top)),
                w(Vec2::new(x1, top)),
                w(Vec2::new(x1, bottom)),
                w(Vec2::new(x0, bottom)),
            ],
            frame,
        );
        dd.label(
            LabelPos::Screen(Vec2::new((x0 + x1) * 0.5, bottom + 30.0 * k)),
            x_title(s, report),
            font,
            INK,
            Anchor::CenterTop,
        );
        dd.label(
            LabelPos::Screen(Vec2::new(x0, top - 8.0 * k)),
            "time per displacement [µs]",
            font,
            INK,
            Anchor::LeftBottom,
        );
        dd.label(
            LabelPos::Screen(Vec2::new(x0 + 8.0 * k, top + 8.0 * k)),
            format!(
                "log-log slope: plan {:.2}, eval {:.2}, safety {:.2}, scan {:.2}",
                s.slopes.plan, s.slopes.evaluation, s.slopes.safety, s.slopes.scan
            ),
            font * 0.85,
            INK,
            Anchor::LeftTop,
        );
        dd.label(
            LabelPos::Screen(Vec2::new(x0 + 8.0 * k, top + 8.0 * k + font * 1.2)),
            format!(
                "upper half: plan {:.2}, eval {:.2}, safety {:.2}, scan {:.2}",
                s.tail_slopes.plan,
                s.tail_slopes.evaluation,
                s.tail_slopes.safety,
                s.tail_slopes.scan
            ),
            font * 0.85,
            INK,
            Anchor::LeftTop,
        );
        dd.clip(Vec2::new(x0, top), Vec2::new(x1, bottom));
        for se in &SERIES {
            let pts: Vec<Vec2> = s
                .points
                .iter()
                .map(|p| (p.value as f64, (se.value)(p)))
                .filter(|(_, t)| *t > 0.0 && t.is_finite())
                .map(|(v, t)| w(Vec2::new(sx(v), sy(t))))
                .collect();
            let stroke = if se.dashed {
                Stroke::dashed(2.0 * k, se.color, 7.0 * k, 4.0 * k)
            } else {
                Stroke::solid(2.0 * k, se.color)
            };
            dd.polyline(&pts, stroke);
            for p in &pts {
                dd.marker(*p, se.marker, 8.0 * k, se.color, None);
            }
        }
        dd.no_clip();
    }

    let entries: Vec<LegendEntry> = SERIES
        .iter()
        .map(|se| LegendEntry {
            swatch: Swatch::Line(if se.dashed {
                Stroke::dashed(2.0 * k, se.color, 7.0 * k, 4.0 * k)
            } else {
                Stroke::solid(2.0 * k, se.color)
            }),
            label: se.label.to_owned(),
        })
        .collect();
    let lx = vp.x - legend_w - 6.0 * k;
    let size = add_legend(
        &mut dd,
        &camera,
        Vec2::new(lx, top),
        &entries,
        1,
        font * 0.9,
        legend_w - 12.0,
    );
    let c = &report.config;
    let notes = [
        format!(
            "{} probe positions, median of {} passes",
            c.positions, c.repeats
        ),
        format!("(+{} warm-up), sequential", c.warmup),
        format!("world {0} x {0}, discs r = 0.2..0.6", c.world_size),
        "r_d = 4, d_max = 10, robot r = 2.75".to_owned(),
    ];
    for (i, n) in notes.iter().enumerate() {
        dd.label(
            LabelPos::Screen(Vec2::new(
                lx + 4.0,
                top + size.y + 14.0 * k + i as f32 * font * 1.4,
            )),
            n.clone(),
            font * 0.85,
            INK,
            Anchor::LeftTop,
        );
    }
    (dd, camera)
}
