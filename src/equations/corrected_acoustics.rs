//! Linear acoustics with the kernel gradient correction (first-order consistent SPH).

use super::{AcousticEquations, LinearAcoustics, Linearisation};
use crate::error::Result;
use crate::kernel::Kernel;
use crate::neighbor::NeighborList;
use crate::particles::{Particles, Role};
use crate::scalar::{dot, sub, Real};

/// Linearised acoustics with the kernel gradient correction (Bonet & Lok 1999; the
/// gradient part of CSPM, Chen et al. 1999): every kernel gradient of row `i` is
/// replaced by $\tilde\nabla_i W_{ij} = M_i^{-1} \nabla_i W_{ij}$ with the
/// renormalisation matrix
///
/// $$ M_i = \sum_j V_j\, (\mathbf x_j - \mathbf x_i) \otimes \nabla_i W_{ij}, \qquad V_j = m_j / \rho_j , $$
///
/// and the rates use the difference forms
///
/// $$ \frac{d\,\delta\rho_i}{dt} = \rho_i \sum_j V_j\, \mathbf u_{ij}\cdot\tilde\nabla_i W_{ij}, \qquad
///    \frac{d\mathbf u_i}{dt} = -\frac{1}{\rho_i} \sum_j V_j\, (p_j - p_i)\, \tilde\nabla_i W_{ij}, $$
///
/// which are exact for linear fields on any particle arrangement (first-order
/// consistency). On a uniform lattice this removes the lattice wave-speed error of
/// standard SPH at non-integer `h/dx` and makes the error of smooth waves fall like
/// `dx^2`; near truncated supports (free ends, the edge of a source region) it restores
/// the gradient that standard SPH underestimates. The price: `M_i` is built for every
/// row at every evaluation (about twice the work of [`LinearAcoustics`](super::LinearAcoustics)),
/// and momentum is no longer conserved exactly (the difference form is not
/// antisymmetric in each pair). A row whose `M_i` is singular (fewer neighbours than
/// dimensions) falls back to the uncorrected gradient.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CorrectedAcoustics<T> {
    /// The medium, equation of state and density factors (shared with the standard form).
    base: LinearAcoustics<T>,
}

impl<T: Real> CorrectedAcoustics<T> {
    /// Corrected equations with `rho0` (kg/m^D) and `c0` (m/s), both finite and positive,
    /// in the paper's linearisation.
    pub fn new(rho0: T, c0: T) -> Result<Self> {
        Ok(Self {
            base: LinearAcoustics::new(rho0, c0)?,
        })
    }

    /// The same equations with another [`Linearisation`].
    pub fn with_linearisation(mut self, linearisation: Linearisation) -> Self {
        self.base = self.base.with_linearisation(linearisation);
        self
    }

    #[inline(always)]
    fn density(&self, drho: T) -> T {
        self.base.density(drho)
    }

    /// `M_i^{-1}` for row `i` (identity where `M_i` is singular).
    #[inline(always)]
    fn inverse_correction<K: Kernel<T, D>, const D: usize>(
        &self,
        kernel: &K,
        h: T,
        particles: &Particles<T, D>,
        row: &[u32],
        i: usize,
    ) -> [[T; D]; D] {
        let (x, drho, mass) = (particles.x(), particles.drho(), particles.mass());
        let mut m = [[T::zero(); D]; D];
        for &j in row {
            let j = j as usize;
            let xij = sub(&x[i], &x[j]);
            let rij = dot(&xij, &xij).sqrt();
            let grad = kernel.gradient(xij, rij, h);
            let volume = mass[j] / self.density(drho[j]);
            for a in 0..D {
                for b in 0..D {
                    m[a][b] = m[a][b] - volume * xij[a] * grad[b];
                }
            }
        }
        invert(m).unwrap_or_else(identity)
    }
}

fn identity<T: Real, const D: usize>() -> [[T; D]; D] {
    let mut out = [[T::zero(); D]; D];
    for (a, row) in out.iter_mut().enumerate() {
        row[a] = T::one();
    }
    out
}

/// Inverse of a small matrix (D = 1, 2, 3), `None` if singular relative to its scale.
fn invert<T: Real, const D: usize>(m: [[T; D]; D]) -> Option<[[T; D]; D]> {
    let scale = m.iter().flatten().fold(T::zero(), |s, v| s.max(v.abs()));
    if scale.is_nan() || scale <= T::zero() || !scale.is_finite() {
        return None;
    }
    let tiny = T::epsilon() * T::of(1e3);
    let mut out = [[T::zero(); D]; D];
    match D {
        1 => {
            if m[0][0].abs() <= tiny * scale {
                return None;
            }
            out[0][0] = T::one() / m[0][0];
        }
        2 => {
            let det = m[0][0] * m[1][1] - m[0][1] * m[1][0];
            if det.abs() <= tiny * scale * scale {
                return None;
            }
            out[0][0] = m[1][1] / det;
            out[0][1] = -m[0][1] / det;
            out[1][0] = -m[1][0] / det;
            out[1][1] = m[0][0] / det;
        }
        3 => {
            let c = |r: usize, s: usize| {
                let (r1, r2) = ((r + 1) % 3, (r + 2) % 3);
                let (s1, s2) = ((s + 1) % 3, (s + 2) % 3);
                m[r1][s1] * m[r2][s2] - m[r1][s2] * m[r2][s1]
            };
            let det = m[0][0] * c(0, 0) + m[0][1] * c(0, 1) + m[0][2] * c(0, 2);
            if det.abs() <= tiny * scale * scale * scale {
                return None;
            }
            for (a, row) in out.iter_mut().enumerate() {
                for (b, v) in row.iter_mut().enumerate() {
                    *v = c(b, a) / det;
                }
            }
        }
        _ => return None,
    }
    Some(out)
}

