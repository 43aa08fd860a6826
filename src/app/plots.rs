//! Time plots of the tracked run ([`crate::curves::time_plots`]: the paper's Figs. 13 and 15,
//! the sliding surfaces, V = y_e^2/2, speeds and headings). Each plot is a column: its title,
//! its legend (outside the data, one coloured entry per curve), then one chart per unit
//! ([`crate::curves::TimePlot::axes`]: lengths apart from angles and speeds), each with its
//! own y ticks and unit, stacked on the time axis they share. Every chart has a cursor at the
//! timeline's time; a click in one moves the timeline there. A row of toggles picks which
//! plots are shown; the pane can be resized, or popped out into a window of its own.

use egui::{Color32, RichText};
use egui_plot::{GridInput, GridMark, Line, Plot, VLine, uniform_grid_spacer};

use super::DpnaApp;
use crate::curves::{Quantity, TimePlot, decimate, time_plots};

/// At most about this many points per curve (a plot is a few hundred pixels wide).
const MAX_POINTS: usize = 200;

/// The least height of one chart (one unit's axis), points.
const MIN_CHART_HEIGHT: f32 = 48.0;

/// The width of every chart's y axis (tick labels and unit), points: the same for all, so
/// that stacked charts line their time axes up.
const Y_AXIS_WIDTH: f32 = 44.0;

/// Grid steps of 1, 2 and 5 times a power of ten, the three finest of at least `input`'s
/// base step. egui_plot's default steps are powers of ten alone, and in a chart under 100
/// points tall their labels (which need 20 points between them) often all vanish.
fn nice_steps(input: GridInput) -> [f64; 3] {
    let base = input.base_step_size.abs().max(f64::MIN_POSITIVE);
    let mut power = 10f64.powf(base.log10().floor());
    let mut steps = [0.0; 3];
    let mut n = 0;
    while n < 3 {
        for m in [1.0, 2.0, 5.0] {
            let step = m * power;
            if step >= base * (1.0 - 1e-9) && n < 3 {
                steps[n] = step;
                n += 1;
            }
        }
        power *= 10.0;
    }
    steps
}

/// A tick's label with as many decimals as its step needs (0.0005 apart: four), so that no
/// two ticks read alike.
fn tick_label(mark: GridMark, _range: &std::ops::RangeInclusive<f64>) -> String {
    let decimals = (-mark.step_size.abs().log10()).ceil().clamp(0.0, 9.0) as usize;
    let text = format!("{:.*}", decimals, mark.value);
    // No "-0.000".
    if mark.value.abs() < 0.5 * mark.step_size.abs() {
        format!("{:.*}", decimals, 0.0)
    } else {
        text
    }
}

/// The plots a new user sees: errors, surfaces, speeds and coordinates.
pub(super) fn default_shown() -> Vec<String> {
    ["errors", "surfaces", "speeds", "coordinates"]
        .map(str::to_owned)
        .to_vec()
}

/// The colour of a plot's `i`-th curve (Okabe and Ito's palette, distinct for colour-blind
/// readers), darker on the light theme.
pub(super) fn curve_colour(i: usize, dark: bool) -> Color32 {
    const ON_DARK: [[u8; 3]; 6] = [
        [86, 180, 233],
        [230, 159, 0],
        [0, 158, 115],
        [204, 121, 167],
        [240, 228, 66],
        [213, 94, 0],
    ];
    const ON_LIGHT: [[u8; 3]; 6] = [
        [0, 114, 178],
        [213, 94, 0],
        [0, 158, 115],
        [204, 121, 167],
        [230, 159, 0],
        [86, 86, 86],
    ];
    let [r, g, b] = if dark { ON_DARK } else { ON_LIGHT }[i % 6];
    Color32::from_rgb(r, g, b)
}

