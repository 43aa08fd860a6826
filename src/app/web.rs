//! The application in a browser page (feature `web`, wasm32 only): the same [`DpnaApp`] as
//! the desktop window, started by eframe's web runner on `<canvas id="the_canvas_id">`, with
//! what a page does instead of a file system and threads:
//!
//! - the world comes from the link (`#world=…&m=…`, [`crate::link`]), else the browser's
//!   storage (the last world of the previous visit), else the built-in S1;
//! - Open is the browser's file picker (and a `.toml` dropped on the page), Save a download;
//! - Export view as PNG and run as GIF render through [`crate::headless::HeadlessRenderer`]
//!   on the page's own device and come as downloads ([`super::files`]);
//! - the tab's title says the world and displacement, and `<div id="status">` carries the
//!   same facts as `data-*` attributes for tests and scripts (`web/browser_test.py`).

use std::cell::RefCell;
use std::rc::Rc;

use wasm_bindgen::JsCast;
use wasm_bindgen::prelude::*;

use egui_wgpu::wgpu;

use super::worker::{ExportJob, Progress};
use super::{APP_ID, DpnaApp, Pending, Persisted};
use crate::export::{ExportStep, SteppedExport};
use crate::headless::HeadlessRenderer;
use crate::world::budget::MAX_FILE_BYTES;
use crate::world::{parse_world, world_text};

/// A file the user gave the page: its name, and its bytes or why they could not be read.
type Picked = (String, Result<Vec<u8>, String>);

/// What the page knows beyond the app: the backend in use and where the URL was.
#[derive(Debug, Default)]
pub struct WebState {
    /// `BrowserWebGpu` or `Gl`, as wgpu names the backend.
    pub backend: String,
    /// The URL's fragment as last acted on (a new one pasted in the same tab is opened).
    hash: String,
    /// Files picked with the file picker, waiting for the next frame: (name, text).
    inbox: Rc<RefCell<Vec<Picked>>>,
    /// The title and status last written to the page.
    shown: String,
    /// A frame has been drawn (the first one sets `data-first-world-ms`).
    drawn: bool,
    /// The app's egui context (callbacks from the page ask it for a frame).
    ctx: egui::Context,
    /// `?selfcheck`: the plan reports of the examples done so far (one per frame).
    selfcheck: Option<Vec<(String, serde_json::Value)>>,
    /// File > Export on the page's device.
    exports: Exports,
}

/// Exports in a page: a [`HeadlessRenderer`] on the page's own device (made at the first
/// export), and the export it is stepping through, a frame per page frame.
#[derive(Default)]
struct Exports {
    /// The page's device, queue and adapter (eframe's), until the renderer is made of them.
    gpu: Option<(wgpu::Device, wgpu::Queue, wgpu::AdapterInfo)>,
    renderer: Option<HeadlessRenderer>,
    running: Option<RunningExport>,
}

impl std::fmt::Debug for Exports {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Exports")
            .field("renderer", &self.renderer.is_some())
            .field("running", &self.running.as_ref().map(|r| &r.name))
            .finish()
    }
}

/// An export being stepped: what it makes, the download it becomes, and the status bar's job.
struct RunningExport {
    task: SteppedExport,
    /// The download's file name.
    name: String,
    mime: &'static str,
    /// The status bar's progress and Cancel.
    progress: std::sync::Arc<Progress>,
    /// Where the outcome goes ([`super::files::poll_export`] shows it).
    done: std::sync::mpsc::Sender<Result<String, String>>,
}

/// Starts `task`, to be downloaded as `name` (`mime`) when its last frame is in; the status
/// bar shows its progress (and Cancel, for more than one frame).
pub(super) fn start_export(
    app: &mut DpnaApp,
    task: SteppedExport,
    name: String,
    mime: &'static str,
) {
    let (job, done) = ExportJob::new(format!("exporting {name}"), task.total() > 1);
    job.progress
        .total
        .store(task.total(), std::sync::atomic::Ordering::Relaxed);
    app.web.exports.running = Some(RunningExport {
        task,
        name,
        mime,
        progress: std::sync::Arc::clone(&job.progress),
        done,
    });
    app.export = Some(job);
    app.web.ctx.request_repaint();
}

