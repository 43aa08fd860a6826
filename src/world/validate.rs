//! Every rule a world file must keep, checked once, with the position of the broken value.
//! The parameters' ranges are [`super::params::PARAMS`]'s; the worst case's limits are
//! [`super::budget`]'s.

use super::budget::{
    self, MAX_COORD, MAX_MOVING_OBSTACLES, MAX_OBSTACLES, MAX_POLYGON_VERTICES, MAX_TOTAL_VERTICES,
};
use super::params::{self, Parameters, Section};
use super::raw::{Locator, RawBounds, RawCircle, RawPoint, RawShape, RawWorld};
use super::{Bounds, MovingObstacle, Shape, Start, World, WorldError};
use crate::geom::{polygon_self_intersects, polygon_signed_area};
use glam::Vec2;
use std::ops::Range;

fn finite(v: f64, what: &str, loc: &Locator, span: &Range<usize>) -> Result<f32, WorldError> {
    if !v.is_finite() {
        return Err(loc.at(
            span.clone(),
            format!("{what} must be a finite number, got {v}"),
        ));
    }
    if v.abs() > MAX_COORD {
        return Err(loc.at(
            span.clone(),
            format!("{what} = {v} is out of range (|value| <= {MAX_COORD})"),
        ));
    }
    Ok(v as f32)
}

fn point(p: &RawPoint, what: &str, loc: &Locator, span: &Range<usize>) -> Result<Vec2, WorldError> {
    Ok(Vec2::new(
        finite(p[0], what, loc, span)?,
        finite(p[1], what, loc, span)?,
    ))
}

fn positive(v: f64, what: &str, loc: &Locator, span: &Range<usize>) -> Result<f32, WorldError> {
    let x = finite(v, what, loc, span)?;
    if x <= 0.0 {
        return Err(loc.at(span.clone(), format!("{what} must be > 0, got {v}")));
    }
    Ok(x)
}

fn shape_of(
    polygon: &Option<Vec<RawPoint>>,
    circle: &Option<RawCircle>,
    rect: &Option<RawBounds>,
    what: &str,
    loc: &Locator,
    span: &Range<usize>,
) -> Result<Shape, WorldError> {
    let given = polygon.is_some() as u8 + circle.is_some() as u8 + rect.is_some() as u8;
    if given != 1 {
        return Err(loc.at(
            span.clone(),
            format!(
                "{what} must have exactly one shape (`polygon`, `circle` or `rect`), found {given}"
            ),
        ));
    }
    if let Some(c) = circle {
        let center = point(&c.center, &format!("{what} circle center"), loc, span)?;
        let radius = positive(c.radius, &format!("{what} circle radius"), loc, span)?;
        return Ok(Shape::Circle { center, radius });
    }
    if let Some(r) = rect {
        let min = point(&r.min, &format!("{what} rect min"), loc, span)?;
        let max = point(&r.max, &format!("{what} rect max"), loc, span)?;
        if min.x >= max.x || min.y >= max.y {
            return Err(loc.at(
                span.clone(),
                format!("{what} rect must have min < max on both axes (got min {min}, max {max})"),
            ));
        }
        return Ok(Shape::Rect { min, max });
    }
    let raw = polygon.as_ref().expect("one shape is present");
    if raw.len() > MAX_POLYGON_VERTICES {
        return Err(loc.at(
            span.clone(),
            format!(
                "{what} polygon has {} points (at most {MAX_POLYGON_VERTICES})",
                raw.len()
            ),
        ));
    }
    if raw.len() < 3 {
        return Err(loc.at(
            span.clone(),
            format!("{what} polygon needs at least 3 points, got {}", raw.len()),
        ));
    }
    let v = raw
        .iter()
        .map(|p| point(p, &format!("{what} polygon point"), loc, span))
        .collect::<Result<Vec<_>, _>>()?;
    if v[1] != v[0] && v.iter().all(|p| (v[1] - v[0]).perp_dot(*p - v[0]) == 0.0) {
        return Err(loc.at(
            span.clone(),
            format!("{what} polygon has zero area (its points lie on one line)"),
        ));
    }
    if polygon_self_intersects(&v) {
        return Err(loc.at(
            span.clone(),
            format!("{what} polygon is self-intersecting (or repeats a point)"),
        ));
    }
    if polygon_signed_area(&v).abs() <= f32::EPSILON * 16.0 {
        return Err(loc.at(span.clone(), format!("{what} polygon has zero area")));
    }
    Ok(Shape::Polygon(v))
}