/// The plots pane: the toggles and the pop-out button, then the plots picked, side by side.
pub(super) fn plots(app: &mut DpnaApp, ui: &mut egui::Ui) {
    let all = time_plots(&app.run.world);
    ui.horizontal(|ui| {
        ui.label(RichText::new("plots:").small());
        for plot in &all {
            let on = app.plots_shown.iter().any(|id| id == plot.id);
            if ui
                .selectable_label(on, RichText::new(plot.id).small())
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
        ui.with_layout(egui::Layout::right_to_left(egui::Align::Center), |ui| {
            let (text, hover) = if app.plots_window {
                ("Dock", "Put the plots back in the pane under the map")
            } else {
                ("Pop out", "Show the plots in a window of their own")
            };
            if ui.small_button(text).on_hover_text(hover).clicked() {
                app.plots_window = !app.plots_window;
            }
        });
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
    let link = egui::Id::unique("plots_x");
    let w = (ui.available_width() - 8.0 * shown.len() as f32) / shown.len() as f32;
    let h = ui.available_height().max(3.0 * MIN_CHART_HEIGHT);
    ui.horizontal_top(|ui| {
        for plot in shown {
            ui.vertical(|ui| {
                ui.set_width(w);
                if let Some(x) = plot_column(app, ui, plot, t, link, w, h) {
                    seek = Some(x);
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

/// One plot: its title, its legend, and a chart per unit in `w` by `h` points; returns the
/// time clicked, if any.
fn plot_column(
    app: &DpnaApp,
    ui: &mut egui::Ui,
    plot: &TimePlot,
    t: f64,
    link: egui::Id,
    w: f32,
    h: f32,
) -> Option<f64> {
    let top = ui.cursor().top();
    ui.label(RichText::new(plot.title).small().strong())
        .on_hover_text(plot.y_label());
    let dark = ui.visuals().dark_mode;
    let colour = |q: Quantity| {
        let i = plot.curves.iter().position(|&c| c == q).unwrap_or(0);
        curve_colour(i, dark)
    };
    // The legend, outside the data: a coloured line and the curve's name.
    ui.horizontal_wrapped(|ui| {
        ui.spacing_mut().item_spacing.x = 10.0;
        for &q in &plot.curves {
            ui.horizontal(|ui| {
                ui.spacing_mut().item_spacing.x = 3.0;
                let (swatch, _) =
                    ui.allocate_exact_size(egui::vec2(14.0, 10.0), egui::Sense::hover());
                ui.painter().line_segment(
                    [swatch.left_center(), swatch.right_center()],
                    egui::Stroke::new(2.0, colour(q)),
                );
                ui.label(RichText::new(q.label()).small().color(colour(q)));
            });
        }
    });
    let axes = plot.axes();
    let spacing = ui.spacing().item_spacing.y;
    let left = h - (ui.cursor().top() - top) - spacing * axes.len() as f32;
    let chart_h = (left / axes.len() as f32).max(MIN_CHART_HEIGHT);
    let run = &app.run;
    let mut seek = None;
    for (k, axis) in axes.iter().enumerate() {
        let last = k + 1 == axes.len();
        let mut chart = Plot::new((plot.id, k))
            .width(w)
            .height(chart_h)
            // No filled background: egui fills cost a lot on a software rasterizer.
            .show_background(false)
            .link_axis(link, [true, false])
            .link_cursor(link, [true, false])
            .y_axis_label(RichText::new(&axis.symbol).small())
            .y_axis_min_width(Y_AXIS_WIDTH)
            .x_grid_spacer(uniform_grid_spacer(nice_steps))
            .y_grid_spacer(uniform_grid_spacer(nice_steps))
            .y_axis_formatter(tick_label)
            // The time ticks and label under the last chart only: the others share them.
            .show_axes([last, true]);
        if last {
            // Times are short labels: 30 points apart is room enough (egui_plot asks 60 of
            // an x axis, which hides every label of a chart 200 points wide).
            chart = chart.custom_x_axes(vec![
                egui_plot::AxisHints::new_x()
                    .label(RichText::new("t [s]").small())
                    .formatter(tick_label)
                    .label_spacing(30.0..=45.0),
            ]);
        }
        let shown = chart.show(ui, |p| {
            for &q in &axis.curves {
                let points = decimate(&run.trajectory, |s| q.of(s, &run.world), MAX_POINTS);
                p.line(Line::new(q.label(), points).color(colour(q)));
            }
            // The time cursor.
            p.vline(VLine::new("", t));
            p.pointer_coordinate()
        });
        // A click (not a drag) moves the timeline to its time.
        if shown.response.clicked() {
            seek = shown.inner.map(|c| c.x);
        }
    }
    seek
}

#[cfg(test)]
mod tests {
    use super::*;

    fn steps(base: f64) -> [f64; 3] {
        nice_steps(GridInput {
            bounds: (0.0, 1.0),
            base_step_size: base,
        })
    }

    #[test]
    fn grid_steps_go_one_two_five() {
        assert_eq!(steps(3.2), [5.0, 10.0, 20.0]);
        assert_eq!(steps(1.0), [1.0, 2.0, 5.0]);
        assert_eq!(steps(6.0), [10.0, 20.0, 50.0]);
        let small = steps(0.0013);
        for (got, want) in small.iter().zip([0.002, 0.005, 0.01]) {
            assert!((got - want).abs() < 1e-12, "{small:?}");
        }
        assert_eq!(steps(-3.2), [5.0, 10.0, 20.0], "a y axis' negative step");
    }

    #[test]
    fn tick_labels_have_the_decimals_their_step_needs() {
        let label = |value, step_size| tick_label(GridMark { value, step_size }, &(0.0..=1.0));
        assert_eq!(label(0.0005, 0.0005), "0.0005");
        assert_eq!(label(-0.001, 0.0005), "-0.0010");
        assert_eq!(label(20.0, 10.0), "20");
        assert_eq!(label(0.5, 0.5), "0.5");
        assert_eq!(label(-1e-12, 0.02), "0.00", "no minus zero");
    }
}
