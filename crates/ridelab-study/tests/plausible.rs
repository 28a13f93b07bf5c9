//! Implausible parameters warn, naming the field, the value, the range and
//! why (issue 31, "Implausible parameters"): a Bekker contact width of
//! 100 m and a speed of 1000 m/s used to run without a word. Every vehicle
//! ridelab ships, in every mount and seat variant, stays warning-free.

use ridelab_study::param_path::Edit;
use ridelab_study::scenario::{Scenario, VehicleSource};
use std::path::PathBuf;

fn vehicles() -> Vec<VehicleSource> {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../examples/vehicles");
    let mut files: Vec<PathBuf> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .collect();
    files.sort();
    let mut out: Vec<VehicleSource> = files.into_iter().map(VehicleSource::File).collect();
    out.push(VehicleSource::Preset("jiao2020".into()));
    out
}

#[test]
fn every_shipped_vehicle_in_every_variant_is_plausible() {
    let mut checked = 0;
    for vehicle in vehicles() {
        let base = Scenario { vehicle: vehicle.clone(), ..Default::default() };
        let (v, _) = base.load_vehicle().unwrap();
        let names = |m: &Option<ridelab_model::vehicle::MountVariants>| -> Vec<Option<String>> {
            let mut n: Vec<Option<String>> =
                m.iter().flat_map(|m| m.variants.keys().cloned().map(Some)).collect();
            n.push(None);
            n
        };
        for mount in names(&v.mounts) {
            for seat in names(&v.seats) {
                let s = Scenario { mount: mount.clone(), seat: seat.clone(), ..base.clone() };
                let p = s.prepare().unwrap();
                assert!(p.warnings.is_empty(), "{vehicle:?} mount {mount:?} seat {seat:?}: {:?}", p.warnings);
                checked += 1;
            }
        }
    }
    assert!(checked >= 20, "{checked} variants");
}

#[test]
fn a_100_m_contact_width_and_1000_m_per_s_warn_with_field_value_range_and_why() {
    let s = Scenario { speed_m_per_s: 1000.0, ..Default::default() };
    let edit: Edit = "connection.\"rear tyre left\".element.contact_width_m=100".parse().unwrap();
    let p = s.prepare_with_edits(&[edit]).unwrap();
    assert_eq!(p.warnings.len(), 2, "{:?}", p.warnings);
    let speed = &p.warnings[0];
    assert!(
        speed.starts_with("run: `speed_m_per_s` = 1000 m/s is outside the plausible range 0..70 m/s (")
            && speed.contains("roller"),
        "{speed}"
    );
    let width = &p.warnings[1];
    assert!(
        width.starts_with(
            "connection `rear tyre left`: `contact_width_m` = 100 m is outside the plausible range 0.05..3 m ("
        ) && width.contains("contact patch"),
        "{width}"
    );
    // The run goes on, and its report carries them.
    let short = Scenario { duration_s: 0.5, settle_s: 0.25, sample_rate_hz: 256.0, ..s };
    let edit: Edit = "connection.\"rear tyre left\".element.contact_width_m=100".parse().unwrap();
    let r = ridelab_study::simulate::run(&short.prepare_with_edits(&[edit]).unwrap(), None).unwrap();
    assert_eq!(r.warnings, p.warnings);
}

/// The soil's ranges are ordered, a value inside them is quiet and one
/// below a range warns, stating the range.
#[test]
fn each_range_is_ordered_and_warns_only_outside() {
    use ridelab_model::elements::elastoplastic_soil::ElastoplasticSoil;
    use ridelab_model::plausible::outside;
    let soil = ElastoplasticSoil {
        plastic_stiffness_n_per_m: 1e8,
        elastic_stiffness_n_per_m: 1e7,
        elastic_damping_n_s_per_m: 1e4,
        unilateral: false,
    };
    assert!(outside(ElastoplasticSoil::PLAUSIBLE, &soil, "soil").is_empty());
    for r in ElastoplasticSoil::PLAUSIBLE {
        assert!(r.min <= r.max, "{}", r.field);
    }
    let low = ElastoplasticSoil { plastic_stiffness_n_per_m: 1e3, ..soil };
    let w = outside(ElastoplasticSoil::PLAUSIBLE, &low, "soil");
    assert_eq!(w.len(), 1);
    assert!(
        w[0].contains("`plastic_stiffness_n_per_m` = 1000 N/m") && w[0].contains("10000..10000000000 N/m"),
        "{w:?}"
    );
}

/// A body's mass in grams or tonnes, or an inertia 1000 times too large,
/// warns naming the body, the field, the value and the range (bodies had
/// no plausible ranges: a 5.2e6 kg chassis ran without a word); the
/// inertia of a DOF the body does not have is not checked.
#[test]
fn a_body_mass_or_inertia_off_by_a_unit_warns_naming_the_body_and_field() {
    let cab = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../examples/vehicles/cab_chassis.toml");
    let s = Scenario { vehicle: VehicleSource::File(cab), ..Default::default() };
    let edits: Vec<Edit> =
        ["body.chassis.mass_kg=5.2e6", "body.cab.pitch_inertia_kg_m2=4.5e7", "body.seat.mass_kg=0.09"]
            .iter()
            .map(|e| e.parse().unwrap())
            .collect();
    let p = s.prepare_with_edits(&edits).unwrap();
    let want = [
        "body `seat`: `mass_kg` = 0.09 kg is outside the plausible range 1..100000 kg (",
        "body `cab`: `pitch_inertia_kg_m2` = 45000000 kg m^2 is outside the plausible range 0.1..1000000 kg m^2 (",
        "body `chassis`: `mass_kg` = 5200000 kg is outside the plausible range 1..100000 kg (",
    ];
    assert_eq!(p.warnings.len(), want.len(), "{:?}", p.warnings);
    for w in want {
        assert!(p.warnings.iter().any(|x| x.starts_with(w)), "{w} not in {:?}", p.warnings);
    }
    // The seat body has no pitch DOF: its inertia (0 by default) is not checked.
    let quiet = s.prepare().unwrap();
    assert!(quiet.warnings.is_empty(), "{:?}", quiet.warnings);
}
