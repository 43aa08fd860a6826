//! Reading and writing world files (TOML, DESIGN.md section 2).
//!
//! Parsing goes in two steps: serde into the raw file structs below (syntax, types, unknown
//! fields; spans kept), then [`super::validate`] checks every rule and builds a [`World`].

use super::budget::MAX_FILE_BYTES;
use super::validate::validate;
use super::{ControllerParams, MotionMode, PlannerParams, RobotParams, Shape, World, WorldError};
use glam::Vec2;
use serde::Deserialize;
use std::fmt::Write as _;
use std::ops::Range;
use std::path::Path;
use toml::Spanned;

/// `[x, y]` as written in the file.
pub(super) type RawPoint = [f64; 2];

/// The top level of a world file, as serde reads it.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawWorld {
    pub name: Spanned<String>,
    pub description: Option<String>,
    pub units: Option<String>,
    pub bounds: Option<Spanned<RawBounds>>,
    pub start: Spanned<RawStart>,
    pub goal: Option<Spanned<RawPoint>>,
    pub goals: Option<Spanned<Vec<Spanned<RawPoint>>>>,
    pub robot: Option<Spanned<RobotParams>>,
    pub planner: Option<Spanned<PlannerParams>>,
    pub controller: Option<Spanned<ControllerParams>>,
    #[serde(default)]
    pub obstacles: Vec<Spanned<RawShape>>,
    #[serde(default)]
    pub moving_obstacles: Vec<Spanned<RawMoving>>,
}

/// `bounds = { min = [..], max = [..] }`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawBounds {
    pub min: RawPoint,
    pub max: RawPoint,
}

/// `start = { position = [..], heading_deg = .. }`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawStart {
    pub position: RawPoint,
    #[serde(default)]
    pub heading_deg: f64,
}

/// `circle = { center = [..], radius = .. }`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawCircle {
    pub center: RawPoint,
    pub radius: f64,
}

/// One obstacle table: exactly one of the shape keys.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawShape {
    pub polygon: Option<Vec<RawPoint>>,
    pub circle: Option<RawCircle>,
    pub rect: Option<RawBounds>,
}

/// One moving obstacle table.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawMoving {
    pub polygon: Option<Vec<RawPoint>>,
    pub circle: Option<RawCircle>,
    pub rect: Option<RawBounds>,
    pub path: Vec<RawPoint>,
    pub speed: f64,
    #[serde(default)]
    pub mode: MotionMode,
}

/// Maps byte offsets of a source text to 1-based line and column.
pub(super) struct Locator<'a> {
    path: &'a str,
    text: &'a str,
}

impl<'a> Locator<'a> {
    /// A locator for `text`, read from `path`.
    pub fn new(path: &'a str, text: &'a str) -> Self {
        Self { path, text }
    }

    /// The error for `message` at byte offset `offset` (None: no position).
    pub fn error(&self, offset: Option<usize>, message: impl Into<String>) -> WorldError {
        let (line, column) = match offset {
            Some(o) => {
                let o = o.min(self.text.len());
                let before = &self.text[..o];
                let line = before.matches('\n').count() + 1;
                let col = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
                (Some(line), Some(col))
            }
            None => (None, None),
        };
        WorldError {
            path: self.path.to_string(),
            line,
            column,
            message: message.into(),
        }
    }

    /// The error for `message` at the start of `span`.
    pub fn at(&self, span: Range<usize>, message: impl Into<String>) -> WorldError {
        self.error(Some(span.start), message)
    }

