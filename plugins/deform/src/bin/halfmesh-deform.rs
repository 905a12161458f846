//! `halfmesh-deform`: move the boundary of a planar mesh and let the interior
//! follow (anisotropic FEMWARP, untangling, Delaunay swaps, IMR smoothing).
//!
//! Exit codes: 0 success, 1 invalid input, 2 usage, 3 the mesh could not be
//! untangled (the best mesh is written and the report says how many
//! triangles stay inverted).

use clap::{Args, Parser, Subcommand, ValueEnum};
use halfmesh::geom::QualityStats;
use halfmesh::io::animation::AnimationWriter;
use halfmesh::io::histogram::Distribution;
use halfmesh::io::vtk::VtkExtras;
use halfmesh::io::{self, MeshData};
use halfmesh_deform::adapt::{AdaptMesh, BoundaryEdits};
use halfmesh_deform::femwarp::Coefficients;
use halfmesh_deform::frames::{follow_path, FrameView, PathOptions, TargetsAt};
use halfmesh_deform::motion::{targets_from_csv, Motion, MovePath, Transform, MAX_FRAMES};
use halfmesh_deform::output::{
    deform_and_write, write_final_snapshot, zoom_window, OutputOptions, Snapshot,
};
use halfmesh_deform::path::{
    displacement, fields_of, motion_targets, to_mesh_data, velocity, Field, Source,
};
use halfmesh_deform::pipeline::{deform_with_progress, CoefficientChoice, HeadStart, Options};
use halfmesh_deform::report::{MeshSize, Report, StepReport};
use halfmesh_deform::{demo, Deformed};
use indicatif::{ProgressBar, ProgressStyle};
use rayon::prelude::*;
use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Duration;

#[derive(Parser)]
#[command(
    name = "halfmesh-deform",
    version,
    about = "Deform a planar triangle mesh after a large boundary motion: no inverted triangle, \
             nearly the initial quality",
    args_conflicts_with_subcommands = true
)]
struct Cli {
    #[command(subcommand)]
    command: Option<Command>,
    /// The mesh (Gmsh MSH with named boundary groups; OBJ/VTK/glTF work with a
    /// CSV or mesh motion).
    mesh: Option<PathBuf>,
    /// The motion: `motion.json` (moves of named boundary groups), a CSV of
    /// `vertex,x,y` targets, or a mesh with the same vertices whose boundary
    /// positions are the targets.
    motion: Option<PathBuf>,
    /// Output folder (created if missing).
    #[arg(short, long)]
    output: Option<PathBuf>,
    #[command(flatten)]
    common: Common,
}

#[derive(Subcommand)]
enum Command {
    /// Mesh a built-in domain and move it: `bar` (default), the paper's
    /// moving bar, 80% of its gap up in one step; `stirrer`, an ellipse in a
    /// box turned 720° in 144 frames.
    Demo {
        /// Which demo.
        #[arg(value_enum, default_value_t = DemoCase::Bar)]
        case: DemoCase,
        /// Output folder.
        #[arg(short, long, default_value = "halfmesh-demo")]
        output: PathBuf,
        #[command(flatten)]
        common: Common,
    },
}

/// A run on files.
struct RunArgs {
    mesh: PathBuf,
    motion: PathBuf,
    output: PathBuf,
    common: Common,
}

#[derive(Args, Clone)]
struct Common {
    /// Steps to run, comma-separated (1 FEMWARP, 2 untangle, 3 swaps, 4 smoothing).
    #[arg(long, value_delimiter = ',', default_values_t = vec![1, 2, 3, 4])]
    steps: Vec<u8>,
    /// Classic isotropic FEMWARP (alpha = beta = 1).
    #[arg(long, conflicts_with_all = ["alpha", "beta"])]
    isotropic: bool,
    /// FEMWARP coefficient of -u_xx (with --beta).
    #[arg(long, requires = "beta")]
    alpha: Option<f64>,
    /// FEMWARP coefficient of -u_yy (with --alpha).
    #[arg(long, requires = "alpha")]
    beta: Option<f64>,
    /// Optimizers of steps 2 and 4.
    #[arg(long, value_enum, default_value_t = OptimizerArg::Fast)]
    optimizer: OptimizerArg,
    /// Print the report as JSON on stdout instead of the table.
    #[arg(long)]
    json: bool,
    /// Also write SVG pictures.
    #[arg(long)]
    svg: bool,
    /// Write no pictures (VTK, report and mesh only).
    #[arg(long)]
    no_pictures: bool,
    /// Follow the motion along its path in this many frames (overrides the
    /// motion file's "frames"; 1 = one step, with a path fallback).
    #[arg(long, value_parser = clap::value_parser!(u64).range(1..=MAX_FRAMES as u64))]
    frames: Option<u64>,
    /// A valid one-step mesh stands behind this run: a failure prints
    /// nothing (the caller writes that mesh again instead).
    #[arg(skip)]
    one_step_behind: bool,
    /// Along a path, keep the vertex set: no splits or collapses (swaps only).
    #[arg(long)]
    no_adapt: bool,
}

