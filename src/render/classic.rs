//! The classic planners' internals in a frame ([`crate::planner::classic`]): APF's potential
//! as a heat map over the sensed free space with -grad U and the forces at the robot (and the local
//! minimum where it stalls), VFH's polar histogram around the robot with the threshold, the
//! steering and the goal's direction, DWA's rollouts coloured by their score G with the chosen
//! one, and Bug2's m-line, hit, leave and followed points. One function per planner, drawn by
//! the scene's [`super::scene::Layer::Planner`].

use super::{DrawData, Radius, colormap};
use crate::planner::Displacement;
use crate::planner::classic::{ClassicStep, ClassicTrace, apf, bug2, dwa, vfh};
use crate::world::World;
use glam::Vec2;

/// What one classic period's drawing reads.
pub struct Frame<'a> {
    /// The period's record.
    pub d: &'a Displacement,
    /// Its classic step (`d.classic`).
    pub step: &'a ClassicStep,
    /// The world.
    pub world: &'a World,
    /// The styles.
    pub styles: &'a super::style::Styles,
    /// The frame's scale.
    pub k: f32,
    /// The camera (insets are placed in screen px through it).
    pub camera: &'a super::Camera2D,
    /// The plot area's top-left corner, screen px (where an inset goes).
    pub corner: Vec2,
    /// The frame's font size, px.
    pub font: f32,
}

/// Draws `f`'s internals; returns the colour bar's range and title when the drawing is
/// coloured by a value (APF's U, DWA's G).
pub fn draw(f: &Frame, dd: &mut DrawData) -> Option<([f32; 2], &'static str)> {
    match &f.step.trace {
        ClassicTrace::Apf(t) => Some(draw_apf(f, t, dd)),
        ClassicTrace::Vfh(t) => {
            draw_vfh(f, t, dd);
            None
        }
        ClassicTrace::Dwa(t) => draw_dwa(f, t, dd),
        ClassicTrace::Bug2(t) => {
            draw_bug2(f, t, dd);
            None
        }
    }
}

/// One line for the title and the inspector: what the planner computed and commanded.
pub fn summary(step: &ClassicStep) -> String {
    let command = match step.command {
        Some(c) => format!("v = {:.3}, w = {:.2}", c.v, c.w),
        None if step.stalled => "stalled: no command".to_owned(),
        None => "no command".to_owned(),
    };
    let detail = match &step.trace {
        ClassicTrace::Apf(t) => format!(
            "|F| = {:.2} (|F_att| {:.2}, |F_rep| {:.2})",
            t.force.length(),
            t.attraction.length(),
            t.repulsion.length()
        ),
        ClassicTrace::Vfh(t) => format!(
            "{} valleys, steer {}",
            t.valleys.len(),
            t.steer
                .map_or("none".to_owned(), |a| format!("{:.0}°", a.to_degrees()))
        ),
        ClassicTrace::Dwa(t) => format!(
            "{} of {} admissible, G = {}",
            t.rollouts.iter().filter(|r| r.score.is_finite()).count(),
            t.rollouts.len(),
            t.chosen
                .map_or("none".to_owned(), |i| format!("{:.2}", t.rollouts[i].score))
        ),
        ClassicTrace::Bug2(t) => match t.mode {
            bug2::Mode::ToGoal => "along the m-line".to_owned(),
            bug2::Mode::Following => "following the boundary".to_owned(),
        },
    };
    format!("{detail}; {command}")
}

/// An arrow from `from` along `v` (world units), its head a quarter of its length.
fn arrow(dd: &mut DrawData, from: Vec2, v: Vec2, stroke: super::Stroke) {
    let to = from + v;
    dd.line(from, to, stroke);
    let len = v.length();
    if len > 0.0 {
        let back = -v / len * (0.25 * len);
        for a in [0.45f32, -0.45] {
            dd.line(to, to + Vec2::from_angle(a).rotate(back), stroke);
        }
    }
}

