//! Printing reports on stdout without panicking when stdout goes away.
//!
//! `println!` panics on a write error, and Rust ignores SIGPIPE, so
//! `halfmesh info big.msh | head` would end in a panic. [`outln!`] writes through
//! [`line`] instead: a closed pipe ends the process quietly with status 0 (the reader
//! has all it wanted; every output file is already in place by the time reports are
//! printed), any other write error is reported with status 1.

use std::fmt;
use std::io::{ErrorKind, Write};

/// Like `println!`, through [`line`].
macro_rules! outln {
    ($($arg:tt)*) => {
        $crate::output::line(format_args!($($arg)*))
    };
}

/// Writes one line on stdout; see the module documentation for errors.
pub fn line(args: fmt::Arguments<'_>) {
    let mut out = std::io::stdout().lock();
    if let Err(e) = writeln!(out, "{args}").and_then(|()| out.flush()) {
        if e.kind() == ErrorKind::BrokenPipe {
            std::process::exit(0);
        }
        eprintln!("halfmesh: error: cannot write to stdout: {e}");
        std::process::exit(1);
    }
}
