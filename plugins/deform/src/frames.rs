//! Following a motion along its path, frame after frame.
//!
//! Every frame runs the whole method from the previous frame's mesh, as the
//! paper's Figure 1 does once:
//!
//! 1. **warp** — anisotropic FEMWARP assembled on the previous frame's mesh,
//!    boundary at this frame's targets (the symbolic factorization is
//!    reused while the connectivity stays the same);
//! 2. **untangle** — only if a triangle is inverted;
//! 3. **adapt** — collapses, splits and Delaunay flips to the carried size
//!    field ([`crate::adapt`]);
//! 4. **smooth** — Delaunay swaps and IMR smoothing rounds, the repair of
//!    the worst triangles and the high-power pass (as in one-shot runs).
//!
//! Every increment but the one that ends the path smooths less: to a looser
//! tolerance ([`PathOptions::frame_tolerance`]), and with the high-power pass
//! only when a triangle is worse than the initial mesh's worst. The next
//! increment starts from these positions and smooths on, so a full
//! convergence in every frame would mostly be redone; the last increment
//! converges as a one-shot run does. All increments use over-relaxed Newton
//! steps ([`PathOptions::relaxation`]), which the sweeps of many frames add
//! up to a faster convergence of the long-wavelength error. Measured on the
//! stirrer's 72 frames: 4.75 s to 1.65 s for the method, final IMR average
//! 1.043 to 1.041 times the initial, worst frame's maximum 1.03 to 1.05.
//! The high-power pass stops at the same change of the IMRs as the
//! `p = 2` one ([`Options::high_tolerance_scale`] = `max_power / power`):
//! the stirrer 1.41 s to 1.30 s, `particles_200k` 6.6 s to 5.7 s whole,
//! final averages within ±0.4 % and worst frames within ±4 % of the
//! initial maximum on eleven paths. An increment that does not end its
//! frame runs a single swap + smoothing round
//! ([`PathOptions::inner_rounds`]).
//!
//! **Large meshes.** From [`PathOptions::renumber_from`] vertices, every
//! adaptation starts by renumbering the mesh along a Hilbert curve
//! ([`AdaptMesh::renumber_for_locality`]), since the edits scatter
//! neighbours in memory. Every frame's FEMWARP is ordered by nested
//! dissection ([`Femwarp::dissected`]), whose analysis of the pattern the
//! adaptation changed costs half of AMD's.
//!
//! **Targets.** An increment's target edge lengths are the size field's
//! profiles at the vertices' current distances to the bodies
//! ([`crate::sizing`]: the grading travels with them), times a factor each
//! vertex carries from the input mesh (its mean edge over the profiles, in
//! [½, 2], interpolated by splits and collapses: the input is then a fixed
//! point of the adaptation), times a count control (`Runner::count_gain`:
//! feed-forward on the targets' metric area, integral and proportional on
//! the triangle count), and every adaptation ends with its count within
//! ±6 % of the input's ([`crate::adapt::CountBand`]: past it, the edges
//! furthest from their targets on the side that restores the count are
//! edited too). The control alone left one-frame runs at −10.6 % (a disc
//! squeezing a gap to 5 %), −10.5 % (an L-shaped body carried into a
//! corner) and +11.3 % (a coarse disc carried across its box), since one
//! large increment splits its stretched side long before its squeezed side
//! collapses; with the band they end at −2.4 %, +2.9 % and +5.3 %. Over
//! the stirrer's turns, the bar's strokes and pitching, a triangle turned
//! 180°, two discs orbiting, a square carried down a channel, a star
//! walking a square while it turns and three discs closing on each other
//! and back, every frame stays within −6.0 %…+5.8 %.
//!
//! **Repair at a frame's end.** An adaptation sees the increment's
//! untangled positions, before the smoothing moves them; where a gap
//! nearly closes, the smoothing then pushes interior vertices into the gap
//! and the flat triangles there are left with edges the adaptation would
//! have split or collapsed at the smoothed positions. So a frame that ends
//! with its worst triangle above [`PathOptions::repair_above`] times the
//! initial maximum is adapted and smoothed again from where it ended, at
//! most [`PathOptions::repair_passes`] times, while that helps. Measured on
//! a disc of radius 0.4 driven toward a wall (edge 0.04) to 2 %, 1 % and
//! 0.5 % of its gap of 0.6: the worst frame's maximum over the initial
//! went 1.55 → 1.12, 2.36 → 1.25, 4.29 → 1.55 in one frame and 1.30 →
//! 1.12, 2.01 → 1.12, 3.42 → 1.55 in ten. Paths whose frames end below the
//! threshold never run it.
//!
//! The smoothing also shortens edges the adaptation left just above half
//! their target: a structured square (right triangles, Gmsh's transfinite
//! 40 × 40) pressed to 46 % of its height in 9 frames ended with 98.3 % of
//! its edges within [½, 2] of their targets, the rest 0.39–0.49 of their
//! targets inside the mesh. So a frame that ends under
//! [`PathOptions::repair_on_size`] of its edges on size is repaired too,
//! and such a pass is undone when it does not raise the share or pushes
//! the worst triangle over the bound above (and over where it was): the
//! square then ends at 99.7 % (99.5 % at worst), its final IMR average
//! 0.911 → 0.902 times the initial. Of 37 paths and one-frame motions of
//! our own, three others run it and the rest are unchanged: a piston
//! pushed half its chamber's length ends at 99.98 % instead of 99.90 %;
//! the square pressed and let back in 20 frames keeps one pass and
//! undoes another (it left a triangle at 1.32 times the initial maximum),
//! its worst frame staying at 99.0 %; a graded disc's path scaled to 0.3
//! goes from 95.9 % to 96.8 % (its curved wall's edges cannot collapse),
//! its maximum from 0.88 to 1.13 times the initial.
//!
//! **Polish at the path's end.** Long paths leave the connectivity of many
//! adaptations, which the last increment's smoothing converges but does
//! not mend: a stirrer's 72 frames end at an IMR average 1.041 times the
//! initial. While the average is above [`PathOptions::polish_above`] times
//! the initial, the end is adapted and smoothed again from where it is
//! (as a repair is), with the worst-triangle repair tried on every
//! triangle above the mesh's present maximum (the smoothing raises some,
//! and their flips are valence fixes the Delaunay criterion does not
//! make), at most [`PathOptions::polish_passes`] times and while a pass
//! gains 0.1 % of the average. The adaptation is part of it: a pass of
//! swaps and smoothing alone evens out the squeezed zone ahead of a
//! carried body into edges under half their target (an ellipse's edges on
//! size 99.4 % → 98.5 %), which the adaptation collapses instead.
//! Measured, final average over the initial, before → after: the
//! stirrer's 360° in 72 frames 1.041 → 1.034 (one pass), its 720° in 144
//! frames 1.044 → 1.036, a plate spinning 360° in a tight box in 36 frames
//! 1.051 → 1.040, two discs orbiting 360° in 72 frames 1.051 → 1.038, an
//! ellipse carried 3 along while turning 270° in 60 frames 1.042 → 1.036
//! (edges on size 99.40 → 99.63 %), a disc walking a Lissajous path while
//! turning 1200° in 240 frames 1.052 → 1.040; final maxima lower, counts
//! within 1 % of before, paths that end under the threshold unchanged.
//!
//! An increment that cannot be untangled is halved, and each half gets the
//! whole method, recursively, at most [`PathOptions::max_halvings`] times.
//! The first frame may start from a smaller piece
//! ([`PathOptions::first_increment`]): after a failed one-step attempt the
//! command line starts at that attempt's first untangled sub-step (on
//! `particles_200k` this skips two attempts that fail, 0.5 s), and from
//! the furthest state its sub-steps untangled ([`PathOptions::head_start`]:
//! that state is settled by adaptation and smoothing as an increment
//! ending there would be, and the increments go on from it). On
//! `particles_1m` the one step gets a quarter of the way: two of the eight
//! increments are not redone (the whole command with its default outputs,
//! 85 s to 76 s; `particles_200k` 9.4 s to 7.3 s).
//! Targets of moving boundary vertices come from their *reference*
//! positions (where the motion's transforms apply), which splits of the
//! boundary carry exactly, so a vertex made in frame 10 is placed by the
//! motion as precisely as one of the input.

