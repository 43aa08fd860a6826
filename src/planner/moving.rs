//! Moving obstacles in the planner (beyond the paper, which plans against a static scan).
//!
//! What the robot knows of a moving obstacle is what it senses at the scan: its shape where it
//! is, and its velocity (two readings a control step apart). It predicts the obstacle straight
//! on at that velocity, and checks each candidate's whole motion against the prediction in
//! space and time: the turn on the spot, then the segment with its speed profile (the very
//! reference the controller will follow, [`ReferenceLimits`]), then a stay at u_lo as long as
//! the longest displacement, so that the next one can still leave (a point in a mover's lane
//! just before it passes is no place to stop). A candidate whose body (radius R plus the
//! safety margin) meets a predicted obstacle at the same time gets B = inf.
//!
//! Where the prediction breaks: an obstacle faster than the robot (it may come from anywhere
//! faster than the robot can leave), or one that turns or stops (its path is not straight
//! on). While driving, the simulation stops and replans when an obstacle closes in anyway.

use crate::control::{Reference, ReferenceLimits};
use crate::geom::{point_segment_distance, segment_distance};
use crate::world::Shape;
use crate::world::budget::WHEEL_SHARE;
use glam::Vec2;
use serde::Serialize;

/// A moving obstacle as the robot senses it at the scan.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SensedMover {
    /// Its index in the world's moving obstacles.
    pub index: usize,
    /// Its outline where it is at the scan.
    #[serde(skip)]
    pub shape: Shape,
    /// Its velocity at the scan, units/s.
    #[serde(serialize_with = "vec2")]
    pub velocity: Vec2,
}

fn vec2<S: serde::Serializer>(v: &Vec2, s: S) -> Result<S::Ok, S::Error> {
    serde::Serialize::serialize(&[v.x, v.y], s)
}

/// How fast the prediction's doubt grows, as a fraction of the mover's speed: the planner keeps
/// `UNCERTAINTY |v| tau` more away from a mover predicted `tau` ahead, for one that turns
/// (a corner, a ping-pong end) before the robot's next scan sees it.
pub const UNCERTAINTY: f32 = 0.35;

impl SensedMover {
    /// Distance from `p` to the obstacle predicted `tau` seconds after the scan.
    pub fn distance_at(&self, p: Vec2, tau: f32) -> f32 {
        self.shape.distance_to_point(p - self.velocity * tau)
    }

    /// Its predicted outline `tau` seconds after the scan.
    pub fn shape_at(&self, tau: f32) -> Shape {
        self.shape.translated(self.velocity * tau)
    }
}

/// The limits of an evasion's reference: where a mover threatens the robot where it stands,
/// it leaves at the continuous mode's cruise, [`WHEEL_SHARE`] of the wheel limit V_max (the
/// stop mode's v_r is slower than a mover may be), with ramps of 2 cruise per second and the
/// same turn rate.
pub fn evasion_limits(limits: ReferenceLimits, max_wheel_speed: f32) -> ReferenceLimits {
    let cruise = limits.cruise.max(WHEEL_SHARE * max_wheel_speed as f64);
    ReferenceLimits {
        cruise,
        accel: 2.0 * cruise,
        turn_rate: limits.turn_rate,
    }
}

/// The space-time check of one displacement: the movers that can matter, and how the robot
/// would move to a candidate.
#[derive(Debug, Clone)]
pub struct MoverCheck {
    movers: Vec<SensedMover>,
    /// A disc round each mover at the scan (centre, radius): its own, or its box's.
    discs: Vec<(Vec2, f32)>,
    origin: Vec2,
    heading: f64,
    limits: ReferenceLimits,
    radius: f32,
    /// The stay at u_lo that is checked too: as long as the longest displacement.
    tail: f32,
    /// The longest motion of a candidate in the r_d disk, plus the tail.
    horizon: f32,
    /// [`Self::standing_clearance`], exact.
    standing: f32,
    /// Where the run ends (the last goal): no stay is checked there.
    end: Option<Vec2>,
    /// What [`Self::predict`] finds: exact gaps, or only whether they keep a margin
    /// ([`Self::deciding`]).
    wanted: Wanted,
    /// The step between checked instants, s, and the slack on the distance that covers what
    /// lies between two of them ([`Self::step`]).
    dt: f32,
    slack: f32,
    /// How fast the prediction's doubt grows, a fraction of a mover's speed: [`UNCERTAINTY`],
    /// none in a flight's ranking ([`Self::flight`]).
    uncertainty: f32,
}

/// What [`MoverCheck::predict`] finds over the motion to one point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Prediction {
    /// The smallest predicted gap between the body and any mover (negative: they would meet;
    /// infinite when no mover matters).
    pub clearance: f32,
    /// How long the motion keeps clear of every mover, s (infinite: always).
    pub time_to_contact: f32,
}

