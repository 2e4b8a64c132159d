//! Von Neumann analysis of the SPH acoustic operator on a uniform lattice.
//!
//! On the infinite square (cubic) lattice of spacing `dx`, with particle volume
//! `m / rho0 = dx^D` and the strictly linear equations, the symmetric SPH gradient maps a
//! Fourier mode `f_j = F e^{i k . x_j}` to `-i g(k) F e^{i k . x_j}` with the real symbol
//!
//! $$ \mathbf g(\mathbf k) = dx^D \sum_{\mathbf r \ne 0} \nabla W(\mathbf r, h) \sin(\mathbf k \cdot \mathbf r), $$
//!
//! the sum over lattice vectors `r` inside the support. The semi-discrete system
//! `u' = -(c0^2/rho0) G drho`, `drho' = -rho0 G u` then has the eigenvalues
//! `+- i c0 |g(k)|`: every mode is an undamped oscillator of angular frequency
//! `omega(k) = c0 |g(k)|`. For small `k`, `g(k) -> -k` (the kernel is normalised), and the
//! fastest mode has `omega_max = c0 max_k |g(k)|` over the Brillouin zone
//! `[-pi/dx, pi/dx]^D`. With an integrator's limit `theta_max` on `omega dt` (2 for the
//! leap-frog), the largest stable step is `dt_max = theta_max / omega_max`.

use crate::error::{positive, Result};
use crate::integrator::Integrator;
use crate::kernel::Kernel;
use crate::scalar::Real;

use super::amplification::{stable_omega_dt, GrowthBudget};

/// The lattice vectors inside a kernel's support with their kernel gradients, halved by
/// symmetry (`r` and `-r` give the same contribution to the symbol).
#[derive(Debug, Clone)]
struct HalfStencil<const D: usize> {
    offsets: Vec<([f64; D], [f64; D])>,
    neighbours: usize,
}

fn half_stencil<T: Real, const D: usize, K: Kernel<T, D>>(
    kernel: &K,
    h: f64,
    dx: f64,
) -> HalfStencil<D> {
    let support = kernel.support_radius(T::of(h)).as_f64();
    let m = (support / dx).ceil() as i64 + 1;
    let mut offsets = Vec::new();
    let mut neighbours = 0;
    for n in crate::lattice::cube_indices::<D>(m) {
        let r: [f64; D] = core::array::from_fn(|a| n[a] as f64 * dx);
        let rij = r.iter().map(|v| v * v).sum::<f64>().sqrt();
        if rij == 0.0 || rij >= support {
            continue;
        }
        neighbours += 1;
        // Keep the half with the first non-zero component positive.
        let first = n.iter().find(|&&c| c != 0).copied().unwrap_or(0);
        if first < 0 {
            continue;
        }
        let grad = kernel.gradient(r.map(T::of), T::of(rij), T::of(h));
        offsets.push((r, grad.map(|g| g.as_f64())));
    }
    HalfStencil {
        offsets,
        neighbours,
    }
}

impl<const D: usize> HalfStencil<D> {
    /// `g(k)` (1/m), with the volume factor `dx^D`.
    fn symbol(&self, k: &[f64; D], volume: f64) -> [f64; D] {
        let mut g = [0.0; D];
        for (r, grad) in &self.offsets {
            let phase: f64 = (0..D).map(|a| k[a] * r[a]).sum();
            let s = 2.0 * phase.sin();
            for a in 0..D {
                g[a] += grad[a] * s;
            }
        }
        g.map(|v| v * volume)
    }

    fn lambda(&self, k: &[f64; D], volume: f64) -> f64 {
        self.symbol(k, volume)
            .iter()
            .map(|v| v * v)
            .sum::<f64>()
            .sqrt()
    }
}

/// The lattice symbol `g(k)` (1/m) of the SPH gradient for kernel `kernel`, smoothing
/// length `h` (m), spacing `dx` (m), at wavenumber `k` (rad/m). `|g(k)| -> |k|` for
/// `k dx -> 0`.
///
/// ```
/// use sph_acoustics::{CubicSpline, stability::lattice_symbol};
/// let (dx, h) = (0.04, 0.13);
/// let g = lattice_symbol::<f64, 1, _>(&CubicSpline, h, dx, [1.0]);
/// assert!((g[0] + 1.0).abs() < 1e-2); // g(k) = -k for well-resolved waves
/// ```
pub fn lattice_symbol<T: Real, const D: usize, K: Kernel<T, D>>(
    kernel: &K,
    h: f64,
    dx: f64,
    k: [f64; D],
) -> [f64; D] {
    half_stencil::<T, D, K>(kernel, h, dx).symbol(&k, dx.powi(D as i32))
}

