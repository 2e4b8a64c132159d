//! Linear acoustics with the corrected gradient and its adjoint divergence: first-order
//! consistent, and energy-conserving with every boundary.

use super::corrected_acoustics::{apply, identity, invert};
use super::linear_acoustics::dot_nonzero;
use super::{AcousticEquations, LinearAcoustics, Linearisation};
use crate::engine::{Continuity, GeometryContext, Momentum, Pair, PairEquation, ParticleState};
use crate::error::Result;
use crate::kernel::Kernel;
use crate::neighbor::Domain;
use crate::particles::Role;
use crate::scalar::{add, norm_squared, Real};
use crate::stability::Warning;

/// Linearised acoustics with the kernel gradient correction in the momentum equation
/// and the negative adjoint of that gradient as the divergence of the continuity
/// equation.
///
/// With the correction matrix $L_i = M_i^{-1}$,
/// $M_i = -\sum_j V_j\, \mathbf x_{ij} \otimes \nabla_i W_{ij}$ (summed over the
/// neighbours and mirror images of `i`, with the geometric volumes $V_j = m_j/\rho_0$),
/// the gradient is the corrected difference form, exact for linear fields on any
/// arrangement,
///
/// $$ (G p)_i = L_i \sum_j V_j\, (p_j - p_i)\, \nabla_i W_{ij}, \qquad
///    \frac{d\mathbf u_i}{dt} = -\frac{1}{\rho_i} (G p)_i , $$
///
/// and the divergence is $-G^*$, its negative adjoint in the inner product
/// $\langle f, g\rangle = \sum_i V_i f_i g_i$:
///
/// $$ (\mathrm{Div}\, \mathbf u)_i = \sum_j V_j\, (L_i \mathbf u_i + L_j \mathbf u_j)\cdot\nabla_i W_{ij}, \qquad
///    \frac{d\,\delta\rho_i}{dt} = -\rho_i\, (\mathrm{Div}\, \mathbf u)_i . $$
///
/// Since $\langle G p, \mathbf u\rangle = -\langle p, \mathrm{Div}\,\mathbf u\rangle$
/// for every arrangement, the strictly linear scheme conserves the acoustic energy
/// $\sum_i V_i \left(p_i^2 / (2\rho_0 c_0^2) + \rho_0 |\mathbf u_i|^2/2\right)$
/// exactly in semi-discrete form: its spectrum is imaginary, and leap-frog is stable
/// below a Courant limit at free ends, mirror walls, periodic boxes and the edges of
/// driven regions alike. [`CorrectedAcoustics`](crate::CorrectedAcoustics), which
/// corrects both equations in difference form, has growing modes at free ends.
///
/// Where every neighbourhood is complete and symmetric (a lattice's interior)
/// $\sum_j V_j \nabla_i W_{ij} = 0$ and $L$ is the same for all particles, so the
/// divergence equals the corrected difference form there; at a free end it carries the
/// boundary term $L_i\mathbf u_i\cdot\sum_j V_j \nabla_i W_{ij}$, as a summation-by-parts
/// operator of finite differences does.
///
/// The cost per pair is that of standard SPH: the continuity loop reads
/// $L_j\mathbf u_j$, formed once per particle, and the momentum loop applies $L_i$ in
/// the row's finish. The matrices are computed by
/// [`update_geometry`](AcousticEquations::update_geometry), which the simulation calls
/// once for fixed particles and after every move for moving ones. Before it is called
/// (for example by a direct [`PairEngine`](crate::PairEngine) user) every $L_i$ is the
/// identity, which gives standard SPH in this adjoint form. A row whose `M_i` is singular
/// (fewer neighbours than dimensions) keeps the identity.
///
/// ```
/// use sph_acoustics::*;
///
/// // A free 2D patch, strictly linear: built, checked stable and run.
/// let (side, dx) = (12, 0.01_f64);
/// let x: Vec<[f64; 2]> = (0..side * side)
///     .map(|k| [(k % side) as f64 * dx, (k / side) as f64 * dx])
///     .collect();
/// let mut particles = Particles::at_rest(x, 1.2 * dx * dx, vec![Role::Fluid; side * side])?;
/// particles.fields_mut().drho[side * side / 2] = 1e-3;
/// let equations = AdjointCorrectedAcoustics::new(1.2, 343.0)?
///     .with_linearisation(Linearisation::Strict);
/// let h = 2.0 * dx;
/// let mut sim = SimulationBuilder::new(particles, equations, NoSource, h, 0.25 * h / 343.0)
///     .kernel(FourthOrder::new(CubicSpline))
///     .build()?;
/// sim.run(1e-3)?;
/// // The correction matrices are those of the lattice inside, larger at the free edges.
/// assert_eq!(sim.equations().correction_matrices().len(), side * side);
/// # Ok::<(), sph_acoustics::Error>(())
/// ```
#[derive(Debug, Clone)]
pub struct AdjointCorrectedAcoustics<T, const D: usize> {
    /// The medium, equation of state and density factors (shared with the standard form).
    base: LinearAcoustics<T>,
    /// `L_i = M_i^{-1}` of every particle (symmetric), empty before the first
    /// geometry update.
    correction: Vec<[[T; D]; D]>,
    /// [`disorder`](Self::disorder), NaN before the first geometry update.
    disorder: f64,
    /// The fluid particles' zeroth-moment errors (scratch of the geometry update, kept
    /// so that moving particles allocate nothing per step).
    zeroth: Vec<f64>,
}

