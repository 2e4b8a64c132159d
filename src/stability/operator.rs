//! The fastest mode of an actual particle set, from its own rates.
//!
//! The lattice analysis ([`lattice`](super::lattice)) assumes an infinite uniform lattice.
//! A scene has boundaries (a free end, a driven region), non-uniform masses or spacings,
//! other kernels and equations. [`operator_max_frequency`] estimates the fastest mode of
//! the scene itself: it linearises the rates about the rest state with the driven
//! particles held at zero and runs Lanczos on the second-order operator
//! `B: drho -> d^2 drho / dt^2`, evaluated with one velocity-rate and one density-rate
//! call per iteration (one application of `B`, as one leap-frog step).
//!
//! For the shipped equations the semi-discrete system conserves the energy
//! `E = sum_i m_i (|u_i|^2 / 2 + c0^2 drho_i^2 / (2 rho0^2))` (the pair terms cancel in
//! `dE/dt`; held driven neighbours add nothing), so the first-order operator is
//! skew-adjoint in the energy inner product and `-B` is symmetric positive semidefinite
//! in `<a, b> = sum_i m_i a_i b_i`: its eigenvalues are `omega^2 >= 0`. The largest Ritz
//! value `theta` of Lanczos never exceeds the largest eigenvalue and converges to it from
//! below.
//!
//! The builder runs [`BUILD_ITERATIONS`](super::BUILD_ITERATIONS) = 4 applications, about
//! four steps' worth at any size, and checks `dt` against the upper estimate
//! `sqrt(theta + RESIDUAL_FACTOR r)` ([`RESIDUAL_FACTOR`]). Two things make so few
//! iterations enough. The start vector gives each class of neighbourhood (complete,
//! edge, corner, ...) an equal share, so the modes of free edges and corners, faster
//! than the bulk's, are seen at any size; and the top of the spectrum needs only a few
//! per cent: on every shipped kind of scene `tests/stability_estimate.rs` finds the
//! upper estimate 1.9% to 5.0% above the full estimate (100 iterations), so the limit is
//! never above it and at most 5% below.

use crate::integrator::AcousticSystem;
use crate::particles::Role;
use crate::scalar::Real;

/// Amplitude (kg/m^D) of the density perturbation used to probe the rates: small enough
/// that the `rho0 + drho` factors of [`Linearisation::Paper`](crate::Linearisation::Paper)
/// are `rho0` to 1e-9 relative for `rho0 >= 1` kg/m^D.
const PROBE: f64 = 1e-9;

/// Estimates the angular frequency (rad/s) of the fastest mode of `system`, linearised
/// about rest with its driven particles held at rest, with `iterations` Lanczos steps
/// (capped at the number of fluid particles). The particles' fields are restored
/// afterwards; positions are not touched and [`AcousticSystem::drive`] is not called.
///
/// The estimate is a lower bound that converges from below. On the pipe at `dx = 0.1`,
/// `h/dx = 3.25` (700 fluid particles) it is 3.2e-4 below its converged value after 40
/// iterations, 2.3e-4 after 60 and 4.1e-5 after 100; the converged value is 7.6e-5 below
/// the infinite-lattice one ([`lattice_spectrum`](super::lattice_spectrum)), and 3e-3 below
/// it for a pipe of 100 particles: the free end and the driven region add no faster
/// mode there. (In 2D, free edges do add faster modes: `tests/stability_limits.rs`.)
///
/// ```
/// use sph_acoustics::{Pipe1d, stability::lattice_spectrum, CubicSpline};
/// let pipe = Pipe1d { dx: 0.1, ..Pipe1d::table1() };
/// let mut sim = pipe.build::<f64>().unwrap();
/// let omega = sim.estimate_max_frequency(100);
/// let lattice = pipe.c0 * lattice_spectrum::<f64, 1, _>(&CubicSpline, pipe.h(), pipe.dx).unwrap().lambda_max;
/// assert!(omega < lattice && omega > (1.0 - 2e-4) * lattice);
/// ```
pub fn operator_max_frequency<T, const D: usize, S>(system: &mut S, iterations: usize) -> f64
where
    T: Real,
    S: AcousticSystem<T, D>,
{
    operator_spectrum(system, iterations).omega_max
}

