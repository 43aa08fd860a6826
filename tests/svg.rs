//! `dpna render --format svg` writes the scene the PNG frames show: the SVG parses, has the
//! scene's elements, and its rasterisation (resvg) is close to the GPU-rendered PNG.
#![cfg(feature = "figure")]

use dpna::headless::HeadlessRenderer;
use dpna::render::scene::{Frame, Layers, build_scene};
use dpna::render::svg::scene_to_svg;
use dpna::world::{examples, parse_world};
use glam::Vec2;

const W: u32 = 480;
const H: u32 = 270;

fn run(stem: &str) -> dpna::sim::Run {
    let e = examples::find(stem).expect("a shipped world");
    dpna::sim::simulate(
        &parse_world(e.toml, stem).expect("valid"),
        dpna::planner::PlannerKind::Dpna,
    )
}

/// resvg's picture of `svg`, with egui's font (the GPU frame's) for the text.
fn rasterise(svg: &str) -> image::RgbaImage {
    use resvg::usvg;
    let options = usvg::Options {
        font_family: "Ubuntu".into(),
        ..usvg::Options::default()
    };
    let fonts = usvg::FontdbResolver::new(|| {
        let mut db = usvg::fontdb::Database::new();
        db.load_font_data(epaint_default_fonts::UBUNTU_LIGHT.to_vec());
        db
    });
    let resolvers = usvg::Resolvers {
        font: &fonts,
        ..usvg::Resolvers::default()
    };
    let tree = usvg::Tree::from_str(svg, &options, &resolvers).expect("the SVG parses");
    let mut pixmap = resvg::tiny_skia::Pixmap::new(W, H).expect("a pixmap");
    resvg::render(
        &tree,
        resvg::tiny_skia::Transform::default(),
        &mut pixmap.as_mut(),
    );
    // tiny-skia keeps premultiplied alpha; over white, as the PNG is.
    let mut img = image::RgbaImage::new(W, H);
    for (p, q) in img.pixels_mut().zip(pixmap.pixels()) {
        let a = q.alpha() as u32;
        let over = |c: u8| (c as u32 + (255 - a)).min(255) as u8;
        *p = image::Rgba([over(q.red()), over(q.green()), over(q.blue()), 255]);
    }
    img
}

/// Mean absolute difference per channel (0..255) of two images after an 8x box blur, which
/// forgives anti-aliasing and glyph placement and keeps shapes, colours and positions.
fn blurred_difference(a: &image::RgbaImage, b: &image::RgbaImage) -> f64 {
    let k = 8;
    let (w, h) = (a.width() / k, a.height() / k);
    let mean = |img: &image::RgbaImage, x: u32, y: u32, c: usize| -> f64 {
        let mut sum = 0.0;
        for dy in 0..k {
            for dx in 0..k {
                sum += img.get_pixel(x * k + dx, y * k + dy)[c] as f64;
            }
        }
        sum / (k * k) as f64
    };
    let mut total = 0.0;
    for y in 0..h {
        for x in 0..w {
            for c in 0..3 {
                total += (mean(a, x, y, c) - mean(b, x, y, c)).abs();
            }
        }
    }
    total / (w * h * 3) as f64
}

#[test]
fn the_svg_frame_has_the_scenes_elements_and_looks_like_the_png() {
    let run = run("s1");
    let scene = build_scene(
        &run,
        Frame::Displacement(2),
        Layers::displacement_default(),
        Vec2::new(W as f32, H as f32),
        None,
    );
    let svg = scene_to_svg(&scene, W, H);
    // One element per primitive kind the scene has, the labels as text.
    for tag in [
        "<polyline",
        "<circle",
        "<polygon",
        "<text",
        "<image",
        "linearGradient",
    ] {
        assert!(svg.contains(tag), "no {tag} in the SVG");
    }
    assert!(svg.contains("S1"), "the title's text is missing");
    assert!(
        svg.matches("<text").count() >= scene.data.labels.len(),
        "fewer texts than labels"
    );
    let Ok(mut renderer) = HeadlessRenderer::new_cpu() else {
        panic!("no CPU adapter (lavapipe): install mesa-vulkan-drivers");
    };
    let png = renderer.render_scene(&scene, W, H).expect("rendered");
    let raster = rasterise(&svg);
    let close = blurred_difference(&png, &raster);
    assert!(
        close < 6.0,
        "the SVG's picture is {close:.2}/255 from the PNG's"
    );

    // A different frame is far: the comparison can tell scenes apart.
    let other = build_scene(
        &run,
        Frame::Displacement(8),
        Layers::displacement_default(),
        Vec2::new(W as f32, H as f32),
        None,
    );
    let far = blurred_difference(&png, &rasterise(&scene_to_svg(&other, W, H)));
    assert!(
        far > 2.0 * close,
        "another frame is as close ({far:.2} vs {close:.2})"
    );
}

#[test]
fn svg_export_writes_one_file_per_frame_and_needs_no_gpu() {
    let run = run("s1");
    let dir = std::env::temp_dir().join(format!("dpna-svg-{}", std::process::id()));
    let opts = dpna::export::ExportOptions {
        width: W,
        height: H,
        mode: dpna::render::scene::FrameMode::Displacements,
        fps: 10.0,
        layers: None,
        out_dir: Some(dir.clone()),
        gif: None,
        cancel: None,
    };
    let n = dpna::export::export_svg(&run, &opts, &mut |_, _| {}).expect("written");
    let mut files: Vec<_> = std::fs::read_dir(&dir)
        .expect("the directory")
        .map(|e| e.expect("entry").file_name().to_string_lossy().into_owned())
        .collect();
    files.sort();
    std::fs::remove_dir_all(&dir).expect("cleaned");
    assert_eq!(n, run.displacements.len());
    assert_eq!(files.len(), n, "{files:?}");
    assert_eq!(files[0], "frame_0000.svg");
}
