//! Linear acoustics in several fluids: each particle's medium set by region, the pair
//! terms in the volume form that keeps the interface conditions (continuous pressure
//! and normal velocity) and conserves energy at any density and speed contrast.

use super::linear_acoustics::{divergence_pair, symmetric_gradient_pair};
use super::AcousticEquations;
use crate::engine::{Continuity, GeometryContext, Momentum, Pair, PairEquation, ParticleState};
use crate::error::{positive, Error, Result};
use crate::kernel::Kernel;
use crate::lattice::Region;
use crate::neighbor::Domain;
use crate::particles::Particles;
use crate::scalar::Real;

/// The most media one [`MediaAcoustics`] holds (the background and its regions).
pub const MAX_MEDIA: usize = 64;

/// A fluid at rest: density `rho0` (kg/m^D) and speed of sound `c0` (m/s).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Medium<T> {
    pub(crate) rho0: T,
    pub(crate) c0: T,
}

impl<T: Real> Medium<T> {
    /// A medium of density `rho0` (kg/m^D) and sound speed `c0` (m/s), both finite and
    /// positive.
    pub fn new(rho0: T, c0: T) -> Result<Self> {
        positive("rho0", rho0.as_f64())?;
        positive("c0", c0.as_f64())?;
        Ok(Self { rho0, c0 })
    }

    /// Air at 20 degrees C: 1.204 kg/m^3, 343 m/s.
    pub fn air() -> Self {
        Self {
            rho0: T::of(1.204),
            c0: T::of(343.0),
        }
    }

    /// Fresh water at 20 degrees C: 998.2 kg/m^3, 1482 m/s.
    pub fn water() -> Self {
        Self {
            rho0: T::of(998.2),
            c0: T::of(1482.0),
        }
    }

    /// Density (kg/m^D).
    pub fn rho0(&self) -> T {
        self.rho0
    }

    /// Speed of sound (m/s).
    pub fn c0(&self) -> T {
        self.c0
    }

    /// Characteristic impedance `Z = rho0 c0` (kg m^(1-D) s^-1; Pa s/m in 3D).
    pub fn impedance(&self) -> T {
        self.rho0 * self.c0
    }

    /// Bulk modulus `K = rho0 c0^2` (Pa).
    pub fn bulk_modulus(&self) -> T {
        self.rho0 * self.c0 * self.c0
    }

    /// The same medium in another scalar.
    pub fn cast<U: Real>(&self) -> Medium<U> {
        Medium {
            rho0: U::of(self.rho0.as_f64()),
            c0: U::of(self.c0.as_f64()),
        }
    }
}

/// The per-medium factors the pair loops read.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Factors<T> {
    /// `rho0 c0^2 / c_ref^2`: the continuity finish.
    stiffness: T,
    /// `c_ref^2 / rho0`: the momentum finish.
    mobility: T,
}

/// Linear acoustics (strictly linear, fixed particles) in several media: a background
/// medium and regions of others, each particle in the medium of the first region that
/// holds it (the background outside every region).
///
/// Particles carry their medium: the simulation's first geometry update
/// ([`update_geometry`](AcousticEquations::update_geometry), at the build) gives each
/// particle the medium of the region it starts in, by index, and the particle keeps it
/// wherever it is later moved ([`Simulation::with_particles_mut`](crate::Simulation::with_particles_mut)
/// included). Rates evaluated before any geometry update (for example by
/// [`evaluate_rates`](crate::engine::evaluate_rates) on bare particles) take the
/// medium at each particle's position.
///
/// The state a particle carries in its `drho` field is the pressure in units of the
/// background's density, `q = p / c_ref^2` with `c_ref` the background's sound speed,
/// so that [`pressure`](AcousticEquations::pressure) is `c_ref^2 q` for every particle
/// and every tool that reads pressure (probes, snapshots, sources written for the
/// background) works unchanged. With `V_j = m_j / rho_ref` the particle volumes
/// (every particle's mass is the background's `rho_ref dx^D`, whatever its medium:
/// [`mass_of_volume`](Self::mass_of_volume)), the rates are the volume form
///
/// $$ \frac{dp_i}{dt} = K_i \sum_j V_j\, \mathbf u_{ij} \cdot \nabla_i W_{ij}, \qquad
///    \frac{d\mathbf u_i}{dt} = -\frac{1}{\rho_i} \sum_j V_j\, (p_i + p_j)\, \nabla_i W_{ij}, $$
///
/// with `K = rho0 c0^2`. The pair terms are antisymmetric, so the discrete energy
/// $\sum_i V_i \left(p_i^2 / 2K_i + \rho_i |\mathbf u_i|^2 / 2\right)$ is conserved
/// at any contrast, and pressure and velocity, not density, are what the pairs
/// exchange across an interface. In one medium this is [`LinearAcoustics`](crate::LinearAcoustics)
/// (strict); a one-medium scene should use that, which keeps no region to test per
/// particle. A [`LatticeScene`](crate::LatticeScene) built with the background's
/// density gives the right masses for any number of media.
///
/// The stable time step falls with the density contrast (about
/// `c_max dt / h <= 4 sqrt(rho_min / rho_max)` with the cubic spline): the builder's
/// stability estimate, which runs these very rates, finds it for every pair of media.
///
/// ```
/// use sph_acoustics::lattice::Region;
/// use sph_acoustics::*;
///
/// let water = Medium::new(1000.0, 1500.0)?;
/// let eq = MediaAcoustics::<f64, 1>::new(Medium::new(1.0, 340.0)?)
///     .with_region(Region::half_space([0.0], [1.0])?, water)?;
/// assert_eq!(eq.medium_at(&[-1.0]), 0);
/// assert_eq!(eq.medium_at(&[1.0]), 1);
/// assert_eq!(eq.media()[1], water);
/// // The state is p / c_ref^2 everywhere: pressure reads the same in both media.
/// let q = eq.state_of_pressure(2.0);
/// assert!((AcousticEquations::<f64, 1>::pressure(&eq, q) - 2.0).abs() < 1e-12);
/// # Ok::<(), sph_acoustics::Error>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct MediaAcoustics<T, const D: usize> {
    media: Vec<Medium<T>>,
    /// `1 / rho0` of the background: a particle's volume is its mass times this.
    inv_rho_ref: T,
    factors: Vec<Factors<T>>,
    /// Regions in order, each with its medium's index.
    regions: Vec<(Region<T, D>, usize)>,
    /// Each particle's medium (an index into `media`, below [`MAX_MEDIA`]), set by the
    /// first geometry update; empty before it.
    medium_of: Vec<u8>,
}

