//! Lesson files (`worlds/lessons/*.toml`, DESIGN.md section 7): a world with its view.
//! `dpna check` validates them (the layer names too), `dpna render` renders the view, and a
//! lesson written back reads the same.

use std::process::Command;

fn dpna(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_dpna"))
        .args(args)
        .output()
        .unwrap()
}

fn lessons() -> Vec<std::path::PathBuf> {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("worlds/lessons");
    let mut v: Vec<_> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .collect();
    v.sort();
    v
}

#[test]
fn every_shipped_lesson_checks_renders_its_view_and_reads_back_the_same() {
    let all = lessons();
    assert!(!all.is_empty(), "at least one lesson ships");
    for path in all {
        let p = path.to_str().unwrap();
        let out = dpna(&["check", p]);
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        let world = dpna::world::load_world(&path).unwrap();
        let lesson = world.lesson.clone().expect("a [lesson] table");
        assert!(!lesson.notes.is_empty());
        let back =
            dpna::world::parse_world(&dpna::world::world_to_toml(&world), "back.toml").unwrap();
        assert_eq!(back, world, "{p} written back reads the same");
        let dir = std::env::temp_dir().join(format!("dpna-lesson-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let out = dpna(&[
            "render",
            p,
            "--out",
            dir.to_str().unwrap(),
            "--size",
            "640x360",
        ]);
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        let img = image::open(dir.join("view.png")).unwrap().to_rgba8();
        assert_eq!(img.dimensions(), (640, 360));
        std::fs::remove_dir_all(&dir).unwrap();
        // The view is the lesson's: its displacement, its notes pinned (a square marker at
        // each point, its text beside it), and its view box fills the plot.
        let run = dpna::sim::simulate(&world, dpna::planner::PlannerKind::Dpna);
        let layers = dpna::render::scene::Layers::parse(lesson.layers.as_deref().unwrap()).unwrap();
        let scene =
            dpna::render::scene::lesson_scene(&run, &lesson, layers, glam::Vec2::new(640.0, 360.0));
        for n in &lesson.notes {
            assert!(
                scene.data.labels.iter().any(|l| l.text == n.text),
                "{}",
                n.text
            );
            assert!(scene.data.items.iter().any(|p| matches!(p,
                dpna::render::Primitive::Marker { shape: dpna::render::MarkerShape::Square, pos, .. }
                    if *pos == n.at)));
        }
        if let Some(v) = lesson.view {
            let seen = scene.camera.screen_to_world(glam::Vec2::new(320.0, 180.0));
            assert!(seen.x > v.min.x && seen.x < v.max.x, "{seen}");
        }
    }
}

#[test]
fn a_bad_lesson_is_refused_with_its_reason() {
    let base = "name = \"l\"\nstart = { position = [1.0, 1.0] }\ngoal = [20.0, 20.0]\n";
    let dir = std::env::temp_dir().join(format!("dpna-bad-lesson-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    for (name, lesson, says) in [
        (
            "layer",
            "[lesson]\nlayers = \"all,-nonsense\"\n",
            "[lesson] layers",
        ),
        ("beyond", "[lesson]\ndisplacement = 300\n", "beyond the run"),
        (
            "planner",
            "[lesson]\nplanner = \"rrt\"\n",
            "lesson planner `rrt` is unknown",
        ),
        ("key", "[lesson]\ncamera = 1\n", "unknown field `camera`"),
        (
            "compare",
            "[lesson]\ncompare = \"rrt\"\n",
            "lesson compare `rrt` is not a planner",
        ),
        (
            "view",
            "[lesson]\nview = { min = [5.0, 5.0], max = [1.0, 9.0] }\n",
            "lesson view is inverted",
        ),
    ] {
        let path = dir.join(format!("{name}.toml"));
        std::fs::write(&path, format!("{base}{lesson}")).unwrap();
        let out = dpna(&["check", path.to_str().unwrap()]);
        assert_eq!(out.status.code(), Some(2), "{name}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains(says), "{name}: {err}");
    }
    std::fs::remove_dir_all(&dir).unwrap();
}
