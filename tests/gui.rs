//! The application driven with egui_kittest: stepping, drawing an obstacle with the mouse,
//! undo, save and reload, and one snapshot of the main window on S1 (wgpu on the CPU
//! adapter, lavapipe).
#![cfg(feature = "gui")]

use dpna::app::{DpnaApp, install_renderer};
use egui::{Event, Key, Modifiers, PointerButton, Pos2};
use egui_kittest::Harness;
use egui_kittest::wgpu::{WgpuTestRenderer, create_render_state, default_wgpu_setup};

fn app() -> DpnaApp {
    DpnaApp::new(DpnaApp::default_world(), None, None)
}

fn harness(app: DpnaApp, wgpu: bool) -> Harness<'static, DpnaApp> {
    let mut b = Harness::builder().with_size([1280.0, 800.0]);
    if wgpu {
        let rs = create_render_state(
            default_wgpu_setup(),
            egui_wgpu::RendererOptions::PREDICTABLE,
        );
        install_renderer(&rs);
        b = b.renderer(WgpuTestRenderer::from_render_state(rs));
    }
    b.build_ui_state(|ui, app: &mut DpnaApp| app.show(ui), app)
}

#[test]
fn arrow_keys_step_the_displacement() {
    let mut h = harness(app(), false);
    h.run();
    assert_eq!(h.state().displacement, 0);
    h.key_press(Key::ArrowRight);
    h.run();
    assert_eq!(h.state().displacement, 1);
    h.key_press(Key::ArrowRight);
    h.key_press(Key::ArrowRight);
    h.run();
    assert_eq!(h.state().displacement, 3);
    h.key_press(Key::ArrowLeft);
    h.run();
    assert_eq!(h.state().displacement, 2);
}

#[test]
fn draw_a_rectangle_then_undo_then_save_and_reload() {
    let mut h = harness(app(), false);
    h.run();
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
