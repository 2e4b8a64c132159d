//! Half neighbour lists with the kernel gradient of every pair: what the rate loops read.

use super::{Domain, NeighborList, PeriodicBox};
use crate::kernel::Kernel;
use crate::particles::Role;
use crate::scalar::{dot, Real};

/// Every interacting pair once (`j > i`, compressed rows), with the kernel gradient
/// $\nabla_i W_{ij}$ at the positions it was last updated for.
///
/// Built from a full [`NeighborList`]; a pair is kept when at least one of its particles
/// is [`Role::Fluid`] (two driven particles never need each other's rates). Because the
/// gradient is antisymmetric, $\nabla_j W_{ji} = -\nabla_i W_{ij}$, a symmetric
/// formulation evaluates each pair once and adds its contribution to both rows. The
/// gradients are updated once per change of positions and then serve every rate
/// evaluation at those positions (for the leap-frog: the velocity rate at the end of a
/// step and the density rate at the start of the next).
///
/// Memory: 8 bytes of indices per pair (`i` and `j`), plus `D` scalars of gradient when
/// the gradients are stored ([`GradientStorage`]). A list whose gradients would take
/// more than [`AUTO_STORED_MAX_BYTES`] evaluates them inside the rate loops instead,
/// from the positions and the domain of the last
/// [`update_gradients`](Self::update_gradients): the same values bit for bit, at less
/// memory traffic.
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
/// let g = pairs.row(0).1[0];
/// // W falls with distance, so grad_0 W_01 = (x_0 - x_1)/r dW/dr points towards particle 1.
/// assert!(g[0] > 0.0);
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct PairList<T, const D: usize> {
    offsets: Vec<usize>,
    firsts: Vec<u32>,
    indices: Vec<u32>,
    gradients: Vec<[T; D]>,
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
/// Both give bitwise the same rates: the rate loops evaluate the same expression,
/// `gradient(domain.xij(x_i, x_j))`, that [`PairList::update_gradients`] stores.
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

/// With [`GradientStorage::Auto`], gradients are stored when they take at most this
/// many bytes (`pair_count * D * size_of::<T>()`).
///
/// Measured on the project's machine (docs/performance.md), moving particles, whole
/// steps: stored gradients (one evaluation per pair and step, streamed three times)
/// win while they take some tens of MB (3D, 3e4 particles, 26 MB: 6.0 against 8.2 ns
/// per pair and step; 2D, 1e5, 16 MB: 4.9 against 7.2); at 48 MB evaluating them in
/// both rate loops (two evaluations, no stream) already wins (2D, 3e5: 7.7 against
/// 8.3 ns), and beyond it wins clearly (3D, 1e5, 88 MB: 8.7 against ~12). Session 2
/// set 64 MiB; the AVX-512 copy of the evaluating loops (session 3) moved the
/// crossover below 48 MB. It is set by memory bandwidth, not by the cache size (a
/// sequential stream is prefetched well), so it is an estimate for this machine.
pub const AUTO_STORED_MAX_BYTES: usize = 32 << 20;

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
            gradients: Vec::new(),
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
                self.fluid_entries += row.len() as u64;
            }
            // Rows are ascending: the half row is a suffix.
            let start = row.partition_point(|&j| (j as usize) <= i);
            for &j in &row[start..] {
                // Indexing `role` checks `j < n`.
                if role[j as usize] == Role::Fluid || fluid_i {
                    self.firsts.push(i as u32);
                    self.indices.push(j);
                }
            }
            self.offsets.push(self.indices.len());
        }
        let bytes = self.indices.len() * D * core::mem::size_of::<T>();
        self.stored = match self.storage {
            GradientStorage::Auto => bytes <= AUTO_STORED_MAX_BYTES,
            GradientStorage::Stored => true,
            GradientStorage::OnTheFly => false,
        };
        self.gradients.clear();
        if self.stored {
            self.gradients.resize(self.indices.len(), [T::zero(); D]);
        } else {
            self.gradients.shrink_to_fit();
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

    /// Evaluates $\nabla_i W_{ij}$ of every pair at positions `x` (m), with separations
    /// from `domain`. In 1D the gradient is `sign(xij) dW/dr`, the same value as
    /// [`Kernel::gradient`] without its division by `rij`.
    ///
    /// This is a map over the pairs with no reduction: on x86-64 CPUs with AVX2 it runs
    /// a vectorised copy of the same loop (chosen at run time), which gives bitwise the
    /// same gradients as the scalar one (no reassociation, no fused multiply-add).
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
            self.gradients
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
                &mut self.gradients,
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

    /// The half row of particle `i`: neighbours `j > i` and the gradients
    /// $\nabla_i W_{ij}$ (an empty slice when the gradients are not stored).
    ///
    /// # Panics
    /// If `i >= self.len()`.
    #[inline(always)]
    pub fn row(&self, i: usize) -> (&[u32], &[[T; D]]) {
        let (start, end) = (self.offsets[i], self.offsets[i + 1]);
        let grads = if self.stored {
            &self.gradients[start..end]
        } else {
            &[]
        };
        (&self.indices[start..end], grads)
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

    /// Gradients, in the order of [`indices`](Self::indices) (empty when they are not
    /// stored).
    pub fn gradients(&self) -> &[[T; D]] {
        &self.gradients
    }
}

/// [`gradients_flat`], through the AVX2 copy where the CPU has it.
///
/// # Safety
/// As [`gradients_flat`].
#[inline(always)]
unsafe fn gradients_dispatch<T, const D: usize, K, B>(
    kernel: &K,
    h: T,
    domain: &B,
    x: &[[T; D]],
    firsts: &[u32],
    indices: &[u32],
    gradients: &mut [[T; D]],
) where
    T: Real,
    K: Kernel<T, D>,
    B: Domain<T, D>,
{
    #[cfg(target_arch = "x86_64")]
    {
        if std::is_x86_feature_detected!("avx512f") {
            // SAFETY: the CPU supports AVX-512F; the rest is forwarded from the caller.
            unsafe { gradients_avx512(kernel, h, domain, x, firsts, indices, gradients) };
            return;
        }
        if std::is_x86_feature_detected!("avx2") {
            // SAFETY: the CPU supports AVX2; the rest is forwarded from the caller.
            unsafe { gradients_avx2(kernel, h, domain, x, firsts, indices, gradients) };
            return;
        }
    }
    // SAFETY: forwarded from the caller.
    unsafe { gradients_flat(kernel, h, domain, x, firsts, indices, gradients) };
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
    gradients: &mut [[T; D]],
) where
    T: Real,
    K: Kernel<T, D>,
    B: Domain<T, D>,
{
    for ((g, &i), &j) in gradients.iter_mut().zip(firsts).zip(indices) {
        // SAFETY: the caller guarantees both indices are in bounds.
        let (xi, xj) = unsafe { (x.get_unchecked(i as usize), x.get_unchecked(j as usize)) };
        *g = gradient(kernel, domain.xij(xi, xj), h);
    }
}

/// [`gradients_flat`] compiled for AVX2.
///
/// # Safety
/// As [`gradients_flat`], and the CPU must support AVX2.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn gradients_avx2<T, const D: usize, K, B>(
    kernel: &K,
    h: T,
    domain: &B,
    x: &[[T; D]],
    firsts: &[u32],
    indices: &[u32],
    gradients: &mut [[T; D]],
) where
    T: Real,
    K: Kernel<T, D>,
    B: Domain<T, D>,
{
    // SAFETY: forwarded from the caller.
    unsafe { gradients_flat(kernel, h, domain, x, firsts, indices, gradients) }
}

