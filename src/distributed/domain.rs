//! The distributed domain: the scene's own domain, cut into one slab a rank, with the
//! halo exchange and the reductions the simulation asks of it.

use core::ops::Range;

use super::slabs::{RankPlan, SlabCuts};
use super::{Communicator, Distribution, Reduce, Traffic, RANK_MESSAGE_BYTES};
use crate::error::{Error, Result};
use crate::neighbor::{Domain, Open, PeriodicBox};
use crate::particles::{Particles, Role};
use crate::scalar::Real;

/// What a scene generator that makes only this rank's part
/// ([`LatticeScene::parts_on_rank`](crate::LatticeScene::parts_on_rank)) tells the
/// build: the cuts it used, how far beyond the rank's slab it generated the particles,
/// their scene indices, and the whole scene's fingerprint.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct RankShare {
    pub(crate) cuts: SlabCuts,
    /// The particles within this distance (m) of the slab are in the share.
    pub(crate) cover: f64,
    /// The scene index of each particle of the share.
    pub(crate) original: Vec<usize>,
    /// The whole scene's particle count and a checksum of its description, the same on
    /// every rank.
    pub(crate) fingerprint: [f64; 2],
}

/// The default [`Distributed::memory_per_rank`]: 16 GiB.
pub const DEFAULT_MEMORY_PER_RANK: f64 = 16.0 * (1u64 << 30) as f64;

/// A domain (`B`: [`Open`] space or a [`PeriodicBox`]) split over the ranks of a
/// [`Communicator`] `C`: give it to
/// [`SimulationBuilder::domain`](crate::SimulationBuilder::domain) on every rank, with
/// the same scene, and each rank builds and runs its part.
///
/// **Decomposition.** Slabs along one axis (the scene's longest unless
/// [`axis`](Self::axis) says), balanced by particle count. Each rank owns the
/// particles of its slab and holds as [`Role::Halo`] every fluid particle of the
/// adjacent slabs within the halo width of its own: the kernel support plus the skin,
/// times the equations' [`halo_depth`](crate::AcousticEquations::halo_depth) (2 for
/// the corrected operators, whose rows read their neighbours' correction matrices),
/// plus the [`margin`](Self::margin) for moving particles. Driven particles in reach
/// are driven on every rank that holds them.
///
/// **Exchange.** Before every rate evaluation each rank sends its peers, as `f64`, the
/// fields of the particles they hold as halo that this rate reads
/// ([`density_rate_reads`](crate::AcousticEquations::density_rate_reads),
/// [`velocity_rate_reads`](crate::AcousticEquations::velocity_rate_reads)), and the
/// positions after the particles moved. Moving particles migrate to the rank whose
/// slab holds them once one has moved half the [`margin`](Self::margin).
///
/// **Results.** The local particles keep the scene's order, so that every owned row
/// sums its pairs in the same order as the one-process run: the fields are bitwise
/// those of the serial run (tested with 1, 2 and 4 ranks), except with the `parallel`
/// feature, whose blocks of rows depend on the local numbering, and with
/// [`overlap`](Self::overlap), where rows beside a cut add their halo pairs last
/// (within round-off then).
/// The stability estimate runs on each rank's part and takes the fastest mode over the
/// ranks: the limit it reports can differ from the serial one in the last digits, and
/// a time step from [`dt_fraction`](crate::SimulationBuilder::dt_fraction) with it.
///
/// ```
/// use sph_acoustics::distributed::ThreadRanks;
/// use sph_acoustics::*;
///
/// // A 1D line of 200 fluid particles, driven at its left end.
/// let scene = || {
///     let dx = 0.01_f64;
///     let x: Vec<[f64; 1]> = (-8..200).map(|i| [i as f64 * dx]).collect();
///     let role = x.iter().map(|x| if x[0] < 0.0 { Role::Driven } else { Role::Fluid }).collect();
///     SimulationBuilder::new(
///         Particles::at_rest(x, 1.2 * dx, role).unwrap(),
///         LinearAcoustics::new(1.2, 340.0).unwrap(),
///         PlaneWave::new(400.0, 1.0, 340.0, 1.2, [1.0]).unwrap(),
///         1.3 * dx,
///         0.2 * 1.3 * dx / 340.0,
///     )
///     .search(CellList::new())
/// };
/// let mut serial = scene().build().unwrap();
/// serial.run(1e-3).unwrap();
/// // The same scene on two ranks: each returns (scene index, drho) of its own particles.
/// let parts = ThreadRanks::run(2, |comm| {
///     let mut sim = scene().distributed(comm).build().unwrap();
///     sim.run(1e-3).unwrap();
///     (0..sim.particles().len())
///         .filter(|&i| sim.owns(i))
///         .map(|i| (sim.original_indices()[i], sim.particles().drho()[i]))
///         .collect::<Vec<_>>()
/// })
/// .unwrap();
/// assert!(parts.iter().all(|part| !part.is_empty()));
/// for (index, drho) in parts.concat() {
///     let i = serial.original_indices().iter().position(|&o| o == index).unwrap();
///     assert_eq!(drho, serial.particles().drho()[i]); // bitwise
/// }
/// ```
#[derive(Debug)]
pub struct Distributed<C, B = Open> {
    inner: B,
    comm: C,
    axis: Option<usize>,
    margin: Option<f64>,
    memory_per_rank: f64,
    overlap: bool,
    /// A share of the scene generated for this rank alone ([`RankShare`]).
    share: Option<RankShare>,
    plan: RankPlan,
    cuts: Option<SlabCuts>,
    /// Positions of the owned particles when the ranks were cut (moving particles only).
    x_at_cut: Vec<f64>,
    margin_in_force: f64,
    /// The halo width in force (m).
    width: f64,
    /// Whether the particles move (the displacement is checked, and they migrate).
    moving: bool,
    send: Vec<f64>,
    receive: Vec<f64>,
    send_ranges: Vec<(usize, Range<usize>)>,
    receive_ranges: Vec<(usize, Range<usize>)>,
    traffic: Traffic,
}

