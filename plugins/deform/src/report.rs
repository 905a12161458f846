//! The per-step report: the figures of the paper's Tables 2–5 (IMR minimum,
//! average, RMS, maximum, standard deviation, inverted count; seconds and
//! iterations), as JSON and as an aligned text table.

use halfmesh::geom::QualityStats;
use serde::Serialize;

use crate::frames::FrameReport;

/// Mesh size.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub struct MeshSize {
    /// Triangle count.
    pub triangles: usize,
    /// Vertex count.
    pub vertices: usize,
}

/// One step of the pipeline.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct StepReport {
    /// 1 = FEMWARP, 2 = untangle, 3 = edge swaps, 4 = smoothing.
    pub step: u32,
    /// `femwarp`, `untangle`, `swap`, `smooth`.
    pub name: String,
    /// Wall-clock seconds.
    pub seconds: f64,
    /// Iterations (NLCG iterations or sweeps; flips for step 3).
    pub iterations: usize,
    /// Quality of the mesh after the step.
    pub quality: QualityStats,
    /// Step-specific details (timings of phases, flips, rounds, …).
    #[serde(skip_serializing_if = "serde_json::Map::is_empty")]
    pub details: serde_json::Map<String, serde_json::Value>,
}

/// The whole run.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Report {
    /// Mesh size (after the run; swaps keep both counts).
    pub mesh: MeshSize,
    /// Quality of the input mesh.
    pub initial: QualityStats,
    /// The steps run, in order (a one-shot run, or the one-shot attempt
    /// before a path fallback).
    pub steps: Vec<StepReport>,
    /// One entry per frame when the motion was followed along its path.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub frames: Vec<FrameReport>,
    /// `true` only when the final mesh has no inverted triangle.
    pub success: bool,
    /// Human-readable outcome (why it failed, when it did).
    pub message: String,
}

/// The method's quality targets against the input mesh: the final IMR
/// average at most this multiple of the initial average…
pub const TARGET_AVG_RATIO: f64 = 1.05;
/// …and the final IMR maximum at most this multiple of the initial maximum.
pub const TARGET_MAX_RATIO: f64 = 1.5;

impl Report {
    /// Why a successful one-step run should give way to following the
    /// motion in increments: its final mesh misses [`TARGET_AVG_RATIO`] or
    /// [`TARGET_MAX_RATIO`] (a gap squeezed in one step keeps its stretched
    /// triangles, which the increments' splits and collapses remove).
    /// `None` for a run that failed (the failure is its own reason), met
    /// the targets, or did not smooth (a run of some steps only is not
    /// meant to reach them).
    pub fn quality_shortfall(&self) -> Option<String> {
        let q = &self.steps.last()?.quality;
        let i = &self.initial;
        let smoothed = self.steps.iter().any(|s| s.step == 4);
        if !self.success || !smoothed || i.avg <= 0.0 || i.max <= 0.0 {
            return None;
        }
        let (avg, max) = (q.avg / i.avg, q.max / i.max);
        (avg > TARGET_AVG_RATIO || max > TARGET_MAX_RATIO).then(|| {
            format!(
                "one step ended at IMR average {avg:.3}x and maximum {max:.3}x the initial \
                 (targets {TARGET_AVG_RATIO}x, {TARGET_MAX_RATIO}x)"
            )
        })
    }

    /// Whether a one-step run hands over to increments along the path: it
    /// left triangles inverted, or its mesh misses the quality targets
    /// ([`Report::quality_shortfall`]).
    pub fn needs_increments(&self) -> bool {
        !self.success || self.quality_shortfall().is_some()
    }

    /// The share of the motion the first untangled sub-step of steps 1–2
    /// covered (1 when the whole motion untangled at once), from the
    /// untangling step's `first_substep` detail; `None` when no sub-step
    /// untangled or step 2 did not run. A path that follows a failed one
    /// step starts its increments there
    /// ([`crate::frames::PathOptions::first_increment`]).
    pub fn first_substep(&self) -> Option<f64> {
        self.steps
            .iter()
            .find(|s| s.step == 2)?
            .details
            .get("first_substep")?
            .as_f64()
            .filter(|h| *h > 0.0 && *h <= 1.0)
    }

    /// The report as pretty JSON.
    pub fn to_json(&self) -> String {
        serde_json::to_string_pretty(self).unwrap_or_else(|e| format!("{{\"error\": \"{e}\"}}"))
    }

    /// The frame with the most inverted triangles, then the largest IMR.
    pub fn worst_frame(&self) -> Option<&FrameReport> {
        self.frames.iter().max_by(|a, b| {
            (a.quality.inverted, a.quality.max)
                .partial_cmp(&(b.quality.inverted, b.quality.max))
                .unwrap_or(std::cmp::Ordering::Equal)
                .then(b.frame.cmp(&a.frame))
        })
    }

