//! Side panels: tools and layers, the inspector, the parameters, the shortcut overlay.

use egui::{Color32, RichText};

use super::view::fmt_f;
use super::{DpnaApp, FrameMode, Tool, actions};
use crate::planner::PlannerKind;
use crate::render::scene::{Layer, Layers};

use crate::world::params::{self, Field, Param, Parameters, Reader, Section};

fn layer_label(l: Layer) -> &'static str {
    match l {
        Layer::Grid => "Grid and axes",
        Layer::Obstacles => "Obstacles",
        Layer::Moving => "Moving obstacles",
        Layer::Robot => "Robot",
        Layer::Rays => "Scan rays (K)",
        Layer::Dp => "Delimiting polygon DP",
        Layer::VirtualPolygon => "Virtual polygon r_pv",
        Layer::ObstaclePoints => "Obstacle points u^O",
        Layer::SearchDisk => "Search disk r_d",
        Layer::Candidates => "Candidates (F)",
        Layer::Objective => "Local objective u_lo",
        Layer::History => "Earlier positions",
        Layer::Memory => "Memory: map and route",
        Layer::Waypoints => "Waypoints u_R",
        Layer::Reference => "SMC reference",
        Layer::Trajectory => "Tracked trajectory",
        Layer::Endpoints => "Start and goal",
        Layer::Field => "Evaluation field F(x,y)",
        Layer::Planner => "Classic planner's internals",
        Layer::Ghost => "Previous run (compare)",
        Layer::Legend => "Legend",
    }
}

/// Left panel: planner choice, tools, layers.
pub(super) fn tools_panel(app: &mut DpnaApp, ui: &mut egui::Ui) {
    ui.heading("Planner");
    let mut k = app.planner;
    ui.horizontal(|ui| {
        ui.selectable_value(&mut k, PlannerKind::Dpna, "DPNA")
            .on_hover_text("The paper's planner: the candidate of least F (D: next planner)");
        ui.selectable_value(&mut k, PlannerKind::DpnaGa, "DPNA-GA")
            .on_hover_text("Baseline of ref. [17]: a genetic algorithm searches the r_d disk (D)");
    });
    ui.horizontal(|ui| {
        let classics = [
            (
                PlannerKind::Apf,
                "Artificial potential field (Khatib 1986): follow -grad U",
            ),
            (
                PlannerKind::Vfh,
                "Vector field histogram (Borenstein & Koren 1991): steer into a valley",
            ),
            (
                PlannerKind::Dwa,
                "Dynamic window approach (Fox et al. 1997): the best reachable (v, w)",
            ),
            (
                PlannerKind::Bug2,
                "Bug2 (Lumelsky & Stepanov 1987): the m-line, then the boundary",
            ),
        ];
        for (kind, help) in classics {
            ui.selectable_value(&mut k, kind, kind.label())
                .on_hover_text(format!("{help}; one displacement per control period (D)"));
        }
    });
    app.set_planner(k);
    ui.separator();
    ui.heading("Tools");
    egui::Grid::new("tools_grid")
        .num_columns(2)
        .spacing([4.0, 4.0])
        .show(ui, |ui| {
            for (i, t) in Tool::ALL.iter().enumerate() {
                let r = ui
                    .selectable_label(app.tool == *t, t.label())
                    .on_hover_text(format!("{:?} tool ({})", t, actions::tool_key(*t)));
                if r.clicked() {
                    app.tool = *t;
                    app.polygon.clear();
                }
                if i % 2 == 1 {
                    ui.end_row();
                }
            }
        });
    if app.tool == Tool::Polygon {
        ui.small("Click corners; Enter or double-click closes.");
    }
    ui.horizontal(|ui| {
        if ui
            .add_enabled(app.history.can_undo(), egui::Button::new("Undo"))
            .clicked()
        {
            app.undo();
        }
        if ui
            .add_enabled(app.history.can_redo(), egui::Button::new("Redo"))
            .clicked()
        {
            app.redo();
        }
        if ui.button("Fit").on_hover_text("Fit view (F)").clicked() {
            app.fit_request = true;
        }
    });
    ui.separator();
    ui.heading("Layers");
    ui.horizontal(|ui| {
        if ui.small_button("all").clicked() {
            app.layers = Layers::all();
        }
        if ui.small_button("planning").clicked() {
            app.layers = Layers::displacement_default();
        }
        if ui.small_button("motion").clicked() {
            app.layers = Layers::motion_default();
        }
    });
    for l in Layer::ALL {
        let mut on = app.layers.has(l);
        // WebGL2 has no storage buffers, which the field's shader reads.
        let drawable = l != Layer::Field || app.field_drawn;
        let hover = if drawable {
            format!("--layers name: {}", l.name())
        } else {
            "the field needs WebGPU (this browser draws with WebGL2); the desktop app and \
             `dpna render` draw it"
                .to_owned()
        };
        if ui
            .add_enabled(drawable, egui::Checkbox::new(&mut on, layer_label(l)))
            .on_hover_text(hover.clone())
            .on_disabled_hover_text(hover)
            .changed()
        {
            app.layers = if on {
                app.layers.with(l)
            } else {
                app.layers.without(l)
            };
        }
    }
}

