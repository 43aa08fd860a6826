//! One clock for planner, tracker and moving obstacles: a world and a planner in, a [`Run`]
//! (the trace of everything) out.
//!
//! Displacement m: scan at u_R(m) at time t_m (moving obstacles where they are then), plan
//! u_lo(m), then track the turn-then-drive reference with the sliding mode controller at the
//! fixed step dt until the robot rests within xi of u_lo(m) (eq. 15); that point is u_R(m+1).
//! While driving, a moving obstacle closing in nearer than the safety distance stops the robot
//! and a new displacement is planned from where it is.
//!
//! Continuous motion (`[controller] motion = "continuous"`, beyond the paper): when
//! displacement m begins, the robot scans where it is (moving) and plans displacement m+1 from
//! u_lo(m) with that scan seen from there ([`crate::sensing::Scan::seen_from`]); the reference
//! then joins the two segments with an arc ([`crate::control::blend`]) and the robot drives
//! through u_lo(m) without stopping. It stops at u_lo(m) as in stop mode when the next plan
//! finds nothing, turns sharper than [`blend::MAX_TURN`], senses a moving obstacle, finds the
//! robot trapped, or has no arc that keeps the body clear; u_lo(m) is then the goal, or a
//! mover closes in.

use crate::control::blend::{self, BlendedReference, ContinuousLimits, Corner, Entry};
use crate::control::{
    ControlOutput, Pose, Reference, ReferenceLimits, ReferenceState, SlidingModeController,
    TrackingError, rk4_step,
};
use crate::planner::classic::{self, ClassicMemory, Kinematics};
use crate::planner::memory::ObstacleMap;
use crate::planner::{self, Displacement, Evasion, MotionEnd, PlanInput, PlannerKind, SensedMover};
use crate::sensing::SensorWorld;
use crate::world::budget::{self, RunBudget};
use crate::world::{ContactWith, Motion, World};
use glam::Vec2;
use serde::Serialize;

/// Why a run ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum RunStatus {
    /// The robot rests within xi of the last goal.
    Reached,
    /// No candidate had a finite F.
    Stuck,
    /// max_displacements were used up.
    MaxDisplacements,
    /// The body overlapped an obstacle, a wall or a moving obstacle ([`Run::contact`]).
    Collided,
}

impl RunStatus {
    /// The JSON name (`reached`, `stuck`, `max_displacements`).
    pub fn name(self) -> &'static str {
        match self {
            RunStatus::Reached => "reached",
            RunStatus::Stuck => "stuck",
            RunStatus::MaxDisplacements => "max_displacements",
            RunStatus::Collided => "collided",
        }
    }
}

/// The tracked robot and its controller at one control step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrackSample {
    /// Time, s.
    pub t: f64,
    /// Robot pose after the step.
    pub pose: Pose,
    /// Reference pose p_r at this step.
    pub reference: Pose,
    /// What the controller commanded (errors, v, w, V_R, V_L).
    pub control: ControlOutput,
    /// The displacement being driven.
    pub displacement: u32,
}

/// Per moving obstacle, what the planner sensed of it at the scan (None: out of range) and its
/// gap to the body when the motion began ([`Simulation::watch`]).
struct Watch<'a> {
    sensed: Vec<Option<&'a SensedMover>>,
    start_gap: Vec<f32>,
}

/// Where and when the body first overlapped something; the run ends there.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Contact {
    /// Time of the first integration step with an overlap, s.
    pub time: f64,
    /// Where the robot's centre was then.
    pub position: Vec2,
    /// What it overlapped.
    pub with: ContactWith,
}

/// Everything one simulation produced. Stepping in a UI is indexing into it.
#[derive(Debug, Clone)]
pub struct Run {
    /// The world as simulated (goals as they were at the end, after any replan).
    pub world: World,
    /// Which planner chose the local objectives.
    pub planner: PlannerKind,
    /// Displacement records, m = 0..M (the last may be the undriven one that found the goal
    /// reached or got stuck).
    pub displacements: Vec<Displacement>,
    /// u_R(0..): the start, then each displacement's arrival point.
    pub waypoints: Vec<Vec2>,
    /// Tracked states at every control step (the first is the start at t = 0).
    pub trajectory: Vec<TrackSample>,
    /// How it ended.
    pub status: RunStatus,
    /// The first contact, when the status is [`RunStatus::Collided`].
    pub contact: Option<Contact>,
}

impl Run {
    /// M, the number of driven displacements.
    pub fn displacement_count(&self) -> usize {
        self.displacements
            .iter()
            .filter(|d| d.motion_end != MotionEnd::NotDriven)
            .count()
    }

    /// Total planner wall-clock time, s.
    pub fn planning_time_s(&self) -> f64 {
        self.displacements
            .iter()
            .map(|d| d.planning_time_s)
            .fold(0.0, |a, b| a + b)
    }

    /// How the robot moved: the world's motion for DPNA and DPNA-GA; continuous for a classic
    /// planner (it commands the wheels every period and never stops at a point).
    pub fn motion(&self) -> Motion {
        if self.planner.classic().is_some() {
            Motion::Continuous
        } else {
            self.world.controller.motion
        }
    }

    /// Time of the last sample, s.
    pub fn duration(&self) -> f64 {
        self.trajectory.last().map_or(0.0, |s| s.t)
    }

    /// Index of the last trajectory sample at or before `t`.
    pub fn sample_index_at(&self, t: f64) -> usize {
        self.trajectory
            .partition_point(|s| s.t <= t)
            .saturating_sub(1)
    }
}

