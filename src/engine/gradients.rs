//! Where the pair loops take $\nabla_i W_{ij}$ from: the pair list's stored factors, or
//! the kernel evaluated in the loop, in open space or in the list's periodic box.

use crate::kernel::Kernel;
use crate::neighbor::{gradient, gradient_from_factor, Domain};
use crate::scalar::Real;

/// Binds `$g` to the gradient source of `$pairs` (stored, or evaluated in open space or
/// in the list's periodic box) and evaluates `$body` with it.
macro_rules! with_gradients {
    ($pairs:expr, $kernel:expr, $h:expr, $x:expr, $g:ident => $body:expr) => {{
        if let Some(domain) = $pairs.periodic_box() {
            with_gradients!(@in domain, $pairs, $kernel, $h, $x, $g => $body)
        } else {
            with_gradients!(@in &$crate::neighbor::Open, $pairs, $kernel, $h, $x, $g => $body)
        }
    }};
    (@in $domain:expr, $pairs:expr, $kernel:expr, $h:expr, $x:expr, $g:ident => $body:expr) => {{
        if $pairs.gradients_stored() {
            // `StoredGradients::pair` reads `factors[e]` unchecked for every pair `e`.
            debug_assert_eq!($pairs.factors().len(), $pairs.indices().len());
            let $g = &$crate::engine::gradients::StoredGradients {
                factors: $pairs.factors(),
                prefetch: core::mem::size_of_val($pairs.factors())
                    >= $crate::engine::gradients::PREFETCH_MIN_BYTES,
                domain: $domain,
                x: $x,
                firsts: $pairs.firsts(),
                indices: $pairs.indices(),
            };
            $body
        } else {
            let $g = &$crate::engine::gradients::LiveGradients {
                kernel: $kernel,
                h: $h,
                domain: $domain,
                x: $x,
                firsts: $pairs.firsts(),
                indices: $pairs.indices(),
            };
            $body
        }
    }};
}
pub(crate) use with_gradients;

/// How far ahead of its reads (in pairs) the row walk asks for the list's indices and
/// stored factors: about 4 KiB of factors in `f64`. Measured on 2D, 1e6 particles: 128,
/// 512 and 2048 within 3 % of each other.
pub(crate) const PREFETCH_PAIRS: usize = 512;

/// Stored factors of at least this many bytes are prefetched by the row walk (8 times
/// the 2 MiB L2 of the machine the figures come from). Below it the requests only cost
/// instructions (1D Table 1: +6 %), and on lists of a few MiB they measured slower (3D,
/// 3e4 particles, 8.7 MB: +3 % a step); above it they pay (2D 1e6, 80 MB: -13 %, 3D
/// 1e6: -13 %).
pub(crate) const PREFETCH_MIN_BYTES: usize = 16 << 20;

/// Asks the CPU to fetch the cache line holding `values[e]` (a hint: an index past the
/// end is never read, and a prefetch does not fault).
#[inline(always)]
pub(crate) fn prefetch_line<V>(values: &[V], e: usize) {
    #[cfg(target_arch = "x86_64")]
    {
        use core::arch::x86_64::{_mm_prefetch, _MM_HINT_T0};
        let address = values.as_ptr().wrapping_add(e) as *const i8;
        // SAFETY: `_mm_prefetch` needs SSE, which every x86-64 CPU has; a prefetch reads
        // nothing and never faults, whatever the address.
        unsafe { _mm_prefetch::<_MM_HINT_T0>(address) };
    }
    #[cfg(not(target_arch = "x86_64"))]
    let _ = (values, e);
}

/// Pairs whose gradients the loops evaluate together when they are not stored: the
/// kernel runs over a block as one (vectorised) loop, and the scatter then reads the
/// block from L1.
pub(crate) const BLOCK: usize = 256;

/// Where the pair loops take $\nabla_i W_{ij}$ from.
pub(crate) trait Gradients<T: Real, const D: usize>: Sync {
    /// Pairs per block.
    const BLOCK: usize;

