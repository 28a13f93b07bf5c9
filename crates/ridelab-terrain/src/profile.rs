//! Sampled two-track profiles: construction, CSV input/output and linear
//! interpolation.
//!
//! The CSV format is the one of the docs/model-jiao2020.md section 6: a header
//! `x_m,left_m,right_m` and one row per sample, `x_m` strictly increasing,
//! all values finite, in metres.

use crate::TerrainError;
use std::io::{Read, Write};
use std::path::Path;

/// One of the two wheel tracks.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Track {
    /// The left track (y > 0).
    Left,
    /// The right track (y < 0).
    Right,
}

/// A two-track elevation profile sampled at increasing distances.
///
/// Interpolation is linear; when the samples are uniformly spaced (to 1e-9
/// relative) a look-up is O(1), otherwise a binary search.
#[derive(Debug, Clone, PartialEq)]
pub struct Profile {
    x_m: Vec<f64>,
    left_m: Vec<f64>,
    right_m: Vec<f64>,
    /// `Some(dx)` when the samples are uniformly spaced by `dx` metres.
    uniform_dx_m: Option<f64>,
    /// `1/dx`, 1/m, for the O(1) index guess of a uniform profile (0 otherwise).
    inv_dx_per_m: f64,
}

/// Largest profile CSV read, bytes (1 GB: about 25 million rows, 250 km
/// of two-track profile at 0.01 m).
pub const MAX_PROFILE_FILE_BYTES: u64 = 1_000_000_000;

impl Profile {
    /// Builds a profile from sample distances (m, strictly increasing, at
    /// least two) and the left and right elevations (m) at them.
    pub fn new(x_m: Vec<f64>, left_m: Vec<f64>, right_m: Vec<f64>) -> Result<Self, TerrainError> {
        if x_m.len() < 2 {
            return Err(TerrainError::Invalid(format!(
                "a profile needs at least 2 samples, got {}",
                x_m.len()
            )));
        }
        if left_m.len() != x_m.len() || right_m.len() != x_m.len() {
            return Err(TerrainError::Invalid(format!(
                "x has {} samples but left has {} and right {}",
                x_m.len(),
                left_m.len(),
                right_m.len()
            )));
        }
        for (i, ((x, l), r)) in x_m.iter().zip(&left_m).zip(&right_m).enumerate() {
            if !(x.is_finite() && l.is_finite() && r.is_finite()) {
                return Err(TerrainError::Invalid(format!("sample {i} is not finite")));
            }
            if i > 0 && *x <= x_m[i - 1] {
                return Err(TerrainError::Invalid(format!(
                    "x must increase strictly: sample {i} has x = {x} after {}",
                    x_m[i - 1]
                )));
            }
        }
        let uniform_dx_m = uniform_spacing(&x_m);
        let inv_dx_per_m = uniform_dx_m.map_or(0.0, |dx| 1.0 / dx);
        Ok(Self { x_m, left_m, right_m, uniform_dx_m, inv_dx_per_m })
    }

    /// A uniformly sampled profile: sample `i` is at `x0_m + i*dx_m`.
    pub fn uniform(x0_m: f64, dx_m: f64, left_m: Vec<f64>, right_m: Vec<f64>) -> Result<Self, TerrainError> {
        if !(dx_m.is_finite() && dx_m > 0.0) {
            return Err(TerrainError::Invalid(format!("spacing must be positive, got {dx_m} m")));
        }
        let x = (0..left_m.len()).map(|i| x0_m + i as f64 * dx_m).collect();
        let mut p = Self::new(x, left_m, right_m)?;
        p.uniform_dx_m = Some(dx_m);
        p.inv_dx_per_m = 1.0 / dx_m;
        Ok(p)
    }

    /// A flat (zero-elevation) profile over `[start_m, end_m]`.
    pub fn flat(start_m: f64, end_m: f64) -> Result<Self, TerrainError> {
        Self::new(vec![start_m, end_m], vec![0.0; 2], vec![0.0; 2])
    }