/// A simulation in progress: advance it one displacement at a time, or to the end.
pub struct Simulation {
    world: World,
    kind: PlannerKind,
    sensors: SensorWorld,
    controller: SlidingModeController,
    /// Most control steps one displacement may take ([`RunBudget::steps_per_displacement`]).
    steps_cap: u64,
    /// The world's extent, once: what a leg that stalls must go round
    /// ([`planner::memory::stalled`]).
    extent: (Vec2, Vec2),
    step: u64,
    pose: Pose,
    goal_index: usize,
    leg_positions: Vec<Vec2>,
    /// While the leg routes (the robot was trapped, [`crate::world::Escape::Map`]): what it
    /// remembers of the obstacles and its last route.
    routing: Option<Routing>,
    /// A moving obstacle was sensed in this leg: its revisits may be a mover's blockade, not
    /// a trap, so the leg does not route.
    leg_saw_mover: bool,
    displacements: Vec<Displacement>,
    waypoints: Vec<Vec2>,
    trajectory: Vec<TrackSample>,
    status: Option<RunStatus>,
    contact: Option<Contact>,
    /// Where the next reference starts when that is not the robot's pose: the world's start,
    /// for the first displacement of a world with an initial tracking error.
    reference_start: Option<Pose>,
    /// Continuous motion: the next displacement, planned from u_lo(m) while driving there.
    ahead: Option<Displacement>,
    /// Continuous motion: the corner the reference is in when the next displacement begins,
    /// and how far past its middle the next reference starts.
    entry: Option<(Corner, f64)>,
    /// Planner time of look-ahead plans that were dropped (a stop came instead), s: it counts
    /// in the next displacement's planning time.
    dropped_planning_s: f64,
    /// A classic planner's memory within the leg ([`classic`]).
    classic: ClassicMemory,
}

fn vec(p: Pose) -> Vec2 {
    Vec2::new(p.x as f32, p.y as f32)
}

impl Simulation {
    /// A simulation of `world` with planner `kind`, the robot at its start pose at t = 0.
    pub fn new(world: World, kind: PlannerKind) -> Self {
        // The first reference starts at the world's start; the robot there, or displaced by
        // the initial tracking error ([controller] initial_x_e, ...).
        let reference = Pose {
            x: world.start.position.x as f64,
            y: world.start.position.y as f64,
            alpha: (world.start.heading_deg as f64).to_radians(),
        };
        let (at, alpha) = world.robot_start();
        let pose = Pose {
            x: at.x as f64,
            y: at.y as f64,
            alpha,
        };
        let start = TrackSample {
            t: 0.0,
            pose,
            reference,
            control: ControlOutput {
                error: TrackingError::between(pose, reference),
                ..ControlOutput::default()
            },
            displacement: 0,
        };
        let mut sim = Self::resume(
            world,
            kind,
            0,
            pose,
            0,
            Vec::new(),
            Vec::new(),
            vec![vec(pose)],
            vec![start],
        );
        sim.reference_start = (pose != reference).then_some(reference);
        sim
    }

    #[allow(clippy::too_many_arguments)]
    fn resume(
        world: World,
        kind: PlannerKind,
        step: u64,
        pose: Pose,
        goal_index: usize,
        leg_positions: Vec<Vec2>,
        displacements: Vec<Displacement>,
        waypoints: Vec<Vec2>,
        trajectory: Vec<TrackSample>,
    ) -> Self {
        let c = &world.controller;
        let controller = SlidingModeController {
            k1: c.k1 as f64,
            k2: c.k2 as f64,
            phi: c.boundary_layer as f64,
            phi_angle: c.boundary_layer_angle as f64,
            kappa: lateral_scale(&world, kind),
            wheel_base: world.robot.wheel_base as f64,
            max_wheel_speed: world.robot.max_wheel_speed as f64,
        };
        // A leg that was routing goes on, with what the robot remembers from the
        // displacements kept.
        let routing = displacements
            .last()
            .is_some_and(|d| d.routed && d.goal_index == goal_index)
            .then(|| Routing::new(ObstacleMap::after(&world, &displacements)));
        let leg_saw_mover = displacements
            .iter()
            .any(|d| d.goal_index == goal_index && !d.movers.is_empty());
        Self {
            sensors: SensorWorld::new(&world),
            steps_cap: RunBudget::of(&world).steps_per_displacement,
            extent: world.extent(),
            routing,
            leg_saw_mover,
            world,
            kind,
            controller,
            step,
            pose,
            goal_index,
            leg_positions,
            displacements,
            waypoints,
            trajectory,
            status: None,
            contact: None,
            reference_start: None,
            ahead: None,
            entry: None,
            dropped_planning_s: 0.0,
            classic: ClassicMemory::default(),
        }
    }

    /// Current simulated time, s.
    pub fn time(&self) -> f64 {
        self.step as f64 * self.world.controller.dt as f64
    }

    /// Whether the run has ended.
    pub fn is_finished(&self) -> bool {
        self.status.is_some()
    }

