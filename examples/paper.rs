//! Regenerates Figures 2-8 of Zhang et al. (2015) and an error-against-run-time (Pareto)
//! figure from scratch, as CSV and PNG.
//!
//! ```text
//! cargo run --release --example paper -- all               # everything, into out/paper
//! cargo run --release --example paper -- fig7 --out /tmp/f7
//! cargo run --release --example paper -- pareto --jobs 1 --clock wall
//! ```
//!
//! Sub-commands `fig2` ... `fig8`, `pareto` and `all`. Every figure is a sweep of
//! independent runs of the paper's pipe ([`sph_acoustics::Pipe1d`] with
//! [`Pipe1d::build_with`](sph_acoustics::Pipe1d::build_with), cubic spline, all-pair
//! search), run in parallel with a progress bar. A case that fails is printed with its
//! error, written to `failures.txt`, marked `status = 2` in the CSV and left out of the
//! fits. Sweep points:
//!
//! | figure | sweep | fixed |
//! |---|---|---|
//! | 2 | Table 1 | dx 0.04, h/dx 3.25, C 0.05, pA 50, w 50, t 0.1 s |
//! | 3 | w 10, 25, 50, ..., 200 (every 25) x dx 0.04, 0.06, 0.08, 0.10 | C 0.05, pA 50 |
//! | 4 | w as Fig 3 x C 0.05, 0.10, 0.15 | dx 0.06, pA 50 |
//! | 5 | pA 10, 25, 50, ..., 200 x dx 0.06, 0.08, 0.10 | C 0.05, w 50 |
//! | 6 | pA as Fig 5 x C 0.05, 0.10, 0.15 | dx 0.06, w 50 |
//! | 7, 8 | dx 0.03, 0.04, 0.05, 0.06, 0.08, 0.10, 0.12, 0.15, 0.20, 0.25, 0.30 x C 0.05, 0.10, 0.15 | w 50, pA 50 |
//! | pareto | Fig 7 dx x leap-frog C 0.05 ... 2.0, predictor-corrector C 0.05 ... 0.6; and leap-frog at h/dx 2, 2.5, 3, 4 with C 1.0, 1.5, 1.9 | w 50, pA 50 |
//!
//! Figures 2-8 use the symplectic leap-frog (both integrators reproduce the paper at
//! C <= 0.15). Costs are the thread CPU time of each case by default (`--clock cpu`),
//! which other jobs on the machine barely disturb; `--clock wall` uses wall time.
//! The last line is a `key=value` summary including `wall_s`.

mod common;
#[path = "paper/fit.rs"]
mod fit;
#[path = "paper/sweep.rs"]
mod sweep;

use clap::{Parser, Subcommand};
use common::plot::{Legend, Mark, Plot, Series};
use common::schemes::{CorrectionName, KernelName};
use fit::PowerLaw;
use sph_acoustics::{AllPairs, CubicSpline, LeapFrog, Role};
use std::error::Error;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Instant;
use sweep::{Case, Clock, Measured, Outcome, Runner, Scheme};

/// The paper's base-case error (Table 1, section 4.1).
const PAPER_BASE_EPS: f64 = 1.6e-4;
/// Stated stability limit of the leap-frog with the cubic spline, c0 dt / h.
const LEAPFROG_LIMIT: f64 = 1.9;
/// A run is "degraded" when its eps_wave exceeds this factor times the eps_wave of
/// the lowest Courant number run with otherwise the same parameters.
const DEGRADED_FACTOR: f64 = 2.0;

const OMEGAS: [f64; 9] = [10.0, 25.0, 50.0, 75.0, 100.0, 125.0, 150.0, 175.0, 200.0];
const AMPLITUDES: [f64; 9] = [10.0, 25.0, 50.0, 75.0, 100.0, 125.0, 150.0, 175.0, 200.0];
const FIG3_DX: [f64; 4] = [0.04, 0.06, 0.08, 0.10];
const FIG5_DX: [f64; 3] = [0.06, 0.08, 0.10];
const COURANTS: [f64; 3] = [0.05, 0.10, 0.15];
const DX_GRID: [f64; 11] = [
    0.03, 0.04, 0.05, 0.06, 0.08, 0.10, 0.12, 0.15, 0.20, 0.25, 0.30,
];
const LEAPFROG_COURANTS: [f64; 13] = [
    0.05, 0.10, 0.15, 0.25, 0.5, 0.75, 1.0, 1.25, 1.5, 1.75, 1.9, 1.95, 2.0,
];
const PC_COURANTS: [f64; 10] = [0.05, 0.10, 0.15, 0.2, 0.25, 0.3, 0.35, 0.4, 0.5, 0.6];
const SEARCH_H_RATIOS: [f64; 4] = [2.0, 2.5, 3.0, 4.0];
const SEARCH_COURANTS: [f64; 3] = [1.0, 1.5, 1.9];
/// The kernels and corrections beyond the paper's (issue "Accuracy"), on the Pareto plot.
const ACCURACY_SCHEMES: [(KernelName, CorrectionName); 7] = [
    (KernelName::Cubic, CorrectionName::Kgc),
    (KernelName::WendlandC2, CorrectionName::None),
    (KernelName::WendlandC2, CorrectionName::Kgc),
    (KernelName::WendlandC4, CorrectionName::None),
    (KernelName::WendlandC4, CorrectionName::Kgc),
    (KernelName::Quintic, CorrectionName::None),
    (KernelName::Quintic, CorrectionName::Kgc),
];
const ACCURACY_H_RATIOS: [f64; 3] = [1.3, 2.0, 3.25];
const ACCURACY_COURANTS: [f64; 2] = [1.0, 1.5];
/// The Pareto grid of the accuracy schemes reaches finer spacings, for the
/// ten-times-smaller target.
const ACCURACY_DX: [f64; 8] = [0.015, 0.02, 0.03, 0.04, 0.06, 0.08, 0.10, 0.15];
/// Ten times below the paper's base-case error.
const TENFOLD_EPS: f64 = 1.6e-5;

