//! The engine that evaluates every equation's rates: initialize, pair loop, finish.

use super::gradients::with_gradients;
use super::pair_equation::{Continuity, Momentum, PairEquation, ParticleState, RowContext};
use super::scatter::{pair_loop, use_parallel, Cell};
use crate::equations::AcousticEquations;
use crate::kernel::Kernel;
use crate::neighbor::{NeighborList, PairList};
use crate::particles::{Particles, Role};
use crate::scalar::Real;

/// What a rate evaluation reads besides the particles: the kernel and `h` (m), the full
/// neighbour list and the half [`PairList`] with its gradients, both for the current
/// positions.
#[derive(Debug)]
pub struct PairContext<'a, T, const D: usize, K> {
    /// The kernel.
    pub kernel: &'a K,
    /// Smoothing length (m).
    pub h: T,
    /// The full neighbour list (a Verlet list: a superset of the pairs in support).
    pub neighbors: &'a NeighborList,
    /// Every pair once, with $\nabla_i W_{ij}$ at the current positions (stored, or
    /// evaluated in the loop: [`GradientStorage`](crate::GradientStorage)).
    pub pairs: &'a PairList<T, D>,
}

/// Rates below this magnitude are returned as zero by the engine:
/// `T::min_positive_value() / T::epsilon()`, about `1.0e-292` for `f64` and `9.9e-32` for
/// `f32`.
///
/// Ahead of the wave the SPH precursor decays through the subnormal range, and every
/// arithmetic operation on a subnormal costs a microcode assist (about a hundred times a
/// normal one on current x86 cores): in the paper's base case that doubled the cost of
/// the rate loops. Flushing rates this small keeps every field either zero or normal
/// (`dt` times a flushed rate is still far above the subnormal range). The change to the
/// answer is below `1e-292` in absolute terms, nearly 300 orders of magnitude below
/// round-off on any acoustic field.
#[inline(always)]
pub fn flush_threshold<T: Real>() -> T {
    T::min_positive_value() / T::epsilon()
}

/// Particles per task of the engine's per-particle passes in parallel.
#[cfg(feature = "parallel")]
const CHUNK: usize = 4096;

/// Evaluates the rates of any [`AcousticEquations`] over a [`PairList`], and owns the
/// per-particle buffers that takes (allocated at the first evaluation, reused after):
/// the one loop every equation of the crate, and every user equation, runs on.
///
/// Each rate is three passes (see [`PairEquation`]): the values of every particle, the
/// pair loop over the half list, and the finish of every fluid row. The pair loop is a
/// single walk over the list's rows, with the pair's gradient taken from the list's
/// stored factor or evaluated from the positions (a block of 256 pairs at a time, in a
/// loop that vectorises), row `i`'s sum held in registers and row `j`'s read and written
/// in place; it runs in a copy compiled for AVX-512F or AVX2 where the CPU has it and
/// gradients are evaluated, and in fixed blocks of rows on all cores with the `parallel`
/// feature, bitwise independent of the thread count. Every equation is monomorphised
/// into that loop, so its pair terms are inlined where the gradient is formed.
///
/// ```
/// use sph_acoustics::*;
///
/// // Two particles, one with a small overpressure: equal and opposite forces.
/// let mut particles = Particles::<f64, 1>::at_rest(vec![[0.0], [0.1]], 0.1, vec![Role::Fluid; 2])?;
/// particles.fields_mut().drho[0] = 1e-4;
/// let (kernel, h) = (CubicSpline, 0.13);
/// let mut neighbors = NeighborList::new();
/// AllPairs.find(particles.x(), 2.0 * h, &mut neighbors);
/// let mut pairs = PairList::new();
/// pairs.build(&neighbors, particles.role());
/// pairs.update_gradients(&kernel, h, &Open, particles.x());
/// let context = PairContext { kernel: &kernel, h, neighbors: &neighbors, pairs: &pairs };
///
/// let equations = LinearAcoustics::new(1.0, 340.0)?;
/// let mut engine = PairEngine::new();
/// let mut du_dt = vec![[0.0]; 2];
/// assert_eq!(engine.velocity_rate(&equations, &context, &particles, &mut du_dt), 2);
/// assert!(du_dt[0][0] < 0.0 && du_dt[1][0] > 0.0);
/// assert!((du_dt[0][0] + du_dt[1][0]).abs() < 1e-12);
/// # Ok::<(), sph_acoustics::Error>(())
/// ```
pub struct PairEngine<T: Real, const D: usize, E: AcousticEquations<T, D>> {
    density: Vec<CellOf<T, D, Continuity, E>>,
    velocity: Vec<CellOf<T, D, Momentum, E>>,
}

