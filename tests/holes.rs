//! Hole filling, self-intersection search and removal, and the repair
//! command's new flags.

mod common;

use common::shapes::{grid_arrays, icosphere_arrays, torus_arrays, SplitMix};
use halfmesh::geom::faces_intersect;
use halfmesh::repair::holes::{loops::boundary_loops, HoleOutcome};
use halfmesh::repair::intersect::{self_intersections, self_intersections_brute};
use halfmesh::repair::{repair, HoleOptions, RepairOptions, Repaired, SYNTHETIC};
use halfmesh::{Mesh2, Mesh3};
use quickcheck::{QuickCheck, TestResult};
use std::collections::{HashSet, VecDeque};
use std::path::PathBuf;
use std::process::Command;

// ---------------------------------------------------------------- helpers

/// Positions and triangles.
type Arrays = (Vec<[f64; 3]>, Vec<[u32; 3]>);

/// Face-adjacency through shared edges.
fn face_neighbours(t: &[[u32; 3]]) -> Vec<Vec<usize>> {
    let mut by_edge: std::collections::HashMap<(u32, u32), Vec<usize>> = Default::default();
    for (f, tri) in t.iter().enumerate() {
        for k in 0..3 {
            let (a, b) = (tri[k], tri[(k + 1) % 3]);
            by_edge.entry((a.min(b), a.max(b))).or_default().push(f);
        }
    }
    let mut n = vec![Vec::new(); t.len()];
    for fs in by_edge.values() {
        for &f in fs {
            n[f].extend(fs.iter().copied().filter(|&g| g != f));
        }
    }
    // In face order: the map's order changes from run to run, and with it
    // the cuts grown from these lists (a 12-edge hole now and then, where
    // the refinement test needs a large one).
    for l in &mut n {
        l.sort_unstable();
    }
    n
}

/// Removes `regions` connected patches of about `size` faces each (grown
/// breadth-first from random faces), keeping only cuts that leave every
/// patch a disk: one new boundary loop per patch and the Euler
/// characteristic down by one per patch.
fn cut_disks(
    p: &[[f64; 3]],
    t: &[[u32; 3]],
    regions: usize,
    size: usize,
    rng: &mut SplitMix,
) -> Option<Vec<[u32; 3]>> {
    let nb = face_neighbours(t);
    let mut gone = vec![false; t.len()];
    let mut near = vec![false; t.len()];
    for _ in 0..regions {
        let seed = rng.below(t.len());
        if gone[seed] || near[seed] {
            return None;
        }
        let mut queue = VecDeque::from([seed]);
        let mut taken = 0;
        while let Some(f) = queue.pop_front() {
            if taken == size {
                break;
            }
            if gone[f] || near[f] {
                continue;
            }
            gone[f] = true;
            taken += 1;
            // Now and then a neighbour is skipped: irregular outlines.
            queue.extend(nb[f].iter().copied().filter(|_| rng.below(4) != 0));
        }
        // Keep the next patch at least two faces away.
        let ring: Vec<usize> = (0..t.len())
            .filter(|&f| gone[f])
            .flat_map(|f| nb[f].clone())
            .collect();
        for f in ring {
            near[f] = true;
            for &g in &nb[f] {
                near[g] = true;
            }
        }
    }
    let kept: Vec<[u32; 3]> = t
        .iter()
        .zip(&gone)
        .filter(|(_, &g)| !g)
        .map(|(x, _)| *x)
        .collect();
    let m = Mesh3::from_indexed(p, &kept).ok()?;
    let chi0 = Mesh3::from_indexed(p, t).ok()?.euler_characteristic();
    let disks = m.boundary_loops().len() == regions
        && m.euler_characteristic()
            - m.vertices().filter(|&v| m.is_isolated_vertex(v)).count() as i64
            == chi0 - regions as i64;
    disks.then_some(kept)
}

fn fill(p: &[[f64; 3]], t: &[[u32; 3]], holes: HoleOptions) -> Repaired {
    let o = RepairOptions {
        fill_holes: Some(holes),
        ..RepairOptions::default()
    };
    repair(p, t, &o).expect("repairable")
}

/// The repaired arrays as a checked closed surface; returns (χ, components).
fn closed_surface(r: &Repaired) -> (i64, usize) {
    let m = Mesh3::from_indexed(&r.positions, &r.triangles).expect("repair output builds");
    m.check().expect("invariants hold");
    assert!(m.boundary_loops().is_empty(), "holes left: {}", r.report);
    (
        m.euler_characteristic(),
        components(&r.triangles, r.positions.len()),
    )
}