    /// Plans and drives one displacement. Returns false once the run has ended.
    pub fn step_displacement(&mut self) -> bool {
        if self.status.is_some() {
            return false;
        }
        let xi = self.world.planner.tolerance;
        let here = vec(self.pose);
        while (here - self.world.goals[self.goal_index]).length() <= xi {
            if self.goal_index + 1 == self.world.goals.len() {
                self.status = Some(RunStatus::Reached);
                return false;
            }
            self.goal_index += 1;
            self.leg_positions.clear();
            self.routing = None;
            self.leg_saw_mover = false;
            self.drop_ahead();
            self.entry = None;
            self.classic = ClassicMemory::default();
        }
        if self.displacements.len() >= self.world.planner.max_displacements as usize {
            self.status = Some(RunStatus::MaxDisplacements);
            return false;
        }
        if let Some(which) = self.kind.classic() {
            return self.step_classic(which);
        }
        let mut d = match self.ahead.take() {
            Some(d) => d,
            None => self.plan_here(),
        };
        d.planning_time_s += std::mem::take(&mut self.dropped_planning_s);
        let Some(target) = d.local_objective() else {
            if self.world.moving_obstacles.is_empty() {
                self.displacements.push(d);
                self.status = Some(RunStatus::Stuck);
                return false;
            }
            // Blocked by what moves, and not threatened where it stands: hold still for the
            // wait the planner predicted (at least half a second), then scan again.
            let seconds = (d.wait_s as f64).max(0.5);
            let end = self.hold(seconds, d.index as u32, &d.movers);
            d.motion_end = end;
            d.arrival = Some(vec(self.pose));
            self.waypoints.push(vec(self.pose));
            self.displacements.push(d);
            return self.after_motion(end);
        };
        // Near a sensed mover, continuous motion drives the stop mode's reference too: the
        // one the planner checked against the movers' predicted positions (planner::moving::MoverCheck).
        let (end, arrival) = match self.world.controller.motion {
            Motion::Continuous if d.movers.is_empty() => self.drive_through(&d, target),
            Motion::Stop | Motion::Continuous => {
                self.drive(target, d.index as u32, &d.movers, d.limits)
            }
        };
        d.motion_end = end;
        d.arrival = Some(arrival);
        if is_visit(&d) {
            self.leg_positions.push(d.position);
        }
        self.waypoints.push(arrival);
        self.displacements.push(d);
        self.after_motion(end)
    }

    /// One control period of a classic planner: scan here, command (v, w), track that arc
    /// for the period (or, with nothing to command, end stuck, or hold while something
    /// moves near).
    fn step_classic(&mut self, which: classic::Classic) -> bool {
        let p = self.world.planner;
        let (here, t, heading, movers, scan) = self.sense_here();
        let started = web_time::Instant::now();
        let goal = self.world.goals[self.goal_index];
        let points = scan.obstacle_points(p.virtual_radius());
        let last = self
            .trajectory
            .last()
            .map(|s| s.control)
            .unwrap_or_default();
        let kinematics = classic_kinematics(&self.world);
        let input = classic::ClassicInput {
            position: here,
            heading,
            now: classic::Command {
                v: last.v as f32,
                w: last.w as f32,
            },
            goal,
            scan: &scan,
            points: &points,
            kinematics,
        };
        let step = classic::step(which, &input, &p, &mut self.classic);
        let end = step
            .command
            .map(|c| classic::drive(here, heading, c, kinematics.period).0);
        let candidates: Vec<planner::Candidate> = end
            .map(|e| planner::Candidate {
                point: e,
                terms: planner::Terms::of_motion(e, goal, &points),
            })
            .into_iter()
            .collect();
        let mut d = Displacement {
            index: self.displacements.len(),
            time: t,
            position: here,
            heading,
            goal,
            goal_index: self.goal_index,
            virtual_radius: p.virtual_radius(),
            obstacle_points: points,
            search_radius: p.search_radius,
            escape_steps: 0,
            route: Vec::new(),
            routed: false,
            earlier_positions: Vec::new(),
            chosen: end.map(|_| 0),
            candidates,
            safety: planner::SafetyTable::unconstrained(),
            ga: None,
            planning_time_s: started.elapsed().as_secs_f64(),
            movers,
            prediction_horizon: 0.0,
            wait_s: 0.0,
            limits: reference_limits(&self.world),
            evasion: Evasion::None,
            motion_end: MotionEnd::NotDriven,
            arrival: None,
            planned_from: None,
            classic: Some(step),
            scan,
        };
        self.reference_start = None;
        let command = d.classic.as_ref().and_then(|s| s.command);
        let end = match command {
            Some(c) => {
                let twist = Twist {
                    from: self.pose,
                    command: c,
                    period: kinematics.period as f64,
                    goal,
                };
                self.track(&Track::Twist(twist), d.index as u32, &[]).0
            }
            None if self.world.moving_obstacles.is_empty() || d.movers.is_empty() => {
                self.displacements.push(d);
                self.status = Some(RunStatus::Stuck);
                return false;
            }
            None => self.hold(0.5, d.index as u32, &[]),
        };
        d.motion_end = end;
        d.arrival = Some(vec(self.pose));
        self.waypoints.push(vec(self.pose));
        self.displacements.push(d);
        self.after_motion(end)
    }

    /// What the robot senses where it is now: its position, the time, its heading, the moving
    /// obstacles in range (where they are and how fast they go: the planner predicts them)
    /// and the scan.
    fn sense_here(&self) -> (Vec2, f64, f32, Vec<SensedMover>, crate::sensing::Scan) {
        let p = &self.world.planner;
        let (here, t, heading) = (vec(self.pose), self.time(), self.pose.alpha as f32);
        let dt = self.world.controller.dt as f64;
        let movers = self.sensors.movers(here, t, dt, p.max_range);
        let scan = self.sensors.scan(here, heading, t, p.rays(), p.max_range);
        (here, t, heading, movers, scan)
    }

    /// Whether the current goal is the last: the run ends there.
    fn on_last_goal(&self) -> bool {
        self.goal_index + 1 == self.world.goals.len()
    }

