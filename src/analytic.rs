//! Exact solutions used by the examples and tests.

use crate::error::{finite, positive, Result};
use crate::scalar::Real;

/// The paper's pipe problem: a plane wave $p_A \sin(\omega t - k x)$ entering the quiet
/// region `x >= x_front` at `t = 0` and running to the right at `c0`:
///
/// $$ p(x, t) = \begin{cases} p_A \sin(\omega t - k x) & x \le x_f + c_0 t \\\\
///    0 & x > x_f + c_0 t \end{cases} $$
///
/// The field has a kink (a jump in slope) at the front, which is where most of the SPH
/// error of the paper's base case sits.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PipeSolution<T> {
    /// Pressure amplitude `pA` (Pa).
    pub amplitude: T,
    /// Angular frequency `w` (rad/s).
    pub omega: T,
    /// Sound speed `c0` (m/s).
    pub c0: T,
    /// Where the front is at `t = 0` (m); 0 in the paper.
    pub x_front: T,
}

impl<T: Real> PipeSolution<T> {
    /// Validated constructor.
    pub fn new(amplitude: T, omega: T, c0: T, x_front: T) -> Result<Self> {
        finite("amplitude", amplitude.as_f64())?;
        finite("omega", omega.as_f64())?;
        positive("c0", c0.as_f64())?;
        finite("x_front", x_front.as_f64())?;
        Ok(Self {
            amplitude,
            omega,
            c0,
            x_front,
        })
    }

    /// Position of the wave front at time `t` (m).
    pub fn front(&self, t: T) -> T {
        self.x_front + self.c0 * t
    }

    /// Exact pressure (Pa) at `x` (m) and `t` (s).
    pub fn pressure(&self, x: T, t: T) -> T {
        if x > self.front(t) {
            T::zero()
        } else {
            self.amplitude * (self.omega * t - self.omega / self.c0 * x).sin()
        }
    }
}
