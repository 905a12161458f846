//! Boundary motions: `motion.json` (named boundary groups translated,
//! rotated or scaled, steadily or through keyframes; unlisted boundaries
//! stay fixed) and explicit per-vertex targets (CSV `vertex,x,y`).
//!
//! A motion is a path in time. [`Motion::frame_count`] frames are spread
//! evenly over [`Motion::time_span`]; at time `t` a steady move applies the
//! fraction `(t − start) / (end − start)` of its translation, angle and
//! change of scale (a rotation with a translation turns about the
//! translated centre, and 360° is a full turn, seen by the frames between),
//! and a keyframed move interpolates its poses linearly, held before the
//! first keyframe and after the last (a keyframe with only a time is the
//! initial pose). Targets are always computed from the initial positions.
//!
//! An unmoved straight wall whose end a move drags along the wall's own
//! line (a piston between side walls, a lid lifted between them) slides:
//! its vertices spread evenly along it between its ends ([`Slides`]), so
//! the boundary keeps its shape without folding at the corner.
//!
//! Rejected, each with an error naming the place: unknown keys anywhere,
//! keyframe times that do not increase, `frames` that is not a whole number
//! from 1 to [`MAX_FRAMES`], unknown groups, vertices moved inconsistently
//! by two groups, and ([`Motion::check_path`]) a boundary that at some frame
//! self-intersects, a body that leaves the domain or enters another body.

mod along;
mod check;
mod csv;
mod error;
mod grid;
mod parse;
mod path;
mod slide;

use std::collections::HashMap;

pub use along::AlongBoundary;
pub use csv::targets_from_csv;
pub use error::MotionError;
pub use grid::check_boundary;
pub use parse::{MAX_FRAMES, MAX_TIME};
pub use path::{Keyframe, MovePath, Pose, Transform};
pub use slide::Slides;

/// A group move.
#[derive(Clone, Debug, PartialEq)]
pub struct GroupMove {
    /// Group name (a physical curve group).
    pub boundary: String,
    /// How it moves in time.
    pub path: MovePath,
}

/// The paper's FEMWARP coefficients `(α, β)` of a bench case.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PaperCoefficients {
    /// Coefficient of `−u_xx`.
    pub alpha: f64,
    /// Coefficient of `−u_yy`.
    pub beta: f64,
}

/// A parsed `motion.json`.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct Motion {
    /// The moves, in file order.
    pub moves: Vec<GroupMove>,
    /// Top-level `"frames"`: follow the motion in this many equal steps
    /// (`None` when not given).
    pub frames: Option<usize>,
    /// `"case"`: the case's name.
    pub case: Option<String>,
    /// `"description"`: free text.
    pub description: Option<String>,
    /// `"paper_coefficients"`: the paper's `(α, β)` for this case.
    pub paper_coefficients: Option<PaperCoefficients>,
}

impl Motion {
    /// Parses the JSON text of a motion file.
    pub fn from_json(text: &str) -> Result<Motion, MotionError> {
        parse::motion_from_json(text)
    }

    /// Frames to follow: `frames` if given, else the largest number of
    /// keyframe intervals of any move, else 1.
    pub fn frame_count(&self) -> usize {
        self.frames
            .or_else(|| {
                self.moves
                    .iter()
                    .map(|m| m.path.keyframes().len().saturating_sub(1))
                    .max()
            })
            .filter(|&n| n > 0)
            .unwrap_or(1)
    }

