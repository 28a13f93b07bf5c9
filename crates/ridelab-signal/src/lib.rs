//! ridelab-signal: spectral analysis of sampled signals. It knows no ride
//! model (no vehicle file, body or force law); besides the general tools it
//! holds the measurement standards of the machines ridelab models, as
//! signal processing of a record: the compaction meter and the drum's
//! contact from a measured drum, EN ISO 7096 seat-test inputs.
//!
//! # Conventions (stated once, used everywhere in this crate)
//! - Frequencies are in hertz (Hz), never rad/s; sample rates in samples per second (Hz).
//! - A power spectral density ([`Psd`]) is **one-sided**: `density[k]` is in unit²/Hz (for an
//!   acceleration in m/s², (m/s²)²/Hz), and the sum `Σ density[k] · Δf` over all bins equals the
//!   mean square of the (detrended) signal (Parseval). The DC bin and, for even segment
//!   lengths, the Nyquist bin are not doubled.
//! - Band r.m.s. values are in the unit of the signal.
//! - One-third-octave bands are base-10 (IEC 61260-1): band number `n` has the exact centre
//!   `10^(n/10)` Hz and edges `centre · 10^(∓1/20)`.
//!
//! # Defaults
//! [`WelchOptions::default`] (Hann window, 4096-sample segments, 50 % overlap, mean removed)
//! suits the simulation engine's record (55 s of statistics at 512 Hz): 8 s segments give a
//! resolution of 0.125 Hz and about a dozen averages. [`PeakOptions::default`] looks for peaks
//! between 0.3 Hz and 100 Hz with a prominence of at least 5 % of the highest density there.
#![deny(missing_docs)]

pub mod compaction;
pub mod drum_contact;
mod error;
pub mod fft_plans;
pub mod floor_motion;
pub mod iso7096;
mod peaks;
pub mod poincare;
mod third_octave;
pub mod transfer;
mod welch;

pub use error::SignalError;
pub use peaks::{find_peaks, Peak, PeakOptions};
pub use third_octave::{nominal_third_octave_hz, third_octave_bands, ThirdOctaveBand};
pub use welch::{welch, Detrend, Psd, WelchAccumulator, WelchOptions, Window};
