//! Half neighbour lists with the kernel gradient of every pair: what the rate loops read.

use super::{Domain, NeighborList, PeriodicBox};
use crate::kernel::Kernel;
use crate::particles::Role;
use crate::scalar::{dot, Real};

/// Every interacting pair once (`j > i`, compressed rows), with its kernel gradient
/// $\nabla_i W_{ij}$ at the positions it was last updated for, kept as one scalar
/// ([`factors`](Self::factors)).
///
/// Built from a full [`NeighborList`]; a pair is kept when at least one of its particles
/// is [`Role::Fluid`] (two driven particles never need each other's rates). Because the
/// gradient is antisymmetric, $\nabla_j W_{ji} = -\nabla_i W_{ij}$, a symmetric
/// formulation evaluates each pair once and adds its contribution to both rows. The
/// gradients are updated once per change of positions and then serve every rate
/// evaluation at those positions (for the leap-frog: the velocity rate at the end of a
/// step and the density rate at the start of the next).
///
/// Memory: 8 bytes of indices per pair (`i` and `j`), plus one scalar of gradient when
/// the gradients are stored ([`GradientStorage`]). A list whose gradients would take
/// more than [`AUTO_STORED_MAX_BYTES`] evaluates them inside the rate loops instead,
/// from the positions the loops are given (those of the last
/// [`update_gradients`](Self::update_gradients)) and its domain's periodic box: the
/// same values bit for bit, at less memory.
///
/// ```
/// use sph_acoustics::*;
///
/// let x = [[0.0_f64], [0.1], [0.2]];
/// let role = [Role::Driven, Role::Fluid, Role::Driven];
/// let mut full = NeighborList::new();
/// AllPairs.find(&x, 0.25, &mut full);
/// let mut pairs = PairList::<f64, 1>::new();
/// pairs.build(&full, &role);
/// // (0, 2) joins two driven particles and is left out.
/// assert_eq!(pairs.row(0).0, &[1]);
/// assert_eq!(pairs.row(1).0, &[2]);
/// assert_eq!(pairs.pair_count(), 2);
/// pairs.update_gradients(&CubicSpline, 0.1, &Open, &x);
/// // In 1D the stored scalar is the gradient itself. W falls with distance, so
/// // grad_0 W_01 = (x_0 - x_1)/r dW/dr points towards particle 1.
/// assert!(pairs.row(0).1[0] > 0.0);
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct PairList<T, const D: usize> {
    offsets: Vec<usize>,
    firsts: Vec<u32>,
    indices: Vec<u32>,
    factors: Vec<T>,
    fluid_entries: u64,
    storage: GradientStorage,
    stored: bool,
    periodic: Option<PeriodicBox<T, D>>,
    /// Rows per block of the parallel loops (`parallel` feature); see
    /// [`block_rows`](Self::block_rows).
    #[cfg(feature = "parallel")]
    block_rows: usize,
}

/// Whether a [`PairList`] stores its gradients or the rate loops evaluate them.
///
/// Both give bitwise the same rates: [`PairList::update_gradients`] stores the factor of
/// `xij = domain.xij(x_i, x_j)` ([`PairList::factors`]), and the rate loops form the
/// gradient from it, or evaluate it from `xij` themselves, with the same expression;
/// both take `xij` from the box that [`Domain::periodic_box`] recorded.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum GradientStorage {
    /// Stored when the gradients take at most [`AUTO_STORED_MAX_BYTES`], evaluated in
    /// the rate loops otherwise (the default).
    #[default]
    Auto,
    /// Always stored by [`PairList::update_gradients`] (pays when positions do not
    /// change between many rate evaluations).
    Stored,
    /// Always evaluated in the rate loops, at the positions they are given.
    OnTheFly,
}

impl GradientStorage {
    /// Whether a list of `pair_count` pairs in scalar `T` stores its gradients under
    /// this policy (`Auto`: when their `pair_count * size_of::<T>()` bytes are at most
    /// [`AUTO_STORED_MAX_BYTES`]).
    pub fn stores<T>(self, pair_count: usize) -> bool {
        match self {
            GradientStorage::Auto => {
                pair_count.saturating_mul(core::mem::size_of::<T>()) <= AUTO_STORED_MAX_BYTES
            }
            GradientStorage::Stored => true,
            GradientStorage::OnTheFly => false,
        }
    }
}

