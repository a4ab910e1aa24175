//! What a suite writes: tables as CSV and Markdown, pass/short marks against the issue's
//! targets, notes, and the files in the output folder.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use super::BenchError;

/// A table of strings with a header row.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Table {
    /// The column names.
    pub columns: Vec<String>,
    /// The rows, each as wide as `columns`.
    pub rows: Vec<Vec<String>>,
}

impl Table {
    /// An empty table with these columns.
    #[must_use]
    pub fn new(columns: &[&str]) -> Self {
        Self {
            columns: columns.iter().map(|c| (*c).to_owned()).collect(),
            rows: Vec::new(),
        }
    }

    /// Adds a row (as wide as the columns).
    pub fn push(&mut self, row: Vec<String>) {
        debug_assert_eq!(row.len(), self.columns.len(), "{row:?}");
        self.rows.push(row);
    }

    /// RFC 4180 CSV: fields with a comma, quote or newline are quoted.
    #[must_use]
    pub fn csv(&self) -> String {
        let line = |fields: &[String]| {
            let quoted: Vec<String> = fields
                .iter()
                .map(|f| {
                    if f.contains([',', '"', '\n']) {
                        format!("\"{}\"", f.replace('"', "\"\""))
                    } else {
                        f.clone()
                    }
                })
                .collect();
            quoted.join(",") + "\n"
        };
        let mut out = line(&self.columns);
        for r in &self.rows {
            out += &line(r);
        }
        out
    }

    /// A GitHub Markdown table.
    #[must_use]
    pub fn markdown(&self) -> String {
        let line = |fields: &[String]| format!("| {} |\n", fields.join(" | ").replace('\n', " "));
        let mut out = line(&self.columns);
        out += &line(&vec!["---".to_owned(); self.columns.len()]);
        for r in &self.rows {
            out += &line(r);
        }
        out
    }
}

/// One target the issue sets, and whether the run met it.
#[derive(Clone, Debug, PartialEq)]
pub struct Mark {
    /// What is claimed ("10k dynamic entities: CPU per frame").
    pub claim: String,
    /// The target ("<= 1 ms").
    pub target: String,
    /// What was measured.
    pub measured: String,
    /// Whether it was met; `None` where it could not be measured here.
    pub pass: Option<bool>,
}

impl Mark {
    /// `PASS`, `SHORT` or `n/a`.
    #[must_use]
    pub fn word(&self) -> &'static str {
        match self.pass {
            Some(true) => "PASS",
            Some(false) => "SHORT",
            None => "n/a",
        }
    }
}

/// Everything one suite measured.
#[derive(Clone, Debug, Default)]
pub struct SuiteReport {
    /// The suite's name (`skip`, `scale`): the stem of its files.
    pub suite: String,
    /// The adapter and backend ("llvmpipe (LLVM 15.0.6, 256 bits) on vulkan").
    pub device: String,
    /// What ran where: device, backend, sizes.
    pub context: String,
    /// The tables of the Markdown page, each under a heading.
    pub tables: Vec<(String, Table)>,
    /// The CSV files, each a file stem (`skip`, `scale_fit`) and its table.
    pub csv: Vec<(String, Table)>,
    /// Pass/short marks against the targets.
    pub marks: Vec<Mark>,
    /// Sentences the Markdown ends with.
    pub notes: Vec<String>,
}

impl SuiteReport {
    /// The marks as a table.
    #[must_use]
    pub fn marks_table(&self) -> Table {
        let mut t = Table::new(&["", "claim", "target", "measured"]);
        for m in &self.marks {
            t.push(vec![
                m.word().to_owned(),
                m.claim.clone(),
                m.target.clone(),
                m.measured.clone(),
            ]);
        }
        t
    }

