//! CSV tables with RFC 4180 quoting: a field that holds a comma, a double quote or a line break
//! is enclosed in double quotes, with its quotes doubled, so that every row parses into exactly
//! as many fields as the header (model names such as `ws[front, lead]` hold commas). Numbers
//! are written with seven significant digits; a missing (non-converged) value is an empty
//! field.

/// A CSV table under construction.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Csv {
    /// Header names (with units).
    pub header: Vec<String>,
    /// Rows.
    pub rows: Vec<Vec<String>>,
}

/// One field, quoted if it must be.
pub fn field(s: &str) -> String {
    if s.contains([',', '"', '\n', '\r']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
    }
}

/// One record (a line without its terminator).
pub fn record<S: AsRef<str>>(fields: &[S]) -> String {
    fields
        .iter()
        .map(|f| field(f.as_ref()))
        .collect::<Vec<_>>()
        .join(",")
}

/// Split one record into its fields (quoted fields unquoted); `None` for an unterminated quote.
pub fn parse_record(line: &str) -> Option<Vec<String>> {
    let mut out = Vec::new();
    let mut cur = String::new();
    let mut chars = line.chars().peekable();
    let mut quoted = false;
    let mut at_start = true;
    while let Some(c) = chars.next() {
        if quoted {
            match c {
                '"' if chars.peek() == Some(&'"') => {
                    cur.push('"');
                    chars.next();
                }
                '"' => quoted = false,
                c => cur.push(c),
            }
        } else {
            match c {
                '"' if at_start => quoted = true,
                ',' => {
                    out.push(std::mem::take(&mut cur));
                    at_start = true;
                    continue;
                }
                c => cur.push(c),
            }
        }
        at_start = false;
    }
    if quoted {
        return None;
    }
    out.push(cur);
    Some(out)
}

impl Csv {
    /// New table with a header.
    pub fn new<S: AsRef<str>>(header: &[S]) -> Self {
        Csv {
            header: header.iter().map(|s| s.as_ref().to_string()).collect(),
            rows: Vec::new(),
        }
    }

    /// Append a row.
    pub fn push(&mut self, row: Vec<String>) {
        self.rows.push(row);
    }

    /// Render: header and rows, each terminated by a newline.
    pub fn render(&self) -> String {
        let mut s = record(&self.header);
        s.push('\n');
        for r in &self.rows {
            s.push_str(&record(r));
            s.push('\n');
        }
        s
    }
}

/// Format a number for CSV (empty for non-finite, which marks a missing value).
pub fn num(x: f64) -> String {
    if x.is_finite() {
        format!("{x:.6e}")
    } else {
        String::new()
    }
}

/// Format an optional number (empty for `None`).
pub fn opt(x: Option<f64>) -> String {
    x.map(num).unwrap_or_default()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A body name with a comma and a status with quotes survive a round trip, and the rendered
    /// row has as many fields as the header.
    #[test]
    fn fields_with_commas_and_quotes_are_quoted() {
        let mut c = Csv::new(&["t_s", "ws[front, lead].y_m", "status"]);
        c.push(vec![
            "1".into(),
            "2".into(),
            "not converged: \"stalled\", 3 starts".into(),
        ]);
        let text = c.render();
        let lines: Vec<&str> = text.lines().collect();
        assert_eq!(lines[0], "t_s,\"ws[front, lead].y_m\",status");
        for l in &lines {
            assert_eq!(parse_record(l).unwrap().len(), 3, "{l}");
        }
        assert_eq!(
            parse_record(lines[1]).unwrap()[2],
            "not converged: \"stalled\", 3 starts"
        );
        assert_eq!(parse_record("a,\"b"), None);
        assert_eq!(parse_record(",").unwrap(), vec!["", ""]);
        assert_eq!(num(f64::NAN), "");
        assert_eq!(num(1857.0), "1.857000e3");
    }
}