    /// An aligned table, one row per step, like the paper's tables; path
    /// runs add the worst frame (time of that frame) and the final frame
    /// (time of all frames).
    pub fn table(&self) -> String {
        let mut rows: Vec<[String; 9]> = vec![[
            "step".into(),
            "min".into(),
            "avg".into(),
            "rms".into(),
            "max".into(),
            "std".into(),
            "inverted".into(),
            "seconds".into(),
            "iterations".into(),
        ]];
        let fmt = |x: f64| {
            if x.abs() >= 1e4 {
                format!("{x:.3e}")
            } else {
                format!("{x:.4}")
            }
        };
        let mut row = |label: String, q: &QualityStats, s: String, it: String| {
            rows.push([
                label,
                fmt(q.min),
                fmt(q.avg),
                fmt(q.rms),
                fmt(q.max),
                fmt(q.std),
                q.inverted.to_string(),
                s,
                it,
            ]);
        };
        row("initial".into(), &self.initial, "".into(), "".into());
        for s in &self.steps {
            row(
                format!("{} {}", s.step, s.name),
                &s.quality,
                format!("{:.4}", s.seconds),
                s.iterations.to_string(),
            );
        }
        if let Some(w) = self.worst_frame() {
            let seconds: f64 = self.frames.iter().map(|f| f.seconds).sum();
            row(
                format!("worst frame {}", w.frame),
                &w.quality,
                format!("{:.4}", w.seconds),
                format!("{} substeps", w.substeps),
            );
            if let Some(l) = self.frames.last() {
                row(
                    format!("final frame {}", l.frame),
                    &l.quality,
                    format!("{seconds:.4}"),
                    format!("{} frames", self.frames.len()),
                );
            }
        }
        let mut w = [0usize; 9];
        for r in &rows {
            for (k, c) in r.iter().enumerate() {
                w[k] = w[k].max(c.chars().count());
            }
        }
        let mut out = String::new();
        for r in &rows {
            let mut line = format!("{:<width$}", r[0], width = w[0]);
            for k in 1..9 {
                line.push_str(&format!("  {:>width$}", r[k], width = w[k]));
            }
            out.push_str(line.trim_end());
            out.push('\n');
        }
        let shares = self
            .frames
            .iter()
            .filter_map(|f| f.on_size.map(|s| (s, f.frame)));
        if let Some((low, at)) = shares.min_by(|a, b| a.0.total_cmp(&b.0)) {
            let last = self.frames.last().and_then(|f| f.on_size).unwrap_or(low);
            out.push_str(&format!(
                "edges within [1/2, 2] of their target length: {:.2} % in the final frame, {:.2} % at worst (frame {at})\n",
                100.0 * last,
                100.0 * low
            ));
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn json_has_the_agreed_shape() {
        let q = QualityStats::of(&[[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]], &[[0, 1, 2]]);
        let r = Report {
            mesh: MeshSize {
                triangles: 1,
                vertices: 3,
            },
            initial: q,
            steps: vec![StepReport {
                step: 1,
                name: "femwarp".into(),
                seconds: 0.5,
                iterations: 1,
                quality: q,
                details: Default::default(),
            }],
            frames: Vec::new(),
            success: true,
            message: String::new(),
        };
        let v: serde_json::Value = serde_json::from_str(&r.to_json()).unwrap();
        assert_eq!(v["mesh"]["triangles"], 1);
        assert_eq!(v["steps"][0]["name"], "femwarp");
        for k in ["min", "avg", "rms", "max", "std", "inverted"] {
            assert!(v["initial"].get(k).is_some(), "{k}");
            assert!(v["steps"][0]["quality"].get(k).is_some(), "{k}");
        }
        assert_eq!(v["success"], true);
        let t = r.table();
        assert_eq!(t.lines().count(), 3);
        assert!(t.contains("1 femwarp"));
    }

    #[test]
    fn quality_shortfall_only_for_a_valid_smoothed_run_off_target() {
        let q = |avg: f64, max: f64| QualityStats {
            min: 1.0,
            avg,
            rms: avg,
            max,
            std: 0.0,
            inverted: 0,
        };
        let step = |step: u32, quality: QualityStats| StepReport {
            step,
            name: String::new(),
            seconds: 0.0,
            iterations: 0,
            quality,
            details: Default::default(),
        };
        let run = |steps: Vec<StepReport>, success: bool| Report {
            mesh: MeshSize {
                triangles: 1,
                vertices: 3,
            },
            initial: q(1.0, 1.2),
            steps,
            frames: Vec::new(),
            success,
            message: String::new(),
        };
        let on_target = q(1.05, 1.8);
        let too_stretched = q(1.02, 1.81);
        let too_poor_on_average = q(1.051, 1.3);
        assert_eq!(
            run(vec![step(4, on_target)], true).quality_shortfall(),
            None
        );
        assert!(run(vec![step(4, too_stretched)], true)
            .quality_shortfall()
            .is_some());
        assert!(run(vec![step(4, too_poor_on_average)], true)
            .quality_shortfall()
            .is_some());
        // A failed run, or one without smoothing, is not judged by quality.
        assert_eq!(
            run(vec![step(4, too_stretched)], false).quality_shortfall(),
            None
        );
        assert_eq!(
            run(vec![step(1, too_stretched), step(2, too_stretched)], true).quality_shortfall(),
            None
        );
        assert_eq!(run(Vec::new(), true).quality_shortfall(), None);
    }
}
