//! Arbitrary indices and coordinates → `from_indexed` never panics; a mesh it
//! accepts passes the topological checks and round-trips through `to_indexed`.
#![no_main]

use halfmesh::{InvariantError, Mesh2, Mesh3};
use libfuzzer_sys::fuzz_target;

fn coord(b: u8) -> f64 {
    match b {
        255 => f64::NAN,
        254 => f64::NEG_INFINITY,
        // A coarse lattice: coincident and collinear points are common.
        _ => (b % 16) as f64 - 4.0 + (b / 16) as f64 * 0.25,
    }
}

fuzz_target!(|data: &[u8]| {
    let Some((&head, rest)) = data.split_first() else {
        return;
    };
    let planar = head & 1 == 0;
    let nv = (head >> 1) as usize % 40;
    let dim = if planar { 2 } else { 3 };
    let (coords, idx) = rest.split_at((nv * dim).min(rest.len()));
    if coords.len() < nv * dim {
        return;
    }
    let faces: Vec<[u32; 3]> = idx
        .chunks_exact(3)
        .map(|t| {
            t.iter()
                .map(|&b| match b {
                    255 => u32::MAX,
                    _ => b as u32 % (nv as u32 + 2),
                })
                .collect::<Vec<u32>>()
        })
        .map(|t| [t[0], t[1], t[2]])
        .collect();
    if planar {
        let pos: Vec<[f64; 2]> = coords
            .chunks_exact(2)
            .map(|c| [coord(c[0]), coord(c[1])])
            .collect();
        match Mesh2::from_indexed(&pos, &faces) {
            Ok(m) => {
                m.check_topology().expect("an accepted mesh is valid");
                // Faces come as given, so only orientation may fail.
                match m.check() {
                    Ok(()) | Err(InvariantError::InvertedFace { .. }) => {}
                    Err(e) => panic!("check() fails beyond orientation: {e}"),
                }
                let ix = m.to_indexed();
                assert_eq!(ix.positions, pos);
                assert_eq!(ix.faces, faces);
                let c = m.compacted().expect("finite positions");
                assert_eq!(c.to_indexed().faces, faces);
                let _ = m.boundary_loops();
            }
            Err(e) => {
                let _ = e.to_string();
            }
        }
    } else {
        let pos: Vec<[f64; 3]> = coords
            .chunks_exact(3)
            .map(|c| [coord(c[0]), coord(c[1]), coord(c[2])])
            .collect();
        match Mesh3::from_indexed(&pos, &faces) {
            Ok(m) => {
                m.check().expect("an accepted surface mesh is valid");
                let ix = m.to_indexed();
                assert_eq!(ix.positions, pos);
                assert_eq!(ix.faces, faces);
                let c = m.compacted().expect("finite positions");
                assert_eq!(c.to_indexed().faces, faces);
                let _ = m.boundary_loops();
            }
            Err(e) => {
                let _ = e.to_string();
            }
        }
    }
});
