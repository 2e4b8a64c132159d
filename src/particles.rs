//! Particle storage: a struct of arrays.

use crate::error::{Error, Result};
use crate::scalar::Real;

/// What the solver does with a particle.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Role {
    /// Integrated in time from the equations.
    Fluid,
    /// Prescribed every step by the scene's source (the paper's `x < 0` region): its
    /// `drho` and `u` come from the source at its current position, it contributes to
    /// its neighbours' rates, and it moves with its prescribed velocity when the
    /// equations advect particles. Its fields are not integrated.
    Driven,
    /// A copy of a fluid particle that another rank of a distributed run owns
    /// ([`distributed`](crate::distributed)): its fields come from its owner before every
    /// rate evaluation, it contributes to its neighbours' rates, and it is neither
    /// integrated nor driven. Only the distributed build makes such particles.
    Halo,
}

/// Particles in `D` dimensions, stored as a struct of arrays.
///
/// Fields, one entry per particle:
/// - `x`: position (m);
/// - `u`: velocity (m/s);
/// - `drho`: density perturbation `rho - rho0` (kg/m^D);
/// - `mass` (kg; in 1D kg per unit cross-section), usually `rho0 * dx^D`;
/// - `role`: [`Role::Fluid`] or [`Role::Driven`] ([`Role::Halo`] in distributed runs).
///
/// The pressure is derived from `drho` by the equations' equation of state, never
/// stored. Lengths are fixed at construction; the arrays can be read and written in
/// place, not resized.
#[derive(Debug, Clone, PartialEq)]
pub struct Particles<T, const D: usize> {
    x: Vec<[T; D]>,
    u: Vec<[T; D]>,
    drho: Vec<T>,
    mass: Vec<T>,
    role: Vec<Role>,
}

/// Mutable views of the integrated fields, borrowed together.
#[derive(Debug)]
pub struct FieldsMut<'a, T, const D: usize> {
    /// Positions (m).
    pub x: &'a mut [[T; D]],
    /// Velocities (m/s).
    pub u: &'a mut [[T; D]],
    /// Density perturbations (kg/m^D).
    pub drho: &'a mut [T],
    /// Roles (read only).
    pub role: &'a [Role],
}

impl<T: Real, const D: usize> Particles<T, D> {
    /// Builds particles from their fields; all arrays must have the same length, and
    /// every value must be finite, every mass positive.
    pub fn new(
        x: Vec<[T; D]>,
        u: Vec<[T; D]>,
        drho: Vec<T>,
        mass: Vec<T>,
        role: Vec<Role>,
    ) -> Result<Self> {
        let n = x.len();
        for (name, len) in [
            ("u", u.len()),
            ("drho", drho.len()),
            ("mass", mass.len()),
            ("role", role.len()),
        ] {
            if len != n {
                return Err(Error::LengthMismatch {
                    name,
                    expected: n,
                    found: len,
                });
            }
        }
        for (name, values) in [("x", &x), ("u", &u)] {
            if let Some(v) = values.iter().flatten().find(|v| !v.is_finite()) {
                return Err(Error::InvalidParameter {
                    name,
                    value: v.as_f64(),
                    reason: "particle fields must be finite",
                });
            }
        }
        if let Some(v) = drho.iter().find(|v| !v.is_finite()) {
            return Err(Error::InvalidParameter {
                name: "drho",
                value: v.as_f64(),
                reason: "particle fields must be finite",
            });
        }
        if let Some(m) = mass.iter().find(|m| !(m.is_finite() && **m > T::zero())) {
            return Err(Error::InvalidParameter {
                name: "mass",
                value: m.as_f64(),
                reason: "must be finite and > 0",
            });
        }
        Ok(Self {
            x,
            u,
            drho,
            mass,
            role,
        })
    }

    /// Particles at rest (`u = 0`, `drho = 0`) at `x`, each of mass `mass`, with roles.
    pub fn at_rest(x: Vec<[T; D]>, mass: T, role: Vec<Role>) -> Result<Self> {
        let n = x.len();
        Self::new(
            x,
            vec![[T::zero(); D]; n],
            vec![T::zero(); n],
            vec![mass; n],
            role,
        )
    }

    /// The particles at `indices`, in that order (a subset, a reordering, or both):
    /// particle `k` of the result is particle `indices[k]` of `self`. Errors if an
    /// index is out of range.
    ///
    /// ```
    /// use sph_acoustics::{Particles, Role};
    /// let p = Particles::<f64, 1>::at_rest(vec![[0.0], [1.0], [2.0]], 1.0, vec![Role::Fluid; 3]).unwrap();
    /// assert_eq!(p.select(&[2, 0]).unwrap().x(), &[[2.0], [0.0]]);
    /// assert!(p.select(&[3]).is_err());
    /// ```
    pub fn select(&self, indices: &[usize]) -> Result<Self> {
        if let Some(&bad) = indices.iter().find(|&&i| i >= self.len()) {
            return Err(Error::InvalidParameter {
                name: "indices",
                value: bad as f64,
                reason: "must be below the number of particles",
            });
        }
        let pick = |v: &[[T; D]]| indices.iter().map(|&i| v[i]).collect::<Vec<_>>();
        Self::new(
            pick(&self.x),
            pick(&self.u),
            indices.iter().map(|&i| self.drho[i]).collect(),
            indices.iter().map(|&i| self.mass[i]).collect(),
            indices.iter().map(|&i| self.role[i]).collect(),
        )
    }

    /// Replaces every particle's role by `f(i, role)` (the distributed build's halo).
    pub(crate) fn retag(&mut self, f: impl Fn(usize, Role) -> Role) {
        for (i, role) in self.role.iter_mut().enumerate() {
            *role = f(i, *role);
        }
    }

    /// Number of particles.
    pub fn len(&self) -> usize {
        self.x.len()
    }

    /// `true` when there are no particles.
    pub fn is_empty(&self) -> bool {
        self.x.is_empty()
    }

    /// Positions (m).
    pub fn x(&self) -> &[[T; D]] {
        &self.x
    }

    /// Velocities (m/s).
    pub fn u(&self) -> &[[T; D]] {
        &self.u
    }

    /// Density perturbations (kg/m^D).
    pub fn drho(&self) -> &[T] {
        &self.drho
    }

    /// Masses (kg).
    pub fn mass(&self) -> &[T] {
        &self.mass
    }

    /// Roles.
    pub fn role(&self) -> &[Role] {
        &self.role
    }

    /// Number of particles with [`Role::Fluid`].
    pub fn fluid_count(&self) -> usize {
        self.role.iter().filter(|r| **r == Role::Fluid).count()
    }

    /// Mutable views of `x`, `u` and `drho` together (roles read only).
    pub fn fields_mut(&mut self) -> FieldsMut<'_, T, D> {
        FieldsMut {
            x: &mut self.x,
            u: &mut self.u,
            drho: &mut self.drho,
            role: &self.role,
        }
    }

    /// Total momentum `sum_i m_i u_i` (kg m/s).
    pub fn momentum(&self) -> [T; D] {
        let mut total = [T::zero(); D];
        for (m, u) in self.mass.iter().zip(&self.u) {
            for k in 0..D {
                total[k] = total[k] + *m * u[k];
            }
        }
        total
    }
}
