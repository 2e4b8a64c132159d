//! Distributed runs on ranks that are threads of this process (`ThreadRanks`): the
//! fields of every owned particle are bitwise those of the one-process run, with 1, 2
//! and 4 ranks, in 1D, 2D and 3D, for standard SPH and the adjoint-corrected operators,
//! with driven regions, mirror walls, sponges, a periodic box and moving particles; and
//! every error reaches every rank (none waits for a rank that stopped). The same checks
//! run over MPI in `tests/mpi_ranks.rs` (feature `mpi`, launched by `mpirun`).
//!
//! Not with the `parallel` feature, whose blocks of rows depend on the local numbering:
//! its distributed fields agree with the serial ones within round-off, not bitwise.
#![cfg(not(feature = "parallel"))]

mod common;

use common::pulse;
use sph_acoustics::distributed::{Distributed, ThreadRanks};
use sph_acoustics::lattice::{LatticeScene, Region};
use sph_acoustics::*;

/// `(scene index, drho, u)` of every particle a rank owns, sorted by scene index.
type Fields<const D: usize> = Vec<(usize, f64, [f64; D])>;

fn owned_fields<const D: usize, K, N, E, I, S, B>(
    sim: &Simulation<f64, D, K, N, E, I, S, B>,
) -> Fields<D>
where
    K: Kernel<f64, D>,
    N: NeighborSearch<f64, D>,
    E: AcousticEquations<f64, D>,
    I: Integrator<f64, D>,
    S: Source<f64, D>,
    B: Domain<f64, D>,
{
    let p = sim.particles();
    let mut fields: Fields<D> = (0..p.len())
        .filter(|&i| sim.owns(i))
        .map(|i| (sim.original_indices()[i], p.drho()[i], p.u()[i]))
        .collect();
    fields.sort_by_key(|f| f.0);
    fields
}

/// Whether every field of `a` is within `tolerance` of `b`'s, relative to the largest
/// magnitude of that field in `b` (the same particles in the same order).
fn within<const D: usize>(a: &Fields<D>, b: &Fields<D>, tolerance: f64) -> bool {
    let drho_scale = b.iter().map(|f| f.1.abs()).fold(0.0, f64::max);
    let u_scale = b
        .iter()
        .flat_map(|f| f.2.iter().map(|v| v.abs()))
        .fold(0.0, f64::max);
    a.iter().zip(b).all(|(a, b)| {
        a.0 == b.0
            && (a.1 - b.1).abs() <= tolerance * drho_scale
            && (0..D).all(|k| (a.2[k] - b.2[k]).abs() <= tolerance * u_scale)
    })
}

/// Runs `scene` (a builder from a closure, so that every rank makes its own) serially
/// and on 1, 2 and 4 thread ranks to `t_end`, and checks the owned fields bitwise; with
/// `overlap`, the ranks evaluate the interior pairs while the halo travels, and the
/// fields must agree within 1e-12 relative (bitwise on one rank, which has no halo).
macro_rules! check_ranks {
    ($dim:literal, $scene:expr, $t_end:expr) => {
        check_ranks!($dim, $scene, $t_end, false)
    };
    ($dim:literal, $scene:expr, $t_end:expr, $overlap:expr) => {{
        let scene = $scene;
        let overlap: bool = $overlap;
        let mut serial = scene().build().unwrap();
        let serial_stats = serial.run($t_end).unwrap();
        let expected: Fields<$dim> = owned_fields(&serial);
        assert!(
            expected.iter().any(|f| f.1 != 0.0),
            "the wave reaches the particles"
        );
        for ranks in [1, 2, 4] {
            let parts = ThreadRanks::run(ranks, |comm| {
                let mut sim = scene()
                    .map_domain(|inner| Distributed::over(inner, comm).overlap(overlap))
                    .build()
                    .unwrap();
                assert_eq!(sim.halo_pairs().is_some(), overlap);
                let stats = sim.run($t_end).unwrap();
                assert_eq!(stats.ranks, ranks);
                assert_eq!(stats.fluid_particles, serial_stats.fluid_particles);
                assert_eq!(stats.steps, serial_stats.steps);
                assert_eq!(stats.interactions, serial_stats.interactions);
                (owned_fields(&sim), sim.traffic())
            })
            .unwrap();
            let mut joined: Fields<$dim> = parts.iter().flat_map(|p| p.0.clone()).collect();
            joined.sort_by_key(|f| f.0);
            assert_eq!(
                joined.len(),
                expected.len(),
                "{ranks} ranks: every particle once"
            );
            if overlap && ranks > 1 {
                assert!(
                    within(&joined, &expected, 1e-12),
                    "{ranks} ranks overlapped"
                );
            } else {
                for (a, b) in joined.iter().zip(&expected) {
                    assert_eq!(a, b, "{ranks} ranks: particle {} differs", a.0);
                }
            }
            if ranks > 1 {
                assert!(parts
                    .iter()
                    .all(|p| p.1.exchanges > 0 && p.1.values_sent > 0));
            }
        }
    }};
}

