//! A measured file's reading options as a request or a command line gives
//! them, in text ([`ReadFields`]), and their one conversion to the
//! reader's [`ReadOptions`] with its checks ([`ReadFieldError`]).
//!
//! Every caller (the CLI's reading options, an exposure day's measured
//! operation, a fit's measured record) holds these fields and calls
//! [`ReadFields::options`]; each spells the fields in its messages as its
//! user wrote them (`--delimiter`, `operation[2].delimiter`,
//! `measured_read.delimiter`, ...) from the error's variant.

use super::{accel_unit_factor, parse_decimal, parse_delimiter, Decimal, ReadOptions, TimeBase};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// The reading options detection cannot know, as text; each None or
/// empty is detected. The sample rate is not among them: each caller
/// states it in its own place and hands it to [`ReadFields::options`].
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ReadFields {
    /// Name of the time column, if the reader does not recognise it (its
    /// unit, s or ms, from the header; default s).
    #[serde(default)]
    pub time_column: Option<String>,
    /// The delimiter: `,`, `;` or `tab`.
    #[serde(default)]
    pub delimiter: Option<String>,
    /// The decimal mark: `point` or `comma`.
    #[serde(default)]
    pub decimal: Option<String>,
    /// Lines skipped before the reader looks for the header (a count, no unit).
    #[serde(default)]
    pub skip_rows: usize,
    /// A channel's unit by its name, where the file does not state it or
    /// states it wrongly: `m/s^2`, `g` (9.80665 m/s^2), `mm/s^2`, `cm/s^2`,
    /// `rad/s^2`.
    #[serde(default)]
    pub units: BTreeMap<String, String>,
}

/// Why [`ReadFields`] do not make reading options; each variant is one
/// field's fault.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ReadFieldError {
    /// A time column named where a sample rate is stated too.
    #[error("the time column `{time_column}` and a stated sample rate exclude each other")]
    TimeColumnAndRate {
        /// The time column named.
        time_column: String,
    },
    /// The delimiter is not one the reader knows.
    #[error("{reason}")]
    Delimiter {
        /// The text given.
        text: String,
        /// What is accepted ([`parse_delimiter`]'s message).
        reason: String,
    },
    /// The decimal mark is not one the reader knows.
    #[error("{reason}")]
    Decimal {
        /// The text given.
        text: String,
        /// What is accepted ([`parse_decimal`]'s message).
        reason: String,
    },
    /// The decimal comma with the delimiter `,`.
    #[error("the decimal comma and the delimiter `,` exclude each other")]
    CommaWithCommaDelimiter,
    /// A unit for a column that is not one of the channels read.
    #[error("`{name}` is not a channel read")]
    UnitNotAChannel {
        /// The column named.
        name: String,
    },
    /// A unit the reader does not know.
    #[error("unit `{unit}` of `{name}` is not one of m/s^2, g, mm/s^2, cm/s^2, rad/s^2")]
    UnknownUnit {
        /// The column named.
        name: String,
        /// The unit given.
        unit: String,
    },
}

impl ReadFields {
    /// Nothing given (every field detected).
    pub fn is_default(&self) -> bool {
        *self == Self::default()
    }