/// What [`operator_spectrum`] finds.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OperatorSpectrum {
    /// Angular frequency of the fastest mode found (rad/s). Self-adjoint operator: from
    /// the largest Ritz value `theta` of Lanczos, a lower bound of the true value. Otherwise
    /// `sqrt` of the spectral radius of `B` from power iteration.
    pub omega_max: f64,
    /// The upper estimate the builder checks `dt` against (rad/s):
    /// `sqrt(theta + RESIDUAL_FACTOR r)`, `r` the residual norm of the top Ritz pair
    /// (see [`RESIDUAL_FACTOR`]); equal to `omega_max` for a non-self-adjoint operator.
    pub omega_upper: f64,
    /// Whether `B` passed the self-adjointness test in the `m`-weighted inner product
    /// (true for [`LinearAcoustics`](crate::LinearAcoustics); false for an operator that
    /// does not conserve the acoustic energy, such as the kernel-corrected one, whose
    /// modes may then grow at any time step: the run-time growth check is what catches
    /// that).
    pub self_adjoint: bool,
    /// `|<Bv, w> - <v, Bw>| / (|Bv| |w|)` for the first two Lanczos vectors.
    pub symmetry_defect: f64,
    /// Applications of `B` used (each one velocity-rate and one density-rate
    /// evaluation); the start vector costs one more velocity rate.
    pub applications: usize,
}

/// The builder's upper estimate of the fastest mode is `theta + RESIDUAL_FACTOR r`
/// (in `omega^2`), `theta` the largest Ritz value of Lanczos and `r = beta_k |s_k|` the
/// residual norm of its Ritz vector. In exact arithmetic some eigenvalue lies within `r`
/// of `theta`; it need not be the largest one, so this is a validated estimate, not a
/// proof. From the start vector of [`operator_spectrum`], on free 2D and 3D lattices of
/// 500 to 160,000 particles, pipes and driven strips, the largest eigenvalue was at
/// most 1.12 residuals above `theta` after 4 applications, with no growth with the size;
/// `tests/stability_estimate.rs` checks every shipped scene against the full estimate.
pub const RESIDUAL_FACTOR: f64 = 1.5;

