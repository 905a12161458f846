//! Throughput of construction, traversal, checking and the local edits on an
//! n×n grid, with the peers' figures (same protocol, same machine) beside ours.
//!
//! ```text
//! cargo run --release --example ops_bench -- --grid 708 --ops 200000 --reps 3
//! ```
//!
//! The grid has vertex (i, j) at (i, j) and per cell the faces (v00, v10, v11)
//! and (v00, v11, v01), v00 = j·n + i. The operation list is drawn with
//! SplitMix64 seeded 42: per op f = next % F, k = next % 3, and the vertex pair
//! (a, b) = (corner k, corner k+1) of face f of the *initial* grid. Each timed
//! op finds the half-edge a→b (not found if absent, which covers a removed a or
//! b), then flips its edge, splits it at the midpoint, or collapses a into b.
//! The pairs are turned into vertex handles before timing (the peers' handles
//! are plain indices, so they have no such lookup).
//! Every repetition starts from a fresh clone (not timed); medians are printed,
//! with the best repetition beside them (the peers report best of 5).
//! Beside ours, the same traversal, flips, splits and collapses run on plain
//! arrays in the peers' layout (16-byte half-edge records, no handles) with
//! pmp-library's algorithms (its collapse test and edit included), each baseline
//! repetition right after one of ours, with the same counts (asserted): the
//! machine's speed changes by up to 2× within a minute, and our ratio to these
//! baselines much less.
//! With `--reserve`, each copy first gets `Mesh::reserve` for the ops (not
//! timed), so the splits' figure leaves out the growth of the arrays.
//! Variants: the grid as a surface mesh (z = 0, topological rules only — the
//! peers' setting) and as a planar mesh (exact-predicate validity on top).

use halfmesh::{Mesh, Point, VertexId};
use std::hint::black_box;
use std::time::{Duration, Instant};

struct Args {
    grid: u32,
    ops: usize,
    reps: usize,
    reserve: bool,
}

fn parse_args() -> Result<Args, String> {
    let mut a = Args {
        grid: 708,
        ops: 200_000,
        reps: 3,
        reserve: false,
    };
    let mut it = std::env::args().skip(1);
    while let Some(flag) = it.next() {
        let mut value = |name: &str| {
            it.next()
                .ok_or_else(|| format!("{name} needs a value"))
                .and_then(|v| v.parse::<usize>().map_err(|e| format!("{name} {v}: {e}")))
        };
        match flag.as_str() {
            "--grid" => a.grid = value("--grid")? as u32,
            "--ops" => a.ops = value("--ops")?,
            "--reps" => a.reps = value("--reps")?.max(1),
            "--reserve" => a.reserve = true,
            "-h" | "--help" => {
                return Err("usage: ops_bench [--grid N] [--ops K] [--reps R] [--reserve]".into());
            }
            other => return Err(format!("unknown argument {other} (try --help)")),
        }
    }
    if a.grid < 2 {
        return Err("--grid must be at least 2".into());
    }
    Ok(a)
}

/// SplitMix64, as specified by the benchmark protocol.
struct SplitMix(u64);

impl SplitMix {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
}

fn grid(n: u32) -> (Vec<[f64; 2]>, Vec<[u32; 3]>) {
    let mut p = Vec::with_capacity((n * n) as usize);
    for j in 0..n {
        for i in 0..n {
            p.push([i as f64, j as f64]);
        }
    }
    let mut f = Vec::with_capacity(2 * ((n - 1) * (n - 1)) as usize);
    for j in 0..n - 1 {
        for i in 0..n - 1 {
            let v00 = j * n + i;
            let (v10, v01, v11) = (v00 + 1, v00 + n, v00 + n + 1);
            f.push([v00, v10, v11]);
            f.push([v00, v11, v01]);
        }
    }
    (p, f)
}

fn draw_ops(faces: &[[u32; 3]], n: usize) -> Vec<(u32, u32)> {
    let mut rng = SplitMix(42);
    (0..n)
        .map(|_| {
            let f = (rng.next() % faces.len() as u64) as usize;
            let k = (rng.next() % 3) as usize;
            (faces[f][k], faces[f][(k + 1) % 3])
        })
        .collect()
}

/// Median and best (shortest) of the repetitions' times.
fn median(mut t: Vec<Duration>) -> (Duration, Duration) {
    t.sort();
    (t[t.len() / 2], t[0])
}

#[derive(Clone, Copy, Default, PartialEq, Eq, Debug)]
struct Counts {
    done: usize,
    not_found: usize,
    rejected: usize,
}

#[derive(Clone, Copy)]
enum Op {
    Flip,
    Split,
    Collapse,
}

