//! Reading and writing world files (TOML, DESIGN.md section 2).
//!
//! Parsing goes in two steps: serde into the raw file structs of [`super::raw`] (syntax, types,
//! unknown fields; spans kept), then [`super::validate`] checks every rule and builds a
//! [`World`]. The parameter tables are written from [`super::params::PARAMS`].

use super::budget::MAX_FILE_BYTES;
use super::params::{Section, section_toml, toml_number as num};
use super::raw::{Locator, RawWorld};
use super::validate::validate;
use super::{MotionMode, Shape, World, WorldError};
use glam::Vec2;
use std::fmt::Write as _;
use std::path::Path;

/// Parses and validates a world from TOML text; `path` names it in errors.
pub fn parse_world(text: &str, path: &str) -> Result<World, WorldError> {
    let loc = Locator::new(path, text);
    if text.len() as u64 > MAX_FILE_BYTES {
        return Err(loc.error(
            None,
            format!(
                "the text is {} bytes, larger than a world file may be ({MAX_FILE_BYTES} bytes)",
                text.len()
            ),
        ));
    }
    if text.trim().is_empty() {
        return Err(loc.error(
            Some(0),
            "the file is empty: a world needs at least `name`, `start` and `goal`",
        ));
    }
    if let Some(nul) = text.find('\0') {
        return Err(loc.error(
            Some(nul),
            "not a text file (a NUL byte here): expected a TOML world file",
        ));
    }
    let raw: RawWorld = toml::from_str(text).map_err(|e| {
        let msg = e.message().trim().to_owned();
        loc.error(
            e.span().map(|s| s.start),
            format!("invalid world file: {msg}"),
        )
    })?;
    validate(raw, &loc)
}

/// Reads, parses and validates a world file.
pub fn load_world(path: impl AsRef<Path>) -> Result<World, WorldError> {
    let path = path.as_ref();
    parse_world(&read_world_text(path)?, &path.display().to_string())
}

/// Reads a world file's text, refusing one over the size limit without reading it all and
/// one that is not UTF-8 (with the first bad byte's position): what [`load_world`] parses, and
/// what `dpna link` puts in a link as written.
pub fn read_world_text(path: impl AsRef<Path>) -> Result<String, WorldError> {
    let path = path.as_ref();
    let shown = path.display().to_string();
    let error = |message: String| WorldError {
        path: shown.clone(),
        line: None,
        column: None,
        message,
    };
    let file =
        std::fs::File::open(path).map_err(|e| error(format!("cannot read the file: {e}")))?;
    if file.metadata().is_ok_and(|m| m.is_dir()) {
        return Err(error("is a directory, not a world file".into()));
    }
    // Read at most one byte past the limit: /dev/zero or a huge file is refused, not read.
    let mut bytes = Vec::new();
    std::io::Read::read_to_end(
        &mut std::io::Read::take(file, MAX_FILE_BYTES + 1),
        &mut bytes,
    )
    .map_err(|e| error(format!("cannot read the file: {e}")))?;
    if bytes.len() as u64 > MAX_FILE_BYTES {
        return Err(error(format!(
            "the file is larger than a world file may be ({MAX_FILE_BYTES} bytes)"
        )));
    }
    world_text(bytes, &shown)
}

/// A world file's bytes as text, or an error at the first byte that is not UTF-8 (`path`
/// names the file in it). A file's bytes from anywhere (disk, a browser's file picker or a
/// dropped file) go through here.
pub fn world_text(bytes: Vec<u8>, path: &str) -> Result<String, WorldError> {
    String::from_utf8(bytes).map_err(|e| {
        // The position of the first byte that is not UTF-8.
        let good = e.utf8_error().valid_up_to();
        let text = String::from_utf8_lossy(&e.as_bytes()[..good]).into_owned();
        Locator::new(path, &text).error(
            Some(good),
            format!("not a text file (invalid UTF-8 at byte {good}): expected a TOML world file"),
        )
    })
}

