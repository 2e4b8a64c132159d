//! The pair loop: one walk over the rows of the half pair list that every equation's
//! pair terms run in, its AVX-512F/AVX2 copies, and the parallel blocks.

use core::ops::Range;

use super::gradients::{prefetch_line, Gradients, Scratch, PREFETCH_PAIRS};
use super::pair_equation::{Pair, PairEquation};
use crate::scalar::Real;

/// The walk over the rows `rows` of the pair loop, into a window: `out[0]` is row
/// `rows.start`, so row `k` is `out[k - rows.start]`. For each non-empty row `i` it
/// starts the row's running entry from row `i`'s entry, takes the row's own values from
/// `row(entry)`, calls `pair(entry of row j, &values, &mut running entry, i, j, grad)`
/// for each of its pairs in order, and writes the entry back. Stored gradients
/// (`BLOCK == usize::MAX`) are formed pair by pair in one flat loop (measured faster than
/// the blocked walk with a single block: Table 1 0.19 s against 0.21 s); evaluated ones
/// a block at a time.
///
/// # Safety
/// Every index in `indices` is below the number of positions of `g` and of the fields
/// `row` and `pair` read; `offsets` has an entry for `rows.end` and ends at most at
/// `indices.len()`; every row `i` of `rows` and every `j` it names satisfy `i -
/// rows.start < out.len()` and `j - rows.start < out.len()`.
#[inline(always)]
pub(crate) unsafe fn scatter_rows<T, const D: usize, G, V, R>(
    g: &G,
    offsets: &[usize],
    indices: &[u32],
    rows: Range<usize>,
    out: &mut [V],
    row: impl Fn(&V) -> R,
    pair: impl Fn(&mut V, &R, &mut V, usize, usize, &[T; D]),
) where
    T: Real,
    G: Gradients<T, D>,
    V: Copy,
{
    let row0 = rows.start;
    // Every access to `out` goes through this pointer to row `k`, offset once: the
    // loops then index it by `j` itself (the parallel build's loops otherwise
    // subtracted `row0` at every pair).
    let base = out.as_mut_ptr().wrapping_sub(row0);
    let out_row = |k: usize| base.wrapping_add(k);
    // SAFETY: (all in this function) as the function's contract: `k - row0 <
    // out.len()` for every row `k` it dereferences.
    let total = unsafe { *offsets.get_unchecked(rows.end) };
    let mut e = unsafe { *offsets.get_unchecked(row0) };
    if G::BLOCK == usize::MAX {
        let _ = total;
        let prefetch = g.prefetches();
        for i in rows {
            let end = unsafe { *offsets.get_unchecked(i + 1) };
            if e == end {
                continue;
            }
            // The row's factors and indices `PREFETCH_PAIRS` ahead, 16 pairs (one line
            // of indices) at a time. The hardware prefetcher alone leaves this walk
            // waiting on the factor loads once the list is out of cache (2D, 1e6
            // particles: 78 against 68 ns per particle and step with these requests).
            if prefetch {
                let mut ahead = e + PREFETCH_PAIRS;
                while ahead < end + PREFETCH_PAIRS {
                    g.prefetch(ahead);
                    prefetch_line(indices, ahead);
                    ahead += 16;
                }
            }
            let mut sum = unsafe { *out_row(i) };
            let values = row(&sum);
            while e < end {
                let j = unsafe { *indices.get_unchecked(e) as usize };
                let grad = unsafe { g.pair(e, i, j) };
                pair(unsafe { &mut *out_row(j) }, &values, &mut sum, i, j, &grad);
                e += 1;
            }
            unsafe { *out_row(i) = sum };
        }
        return;
    }
    let mut buf = Scratch::new();
    let (mut e0, mut e1) = (e, e);
    let mut grads: &[[T; D]] = &[];
    for i in rows {
        let end = unsafe { *offsets.get_unchecked(i + 1) };
        if e == end {
            continue;
        }
        let mut sum = unsafe { *out_row(i) };
        let values = row(&sum);
        while e < end {
            if e == e1 {
                e0 = e;
                e1 = total.min(e0.saturating_add(G::BLOCK));
                grads = unsafe { g.block(e0, e1, &mut buf) };
            }
            let stop = end.min(e1);
            while e < stop {
                let j = unsafe { *indices.get_unchecked(e) as usize };
                pair(
                    unsafe { &mut *out_row(j) },
                    &values,
                    &mut sum,
                    i,
                    j,
                    unsafe { grads.get_unchecked(e - e0) },
                );
                e += 1;
            }
        }
        unsafe { *out_row(i) = sum };
    }
}

/// One particle's entry of a rate evaluation: the values its partners read and the sum
/// of its row, side by side, so that a pair reads its partner's values and updates its
/// partner's sum at one address (one index computation, one cache line).
#[derive(Debug, Clone, Copy)]
pub(crate) struct Cell<V, S> {
    pub(crate) values: V,
    pub(crate) sum: S,
}