/// One timed pass of `op` over the list on `m`. The list names vertices by
/// handle (converted before timing, as the peers' handles are their indices).
fn run_op<P: Point>(m: &mut Mesh<P>, ops: &[(VertexId, VertexId)], op: Op) -> Counts {
    let mut c = Counts::default();
    for &(a, b) in ops {
        let Some(h) = m.find_halfedge(a, b) else {
            c.not_found += 1;
            continue;
        };
        let ok = match op {
            Op::Flip => m.flip(h.edge()).is_ok(),
            Op::Split => m.split(h.edge(), None).is_ok(),
            Op::Collapse => m.collapse(h, None).is_ok(),
        };
        if ok {
            c.done += 1;
        } else {
            c.rejected += 1;
        }
    }
    c
}

/// Visits every vertex's neighbours; returns the visit count and the number
/// of neighbours equal to their centre (0, read so the loop is not elided).
/// Its own function, as a user's traversal would be, so the loop is compiled
/// alone rather than inlined into the benchmark driver.
#[inline(never)]
fn one_ring<P: Point>(m: &Mesh<P>) -> (usize, usize) {
    let mut n = 0usize;
    let mut selfloops = 0usize;
    for v in m.vertices() {
        for w in m.neighbors(v) {
            n += 1;
            selfloops += usize::from(w == v);
        }
    }
    (n, selfloops)
}

/// One measured line: our rate and the peers' (pmp-library, OpenMesh, tri-mesh).
struct Line {
    name: &'static str,
    unit: &'static str,
    /// Items per second at the median time.
    rate: f64,
    /// Items per second at the best time (the peers' figures are best of 5).
    best: f64,
    peers: Option<[f64; 3]>,
    note: String,
}

struct Variant {
    title: &'static str,
    /// Topological rules only, as the baselines (their counts match ours).
    topological: bool,
    lines: Vec<Line>,
    counts: [Counts; 3],
    mem_per_face: f64,
    mem_after_collapse: f64,
    mem_compacted: f64,
}

