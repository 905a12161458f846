//! Converts a mesh file between formats (chosen by extension).
//!
//! `cargo run --example convert -- IN OUT`

use halfmesh::io;
use std::path::Path;

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let (Some(input), Some(output)) = (args.first(), args.get(1)) else {
        eprintln!("usage: convert IN OUT");
        std::process::exit(2);
    };
    let result = io::read(Path::new(input), None)
        .and_then(|m| io::write_guarded(Path::new(output), &m, None, &[Path::new(input)]));
    if let Err(e) = result {
        eprintln!("{e}");
        std::process::exit(1);
    }
}
