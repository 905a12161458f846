//! The `halfmesh` command line: inspect, check, repair, convert, improve and draw
//! triangle-mesh files.
//!
//! Exit status: 0 on success; 1 when an input is invalid (the message, on stderr as
//! `halfmesh: error: <path>: <message>`, names the file, the line or element, and what
//! is wrong); 2 on a usage error. Outputs are written atomically and never over an
//! input unless `--in-place` is given, so a failed run leaves no output behind.
#![forbid(unsafe_code)]
#![warn(missing_docs)]

#[macro_use]
mod output;

mod args;
mod commands;
mod error;
mod meshconv;
mod progress;
mod topology;

use clap::Parser;
use std::process::ExitCode;

fn main() -> ExitCode {
    halfmesh::io::silence_contained_parser_panics();
    // Clap prints its own usage errors and exits with status 2.
    let cli = args::Cli::parse();
    match commands::run(&cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("halfmesh: error: {e}");
            e.exit_code()
        }
    }
}