/// Regenerates the paper's figures and the error-against-time figure.
#[derive(Debug, Parser)]
#[command(
    about = "Regenerates Figures 2-8 of Zhang et al. (2015) and an error-against-run-time \
             (Pareto) figure from scratch, as CSV and PNG",
    long_about = None
)]
struct Args {
    #[command(subcommand)]
    figure: Figure,
    /// Output folder for the CSV and PNG files.
    #[arg(long, global = true, default_value = "out/paper")]
    out: PathBuf,
    /// Worker threads for the sweeps (0: one per core; at most 256).
    #[arg(long, global = true, default_value_t = 0)]
    jobs: usize,
    /// Clock that measures the cost of each case.
    #[arg(long, global = true, value_enum, default_value_t = Clock::Cpu)]
    clock: Clock,
    /// h/dx of every case except the pareto h/dx search.
    #[arg(long, global = true, default_value_t = 3.25)]
    h_ratio: f64,
    /// Timing repeats of the cheapest and the paper configurations (pareto).
    #[arg(long, global = true, default_value_t = 3)]
    repeats: usize,
    /// No progress bars.
    #[arg(long, global = true)]
    quiet: bool,
}

/// Which figure to make.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Subcommand)]
enum Figure {
    /// Pressure against position at t = 0.1 s, SPH against exact (Table 1).
    Fig2,
    /// eps against w, one line per particle spacing (C 0.05).
    Fig3,
    /// eps against w, one line per Courant number (dx 0.06).
    Fig4,
    /// eps against pA, one line per particle spacing (w 50, C 0.05).
    Fig5,
    /// eps against pA, one line per Courant number (dx 0.06).
    Fig6,
    /// eps against dx, log-log, per Courant number, with the fitted slope.
    Fig7,
    /// CPU time against dx, log-log, per Courant number, with fitted slopes.
    Fig8,
    /// eps against run time for every integrator and Courant number (Pareto front),
    /// and the cheapest configuration that reaches the paper's base-case error.
    Pareto,
    /// All of the above.
    All,
}

/// State shared by the figures of one invocation.
struct Ctx {
    out: PathBuf,
    runner: Runner,
    clock: Clock,
    h_ratio: f64,
    repeats: usize,
    /// `key=value` pairs for the summary line.
    summary: Vec<(String, String)>,
}

impl Ctx {
    fn base(&self) -> Case {
        Case {
            h_ratio: self.h_ratio,
            ..Case::table1()
        }
    }

    fn note(&mut self, key: &str, value: String) {
        self.summary.push((key.to_string(), value));
    }

    fn time_label(&self) -> &'static str {
        match self.clock {
            Clock::Cpu => "CPU time of the run (s)",
            Clock::Wall => "wall time of the run (s)",
        }
    }
}

/// Status of a case in the CSV files.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Status {
    /// Completed with a sane error.
    Ok,
    /// Completed, but its error is more than [`DEGRADED_FACTOR`] times that of the
    /// lowest Courant number with otherwise the same parameters (or larger than pA):
    /// the integrator is amplifying.
    Degraded,
    /// The library returned an error.
    Failed,
}

impl Status {
    fn code(self) -> f64 {
        match self {
            Status::Ok => 0.0,
            Status::Degraded => 1.0,
            Status::Failed => 2.0,
        }
    }
}

/// A case with its outcome and status.
#[derive(Debug, Clone)]
struct Row {
    case: Case,
    outcome: Outcome,
    status: Status,
}

impl Row {
    fn ok(&self) -> Option<&Measured> {
        match (&self.outcome, self.status) {
            (Ok(m), Status::Ok) => Some(m),
            _ => None,
        }
    }
}

const CSV_HEADER: [&str; 19] = [
    "dx_m",
    "h_ratio",
    "courant",
    "omega_rad_s",
    "amplitude_pa",
    "t_end_s",
    "scheme_0lf_1pc",
    "status_0ok_1degraded_2failed",
    "eps_wave",
    "eps_domain",
    "rms",
    "max",
    "steps",
    "particles",
    "interactions",
    "wall_s",
    "cpu_s",
    "kernel_0cubic_1wc2_2wc4_3quintic",
    "correction_0none_1kgc",
];

fn csv_row(row: &Row) -> Vec<f64> {
    let c = &row.case;
    let mut v = vec![
        c.dx,
        c.h_ratio,
        c.courant,
        c.omega,
        c.amplitude,
        c.t_end,
        c.scheme.code(),
        row.status.code(),
    ];
    match &row.outcome {
        Ok(m) => v.extend([
            m.eps_wave,
            m.eps_domain,
            m.rms,
            m.max,
            m.steps as f64,
            m.particles as f64,
            m.interactions as f64,
            m.wall_s,
            m.cpu_s,
        ]),
        Err(_) => v.extend([f64::NAN; 9]),
    }
    v.push(c.kernel as u8 as f64);
    v.push(c.correction as u8 as f64);
    v
}

fn write_rows(path: &Path, rows: &[Row]) -> Result<(), Box<dyn Error>> {
    common::write_csv(path, &CSV_HEADER, rows.iter().map(csv_row))
}

/// Runs `cases` and classifies them: failed if the library returned an error; degraded
/// if eps_wave is above [`DEGRADED_FACTOR`] times the lowest-Courant case of the same
/// (scheme, h/dx, dx, w, pA, t) in the list, or the largest error exceeds pA.
fn sweep(ctx: &Ctx, label: &str, cases: &[Case]) -> Vec<Row> {
    let outcomes = ctx.runner.run(label, cases);
    let same_group = |a: &Case, b: &Case| {
        a.scheme == b.scheme
            && a.h_ratio == b.h_ratio
            && a.dx == b.dx
            && a.omega == b.omega
            && a.amplitude == b.amplitude
            && a.t_end == b.t_end
    };
    cases
        .iter()
        .zip(&outcomes)
        .map(|(case, outcome)| {
            let status = match outcome {
                Err(_) => Status::Failed,
                Ok(m) => {
                    let reference = cases
                        .iter()
                        .zip(&outcomes)
                        .filter(|(c, o)| same_group(c, case) && o.is_ok())
                        .min_by(|a, b| a.0.courant.total_cmp(&b.0.courant))
                        .and_then(|(_, o)| o.as_ref().ok().map(|r| r.eps_wave));
                    let amplifying = reference.is_some_and(|r| m.eps_wave > DEGRADED_FACTOR * r);
                    if amplifying || m.max > 1.0 {
                        Status::Degraded
                    } else {
                        Status::Ok
                    }
                }
            };
            Row {
                case: *case,
                outcome: outcome.clone(),
                status,
            }
        })
        .collect()
}

/// The points `(x(case), y(measured))` of the ok rows that `keep` selects.
fn points(
    rows: &[Row],
    keep: impl Fn(&Case) -> bool,
    x: impl Fn(&Case) -> f64,
    y: impl Fn(&Measured) -> f64,
) -> Vec<(f64, f64)> {
    rows.iter()
        .filter(|r| keep(&r.case))
        .filter_map(|r| r.ok().map(|m| (x(&r.case), y(m))))
        .collect()
}

