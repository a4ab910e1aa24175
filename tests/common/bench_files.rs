//! What the bench tests share: the files a suite writes, read back and checked.
#![allow(dead_code)]

use eyelet::bench;

/// The CSV's rows, all as wide as the header.
pub fn parse_csv(path: &std::path::Path) -> Vec<Vec<String>> {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let rows: Vec<Vec<String>> = text.lines().map(bench::report::parse_csv_line).collect();
    assert!(rows.len() > 1, "{}: no data rows", path.display());
    for r in &rows {
        assert_eq!(r.len(), rows[0].len(), "{}: {r:?}", path.display());
    }
    rows
}

/// The values of the column headed `name`, row by row.
pub fn column<'a>(rows: &'a [Vec<String>], name: &str) -> impl Iterator<Item = &'a str> {
    let i = rows[0]
        .iter()
        .position(|c| c == name)
        .unwrap_or_else(|| panic!("no {name}"));
    rows[1..].iter().map(move |r| r[i].as_str())
}

/// `SUITE.md` (titled, with a mark) and `SUITE.png` (a real plot) in `dir`.
pub fn check_files(dir: &std::path::Path, suite: &str) {
    let md = std::fs::read_to_string(dir.join(format!("{suite}.md"))).unwrap();
    assert!(md.starts_with(&format!("# eyelet bench {suite}")), "{md}");
    assert!(md.contains("PASS") || md.contains("SHORT"), "{md}");
    let png = image::open(dir.join(format!("{suite}.png"))).unwrap();
    assert!(png.width() > 100 && png.height() > 50);
}
