//! Particle snapshots that ParaView opens: legacy VTK polydata through the `vtkio` crate
//! (feature `vtk`).
//!
//! [`write_vtk`] writes one snapshot, a binary (big-endian) legacy `.vtk` file holding
//! the particles as points, each with a vertex cell, and the point data
//!
//! | name | kind | unit |
//! |---|---|---|
//! | `pressure` | `SCALARS` (the active scalars) | Pa |
//! | `velocity` | `VECTORS` (3 components) | m/s |
//! | `drho` | field array, 1 component | kg/m^D |
//! | `role` | field array, integer | 0 fluid, 1 driven, 2 halo |
//!
//! (`drho` and `role` are field arrays because VTK's legacy reader reads only the first
//! `SCALARS` of a file by default; checked with VTK 9.1's `vtkPolyDataReader`.)
//!
//! Coordinates and vectors of a 1D or 2D scene are padded with zeros to three
//! components; values are written as `f64` whatever `T`. [`VtkSeries`] writes numbered
//! snapshots and a `.vtk.series` file (ParaView's JSON file-series format), which
//! ParaView opens as one time-dependent data set with the physical times.
//! [`write_vtk_parts`] writes a distributed run: each rank its own particles, rank 0
//! a `.pvtk` file (VTK's partitioned legacy format) that ParaView opens as the whole.
//!
//! ```
//! use sph_acoustics::{vtk::write_vtk, LinearAcoustics, Particles, Role};
//!
//! let mut particles = Particles::<f64, 2>::at_rest(
//!     vec![[0.0, 0.0], [0.1, 0.0]], 0.01, vec![Role::Driven, Role::Fluid],
//! )?;
//! particles.fields_mut().drho[1] = 1e-5;
//! let equations = LinearAcoustics::new(1.0, 340.0)?;
//! let path = std::env::temp_dir().join("sph_acoustics_vtk_doctest.vtk");
//! write_vtk(&path, &particles, &equations, "two particles")?;
//! let back = vtkio::Vtk::import(&path).unwrap();
//! assert_eq!(back.title, "two particles");
//! # std::fs::remove_file(&path).ok();
//! # Ok::<(), sph_acoustics::Error>(())
//! ```

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use vtkio::model::{
    Attribute, Attributes, ByteOrder, DataSet, FieldArray, PolyDataPiece, Version, VertexNumbers,
    Vtk,
};

use crate::equations::AcousticEquations;
use crate::error::{Error, Result};
use crate::particles::{Particles, Role};
use crate::scalar::Real;

fn output_error(path: &Path, reason: impl ToString) -> Error {
    Error::Output {
        path: path.display().to_string(),
        reason: reason.to_string(),
    }
}

/// The snapshot as a `vtkio` model: polydata with one vertex per particle and the
/// point data of the [module docs](self).
pub fn snapshot<T: Real, const D: usize, E: AcousticEquations<T, D>>(
    particles: &Particles<T, D>,
    equations: &E,
    title: &str,
) -> Result<Vtk> {
    let n = particles.len();
    if D > 3 {
        return Err(Error::InvalidParameter {
            name: "D",
            value: D as f64,
            reason: "VTK points have at most three coordinates",
        });
    }
    let count = u32::try_from(n).map_err(|_| Error::TooManyParticles {
        count: n as f64,
        limit: u32::MAX as usize,
    })?;
    let pad = |v: &[T; D]| -> [f64; 3] {
        let mut out = [0.0; 3];
        for k in 0..D {
            out[k] = v[k].as_f64();
        }
        out
    };
    let points: Vec<f64> = particles.x().iter().flat_map(pad).collect();
    let velocity: Vec<f64> = particles.u().iter().flat_map(pad).collect();
    let drho: Vec<f64> = particles.drho().iter().map(|d| d.as_f64()).collect();
    let pressure: Vec<f64> = particles
        .drho()
        .iter()
        .map(|d| equations.pressure(*d).as_f64())
        .collect();
    let role: Vec<i32> = particles
        .role()
        .iter()
        .map(|r| match r {
            Role::Fluid => 0,
            Role::Driven => 1,
            Role::Halo => 2,
        })
        .collect();
    let vertices: Vec<u32> = (0..count).flat_map(|i| [1, i]).collect();
    Ok(Vtk {
        version: Version::new_legacy(4, 2),
        title: title.replace('\n', " "),
        byte_order: ByteOrder::BigEndian,
        file_path: None,
        data: DataSet::inline(PolyDataPiece {
            points: points.into(),
            verts: Some(VertexNumbers::Legacy {
                num_cells: count,
                vertices,
            }),
            lines: None,
            polys: None,
            strips: None,
            data: Attributes {
                // VTK's legacy reader keeps only the first SCALARS of a file unless told
                // otherwise: `pressure` is the scalars, the others are field arrays,
                // which it always reads.
                point: vec![
                    Attribute::scalars("pressure", 1).with_data(pressure),
                    Attribute::vectors("velocity").with_data(velocity),
                    Attribute::field("FieldData").with_field_data([
                        FieldArray::new("drho", 1).with_data(drho),
                        FieldArray::new("role", 1).with_data(role),
                    ]),
                ],
                cell: Vec::new(),
            },
        }),
    })
}

