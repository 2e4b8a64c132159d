//! A plane wave at an oblique angle through a periodic 2D box: phase speed, amplitude
//! and error against the exact travelling wave after several periods.
//!
//! ```text
//! cargo run --release --example plane_wave_2d -- --dx 0.025 --angle-deg 30
//! cargo run --release --example plane_wave_2d -- --convergence   # three spacings, fitted order
//! ```
//!
//! The box is `Lx x Ly` with `Lx = lambda / cos(theta)`, `Ly = lambda / sin(theta)`
//! (rounded to whole numbers of particles, which fixes the actual angle and wavelength,
//! both reported), periodic along both axes, so exactly one wavelength fits along each
//! axis and the wave never meets a boundary. Strictly linear equations (fixed
//! particles), cubic spline, cell-list search, leap-frog. The phase is followed step by
//! step from the field's projection on `sin(k.x)` and `cos(k.x)`, and compared with the
//! lattice analysis (`stability::lattice_symbol` and the leap-frog's `sin(w dt/2)`).
//! Writes `field.csv` and `field.png` (the pressure at the end) into `--out`; the last
//! line is `rel_err=.. phase_speed_ratio=.. predicted_ratio=.. amplitude_ratio=..
//! angle_deg=.. particles=.. steps=.. wall_s=..` (and `order=..` with `--convergence`).

mod common;

use clap::Parser;
use sph_acoustics::stability::lattice_symbol;
use sph_acoustics::*;
use std::f64::consts::PI;
use std::ops::ControlFlow;
use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Instant;

/// A plane wave at an angle in a periodic box.
#[derive(Debug, Parser)]
#[command(about, long_about = None)]
struct Args {
    /// Particle spacing dx (m); the wavelength is 1 m.
    #[arg(long, default_value_t = 0.025, allow_negative_numbers = true)]
    dx: f64,
    /// Direction of travel, degrees from the x axis (0 to 90).
    #[arg(long, default_value_t = 30.0, allow_negative_numbers = true)]
    angle_deg: f64,
    /// Smoothing length over spacing, h/dx.
    #[arg(long, default_value_t = 2.0, allow_negative_numbers = true)]
    h_ratio: f64,
    /// Courant number c0 dt / h.
    #[arg(long, default_value_t = 1.0, allow_negative_numbers = true)]
    courant: f64,
    /// Simulated time in wave periods.
    #[arg(long, default_value_t = 3.0, allow_negative_numbers = true)]
    periods: f64,
    /// Also run at dx/2 and dx/4 and fit the order of the RMS error.
    #[arg(long)]
    convergence: bool,
    /// Output folder.
    #[arg(long, default_value = "out/plane_wave_2d")]
    out: PathBuf,
}

/// What one run measured.
struct Outcome {
    rel_err: f64,
    phase_speed_ratio: f64,
    predicted_ratio: f64,
    amplitude_ratio: f64,
    angle_deg: f64,
    particles: usize,
    steps: u64,
    wall_s: f64,
    field: Vec<(f64, f64, f64)>,
    dx: f64,
}

/// Particles along an axis whose wavenumber component is `cosine * 2 pi / lambda`.
fn cells_along(cosine: f64, dx: f64, min_cells: usize) -> (usize, f64) {
    if cosine.abs() < 1e-9 {
        (min_cells, 0.0)
    } else {
        let n = ((1.0 / (cosine.abs() * dx)).round() as usize).max(min_cells);
        (n, cosine.signum() * 2.0 * PI / (n as f64 * dx))
    }
}

