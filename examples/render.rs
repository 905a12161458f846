//! Draws a planar mesh file as SVG or PNG (chosen by the output extension).
//!
//! `cargo run --example render -- IN OUT.svg|OUT.png [x0,y0,x1,y1]`

use halfmesh::io::{self, render, Format};
use std::path::Path;

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let (Some(input), Some(output)) = (args.first(), args.get(1)) else {
        eprintln!("usage: render IN OUT.svg|OUT.png [x0,y0,x1,y1]");
        std::process::exit(2);
    };
    let window = args.get(2).map(|w| {
        let v: Vec<f64> = w.split(',').filter_map(|x| x.parse().ok()).collect();
        match v[..] {
            [a, b, c, d] => [a, b, c, d],
            _ => {
                eprintln!("window must be x0,y0,x1,y1");
                std::process::exit(2);
            }
        }
    });
    let mesh = io::read(Path::new(input), None).unwrap_or_else(|e| {
        eprintln!("{e}");
        std::process::exit(1);
    });
    let opts = render::RenderOptions {
        window,
        title: Some(input.clone()),
        ..render::RenderOptions::default()
    };
    let out = Path::new(output);
    let bytes = match Format::from_path(out) {
        Some(Format::Png) => render::png_to_bytes(&mesh, &opts),
        _ => render::svg_to_string(&mesh, &opts).map(String::into_bytes),
    }
    .unwrap_or_else(|e| {
        eprintln!("{output}: {e}");
        std::process::exit(1);
    });
    if let Err(e) = io::write_atomic(out, &[Path::new(input)], |w| w.write_all(&bytes)) {
        eprintln!("{e}");
        std::process::exit(1);
    }
}