use std::sync::Arc;
use std::time::Instant;

use halfmesh::geom::{orient2d, QualityStats};

use crate::adapt::{
    adapt_keeping_mesh, AdaptError, AdaptMesh, AdaptReport, BoundaryEdits, CountBand, SizeRules,
};
use crate::femwarp::{Coefficients, Femwarp, SymbolicFactor};
use crate::kernels::area2;
use crate::motion::{bbox_diagonal, MotionError};
use crate::pipeline::{swap_and_smooth, CoefficientChoice, DeformError, HeadStart, Options};
use crate::report::Report;
use crate::sizing::SizeField;
use crate::topology::count_inverted;
use crate::untangle::LocalUntangler;

/// Where the moving boundary vertices are at a time: given the reference
/// positions of all vertices, the named groups with their vertices, and the
/// time, the targets `(vertex, position)` of the moved vertices.
pub type TargetsAt<'a> = dyn Fn(&[[f64; 2]], &[(String, Vec<u32>)], f64) -> Result<Vec<(u32, [f64; 2])>, MotionError>
    + 'a;

/// Settings of [`follow_path`].
#[derive(Clone, Debug)]
pub struct PathOptions {
    /// The method's settings (steps, optimizers, coefficients).
    pub method: Options,
    /// Size rules of the adaptation.
    pub rules: SizeRules,
    /// Hold the mesh density by splits and collapses (swaps always run).
    pub adapt: bool,
    /// How often an increment may be halved.
    pub max_halvings: usize,
    /// Smoothing tolerance of every increment but the one that ends the
    /// path (which converges to the method's own tolerance); see the module
    /// docs.
    pub frame_tolerance: f64,
    /// Most swap + smoothing rounds of an increment that does not end its
    /// frame (a halved piece, or the head of a one-step fallback): no one
    /// sees that mesh, and the frame's next increment swaps and smooths on
    /// from it. `particles_1m` in one step (seven increments in its one
    /// frame): the frame 47.5 s -> 42.4 s at 1 round instead of 6, final
    /// IMR average 1.0444 -> 1.0455 and maximum 1.307 -> 1.323 (the
    /// initial maximum is 1.417); the nine cases of the robustness sweep
    /// with such increments all still succeed, their worst frames moved by
    /// −0.02…+0.05 of the initial maximum and their final averages by at
    /// most 0.004 of the initial.
    pub inner_rounds: usize,
    /// A frame's end is repaired (see the module docs) when its largest IMR
    /// exceeds this many times the initial mesh's largest. Default 1.25:
    /// under the 1.5 that counts as a bad frame, above every frame of the
    /// bench's paths (at most 1.07).
    pub repair_above: f64,
    /// At most this many repairs per frame (default 3; the gap cases of the
    /// module docs needed one or two).
    pub repair_passes: usize,
    /// A frame's end is also repaired (see the module docs) while fewer
    /// than this share of its edges are within [½, 2] of their targets
    /// (default 0.99, the share the adaptation aims at); such a pass is
    /// undone when it raises the worst triangle above both
    /// [`PathOptions::repair_above`] times the initial maximum and where
    /// it was, or does not raise the share.
    pub repair_on_size: f64,
    /// The path's end is polished (see the module docs) while its IMR
    /// average exceeds this many times the initial average. Default 1.04:
    /// under the 1.05 the paths aim at; the bench's particles cases end
    /// at 1.03 and pay nothing.
    pub polish_above: f64,
    /// At most this many polishing passes (default 4).
    pub polish_passes: usize,
    /// Vertex count from which every adaptation starts by renumbering the
    /// mesh for memory locality ([`AdaptMesh::renumber_for_locality`]).
    /// Smaller meshes are held by the caches in any order: the stirrer's 72
    /// frames (4K vertices) take 1.39 s either way, and keep the order of
    /// their sweeps and edits, hence their figures. Default 50,000.
    pub renumber_from: usize,
    /// Over-relaxation of the smoothing's Newton steps in every increment
    /// ([`crate::smooth::SmoothOptions::relaxation`]).
    pub relaxation: f64,
    /// The share of the first frame its first increment tries, a power of
    /// ½ (others are rounded to one; 1 = the whole frame). A caller that has
    /// already seen how far the motion goes in one piece (a one-step
    /// attempt's first untangled sub-step, [`crate::Report::first_substep`])
    /// starts there instead of paying the same failures again.
    pub first_increment: f64,
    /// Where a failed one-step attempt got to ([`crate::Deformed::head_start`]):
    /// the first frame starts from these untangled positions, at their
    /// share of it, with the adaptation and smoothing of an increment that
    /// ends there. Used only where it is that state of this path: the start
    /// mesh's triangles none inverted (exact), its boundary vertices at the
    /// path's targets for that time (a linear interpolation of the
    /// boundary, as the one step's sub-steps are, is not a rotation's path),
    /// and the share a multiple of the finest increment; otherwise ignored.
    pub head_start: Option<Arc<HeadStart>>,
}

