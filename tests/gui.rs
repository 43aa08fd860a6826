//! The application driven with egui_kittest: stepping, drawing an obstacle with the mouse,
//! undo, save and reload, and one snapshot of the main window on S1 (wgpu on the CPU
//! adapter, lavapipe).
#![cfg(feature = "gui")]

use dpna::app::{DpnaApp, install_renderer};
use egui::{Event, Key, Modifiers, PointerButton, Pos2};
use egui_kittest::Harness;
use egui_kittest::kittest::Queryable;
use egui_kittest::wgpu::{WgpuTestRenderer, create_render_state, default_wgpu_setup};

fn app() -> DpnaApp {
    let mut a = DpnaApp::new(DpnaApp::default_world(), None, None);
    // Replans run on a thread; wait for each here so every frame shows its edit's plan.
    a.replan_wait = std::time::Duration::from_secs(120);
    a
}

fn temp_dir(name: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("dpna-gui-{name}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn harness(app: DpnaApp, wgpu: bool) -> Harness<'static, DpnaApp> {
    let mut b = Harness::builder().with_size([1280.0, 800.0]);
    if wgpu {
        let rs = create_render_state(
            default_wgpu_setup(),
            egui_wgpu::RendererOptions::PREDICTABLE,
        );
        b = b.renderer(WgpuTestRenderer::from_render_state(rs.clone()));
        let h = b.build_ui_state(|ui, app: &mut DpnaApp| app.show(ui), app);
        install_renderer(&rs, &h.ctx);
        return h;
    }
    b.build_ui_state(|ui, app: &mut DpnaApp| app.show(ui), app)
}

#[test]
fn arrow_keys_step_the_displacement() {
    let mut h = harness(app(), false);
    h.run();
    assert_eq!(h.state().timeline.displacement, 0);
    h.key_press(Key::ArrowRight);
    h.run();
    assert_eq!(h.state().timeline.displacement, 1);
    h.key_press(Key::ArrowRight);
    h.key_press(Key::ArrowRight);
    h.run();
    assert_eq!(h.state().timeline.displacement, 3);
    h.key_press(Key::ArrowLeft);
    h.run();
    assert_eq!(h.state().timeline.displacement, 2);
    // The window title follows (DESIGN.md section 7).
    assert_eq!(h.state().window_title(), "dpna: S1, m = 2 / 10");
}

#[test]
fn draw_a_rectangle_then_undo_then_save_and_reload() {
    let mut h = harness(app(), false);
    settle(&mut h);
    let before_obstacles = h.state().world.obstacles.len();
    let before_waypoints = h.state().run.waypoints.clone();
    let mid = before_waypoints[before_waypoints.len() / 2];
    let ctx = h.ctx.clone();
    let a = h
        .state()
        .world_to_screen(&ctx, mid - glam::Vec2::splat(0.8))
        .expect("view drawn");
    let b = h
        .state()
        .world_to_screen(&ctx, mid + glam::Vec2::splat(0.8))
        .expect("view drawn");

    h.key_press(Key::R); // the rectangle tool
    h.run();
    drag(&mut h, a, b);
    assert_eq!(
        h.state().world.obstacles.len(),
        before_obstacles + 1,
        "{:?}",
        h.state().error
    );
    assert_ne!(
        h.state().run.waypoints,
        before_waypoints,
        "the plan changed"
    );
    assert!(h.state().dirty);

    h.key_press_modifiers(Modifiers::COMMAND, Key::Z);
    h.run();
    assert_eq!(h.state().world.obstacles.len(), before_obstacles);
    assert_eq!(h.state().run.waypoints, before_waypoints);
    h.key_press_modifiers(Modifiers::COMMAND, Key::Y);
    h.run();
    assert_eq!(h.state().world.obstacles.len(), before_obstacles + 1);

    let dir = std::env::temp_dir().join(format!("dpna-gui-test-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("edited.toml");
    h.state_mut().save_to(path.clone());
    h.run();
    assert!(!h.state().dirty);
    let saved = h.state().world.clone();
    let reloaded = dpna::world::load_world(&path).unwrap();
    assert_eq!(reloaded, saved);
    h.state_mut().open_path(path.clone());
    h.run();
    assert_eq!(h.state().world, saved);
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn invalid_edit_is_a_message_not_a_panic() {
    let mut a = app();
    let mut w = a.world.clone();
    let o = w.obstacles[0].aabb();
    w.goals = vec![(o.0 + o.1) * 0.5];
    assert!(!a.apply_edit(w, None));
    assert!(a.error.as_deref().unwrap_or("").contains("edit rejected"));
}

/// Runs frames until the panels have their sizes, so that the view's rectangle (and with it
/// every world point's screen position) no longer moves.
fn settle(h: &mut Harness<'static, DpnaApp>) {
    let mut last = None;
    for _ in 0..50 {
        h.step();
        let rect = h.state().view_rect;
        if rect.is_some() && rect == last {
            return;
        }
        last = rect;
    }
    panic!("the layout did not settle: {last:?}");
}

fn drag(h: &mut Harness<'static, DpnaApp>, a: Pos2, b: Pos2) {
    h.hover_at(a);
    h.run();
    h.drag_at(a);
    h.run();
    for i in 1..=4 {
        h.hover_at(a + (b - a) * (i as f32 / 4.0));
        h.run();
    }
    h.event(Event::PointerButton {
        pos: b,
        button: PointerButton::Primary,
        pressed: false,
        modifiers: Modifiers::NONE,
    });
    h.run();
    h.remove_cursor();
    h.run();
}

#[test]
fn snapshot_main_window_s1() {
    let mut a = app();
    a.show_timings = false;
    let mid = a.run.displacements.len() / 2;
    a.go_to_displacement(mid);
    let mut h = harness(a, true);
    h.run();
    h.snapshot("app_s1_middle");
}

#[test]
fn snapshot_plots_panel_s1() {
    let mut a = app();
    let mid = a.run.displacements.len() / 2;
    a.go_to_displacement(mid);
    a.timeline.time = a.run.displacements[mid].time;
    let mut h = Harness::builder().with_size([1200.0, 240.0]);
    let rs = create_render_state(
        default_wgpu_setup(),
        egui_wgpu::RendererOptions::PREDICTABLE,
    );
    h = h.renderer(WgpuTestRenderer::from_render_state(rs));
    let mut h = h.build_ui_state(|ui, app: &mut DpnaApp| app.plots_panel(ui), a);
    h.run();
    h.snapshot("app_plots_s1");
}

/// A parameter edit that would blow the run's budget (dt at the panel's minimum: 300
/// displacements of 50 000 steps) is refused with the budget's reason; the world stays.
#[test]
fn an_edit_beyond_the_budget_is_refused_with_its_reason() {
    let mut h = harness(app(), false);
    h.run();
    let before = h.state().world.clone();
    let mut w = before.clone();
    w.controller.dt = 1e-4;
    assert!(!h.state_mut().apply_edit(w, None));
    let error = h.state().error.clone().unwrap_or_default();
    assert!(
        error.contains("edit rejected") && error.contains("lower max_displacements to at most"),
        "{error}"
    );
    assert_eq!(h.state().world, before);
}

/// An edit whose replan is slow is applied at once, the old run stays on screen and frames go
/// on being drawn while the plan is made in the background; then the new run replaces it.
#[test]
fn a_slow_replan_runs_in_the_background_while_frames_go_on() {
    let mut a = app();
    a.replan_wait = std::time::Duration::ZERO;
    let mut h = harness(a, false);
    h.run();
    // A replan that takes long: no obstacles, and the largest candidate count allowed (with
    // as many displacements as the run's memory budget then allows).
    let mut w = h.state().world.clone();
    w.obstacles.clear();
    w.planner.candidates = 100_000;
    w.planner.max_displacements = 30;
    let before = h.state().run.waypoints.clone();
    assert!(h.state_mut().apply_edit(w.clone(), None));
    // The edit is in the world at once; the frame did not wait for its plan.
    assert_eq!(h.state().world, w);
    assert!(h.state().replanning(), "the replan runs in the background");
    assert_ne!(h.state().run.world, w, "the old run is still on screen");
    h.step();
    assert!(
        h.state().replanning(),
        "a frame was drawn while the replan still runs"
    );
    assert_ne!(h.state().run.world, w, "and it showed the old run");
    let end = std::time::Instant::now() + std::time::Duration::from_secs(300);
    while h.state().replanning() && std::time::Instant::now() < end {
        h.step();
        std::thread::sleep(std::time::Duration::from_millis(5));
    }
    assert!(!h.state().replanning());
    assert_eq!(h.state().run.world, w, "the run is the edited world's");
    assert_ne!(h.state().run.waypoints, before);
}

#[test]
fn export_view_png_and_run_gif_from_the_app() {
    let mut h = harness(app(), false);
    h.run();
    let dir = temp_dir("export");
    let png = dir.join("view.png");
    h.state_mut().export_png(png.clone());
    assert!(h.state().exporting());
    assert!(
        h.state_mut()
            .wait_for_export(std::time::Duration::from_secs(120))
    );
    assert_eq!(h.state().error, None);
    let img = image::open(&png).expect("a PNG").to_rgba8();
    let view = h.state().view_rect.expect("view drawn");
    let ppp = h.ctx.pixels_per_point();
    assert_eq!(
        img.dimensions(),
        (
            (view.width() * ppp).round() as u32,
            (view.height() * ppp).round() as u32
        )
    );
    // Not blank, not black: the light background fills most of it, and the dark obstacles
    // are there.
    let dark = img
        .pixels()
        .filter(|p| p.0[..3].iter().all(|c| *c < 100))
        .count();
    let light = img
        .pixels()
        .filter(|p| p.0[..3].iter().all(|c| *c > 200))
        .count();
    let total = (img.width() * img.height()) as usize;
    assert!(dark > 1000, "{dark} dark pixels");
    assert!(light > total / 3, "{light} light pixels of {total}");

    let gif = dir.join("run.gif");
    h.state_mut().export_gif(gif.clone());
    assert!(
        h.state_mut()
            .wait_for_export(std::time::Duration::from_secs(600))
    );
    assert_eq!(h.state().error, None);
    let bytes = std::fs::read(&gif).unwrap();
    assert!(bytes.starts_with(b"GIF89a"));
    let frames = image::AnimationDecoder::into_frames(
        image::codecs::gif::GifDecoder::new(std::io::Cursor::new(bytes)).unwrap(),
    )
    .count();
    let expect = (h.state().run.duration() * 10.0).floor() as usize;
    assert!(
        frames.abs_diff(expect) <= 2,
        "{frames} frames, about {expect} expected"
    );
    assert!(
        std::fs::read_dir(&dir).unwrap().count() == 2,
        "no temporary files left"
    );

    // A cancelled GIF export writes nothing and says so.
    let cancelled = dir.join("cancelled.gif");
    h.state_mut().export_gif(cancelled.clone());
    h.state_mut().cancel_export();
    assert!(
        h.state_mut()
            .wait_for_export(std::time::Duration::from_secs(600))
    );
    assert_eq!(h.state().error, None);
    assert!(
        h.state()
            .info
            .as_deref()
            .unwrap_or("")
            .contains("cancelled")
    );
    assert!(!cancelled.exists());
    assert!(
        std::fs::read_dir(&dir).unwrap().count() == 2,
        "no temporary files left"
    );

    // The export options: the view at 2x, and a GIF of another size and rate.
    let png2 = dir.join("view2.png");
    h.state_mut().export_settings.png_scale = 2;
    h.state_mut().export_png(png2.clone());
    assert!(
        h.state_mut()
            .wait_for_export(std::time::Duration::from_secs(120))
    );
    let img2 = image::open(&png2).expect("a PNG").to_rgba8();
    assert_eq!(img2.dimensions(), (2 * img.width(), 2 * img.height()));
    let small = dir.join("small.gif");
    h.state_mut().export_settings.gif_size = (640, 360);
    h.state_mut().export_settings.gif_fps = 5;
    h.state_mut().export_gif(small.clone());
    assert!(
        h.state_mut()
            .wait_for_export(std::time::Duration::from_secs(600))
    );
    assert_eq!(h.state().error, None);
    let decoder =
        image::codecs::gif::GifDecoder::new(std::io::Cursor::new(std::fs::read(&small).unwrap()))
            .unwrap();
    assert_eq!(image::ImageDecoder::dimensions(&decoder), (640, 360));
    let frames = image::AnimationDecoder::into_frames(decoder).count();
    let expect = (h.state().run.duration() * 5.0).floor() as usize;
    assert!(
        frames.abs_diff(expect) <= 2,
        "{frames} frames at 5/s, about {expect}"
    );
    for f in [&png2, &small] {
        std::fs::remove_file(f).unwrap();
    }
    // The default folder is the user's, not the repository's worlds/.
    let default = dpna::app::export_dir();
    assert!(!default.ends_with("worlds"), "{default:?}");
    assert!(default.is_dir());

    // A path that cannot be written is refused before any work, with a message (no panic,
    // no export started); so is a directory given as the file.
    for bad in [dir.join("missing-dir").join("x.png"), dir.clone()] {
        h.state_mut().export_png(bad.clone());
        assert!(!h.state().exporting(), "no export started for {bad:?}");
        let error = h.state().error.clone().unwrap_or_default();
        assert!(error.contains("cannot export"), "{error}");
        h.state_mut().export_gif(bad);
        assert!(!h.state().exporting());
    }
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn wheel_zooms_around_the_cursor_and_pan_drags() {
    let mut h = harness(app(), false);
    settle(&mut h);
    let ctx = h.ctx.clone();
    let anchor = h.state().run.waypoints[0];
    let at = h.state().world_to_screen(&ctx, anchor).unwrap();
    h.hover_at(at);
    h.run();
    h.event(Event::MouseWheel {
        unit: egui::MouseWheelUnit::Line,
        delta: egui::vec2(0.0, 3.0),
        modifiers: Modifiers::NONE,
        phase: egui::TouchPhase::Move,
        source: egui::MouseWheelSource::Wheel,
    });
    // egui smooths wheel scrolling over a few frames.
    h.run_steps(30);
    let after = h.state().world_to_screen(&ctx, anchor).unwrap();
    assert!(
        (after - at).length() < 2.0,
        "zoom keeps the point under the cursor: {at:?} -> {after:?}"
    );
    let other = anchor + glam::Vec2::new(5.0, 0.0);
    let a0 = h.state().world_to_screen(&ctx, other).unwrap();
    assert!(
        (a0 - after).length() > 60.0,
        "zoomed in: 5 world units are far apart"
    );

    h.state_mut().tool = dpna::app::Tool::Pan;
    h.run();
    let before = h.state().world_to_screen(&ctx, anchor).unwrap();
    drag(&mut h, before, before + egui::vec2(40.0, 25.0));
    let moved = h.state().world_to_screen(&ctx, anchor).unwrap();
    assert!(
        (moved - (before + egui::vec2(40.0, 25.0))).length() < 2.0,
        "{before:?} -> {moved:?}"
    );
}

#[test]
fn circle_and_goal_tools_edit_the_world() {
    let mut h = harness(app(), false);
    settle(&mut h);
    let ctx = h.ctx.clone();
    let n = h.state().world.obstacles.len();
    // A free spot in S1's lower right corner.
    let free = glam::Vec2::new(35.0, 5.0);
    let a = h.state().world_to_screen(&ctx, free).unwrap();
    h.state_mut().tool = dpna::app::Tool::Circle;
    h.run();
    drag(&mut h, a, a + egui::vec2(12.0, 0.0));
    assert_eq!(
        h.state().world.obstacles.len(),
        n + 1,
        "{:?}",
        h.state().error
    );
    assert!(matches!(
        h.state().world.obstacles[n],
        dpna::world::Shape::Circle { .. }
    ));

    let goal = *h.state().world.goals.last().unwrap();
    let new_goal = goal + glam::Vec2::new(-2.0, -1.0);
    let g0 = h.state().world_to_screen(&ctx, goal).unwrap();
    let g1 = h.state().world_to_screen(&ctx, new_goal).unwrap();
    h.state_mut().tool = dpna::app::Tool::Goal;
    h.run();
    drag(&mut h, g0, g1);
    let moved = *h.state().world.goals.last().unwrap();
    assert!((moved - new_goal).length() < 0.2, "goal at {moved}");
    assert!(
        (h.state().run.world.goals.last().unwrap() - moved).length() < 1e-6,
        "replanned to the new goal"
    );
    h.key_press_modifiers(Modifiers::COMMAND, Key::Z);
    h.run();
    assert_eq!(*h.state().world.goals.last().unwrap(), goal);
}

fn click(h: &mut Harness<'static, DpnaApp>, p: Pos2) {
    h.hover_at(p);
    h.run();
    h.drag_at(p);
    h.run();
    h.event(Event::PointerButton {
        pos: p,
        button: PointerButton::Primary,
        pressed: false,
        modifiers: Modifiers::NONE,
    });
    h.run();
}

#[test]
fn polygon_and_start_tools_edit_the_world() {
    let mut h = harness(app(), false);
    settle(&mut h);
    let ctx = h.ctx.clone();
    let n = h.state().world.obstacles.len();
    h.state_mut().tool = dpna::app::Tool::Polygon;
    h.run();
    for c in [(34.0, 4.0), (38.0, 4.0), (38.0, 8.0)] {
        let p = h
            .state()
            .world_to_screen(&ctx, glam::Vec2::new(c.0, c.1))
            .unwrap();
        click(&mut h, p);
    }
    assert_eq!(h.state().world.obstacles.len(), n, "not closed yet");
    h.key_press(Key::Enter);
    h.run();
    assert_eq!(
        h.state().world.obstacles.len(),
        n + 1,
        "{:?}",
        h.state().error
    );
    match &h.state().world.obstacles[n] {
        dpna::world::Shape::Polygon(v) => assert_eq!(v.len(), 3),
        other => panic!("expected a polygon, got {other:?}"),
    }

    let target = glam::Vec2::new(7.0, 4.0);
    let p = h.state().world_to_screen(&ctx, target).unwrap();
    h.state_mut().tool = dpna::app::Tool::Start;
    h.run();
    click(&mut h, p);
    let start = h.state().world.start.position;
    assert!((start - target).length() < 0.2, "start at {start}");
    assert!(
        (h.state().run.waypoints[0] - start).length() < 1e-4,
        "the run starts there"
    );
}

/// The app on S1 with one unsaved edit (an obstacle removed), and the world it then has.
fn with_an_unsaved_edit() -> (Harness<'static, DpnaApp>, dpna::world::World) {
    let mut h = harness(app(), false);
    h.run();
    let mut w = h.state().world.clone();
    w.obstacles.pop();
    assert!(h.state_mut().apply_edit(w.clone(), None));
    (h, w)
}

#[test]
fn unsaved_changes_are_guarded_on_new() {
    let (mut h, w) = with_an_unsaved_edit();
    h.state_mut().request(dpna::app::Pending::New);
    h.run();
    assert!(h.state().pending.is_some(), "asks first");
    assert_eq!(h.state().world, w, "nothing lost yet");
    h.get_by_label("Cancel").click();
    h.run();
    assert!(h.state().pending.is_none() && h.state().world == w && h.state().dirty);
    h.state_mut().request(dpna::app::Pending::New);
    h.run();
    h.get_by_label("Discard").click();
    h.run();
    assert!(h.state().world.obstacles.is_empty() && !h.state().dirty);
}

/// "Discard" before File > Open, then Cancel in the open dialog: nothing was opened, so the
/// edits and their unsaved marker stay (and a close still asks first).
#[test]
fn discard_then_cancel_keeps_the_unsaved_changes() {
    let (mut h, w) = with_an_unsaved_edit();
    h.state_mut().request(dpna::app::Pending::OpenDialog);
    h.run();
    assert!(h.state().pending.is_some(), "asks first");
    h.get_by_label("Discard").click();
    h.run();
    assert!(h.state().path_dialog.is_some(), "the open dialog");
    h.get_by_label("Cancel").click();
    h.run();
    assert!(h.state().path_dialog.is_none());
    assert_eq!(h.state().world, w, "nothing opened, nothing lost");
    assert!(h.state().dirty, "still unsaved");
    h.state_mut().request(dpna::app::Pending::Quit);
    h.run();
    assert!(h.state().pending.is_some(), "closing still asks");
}

/// In a browser the file picker answers later: a file picked after Discard opens without a
/// second question, but one picked after a further edit asks again.
#[test]
fn a_file_picked_after_discard_opens_without_asking_twice() {
    let (mut h, _) = with_an_unsaved_edit();
    let other = |name: &str| {
        let mut w = DpnaApp::default_world();
        w.name = name.into();
        w
    };
    h.state_mut().request(dpna::app::Pending::OpenDialog);
    h.run();
    h.get_by_label("Discard").click();
    h.run();
    h.get_by_label("Cancel").click();
    h.run();
    h.state_mut().open_picked(other("picked"));
    h.run();
    assert!(h.state().pending.is_none(), "no second question");
    assert_eq!(h.state().world.name, "picked");
    // Discard, then another edit before the file arrives: the new edit is asked about.
    let mut edited = h.state().world.clone();
    edited.start.heading_deg += 10.0;
    assert!(h.state_mut().apply_edit(edited, None));
    h.state_mut()
        .perform_discarding(dpna::app::Pending::OpenDialog);
    let mut again = h.state().world.clone();
    again.start.heading_deg += 10.0;
    assert!(h.state_mut().apply_edit(again, None));
    h.state_mut().open_picked(other("late"));
    assert!(
        h.state().pending.is_some(),
        "the later edit is not lost without asking"
    );
    assert_ne!(h.state().world.name, "late");
}

#[test]
fn recovery_file_is_offered_back_and_files_open_by_drop() {
    let dir = temp_dir("recovery");
    let recovery = dir.join("recovery.toml");
    let mut lost = DpnaApp::default_world();
    lost.name = "unsaved work".into();
    lost.obstacles.pop();
    dpna::world::save_world(&lost, &recovery).unwrap();
    let mut a = DpnaApp::new(DpnaApp::default_world(), None, Some(recovery.clone()));
    a.replan_wait = std::time::Duration::from_secs(120);
    assert!(a.recovery_offer.is_some());
    let mut h = harness(a, false);
    h.run();
    h.get_by_label("Recover").click();
    h.run();
    assert_eq!(h.state().world, lost);
    assert!(h.state().dirty, "recovered work is unsaved work");

    // Dropping a world file on the window opens it (with no unsaved changes: no question).
    let file = dir.join("dropped.toml");
    let mut dropped = DpnaApp::default_world();
    dropped.name = "dropped".into();
    dpna::world::save_world(&dropped, &file).unwrap();
    h.state_mut().dirty = false;
    h.input_mut()
        .dropped_files
        .push(std::sync::Arc::new(DroppedPath(file.clone())));
    h.run();
    assert_eq!(h.state().world.name, "dropped");
    assert_eq!(h.state().path.as_deref(), Some(file.as_path()));
    std::fs::remove_dir_all(&dir).ok();
}

/// A file dropped on the window, as a windowing backend would hand it to egui.
#[derive(Debug)]
struct DroppedPath(std::path::PathBuf);

impl egui::DroppedFile for DroppedPath {
    fn path(&self) -> &std::path::Path {
        &self.0
    }

    fn bytes(&self) -> Result<Vec<u8>, String> {
        std::fs::read(&self.0).map_err(|e| e.to_string())
    }
}

#[test]
fn hovering_and_clicking_a_candidate_inspects_it() {
    let mut h = harness(app(), false);
    settle(&mut h);
    let ctx = h.ctx.clone();
    let d = &h.state().run.displacements[0];
    // The chosen objective's candidate: drawn on top, so nothing else is nearer to it.
    let (best, point) = d
        .candidates
        .iter()
        .enumerate()
        .min_by(|a, b| a.1.terms.f.total_cmp(&b.1.terms.f))
        .map(|(i, c)| (i, c.point))
        .unwrap();
    let p = h.state().world_to_screen(&ctx, point).unwrap();
    h.hover_at(p);
    h.run();
    let hovered = h.state().hovered_candidate.unwrap_or_else(|| {
        panic!(
            "no candidate under {p:?} (world {:?}, view {:?}, layers {:?})",
            point,
            h.state().view_rect,
            h.state().layers
        )
    });
    let hp = h.state().run.displacements[0].candidates[hovered].point;
    let hs = h.state().world_to_screen(&ctx, hp).unwrap();
    assert!(
        (hs - p).length() <= 1.0,
        "the nearest one: {hovered} vs {best}"
    );
    click(&mut h, p);
    assert_eq!(h.state().selected_candidate, Some(hovered));
}

/// The Parameters tab shows one row for every parameter of the table that validation reads
/// (the GA's once DPNA-GA is the planner), so a key added to `PARAMS` is editable at once.
#[test]
fn the_parameters_tab_has_a_row_for_every_parameter_of_the_table() {
    use dpna::world::params::{PARAMS, Reader};
    let mut h = harness(app(), false);
    h.state_mut().tab = dpna::app::SideTab::Parameters;
    h.run();
    let shown =
        |h: &Harness<'static, DpnaApp>, label: &str| h.query_all_by_label(label).next().is_some();
    // D steps through the planners: each shows what it reads and nothing another one reads.
    for (i, planner) in dpna::planner::PlannerKind::ALL.into_iter().enumerate() {
        if i > 0 {
            h.key_press(Key::D);
            h.run();
        }
        assert_eq!(h.state().planner, planner);
        for spec in PARAMS {
            assert_eq!(
                shown(&h, spec.label),
                spec.reader.reads_for(planner),
                "{} ({}) with {planner:?}",
                spec.key,
                spec.label
            );
        }
    }
    assert_eq!(Reader::All, PARAMS[0].reader);
}

/// A number typed into a parameter is applied when the user presses Enter, as one edit and one
/// undo step: not at every keystroke (typing 20 into N would store and replan N = 2 first).
#[test]
fn a_typed_parameter_is_applied_on_enter_as_one_undo_step() {
    use egui::accesskit::Role;
    let mut h = harness(app(), false);
    h.state_mut().tab = dpna::app::SideTab::Parameters;
    h.run();
    let before = h.state().world.planner.candidates;
    assert_ne!(before, 20);
    h.get_by_role_and_label(Role::SpinButton, "candidates")
        .click();
    h.run();
    // The field is open for typing, its text selected: the digits replace it.
    for digit in ["2", "0"] {
        h.query_all_by_label("candidates")
            .next()
            .unwrap()
            .type_text(digit);
        h.run();
        assert_eq!(
            h.state().world.planner.candidates,
            before,
            "not while typing"
        );
    }
    h.key_press(Key::Enter);
    h.run();
    assert_eq!(h.state().world.planner.candidates, 20);
    assert_eq!(
        h.state().run.world.planner.candidates,
        20,
        "replanned with it"
    );
    h.key_press_modifiers(Modifiers::COMMAND, Key::Z);
    h.run();
    assert_eq!(
        h.state().world.planner.candidates,
        before,
        "one undo step back to where it was"
    );
    h.key_press_modifiers(Modifiers::COMMAND, Key::Y);
    h.run();
    assert_eq!(h.state().world.planner.candidates, 20);
}

/// Escape closes an open menu (the key is the app's before the menu sees it).
#[test]
fn escape_closes_an_open_menu() {
    let mut h = harness(app(), false);
    h.run();
    h.get_by_label("File").click();
    h.run();
    assert!(
        h.query_by_label_contains("New world").is_some(),
        "the File menu is open"
    );
    h.key_press(Key::Escape);
    h.run();
    assert!(
        h.query_by_label_contains("New world").is_none(),
        "closed by Escape"
    );
}

/// The timeline's Decisions menu lists where a rule beyond F's terms chose (the U trap turns
/// back on its revisit penalty) and jumps there.
#[test]
fn the_decisions_menu_jumps_to_where_the_revisit_penalty_turns_the_robot_back() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/worlds/u_trap.toml");
    let w = dpna::world::load_world(path).unwrap();
    let mut a = DpnaApp::new(w, None, None);
    a.replan_wait = std::time::Duration::from_secs(120);
    let mut h = harness(a, false);
    h.run();
    let events = dpna::app::decisive_displacements(&h.state().run);
    let &(m, what) = events
        .iter()
        .find(|(_, what)| *what == "the revisit penalty")
        .expect("the U trap's revisit penalty is listed");
    assert_eq!(what, "the revisit penalty");
    assert_eq!(h.state().timeline.displacement, 0);
    h.get_by_label("Decisions").click();
    h.run();
    h.get_by_label(&format!("m = {m}: {what}")).click();
    h.run();
    assert_eq!(h.state().timeline.displacement, m);
}

/// A selected candidate is cleared when a replan changes the candidates (another seed), and
/// kept when it does not (a DPNA-GA parameter, with DPNA planning: the same run).
#[test]
fn a_replan_clears_the_selected_candidate_only_when_the_candidates_change() {
    let mut h = harness(app(), false);
    h.run();
    h.state_mut().go_to_displacement(2);
    h.state_mut().selected_candidate = Some(7);
    let mut w = h.state().world.clone();
    w.planner.ga_population += 1;
    assert!(h.state_mut().apply_edit(w.clone(), None));
    h.run();
    assert_eq!(h.state().selected_candidate, Some(7), "the same candidates");
    w.planner.seed += 1;
    assert!(h.state_mut().apply_edit(w, None));
    h.run();
    assert_eq!(h.state().selected_candidate, None, "another sampling");
}

/// After a change the previous run stays as a ghost: drawn on its layer, its differences in
/// M, length and time in the status bar; a second step of the same drag keeps the first ghost;
/// the layer's switch hides both.
#[test]
fn the_previous_run_stays_as_a_ghost_with_its_differences() {
    let mut h = harness(app(), false);
    settle(&mut h);
    assert!(h.state().ghost.is_none());
    let before = h.state().run.clone();
    // A planner switch: the DPNA run becomes the ghost of the DWA one.
    h.key_press(Key::D);
    h.run();
    h.key_press(Key::D);
    h.run();
    h.key_press(Key::D);
    h.run();
    h.key_press(Key::D);
    h.run();
    assert_eq!(h.state().planner, dpna::planner::PlannerKind::Dwa);
    let ghost = h.state().ghost.clone().expect("a ghost after the switch");
    assert_eq!(ghost.planner, dpna::planner::PlannerKind::Vfh);
    let (run, ghost) = (h.state().run.clone(), ghost);
    let dm = run.displacement_count() as i64 - ghost.displacement_count() as i64;
    let dl = dpna::metrics::path_length(&run) - dpna::metrics::path_length(&ghost);
    let dt = run.duration() - ghost.duration();
    let expected = format!("vs previous (vfh): M {dm:+}, length {dl:+.2} cm, time {dt:+.2} s");
    assert_eq!(h.state().compare_text().as_deref(), Some(expected.as_str()));
    assert!(
        h.query_by_label_contains(&expected).is_some(),
        "in the status bar"
    );
    // Back to DPNA, then one edit in two steps of the same drag: the ghost is the run before
    // the drag began.
    for _ in 0..2 {
        h.key_press(Key::D);
        h.run();
    }
    assert_eq!(h.state().planner, dpna::planner::PlannerKind::Dpna);
    assert_eq!(h.state().run.waypoints, before.waypoints);
    let mut w = h.state().world.clone();
    w.goals[0].x -= 1.0;
    assert!(h.state_mut().apply_edit(w.clone(), Some("goal")));
    w.goals[0].x -= 1.0;
    assert!(h.state_mut().apply_edit(w, Some("goal")));
    h.run();
    let ghost = h.state().ghost.clone().unwrap();
    assert_eq!(ghost.waypoints, before.waypoints, "the run before the drag");
    let scene = |h: &Harness<'static, DpnaApp>| {
        let a = h.state();
        dpna::render::scene::build_scene_with(
            &a.run,
            a.scene_frame(),
            a.layers,
            glam::Vec2::new(800.0, 600.0),
            &dpna::render::scene::SceneOptions {
                ghost: a.ghost.as_ref(),
                ..Default::default()
            },
        )
    };
    let ghost_style = dpna::render::style::Styles::at(1.0).ghost_path;
    let drawn = |h: &Harness<'static, DpnaApp>| {
        scene(h).data.items.iter().any(|p| {
            matches!(p, dpna::render::Primitive::Polyline { stroke, .. }
                if stroke.color == ghost_style.color)
        })
    };
    assert!(drawn(&h), "the ghost's path is drawn");
    // The layer's switch hides it and its differences.
    let layers = h.state().layers.without(dpna::render::scene::Layer::Ghost);
    h.state_mut().layers = layers;
    h.run();
    assert!(!drawn(&h));
    assert!(h.state().compare_text().is_none());
}

/// The projector scale: Ctrl+= enlarges every text, the map's included, Ctrl+- shrinks it,
/// Ctrl+0 resets it; F1 lists the keys; the theme switches from the View menu's action.
#[test]
fn the_projector_scale_enlarges_the_window_and_the_maps_text() {
    let mut h = harness(app(), false);
    settle(&mut h);
    let font = |h: &Harness<'static, DpnaApp>| {
        let a = h.state();
        dpna::render::scene::build_scene_with(
            &a.run,
            a.scene_frame(),
            a.layers,
            glam::Vec2::new(1280.0, 720.0),
            &dpna::render::scene::SceneOptions {
                text_scale: a.ui_scale,
                ..Default::default()
            },
        )
        .font_px
    };
    let (f0, z0) = (font(&h), h.ctx.zoom_factor());
    h.key_press_modifiers(Modifiers::COMMAND, Key::Equals);
    h.run();
    h.run();
    assert!((h.state().ui_scale - 1.25).abs() < 1e-6);
    assert!(
        (h.ctx.zoom_factor() - 1.25 * z0).abs() < 1e-4,
        "egui's texts"
    );
    assert!((font(&h) - 1.25 * f0).abs() < 1e-3, "the map's text");
    h.key_press_modifiers(Modifiers::COMMAND, Key::Minus);
    h.key_press_modifiers(Modifiers::COMMAND, Key::Minus);
    h.run();
    assert!((h.state().ui_scale - 0.8).abs() < 1e-6);
    h.key_press_modifiers(Modifiers::COMMAND, Key::Num0);
    h.run();
    assert_eq!(h.state().ui_scale, 1.0);
    // F1 lists them.
    h.key_press(Key::F1);
    h.run();
    assert!(h.query_by_label_contains("Larger text").is_some());
    // The theme.
    assert!(h.state().dark);
    let ctx = h.ctx.clone();
    dpna::app::actions::perform(h.state_mut(), &ctx, dpna::app::actions::Action::ToggleTheme);
    h.run();
    assert!(!h.state().dark);
    assert_eq!(h.ctx.theme(), egui::Theme::Light);
}

/// Predict mode: K hides u_lo and the F colours; a click on the chosen point is a hit of F
/// rank 1, the choice shows after it and the score counts; at the next displacement the
/// choice is hidden again, and a click far from it is a miss with its rank and reason.
#[test]
fn predict_mode_hides_the_choice_until_a_click_and_scores_it() {
    let mut h = harness(app(), false);
    settle(&mut h);
    h.key_press(Key::K);
    h.run();
    assert!(h.state().predict_hides());
    let shown = h.state().shown_layers();
    assert!(!shown.has(dpna::render::scene::Layer::Objective));
    assert!(!shown.has(dpna::render::scene::Layer::Candidates));
    assert!(
        h.query_by_label_contains("Where will the robot go next?")
            .is_some()
    );
    let ctx = h.ctx.clone();
    let d = h.state().run.displacements[0].clone();
    let at = h
        .state()
        .world_to_screen(&ctx, d.local_objective().unwrap())
        .unwrap();
    click(&mut h, at);
    assert!(!h.state().predict_hides(), "revealed after the guess");
    let g = h.state().predict.as_ref().unwrap().at(0).unwrap().clone();
    assert!(g.hit && g.candidate == d.chosen.unwrap(), "{g:?}");
    assert!(
        h.query_all_by_label_contains("1 of 1 hits")
            .next()
            .is_some()
    );
    assert!(
        h.state()
            .shown_layers()
            .has(dpna::render::scene::Layer::Objective)
    );
    // The next displacement: hidden again; a guess far behind the robot.
    h.key_press(Key::ArrowRight);
    h.run();
    assert!(h.state().predict_hides());
    let d = h.state().run.displacements[1].clone();
    let behind = d.position - (d.local_objective().unwrap() - d.position);
    let at = h.state().world_to_screen(&ctx, behind).unwrap();
    click(&mut h, at);
    let g = h.state().predict.as_ref().unwrap().at(1).unwrap().clone();
    assert!(!g.hit && g.rank > 1, "{g:?}");
    assert_eq!(h.state().predict.as_ref().unwrap().score().0, 1);
    assert!(
        h.query_all_by_label_contains("1 of 2 hits")
            .next()
            .is_some()
    );
    // K again: off, everything shown.
    h.key_press(Key::K);
    h.run();
    assert!(h.state().predict.is_none() && !h.state().predict_hides());
}

/// Reset in the Parameters tab restores the world's own values (as opened, not the table's
/// cm defaults) as one undo step.
#[test]
fn reset_restores_the_worlds_own_parameters_as_one_undo_step() {
    // S4 is in metres: the table's defaults (cm) would be nonsense there.
    let s4 =
        dpna::world::load_world(concat!(env!("CARGO_MANIFEST_DIR"), "/worlds/s4.toml")).unwrap();
    let mut a = DpnaApp::new(s4.clone(), None, None);
    a.replan_wait = std::time::Duration::from_secs(120);
    let mut h = harness(a, false);
    h.state_mut().tab = dpna::app::SideTab::Parameters;
    h.run();
    let mut w = h.state().world.clone();
    w.planner.candidates = 123;
    w.planner.search_radius = 0.3;
    assert!(h.state_mut().apply_edit(w, None));
    h.run();
    h.get_by_label("Reset to the world's values").click();
    h.run();
    assert_eq!(h.state().world.parameters(), s4.parameters());
    assert_eq!(
        h.state().world.planner.max_range,
        1.2,
        "S4's own d_max, in m"
    );
    h.key_press_modifiers(Modifiers::COMMAND, Key::Z);
    h.run();
    assert_eq!(h.state().world.planner.candidates, 123);
}

/// A lesson opens on its view (displacement, layers, planner, notes) and a view saved as a
/// lesson reads back the same.
#[test]
fn a_lesson_opens_on_its_view_and_the_view_saves_as_a_lesson() {
    use dpna::render::scene::{Layer, Layers};
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/worlds/lessons/u_trap_revisit.toml"
    );
    let w = dpna::world::load_world(path).unwrap();
    let l = w.lesson.clone().unwrap();
    let mut h = harness(app(), false);
    settle(&mut h);
    h.state_mut().load(w, Some(path.into()));
    h.run();
    h.run();
    assert_eq!(h.state().timeline.displacement, l.displacement);
    assert!(!h.state().layers.has(Layer::Rays) && h.state().layers.has(Layer::Candidates));
    assert_eq!(h.state().notes(), l.notes.as_slice());
    let saved = h.state().lesson_of_view();
    let back = dpna::world::parse_world(&dpna::world::world_to_toml(&saved), "saved.toml").unwrap();
    let bl = back.lesson.expect("a lesson");
    assert_eq!((bl.displacement, &bl.notes), (l.displacement, &l.notes));
    assert_eq!(
        Layers::parse(bl.layers.as_deref().unwrap()).unwrap(),
        h.state().layers
    );
    assert_eq!(bl.planner.as_deref(), Some("dpna"));
    assert!(bl.view.is_some());
    // A plain world opened after it has no notes.
    h.state_mut().load(DpnaApp::default_world(), None);
    h.run();
    assert!(h.state().notes().is_empty());
}