/// The fastest mode of `system` and whether its operator is self-adjoint (see the module
/// documentation); [`operator_max_frequency`] returns its `omega_max`.
///
/// Lanczos starts from a pseudo-random vector weighted by how irregular each particle's
/// neighbourhood is: one velocity-rate call with a uniform density perturbation and one
/// density-rate call with a uniform velocity on the fluid give `g_i`, the larger of the
/// two responses (each relative to its largest), zero where a particle's support is
/// complete and symmetric and largest at free edges and corners, where the fastest
/// modes of a finite scene live (a consistent gradient has no response to a uniform
/// density; its adjoint divergence then carries the edge terms).
/// The particles are sorted into classes by `|g_i|` (one class per factor of 2 below
/// the largest, centred on the powers of 2; the last holds everything below about
/// `2^-9` of it) and each class gets an
/// equal share of the start vector's norm, so that a mode localised on a few corner
/// particles of a million keeps a weight independent of the size, and Lanczos finds it
/// in a few steps. `iterations` (at least 2) is the number of applications of `B`.
///
/// A non-self-adjoint operator falls back to `4 * iterations` power iterations from the
/// same start (geometric mean of the growth over the second half), which estimate the
/// spectral radius of `B` even for a complex dominant pair.
pub fn operator_spectrum<T, const D: usize, S>(
    system: &mut S,
    iterations: usize,
) -> OperatorSpectrum
where
    T: Real,
    S: AcousticSystem<T, D>,
{
    let n = system.particles().len();
    let fluid: Vec<usize> = (0..n)
        .filter(|&i| system.particles().role()[i] == Role::Fluid)
        .collect();
    if fluid.is_empty() || iterations == 0 {
        return OperatorSpectrum {
            omega_max: 0.0,
            omega_upper: 0.0,
            self_adjoint: true,
            symmetry_defect: 0.0,
            applications: 0,
        };
    }
    let mass: Vec<f64> = fluid
        .iter()
        .map(|&i| system.particles().mass()[i].as_f64())
        .collect();
    let saved_drho = system.particles().drho().to_vec();
    let saved_u = system.particles().u().to_vec();
    let mut rate_u = vec![[T::zero(); D]; n];
    let mut rate_drho = vec![T::zero(); n];

    let set_density = |v: &[f64], factor: f64, system: &mut S| {
        let fields = system.particles_mut().fields_mut();
        fields.drho.iter_mut().for_each(|d| *d = T::zero());
        fields.u.iter_mut().for_each(|u| *u = [T::zero(); D]);
        for (k, &i) in fluid.iter().enumerate() {
            fields.drho[i] = T::of(v[k] * factor);
        }
    };
    // The irregularity of each neighbourhood: the acceleration of a uniform density,
    // and the density rate of a uniform velocity (zero for a consistent gradient and a
    // difference-form divergence respectively; the other form of each pair carries the
    // edge terms), each relative to its largest value.
    set_density(&vec![1.0; fluid.len()], PROBE, system);
    system.velocity_rate(&mut rate_u);
    let acceleration: Vec<f64> = fluid
        .iter()
        .map(|&i| crate::scalar::norm_squared(&rate_u[i]).sqrt().as_f64())
        .collect();
    {
        // A direction no edge of a lattice (normals along the axes and diagonals) is
        // perpendicular to.
        const DIRECTION: [f64; 3] = [1.0, 0.6, 0.35];
        let fields = system.particles_mut().fields_mut();
        fields.drho.iter_mut().for_each(|d| *d = T::zero());
        for &i in &fluid {
            fields.u[i] = core::array::from_fn(|a| T::of(PROBE * DIRECTION[a % 3]));
        }
    }
    system.density_rate(&mut rate_drho);
    let compression: Vec<f64> = fluid.iter().map(|&i| rate_drho[i].as_f64().abs()).collect();
    let relative = |v: &[f64]| {
        let largest = v.iter().fold(0.0_f64, |m, x| m.max(*x));
        let scale = if largest > 0.0 { 1.0 / largest } else { 0.0 };
        v.iter().map(|x| x * scale).collect::<Vec<f64>>()
    };
    let irregularity: Vec<f64> = relative(&acceleration)
        .into_iter()
        .zip(relative(&compression))
        .map(|(a, b)| a.max(b))
        .collect();
    let mut applications = 0;
    // w = -B v on the fluid particles.
    let mut apply = |v: &[f64], w: &mut [f64], system: &mut S| {
        applications += 1;
        let scale = v.iter().fold(0.0_f64, |m, x| m.max(x.abs()));
        if scale == 0.0 {
            w.iter_mut().for_each(|x| *x = 0.0);
            return;
        }
        let factor = PROBE / scale;
        set_density(v, factor, system);
        system.velocity_rate(&mut rate_u);
        {
            let fields = system.particles_mut().fields_mut();
            fields.drho.iter_mut().for_each(|d| *d = T::zero());
            for &i in &fluid {
                fields.u[i] = rate_u[i];
            }
        }
        system.density_rate(&mut rate_drho);
        for (k, &i) in fluid.iter().enumerate() {
            w[k] = -rate_drho[i].as_f64() / factor;
        }
    };
    let dot = |a: &[f64], b: &[f64]| -> f64 {
        a.iter()
            .zip(b)
            .zip(&mass)
            .map(|((x, y), m)| m * x * y)
            .sum()
    };

    let m = fluid.len();
    let mut q = start_vector(&irregularity);
    let norm = dot(&q, &q).sqrt();
    q.iter_mut().for_each(|x| *x /= norm);

    let steps = iterations.max(2).min(m);
    let mut q_prev = vec![0.0; m];
    let mut w = vec![0.0; m];
    let mut alpha: Vec<f64> = Vec::with_capacity(steps);
    let mut beta: Vec<f64> = Vec::with_capacity(steps);
    let mut symmetry_defect = 0.0;
    let tolerance = (1e4 * T::epsilon().as_f64()).max(1e-6);
    for j in 0..steps {
        apply(&q, &mut w, system);
        if j == 1 {
            // <Bq_0, q_1> = beta_0 by construction; a self-adjoint B has <q_0, Bq_1> equal.
            let scale = (alpha[0] * alpha[0] + beta[0] * beta[0]).sqrt();
            if scale > 0.0 {
                symmetry_defect = (dot(&q_prev, &w) - beta[0]).abs() / scale;
            }
            if symmetry_defect > tolerance {
                let omega = power_iteration(&mut apply, &dot, q, 4 * iterations.max(1), system);
                restore(system, &saved_drho, &saved_u);
                return OperatorSpectrum {
                    omega_max: omega,
                    omega_upper: omega,
                    self_adjoint: false,
                    symmetry_defect,
                    applications,
                };
            }
        }
        let a = dot(&w, &q);
        let b_prev = if j > 0 { beta[j - 1] } else { 0.0 };
        for k in 0..m {
            w[k] -= a * q[k] + b_prev * q_prev[k];
        }
        alpha.push(a);
        let b = dot(&w, &w).sqrt();
        beta.push(if b.is_nan() { 0.0 } else { b });
        if b.is_nan() || b <= 1e-13 * a.abs() || j + 1 == steps {
            break;
        }
        core::mem::swap(&mut q_prev, &mut q);
        for k in 0..m {
            q[k] = w[k] / b;
        }
    }
    restore(system, &saved_drho, &saved_u);
    let k = alpha.len();
    let theta = largest_eigenvalue(&alpha, &beta[..k - 1]).max(0.0);
    let residual = beta[k - 1] * last_component(&alpha, &beta[..k - 1], theta).abs();
    OperatorSpectrum {
        omega_max: theta.sqrt(),
        omega_upper: (theta + RESIDUAL_FACTOR * residual).sqrt(),
        self_adjoint: true,
        symmetry_defect,
        applications,
    }
}

