//! ridelab-report (see the crate description).
#![deny(missing_docs)]