/// The plots' legend is outside the data (a label per curve, above its charts), and the plots
/// pop out into a window of their own and dock back.
#[test]
fn the_plots_have_a_legend_outside_the_data_and_pop_out_into_a_window() {
    let mut h = harness(app(), false);
    h.run();
    for name in ["x_e", "α_e", "V_R", "ω", "robot y"] {
        assert!(h.query_by_label(name).is_some(), "legend entry {name}");
    }
    assert!(h.query_by_label("Dock").is_none());
    h.get_by_label("Pop out").click();
    h.run();
    assert!(h.state().plots_window);
    assert!(
        h.query_by_label("Pop out").is_none(),
        "not in the pane any more"
    );
    assert!(
        h.query_by_label("x_e").is_some(),
        "the window shows the plots"
    );
    h.get_by_label("Dock").click();
    h.run();
    assert!(!h.state().plots_window);
    assert!(h.query_by_label("Pop out").is_some(), "back in the pane");
}

/// The split view (V) shows the run beside another planner's on the same world, stepped
/// together, each half with its own numbers; compared with the previous run, the right half
/// is the run before the last parameter change.
#[test]
fn the_split_view_steps_two_runs_together_each_with_its_numbers() {
    use dpna::app::split::{CompareWith, run_numbers, same_moment};
    let mut h = harness(app(), false);
    h.run();
    h.key_press(Key::V);
    h.run();
    assert_eq!(
        h.state().split.as_ref().map(|s| s.with),
        Some(CompareWith::Previous)
    );
    assert!(
        h.query_by_label_contains("No previous run yet").is_some(),
        "nothing edited yet"
    );
    h.state_mut().set_split(Some(CompareWith::Planner(
        dpna::planner::PlannerKind::DpnaGa,
    )));
    h.run();
    h.key_press(Key::ArrowRight);
    h.run();
    h.key_press(Key::ArrowRight);
    h.run();
    let app = h.state();
    assert_eq!(app.timeline.displacement, 2);
    let other = app.split_run().expect("DPNA-GA's run");
    assert_eq!(other.planner, dpna::planner::PlannerKind::DpnaGa);
    let frame = app.scene_frame();
    let ours = run_numbers(&app.run, frame);
    let theirs = run_numbers(other, same_moment(frame, &app.run, other));
    assert!(ours[0].starts_with("DPNA: M = ") && theirs[0].starts_with("DPNA-GA: M = "));
    assert!(ours[1].starts_with("m = 2: u_lo = ") && theirs[1].starts_with("m = 2: u_lo = "));
    assert_ne!(ours[1], theirs[1], "two planners, two choices at m = 2");
    for line in ours.iter().chain(&theirs) {
        assert!(h.query_by_label(line).is_some(), "shown: {line}");
    }
    // Compared with the previous run: a parameter change puts the run before it on the
    // right.
    h.state_mut().set_split(Some(CompareWith::Previous));
    let before = h.state().run.clone();
    let mut w = h.state().world.clone();
    w.planner.candidates += 10;
    assert!(h.state_mut().apply_edit(w, None));
    h.run();
    let app = h.state();
    let shown_run = app.split_run().expect("the previous run");
    assert_eq!(
        (shown_run.displacement_count(), shown_run.duration()),
        (before.displacement_count(), before.duration())
    );
    let shown = run_numbers(&before, same_moment(app.scene_frame(), &app.run, &before));
    assert!(h.query_by_label(&shown[0]).is_some(), "{}", shown[0]);
    h.key_press(Key::V);
    h.run();
    assert!(h.state().split.is_none(), "V closes it");
}