/// Equal when the medium and the correction matrices are (the disorder follows from
/// them; it is NaN before the first geometry update).
impl<T: PartialEq, const D: usize> PartialEq for AdjointCorrectedAcoustics<T, D> {
    fn eq(&self, other: &Self) -> bool {
        self.base == other.base && self.correction == other.correction
    }
}

impl<T: Real, const D: usize> AdjointCorrectedAcoustics<T, D> {
    /// The equations for `rho0` (kg/m^D) and `c0` (m/s), both finite and positive, in
    /// the paper's linearisation.
    pub fn new(rho0: T, c0: T) -> Result<Self> {
        Ok(Self {
            base: LinearAcoustics::new(rho0, c0)?,
            correction: Vec::new(),
            disorder: f64::NAN,
            zeroth: Vec::new(),
        })
    }

    /// The same equations with another [`Linearisation`].
    pub fn with_linearisation(mut self, linearisation: Linearisation) -> Self {
        self.base = self.base.with_linearisation(linearisation);
        self
    }

    /// The standard equations that share the medium.
    pub fn base(&self) -> &LinearAcoustics<T> {
        &self.base
    }

    /// The correction matrix $L_i = M_i^{-1}$ of every particle (m^0), from the latest
    /// geometry update; empty before the first.
    pub fn correction_matrices(&self) -> &[[[T; D]; D]] {
        &self.correction
    }

    /// How far the particles are from a lattice, as this scheme sees it: the median over
    /// the fluid particles of $h\,|L_i \sum_j V_j \nabla_i W_{ij}|$ (dimensionless),
    /// from the latest geometry update (NaN before the first). The sum vanishes in a
    /// complete symmetric neighbourhood, so the median is 0 on a lattice with free edges
    /// and grows with the jitter (or, for moving particles, with the displacement over
    /// the spacing); the divergence carries $2 L_i\mathbf u_i\cdot\sum_j V_j\nabla_i
    /// W_{ij}$, which is then an error of that relative size. Above
    /// [`MAX_DISORDER`](crate::stability::resolution::MAX_DISORDER) the
    /// [`warnings`](AcousticEquations::warnings) say so.
    pub fn disorder(&self) -> f64 {
        self.disorder
    }

    #[inline(always)]
    fn density(&self, drho: T) -> T {
        self.base.density(drho)
    }

    /// `L_i` (the identity before the first geometry update).
    #[inline(always)]
    fn matrix(&self, index: usize) -> [[T; D]; D] {
        match self.correction.get(index) {
            Some(l) => *l,
            None => identity(),
        }
    }
}