    /// Scans where the robot is and plans displacement m from there (with the trap check
    /// and the map's route, [`planner::memory`]).
    fn plan_here(&mut self) -> Displacement {
        let (here, t, heading, movers, scan) = self.sense_here();
        let p = &self.world.planner;
        // The map's upkeep and the route are the planner's work: they count in its time.
        let started = web_time::Instant::now();
        self.leg_saw_mover |= !movers.is_empty();
        let goal = self.world.goals[self.goal_index];
        let near = (here, p.virtual_radius());
        let route = self.routing.as_mut().map(|r| {
            r.add_scan(&scan, &movers);
            r.route(goal, near)
        });
        let mut memory_s = started.elapsed().as_secs_f64();
        let input = PlanInput {
            index: self.displacements.len(),
            time: t,
            heading,
            goal,
            goal_index: self.goal_index,
            last_goal: self.on_last_goal(),
            earlier_positions: &self.leg_positions,
            scan,
            movers: &movers,
            limits: reference_limits(&self.world),
            route,
            obstacle_points: None,
        };
        let mut d = planner::plan(self.kind, input.clone(), p, &self.world.robot);
        // Trapped (the escape rule is spent and every safe choice is a revisit, or the leg
        // has stalled), and nothing moving was sensed in the leg (a mover's blockade passes;
        // the revisits it caused are no trap). The rest of the leg routes through the map,
        // and this displacement is planned again so.
        if self.finds_trapped(&d) {
            let started = web_time::Instant::now();
            // Everything sensed so far (other legs' scans too: obstacles stay), and this scan.
            let mut routing = Routing::new(ObstacleMap::after(&self.world, &self.displacements));
            routing.add_scan(&input.scan, &movers);
            let route = routing.route(goal, near);
            self.routing = Some(routing);
            memory_s += started.elapsed().as_secs_f64();
            let routed = PlanInput {
                earlier_positions: &[],
                route: Some(route),
                ..input
            };
            // The plan that found the trap was work done too.
            let first_s = d.planning_time_s;
            d = planner::plan(self.kind, routed, p, &self.world.robot);
            d.planning_time_s += first_s;
            self.leg_positions.clear();
        }
        d.planning_time_s += memory_s;
        d
    }

    /// Whether plan `d` finds the robot trapped: the escape rule is spent and every safe choice
    /// is a revisit ([`planner::memory::trapped`]), or the leg has stalled, coming no nearer
    /// the goal for a way round the world ([`planner::memory::stalled`]); in a leg that does
    /// not route yet, where nothing moving was sensed (a mover's blockade passes; the revisits
    /// it caused are no trap), under this project's reading of F.
    fn finds_trapped(&self, d: &Displacement) -> bool {
        let p = &self.world.planner;
        self.routing.is_none()
            && !self.leg_saw_mover
            && p.reading == crate::world::Reading::Sum
            && (planner::memory::trapped(
                p.escape,
                d.chosen_candidate().is_some_and(|c| c.terms.revisited),
                d.escape_steps,
                p.escape_growth,
                d.search_radius,
                p.virtual_radius(),
            ) || planner::memory::stalled(
                p.escape,
                &self.leg_positions,
                self.world.goals[self.goal_index],
                self.extent,
                p.search_radius,
            ))
    }

    /// Ends the run after a contact; true when it goes on.
    fn after_motion(&mut self, end: MotionEnd) -> bool {
        if end == MotionEnd::Collided {
            self.status = Some(RunStatus::Collided);
            return false;
        }
        true
    }

    /// Records the sample at the current step and whether the body overlaps anything there
    /// (the first contact ends the run).
    fn record(&mut self, reference: Pose, control: ControlOutput, index: u32) -> bool {
        let t = self.time();
        self.trajectory.push(TrackSample {
            t,
            pose: self.pose,
            reference,
            control,
            displacement: index,
        });
        let here = vec(self.pose);
        match self.world.contact_at(here, self.world.robot.radius, t) {
            Some(with) => {
                self.contact = Some(Contact {
                    time: t,
                    position: here,
                    with,
                });
                true
            }
            None => false,
        }
    }

    /// Tracks the reference to `target`; returns how it ended and where the robot stopped.
    ///
    /// It stops early (to plan again from there) when a moving obstacle comes nearer than
    /// the safety distance and nearer than the plan expected: a quarter radius nearer than
    /// its predicted position (`sensed`, as the planner saw it) would be, or, for one the
    /// robot did not sense, than it was at the start. A mover that keeps to its prediction
    /// does not stop a motion planned around it (an evasion runs to its end).
    fn drive(
        &mut self,
        target: Vec2,
        index: u32,
        sensed: &[SensedMover],
        limits: ReferenceLimits,
    ) -> (MotionEnd, Vec2) {
        let from = self.reference_start.take().unwrap_or(self.pose);
        let reference = limits.reference(
            (from.x, from.y),
            from.alpha,
            (target.x as f64, target.y as f64),
        );
        self.track(&Track::Stop(reference), index, sensed)
    }

