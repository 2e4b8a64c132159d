//! Smoothing kernels `W(r, h)` and a property checker for them.
//!
//! A kernel is a radial function with compact support that integrates to one. SPH
//! approximates a field and its gradient from neighbouring particles as
//!
//! $$ \langle f \rangle_i = \sum_j \frac{m_j}{\rho_j} f_j W(r_{ij}, h), \qquad
//!    \nabla_i W_{ij} = \frac{\mathbf x_{ij}}{r_{ij}} \frac{\partial W}{\partial r}(r_{ij}, h), $$
//!
//! with $\mathbf x_{ij} = \mathbf x_i - \mathbf x_j$ and $r_{ij} = |\mathbf x_{ij}|$.
//!
//! [`CubicSpline`] is the default; [`WendlandC2`], [`WendlandC4`] and
//! [`QuinticSpline`] are the alternatives; [`FourthOrder`] and [`LatticeTuned`] build
//! higher-order kernels from any of them. [`checks`] runs any [`Kernel`] through the same
//! property tests the crate runs on its own kernels.

pub mod checks;
mod cubic_spline;
mod fourth_order;
mod lattice_tuned;
mod quintic_spline;
mod wendland;

pub use cubic_spline::CubicSpline;
pub use fourth_order::FourthOrder;
pub use lattice_tuned::LatticeTuned;
pub use quintic_spline::QuinticSpline;
pub use wendland::{WendlandC2, WendlandC4};

use crate::scalar::Real;

/// `h^D` for the kernels' normalisation `sigma_D / h^D` (D = 1, 2, 3).
#[inline(always)]
pub(crate) fn powi_d<T: Real, const D: usize>(h: T) -> T {
    match D {
        1 => h,
        2 => h * h,
        _ => h * h * h,
    }
}

/// A radial smoothing kernel in `D` dimensions.
///
/// Implementations precompute their constants; the methods take the smoothing length `h`
/// (m) and the distance `r` (m), and return `W` in m^-D and `dW/dr` in m^-(D+1).
/// `value` and `dw_dr` must be zero for `r >= support_radius(h)`. Kernels are `Sync`
/// (shared between threads by the `parallel` feature); any plain-data kernel is.
///
/// The crate's kernels form `q = r * h.recip()` rather than `r / h`: inlined into a
/// pair loop the reciprocal is hoisted, so the loop multiplies instead of dividing once
/// per pair (division throughput bounds the gradient pass otherwise).
///
/// # Example: a user-defined kernel, run through the crate's checker
///
/// ```
/// use sph_acoustics::{Kernel, Real, kernel::checks};
///
/// /// The 1D kernel W = 3 (2 - q)^2 / (16 h) for q = r/h < 2: a toy, but a valid kernel
/// /// (normalised, zero with its derivative at the edge of its support).
/// struct Bell;
///
/// impl<T: Real> Kernel<T, 1> for Bell {
///     fn support_radius(&self, h: T) -> T { T::of(2.0) * h }
///     fn value(&self, r: T, h: T) -> T {
///         let q = r / h;
///         if q < T::of(2.0) { T::of(3.0 / 16.0) * (T::of(2.0) - q).powi(2) / h } else { T::zero() }
///     }
///     fn dw_dr(&self, r: T, h: T) -> T {
///         let q = r / h;
///         if q < T::of(2.0) && r > T::zero() { -T::of(3.0 / 8.0) * (T::of(2.0) - q) / (h * h) } else { T::zero() }
///     }
/// }
///
/// let h = 0.1_f64;
/// assert!((checks::normalisation::<f64, 1, _>(&Bell, h) - 1.0).abs() < 1e-9);
/// // Built-in sample points, plus any the caller adds.
/// assert!(checks::check_all::<f64, 1, _>(&Bell, h, &[]).is_ok());
/// assert!(checks::check_all::<f64, 1, _>(&Bell, h, &[[0.05], [0.13]]).is_ok());
/// ```
pub trait Kernel<T: Real, const D: usize>: Sync {
    /// Radius beyond which the kernel is zero (m), for example `2h` for the cubic spline.
    fn support_radius(&self, h: T) -> T;

    /// Kernel value `W(r, h)` in m^-D.
    fn value(&self, r: T, h: T) -> T;

    /// Radial derivative `dW/dr (r, h)` in m^-(D+1); zero at `r = 0` and beyond the support.
    fn dw_dr(&self, r: T, h: T) -> T;

    /// Gradient with respect to `x_i`: `xij / rij * dW/dr`, zero at `rij = 0`.
    ///
    /// `xij = x_i - x_j` and `rij = |xij|` are passed together because callers have both.
    /// Mirror images and probes call it; the pair lists ([`PairList`](crate::PairList))
    /// and the pair engine form the same radial gradient from [`dw_dr`](Self::dw_dr) and
    /// store only its factor, so an override must equal this default.
    #[inline(always)]
    fn gradient(&self, xij: [T; D], rij: T, h: T) -> [T; D] {
        let mut grad = [T::zero(); D];
        if rij > T::zero() {
            let factor = self.dw_dr(rij, h) / rij;
            for k in 0..D {
                grad[k] = xij[k] * factor;
            }
        }
        grad
    }
}