/// Right panel, Inspector tab: the displacement's figures and the best candidates.
/// The inspector of a classic planner's period: what it sensed, computed and commanded.
fn classic_inspector(
    ui: &mut egui::Ui,
    planner: PlannerKind,
    d: &crate::planner::Displacement,
    step: &crate::planner::classic::ClassicStep,
    show_timings: bool,
) {
    ui.heading(format!("{} period m = {}", planner.label(), d.index));
    egui::Grid::new("classic_grid")
        .num_columns(2)
        .show(ui, |ui| {
            let mut row = |k: &str, v: String| {
                ui.label(k);
                ui.monospace(v);
                ui.end_row();
            };
            row("t", format!("{:.2} s", d.time));
            row("u_R", format!("({:.2}, {:.2})", d.position.x, d.position.y));
            row("heading α", format!("{:.1}°", d.heading.to_degrees()));
            row("goal", format!("({:.2}, {:.2})", d.goal.x, d.goal.y));
            row("K (rays)", d.scan.ranges.len().to_string());
            row("L (obstacle points)", d.obstacle_points.len().to_string());
            match step.command {
                Some(c) => {
                    row("v", format!("{:.3} units/s", c.v));
                    row("w", format!("{:.3} rad/s", c.w));
                }
                None => row("command", "none (stuck)".to_owned()),
            }
            row("motion", format!("{:?}", d.motion_end));
            if show_timings {
                row("planning", format!("{:.3} ms", d.planning_time_s * 1e3));
            }
        });
    ui.add_space(6.0);
    ui.label(crate::render::classic::summary(step));
}

/// Predict mode's part of the inspector: the prompt while the choice is hidden (true: show
/// nothing else), else the guess at this displacement against the choice, and the score.
fn predict_section(app: &DpnaApp, ui: &mut egui::Ui) -> bool {
    let Some(p) = &app.predict else {
        return false;
    };
    let m = app.timeline.displacement;
    if app.predict_hides() {
        ui.heading(format!("Predict: displacement m = {m}"));
        ui.label(
            "Where will the robot go next? Click the point you think the planner chooses as              u_lo(m); its candidates and F are hidden until you do.",
        );
        ui.label(p.summary());
        return true;
    }
    if let Some(g) = p.at(m) {
        ui.label(RichText::new("Your prediction").strong());
        ui.label(format!(
            "{} candidate #{} ranks {} of {} by F.",
            if g.hit { "Hit:" } else { "Your point's" },
            g.candidate,
            g.rank,
            g.of
        ));
        ui.label(&g.why);
        ui.label(p.summary());
        ui.separator();
    }
    false
}

