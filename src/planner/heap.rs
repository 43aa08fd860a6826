//! A priority queue's item for the planner's searches that take the smallest value first:
//! Dijkstra's frontier over the map ([`super::memory`]) and DPNA's candidates in order of F
//! ([`super::dpna::choose`]).

use std::cmp::Ordering;

/// A value and an index, ordered so that a [`std::collections::BinaryHeap`] pops the
/// smallest value first (total order, [`f32::total_cmp`]), ties by the lowest index.
pub struct SmallestFirst(pub f32, pub usize);

impl PartialEq for SmallestFirst {
    fn eq(&self, other: &Self) -> bool {
        self.cmp(other) == Ordering::Equal
    }
}

impl Eq for SmallestFirst {}

impl PartialOrd for SmallestFirst {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}

impl Ord for SmallestFirst {
    fn cmp(&self, other: &Self) -> Ordering {
        other.0.total_cmp(&self.0).then(other.1.cmp(&self.1))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::collections::BinaryHeap;

    #[test]
    fn the_smallest_value_comes_first_then_the_lowest_index() {
        let mut heap: BinaryHeap<SmallestFirst> = [(2.0, 0), (-1.0, 3), (2.0, 1), (-1.0, 2)]
            .into_iter()
            .map(|(v, i)| SmallestFirst(v, i))
            .collect();
        let order: Vec<usize> = std::iter::from_fn(|| heap.pop().map(|s| s.1)).collect();
        assert_eq!(order, [2, 3, 0, 1]);
    }
}
