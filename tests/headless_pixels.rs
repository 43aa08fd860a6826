#![cfg(feature = "render")]
//! Renders a tiny frame headless (CPU adapter is fine) and checks a few pixel colours.

use dpna::headless::{HeadlessRenderer, encode_png};
use dpna::render::field::{FieldInputs, FieldLayer, FieldParams, FieldRegion};
use dpna::render::{Camera2D, DrawData, MarkerShape, Radius, Stroke};
use glam::Vec2;

fn scene() -> (DrawData, Camera2D) {
    let cam = Camera2D::fit(
        Vec2::ZERO,
        Vec2::new(16.0, 12.0),
        Vec2::new(160.0, 120.0),
        0.0,
    );
    let mut dd = DrawData::new();
    // Red opaque rectangle on the left.
    dd.rect(
        Vec2::new(1.0, 1.0),
        Vec2::new(5.0, 11.0),
        [1.0, 0.0, 0.0, 1.0],
        None,
    );
    // Half-transparent blue disc over white.
    dd.disc(
        Vec2::new(12.0, 9.0),
        Radius::World(2.0),
        [0.0, 0.0, 1.0, 0.5],
        None,
    );
    // Black thick line along y = 2 from x = 8 to 15.
    dd.line(
        Vec2::new(8.0, 2.0),
        Vec2::new(15.0, 2.0),
        Stroke::solid(6.0, [0.0, 0.0, 0.0, 1.0]),
    );
    // Field in a rectangle, alpha = 0 and no obstacles: F = distance to goal.
    dd.field(FieldLayer {
        params: FieldParams {
            robot: Vec2::new(11.0, 5.5),
            goal: Vec2::new(11.0, 5.5),
            r_d: 1.0,
            revisit_radius: 1.0,
            revisit_penalty: 100.0,
            alpha: 0.0,
            theta0: 0.0,
            f_range: [0.0, 10.0],
            iso_spacing: 0.0,
            opacity: 1.0,
            reading: dpna::world::Reading::Sum,
            repulsion_scale: 1.0,
        },
        inputs: FieldInputs {
            obstacles: vec![],
            earlier: vec![],
            ranges: vec![5.0; 16],
            free_len: vec![5.0; 16],
        },
        region: FieldRegion::Disk,
    });
    dd.marker(
        Vec2::new(3.0, 6.0),
        MarkerShape::Square,
        10.0,
        [0.0, 1.0, 0.0, 1.0],
        None,
    );
    (dd, cam)
}

#[test]
fn tiny_frame_pixels_and_determinism() {
    let mut h = match HeadlessRenderer::new_cpu() {
        Ok(h) => h,
        Err(e) => panic!("headless renderer needs an adapter (lavapipe is fine): {e}"),
    };
    let (dd, cam) = scene();
    let img = h.render(&dd, &cam, &[], 160, 120).unwrap();
    let px = |x: f32, y: f32| {
        let s = cam.world_to_screen(Vec2::new(x, y));
        *img.get_pixel(s.x as u32, s.y as u32)
    };
    // Background white.
    assert_eq!(px(7.0, 11.0).0, [255, 255, 255, 255]);
    // Opaque red rectangle.
    assert_eq!(px(2.0, 3.0).0, [255, 0, 0, 255]);
    // Green square marker on top of the red rectangle.
    assert_eq!(px(3.0, 6.0).0, [0, 255, 0, 255]);
    // 50 % blue over white in gamma space: (127/128, 127/128, 255).
    let b = px(12.0, 9.0).0;
    assert!((126..=129).contains(&b[0]) && b[2] == 255, "{b:?}");
    // Black line.
    assert_eq!(px(11.5, 2.0).0, [0, 0, 0, 255]);
    // Field centre: F ~ 0 -> viridis(0) = (68, 1, 84).
    let f = px(11.0, 5.5).0;
    assert!(
        f[0].abs_diff(68) <= 3 && f[1] <= 6 && f[2].abs_diff(84) <= 3,
        "{f:?}"
    );
    // Outside the field disk: white.
    assert_eq!(px(11.0, 7.0).0, [255, 255, 255, 255]);

    // Same input, same bytes.
    let again = h.render(&dd, &cam, &[], 160, 120).unwrap();
    assert_eq!(encode_png(&img).unwrap(), encode_png(&again).unwrap());
}

