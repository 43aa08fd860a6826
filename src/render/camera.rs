//! 2-D camera: the one transform between the world frame and the screen.
//!
//! Frames used throughout `render`:
//! - **world**: y up, in world units (e.g. cm), angles in radians counter-clockwise from +x;
//! - **screen**: y down, in physical pixels, origin at the top-left corner of the viewport;
//! - **clip**: wgpu normalized device coordinates, x right and y up in `[-1, 1]`.

use glam::{Mat4, Vec2, Vec3, Vec4};

/// Orthographic 2-D camera mapping world coordinates (y up) to screen pixels (y down).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Camera2D {
    /// World point shown at the centre of the viewport.
    pub center: Vec2,
    /// Zoom: screen pixels per world unit (always > 0).
    pub scale: f32,
    /// Viewport size in screen pixels (width, height).
    pub viewport: Vec2,
}

impl Default for Camera2D {
    fn default() -> Self {
        Self {
            center: Vec2::ZERO,
            scale: 1.0,
            viewport: Vec2::new(1.0, 1.0),
        }
    }
}

impl Camera2D {
    /// Smallest and largest allowed `scale` (pixels per world unit).
    pub const SCALE_RANGE: (f32, f32) = (1e-4, 1e6);

    /// A camera that shows the world box `bounds_min..bounds_max` entirely inside a viewport of
    /// `viewport` pixels, leaving at least `margin_px` pixels on every side, with equal scale on
    /// both axes (circles stay round). Degenerate boxes are widened to one world unit.
    pub fn fit(bounds_min: Vec2, bounds_max: Vec2, viewport: Vec2, margin_px: f32) -> Self {
        let size = (bounds_max - bounds_min).abs().max(Vec2::splat(1e-6));
        let avail = (viewport - Vec2::splat(2.0 * margin_px)).max(Vec2::splat(1.0));
        let scale = (avail.x / size.x).min(avail.y / size.y);
        Self {
            center: (bounds_min + bounds_max) * 0.5,
            scale: scale.clamp(Self::SCALE_RANGE.0, Self::SCALE_RANGE.1),
            viewport,
        }
    }

    /// Like [`Self::fit`], but places the world box centred inside the screen rectangle
    /// `rect_min_px..rect_max_px` of a `viewport`-sized target (e.g. a plot area beside a
    /// legend).
    pub fn fit_into(
        bounds_min: Vec2,
        bounds_max: Vec2,
        viewport: Vec2,
        rect_min_px: Vec2,
        rect_max_px: Vec2,
    ) -> Self {
        let size = (bounds_max - bounds_min).abs().max(Vec2::splat(1e-6));
        let avail = (rect_max_px - rect_min_px).max(Vec2::splat(1.0));
        let scale = (avail.x / size.x)
            .min(avail.y / size.y)
            .clamp(Self::SCALE_RANGE.0, Self::SCALE_RANGE.1);
        let rect_center = (rect_min_px + rect_max_px) * 0.5;
        let off = rect_center - viewport * 0.5;
        Self {
            center: (bounds_min + bounds_max) * 0.5 - Vec2::new(off.x, -off.y) / scale,
            scale,
            viewport,
        }
    }

    /// World point (y up) -> screen pixel (y down, origin top-left).
    pub fn world_to_screen(&self, world: Vec2) -> Vec2 {
        let d = (world - self.center) * self.scale;
        Vec2::new(self.viewport.x * 0.5 + d.x, self.viewport.y * 0.5 - d.y)
    }

    /// Screen pixel (y down, origin top-left) -> world point (y up).
    pub fn screen_to_world(&self, screen: Vec2) -> Vec2 {
        let d = Vec2::new(
            screen.x - self.viewport.x * 0.5,
            self.viewport.y * 0.5 - screen.y,
        );
        self.center + d / self.scale
    }

    /// A length in world units expressed in screen pixels.
    pub fn world_len_to_px(&self, len: f32) -> f32 {
        len * self.scale
    }

    /// Zooms by `factor` (> 1 zooms in) keeping the world point under `screen_point` fixed on
    /// screen (cursor-anchored zoom).
    pub fn zoom_about(&mut self, screen_point: Vec2, factor: f32) {
        if !(factor.is_finite() && factor > 0.0) {
            return;
        }
        let anchor = self.screen_to_world(screen_point);
        self.scale = (self.scale * factor).clamp(Self::SCALE_RANGE.0, Self::SCALE_RANGE.1);
        // Choose the centre so that `anchor` maps back onto `screen_point`.
        let d = Vec2::new(
            screen_point.x - self.viewport.x * 0.5,
            self.viewport.y * 0.5 - screen_point.y,
        );
        self.center = anchor - d / self.scale;
    }

    /// Pans by a screen-space drag of `delta_px` (y down): the content follows the pointer.
    pub fn pan(&mut self, delta_px: Vec2) {
        self.center -= Vec2::new(delta_px.x, -delta_px.y) / self.scale;
    }