/// The per-particle entry of rate `R` of equation `P`: its values and its row's sum.
type CellOf<T, const D: usize, R, P> =
    Cell<<P as PairEquation<T, D, R>>::Values, <P as PairEquation<T, D, R>>::Sum>;

impl<T: Real, const D: usize, E: AcousticEquations<T, D>> Default for PairEngine<T, D, E> {
    fn default() -> Self {
        Self::new()
    }
}

impl<T: Real, const D: usize, E: AcousticEquations<T, D>> Clone for PairEngine<T, D, E> {
    /// A new engine: the buffers are scratch, refilled at every evaluation.
    fn clone(&self) -> Self {
        Self::new()
    }
}

impl<T: Real, const D: usize, E: AcousticEquations<T, D>> core::fmt::Debug for PairEngine<T, D, E> {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.debug_struct("PairEngine")
            .field("particles", &self.density.len().max(self.velocity.len()))
            .finish()
    }
}

impl<T: Real, const D: usize, E: AcousticEquations<T, D>> PairEngine<T, D, E> {
    /// An engine with empty buffers.
    pub fn new() -> Self {
        Self {
            density: Vec::new(),
            velocity: Vec::new(),
        }
    }

    /// Writes `d(drho)/dt` (kg m^-D s^-1) of every particle into `out[..n]` (driven rows
    /// zero) and returns the pair interactions evaluated: the fluid rows' entries of the
    /// list plus the equation's image terms.
    ///
    /// # Panics
    /// If the pair list was not built for these particles or `out` is shorter than them.
    pub fn density_rate<K: Kernel<T, D>>(
        &mut self,
        equations: &E,
        context: &PairContext<'_, T, D, K>,
        particles: &Particles<T, D>,
        out: &mut [T],
    ) -> u64 {
        self.begin_density_rate(equations, context, particles);
        self.end_density_rate(equations, context, None, particles, out)
    }

    /// Writes `du/dt` (m/s^2) of every particle into `out[..n]`; see
    /// [`density_rate`](Self::density_rate).
    ///
    /// # Panics
    /// As [`density_rate`](Self::density_rate).
    pub fn velocity_rate<K: Kernel<T, D>>(
        &mut self,
        equations: &E,
        context: &PairContext<'_, T, D, K>,
        particles: &Particles<T, D>,
        out: &mut [[T; D]],
    ) -> u64 {
        self.begin_velocity_rate(equations, context, particles);
        self.end_velocity_rate(equations, context, None, particles, out)
    }

    /// The first part of [`density_rate`](Self::density_rate): every particle's values
    /// and the pairs of `context.pairs`. A distributed rate runs it while the halo
    /// travels, with the pairs that join no halo particle.
    pub(crate) fn begin_density_rate<K: Kernel<T, D>>(
        &mut self,
        equations: &E,
        context: &PairContext<'_, T, D, K>,
        particles: &Particles<T, D>,
    ) {
        begin::<T, D, Continuity, E, K>(equations, context, particles, &mut self.density);
    }

    /// The rest of [`density_rate`](Self::density_rate) after
    /// [`begin_density_rate`](Self::begin_density_rate) with the same particles: with
    /// `outer = (pairs, halo)`, the values of the particles `halo` again (the halo has
    /// arrived) and the pairs of `pairs`; then every row's finish.
    pub(crate) fn end_density_rate<K: Kernel<T, D>>(
        &mut self,
        equations: &E,
        context: &PairContext<'_, T, D, K>,
        outer: Option<(&PairList<T, D>, &[u32])>,
        particles: &Particles<T, D>,
        out: &mut [T],
    ) -> u64 {
        let tiny = flush_threshold::<T>();
        end::<T, D, Continuity, E, K>(
            equations,
            context,
            outer,
            particles,
            &mut self.density,
            out,
            T::zero(),
            |rate| if rate.abs() >= tiny { rate } else { T::zero() },
        )
    }

    /// [`begin_density_rate`](Self::begin_density_rate) for the velocity rate.
    pub(crate) fn begin_velocity_rate<K: Kernel<T, D>>(
        &mut self,
        equations: &E,
        context: &PairContext<'_, T, D, K>,
        particles: &Particles<T, D>,
    ) {
        begin::<T, D, Momentum, E, K>(equations, context, particles, &mut self.velocity);
    }

    /// [`end_density_rate`](Self::end_density_rate) for the velocity rate.
    pub(crate) fn end_velocity_rate<K: Kernel<T, D>>(
        &mut self,
        equations: &E,
        context: &PairContext<'_, T, D, K>,
        outer: Option<(&PairList<T, D>, &[u32])>,
        particles: &Particles<T, D>,
        out: &mut [[T; D]],
    ) -> u64 {
        let tiny = flush_threshold::<T>();
        end::<T, D, Momentum, E, K>(
            equations,
            context,
            outer,
            particles,
            &mut self.velocity,
            out,
            [T::zero(); D],
            |mut rate| {
                for v in rate.iter_mut() {
                    if v.abs() < tiny {
                        *v = T::zero();
                    }
                }
                rate
            },
        )
    }
}

