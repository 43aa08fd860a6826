//! Per-frame draw data: plain values describing what to draw, in submission order.
//!
//! Positions are in the **world** frame (y up, world units) unless a type says otherwise;
//! line widths, dash lengths and marker sizes are in **screen pixels** so that they stay the
//! same at any zoom.

use glam::Vec2;

use super::field::FieldLayer;

/// Straight (non-premultiplied) RGBA, sRGB-encoded, each channel in `0..=1`.
pub type Rgba = [f32; 4];

/// Builds an [`Rgba`] from 8-bit sRGB channels and an alpha in `0..=1`.
pub const fn rgba8(r: u8, g: u8, b: u8, a: f32) -> Rgba {
    [r as f32 / 255.0, g as f32 / 255.0, b as f32 / 255.0, a]
}

/// Dash pattern along a line, in screen pixels. A dash shorter than the line width gives dots
/// (segments have round caps).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Dash {
    /// Length of each drawn piece, px.
    pub dash_px: f32,
    /// Length of each gap, px.
    pub gap_px: f32,
}

impl Dash {
    /// A dash pattern of `dash_px` on, `gap_px` off.
    pub const fn new(dash_px: f32, gap_px: f32) -> Self {
        Self { dash_px, gap_px }
    }
}

/// How a line is drawn: width in pixels, colour, optional dashes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Stroke {
    /// Full line width, px.
    pub width_px: f32,
    /// Line colour.
    pub color: Rgba,
    /// `None`: solid line.
    pub dash: Option<Dash>,
}

impl Stroke {
    /// A solid stroke.
    pub const fn solid(width_px: f32, color: Rgba) -> Self {
        Self {
            width_px,
            color,
            dash: None,
        }
    }

    /// A dashed stroke.
    pub const fn dashed(width_px: f32, color: Rgba, dash_px: f32, gap_px: f32) -> Self {
        Self {
            width_px,
            color,
            dash: Some(Dash::new(dash_px, gap_px)),
        }
    }
}

/// A radius given either in world units (scales with zoom) or in screen pixels (fixed).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Radius {
    /// World units.
    World(f32),
    /// Screen pixels.
    Px(f32),
}

/// Point marker shapes of a fixed pixel size.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum MarkerShape {
    /// Filled circle.
    Circle,
    /// Diagonal cross, "x".
    Cross,
    /// Upright cross, "+".
    Plus,
    /// Six-armed asterisk, "*".
    Asterisk,
    /// Filled five-pointed star (the chosen local objective).
    Star,
    /// Filled square.
    Square,
}

/// One drawable primitive. Items are drawn in the order they were pushed (painter's order).
#[derive(Clone, Debug, PartialEq)]
pub enum Primitive {
    /// Thick anti-aliased polyline (world points), round joins and caps.
    Polyline {
        /// Vertices in world coordinates.
        points: Vec<Vec2>,
        /// Joins the last point back to the first.
        closed: bool,
        /// Width, colour, dashes.
        stroke: Stroke,
    },
    /// Filled disc with an optional outline band just inside its edge.
    Disc {
        /// Centre, world.
        center: Vec2,
        /// Radius, world or px.
        radius: Radius,
        /// Fill colour.
        fill: Rgba,
        /// Outline: width (px) and colour (its dash is ignored).
        outline: Option<Stroke>,
    },
    /// Circle outline (ring) centred on the circle, optionally dashed.
    Ring {
        /// Centre, world.
        center: Vec2,
        /// Radius of the ring's centre line, world or px.
        radius: Radius,
        /// Width, colour, dashes.
        stroke: Stroke,
    },
    /// Filled simple polygon (may be concave; ear-clipped on the CPU), optional outline.
    Polygon {
        /// Vertices in world coordinates, either winding.
        points: Vec<Vec2>,
        /// Fill colour (translucent allowed).
        fill: Rgba,
        /// Optional AA outline drawn over the edge.
        outline: Option<Stroke>,
    },
    /// Point marker of a fixed pixel size.
    Marker {
        /// Position, world.
        pos: Vec2,
        /// Shape.
        shape: MarkerShape,
        /// Full extent of the marker, px.
        size_px: f32,
        /// Fill (or stroke, for cross/plus/asterisk) colour.
        color: Rgba,
        /// Optional outline band: width px and colour.
        outline: Option<(f32, Rgba)>,
    },
    /// The evaluation-field layer (see [`crate::render::field`]); at most one per frame is
    /// drawn (the first).
    Field(Box<FieldLayer>),
    /// Clips the items that follow to a screen rectangle (px, `min..max`), or stops
    /// clipping (`None`). Text labels are not clipped.
    Clip(Option<[Vec2; 2]>),
}

