//! Slabs: the scene cut along one axis into one slab a rank, balanced by particle count,
//! and who needs which particle.

use crate::error::{Error, Result};

/// Bins per halo width when the cuts are placed: the balance is within `1/8` of a halo
/// width's particles.
const BINS_PER_WIDTH: f64 = 8.0;

/// The most bins the cut placement uses (bounds its memory for a wide scene).
const MAX_BINS: usize = 1 << 24;

/// The cut of a scene into slabs along `axis`: rank `r` owns the particles whose
/// coordinate (wrapped into the box along a periodic axis) lies in `[cuts[r],
/// cuts[r + 1])`, the first slab reaching down and the last up without end in open
/// space.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct SlabCuts {
    pub(crate) axis: usize,
    /// `ranks + 1` positions (m).
    pub(crate) cuts: Vec<f64>,
    /// `(lo, length)` of the box along `axis` when it is periodic there.
    pub(crate) periodic: Option<(f64, f64)>,
}

impl SlabCuts {
    /// Balanced cuts of coordinates `s` (m, along `axis`) into `ranks` slabs at least
    /// `width` thick (the halo: a particle then interacts with its own and the two
    /// adjacent slabs only).
    pub(crate) fn balanced(
        s: &[f64],
        axis: usize,
        ranks: usize,
        width: f64,
        periodic: Option<(f64, f64)>,
    ) -> Result<Self> {
        let wrapped: Vec<f64> = match periodic {
            Some((lo, length)) => s
                .iter()
                .map(|&v| lo + (v - lo).rem_euclid(length))
                .collect(),
            None => s.to_vec(),
        };
        let (min, max) = wrapped
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| {
                (a.min(v), b.max(v))
            });
        let (lo, hi) = match periodic {
            Some((lo, length)) => (lo, lo + length),
            None => (min, max),
        };
        let extent = hi - lo;
        let bin = width / BINS_PER_WIDTH;
        let bins = if bin > 0.0 {
            ((extent / bin).ceil() as usize).clamp(1, MAX_BINS)
        } else {
            1
        };
        let bin = extent / bins as f64;
        let mut counts = vec![0usize; bins];
        for &v in &wrapped {
            let k = if bin > 0.0 {
                (((v - lo) / bin) as usize).min(bins - 1)
            } else {
                0
            };
            counts[k] += 1;
        }
        let slabs = Self::from_histogram(axis, ranks, width, periodic, (lo, hi), &counts)?;
        // Every slab holds particles.
        let mut owned = vec![0usize; ranks];
        for &v in s {
            owned[slabs.owner(v)] += 1;
        }
        if owned.contains(&0) {
            return Err(Self::empty_or_thin(ranks, extent, width));
        }
        Ok(slabs)
    }

    /// Cuts balanced by a histogram: `counts[k]` particles in the `k`-th of equal bins
    /// between `lo` and `hi` (m, along `axis`), each cut at the bin edge nearest to its
    /// share. Checks that the inner slabs are at least `width` thick (and `hi - lo`
    /// holds a width a rank); the caller checks that every slab holds particles.
    pub(crate) fn from_histogram(
        axis: usize,
        ranks: usize,
        width: f64,
        periodic: Option<(f64, f64)>,
        (lo, hi): (f64, f64),
        counts: &[usize],
    ) -> Result<Self> {
        let extent = hi - lo;
        let room = if width > 0.0 {
            (extent / width).floor()
        } else {
            f64::INFINITY
        };
        if ranks > 1 && (room.is_nan() || room < ranks as f64) || counts.is_empty() {
            return Err(Error::Decomposition {
                ranks,
                reason: "the scene is thinner along the slab axis than one halo width a rank",
                extent,
                width,
            });
        }
        let bins = counts.len();
        let bin = extent / bins as f64;
        let total: usize = counts.iter().sum();
        let mut cuts = Vec::with_capacity(ranks + 1);
        cuts.push(if periodic.is_some() {
            lo
        } else {
            f64::NEG_INFINITY
        });
        let mut seen = 0usize;
        let mut k = 0usize;
        for r in 1..ranks {
            let target = (total as f64 * r as f64 / ranks as f64).round() as usize;
            while k < bins && seen + counts[k] <= target {
                seen += counts[k];
                k += 1;
            }
            // The nearer of the bin edges around the target.
            if k < bins && target - seen > seen + counts[k] - target {
                seen += counts[k];
                k += 1;
            }
            cuts.push(lo + k as f64 * bin);
        }
        cuts.push(if periodic.is_some() {
            hi
        } else {
            f64::INFINITY
        });
        for r in 0..ranks {
            let (a, b) = (cuts[r], cuts[r + 1]);
            let thickness = b.min(hi) - a.max(lo);
            let inner = r > 0 && r + 1 < ranks || periodic.is_some();
            if ranks > 1 && inner && thickness < width {
                return Err(Self::empty_or_thin(ranks, extent, width));
            }
        }
        Ok(Self {
            axis,
            cuts,
            periodic,
        })
    }

    /// The error of a slab that would be empty or thinner than the halo.
    pub(crate) fn empty_or_thin(ranks: usize, extent: f64, width: f64) -> Error {
        Error::Decomposition {
            ranks,
            reason: "a rank's slab would be empty or thinner than the halo: fewer ranks, \
                     or a finer spacing, fills every slab",
            extent,
            width,
        }
    }

    /// The coordinate wrapped into the periodic box (unchanged in open space).
    fn wrap(&self, v: f64) -> f64 {
        match self.periodic {
            Some((lo, length)) => lo + (v - lo).rem_euclid(length),
            None => v,
        }
    }

    /// The rank that owns coordinate `v`.
    pub(crate) fn owner(&self, v: f64) -> usize {
        let v = self.wrap(v);
        let ranks = self.cuts.len() - 1;
        // The last cut at or below v.
        let above = self.cuts[1..ranks].partition_point(|&c| c <= v);
        above.min(ranks - 1)
    }

    /// The distance (m) from coordinate `v` to slab `r` (0 inside it), through the
    /// periodic boundary where that is nearer.
    pub(crate) fn distance(&self, v: f64, r: usize) -> f64 {
        let (a, b) = (self.cuts[r], self.cuts[r + 1]);
        let gap = |v: f64| (a - v).max(v - b).max(0.0);
        match self.periodic {
            Some((_, length)) => {
                let v = self.wrap(v);
                gap(v).min(gap(v - length)).min(gap(v + length))
            }
            None => gap(v),
        }
    }

    /// The ranks whose slab touches rank `r`'s (at most two; one when they coincide).
    pub(crate) fn adjacent(&self, r: usize) -> Vec<usize> {
        let ranks = self.cuts.len() - 1;
        let mut list = Vec::new();
        let periodic = self.periodic.is_some();
        if r > 0 {
            list.push(r - 1);
        } else if periodic && ranks > 1 {
            list.push(ranks - 1);
        }
        if r + 1 < ranks {
            list.push(r + 1);
        } else if periodic && ranks > 1 {
            list.push(0);
        }
        list.sort_unstable();
        list.dedup();
        list.retain(|&q| q != r);
        list
    }
}