    /// The same profile with every elevation multiplied by `factor`
    /// (dimensionless, finite; distances unchanged). Multiplying by 1 gives
    /// the same numbers bit for bit.
    pub fn scaled(mut self, factor: f64) -> Result<Self, TerrainError> {
        if !factor.is_finite() {
            return Err(TerrainError::Invalid(format!("roughness scale must be finite, got {factor}")));
        }
        for z in self.left_m.iter_mut().chain(self.right_m.iter_mut()) {
            *z *= factor;
        }
        Ok(self)
    }

    /// Sample distances, m.
    pub fn x_m(&self) -> &[f64] {
        &self.x_m
    }

    /// Elevations of one track at the sample distances, m.
    pub fn track_m(&self, track: Track) -> &[f64] {
        match track {
            Track::Left => &self.left_m,
            Track::Right => &self.right_m,
        }
    }

    /// Sampled range `(first, last)` distance, m.
    pub fn range_m(&self) -> (f64, f64) {
        (self.x_m[0], self.x_m[self.x_m.len() - 1])
    }

    /// Uniform sample spacing, m, if the profile is uniformly sampled.
    pub fn uniform_spacing_m(&self) -> Option<f64> {
        self.uniform_dx_m
    }

    /// Errors unless the profile covers `[need_start_m, need_end_m]`.
    pub fn check_covers(&self, need_start_m: f64, need_end_m: f64) -> Result<(), TerrainError> {
        let (start_m, end_m) = self.range_m();
        let tol = 1e-9 * (1.0 + end_m.abs().max(start_m.abs()));
        if need_start_m < start_m - tol || need_end_m > end_m + tol {
            return Err(TerrainError::TooShort { start_m, end_m, need_start_m, need_end_m });
        }
        Ok(())
    }

    /// Elevation (m) and slope (m/m) of `track` at distance `x` (m).
    ///
    /// Linear interpolation; outside the range the end value is held (runs
    /// check coverage beforehand, so this never happens in a checked run).
    /// At a sample the slope is that of the segment to the right. Does not
    /// allocate.
    #[inline]
    pub fn elevation_and_slope(&self, track: Track, x: f64) -> (f64, f64) {
        let z = self.track_m(track);
        let n = self.x_m.len();
        let i = self.segment(x);
        let (x0, x1) = (self.x_m[i], self.x_m[i + 1]);
        let slope = (z[i + 1] - z[i]) / (x1 - x0);
        let xc = x.clamp(self.x_m[0], self.x_m[n - 1]);
        (z[i] + slope * (xc - x0), if x == xc { slope } else { 0.0 })
    }

    /// The linear piece of the profile that holds `x` (m), the same for
    /// both tracks: 0 before the first sample, `i + 1` on the segment from
    /// sample `i` to `i + 1` (a sample belongs to the segment on its
    /// right, the last sample to the last segment), the number of samples
    /// beyond the last. Between two distances of the same piece,
    /// [`Profile::elevation_and_slope`] is linear in the distance (its
    /// elevation) and constant (its slope); where the pieces differ, a
    /// profile sample (a kink) may lie between them.
    #[inline]
    pub fn piece(&self, x: f64) -> usize {
        let n = self.x_m.len();
        if x < self.x_m[0] {
            0
        } else if x > self.x_m[n - 1] {
            n
        } else {
            self.segment(x) + 1
        }
    }

    /// The segment `i` (samples `i` and `i + 1`) that
    /// [`Profile::elevation_and_slope`] interpolates on at `x`.
    #[inline]
    fn segment(&self, x: f64) -> usize {
        let n = self.x_m.len();
        let mut i = match self.uniform_dx_m {
            // A guess only (the loops below fix the segment), so a multiply
            // by 1/dx serves as well as the division.
            Some(_) => {
                let f = (x - self.x_m[0]) * self.inv_dx_per_m;
                if f <= 0.0 {
                    0
                } else {
                    (f as usize).min(n - 2)
                }
            }
            None => self.x_m.partition_point(|&xi| xi <= x).saturating_sub(1).min(n - 2),
        };
        // The segment is fixed by the sample distances alone (not by how the
        // spacing was computed), so equal samples give bit-equal look-ups.
        while i > 0 && x < self.x_m[i] {
            i -= 1;
        }
        while i + 2 < n && x >= self.x_m[i + 1] {
            i += 1;
        }
        i
    }