fn components(t: &[[u32; 3]], n: usize) -> usize {
    let mut parent: Vec<usize> = (0..n).collect();
    fn root(p: &mut [usize], mut x: usize) -> usize {
        while p[x] != x {
            p[x] = p[p[x]];
            x = p[x];
        }
        x
    }
    for tri in t {
        for k in 1..3 {
            let (a, b) = (
                root(&mut parent, tri[0] as usize),
                root(&mut parent, tri[k] as usize),
            );
            parent[a] = b;
        }
    }
    let used: HashSet<usize> = t.iter().flatten().map(|&v| v as usize).collect();
    used.into_iter()
        .map(|v| root(&mut parent, v))
        .collect::<HashSet<_>>()
        .len()
}

// ---------------------------------------------------------------- hole filling

#[test]
fn holes_of_many_shapes_in_spheres_and_tori_are_closed_with_the_genus_kept() {
    let shapes: [(&str, Arrays, i64); 2] = [
        ("sphere", icosphere_arrays(3), 2),
        ("torus", torus_arrays(40, 16), 0),
    ];
    let mut cases = 0;
    for (name, (p, t), chi) in &shapes {
        let mut rng = SplitMix(7);
        for &(regions, size) in &[(1, 1), (3, 2), (2, 7), (4, 15), (1, 60), (2, 150)] {
            for attempt in 0..30 {
                let Some(cut) = cut_disks(p, t, regions, size, &mut rng) else {
                    continue;
                };
                for fair in [false, true] {
                    let r = fill(
                        p,
                        &cut,
                        HoleOptions {
                            fair,
                            ..HoleOptions::default()
                        },
                    );
                    let h = r.report.holes.as_ref().expect("hole report");
                    assert_eq!(
                        (h.holes.len(), h.filled),
                        (regions, regions),
                        "{name} {attempt}"
                    );
                    assert!(r.removed.is_empty(), "{name}: {:?}", r.removed);
                    let (x, comps) = closed_surface(&r);
                    assert_eq!(
                        (x, comps),
                        (*chi, 1),
                        "{name}, {regions} x {size}, fair {fair}"
                    );
                    // Every kept input vertex and face is still there, unchanged.
                    for (v, &s) in r.vertex_source.iter().enumerate() {
                        if s != SYNTHETIC {
                            assert_eq!(r.positions[v], p[s as usize]);
                        }
                    }
                    let map = |t: &[u32; 3]| t.map(|v| r.vertex_map[v as usize].expect("kept"));
                    let kept: HashSet<[u32; 3]> = cut.iter().map(map).collect();
                    let out: HashSet<[u32; 3]> = r.triangles.iter().copied().collect();
                    assert!(kept.is_subset(&out));
                }
                cases += 1;
                break;
            }
        }
    }
    assert!(cases >= 10, "only {cases} cuts were disks");
}

#[test]
fn refinement_matches_the_surrounding_edge_length() {
    let (p, t) = icosphere_arrays(3);
    let mut rng = SplitMix(11);
    let cut = (0..20)
        .find_map(|_| cut_disks(&p, &t, 1, 120, &mut rng))
        .expect("a disk cut");
    let coarse = fill(
        &p,
        &cut,
        HoleOptions {
            refine: false,
            ..HoleOptions::default()
        },
    );
    let fine = fill(&p, &cut, HoleOptions::default());
    let new_faces = |r: &Repaired| r.triangles.len() - cut.len();
    let made = |r: &Repaired| r.vertex_source.iter().filter(|&&s| s == SYNTHETIC).count();
    // The unrefined patch has only the loop's vertices; the refined one has
    // interior vertices, about as many as the faces it replaced imply.
    assert_eq!(made(&coarse), 0);
    assert!(made(&fine) > 20, "{}", fine.report);
    assert!(new_faces(&fine) > new_faces(&coarse));
    let longest = |r: &Repaired| {
        r.triangles[cut.len()..]
            .iter()
            .flat_map(|t| (0..3).map(move |k| (t[k], t[(k + 1) % 3])))
            .map(|(a, b)| {
                let (x, y) = (r.positions[a as usize], r.positions[b as usize]);
                ((x[0] - y[0]).powi(2) + (x[1] - y[1]).powi(2) + (x[2] - y[2]).powi(2)).sqrt()
            })
            .fold(0.0, f64::max)
    };
    assert!(longest(&fine) < 0.5 * longest(&coarse));
    closed_surface(&fine);
}