impl<C: Communicator> Distributed<C, Open> {
    /// Open space over the ranks of `comm`.
    pub fn new(comm: C) -> Self {
        Self::over(Open, comm)
    }
}

impl<C: Communicator, B> Distributed<C, B> {
    /// `inner` (a [`PeriodicBox`], say) over the ranks of `comm`.
    pub fn over(inner: B, comm: C) -> Self {
        Self {
            inner,
            comm,
            axis: None,
            margin: None,
            memory_per_rank: DEFAULT_MEMORY_PER_RANK,
            overlap: false,
            share: None,
            plan: RankPlan::default(),
            cuts: None,
            x_at_cut: Vec::new(),
            margin_in_force: 0.0,
            width: 0.0,
            moving: false,
            send: Vec::new(),
            receive: Vec::new(),
            send_ranges: Vec::new(),
            receive_ranges: Vec::new(),
            traffic: Traffic::default(),
        }
    }

    /// Cuts the slabs across `axis` (`0..D`) instead of the scene's longest one.
    pub fn axis(mut self, axis: usize) -> Self {
        self.axis = Some(axis);
        self
    }

    /// The extra halo width (m) for moving particles: once a particle has moved half of
    /// it since the ranks were last cut, the particles migrate to the ranks whose slabs
    /// hold them now and the halo is rebuilt ([`Simulation::migrations`](crate::Simulation::migrations)
    /// counts it). Default: 0 for fixed particles, `h / 2` for moving ones (a wider
    /// margin migrates less often and exchanges more).
    pub fn margin(mut self, margin: f64) -> Self {
        self.margin = Some(margin);
        self
    }

    /// The memory a rank may use for its part (bytes, estimated from its particles and
    /// their neighbours before anything is allocated; default
    /// [`DEFAULT_MEMORY_PER_RANK`]); a larger part fails with [`Error::RankMemory`].
    pub fn memory_per_rank(mut self, bytes: f64) -> Self {
        self.memory_per_rank = bytes;
        self
    }

    /// Whether the pairs that need no halo particle are evaluated while the halo
    /// travels (default `false`).
    ///
    /// With `true`, each rate sums the pairs among local particles first, during the
    /// exchange, and the pairs with a halo particle once it has arrived. That hides the
    /// messages behind the interior's work, but changes the order in which a row near a
    /// cut adds its terms: the fields then agree with the one-process run within
    /// round-off (tested within 1e-12 relative), not bit for bit. Exchanges that carry
    /// positions (the first after moving particles moved) wait for the halo first.
    pub fn overlap(mut self, overlap: bool) -> Self {
        self.overlap = overlap;
        self
    }

