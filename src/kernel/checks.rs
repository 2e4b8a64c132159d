//! Property checks any [`Kernel`] can be run through.
//!
//! These are the checks the crate's own kernels pass in its test suite (with `proptest`
//! generating the points and smoothing lengths); a user who writes a kernel calls
//! [`check_all`] the same way. Each check returns a [`KernelViolation`] saying which
//! property failed, where, and by how much.
//!
//! - normalisation: $\int W(|\mathbf x|, h)\, d^D x = 1$, computed by composite
//!   Gauss-Legendre quadrature of the radial integral $S_D \int_0^R W(r) r^{D-1} dr$;
//! - non-negativity: $W \ge 0$;
//! - compact support: $W = \partial W / \partial r = 0$ for $r \ge R$;
//! - symmetry and gradient antisymmetry: $W(\mathbf x) = W(-\mathbf x)$ and
//!   $\nabla W(\mathbf x_{ij}) = -\nabla W(\mathbf x_{ji})$;
//! - the derivative: `dw_dr` against a central finite difference of `value`;
//! - the gradient: zero at $r = 0$, parallel to $\mathbf x_{ij}$ with magnitude $|dW/dr|$;
//! - finiteness: a finite positive support radius, finite values and derivatives
//!   everywhere (NaN or infinity inside the support is a violation);
//! - continuity at the support edge: $W$ and $dW/dr$ tend to zero as $r \to R^-$.
//!
//! [`check_all`] always runs the checks at its own sample points (every distance
//! from 0 to beyond the support, along an oblique direction), and at the caller's.

use super::Kernel;
use crate::scalar::{norm_squared, Real};
use thiserror::Error;

/// A kernel property that does not hold.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum KernelViolation {
    /// The kernel does not integrate to one.
    #[error("normalisation: integral of W is {integral}, expected 1 (tolerance {tolerance})")]
    Normalisation {
        /// The computed integral.
        integral: f64,
        /// The tolerance used.
        tolerance: f64,
    },
    /// The kernel is negative somewhere.
    #[error("negative value W({r}) = {value}")]
    Negative {
        /// Distance (m).
        r: f64,
        /// The value found.
        value: f64,
    },
    /// The kernel or its derivative is non-zero at or beyond the support radius.
    #[error("non-zero beyond the support radius {support}: at r = {r}, W = {value}, dW/dr = {derivative}")]
    Support {
        /// Support radius (m).
        support: f64,
        /// Distance (m).
        r: f64,
        /// Kernel value there.
        value: f64,
        /// Derivative there.
        derivative: f64,
    },
    /// `W(x) != W(-x)` or `grad W(x) != -grad W(-x)`.
    #[error("symmetry broken at r = {r}: difference {difference}")]
    Symmetry {
        /// Distance (m).
        r: f64,
        /// Largest difference found.
        difference: f64,
    },
    /// `dw_dr` does not match a finite difference of `value`.
    #[error("dW/dr at r = {r} is {analytic}, a finite difference gives {finite_difference}")]
    Derivative {
        /// Distance (m).
        r: f64,
        /// `dw_dr` as implemented.
        analytic: f64,
        /// Central difference of `value`.
        finite_difference: f64,
    },
    /// The support radius is not finite and positive, or a value or derivative is NaN or
    /// infinite.
    #[error("non-finite or invalid {what} at r = {r}: {value}")]
    NonFinite {
        /// What is not finite: `support radius`, `W` or `dW/dr`.
        what: &'static str,
        /// Distance (m).
        r: f64,
        /// The value found.
        value: f64,
    },
    /// `W` or `dW/dr` does not tend to zero at the edge of the support.
    #[error("discontinuous at the support edge {support}: W = {value}, dW/dr = {derivative} just inside")]
    Discontinuous {
        /// Support radius (m).
        support: f64,
        /// `W` just inside the support.
        value: f64,
        /// `dW/dr` just inside the support.
        derivative: f64,
    },
    /// The gradient is not `xij / r * dW/dr` (or not zero at `r = 0`).
    #[error("gradient at r = {r} differs from xij/r dW/dr by {difference}")]
    Gradient {
        /// Distance (m).
        r: f64,
        /// Largest component difference.
        difference: f64,
    },
}

/// Surface area of the unit sphere in `D` dimensions: 2, 2 pi, 4 pi.
fn unit_sphere_area<T: Real, const D: usize>() -> T {
    match D {
        1 => T::of(2.0),
        2 => T::of(2.0) * T::PI(),
        3 => T::of(4.0) * T::PI(),
        _ => {
            // S_D = 2 pi^(D/2) / Gamma(D/2), by the recurrence S_{D+2} = 2 pi S_D / D.
            let mut area = if D % 2 == 0 {
                2.0 * core::f64::consts::PI
            } else {
                2.0
            };
            let mut d = if D % 2 == 0 { 2 } else { 1 };
            while d < D {
                area *= 2.0 * core::f64::consts::PI / d as f64;
                d += 2;
            }
            T::of(area)
        }
    }
}