/// Advances the running export by one frame; when it is complete, offers the download.
fn step_export(app: &mut DpnaApp) {
    use std::sync::atomic::Ordering::Relaxed;
    let exports = &mut app.web.exports;
    let Some(x) = exports.running.as_mut() else {
        return;
    };
    if x.progress.cancel.load(Relaxed) {
        let _ = x.done.send(Ok(format!("export of {} cancelled", x.name)));
        exports.running = None;
        return;
    }
    // The first export makes the renderer from the page's device (not at start-up).
    if exports.renderer.is_none()
        && let Some((device, queue, info)) = exports.gpu.take()
    {
        exports.renderer = Some(HeadlessRenderer::on_device(device, queue, info));
    }
    let Some(renderer) = exports.renderer.as_mut() else {
        let _ = x.done.send(Err("the page has no graphics device".into()));
        exports.running = None;
        return;
    };
    let outcome = match x.task.step(renderer) {
        Ok(ExportStep::Working { done, total }) => {
            x.progress.done.store(done, Relaxed);
            x.progress.total.store(total, Relaxed);
            return;
        }
        Ok(ExportStep::Done(bytes)) => download(&x.name, x.mime, &bytes)
            .map(|()| format!("downloaded {} ({} kB)", x.name, bytes.len().div_ceil(1000)))
            .map_err(|e| format!("cannot download {}: {e}", x.name)),
        Err(e) => Err(e.to_string()),
    };
    let _ = x.done.send(outcome);
    exports.running = None;
}

/// The page's `window`. Every page has one.
fn window() -> web_sys::Window {
    web_sys::window().expect("a page has a window")
}

/// The URL's query (`?backend=gl`) and fragment (`#world=…`).
struct Url {
    force_gl: bool,
    /// `?selfcheck`: plan every built-in world and publish the reports (`data-selfcheck`).
    selfcheck: bool,
    /// `?frame_stats=N`: the scripted measurement of `dpna gui --frame-stats N`.
    frame_stats: Option<usize>,
    hash: String,
}

impl Url {
    fn read() -> Self {
        let location = window().location();
        let search = location.search().unwrap_or_default();
        let force_gl = search
            .trim_start_matches('?')
            .split('&')
            .any(|p| p == "backend=gl");
        let frame_stats = search
            .trim_start_matches('?')
            .split('&')
            .find_map(|p| p.strip_prefix("frame_stats="))
            .and_then(|n| n.parse::<usize>().ok())
            .map(|n| n.clamp(1, 100_000));
        let selfcheck = search
            .trim_start_matches('?')
            .split('&')
            .any(|p| p == "selfcheck");
        Self {
            force_gl,
            selfcheck,
            frame_stats,
            hash: location.hash().unwrap_or_default(),
        }
    }
}

/// Writes `text` into the page's `#loading` element (shown over the canvas until the app
/// runs), for errors before the app exists.
fn show_loading_text(text: &str) {
    if let Some(el) = window()
        .document()
        .and_then(|d| d.get_element_by_id("loading"))
    {
        el.set_text_content(Some(text));
    }
}

/// Starts the app on the page: what `dpna-web`'s `main` calls.
pub fn start() {
    let _ = eframe::WebLogger::init(log::LevelFilter::Warn);
    let url = Url::read();
    let mut options = eframe::WebOptions::default();
    if url.force_gl
        && let egui_wgpu::WgpuSetup::CreateNew(setup) = &mut options.wgpu_options.wgpu_setup
    {
        setup.instance_descriptor.backends = egui_wgpu::wgpu::Backends::GL;
    }
    wasm_bindgen_futures::spawn_local(async move {
        let Some(canvas) = window()
            .document()
            .and_then(|d| d.get_element_by_id("the_canvas_id"))
            .and_then(|e| e.dyn_into::<web_sys::HtmlCanvasElement>().ok())
        else {
            show_loading_text("dpna: the page has no <canvas id=\"the_canvas_id\">");
            return;
        };
        let started = eframe::WebRunner::new()
            .start(
                canvas,
                options,
                Box::new(move |cc| Ok(Box::new(create(cc, url)?))),
            )
            .await;
        match started {
            Ok(()) => {
                if let Some(el) = window()
                    .document()
                    .and_then(|d| d.get_element_by_id("loading"))
                {
                    el.remove();
                }
            }
            Err(e) => {
                let text = e.as_string().unwrap_or_else(|| format!("{e:?}"));
                show_loading_text(&format!("dpna could not start: {text}"));
                set_status(&[("init-error", &text)]);
            }
        }
    });
}

