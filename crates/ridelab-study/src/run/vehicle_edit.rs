//! A vehicle with parameter-path edits applied ([`crate::param_path`]):
//! the edited keys set in the vehicle's JSON document, which is read back
//! as a vehicle file. Validation is the caller's.
//!
//! Only the top-level sections the edits touch (`connection`, `mounts`,
//! ...) go through JSON; the others are copied as they are. That gives the
//! same vehicle as the whole document would (a section's own value does
//! not depend on the others; test `sections_give_the_whole_documents_result`)
//! for a fraction of the work: a study edits a vehicle at every point,
//! and on the preset the `mounts` section's round trip is about a quarter
//! of the whole document's (8.5 against 36 us). Where a section cannot be
//! taken alone (a first key that is a pattern, a section the file leaves
//! out) or an edit or the read-back fails, the whole document is edited
//! instead, so that every error reads as before.

use crate::param_path::{set, Edit, PathError, Segment};
use ridelab_model::VehicleFile;
use serde::Deserialize;
use serde_json::Value;

/// Why the edits could not be applied.
#[derive(Debug)]
pub(crate) enum EditFailure {
    /// A path matches nothing, or a value has the wrong type.
    Path(PathError),
    /// The edited document is not a vehicle file: the reason, with the key.
    Read(String),
}

/// `v` with `edits` (vehicle paths, not `run.` ones) applied.
pub(crate) fn edited_vehicle(v: &VehicleFile, edits: &[&Edit]) -> Result<VehicleFile, EditFailure> {
    match by_sections(v, edits) {
        Some(edited) => Ok(edited),
        None => whole_document(v, edits),
    }
}

/// The edits on the whole document.
fn whole_document(v: &VehicleFile, edits: &[&Edit]) -> Result<VehicleFile, EditFailure> {
    let mut doc = serde_json::to_value(v).expect("a vehicle serialises");
    for e in edits {
        set(&mut doc, &e.path, &e.value).map_err(EditFailure::Path)?;
    }
    crate::scenario::from_value(&doc).map_err(EditFailure::Read)
}

/// The edits on the sections they touch alone; None where that cannot be
/// done or any step fails (then [`whole_document`] gives the answer or the
/// error).
fn by_sections(v: &VehicleFile, edits: &[&Edit]) -> Option<VehicleFile> {
    let mut keys: Vec<&str> = Vec::new();
    for e in edits {
        let Some(Segment::Key(k)) = e.path.segments.first() else { return None };
        if !keys.contains(&k.as_str()) {
            keys.push(k);
        }
    }
    let mut out = v.clone();
    for key in keys {
        // The section under its own key, so that each path applies as written.
        let mut doc = Value::Object([(key.to_string(), section(v, key)?)].into_iter().collect());
        for e in edits.iter().filter(|e| matches!(e.path.segments.first(), Some(Segment::Key(k)) if k == key))
        {
            set(&mut doc, &e.path, &e.value).ok()?;
        }
        read_section(&mut out, key, &doc[key])?;
    }
    Some(out)
}

/// The JSON document of the vehicle file's section `key` (its key in the
/// file), as the whole document holds it; None for a key that is not a
/// section or a section the document leaves out.
fn section(v: &VehicleFile, key: &str) -> Option<Value> {
    let doc = match key {
        "vehicle" => serde_json::to_value(&v.vehicle),
        "body" => serde_json::to_value(&v.bodies),
        "connection" => serde_json::to_value(&v.connections),
        "load" if !v.loads.is_empty() => serde_json::to_value(&v.loads),
        "response" if !v.responses.is_empty() => serde_json::to_value(&v.responses),
        "mounts" if v.mounts.is_some() => serde_json::to_value(&v.mounts),
        "seats" if v.seats.is_some() => serde_json::to_value(&v.seats),
        "controls" if v.controls.is_some() => serde_json::to_value(&v.controls),
        "controller" if !v.controllers.is_empty() => serde_json::to_value(&v.controllers),
        "terrain" if v.terrain.is_some() => serde_json::to_value(&v.terrain),
        "published" if v.published.is_some() => serde_json::to_value(&v.published),
        _ => return None,
    };
    doc.ok()
}

