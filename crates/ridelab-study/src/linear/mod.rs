//! The linearised vehicle, the workflows of `ridelab modes`, `ridelab frf`
//! and `simulate --method spectral`: typed modes and FRF results
//! ([`linear_report`]) and the spectral method, response PSDs and r.m.s.
//! from the terrain PSD without integration ([`spectral`]).

pub mod linear_report;
pub mod spectral;
