//! Criterion benchmarks: a whole plan per world (DPNA and DPNA-GA), one displacement at
//! K = 360, N = 1000, and one displacement against N and K (`scaling`).
// criterion_group! defines an undocumented `pub fn benches`.
#![allow(missing_docs)]

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use dpna::planner::{PlanInput, PlannerKind, plan};
use dpna::sensing::SensorWorld;
use dpna::world::load_world;
use std::hint::black_box;

fn worlds() -> Vec<dpna::world::World> {
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/worlds");
    let mut paths: Vec<_> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .collect();
    paths.sort();
    paths.iter().map(|p| load_world(p).unwrap()).collect()
}

/// Planner time only, summed over the run (what `planning_time_ms` reports), per iteration.
fn whole_plan(c: &mut Criterion) {
    let mut group = c.benchmark_group("whole_plan");
    group.sample_size(20);
    for w in worlds() {
        for kind in [PlannerKind::Dpna, PlannerKind::DpnaGa] {
            group.bench_with_input(BenchmarkId::new(kind.name(), &w.name), &w, |b, w| {
                b.iter_custom(|iters| {
                    let mut total = std::time::Duration::ZERO;
                    for _ in 0..iters {
                        let run = dpna::sim::simulate(black_box(w), kind);
                        total += std::time::Duration::from_secs_f64(run.planning_time_s());
                    }
                    total
                })
            });
        }
    }
    group.finish();
}

/// One displacement from S1's start with K = 360 and N = 1000.
fn one_displacement(c: &mut Criterion) {
    let mut w = load_world(concat!(env!("CARGO_MANIFEST_DIR"), "/worlds/s1.toml")).unwrap();
    w.planner.sensors = 8;
    w.planner.rotations = 45;
    w.planner.candidates = 1000;
    let sensors = SensorWorld::new(&w);
    let p = w.planner;
    let scan = sensors.scan(glam::Vec2::new(10.0, 18.0), 0.5, 0.0, p.rays(), p.max_range);
    let earlier = [glam::Vec2::new(8.0, 15.0), glam::Vec2::new(6.0, 11.0)];
    c.bench_function("one_displacement_k360_n1000", |b| {
        b.iter(|| {
            let input = PlanInput {
                index: 2,
                time: 0.0,
                heading: 0.5,
                goal: w.final_goal(),
                goal_index: 0,
                last_goal: true,
                earlier_positions: &earlier,
                scan: scan.clone(),
                movers: &[],
                limits: dpna::sim::reference_limits(&w),
                route: None,
                obstacle_points: None,
            };
            black_box(plan(PlannerKind::Dpna, input, &p, &w.robot))
        })
    });
    c.bench_function("scan_k360", |b| {
        b.iter(|| black_box(sensors.scan(glam::Vec2::new(10.0, 18.0), 0.5, 0.0, 360, 10.0)))
    });
}

/// One displacement from S1's start against N (K = 360) and against K (N = 1000): the
/// criterion counterpart of `dpna bench --sweep`.
fn scaling(c: &mut Criterion) {
    let base = load_world(concat!(env!("CARGO_MANIFEST_DIR"), "/worlds/s1.toml")).unwrap();
    let sensors = SensorWorld::new(&base);
    let here = glam::Vec2::new(10.0, 18.0);
    let mut group = c.benchmark_group("scaling");
    group.sample_size(20);
    let mut run = |label: &str, value: usize, p: dpna::world::PlannerParams| {
        let scan = sensors.scan(here, 0.5, 0.0, p.rays(), p.max_range);
        group.bench_with_input(BenchmarkId::new(label, value), &scan, |b, scan| {
            b.iter(|| {
                let input = PlanInput {
                    index: 0,
                    time: 0.0,
                    heading: 0.5,
                    goal: base.final_goal(),
                    goal_index: 0,
                    last_goal: true,
                    earlier_positions: &[],
                    scan: scan.clone(),
                    movers: &[],
                    limits: dpna::sim::reference_limits(&base),
                    route: None,
                    obstacle_points: None,
                };
                black_box(plan(PlannerKind::Dpna, input, &p, &base.robot))
            })
        });
    };
    for n in [100, 1000, 10000] {
        let p = dpna::world::PlannerParams {
            candidates: n,
            ..base.planner
        };
        run("n", n as usize, p);
    }
    for k in [36u32, 360, 3600] {
        let p = dpna::world::PlannerParams {
            sensors: 4,
            rotations: k / 4,
            ..base.planner
        };
        run("k", k as usize, p);
    }
    group.finish();
}

criterion_group!(benches, one_displacement, scaling, whole_plan);
criterion_main!(benches);