impl<T: Real, const D: usize> MediaAcoustics<T, D> {
    /// One medium everywhere (add others with [`with_region`](Self::with_region)).
    pub fn new(background: Medium<T>) -> Self {
        let mut media = Self {
            media: Vec::new(),
            inv_rho_ref: T::one() / background.rho0,
            factors: Vec::new(),
            regions: Vec::new(),
            medium_of: Vec::new(),
        };
        media.push(background);
        media
    }

    fn push(&mut self, medium: Medium<T>) {
        let c_ref = self.media.first().map_or(medium.c0, |m| m.c0);
        let c_ref2 = c_ref * c_ref;
        self.factors.push(Factors {
            stiffness: medium.bulk_modulus() / c_ref2,
            mobility: c_ref2 / medium.rho0,
        });
        self.media.push(medium);
    }

    /// Adds `medium` in `region` (m). A particle in several regions must be in regions
    /// of the same medium (the builder refuses it otherwise). At most [`MAX_MEDIA`]
    /// media.
    pub fn with_region(mut self, region: Region<T, D>, medium: Medium<T>) -> Result<Self> {
        let index = match self.media.iter().position(|m| *m == medium) {
            Some(index) => index,
            None => {
                if self.media.len() >= MAX_MEDIA {
                    return Err(Error::InvalidParameter {
                        name: "media",
                        value: self.media.len() as f64,
                        reason: "at most MAX_MEDIA = 64 media",
                    });
                }
                self.push(medium);
                self.media.len() - 1
            }
        };
        self.regions.push((region, index));
        Ok(self)
    }

    /// The media: the background first, then the others in the order first added.
    pub fn media(&self) -> &[Medium<T>] {
        &self.media
    }

    /// The background medium, whose sound speed `c_ref` scales the state `q = p /
    /// c_ref^2`.
    pub fn background(&self) -> Medium<T> {
        self.media[0]
    }

    /// The index into [`media`](Self::media) of the medium at `x` (m): that of the first
    /// region holding `x`, 0 (the background) outside every region.
    #[inline(always)]
    pub fn medium_at(&self, x: &[T; D]) -> usize {
        for (region, index) in &self.regions {
            if region.contains(x) {
                return *index;
            }
        }
        0
    }

    /// The index into [`media`](Self::media) of the medium particle `index` carries:
    /// the one it was given at the first geometry update, or, before it (or for an
    /// index beyond the particles then), the medium at `x` (m).
    #[inline(always)]
    pub fn medium_of(&self, index: usize, x: &[T; D]) -> usize {
        match self.medium_of.get(index) {
            Some(&medium) => usize::from(medium),
            None => self.medium_at(x),
        }
    }

    #[inline(always)]
    fn factors_of(&self, particle: &ParticleState<T, D>) -> &Factors<T> {
        &self.factors[self.medium_of(particle.index, &particle.x)]
    }

    /// The state `q = p / c_ref^2` (kg/m^D) of a pressure `p` (Pa), for initial
    /// conditions.
    pub fn state_of_pressure(&self, p: T) -> T {
        let c = self.media[0].c0;
        p / (c * c)
    }

