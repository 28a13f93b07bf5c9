//! The FMU's `modelDescription.xml` (FMI 3.0, co-simulation) and its
//! instantiation token, from its [`Variables`].

use crate::variables::{Kind, Start, Variables};
use std::fmt::Write;

/// The model identifier: the binary's name in `binaries/x86_64-linux/`.
pub const MODEL_IDENTIFIER: &str = "ridelab_fmi";

/// The units the variables use, with their SI base-unit exponents
/// (kg, m, s): name, then exponents.
const UNITS: &[(&str, [i32; 3])] = &[
    ("s", [0, 0, 1]),
    ("Hz", [0, 0, -1]),
    ("m", [0, 1, 0]),
    ("m/s", [0, 1, -1]),
    ("m/s2", [0, 1, -2]),
    ("rad", [0, 0, 0]),
    ("rad/s", [0, 0, -1]),
    ("rad/s2", [0, 0, -2]),
    // N s^2/m^2 = kg/m; N s/m = kg/s.
    ("N.s2/m2", [1, -1, 0]),
    ("N.s/m", [1, 0, -1]),
];

/// The instantiation token of an FMU with `vars` for a vehicle named
/// `vehicle`: the library's version and a 64-bit FNV-1a hash of every
/// variable's name, type and causality, so an instance refuses resources
/// or a binary of another FMU.
pub fn instantiation_token(vehicle: &str, vars: &Variables) -> String {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    let mut eat = |s: &str| {
        for b in s.bytes().chain([0u8]) {
            h ^= u64::from(b);
            h = h.wrapping_mul(0x0100_0000_01b3);
        }
    };
    eat(vehicle);
    for v in &vars.list {
        eat(&v.name);
        eat(v.kind.element());
        eat(v.causality);
    }
    format!("{{ridelab-fmi-{}-{h:016x}}}", env!("CARGO_PKG_VERSION"))
}

/// `s` escaped for an XML attribute.
pub fn xml_escape(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&apos;"),
            '\n' => out.push_str("&#10;"),
            c => out.push(c),
        }
    }
    out
}

/// A start value as the model description writes it (`{:?}` of an f64
/// reads back to the same f64).
fn start_text(s: &Start) -> String {
    match s {
        Start::Float64(x) => format!("{x:?}"),
        Start::UInt64(x) => x.to_string(),
        Start::Boolean(b) => b.to_string(),
        Start::String(t) => xml_escape(t),
    }
}

/// What the model description says about the FMU besides its variables.
#[derive(Debug, Clone)]
pub struct Description<'a> {
    /// The model's name (the vehicle's, with its mount, seat and control).
    pub model_name: &'a str,
    /// What it is.
    pub description: &'a str,
    /// The instantiation token ([`instantiation_token`]).
    pub token: &'a str,
    /// The default experiment's stop time, s.
    pub stop_time_s: f64,
    /// The default experiment's step, s.
    pub step_s: f64,
}

/// The `modelDescription.xml` text.
pub fn model_description(d: &Description, vars: &Variables) -> String {
    let mut x = String::new();
    let e = xml_escape;
    let _ = writeln!(x, r#"<?xml version="1.0" encoding="UTF-8"?>"#);
    let _ = writeln!(
        x,
        r#"<fmiModelDescription fmiVersion="3.0" modelName="{}" description="{}" instantiationToken="{}" generationTool="ridelab {}" variableNamingConvention="flat">"#,
        e(d.model_name),
        e(d.description),
        e(d.token),
        env!("CARGO_PKG_VERSION")
    );
    let _ = writeln!(
        x,
        r#"  <CoSimulation modelIdentifier="{MODEL_IDENTIFIER}" canHandleVariableCommunicationStepSize="true" canGetAndSetFMUState="true" canSerializeFMUState="false" canBeInstantiatedOnlyOncePerProcess="false" hasEventMode="false" providesIntermediateUpdate="false" canReturnEarlyAfterIntermediateUpdate="false"/>"#
    );
    let _ = writeln!(x, "  <UnitDefinitions>");
    for (name, [kg, m, s]) in UNITS {
        let mut base = String::new();
        for (k, v) in [("kg", kg), ("m", m), ("s", s)] {
            if *v != 0 {
                let _ = write!(base, r#" {k}="{v}""#);
            }
        }
        let _ = writeln!(x, r#"    <Unit name="{}"><BaseUnit{base}/></Unit>"#, e(name));
    }
    let _ = writeln!(x, "  </UnitDefinitions>");
    let _ = writeln!(x, "  <LogCategories>");
    let _ = writeln!(
        x,
        r#"    <Category name="logStatusError" description="errors: a refused call, a failed run"/>"#
    );
    let _ = writeln!(
        x,
        r#"    <Category name="logStatusWarning" description="warnings of the run (plausibility, accuracy)"/>"#
    );
    let _ = writeln!(x, "  </LogCategories>");
    let _ = writeln!(
        x,
        r#"  <DefaultExperiment startTime="0.0" stopTime="{:?}" stepSize="{:?}"/>"#,
        d.stop_time_s, d.step_s
    );
    let _ = writeln!(x, "  <ModelVariables>");
    for v in &vars.list {
        let unit = v.unit.map(|u| format!(r#" unit="{}""#, e(u))).unwrap_or_default();
        let unit = if v.kind == Kind::Float64 { unit } else { String::new() };
        let head = format!(
            r#"    <{} name="{}" valueReference="{}" description="{}" causality="{}" variability="{}""#,
            v.kind.element(),
            e(&v.name),
            v.vr,
            e(&v.description),
            v.causality,
            v.variability
        );
        match (&v.start, v.kind) {
            (Some(Start::String(s)), _) => {
                let _ = writeln!(x, r#"{head}><Start value="{}"/></String>"#, e(s));
            }
            (Some(s), _) => {
                let _ = writeln!(x, r#"{head}{unit} start="{}"/>"#, start_text(s));
            }
            (None, _) => {
                let _ = writeln!(x, "{head}{unit}/>");
            }
        }
    }
    let _ = writeln!(x, "  </ModelVariables>");
    let _ = writeln!(x, "  <ModelStructure>");
    for v in vars.list.iter().filter(|v| v.causality == "output") {
        let _ = writeln!(x, r#"    <Output valueReference="{}"/>"#, v.vr);
    }
    for v in vars.list.iter().filter(|v| v.causality == "output") {
        let _ = writeln!(x, r#"    <InitialUnknown valueReference="{}"/>"#, v.vr);
    }
    let _ = writeln!(x, "  </ModelStructure>");
    let _ = writeln!(x, "</fmiModelDescription>");
    x
}