pub(super) fn inspector(app: &mut DpnaApp, ui: &mut egui::Ui) {
    if predict_section(app, ui) {
        return;
    }
    let Some(d) = app.run.displacements.get(app.timeline.displacement) else {
        ui.label("No displacement.");
        return;
    };
    let w = &app.run.world;
    let show_timings = app.show_timings;
    if let Some(step) = &d.classic {
        classic_inspector(ui, app.run.planner, d, step, show_timings);
        return;
    }
    ui.heading(format!("Displacement m = {}", d.index));
    egui::Grid::new("disp_grid")
        .num_columns(2)
        .striped(false)
        .show(ui, |ui| {
            let mut row = |k: &str, v: String| {
                ui.label(k);
                ui.monospace(v);
                ui.end_row();
            };
            row("t", format!("{:.2} s", d.time));
            row("u_R", format!("({:.2}, {:.2})", d.position.x, d.position.y));
            row("goal", format!("({:.2}, {:.2})", d.goal.x, d.goal.y));
            row(
                "K = n·q",
                format!(
                    "{} = {}·{}",
                    d.scan.ranges.len(),
                    w.planner.sensors,
                    w.planner.rotations
                ),
            );
            row("L (obstacle points)", d.obstacle_points.len().to_string());
            row("N (candidates)", d.candidates.len().to_string());
            row("r_pv = d_max(1-ε)", format!("{:.3}", d.virtual_radius));
            row("r_d", format!("{:.3}", d.search_radius));
            if d.escape_steps > 0 {
                row("escape growths", d.escape_steps.to_string());
            }
            row(
                "B = ∞ candidates",
                d.candidates
                    .iter()
                    .filter(|c| !c.terms.b.is_finite())
                    .count()
                    .to_string(),
            );
            row("motion", format!("{:?}", d.motion_end));
            // Continuous motion plans on the move: where the scan was taken.
            if let Some(p) = d.planned_from {
                row(
                    "planned on the move at",
                    format!("({:.2}, {:.2})", p.x, p.y),
                );
            }
            if show_timings {
                row("planning", format!("{:.3} ms", d.planning_time_s * 1e3));
            }
        });
    ui.add_space(6.0);
    match d.chosen_candidate() {
        Some(c) => {
            ui.label(RichText::new("Chosen local objective u_lo").strong());
            terms_grid(ui, "chosen_terms", c.point, &c.terms);
            // What decided it, against the candidate that would have won but for that.
            let (other, by) = crate::planner::decision(d);
            ui.add_space(4.0);
            ui.label(RichText::new(format!("Decided by {}", by.label())).strong());
            if let Some(i) = other {
                compare_grid(ui, i, &c.terms, &d.candidates[i]);
            }
        }
        None => {
            ui.label("No objective chosen (goal reached or stuck).");
        }
    }
    if let Some(c) = app.selected_candidate.and_then(|i| d.candidates.get(i)) {
        ui.add_space(6.0);
        ui.label(
            RichText::new(format!(
                "Selected candidate #{}",
                app.selected_candidate.unwrap_or(0)
            ))
            .strong(),
        );
        terms_grid(ui, "sel_terms", c.point, &c.terms);
    }
    ui.add_space(6.0);
    ui.label(RichText::new("Best 10 candidates by F").strong());
    if app.timeline.mode == FrameMode::Time {
        ui.small("(pause and step to a displacement to pick candidates in the view)");
    }
    let mut best: Vec<usize> = (0..d.candidates.len()).collect();
    best.sort_by(|a, b| {
        d.candidates[*a]
            .terms
            .f
            .total_cmp(&d.candidates[*b].terms.f)
    });
    best.truncate(10);
    let key = |i: usize, col: usize| -> f32 {
        let t = &d.candidates[i].terms;
        match col {
            0 => i as f32,
            1 => t.f,
            2 => t.attraction(),
            3 => t.repulsion,
            4 => t.revisit,
            _ => t.b,
        }
    };
    let (col, asc) = app.sort;
    best.sort_by(|a, b| {
        let o = key(*a, col).total_cmp(&key(*b, col));
        if asc { o } else { o.reverse() }
    });
    let mut new_sort = app.sort;
    let mut select = None;
    egui::Grid::new("cand_table")
        .num_columns(6)
        .striped(false)
        .min_col_width(40.0)
        .show(ui, |ui| {
            // F's attraction: d_route while the leg routes through the map.
            let attraction = if d.routed { "d_route" } else { "d^of" };
            for (i, h) in ["#", "F", attraction, "α/d^O", "α·C", "B"]
                .iter()
                .enumerate()
            {
                let arrow = if col == i {
                    if asc { " ^" } else { " v" }
                } else {
                    ""
                };
                if ui
                    .button(RichText::new(format!("{h}{arrow}")).strong())
                    .on_hover_text("Sort by this column")
                    .clicked()
                {
                    new_sort = if col == i { (i, !asc) } else { (i, true) };
                }
            }
            ui.end_row();
            for i in best {
                let t = &d.candidates[i].terms;
                let chosen = d.chosen == Some(i);
                let text = if chosen {
                    format!("{i}*")
                } else {
                    i.to_string()
                };
                if ui
                    .selectable_label(app.selected_candidate == Some(i), text)
                    .clicked()
                {
                    select = Some(i);
                }
                ui.monospace(fmt_f(t.f));
                ui.monospace(format!("{:.3}", t.attraction()));
                ui.monospace(format!("{:.3}", t.repulsion));
                ui.monospace(format!("{:.3}", t.revisit));
                ui.monospace(fmt_f(t.b));
                ui.end_row();
            }
        });
    app.sort = new_sort;
    if select.is_some() {
        app.selected_candidate = select;
    }
}