#[derive(Clone, Copy, PartialEq, Eq, ValueEnum)]
enum DemoCase {
    /// The moving bar (one step).
    Bar,
    /// The turning stirrer (144 frames).
    Stirrer,
}

#[derive(Clone, Copy, PartialEq, Eq, ValueEnum)]
enum OptimizerArg {
    /// Region PR+ untangling, Gauss-Seidel Newton smoothing (measured faster and better).
    Fast,
    /// The paper's Fletcher-Reeves NLCG for steps 2 and 4.
    Paper,
}

/// A failure with its exit code.
struct Failure {
    code: u8,
    message: String,
}

impl From<halfmesh_deform::DeformError> for Failure {
    fn from(e: halfmesh_deform::DeformError) -> Self {
        invalid(e)
    }
}

fn invalid(message: impl std::fmt::Display) -> Failure {
    Failure {
        code: 1,
        message: message.to_string(),
    }
}

fn main() -> ExitCode {
    halfmesh::io::silence_contained_parser_panics();
    let cli = Cli::parse();
    let result = match (cli.command, cli.mesh, cli.motion, cli.output) {
        (
            Some(Command::Demo {
                case: DemoCase::Bar,
                output,
                common,
            }),
            ..,
        ) => run_demo(&output, &common),
        (
            Some(Command::Demo {
                case: DemoCase::Stirrer,
                output,
                common,
            }),
            ..,
        ) => run_stirrer(&output, &common),
        (None, Some(mesh), Some(motion), Some(output)) => run_files(&RunArgs {
            mesh,
            motion,
            output,
            common: cli.common,
        }),
        _ => Err(Failure {
            code: 2,
            message: "give MESH MOTION -o OUTDIR, or `demo` (see --help)".into(),
        }),
    };
    match result {
        Ok(code) => ExitCode::from(code),
        Err(f) => {
            eprintln!("halfmesh-deform: error: {}", f.message);
            ExitCode::from(f.code)
        }
    }
}

fn options(c: &Common) -> Result<Options, Failure> {
    let mut opt = match c.optimizer {
        OptimizerArg::Fast => Options::default(),
        OptimizerArg::Paper => Options::paper(),
    };
    opt.steps = [false; 4];
    for &s in &c.steps {
        match s {
            1..=4 => opt.steps[s as usize - 1] = true,
            _ => {
                return Err(Failure {
                    code: 2,
                    message: format!("--steps: {s} is not a step (1 to 4)"),
                })
            }
        }
    }
    if c.isotropic {
        opt.coefficients = CoefficientChoice::Isotropic;
    } else if let (Some(alpha), Some(beta)) = (c.alpha, c.beta) {
        if !(alpha >= 0.0
            && beta >= 0.0
            && alpha + beta > 0.0
            && alpha.is_finite()
            && beta.is_finite())
        {
            return Err(Failure {
                code: 2,
                message: "--alpha and --beta must be finite, non-negative and not both zero".into(),
            });
        }
        opt.coefficients = CoefficientChoice::Fixed(Coefficients { alpha, beta });
    }
    Ok(opt)
}

/// Named boundary groups of a mesh file: (name, vertices).
fn groups_of(mesh: &MeshData) -> Vec<(String, Vec<u32>)> {
    let mut tags: Vec<u32> = mesh.line_tags.clone();
    tags.sort_unstable();
    tags.dedup();
    tags.into_iter()
        .filter(|&t| t != 0)
        .map(|t| {
            let name = mesh
                .group_name(1, t)
                .map(str::to_owned)
                .unwrap_or_else(|| t.to_string());
            (name, mesh.line_vertices(t))
        })
        .collect()
}

