//! Tests of the neighbour grid: its pairs and forward runs against the
//! O(N²) reference [`brute_force_pairs`] (2-D and 3-D, periodic or not), the
//! build as the stable sort by cell, a rebuild after moves against a fresh
//! build, the reorder into cell order, pairs at exactly the support radius
//! and a particle outside the grid. Reads and builds grids only.

use super::*;
use nalgebra::{Vector2, Vector3};
use proptest::prelude::*;

fn grid_pairs<const D: usize>(
    g: &NeighbourGrid<D>,
    pos: &[SVector<f64, D>],
) -> Vec<(usize, usize)> {
    let mut out = Vec::new();
    for a in 0..pos.len() {
        g.for_each_neighbour(pos, a, |b, _, _| out.push((a, b)));
    }
    out.sort();
    out
}

/// Pairs `(a, b)` and `(b, a)` from the forward runs; each unordered
/// pair must appear once, so both orders together equal the full set.
fn forward_pairs<const D: usize>(
    g: &NeighbourGrid<D>,
    pos: &[SVector<f64, D>],
) -> Vec<(usize, usize)> {
    let mut out = Vec::new();
    let mut runs = Runs::default();
    let sorted = g.sorted();
    for (ka, &a) in sorted.iter().enumerate() {
        let a = a as usize;
        assert_eq!(g.rank()[a] as usize, ka);
        let ca = g.cell_coords(g.cell_of()[a] as usize);
        g.forward_segments_into(ka, &ca, &mut runs);
        for &(k0, k1, shift) in runs.as_slice() {
            for &b in &sorted[k0 as usize..k1 as usize] {
                let b = b as usize;
                let mut r = shift.origin(&pos[a]) - pos[b];
                r[0] += shift.x();
                if r.norm_squared() < g.support_squared() {
                    out.push((a, b));
                    out.push((b, a));
                }
            }
        }
    }
    for a in 0..pos.len() {
        out.push((a, a));
    }
    out.sort();
    out
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]
    #[test]
    fn grid_matches_brute_force_2d(
        pts in prop::collection::vec((0.0f64..1.0, 0.0f64..0.6), 1..300),
        support in 0.05f64..0.2,
        periodic in any::<bool>(),
    ) {
        let pos: Vec<_> = pts.iter().map(|&(x, y)| Vector2::new(x, y)).collect();
        let lo = Vector2::new(0.0, 0.0);
        let hi = Vector2::new(1.0, 0.6);
        let mut g = NeighbourGrid::new(lo, hi, support, periodic);
        g.build(&pos).unwrap();
        let mut bf = brute_force_pairs(&pos, support, periodic.then_some(1.0));
        bf.sort();
        prop_assert_eq!(grid_pairs(&g, &pos), bf.clone());
        // The forward runs visit each of those pairs exactly once.
        prop_assert_eq!(forward_pairs(&g, &pos), bf);
    }

    #[test]
    fn grid_matches_brute_force_3d(
        pts in prop::collection::vec((0.0f64..0.5, 0.0f64..0.4, 0.0f64..0.3), 1..200),
        support in 0.05f64..0.15,
        periodic in any::<bool>(),
        slow in 0usize..3,
    ) {
        // Any axis slowest (the bands' axis) finds the same pairs.
        let pos: Vec<_> = pts.iter().map(|&(x, y, z)| Vector3::new(x, y, z)).collect();
        let mut g = NeighbourGrid::with_slow_axis(Vector3::zeros(), Vector3::new(0.5, 0.4, 0.3), support, periodic, slow);
        if !periodic {
            prop_assert_eq!(g.axes()[2], slow);
        }
        g.build(&pos).unwrap();
        let mut bf = brute_force_pairs(&pos, support, periodic.then_some(0.5));
        bf.sort();
        prop_assert_eq!(grid_pairs(&g, &pos), bf.clone());
        prop_assert_eq!(forward_pairs(&g, &pos), bf);
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]
    /// Periodic along any set of axes (y alone, x and y, all three) and
    /// any slowest axis: the pairs, and each pair once in the forward runs,
    /// against the nearest-image brute force.
    #[test]
    fn grid_matches_brute_force_any_periodic_axes(
        pts in prop::collection::vec((0.0f64..0.5, 0.0f64..0.4, 0.0f64..0.3), 1..200),
        support in 0.05f64..0.1,
        periodic in prop::array::uniform3(any::<bool>()),
        slow in 0usize..3,
    ) {
        let hi = Vector3::new(0.5, 0.4, 0.3);
        let pos: Vec<_> = pts.iter().map(|&(x, y, z)| Vector3::new(x, y, z)).collect();
        let mut g = NeighbourGrid::with_periodic(Vector3::zeros(), hi, support, periodic, slow);
        g.build(&pos).unwrap();
        let periods: [Option<f64>; 3] = std::array::from_fn(|d| periodic[d].then_some(hi[d]));
        let mut bf = brute_force_pairs_periodic(&pos, support, periods);
        bf.sort();
        prop_assert_eq!(grid_pairs(&g, &pos), bf.clone());
        prop_assert_eq!(forward_pairs(&g, &pos), bf);
    }

    #[test]
    fn grid_matches_brute_force_periodic_2d(
        pts in prop::collection::vec((0.0f64..1.0, 0.0f64..0.6), 1..300),
        support in 0.05f64..0.2,
        periodic in prop::array::uniform2(any::<bool>()),
    ) {
        let hi = Vector2::new(1.0, 0.6);
        let pos: Vec<_> = pts.iter().map(|&(x, y)| Vector2::new(x, y)).collect();
        let mut g = NeighbourGrid::with_periodic(Vector2::zeros(), hi, support, periodic, 1);
        g.build(&pos).unwrap();
        prop_assert_eq!(g.wraps_slowest(), periodic[1]);
        let periods: [Option<f64>; 2] = std::array::from_fn(|d| periodic[d].then_some(hi[d]));
        let mut bf = brute_force_pairs_periodic(&pos, support, periods);
        bf.sort();
        prop_assert_eq!(grid_pairs(&g, &pos), bf.clone());
        prop_assert_eq!(forward_pairs(&g, &pos), bf);
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(32))]
    /// A first build (the counting sort) equals a stable comparison sort by cell,
    /// `rank` is its inverse and every cell range holds its particles.
    #[test]
    fn build_is_the_stable_sort_by_cell(
        pts in prop::collection::vec((0.0f64..1.0, 0.0f64..0.6), 0..400),
        support in 0.05f64..0.3,
    ) {
        let pos: Vec<_> = pts.iter().map(|&(x, y)| Vector2::new(x, y)).collect();
        let mut g = NeighbourGrid::new(Vector2::zeros(), Vector2::new(1.0, 0.6), support, false);
        g.build(&pos).unwrap();
        let mut expected: Vec<u32> = (0..pos.len() as u32).collect();
        expected.sort_by_key(|&i| g.cell_of()[i as usize]);
        prop_assert_eq!(g.sorted(), &expected[..]);
        for (k, &i) in g.sorted().iter().enumerate() {
            prop_assert_eq!(g.rank()[i as usize] as usize, k);
            let c = g.cell_of()[i as usize] as usize;
            prop_assert!(g.cell_start[c] as usize <= k && k < g.cell_start[c + 1] as usize);
        }
    }

    /// Rebuilds after the particles moved twice (the insertion re-sort of
    /// the previous order, with the cells found on 1 to 4 threads, or its
    /// counting-sort fallback when too much moved) give exactly what a
    /// fresh grid gives.
    #[test]
    fn rebuild_after_moves_equals_a_fresh_build(
        pts in prop::collection::vec((0.0f64..1.0, 0.0f64..0.6), 0..400),
        moves in prop::collection::vec((-0.05f64..0.05, -0.05f64..0.05), 400),
        scale in prop::sample::select(vec![0.0, 0.1, 1.0, 10.0]),
        support in 0.05f64..0.3,
        threads in 1usize..=4,
    ) {
        let pos: Vec<_> = pts.iter().map(|&(x, y)| Vector2::new(x, y)).collect();
        let lo = Vector2::zeros();
        let hi = Vector2::new(1.0, 0.6);
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        let mut g = NeighbourGrid::new(lo, hi, support, false);
        pool.install(|| g.build(&pos)).unwrap();
        let shift = |p: &[Vector2<f64>], f: f64| -> Vec<Vector2<f64>> {
            p.iter()
                .zip(&moves)
                .map(|(p, &(dx, dy))| {
                    let q = p + Vector2::new(dx, dy) * scale * f;
                    Vector2::new(q.x.clamp(0.0, 1.0), q.y.clamp(0.0, 0.6))
                })
                .collect()
        };
        let moved = shift(&pos, 1.0);
        pool.install(|| g.build(&moved)).unwrap();
        let moved = shift(&moved, -0.5);
        pool.install(|| g.build(&moved)).unwrap();
        let mut fresh = NeighbourGrid::new(lo, hi, support, false);
        fresh.build(&moved).unwrap();
        prop_assert_eq!(g.sorted(), fresh.sorted());
        prop_assert_eq!(g.rank(), fresh.rank());
        let ncell = fresh.cell_count();
        prop_assert_eq!(&g.cell_start[..=ncell], &fresh.cell_start[..=ncell]);
    }
}

