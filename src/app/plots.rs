//! Time plots of the tracked run (the paper's Figs. 13 and 15), with a cursor at the
//! timeline's time.

use egui_plot::{Legend, Line, Plot, PlotPoints, VLine};

use super::DpnaApp;
use crate::sim::TrackSample;

/// At most about this many points per curve (a plot is a few hundred pixels wide).
const MAX_POINTS: usize = 200;

/// `f` over the run, decimated to about [`MAX_POINTS`]: each bucket of samples gives its
/// minimum and its maximum, in time order, so short spikes (the tracking error when a new
/// local objective starts) stay visible.
fn series(samples: &[TrackSample], f: impl Fn(&TrackSample) -> f64) -> PlotPoints<'static> {
    let buckets = MAX_POINTS / 2;
    if samples.len() <= MAX_POINTS {
        return samples.iter().map(|s| [s.t, f(s)]).collect();
    }
    let size = samples.len().div_ceil(buckets);
    let mut out = Vec::with_capacity(2 * buckets);
    for chunk in samples.chunks(size) {
        let (mut lo, mut hi) = (0, 0);
        for (i, s) in chunk.iter().enumerate() {
            if f(s) < f(&chunk[lo]) {
                lo = i;
            }
            if f(s) > f(&chunk[hi]) {
                hi = i;
            }
        }
        for i in [lo.min(hi), lo.max(hi)] {
            out.push([chunk[i].t, f(&chunk[i])]);
        }
    }
    out.into()
}

/// The plots panel: tracking errors, velocities, coordinates.
pub(super) fn plots(app: &DpnaApp, ui: &mut egui::Ui) {
    let tr = &app.run.trajectory;
    let t = app.timeline.time;
    let link = egui::Id::unique("plots_x");
    let w = (ui.available_width() - 16.0) / 3.0;
    let h = (ui.available_height() - 20.0).max(60.0);
    // One titled plot; the time cursor is the unnamed vertical line (not in the legend).
    let plot = |ui: &mut egui::Ui,
                id: &str,
                title: &str,
                body: &mut dyn FnMut(&mut egui_plot::PlotUi<'_>)| {
        ui.vertical(|ui| {
            ui.label(egui::RichText::new(title).small().strong());
            Plot::new(id)
                .width(w)
                .height(h)
                .legend(Legend::default())
                // No filled background: egui fills cost a lot on a software rasterizer.
                .show_background(false)
                .link_axis(link, [true, false])
                .x_axis_label("t [s]")
                .show(ui, |p| {
                    body(p);
                    p.vline(VLine::new("", t));
                });
        });
    };
    ui.horizontal(|ui| {
        plot(ui, "errors", "tracking errors (Fig. 15)", &mut |p| {
            p.line(Line::new("x_e", series(tr, |s| s.control.error.x)));
            p.line(Line::new("y_e", series(tr, |s| s.control.error.y)));
            p.line(Line::new("α_e", series(tr, |s| s.control.error.alpha)));
        });
        plot(
            ui,
            "speeds",
            "speeds: v, ω and the wheels V_R, V_L",
            &mut |p| {
                p.line(Line::new("v", series(tr, |s| s.control.v)));
                p.line(Line::new("ω", series(tr, |s| s.control.w)));
                p.line(Line::new("V_R", series(tr, |s| s.control.v_right)));
                p.line(Line::new("V_L", series(tr, |s| s.control.v_left)));
            },
        );
        let moving = &app.run.world.moving_obstacles;
        plot(
            ui,
            "coords",
            "coordinates against time (Fig. 13)",
            &mut |p| {
                p.line(Line::new("robot x", series(tr, |s| s.pose.x)));
                p.line(Line::new("robot y", series(tr, |s| s.pose.y)));
                for (i, m) in moving.iter().enumerate() {
                    p.line(Line::new(
                        format!("obstacle {} x", i + 1),
                        series(tr, |s| m.position_at(s.t).x as f64),
                    ));
                    p.line(Line::new(
                        format!("obstacle {} y", i + 1),
                        series(tr, |s| m.position_at(s.t).y as f64),
                    ));
                }
            },
        );
    });
}