fn run_files(run: &RunArgs) -> Result<u8, Failure> {
    let opt = options(&run.common)?;
    let final_name = run
        .mesh
        .extension()
        .and_then(|e| e.to_str())
        .map(|e| format!("deformed.{e}"));
    let inputs = vec![run.mesh.clone(), run.motion.clone()];
    refuse_overwriting_inputs(&run.output, &inputs, final_name.as_deref())?;
    let (mut mesh, fields) = read_mesh(&run.mesh)?;
    if !mesh.is_planar() {
        return Err(invalid(format!(
            "{}: the mesh is not planar (some z is not 0)",
            run.mesh.display()
        )));
    }
    if let Some(msg) =
        halfmesh_deform::topology::unused_vertices_error(mesh.positions.len(), &mesh.triangles)
    {
        return Err(invalid(format!("{}: {msg}", run.mesh.display())));
    }
    let reversed = counter_clockwise(&mut mesh, &run.mesh)?;
    let inside = halfmesh_deform::path::drop_interior_lines(&mut mesh);
    for (name, n) in &inside {
        eprintln!(
            "halfmesh-deform: note: {}: {n} line element{} of group {name:?} lie inside the domain, not on its boundary; only boundary groups are kept and moved, so {} left out",
            run.mesh.display(),
            if *n == 1 { "" } else { "s" },
            if *n == 1 { "it is" } else { "they are" },
        );
    }
    let positions = mesh.positions_2d();
    let groups = groups_of(&mesh);
    let ext = run
        .motion
        .extension()
        .and_then(|e| e.to_str())
        .unwrap_or("")
        .to_ascii_lowercase();
    let read_text =
        |p: &Path| std::fs::read_to_string(p).map_err(|e| invalid(format!("{}: {e}", p.display())));
    let with_path =
        |e: halfmesh_deform::motion::MotionError| invalid(format!("{}: {e}", run.motion.display()));
    let edges = halfmesh_deform::topology::boundary_edges(&mesh.triangles);
    let source = match ext.as_str() {
        "json" => {
            let m = Motion::from_json(&read_text(&run.motion)?).map_err(with_path)?;
            if let Some(mv) = m.moves.iter().find(|mv| {
                inside.iter().any(|(n, _)| *n == mv.boundary)
                    && groups.iter().all(|(n, _)| *n != mv.boundary)
            }) {
                return Err(invalid(format!(
                    "{}: the move of group {:?}: its lines lie inside the domain, not on its boundary; only boundary groups can move",
                    run.motion.display(),
                    mv.boundary
                )));
            }
            let slides = m.slides(&positions, &edges, &groups);
            Source::Motion(Box::new(m), slides)
        }
        "csv" => Source::Targets(
            targets_from_csv(&read_text(&run.motion)?, positions.len()).map_err(with_path)?,
        ),
        _ => {
            let mut other = io::read(&run.motion, None).map_err(invalid)?;
            if reversed {
                halfmesh_deform::topology::reverse(&mut other.triangles);
            }
            if other.positions.len() != positions.len() || other.triangles != mesh.triangles {
                return Err(invalid(format!(
                    "{}: a target mesh must have the same vertices and triangles as {}",
                    run.motion.display(),
                    run.mesh.display()
                )));
            }
            let boundary =
                halfmesh_deform::topology::boundary_vertices(positions.len(), &mesh.triangles);
            Source::Targets(
                (0..positions.len())
                    .filter(|&v| boundary[v])
                    .map(|v| (v as u32, [other.positions[v][0], other.positions[v][1]]))
                    .filter(|&(v, p)| p != positions[v as usize])
                    .collect(),
            )
        }
    };
    let frames = run
        .common
        .frames
        .map_or_else(|| source.frame_count(), |n| n as usize);
    if let (Source::Motion(m, _), 1) = (&source, frames) {
        for mv in &m.moves {
            if let MovePath::Steady(Transform::Rigid(p)) = &mv.path {
                // One frame sees only the end, which a whole number of
                // turns puts back at the start.
                if p.degrees.abs() >= 360.0 {
                    eprintln!(
                        "halfmesh-deform: note: {} turns {}° in one frame, which ends where a turn of {}° does; give \"frames\" (or --frames) to follow the turn",
                        mv.boundary,
                        p.degrees,
                        p.degrees % 360.0
                    );
                }
            }
        }
    }
    let (targets, moving) = match &source {
        Source::Motion(m, slides) => {
            // The whole path is checked before any work.
            m.check_path(&positions, &edges, &groups, frames)
                .map_err(with_path)?;
            let t = m
                .resolve_sliding(&positions, &groups, m.time_span().1, slides)
                .map_err(with_path)?;
            (t, m.moves.iter().map(|m| m.boundary.clone()).collect())
        }
        Source::Targets(t) => {
            let mut moved = positions.clone();
            for &(v, p) in t {
                moved[v as usize] = p;
            }
            halfmesh_deform::motion::check_boundary(&moved, &edges).map_err(with_path)?;
            (t.clone(), Vec::<String>::new())
        }
    };
    let moving_vertices: Vec<u32> = if moving.is_empty() {
        targets.iter().map(|t| t.0).collect()
    } else {
        groups
            .iter()
            .filter(|(n, _)| moving.contains(n))
            .flat_map(|(_, v)| v.iter().copied())
            .collect()
    };
    let path = |prior: Option<Failed>, common: &Common| {
        let (times, along) = source.schedule(&positions, &edges, frames);
        let p = PathRun {
            mesh: &mesh,
            fields: &fields,
            times,
            targets: along,
            boundary_edits: source.boundary_edits(),
        };
        run_path(
            &p,
            &opt,
            common,
            &run.output,
            final_name.clone(),
            &inputs,
            prior,
        )
    };
    if frames > 1 {
        return path(None, &run.common);
    }
    let one_step = |fallback: bool| {
        execute(
            &mesh,
            &positions,
            &targets,
            &moving_vertices,
            &opt,
            &run.common,
            &run.output,
            final_name.clone(),
            inputs.clone(),
            &fields,
            fallback,
        )
    };
    let failed = match one_step(true)? {
        Ok(code) => return Ok(code),
        Err(failed) => failed,
    };
    let shortfall = failed.report.quality_shortfall();
    if !run.common.json {
        let why = shortfall
            .as_deref()
            .unwrap_or("one step left inverted triangles");
        println!("{why}: following the motion in increments");
    }
    let mut common = run.common.clone();
    common.one_step_behind = shortfall.is_some();
    let code = path(Some(failed), &common)?;
    if code != 0 && shortfall.is_some() {
        // The increments failed where the one step had not: its valid mesh
        // is the better result, written again over theirs.
        if !run.common.json {
            println!("the increments left inverted triangles: keeping the one-step mesh");
        }
        return one_step(false).map(|r| r.unwrap_or(3));
    }
    Ok(code)
}