#[test]
fn a_driven_2d_strip_matches_the_serial_run_bitwise() {
    check_ranks!(2, || common::driven_strip_2d(0.3), 4e-4);
}

#[test]
fn corrected_operators_walls_and_sponges_match_bitwise_in_2d() {
    let dx = 0.01;
    let h = 2.0 * dx;
    let scene = || {
        let mut parts = LatticeScene::new(Region::cuboid([0.0, 0.0], [0.6, 0.3]).unwrap(), dx, 1.2)
            .unwrap()
            .wall(Wall::new([0.0, 0.0], [1.0, 0.0], WallKind::Rigid).unwrap())
            .wall(Wall::new([0.0, 0.0], [0.0, 1.0], WallKind::Soft).unwrap())
            .sponge(SpongeLayer::new([0.5, 0.0], [1.0, 0.0], 0.1, 2000.0).unwrap())
            .parts(AdjointCorrectedAcoustics::new(1.2, 340.0).unwrap())
            .unwrap();
        parts.set_fields(|x| (pulse(x, [0.1, 0.1], 0.03), [0.0; 2]));
        parts
            .into_builder(NoSource, h, 0.2 * h / 340.0)
            .unwrap()
            .search(CellList::new())
    };
    check_ranks!(2, scene, 3e-4);
    // Mirror images read halo values in the rows' finish, after the halo has arrived.
    check_ranks!(2, scene, 3e-4, true);
}

#[test]
fn a_periodic_box_across_ranks_matches_bitwise() {
    check_ranks!(2, common::periodic_box_2d, 3e-4);
}

#[test]
fn a_3d_box_with_corrected_operators_matches_bitwise() {
    check_ranks!(3, common::corrected_box_3d, 1e-4);
}

#[test]
fn moving_particles_of_the_paper_scheme_match_bitwise_in_1d() {
    check_ranks!(1, common::moving_line_1d, 1e-3);
}

#[test]
fn the_interior_computed_while_the_halo_travels_matches_within_round_off() {
    // Measured: at most 3.5e-15 of the field's largest magnitude (4 ranks, 1D moving
    // particles); 0.2-8.6e-16 in the others.
    check_ranks!(2, || common::driven_strip_2d(0.3), 4e-4, true);
    check_ranks!(2, common::periodic_box_2d, 3e-4, true);
    check_ranks!(3, common::corrected_box_3d, 1e-4, true);
    check_ranks!(1, common::moving_line_1d, 1e-3, true);
}

#[test]
fn too_many_ranks_for_the_scene_fail_on_every_rank() {
    let results = ThreadRanks::run(8, |comm| {
        common::small_box_2d(6, 0.3).distributed(comm).build().err()
    })
    .unwrap();
    for error in results {
        assert!(
            matches!(error, Some(Error::Decomposition { ranks: 8, .. })),
            "{error:?}"
        );
    }
}

#[test]
fn mismatched_scenes_fail_on_every_rank() {
    let results = ThreadRanks::run(2, |comm| {
        use sph_acoustics::distributed::Communicator;
        let courant = if comm.rank() == 1 { 0.2 } else { 0.3 };
        common::small_box_2d(40, courant)
            .distributed(comm)
            .build()
            .err()
    })
    .unwrap();
    for error in results {
        assert_eq!(error, Some(Error::MismatchedRanks { what: "dt" }));
    }
}