fn run(args: &Args, dx: f64) -> Result<Outcome> {
    let (c0, rho0, amplitude) = (340.0, 1.2, 1.0);
    let h = args.h_ratio * dx;
    let theta = args.angle_deg.to_radians();
    // The box must be wider than twice the search radius (2h + skin 0.1h).
    let min_cells = (4.4 * h / dx).ceil() as usize + 2;
    let (nx, kx) = cells_along(theta.cos(), dx, min_cells);
    let (ny, ky) = cells_along(theta.sin(), dx, min_cells);
    let k = [kx, ky];
    let k_norm = (kx * kx + ky * ky).sqrt();
    let unit = [kx / k_norm, ky / k_norm];
    let omega = c0 * k_norm;
    let mut x = Vec::with_capacity(nx * ny);
    for j in 0..ny {
        for i in 0..nx {
            x.push([(i as f64 + 0.5) * dx, (j as f64 + 0.5) * dx]);
        }
    }
    let n = x.len();
    let phase0: Vec<f64> = x.iter().map(|x| k[0] * x[0] + k[1] * x[1]).collect();
    let drho: Vec<f64> = phase0
        .iter()
        .map(|ph| amplitude * ph.sin() / (c0 * c0))
        .collect();
    let u = drho
        .iter()
        .map(|d| [unit[0] * c0 * d / rho0, unit[1] * c0 * d / rho0])
        .collect();
    let particles = Particles::new(x, u, drho, vec![rho0 * dx * dx; n], vec![Role::Fluid; n])?;
    let equations = LinearAcoustics::new(rho0, c0)?.with_linearisation(Linearisation::Strict);
    let dt = args.courant * h / c0;
    let start = Instant::now();
    let mut sim = SimulationBuilder::new(particles, equations, NoSource, h, dt)
        .search(CellList::new())
        .domain(PeriodicBox::new(
            [0.0, 0.0],
            [nx as f64 * dx, ny as f64 * dx],
            [true, true],
        )?)
        .build()?;
    let basis: Vec<(f64, f64)> = phase0.iter().map(|ph| (ph.sin(), ph.cos())).collect();
    let scale = 2.0 / n as f64 * c0 * c0 / amplitude;
    let project = |p: &Particles<f64, 2>| {
        let (mut a, mut b) = (0.0, 0.0);
        for (d, (s, c)) in p.drho().iter().zip(&basis) {
            a += d * s;
            b += d * c;
        }
        (
            (-b * scale).atan2(a * scale),
            ((a * a + b * b).sqrt()) * scale,
        )
    };
    let t_end = args.periods * 2.0 * PI / omega;
    let (mut phase, mut last, mut amplitude_ratio) = (0.0, 0.0, 1.0);
    let stats = sim.run_with(t_end, |view| {
        let (wrapped, a) = project(view.particles);
        let mut delta = wrapped - last;
        delta -= (delta / (2.0 * PI)).round() * 2.0 * PI;
        phase += delta;
        last = wrapped;
        amplitude_ratio = a;
        ControlFlow::Continue(())
    })?;
    let wall_s = start.elapsed().as_secs_f64();
    let t = sim.t();
    let mut sum_sq = 0.0;
    let mut field = Vec::with_capacity(n);
    for (i, x) in sim.particles().x().iter().enumerate() {
        let p = sim.pressure(i);
        let exact = amplitude * (phase0[i] - omega * t).sin();
        sum_sq += (p - exact).powi(2);
        field.push((x[0], x[1], p));
    }
    let g = lattice_symbol::<f64, 2, _>(&CubicSpline, h, dx, k);
    let omega_semi = c0 * (g[0] * g[0] + g[1] * g[1]).sqrt();
    let omega_leap_frog = 2.0 / stats.dt * (omega_semi * stats.dt / 2.0).asin();
    Ok(Outcome {
        rel_err: (sum_sq / n as f64).sqrt() / amplitude,
        phase_speed_ratio: phase / (omega * t),
        predicted_ratio: omega_leap_frog / omega,
        amplitude_ratio,
        angle_deg: ky.atan2(kx).to_degrees(),
        particles: n,
        steps: stats.steps,
        wall_s,
        field,
        dx,
    })
}

fn main() -> ExitCode {
    let args = Args::parse();
    let checks = [
        ("--dx", args.dx > 0.0 && args.dx <= 0.25),
        ("--angle-deg", (0.0..=90.0).contains(&args.angle_deg)),
        ("--h-ratio", args.h_ratio > 0.0 && args.h_ratio.is_finite()),
        ("--courant", args.courant > 0.0 && args.courant.is_finite()),
        ("--periods", args.periods > 0.0 && args.periods.is_finite()),
    ];
    if let Some((name, _)) = checks.iter().find(|(_, ok)| !ok) {
        eprintln!("error: {name} out of range (dx in (0, 0.25] m, angle in [0, 90] degrees, others finite and > 0)");
        return ExitCode::from(2);
    }
    let spacings: Vec<f64> = if args.convergence {
        vec![args.dx, args.dx / 2.0, args.dx / 4.0]
    } else {
        vec![args.dx]
    };
    let mut outcomes = Vec::new();
    for &dx in &spacings {
        match run(&args, dx) {
            Ok(o) => {
                println!(
                    "dx={dx} particles={} steps={} rel_err={:.4e} phase_speed_ratio={:.6} predicted_ratio={:.6} amplitude_ratio={:.6}",
                    o.particles, o.steps, o.rel_err, o.phase_speed_ratio, o.predicted_ratio, o.amplitude_ratio
                );
                outcomes.push(o);
            }
            Err(e) => {
                eprintln!("error: {e}");
                return ExitCode::from(2);
            }
        }
    }
    let first = &outcomes[0];
    let written = (|| -> std::result::Result<(), Box<dyn std::error::Error>> {
        let dir = common::out_dir(&args.out)?;
        common::write_csv(
            &dir.join("field.csv"),
            &["x_m", "y_m", "p_pa"],
            first.field.iter().map(|&(x, y, p)| vec![x, y, p]),
        )?;
        common::plot::write_field_png(
            &dir.join("field.png"),
            &format!(
                "p after {} periods, angle {:.1} deg, dx {} m (lambda 1 m)",
                args.periods, first.angle_deg, first.dx
            ),
            &first.field,
            first.dx,
            1.0,
            (900, 780),
        )?;
        println!("wrote {}", dir.display());
        Ok(())
    })();
    if let Err(e) = written {
        eprintln!("error: {e}");
        return ExitCode::from(1);
    }
    let order = if outcomes.len() > 1 {
        let (a, b) = (&outcomes[0], &outcomes[outcomes.len() - 1]);
        format!(
            " order={:.3}",
            (a.rel_err / b.rel_err).ln() / (a.dx / b.dx).ln()
        )
    } else {
        String::new()
    };
    println!(
        "rel_err={:.4e} phase_speed_ratio={:.6} predicted_ratio={:.6} amplitude_ratio={:.6} angle_deg={:.3} particles={} steps={} wall_s={:.3}{order}",
        first.rel_err, first.phase_speed_ratio, first.predicted_ratio, first.amplitude_ratio, first.angle_deg, first.particles, first.steps, first.wall_s
    );
    ExitCode::SUCCESS
}