/// Checks every rule of DESIGN.md section 2 and builds the [`World`], part by part: name,
/// bounds, the parameter tables ([`super::params::PARAMS`]), the size limits, the obstacles,
/// the moving obstacles, start and goals, where start and goals may be, and the run's budget.
pub(super) fn validate(raw: RawWorld, loc: &Locator) -> Result<World, WorldError> {
    let name = raw.name.get_ref().trim().to_owned();
    if name.is_empty() {
        return Err(loc.at(raw.name.span(), "`name` must not be empty"));
    }
    let bounds = bounds_of(&raw, loc)?;
    let Parameters {
        robot,
        planner,
        controller,
        sensing,
    } = parameters_of(&raw, loc)?;
    check_counts(&raw, loc)?;
    let obstacles = obstacles_of(&raw, loc)?;
    let moving_obstacles = moving_obstacles_of(&raw, loc)?;
    let (start, start_span) = start_of(&raw, loc)?;
    let goals = goals_of(&raw, loc)?;
    let places = Places {
        bounds,
        radius: robot.radius,
        obstacles: &obstacles,
        moving: &moving_obstacles,
        loc,
    };
    places.check(start.position, "start", &start_span, true)?;
    let shifted = World::robot_start_of(start, &controller).0;
    if shifted != start.position {
        let span = raw
            .controller
            .as_ref()
            .map_or(start_span.clone(), |t| t.span());
        places.check(
            shifted,
            "the robot's start (start less [controller] initial_x_e, initial_y_e)",
            &span,
            true,
        )?;
    }
    for (g, span) in &goals {
        places.check(*g, "goal", span, false)?;
    }
    let lesson = lesson_of(&raw, &planner, loc)?;
    let world = World {
        name,
        description: raw.description.clone(),
        units: raw.units.clone(),
        bounds,
        start,
        goals: goals.into_iter().map(|(g, _)| g).collect(),
        robot,
        planner,
        controller,
        sensing,
        obstacles,
        moving_obstacles,
        lesson,
    };
    check_budget(&world, &raw, loc)?;
    Ok(world)
}

/// `bounds = {...}`: min < max on both axes.
fn bounds_of(raw: &RawWorld, loc: &Locator) -> Result<Option<Bounds>, WorldError> {
    Ok(match &raw.bounds {
        Some(b) => {
            let span = b.span();
            let min = point(&b.get_ref().min, "bounds min", loc, &span)?;
            let max = point(&b.get_ref().max, "bounds max", loc, &span)?;
            if min.x >= max.x || min.y >= max.y {
                return Err(loc.at(
                    span,
                    format!("bounds are inverted or empty: need min < max on both axes (got min {min}, max {max})"),
                ));
            }
            Some(Bounds { min, max })
        }
        None => None,
    })
}

