//! A plane wall and the mirror map across it.

use crate::error::{finite, positive, Result};
use crate::scalar::{dot, norm_squared, sub, Real};

/// What a wall does to a sound wave.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum WallKind {
    /// Rigid (sound-hard): zero normal velocity, `dp/dn = 0`; pressure reflection
    /// coefficient +1. The image of a particle has the same `drho` and its velocity with
    /// the normal component reversed.
    Rigid,
    /// Pressure release (sound-soft): zero pressure; reflection coefficient -1. The image
    /// has `-drho` and the velocity with the tangential components reversed (in 1D: the
    /// same velocity).
    Soft,
}

/// A plane wall through `point` (m) with unit `normal` pointing into the fluid.
///
/// Fluid particles must lie on the side the normal points to (signed distance >= 0);
/// particles behind the wall get no image.
///
/// ```
/// use sph_acoustics::{Wall, WallKind};
///
/// // The right end of a pipe at x = 2 m, fluid on its left.
/// let wall = Wall::<f64, 1>::rigid([2.0], [-1.0]).unwrap();
/// assert_eq!(wall.signed_distance(&[1.5]), 0.5);
/// assert_eq!(wall.image_point(&[1.5]), [2.5]);
/// assert_eq!(wall.image_state(&[3.0], 0.1), ([-3.0], 0.1));
/// let soft = Wall::<f64, 1>::soft([2.0], [-1.0]).unwrap();
/// assert_eq!(soft.image_state(&[3.0], 0.1), ([3.0], -0.1));
/// assert!(Wall::<f64, 1>::rigid([0.0], [0.0]).is_err());
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Wall<T, const D: usize> {
    point: [T; D],
    normal: [T; D],
    kind: WallKind,
}

impl<T: Real, const D: usize> Wall<T, D> {
    /// A wall of `kind` through `point` (m) with `normal` pointing into the fluid
    /// (normalised here; must be finite and non-zero).
    pub fn new(point: [T; D], normal: [T; D], kind: WallKind) -> Result<Self> {
        for c in point.iter() {
            finite("wall point", c.as_f64())?;
        }
        for c in normal.iter() {
            finite("wall normal", c.as_f64())?;
        }
        let norm = norm_squared(&normal).sqrt();
        positive("|wall normal|", norm.as_f64())?;
        let mut unit = normal;
        for c in unit.iter_mut() {
            *c = *c / norm;
        }
        Ok(Self {
            point,
            normal: unit,
            kind,
        })
    }

    /// A rigid wall ([`WallKind::Rigid`]).
    pub fn rigid(point: [T; D], normal: [T; D]) -> Result<Self> {
        Self::new(point, normal, WallKind::Rigid)
    }

    /// A pressure-release wall ([`WallKind::Soft`]).
    pub fn soft(point: [T; D], normal: [T; D]) -> Result<Self> {
        Self::new(point, normal, WallKind::Soft)
    }

    /// A point on the wall (m).
    pub fn point(&self) -> [T; D] {
        self.point
    }

    /// The unit normal, pointing into the fluid.
    pub fn normal(&self) -> [T; D] {
        self.normal
    }

    /// Rigid or soft.
    pub fn kind(&self) -> WallKind {
        self.kind
    }

    /// Signed distance (m) of `x` from the wall, positive on the fluid side.
    #[inline(always)]
    pub fn signed_distance(&self, x: &[T; D]) -> T {
        dot(&sub(x, &self.point), &self.normal)
    }

    /// The mirror image of the point `x` (m) across the wall.
    #[inline(always)]
    pub fn image_point(&self, x: &[T; D]) -> [T; D] {
        let twice = T::of(2.0) * self.signed_distance(x);
        let mut out = *x;
        for k in 0..D {
            out[k] = x[k] - twice * self.normal[k];
        }
        out
    }

    /// The velocity (m/s) and density perturbation (kg/m^D) of the image of a particle
    /// with velocity `u` and perturbation `drho`.
    #[inline(always)]
    pub fn image_state(&self, u: &[T; D], drho: T) -> ([T; D], T) {
        let twice = T::of(2.0) * dot(u, &self.normal);
        let mut reflected = *u;
        for k in 0..D {
            reflected[k] = u[k] - twice * self.normal[k];
        }
        match self.kind {
            WallKind::Rigid => (reflected, drho),
            WallKind::Soft => {
                for c in reflected.iter_mut() {
                    *c = -*c;
                }
                (reflected, -drho)
            }
        }
    }
}
