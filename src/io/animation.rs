//! Animated PNG (APNG) of a frame series, written as the frames come.
//!
//! [`AnimationWriter`] renders each pushed mesh like [`render_image`] (colour bar,
//! axes, title and quality line) and appends it to the file at once, so a long series
//! never sits in memory: only the frame being drawn does. The file is written to a
//! temporary beside the target and renamed over it by [`AnimationWriter::finish`];
//! dropped unfinished, it leaves nothing behind.
//!
//! APNG (rather than GIF) keeps the full 24-bit colour of the quality map without
//! palette dithering, plays in every current browser, and its first frame is an
//! ordinary PNG for viewers without animation support. The `png` crate that writes it
//! is already in the tree for the still pictures.
//!
//! ```no_run
//! use halfmesh::io::animation::AnimationWriter;
//! use halfmesh::io::render::RenderOptions;
//! # fn frames() -> Vec<halfmesh::io::MeshData> { Vec::new() }
//! let frames = frames();
//! let mut anim = AnimationWriter::create(
//!     "out/deform.png".as_ref(),
//!     &RenderOptions::default(),
//!     frames.len() as u32,
//!     10,
//!     &[],
//! )?;
//! for (k, m) in frames.iter().enumerate() {
//!     anim.push(m, &format!("frame {k}"))?;
//! }
//! anim.finish()?;
//! # Ok::<(), halfmesh::io::IoError>(())
//! ```

use super::render::{bounding_window, render_image, RenderOptions};
use super::{IoError, MeshData, PendingFile};
use std::fs::File;
use std::path::Path;

/// Writes an animated PNG one frame at a time.
pub struct AnimationWriter {
    pending: PendingFile,
    options: RenderOptions,
    n_frames: u32,
    fps: u16,
    pushed: u32,
    /// Picture size, fixed by the first frame.
    size: Option<(u32, u32)>,
    png: Option<png::Writer<File>>,
}

impl std::fmt::Debug for AnimationWriter {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("AnimationWriter")
            .field("path", &self.pending.path())
            .field("n_frames", &self.n_frames)
            .field("pushed", &self.pushed)
            .finish()
    }
}

impl AnimationWriter {
    /// Starts an animation of exactly `n_frames` frames shown at `fps` frames per second
    /// (1 to 1000), drawn with `options`, to be written at `path` (refused when it is one
    /// of `inputs`).
    ///
    /// Every frame shows the same region so the picture does not jump: `options.window`,
    /// or else the bounding box of the first frame.
    pub fn create(
        path: &Path,
        options: &RenderOptions,
        n_frames: u32,
        fps: u32,
        inputs: &[&Path],
    ) -> Result<AnimationWriter, IoError> {
        let invalid = |msg: String| IoError::Invalid {
            path: path.to_path_buf(),
            msg,
        };
        if n_frames == 0 {
            return Err(invalid("an animation needs at least one frame".into()));
        }
        let fps = u16::try_from(fps)
            .ok()
            .filter(|f| (1..=1000).contains(f))
            .ok_or_else(|| invalid(format!("{fps} frames per second (1 to 1000)")))?;
        Ok(AnimationWriter {
            pending: PendingFile::create(path, inputs)?,
            options: options.clone(),
            n_frames,
            fps,
            pushed: 0,
            size: None,
            png: None,
        })
    }

    fn invalid(&self, msg: String) -> IoError {
        IoError::Invalid {
            path: self.pending.path().to_path_buf(),
            msg,
        }
    }

    /// Draws `mesh` with `title` as the next frame and appends it to the file.
    pub fn push(&mut self, mesh: &MeshData, title: &str) -> Result<(), IoError> {
        if self.pushed == self.n_frames {
            return Err(self.invalid(format!(
                "frame {} pushed to an animation of {} frames",
                self.pushed + 1,
                self.n_frames
            )));
        }
        if self.options.window.is_none() {
            self.options.window = Some(bounding_window(mesh));
        }
        self.options.title = Some(title.to_string());
        let frame = self.pushed;
        let img = render_image(mesh, &self.options)
            .map_err(|msg| self.invalid(format!("frame {frame}: {msg}")))?;
        let size = (img.width, img.height);
        if *self.size.get_or_insert(size) != size {
            return Err(self.invalid(format!("frame {frame} has another size")));
        }
        let path = self.pending.path().to_path_buf();
        let png_err = |e: png::EncodingError| IoError::Invalid {
            path: path.clone(),
            msg: format!("APNG encoding: {e}"),
        };
        if self.png.is_none() {
            let file = self
                .pending
                .file()
                .try_clone()
                .map_err(|e| IoError::io(self.pending.path(), e))?;
            let mut e = png::Encoder::new(file, img.width, img.height);
            e.set_color(png::ColorType::Rgb);
            e.set_depth(png::BitDepth::Eight);
            e.set_compression(png::Compression::Fast);
            e.set_animated(self.n_frames, 0).map_err(png_err)?;
            e.set_frame_delay(1, self.fps).map_err(png_err)?;
            self.png = Some(e.write_header().map_err(png_err)?);
        }
        if let Some(w) = self.png.as_mut() {
            w.write_image_data(&img.rgb).map_err(png_err)?;
        }
        self.pushed += 1;
        Ok(())
    }