    /// Tracks `reference` with the controller, recording every step, until it ends (at rest
    /// within xi of its target, or, for a reference that ends moving, at its last sample),
    /// times out, a mover closes in beyond the plan, or the body touches something.
    fn track(
        &mut self,
        reference: &Track,
        index: u32,
        sensed: &[SensedMover],
    ) -> (MotionEnd, Vec2) {
        let w = &self.world;
        let dt = w.controller.dt as f64;
        let xi = w.planner.tolerance as f64;
        let settle = budget::settle_time(reference.duration());
        let watch = self.watch(sensed);
        let mut local_step = 0u64;
        loop {
            let tau = local_step as f64 * dt;
            let r = reference.at(tau);
            let out = self.controller.control(self.pose, &r);
            self.pose = rk4_step(
                self.pose,
                out.v_right,
                out.v_left,
                self.controller.wheel_base,
                dt,
            );
            self.step += 1;
            local_step += 1;
            let t = self.time();
            let reference_pose = Pose {
                x: r.x,
                y: r.y,
                alpha: r.alpha,
            };
            let here = vec(self.pose);
            if self.record(reference_pose, out, index) {
                return (MotionEnd::Collided, here);
            }
            // A classic period ends where the goal is reached.
            if let Track::Twist(twist) = reference
                && here.distance(twist.goal) <= xi as f32
            {
                return (MotionEnd::Arrived, here);
            }
            // The world's budget caps every displacement (validation keeps it small).
            if local_step >= self.steps_cap {
                return (MotionEnd::Timeout, here);
            }
            if tau >= reference.duration() {
                // Driving through: the next reference goes on from the next step.
                if !reference.stops() {
                    return (MotionEnd::Arrived, here);
                }
                let (tx, ty) = reference.target();
                let dist = ((self.pose.x - tx).powi(2) + (self.pose.y - ty).powi(2)).sqrt();
                if dist <= xi {
                    return (MotionEnd::Arrived, here);
                }
                if tau > reference.duration() + settle {
                    return (MotionEnd::Timeout, here);
                }
            }
            if tau > 0.1 && self.beyond_plan(here, t, tau, &watch) {
                return (MotionEnd::Replanned, here);
            }
        }
    }

    /// Continuous motion: plans the next displacement from `target` (u_lo(m) of `d`) with a
    /// scan from here, joins the two segments with an arc when one keeps the body clear, and
    /// tracks the blended reference through `target` (or to rest at it).
    fn drive_through(&mut self, d: &Displacement, target: Vec2) -> (MotionEnd, Vec2) {
        let limits = continuous_limits(&self.world);
        let dt = self.world.controller.dt as f64;
        let radius = self.world.robot.radius;
        let entry = match self.entry.take() {
            Some((corner, carry)) => Entry::Through(corner, carry),
            None => {
                let from = self.reference_start.take().unwrap_or(self.pose);
                Entry::Rest((from.x, from.y), from.alpha)
            }
        };
        let line_from = match entry {
            Entry::Through(c, _) => c.ends().1,
            Entry::Rest(from, _) => from,
        };
        let mut ahead = self.plan_ahead(d, target);
        // The corner is planning work too: it counts in the look-ahead's time.
        let started = web_time::Instant::now();
        let exit = ahead
            .as_ref()
            .and_then(|a| self.exit_corner(d, a, (line_from, target), &limits));
        if let Some(a) = &mut ahead {
            a.planning_time_s += started.elapsed().as_secs_f64();
        }
        // Slower near sensed surfaces: the clearance of the straight part.
        let mut points: Vec<Vec2> = d.obstacle_points.clone();
        if let Some(a) = &ahead {
            points.extend_from_slice(&a.obstacle_points);
        }
        let line_to = exit.map_or((target.x as f64, target.y as f64), |c| c.ends().0);
        let clearance = segment_clearance(&points, line_from, line_to) - radius as f64;
        let line_speed = limits.near_surfaces(clearance);
        let reference = BlendedReference::new(
            entry,
            (target.x as f64, target.y as f64),
            exit,
            line_speed,
            &limits,
            dt,
        );
        let carry = reference.carry();
        let (end, here) = self.track(&Track::Through(reference), d.index as u32, &d.movers);
        match (end, exit, ahead) {
            (MotionEnd::Arrived, Some(corner), Some(a)) => {
                self.ahead = Some(a);
                self.entry = Some((corner, carry));
            }
            (_, _, Some(a)) => self.dropped_planning_s += a.planning_time_s,
            _ => {}
        }
        (end, here)
    }

    /// Continuous motion: displacement m+1 planned from `target` = u_lo(m) of `d` now, while
    /// the robot is on its way there: the scan is taken where the robot is and seen from
    /// `target` ([`crate::sensing::Scan::seen_from`]); the same planner, F, B and safety rules
    /// choose u_lo(m+1). None (the robot will stop at `target`, as in stop mode) when `target`
    /// is the goal, a moving obstacle is sensed, `target` is farther than half the sensors'
    /// range, the scan does not see it, or the plan finds the robot trapped.
    fn plan_ahead(&mut self, d: &Displacement, target: Vec2) -> Option<Displacement> {
        let p = &self.world.planner;
        let goal = self.world.goals[self.goal_index];
        if target == goal || !d.movers.is_empty() {
            return None;
        }
        let here = vec(self.pose);
        let t = self.time();
        let dt = self.world.controller.dt as f64;
        let movers = self.sensors.movers(here, t, dt, p.max_range);
        if !movers.is_empty() || (target - here).length() > 0.5 * p.max_range {
            return None;
        }
        let scan = self
            .sensors
            .scan(here, self.pose.alpha as f32, t, p.rays(), p.max_range);
        let started = web_time::Instant::now();
        if !scan.contains(target) {
            return None;
        }
        let segment = target - d.position;
        let heading = if segment.length() > 0.0 {
            segment.y.atan2(segment.x)
        } else {
            d.heading
        };
        let seen = scan.seen_from(target, heading);
        let near = (target, p.virtual_radius());
        let route = self.routing.as_mut().map(|r| {
            r.add_scan(&scan, &movers);
            r.route(goal, near)
        });
        let mut earlier = self.leg_positions.clone();
        if is_visit(d) {
            earlier.push(d.position);
        }
        let input = PlanInput {
            index: d.index + 1,
            time: t,
            heading,
            goal,
            goal_index: self.goal_index,
            last_goal: self.on_last_goal(),
            earlier_positions: &earlier,
            // Every surface sensed within r_pv of u_lo(m): what a scan there would mostly see.
            obstacle_points: Some(scan.hits_within(target, p.virtual_radius())),
            scan: seen,
            movers: &[],
            limits: reference_limits(&self.world),
            route,
        };
        let prepare_s = started.elapsed().as_secs_f64();
        let mut a = planner::plan(self.kind, input, p, &self.world.robot);
        a.planning_time_s += prepare_s;
        a.planned_from = Some(here);
        if self.finds_trapped(&a) {
            self.dropped_planning_s += a.planning_time_s;
            return None;
        }
        Some(a)
    }