    /// The error for field `key` inside the table at `span`: points at `key = ...` when the key
    /// is written there, else at the table. A `[table]`'s span may be its header alone, so the
    /// search runs on to the next table header.
    pub fn at_key(&self, span: Range<usize>, key: &str, message: impl Into<String>) -> WorldError {
        let start = span.start.min(self.text.len());
        let end = span.end.clamp(start, self.text.len());
        // An inline table's span is the whole table; a header's runs on to the next header.
        let header = self.text[start..].starts_with('[');
        let mut offset = start;
        for (i, line) in self.text[start..].split_inclusive('\n').enumerate() {
            let trimmed = line.trim_start();
            if offset >= end && (!header || (i > 0 && trimmed.starts_with('['))) {
                break;
            }
            if let Some(rest) = trimmed.strip_prefix(key)
                && rest.trim_start().starts_with('=')
            {
                let indent = line.len() - trimmed.len();
                return self.error(Some(offset + indent), message);
            }
            offset += line.len();
        }
        self.at(span, message)
    }
}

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
        let msg = e.message().trim().to_string();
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
    let text = String::from_utf8(bytes).map_err(|e| {
        // The position of the first byte that is not UTF-8.
        let good = e.utf8_error().valid_up_to();
        let text = String::from_utf8_lossy(&e.as_bytes()[..good]).into_owned();
        Locator::new(&shown, &text).error(
            Some(good),
            format!("not a text file (invalid UTF-8 at byte {good}): expected a TOML world file"),
        )
    })?;
    parse_world(&text, &shown)
}

/// Writes `world` to `path` atomically ([`crate::atomic_file::write`]).
pub fn save_world(world: &World, path: impl AsRef<Path>) -> std::io::Result<()> {
    crate::atomic_file::write(path.as_ref(), world_to_toml(world).as_bytes())
}

/// Shortest text that reads back as the same f32 (`5.0`, `0.1`).
fn num(x: f32) -> String {
    format!("{x:?}")
}

fn pt(p: Vec2) -> String {
    format!("[{}, {}]", num(p.x), num(p.y))
}

fn pts(v: &[Vec2]) -> String {
    let inner: Vec<String> = v.iter().map(|p| pt(*p)).collect();
    format!("[{}]", inner.join(", "))
}

fn quoted(s: &str) -> String {
    toml::Value::String(s.to_string()).to_string()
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
    let r = &world.robot;
    let _ = write!(
        s,
        "\n[robot]\nradius = {}\nwheel_base = {}\nmax_wheel_speed = {}\n",
        num(r.radius),
        num(r.wheel_base),
        num(r.max_wheel_speed)
    );
    let p = &world.planner;
    let _ = write!(
        s,
        "\n[planner]\nsensors = {}\nrotations = {}\nmax_range = {}\nepsilon = {}\n\
         search_radius = {}\ncandidates = {}\nrevisit_penalty = {}\ntolerance = {}\n\
         max_displacements = {}\nseed = {}\n",
        p.sensors,
        p.rotations,
        num(p.max_range),
        num(p.epsilon),
        num(p.search_radius),
        p.candidates,
        num(p.revisit_penalty),
        num(p.tolerance),
        p.max_displacements,
        p.seed
    );
    if let Some(m) = p.safety_margin {
        let _ = writeln!(s, "safety_margin = {}", num(m));
    }
    if let Some(m) = p.moving_safety {
        let _ = writeln!(s, "moving_safety = {}", num(m));
    }
    let sampler = match p.sampler {
        super::Sampler::Sunflower => "sunflower",
        super::Sampler::Uniform => "uniform",
    };
    let _ = write!(
        s,
        "sampler = \"{sampler}\"\nescape_growth = {}\nga_population = {}\nga_generations = {}\n\
         ga_crossover_rate = {}\nga_mutation_rate = {}\n",
        p.escape_growth,
        p.ga_population,
        p.ga_generations,
        num(p.ga_crossover_rate),
        num(p.ga_mutation_rate)
    );
    let c = &world.controller;
    let _ = write!(
        s,
        "\n[controller]\nk1 = {}\nk2 = {}\nboundary_layer = {}\nboundary_layer_angle = {}\n\
         reference_speed = {}\nlateral_scale = {}\ndt = {}\n",
        num(c.k1),
        num(c.k2),
        num(c.boundary_layer),
        num(c.boundary_layer_angle),
        num(c.reference_speed),
        num(c.lateral_scale),
        num(c.dt)
    );
    for o in &world.obstacles {
        let _ = write!(s, "\n[[obstacles]]\n{}\n", shape_line(o));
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
