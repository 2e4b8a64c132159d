//! The 2D and 3D parts of the `dispersion` example: one plane wave at a direction, the
//! anisotropy of the phase speed over directions, and the table over schemes.

use crate::common;
use crate::common::plot::{Legend, Mark, Plot, Series};
use crate::common::schemes::{
    CorrectionName, IntegratorName, KernelFn, KernelName, Scheme, SchemeVisitor,
};
use crate::common::wave_nd::{angles, direction, run_plane_wave, PlaneWaveCase, PlaneWaveOutcome};
use sph_acoustics::stability::lattice_phase_speed;
use sph_acoustics::{AcousticEquations, Integrator, Kernel, Linearisation};
use std::f64::consts::PI;
use std::path::Path;

type Failure = Box<dyn std::error::Error>;

/// The options the multi-dimensional runs need.
#[derive(Debug, Clone, Copy)]
pub struct Options {
    /// The `--scheme` name, `custom` for a choice of parts that is none.
    pub scheme_name: &'static str,
    pub kernel: KernelName,
    pub correction: CorrectionName,
    pub integrator: IntegratorName,
    pub h_ratio: f64,
    pub courant: f64,
    pub periods: f64,
}

impl Options {
    /// The scheme these options name (strictly linear).
    pub fn scheme(&self) -> Scheme {
        Scheme {
            kernel: self.kernel,
            correction: self.correction,
            integrator: self.integrator,
            linearisation: Linearisation::Strict,
            h_ratio: self.h_ratio,
        }
    }

    fn case<const D: usize>(&self, ppw: f64, direction: [f64; D]) -> PlaneWaveCase<D> {
        PlaneWaveCase {
            ppw,
            direction,
            h_ratio: self.h_ratio,
            courant: self.courant,
            periods: self.periods,
            corrected: self.correction != CorrectionName::None,
            leap_frog: self.integrator == IntegratorName::LeapFrog,
        }
    }
}

struct Run<const D: usize>(PlaneWaveCase<D>);

impl<const D: usize> SchemeVisitor<D> for Run<D> {
    type Output = sph_acoustics::Result<PlaneWaveOutcome<D>>;
    fn visit<K, E, I>(self, kernel: K, equations: E, integrator: I) -> Self::Output
    where
        K: Kernel<f64, D> + Copy,
        E: AcousticEquations<f64, D>,
        I: Integrator<f64, D>,
    {
        run_plane_wave(self.0, kernel, equations, integrator)
    }
}

/// The lattice analysis of the wave vector `2 pi direction` (wavelength 1).
struct Predict<const D: usize> {
    ppw: f64,
    h_ratio: f64,
    direction: [f64; D],
    corrected: bool,
    courant: Option<f64>,
}

impl<const D: usize> KernelFn<D, f64> for Predict<D> {
    fn call<K: Kernel<f64, D>>(self, kernel: &K) -> f64 {
        let dx = 1.0 / self.ppw;
        let k = self.direction.map(|e| 2.0 * PI * e);
        lattice_phase_speed::<f64, D, K>(
            kernel,
            self.h_ratio * dx,
            dx,
            k,
            self.corrected,
            self.courant,
        )
        .unwrap_or(f64::NAN)
    }
}

/// The lattice analysis of the scheme of `options` for the wave vector
/// `2 pi direction` at `ppw` (wavelength 1), with the leap-frog's phase at the options'
/// Courant number (the predictor-corrector's is left out: semi-discrete).
pub fn predict<const D: usize>(options: &Options, ppw: f64, direction: [f64; D]) -> f64 {
    options
        .scheme()
        .kernel_value(Predict {
            ppw,
            h_ratio: options.h_ratio,
            direction,
            corrected: options.correction != CorrectionName::None,
            courant: (options.integrator == IntegratorName::LeapFrog).then_some(options.courant),
        })
        .unwrap_or(f64::NAN)
}

/// The lattice error alone: the semi-discrete speed of a very long wave along the axis.
pub fn long_wave_limit<const D: usize>(options: &Options) -> f64 {
    options
        .scheme()
        .kernel_value(Predict {
            ppw: 1e5,
            h_ratio: options.h_ratio,
            direction: direction::<D>(0.0, 0.0),
            corrected: options.correction != CorrectionName::None,
            courant: None,
        })
        .unwrap_or(f64::NAN)
}

/// Simulates one plane wave.
pub fn run_case<const D: usize>(
    options: &Options,
    ppw: f64,
    direction: [f64; D],
) -> Result<PlaneWaveOutcome<D>, Failure> {
    Ok(options
        .scheme()
        .dispatch(1.0, 1.0, Run(options.case(ppw, direction)))??)
}