    /// Whether the loops run in a copy compiled for AVX-512F or AVX2 (where the CPU has
    /// it): worth it when the gradients are evaluated in the loop (its kernel then
    /// vectorises 8 or 4 wide; AVX-512 measured 13-15 % faster than AVX2 on whole 3D
    /// steps).
    const AVX2: bool;

    /// The gradients of pairs `e0..e1` (`e1 - e0 <= Self::BLOCK`), from the list or
    /// written into `buf`.
    ///
    /// # Safety
    /// `e0..e1` lies within the pair list, whose indices are all below the number of
    /// positions.
    unsafe fn block<'s>(&'s self, e0: usize, e1: usize, buf: &'s mut Scratch<T, D>)
        -> &'s [[T; D]];

    /// The gradient of pair `e`, `(i, j)`, on its own: what the loops call per pair when
    /// `BLOCK == usize::MAX`.
    ///
    /// # Safety
    /// `e` lies within the pair list and `i`, `j` are below the number of positions.
    unsafe fn pair(&self, e: usize, i: usize, j: usize) -> [T; D];

    /// The separation `x_i - x_j` in the gradients' domain.
    ///
    /// # Safety
    /// `i` and `j` are below the number of positions.
    unsafe fn xij(&self, i: usize, j: usize) -> [T; D];

    /// Whether the row walk asks the CPU for the list's data ahead of its reads
    /// ([`prefetch`](Self::prefetch)); the default (gradients evaluated in the loop,
    /// which are compute-bound) does not.
    #[inline(always)]
    fn prefetches(&self) -> bool {
        false
    }

    /// Asks the CPU to fetch the stored factors of pairs `e..e + 16` into cache (the row
    /// walk fetches the indices itself); the walk calls it [`PREFETCH_PAIRS`] ahead of
    /// its reads when [`prefetches`](Self::prefetches). The default does nothing.
    #[inline(always)]
    fn prefetch(&self, e: usize) {
        let _ = e;
    }
}

/// The block buffer of [`LiveGradients`].
pub(crate) struct Scratch<T, const D: usize> {
    pub(crate) grad: [[T; D]; BLOCK],
}

impl<T: Real, const D: usize> Scratch<T, D> {
    pub(crate) fn new() -> Self {
        Self {
            grad: [[T::zero(); D]; BLOCK],
        }
    }
}

/// Gradients stored in the pair list, one scalar per pair
/// ([`PairList::factors`](crate::PairList::factors)), multiplied by the separation
/// recomputed from the positions and domain they were stored for.
pub(crate) struct StoredGradients<'a, T, const D: usize, B> {
    pub(crate) factors: &'a [T],
    /// Whether the factors are long enough to be read from memory, past the caches
    /// ([`PREFETCH_MIN_BYTES`]).
    pub(crate) prefetch: bool,
    pub(crate) domain: &'a B,
    pub(crate) x: &'a [[T; D]],
    pub(crate) firsts: &'a [u32],
    pub(crate) indices: &'a [u32],
}

