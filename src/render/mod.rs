//! GPU renderer for `dpna` scenes.
//!
//! Data flow: a scene builder fills a [`DrawData`] (plain data, world coordinates, widths in
//! screen pixels) every frame; the long-lived [`Renderer`] uploads it in
//! [`Renderer::prepare`] and draws it in [`Renderer::paint`] into any render pass (the
//! window's, through [`egui_paint`], or the offscreen target of [`crate::headless`]). Text and
//! overlays (legend, colour bar, tick labels) are egui shapes, drawn in both cases by
//! [`egui_paint::EguiPainter`] (in headless frames through [`EguiOverlay`]).
//!
//! Frames: **world** is y up in world units; **screen** is y down in physical pixels with the
//! origin at the top-left of the viewport (egui points with `pixels_per_point = 1`). Colours
//! are straight (non-premultiplied) sRGB-encoded RGBA in `0..=1`; targets are non-sRGB
//! (`Rgba8Unorm`/`Bgra8Unorm`) and blending happens in gamma space, as in egui.

pub mod callback;
pub mod camera;
pub mod classic;
pub mod draw;
pub mod egui_paint;
pub mod field;
pub mod overlay;
pub mod renderer;
pub mod scene;
pub mod style;
pub mod svg;
pub mod tess;

pub use camera::Camera2D;
pub use draw::{
    Anchor, Dash, DrawData, LabelPos, MarkerShape, Primitive, Radius, Rgba, Stroke, TextLabel,
    colormap,
};
pub use field::{FieldInputs, FieldLayer, FieldParams, FieldRegion};
pub use overlay::EguiOverlay;
pub use renderer::Renderer;