impl Prediction {
    /// No mover comes near: what a check without movers predicts.
    pub const CLEAR: Prediction = Prediction {
        clearance: f32::INFINITY,
        time_to_contact: f32::INFINITY,
    };
}

impl MoverCheck {
    /// The check for a displacement from `origin` (heading `heading`, radians) whose
    /// candidates lie within `r_d`, for a robot of `radius`. Movers that cannot come within
    /// reach of the r_d disk within the horizon are left out (they cost nothing).
    pub fn new(
        movers: &[SensedMover],
        origin: Vec2,
        heading: f32,
        limits: ReferenceLimits,
        radius: f32,
        r_d: f32,
    ) -> Self {
        let longest = limits
            .reference(
                (origin.x as f64, origin.y as f64),
                heading as f64 + std::f64::consts::PI,
                (origin.x as f64 + r_d as f64, origin.y as f64),
            )
            .duration() as f32;
        let tail = longest;
        let horizon = longest + tail;
        let reach = r_d + radius;
        let movers = movers
            .iter()
            .filter(|m| {
                let travel = m.velocity.length() * horizon;
                m.shape.distance_to_point(origin) <= reach + travel + radius
            })
            .cloned()
            .collect::<Vec<_>>();
        let fastest = movers
            .iter()
            .map(|m| m.velocity.length())
            .fold(0.0, f32::max);
        let (dt, slack) = Self::step(radius, limits.cruise as f32, fastest);
        let discs = movers
            .iter()
            .map(|m| match m.shape {
                Shape::Circle { center, radius } => (center, radius),
                _ => {
                    let (lo, hi) = m.shape.aabb();
                    ((lo + hi) / 2.0, (hi - lo).length() / 2.0)
                }
            })
            .collect();
        let mut check = Self {
            movers,
            discs,
            origin,
            heading: heading as f64,
            limits,
            radius,
            tail,
            horizon,
            standing: f32::INFINITY,
            end: None,
            wanted: Wanted::EXACT,
            dt,
            slack,
            uncertainty: UNCERTAINTY,
        };
        check.standing = check
            .sweep(tail, Wanted::EXACT, Driving::STILL, |_| origin)
            .clearance;
        check
    }

    /// The same check, only deciding whether each motion keeps `margin` from every mover
    /// (what B asks): a predicted clearance below it is then the first gap found below it
    /// (the smallest is at most that), one at or above it only known to be at least it, and
    /// the time to contact is not looked for (infinite). Much cheaper: the sweep over
    /// instants stops at the first gap below the margin and skips the instants at which no
    /// mover can have come that near. [`Self::predict_exact`] still finds both exactly.
    pub fn deciding(mut self, margin: f32) -> Self {
        self.wanted = Wanted::deciding(margin);
        self
    }

    /// The same check, where the run ends at `end` (the last goal): the motion there is
    /// checked, not a stay after it (there is no next displacement to leave by).
    pub fn ending_at(mut self, end: Option<Vec2>) -> Self {
        self.end = end;
        self
    }

    /// The check for a flight, when nothing is safe ([`Evasion::NothingSafe`]): the stay
    /// after each motion only as long as the next displacement's turn on the spot can take
    /// (a half turn, 1.5 pi / turn rate), not as long as the longest displacement: the robot
    /// scans again where it arrives and leaves at once. What the flight ranks by when even its
    /// best way out with the whole stay is predicted to meet a mover: then every way out looks
    /// as bad, and the choice kept the least room for the next one (random rooms, seeds 300
    /// to 699: 9 of 400 with a graze, against 27 with the whole stay and 15 with the short
    /// stay always, which also made head-on's run longer and closer). And without the
    /// prediction's doubt: it grows with the time ahead, so with it every way out that takes
    /// longer looks worse, and the flights were steps on the spot while the movers closed in
    /// (seeds 300 to 1499: 17 of 1 200 with a graze, against 26 with the doubt).
    pub fn flight(&self) -> MoverCheck {
        let turn = 1.5 * std::f64::consts::PI / self.limits.turn_rate;
        MoverCheck {
            tail: turn as f32,
            uncertainty: 0.0,
            ..self.clone()
        }
    }

    /// How long the robot may stay at a point the check found clear, s: the stay at u_lo it
    /// checks after each motion, and the shortest wait of [`Evasion::Waited`].
    pub fn stay(&self) -> f32 {
        self.tail
    }

    /// The shortest wait where the robot stands, in steps of half the stay and at most the
    /// horizon (the prediction is not trusted farther), after which the motion to `p` and
    /// the stay there keep `margin` from every mover, the robot keeping it while it waits
    /// too; `None` when no such wait is predicted.
    pub fn wait_before(&self, p: Vec2, margin: f32) -> Option<f32> {
        let step = self.tail / 2.0;
        (1..)
            .map(|k| k as f32 * step)
            .take_while(|&delay| delay <= self.horizon + 1e-3)
            .find(|&delay| {
                let wanted = Wanted::deciding(margin);
                self.motion_after(delay, p, wanted).clearance >= margin
            })
    }

