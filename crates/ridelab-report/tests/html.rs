//! The HTML report: escaping, no external references, atomic write.

mod common;

use common::{psd_plot, temp_dir};
use ridelab_report::{escape_html, write_figure, write_html, Figure, FigureKind, HtmlReport, Section, Table};

fn report(dir: &std::path::Path) -> HtmlReport {
    let mut plot = psd_plot(300);
    plot.title = "PSD <script>alert('t')</script>".into();
    let fig = write_figure(&Figure { file_stem: "psd".into(), kind: FigureKind::Line(plot) }, dir).unwrap();
    HtmlReport {
        title: "ridelab compare <script>alert(1)</script>".into(),
        subtitle: "5 mounts & 1 terrain".into(),
        incomplete: Some("mount `hpi` failed: <diverged>".into()),
        parameters: vec![
            ("duration".into(), "60 s".into()),
            ("source".into(), "see https://example.org/x".into()),
        ],
        provenance: vec![("seed".into(), "42".into()), ("vcs".into(), "http://host/repo".into())],
        sections: vec![Section {
            heading: "Results".into(),
            paragraphs: vec!["a < b && c > d \"quoted\" 'single'".into()],
            tables: vec![Table {
                caption: "Table 5 <script>alert(2)</script>".into(),
                header: vec!["mount".into(), "rms (m/s²)".into()],
                rows: vec![vec!["tri".into(), "0.652".into()], vec!["pi".into()]],
            }],
            figures: vec![fig],
        }],
        version: "0.1.0".into(),
    }
}

#[test]
fn script_in_captions_and_titles_is_escaped() {
    let dir = temp_dir("html-escape");
    let path = dir.join("report.html");
    write_html(&report(&dir), &path).unwrap();
    let html = std::fs::read_to_string(&path).unwrap();
    assert!(!html.to_lowercase().contains("<script"), "no script element anywhere");
    assert!(html.contains("Table 5 &lt;script&gt;alert(2)&lt;/script&gt;"));
    assert!(html.contains("ridelab compare &lt;script&gt;"));
    assert!(html.contains("a &lt; b &amp;&amp; c &gt; d &quot;quoted&quot; &#39;single&#39;"));
    assert!(html.contains("&lt;diverged&gt;"), "banner escaped");
    assert_eq!(escape_html("<&>\"'"), "&lt;&amp;&gt;&quot;&#39;");
}

#[test]
fn report_has_no_external_reference_at_all() {
    let dir = temp_dir("html-offline");
    let path = dir.join("report.html");
    write_html(&report(&dir), &path).unwrap();
    let html = std::fs::read_to_string(&path).unwrap();
    let lower = html.to_lowercase();
    for bad in ["http://", "https://", "src=", "<link", "@import", "url("] {
        assert!(!lower.contains(bad), "report contains `{bad}`");
    }
    // The figure is inline, and the URL-looking values still read the same.
    assert!(html.contains("<svg") && html.contains("</svg>"));
    assert!(html.contains("https:&#x2F;&#x2F;example.org/x"));
}

#[test]
fn report_contains_tables_parameters_provenance_and_version() {
    let dir = temp_dir("html-content");
    let html = report(&dir).render();
    assert!(html.starts_with("<!DOCTYPE html>"));
    assert!(html.contains("<style>") && html.contains("</html>"));
    for needle in [
        "duration",
        "60 s",
        "seed",
        "42",
        "ridelab 0.1.0",
        "Incomplete report",
        "<td class=\"num\">0.652</td>",
    ] {
        assert!(html.contains(needle), "report has {needle}");
    }
    // A short row is padded to the header width.
    assert!(html.contains("<tr><td>pi</td><td></td></tr>"));
}

#[test]
fn html_is_written_atomically_and_replaces_the_old_file() {
    let dir = temp_dir("html-atomic");
    let path = dir.join("report.html");
    std::fs::write(&path, "old").unwrap();
    write_html(&report(&dir), &path).unwrap();
    assert!(std::fs::read_to_string(&path).unwrap().starts_with("<!DOCTYPE html>"));
    let leftovers: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.contains(".tmp-"))
        .collect();
    assert!(leftovers.is_empty(), "{leftovers:?}");
    let e = write_html(&report(&dir), &dir.join("missing-dir").join("r.html")).unwrap_err();
    assert!(e.to_string().contains("missing-dir"), "error names the file: {e}");
}
