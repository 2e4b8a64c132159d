//! The neighbour search against a brute-force oracle written independently here.

use proptest::prelude::*;
use sph_acoustics::{AllPairs, NeighborList, NeighborSearch};

/// Every `(i, j)`, `i != j`, with `|x_i - x_j| < radius`, computed in f64.
fn oracle<const D: usize>(x: &[[f64; D]], radius: f64) -> Vec<Vec<u32>> {
    (0..x.len())
        .map(|i| {
            (0..x.len())
                .filter(|&j| {
                    let r2: f64 = (0..D).map(|k| (x[i][k] - x[j][k]).powi(2)).sum();
                    j != i && r2 < radius * radius
                })
                .map(|j| j as u32)
                .collect()
        })
        .collect()
}

fn check_against_oracle<const D: usize, S: NeighborSearch<f64, D>>(
    search: &mut S,
    x: &[[f64; D]],
    radius: f64,
) {
    let mut list = NeighborList::new();
    search.find(x, radius, &mut list);
    let expected = oracle(x, radius);
    assert_eq!(list.len(), x.len());
    for (i, row) in expected.iter().enumerate() {
        assert_eq!(list.neighbors(i), row.as_slice(), "row {i}");
        assert!(
            !list.neighbors(i).contains(&(i as u32)),
            "self pair in row {i}"
        );
    }
    // Symmetry: j in row i <=> i in row j.
    for i in 0..x.len() {
        for &j in list.neighbors(i) {
            assert!(list.neighbors(j as usize).contains(&(i as u32)));
        }
    }
    assert_eq!(list.entry_count(), 2 * list.pair_count());
}

fn cloud<const D: usize>(max_len: usize) -> impl Strategy<Value = Vec<[f64; D]>> {
    proptest::collection::vec(proptest::array::uniform::<_, D>(-1.0f64..1.0), 0..max_len)
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]

    #[test]
    fn all_pairs_1d(x in cloud::<1>(120), radius in 0.001f64..0.5) {
        check_against_oracle(&mut AllPairs, &x, radius);
    }

    #[test]
    fn all_pairs_2d(x in cloud::<2>(120), radius in 0.001f64..0.8) {
        check_against_oracle(&mut AllPairs, &x, radius);
    }

    #[test]
    fn all_pairs_3d(x in cloud::<3>(120), radius in 0.001f64..1.0) {
        check_against_oracle(&mut AllPairs, &x, radius);
    }
}

/// A lattice with the paper's spacing: each interior particle has exactly
/// `2 * ceil(2h/dx) - 2 = 12` neighbours within the 2h support at h/dx = 3.25.
#[test]
fn paper_lattice_has_twelve_neighbours() {
    let dx = 0.04;
    let x: Vec<[f64; 1]> = (0..100).map(|i| [i as f64 * dx]).collect();
    let mut list = NeighborList::new();
    AllPairs.find(&x, 2.0 * 3.25 * dx, &mut list);
    assert_eq!(list.neighbors(50).len(), 12);
    assert_eq!(list.neighbors(0).len(), 6);
    check_against_oracle(&mut AllPairs, &x, 2.0 * 3.25 * dx);
}

/// Refilling a list reuses it and gives the same answer as a fresh one.
#[test]
fn refill_is_independent_of_previous_content() {
    let a: Vec<[f64; 2]> = (0..50)
        .map(|i| [(i % 7) as f64 * 0.1, (i / 7) as f64 * 0.1])
        .collect();
    let b: Vec<[f64; 2]> = a.iter().map(|p| [p[0] * 1.7, p[1]]).collect();
    let mut list = NeighborList::new();
    AllPairs.find(&a, 0.25, &mut list);
    AllPairs.find(&b, 0.25, &mut list);
    let mut fresh = NeighborList::new();
    AllPairs.find(&b, 0.25, &mut fresh);
    assert_eq!(list, fresh);
}
