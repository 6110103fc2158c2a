//! A figure's data as CSV: a header line, then one row per drawn value
//! (`STEM.csv` beside the figure, what a reader re-plots it from).

/// A CSV table being written, row by row.
pub(crate) struct Csv {
    text: String,
    columns: usize,
}

/// One field of a row.
pub(crate) enum Field<'a> {
    /// Text, quoted where it holds a comma, a quote or a line break.
    Text(&'a str),
    /// A number, written exactly (shortest round trip); empty where it is
    /// not finite (no value).
    Number(f64),
    /// A count or an index.
    Whole(usize),
    /// No value.
    Empty,
}

impl Csv {
    /// A table with these columns.
    pub(crate) fn new(header: &[&str]) -> Csv {
        let mut csv = Csv {
            text: String::new(),
            columns: header.len(),
        };
        csv.row(header.iter().map(|h| Field::Text(h)));
        csv
    }

    /// Appends one row of the table's width.
    pub(crate) fn row<'a>(&mut self, fields: impl IntoIterator<Item = Field<'a>>) {
        let fields: Vec<String> = fields
            .into_iter()
            .map(|f| match f {
                Field::Text(t) => quoted(t),
                Field::Number(v) if v.is_finite() => format!("{v}"),
                Field::Number(_) | Field::Empty => String::new(),
                Field::Whole(n) => n.to_string(),
            })
            .collect();
        debug_assert_eq!(fields.len(), self.columns, "a row of the table's width");
        self.text += &fields.join(",");
        self.text.push('\n');
    }

    /// The CSV text.
    pub(crate) fn finish(self) -> String {
        self.text
    }
}

/// A text field, quoted where it holds a comma, a quote or a line break.
fn quoted(t: &str) -> String {
    if t.contains([',', '"', '\n', '\r']) {
        format!("\"{}\"", t.replace('"', "\"\""))
    } else {
        t.to_string()
    }
}

/// One CSV line of text fields (for charts that build their rows as text).
pub(crate) fn csv_row<S: AsRef<str>>(fields: &[S]) -> String {
    let quoted: Vec<String> = fields.iter().map(|f| quoted(f.as_ref())).collect();
    quoted.join(",") + "\n"
}

/// A number for a CSV cell: empty when missing or not finite.
pub(crate) fn csv_number(v: Option<f64>) -> String {
    v.filter(|v| v.is_finite())
        .map(|v| v.to_string())
        .unwrap_or_default()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fields_are_quoted_where_needed() {
        let mut csv = Csv::new(&["name", "value", "n"]);
        csv.row([Field::Text("a, \"b\""), Field::Number(0.1), Field::Whole(3)]);
        csv.row([Field::Text("c"), Field::Number(f64::NAN), Field::Empty]);
        assert_eq!(csv.finish(), "name,value,n\n\"a, \"\"b\"\"\",0.1,3\nc,,\n");
    }
}