    /// The particle mass (kg, per unit area in 1D, per unit length in 2D) these
    /// equations expect for a particle of volume `volume` (m^D): the background's
    /// `rho0 volume` in every medium (the mass labels the volume; each medium's density
    /// enters through the rates' factors). So a [`LatticeScene`](crate::LatticeScene) of
    /// the background's density sets up a scene of several media as it stands.
    pub fn mass_of_volume(&self, volume: T) -> T {
        self.media[0].rho0 * volume
    }
}

/// The continuity equation: `V_j u_ij . grad W` to row `i` and `V_i u_ij . grad W` to
/// row `j`; the finish multiplies by `K_i / c_ref^2`.
impl<T: Real, const D: usize> PairEquation<T, D, Continuity> for MediaAcoustics<T, D> {
    /// Velocity (m/s) and volume `m / rho0` (m^D).
    type Values = ([T; D], T);
    type Sum = T;
    type Rate = T;

    #[inline(always)]
    fn initialize(&self, particle: &ParticleState<T, D>) -> ([T; D], T) {
        (particle.u, particle.mass * self.inv_rho_ref)
    }

    #[inline(always)]
    fn empty_sum(&self) -> T {
        T::zero()
    }

    #[inline(always)]
    fn pair(
        &self,
        pair: &Pair<T, D>,
        a: &([T; D], T),
        b: &([T; D], T),
        sum_i: &mut T,
        sum_j: &mut T,
    ) {
        divergence_pair(&pair.grad, a, b, sum_i, sum_j);
    }

    #[inline(always)]
    fn finish(&self, particle: &ParticleState<T, D>, sum: T) -> T {
        self.factors_of(particle).stiffness * sum
    }
}

/// The momentum equation: `-V_j (q_i + q_j) grad W` to row `i`, `+V_i (q_i + q_j) grad
/// W` to row `j`; the finish multiplies by `c_ref^2 / rho0_i`.
impl<T: Real, const D: usize> PairEquation<T, D, Momentum> for MediaAcoustics<T, D> {
    /// The state `q = p / c_ref^2` (kg/m^D) and the volume (m^D).
    type Values = (T, T);
    type Sum = [T; D];
    type Rate = [T; D];

    #[inline(always)]
    fn initialize(&self, particle: &ParticleState<T, D>) -> (T, T) {
        (particle.drho, particle.mass * self.inv_rho_ref)
    }

    #[inline(always)]
    fn empty_sum(&self) -> [T; D] {
        [T::zero(); D]
    }

    #[inline(always)]
    fn pair(
        &self,
        pair: &Pair<T, D>,
        a: &(T, T),
        b: &(T, T),
        sum_i: &mut [T; D],
        sum_j: &mut [T; D],
    ) {
        symmetric_gradient_pair(&pair.grad, a, b, sum_i, sum_j);
    }

    #[inline(always)]
    fn finish(&self, particle: &ParticleState<T, D>, sum: [T; D]) -> [T; D] {
        let mobility = self.factors_of(particle).mobility;
        sum.map(|s| mobility * s)
    }
}

impl<T: Real, const D: usize> AcousticEquations<T, D> for MediaAcoustics<T, D> {
    #[inline(always)]
    fn pressure(&self, q: T) -> T {
        let c = self.media[0].c0;
        c * c * q
    }

    /// Strictly linear: the particles stay where they are.
    fn advects(&self) -> bool {
        false
    }

    /// The velocities only (every density factor is the reference density).
    fn density_rate_reads(&self) -> super::HaloFields {
        super::HaloFields {
            drho: false,
            u: true,
        }
    }

    /// The density perturbations only.
    fn velocity_rate_reads(&self) -> super::HaloFields {
        super::HaloFields {
            drho: true,
            u: false,
        }
    }

    /// Refuses a particle inside regions of two different media: its medium would
    /// depend on the order the regions were added in.
    fn check_scene(&self, particles: &Particles<T, D>, support: T, dt: T) -> Result<()> {
        let _ = (support, dt);
        for (i, x) in particles.x().iter().enumerate() {
            let mut found: Option<usize> = None;
            for (region, medium) in &self.regions {
                if region.contains(x) {
                    match found {
                        Some(first) if first != *medium => {
                            return Err(Error::OverlappingMedia {
                                particle: i,
                                first,
                                second: *medium,
                            })
                        }
                        _ => found = Some(*medium),
                    }
                }
            }
        }
        Ok(())
    }

    /// Gives every particle the medium at its position the first time it is called
    /// for this number of particles; later calls keep each particle's medium, so that
    /// it travels with the particle.
    fn update_geometry<K: Kernel<T, D>, B: Domain<T, D>>(
        &mut self,
        context: &GeometryContext<'_, T, D, K, B>,
    ) {
        let x = context.particles.x();
        if self.medium_of.len() != x.len() {
            // Indices are below MAX_MEDIA = 64 (checked in `with_region`).
            self.medium_of = x.iter().map(|x| self.medium_at(x) as u8).collect();
        }
    }
}
