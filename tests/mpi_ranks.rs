//! Distributed runs over MPI (feature `mpi`): `cargo test --features mpi --test mpi_ranks`
//! starts this program under `mpirun` with 1, 2 and 4 ranks (`--oversubscribe`), and
//! each run checks on every rank that the owned fields are bitwise those of the
//! one-process run (2D standard SPH with a driven strip, 3D adjoint-corrected
//! operators, a periodic box, moving particles that migrate, a scene generated per
//! rank), gathered on rank 0, that
//! with the interior summed while the halo travels they agree within 1e-12 relative,
//! and that a bad decomposition and a mismatched scene fail on every rank without a
//! hang.
//!
//! Started directly (not under `mpirun`), it launches `mpirun` itself; `MPIRUN` names
//! another launcher (`srun`, a full path). As root, OpenMPI needs
//! `OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1`, which it sets for its
//! children.

use std::process::{Command, ExitCode};
use std::time::{Duration, Instant};

mod common;

use sph_acoustics::distributed::{Communicator, Distributed, MpiComm};
use sph_acoustics::*;

/// The longest one `mpirun` may take before it is stopped (s).
const RUN_LIMIT_S: u64 = 300;

fn under_mpirun() -> bool {
    [
        "OMPI_COMM_WORLD_SIZE",
        "PMI_SIZE",
        "PMIX_RANK",
        "MPI_LOCALNRANKS",
    ]
    .iter()
    .any(|v| std::env::var_os(v).is_some())
}

fn main() -> ExitCode {
    // `cargo test` passes harness flags (`--quiet`, filters); they do not apply here.
    if under_mpirun() {
        return ranks_main();
    }
    let exe = std::env::current_exe().expect("this test's own path");
    let launcher = std::env::var("MPIRUN").unwrap_or_else(|_| "mpirun".to_string());
    for ranks in [1, 2, 4] {
        let start = Instant::now();
        let mut child = match Command::new(&launcher)
            .args(["-n", &ranks.to_string(), "--oversubscribe"])
            .arg(&exe)
            .env("OMPI_ALLOW_RUN_AS_ROOT", "1")
            .env("OMPI_ALLOW_RUN_AS_ROOT_CONFIRM", "1")
            .spawn()
        {
            Ok(child) => child,
            Err(e) => {
                eprintln!("mpi_ranks: cannot start {launcher}: {e}");
                return ExitCode::FAILURE;
            }
        };
        let status = loop {
            if let Some(status) = child.try_wait().expect("the launcher's status") {
                break Some(status);
            }
            if start.elapsed() > Duration::from_secs(RUN_LIMIT_S) {
                let _ = child.kill();
                break None;
            }
            std::thread::sleep(Duration::from_millis(50));
        };
        match status {
            Some(status) if status.success() => {
                println!(
                    "mpi_ranks: {ranks} ranks ok in {:.1} s",
                    start.elapsed().as_secs_f64()
                );
            }
            Some(status) => {
                eprintln!("mpi_ranks: {ranks} ranks failed ({status})");
                return ExitCode::FAILURE;
            }
            None => {
                eprintln!("mpi_ranks: {ranks} ranks still running after {RUN_LIMIT_S} s: stopped");
                return ExitCode::FAILURE;
            }
        }
    }
    ExitCode::SUCCESS
}

/// Every rank's `(scene index, drho, u...)` of the particles it owns, on rank 0, sorted.
fn gathered<const D: usize, K, N, E, I, S, B>(
    comm: &MpiComm,
    sim: &Simulation<f64, D, K, N, E, I, S, B>,
) -> Option<Vec<Vec<f64>>>
where
    K: Kernel<f64, D>,
    N: NeighborSearch<f64, D>,
    E: AcousticEquations<f64, D>,
    I: Integrator<f64, D>,
    S: Source<f64, D>,
    B: Domain<f64, D>,
{
    let p = sim.particles();
    let mut flat = Vec::new();
    for i in (0..p.len()).filter(|&i| sim.owns(i)) {
        flat.push(sim.original_indices()[i] as f64);
        flat.push(p.drho()[i]);
        flat.extend(p.u()[i]);
    }
    let parts = comm.gather(&flat)?;
    let mut rows: Vec<Vec<f64>> = parts
        .iter()
        .flat_map(|part| part.chunks(D + 2).map(|c| c.to_vec()))
        .collect();
    rows.sort_by(|a, b| a[0].total_cmp(&b[0]));
    Some(rows)
}