fn terms_grid(ui: &mut egui::Ui, id: &str, p: glam::Vec2, t: &crate::planner::Terms) {
    egui::Grid::new(id)
        .num_columns(2)
        .striped(false)
        .show(ui, |ui| {
            let mut row = |k: &str, v: String| {
                ui.label(k);
                ui.monospace(v);
                ui.end_row();
            };
            row("point", format!("({:.3}, {:.3})", p.x, p.y));
            row("F (eq. 9)", fmt_f(t.f));
            row("d^of, to goal (eq. 10)", format!("{:.3}", t.d_of));
            if let Some(r) = t.route() {
                row("d_route, through the map", format!("{r:.3}"));
            }
            row("d^O, to u^O (eq. 11)", fmt_f(t.d_o));
            row("α/d^O", format!("{:.3}", t.repulsion));
            // F adds an inverse length to a length: how the two compare depends on the
            // world's unit (the Teach tab's "Units in F", README).
            if t.attraction() > 0.0 {
                let share = 100.0 * t.repulsion / t.attraction();
                row("repulsion : attraction", format!("{share:.2} %"));
            }
            row("α·C (eq. 14)", format!("{:.3}", t.revisit));
            row("B (eq. 13)", fmt_f(t.b));
            row("visits", t.visits.to_string());
        });
}

/// The chosen point's terms beside candidate `i`'s (`other`), row by row.
fn compare_grid(
    ui: &mut egui::Ui,
    i: usize,
    chosen: &crate::planner::Terms,
    other: &crate::planner::Candidate,
) {
    let o = &other.terms;
    egui::Grid::new("decision_terms")
        .num_columns(3)
        .striped(false)
        .show(ui, |ui| {
            ui.label("");
            ui.label("u_lo");
            ui.label(format!("#{i}"));
            ui.end_row();
            let mut row = |k: &str, a: String, b: String| {
                ui.label(k);
                ui.monospace(a);
                ui.monospace(b);
                ui.end_row();
            };
            row(
                "point",
                String::new(),
                format!("({:.2}, {:.2})", other.point.x, other.point.y),
            );
            row("F", fmt_f(chosen.f), fmt_f(o.f));
            row(
                "attraction",
                format!("{:.3}", chosen.attraction()),
                format!("{:.3}", o.attraction()),
            );
            row(
                "α/d^O",
                format!("{:.3}", chosen.repulsion),
                format!("{:.3}", o.repulsion),
            );
            row(
                "α·C (visits)",
                format!("{:.2} ({})", chosen.revisit, chosen.visits),
                format!("{:.2} ({})", o.revisit, o.visits),
            );
            row("B", fmt_f(chosen.b), fmt_f(o.b));
        });
}