/// Reads section `key` of `out` back from `doc`; None where it does not read.
fn read_section(out: &mut VehicleFile, key: &str, doc: &Value) -> Option<()> {
    fn read<'d, T: Deserialize<'d>>(doc: &'d Value) -> Option<T> {
        T::deserialize(doc).ok()
    }
    match key {
        "vehicle" => out.vehicle = read(doc)?,
        "body" => out.bodies = read(doc)?,
        "connection" => out.connections = read(doc)?,
        "load" => out.loads = read(doc)?,
        "response" => out.responses = read(doc)?,
        "mounts" => out.mounts = read(doc)?,
        "seats" => out.seats = read(doc)?,
        "controls" => out.controls = read(doc)?,
        "controller" => out.controllers = read(doc)?,
        "terrain" => out.terrain = read(doc)?,
        "published" => out.published = read(doc)?,
        _ => return None,
    }
    Some(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::param_path::ParamPath;

    fn edits(list: &[&str]) -> Vec<Edit> {
        list.iter().map(|s| s.parse().expect("an edit")).collect()
    }

    fn vehicles() -> Vec<(&'static str, VehicleFile)> {
        let root = concat!(env!("CARGO_MANIFEST_DIR"), "/../../examples/vehicles/");
        let file =
            |name: &str| VehicleFile::from_path(std::path::Path::new(&format!("{root}{name}"))).unwrap();
        vec![
            ("jiao2020", ridelab_model::presets::by_name("jiao2020").unwrap()),
            ("cab_chassis", file("cab_chassis.toml")),
            ("quarter_car_liftoff", file("quarter_car_liftoff.toml")),
        ]
    }

    /// Every section of the whole document is one that can be edited alone
    /// (a section added to the vehicle file and not here would only be
    /// slower, but this says so).
    #[test]
    fn every_section_of_the_document_is_known() {
        for (name, v) in vehicles() {
            let doc = serde_json::to_value(&v).unwrap();
            for key in doc.as_object().unwrap().keys() {
                let s = section(&v, key).unwrap_or_else(|| panic!("{name}: section `{key}`"));
                assert_eq!(s, doc[key], "{name}: `{key}`");
                let mut copy = v.clone();
                read_section(&mut copy, key, &s).unwrap();
                assert_eq!(copy, v, "{name}: `{key}` reads back as it was");
            }
        }
    }

    /// Edits by sections give the whole document's vehicle, on the preset
    /// and on two other vehicles, for edits in one section, in several,
    /// with patterns below the first key; and they decline (so that the
    /// whole document words the error) where a path matches nothing, a
    /// value has the wrong type, or the first key is a pattern.
    #[test]
    fn sections_give_the_whole_documents_result() {
        let good: &[(&str, &[&str])] = &[
            (
                "jiao2020",
                &[
                    r#"mounts.variants.hpi.elements."cab mount * (front *)".orifice_damping_n_s2_per_m2=20000"#,
                    r#"mounts.variants.hpi.elements."cab mount * (rear *)".static_stiffness_n_per_m=90000"#,
                ],
            ),
            ("jiao2020", &["vehicle.gravity_m_per_s2=9.8", "terrain.default.scale=0.2"]),
            ("cab_chassis", &["connection.seat_suspension.element.stiffness_n_per_m=30000"]),
            (
                "cab_chassis",
                &[
                    "mounts.variants.hydraulic.elements.*.orifice_damping_n_s2_per_m2=5000",
                    "connection.seat_suspension.element.stiffness_n_per_m=30000",
                ],
            ),
            ("quarter_car_liftoff", &["body.*.mass_kg=300"]),
        ];
        let all = vehicles();
        let vehicle = |name: &str| &all.iter().find(|(n, _)| *n == name).unwrap().1;
        for (name, list) in good {
            let e = edits(list);
            let refs: Vec<&Edit> = e.iter().collect();
            let v = vehicle(name);
            let by = by_sections(v, &refs).unwrap_or_else(|| panic!("{name}: {list:?} by sections"));
            let whole = whole_document(v, &refs).unwrap_or_else(|_| panic!("{name}: {list:?}"));
            assert_eq!(by, whole, "{name}: {list:?}");
            assert_ne!(by, *v, "{name}: {list:?} changes the vehicle");
        }
        let bad: &[&str] = &[
            "connection.seat_suspenson.element.stiffness_n_per_m=1",
            "connection.seat_suspension.element.stiffness_n_per_m=\"soft\"",
            "load.nothing.x_m=1",
        ];
        for b in bad {
            let e = edits(&[b]);
            let refs: Vec<&Edit> = e.iter().collect();
            assert!(by_sections(vehicle("cab_chassis"), &refs).is_none(), "{b}");
            assert!(edited_vehicle(vehicle("cab_chassis"), &refs).is_err(), "{b}");
        }
        // A pattern as the first key: the whole document.
        let e = edits(&["*.gravity_m_per_s2=9.8"]);
        let refs: Vec<&Edit> = e.iter().collect();
        assert!(by_sections(vehicle("cab_chassis"), &refs).is_none());
        assert_eq!(edited_vehicle(vehicle("cab_chassis"), &refs).unwrap().vehicle.gravity_m_per_s2, 9.8);
    }

    /// Every leaf of the document (a number, a flag or a text), changed on
    /// its own, by sections and by the whole document: the same vehicle, or
    /// both refuse it (a text that must be one of a set of words, as an
    /// element's `kind`, a track or a quantity), on the preset and on
    /// `cab_chassis`.
    #[test]
    fn every_leaf_edited_alone_gives_the_whole_documents_result() {
        fn leaves(v: &Value, at: &mut Vec<Segment>, out: &mut Vec<(ParamPath, Value)>) {
            let mut go = |key: String, child: &Value, out: &mut Vec<(ParamPath, Value)>| {
                at.push(Segment::Key(key));
                leaves(child, at, out);
                at.pop();
            };
            match v {
                Value::Object(m) => m.iter().for_each(|(k, c)| go(k.clone(), c, out)),
                Value::Array(a) => a.iter().enumerate().for_each(|(i, c)| {
                    let name =
                        c.get("name").and_then(Value::as_str).map_or_else(|| i.to_string(), str::to_string);
                    go(name, c, out)
                }),
                Value::Null => {}
                Value::Bool(b) => out.push((ParamPath { segments: at.clone() }, Value::Bool(!b))),
                Value::String(t) => {
                    out.push((ParamPath { segments: at.clone() }, Value::String(format!("{t}_x"))))
                }
                Value::Number(n) => {
                    let changed = match (n.as_u64(), n.as_f64()) {
                        (Some(u), _) => Value::from(u + 1),
                        (None, Some(x)) if x != 0.0 => Value::from(x * 1.01),
                        _ => Value::from(0.5),
                    };
                    out.push((ParamPath { segments: at.clone() }, changed));
                }
            }
        }
        for (name, v) in vehicles().into_iter().filter(|(n, _)| *n != "quarter_car_liftoff") {
            let mut list = Vec::new();
            leaves(&serde_json::to_value(&v).unwrap(), &mut Vec::new(), &mut list);
            assert!(list.len() > 100, "{name}: {} leaves", list.len());
            let mut agreed = 0;
            for (path, value) in list {
                let edit = Edit { path, value };
                let shown = format!("{name}: {}={}", edit.path, edit.value);
                let by = by_sections(&v, &[&edit]);
                match whole_document(&v, &[&edit]) {
                    Ok(whole) => {
                        assert_eq!(by.as_ref(), Some(&whole), "{shown}");
                        agreed += 1;
                    }
                    Err(_) => assert!(by.is_none(), "{shown}: the whole document refuses it"),
                }
            }
            assert!(agreed > 100, "{name}: {agreed} edits read back");
        }
    }
}
