//! DPNA's choice of the local objective (paper section III.C): N points in the r_d disk
//! (eq. 7-8), each evaluated by F; the smallest finite F wins.

use super::eval::{Evaluator, MoverVerdict, Terms};
use super::heap::SmallestFirst;
use super::moving::Prediction;
use super::{Candidate, GapFound};
use crate::rng::Rng;
use crate::world::{PlannerParams, Sampler};
use glam::Vec2;
use std::collections::BinaryHeap;

/// The golden angle, radians: successive sunflower points turn by it.
const GOLDEN_ANGLE: f32 = 2.399_963_2;

/// N candidate offsets from u_R in the disk of radius `r_d` (eq. 8), in polar form
/// `(rho, phi, unit direction of phi)` (world angle), generated lazily.
///
/// Sunflower: point j at radius r_d sqrt((j + 0.5)/N), angle j*golden + rotation, where the
/// rotation depends on the seed and m (so successive displacements sample different angles).
/// Uniform: seeded uniform points in the disk.
pub fn sample_disk(
    n: usize,
    r_d: f32,
    params: &PlannerParams,
    m: usize,
) -> impl Iterator<Item = (f32, f32, Vec2)> {
    let mut rng = Rng::new(params.seed, m as u64 + 1);
    let sunflower = params.sampler == Sampler::Sunflower;
    let rotation = rng.next_f32() as f64 * std::f64::consts::TAU;
    let (step_sin, step_cos) = (GOLDEN_ANGLE as f64).sin_cos();
    let (mut y, mut x) = rotation.sin_cos();
    let mut angle = rotation;
    (0..n).map(move |j| {
        if sunflower {
            let r = r_d * ((j as f32 + 0.5) / n as f32).sqrt();
            let sample = (r, angle as f32, Vec2::new(x as f32, y as f32));
            // Step by the golden angle: the direction by an exact rotation in f64, the angle
            // wrapped by subtraction (no trigonometry or fmod per point).
            (x, y) = (x * step_cos - y * step_sin, x * step_sin + y * step_cos);
            angle += GOLDEN_ANGLE as f64;
            if angle >= std::f64::consts::TAU {
                angle -= std::f64::consts::TAU;
            }
            sample
        } else {
            let r = r_d * rng.next_f32().sqrt();
            let a = rng.next_f32() * std::f32::consts::TAU;
            (r, a, Vec2::new(a.cos(), a.sin()))
        }
    })
}

/// Which candidates' motions [`choose`] checks against the predicted moving obstacles
/// ([`Evaluator::check_movers`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Checking {
    /// Every statically safe candidate, ranked by its predicted gap (what an evasion ranks
    /// by): exact where it can still win, B decided for all.
    Every,
    /// In order of F without the movers, up to the first whose motion keeps clear: that one is
    /// argmin F, and a mover could make no later one win (they are left
    /// [`super::eval::MoverVerdict::Unchecked`]). The goal, when it is a candidate, always
    /// (the goal-in-reach rule asks whether it is safe).
    InOrderOfF,
}

/// [`Checking::Every`]: the statically safe candidates' motions ranked by their predicted
/// gaps ([`super::find_gaps`]: exact where one can still win), and B decided from what that
/// found: a gap below the margin rules the motion out; where the ranking only knows that the
/// motion comes to a gap at or above the margin, below the largest, the margin is checked
/// ([`Evaluator::check_movers`]), the ranking's gap kept (it cannot win). The evasion then
/// ranks by these gaps as they are.
fn rank_by_gap(e: &Evaluator, candidates: &mut [Candidate]) {
    let Some(check) = e.movers() else {
        return;
    };
    let static_clear = |t: &Terms| !t.outside_dp && !t.unsafe_path;
    let found = super::find_gaps(check, candidates, &static_clear, e.goal());
    for (c, how) in candidates.iter_mut().zip(found) {
        let ranked = Prediction {
            clearance: c.terms.mover_clearance,
            time_to_contact: c.terms.time_to_contact,
        };
        if c.terms.mover != MoverVerdict::Unchecked && how != GapFound::Exact {
            continue;
        }
        match how {
            GapFound::Exact => e.take_prediction(ranked, &mut c.terms),
            GapFound::Below if ranked.clearance < e.mover_margin() => {
                e.take_prediction(ranked, &mut c.terms)
            }
            GapFound::Below => {
                e.check_movers(c.point, &mut c.terms);
                if c.terms.mover == MoverVerdict::Clear {
                    c.terms.mover_clearance = ranked.clearance;
                    c.terms.time_to_contact = ranked.time_to_contact;
                }
            }
            GapFound::NotRanked => e.check_movers(c.point, &mut c.terms),
        }
    }
}

