//! PDF figures: a figure's SVG converted by svg2pdf (typst's converter over
//! usvg's tree), the text kept as text in the fonts it is drawn in, each
//! font embedded (subset), at print size.

use std::path::Path;
use std::sync::{Arc, OnceLock};

use usvg::fontdb;

use crate::figure::write_file;
use crate::style::{FONT_FAMILY, PX_PER_PT};
use crate::FigureError;

/// The system's fonts, loaded once (fontconfig's folders), `sans-serif`
/// being the figures' font.
fn fonts() -> Arc<fontdb::Database> {
    static FONTS: OnceLock<Arc<fontdb::Database>> = OnceLock::new();
    FONTS
        .get_or_init(|| {
            let mut db = fontdb::Database::new();
            db.load_system_fonts();
            db.set_sans_serif_family(FONT_FAMILY);
            Arc::new(db)
        })
        .clone()
}

/// Converts the SVG file `svg` (as [`Figure::write`](crate::Figure::write)
/// writes it) into the PDF `pdf`: one page the figure's print size
/// ([`PX_PER_PT`] pixels a point: a column figure is 8.5 cm wide), its
/// text in the figures' font, embedded.
///
/// Errors: [`FigureError::Write`] when a file cannot be read or written,
/// [`FigureError::Font`] when the figures' font is not installed,
/// [`FigureError::Pdf`] when the SVG cannot be read or converted.
pub fn svg_to_pdf(svg: &Path, pdf: &Path) -> Result<(), FigureError> {
    let text = std::fs::read_to_string(svg).map_err(|source| FigureError::Write {
        path: svg.to_path_buf(),
        source,
    })?;
    let fonts = fonts();
    let wanted = fontdb::Query {
        families: &[fontdb::Family::Name(FONT_FAMILY)],
        ..Default::default()
    };
    if fonts.query(&wanted).is_none() {
        return Err(FigureError::Font {
            path: svg.to_path_buf(),
            family: FONT_FAMILY.into(),
        });
    }
    let failed = |reason: String| FigureError::Pdf {
        path: svg.to_path_buf(),
        reason,
    };
    let mut options = usvg::Options {
        font_family: FONT_FAMILY.into(),
        ..Default::default()
    };
    options.fontdb = fonts;
    let tree = usvg::Tree::from_str(&text, &options).map_err(|e| failed(e.to_string()))?;
    let page = svg2pdf::PageOptions {
        dpi: (72.0 * PX_PER_PT) as f32,
    };
    let bytes = svg2pdf::to_pdf(&tree, svg2pdf::ConversionOptions::default(), page)
        .map_err(|e| failed(e.to_string()))?;
    write_file(pdf, &bytes)
}
