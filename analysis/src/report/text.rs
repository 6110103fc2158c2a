//! The report's words in HTML: numbers as its tables print them, text
//! made safe for the page (shared by every part of the page).

/// `v` with `d` decimals, `-` when missing (the report's tables).
pub(super) fn fixed(v: Option<f64>, d: usize) -> String {
    v.map(|x| format!("{x:.d$}")).unwrap_or_else(|| "-".into())
}

/// Text safe inside HTML.
pub(super) fn html_escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}
