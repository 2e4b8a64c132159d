//! The cell-linked list: a scalable search for D = 1, 2, 3.

use super::{Domain, NeighborList, NeighborSearch, Open, PeriodicBox};
use crate::scalar::{norm_squared, Real};

/// Cell-linked-list search: particles are binned (counting sort) into cells at least
/// one search radius wide, and each particle is tested against the particles of its own
/// and the adjacent cells, `3^D` cells in all. A build costs `O(N + cells)` time and
/// memory for a bounded number of particles per cell; rows come out sorted, identical
/// to [`AllPairs`](super::AllPairs)'s.
///
/// The grid spans the particles' bounding box (the box itself along the periodic axes of
/// a [`PeriodicBox`]); when that would take more than about four cells per particle
/// (very sparse sets), the cells are widened, which stays correct and bounds memory.
///
/// ```
/// use sph_acoustics::{AllPairs, CellList, NeighborList, NeighborSearch};
///
/// let x: Vec<[f64; 2]> = (0..100).map(|i| [(i % 10) as f64 * 0.1, (i / 10) as f64 * 0.1]).collect();
/// let (mut a, mut b) = (NeighborList::new(), NeighborList::new());
/// AllPairs.find(&x, 0.25, &mut a);
/// CellList::new().find(&x, 0.25, &mut b);
/// assert_eq!(a, b);
/// ```
#[derive(Debug, Clone, Default)]
pub struct CellList {
    cell_of: Vec<u32>,
    cell_start: Vec<u32>,
    sorted: Vec<u32>,
}

impl CellList {
    /// A search with empty buffers (they grow at the first build and are kept).
    pub fn new() -> Self {
        Self::default()
    }
}

/// The grid of one build.
struct Grid<T, const D: usize> {
    lo: [T; D],
    inv_cell: [T; D],
    n: [usize; D],
    periodic: [bool; D],
    bbox: Option<PeriodicBox<T, D>>,
}

impl<T: Real, const D: usize> Grid<T, D> {
    fn new(positions: &[[T; D]], radius: T, bbox: Option<&PeriodicBox<T, D>>) -> Self {
        let mut lo = [T::infinity(); D];
        let mut hi = [T::neg_infinity(); D];
        for x in positions {
            for k in 0..D {
                lo[k] = lo[k].min(x[k]);
                hi[k] = hi[k].max(x[k]);
            }
        }
        let periodic = bbox.map_or([false; D], |b| b.periodic());
        let mut extent = [T::zero(); D];
        for k in 0..D {
            if periodic[k] {
                let b = bbox.expect("periodic axes come from a box");
                lo[k] = b.lo()[k];
                extent[k] = b.length()[k];
            } else {
                extent[k] = hi[k] - lo[k];
            }
        }
        // Cells at least `radius` wide (and never narrower than a tiny fraction of the
        // extent, so that a zero radius still makes a finite grid).
        let max_cells = 4 * positions.len() + 64;
        // Cells slightly wider than the radius, so that rounding in the cell
        // coordinates (a few ulps of `extent / width` cells) never puts two particles
        // closer than `radius` two cells apart.
        let mut cells_across = T::one();
        for e in extent {
            cells_across = cells_across.max(e / radius);
        }
        let mut width =
            radius * (T::one() + T::of(8.0) * T::epsilon() * (cells_across + T::of(2.0)));
        for e in extent {
            width = width.max(e * T::of(1e-9));
        }
        if width.is_nan() || width <= T::zero() {
            width = T::one();
        }
        loop {
            let mut n = [1usize; D];
            let mut total = 1usize;
            for k in 0..D {
                let cells = (extent[k] / width).floor().as_f64();
                n[k] = if periodic[k] {
                    (cells as usize).max(1)
                } else {
                    (cells as usize).saturating_add(1)
                };
                total = total.saturating_mul(n[k]);
            }
            if total <= max_cells {
                let mut inv_cell = [T::zero(); D];
                for k in 0..D {
                    inv_cell[k] = if periodic[k] {
                        T::of(n[k] as f64) / extent[k]
                    } else {
                        T::one() / width
                    };
                }
                return Self {
                    lo,
                    inv_cell,
                    n,
                    periodic,
                    bbox: bbox.copied(),
                };
            }
            width = width * T::of(2.0);
        }
    }