#[inline(always)]
fn apply<T: Real, const D: usize>(m: &[[T; D]; D], v: [T; D]) -> [T; D] {
    let mut out = [T::zero(); D];
    for a in 0..D {
        for b in 0..D {
            out[a] = out[a] + m[a][b] * v[b];
        }
    }
    out
}

impl<T: Real, const D: usize> AcousticEquations<T, D> for CorrectedAcoustics<T> {
    #[inline(always)]
    fn pressure(&self, drho: T) -> T {
        AcousticEquations::<T, D>::pressure(&self.base, drho)
    }

    fn advects(&self) -> bool {
        AcousticEquations::<T, D>::advects(&self.base)
    }

    fn density_rate<K: Kernel<T, D>>(
        &self,
        kernel: &K,
        h: T,
        particles: &Particles<T, D>,
        neighbors: &NeighborList,
        out: &mut [T],
    ) -> u64 {
        let (x, u, drho, mass, role) = (
            particles.x(),
            particles.u(),
            particles.drho(),
            particles.mass(),
            particles.role(),
        );
        let mut pairs = 0u64;
        for (i, out_i) in out.iter_mut().enumerate() {
            *out_i = T::zero();
            if role[i] != Role::Fluid {
                continue;
            }
            let row = neighbors.neighbors(i);
            pairs += 2 * row.len() as u64;
            let m_inv = self.inverse_correction(kernel, h, particles, row, i);
            let mut sum = T::zero();
            for &j in row {
                let j = j as usize;
                let xij = sub(&x[i], &x[j]);
                let rij = dot(&xij, &xij).sqrt();
                let grad = apply(&m_inv, kernel.gradient(xij, rij, h));
                let uij = sub(&u[i], &u[j]);
                sum = sum + mass[j] / self.density(drho[j]) * dot(&uij, &grad);
            }
            *out_i = self.density(drho[i]) * sum;
        }
        pairs
    }

    fn velocity_rate<K: Kernel<T, D>>(
        &self,
        kernel: &K,
        h: T,
        particles: &Particles<T, D>,
        neighbors: &NeighborList,
        out: &mut [[T; D]],
    ) -> u64 {
        let (x, drho, mass, role) = (
            particles.x(),
            particles.drho(),
            particles.mass(),
            particles.role(),
        );
        let mut pairs = 0u64;
        for (i, out_i) in out.iter_mut().enumerate() {
            *out_i = [T::zero(); D];
            if role[i] != Role::Fluid {
                continue;
            }
            let row = neighbors.neighbors(i);
            pairs += 2 * row.len() as u64;
            let m_inv = self.inverse_correction(kernel, h, particles, row, i);
            let pi = AcousticEquations::<T, D>::pressure(self, drho[i]);
            let mut sum = [T::zero(); D];
            for &j in row {
                let j = j as usize;
                let xij = sub(&x[i], &x[j]);
                let rij = dot(&xij, &xij).sqrt();
                let grad = kernel.gradient(xij, rij, h);
                let pj = AcousticEquations::<T, D>::pressure(self, drho[j]);
                let factor = mass[j] / self.density(drho[j]) * (pj - pi);
                for k in 0..D {
                    sum[k] = sum[k] + factor * grad[k];
                }
            }
            let corrected = apply(&m_inv, sum);
            let inv_rho = T::one() / self.density(drho[i]);
            for k in 0..D {
                out_i[k] = -corrected[k] * inv_rho;
            }
        }
        pairs
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    #[allow(clippy::needless_range_loop)] // index notation is clearer for M M^-1 = I
    fn inverse_of_small_matrices() {
        let m2: [[f64; 2]; 2] = [[2.0, 1.0], [1.0, 3.0]];
        let i2 = invert(m2).unwrap();
        for (a, row) in m2.iter().enumerate() {
            for b in 0..2 {
                let v: f64 = (0..2).map(|k| row[k] * i2[k][b]).sum();
                assert!((v - if a == b { 1.0 } else { 0.0 }).abs() < 1e-15);
            }
        }
        let m3: [[f64; 3]; 3] = [[4.0, 1.0, 0.5], [1.0, 3.0, 0.2], [0.5, 0.2, 2.0]];
        let i3 = invert(m3).unwrap();
        for (a, row) in m3.iter().enumerate() {
            for b in 0..3 {
                let v: f64 = (0..3).map(|k| row[k] * i3[k][b]).sum();
                assert!((v - if a == b { 1.0 } else { 0.0 }).abs() < 1e-14);
            }
        }
        assert!(invert([[0.0f64]]).is_none());
        assert!(invert([[1.0f64, 2.0], [2.0, 4.0]]).is_none());
    }
}
