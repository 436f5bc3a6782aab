//! Neighbour search: the cell list and the Verlet list against the brute-force oracle, the
//! oracle against an independent enumeration of periodic images, the rebuild criterion, and
//! the carry-over of per-pair states.

use glam::DVec3;
use proptest::prelude::*;
use sinterdem::neighbour::{
    BruteForce, CellList, Domain, Image, NeighbourError, NeighbourSearch, Pair, PairList, VerletList,
    carry_over, max_cutoff,
};
use std::collections::{BTreeMap, BTreeSet};

/// Mean radius of the test particles, m (the benchmark packing's 1 mm).
const R0: f64 = 1e-3;

/// A generated configuration.
#[derive(Debug, Clone)]
struct Config {
    domain: Domain,
    x: Vec<DVec3>,
    r: Vec<f64>,
    skin: f64,
}

/// Radii: all `R0`, or uniform in `[0.4, 1.6] R0`.
fn radii(fractions: &[f64], poly: bool) -> Vec<f64> {
    fractions
        .iter()
        .map(|&f| if poly { R0 * (0.4 + 1.2 * f) } else { R0 })
        .collect()
}

/// A random configuration of up to `max_n` particles. Each axis is periodic or not; its length
/// is `factor` times the largest cutoff (at least `R0`), `factor` in `lengths`. On a periodic axis the
/// particles are spread over `[lo - L/4, hi + L/4)`, so some lie outside the box; on the others
/// over `[lo, hi)`.
fn config(max_n: usize, lengths: std::ops::Range<f64>, skin_min: f64) -> impl Strategy<Value = Config> {
    (
        prop::collection::vec((0.0..1.0f64, 0.0..1.0f64, 0.0..1.0f64, 0.0..1.0f64), 0..=max_n),
        any::<[bool; 3]>(),
        [lengths.clone(), lengths.clone(), lengths],
        any::<bool>(),
        skin_min..5e-4,
        [-0.05..0.05f64, -0.05..0.05f64, -0.05..0.05f64],
    )
        .prop_map(|(units, periodic, factors, poly, skin, lo)| {
            let fr: Vec<f64> = units.iter().map(|u| u.3).collect();
            let r = radii(&fr, poly);
            let cutoff = max_cutoff(&r, skin).max(R0);
            let lo = DVec3::from_array(lo);
            let len = DVec3::from_array(factors) * cutoff;
            let domain = Domain::new(lo, lo + len, periodic).unwrap();
            let x = units
                .iter()
                .map(|u| {
                    let t = DVec3::new(u.0, u.1, u.2);
                    let spread = DVec3::from_array(periodic.map(|p| if p { 1.5 } else { 1.0 }));
                    let start = DVec3::from_array(periodic.map(|p| if p { -0.25 } else { 0.0 }));
                    lo + (start + t * spread) * len
                })
                .collect();
            Config { domain, x, r, skin }
        })
}

fn search<S: NeighbourSearch>(mut s: S, c: &Config) -> PairList {
    let mut out = PairList::new();
    s.search(&c.domain, &c.x, &c.r, &mut out).unwrap();
    out
}

fn brute(c: &Config) -> PairList {
    search(BruteForce::new(c.skin).unwrap(), c)
}

/// The list is sorted by `(i, j)` with `i < j < n`, and its CSR offsets agree with `first`
/// and `iter`.
fn assert_well_formed(list: &PairList, n: usize) {
    assert_eq!(list.particle_count(), n);
    assert_eq!(list.offsets().len(), n + 1);
    assert_eq!(list.iter().len(), list.len());
    assert_eq!(list.images().len(), list.len());
    for i in 0..n {
        for k in list.range(i) {
            assert_eq!(list.first(k) as usize, i);
            assert_eq!(list.get(k).i as usize, i);
        }
    }
    let pairs: Vec<_> = list.iter().collect();
    assert_eq!(pairs.len(), list.len());
    for (k, p) in pairs.iter().enumerate() {
        assert_eq!(p.i, list.first(k));
        assert_eq!((p.j, p.image), (list.j()[k], list.images()[k]));
    }
    for w in pairs.windows(2) {
        assert!((w[0].i, w[0].j) < (w[1].i, w[1].j), "not strictly sorted");
    }
    for p in list.iter() {
        assert!(p.i < p.j && (p.j as usize) < n);
    }
}