/// The Lanczos start: a deterministic pseudo-random vector (a 64-bit LCG, so that builds
/// are reproducible) with an equal share of its norm in each irregularity class.
fn start_vector(irregularity: &[f64]) -> Vec<f64> {
    const CLASSES: usize = 10;
    let largest = irregularity.iter().fold(0.0_f64, |m, x| m.max(*x));
    let class = |g: f64| -> usize {
        if largest > 0.0 && g > 0.0 {
            // Rounded, so that class edges fall at irrational ratios `2^(k + 1/2)`: ratios
            // fixed by symmetry (2, 3/2, ...) never sit on an edge, and the class of a
            // particle does not change with round-off (f32 against f64, a rescaled scene).
            ((largest / g).log2().round().max(0.0) as usize).min(CLASSES - 1)
        } else {
            CLASSES - 1
        }
    };
    let mut count = [0usize; CLASSES];
    for &g in irregularity {
        count[class(g)] += 1;
    }
    let mut state = 0x9E37_79B9_7F4A_7C15_u64;
    irregularity
        .iter()
        .map(|&g| {
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            let random = ((state >> 11) as f64 / (1u64 << 53) as f64) - 0.5;
            random / (count[class(g)] as f64).sqrt()
        })
        .collect()
}

/// `sqrt` of the spectral radius of `B` from `total` power iterations started at `q`.
fn power_iteration<S>(
    apply: &mut impl FnMut(&[f64], &mut [f64], &mut S),
    dot: &impl Fn(&[f64], &[f64]) -> f64,
    mut q: Vec<f64>,
    total: usize,
    system: &mut S,
) -> f64 {
    let mut w = vec![0.0; q.len()];
    let mut log_growth = 0.0;
    for k in 0..total {
        let norm = dot(&q, &q).sqrt();
        if norm == 0.0 || !norm.is_finite() {
            break;
        }
        q.iter_mut().for_each(|x| *x /= norm);
        apply(&q, &mut w, system);
        if k >= total / 2 {
            log_growth += dot(&w, &w).sqrt().max(f64::MIN_POSITIVE).ln();
        }
        core::mem::swap(&mut q, &mut w);
    }
    (log_growth / (total - total / 2) as f64).exp().sqrt()
}

