//! An equation written outside the crate runs on the pair engine: linear acoustics with
//! a volume damping `-gamma drho`, `-gamma u`, in 2D.

use sph_acoustics::*;

/// Linear acoustics with volume damping: the pair terms are `LinearAcoustics`', the
/// damping is added in each row's finish.
#[derive(Debug, Clone, Copy)]
struct Damped {
    inner: LinearAcoustics<f64>,
    /// Damping rate (1/s).
    gamma: f64,
}

type Inner = LinearAcoustics<f64>;

impl PairEquation<f64, 2, Continuity> for Damped {
    type Values = <Inner as PairEquation<f64, 2, Continuity>>::Values;
    type Sum = f64;
    type Rate = f64;

    fn initialize(&self, particle: &ParticleState<f64, 2>) -> Self::Values {
        PairEquation::<f64, 2, Continuity>::initialize(&self.inner, particle)
    }

    fn empty_sum(&self) -> f64 {
        0.0
    }

    #[inline(always)]
    fn pair(
        &self,
        pair: &Pair<f64, 2>,
        a: &Self::Values,
        b: &Self::Values,
        sum_i: &mut f64,
        sum_j: &mut f64,
    ) {
        PairEquation::<f64, 2, Continuity>::pair(&self.inner, pair, a, b, sum_i, sum_j)
    }

    fn finish(&self, particle: &ParticleState<f64, 2>, sum: f64) -> f64 {
        PairEquation::<f64, 2, Continuity>::finish(&self.inner, particle, sum)
            - self.gamma * particle.drho
    }
}

impl PairEquation<f64, 2, Momentum> for Damped {
    type Values = <Inner as PairEquation<f64, 2, Momentum>>::Values;
    type Sum = [f64; 2];
    type Rate = [f64; 2];

    fn initialize(&self, particle: &ParticleState<f64, 2>) -> Self::Values {
        PairEquation::<f64, 2, Momentum>::initialize(&self.inner, particle)
    }

    fn empty_sum(&self) -> [f64; 2] {
        [0.0; 2]
    }

    #[inline(always)]
    fn pair(
        &self,
        pair: &Pair<f64, 2>,
        a: &Self::Values,
        b: &Self::Values,
        sum_i: &mut [f64; 2],
        sum_j: &mut [f64; 2],
    ) {
        PairEquation::<f64, 2, Momentum>::pair(&self.inner, pair, a, b, sum_i, sum_j)
    }

    fn finish(&self, particle: &ParticleState<f64, 2>, sum: [f64; 2]) -> [f64; 2] {
        let rate = PairEquation::<f64, 2, Momentum>::finish(&self.inner, particle, sum);
        [
            rate[0] - self.gamma * particle.u[0],
            rate[1] - self.gamma * particle.u[1],
        ]
    }
}

impl AcousticEquations<f64, 2> for Damped {
    fn pressure(&self, drho: f64) -> f64 {
        AcousticEquations::<f64, 2>::pressure(&self.inner, drho)
    }

    fn advects(&self) -> bool {
        AcousticEquations::<f64, 2>::advects(&self.inner)
    }
}

/// A square lattice of `side^2` particles, spacing `dx`, with a smooth bump of
/// overpressure in the middle.
fn bump(side: usize, dx: f64) -> Particles<f64, 2> {
    let x: Vec<[f64; 2]> = (0..side * side)
        .map(|k| [(k % side) as f64 * dx, (k / side) as f64 * dx])
        .collect();
    let centre = 0.5 * (side - 1) as f64 * dx;
    let mut particles = Particles::at_rest(x, 1.2 * dx * dx, vec![Role::Fluid; side * side])
        .expect("a valid lattice");
    let width = 4.0 * dx;
    let fields = particles.fields_mut();
    for (drho, x) in fields.drho.iter_mut().zip(fields.x.iter()) {
        let r2 = (x[0] - centre).powi(2) + (x[1] - centre).powi(2);
        *drho = 1e-4 * (-r2 / (width * width)).exp();
    }
    particles
}

fn run(equations: impl AcousticEquations<f64, 2>, storage: GradientStorage) -> Vec<u64> {
    let dx = 0.01;
    let h = 1.3 * dx;
    let mut sim = SimulationBuilder::new(bump(40, dx), equations, NoSource, h, 0.2 * h / 343.0)
        .search(CellList::new())
        .gradient_storage(storage)
        .build()
        .expect("a valid scene");
    sim.run(2e-4).expect("a stable run");
    let p = sim.particles();
    p.drho()
        .iter()
        .chain(p.u().iter().flatten())
        .chain(p.x().iter().flatten())
        .map(|v| v.to_bits())
        .collect()
}

/// Without damping, the user's equation is bitwise the crate's linear acoustics: the
/// engine runs its pair terms exactly as it runs the crate's own, with stored and with
/// evaluated gradients.
#[test]
fn undamped_user_equation_is_bitwise_linear_acoustics() {
    let linear = LinearAcoustics::new(1.2, 343.0).unwrap();
    for storage in [GradientStorage::Stored, GradientStorage::OnTheFly] {
        let user = run(
            Damped {
                inner: linear,
                gamma: 0.0,
            },
            storage,
        );
        assert_eq!(user, run(linear, storage), "{storage:?}");
    }
}

/// With damping, the acoustic energy decays like `exp(-2 gamma t)` (both fields are
/// damped at the same rate, and the pair terms conserve the energy): within 1 % after
/// 30 steps.
#[test]
fn damped_user_equation_loses_energy_at_twice_gamma() {
    let (dx, c0, rho0) = (0.01, 343.0, 1.2);
    let h = 1.3 * dx;
    let energy = |p: &Particles<f64, 2>| -> f64 {
        p.mass()
            .iter()
            .zip(p.u())
            .zip(p.drho())
            .map(|((m, u), d)| {
                0.5 * m * (u[0] * u[0] + u[1] * u[1]) + 0.5 * m * (c0 * d / rho0).powi(2)
            })
            .sum()
    };
    let gamma = 200.0;
    let inner = LinearAcoustics::new(rho0, c0)
        .unwrap()
        .with_linearisation(Linearisation::Strict);
    let particles = bump(40, dx);
    let e0 = energy(&particles);
    let mut sim = SimulationBuilder::new(
        particles,
        Damped { inner, gamma },
        NoSource,
        h,
        0.2 * h / c0,
    )
    .search(CellList::new())
    .build()
    .unwrap();
    let stats = sim.run(30.0 * 0.2 * h / c0).unwrap();
    assert_eq!(stats.steps, 30);
    let ratio = energy(sim.particles()) / e0;
    let expected = (-2.0 * gamma * sim.t()).exp();
    assert!(
        (ratio / expected - 1.0).abs() < 1e-2,
        "{ratio} against {expected}"
    );
}
