//! The four steps end to end: [`deform`] takes flat arrays and boundary
//! targets and returns the deformed mesh with its [`Report`].
//!
//! Steps 1–2 run inside the sub-step fallback: when untangling stalls with
//! inverted triangles, the motion is split into sub-steps (each a FEMWARP
//! refactorized on the previous result, then untangling). The paper
//! optimizer restarts with `k` equal sub-steps, `k` doubled up to
//! [`Options::max_substeps`]; the default one keeps the untangled prefix and
//! halves only the step that failed (down to `1 / max_substeps` of the
//! motion), which needs about half the factorizations.
//!
//! Steps 3–4 alternate (swaps let vertices redistribute, smoothing moves
//! them) until a round makes no flip, at most [`Options::max_rounds`]
//! rounds. The default optimizer then repairs the triangles worse than the
//! initial mesh's worst by flips plus local smoothing
//! ([`crate::smooth::repair_worst`], counted with the swaps) and ends with a
//! `Σ q^max_power` smoothing pass.

use std::time::Instant;

use halfmesh::geom::QualityStats;
use thiserror::Error;

use crate::femwarp::{Coefficients, Femwarp, FemwarpError, SymbolicFactor};
use crate::motion::{check_boundary, MotionError};
use crate::report::{MeshSize, Report, StepReport};
use crate::smooth::{
    imr_value, repair_worst, smooth_local, smooth_local_from, smooth_paper, SmoothOptions,
};
use crate::swap::{quality_swaps, DelaunaySwapper, SwapError};
use crate::topology::{boundary_edges, boundary_vertices, count_inverted};
use crate::untangle::{untangle_paper, LocalUntangler, UntangleOptions, UntangleReport};

/// Which optimizers steps 2 and 4 use.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Optimizer {
    /// Region Polak–Ribière+ untangling with adaptive sub-steps, Gauss–Seidel
    /// Newton smoothing, a repair of the worst triangles by flips and local
    /// smoothing, and a final high-power pass for the worst elements.
    #[default]
    Default,
    /// The paper's: Fletcher–Reeves NLCG for steps 2 and 4, Delaunay swaps.
    Paper,
}

/// FEMWARP coefficients.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum CoefficientChoice {
    /// From the boundary displacements (absolute sums), floored at the value.
    Auto {
        /// Lower bound for the smaller coefficient (0 = none).
        floor: f64,
    },
    /// α = β = 1 (classic FEMWARP).
    Isotropic,
    /// Given by the user.
    Fixed(Coefficients),
}

/// Settings of [`deform`].
#[derive(Clone, Debug)]
pub struct Options {
    /// Steps to run (1 = FEMWARP … 4 = smoothing); others are skipped.
    pub steps: [bool; 4],
    /// FEMWARP coefficients.
    pub coefficients: CoefficientChoice,
    /// Optimizers of steps 2 and 4.
    pub optimizer: Optimizer,
    /// Step 2 settings.
    pub untangle: UntangleOptions,
    /// Step 4 settings.
    pub smooth: SmoothOptions,
    /// Largest number of sub-steps the fallback tries (1 = no fallback).
    pub max_substeps: usize,
    /// The caller follows a failed attempt with increments (the frame
    /// loop's, settled by adaptation and smoothing between them): the
    /// default optimizer then halves no sub-step below half the first
    /// accepted one, where those increments do better than more halving
    /// (`particles_200k`: three attempts, 0.6 s, saved; the frame loop
    /// starts from the same state), and gives its last attempt up as
    /// early as those it could still halve (the bar moved 95 % of its gap:
    /// 1000 iterations, 0.09 s, to 54 inverted, now 400 to 75).
    pub increments_follow: bool,
    /// Most swap + smoothing rounds.
    pub max_rounds: usize,
    /// Default optimizer: after the rounds, one more smoothing pass on
    /// `Σ q^max_power` (no pass when not above `smooth.power`).
    pub max_power: i32,
    /// The high-power pass's wake tolerance over `smooth.tolerance`. A
    /// relative drop `d` of `Σ q^p` is a relative drop of about `d / p` in
    /// the star's worst `q`, so `max_power / smooth.power` stops both
    /// passes at the same change of the `q`s; the frame loop uses that. One-shot
    /// runs keep 1 (their figures on the bench; the ratio costs them at
    /// most 0.13 % of the final average IMR and saves a third of step 4
    /// on particles).
    pub high_tolerance_scale: f64,
    /// Swap by quality (max IMR of the pair) instead of Delaunay after the
    /// first round. Measured worse on the bench (bar maximum 2.34 vs 2.02),
    /// so off by default.
    pub quality_swaps: bool,
    /// Keep the mesh after every step in [`Deformed::snapshots`] (for pictures).
    pub keep_snapshots: bool,
}