#[test]
fn a_long_loop_is_cut_before_the_dynamic_program_and_the_limit_holds() {
    // The southern cap below z = -0.2 of a level-5 icosphere: one loop of
    // more than DP_MAX_VERTICES edges.
    let (p, t) = icosphere_arrays(5);
    let cut: Vec<[u32; 3]> = t
        .iter()
        .copied()
        .filter(|f| f.iter().any(|&v| p[v as usize][2] > -0.2))
        .collect();
    let loops = boundary_loops(p.len(), &cut);
    assert_eq!(loops.len(), 1);
    let n = loops[0].vertices.len();
    assert!(
        n > halfmesh::repair::holes::triangulate::DP_MAX_VERTICES,
        "{n}"
    );
    let r = fill(&p, &cut, HoleOptions::default());
    assert_eq!(closed_surface(&r), (2, 1));
    // Below the loop's length, the limit leaves it open.
    let r = fill(
        &p,
        &cut,
        HoleOptions {
            max_edges: n - 1,
            ..HoleOptions::default()
        },
    );
    let h = r.report.holes.expect("report");
    assert_eq!(h.holes[0].outcome, HoleOutcome::TooLarge);
    assert_eq!(r.triangles.len(), cut.len());
}

/// A planar grid with holes: one cell (4 edges), a 3 × 3 block (12), an
/// L of three cells (8) and a 5 × 5 block (20).
fn holed_grid() -> Arrays {
    let n = 16;
    let (p, f) = grid_arrays(n);
    let cell = |k: usize| {
        let i = (k / 2) as u32;
        (i % (n - 1), i / (n - 1))
    };
    let holes: [&dyn Fn(u32, u32) -> bool; 4] = [
        &|x, y| (x, y) == (2, 2),
        &|x, y| (5..8).contains(&x) && (2..5).contains(&y),
        &|x, y| (x, y) == (2, 7) || (x, y) == (3, 7) || (x, y) == (2, 8),
        &|x, y| (7..12).contains(&x) && (8..13).contains(&y),
    ];
    let kept = f
        .iter()
        .enumerate()
        .filter(|(k, _)| {
            let (x, y) = cell(*k);
            !holes.iter().any(|h| h(x, y))
        })
        .map(|(_, t)| *t)
        .collect();
    (p.iter().map(|q| [q[0], q[1], 0.0]).collect(), kept)
}

#[test]
fn planar_meshes_fill_only_inner_loops_under_the_limit() {
    let (p, t) = holed_grid();
    let r = fill(
        &p,
        &t,
        HoleOptions {
            max_edges: 12,
            ..HoleOptions::default()
        },
    );
    let h = r.report.holes.clone().expect("report");
    let mut outcomes: Vec<(usize, HoleOutcome)> =
        h.holes.iter().map(|x| (x.edges, x.outcome)).collect();
    outcomes.sort_by_key(|o| o.0);
    let lengths: Vec<usize> = outcomes.iter().map(|o| o.0).collect();
    assert_eq!(lengths, vec![4, 8, 12, 20, 60]);
    assert!(matches!(outcomes[0].1, HoleOutcome::Filled { .. }));
    assert!(matches!(outcomes[1].1, HoleOutcome::Filled { .. }));
    assert!(matches!(outcomes[2].1, HoleOutcome::Filled { .. }));
    assert_eq!(outcomes[3].1, HoleOutcome::TooLarge);
    assert_eq!(outcomes[4].1, HoleOutcome::OuterBoundary);
    // Valid in the plane: every triangle strictly counter-clockwise.
    let q: Vec<[f64; 2]> = r.positions.iter().map(|x| [x[0], x[1]]).collect();
    let m = Mesh2::from_indexed(&q, &r.triangles).expect("planar output builds");
    m.check().expect("exact planar invariants");
    assert_eq!(m.inverted_count(), 0);
    assert_eq!(m.boundary_loops().len(), 2);
    // With no limit, the 20-edge hole is filled too; the outer loop never is.
    let r = fill(
        &p,
        &t,
        HoleOptions {
            max_edges: usize::MAX,
            fair: true,
            ..HoleOptions::default()
        },
    );
    let q: Vec<[f64; 2]> = r.positions.iter().map(|x| [x[0], x[1]]).collect();
    let m = Mesh2::from_indexed(&q, &r.triangles).expect("planar output builds");
    m.check().expect("exact planar invariants");
    assert_eq!(m.boundary_loops().len(), 1);
    assert_eq!(m.euler_characteristic(), 1);
}

