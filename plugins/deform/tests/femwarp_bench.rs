//! FEMWARP on the three bench cases against the reference results.

mod common;

use halfmesh_deform::femwarp::{femwarp, Coefficients};
use halfmesh_deform::topology::{boundary_vertices, count_inverted};

/// Reference inverted counts (bench README): (anisotropic, isotropic).
fn reference(name: &str) -> (usize, usize) {
    match name {
        "bar" => (84, 911),
        "cylinder" => (19, 295),
        _ => (219, 3070),
    }
}

#[test]
fn femwarp_matches_the_reference() {
    for name in common::CASES {
        let case = common::load(name);
        let m = &case.mesh;
        let fixed = boundary_vertices(m.positions.len(), &m.triangles);
        // The topological boundary is the listed one.
        let listed: Vec<u32> = (0..fixed.len() as u32)
            .filter(|&v| fixed[v as usize])
            .collect();
        assert_eq!(listed, case.boundary, "{name}");
        let rule = Coefficients::from_displacements(&m.positions, &case.targets(), 0.0);
        assert_eq!(
            (rule.alpha, rule.beta),
            case.paper_coefficients,
            "{name}: the absolute-sum rule gives the paper's choice"
        );
        let (ref_aniso, ref_iso) = reference(name);
        for (coef, reference_pos, ref_count) in [
            (rule, &case.femwarp_aniso, ref_aniso),
            (Coefficients::ISOTROPIC, &case.femwarp_iso, ref_iso),
        ] {
            let r = femwarp(&m.positions, &m.triangles, &fixed, &case.moved, coef).unwrap();
            let inv = count_inverted(&r.positions, &m.triangles);
            let ref_inv = count_inverted(reference_pos, &m.triangles);
            assert_eq!(ref_inv, ref_count, "{name}: reference file count");
            assert!(
                inv.abs_diff(ref_count) <= 3,
                "{name} {coef:?}: {inv} inverted, reference {ref_count}"
            );
            let err = r
                .positions
                .iter()
                .zip(reference_pos.iter())
                .map(|(a, b)| (a[0] - b[0]).abs().max((a[1] - b[1]).abs()))
                .fold(0.0f64, f64::max);
            assert!(err < 1e-6, "{name} {coef:?}: max deviation {err}");
        }
        let aniso = femwarp(&m.positions, &m.triangles, &fixed, &case.moved, rule).unwrap();
        let iso = femwarp(
            &m.positions,
            &m.triangles,
            &fixed,
            &case.moved,
            Coefficients::ISOTROPIC,
        )
        .unwrap();
        assert!(
            count_inverted(&aniso.positions, &m.triangles)
                < count_inverted(&iso.positions, &m.triangles),
            "{name}: anisotropic inverts fewer"
        );
    }
}
