//! The ranks an example runs on: MPI's processes when it is built with the `mpi`
//! feature and started by `mpirun` (or `srun`), one process otherwise.

/// The number of ranks a launcher started (`mpirun`, `srun`), `Some(0)` when one started
/// this process without saying how many, `None` when none did.
pub fn launcher_ranks() -> Option<usize> {
    let sizes = ["OMPI_COMM_WORLD_SIZE", "PMI_SIZE", "SLURM_STEP_NUM_TASKS"];
    if let Some(size) = sizes
        .iter()
        .find_map(|v| std::env::var(v).ok().and_then(|s| s.parse().ok()))
    {
        return Some(size);
    }
    std::env::var_os("PMIX_RANK").map(|_| 0)
}

/// Whether a launcher started this process.
pub fn under_launcher() -> bool {
    launcher_ranks().is_some()
}

/// MPI, started once for the example's life when it runs under a launcher.
pub struct Ranks {
    #[cfg(feature = "mpi")]
    universe: Option<mpi::environment::Universe>,
}

impl Ranks {
    /// Starts MPI under a launcher; `Err` when the example was started by one but built
    /// without the `mpi` feature (every process would run the whole scene alone).
    pub fn start() -> Result<Self, String> {
        #[cfg(feature = "mpi")]
        {
            let universe = if under_launcher() {
                Some(mpi::initialize().ok_or("MPI was initialised already")?)
            } else {
                None
            };
            Ok(Self { universe })
        }
        #[cfg(not(feature = "mpi"))]
        {
            if launcher_ranks().is_some_and(|ranks| ranks > 1) {
                return Err(
                    "started by an MPI launcher on several ranks but built without \
                            the `mpi` feature (every rank would run the whole scene): build \
                            with `--features mpi`"
                        .into(),
                );
            }
            Ok(Self {})
        }
    }

    /// The communicator, under a launcher.
    #[cfg(feature = "mpi")]
    pub fn comm(&self) -> Option<sph_acoustics::distributed::MpiComm> {
        self.universe
            .as_ref()
            .map(sph_acoustics::distributed::MpiComm::world)
    }

    /// This rank (0 for one process).
    pub fn rank(&self) -> usize {
        #[cfg(feature = "mpi")]
        {
            use sph_acoustics::distributed::Communicator;
            self.comm().map_or(0, |c| c.rank())
        }
        #[cfg(not(feature = "mpi"))]
        0
    }

    /// The number of ranks (1 for one process).
    pub fn size(&self) -> usize {
        #[cfg(feature = "mpi")]
        {
            use sph_acoustics::distributed::Communicator;
            self.comm().map_or(1, |c| c.size())
        }
        #[cfg(not(feature = "mpi"))]
        1
    }

    /// Whether this rank prints and writes files (rank 0).
    pub fn is_root(&self) -> bool {
        self.rank() == 0
    }

    /// The largest of every rank's `value` (the value itself for one process).
    pub fn max(&self, value: f64) -> f64 {
        self.reduce(value, sph_acoustics::distributed::Reduce::Max)
    }

    /// The sum of every rank's `value` (the value itself for one process).
    pub fn sum(&self, value: f64) -> f64 {
        self.reduce(value, sph_acoustics::distributed::Reduce::Sum)
    }

    fn reduce(&self, value: f64, op: sph_acoustics::distributed::Reduce) -> f64 {
        #[cfg(feature = "mpi")]
        if let Some(comm) = self.comm() {
            use sph_acoustics::distributed::Communicator;
            let mut v = [value];
            comm.all_reduce(&mut v, op);
            return v[0];
        }
        let _ = op;
        value
    }
}