    /// Frames pushed so far.
    pub fn frames_written(&self) -> u32 {
        self.pushed
    }

    /// Closes the file and renames it over the target; an error when fewer frames than
    /// announced were pushed (the target is then left as it was).
    pub fn finish(mut self) -> Result<(), IoError> {
        if self.pushed != self.n_frames {
            return Err(self.invalid(format!(
                "{} of {} frames pushed",
                self.pushed, self.n_frames
            )));
        }
        if let Some(w) = self.png.take() {
            w.finish()
                .map_err(|e| self.invalid(format!("APNG encoding: {e}")))?;
        }
        self.pending.commit()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn strip(shift: f64) -> MeshData {
        MeshData {
            positions: vec![
                [0.0, 0.0, 0.0],
                [1.0, 0.0, 0.0],
                [2.0, 0.0, 0.0],
                [0.0, 1.0, 0.0],
                [1.0 + shift, 1.0, 0.0],
                [2.0, 1.0, 0.0],
            ],
            triangles: vec![[0, 1, 4], [0, 4, 3], [1, 2, 5], [1, 5, 4]],
            triangle_tags: vec![0; 4],
            ..MeshData::default()
        }
    }

    #[test]
    fn frames_stream_into_an_apng_that_reads_back() {
        let dir = std::env::temp_dir().join(format!("halfmesh-anim-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("a.png");
        let o = RenderOptions {
            width: 400,
            ..RenderOptions::default()
        };
        let mut a = AnimationWriter::create(&path, &o, 3, 5, &[]).unwrap();
        for k in 0..3 {
            a.push(&strip(0.3 * k as f64), &format!("frame {k}"))
                .unwrap();
        }
        assert!(!path.exists(), "nothing at the target before finish");
        a.finish().unwrap();
        let dec = png::Decoder::new(std::io::BufReader::new(File::open(&path).unwrap()));
        let mut r = dec.read_info().unwrap();
        let info = r.info();
        assert_eq!(info.animation_control.map(|c| c.num_frames), Some(3));
        assert_eq!(info.width, 400);
        let still = render_image(
            &strip(0.0),
            &RenderOptions {
                title: Some("frame 0".into()),
                window: Some(bounding_window(&strip(0.0))),
                ..o.clone()
            },
        )
        .unwrap();
        assert_eq!(info.height, still.height);
        let mut buf = vec![0; r.output_buffer_size().unwrap()];
        let mut frames = Vec::new();
        while let Ok(f) = r.next_frame(&mut buf) {
            frames.push(buf[..f.buffer_size()].to_vec());
        }
        assert_eq!(frames.len(), 3);
        assert_eq!(frames[0], still.rgb, "the first frame is the still picture");
        assert_ne!(frames[1], frames[2], "frames differ as the mesh moves");
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn wrong_frame_counts_are_refused_and_leave_nothing() {
        let dir = std::env::temp_dir().join(format!("halfmesh-anim2-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("b.png");
        let o = RenderOptions {
            width: 300,
            ..RenderOptions::default()
        };
        assert!(AnimationWriter::create(&path, &o, 0, 5, &[]).is_err());
        assert!(AnimationWriter::create(&path, &o, 2, 0, &[]).is_err());
        let mut a = AnimationWriter::create(&path, &o, 1, 5, &[]).unwrap();
        a.push(&strip(0.0), "one").unwrap();
        assert!(matches!(
            a.push(&strip(0.0), "two"),
            Err(IoError::Invalid { .. })
        ));
        let mut short = AnimationWriter::create(&path, &o, 2, 5, &[]).unwrap();
        short.push(&strip(0.0), "one").unwrap();
        assert!(short.finish().is_err());
        drop(a);
        assert_eq!(std::fs::read_dir(&dir).unwrap().count(), 0);
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
