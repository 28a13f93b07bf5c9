//! A vehicle without support names the part that lacks it (issue 31, item
//! 12). The unsupported DOFs come from the null space of the static
//! stiffness, not from where a singular LU's round-off lands: with the
//! preset's seat spring at 0 N/m the error used to read "no support for
//! `rear tyre right.u`".
//!
//! The oracle is the vehicle's graph: a body that only one connection
//! touches hangs on that connection alone, so with its spring at 0 N/m
//! exactly that body's DOFs are unsupported. Every such body of the preset,
//! of every vehicle in `examples/vehicles/` and of the quarter car is tried.

use ridelab_model::elements::Element;
use ridelab_model::equilibrium::static_equilibrium;
use ridelab_model::test_support::QuarterCar;
use ridelab_model::{Assembly, Inputs, RunError, VehicleFile};
use std::collections::BTreeSet;
use std::path::{Path, PathBuf};

fn examples() -> Vec<(String, VehicleFile)> {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../examples/vehicles");
    let mut out: Vec<(String, VehicleFile)> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .map(|p| (p.display().to_string(), VehicleFile::from_path(&p).unwrap()))
        .collect();
    out.sort_by(|a, b| a.0.cmp(&b.0));
    out.push(("jiao2020".into(), ridelab_model::presets::by_name("jiao2020").unwrap()));
    let car = QuarterCar::default().toml();
    out.push(("quarter car".into(), VehicleFile::from_toml_str(&car, Path::new("car.toml")).unwrap()));
    out
}

/// The bodies a connection's ends move.
fn bodies(asm: &Assembly, ci: usize) -> BTreeSet<String> {
    let c = &asm.connections[ci];
    let mut b: BTreeSet<String> = c.upper.terms().map(|(j, _)| asm.dof_body[j].clone()).collect();
    if let ridelab_model::assembly::End::Body(r) = &c.lower {
        b.extend(r.terms().map(|(j, _)| asm.dof_body[j].clone()));
    }
    b
}

fn singular(asm: &Assembly) -> String {
    let inputs = Inputs { terrain: None, speed_m_per_s: 0.0, loads_on: false };
    match static_equilibrium(asm, &inputs) {
        Err(RunError::Singular { unsupported }) => unsupported,
        other => panic!("{}: expected a singular stiffness, got {other:?}", asm.name),
    }
}

#[test]
fn a_body_hung_on_a_spring_of_zero_stiffness_is_named_with_its_dofs() {
    let mut tried = 0;
    for (label, v) in examples() {
        let asm = Assembly::new(&v, None, Path::new(&label)).unwrap();
        for ci in 0..asm.connections.len() {
            let Element::KelvinVoigt(_) = asm.connections[ci].element else { continue };
            // A body only this connection touches: its DOFs alone lose support.
            for body in bodies(&asm, ci) {
                let touching =
                    (0..asm.connections.len()).filter(|&k| bodies(&asm, k).contains(&body)).count();
                if touching != 1 {
                    continue;
                }
                let mut cut = asm.clone();
                if let Element::KelvinVoigt(kv) = &mut cut.connections[ci].element {
                    kv.stiffness_n_per_m = 0.0;
                }
                let expected: Vec<String> = (0..asm.n_dof())
                    .filter(|&j| asm.dof_body[j] == body)
                    .map(|j| format!("`{}` of body `{body}`", asm.dof_names[j]))
                    .collect();
                assert_eq!(
                    singular(&cut),
                    expected.join(", "),
                    "{label}: `{}` at 0 N/m",
                    asm.connections[ci].name
                );
                tried += 1;
            }
        }
    }
    // The preset's seat, drum_frame's frame, the quarter cars' bodies, ...
    assert!(tried >= 5, "{tried} cases");
}

/// The case: the preset's seat spring at 0 N/m names the seat.
#[test]
fn the_presets_seat_without_its_spring_names_the_seat() {
    let mut v = ridelab_model::presets::by_name("jiao2020").unwrap();
    let seat = v.connections.iter_mut().find(|c| c.name == "seat suspension").unwrap();
    let Element::KelvinVoigt(kv) = &mut seat.element else { panic!("the linear seat") };
    kv.stiffness_n_per_m = 0.0;
    let asm = Assembly::new(&v, Some("tri"), Path::new("jiao2020")).unwrap();
    let e = singular(&asm);
    assert_eq!(e, "`z_s` of body `seat`");
}

/// A vehicle free as a whole (the quarter car without its tyre) names
/// every DOF that moves in the free direction: the whole car heaves.
#[test]
fn a_car_without_a_tyre_names_both_masses() {
    let text = QuarterCar { tyre_stiffness_n_per_m: 0.0, ..Default::default() }.toml();
    let v = VehicleFile::from_toml_str(&text, Path::new("car.toml")).unwrap();
    let asm = Assembly::new(&v, None, Path::new("car.toml")).unwrap();
    let named = singular(&asm);
    for j in 0..asm.n_dof() {
        assert!(named.contains(&format!("`{}` of body `{}`", asm.dof_names[j], asm.dof_body[j])), "{named}");
    }
}