/// Rows per block of the parallel pair loop (unused without the `parallel` feature).
#[inline]
fn block_rows<T: Real, const D: usize>(pairs: &PairList<T, D>) -> usize {
    #[cfg(feature = "parallel")]
    {
        pairs.block_rows()
    }
    #[cfg(not(feature = "parallel"))]
    {
        let _ = pairs;
        0
    }
}

/// One particle's state as the equation sees it.
#[inline(always)]
fn state<T: Real, const D: usize>(particles: &Particles<T, D>, k: usize) -> ParticleState<T, D> {
    ParticleState {
        x: particles.x()[k],
        u: particles.u()[k],
        drho: particles.drho()[k],
        mass: particles.mass()[k],
        index: k,
    }
}

/// The pair loop of `equation` over `pairs` into `cells`.
fn loop_over<T, const D: usize, R, P, K>(
    equation: &P,
    context: &PairContext<'_, T, D, K>,
    pairs: &PairList<T, D>,
    x: &[[T; D]],
    cells: &mut [Cell<P::Values, P::Sum>],
) where
    T: Real,
    P: PairEquation<T, D, R>,
    K: Kernel<T, D>,
{
    assert_eq!(pairs.len(), cells.len(), "pair list and particles disagree");
    // SAFETY: `PairList::build` keeps every index below `pairs.len() == n`, the length of
    // `x` and `cells`, and its parallel blocks' reach below `block_rows`.
    with_gradients!(pairs, context.kernel, context.h, x, g => unsafe {
        pair_loop::<T, D, R, P, _>(
            equation,
            g,
            pairs.offsets(),
            pairs.indices(),
            block_rows(pairs),
            cells,
        )
    });
}

/// The first two passes of one rate of `equation` (see [`PairEquation`]): every
/// particle's values and empty sums, then the pair loop over `context.pairs`.
fn begin<T, const D: usize, R, P, K>(
    equation: &P,
    context: &PairContext<'_, T, D, K>,
    particles: &Particles<T, D>,
    cells: &mut Vec<Cell<P::Values, P::Sum>>,
) where
    T: Real,
    P: PairEquation<T, D, R>,
    K: Kernel<T, D>,
{
    let n = particles.len();
    let pairs = context.pairs;
    assert_eq!(pairs.len(), n, "pair list and particles disagree");
    let (x, u, drho, mass) = (
        &particles.x()[..n],
        &particles.u()[..n],
        &particles.drho()[..n],
        &particles.mass()[..n],
    );
    let empty = equation.empty_sum();
    // One map over zipped slices.
    let initialize = |r: core::ops::Range<usize>| {
        let start = r.start;
        x[r.clone()]
            .iter()
            .zip(&u[r.clone()])
            .zip(&drho[r.clone()])
            .zip(&mass[r])
            .enumerate()
            .map(move |(k, (((x, u), drho), mass))| Cell {
                values: equation.initialize(&ParticleState {
                    x: *x,
                    u: *u,
                    drho: *drho,
                    mass: *mass,
                    index: start + k,
                }),
                sum: empty,
            })
    };
    cells.clear();
    #[cfg(feature = "parallel")]
    if use_parallel(pairs.pair_count()) {
        use rayon::prelude::*;
        cells.resize(n, initialize(0..1).next().expect("n > 0 in parallel"));
        cells
            .par_chunks_mut(CHUNK)
            .enumerate()
            .for_each(|(c, chunk)| {
                let r = c * CHUNK..(c * CHUNK + chunk.len());
                for (cell, value) in chunk.iter_mut().zip(initialize(r)) {
                    *cell = value;
                }
            });
        loop_over::<T, D, R, P, K>(equation, context, pairs, x, cells);
        return;
    }
    cells.extend(initialize(0..n));
    loop_over::<T, D, R, P, K>(equation, context, pairs, x, cells);
}