impl Default for PathOptions {
    fn default() -> Self {
        PathOptions {
            method: Options::default(),
            rules: SizeRules::default(),
            adapt: true,
            max_halvings: 7,
            frame_tolerance: 1e-3,
            inner_rounds: 1,
            repair_above: 1.25,
            repair_passes: 3,
            repair_on_size: 0.99,
            polish_above: 1.04,
            polish_passes: 4,
            renumber_from: 50_000,
            relaxation: 1.3,
            first_increment: 1.0,
            head_start: None,
        }
    }
}

impl PathOptions {
    /// The settings a path run of the command line and the Python binding
    /// uses: `method`'s steps without snapshots, splits and collapses when
    /// `adapt`, the boundary edits `boundary`, and, after a failed one-step attempt `prior`,
    /// the first increment at the share its first untangled sub-step
    /// covered, and the first frame from `head`, where its sub-steps got to.
    pub fn following(
        method: &Options,
        adapt: bool,
        boundary: BoundaryEdits,
        prior: Option<&Report>,
        head: Option<HeadStart>,
    ) -> Self {
        let mut opt = PathOptions {
            method: method.clone(),
            adapt,
            first_increment: prior.and_then(Report::first_substep).unwrap_or(1.0),
            head_start: head.map(Arc::new),
            ..PathOptions::default()
        };
        opt.method.keep_snapshots = false;
        opt.rules = opt.rules.with_boundary(boundary);
        opt
    }
}

/// What one frame did.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct FrameReport {
    /// Frame number (1 = the first step of the motion).
    pub frame: usize,
    /// Its time.
    pub time: f64,
    /// Wall seconds of the frame's method (no output).
    pub seconds: f64,
    /// Increments it took (1 unless halved; settling a head start,
    /// [`PathOptions::head_start`], counts as one).
    pub substeps: usize,
    /// Increments given up and halved.
    pub failed_substeps: usize,
    /// Repairs of the frame's end ([`PathOptions::repair_above`]).
    pub repairs: usize,
    /// Polishing passes at the path's end ([`PathOptions::polish_above`]).
    pub polishes: usize,
    /// Flips (adaptation, swaps and the worst-triangle repair).
    pub flips: usize,
    /// Edge splits.
    pub splits: usize,
    /// Edge collapses.
    pub collapses: usize,
    /// Triangles at the end of the frame.
    pub triangles: usize,
    /// Vertices at the end of the frame.
    pub vertices: usize,
    /// IMR statistics at the end of the frame.
    pub quality: QualityStats,
    /// The share of edges whose length is within [½, 2] of its target
    /// (the mean of its ends' target lengths in the frame's last
    /// adaptation); `None` when the loop does not adapt.
    pub on_size: Option<f64>,
}