/// With [`GradientStorage::Auto`], gradients are stored when they take at most this
/// many bytes (`pair_count * size_of::<T>()`: one scalar per pair).
///
/// With one scalar per pair, storing wins at every size
/// measured on the project's machine (docs/performance.md; moving particles, whole
/// steps, ns per pair and step, stored against evaluated): 2D 1e4 4.6 / 6.7, 1e6
/// (80 MB) 7.6 / 8.6; 3D 1e4 5.9 / 7.8, 1e6 (311 MB) 7.8 / 9.3. Evaluating pays when
/// memory is short, so the cap bounds what the factors may add to the 8 bytes per pair
/// of indices: above 512 MiB (6.7e7 pairs in `f64`) they are evaluated in the loops.
pub const AUTO_STORED_MAX_BYTES: usize = 512 << 20;

/// Pair lists at least this long are processed in parallel (`parallel` feature).
#[cfg(feature = "parallel")]
pub const PARALLEL_MIN_PAIRS: usize = 1 << 14;

/// The smallest block of rows of the parallel rate loops (`parallel` feature).
#[cfg(feature = "parallel")]
pub const PARALLEL_MIN_BLOCK_ROWS: usize = 2048;

impl<T: Real, const D: usize> Default for PairList<T, D> {
    fn default() -> Self {
        Self::new()
    }
}

impl<T: Real, const D: usize> PairList<T, D> {
    /// An empty list.
    pub fn new() -> Self {
        Self {
            offsets: vec![0],
            firsts: Vec::new(),
            indices: Vec::new(),
            factors: Vec::new(),
            fluid_entries: 0,
            storage: GradientStorage::Auto,
            stored: true,
            periodic: None,
            #[cfg(feature = "parallel")]
            block_rows: 1,
        }
    }

    /// An empty list with the given [`GradientStorage`].
    pub fn with_storage(storage: GradientStorage) -> Self {
        let mut list = Self::new();
        list.storage = storage;
        list
    }

    /// Chooses how gradients are kept from the next [`build`](Self::build) on.
    pub fn set_storage(&mut self, storage: GradientStorage) {
        self.storage = storage;
    }

    /// The storage policy.
    pub fn storage(&self) -> GradientStorage {
        self.storage
    }

    /// Whether this build stores its gradients (`false`: the rate loops evaluate them).
    pub fn gradients_stored(&self) -> bool {
        self.stored
    }

    /// The periodic box given to the last [`update_gradients`](Self::update_gradients)
    /// (`None`: open space), which the rate loops use when they evaluate the gradients.
    pub fn periodic_box(&self) -> Option<&PeriodicBox<T, D>> {
        self.periodic.as_ref()
    }

    /// Rebuilds the half rows from a full list and the particle roles, keeping memory.
    /// Stored gradients are zero until [`update_gradients`](Self::update_gradients);
    /// whether they are stored is decided here, from the [`GradientStorage`] and the
    /// number of pairs.
    ///
    /// Every index it stores is below [`len`](Self::len) (the rate loops rely on it).
    ///
    /// # Panics
    /// If `role` does not have one entry per row, or a row names a particle beyond the
    /// last row.
    pub fn build(&mut self, full: &NeighborList, role: &[Role]) {
        self.build_where(full, role, |_, _| true);
    }

    /// Builds this list with the pairs of [`build`](Self::build) that join no
    /// [`Role::Halo`] particle, and `outer` with those that do: the two lists together
    /// hold every pair once, and their [`fluid_entries`](Self::fluid_entries) add up to
    /// the one list's. A distributed rate sums this list while the halo travels and
    /// `outer` once it has arrived.
    ///
    /// # Panics
    /// As [`build`](Self::build).
    pub fn build_split(&mut self, outer: &mut Self, full: &NeighborList, role: &[Role]) {
        let halo = |i: usize, j: usize| role[i] == Role::Halo || role[j] == Role::Halo;
        self.build_where(full, role, |i, j| !halo(i, j));
        outer.build_where(full, role, halo);
    }

