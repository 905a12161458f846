//! `halfmesh render IN OUT.svg|png`: a picture of a planar mesh coloured by quality.

use super::{print_json, read_input, refuse_clobber};
use crate::args::RenderArgs;
use crate::error::{CliError, CliResult};
use crate::meshconv::{build, AnyMesh};
use crate::progress::with_spinner;
use halfmesh::io::render::{png_to_bytes, svg_to_string, RenderOptions};
use halfmesh::io::{write_atomic, Format};
use serde::Serialize;

/// The `render` report.
#[derive(Debug, Serialize)]
struct RenderReport {
    /// The input path as given.
    input: String,
    /// The picture written.
    output: String,
    /// `svg` or `png`.
    format: String,
    /// Width in pixels.
    width: u32,
    /// The zoom window, if one was given.
    window: Option<[f64; 4]>,
    /// Size of the picture file.
    bytes: usize,
}

/// Runs `render`.
pub fn run(a: &RenderArgs, json: bool) -> CliResult {
    refuse_clobber(&a.input, &a.output, false)?;
    let format = match a.format.or_else(|| Format::from_path(&a.output)) {
        Some(f @ (Format::Svg | Format::Png)) => f,
        _ => {
            return Err(CliError::Usage {
                path: a.output.clone(),
                msg: "render writes .svg or .png (or give --format svg|png)".into(),
            })
        }
    };
    let data = read_input(&a.input, a.input_format)?;
    let built = build(&data, &a.input)?;
    if !matches!(built.mesh, AnyMesh::Planar(_)) {
        return Err(CliError::input(
            &a.input,
            "render needs a planar mesh (every z = 0)",
        ));
    }
    // The picture names its source; the quality line under the title is added by the
    // renderer.
    let name = a.input.file_name().map_or_else(
        || a.input.display().to_string(),
        |n| n.to_string_lossy().into_owned(),
    );
    let opt = RenderOptions {
        width: a.width,
        window: a.window.map(|w| w.0),
        title: Some(match a.window {
            Some(w) => format!("{name} (window {:?})", w.0),
            None => name,
        }),
        ..RenderOptions::default()
    };
    let bytes = with_spinner(format!("drawing {}", a.output.display()), || {
        if format == Format::Svg {
            svg_to_string(&data, &opt).map(String::into_bytes)
        } else {
            png_to_bytes(&data, &opt)
        }
    })
    .map_err(|msg| CliError::input(&a.input, msg))?;
    write_atomic(&a.output, &[&a.input], |w| w.write_all(&bytes))?;
    let r = RenderReport {
        input: a.input.display().to_string(),
        output: a.output.display().to_string(),
        format: format.to_string(),
        width: a.width,
        window: opt.window,
        bytes: bytes.len(),
    };
    if json {
        print_json(&r);
    } else {
        outln!("wrote {} ({}, {} bytes)", r.output, r.format, r.bytes);
    }
    Ok(())
}
