//! Helpers shared by the integration tests.
#![allow(dead_code)]

use std::path::PathBuf;

use ridelab_report::{LinePlot, Scale, Series};

/// A fresh empty directory under the system temp dir, unique per test.
pub fn temp_dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("ridelab-report-test-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// A PSD-like log-log plot with `n` bins starting at 0 Hz (a zero value).
pub fn psd_plot(n: usize) -> LinePlot {
    let f: Vec<f64> = (0..n).map(|k| k as f64 * 0.125).collect();
    let series = ["tri", "pi", "hi", "ahi", "hpi"]
        .iter()
        .enumerate()
        .map(|(i, m)| {
            let y = f
                .iter()
                .map(|&f| if f == 0.0 { 0.0 } else { 1e-2 / (1.0 + (f / (1.5 + i as f64 * 0.2)).powi(6)) })
                .collect();
            Series::new(*m, f.clone(), y)
        })
        .collect();
    LinePlot {
        title: "Seat heave PSD".into(),
        x_label: "Frequency (Hz)".into(),
        y_label: "PSD ((m/s²)²/Hz)".into(),
        x_scale: Scale::Log10,
        y_scale: Scale::Log10,
        x_range: None,
        series,
    }
}

/// Decodes a PNG and returns (width, height, RGB bytes).
pub fn decode_png(bytes: &[u8]) -> (u32, u32, Vec<u8>) {
    assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n", "PNG signature");
    let dec = png::Decoder::new(std::io::Cursor::new(bytes));
    let mut reader = dec.read_info().expect("PNG header decodes");
    let mut buf = vec![0; reader.output_buffer_size().expect("buffer size")];
    let info = reader.next_frame(&mut buf).expect("PNG data decodes");
    assert_eq!(info.color_type, png::ColorType::Rgb);
    buf.truncate(info.buffer_size());
    (info.width, info.height, buf)
}

/// Checks the SVG text looks like a complete SVG document.
pub fn assert_svg(svg: &str) {
    let t = svg.trim();
    assert!(t.starts_with("<svg"), "SVG starts with <svg: {}", &t[..t.len().min(80)]);
    assert!(t.ends_with("</svg>"), "SVG ends with </svg>");
    assert_eq!(t.matches("<svg").count(), 1, "one svg root");
    let opens = t.matches('<').count();
    let closes = t.matches('>').count();
    assert_eq!(opens, closes, "balanced angle brackets");
    assert!(t.contains("<text"), "has text");
    assert_tags_nest(t);
}

/// Checks that start and end tags nest properly (an XML-ish well-formedness
/// check without an XML parser): `<a ...>` ... `</a>`, `<b .../>` self-closes.
pub fn assert_tags_nest(doc: &str) {
    let mut stack: Vec<String> = Vec::new();
    let mut rest = doc;
    while let Some(i) = rest.find('<') {
        let j = rest[i..].find('>').expect("tag closes") + i;
        let tag = &rest[i + 1..j];
        rest = &rest[j + 1..];
        if tag.starts_with('?') || tag.starts_with('!') {
            continue;
        }
        if let Some(name) = tag.strip_prefix('/') {
            assert_eq!(stack.pop().as_deref(), Some(name.trim()), "end tag </{name}> matches");
        } else if !tag.ends_with('/') {
            stack.push(tag.split_whitespace().next().unwrap_or("").to_string());
        }
    }
    assert!(stack.is_empty(), "unclosed tags: {stack:?}");
}
