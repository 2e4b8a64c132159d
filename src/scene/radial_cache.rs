//! The point-source scene's 2D drive: the exact cylindrical wave evaluated once per
//! distinct radius and time.

use std::collections::HashMap;
use std::sync::Mutex;

use crate::scalar::{norm_squared, sub, Real};
use crate::source::{CylindricalWave, Source};

/// A [`CylindricalWave`] whose fields are computed once per distinct radius at each
/// time: the driven particles of a lattice sit on few radii (eight points of a square
/// lattice share most of them), and each exact value is a quadrature of hundreds of
/// terms. The fields are bitwise those of the wave itself (the same expressions of the
/// same `|x - centre|^2`).
///
/// The cache holds the values of the latest time asked for; its memory is one entry per
/// distinct radius, reused from step to step.
pub(crate) struct CylindricalDrive<T: Real> {
    wave: CylindricalWave<T>,
    cache: Mutex<Cache<T>>,
}

/// The time of the cached values (`f64` bits) and, per `|x - centre|^2` (`f64` bits),
/// `(drho, u_r / r)`.
type Cache<T> = (u64, HashMap<u64, (T, T)>);

impl<T: Real> CylindricalDrive<T> {
    pub(crate) fn new(wave: CylindricalWave<T>) -> Self {
        Self {
            wave,
            cache: Mutex::new((f64::NAN.to_bits(), HashMap::new())),
        }
    }
}

impl<T: Real> Source<T, 2> for CylindricalDrive<T> {
    fn fields(&self, x: &[T; 2], t: T) -> (T, [T; 2]) {
        let d = sub(x, &self.wave.centre());
        let r2 = norm_squared(&d);
        if r2 == T::zero() {
            return (T::zero(), [T::zero(); 2]);
        }
        let mut cache = self
            .cache
            .lock()
            .unwrap_or_else(|poisoned| poisoned.into_inner());
        let (time, values) = &mut *cache;
        if *time != t.as_f64().to_bits() {
            *time = t.as_f64().to_bits();
            values.clear();
        }
        let (drho, ur) = *values.entry(r2.as_f64().to_bits()).or_insert_with(|| {
            let r = r2.sqrt();
            let (p, ur) = self.wave.pressure_and_radial_velocity(r, t);
            let c0 = self.wave.c0();
            (p / (c0 * c0), ur / r)
        });
        (drho, [d[0] * ur, d[1] * ur])
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::source::RampedTone;

    #[test]
    fn the_cached_drive_is_the_wave_bit_for_bit() {
        let w = 2.0 * core::f64::consts::PI * 340.0;
        let q = RampedTone::new(1e-3, w, 1.0 / 340.0).unwrap();
        let wave = CylindricalWave::new(q, [0.0; 2], 340.0, 1.2).unwrap();
        let drive = CylindricalDrive::new(wave);
        let dx = 0.05;
        for step in 0..4 {
            let t = 0.004 + step as f64 * 1e-4;
            for i in -6..=6 {
                for j in -6..=6 {
                    let x = [i as f64 * dx, j as f64 * dx];
                    assert_eq!(drive.fields(&x, t), wave.fields(&x, t));
                }
            }
            // Back to an earlier time: recomputed, not stale.
            assert_eq!(
                drive.fields(&[dx, 0.0], 0.004),
                wave.fields(&[dx, 0.0], 0.004)
            );
        }
    }
}
