//! VTK snapshots (feature `vtk`): written, read back with `vtkio`'s own parser, values
//! checked; a time series from a run; errors for paths that cannot be written.
//!
//! `cargo test --release --features vtk --test vtk`

use std::ops::ControlFlow;
use std::path::PathBuf;

use sph_acoustics::lattice::{LatticeScene, Region};
use sph_acoustics::vtk::{write_vtk, VtkSeries};
use sph_acoustics::*;
use vtkio::model::{Attribute, DataSet, PolyDataPiece, VertexNumbers, Vtk};

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("sph_acoustics_vtk_{}_{name}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn piece(vtk: Vtk) -> PolyDataPiece {
    match vtk.data {
        DataSet::PolyData { pieces, .. } => {
            assert_eq!(pieces.len(), 1);
            pieces[0].load_piece_data(None).unwrap()
        }
        other => panic!("not polydata: {other:?}"),
    }
}

/// A point data array by name: a scalars/vectors attribute or an array of a field.
fn point_array(piece: &PolyDataPiece, name: &str) -> Vec<f64> {
    for attribute in &piece.data.point {
        match attribute {
            Attribute::DataArray(array) if array.name == name => {
                return array.data.cast_into::<f64>().unwrap()
            }
            Attribute::Field { data_array, .. } => {
                if let Some(array) = data_array.iter().find(|a| a.name == name) {
                    assert_eq!(array.elem, 1);
                    return array.data.cast_into::<f64>().unwrap();
                }
            }
            _ => {}
        }
    }
    panic!("no point data {name}")
}

/// A 2D scene with a driven strip and non-trivial fields: every value read back equals
/// the value written (binary f64: exactly).
#[test]
fn a_2d_snapshot_reads_back_exactly() {
    let linear = LinearAcoustics::new(1.2_f64, 343.0).unwrap();
    let mut parts = LatticeScene::new(Region::cuboid([-0.1, 0.0], [0.5, 0.3]).unwrap(), 0.05, 1.2)
        .unwrap()
        .driven(Region::half_space([0.0, 0.0], [-1.0, 0.0]).unwrap())
        .parts(linear)
        .unwrap();
    parts.set_fields(|x| {
        (
            1e-5 * (7.0 * x[0] + 3.0 * x[1]).sin(),
            [x[1] - 0.1, -0.3 * x[0]],
        )
    });
    let particles = parts.particles;
    let path = scratch("2d").join("snapshot.vtk");
    write_vtk(&path, &particles, &linear, "2D test").unwrap();

    let vtk = Vtk::import(&path).unwrap();
    assert_eq!(vtk.title, "2D test");
    let piece = piece(vtk);
    let n = particles.len();
    assert_eq!(n, 12 * 6);
    assert_eq!(piece.num_points(), n);
    let points = piece.points.cast_into::<f64>().unwrap();
    let pressure = point_array(&piece, "pressure");
    let drho = point_array(&piece, "drho");
    let velocity = point_array(&piece, "velocity");
    let role = point_array(&piece, "role");
    for i in 0..n {
        let x = particles.x()[i];
        assert_eq!(&points[3 * i..3 * i + 3], &[x[0], x[1], 0.0]);
        assert_eq!(drho[i], particles.drho()[i]);
        assert_eq!(pressure[i], 343.0 * 343.0 * particles.drho()[i]);
        let u = particles.u()[i];
        assert_eq!(&velocity[3 * i..3 * i + 3], &[u[0], u[1], 0.0]);
        let expected = if particles.role()[i] == Role::Driven {
            1.0
        } else {
            0.0
        };
        assert_eq!(role[i], expected);
    }
    assert_eq!(role.iter().filter(|r| **r == 1.0).count(), 2 * 6);
    assert!(pressure.iter().any(|p| p.abs() > 1e-2));
    match piece.verts {
        Some(VertexNumbers::Legacy {
            num_cells,
            vertices,
        }) => {
            assert_eq!(num_cells as usize, n);
            assert_eq!(vertices.len(), 2 * n);
            assert_eq!(&vertices[..4], &[1, 0, 1, 1]);
        }
        other => panic!("vertices: {other:?}"),
    }
    std::fs::remove_dir_all(path.parent().unwrap()).ok();
}

