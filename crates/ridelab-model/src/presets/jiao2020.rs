//! The single-drum vibratory roller of Jiao, Nguyen, Le (2020), "Ride comfort
//! performance of hydro pneumatic isolation for soil compactors cab in low
//! frequency region", J. Vibroengineering, doi 10.21595/jve.2020.21345,
//! exactly as docs/model-jiao2020.md reads it.
//!
//! Provenance tags in the `source` fields: `[T1]`-`[T3]` the paper's
//! Tables 1-3, `[Eq n]` derived from the paper's equation n, `[A]` an
//! assumption of the specification (with its reason there), `model §n` the
//! specification's section.

use crate::elements::{
    BekkerTyre, ElastoplasticSoil, Element, HydraulicMount, HydroPneumatic, KelvinVoigt, SuspensionSeat,
    TorsionalKelvinVoigt,
};
use crate::loads::RotatingEccentric;
use crate::published::{CalibrateTo, Published, PublishedReduction, ReductionStatistic};
use crate::vehicle::*;
use ridelab_terrain::Track;
use std::collections::BTreeMap;

/// Cab mount connection names, front set first.
pub const CAB_MOUNTS: [&str; 4] = [
    "cab mount 1 (front left)",
    "cab mount 2 (front right)",
    "cab mount 3 (rear left)",
    "cab mount 4 (rear right)",
];

/// The five cab isolation kinds, in the paper's order.
pub const MOUNT_KINDS: [&str; 5] = ["tri", "pi", "hi", "ahi", "hpi"];

fn body(name: &str, mass: f64, pitch: f64, roll: f64, z: &str, p: Option<&str>, r: Option<&str>) -> BodyDef {
    BodyDef {
        name: name.into(),
        mass_kg: mass,
        pitch_inertia_kg_m2: pitch,
        roll_inertia_kg_m2: roll,
        dofs: DofNames { z: Some(z.into()), pitch: p.map(Into::into), roll: r.map(Into::into) },
        source: "[T1]; model §2".into(),
    }
}

fn pt(body: &str, x: f64, y: f64) -> EndDef {
    EndDef { body: Some(body.into()), x_m: Some(x), y_m: Some(y), ..Default::default() }
}

fn ground(track: Track, x: f64) -> EndDef {
    EndDef { track: Some(track), x_m: Some(x), ..Default::default() }
}

fn roll_of(body: &str) -> EndDef {
    EndDef { body: Some(body.into()), rotation: Some(Rotation::Roll), ..Default::default() }
}

fn kv(k: f64, c: f64) -> Element {
    Element::KelvinVoigt(KelvinVoigt { stiffness_n_per_m: k, damping_n_s_per_m: c })
}

fn conn(name: &str, upper: EndDef, lower: EndDef, element: Element, source: &str) -> ConnectionDef {
    ConnectionDef { name: name.into(), upper, lower, element, source: source.into() }
}

/// TRI front/rear: `[T2]`.
const TRI: [(f64, f64); 2] = [(9.1e5, 218.0), (1.2e5, 29.0)];

fn hpi(front: bool, orifice: bool) -> Element {
    // [T2]: front set M = 98, k_e = 9.1e5, k_v = 15.3e5, c_beta = 12.4e3, c_h = 20e3;
    // rear set M = 33, k_e = 1.2e5, k_v = 2.01e5, c_beta = 10.7e3, c_h = 4.5e3.
    let (m, ke, kvv, cb, ch) =
        if front { (98.0, 9.1e5, 15.3e5, 12.4e3, 20e3) } else { (33.0, 1.2e5, 2.01e5, 10.7e3, 4.5e3) };
    Element::HydroPneumatic(HydroPneumatic {
        surge_mass_kg: m,
        static_stiffness_n_per_m: ke,
        viscous_stiffness_n_per_m: kvv,
        surge_damping: cb,
        surge_damping_exponent: 2.0,
        orifice_damping_n_s2_per_m2: if orifice { ch } else { 0.0 },
    })
}