/// The independent oracle: every pair and every image `n` in `-2..=2` per periodic axis,
/// keeping the nearest image of each pair with any image within the cutoff.
fn enumerated(c: &Config) -> BTreeMap<(u32, u32), (f64, Image)> {
    let l = c.domain.period();
    let range = |axis: usize| {
        if c.domain.periodic()[axis] {
            -2i8..=2
        } else {
            0i8..=0
        }
    };
    let mut found = BTreeMap::new();
    for i in 0..c.x.len() {
        for j in i + 1..c.x.len() {
            let cut = c.r[i] + c.r[j] + c.skin;
            let mut best: Option<(f64, Image)> = None;
            for a in range(0) {
                for b in range(1) {
                    for d in range(2) {
                        let s = DVec3::new(f64::from(a), f64::from(b), f64::from(d)) * l;
                        let dist = (c.x[j] + s - c.x[i]).length();
                        if best.is_none_or(|(bd, _)| dist < bd) {
                            best = Some((dist, Image([a, b, d])));
                        }
                    }
                }
            }
            let (dist, image) = best.unwrap();
            if dist < cut * (1.0 - 1e-12) {
                found.insert((i as u32, j as u32), (dist, image));
            } else if dist < cut * (1.0 + 1e-12) {
                // On the cutoff to round-off: either answer is right.
                found.insert((i as u32, j as u32), (f64::NAN, image));
            }
        }
    }
    found
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, ..ProptestConfig::default() })]

    /// The cell list and a fresh Verlet list give exactly the brute-force list (pairs, images,
    /// order), periodic or not, mono- or polydisperse, dense or dilute.
    #[test]
    fn cells_equal_brute_force(c in config(60, 1.0..12.0, 0.0)) {
        let reference = brute(&c);
        assert_well_formed(&reference, c.x.len());
        let cells = search(CellList::new(c.skin).unwrap(), &c);
        prop_assert_eq!(&cells, &reference);
        let mut verlet = VerletList::new(c.skin).unwrap();
        verlet.build(&c.domain, &c.x, &c.r).unwrap();
        prop_assert_eq!(verlet.pairs(), &reference);
    }

    /// Tiny periodic boxes, one to three cells per periodic axis, mixed periodicity: no pair
    /// is missed or found twice.
    #[test]
    fn tiny_boxes_equal_brute_force(c in config(40, 1.0..3.99, 0.0)) {
        let mut cells = CellList::new(c.skin).unwrap();
        let mut out = PairList::new();
        cells.search(&c.domain, &c.x, &c.r, &mut out).unwrap();
        for axis in 0..3 {
            // (The box is sized by the largest cutoff unless that is below R0.)
            if c.domain.periodic()[axis] && max_cutoff(&c.r, c.skin) >= R0 {
                prop_assert!((1..=3).contains(&cells.dims()[axis]), "dims {:?}", cells.dims());
            }
        }
        prop_assert_eq!(out, brute(&c));
    }

    /// The brute-force list against the enumeration of images: the same pairs, each at its
    /// nearest image, in any box (in a small one, a pair may have further images within the
    /// cutoff; those are not listed, by the minimum-image convention).
    #[test]
    fn brute_force_is_minimum_image(c in config(30, 1.0..6.0, 0.0)) {
        let list = brute(&c);
        let expected = enumerated(&c);
        let mut listed = BTreeSet::new();
        for p in list.iter() {
            listed.insert((p.i, p.j));
            let (dist, _) = expected.get(&(p.i, p.j)).copied()
                .unwrap_or_else(|| panic!("({}, {}) listed but beyond the cutoff", p.i, p.j));
            if !dist.is_nan() {
                let d = (c.x[p.j as usize] + c.domain.shift(p.image) - c.x[p.i as usize]).length();
                prop_assert!((d - dist).abs() <= 1e-12 * dist.max(R0), "not the nearest image");
            }
        }
        for (key, (dist, _)) in &expected {
            if !dist.is_nan() {
                prop_assert!(listed.contains(key), "{:?} within the cutoff but not listed", key);
            }
        }
    }

    /// After moves shorter than half the skin the list is not rebuilt and still holds every
    /// pair in contact, with the image that gives its contact distance.
    #[test]
    fn verlet_list_holds_contacts_until_rebuild(
        c in config(60, 2.0..8.0, 1e-5),
        moves in prop::collection::vec((-1.0..1.0f64, -1.0..1.0f64, -1.0..1.0f64, 0.0..0.999f64), 60),
    ) {
        let mut verlet = VerletList::new(c.skin).unwrap();
        verlet.build(&c.domain, &c.x, &c.r).unwrap();
        let moved: Vec<DVec3> = c.x.iter().zip(&moves).map(|(x, m)| {
            let dir = DVec3::new(m.0, m.1, m.2).normalize_or(DVec3::X);
            *x + dir * (m.3 * 0.5 * c.skin)
        }).collect();
        prop_assert!(!verlet.needs_rebuild(&c.domain, &moved));
        prop_assert!(!verlet.update(&c.domain, &moved, &c.r).unwrap());
        let contacts = search(BruteForce::new(0.0).unwrap(), &Config { x: moved.clone(), ..c.clone() });
        for p in contacts.iter() {
            let k = verlet.pairs().find(p.i, p.j);
            prop_assert!(k.is_some(), "contact ({}, {}) missing from the Verlet list", p.i, p.j);
            prop_assert_eq!(verlet.pairs().get(k.unwrap()).image, p.image);
        }
    }

    /// A periodic box rescaled about `lo` with the positions (a box servo), plus moves: while
    /// the list says no rebuild is due, it still holds every touching pair at the image of
    /// its contact (brute-force oracle in the new box). The moves use up the whole threshold
    /// of the rescaled check, `h = (min(l, 1) skin - max(0, 1 - l) 2 r_max) / 2`, less 0.1 %;
    /// a shrink past the point where `h < 0` or a move past `h` forces a rebuild.
    #[test]
    fn verlet_list_holds_contacts_in_a_rescaled_box(
        c in config(60, 2.0..8.0, 1e-5),
        scale in 0.97..1.03f64,
        moves in prop::collection::vec((-1.0..1.0f64, -1.0..1.0f64, -1.0..1.0f64, 0.0..0.999f64), 60),
    ) {
        let mut verlet = VerletList::new(c.skin).unwrap();
        // Build from wrapped positions, as the solver does.
        let x0: Vec<DVec3> = c.x.iter().map(|x| c.domain.wrap(*x)).collect();
        verlet.build(&c.domain, &x0, &c.r).unwrap();
        let lo = c.domain.lo();
        let periodic = c.domain.periodic();
        let lambda = DVec3::from_array(periodic.map(|p| if p { scale } else { 1.0 }));
        let hi = DVec3::from_array(core::array::from_fn(|a| {
            if periodic[a] { lo[a] + (c.domain.hi()[a] - lo[a]) * scale } else { c.domain.hi()[a] }
        }));
        let domain = Domain::new(lo, hi, periodic).unwrap();
        let r_max = c.r.iter().copied().fold(0.0, f64::max);
        let l = lambda.min_element();
        let h = 0.5 * (l.min(1.0) * c.skin - (1.0 - l).max(0.0) * 2.0 * r_max);
        let origin = DVec3::from_array(core::array::from_fn(|a| if periodic[a] { lo[a] } else { 0.0 }));
        let moved: Vec<DVec3> = x0.iter().zip(&moves).map(|(x, m)| {
            let dir = DVec3::new(m.0, m.1, m.2).normalize_or(DVec3::X);
            origin + lambda * (*x - origin) + dir * (m.3 * 0.999 * h.max(0.0))
        }).collect();
        if h < 0.0 {
            prop_assert!(x0.is_empty() || verlet.needs_rebuild(&domain, &moved));
            return Ok(());
        }
        prop_assert!(!verlet.needs_rebuild(&domain, &moved));
        let contacts = search(
            BruteForce::new(0.0).unwrap(),
            &Config { x: moved.clone(), domain, ..c.clone() },
        );
        // Only boxes of at least twice the cutoff at the build list the contact's own image.
        let exact = c.domain.is_minimum_image_exact(max_cutoff(&c.r, c.skin));
        for p in contacts.iter() {
            let k = verlet.pairs().find(p.i, p.j);
            prop_assert!(k.is_some(), "contact ({}, {}) missing after a rescale by {}", p.i, p.j, scale);
            if exact {
                prop_assert_eq!(verlet.pairs().get(k.unwrap()).image, p.image);
            }
        }
        // One particle moved past the threshold triggers a rebuild.
        if !moved.is_empty() {
            let mut far = moved.clone();
            far[0] = origin + lambda * (x0[0] - origin) + DVec3::X * (1.001 * h + 1e-12);
            prop_assert!(verlet.needs_rebuild(&domain, &far));
        }
    }

    /// The rebuild check fires exactly when some particle has moved more than half the skin.
    #[test]
    fn rebuild_exactly_past_half_the_skin(
        c in config(30, 2.0..6.0, 1e-5),
        which in any::<prop::sample::Index>(),
        fraction in 0.0..2.0f64,
        dir in (-1.0..1.0f64, -1.0..1.0f64, -1.0..1.0f64),
        others in 0.0..0.999f64,
    ) {
        prop_assume!(!c.x.is_empty() && (fraction - 1.0).abs() > 1e-9);
        let mut verlet = VerletList::new(c.skin).unwrap();
        verlet.build(&c.domain, &c.x, &c.r).unwrap();
        prop_assert!(!verlet.needs_rebuild(&c.domain, &c.x));
        let k = which.index(c.x.len());
        let dir = DVec3::new(dir.0, dir.1, dir.2).normalize_or(DVec3::Z);
        let half = 0.5 * c.skin;
        let moved: Vec<DVec3> = c.x.iter().enumerate().map(|(i, x)| {
            if i == k { *x + dir * (fraction * half) } else { *x - dir * (others * half) }
        }).collect();
        prop_assert_eq!(verlet.needs_rebuild(&c.domain, &moved), fraction > 1.0);
        prop_assert_eq!(verlet.update(&c.domain, &moved, &c.r).unwrap(), fraction > 1.0);
        prop_assert!(!verlet.needs_rebuild(&c.domain, &moved));
    }

    /// Carried-over states are those of the pairs present in both lists; all others get the
    /// default.
    #[test]
    fn carry_over_keeps_surviving_pairs(
        n in 2usize..30,
        old in prop::collection::btree_set((0u32..30, 0u32..30), 0..80),
        new in prop::collection::btree_set((0u32..30, 0u32..30), 0..80),
    ) {
        let pairs = |set: &BTreeSet<(u32, u32)>| -> Vec<Pair> {
            set.iter()
                .map(|&(a, b)| (a.min(b), a.max(b)))
                .filter(|&(i, j)| i < j && (j as usize) < n)
                .collect::<BTreeSet<_>>()
                .into_iter()
                .map(|(i, j)| Pair { i, j, image: Image([(i % 3) as i8 - 1, 0, 0]) })
                .collect()
        };
        let (old, new) = (pairs(&old), pairs(&new));
        let old_list = PairList::from_pairs(n, &old).unwrap();
        let new_list = PairList::from_pairs(n, &new).unwrap();
        let state = |i: u32, j: u32| u64::from(i) * 1000 + u64::from(j);
        let old_states: Vec<u64> = old_list.iter().map(|p| state(p.i, p.j)).collect();
        let mut out = vec![7; 3];
        let kept = carry_over(&old_list, &old_states, &new_list, &mut out, u64::MAX).unwrap();
        prop_assert_eq!(out.len(), new_list.len());
        let old_keys: BTreeSet<(u32, u32)> = old.iter().map(|p| (p.i, p.j)).collect();
        let mut expected_kept = 0;
        for (p, s) in new_list.iter().zip(&out) {
            if old_keys.contains(&(p.i, p.j)) {
                expected_kept += 1;
                prop_assert_eq!(*s, state(p.i, p.j));
            } else {
                prop_assert_eq!(*s, u64::MAX);
            }
        }
        prop_assert_eq!(kept, expected_kept);
    }
}