fn measure<P: Point>(
    title: &'static str,
    pos: &[P],
    faces: &[[u32; 3]],
    ops: &[(u32, u32)],
    reps: usize,
    reserve: bool,
) -> Variant {
    let nf = faces.len() as f64;
    let mut lines = Vec::new();

    let mut t = Vec::new();
    let mut mesh = None;
    for _ in 0..reps {
        let s = Instant::now();
        let m = Mesh::<P>::from_indexed(pos, faces).expect("the grid is valid");
        t.push(s.elapsed());
        mesh = Some(m);
    }
    let base = mesh.expect("reps >= 1");
    lines.push(Line {
        name: "construction",
        unit: "faces/s",
        rate: nf / median(t.clone()).0.as_secs_f64(),
        best: nf / median(t).1.as_secs_f64(),
        peers: Some([8.9e6, 4.8e6, 2.6e6]),
        note: String::new(),
    });
    let vids: Vec<VertexId> = base.vertices().collect();
    let ops: Vec<(VertexId, VertexId)> = ops
        .iter()
        .map(|&(a, b)| (vids[a as usize], vids[b as usize]))
        .collect();

    let mut t = Vec::new();
    let mut visits = 0usize;
    for _ in 0..reps {
        let s = Instant::now();
        let (n, selfloops) = one_ring(&base);
        t.push(s.elapsed());
        assert_eq!(black_box(selfloops), 0);
        visits = n;
    }
    lines.push(Line {
        name: "one-ring traversal",
        unit: "visits/s",
        rate: visits as f64 / median(t.clone()).0.as_secs_f64(),
        best: visits as f64 / median(t).1.as_secs_f64(),
        peers: Some([663e6, 471e6, 30e6]),
        note: format!("{visits} half-edge visits (neighbour read)"),
    });

    // Same-moment machine baselines: the same traversal over plain arrays,
    // outside halfmesh. `FlatRing::traverse` reads u32 `prev` and tip arrays;
    // `traverse_records` reads 16-byte records (face, tip, next, prev per
    // half-edge), the layout pmp-library and OpenMesh keep. Their rates show
    // how loaded the machine is at this moment, and our ratio to the records
    // baseline compares layouts independently of it.
    let flat = FlatRing::of(&base);
    for (name, records) in [
        ("one-ring, flat u32 baseline", false),
        ("one-ring, 16-byte records baseline", true),
    ] {
        let mut t = Vec::new();
        for _ in 0..reps {
            let s = Instant::now();
            let n = if records {
                flat.traverse_records()
            } else {
                flat.traverse()
            };
            t.push(s.elapsed());
            assert_eq!(black_box(n), visits);
        }
        lines.push(Line {
            name,
            unit: "visits/s",
            rate: visits as f64 / median(t.clone()).0.as_secs_f64(),
            best: visits as f64 / median(t).1.as_secs_f64(),
            peers: Some([663e6, 471e6, 30e6]),
            note: "not halfmesh: plain arrays, same run".into(),
        });
    }

    let mut t = Vec::new();
    for _ in 0..reps {
        let s = Instant::now();
        let r = base.check();
        t.push(s.elapsed());
        r.expect("the grid passes check()");
    }
    // tri-mesh's validity check: 7.7 s at 7,200 faces (and quadratic).
    lines.push(Line {
        name: "check()",
        unit: "faces/s",
        rate: nf / median(t.clone()).0.as_secs_f64(),
        best: nf / median(t).1.as_secs_f64(),
        peers: Some([f64::NAN, f64::NAN, 7200.0 / 7.7]),
        note: "target > 30M faces/s".into(),
    });

    // Beside the topological variant, the same edits also run on plain
    // 16-byte records (`FlatRing::flips`, `::splits`, `::collapses`: the
    // peers' layout and algorithm, no handles), one baseline repetition right
    // after each of ours, so both see the machine at the same moment. Their
    // counts (and, for collapses, the faces left) must equal ours.
    let topological = P::default().as_planar().is_none();
    let dops: Vec<(u32, u32)> = ops
        .iter()
        .map(|(a, b)| (flat.vrank[a], flat.vrank[b]))
        .collect();
    let mut counts = [Counts::default(); 3];
    let mut collapsed = None;
    let mut baseline_lines = Vec::new();
    for (i, (op, name, peers)) in [
        (Op::Flip, "flips", [3.8e6, 1.5e6, 0.77e6]),
        (Op::Split, "splits", [1.6e6, 1.0e6, 0.68e6]),
        (Op::Collapse, "collapses", [1.1e6, 0.38e6, 0.26e6]),
    ]
    .into_iter()
    .enumerate()
    {
        let baseline = match op {
            Op::Flip if topological => Some("flips, 16-byte records baseline"),
            Op::Split if topological => Some("splits, 16-byte records baseline"),
            Op::Collapse if topological => Some("collapses, 16-byte records baseline"),
            _ => None,
        };
        let (mut t, mut tb) = (Vec::new(), Vec::new());
        for _ in 0..reps {
            let mut m = base.clone();
            if reserve {
                // A split adds at most 1 vertex, 3 edges and 2 faces.
                m.reserve(ops.len(), 3 * ops.len(), 2 * ops.len());
            }
            let s = Instant::now();
            let c = run_op(&mut m, &ops, op);
            t.push(s.elapsed());
            m.check().expect("edits keep the mesh valid");
            counts[i] = c;
            let faces_left = m.n_faces();
            if let Op::Collapse = op {
                collapsed = Some(m);
            }
            if baseline.is_some() {
                let (time, k) = match op {
                    Op::Flip => flat.flips(&dops),
                    Op::Split => flat.splits(&dops, reserve),
                    Op::Collapse => {
                        let (time, k, faces) = flat.collapses(&dops);
                        assert_eq!(faces, faces_left, "the baseline removes what we remove");
                        (time, k)
                    }
                };
                tb.push(time);
                assert_eq!(k, c, "the baseline edits what we edit");
            }
        }
        let c = counts[i];
        lines.push(Line {
            name,
            unit: "done/s",
            rate: c.done as f64 / median(t.clone()).0.as_secs_f64(),
            best: c.done as f64 / median(t).1.as_secs_f64(),
            peers: Some(peers),
            note: format!(
                "done {} / not found {} / rejected {}",
                c.done, c.not_found, c.rejected
            ),
        });
        if let Some(name) = baseline {
            baseline_lines.push(Line {
                name,
                unit: "done/s",
                rate: c.done as f64 / median(tb.clone()).0.as_secs_f64(),
                best: c.done as f64 / median(tb).1.as_secs_f64(),
                peers: Some(peers),
                note: "not halfmesh: the peers' layout and edit on plain arrays, no handles, interleaved with ours".into(),
            });
        }
    }
    lines.extend(baseline_lines);

    let collapsed = collapsed.expect("reps >= 1");
    let mut t = Vec::new();
    let mut compact = None;
    for _ in 0..reps {
        let s = Instant::now();
        let c = collapsed.compacted().expect("finite positions");
        t.push(s.elapsed());
        compact = Some(c);
    }
    let compact = compact.expect("reps >= 1");
    compact.check().expect("compaction keeps the mesh valid");
    let (tc, tb) = median(t);
    lines.push(Line {
        name: "compaction",
        unit: "faces/s",
        rate: compact.n_faces() as f64 / tc.as_secs_f64(),
        best: compact.n_faces() as f64 / tb.as_secs_f64(),
        peers: None,
        note: format!(
            "{} faces in {:.1} ms after the collapses",
            compact.n_faces(),
            tc.as_secs_f64() * 1e3
        ),
    });

    Variant {
        title,
        topological,
        lines,
        counts,
        mem_per_face: base.memory_bytes() as f64 / base.n_faces() as f64,
        mem_after_collapse: collapsed.memory_bytes() as f64 / collapsed.n_faces() as f64,
        mem_compacted: compact.memory_bytes() as f64 / compact.n_faces() as f64,
    }
}

