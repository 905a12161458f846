//! Bytes → a test mesh and a sequence of flips, splits and collapses (with
//! fuzzed handles and points, stale ones included). After every edit the
//! invariant checker must pass; a refused edit must leave the mesh unchanged.
//! An interpolated attribute holding each vertex's position rides along and
//! must stay equal to it wherever the edit's point lies on the edited edge.
#![no_main]

#[path = "../../tests/common/shapes.rs"]
mod shapes;

use halfmesh::mesh::{Rule, VertexAttr};
use halfmesh::{CollapseError, EdgeId, FlipError, HalfedgeId, Mesh, Point, SplitError};
use libfuzzer_sys::fuzz_target;

/// Points the fuzzer can steer: along an edge, or anywhere (non-finite too).
trait FuzzPoint: Point {
    fn lerp(a: Self, b: Self, t: f64) -> Self;
    fn from_bytes(x: u8, y: u8) -> Self;
}

impl FuzzPoint for [f64; 2] {
    fn lerp(a: Self, b: Self, t: f64) -> Self {
        [a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])]
    }
    fn from_bytes(x: u8, y: u8) -> Self {
        [coord(x), coord(y)]
    }
}

impl FuzzPoint for [f64; 3] {
    fn lerp(a: Self, b: Self, t: f64) -> Self {
        [0, 1, 2].map(|k| a[k] + t * (b[k] - a[k]))
    }
    fn from_bytes(x: u8, y: u8) -> Self {
        [coord(x), coord(y), coord(x ^ y)]
    }
}

fn coord(b: u8) -> f64 {
    match b {
        255 => f64::NAN,
        254 => f64::INFINITY,
        _ => b as f64 / 16.0 - 4.0,
    }
}

/// The point of an edit: default (`None`), on the segment `a`–`b`, or free.
fn point<P: FuzzPoint>(a: P, b: P, sel: u8, x: u8, y: u8) -> Option<P> {
    match sel % 4 {
        0 => None,
        1 => Some(P::midpoint(a, b)),
        2 => Some(P::lerp(a, b, x as f64 / 255.0)),
        _ => Some(P::from_bytes(x, y)),
    }
}

fn run<P: FuzzPoint>(mut m: Mesh<P>, ops: &[u8]) {
    m.check().expect("test meshes start valid");
    let chi = m.euler_characteristic();
    let loops = m.boundary_loops().len();
    let pos: VertexAttr<[f64; 3]> = m
        .add_vertex_attribute("pos", [f64::NAN; 3], Rule::interpolate())
        .expect("a fresh mesh has no attributes");
    let rows: Vec<[f64; 3]> = m.to_indexed().positions.iter().map(|p| p.to_3d()).collect();
    m.set_attr_rows(pos, &rows).expect("one row per vertex");
    // Every handle ever picked, so later edits can aim at deleted elements.
    let mut seen: Vec<HalfedgeId> = Vec::new();
    for op in ops.chunks_exact(5) {
        let n = m.n_halfedges();
        if n == 0 {
            break;
        }
        let i = u16::from_le_bytes([op[1], op[2]]) as usize;
        let h = if op[0] & 0x80 != 0 && !seen.is_empty() {
            seen[i % seen.len()]
        } else {
            let h = m.halfedges().nth(i % n).expect("i % n < n");
            seen.push(h);
            h
        };
        let e: EdgeId = h.edge();
        let live = m.contains_halfedge(h);
        let before = m.to_indexed();
        let ends = m.origin(h).zip(m.tip(h));
        let pts = ends.and_then(|(u, v)| m.position(u).zip(m.position(v)));
        let rows_before = m.attr_rows(pos).expect("live column");
        // The vertex an edit made or moved, and whether its point was on the edge.
        let mut edited = None;
        let on_edge = op[3] % 4 != 3;
        let ok = match op[0] % 3 {
            0 => {
                let dry = m.can_flip(e);
                let r = m.flip(e);
                assert_eq!(r, dry, "dry run disagrees");
                if !live {
                    assert_eq!(r, Err(FlipError::Stale));
                }
                r.is_ok()
            }
            1 => {
                let at = pts.and_then(|(a, b)| point(a, b, op[3], op[4], op[3] ^ op[4]));
                let dry = m.can_split(e, at);
                let r = m.split(e, at);
                assert_eq!(r.map(|_| ()), dry, "dry run disagrees");
                if !live {
                    assert_eq!(r, Err(SplitError::Stale));
                }
                if let (Ok(v), Some(p)) = (r, at) {
                    assert_eq!(m.position(v), Some(p));
                }
                edited = r.ok();
                r.is_ok()
            }
            _ => {
                let at = pts.and_then(|(a, b)| point(a, b, op[3], op[4], op[3] ^ op[4]));
                let dry = m.can_collapse(h, at);
                let r = m.collapse(h, at);
                assert_eq!(r.map(|_| ()), dry, "dry run disagrees");
                if !live {
                    assert_eq!(r, Err(CollapseError::Stale));
                }
                if let Ok(v) = r {
                    let (u, t) = ends.expect("live");
                    assert_eq!(v, t);
                    assert!(!m.contains_vertex(u));
                }
                edited = r.ok();
                r.is_ok()
            }
        };
        if ok {
            if let Err(err) = m.check() {
                panic!("invariant broken by op {op:?}: {err}");
            }
            // Flip, split and collapse all keep V - E + F and the boundary loops.
            assert_eq!(m.euler_characteristic(), chi);
            assert_eq!(m.boundary_loops().len(), loops);
            if let Some(v) = edited {
                let p = m.position(v).expect("live").to_3d();
                if on_edge {
                    let a = m.attr(pos, v).expect("live");
                    for k in 0..3 {
                        assert!((a[k] - p[k]).abs() <= 1e-9, "interpolated {a:?} at {p:?}");
                    }
                } else {
                    // Off the edge the projection's value is not the point's.
                    m.set_attr(pos, v, p);
                }
            }
        } else {
            assert!(m.to_indexed() == before, "a refused edit changed the mesh");
            let rows = m.attr_rows(pos).expect("live column");
            assert!(
                rows.iter()
                    .flatten()
                    .map(|x| x.to_bits())
                    .eq(rows_before.iter().flatten().map(|x| x.to_bits())),
                "a refused edit changed an attribute"
            );
        }
    }
}

fuzz_target!(|data: &[u8]| {
    let Some((&choice, rest)) = data.split_first() else {
        return;
    };
    let Some((&size, ops)) = rest.split_first() else {
        return;
    };
    let s = size as u32;
    match choice % 5 {
        0 => run(shapes::grid2(2 + s % 6), ops),
        1 => run(shapes::grid3(2 + s % 6), ops),
        2 => run(shapes::icosphere(s % 2), ops),
        3 => run(
            shapes::holed_icosphere(s % 2, 1 + (s as usize / 2) % 4, s as u64),
            ops,
        ),
        // Five or more vertices per ring: with three, a ring-2 annulus has flat faces.
        _ => run(shapes::annulus(5 + s % 8, 2 + (s / 8) % 3), ops),
    }
});