/// A periodic cube of side `l` holding `x`, radius `R0`, skin 2e-4 m.
fn cube(l: f64, x: Vec<DVec3>) -> Config {
    let n = x.len();
    Config {
        domain: Domain::periodic_box(DVec3::ZERO, DVec3::splat(l)).unwrap(),
        x,
        r: vec![R0; n],
        skin: 2e-4,
    }
}

#[test]
fn one_two_and_three_cells_per_axis() {
    let cutoff = 2.0 * R0 + 2e-4;
    for (factor, cells) in [(1.2, 1), (2.5, 2), (3.5, 3)] {
        let l = factor * cutoff;
        // A jittered 4 x 4 x 4 lattice: dense enough for pairs through every face and edge.
        let x: Vec<DVec3> = (0..64)
            .map(|k| {
                let (a, b, c) = (k % 4, (k / 4) % 4, k / 16);
                let jitter =
                    DVec3::new((k * 37 % 11) as f64, (k * 53 % 7) as f64, (k * 71 % 5) as f64) * 1e-3;
                (DVec3::new(a as f64, b as f64, c as f64) + jitter) * (l / 4.0)
            })
            .collect();
        let c = cube(l, x);
        let mut cl = CellList::new(c.skin).unwrap();
        let mut out = PairList::new();
        cl.search(&c.domain, &c.x, &c.r, &mut out).unwrap();
        assert_eq!(cl.dims(), [cells; 3]);
        assert_eq!(out, brute(&c));
        assert!(!out.is_empty());
    }
}

