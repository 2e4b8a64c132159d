//! The geometry of the domain: open space, or a box periodic along some axes.
//!
//! Every separation `xij = x_i - x_j` the searches and the rate loops use comes from a
//! [`Domain`]. [`Open`] is plain subtraction (and compiles to exactly that, so the
//! default costs nothing); [`PeriodicBox`] applies the minimum-image convention along
//! its periodic axes.

use crate::error::{Error, Result};
use crate::scalar::Real;

/// How separations are measured: `xij = x_i - x_j`, possibly wrapped to the nearest
/// periodic image. Domains are `Sync` (shared between threads by the `parallel`
/// feature).
///
/// # Example
///
/// ```
/// use sph_acoustics::{Domain, Open, PeriodicBox};
///
/// assert_eq!(Open.xij(&[0.1_f64], &[0.9]), [0.1 - 0.9]);
/// let ring = PeriodicBox::new([0.0_f64], [1.0], [true]).unwrap();
/// let xij = ring.xij(&[0.1], &[0.9]);
/// assert!((xij[0] - 0.2).abs() < 1e-12); // through the boundary
/// ```
pub trait Domain<T: Real, const D: usize>: Sync {
    /// The separation `x_i - x_j` (m), wrapped to the nearest image along periodic axes.
    fn xij(&self, xi: &[T; D], xj: &[T; D]) -> [T; D];

    /// The periodic box, if any axis is periodic (`None` for open space).
    ///
    /// Contract: [`xij`](Self::xij) equals [`Open`]'s `xij` when this is `None` and the
    /// box's `xij` otherwise. The pair lists record only this box and form the
    /// separations of their rate loops with it ([`PairList`](crate::PairList)), so a
    /// domain with other separations must not be given to a simulation.
    fn periodic_box(&self) -> Option<&PeriodicBox<T, D>> {
        None
    }

    /// The distribution over ranks, for a distributed domain
    /// ([`Distributed`](crate::distributed::Distributed)); `None` (the default) for one
    /// process.
    fn distribution(&mut self) -> Option<&mut dyn crate::distributed::Distribution<T, D>> {
        None
    }

    /// [`distribution`](Self::distribution), read only.
    fn distribution_ref(&self) -> Option<&dyn crate::distributed::Distribution<T, D>> {
        None
    }
}

/// Open (unbounded, non-periodic) space: `xij = x_i - x_j`. The default.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Open;

impl<T: Real, const D: usize> Domain<T, D> for Open {
    #[inline(always)]
    fn xij(&self, xi: &[T; D], xj: &[T; D]) -> [T; D] {
        crate::scalar::sub(xi, xj)
    }
}

/// A box `[lo, hi)` (m), periodic along the axes marked `true` and open along the
/// others. Positions need not be inside the box: separations are wrapped to the nearest
/// image, `xij - L round(xij / L)`, with `L = hi - lo` (for separations below 2^51
/// box lengths in `f64`, 2^22 in `f32`).
///
/// The minimum image is the only image within reach when every interaction radius is
/// below `L / 2`; [`check_radius`](Self::check_radius) tests that.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PeriodicBox<T, const D: usize> {
    lo: [T; D],
    length: [T; D],
    periodic: [bool; D],
}

impl<T: Real, const D: usize> PeriodicBox<T, D> {
    /// A box from corner `lo` to corner `hi` (m), periodic along `periodic` axes. Every
    /// corner coordinate must be finite and `hi > lo` along periodic axes.
    pub fn new(lo: [T; D], hi: [T; D], periodic: [bool; D]) -> Result<Self> {
        let mut length = [T::zero(); D];
        for k in 0..D {
            crate::error::finite("lo", lo[k].as_f64())?;
            crate::error::finite("hi", hi[k].as_f64())?;
            length[k] = hi[k] - lo[k];
            if periodic[k] && (length[k].is_nan() || length[k] <= T::zero()) {
                return Err(Error::InvalidParameter {
                    name: "hi",
                    value: hi[k].as_f64(),
                    reason: "must be above lo along a periodic axis",
                });
            }
        }
        Ok(Self {
            lo,
            length,
            periodic,
        })
    }

