//! Snapshot tests of rendered frames, for anyone's CI: render a world's frame to an image,
//! compare it with a reference PNG by a tolerance that survives rasterizer differences, and
//! on a mismatch write what was rendered and where it differs. `dpna snapshot` is this module
//! on the command line; the project's own snapshot tests (tests/snapshots.rs) use it too.
//!
//! The tolerance is a per-pixel threshold plus a budget: a pixel *changes* when one of its
//! channels differs by more than [`Tolerance::noise`] (anti-aliasing differs a little between
//! GPUs and drivers), and a frame matches while at most [`Tolerance::max_changed`] pixels
//! change (a moved marker, a changed digit or a missing line is more).
//!
//! ```
//! use dpna::render::scene::{Frame, Layers};
//! use dpna::snapshot::{Tolerance, compare, render_frame};
//!
//! let world = dpna::world::parse_world(dpna::world::examples::S1, "s1.toml").unwrap();
//! let run = dpna::sim::simulate(&world, dpna::planner::PlannerKind::Dpna);
//! let mut renderer = dpna::headless::HeadlessRenderer::new_cpu().unwrap();
//! let layers = Layers::displacement_default();
//! let first = render_frame(&mut renderer, &run, Frame::Displacement(0), layers, (160, 90)).unwrap();
//! let again = render_frame(&mut renderer, &run, Frame::Displacement(0), layers, (160, 90)).unwrap();
//! let later = render_frame(&mut renderer, &run, Frame::Displacement(5), layers, (160, 90)).unwrap();
//! let tolerance = Tolerance::default();
//! assert!(compare(&again, &first, &tolerance).matches(&tolerance));
//! assert!(!compare(&later, &first, &tolerance).matches(&tolerance));
//! ```

use crate::headless::{HeadlessError, HeadlessRenderer};
use crate::render::scene::{Frame, Layers, build_scene};
use crate::sim::Run;
use glam::Vec2;
use std::path::{Path, PathBuf};

/// What counts as the same picture.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Tolerance {
    /// A pixel changes when a channel differs by more than this (0..255).
    pub noise: u8,
    /// A frame matches while at most this many pixels change.
    pub max_changed: usize,
}

impl Default for Tolerance {
    /// 16/255 per channel and 40 pixels: rasterizers' anti-aliasing passes, a moved marker
    /// (a few hundred pixels at 640x360) does not.
    fn default() -> Self {
        Self {
            noise: 16,
            max_changed: 40,
        }
    }
}

/// How a frame compares with its reference.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Comparison {
    /// The two images' sizes differ (nothing else is compared).
    pub size_differs: bool,
    /// Pixels with a channel differing by more than the noise.
    pub changed: usize,
    /// The largest channel difference anywhere.
    pub largest: u8,
}

impl Comparison {
    /// Whether the frame matches under `tolerance`.
    pub fn matches(&self, tolerance: &Tolerance) -> bool {
        !self.size_differs && self.changed <= tolerance.max_changed
    }
}

/// Whether pixel `p` differs from `q` by more than `noise` in some channel, and by how much.
fn delta(p: &image::Rgba<u8>, q: &image::Rgba<u8>) -> u8 {
    p.0.iter()
        .zip(q.0.iter())
        .map(|(a, b)| a.abs_diff(*b))
        .max()
        .unwrap_or(0)
}

/// Compares `actual` with `reference`.
pub fn compare(
    actual: &image::RgbaImage,
    reference: &image::RgbaImage,
    tolerance: &Tolerance,
) -> Comparison {
    if actual.dimensions() != reference.dimensions() {
        return Comparison {
            size_differs: true,
            changed: 0,
            largest: 0,
        };
    }
    let (mut changed, mut largest) = (0, 0);
    for (p, q) in actual.pixels().zip(reference.pixels()) {
        let d = delta(p, q);
        largest = largest.max(d);
        changed += usize::from(d > tolerance.noise);
    }
    Comparison {
        size_differs: false,
        changed,
        largest,
    }
}

/// Where `actual` differs from `reference` (same size): the reference faded to light grey,
/// every changed pixel red.
pub fn diff_image(
    actual: &image::RgbaImage,
    reference: &image::RgbaImage,
    tolerance: &Tolerance,
) -> image::RgbaImage {
    image::RgbaImage::from_fn(reference.width(), reference.height(), |x, y| {
        let r = reference.get_pixel(x, y);
        let changed = actual
            .get_pixel_checked(x, y)
            .is_none_or(|a| delta(a, r) > tolerance.noise);
        if changed {
            image::Rgba([255, 0, 0, 255])
        } else {
            let fade = |c: u8| c / 3 + 170;
            image::Rgba([fade(r[0]), fade(r[1]), fade(r[2]), 255])
        }
    })
}