#[test]
fn pair_across_the_boundary_and_outside_the_box() {
    // 0 sits just inside x = 0, 1 lies outside the box beyond x = L, 2 two boxes away in -y.
    let l = 0.01;
    let c = cube(
        l,
        vec![
            DVec3::new(0.0002, 0.005, 0.005),
            DVec3::new(0.0102 + 0.0015, 0.005, 0.005),
            DVec3::new(0.0002, 0.005 - 2.0 * l, 0.0065),
        ],
    );
    let list = search(CellList::new(c.skin).unwrap(), &c);
    assert_eq!(list, brute(&c));
    let pairs: Vec<Pair> = list.iter().collect();
    assert_eq!(pairs.len(), 3);
    assert_eq!(
        pairs[0],
        Pair {
            i: 0,
            j: 1,
            image: Image([-1, 0, 0])
        }
    );
    assert_eq!(
        pairs[1],
        Pair {
            i: 0,
            j: 2,
            image: Image([0, 2, 0])
        }
    );
    assert_eq!(
        pairs[2],
        Pair {
            i: 1,
            j: 2,
            image: Image([1, 2, 0])
        }
    );
    let d = c.x[1] + c.domain.shift(pairs[0].image) - c.x[0];
    assert!((d - DVec3::new(0.0015, 0.0, 0.0)).length() < 1e-15);
}