fn serial_rows<const D: usize, K, N, E, I, S, B>(
    sim: &Simulation<f64, D, K, N, E, I, S, B>,
) -> Vec<Vec<f64>>
where
    K: Kernel<f64, D>,
    N: NeighborSearch<f64, D>,
    E: AcousticEquations<f64, D>,
    I: Integrator<f64, D>,
    S: Source<f64, D>,
    B: Domain<f64, D>,
{
    let p = sim.particles();
    let mut rows: Vec<Vec<f64>> = (0..p.len())
        .map(|i| {
            let mut row = vec![sim.original_indices()[i] as f64, p.drho()[i]];
            row.extend(p.u()[i]);
            row
        })
        .collect();
    rows.sort_by(|a, b| a[0].total_cmp(&b[0]));
    rows
}

/// Compares a distributed run of `scene` with its serial run on rank 0; `Err` names
/// the case that differs.
macro_rules! compare {
    ($name:literal, $comm:expr, $scene:expr, $t_end:expr) => {{
        let scene = $scene;
        let mut sim = scene().distributed($comm).build().expect("a valid scene");
        let stats = sim.run($t_end).expect("a stable run");
        assert_eq!(stats.ranks, $comm.size());
        let rows = gathered($comm, &sim);
        if let Some(rows) = rows {
            let mut serial = scene().build().expect("a valid scene");
            serial.run($t_end).expect("a stable run");
            let expected = serial_rows(&serial);
            if rows != expected {
                return Err(format!(
                    "{}: {} ranks differ from the serial run",
                    $name,
                    $comm.size()
                ));
            }
            println!(
                "mpi_ranks: {} on {} ranks bitwise equal ({} particles, {} bytes sent by rank 0)",
                $name,
                $comm.size(),
                expected.len(),
                sim.traffic().bytes_sent()
            );
        }
    }};
}