/// APF: U over the DP within r_pv (cells coloured between its minimum and its 80th
/// percentile),
/// -grad U on a coarser grid, and F_att, F_rep and F at the robot (2 R per ζ, at most 3 ζ).
fn draw_apf(f: &Frame, t: &apf::ApfTrace, dd: &mut DrawData) -> ([f32; 2], &'static str) {
    let d = f.d;
    let radius = f.world.robot.radius;
    let field = apf::Field::new(&f.world.planner, radius, d.scan.gamma);
    let r = d.virtual_radius;
    // Inside the DP within r_pv: where the robot sensed free space.
    let offsets = crate::sensing::dp_offsets(&d.scan.ranges, d.scan.theta0);
    let sensed = |c: Vec2| {
        let off = c - d.position;
        off.length() <= r
            && crate::sensing::dp_contains(&offsets, d.scan.theta0, off, off.y.atan2(off.x))
    };
    let n = 40;
    let cell = 2.0 * r / n as f32;
    let mut cells = Vec::new();
    for i in 0..n {
        for j in 0..n {
            let c =
                d.position + Vec2::new(-r + (i as f32 + 0.5) * cell, -r + (j as f32 + 0.5) * cell);
            if sensed(c) {
                cells.push((c, field.potential(c, d.goal, &d.obstacle_points)));
            }
        }
    }
    let mut values: Vec<f32> = cells.iter().map(|(_, u)| *u).collect();
    values.sort_by(f32::total_cmp);
    let lo = values.first().copied().unwrap_or(0.0);
    let hi = values
        .get(values.len() * 4 / 5)
        .copied()
        .unwrap_or(lo + 1.0)
        .max(lo + 1e-3);
    for (c, u) in &cells {
        let mut color = colormap(((u - lo) / (hi - lo)).clamp(0.0, 1.0));
        color[3] = 0.55;
        dd.rect(
            *c - Vec2::splat(0.5 * cell),
            *c + Vec2::splat(0.5 * cell),
            color,
            None,
        );
    }
    // -grad U, one arrow per coarse cell, of a fixed length.
    let st = f.styles;
    let mut thin = st.apf_force;
    thin.width_px = 0.9 * f.k;
    thin.color[3] = 0.6;
    let coarse = 9;
    let step = 2.0 * r / coarse as f32;
    for i in 0..coarse {
        for j in 0..coarse {
            let c =
                d.position + Vec2::new(-r + (i as f32 + 0.5) * step, -r + (j as f32 + 0.5) * step);
            if !sensed(c) {
                continue;
            }
            let (a, rep) = field.forces(c, d.goal, &d.obstacle_points);
            let dir = (a + rep).normalize_or_zero();
            arrow(dd, c - dir * 0.3 * step, dir * 0.6 * step, thin);
        }
    }
    let scale = |v: Vec2| {
        let len = v.length() / field.zeta;
        v.normalize_or_zero() * 2.0 * radius * len.min(3.0)
    };
    arrow(dd, d.position, scale(t.attraction), st.apf_attraction);
    arrow(dd, d.position, scale(t.repulsion), st.apf_repulsion);
    arrow(dd, d.position, scale(t.force), st.apf_force);
    if f.step.stalled || f.step.command.is_none() {
        let m = st.local_minimum;
        dd.marker(d.position, m.shape, m.size, m.color, m.outline);
    }
    ([lo, hi], "U = U_att + U_rep")
}

/// VFH: one wedge per sector from 1.2 R out by its density (to r_pv at 1), free or blocked,
/// the threshold τ as a circle on that scale, the goal's direction and the steering.
fn draw_vfh(f: &Frame, t: &vfh::VfhTrace, dd: &mut DrawData) {
    let d = f.d;
    let st = f.styles;
    let inner = 1.2 * f.world.robot.radius;
    let outer = d.virtual_radius.max(inner * 1.5);
    let at = |density: f32| inner + (outer - inner) * density.clamp(0.0, 1.0);
    for (k, h) in t.density.iter().enumerate() {
        let (a0, a1) = (k as f32 * t.sector, (k + 1) as f32 * t.sector);
        let r = at(h.max(0.02));
        let style = if *h < t.threshold {
            st.vfh_free
        } else {
            st.vfh_blocked
        };
        let pts = [
            d.position + Vec2::from_angle(a0) * inner,
            d.position + Vec2::from_angle(a0) * r,
            d.position + Vec2::from_angle(a1) * r,
            d.position + Vec2::from_angle(a1) * inner,
        ];
        dd.polygon(&pts, style.fill, style.outline);
    }
    dd.ring(d.position, Radius::World(at(t.threshold)), st.vfh_threshold);
    let goal_dir = (d.goal - d.position).normalize_or_zero();
    dd.line(d.position, d.position + goal_dir * outer, st.goal_direction);
    if let Some(a) = t.steer {
        arrow(dd, d.position, Vec2::from_angle(a) * outer, st.steer);
    }
}

/// DWA: every rollout over the horizon from the robot, the admissible ones coloured by G (the
/// colour bar's range), the rest grey, the chosen one on top.
fn draw_dwa(f: &Frame, t: &dwa::DwaTrace, dd: &mut DrawData) -> Option<([f32; 2], &'static str)> {
    let d = f.d;
    let st = f.styles;
    let (mut lo, mut hi) = (f32::INFINITY, f32::NEG_INFINITY);
    for r in t.rollouts.iter().filter(|r| r.score.is_finite()) {
        lo = lo.min(r.score);
        hi = hi.max(r.score);
    }
    if hi - lo < 1e-6 {
        hi = lo + 1.0;
    }
    for (i, r) in t.rollouts.iter().enumerate() {
        if !r.score.is_finite() {
            dd.polyline(&t.arc(i, d.position, d.heading, 12), st.dwa_inadmissible);
        }
    }
    for (i, r) in t.rollouts.iter().enumerate() {
        if r.score.is_finite() {
            let mut s = st.dwa_rollout;
            s.color = colormap((r.score - lo) / (hi - lo));
            dd.polyline(&t.arc(i, d.position, d.heading, 12), s);
        }
    }
    if let Some(i) = t.chosen {
        dd.polyline(&t.arc(i, d.position, d.heading, 24), st.steer);
    }
    draw_window(f, t, [lo, hi], dd);
    lo.is_finite()
        .then_some(([lo, hi], "G = a heading + b dist + g velocity"))
}

