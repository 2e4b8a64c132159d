//! Kernels tuned on the lattice: the corrected gradient of a lattice of particles errs
//! at fourth order in `k dx`, in every direction.

use super::{checks, Kernel};
use crate::error::{Error, Result};
use crate::scalar::Real;

/// The kernel `W_t(r, h) = (c_0 + c_2 q^2 + c_4 q^4) W(r, h)`, `q = r / h`, of a base
/// kernel `W`, with the coefficients chosen in each dimension `D` for particles on the
/// square or cubic lattice of spacing `dx = h / h_over_dx`.
///
/// On a lattice the corrected gradient of a plane wave $e^{i\mathbf k\cdot\mathbf x}$
/// is $i L \sum_j V\,\sin(\mathbf k\cdot\mathbf x_j)\,\mathbf w_j$ with
/// $\mathbf w_j = -\nabla W_t(\mathbf x_j)$ and $L^{-1} = \sum_j V \mathbf x_j\otimes\mathbf w_j$.
/// Expanding the sine, its relative error along a unit direction $\hat{\mathbf k}$ is
///
/// $$ -\frac{|\mathbf k|^2}{6}\,\frac{\sum_j w_j (\hat{\mathbf k}\cdot\mathbf x_j)^4}{\sum_j w_j (\hat{\mathbf k}\cdot\mathbf x_j)^2} + O(|\mathbf k|^4),
///    \qquad w_j = -\frac{1}{r_j}\frac{\partial W_t}{\partial r}(r_j), $$
///
/// and on the lattice's cubic symmetry the fourth moment $\sum_j w_j
/// (\hat{\mathbf k}\cdot\mathbf x_j)^4$ has two invariants. Since $w_j$ is linear in
/// $(c_0, c_2, c_4)$, making it vanish along the axis and along the diagonal is a
/// linear system: $c_2/c_0$ and $c_4/c_0$ solve it (in 1D one condition, $c_4 = 0$: the
/// fourth-order central difference), and $c_0$ normalises $\int W_t\, d^D x = 1$. The
/// phase error of the corrected operators (with
/// [`AdjointCorrectedAcoustics`](crate::AdjointCorrectedAcoustics) or
/// [`CorrectedAcoustics`](crate::CorrectedAcoustics)) is then fourth order on the
/// lattice, in every direction: with the cubic spline at h/dx 1.3 the semi-discrete phase
/// speed is within 0.6% of c0 at 10 points per wavelength and 0.04% at 20 in 2D and 3D
/// (the leap-frog's lead cancels part of the lag), with the support and
/// the neighbours of the standard kernel at the same h/dx. Without the correction, or
/// off the lattice, the kernel is a consistent smoothing kernel like any other (the
/// correction keeps linear fields exact on any arrangement); at another h/dx than its
/// own the tuning is lost.
///
/// Like [`FourthOrder`](super::FourthOrder) it has negative parts (the weights of the
/// fourth-order difference), so [`checks::check_all`] reports
/// [`Negative`](checks::KernelViolation::Negative) by design.
///
/// ```
/// use sph_acoustics::{CubicSpline, Kernel, LatticeTuned, kernel::checks};
/// let kernel = LatticeTuned::new(CubicSpline, 1.3)?;
/// assert!((checks::normalisation::<f64, 3, _>(&kernel, 0.1) - 1.0).abs() < 1e-9);
/// assert_eq!(kernel.h_over_dx(), 1.3);
/// # Ok::<(), sph_acoustics::Error>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LatticeTuned<K> {
    base: K,
    h_over_dx: f64,
    /// `(c_0, c_2, c_4)` for `D` = 1, 2, 3.
    coefficients: [[f64; 3]; 3],
}

impl<K> LatticeTuned<K>
where
    K: Kernel<f64, 1> + Kernel<f64, 2> + Kernel<f64, 3>,
{
    /// `base` tuned for the lattice of spacing `h / h_over_dx`.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] (`h_ratio`, the ratio h/dx) if it is not finite and in `[1, 4]`, or
    /// if the tuned gradient has a non-positive second moment on the lattice (no
    /// consistent operator: the support holds too few lattice neighbours).
    pub fn new(base: K, h_over_dx: f64) -> Result<Self> {
        if !(h_over_dx.is_finite() && (1.0..=4.0).contains(&h_over_dx)) {
            return Err(Error::InvalidParameter {
                name: "h_ratio",
                value: h_over_dx,
                reason: "must be finite and within [1, 4]",
            });
        }
        let coefficients = [
            tune::<1, K>(&base, h_over_dx)?,
            tune::<2, K>(&base, h_over_dx)?,
            tune::<3, K>(&base, h_over_dx)?,
        ];
        Ok(Self {
            base,
            h_over_dx,
            coefficients,
        })
    }
}