#[test]
fn a_part_beyond_the_memory_limit_fails_on_every_rank() {
    let results = ThreadRanks::run(2, |comm| {
        common::small_box_2d(40, 0.3)
            .domain(Distributed::new(comm).memory_per_rank(1e4))
            .build()
            .err()
    })
    .unwrap();
    for error in results {
        assert!(matches!(error, Some(Error::RankMemory { .. })), "{error:?}");
    }
}

#[test]
fn a_time_step_above_the_limit_fails_on_every_rank() {
    let results = ThreadRanks::run(2, |comm| {
        common::small_box_2d(40, 3.0)
            .distributed(comm)
            .build()
            .err()
    })
    .unwrap();
    for error in &results {
        assert!(
            matches!(
                error,
                Some(Error::TimeStepAboveLimit { .. }) | Some(Error::RankFailed { .. })
            ),
            "{error:?}"
        );
    }
    assert!(results
        .iter()
        .any(|e| matches!(e, Some(Error::TimeStepAboveLimit { .. }))));
}

#[test]
fn a_blow_up_stops_every_rank() {
    let results = ThreadRanks::run(2, |comm| {
        let mut sim = common::small_box_2d(40, 3.0)
            .stability_check(StabilityCheck::Off)
            .distributed(comm)
            .build()
            .unwrap();
        sim.run(0.05).err()
    })
    .unwrap();
    for error in &results {
        let error = error.as_ref().expect("every rank stops");
        assert!(
            error.is_blow_up() || matches!(error, Error::RankFailed { .. }),
            "{error:?}"
        );
    }
    assert!(results.iter().flatten().any(|e| e.is_blow_up()));
}

#[test]
fn an_observer_stop_on_one_rank_stops_all() {
    let results = ThreadRanks::run(2, |comm| {
        use sph_acoustics::distributed::Communicator;
        let rank = comm.rank();
        let mut sim = common::small_box_2d(40, 0.3)
            .distributed(comm)
            .build()
            .unwrap();
        let stats = sim
            .run_with(1e-3, |view| {
                if rank == 1 && view.step == 5 {
                    core::ops::ControlFlow::Break(())
                } else {
                    core::ops::ControlFlow::Continue(())
                }
            })
            .unwrap();
        stats.steps
    })
    .unwrap();
    assert_eq!(results, vec![5, 5]);
}

#[test]
fn the_point_source_scene_runs_distributed_with_the_serial_numbers() {
    use sph_acoustics::scene::PointSource;
    let case = PointSource {
        dx: 0.05,
        ..PointSource::default()
    };
    let serial = case.run_2d::<f64>().unwrap();
    for ranks in [2, 3] {
        let parts = ThreadRanks::run(ranks, |comm| {
            case.run_2d_distributed::<f64, _, _>(CubicSpline, comm)
                .unwrap()
        })
        .unwrap();
        for (rank, o) in parts.iter().enumerate() {
            // The sums over the ranks round in another order than the serial one.
            approx::assert_relative_eq!(o.rel_err, serial.rel_err, max_relative = 1e-12);
            assert_eq!(o.microphones, serial.microphones, "rank {rank}");
            assert_eq!(o.decay_measured, serial.decay_measured);
            assert_eq!(o.amp_err, serial.amp_err);
            assert_eq!(o.edge_p, serial.edge_p);
            assert_eq!(o.stats.particles, serial.stats.particles);
            assert_eq!(o.stats.ranks, ranks);
        }
        let first_difference = |a: &[(f64, f64, f64)], b: &[(f64, f64, f64)]| {
            assert_eq!(a.len(), b.len());
            a.iter().zip(b).position(|(x, y)| x != y)
        };
        assert_eq!(first_difference(&parts[0].profile, &serial.profile), None);
        assert_eq!(first_difference(&parts[0].slice, &serial.slice), None);
        assert!(parts[1].profile.is_empty());
    }
}