/// What one rank holds and exchanges.
#[derive(Debug, Clone, PartialEq, Default)]
pub(crate) struct RankPlan {
    /// The scene indices of this rank's particles, owned and halo, ascending.
    pub(crate) local: Vec<usize>,
    /// Whether each local particle is owned here.
    pub(crate) owned: Vec<bool>,
    /// Per peer: the local indices of owned fluid particles the peer holds as halo,
    /// ascending.
    pub(crate) sends: Vec<(usize, Vec<u32>)>,
    /// Per peer: the local indices of this rank's halo particles that the peer owns,
    /// ascending (in the order of the peer's send list).
    pub(crate) receives: Vec<(usize, Vec<u32>)>,
}

impl RankPlan {
    /// An empty plan for the exchanges of `rank` with its adjacent ranks.
    pub(crate) fn new(cuts: &SlabCuts, rank: usize) -> Self {
        let peers = cuts.adjacent(rank);
        Self {
            sends: peers.iter().map(|&q| (q, Vec::new())).collect(),
            receives: peers.iter().map(|&q| (q, Vec::new())).collect(),
            ..Self::default()
        }
    }

    /// Appends scene particle `index` at coordinate `s` (m, along the slab axis), of
    /// rank `owner`: a fluid particle this rank owns is sent to every peer within
    /// `width` of it, one another rank owns is received from that rank; driven ones are
    /// driven on every rank that holds them. Particles come in the scene's order.
    pub(crate) fn push(
        &mut self,
        cuts: &SlabCuts,
        width: f64,
        (index, s, fluid): (usize, f64, bool),
        owner: usize,
        rank: usize,
    ) {
        let local = self.local.len() as u32;
        self.local.push(index);
        self.owned.push(owner == rank);
        if !fluid {
            return;
        }
        if owner == rank {
            for (q, list) in self.sends.iter_mut() {
                if cuts.distance(s, *q) < width {
                    list.push(local);
                }
            }
        } else if let Some((_, list)) = self.receives.iter_mut().find(|(q, _)| *q == owner) {
            list.push(local);
        }
    }