    /// `(start, end)` time: the first and last keyframe times over all
    /// moves; `(0, 1)` without keyframes, and `(s, s + 1)` when every
    /// keyframe is at the one time `s` (so steady moves still take a unit
    /// of time and the span is never empty).
    pub fn time_span(&self) -> (f64, f64) {
        let times = self
            .moves
            .iter()
            .flat_map(|m| m.path.keyframes())
            .map(|k| k.time);
        let (lo, hi) = times.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), t| {
            (lo.min(t), hi.max(t))
        });
        if lo > hi {
            (0.0, 1.0)
        } else if lo == hi {
            (lo, lo + 1.0)
        } else {
            (lo, hi)
        }
    }

    /// Time of frame `k` of `n` (`k = 0..=n`), spread evenly over
    /// [`Motion::time_span`]; frame `n` is exactly the end (and `n = 0`
    /// means the end too: no path).
    pub fn frame_time(&self, k: usize, n: usize) -> f64 {
        let (start, end) = self.time_span();
        if k >= n {
            return end;
        }
        // start + d w is monotone in k, so frame times never step back.
        (start + (end - start) * (k as f64 / n as f64)).min(end)
    }

    /// Per-vertex targets `(vertex, target)` at time `t` for the vertices
    /// of the moved groups, computed from the initial `positions`, sorted by
    /// vertex; `groups` are the named boundary groups with their vertices.
    /// Vertices of unlisted groups do not appear (they stay where they
    /// are). Errors: a move naming an unknown group, a vertex two groups
    /// move to different places, a target that is not finite.
    pub fn resolve_at(
        &self,
        positions: &[[f64; 2]],
        groups: &[(String, Vec<u32>)],
        t: f64,
    ) -> Result<Vec<(u32, [f64; 2])>, MotionError> {
        let by_name: HashMap<&str, &Vec<u32>> =
            groups.iter().map(|(n, v)| (n.as_str(), v)).collect();
        // (vertex, target, index of the move that set it), sorted stably
        // by vertex so that a vertex of two groups meets its first move first.
        let mut set: Vec<(u32, [f64; 2], usize)> = Vec::new();
        let span = self.time_span();
        for (mi, m) in self.moves.iter().enumerate() {
            let verts = by_name.get(m.boundary.as_str()).ok_or_else(|| {
                let mut known: Vec<&str> = groups.iter().map(|g| g.0.as_str()).collect();
                known.sort_unstable();
                MotionError::UnknownGroup {
                    name: m.boundary.clone(),
                    known: known.join(", "),
                }
            })?;
            let transform = m.path.at(t, span);
            for &v in verts.iter() {
                let Some(&p) = positions.get(v as usize) else {
                    continue;
                };
                let target = transform.apply(p);
                if !target.iter().all(|x| x.is_finite()) {
                    return Err(MotionError::NonFiniteTarget {
                        vertex: v,
                        boundary: m.boundary.clone(),
                    });
                }
                set.push((v, target, mi));
            }
        }
        set.sort_by_key(|e| e.0);
        // Two moves agree on a shared vertex up to rounding, relative to the
        // mesh's size (measured only when a vertex is shared).
        let mut scale = None;
        let mut out: Vec<(u32, [f64; 2])> = Vec::with_capacity(set.len());
        let mut first_move = 0;
        for &(v, target, mi) in &set {
            match out.last() {
                Some(&(last, old)) if last == v => {
                    let d = (old[0] - target[0]).abs().max((old[1] - target[1]).abs());
                    let scale = *scale
                        .get_or_insert_with(|| bbox_diagonal(positions).max(f64::MIN_POSITIVE));
                    if d > 1e-12 * scale {
                        return Err(MotionError::Inconsistent {
                            vertex: v,
                            first: self.moves[first_move].boundary.clone(),
                            second: self.moves[mi].boundary.clone(),
                        });
                    }
                }
                _ => {
                    out.push((v, target));
                    first_move = mi;
                }
            }
        }
        Ok(out)
    }

    /// [`Motion::resolve_at`] and the vertices of the walls it drags along
    /// their lines ([`Motion::slides`]), sorted by vertex. `reference` are
    /// the positions the motion's transforms apply to (the initial ones, or
    /// the adaptation's reference positions).
    pub fn resolve_sliding(
        &self,
        reference: &[[f64; 2]],
        groups: &[(String, Vec<u32>)],
        t: f64,
        slides: &Slides,
    ) -> Result<Vec<(u32, [f64; 2])>, MotionError> {
        let mut out = self.resolve_at(reference, groups, t)?;
        if slides.is_empty() {
            return Ok(out);
        }
        let moved = out.len();
        for (v, q) in slides.targets(self, reference, groups, t) {
            if out[..moved].binary_search_by_key(&v, |e| e.0).is_err() {
                out.push((v, q));
            }
        }
        out.sort_by_key(|e| e.0);
        out.dedup_by_key(|e| e.0);
        Ok(out)
    }

    /// The targets at the end of the motion: `resolve_at(time_span().1)`.
    pub fn resolve(
        &self,
        positions: &[[f64; 2]],
        groups: &[(String, Vec<u32>)],
    ) -> Result<Vec<(u32, [f64; 2])>, MotionError> {
        self.resolve_at(positions, groups, self.time_span().1)
    }
}