#[test]
fn probes_gathered_on_rank_0_are_the_serial_series() {
    // The predictor-corrector's last stage updates drho after the last rate: the
    // observer's refresh of the halo matters.
    let scene = || common::driven_strip_2d(0.1).integrator(PredictorCorrector::new());
    // Points all along the strip: some next to the cuts between the slabs.
    let points: Vec<[f64; 2]> = (0..40).map(|k| [0.05 + 0.0101 * k as f64, 0.1]).collect();
    let serial = record(&mut scene().build().unwrap(), &points);
    assert!(serial.series(5).any(|p| p.abs() > 0.1));
    let gathered = ThreadRanks::run(3, |comm| {
        let mut sim = scene().distributed(comm).build().unwrap();
        let probes = record(&mut sim, &points);
        probes.gathered(&sim)
    })
    .unwrap();
    assert_eq!(gathered[0].as_ref(), Some(&serial));
    assert!(gathered[1].is_none() && gathered[2].is_none());
}

/// Records `points` after every step of a run to 0.3 ms.
fn record<K, N, E, I, S, B>(
    sim: &mut Simulation<f64, 2, K, N, E, I, S, B>,
    points: &[[f64; 2]],
) -> Probes<f64, 2>
where
    K: Kernel<f64, 2>,
    N: NeighborSearch<f64, 2>,
    E: AcousticEquations<f64, 2>,
    I: Integrator<f64, 2>,
    S: Source<f64, 2>,
    B: Domain<f64, 2>,
{
    let mut probes = Probes::new(points.to_vec()).unwrap();
    sim.run_with(3e-4, |view| {
        probes.record_view(view);
        core::ops::ControlFlow::Continue(())
    })
    .unwrap();
    probes
}

#[test]
fn moving_particles_migrate_between_ranks_and_keep_the_serial_fields() {
    let scene = common::moving_line_1d;
    let mut serial = scene().build().unwrap();
    serial.run(2e-3).unwrap();
    let expected = owned_fields(&serial);
    // The predictor-corrector carries two rates a particle across the hand-over.
    let pc = || scene().integrator(PredictorCorrector::new());
    let mut serial_pc = pc().build().unwrap();
    serial_pc.run(1e-3).unwrap();
    let expected_pc = owned_fields(&serial_pc);
    let parts = ThreadRanks::run(2, |comm| {
        let mut sim = pc()
            .domain(Distributed::new(comm).margin(1e-9))
            .build()
            .unwrap();
        sim.run(1e-3).unwrap();
        assert!(sim.migrations() > 10);
        owned_fields(&sim)
    })
    .unwrap();
    let mut joined: Fields<1> = parts.concat();
    joined.sort_by_key(|f| f.0);
    assert_eq!(joined, expected_pc);
    for ranks in [2, 4] {
        let parts = ThreadRanks::run(ranks, |comm| {
            // A tiny margin: the particles migrate at every step that moves one.
            let mut sim = scene()
                .domain(Distributed::new(comm).margin(1e-9))
                .build()
                .unwrap();
            sim.run(2e-3).unwrap();
            (owned_fields(&sim), sim.migrations())
        })
        .unwrap();
        assert!(
            parts.iter().all(|p| p.1 > 10),
            "{:?}",
            parts.iter().map(|p| p.1).collect::<Vec<_>>()
        );
        let mut joined: Fields<1> = parts.iter().flat_map(|p| p.0.clone()).collect();
        joined.sort_by_key(|f| f.0);
        assert_eq!(joined.len(), expected.len());
        for (a, b) in joined.iter().zip(&expected) {
            assert_eq!(a, b, "{ranks} ranks: particle {} differs", a.0);
        }
    }
    // The same migrations with the interior summed while the halo travels.
    let parts = ThreadRanks::run(4, |comm| {
        let mut sim = scene()
            .domain(Distributed::new(comm).margin(1e-9).overlap(true))
            .build()
            .unwrap();
        sim.run(2e-3).unwrap();
        assert!(sim.migrations() > 10 && sim.halo_pairs().is_some());
        owned_fields(&sim)
    })
    .unwrap();
    let mut joined: Fields<1> = parts.concat();
    joined.sort_by_key(|f| f.0);
    assert!(within(&joined, &expected, 1e-12));
}