#[test]
fn gif_writer_makes_a_looping_animation() {
    use dpna::headless::write_gif;
    let a = image::RgbaImage::from_pixel(8, 6, image::Rgba([255, 0, 0, 255]));
    let b = image::RgbaImage::from_pixel(8, 6, image::Rgba([0, 0, 255, 255]));
    let mut bytes = Vec::new();
    write_gif(&mut bytes, &[a, b], 10).unwrap();
    assert_eq!(&bytes[..6], b"GIF89a");
    // NETSCAPE2.0 application extension = looping.
    assert!(bytes.windows(11).any(|w| w == b"NETSCAPE2.0"));
    use image::AnimationDecoder;
    let dec = image::codecs::gif::GifDecoder::new(std::io::Cursor::new(bytes)).unwrap();
    let frames = dec.into_frames().collect_frames().unwrap();
    assert_eq!(frames.len(), 2);
    assert_eq!(frames[0].delay().numer_denom_ms(), (100, 1));
}

/// The GPU field (shaders/field.wgsl) agrees with its CPU mirror (`field::evaluate`).
#[test]
fn field_shader_matches_cpu_mirror() {
    use dpna::render::colormap;
    use dpna::render::field::evaluate;
    let mut h = HeadlessRenderer::new_cpu().expect("adapter");
    let (w, hgt) = (96u32, 96u32);
    let cam = Camera2D::fit(
        Vec2::splat(-5.0),
        Vec2::splat(5.0),
        Vec2::new(96.0, 96.0),
        0.0,
    );
    // A lopsided DP (some short rays), a safety table with a blocked sector, one obstacle
    // point, one earlier position.
    let k = 36;
    let ranges: Vec<f32> = (0..k)
        .map(|i| if (5..9).contains(&i) { 2.0 } else { 4.5 })
        .collect();
    let free_len: Vec<f32> = (0..72)
        .map(|b| if (40..48).contains(&b) { 1.0 } else { 9.0 })
        .collect();
    let params = FieldParams {
        robot: Vec2::ZERO,
        goal: Vec2::new(8.0, 3.0),
        r_d: 3.0,
        revisit_radius: 3.0,
        revisit_penalty: 50.0,
        alpha: 1.0,
        theta0: 0.3,
        f_range: [4.0, 14.0],
        iso_spacing: 0.0,
        opacity: 1.0,
        reading: dpna::world::Reading::Sum,
        repulsion_scale: 1.0,
    };
    let inputs = FieldInputs {
        obstacles: vec![Vec2::new(1.0, 2.5), Vec2::new(-3.0, -3.0)],
        earlier: vec![Vec2::new(-4.5, 1.0)],
        ranges,
        free_len,
    };
    let mut dd = DrawData::new();
    dd.field(FieldLayer {
        params,
        inputs: inputs.clone(),
        region: FieldRegion::Rect {
            min: Vec2::splat(-5.0),
            max: Vec2::splat(5.0),
        },
    });
    let img = h.render(&dd, &cam, &[], w, hgt).unwrap();
    // What the field is blended over.
    let background = h.render(&DrawData::new(), &cam, &[], w, hgt).unwrap();
    let mut hatched = 0;
    let class = |p: Vec2| {
        let v = evaluate(&params, &inputs, p);
        (v.blocked, v.revisited)
    };
    let (mut checked, mut colored, mut grey, mut blocked) = (0, 0, 0, 0);
    for y in (2..hgt - 2).step_by(3) {
        for x in (2..w - 2).step_by(3) {
            let s = Vec2::new(x as f32 + 0.5, y as f32 + 0.5);
            let p = cam.screen_to_world(s);
            let c = class(p);
            // Skip pixels next to a region boundary.
            let step = 1.5 / cam.scale;
            if [Vec2::X, -Vec2::X, Vec2::Y, -Vec2::Y]
                .iter()
                .any(|d| class(p + *d * step) != c)
            {
                continue;
            }
            let got = img.get_pixel(x, y).0;
            let v = evaluate(&params, &inputs, p);
            checked += 1;
            match c {
                (true, _) => {
                    // B = inf: a faint grey hatch (grey 0.35 at up to 22 %) over the
                    // background, nothing else: grey levels, never lighter than the
                    // background, and on the hatch's lines darker.
                    blocked += 1;
                    let bg = background.get_pixel(x, y).0;
                    assert!(
                        got[0] == got[1] && got[1] == got[2] && got[0] <= bg[0],
                        "blocked {p:?}: {got:?} over {bg:?}"
                    );
                    let darkest = (0.35 * 0.22 + bg[0] as f32 / 255.0 * 0.78) * 255.0;
                    assert!(got[0] as f32 >= darkest - 2.0, "blocked {p:?}: {got:?}");
                    hatched += (got[0] as u32 + 2 < bg[0] as u32) as usize;
                }
                (false, true) => {
                    // C = T: the map's colour at F without the penalty (one earlier position:
                    // T - 1 less), greyed to its luma, lightened towards 0.92 by 45 %, drawn
                    // at 80 % over the background.
                    grey += 1;
                    let t = (v.f_finite - (50.0 - 1.0) - 4.0) / 10.0;
                    let rgb = colormap(t);
                    let luma = 0.299 * rgb[0] + 0.587 * rgb[1] + 0.114 * rgb[2];
                    let bg = background.get_pixel(x, y).0;
                    for i in 0..3 {
                        let grey = luma + (0.92 - luma) * 0.45;
                        let e = (grey * 0.8 + bg[i] as f32 / 255.0 * 0.2) * 255.0;
                        assert!(
                            (got[i] as f32 - e).abs() <= 4.0,
                            "revisited {p:?}: got {got:?}, expected {e} (t = {t})"
                        );
                    }
                }
                (false, false) => {
                    colored += 1;
                    let t = (v.f_finite - 4.0) / 10.0;
                    let e = colormap(t).map(|c| (c * 255.0).round() as i32);
                    for i in 0..3 {
                        assert!(
                            (got[i] as i32 - e[i]).abs() <= 4,
                            "F at {p:?}: got {got:?}, expected {e:?} (t = {t})"
                        );
                    }
                }
            }
        }
    }
    assert!(
        checked > 500 && colored > 100 && grey > 20 && blocked > 50,
        "{checked} {colored} {grey} {blocked}"
    );
    assert!(
        hatched * 6 > blocked,
        "{hatched} of {blocked} blocked pixels on the hatch"
    );
}