/// `[lesson]`, when the file has one: a displacement within M_max, a view box with min < max,
/// a known planner, at most [`super::MAX_NOTES`] notes of [`super::MAX_NOTE_CHARS`]
/// characters at finite points. (The layer names are the renderer's: `dpna check` and the
/// renderer check them.)
fn lesson_of(
    raw: &RawWorld,
    planner: &crate::world::PlannerParams,
    loc: &Locator,
) -> Result<Option<super::Lesson>, WorldError> {
    let Some(l) = &raw.lesson else {
        return Ok(None);
    };
    let span = l.span();
    let r = l.get_ref();
    if r.displacement >= planner.max_displacements {
        return Err(loc.at(
            span,
            format!(
                "lesson displacement {} is beyond the run: at most max_displacements - 1 = {}",
                r.displacement,
                planner.max_displacements - 1
            ),
        ));
    }
    let view = match &r.view {
        Some(b) => {
            let min = point(&b.min, "lesson view min", loc, &span)?;
            let max = point(&b.max, "lesson view max", loc, &span)?;
            if min.x >= max.x || min.y >= max.y {
                return Err(loc.at(
                    span,
                    format!("lesson view is inverted or empty: need min < max on both axes (got min {min}, max {max})"),
                ));
            }
            Some(Bounds { min, max })
        }
        None => None,
    };
    // `planner` and `compare` name planners.
    for (key, name) in [("planner", &r.planner), ("compare", &r.compare)] {
        if let Some(p) = name
            && crate::planner::PlannerKind::parse(p).is_none()
        {
            let what = if key == "planner" {
                "is unknown"
            } else {
                "is not a planner"
            };
            return Err(loc.at(
                span,
                format!(
                    "lesson {key} `{p}` {what} (expected dpna, dpna-ga, apf, vfh, dwa or bug2)"
                ),
            ));
        }
    }
    if r.notes.len() > super::MAX_NOTES {
        return Err(loc.at(
            span,
            format!(
                "too many lesson notes: {} (at most {})",
                r.notes.len(),
                super::MAX_NOTES
            ),
        ));
    }
    let mut notes = Vec::new();
    for (i, n) in r.notes.iter().enumerate() {
        let at = point(&n.at, &format!("lesson note #{}", i + 1), loc, &span)?;
        if n.text.chars().count() > super::MAX_NOTE_CHARS {
            return Err(loc.at(
                span,
                format!(
                    "lesson note #{} is longer than {} characters",
                    i + 1,
                    super::MAX_NOTE_CHARS
                ),
            ));
        }
        notes.push(super::Note {
            at,
            text: n.text.clone(),
        });
    }
    Ok(Some(super::Lesson {
        displacement: r.displacement as usize,
        layers: r.layers.clone(),
        view,
        planner: r.planner.clone(),
        predict: r.predict,
        compare: r.compare.clone(),
        notes,
    }))
}

/// The `[robot]`, `[planner]`, `[controller]` and `[sensing]` tables (defaults where absent),
/// each value
/// in its range of [`super::params::PARAMS`].
fn parameters_of(raw: &RawWorld, loc: &Locator) -> Result<Parameters, WorldError> {
    let params = Parameters {
        robot: raw.robot.as_ref().map(|t| *t.get_ref()).unwrap_or_default(),
        planner: raw
            .planner
            .as_ref()
            .map(|t| *t.get_ref())
            .unwrap_or_default(),
        controller: raw
            .controller
            .as_ref()
            .map(|t| *t.get_ref())
            .unwrap_or_default(),
        sensing: raw
            .sensing
            .as_ref()
            .map(|t| *t.get_ref())
            .unwrap_or_default(),
    };
    // Only a table the file writes can hold a bad value; the defaults are accepted.
    for (section, span) in [
        (Section::Robot, raw.robot.as_ref().map(|t| t.span())),
        (Section::Planner, raw.planner.as_ref().map(|t| t.span())),
        (
            Section::Controller,
            raw.controller.as_ref().map(|t| t.span()),
        ),
        (Section::Sensing, raw.sensing.as_ref().map(|t| t.span())),
    ] {
        if let Some(span) = span
            && let Some((key, message)) = params::check_section(&params, section)
        {
            return Err(loc.at_key(span, key, message));
        }
    }
    Ok(params)
}