/// The integral of the kernel over all of space, computed in `f64`-grade quadrature
/// (960 panels of 5-point Gauss-Legendre on the radial integral). A correct kernel
/// gives 1 to about machine precision of `T`.
pub fn normalisation<T: Real, const D: usize, K: Kernel<T, D>>(kernel: &K, h: T) -> T {
    T::of(radial_moment::<T, D, K>(kernel, h, 0))
}

/// The moment $\int |\mathbf x|^n W(|\mathbf x|, h)\, d^D x$ (m^n) by the quadrature of
/// [`normalisation`] (exact for polynomial pieces of degree up to 9 in `r` whose
/// breakpoints fall on panel edges, as the shipped splines' do). `n = 0` is the
/// normalisation; a kernel of second order has a positive second moment.
pub fn radial_moment<T: Real, const D: usize, K: Kernel<T, D>>(kernel: &K, h: T, n: i32) -> f64 {
    const NODES: [f64; 5] = [
        0.0,
        -0.538_469_310_105_683_1,
        0.538_469_310_105_683_1,
        -0.906_179_845_938_664,
        0.906_179_845_938_664,
    ];
    const WEIGHTS: [f64; 5] = [
        0.568_888_888_888_888_9,
        0.478_628_670_499_366_5,
        0.478_628_670_499_366_5,
        0.236_926_885_056_189_1,
        0.236_926_885_056_189_1,
    ];
    const PANELS: usize = 960;
    let support = kernel.support_radius(h).as_f64();
    let width = support / PANELS as f64;
    let mut sum = 0.0;
    for panel in 0..PANELS {
        let mid = (panel as f64 + 0.5) * width;
        for (node, weight) in NODES.iter().zip(WEIGHTS) {
            let r = mid + 0.5 * width * node;
            let w = kernel.value(T::of(r), h).as_f64();
            sum += weight * 0.5 * width * w * r.powi(D as i32 - 1 + n);
        }
    }
    sum * unit_sphere_area::<f64, D>()
}

/// The tolerances [`check_all`] uses for scalar type `T`, relative to the kernel's scale.
fn tolerances<T: Real>() -> (f64, f64) {
    let eps = T::epsilon().as_f64();
    // (normalisation, pointwise relative): quadrature is exact to ~1e-12 in f64; the
    // pointwise checks compare values of order sigma/h^D rounded in T.
    (eps.sqrt().min(1e-9).max(eps * 64.0), eps * 64.0)
}

/// Offsets at which [`check_all`] always checks a kernel of support `support`: 97
/// distances from 0 to 1.2 times the support (none on the support radius itself), along
/// a fixed oblique direction.
fn sample_points<T: Real, const D: usize>(support: T) -> impl Iterator<Item = [T; D]> {
    // A direction with unequal components, so that gradient components differ.
    let direction: [f64; D] = core::array::from_fn(|k| 1.0 + 0.37 * k as f64);
    let norm = direction.iter().map(|c| c * c).sum::<f64>().sqrt();
    (0..97).map(move |k| {
        let r = support.as_f64() * 1.2 * (k as f64 + 0.31) / 97.0;
        core::array::from_fn(|c| T::of(r * direction[c] / norm))
    })
}