/// The input mesh, and the vertex fields it carries (VTK point data, MSH
/// `$NodeData`).
fn read_mesh(path: &Path) -> Result<(MeshData, Vec<Field>), Failure> {
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase)
        .unwrap_or_default();
    if ext == "msh" {
        let (mesh, data) = io::msh::read_msh_with_data(path).map_err(invalid)?;
        let mut fields: Vec<Field> = data
            .into_iter()
            .map(|d| Field {
                name: d.name,
                components: d.components,
                values: d.values,
            })
            .collect();
        fields.retain(|f| !matches!(f.name.as_str(), "displacement" | "velocity"));
        return Ok((mesh, fields));
    }
    if ext != "vtk" {
        return Ok((io::read(path, None).map_err(invalid)?, Vec::new()));
    }
    let (mesh, extras) = io::vtk::read_vtk(path).map_err(invalid)?;
    let mut fields = Vec::new();
    for (name, v) in &extras.point_scalars {
        fields.push(Field {
            name: name.clone(),
            components: 1,
            values: v.clone(),
        });
    }
    for (name, v) in &extras.point_vectors {
        fields.push(Field {
            name: name.clone(),
            components: 3,
            values: v.iter().flatten().copied().collect(),
        });
    }
    // Arrays the run writes itself are not carried.
    fields.retain(|f| !matches!(f.name.as_str(), "displacement" | "velocity"));
    Ok((mesh, fields))
}

/// A run along a path.
struct PathRun<'a> {
    mesh: &'a MeshData,
    fields: &'a [Field],
    times: Vec<f64>,
    targets: Box<TargetsAt<'a>>,
    boundary_edits: BoundaryEdits,
}

