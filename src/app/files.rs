//! File I/O of the application, in one small layer: open, save (atomic), the path dialog,
//! the unsaved-changes modal and the recovery autosave.

use std::path::PathBuf;

#[cfg(not(target_arch = "wasm32"))]
use super::APP_ID;
#[cfg(not(target_arch = "wasm32"))]
use super::worker::{ExportJob, Progress};
use super::{DpnaApp, PathPurpose};
use crate::world::{load_world, parse_world, save_world, world_to_toml};

/// Where the recovery autosave lives: eframe's storage directory, else the temp directory.
/// (A browser page has none: its storage keeps the world instead, [`super::Persisted`].)
pub fn recovery_path() -> Option<PathBuf> {
    #[cfg(not(target_arch = "wasm32"))]
    {
        let dir = eframe::storage_dir(APP_ID).unwrap_or_else(std::env::temp_dir);
        Some(dir.join("recovery.toml"))
    }
    #[cfg(target_arch = "wasm32")]
    None
}

/// File > Open: the path dialog on desktop, the browser's file picker in a page.
pub(super) fn open_dialog(app: &mut DpnaApp) {
    #[cfg(not(target_arch = "wasm32"))]
    {
        app.path_dialog = Some((app.default_path_text(), PathPurpose::Open));
    }
    #[cfg(target_arch = "wasm32")]
    super::web::pick_file(app);
}

/// The file name a download gets in a browser: the file the world came from, else the
/// world's name made safe for a file name, with the extension `ext`.
#[cfg(any(test, target_arch = "wasm32"))]
pub(super) fn download_name(app: &DpnaApp, ext: &str) -> String {
    if let Some(stem) = app.path.as_ref().and_then(|p| p.file_stem()) {
        return format!("{}.{ext}", stem.to_string_lossy());
    }
    let stem: String = app
        .world
        .name
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || c == '-' {
                c
            } else {
                '_'
            }
        })
        .take(60)
        .collect();
    let stem = stem.trim_matches('_');
    format!("{}.{ext}", if stem.is_empty() { "world" } else { stem })
}

/// File > Save in a browser: the world's TOML as a download.
#[cfg(target_arch = "wasm32")]
pub(super) fn download_world(app: &mut DpnaApp) {
    let name = download_name(app, "toml");
    match super::web::download(
        &name,
        "application/toml",
        world_to_toml(&app.world).as_bytes(),
    ) {
        Ok(()) => {
            app.info = Some(format!("downloaded {name}"));
            app.error = None;
            app.dirty = false;
        }
        Err(e) => app.error = Some(format!("cannot download {name}: {e}")),
    }
}

/// The URL of the web page a copied link opens: this page in a browser; on desktop
/// `DPNA_WEB_URL` when set, else [`crate::link::DEFAULT_BASE`].
fn link_base() -> String {
    #[cfg(target_arch = "wasm32")]
    {
        super::web::page_url()
    }
    #[cfg(not(target_arch = "wasm32"))]
    {
        std::env::var("DPNA_WEB_URL").unwrap_or_else(|_| crate::link::DEFAULT_BASE.to_owned())
    }
}

