//! Wendland C2 and C4 kernels (support 2h), free of the pairing instability.

use super::{powi_d, Kernel};
use crate::scalar::Real;

/// The Wendland C2 kernel with support `2h`, $q = r/h$, $s = 1 - q/2$:
///
/// $$ W = \frac{\sigma_D}{h^D}\begin{cases} s^3 (1 + \tfrac32 q) & D = 1 \\\\
///    s^4 (1 + 2q) & D = 2, 3 \end{cases} \quad (q < 2), $$
///
/// $\sigma_1 = 5/8$, $\sigma_2 = 7/(4\pi)$, $\sigma_3 = 21/(16\pi)$ (Wendland 1995;
/// Dehnen & Aly 2012). Its Fourier transform is positive, so, unlike the B-splines, it
/// does not suffer the pairing instability at large `h/dx`.
///
/// ```
/// use sph_acoustics::{WendlandC2, kernel::checks};
/// assert!((checks::normalisation::<f64, 2, _>(&WendlandC2, 0.1) - 1.0).abs() < 1e-12);
/// ```
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct WendlandC2;

impl WendlandC2 {
    /// Normalisation `sigma_D`: `W = sigma_D / h^D * f(q)`.
    #[inline(always)]
    pub fn sigma<T: Real, const D: usize>() -> T {
        const { assert!(D >= 1 && D <= 3, "WendlandC2 supports D = 1, 2, 3") };
        match D {
            1 => T::of(5.0 / 8.0),
            2 => T::of(7.0 / 4.0) * T::FRAC_1_PI(),
            _ => T::of(21.0 / 16.0) * T::FRAC_1_PI(),
        }
    }
}

impl<T: Real, const D: usize> Kernel<T, D> for WendlandC2 {
    #[inline(always)]
    fn support_radius(&self, h: T) -> T {
        T::of(2.0) * h
    }

    #[inline(always)]
    fn value(&self, r: T, h: T) -> T {
        // Compare with 2h itself: r * (1/h) can round to either side of 2.
        if r >= T::of(2.0) * h {
            return T::zero();
        }
        let q = r * h.recip();
        let s = (T::one() - T::of(0.5) * q).max(T::zero());
        let f = if D == 1 {
            s * s * s * (T::one() + T::of(1.5) * q)
        } else {
            let s2 = s * s;
            s2 * s2 * (T::one() + T::of(2.0) * q)
        };
        Self::sigma::<T, D>() / powi_d::<T, D>(h) * f
    }

    #[inline(always)]
    fn dw_dr(&self, r: T, h: T) -> T {
        // Compare with 2h itself: r * (1/h) can round to either side of 2.
        if r >= T::of(2.0) * h {
            return T::zero();
        }
        let q = r * h.recip();
        let s = (T::one() - T::of(0.5) * q).max(T::zero());
        let df = if D == 1 {
            T::of(-3.0) * q * s * s
        } else {
            T::of(-5.0) * q * s * s * s
        };
        Self::sigma::<T, D>() / (powi_d::<T, D>(h) * h) * df
    }
}

/// The Wendland C4 kernel with support `2h`, $q = r/h$, $s = 1 - q/2$:
///
/// $$ W = \frac{\sigma_D}{h^D}\begin{cases} s^5 (1 + \tfrac52 q + 2 q^2) & D = 1 \\\\
///    s^6 (1 + 3q + \tfrac{35}{12} q^2) & D = 2, 3 \end{cases} \quad (q < 2), $$
///
/// $\sigma_1 = 3/4$, $\sigma_2 = 9/(4\pi)$, $\sigma_3 = 495/(256\pi)$. Smoother than C2
/// (more neighbours are needed for the same accuracy).
///
/// ```
/// use sph_acoustics::{WendlandC4, kernel::checks};
/// assert!((checks::normalisation::<f64, 3, _>(&WendlandC4, 0.1) - 1.0).abs() < 1e-12);
/// ```
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct WendlandC4;

impl WendlandC4 {
    /// Normalisation `sigma_D`: `W = sigma_D / h^D * f(q)`.
    #[inline(always)]
    pub fn sigma<T: Real, const D: usize>() -> T {
        const { assert!(D >= 1 && D <= 3, "WendlandC4 supports D = 1, 2, 3") };
        match D {
            1 => T::of(3.0 / 4.0),
            2 => T::of(9.0 / 4.0) * T::FRAC_1_PI(),
            _ => T::of(495.0 / 256.0) * T::FRAC_1_PI(),
        }
    }
}

impl<T: Real, const D: usize> Kernel<T, D> for WendlandC4 {
    #[inline(always)]
    fn support_radius(&self, h: T) -> T {
        T::of(2.0) * h
    }

    #[inline(always)]
    fn value(&self, r: T, h: T) -> T {
        // Compare with 2h itself: r * (1/h) can round to either side of 2.
        if r >= T::of(2.0) * h {
            return T::zero();
        }
        let q = r * h.recip();
        let s = (T::one() - T::of(0.5) * q).max(T::zero());
        let s2 = s * s;
        let f = if D == 1 {
            s2 * s2 * s * (T::one() + T::of(2.5) * q + T::of(2.0) * q * q)
        } else {
            s2 * s2 * s2 * (T::one() + T::of(3.0) * q + T::of(35.0 / 12.0) * q * q)
        };
        Self::sigma::<T, D>() / powi_d::<T, D>(h) * f
    }

    #[inline(always)]
    fn dw_dr(&self, r: T, h: T) -> T {
        // Compare with 2h itself: r * (1/h) can round to either side of 2.
        if r >= T::of(2.0) * h {
            return T::zero();
        }
        let q = r * h.recip();
        let s = (T::one() - T::of(0.5) * q).max(T::zero());
        let s2 = s * s;
        let df = if D == 1 {
            T::of(-3.5) * q * s2 * s2 * (T::one() + T::of(2.0) * q)
        } else {
            T::of(-7.0 / 3.0) * q * s2 * s2 * s * (T::of(2.0) + T::of(5.0) * q)
        };
        Self::sigma::<T, D>() / (powi_d::<T, D>(h) * h) * df
    }
}