    /// Drops the peers with nothing to exchange.
    pub(crate) fn finish(mut self) -> Self {
        self.sends.retain(|(_, list)| !list.is_empty());
        self.receives.retain(|(_, list)| !list.is_empty());
        self
    }
}

impl SlabCuts {
    /// Rank `rank`'s plan for particles at coordinates `s`, fluid where `fluid`: it
    /// holds what it owns and every particle within `width` of its slab.
    pub(crate) fn plan(&self, s: &[f64], fluid: &[bool], width: f64, rank: usize) -> RankPlan {
        let mut plan = RankPlan::new(self, rank);
        for (i, &v) in s.iter().enumerate() {
            let owner = self.owner(v);
            if owner == rank || self.distance(v, rank) < width {
                plan.push(self, width, (i, v, fluid[i]), owner, rank);
            }
        }
        plan.finish()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn line(n: usize, dx: f64) -> Vec<f64> {
        (0..n).map(|i| i as f64 * dx).collect()
    }

    #[test]
    fn cuts_balance_the_count() {
        let s = line(1000, 0.01);
        let cuts = SlabCuts::balanced(&s, 0, 4, 0.05, None).unwrap();
        let mut owned = [0usize; 4];
        for &v in &s {
            owned[cuts.owner(v)] += 1;
        }
        for count in owned {
            assert!((count as i64 - 250).abs() <= 1, "{owned:?}");
        }
    }

    #[test]
    fn sends_match_receives() {
        let s = line(300, 0.01);
        let fluid = vec![true; s.len()];
        for periodic in [None, Some((0.0, 3.0))] {
            let cuts = SlabCuts::balanced(&s, 0, 3, 0.04, periodic).unwrap();
            let plans: Vec<RankPlan> = (0..3).map(|r| cuts.plan(&s, &fluid, 0.04, r)).collect();
            for (r, plan) in plans.iter().enumerate() {
                for (q, sent) in &plan.sends {
                    let (_, got) = plans[*q].receives.iter().find(|(p, _)| *p == r).unwrap();
                    let sent: Vec<usize> = sent.iter().map(|&k| plan.local[k as usize]).collect();
                    let got: Vec<usize> =
                        got.iter().map(|&k| plans[*q].local[k as usize]).collect();
                    assert_eq!(sent, got);
                    // Exactly the particles of rank r within the width of q's slab.
                    let near: Vec<usize> = (0..s.len())
                        .filter(|&i| cuts.owner(s[i]) == r && cuts.distance(s[i], *q) < 0.04)
                        .collect();
                    assert_eq!(sent, near);
                    assert!((3..=4).contains(&sent.len()), "{}", sent.len());
                }
            }
        }
    }

    #[test]
    fn thin_or_empty_slabs_are_refused() {
        let s = line(10, 0.01);
        assert!(matches!(
            SlabCuts::balanced(&s, 0, 4, 0.05, None),
            Err(Error::Decomposition { .. })
        ));
        // Nearly every particle on one plane: the middle ranks' slabs would be empty.
        let mut s = vec![1.0; 98];
        s.extend([0.0, 2.0]);
        assert!(matches!(
            SlabCuts::balanced(&s, 0, 4, 0.1, None),
            Err(Error::Decomposition { .. })
        ));
    }
}