#[test]
fn non_periodic_axes_ignore_the_bounds() {
    let domain = Domain::new(DVec3::ZERO, DVec3::splat(0.01), [false, true, false]).unwrap();
    let x = vec![
        DVec3::new(-5.0, 0.001, 3.0),
        DVec3::new(-5.0 + 0.0021, 0.001, 3.0),
    ];
    let c = Config {
        domain,
        x,
        r: vec![R0; 2],
        skin: 2e-4,
    };
    let list = search(CellList::new(c.skin).unwrap(), &c);
    assert_eq!(list.len(), 1);
    assert_eq!(list, brute(&c));
}

#[test]
fn searches_are_deterministic_and_reuse_buffers() {
    let x: Vec<DVec3> = (0..500)
        .map(|k| {
            let k = k as f64;
            DVec3::new((k * 0.618).fract(), (k * 0.414).fract(), (k * 0.732).fract()) * 0.02
        })
        .collect();
    let c = cube(0.02, x);
    let fresh = search(CellList::new(c.skin).unwrap(), &c);
    // The same search after a different system (other size, other box) gives the same list.
    let mut reused = CellList::new(c.skin).unwrap();
    let mut out = PairList::new();
    let other = cube(0.05, c.x.iter().take(77).map(|x| *x * 2.0).collect());
    reused
        .search(&other.domain, &other.x, &other.r, &mut out)
        .unwrap();
    reused.search(&c.domain, &c.x, &c.r, &mut out).unwrap();
    assert_eq!(out, fresh);
    assert_eq!(out, brute(&c));
    // The cell order is a permutation of the particles.
    let mut order = reused.cell_order().to_vec();
    order.sort_unstable();
    assert!(order.iter().enumerate().all(|(k, &i)| k == i as usize));
}