/// The continuity equation: with $s_{ij} = (L_i\mathbf u_i + L_j\mathbf u_j)\cdot\nabla_i
/// W_{ij}$, row `i` gains $V_j s_{ij}$ and row `j` loses $V_i s_{ij}$; the finish
/// multiplies by $-\rho_i$.
impl<T: Real, const D: usize> PairEquation<T, D, Continuity> for AdjointCorrectedAcoustics<T, D> {
    /// `L u` (m/s) and volume `m / rho` (m^D).
    type Values = ([T; D], T);
    type Sum = T;
    type Rate = T;

    #[inline(always)]
    fn initialize(&self, particle: &ParticleState<T, D>) -> ([T; D], T) {
        (
            apply(&self.matrix(particle.index), particle.u),
            particle.mass / self.density(particle.drho),
        )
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
        let s = dot_nonzero(&add(&a.0, &b.0), &pair.grad);
        *sum_i = *sum_i + b.1 * s;
        *sum_j = *sum_j - a.1 * s;
    }

    #[inline(always)]
    fn finish(&self, particle: &ParticleState<T, D>, sum: T) -> T {
        -self.density(particle.drho) * sum
    }

    /// The image of particle `j` carries its mirrored `L_j u_j`: the image's own matrix
    /// is the mirrored `L_j`, so that the walls keep the divergence the adjoint.
    #[inline(always)]
    fn image_values(
        &self,
        image: &ParticleState<T, D>,
        original: &ParticleState<T, D>,
        reflect: &dyn Fn([T; D]) -> [T; D],
    ) -> ([T; D], T) {
        (
            reflect(apply(&self.matrix(original.index), original.u)),
            image.mass / self.density(image.drho),
        )
    }
}

/// The momentum equation: row `i` sums $\sum_j V_j (p_j - p_i) \nabla_i W_{ij}$ (row `j`
/// the same term with $V_i$), and the rate is $-L_i$ times it over $\rho_i$.
impl<T: Real, const D: usize> PairEquation<T, D, Momentum> for AdjointCorrectedAcoustics<T, D> {
    /// Pressure (Pa) and volume `m / rho` (m^D).
    type Values = (T, T);
    type Sum = [T; D];
    type Rate = [T; D];

    #[inline(always)]
    fn initialize(&self, particle: &ParticleState<T, D>) -> (T, T) {
        (
            AcousticEquations::<T, D>::pressure(self, particle.drho),
            particle.mass / self.density(particle.drho),
        )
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
        let dp = b.0 - a.0;
        let (fi, fj) = (b.1 * dp, a.1 * dp);
        for k in 0..D {
            sum_i[k] = sum_i[k] + fi * pair.grad[k];
            sum_j[k] = sum_j[k] + fj * pair.grad[k];
        }
    }

    #[inline(always)]
    fn finish(&self, particle: &ParticleState<T, D>, sum: [T; D]) -> [T; D] {
        let corrected = apply(&self.matrix(particle.index), sum);
        let inv_rho = T::one() / self.density(particle.drho);
        corrected.map(|v| -v * inv_rho)
    }
}

impl<T: Real, const D: usize> AcousticEquations<T, D> for AdjointCorrectedAcoustics<T, D> {
    #[inline(always)]
    fn pressure(&self, drho: T) -> T {
        AcousticEquations::<T, D>::pressure(&self.base, drho)
    }

    fn advects(&self) -> bool {
        AcousticEquations::<T, D>::advects(&self.base)
    }

    fn density_rate_reads(&self) -> super::HaloFields {
        AcousticEquations::<T, D>::density_rate_reads(&self.base)
    }

    fn velocity_rate_reads(&self) -> super::HaloFields {
        AcousticEquations::<T, D>::velocity_rate_reads(&self.base)
    }

    /// The correction matrices.
    fn keeps_geometry(&self) -> bool {
        true
    }

    /// A row reads its neighbours' correction matrices, each summed over that
    /// neighbour's own support.
    fn halo_depth(&self) -> usize {
        2
    }