/// Frames submitted ahead (two in flight, as `dpna render` does) read back the same pixels as
/// one-at-a-time rendering, in any interleaving; a third submission retires the oldest.
#[test]
fn frames_in_flight_read_back_what_was_drawn() {
    let mut h = HeadlessRenderer::new_cpu().expect("an adapter (lavapipe is fine)");
    let (dd, cam) = scene();
    let empty = DrawData::new();
    let full = h.render(&dd, &cam, &[], 160, 120).unwrap();
    let blank = h.render(&empty, &cam, &[], 160, 120).unwrap();
    assert_ne!(full, blank);

    let a = h
        .submit_with(&dd, &cam, &[], 160, 120, &mut |_| {})
        .unwrap();
    let b = h
        .submit_with(&empty, &cam, &[], 160, 120, &mut |_| {})
        .unwrap();
    assert_eq!(h.read(a).unwrap(), full);
    let c = h
        .submit_with(&dd, &cam, &[], 160, 120, &mut |_| {})
        .unwrap();
    assert_eq!(h.read(b).unwrap(), blank);
    assert_eq!(h.read_into(c, vec![7; 10]).unwrap(), full);

    // Three submissions, none read: the first is waited for and dropped, not corrupted.
    let d = h
        .submit_with(&dd, &cam, &[], 160, 120, &mut |_| {})
        .unwrap();
    let e = h
        .submit_with(&empty, &cam, &[], 160, 120, &mut |_| {})
        .unwrap();
    let f = h
        .submit_with(&dd, &cam, &[], 160, 120, &mut |_| {})
        .unwrap();
    assert!(h.read(d).is_err(), "a retired frame reads as an error");
    assert_eq!(h.read(e).unwrap(), blank);
    assert_eq!(h.read(f).unwrap(), full);
    // A size change with a frame pending is fine too.
    let g = h
        .submit_with(&dd, &cam, &[], 160, 120, &mut |_| {})
        .unwrap();
    let small = h.render(&dd, &cam, &[], 80, 60).unwrap();
    assert_eq!(small.dimensions(), (80, 60));
    assert_eq!(h.read(g).unwrap(), full);
}

