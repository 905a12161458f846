//! Pictures of the bench meshes: inverted triangles show up red, valid meshes have none,
//! the zoom window and the SVG are well formed; pictures and VTK files are the same
//! bytes on every run and with any number of threads.

use halfmesh::io::{self, histogram, render, vtk};
use std::path::PathBuf;

fn bench(case: &str, file: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../shared/bench")
        .join(case)
        .join(file)
}

/// Width and RGB pixels of a PNG.
fn decode(bytes: &[u8]) -> (u32, Vec<u8>) {
    let mut r = png::Decoder::new(std::io::Cursor::new(bytes))
        .read_info()
        .unwrap();
    let mut buf = vec![0; r.output_buffer_size().unwrap()];
    let f = r.next_frame(&mut buf).unwrap();
    assert_eq!(f.color_type, png::ColorType::Rgb);
    buf.truncate(f.buffer_size());
    (f.width, buf)
}

fn red_pixels(png: &[u8]) -> usize {
    decode(png)
        .1
        .chunks_exact(3)
        .filter(|p| p[0] > 180 && p[1] < 60 && p[2] < 70)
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
    assert_eq!(decode(&a).0, 600);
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

#[test]
fn outputs_are_the_same_bytes_on_every_run_and_thread_count() {
    let (moved, _) = vtk::read_vtk(&bench("bar", "moved_boundary.vtk")).unwrap();
    let o = render::RenderOptions {
        width: 700,
        title: Some("bar · moved boundary".into()),
        ..render::RenderOptions::default()
    };
    let p = moved.positions_2d();
    let dist = [histogram::Distribution::of("moved", &p, &moved.triangles)];
    let all = || {
        (
            render::png_to_bytes(&moved, &o).unwrap(),
            render::svg_to_string(&moved, &o).unwrap(),
            vtk::vtk_to_string(&moved, &vtk::VtkExtras::default(), true),
            histogram::histogram_png("bar", &dist).unwrap(),
        )
    };
    let pool = |n| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(n)
            .build()
            .unwrap()
    };
    let one = pool(1).install(all);
    let two = pool(2).install(all);
    let again = pool(2).install(all);
    assert!(one == two, "1 and 2 threads give different outputs");
    assert!(two == again, "two runs give different outputs");
    // The title and the numbers are drawn: dark text pixels above the mesh.
    let (w, rgb) = decode(&one.0);
    let dark_in_title = (0..40usize)
        .flat_map(|y| (0..w as usize).map(move |x| (x, y)))
        .filter(|&(x, y)| rgb[3 * (y * w as usize + x)] < 100)
        .count();
    assert!(dark_in_title > 100, "{dark_in_title}");
    assert!(one.1.contains("bar · moved boundary") && one.1.contains(">≥ 10<"));
}