#[test]
fn state_survives_a_wrap_across_the_boundary() {
    let l = 0.01;
    let mut c = cube(
        l,
        vec![DVec3::new(0.0005, 0.005, 0.005), DVec3::new(0.0099, 0.005, 0.005)],
    );
    let mut verlet = VerletList::new(c.skin).unwrap();
    verlet.build(&c.domain, &c.x, &c.r).unwrap();
    assert_eq!(verlet.pairs().images(), &[Image([-1, 0, 0])]);
    let states = [42u8];
    // Particle 1 crosses x = L and the caller wraps it: the image changes, the key does not.
    c.x[1].x += 0.0002;
    c.x[1] = c.domain.wrap(c.x[1]);
    assert!(verlet.update(&c.domain, &c.x, &c.r).unwrap());
    assert_eq!(verlet.pairs().images(), &[Image::ZERO]);
    let mut new_states = Vec::new();
    assert_eq!(
        carry_over(verlet.previous(), &states, verlet.pairs(), &mut new_states, 0).unwrap(),
        1
    );
    assert_eq!(new_states, [42]);
}

#[test]
fn rebuild_on_changed_domain_or_count() {
    let c = cube(0.01, vec![DVec3::splat(0.001), DVec3::splat(0.002)]);
    let mut verlet = VerletList::new(c.skin).unwrap();
    assert!(verlet.needs_rebuild(&c.domain, &c.x));
    verlet.build(&c.domain, &c.x, &c.r).unwrap();
    assert!(!verlet.needs_rebuild(&c.domain, &c.x));
    // A box moved (another lo) or of other periodicity: rebuild.
    let other = Domain::periodic_box(DVec3::splat(1e-4), DVec3::splat(0.011)).unwrap();
    assert!(verlet.needs_rebuild(&other, &c.x));
    let open = Domain::new(DVec3::ZERO, DVec3::splat(0.01), [true, true, false]).unwrap();
    assert!(verlet.needs_rebuild(&open, &c.x));
    // A rescaled box (same lo, other lengths) with the positions rescaled along: no rebuild
    // while the shrink is small; a shrink of 10 % is past the threshold (h < 0).
    let scaled = |s: f64| Domain::periodic_box(DVec3::ZERO, DVec3::splat(0.01 * s)).unwrap();
    let x_at = |s: f64| c.x.iter().map(|x| *x * s).collect::<Vec<_>>();
    assert!(!verlet.needs_rebuild(&scaled(1.1), &x_at(1.1)));
    assert!(!verlet.needs_rebuild(&scaled(0.99), &x_at(0.99)));
    assert!(verlet.needs_rebuild(&scaled(0.9), &x_at(0.9)));
    // Not rescaled with the box: the particles have moved by 1e-4 m, more than half the skin.
    assert!(verlet.needs_rebuild(&scaled(1.1), &c.x));
    assert!(verlet.needs_rebuild(&c.domain, &c.x[..1]));
    let mut nan = c.x.clone();
    nan[0].y = f64::NAN;
    assert!(verlet.needs_rebuild(&c.domain, &nan));
    assert_eq!(verlet.builds(), 1);
}