impl Default for Options {
    fn default() -> Self {
        Options {
            steps: [true; 4],
            coefficients: CoefficientChoice::Auto { floor: 0.0 },
            optimizer: Optimizer::Default,
            untangle: UntangleOptions::default(),
            smooth: SmoothOptions::default(),
            max_substeps: 16,
            increments_follow: false,
            max_rounds: 6,
            max_power: 8,
            high_tolerance_scale: 1.0,
            quality_swaps: false,
            keep_snapshots: false,
        }
    }
}

impl Options {
    /// The paper's method: FR-NLCG for steps 2 (up to 5000 iterations per
    /// attempt) and 4 (30 iterations per round), Delaunay swaps only.
    pub fn paper() -> Self {
        Options {
            optimizer: Optimizer::Paper,
            untangle: UntangleOptions {
                max_iterations: 5000,
                ..UntangleOptions::default()
            },
            smooth: SmoothOptions {
                max_iterations: 30,
                ..SmoothOptions::default()
            },
            ..Options::default()
        }
    }
}

/// Why [`deform`] could not run (a mesh that stays tangled is not an error:
/// see [`Report::success`]).
#[derive(Debug, Error)]
pub enum DeformError {
    /// Bad input arrays.
    #[error("{0}")]
    Input(String),
    /// The motion is not acceptable.
    #[error(transparent)]
    Motion(#[from] MotionError),
    /// FEMWARP failed.
    #[error(transparent)]
    Femwarp(#[from] FemwarpError),
    /// Edge swaps failed.
    #[error(transparent)]
    Swap(#[from] SwapError),
}

/// Output of [`deform`].
#[derive(Clone, Debug)]
pub struct Deformed {
    /// Final positions (same vertex order as the input).
    pub positions: Vec<[f64; 2]>,
    /// Final triangles (edge swaps change them; same count).
    pub triangles: Vec<[u32; 3]>,
    /// What happened, step by step.
    pub report: Report,
    /// The mesh after each step run, when [`Options::keep_snapshots`] is set.
    pub snapshots: Vec<StepSnapshot>,
    /// When untangling failed part of the way: the furthest untangled
    /// sub-step, from which increments can go on
    /// ([`crate::frames::PathOptions::head_start`]).
    pub head_start: Option<HeadStart>,
}

/// An untangled state part of the way through a motion that failed as a
/// whole: the positions of every vertex (the input's triangles, the
/// boundary at `share` of the way from its start to its targets, by linear
/// interpolation) after the default optimizer's last accepted sub-step.
#[derive(Clone, Debug, PartialEq)]
pub struct HeadStart {
    /// How far the boundary went: a dyadic fraction in (0, 1).
    pub share: f64,
    /// Positions, in the input's vertex order.
    pub positions: Vec<[f64; 2]>,
}

/// The mesh after one step.
#[derive(Clone, Debug)]
pub struct StepSnapshot {
    /// The step's name (`femwarp`, `untangle`, `swap`, `smooth`).
    pub name: String,
    /// Positions after the step.
    pub positions: Vec<[f64; 2]>,
    /// Triangles after the step.
    pub triangles: Vec<[u32; 3]>,
}

/// Runs the selected steps. `targets` lists boundary vertices and where they
/// move; all other boundary vertices stay fixed. `progress` is called after
/// every step.
pub fn deform(
    positions: &[[f64; 2]],
    triangles: &[[u32; 3]],
    targets: &[(u32, [f64; 2])],
    opt: &Options,
) -> Result<Deformed, DeformError> {
    deform_with_progress(positions, triangles, targets, opt, &mut |_| {})
}

/// [`deform`] with a callback after each step.
pub fn deform_with_progress(
    positions: &[[f64; 2]],
    triangles: &[[u32; 3]],
    targets: &[(u32, [f64; 2])],
    opt: &Options,
    progress: &mut dyn FnMut(&StepReport),
) -> Result<Deformed, DeformError> {
    deform_observed(positions, triangles, targets, opt, progress, &mut |_| {})
}

/// [`deform_with_progress`], also handing each snapshot to `on_snapshot`
/// as soon as it is made (with [`Options::keep_snapshots`]), so that it can
/// be written while the next steps run.
pub fn deform_observed(
    positions: &[[f64; 2]],
    triangles: &[[u32; 3]],
    targets: &[(u32, [f64; 2])],
    opt: &Options,
    progress: &mut dyn FnMut(&StepReport),
    on_snapshot: &mut dyn FnMut(&StepSnapshot),
) -> Result<Deformed, DeformError> {
    let n = positions.len();
    for (i, t) in triangles.iter().enumerate() {
        if let Some(&v) = t.iter().find(|&&v| v as usize >= n) {
            return Err(DeformError::Input(format!(
                "triangle {i} refers to vertex {v}, but there are {n} vertices"
            )));
        }
    }
    if let Some(v) = positions
        .iter()
        .position(|p| !p[0].is_finite() || !p[1].is_finite())
    {
        return Err(DeformError::Input(format!(
            "vertex {v} has a non-finite coordinate"
        )));
    }
    if let Some(msg) = crate::topology::unused_vertices_error(n, triangles) {
        return Err(DeformError::Input(msg));
    }
    let fixed = boundary_vertices(n, triangles);
    let mut moved = positions.to_vec();
    for &(v, p) in targets {
        if v as usize >= n || !fixed[v as usize] {
            return Err(DeformError::Input(format!(
                "target vertex {v} is not a boundary vertex"
            )));
        }
        if !p[0].is_finite() || !p[1].is_finite() {
            return Err(DeformError::Input(format!(
                "target of vertex {v} is not finite"
            )));
        }
        moved[v as usize] = p;
    }
    check_boundary(&moved, &boundary_edges(triangles))?;
    let initial = QualityStats::of(positions, triangles);
    let coef = match opt.coefficients {
        CoefficientChoice::Auto { floor } => {
            Coefficients::from_displacements(positions, targets, floor)
        }
        CoefficientChoice::Isotropic => Coefficients::ISOTROPIC,
        CoefficientChoice::Fixed(c) => c,
    };
    let mut steps = Vec::new();
    let mut push = |s: StepReport, steps: &mut Vec<StepReport>| {
        progress(&s);
        steps.push(s);
    };
    let mut x = positions.to_vec();
    let mut tris = triangles.to_vec();
    let mut message = String::new();
    let mut snapshots = Vec::new();
    let mut head_start = None;
    let mut snap = |name: &str, x: &[[f64; 2]], t: &[[u32; 3]], out: &mut Vec<StepSnapshot>| {
        if opt.keep_snapshots {
            let s = StepSnapshot {
                name: name.into(),
                positions: x.to_vec(),
                triangles: t.to_vec(),
            };
            on_snapshot(&s);
            out.push(s);
        }
    };
    if opt.steps[0] {
        // The single-step FEMWARP state the step-1 report describes: the
        // first solve of either fallback.
        let mut first = |x: &[[f64; 2]]| snap("femwarp", x, triangles, &mut snapshots);
        let on_first: OnFirst = opt.keep_snapshots.then_some(&mut first);
        let Warped {
            femwarp: s1,
            untangle: s2,
            positions: best,
            head,
        } = match opt.optimizer {
            Optimizer::Default => warp_and_untangle_adaptive(
                positions, triangles, &fixed, &moved, coef, opt, on_first,
            )?,
            Optimizer::Paper => {
                warp_and_untangle(positions, triangles, &fixed, &moved, coef, opt, on_first)?
            }
        };
        x = best;
        head_start = head;
        push(s1, &mut steps);
        if let Some(s2) = s2 {
            push(s2, &mut steps);
            snap("untangle", &x, &tris, &mut snapshots);
        }
    } else {
        for &(v, p) in targets {
            x[v as usize] = p;
        }
    }
    let tangled = count_inverted(&x, &tris);
    if tangled > 0 {
        message =
            format!("{tangled} triangles remain inverted after untangling; steps 3-4 skipped");
    } else {
        let r = swap_and_smooth(&mut x, &mut tris, &fixed, initial.max, opt, None, false)?;
        if let Some((p, t)) = &r.first_swap_mesh {
            snap("swap", p, t, &mut snapshots);
        }
        if opt.steps[2] {
            let mut d = serde_json::Map::new();
            d.insert("rounds".into(), r.rounds.into());
            push(
                StepReport {
                    step: 3,
                    name: "swap".into(),
                    seconds: r.swap_seconds,
                    iterations: r.flips,
                    quality: r.first_swap.unwrap_or_else(|| QualityStats::of(&x, &tris)),
                    details: d,
                },
                &mut steps,
            );
        }
        if opt.steps[3] {
            let mut d = serde_json::Map::new();
            d.insert("rounds".into(), r.rounds.into());
            push(
                StepReport {
                    step: 4,
                    name: "smooth".into(),
                    seconds: r.smooth_seconds,
                    iterations: r.smooth_iterations,
                    quality: QualityStats::of(&x, &tris),
                    details: d,
                },
                &mut steps,
            );
        }
    }
    if opt.steps[3] && steps.last().is_some_and(|s| s.step == 4) {
        snap("smooth", &x, &tris, &mut snapshots);
    }
    let inverted = count_inverted(&x, &tris);
    let success = inverted == 0;
    if success && message.is_empty() {
        message = "no inverted triangle".into();
    }
    if success {
        head_start = None;
    }
    let report = Report {
        mesh: MeshSize {
            triangles: tris.len(),
            vertices: n,
        },
        initial,
        steps,
        frames: Vec::new(),
        success,
        message,
    };
    Ok(Deformed {
        positions: x,
        triangles: tris,
        report,
        snapshots,
        head_start,
    })
}

/// Positions and triangles.
pub(crate) type FlatMesh = (Vec<[f64; 2]>, Vec<[u32; 3]>);

/// What [`swap_and_smooth`] did.
pub(crate) struct Improved {
    /// Flips (Delaunay rounds and the worst-triangle repair).
    pub flips: usize,
    /// Swap + smoothing rounds run.
    pub rounds: usize,
    /// Smoothing sweeps or iterations.
    pub smooth_iterations: usize,
    /// Seconds in swaps (and the repair).
    pub swap_seconds: f64,
    /// Seconds in smoothing.
    pub smooth_seconds: f64,
    /// Quality right after the first swap round.
    pub first_swap: Option<QualityStats>,
    /// The mesh after the first swap round, when snapshots are kept.
    pub first_swap_mesh: Option<FlatMesh>,
}

/// Steps 3–4 on an untangled mesh: Delaunay swaps and smoothing alternate
/// until a round makes no flip (at most [`Options::max_rounds`]); the
/// default optimizer then repairs the triangles worse than `worst_allowed`
/// and ends with a `Σ q^max_power` pass. A `delaunay` swapper comes with
/// the positions at which its mesh is constrained Delaunay (it was just
/// adapted): the first round's swaps are skipped when those are `x`, and
/// test only around the vertices that moved since otherwise; later rounds
/// use it too. An `intermediate`
/// frame of a path skips the high-power pass when no triangle is worse
/// than `worst_allowed`.
pub(crate) fn swap_and_smooth(
    x: &mut [[f64; 2]],
    tris: &mut Vec<[u32; 3]>,
    fixed: &[bool],
    worst_allowed: f64,
    opt: &Options,
    delaunay: Option<(DelaunaySwapper, Vec<[f64; 2]>)>,
    intermediate: bool,
) -> Result<Improved, DeformError> {
    let n = x.len();
    let skip_first_swap = delaunay
        .as_ref()
        .is_some_and(|(_, at)| at.as_slice() == &*x);
    let (swap_on, smooth_on) = (opt.steps[2], opt.steps[3]);
    let mut out = Improved {
        flips: 0,
        rounds: 0,
        smooth_iterations: 0,
        swap_seconds: 0.0,
        smooth_seconds: 0.0,
        first_swap: None,
        first_swap_mesh: None,
    };
    let mut changed = vec![true; n];
    let rounds_max = if swap_on && smooth_on {
        opt.max_rounds.max(1)
    } else {
        1
    };
    // The swapper with the positions of its last triangulation: a later
    // swap tests only the neighbourhoods of the vertices smoothing moved.
    let mut swapper = delaunay;
    for round in 0..rounds_max {
        out.rounds += 1;
        let mut f_round = 0;
        if swap_on && !(round == 0 && skip_first_swap) {
            let t = Instant::now();
            // Optionally swap by quality after the first round (the
            // Delaunay criterion would undo those flips every round).
            let s = if opt.quality_swaps && round > 0 {
                swapper = None;
                quality_swaps(x, tris)?
            } else {
                match swapper.as_mut() {
                    Some((sw, last)) => {
                        let moved: Vec<bool> =
                            x.iter().zip(last.iter()).map(|(p, q)| p != q).collect();
                        let s = sw.swap_after_moves(x, &moved)?;
                        last.copy_from_slice(x);
                        s
                    }
                    None => {
                        let mut sw = DelaunaySwapper::new(x, tris)?;
                        let s = sw.swap(x)?;
                        swapper = Some((sw, x.to_vec()));
                        s
                    }
                }
            };
            changed = changed_vertices(n, tris, &s.triangles);
            *tris = s.triangles;
            f_round += s.flips;
            out.swap_seconds += t.elapsed().as_secs_f64();
            out.flips += f_round;
            if out.first_swap.is_none() {
                out.first_swap = Some(QualityStats::of(x, tris));
                if opt.keep_snapshots {
                    out.first_swap_mesh = Some((x.to_vec(), tris.clone()));
                }
            }
        }
        if swap_on && round > 0 && f_round == 0 {
            break;
        }
        if smooth_on {
            let t = Instant::now();
            // After the first round only the neighbourhoods of flipped
            // edges need smoothing again (others were converged).
            let start = (round > 0 && swap_on).then_some(changed.as_slice());
            let r = match opt.optimizer {
                Optimizer::Default => smooth_local_from(x, tris, fixed, &opt.smooth, start),
                Optimizer::Paper => smooth_paper(x, tris, fixed, &opt.smooth),
            };
            out.smooth_seconds += t.elapsed().as_secs_f64();
            out.smooth_iterations += r.iterations;
        }
    }
    if swap_on && smooth_on && opt.optimizer == Optimizer::Default {
        // Flips that smoothing makes worthwhile, for the triangles worse
        // than the initial mesh's worst (counted with the swaps).
        let t = Instant::now();
        let (f, _) = repair_worst(x, tris, fixed, worst_allowed, opt.max_power);
        out.flips += f;
        out.swap_seconds += t.elapsed().as_secs_f64();
    }
    // An intermediate frame needs the pass only where a triangle is worse
    // than the initial worst (the next frame smooths on anyway).
    let skip_high = intermediate
        && tris.iter().all(|t| {
            imr_value(x[t[0] as usize], x[t[1] as usize], x[t[2] as usize])
                .is_some_and(|q| q <= worst_allowed)
        });
    if !skip_high
        && smooth_on
        && opt.optimizer == Optimizer::Default
        && opt.max_power > opt.smooth.power
    {
        // A last pass on Σ q^p with a high p pulls the worst elements down.
        let t = Instant::now();
        let hi = SmoothOptions {
            power: opt.max_power,
            tolerance: opt.smooth.tolerance * opt.high_tolerance_scale,
            ..opt.smooth
        };
        out.smooth_iterations += smooth_local(x, tris, fixed, &hi).iterations;
        out.smooth_seconds += t.elapsed().as_secs_f64();
    }
    Ok(out)
}

/// Vertices of the triangles of `new` whose slot held another vertex set
/// in `old`. The swaps keep every unflipped triangle in its slot (the
/// half-edge mesh keeps its face handles), so this is the set of triangles
/// the flips made, found without sorting; a reordering would only mark
/// more vertices (more smoothing), never fewer.
fn changed_vertices(n: usize, old: &[[u32; 3]], new: &[[u32; 3]]) -> Vec<bool> {
    let key = |t: &[u32; 3]| {
        let mut k = *t;
        k.sort_unstable();
        k
    };
    let mut out = vec![false; n];
    for (i, t) in new.iter().enumerate() {
        if old.get(i).is_none_or(|o| key(o) != key(t)) {
            for &v in t {
                out[v as usize] = true;
            }
        }
    }
    out
}

/// FEMWARP report, untangling report, best positions.
/// Shown the positions of the first FEMWARP solve (the single-step one).
type OnFirst<'a> = Option<&'a mut dyn FnMut(&[[f64; 2]])>;

/// What steps 1–2 hand on.
struct Warped {
    femwarp: StepReport,
    untangle: Option<StepReport>,
    /// The best positions found.
    positions: Vec<[f64; 2]>,
    /// The furthest untangled sub-step, when the whole motion was not.
    head: Option<HeadStart>,
}

/// Positions a fraction `f` of the way from `init` to `moved`.
fn partway(init: &[[f64; 2]], moved: &[[f64; 2]], f: f64) -> Vec<[f64; 2]> {
    init.iter()
        .zip(moved)
        .map(|(p, q)| [p[0] + f * (q[0] - p[0]), p[1] + f * (q[1] - p[1])])
        .collect()
}

/// Steps 1–2 bookkeeping shared by both sub-step fallbacks: FEMWARP solves
/// (one symbolic analysis for all: connectivity and fixed set never change
/// here), times, iterations and the single-step FEMWARP's figures.
struct WarpLog<'a> {
    tris: &'a [[u32; 3]],
    fixed: &'a [bool],
    coef: Coefficients,
    symbolic: Option<SymbolicFactor>,
    /// The last operator and the positions it was assembled on: a sub-step
    /// retried with half the length starts from the same state, so its
    /// operator is this one again (only the solve differs).
    last: Option<(Vec<[f64; 2]>, Femwarp)>,
    femwarp_time: f64,
    untangle_time: f64,
    untangle_it: usize,
    first: Option<(QualityStats, serde_json::Map<String, serde_json::Value>)>,
    /// Shown the first solve's positions (the single-step FEMWARP).
    on_first: OnFirst<'a>,
}

impl<'a> WarpLog<'a> {
    fn new(
        tris: &'a [[u32; 3]],
        fixed: &'a [bool],
        coef: Coefficients,
        on_first: OnFirst<'a>,
    ) -> Self {
        WarpLog {
            tris,
            fixed,
            coef,
            symbolic: None,
            last: None,
            femwarp_time: 0.0,
            untangle_time: 0.0,
            untangle_it: 0,
            first: None,
            on_first,
        }
    }

    /// FEMWARP with the operator assembled on `from`, boundary at `target`.
    fn warp(
        &mut self,
        from: &[[f64; 2]],
        target: &[[f64; 2]],
    ) -> Result<Vec<[f64; 2]>, DeformError> {
        let t = Instant::now();
        // A stale operator is dropped before the next is built: one factor
        // alive at a time.
        let (at, op) = match self.last.take().filter(|(at, _)| at.as_slice() == from) {
            Some(cached) => cached,
            None => {
                let op = Femwarp::with_symbolic(
                    from,
                    self.tris,
                    self.fixed,
                    self.coef,
                    self.symbolic.clone(),
                )?;
                if self.symbolic.is_none() {
                    self.symbolic = op.symbolic();
                }
                (from.to_vec(), op)
            }
        };
        let x = op.solve(target)?;
        self.femwarp_time += t.elapsed().as_secs_f64();
        if self.first.is_none() {
            let mut d = serde_json::Map::new();
            d.insert("alpha".into(), self.coef.alpha.into());
            d.insert("beta".into(), self.coef.beta.into());
            d.insert("assemble_seconds".into(), op.timings.assemble.into());
            d.insert("factor_seconds".into(), op.timings.factor.into());
            self.first = Some((QualityStats::of(&x, self.tris), d));
            if let Some(f) = self.on_first.take() {
                f(&x);
            }
        }
        self.last = Some((at, op));
        Ok(x)
    }

    /// Runs one untangling attempt, counting its time and iterations.
    fn untangle(&mut self, run: impl FnOnce() -> UntangleReport) -> UntangleReport {
        let t = Instant::now();
        let r = run();
        self.untangle_time += t.elapsed().as_secs_f64();
        self.untangle_it += r.iterations;
        r
    }

    /// The step-1 report (the single-step FEMWARP's quality, as in the
    /// paper's tables; its time covers every FEMWARP solve) and, when step 2
    /// ran, its report on the final positions `x` with `details`.
    fn finish(
        self,
        init: &[[f64; 2]],
        x: Vec<[f64; 2]>,
        opt: &Options,
        details: serde_json::Map<String, serde_json::Value>,
        head: Option<HeadStart>,
    ) -> Warped {
        let (q1, d1) = self
            .first
            .unwrap_or_else(|| (QualityStats::of(init, self.tris), Default::default()));
        let s1 = StepReport {
            step: 1,
            name: "femwarp".into(),
            seconds: self.femwarp_time,
            iterations: 1,
            quality: q1,
            details: d1,
        };
        let s2 = opt.steps[1].then(|| StepReport {
            step: 2,
            name: "untangle".into(),
            seconds: self.untangle_time,
            iterations: self.untangle_it,
            quality: QualityStats::of(&x, self.tris),
            details,
        });
        Warped {
            femwarp: s1,
            untangle: s2,
            positions: x,
            head,
        }
    }
}

/// Steps 1 and 2 of the paper optimizer with its sub-step fallback: `k`
/// equal sub-steps, `k` doubled while untangling fails. Returns the reports
/// and the best positions found (fewest inverted triangles).
fn warp_and_untangle<'a>(
    init: &[[f64; 2]],
    tris: &'a [[u32; 3]],
    fixed: &'a [bool],
    moved: &[[f64; 2]],
    coef: Coefficients,
    opt: &Options,
    on_first: OnFirst<'a>,
) -> Result<Warped, DeformError> {
    let mut log = WarpLog::new(tris, fixed, coef, on_first);
    let mut best: Option<(usize, Vec<[f64; 2]>, usize)> = None;
    let mut k = 1usize;
    loop {
        let mut x = init.to_vec();
        let (mut left, mut reached) = (0, 0);
        for j in 1..=k {
            x = log.warp(&x, &partway(init, moved, j as f64 / k as f64))?;
            reached = j;
            if !opt.steps[1] {
                break;
            }
            left = log
                .untangle(|| untangle_paper(init, &mut x, tris, fixed, &opt.untangle))
                .inverted;
            if left > 0 {
                break;
            }
        }
        if !opt.steps[1] {
            left = count_inverted(&x, tris);
        }
        // Only an attempt that reached the whole motion has the boundary at
        // its targets (the first, k = 1, always does).
        if reached == k && best.as_ref().is_none_or(|b| left < b.0) {
            best = Some((left, x, k));
        }
        if left == 0 || !opt.steps[1] || k * 2 > opt.max_substeps {
            break;
        }
        k *= 2;
    }
    let (_, x, k) = best.unwrap_or((usize::MAX, init.to_vec(), 1));
    let mut d = serde_json::Map::new();
    d.insert("substeps".into(), k.into());
    Ok(log.finish(init, x, opt, d, None))
}

/// Steps 1 and 2 of the default optimizer, with an adaptive sub-step
/// fallback: the motion is advanced from the last untangled state by a
/// fraction `h` of the whole (first 1); a sub-step that cannot be untangled
/// is retried from the same state with `h` halved, down to
/// `1 / max_substeps`. Unlike restarting with twice as many equal sub-steps
/// (the paper optimizer's fallback), the untangled prefix of the motion is
/// never redone. Same outputs as [`warp_and_untangle`]; the step-2 details
/// say how many sub-steps were accepted and how many attempts failed.
fn warp_and_untangle_adaptive<'a>(
    init: &[[f64; 2]],
    tris: &'a [[u32; 3]],
    fixed: &'a [bool],
    moved: &[[f64; 2]],
    coef: Coefficients,
    opt: &Options,
    on_first: OnFirst<'a>,
) -> Result<Warped, DeformError> {
    let mut log = WarpLog::new(tris, fixed, coef, on_first);
    // Fewest inverted among the attempts that reached the whole motion
    // (the boundary at its targets): what is returned if all fail.
    let mut best_full: Option<(usize, Vec<[f64; 2]>)> = None;
    let min_h = 1.0 / opt.max_substeps.max(1) as f64;
    let untangler = LocalUntangler::new(init, tris);
    let (mut done, mut h) = (0.0f64, 1.0f64);
    let mut state = init.to_vec();
    let (mut accepted, mut failed) = (0usize, 0usize);
    let mut first_h = None;
    let mut result = None;
    while result.is_none() {
        let f = (done + h).min(1.0);
        let mut x = log.warp(&state, &partway(init, moved, f))?;
        if !opt.steps[1] {
            let left = count_inverted(&x, tris);
            result = Some((left, x));
            break;
        }
        // A finer sub-step remains possible: give a hopeless attempt up early.
        let floor = match first_h {
            Some(first) if opt.increments_follow => min_h.max(0.5 * first),
            _ => min_h,
        };
        let can_halve = h * 0.5 >= floor * (1.0 - 1e-12);
        // With increments to follow, even the last attempt has a fallback.
        let give_up = can_halve || opt.increments_follow;
        let r = log.untangle(|| untangler.attempt(&mut x, fixed, &opt.untangle, give_up));
        let whole = f >= 1.0;
        if whole && best_full.as_ref().is_none_or(|b| r.inverted < b.0) {
            best_full = Some((r.inverted, x.clone()));
        }
        if r.inverted == 0 {
            accepted += 1;
            first_h.get_or_insert(h);
            done = f;
            state = x;
            if whole {
                result = Some((0, state.clone()));
            }
        } else if can_halve {
            failed += 1;
            h *= 0.5;
        } else {
            failed += 1;
            result = best_full.take();
            if result.is_none() {
                // No attempt reached the whole motion: untangle the
                // single-step FEMWARP as far as possible.
                let mut x = log.warp(init, moved)?;
                let r = log.untangle(|| untangler.attempt(&mut x, fixed, &opt.untangle, false));
                result = Some((r.inverted, x));
            }
        }
    }
    let (left, x) = result.unwrap_or((usize::MAX, init.to_vec()));
    let head = (left > 0 && done > 0.0 && done < 1.0).then_some(HeadStart {
        share: done,
        positions: state,
    });
    let mut d = serde_json::Map::new();
    d.insert("substeps".into(), accepted.into());
    d.insert("failed_substeps".into(), failed.into());
    if let Some(h) = first_h {
        d.insert("first_substep".into(), h.into());
    }
    Ok(log.finish(init, x, opt, d, head))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A square [0, 4]² with a square hole [1.5, 2.5]²: eight triangles,
    /// no interior vertex — enough to exercise the input checks.
    fn annulus() -> (Vec<[f64; 2]>, Vec<[u32; 3]>) {
        let p = vec![
            [0.0, 0.0],
            [4.0, 0.0],
            [4.0, 4.0],
            [0.0, 4.0],
            [1.5, 1.5],
            [2.5, 1.5],
            [2.5, 2.5],
            [1.5, 2.5],
        ];
        let t = vec![
            [0, 1, 5],
            [0, 5, 4],
            [1, 2, 6],
            [1, 6, 5],
            [2, 3, 7],
            [2, 7, 6],
            [3, 0, 4],
            [3, 4, 7],
        ];
        (p, t)
    }

    #[test]
    fn rejects_bad_targets_and_crossing_boundaries() {
        let (p, t) = annulus();
        let opt = Options::default();
        assert!(matches!(
            deform(&p, &t, &[(99, [0.0, 0.0])], &opt),
            Err(DeformError::Input(_))
        ));
        // The hole pushed through the right wall.
        let through: Vec<(u32, [f64; 2])> = (4..8)
            .map(|v| (v, [p[v as usize][0] + 2.0, p[v as usize][1]]))
            .collect();
        assert!(matches!(
            deform(&p, &t, &through, &opt),
            Err(DeformError::Motion(MotionError::SelfIntersection { .. }))
        ));
        // A small move of the hole works and reports success honestly.
        let small: Vec<(u32, [f64; 2])> = (4..8)
            .map(|v| (v, [p[v as usize][0] + 0.3, p[v as usize][1]]))
            .collect();
        let d = deform(&p, &t, &small, &opt).unwrap();
        assert_eq!(
            d.report.success,
            count_inverted(&d.positions, &d.triangles) == 0
        );
        assert_eq!(d.positions[4], [1.8, 1.5]);
    }
}