/// Runs the frame loop, writing every frame as it comes (VTK), then the
/// time series, the final mesh and the report. `prior` is a one-shot
/// attempt that failed: its report is kept in the new report's steps, and
/// the increments go on from where it got to.
fn run_path(
    run: &PathRun,
    opt: &Options,
    common: &Common,
    out: &Path,
    final_name: Option<String>,
    inputs: &[PathBuf],
    prior: Option<Failed>,
) -> Result<u8, Failure> {
    let start = halfmesh_deform::path::start(run.mesh, run.fields).map_err(invalid)?;
    if prior.is_none() {
        // (A one-step attempt has checked the same mesh.)
        let hm = halfmesh::Mesh2::from_indexed(&start.state.positions, &start.state.triangles)
            .map_err(|e| invalid_mesh(&inputs[0], e))?;
        hm.check().map_err(|e| invalid_mesh(&inputs[0], e))?;
    }
    let frames_dir = out.join("frames");
    std::fs::create_dir_all(&frames_dir)
        .map_err(|e| invalid(format!("{}: {e}", frames_dir.display())))?;
    let refs: Vec<&Path> = inputs.iter().map(PathBuf::as_path).collect();
    let frame_path = |k: usize| frames_dir.join(format!("frame_{k:04}.vtk"));
    // A frame's outputs, built here from its mesh; the output thread
    // formats and writes them while the next frame is computed.
    let frame_output = |k: usize, m: &AdaptMesh, velocity: Vec<[f64; 3]>, title: Option<String>| {
        let mut extras = VtkExtras::default();
        extras
            .point_vectors
            .push(("displacement".into(), displacement(m)));
        extras.point_vectors.push(("velocity".into(), velocity));
        for f in fields_of(m, &start.fields) {
            if f.components == 1 {
                extras.point_scalars.push((f.name, f.values));
            } else {
                let c = f.components;
                let v = f
                    .values
                    .chunks(c)
                    .map(|x| {
                        [
                            x[0],
                            x.get(1).copied().unwrap_or(0.0),
                            x.get(2).copied().unwrap_or(0.0),
                        ]
                    })
                    .collect();
                extras.point_vectors.push((f.name, v));
            }
        }
        FrameOutput {
            k,
            data: to_mesh_data(m, run.mesh),
            extras,
            title,
        }
    };
    let n_frames = run.times.len().saturating_sub(1);
    // The frames coloured by IMR, as an animated PNG: frame 0, every
    // `stride`-th frame and the last, so long runs stay a few megabytes.
    let stride = n_frames.div_ceil(ANIMATION_FRAMES).max(1);
    let shown = |k: usize| k % stride == 0 || k == n_frames;
    let n_shown = (0..=n_frames).filter(|&k| shown(k)).count();
    let case = halfmesh_deform::output::case_name(inputs);
    let anim = if common.no_pictures {
        None
    } else {
        let o = halfmesh::io::render::RenderOptions {
            width: 480,
            ..Default::default()
        };
        Some(
            AnimationWriter::create(
                &out.join("animation.png"),
                &o,
                n_shown as u32,
                ANIMATION_FPS,
                &refs,
            )
            .map_err(invalid)?,
        )
    };
    let bar = frame_bar(n_frames as u64);
    // The one step's final mesh is written again below.
    let again = final_name.as_ref().map(|n| out.join(n));
    let prior_files = prior.as_ref().map_or(0, |f| {
        f.files
            .iter()
            .filter(|p| Some(*p) != again.as_ref())
            .count()
    });
    let (prior, head) = prior.map(|f| (f.report, f.head)).unzip();
    let popt = PathOptions::following(
        opt,
        !common.no_adapt,
        run.boundary_edits,
        prior.as_ref(),
        head.flatten(),
    );
    // The worst frame's IMR distribution (most inverted, then the largest
    // maximum, the first of equals), for the chart beside the animation.
    let mut worst: Option<((usize, f64), usize, Distribution)> = None;
    let initial = QualityStats::of(&start.state.positions, &start.state.triangles);
    let (sender, frames_out) = std::sync::mpsc::sync_channel::<FrameOutput>(1);
    let (outcome, anim, final_written) = std::thread::scope(|s| {
        // The VTK frames and the animation, in frame order (byte for byte
        // what writing them here would give), one frame behind the work.
        let writer = s.spawn(|| -> Result<Option<AnimationWriter>, Failure> {
            let mut anim = anim;
            for f in frames_out {
                io::vtk::write_vtk(&frame_path(f.k), &f.data, &f.extras, &refs).map_err(invalid)?;
                if let (Some(a), Some(title)) = (anim.as_mut(), &f.title) {
                    a.push(&f.data, title).map_err(invalid)?;
                }
            }
            Ok(anim)
        });
        // A send fails only once the writer has stopped on an error, which
        // the join below reports.
        let stopped = || invalid("the output thread stopped");
        let first = frame_output(
            0,
            &start.state,
            vec![[0.0; 3]; start.state.positions.len()],
            Some(format!("{case} · frame 0 of {n_frames}")),
        );
        let mut on_frame = |f: &FrameView| -> Result<(), Failure> {
            let k = f.report.frame;
            let title = (!common.no_pictures && shown(k)).then(|| {
                format!(
                    "{case} · frame {k} of {n_frames}, time {:.4}",
                    f.report.time
                )
            });
            sender
                .send(frame_output(k, f.mesh, velocity(f), title))
                .map_err(|_| stopped())?;
            let rank = (f.report.quality.inverted, f.report.quality.max);
            if !common.no_pictures && worst.as_ref().is_none_or(|(w, _, _)| rank > *w) {
                let d = Distribution::of(
                    format!("worst frame {k}"),
                    &f.mesh.positions,
                    &f.mesh.triangles,
                );
                worst = Some((rank, k, d));
            }
            if let Some(b) = &bar {
                b.set_position(k as u64);
                b.set_message(format!(
                    "{} triangles, IMR max {:.3}, {} inverted",
                    f.report.triangles, f.report.quality.max, f.report.quality.inverted
                ));
            }
            Ok(())
        };
        let outcome = sender.send(first).map_err(|_| stopped()).and_then(|()| {
            follow_path(
                start.state.clone(),
                &start.names,
                &run.times,
                run.targets.as_ref(),
                &popt,
                &mut on_frame,
            )
        });
        drop(sender);
        // The final mesh in the input's format while the writer finishes
        // the last frame.
        let final_written = match (&outcome, &final_name) {
            (Ok(o), Some(name)) => {
                let carried = fields_of(&o.mesh, &start.fields);
                let m = to_mesh_data(&o.mesh, run.mesh);
                halfmesh_deform::path::write_final(&out.join(name), &m, &carried, &refs)
                    .map(|()| true)
                    .map_err(invalid)
            }
            _ => Ok(false),
        };
        let anim = writer
            .join()
            .unwrap_or_else(|_| Err(invalid("the output thread panicked")));
        // The writer's error is the cause of a failed send.
        let anim = anim?;
        let final_written = final_written?;
        outcome.map(|o| (o, anim, final_written))
    })?;
    if let Some(b) = bar {
        b.finish_and_clear();
    }
    // Frames 0..=n and the .pvd.
    let mut written = prior_files + outcome.frames.len() + 2;
    if let Some(mut a) = anim {
        // A run that stopped early holds its last picture to the end.
        let last = to_mesh_data(&outcome.mesh, run.mesh);
        while (a.frames_written() as usize) < n_shown {
            a.push(&last, "stopped: inverted triangles remain")
                .map_err(invalid)?;
        }
        a.finish().map_err(invalid)?;
        written += 1;
    }
    if !common.no_pictures {
        let last = outcome.frames.last().map_or(0, |f| f.frame);
        let mut series = vec![Distribution::of(
            "initial",
            &start.state.positions,
            &start.state.triangles,
        )];
        // The last frame is charted as the final one, not twice.
        if let Some((_, _, d)) = worst.take().filter(|&(_, k, _)| k != last) {
            series.push(d);
        }
        series.push(Distribution::of(
            format!("final frame {last}"),
            &outcome.mesh.positions,
            &outcome.mesh.triangles,
        ));
        let title = format!("{case} · IMR distribution: initial, worst and final frame");
        written += halfmesh_deform::output::write_chart(
            out,
            "frames_histogram",
            &title,
            &series,
            common.svg,
            &refs,
        )
        .map_err(invalid)?
        .len();
    }
    let pvd = out.join("frames.pvd");
    let mut text = String::from(
        "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\">\n  <Collection>\n",
    );
    for k in 0..=outcome.frames.len() {
        text.push_str(&format!(
            "    <DataSet timestep=\"{}\" part=\"0\" file=\"frames/frame_{k:04}.vtk\"/>\n",
            run.times[k]
        ));
    }
    text.push_str("  </Collection>\n</VTKFile>\n");
    io::write_atomic(&pvd, &refs, |w| w.write_all(text.as_bytes())).map_err(invalid)?;
    written += usize::from(final_written);
    let report = Report {
        mesh: MeshSize {
            triangles: outcome.mesh.triangles.len(),
            vertices: outcome.mesh.positions.len(),
        },
        initial,
        steps: prior.map(|r| r.steps).unwrap_or_default(),
        frames: outcome.frames,
        success: outcome.success,
        message: outcome.message,
    };
    finish(&report, out, &refs, common, written)
}