fn checks(comm: &MpiComm) -> Result<(), String> {
    compare!(
        "2d driven strip",
        comm,
        || common::driven_strip_2d(0.3),
        4e-4
    );
    compare!("3d corrected", comm, common::corrected_box_3d, 1e-4);
    compare!("2d periodic", comm, common::periodic_box_2d, 3e-4);
    // The interior summed while the halo travels (non-blocking MPI): within round-off.
    let mut sim = common::corrected_box_3d()
        .map_domain(|inner| Distributed::over(inner, comm).overlap(true))
        .build()
        .expect("a valid scene");
    sim.run(1e-4).expect("a stable run");
    if let Some(rows) = gathered(comm, &sim) {
        let mut serial = common::corrected_box_3d().build().expect("a valid scene");
        serial.run(1e-4).expect("a stable run");
        let expected = serial_rows(&serial);
        // Each column (drho, u) relative to its largest magnitude.
        let worst = (1..expected[0].len())
            .map(|c| {
                let scale = expected.iter().map(|r| r[c].abs()).fold(0.0, f64::max);
                rows.iter()
                    .zip(&expected)
                    .map(|(a, b)| (a[c] - b[c]).abs() / scale)
                    .fold(0.0, f64::max)
            })
            .fold(0.0, f64::max);
        let same_particles = rows.iter().zip(&expected).all(|(a, b)| a[0] == b[0]);
        if rows.len() != expected.len() || !same_particles || worst > 1e-12 {
            return Err(format!(
                "3d corrected, overlapped: {} ranks differ by {worst:e}",
                comm.size()
            ));
        }
        println!(
            "mpi_ranks: 3d corrected overlapped on {} ranks within {worst:.1e} of the serial run",
            comm.size()
        );
    }
    // A scene generated per rank: no rank makes the whole scene.
    let dx = 0.01;
    let h = 1.3 * dx;
    let strip = || {
        sph_acoustics::lattice::LatticeScene::new(
            sph_acoustics::lattice::Region::cuboid([0.0, 0.0], [0.5, 0.2]).unwrap(),
            dx,
            1.2,
        )
        .unwrap()
    };
    let mut parts = strip()
        .parts_on_rank(common::strict(), comm, 3.0 * h)
        .expect("a valid share");
    parts.set_fields(|x| (common::pulse(x, [0.1, 0.1], 0.03), [0.0; 2]));
    let mut sim = parts
        .into_builder(NoSource, h, 0.3 * h / 340.0)
        .expect("a valid share")
        .search(CellList::new())
        .build()
        .expect("a valid scene");
    sim.run(3e-4).expect("a stable run");
    if let Some(rows) = gathered(comm, &sim) {
        let mut whole = strip().parts(common::strict()).expect("a valid scene");
        whole.set_fields(|x| (common::pulse(x, [0.1, 0.1], 0.03), [0.0; 2]));
        let mut serial = whole
            .into_builder(NoSource, h, 0.3 * h / 340.0)
            .expect("a valid scene")
            .search(CellList::new())
            .build()
            .expect("a valid scene");
        serial.run(3e-4).expect("a stable run");
        if rows != serial_rows(&serial) {
            return Err(format!(
                "2d generated per rank: {} ranks differ",
                comm.size()
            ));
        }
        println!(
            "mpi_ranks: 2d generated per rank on {} ranks bitwise equal",
            comm.size()
        );
    }
    // Moving particles handed between the ranks at every step.
    let mut sim = common::moving_line_1d()
        .domain(Distributed::new(comm).margin(1e-9))
        .build()
        .expect("a valid scene");
    sim.run(1e-3).expect("a stable run");
    if let Some(rows) = gathered(comm, &sim) {
        let mut serial = common::moving_line_1d().build().expect("a valid scene");
        serial.run(1e-3).expect("a stable run");
        if rows != serial_rows(&serial) {
            return Err(format!("1d migrating: {} ranks differ", comm.size()));
        }
        println!(
            "mpi_ranks: 1d migrating on {} ranks bitwise equal ({} hand-overs)",
            comm.size(),
            sim.migrations()
        );
    }
    // Errors reach every rank.
    let small = |courant: f64| common::small_box_2d(6, courant);
    let size = comm.size();
    let thin = small(0.3)
        .domain(Distributed::new(comm).axis(0))
        .build()
        .err();
    let expected_thin = size > 1;
    if expected_thin != matches!(thin, Some(Error::Decomposition { .. })) {
        return Err(format!("rank {}: thin slabs gave {thin:?}", comm.rank()));
    }
    let courant = if comm.rank() == size - 1 { 0.2 } else { 0.3 };
    let mismatched = small(courant).distributed(comm).build().err();
    let expected = if size > 1 {
        Some(Error::MismatchedRanks { what: "dt" })
    } else {
        None
    };
    if mismatched != expected {
        return Err(format!(
            "rank {}: mismatched scenes gave {mismatched:?}",
            comm.rank()
        ));
    }
    Ok(())
}

fn ranks_main() -> ExitCode {
    let Some(universe) = mpi::initialize() else {
        eprintln!("mpi_ranks: MPI was initialised already");
        return ExitCode::FAILURE;
    };
    let comm = MpiComm::world(&universe);
    let result = checks(&comm);
    // A failed comparison returns early on rank 0 only, while the others go on to the
    // next collective: stop them all at once rather than wait for the time limit.
    if let Err(message) = &result {
        use mpi::topology::Communicator as _;
        eprintln!("mpi_ranks: {message}");
        universe.world().abort(1);
    }
    // Every rank's verdict, so that all exit alike.
    let mut failed = [if result.is_err() { 1.0 } else { 0.0 }];
    comm.all_reduce(&mut failed, sph_acoustics::distributed::Reduce::Max);
    if let Err(message) = &result {
        eprintln!("mpi_ranks: {message}");
    }
    if failed[0] != 0.0 {
        ExitCode::FAILURE
    } else {
        ExitCode::SUCCESS
    }
}