    /// [`build`](Self::build) with the pairs `(i, j)` for which `keep(i, j)`; the fluid
    /// entries counted are those kept.
    fn build_where(
        &mut self,
        full: &NeighborList,
        role: &[Role],
        keep: impl Fn(usize, usize) -> bool,
    ) {
        let n = full.len();
        assert_eq!(role.len(), n, "one role per neighbour-list row");
        self.offsets.clear();
        self.offsets.push(0);
        self.firsts.clear();
        self.indices.clear();
        self.fluid_entries = 0;
        for i in 0..n {
            let row = full.neighbors(i);
            let fluid_i = role[i] == Role::Fluid;
            if fluid_i {
                self.fluid_entries += row.iter().filter(|&&j| keep(i, j as usize)).count() as u64;
            }
            // Rows are ascending: the half row is a suffix.
            let start = row.partition_point(|&j| (j as usize) <= i);
            for &j in &row[start..] {
                // Indexing `role` checks `j < n`.
                if (role[j as usize] == Role::Fluid || fluid_i) && keep(i, j as usize) {
                    self.firsts.push(i as u32);
                    self.indices.push(j);
                }
            }
            self.offsets.push(self.indices.len());
        }
        self.stored = self.storage.stores::<T>(self.indices.len());
        self.factors.clear();
        if self.stored {
            self.factors.resize(self.indices.len(), T::zero());
        } else {
            self.factors.shrink_to_fit();
        }
        #[cfg(feature = "parallel")]
        {
            // The widest reach of a row, j - i, sets the block: with blocks wider than
            // it, a block's rows only reach into itself and the next block.
            let bandwidth = self
                .firsts
                .iter()
                .zip(&self.indices)
                .map(|(&i, &j)| (j - i) as usize)
                .max()
                .unwrap_or(0);
            self.block_rows = (bandwidth + 1).max(PARALLEL_MIN_BLOCK_ROWS);
        }
    }

    /// Rows per block of the parallel rate loops (`parallel` feature): at least
    /// [`PARALLEL_MIN_BLOCK_ROWS`] and more than the largest `j - i` of a pair, so that a
    /// block's pairs reach only into itself and the next block: the even blocks can then
    /// run at the same time, and then the odd ones. It depends on the list alone, never
    /// on the number of threads.
    #[cfg(feature = "parallel")]
    pub fn block_rows(&self) -> usize {
        self.block_rows
    }

    /// The first particle of every pair, in pair order.
    pub fn firsts(&self) -> &[u32] {
        &self.firsts
    }

    /// Evaluates the gradient factor of every pair ([`factors`](Self::factors)) at
    /// positions `x` (m), with separations from `domain`. In 1D it is the gradient
    /// `sign(xij) dW/dr`, the same value as [`Kernel::gradient`] without its division by
    /// `rij`; in 2D and 3D `dW/dr / r`. The rate loops must then be given these same
    /// positions (the simulation driver updates the factors after every move).
    ///
    /// This is a map over the pairs with no reduction: on x86-64 CPUs with AVX-512F or
    /// AVX2 it runs a vectorised copy of the same loop (chosen at run time), which gives
    /// bitwise the same gradients as the scalar one (no reassociation, no fused
    /// multiply-add).
    ///
    /// When the gradients are not stored ([`gradients_stored`](Self::gradients_stored)
    /// is `false`) it only records the domain's periodic box (the
    /// [`Domain::periodic_box`] contract: `None` is open space); the rate loops then
    /// evaluate the gradients with their own kernel, `h` and positions.
    ///
    /// # Panics
    /// If `x` does not have one position per row.
    pub fn update_gradients<K, B>(&mut self, kernel: &K, h: T, domain: &B, x: &[[T; D]])
    where
        K: Kernel<T, D>,
        B: Domain<T, D>,
    {
        assert_eq!(x.len(), self.len(), "one position per pair-list row");
        self.periodic = domain.periodic_box().copied();
        if !self.stored {
            return;
        }
        #[cfg(feature = "parallel")]
        if self.indices.len() >= PARALLEL_MIN_PAIRS {
            use rayon::prelude::*;
            const CHUNK: usize = 4096;
            self.factors
                .par_chunks_mut(CHUNK)
                .zip(self.firsts.par_chunks(CHUNK))
                .zip(self.indices.par_chunks(CHUNK))
                .for_each(|((g, f), j)| {
                    // SAFETY: as below, on matching chunks of the three arrays.
                    unsafe { gradients_dispatch(kernel, h, domain, x, f, j, g) }
                });
            return;
        }
        // SAFETY: `build` stores only indices `< len() == x.len()`.
        unsafe {
            gradients_dispatch(
                kernel,
                h,
                domain,
                x,
                &self.firsts,
                &self.indices,
                &mut self.factors,
            )
        };
    }