#[test]
fn invalid_input_is_an_error() {
    let d = Domain::unbounded();
    let ok = [DVec3::ZERO, DVec3::X];
    let mut out = PairList::new();
    for mut s in [
        Box::new(BruteForce::new(0.1).unwrap()) as Box<dyn NeighbourSearch>,
        Box::new(CellList::new(0.1).unwrap()),
    ] {
        assert!(matches!(
            s.search(&d, &ok, &[1.0], &mut out),
            Err(NeighbourError::LengthMismatch {
                positions: 2,
                radii: 1
            })
        ));
        assert!(matches!(
            s.search(&d, &[DVec3::ZERO, DVec3::NAN], &[1.0; 2], &mut out),
            Err(NeighbourError::NonFinitePosition { index: 1, .. })
        ));
        assert!(matches!(
            s.search(&d, &ok, &[1.0, -1.0], &mut out),
            Err(NeighbourError::InvalidRadius { index: 1, .. })
        ));
        // Two touching particles 200 box lengths apart.
        let p = Domain::periodic_box(DVec3::ZERO, DVec3::ONE).unwrap();
        assert!(matches!(
            s.search(
                &p,
                &[DVec3::ZERO, DVec3::new(200.1, 0.0, 0.0)],
                &[0.1; 2],
                &mut out
            ),
            Err(NeighbourError::ImageOutOfRange { i: 0, j: 1, axis: 0 })
        ));
        assert!(out.is_empty());
    }
    assert!(BruteForce::new(-1.0).is_err());
    assert!(CellList::new(f64::NAN).is_err());
    assert!(VerletList::new(f64::INFINITY).is_err());
    assert!(Domain::new(DVec3::ZERO, DVec3::new(1.0, 0.0, 1.0), [true; 3]).is_err());
    assert!(
        Domain::new(
            DVec3::ZERO,
            DVec3::new(1.0, f64::INFINITY, 1.0),
            [false, true, false]
        )
        .is_err()
    );
    assert!(Domain::new(DVec3::ONE, DVec3::ZERO, [false; 3]).is_err());
    assert!(Domain::new(DVec3::NEG_INFINITY, DVec3::INFINITY, [false; 3]).is_ok());
    let pair = |i, j| Pair {
        i,
        j,
        image: Image::ZERO,
    };
    assert!(PairList::from_pairs(3, &[pair(1, 1)]).is_err());
    assert!(PairList::from_pairs(3, &[pair(0, 3)]).is_err());
    assert!(PairList::from_pairs(3, &[pair(0, 1), pair(0, 1)]).is_err());
    let list = PairList::from_pairs(3, &[pair(0, 1)]).unwrap();
    assert!(matches!(
        carry_over(&list, &[1, 2], &list, &mut Vec::new(), 0),
        Err(NeighbourError::StateCountMismatch { states: 2, pairs: 1 })
    ));
}

#[test]
fn max_cutoff_and_exactness() {
    assert_eq!(max_cutoff(&[], 0.2), 0.2);
    let d = Domain::new(DVec3::ZERO, DVec3::new(4.0, 1.0, 1.0), [true, false, false]).unwrap();
    assert!(d.is_minimum_image_exact(2.0));
    assert!(!d.is_minimum_image_exact(2.1));
}

