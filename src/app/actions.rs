//! Every action of the app in one table ([`ACTIONS`]): what it is called, its shortcuts and
//! its menu. The key handler ([`dispatch`]), the menus ([`menu`]) and the F1 list are all
//! made from it, and [`perform`] is the one place that does each action.

use egui::{Key, Modifiers};

use super::{DpnaApp, PathPurpose, Pending, Tool, files, view};
use crate::planner::PlannerKind;

/// Something the user can ask for by key or menu.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Action {
    /// Start a new, empty world (asks first when there are unsaved changes).
    New,
    /// Open a world file.
    Open,
    /// Save the world.
    Save,
    /// Save the world under a new name.
    SaveAs,
    /// Save the world as a lesson of the view on screen (its displacement, layers, camera,
    /// planner, predict mode and notes).
    SaveLesson,
    /// Export the view as a PNG.
    ExportPng,
    /// Export the run's motion as a GIF.
    ExportGif,
    /// Put a share link of the world (and the displacement on screen) on the clipboard.
    CopyLink,
    /// Close the window.
    Quit,
    /// Undo the last edit.
    Undo,
    /// Redo the last undone edit.
    Redo,
    /// Remove the selected obstacle.
    Delete,
    /// Fit the world into the view.
    Fit,
    /// Show or hide the plots.
    TogglePlots,
    /// Show or hide the shortcut list.
    Help,
    /// The first displacement.
    First,
    /// The previous displacement.
    Previous,
    /// The next displacement.
    Next,
    /// The last displacement.
    Last,
    /// Play or pause the tracked motion.
    Play,
    /// Switch to the next planner (DPNA, DPNA-GA, APF, VFH, DWA, Bug2).
    SwitchPlanner,
    /// Enlarge every text, the map's included (the projector scale).
    ZoomIn,
    /// Shrink every text.
    ZoomOut,
    /// Every text at its size.
    ZoomReset,
    /// Switch between the dark and the light theme.
    ToggleTheme,
    /// Predict mode on or off: hide each choice until the user clicks a guess.
    TogglePredict,
    /// The split view on or off: the run beside the previous one (or another planner's).
    ToggleSplit,
    /// Close the polygon being drawn.
    ClosePolygon,
    /// Cancel drawing, clear the selection, close the shortcut list.
    Escape,
    /// Pick a tool.
    Tool(Tool),
}

/// The menus of the menu bar.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Menu {
    /// File.
    File,
    /// Edit.
    Edit,
    /// View.
    View,
    /// Help.
    Help,
}

/// One key combination.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Shortcut {
    /// Modifiers held (COMMAND is Ctrl, or Cmd on a Mac).
    pub modifiers: Modifiers,
    /// The key.
    pub key: Key,
}

const fn key(key: Key) -> Shortcut {
    Shortcut {
        modifiers: Modifiers::NONE,
        key,
    }
}

const fn cmd(key: Key) -> Shortcut {
    Shortcut {
        modifiers: Modifiers::COMMAND,
        key,
    }
}

const fn cmd_shift(key: Key) -> Shortcut {
    Shortcut {
        modifiers: Modifiers {
            shift: true,
            ..Modifiers::COMMAND
        },
        key,
    }
}

const fn shift(key: Key) -> Shortcut {
    Shortcut {
        modifiers: Modifiers::SHIFT,
        key,
    }
}

/// One row of the action table.
#[derive(Debug, Clone, Copy)]
pub struct ActionSpec {
    /// The action.
    pub action: Action,
    /// What it does, as the menu and the F1 list say it.
    pub label: &'static str,
    /// Its shortcuts (the first is the one a menu shows).
    pub keys: &'static [Shortcut],
    /// The menu that lists it.
    pub menu: Option<Menu>,
}

const fn spec(
    action: Action,
    label: &'static str,
    keys: &'static [Shortcut],
    menu: Option<Menu>,
) -> ActionSpec {
    ActionSpec {
        action,
        label,
        keys,
        menu,
    }
}

