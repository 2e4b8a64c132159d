//! The all-pair (brute force) search.

use super::{Domain, NeighborList, NeighborSearch, Open};
use crate::scalar::{norm_squared, Real};

/// Tests every ordered pair of particles: `N (N - 1)` distance evaluations per search, so
/// `O(N^2)` time and `O(N)` memory beyond the list.
///
/// It is the paper's search and the reference every other search is tested against.
/// Combined with a Verlet skin (the driver's default) it runs rarely, so even the
/// paper's configuration pays for it only when particles have moved.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct AllPairs;

impl<T: Real, const D: usize> NeighborSearch<T, D> for AllPairs {
    fn find(&mut self, positions: &[[T; D]], radius: T, list: &mut NeighborList) {
        find_all_pairs(&Open, positions, radius, list);
    }

    fn find_in<B: Domain<T, D>>(
        &mut self,
        domain: &B,
        positions: &[[T; D]],
        radius: T,
        list: &mut NeighborList,
    ) {
        find_all_pairs(domain, positions, radius, list);
    }
}

/// Every ordered pair closer than `radius`, separations from `domain`.
pub(super) fn find_all_pairs<T: Real, const D: usize, B: Domain<T, D>>(
    domain: &B,
    positions: &[[T; D]],
    radius: T,
    list: &mut NeighborList,
) {
    let radius_squared = radius * radius;
    list.clear();
    for (i, xi) in positions.iter().enumerate() {
        for (j, xj) in positions.iter().enumerate() {
            if i != j && norm_squared(&domain.xij(xi, xj)) < radius_squared {
                list.push_neighbor(j as u32);
            }
        }
        list.end_row();
    }
}
