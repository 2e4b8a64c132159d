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
        let mut width = radius;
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
        for (i, xi) in positions.iter().enumerate() {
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
                    let j = j as usize;
                    if j != i && norm_squared(&domain.xij(xi, &positions[j])) < radius_squared {
                        list.push_neighbor(j as u32);
                    }
                }
            }
            list.end_row();
        }
        list.sort_rows();
    }
}

impl CellList {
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