/// The size limits of [`super::budget`]: obstacles, moving obstacles, points in all.
fn check_counts(raw: &RawWorld, loc: &Locator) -> Result<(), WorldError> {
    let total = raw.obstacles.len() + raw.moving_obstacles.len();
    if total > MAX_OBSTACLES {
        return Err(loc.error(
            None,
            format!("too many obstacles: {total} (at most {MAX_OBSTACLES})"),
        ));
    }
    if raw.moving_obstacles.len() > MAX_MOVING_OBSTACLES {
        return Err(loc.at(
            raw.moving_obstacles[MAX_MOVING_OBSTACLES].span(),
            format!(
                "too many moving obstacles: {} (at most {MAX_MOVING_OBSTACLES})",
                raw.moving_obstacles.len()
            ),
        ));
    }
    let polygon_points = |p: &Option<Vec<RawPoint>>| p.as_ref().map_or(0, Vec::len);
    let vertices: usize = raw
        .obstacles
        .iter()
        .map(|o| polygon_points(&o.get_ref().polygon))
        .chain(
            raw.moving_obstacles
                .iter()
                .map(|m| polygon_points(&m.get_ref().polygon) + m.get_ref().path.len()),
        )
        .sum();
    if vertices > MAX_TOTAL_VERTICES {
        return Err(loc.error(
            None,
            format!(
                "too many points: the polygons and moving-obstacle paths have {vertices} together (at most {MAX_TOTAL_VERTICES})"
            ),
        ));
    }
    Ok(())
}

/// `[[obstacles]]`: one shape each.
fn obstacles_of(raw: &RawWorld, loc: &Locator) -> Result<Vec<Shape>, WorldError> {
    let mut obstacles = Vec::with_capacity(raw.obstacles.len());
    for (i, o) in raw.obstacles.iter().enumerate() {
        let RawShape {
            polygon,
            circle,
            rect,
        } = o.get_ref();
        obstacles.push(shape_of(
            polygon,
            circle,
            rect,
            &format!("obstacle #{}", i + 1),
            loc,
            &o.span(),
        )?);
    }
    Ok(obstacles)
}

/// `[[moving_obstacles]]`: a shape, a path of at least one point, a speed > 0.
fn moving_obstacles_of(raw: &RawWorld, loc: &Locator) -> Result<Vec<MovingObstacle>, WorldError> {
    let mut moving_obstacles = Vec::with_capacity(raw.moving_obstacles.len());
    for (i, m) in raw.moving_obstacles.iter().enumerate() {
        let span = m.span();
        let r = m.get_ref();
        let what = format!("moving obstacle #{}", i + 1);
        let shape = shape_of(&r.polygon, &r.circle, &r.rect, &what, loc, &span)?;
        if r.path.is_empty() {
            return Err(loc.at_key(
                span,
                "path",
                format!("{what} needs a `path` with at least one point"),
            ));
        }
        let path = r
            .path
            .iter()
            .map(|p| point(p, &format!("{what} path point"), loc, &span))
            .collect::<Result<Vec<_>, _>>()?;
        let speed = finite(r.speed, &format!("{what} speed"), loc, &span)?;
        if speed <= 0.0 {
            return Err(loc.at_key(
                span,
                "speed",
                format!("{what} speed must be > 0, got {}", r.speed),
            ));
        }
        moving_obstacles.push(MovingObstacle {
            shape,
            path,
            speed,
            mode: r.mode,
        });
    }
    Ok(moving_obstacles)
}

/// `start = {...}`, and its span for errors.
fn start_of(raw: &RawWorld, loc: &Locator) -> Result<(Start, Range<usize>), WorldError> {
    let start_span = raw.start.span();
    let start = Start {
        position: point(
            &raw.start.get_ref().position,
            "start position",
            loc,
            &start_span,
        )?,
        heading_deg: finite(
            raw.start.get_ref().heading_deg,
            "start heading_deg",
            loc,
            &start_span,
        )?,
    };
    Ok((start, start_span))
}