    /// The arc through `target` = u_lo(m) from the segment `line_from -> target` onto the
    /// next one, `target -> u_lo(m+1)` of `ahead`: the longest tangent length up to half of
    /// each segment whose arc keeps the body (with the safety margin) clear of the obstacle
    /// points of both scans and, with the body, inside one of their DPs (the region the scans
    /// saw free), at a speed from which the robot can still stop at u_lo(m+1). None: stop at
    /// `target`.
    fn exit_corner(
        &self,
        d: &Displacement,
        ahead: &Displacement,
        (line_from, target): ((f64, f64), Vec2),
        limits: &ContinuousLimits,
    ) -> Option<Corner> {
        let next = ahead.local_objective()?;
        let t = (target.x as f64, target.y as f64);
        let (inx, iny) = (t.0 - line_from.0, t.1 - line_from.1);
        let incoming = (inx * inx + iny * iny).sqrt();
        let out = next - target;
        let outgoing = out.length() as f64;
        if incoming < 1e-6 || outgoing < 1e-6 {
            return None;
        }
        let radius = self.world.robot.radius as f64;
        let keep = radius + self.world.planner.margin(self.world.robot.radius) as f64;
        let max_tangent = incoming.min(0.5 * outgoing);
        // The body on the arc inside a scan's DP: R from its boundary, and the allowance B's
        // body check makes for a surface between two rays (2 d gamma at distance d).
        let r = self.world.robot.radius;
        let scans = [&d.scan, &ahead.scan];
        // Each DP's vertices, and their offsets from its origin (the inside test's form),
        // once for every sample of every tangent length tried.
        let polygons = scans.map(|scan| scan.dp_points());
        let offsets: Vec<Vec<Vec2>> = polygons
            .iter()
            .zip(scans)
            .map(|(points, scan)| points.iter().map(|p| *p - scan.origin).collect())
            .collect();
        let inside = |i: usize, q: Vec2| {
            let scan = scans[i];
            let off = q - scan.origin;
            let allowance = 2.0 * scan.gamma * (off.length() + r);
            crate::sensing::dp_contains(&offsets[i], scan.theta0, off, off.y.atan2(off.x))
                && crate::sensing::boundary_distance(&polygons[i], q) >= r + allowance
        };
        let clear = |c: &Corner| {
            let mut nearest = f64::INFINITY;
            for (x, y) in c.samples(16) {
                let q = Vec2::new(x as f32, y as f32);
                if !inside(0, q) && !inside(1, q) {
                    return None;
                }
                for o in d.obstacle_points.iter().chain(&ahead.obstacle_points) {
                    nearest = nearest.min(o.distance(q) as f64);
                }
            }
            (nearest >= keep).then_some(nearest - radius)
        };
        let heading_in = iny.atan2(inx);
        let heading_out = (out.y as f64).atan2(out.x as f64);
        // From the corner speed the robot must be able to stop at u_lo(m+1).
        let stop_cap = |b: f64| (2.0 * limits.accel * (outgoing - b).max(0.0)).sqrt();
        let c = blend::corner(
            t,
            heading_in,
            heading_out,
            max_tangent,
            stop_cap(max_tangent),
            limits,
            &clear,
        )?;
        let speed = c.speed.min(stop_cap(c.tangent));
        Some(Corner { speed, ..c }).filter(|c| c.speed > 0.0)
    }

    /// Drops the look-ahead plan (its planner time counts in the next displacement's).
    fn drop_ahead(&mut self) {
        if let Some(a) = self.ahead.take() {
            self.dropped_planning_s += a.planning_time_s;
        }
    }