const POINT_MARKS: [Mark; 3] = [Mark::Points, Mark::Triangles, Mark::Crosses];
/// Line colours (blue, orange, green, red, purple).
const COLORS: [(u8, u8, u8); 5] = [
    (31, 119, 180),
    (255, 127, 14),
    (44, 160, 44),
    (214, 39, 40),
    (148, 103, 189),
];
const BLACK: (u8, u8, u8) = (20, 20, 20);
const GREY: (u8, u8, u8) = (150, 150, 150);

fn write_figure(ctx: &Ctx, name: &str, plot: &Plot, rows: &[Row]) -> Result<(), Box<dyn Error>> {
    let dir = common::out_dir(&ctx.out)?;
    let csv = dir.join(format!("{name}.csv"));
    write_rows(&csv, rows)?;
    let png = dir.join(format!("{name}.png"));
    plot.write_png(&png, 1000, 650)?;
    println!("wrote {} and {}", csv.display(), png.display());
    Ok(())
}

fn eps_label() -> &'static str {
    "ε (eq 15 over the reached region, dimensionless)"
}

fn fig2(ctx: &mut Ctx) -> Result<(), Box<dyn Error>> {
    let case = ctx.base();
    let pipe = case.pipe();
    let start = Instant::now();
    let mut sim = pipe.build_with(CubicSpline, AllPairs, LeapFrog::new())?;
    sim.run(pipe.t_end)?;
    let wall_s = start.elapsed().as_secs_f64();
    let errors = pipe.errors(&sim);
    let exact = pipe.solution::<f64>();
    let particles = sim.particles();
    let profile: Vec<[f64; 3]> = (0..particles.len())
        .filter(|&i| particles.role()[i] == Role::Fluid)
        .map(|i| {
            let x = particles.x()[i][0];
            [x, sim.pressure(i), exact.pressure(x, sim.t())]
        })
        .collect();
    let dir = common::out_dir(&ctx.out)?;
    let csv = dir.join("fig2.csv");
    common::write_csv(
        &csv,
        &["x_m", "p_sph_pa", "p_exact_pa"],
        profile.iter().map(|r| r.to_vec()),
    )?;
    let x_hi = exact.front(pipe.t_end) * 1.15;
    let shown: Vec<&[f64; 3]> = profile.iter().filter(|r| r[0] <= x_hi).collect();
    let plot = Plot::new(
        format!(
            "Fig 2: pressure at t = {} s (pA {} Pa, ω {} rad/s, dx {} m, C {}): ε = {:.3e} (paper 1.6e-4)",
            pipe.t_end, pipe.amplitude, pipe.omega, pipe.dx, pipe.courant, errors.eps_wave
        ),
        "x (m)",
        "p (Pa)",
    )
    .with(Series::new(
        "exact, p = pA sin(ωt − kx) behind the front",
        shown.iter().map(|r| (r[0], r[2])).collect(),
        Mark::Line,
    ))
    .with(Series::new(
        "SPH (every 12th particle, as in the paper)",
        shown.iter().step_by(12).map(|r| (r[0], r[1])).collect(),
        Mark::Points,
    ));
    let mut plot = plot;
    plot.x_range = Some((pipe.x_source_end, x_hi));
    plot.y_range = Some((-1.4 * pipe.amplitude, 1.4 * pipe.amplitude));
    let png = dir.join("fig2.png");
    plot.write_png(&png, 1000, 650)?;
    println!("wrote {} and {}", csv.display(), png.display());
    println!(
        "fig2: eps_wave = {:.4e} (paper 1.6e-4), eps_domain = {:.4e}, rms = {:.4e}, max = {:.4e}, wall {:.3} s (paper 141.6 s CPU)",
        errors.eps_wave, errors.eps_domain, errors.rms, errors.max, wall_s
    );
    ctx.note("fig2_eps", common::sci(errors.eps_wave));
    Ok(())
}

/// Figures 3-6: eps against one parameter (`omega` or `amplitude`), one line per value
/// of another (`dx` or `courant`).
#[allow(clippy::too_many_arguments)]
fn line_figure(
    ctx: &mut Ctx,
    name: &str,
    title: &str,
    xs: &[f64],
    set_x: fn(&mut Case, f64),
    get_x: fn(&Case) -> f64,
    x_label: &str,
    lines: &[f64],
    set_line: fn(&mut Case, f64),
    get_line: fn(&Case) -> f64,
    line_label: fn(f64) -> String,
    base: Case,
) -> Result<Vec<Row>, Box<dyn Error>> {
    let mut cases = Vec::new();
    for &l in lines {
        for &x in xs {
            let mut c = base;
            set_line(&mut c, l);
            set_x(&mut c, x);
            cases.push(c);
        }
    }
    let rows = sweep(ctx, name, &cases);
    let mut plot = Plot::new(title, x_label, eps_label()).legend_at(Legend::UpperLeft);
    let mut top: f64 = 0.0;
    for (k, &l) in lines.iter().enumerate() {
        let pts = points(&rows, |c| get_line(c) == l, get_x, |m| m.eps_wave);
        top = pts.iter().map(|p| p.1).fold(top, f64::max);
        plot = plot.with(
            Series::new(line_label(l), pts, Mark::LinePoints).with_color(COLORS[k % COLORS.len()]),
        );
    }
    // Linear axes from zero, as in the paper: a small change looks small.
    if top > 0.0 {
        plot.y_range = Some((0.0, 1.1 * top));
    }
    write_figure(ctx, name, &plot, &rows)?;
    report_failures(ctx, name, &rows)?;
    Ok(rows)
}