fn variant(description: &str, source: &str, f: impl Fn(bool) -> Element) -> MountVariant {
    let elements: BTreeMap<String, Element> =
        CAB_MOUNTS.iter().enumerate().map(|(i, n)| (n.to_string(), f(i < 2))).collect();
    MountVariant { description: description.into(), source: source.into(), elements }
}

/// Soil half: `[T3]` via model §4.4 (each half k_sp/2, k_se/2, c_se/2).
fn soil_half() -> Element {
    Element::ElastoplasticSoil(ElastoplasticSoil {
        plastic_stiffness_n_per_m: 141.5e6,
        elastic_stiffness_n_per_m: 21.15e6,
        elastic_damping_n_s_per_m: 18.55e3,
        unilateral: false,
    })
}

/// Tyre on Grenville loam: `[T1]` k_t, c_t; `[T3]` Bekker n, k_c, k_phi; `[A]` b_t, A_t (model §3 note B).
fn tyre() -> Element {
    Element::BekkerTyre(BekkerTyre {
        tyre_stiffness_n_per_m: 0.5e6,
        tyre_damping_n_s_per_m: 4.0e3,
        sinkage_exponent: 1.01,
        cohesive_modulus: 0.06e3,
        frictional_modulus: 5880e3,
        contact_width_m: 0.58,
        contact_area_m2: 0.2,
    })
}

/// The seat variants: the paper's linear seat first.
pub const SEAT_KINDS: [&str; 3] = ["linear", "suspension", "tuned"];

/// The `suspension` seat variant: a mechanical suspension seat with
/// friction and end stops on the paper's spring k_s = 12 kN/m [T1]. The
/// other values are ridelab's illustration of such a seat (issue 20), not a
/// measured one: compression and rebound damping 400 and 800 N s/m (damping
/// ratios 0.2 and 0.4 on the 85 kg seat body), 30 N of friction smoothed
/// over 0.01 m/s, a 100 mm stroke about mid-ride (weight-adjusted) and
/// rubber buffers of 200 kN/m and 400 N s/m.
pub fn suspension_seat() -> Element {
    Element::SuspensionSeat(SuspensionSeat {
        stiffness_n_per_m: Some(1.2e4),
        spring_table: None,
        compression_damping_n_s_per_m: 400.0,
        rebound_damping_n_s_per_m: 800.0,
        friction_n: 30.0,
        friction_smoothing_m_per_s: Some(0.01),
        stroke_m: 0.1,
        height_adjustment_m: 0.0,
        stop_stiffness_n_per_m: 2.0e5,
        stop_damping_n_s_per_m: 400.0,
        ride_compression_m: None,
    })
}

/// The `tuned` seat variant: a low-frequency suspension seat of the kind
/// of an air-spring seat, tuned to this machine's cab floor, whose
/// Wk-weighted energy lies at 4-10 Hz (the cab modes, `ridelab compare`'s
/// seat-floor table): f_n = 1.20 Hz with the 85 kg seat body (k = 4830 N/m,
/// `k = m (2 pi f_n)^2`), damping ratio 0.30 (385 N s/m in compression and
/// rebound, `c = 2 zeta sqrt(k m)`), 10 N of friction smoothed over
/// 0.01 m/s, and the `suspension` seat's 100 mm stroke and buffers. These
/// are ridelab's engineering choice (issue 34's design point), not a
/// measured seat; the usual ranges quoted for air seats (about 1-1.5 Hz)
/// are general figures not checked against a primary source.
pub fn tuned_seat() -> Element {
    Element::SuspensionSeat(SuspensionSeat {
        stiffness_n_per_m: Some(4830.0),
        spring_table: None,
        compression_damping_n_s_per_m: 385.0,
        rebound_damping_n_s_per_m: 385.0,
        friction_n: 10.0,
        friction_smoothing_m_per_s: Some(0.01),
        stroke_m: 0.1,
        height_adjustment_m: 0.0,
        stop_stiffness_n_per_m: 2.0e5,
        stop_damping_n_s_per_m: 400.0,
        ride_compression_m: None,
    })
}