/// Where a text label is anchored.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum LabelPos {
    /// A world point (y up), follows the camera.
    World(Vec2),
    /// A screen point in pixels (y down), fixed on screen.
    Screen(Vec2),
}

/// Which point of the text's bounding box sits at the label position.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Anchor {
    /// Top-left corner.
    LeftTop,
    /// Middle of the left edge.
    LeftCenter,
    /// Bottom-left corner.
    LeftBottom,
    /// Middle of the top edge.
    CenterTop,
    /// Centre.
    Center,
    /// Middle of the bottom edge.
    CenterBottom,
    /// Top-right corner.
    RightTop,
    /// Middle of the right edge.
    RightCenter,
    /// Bottom-right corner.
    RightBottom,
}

impl Anchor {
    /// The matching egui alignment.
    pub fn to_egui(self) -> egui::Align2 {
        use egui::Align2 as A;
        match self {
            Self::LeftTop => A::LEFT_TOP,
            Self::LeftCenter => A::LEFT_CENTER,
            Self::LeftBottom => A::LEFT_BOTTOM,
            Self::CenterTop => A::CENTER_TOP,
            Self::Center => A::CENTER_CENTER,
            Self::CenterBottom => A::CENTER_BOTTOM,
            Self::RightTop => A::RIGHT_TOP,
            Self::RightCenter => A::RIGHT_CENTER,
            Self::RightBottom => A::RIGHT_BOTTOM,
        }
    }
}

/// A text label, painted through egui on top of the scene.
#[derive(Clone, Debug, PartialEq)]
pub struct TextLabel {
    /// Anchor position (world or screen).
    pub pos: LabelPos,
    /// The text.
    pub text: String,
    /// Font size, px.
    pub size_px: f32,
    /// Text colour.
    pub color: Rgba,
    /// Which point of the text box sits at `pos`.
    pub anchor: Anchor,
}

/// Everything to draw in one frame: primitives in painter's order, then text labels on top.
/// Build it fresh every frame with the push methods; it owns no GPU resources.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct DrawData {
    /// Opaque colour filling the whole viewport before anything else (None: keep what the
    /// target holds, e.g. a headless frame's clear colour). Drawn without blending, so it
    /// costs a fraction of a filled rectangle on a software rasterizer.
    pub background: Option<Rgba>,
    /// Primitives, drawn in this order.
    pub items: Vec<Primitive>,
    /// Text labels, drawn after all primitives.
    pub labels: Vec<TextLabel>,
}

impl DrawData {
    /// An empty frame.
    pub fn new() -> Self {
        Self::default()
    }

    /// Appends any primitive.
    pub fn push(&mut self, item: Primitive) -> &mut Self {
        self.items.push(item);
        self
    }

    /// Open polyline through world `points`.
    pub fn polyline(&mut self, points: &[Vec2], stroke: Stroke) -> &mut Self {
        self.push(Primitive::Polyline {
            points: points.to_vec(),
            closed: false,
            stroke,
        })
    }

    /// Closed polyline (outline of a polygon) through world `points`.
    pub fn closed_polyline(&mut self, points: &[Vec2], stroke: Stroke) -> &mut Self {
        self.push(Primitive::Polyline {
            points: points.to_vec(),
            closed: true,
            stroke,
        })
    }

    /// Single segment from `a` to `b` (world).
    pub fn line(&mut self, a: Vec2, b: Vec2, stroke: Stroke) -> &mut Self {
        self.polyline(&[a, b], stroke)
    }

    /// Filled disc, optional outline.
    pub fn disc(
        &mut self,
        center: Vec2,
        radius: Radius,
        fill: Rgba,
        outline: Option<Stroke>,
    ) -> &mut Self {
        self.push(Primitive::Disc {
            center,
            radius,
            fill,
            outline,
        })
    }

    /// Circle outline (optionally dashed).
    pub fn ring(&mut self, center: Vec2, radius: Radius, stroke: Stroke) -> &mut Self {
        self.push(Primitive::Ring {
            center,
            radius,
            stroke,
        })
    }

    /// Filled simple polygon (concave allowed), optional outline.
    pub fn polygon(&mut self, points: &[Vec2], fill: Rgba, outline: Option<Stroke>) -> &mut Self {
        self.push(Primitive::Polygon {
            points: points.to_vec(),
            fill,
            outline,
        })
    }