/// "None" in a baseline link.
const NIL: u32 = u32::MAX;
/// The fields of a baseline half-edge record `[face, tip, next, prev]`.
const FACE: usize = 0;
const TO: usize = 1;
const NEXT: usize = 2;
const PREV: usize = 3;

/// The first outgoing half-edge from `s` (none when `s` is [`NIL`]) that
/// `hit` accepts, turning around its origin as pmp-library does: by `next`
/// of the twin.
#[inline(always)]
fn flat_search(rec: &[[u32; 4]], s: u32, hit: impl Fn(u32) -> bool) -> Option<u32> {
    if s == NIL {
        return None;
    }
    let mut h = s;
    loop {
        if hit(h) {
            return Some(h);
        }
        h = rec[(h ^ 1) as usize][NEXT];
        if h == s {
            return None;
        }
    }
}

/// The baseline's half-edge a→b, as pmp-library's `find_halfedge`.
fn flat_find(rec: &[[u32; 4]], out: &[u32], a: u32, b: u32) -> Option<u32> {
    flat_search(rec, out[a as usize], |h| rec[h as usize][TO] == b)
}

/// Links baseline half-edge `p` to `q` (`next` and `prev`) and puts `p` in face `f`.
fn flat_link(rec: &mut [[u32; 4]], p: u32, q: u32, f: u32) {
    rec[p as usize][NEXT] = q;
    rec[q as usize][PREV] = p;
    rec[p as usize][FACE] = f;
}

/// After a baseline's edits (untimed): `prev` inverts `next`, every link's
/// tip is the origin of the next one, and every face is a 3-cycle naming it.
/// Edges and faces flagged in `dead_e` / `dead_f` (empty: none) are skipped.
fn assert_links(rec: &[[u32; 4]], face_he: &[u32], dead_e: &[bool], dead_f: &[bool]) {
    for (h, r) in rec.iter().enumerate() {
        if dead_e.get(h / 2) == Some(&true) {
            continue;
        }
        assert_eq!(rec[r[NEXT] as usize][PREV] as usize, h, "next/prev");
        assert_eq!(r[TO], rec[r[NEXT] as usize ^ 1][TO], "tip = next's origin");
    }
    for (f, &h) in face_he.iter().enumerate() {
        if dead_f.get(f) == Some(&true) {
            continue;
        }
        let mut g = h;
        for _ in 0..3 {
            assert_eq!(rec[g as usize][FACE] as usize, f, "face cycle");
            g = rec[g as usize][NEXT];
        }
        assert_eq!(g, h, "faces are triangles");
    }
}

/// Half-edge links as plain arrays: half-edge `2e + side` of the `e`-th edge.
struct FlatRing {
    out: Vec<u32>,
    prev: Vec<u32>,
    tip: Vec<u32>,
    /// `[face, tip, next, prev]` per half-edge.
    records: Vec<[u32; 4]>,
    /// One half-edge per face.
    face_he: Vec<u32>,
    /// Vertex positions, in 3D.
    pos: Vec<[f64; 3]>,
    /// Dense index of every vertex handle.
    vrank: std::collections::HashMap<VertexId, u32>,
}

impl FlatRing {
    fn of<P: Point>(m: &Mesh<P>) -> Self {
        use std::collections::HashMap;
        let erank: HashMap<_, u32> = m.edges().zip(0..).collect();
        let vrank: HashMap<_, u32> = m.vertices().zip(0..).collect();
        let frank: HashMap<_, u32> = m.faces().zip(0..).collect();
        let dense = |h: halfmesh::HalfedgeId| 2 * erank[&h.edge()] + u32::from(h.side());
        let mut prev = vec![0; 2 * m.n_edges()];
        let mut tip = vec![0; 2 * m.n_edges()];
        let mut records = vec![[0; 4]; 2 * m.n_edges()];
        for h in m.halfedges() {
            let i = dense(h) as usize;
            prev[i] = dense(m.prev(h).expect("live"));
            tip[i] = vrank[&m.tip(h).expect("live")];
            let next = dense(m.next(h).expect("live"));
            records[i] = [
                m.face(h).map_or(u32::MAX, |f| frank[&f]),
                tip[i],
                next,
                prev[i],
            ];
        }
        let out = m
            .vertices()
            .map(|v| m.vertex_halfedge(v).map_or(u32::MAX, dense))
            .collect();
        let face_he = m
            .faces()
            .map(|f| dense(m.face_halfedge(f).expect("live")))
            .collect();
        let pos = m
            .vertices()
            .map(|v| m.position(v).expect("live").to_3d())
            .collect();
        FlatRing {
            out,
            prev,
            tip,
            records,
            face_he,
            pos,
            vrank,
        }
    }