fn seats() -> MountVariants {
    let tuned = MountVariant {
        description: "low-frequency suspension seat (of the air-spring kind) tuned to the cab floor: f_n 1.2 Hz with 85 kg, damping ratio 0.3, 10 N friction, 100 mm stroke with end stops".into(),
        source: "ridelab's engineering choice for this machine's floor (issue 34): k = 85 kg (2 pi 1.2 Hz)^2, c = 2 (0.3) sqrt(k m); stroke and stops as `suspension`; not a measured seat".into(),
        elements: BTreeMap::from([("seat suspension".to_string(), tuned_seat())]),
    };
    let suspension = MountVariant {
        description: "suspension seat: the paper's spring, compression/rebound damping, friction, 100 mm stroke with end stops".into(),
        source: "[A] k_s [T1]; damping, friction, stroke and stops illustrative of mechanical suspension seats (ridelab, issue 20), not a measured seat".into(),
        elements: BTreeMap::from([("seat suspension".to_string(), suspension_seat())]),
    };
    MountVariants {
        default: SEAT_KINDS[0].into(),
        order: SEAT_KINDS.map(String::from).to_vec(),
        variants: BTreeMap::from([
            (SEAT_KINDS[1].to_string(), suspension),
            (SEAT_KINDS[2].to_string(), tuned),
        ]),
    }
}

/// The preset's control variants, in display order: `passive` (the
/// default, no controller), then `skyhook`, `groundhook`, `hybrid`.
pub const CONTROL_KINDS: [&str; 4] = ["passive", "skyhook", "groundhook", "hybrid"];

/// Fractions of a mount's passive c_h ([T2]) that bound a controller:
/// c_min = 0.2 c_h, c_max = 5 c_h (ridelab's choice, issue 33).
pub const CONTROL_LIMITS: (f64, f64) = (0.2, 5.0);

/// Valve time constant of the preset's controllers, s: 10 ms, within the
/// 5-20 ms of semi-active valves and MR dampers (ridelab's choice, issue 33).
pub const VALVE_TIME_CONSTANT_S: f64 = 0.01;

/// Blend alpha of the preset's `hybrid` variant: 0.5, halfway between
/// skyhook and groundhook (ridelab's choice, issue 33).
pub const HYBRID_ALPHA: f64 = 0.5;

/// The controllers of one law on the HPI mounts: one per mount set (front
/// 1-2, rear 3-4), each on the mount's orifice damping c_h with limits
/// [`CONTROL_LIMITS`] times the set's passive c_h and the default sensors
/// (v_b at the mount's cab-side point, v_f at its frame-side point, v_rel
/// across the mount).
fn hpi_controllers(law: crate::control::ControlLaw) -> Vec<crate::control::ControllerDef> {
    let (lo, hi) = CONTROL_LIMITS;
    [("front", &CAB_MOUNTS[..2], 20e3), ("rear", &CAB_MOUNTS[2..], 4.5e3)]
        .into_iter()
        .map(|(name, mounts, ch)| crate::control::ControllerDef {
            name: name.into(),
            connections: mounts.iter().map(|m| m.to_string()).collect(),
            parameter: "orifice_damping_n_s2_per_m2".into(),
            law,
            c_min_n_s2_per_m2: Some(lo * ch),
            c_max_n_s2_per_m2: Some(hi * ch),
            c_min_n_s_per_m: None,
            c_max_n_s_per_m: None,
            valve_time_constant_s: VALVE_TIME_CONSTANT_S,
            sensors: Default::default(),
        })
        .collect()
}