#[test]
fn a_moving_source_runs_on_the_ranks_it_crosses_with_the_serial_fields() {
    // A monopole moving at Mach 0.3 through a 2D box, across the cuts between slabs;
    // the scene's checks (the path lies in the fluid) see the whole scene on every rank.
    let dx = 0.01;
    let h = 1.3 * dx;
    let scene = || {
        let parts = LatticeScene::new(Region::cuboid([0.0, 0.0], [0.6, 0.2]).unwrap(), dx, 1.2)
            .unwrap()
            .parts(common::strict())
            .unwrap();
        let tone = RampedTone::new(1e-3, 2.0 * std::f64::consts::PI * 2000.0, 2e-4).unwrap();
        let path = SourcePath::new([0.15, 0.1], [0.3 * 340.0, 0.0], 1e-3).unwrap();
        let source = MovingMonopole::new(parts.equations, tone, path, 0.05, 340.0).unwrap();
        SimulationBuilder::new(parts.particles, source, NoSource, h, 0.3 * h / 340.0)
            .search(CellList::new())
    };
    check_ranks!(2, scene, 1e-3);
}

#[test]
fn two_media_match_the_serial_run_bitwise() {
    // A pulse in air meeting a denser, faster fluid across an interface at x = 0.3 m.
    let dx = 0.01;
    let h = 1.3 * dx;
    let scene = || {
        let media = MediaAcoustics::new(Medium::new(1.2, 340.0).unwrap())
            .with_region(
                Region::half_space([0.3, 0.0], [1.0, 0.0]).unwrap(),
                Medium::new(3.0, 500.0).unwrap(),
            )
            .unwrap();
        let mut parts = LatticeScene::new(Region::cuboid([0.0, 0.0], [0.6, 0.2]).unwrap(), dx, 1.2)
            .unwrap()
            .parts(media)
            .unwrap();
        parts.set_fields(|x| (pulse(x, [0.2, 0.1], 0.03), [0.0; 2]));
        parts
            .into_builder(NoSource, h, 0.2 * h / 500.0)
            .unwrap()
            .search(CellList::new())
    };
    check_ranks!(2, scene, 4e-4);
}

/// Runs a scene generated per rank (`LatticeScene::parts_on_rank`) on 1, 2 and 4 thread
/// ranks and checks that the owned fields are bitwise those of the one-process run of
/// the whole scene, and that no rank holds the whole scene.
macro_rules! check_shares {
    ($dim:literal, $serial:expr, $share:expr, $t_end:expr) => {{
        let mut serial = $serial.build().unwrap();
        serial.run($t_end).unwrap();
        let expected: Fields<$dim> = owned_fields(&serial);
        let whole = serial.particles().len();
        for ranks in [1, 2, 4] {
            let parts = ThreadRanks::run(ranks, |comm| {
                let builder = $share(comm);
                let held = builder.particles().len();
                let mut sim = builder.build().unwrap();
                sim.run($t_end).unwrap();
                (owned_fields(&sim), held)
            })
            .unwrap();
            if ranks > 1 {
                assert!(parts.iter().all(|p| p.1 < whole), "{ranks} ranks hold less");
            }
            let mut joined: Fields<$dim> = parts.iter().flat_map(|p| p.0.clone()).collect();
            joined.sort_by_key(|f| f.0);
            assert_eq!(
                joined.len(),
                expected.len(),
                "{ranks} ranks: every particle once"
            );
            for (a, b) in joined.iter().zip(&expected) {
                assert_eq!(a, b, "{ranks} ranks: particle {} differs", a.0);
            }
        }
    }};
}

/// `parts` with the initial fields `fields`, unforced, at `c0 dt / h = 0.3`, searched
/// with a cell list.
fn pulsed<const D: usize, E, B>(
    mut parts: SceneParts<f64, D, E, B>,
    fields: impl FnMut(&[f64; D]) -> (f64, [f64; D]),
    h: f64,
) -> SimulationBuilder<f64, D, CubicSpline, CellList, E, LeapFrog<f64, D>, NoSource, B>
where
    B: Domain<f64, D>,
{
    parts.set_fields(fields);
    parts
        .into_builder(NoSource, h, 0.3 * h / 340.0)
        .unwrap()
        .search(CellList::new())
}