    /// World (y up) -> clip space matrix, for shaders that take world positions.
    pub fn view_proj(&self) -> Mat4 {
        let sx = 2.0 * self.scale / self.viewport.x.max(1.0);
        let sy = 2.0 * self.scale / self.viewport.y.max(1.0);
        Mat4::from_cols(
            Vec4::new(sx, 0.0, 0.0, 0.0),
            Vec4::new(0.0, sy, 0.0, 0.0),
            Vec4::new(0.0, 0.0, 1.0, 0.0),
            Vec4::new(-self.center.x * sx, -self.center.y * sy, 0.0, 1.0),
        )
    }

    /// Screen pixel (y down) -> clip space matrix, for shaders that take pixel positions.
    pub fn screen_to_clip(&self) -> Mat4 {
        let w = self.viewport.x.max(1.0);
        let h = self.viewport.y.max(1.0);
        Mat4::from_scale(Vec3::new(2.0 / w, -2.0 / h, 1.0))
            .mul_mat4(&Mat4::from_translation(Vec3::new(-w * 0.5, -h * 0.5, 0.0)))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: Vec2, b: Vec2) -> bool {
        (a - b).length() < 1e-3
    }

    #[test]
    fn round_trip_world_screen() {
        let cam = Camera2D::fit(
            Vec2::new(0.0, 0.0),
            Vec2::new(40.0, 30.0),
            Vec2::new(1280.0, 720.0),
            20.0,
        );
        for p in [
            Vec2::new(0.0, 0.0),
            Vec2::new(12.5, 7.25),
            Vec2::new(40.0, 30.0),
        ] {
            assert!(close(cam.screen_to_world(cam.world_to_screen(p)), p));
        }
        // y flips: a higher world point is higher on screen (smaller y).
        assert!(cam.world_to_screen(Vec2::new(0.0, 10.0)).y < cam.world_to_screen(Vec2::ZERO).y);
    }

    #[test]
    fn fit_keeps_box_inside_margin() {
        let vp = Vec2::new(640.0, 360.0);
        let cam = Camera2D::fit(Vec2::new(0.0, 0.0), Vec2::new(40.0, 30.0), vp, 10.0);
        let a = cam.world_to_screen(Vec2::new(0.0, 30.0));
        let b = cam.world_to_screen(Vec2::new(40.0, 0.0));
        assert!(a.x >= 9.99 && a.y >= 9.99 && b.x <= vp.x - 9.99 && b.y <= vp.y - 9.99);
        // Height is the binding side: exactly the margin at top and bottom.
        assert!((a.y - 10.0).abs() < 1e-3 && (b.y - 350.0).abs() < 1e-3);
    }

    #[test]
    fn fit_into_centres_box_in_rect() {
        let cam = Camera2D::fit_into(
            Vec2::ZERO,
            Vec2::new(20.0, 10.0),
            Vec2::new(1000.0, 500.0),
            Vec2::new(100.0, 50.0),
            Vec2::new(500.0, 450.0),
        );
        assert!(close(
            cam.world_to_screen(Vec2::new(10.0, 5.0)),
            Vec2::new(300.0, 250.0)
        ));
        assert!((cam.scale - 20.0).abs() < 1e-4);
    }

    #[test]
    fn zoom_keeps_cursor_world_point_fixed() {
        let mut cam = Camera2D::fit(
            Vec2::ZERO,
            Vec2::new(10.0, 10.0),
            Vec2::new(800.0, 600.0),
            0.0,
        );
        let cursor = Vec2::new(123.0, 456.0);
        let before = cam.screen_to_world(cursor);
        cam.zoom_about(cursor, 1.7);
        assert!(close(cam.screen_to_world(cursor), before));
        cam.zoom_about(cursor, 0.3);
        assert!(close(cam.screen_to_world(cursor), before));
    }

    #[test]
    fn pan_moves_content_with_pointer() {
        let mut cam = Camera2D::fit(
            Vec2::ZERO,
            Vec2::new(10.0, 10.0),
            Vec2::new(800.0, 600.0),
            0.0,
        );
        let p = Vec2::new(3.0, 4.0);
        let s0 = cam.world_to_screen(p);
        cam.pan(Vec2::new(15.0, -7.0));
        assert!(close(cam.world_to_screen(p), s0 + Vec2::new(15.0, -7.0)));
    }

    #[test]
    fn matrices_agree_with_point_transforms() {
        let cam = Camera2D {
            center: Vec2::new(3.0, -2.0),
            scale: 17.0,
            viewport: Vec2::new(640.0, 480.0),
        };
        let p = Vec2::new(5.5, 1.25);
        let clip_world = cam.view_proj() * p.extend(0.0).extend(1.0);
        let s = cam.world_to_screen(p);
        let clip_screen = cam.screen_to_clip() * s.extend(0.0).extend(1.0);
        assert!((clip_world - clip_screen).length() < 1e-4);
        // Top-left pixel corner is clip (-1, 1).
        let tl = cam.screen_to_clip() * Vec4::new(0.0, 0.0, 0.0, 1.0);
        assert!((tl.truncate().truncate() - Vec2::new(-1.0, 1.0)).length() < 1e-6);
    }
}