/// 1D and 3D pad and keep their coordinates; f32 particles are written as f64 values
/// equal to the f32 ones.
#[test]
fn one_and_three_dimensions_and_f32() {
    let dir = scratch("dims");
    let p1 = Particles::<f32, 1>::at_rest(vec![[0.25], [0.75]], 0.5, vec![Role::Fluid; 2]).unwrap();
    let eq32 = LinearAcoustics::new(1.0_f32, 340.0).unwrap();
    write_vtk(dir.join("one.vtk"), &p1, &eq32, "1D").unwrap();
    let piece1 = piece(Vtk::import(dir.join("one.vtk")).unwrap());
    let points = piece1.points.cast_into::<f64>().unwrap();
    assert_eq!(points, vec![0.25, 0.0, 0.0, 0.75, 0.0, 0.0]);

    let mut p3 = Particles::<f64, 3>::at_rest(
        vec![[0.1, 0.2, 0.3], [0.4, 0.5, 0.6]],
        1e-3,
        vec![Role::Fluid, Role::Driven],
    )
    .unwrap();
    p3.fields_mut().u[1] = [1.0, -2.0, 3.0];
    let eq = LinearAcoustics::new(1.0, 340.0).unwrap();
    write_vtk(dir.join("three.vtk"), &p3, &eq, "3D").unwrap();
    let piece3 = piece(Vtk::import(dir.join("three.vtk")).unwrap());
    assert_eq!(
        piece3.points.cast_into::<f64>().unwrap(),
        vec![0.1, 0.2, 0.3, 0.4, 0.5, 0.6]
    );
    assert_eq!(
        point_array(&piece3, "velocity"),
        vec![0.0, 0.0, 0.0, 1.0, -2.0, 3.0]
    );
    assert_eq!(point_array(&piece3, "role"), vec![0.0, 1.0]);
    std::fs::remove_dir_all(&dir).ok();
}