/// Phase speed over `c0` of the plane wave `e^{i k . x}` on the lattice: the mode's
/// frequency over `c0 |k|`. Dimensionless; it depends on the kernel, `h/dx`, `k dx` and
/// the Courant number only.
///
/// - Standard SPH: `omega = c0 |g(k)|` ([`lattice_symbol`]).
/// - `corrected`: the kernel gradient correction, whose matrix is `m I` on the lattice,
///   `m = -(1/D) sum_r dx^D r . grad W(r)`, so `omega = c0 |g(k)| / m`: exact in the
///   long-wave limit.
/// - `courant`: `Some(c0 dt / h)` adds the leap-frog's phase error,
///   `sin(omega~ dt / 2) = omega dt / 2`; `None` gives the semi-discrete speed.
///
/// `None` when `k` is zero or the mode is above the leap-frog's limit (`omega dt > 2`).
///
/// ```
/// use sph_acoustics::{CubicSpline, stability::lattice_phase_speed};
/// // 2D, h/dx 2, 20 points per wavelength along the x axis and along the diagonal.
/// let (dx, h) = (0.05, 0.1);
/// let k = 2.0 * std::f64::consts::PI;
/// let axis = lattice_phase_speed::<f64, 2, _>(&CubicSpline, h, dx, [k, 0.0], false, None).unwrap();
/// let diagonal = lattice_phase_speed::<f64, 2, _>(
///     &CubicSpline, h, dx, [k / 2f64.sqrt(), k / 2f64.sqrt()], false, None,
/// ).unwrap();
/// assert!(axis < 0.95 && diagonal < 0.95); // standard SPH is slow here
/// ```
pub fn lattice_phase_speed<T: Real, const D: usize, K: Kernel<T, D>>(
    kernel: &K,
    h: f64,
    dx: f64,
    k: [f64; D],
    corrected: bool,
    courant: Option<f64>,
) -> Option<f64> {
    let k_norm = k.iter().map(|v| v * v).sum::<f64>().sqrt();
    if !(k_norm > 0.0 && k_norm.is_finite()) {
        return None;
    }
    let stencil = half_stencil::<T, D, K>(kernel, h, dx);
    let volume = dx.powi(D as i32);
    let mut omega = stencil.lambda(&k, volume);
    if corrected {
        let moment: f64 = stencil
            .offsets
            .iter()
            .map(|(r, grad)| (0..D).map(|a| r[a] * grad[a]).sum::<f64>())
            .sum::<f64>()
            * -2.0
            * volume
            / D as f64;
        omega /= moment;
    }
    let omega = match courant {
        None => omega,
        Some(c) => {
            let half_theta = 0.5 * c * h * omega;
            if half_theta.is_nan() || half_theta > 1.0 {
                return None;
            }
            2.0 * half_theta.asin() / (c * h)
        }
    };
    Some(omega / k_norm)
}

/// What the lattice analysis finds for a kernel, `h` and `dx`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LatticeSpectrum<const D: usize> {
    /// `max_k |g(k)|` (1/m): the fastest mode has `omega_max = c0 lambda_max`.
    pub lambda_max: f64,
    /// Wavenumber (rad/m) where the maximum is reached, in `[0, pi/dx]^D`.
    pub k_max: [f64; D],
    /// `h lambda_max` (dimensionless; depends on the kernel and `h/dx` only).
    pub h_lambda_max: f64,
    /// Lattice neighbours strictly inside the support of a particle.
    pub neighbours: usize,
}