fn restore<T: Real, const D: usize, S: AcousticSystem<T, D>>(
    system: &mut S,
    drho: &[T],
    u: &[[T; D]],
) {
    let fields = system.particles_mut().fields_mut();
    fields.drho.copy_from_slice(drho);
    fields.u.copy_from_slice(u);
}

/// Largest eigenvalue of the symmetric tridiagonal matrix with diagonal `alpha` and
/// off-diagonal `beta` (`beta.len() >= alpha.len() - 1`), by Sturm-sequence bisection.
fn largest_eigenvalue(alpha: &[f64], beta: &[f64]) -> f64 {
    let n = alpha.len();
    if n == 0 {
        return 0.0;
    }
    let off = |i: usize| if i < beta.len() { beta[i].abs() } else { 0.0 };
    let mut lo = f64::INFINITY;
    let mut hi = f64::NEG_INFINITY;
    for (i, a) in alpha.iter().enumerate() {
        let radius = off(i) + if i > 0 { off(i - 1) } else { 0.0 };
        lo = lo.min(a - radius);
        hi = hi.max(a + radius);
    }
    // Number of eigenvalues below x.
    let below = |x: f64| {
        let mut count = 0;
        let mut d = 1.0;
        for (i, a) in alpha.iter().enumerate() {
            let b2 = if i > 0 { off(i - 1).powi(2) } else { 0.0 };
            d = a - x - if i > 0 { b2 / d } else { 0.0 };
            if d == 0.0 {
                d = -1e-300;
            }
            if d < 0.0 {
                count += 1;
            }
        }
        count
    };
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if mid <= lo || mid >= hi {
            break;
        }
        if below(mid) == n {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    hi
}

/// The last component of the unit eigenvector of the symmetric tridiagonal matrix
/// (`alpha`, `beta`) for its largest eigenvalue `theta`, by inverse iteration with the
/// shift just above `theta` (where `shift - T` is positive definite, so the
/// elimination needs no pivoting).
fn last_component(alpha: &[f64], beta: &[f64], theta: f64) -> f64 {
    let n = alpha.len();
    if n == 1 {
        return 1.0;
    }
    let scale = alpha
        .iter()
        .chain(beta)
        .fold(0.0_f64, |m, x| m.max(x.abs()));
    let shift = theta + 1e-10 * scale.max(f64::MIN_POSITIVE);
    let mut x = vec![1.0; n];
    let (mut diagonal, mut rhs) = (vec![0.0; n], vec![0.0; n]);
    for _ in 0..3 {
        // Solve (shift - T) y = x by elimination; overwrite x with y / |y|.
        diagonal[0] = shift - alpha[0];
        rhs[0] = x[0];
        for i in 1..n {
            let l = -beta[i - 1] / diagonal[i - 1];
            diagonal[i] = shift - alpha[i] + l * beta[i - 1];
            rhs[i] = x[i] - l * rhs[i - 1];
        }
        x[n - 1] = rhs[n - 1] / diagonal[n - 1];
        for i in (0..n - 1).rev() {
            x[i] = (rhs[i] + beta[i] * x[i + 1]) / diagonal[i];
        }
        let norm = x.iter().map(|v| v * v).sum::<f64>().sqrt();
        if !(norm.is_finite() && norm > 0.0) {
            return 1.0;
        }
        x.iter_mut().for_each(|v| *v /= norm);
    }
    x[n - 1]
}

#[cfg(test)]
mod tests {
    use super::largest_eigenvalue;

    #[test]
    fn tridiagonal_largest_eigenvalue() {
        // The 1D Laplacian tridiag(-1, 2, -1) of size n: 2 - 2 cos(n pi / (n + 1)).
        let n = 50;
        let alpha = vec![2.0; n];
        let beta = vec![-1.0; n - 1];
        let expected = 2.0 - 2.0 * (n as f64 * core::f64::consts::PI / (n as f64 + 1.0)).cos();
        assert!((largest_eigenvalue(&alpha, &beta) - expected).abs() < 1e-12);
    }
}
