//! File I/O of the application, in one small layer: open, save (atomic), the path dialog,
//! the unsaved-changes modal and the recovery autosave.

use std::path::PathBuf;

use super::{APP_ID, DpnaApp};
use crate::world::{load_world, parse_world, save_world, world_to_toml};

/// Where the recovery autosave lives: eframe's storage directory, else the temp directory.
pub fn recovery_path() -> Option<PathBuf> {
    let dir = eframe::storage_dir(APP_ID).unwrap_or_else(std::env::temp_dir);
    Some(dir.join("recovery.toml"))
}

/// Opens `path`; errors are shown, never raised.
pub(super) fn open(app: &mut DpnaApp, path: PathBuf) {
    match load_world(&path) {
        Ok(w) => {
            app.load(w, Some(path.clone()));
            app.info = Some(format!("opened {}", path.display()));
        }
        Err(e) => app.error = Some(e.to_string()),
    }
}

/// Saves to the current path, or asks for one.
pub(super) fn save(app: &mut DpnaApp) {
    match app.path.clone() {
        Some(p) => save_to(app, p),
        None => app.path_dialog = Some((app.default_path_text(), true)),
    }
}

/// Saves to `path` atomically and makes it the current path.
pub fn save_to(app: &mut DpnaApp, path: PathBuf) {
    match save_world(&app.world, &path) {
        Ok(()) => {
            app.info = Some(format!("saved {}", path.display()));
            app.error = None;
            app.path = Some(path);
            app.dirty = false;
            clear_recovery(app);
        }
        Err(e) => app.error = Some(format!("cannot save {}: {e}", path.display())),
    }
}

/// Writes the recovery autosave.
pub(super) fn write_recovery(app: &DpnaApp) {
    if let Some(p) = &app.recovery_file {
        if let Some(dir) = p.parent() {
            let _ = std::fs::create_dir_all(dir);
        }
        let _ = std::fs::write(p, world_to_toml(&app.world));
    }
}

/// Removes the recovery autosave.
pub(super) fn clear_recovery(app: &DpnaApp) {
    if let Some(p) = &app.recovery_file {
        let _ = std::fs::remove_file(p);
    }
}

fn browse(save: bool, current: &str) -> Option<PathBuf> {
    let start = PathBuf::from(current);
    let mut d = rfd::FileDialog::new().add_filter("dpna world", &["toml"]);
    if let Some(dir) = start.parent().filter(|d| d.is_dir()) {
        d = d.set_directory(dir);
    }
    if save {
        if let Some(name) = start.file_name() {
            d = d.set_file_name(name.to_string_lossy());
        }
        d.save_file()
    } else {
        d.pick_file()
    }
}

/// The modal dialogs: unsaved changes, the path dialog, the recovery offer.
pub(super) fn dialogs(app: &mut DpnaApp, ctx: &egui::Context) {
    if let Some(action) = app.pending.clone() {
        let mut answer = None;
        egui::Modal::new(egui::Id::unique("unsaved")).show(ctx, |ui| {
            ui.heading("Unsaved changes");
            ui.label(format!(
                "“{}” has changes that are not saved. Save them first?",
                app.world.name
            ));
            ui.add_space(8.0);
            ui.horizontal(|ui| {
                if ui.button("Save").clicked() {
                    answer = Some(0);
                }
                if ui.button("Discard").clicked() {
                    answer = Some(1);
                }
                if ui.button("Cancel").clicked() {
                    answer = Some(2);
                }
            });
        });
        match answer {
            Some(0) => {
                app.pending = None;
                save(app);
                if !app.dirty {
                    app.perform(action);
                }
            }
            Some(1) => {
                app.pending = None;
                app.dirty = false;
                app.perform(action);
            }
            Some(2) => app.pending = None,
            _ => {}
        }
    }
    if let Some((mut text, saving)) = app.path_dialog.clone() {
        let mut done: Option<Option<PathBuf>> = None;
        egui::Modal::new(egui::Id::unique("path_dialog")).show(ctx, |ui| {
            ui.heading(if saving {
                "Save world as"
            } else {
                "Open world"
            });
            ui.horizontal(|ui| {
                let r = ui.add(egui::TextEdit::singleline(&mut text).desired_width(420.0));
                if r.lost_focus() && ui.input(|i| i.key_pressed(egui::Key::Enter)) {
                    done = Some(Some(PathBuf::from(text.trim())));
                }
                if ui.button("Browse…").clicked()
                    && let Some(p) = browse(saving, &text)
                {
                    text = p.display().to_string();
                }
            });
            ui.horizontal(|ui| {
                if ui.button(if saving { "Save" } else { "Open" }).clicked() {
                    done = Some(Some(PathBuf::from(text.trim())));
                }
                if ui.button("Cancel").clicked() {
                    done = Some(None);
                }
            });
        });
        match done {
            Some(Some(p)) => {
                app.path_dialog = None;
                if saving {
                    save_to(app, p);
                } else {
                    open(app, p);
                }
            }
            Some(None) => app.path_dialog = None,
            None => app.path_dialog = Some((text, saving)),
        }
    }
    if let Some(w) = app.recovery_offer.clone() {
        let mut answer = None;
        egui::Modal::new(egui::Id::unique("recovery")).show(ctx, |ui| {
            ui.heading("Recover unsaved work?");
            ui.label(format!(
                "An autosaved world “{}” from an earlier session was found.",
                w.name
            ));
            ui.horizontal(|ui| {
                if ui.button("Recover").clicked() {
                    answer = Some(true);
                }
                if ui.button("Discard").clicked() {
                    answer = Some(false);
                }
            });
        });
        match answer {
            Some(true) => {
                app.recovery_offer = None;
                let text = world_to_toml(&w);
                if let Ok(w) = parse_world(&text, "recovery") {
                    app.load(w, None);
                    app.dirty = true;
                    write_recovery(app);
                }
            }
            Some(false) => {
                app.recovery_offer = None;
                clear_recovery(app);
            }
            None => {}
        }
    }
}
