//! The linear acoustic equations: conservation, consistency and the speed of sound.

use approx::assert_relative_eq;
use proptest::prelude::*;
use sph_acoustics::*;

fn all_pairs<const D: usize>(x: &[[f64; D]], radius: f64) -> NeighborList {
    let mut list = NeighborList::new();
    AllPairs.find(x, radius, &mut list);
    list
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(32))]

    /// The symmetric momentum equation is antisymmetric in each pair: total momentum
    /// `sum_i m_i du_i/dt` is zero to round-off for any positions and densities, in the
    /// paper's form and the strict one.
    #[test]
    fn momentum_is_conserved_2d(
        jitter in proptest::collection::vec(proptest::array::uniform2(-0.3f64..0.3), 64),
        drho in proptest::collection::vec(-1e-3f64..1e-3, 64),
        strict in any::<bool>(),
    ) {
        let dx = 0.1;
        let x: Vec<[f64; 2]> = (0..64).map(|i| [((i % 8) as f64 + jitter[i][0]) * dx, ((i / 8) as f64 + jitter[i][1]) * dx]).collect();
        let mass: Vec<f64> = (0..64).map(|i| dx * dx * (1.0 + 0.1 * (i % 3) as f64)).collect();
        let p = Particles::new(x, vec![[0.0; 2]; 64], drho, mass, vec![Role::Fluid; 64]).unwrap();
        let linearisation = if strict { Linearisation::Strict } else { Linearisation::Paper };
        let eq = LinearAcoustics::new(1.2, 340.0).unwrap().with_linearisation(linearisation);
        let h = 1.3 * dx;
        let list = all_pairs(p.x(), 2.0 * h);
        let (_, a, _) = evaluate_rates(&eq, &CubicSpline, h, &p, &list);
        let mut total = [0.0f64; 2];
        let mut scale = 0.0f64;
        for (m, a) in p.mass().iter().zip(&a) {
            for k in 0..2 {
                total[k] += m * a[k];
                scale += (m * a[k]).abs();
            }
        }
        prop_assert!(total[0].abs() <= 1e-13 * scale && total[1].abs() <= 1e-13 * scale, "{total:?} vs {scale}");
    }
}

/// On a uniform lattice, a linear pressure field `p = b . x` gives `du/dt = -b / rho0`
/// and a linear velocity field gives `d(drho)/dt = -rho0 div u`, away from the edges,
/// The bound is the lattice-sum error of the cubic spline's first moment in 2D at
/// h/dx = 2, measured at 9e-4 (at h/dx = 1.3 it is about 1%); a sign error, a wrong
/// normalisation or a missing density factor is off by 30% or more.
#[test]
fn rates_are_consistent_with_the_continuum_equations_2d() {
    let (n, dx, rho0, c0) = (24usize, 0.05, 1.0, 340.0);
    let h = 2.0 * dx;
    let x: Vec<[f64; 2]> = (0..n * n)
        .map(|i| [(i % n) as f64 * dx, (i / n) as f64 * dx])
        .collect();
    let b = [3.0, -2.0]; // Pa/m
    let g = [[0.5, 0.25], [-1.0, 2.0]]; // du_k/dx_l (1/s)
    let drho = x
        .iter()
        .map(|x| (b[0] * x[0] + b[1] * x[1]) / (c0 * c0))
        .collect();
    let u = x
        .iter()
        .map(|x| {
            [
                g[0][0] * x[0] + g[0][1] * x[1],
                g[1][0] * x[0] + g[1][1] * x[1],
            ]
        })
        .collect();
    let p = Particles::new(
        x,
        u,
        drho,
        vec![rho0 * dx * dx; n * n],
        vec![Role::Fluid; n * n],
    )
    .unwrap();
    let eq = LinearAcoustics::new(rho0, c0)
        .unwrap()
        .with_linearisation(Linearisation::Strict);
    let list = all_pairs(p.x(), 2.0 * h);
    let (r, a, _) = evaluate_rates(&eq, &CubicSpline, h, &p, &list);
    let centre = n / 2 * n + n / 2;
    assert_relative_eq!(a[centre][0], -b[0] / rho0, max_relative = 3e-3);
    assert_relative_eq!(a[centre][1], -b[1] / rho0, max_relative = 3e-3);
    assert_relative_eq!(r[centre], -rho0 * (g[0][0] + g[1][1]), max_relative = 3e-3);
}