/// `goal = [..]` or `goals = [[..], ..]` (exactly one of them), each with its span.
fn goals_of(raw: &RawWorld, loc: &Locator) -> Result<Vec<(Vec2, Range<usize>)>, WorldError> {
    let goals: Vec<(Vec2, Range<usize>)> = match (&raw.goal, &raw.goals) {
        (Some(_), Some(g)) => {
            return Err(loc.at(g.span(), "give either `goal` or `goals`, not both"));
        }
        (None, None) => {
            return Err(loc.error(
                Some(0),
                "missing `goal` (or `goals`): where should the robot go?",
            ));
        }
        (Some(g), None) => vec![(point(g.get_ref(), "goal", loc, &g.span())?, g.span())],
        (None, Some(gs)) => {
            if gs.get_ref().is_empty() {
                return Err(loc.at(gs.span(), "`goals` must list at least one point"));
            }
            gs.get_ref()
                .iter()
                .map(|g| Ok((point(g.get_ref(), "goals point", loc, &g.span())?, g.span())))
                .collect::<Result<_, WorldError>>()?
        }
    };
    Ok(goals)
}

/// What a start or goal must keep clear of.
struct Places<'a> {
    bounds: Option<Bounds>,
    radius: f32,
    obstacles: &'a [Shape],
    moving: &'a [MovingObstacle],
    loc: &'a Locator<'a>,
}

impl Places<'_> {
    /// `p` (the start when `t0`, else a goal) must be inside the bounds and off every
    /// obstacle by the robot's radius; the start off every moving obstacle at t = 0, a goal
    /// off every place where a moving obstacle comes to rest.
    fn check(&self, p: Vec2, what: &str, span: &Range<usize>, t0: bool) -> Result<(), WorldError> {
        let radius = self.radius;
        if let Some(b) = self.bounds
            && b.inner_distance(p) <= self.radius
        {
            return Err(self.loc.at(
                    span.clone(),
                    format!("{what} {p} is outside the bounds or closer than the robot radius {radius} to a wall"),
                ));
        }
        for (i, o) in self.obstacles.iter().enumerate() {
            if o.distance_to_point(p) <= self.radius {
                return Err(self.loc.at(
                    span.clone(),
                    format!("{what} {p} is inside or touching obstacle #{} (robot radius {radius} counted)", i + 1),
                ));
            }
        }
        for (i, m) in self.moving.iter().enumerate() {
            if t0 && m.shape.distance_to_point(p) <= self.radius {
                return Err(self.loc.at(
                    span.clone(),
                    format!("{what} {p} overlaps moving obstacle #{} at t = 0 (robot radius {radius} counted)", i + 1),
                ));
            }
            // A goal is never free where a moving obstacle stays for ever: one whose path
            // has no length, or a `once` path's end (where it is at t = infinity).
            let rests = m.path_length() <= 0.0 || m.mode == super::MotionMode::Once;
            if !t0 && rests && m.distance_at(p, f64::INFINITY) <= self.radius {
                return Err(self.loc.at(
                    span.clone(),
                    format!("{what} {p} is inside or touching moving obstacle #{}, which comes to rest there (robot radius {radius} counted)", i + 1),
                ));
            }
        }
        Ok(())
    }
}

/// Refuses a world whose worst case exceeds a limit ([`budget::check`]), at the key that sets
/// it (or at its table, or without a position when the world file has no such table).
fn check_budget(world: &World, raw: &RawWorld, loc: &Locator) -> Result<(), WorldError> {
    let Err(e) = budget::check(world) else {
        return Ok(());
    };
    let controller = raw.controller.as_ref().map(|t| t.span());
    let robot = raw.robot.as_ref().map(|t| t.span());
    let planner = raw.planner.as_ref().map(|t| t.span());
    // The key's own table first; a step budget can also be blown by the robot's or the
    // planner's values (wheel_base, search_radius), so point at whichever table is there.
    let span = match e.table {
        "controller" => controller.or(robot).or(planner),
        _ => planner,
    };
    Err(match span {
        Some(span) => loc.at_key(span, e.key, e.message),
        None => loc.error(None, e.message),
    })
}