    /// Sums every particle's `M_i` over its neighbours and images and inverts it (one
    /// pass over the full neighbour list).
    fn update_geometry<K: Kernel<T, D>, B: Domain<T, D>>(
        &mut self,
        context: &GeometryContext<'_, T, D, K, B>,
    ) {
        let particles = context.particles;
        let n = particles.len();
        let inv_rho0 = T::one() / self.base.rho0();
        let (mass, role) = (particles.mass(), particles.role());
        let mut correction = core::mem::take(&mut self.correction);
        correction.clear();
        let mut zeroth = core::mem::take(&mut self.zeroth);
        zeroth.clear();
        correction.extend((0..n).map(|i| {
            let mut m = [[T::zero(); D]; D];
            let mut sum = [T::zero(); D];
            context.for_each_partner(i, |j, xij, grad| {
                let volume = mass[j] * inv_rho0;
                for (a, row) in m.iter_mut().enumerate() {
                    let vx = volume * xij[a];
                    sum[a] = sum[a] + volume * grad[a];
                    for (entry, &g) in row.iter_mut().zip(&grad) {
                        *entry = *entry - vx * g;
                    }
                }
            });
            let l = invert(symmetrised(m)).unwrap_or_else(identity);
            if role[i] == Role::Fluid {
                let lb = apply(&l, sum);
                zeroth.push((context.h * norm_squared(&lb).sqrt()).as_f64());
            }
            l
        }));
        self.correction = correction;
        self.disorder = if zeroth.is_empty() {
            0.0
        } else {
            let middle = zeroth.len() / 2;
            *zeroth.select_nth_unstable_by(middle, f64::total_cmp).1
        };
        self.zeroth = zeroth;
    }

    /// [`Warning::Disordered`] when [`disorder`](Self::disorder) exceeds
    /// [`MAX_DISORDER`](crate::stability::resolution::MAX_DISORDER).
    fn warnings(&self) -> Vec<Warning> {
        let threshold = crate::stability::resolution::MAX_DISORDER;
        if self.disorder > threshold {
            vec![Warning::Disordered {
                disorder: self.disorder,
                threshold,
            }]
        } else {
            Vec::new()
        }
    }
}