impl<K> LatticeTuned<K> {
    /// The base kernel.
    pub fn base(&self) -> &K {
        &self.base
    }

    /// The `h / dx` the kernel is tuned for.
    pub fn h_over_dx(&self) -> f64 {
        self.h_over_dx
    }

    /// `(c_0, c_2, c_4)` of dimension `D` (1 to 3).
    pub fn coefficients<const D: usize>(&self) -> [f64; 3] {
        const { assert!(D >= 1 && D <= 3, "LatticeTuned supports D = 1, 2, 3") };
        self.coefficients[D - 1]
    }
}

/// The lattice vectors (in units of `dx`) within the support of `base` at `h = h_over_dx`,
/// with `-(1/r) dW/dr` split into its parts from `(c_0, c_2, c_4)`: calls
/// `visit(n, [w_0, w_2, w_4])`.
fn lattice_weights<const D: usize, K: Kernel<f64, D>>(
    base: &K,
    h_over_dx: f64,
    mut visit: impl FnMut([f64; D], [f64; 3]),
) {
    let h = h_over_dx;
    let support = base.support_radius(h);
    for index in crate::lattice::cube_indices::<D>(support.ceil() as i64) {
        let n = index.map(|i| i as f64);
        let r = n.iter().map(|v| v * v).sum::<f64>().sqrt();
        if r > 0.0 && r < support {
            let q = r / h;
            let (w, dw) = (base.value(r, h), base.dw_dr(r, h));
            // d/dr of q^2 W and q^4 W.
            let d2 = 2.0 * q / h * w + q * q * dw;
            let d4 = 4.0 * q.powi(3) / h * w + q.powi(4) * dw;
            visit(n, [-dw / r, -d2 / r, -d4 / r]);
        }
    }
}

/// `(c_0, c_2, c_4)` in `D` dimensions.
fn tune<const D: usize, K: Kernel<f64, D>>(base: &K, h_over_dx: f64) -> Result<[f64; 3]> {
    // Fourth moments along the axis and the diagonal, and the axis's second moment.
    let diagonal = 1.0 / (D as f64).sqrt();
    let (mut axis4, mut diagonal4, mut axis2) = ([0.0; 3], [0.0; 3], [0.0; 3]);
    lattice_weights::<D, K>(base, h_over_dx, |n, w| {
        let along_diagonal: f64 = n.iter().sum::<f64>() * diagonal;
        for p in 0..3 {
            axis4[p] += w[p] * n[0].powi(4);
            diagonal4[p] += w[p] * along_diagonal.powi(4);
            axis2[p] += w[p] * n[0] * n[0];
        }
    });
    // c_0 = 1: solve for c_2 (and c_4 in 2D and 3D).
    let (c2, c4) = if D == 1 {
        (-axis4[0] / axis4[1], 0.0)
    } else {
        let det = axis4[1] * diagonal4[2] - axis4[2] * diagonal4[1];
        let c2 = (-axis4[0] * diagonal4[2] + axis4[2] * diagonal4[0]) / det;
        let c4 = (-axis4[1] * diagonal4[0] + axis4[0] * diagonal4[1]) / det;
        (c2, c4)
    };
    let second = axis2[0] + c2 * axis2[1] + c4 * axis2[2];
    if !(c2.is_finite() && c4.is_finite() && second > 0.0) {
        return Err(Error::InvalidParameter {
            name: "h_ratio",
            value: h_over_dx,
            reason: "the tuned gradient has no positive second moment on this lattice",
        });
    }
    let [m0, m2, m4] = [0, 2, 4].map(|n| checks::radial_moment::<f64, D, K>(base, 1.0, n));
    let integral = m0 + c2 * m2 + c4 * m4;
    Ok([1.0 / integral, c2 / integral, c4 / integral])
}

impl<T: Real, const D: usize, K: Kernel<T, D>> Kernel<T, D> for LatticeTuned<K> {
    #[inline(always)]
    fn support_radius(&self, h: T) -> T {
        self.base.support_radius(h)
    }

    #[inline(always)]
    fn value(&self, r: T, h: T) -> T {
        let [c0, c2, c4] = self.coefficients::<D>();
        let q = r * h.recip();
        let q2 = q * q;
        (T::of(c0) + q2 * (T::of(c2) + T::of(c4) * q2)) * self.base.value(r, h)
    }