#[test]
fn storage_permuted_into_cell_order_rebuilds_to_the_identity() {
    // A shuffled lattice, then storage permuted into the grid's cell
    // order (as the solver's periodic reorder does).
    let mut pos: Vec<Vector2<f64>> = (0..300)
        .map(|i| {
            Vector2::new(
                ((i * 37) % 100) as f64 * 0.01,
                ((i * 11) % 30) as f64 * 0.02,
            )
        })
        .collect();
    let mut g = NeighbourGrid::new(Vector2::zeros(), Vector2::new(1.0, 0.6), 0.07, false);
    g.build(&pos).unwrap();
    let order = g.cell_order().to_vec();
    pos = order.iter().map(|&i| pos[i as usize]).collect();
    g.storage_now_in_cell_order();
    g.build(&pos).unwrap();
    let identity: Vec<u32> = (0..pos.len() as u32).collect();
    assert_eq!(g.sorted(), &identity[..]);
    assert_eq!(g.rank(), &identity[..]);
    let mut fresh = NeighbourGrid::new(Vector2::zeros(), Vector2::new(1.0, 0.6), 0.07, false);
    fresh.build(&pos).unwrap();
    let ncell = fresh.cell_count();
    assert_eq!(&g.cell_start[..=ncell], &fresh.cell_start[..=ncell]);
}