/// In 1D at a whole-number h/dx the lattice sums reproduce the continuum first moment
/// exactly (the symmetric sum of `x dW/dx` over a lattice is a trapezoid rule of a
/// piecewise polynomial that is exact for it), so the gradient of a linear field is
/// exact to round-off. At h/dx = 3.25 the lattice sum `sum_j dx |x_j| |dW/dr|` is
/// 1.0016456 (evaluated by hand from the spline), the 0.16% by which plane waves run
/// fast at that ratio.
#[test]
fn rates_are_exact_for_linear_fields_in_1d_at_whole_h_ratio() {
    let (n, dx, rho0, c0) = (40usize, 0.04, 1.0, 340.0);
    for (ratio, lattice_factor) in [(3.0, 1.0), (3.25, 1.001_645_6)] {
        let h = ratio * dx;
        let x: Vec<[f64; 1]> = (0..n).map(|i| [i as f64 * dx]).collect();
        let drho = x.iter().map(|x| 7.0 * x[0] / (c0 * c0)).collect();
        let p = Particles::new(
            x,
            vec![[0.0]; n],
            drho,
            vec![rho0 * dx; n],
            vec![Role::Fluid; n],
        )
        .unwrap();
        let eq = LinearAcoustics::new(rho0, c0)
            .unwrap()
            .with_linearisation(Linearisation::Strict);
        let (_, a, _) = evaluate_rates(&eq, &CubicSpline, h, &p, &all_pairs(p.x(), 2.0 * h));
        assert_relative_eq!(
            a[n / 2][0],
            -7.0 / rho0 * lattice_factor,
            max_relative = 1e-7
        );
    }
}

/// Driven particles get zero rates: they are prescribed, not integrated.
#[test]
fn driven_rows_are_zero() {
    let x: Vec<[f64; 1]> = (0..10).map(|i| [i as f64 * 0.1]).collect();
    let role = (0..10)
        .map(|i| if i < 5 { Role::Driven } else { Role::Fluid })
        .collect();
    let mut p = Particles::at_rest(x, 0.1, role).unwrap();
    p.fields_mut()
        .drho
        .iter_mut()
        .enumerate()
        .for_each(|(i, d)| *d = 1e-4 * i as f64);
    let eq = LinearAcoustics::new(1.0, 340.0).unwrap();
    let list = all_pairs(p.x(), 0.26);
    let (_, a, _) = evaluate_rates(&eq, &CubicSpline, 0.13, &p, &list);
    assert!(a[..5].iter().all(|v| v[0] == 0.0));
    assert!(a[5..].iter().all(|v| v[0] != 0.0));
}

/// A right-going Gaussian pulse (`u = c0 drho / rho0`) of 20 particles per standard
/// deviation travels at c0. The lattice makes plane waves about 0.16% fast at
/// h/dx = 3.25 and dispersion at this width shifts the pulse by less than that
/// (docs/theory.md); the centroid of the pulse is measured to better than 0.01 dx. So
/// the speed must match c0 within 0.3%; the wrong kernel normalisation (x1.5) or a
/// missing density factor would be off by tens of per cent.
#[test]
fn a_pulse_travels_at_the_speed_of_sound() {
    let (dx, c0, rho0) = (1.0, 1.0, 1.0);
    let h = 3.25 * dx;
    let sigma = 20.0 * dx;
    let x0 = 150.0;
    let n = 600;
    let x: Vec<[f64; 1]> = (0..n).map(|i| [i as f64 * dx]).collect();
    let drho: Vec<f64> = x
        .iter()
        .map(|x| 1e-3 * (-(x[0] - x0).powi(2) / (2.0 * sigma * sigma)).exp())
        .collect();
    let u = drho.iter().map(|d| [c0 * d / rho0]).collect();
    let particles = Particles::new(x, u, drho, vec![rho0 * dx; n], vec![Role::Fluid; n]).unwrap();
    let eq = LinearAcoustics::new(rho0, c0)
        .unwrap()
        .with_linearisation(Linearisation::Strict);
    let mut sim = SimulationBuilder::new(particles, eq, NoSource, h, 0.2 * h / c0)
        .build()
        .unwrap();
    let centroid = |p: &Particles<f64, 1>| {
        let peak = p.drho().iter().cloned().fold(0.0, f64::max);
        let (mut sum, mut weight) = (0.0, 0.0);
        for (x, d) in p.x().iter().zip(p.drho()) {
            if *d > 0.2 * peak {
                sum += x[0] * d;
                weight += d;
            }
        }
        sum / weight
    };
    let start = centroid(sim.particles());
    let t_end = 200.0;
    sim.run(t_end).unwrap();
    let speed = (centroid(sim.particles()) - start) / t_end;
    assert_relative_eq!(speed, c0, max_relative = 3e-3);
}