/// Prints every failed case of a figure and lists every failed or degraded one, with
/// the command that reruns it, in `<name>_not_ok.txt` (removed when there is none).
fn report_failures(ctx: &Ctx, name: &str, rows: &[Row]) -> Result<(), Box<dyn Error>> {
    let mut text = String::new();
    let mut degraded = 0;
    for r in rows.iter().filter(|r| r.status != Status::Ok) {
        match &r.outcome {
            Err(e) => {
                println!(
                    "{name}: FAILED {} ({e}); rerun: {}",
                    r.case,
                    r.case.command()
                );
                writeln!(
                    text,
                    "FAILED {}: {e}\n    rerun: {}",
                    r.case,
                    r.case.command()
                )?;
            }
            Ok(m) => {
                degraded += 1;
                writeln!(
                    text,
                    "degraded {}: eps_wave = {:.3e}, max = {:.3e}\n    rerun: {}",
                    r.case,
                    m.eps_wave,
                    m.max,
                    r.case.command()
                )?;
            }
        }
    }
    let path = ctx.out.join(format!("{name}_not_ok.txt"));
    if text.is_empty() {
        if path.exists() {
            std::fs::remove_file(&path)?;
        }
    } else {
        std::fs::write(&path, text)?;
        println!(
            "{name}: {} failed and {degraded} degraded cases (eps_wave > {DEGRADED_FACTOR} x the lowest-C value, or max error > pA), all listed in {}",
            rows.iter().filter(|r| r.status == Status::Failed).count(),
            path.display()
        );
    }
    Ok(())
}

/// eps at `x` on the line `l` of a line figure (NaN if missing).
fn eps_at(rows: &[Row], pick: impl Fn(&Case) -> bool) -> f64 {
    rows.iter()
        .find(|r| pick(&r.case))
        .and_then(|r| r.ok().map(|m| m.eps_wave))
        .unwrap_or(f64::NAN)
}

fn fig3(ctx: &mut Ctx) -> Result<(), Box<dyn Error>> {
    let base = ctx.base();
    let rows = line_figure(
        ctx,
        "fig3",
        "Fig 3: error against angular frequency, per particle spacing (C = 0.05, pA = 50 Pa)",
        &OMEGAS,
        |c, x| c.omega = x,
        |c| c.omega,
        "ω (rad/s)",
        &FIG3_DX,
        |c, l| c.dx = l,
        |c| c.dx,
        |l| format!("dx = {l} m"),
        base,
    )?;
    for dx in FIG3_DX {
        let e = |w: f64| eps_at(&rows, |c| c.dx == dx && c.omega == w);
        println!(
            "fig3: dx {dx}: eps(w=10) {:.3e}, eps(50) {:.3e}, eps(100) {:.3e}, eps(200) {:.3e}; eps(200)/eps(100) = {:.2} (> 2: faster than linear)",
            e(10.0),
            e(50.0),
            e(100.0),
            e(200.0),
            e(200.0) / e(100.0)
        );
    }
    let e = |w: f64| eps_at(&rows, |c| c.dx == 0.06 && c.omega == w);
    ctx.note(
        "fig3_ratio_200_100_dx0.06",
        format!("{:.3}", e(200.0) / e(100.0)),
    );
    Ok(())
}

fn fig4(ctx: &mut Ctx) -> Result<(), Box<dyn Error>> {
    let base = Case {
        dx: 0.06,
        ..ctx.base()
    };
    let rows = line_figure(
        ctx,
        "fig4",
        "Fig 4: error against angular frequency, per Courant number (dx = 0.06 m, pA = 50 Pa)",
        &OMEGAS,
        |c, x| c.omega = x,
        |c| c.omega,
        "ω (rad/s)",
        &COURANTS,
        |c, l| c.courant = l,
        |c| c.courant,
        |l| format!("C = {l}"),
        base,
    )?;
    let spread = |w: f64| {
        let v: Vec<f64> = COURANTS
            .iter()
            .map(|&k| eps_at(&rows, |c| c.courant == k && c.omega == w))
            .collect();
        v.iter().cloned().fold(f64::MIN, f64::max) - v.iter().cloned().fold(f64::MAX, f64::min)
    };
    for w in OMEGAS {
        println!(
            "fig4: w {w}: eps(C=0.05) {:.4e}, spread over C {:.2e}",
            eps_at(&rows, |c| c.courant == 0.05 && c.omega == w),
            spread(w)
        );
    }
    ctx.note("fig4_spread_w100", common::sci(spread(100.0)));
    Ok(())
}

fn fig5(ctx: &mut Ctx) -> Result<(), Box<dyn Error>> {
    let base = ctx.base();
    let rows = line_figure(
        ctx,
        "fig5",
        "Fig 5: error against pressure amplitude, per particle spacing (ω = 50 rad/s, C = 0.05)",
        &AMPLITUDES,
        |c, x| c.amplitude = x,
        |c| c.amplitude,
        "pA (Pa)",
        &FIG5_DX,
        |c, l| c.dx = l,
        |c| c.dx,
        |l| format!("dx = {l} m"),
        base,
    )?;
    let paper = [2.7e-4, 3.7e-4, 5.2e-4];
    for (dx, p) in FIG5_DX.iter().zip(paper) {
        let v: Vec<f64> = AMPLITUDES
            .iter()
            .map(|&a| eps_at(&rows, |c| c.dx == *dx && c.amplitude == a))
            .collect();
        let mean = v.iter().sum::<f64>() / v.len() as f64;
        println!(
            "fig5: dx {dx}: eps at pA 50 {:.4e}, mean over pA {:.4e} (paper about {p:.1e}), pA 10 -> 200: {:.4e} -> {:.4e} ({:+.1}%)",
            eps_at(&rows, |c| c.dx == *dx && c.amplitude == 50.0),
            mean,
            v[0],
            v[v.len() - 1],
            100.0 * (v[v.len() - 1] / v[0] - 1.0)
        );
        ctx.note(&format!("fig5_eps_dx{dx}"), common::sci(mean));
    }
    Ok(())
}

fn fig6(ctx: &mut Ctx) -> Result<(), Box<dyn Error>> {
    let base = Case {
        dx: 0.06,
        ..ctx.base()
    };
    let rows = line_figure(
        ctx,
        "fig6",
        "Fig 6: error against pressure amplitude, per Courant number (dx = 0.06 m, ω = 50 rad/s)",
        &AMPLITUDES,
        |c, x| c.amplitude = x,
        |c| c.amplitude,
        "pA (Pa)",
        &COURANTS,
        |c, l| c.courant = l,
        |c| c.courant,
        |l| format!("C = {l}"),
        base,
    )?;
    let mut max_spread: f64 = 0.0;
    let mut at = 0.0;
    for a in AMPLITUDES {
        let v: Vec<f64> = COURANTS
            .iter()
            .map(|&k| eps_at(&rows, |c| c.courant == k && c.amplitude == a))
            .collect();
        let s =
            v.iter().cloned().fold(f64::MIN, f64::max) - v.iter().cloned().fold(f64::MAX, f64::min);
        if s > max_spread {
            max_spread = s;
            at = a;
        }
    }
    let all: Vec<f64> = rows
        .iter()
        .filter_map(|r| r.ok().map(|m| m.eps_wave))
        .collect();
    let mean = all.iter().sum::<f64>() / all.len().max(1) as f64;
    println!(
        "fig6: mean eps {mean:.4e} (paper about 2.6e-4), largest spread over C {max_spread:.2e} at pA {at} (paper 2.0e-5 at pA 200)"
    );
    ctx.note("fig6_eps_mean", common::sci(mean));
    ctx.note("fig6_max_spread", common::sci(max_spread));
    Ok(())
}