/// Every action, in menu and F1-list order.
pub const ACTIONS: &[ActionSpec] = &[
    spec(Action::New, "New world", &[cmd(Key::N)], Some(Menu::File)),
    spec(Action::Open, "Open…", &[cmd(Key::O)], Some(Menu::File)),
    spec(Action::Save, "Save", &[cmd(Key::S)], Some(Menu::File)),
    spec(
        Action::SaveAs,
        "Save As…",
        &[cmd_shift(Key::S)],
        Some(Menu::File),
    ),
    spec(
        Action::ExportPng,
        "Export view as PNG…",
        &[cmd(Key::E)],
        Some(Menu::File),
    ),
    spec(
        Action::ExportGif,
        "Export run as GIF…",
        &[cmd_shift(Key::E)],
        Some(Menu::File),
    ),
    spec(Action::SaveLesson, "Save as lesson…", &[], Some(Menu::File)),
    spec(Action::CopyLink, "Copy link", &[], Some(Menu::File)),
    spec(Action::Quit, "Quit", &[], Some(Menu::File)),
    spec(Action::Undo, "Undo", &[cmd(Key::Z)], Some(Menu::Edit)),
    spec(
        Action::Redo,
        "Redo",
        &[cmd_shift(Key::Z), cmd(Key::Y)],
        Some(Menu::Edit),
    ),
    spec(
        Action::Delete,
        "Delete the selected obstacle",
        &[key(Key::Delete), key(Key::Backspace)],
        Some(Menu::Edit),
    ),
    spec(
        Action::Fit,
        "Fit the world into the view",
        &[key(Key::F)],
        Some(Menu::View),
    ),
    spec(
        Action::TogglePlots,
        "Show / hide the plots",
        &[key(Key::L)],
        Some(Menu::View),
    ),
    spec(
        Action::SwitchPlanner,
        "Next planner (DPNA, DPNA-GA, APF, VFH, DWA, Bug2)",
        &[key(Key::D)],
        Some(Menu::View),
    ),
    spec(
        Action::ZoomIn,
        "Larger text (projector)",
        &[cmd(Key::Equals), cmd(Key::Plus)],
        Some(Menu::View),
    ),
    spec(
        Action::ZoomOut,
        "Smaller text",
        &[cmd(Key::Minus)],
        Some(Menu::View),
    ),
    spec(
        Action::ZoomReset,
        "Text at its size",
        &[cmd(Key::Num0)],
        Some(Menu::View),
    ),
    spec(
        Action::TogglePredict,
        "Predict mode (guess each u_lo, then see it)",
        &[key(Key::K)],
        Some(Menu::View),
    ),
    spec(
        Action::ToggleSplit,
        "Split view (this run beside the previous one or another planner's)",
        &[key(Key::V)],
        Some(Menu::View),
    ),
    spec(
        Action::ToggleTheme,
        "Light / dark theme",
        &[],
        Some(Menu::View),
    ),
    spec(Action::First, "First displacement", &[key(Key::Home)], None),
    spec(
        Action::Previous,
        "Previous displacement",
        &[key(Key::ArrowLeft)],
        None,
    ),
    spec(
        Action::Next,
        "Next displacement",
        &[key(Key::ArrowRight)],
        None,
    ),
    spec(Action::Last, "Last displacement", &[key(Key::End)], None),
    spec(
        Action::Play,
        "Play / pause the tracked motion",
        &[key(Key::Space)],
        None,
    ),
    spec(
        Action::ClosePolygon,
        "Close the polygon being drawn",
        &[key(Key::Enter)],
        None,
    ),
    spec(
        Action::Escape,
        "Cancel drawing, clear the selection, close this",
        &[key(Key::Escape)],
        None,
    ),
    spec(
        Action::Tool(Tool::Select),
        "Select tool",
        &[key(Key::S)],
        None,
    ),
    spec(Action::Tool(Tool::Pan), "Pan tool", &[key(Key::H)], None),
    spec(
        Action::Tool(Tool::Rect),
        "Rectangle tool",
        &[key(Key::R)],
        None,
    ),
    spec(
        Action::Tool(Tool::Circle),
        "Circle tool",
        &[key(Key::C)],
        None,
    ),
    spec(
        Action::Tool(Tool::Polygon),
        "Polygon tool",
        &[key(Key::P)],
        None,
    ),
    spec(
        Action::Tool(Tool::Start),
        "Start tool",
        &[key(Key::B)],
        None,
    ),
    spec(Action::Tool(Tool::Goal), "Goal tool", &[key(Key::G)], None),
    spec(
        Action::Help,
        "This list of shortcuts",
        &[
            key(Key::F1),
            shift(Key::Questionmark),
            key(Key::Questionmark),
        ],
        Some(Menu::Help),
    ),
];

/// What the mouse does in the view (no key, so not actions): the F1 list shows them too.
pub const GESTURES: &[(&str, &str)] = &[
    ("Wheel", "zoom about the cursor"),
    ("Middle / right drag", "pan"),
    ("Double-click", "close the polygon being drawn"),
];

/// The row of `action`.
pub fn spec_of(action: Action) -> &'static ActionSpec {
    ACTIONS
        .iter()
        .find(|s| s.action == action)
        .expect("every action has a row in ACTIONS")
}