/// One line of the summary for a simulated case.
pub fn case_line<const D: usize>(
    options: &Options,
    ppw: f64,
    outcome: &PlaneWaveOutcome<D>,
) -> String {
    let (azimuth, elevation) = angles(&outcome.k);
    let ppw = actual_ppw(ppw, &outcome.k);
    format!(
        "dim={D} angle_deg={azimuth:.4} elevation_deg={elevation:.4} ppw={ppw:.4} scheme={} kernel={} h_ratio={} correction={} courant={:.4} particles={} steps={} predicted_ratio={} phase_speed_ratio={:.6} amplitude_ratio={:.6} wall_s={:.3}",
        options.scheme_name,
        options.kernel.name(),
        options.h_ratio,
        options.correction.name(),
        options.courant,
        outcome.particles,
        outcome.steps,
        // No prediction (an integrator without an amplification factor, or above its
        // limit) prints `none`, not NaN.
        if outcome.predicted_ratio.is_finite() {
            format!("{:.6}", outcome.predicted_ratio)
        } else {
            "none".to_string()
        },
        outcome.phase_speed_ratio,
        outcome.amplitude_ratio,
        outcome.wall_s,
    )
}

/// Points per wavelength of the simulated wave vector `k` (the box rounds the requested
/// `ppw`, at wavelength 1).
pub fn actual_ppw<const D: usize>(ppw: f64, k: &[f64; D]) -> f64 {
    ppw * 2.0 * PI / k.iter().map(|v| v * v).sum::<f64>().sqrt()
}

/// Elevation (degrees) of the body diagonal (1, 1, 1) above the x-y plane.
fn body_diagonal_elevation() -> f64 {
    (1.0_f64 / 2.0_f64.sqrt()).atan().to_degrees()
}

/// Directions checked by simulation: (label, azimuth, elevation) in degrees.
fn checked_directions(dim: usize) -> Vec<(&'static str, f64, f64)> {
    let body = body_diagonal_elevation();
    let (two_one, two_one_one) = (
        0.5_f64.atan().to_degrees(),
        (1.0 / 5.0_f64.sqrt()).atan().to_degrees(),
    );
    match dim {
        2 => vec![
            ("axis", 0.0, 0.0),
            ("(2,1)", two_one, 0.0),
            ("diagonal", 45.0, 0.0),
        ],
        _ => vec![
            ("axis", 0.0, 0.0),
            ("(2,1,0)", two_one, 0.0),
            ("face diagonal", 45.0, 0.0),
            ("(2,1,1)", two_one, two_one_one),
            ("body diagonal", 45.0, body),
        ],
    }
}

/// The phase speed over directions at 10 and 20 points per wavelength: the analysis
/// over a fan of directions, simulations at the checked ones (with the analysis of the
/// wave vector each simulated, which the box rounds). Writes `anisotropy_{D}d.csv` and
/// one PNG per resolution, `anisotropy_{D}d_{ppw}ppw.png`; returns the summary line.
pub fn anisotropy<const D: usize>(options: &Options, dir: &Path) -> Result<String, Failure> {
    let planes: Vec<(&str, f64)> = if D == 2 {
        vec![("", 0.0)]
    } else {
        vec![
            ("elevation 0", 0.0),
            ("through the body diagonal", body_diagonal_elevation()),
        ]
    };
    let mut rows = Vec::new();
    let mut spread = [(f64::INFINITY, f64::NEG_INFINITY); 2];
    let mut simulated = Vec::new();
    for (p, ppw) in [10.0, 20.0].into_iter().enumerate() {
        let mut plot = Plot::new(
            format!(
                "{D}D phase speed at {ppw} ppw: {}, h/dx {}, {}, C {:.4}",
                options.kernel.name(),
                options.h_ratio,
                options.correction.name(),
                options.courant
            ),
            "azimuth (degrees)",
            "c_numerical / c0",
        );
        for (line, (plane, elevation)) in planes.iter().enumerate() {
            let points: Vec<(f64, f64)> = (0..=90)
                .map(|a| {
                    let value = predict::<D>(options, ppw, direction(a as f64, *elevation));
                    rows.push(vec![D as f64, ppw, a as f64, *elevation, value, f64::NAN]);
                    (a as f64, value)
                })
                .collect();
            for (_, v) in &points {
                spread[p] = (spread[p].0.min(*v), spread[p].1.max(*v));
            }
            let label = if plane.is_empty() {
                "analysis".to_string()
            } else {
                format!("analysis, {plane}")
            };
            plot = plot.with(Series::new(
                label,
                points,
                if line == 0 { Mark::Line } else { Mark::Dashed },
            ));
        }
        let (mut measured, mut analysed) = (Vec::new(), Vec::new());
        for (label, azimuth, elevation) in checked_directions(D) {
            let outcome = run_case::<D>(options, ppw, direction(azimuth, elevation))?;
            let (a, e) = angles(&outcome.k);
            println!("{label:>14}: {}", case_line(options, ppw, &outcome));
            rows.push(vec![
                D as f64,
                actual_ppw(ppw, &outcome.k),
                a,
                e,
                outcome.predicted_ratio,
                outcome.phase_speed_ratio,
            ]);
            measured.push((a, outcome.phase_speed_ratio));
            analysed.push((a, outcome.predicted_ratio));
            simulated.push((ppw, label, outcome));
        }
        plot = plot
            .with(Series::new(
                "simulation (the box's wave vector)",
                measured,
                Mark::Points,
            ))
            .with(Series::new(
                "analysis of the same wave vector",
                analysed,
                Mark::Crosses,
            ))
            .legend_at(Legend::LowerRight);
        plot.write_png(&dir.join(format!("anisotropy_{D}d_{ppw}ppw.png")), 900, 560)?;
    }
    common::write_csv(
        &dir.join(format!("anisotropy_{D}d.csv")),
        &[
            "dim",
            "ppw",
            "azimuth_deg",
            "elevation_deg",
            "predicted_ratio",
            "phase_speed_ratio",
        ],
        rows,
    )?;
    let at = |ppw: f64, label: &str| {
        simulated
            .iter()
            .find(|(p, l, _)| *p == ppw && *l == label)
            .map(|(_, _, o)| (o.phase_speed_ratio, actual_ppw(ppw, &o.k)))
            .unwrap_or((f64::NAN, f64::NAN))
    };
    let diagonal = if D == 2 { "diagonal" } else { "body diagonal" };
    Ok(format!(
        "dim={D} scheme={} kernel={} h_ratio={} correction={} courant={:.4} predicted_min_at_20ppw={:.6} predicted_max_at_20ppw={:.6} anisotropy_at_20ppw={:.2e} phase_speed_ratio_axis_20ppw={:.6} phase_speed_ratio_diagonal={:.6} ppw_diagonal={:.4} predicted_min_at_10ppw={:.6} predicted_max_at_10ppw={:.6}",
        options.scheme_name,
        options.kernel.name(),
        options.h_ratio,
        options.correction.name(),
        options.courant,
        spread[1].0,
        spread[1].1,
        spread[1].1 - spread[1].0,
        at(20.0, "axis").0,
        at(20.0, diagonal).0,
        at(20.0, diagonal).1,
        spread[0].0,
        spread[0].1,
    ))
}

