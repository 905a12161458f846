//! A first tour of halfmesh: build a planar mesh, give it a field that its
//! edits carry, edit it with validated operations, check it, restore the
//! Delaunay property and measure quality.
//!
//! Run with `cargo run --release --example quickstart`.

use halfmesh::geom::QualityStats;
use halfmesh::improve::delaunay::make_delaunay;
use halfmesh::mesh::{Rule, VertexAttr};
use halfmesh::{FlipError, Mesh2};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    // A 6 x 6 grid of vertices, sheared so that many diagonals are poor.
    let n = 6u32;
    let mut positions = Vec::new();
    for j in 0..n {
        for i in 0..n {
            positions.push([i as f64 + 0.8 * j as f64, 0.7 * j as f64]);
        }
    }
    let mut faces = Vec::new();
    for j in 0..n - 1 {
        for i in 0..n - 1 {
            let v = j * n + i;
            faces.push([v, v + 1, v + n + 1]);
            faces.push([v, v + n + 1, v + n]);
        }
    }
    let mut mesh = Mesh2::from_indexed(&positions, &faces)?;
    mesh.check()?;
    println!(
        "built: {} vertices, {} edges, {} faces, {} boundary loop(s), Euler characteristic {}",
        mesh.n_vertices(),
        mesh.n_edges(),
        mesh.n_faces(),
        mesh.boundary_loops().len(),
        mesh.euler_characteristic()
    );

    // A temperature per vertex, linear in x: splits and collapses
    // interpolate it along the edited edge, so it stays linear.
    let temperature: VertexAttr<f64> =
        mesh.add_vertex_attribute("temperature", 0.0, Rule::interpolate())?;
    let rows: Vec<f64> = positions.iter().map(|p| 20.0 + 2.0 * p[0]).collect();
    mesh.set_attr_rows(temperature, &rows)?;

    // Operations are checked first and change nothing when they fail.
    let boundary = mesh.edges().find(|&e| mesh.is_boundary_edge(e)).unwrap();
    assert_eq!(mesh.flip(boundary), Err(FlipError::Boundary));
    let interior = mesh.edges().find(|&e| !mesh.is_boundary_edge(e)).unwrap();
    let m = mesh.split(interior, None)?;
    println!(
        "split an interior edge: new vertex of degree {}, temperature {:.2} at x = {:.2}",
        mesh.degree(m),
        mesh.attr(temperature, m).copied().unwrap_or(f64::NAN),
        mesh.position(m).map_or(f64::NAN, |p| p[0])
    );
    let h = mesh.vertex_halfedge(m).unwrap();
    let survivor = mesh.collapse(h, None)?;
    println!("collapsed it again into {survivor:?}");
    mesh.check()?;

    let ix = mesh.to_indexed();
    let before = QualityStats::of(&ix.positions, &ix.faces);
    let report = make_delaunay(&mut mesh);
    mesh.check()?;
    let ix = mesh.to_indexed();
    let after = QualityStats::of(&ix.positions, &ix.faces);
    println!(
        "Delaunay flips: {} | IMR avg {:.4} -> {:.4}, max {:.3} -> {:.3}, inverted {} -> {}",
        report.flips, before.avg, after.avg, before.max, after.max, before.inverted, after.inverted
    );
    Ok(())
}