fn dx_cases(ctx: &Ctx, scheme: Scheme, courants: &[f64], h_ratio: f64) -> Vec<Case> {
    let mut cases = Vec::new();
    for &courant in courants {
        for &dx in &DX_GRID {
            cases.push(Case {
                dx,
                courant,
                h_ratio,
                scheme,
                ..ctx.base()
            });
        }
    }
    cases
}

fn fig7(ctx: &mut Ctx) -> Result<(), Box<dyn Error>> {
    let cases = dx_cases(ctx, Scheme::LeapFrog, &COURANTS, ctx.h_ratio);
    let rows = sweep(ctx, "fig7", &cases);
    let mut plot = Plot::new(
        "Fig 7: error against particle spacing (ω = 50 rad/s, pA = 50 Pa), log-log",
        "dx (m)",
        eps_label(),
    )
    .log_log()
    .legend_at(Legend::UpperLeft);
    for (k, &courant) in COURANTS.iter().enumerate() {
        let pts = points(&rows, |c| c.courant == courant, |c| c.dx, |m| m.eps_wave);
        if let Some(f) = PowerLaw::fit(&pts) {
            println!(
                "fig7: C {courant}: slope {:.3} (r2 {:.4}, {} points)",
                f.slope, f.r2, f.n
            );
        }
        plot = plot
            .with(Series::new(format!("C = {courant}"), pts, POINT_MARKS[k]).with_color(COLORS[k]));
    }
    let all = points(&rows, |_| true, |c| c.dx, |m| m.eps_wave);
    if let Some(f) = PowerLaw::fit(&all) {
        println!(
            "fig7: all points: slope {:.3} (paper about 1.4; independent run 1.36), r2 {:.4}, {} points",
            f.slope, f.r2, f.n
        );
        plot = plot.with(
            Series::new(
                format!("fit of all points: slope {:.2} (paper 1.4)", f.slope),
                f.line(DX_GRID[0], DX_GRID[DX_GRID.len() - 1]),
                Mark::Dashed,
            )
            .with_color(BLACK),
        );
        ctx.note("fig7_slope", format!("{:.3}", f.slope));
    }
    // The eq (15) norm divides by N: report the slope of the RMS error too.
    let rms = points(&rows, |_| true, |c| c.dx, |m| m.rms);
    if let Some(f) = PowerLaw::fit(&rms) {
        println!(
            "fig7: RMS error (not divided by sqrt N): slope {:.3}",
            f.slope
        );
        ctx.note("fig7_rms_slope", format!("{:.3}", f.slope));
    }
    write_figure(ctx, "fig7", &plot, &rows)?;
    report_failures(ctx, "fig7", &rows)?;
    Ok(())
}

fn fig8(ctx: &mut Ctx) -> Result<(), Box<dyn Error>> {
    let cases = dx_cases(ctx, Scheme::LeapFrog, &COURANTS, ctx.h_ratio);
    let rows = sweep(ctx, "fig8", &cases);
    let clock = ctx.clock;
    let mut plot = Plot::new(
        "Fig 8: run time against particle spacing (ω = 50 rad/s, pA = 50 Pa), log-log",
        "dx (m)",
        ctx.time_label(),
    )
    .log_log();
    let mut series = Vec::new();
    for (k, &courant) in COURANTS.iter().enumerate() {
        let pts = points(&rows, |c| c.courant == courant, |c| c.dx, |m| m.time(clock));
        let fit = PowerLaw::fit(&pts);
        series.push(
            Series::new(format!("C = {courant}"), pts.clone(), POINT_MARKS[k])
                .with_color(COLORS[k]),
        );
        if let Some(f) = fit {
            // The fine end alone, where per-step work dominates fixed costs.
            let fine = PowerLaw::fit(
                &pts.iter()
                    .copied()
                    .filter(|p| p.0 <= 0.1)
                    .collect::<Vec<_>>(),
            );
            println!(
                "fig8: C {courant}: slope {:.3} over 0.03..0.3 (paper about -2.5), {:.3} over 0.03..0.1, r2 {:.4}",
                f.slope,
                fine.map_or(f64::NAN, |g| g.slope),
                f.r2
            );
            series.push(
                Series::new(
                    format!("fit C = {courant}: slope {:.2}", f.slope),
                    f.line(DX_GRID[0], DX_GRID[DX_GRID.len() - 1]),
                    Mark::Dashed,
                )
                .with_color(COLORS[k]),
            );
            ctx.note(&format!("fig8_slope_c{courant}"), format!("{:.3}", f.slope));
        }
    }
    for s in series {
        plot = plot.with(s);
    }
    let pairs: Vec<(f64, f64)> = rows
        .iter()
        .filter(|r| r.case.courant == 0.05)
        .filter_map(|r| r.ok().map(|m| (r.case.dx, m.interactions as f64)))
        .collect();
    if let Some(f) = PowerLaw::fit(&pairs) {
        println!("fig8: pair interactions per run at C 0.05: slope {:.3} (per-step cost ~ N, steps ~ 1/dx: -2)", f.slope);
        ctx.note("fig8_pairs_slope", format!("{:.3}", f.slope));
    }
    write_figure(ctx, "fig8", &plot, &rows)?;
    report_failures(ctx, "fig8", &rows)?;
    Ok(())
}

/// Pareto front of `(time, eps)` points: those no other point beats in both.
fn front(mut pts: Vec<(f64, f64)>) -> Vec<(f64, f64)> {
    pts.sort_by(|a, b| a.0.total_cmp(&b.0));
    let mut best = f64::INFINITY;
    pts.into_iter()
        .filter(|p| {
            let keep = p.1 < best;
            best = best.min(p.1);
            keep
        })
        .collect()
}

/// Number of bisection steps on dx after the grid search of the cheapest configurations.
const REFINE_STEPS: usize = 4;