#[test]
fn scenes_generated_per_rank_match_the_serial_run_bitwise() {
    // A driven 2D strip, standard SPH.
    let dx = 0.01;
    let h = 1.3 * dx;
    let wave = || {
        PlaneWave::new(
            1.0,
            2.0 * std::f64::consts::PI * 2000.0,
            340.0,
            1.2,
            [1.0, 0.0],
        )
        .unwrap()
    };
    let strip = || {
        LatticeScene::new(Region::cuboid([0.0, 0.0], [0.5, 0.2]).unwrap(), dx, 1.2)
            .unwrap()
            .driven(Region::cuboid([0.0, 0.0], [0.04, 0.2]).unwrap())
    };
    let dt = 0.3 * h / 340.0;
    check_shares!(
        2,
        strip()
            .builder(common::strict(), wave(), h, dt)
            .unwrap()
            .search(CellList::new()),
        |comm| strip()
            .parts_on_rank(common::strict(), comm, 3.0 * h)
            .unwrap()
            .into_builder(wave(), h, dt)
            .unwrap()
            .search(CellList::new()),
        4e-4
    );
    // A 3D box, the adjoint-corrected operators (a halo two supports deep), a pulse.
    let cube = || {
        LatticeScene::new(
            Region::cuboid([0.0, 0.0, 0.0], [0.32, 0.06, 0.06]).unwrap(),
            dx,
            1.2,
        )
        .unwrap()
    };
    let pulse3 = |x: &[f64; 3]| (pulse(x, [0.06, 0.03, 0.03], 0.02), [0.0; 3]);
    let corrected = || AdjointCorrectedAcoustics::new(1.2, 340.0).unwrap();
    check_shares!(
        3,
        pulsed(cube().parts(corrected()).unwrap(), pulse3, h),
        |comm| pulsed(
            cube().parts_on_rank(corrected(), comm, 5.0 * h).unwrap(),
            pulse3,
            h
        ),
        1e-4
    );
    // A 2D box periodic along the slab axis, a pulse across the seam.
    let h = 1.5 * dx;
    let ring = || {
        LatticeScene::new(Region::cuboid([0.0, 0.0], [0.5, 0.12]).unwrap(), dx, 1.2)
            .unwrap()
            .periodic([true, true])
    };
    let seam = |x: &[f64; 2]| (pulse(x, [0.02, 0.06], 0.03), [0.0; 2]);
    check_shares!(
        2,
        pulsed(ring().parts(common::strict()).unwrap(), seam, h),
        |comm| pulsed(
            ring()
                .parts_on_rank(common::strict(), comm, 3.0 * h)
                .unwrap(),
            seam,
            h
        ),
        3e-4
    );
}

#[test]
fn a_share_too_narrow_for_the_halo_fails_on_every_rank() {
    let dx = 0.01;
    let h = 2.0 * dx;
    let results = ThreadRanks::run(2, |comm| {
        LatticeScene::new(Region::cuboid([0.0, 0.0], [0.6, 0.2]).unwrap(), dx, 1.2)
            .unwrap()
            // The corrected operators need twice the support; this covers one.
            .parts_on_rank(
                AdjointCorrectedAcoustics::new(1.2, 340.0).unwrap(),
                comm,
                2.2 * h,
            )
            .unwrap()
            .into_builder(NoSource, h, 0.2 * h / 340.0)
            .unwrap()
            .search(CellList::new())
            .build()
            .err()
    })
    .unwrap();
    for error in results {
        assert!(
            matches!(
                error,
                Some(Error::Decomposition { .. }) | Some(Error::RankFailed { .. })
            ),
            "{error:?}"
        );
    }
}

#[test]
fn shares_of_different_lattices_fail_on_every_rank() {
    let results = ThreadRanks::run(2, |comm| {
        use sph_acoustics::distributed::Communicator;
        let dx = if comm.rank() == 0 { 0.01 } else { 0.02 };
        LatticeScene::new(Region::cuboid([0.0, 0.0], [0.6, 0.2]).unwrap(), dx, 1.2)
            .unwrap()
            .parts_on_rank(common::strict(), comm, 0.05)
            .err()
    })
    .unwrap();
    for error in results {
        assert!(
            matches!(error, Some(Error::MismatchedRanks { what: "lattice" })),
            "{error:?}"
        );
    }
}
