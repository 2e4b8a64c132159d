//! Regions of space a scene assigns roles by: axis-aligned boxes, balls, half-spaces.

use crate::error::{finite, positive, Error, Result};
use crate::scalar::{dot, norm_squared, sub, Real};

/// A region of `D`-dimensional space: an axis-aligned box, a ball or a half-space.
///
/// Every region is closed (its boundary belongs to it). The constructors validate their
/// input, so a `Region` is always finite and non-empty.
///
/// ```
/// use sph_acoustics::lattice::Region;
///
/// let slab = Region::<f64, 2>::cuboid([0.0, 0.0], [2.0, 1.0]).unwrap();
/// assert!(slab.contains(&[1.0, 0.5]) && !slab.contains(&[2.5, 0.5]));
/// let ball = Region::<f64, 2>::ball([0.0, 0.0], 1.0).unwrap();
/// assert!(ball.contains(&[0.6, 0.6]) && !ball.contains(&[0.8, 0.8]));
/// let left = Region::<f64, 2>::half_space([0.0, 0.0], [-1.0, 0.0]).unwrap();
/// assert!(left.contains(&[-3.0, 7.0]) && left.bounds().is_none());
/// assert!(Region::<f64, 1>::cuboid([1.0], [1.0]).is_err());
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Region<T, const D: usize> {
    shape: Shape<T, D>,
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum Shape<T, const D: usize> {
    Cuboid { lo: [T; D], hi: [T; D] },
    Ball { centre: [T; D], radius: T },
    HalfSpace { point: [T; D], normal: [T; D] },
}

impl<T: Real, const D: usize> Region<T, D> {
    /// The box `lo <= x <= hi` (m), componentwise; needs `lo < hi` along every axis,
    /// all finite.
    pub fn cuboid(lo: [T; D], hi: [T; D]) -> Result<Self> {
        for k in 0..D {
            finite("box lo", lo[k].as_f64())?;
            finite("box hi", hi[k].as_f64())?;
            if hi[k] <= lo[k] {
                return Err(Error::InvalidParameter {
                    name: "box hi",
                    value: hi[k].as_f64(),
                    reason: "must be above box lo along every axis (the box is empty)",
                });
            }
        }
        Ok(Self {
            shape: Shape::Cuboid { lo, hi },
        })
    }

    /// The ball `|x - centre| <= radius` (m); `radius` finite and > 0.
    pub fn ball(centre: [T; D], radius: T) -> Result<Self> {
        for c in centre.iter() {
            finite("ball centre", c.as_f64())?;
        }
        positive("ball radius", radius.as_f64())?;
        Ok(Self {
            shape: Shape::Ball { centre, radius },
        })
    }

    /// The half-space `(x - point) . normal >= 0`: the side of the plane through
    /// `point` (m) that `normal` points to (normalised here; finite and non-zero).
    pub fn half_space(point: [T; D], normal: [T; D]) -> Result<Self> {
        for c in point.iter() {
            finite("half-space point", c.as_f64())?;
        }
        for c in normal.iter() {
            finite("half-space normal", c.as_f64())?;
        }
        let norm = norm_squared(&normal).sqrt();
        positive("|half-space normal|", norm.as_f64())?;
        let mut unit = normal;
        for c in unit.iter_mut() {
            *c = *c / norm;
        }
        Ok(Self {
            shape: Shape::HalfSpace {
                point,
                normal: unit,
            },
        })
    }

    /// Whether `x` (m) lies in the region (boundary included).
    #[inline]
    pub fn contains(&self, x: &[T; D]) -> bool {
        match &self.shape {
            Shape::Cuboid { lo, hi } => (0..D).all(|k| lo[k] <= x[k] && x[k] <= hi[k]),
            Shape::Ball { centre, radius } => norm_squared(&sub(x, centre)) <= *radius * *radius,
            Shape::HalfSpace { point, normal } => dot(&sub(x, point), normal) >= T::zero(),
        }
    }

    /// Whether the region is an axis-aligned box ([`cuboid`](Self::cuboid)).
    pub fn is_cuboid(&self) -> bool {
        matches!(self.shape, Shape::Cuboid { .. })
    }

    /// The smallest axis-aligned box `(lo, hi)` (m) holding the region; `None` for a
    /// half-space (unbounded).
    pub fn bounds(&self) -> Option<([T; D], [T; D])> {
        match &self.shape {
            Shape::Cuboid { lo, hi } => Some((*lo, *hi)),
            Shape::Ball { centre, radius } => {
                let (mut lo, mut hi) = (*centre, *centre);
                for k in 0..D {
                    lo[k] = centre[k] - *radius;
                    hi[k] = centre[k] + *radius;
                }
                Some((lo, hi))
            }
            Shape::HalfSpace { .. } => None,
        }
    }
}