    /// Whether every mover the check looks at stands still (its sensed velocity is zero).
    pub fn all_standing(&self) -> bool {
        self.movers.iter().all(|m| m.velocity == Vec2::ZERO)
    }

    /// Whether no mover can matter (the check is then free).
    pub fn is_empty(&self) -> bool {
        self.movers.is_empty()
    }

    /// How far ahead it looks, s: the longest candidate motion and the stay at its end.
    pub fn horizon(&self) -> f32 {
        self.horizon
    }

    /// The step between checked instants for movers of speed at most `u` and a robot of
    /// `radius` at most `cruise`: they close in by at most (cruise + u) dt between two instants,
    /// so a slack of (cruise + u) dt / 2 = R / 8 on the distance covers what lies between.
    fn step(radius: f32, cruise: f32, u: f32) -> (f32, f32) {
        let slack = radius / 8.0;
        let dt = 2.0 * slack / (cruise + u).max(1e-6);
        (dt, slack)
    }

    /// The smallest predicted gap between the body and any mover over the motion to `p` and
    /// the stay there (negative: they would meet), and the first time it is negative; of a
    /// deciding check ([`Self::deciding`]), only on which side of its margin the gap is.
    pub fn predict(&self, p: Vec2) -> Prediction {
        self.predict_wanting(p, self.wanted)
    }

    /// [`Self::predict`] with the gap and the time to contact found exactly, deciding or not
    /// (what the evasion ranks candidates by).
    pub fn predict_exact(&self, p: Vec2) -> Prediction {
        self.predict_wanting(p, Wanted::EXACT)
    }

    /// [`Self::predict_exact`], unless the gap comes below `floor`: then the sweep stops at
    /// the first gap found below it (the smallest is at most that; the time to contact is
    /// then only the first found so far). What a ranking by the largest gap needs: `floor`
    /// the largest found so far, a motion that comes below it cannot win.
    pub fn predict_unless_below(&self, p: Vec2, floor: f32) -> Prediction {
        self.predict_wanting(
            p,
            Wanted {
                give_up: floor,
                ..Wanted::EXACT
            },
        )
    }

    fn predict_wanting(&self, p: Vec2, wanted: Wanted) -> Prediction {
        if self.movers.is_empty() || self.keeps_apart(p, wanted.resolve) {
            return Prediction::CLEAR;
        }
        self.motion_after(0.0, p, wanted)
    }

    /// Whether every mover's disc keeps `margin` from the straight way to `p` wherever on
    /// its way within the horizon it is (no instant needs checking, nor the reference
    /// building); never for exact gaps.
    fn keeps_apart(&self, p: Vec2, margin: f32) -> bool {
        margin.is_finite()
            && self
                .movers
                .iter()
                .zip(&self.discs)
                .all(|(m, &(center, around))| {
                    let doubt = self.doubt(m.velocity.length(), self.horizon);
                    let swept = center + m.velocity * self.horizon;
                    let apart = segment_distance(self.origin, p, center, swept);
                    apart - around - doubt - self.radius - self.slack - 1e-4 >= margin
                })
    }

    /// The gaps while the robot stands at the origin for `delay` s, then drives its reference
    /// to `p` and stays there (not at the run's end), found as `wanted`.
    fn motion_after(&self, delay: f32, p: Vec2, wanted: Wanted) -> Prediction {
        let (reference, moving, stay) = self.motion_to(p);
        let driving = Driving {
            from: delay + reference.turn_time() as f32,
            to: delay + moving,
            speed: reference.peak_speed() as f32,
        };
        self.sweep(delay + moving + stay, wanted, driving, |tau| {
            if tau < delay {
                self.origin
            } else {
                along(&reference, moving, p, tau - delay)
            }
        })
    }

    /// The reference to `p`, how long it takes, s, and the stay checked after it.
    fn motion_to(&self, p: Vec2) -> (Reference, f32, f32) {
        let reference = self.limits.reference(
            (self.origin.x as f64, self.origin.y as f64),
            self.heading,
            (p.x as f64, p.y as f64),
        );
        let moving = reference.duration() as f32;
        (reference, moving, self.stay_at(p))
    }

    /// The stay checked after the motion to `p`: [`Self::stay`], none at the run's end.
    fn stay_at(&self, p: Vec2) -> f32 {
        if self.end == Some(p) { 0.0 } else { self.tail }
    }

