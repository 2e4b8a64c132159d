//! Kernels whose second moment vanishes, built from any kernel: the smoothing error of
//! an SPH sum falls from second to fourth order in `h`.

use super::{checks, Kernel};
use crate::scalar::Real;

/// The kernel `W4(r, h) = (a_D - b_D q^2) W(r, h)`, `q = r / h`, of a base kernel `W`,
/// with `a_D` and `b_D` chosen in each dimension `D` so that
///
/// $$ \int W_4 \, d^D x = 1, \qquad \int |\mathbf x|^2 W_4 \, d^D x = 0: $$
///
/// $a = M_4 / (M_0 M_4 - M_2^2)$, $b = M_2 / (M_0 M_4 - M_2^2)$ with the base kernel's
/// moments $M_n = \int q^n W \, d^D q$ (at `h = 1`). The SPH sum of a smooth field then
/// errs by $O(h^4)$ instead of $O(h^2)$, which is what limits standard SPH at 10 to 20
/// points per wavelength (see `docs/accuracy.md`). The price is a negative outer lobe:
/// `W4 < 0` for `q > sqrt(a/b)`, so [`checks::check_all`](super::checks::check_all)
/// reports [`Negative`](super::checks::KernelViolation::Negative) by design; the
/// symmetric SPH forms stay energy-conserving with any kernel.
///
/// ```
/// use sph_acoustics::{CubicSpline, FourthOrder, Kernel, kernel::checks};
/// let kernel = FourthOrder::new(CubicSpline);
/// assert!((checks::normalisation::<f64, 2, _>(&kernel, 0.1) - 1.0).abs() < 1e-9);
/// assert!(Kernel::<f64, 2>::value(&kernel, 0.19, 0.1) < 0.0); // the negative lobe
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FourthOrder<K> {
    base: K,
    /// `(a_D, b_D)` for `D` = 1, 2, 3.
    coefficients: [(f64, f64); 3],
}

impl<K> FourthOrder<K>
where
    K: Kernel<f64, 1> + Kernel<f64, 2> + Kernel<f64, 3>,
{
    /// The fourth-order kernel of `base`.
    pub fn new(base: K) -> Self {
        let coefficients = [
            coefficients::<1, K>(&base),
            coefficients::<2, K>(&base),
            coefficients::<3, K>(&base),
        ];
        Self { base, coefficients }
    }
}

impl<K> FourthOrder<K> {
    /// The base kernel.
    pub fn base(&self) -> &K {
        &self.base
    }

    /// `(a_D, b_D)` of dimension `D` (1 to 3).
    pub fn coefficients<const D: usize>(&self) -> (f64, f64) {
        const { assert!(D >= 1 && D <= 3, "FourthOrder supports D = 1, 2, 3") };
        self.coefficients[D - 1]
    }
}

impl<K> Default for FourthOrder<K>
where
    K: Kernel<f64, 1> + Kernel<f64, 2> + Kernel<f64, 3> + Default,
{
    fn default() -> Self {
        Self::new(K::default())
    }
}

/// `(a, b)` from the base kernel's moments in `D` dimensions at `h = 1`
/// ([`checks::radial_moment`]).
fn coefficients<const D: usize, K: Kernel<f64, D>>(base: &K) -> (f64, f64) {
    let [m0, m2, m4] = [0, 2, 4].map(|n| checks::radial_moment::<f64, D, K>(base, 1.0, n));
    let det = m0 * m4 - m2 * m2;
    (m4 / det, m2 / det)
}

impl<T: Real, const D: usize, K: Kernel<T, D>> Kernel<T, D> for FourthOrder<K> {
    #[inline(always)]
    fn support_radius(&self, h: T) -> T {
        self.base.support_radius(h)
    }

    #[inline(always)]
    fn value(&self, r: T, h: T) -> T {
        let (a, b) = self.coefficients::<D>();
        let q = r * h.recip();
        (T::of(a) - T::of(b) * q * q) * self.base.value(r, h)
    }