    /// What to watch while displacement `sensed` was planned for runs: per moving obstacle,
    /// what the planner sensed of it (if anything), and its gap to the body now.
    fn watch<'a>(&self, sensed: &'a [SensedMover]) -> Watch<'a> {
        let (here, t) = (vec(self.pose), self.time());
        let radius = self.world.robot.radius;
        let movers = &self.world.moving_obstacles;
        let mut by_index = vec![None; movers.len()];
        for s in sensed {
            by_index[s.index] = Some(s);
        }
        Watch {
            sensed: by_index,
            start_gap: movers
                .iter()
                .map(|m| m.distance_at(here, t) - radius)
                .collect(),
        }
    }

    /// Whether a moving obstacle closes in beyond what the plan expected, at time `t` (`tau`
    /// into the displacement) with the robot at `here`: nearer than three radii and a quarter
    /// radius nearer than its predicted position (as the planner sensed it) would be; or one
    /// the robot did not sense comes into range (d_max), or nearer than the safety distance
    /// and than it was at the start. The quarter radius is hysteresis against replanning at
    /// every step; a mover that keeps to its prediction does not stop a motion planned around
    /// it (an evasion runs to its end), one that turns does, early.
    fn beyond_plan(&self, here: Vec2, t: f64, tau: f64, watch: &Watch<'_>) -> bool {
        let radius = self.world.robot.radius;
        let safety = self.world.planner.moving_safety.unwrap_or(radius);
        let range = self.world.planner.max_range;
        self.world
            .moving_obstacles
            .iter()
            .zip(watch.sensed.iter().zip(&watch.start_gap))
            .any(|(m, (sensed, gap0))| {
                let gap = m.distance_at(here, t) - radius;
                match sensed {
                    Some(s) => {
                        let expected = s.distance_at(here, tau as f32) - radius;
                        gap < 3.0 * radius && gap < expected - 0.25 * radius
                    }
                    // One the robot did not sense comes into its sensors' range (or, whatever
                    // that range, closes in within the safety distance): plan again, seeing it.
                    None => gap + radius <= range || (gap < safety && gap < gap0 - 0.25 * radius),
                }
            })
    }

    /// Holds the robot still for `seconds` (zero wheel speeds), recording the samples; ends
    /// early on a contact, or (replanned) when a mover closes in beyond the plan.
    fn hold(&mut self, seconds: f64, index: u32, sensed: &[SensedMover]) -> MotionEnd {
        let dt = self.world.controller.dt as f64;
        let steps = ((seconds / dt).ceil() as u64).min(self.steps_cap);
        let watch = self.watch(sensed);
        let here = vec(self.pose);
        for i in 1..=steps {
            self.step += 1;
            if self.record(self.pose, ControlOutput::default(), index) {
                return MotionEnd::Collided;
            }
            let tau = i as f64 * dt;
            if self.beyond_plan(here, self.time(), tau, &watch) {
                return MotionEnd::Replanned;
            }
        }
        MotionEnd::Waited
    }

    /// Runs to the end and returns the trace.
    pub fn run(mut self) -> Run {
        while self.step_displacement() {}
        self.finish()
    }

    /// The trace so far (status: how it ended, or max_displacements if it had not).
    pub fn finish(self) -> Run {
        Run {
            world: self.world,
            planner: self.kind,
            displacements: self.displacements,
            waypoints: self.waypoints,
            trajectory: self.trajectory,
            status: self.status.unwrap_or(RunStatus::MaxDisplacements),
            contact: self.contact,
        }
    }
}

/// The limits of every displacement's reference in `world`: the cruise speed, ramps of 2 v
/// per second, the turn rate ([`budget::cruise_speed`], [`budget::turn_rate`]). The
/// simulation drives by them and the planner predicts a candidate's motion by the same.
pub fn reference_limits(world: &World) -> ReferenceLimits {
    let v = budget::cruise_speed(world);
    ReferenceLimits {
        cruise: v,
        accel: 2.0 * v,
        turn_rate: budget::turn_rate(world),
    }
}

/// The limits of continuous motion in `world`: a cruise of [`budget::top_cruise`] (not the
/// reference speed v_r, which is the stop mode's), accelerations of 2 cruise per second, and
/// the stop mode's limits for a start from rest.
pub fn continuous_limits(world: &World) -> ContinuousLimits {
    let cruise = budget::top_cruise(world);
    ContinuousLimits {
        cruise,
        accel: 2.0 * cruise,
        wheel_base: world.robot.wheel_base as f64,
        radius: world.robot.radius as f64,
        stop: reference_limits(world),
    }
}

/// The limits a classic planner commands within in `world`: those of continuous motion
/// ([`continuous_limits`]), the safety margin and the control period Δt_c (at least dt).
pub fn classic_kinematics(world: &World) -> Kinematics {
    let limits = continuous_limits(world);
    Kinematics {
        cruise: limits.cruise as f32,
        accel: limits.accel as f32,
        wheel_base: world.robot.wheel_base,
        radius: world.robot.radius,
        margin: world.planner.margin(world.robot.radius),
        // At least one control step.
        period: world.planner.classic_period.max(world.controller.dt),
    }
}

/// kappa of the controller in `world` under planner `kind`: the world's `lateral_scale`, raised
/// in continuous motion (which the classic planners drive in) where the cruise would take the discrete lateral loop's gain v^2/kappa beyond 1/(4 dt) (the
/// bound `dpna check` advises for v_r; a world tuned for its v_r would otherwise steer too
/// hard at the cruise).
pub fn lateral_scale(world: &World, kind: PlannerKind) -> f64 {
    let c = &world.controller;
    let kappa = c.lateral_scale as f64;
    // The classics drive at continuous motion's cruise.
    let motion = if kind.classic().is_some() {
        Motion::Continuous
    } else {
        c.motion
    };
    match motion {
        Motion::Stop => kappa,
        Motion::Continuous => {
            let v = continuous_limits(world).cruise;
            kappa.max(4.0 * c.dt as f64 * v * v)
        }
    }
}

/// The smallest distance from `points` to the segment `a -> b` (infinite with no points).
fn segment_clearance(points: &[Vec2], a: (f64, f64), b: (f64, f64)) -> f64 {
    let (a, b) = (
        Vec2::new(a.0 as f32, a.1 as f32),
        Vec2::new(b.0 as f32, b.1 as f32),
    );
    points
        .iter()
        .map(|p| crate::geom::point_segment_distance(*p, a, b) as f64)
        .fold(f64::INFINITY, f64::min)
}

/// A classic planner's period: the arc of a constant (v, w) from the robot's pose.
struct Twist {
    from: Pose,
    command: classic::Command,
    period: f64,
    /// The leg's goal: the period ends where it is reached.
    goal: Vec2,
}