fn controls() -> crate::control::ControlVariants {
    use crate::control::{ControlLaw, ControlVariant};
    let v = |description: &str, source: &str, law| ControlVariant {
        description: description.into(),
        source: source.into(),
        controllers: hpi_controllers(law),
    };
    crate::control::ControlVariants {
        default: CONTROL_KINDS[0].into(),
        order: CONTROL_KINDS.map(String::from).to_vec(),
        variants: BTreeMap::from([
            (
                "skyhook".to_string(),
                v(
                    "on-off skyhook on each HPI mount's c_h: c_max when v_c*(v_c - v_f) > 0, else c_min; c in [0.2, 5] x the passive c_h through a 10 ms valve (run with --mount hpi)",
                    "law: Karnopp, Crosby, Harwood 1974; limits and valve: ridelab's choice (issue 33); passive c_h [T2]",
                    ControlLaw::OnOffSkyhook,
                ),
            ),
            (
                "groundhook".to_string(),
                v(
                    "on-off groundhook on each HPI mount's c_h: c_max when -v_f*(v_c - v_f) > 0, else c_min; the skyhook's limits and valve (run with --mount hpi)",
                    "law: Valasek, Novak, Sika, Vaculin 1997; limits and valve: ridelab's choice (issue 33); passive c_h [T2]",
                    ControlLaw::OnOffGroundhook,
                ),
            ),
            (
                "hybrid".to_string(),
                v(
                    "on-off hybrid on each HPI mount's c_h: 0.5 x the skyhook's command + 0.5 x the groundhook's; the skyhook's limits and valve (run with --mount hpi)",
                    "law: Goncalves, Ahmadian 2003; alpha, limits and valve: ridelab's choice (issue 33); passive c_h [T2]",
                    ControlLaw::Hybrid { alpha: HYBRID_ALPHA },
                ),
            ),
        ]),
    }
}