#[test]
fn pairs_at_exactly_the_support_radius_are_excluded_consistently() {
    // Lattice with spacing equal to the support radius: nearest
    // neighbours sit exactly at r = support and must not be reported by
    // either search (W = 0 there).
    let s = 0.125; // exact in binary
    let mut pos = Vec::new();
    for i in 0..8 {
        for j in 0..4 {
            pos.push(Vector2::new(i as f64 * s, j as f64 * s));
        }
    }
    let mut g = NeighbourGrid::new(Vector2::zeros(), Vector2::new(1.0, 0.5), s, false);
    g.build(&pos).unwrap();
    let mut bf = brute_force_pairs(&pos, s, None);
    bf.sort();
    let gp = grid_pairs(&g, &pos);
    assert_eq!(gp, bf);
    assert_eq!(gp.len(), pos.len(), "only self pairs at r = 0");
    // Slightly larger support: the four axis neighbours appear.
    let s2 = s * (1.0 + 1e-9);
    let mut g = NeighbourGrid::new(Vector2::zeros(), Vector2::new(1.0, 0.5), s2, false);
    g.build(&pos).unwrap();
    let mut bf = brute_force_pairs(&pos, s2, None);
    bf.sort();
    assert_eq!(grid_pairs(&g, &pos), bf);
}

#[test]
fn outside_particle_is_reported() {
    let pos = vec![Vector2::new(0.5, 0.5), Vector2::new(1.5, 0.5)];
    let mut g = NeighbourGrid::new(Vector2::zeros(), Vector2::new(1.0, 1.0), 0.1, false);
    assert_eq!(g.build(&pos), Err(OutsideGrid { particle: 1 }));
    let pos = vec![Vector2::new(f64::NAN, 0.5)];
    assert_eq!(g.build(&pos), Err(OutsideGrid { particle: 0 }));
}
