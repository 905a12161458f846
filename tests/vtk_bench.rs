//! The bench's VTK files read back with the same connectivity as mesh.msh, and the
//! reference FEMWARP results keep the inverted counts of reference.json.

use halfmesh::geom::orient2d;
use halfmesh::io::{msh, vtk};
use std::path::PathBuf;

fn bench(case: &str, file: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../shared/bench")
        .join(case)
        .join(file)
}

#[test]
fn bench_vtk_files() {
    for case in ["bar", "cylinder"] {
        let m = msh::read_msh(&bench(case, "mesh.msh")).unwrap();
        let r: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(bench(case, "reference.json")).unwrap())
                .unwrap();
        let (v, _) = vtk::read_vtk(&bench(case, "mesh.vtk")).unwrap();
        assert_eq!(v.positions, m.positions, "{case}");
        assert_eq!(v.triangles, m.triangles, "{case}");
        for (file, key) in [
            ("femwarp_aniso.vtk", "femwarp_aniso"),
            ("femwarp_iso.vtk", "femwarp_iso"),
            ("moved_boundary.vtk", "moved_boundary"),
        ] {
            let (w, _) = vtk::read_vtk(&bench(case, file)).unwrap();
            assert_eq!(w.triangles, m.triangles, "{case} {file}");
            let p = w.positions_2d();
            let inverted = w
                .triangles
                .iter()
                .filter(|t| orient2d(p[t[0] as usize], p[t[1] as usize], p[t[2] as usize]) <= 0.0)
                .count();
            assert_eq!(
                inverted as u64,
                r[key]["inverted"].as_u64().unwrap(),
                "{case} {file}"
            );
        }
    }
}

#[test]
fn written_quality_matches_the_reference() {
    let (m, _) = vtk::read_vtk(&bench("cylinder", "femwarp_iso.vtk")).unwrap();
    let text = vtk::vtk_to_string(&m, &vtk::VtkExtras::default(), true);
    let (back, x) = vtk::read_vtk_bytes(text.as_bytes(), "q.vtk").unwrap();
    assert_eq!(back.positions, m.positions);
    let inv: f64 = x.cell_scalar("inverted").unwrap().iter().sum();
    assert_eq!(inv, 295.0);
    let q = x.cell_scalar("imr").unwrap();
    let max = q.iter().cloned().fold(0.0, f64::max);
    assert!((max - 2551.0).abs() < 1.0, "max imr {max}");
}