/// Maximises `|g(k)|` over the Brillouin zone: a grid search over `[0, pi/dx]^D` (the
/// symbol's modulus is even in every component of `k` on a square lattice), then a
/// pattern search around the best grid point to a relative 1e-10.
///
/// ```
/// use sph_acoustics::{CubicSpline, stability::lattice_spectrum};
/// let s = lattice_spectrum::<f64, 1, _>(&CubicSpline, 0.13, 0.04).unwrap();
/// // leap-frog limit on the Courant number C = c0 dt / h
/// let courant_max = 2.0 / s.h_lambda_max;
/// assert!(courant_max > 1.8 && courant_max < 2.0);
/// ```
pub fn lattice_spectrum<T: Real, const D: usize, K: Kernel<T, D>>(
    kernel: &K,
    h: f64,
    dx: f64,
) -> Result<LatticeSpectrum<D>> {
    positive("h", h)?;
    positive("dx", dx)?;
    let stencil = half_stencil::<T, D, K>(kernel, h, dx);
    let volume = dx.powi(D as i32);
    let k_edge = core::f64::consts::PI / dx;
    let per_axis: usize = match D {
        1 => 4000,
        2 => 160,
        _ => 28,
    };
    let mut best = (f64::NEG_INFINITY, [0.0; D]);
    let total = (per_axis + 1).pow(D as u32);
    for index in 0..total {
        let mut rest = index;
        let mut k = [0.0; D];
        let mut sorted = true;
        for a in 0..D {
            k[a] = (rest % (per_axis + 1)) as f64 / per_axis as f64 * k_edge;
            rest /= per_axis + 1;
            if a > 0 && k[a] > k[a - 1] {
                sorted = false;
            }
        }
        // |g| is symmetric under permutations of the axes: visit k_1 >= k_2 >= ... only.
        if !sorted {
            continue;
        }
        let lambda = stencil.lambda(&k, volume);
        if lambda > best.0 {
            best = (lambda, k);
        }
    }
    // Pattern search.
    let mut step = k_edge / per_axis as f64;
    let (mut lambda, mut k) = best;
    while step > 1e-10 * k_edge {
        let mut improved = false;
        for a in 0..D {
            for sign in [-1.0, 1.0] {
                let mut trial = k;
                trial[a] = (trial[a] + sign * step).clamp(0.0, k_edge);
                let value = stencil.lambda(&trial, volume);
                if value > lambda {
                    lambda = value;
                    k = trial;
                    improved = true;
                }
            }
        }
        if !improved {
            step *= 0.5;
        }
    }
    Ok(LatticeSpectrum {
        lambda_max: lambda,
        k_max: k,
        h_lambda_max: h * lambda,
        neighbours: stencil.neighbours,
    })
}

/// The largest stable time step (s) of the linear acoustic scheme on a uniform lattice:
/// `theta_max / (c0 lambda_max)` with `theta_max` the largest `omega dt` at which the
/// integrator's [`amplification`](Integrator::amplification) stays within `budget`
/// (2 for [`LeapFrog`](crate::LeapFrog) whatever the budget, to 1e-7).
///
/// Fails with [`Error::InvalidParameter`](crate::Error::InvalidParameter) for a
/// non-positive `h`, `dx` or `c0`, an invalid budget, or an integrator that does not
/// know its amplification factor (`name = "integrator"`).
///
/// ```
/// use sph_acoustics::{CubicSpline, LeapFrog, PredictorCorrector, stability::{max_stable_dt, GrowthBudget}};
/// let (dx, h, c0) = (0.04, 0.13, 340.0);
/// let lf = max_stable_dt(&CubicSpline, &LeapFrog::<f64, 1>::new(), h, dx, c0, GrowthBudget::default()).unwrap();
/// let pc = max_stable_dt(&CubicSpline, &PredictorCorrector::<f64, 1>::new(), h, dx, c0, GrowthBudget::over_steps(5000.0)).unwrap();
/// assert!(c0 * lf / h > 1.8 && pc < 0.2 * lf);
/// ```
pub fn max_stable_dt<T, const D: usize, K, I>(
    kernel: &K,
    integrator: &I,
    h: f64,
    dx: f64,
    c0: f64,
    budget: GrowthBudget,
) -> Result<f64>
where
    T: Real,
    K: Kernel<T, D>,
    I: Integrator<T, D>,
{
    positive("c0", c0)?;
    budget.validate()?;
    let spectrum = lattice_spectrum::<T, D, K>(kernel, h, dx)?;
    let theta = integrator_omega_dt(integrator, budget)?;
    Ok(theta / (c0 * spectrum.lambda_max))
}

