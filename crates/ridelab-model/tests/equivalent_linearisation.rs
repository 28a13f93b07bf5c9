//! Statistical (equivalent) linearisation of the amplitude-dependent
//! dampers: the closed form against numerical Gaussian expectations, and
//! its effect on the HPI modes.

use ridelab_model::elements::{
    gaussian_equivalent_damping, Element, HydraulicMount, Kinematics, Linearisation,
};
use ridelab_model::modal::{modal_analysis, modal_analysis_with};
use ridelab_model::presets::by_name;
use ridelab_model::{Assembly, VehicleFile};

/// E[g(v)] for v ~ N(0, sigma^2) by the composite Simpson rule on +-12 sigma.
fn gauss_expect(sigma: f64, g: impl Fn(f64) -> f64) -> f64 {
    let n = 200_000;
    let (a, b) = (-12.0 * sigma, 12.0 * sigma);
    let h = (b - a) / n as f64;
    let pdf = |v: f64| (-0.5 * (v / sigma).powi(2)).exp() / (sigma * (2.0 * std::f64::consts::PI).sqrt());
    let mut s = 0.0;
    for k in 0..=n {
        let v = a + k as f64 * h;
        let w = if k == 0 || k == n {
            1.0
        } else if k % 2 == 1 {
            4.0
        } else {
            2.0
        };
        s += w * g(v) * pdf(v);
    }
    s * h / 3.0
}

#[test]
fn closed_form_equals_the_least_squares_coefficient_by_quadrature() {
    let c = 1.7e3;
    for beta in [0.5, 1.0, 1.5, 2.0, 2.5, 3.0] {
        for sigma in [0.01, 0.3, 2.0] {
            // Booton/Caughey: c_eq = E[F(v)*v]/sigma^2, F = c*|v|^beta*sign(v).
            let want = gauss_expect(sigma, |v| c * v.abs().powf(beta) * v.signum() * v) / (sigma * sigma);
            let got = gaussian_equivalent_damping(c, beta, sigma);
            let rel = ((got - want) / want).abs();
            assert!(rel < 1e-8, "beta {beta} sigma {sigma}: {got} vs {want} ({rel:e})");
        }
    }
    assert_eq!(gaussian_equivalent_damping(c, 2.0, 0.0), 0.0);
    assert_eq!(gaussian_equivalent_damping(c, 1.0, 0.0), c);
}

#[test]
fn quadratic_damper_equivalent_is_the_tangent_at_the_mean_absolute_velocity() {
    // 2*c_h*E|v| = 2*c_h*sigma*sqrt(2/pi): the tangent at |v| = sigma*sqrt(2/pi).
    let e = Element::HydraulicMount(HydraulicMount {
        stiffness_n_per_m: 9.1e5,
        damping_n_s_per_m: 218.0,
        orifice_damping_n_s2_per_m2: 20e3,
    });
    let sigma = 0.04;
    let at_rest = Kinematics::default();
    let moving =
        Kinematics { w_lower_dot: sigma * (2.0 / std::f64::consts::PI).sqrt(), ..Default::default() };
    let stat = e.jacobian_with(&at_rest, &[], Linearisation::Statistical { velocity_rms_m_per_s: sigma });
    let tan = e.jacobian(&moving, &[]);
    for k in 0..4 {
        assert!((stat.force_kin[k] - tan.force_kin[k]).abs() < 1e-9 * tan.force_kin[k].abs().max(1.0));
    }
}

#[test]
fn hpi_surge_modes_get_damping_and_linear_mounts_are_unchanged() {
    let v = by_name("jiao2020").unwrap();
    let lin = Linearisation::Statistical { velocity_rms_m_per_s: 0.05 };
    let hpi = Assembly::new(&v, Some("hpi"), &VehicleFile::preset_label("jiao2020")).unwrap();
    let (t, s) = (modal_analysis(&hpi).unwrap(), modal_analysis_with(&hpi, lin).unwrap());
    let min_zeta = |m: &ridelab_model::modal::ModalAnalysis| {
        m.modes.iter().map(|x| x.damping_ratio).fold(f64::INFINITY, f64::min)
    };
    assert!(min_zeta(&t) < 0.001, "tangent: surge-pipe modes nearly undamped");
    assert!(min_zeta(&s) > 0.02, "statistical: {}", min_zeta(&s));
    // TRI has no amplitude-dependent damper: identical results.
    let tri = Assembly::new(&v, Some("tri"), &VehicleFile::preset_label("jiao2020")).unwrap();
    assert_eq!(modal_analysis(&tri).unwrap(), modal_analysis_with(&tri, lin).unwrap());
}

#[test]
fn unilateral_contact_equivalent_stiffness_is_k_times_the_contact_probability() {
    use ridelab_model::elements::{gaussian_contact_probability, BekkerTyre};
    // Booton/Caughey for F = k*max(s, 0), s ~ N(mu, sigma^2):
    // k_eq = E[F(s)*(s - mu)]/sigma^2, by quadrature, against k*Phi(mu/sigma).
    let k = 2.5e6;
    for (mu, sigma) in [(0.02, 0.01), (0.01, 0.03), (-0.01, 0.02), (0.0, 0.05)] {
        let want = gauss_expect(sigma, |x| k * (mu + x).max(0.0) * x) / (sigma * sigma);
        let got = k * gaussian_contact_probability(mu, sigma);
        assert!(((got - want) / want).abs() < 1e-8, "mu {mu} sigma {sigma}: {got} vs {want}");
    }
    assert_eq!(gaussian_contact_probability(0.01, 0.0), 1.0);
    assert_eq!(gaussian_contact_probability(-0.01, 0.0), 0.0);
    // The tyre's soil stiffness is scaled by p, its tyre terms are not.
    let t = BekkerTyre {
        tyre_stiffness_n_per_m: 0.5e6,
        tyre_damping_n_s_per_m: 4.0e3,
        sinkage_exponent: 1.01,
        cohesive_modulus: 60.0,
        frictional_modulus: 5.88e6,
        contact_width_m: 0.58,
        contact_area_m2: 0.2,
    };
    let kin = Kinematics { w_upper: -0.03, w_lower: 0.0, ..Default::default() };
    let e = Element::BekkerTyre(t);
    let (tan, lin) = (
        e.jacobian(&kin, &[-0.012]),
        e.jacobian_with(
            &kin,
            &[-0.012],
            Linearisation::Gaussian { velocity_rms_m_per_s: 0.3, contact_probability: 0.8 },
        ),
    );
    assert!((lin.force_kin[2] - 0.8 * tan.force_kin[2]).abs() < 1e-9 * tan.force_kin[2]);
    assert!((lin.force_states[0] - 0.8 * tan.force_states[0]).abs() < 1e-9 * tan.force_kin[2]);
    assert_eq!(lin.rates_kin[0][0], tan.rates_kin[0][0]);
    let ks = tan.force_kin[2];
    assert!((lin.rates_states[0][0] - (-(0.8 * ks) - 0.5e6) / 4.0e3).abs() < 1e-9 * ks);
}
