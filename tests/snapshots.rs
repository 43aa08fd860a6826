#![cfg(feature = "render")]
//! Snapshot tests of headless frames rendered on the CPU adapter (lavapipe): S1 at its first
//! and last displacement, S1 dynamic mid-run with the moving obstacle, and one evaluation-field
//! frame. References live in tests/snapshots/; `UPDATE_SNAPSHOTS=1 cargo test` rewrites them.
//! A mismatch writes NAME.new.png and NAME.diff.png beside the reference.

use dpna::headless::HeadlessRenderer;
use dpna::planner::PlannerKind;
use dpna::render::scene::{Frame, Layer, Layers, build_scene};
use glam::Vec2;
use std::path::PathBuf;

const W: u32 = 640;
const H: u32 = 360;

/// Channel difference above which a pixel counts as changed, and the share of changed pixels
/// allowed (covers rounding differences between Mesa builds, not a changed picture).
const PIXEL_TOLERANCE: u8 = 24;
const MAX_CHANGED: f64 = 0.001;

fn run(name: &str) -> dpna::sim::Run {
    let path = format!("{}/worlds/{name}.toml", env!("CARGO_MANIFEST_DIR"));
    dpna::sim::simulate(&dpna::world::load_world(path).unwrap(), PlannerKind::Dpna)
}

fn check(name: &str, img: &image::RgbaImage) {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/snapshots");
    let reference = dir.join(format!("{name}.png"));
    let update = std::env::var_os("UPDATE_SNAPSHOTS").is_some_and(|v| v != "0");
    let old = image::open(&reference).ok().map(|i| i.to_rgba8());
    let changed = old.as_ref().map(|o| {
        if o.dimensions() != img.dimensions() {
            return usize::MAX;
        }
        o.pixels()
            .zip(img.pixels())
            .filter(|(a, b)| {
                a.0.iter()
                    .zip(b.0.iter())
                    .any(|(x, y)| x.abs_diff(*y) > PIXEL_TOLERANCE)
            })
            .count()
    });
    let limit = (MAX_CHANGED * (W * H) as f64) as usize;
    match changed {
        Some(n) if n <= limit => {}
        _ if update => {
            img.save(&reference).unwrap();
            eprintln!("updated {}", reference.display());
        }
        None => {
            let new = dir.join(format!("{name}.new.png"));
            img.save(&new).unwrap();
            panic!(
                "no reference {}; wrote {} (run with UPDATE_SNAPSHOTS=1 to accept)",
                reference.display(),
                new.display()
            );
        }
        Some(n) => {
            let new = dir.join(format!("{name}.new.png"));
            img.save(&new).unwrap();
            let old = old.unwrap();
            if old.dimensions() == img.dimensions() {
                let diff = image::RgbaImage::from_fn(W, H, |x, y| {
                    let (a, b) = (old.get_pixel(x, y), img.get_pixel(x, y));
                    let d =
                        a.0.iter()
                            .zip(b.0.iter())
                            .map(|(p, q)| p.abs_diff(*q))
                            .max()
                            .unwrap();
                    if d > PIXEL_TOLERANCE {
                        image::Rgba([255, 0, 0, 255])
                    } else {
                        image::Rgba([a.0[0] / 3 + 170, a.0[1] / 3 + 170, a.0[2] / 3 + 170, 255])
                    }
                });
                diff.save(dir.join(format!("{name}.diff.png"))).unwrap();
            }
            panic!(
                "{name}: {n} pixels differ from {} (limit {limit}); see {name}.new.png and {name}.diff.png, or UPDATE_SNAPSHOTS=1",
                reference.display()
            );
        }
    }
}

fn render(
    h: &mut HeadlessRenderer,
    run: &dpna::sim::Run,
    frame: Frame,
    layers: Layers,
) -> image::RgbaImage {
    let scene = build_scene(run, frame, layers, Vec2::new(W as f32, H as f32), None);
    h.render_with(&scene.data, &scene.camera, &[], W, H, &mut |p| {
        scene.paint_overlay(p)
    })
    .unwrap()
}

#[test]
fn headless_frames_match_their_snapshots() {
    let mut h = HeadlessRenderer::new_cpu()
        .expect("a graphics adapter (apt-get install mesa-vulkan-drivers libvulkan1)");
    let s1 = run("s1");
    let last = s1.displacements.len() - 1;
    check(
        "s1_displacement_0",
        &render(
            &mut h,
            &s1,
            Frame::Displacement(0),
            Layers::displacement_default(),
        ),
    );
    check(
        "s1_displacement_last",
        &render(
            &mut h,
            &s1,
            Frame::Displacement(last),
            Layers::displacement_default(),
        ),
    );
    let field = Layers::displacement_default()
        .without(Layer::Candidates)
        .without(Layer::Robot);
    check(
        "s1_field_displacement_4",
        &render(&mut h, &s1, Frame::Displacement(4), field),
    );
    let dynamic = run("s1_dynamic");
    check(
        "s1_dynamic_mid_run",
        &render(
            &mut h,
            &dynamic,
            Frame::Time(dynamic.duration() * 0.5),
            Layers::motion_default(),
        ),
    );
}

#[test]
fn rendering_is_deterministic() {
    let mut h = HeadlessRenderer::new_cpu().expect("adapter");
    let s1 = run("s1");
    let a = render(&mut h, &s1, Frame::Displacement(3), Layers::all());
    let b = render(&mut h, &s1, Frame::Displacement(3), Layers::all());
    assert_eq!(a.as_raw(), b.as_raw());
    // And the frame is not blank: many colours, the DP's blue among them.
    let distinct: std::collections::HashSet<[u8; 4]> = a.pixels().map(|p| p.0).collect();
    assert!(distinct.len() > 100, "{} colours", distinct.len());
}