/// A series from a run of the closed pipe: the numbered files, the `.vtk.series` list
/// with the simulated times, and the last snapshot equal to the final state.
#[test]
fn a_series_from_a_run() {
    let dx = 0.02;
    let linear = LinearAcoustics::new(1.0, 340.0)
        .unwrap()
        .with_linearisation(Linearisation::Strict);
    let mut parts = LatticeScene::new(Region::cuboid([0.0], [1.0]).unwrap(), dx, 1.0)
        .unwrap()
        .wall(Wall::rigid([0.0], [1.0]).unwrap())
        .wall(Wall::rigid([1.0], [-1.0]).unwrap())
        .parts(linear)
        .unwrap();
    parts.set_fields(|x| ((std::f64::consts::PI * x[0]).cos() / (340.0 * 340.0), [0.0]));
    let equations = parts.equations.clone();
    let h = 1.3 * dx;
    let dt = 0.5 * h / 340.0;
    let mut sim = parts
        .into_builder(NoSource, h, dt)
        .unwrap()
        .build()
        .unwrap();
    let dir = scratch("series");
    let mut series = VtkSeries::new(&dir, "pipe").unwrap();
    series.write(0.0, sim.particles(), &equations).unwrap();
    let mut failure = None;
    sim.run_with(30.0 * dt, |view| {
        if view.step % 10 == 0 {
            if let Err(e) = series.write(view.t, view.particles, &equations) {
                failure = Some(e);
                return ControlFlow::Break(());
            }
        }
        ControlFlow::Continue(())
    })
    .unwrap();
    assert!(failure.is_none(), "{failure:?}");
    let frames = series.len();
    let json = std::fs::read_to_string(series.series_path()).unwrap();
    assert!(json.contains("\"file-series-version\": \"1.0\""));
    let times: Vec<f64> = json
        .lines()
        .filter_map(|l| l.split("\"time\": ").nth(1))
        .map(|t| t.trim_end_matches([' ', '}', ',']).parse().unwrap())
        .collect();
    assert_eq!(times.len(), frames);
    assert_eq!(times[0], 0.0);
    assert!(times.windows(2).all(|w| w[1] > w[0]), "{times:?}");
    for i in 0..frames {
        let name = format!("pipe_{i:06}.vtk");
        assert!(json.contains(&name), "{name}");
        assert!(dir.join(&name).exists());
    }
    // Frames at steps 0, 10, 20, 30: the last is the final state.
    assert_eq!((sim.steps(), frames), (30, 4));
    let last = piece(Vtk::import(dir.join("pipe_000003.vtk")).unwrap());
    assert_eq!(point_array(&last, "drho"), sim.particles().drho());
    let first = piece(Vtk::import(dir.join("pipe_000000.vtk")).unwrap());
    assert_ne!(point_array(&first, "drho"), sim.particles().drho());
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn unwritable_paths_and_bad_names_are_errors() {
    let p = Particles::<f64, 1>::at_rest(vec![[0.0]], 1.0, vec![Role::Fluid]).unwrap();
    let eq = LinearAcoustics::new(1.0, 340.0).unwrap();
    let missing = scratch("errors").join("no/such/folder/x.vtk");
    assert!(matches!(
        write_vtk(&missing, &p, &eq, "x"),
        Err(Error::Output { .. })
    ));
    assert!(matches!(
        VtkSeries::new(scratch("errors"), "a/b"),
        Err(Error::Output { .. })
    ));
    assert!(matches!(
        VtkSeries::new(scratch("errors"), ""),
        Err(Error::Output { .. })
    ));
    let mut series = VtkSeries::new(scratch("errors"), "ok").unwrap();
    assert!(matches!(
        series.write(f64::NAN, &p, &eq),
        Err(Error::InvalidParameter { name: "t", .. })
    ));
    std::fs::remove_dir_all(scratch("errors")).ok();
}

/// A distributed run writes one piece a rank and a `.pvtk` file naming them; the pieces
/// hold every particle once, with the serial run's pressures.
#[test]
fn a_distributed_run_writes_pieces_and_a_pvtk_file() {
    use sph_acoustics::distributed::ThreadRanks;
    use sph_acoustics::vtk::write_vtk_parts;
    let dir = scratch("parts");
    let dx = 0.01;
    let h = 1.3 * dx;
    let scene = || {
        let mut parts = LatticeScene::new(Region::cuboid([0.0, 0.0], [0.4, 0.1]).unwrap(), dx, 1.2)
            .unwrap()
            .parts(LinearAcoustics::new(1.2, 340.0).unwrap())
            .unwrap();
        parts.set_fields(|x: &[f64; 2]| (1e-4 * (-((x[0] - 0.2) / 0.03).powi(2)).exp(), [0.0; 2]));
        parts
            .into_builder(NoSource, h, 0.2 * h / 340.0)
            .unwrap()
            .search(CellList::new())
    };
    let mut serial = scene().build().unwrap();
    serial.run(1e-4).unwrap();
    let paths = ThreadRanks::run(3, |comm| {
        let mut sim = scene().distributed(comm).build().unwrap();
        sim.run(1e-4).unwrap();
        write_vtk_parts(&dir, "snap", &sim, "parts").unwrap()
    })
    .unwrap();
    assert!(paths.iter().all(|p| *p == dir.join("snap.pvtk")));
    let pvtk = std::fs::read_to_string(dir.join("snap.pvtk")).unwrap();
    assert!(pvtk.starts_with("<File version=\"pvtk-1.0\""), "{pvtk}");
    assert!(pvtk.contains("numberOfPieces=\"3\""));
    let mut pressures = Vec::new();
    for rank in 0..3 {
        assert!(pvtk.contains(&format!("<Piece fileName=\"snap_{rank}.vtk\" />")));
        let part = piece(Vtk::import(dir.join(format!("snap_{rank}.vtk"))).unwrap());
        pressures.extend(point_array(&part, "pressure"));
    }
    let mut expected: Vec<f64> = (0..serial.particles().len())
        .map(|i| serial.pressure(i))
        .collect();
    pressures.sort_by(f64::total_cmp);
    expected.sort_by(f64::total_cmp);
    assert_eq!(pressures, expected);
    std::fs::remove_dir_all(&dir).ok();
}
