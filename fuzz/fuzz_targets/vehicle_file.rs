//! The vehicle file loader: TOML text -> parse + validate, then for every
//! mount kind `Assembly::new`, one right-hand-side evaluation at the initial
//! guess and (for small models) the static equilibrium, whose Newton
//! iteration is capped at 100 iterations. A vehicle that validates must
//! also serialize and read back.
#![no_main]

use libfuzzer_sys::fuzz_target;
use ridelab_model::equilibrium::static_equilibrium;
use ridelab_model::{Assembly, Inputs, VehicleFile};
use std::path::Path;

/// Largest first-order state for which the equilibrium is attempted: the
/// Newton iteration costs O(n^3) per step, and the preset has 11 DOFs and a
/// few internal states (n = 22 + 6).
const MAX_STATE_FOR_EQUILIBRIUM: usize = 48;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else { return };
    let path = Path::new("fuzz.toml");
    let Ok(v) = VehicleFile::from_toml_str(text, path) else { return };
    let back = v.to_toml_string();
    if let Err(e) = VehicleFile::from_toml_str(&back, path) {
        panic!("a valid vehicle does not read back: {e}\n{back}");
    }
    for kind in v.mount_kinds().iter().map(|k| Some(k.as_str())).chain([None]) {
        let Ok(asm) = Assembly::new(&v, kind, path) else { continue };
        let inputs = Inputs { terrain: None, speed_m_per_s: 0.83, loads_on: true };
        let y = asm.initial_guess(&inputs);
        let mut dy = vec![0.0; asm.n_state()];
        asm.rhs(0.0, &y, &mut dy, &inputs);
        if asm.n_state() <= MAX_STATE_FOR_EQUILIBRIUM {
            let _ = static_equilibrium(&asm, &inputs);
        }
    }
});