/// The preset vehicle, default mount kind `tri`.
pub fn vehicle() -> VehicleFile {
    let bodies = vec![
        body("seat", 85.0, 0.0, 0.0, "z_s", None, None),
        body("cab", 891.0, 523.0, 560.0, "z_c", Some("phi_c"), Some("theta_c")),
        body("front_frame", 2822.0, 0.0, 1.9e3, "z_ff", None, Some("theta_ff")),
        body("rear_frame", 4464.0, 1.2e4, 3.1e3, "z_rf", Some("phi_rf"), Some("theta_rf")),
        body("drum", 4378.0, 0.0, 3.0e3, "z_d", None, Some("theta_d")),
    ];
    let s14 = "model §3 (Eq 14, 15); element per model §4.3 (default: TRI [T2])";
    let connections = vec![
        conn(
            "seat suspension",
            pt("seat", 0.0, 0.0),
            pt("cab", 0.383, 0.55),
            kv(1.2e4, 1.2e2),
            "[T1] k_s, c_s; model §3 (Eq 12, 14, 15)",
        ),
        conn(CAB_MOUNTS[0], pt("cab", 0.1, 0.7), pt("rear_frame", 0.9, 0.7), kv(TRI[0].0, TRI[0].1), s14),
        conn(CAB_MOUNTS[1], pt("cab", 0.1, -0.68), pt("rear_frame", 0.9, -0.68), kv(TRI[0].0, TRI[0].1), s14),
        conn(
            CAB_MOUNTS[2],
            pt("cab", -0.524, 0.7),
            pt("rear_frame", 0.136, 0.7),
            kv(TRI[1].0, TRI[1].1),
            s14,
        ),
        conn(
            CAB_MOUNTS[3],
            pt("cab", -0.524, -0.68),
            pt("rear_frame", 0.136, -0.68),
            kv(TRI[1].0, TRI[1].1),
            s14,
        ),
        conn(
            "drum mount left",
            pt("front_frame", 0.0, 0.945),
            pt("drum", 0.0, 0.945),
            kv(3.9e6, 2.9e3),
            "[T1] k_d, c_d; model §3 (Eq 16)",
        ),
        conn(
            "drum mount right",
            pt("front_frame", 0.0, -0.945),
            pt("drum", 0.0, -0.945),
            kv(3.9e6, 2.9e3),
            "[T1] k_d, c_d; model §3 (Eq 16)",
        ),
        conn(
            "articulation joint, vertical",
            pt("front_frame", -0.6, 0.0),
            pt("rear_frame", 1.5, 0.0),
            kv(2.0e8, 2.0e5),
            "[A] model §3 note J",
        ),
        conn(
            "articulation joint, roll",
            roll_of("front_frame"),
            roll_of("rear_frame"),
            Element::TorsionalKelvinVoigt(TorsionalKelvinVoigt {
                stiffness_n_m_per_rad: 2.0e8,
                damping_n_m_s_per_rad: 1.0e5,
            }),
            "[A] model §3 note J",
        ),
        conn(
            "soil under drum, left half",
            pt("drum", 0.0, 0.615),
            ground(Track::Left, 2.1),
            soil_half(),
            "[T3], [Eq 16]; model §3 note S, §4.4",
        ),
        conn(
            "soil under drum, right half",
            pt("drum", 0.0, -0.615),
            ground(Track::Right, 2.1),
            soil_half(),
            "[T3], [Eq 16]; model §3 note S, §4.4",
        ),
        conn(
            "rear tyre left",
            pt("rear_frame", -0.76, 0.945),
            ground(Track::Left, -0.76),
            tyre(),
            "[T1], [T3], [Eq 17]; model §3 note B, §4.5",
        ),
        conn(
            "rear tyre right",
            pt("rear_frame", -0.76, -0.945),
            ground(Track::Right, -0.76),
            tyre(),
            "[T1], [T3], [Eq 17]; model §3 note B, §4.5",
        ),
    ];
    let mut variants = BTreeMap::new();
    variants.insert(
        "hpi".to_string(),
        variant("hydro-pneumatic isolation", "[T2]; model §4.2, §4.3", |f| hpi(f, true)),
    );
    variants.insert(
        "pi".to_string(),
        variant("pneumatic isolation: HPI with c_h = 0", "[A] model §4.3", |f| hpi(f, false)),
    );
    variants.insert(
        "hi".to_string(),
        variant(
            "hydraulic isolation: TRI spring and damping plus HPI orifice damping",
            "[A] model §4.3",
            |f| {
                let (k, c) = if f { TRI[0] } else { TRI[1] };
                Element::HydraulicMount(HydraulicMount {
                    stiffness_n_per_m: k,
                    damping_n_s_per_m: c,
                    orifice_damping_n_s2_per_m2: if f { 20e3 } else { 4.5e3 },
                })
            },
        ),
    );
    variants.insert(
        "ahi".to_string(),
        variant(
            "TRI plus an auxiliary linear hydraulic damper c_aux = 1.8e3 N s/m on the rear mounts (29 + 1800 N s/m)",
            "[A] model §4.3",
            |f| if f { kv(TRI[0].0, TRI[0].1) } else { kv(TRI[1].0, TRI[1].1 + 1.8e3) },
        ),
    );
    VehicleFile {
        vehicle: VehicleInfo {
            name: "jiao2020".into(),
            description: "11-DOF single-drum vibratory soil compactor with cab isolation mounts (Jiao, Nguyen, Le 2020)".into(),
            source: "Jiao, Nguyen, Le, J. Vibroengineering 2020, doi 10.21595/jve.2020.21345, read per docs/model-jiao2020.md (the ridelab model document; `model §n` below are its sections)".into(),
            gravity_m_per_s2: 9.81,
            track_start_m: 0.76,
            dof_order: ["z_s", "z_c", "z_ff", "z_rf", "z_d", "phi_c", "phi_rf", "theta_c", "theta_ff", "theta_rf", "theta_d"]
                .map(String::from)
                .to_vec(),
        },
        bodies,
        connections,
        loads: vec![LoadDef {
            name: "drum eccentric".into(),
            body: "drum".into(),
            x_m: 0.0,
            y_m: 0.0,
            law: LoadLaw::RotatingEccentric(RotatingEccentric { eccentric_moment_kg_m: 3.93, frequency_hz: 35.0, phase_rad: 0.0 }),
            source: "[T1] f = 35 Hz; [A] m_e*e = 3.93 kg m (190 kN at 35 Hz); model §4.6".into(),
        }],
        responses: vec![
            ResponseDef { name: "seat_heave".into(), dof: "z_s".into(), quantity: Quantity::Acceleration, weighting: Some("Wk".into()) },
            ResponseDef { name: "cab_pitch".into(), dof: "phi_c".into(), quantity: Quantity::Acceleration, weighting: Some("We".into()) },
            ResponseDef { name: "cab_roll".into(), dof: "theta_c".into(), quantity: Quantity::Acceleration, weighting: Some("We".into()) },
        ],
        mounts: Some(MountVariants {
            default: "tri".into(),
            order: MOUNT_KINDS.map(String::from).to_vec(),
            variants,
        }),
        seats: Some(seats()),
        controls: Some(controls()),
        controllers: Vec::new(),
        active_control: None,
        // model §6: ISO 8608 form, G_d(n0) = 3782.5e-6 m^3 [T3], w = 2.14 [T3], band
        // 0.01-10 cycle/m, independent tracks, seeded.
        terrain: Some(TerrainDefault { default: ridelab_terrain::TerrainSpec::jiao2020() }),
        published: Some(published()),
    }
}

