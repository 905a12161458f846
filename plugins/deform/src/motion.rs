//! Boundary motions: `motion.json` (translate / rotate / scale named
//! boundary groups; unlisted boundaries stay fixed) and explicit per-vertex
//! targets (CSV `vertex,x,y`), resolved to per-vertex targets and checked:
//! unknown groups, vertices moved inconsistently by two groups, and a
//! boundary that self-intersects after the move (exact segment tests,
//! grid-bucketed so it is not quadratic) are errors.

use std::collections::HashMap;

use halfmesh::geom::orient2d;
use serde::Deserialize;
use thiserror::Error;

/// Why a motion was rejected.
#[derive(Debug, Error, PartialEq)]
pub enum MotionError {
    /// The JSON does not follow the schema.
    #[error("motion file, line {line}: {message}")]
    Json {
        /// 1-based line.
        line: usize,
        /// What is wrong.
        message: String,
    },
    /// A move is neither translate, rotate nor scale, or has two of them.
    #[error(
        "move {index} (boundary {boundary:?}) must have exactly one of translate, rotate, scale"
    )]
    BadMove {
        /// Index in `moves`.
        index: usize,
        /// Its group.
        boundary: String,
    },
    /// A number in the motion is not finite.
    #[error("move {index} (boundary {boundary:?}) has a non-finite number")]
    NonFinite {
        /// Index in `moves`.
        index: usize,
        /// Its group.
        boundary: String,
    },
    /// The group named by a move does not exist.
    #[error("unknown boundary group {name:?} (known: {known})")]
    UnknownGroup {
        /// The name.
        name: String,
        /// Known names, comma-separated.
        known: String,
    },
    /// A vertex of two groups gets two different targets.
    #[error("vertex {vertex} is in groups {first:?} and {second:?}, which move it differently")]
    Inconsistent {
        /// The vertex.
        vertex: u32,
        /// First group moving it.
        first: String,
        /// Second group moving it.
        second: String,
    },
    /// A CSV line is malformed.
    #[error("targets CSV, line {line}: {message}")]
    Csv {
        /// 1-based line.
        line: usize,
        /// What is wrong.
        message: String,
    },
    /// Two boundary edges intersect after the move.
    #[error("the moved boundary self-intersects: edge {a:?} crosses edge {b:?}")]
    SelfIntersection {
        /// First edge (vertex pair).
        a: [u32; 2],
        /// Second edge.
        b: [u32; 2],
    },
}

/// One rigid or scaling move of a group.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Transform {
    /// `new = old + d`.
    Translate([f64; 2]),
    /// `new = c + R(degrees)(old − c)`, counter-clockwise for positive angles.
    Rotate {
        /// Centre.
        center: [f64; 2],
        /// Angle in degrees.
        degrees: f64,
    },
    /// `new = c + factor (old − c)`.
    Scale {
        /// Centre.
        center: [f64; 2],
        /// Factor.
        factor: f64,
    },
}

impl Transform {
    /// The image of `p`.
    pub fn apply(&self, p: [f64; 2]) -> [f64; 2] {
        match *self {
            Transform::Translate(d) => [p[0] + d[0], p[1] + d[1]],
            Transform::Rotate { center: c, degrees } => {
                let (s, co) = degrees.to_radians().sin_cos();
                let (x, y) = (p[0] - c[0], p[1] - c[1]);
                [c[0] + co * x - s * y, c[1] + s * x + co * y]
            }
            Transform::Scale { center: c, factor } => {
                [c[0] + factor * (p[0] - c[0]), c[1] + factor * (p[1] - c[1])]
            }
        }
    }
}

/// A group move.
#[derive(Clone, Debug, PartialEq)]
pub struct GroupMove {
    /// Group name (a physical curve group).
    pub boundary: String,
    /// The move.
    pub transform: Transform,
}

/// A parsed `motion.json`.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct Motion {
    /// The moves, in file order.
    pub moves: Vec<GroupMove>,
}

#[derive(Deserialize)]
struct RawCentered {
    center: [f64; 2],
    #[serde(default)]
    degrees: Option<f64>,
    #[serde(default)]
    factor: Option<f64>,
}

#[derive(Deserialize)]
struct RawMove {
    boundary: String,
    #[serde(default)]
    translate: Option<[f64; 2]>,
    #[serde(default)]
    rotate: Option<RawCentered>,
    #[serde(default)]
    scale: Option<RawCentered>,
}

#[derive(Deserialize)]
struct RawMotion {
    moves: Vec<RawMove>,
}