    #[inline]
    fn coords(&self, x: &[T; D]) -> [usize; D] {
        let x = match &self.bbox {
            Some(b) => b.wrap(x),
            None => *x,
        };
        let mut c = [0usize; D];
        for k in 0..D {
            let s = ((x[k] - self.lo[k]) * self.inv_cell[k]).floor().as_f64();
            c[k] = if s > 0.0 {
                (s as usize).min(self.n[k] - 1)
            } else {
                0
            };
        }
        c
    }

    #[inline]
    fn linear(&self, c: &[usize; D]) -> usize {
        let mut index = 0;
        for k in (0..D).rev() {
            index = index * self.n[k] + c[k];
        }
        index
    }

    fn cells(&self) -> usize {
        self.n.iter().product()
    }

    /// The distinct cell coordinates adjacent to `c` along axis `k` (itself included).
    #[inline]
    fn adjacent(&self, c: usize, k: usize) -> ([usize; 3], usize) {
        let n = self.n[k];
        let mut out = [0usize; 3];
        let mut count = 0;
        let candidates: [isize; 3] = [c as isize - 1, c as isize, c as isize + 1];
        for cand in candidates {
            let v = if self.periodic[k] {
                cand.rem_euclid(n as isize) as usize
            } else if cand < 0 || cand >= n as isize {
                continue;
            } else {
                cand as usize
            };
            if !out[..count].contains(&v) {
                out[count] = v;
                count += 1;
            }
        }
        (out, count)
    }
}

impl<T: Real, const D: usize> NeighborSearch<T, D> for CellList {
    fn find(&mut self, positions: &[[T; D]], radius: T, list: &mut NeighborList) {
        self.find_in(&Open, positions, radius, list);
    }

    fn find_in<B: Domain<T, D>>(
        &mut self,
        domain: &B,
        positions: &[[T; D]],
        radius: T,
        list: &mut NeighborList,
    ) {
        list.clear();
        let n = positions.len();
        if n == 0 {
            return;
        }
        let grid = Grid::new(positions, radius, domain.periodic_box());
        self.bin(&grid, positions);
        let radius_squared = radius * radius;
        #[cfg(feature = "parallel")]
        if n >= PARALLEL_MIN_PARTICLES {
            use rayon::prelude::*;
            // Blocks of rows built independently and joined in order: the same list as
            // the serial loop, whatever the number of threads.
            const BLOCK: usize = 2048;
            let this = &*self;
            let blocks: Vec<(Vec<usize>, Vec<u32>)> = (0..n.div_ceil(BLOCK))
                .into_par_iter()
                .map(|b| {
                    let rows = b * BLOCK..((b + 1) * BLOCK).min(n);
                    let mut lengths = Vec::with_capacity(rows.len());
                    let mut indices = Vec::new();
                    for i in rows {
                        let before = indices.len();
                        this.row(&grid, domain, positions, i, radius_squared, |j| {
                            indices.push(j)
                        });
                        indices[before..].sort_unstable();
                        lengths.push(indices.len() - before);
                    }
                    (lengths, indices)
                })
                .collect();
            for (lengths, indices) in blocks {
                let mut start = 0;
                for len in lengths {
                    for &j in &indices[start..start + len] {
                        list.push_neighbor(j);
                    }
                    list.end_row();
                    start += len;
                }
            }
            return;
        }
        for i in 0..n {
            self.row(&grid, domain, positions, i, radius_squared, |j| {
                list.push_neighbor(j)
            });
            list.end_row();
        }
        list.sort_rows();
    }
}

/// Lists of at least this many particles are searched in parallel (`parallel` feature).
#[cfg(feature = "parallel")]
pub const PARALLEL_MIN_PARTICLES: usize = 1 << 13;

