//! The scalar type the crate is generic over.
//!
//! Every numerical type in the crate takes a `T: Real`. Both `f32` and `f64` implement it;
//! examples and tests default to `f64`.

use core::fmt::{Debug, Display};
use num_traits::{Float, FloatConst, FromPrimitive};

/// A floating-point scalar: `f32` or `f64` (or any type with the same capabilities).
///
/// It bundles the `num-traits` bounds the solver needs, plus `Send + Sync` so that
/// simulations can be moved across threads.
pub trait Real:
    Float + FloatConst + FromPrimitive + Debug + Display + Default + Send + Sync + 'static
{
    /// Converts an `f64` constant to this type (rounding to nearest for `f32`).
    #[inline(always)]
    fn of(value: f64) -> Self {
        // `from_f64` never fails for the float types this trait targets.
        Self::from_f64(value).unwrap_or_else(Self::nan)
    }

    /// Converts to `f64`, for error messages and reports.
    #[inline(always)]
    fn as_f64(self) -> f64 {
        self.to_f64().unwrap_or(f64::NAN)
    }
}

impl<T> Real for T where
    T: Float + FloatConst + FromPrimitive + Debug + Display + Default + Send + Sync + 'static
{
}

/// Squared Euclidean norm of a `D`-vector.
#[inline(always)]
pub fn norm_squared<T: Real, const D: usize>(v: &[T; D]) -> T {
    v.iter().fold(T::zero(), |acc, &c| acc + c * c)
}

/// Dot product of two `D`-vectors.
#[inline(always)]
pub fn dot<T: Real, const D: usize>(a: &[T; D], b: &[T; D]) -> T {
    let mut sum = T::zero();
    for k in 0..D {
        sum = sum + a[k] * b[k];
    }
    sum
}

/// Sum `a + b` of two `D`-vectors.
#[inline(always)]
pub fn add<T: Real, const D: usize>(a: &[T; D], b: &[T; D]) -> [T; D] {
    let mut out = *a;
    for k in 0..D {
        out[k] = a[k] + b[k];
    }
    out
}

/// Difference `a - b` of two `D`-vectors.
#[inline(always)]
pub fn sub<T: Real, const D: usize>(a: &[T; D], b: &[T; D]) -> [T; D] {
    let mut out = *a;
    for k in 0..D {
        out[k] = a[k] - b[k];
    }
    out
}
