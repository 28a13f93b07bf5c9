//! Optional tyre enveloping: the contact patch averages the profile.
//!
//! Model (the simplest enveloping model, a rigid flat "plank" of the contact
//! length): the effective input at `x` is the mean elevation of the track
//! over `[x - l/2, x + l/2]`, `l` the contact length (m). Its transfer
//! function is `sin(pi n l)/(pi n l)` (n in cycles/m): wavelengths shorter
//! than `l` are strongly attenuated, long ones pass. On a uniform grid the
//! window holds `2h+1` samples, `h = round(l/(2 dx))`, and the transfer
//! function is `sin(pi n (2h+1) dx) / ((2h+1) sin(pi n dx))`, i.e. the model
//! with the effective length `(2h+1) dx` (within `dx` of `l`). The result
//! loses `h` samples at each end (no extrapolation).
//!
//! Not applied by default: the ride models carry their own tyre or drum
//! contact; use this when feeding a point-contact model.

use crate::{Profile, TerrainError, Track};

/// The contact-patch average of a uniformly sampled `profile` over a contact
/// length `contact_length_m` (m, at least one sample spacing). Cost
/// `O(samples * window)`.
pub fn contact_patch_average(profile: &Profile, contact_length_m: f64) -> Result<Profile, TerrainError> {
    let dx = profile.uniform_spacing_m().ok_or_else(|| {
        TerrainError::Invalid("contact-patch averaging needs a uniformly sampled profile".to_string())
    })?;
    if !(contact_length_m.is_finite() && contact_length_m >= dx) {
        return Err(TerrainError::spec(
            "contact length",
            format!("must be at least the sample spacing {dx} m, got {contact_length_m} m"),
        ));
    }
    let h = (contact_length_m / (2.0 * dx)).round() as usize;
    let n = profile.x_m().len();
    if n < 2 * h + 2 {
        return Err(TerrainError::Invalid(format!(
            "profile of {n} samples is too short for a contact length of {contact_length_m} m"
        )));
    }
    let k = (2 * h + 1) as f64;
    let avg =
        |z: &[f64]| -> Vec<f64> { (h..n - h).map(|i| z[i - h..=i + h].iter().sum::<f64>() / k).collect() };
    let x = profile.x_m()[h..n - h].to_vec();
    Profile::new(x, avg(profile.track_m(Track::Left)), avg(profile.track_m(Track::Right)))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn attenuates_a_sinusoid_by_the_stated_transfer_function() {
        let dx = 0.01;
        let l = 0.25;
        for wavelength in [0.1, 0.3, 1.0, 5.0] {
            let n = 1.0 / wavelength;
            let z: Vec<f64> =
                (0..4000).map(|i| (2.0 * std::f64::consts::PI * n * i as f64 * dx).sin()).collect();
            let p = Profile::uniform(0.0, dx, z.clone(), z).unwrap();
            let q = contact_patch_average(&p, l).unwrap();
            let h = (l / (2.0 * dx)).round();
            let k = 2.0 * h + 1.0;
            let pi = std::f64::consts::PI;
            let gain = (pi * n * k * dx).sin() / (k * (pi * n * dx).sin());
            for (j, &x) in q.x_m().iter().enumerate().step_by(97) {
                let want = gain * (2.0 * pi * n * x).sin();
                assert!((q.track_m(Track::Left)[j] - want).abs() < 1e-12, "lambda {wavelength}");
            }
            // Close to the continuous sinc(n l') of the model, l' = (2h+1) dx.
            let le = k * dx;
            let sinc = (pi * n * le).sin() / (pi * n * le);
            assert!((gain - sinc).abs() < 0.02, "lambda {wavelength}: {gain} vs {sinc}");
        }
        let p = Profile::uniform(0.0, dx, vec![0.0; 10], vec![0.0; 10]).unwrap();
        assert!(contact_patch_average(&p, 0.001).is_err());
        assert!(contact_patch_average(&p, 1.0).is_err());
    }
}