impl Motion {
    /// Parses the JSON text of a motion file.
    pub fn from_json(text: &str) -> Result<Motion, MotionError> {
        let raw: RawMotion = serde_json::from_str(text).map_err(|e| MotionError::Json {
            line: e.line(),
            message: e.to_string(),
        })?;
        let mut moves = Vec::with_capacity(raw.moves.len());
        for (index, m) in raw.moves.into_iter().enumerate() {
            let bad = || MotionError::BadMove {
                index,
                boundary: m.boundary.clone(),
            };
            let transform = match (&m.translate, &m.rotate, &m.scale) {
                (Some(d), None, None) => Transform::Translate(*d),
                (None, Some(r), None) => Transform::Rotate {
                    center: r.center,
                    degrees: r.degrees.ok_or_else(bad)?,
                },
                (None, None, Some(s)) => Transform::Scale {
                    center: s.center,
                    factor: s.factor.ok_or_else(bad)?,
                },
                _ => return Err(bad()),
            };
            let finite = match transform {
                Transform::Translate(d) => d.iter().all(|x| x.is_finite()),
                Transform::Rotate { center, degrees } => {
                    center.iter().all(|x| x.is_finite()) && degrees.is_finite()
                }
                Transform::Scale { center, factor } => {
                    center.iter().all(|x| x.is_finite()) && factor.is_finite()
                }
            };
            if !finite {
                return Err(MotionError::NonFinite {
                    index,
                    boundary: m.boundary,
                });
            }
            moves.push(GroupMove {
                boundary: m.boundary,
                transform,
            });
        }
        Ok(Motion { moves })
    }

    /// Per-vertex targets `(vertex, target)` of the moved groups; `groups`
    /// are the named boundary groups with their vertices. Vertices of
    /// unlisted groups do not appear (they stay where they are).
    pub fn resolve(
        &self,
        positions: &[[f64; 2]],
        groups: &[(String, Vec<u32>)],
    ) -> Result<Vec<(u32, [f64; 2])>, MotionError> {
        let by_name: HashMap<&str, &Vec<u32>> =
            groups.iter().map(|(n, v)| (n.as_str(), v)).collect();
        // Vertex → (target, index of the move that set it).
        let mut set: HashMap<u32, ([f64; 2], usize)> = HashMap::new();
        let scale = bbox_diagonal(positions).max(f64::MIN_POSITIVE);
        for (mi, m) in self.moves.iter().enumerate() {
            let verts = by_name.get(m.boundary.as_str()).ok_or_else(|| {
                let mut known: Vec<&str> = groups.iter().map(|g| g.0.as_str()).collect();
                known.sort_unstable();
                MotionError::UnknownGroup {
                    name: m.boundary.clone(),
                    known: known.join(", "),
                }
            })?;
            for &v in verts.iter() {
                let Some(&p) = positions.get(v as usize) else {
                    continue;
                };
                let t = m.transform.apply(p);
                if let Some(&(old, oi)) = set.get(&v) {
                    let d = (old[0] - t[0]).abs().max((old[1] - t[1]).abs());
                    if d > 1e-12 * scale {
                        return Err(MotionError::Inconsistent {
                            vertex: v,
                            first: self.moves[oi].boundary.clone(),
                            second: m.boundary.clone(),
                        });
                    }
                } else {
                    set.insert(v, (t, mi));
                }
            }
        }
        let mut out: Vec<(u32, [f64; 2])> = set.into_iter().map(|(v, (t, _))| (v, t)).collect();
        out.sort_unstable_by_key(|e| e.0);
        Ok(out)
    }
}

fn bbox_diagonal(p: &[[f64; 2]]) -> f64 {
    let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
    for q in p {
        for k in 0..2 {
            lo[k] = lo[k].min(q[k]);
            hi[k] = hi[k].max(q[k]);
        }
    }
    if lo[0] > hi[0] {
        return 0.0;
    }
    ((hi[0] - lo[0]).powi(2) + (hi[1] - lo[1]).powi(2)).sqrt()
}

