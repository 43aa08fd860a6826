//! DPNA-GA (ref. [17]), the paper's baseline: the local objective is found by a genetic
//! algorithm over (x, y) points in the r_d disk, minimising the same F.
//!
//! Real-coded individuals; binary tournament selection; arithmetic crossover at rate Rc;
//! Gaussian mutation per gene (sigma = r_d/10) at the mutation rate, pulled back into the disk;
//! one elite carried over unchanged. J individuals, H generations, seeded. When the goal lies
//! within r_d it is one of the initial individuals (as DPNA always evaluates it).

use super::eval::Evaluator;
use super::{Candidate, GaTrace};
use crate::rng::Rng;
use crate::world::PlannerParams;
use glam::Vec2;

/// Runs the GA; returns every evaluated individual, the index of the best, and the trace.
pub fn choose(
    e: &Evaluator,
    params: &PlannerParams,
    m: usize,
) -> (Vec<Candidate>, Option<usize>, GaTrace) {
    let origin = e.origin();
    let r_d = e.search_radius();
    let j = params.ga_population as usize;
    let h = params.ga_generations as usize;
    let mut rng = Rng::new(params.seed, 0x6A00_0000 + m as u64);
    let mut evaluated: Vec<Candidate> = Vec::with_capacity(j * (h + 1));
    let clamp = |p: Vec2| {
        let d = p - origin;
        let len = d.length();
        if len > r_d {
            origin + d * (r_d / len)
        } else {
            p
        }
    };
    let eval = |p: Vec2, out: &mut Vec<Candidate>| -> u32 {
        out.push(Candidate {
            point: p,
            terms: e.evaluate(p),
        });
        (out.len() - 1) as u32
    };
    let cost = |c: &Candidate| {
        if c.terms.f.is_finite() {
            c.terms.f
        } else {
            f32::MAX
        }
    };

    let mut population: Vec<u32> = Vec::with_capacity(j);
    if (e.goal() - origin).length() <= r_d {
        population.push(eval(e.goal(), &mut evaluated));
    }
    while population.len() < j {
        let r = r_d * rng.next_f32().sqrt();
        let a = rng.next_f32() * std::f32::consts::TAU;
        population.push(eval(
            origin + Vec2::new(r * a.cos(), r * a.sin()),
            &mut evaluated,
        ));
    }
    let mut generations = vec![population.clone()];
    let best_of = |pop: &[u32], ev: &[Candidate]| {
        *pop.iter()
            .min_by(|a, b| cost(&ev[**a as usize]).total_cmp(&cost(&ev[**b as usize])))
            .expect("population is not empty")
    };
    let mut best_f = vec![evaluated[best_of(&population, &evaluated) as usize].terms.f];

    for _ in 0..h {
        let elite = best_of(&population, &evaluated);
        let mut next = vec![elite];
        while next.len() < j {
            let pick = |rng: &mut Rng| {
                let a = population[rng.below(j)];
                let b = population[rng.below(j)];
                if cost(&evaluated[a as usize]) <= cost(&evaluated[b as usize]) {
                    a
                } else {
                    b
                }
            };
            let (ia, ib) = (pick(&mut rng), pick(&mut rng));
            let (pa, pb) = (evaluated[ia as usize].point, evaluated[ib as usize].point);
            let mut child = if rng.next_f32() < params.ga_crossover_rate {
                let l = rng.next_f32();
                pa * l + pb * (1.0 - l)
            } else {
                pa
            };
            for axis in 0..2 {
                if rng.next_f32() < params.ga_mutation_rate {
                    child[axis] += rng.normal() * r_d * 0.1;
                }
            }
            let child = clamp(child);
            // A child that is one of its parents (no crossover and no mutation, or both
            // parents alike) has its F already: F is a function of the point.
            let same = [ia, ib]
                .into_iter()
                .find(|&i| evaluated[i as usize].point == child);
            next.push(match same {
                Some(i) => {
                    let copy = evaluated[i as usize];
                    evaluated.push(copy);
                    (evaluated.len() - 1) as u32
                }
                None => eval(child, &mut evaluated),
            });
        }
        population = next;
        best_f.push(evaluated[best_of(&population, &evaluated) as usize].terms.f);
        generations.push(population.clone());
    }
    let chosen = super::dpna::best_index(&evaluated);
    (
        evaluated,
        chosen,
        GaTrace {
            generations,
            best_f,
        },
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sensing::Scan;
    use crate::world::RobotParams;

    /// F at the origin of an open scan with a wall ahead, goal far away, r_d = 2.
    fn evaluator(params: &PlannerParams) -> Evaluator {
        let scan = Scan::around_origin(
            (0..360)
                .map(|i| if !(20..340).contains(&i) { 3.0 } else { 10.0 })
                .collect(),
        );
        let u_o = scan.obstacle_points(params.virtual_radius());
        Evaluator::new(
            &scan,
            &u_o,
            Vec2::new(0.0, 30.0),
            &[],
            params,
            &RobotParams {
                radius: 0.5,
                ..Default::default()
            },
            2.0,
        )
    }

    fn params(crossover: f32, mutation: f32, j: u32, h: u32) -> PlannerParams {
        PlannerParams {
            ga_population: j,
            ga_generations: h,
            ga_crossover_rate: crossover,
            ga_mutation_rate: mutation,
            ..Default::default()
        }
    }

    /// Runs the GA in [`evaluator`]'s scan.
    fn run_with(
        crossover: f32,
        mutation: f32,
        j: u32,
        h: u32,
    ) -> (Vec<Candidate>, Option<usize>, GaTrace, usize) {
        let params = params(crossover, mutation, j, h);
        let (c, i, t) = choose(&evaluator(&params), &params, 2);
        // Most of the disk is safe, so every comparison below compares finite F.
        let finite = c.iter().filter(|c| c.terms.f.is_finite()).count();
        assert!(finite * 10 > c.len() * 9, "{finite} of {} finite", c.len());
        (c, i, t, params.ga_population as usize)
    }

    fn run(crossover: f32, mutation: f32) -> (Vec<Candidate>, Option<usize>, GaTrace, usize) {
        run_with(crossover, mutation, 8, 12)
    }

    /// Whether `p` lies on the segment between two of `parents` (within rounding).
    fn between(p: Vec2, parents: &[Vec2]) -> bool {
        parents.iter().any(|&a| {
            parents.iter().any(|&b| {
                let ab = b - a;
                let t = if ab.length_squared() > 0.0 {
                    ((p - a).dot(ab) / ab.length_squared()).clamp(0.0, 1.0)
                } else {
                    0.0
                };
                (a + ab * t - p).length() < 1e-4
            })
        })
    }

    #[test]
    fn every_individual_has_f_at_its_point_those_copied_from_a_parent_too() {
        // Rc = 0.5 and a low mutation rate: many children are copies of a parent.
        let params = params(0.5, 0.05, 8, 12);
        let e = evaluator(&params);
        let (evaluated, _, _) = choose(&e, &params, 2);
        let copies = evaluated
            .iter()
            .enumerate()
            .filter(|(i, c)| evaluated[..*i].iter().any(|d| d.point == c.point))
            .count();
        assert!(copies > 20, "{copies} copies");
        for c in &evaluated {
            assert_eq!(c.terms, e.evaluate(c.point), "at {}", c.point);
        }
    }

    #[test]
    fn the_elite_survives_and_the_best_f_never_gets_worse() {
        let (evaluated, chosen, trace, j) = run(0.8, 0.1);
        assert_eq!(trace.generations.len(), 13);
        assert_eq!(
            evaluated.len(),
            j + 12 * (j - 1),
            "the elite is not evaluated again"
        );
        let cost = |i: u32| evaluated[i as usize].terms.f;
        for g in 1..trace.generations.len() {
            let previous = &trace.generations[g - 1];
            let best = previous
                .iter()
                .copied()
                .min_by(|a, b| cost(*a).total_cmp(&cost(*b)));
            assert_eq!(
                Some(trace.generations[g][0]),
                best,
                "generation {g} starts with the elite"
            );
            assert!(trace.best_f[g] <= trace.best_f[g - 1]);
        }
        assert_eq!(chosen, super::super::dpna::best_index(&evaluated));
    }

    #[test]
    fn selection_alone_copies_parents_and_crossover_blends_them() {
        let points = |evaluated: &[Candidate], generation: &[u32]| -> Vec<Vec2> {
            generation
                .iter()
                .map(|&i| evaluated[i as usize].point)
                .collect()
        };
        // No crossover, no mutation: every child is a copy of a tournament winner.
        let (evaluated, _, trace, _) = run(0.0, 0.0);
        for g in 1..trace.generations.len() {
            let parents = points(&evaluated, &trace.generations[g - 1]);
            for child in points(&evaluated, &trace.generations[g]) {
                assert!(
                    parents.contains(&child),
                    "generation {g}: {child} is no parent"
                );
            }
        }
        // Crossover always, no mutation: children lie between two parents, and not all are
        // copies.
        let (evaluated, _, trace, _) = run(1.0, 0.0);
        let mut blended = 0;
        for g in 1..trace.generations.len() {
            let parents = points(&evaluated, &trace.generations[g - 1]);
            for child in points(&evaluated, &trace.generations[g]) {
                assert!(between(child, &parents), "generation {g}: {child}");
                blended += !parents.contains(&child) as usize;
            }
        }
        assert!(blended > 20, "{blended} children blended");
        // Mutation always: children leave the segments between their parents.
        let (evaluated, _, trace, _) = run(0.0, 1.0);
        let mut moved = 0;
        for g in 1..trace.generations.len() {
            let parents = points(&evaluated, &trace.generations[g - 1]);
            for child in points(&evaluated, &trace.generations[g])[1..].iter() {
                moved += !between(*child, &parents) as usize;
                assert!(child.length() <= 2.0 + 1e-4, "mutants stay in the r_d disk");
            }
        }
        assert!(moved > 60, "{moved} of 84 children mutated");
    }

    #[test]
    fn tournament_selection_favours_the_better_individual() {
        // Selection alone (no crossover or mutation) over 6 generations of 40: the population
        // fills with copies of good individuals, so its mean F falls well below the initial one.
        let (evaluated, _, trace, _) = run_with(0.0, 0.0, 40, 6);
        let mean_f = |g: &[u32]| {
            let f: Vec<f32> = g.iter().map(|&i| evaluated[i as usize].terms.f).collect();
            assert!(f.iter().all(|f| f.is_finite()));
            f.iter().sum::<f32>() / f.len() as f32
        };
        let (first, last) = (mean_f(&trace.generations[0]), mean_f(&trace.generations[6]));
        let best = trace.best_f[6];
        assert!(
            last - best < 0.25 * (first - best),
            "mean F {first} -> {last}, best {best}"
        );
    }
}
