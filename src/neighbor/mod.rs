//! Neighbour search: which particles lie within the kernel support of each other.
//!
//! A [`NeighborSearch`] fills a compact [`NeighborList`] (compressed rows: offsets and
//! indices) from positions and a search radius. The driver decides when the list is
//! refreshed: with a skin (Verlet list) it stays valid until a particle has moved half
//! the skin, and a scene whose particles do not move searches once.
//!
//! [`AllPairs`] is the paper's search and the oracle every faster search is tested
//! against.

mod all_pairs;
mod neighbor_list;

pub use all_pairs::AllPairs;
pub use neighbor_list::NeighborList;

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
    /// Rebuilds `list` for `positions` (m) and `radius` (m).
    fn find(&mut self, positions: &[[T; D]], radius: T, list: &mut NeighborList);
}