/// A frame as handed to the caller: its report, the mesh, and the time
/// step since the previous frame.
pub struct FrameView<'a> {
    /// The report.
    pub report: &'a FrameReport,
    /// The mesh at the end of the frame. Its [`AdaptMesh::data`] starts
    /// with two columns: every vertex's position at the previous frame (P1
    /// interpolated for vertices made in this frame).
    pub mesh: &'a AdaptMesh,
    /// Time since the previous frame.
    pub dt: f64,
}

/// Columns of [`AdaptMesh::data`] that the loop keeps before user fields.
pub const PREVIOUS_COLUMNS: usize = 2;

/// The result of [`follow_path`].
#[derive(Clone, Debug)]
pub struct PathOutcome {
    /// The mesh after the last frame run.
    pub mesh: AdaptMesh,
    /// One report per frame run.
    pub frames: Vec<FrameReport>,
    /// True when every frame ended with no inverted triangle.
    pub success: bool,
    /// What happened, in a sentence.
    pub message: String,
}

/// `Σ area / h̄²` over the triangles, `h̄` the mean target of the corners:
/// the number of triangles the targets `h` ask for, up to a constant.
fn metric_area(x: &[[f64; 2]], tris: &[[u32; 3]], h: &[f64]) -> f64 {
    tris.iter()
        .map(|t| {
            let [a, b, c] = t.map(|v| x[v as usize]);
            let hm = (h[t[0] as usize] + h[t[1] as usize] + h[t[2] as usize]) / 3.0;
            0.5 * area2(a, b, c) / (hm * hm)
        })
        .sum()
}

/// Why an increment could not be completed.
struct Stuck {
    inverted: usize,
}

/// Per-run state of the loop.
struct Runner<'a> {
    names: &'a [(u32, String)],
    targets_at: &'a TargetsAt<'a>,
    opt: &'a PathOptions,
    worst_allowed: f64,
    symbolic: Option<SymbolicFactor>,
    field: SizeField,
    initial_triangles: usize,
    initial_average: f64,
    /// [`metric_area`] of the initial mesh's targets.
    initial_metric: f64,
    /// The integral term of [`Runner::count_gain`].
    integral: f64,
    frame: FrameReport,
    /// The path's last time: the increment that reaches it converges fully.
    end: f64,
    /// The time the current frame ends at.
    frame_end: f64,
}

/// Follows the motion through `times` (`times[0]` is the start, where
/// `start` is; one frame per later entry). `names` names the boundary tags
/// of `start.boundary`; `start.data` must begin with
/// [`PREVIOUS_COLUMNS`] columns (any values: each frame sets them). After
/// each frame, `on_frame` gets the frame (to write it); an error it returns
/// stops the run. Stops early, with `success == false` and the best mesh,
/// when an increment stays tangled after every halving.
pub fn follow_path<E: From<DeformError>>(
    start: AdaptMesh,
    names: &[(u32, String)],
    times: &[f64],
    targets_at: &TargetsAt<'_>,
    opt: &PathOptions,
    on_frame: &mut dyn FnMut(&FrameView) -> Result<(), E>,
) -> Result<PathOutcome, E> {
    if start.data.width < PREVIOUS_COLUMNS {
        return Err(DeformError::Input(format!(
            "vertex data needs at least {PREVIOUS_COLUMNS} columns for the previous positions"
        ))
        .into());
    }
    let initial = QualityStats::of(&start.positions, &start.triangles);
    // Each vertex carries how far the input mesh is from the profiles
    // there (its mean edge over the field, within [½, 2]), so that the
    // input is a fixed point of the adaptation: at rest nothing splits or
    // collapses (without it, the particles mesh at rest gained 1,242
    // splits, +5.6 %, in its first frame).
    let fitted = SizeField::fit(&start.positions, &start.triangles, &start.boundary);
    let initial_metric = metric_area(&start.positions, &start.triangles, &fitted.targets);
    let mut start = start;
    start.size_factor = fitted.factor;
    let field = fitted.field;
    let mut r = Runner {
        names,
        targets_at,
        opt,
        worst_allowed: initial.max,
        symbolic: None,
        field,
        initial_triangles: start.triangles.len().max(1),
        initial_average: initial.avg,
        initial_metric,
        integral: 1.0,
        frame: empty_frame(),
        end: times.last().copied().unwrap_or(0.0),
        frame_end: 0.0,
    };
    let mut state = start;
    let first_level = halvings_of(opt.first_increment);
    let mut frames = Vec::new();
    let mut message = String::new();
    let mut success = true;
    for (k, w) in times.windows(2).enumerate() {
        let clock = Instant::now();
        r.frame = empty_frame();
        r.frame.frame = k + 1;
        r.frame.time = w[1];
        r.frame_end = w[1];
        let width = state.data.width;
        for (v, p) in state.positions.iter().enumerate() {
            state.data.values[v * width] = p[0];
            state.data.values[v * width + 1] = p[1];
        }
        let (first_level, head) = if k == 0 {
            (first_level, opt.head_start.as_deref())
        } else {
            (0, None)
        };
        let outcome = r
            .advance(&mut state, w[0], w[1], first_level, head)
            .map_err(E::from)?;
        let f = &mut r.frame;
        f.seconds = clock.elapsed().as_secs_f64();
        f.triangles = state.triangles.len();
        f.vertices = state.positions.len();
        f.quality = QualityStats::of(&state.positions, &state.triangles);
        f.on_size = if opt.adapt {
            share_on_size(&state)
        } else {
            None
        };
        frames.push(r.frame.clone());
        on_frame(&FrameView {
            report: &r.frame,
            mesh: &state,
            dt: w[1] - w[0],
        })?;
        if let Err(s) = outcome {
            success = false;
            message = format!(
                "frame {} (time {}): {} triangles stay inverted after {} halvings; stopped there",
                k + 1,
                w[1],
                s.inverted,
                opt.max_halvings
            );
            break;
        }
    }
    if success {
        message = format!("no inverted triangle in any of {} frames", frames.len());
    }
    Ok(PathOutcome {
        mesh: state,
        frames,
        success,
        message,
    })
}