/// Sharpens each grid candidate: bisects (geometrically) dx between the candidate and
/// the next coarser grid spacing, keeping the coarsest dx that still reaches the paper's
/// base-case error with a finite field and a largest error below pA. At a fixed
/// integrator, h/dx and C the cost falls with dx, so the coarsest passing dx is the
/// cheapest.
fn refine_dx<'a>(
    ctx: &Ctx,
    candidates: Vec<(&'a str, Option<Row>)>,
) -> Vec<(&'a str, Option<Row>)> {
    let passes = |o: &Outcome| {
        o.as_ref()
            .is_ok_and(|m| m.eps_wave <= PAPER_BASE_EPS && m.max <= 1.0)
    };
    let mut state: Vec<(Option<Row>, f64)> = candidates
        .iter()
        .map(|(_, row)| {
            let hi = row.as_ref().map_or(f64::NAN, |r| {
                DX_GRID
                    .iter()
                    .copied()
                    .find(|&d| d > r.case.dx)
                    .unwrap_or(f64::NAN)
            });
            (row.clone(), hi)
        })
        .collect();
    for _ in 0..REFINE_STEPS {
        let mids: Vec<Case> = state
            .iter()
            .filter_map(|(row, hi)| {
                let r = row.as_ref()?;
                hi.is_finite().then(|| Case {
                    dx: ((r.case.dx * hi).sqrt() * 1e4).round() / 1e4,
                    ..r.case
                })
            })
            .collect();
        if mids.is_empty() {
            break;
        }
        let outcomes = ctx.runner.run("refine", &mids);
        for (mid, outcome) in mids.iter().zip(outcomes) {
            for (row, hi) in state.iter_mut() {
                let Some(r) = row.as_mut() else { continue };
                if !(hi.is_finite()
                    && r.case
                        == Case {
                            dx: r.case.dx,
                            ..*mid
                        })
                {
                    continue;
                }
                if mid.dx <= r.case.dx || mid.dx >= *hi {
                    *hi = f64::NAN;
                } else if passes(&outcome) {
                    *r = Row {
                        case: *mid,
                        outcome: outcome.clone(),
                        status: Status::Ok,
                    };
                } else {
                    *hi = mid.dx;
                }
            }
        }
    }
    candidates
        .into_iter()
        .zip(state)
        .map(|((label, _), (row, _))| (label, row))
        .collect()
}

/// Runs `case` `repeats` times on this thread and returns the fastest and its outcome.
fn time_serially(case: &Case, repeats: usize, clock: Clock) -> Outcome {
    let mut best: Option<Measured> = None;
    for _ in 0..repeats.max(1) {
        let m = sweep::run_case(case)?;
        if best.map_or(true, |b| m.time(clock) < b.time(clock)) {
            best = Some(m);
        }
    }
    best.ok_or_else(|| "no repeat".to_string())
}

