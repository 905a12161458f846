//! motion.json of the bench cases, resolved on the MSH boundary groups,
//! gives exactly the moved boundary of moved_boundary.vtk.

mod common;

use halfmesh_deform::motion::{boundary_groups, check_boundary, Motion};
use halfmesh_deform::topology::boundary_edges;

#[test]
fn motion_files_resolve_to_the_moved_boundary() {
    for name in common::CASES {
        let case = common::load(name);
        let msh = halfmesh::io::msh::read_msh(&common::bench_dir().join(name).join("mesh.msh"))
            .unwrap_or_else(|e| panic!("{name}: {e}"));
        assert_eq!(msh.triangles, case.mesh.triangles, "{name}");
        let groups = boundary_groups(&msh);
        assert!(groups.iter().any(|g| g.0 == "outer"), "{name}");
        let motion = Motion::from_json(&case.motion_json).unwrap();
        let targets = motion.resolve(&case.mesh.positions, &groups).unwrap();
        assert!(!targets.is_empty());
        let mut moved = case.mesh.positions.clone();
        for &(v, p) in &targets {
            moved[v as usize] = p;
        }
        for &v in &case.boundary {
            let (a, b) = (moved[v as usize], case.moved[v as usize]);
            assert!(
                (a[0] - b[0]).abs() < 1e-12 && (a[1] - b[1]).abs() < 1e-12,
                "{name}: vertex {v}: {a:?} vs {b:?}"
            );
        }
        check_boundary(&moved, &boundary_edges(&case.mesh.triangles)).unwrap();
        // Twice the motion of particles pushes bodies through each other or the walls.
        if name == "particles" {
            let mut far = case.mesh.positions.clone();
            for &(v, p) in &targets {
                let q = case.mesh.positions[v as usize];
                far[v as usize] = [q[0] + 3.0 * (p[0] - q[0]), q[1] + 3.0 * (p[1] - q[1])];
            }
            assert!(check_boundary(&far, &boundary_edges(&case.mesh.triangles)).is_err());
        }
    }
}
