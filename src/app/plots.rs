//! Time plots of the tracked run ([`crate::curves::time_plots`]: the paper's Figs. 13 and 15,
//! the sliding surfaces, V = y_e^2/2, speeds and headings), with a cursor at the timeline's
//! time, shared with it: a click in a plot moves the timeline there. A plot's title names
//! its quantities and units on hover. A row of toggles picks which plots share the panel.

use egui_plot::{Legend, Line, Plot, VLine};

use super::DpnaApp;
use crate::curves::{decimate, time_plots};

/// At most about this many points per curve (a plot is a few hundred pixels wide).
const MAX_POINTS: usize = 200;

/// The plots a new user sees: errors, surfaces, speeds and coordinates.
pub(super) fn default_shown() -> Vec<String> {
    ["errors", "surfaces", "speeds", "coordinates"]
        .map(str::to_owned)
        .to_vec()
}

/// The plots panel: the toggles, then the plots picked, side by side.
pub(super) fn plots(app: &mut DpnaApp, ui: &mut egui::Ui) {
    let all = time_plots(&app.run.world);
    ui.horizontal(|ui| {
        ui.label(egui::RichText::new("plots:").small());
        for plot in &all {
            let on = app.plots_shown.iter().any(|id| id == plot.id);
            if ui
                .selectable_label(on, egui::RichText::new(plot.id).small())
                .on_hover_text(plot.title)
                .clicked()
            {
                if on {
                    app.plots_shown.retain(|id| id != plot.id);
                } else {
                    app.plots_shown.push(plot.id.to_owned());
                }
            }
        }
    });
    let shown: Vec<_> = all
        .iter()
        .filter(|p| app.plots_shown.iter().any(|id| id == p.id))
        .collect();
    if shown.is_empty() {
        ui.weak("No plot picked: click a name above.");
        return;
    }
    let t = app.timeline.time;
    let mut seek = None;
    let run = &app.run;
    let link = egui::Id::unique("plots_x");
    let w = (ui.available_width() - 8.0 * shown.len() as f32) / shown.len() as f32;
    let h = (ui.available_height() - 20.0).max(60.0);
    ui.horizontal(|ui| {
        for plot in shown {
            ui.vertical(|ui| {
                ui.label(egui::RichText::new(plot.title).small().strong())
                    .on_hover_text(&plot.y_label);
                let shown = Plot::new(plot.id)
                    .width(w)
                    .height(h)
                    .legend(Legend::default())
                    // No filled background: egui fills cost a lot on a software rasterizer.
                    .show_background(false)
                    .link_axis(link, [true, false])
                    .x_axis_label("t [s]")
                    .show(ui, |p| {
                        for &q in &plot.curves {
                            let points =
                                decimate(&run.trajectory, |s| q.of(s, &run.world), MAX_POINTS);
                            p.line(Line::new(q.label(), points));
                        }
                        // The time cursor: the unnamed vertical line (not in the legend).
                        p.vline(VLine::new("", t));
                        p.pointer_coordinate()
                    });
                // A click (not a drag) moves the timeline to its time.
                if shown.response.clicked() {
                    seek = shown.inner.map(|c| c.x);
                }
            });
        }
    });
    if let Some(t) = seek {
        let t = t.clamp(0.0, app.run.duration());
        app.timeline.playing = false;
        app.timeline.seek(&app.run, t);
    }
}