fn pareto(ctx: &mut Ctx) -> Result<(), Box<dyn Error>> {
    let clock = ctx.clock;
    let h0 = ctx.h_ratio;
    let mut cases = dx_cases(ctx, Scheme::LeapFrog, &LEAPFROG_COURANTS, ctx.h_ratio);
    cases.extend(dx_cases(
        ctx,
        Scheme::PredictorCorrector,
        &PC_COURANTS,
        ctx.h_ratio,
    ));
    for &h in SEARCH_H_RATIOS.iter().filter(|&&h| h != ctx.h_ratio) {
        cases.extend(dx_cases(ctx, Scheme::LeapFrog, &SEARCH_COURANTS, h));
    }
    for (kernel, correction) in ACCURACY_SCHEMES {
        for h_ratio in ACCURACY_H_RATIOS {
            for courant in ACCURACY_COURANTS {
                for dx in ACCURACY_DX {
                    cases.push(Case {
                        dx,
                        h_ratio,
                        courant,
                        kernel,
                        correction,
                        ..Case::table1()
                    });
                }
            }
        }
    }
    let paper_parts =
        |c: &Case| c.kernel == KernelName::Cubic && c.correction == CorrectionName::None;
    let rows = sweep(ctx, "pareto", &cases);
    let n_failed = rows.iter().filter(|r| r.status == Status::Failed).count();
    let n_degraded = rows.iter().filter(|r| r.status == Status::Degraded).count();
    println!(
        "pareto: {} cases, {} ok, {} degraded (eps > {DEGRADED_FACTOR} x its lowest-C value or max error > pA), {} failed",
        rows.len(),
        rows.len() - n_failed - n_degraded,
        n_degraded,
        n_failed
    );
    report_failures(ctx, "pareto", &rows)?;
    // Per integrator: the largest Courant number at which every dx stays ok.
    for (scheme, courants) in [
        (Scheme::LeapFrog, &LEAPFROG_COURANTS[..]),
        (Scheme::PredictorCorrector, &PC_COURANTS[..]),
    ] {
        let mut largest_all_ok = None;
        for &c in courants {
            let all_ok = rows
                .iter()
                .filter(|r| {
                    r.case.scheme == scheme && r.case.courant == c && r.case.h_ratio == ctx.h_ratio
                })
                .all(|r| r.status == Status::Ok);
            if all_ok {
                largest_all_ok = Some(c);
            } else {
                break;
            }
        }
        let first_bad: Vec<String> = rows
            .iter()
            .filter(|r| {
                r.case.scheme == scheme && r.case.h_ratio == ctx.h_ratio && r.status != Status::Ok
            })
            .map(|r| format!("C {} dx {}", r.case.courant, r.case.dx))
            .take(6)
            .collect();
        println!(
            "pareto: {}: every dx ok up to C = {:?}; first non-ok cases: {}",
            scheme.name(),
            largest_all_ok,
            first_bad.join(", ")
        );
        ctx.note(
            &format!("courant_ok_{}", scheme.name()),
            largest_all_ok.map_or("none".into(), |c| c.to_string()),
        );
    }

    let ceiling = 1e-1;
    let mut plot = Plot::new(
        format!(
            "Error against run time, dx 0.03-0.3 m, C up to the stability limit (h/dx {})",
            ctx.h_ratio
        ),
        ctx.time_label(),
        eps_label(),
    )
    .log_log()
    .legend_at(Legend::LowerLeft);
    type Group<'a> = (&'a str, Box<dyn Fn(&Case) -> bool>, Mark);
    let groups: [Group; 4] = [
        (
            "leap-frog, C 0.05-2.0",
            Box::new(move |c: &Case| {
                c.scheme == Scheme::LeapFrog && c.h_ratio == h0 && paper_parts(c)
            }),
            Mark::Points,
        ),
        (
            "predictor-corrector, C 0.05-0.6",
            Box::new(move |c: &Case| c.scheme == Scheme::PredictorCorrector && paper_parts(c)),
            Mark::Triangles,
        ),
        (
            "leap-frog, h/dx 2, 2.5, 3, 4, C 1.0-1.9",
            Box::new(move |c: &Case| {
                c.scheme == Scheme::LeapFrog && c.h_ratio != h0 && paper_parts(c)
            }),
            Mark::Crosses,
        ),
        (
            "Wendland C2/C4, quintic, KGC; h/dx 1.3-3.25, C 1.0-1.5",
            Box::new(move |c: &Case| !paper_parts(c)),
            Mark::Points,
        ),
    ];
    let mut all_ok = Vec::new();
    for ((label, keep, mark), color) in groups
        .iter()
        .zip([COLORS[3], COLORS[0], COLORS[2], COLORS[4]])
    {
        let pts: Vec<(f64, f64)> = rows
            .iter()
            .filter(|r| keep(&r.case))
            .filter_map(|r| r.ok().map(|m| (m.time(clock), m.eps_wave)))
            .collect();
        all_ok.extend(pts.iter().copied());
        plot = plot.with(Series::new(*label, pts, *mark).with_color(color));
    }
    let degraded: Vec<(f64, f64)> = rows
        .iter()
        .filter_map(|r| match (&r.outcome, r.status) {
            (Ok(m), Status::Degraded) => Some((m.time(clock), m.eps_wave.min(ceiling))),
            _ => None,
        })
        .collect();
    let front_pts = front(all_ok.clone());
    let t_lo = all_ok.iter().map(|p| p.0).fold(f64::INFINITY, f64::min);
    let t_hi = all_ok.iter().map(|p| p.0).fold(0.0, f64::max);
    plot = plot
        .with(
            Series::new("Pareto front (ok cases)", front_pts.clone(), Mark::Line).with_color(BLACK),
        )
        .with(
            Series::new(
                format!("degraded / unstable (shown at {ceiling} if above)"),
                degraded,
                Mark::Points,
            )
            .with_color(GREY),
        )
        .with(
            Series::new(
                "paper base-case error 1.6e-4",
                vec![(t_lo, PAPER_BASE_EPS), (t_hi, PAPER_BASE_EPS)],
                Mark::Dashed,
            )
            .with_color(COLORS[4]),
        );
    write_figure(ctx, "pareto", &plot, &rows)?;

    // Cheapest configuration reaching the paper's base-case error. Leap-frog cases
    // above its stability limit are excluded even where they completed: at 0.1 s the
    // instability may not have grown yet.
    let admissible = |r: &Row| {
        r.ok().is_some_and(|m| m.eps_wave <= PAPER_BASE_EPS)
            && (r.case.scheme != Scheme::LeapFrog || r.case.courant <= LEAPFROG_LIMIT)
    };
    let cheapest_of = |pick: &dyn Fn(&Case) -> bool| -> Option<Row> {
        rows.iter()
            .filter(|r| pick(&r.case) && admissible(r))
            .min_by(|a, b| {
                let t = |r: &Row| r.ok().map_or(f64::INFINITY, |m| m.time(clock));
                t(a).total_cmp(&t(b))
            })
            .cloned()
    };
    let candidates: Vec<(&str, Option<Row>)> = vec![
        ("cheapest overall", cheapest_of(&|_| true)),
        (
            "cheapest leap-frog at the paper's h/dx",
            cheapest_of(&|c| c.scheme == Scheme::LeapFrog && c.h_ratio == h0 && paper_parts(c)),
        ),
        (
            "cheapest predictor-corrector at the paper's h/dx",
            cheapest_of(&|c| {
                c.scheme == Scheme::PredictorCorrector && c.h_ratio == h0 && paper_parts(c)
            }),
        ),
        (
            "cheapest at the paper's C 0.05 (leap-frog)",
            cheapest_of(&|c| {
                c.scheme == Scheme::LeapFrog
                    && c.h_ratio == h0
                    && c.courant == 0.05
                    && paper_parts(c)
            }),
        ),
        (
            "cheapest with the paper's kernel and equations",
            cheapest_of(&|c| paper_parts(c)),
        ),
    ];
    let candidates = refine_dx(ctx, candidates);
    // Retime the candidates and the paper's configuration serially, in this process.
    let paper_lf = Case {
        h_ratio: 3.25,
        ..Case::table1()
    };
    let paper_pc = Case {
        scheme: Scheme::PredictorCorrector,
        ..paper_lf
    };
    let repeats = ctx.repeats;
    let mut report = String::new();
    writeln!(
        report,
        "| configuration | integrator (kernel, correction) | dx (m) | h/dx | C | eps_wave | rms | {} (best of {repeats}) | paper config / this |",
        match clock {
            Clock::Cpu => "CPU s",
            Clock::Wall => "wall s",
        }
    )?;
    writeln!(report, "|---|---|---|---|---|---|---|---|---|")?;
    eprintln!("pareto: retiming serially ({repeats} repeats each)...");
    let t_paper_lf = time_serially(&paper_lf, repeats, clock);
    let t_paper_pc = time_serially(&paper_pc, repeats, clock);
    let base_time = t_paper_lf
        .as_ref()
        .map(|m| m.time(clock))
        .unwrap_or(f64::NAN);
    let line = |report: &mut String,
                label: &str,
                case: &Case,
                m: &Outcome|
     -> Result<f64, Box<dyn Error>> {
        let (eps, rms, t) = m.as_ref().map_or((f64::NAN, f64::NAN, f64::NAN), |m| {
            (m.eps_wave, m.rms, m.time(clock))
        });
        writeln!(
            report,
            "| {label} | {} ({}, {}) | {} | {} | {} | {:.3e} | {:.2e} | {:.4} | {:.1} |",
            case.scheme.name(),
            case.kernel.name(),
            case.correction.name(),
            case.dx,
            case.h_ratio,
            case.courant,
            eps,
            rms,
            t,
            base_time / t
        )?;
        Ok(base_time / t)
    };
    line(&mut report, "paper (Table 1)", &paper_lf, &t_paper_lf)?;
    line(&mut report, "paper (Table 1)", &paper_pc, &t_paper_pc)?;
    let mut cheapest_name = None;
    let mut overall_ratio = f64::NAN;
    for (label, row) in &candidates {
        match row {
            Some(r) => {
                let m = time_serially(&r.case, repeats, clock);
                let ratio = line(&mut report, label, &r.case, &m)?;
                if *label == "cheapest overall" {
                    overall_ratio = ratio;
                    cheapest_name = Some(format!(
                        "{}/dx{}/h{}/C{}",
                        r.case.scheme.name(),
                        r.case.dx,
                        r.case.h_ratio,
                        r.case.courant
                    ));
                    // Stability beyond the figure's end time: twice the steps.
                    let long = Case {
                        t_end: 2.0 * r.case.t_end,
                        ..r.case
                    };
                    match sweep::run_case(&long) {
                        Ok(m) => println!(
                            "pareto: cheapest configuration run to t = {} s: eps_wave {:.3e}, max {:.3e} (finite: still stable)",
                            long.t_end, m.eps_wave, m.max
                        ),
                        Err(e) => println!("pareto: cheapest configuration FAILED at t = {} s: {e}", long.t_end),
                    }
                }
            }
            None => writeln!(
                report,
                "| {label} | none reaches eps_wave <= 1.6e-4 | | | | | | | |"
            )?,
        }
    }
    // Ten times below the paper's error: the cheapest run reaching it, and the most
    // accurate run that costs no more than the paper's configuration.
    let sane = |r: &Row| r.case.scheme != Scheme::LeapFrog || r.case.courant <= LEAPFROG_LIMIT;
    let tenfold = rows
        .iter()
        .filter(|r| sane(r) && r.ok().is_some_and(|m| m.eps_wave <= TENFOLD_EPS))
        .min_by(|a, b| {
            let t = |r: &Row| r.ok().map_or(f64::INFINITY, |m| m.time(clock));
            t(a).total_cmp(&t(b))
        })
        .cloned();
    let within_paper_cost = rows
        .iter()
        .filter(|r| sane(r) && r.ok().is_some_and(|m| m.time(clock) <= base_time))
        .min_by(|a, b| {
            let e = |r: &Row| r.ok().map_or(f64::INFINITY, |m| m.eps_wave);
            e(a).total_cmp(&e(b))
        })
        .cloned();
    writeln!(report)?;
    writeln!(
        report,
        "| beyond the paper | kernel | correction | dx (m) | h/dx | C | eps_wave | rms | time (s) | paper config / this |"
    )?;
    writeln!(report, "|---|---|---|---|---|---|---|---|---|---|")?;
    for (label, row) in [
        ("cheapest reaching eps_wave <= 1.6e-5", tenfold),
        (
            "most accurate at no more than the paper config's cost",
            within_paper_cost,
        ),
    ] {
        match row {
            Some(r) => {
                let m = time_serially(&r.case, repeats, clock);
                let (eps, rms, t) = m.as_ref().map_or((f64::NAN, f64::NAN, f64::NAN), |m| {
                    (m.eps_wave, m.rms, m.time(clock))
                });
                writeln!(
                    report,
                    "| {label} | {} | {} | {} | {} | {} | {eps:.3e} | {rms:.2e} | {t:.4} | {:.1} |",
                    r.case.kernel.name(),
                    r.case.correction.name(),
                    r.case.dx,
                    r.case.h_ratio,
                    r.case.courant,
                    base_time / t
                )?;
            }
            None => writeln!(report, "| {label} | none in the sweep | | | | | | | | |")?,
        }
    }
    print!("{report}");
    std::fs::write(ctx.out.join("cheapest.md"), &report)?;
    println!("wrote {}", ctx.out.join("cheapest.md").display());
    if let Some(name) = cheapest_name {
        ctx.note("cheapest", name);
    }
    ctx.note("cheapest_ratio", format!("{overall_ratio:.1}"));
    ctx.note("pareto_failed", n_failed.to_string());
    ctx.note("pareto_degraded", n_degraded.to_string());
    Ok(())
}

