//! Predict mode: at each displacement the view hides u_lo(m) and the F colours until the user
//! clicks where they think the robot will go; then it shows the choice, the F rank of the
//! guess and the term of F that made the difference, and keeps a score over the run.

use crate::planner::Displacement;
use glam::Vec2;
use std::collections::BTreeMap;

/// One guess at displacement m and how it compares with the planner's choice.
#[derive(Debug, Clone, PartialEq)]
pub struct Guess {
    /// Where the user clicked.
    pub point: Vec2,
    /// The candidate nearest the click.
    pub candidate: usize,
    /// Its rank by F among the candidates (1: the least F).
    pub rank: usize,
    /// How many candidates there were.
    pub of: usize,
    /// The guessed candidate is u_lo(m) or lies within r_d/4 of it: a hit.
    pub hit: bool,
    /// One sentence: what set the choice apart from the guess.
    pub why: String,
}

/// The guesses of a run, by displacement.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Predict {
    guesses: BTreeMap<usize, Guess>,
}

impl Predict {
    /// Records the user's guess `p` for displacement `d` (the first one stands); None when
    /// the displacement has no choice to guess.
    pub fn guess(&mut self, d: &Displacement, p: Vec2) -> Option<&Guess> {
        if let std::collections::btree_map::Entry::Vacant(e) = self.guesses.entry(d.index) {
            e.insert(judge(d, p)?);
        }
        self.guesses.get(&d.index)
    }

    /// The guess at displacement `m`, once made (the choice is shown from then on).
    pub fn at(&self, m: usize) -> Option<&Guess> {
        self.guesses.get(&m)
    }

    /// (hits, guesses, mean F rank), over the guesses so far.
    pub fn score(&self) -> (usize, usize, f64) {
        let n = self.guesses.len();
        let hits = self.guesses.values().filter(|g| g.hit).count();
        let mean = if n == 0 {
            0.0
        } else {
            self.guesses.values().map(|g| g.rank as f64).sum::<f64>() / n as f64
        };
        (hits, n, mean)
    }

    /// One line for the status bar: "predict: 2 of 3 hits, mean F rank 4.3".
    pub fn summary(&self) -> String {
        let (hits, n, mean) = self.score();
        if n == 0 {
            "predict: click where the robot goes next".to_owned()
        } else {
            format!("predict: {hits} of {n} hits, mean F rank {mean:.1}")
        }
    }
}

/// The guess `p` at `d`: the candidate nearest it (the guess), its F rank, whether it is a
/// hit, and why the planner chose otherwise. None when nothing was chosen.
pub fn judge(d: &Displacement, p: Vec2) -> Option<Guess> {
    let chosen = d.chosen_candidate()?;
    let candidate = d
        .candidates
        .iter()
        .enumerate()
        .min_by(|a, b| a.1.point.distance(p).total_cmp(&b.1.point.distance(p)))
        .map(|(i, _)| i)?;
    let f = d.candidates[candidate].terms.f;
    let rank = 1 + d.candidates.iter().filter(|c| c.terms.f < f).count();
    let guessed = d.candidates[candidate].point;
    let hit =
        d.chosen == Some(candidate) || guessed.distance(chosen.point) <= 0.25 * d.search_radius;
    let why = if hit {
        "A hit: your candidate is u_lo, or within r_d/4 of it.".to_owned()
    } else {
        difference(d, candidate)
    };
    Some(Guess {
        point: p,
        candidate,
        rank,
        of: d.candidates.len(),
        hit,
        why,
    })
}

/// The term of F in which candidate `i` loses most against the chosen one.
fn difference(d: &Displacement, i: usize) -> String {
    let (Some(chosen), Some(guess)) = (d.chosen_candidate(), d.candidates.get(i)) else {
        return String::new();
    };
    let (c, g) = (&chosen.terms, &guess.terms);
    if !g.b.is_finite() {
        let what = if g.moving_conflict() {
            "it meets a moving obstacle where one is predicted then"
        } else if g.outside_dp {
            "it lies outside the delimiting polygon"
        } else {
            "the body would come too close to a sensed surface on the way"
        };
        return format!("B = ∞ at your point: {what}.");
    }
    if chosen.point == d.goal {
        return "The goal was within r_d and safe: it is taken whatever F elsewhere.".to_owned();
    }
    let terms = [
        (
            "The attraction d^of (distance to the goal)",
            g.attraction() - c.attraction(),
        ),
        (
            "The repulsion α/d^O (nearness to sensed obstacles)",
            g.repulsion - c.repulsion,
        ),
        ("The revisit penalty α·C", g.revisit - c.revisit),
    ];
    if (g.f - c.f).abs() <= 1e-4 * c.f.abs().max(1.0) {
        return format!(
            "Your point's F ties with u_lo's ({:.3}): the first of equals was taken.",
            c.f
        );
    }
    let (name, by) = terms
        .iter()
        .copied()
        .max_by(|a, b| a.1.total_cmp(&b.1))
        .unwrap_or(("F", g.f - c.f));
    if by <= 0.0 {
        return format!(
            "Your point's F is {:.2} against u_lo's {:.2}: another rule chose (the evasion or \
             the escape rule).",
            g.f, c.f
        );
    }
    format!(
        "{name} made the difference: +{by:.2} at your point (F {:.2} against {:.2}).",
        g.f, c.f
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    fn run() -> crate::sim::Run {
        let path = concat!(env!("CARGO_MANIFEST_DIR"), "/worlds/u_trap.toml");
        crate::sim::simulate(
            &crate::world::load_world(path).unwrap(),
            crate::planner::PlannerKind::Dpna,
        )
    }

    #[test]
    fn a_guess_on_u_lo_is_a_hit_of_rank_one_and_one_far_from_it_says_why() {
        let run = run();
        let d = &run.displacements[0];
        let mut p = Predict::default();
        let g = p.guess(d, d.local_objective().unwrap()).unwrap().clone();
        assert!(g.hit, "{g:?}");
        assert_eq!(g.candidate, d.chosen.unwrap());
        // The first guess stands.
        let again = p.guess(d, d.position).unwrap();
        assert_eq!(again.candidate, g.candidate);
        // At the next displacement, the safe candidate farthest from u_lo.
        let d = &run.displacements[1];
        let target = d.local_objective().unwrap();
        let far = d
            .candidates
            .iter()
            .filter(|c| c.terms.f.is_finite())
            .max_by(|a, b| {
                a.point
                    .distance(target)
                    .total_cmp(&b.point.distance(target))
            })
            .unwrap()
            .point;
        let g = p.guess(d, far).unwrap().clone();
        assert!(!g.hit && g.rank > 1 && g.of == d.candidates.len(), "{g:?}");
        assert!(g.why.contains("made the difference"), "{}", g.why);
        assert_eq!(p.score(), (1, 2, (1.0 + g.rank as f64) / 2.0));
        assert!(p.summary().contains("1 of 2 hits"));
        // A point outside the DP: B says why.
        let (d, blocked) = run
            .displacements
            .iter()
            .find_map(|d| {
                let i = d.candidates.iter().position(|c| c.terms.outside_dp)?;
                d.chosen.map(|_| (d, i))
            })
            .expect("a displacement with a candidate outside the DP");
        let g = judge(d, d.candidates[blocked].point).unwrap();
        assert!(g.why.starts_with("B = ∞"), "{}", g.why);
    }
}
