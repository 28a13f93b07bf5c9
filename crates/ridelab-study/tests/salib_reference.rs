//! ridelab's Sobol estimators against Python SALib 1.6.0 on the same
//! outputs: the Ishigami function on SALib's own Saltelli design
//! (`tests/data/salib_ishigami.json`, written by
//! `tools/sensitivity/make_salib_reference.py`). Same Y, same estimators
//! (Saltelli 2010 first order, Jansen total, standardised output): the
//! point estimates agree to rounding. The confidence intervals come from
//! different random resamples, so they are compared only in size.

use ridelab_study::design::sobol_indices::sobol_indices;

#[derive(serde::Deserialize)]
struct Reference {
    d: usize,
    y: Vec<f64>,
    #[serde(rename = "S1")]
    s1: Vec<f64>,
    #[serde(rename = "ST")]
    st: Vec<f64>,
    #[serde(rename = "S1_conf")]
    s1_conf: Vec<f64>,
    #[serde(rename = "ST_conf")]
    st_conf: Vec<f64>,
}

#[test]
fn point_estimates_equal_salibs_on_the_same_outputs() {
    let text =
        std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/salib_ishigami.json"))
            .unwrap();
    let r: Reference = serde_json::from_str(&text).unwrap();
    assert_eq!(r.y.len(), 1024 * (r.d + 2));
    let ours = sobol_indices(&r.y, r.d, 100, 1);
    for i in 0..r.d {
        let s = &ours[i];
        assert!(
            (s.first_order - r.s1[i]).abs() < 1e-12,
            "S{}: {} vs SALib {}",
            i + 1,
            s.first_order,
            r.s1[i]
        );
        assert!((s.total - r.st[i]).abs() < 1e-12, "ST{}: {} vs SALib {}", i + 1, s.total, r.st[i]);
        // Bootstrap half-widths of the same size (different resamples).
        for (ours, theirs) in [(s.first_order_conf, r.s1_conf[i]), (s.total_conf, r.st_conf[i])] {
            assert!(ours > 0.5 * theirs && ours < 2.0 * theirs, "conf {ours} vs SALib {theirs}");
        }
    }
}