    /// Number of rows (particles).
    pub fn len(&self) -> usize {
        self.offsets.len() - 1
    }

    /// `true` when the list has no rows.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The half row of particle `i`: neighbours `j > i` and their gradient factors
    /// (see [`factors`](Self::factors); an empty slice when they are not stored).
    ///
    /// # Panics
    /// If `i >= self.len()`.
    #[inline(always)]
    pub fn row(&self, i: usize) -> (&[u32], &[T]) {
        let (start, end) = (self.offsets[i], self.offsets[i + 1]);
        let factors = if self.stored {
            &self.factors[start..end]
        } else {
            &[]
        };
        (&self.indices[start..end], factors)
    }

    /// Number of pairs (each once).
    pub fn pair_count(&self) -> usize {
        self.indices.len()
    }

    /// Entries of the full list in the rows of fluid particles: the pair interactions
    /// one evaluation of a rate counts (a pair of two fluid particles counts twice, as it
    /// updates two rows).
    pub fn fluid_entries(&self) -> u64 {
        self.fluid_entries
    }

    /// Row offsets (`len() + 1` entries).
    pub fn offsets(&self) -> &[usize] {
        &self.offsets
    }

    /// Neighbour indices, row after row.
    pub fn indices(&self) -> &[u32] {
        &self.indices
    }

    /// The stored gradient of every pair, one scalar each, in the order of
    /// [`indices`](Self::indices) (empty when they are not stored): in 1D the gradient
    /// itself, $\operatorname{sign}(x_{ij})\, dW/dr$; in 2D and 3D the radial factor
    /// $F_{ij} = \frac{1}{r_{ij}} \frac{dW}{dr}(r_{ij})$, so that $\nabla_i W_{ij} =
    /// \mathbf x_{ij} F_{ij}$, where the rate loops recompute $\mathbf x_{ij}$ from the
    /// positions they are given, which must be those of the last
    /// [`update_gradients`](Self::update_gradients), in its domain's periodic box. One
    /// scalar instead of `D` is less to write and to stream, and the product gives
    /// bitwise the gradient the default [`Kernel::gradient`] forms (up to the sign of a
    /// zero component).
    pub fn factors(&self) -> &[T] {
        &self.factors
    }
}

target_copies! {
    /// [`gradients_flat`], through the AVX-512F or AVX2 copy where the CPU has it.
    ///
    /// # Safety
    /// As [`gradients_flat`].
    #[inline(always)]
    fn gradients_dispatch[T, const D: usize, K, B](
        kernel: &K,
        h: T,
        domain: &B,
        x: &[[T; D]],
        firsts: &[u32],
        indices: &[u32],
        factors: &mut [T],
    ) where [T: Real, K: Kernel<T, D>, B: Domain<T, D>] if true => gradients_flat
}

/// The gradient of every pair `(firsts[e], indices[e])`.
///
/// # Safety
/// Every entry of `firsts` and `indices` must be `< x.len()`.
#[inline(always)]
unsafe fn gradients_flat<T, const D: usize, K, B>(
    kernel: &K,
    h: T,
    domain: &B,
    x: &[[T; D]],
    firsts: &[u32],
    indices: &[u32],
    factors: &mut [T],
) where
    T: Real,
    K: Kernel<T, D>,
    B: Domain<T, D>,
{
    for ((f, &i), &j) in factors.iter_mut().zip(firsts).zip(indices) {
        // SAFETY: the caller guarantees both indices are in bounds.
        let (xi, xj) = unsafe { (x.get_unchecked(i as usize), x.get_unchecked(j as usize)) };
        *f = gradient_factor(kernel, domain.xij(xi, xj), h);
    }
}