    /// Lower corner (m).
    pub fn lo(&self) -> [T; D] {
        self.lo
    }

    /// Edge lengths `hi - lo` (m).
    pub fn length(&self) -> [T; D] {
        self.length
    }

    /// Which axes are periodic.
    pub fn periodic(&self) -> [bool; D] {
        self.periodic
    }

    /// Fails unless `radius < L / 2` along every periodic axis, so that a particle has
    /// at most one image within `radius` of another.
    pub fn check_radius(&self, radius: T) -> Result<()> {
        for k in 0..D {
            if self.periodic[k] && (radius.is_nan() || radius * T::of(2.0) >= self.length[k]) {
                return Err(Error::InvalidParameter {
                    name: "radius",
                    value: radius.as_f64(),
                    reason: "the search radius (kernel support plus skin) must be below half the periodic box length: h (h/dx) too large for the box",
                });
            }
        }
        Ok(())
    }

    /// The coordinate `x` wrapped into `[lo, hi)` along periodic axes.
    #[inline]
    pub fn wrap(&self, x: &[T; D]) -> [T; D] {
        let mut out = *x;
        for k in 0..D {
            if self.periodic[k] {
                let s = (x[k] - self.lo[k]) / self.length[k];
                let mut w = self.lo[k] + (s - s.floor()) * self.length[k];
                if w >= self.lo[k] + self.length[k] {
                    w = self.lo[k];
                }
                out[k] = w;
            }
        }
        out
    }
}

impl<T: Real, const D: usize> Domain<T, D> for PeriodicBox<T, D> {
    #[inline(always)]
    fn xij(&self, xi: &[T; D], xj: &[T; D]) -> [T; D] {
        // Rounds to the nearest integer by adding and subtracting 1.5 / epsilon (2^52
        // 1.5 in f64): branch-free and without the library call `round` costs in the
        // pair loops, exact for `|x| < 2^51` (2^22 in f32) box lengths. Ties (a separation
        // of exactly half the box) go to even; no interaction reaches that far.
        let magic = T::of(1.5) / T::epsilon();
        let mut d = crate::scalar::sub(xi, xj);
        for ((d, &periodic), &length) in d.iter_mut().zip(&self.periodic).zip(&self.length) {
            if periodic {
                let images = (*d / length + magic) - magic;
                *d = *d - length * images;
            }
        }
        d
    }

    fn periodic_box(&self) -> Option<&PeriodicBox<T, D>> {
        Some(self)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn minimum_image_is_the_nearest_image() {
        let b = PeriodicBox::new([0.0_f64, -1.0], [2.0, 1.0], [true, false]).unwrap();
        let xij = b.xij(&[1.9, 0.5], &[0.1, -0.5]);
        assert!((xij[0] - (-0.2)).abs() < 1e-12);
        assert!((xij[1] - 1.0).abs() < 1e-12, "open axis is not wrapped");
        // Far outside the box: still the nearest image.
        let xij = b.xij(&[10.05, 0.0], &[0.0, 0.0]);
        assert!((xij[0] - 0.05).abs() < 1e-12);
    }

    #[test]
    fn wrap_lands_in_the_box() {
        let b = PeriodicBox::new([-1.0_f64], [1.0], [true]).unwrap();
        for &x in &[-3.5, -1.0, 0.3, 1.0, 7.25] {
            let w = b.wrap(&[x])[0];
            assert!((-1.0..1.0).contains(&w), "{x} -> {w}");
            assert!(((w - x) / 2.0 - ((w - x) / 2.0).round()).abs() < 1e-12);
        }
    }

    #[test]
    fn radius_limit_and_bad_boxes_are_errors() {
        let b = PeriodicBox::new([0.0_f64], [1.0], [true]).unwrap();
        assert!(b.check_radius(0.49).is_ok());
        assert!(b.check_radius(0.5).is_err());
        assert!(PeriodicBox::new([0.0_f64], [0.0], [true]).is_err());
        assert!(PeriodicBox::new([0.0_f64], [f64::NAN], [false]).is_err());
    }
}