impl CellList {
    /// Calls `push` with every neighbour of particle `i` (in cell order, not sorted).
    #[inline]
    fn row<T: Real, const D: usize, B: Domain<T, D>>(
        &self,
        grid: &Grid<T, D>,
        domain: &B,
        positions: &[[T; D]],
        i: usize,
        radius_squared: T,
        mut push: impl FnMut(u32),
    ) {
        let xi = &positions[i];
        let c = grid.coords(xi);
        let mut adjacent = [([0usize; 3], 0usize); D];
        for (k, a) in adjacent.iter_mut().enumerate() {
            *a = grid.adjacent(c[k], k);
        }
        let combos: usize = adjacent.iter().map(|a| a.1).product();
        for m in 0..combos {
            let mut rest = m;
            let mut cell = [0usize; D];
            for k in 0..D {
                let (values, count) = adjacent[k];
                cell[k] = values[rest % count];
                rest /= count;
            }
            let l = grid.linear(&cell);
            let (start, end) = (self.cell_start[l] as usize, self.cell_start[l + 1] as usize);
            for &j in &self.sorted[start..end] {
                if j as usize != i
                    && norm_squared(&domain.xij(xi, &positions[j as usize])) < radius_squared
                {
                    push(j);
                }
            }
        }
    }

    /// Counting sort of the particles by cell (stable: ascending index within a cell).
    fn bin<T: Real, const D: usize>(&mut self, grid: &Grid<T, D>, positions: &[[T; D]]) {
        let cells = grid.cells();
        self.cell_of.clear();
        self.cell_start.clear();
        self.cell_start.resize(cells + 1, 0);
        for x in positions {
            let l = grid.linear(&grid.coords(x)) as u32;
            self.cell_of.push(l);
            self.cell_start[l as usize + 1] += 1;
        }
        for l in 0..cells {
            self.cell_start[l + 1] += self.cell_start[l];
        }
        self.sorted.clear();
        self.sorted.resize(positions.len(), 0);
        // `cell_start[l]` doubles as the insertion cursor, then is restored.
        for (i, &l) in self.cell_of.iter().enumerate() {
            let slot = &mut self.cell_start[l as usize];
            self.sorted[*slot as usize] = i as u32;
            *slot += 1;
        }
        for l in (1..=cells).rev() {
            self.cell_start[l] = self.cell_start[l - 1];
        }
        self.cell_start[0] = 0;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::neighbor::AllPairs;
    use proptest::prelude::*;

    fn same_as_all_pairs<const D: usize, B: Domain<f64, D>>(
        domain: &B,
        x: &[[f64; D]],
        radius: f64,
    ) {
        let (mut expected, mut found) = (NeighborList::new(), NeighborList::new());
        AllPairs.find_in(domain, x, radius, &mut expected);
        let mut search = CellList::new();
        search.find_in(domain, x, radius, &mut found);
        assert_eq!(expected, found, "D = {D}, radius = {radius}");
        // Buffers are reused: a second build gives the same answer.
        search.find_in(domain, x, radius, &mut found);
        assert_eq!(expected, found);
    }

    fn points<const D: usize>(coords: &[f64]) -> Vec<[f64; D]> {
        coords
            .chunks_exact(D)
            .map(|c| core::array::from_fn(|k| c[k]))
            .collect()
    }

    /// A lattice of spacing `dx`, `per_axis` points along each axis, optionally jittered.
    fn lattice<const D: usize>(per_axis: usize, dx: f64, jitter: &[f64]) -> Vec<[f64; D]> {
        let total = per_axis.pow(D as u32);
        (0..total)
            .map(|m| {
                core::array::from_fn(|k| {
                    let index = (m / per_axis.pow(k as u32)) % per_axis;
                    index as f64 * dx + jitter.get(m * D + k).copied().unwrap_or(0.0)
                })
            })
            .collect()
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(64))]

        #[test]
        fn random_sets_match_the_oracle(
            coords in prop::collection::vec(-1.0..1.0_f64, 0..600),
            radius in 0.01..0.8_f64,
        ) {
            same_as_all_pairs::<1, _>(&Open, &points::<1>(&coords), radius);
            same_as_all_pairs::<2, _>(&Open, &points::<2>(&coords), radius);
            same_as_all_pairs::<3, _>(&Open, &points::<3>(&coords), radius);
        }

