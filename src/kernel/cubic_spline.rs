//! The Monaghan-Lattanzio cubic spline (M4) kernel.

use super::{powi_d, Kernel};
use crate::scalar::Real;

/// The cubic spline of Monaghan & Lattanzio (1985), support `2h`:
///
/// $$ W(r, h) = \frac{\sigma_D}{h^D} \begin{cases}
///   1 - \tfrac32 q^2 + \tfrac34 q^3 & 0 \le q < 1 \\\\
///   \tfrac14 (2 - q)^3 & 1 \le q < 2 \\\\
///   0 & q \ge 2 \end{cases}, \qquad q = r/h, $$
///
/// with $\sigma_1 = 2/3$, $\sigma_2 = 10/(7\pi)$, $\sigma_3 = 1/\pi$. The paper prints
/// $\alpha_1 = 1/h$, which belongs to the other common form of the same spline
/// ($\tfrac23 - q^2 + \tfrac12 q^3$); with the polynomial above it would integrate to 4/3
/// (see `docs/theory.md`).
///
/// Only `D` = 1, 2, 3 are supported; other dimensions fail to compile.
///
/// ```
/// use sph_acoustics::{CubicSpline, Kernel};
/// let w = Kernel::<f64, 1>::value(&CubicSpline, 0.0, 0.13);
/// assert!((w - 2.0 / (3.0 * 0.13)).abs() < 1e-12);
/// ```
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct CubicSpline;

impl CubicSpline {
    /// Normalisation `sigma_D` (dimensionless): `W = sigma_D / h^D * f(q)`.
    #[inline(always)]
    pub fn sigma<T: Real, const D: usize>() -> T {
        const { assert!(D >= 1 && D <= 3, "CubicSpline supports D = 1, 2, 3") };
        match D {
            1 => T::of(2.0 / 3.0),
            2 => T::of(10.0 / 7.0) * T::FRAC_1_PI(),
            _ => T::FRAC_1_PI(),
        }
    }
}

impl<T: Real, const D: usize> Kernel<T, D> for CubicSpline {
    #[inline(always)]
    fn support_radius(&self, h: T) -> T {
        T::of(2.0) * h
    }

    #[inline(always)]
    fn value(&self, r: T, h: T) -> T {
        let two = T::of(2.0);
        // Compare with 2h itself: r * (1/h) can round to either side of 2.
        if r >= two * h {
            return T::zero();
        }
        let q = r * h.recip();
        let f = if q < T::one() {
            T::one() - T::of(1.5) * q * q + T::of(0.75) * q * q * q
        } else {
            let s = (two - q).max(T::zero());
            T::of(0.25) * s * s * s
        };
        Self::sigma::<T, D>() / powi_d::<T, D>(h) * f
    }

    #[inline(always)]
    fn dw_dr(&self, r: T, h: T) -> T {
        let two = T::of(2.0);
        if r >= two * h {
            return T::zero();
        }
        let q = r * h.recip();
        let df = if q < T::one() {
            (T::of(-3.0) + T::of(2.25) * q) * q
        } else {
            let s = (two - q).max(T::zero());
            T::of(-0.75) * s * s
        };
        Self::sigma::<T, D>() / (powi_d::<T, D>(h) * h) * df
    }
}
