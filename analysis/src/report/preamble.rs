//! The opening of `report.html`, before the tables: what made the data.
//! Either the user's own HTML fragment, put in as it is, or a list of the
//! steps that made the data, which the report renders with its own
//! escaping. The steps' file (`plumelab.preamble/1`, JSON) is read and
//! written here.

use std::fmt::Write as _;
use std::path::Path;

use serde::{Deserialize, Serialize};

use super::text::html_escape;
use crate::AnalysisError;

/// The `format` of a preamble steps file.
pub const PREAMBLE_FORMAT: &str = "plumelab.preamble/1";

/// What `report.html` opens with, before the tables.
#[derive(Debug, Clone, Default, PartialEq)]
pub enum Preamble {
    /// Nothing (the default).
    #[default]
    None,
    /// An HTML fragment of the user's, put in as it is.
    Html(String),
    /// The steps that made the data, rendered and escaped by the report.
    Steps(PreambleSteps),
}

/// The steps that made the analysed data, with their commands (so that
/// every number can be traced and remade): a heading, a paragraph, then
/// one numbered item per step.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PreambleSteps {
    /// Always [`PREAMBLE_FORMAT`] in a file.
    pub format: String,
    /// The section's heading, plain text.
    pub heading: String,
    /// The paragraph under it, plain text.
    pub introduction: String,
    /// The steps, in the order they ran.
    pub steps: Vec<PreambleStep>,
}

/// One step that made data: what it did, the commands it ran and what
/// they found.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PreambleStep {
    /// What the step did, in words.
    pub title: String,
    /// The command lines it ran, in order (shown preformatted).
    pub commands: Vec<String>,
    /// What it found: (name, value) pairs, in words.
    pub results: Vec<(String, String)>,
}

impl PreambleSteps {
    /// Steps under `heading` and `introduction`, in [`PREAMBLE_FORMAT`].
    pub fn new(heading: &str, introduction: &str, steps: Vec<PreambleStep>) -> Self {
        PreambleSteps {
            format: PREAMBLE_FORMAT.into(),
            heading: heading.into(),
            introduction: introduction.into(),
            steps,
        }
    }

    /// Writes the steps as a preamble file (JSON) that [`Preamble::read`]
    /// reads back.
    pub fn write(&self, path: &Path) -> Result<(), AnalysisError> {
        let text = serde_json::to_string_pretty(self).expect("steps are JSON") + "\n";
        super::write(path, &text)
    }

    fn html(&self) -> String {
        let escape = html_escape;
        let mut h = String::new();
        let _ = writeln!(h, "<h2>{}</h2>", escape(&self.heading));
        let _ = writeln!(h, "<p>{}</p>", escape(&self.introduction));
        h += "<ol>\n";
        for s in &self.steps {
            let _ = write!(h, "<li><b>{}</b><pre>", escape(&s.title));
            for c in &s.commands {
                let _ = writeln!(h, "{}", escape(c));
            }
            h += "</pre><ul>";
            for (name, value) in &s.results {
                let _ = write!(h, "<li>{}: {}</li>", escape(name), escape(value));
            }
            h += "</ul></li>\n";
        }
        h += "</ol>\n";
        h
    }
}

impl Preamble {
    /// Reads a preamble file: a `.json` file is a [`PreambleSteps`] file
    /// (format [`PREAMBLE_FORMAT`]), anything else an HTML fragment put in
    /// as it is.
    pub fn read(path: &Path) -> Result<Preamble, AnalysisError> {
        let text = std::fs::read_to_string(path).map_err(|source| AnalysisError::Read {
            path: path.to_path_buf(),
            source,
        })?;
        if !path.extension().is_some_and(|e| e == "json") {
            return Ok(Preamble::Html(text));
        }
        let bad = |reason: String| AnalysisError::Preamble {
            path: path.to_path_buf(),
            reason,
        };
        let steps: PreambleSteps = serde_json::from_str(&text).map_err(|e| bad(e.to_string()))?;
        if steps.format != PREAMBLE_FORMAT {
            return Err(bad(format!(
                "format is '{}', not '{PREAMBLE_FORMAT}'",
                steps.format
            )));
        }
        Ok(Preamble::Steps(steps))
    }

    /// The preamble as HTML for the page (empty for none).
    pub(super) fn html(&self) -> String {
        match self {
            Preamble::None => String::new(),
            Preamble::Html(fragment) => fragment.clone(),
            Preamble::Steps(steps) => steps.html(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn steps_are_escaped_and_read_back_from_their_file() {
        let steps = PreambleSteps::new(
            "How <this> was made",
            "a & b",
            vec![PreambleStep {
                title: "one".into(),
                commands: vec!["plumelab sim runs --where 'x < 2'".into()],
                results: vec![("runs".into(), "3 <ok>".into())],
            }],
        );
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("preamble.json");
        steps.write(&path).unwrap();
        let read = Preamble::read(&path).unwrap();
        assert_eq!(read, Preamble::Steps(steps));
        assert_eq!(
            read.html(),
            "<h2>How &lt;this&gt; was made</h2>\n<p>a &amp; b</p>\n<ol>\n<li><b>one</b><pre>plumelab sim runs --where 'x &lt; 2'\n</pre><ul><li>runs: 3 &lt;ok&gt;</li></ul></li>\n</ol>\n"
        );
    }

    #[test]
    fn another_file_is_an_html_fragment_and_a_bad_steps_file_is_named() {
        let dir = tempfile::tempdir().unwrap();
        let html = dir.path().join("mine.html");
        std::fs::write(&html, "<p>mine & <b>as is</b></p>\n").unwrap();
        assert_eq!(
            Preamble::read(&html).unwrap().html(),
            "<p>mine & <b>as is</b></p>\n"
        );
        let json = dir.path().join("steps.json");
        std::fs::write(
            &json,
            r#"{"format": "other/1", "heading": "", "introduction": "", "steps": []}"#,
        )
        .unwrap();
        let e = Preamble::read(&json).unwrap_err().to_string();
        assert!(e.contains("steps.json") && e.contains("other/1"), "{e}");
    }
}