impl Twist {
    fn at(&self, tau: f64) -> ReferenceState {
        let (v, w) = (self.command.v as f64, self.command.w as f64);
        let p = crate::control::arc(self.from, v, w, tau);
        ReferenceState {
            x: p.x,
            y: p.y,
            alpha: p.alpha,
            v,
            dv: 0.0,
            w,
        }
    }
}

/// The reference a displacement tracks: stop mode's turn-then-drive, continuous motion's
/// blended path, or a classic planner's arc.
enum Track {
    Stop(Reference),
    Through(BlendedReference),
    Twist(Twist),
}

impl Track {
    fn at(&self, tau: f64) -> ReferenceState {
        match self {
            Track::Stop(r) => r.at(tau),
            Track::Through(r) => r.at(tau),
            Track::Twist(r) => r.at(tau),
        }
    }

    fn duration(&self) -> f64 {
        match self {
            Track::Stop(r) => r.duration(),
            Track::Through(r) => r.duration(),
            Track::Twist(r) => r.period,
        }
    }

    fn target(&self) -> (f64, f64) {
        match self {
            Track::Stop(r) => r.target(),
            Track::Through(r) => r.target(),
            Track::Twist(r) => {
                let end = r.at(r.period);
                (end.x, end.y)
            }
        }
    }

    fn stops(&self) -> bool {
        match self {
            Track::Stop(_) => true,
            Track::Through(r) => r.stops(),
            Track::Twist(_) => false,
        }
    }
}

/// A routing leg's state: the robot's map of the obstacles and the last route through it.
struct Routing {
    map: ObstacleMap,
    /// The last route, while no cell became blocked since (a leg's goal does not change).
    route: Option<std::sync::Arc<planner::memory::Route>>,
}

impl Routing {
    fn new(map: ObstacleMap) -> Self {
        Self { map, route: None }
    }

    /// Remembers `scan`'s static hits; a newly blocked cell makes the last route stale.
    fn add_scan(&mut self, scan: &crate::sensing::Scan, movers: &[SensedMover]) {
        if self.map.add_scan(scan, movers) {
            self.route = None;
        }
    }

    /// The route to `goal` for a robot at `near.0` with candidates within `near.1`: the last
    /// one while it is valid and was settled far enough, else a new one, kept.
    fn route(&mut self, goal: Vec2, near: (Vec2, f32)) -> std::sync::Arc<planner::memory::Route> {
        match &self.route {
            Some(r) if r.covers(near.0, near.1) => std::sync::Arc::clone(r),
            _ => {
                let r = std::sync::Arc::new(self.map.route_near(goal, Some(near)));
                self.route = Some(std::sync::Arc::clone(&r));
                r
            }
        }
    }
}

/// Whether the place displacement `d` left from counts as a visit, for the revisit term of
/// later displacements on its leg: not when a moving obstacle decided it (an evasion, a wait,
/// a detour, [`Evasion`]): a place left because a mover came is no trap.
fn is_visit(d: &Displacement) -> bool {
    d.evasion == Evasion::None
}

/// Simulates `world` with `kind` to the end.
pub fn simulate(world: &World, kind: PlannerKind) -> Run {
    Simulation::new(world.clone(), kind).run()
}

/// Replans `run` from its state at time `t` towards new `goals` (the paper's Fig. 9: the goal
/// moved while the robot drives): the trace up to `t` is kept, the displacement in progress is
/// cut there, and the simulation continues from the robot's pose at `t`.
///
/// `goals` is the whole goal list after the edit, leg for leg (empty: unchanged). The goals
/// reached before `t` stay reached: the robot continues on the leg it was on (goal i of the
/// new list, at most the last), and only that leg's earlier positions count as revisits
/// (those the run counted: not those of displacements a mover decided, [`Evasion`]).
pub fn replan_from(run: &Run, t: f64, goals: Vec<Vec2>) -> Simulation {
    let mut world = run.world.clone();
    if !goals.is_empty() {
        world.goals = goals;
    }
    let i = run.sample_index_at(t);
    let trajectory: Vec<TrackSample> = run.trajectory[..=i].to_vec();
    let now = trajectory[i];
    let pose = now.pose;
    let current = if i == 0 { 0 } else { now.displacement as usize };
    let mut displacements: Vec<Displacement> = run
        .displacements
        .iter()
        .filter(|d| d.index < current || (d.index == current && i > 0))
        .cloned()
        .collect();
    let here = vec(pose);
    if let Some(last) = displacements.last_mut()
        && last.index == current
    {
        last.motion_end = MotionEnd::Replanned;
        last.arrival = Some(here);
    }
    let mut waypoints = vec![run.waypoints[0]];
    waypoints.extend(displacements.iter().filter_map(|d| d.arrival));
    let leg = displacements
        .last()
        .map_or(0, |d| d.goal_index)
        .min(world.goals.len() - 1);
    let leg_positions = displacements
        .iter()
        .filter(|d| d.goal_index == leg && is_visit(d))
        .map(|d| d.position)
        .collect();
    let dt = world.controller.dt as f64;
    let step = (now.t / dt).round() as u64;
    let mut sim = Simulation::resume(
        world,
        run.planner,
        step,
        pose,
        leg,
        leg_positions,
        displacements,
        waypoints,
        trajectory,
    );
    // Replanned before the first motion: the first reference still starts at the world's start.
    if i == 0 && now.pose != now.reference {
        sim.reference_start = Some(now.reference);
    }
    sim
}