    /// Reads a profile CSV (`x_m,left_m,right_m`) from a file.
    ///
    /// The file must be a regular file of at most [`MAX_PROFILE_FILE_BYTES`]
    /// (checked before reading, so a device such as `/dev/zero` or an
    /// oversized export is refused at once instead of filling memory).
    pub fn read_csv_path(path: &Path) -> Result<Self, TerrainError> {
        let io = |source| TerrainError::Io { path: path.to_path_buf(), source };
        let file = std::fs::File::open(path).map_err(io)?;
        let meta = file.metadata().map_err(io)?;
        if !meta.is_file() {
            return Err(io(std::io::Error::other(
                "not a regular file (a profile is read from a CSV file on disk)",
            )));
        }
        if meta.len() > MAX_PROFILE_FILE_BYTES {
            return Err(io(std::io::Error::other(format!(
                "{} MB is larger than the {} MB a profile file may have; split the profile or coarsen its spacing",
                meta.len() / 1_000_000,
                MAX_PROFILE_FILE_BYTES / 1_000_000
            ))));
        }
        Self::read_csv(std::io::BufReader::new(file), path)
    }

    /// Reads a profile CSV from any reader; `path` names it in errors.
    pub fn read_csv<R: Read>(reader: R, path: &Path) -> Result<Self, TerrainError> {
        let err = |reason: String| TerrainError::Csv { path: path.to_path_buf(), reason };
        let mut rdr = csv::ReaderBuilder::new().has_headers(true).flexible(true).from_reader(LineBreaks {
            inner: reader,
            read: 0,
            breaks: Vec::new(),
            newlines: 0,
        });
        // Every cell is trimmed (`str::trim`, what the csv crate's `Trim::All`
        // does, without its two allocations per record).
        let header: Vec<String> = rdr
            .headers()
            .map_err(|e| err(format!("cannot read header: {e}")))?
            .iter()
            .map(|h| h.trim().to_string())
            .collect();
        let expected = ["x_m", "left_m", "right_m"];
        if header.iter().all(String::is_empty) {
            return Err(err(
                "file is empty: expected the header `x_m,left_m,right_m` and at least 2 data rows".into(),
            ));
        }
        if header.len() != 3 || header.iter().zip(expected).any(|(h, e)| h != e) {
            return Err(err(format!(
                "header must be `x_m,left_m,right_m` (distance and elevations in metres), found `{}`",
                header.join(",").escape_debug()
            )));
        }
        let (mut x, mut l, mut r) = (Vec::new(), Vec::new(), Vec::new());
        let mut rec = csv::StringRecord::new();
        loop {
            let start = rdr.position().byte();
            let more = rdr.read_record(&mut rec);
            let line = rdr.get_mut().line_at(rec.position().map_or(start, |p| p.byte()));
            if !more.map_err(|e| err(format!("line {line}: {e}")))? {
                break;
            }
            if rec.len() != 3 {
                return Err(err(format!("line {line}: expected 3 columns, found {}", rec.len())));
            }
            let mut vals = [0.0; 3];
            for (j, cell) in rec.iter().map(str::trim).enumerate() {
                let v: f64 = cell.parse().map_err(|_| {
                    err(format!(
                        "line {line}, column `{}`: `{}` is not a number",
                        expected[j],
                        cell.escape_debug()
                    ))
                })?;
                if !v.is_finite() {
                    return Err(err(format!(
                        "line {line}, column `{}`: value `{cell}` is not finite",
                        expected[j]
                    )));
                }
                vals[j] = v;
            }
            if let Some(&prev) = x.last() {
                if vals[0] <= prev {
                    return Err(err(format!(
                        "line {line}, column `x_m`: x must increase strictly, but {} follows {prev}",
                        vals[0]
                    )));
                }
            }
            x.push(vals[0]);
            l.push(vals[1]);
            r.push(vals[2]);
        }
        if x.len() < 2 {
            return Err(err(format!("a profile needs at least 2 data rows, found {}", x.len())));
        }
        Self::new(x, l, r).map_err(|e| err(e.to_string()))
    }

    /// Writes the profile as CSV (`x_m,left_m,right_m`), full precision so
    /// that reading it back gives the same numbers bit for bit.
    pub fn write_csv<W: Write>(&self, mut w: W) -> std::io::Result<()> {
        writeln!(w, "x_m,left_m,right_m")?;
        for i in 0..self.x_m.len() {
            writeln!(w, "{:?},{:?},{:?}", self.x_m[i], self.left_m[i], self.right_m[i])?;
        }
        Ok(())
    }

