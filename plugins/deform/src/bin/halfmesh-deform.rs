//! `halfmesh-deform`: move the boundary of a planar mesh and let the interior
//! follow (anisotropic FEMWARP, untangling, Delaunay swaps, IMR smoothing).
//!
//! Exit codes: 0 success, 1 invalid input, 2 usage, 3 the mesh could not be
//! untangled (the best mesh is written and the report says how many
//! triangles stay inverted).

use clap::{Args, Parser, Subcommand, ValueEnum};
use halfmesh::io::{self, MeshData};
use halfmesh_deform::femwarp::Coefficients;
use halfmesh_deform::motion::{targets_from_csv, Motion};
use halfmesh_deform::output::{write_snapshots, zoom_window, OutputOptions, Snapshot};
use halfmesh_deform::pipeline::{deform_with_progress, CoefficientChoice, Options};
use halfmesh_deform::report::StepReport;
use halfmesh_deform::{demo, Deformed};
use indicatif::{ProgressBar, ProgressStyle};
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
    /// Mesh the paper's moving-bar domain, move the bar and run all four steps.
    Demo {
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
        (Some(Command::Demo { output, common }), ..) => run_demo(&output, &common),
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
    let mesh = io::read(&run.mesh, None).map_err(invalid)?;
    if !mesh.is_planar() {
        return Err(invalid(format!(
            "{}: the mesh is not planar (some z is not 0)",
            run.mesh.display()
        )));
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
    let (targets, moving) = match ext.as_str() {
        "json" => {
            let motion = Motion::from_json(&read_text(&run.motion)?).map_err(with_path)?;
            let t = motion.resolve(&positions, &groups).map_err(with_path)?;
            (t, motion.moves.iter().map(|m| m.boundary.clone()).collect())
        }
        "csv" => {
            let t =
                targets_from_csv(&read_text(&run.motion)?, positions.len()).map_err(with_path)?;
            (t, Vec::new())
        }
        _ => {
            let other = io::read(&run.motion, None).map_err(invalid)?;
            if other.positions.len() != positions.len() || other.triangles != mesh.triangles {
                return Err(invalid(format!(
                    "{}: a target mesh must have the same vertices and triangles as {}",
                    run.motion.display(),
                    run.mesh.display()
                )));
            }
            let boundary =
                halfmesh_deform::topology::boundary_vertices(positions.len(), &mesh.triangles);
            let t: Vec<(u32, [f64; 2])> = (0..positions.len())
                .filter(|&v| boundary[v])
                .map(|v| (v as u32, [other.positions[v][0], other.positions[v][1]]))
                .filter(|&(v, p)| p != positions[v as usize])
                .collect();
            (t, Vec::new())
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
    let final_name = run
        .mesh
        .extension()
        .and_then(|e| e.to_str())
        .map(|e| format!("deformed.{e}"));
    let inputs = vec![run.mesh.clone(), run.motion.clone()];
    execute(
        &mesh,
        &positions,
        &targets,
        &moving_vertices,
        &opt,
        &run.common,
        &run.output,
        final_name,
        inputs,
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
    )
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
) -> Result<u8, Failure> {
    // The input must be a valid, positively oriented planar mesh.
    let hm = halfmesh::Mesh2::from_indexed(positions, &mesh.triangles).map_err(invalid)?;
    hm.check()
        .map_err(|e| invalid(format!("the input mesh is invalid: {e}")))?;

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
    let Deformed {
        positions: x,
        triangles: tris,
        report,
        snapshots: steps,
    } = deform_with_progress(positions, &mesh.triangles, targets, &opt, &mut on_step)
        .map_err(invalid)?;
    if let Some(b) = bar {
        b.finish_and_clear();
    }

    let mut moved = positions.to_vec();
    for &(v, p) in targets {
        moved[v as usize] = p;
    }
    let zoom = zoom_window(moving, positions, &moved, 0.2);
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
    let oo = OutputOptions {
        zoom,
        svg: common.svg,
        final_name,
        inputs: inputs.clone(),
    };
    let written = if common.no_pictures {
        let mut v = Vec::new();
        for s in &snapshots {
            let m = halfmesh_deform::output::with_snapshot(mesh, s);
            let p = out.join(format!("{}.vtk", s.label));
            std::fs::create_dir_all(out).map_err(|e| invalid(format!("{}: {e}", out.display())))?;
            io::vtk::write_vtk(&p, &m, &Default::default(), &[]).map_err(invalid)?;
            v.push(p);
        }
        v
    } else {
        write_snapshots(out, mesh, positions, &snapshots, &oo).map_err(invalid)?
    };
    let report_path = out.join("report.json");
    let json = report.to_json();
    let refs: Vec<&Path> = inputs.iter().map(PathBuf::as_path).collect();
    io::write_atomic(&report_path, &refs, |w| w.write_all(json.as_bytes())).map_err(invalid)?;

    if common.json {
        println!("{json}");
    } else {
        println!("{}", report.table());
        println!("{}", report.message);
        println!(
            "wrote {} files into {} (report.json, VTK with quality, pictures)",
            written.len() + 1,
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