/// A polishing pass that lowers the IMR average by less than this share of
/// it is the last.
pub const POLISH_GAIN: f64 = 1e-3;

/// How many halvings of a whole take it to `share` (the nearest power of
/// ½; 0 for shares of 1 or more, or not a number).
fn halvings_of(share: f64) -> usize {
    if share.is_nan() || share >= 1.0 {
        return 0;
    }
    let k = -share.max(f64::MIN_POSITIVE).log2();
    k.round().clamp(0.0, 64.0) as usize
}

fn empty_frame() -> FrameReport {
    FrameReport {
        frame: 0,
        time: 0.0,
        seconds: 0.0,
        substeps: 0,
        failed_substeps: 0,
        repairs: 0,
        polishes: 0,
        flips: 0,
        splits: 0,
        collapses: 0,
        triangles: 0,
        vertices: 0,
        quality: QualityStats::of(&[], &[]),
        on_size: None,
    }
}

/// The share of the mesh's edges whose length is within [½, 2] of its
/// target, the mean of its ends' `size`.
pub fn on_size(
    x: &[[f64; 2]],
    triangles: &[[u32; 3]],
    boundary: &[([u32; 2], u32)],
    size: &[f64],
) -> f64 {
    // Triangle sides count an interior edge twice and a boundary edge
    // once; the boundary list adds each boundary edge a second time.
    let within = |a: u32, b: u32| {
        let (pa, pb) = (x[a as usize], x[b as usize]);
        let len = ((pa[0] - pb[0]).powi(2) + (pa[1] - pb[1]).powi(2)).sqrt();
        let h = 0.5 * (size[a as usize] + size[b as usize]);
        usize::from((0.5 * h..=2.0 * h).contains(&len))
    };
    let sides = triangles
        .iter()
        .flat_map(|t| [(t[0], t[1]), (t[1], t[2]), (t[2], t[0])]);
    let all = sides.chain(boundary.iter().map(|&([a, b], _)| (a, b)));
    let (mut edges, mut good) = (0usize, 0usize);
    for (a, b) in all {
        edges += 1;
        good += within(a, b);
    }
    if edges == 0 {
        1.0
    } else {
        good as f64 / edges as f64
    }
}

/// [`on_size`] of `m` with its own targets, or `None` while it has no
/// target per vertex (no adaptation has sized it yet).
fn share_on_size(m: &AdaptMesh) -> Option<f64> {
    (m.size.len() == m.positions.len())
        .then(|| on_size(&m.positions, &m.triangles, &m.boundary, &m.size))
}

/// The named groups of `m`: (name, vertices ascending), from its tagged
/// boundary edges.
pub fn groups_of(m: &AdaptMesh, names: &[(u32, String)]) -> Vec<(String, Vec<u32>)> {
    names
        .iter()
        .map(|(tag, name)| {
            let mut v: Vec<u32> = m
                .boundary
                .iter()
                .filter(|e| e.1 == *tag)
                .flat_map(|e| e.0)
                .collect();
            v.sort_unstable();
            v.dedup();
            (name.clone(), v)
        })
        .collect()
}