/// Writes the particles and their pressures (from `equations`' equation of state) as a
/// binary legacy VTK file at `path` (name it `*.vtk`), with `title` as its header line.
/// Fails with [`Error::Output`] when the file cannot be written.
pub fn write_vtk<T: Real, const D: usize, E: AcousticEquations<T, D>>(
    path: impl AsRef<Path>,
    particles: &Particles<T, D>,
    equations: &E,
    title: &str,
) -> Result<()> {
    let path = path.as_ref();
    snapshot(particles, equations, title)?
        .export_be(path)
        .map_err(|e| output_error(path, e))
}

/// Writes a simulation's particles as pieces, one a rank: `dir/NAME_RANK.vtk` with the
/// particles this rank owns ([`Simulation::owns`](crate::Simulation::owns)), and on
/// rank 0 `dir/NAME.pvtk`, VTK's partitioned legacy file (`vtkPDataSetReader`, the
/// "Partitioned Legacy VTK" reader of ParaView), which names every piece: ParaView opens
/// it as one data set. One process writes one piece and the `.pvtk` file. Returns the
/// `.pvtk` path. Every rank calls it; when one fails to write, every rank returns an
/// error ([`Error::Output`] there, [`Error::RankFailed`] elsewhere).
pub fn write_vtk_parts<T, const D: usize, K, N, E, I, S, B>(
    dir: impl AsRef<Path>,
    name: &str,
    sim: &crate::Simulation<T, D, K, N, E, I, S, B>,
    title: &str,
) -> Result<PathBuf>
where
    T: Real,
    K: crate::Kernel<T, D>,
    N: crate::NeighborSearch<T, D>,
    E: AcousticEquations<T, D>,
    I: crate::Integrator<T, D>,
    S: crate::Source<T, D>,
    B: crate::Domain<T, D>,
{
    let dir = dir.as_ref();
    let (rank, ranks) = sim.rank();
    let pvtk = dir.join(format!("{name}.pvtk"));
    let written = (|| -> Result<()> {
        plain_name(dir, name)?;
        std::fs::create_dir_all(dir).map_err(|e| output_error(dir, e))?;
        let owned: Vec<usize> = (0..sim.particles().len())
            .filter(|&i| sim.owns(i))
            .collect();
        let part = sim.particles().select(&owned)?;
        write_vtk(
            dir.join(format!("{name}_{rank}.vtk")),
            &part,
            sim.equations(),
            &format!("{title} (part {rank} of {ranks})"),
        )?;
        if rank == 0 {
            let mut text = format!(
                "<File version=\"pvtk-1.0\"\n      dataType=\"vtkPolyData\"\n      numberOfPieces=\"{ranks}\" >\n"
            );
            for piece in 0..ranks {
                let _ = writeln!(text, "  <Piece fileName=\"{name}_{piece}.vtk\" />");
            }
            text.push_str("</File>\n");
            std::fs::write(&pvtk, text).map_err(|e| output_error(&pvtk, e))?;
        }
        Ok(())
    })();
    // Every rank learns whether one failed.
    let mut failed = [if written.is_err() {
        rank as f64
    } else {
        f64::INFINITY
    }];
    sim.reduce(&mut failed, crate::distributed::Reduce::Min);
    match written {
        Err(error) => Err(error),
        Ok(()) if failed[0].is_finite() => Err(Error::RankFailed {
            rank: failed[0] as usize,
            message: "could not write its VTK part".to_string(),
        }),
        Ok(()) => Ok(pvtk),
    }
}

