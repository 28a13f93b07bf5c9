//! Bad vehicle descriptions give errors that name the file, the field and the reason.

use ridelab_model::test_support::QuarterCar;
use ridelab_model::{Assembly, VehicleFile};
use std::path::Path;

/// The shared quarter car's text (`ridelab_model::test_support`): the
/// sprung mass is on line 7, the wheel's on line 12.
fn good() -> String {
    QuarterCar::default().toml()
}

fn err(text: &str) -> String {
    VehicleFile::from_toml_str(text, Path::new("car.toml")).unwrap_err().to_string()
}

#[test]
fn good_file_loads() {
    VehicleFile::from_toml_str(&good(), Path::new("car.toml")).unwrap();
}

#[test]
fn unknown_key_names_file_line_and_key() {
    let e = err(&good().replace("mass_kg = 35.0", "mass_kg = 35.0\nmass_lb = 77.0"));
    assert!(e.starts_with("car.toml:"), "{e}");
    assert!(e.contains("line 13") && e.contains("mass_lb"), "{e}");
}

#[test]
fn malformed_toml_names_line() {
    let e = err(&good().replace("mass_kg = 250.0", "mass_kg = = 250.0"));
    assert!(e.contains("car.toml") && e.contains("line 7"), "{e}");
}

#[test]
fn negative_mass_is_refused() {
    let e = err(&good().replace("mass_kg = 250.0", "mass_kg = -250.0"));
    assert!(e.contains("body[0] `sprung`.mass_kg") && e.contains("> 0"), "{e}");
}

#[test]
fn negative_stiffness_is_refused() {
    let e = err(&good().replace("stiffness_n_per_m = 16000.0", "stiffness_n_per_m = -16000.0"));
    assert!(e.contains("connection[0] `suspension`.element") && e.contains("stiffness_n_per_m"), "{e}");
}

#[test]
fn unknown_body_reference_is_refused() {
    let e = err(&good().replace("lower = { body = \"wheel\" }", "lower = { body = \"wheels\" }"));
    assert!(e.contains("connection[0] `suspension`.lower") && e.contains("no body named `wheels`"), "{e}");
}

#[test]
fn unknown_element_kind_is_refused() {
    let e = err(&good().replace(
        "kind = \"kelvin_voigt\", stiffness_n_per_m = 16000.0",
        "kind = \"maxwell\", stiffness_n_per_m = 16000.0",
    ));
    assert!(e.contains("maxwell") && e.contains("line"), "{e}");
}

#[test]
fn unknown_mount_kind_lists_the_available_ones() {
    let v = ridelab_model::presets::by_name("jiao2020").unwrap();
    let e =
        Assembly::new(&v, Some("magnetic"), &VehicleFile::preset_label("jiao2020")).unwrap_err().to_string();
    assert!(e.contains("unknown mount kind `magnetic`") && e.contains("tri, pi, hi, ahi, hpi"), "{e}");
}

#[test]
fn missing_file_is_an_io_error_naming_it() {
    let e = VehicleFile::from_path(Path::new("no/such/vehicle.toml")).unwrap_err().to_string();
    assert!(e.contains("no/such/vehicle.toml") && e.contains("cannot read"), "{e}");
}

#[test]
fn free_body_without_support_is_refused_before_integration() {
    let text = QuarterCar { tyre_stiffness_n_per_m: 0.0, ..Default::default() }.toml();
    let v = VehicleFile::from_toml_str(&text, Path::new("car.toml")).unwrap();
    let asm = Assembly::new(&v, None, Path::new("car.toml")).unwrap();
    let e = ridelab_model::simulate(
        &asm,
        None,
        &ridelab_model::RunConfig { duration_s: 1.0, ..Default::default() },
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("static equilibrium"), "{e}");
}

#[test]
fn profile_too_short_is_refused_before_the_run() {
    let v = VehicleFile::from_toml_str(&good(), Path::new("car.toml")).unwrap();
    let asm = Assembly::new(&v, None, Path::new("car.toml")).unwrap();
    let p = ridelab_terrain::Terrain::from(ridelab_terrain::Profile::flat(0.0, 10.0).unwrap());
    let cfg = ridelab_model::RunConfig { duration_s: 20.0, speed_m_per_s: 1.0, ..Default::default() };
    let e = ridelab_model::simulate(&asm, Some(&p), &cfg).unwrap_err().to_string();
    assert!(e.contains("covers x = 0.000 .. 10.000 m") && e.contains("needs x = 0.000 .. 20.000 m"), "{e}");
}

/// `[published]` values name the vehicle's variants and responses; a bad
/// name is refused with the field and the names there are.
#[test]
fn published_values_must_name_the_vehicles_variants_and_responses() {
    let text = ridelab_model::presets::by_name("jiao2020").unwrap().to_toml_string();
    let label = std::path::Path::new("roller.toml");
    assert!(ridelab_model::VehicleFile::from_toml_str(&text, label).is_ok());
    let bad = text.replace("[published.weighted_rms.ahi]", "[published.weighted_rms.xyz]");
    let e = ridelab_model::VehicleFile::from_toml_str(&bad, label).unwrap_err().to_string();
    assert!(
        e.contains("published.weighted_rms.xyz")
            && e.contains("no mount variant `xyz`; this vehicle has: tri, pi, hi, ahi, hpi"),
        "{e}"
    );
    let bad = text.replace("cab_pitch = 0.21", "cab_yaw = 0.21");
    let e = ridelab_model::VehicleFile::from_toml_str(&bad, label).unwrap_err().to_string();
    assert!(e.contains("published.weighted_rms.ahi.cab_yaw") && e.contains("no response `cab_yaw`"), "{e}");
}
