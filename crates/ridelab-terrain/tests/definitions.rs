//! ISO 8608 classes against the definition, the TOML form, the CSV round
//! trip of generated profiles, and bad input.

use ridelab_terrain::spec_parse::{parse_band, parse_coherence, parse_roughness};
use ridelab_terrain::{
    generate, Band, Coherence, IsoClass, PowerLawPsd, Profile, Roughness, TerrainError, TerrainSpec, Track,
};
use std::path::Path;

/// ISO 8608 Table: class values (geometric means) at n0 = 0.1 cycle/m, m^3.
const ISO_VALUES: [(char, f64); 8] = [
    ('A', 16e-6),
    ('B', 64e-6),
    ('C', 256e-6),
    ('D', 1024e-6),
    ('E', 4096e-6),
    ('F', 16384e-6),
    ('G', 65536e-6),
    ('H', 262144e-6),
];

#[test]
fn iso_class_values_are_geometric_means_not_limits() {
    for (c, (letter, value)) in IsoClass::ALL.iter().zip(ISO_VALUES) {
        assert_eq!(c.letter(), letter);
        assert!((c.gd_n0_m3() / value - 1.0).abs() < 1e-14, "{letter}");
        // Limits are the geometric means of adjacent class values: 32e-6, 128e-6, ...
        if let Some(up) = c.upper_limit_m3() {
            let next = ISO_VALUES[c.index() as usize + 1].1;
            assert!((up / (value * next).sqrt() - 1.0).abs() < 1e-14);
        }
        assert_eq!(IsoClass::classify(value).unwrap(), *c);
        assert_eq!(IsoClass::from_letter(&letter.to_string()).unwrap(), *c);
        // w = 2 for the classes.
        let p = PowerLawPsd::iso8608(*c, Band::JIAO2020);
        assert_eq!(p.waviness, 2.0);
        assert!((p.unbounded_m3(0.1) / value - 1.0).abs() < 1e-14);
    }
    assert_eq!(IsoClass::A.upper_limit_m3(), Some(32e-6));
    assert_eq!(IsoClass::B.upper_limit_m3(), Some(128e-6));
    assert_eq!(IsoClass::A.lower_limit_m3(), None);
    assert_eq!(IsoClass::H.upper_limit_m3(), None);
    assert_eq!(IsoClass::classify(31.9e-6).unwrap(), IsoClass::A);
    assert_eq!(IsoClass::classify(32e-6).unwrap(), IsoClass::B);
    assert_eq!(IsoClass::classify(1e-9).unwrap(), IsoClass::A);
    assert_eq!(IsoClass::classify(1.0).unwrap(), IsoClass::H);
    // The paper's terrain, 3782.5e-6 m^3, lies in class E (2048e-6 .. 8192e-6).
    assert_eq!(IsoClass::classify(3782.5e-6).unwrap(), IsoClass::E);
    assert!(IsoClass::classify(0.0).is_err() && IsoClass::classify(-1e-6).is_err());
}

#[test]
fn psd_definition_in_cycles_per_metre() {
    let p = PowerLawPsd::new(3782.5e-6, 2.14, Band::JIAO2020).unwrap();
    assert_eq!(p.psd_m3(0.1), 3782.5e-6);
    assert!((p.psd_m3(1.0) - 3782.5e-6 * 10f64.powf(-2.14)).abs() < 1e-18);
    assert_eq!(p.psd_m3(0.009), 0.0);
    assert_eq!(p.psd_m3(10.5), 0.0);
    // Variance by the closed form of the integral, any w.
    let w: f64 = 2.14;
    let closed = 3782.5e-6 * 0.1f64.powf(w) * (0.01f64.powf(1.0 - w) - 10f64.powf(1.0 - w)) / (w - 1.0);
    assert!((p.variance_m2() / closed - 1.0).abs() < 1e-12);
}

