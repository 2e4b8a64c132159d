//! A source combinator: two sources on the two sides of a plane.

use crate::error::{finite, positive, Result};
use crate::scalar::{dot, norm_squared, sub, Real};
use crate::source::Source;

/// Drives with `front` where `(x - point) . normal >= 0` and with `back` elsewhere, for
/// example a driven region at each end of a pipe. Nest it for more regions.
///
/// ```
/// use sph_acoustics::{NoSource, PlaneWave, Source, SplitSource};
///
/// let right = PlaneWave::<f64, 1>::new(1.0, 50.0, 340.0, 1.0, [-1.0]).unwrap();
/// let both = SplitSource::new([5.0], [1.0], right, NoSource).unwrap();
/// assert_eq!(both.fields(&[-1.0], 0.01), (0.0, [0.0]));
/// assert_eq!(both.fields(&[6.0], 0.01), right.fields(&[6.0], 0.01));
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SplitSource<T, const D: usize, A, B> {
    point: [T; D],
    normal: [T; D],
    front: A,
    back: B,
}

impl<T: Real, const D: usize, A, B> SplitSource<T, D, A, B> {
    /// `front` on the side of the plane through `point` (m) that `normal` points to,
    /// `back` on the other side; `normal` must be finite and non-zero.
    pub fn new(point: [T; D], normal: [T; D], front: A, back: B) -> Result<Self> {
        for c in point.iter().chain(normal.iter()) {
            finite("split plane", c.as_f64())?;
        }
        positive("|split normal|", norm_squared(&normal).sqrt().as_f64())?;
        Ok(Self {
            point,
            normal,
            front,
            back,
        })
    }
}

impl<T, const D: usize, A, B> Source<T, D> for SplitSource<T, D, A, B>
where
    T: Real,
    A: Source<T, D>,
    B: Source<T, D>,
{
    #[inline]
    fn fields(&self, x: &[T; D], t: T) -> (T, [T; D]) {
        if dot(&sub(x, &self.point), &self.normal) >= T::zero() {
            self.front.fields(x, t)
        } else {
            self.back.fields(x, t)
        }
    }
}