    /// An upper bound on the gap [`Self::predict_exact`] finds for the motion to `p`, for a
    /// ranking by the largest gap to skip the motions that cannot win: the least gap at two
    /// of the instants its sweep looks at (the last one of the turn on the spot and the end
    /// of the stay), found as the sweep finds them, without the sweep.
    pub fn gap_bound(&self, p: Vec2) -> f32 {
        if self.movers.is_empty() {
            return f32::INFINITY;
        }
        // Only the timing of the motion: at both instants the robot stands (at the origin
        // during the turn on the spot, at `p` at the end of the stay).
        let (turn, moving) = self.limits.timing(
            (self.origin.x as f64, self.origin.y as f64),
            self.heading,
            (p.x as f64, p.y as f64),
        );
        let (turn, moving) = (turn as f32, moving as f32);
        let total = moving + self.stay_at(p);
        let (steps, _) = self.instants(total);
        let tau_of = |i: usize| total * i as f32 / steps as f32;
        // The last instant at most `turn` (the rounding of the guess corrected).
        let mut turned = ((turn / total * steps as f32) as usize).min(steps);
        while turned > 0 && tau_of(turned) > turn {
            turned -= 1;
        }
        while turned < steps && tau_of(turned + 1) <= turn {
            turned += 1;
        }
        let mut bound = f32::INFINITY;
        for (i, q) in [(turned, self.origin), (steps, p)] {
            let tau = tau_of(i);
            for m in &self.movers {
                bound = bound.min(self.gap(m, m.velocity.length(), q, tau));
            }
        }
        bound
    }

    /// The prediction's doubt `tau` s after the scan about a mover of `speed`: this check's
    /// rate ([`UNCERTAINTY`], or none) of the way it goes, at most R.
    fn doubt(&self, speed: f32, tau: f32) -> f32 {
        (self.uncertainty * speed * tau).min(self.radius)
    }

    /// The instants of a sweep over `total` s: their number less one, and the step, s.
    fn instants(&self, total: f32) -> (usize, f32) {
        let steps = ((total / self.dt).ceil() as usize).clamp(2, 4096);
        (steps, total / steps as f32)
    }

    /// The gap between the body at `q` and mover `m` (of `speed`) `tau` s after the scan,
    /// less the prediction's doubt and the slack between instants: what a sweep finds there.
    fn gap(&self, m: &SensedMover, speed: f32, q: Vec2, tau: f32) -> f32 {
        let doubt = self.doubt(speed, tau);
        m.distance_at(q, tau) - doubt - self.radius - self.slack
    }

    /// The smallest predicted gap if the robot stays where it is for as long as a candidate's
    /// end must stay clear (the stay [`Self::predict`] promised at arrival); found once, when
    /// the check is made (the planner asks it several times).
    pub fn standing_clearance(&self) -> f32 {
        self.standing
    }

    /// The gaps over `[0, total]` seconds with the robot at `at(tau)`, every [`Self::step`],
    /// the robot moving only while `driving` says.
    ///
    /// A gap changes by at most (1 + [`UNCERTAINTY`]) u per second for a mover of speed u
    /// (the mover moves and the doubt grows), and by at most the robot's speed more while
    /// the robot drives (it stands still during the turn on the spot, a wait and the stay),
    /// so within a span of instants whose middle one has gap g, none is below g less what
    /// those rates allow over the span. Mover by mover, spans are halved from the whole sweep down
    /// (the lower half first) and a span is left out once none of its instants can come
    /// below the floor: the smallest gap found so far, at most [`Wanted::resolve`], and at
    /// least 0 for a span that begins before the first contact found so far. So exact
    /// ([`Wanted::EXACT`]), the smallest gap and the time to contact are exactly those of
    /// checking every instant, at a fraction of the cost. The sweep stops at the first gap
    /// below [`Wanted::give_up`]; deciding, the time to contact is not looked for (infinite).
    fn sweep(
        &self,
        total: f32,
        wanted: Wanted,
        driving: Driving,
        at: impl Fn(f32) -> Vec2,
    ) -> Prediction {
        let (steps, h) = self.instants(total);
        let mut found = Prediction::CLEAR;
        for (m, &(center, around)) in self.movers.iter().zip(&self.discs) {
            let speed = m.velocity.length();
            // A touch more than the true rates, against rounding.
            let per_step = (1.001 * (1.0 + UNCERTAINTY) * speed + 1e-6) * h;
            let driving = Driving {
                speed: 1.001 * driving.speed,
                ..driving
            };
            let tau_of = |i: usize| total * i as f32 / steps as f32;
            let mut sweep = Sweep {
                gap_at: |tau: f32| self.gap(m, speed, at(tau), tau),
                // Within [a, b] the robot is on the segment between where it is at a and at b
                // (it drives straight on, or stands), the mover's disc's centre on the one
                // between where it is then: their distance bounds every gap from below.
                gap_within: |a: f32, b: f32| {
                    let doubt = self.doubt(speed, b);
                    let (from, to) = (center + m.velocity * a, center + m.velocity * b);
                    let apart = if driving.travel_within(a, b) > 0.0 {
                        segment_distance(at(a), at(b), from, to)
                    } else {
                        point_segment_distance(at(a), from, to)
                    };
                    apart - around - doubt - self.radius - self.slack
                },
                tau_of,
                per_step,
                driving,
                wanted,
                found: &mut found,
            };
            let mid = steps / 2;
            let g = sweep.eval(mid);
            sweep.span(0, steps, mid, g);
            if found.clearance < wanted.give_up {
                break;
            }
        }
        if wanted.resolve.is_finite() {
            found.time_to_contact = f32::INFINITY;
        }
        found
    }
}