/// One row of the Parameters panel: the symbol, the label and a widget for `spec`'s value,
/// held to the range validation accepts (narrowed by its coupling, given the other values).
/// Returns whether the value changed.
fn param_row(ui: &mut egui::Ui, spec: &Param, params: &mut Parameters) -> bool {
    let range = spec.range_in(params);
    let tip = if spec.unit.is_empty() {
        format!("{} ({}: {})", spec.help, spec.key, range.interval())
    } else {
        format!(
            "{} ({}, {}: {})",
            spec.help,
            spec.key,
            spec.unit,
            range.interval()
        )
    };
    ui.label(RichText::new(spec.symbol).strong().monospace())
        .on_hover_text(&tip);
    let name = ui.label(spec.label).on_hover_text(&tip).id;
    let (lo, hi) = (range.lowest(), range.max.max(range.lowest()));
    let changed = match (spec.field)(params) {
        Field::Real(v) => real_widget(ui, v, (lo, hi), spec.step, spec.unit, name),
        Field::OptionalReal(v) => {
            let mut set = v.is_some();
            let toggled = ui
                .checkbox(&mut set, "")
                .labelled_by(name)
                .on_hover_text("Unticked: the default")
                .changed();
            if toggled {
                *v = set.then_some(lo.max(0.0) as f32);
            }
            let edited = match v {
                Some(x) => real_widget(ui, x, (lo, hi), spec.step, spec.unit, name),
                None => false,
            };
            toggled || edited
        }
        Field::Count(v) => {
            let (lo, hi) = (lo.ceil() as u32, hi.floor() as u32);
            let r = ui.add(
                egui::DragValue::new(v)
                    .range(lo..=hi)
                    .speed(spec.step)
                    .update_while_editing(false),
            );
            *v = (*v).clamp(lo, hi.max(lo));
            r.labelled_by(name).on_hover_text(&tip).changed()
        }
        Field::Seed(v) => {
            let r = ui.add(egui::DragValue::new(v).update_while_editing(false));
            r.labelled_by(name).on_hover_text(&tip).changed()
        }
        Field::Choice(mut c) => {
            let before = c.index();
            let mut index = before;
            let names = c.names();
            egui::ComboBox::from_id_salt(spec.key)
                .selected_text(c.name())
                .show_ui(ui, |ui| {
                    for (i, n) in names.iter().enumerate() {
                        ui.selectable_value(&mut index, i, *n);
                    }
                })
                .response
                .labelled_by(name)
                .on_hover_text(&tip);
            c.set_index(index);
            index != before
        }
    };
    ui.end_row();
    changed
}

/// A real parameter's field, held to `range`, its unit beside the number. A typed number is
/// applied when the user presses Enter or leaves the field (one replan, one undo step), not
/// at every keystroke (typing 20 would store 2 first).
fn real_widget(
    ui: &mut egui::Ui,
    v: &mut f32,
    (lo, hi): (f64, f64),
    step: f64,
    unit: &str,
    name: egui::Id,
) -> bool {
    let (lo, hi) = (lo as f32, hi as f32);
    let mut field = egui::DragValue::new(v)
        .range(lo..=hi)
        .speed(step)
        .max_decimals(4)
        .update_while_editing(false);
    if !unit.is_empty() {
        field = field.suffix(format!(" {unit}"));
    }
    let r = ui.add(field);
    *v = v.clamp(lo, hi);
    r.labelled_by(name).changed()
}

