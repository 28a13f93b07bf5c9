//! Built-in studies, shipped as study files (`crates/ridelab-study/studies/`)
//! and exportable (`ridelab study --builtin NAME --export`).

/// Name -> the study file's text.
pub const BUILTIN: &[(&str, &str)] = &[
    ("jiao2020-hpi-damping", include_str!("../../studies/jiao2020-hpi-damping.toml")),
    ("jiao2020-reproduction", include_str!("../../studies/jiao2020-reproduction.toml")),
];

/// The study file of a built-in study.
pub fn by_name(name: &str) -> Option<&'static str> {
    BUILTIN.iter().find(|(n, _)| *n == name).map(|(_, t)| *t)
}

/// The built-in studies' names.
pub fn names() -> Vec<&'static str> {
    BUILTIN.iter().map(|(n, _)| *n).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every built-in study reads and passes its checks against its vehicle.
    #[test]
    fn every_builtin_study_is_valid() {
        for (name, text) in BUILTIN {
            let file =
                crate::design::spec::StudyFile::from_toml_str(text, std::path::Path::new(name)).unwrap();
            crate::design::Study::new(file, name).unwrap_or_else(|e| panic!("{name}: {e}"));
        }
    }
}