/// What the paper publishes (model §9): Table 5 (weighted r.m.s.: seat
/// heave m/s^2, cab pitch rad/s^2), Table 4 (resonances, Hz) and sections
/// 5.2-5.3 (`hpi` against `tri`, percent lower); the paper tuned its model
/// to a measurement on the `tri` machine, so `compare` calibrates to
/// `tri`'s seat value by default.
fn published() -> Published {
    let per = |v: [f64; 3]| {
        ["seat_heave", "cab_pitch", "cab_roll"].iter().zip(v).map(|(r, x)| (r.to_string(), x)).collect()
    };
    let table5 = [
        ("tri", 0.65, 0.33),
        ("pi", 0.63, 0.32),
        ("hi", 0.51, 0.24),
        ("ahi", 0.58, 0.21),
        ("hpi", 0.42, 0.19),
    ];
    Published {
        source: "Jiao, Nguyen, Le (2020), J. Vibroengineering, doi 10.21595/jve.2020.21345: Tables 4 and 5, sections 5.2-5.3 (model §9)".into(),
        weighted_rms: table5
            .iter()
            .map(|&(m, seat, pitch)| {
                (m.to_string(), BTreeMap::from([("seat_heave".to_string(), seat), ("cab_pitch".to_string(), pitch)]))
            })
            .collect(),
        resonances_hz: BTreeMap::from([
            ("tri".to_string(), vec![1.69, 1.89, 2.09, 2.49, 5.69, 8.59, 35.18]),
            ("hpi".to_string(), vec![1.7, 2.1, 2.2, 35.10]),
        ]),
        reductions: vec![
            PublishedReduction {
                mount: "hpi".into(),
                baseline: "tri".into(),
                statistic: ReductionStatistic::MaxPsdBelow4hz,
                percent: per([38.9, 59.5, 64.8]),
            },
            PublishedReduction {
                mount: "hpi".into(),
                baseline: "tri".into(),
                statistic: ReductionStatistic::WeightedRms,
                percent: per([35.4, 42.4, 52.7]),
            },
        ],
        calibrate_to: Some(CalibrateTo { mount: "tri".into(), response: "seat_heave".into() }),
    }
}
