#![cfg(feature = "render")]
//! Snapshot tests of headless frames rendered on the CPU adapter (lavapipe): S1 at its first
//! and last displacement, S1 dynamic mid-run with the moving obstacle, one evaluation-field
//! frame, and one figure of each kind `dpna figure` makes (a scene, a moving-obstacle frame,
//! the x-y tracking plot, a time plot). References live in tests/snapshots/;
//! `UPDATE_SNAPSHOTS=1 cargo test` rewrites them. The check is `dpna::snapshot`'s (the one
//! `dpna snapshot` runs): a mismatch writes NAME-actual.png and NAME-diff.png beside the
//! reference.

use dpna::headless::HeadlessRenderer;
use dpna::planner::PlannerKind;
use dpna::render::scene::{Frame, Layer, Layers, build_scene};
use dpna::snapshot::{Tolerance, Verdict, check_against, describe};
use glam::Vec2;
use std::path::PathBuf;

const W: u32 = 640;
const H: u32 = 360;

/// What counts as the same picture here, stricter than `dpna snapshot`'s default since the
/// references were made on the same stack. Measured on this project's machines (lavapipe,
/// Mesa 22.3, two runs and two renderers): frames are identical bit for bit; against
/// references rendered on an earlier build of the same stack, at most 2/255 in any channel on
/// about 350 pixels (anti-aliased edges). So a channel may differ by up to 3 anywhere, and at
/// most 20 pixels may differ by more: the objective's star (about 150 pixels), a marker or one
/// digit of the header (about 40) is more than that.
const TOLERANCE: Tolerance = Tolerance {
    noise: 3,
    max_changed: 20,
};

fn run(name: &str) -> dpna::sim::Run {
    let path = format!("{}/worlds/{name}.toml", env!("CARGO_MANIFEST_DIR"));
    dpna::sim::simulate(&dpna::world::load_world(path).unwrap(), PlannerKind::Dpna)
}

fn check(name: &str, img: &image::RgbaImage) {
    let reference = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("tests/snapshots")
        .join(format!("{name}.png"));
    let update = std::env::var_os("UPDATE_SNAPSHOTS").is_some_and(|v| v != "0");
    let verdict = check_against(img, &reference, update, &TOLERANCE).unwrap();
    let line = describe(&verdict, &reference, img.dimensions(), &TOLERANCE);
    if verdict == Verdict::Updated {
        eprintln!("{line}");
    }
    assert!(!verdict.failed(), "{line} (UPDATE_SNAPSHOTS=1 accepts it)");
}

fn render(
    h: &mut HeadlessRenderer,
    run: &dpna::sim::Run,
    frame: Frame,
    layers: Layers,
) -> image::RgbaImage {
    let scene = build_scene(run, frame, layers, Vec2::new(W as f32, H as f32), None);
    h.render_scene(&scene, W, H).unwrap()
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

/// One figure of each kind `dpna figure` makes, at 480x270: the path scene and a moving-obstacle
/// frame (the renderer), the reference against the tracked path and the tracking errors
/// (plotters, with the initial error of Fig. 15).
#[test]
#[cfg(feature = "figure")]
fn figures_of_each_kind_match_their_snapshots() {
    use dpna::figure::{FigureFormat, figures_of, render_figure};
    let mut h = HeadlessRenderer::new_cpu().expect("adapter");
    let size = (480, 270);
    for (world, names) in [
        ("s1_initial_error", &["path", "tracking", "errors"][..]),
        ("s1_dynamic", &["moving_2"][..]),
    ] {
        let r = run(world);
        for spec in figures_of(&r)
            .iter()
            .filter(|f| names.contains(&f.name.as_str()))
        {
            let png = render_figure(&r, spec, FigureFormat::Png, size, Some(&mut h)).unwrap();
            let img = image::load_from_memory(&png).unwrap().to_rgba8();
            check(&format!("figure_{world}_{}", spec.name), &img);
        }
    }
}

/// Two renderers draw the same frame bit for bit, and the DP layer's blue is where the DP
/// is: many pixels of it with the layer on, none without.
#[test]
fn rendering_is_deterministic_across_renderers_and_draws_the_dp_in_blue() {
    let s1 = run("s1");
    let mut h1 = HeadlessRenderer::new_cpu().expect("adapter");
    let a = render(&mut h1, &s1, Frame::Displacement(3), Layers::all());
    let again = render(&mut h1, &s1, Frame::Displacement(3), Layers::all());
    let mut h2 = HeadlessRenderer::new_cpu().expect("adapter");
    let b = render(&mut h2, &s1, Frame::Displacement(3), Layers::all());
    assert_eq!(a.as_raw(), again.as_raw(), "one renderer, twice");
    assert_eq!(a.as_raw(), b.as_raw(), "two renderers");
    // DP_BLUE = (0.12, 0.47, 0.71): a thin anti-aliased dash, so its pixels are that blue
    // blended with the background: blue well above red, above green.
    let blue = |img: &image::RgbaImage| {
        img.pixels()
            .filter(|p| {
                let [r, g, b, _] = p.0.map(i32::from);
                b - r > 40 && b > g
            })
            .count()
    };
    let only_dp = Layers::NONE.with(Layer::Dp);
    let with = blue(&render(&mut h1, &s1, Frame::Displacement(3), only_dp));
    let without = blue(&render(
        &mut h1,
        &s1,
        Frame::Displacement(3),
        Layers::NONE.with(Layer::Obstacles),
    ));
    assert!(with > 300, "{with} DP-blue pixels with the DP layer");
    assert_eq!(without, 0, "DP-blue pixels without it");
}