        #[test]
        fn lattices_match_the_oracle(
            per_axis in 1usize..9,
            dx in 0.01..1.0_f64,
            radius_over_dx in 0.5..3.5_f64,
            jitter in prop::collection::vec(-1e-3..1e-3_f64, 0..800),
        ) {
            // Exact lattices put many pairs at exactly the radius for integer ratios.
            for ratio in [radius_over_dx, radius_over_dx.round().max(1.0)] {
                let radius = ratio * dx;
                same_as_all_pairs::<1, _>(&Open, &lattice::<1>(per_axis * per_axis, dx, &[]), radius);
                same_as_all_pairs::<2, _>(&Open, &lattice::<2>(per_axis, dx, &[]), radius);
                same_as_all_pairs::<3, _>(&Open, &lattice::<3>(per_axis, dx, &[]), radius);
                let jittered = jitter.iter().map(|j| j * dx).collect::<Vec<_>>();
                same_as_all_pairs::<2, _>(&Open, &lattice::<2>(per_axis, dx, &jittered), radius);
                same_as_all_pairs::<3, _>(&Open, &lattice::<3>(per_axis, dx, &jittered), radius);
            }
        }

        #[test]
        fn periodic_boxes_match_the_oracle(
            coords in prop::collection::vec(-0.5..1.5_f64, 0..450),
            length in 0.5..2.0_f64,
            radius_fraction in 0.01..0.49_f64,
            periodic_mask in 0u8..8,
        ) {
            let radius = radius_fraction * length;
            let flags = |d: usize| -> Vec<bool> { (0..d).map(|k| periodic_mask & (1 << k) != 0 || d == 1).collect() };
            let f = flags(1);
            let b1 = PeriodicBox::new([0.0], [length], [f[0]]).unwrap();
            same_as_all_pairs::<1, _>(&b1, &points::<1>(&coords), radius);
            let f = flags(2);
            let b2 = PeriodicBox::new([0.0; 2], [length, 1.1 * length], [f[0], f[1]]).unwrap();
            same_as_all_pairs::<2, _>(&b2, &points::<2>(&coords), radius);
            let f = flags(3);
            let b3 = PeriodicBox::new([0.0; 3], [length; 3], [f[0], f[1], f[2]]).unwrap();
            same_as_all_pairs::<3, _>(&b3, &points::<3>(&coords), radius);
        }
    }

    /// Large enough for the parallel search (with the `parallel` feature), in a
    /// periodic box and in open space.
    #[test]
    fn large_sets_match_the_oracle() {
        let mut state = 1u64;
        let mut next = || {
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (state >> 11) as f64 / (1u64 << 53) as f64
        };
        let x: Vec<[f64; 2]> = (0..9000).map(|_| [next(), next()]).collect();
        same_as_all_pairs::<2, _>(&Open, &x, 0.02);
        let b = PeriodicBox::new([0.0; 2], [1.0; 2], [true, false]).unwrap();
        same_as_all_pairs::<2, _>(&b, &x, 0.02);
    }

    #[test]
    fn periodic_lattice_wraps_around() {
        // 10 points on a ring of length 1: every point has two neighbours at 0.1.
        let x = lattice::<1>(10, 0.1, &[]);
        let ring = PeriodicBox::new([0.0], [1.0], [true]).unwrap();
        let mut list = NeighborList::new();
        CellList::new().find_in(&ring, &x, 0.15, &mut list);
        assert_eq!(list.neighbors(0), &[1, 9]);
        assert_eq!(list.neighbors(9), &[0, 8]);
        assert_eq!(list.entry_count(), 20);
        same_as_all_pairs::<1, _>(&ring, &x, 0.15);
        // Two cells per axis (radius just under L/2) must not count neighbours twice.
        same_as_all_pairs::<1, _>(&ring, &x, 0.45);
    }

    #[test]
    fn sparse_and_degenerate_sets() {
        same_as_all_pairs::<2, _>(&Open, &[[0.0, 0.0], [1e6, 0.0], [1e6, 0.5]], 1.0);
        same_as_all_pairs::<3, _>(&Open, &[[0.25; 3]; 5], 0.1);
        same_as_all_pairs::<1, _>(&Open, &[], 0.1);
        same_as_all_pairs::<1, _>(&Open, &[[1.0]], 0.1);
        same_as_all_pairs::<2, _>(&Open, &[[0.0, 0.0], [0.5, 0.0]], 0.0);
    }
}
