//! The raw world file as serde reads it (syntax, types, unknown fields; spans kept), and
//! [`Locator`], which turns a byte offset into `file:line:col`. Read by [`super::file`] and
//! [`super::validate`]; depends on neither.

use super::{ControllerParams, MotionMode, PlannerParams, RobotParams, SensingParams, WorldError};
use serde::Deserialize;
use std::ops::Range;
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
    pub sensing: Option<Spanned<SensingParams>>,
    #[serde(default)]
    pub obstacles: Vec<Spanned<RawShape>>,
    #[serde(default)]
    pub moving_obstacles: Vec<Spanned<RawMoving>>,
    pub lesson: Option<Spanned<RawLesson>>,
}

/// `[lesson]`: a lesson's view.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawLesson {
    #[serde(default)]
    pub displacement: u32,
    pub layers: Option<String>,
    pub view: Option<RawBounds>,
    pub planner: Option<String>,
    #[serde(default)]
    pub predict: bool,
    pub compare: Option<String>,
    #[serde(default)]
    pub notes: Vec<RawNote>,
}

/// `[[lesson.notes]]`: `at = [x, y]`, `text = "..."`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawNote {
    pub at: RawPoint,
    pub text: String,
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
            path: self.path.to_owned(),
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
