//! Side panels: tools and layers, the inspector, the parameters, the shortcut overlay.

use egui::{Color32, RichText};

use super::view::fmt_f;
use super::{DpnaApp, Tool, ViewFrame};
use crate::planner::PlannerKind;
use crate::render::scene::{Layer, Layers};

use crate::world::budget::{MAX_CANDIDATES, MAX_DISPLACEMENTS, MAX_ESCAPE_GROWTH, MAX_RAYS};

/// Every keyboard shortcut, as (keys, what it does).
pub const SHORTCUTS: &[(&str, &str)] = &[
    ("← / →", "previous / next displacement"),
    ("Home / End", "first / last displacement"),
    ("Space", "play / pause the tracked motion"),
    ("F", "fit the world into the view"),
    ("Wheel", "zoom about the cursor"),
    ("Middle / right drag", "pan"),
    (
        "S H R C P B G",
        "tools: select, pan, rect, circle, polygon, start, goal",
    ),
    ("Enter / double-click", "close the polygon being drawn"),
    ("Esc", "cancel drawing, clear selection, close this"),
    ("Delete / Backspace", "remove the selected obstacle"),
    ("Ctrl+Z", "undo"),
    ("Ctrl+Shift+Z / Ctrl+Y", "redo"),
    ("Ctrl+N", "new world"),
    ("Ctrl+O", "open a world file"),
    ("Ctrl+S / Ctrl+Shift+S", "save / save as"),
    ("D", "switch planner DPNA / DPNA-GA"),
    ("L", "show / hide the plots"),
    ("F1 or ?", "this list"),
];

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
        Layer::Waypoints => "Waypoints u_R",
        Layer::Reference => "SMC reference",
        Layer::Trajectory => "Tracked trajectory",
        Layer::Endpoints => "Start and goal",
        Layer::Field => "Evaluation field F(x,y)",
        Layer::Legend => "Legend",
    }
}