/// One heading and grid of the Parameters panel: the table's rows of `section` read by `reader`.
fn param_grid(
    ui: &mut egui::Ui,
    heading: &str,
    section: Section,
    readers: &[Reader],
    params: &mut Parameters,
) -> bool {
    ui.heading(heading);
    let mut changed = false;
    egui::Grid::new(heading)
        .num_columns(3)
        .striped(false)
        .show(ui, |ui| {
            for spec in params::of(section).filter(|p| readers.contains(&p.reader)) {
                changed |= param_row(ui, spec, params);
            }
        });
    ui.add_space(6.0);
    changed
}

/// Right panel, Parameters tab: every planner, controller and robot value of
/// [`params::PARAMS`], held to the ranges a world file accepts; any change replans at once.
pub(super) fn parameters(app: &mut DpnaApp, ui: &mut egui::Ui) {
    // The world's own values (as opened), not the table's defaults, which are the Khepera's
    // in cm: a world in m or mm would get nonsense.
    let opened = app.opened_parameters;
    let reset = ui
        .add_enabled(
            app.world.parameters() != opened,
            egui::Button::new("Reset to the world's values"),
        )
        .on_hover_text(
            "Every parameter back to what the world had when it was opened (one undo step)",
        )
        .clicked();
    if reset {
        let mut w = app.world.clone();
        w.set_parameters(opened);
        app.end_edit();
        app.apply_edit(w, None);
    }
    ui.add_space(4.0);
    let mut p = app.world.parameters();
    let mut changed = param_grid(
        ui,
        "Planner (DPNA)",
        Section::Planner,
        &[Reader::All],
        &mut p,
    );
    if app.planner == PlannerKind::DpnaGa {
        changed |= param_grid(ui, "DPNA-GA", Section::Planner, &[Reader::Ga], &mut p);
    }
    if app.planner.classic().is_some() {
        let own = [Reader::Apf, Reader::Vfh, Reader::Dwa, Reader::Bug2]
            .into_iter()
            .find(|r| r.reads_for(app.planner))
            .unwrap_or(Reader::Classic);
        changed |= param_grid(
            ui,
            app.planner.label(),
            Section::Planner,
            &[Reader::Classic, own],
            &mut p,
        );
    }
    changed |= param_grid(
        ui,
        "Sliding mode controller",
        Section::Controller,
        &[Reader::All],
        &mut p,
    );
    for warning in p.controller.loop_warnings() {
        ui.colored_label(
            egui::Color32::from_rgb(230, 160, 40),
            format!("Warning: {warning}"),
        );
    }
    changed |= param_grid(
        ui,
        "Robot (Khepera II)",
        Section::Robot,
        &[Reader::All],
        &mut p,
    );
    changed |= param_grid(
        ui,
        "Sensor noise (beyond the paper)",
        Section::Sensing,
        &[Reader::All],
        &mut p,
    );
    if changed {
        let mut w = app.world.clone();
        w.set_parameters(p);
        app.apply_edit(w, Some("params"));
    }
    if !ui.input(|i| i.pointer.any_down()) && app.history.coalescing() == Some("params") {
        app.end_edit();
    }
}

/// The shortcut overlay (F1 or ?).
pub(super) fn help_overlay(app: &mut DpnaApp, ctx: &egui::Context) {
    let mut open = true;
    egui::Window::new("Keyboard shortcuts")
        .open(&mut open)
        .collapsible(false)
        .resizable(false)
        .anchor(egui::Align2::CENTER_CENTER, [0.0, 0.0])
        .show(ctx, |ui| {
            egui::Grid::new("keys")
                .num_columns(2)
                .striped(false)
                .show(ui, |ui| {
                    let keyed = actions::ACTIONS
                        .iter()
                        .filter(|a| !a.keys.is_empty())
                        .map(|a| (actions::shortcuts_text(a), a.label));
                    let gestures = actions::GESTURES.iter().map(|(k, w)| (k.to_string(), *w));
                    for (keys, what) in keyed.chain(gestures) {
                        ui.label(
                            RichText::new(keys)
                                .monospace()
                                .color(Color32::from_rgb(30, 90, 180)),
                        );
                        ui.label(what);
                        ui.end_row();
                    }
                });
        });
    if !open {
        app.show_help = false;
    }
}