#[test]
fn jiao2020_default_and_toml_form() {
    let s = TerrainSpec::jiao2020();
    assert_eq!(s.roughness, Roughness::PowerLaw { gd_n0_m3: 3782.5e-6, waviness: 2.14 });
    assert_eq!(s.band, Band { n_min: 0.01, n_max: 10.0 });
    assert_eq!(s.coherence, Coherence::Independent);
    assert!(s.validate().is_ok());

    #[derive(serde::Deserialize, serde::Serialize, Debug, PartialEq)]
    struct Vehicle {
        terrain: Terrain,
    }
    #[derive(serde::Deserialize, serde::Serialize, Debug, PartialEq)]
    struct Terrain {
        default: TerrainSpec,
    }
    let text = r#"
        [terrain.default]
        kind = "psd"
        gd_n0_m3 = 3782.5e-6
        waviness = 2.14
        band_cycles_per_m = [0.01, 10.0]
        coherence = "independent"
        seed = 1
        spacing_m = 0.01
        scale = 1.0
    "#;
    let v: Vehicle = toml::from_str(text).unwrap();
    assert_eq!(v.terrain.default, s);
    let back: Vehicle = toml::from_str(&toml::to_string(&v).unwrap()).unwrap();
    assert_eq!(back, v);

    let iso: Terrain = toml::from_str(
        "[default]\nkind = \"iso8608\"\nclass = \"C\"\ncoherence = \"isotropic\"\ntrack_width_m = 1.89\n",
    )
    .unwrap();
    assert_eq!(iso.default.roughness, Roughness::Iso8608(IsoClass::C));
    assert_eq!(iso.default.coherence, Coherence::Isotropic { track_width_m: 1.89 });

    for (bad, needle) in [
        ("[default]\nkind = \"psd\"\ngd_n0_m3 = 1e-4\nwaviness = 2.0\nseeds = 3\n", "seeds"),
        ("[default]\nkind = \"psd\"\ngd_n0_m3 = 0.0\nwaviness = 2.0\n", "gd_n0_m3"),
        ("[default]\nkind = \"psd\"\ngd_n0_m3 = 1e-4\n", "waviness"),
        ("[default]\nkind = \"iso8608\"\nclass = \"Z\"\n", "Z"),
        ("[default]\nkind = \"iso8608\"\nclass = \"A\"\nband_cycles_per_m = [1.0, 0.5]\n", "n_min"),
        ("[default]\nkind = \"iso8608\"\nclass = \"A\"\nspacing_m = 0.1\n", "Nyquist"),
        ("[default]\nkind = \"iso8608\"\nclass = \"A\"\ncoherence = \"isotropic\"\n", "track_width_m"),
        ("[default]\nkind = \"iso8608\"\nclass = \"A\"\nseed = -1\n", "seed"),
    ] {
        let e = toml::from_str::<Terrain>(bad).unwrap_err().to_string();
        assert!(e.contains(needle), "{bad}: {e}");
    }
}

#[test]
fn cli_strings_parse_and_bad_ones_name_the_option() {
    assert_eq!(parse_roughness("flat").unwrap(), Roughness::Flat);
    assert_eq!(parse_roughness("iso8608:C").unwrap(), Roughness::Iso8608(IsoClass::C));
    assert_eq!(parse_roughness("iso8608:h").unwrap(), Roughness::Iso8608(IsoClass::H));
    assert_eq!(
        parse_roughness("psd:gd=3782.5e-6,w=2.14").unwrap(),
        Roughness::PowerLaw { gd_n0_m3: 3782.5e-6, waviness: 2.14 }
    );
    assert_eq!(
        parse_roughness("psd: w=2, gd=1e-4").unwrap(),
        Roughness::PowerLaw { gd_n0_m3: 1e-4, waviness: 2.0 }
    );
    assert_eq!(parse_band("0.01,10").unwrap(), Band { n_min: 0.01, n_max: 10.0 });
    assert_eq!(parse_coherence("identical", None).unwrap(), Coherence::Identical);
    assert_eq!(
        parse_coherence("isotropic", Some(1.89)).unwrap(),
        Coherence::Isotropic { track_width_m: 1.89 }
    );
    for (r, needle) in [
        (parse_roughness("iso8608:I").map(|_| ()), "unknown ISO 8608 class `I`"),
        (parse_roughness("iso8608").map(|_| ()), "cannot read"),
        (parse_roughness("psd:gd=0,w=2").map(|_| ()), "positive"),
        (parse_roughness("psd:gd=-1e-4,w=2").map(|_| ()), "positive"),
        (parse_roughness("psd:gd=1e-4").map(|_| ()), "needs both"),
        (parse_roughness("psd:gd=1e-4,w=2,q=3").map(|_| ()), "unknown key `q`"),
        (parse_roughness("psd:gd=abc,w=2").map(|_| ()), "`abc`"),
        (parse_roughness("bumpy").map(|_| ()), "cannot read"),
    ] {
        let e = r.unwrap_err().to_string();
        assert!(e.starts_with("--terrain:") && e.contains(needle), "{e}");
    }
    for (s, needle) in
        [("10,0.01", "less than"), ("0.01", "N_MIN,N_MAX"), ("0,10", "positive"), ("a,1", "`a`")]
    {
        let e = parse_band(s).unwrap_err().to_string();
        assert!(e.starts_with("--terrain-band:") && e.contains(needle), "{s}: {e}");
    }
    let e = parse_coherence("isotropic", None).unwrap_err().to_string();
    assert!(e.contains("--track-width"), "{e}");
    let e = parse_coherence("ammon", None).unwrap_err().to_string();
    assert!(e.starts_with("--track-coherence") && e.contains("ammon"), "{e}");
    assert!(parse_coherence("isotropic", Some(-1.0)).is_err());
}