    /// The reader's options at a stated sample rate `sample_rate_hz` (None:
    /// from the time column) for the channels `channels` (None: every
    /// column but time), checked in this order: the time base, the
    /// delimiter, the decimal mark, the two together, then each unit by
    /// its column's name (the column one of `channels`, where they are
    /// given, then the unit known). The units are trimmed of spaces.
    pub fn options(
        &self,
        sample_rate_hz: Option<f64>,
        channels: Option<Vec<String>>,
    ) -> Result<ReadOptions, ReadFieldError> {
        let time = match (&self.time_column, sample_rate_hz) {
            (Some(c), Some(_)) => return Err(ReadFieldError::TimeColumnAndRate { time_column: c.clone() }),
            (Some(c), None) => TimeBase::Column(c.clone()),
            (None, Some(fs)) => TimeBase::SampleRate(fs),
            (None, None) => TimeBase::Auto,
        };
        let delimiter = match &self.delimiter {
            Some(d) => Some(
                parse_delimiter(d).map_err(|reason| ReadFieldError::Delimiter { text: d.clone(), reason })?,
            ),
            None => None,
        };
        let decimal = match &self.decimal {
            Some(d) => {
                Some(parse_decimal(d).map_err(|reason| ReadFieldError::Decimal { text: d.clone(), reason })?)
            }
            None => None,
        };
        if decimal == Some(Decimal::Comma) && delimiter == Some(b',') {
            return Err(ReadFieldError::CommaWithCommaDelimiter);
        }
        let mut units = BTreeMap::new();
        for (name, unit) in &self.units {
            if channels.as_ref().is_some_and(|c| !c.contains(name)) {
                return Err(ReadFieldError::UnitNotAChannel { name: name.clone() });
            }
            if accel_unit_factor(unit).is_none() {
                return Err(ReadFieldError::UnknownUnit { name: name.clone(), unit: unit.clone() });
            }
            units.insert(name.clone(), unit.trim().to_string());
        }
        Ok(ReadOptions {
            time,
            ignore_time_column: false,
            delimiter,
            decimal,
            skip_rows: self.skip_rows,
            units,
            channels,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn fields(delimiter: Option<&str>, decimal: Option<&str>, units: &[(&str, &str)]) -> ReadFields {
        ReadFields {
            delimiter: delimiter.map(String::from),
            decimal: decimal.map(String::from),
            units: units.iter().map(|(n, u)| (n.to_string(), u.to_string())).collect(),
            ..Default::default()
        }
    }

    #[test]
    fn the_fields_become_the_readers_options() {
        let mut f = fields(Some(";"), Some("comma"), &[("az", " g ")]);
        f.time_column = Some("Zeit".into());
        f.skip_rows = 3;
        let o = f.options(None, Some(vec!["az".into()])).unwrap();
        assert_eq!(o.time, TimeBase::Column("Zeit".into()));
        assert_eq!((o.delimiter, o.decimal, o.skip_rows), (Some(b';'), Some(Decimal::Comma), 3));
        assert_eq!(o.units, BTreeMap::from([("az".to_string(), "g".to_string())]));
        assert_eq!(o.channels, Some(vec!["az".to_string()]));
        assert!(!o.ignore_time_column);
        let o = ReadFields::default().options(Some(200.0), None).unwrap();
        assert_eq!(o, ReadOptions { time: TimeBase::SampleRate(200.0), ..Default::default() });
        assert!(ReadFields::default().is_default() && !f.is_default());
    }

    /// The JSON a request (fit's `measured_read`, Python's keyword
    /// argument) carries: the field names as declared, an unknown key refused.
    #[test]
    fn the_fields_read_from_a_requests_json() {
        let json = r#"{"time_column": "Zeit", "delimiter": ";", "decimal": "comma", "skip_rows": 2, "units": {"az": "g"}}"#;
        let f: ReadFields = serde_json::from_str(json).unwrap();
        assert_eq!(f.time_column.as_deref(), Some("Zeit"));
        assert_eq!(
            (f.delimiter.as_deref(), f.decimal.as_deref(), f.skip_rows),
            (Some(";"), Some("comma"), 2)
        );
        assert_eq!(f.units["az"], "g");
        assert_eq!(serde_json::from_str::<ReadFields>("{}").unwrap(), ReadFields::default());
        let e = serde_json::from_str::<ReadFields>(r#"{"delimeter": ";"}"#).unwrap_err().to_string();
        assert!(e.contains("unknown field `delimeter`"), "{e}");
    }

    #[test]
    fn each_bad_field_is_its_own_error() {
        let e = |f: ReadFields, fs: Option<f64>| f.options(fs, Some(vec!["az".into()])).unwrap_err();
        let timed = ReadFields { time_column: Some("t".into()), ..Default::default() };
        assert_eq!(e(timed, Some(100.0)), ReadFieldError::TimeColumnAndRate { time_column: "t".into() });
        assert_eq!(
            e(fields(Some(":"), None, &[]), None),
            ReadFieldError::Delimiter { text: ":".into(), reason: "`:` is not `,`, `;` or `tab`".into() }
        );
        assert_eq!(
            e(fields(None, Some("dot"), &[]), None),
            ReadFieldError::Decimal {
                text: "dot".into(),
                reason: "`dot` is neither `point` nor `comma`".into()
            }
        );
        assert_eq!(e(fields(Some(","), Some("comma"), &[]), None), ReadFieldError::CommaWithCommaDelimiter);
        assert_eq!(
            e(fields(None, None, &[("ax", "furlong")]), None),
            ReadFieldError::UnitNotAChannel { name: "ax".into() }
        );
        assert_eq!(
            e(fields(None, None, &[("az", "furlong")]), None),
            ReadFieldError::UnknownUnit { name: "az".into(), unit: "furlong".into() }
        );
        // Without channels any column may be given a unit.
        assert!(fields(None, None, &[("ax", "g")]).options(None, None).is_ok());
    }
}