    /// The same domain for a share of the scene made for this rank alone.
    pub(crate) fn with_share(mut self, share: RankShare) -> Self {
        self.share = Some(share);
        self
    }

    /// The communicator.
    pub fn communicator(&self) -> &C {
        &self.comm
    }

    /// The domain inside.
    pub fn inner(&self) -> &B {
        &self.inner
    }

    fn fail(&self, reason: &'static str, value: f64) -> Error {
        Error::InvalidParameter {
            name: "Distributed",
            value,
            reason,
        }
    }
}

impl<T: Real, const D: usize, C: Communicator, B: Domain<T, D>> Domain<T, D> for Distributed<C, B> {
    #[inline(always)]
    fn xij(&self, xi: &[T; D], xj: &[T; D]) -> [T; D] {
        self.inner.xij(xi, xj)
    }

    fn periodic_box(&self) -> Option<&PeriodicBox<T, D>> {
        self.inner.periodic_box()
    }

    fn distribution(&mut self) -> Option<&mut dyn Distribution<T, D>> {
        Some(self)
    }

    fn distribution_ref(&self) -> Option<&dyn Distribution<T, D>> {
        Some(self)
    }
}

impl<T: Real, const D: usize, C: Communicator, B: Domain<T, D>> Distribution<T, D>
    for Distributed<C, B>
{
    fn rank(&self) -> usize {
        self.comm.rank()
    }

    fn ranks(&self) -> usize {
        self.comm.size()
    }

    fn decompose(
        &mut self,
        particles: &Particles<T, D>,
        original: &[usize],
        reach: T,
        depth: usize,
        moving: Option<T>,
        bytes_per_particle: f64,
    ) -> Result<(Particles<T, D>, Vec<usize>)> {
        let (rank, ranks) = (self.comm.rank(), self.comm.size());
        if let Some(axis) = self.axis {
            if axis >= D {
                return Err(self.fail("the slab axis must be below the dimension", axis as f64));
            }
        }
        if self.memory_per_rank.is_nan() || self.memory_per_rank <= 0.0 {
            return Err(self.fail("memory_per_rank must be > 0 bytes", self.memory_per_rank));
        }
        let margin = match (self.margin, moving) {
            (Some(m), _) if !(m.is_finite() && m >= 0.0) => {
                return Err(self.fail("the margin must be finite and >= 0 m", m))
            }
            (Some(m), _) => m,
            (None, Some(h)) => 0.5 * h.as_f64(),
            (None, None) => 0.0,
        };
        let x = particles.x();
        if let Some(share) = &self.share {
            if self.axis.is_some_and(|a| a != share.cuts.axis) {
                return Err(self.fail(
                    "a scene generated per rank is cut across its own axis (0)",
                    share.cuts.axis as f64,
                ));
            }
        }
        let axis = self.share.as_ref().map(|share| share.cuts.axis);
        let axis = axis.or(self.axis).unwrap_or_else(|| {
            let extent: Vec<f64> = (0..D)
                .map(|k| {
                    let (lo, hi) = x.iter().fold((f64::MAX, f64::MIN), |(lo, hi), p| {
                        (lo.min(p[k].as_f64()), hi.max(p[k].as_f64()))
                    });
                    hi - lo
                })
                .collect();
            (0..D)
                .max_by(|&a, &b| extent[a].total_cmp(&extent[b]))
                .unwrap_or(0)
        });
        let periodic = self.inner.periodic_box().and_then(|b| {
            b.periodic()[axis].then(|| (b.lo()[axis].as_f64(), b.length()[axis].as_f64()))
        });
        let width = reach.as_f64() * depth.max(1) as f64 + margin;
        let s: Vec<f64> = x.iter().map(|p| p[axis].as_f64()).collect();
        let cuts = match &self.share {
            // Made for this rank: the cuts are the generator's, and its particles must
            // reach as far as this run's halo.
            Some(share) if share.cover < width => {
                return Err(Error::Decomposition {
                    ranks,
                    reason: "the rank's share of the scene was generated for a narrower halo \
                             than this run needs (a wider halo_width, in m)",
                    extent: share.cover,
                    width,
                })
            }
            Some(share) => share.cuts.clone(),
            None => SlabCuts::balanced(&s, axis, ranks, width, periodic)?,
        };
        let fluid: Vec<bool> = particles.role().iter().map(|r| *r == Role::Fluid).collect();
        let plan = cuts.plan(&s, &fluid, width, rank);
        let bytes = plan.local.len() as f64 * bytes_per_particle;
        if bytes > self.memory_per_rank {
            return Err(Error::RankMemory {
                rank,
                bytes,
                limit: self.memory_per_rank,
            });
        }
        let mut local = particles.select(&plan.local)?;
        local.retag(|i, role| {
            if plan.owned[i] || role != Role::Fluid {
                role
            } else {
                Role::Halo
            }
        });
        let original = plan.local.iter().map(|&i| original[i]).collect();
        self.margin_in_force = margin;
        self.width = width;
        self.moving = moving.is_some();
        self.plan = plan;
        self.cuts = Some(cuts);
        self.mark_cut(&local);
        Ok((local, original))
    }

    fn owned(&self) -> &[bool] {
        &self.plan.owned
    }

    fn owner_of(&self, x: &[T; D]) -> usize {
        self.cuts
            .as_ref()
            .map_or(0, |cuts| cuts.owner(x[cuts.axis].as_f64()))
    }

    fn refresh(
        &mut self,
        particles: &mut Particles<T, D>,
        which: crate::equations::HaloFields,
        positions: bool,
    ) {
        self.refresh_while(particles, which, positions, &mut |_| {});
    }

    fn overlaps(&self) -> bool {
        self.overlap
    }

    fn share(&self) -> Option<(&[usize], [f64; 2])> {
        self.share
            .as_ref()
            .map(|share| (&share.original[..], share.fingerprint))
    }

    fn refresh_while(
        &mut self,
        particles: &mut Particles<T, D>,
        which: crate::equations::HaloFields,
        positions: bool,
        work: &mut dyn FnMut(&Particles<T, D>),
    ) {
        let start = std::time::Instant::now();
        let per =
            usize::from(which.drho) + if which.u { D } else { 0 } + if positions { D } else { 0 };
        {
            let (drho, u, x) = (particles.drho(), particles.u(), particles.x());
            self.send.clear();
            self.send_ranges.clear();
            for (q, list) in &self.plan.sends {
                let start = self.send.len();
                for &i in list {
                    let i = i as usize;
                    if which.drho {
                        self.send.push(drho[i].as_f64());
                    }
                    if which.u {
                        self.send.extend(u[i].iter().map(|v| v.as_f64()));
                    }
                    if positions {
                        self.send.extend(x[i].iter().map(|v| v.as_f64()));
                    }
                }
                self.send_ranges.push((*q, start..self.send.len()));
            }
        }
        self.receive_ranges.clear();
        let mut end = 0;
        for (q, list) in &self.plan.receives {
            self.receive_ranges.push((*q, end..end + per * list.len()));
            end += per * list.len();
        }
        self.receive.resize(end, 0.0);
        // The work's time is not the exchange's.
        let mut working = 0.0;
        {
            let local: &Particles<T, D> = particles;
            self.comm.exchange_while(
                &self.send,
                &self.send_ranges,
                &mut self.receive,
                &self.receive_ranges,
                &mut || {
                    let begun = std::time::Instant::now();
                    work(local);
                    working += begun.elapsed().as_secs_f64();
                },
            );
        }
        let fields = particles.fields_mut();
        let mut k = 0;
        for (_, list) in &self.plan.receives {
            for &i in list {
                let i = i as usize;
                let values = &self.receive[k..k + per];
                let mut at = 0;
                if which.drho {
                    fields.drho[i] = T::of(values[0]);
                    at = 1;
                }
                if which.u {
                    for a in 0..D {
                        fields.u[i][a] = T::of(values[at + a]);
                    }
                    at += D;
                }
                if positions {
                    for a in 0..D {
                        fields.x[i][a] = T::of(values[at + a]);
                    }
                }
                k += per;
            }
        }
        self.traffic.exchanges += 1;
        self.traffic.values_sent += self.send.len() as u64;
        self.traffic.messages_sent += self.send_ranges.len() as u64;
        self.traffic.seconds += start.elapsed().as_secs_f64() - working;
    }

    fn reduce(&self, values: &mut [f64], op: Reduce) {
        self.comm.all_reduce(values, op);
    }

    fn gather(&self, values: &[f64]) -> Option<Vec<Vec<f64>>> {
        self.comm.gather(values)
    }

    fn agree(&self, local: Result<()>) -> Result<()> {
        let failed = local.is_err();
        let mut any = [if failed { 1.0 } else { 0.0 }];
        self.comm.all_reduce(&mut any, Reduce::Max);
        if any[0] == 0.0 {
            return local;
        }
        // The lowest failing rank.
        let mut first = [if failed {
            self.comm.rank() as f64
        } else {
            f64::INFINITY
        }];
        self.comm.all_reduce(&mut first, Reduce::Min);
        let first = first[0] as usize;
        // Its message, as bytes summed with zeros from every other rank.
        let mut message = [0.0; RANK_MESSAGE_BYTES];
        if self.comm.rank() == first {
            if let Err(error) = &local {
                for (slot, byte) in message.iter_mut().zip(error.to_string().bytes()) {
                    *slot = byte as f64;
                }
            }
        }
        self.comm.all_reduce(&mut message, Reduce::Sum);
        match local {
            Err(error) => Err(error),
            Ok(()) => {
                let bytes: Vec<u8> = message
                    .iter()
                    .take_while(|&&b| b != 0.0)
                    .map(|&b| b as u8)
                    .collect();
                Err(Error::RankFailed {
                    rank: first,
                    message: String::from_utf8_lossy(&bytes).into_owned(),
                })
            }
        }
    }

    fn displacement(&self, particles: &Particles<T, D>) -> Option<(f64, f64)> {
        if !self.moving {
            return None;
        }
        let mut worst = 0.0f64;
        let owned = particles
            .x()
            .iter()
            .zip(&self.plan.owned)
            .filter(|(_, &o)| o);
        for ((p, _), p0) in owned.zip(self.x_at_cut.chunks(D)) {
            let d2: f64 = (0..D).map(|a| (p[a].as_f64() - p0[a]).powi(2)).sum();
            worst = worst.max(d2);
        }
        Some((worst.sqrt(), self.margin_in_force))
    }

    fn traffic(&self) -> Traffic {
        self.traffic
    }

    fn migrate(
        &mut self,
        particles: &Particles<T, D>,
        original: &[usize],
        carried: &[f64],
        per: usize,
    ) -> Result<(Particles<T, D>, Vec<usize>, Vec<f64>)> {
        let rank = self.comm.rank();
        let Some(cuts) = self.cuts.clone() else {
            return Ok((particles.clone(), original.to_vec(), carried.to_vec()));
        };
        let peers = cuts.adjacent(rank);
        let x = particles.x();
        let record = |i: usize, out: &mut Vec<f64>| {
            out.push(self.plan.local[i] as f64);
            out.push(original[i] as f64);
            out.push(match particles.role()[i] {
                Role::Driven => 1.0,
                _ => 0.0,
            });
            out.push(particles.mass()[i].as_f64());
            out.push(particles.drho()[i].as_f64());
            out.extend(particles.u()[i].iter().map(|v| v.as_f64()));
            out.extend(x[i].iter().map(|v| v.as_f64()));
            match carried.get(i * per..(i + 1) * per) {
                Some(values) => out.extend_from_slice(values),
                None => out.extend(core::iter::repeat(f64::NAN).take(per)),
            }
        };
        let len = 5 + 2 * D + per;
        // Round 1: owned particles whose slab changed go to its rank (an adjacent one).
        let mut kept = Vec::new();
        let mut outgoing: Vec<Vec<f64>> = vec![Vec::new(); peers.len()];
        let mut lost = None;
        for i in (0..particles.len()).filter(|&i| self.plan.owned[i]) {
            let owner = cuts.owner(x[i][cuts.axis].as_f64());
            if owner == rank {
                record(i, &mut kept);
            } else if let Some(k) = peers.iter().position(|&q| q == owner) {
                record(i, &mut outgoing[k]);
            } else {
                lost = Some(cuts.distance(x[i][cuts.axis].as_f64(), rank));
            }
        }
        self.agree(match lost {
            Some(distance) => Err(Error::LeftHalo {
                distance,
                margin: self.margin_in_force,
            }),
            None => Ok(()),
        })?;
        let arrived = self.trade(&peers, &outgoing);
        let mut owned: Vec<f64> = kept;
        for part in &arrived {
            owned.extend_from_slice(part);
        }
        // Round 2: every owned particle within the halo width of a peer's slab, to it.
        let mut halo_out: Vec<Vec<f64>> = vec![Vec::new(); peers.len()];
        for r in owned.chunks(len) {
            let s = r[5 + D + cuts.axis];
            for (k, &q) in peers.iter().enumerate() {
                if cuts.distance(s, q) < self.width {
                    halo_out[k].extend_from_slice(r);
                }
            }
        }
        let halo_in = self.trade(&peers, &halo_out);
        // The new part, in the scene's order: (record, owner).
        let mut rows: Vec<(&[f64], Option<usize>)> = owned.chunks(len).map(|r| (r, None)).collect();
        for (k, part) in halo_in.iter().enumerate() {
            rows.extend(part.chunks(len).map(|r| (r, Some(peers[k]))));
        }
        rows.sort_by(|a, b| a.0[0].total_cmp(&b.0[0]));
        let n = rows.len();
        let mut plan = RankPlan::new(&cuts, rank);
        let (mut xs, mut us, mut drho, mut mass, mut role) = (
            Vec::with_capacity(n),
            Vec::with_capacity(n),
            Vec::with_capacity(n),
            Vec::with_capacity(n),
            Vec::with_capacity(n),
        );
        let mut originals = Vec::with_capacity(n);
        let mut carried_out = Vec::with_capacity(n);
        for (r, from) in &rows {
            let driven = r[2] == 1.0;
            let s = r[5 + D + cuts.axis];
            let owner = from.unwrap_or(rank);
            plan.push(&cuts, self.width, (r[0] as usize, s, !driven), owner, rank);
            originals.push(r[1] as usize);
            mass.push(T::of(r[3]));
            drho.push(T::of(r[4]));
            us.push(core::array::from_fn(|a| T::of(r[5 + a])));
            xs.push(core::array::from_fn(|a| T::of(r[5 + D + a])));
            carried_out.extend_from_slice(&r[5 + 2 * D..]);
            role.push(match (driven, from) {
                (true, _) => Role::Driven,
                (false, None) => Role::Fluid,
                (false, Some(_)) => Role::Halo,
            });
        }
        let part = Particles::new(xs, us, drho, mass, role)?;
        self.plan = plan.finish();
        self.mark_cut(&part);
        Ok((part, originals, carried_out))
    }
}