fn write_failures(ctx: &Ctx) -> Result<(), Box<dyn Error>> {
    let failures = ctx.runner.failures.lock().expect("failures lock");
    let path = ctx.out.join("failures.txt");
    if failures.is_empty() {
        if path.exists() {
            std::fs::remove_file(&path)?;
        }
        return Ok(());
    }
    let mut text = String::new();
    for (case, e) in failures.iter() {
        writeln!(text, "{case}: {e}\n    rerun: {}", case.command())?;
    }
    std::fs::write(&path, text)?;
    println!(
        "{} failed cases listed in {}",
        failures.len(),
        path.display()
    );
    Ok(())
}

fn run(args: &Args) -> Result<Ctx, Box<dyn Error>> {
    let mut ctx = Ctx {
        out: common::out_dir(&args.out)?,
        runner: Runner::new(args.jobs, args.quiet)?,
        clock: args.clock,
        h_ratio: args.h_ratio,
        repeats: args.repeats,
        summary: Vec::new(),
    };
    let all = args.figure == Figure::All;
    let want = |f: Figure| all || args.figure == f;
    type Make = fn(&mut Ctx) -> Result<(), Box<dyn Error>>;
    let figures: [(Figure, Make); 8] = [
        (Figure::Fig2, fig2),
        (Figure::Fig3, fig3),
        (Figure::Fig4, fig4),
        (Figure::Fig5, fig5),
        (Figure::Fig6, fig6),
        (Figure::Fig7, fig7),
        (Figure::Fig8, fig8),
        (Figure::Pareto, pareto),
    ];
    for (figure, make) in figures {
        if want(figure) {
            let start = Instant::now();
            make(&mut ctx)?;
            println!("{figure:?}: {:.1} s", start.elapsed().as_secs_f64());
        }
    }
    write_failures(&ctx)?;
    Ok(ctx)
}

fn main() -> ExitCode {
    let args = Args::parse();
    let start = Instant::now();
    let ctx = match run(&args) {
        Ok(ctx) => ctx,
        Err(e) => {
            eprintln!("error: {e}");
            return ExitCode::from(1);
        }
    };
    let failed = ctx.runner.failures.lock().expect("failures lock").len();
    let executed = *ctx.runner.executed.lock().expect("count lock");
    let mut pairs: Vec<(&str, String)> = vec![
        ("threads", ctx.runner.threads().to_string()),
        ("cases", executed.to_string()),
        ("failed", failed.to_string()),
    ];
    pairs.extend(ctx.summary.iter().map(|(k, v)| (k.as_str(), v.clone())));
    pairs.push(("wall_s", format!("{:.2}", start.elapsed().as_secs_f64())));
    println!("{}", common::summary_line(&pairs));
    ExitCode::SUCCESS
}