    /// Writes the profile to `path` atomically ([`ridelab_io::write_atomic`]:
    /// a temporary sibling renamed into place; nothing is left on failure).
    pub fn write_csv_path(&self, path: &Path) -> Result<(), TerrainError> {
        ridelab_io::write_atomic(path, |w| self.write_csv(w))
            .map_err(|source| TerrainError::Io { path: path.to_path_buf(), source })
    }
}

fn uniform_spacing(x: &[f64]) -> Option<f64> {
    let n = x.len();
    let dx = (x[n - 1] - x[0]) / (n - 1) as f64;
    let tol = 1e-9 * dx.abs().max(f64::MIN_POSITIVE);
    x.windows(2).all(|w| ((w[1] - w[0]) - dx).abs() <= tol.max(1e-12 * w[1].abs())).then_some(dx)
}

/// A reader that keeps the offsets of the line breaks (`\r`, `\n`) it
/// passes on, so that a record's line is known: the `csv` crate counts a
/// record from where it began reading, before the blank lines it skips
/// (and on the line before after a CRLF).
struct LineBreaks<R> {
    inner: R,
    /// Bytes passed on so far.
    read: u64,
    /// Offsets of the `\r` and `\n` bytes not yet passed by a record, each
    /// with the number of `\n` up to and including it.
    breaks: Vec<(u64, u64)>,
    /// The number of `\n` before the breaks kept.
    newlines: u64,
}

impl<R: Read> Read for LineBreaks<R> {
    fn read(&mut self, buf: &mut [u8]) -> std::io::Result<usize> {
        let n = self.inner.read(buf)?;
        let mut count = self.breaks.last().map_or(self.newlines, |&(_, c)| c);
        for (i, &b) in buf[..n].iter().enumerate() {
            if b == b'\n' || b == b'\r' {
                count += u64::from(b == b'\n');
                self.breaks.push((self.read + i as u64, count));
            }
        }
        self.read += n as u64;
        Ok(n)
    }
}