/// Where the robot is `tau` s into its motion to `p` (the reference, which takes `moving` s),
/// or after it: at `p`.
fn along(reference: &Reference, moving: f32, p: Vec2, tau: f32) -> Vec2 {
    if tau >= moving {
        p
    } else {
        let r = reference.at(tau as f64);
        Vec2::new(r.x as f32, r.y as f32)
    }
}

/// What a sweep finds ([`MoverCheck::sweep`]).
#[derive(Debug, Clone, Copy, PartialEq)]
struct Wanted {
    /// Gaps at or above this are only known to be at least it (infinite: found exactly).
    resolve: f32,
    /// The sweep stops at the first gap found below this.
    give_up: f32,
}

impl Wanted {
    /// Every gap found exactly, and the time to contact.
    const EXACT: Wanted = Wanted {
        resolve: f32::INFINITY,
        give_up: f32::NEG_INFINITY,
    };

    /// Only whether every gap keeps `margin`.
    fn deciding(margin: f32) -> Wanted {
        Wanted {
            resolve: margin,
            give_up: margin,
        }
    }
}

/// How the robot moves in a sweep: it stands until `from` (s from the sweep's start: a
/// wait, the turn on the spot), drives straight on until `to` at most `speed`, then stands
/// (the stay).
#[derive(Debug, Clone, Copy)]
struct Driving {
    from: f32,
    to: f32,
    speed: f32,
}

impl Driving {
    /// The robot standing where it is all the while.
    const STILL: Driving = Driving {
        from: 0.0,
        to: 0.0,
        speed: 0.0,
    };

    /// The most the robot moves within `[a, b]`, s.
    fn travel_within(&self, a: f32, b: f32) -> f32 {
        self.speed * (b.min(self.to) - a.max(self.from)).max(0.0)
    }
}

/// One mover's pass of [`MoverCheck::sweep`]: instants by index, and what is found so far.
struct Sweep<'a, G: Fn(f32) -> f32, W: Fn(f32, f32) -> f32, T: Fn(usize) -> f32> {
    /// The gap at a time.
    gap_at: G,
    /// A lower bound on the gaps at the times within `[a, b]`.
    gap_within: W,
    /// The time of instant i.
    tau_of: T,
    /// The most a gap changes from one instant to the next by the mover's motion and doubt.
    per_step: f32,
    /// The robot's motion, which changes the gap by at most its travel.
    driving: Driving,
    wanted: Wanted,
    found: &'a mut Prediction,
}

impl<G: Fn(f32) -> f32, W: Fn(f32, f32) -> f32, T: Fn(usize) -> f32> Sweep<'_, G, W, T> {
    /// [`Self::gap_within`] instants `lo..=hi`.
    fn at_least(&self, lo: usize, hi: usize) -> f32 {
        (self.gap_within)((self.tau_of)(lo), (self.tau_of)(hi))
    }

    /// Whether no instant of a span from `lo`, whose gaps are at least `bound`, can come below the
    /// floor: the smallest gap found so far, at most the margin decided, and at least 0
    /// while the span begins before the first contact found so far.
    fn beyond_floor(&self, lo: usize, bound: f32) -> bool {
        let mut floor = self.found.clearance.min(self.wanted.resolve);
        if (self.tau_of)(lo) < self.found.time_to_contact {
            floor = floor.max(0.0);
        }
        bound - 1e-4 >= floor
    }

    /// The gap at instant `i`, taken into what is found.
    fn eval(&mut self, i: usize) -> f32 {
        let tau = (self.tau_of)(i);
        let gap = (self.gap_at)(tau);
        if gap < 0.0 && tau < self.found.time_to_contact {
            self.found.time_to_contact = tau;
        }
        self.found.clearance = self.found.clearance.min(gap);
        gap
    }

    /// Instants `lo..=hi`, whose instant `mid` (gap `g`) is already taken.
    fn span(&mut self, lo: usize, hi: usize, mid: usize, g: f32) {
        if self.found.clearance < self.wanted.give_up {
            return;
        }
        let reach = (mid - lo).max(hi - mid) as f32;
        let travel = self
            .driving
            .travel_within((self.tau_of)(lo), (self.tau_of)(hi));
        // The bound by positions costs about two gaps: not worth it on the smallest spans.
        if self.beyond_floor(lo, g - self.per_step * reach - travel)
            || (hi - lo >= 4 && self.beyond_floor(lo, self.at_least(lo, hi)))
        {
            return;
        }
        let halves = [(lo, mid.wrapping_sub(1)), (mid + 1, hi)];
        let mut todo: [Option<(usize, usize, usize, f32)>; 2] = [None, None];
        for (k, &(a, b)) in halves.iter().enumerate() {
            if a <= b && b != usize::MAX {
                let m = a + (b - a) / 2;
                let gm = self.eval(m);
                todo[k] = Some((a, b, m, gm));
            }
        }
        if let [Some(x), Some(y)] = todo
            && y.3 < x.3
        {
            todo = [Some(y), Some(x)];
        }
        for (a, b, m, gm) in todo.into_iter().flatten() {
            self.span(a, b, m, gm);
        }
    }
}