/// DWA's velocity space as an inset in the plot's top-left corner: w across, v up, round the
/// dynamic window (dashed; the inset spans it and as much again, within the limits v in
/// [0, V] and |w| <= w_max, drawn solid where they show), each sampled pair coloured by G
/// like its arc (grey: not admissible), the chosen one ringed.
fn draw_window(f: &Frame, t: &dwa::DwaTrace, [lo, hi]: [f32; 2], dd: &mut DrawData) {
    let (k, cam) = (f.k, f.camera);
    let (v_max, w_max) = (t.limits.0.max(1e-6), t.limits.1.max(1e-6));
    let [v_lo, v_hi, w_lo, w_hi] = t.window;
    // The span shown: the window and half its size again on each side, within the limits.
    let (dv, dw) = (
        (v_hi - v_lo).max(0.05 * v_max),
        (w_hi - w_lo).max(0.05 * w_max),
    );
    let (v0, v1) = ((v_lo - 0.5 * dv).max(0.0), (v_hi + 0.5 * dv).min(v_max));
    let (w0, w1) = ((w_lo - 0.5 * dw).max(-w_max), (w_hi + 0.5 * dw).min(w_max));
    let size = Vec2::new(150.0, 110.0) * k;
    let top_left = f.corner + Vec2::new(8.0, 8.0) * k + Vec2::new(0.0, f.font * 1.3);
    // Screen px to world, and a (w, v) pair to screen px.
    let world = |px: Vec2| cam.screen_to_world(px);
    let at = |w: f32, v: f32| {
        top_left
            + Vec2::new(
                (w - w0) / (w1 - w0).max(1e-9) * size.x,
                (1.0 - (v - v0) / (v1 - v0).max(1e-9)) * size.y,
            )
    };
    let rect = |a: Vec2, b: Vec2| {
        let (p, q) = (world(a), world(b));
        (p.min(q), p.max(q))
    };
    let (bg_lo, bg_hi) = rect(top_left, top_left + size);
    let frame = super::Stroke::solid(1.0 * k, super::style::INK);
    dd.rect(bg_lo, bg_hi, [1.0, 1.0, 1.0, 0.92], Some(frame));
    let corners = [
        world(at(w_lo, v_lo)),
        world(at(w_hi, v_lo)),
        world(at(w_hi, v_hi)),
        world(at(w_lo, v_hi)),
    ];
    dd.closed_polyline(&corners, f.styles.vfh_threshold);
    let span = (hi - lo).max(1e-6);
    for (i, r) in t.rollouts.iter().enumerate() {
        let p = world(at(r.command.w, r.command.v));
        let color = if r.score.is_finite() {
            colormap((r.score - lo) / span)
        } else {
            [0.6, 0.6, 0.6, 0.8]
        };
        dd.marker(p, super::MarkerShape::Circle, 5.0 * k, color, None);
        if t.chosen == Some(i) {
            let m = f.styles.steer;
            dd.ring(p, Radius::Px(5.0 * k), m);
        }
    }
    dd.label(
        super::LabelPos::Screen(top_left - Vec2::new(0.0, 2.0 * k)),
        format!(
            "dynamic window: v {:.2} to {:.2} (up), w {:.2} to {:.2}",
            v_lo, v_hi, w_lo, w_hi
        ),
        f.font * 0.8,
        super::style::INK,
        super::Anchor::LeftBottom,
    );
}

/// Bug2: the m-line, H and the leave point, and the boundary point followed (with the line
/// to it).
fn draw_bug2(f: &Frame, t: &bug2::Bug2Trace, dd: &mut DrawData) {
    let st = f.styles;
    dd.line(t.m_line.0, t.m_line.1, st.m_line);
    if let Some(w) = t.wall {
        dd.line(f.d.position, w, st.goal_direction);
        let m = st.followed;
        dd.marker(w, m.shape, m.size, m.color, m.outline);
    }
    for (p, m) in [(t.hit, st.hit_point), (t.leave, st.leave_point)] {
        if let Some(p) = p {
            dd.marker(p, m.shape, m.size, m.color, m.outline);
        }
    }
}