/// The app on the page's device: the world of the link, else the last one, else S1.
fn create(
    cc: &eframe::CreationContext<'_>,
    url: Url,
) -> Result<DpnaApp, Box<dyn std::error::Error + Send + Sync>> {
    let rs = cc
        .wgpu_render_state
        .as_ref()
        .ok_or("eframe started without a wgpu render state")?;
    super::install_renderer(rs, &cc.egui_ctx);
    let backend = format!("{:?}", rs.adapter.get_info().backend);
    // A measuring session starts from S1 and the defaults, as on desktop.
    let persisted = cc
        .storage
        .filter(|_| url.frame_stats.is_none())
        .and_then(|s| eframe::get_value::<Persisted>(s, APP_ID));
    let restored = persisted
        .as_ref()
        .and_then(|p| p.last_world.as_ref())
        .and_then(|t| parse_world(t, "the last world").ok());
    let dirty = persisted.as_ref().is_some_and(|p| p.last_world_dirty);
    let reopened = restored.is_some();
    let mut app = match restored {
        Some(w) => {
            let mut app = DpnaApp::new(w, None, None);
            app.dirty = dirty;
            app
        }
        None => DpnaApp::new(DpnaApp::default_world(), None, None),
    };
    if let Some(p) = &persisted {
        app.restore(p);
        // The last world comes back where it was left (its run is planned by now).
        if reopened && let Some(m) = p.last_displacement {
            app.go_to_displacement(m);
        }
    }
    app.web = WebState {
        backend,
        ctx: cc.egui_ctx.clone(),
        selfcheck: url.selfcheck.then(Vec::new),
        exports: Exports {
            gpu: Some((rs.device.clone(), rs.queue.clone(), rs.adapter.get_info())),
            ..Exports::default()
        },
        ..WebState::default()
    };
    app.field_drawn = crate::render::Renderer::supports_field_on(&rs.device);
    app.frame_stats = url
        .frame_stats
        .map(|n| super::stats::FrameStats::new(n, app.web.backend.clone(), false));
    open_link(&mut app, &url.hash);
    Ok(app)
}

/// Opens the world of a share link's fragment, at its displacement; a broken link leaves the
/// world as it is and says why. A fragment without a world is ignored.
fn open_link(app: &mut DpnaApp, hash: &str) {
    app.web.hash = hash.to_owned();
    if !crate::link::has_world(hash) {
        return;
    }
    let opened = crate::link::parse_fragment(hash)
        .map_err(|e| e.to_string())
        .and_then(|data| {
            parse_world(&data.toml, "the link")
                .map(|w| (w, data.displacement))
                .map_err(|e| e.to_string())
        });
    match opened {
        Ok((world, m)) => {
            // Links open without asking: the work they replace is in the browser's storage
            // only when saved (downloaded), so an unsaved world is offered a save first.
            app.request(Pending::Load(Box::new(world), m));
        }
        Err(e) => {
            let default = DpnaApp::default_world();
            app.notice = Some((
                "This link could not be opened".to_owned(),
                format!("{e}\n\nShowing the built-in “{}” instead.", default.name),
            ));
            app.request(Pending::Load(Box::new(default), None));
        }
    }
}

