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
                    evaluated[a as usize].point
                } else {
                    evaluated[b as usize].point
                }
            };
            let pa = pick(&mut rng);
            let pb = pick(&mut rng);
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
            next.push(eval(clamp(child), &mut evaluated));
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
