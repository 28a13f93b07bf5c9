//! Seats, the workflow of `ridelab seat-test`: a vehicle's seat on a
//! virtual shaker after EN ISO 7096 and ISO 10326-1 ([`seat_test`]: SEAT
//! per input class, the damping test with the inert mass, end stops).

pub mod seat_test;