/// Parses `vertex,x,y` lines (a header line and `#` comments are skipped).
pub fn targets_from_csv(
    text: &str,
    n_vertices: usize,
) -> Result<Vec<(u32, [f64; 2])>, MotionError> {
    let mut out = Vec::new();
    for (i, line) in text.lines().enumerate() {
        let l = line.trim();
        if l.is_empty() || l.starts_with('#') {
            continue;
        }
        let f: Vec<&str> = l.split(',').map(str::trim).collect();
        let err = |message: String| MotionError::Csv {
            line: i + 1,
            message,
        };
        if f.len() != 3 {
            return Err(err(format!(
                "expected 3 fields vertex,x,y, found {}",
                f.len()
            )));
        }
        let Ok(v) = f[0].parse::<usize>() else {
            if out.is_empty() && f[0].parse::<f64>().is_err() {
                continue; // header
            }
            return Err(err(format!("bad vertex index {:?}", f[0])));
        };
        if v >= n_vertices {
            return Err(err(format!(
                "vertex {v} does not exist ({n_vertices} vertices)"
            )));
        }
        let coord = |s: &str| {
            s.parse::<f64>()
                .ok()
                .filter(|x| x.is_finite())
                .ok_or_else(|| err(format!("bad coordinate {s:?}")))
        };
        out.push((v as u32, [coord(f[1])?, coord(f[2])?]));
    }
    Ok(out)
}

/// Exact test: do the closed segments `ab` and `cd` share a point?
fn segments_intersect(a: [f64; 2], b: [f64; 2], c: [f64; 2], d: [f64; 2]) -> bool {
    let o1 = orient2d(a, b, c);
    let o2 = orient2d(a, b, d);
    let o3 = orient2d(c, d, a);
    let o4 = orient2d(c, d, b);
    let opposite = |x: f64, y: f64| (x > 0.0 && y < 0.0) || (x < 0.0 && y > 0.0);
    if opposite(o1, o2) && opposite(o3, o4) {
        return true;
    }
    let on = |p: [f64; 2], q: [f64; 2], r: [f64; 2]| {
        // r collinear with pq: inside the bounding box means on the segment.
        r[0] >= p[0].min(q[0])
            && r[0] <= p[0].max(q[0])
            && r[1] >= p[1].min(q[1])
            && r[1] <= p[1].max(q[1])
    };
    (o1 == 0.0 && on(a, b, c))
        || (o2 == 0.0 && on(a, b, d))
        || (o3 == 0.0 && on(c, d, a))
        || (o4 == 0.0 && on(c, d, b))
}

