//! A cache-friendly order of the particles: sorted by cell, cells in row-major order.

use crate::error::{positive, Result};
use crate::scalar::Real;

/// The particles in cell order: `order[new] = old`, where cells are cubes of edge
/// `cell` (m) from the lower corner of the bounding box, ordered with axis 0 fastest
/// (row-major, like a lattice built by `x`, then `y`, then `z`); particles in the same
/// cell keep their relative order, so the result is deterministic.
///
/// Neighbours in space then become neighbours in memory: the rate loops gather the
/// fields of a particle's neighbours from a few nearby stretches of each array instead
/// of from all over it, and the pairs of a particle reach at most about two planes (3D)
/// or rows (2D) of cells away, which also keeps the blocks of the `parallel` rate loops
/// (`PairList::block_rows`) small. A space-filling curve
/// (Morton order) would bring some neighbours closer still, but its jumps make `j - i`
/// as large as `N / 2`, which defeats those blocks.
///
/// A cell of about the particle spacing (`h / 2` for `h = 1.3 dx`) works best: on a
/// shuffled 2D lattice of 1e5 particles, one gradient update and both rates took 11.7 ns
/// per pair, 7.4 ns after ordering with cells of the search radius `2h`, 5.5 ns with
/// cells of `h / 2`, and 5.3 ns in lattice order (3D, 1e5: 24-26 ns shuffled, 9.9-10.4
/// ordered); `scaling --rates` measures it.
///
/// Non-finite coordinates sort into the first cell along their axis. Errors if `cell`
/// is not finite and positive.
///
/// Apply it with [`permuted`] to every per-particle array (positions, velocities,
/// densities, masses, roles, and any index map such as the original indices).
///
/// ```
/// use sph_acoustics::neighbor::{permuted, spatial_order};
///
/// let x = [[2.5_f64, 0.5], [0.5, 0.5], [0.5, 1.5], [1.5, 0.5]];
/// let order = spatial_order(&x, 1.0).unwrap();
/// assert_eq!(order, [1, 3, 0, 2]); // row y = 0 from left to right, then row y = 1
/// assert_eq!(permuted(&x, &order)[0], [0.5, 0.5]);
/// ```
pub fn spatial_order<T: Real, const D: usize>(positions: &[[T; D]], cell: T) -> Result<Vec<usize>> {
    positive("cell", cell.as_f64())?;
    let mut lo = [T::infinity(); D];
    let mut hi = [T::neg_infinity(); D];
    for x in positions {
        for k in 0..D {
            if x[k].is_finite() {
                lo[k] = lo[k].min(x[k]);
                hi[k] = hi[k].max(x[k]);
            }
        }
    }
    // At most 2^21 cells per axis, so that the key fits 63 bits in 3D.
    const MAX_CELLS: f64 = (1u64 << 21) as f64;
    let mut cells = [1u64; D];
    for k in 0..D {
        if hi[k] >= lo[k] {
            let count = ((hi[k] - lo[k]) / cell).as_f64().floor() + 1.0;
            cells[k] = count.clamp(1.0, MAX_CELLS) as u64;
        }
    }
    let key = |x: &[T; D]| {
        let mut key = 0u64;
        for k in (0..D).rev() {
            let c = ((x[k] - lo[k]) / cell).as_f64().floor();
            // NaN and negative values cast to 0; the clamp keeps the last cell last.
            let c = (c as u64).min(cells[k] - 1);
            key = key * cells[k] + c;
        }
        key
    };
    let keys: Vec<u64> = positions.iter().map(key).collect();
    let mut order: Vec<usize> = (0..positions.len()).collect();
    // Stable: particles of one cell keep their order.
    order.sort_by_key(|&i| keys[i]);
    Ok(order)
}

/// `values` in the order `order` (`order[new] = old`, as from [`spatial_order`]).
///
/// # Panics
/// If an entry of `order` is not an index of `values`.
pub fn permuted<V: Clone>(values: &[V], order: &[usize]) -> Vec<V> {
    order.iter().map(|&i| values[i].clone()).collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::neighbor::{CellList, NeighborList, NeighborSearch, PairList};
    use crate::particles::Role;

    /// A deterministic shuffle.
    fn shuffled<V: Clone>(values: &[V], seed: u64) -> Vec<V> {
        let mut v = values.to_vec();
        let mut state = seed;
        for i in (1..v.len()).rev() {
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            v.swap(i, (state >> 33) as usize % (i + 1));
        }
        v
    }

    #[test]
    fn a_shuffled_lattice_comes_back_in_lattice_order() {
        let side = 17;
        let lattice: Vec<[f64; 3]> = (0..side * side * side)
            .map(|m| {
                [
                    (m % side) as f64 + 0.5,
                    ((m / side) % side) as f64 + 0.5,
                    (m / (side * side)) as f64 + 0.5,
                ]
            })
            .collect();
        let x = shuffled(&lattice, 9);
        assert_ne!(x, lattice);
        let order = spatial_order(&x, 1.0).unwrap();
        let mut seen = vec![false; x.len()];
        for &i in &order {
            assert!(!seen[i], "a permutation");
            seen[i] = true;
        }
        assert_eq!(permuted(&x, &order), lattice);
    }

    #[test]
    fn ordering_bounds_the_reach_of_pairs() {
        // Random points in a 2D square: after ordering, no pair reaches farther in
        // memory than about two rows of cells.
        let n = 4000;
        let mut state = 5u64;
        let mut next = || {
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (state >> 11) as f64 / (1u64 << 53) as f64
        };
        let x: Vec<[f64; 2]> = (0..n).map(|_| [next(), next()]).collect();
        let radius = 0.03;
        let reach = |x: &[[f64; 2]]| {
            let mut full = NeighborList::new();
            CellList::new().find(x, radius, &mut full);
            let mut pairs = PairList::<f64, 2>::new();
            pairs.build(&full, &vec![Role::Fluid; x.len()]);
            pairs
                .firsts()
                .iter()
                .zip(pairs.indices())
                .map(|(&i, &j)| (j - i) as usize)
                .max()
                .unwrap()
        };
        let before = reach(&x);
        let order = spatial_order(&x, radius).unwrap();
        let after = reach(&permuted(&x, &order));
        // Rows of 34 cells, ~3.6 particles per cell: two rows and a cell are ~250.
        let per_row = n as f64 * radius;
        assert!(before > n / 2, "random order reaches across: {before}");
        assert!(
            (after as f64) < 2.5 * per_row,
            "{after} >= {}",
            2.5 * per_row
        );
    }

    #[test]
    fn ties_keep_their_order_and_odd_input_is_handled() {
        let x = [[0.3_f64], [0.1], [f64::NAN], [0.2], [5.0]];
        assert_eq!(spatial_order(&x, 1.0).unwrap(), [0, 1, 2, 3, 4]);
        assert_eq!(spatial_order(&x, 0.15).unwrap(), [1, 2, 3, 0, 4]);
        assert!(spatial_order(&x, 0.0).is_err());
        assert!(spatial_order(&x, f64::NAN).is_err());
        assert!(spatial_order::<f64, 2>(&[], 1.0).unwrap().is_empty());
    }
}