    /// Visits every vertex's neighbours counter-clockwise; returns the visit
    /// count. `link(h)` gives the tip and `prev` of half-edge `h`.
    #[inline(always)]
    fn sweep(&self, link: impl Fn(u32) -> (u32, u32)) -> usize {
        let mut n = 0;
        let mut selfloops = 0;
        for (v, &s) in self.out.iter().enumerate() {
            if s == u32::MAX {
                continue;
            }
            let mut h = s;
            loop {
                let (tip, prev) = link(h);
                n += 1;
                selfloops += usize::from(tip as usize == v);
                h = prev ^ 1;
                if h == s {
                    break;
                }
            }
        }
        assert_eq!(black_box(selfloops), 0);
        n
    }

    /// The sweep over the u32 arrays.
    #[inline(never)]
    fn traverse(&self) -> usize {
        self.sweep(|h| (self.tip[h as usize], self.prev[h as usize]))
    }

    /// The flips of `ops` (dense vertex pairs) on a copy of the records, as
    /// pmp-library does them: find a→b by turning around a, refuse a boundary
    /// edge or an existing opposite diagonal, flip. No handles, no versions.
    fn flips(&self, ops: &[(u32, u32)]) -> (Duration, Counts) {
        let (mut out, mut rec, mut fhe) =
            (self.out.clone(), self.records.clone(), self.face_he.clone());
        let mut c = Counts::default();
        let start = Instant::now();
        for &(a, b) in ops {
            let Some(h) = flat_find(&rec, &out, a, b) else {
                c.not_found += 1;
                continue;
            };
            let t = h ^ 1;
            let (x, y) = (rec[h as usize], rec[t as usize]);
            let (hn, hp, tn, tp) = (x[NEXT], x[PREV], y[NEXT], y[PREV]);
            let (f0, f1) = (x[FACE], y[FACE]);
            let (cv, dv) = (rec[hn as usize][TO], rec[tn as usize][TO]);
            if f0 == NIL || f1 == NIL || cv == dv || flat_find(&rec, &out, cv, dv).is_some() {
                c.rejected += 1;
                continue;
            }
            // h: a→b becomes d→c in (hp, tn, h); t: b→a becomes c→d in (tp, hn, t).
            rec[h as usize][TO] = cv;
            rec[t as usize][TO] = dv;
            for (p, q, f) in [
                (hp, tn, f0),
                (tn, h, f0),
                (h, hp, f0),
                (tp, hn, f1),
                (hn, t, f1),
                (t, tp, f1),
            ] {
                flat_link(&mut rec, p, q, f);
            }
            fhe[f0 as usize] = h;
            fhe[f1 as usize] = t;
            if out[a as usize] == h {
                out[a as usize] = tn;
            }
            if out[b as usize] == t {
                out[b as usize] = hn;
            }
            c.done += 1;
        }
        let time = start.elapsed();
        assert_links(&rec, &fhe, &[], &[]);
        (time, c)
    }