/// Runs every check at built-in sample points and at the given points (offsets `xij`,
/// m), with smoothing length `h` (m).
///
/// Points may lie inside or outside the support. Returns the first violation found.
pub fn check_all<T: Real, const D: usize, K: Kernel<T, D>>(
    kernel: &K,
    h: T,
    points: &[[T; D]],
) -> Result<(), KernelViolation> {
    let support = kernel.support_radius(h);
    if !(support.is_finite() && support > T::zero()) {
        return Err(KernelViolation::NonFinite {
            what: "support radius",
            r: f64::NAN,
            value: support.as_f64(),
        });
    }
    let w0 = kernel.value(T::zero(), h);
    if !w0.is_finite() {
        return Err(KernelViolation::NonFinite {
            what: "W",
            r: 0.0,
            value: w0.as_f64(),
        });
    }
    for xij in sample_points::<T, D>(support).chain(points.iter().copied()) {
        let r = norm_squared(&xij).sqrt();
        for (what, value) in [("W", kernel.value(r, h)), ("dW/dr", kernel.dw_dr(r, h))] {
            if !value.is_finite() {
                return Err(KernelViolation::NonFinite {
                    what,
                    r: r.as_f64(),
                    value: value.as_f64(),
                });
            }
        }
    }
    let (tol_norm, tol_point) = tolerances::<T>();
    let integral = normalisation(kernel, h).as_f64();
    if (integral - 1.0).abs() > tol_norm {
        return Err(KernelViolation::Normalisation {
            integral,
            tolerance: tol_norm,
        });
    }
    // The kernel's scale: W(0) bounds W, and W(0)/h bounds dW/dr for the usual kernels.
    let w_scale = kernel
        .value(T::zero(), h)
        .abs()
        .as_f64()
        .max(f64::MIN_POSITIVE);
    let dw_scale = w_scale / h.as_f64();

    let zero_grad = kernel.gradient([T::zero(); D], T::zero(), h);
    let zero_diff = zero_grad
        .iter()
        .fold(0.0_f64, |m, g| m.max(g.as_f64().abs()));
    if zero_diff != 0.0 {
        return Err(KernelViolation::Gradient {
            r: 0.0,
            difference: zero_diff,
        });
    }
    for &r in &[support, support * T::of(1.000_001), support * T::of(1.5)] {
        support_holds(kernel, h, r, support)?;
    }
    // Just inside the edge: a smooth kernel is within a small power of the distance to
    // the edge of zero (the cubic spline, the 1e-4 below: 1e-12 of its scale in W, 1e-8
    // in dW/dr); a kernel cut off at R is of order its scale there.
    let inside = support * (T::one() - T::of(1e-4));
    let (value, derivative) = (kernel.value(inside, h), kernel.dw_dr(inside, h));
    if value.abs().as_f64() > 1e-3 * w_scale || derivative.abs().as_f64() > 1e-3 * dw_scale {
        return Err(KernelViolation::Discontinuous {
            support: support.as_f64(),
            value: value.as_f64(),
            derivative: derivative.as_f64(),
        });
    }

    for xij in sample_points::<T, D>(support).chain(points.iter().copied()) {
        let xij = &xij;
        let r = norm_squared(xij).sqrt();
        let value = kernel.value(r, h);
        if value < T::zero() {
            return Err(KernelViolation::Negative {
                r: r.as_f64(),
                value: value.as_f64(),
            });
        }
        if r >= support {
            support_holds(kernel, h, r, support)?;
        }
        let mut xji = *xij;
        for c in xji.iter_mut() {
            *c = -*c;
        }
        let grad_ij = kernel.gradient(*xij, r, h);
        let grad_ji = kernel.gradient(xji, r, h);
        let mut asym = (kernel.value(r, h) - value).abs().as_f64();
        for k in 0..D {
            asym = asym.max((grad_ij[k] + grad_ji[k]).abs().as_f64() / h.as_f64());
        }
        if asym > tol_point * w_scale {
            return Err(KernelViolation::Symmetry {
                r: r.as_f64(),
                difference: asym,
            });
        }
        let dwdr = kernel.dw_dr(r, h);
        if r > T::zero() {
            let mut diff = 0.0_f64;
            for k in 0..D {
                let expected = xij[k] / r * dwdr;
                diff = diff.max((grad_ij[k] - expected).abs().as_f64());
            }
            if diff > tol_point * dw_scale {
                return Err(KernelViolation::Gradient {
                    r: r.as_f64(),
                    difference: diff,
                });
            }
        }
        derivative_holds(kernel, h, r)?;
    }
    Ok(())
}

fn support_holds<T: Real, const D: usize, K: Kernel<T, D>>(
    kernel: &K,
    h: T,
    r: T,
    support: T,
) -> Result<(), KernelViolation> {
    let value = kernel.value(r, h);
    let derivative = kernel.dw_dr(r, h);
    if value != T::zero() || derivative != T::zero() {
        return Err(KernelViolation::Support {
            support: support.as_f64(),
            r: r.as_f64(),
            value: value.as_f64(),
            derivative: derivative.as_f64(),
        });
    }
    Ok(())
}

/// Compares `dw_dr` with a central difference of `value`, in `f64` arithmetic on the
/// kernel's own values. The step is `h * eps^(1/3)`, the error bound `eps^(2/3)` times
/// the derivative's scale, widened where the stencil straddles `r = 0` or the support.
fn derivative_holds<T: Real, const D: usize, K: Kernel<T, D>>(
    kernel: &K,
    h: T,
    r: T,
) -> Result<(), KernelViolation> {
    let eps = T::epsilon().as_f64();
    let hf = h.as_f64();
    let step = hf * eps.cbrt();
    let rf = r.as_f64();
    let support = kernel.support_radius(h).as_f64();
    if rf < 2.0 * step || (rf - support).abs() < 2.0 * step {
        return Ok(()); // the stencil would cross a point where W is not smooth
    }
    // Round the stencil points to T first, so the divisor is the step actually taken.
    let (r_plus, r_minus) = (T::of(rf + step), T::of(rf - step));
    let w_plus = kernel.value(r_plus, h).as_f64();
    let w_minus = kernel.value(r_minus, h).as_f64();
    let finite_difference = (w_plus - w_minus) / (r_plus.as_f64() - r_minus.as_f64());
    let analytic = kernel.dw_dr(r, h).as_f64();
    let scale = kernel.value(T::zero(), h).as_f64().abs() / hf;
    if (finite_difference - analytic).abs() > 100.0 * eps.powf(2.0 / 3.0) * scale {
        return Err(KernelViolation::Derivative {
            r: rf,
            analytic,
            finite_difference,
        });
    }
    Ok(())
}