    #[inline(always)]
    fn dw_dr(&self, r: T, h: T) -> T {
        let [c0, c2, c4] = self.coefficients::<D>();
        let inverse = h.recip();
        let q = r * inverse;
        let q2 = q * q;
        let polynomial = T::of(c0) + q2 * (T::of(c2) + T::of(c4) * q2);
        let slope = q * inverse * (T::of(2.0 * c2) + T::of(4.0 * c4) * q2);
        polynomial * self.base.dw_dr(r, h) + slope * self.base.value(r, h)
    }
}

#[cfg(test)]
mod tests {
    use super::LatticeTuned;
    use crate::kernel::{checks, CubicSpline, Kernel};
    use crate::stability::lattice_phase_speed;
    use core::f64::consts::PI;

    /// Normalised, with the derivative matching a finite difference.
    #[test]
    fn normalised_and_differentiable() {
        let kernel = LatticeTuned::new(CubicSpline, 1.3).unwrap();
        let h = 0.2;
        macro_rules! check {
            ($d:literal) => {{
                assert!((checks::normalisation::<f64, $d, _>(&kernel, h) - 1.0).abs() < 1e-9);
                for q in [0.1, 0.7, 1.0, 1.3, 1.9] {
                    let (r, e) = (q * h, 1e-6 * h);
                    let fd = (Kernel::<f64, $d>::value(&kernel, r + e, h)
                        - Kernel::<f64, $d>::value(&kernel, r - e, h))
                        / (2.0 * e);
                    let exact = Kernel::<f64, $d>::dw_dr(&kernel, r, h);
                    assert!((fd - exact).abs() <= 1e-6 * exact.abs().max(1.0 / h.powi($d + 1)));
                }
            }};
        }
        check!(1);
        check!(2);
        check!(3);
    }

    /// In 1D at h/dx 1.3 the tuned gradient is the fourth-order central difference.
    #[test]
    fn one_dimension_gives_the_fourth_order_difference() {
        let kernel = LatticeTuned::new(CubicSpline, 1.3).unwrap();
        let k = 2.0 * PI / 10.0; // 10 points per wavelength at dx = 1
        let ratio = lattice_phase_speed::<f64, 1, _>(&kernel, 1.3, 1.0, [k], true, None).unwrap();
        let difference = (8.0 * k.sin() - (2.0 * k).sin()) / 6.0 / k;
        approx::assert_relative_eq!(ratio, difference, max_relative = 1e-12);
    }

    /// The semi-discrete phase error with the correction falls at fourth order in every
    /// direction (by about 16 from 20 to 40 points per wavelength) and is below 0.6% at
    /// 10 and 0.04% at 20.
    #[test]
    fn fourth_order_phase_error_in_2d_and_3d() {
        let kernel = LatticeTuned::new(CubicSpline, 1.3).unwrap();
        fn error<const D: usize>(kernel: &LatticeTuned<CubicSpline>, ppw: f64, e: [f64; D]) -> f64 {
            let k = e.map(|v| v * 2.0 * PI / ppw);
            lattice_phase_speed::<f64, D, _>(kernel, 1.3, 1.0, k, true, None).unwrap() - 1.0
        }
        let s = core::f64::consts::FRAC_1_SQRT_2;
        let t = 1.0 / 3f64.sqrt();
        let (a, b) = (0.3f64.cos(), 0.3f64.sin());
        for e in [[1.0, 0.0], [s, s], [a, b]] {
            assert!(error::<2>(&kernel, 10.0, e).abs() < 6e-3);
            assert!(error::<2>(&kernel, 20.0, e).abs() < 4e-4);
            let fall = error::<2>(&kernel, 20.0, e) / error::<2>(&kernel, 40.0, e);
            assert!((12.0..20.0).contains(&fall), "{e:?}: {fall}");
        }
        for e in [[1.0, 0.0, 0.0], [s, s, 0.0], [t, t, t], [a * a, a * b, b]] {
            assert!(error::<3>(&kernel, 10.0, e).abs() < 6e-3);
            assert!(error::<3>(&kernel, 20.0, e).abs() < 4e-4);
            let fall = error::<3>(&kernel, 20.0, e) / error::<3>(&kernel, 40.0, e);
            assert!((12.0..20.0).contains(&fall), "{e:?}: {fall}");
        }
    }

    #[test]
    fn bad_ratios_are_refused() {
        for r in [f64::NAN, 0.5, 5.0, f64::INFINITY] {
            assert!(LatticeTuned::new(CubicSpline, r).is_err());
        }
    }
}