    /// Axis-aligned filled rectangle given by two world corners.
    pub fn rect(&mut self, min: Vec2, max: Vec2, fill: Rgba, outline: Option<Stroke>) -> &mut Self {
        let pts = [min, Vec2::new(max.x, min.y), max, Vec2::new(min.x, max.y)];
        self.polygon(&pts, fill, outline)
    }

    /// Point marker of `size_px` pixels.
    pub fn marker(
        &mut self,
        pos: Vec2,
        shape: MarkerShape,
        size_px: f32,
        color: Rgba,
        outline: Option<(f32, Rgba)>,
    ) -> &mut Self {
        self.push(Primitive::Marker {
            pos,
            shape,
            size_px,
            color,
            outline,
        })
    }

    /// The evaluation-field layer, drawn at this point of the painter's order.
    pub fn field(&mut self, layer: FieldLayer) -> &mut Self {
        self.push(Primitive::Field(Box::new(layer)))
    }

    /// Clips the following items to the screen rectangle `min_px..max_px`.
    pub fn clip(&mut self, min_px: Vec2, max_px: Vec2) -> &mut Self {
        self.push(Primitive::Clip(Some([min_px, max_px])))
    }

    /// Stops clipping the following items.
    pub fn no_clip(&mut self) -> &mut Self {
        self.push(Primitive::Clip(None))
    }

    /// A text label.
    pub fn label(
        &mut self,
        pos: LabelPos,
        text: impl Into<String>,
        size_px: f32,
        color: Rgba,
        anchor: Anchor,
    ) -> &mut Self {
        self.labels.push(TextLabel {
            pos,
            text: text.into(),
            size_px,
            color,
            anchor,
        });
        self
    }
}

/// Viridis colour stops (sRGB, 8 bit) at t = 0, 1/8, ..., 1. `shaders/field.wgsl` holds the same.
const VIRIDIS: [[u8; 3]; 9] = [
    [68, 1, 84],
    [72, 40, 120],
    [62, 73, 137],
    [49, 104, 142],
    [38, 130, 142],
    [31, 158, 137],
    [53, 183, 121],
    [110, 206, 88],
    [253, 231, 37],
];

/// Perceptual colour map (viridis, piecewise linear over 9 stops): dark violet at 0, yellow
/// at 1. `t` is clamped to `0..=1`; NaN maps to 0. Alpha is 1.
pub fn colormap(t: f32) -> Rgba {
    let t = if t.is_nan() { 0.0 } else { t.clamp(0.0, 1.0) } * 8.0;
    let i = (t.floor() as usize).min(7);
    let f = t - i as f32;
    let a = VIRIDIS[i];
    let b = VIRIDIS[i + 1];
    let ch = |k: usize| (a[k] as f32 + (b[k] as f32 - a[k] as f32) * f) / 255.0;
    [ch(0), ch(1), ch(2), 1.0]
}

/// Converts an [`Rgba`] to an egui colour (egui stores premultiplied sRGB).
pub fn to_color32(c: Rgba) -> egui::Color32 {
    let u = |x: f32| (x.clamp(0.0, 1.0) * 255.0).round() as u8;
    egui::Color32::from_rgba_unmultiplied(u(c[0]), u(c[1]), u(c[2]), u(c[3]))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn colormap_bounds_and_clamping() {
        let lo = colormap(0.0);
        let hi = colormap(1.0);
        assert!((lo[0] - 68.0 / 255.0).abs() < 1e-6 && (lo[2] - 84.0 / 255.0).abs() < 1e-6);
        assert!((hi[0] - 253.0 / 255.0).abs() < 1e-6 && (hi[1] - 231.0 / 255.0).abs() < 1e-6);
        assert_eq!(colormap(-3.0), lo);
        assert_eq!(colormap(7.0), hi);
        assert_eq!(colormap(f32::NAN), lo);
        for i in 0..=100 {
            let c = colormap(i as f32 / 100.0);
            assert!(c.iter().all(|v| (0.0..=1.0).contains(v)));
        }
    }

    #[test]
    fn colormap_luminance_increases() {
        let luma = |c: Rgba| 0.299 * c[0] + 0.587 * c[1] + 0.114 * c[2];
        let mut prev = -1.0;
        for i in 0..=50 {
            let l = luma(colormap(i as f32 / 50.0));
            assert!(l > prev, "viridis luminance must be monotone");
            prev = l;
        }
    }
}
