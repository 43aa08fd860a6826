//! Renders one displacement of a DPNA run, in the spirit of
//! `shared/design/displacement-anatomy.png`, headless to `out/demo.png` (1280x720) and
//! `out/demo-640.png` (640x360). `--bench` also times render + readback.
//!
//! The planner data here is computed by a tiny stand-in (ray casting against the obstacles,
//! sunflower candidates, F via `render::field::evaluate`), not by the dpna core.

use std::f32::consts::{PI, TAU};

use dpna::headless::{HeadlessRenderer, save_png};
use dpna::render::field::{FieldInputs, FieldLayer, FieldParams, FieldRegion, evaluate};
use dpna::render::overlay::{Axes, LegendEntry, Swatch, add_axes, add_legend, paint_colorbar};
use dpna::render::{
    Anchor, Camera2D, DrawData, LabelPos, MarkerShape, Radius, Rgba, Stroke, colormap,
};
use glam::Vec2;

enum Obstacle {
    Poly(Vec<Vec2>),
    Circle(Vec2, f32),
}

fn rect(x0: f32, y0: f32, x1: f32, y1: f32) -> Obstacle {
    Obstacle::Poly(vec![
        Vec2::new(x0, y0),
        Vec2::new(x1, y0),
        Vec2::new(x1, y1),
        Vec2::new(x0, y1),
    ])
}

/// Distance along the ray `o + t d` (|d| = 1) to the first hit, if any.
fn ray_hit(o: Vec2, d: Vec2, ob: &Obstacle) -> Option<f32> {
    match ob {
        Obstacle::Circle(c, r) => {
            let m = o - *c;
            let b = m.dot(d);
            let disc = b * b - (m.length_squared() - r * r);
            if disc < 0.0 {
                return None;
            }
            let t = -b - disc.sqrt();
            (t > 0.0).then_some(t)
        }
        Obstacle::Poly(p) => {
            let mut best: Option<f32> = None;
            for i in 0..p.len() {
                let (a, b) = (p[i], p[(i + 1) % p.len()]);
                let e = b - a;
                let den = d.perp_dot(e);
                if den.abs() < 1e-9 {
                    continue;
                }
                let t = (a - o).perp_dot(e) / den;
                let u = (a - o).perp_dot(d) / den;
                if t > 0.0 && (0.0..=1.0).contains(&u) {
                    best = Some(best.map_or(t, |b: f32| b.min(t)));
                }
            }
            best
        }
    }
}

struct Scene {
    data: DrawData,
    camera: Camera2D,
    f_range: [f32; 2],
    /// Colour bar rectangle, screen px.
    bar: [Vec2; 2],
    font: f32,
}

const GREY_OBST: Rgba = [0.27, 0.27, 0.29, 1.0];
const DP_BLUE: Rgba = [0.12, 0.47, 0.71, 1.0];
const VP_PURPLE: Rgba = [0.58, 0.40, 0.74, 1.0];
const RD_ORANGE: Rgba = [1.0, 0.50, 0.05, 1.0];
const OBS_RED: Rgba = [0.84, 0.15, 0.16, 1.0];
const MAGENTA: Rgba = [0.93, 0.0, 0.93, 1.0];
const ROBOT_GREEN: Rgba = [0.17, 0.63, 0.17, 1.0];
const INK: Rgba = [0.1, 0.1, 0.1, 1.0];

