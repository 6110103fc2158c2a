//! The [`Figure`] trait, its errors, the formats a figure is written in
//! and the one writer every chart goes through.

use std::path::{Path, PathBuf};

use plotters::coord::Shift;
use plotters::prelude::*;

use crate::style::{FONT_FAMILY, SIZE};

/// A figure that cannot be written.
#[derive(Debug, thiserror::Error)]
pub enum FigureError {
    /// plotters failed while drawing into one of the files.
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
    /// A figure's file (its SVG, the data CSV, a PDF) cannot be written or
    /// read back.
    #[error("cannot write {path}: {source}")]
    Write {
        /// The file.
        path: PathBuf,
        /// The operating system's error.
        source: std::io::Error,
    },
    /// The SVG cannot be turned into a PDF.
    #[error("cannot convert {path} to PDF: {reason}")]
    Pdf {
        /// The SVG file.
        path: PathBuf,
        /// What the SVG reader or the PDF writer reported.
        reason: String,
    },
    /// The figures' font is not installed, so a PDF could not embed it.
    #[error("{path}: the font {family} is not installed (Debian: apt-get install fonts-dejavu-core); a PDF embeds the font its text is drawn in")]
    Font {
        /// The SVG file being converted.
        path: PathBuf,
        /// The font family looked for.
        family: String,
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

/// A file format a figure is written in.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum FigureFormat {
    /// SVG: vector, its text left to the viewer's fonts (the figures'
    /// font named first, `sans-serif` after it).
    Svg,
    /// PNG: 3 px per printed point (216 dpi at print size).
    Png,
    /// PDF: vector, at print size (8.5 cm a column), the fonts its text
    /// uses embedded; converted from the SVG by [`svg_to_pdf`](crate::svg_to_pdf).
    Pdf,
}

impl FigureFormat {
    /// The file name's extension: `svg`, `png`, `pdf`.
    pub fn extension(self) -> &'static str {
        match self {
            FigureFormat::Svg => "svg",
            FigureFormat::Png => "png",
            FigureFormat::Pdf => "pdf",
        }
    }
}

/// `STEM.EXTENSION`: the extension appended, so that a stem with a dot in
/// its name (`D-dgap-0.05`) keeps it.
pub fn figure_file(stem: &Path, extension: &str) -> PathBuf {
    let mut name = stem.as_os_str().to_owned();
    name.push(".");
    name.push(extension);
    PathBuf::from(name)
}

/// A chart description that can be written as `STEM.svg` and `STEM.png`,
/// with the data it was drawn from in `STEM.csv`.
///
/// Implemented by every chart of this crate (and only by them: the drawing
/// itself is the crate's business).
pub trait Figure: sealed::Draw {
    /// Draws the figure into STEM.svg and STEM.png and writes its data to
    /// STEM.csv (creating STEM's folder); returns the three paths in that
    /// order. A description with nothing to draw is
    /// [`FigureError::Empty`] and creates no file.
    fn write(&self, stem: &Path) -> Result<Vec<PathBuf>, FigureError> {
        if let Err(reason) = self.check() {
            return Err(FigureError::Empty {
                path: stem.to_path_buf(),
                reason: reason.into(),
            });
        }
        let svg = figure_file(stem, "svg");
        let png = figure_file(stem, "png");
        let csv = figure_file(stem, "csv");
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
        let mut text = String::new();
        draw_file(self, SVGBackend::with_string(&mut text, self.size())).map_err(failed(&svg))?;
        write_file(&svg, &with_fallback_font(&text))?;
        draw_file(self, BitMapBackend::new(&png, self.size())).map_err(failed(&png))?;
        write_file(&csv, self.data_csv().as_bytes())?;
        Ok(vec![svg, png, csv])
    }
}

/// Writes `text` to `path`.
pub(crate) fn write_file(path: &Path, text: &[u8]) -> Result<(), FigureError> {
    std::fs::write(path, text).map_err(|source| FigureError::Write {
        path: path.to_path_buf(),
        source,
    })
}

/// The SVG with `sans-serif` named after the figures' font, for a viewer
/// without it (plotters writes the one family it draws with).
fn with_fallback_font(svg: &str) -> Vec<u8> {
    svg.replace(
        &format!("font-family=\"{FONT_FAMILY}\""),
        &format!("font-family=\"{FONT_FAMILY}, sans-serif\""),
    )
    .into_bytes()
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
        /// The data the figure is drawn from, as CSV: a header line, then
        /// one row per drawn value.
        fn data_csv(&self) -> String;
    }
}