/// Evaluates the N samples (plus the goal when it lies within r_d) and returns them with the
/// index of the smallest finite F (ties: lowest index), their motions checked against the
/// movers as `checking` says.
pub fn choose(
    e: &Evaluator,
    n: usize,
    params: &PlannerParams,
    m: usize,
    checking: Checking,
) -> (Vec<Candidate>, Option<usize>) {
    let origin = e.origin();
    let mut candidates: Vec<Candidate> = Vec::with_capacity(n + 1);
    candidates.extend(
        sample_disk(n, e.search_radius(), params, m).map(|(rho, phi, dir)| {
            let point = origin + dir * rho;
            Candidate {
                point,
                terms: e.evaluate_static(point, rho, phi),
            }
        }),
    );
    if (e.goal() - origin).length() <= e.search_radius() {
        candidates.push(Candidate {
            point: e.goal(),
            terms: e.evaluate(e.goal()),
        });
    }
    if e.movers().is_some() {
        match checking {
            Checking::Every => rank_by_gap(e, &mut candidates),
            Checking::InOrderOfF => {
                // The goal is checked already: nothing above its F can win.
                let best_checked = best_by(&candidates, |c| match c.terms.mover {
                    MoverVerdict::Unchecked => f32::INFINITY,
                    _ => c.terms.f,
                })
                .map_or(f32::INFINITY, |i| candidates[i].terms.f);
                // Popped in order of F, ties by the lowest index (as best_index breaks
                // them), without sorting the many that are never reached.
                let mut order: BinaryHeap<SmallestFirst> = (0..candidates.len())
                    .filter(|&i| candidates[i].terms.mover == MoverVerdict::Unchecked)
                    .map(|i| SmallestFirst(candidates[i].terms.f, i))
                    .collect();
                while let Some(SmallestFirst(f, i)) = order.pop() {
                    if f > best_checked {
                        break;
                    }
                    let Candidate { point, terms } = &mut candidates[i];
                    e.check_movers(*point, terms);
                    if terms.f.is_finite() {
                        break;
                    }
                }
            }
        }
    }
    let chosen = best_index(&candidates);
    (candidates, chosen)
}

/// Index of the smallest finite F (ties: lowest index).
pub fn best_index(candidates: &[Candidate]) -> Option<usize> {
    best_by(candidates, |c| c.terms.f)
}

/// Index of the smallest finite `f(candidate)` (ties: lowest index).
pub fn best_by(candidates: &[Candidate], f: impl Fn(&Candidate) -> f32) -> Option<usize> {
    let mut best: Option<(usize, f32)> = None;
    for (i, c) in candidates.iter().enumerate() {
        let v = f(c);
        if v.is_finite() && best.is_none_or(|(_, bv)| v < bv) {
            best = Some((i, v));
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
            let s: Vec<_> = sample_disk(500, 2.0, &params, 3).collect();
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
            let again: Vec<_> = sample_disk(500, 2.0, &params, 3).collect();
            assert_eq!(s, again, "seeded");
        }
    }
}

#[cfg(test)]
mod choice_tests {
    use super::*;
    use crate::planner::Terms;

    fn with_f(fs: &[f32]) -> Vec<Candidate> {
        fs.iter()
            .map(|&f| Candidate {
                point: Vec2::ZERO,
                terms: Terms {
                    d_of: 0.0,
                    d_o: 0.0,
                    repulsion: 0.0,
                    revisit: 0.0,
                    b: 0.0,
                    f,
                    outside_dp: false,
                    unsafe_path: false,
                    revisited: false,
                    visits: 0,
                    mover: MoverVerdict::Clear,
                    mover_clearance: f32::INFINITY,
                    time_to_contact: f32::INFINITY,
                    d_route: f32::INFINITY,
                },
            })
            .collect()
    }

    #[test]
    fn best_index_takes_the_smallest_finite_f_and_the_first_of_equals() {
        let inf = f32::INFINITY;
        assert_eq!(best_index(&with_f(&[inf, 3.0, 2.0, 2.0, 5.0])), Some(2));
        assert_eq!(best_index(&with_f(&[4.0, inf, 1.5])), Some(2));
        assert_eq!(best_index(&with_f(&[0.5, 0.5])), Some(0));
        assert_eq!(best_index(&with_f(&[inf, inf])), None);
        assert_eq!(best_index(&[]), None);
    }
}
