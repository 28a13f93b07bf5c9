//! The terrain CSV reader (`x_m,left_m,right_m`): any bytes -> a profile or
//! an error. A profile that reads must interpolate to finite values, scale,
//! and round-trip bit for bit through `write_csv`.
#![no_main]

use libfuzzer_sys::fuzz_target;
use ridelab_terrain::{Profile, Track};
use std::path::Path;

fuzz_target!(|data: &[u8]| {
    let path = Path::new("fuzz.csv");
    let Ok(p) = Profile::read_csv(data, path) else { return };
    let (a, b) = p.range_m();
    let _ = p.check_covers(a, b);
    let _ = p.check_covers(a - 1.0, b + 1.0);
    for k in 0..=8 {
        let x = a + (b - a) * (k as f64 - 1.0) / 6.0;
        for t in [Track::Left, Track::Right] {
            let (z, s) = p.elevation_and_slope(t, x);
            assert!(z.is_finite() || !(b - a).is_finite(), "elevation at {x}: {z}");
            let _ = s;
        }
    }
    let _ = p.uniform_spacing_m();
    let mut out = Vec::new();
    p.write_csv(&mut out).expect("write to a Vec");
    let back = Profile::read_csv(out.as_slice(), path).expect("a written profile reads back");
    assert_eq!(back.x_m(), p.x_m());
    assert_eq!(back.track_m(Track::Left), p.track_m(Track::Left));
    assert_eq!(back.track_m(Track::Right), p.track_m(Track::Right));
    let _ = p.scaled(0.5);
});
