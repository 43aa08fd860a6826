//! DPNA's choice of the local objective (paper section III.C): N points in the r_d disk
//! (eq. 7-8), each evaluated by F; the smallest finite F wins.

use super::Candidate;
use super::eval::Evaluator;
use crate::rng::Rng;
use crate::world::{PlannerParams, Sampler};
use glam::Vec2;

/// The golden angle, radians: successive sunflower points turn by it.
const GOLDEN_ANGLE: f32 = 2.399_963_2;

/// N candidate offsets from u_R in the disk of radius `r_d` (eq. 8), in polar form
/// `(rho, phi, unit direction of phi)` (world angle).
///
/// Sunflower: point j at radius r_d sqrt((j + 0.5)/N), angle j*golden + rotation, where the
/// rotation depends on the seed and m (so successive displacements sample different angles).
/// Uniform: seeded uniform points in the disk.
pub fn sample_disk(n: usize, r_d: f32, params: &PlannerParams, m: usize) -> Vec<(f32, f32, Vec2)> {
    let mut rng = Rng::new(params.seed, m as u64 + 1);
    match params.sampler {
        Sampler::Sunflower => {
            let rotation = rng.next_f32() as f64 * std::f64::consts::TAU;
            let dirs = crate::sensing::unit_circle(rotation, GOLDEN_ANGLE as f64, n);
            let mut angle = rotation;
            dirs.into_iter()
                .enumerate()
                .map(|(j, dir)| {
                    let r = r_d * ((j as f32 + 0.5) / n as f32).sqrt();
                    let a = angle as f32;
                    // Step by the golden angle, wrapped by subtraction (f64: exact enough for
                    // any N, and no fmod).
                    angle += GOLDEN_ANGLE as f64;
                    if angle >= std::f64::consts::TAU {
                        angle -= std::f64::consts::TAU;
                    }
                    (r, a, dir)
                })
                .collect()
        }
        Sampler::Uniform => (0..n)
            .map(|_| {
                let r = r_d * rng.next_f32().sqrt();
                let a = rng.next_f32() * std::f32::consts::TAU;
                (r, a, Vec2::new(a.cos(), a.sin()))
            })
            .collect(),
    }
}

/// Evaluates the N samples (plus the goal when it lies within r_d) and returns them with the
/// index of the smallest finite F (ties: lowest index).
pub fn choose(
    e: &Evaluator,
    n: usize,
    params: &PlannerParams,
    m: usize,
) -> (Vec<Candidate>, Option<usize>) {
    let origin = e.origin();
    let mut candidates: Vec<Candidate> = sample_disk(n, e.search_radius(), params, m)
        .into_iter()
        .map(|(rho, phi, dir)| {
            let point = origin + dir * rho;
            Candidate {
                point,
                terms: e.evaluate_polar(point, rho, phi),
            }
        })
        .collect();
    if (e.goal() - origin).length() <= e.search_radius() {
        candidates.push(Candidate {
            point: e.goal(),
            terms: e.evaluate(e.goal()),
        });
    }
    let chosen = best_index(&candidates);
    (candidates, chosen)
}

/// Index of the smallest finite F (ties: lowest index).
pub fn best_index(candidates: &[Candidate]) -> Option<usize> {
    let mut best: Option<(usize, f32)> = None;
    for (i, c) in candidates.iter().enumerate() {
        let f = c.terms.f;
        if f.is_finite() && best.is_none_or(|(_, bf)| f < bf) {
            best = Some((i, f));
        }
    }
    best.map(|(i, _)| i)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn samples_fill_the_disk() {
        let p = PlannerParams::default();
        for sampler in [Sampler::Sunflower, Sampler::Uniform] {
            let params = PlannerParams { sampler, ..p };
            let s = sample_disk(500, 2.0, &params, 3);
            assert_eq!(s.len(), 500);
            assert!(s.iter().all(|(r, _, _)| *r <= 2.0 + 1e-5));
            assert!(
                s.iter()
                    .all(|(_, a, d)| (d.x - a.cos()).abs() < 1e-4 && (d.y - a.sin()).abs() < 1e-4)
            );
            let far = s.iter().filter(|(r, _, _)| *r > 1.5).count();
            assert!(
                far > 100 && far < 250,
                "about 44% of the area is beyond 1.5: {far}"
            );
            assert_eq!(s, sample_disk(500, 2.0, &params, 3), "seeded");
        }
    }
}