    #[inline(always)]
    fn dw_dr(&self, r: T, h: T) -> T {
        let (a, b) = self.coefficients::<D>();
        let inverse = h.recip();
        let q = r * inverse;
        (T::of(a) - T::of(b) * q * q) * self.base.dw_dr(r, h)
            - T::of(2.0 * b) * q * inverse * self.base.value(r, h)
    }
}

#[cfg(test)]
mod tests {
    use super::FourthOrder;
    use crate::kernel::{checks, CubicSpline, Kernel, QuinticSpline, WendlandC4};
    use crate::stability::lattice_phase_speed;

    /// The second moment, by the midpoint rule (independent of the quadrature the
    /// coefficients come from).
    fn second_moment<const D: usize, K: Kernel<f64, D>>(kernel: &K, h: f64) -> f64 {
        let (radius, n) = (kernel.support_radius(h), 200_000);
        let surface = [
            2.0,
            2.0 * core::f64::consts::PI,
            4.0 * core::f64::consts::PI,
        ][D - 1];
        (0..n)
            .map(|i| {
                let r = (i as f64 + 0.5) * radius / n as f64;
                kernel.value(r, h) * r.powi(D as i32 + 1)
            })
            .sum::<f64>()
            * surface
            * radius
            / n as f64
    }

    #[test]
    fn normalised_with_a_vanishing_second_moment_in_1d_2d_3d() {
        let h = 0.3;
        let cubic = FourthOrder::new(CubicSpline);
        let quintic = FourthOrder::new(QuinticSpline);
        let wendland = FourthOrder::new(WendlandC4);
        macro_rules! check {
            ($d:literal, $k:expr) => {{
                assert!((checks::normalisation::<f64, $d, _>(&$k, h) - 1.0).abs() < 1e-9);
                let base_moment = second_moment::<$d, _>($k.base(), h);
                assert!(second_moment::<$d, _>(&$k, h).abs() < 1e-8 * base_moment);
                // The derivative against a finite difference, and continuity at the edge.
                for q in [0.1, 0.7, 1.0, 1.3, 1.9] {
                    let r = q * h;
                    let e = 1e-6 * h;
                    let fd = (Kernel::<f64, $d>::value(&$k, r + e, h)
                        - Kernel::<f64, $d>::value(&$k, r - e, h))
                        / (2.0 * e);
                    let exact = Kernel::<f64, $d>::dw_dr(&$k, r, h);
                    assert!((fd - exact).abs() <= 1e-6 * exact.abs().max(1.0 / h.powi($d + 1)));
                }
                let edge = Kernel::<f64, $d>::support_radius(&$k, h) * (1.0 - 1e-9);
                assert!(Kernel::<f64, $d>::value(&$k, edge, h).abs() < 1e-9 / h.powi($d));
            }};
        }
        check!(1, cubic);
        check!(2, cubic);
        check!(3, cubic);
        check!(2, quintic);
        check!(3, wendland);
    }

    /// With the gradient correction (for the lattice error), the fourth-order cubic
    /// spline at h/dx 2 in 2D is within 0.2% of c0 at 20 points per wavelength and 2% at
    /// 10, along the axis and the diagonal, before the time-stepping error; standard SPH
    /// is 6% and 23% slow.
    #[test]
    fn fourth_order_cubic_spline_dispersion_in_2d() {
        let kernel = FourthOrder::new(CubicSpline);
        for (ppw, tolerance) in [(20.0, 2e-3), (10.0, 2e-2)] {
            let dx = 1.0 / ppw;
            let k = 2.0 * core::f64::consts::PI;
            for direction in [[1.0, 0.0], [core::f64::consts::FRAC_1_SQRT_2; 2]] {
                let kv = direction.map(|e| e * k);
                let ratio = lattice_phase_speed::<f64, 2, _>(&kernel, 2.0 * dx, dx, kv, true, None)
                    .unwrap();
                assert!(
                    (ratio - 1.0).abs() < tolerance,
                    "{ppw} ppw {direction:?}: {ratio}"
                );
                let standard =
                    lattice_phase_speed::<f64, 2, _>(&CubicSpline, 2.0 * dx, dx, kv, false, None)
                        .unwrap();
                assert!(1.0 - standard > 0.05);
            }
        }
    }
}