/// Rows `rows` of `equation`'s pair loop into the window `cells` (`cells[0]` is row
/// `rows.start`): for every pair `(i, j)` of those rows, `equation.pair` adds its terms
/// to row `i`'s running sum and to `cells[j].sum`, reading `cells[j].values`.
///
/// # Safety
/// As [`scatter_rows`].
#[inline(always)]
unsafe fn scatter<T, const D: usize, R, P, G>(
    equation: &P,
    g: &G,
    offsets: &[usize],
    indices: &[u32],
    rows: Range<usize>,
    cells: &mut [Cell<P::Values, P::Sum>],
) where
    T: Real,
    P: PairEquation<T, D, R>,
    G: Gradients<T, D>,
{
    // SAFETY: (all in this function) as the function's contract.
    unsafe {
        scatter_rows(
            g,
            offsets,
            indices,
            rows,
            cells,
            |cell: &Cell<P::Values, P::Sum>| cell.values,
            |cell_j, a, cell_i, i, j, grad| {
                let pair = Pair {
                    xij: g.xij(i, j),
                    grad: *grad,
                };
                let Cell { values, sum } = cell_j;
                equation.pair(&pair, a, values, &mut cell_i.sum, sum);
            },
        )
    }
}

target_copies! {
    /// [`scatter`] through the fastest copy the CPU runs (where the gradient source asks
    /// for it, `Gradients::AVX2`).
    ///
    /// # Safety
    /// As [`scatter`].
    #[inline(never)]
    pub(crate) fn scatter_dispatch[T: Real, const D: usize, R, P: PairEquation<T, D, R>, G: Gradients<T, D>](
        equation: &P,
        g: &G,
        offsets: &[usize],
        indices: &[u32],
        rows: Range<usize>,
        cells: &mut [Cell<P::Values, P::Sum>],
    ) where [] if G::AVX2 => scatter
}

/// The pair loop over every row of the list into `cells` (one per particle, with their
/// values set and their sums empty), serially, or in parallel blocks with the
/// `parallel` feature when the list is long ([`use_parallel`]).
///
/// # Safety
/// `offsets` and `indices` are a pair list's (every index below `cells.len()`, the
/// number of positions of `g`); with the parallel blocks, its pairs reach at most
/// `block_rows` rows ahead.
pub(crate) unsafe fn pair_loop<T, const D: usize, R, P, G>(
    equation: &P,
    g: &G,
    offsets: &[usize],
    indices: &[u32],
    block_rows: usize,
    cells: &mut [Cell<P::Values, P::Sum>],
) where
    T: Real,
    P: PairEquation<T, D, R>,
    G: Gradients<T, D>,
{
    let n = cells.len();
    #[cfg(feature = "parallel")]
    if use_parallel(indices.len()) {
        parallel::even_then_odd(cells, block_rows, |rows, window| {
            // SAFETY: as this function's contract: a pair `(i, j)` of a block's rows has
            // `j - i < block_rows`, so `j` lies in the window of two blocks.
            unsafe {
                scatter_dispatch::<T, D, R, P, G>(equation, g, offsets, indices, rows, window)
            }
        });
        return;
    }
    let _ = block_rows;
    // SAFETY: as this function's contract; the window is every row.
    unsafe { scatter_dispatch::<T, D, R, P, G>(equation, g, offsets, indices, 0..n, cells) }
}

#[cfg(all(test, feature = "parallel"))]
thread_local! {
    /// Lets a test run the serial loops on a large list, to compare them.
    pub(crate) static FORCE_SERIAL: core::cell::Cell<bool> = const { core::cell::Cell::new(false) };
}

/// Whether a pair list of this length goes to the parallel loops (never without the
/// `parallel` feature).
#[inline]
pub(crate) fn use_parallel(pair_count: usize) -> bool {
    #[cfg(feature = "parallel")]
    {
        #[cfg(test)]
        if FORCE_SERIAL.with(|f| f.get()) {
            return false;
        }
        pair_count >= crate::neighbor::PARALLEL_MIN_PAIRS
    }
    #[cfg(not(feature = "parallel"))]
    {
        let _ = pair_count;
        false
    }
}

/// The pair loop in parallel over fixed blocks of rows.
///
/// The rows are cut into blocks of [`PairList::block_rows`](crate::PairList::block_rows)
/// (a property of the list, not of the thread count), wide enough that a block's pairs
/// reach only into itself and the next block. The even blocks run first, in parallel,
/// each with the serial loop writing straight into its own rows and the next block's
/// (two even blocks never share a row); then the odd blocks, likewise. Every row
/// receives its terms in the same order whatever the number of threads, so the sums are
/// bitwise independent of it. Rows of odd blocks sum in the serial loop's order; rows of
/// even blocks add the block before them last, so they differ from the serial loop by
/// round-off.
#[cfg(feature = "parallel")]
mod parallel {
    use rayon::prelude::*;

    /// Runs `scatter(rows, window)` on every block of `b` rows of `out`, even blocks
    /// first, then odd ones; `window` is `out` from the block's first row on, two
    /// blocks long (shorter at the end). Two parallel regions in all.
    pub(super) fn even_then_odd<V: Send + Sync + Copy>(
        out: &mut [V],
        b: usize,
        scatter: impl Fn(core::ops::Range<usize>, &mut [V]) + Sync,
    ) {
        let n = out.len();
        out.par_chunks_mut(2 * b)
            .enumerate()
            .for_each(|(c, window)| {
                let r0 = 2 * c * b;
                scatter(r0..(r0 + b).min(n), window);
            });
        let first = b.min(n);
        out[first..]
            .par_chunks_mut(2 * b)
            .enumerate()
            .for_each(|(c, window)| {
                let r0 = first + 2 * c * b;
                scatter(r0..(r0 + b).min(n), window);
            });
    }
}
