//! Arbitrary text as a motion.json: the parser never panics; an accepted
//! motion has a sensible frame count and time span, its targets on a small
//! fixed domain are finite and sorted, its end equals `resolve`, and
//! checking its path frame by frame gives an answer, never a panic; on a
//! chamber of four wall groups the walls it drags (sliding or tilting) get
//! finite targets, sorted, and its path check answers too.
#![no_main]

use halfmesh_deform::motion::{Motion, MAX_FRAMES};
use libfuzzer_sys::fuzz_target;

/// Frames checked at most per input, so each run stays fast.
const MAX_CHECKED_FRAMES: usize = 8;

/// A 10 × 10 box ("outer") with five unit-square holes named as the bench
/// bodies, so the seed files resolve: (positions, boundary edges, groups).
fn domain() -> (Vec<[f64; 2]>, Vec<[u32; 2]>, Vec<(String, Vec<u32>)>) {
    let (mut p, mut edges, mut groups) = (Vec::new(), Vec::new(), Vec::new());
    let squares = [
        ("outer", [0.0, 0.0], 10.0),
        ("bar", [1.0, 1.0], 1.0),
        ("cylinder", [4.0, 1.0], 1.0),
        ("stirrer", [4.5, 4.5], 1.0),
        ("p1", [1.0, 7.0], 1.0),
        ("p2", [7.0, 7.0], 1.0),
    ];
    for (name, lo, side) in squares {
        let base = p.len() as u32;
        p.extend([
            lo,
            [lo[0] + side, lo[1]],
            [lo[0] + side, lo[1] + side],
            [lo[0], lo[1] + side],
        ]);
        // The outer loop counter-clockwise, holes clockwise, as a mesh has them.
        edges.extend((0..4u32).map(|k| {
            let (a, b) = (base + k, base + (k + 1) % 4);
            if name == "outer" {
                [a, b]
            } else {
                [b, a]
            }
        }));
        groups.push((name.to_string(), (base..base + 4).collect()));
    }
    (p, edges, groups)
}

/// A 4 × 2 chamber walled by "top", "bottom", "left" and "right" (corners
/// shared, four vertices on each wall between them) around a unit "hole".
fn chamber() -> (Vec<[f64; 2]>, Vec<[u32; 2]>, Vec<(String, Vec<u32>)>) {
    let corners = [[0.0, 0.0], [4.0, 0.0], [4.0, 2.0], [0.0, 2.0]];
    let names = ["bottom", "right", "top", "left"];
    let mut p = Vec::new();
    let mut groups = Vec::new();
    for k in 0..4 {
        let (a, b) = (corners[k], corners[(k + 1) % 4]);
        let base = p.len() as u32;
        for i in 0..5 {
            let t = i as f64 / 5.0;
            p.push([a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])]);
        }
        let mut v: Vec<u32> = (base..=base + 5).map(|v| v % 20).collect();
        v.sort_unstable();
        groups.push((names[k].to_string(), v));
    }
    let mut edges: Vec<[u32; 2]> = (0..20u32).map(|i| [i, (i + 1) % 20]).collect();
    p.extend([[1.5, 0.5], [2.5, 0.5], [2.5, 1.5], [1.5, 1.5]]);
    edges.extend((0..4u32).map(|k| [20 + (k + 1) % 4, 20 + k]));
    groups.push(("hole".to_string(), (20..24).collect()));
    (p, edges, groups)
}

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let Ok(motion) = Motion::from_json(text) else {
        return;
    };
    if let Some(f) = motion.frames {
        assert!((1..=MAX_FRAMES).contains(&f));
        assert_eq!(motion.frame_count(), f);
    }
    assert!(motion.frame_count() >= 1);
    let (start, end) = motion.time_span();
    assert!(start.is_finite() && end.is_finite() && start < end);
    let (p, edges, groups) = domain();
    let n = motion.frame_count().min(MAX_CHECKED_FRAMES);
    let mut last = start;
    for k in 0..=n {
        let t = motion.frame_time(k, n);
        assert!(
            t >= last && t <= end,
            "frame times increase within the span"
        );
        last = t;
        if let Ok(targets) = motion.resolve_at(&p, &groups, t) {
            assert!(targets.windows(2).all(|w| w[0].0 < w[1].0));
            assert!(targets
                .iter()
                .all(|(_, q)| q[0].is_finite() && q[1].is_finite()));
        }
    }
    assert_eq!(last, end);
    assert_eq!(
        motion.resolve(&p, &groups),
        motion.resolve_at(&p, &groups, end)
    );
    let _ = motion.check_path(&p, &edges, &groups, n);
    let (p, edges, groups) = chamber();
    let slides = motion.slides(&p, &edges, &groups);
    for k in 0..=n {
        let t = motion.frame_time(k, n);
        if let Ok(targets) = motion.resolve_sliding(&p, &groups, t, &slides) {
            assert!(targets.windows(2).all(|w| w[0].0 < w[1].0));
            assert!(targets
                .iter()
                .all(|(_, q)| q[0].is_finite() && q[1].is_finite()));
        }
    }
    let _ = motion.check_path(&p, &edges, &groups, n);
});