/// What the planner did about moving obstacles in one displacement.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum Evasion {
    /// Nothing threatened the robot where it stood: the least F won.
    #[default]
    None,
    /// A mover was predicted to reach the robot where it stood: the candidate that keeps it
    /// clearest was chosen, wherever the goal is.
    Evaded,
    /// A mover was predicted to reach the robot and no candidate is clear of every obstacle
    /// and mover: the goal if its motion is predicted to touch no mover (it ends the run),
    /// else among those clear of static obstacles the one of largest predicted gap (then
    /// latest contact) was chosen; ranked with [`MoverCheck::flight`]'s short stay when even
    /// that one is predicted to meet a mover.
    NothingSafe,
    /// The robot stood clear of every mover and one ruled out a candidate nearer the goal
    /// that F preferred (of smaller F than the choice): the least F of the others won (the place it leads to is no revisit later: the mover,
    /// not a trap, sent the robot there).
    Detoured,
    /// The robot stood clear of every mover, but one ruled out the way nearer the goal and no
    /// safe candidate led a quarter of r_d nearer: it waited where it stood (no local
    /// objective) until the best of the ruled-out ones was predicted clear
    /// ([`MoverCheck::wait_before`]; the stay, [`MoverCheck::stay`], when none was within the
    /// horizon), then scanned again. Never for movers that all stand still (that blockade
    /// does not pass: the robot takes its safe choice, [`Evasion::Detoured`]).
    Waited,
}

