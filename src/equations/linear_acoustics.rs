//! The paper's SPH form of the linearised acoustic equations, eqs (10)-(12).

use super::{AcousticEquations, PairContext};
use crate::error::{positive, Result};
use crate::kernel::Kernel;
use crate::neighbor::{gradient, gradient_from_factor, Domain, NeighborList, Open};
use crate::particles::{Particles, Role};
use crate::scalar::{dot, sub, Real};
use core::ops::Range;

/// Binds `$g` to the gradient source of `$pairs` (stored, or evaluated in open space or
/// in the list's periodic box) and evaluates `$body` with it.
macro_rules! with_gradients {
    ($pairs:expr, $kernel:expr, $h:expr, $x:expr, $g:ident => $body:expr) => {{
        if let Some(domain) = $pairs.periodic_box() {
            with_gradients!(@in domain, $pairs, $kernel, $h, $x, $g => $body)
        } else {
            with_gradients!(@in &Open, $pairs, $kernel, $h, $x, $g => $body)
        }
    }};
    (@in $domain:expr, $pairs:expr, $kernel:expr, $h:expr, $x:expr, $g:ident => $body:expr) => {{
        if $pairs.gradients_stored() {
            // `StoredGradients::pair` reads `factors[e]` unchecked for every pair `e`.
            debug_assert_eq!($pairs.factors().len(), $pairs.indices().len());
            let $g = &StoredGradients {
                factors: $pairs.factors(),
                prefetch: core::mem::size_of_val($pairs.factors()) >= PREFETCH_MIN_BYTES,
                domain: $domain,
                x: $x,
                firsts: $pairs.firsts(),
                indices: $pairs.indices(),
            };
            $body
        } else {
            let $g = &LiveGradients {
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

/// Which density factors the discrete equations keep.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Linearisation {
    /// The paper's eqs (10)-(11): densities `rho0 + drho` in the factors, and particles
    /// move with their velocity. The error then rises a little with the amplitude.
    #[default]
    Paper,
    /// Strictly linear: every density factor is `rho0` and particles stay at their
    /// initial positions, so the solution scales exactly with the amplitude.
    Strict,
}

/// Linearised acoustics in SPH form, with quiescent density `rho0` (kg/m^D) and sound
/// speed `c0` (m/s):
///
/// $$ \frac{d\,\delta\rho_i}{dt} = \rho_i \sum_j \frac{m_j}{\rho_j}\, \mathbf u_{ij}\cdot\nabla_i W_{ij}, \qquad
///    \frac{d\mathbf u_i}{dt} = -\sum_j m_j \left(\frac{p_i}{\rho_i^2} + \frac{p_j}{\rho_j^2}\right) \nabla_i W_{ij}, \qquad
///    p_i = c_0^2\, \delta\rho_i, $$
///
/// with $\rho_i = \rho_0 + \delta\rho_i$ ([`Linearisation::Paper`]) or $\rho_i = \rho_0$
/// ([`Linearisation::Strict`]). The momentum equation is antisymmetric in each pair, so
/// total momentum is conserved to round-off. The paper prints eq (11) without the minus
/// sign; the sign here is the physical one.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LinearAcoustics<T> {
    rho0: T,
    c0: T,
    linearisation: Linearisation,
}

impl<T: Real> LinearAcoustics<T> {
    /// The paper's form with `rho0` (kg/m^D) and `c0` (m/s), both finite and positive.
    pub fn new(rho0: T, c0: T) -> Result<Self> {
        positive("rho0", rho0.as_f64())?;
        positive("c0", c0.as_f64())?;
        Ok(Self {
            rho0,
            c0,
            linearisation: Linearisation::Paper,
        })
    }

    /// The same equations with another [`Linearisation`].
    pub fn with_linearisation(mut self, linearisation: Linearisation) -> Self {
        self.linearisation = linearisation;
        self
    }

    /// Quiescent density (kg/m^D).
    pub fn rho0(&self) -> T {
        self.rho0
    }

    /// Speed of sound (m/s).
    pub fn c0(&self) -> T {
        self.c0
    }

    /// The density factors in use.
    pub fn linearisation(&self) -> Linearisation {
        self.linearisation
    }

    /// The density `rho0 + drho` (paper) or `rho0` (strict) that the factors use.
    #[inline(always)]
    pub(crate) fn density(&self, drho: T) -> T {
        match self.linearisation {
            Linearisation::Paper => self.rho0 + drho,
            Linearisation::Strict => self.rho0,
        }
    }
}

/// Rates below this magnitude are returned as zero by the pair-based loops:
/// `T::min_positive_value() / T::epsilon()`, about `1.0e-292` for `f64` and `9.9e-32` for
/// `f32`.
///
/// Ahead of the wave the SPH precursor decays through the subnormal range, and every
/// arithmetic operation on a subnormal costs a microcode assist (about a hundred times a
/// normal one on current x86 cores): in the paper's base case that doubled the cost of
/// the rate loops. Flushing rates this small keeps every field either zero or normal
/// (`dt` times a flushed rate is still far above the subnormal range). The change to the
/// answer is below `1e-292` in absolute terms, nearly 300 orders of magnitude below
/// round-off on any acoustic field; the full-row methods do not flush.
#[inline(always)]
pub fn flush_threshold<T: Real>() -> T {
    T::min_positive_value() / T::epsilon()
}

/// Dot product that starts from the first product instead of adding it to zero (the
/// same value, except that `-0` stays `-0`; one dependent addition fewer per pair).
#[inline(always)]
fn dot_nonzero<T: Real, const D: usize>(a: &[T; D], b: &[T; D]) -> T {
    let mut sum = a[0] * b[0];
    for k in 1..D {
        sum = sum + a[k] * b[k];
    }
    sum
}

impl<T: Real, const D: usize> AcousticEquations<T, D> for LinearAcoustics<T> {
    #[inline(always)]
    fn pressure(&self, drho: T) -> T {
        self.c0 * self.c0 * drho
    }

    fn advects(&self) -> bool {
        self.linearisation == Linearisation::Paper
    }

    fn supports_periodic(&self) -> bool {
        true
    }

    fn density_rate<K: Kernel<T, D>>(
        &self,
        kernel: &K,
        h: T,
        particles: &Particles<T, D>,
        neighbors: &NeighborList,
        out: &mut [T],
    ) -> u64 {
        let (x, u, drho, mass, role) = (
            particles.x(),
            particles.u(),
            particles.drho(),
            particles.mass(),
            particles.role(),
        );
        let mut pairs = 0u64;
        for (i, out_i) in out.iter_mut().enumerate() {
            *out_i = T::zero();
            if role[i] != Role::Fluid {
                continue;
            }
            let mut sum = T::zero();
            let row = neighbors.neighbors(i);
            pairs += row.len() as u64;
            for &j in row {
                let j = j as usize;
                let xij = sub(&x[i], &x[j]);
                let rij = dot(&xij, &xij).sqrt();
                let grad = kernel.gradient(xij, rij, h);
                let uij = sub(&u[i], &u[j]);
                sum = sum + mass[j] / self.density(drho[j]) * dot(&uij, &grad);
            }
            *out_i = self.density(drho[i]) * sum;
        }
        pairs
    }

    fn velocity_rate<K: Kernel<T, D>>(
        &self,
        kernel: &K,
        h: T,
        particles: &Particles<T, D>,
        neighbors: &NeighborList,
        out: &mut [[T; D]],
    ) -> u64 {
        let (x, drho, mass, role) = (
            particles.x(),
            particles.drho(),
            particles.mass(),
            particles.role(),
        );
        let p_over_rho2 = |k: usize| {
            let rho = self.density(drho[k]);
            AcousticEquations::<T, D>::pressure(self, drho[k]) / (rho * rho)
        };
        let mut pairs = 0u64;
        for (i, out_i) in out.iter_mut().enumerate() {
            *out_i = [T::zero(); D];
            if role[i] != Role::Fluid {
                continue;
            }
            let pi = p_over_rho2(i);
            let row = neighbors.neighbors(i);
            pairs += row.len() as u64;
            for &j in row {
                let j = j as usize;
                let xij = sub(&x[i], &x[j]);
                let rij = dot(&xij, &xij).sqrt();
                let grad = kernel.gradient(xij, rij, h);
                let factor = mass[j] * (pi + p_over_rho2(j));
                for k in 0..D {
                    out_i[k] = out_i[k] - factor * grad[k];
                }
            }
        }
        pairs
    }

    /// Once per pair: with $s_{ij} = \mathbf u_{ij} \cdot \nabla_i W_{ij} = s_{ji}$, row `i`
    /// gains $(m_j/\rho_j) s_{ij}$ and row `j` gains $(m_i/\rho_i) s_{ij}$. Rows receive
    /// their terms in ascending `j`, as in the full-row loop, so the sums round the same
    /// way. The gradients come from the pair list, or are evaluated here when the list
    /// does not store them ([`GradientStorage`](crate::GradientStorage)): the same
    /// values either way.
    fn density_rate_pairs<K: Kernel<T, D>>(
        &self,
        context: &PairContext<'_, T, D, K>,
        particles: &Particles<T, D>,
        scratch: &mut Vec<T>,
        out: &mut [T],
    ) -> u64 {
        let (x, u, drho, mass, role) = (
            particles.x(),
            particles.u(),
            particles.drho(),
            particles.mass(),
            particles.role(),
        );
        let n = particles.len();
        let out = &mut out[..n];
        let pairs = context.pairs;
        assert_eq!(pairs.len(), n, "pair list and particles disagree");
        let (kernel, h) = (context.kernel, context.h);
        let in_parallel = use_parallel(pairs.pair_count());
        per_particle(scratch, mass, drho, in_parallel, |m, drho| {
            m / self.density(drho)
        });
        #[cfg(feature = "parallel")]
        if in_parallel {
            with_gradients!(pairs, kernel, h, x, g => {
                parallel::density_rate(self, g, particles, pairs, scratch, out)
            });
            return pairs.fluid_entries();
        }
        let volume = &scratch[..n];
        out.fill(T::zero());
        // SAFETY: `PairList::build` guarantees every stored index is `< pairs.len() == n`,
        // the length of `x`, `u`, `volume` and `out`; the offsets end at `indices.len()`.
        with_gradients!(pairs, kernel, h, x, g => unsafe {
            density_dispatch(g, pairs.offsets(), pairs.indices(), u, volume, 0..n, out)
        });
        let tiny = flush_threshold::<T>();
        for k in 0..n {
            let rate = self.density(drho[k]) * out[k];
            out[k] = if role[k] == Role::Fluid && rate.abs() >= tiny {
                rate
            } else {
                T::zero()
            };
        }
        pairs.fluid_entries()
    }

    /// Once per pair: the force factor $m_j (p_i/\rho_i^2 + p_j/\rho_j^2)$ acts along
    /// $-\nabla_i W_{ij}$ on `i` and along $+\nabla_i W_{ij}$ on `j`.
    fn velocity_rate_pairs<K: Kernel<T, D>>(
        &self,
        context: &PairContext<'_, T, D, K>,
        particles: &Particles<T, D>,
        scratch: &mut Vec<T>,
        out: &mut [[T; D]],
    ) -> u64 {
        let (x, drho, mass, role) = (
            particles.x(),
            particles.drho(),
            particles.mass(),
            particles.role(),
        );
        let n = particles.len();
        let out = &mut out[..n];
        let pairs = context.pairs;
        assert_eq!(pairs.len(), n, "pair list and particles disagree");
        let (kernel, h) = (context.kernel, context.h);
        let in_parallel = use_parallel(pairs.pair_count());
        // p_k / rho_k^2 of every particle (`drho` twice: the map takes two inputs).
        per_particle(scratch, drho, drho, in_parallel, |drho, _| {
            let rho = self.density(drho);
            AcousticEquations::<T, D>::pressure(self, drho) / (rho * rho)
        });
        #[cfg(feature = "parallel")]
        if in_parallel {
            with_gradients!(pairs, kernel, h, x, g => {
                parallel::velocity_rate(g, particles, pairs, scratch, out)
            });
            return pairs.fluid_entries();
        }
        let p_over_rho2 = &scratch[..n];
        out.fill([T::zero(); D]);
        // SAFETY: as in `density_rate_pairs`; `mass` has `n` entries too.
        with_gradients!(pairs, kernel, h, x, g => unsafe {
            velocity_dispatch(g, pairs.offsets(), pairs.indices(), p_over_rho2, mass, 0..n, out)
        });
        let tiny = flush_threshold::<T>();
        for k in 0..n {
            if role[k] != Role::Fluid {
                out[k] = [T::zero(); D];
            } else {
                for v in out[k].iter_mut() {
                    if v.abs() < tiny {
                        *v = T::zero();
                    }
                }
            }
        }
        pairs.fluid_entries()
    }
}

/// `scratch[k] = f(a[k], b[k])` for every particle, as one map over the slices that
/// vectorises; in parallel chunks with `in_parallel` (`parallel` feature). Bitwise the
/// same either way.
fn per_particle<T: Real>(
    scratch: &mut Vec<T>,
    a: &[T],
    b: &[T],
    in_parallel: bool,
    f: impl Fn(T, T) -> T + Sync,
) {
    // Only new entries are written here: the map overwrites every one.
    scratch.resize(a.len(), T::zero());
    let map = |out: &mut [T], a: &[T], b: &[T]| {
        for ((out, &a), &b) in out.iter_mut().zip(a).zip(b) {
            *out = f(a, b);
        }
    };
    #[cfg(feature = "parallel")]
    if in_parallel {
        use rayon::prelude::*;
        const CHUNK: usize = 4096;
        scratch
            .par_chunks_mut(CHUNK)
            .zip(a.par_chunks(CHUNK))
            .zip(b.par_chunks(CHUNK))
            .for_each(|((out, a), b)| map(out, a, b));
        return;
    }
    let _ = in_parallel;
    map(&mut scratch[..], a, b);
}

/// How far ahead of its reads (in pairs) the row walk asks for the list's indices and
/// stored factors: about 4 KiB of factors in `f64`. Measured on 2D, 1e6 particles: 128,
/// 512 and 2048 within 3 % of each other.
const PREFETCH_PAIRS: usize = 512;

/// Stored factors of at least this many bytes are prefetched by the row walk (8 times
/// the 2 MiB L2 of the machine the figures come from). Below it the requests only cost
/// instructions (1D Table 1: +6 %), and on lists of a few MiB they measured slower (3D,
/// 3e4 particles, 8.7 MB: +3 % a step); above it they pay (2D 1e6, 80 MB: -13 %, 3D
/// 1e6: -13 %).
const PREFETCH_MIN_BYTES: usize = 16 << 20;

/// Asks the CPU to fetch the cache line holding `values[e]` (a hint: an index past the
/// end is never read, and a prefetch does not fault).
#[inline(always)]
fn prefetch_line<V>(values: &[V], e: usize) {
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
const BLOCK: usize = 256;

/// Where the pair loops take $\nabla_i W_{ij}$ from.
trait Gradients<T: Real, const D: usize>: Sync {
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
struct Scratch<T, const D: usize> {
    grad: [[T; D]; BLOCK],
}

impl<T: Real, const D: usize> Scratch<T, D> {
    fn new() -> Self {
        Self {
            grad: [[T::zero(); D]; BLOCK],
        }
    }
}

/// Gradients stored in the pair list, one scalar per pair
/// ([`PairList::factors`](crate::PairList::factors)), multiplied by the separation
/// recomputed from the positions and domain they were stored for.
struct StoredGradients<'a, T, const D: usize, B> {
    factors: &'a [T],
    /// Whether the factors are long enough to be read from memory, past the caches
    /// ([`PREFETCH_MIN_BYTES`]).
    prefetch: bool,
    domain: &'a B,
    x: &'a [[T; D]],
    firsts: &'a [u32],
    indices: &'a [u32],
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
struct LiveGradients<'a, T, const D: usize, K, B> {
    kernel: &'a K,
    h: T,
    domain: &'a B,
    x: &'a [[T; D]],
    firsts: &'a [u32],
    indices: &'a [u32],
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
}

/// The walk over the rows `rows` that both scatters share, into a window: `out[0]` is
/// row `rows.start`, so row `k` is `out[k - rows.start]`. For each non-empty row `i` it
/// takes the row's own values from `row(i)`, starts the row's sum from row `i`'s entry,
/// calls `pair(entry of row j, &values, &mut sum, j, grad)` for each of its pairs in
/// order, and writes the sum back. Stored gradients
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
unsafe fn scatter_rows<T, const D: usize, G, V, R>(
    g: &G,
    offsets: &[usize],
    indices: &[u32],
    rows: Range<usize>,
    out: &mut [V],
    row: impl Fn(usize) -> R,
    pair: impl Fn(&mut V, &R, &mut V, usize, &[T; D]),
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
            let values = row(i);
            let mut sum = unsafe { *out_row(i) };
            while e < end {
                let j = unsafe { *indices.get_unchecked(e) as usize };
                let grad = unsafe { g.pair(e, i, j) };
                pair(unsafe { &mut *out_row(j) }, &values, &mut sum, j, &grad);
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
        let values = row(i);
        let mut sum = unsafe { *out_row(i) };
        while e < end {
            if e == e1 {
                e0 = e;
                e1 = total.min(e0.saturating_add(G::BLOCK));
                grads = unsafe { g.block(e0, e1, &mut buf) };
            }
            let stop = end.min(e1);
            while e < stop {
                let j = unsafe { *indices.get_unchecked(e) as usize };
                pair(unsafe { &mut *out_row(j) }, &values, &mut sum, j, unsafe {
                    grads.get_unchecked(e - e0)
                });
                e += 1;
            }
        }
        unsafe { *out_row(i) = sum };
    }
}

/// Rows `rows` of the density scatter, `out[i] += sum_j v_j s_ij` and `out[j] += v_i
/// s_ij`, into a window: `out[0]` is row `rows.start`. The serial loop is the window of
/// every row; a parallel block is the window of its own rows and the next block's.
///
/// # Safety
/// Every index in `indices` is `< u.len()`, which is also the length of `volume` and of
/// the positions of `g`; `offsets` has an entry for `rows.end` and ends at most at
/// `indices.len()`; every row `i` of `rows` and every `j` it names satisfy `i -
/// rows.start < out.len()` and `j - rows.start < out.len()`.
#[inline(always)]
unsafe fn density_scatter<T: Real, const D: usize, G: Gradients<T, D>>(
    g: &G,
    offsets: &[usize],
    indices: &[u32],
    u: &[[T; D]],
    volume: &[T],
    rows: Range<usize>,
    out: &mut [T],
) {
    // SAFETY: (all in this function) as the function's contract, which covers
    // `scatter_rows`'s.
    unsafe {
        scatter_rows(
            g,
            offsets,
            indices,
            rows,
            out,
            |i| (*u.get_unchecked(i), *volume.get_unchecked(i)),
            // One pair: `s_ij` into row `i`'s sum and into `out[j]`.
            |out_j, (ui, vi), sum_i, j, grad| {
                let (uj, vj) = (u.get_unchecked(j), *volume.get_unchecked(j));
                let s = dot_nonzero(&sub(ui, uj), grad);
                *sum_i = *sum_i + vj * s;
                *out_j = *out_j + *vi * s;
            },
        )
    }
}

/// Rows `rows` of the velocity scatter, `out[i] -= m_j (P_i + P_j) grad` and `out[j] +=
/// m_i (P_j + P_i) grad` with `P = p / rho^2`, into a window as in [`density_scatter`].
///
/// # Safety
/// As [`density_scatter`], with `p_over_rho2` and `mass` in place of `u` and `volume`.
#[inline(always)]
unsafe fn velocity_scatter<T: Real, const D: usize, G: Gradients<T, D>>(
    g: &G,
    offsets: &[usize],
    indices: &[u32],
    p_over_rho2: &[T],
    mass: &[T],
    rows: Range<usize>,
    out: &mut [[T; D]],
) {
    // SAFETY: as in `density_scatter`.
    unsafe {
        scatter_rows(
            g,
            offsets,
            indices,
            rows,
            out,
            |i| (*p_over_rho2.get_unchecked(i), *mass.get_unchecked(i)),
            // One pair: the force on `i` into its sum, the reaction into `out[j]`.
            |out_j, (pi, mi), acc_i, j, grad| {
                let (pj, mj) = (*p_over_rho2.get_unchecked(j), *mass.get_unchecked(j));
                let factor_i = mj * (*pi + pj);
                let factor_j = *mi * (pj + *pi);
                for k in 0..D {
                    acc_i[k] = acc_i[k] - factor_i * grad[k];
                    out_j[k] = out_j[k] + factor_j * grad[k];
                }
            },
        )
    }
}

target_copies! {
    /// [`density_scatter`] through the fastest copy the CPU runs (where the gradient
    /// source asks for it, `Gradients::AVX2`).
    ///
    /// # Safety
    /// As [`density_scatter`].
    #[inline(never)]
    fn density_dispatch[T: Real, const D: usize, G: Gradients<T, D>](
        g: &G,
        offsets: &[usize],
        indices: &[u32],
        u: &[[T; D]],
        volume: &[T],
        rows: Range<usize>,
        out: &mut [T],
    ) where [] if G::AVX2 => density_scatter
}

target_copies! {
    /// [`velocity_scatter`] through the fastest copy the CPU runs (where the gradient
    /// source asks for it).
    ///
    /// # Safety
    /// As [`velocity_scatter`].
    #[inline(never)]
    fn velocity_dispatch[T: Real, const D: usize, G: Gradients<T, D>](
        g: &G,
        offsets: &[usize],
        indices: &[u32],
        p_over_rho2: &[T],
        mass: &[T],
        rows: Range<usize>,
        out: &mut [[T; D]],
    ) where [] if G::AVX2 => velocity_scatter
}

#[cfg(all(test, feature = "parallel"))]
thread_local! {
    /// Lets a test run the serial loops on a large list, to compare them.
    static FORCE_SERIAL: core::cell::Cell<bool> = const { core::cell::Cell::new(false) };
}

/// Whether a pair list of this length goes to the parallel loops (never without the
/// `parallel` feature).
#[inline]
fn use_parallel(pair_count: usize) -> bool {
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

/// The pair-based rates in parallel over fixed blocks of rows.
///
/// The rows are cut into blocks of [`PairList::block_rows`] (a property of the list,
/// not of the thread count), wide enough that a block's pairs reach only into itself
/// and the next block. The even blocks run first, in parallel, each with the serial
/// scatter loop writing straight into its own rows and the next block's (two even
/// blocks never share a row); then the odd blocks, likewise. Every row receives its
/// terms in the same order whatever the number of threads, so the rates are bitwise
/// independent of it. Rows of odd blocks sum in the serial loop's order; rows of even
/// blocks add the block before them last, so they differ from the serial loop by
/// round-off.
#[cfg(feature = "parallel")]
mod parallel {
    use super::{density_dispatch, flush_threshold, velocity_dispatch, Gradients, LinearAcoustics};
    use crate::neighbor::PairList;
    use crate::particles::{Particles, Role};
    use crate::scalar::Real;
    use rayon::prelude::*;

    /// Runs `scatter(rows, window)` on every block of `b` rows of `out`, even blocks
    /// first, then odd ones; `window` is `out` from the block's first row on, two
    /// blocks long (shorter at the end). An even block zeroes its window first (no
    /// earlier block writes there); `finalize(first_row, rows)` then runs once on every
    /// row as soon as its sum is complete: on block 0 after its scatter, and on an odd
    /// block's whole window after its scatter (its rows and the next block's have
    /// received every term then). Two parallel regions in all.
    fn even_then_odd<V: Send + Sync + Copy>(
        out: &mut [V],
        b: usize,
        zero: V,
        scatter: impl Fn(core::ops::Range<usize>, &mut [V]) + Sync,
        finalize: impl Fn(usize, &mut [V]) + Sync,
    ) {
        let n = out.len();
        out.par_chunks_mut(2 * b)
            .enumerate()
            .for_each(|(c, window)| {
                let r0 = 2 * c * b;
                window.fill(zero);
                scatter(r0..(r0 + b).min(n), window);
                if c == 0 {
                    let own = b.min(window.len());
                    finalize(0, &mut window[..own]);
                }
            });
        let first = b.min(n);
        out[first..]
            .par_chunks_mut(2 * b)
            .enumerate()
            .for_each(|(c, window)| {
                let r0 = first + 2 * c * b;
                scatter(r0..(r0 + b).min(n), window);
                finalize(r0, window);
            });
    }

    pub(super) fn density_rate<T: Real, const D: usize, G: Gradients<T, D>>(
        eq: &LinearAcoustics<T>,
        g: &G,
        particles: &Particles<T, D>,
        pairs: &PairList<T, D>,
        volume: &[T],
        out: &mut [T],
    ) {
        let (u, drho, role) = (particles.u(), particles.drho(), particles.role());
        let (offsets, indices) = (pairs.offsets(), pairs.indices());
        let tiny = flush_threshold::<T>();
        even_then_odd(
            out,
            pairs.block_rows(),
            T::zero(),
            |rows, window| {
                // SAFETY: `PairList::build` keeps every index `< n`, the length of the
                // positions of `g`, of `u` and of `volume`; a pair `(i, j)` of a block's
                // rows has `j - i < b`, so `j` lies in the window of two blocks.
                unsafe { density_dispatch(g, offsets, indices, u, volume, rows, window) }
            },
            |r0, rows| {
                for (k, out_k) in (r0..).zip(rows.iter_mut()) {
                    let rate = eq.density(drho[k]) * *out_k;
                    *out_k = if role[k] == Role::Fluid && rate.abs() >= tiny {
                        rate
                    } else {
                        T::zero()
                    };
                }
            },
        );
    }

    pub(super) fn velocity_rate<T: Real, const D: usize, G: Gradients<T, D>>(
        g: &G,
        particles: &Particles<T, D>,
        pairs: &PairList<T, D>,
        p_over_rho2: &[T],
        out: &mut [[T; D]],
    ) {
        let (mass, role) = (particles.mass(), particles.role());
        let (offsets, indices) = (pairs.offsets(), pairs.indices());
        let tiny = flush_threshold::<T>();
        even_then_odd(
            out,
            pairs.block_rows(),
            [T::zero(); D],
            |rows, window| {
                // SAFETY: as in `density_rate`, for `p_over_rho2` and `mass`.
                unsafe { velocity_dispatch(g, offsets, indices, p_over_rho2, mass, rows, window) }
            },
            |r0, rows| {
                for (k, out_k) in (r0..).zip(rows.iter_mut()) {
                    if role[k] != Role::Fluid {
                        *out_k = [T::zero(); D];
                        continue;
                    }
                    for v in out_k.iter_mut() {
                        if v.abs() < tiny {
                            *v = T::zero();
                        }
                    }
                }
            },
        );
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::kernel::CubicSpline;
    use crate::neighbor::{AllPairs, NeighborSearch, Open, PairList};

    /// The prefetching row walk (taken for lists of at least `PREFETCH_MIN_BYTES` of
    /// factors) gives bitwise the rates of the plain one, prefetches past the list's end
    /// included.
    #[test]
    fn prefetching_walk_gives_bitwise_the_same_rates() {
        fn check<const D: usize>() {
            let h = 0.12;
            let particles = scene::<D>(300, 7 + D as u64);
            let mut full = NeighborList::new();
            crate::neighbor::AllPairs.find(particles.x(), 2.0 * h, &mut full);
            let mut pairs = PairList::<f64, D>::new();
            pairs.build(&full, particles.role());
            pairs.update_gradients(&CubicSpline, h, &Open, particles.x());
            assert!(pairs.gradients_stored() && pairs.pair_count() > 1000);
            let n = particles.len();
            let volume: Vec<f64> = particles.mass().to_vec();
            let rates = |prefetch: bool| {
                let g = StoredGradients {
                    factors: pairs.factors(),
                    prefetch,
                    domain: &Open,
                    x: particles.x(),
                    firsts: pairs.firsts(),
                    indices: pairs.indices(),
                };
                let (mut density, mut velocity) = (vec![0.0; n], vec![[0.0; D]; n]);
                // SAFETY: the list was built for these `n` particles.
                unsafe {
                    density_dispatch(
                        &g,
                        pairs.offsets(),
                        pairs.indices(),
                        particles.u(),
                        &volume,
                        0..n,
                        &mut density,
                    );
                    velocity_dispatch(
                        &g,
                        pairs.offsets(),
                        pairs.indices(),
                        &volume,
                        particles.mass(),
                        0..n,
                        &mut velocity,
                    );
                }
                let bits: Vec<u64> = density
                    .iter()
                    .chain(velocity.iter().flatten())
                    .map(|v| v.to_bits())
                    .collect();
                assert!(density.iter().any(|&v| v != 0.0));
                bits
            };
            assert_eq!(rates(true), rates(false));
        }
        check::<1>();
        check::<2>();
        check::<3>();
    }

    /// A deterministic scatter of particles in `[0, 1)^D` with mixed roles and fields.
    fn scene<const D: usize>(n: usize, seed: u64) -> Particles<f64, D> {
        let mut state = seed;
        let mut next = || {
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (state >> 11) as f64 / (1u64 << 53) as f64
        };
        let x: Vec<[f64; D]> = (0..n).map(|_| core::array::from_fn(|_| next())).collect();
        let u: Vec<[f64; D]> = (0..n)
            .map(|_| core::array::from_fn(|_| next() - 0.5))
            .collect();
        let drho = (0..n).map(|_| 0.01 * (next() - 0.5)).collect();
        let mass = (0..n).map(|_| 0.5 + next()).collect();
        let role = (0..n)
            .map(|_| {
                if next() < 0.3 {
                    Role::Driven
                } else {
                    Role::Fluid
                }
            })
            .collect();
        Particles::new(x, u, drho, mass, role).unwrap()
    }

    fn pair_rates_match_full_rows<const D: usize>(linearisation: Linearisation) {
        let eq = LinearAcoustics::new(1.2, 340.0)
            .unwrap()
            .with_linearisation(linearisation);
        let particles = scene::<D>(300, 7 + D as u64);
        let h = 0.12;
        let mut full = NeighborList::new();
        AllPairs.find(particles.x(), 2.1 * h, &mut full);
        let mut pairs = PairList::new();
        pairs.build(&full, particles.role());
        pairs.update_gradients(&CubicSpline, h, &Open, particles.x());
        let context = PairContext {
            kernel: &CubicSpline,
            h,
            neighbors: &full,
            pairs: &pairs,
        };
        let n = particles.len();
        let mut scratch = Vec::new();
        let (mut a, mut b) = (vec![0.0; n], vec![1.0; n]);
        let count_a = eq.density_rate(&CubicSpline, h, &particles, &full, &mut a);
        let count_b = eq.density_rate_pairs(&context, &particles, &mut scratch, &mut b);
        assert_eq!(count_a, count_b);
        let scale = a.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
        assert!(scale > 0.0);
        for i in 0..n {
            assert!(
                (a[i] - b[i]).abs() <= 1e-13 * scale,
                "drho rate {i}: {} vs {}",
                a[i],
                b[i]
            );
        }
        let (mut a, mut b) = (vec![[0.0; D]; n], vec![[1.0; D]; n]);
        let count_a = eq.velocity_rate(&CubicSpline, h, &particles, &full, &mut a);
        let count_b = eq.velocity_rate_pairs(&context, &particles, &mut scratch, &mut b);
        assert_eq!(count_a, count_b);
        let scale = a.iter().flatten().fold(0.0_f64, |m, v| m.max(v.abs()));
        assert!(scale > 0.0);
        for i in 0..n {
            for k in 0..D {
                assert!(
                    (a[i][k] - b[i][k]).abs() <= 1e-13 * scale,
                    "u rate {i}: {:?} vs {:?}",
                    a[i],
                    b[i]
                );
            }
            if particles.role()[i] == Role::Driven {
                assert_eq!(b[i], [0.0; D]);
            }
        }
    }

    /// The parallel pair loops give bitwise the same rates on 1, 2 and 3 threads, and
    /// agree with the serial loop and the full rows to round-off. The list is long
    /// enough for the parallel path.
    #[cfg(feature = "parallel")]
    #[test]
    fn parallel_rates_are_bitwise_independent_of_the_thread_count() {
        use crate::neighbor::{CellList, GradientStorage};
        let eq = LinearAcoustics::new(1.2, 340.0).unwrap();
        // A jittered lattice in row order (the parallel blocks need a spatial order).
        let random = scene::<2>(12_100, 3);
        let side = 110;
        let x = (0..side * side)
            .map(|m| {
                let jitter = random.x()[m];
                [
                    ((m % side) as f64 + 0.3 * jitter[0]) / side as f64,
                    ((m / side) as f64 + 0.3 * jitter[1]) / side as f64,
                ]
            })
            .collect();
        let particles = Particles::new(
            x,
            random.u().to_vec(),
            random.drho().to_vec(),
            random.mass().to_vec(),
            random.role().to_vec(),
        )
        .unwrap();
        let h = 1.3 / side as f64;
        let mut full = NeighborList::new();
        CellList::new().find(particles.x(), 2.1 * h, &mut full);
        let mut pairs = PairList::new();
        pairs.build(&full, particles.role());
        assert!(pairs.pair_count() >= crate::neighbor::PARALLEL_MIN_PAIRS);
        let n = particles.len();
        let run_with = |threads: usize, serial: bool, storage| {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap();
            pool.install(|| {
                FORCE_SERIAL.with(|f| f.set(serial));
                let mut pairs = pairs.clone();
                pairs.set_storage(storage);
                pairs.build(&full, particles.role());
                pairs.update_gradients(&CubicSpline, h, &Open, particles.x());
                let context = PairContext {
                    kernel: &CubicSpline,
                    h,
                    neighbors: &full,
                    pairs: &pairs,
                };
                let mut scratch = Vec::new();
                let (mut a, mut b) = (vec![0.0; n], vec![[0.0; 2]; n]);
                eq.density_rate_pairs(&context, &particles, &mut scratch, &mut a);
                eq.velocity_rate_pairs(&context, &particles, &mut scratch, &mut b);
                FORCE_SERIAL.with(|f| f.set(false));
                (a, b, pairs.factors().to_vec())
            })
        };
        let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        let bits2 = |v: &[[f64; 2]]| v.iter().flatten().map(|x| x.to_bits()).collect::<Vec<_>>();
        let run = |threads, serial| run_with(threads, serial, GradientStorage::Stored);
        let serial = run(1, true);
        let one = run(1, false);
        // Gradients evaluated in the loops: the same bits, serial and on any thread count.
        for threads in [1, 2, 3] {
            let fly = run_with(threads, false, GradientStorage::OnTheFly);
            assert_eq!(bits(&one.0), bits(&fly.0));
            assert_eq!(bits2(&one.1), bits2(&fly.1));
        }
        let fly = run_with(1, true, GradientStorage::OnTheFly);
        assert_eq!(bits(&serial.0), bits(&fly.0));
        assert_eq!(bits2(&serial.1), bits2(&fly.1));
        assert!(pairs.block_rows() * 2 < n, "several blocks");
        for threads in [2, 3] {
            let parallel = run(threads, false);
            assert_eq!(bits(&one.0), bits(&parallel.0));
            assert_eq!(bits2(&one.1), bits2(&parallel.1));
            assert_eq!(one.2, parallel.2);
        }
        assert_eq!(serial.2, one.2, "gradients are a map: bitwise serial");
        let scale = serial.0.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
        assert!(serial
            .0
            .iter()
            .zip(&one.0)
            .all(|(a, b)| (a - b).abs() <= 1e-13 * scale));
        let scale = serial
            .1
            .iter()
            .flatten()
            .fold(0.0_f64, |m, v| m.max(v.abs()));
        assert!(serial
            .1
            .iter()
            .flatten()
            .zip(one.1.iter().flatten())
            .all(|(a, b)| (a - b).abs() <= 1e-13 * scale));
        let mut reference = vec![0.0; n];
        eq.density_rate(&CubicSpline, h, &particles, &full, &mut reference);
        let scale = reference.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
        assert!(reference
            .iter()
            .zip(&serial.0)
            .all(|(a, b)| (a - b).abs() <= 1e-13 * scale));
    }

    /// Rates from `storage` at positions `particles.x()` in `domain`.
    fn pair_rates<const D: usize, B: crate::neighbor::Domain<f64, D>>(
        storage: crate::neighbor::GradientStorage,
        particles: &Particles<f64, D>,
        full: &NeighborList,
        h: f64,
        domain: &B,
    ) -> (Vec<u64>, Vec<u64>, bool) {
        let eq = LinearAcoustics::new(1.2, 340.0).unwrap();
        let mut pairs = PairList::with_storage(storage);
        pairs.build(full, particles.role());
        pairs.update_gradients(&CubicSpline, h, domain, particles.x());
        let context = PairContext {
            kernel: &CubicSpline,
            h,
            neighbors: full,
            pairs: &pairs,
        };
        let n = particles.len();
        let mut scratch = Vec::new();
        let (mut a, mut b) = (vec![0.0; n], vec![[0.0; D]; n]);
        eq.density_rate_pairs(&context, particles, &mut scratch, &mut a);
        eq.velocity_rate_pairs(&context, particles, &mut scratch, &mut b);
        assert!(a.iter().any(|&v| v != 0.0));
        (
            a.iter().map(|v| v.to_bits()).collect(),
            b.iter().flatten().map(|v| v.to_bits()).collect(),
            pairs.gradients_stored(),
        )
    }

    /// Gradients evaluated in the rate loops give bitwise the rates of stored ones, in
    /// open space and in a periodic box, with rows shorter and longer than a block.
    fn on_the_fly_equals_stored<const D: usize>(n: usize, h: f64) {
        use crate::neighbor::{GradientStorage, PeriodicBox};
        let particles = scene::<D>(n, 11 + D as u64);
        let mut full = NeighborList::new();
        AllPairs.find(particles.x(), 2.1 * h, &mut full);
        let stored = pair_rates(GradientStorage::Stored, &particles, &full, h, &Open);
        let fly = pair_rates(GradientStorage::OnTheFly, &particles, &full, h, &Open);
        assert!(stored.2 && !fly.2);
        assert_eq!(stored.0, fly.0, "density rate, open, D = {D}");
        assert_eq!(stored.1, fly.1, "velocity rate, open, D = {D}");
        let ring = PeriodicBox::new([0.0; D], [1.0; D], [true; D]).unwrap();
        AllPairs.find_in(&ring, particles.x(), 2.1 * h, &mut full);
        let stored = pair_rates(GradientStorage::Stored, &particles, &full, h, &ring);
        let fly = pair_rates(GradientStorage::OnTheFly, &particles, &full, h, &ring);
        let open = pair_rates(GradientStorage::OnTheFly, &particles, &full, h, &Open);
        assert_eq!(stored.0, fly.0, "density rate, periodic, D = {D}");
        assert_eq!(stored.1, fly.1, "velocity rate, periodic, D = {D}");
        assert_ne!(open.0, fly.0, "the box is used");
    }

    #[test]
    fn gradients_on_the_fly_give_bitwise_the_stored_rates() {
        // 1D: half rows of ~380 pairs, longer than a block of 256.
        on_the_fly_equals_stored::<1>(3000, 0.1);
        on_the_fly_equals_stored::<1>(300, 0.01);
        on_the_fly_equals_stored::<2>(400, 0.05);
        on_the_fly_equals_stored::<3>(400, 0.1);
    }

    /// In f32 too, evaluated gradients give the stored ones' rates bit for bit.
    #[test]
    fn gradients_on_the_fly_in_f32() {
        use crate::neighbor::GradientStorage;
        let wide = scene::<3>(500, 21);
        let f = |v: f64| v as f32;
        let particles = Particles::<f32, 3>::new(
            wide.x().iter().map(|x| x.map(f)).collect(),
            wide.u().iter().map(|u| u.map(f)).collect(),
            wide.drho().iter().map(|&d| f(d)).collect(),
            wide.mass().iter().map(|&m| f(m)).collect(),
            wide.role().to_vec(),
        )
        .unwrap();
        let (eq, h) = (LinearAcoustics::new(1.2_f32, 340.0).unwrap(), 0.08_f32);
        let mut full = NeighborList::new();
        AllPairs.find(particles.x(), 2.1 * h, &mut full);
        let rates = |storage| {
            let mut pairs = PairList::with_storage(storage);
            pairs.build(&full, particles.role());
            pairs.update_gradients(&CubicSpline, h, &Open, particles.x());
            let context = PairContext {
                kernel: &CubicSpline,
                h,
                neighbors: &full,
                pairs: &pairs,
            };
            let n = particles.len();
            let (mut a, mut b) = (vec![0.0_f32; n], vec![[0.0_f32; 3]; n]);
            eq.density_rate_pairs(&context, &particles, &mut Vec::new(), &mut a);
            eq.velocity_rate_pairs(&context, &particles, &mut Vec::new(), &mut b);
            let bits: Vec<u32> = a
                .iter()
                .chain(b.iter().flatten())
                .map(|v| v.to_bits())
                .collect();
            bits
        };
        let stored = rates(GradientStorage::Stored);
        assert!(stored.iter().any(|&b| b != 0));
        assert_eq!(stored, rates(GradientStorage::OnTheFly));
    }

    #[test]
    fn auto_storage_keeps_small_lists_and_evaluates_large_ones() {
        use crate::neighbor::{GradientStorage, AUTO_STORED_MAX_BYTES};
        // One scalar per pair: the threshold in pairs, for f64 and f32.
        let (pairs64, pairs32) = (AUTO_STORED_MAX_BYTES / 8, AUTO_STORED_MAX_BYTES / 4);
        assert!(GradientStorage::Auto.stores::<f64>(pairs64));
        assert!(!GradientStorage::Auto.stores::<f64>(pairs64 + 1));
        assert!(GradientStorage::Auto.stores::<f32>(pairs32));
        assert!(!GradientStorage::Auto.stores::<f32>(pairs32 + 1));
        assert!(!GradientStorage::Auto.stores::<f64>(usize::MAX));
        assert!(GradientStorage::Stored.stores::<f64>(usize::MAX));
        assert!(!GradientStorage::OnTheFly.stores::<f64>(1));
        // A built list follows its policy.
        let x: Vec<[f64; 1]> = (0..200).map(|i| [i as f64]).collect();
        let mut full = NeighborList::new();
        crate::neighbor::CellList::new().find(&x, 16.5, &mut full);
        for (storage, stored) in [
            (GradientStorage::Auto, true),
            (GradientStorage::Stored, true),
            (GradientStorage::OnTheFly, false),
        ] {
            let mut pairs = PairList::<f64, 1>::with_storage(storage);
            pairs.build(&full, &[Role::Fluid; 200]);
            assert_eq!(pairs.gradients_stored(), stored, "{storage:?}");
            assert_eq!(
                pairs.factors().len(),
                if stored { pairs.pair_count() } else { 0 }
            );
        }
    }

    #[test]
    fn pair_rates_equal_full_row_rates_1d_2d_3d() {
        for lin in [Linearisation::Paper, Linearisation::Strict] {
            pair_rates_match_full_rows::<1>(lin);
            pair_rates_match_full_rows::<2>(lin);
            pair_rates_match_full_rows::<3>(lin);
        }
    }
}