/// A particle with more than 32 neighbours (one large sphere in a cloud of small ones, where
/// the list sorts its neighbours another way): the cell list gives the brute force's list.
#[test]
fn many_neighbours_are_listed_as_by_the_brute_force() {
    let mut x = vec![DVec3::splat(0.01)];
    let mut r = vec![4.0 * R0];
    for k in 0..200 {
        let t = k as f64;
        let u = DVec3::new((t * 0.618).fract(), (t * 0.414).fract(), (t * 0.732).fract()) - 0.5;
        x.push(DVec3::splat(0.01) + u * 0.014);
        r.push(0.5 * R0);
    }
    let c = Config {
        domain: Domain::periodic_box(DVec3::ZERO, DVec3::splat(0.02)).unwrap(),
        x,
        r,
        skin: 2e-4,
    };
    let cells = search(CellList::new(c.skin).unwrap(), &c);
    assert!(cells.range(0).len() > 32, "{} neighbours", cells.range(0).len());
    assert_well_formed(&cells, c.x.len());
    assert_eq!(cells, brute(&c));
}

/// `release_previous` empties the previous list; the next build and a carry-over still work.
#[test]
fn released_previous_list_is_empty_and_rebuilt() {
    let domain = Domain::unbounded();
    let r = [1.0, 1.0];
    let mut x = [DVec3::ZERO, DVec3::new(2.15, 0.0, 0.0)];
    let mut list = VerletList::new(0.2).unwrap();
    list.build(&domain, &x, &r).unwrap();
    x[1].x -= 0.11;
    list.build(&domain, &x, &r).unwrap();
    assert_eq!(list.previous().len(), 1);
    list.release_previous();
    assert_eq!(list.previous().len(), 0);
    x[1].x -= 0.11;
    assert!(list.update(&domain, &x, &r).unwrap());
    assert_eq!(list.pairs().len(), 1);
    let mut states = Vec::new();
    let kept =
        sinterdem::neighbour::carry_over(list.previous(), &[5u8], list.pairs(), &mut states, 0).unwrap();
    assert_eq!((kept, states.as_slice()), (1, &[5u8][..]));
}

/// `build_in_place` lists the same pairs as `build`, keeps no previous list, reuses the
/// list's memory, and leaves the list empty when the search fails.
#[test]
fn build_in_place_lists_what_build_lists() {
    // A simple cubic lattice of 6^3 spheres 2.05 R0 apart in a periodic box.
    let (k, a0) = (6, 2.05 * R0);
    let x0: Vec<DVec3> = (0..k * k * k)
        .map(|p| DVec3::new((p % k) as f64, (p / k % k) as f64, (p / (k * k)) as f64) * a0)
        .collect();
    let domain = Domain::periodic_box(DVec3::splat(-0.5 * a0), DVec3::splat((k as f64 - 0.5) * a0)).unwrap();
    let c = Config {
        domain,
        x: x0,
        r: vec![R0; k * k * k],
        skin: 0.2 * R0,
    };
    let mut a = VerletList::new(c.skin).unwrap();
    let mut b = VerletList::new(c.skin).unwrap();
    a.build(&domain, &c.x, &c.r).unwrap();
    b.build_in_place(&domain, &c.x, &c.r).unwrap();
    assert_eq!(a.pairs(), b.pairs());
    assert_eq!(b.pairs().len(), 3 * k * k * k);
    let j_memory = b.pairs().j().as_ptr();
    let mut x = c.x.clone();
    x[0] += DVec3::splat(0.3 * c.skin);
    a.build(&domain, &x, &c.r).unwrap();
    b.build_in_place(&domain, &x, &c.r).unwrap();
    assert_eq!(a.pairs(), b.pairs());
    assert_eq!(b.previous().len(), 0);
    assert_eq!(b.builds(), 2);
    // The same pairs fit in the memory of the list they replace.
    assert_eq!(b.pairs().j().as_ptr(), j_memory);
    x[1] = DVec3::splat(f64::NAN);
    assert!(b.build_in_place(&domain, &x, &c.r).is_err());
    assert!(b.pairs().is_empty());
}