/// The named boundary groups of a mesh read by `halfmesh::io` (MSH
/// physical curve groups): `(name, vertices)` for every 1D group, vertices
/// ascending. Unnamed tags are called `tag<N>`.
pub fn boundary_groups(mesh: &halfmesh::io::MeshData) -> Vec<(String, Vec<u32>)> {
    let mut by_tag: std::collections::BTreeMap<u32, Vec<u32>> = Default::default();
    for (l, &tag) in mesh.lines.iter().zip(&mesh.line_tags) {
        if tag != 0 {
            by_tag.entry(tag).or_default().extend_from_slice(l);
        }
    }
    by_tag
        .into_iter()
        .map(|(tag, mut v)| {
            v.sort_unstable();
            v.dedup();
            let name = mesh
                .groups
                .iter()
                .find(|g| g.dim == 1 && g.tag == tag)
                .map_or_else(|| format!("tag{tag}"), |g| g.name.clone());
            (name, v)
        })
        .collect()
}

/// The diagonal of the bounding box of `p` (0 when empty).
pub(crate) fn bbox_diagonal(p: &[[f64; 2]]) -> f64 {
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
    }

    fn bar_keys(frames: &str) -> Motion {
        Motion::from_json(&format!(
            r#"{{"moves": [{{"boundary": "bar", "keyframes": [
                {{"time": 0, "translate": [0, 0]}},
                {{"time": 1, "translate": [0, 2.85]}},
                {{"time": 2, "translate": [0, 0]}}]}}]{frames}}}"#
        ))
        .unwrap()
    }

    #[test]
    fn a_keyframe_without_a_transform_is_the_initial_pose() {
        let m = Motion::from_json(
            r#"{"moves": [{"boundary": "bar", "keyframes": [
                {"time": 0},
                {"time": 1, "translate": [0, 2], "rotate": {"center": [1, 1], "degrees": 90}},
                {"time": 2}]}]}"#,
        )
        .unwrap();
        let p = [[2.0, 1.0]];
        let groups = vec![("bar".to_string(), vec![0])];
        let at = |t: f64| m.resolve_at(&p, &groups, t).unwrap()[0].1;
        assert_eq!(at(0.0), [2.0, 1.0]);
        assert_eq!(at(2.0), [2.0, 1.0], "back at the start");
        // Halfway: half the translation, half the turn about the centre
        // the neighbour gives: 45° about (1, 1), then 1 up.
        let h = at(0.5);
        let r = std::f64::consts::FRAC_1_SQRT_2;
        assert!(
            (h[0] - (1.0 + r)).abs() < 1e-12 && (h[1] - (2.0 + r)).abs() < 1e-12,
            "{h:?}"
        );
    }

    #[test]
    fn frames_and_times_of_a_keyframed_path() {
        let m = bar_keys("");
        assert_eq!(m.frame_count(), 2, "one frame per keyframe interval");
        assert_eq!(m.time_span(), (0.0, 2.0));
        let m = bar_keys(r#", "frames": 40"#);
        assert_eq!(m.frame_count(), 40);
        assert_eq!(m.frame_time(0, 40), 0.0);
        assert_eq!(m.frame_time(20, 40), 1.0);
        assert_eq!(m.frame_time(10, 40), 0.5);
        assert_eq!(m.frame_time(40, 40), 2.0);
        let p = [[3.0, 2.0], [9.0, 9.0]];
        let groups = vec![("bar".to_string(), vec![0]), ("outer".to_string(), vec![1])];
        let y = |k: usize| {
            let t = m.resolve_at(&p, &groups, m.frame_time(k, 40)).unwrap();
            assert_eq!(t.len(), 1);
            assert_eq!(t[0].0, 0);
            assert_eq!(t[0].1[0], 3.0);
            t[0].1[1] - 2.0
        };
        assert_eq!(y(0), 0.0);
        assert!((y(10) - 1.425).abs() < 1e-12);
        assert!((y(20) - 2.85).abs() < 1e-12, "the top at time 1");
        assert!((y(30) - 1.425).abs() < 1e-12);
        assert_eq!(y(40), 0.0, "back where it started");
        assert_eq!(m.resolve(&p, &groups).unwrap(), vec![(0, [3.0, 2.0])]);
    }

    #[test]
    fn a_sampled_sine_pitch_is_linear_between_samples() {
        // An airfoil pitching ±25° about its quarter chord, 16 samples a period.
        let keys: Vec<String> = (0..=16)
            .map(|i| {
                let t = i as f64 / 16.0;
                let d = 25.0 * (2.0 * std::f64::consts::PI * t).sin();
                format!(r#"{{"time": {t}, "rotate": {{"center": [0.25, 0], "degrees": {d}}}}}"#)
            })
            .collect();
        let m = Motion::from_json(&format!(
            r#"{{"moves": [{{"boundary": "wing", "keyframes": [{}]}}], "frames": 64}}"#,
            keys.join(",")
        ))
        .unwrap();
        assert_eq!(m.frame_count(), 64);
        let p = [[1.25, 0.0]]; // one chord behind the centre
        let groups = vec![("wing".to_string(), vec![0])];
        let angle = |t: f64| {
            let q = m.resolve_at(&p, &groups, t).unwrap()[0].1;
            (q[1]).atan2(q[0] - 0.25).to_degrees()
        };
        for k in 0..=64 {
            let t = m.frame_time(k, 64);
            let sample = |i: usize| 25.0 * (2.0 * std::f64::consts::PI * i as f64 / 16.0).sin();
            let (i, w) = ((t * 16.0).floor() as usize, (t * 16.0).fract());
            let expect = if i >= 16 {
                sample(16)
            } else {
                (1.0 - w) * sample(i) + w * sample(i + 1)
            };
            assert!(
                (angle(t) - expect).abs() < 1e-9,
                "frame {k}: {} vs {expect}",
                angle(t)
            );
        }
        assert!((angle(0.25) - 25.0).abs() < 1e-9);
        assert!((angle(0.75) + 25.0).abs() < 1e-9);
    }

    #[test]
    fn a_steady_translation_and_rotation_share_the_fraction() {
        let m = Motion::from_json(
            r#"{"moves": [{"boundary": "a", "translate": [4, 0],
                "rotate": {"center": [1, 0], "degrees": 180}}], "frames": 2}"#,
        )
        .unwrap();
        assert_eq!(m.frame_count(), 2);
        assert_eq!(m.time_span(), (0.0, 1.0));
        let p = [[2.0, 0.0]];
        let groups = vec![("a".to_string(), vec![0])];
        // Half way: the centre moved to (3, 0), the point turned 90° about it.
        let half = m.resolve_at(&p, &groups, m.frame_time(1, 2)).unwrap()[0].1;
        assert_eq!(half, [3.0, 1.0]);
        let end = m.resolve(&p, &groups).unwrap()[0].1;
        assert_eq!(end, [4.0, 0.0]);
    }

    #[test]
    fn frame_count_and_span_without_paths() {
        let m = Motion::from_json(JSON).unwrap();
        assert_eq!((m.frame_count(), m.time_span()), (1, (0.0, 1.0)));
        assert_eq!((m.frame_time(0, 1), m.frame_time(1, 1)), (0.0, 1.0));
        assert_eq!(m.frame_time(0, 0), 1.0);
        // A single keyframe holds its pose; the span still has length.
        let one = Motion::from_json(
            r#"{"moves": [{"boundary": "a", "keyframes": [{"time": 3, "translate": [1, 0]}]}]}"#,
        )
        .unwrap();
        assert_eq!((one.frame_count(), one.time_span()), (1, (3.0, 4.0)));
    }

    #[test]
    fn huge_moves_are_refused_at_the_vertex() {
        let m = Motion::from_json(
            r#"{"moves": [{"boundary": "a", "scale": {"center": [0, 0], "factor": 1e300}}]}"#,
        )
        .unwrap();
        let e = m
            .resolve(&[[1e10, 0.0]], &[("a".into(), vec![0])])
            .unwrap_err();
        assert_eq!(
            e,
            MotionError::NonFiniteTarget {
                vertex: 0,
                boundary: "a".into()
            }
        );
    }
}