/// `?selfcheck`: plans the next built-in world with DPNA as `dpna plan --json --no-trajectory`
/// does, and once all are done publishes `{stem: report}` as `data-selfcheck` (what
/// `web/browser_test.py` compares with the native build's reports).
fn selfcheck_step(app: &mut DpnaApp) {
    let Some(done) = app.web.selfcheck.as_mut() else {
        return;
    };
    let examples = crate::world::examples::EXAMPLES;
    if let Some(e) = examples.get(done.len()) {
        let report = parse_world(e.toml, e.stem)
            .map(|w| {
                let run = crate::sim::simulate(&w, crate::planner::PlannerKind::Dpna);
                serde_json::to_value(crate::report::plan_report(&run, false))
                    .unwrap_or_else(|err| serde_json::json!({ "error": err.to_string() }))
            })
            .unwrap_or_else(|err| serde_json::json!({ "error": err.to_string() }));
        done.push((e.stem.to_owned(), report));
        app.web.ctx.request_repaint();
        if done.len() == examples.len() {
            let all: serde_json::Map<String, serde_json::Value> = done.iter().cloned().collect();
            set_status(&[("selfcheck", &serde_json::Value::Object(all).to_string())]);
        }
    }
}

/// Called at the start of every frame: files picked, a new link pasted into this tab, the
/// next frame of an export.
pub(super) fn begin_frame(app: &mut DpnaApp) {
    selfcheck_step(app);
    step_export(app);
    let picked: Vec<_> = app.web.inbox.borrow_mut().drain(..).collect();
    for (name, bytes) in picked {
        // The file's errors name it (file:line:col), as on desktop.
        let opened = bytes
            .map_err(|e| format!("cannot open {name}: {e}"))
            .and_then(|b| world_text(b, &name).map_err(|e| e.to_string()))
            .and_then(|t| parse_world(&t, &name).map_err(|e| e.to_string()));
        match opened {
            Ok(w) => app.open_picked(w),
            Err(e) => app.error = Some(e),
        }
    }
    let hash = window().location().hash().unwrap_or_default();
    if hash != app.web.hash {
        open_link(app, &hash);
    }
}

/// Called at the end of every frame: the tab's title and the status element (`data-backend`,
/// `-world`, `-m`, `-displacements`, `-replanning`, `-notice`, `-field`, `-exporting` and
/// `-message`, the status bar's error or information).
pub(super) fn end_frame(app: &mut DpnaApp, title: &str) {
    if !app.web.drawn {
        app.web.drawn = true;
        // Milliseconds from navigation to the first frame with the world in it.
        let now = window().performance().map_or(0.0, |p| p.now());
        set_status(&[("first-world-ms", &format!("{now:.0}"))]);
    }
    // The title names the world and the displacement; the rest changes with these.
    let notice = app
        .notice
        .as_ref()
        .map(|(t, b)| format!("{t}: {b}"))
        .unwrap_or_default();
    let replanning = app.replanning().to_string();
    let exporting = app.exporting().to_string();
    let message = app
        .error
        .as_ref()
        .or(app.info.as_ref())
        .cloned()
        .unwrap_or_default();
    let shown = format!("{title}|{notice}|{replanning}|{exporting}|{message}");
    if shown == app.web.shown {
        return;
    }
    app.web.shown = shown;
    if let Some(d) = window().document() {
        d.set_title(title);
    }
    set_status(&[
        ("backend", &app.web.backend),
        ("world", &app.world.name),
        ("m", &app.timeline.displacement.to_string()),
        ("displacements", &app.run.displacement_count().to_string()),
        ("replanning", &replanning),
        ("notice", &notice),
        ("field", &app.field_drawn.to_string()),
        ("exporting", &exporting),
        ("message", &message),
    ]);
}

/// A `?frame_stats=N` measurement has ended: its figures go to `data-frame-stats` (and the
/// console).
pub(super) fn frame_stats_done(summary: &str) {
    log::warn!("{summary}");
    set_status(&[("frame-stats", summary)]);
}

/// Sets `data-<name>` = value of the page's `#status` element (when the page has one).
fn set_status(attrs: &[(&str, &str)]) {
    if let Some(el) = window()
        .document()
        .and_then(|d| d.get_element_by_id("status"))
    {
        for (name, value) in attrs {
            let _ = el.set_attribute(&format!("data-{name}"), value);
        }
    }
}