/// Refuses, before any work, a run whose outputs would replace one of its
/// inputs, such as a rerun on a previous run's `deformed.msh` into the same
/// folder. The writers refuse that too, but only once the work is done.
fn refuse_overwriting_inputs(
    out: &Path,
    inputs: &[PathBuf],
    final_name: Option<&str>,
) -> Result<(), Failure> {
    // A folder that does not exist yet holds no input.
    let Ok(out) = std::fs::canonicalize(out) else {
        return Ok(());
    };
    let frames = out.join("frames");
    for input in inputs {
        let Ok(p) = std::fs::canonicalize(input) else {
            continue;
        };
        let (Some(dir), Some(name)) = (p.parent(), p.file_name().and_then(|n| n.to_str())) else {
            continue;
        };
        let ours = if dir == out {
            Some(name) == final_name || is_output_name(name)
        } else {
            dir == frames && name.starts_with("frame_") && name.ends_with(".vtk")
        };
        if ours {
            return Err(invalid(format!(
                "{}: this run would overwrite it (an input) in {}; give another output folder (-o)",
                input.display(),
                out.display()
            )));
        }
    }
    Ok(())
}

/// Whether a run may write a file of this name into its output folder (the
/// final mesh's name aside): the report, the frame series, the charts, and
/// each snapshot's VTK file and pictures (`femwarp.vtk`, `02_femwarp.png`,
/// `02_femwarp_zoom.svg`).
fn is_output_name(name: &str) -> bool {
    const LABELS: [&str; 6] = [
        "initial",
        "boundary_moved",
        "femwarp",
        "untangle",
        "swap",
        "smooth",
    ];
    if matches!(name, "report.json" | "frames.pvd" | "animation.png") {
        return true;
    }
    let Some((stem, ext)) = name.rsplit_once('.') else {
        return false;
    };
    if !matches!(ext, "vtk" | "png" | "svg") {
        return false;
    }
    if matches!(stem, "quality_histogram" | "frames_histogram") {
        return true;
    }
    // `NN_label` and `NN_label_zoom` beside the pictures, `label` without.
    let label = match stem.as_bytes() {
        [a, b, b'_', ..] if a.is_ascii_digit() && b.is_ascii_digit() => &stem[3..],
        _ => stem,
    };
    let label = label.strip_suffix("_zoom").unwrap_or(label);
    LABELS.contains(&label)
}

/// One frame's VTK file and animation picture, for the output thread.
struct FrameOutput {
    /// Frame number.
    k: usize,
    data: MeshData,
    extras: VtkExtras,
    /// The animation picture's title, when the frame is shown.
    title: Option<String>,
}

/// Writes the report, prints the table, and gives the exit code.
fn finish(
    report: &Report,
    out: &Path,
    refs: &[&Path],
    common: &Common,
    written: usize,
) -> Result<u8, Failure> {
    let json = report.to_json();
    io::write_atomic(&out.join("report.json"), refs, |w| {
        w.write_all(json.as_bytes())
    })
    .map_err(invalid)?;
    if !report.success && common.one_step_behind {
        return Ok(3);
    }
    if common.json {
        println!("{json}");
    } else {
        println!("{}", report.table());
        println!("{}", report.message);
        println!(
            "wrote {} files into {} (report.json, VTK with quality, pictures)",
            written + 1,
            out.display()
        );
    }
    if report.success {
        Ok(0)
    } else {
        eprintln!(
            "halfmesh-deform: the mesh still has inverted triangles ({}); the best mesh was written",
            report.message
        );
        Ok(3)
    }
}