/// Left panel: planner choice, tools, layers.
pub(super) fn tools_panel(app: &mut DpnaApp, ui: &mut egui::Ui) {
    ui.heading("Planner");
    let mut k = app.planner;
    ui.horizontal(|ui| {
        ui.selectable_value(&mut k, PlannerKind::Dpna, "DPNA")
            .on_hover_text("The paper's planner: the candidate of least F (D)");
        ui.selectable_value(&mut k, PlannerKind::DpnaGa, "DPNA-GA")
            .on_hover_text("Baseline of ref. [17]: a genetic algorithm searches the r_d disk (D)");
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
                    .on_hover_text(format!("{:?} tool ({})", t, t.key().name()));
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
            .add_enabled(!app.undo.is_empty(), egui::Button::new("Undo"))
            .clicked()
        {
            app.undo();
        }
        if ui
            .add_enabled(!app.redo.is_empty(), egui::Button::new("Redo"))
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
        if ui
            .checkbox(&mut on, layer_label(l))
            .on_hover_text(format!("--layers name: {}", l.name()))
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
pub(super) fn inspector(app: &mut DpnaApp, ui: &mut egui::Ui) {
    let Some(d) = app.run.displacements.get(app.displacement) else {
        ui.label("No displacement.");
        return;
    };
    let w = &app.run.world;
    let show_timings = app.show_timings;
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
            if show_timings {
                row("planning", format!("{:.3} ms", d.planning_time_s * 1e3));
            }
        });
    ui.add_space(6.0);
    match d.chosen_candidate() {
        Some(c) => {
            ui.label(RichText::new("Chosen local objective u_lo").strong());
            terms_grid(ui, "chosen_terms", c.point, &c.terms);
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
    if app.frame == ViewFrame::Time {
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
            2 => t.d_of,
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
            for (i, h) in ["#", "F", "d^of", "α/d^O", "α·C", "B"].iter().enumerate() {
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
                ui.monospace(format!("{:.3}", t.d_of));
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
            row("d^O, to u^O (eq. 11)", fmt_f(t.d_o));
            row("α/d^O", format!("{:.3}", t.repulsion));
            row("α·C (eq. 14)", format!("{:.3}", t.revisit));
            row("B (eq. 13)", fmt_f(t.b));
            row("visits", t.visits.to_string());
        });
}

struct Param<'a> {
    symbol: &'a str,
    name: &'a str,
    tip: &'a str,
}

fn row_f32(
    ui: &mut egui::Ui,
    p: Param<'_>,
    v: &mut f32,
    range: std::ops::RangeInclusive<f32>,
    speed: f64,
) -> bool {
    ui.label(RichText::new(p.symbol).strong().monospace())
        .on_hover_text(p.tip);
    ui.label(p.name).on_hover_text(p.tip);
    let lo = *range.start();
    let hi = *range.end();
    let r = ui
        .add(
            egui::DragValue::new(v)
                .range(range)
                .speed(speed)
                .max_decimals(4),
        )
        .on_hover_text(p.tip);
    *v = v.clamp(lo, hi);
    ui.end_row();
    r.changed()
}

fn row_u32(
    ui: &mut egui::Ui,
    p: Param<'_>,
    v: &mut u32,
    range: std::ops::RangeInclusive<u32>,
) -> bool {
    ui.label(RichText::new(p.symbol).strong().monospace())
        .on_hover_text(p.tip);
    ui.label(p.name).on_hover_text(p.tip);
    let lo = *range.start();
    let hi = *range.end();
    let r = ui
        .add(egui::DragValue::new(v).range(range).speed(1.0))
        .on_hover_text(p.tip);
    *v = (*v).clamp(lo, hi);
    ui.end_row();
    r.changed()
}

macro_rules! param {
    ($s:expr, $n:expr, $t:expr) => {
        Param {
            symbol: $s,
            name: $n,
            tip: $t,
        }
    };
}

/// Right panel, Parameters tab: every planner, controller and robot value, clamped to the
/// ranges a world file accepts; any change replans at once.
pub(super) fn parameters(app: &mut DpnaApp, ui: &mut egui::Ui) {
    let mut w = app.world.clone();
    let mut changed = false;
    ui.heading("Planner (DPNA)");
    egui::Grid::new("planner_params")
        .num_columns(3)
        .striped(false)
        .show(ui, |ui| {
            let p = &mut w.planner;
            changed |= row_u32(ui, param!("n", "sensors", "Number of distance sensors around the robot (section III.A)."), &mut p.sensors, 1..=3600);
            let q_max = (MAX_RAYS as u32 / p.sensors.max(1)).clamp(1, 3600);
            changed |= row_u32(ui, param!("q", "rotations", "Scan positions per sensor: the robot turns q times, so K = n·q rays, γ = 360°/K."), &mut p.rotations, 1..=q_max);
            changed |= row_f32(ui, param!("d_max", "sensor range", "Maximum range of a distance sensor; s_k = min(d_k, d_max) (eq. 3)."), &mut p.max_range, 0.01..=1.0e5, 0.05);
            changed |= row_f32(ui, param!("ε", "epsilon", "r_pv = d_max·(1 − ε), the virtual polygon's radius (eq. 4); 0 < ε ≤ 0.1."), &mut p.epsilon, 0.001..=0.1, 0.001);
            let r_pv = p.max_range * (1.0 - p.epsilon);
            changed |= row_f32(ui, param!("r_d", "search radius", "Radius of the disk around u_R where the N candidates lie (eq. 7-8); at most r_pv."), &mut p.search_radius, 0.01..=r_pv.max(0.01), 0.02);
            changed |= row_u32(ui, param!("N", "candidates", "Number of candidate points per displacement (eq. 7-8)."), &mut p.candidates, 1..=MAX_CANDIDATES);
            changed |= row_f32(ui, param!("T", "revisit penalty", "C = T when a candidate lies within r_d of an earlier position, else 1 (eq. 14)."), &mut p.revisit_penalty, 0.001..=1.0e9, 1.0);
            changed |= row_f32(ui, param!("ξ", "tolerance", "Goal tolerance: the goal is reached when closer than ξ (eq. 15)."), &mut p.tolerance, 0.001..=1.0e5, 0.01);
            changed |= row_u32(ui, param!("M_max", "max displacements", "Upper bound on the number of displacements M."), &mut p.max_displacements, 1..=MAX_DISPLACEMENTS);
            changed |= row_u32(ui, param!("e", "escape growth", "How many times r_d and N may grow by 1.5× in one displacement when every safe candidate is a revisit; 0 = off."), &mut p.escape_growth, 0..=MAX_ESCAPE_GROWTH);
            ui.label(RichText::new("seed").strong().monospace());
            ui.label("random seed");
            changed |= ui
                .add(egui::DragValue::new(&mut p.seed))
                .on_hover_text("Seed of every random choice (sampler rotation, GA).")
                .changed();
            ui.end_row();
        });
    if app.planner == PlannerKind::DpnaGa {
        ui.heading("DPNA-GA");
        egui::Grid::new("ga_params")
            .num_columns(3)
            .striped(false)
            .show(ui, |ui| {
                let p = &mut w.planner;
                changed |= row_u32(
                    ui,
                    param!("J", "population", "GA population size."),
                    &mut p.ga_population,
                    2..=10000,
                );
                changed |= row_u32(
                    ui,
                    param!("H", "generations", "GA generations."),
                    &mut p.ga_generations,
                    1..=100000,
                );
                changed |= row_f32(
                    ui,
                    param!("Rc", "crossover rate", "Probability of crossover."),
                    &mut p.ga_crossover_rate,
                    0.0..=1.0,
                    0.01,
                );
                changed |= row_f32(
                    ui,
                    param!("Rm", "mutation rate", "Per-gene mutation probability."),
                    &mut p.ga_mutation_rate,
                    0.0..=1.0,
                    0.01,
                );
            });
    }
    ui.add_space(6.0);
    ui.heading("Sliding mode controller");
    egui::Grid::new("ctrl_params")
        .num_columns(3)
        .striped(false)
        .show(ui, |ui| {
            let c = &mut w.controller;
            changed |= row_f32(
                ui,
                param!(
                    "k1",
                    "gain k1",
                    "Gain on the sliding surface s1 = x_e (eq. 19-21)."
                ),
                &mut c.k1,
                0.001..=1.0e4,
                0.05,
            );
            changed |= row_f32(
                ui,
                param!(
                    "k2",
                    "gain k2",
                    "Gain on s2 = α_e + atan(v_r·y_e) (eq. 19-21)."
                ),
                &mut c.k2,
                0.001..=1.0e4,
                0.05,
            );
            changed |= row_f32(
                ui,
                param!(
                    "φ",
                    "boundary layer",
                    "Width of the boundary layer of sat(s1/φ), in world units, against \
                     chattering (eq. 22-23); keep k1·dt/φ below 1."
                ),
                &mut c.boundary_layer,
                0.0001..=1.0e3,
                0.005,
            );
            changed |= row_f32(
                ui,
                param!(
                    "φ₂",
                    "angle boundary layer",
                    "Width of the boundary layer of sat(s2/φ₂), in radians (s2 is an angle). \
                     Keep k2·dt/φ₂ below 1."
                ),
                &mut c.boundary_layer_angle,
                0.0001..=10.0,
                0.005,
            );
            changed |= row_f32(
                ui,
                param!(
                    "v_r",
                    "reference speed",
                    "Cruise speed of the reference trajectory, units/s."
                ),
                &mut c.reference_speed,
                0.001..=1.0e4,
                0.05,
            );
            changed |= row_f32(
                ui,
                param!(
                    "κ",
                    "lateral scale",
                    "s2 = α_e + atan(v_r·y_e/κ), units²/s: how hard a lateral error y_e turns the \
                     robot. 1 is the paper's printed form; the lateral gain v_r²/κ must stay well \
                     below 1/dt or the wheels chatter (about 400 for a world in mm)."
                ),
                &mut c.lateral_scale,
                0.001..=1.0e6,
                0.5,
            );
            changed |= row_f32(
                ui,
                param!(
                    "dt",
                    "control step",
                    "Control and integration step, s (at most 1 s)."
                ),
                &mut c.dt,
                0.0001..=1.0,
                0.001,
            );
        });
    for warning in w.controller.loop_warnings() {
        ui.colored_label(
            egui::Color32::from_rgb(230, 160, 40),
            format!("Warning: {warning}"),
        );
    }
    ui.add_space(6.0);
    ui.heading("Robot (Khepera II)");
    egui::Grid::new("robot_params")
        .num_columns(3)
        .striped(false)
        .show(ui, |ui| {
            let r = &mut w.robot;
            changed |= row_f32(
                ui,
                param!("R", "radius", "Body radius of the disc robot."),
                &mut r.radius,
                0.001..=1.0e4,
                0.01,
            );
            changed |= row_f32(
                ui,
                param!(
                    "L",
                    "wheel base",
                    "Distance between the wheels (eq. 1, 17, 18)."
                ),
                &mut r.wheel_base,
                0.001..=1.0e4,
                0.01,
            );
            changed |= row_f32(
                ui,
                param!(
                    "V_max",
                    "max wheel speed",
                    "Saturation of |V_R| and |V_L|, units/s."
                ),
                &mut r.max_wheel_speed,
                0.001..=1.0e5,
                0.1,
            );
        });
    if changed {
        app.apply_edit(w, Some("params"));
    }
    if !ui.input(|i| i.pointer.any_down()) && app.coalesce == Some("params") {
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
                    for (k, what) in SHORTCUTS {
                        ui.label(
                            RichText::new(*k)
                                .monospace()
                                .color(Color32::from_rgb(30, 90, 180)),
                        );
                        ui.label(*what);
                        ui.end_row();
                    }
                });
        });
    if !open {
        app.show_help = false;
    }
}
