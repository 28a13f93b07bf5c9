//! The self-contained HTML report: one file with inline CSS and inline SVG
//! figures, no script, no external reference of any kind, so it opens in a
//! browser from disk with no server and no network.

use std::fmt::Write as _;
use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::{ReportError, WrittenFigure};

/// A table with a caption, a header row and body rows of plain text cells.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Table {
    /// Caption above the table.
    pub caption: String,
    /// Column headings (include units, e.g. `weighted r.m.s. (m/s²)`).
    pub header: Vec<String>,
    /// Body rows; a row may have fewer cells than the header (the rest stay
    /// empty). Cells that look numeric are right-aligned.
    pub rows: Vec<Vec<String>>,
}

/// One section of the report.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Section {
    /// Section heading.
    pub heading: String,
    /// Paragraphs of plain text (escaped; no markup is interpreted).
    pub paragraphs: Vec<String>,
    /// Tables, after the paragraphs.
    pub tables: Vec<Table>,
    /// Figures, after the tables, inlined as SVG with their title as caption.
    pub figures: Vec<WrittenFigure>,
}

/// A whole report.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct HtmlReport {
    /// Page title and main heading.
    pub title: String,
    /// Line under the title (e.g. the study and date).
    pub subtitle: String,
    /// If set, a prominent banner says the report is incomplete and why
    /// (e.g. a mount's run failed).
    pub incomplete: Option<String>,
    /// The run's parameters as (name, value) pairs, shown as a table.
    pub parameters: Vec<(String, String)>,
    /// Provenance (seed, preset, command line, git revision...) as pairs.
    pub provenance: Vec<(String, String)>,
    /// The body.
    pub sections: Vec<Section>,
    /// The ridelab version that produced the report (shown in the footer).
    pub version: String,
}

/// Escapes text for HTML element content and quoted attribute values. Any
/// `://` is written as `:&#x2F;&#x2F;` (displayed the same), so that the file
/// never contains a literal `http://`/`https://` reference, even when a
/// parameter value quotes a URL.
pub fn escape_html(text: &str) -> String {
    let mut out = String::with_capacity(text.len() + 8);
    for c in text.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&#39;"),
            _ => out.push(c),
        }
    }
    out.replace("://", ":&#x2F;&#x2F;")
}

/// Prepares an SVG document for inlining in HTML: drops any XML prolog,
/// comments and `xmlns` attributes (not needed in HTML, and they hold URLs),
/// and neutralises any other `://`.
pub fn inline_svg(svg: &str) -> String {
    let mut s = svg.trim();
    if let Some(i) = s.find("<svg") {
        s = &s[i..];
    }
    let mut out = String::with_capacity(s.len());
    let mut rest = s;
    // Remove ` xmlns="..."` and ` xmlns:xyz="..."` attributes.
    while let Some(i) = rest.find(" xmlns") {
        out.push_str(&rest[..i]);
        let after = &rest[i + 1..];
        let Some(q1) = after.find('"') else {
            out.push_str(&rest[i..]);
            rest = "";
            break;
        };
        let Some(q2) = after[q1 + 1..].find('"') else {
            out.push_str(&rest[i..]);
            rest = "";
            break;
        };
        rest = &after[q1 + 1 + q2 + 1..];
    }
    out.push_str(rest);
    out.replace("://", ":&#x2F;&#x2F;")
}

/// True if a table cell should be right-aligned (a number, possibly signed,
/// with a unit-less suffix like `%`).
fn numeric(cell: &str) -> bool {
    let t = cell.trim().trim_end_matches('%').trim();
    !t.is_empty() && t.replace(['+', '−', '±'], "-").trim_start_matches('-').parse::<f64>().is_ok()
}