/// Writes `world` to `path` atomically ([`crate::atomic_file::write`]).
pub fn save_world(world: &World, path: impl AsRef<Path>) -> std::io::Result<()> {
    crate::atomic_file::write(path.as_ref(), world_to_toml(world).as_bytes())
}

/// A lesson's `[lesson]` table (and its notes), for [`world_to_toml`].
fn lesson_toml(l: &super::Lesson) -> String {
    let mut s = format!("\n[lesson]\ndisplacement = {}\n", l.displacement);
    if let Some(layers) = &l.layers {
        let _ = writeln!(s, "layers = {}", quoted(layers));
    }
    if let Some(v) = l.view {
        let _ = writeln!(s, "view = {{ min = {}, max = {} }}", pt(v.min), pt(v.max));
    }
    if let Some(p) = &l.planner {
        let _ = writeln!(s, "planner = {}", quoted(p));
    }
    if l.predict {
        s.push_str("predict = true\n");
    }
    if let Some(p) = &l.compare {
        let _ = writeln!(s, "compare = {}", quoted(p));
    }
    for n in &l.notes {
        let _ = write!(
            s,
            "\n[[lesson.notes]]\nat = {}\ntext = {}\n",
            pt(n.at),
            quoted(&n.text)
        );
    }
    s
}

fn pt(p: Vec2) -> String {
    format!("[{}, {}]", num(p.x), num(p.y))
}

fn pts(v: &[Vec2]) -> String {
    let inner: Vec<String> = v.iter().map(|p| pt(*p)).collect();
    format!("[{}]", inner.join(", "))
}

fn quoted(s: &str) -> String {
    toml::Value::String(s.to_owned()).to_string()
}

fn shape_line(shape: &Shape) -> String {
    match shape {
        Shape::Circle { center, radius } => format!(
            "circle = {{ center = {}, radius = {} }}",
            pt(*center),
            num(*radius)
        ),
        Shape::Rect { min, max } => format!("rect = {{ min = {}, max = {} }}", pt(*min), pt(*max)),
        Shape::Polygon(v) => format!("polygon = {}", pts(v)),
    }
}

/// The world as TOML text in the format of DESIGN.md section 2; it parses back to an equal world.
pub fn world_to_toml(world: &World) -> String {
    let mut s = String::new();
    let _ = writeln!(s, "name = {}", quoted(&world.name));
    if let Some(d) = &world.description {
        let _ = writeln!(s, "description = {}", quoted(d));
    }
    if let Some(u) = &world.units {
        let _ = writeln!(s, "units = {}", quoted(u));
    }
    s.push('\n');
    if let Some(b) = world.bounds {
        let _ = writeln!(s, "bounds = {{ min = {}, max = {} }}", pt(b.min), pt(b.max));
    }
    let _ = writeln!(
        s,
        "start = {{ position = {}, heading_deg = {} }}",
        pt(world.start.position),
        num(world.start.heading_deg)
    );
    if world.goals.len() == 1 {
        let _ = writeln!(s, "goal = {}", pt(world.goals[0]));
    } else {
        let _ = writeln!(s, "goals = {}", pts(&world.goals));
    }
    let params = world.parameters();
    for section in [Section::Robot, Section::Planner, Section::Controller] {
        s.push('\n');
        s.push_str(&section_toml(&params, section));
    }
    // Written only when the sensors are noisy: a file without noise stays as it was.
    if !world.sensing.is_exact() {
        s.push('\n');
        s.push_str(&section_toml(&params, Section::Sensing));
    }
    for o in &world.obstacles {
        let _ = write!(s, "\n[[obstacles]]\n{}\n", shape_line(o));
    }
    if let Some(l) = &world.lesson {
        s.push_str(&lesson_toml(l));
    }
    for m in &world.moving_obstacles {
        let mode = match m.mode {
            MotionMode::PingPong => "ping-pong",
            MotionMode::Loop => "loop",
            MotionMode::Once => "once",
        };
        let _ = write!(
            s,
            "\n[[moving_obstacles]]\n{}\npath = {}\nspeed = {}\nmode = \"{mode}\"\n",
            shape_line(&m.shape),
            pts(&m.path),
            num(m.speed)
        );
    }
    s
}