impl Evasion {
    /// Whether a rule about the movers decided instead of argmin F: the evasion, the flight,
    /// the wait (a detour is argmin F over what the movers leave).
    pub fn overrides_f(self) -> bool {
        matches!(self, Self::Evaded | Self::NothingSafe | Self::Waited)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn limits() -> ReferenceLimits {
        ReferenceLimits {
            cruise: 5.0,
            accel: 10.0,
            turn_rate: 6.0,
        }
    }

    fn disc(at: Vec2, velocity: Vec2) -> SensedMover {
        SensedMover {
            index: 0,
            shape: Shape::Circle {
                center: at,
                radius: 1.0,
            },
            velocity,
        }
    }

    #[test]
    fn a_mover_coming_head_on_blocks_the_way_ahead_not_the_way_aside() {
        // A disc 9 ahead, coming at 3 units/s: driving 4 ahead meets it, 4 to the side not.
        let m = [disc(Vec2::new(9.0, 0.0), Vec2::new(-3.0, 0.0))];
        let c = MoverCheck::new(&m, Vec2::ZERO, 0.0, limits(), 1.0, 4.0);
        assert!(!c.is_empty());
        assert!(c.predict(Vec2::new(4.0, 0.0)).clearance < 0.0);
        // Sideways it passes about 4 away: less the bodies' radii, the slack and the
        // prediction's doubt, still more than the gap the planner asks for (R / 2).
        let aside = c.predict(Vec2::new(0.0, 4.0)).clearance;
        assert!(aside > crate::planner::eval::MOVER_MARGIN, "{aside}");
        // Standing still it would be hit.
        assert!(c.standing_clearance() < 0.0);
    }

    #[test]
    fn a_mover_that_passes_behind_the_motion_is_no_conflict() {
        // The disc crosses x = 4 from below at 4 units/s, reaching y = 0 after 2.5 s; the
        // robot passes x = 4 after about 1 s, on its way to x = 9, and is gone.
        let m = [disc(Vec2::new(4.0, -10.0), Vec2::new(0.0, 4.0))];
        let c = MoverCheck::new(&m, Vec2::ZERO, 0.0, limits(), 1.0, 9.0);
        let passing = c.predict(Vec2::new(9.0, 0.0));
        assert!(passing.clearance > 0.0, "{passing:?}");
        assert_eq!(passing.time_to_contact, f32::INFINITY);
        // But stopping right in its lane, it would be hit while waiting there, about when
        // it gets there.
        let waiting = c.predict(Vec2::new(4.0, 0.0));
        assert!(waiting.clearance < 0.0);
        assert!((1.0..2.5).contains(&waiting.time_to_contact), "{waiting:?}");
    }

    #[test]
    fn an_evasion_cruises_at_the_wheel_share_unless_v_r_is_faster() {
        // V_max 20: the evasion cruises at 16, with ramps of 32 per second, turning as fast.
        let fast = evasion_limits(limits(), 20.0);
        assert_eq!((fast.cruise, fast.accel, fast.turn_rate), (16.0, 32.0, 6.0));
        // v_r already above the share: kept.
        let kept = evasion_limits(limits(), 5.0);
        assert_eq!((kept.cruise, kept.accel), (5.0, 10.0));
    }

    #[test]
    fn the_last_goal_is_checked_without_the_stay_after_it() {
        // The disc crosses (4, 0) about 1 s after the robot gets there: staying there would
        // be hit, arriving and ending the run there is clear.
        let m = [disc(Vec2::new(4.0, -10.0), Vec2::new(0.0, 4.0))];
        let goal = Vec2::new(4.0, 0.0);
        let staying = MoverCheck::new(&m, Vec2::ZERO, 0.0, limits(), 1.0, 9.0);
        assert!(staying.predict(goal).clearance < 0.0);
        let ending = staying.clone().ending_at(Some(goal));
        let arriving = ending.predict(goal);
        assert!(arriving.clearance > 0.0, "{arriving:?}");
        // Only the goal: another point still has its stay checked.
        let short = Vec2::new(4.0, 0.5);
        assert_eq!(ending.predict(short), staying.predict(short));
    }

    #[test]
    fn the_wait_before_a_crossing_mover_is_the_first_step_after_which_it_has_passed() {
        // The disc crosses the way to (4, 0) from below at 4 units/s: going now meets it;
        // waiting lets it pass, and the wait found is the shortest in steps of half the stay.
        let m = [disc(Vec2::new(4.0, -6.0), Vec2::new(0.0, 4.0))];
        let c = MoverCheck::new(&m, Vec2::ZERO, 0.0, limits(), 1.0, 4.0);
        let p = Vec2::new(4.0, 0.0);
        let margin = 0.25;
        assert!(c.predict(p).clearance < margin);
        assert!(c.standing_clearance() >= margin);
        let wait = c
            .wait_before(p, margin)
            .expect("it passes within the horizon");
        let step = c.stay() / 2.0;
        let k = (wait / step).round();
        assert!(
            k >= 1.0 && (wait - k * step).abs() < 1e-4,
            "{wait} vs {step}"
        );
        assert!(wait <= c.horizon() + 1e-3);
        // The disc (centre at y = -6 + 4 t) is past the robot's place when the robot gets
        // there: beyond both radii, the margin, the slack R / 8 and the doubt (capped at R);
        // one step earlier it was not yet.
        let moving = limits().reference((0.0, 0.0), 0.0, (4.0, 0.0)).duration() as f32;
        let past =
            |t: f32| -6.0 + 4.0 * t - 2.0 - margin - 0.125 - (UNCERTAINTY * 4.0 * t).min(1.0);
        assert!(past(wait + moving) > 0.0);
        assert!(past(wait - step + moving) < 0.0);
        // The disc at rest right on the way never passes: no wait is predicted.
        let parked = [disc(Vec2::new(3.0, 0.0), Vec2::new(0.0, 0.1))];
        let c = MoverCheck::new(&parked, Vec2::ZERO, 0.0, limits(), 1.0, 4.0);
        assert_eq!(c.wait_before(p, margin), None);
    }

    /// [`MoverCheck::predict`] the slow way: every instant, every mover, the doubt growing by
    /// `uncertainty` of a mover's speed per second; with the least gap at each instant and
    /// the last instant of the turn on the spot.
    fn every_instant(c: &MoverCheck, p: Vec2, uncertainty: f32) -> (Prediction, Vec<f32>, usize) {
        let reference = c.limits.reference(
            (c.origin.x as f64, c.origin.y as f64),
            c.heading,
            (p.x as f64, p.y as f64),
        );
        let moving = reference.duration() as f32;
        let total = moving + if c.end == Some(p) { 0.0 } else { c.tail };
        let steps = ((total / c.dt).ceil() as usize).clamp(2, 4096);
        let mut found = Prediction::CLEAR;
        let mut gaps = vec![f32::INFINITY; steps + 1];
        let mut turned = 0;
        for (i, least) in gaps.iter_mut().enumerate() {
            let tau = total * i as f32 / steps as f32;
            if tau <= reference.turn_time() as f32 {
                turned = i;
            }
            let q = if tau >= moving {
                p
            } else {
                let r = reference.at(tau as f64);
                Vec2::new(r.x as f32, r.y as f32)
            };
            for m in &c.movers {
                let doubt = (uncertainty * m.velocity.length() * tau).min(c.radius);
                let gap = m.distance_at(q, tau) - doubt - c.radius - c.slack;
                if gap < 0.0 && found.time_to_contact.is_infinite() {
                    found.time_to_contact = tau;
                }
                found.clearance = found.clearance.min(gap);
                *least = least.min(gap);
            }
        }
        (found, gaps, turned)
    }

    #[test]
    fn the_pruned_sweep_finds_what_checking_every_instant_finds() {
        // Random movers (discs, boxes, triangles; up to three, any way, up to 6 units/s)
        // round a robot of radius 1, random targets within r_d = 6: the exact prediction
        // equals checking every instant. Deciding a margin, it is on the same side of the
        // margin, below it a gap the motion comes to. Unless below a random floor, it is
        // exact when the least gap keeps the floor, else a gap the motion comes to below it.
        let mut rng = crate::rng::Rng::new(0x9e37_79b9_7f4a_7c15, 0);
        let mut rand = move || rng.next_f32();
        let margin = 0.5;
        let (mut contacts, mut near, mut far) = (0, 0, 0);
        for case in 0..400 {
            let movers: Vec<SensedMover> = (0..1 + case % 3)
                .map(|k| {
                    let at = Vec2::new(rand() * 24.0 - 12.0, rand() * 24.0 - 12.0);
                    let shape = match k {
                        0 => Shape::Circle {
                            center: at,
                            radius: 0.5 + rand() * 2.0,
                        },
                        1 => Shape::Rect {
                            min: at,
                            max: at + Vec2::new(0.5 + rand() * 3.0, 0.5 + rand() * 3.0),
                        },
                        _ => Shape::Polygon(vec![
                            at,
                            at + Vec2::new(2.0, 0.0),
                            at + Vec2::new(0.0, 2.0),
                        ]),
                    };
                    let velocity = Vec2::new(rand() * 12.0 - 6.0, rand() * 12.0 - 6.0);
                    SensedMover {
                        index: k,
                        shape,
                        velocity,
                    }
                })
                .collect();
            let heading = rand() * 6.0 - 3.0;
            let check = MoverCheck::new(&movers, Vec2::ZERO, heading, limits(), 1.0, 6.0);
            let deciding = check.clone().deciding(margin);
            for _ in 0..8 {
                let p = Vec2::from_angle(rand() * 6.3) * rand() * 6.0;
                let (all, gaps, turned) = every_instant(&check, p, UNCERTAINTY);
                // A flight ranks by the straight-on prediction, without the doubt, and the
                // short stay.
                let flight = check.flight();
                assert_eq!(
                    flight.predict_exact(p),
                    every_instant(&flight, p, 0.0).0,
                    "case {case}, {p}"
                );
                // The bound a ranking skips by: the least gap at two of the instants.
                let at_two = gaps[turned].min(gaps[gaps.len() - 1]);
                let bound = check.gap_bound(p);
                assert!(
                    bound >= all.clearance && (bound - at_two).abs() <= 1e-5,
                    "case {case}, {p}: bound {bound}, least {}, at the two {at_two}",
                    all.clearance
                );
                assert_eq!(check.predict_exact(p), all, "case {case}, {p}");
                assert_eq!(check.predict(p), all, "case {case}, {p}");
                let cheap = deciding.predict(p);
                assert_eq!(cheap.time_to_contact, f32::INFINITY, "case {case}, {p}");
                if all.clearance < margin {
                    assert!(
                        (all.clearance..margin).contains(&cheap.clearance),
                        "case {case}, {p}: {cheap:?} {all:?}"
                    );
                } else {
                    assert!(cheap.clearance >= margin, "case {case}, {p}");
                }
                let floor = rand() * 4.0 - 1.0;
                let unless = deciding.predict_unless_below(p, floor);
                if all.clearance >= floor {
                    assert_eq!(unless, all, "case {case}, {p}, floor {floor}");
                } else {
                    assert!(
                        (all.clearance..floor).contains(&unless.clearance),
                        "case {case}, {p}, floor {floor}: {unless:?} {all:?}"
                    );
                }
                match all.clearance {
                    g if g < 0.0 => contacts += 1,
                    g if g < margin => near += 1,
                    _ => far += 1,
                }
            }
        }
        // The cases cover contacts, near misses and clear motions alike.
        assert!(
            contacts > 100 && near > 20 && far > 100,
            "{contacts} {near} {far}"
        );
    }

    #[test]
    fn far_or_slow_movers_are_left_out() {
        let m = [disc(Vec2::new(40.0, 0.0), Vec2::new(-1.0, 0.0))];
        let c = MoverCheck::new(&m, Vec2::ZERO, 0.0, limits(), 1.0, 4.0);
        assert!(c.is_empty());
        assert_eq!(c.predict(Vec2::new(4.0, 0.0)).clearance, f32::INFINITY);
    }
}