    /// The midpoint splits of `ops` on a copy of the arrays, as pmp-library
    /// does them: find a→b, then cut the edge and each face beside it, the
    /// arrays growing by `push` as a `std::vector` does. The edge is split
    /// from its side-0 half-edge, as ours is. With `reserve`, the arrays get
    /// room for the ops first (untimed), as ours do under `--reserve`.
    fn splits(&self, ops: &[(u32, u32)], reserve: bool) -> (Duration, Counts) {
        let (mut out, mut rec, mut fhe, mut pos) = (
            self.out.clone(),
            self.records.clone(),
            self.face_he.clone(),
            self.pos.clone(),
        );
        if reserve {
            let n = ops.len();
            out.reserve(n);
            pos.reserve(n);
            rec.reserve(6 * n);
            fhe.reserve(2 * n);
        }
        let mut c = Counts::default();
        let start = Instant::now();
        for &(a, b) in ops {
            let Some(h) = flat_find(&rec, &out, a, b).map(|h| h & !1) else {
                c.not_found += 1;
                continue;
            };
            let t = h ^ 1;
            let (ha, hb) = (rec[t as usize][TO], rec[h as usize][TO]);
            let (pa, pb) = (pos[ha as usize], pos[hb as usize]);
            let m = out.len() as u32;
            pos.push([0, 1, 2].map(|k| 0.5 * (pa[k] + pb[k])));
            out.push(NIL);
            let new_edge = |rec: &mut Vec<[u32; 4]>| {
                let e = rec.len() as u32;
                rec.push([NIL; 4]);
                rec.push([NIL; 4]);
                e
            };
            // h: a→m, t: m→a, h2: m→b, t2: b→m.
            let h2 = new_edge(&mut rec);
            let t2 = h2 + 1;
            rec[h as usize][TO] = m;
            rec[h2 as usize][TO] = hb;
            rec[t2 as usize][TO] = m;
            if out[hb as usize] == t {
                out[hb as usize] = t2;
            }
            let x = rec[h as usize];
            if x[FACE] != NIL {
                let (f, hn, hp) = (x[FACE], x[NEXT], x[PREV]);
                let cv = rec[hn as usize][TO];
                let y = new_edge(&mut rec); // m→c, and z = c→m
                let z = y + 1;
                rec[y as usize][TO] = cv;
                rec[z as usize][TO] = m;
                let g = fhe.len() as u32;
                fhe.push(h2);
                for (p, q) in [(h, y), (y, hp), (hp, h)] {
                    flat_link(&mut rec, p, q, f);
                }
                for (p, q) in [(h2, hn), (hn, z), (z, h2)] {
                    flat_link(&mut rec, p, q, g);
                }
                fhe[f as usize] = h;
            } else {
                let n = x[NEXT];
                flat_link(&mut rec, h, h2, NIL);
                flat_link(&mut rec, h2, n, NIL);
            }
            let y = rec[t as usize];
            if y[FACE] != NIL {
                let (f, tn, tp) = (y[FACE], y[NEXT], y[PREV]);
                let dv = rec[tn as usize][TO];
                let w = new_edge(&mut rec); // m→d, and z = d→m
                let z = w + 1;
                rec[w as usize][TO] = dv;
                rec[z as usize][TO] = m;
                let g = fhe.len() as u32;
                fhe.push(t2);
                for (p, q) in [(t, tn), (tn, z), (z, t)] {
                    flat_link(&mut rec, p, q, f);
                }
                for (p, q) in [(t2, w), (w, tp), (tp, t2)] {
                    flat_link(&mut rec, p, q, g);
                }
                fhe[f as usize] = t;
            } else {
                let p = y[PREV];
                flat_link(&mut rec, p, t2, NIL);
                flat_link(&mut rec, t2, t, NIL);
            }
            out[m as usize] = if rec[t as usize][FACE] == NIL { t } else { h2 };
            c.done += 1;
        }
        let time = start.elapsed();
        black_box(&pos);
        assert_links(&rec, &fhe, &[], &[]);
        (time, c)
    }

    /// The collapses of `ops` (a into b) on a copy of the arrays, as
    /// pmp-library does them: skip a removed end, find a→b, `is_collapse_ok`,
    /// `collapse`. Deletion only sets flags, as in pmp.
    fn collapses(&self, ops: &[(u32, u32)]) -> (Duration, Counts, usize) {
        let mut m = FlatCollapse {
            out: self.out.clone(),
            rec: self.records.clone(),
            fhe: self.face_he.clone(),
            vdel: vec![false; self.out.len()],
            edel: vec![false; self.records.len() / 2],
            fdel: vec![false; self.face_he.len()],
        };
        let mut c = Counts::default();
        let start = Instant::now();
        for &(a, b) in ops {
            if m.vdel[a as usize] || m.vdel[b as usize] {
                c.not_found += 1;
                continue;
            }
            let Some(h) = flat_find(&m.rec, &m.out, a, b) else {
                c.not_found += 1;
                continue;
            };
            if !m.collapse_ok(h) {
                c.rejected += 1;
                continue;
            }
            m.collapse(h);
            c.done += 1;
        }
        let time = start.elapsed();
        assert_links(&m.rec, &m.fhe, &m.edel, &m.fdel);
        let faces = m.fdel.iter().filter(|&&d| !d).count();
        (time, c, faces)
    }

    /// The sweep over the 16-byte records.
    #[inline(never)]
    fn traverse_records(&self) -> usize {
        self.sweep(|h| {
            let r = &self.records[h as usize];
            (r[1], r[3])
        })
    }
}

/// The collapse baseline's mesh: pmp-library's arrays (16-byte half-edge
/// records, an outgoing half-edge per vertex, a half-edge per face) and its
/// deletion flags, with its collapse test and edit.
struct FlatCollapse {
    out: Vec<u32>,
    rec: Vec<[u32; 4]>,
    fhe: Vec<u32>,
    vdel: Vec<bool>,
    edel: Vec<bool>,
    fdel: Vec<bool>,
}