/// `m` with both triangles replaced by their mean: a radial kernel's `M` is symmetric up
/// to round-off, and an exactly symmetric `L` makes the divergence exactly the adjoint.
#[allow(clippy::needless_range_loop)] // index notation: m[a][b] and m[b][a]
fn symmetrised<T: Real, const D: usize>(mut m: [[T; D]; D]) -> [[T; D]; D] {
    for a in 1..D {
        for b in 0..a {
            let mean = (m[a][b] + m[b][a]) * T::of(0.5);
            m[a][b] = mean;
            m[b][a] = mean;
        }
    }
    m
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::engine::{PairContext, PairEngine};
    use crate::kernel::{CubicSpline, FourthOrder};
    use crate::neighbor::{AllPairs, NeighborList, NeighborSearch, Open, PairList};
    use crate::particles::{Particles, Role};

    /// A jittered square of `side^2` particles with random fields; all fluid.
    fn scene(side: usize, dx: f64, seed: u64) -> Particles<f64, 2> {
        let mut state = seed;
        let mut random = move || {
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            ((state >> 11) as f64 / (1u64 << 53) as f64) - 0.5
        };
        let x: Vec<[f64; 2]> = (0..side * side)
            .map(|k| {
                let (i, j) = ((k % side) as f64, (k / side) as f64);
                [(i + 0.2 * random()) * dx, (j + 0.2 * random()) * dx]
            })
            .collect();
        let n = x.len();
        let mut particles = Particles::at_rest(x, 1.2 * dx * dx, vec![Role::Fluid; n]).unwrap();
        let fields = particles.fields_mut();
        for k in 0..n {
            fields.drho[k] = 1e-3 * random();
            fields.u[k] = [0.1 * random(), 0.1 * random()];
        }
        particles
    }

    struct Rates {
        drho_rate: Vec<f64>,
        du_dt: Vec<[f64; 2]>,
    }

    fn rates(
        eq: &mut AdjointCorrectedAcoustics<f64, 2>,
        particles: &Particles<f64, 2>,
        h: f64,
    ) -> Rates {
        let kernel = FourthOrder::new(CubicSpline);
        let mut neighbors = NeighborList::new();
        let support = Kernel::<f64, 2>::support_radius(&kernel, h);
        AllPairs.find(particles.x(), support, &mut neighbors);
        eq.update_geometry(&GeometryContext {
            kernel: &kernel,
            h,
            domain: &Open,
            particles,
            neighbors: &neighbors,
            images: None,
        });
        let mut pairs = PairList::new();
        pairs.build(&neighbors, particles.role());
        pairs.update_gradients(&kernel, h, &Open, particles.x());
        let context = PairContext {
            kernel: &kernel,
            h,
            neighbors: &neighbors,
            pairs: &pairs,
        };
        let n = particles.len();
        let mut engine = PairEngine::new();
        let (mut drho_rate, mut du_dt) = (vec![0.0; n], vec![[0.0; 2]; n]);
        engine.density_rate(eq, &context, particles, &mut drho_rate);
        engine.velocity_rate(eq, &context, particles, &mut du_dt);
        Rates { drho_rate, du_dt }
    }

    /// $\langle G p, u\rangle = -\langle p, \mathrm{Div}\, u\rangle$ on a jittered patch
    /// with free edges: the semi-discrete energy is conserved.
    #[test]
    fn divergence_is_the_negative_adjoint_of_the_gradient() {
        let (rho0, c0, dx) = (1.2, 343.0, 0.01);
        for seed in 1..4 {
            let particles = scene(14, dx, seed);
            let mut eq = AdjointCorrectedAcoustics::new(rho0, c0)
                .unwrap()
                .with_linearisation(Linearisation::Strict);
            let r = rates(&mut eq, &particles, 1.7 * dx);
            let volume = 1.2 * dx * dx / rho0;
            // dE/dt = sum V (p drho_rate / rho0 + rho0 u . du_dt) = 0.
            let (mut acoustic, mut kinetic, mut scale) = (0.0, 0.0, 0.0);
            for k in 0..particles.len() {
                let p = c0 * c0 * particles.drho()[k];
                let u = particles.u()[k];
                let a = p * r.drho_rate[k] / rho0;
                let b = rho0 * (u[0] * r.du_dt[k][0] + u[1] * r.du_dt[k][1]);
                acoustic += volume * a;
                kinetic += volume * b;
                scale += volume * (a.abs() + b.abs());
            }
            // Each part alone is far from zero; their sum is zero to round-off.
            assert!(acoustic.abs() > 1e-3 * scale, "{acoustic} against {scale}");
            approx::assert_abs_diff_eq!(acoustic + kinetic, 0.0, epsilon = 1e-12 * scale);
        }
    }

    /// The gradient is exact for a linear pressure on a jittered patch, free edges
    /// included (the momentum rate is $-\nabla p / \rho_0$ at every particle).
    #[test]
    fn gradient_is_exact_for_linear_fields() {
        let (rho0, c0, dx) = (1.2, 343.0, 0.01);
        let mut particles = scene(12, dx, 7);
        let (gx, gy) = (3.0, -2.0); // Pa/m
        let fields = particles.fields_mut();
        for k in 0..fields.x.len() {
            let p = 5.0 + gx * fields.x[k][0] + gy * fields.x[k][1];
            fields.drho[k] = p / (c0 * c0);
        }
        let mut eq = AdjointCorrectedAcoustics::new(rho0, c0)
            .unwrap()
            .with_linearisation(Linearisation::Strict);
        let r = rates(&mut eq, &particles, 2.0 * dx);
        for a in &r.du_dt {
            approx::assert_relative_eq!(a[0], -gx / rho0, max_relative = 1e-9);
            approx::assert_relative_eq!(a[1], -gy / rho0, max_relative = 1e-9);
        }
    }

    /// Without a geometry update every `L_i` is the identity.
    #[test]
    fn identity_before_the_first_geometry_update() {
        let eq = AdjointCorrectedAcoustics::<f64, 3>::new(1.0, 340.0).unwrap();
        assert!(eq.correction_matrices().is_empty());
        assert_eq!(eq.matrix(5), identity());
    }
}