fn build(width: u32, height: u32, with_field: bool, with_candidates: bool) -> Scene {
    let k = height as f32 / 720.0; // UI scale
    let font = (13.0 * k).max(9.0);
    let vp = Vec2::new(width as f32, height as f32);
    let world_min = Vec2::new(0.0, 7.0);
    let world_max = Vec2::new(32.0, 29.0);
    let plot_min = Vec2::new(62.0, 44.0) * k;
    // Right column: colour bar and legend, sized from the font.
    let legend_col = font * 0.92 * 18.5;
    let plot_max = Vec2::new(vp.x - legend_col - 50.0 * k, vp.y - 52.0 * k);
    let camera = Camera2D::fit_into(world_min, world_max, vp, plot_min, plot_max);

    // --- the "planner" stand-in -------------------------------------------------------------
    let obstacles = vec![
        rect(12.0, 0.0, 15.0, 16.0),
        Obstacle::Circle(Vec2::new(22.0, 18.0), 3.0),
        rect(28.0, 12.0, 32.0, 14.0),
        Obstacle::Poly(vec![
            Vec2::new(17.0, 6.0),
            Vec2::new(24.5, 6.0),
            Vec2::new(24.0, 9.6),
            Vec2::new(21.0, 7.6),
            Vec2::new(17.5, 7.4),
        ]),
    ];
    let robot = Vec2::new(11.3, 18.1);
    let heading = 80.0_f32.to_radians();
    let goal = Vec2::new(30.0, 25.0);
    let (d_max, epsilon, r_d, t_pen, robot_r) = (10.0_f32, 0.1_f32, 4.0_f32, 1000.0_f32, 1.3_f32);
    let r_pv = d_max * (1.0 - epsilon);
    let n_rays = 8 * 45;
    let gamma = TAU / n_rays as f32;
    let ranges: Vec<f32> = (0..n_rays)
        .map(|i| {
            let a = heading + i as f32 * gamma;
            let d = Vec2::from_angle(a);
            obstacles
                .iter()
                .filter_map(|o| ray_hit(robot, d, o))
                .fold(d_max, f32::min)
        })
        .collect();
    let dp: Vec<Vec2> = ranges
        .iter()
        .enumerate()
        .map(|(i, s)| robot + Vec2::from_angle(heading + i as f32 * gamma) * *s)
        .collect();
    let vp_poly: Vec<Vec2> = ranges
        .iter()
        .enumerate()
        .map(|(i, s)| robot + Vec2::from_angle(heading + i as f32 * gamma) * s.min(r_pv))
        .collect();
    let u_o: Vec<Vec2> = dp
        .iter()
        .zip(&ranges)
        .filter(|(_, s)| **s <= r_pv)
        .map(|(p, _)| *p)
        .collect();
    // Safety table: how far the robot's disc can travel in each direction before it touches
    // an obstacle point.
    let bins = 720;
    let free_len: Vec<f32> = (0..bins)
        .map(|b| {
            let dir = Vec2::from_angle(b as f32 * TAU / bins as f32);
            u_o.iter()
                .filter_map(|q| {
                    let rel = *q - robot;
                    let t = rel.dot(dir);
                    let h = rel.perp_dot(dir).abs();
                    (h < robot_r && t > -robot_r)
                        .then(|| (t - (robot_r * robot_r - h * h).sqrt()).max(0.0))
                })
                .fold(d_max, f32::min)
        })
        .collect();
    let earlier = vec![
        Vec2::new(5.5, 4.0),
        Vec2::new(8.0, 6.5),
        Vec2::new(10.5, 10.5),
        Vec2::new(10.8, 14.4),
    ];
    let params = FieldParams {
        robot,
        goal,
        r_d,
        revisit_penalty: t_pen,
        alpha: if u_o.is_empty() { 0.0 } else { 1.0 },
        theta0: heading,
        f_range: [0.0, 1.0],
        iso_spacing: 0.5,
        opacity: 0.8,
    };
    let inputs = FieldInputs {
        obstacles: u_o.clone(),
        earlier: earlier.clone(),
        ranges: ranges.clone(),
        free_len,
    };
    // Sunflower candidates in the r_d disk.
    let n_cand = 400;
    let golden = PI * (3.0 - 5.0_f32.sqrt());
    let cands: Vec<(Vec2, f32, bool, bool)> = (0..n_cand)
        .map(|i| {
            let r = r_d * ((i as f32 + 0.5) / n_cand as f32).sqrt();
            let p = robot + Vec2::from_angle(i as f32 * golden) * r;
            let v = evaluate(&params, &inputs, p);
            (p, v.f(), v.blocked, v.revisited)
        })
        .collect();
    let fresh: Vec<f32> = cands.iter().filter(|c| !c.2 && !c.3).map(|c| c.1).collect();
    let f_min = fresh.iter().copied().fold(f32::INFINITY, f32::min);
    let f_max = fresh.iter().copied().fold(f32::NEG_INFINITY, f32::max);
    let f_range = [f_min.floor(), f_max.ceil()];
    let chosen = cands
        .iter()
        .filter(|c| c.1.is_finite())
        .min_by(|a, b| a.1.total_cmp(&b.1))
        .map(|c| c.0);
    let t_of = |f: f32| (f - f_range[0]) / (f_range[1] - f_range[0]);

    // --- drawing ------------------------------------------------------------------------------
    let mut dd = DrawData::new();
    add_axes(
        &mut dd,
        &camera,
        &Axes {
            min: world_min,
            max: world_max,
            step: 5.0,
            x_title: "x [cm]",
            y_title: "y [cm]",
            font_px: font,
        },
    );
    let frame_tl = camera.world_to_screen(Vec2::new(world_min.x, world_max.y));
    let frame_br = camera.world_to_screen(Vec2::new(world_max.x, world_min.y));
    dd.clip(frame_tl, frame_br);
    for o in &obstacles {
        match o {
            Obstacle::Poly(p) => {
                let clipped: Vec<Vec2> = p.iter().map(|v| v.clamp(world_min, world_max)).collect();
                dd.polygon(&clipped, GREY_OBST, None);
            }
            Obstacle::Circle(c, r) => {
                dd.disc(*c, Radius::World(*r), GREY_OBST, None);
            }
        }
    }
    // Earlier positions: thin dashed r_d circles (their revisit zones).
    for q in &earlier {
        dd.ring(
            *q,
            Radius::World(r_d),
            Stroke::dashed(1.0 * k, [0.45, 0.45, 0.45, 0.8], 5.0 * k, 4.0 * k),
        );
    }
    if with_field {
        dd.field(FieldLayer {
            params: FieldParams { f_range, ..params },
            inputs: inputs.clone(),
            region: FieldRegion::Disk,
        });
    }
    // Delimiting polygon (dashed) and virtual polygon r_pv (dotted).
    dd.closed_polyline(&dp, Stroke::dashed(1.4 * k, DP_BLUE, 6.0 * k, 4.0 * k));
    dd.closed_polyline(&vp_poly, Stroke::dashed(1.6 * k, VP_PURPLE, 0.1, 3.5 * k));
    dd.ring(robot, Radius::World(r_d), Stroke::solid(2.0 * k, RD_ORANGE));
    if with_candidates {
        for (p, f, blocked, revisited) in &cands {
            if *blocked {
                dd.marker(
                    *p,
                    MarkerShape::Cross,
                    5.0 * k,
                    [0.45, 0.45, 0.45, 0.9],
                    None,
                );
            } else if *revisited {
                dd.marker(
                    *p,
                    MarkerShape::Circle,
                    5.0 * k,
                    [0.72, 0.72, 0.72, 1.0],
                    None,
                );
            } else {
                dd.marker(
                    *p,
                    MarkerShape::Circle,
                    6.5 * k,
                    colormap(t_of(*f)),
                    Some((0.8 * k, [1.0, 1.0, 1.0, 0.9])),
                );
            }
        }
    }
    for q in &u_o {
        dd.marker(*q, MarkerShape::Asterisk, 7.0 * k, OBS_RED, None);
    }
    // Path so far, with waypoints.
    let mut path = earlier.clone();
    path.push(robot);
    dd.polyline(&path, Stroke::solid(1.8 * k, INK));
    for q in &earlier {
        dd.disc(*q, Radius::Px(3.2 * k), INK, None);
    }
    // Robot: body, two wheels, heading line.
    dd.disc(
        robot,
        Radius::World(robot_r),
        [0.17, 0.63, 0.17, 0.55],
        Some(Stroke::solid(1.5 * k, ROBOT_GREEN)),
    );
    let fwd = Vec2::from_angle(heading);
    let side = fwd.perp();
    for s in [-1.0_f32, 1.0] {
        let c = robot + side * s * robot_r * 0.82;
        let (hl, hw) = (robot_r * 0.42, robot_r * 0.12);
        let pts = [
            c - fwd * hl - side * hw,
            c + fwd * hl - side * hw,
            c + fwd * hl + side * hw,
            c - fwd * hl + side * hw,
        ];
        dd.polygon(&pts, [0.1, 0.25, 0.1, 1.0], None);
    }
    dd.line(
        robot,
        robot + fwd * robot_r * 1.35,
        Stroke::solid(2.2 * k, [0.05, 0.3, 0.05, 1.0]),
    );
    dd.disc(robot, Radius::Px(2.5 * k), INK, None);
    if let Some(c) = chosen {
        dd.line(robot, c, Stroke::dashed(1.2 * k, MAGENTA, 3.0 * k, 3.0 * k));
        dd.marker(
            c,
            MarkerShape::Star,
            20.0 * k,
            MAGENTA,
            Some((1.2 * k, INK)),
        );
    }
    dd.marker(goal, MarkerShape::Plus, 16.0 * k, OBS_RED, None);
    dd.label(
        LabelPos::World(goal + Vec2::new(0.0, -0.8)),
        "goal",
        font,
        OBS_RED,
        Anchor::CenterTop,
    );

    dd.no_clip();
    // Title.
    dd.label(
        LabelPos::Screen(Vec2::new((plot_min.x + plot_max.x) * 0.5, 12.0 * k)),
        "displacement m = 4: scan, DP, u^O, candidates and evaluation field F",
        font * 1.25,
        INK,
        Anchor::CenterTop,
    );

    // Legend on the right.
    let bar_x = plot_max.x + 18.0 * k;
    let bar = [
        Vec2::new(bar_x, plot_min.y),
        Vec2::new(bar_x + 14.0 * k, plot_min.y + 250.0 * k),
    ];
    let legend = [
        (
            Swatch::Line(Stroke::dashed(1.4 * k, DP_BLUE, 6.0 * k, 4.0 * k)),
            "delimiting polygon DP (K rays)",
        ),
        (
            Swatch::Line(Stroke::dashed(1.6 * k, VP_PURPLE, 0.1, 3.5 * k)),
            "virtual polygon r_pv",
        ),
        (
            Swatch::Marker(MarkerShape::Asterisk, 8.0 * k, OBS_RED, None),
            "obstacle points u^O (L)",
        ),
        (
            Swatch::Ring(Stroke::solid(2.0 * k, RD_ORANGE)),
            "search disk r_d",
        ),
        (
            Swatch::Marker(
                MarkerShape::Circle,
                6.5 * k,
                colormap(0.4),
                Some((0.8 * k, [1.0; 4])),
            ),
            "candidate, coloured by F",
        ),
        (
            Swatch::Marker(MarkerShape::Cross, 6.0 * k, [0.45, 0.45, 0.45, 0.9], None),
            "B = inf: candidate x, field hatched",
        ),
        (
            Swatch::Marker(MarkerShape::Circle, 5.0 * k, [0.72, 0.72, 0.72, 1.0], None),
            "candidate revisited (C = T)",
        ),
        (
            Swatch::Fill([0.8, 0.8, 0.8, 1.0], None),
            "field: revisited region",
        ),
        (
            Swatch::Marker(MarkerShape::Star, 16.0 * k, MAGENTA, Some((1.0 * k, INK))),
            "local objective u_lo(m)",
        ),
        (
            Swatch::Line(Stroke::solid(1.8 * k, INK)),
            "u_R(0..m): earlier positions",
        ),
        (
            Swatch::Ring(Stroke::dashed(
                1.0 * k,
                [0.45, 0.45, 0.45, 0.8],
                3.0 * k,
                2.0 * k,
            )),
            "r_d around earlier u_R",
        ),
        (
            Swatch::Fill(
                [0.17, 0.63, 0.17, 0.55],
                Some(Stroke::solid(1.5 * k, ROBOT_GREEN)),
            ),
            "robot, heading",
        ),
        (
            Swatch::Marker(MarkerShape::Plus, 13.0 * k, OBS_RED, None),
            "goal u_of",
        ),
    ];
    let entries: Vec<LegendEntry> = legend
        .into_iter()
        .map(|(swatch, label)| LegendEntry {
            swatch,
            label: label.to_owned(),
        })
        .collect();
    add_legend(
        &mut dd,
        &camera,
        Vec2::new(bar_x - 4.0 * k, bar[1].y + 24.0 * k),
        &entries,
        1,
        font * 0.92,
        legend_col,
    );
    Scene {
        data: dd,
        camera,
        f_range,
        bar,
        font,
    }
}