/// Checks that no two boundary edges intersect at `positions` (edges
/// sharing a vertex may only meet there). Edges are bucketed on a uniform
/// grid of about one edge length, so the cost is near linear.
pub fn check_boundary(positions: &[[f64; 2]], edges: &[[u32; 2]]) -> Result<(), MotionError> {
    let ne = edges.len();
    if ne < 2 {
        return Ok(());
    }
    let p = |v: u32| positions[v as usize];
    let mut lo = [f64::INFINITY; 2];
    let mut hi = [f64::NEG_INFINITY; 2];
    let mut total = 0.0;
    for e in edges {
        for v in e {
            for k in 0..2 {
                lo[k] = lo[k].min(p(*v)[k]);
                hi[k] = hi[k].max(p(*v)[k]);
            }
        }
        let (a, b) = (p(e[0]), p(e[1]));
        total += ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2)).sqrt();
    }
    let span = (hi[0] - lo[0]).max(hi[1] - lo[1]).max(f64::MIN_POSITIVE);
    // About one edge per cell, at most 2048 cells a side.
    let cell = (total / ne as f64)
        .max(span / 2048.0)
        .max(f64::MIN_POSITIVE);
    let nx = (((hi[0] - lo[0]) / cell) as usize + 1).min(2048);
    let ny = (((hi[1] - lo[1]) / cell) as usize + 1).min(2048);
    let idx = |x: f64, k: usize, n: usize| (((x - lo[k]) / cell) as usize).min(n - 1);
    let mut cells: HashMap<(usize, usize), Vec<u32>> = HashMap::new();
    for (i, e) in edges.iter().enumerate() {
        let (a, b) = (p(e[0]), p(e[1]));
        let (x0, x1) = (idx(a[0].min(b[0]), 0, nx), idx(a[0].max(b[0]), 0, nx));
        let (y0, y1) = (idx(a[1].min(b[1]), 1, ny), idx(a[1].max(b[1]), 1, ny));
        for cx in x0..=x1 {
            for cy in y0..=y1 {
                cells.entry((cx, cy)).or_default().push(i as u32);
            }
        }
    }
    let mut keys: Vec<&(usize, usize)> = cells.keys().collect();
    keys.sort_unstable();
    for key in keys {
        let list = &cells[key];
        for (k, &i) in list.iter().enumerate() {
            for &j in &list[k + 1..] {
                let (e, f) = (edges[i as usize], edges[j as usize]);
                let shared: Vec<u32> = e.iter().filter(|v| f.contains(v)).copied().collect();
                let hit = match shared.len() {
                    0 => segments_intersect(p(e[0]), p(e[1]), p(f[0]), p(f[1])),
                    1 => {
                        // Meeting at the shared vertex is fine; folding back
                        // along each other is not.
                        let s = shared[0];
                        let eo = if e[0] == s { e[1] } else { e[0] };
                        let fo = if f[0] == s { f[1] } else { f[0] };
                        let (ps, pe, pf) = (p(s), p(eo), p(fo));
                        orient2d(ps, pe, pf) == 0.0
                            && (pe[0] - ps[0]) * (pf[0] - ps[0]) + (pe[1] - ps[1]) * (pf[1] - ps[1])
                                > 0.0
                    }
                    _ => true, // a duplicated edge
                };
                if hit {
                    return Err(MotionError::SelfIntersection { a: e, b: f });
                }
            }
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    const JSON: &str = r#"{"case": "t", "moves": [
        {"boundary": "a", "translate": [1.0, 0.0]},
        {"boundary": "b", "rotate": {"center": [0.0, 0.0], "degrees": 90}}]}"#;

    #[test]
    fn parses_and_resolves() {
        let m = Motion::from_json(JSON).unwrap();
        assert_eq!(m.moves.len(), 2);
        let p = [[1.0, 0.0], [2.0, 0.0], [5.0, 5.0]];
        let groups = vec![
            ("a".to_string(), vec![0]),
            ("b".to_string(), vec![1]),
            ("c".to_string(), vec![2]),
        ];
        let t = m.resolve(&p, &groups).unwrap();
        assert_eq!(t.len(), 2);
        assert_eq!(t[0], (0, [2.0, 0.0]));
        assert!((t[1].1[0]).abs() < 1e-12 && (t[1].1[1] - 2.0).abs() < 1e-12);
    }

    #[test]
    fn rejects_bad_motions() {
        let m = Motion::from_json(JSON).unwrap();
        let p = [[1.0, 0.0], [2.0, 0.0]];
        let e = m.resolve(&p, &[("a".into(), vec![0])]).unwrap_err();
        assert!(matches!(e, MotionError::UnknownGroup { ref name, .. } if name == "b"));
        let e = m
            .resolve(&p, &[("a".into(), vec![0, 1]), ("b".into(), vec![1])])
            .unwrap_err();
        assert_eq!(
            e,
            MotionError::Inconsistent {
                vertex: 1,
                first: "a".into(),
                second: "b".into()
            }
        );
        assert!(matches!(
            Motion::from_json(r#"{"moves": [{"boundary": "a"}]}"#),
            Err(MotionError::BadMove { index: 0, .. })
        ));
        assert!(matches!(
            Motion::from_json("{\"moves\": [\n{\"boundary\": 3}]}"),
            Err(MotionError::Json { line: 2, .. })
        ));
    }

    #[test]
    fn csv_targets() {
        let t = targets_from_csv("vertex,x,y\n0, 1.5, 2\n# c\n2,3,4\n", 3).unwrap();
        assert_eq!(t, vec![(0, [1.5, 2.0]), (2, [3.0, 4.0])]);
        assert!(matches!(
            targets_from_csv("0,1,2\n7,1,2\n", 3),
            Err(MotionError::Csv { line: 2, .. })
        ));
        assert!(matches!(
            targets_from_csv("0,1\n", 3),
            Err(MotionError::Csv { line: 1, .. })
        ));
    }

    #[test]
    fn boundary_self_intersection() {
        // Outer square 0..3 and an inner square 4..7.
        let mut p = vec![[0.0, 0.0], [4.0, 0.0], [4.0, 4.0], [0.0, 4.0]];
        p.extend([[1.0, 1.0], [2.0, 1.0], [2.0, 2.0], [1.0, 2.0]]);
        let edges = [
            [0, 1],
            [1, 2],
            [2, 3],
            [3, 0],
            [4, 7],
            [7, 6],
            [6, 5],
            [5, 4],
        ];
        assert_eq!(check_boundary(&p, &edges), Ok(()));
        // Move the inner square through the right wall.
        for q in &mut p[4..] {
            q[0] += 2.5;
        }
        assert!(matches!(
            check_boundary(&p, &edges),
            Err(MotionError::SelfIntersection { .. })
        ));
        // Touching exactly also counts.
        for q in &mut p[4..] {
            q[0] -= 0.5;
        }
        assert!(check_boundary(&p, &edges).is_err());
    }
}