/// File > Copy link: the world on screen and its displacement as a share link, on the
/// clipboard.
pub(super) fn copy_link(app: &mut DpnaApp, ctx: &egui::Context) {
    let toml = world_to_toml(&app.world);
    match crate::link::link(&link_base(), &toml, Some(app.timeline.displacement)) {
        Ok(url) => {
            app.info = Some(format!("link copied ({} characters)", url.len()));
            app.error = None;
            ctx.copy_text(url);
        }
        Err(e) => app.error = Some(format!("cannot copy a link: {e}")),
    }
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

/// Saves to the current path, or asks for one (in a browser: a download).
pub(super) fn save(app: &mut DpnaApp) {
    #[cfg(target_arch = "wasm32")]
    return download_world(app);
    #[cfg(not(target_arch = "wasm32"))]
    match app.path.clone() {
        Some(p) => save_to(app, p),
        None => app.path_dialog = Some((app.default_path_text(), PathPurpose::Save)),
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

/// Writes the recovery autosave (atomically, like every save).
pub(super) fn write_recovery(app: &DpnaApp) {
    if let Some(p) = &app.recovery_file {
        if let Some(dir) = p.parent() {
            let _ = std::fs::create_dir_all(dir);
        }
        let _ = save_world(&app.world, p);
    }
}

#[cfg(not(target_arch = "wasm32"))]
/// A default export path, named after the world file, with `ext`, in [`export_dir`] (not
/// beside the world: the shipped worlds' folder is the repository's).
pub(super) fn export_default(app: &DpnaApp, ext: &str) -> String {
    let stem = app
        .path
        .as_ref()
        .and_then(|p| p.file_stem())
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "dpna".into());
    export_dir()
        .join(format!("{stem}.{ext}"))
        .display()
        .to_string()
}

#[cfg(not(target_arch = "wasm32"))]
/// Where exports go by default: the user's Pictures folder when there is one, else the home
/// folder, else the working directory.
pub fn export_dir() -> PathBuf {
    let home = std::env::var_os("HOME")
        .map(PathBuf::from)
        .filter(|h| h.is_dir());
    match home {
        Some(h) if h.join("Pictures").is_dir() => h.join("Pictures"),
        Some(h) => h,
        None => PathBuf::from("."),
    }
}

/// The view as on screen (frame, layers as shown, camera, the ghost, the projector scale) as
/// a scene for an export at `scale` times its size, and that size in px; an error when the
/// view has not been drawn yet. The same picture at 2x or 4x: the camera and every line,
/// marker and text scale together.
fn view_scene(
    app: &DpnaApp,
    scale: u32,
) -> Result<(crate::render::scene::Scene, u32, u32), String> {
    use crate::render::scene::{build_scene_with, frame_scale};
    let Some(view) = app.camera else {
        return Err("nothing to export yet: the view has not been drawn".into());
    };
    let s = scale.clamp(1, 4) as f32;
    let camera = crate::render::Camera2D {
        scale: view.scale * s,
        viewport: view.viewport * s,
        ..view
    };
    // The frame's own scale stops at 3: the rest goes into the text scale.
    let text_scale = app.ui_scale * frame_scale(view.viewport) * s / frame_scale(camera.viewport);
    let scene = build_scene_with(
        &app.run,
        app.scene_frame(),
        app.shown_layers(),
        camera.viewport,
        &app.scene_options(camera, text_scale),
    );
    let (w, h) = (
        camera.viewport.x.round().max(1.0) as u32,
        camera.viewport.y.round().max(1.0) as u32,
    );
    Ok((scene, w, h))
}

/// What File > Export asks besides the path: the PNG's scale, the GIF's size, rate and layers.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ExportSettings {
    /// The PNG at 1x, 2x or 4x the view's size.
    pub png_scale: u32,
    /// The GIF's frame size, px.
    pub gif_size: (u32, u32),
    /// The GIF's frames per second.
    pub gif_fps: u32,
    /// The GIF with the view's layers (else the motion's default layers).
    pub gif_view_layers: bool,
}

impl Default for ExportSettings {
    fn default() -> Self {
        Self {
            png_scale: 1,
            gif_size: (960, 540),
            gif_fps: 10,
            gif_view_layers: false,
        }
    }
}

/// The GIF sizes File > Export run offers.
pub const GIF_SIZES: [(u32, u32); 4] = [(640, 360), (960, 540), (1280, 720), (1920, 1080)];
/// The GIF rates it offers, frames per second.
pub const GIF_RATES: [u32; 4] = [5, 10, 20, 30];

/// Exports the view as on screen (frame, layers, camera, size) to a PNG, on a background
/// thread through the headless renderer; in a browser, a frame at a time on the page's
/// device, then a download (`path` is then the download's name).
pub fn export_png(app: &mut DpnaApp, path: PathBuf) {
    #[cfg(not(target_arch = "wasm32"))]
    if let Err(e) = crate::export::check_file_output(&path) {
        app.error = Some(format!("cannot export: {e}"));
        return;
    }
    let (scene, w, h) = match view_scene(app, app.export_settings.png_scale) {
        Ok(v) => v,
        Err(e) => {
            app.error = Some(e);
            return;
        }
    };
    #[cfg(target_arch = "wasm32")]
    super::web::start_export(
        app,
        crate::export::SteppedExport::view(scene, w, h),
        path.display().to_string(),
        "image/png",
    );
    #[cfg(not(target_arch = "wasm32"))]
    {
        let label = format!("exporting {}", path.display());
        app.export = Some(ExportJob::spawn(
            label,
            false,
            move |progress: &Progress| {
                progress
                    .total
                    .store(1, std::sync::atomic::Ordering::Relaxed);
                let mut renderer =
                    crate::headless::HeadlessRenderer::new().map_err(|e| e.to_string())?;
                let img = renderer
                    .render_scene(&scene, w, h)
                    .map_err(|e| e.to_string())?;
                let bytes = crate::headless::encode_png(&img).map_err(|e| e.to_string())?;
                crate::atomic_file::write(&path, &bytes)
                    .map_err(|e| format!("cannot write {}: {e}", path.display()))?;
                progress.done.store(1, std::sync::atomic::Ordering::Relaxed);
                Ok(format!("exported {} ({w}x{h})", path.display()))
            },
        ));
    }
}

/// Exports the run's SMC motion as an animated GIF ([`ExportSettings`]: its size, frames per
/// second and layers, by default 960x540 at 10 frames/s with `dpna render --frames time
/// --gif`'s layers), on a background thread through the headless renderer; in a browser, a
/// frame at a time on the page's device, then a download (`path` is its name).
pub fn export_gif(app: &mut DpnaApp, path: PathBuf) {
    #[cfg(target_arch = "wasm32")]
    match crate::export::SteppedExport::gif(
        app.run.clone(),
        crate::render::scene::FrameMode::Time,
        app.export_settings.gif_fps as f64,
        app.export_settings.gif_view_layers.then_some(app.layers),
        app.export_settings.gif_size.0,
        app.export_settings.gif_size.1,
    ) {
        Ok(task) => super::web::start_export(app, task, path.display().to_string(), "image/gif"),
        Err(e) => app.error = Some(format!("cannot export: {e}")),
    }
    #[cfg(not(target_arch = "wasm32"))]
    export_gif_native(app, path);
}

#[cfg(not(target_arch = "wasm32"))]
fn export_gif_native(app: &mut DpnaApp, path: PathBuf) {
    use crate::export::{ExportOptions, export};
    use crate::render::scene::FrameMode;
    if let Err(e) = crate::export::check_file_output(&path) {
        app.error = Some(format!("cannot export: {e}"));
        return;
    }
    let run = app.run.clone();
    let settings = app.export_settings;
    let layers = settings.gif_view_layers.then_some(app.layers);
    let label = format!("exporting {}", path.display());
    app.export = Some(ExportJob::spawn(label, true, move |progress: &Progress| {
        use std::sync::atomic::Ordering::Relaxed;
        let cancel = std::sync::Arc::new(std::sync::atomic::AtomicBool::new(false));
        let opts = ExportOptions {
            width: settings.gif_size.0,
            height: settings.gif_size.1,
            mode: FrameMode::Time,
            fps: settings.gif_fps as f64,
            layers,
            out_dir: None,
            gif: Some(path.clone()),
            cancel: Some(cancel.clone()),
        };
        let mut renderer = crate::headless::HeadlessRenderer::new().map_err(|e| e.to_string())?;
        let result = export(&mut renderer, &run, &opts, &mut |done, total| {
            progress.total.store(total, Relaxed);
            progress.done.store(done, Relaxed);
            if progress.cancel.load(Relaxed) {
                cancel.store(true, Relaxed);
            }
        });
        match result {
            Ok(stats) => Ok(format!(
                "exported {} ({} frames, {:.1} s)",
                path.display(),
                stats.frames,
                stats.wall_s
            )),
            Err(crate::export::ExportError::Cancelled) => {
                Ok(format!("export of {} cancelled", path.display()))
            }
            Err(e) => Err(e.to_string()),
        }
    }));
}

/// Takes a finished export's outcome into the status bar.
pub(super) fn poll_export(app: &mut DpnaApp) {
    let Some(job) = &app.export else {
        return;
    };
    match job.result.try_recv() {
        Ok(Ok(message)) => {
            app.info = Some(message);
            app.error = None;
            app.export = None;
        }
        Ok(Err(e)) => {
            app.error = Some(format!("export failed: {e}"));
            app.export = None;
        }
        Err(std::sync::mpsc::TryRecvError::Empty) => {}
        Err(std::sync::mpsc::TryRecvError::Disconnected) => {
            app.error = Some("export failed: its thread stopped".into());
            app.export = None;
        }
    }
}

/// Removes the recovery autosave.
pub(super) fn clear_recovery(app: &DpnaApp) {
    if let Some(p) = &app.recovery_file {
        let _ = std::fs::remove_file(p);
    }
}

#[cfg(not(target_arch = "wasm32"))]
fn browse(purpose: PathPurpose, current: &str) -> Option<PathBuf> {
    let start = PathBuf::from(current);
    let save = purpose != PathPurpose::Open;
    let mut d = match purpose {
        PathPurpose::Open | PathPurpose::Save => {
            rfd::FileDialog::new().add_filter("dpna world", &["toml"])
        }
        PathPurpose::ExportPng => rfd::FileDialog::new().add_filter("PNG image", &["png"]),
        PathPurpose::ExportGif => rfd::FileDialog::new().add_filter("animated GIF", &["gif"]),
    };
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

/// The path dialog's export options: the PNG's scale of the view, the GIF's size, rate and
/// layers.
fn export_options(
    ui: &mut egui::Ui,
    purpose: PathPurpose,
    s: &mut ExportSettings,
    view: Option<crate::render::Camera2D>,
) {
    match purpose {
        PathPurpose::ExportPng => {
            ui.horizontal(|ui| {
                ui.label("Size:");
                for k in [1, 2, 4] {
                    let px = view.map_or(String::new(), |c| {
                        format!(
                            " ({}x{})",
                            (c.viewport.x * k as f32).round(),
                            (c.viewport.y * k as f32).round()
                        )
                    });
                    ui.selectable_value(&mut s.png_scale, k, format!("{k}x the view{px}"));
                }
            });
            ui.small("The view's frame, layers and camera, as on screen.");
        }
        PathPurpose::ExportGif => {
            ui.horizontal(|ui| {
                ui.label("Size:");
                for size in GIF_SIZES {
                    ui.selectable_value(&mut s.gif_size, size, format!("{}x{}", size.0, size.1));
                }
            });
            ui.horizontal(|ui| {
                ui.label("Frames per second:");
                for fps in GIF_RATES {
                    ui.selectable_value(&mut s.gif_fps, fps, fps.to_string());
                }
            });
            ui.checkbox(
                &mut s.gif_view_layers,
                "The view's layers (else the motion's: world, robot, paths, DP and objective)",
            );
        }
        PathPurpose::Open | PathPurpose::Save => {}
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
                app.perform_discarding(action);
            }
            Some(2) => app.pending = None,
            _ => {}
        }
    }
    if let Some((mut text, purpose)) = app.path_dialog.clone() {
        let mut done: Option<Option<PathBuf>> = None;
        egui::Modal::new(egui::Id::unique("path_dialog")).show(ctx, |ui| {
            ui.heading(match purpose {
                PathPurpose::Open => "Open world",
                PathPurpose::Save => "Save world as",
                PathPurpose::ExportPng => "Export the view as PNG",
                PathPurpose::ExportGif => "Export the run as an animated GIF",
            });
            ui.horizontal(|ui| {
                // A name for screen readers (and tests): the field is the file's path.
                let label = ui.label("Path:");
                let r = ui
                    .add(egui::TextEdit::singleline(&mut text).desired_width(420.0))
                    .labelled_by(label.id);
                if r.lost_focus() && ui.input(|i| i.key_pressed(egui::Key::Enter)) {
                    done = Some(Some(PathBuf::from(text.trim())));
                }
                #[cfg(not(target_arch = "wasm32"))]
                if ui.button("Browse…").clicked() {
                    let asked = web_time::Instant::now();
                    match browse(purpose, &text) {
                        Some(p) => {
                            text = p.display().to_string();
                            app.path_note = None;
                        }
                        // Back at once, with nothing: no dialog could open (no desktop
                        // portal, as under a bare X server), not a user's cancel.
                        None if asked.elapsed() < std::time::Duration::from_millis(300) => {
                            app.path_note = Some(
                                "No file dialog is available here (no desktop portal): type \
                                 the path in the field."
                                    .to_owned(),
                            );
                        }
                        None => {}
                    }
                }
            });
            #[cfg(not(target_arch = "wasm32"))]
            if let Some(note) = &app.path_note {
                ui.colored_label(egui::Color32::from_rgb(230, 160, 40), note);
            }
            export_options(ui, purpose, &mut app.export_settings, app.camera);
            ui.horizontal(|ui| {
                let verb = match purpose {
                    PathPurpose::Open => "Open",
                    PathPurpose::Save => "Save",
                    PathPurpose::ExportPng | PathPurpose::ExportGif => "Export",
                };
                if ui.button(verb).clicked() {
                    done = Some(Some(PathBuf::from(text.trim())));
                }
                if ui.button("Cancel").clicked() {
                    done = Some(None);
                }
            });
        });
        if done.is_some() {
            #[cfg(not(target_arch = "wasm32"))]
            {
                app.path_note = None;
            }
        }
        match done {
            Some(Some(p)) => {
                app.path_dialog = None;
                match purpose {
                    PathPurpose::Open => open(app, p),
                    PathPurpose::Save => save_to(app, p),
                    PathPurpose::ExportPng => export_png(app, p),
                    PathPurpose::ExportGif => export_gif(app, p),
                }
            }
            Some(None) => app.path_dialog = None,
            None => app.path_dialog = Some((text, purpose)),
        }
    }
    if let Some((title, text)) = app.notice.clone() {
        egui::Modal::new(egui::Id::unique("notice")).show(ctx, |ui| {
            ui.heading(title);
            ui.label(text);
            ui.add_space(8.0);
            if ui.button("OK").clicked() {
                app.notice = None;
            }
        });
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

#[cfg(test)]
mod tests {
    use super::*;

    fn app() -> DpnaApp {
        let mut app = DpnaApp::new(DpnaApp::default_world(), None, None);
        app.replan_wait = std::time::Duration::from_secs(60);
        app
    }

    #[test]
    fn downloads_are_named_after_the_file_or_a_safe_form_of_the_world_name() {
        let mut app = app();
        assert_eq!(download_name(&app, "toml"), "S1.toml");
        app.world.name = "a/b: c é".into();
        assert_eq!(download_name(&app, "toml"), "a_b__c.toml");
        app.world.name = "///".into();
        assert_eq!(download_name(&app, "toml"), "world.toml");
        app.path = Some(PathBuf::from("some/dir/u_trap.toml"));
        assert_eq!(download_name(&app, "toml"), "u_trap.toml");
    }

    #[test]
    fn copy_link_puts_the_world_and_the_displacement_on_the_clipboard() {
        let mut app = app();
        app.go_to_displacement(3);
        let ctx = egui::Context::default();
        let mut output = ctx.run_ui(egui::RawInput::default(), |ui| {
            copy_link(&mut app, ui.ctx())
        });
        output.textures_delta.clear();
        let copied: Vec<&String> = output
            .platform_output
            .commands
            .iter()
            .filter_map(|c| match c {
                egui::OutputCommand::CopyText(t) => Some(t),
                _ => None,
            })
            .collect();
        assert_eq!(copied.len(), 1, "{:?}", output.platform_output.commands);
        let (page, fragment) = copied[0].split_once('#').unwrap();
        assert_eq!(page, crate::link::DEFAULT_BASE);
        let data = crate::link::parse_fragment(fragment).unwrap();
        assert_eq!(data.displacement, Some(3));
        assert_eq!(parse_world(&data.toml, "link").unwrap(), app.world);
    }

    #[test]
    fn a_loaded_world_opens_at_its_displacement_once_planned() {
        let mut app = app();
        let w = parse_world(crate::world::examples::find("u_trap").unwrap().toml, "u").unwrap();
        app.request(super::super::Pending::Load(Box::new(w.clone()), Some(2)));
        assert_eq!(app.world, w);
        assert_eq!(app.timeline.displacement, 2);
        assert!(app.path.is_none() && !app.dirty);
        // A displacement past the run's end shows the last one.
        app.perform(super::super::Pending::Load(Box::new(w), Some(100_000)));
        assert_eq!(app.timeline.displacement, app.run.displacement_count() - 1);
    }
}