/// The timeline, the window title and the status bar give the same m and M, at the end of a
/// run and after a replan that changes M.
#[test]
fn timeline_title_and_status_bar_agree_on_m_and_m_total() {
    let mut h = harness(app(), false);
    h.run();
    let check = |h: &Harness<'static, DpnaApp>| {
        let app = h.state();
        let (m, total) = (app.timeline.displacement, app.run.displacement_count());
        let text = format!("m = {m} / {total}");
        assert!(
            app.window_title().ends_with(&text),
            "{}",
            app.window_title()
        );
        assert!(
            h.query_by_label(&text).is_some(),
            "the timeline shows {text}"
        );
        assert!(
            h.query_by_label_contains(&format!("M = {total} "))
                .is_some(),
            "the status bar shows M = {total}"
        );
    };
    h.key_press(Key::End);
    h.run();
    check(&h);
    // A replan with another M (more candidates: another run), at the end again.
    let before = h.state().run.displacement_count();
    let mut w = h.state().world.clone();
    w.planner.search_radius *= 0.5;
    assert!(h.state_mut().apply_edit(w, None));
    h.run();
    h.key_press(Key::End);
    h.run();
    assert_ne!(h.state().run.displacement_count(), before, "M changed");
    check(&h);
}

/// A lesson with `compare` opens in the split view beside that planner's run, and the view
/// saves back with it.
#[test]
fn a_lesson_with_compare_opens_the_split_view_and_saves_it_back() {
    use dpna::app::split::CompareWith;
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/worlds/lessons/u_trap_dpna_vs_dwa.toml"
    );
    let w = dpna::world::load_world(path).unwrap();
    let mut h = harness(app(), false);
    settle(&mut h);
    h.state_mut().load(w, Some(path.into()));
    h.run();
    h.run();
    let dwa = dpna::planner::PlannerKind::Dwa;
    assert_eq!(
        h.state().split.as_ref().map(|s| s.with),
        Some(CompareWith::Planner(dwa))
    );
    assert_eq!(h.state().split_run().map(|r| r.planner), Some(dwa));
    let saved = h.state().lesson_of_view();
    let back = dpna::world::parse_world(&dpna::world::world_to_toml(&saved), "saved.toml").unwrap();
    assert_eq!(back.lesson.unwrap().compare.as_deref(), Some("dwa"));
    // A lesson without it opens in one view.
    let plain = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/worlds/lessons/u_trap_revisit.toml"
    );
    h.state_mut()
        .load(dpna::world::load_world(plain).unwrap(), Some(plain.into()));
    h.run();
    assert!(h.state().split.is_none());
    // Given at start (`dpna gui LESSON`): the app opens on its view too.
    let mut a = DpnaApp::new(
        dpna::world::load_world(path).unwrap(),
        Some(path.into()),
        None,
    );
    a.replan_wait = std::time::Duration::from_secs(120);
    a.restore(&dpna::app::Persisted::default());
    a.open_lesson_view();
    let mut h = harness(a, false);
    h.run();
    assert_eq!(h.state().timeline.displacement, 8);
    assert_eq!(h.state().split_run().map(|r| r.planner), Some(dwa));
    assert_eq!(h.state().notes().len(), 2);
}
