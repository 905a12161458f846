//! Loading the bench cases for the integration tests.
#![allow(dead_code)]

use halfmesh_deform::bench::BenchCase;
use std::path::PathBuf;

pub fn bench_dir() -> PathBuf {
    PathBuf::from(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../../shared/bench"
    ))
}

pub fn load(name: &str) -> BenchCase {
    BenchCase::load(&bench_dir().join(name)).unwrap_or_else(|e| panic!("bench case {name}: {e}"))
}

pub const CASES: [&str; 3] = ["bar", "cylinder", "particles"];