#[test]
fn a_planar_hole_around_an_island_is_left_open() {
    // The 5 × 5 block of the grid, with its middle cell put back as an island.
    let (p, mut t) = holed_grid();
    let n = 16u32;
    let v = |x: u32, y: u32| y * n + x;
    t.push([v(9, 10), v(10, 10), v(10, 11)]);
    let r = fill(
        &p,
        &t,
        HoleOptions {
            max_edges: usize::MAX,
            ..HoleOptions::default()
        },
    );
    let h = r.report.holes.expect("report");
    assert!(
        h.holes
            .iter()
            .any(|x| x.edges == 20 && x.outcome == HoleOutcome::HoldsIsland),
        "{h}"
    );
}

// ---------------------------------------------------------------- self-intersections

/// A random soup: `n` triangles over a pool of points on a coarse integer
/// lattice, so coplanar, touching and shared-corner cases are common.
fn random_soup(seed: u64, n: usize) -> Arrays {
    let mut rng = SplitMix(seed);
    let pool = 4 + rng.below(12);
    let p: Vec<[f64; 3]> = (0..pool)
        .map(|_| [0, 1, 2].map(|_| rng.below(4) as f64 * 0.5))
        .collect();
    let t = (0..n)
        .filter_map(|_| {
            let t = [0, 1, 2].map(|_| rng.below(pool) as u32);
            (t[0] != t[1] && t[1] != t[2] && t[0] != t[2]).then_some(t)
        })
        .collect();
    (p, t)
}

#[test]
fn the_grid_search_equals_the_brute_force_search_on_random_soups() {
    fn prop(seed: u64, n: u8) -> TestResult {
        let (p, t) = random_soup(seed, 2 + n as usize % 30);
        let fast = self_intersections(&p, &t);
        let slow = self_intersections_brute(&p, &t);
        if fast != slow {
            return TestResult::error(format!("{fast:?} != {slow:?}"));
        }
        TestResult::passed()
    }
    QuickCheck::new()
        .tests(300)
        .quickcheck(prop as fn(u64, u8) -> TestResult);
}

#[test]
fn the_exact_test_is_symmetric_and_ignores_corner_rotation() {
    fn prop(seed: u64) -> TestResult {
        let (p, t) = random_soup(seed, 12);
        for a in &t {
            for b in &t {
                let base = faces_intersect(&p, *a, *b);
                let mut r = *b;
                r.rotate_left(1);
                if faces_intersect(&p, *b, *a) != base || faces_intersect(&p, *a, r) != base {
                    return TestResult::error(format!("{a:?} {b:?} {p:?}"));
                }
            }
        }
        TestResult::passed()
    }
    QuickCheck::new()
        .tests(200)
        .quickcheck(prop as fn(u64) -> TestResult);
}

#[test]
fn a_closed_surface_has_none_and_a_dented_one_is_untangled() {
    let (mut p, t) = icosphere_arrays(3);
    assert!(self_intersections(&p, &t).is_empty());
    // Push two vertices through the sphere to the far side.
    for v in [0usize, 40] {
        p[v] = p[v].map(|x| -1.3 * x);
    }
    let before = self_intersections(&p, &t);
    assert!(!before.is_empty());
    let o = RepairOptions {
        remove_self_intersections: Some(6),
        ..RepairOptions::default()
    };
    let r = repair(&p, &t, &o).expect("repairable");
    let s = r.report.self_intersections.as_ref().expect("report");
    assert_eq!(s.pairs_before, before.len());
    assert_eq!(s.pairs_after, 0, "{}", r.report);
    assert!(self_intersections(&r.positions, &r.triangles).is_empty());
    assert_eq!(closed_surface(&r), (2, 1));
}

// ---------------------------------------------------------------- idempotence and the CLI

fn shared(rel: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../shared")
        .join(rel)
}