/// A key as the F1 list and the menus write it (arrow keys in words: egui's default fonts
/// draw no arrow glyphs).
fn key_text(k: Key) -> &'static str {
    match k {
        Key::ArrowLeft => "Left",
        Key::ArrowRight => "Right",
        Key::Questionmark => "?",
        Key::Backspace => "Backspace",
        k => k.name(),
    }
}

/// `Ctrl+Shift+Z`, `Delete`, `?`.
pub fn shortcut_text(s: &Shortcut) -> String {
    let mut text = String::new();
    if s.modifiers.command || s.modifiers.ctrl {
        text.push_str("Ctrl+");
    }
    if s.modifiers.shift && s.key != Key::Questionmark {
        text.push_str("Shift+");
    }
    text.push_str(key_text(s.key));
    text
}

/// Every shortcut of `spec`, joined: `Ctrl+Shift+Z / Ctrl+Y`.
pub fn shortcuts_text(spec: &ActionSpec) -> String {
    let mut seen: Vec<String> = Vec::new();
    for s in spec.keys {
        let t = shortcut_text(s);
        if !seen.contains(&t) {
            seen.push(t);
        }
    }
    seen.join(" / ")
}

/// The actions whose shortcuts were pressed in this frame, consumed from `input`.
/// Combinations with more modifiers are tried first, so Ctrl+Shift+Z is redo, never undo.
pub fn dispatch(input: &mut egui::InputState) -> Vec<Action> {
    let mut keys: Vec<(Shortcut, Action)> = ACTIONS
        .iter()
        .flat_map(|s| s.keys.iter().map(move |k| (*k, s.action)))
        .collect();
    let weight = |m: Modifiers| m.command as u8 + m.ctrl as u8 + m.shift as u8 + m.alt as u8;
    keys.sort_by_key(|(k, _)| std::cmp::Reverse(weight(k.modifiers)));
    let mut actions = Vec::new();
    for (k, action) in keys {
        if input.consume_key(k.modifiers, k.key) && !actions.contains(&action) {
            actions.push(action);
        }
    }
    actions
}

/// Whether `action` can be done now (menus grey out the others).
pub fn enabled(app: &DpnaApp, action: Action) -> bool {
    match action {
        Action::Undo => app.history.can_undo(),
        Action::Redo => app.history.can_redo(),
        Action::Delete => app.selected_obstacle.is_some(),
        Action::ExportPng | Action::ExportGif => !app.exporting(),
        _ => true,
    }
}

/// Does `action`.
pub fn perform(app: &mut DpnaApp, ctx: &egui::Context, action: Action) {
    match action {
        Action::New => app.request(Pending::New),
        Action::Open => app.request(Pending::OpenDialog),
        Action::Save => files::save(app),
        // A browser has no paths: Save As is a download, like Save.
        Action::SaveAs if cfg!(target_arch = "wasm32") => files::save(app),
        Action::SaveAs => app.path_dialog = Some((app.default_path_text(), PathPurpose::Save)),
        // The view goes into the world's [lesson] table; then it is saved as any world.
        Action::SaveLesson => {
            app.world.lesson = app.lesson_of_view().lesson;
            app.dirty = true;
            if cfg!(target_arch = "wasm32") {
                files::save(app);
            } else {
                app.path_dialog = Some((app.default_path_text(), PathPurpose::Save));
            }
        }
        // A browser has no paths: an export is a download.
        #[cfg(target_arch = "wasm32")]
        Action::ExportPng => app.export_png(files::download_name(app, "png").into()),
        #[cfg(target_arch = "wasm32")]
        Action::ExportGif => app.export_gif(files::download_name(app, "gif").into()),
        #[cfg(not(target_arch = "wasm32"))]
        Action::ExportPng => {
            app.path_dialog = Some((files::export_default(app, "png"), PathPurpose::ExportPng));
        }
        #[cfg(not(target_arch = "wasm32"))]
        Action::ExportGif => {
            app.path_dialog = Some((files::export_default(app, "gif"), PathPurpose::ExportGif));
        }
        Action::CopyLink => files::copy_link(app, ctx),
        Action::Quit => ctx.send_viewport_cmd(egui::ViewportCommand::Close),
        Action::Undo => app.undo(),
        Action::Redo => app.redo(),
        Action::Delete => app.delete_selected(),
        Action::Fit => app.fit_request = true,
        Action::TogglePlots => app.show_plots = !app.show_plots,
        Action::Help => app.show_help = !app.show_help,
        Action::First => app.go_to_displacement(0),
        Action::Previous => app.go_to_displacement(app.timeline.displacement.saturating_sub(1)),
        Action::Next => app.go_to_displacement(app.timeline.displacement + 1),
        Action::Last => app.go_to_displacement(usize::MAX),
        Action::Play => app.toggle_play(),
        Action::SwitchPlanner => {
            // The next planner in the list, round.
            let all = PlannerKind::ALL;
            let i = all.iter().position(|k| *k == app.planner).unwrap_or(0);
            app.set_planner(all[(i + 1) % all.len()]);
        }
        // The map's margins and legend grow with the text: fit the world again.
        Action::ZoomIn => {
            app.ui_scale = super::clamp_scale(app.ui_scale * 1.25);
            app.fit_request = true;
        }
        Action::ZoomOut => {
            app.ui_scale = super::clamp_scale(app.ui_scale / 1.25);
            app.fit_request = true;
        }
        Action::ZoomReset => {
            app.ui_scale = 1.0;
            app.fit_request = true;
        }
        Action::ToggleTheme => app.dark = !app.dark,
        Action::ToggleSplit => {
            let on = app.split.is_none();
            app.set_split(on.then_some(super::split::CompareWith::Previous));
        }
        Action::TogglePredict => {
            app.predict = match app.predict {
                Some(_) => None,
                None => Some(super::predict::Predict::default()),
            };
            app.selected_candidate = None;
        }
        Action::ClosePolygon => view::close_polygon(app),
        Action::Escape => {
            // The key is ours before the menus see it: close them here.
            egui::Popup::close_all(ctx);
            app.polygon.clear();
            app.gesture = None;
            app.show_help = false;
            app.selected_obstacle = None;
            app.selected_candidate = None;
        }
        Action::Tool(t) => {
            app.tool = t;
            app.polygon.clear();
        }
    }
}