impl<R> LineBreaks<R> {
    /// The 1-based line of the first byte at or after `at` that is not a
    /// line break; the breaks before `at` are dropped (records come in order).
    fn line_at(&mut self, at: u64) -> u64 {
        let mut k = self.breaks.partition_point(|&(o, _)| o < at);
        let mut at = at;
        while k < self.breaks.len() && self.breaks[k].0 == at {
            at += 1;
            k += 1;
        }
        let before = if k > 0 { self.breaks[k - 1].1 } else { self.newlines };
        self.newlines = before;
        self.breaks.drain(..k);
        1 + before
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Errors name the file's own line: the count was the record's index
    /// plus 2, which a blank line (skipped by the CSV reader) shifted.
    #[test]
    fn csv_errors_name_the_line_past_blank_lines_and_crlf() {
        let read = |t: &str| Profile::read_csv(t.as_bytes(), Path::new("t.csv")).unwrap_err().to_string();
        let e = read("x_m,left_m,right_m\n0,0,0\n\n1,0,abc\n");
        assert_eq!(e, "t.csv: line 4, column `right_m`: `abc` is not a number");
        let e = read("x_m,left_m,right_m\r\n0,0,0\r\n\r\n\r\n1,0\r\n");
        assert!(e.ends_with("line 5: expected 3 columns, found 2"), "{e}");
        let e = read("x_m,left_m,right_m\n0,0,0\n1,0,0\n\n0.5,0,0");
        assert!(e.ends_with("line 5, column `x_m`: x must increase strictly, but 0.5 follows 1"), "{e}");
    }

    #[test]
    fn interpolates_linearly_on_uniform_and_irregular_grids() {
        let u = Profile::uniform(0.0, 0.5, vec![0.0, 1.0, 3.0], vec![0.0, -1.0, -3.0]).unwrap();
        assert_eq!(u.elevation_and_slope(Track::Left, 0.25), (0.5, 2.0));
        assert_eq!(u.elevation_and_slope(Track::Right, 0.75), (-2.0, -4.0));
        let g = Profile::new(vec![0.0, 0.1, 1.1], vec![0.0, 1.0, 2.0], vec![0.0; 3]).unwrap();
        assert!(g.uniform_spacing_m().is_none());
        let (z, s) = g.elevation_and_slope(Track::Left, 0.6);
        assert!((z - 1.5).abs() < 1e-15 && (s - 1.0).abs() < 1e-15);
    }

    /// Pieces: one per segment, a sample on the segment to its right, the
    /// ends' constant extensions their own; within a piece the slope is
    /// constant and the elevation linear (checked at the midpoint).
    #[test]
    fn pieces_are_the_linear_segments() {
        for p in [
            Profile::uniform(1.0, 0.5, vec![0.0, 1.0, 3.0, 2.0], vec![0.0; 4]).unwrap(),
            Profile::new(vec![1.0, 1.1, 2.1, 2.5], vec![0.0, 1.0, 3.0, 2.0], vec![0.0; 4]).unwrap(),
        ] {
            let x = p.x_m().to_vec();
            assert_eq!(p.piece(x[0] - 0.01), 0);
            for i in 0..3 {
                assert_eq!(p.piece(x[i]), i + 1, "sample {i} on the segment to its right");
                assert_eq!(p.piece(0.5 * (x[i] + x[i + 1])), i + 1);
                assert_eq!(p.piece(x[i + 1] - 1e-9), i + 1);
                let (a, b) = (x[i] + 0.1 * (x[i + 1] - x[i]), x[i] + 0.9 * (x[i + 1] - x[i]));
                let ((za, sa), (zb, sb)) =
                    (p.elevation_and_slope(Track::Left, a), p.elevation_and_slope(Track::Left, b));
                let (zm, sm) = p.elevation_and_slope(Track::Left, 0.5 * (a + b));
                assert!(sa == sb && sa == sm && (zm - 0.5 * (za + zb)).abs() < 1e-12, "segment {i}");
            }
            assert_eq!(p.piece(x[3]), 3, "the last sample ends the last segment");
            assert_eq!(p.piece(x[3] + 0.01), 4);
        }
    }

    #[test]
    fn csv_round_trip_is_bit_exact() {
        let p = Profile::uniform(1.0, 0.1, vec![0.1, 1.0 / 3.0, -2e-7], vec![1e-3, 0.0, 5.5]).unwrap();
        let mut buf = Vec::new();
        p.write_csv(&mut buf).unwrap();
        let q = Profile::read_csv(&buf[..], Path::new("mem.csv")).unwrap();
        assert_eq!(p.track_m(Track::Left), q.track_m(Track::Left));
        assert_eq!(p.x_m(), q.x_m());
    }

    #[test]
    fn bad_csv_names_line_and_column() {
        let bad = "x_m,left_m,right_m\n0,0,0\n0,1,1\n";
        let e = Profile::read_csv(bad.as_bytes(), Path::new("t.csv")).unwrap_err().to_string();
        assert!(e.contains("t.csv") && e.contains("line 3") && e.contains("increase"), "{e}");
        let nan = "x_m,left_m,right_m\n0,0,0\n1,NaN,1\n";
        let e = Profile::read_csv(nan.as_bytes(), Path::new("t.csv")).unwrap_err().to_string();
        assert!(e.contains("line 3") && e.contains("left_m") && e.contains("not finite"), "{e}");
        let hdr = "x,l,r\n0,0,0\n1,1,1\n";
        let e = Profile::read_csv(hdr.as_bytes(), Path::new("t.csv")).unwrap_err().to_string();
        assert!(e.contains("header"), "{e}");
        let cell = "x_m,left_m,right_m\n0,0,0\n1,abc,1\n";
        let e = Profile::read_csv(cell.as_bytes(), Path::new("t.csv")).unwrap_err().to_string();
        assert!(e.contains("`abc` is not a number"), "{e}");
    }

    #[test]
    fn coverage_check_refuses_short_profiles() {
        let p = Profile::flat(0.0, 10.0).unwrap();
        assert!(p.check_covers(0.0, 10.0).is_ok());
        assert!(matches!(p.check_covers(-0.1, 5.0), Err(TerrainError::TooShort { .. })));
        assert!(matches!(p.check_covers(0.0, 10.5), Err(TerrainError::TooShort { .. })));
    }
}