/// Renders `frame` of `run` with `layers` at `size` px: the picture `dpna render` writes.
pub fn render_frame(
    renderer: &mut HeadlessRenderer,
    run: &Run,
    frame: Frame,
    layers: Layers,
    size: (u32, u32),
) -> Result<image::RgbaImage, HeadlessError> {
    let px = Vec2::new(size.0 as f32, size.1 as f32);
    let scene = build_scene(run, frame, layers, px, None);
    renderer.render_scene(&scene, size.0, size.1)
}

/// What checking a frame against its reference found.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Verdict {
    /// Within the tolerance.
    Matches(Comparison),
    /// Outside it; `-actual.png` and `-diff.png` were written beside the reference.
    Differs(Comparison),
    /// No reference file; `-actual.png` was written beside where it would be.
    Missing,
    /// `update`: the reference was written (it was missing or outside the tolerance).
    Updated,
    /// `update`: the reference was kept (within the tolerance).
    Kept,
}

impl Verdict {
    /// Whether this counts as a failure of the check.
    pub fn failed(&self) -> bool {
        matches!(self, Verdict::Differs(_) | Verdict::Missing)
    }
}

/// What can go wrong reading or writing snapshot files.
#[derive(Debug, thiserror::Error)]
pub enum SnapshotError {
    /// A file could not be read, decoded or written.
    #[error("{path}: {cause}")]
    File {
        /// The file.
        path: PathBuf,
        /// Why.
        cause: String,
    },
    /// Encoding a PNG failed.
    #[error(transparent)]
    Encode(#[from] HeadlessError),
}

/// `reference`'s sibling `STEM-what.png`.
pub fn sibling(reference: &Path, what: &str) -> PathBuf {
    let stem = reference
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default();
    reference.with_file_name(format!("{stem}-{what}.png"))
}

fn write_png(path: &Path, img: &image::RgbaImage) -> Result<(), SnapshotError> {
    crate::headless::save_png(img, path).map_err(|e| SnapshotError::File {
        path: path.to_path_buf(),
        cause: e.to_string(),
    })
}

/// Checks `actual` against the PNG at `reference`. With `update`, writes the reference
/// (atomically) unless it matches already. Without, a mismatch or a missing reference
/// writes `STEM-actual.png` (and, for a mismatch, `STEM-diff.png`) beside it; a match removes
/// those two, left from an earlier failure.
pub fn check_against(
    actual: &image::RgbaImage,
    reference: &Path,
    update: bool,
    tolerance: &Tolerance,
) -> Result<Verdict, SnapshotError> {
    let old = match image::open(reference) {
        Ok(img) => Some(img.to_rgba8()),
        Err(image::ImageError::IoError(e)) if e.kind() == std::io::ErrorKind::NotFound => None,
        Err(e) => {
            return Err(SnapshotError::File {
                path: reference.to_path_buf(),
                cause: e.to_string(),
            });
        }
    };
    let comparison = old.as_ref().map(|o| compare(actual, o, tolerance));
    let (actual_path, diff_path) = (sibling(reference, "actual"), sibling(reference, "diff"));
    if update {
        if comparison.as_ref().is_some_and(|c| c.matches(tolerance)) {
            return Ok(Verdict::Kept);
        }
        write_png(reference, actual)?;
        for stale in [&actual_path, &diff_path] {
            let _ = std::fs::remove_file(stale);
        }
        return Ok(Verdict::Updated);
    }
    let (Some(old), Some(comparison)) = (old, comparison) else {
        write_png(&actual_path, actual)?;
        return Ok(Verdict::Missing);
    };
    if comparison.matches(tolerance) {
        for stale in [&actual_path, &diff_path] {
            let _ = std::fs::remove_file(stale);
        }
        return Ok(Verdict::Matches(comparison));
    }
    write_png(&actual_path, actual)?;
    if comparison.size_differs {
        let _ = std::fs::remove_file(&diff_path);
    } else {
        write_png(&diff_path, &diff_image(actual, &old, tolerance))?;
    }
    Ok(Verdict::Differs(comparison))
}

/// One line for `verdict` of the frame whose reference is `reference`.
pub fn describe(
    verdict: &Verdict,
    reference: &Path,
    actual: (u32, u32),
    tolerance: &Tolerance,
) -> String {
    let name = reference.display();
    match verdict {
        Verdict::Matches(c) => format!(
            "ok       {name} ({} pixels changed, limit {})",
            c.changed, tolerance.max_changed
        ),
        Verdict::Differs(c) if c.size_differs => format!(
            "MISMATCH {name}: the reference is not {}x{}; wrote {}",
            actual.0,
            actual.1,
            sibling(reference, "actual").display()
        ),
        Verdict::Differs(c) => format!(
            "MISMATCH {name}: {} pixels differ by more than {}/255 (limit {}, largest {}/255); wrote {} and {}",
            c.changed,
            tolerance.noise,
            tolerance.max_changed,
            c.largest,
            sibling(reference, "actual").display(),
            sibling(reference, "diff").display()
        ),
        Verdict::Missing => format!(
            "MISSING  {name}: no reference (--update writes it); wrote {}",
            sibling(reference, "actual").display()
        ),
        Verdict::Updated => format!("updated  {name}"),
        Verdict::Kept => format!("kept     {name} (within the tolerance)"),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn img(w: u32, h: u32, v: u8) -> image::RgbaImage {
        image::RgbaImage::from_pixel(w, h, image::Rgba([v, v, v, 255]))
    }

    #[test]
    fn noise_passes_and_a_budget_of_changed_pixels_is_counted() {
        let t = Tolerance {
            noise: 3,
            max_changed: 2,
        };
        let reference = img(4, 4, 100);
        assert!(
            compare(&img(4, 4, 103), &reference, &t).matches(&t),
            "3/255 is noise"
        );
        let c = compare(&img(4, 4, 104), &reference, &t);
        assert_eq!((c.changed, c.largest), (16, 4));
        assert!(!c.matches(&t));
        let mut two = reference.clone();
        two.put_pixel(0, 0, image::Rgba([0, 100, 100, 255]));
        two.put_pixel(1, 0, image::Rgba([100, 100, 255, 255]));
        assert!(
            compare(&two, &reference, &t).matches(&t),
            "two pixels are the budget"
        );
        two.put_pixel(2, 0, image::Rgba([100, 100, 100, 0]));
        assert!(
            !compare(&two, &reference, &t).matches(&t),
            "three are over it"
        );
        assert!(compare(&img(4, 5, 100), &reference, &t).size_differs);
    }

    #[test]
    fn the_diff_marks_exactly_the_changed_pixels() {
        let t = Tolerance::default();
        let reference = img(3, 1, 90);
        let mut actual = reference.clone();
        actual.put_pixel(1, 0, image::Rgba([200, 90, 90, 255]));
        let d = diff_image(&actual, &reference, &t);
        assert_eq!(d.get_pixel(1, 0).0, [255, 0, 0, 255]);
        assert_eq!(d.get_pixel(0, 0).0, [200, 200, 200, 255]);
    }

    #[test]
    fn check_writes_actual_and_diff_on_a_mismatch_and_cleans_them_on_a_match() {
        let dir = std::env::temp_dir().join(format!("dpna-snapshot-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let reference = dir.join("w_0000.png");
        let t = Tolerance::default();
        let a = img(8, 8, 10);
        assert_eq!(
            check_against(&a, &reference, false, &t).unwrap(),
            Verdict::Missing
        );
        assert!(sibling(&reference, "actual").exists() && !reference.exists());
        assert_eq!(
            check_against(&a, &reference, true, &t).unwrap(),
            Verdict::Updated
        );
        assert!(!sibling(&reference, "actual").exists(), "update cleans up");
        assert_eq!(
            check_against(&a, &reference, true, &t).unwrap(),
            Verdict::Kept
        );
        let b = img(8, 8, 200);
        let v = check_against(&b, &reference, false, &t).unwrap();
        assert!(v.failed(), "{v:?}");
        assert!(sibling(&reference, "actual").exists() && sibling(&reference, "diff").exists());
        assert!(matches!(
            check_against(&a, &reference, false, &t).unwrap(),
            Verdict::Matches(_)
        ));
        assert!(!sibling(&reference, "actual").exists() && !sibling(&reference, "diff").exists());
        std::fs::write(&reference, b"not a png").unwrap();
        assert!(
            check_against(&a, &reference, false, &t).is_err(),
            "a broken reference is an error"
        );
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