/// The entries of `which` as buttons (with their first shortcut), each doing its action.
pub fn menu(app: &mut DpnaApp, ui: &mut egui::Ui, which: Menu) {
    let ctx = ui.ctx().clone();
    for spec in ACTIONS.iter().filter(|s| s.menu == Some(which)) {
        // A page is closed with its tab.
        if spec.action == Action::Quit && cfg!(target_arch = "wasm32") {
            continue;
        }
        if spec.action == Action::CopyLink || spec.action == Action::ExportPng {
            ui.separator();
        }
        let mut button = egui::Button::new(spec.label);
        if let Some(k) = spec.keys.first() {
            button = button.shortcut_text(shortcut_text(k));
        }
        if spec.action == Action::TogglePlots {
            button = button.selected(app.show_plots);
        }
        if spec.action == Action::ToggleSplit {
            button = button.selected(app.split.is_some());
        }
        let mut response = ui.add_enabled(enabled(app, spec.action), button);
        if matches!(spec.action, Action::ExportPng | Action::ExportGif) {
            response = response.on_disabled_hover_text("an export is running");
        }
        if response.clicked() {
            perform(app, &ctx, spec.action);
        }
    }
}

/// The shortcut key of `tool` (for the toolbar's tooltips).
pub fn tool_key(tool: Tool) -> String {
    spec_of(Action::Tool(tool))
        .keys
        .first()
        .map(shortcut_text)
        .unwrap_or_default()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The actions a frame with one key event (`modifiers` + `key` pressed) dispatches.
    fn pressed(modifiers: Modifiers, key: Key) -> Vec<Action> {
        let ctx = egui::Context::default();
        let input = egui::RawInput {
            events: vec![egui::Event::Key {
                key,
                physical_key: None,
                pressed: true,
                repeat: false,
                modifiers,
            }],
            ..Default::default()
        };
        let mut got = Vec::new();
        let mut output = ctx.run_ui(input, |ui| got = ui.ctx().input_mut(dispatch));
        output.textures_delta.clear();
        got
    }

    #[test]
    fn every_shortcut_of_the_table_dispatches_its_own_action_and_only_it() {
        for spec in ACTIONS {
            for k in spec.keys {
                assert_eq!(
                    pressed(k.modifiers, k.key),
                    vec![spec.action],
                    "{} ({})",
                    shortcut_text(k),
                    spec.label
                );
            }
        }
    }

    #[test]
    fn no_shortcut_is_listed_twice_and_every_tool_has_one() {
        let mut all: Vec<String> = ACTIONS
            .iter()
            .flat_map(|s| s.keys.iter().map(shortcut_text))
            .collect();
        let n = all.len();
        all.sort();
        all.dedup();
        // `?` is listed with and without Shift (keyboards differ), written once.
        assert_eq!(all.len(), n - 1);
        for t in Tool::ALL {
            assert!(!tool_key(t).is_empty(), "{t:?}");
        }
        assert_eq!(
            shortcuts_text(spec_of(Action::Redo)),
            "Ctrl+Shift+Z / Ctrl+Y"
        );
        assert_eq!(shortcuts_text(spec_of(Action::Help)), "F1 / ?");
    }
}
