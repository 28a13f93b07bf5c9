//! ridelab-signal (see the crate description).
#![deny(missing_docs)]
