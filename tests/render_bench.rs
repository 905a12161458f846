//! Pictures of the bench meshes: inverted triangles show up red, valid meshes have none,
//! the zoom window and the SVG are well formed.

use halfmesh::io::{self, render, vtk};
use std::path::PathBuf;
use tiny_skia::Pixmap;

fn bench(case: &str, file: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../shared/bench")
        .join(case)
        .join(file)
}

fn red_pixels(png: &[u8]) -> usize {
    let pm = Pixmap::decode_png(png).unwrap();
    pm.pixels()
        .iter()
        .filter(|p| p.red() > 180 && p.green() < 60 && p.blue() < 70)
        .count()
}

#[test]
fn inverted_triangles_are_red_and_valid_meshes_are_not() {
    let initial = io::read(&bench("bar", "mesh.msh"), None).unwrap();
    let (moved, _) = vtk::read_vtk(&bench("bar", "moved_boundary.vtk")).unwrap();
    let o = render::RenderOptions {
        width: 600,
        ..render::RenderOptions::default()
    };
    let a = render::png_to_bytes(&initial, &o).unwrap();
    let b = render::png_to_bytes(&moved, &o).unwrap();
    assert_eq!(Pixmap::decode_png(&a).unwrap().width(), 600);
    assert_eq!(red_pixels(&a), 0);
    assert!(red_pixels(&b) > 1000, "{}", red_pixels(&b));
    let svg = render::svg_to_string(&moved, &o).unwrap();
    assert!(svg.contains("inverted: 234"));
    let svg = render::svg_to_string(&initial, &o).unwrap();
    assert!(svg.contains("inverted: 0") && svg.contains(">outer<") && svg.contains(">bar<"));
    // A window on the bar keeps only the triangles that reach into it.
    let zoom = render::RenderOptions {
        window: Some([0.0, 3.0, 2.0, 5.0]),
        ..o.clone()
    };
    let full = svg.matches("<path").count();
    let part = render::svg_to_string(&initial, &zoom)
        .unwrap()
        .matches("<path")
        .count();
    assert!(part > 10 && part < full / 10, "{part} of {full}");
    let bad = render::RenderOptions {
        window: Some([1.0, 1.0, 1.0, 2.0]),
        ..o
    };
    assert!(render::svg_to_string(&initial, &bad).is_err());
}
