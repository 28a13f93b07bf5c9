//! CSV reader: good files and each bad-input error, which must name file, row, column or option.

use std::path::PathBuf;

use ridelab_comfort::csv_input::{read_csv, CsvError, ReadOptions, TimeBase};

fn with(time: TimeBase) -> ReadOptions {
    ReadOptions { time, ..Default::default() }
}

fn write(name: &str, text: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("ridelab-comfort-csv-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

#[test]
fn time_column_gives_the_sample_rate() {
    let p = write("good.csv", "time,az,ax\n0.0,1,2\n0.002,3,4\n0.004,5,6\n0.006,7,8\n");
    let s = read_csv(&p, &with(TimeBase::Auto)).unwrap();
    assert!((s.sample_rate_hz - 500.0).abs() < 1e-9);
    assert_eq!(s.names, ["az", "ax"]);
    assert_eq!(s.channel("ax").unwrap(), &[2.0, 4.0, 6.0, 8.0]);
}

#[test]
fn stated_sample_rate_without_time_column() {
    let p = write("rate.csv", "az\n1\n2\n3\n");
    let s = read_csv(&p, &with(TimeBase::SampleRate(256.0))).unwrap();
    assert_eq!((s.sample_rate_hz, s.channels[0].len()), (256.0, 3));
    let e = read_csv(&p, &with(TimeBase::Auto)).unwrap_err();
    assert!(matches!(e, CsvError::NoTimeBase { .. }));
    assert!(e.to_string().contains("rate.csv") && e.to_string().contains("--sample-rate"), "{e}");
    let e = read_csv(&p, &with(TimeBase::SampleRate(-1.0))).unwrap_err();
    assert!(e.to_string().contains("--sample-rate"), "{e}");
}

#[test]
fn empty_file() {
    let p = write("empty.csv", "");
    let e = read_csv(&p, &with(TimeBase::Auto)).unwrap_err();
    assert!(matches!(e, CsvError::Empty { .. }) && e.to_string().contains("empty.csv"), "{e}");
    let p = write("header_only.csv", "t,az\n");
    assert!(matches!(read_csv(&p, &with(TimeBase::Auto)).unwrap_err(), CsvError::Empty { .. }));
}

#[test]
fn ragged_row_names_the_row() {
    let p = write("ragged.csv", "t,az\n0,1\n0.01,2,3\n");
    let e = read_csv(&p, &with(TimeBase::Auto)).unwrap_err();
    assert!(matches!(e, CsvError::Ragged { row: 3, expected: 2, found: 3, .. }), "{e:?}");
    assert!(e.to_string().contains("ragged.csv: row 3"), "{e}");
}

#[test]
fn non_numeric_cell_names_row_and_column() {
    let p = write("text.csv", "t,az\n0,1\n0.01,abc\n");
    let e = read_csv(&p, &with(TimeBase::Auto)).unwrap_err();
    assert!(e.to_string().contains("text.csv: row 3, column `az`: `abc`"), "{e}");
}

#[test]
fn non_monotonic_and_irregular_time() {
    let p = write("back.csv", "t,az\n0,1\n0.01,2\n0.005,3\n");
    let e = read_csv(&p, &with(TimeBase::Auto)).unwrap_err();
    assert!(matches!(e, CsvError::NonMonotonicTime { row: 4, .. }), "{e:?}");
    assert!(e.to_string().contains("back.csv: row 4, column `t`"));
    let p = write("jitter.csv", "t,az\n0,1\n0.01,2\n0.02,3\n0.035,4\n0.04,5\n");
    let e = read_csv(&p, &with(TimeBase::Auto)).unwrap_err();
    assert!(matches!(e, CsvError::IrregularTime { row: 5, .. }), "{e:?}");
    assert!(e.to_string().contains("irregular"));
}

#[test]
fn named_time_column_must_exist() {
    let p = write("named.csv", "t,az\n0,1\n0.01,2\n");
    let e = read_csv(&p, &with(TimeBase::Column("seconds".into()))).unwrap_err();
    assert!(e.to_string().contains("`seconds`"), "{e}");
}