/// The integrator's largest `omega dt` within `budget`, or an error if it has no
/// amplification factor.
pub(crate) fn integrator_omega_dt<T: Real, const D: usize, I: Integrator<T, D>>(
    integrator: &I,
    budget: GrowthBudget,
) -> Result<f64> {
    if integrator.amplification(0.0).is_none() {
        return Err(crate::Error::InvalidParameter {
            name: "integrator",
            value: f64::NAN,
            reason: "has no known amplification factor (Integrator::amplification)",
        });
    }
    Ok(stable_omega_dt(
        |theta| integrator.amplification(theta).unwrap_or(f64::INFINITY),
        budget,
    ))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::CubicSpline;

    #[test]
    fn phase_speed_long_wave_limits_and_symmetry() {
        use crate::kernel::WendlandC2;
        let (dx, h) = (0.1, 0.2);
        let k = 2.0 * core::f64::consts::PI / (2e5 * dx);
        // Long waves: the corrected operator is exact up to O((k h)^2), 1e-9 here.
        let corrected =
            lattice_phase_speed::<f64, 3, _>(&CubicSpline, h, dx, [k, 0.0, 0.0], true, None)
                .unwrap();
        assert!((corrected - 1.0).abs() < 1e-9, "{corrected}");
        let corrected =
            lattice_phase_speed::<f64, 2, _>(&WendlandC2, h, dx, [0.6 * k, 0.8 * k], true, None)
                .unwrap();
        assert!((corrected - 1.0).abs() < 1e-9, "{corrected}");
        // The symbol is even in each component: the same speed at +-k_x.
        let a =
            lattice_phase_speed::<f64, 2, _>(&CubicSpline, h, dx, [3.0, 1.0], false, None).unwrap();
        let b = lattice_phase_speed::<f64, 2, _>(&CubicSpline, h, dx, [-3.0, 1.0], false, None)
            .unwrap();
        assert!((a - b).abs() < 1e-14);
        // The leap-frog leads the phase, by (omega dt)^2 / 24 for small omega dt.
        let kw = 2.0 * core::f64::consts::PI / (20.0 * dx);
        let semi =
            lattice_phase_speed::<f64, 1, _>(&CubicSpline, h, dx, [kw], false, None).unwrap();
        let c = 0.5;
        let lf =
            lattice_phase_speed::<f64, 1, _>(&CubicSpline, h, dx, [kw], false, Some(c)).unwrap();
        let theta = c * h * semi * kw;
        assert!(((lf / semi - 1.0) / (theta * theta / 24.0) - 1.0).abs() < 1e-2);
        // Above the leap-frog's limit there is no phase speed; no wave, none either.
        assert!(
            lattice_phase_speed::<f64, 1, _>(&CubicSpline, h, dx, [kw], false, Some(50.0))
                .is_none()
        );
        assert!(
            lattice_phase_speed::<f64, 1, _>(&CubicSpline, h, dx, [0.0], false, None).is_none()
        );
    }

    #[test]
    fn symbol_is_minus_k_for_long_waves() {
        for &ratio in &[1.3, 2.0, 3.25, 4.0] {
            let dx = 0.01;
            let k = 2.0 * core::f64::consts::PI / (200.0 * dx);
            let g = lattice_symbol::<f64, 1, _>(&CubicSpline, ratio * dx, dx, [k]);
            assert!(
                (g[0] / -k - 1.0).abs() < 5e-2,
                "h/dx {ratio}: {}",
                g[0] / -k
            );
        }
    }

    #[test]
    fn the_lattice_limit_is_scale_free() {
        let a = lattice_spectrum::<f64, 1, _>(&CubicSpline, 3.25e-6, 1e-6).unwrap();
        let b = lattice_spectrum::<f64, 1, _>(&CubicSpline, 3.25e6, 1e6).unwrap();
        assert!((a.h_lambda_max / b.h_lambda_max - 1.0).abs() < 1e-9);
        assert_eq!(a.neighbours, 12);
    }

    #[test]
    fn two_and_three_dimensions_are_consistent() {
        // Along an axis in 2D/3D the symbol is not the 1D one (the kernels differ),
        // but all are O(1/h) and long waves see g = -k.
        for (lambda, name) in [
            (
                lattice_spectrum::<f64, 2, _>(&CubicSpline, 1.3, 1.0)
                    .unwrap()
                    .h_lambda_max,
                "2D",
            ),
            (
                lattice_spectrum::<f64, 3, _>(&CubicSpline, 1.3, 1.0)
                    .unwrap()
                    .h_lambda_max,
                "3D",
            ),
        ] {
            assert!(lambda > 0.5 && lambda < 3.0, "{name}: {lambda}");
        }
        let dx = 0.01;
        let k = 2.0 * core::f64::consts::PI / (100.0 * dx);
        let g = lattice_symbol::<f64, 2, _>(&CubicSpline, 2.0 * dx, dx, [k, 0.0]);
        assert!((g[0] / -k - 1.0).abs() < 1e-2 && g[1].abs() < 1e-12);
    }
}