impl FlatCollapse {
    fn next(&self, h: u32) -> u32 {
        self.rec[h as usize][NEXT]
    }
    fn prev(&self, h: u32) -> u32 {
        self.rec[h as usize][PREV]
    }
    fn to(&self, h: u32) -> u32 {
        self.rec[h as usize][TO]
    }
    fn is_boundary(&self, h: u32) -> bool {
        self.rec[h as usize][FACE] == NIL
    }
    /// A vertex is on the boundary when its outgoing half-edge is (or it has none).
    fn is_boundary_vertex(&self, v: u32) -> bool {
        let h = self.out[v as usize];
        h == NIL || self.is_boundary(h)
    }
    fn set_next(&mut self, h: u32, n: u32) {
        self.rec[h as usize][NEXT] = n;
        self.rec[n as usize][PREV] = h;
    }
    /// Makes a boundary vertex store a boundary half-edge (a walk around it).
    fn adjust_outgoing(&mut self, v: u32) {
        if let Some(h) = flat_search(&self.rec, self.out[v as usize], |h| self.is_boundary(h)) {
            self.out[v as usize] = h;
        }
    }

    /// pmp's `is_collapse_ok` for half-edge `h` = v0→v1.
    fn collapse_ok(&self, h: u32) -> bool {
        let o = h ^ 1;
        let (v0, v1) = (self.to(o), self.to(h));
        let (mut vl, mut vr) = (NIL, NIL);
        // An ear (both other edges of the face on the boundary) stays.
        for (g, side) in [(h, &mut vl), (o, &mut vr)] {
            if !self.is_boundary(g) {
                let h1 = self.next(g);
                let h2 = self.next(h1);
                *side = self.to(h1);
                if self.is_boundary(h1 ^ 1) && self.is_boundary(h2 ^ 1) {
                    return false;
                }
            }
        }
        if vl == vr {
            return false;
        }
        if self.is_boundary_vertex(v0)
            && self.is_boundary_vertex(v1)
            && !self.is_boundary(h)
            && !self.is_boundary(o)
        {
            return false;
        }
        // No neighbour of v0 but v1, vl and vr may also be one of v1.
        let s = self.out[v0 as usize];
        let mut g = s;
        loop {
            let w = self.to(g);
            if w != v1 && w != vl && w != vr && flat_find(&self.rec, &self.out, w, v1).is_some() {
                return false;
            }
            g = self.prev(g) ^ 1;
            if g == s {
                return true;
            }
        }
    }

    /// pmp's `collapse`: v0 goes, v1 stays; the faces beside the edge, now
    /// two-sided loops, are removed.
    fn collapse(&mut self, h: u32) {
        let h1 = self.prev(h);
        let o1 = self.next(h ^ 1);
        self.remove_edge(h);
        if self.next(self.next(h1)) == h1 {
            self.remove_loop(h1);
        }
        if self.next(self.next(o1)) == o1 {
            self.remove_loop(o1);
        }
    }

    /// pmp's `remove_edge_helper`.
    fn remove_edge(&mut self, h: u32) {
        let o = h ^ 1;
        let (hn, hp, on, op) = (self.next(h), self.prev(h), self.next(o), self.prev(o));
        let (fh, fo) = (self.rec[h as usize][FACE], self.rec[o as usize][FACE]);
        let (vh, vo) = (self.to(h), self.to(o));
        let s = self.out[vo as usize];
        let mut g = s;
        loop {
            self.rec[(g ^ 1) as usize][TO] = vh;
            g = self.prev(g) ^ 1;
            if g == s {
                break;
            }
        }
        self.set_next(hp, hn);
        self.set_next(op, on);
        if fh != NIL {
            self.fhe[fh as usize] = hn;
        }
        if fo != NIL {
            self.fhe[fo as usize] = on;
        }
        if self.out[vh as usize] == o {
            self.out[vh as usize] = hn;
        }
        self.adjust_outgoing(vh);
        self.out[vo as usize] = NIL;
        self.vdel[vo as usize] = true;
        self.edel[(h / 2) as usize] = true;
    }

    /// pmp's `remove_loop_helper`: the two-sided face of `h` goes, and `h`'s
    /// next takes the place of `h`'s twin.
    fn remove_loop(&mut self, h: u32) {
        let h1 = self.next(h);
        let (o0, o1) = (h ^ 1, h1 ^ 1);
        let (v0, v1) = (self.to(h), self.to(h1));
        let (fh, fo) = (self.rec[h as usize][FACE], self.rec[o0 as usize][FACE]);
        let (n, p) = (self.next(o0), self.prev(o0));
        self.set_next(h1, n);
        self.set_next(p, h1);
        self.rec[h1 as usize][FACE] = fo;
        self.out[v0 as usize] = h1;
        self.adjust_outgoing(v0);
        self.out[v1 as usize] = o1;
        self.adjust_outgoing(v1);
        if fo != NIL && self.fhe[fo as usize] == o0 {
            self.fhe[fo as usize] = h1;
        }
        if fh != NIL {
            self.fdel[fh as usize] = true;
        }
        self.edel[(h / 2) as usize] = true;
    }
}