/// [`gradients_flat`] compiled for AVX-512F.
///
/// # Safety
/// As [`gradients_flat`], and the CPU must support AVX-512F.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f")]
unsafe fn gradients_avx512<T, const D: usize, K, B>(
    kernel: &K,
    h: T,
    domain: &B,
    x: &[[T; D]],
    firsts: &[u32],
    indices: &[u32],
    gradients: &mut [[T; D]],
) where
    T: Real,
    K: Kernel<T, D>,
    B: Domain<T, D>,
{
    // SAFETY: forwarded from the caller.
    unsafe { gradients_flat(kernel, h, domain, x, firsts, indices, gradients) }
}

/// $\nabla_i W_{ij}$ from the separation `xij`: the one expression both the stored and
/// the evaluated-on-the-fly gradients use.
#[inline(always)]
pub(crate) fn gradient<T: Real, const D: usize, K: Kernel<T, D>>(
    kernel: &K,
    xij: [T; D],
    h: T,
) -> [T; D] {
    if D == 1 {
        // sqrt(x^2) == |x| exactly in IEEE arithmetic; the 1D gradient needs no division.
        let r = xij[0].abs();
        let dwdr = kernel.dw_dr(r, h);
        // `dW/dr(0) = 0`, so the sign of a zero separation does not matter.
        let mut g = [T::zero(); D];
        g[0] = dwdr * xij[0].signum();
        g
    } else {
        let rij = dot(&xij, &xij).sqrt();
        kernel.gradient(xij, rij, h)
    }
}