/// The rest of one rate after [`begin`] with the same particles: with `outer = (pairs,
/// halo)`, the values of the particles `halo` again and the pair loop over `pairs`;
/// then the finish of
/// every fluid row, image terms first. Returns the fluid entries of both lists plus the
/// image terms.
#[allow(clippy::too_many_arguments)]
fn end<T, const D: usize, R, P, K>(
    equation: &P,
    context: &PairContext<'_, T, D, K>,
    outer: Option<(&PairList<T, D>, &[u32])>,
    particles: &Particles<T, D>,
    cells: &mut [Cell<P::Values, P::Sum>],
    out: &mut [P::Rate],
    zero: P::Rate,
    flush: impl Fn(P::Rate) -> P::Rate + Sync,
) -> u64
where
    T: Real,
    P: PairEquation<T, D, R>,
    K: Kernel<T, D>,
{
    let n = particles.len();
    assert_eq!(cells.len(), n, "the rate was begun for other particles");
    assert!(out.len() >= n, "rate buffer shorter than the particles");
    let out = &mut out[..n];
    let (x, u, drho, mass, role) = (
        &particles.x()[..n],
        &particles.u()[..n],
        &particles.drho()[..n],
        &particles.mass()[..n],
        &particles.role()[..n],
    );
    let mut entries = context.pairs.fluid_entries();
    if let Some((outer, halo)) = outer {
        for &k in halo {
            let k = k as usize;
            cells[k].values = equation.initialize(&state(particles, k));
        }
        loop_over::<T, D, R, P, K>(equation, context, outer, x, cells);
        entries += outer.fluid_entries();
    }
    let cells = &cells[..];
    let in_parallel = use_parallel(context.pairs.pair_count());

    let images = RowContext {
        kernel: context.kernel,
        h: context.h,
        particles,
        neighbors: context.neighbors,
    };
    // Rows `k0..k0 + out.len()`, over zipped slices (no bounds checks).
    let finish = |k0: usize, out: &mut [P::Rate]| -> u64 {
        let r = k0..k0 + out.len();
        let mut count = 0;
        let rows = out
            .iter_mut()
            .zip(&cells[r.clone()])
            .zip(&role[r.clone()])
            .zip(&x[r.clone()])
            .zip(&u[r.clone()])
            .zip(&drho[r.clone()])
            .zip(&mass[r]);
        for (k, ((((((out_k, cell), role), x), u), drho), mass)) in (k0..).zip(rows) {
            *out_k = if *role == Role::Fluid {
                let mut sum = cell.sum;
                if equation.has_images() {
                    count += equation.add_images(&images, k, &cell.values, &mut sum);
                }
                let particle = ParticleState {
                    x: *x,
                    u: *u,
                    drho: *drho,
                    mass: *mass,
                    index: k,
                };
                flush(equation.finish(&particle, sum))
            } else {
                zero
            };
        }
        count
    };
    #[cfg(feature = "parallel")]
    let image_terms = if in_parallel {
        use rayon::prelude::*;
        out.par_chunks_mut(CHUNK)
            .enumerate()
            .map(|(c, chunk)| finish(c * CHUNK, chunk))
            .sum()
    } else {
        finish(0, out)
    };
    #[cfg(not(feature = "parallel"))]
    let image_terms = {
        let _ = in_parallel;
        finish(0, out)
    };
    entries + image_terms
}

/// Both rates of `equations` for `particles` in open space, from the full neighbour list
/// `neighbors` (every pair within the support of `kernel` at `h`, m, or a superset):
/// `(d(drho)/dt, du/dt, interactions)`. A convenience for tests and analysis that
/// builds a [`PairList`] and a [`PairEngine`] on every call; a simulation keeps both.
///
/// ```
/// use sph_acoustics::*;
///
/// let mut particles = Particles::<f64, 1>::at_rest(vec![[0.0], [0.1]], 0.1, vec![Role::Fluid; 2])?;
/// particles.fields_mut().drho[0] = 1e-4;
/// let mut neighbors = NeighborList::new();
/// AllPairs.find(particles.x(), 0.26, &mut neighbors);
/// let eq = LinearAcoustics::new(1.0, 340.0)?;
/// let (drho_rate, du_dt, interactions) = evaluate_rates(&eq, &CubicSpline, 0.13, &particles, &neighbors);
/// assert_eq!(drho_rate, vec![0.0, 0.0]); // at rest: no density change yet
/// assert!(du_dt[0][0] < 0.0 && interactions == 4);
/// # Ok::<(), sph_acoustics::Error>(())
/// ```
pub fn evaluate_rates<T, const D: usize, E, K>(
    equations: &E,
    kernel: &K,
    h: T,
    particles: &Particles<T, D>,
    neighbors: &NeighborList,
) -> (Vec<T>, Vec<[T; D]>, u64)
where
    T: Real,
    E: AcousticEquations<T, D>,
    K: Kernel<T, D>,
{
    let mut pairs = PairList::new();
    pairs.build(neighbors, particles.role());
    pairs.update_gradients(kernel, h, &crate::neighbor::Open, particles.x());
    let context = PairContext {
        kernel,
        h,
        neighbors,
        pairs: &pairs,
    };
    let n = particles.len();
    let mut engine = PairEngine::new();
    let (mut density, mut velocity) = (vec![T::zero(); n], vec![[T::zero(); D]; n]);
    let interactions = engine.density_rate(equations, &context, particles, &mut density)
        + engine.velocity_rate(equations, &context, particles, &mut velocity);
    (density, velocity, interactions)
}
