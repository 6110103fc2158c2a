//! The [`Figure`] trait, its errors and the one writer every chart goes
//! through.

use std::path::{Path, PathBuf};

use plotters::coord::Shift;
use plotters::prelude::*;

use crate::style::SIZE;

/// A figure that cannot be written.
#[derive(Debug, thiserror::Error)]
pub enum FigureError {
    /// plotters failed while drawing into one of the two files.
    #[error("cannot draw {path}: {source}")]
    Draw {
        /// The SVG or PNG file being drawn.
        path: PathBuf,
        /// What plotters reported.
        source: DrawError,
    },
    /// The folder of the figure cannot be created.
    #[error("cannot create {path}: {source}")]
    Folder {
        /// The folder.
        path: PathBuf,
        /// The operating system's error.
        source: std::io::Error,
    },
    /// The description has nothing to draw; no file is created.
    #[error("{path}: nothing to draw ({reason})")]
    Empty {
        /// The figure's stem (the path without `.svg` / `.png`).
        path: PathBuf,
        /// What is missing.
        reason: String,
    },
}

/// What went wrong inside plotters, as its message: plotters' error type is
/// generic over the backend, and one figure is drawn on two backends.
#[derive(Debug, thiserror::Error)]
#[error("{0}")]
pub struct DrawError(String);

impl<E: std::error::Error + Send + Sync> From<DrawingAreaErrorKind<E>> for DrawError {
    fn from(e: DrawingAreaErrorKind<E>) -> Self {
        DrawError(e.to_string())
    }
}

impl From<&'static str> for DrawError {
    fn from(reason: &'static str) -> Self {
        DrawError(reason.into())
    }
}

/// A chart description that can be written as `STEM.svg` and `STEM.png`.
///
/// Implemented by every chart of this crate (and only by them: the drawing
/// itself is the crate's business).
pub trait Figure: sealed::Draw {
    /// Draws the figure into STEM.svg and STEM.png (creating STEM's folder)
    /// and returns the two paths. A description with nothing to draw is
    /// [`FigureError::Empty`] and creates no file.
    fn write(&self, stem: &Path) -> Result<Vec<PathBuf>, FigureError> {
        if let Err(reason) = self.check() {
            return Err(FigureError::Empty {
                path: stem.to_path_buf(),
                reason: reason.into(),
            });
        }
        let svg = stem.with_extension("svg");
        let png = stem.with_extension("png");
        if let Some(dir) = stem.parent().filter(|d| !d.as_os_str().is_empty()) {
            std::fs::create_dir_all(dir).map_err(|source| FigureError::Folder {
                path: dir.to_path_buf(),
                source,
            })?;
        }
        let failed = |path: &Path| {
            let path = path.to_path_buf();
            move |source| FigureError::Draw { path, source }
        };
        draw_file(self, SVGBackend::new(&svg, self.size())).map_err(failed(&svg))?;
        draw_file(self, BitMapBackend::new(&png, self.size())).map_err(failed(&png))?;
        Ok(vec![svg, png])
    }
}

impl<T: sealed::Draw> Figure for T {}

/// One backend's file: drawn, then written out.
fn draw_file<F: sealed::Draw + ?Sized, DB: DrawingBackend>(
    figure: &F,
    backend: DB,
) -> Result<(), DrawError> {
    let root = backend.into_drawing_area();
    figure.draw(&root)?;
    root.present()?;
    Ok(())
}

pub(crate) mod sealed {
    use super::*;

    /// How a chart draws itself on any plotters backend; public only to
    /// name it in [`Figure`]'s bounds (a module no one outside can reach).
    pub trait Draw {
        /// `Err(reason)` where there is nothing to draw, checked before any
        /// file is created.
        fn check(&self) -> Result<(), &'static str>;
        /// Draws the whole figure on `root`.
        fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), DrawError>;
        /// Pixel size of the figure.
        fn size(&self) -> (u32, u32) {
            SIZE
        }
    }
}