impl<T: Real, const D: usize, B: Domain<T, D>> Gradients<T, D> for StoredGradients<'_, T, D, B> {
    // One flat loop, each gradient formed where it is used (scalar loads of `x_j`
    // beside `u_j` cost less than gathering them into a block).
    const BLOCK: usize = usize::MAX;
    // Measured: the scatter loops alone are a little slower in the AVX2 copy.
    const AVX2: bool = false;

    #[inline(always)]
    unsafe fn block<'s>(
        &'s self,
        e0: usize,
        e1: usize,
        buf: &'s mut Scratch<T, D>,
    ) -> &'s [[T; D]] {
        // The loops call `pair` instead (`BLOCK` is `usize::MAX`); this is the same
        // gradients, for a block of at most `super::BLOCK` pairs.
        let grad = &mut buf.grad[..e1 - e0];
        for (e, g) in (e0..e1).zip(grad.iter_mut()) {
            // SAFETY: the caller keeps `e0..e1` within the list and its indices in bounds.
            *g = unsafe {
                let (i, j) = (
                    *self.firsts.get_unchecked(e),
                    *self.indices.get_unchecked(e),
                );
                self.pair(e, i as usize, j as usize)
            };
        }
        grad
    }

    #[inline(always)]
    unsafe fn pair(&self, e: usize, i: usize, j: usize) -> [T; D] {
        // SAFETY: the caller keeps `e` within the list and `i`, `j` in bounds, and a list
        // that stores its gradients has one factor per pair (`PairList::build`).
        let factor = unsafe { *self.factors.get_unchecked(e) };
        if D == 1 {
            // The 1D factor is the gradient itself.
            return gradient_from_factor([T::zero(); D], factor);
        }
        let (xi, xj) = unsafe { (self.x.get_unchecked(i), self.x.get_unchecked(j)) };
        gradient_from_factor(self.domain.xij(xi, xj), factor)
    }

    #[inline(always)]
    unsafe fn xij(&self, i: usize, j: usize) -> [T; D] {
        // SAFETY: the caller keeps `i` and `j` in bounds.
        let (xi, xj) = unsafe { (self.x.get_unchecked(i), self.x.get_unchecked(j)) };
        self.domain.xij(xi, xj)
    }

    #[inline(always)]
    fn prefetches(&self) -> bool {
        self.prefetch
    }

    #[inline(always)]
    fn prefetch(&self, e: usize) {
        // 16 factors: two cache lines in `f64`, one in `f32`.
        prefetch_line(self.factors, e);
        if core::mem::size_of::<T>() > 4 {
            prefetch_line(self.factors, e + 8);
        }
    }
}

/// Gradients evaluated from the positions, in a domain.
pub(crate) struct LiveGradients<'a, T, const D: usize, K, B> {
    pub(crate) kernel: &'a K,
    pub(crate) h: T,
    pub(crate) domain: &'a B,
    pub(crate) x: &'a [[T; D]],
    pub(crate) firsts: &'a [u32],
    pub(crate) indices: &'a [u32],
}

impl<T: Real, const D: usize, K: Kernel<T, D>, B: Domain<T, D>> Gradients<T, D>
    for LiveGradients<'_, T, D, K, B>
{
    const BLOCK: usize = BLOCK;
    const AVX2: bool = true;

    #[inline(always)]
    unsafe fn block<'s>(
        &'s self,
        e0: usize,
        e1: usize,
        buf: &'s mut Scratch<T, D>,
    ) -> &'s [[T; D]] {
        let len = e1 - e0;
        // SAFETY: the caller keeps `e0..e1` within the list and its indices in bounds.
        let (firsts, indices) = unsafe {
            (
                self.firsts.get_unchecked(e0..e1),
                self.indices.get_unchecked(e0..e1),
            )
        };
        let grad = &mut buf.grad[..len];
        // One map over the block, gathers included: it vectorises as a whole (measured
        // faster than gathering the separations first).
        for ((g, &i), &j) in grad.iter_mut().zip(firsts).zip(indices) {
            // SAFETY: as above.
            let (xi, xj) = unsafe {
                (
                    self.x.get_unchecked(i as usize),
                    self.x.get_unchecked(j as usize),
                )
            };
            *g = gradient(self.kernel, self.domain.xij(xi, xj), self.h);
        }
        grad
    }

    #[inline(always)]
    unsafe fn pair(&self, _e: usize, i: usize, j: usize) -> [T; D] {
        // SAFETY: the caller keeps `i` and `j` in bounds.
        let (xi, xj) = unsafe { (self.x.get_unchecked(i), self.x.get_unchecked(j)) };
        gradient(self.kernel, self.domain.xij(xi, xj), self.h)
    }

    #[inline(always)]
    unsafe fn xij(&self, i: usize, j: usize) -> [T; D] {
        // SAFETY: the caller keeps `i` and `j` in bounds.
        let (xi, xj) = unsafe { (self.x.get_unchecked(i), self.x.get_unchecked(j)) };
        self.domain.xij(xi, xj)
    }
}