/// The scalar a pair list stores for separation `xij` ([`PairList::factors`]): in 1D
/// the gradient `sign(xij) dW/dr`, in 2D and 3D `dW/dr / r` (zero at `r = 0`).
#[inline(always)]
pub(crate) fn gradient_factor<T: Real, const D: usize, K: Kernel<T, D>>(
    kernel: &K,
    xij: [T; D],
    h: T,
) -> T {
    if D == 1 {
        // sqrt(x^2) == |x| exactly in IEEE arithmetic; the 1D gradient needs no division.
        let r = xij[0].abs();
        // `dW/dr(0) = 0`, so the sign of a zero separation does not matter.
        kernel.dw_dr(r, h) * xij[0].signum()
    } else {
        let rij = dot(&xij, &xij).sqrt();
        if rij > T::zero() {
            kernel.dw_dr(rij, h) / rij
        } else {
            T::zero()
        }
    }
}

/// $\nabla_i W_{ij}$ from the separation `xij` and its [`gradient_factor`]: the same
/// bits as [`Kernel::gradient`]'s default, up to the sign of zero at `r = 0`.
#[inline(always)]
pub(crate) fn gradient_from_factor<T: Real, const D: usize>(xij: [T; D], factor: T) -> [T; D] {
    let mut grad = [T::zero(); D];
    if D == 1 {
        grad[0] = factor;
    } else {
        for k in 0..D {
            grad[k] = xij[k] * factor;
        }
    }
    grad
}

/// $\nabla_i W_{ij}$ from the separation `xij`: the one expression both the stored and
/// the evaluated-on-the-fly gradients use.
#[inline(always)]
pub(crate) fn gradient<T: Real, const D: usize, K: Kernel<T, D>>(
    kernel: &K,
    xij: [T; D],
    h: T,
) -> [T; D] {
    gradient_from_factor(xij, gradient_factor(kernel, xij, h))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::neighbor::{AllPairs, NeighborSearch};
    use proptest::prelude::*;

    fn pairs_of(list: &PairList<f64, 2>) -> Vec<(u32, u32)> {
        list.firsts()
            .iter()
            .zip(list.indices())
            .map(|(&i, &j)| (i, j))
            .collect()
    }

    proptest! {
        /// The split lists hold every pair of the one list once, the outer one exactly
        /// those with a halo particle, and their fluid entries add up.
        #[test]
        fn a_split_list_partitions_the_pairs(roles in proptest::collection::vec(0u8..3, 36)) {
            let x: Vec<[f64; 2]> = (0..36).map(|k| [(k % 6) as f64 * 0.1, (k / 6) as f64 * 0.1]).collect();
            let role: Vec<Role> = roles
                .iter()
                .map(|r| [Role::Fluid, Role::Driven, Role::Halo][*r as usize])
                .collect();
            let mut full = NeighborList::new();
            AllPairs.find(&x, 0.25, &mut full);
            let mut one = PairList::new();
            one.build(&full, &role);
            let (mut inner, mut outer) = (PairList::new(), PairList::new());
            inner.build_split(&mut outer, &full, &role);
            let halo = |(i, j): (u32, u32)| role[i as usize] == Role::Halo || role[j as usize] == Role::Halo;
            prop_assert!(pairs_of(&inner).into_iter().all(|p| !halo(p)));
            prop_assert!(pairs_of(&outer).into_iter().all(halo));
            let mut both = [pairs_of(&inner), pairs_of(&outer)].concat();
            both.sort_unstable();
            prop_assert_eq!(both, pairs_of(&one));
            prop_assert_eq!(inner.fluid_entries() + outer.fluid_entries(), one.fluid_entries());
            prop_assert_eq!((inner.len(), outer.len()), (one.len(), one.len()));
        }
    }
}