impl<C: Communicator, B> Distributed<C, B> {
    /// Remembers where the owned particles of `part` (the part of the current plan)
    /// are, for the displacement of moving particles; nothing for fixed ones.
    fn mark_cut<T: Real, const D: usize>(&mut self, part: &Particles<T, D>) {
        self.x_at_cut.clear();
        if self.moving {
            for (p, _) in part.x().iter().zip(&self.plan.owned).filter(|(_, &o)| o) {
                self.x_at_cut.extend(p.iter().map(|v| v.as_f64()));
            }
        }
    }

    /// Sends `outgoing[k]` to `peers[k]` and returns what each peer sent: the lengths
    /// first, then the values.
    fn trade(&self, peers: &[usize], outgoing: &[Vec<f64>]) -> Vec<Vec<f64>> {
        let counts: Vec<f64> = outgoing.iter().map(|o| o.len() as f64).collect();
        let ranges: Vec<(usize, Range<usize>)> = peers
            .iter()
            .enumerate()
            .map(|(k, &q)| (q, k..k + 1))
            .collect();
        let mut incoming_counts = vec![0.0; peers.len()];
        self.comm
            .exchange(&counts, &ranges, &mut incoming_counts, &ranges);
        let send: Vec<f64> = outgoing.concat();
        let mut at = 0;
        let sends: Vec<(usize, Range<usize>)> = peers
            .iter()
            .zip(outgoing)
            .map(|(&q, o)| {
                let range = at..at + o.len();
                at += o.len();
                (q, range)
            })
            .collect();
        let mut at = 0;
        let receives: Vec<(usize, Range<usize>)> = peers
            .iter()
            .zip(&incoming_counts)
            .map(|(&q, &c)| {
                let range = at..at + c as usize;
                at += c as usize;
                (q, range)
            })
            .collect();
        let mut receive = vec![0.0; at];
        self.comm.exchange(&send, &sends, &mut receive, &receives);
        receives
            .iter()
            .map(|(_, range)| receive[range.clone()].to_vec())
            .collect()
    }
}