/// Every kernel, h/dx and correction: the analysis at 10, 20 and 40 points per wavelength
/// along the axis and the diagonal (and, in 3D, the face diagonal and (2,1,1)), at the
/// given Courant number with the leap-frog. Returns the markdown lines; writes
/// `dispersion_table_{D}d.csv`.
pub fn table<const D: usize>(options: &Options, dir: &Path) -> Result<Vec<String>, Failure> {
    let directions: Vec<(&str, f64, f64)> = checked_directions(D)
        .into_iter()
        .filter(|(label, _, _)| !matches!(*label, "(2,1)" | "(2,1,0)"))
        .collect();
    let mut header = "| kernel | h/dx | correction |".to_string();
    let mut rule = "|---|---|---|".to_string();
    for ppw in [10, 20, 40] {
        for (label, _, _) in &directions {
            header += &format!(" {ppw} ppw {label} |");
            rule += "---|";
        }
    }
    header += " long-wave limit |";
    rule += "---|";
    let mut lines = vec![header, rule];
    let mut rows = Vec::new();
    for (k, kernel) in KernelName::ALL.into_iter().enumerate() {
        for h_ratio in [1.3, 2.0, 3.0] {
            for (c, correction) in [CorrectionName::None, CorrectionName::Kgc]
                .into_iter()
                .enumerate()
            {
                let local = Options {
                    kernel,
                    correction,
                    integrator: IntegratorName::LeapFrog,
                    h_ratio,
                    ..*options
                };
                let mut line = format!("| {} | {h_ratio} | {} |", kernel.name(), correction.name());
                let mut row = vec![D as f64, k as f64, h_ratio, c as f64];
                for ppw in [10.0, 20.0, 40.0] {
                    for (_, azimuth, elevation) in &directions {
                        let value = predict::<D>(&local, ppw, direction(*azimuth, *elevation));
                        line += &format!(" {value:.5} |");
                        row.push(value);
                    }
                }
                let long_wave = long_wave_limit::<D>(&local);
                line += &format!(" {long_wave:.6} |");
                row.push(long_wave);
                lines.push(line);
                rows.push(row);
            }
        }
    }
    let mut names = vec![
        "dim".to_string(),
        "kernel_index".into(),
        "h_ratio".into(),
        "corrected".into(),
    ];
    for ppw in [10, 20, 40] {
        for (label, _, _) in &directions {
            names.push(format!("ppw{ppw}_{}", label.replace(' ', "_")));
        }
    }
    names.push("long_wave_limit".into());
    let names: Vec<&str> = names.iter().map(|s| s.as_str()).collect();
    common::write_csv(
        &dir.join(format!("dispersion_table_{D}d.csv")),
        &names,
        rows,
    )?;
    Ok(lines)
}