/// `try_read` never waits: it hands the frame back until the device has it, then gives the
/// same pixels as a blocking read.
#[test]
fn try_read_gives_the_frame_once_it_is_there() {
    let mut h = HeadlessRenderer::new_cpu().expect("an adapter (lavapipe is fine)");
    let (dd, cam) = scene();
    let full = h.render(&dd, &cam, &[], 160, 120).unwrap();
    let mut frame = h
        .submit_with(&dd, &cam, &[], 160, 120, &mut |_| {})
        .unwrap();
    for _ in 0..10_000 {
        match h.try_read(frame).unwrap() {
            dpna::headless::FrameRead::Ready(img) => {
                assert_eq!(img, full);
                return;
            }
            dpna::headless::FrameRead::Pending(f) => frame = f,
        }
        std::thread::sleep(std::time::Duration::from_millis(1));
    }
    panic!("the frame never came back");
}

/// The browser's export, stepped a frame at a time with no threads, writes the same GIF, byte
/// for byte, as `dpna render --gif` with the same frames and size, and the same PNG as a
/// blocking render of the view.
#[test]
fn stepped_export_makes_the_files_dpna_render_makes() {
    use dpna::export::{ExportOptions, ExportStep, SteppedExport, export};
    use dpna::render::scene::{Frame, FrameMode, Layers, build_scene};
    let path = format!("{}/worlds/s1.toml", env!("CARGO_MANIFEST_DIR"));
    let run = dpna::sim::simulate(
        &dpna::world::load_world(path).unwrap(),
        dpna::planner::PlannerKind::Dpna,
    );
    let mut h = HeadlessRenderer::new_cpu().expect("an adapter (lavapipe is fine)");
    let drive = |task: &mut SteppedExport, h: &mut HeadlessRenderer| {
        let mut last_done = 0;
        for _ in 0..100_000 {
            match task.step(h).unwrap() {
                ExportStep::Done(bytes) => return bytes,
                ExportStep::Working { done, total } => {
                    assert!(done >= last_done && done <= total, "{done} of {total}");
                    last_done = done;
                    // A page frame passes between steps: lavapipe renders meanwhile (without
                    // the pause, a loaded machine ran out of steps before a frame came back).
                    std::thread::sleep(std::time::Duration::from_millis(1));
                }
            }
        }
        panic!("the export never finished");
    };

    let dir = std::env::temp_dir().join(format!("dpna-stepped-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let gif = dir.join("run.gif");
    let (w, hgt) = (160, 90);
    let opts = ExportOptions {
        width: w,
        height: hgt,
        mode: FrameMode::Displacements,
        fps: 4.0,
        layers: None,
        out_dir: None,
        gif: Some(gif.clone()),
        cancel: None,
    };
    export(&mut h, &run, &opts, &mut |_, _| {}).unwrap();
    let threaded = std::fs::read(&gif).unwrap();
    std::fs::remove_dir_all(&dir).unwrap();
    let mut task =
        SteppedExport::gif(run.clone(), FrameMode::Displacements, 4.0, None, w, hgt).unwrap();
    assert_eq!(task.total(), run.displacements.len());
    let stepped = drive(&mut task, &mut h);
    assert!(stepped.starts_with(b"GIF89a"));
    assert_eq!(stepped, threaded, "same frames, same encoder, same bytes");

    let size = Vec2::new(w as f32, hgt as f32);
    let layers = Layers::displacement_default();
    let scene = || build_scene(&run, Frame::Displacement(1), layers, size, None);
    let s = scene();
    let blocking = h
        .render_with(&s.data, &s.camera, &[], w, hgt, &mut |p| {
            s.paint_overlay(p, dpna::render::overlay::PxToPoints::IDENTITY)
        })
        .unwrap();
    let mut task = SteppedExport::view(scene(), w, hgt);
    let png = drive(&mut task, &mut h);
    assert_eq!(png, encode_png(&blocking).unwrap());
}