#[test]
fn bad_specs_give_clear_errors() {
    let base = TerrainSpec::jiao2020();
    let cases: Vec<(TerrainSpec, &str)> = vec![
        (TerrainSpec { roughness: Roughness::PowerLaw { gd_n0_m3: 0.0, waviness: 2.0 }, ..base }, "G_d(n0)"),
        (
            TerrainSpec { roughness: Roughness::PowerLaw { gd_n0_m3: -1e-6, waviness: 2.0 }, ..base },
            "positive",
        ),
        (TerrainSpec { band: Band { n_min: 10.0, n_max: 10.0 }, ..base }, "less than"),
        (TerrainSpec { band: Band { n_min: 1.0, n_max: 0.1 }, ..base }, "--terrain-band"),
        (TerrainSpec { spacing_m: 0.06, ..base }, "Nyquist"),
        (TerrainSpec { spacing_m: 0.0, ..base }, "--terrain-spacing"),
        (TerrainSpec { scale: f64::NAN, ..base }, "--roughness-scale"),
        (TerrainSpec { coherence: Coherence::Isotropic { track_width_m: 0.0 }, ..base }, "--track-width"),
        (TerrainSpec { band: Band { n_min: 1e-6, n_max: 10.0 }, spacing_m: 0.01, ..base }, "shaping filter"),
    ];
    for (s, needle) in cases {
        let e = generate(&s, 0.0, 10.0).unwrap_err();
        assert!(matches!(e, TerrainError::Spec { .. }), "{e:?}");
        assert!(e.to_string().contains(needle), "{needle}: {e}");
    }
    assert!(generate(&base, 10.0, 10.0).is_err());
    assert!(generate(&base, 0.0, f64::INFINITY).is_err());
    assert!(generate(&base, 0.0, 1e12).unwrap_err().to_string().contains("samples"));
}

/// Written by `write_csv`, read back, a generated profile is the same bit
/// for bit, and so are the engine's look-ups, also against a shorter profile
/// generated for a run; the scale applies the same way on both paths.
#[test]
fn csv_round_trip_gives_the_same_run() {
    let s = TerrainSpec::jiao2020();
    let file = generate(&s, 0.0, 120.0).unwrap();
    let mut buf = Vec::new();
    file.write_csv(&mut buf).unwrap();
    let read = Profile::read_csv(&buf[..], Path::new("mem.csv")).unwrap();
    assert_eq!(read.x_m(), file.x_m());
    assert_eq!(read.track_m(Track::Left), file.track_m(Track::Left));
    assert_eq!(read.track_m(Track::Right), file.track_m(Track::Right));
    // A run needing 0 .. 2.86 + 0.83 * 60 m.
    let need = 2.86 + 0.83 * 60.0;
    let scaled = TerrainSpec { scale: 1.7, ..s };
    let run = generate(&scaled, 0.0, need).unwrap();
    let from_csv = read.scaled(1.7).unwrap();
    from_csv.check_covers(0.0, need).unwrap();
    for k in 0..5000 {
        let x = need * k as f64 / 4999.0;
        for t in [Track::Left, Track::Right] {
            assert_eq!(run.elevation_and_slope(t, x), from_csv.elevation_and_slope(t, x), "x = {x}");
        }
    }
    // The default terrain is rough: r.m.s. of millimetres to centimetres.
    let z = file.track_m(Track::Left);
    let rms = (z.iter().map(|v| v * v).sum::<f64>() / z.len() as f64).sqrt();
    assert!(rms > 1e-3 && rms < 0.2, "{rms}");
}

#[test]
fn flat_terrain_is_flat() {
    let p = generate(&TerrainSpec::flat(), -1.0, 50.0).unwrap();
    assert_eq!(p.range_m(), (-1.0, 50.0));
    assert_eq!(p.elevation_and_slope(Track::Right, 3.0), (0.0, 0.0));
}

/// The random stream is pinned: a change of RNG, key, noise mapping or
/// kernel design changes these values (tolerance allows last-bit libm
/// differences between platforms).
#[test]
fn generated_values_are_pinned() {
    let s = TerrainSpec { spacing_m: 0.05, ..TerrainSpec::jiao2020() };
    let p = generate(&s, 0.0, 0.1).unwrap();
    let got: Vec<f64> = p.track_m(Track::Left).iter().chain(p.track_m(Track::Right)).copied().collect();
    let want = [
        -0.08702095355380224,
        -0.08878614464142917,
        -0.08707319943443072,
        -0.08277163601612184,
        0.01631892040464987,
        0.02079810908602475,
        0.01676684145842709,
        0.020304035516285488,
    ];
    assert_eq!(got.len(), want.len());
    for (g, w) in got.iter().zip(want) {
        assert!((g - w).abs() <= 1e-12 * w.abs(), "{got:?}");
    }
}