/// The closed bunny with a scattering of faces removed.
fn holed_bunny() -> Arrays {
    let d = halfmesh::io::read(&shared("realworld/bunny.obj"), None).expect("bunny reads");
    let mut rng = SplitMix(3);
    let t = d
        .triangles
        .iter()
        .copied()
        .filter(|_| rng.below(80) != 0)
        .collect();
    (d.positions, t)
}

#[test]
fn repair_with_filling_is_idempotent() {
    let (p, t) = holed_bunny();
    let o = RepairOptions {
        fill_holes: Some(HoleOptions {
            fair: true,
            ..HoleOptions::default()
        }),
        remove_self_intersections: Some(4),
        ..RepairOptions::default()
    };
    let once = repair(&p, &t, &o).expect("repairable");
    assert_eq!(closed_surface(&once), (2, 1), "{}", once.report);
    let twice = repair(&once.positions, &once.triangles, &o).expect("repairable");
    assert!(twice.report.is_clean(), "{}", twice.report);
    assert_eq!(
        (twice.positions, twice.triangles),
        (once.positions, once.triangles)
    );
}

fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("halfmesh-holes-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn halfmesh(args: &[&std::ffi::OsStr]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_halfmesh"))
        .args(args)
        .output()
        .expect("runs")
}

/// Runs the binary, which must succeed, and returns its stdout.
fn succeeds(args: &[&std::ffi::OsStr]) -> String {
    let o = halfmesh(args);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(0), "{args:?}: {err}");
    String::from_utf8_lossy(&o.stdout).into_owned()
}

fn write_mesh(path: &std::path::Path, (positions, triangles): Arrays) {
    let data = halfmesh::io::MeshData {
        positions,
        triangle_tags: vec![0; triangles.len()],
        triangles,
        ..Default::default()
    };
    halfmesh::io::write(path, &data, None).expect("writes");
}

#[test]
fn cli_fill_holes_check_self_intersections_and_usage() {
    let dir = scratch("cli");
    let input = dir.join("holed.obj");
    write_mesh(&input, holed_bunny());
    let out = dir.join("closed.obj");
    let (i, o) = (input.as_os_str(), out.as_os_str());
    let check = |path: &std::path::Path| {
        halfmesh(&[
            "check".as_ref(),
            "--self-intersections".as_ref(),
            path.as_os_str(),
        ])
    };
    let text = succeeds(&[
        "--json".as_ref(),
        "repair".as_ref(),
        i,
        o,
        "--fill-holes".as_ref(),
        "--fair".as_ref(),
    ]);
    let j: serde_json::Value = serde_json::from_str(&text).expect("json");
    assert_eq!(j["result"]["boundary_loops"], 0);
    assert!(j["repair"]["holes"]["filled"].as_u64().unwrap() > 0);
    assert!(
        succeeds(&["check".as_ref(), "--self-intersections".as_ref(), o])
            .contains("no self-intersection")
    );
    // A limit below every hole: nothing filled.
    let text = succeeds(&[
        "--json".as_ref(),
        "repair".as_ref(),
        i,
        o,
        "--max-hole-edges".as_ref(),
        "2".as_ref(),
    ]);
    let j: serde_json::Value = serde_json::from_str(&text).expect("json");
    assert_eq!(j["repair"]["holes"]["filled"], 0);
    assert!(j["result"]["boundary_loops"].as_u64().unwrap() > 0);
    // A dented sphere fails the check with exit 1 and names a pair; repair fixes it.
    let (mut p, t) = icosphere_arrays(2);
    p[0] = p[0].map(|x| -1.3 * x);
    let dented = dir.join("dented.obj");
    write_mesh(&dented, (p, t));
    let failed = check(&dented);
    assert_eq!(failed.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&failed.stderr).contains("intersect"));
    let fixed = dir.join("fixed.obj");
    succeeds(&[
        "repair".as_ref(),
        dented.as_os_str(),
        fixed.as_os_str(),
        "--remove-self-intersections".as_ref(),
    ]);
    assert_eq!(check(&fixed).status.code(), Some(0));
    // A bad value is a usage error.
    let bad = halfmesh(&[
        "repair".as_ref(),
        i,
        o,
        "--max-hole-edges".as_ref(),
        "many".as_ref(),
    ]);
    assert_eq!(bad.status.code(), Some(2));
    let _ = std::fs::remove_dir_all(&dir);
}
