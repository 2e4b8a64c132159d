//! The quintic spline (M6) kernel, support 3h.

use super::{powi_d, Kernel};
use crate::scalar::Real;

/// The quintic spline of Morris (1996), support `3h`, $q = r/h$:
///
/// $$ W = \frac{\sigma_D}{h^D}\left[(3-q)_+^5 - 6(2-q)_+^5 + 15(1-q)_+^5\right], $$
///
/// with $\sigma_1 = 1/120$, $\sigma_2 = 7/(478\pi)$, $\sigma_3 = 1/(120\pi)$ (note: `3/(359 pi)`,
/// found in some texts, does not integrate to one). Closer to a Gaussian than the cubic
/// spline, at the cost of a wider support.
///
/// ```
/// use sph_acoustics::{Kernel, QuinticSpline};
/// assert_eq!(Kernel::<f64, 1>::support_radius(&QuinticSpline, 0.1), 0.30000000000000004);
/// ```
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct QuinticSpline;

impl QuinticSpline {
    /// Normalisation `sigma_D`: `W = sigma_D / h^D * f(q)`.
    #[inline(always)]
    pub fn sigma<T: Real, const D: usize>() -> T {
        const { assert!(D >= 1 && D <= 3, "QuinticSpline supports D = 1, 2, 3") };
        match D {
            1 => T::of(1.0 / 120.0),
            2 => T::of(7.0 / 478.0) * T::FRAC_1_PI(),
            _ => T::of(1.0 / 120.0) * T::FRAC_1_PI(),
        }
    }
}

#[inline(always)]
fn pow4<T: Real>(x: T) -> T {
    let x2 = x * x;
    x2 * x2
}

impl<T: Real, const D: usize> Kernel<T, D> for QuinticSpline {
    #[inline(always)]
    fn support_radius(&self, h: T) -> T {
        T::of(3.0) * h
    }

    #[inline(always)]
    fn value(&self, r: T, h: T) -> T {
        // Compare with 3h itself: (3h)/h can round to just below 3.
        if r >= T::of(3.0) * h {
            return T::zero();
        }
        let q = r * h.recip();
        let mut f = T::zero();
        for (offset, weight) in [(3.0, 1.0), (2.0, -6.0), (1.0, 15.0)] {
            let s = T::of(offset) - q;
            if s > T::zero() {
                f = f + T::of(weight) * pow4(s) * s;
            }
        }
        Self::sigma::<T, D>() / powi_d::<T, D>(h) * f
    }

    #[inline(always)]
    fn dw_dr(&self, r: T, h: T) -> T {
        if r >= T::of(3.0) * h {
            return T::zero();
        }
        let q = r * h.recip();
        let mut df = T::zero();
        for (offset, weight) in [(3.0, -5.0), (2.0, 30.0), (1.0, -75.0)] {
            let s = T::of(offset) - q;
            if s > T::zero() {
                df = df + T::of(weight) * pow4(s);
            }
        }
        Self::sigma::<T, D>() / (powi_d::<T, D>(h) * h) * df
    }
}