fn run_stirrer(out: &Path, common: &Common) -> Result<u8, Failure> {
    let opt = options(common)?;
    let d = demo::stirrer();
    let mesh = d.to_mesh_data();
    let (degrees, default_frames) = demo::STIRRER_TURN;
    let frames = common.frames.map_or(default_frames, |f| f as usize);
    if !common.json {
        println!(
            "demo: stirrer, {} triangles, {} vertices; the ellipse turns {degrees}° in {frames} frames",
            d.triangles.len(),
            d.positions.len(),
        );
    }
    let motion = Motion::from_json(&format!(
        r#"{{"case": "stirrer", "frames": {frames}, "moves": [{{"boundary": "stirrer", "rotate": {{"center": [0, 0], "degrees": {degrees}}}}}]}}"#
    ))
    .map_err(invalid)?;
    let run = PathRun {
        mesh: &mesh,
        fields: &[],
        times: (0..=frames).map(|k| motion.frame_time(k, frames)).collect(),
        targets: motion_targets(&motion, Default::default()),
        boundary_edits: BoundaryEdits::All,
    };
    run_path(
        &run,
        &opt,
        common,
        out,
        Some("deformed.msh".into()),
        &[],
        None,
    )
}

fn run_demo(out: &Path, common: &Common) -> Result<u8, Failure> {
    let opt = options(common)?;
    let d = demo::moving_bar();
    let mesh = d.to_mesh_data();
    let bar: Vec<u32> = (0..d.positions.len() as u32)
        .filter(|&v| d.vertex_tags[v as usize] == 2)
        .collect();
    let t = demo::BAR_TRANSLATION;
    let targets: Vec<(u32, [f64; 2])> = bar
        .iter()
        .map(|&v| {
            let p = d.positions[v as usize];
            (v, [p[0] + t[0], p[1] + t[1]])
        })
        .collect();
    if !common.json {
        println!(
            "demo: moving bar, {} triangles, {} vertices; the bar moves by ({}, {})",
            d.triangles.len(),
            d.positions.len(),
            t[0],
            t[1]
        );
    }
    execute(
        &mesh,
        &d.positions,
        &targets,
        &bar,
        &opt,
        common,
        out,
        Some("deformed.msh".into()),
        Vec::new(),
        &[],
        false,
    )
    .map(|r| r.unwrap_or(3))
}

/// Makes `mesh` counter-clockwise: a mesh whose triangles all turn
/// clockwise (a surface facing down, as Gmsh meshes a curve loop drawn
/// clockwise) is reversed, with a note; one whose triangles disagree, or
/// that has a flat one, is refused naming the triangle. True when reversed.
fn counter_clockwise(mesh: &mut MeshData, path: &Path) -> Result<bool, Failure> {
    use halfmesh_deform::topology::{make_counter_clockwise, Orientation};
    match make_counter_clockwise(&mesh.positions_2d(), &mut mesh.triangles) {
        Orientation::CounterClockwise => Ok(false),
        Orientation::Clockwise => {
            eprintln!(
                "halfmesh-deform: note: {}: every triangle turns clockwise (the surface faces -z); they are reversed, and the outputs turn counter-clockwise",
                path.display()
            );
            Ok(true)
        }
        Orientation::Mixed { first_bad } => {
            let t = mesh.triangles[first_bad];
            let what = if first_bad == 0 {
                "is flat"
            } else {
                "is flat or turns against triangle 0"
            };
            Err(invalid(format!(
                "{}: the input mesh is invalid: triangle {first_bad} (vertices {}, {}, {}; numbered from 0 in file order) {what}",
                path.display(),
                t[0],
                t[1],
                t[2]
            )))
        }
    }
}

/// An input mesh the half-edge structure refuses, named by its file.
fn invalid_mesh(path: &Path, e: impl std::fmt::Display) -> Failure {
    invalid(format!(
        "{}: the input mesh is invalid: {e} (faces and vertices numbered from 0 in file order)",
        path.display()
    ))
}

