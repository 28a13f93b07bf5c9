//! ridelab-model (see the crate description).
#![deny(missing_docs)]