/// Refuses a file name stem that is not letters, digits, `_`, `-` or `.`.
fn plain_name(dir: &Path, name: &str) -> Result<()> {
    let plain = !name.is_empty()
        && name
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || matches!(c, '_' | '-' | '.'));
    if plain {
        Ok(())
    } else {
        Err(output_error(
            dir,
            format!("name {name:?} must be letters, digits, '_', '-' or '.'"),
        ))
    }
}

/// A time series of snapshots in a folder: `NAME_000000.vtk`, `NAME_000001.vtk`, ... and
/// `NAME.vtk.series`, the JSON list of files and times (s) that ParaView (5.5 and later)
/// opens as one data set with a time axis. The series file is rewritten after every
/// snapshot, so an interrupted run leaves a readable series.
///
/// ```
/// use sph_acoustics::{vtk::VtkSeries, LinearAcoustics, Particles, Role};
///
/// let particles = Particles::<f64, 1>::at_rest(vec![[0.0], [0.1]], 0.1, vec![Role::Fluid; 2])?;
/// let equations = LinearAcoustics::new(1.0, 340.0)?;
/// let dir = std::env::temp_dir().join("sph_acoustics_vtk_series_doctest");
/// let mut series = VtkSeries::new(&dir, "pipe")?;
/// series.write(0.0, &particles, &equations)?;
/// series.write(1e-3, &particles, &equations)?;
/// assert_eq!(series.len(), 2);
/// assert!(dir.join("pipe_000001.vtk").exists() && series.series_path().exists());
/// # std::fs::remove_dir_all(&dir).ok();
/// # Ok::<(), sph_acoustics::Error>(())
/// ```
#[derive(Debug, Clone)]
pub struct VtkSeries {
    dir: PathBuf,
    name: String,
    entries: Vec<(String, f64)>,
}

impl VtkSeries {
    /// A series named `name` (letters, digits, `_`, `-`, `.`) in folder `dir`, created if
    /// missing.
    pub fn new(dir: impl AsRef<Path>, name: &str) -> Result<Self> {
        let dir = dir.as_ref().to_path_buf();
        plain_name(&dir, name)?;
        std::fs::create_dir_all(&dir).map_err(|e| output_error(&dir, e))?;
        Ok(Self {
            dir,
            name: name.to_string(),
            entries: Vec::new(),
        })
    }

    /// Writes the next snapshot, at simulated time `t` (s), and updates the series file;
    /// returns the snapshot's path.
    pub fn write<T: Real, const D: usize, E: AcousticEquations<T, D>>(
        &mut self,
        t: f64,
        particles: &Particles<T, D>,
        equations: &E,
    ) -> Result<PathBuf> {
        crate::error::finite("t", t)?;
        let file = format!("{}_{:06}.vtk", self.name, self.entries.len());
        let path = self.dir.join(&file);
        write_vtk(
            &path,
            particles,
            equations,
            &format!("{} t = {t:e} s", self.name),
        )?;
        self.entries.push((file, t));
        let mut json = String::from("{\n  \"file-series-version\": \"1.0\",\n  \"files\": [\n");
        for (i, (file, t)) in self.entries.iter().enumerate() {
            let comma = if i + 1 < self.entries.len() { "," } else { "" };
            // `{:e}` of a finite f64 is valid JSON number syntax.
            let _ = writeln!(
                json,
                "    {{ \"name\": \"{file}\", \"time\": {t:e} }}{comma}"
            );
        }
        json.push_str("  ]\n}\n");
        let series = self.series_path();
        std::fs::write(&series, json).map_err(|e| output_error(&series, e))?;
        Ok(path)
    }

    /// Snapshots written so far.
    pub fn len(&self) -> usize {
        self.entries.len()
    }

    /// `true` before the first snapshot.
    pub fn is_empty(&self) -> bool {
        self.entries.is_empty()
    }

    /// The `NAME.vtk.series` file to open in ParaView.
    pub fn series_path(&self) -> PathBuf {
        self.dir.join(format!("{}.vtk.series", self.name))
    }
}
