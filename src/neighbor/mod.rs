//! Neighbour search: which particles lie within the kernel support of each other.
//!
//! A [`NeighborSearch`] fills a compact [`NeighborList`] (compressed rows: offsets and
//! indices) from positions and a search radius. The driver decides when the list is
//! refreshed: with a skin (Verlet list) it stays valid until a particle has moved half
//! the skin, and a scene whose particles do not move searches once.
//!
//! [`AllPairs`] is the paper's search and the oracle every faster search is tested
//! against; [`CellList`] is the scalable one (cell-linked list, `O(N)` per build).
//! Separations come from a [`Domain`]: [`Open`] space by default, or a [`PeriodicBox`].
//! The rate loops read a [`PairList`]: every pair once, with its kernel gradient
//! (stored, or evaluated in the loops for lists too large to stream). [`spatial_order`]
//! gives a cache-friendly order of the particles.

mod all_pairs;
mod cell_list;
mod domain;
mod neighbor_list;
mod pair_list;
mod spatial_order;

pub use all_pairs::AllPairs;
pub use cell_list::CellList;
pub use domain::{Domain, Open, PeriodicBox};
pub use neighbor_list::NeighborList;
pub(crate) use pair_list::{gradient, gradient_from_factor};
pub use pair_list::{GradientStorage, PairList, AUTO_STORED_MAX_BYTES};
pub use spatial_order::{permuted, spatial_order};
#[cfg(feature = "parallel")]
pub use {
    cell_list::PARALLEL_MIN_PARTICLES,
    pair_list::{PARALLEL_MIN_BLOCK_ROWS, PARALLEL_MIN_PAIRS},
};

use crate::scalar::Real;

/// Finds, for every particle, the other particles closer than a radius.
///
/// Implementations fill `list` so that row `i` holds every `j != i` with
/// `|x_i - x_j| < radius`, in ascending order of `j`, and nothing else. They may keep
/// internal buffers between calls (hence `&mut self`), but must not depend on previous
/// calls for their answer.
///
/// # Example
///
/// ```
/// use sph_acoustics::{AllPairs, NeighborList, NeighborSearch};
///
/// let x = [[0.0_f64], [0.1], [0.25], [1.0]];
/// let mut list = NeighborList::new();
/// AllPairs.find(&x, 0.2, &mut list);
/// assert_eq!(list.neighbors(0), &[1]);
/// assert_eq!(list.neighbors(1), &[0, 2]);
/// assert_eq!(list.neighbors(3), &[] as &[u32]);
/// assert_eq!(list.pair_count(), 2);
/// ```
pub trait NeighborSearch<T: Real, const D: usize> {
    /// Rebuilds `list` for `positions` (m) and `radius` (m), in open space.
    fn find(&mut self, positions: &[[T; D]], radius: T, list: &mut NeighborList);

    /// Rebuilds `list` with separations measured in `domain` (minimum image in a
    /// periodic box). The caller keeps `radius` below half of every periodic length
    /// ([`PeriodicBox::check_radius`]).
    ///
    /// The default calls [`find`](Self::find) in open space and tests every pair
    /// (`O(N^2)`, like [`AllPairs`]) in a periodic box; scalable searches override it.
    fn find_in<B: Domain<T, D>>(
        &mut self,
        domain: &B,
        positions: &[[T; D]],
        radius: T,
        list: &mut NeighborList,
    ) {
        if domain.periodic_box().is_none() {
            self.find(positions, radius, list);
        } else {
            all_pairs::find_all_pairs(domain, positions, radius, list);
        }
    }
}