/// The page's URL without its fragment: the base of the links File > Copy link writes.
pub(super) fn page_url() -> String {
    let href = window().location().href().unwrap_or_default();
    href.split('#').next().unwrap_or_default().to_owned()
}

/// Opens the browser's file picker for a `.toml`; the file's text reaches the app at the
/// next frame ([`begin_frame`]), which opens it as File > Open does.
pub(super) fn pick_file(app: &mut DpnaApp) {
    app.info = Some("choose a world file (.toml) in the browser's dialog".to_owned());
    let Some(document) = window().document() else {
        return;
    };
    let Ok(input) = document
        .create_element("input")
        .map(|e| e.unchecked_into::<web_sys::HtmlInputElement>())
    else {
        return;
    };
    input.set_type("file");
    input.set_accept(".toml,text/plain");
    let inbox = Rc::clone(&app.web.inbox);
    let ctx = app.web.ctx.clone();
    let picked = input.clone();
    let on_change = Closure::<dyn FnMut()>::new(move || {
        let Some(file) = picked.files().and_then(|f| f.get(0)) else {
            return;
        };
        let (inbox, ctx) = (Rc::clone(&inbox), ctx.clone());
        wasm_bindgen_futures::spawn_local(async move {
            let name = file.name();
            // A huge file is refused before it is read into memory (parse_world refuses
            // anything over the limit that gets that far).
            let bytes = if file.size() > MAX_FILE_BYTES as f64 {
                Err(format!(
                    "larger than a world file may be ({MAX_FILE_BYTES} bytes)"
                ))
            } else {
                wasm_bindgen_futures::JsFuture::from(file.array_buffer())
                    .await
                    .map(|b| js_sys::Uint8Array::new(&b).to_vec())
                    .map_err(|_| "the browser could not read it".to_owned())
            };
            inbox.borrow_mut().push((name, bytes));
            ctx.request_repaint();
        });
    });
    input.set_onchange(Some(on_change.as_ref().unchecked_ref()));
    // The input lives as long as the page may call it back.
    on_change.forget();
    input.click();
}

/// Reads a file dropped on the page; it opens at the next frame, as a picked one does.
pub(super) fn read_dropped(app: &mut DpnaApp, file: egui::DroppedFileHandle) {
    app.info = Some(format!("reading {}…", file.path().display()));
    let (inbox, ctx) = (Rc::clone(&app.web.inbox), app.web.ctx.clone());
    wasm_bindgen_futures::spawn_local(async move {
        let name = file.path().display().to_string();
        let bytes = file.bytes_async().await;
        inbox.borrow_mut().push((name, bytes));
        ctx.request_repaint();
    });
}

/// Offers `bytes` to the user as a download named `name`.
pub(super) fn download(name: &str, mime: &str, bytes: &[u8]) -> Result<(), String> {
    let js = |e: JsValue| format!("{e:?}");
    let array = js_sys::Array::new();
    array.push(&js_sys::Uint8Array::from(bytes));
    let props = web_sys::BlobPropertyBag::new();
    props.set_type(mime);
    let blob = web_sys::Blob::new_with_u8_array_sequence_and_options(&array, &props).map_err(js)?;
    let url = web_sys::Url::create_object_url_with_blob(&blob).map_err(js)?;
    let document = window().document().ok_or("the page has no document")?;
    let a = document
        .create_element("a")
        .map_err(js)?
        .unchecked_into::<web_sys::HtmlAnchorElement>();
    a.set_href(&url);
    a.set_download(name);
    a.click();
    // The download reads the object URL after this returns: it is freed a minute later.
    let revoke = Closure::once_into_js(move || {
        let _ = web_sys::Url::revoke_object_url(&url);
    });
    window()
        .set_timeout_with_callback_and_timeout_and_arguments_0(revoke.unchecked_ref(), 60_000)
        .map_err(js)?;
    Ok(())
}