    /// The Markdown page: context, tables, marks, notes, and the plot.
    #[must_use]
    pub fn markdown(&self) -> String {
        let mut out = format!("# eyelet bench {}\n\n{}\n\n", self.suite, self.context);
        let _ = writeln!(out, "![{0}]({0}.png)\n", self.suite);
        for (heading, table) in &self.tables {
            let _ = writeln!(out, "## {heading}\n\n{}", table.markdown());
        }
        if !self.marks.is_empty() {
            let _ = writeln!(out, "## Targets\n\n{}", self.marks_table().markdown());
        }
        for n in &self.notes {
            let _ = writeln!(out, "{n}\n");
        }
        out
    }

    /// Writes the CSV files, the marks (`<suite>_marks.csv`, where the suite has any) and
    /// `<suite>.md` into `dir`, creating it; returns the paths written. The plot is the
    /// suite's to draw.
    pub fn write(&self, dir: &Path) -> Result<Vec<PathBuf>, BenchError> {
        std::fs::create_dir_all(dir).map_err(|source| BenchError::Io {
            path: dir.to_owned(),
            source,
        })?;
        let mut written = Vec::new();
        for (stem, table) in &self.csv {
            written.push(write(&dir.join(format!("{stem}.csv")), &table.csv())?);
        }
        if !self.marks.is_empty() {
            let mut marks = self.marks_table();
            marks.columns[0] = "mark".to_owned();
            for row in &mut marks.rows {
                // One line per mark, so a reader can split the file by lines.
                row.iter_mut().for_each(|f| *f = f.replace('\n', " "));
            }
            let path = dir.join(format!("{}_marks.csv", self.suite));
            written.push(write(&path, &marks.csv())?);
        }
        written.push(write(
            &dir.join(format!("{}.md", self.suite)),
            &self.markdown(),
        )?);
        Ok(written)
    }
}

/// Writes `text` to `path`; returns the path (an error names it).
pub(super) fn write(path: &Path, text: &str) -> Result<PathBuf, BenchError> {
    std::fs::write(path, text).map_err(|source| BenchError::Io {
        path: path.to_owned(),
        source,
    })?;
    Ok(path.to_owned())
}

/// The fields of one line of [`Table::csv`] (RFC 4180 quoting; a field spanning lines is
/// not read back).
#[must_use]
pub fn parse_csv_line(line: &str) -> Vec<String> {
    let (mut out, mut field, mut quoted) = (Vec::new(), String::new(), false);
    let mut chars = line.chars().peekable();
    while let Some(c) = chars.next() {
        match (c, quoted) {
            ('"', true) if chars.peek() == Some(&'"') => {
                field.push('"');
                chars.next();
            }
            ('"', _) => quoted = !quoted,
            (',', false) => out.push(std::mem::take(&mut field)),
            _ => field.push(c),
        }
    }
    out.push(field);
    out
}

/// A number in a short form for tables: 3 significant digits, no exponent below 1e6.
#[must_use]
pub fn num(x: f64) -> String {
    if x.is_nan() {
        return "–".to_owned();
    }
    let a = x.abs();
    if a >= 100.0 || (x.fract() == 0.0 && a < 1e15) {
        format!("{x:.0}")
    } else if a >= 10.0 {
        format!("{x:.1}")
    } else if a >= 1.0 {
        format!("{x:.2}")
    } else {
        format!("{x:.3}")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn csv_quotes_what_needs_it_and_markdown_has_a_rule() {
        let mut t = Table::new(&["a", "b"]);
        t.push(vec!["1,5".into(), "say \"x\"".into()]);
        assert_eq!(t.csv(), "a,b\n\"1,5\",\"say \"\"x\"\"\"\n");
        let line = t.csv().lines().nth(1).unwrap().to_owned();
        assert_eq!(parse_csv_line(&line), ["1,5", "say \"x\""], "read back");
        assert_eq!(
            t.markdown(),
            "| a | b |\n| --- | --- |\n| 1,5 | say \"x\" |\n"
        );
    }

    #[test]
    fn numbers_keep_three_digits() {
        assert_eq!(num(1234.5), "1234");
        assert_eq!(num(12.345), "12.3");
        assert_eq!(num(1.2345), "1.23");
        assert_eq!(num(0.012345), "0.012");
        assert_eq!(num(f64::NAN), "–");
        assert_eq!(num(4.0), "4");
    }
}