const CSS: &str = "
:root{--fg:#1b1f24;--muted:#5b6470;--line:#d6dbe1;--head:#f2f4f7;--accent:#1f77b4}
*{box-sizing:border-box}
body{margin:0;font:15px/1.5 system-ui,-apple-system,'Segoe UI','DejaVu Sans',sans-serif;color:var(--fg);background:#fff}
main{max-width:1120px;margin:0 auto;padding:24px 28px 48px}
header h1{margin:0 0 4px;font-size:28px}
header p.subtitle{margin:0 0 16px;color:var(--muted)}
.banner{border:2px solid #c62828;background:#fdecea;color:#8e1c1c;padding:10px 14px;border-radius:6px;margin:12px 0 18px;font-weight:600}
nav{border:1px solid var(--line);border-radius:6px;padding:8px 14px;margin:8px 0 20px;background:#fafbfc}
nav ol{margin:4px 0;padding-left:22px}
nav a{color:var(--accent);text-decoration:none}
h2{font-size:21px;margin:28px 0 10px;padding-bottom:4px;border-bottom:2px solid var(--line)}
table{border-collapse:collapse;margin:10px 0 18px;font-size:14px;font-variant-numeric:tabular-nums}
caption{caption-side:top;text-align:left;font-weight:600;padding:4px 0 6px}
th,td{border:1px solid var(--line);padding:4px 10px;vertical-align:top}
th{background:var(--head);text-align:left}
td.num{text-align:right;white-space:nowrap}
table.kv th{width:16em;font-weight:600}
.wide{overflow-x:auto}
figure{margin:14px 0 24px}
figure svg{display:block;max-width:100%;height:auto;border:1px solid var(--line);border-radius:4px}
figcaption{color:var(--muted);font-size:14px;margin-top:6px}
footer{margin-top:36px;padding-top:10px;border-top:1px solid var(--line);color:var(--muted);font-size:13px}
@media print{nav{display:none}figure{break-inside:avoid}}
";

fn push_kv_table(out: &mut String, caption: &str, pairs: &[(String, String)]) {
    let _ = write!(
        out,
        "<div class=\"wide\"><table class=\"kv\"><caption>{}</caption><tbody>",
        escape_html(caption)
    );
    for (k, v) in pairs {
        let _ = write!(out, "<tr><th scope=\"row\">{}</th><td>{}</td></tr>", escape_html(k), escape_html(v));
    }
    out.push_str("</tbody></table></div>\n");
}

fn push_table(out: &mut String, t: &Table) {
    out.push_str("<div class=\"wide\"><table>");
    if !t.caption.is_empty() {
        let _ = write!(out, "<caption>{}</caption>", escape_html(&t.caption));
    }
    if !t.header.is_empty() {
        out.push_str("<thead><tr>");
        for h in &t.header {
            let _ = write!(out, "<th scope=\"col\">{}</th>", escape_html(h));
        }
        out.push_str("</tr></thead>");
    }
    out.push_str("<tbody>");
    let width = t.rows.iter().map(Vec::len).max().unwrap_or(0).max(t.header.len());
    for row in &t.rows {
        out.push_str("<tr>");
        for i in 0..width {
            let cell = row.get(i).map(String::as_str).unwrap_or("");
            let class = if numeric(cell) { " class=\"num\"" } else { "" };
            let _ = write!(out, "<td{class}>{}</td>", escape_html(cell));
        }
        out.push_str("</tr>");
    }
    out.push_str("</tbody></table></div>\n");
}

impl HtmlReport {
    /// The complete HTML document.
    pub fn render(&self) -> String {
        let mut out = String::with_capacity(64 * 1024);
        let title = escape_html(&self.title);
        let _ = write!(
            out,
            "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n\
             <meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n\
             <meta name=\"generator\" content=\"ridelab {}\">\n<title>{title}</title>\n<style>{CSS}</style>\n</head>\n<body>\n<main>\n",
            escape_html(&self.version)
        );
        let _ = writeln!(out, "<header><h1>{title}</h1>");
        if !self.subtitle.is_empty() {
            let _ = write!(out, "<p class=\"subtitle\">{}</p>", escape_html(&self.subtitle));
        }
        out.push_str("</header>\n");
        if let Some(why) = &self.incomplete {
            let _ = writeln!(
                out,
                "<div class=\"banner\" role=\"alert\">Incomplete report: {}</div>",
                escape_html(why)
            );
        }
        // Contents: fragment links within this file only.
        out.push_str("<nav><strong>Contents</strong><ol>");
        for (i, s) in self.sections.iter().enumerate() {
            let _ = write!(out, "<li><a href=\"#s{}\">{}</a></li>", i + 1, escape_html(&s.heading));
        }
        out.push_str("<li><a href=\"#run\">Parameters and provenance</a></li></ol></nav>\n");
        for (i, s) in self.sections.iter().enumerate() {
            let _ = writeln!(out, "<section id=\"s{}\">\n<h2>{}</h2>", i + 1, escape_html(&s.heading));
            for p in &s.paragraphs {
                let _ = writeln!(out, "<p>{}</p>", escape_html(p));
            }
            for t in &s.tables {
                push_table(&mut out, t);
            }
            for f in &s.figures {
                let _ = writeln!(
                    out,
                    "<figure id=\"fig-{}\">{}<figcaption>{} <span>({}.svg, {}.png)</span></figcaption></figure>",
                    escape_html(&f.file_stem),
                    inline_svg(&f.svg),
                    escape_html(&f.title),
                    escape_html(&f.file_stem),
                    escape_html(&f.file_stem)
                );
            }
            out.push_str("</section>\n");
        }
        out.push_str("<section id=\"run\">\n<h2>Parameters and provenance</h2>\n");
        push_kv_table(&mut out, "Parameters of the run", &self.parameters);
        push_kv_table(&mut out, "Provenance", &self.provenance);
        out.push_str("</section>\n");
        let _ = write!(
            out,
            "<footer>Generated by ridelab {}. This file is self-contained: no script, no external resource.</footer>\n</main>\n</body>\n</html>\n",
            escape_html(&self.version)
        );
        out
    }
}

/// Writes the report to `path` atomically (temporary sibling, then rename).
/// The parent directory must exist.
///
/// # Errors
/// [`ReportError::Io`] naming `path`.
pub fn write_html(report: &HtmlReport, path: &Path) -> Result<(), ReportError> {
    crate::write_file(path, report.render().as_bytes())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn strips_xmlns_and_prolog() {
        let svg = "<?xml version=\"1.0\"?>\n<svg width=\"10\" xmlns=\"http://www.w3.org/2000/svg\" \
                   xmlns:xlink=\"http://www.w3.org/1999/xlink\" height=\"5\"><text>a://b</text></svg>";
        let s = inline_svg(svg);
        assert_eq!(s, "<svg width=\"10\" height=\"5\"><text>a:&#x2F;&#x2F;b</text></svg>");
    }

    #[test]
    fn numeric_cells() {
        assert!(numeric("0.651"));
        assert!(numeric("-12.5 %"));
        assert!(numeric("+3"));
        assert!(!numeric("tri"));
        assert!(!numeric(""));
    }
}
