//! ridelab-comfort (see the crate description).
#![deny(missing_docs)]