fn si(x: f64) -> String {
    if x.is_nan() {
        "-".into()
    } else if x >= 1e9 {
        format!("{:.2}G", x / 1e9)
    } else if x >= 1e6 {
        format!("{:.2}M", x / 1e6)
    } else if x >= 1e3 {
        format!("{:.1}k", x / 1e3)
    } else {
        format!("{x:.0}")
    }
}

fn ratio(ours: f64, peer: f64) -> String {
    if peer.is_nan() {
        "-".into()
    } else {
        format!("{:.2}x", ours / peer)
    }
}

fn print_variant(v: &Variant) {
    println!("\n## {}\n", v.title);
    println!(
        "| measurement | ours (median) | ours (best) | unit | pmp | OpenMesh | tri-mesh | median/pmp | median/OpenMesh | median/tri-mesh | notes |"
    );
    println!("|---|---:|---:|---|---:|---:|---:|---:|---:|---:|---|");
    for l in &v.lines {
        let p = l.peers.unwrap_or([f64::NAN; 3]);
        println!(
            "| {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} |",
            l.name,
            si(l.rate),
            si(l.best),
            l.unit,
            si(p[0]),
            si(p[1]),
            si(p[2]),
            ratio(l.rate, p[0]),
            ratio(l.rate, p[1]),
            ratio(l.rate, p[2]),
            l.note
        );
    }
    println!(
        "| memory | {:.0} | | bytes/face | | | | | | | fresh grid; {:.0} after the collapses, {:.0} compacted |",
        v.mem_per_face, v.mem_after_collapse, v.mem_compacted
    );
    if !v.topological {
        return;
    }
    let rate = |name: &str| v.lines.iter().find(|l| l.name == name).map(|l| l.rate);
    let pairs = [
        (
            "one-ring",
            "one-ring traversal",
            "one-ring, 16-byte records baseline",
        ),
        ("flips", "flips", "flips, 16-byte records baseline"),
        ("splits", "splits", "splits, 16-byte records baseline"),
        (
            "collapses",
            "collapses",
            "collapses, 16-byte records baseline",
        ),
    ];
    let ratios: Vec<String> = pairs
        .iter()
        .filter_map(|&(what, ours, base)| Some(format!("{what} {:.2}", rate(ours)? / rate(base)?)))
        .collect();
    println!(
        "\nOurs / the same-run 16-byte records baseline (medians): {} (1/1.5 = 0.67 is the \"within 1.5×\" line).",
        ratios.join(", ")
    );
}

fn main() {
    let args = match parse_args() {
        Ok(a) => a,
        Err(e) => {
            eprintln!("{e}");
            std::process::exit(2);
        }
    };
    let (pos2, faces) = grid(args.grid);
    let pos3: Vec<[f64; 3]> = pos2.iter().map(|p| [p[0], p[1], 0.0]).collect();
    let ops = draw_ops(&faces, args.ops);
    println!(
        "# ops_bench: {}x{} grid, {} vertices, {} faces, {} ops, median of {} reps",
        args.grid,
        args.grid,
        pos2.len(),
        faces.len(),
        args.ops,
        args.reps
    );
    if args.reserve {
        println!("--reserve: each timed edit pass starts (untimed) with Mesh::reserve for its ops, so no array grows while timed");
    }
    let topo = measure(
        "topological (Mesh3, z = 0; the peers' setting)",
        &pos3,
        &faces,
        &ops,
        args.reps,
        args.reserve,
    );
    print_variant(&topo);
    let planar = measure(
        "planar, exact predicates (Mesh2)",
        &pos2,
        &faces,
        &ops,
        args.reps,
        args.reserve,
    );
    print_variant(&planar);

    println!("\nPeers' counts (topological): flips 185920 / 12774 / 1306, splits 187190 done, collapses 142108 / 57803 / 89 (done / not found / rejected).");
    for (v, name) in [(&topo, "topological"), (&planar, "planar")] {
        let [f, s, c] = v.counts;
        println!(
            "Our counts ({name}): flips {} / {} / {}, splits {} / {} / {}, collapses {} / {} / {}.",
            f.done,
            f.not_found,
            f.rejected,
            s.done,
            s.not_found,
            s.rejected,
            c.done,
            c.not_found,
            c.rejected
        );
    }
}