#[allow(clippy::too_many_arguments)]
fn execute(
    mesh: &MeshData,
    positions: &[[f64; 2]],
    targets: &[(u32, [f64; 2])],
    moving: &[u32],
    opt: &Options,
    common: &Common,
    out: &Path,
    final_name: Option<String>,
    inputs: Vec<PathBuf>,
    fields: &[Field],
    allow_fallback: bool,
) -> Result<Result<u8, Failed>, Failure> {
    // The input must be a valid, positively oriented planar mesh.
    // (Dropped at once: at 1M triangles the half-edge mesh holds 135 MB.)
    halfmesh::Mesh2::from_indexed(positions, &mesh.triangles)
        .map_err(|e| invalid_mesh(&inputs[0], e))?
        .check()
        .map_err(|e| invalid_mesh(&inputs[0], e))?;

    let bar = progress_bar();
    let mut on_step = |s: &StepReport| {
        if let Some(b) = &bar {
            b.set_message(format!(
                "step {} ({}) done in {:.3} s, {} inverted",
                s.step, s.name, s.seconds, s.quality.inverted
            ));
        }
    };
    let mut opt = opt.clone();
    opt.keep_snapshots = true;
    opt.increments_follow = allow_fallback;
    let mut moved = positions.to_vec();
    for &(v, p) in targets {
        moved[v as usize] = p;
    }
    let oo = OutputOptions {
        zoom: zoom_window(moving, positions, &moved, 0.2),
        svg: common.svg,
        final_name,
        inputs: inputs.clone(),
        final_fields: fields.to_vec(),
    };
    let (report, written, head) = if common.no_pictures {
        let Deformed {
            positions: x,
            triangles: tris,
            report,
            snapshots: steps,
            head_start,
        } = deform_with_progress(positions, &mesh.triangles, targets, &opt, &mut on_step)
            .map_err(invalid)?;
        // Initial, boundary moved, then the mesh after every step run (the
        // paper's figures); the final mesh closes the list.
        let mut snapshots = vec![
            Snapshot {
                label: "initial",
                positions,
                triangles: &mesh.triangles,
            },
            Snapshot {
                label: "boundary_moved",
                positions: &moved,
                triangles: &mesh.triangles,
            },
        ];
        for s in &steps {
            snapshots.push(Snapshot {
                label: &s.name,
                positions: &s.positions,
                triangles: &s.triangles,
            });
        }
        if steps
            .last()
            .is_none_or(|s| s.positions != x || s.triangles != tris)
        {
            snapshots.push(Snapshot {
                label: "final",
                positions: &x,
                triangles: &tris,
            });
        }
        std::fs::create_dir_all(out).map_err(|e| invalid(format!("{}: {e}", out.display())))?;
        let refs: Vec<&Path> = oo.inputs.iter().map(PathBuf::as_path).collect();
        // Each file depends on its snapshot alone: written two at a time.
        let mut v = snapshots
            .par_iter()
            .map(|s| {
                let m = halfmesh_deform::output::with_snapshot(mesh, s);
                let p = out.join(format!("{}.vtk", s.label));
                io::vtk::write_vtk(&p, &m, &Default::default(), &refs).map(|()| p)
            })
            .collect::<Result<Vec<_>, _>>()
            .map_err(invalid)?;
        // The final mesh in the input's format, as with pictures (unless
        // the increments follow and write theirs).
        let followed = allow_fallback && report.needs_increments();
        if !followed {
            let last = Snapshot {
                label: "final",
                positions: &x,
                triangles: &tris,
            };
            v.extend(write_final_snapshot(out, mesh, &last, &oo, &refs).map_err(invalid)?);
        }
        (report, v, head_start)
    } else {
        // Each step's files are written while the next steps run.
        let (d, files) =
            deform_and_write(out, mesh, targets, &opt, &oo, &mut on_step).map_err(invalid)?;
        (d.report, files.map_err(invalid)?, d.head_start)
    };
    if let Some(b) = bar {
        b.finish_and_clear();
    }
    if allow_fallback && report.needs_increments() {
        // The caller follows the motion in increments instead.
        return Ok(Err(Failed {
            report,
            head,
            files: written,
        }));
    }
    let refs: Vec<&Path> = inputs.iter().map(PathBuf::as_path).collect();
    finish(&report, out, &refs, common, written.len()).map(Ok)
}

/// A one-step attempt that failed.
struct Failed {
    /// Its report.
    report: Report,
    /// Where its untangled sub-steps got to.
    head: Option<HeadStart>,
    /// The files it wrote (its steps' snapshots stay beside the path run's
    /// outputs).
    files: Vec<PathBuf>,
}

/// Frames per second of the animation.
const ANIMATION_FPS: u32 = 12;
/// Most frames the animation shows after frame 0.
const ANIMATION_FRAMES: usize = 48;

/// A per-frame progress bar on a terminal.
fn frame_bar(n: u64) -> Option<ProgressBar> {
    if !std::io::stderr().is_terminal() {
        return None;
    }
    let b = ProgressBar::new(n);
    b.set_style(
        ProgressStyle::with_template("{elapsed} [{bar:30}] frame {pos}/{len} {msg}")
            .ok()?
            .progress_chars("=> "),
    );
    Some(b)
}

fn progress_bar() -> Option<ProgressBar> {
    if !std::io::stderr().is_terminal() {
        return None;
    }
    let b = ProgressBar::new_spinner();
    b.set_style(ProgressStyle::with_template("{spinner} {elapsed} {msg}").ok()?);
    b.set_message("deforming");
    b.enable_steady_tick(Duration::from_millis(100));
    Some(b)
}