fn render(h: &mut HeadlessRenderer, s: &Scene, w: u32, hgt: u32) -> image::RgbaImage {
    let (bar, range, font) = (s.bar, s.f_range, s.font);
    h.render_with(&s.data, &s.camera, &[], w, hgt, &mut |painter| {
        paint_colorbar(
            painter,
            egui::Rect::from_min_max(
                egui::pos2(bar[0].x, bar[0].y),
                egui::pos2(bar[1].x, bar[1].y),
            ),
            range,
            6,
            "F = d_of + a/d_O + a*C + B",
            font * 0.92,
        );
    })
    .expect("render")
}

fn median_ms(h: &mut HeadlessRenderer, s: &Scene, w: u32, hgt: u32) -> f64 {
    for _ in 0..3 {
        render(h, s, w, hgt);
    }
    let mut t: Vec<f64> = (0..20)
        .map(|_| {
            let t0 = std::time::Instant::now();
            let img = render(h, s, w, hgt);
            std::hint::black_box(img);
            t0.elapsed().as_secs_f64() * 1e3
        })
        .collect();
    t.sort_by(f64::total_cmp);
    (t[9] + t[10]) * 0.5
}

fn main() {
    let bench = std::env::args().any(|a| a == "--bench");
    let out = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("out");
    std::fs::create_dir_all(&out).expect("out dir");
    let t0 = std::time::Instant::now();
    let mut h = match HeadlessRenderer::new() {
        Ok(h) => h,
        Err(e) => {
            eprintln!("error: {e}");
            std::process::exit(1);
        }
    };
    let info = h.adapter_info();
    println!(
        "adapter: {} ({:?}, {:?}); setup {:.1} ms",
        info.name,
        info.backend,
        info.device_type,
        t0.elapsed().as_secs_f64() * 1e3
    );
    for (w, hgt, name, field, cands) in [
        (1280, 720, "demo.png", true, true),
        (640, 360, "demo-640.png", true, true),
        (1280, 720, "demo-field-only.png", true, false),
        (1280, 720, "demo-no-field.png", false, true),
    ] {
        let s = build(w, hgt, field, cands);
        let img = render(&mut h, &s, w, hgt);
        save_png(&img, &out.join(name)).expect("png");
        println!("wrote {}", out.join(name).display());
    }
    if bench {
        let on = build(1280, 720, true, true);
        let off = build(1280, 720, false, true);
        let t_on = median_ms(&mut h, &on, 1280, 720);
        let t_off = median_ms(&mut h, &off, 1280, 720);
        let empty = Scene {
            data: DrawData::new(),
            camera: off.camera,
            f_range: off.f_range,
            bar: off.bar,
            font: off.font,
        };
        let t_empty = median_ms(&mut h, &empty, 1280, 720);
        println!("1280x720 empty scene (clear, colour bar, readback): {t_empty:.2} ms");
        let img = render(&mut h, &on, 1280, 720);
        let t1 = std::time::Instant::now();
        let png = dpna::headless::encode_png(&img).expect("png");
        let t_png = t1.elapsed().as_secs_f64() * 1e3;
        println!(
            "1280x720 render+readback, median of 20: field on {t_on:.2} ms ({:.0} fps), field off {t_off:.2} ms ({:.0} fps); PNG encode {t_png:.1} ms ({} bytes)",
            1e3 / t_on,
            1e3 / t_off,
            png.len()
        );
    }
}