impl Runner<'_> {
    /// Moves `state` from time `t0` to `t1` with the whole method in
    /// increments, first trying `first_level` halvings of the frame. An
    /// increment that cannot be untangled is halved; after one that
    /// succeeds, the next is the largest dyadic piece starting there but no
    /// larger than the first (the right half of a halved piece, as a
    /// recursion on halves goes). `Err` leaves the best tangled mesh in
    /// `state`.
    fn advance(
        &mut self,
        state: &mut AdaptMesh,
        t0: f64,
        t1: f64,
        first_level: usize,
        head: Option<&HeadStart>,
    ) -> Result<Result<(), Stuck>, DeformError> {
        let max = self.opt.max_halvings.min(62);
        let top = first_level.min(max);
        let units = 1u64 << max;
        // Positions in units of the finest piece, so that every increment
        // starts where the last one ended and the last ends at `t1` exactly.
        let time = |p: u64| {
            if p >= units {
                t1
            } else {
                t0 + (t1 - t0) * (p as f64 / units as f64)
            }
        };
        let (mut at, mut level) = (0u64, top);
        if let Some(h) = head {
            if let Some(p) = self.head_units(state, h, units, &time)? {
                self.settle(state, h.positions.clone(), time(p))?;
                at = p;
                level = (max - (p.trailing_zeros() as usize).min(max)).max(top);
            }
        }
        while at < units {
            let end = at + (units >> level);
            match self.increment(state, time(end), level < max)? {
                Ok(()) => {
                    at = end;
                    let aligned = max - (at.trailing_zeros() as usize).min(max);
                    level = aligned.max(top);
                }
                Err(_) if level < max => {
                    self.frame.failed_substeps += 1;
                    level += 1;
                }
                Err(stuck) => return Ok(Err(stuck)),
            }
        }
        Ok(Ok(()))
    }

    /// Where `head` is on the first frame, in units of `units` finest
    /// pieces (`time` of them), if it is a state of this path (see
    /// [`PathOptions::head_start`]).
    fn head_units(
        &self,
        state: &AdaptMesh,
        head: &HeadStart,
        units: u64,
        time: &dyn Fn(u64) -> f64,
    ) -> Result<Option<u64>, DeformError> {
        let p = head.share * units as f64;
        if !(p > 0.0 && p < units as f64 && p.fract() == 0.0)
            || head.positions.len() != state.positions.len()
            || count_inverted(&head.positions, &state.triangles) > 0
        {
            return Ok(None);
        }
        let p = p as u64;
        let groups = groups_of(state, self.names);
        let mut want: Vec<Option<[f64; 2]>> = state
            .boundary_flags()
            .iter()
            .zip(&state.positions)
            .map(|(&b, &q)| b.then_some(q))
            .collect();
        for (v, q) in (self.targets_at)(&state.reference, &groups, time(p))? {
            if let Some(w) = want.get_mut(v as usize) {
                *w = Some(q);
            }
        }
        // Rounding apart, as the interpolation and the motion compute it
        // (half the diagonal is within the mesh's largest side).
        let tol = 0.5e-9 * bbox_diagonal(&state.positions);
        let on_path = want.iter().zip(&head.positions).all(|(w, q)| {
            w.is_none_or(|w| (w[0] - q[0]).abs() <= tol && (w[1] - q[1]).abs() <= tol)
        });
        Ok(on_path.then_some(p))
    }

    /// One increment of [`Runner::advance`], from the current positions to
    /// the motion at `t1`: the whole method, or `Err` when triangles stay
    /// inverted (`state` unchanged then, but for the untangler's best
    /// positions when `can_halve` is false and the run stops).
    fn increment(
        &mut self,
        state: &mut AdaptMesh,
        t1: f64,
        can_halve: bool,
    ) -> Result<Result<(), Stuck>, DeformError> {
        let method = &self.opt.method;
        let groups = groups_of(state, self.names);
        let targets = (self.targets_at)(&state.reference, &groups, t1)?;
        let fixed = state.boundary_flags();
        let mut moved = state.positions.clone();
        for &(v, p) in &targets {
            match moved.get_mut(v as usize) {
                Some(q) if fixed[v as usize] => *q = p,
                _ => {
                    return Err(DeformError::Input(format!(
                        "target vertex {v} is not a boundary vertex"
                    )))
                }
            }
        }
        let coef = match method.coefficients {
            CoefficientChoice::Auto { floor } => {
                Coefficients::from_displacements(&state.positions, &targets, floor)
            }
            CoefficientChoice::Isotropic => Coefficients::ISOTROPIC,
            CoefficientChoice::Fixed(c) => c,
        };
        let mut x = if method.steps[0] {
            let op = Femwarp::dissected(
                &state.positions,
                &state.triangles,
                &fixed,
                coef,
                self.symbolic.clone(),
            )?;
            self.symbolic = op.symbolic();
            op.solve(&moved)?
        } else {
            moved
        };
        let mut inverted = count_inverted(&x, &state.triangles);
        if inverted > 0 && method.steps[1] {
            let u = LocalUntangler::new(&state.positions, &state.triangles);
            inverted = u
                .attempt(&mut x, &fixed, &method.untangle, can_halve)
                .inverted;
        }
        if inverted > 0 {
            if !can_halve {
                state.positions = x;
            }
            return Ok(Err(Stuck { inverted }));
        }
        self.settle(state, x, t1)?;
        Ok(Ok(()))
    }

    /// The rest of an increment whose untangled positions `x` have the
    /// boundary at the motion's time `t1`: adaptation, swaps and smoothing.
    fn settle(
        &mut self,
        state: &mut AdaptMesh,
        x: Vec<[f64; 2]>,
        t1: f64,
    ) -> Result<(), DeformError> {
        self.frame.substeps += 1;
        state.positions = x;
        if self.opt.adapt && state.positions.len() >= self.opt.renumber_from {
            // The adaptation renumbers anyway; see the method's docs.
            state.renumber_for_locality();
        }
        // The adaptation and the swaps change the connectivity, so the
        // FEMWARP structure kept for halved retries of this increment is of
        // no more use; it is the largest block the loop holds between
        // warps (particles_1m, with the gaps' single precision: peak RSS
        // 945 -> 830 MB with --no-pictures, 1021 -> 986 MB with every output).
        self.symbolic = None;
        let gain = self.adapt_and_smooth(state, t1, None, self.worst_allowed)?;
        if !self.opt.adapt || t1 != self.frame_end {
            return Ok(());
        }
        self.repair(state, t1, gain)?;
        if t1 == self.end && self.opt.method.steps[3] {
            self.polish(state, gain)?;
        }
        Ok(())
    }

    /// The repair of a frame's end (see the module docs), with the count
    /// control's factor `gain` of its increment.
    fn repair(&mut self, state: &mut AdaptMesh, t1: f64, gain: f64) -> Result<(), DeformError> {
        let worst_of = |m: &AdaptMesh| QualityStats::of(&m.positions, &m.triangles).max;
        let sized = |m: &AdaptMesh| share_on_size(m).unwrap_or(1.0);
        let bound = self.opt.repair_above * self.worst_allowed;
        let (mut worst, mut inside) = (worst_of(state), sized(state));
        for _ in 0..self.opt.repair_passes {
            let for_worst = worst > bound;
            if !for_worst && inside >= self.opt.repair_on_size {
                break;
            }
            // A pass for the sizes alone must keep the worst triangle
            // under the bound (or where it was): it is undone otherwise.
            let undo = (!for_worst).then(|| (state.clone(), self.frame.clone()));
            self.frame.repairs += 1;
            // The count control already answered for this increment: its
            // factor is reused, not fed the same count again.
            self.adapt_and_smooth(state, t1, Some(gain), self.worst_allowed)?;
            let (now, now_inside) = (worst_of(state), sized(state));
            if let Some((kept, frame)) = undo {
                if now > bound.max(worst) || now_inside <= inside {
                    *state = kept;
                    self.frame = frame;
                    break;
                }
            } else if now >= worst {
                break;
            }
            (worst, inside) = (now, now_inside);
        }
        Ok(())
    }

    /// Adaptation, swaps and smoothing of `state` at the motion's time
    /// `t1`, with the count control's factor `gain` (a new one when
    /// `None`) and the worst-triangle repair of the triangles above
    /// `repair_above` ([`crate::smooth::repair_worst`]); returns the factor
    /// used.
    fn adapt_and_smooth(
        &mut self,
        state: &mut AdaptMesh,
        t1: f64,
        gain: Option<f64>,
        repair_above: f64,
    ) -> Result<f64, DeformError> {
        let method = &self.opt.method;
        let mut used = 1.0;
        let mut delaunay = None;
        if self.opt.adapt || method.steps[2] {
            let rules = if self.opt.adapt {
                self.opt.rules
            } else {
                // Swaps only: thresholds no edge meets.
                SizeRules {
                    collapse_below: 0.0,
                    split_above: f64::INFINITY,
                    ..self.opt.rules
                }
            };
            state.size = self
                .field
                .evaluate(&state.positions, &state.triangles, &state.boundary);
            // The profiles at the current distances, times the factor each
            // vertex carries from the input mesh, times the count control.
            for (h, f) in state.size.iter_mut().zip(&state.size_factor) {
                *h *= f;
            }
            used = match gain {
                Some(g) => g,
                None => self.count_gain(state),
            };
            for h in &mut state.size {
                *h *= used;
            }
            let band = self.opt.adapt.then(|| self.band());
            let (next, rep, swapper) =
                adapt_keeping_mesh(state, &rules, band).map_err(adapt_error)?;
            *state = next;
            self.count(&rep);
            // The adapted mesh is Delaunay where the adaptation left the
            // vertices: the swaps after placing new boundary vertices test
            // only around those that moved.
            let adapted = state.positions.clone();
            if rep.splits > 0 {
                self.place_new_boundary(state, t1)?;
            }
            delaunay = Some((swapper, adapted));
        }
        let fixed = state.boundary_flags();
        // Flipped triangles keep their slot's tag: tags only differ across
        // 2D groups, whose shared edges are not worth a constraint here.
        let method = self.smoothing_at(t1);
        let imp = swap_and_smooth(
            &mut state.positions,
            &mut state.triangles,
            &fixed,
            repair_above,
            &method,
            delaunay,
            t1 != self.end,
        )?;
        self.frame.flips += imp.flips;
        Ok(used)
    }

    /// The swaps' and smoothing's settings of an increment that ends at
    /// `t1` (see the module docs).
    fn smoothing_at(&self, t1: f64) -> Options {
        let mut method = self.opt.method.clone();
        method.smooth.relaxation = self.opt.relaxation;
        method.high_tolerance_scale =
            f64::from(method.max_power) / f64::from(method.smooth.power.max(1));
        if t1 != self.end {
            method.smooth.tolerance = method.smooth.tolerance.max(self.opt.frame_tolerance);
        }
        if t1 != self.frame_end {
            method.max_rounds = method.max_rounds.min(self.opt.inner_rounds.max(1));
        }
        method
    }

    /// The path's end (see the module docs): while the IMR average is above
    /// [`PathOptions::polish_above`] times the initial one, adaptation,
    /// swaps and smoothing again from where it is, with the worst-triangle
    /// repair for every triangle above the mesh's present maximum, at most
    /// [`PathOptions::polish_passes`] times and while a pass gains at least
    /// [`POLISH_GAIN`] of the average.
    fn polish(&mut self, state: &mut AdaptMesh, gain: f64) -> Result<(), DeformError> {
        let mut q = QualityStats::of(&state.positions, &state.triangles);
        for _ in 0..self.opt.polish_passes {
            if q.inverted > 0 || q.avg <= self.opt.polish_above * self.initial_average {
                break;
            }
            self.adapt_and_smooth(state, self.end, Some(gain), q.max)?;
            self.frame.polishes += 1;
            let now = QualityStats::of(&state.positions, &state.triangles);
            let gained = q.avg - now.avg >= POLISH_GAIN * q.avg;
            q = now;
            if !gained {
                break;
            }
        }
        Ok(())
    }

    /// The factor on this increment's targets `state.size` (the size field
    /// at the current positions) that holds the triangle count: a
    /// feed-forward term, the square root of the targets' metric area
    /// `Σ area / h²` over the initial one (the count the field itself
    /// implies: a squeezed gap, a grading that moves), times an integral
    /// and a proportional term on the count over the initial count (the
    /// drift the adaptation adds, splits coming sooner than collapses under
    /// the same stretch). Integral rate ½, proportional exponent 1; the
    /// proportional square the loop had before overshot when an increment
    /// changed much at once (measured on a triangle turned 180° in one
    /// frame: 2248 → 2388 → 2182 → 2536 → 1988 triangles over its four
    /// sub-steps; now within ±5 %).
    fn count_gain(&mut self, state: &AdaptMesh) -> f64 {
        let ratio = state.triangles.len() as f64 / self.initial_triangles as f64;
        self.integral *= ratio.sqrt();
        let metric = metric_area(&state.positions, &state.triangles, &state.size);
        let feed = if self.initial_metric > 0.0 && metric > 0.0 {
            (metric / self.initial_metric).sqrt()
        } else {
            1.0
        };
        feed * self.integral * ratio
    }

    /// A boundary split puts its vertex at the midpoint of the edge's
    /// current ends, a rounding away from where the motion puts the
    /// vertex's reference position. This moves such vertices onto their
    /// targets wherever every triangle around stays strictly
    /// counter-clockwise (exact), so the boundary is where the motion says.
    fn place_new_boundary(&self, state: &mut AdaptMesh, t: f64) -> Result<(), DeformError> {
        let groups = groups_of(state, self.names);
        let targets = (self.targets_at)(&state.reference, &groups, t)?;
        let off: Vec<(u32, [f64; 2])> = targets
            .into_iter()
            .filter(|&(v, p)| state.positions.get(v as usize).is_some_and(|&q| q != p))
            .collect();
        if off.is_empty() {
            return Ok(());
        }
        let mut star: Vec<Vec<[u32; 3]>> = vec![Vec::new(); off.len()];
        let mut slot = vec![u32::MAX; state.positions.len()];
        for (i, &(v, _)) in off.iter().enumerate() {
            slot[v as usize] = i as u32;
        }
        for t in &state.triangles {
            for &v in t {
                if let Some(s) = star.get_mut(slot[v as usize] as usize) {
                    s.push(*t);
                }
            }
        }
        for (i, &(v, p)) in off.iter().enumerate() {
            let old = state.positions[v as usize];
            state.positions[v as usize] = p;
            let x = &state.positions;
            let ok = star[i]
                .iter()
                .all(|t| orient2d(x[t[0] as usize], x[t[1] as usize], x[t[2] as usize]) > 0.0);
            if !ok {
                state.positions[v as usize] = old;
            }
        }
        Ok(())
    }

    /// The count band every adaptation ends within: ±6 % of the input's
    /// triangles, inside the ±10 % the loop promises.
    fn band(&self) -> CountBand {
        let n = self.initial_triangles as f64;
        CountBand {
            lo: (0.94 * n).ceil() as usize,
            hi: (1.06 * n).floor() as usize,
            collapse_below: 0.9,
            split_above: 1.1,
        }
    }

    fn count(&mut self, r: &AdaptReport) {
        self.frame.flips += r.flips;
        self.frame.splits += r.splits;
        self.frame.collapses += r.collapses;
    }
}

/// True for the vertices on the boundary of `m` (they do not move freely).
fn adapt_error(e: AdaptError) -> DeformError {
    DeformError::Input(e.to_string())
}

#[cfg(test)]
mod tests {
    use super::halvings_of;

    #[test]
    fn shares_round_to_the_nearest_power_of_a_half() {
        let cases = [
            (1.0, 0),
            (2.0, 0),
            (0.5, 1),
            (0.3, 2),
            (0.25, 2),
            (0.01, 7),
            (0.0, 64),
            (-1.0, 64),
            (f64::NAN, 0),
        ];
        for (share, k) in cases {
            assert_eq!(halvings_of(share), k, "share {share}");
        }
    }
}
