//! The bad-input catalogue (issue 8, item 6): every class of bad input we
//! know of for each command, with the exact error line the user sees and the
//! exit code (0 success, 1 runtime error, 2 usage or input error).
//!
//! Table-driven: each case runs the binary in a scratch copy of
//! `tests/data/bad-input/` (so file names in messages are the short names
//! there) and asserts the exit code, that stderr starts with `error: ` +
//! `line` exactly (for clap's "required arguments" errors, the first two
//! lines), and that nothing panicked. `docs/bad-input.md` lists the same
//! cases. Inputs already tested in `cli_run.rs`, `cli_compare.rs` and
//! `cli_modes_frf.rs` (with message fragments) are not repeated; where a
//! class is shared, the case here uses another file or option.

use std::path::{Path, PathBuf};
use std::process::Command;

/// One catalogue case.
struct Case {
    /// What it catches.
    name: &'static str,
    /// Arguments after `ridelab`.
    args: &'static [&'static str],
    /// Expected exit code.
    code: i32,
    /// Expected message: stderr starts with `error: ` and this.
    line: &'static str,
}

#[rustfmt::skip]
const CASES: &[Case] = &[
    Case { name: "vehicle_missing", args: &["simulate", "--vehicle", "nope.toml", "--duration", "0.2", "--settle", "0.1", "--sample-rate", "256"], code: 2, line: "nope.toml: cannot read vehicle file: No such file or directory (os error 2)" },
    Case { name: "vehicle_directory", args: &["simulate", "--vehicle", ".", "--duration", "0.2", "--settle", "0.1", "--sample-rate", "256"], code: 2, line: ".: cannot read vehicle file: Is a directory (os error 21)" },
    Case { name: "vehicle_endless_file", args: &["simulate", "--vehicle", "/dev/zero", "--duration", "0.2", "--settle", "0.1", "--sample-rate", "256"], code: 2, line: "/dev/zero: cannot read vehicle file: larger than 16 MiB; a vehicle file is a few kB of TOML" },
    Case { name: "vehicle_empty", args: &["simulate", "--vehicle", "empty.toml", "--duration", "0.2", "--settle", "0.1", "--sample-rate", "256"], code: 2, line: "empty.toml: line 1, column 1: missing field `vehicle`" },
    Case { name: "vehicle_binary_garbage", args: &["simulate", "--vehicle", "garbage.toml", "--duration", "0.2", "--settle", "0.1", "--sample-rate", "256"], code: 2, line: "garbage.toml: cannot read vehicle file: not UTF-8 text (invalid byte at offset 0)" },
    Case { name: "vehicle_malformed_toml", args: &["simulate", "--vehicle", "malformed.toml", "--duration", "0.2", "--settle", "0.1", "--sample-rate", "256"], code: 2, line: "malformed.toml: line 10, column 7: unclosed array table, expected `]]`" },
    Case { name: "vehicle_unknown_key", args: &["simulate", "--vehicle", "unknown_key.toml", "--duration", "0.2", "--settle", "0.1", "--sample-rate", "256"], code: 2, line: "unknown_key.toml: line 13, column 1: unknown field `mass_lb`, expected one of `name`, `mass_kg`, `pitch_inertia_kg_m2`, `roll_inertia_kg_m2`, `dofs`, `source`" },
    Case { name: "vehicle_wrong_type", args: &["simulate", "--vehicle", "wrong_type.toml", "--duration", "0.2", "--settle", "0.1", "--sample-rate", "256"], code: 2, line: r#"wrong_type.toml: line 7, column 11: invalid type: string "heavy", expected f64"# },
    Case { name: "vehicle_missing_field", args: &["simulate", "--vehicle", "missing_field.toml", "--duration", "0.2", "--settle", "0.1", "--sample-rate", "256"], code: 2, line: "missing_field.toml: line 10, column 1: missing field `mass_kg`" },
    Case { name: "vehicle_zero_mass", args: &["simulate", "--vehicle", "zero_mass.toml", "--duration", "0.2", "--settle", "0.1", "--sample-rate", "256"], code: 2, line: "zero_mass.toml: body[1] `wheel`.mass_kg: mass must be finite and > 0, got 0" },
    Case { name: "vehicle_nan_stiffness", args: &["simulate", "--vehicle", "nan_stiffness.toml", "--duration", "0.2", "--settle", "0.1", "--sample-rate", "256"], code: 2, line: "nan_stiffness.toml: connection[0] `suspension`.element: `stiffness_n_per_m` must be finite and >= 0, got NaN" },
    Case { name: "vehicle_inf_damping", args: &["simulate", "--vehicle", "inf_damping.toml", "--duration", "0.2", "--settle", "0.1", "--sample-rate", "256"], code: 2, line: "inf_damping.toml: connection[0] `suspension`.element: `damping_n_s_per_m` must be finite and >= 0, got inf" },
    Case { name: "vehicle_negative_stiffness", args: &["simulate", "--vehicle", "negative_stiffness.toml", "--duration", "0.2", "--settle", "0.1", "--sample-rate", "256"], code: 2, line: "negative_stiffness.toml: connection[1] `tyre`.element: `stiffness_n_per_m` must be finite and >= 0, got -160000" },
    Case { name: "vehicle_unknown_body", args: &["simulate", "--vehicle", "unknown_body.toml", "--duration", "0.2", "--settle", "0.1", "--sample-rate", "256"], code: 2, line: "unknown_body.toml: connection[0] `suspension`.lower: no body named `wheels`" },
    Case { name: "vehicle_unknown_element_kind", args: &["simulate", "--vehicle", "unknown_kind.toml", "--duration", "0.2", "--settle", "0.1", "--sample-rate", "256"], code: 2, line: "unknown_kind.toml: line 19, column 20: unknown variant `maxwell`, expected one of `kelvin_voigt`, `torsional_kelvin_voigt`, `hydro_pneumatic`, `hydraulic_mount`, `elastoplastic_soil`, `bekker_tyre`, `suspension_seat`" },
    Case { name: "vehicle_unknown_response_dof", args: &["simulate", "--vehicle", "unknown_dof.toml", "--duration", "0.2", "--settle", "0.1", "--sample-rate", "256"], code: 2, line: "unknown_dof.toml: response[0].dof: no DOF named `z_seat`" },
    Case { name: "vehicle_duplicate_body", args: &["simulate", "--vehicle", "duplicate_body.toml", "--duration", "0.2", "--settle", "0.1", "--sample-rate", "256"], code: 2, line: "duplicate_body.toml: body[1] `sprung`.name: duplicate body name" },
    Case { name: "vehicle_terrain_at_upper_end", args: &["simulate", "--vehicle", "track_upper.toml", "--duration", "0.2", "--settle", "0.1", "--sample-rate", "256"], code: 2, line: "track_upper.toml: connection[1] `tyre`.upper: the upper end must be a body; put the terrain at the lower end" },
    Case { name: "variant_unknown_connection", args: &["simulate", "--vehicle", "variant_unknown_connection.toml", "--duration", "0.2", "--settle", "0.1", "--sample-rate", "256"], code: 2, line: "variant_unknown_connection.toml: mounts.variants.hydraulic.elements: no connection named `strut`" },
    Case { name: "variant_bad_element", args: &["simulate", "--vehicle", "variant_bad_element.toml", "--mount", "hydraulic", "--duration", "0.2", "--settle", "0.1", "--sample-rate", "256"], code: 2, line: r#"variant_bad_element.toml: mounts.variants.hydraulic.elements."suspension".element: `orifice_damping_n_s2_per_m2` must be finite and >= 0, got -200"# },
    Case { name: "variant_repeats_default", args: &["simulate", "--vehicle", "variant_repeats_default.toml", "--duration", "0.2", "--settle", "0.1", "--sample-rate", "256"], code: 2, line: "variant_repeats_default.toml: mounts.variants.passive: a variant may not repeat the default's name" },
    Case { name: "vehicle_unknown_mount", args: &["simulate", "--vehicle", "car.toml", "--mount", "hpi", "--duration", "0.2", "--settle", "0.1", "--sample-rate", "256"], code: 2, line: "car.toml: unknown mount kind `hpi`; this vehicle has: passive, hydraulic" },
    Case { name: "vehicle_no_equilibrium_simulate", args: &["simulate", "--vehicle", "free_body.toml", "--duration", "0.2", "--settle", "0.1", "--sample-rate", "256"], code: 1, line: "static equilibrium impossible: the stiffness is singular (no support for `z_s` of body `sprung`, `z_u` of body `wheel`)" },
    Case { name: "vehicle_no_equilibrium_modes", args: &["modes", "--vehicle", "free_body.toml"], code: 1, line: "static equilibrium: static equilibrium impossible: the stiffness is singular (no support for `z_s` of body `sprung`, `z_u` of body `wheel`)" },
    Case { name: "vehicle_no_eccentric", args: &["simulate", "--vehicle", "car.toml", "--drum-frequency", "30", "--duration", "0.2", "--settle", "0.1", "--sample-rate", "256"], code: 2, line: "--drum-frequency/--eccentric-moment: this vehicle has no rotating eccentric load" },
    Case { name: "preset_and_vehicle", args: &["simulate", "--preset", "jiao2020", "--vehicle", "car.toml", "--duration", "0.2", "--settle", "0.1", "--sample-rate", "256"], code: 2, line: "the argument '--preset <PRESET>' cannot be used with '--vehicle <FILE>'" },
    Case { name: "terrain_csv_missing", args: &["simulate", "--terrain-csv", "nope.csv", "--duration", "0.2", "--settle", "0.1", "--sample-rate", "256"], code: 2, line: "--terrain-csv nope.csv: nope.csv: cannot read or write terrain profile: No such file or directory (os error 2)" },
    Case { name: "terrain_csv_endless_file", args: &["simulate", "--terrain-csv", "/dev/zero", "--duration", "0.2", "--settle", "0.1", "--sample-rate", "256"], code: 2, line: "--terrain-csv /dev/zero: /dev/zero: cannot read or write terrain profile: not a regular file (a profile is read from a CSV file on disk)" },
    Case { name: "terrain_csv_units_header", args: &["simulate", "--terrain-csv", "terrain_units.csv", "--duration", "0.2", "--settle", "0.1", "--sample-rate", "256"], code: 2, line: "--terrain-csv terrain_units.csv: terrain_units.csv: header must be `x_m,left_m,right_m` (distance and elevations in metres), found `x_mm,left_mm,right_mm`" },
    Case { name: "terrain_csv_column_count", args: &["simulate", "--terrain-csv", "terrain_columns.csv", "--duration", "0.2", "--settle", "0.1", "--sample-rate", "256"], code: 2, line: "--terrain-csv terrain_columns.csv: terrain_columns.csv: line 3: expected 3 columns, found 2" },
    Case { name: "terrain_csv_non_numeric", args: &["simulate", "--terrain-csv", "terrain_text.csv", "--duration", "0.2", "--settle", "0.1", "--sample-rate", "256"], code: 2, line: "--terrain-csv terrain_text.csv: terrain_text.csv: line 3, column `right_m`: `abc` is not a number" },
    Case { name: "terrain_csv_infinite", args: &["simulate", "--terrain-csv", "terrain_inf.csv", "--duration", "0.2", "--settle", "0.1", "--sample-rate", "256"], code: 2, line: "--terrain-csv terrain_inf.csv: terrain_inf.csv: line 3, column `right_m`: value `inf` is not finite" },
    Case { name: "terrain_csv_decreasing_x", args: &["simulate", "--terrain-csv", "terrain_decreasing.csv", "--duration", "0.2", "--settle", "0.1", "--sample-rate", "256"], code: 2, line: "--terrain-csv terrain_decreasing.csv: terrain_decreasing.csv: line 4, column `x_m`: x must increase strictly, but 1 follows 2" },
    Case { name: "terrain_csv_empty", args: &["simulate", "--terrain-csv", "terrain_empty.csv", "--duration", "0.2", "--settle", "0.1", "--sample-rate", "256"], code: 2, line: "--terrain-csv terrain_empty.csv: terrain_empty.csv: file is empty: expected the header `x_m,left_m,right_m` and at least 2 data rows" },
    Case { name: "terrain_csv_header_only", args: &["simulate", "--terrain-csv", "terrain_header_only.csv", "--duration", "0.2", "--settle", "0.1", "--sample-rate", "256"], code: 2, line: "--terrain-csv terrain_header_only.csv: terrain_header_only.csv: a profile needs at least 2 data rows, found 0" },
    Case { name: "terrain_csv_binary_garbage", args: &["simulate", "--terrain-csv", "terrain_garbage.csv", "--duration", "0.2", "--settle", "0.1", "--sample-rate", "256"], code: 2, line: r"--terrain-csv terrain_garbage.csv: terrain_garbage.csv: header must be `x_m,left_m,right_m` (distance and elevations in metres), found `\0\u{1}\u{2}\u{3}\u{4}\u{5}\u{6}\u{7}\u{8}`" },
    Case { name: "terrain_csv_too_short_compare", args: &["compare", "--mounts", "tri", "--terrain-csv", "terrain_short.csv", "--duration", "0.2", "--settle", "0.1", "--sample-rate", "256"], code: 2, line: "--terrain-csv terrain_short.csv: terrain profile covers x = 0.000 .. 1.000 m but the run needs x = 0.000 .. 3.026 m; supply a longer profile or shorten the run" },
    Case { name: "terrain_csv_with_terrain", args: &["simulate", "--terrain-csv", "terrain_short.csv", "--terrain", "flat", "--duration", "0.2", "--settle", "0.1", "--sample-rate", "256"], code: 2, line: "the argument '--terrain-csv <FILE>' cannot be used with '--terrain <SPEC>'" },
    Case { name: "terrain_csv_spectral", args: &["simulate", "--method", "spectral", "--terrain-csv", "terrain_short.csv"], code: 2, line: "--method spectral needs a terrain PSD (--terrain ...), not --terrain-csv" },
    Case { name: "unknown_option", args: &["simulate", "--bogus", "--duration", "0.2", "--settle", "0.1", "--sample-rate", "256"], code: 2, line: "unexpected argument '--bogus' found" },
    Case { name: "missing_value", args: &["simulate", "--duration"], code: 2, line: "a value is required for '--duration <S>' but none was supplied" },
    Case { name: "non_numeric_duration", args: &["simulate", "--duration", "ten"], code: 2, line: "invalid value 'ten' for '--duration <S>': invalid float literal" },
    Case { name: "nan_duration", args: &["simulate", "--duration", "nan", "--settle", "0"], code: 2, line: "--duration: must be a finite number of seconds > 0, got NaN" },
    Case { name: "zero_sample_rate", args: &["simulate", "--duration", "1", "--settle", "0.5", "--sample-rate", "0"], code: 2, line: "--sample-rate: must be a finite number of Hz > 0, got 0" },
    Case { name: "negative_speed", args: &["simulate", "--speed", "-1", "--duration", "0.2", "--settle", "0.1", "--sample-rate", "256"], code: 2, line: "--speed: must be a finite number of m/s >= 0, got -1" },
    Case { name: "inf_speed", args: &["simulate", "--speed", "inf", "--duration", "0.2", "--settle", "0.1", "--sample-rate", "256"], code: 2, line: "--speed: must be a finite number of m/s >= 0, got inf" },
    Case { name: "negative_settle", args: &["simulate", "--duration", "1", "--settle", "-1"], code: 2, line: "--settle: must be >= 0 and below --duration (1 s), got -1 s" },
    Case { name: "negative_drum_frequency", args: &["simulate", "--drum-frequency", "-35", "--duration", "0.2", "--settle", "0.1", "--sample-rate", "256"], code: 2, line: "--drum-frequency: must be finite and >= 0, got -35" },
    Case { name: "unknown_method", args: &["simulate", "--method", "fast", "--duration", "0.2", "--settle", "0.1", "--sample-rate", "256"], code: 2, line: "invalid value 'fast' for '--method <METHOD>'" },
    Case { name: "velocity_rms_without_spectral", args: &["simulate", "--velocity-rms", "0.1", "--duration", "0.2", "--settle", "0.1", "--sample-rate", "256"], code: 2, line: "--velocity-rms: only used with --method spectral" },
    Case { name: "spectral_with_out", args: &["simulate", "--method", "spectral", "--out", "o"], code: 2, line: "--method spectral writes no time series; drop --out" },
    Case { name: "terrain_unknown_kind", args: &["simulate", "--terrain", "bumpy", "--duration", "0.2", "--settle", "0.1", "--sample-rate", "256"], code: 2, line: "--terrain: cannot read `bumpy`; expected `flat`, `iso8608:CLASS` (CLASS = A..H) or `psd:gd=G_D_N0_M3,w=WAVINESS`" },
    Case { name: "terrain_psd_missing_w", args: &["simulate", "--terrain", "psd:gd=1e-4", "--duration", "0.2", "--settle", "0.1", "--sample-rate", "256"], code: 2, line: "--terrain: `psd:gd=1e-4` needs both gd= and w=; expected `flat`, `iso8608:CLASS` (CLASS = A..H) or `psd:gd=G_D_N0_M3,w=WAVINESS`" },
    Case { name: "terrain_band_reversed", args: &["simulate", "--terrain-band", "5,1", "--duration", "0.2", "--settle", "0.1", "--sample-rate", "256"], code: 2, line: "--terrain-band: n_min = 5 cycle/m must be less than n_max = 1 cycle/m" },
    Case { name: "terrain_band_syntax", args: &["simulate", "--terrain-band", "0.1", "--duration", "0.2", "--settle", "0.1", "--sample-rate", "256"], code: 2, line: "--terrain-band: `0.1` must be N_MIN,N_MAX in cycles/m, e.g. 0.01,10" },
    Case { name: "seed_negative", args: &["simulate", "--seed", "-1", "--duration", "0.2", "--settle", "0.1", "--sample-rate", "256"], code: 2, line: "invalid value '-1' for '--seed <N>': `-1` is not a seed: expected an integer 0 ..= 18446744073709551615" },
    Case { name: "seed_not_integer", args: &["simulate", "--seed", "1.5", "--duration", "0.2", "--settle", "0.1", "--sample-rate", "256"], code: 2, line: "invalid value '1.5' for '--seed <N>': `1.5` is not a seed: expected an integer 0 ..= 18446744073709551615" },
    Case { name: "seed_too_large", args: &["simulate", "--seed", "18446744073709551616", "--duration", "0.2", "--settle", "0.1", "--sample-rate", "256"], code: 2, line: "invalid value '18446744073709551616' for '--seed <N>': `18446744073709551616` is not a seed: expected an integer 0 ..= 18446744073709551615" },
    Case { name: "track_width_without_isotropic", args: &["simulate", "--track-width", "1.9", "--duration", "0.2", "--settle", "0.1", "--sample-rate", "256"], code: 2, line: "--track-width: only used with --track-coherence isotropic" },
    Case { name: "unknown_track_coherence", args: &["simulate", "--track-coherence", "random", "--duration", "0.2", "--settle", "0.1", "--sample-rate", "256"], code: 2, line: "--track-coherence: unknown coherence `random`; expected independent, identical or isotropic" },
    Case { name: "roughness_scale_negative", args: &["simulate", "--roughness-scale", "-1", "--duration", "0.2", "--settle", "0.1", "--sample-rate", "256"], code: 2, line: "--roughness-scale: must be a finite number >= 0, got -1" },
    Case { name: "terrain_spacing_zero", args: &["simulate", "--terrain-spacing", "0", "--duration", "0.2", "--settle", "0.1", "--sample-rate", "256"], code: 2, line: "terrain spacing (--terrain-spacing / spacing_m): must be a positive number of metres, got 0" },
    Case { name: "rtol_zero", args: &["simulate", "--rtol", "0", "--duration", "0.2", "--settle", "0.1", "--sample-rate", "256"], code: 2, line: "--rtol: must be a finite number > 0, got 0" },
    Case { name: "rtol_negative", args: &["simulate", "--rtol", "-1", "--duration", "0.2", "--settle", "0.1", "--sample-rate", "256"], code: 2, line: "--rtol: must be a finite number > 0, got -1" },
    Case { name: "refine_levels_too_many", args: &["simulate", "--refine-levels", "21", "--duration", "0.2", "--settle", "0.1", "--sample-rate", "256"], code: 2, line: "--refine-levels: must be at most 20 (a step halved 20 times), got 21" },
    Case { name: "refine_levels_not_an_integer", args: &["simulate", "--refine-levels", "1.5", "--duration", "0.2", "--settle", "0.1", "--sample-rate", "256"], code: 2, line: "invalid value '1.5' for '--refine-levels <LEVELS>': invalid digit found in string" },
    Case { name: "out_unwritable_simulate", args: &["simulate", "--out", "car.toml/run", "--duration", "0.2", "--settle", "0.1", "--sample-rate", "256"], code: 1, line: "--out car.toml/run: cannot create directory: Not a directory (os error 20)" },
    Case { name: "compare_out_unwritable", args: &["compare", "--vehicle", "car.toml", "--out", "car.toml/cmp", "--duration", "0.2", "--settle", "0.1", "--sample-rate", "256"], code: 1, line: "--out car.toml/cmp: cannot create directory: Not a directory (os error 20)" },
    Case { name: "compare_seeds_negative", args: &["compare", "--seeds", "-1", "--duration", "0.2", "--settle", "0.1", "--sample-rate", "256"], code: 2, line: "invalid value '-1' for '--seeds <N>': invalid digit found in string" },
    Case { name: "compare_calibrate_unknown_response", args: &["compare", "--mounts", "tri", "--calibrate", "nope.weighted_rms=1", "--duration", "0.2", "--settle", "0.1", "--sample-rate", "256"], code: 1, line: "--calibrate: calibration run at roughness scale 0: no response `nope`" },
    Case { name: "evaluate_missing_file", args: &["evaluate", "nope.csv", "--channel", "az=seat:z"], code: 2, line: "nope.csv: No such file or directory (os error 2)" },
    Case { name: "evaluate_directory", args: &["evaluate", ".", "--channel", "az=seat:z"], code: 2, line: ".: not a regular file (signals are read from a CSV file on disk)" },
    Case { name: "evaluate_endless_file", args: &["evaluate", "/dev/zero", "--channel", "az=seat:z"], code: 2, line: "/dev/zero: not a regular file (signals are read from a CSV file on disk)" },
    Case { name: "evaluate_no_channel", args: &["evaluate", "signal.csv"], code: 2, line: "option --channel: map at least one column, e.g. --channel az=seat:z" },
    Case { name: "evaluate_channel_syntax", args: &["evaluate", "signal.csv", "--channel", "az"], code: 2, line: "option --channel: `az` is not NAME=LOCATION:AXIS (e.g. az=seat:z)" },
    Case { name: "evaluate_channel_location", args: &["evaluate", "signal.csv", "--channel", "az=roof:z"], code: 2, line: "option --channel `az=roof:z`: unknown location `roof` (expected one of seat, backrest, feet, floor, seat_base)" },
    Case { name: "evaluate_channel_axis", args: &["evaluate", "signal.csv", "--channel", "az=seat:q"], code: 2, line: "option --channel `az=seat:q`: unknown axis `q` (expected one of x, y, z, rx, ry, rz)" },
    Case { name: "evaluate_channel_not_in_file", args: &["evaluate", "signal.csv", "--channel", "ay=seat:y"], code: 2, line: "option --channel: column `ay` is not in signal.csv (columns: az)" },
    Case { name: "evaluate_unknown_weighting", args: &["evaluate", "signal.csv", "--channel", "az=seat:z", "--weighting", "az=Wz"], code: 2, line: "option --weighting `az=Wz`: unknown weighting `Wz` (expected one of Wk, Wd, Wf, Wc, We, Wj, Wb, Wm, band)" },
    Case { name: "evaluate_weighting_unknown_channel", args: &["evaluate", "signal.csv", "--channel", "az=seat:z", "--weighting", "ay=Wk"], code: 2, line: "option --weighting: `ay` is not a channel given with --channel" },
    Case { name: "evaluate_weighting_syntax", args: &["evaluate", "signal.csv", "--channel", "az=seat:z", "--weighting", "Wk"], code: 2, line: "option --weighting: `Wk` is not NAME=W (e.g. az=Wb)" },
    Case { name: "evaluate_unknown_realisation", args: &["evaluate", "signal.csv", "--channel", "az=seat:z", "--realisation", "fast"], code: 2, line: "option --realisation: `fast` is neither `exact` nor `iir`" },
    Case { name: "evaluate_zero_sample_rate", args: &["evaluate", "signal_no_time.csv", "--channel", "az=seat:z", "--sample-rate", "0"], code: 2, line: "option --sample-rate: must be positive and finite, got 0 Hz" },
    Case { name: "evaluate_time_column_and_rate", args: &["evaluate", "signal.csv", "--channel", "az=seat:z", "--sample-rate", "100", "--time-column", "t"], code: 2, line: "options --time-column and --sample-rate exclude each other" },
    Case { name: "evaluate_time_column_missing", args: &["evaluate", "signal.csv", "--channel", "az=seat:z", "--time-column", "time"], code: 2, line: "signal.csv: time column `time` not found in the header (columns: t, az)" },
    Case { name: "evaluate_exposure_zero", args: &["evaluate", "signal.csv", "--channel", "az=seat:z", "--exposure-hours", "0"], code: 2, line: "option --exposure-hours: must be in (0, 24] h, got 0" },
    Case { name: "evaluate_stats_start_past_end", args: &["evaluate", "signal.csv", "--channel", "az=seat:z", "--stats-start", "100"], code: 2, line: "signal.csv: channel `az`: no samples to evaluate (1000 samples at 1000 Hz end before stats_start_s = 100 s)" },
    Case { name: "evaluate_stats_start_negative", args: &["evaluate", "signal.csv", "--channel", "az=seat:z", "--stats-start", "-1"], code: 2, line: "signal.csv: channel `az`: option `stats_start_s`: must be finite and >= 0, got -1" },
    Case { name: "signal_empty", args: &["evaluate", "signal_empty.csv", "--channel", "az=seat:z"], code: 2, line: "signal_empty.csv: file is empty (need a header row and at least two data rows)" },
    Case { name: "signal_header_only", args: &["evaluate", "signal_header_only.csv", "--channel", "az=seat:z"], code: 2, line: "signal_header_only.csv: file is empty (need a header row and at least two data rows)" },
    Case { name: "signal_one_row", args: &["evaluate", "signal_one_row.csv", "--channel", "az=seat:z"], code: 2, line: "signal_one_row.csv: file is empty (need a header row and at least two data rows)" },
    Case { name: "signal_no_time_base", args: &["evaluate", "signal_no_time.csv", "--channel", "az=seat:z"], code: 2, line: "signal_no_time.csv: no time column (a header such as t, time, t_s, `time (s)`, `Time [s]` or `t [ms]`; columns: az, ay) and no sample rate given; name it with --time-column or give --sample-rate" },
    Case { name: "signal_ragged", args: &["evaluate", "signal_ragged.csv", "--channel", "az=seat:z"], code: 2, line: "signal_ragged.csv: row 3 has 3 cells, the header (row 1) has 2" },
    Case { name: "signal_non_numeric", args: &["evaluate", "signal_text.csv", "--channel", "az=seat:z"], code: 2, line: "signal_text.csv: row 3, column `az`: `high` is not a finite number" },
    Case { name: "signal_nan", args: &["evaluate", "signal_nan.csv", "--channel", "az=seat:z"], code: 2, line: "signal_nan.csv: row 3, column `az`: `nan` is not a finite number" },
    Case { name: "signal_time_decreasing", args: &["evaluate", "signal_time_back.csv", "--channel", "az=seat:z"], code: 2, line: "signal_time_back.csv: row 4, column `t`: time 0.005 s does not increase (previous 0.01 s)" },
    Case { name: "signal_time_irregular", args: &["evaluate", "signal_irregular.csv", "--channel", "az=seat:z"], code: 2, line: "signal_irregular.csv: row 5, column `t`: time step 0.03 s (from the row before) differs from the typical step 0.01 s by more than 1 % (a gap or irregular sampling)" },
    Case { name: "signal_only_time", args: &["evaluate", "signal_only_time.csv", "--channel", "az=seat:z"], code: 2, line: "signal_only_time.csv: no signal column besides time" },
    Case { name: "signal_control_characters", args: &["evaluate", "signal_escape.csv", "--channel", "az=seat:z"], code: 2, line: r"signal_escape.csv: row 2, column `az`: `\u{1b}[31mred` is not a finite number" },
    Case { name: "signal_binary_garbage", args: &["evaluate", "signal_garbage.csv", "--channel", "az=seat:z"], code: 2, line: "signal_garbage.csv: stream did not contain valid UTF-8" },
    Case { name: "evaluate_rate_contradicts_time", args: &["evaluate", "signal.csv", "--channel", "az=seat:z", "--sample-rate", "500"], code: 2, line: "signal.csv: --sample-rate 500 Hz contradicts the time column `t`, which says 1000.000000 Hz; drop --sample-rate, or add --ignore-time-column to use 500 Hz" },
    Case { name: "evaluate_unknown_unit_in_header", args: &["evaluate", "signal_bad_unit.csv", "--channel", "az=seat:z"], code: 2, line: "signal_bad_unit.csv: column `az`: unit `furlong/s^2` is not known (m/s^2, g, mm/s^2, cm/s^2, rad/s^2); state it with --unit az=UNIT" },
    Case { name: "evaluate_unknown_unit_option", args: &["evaluate", "signal.csv", "--channel", "az=seat:z", "--unit", "az=furlong"], code: 2, line: "option --unit `az=furlong`: unit `furlong` is not one of m/s^2, g, mm/s^2, cm/s^2, rad/s^2" },
    Case { name: "evaluate_bad_delimiter", args: &["evaluate", "signal.csv", "--channel", "az=seat:z", "--delimiter", ":"], code: 2, line: "option --delimiter: `:` is not `,`, `;` or `tab`" },
    Case { name: "evaluate_bad_decimal", args: &["evaluate", "signal.csv", "--channel", "az=seat:z", "--decimal", "dot"], code: 2, line: "option --decimal: `dot` is neither `point` nor `comma`" },
    Case { name: "evaluate_duplicate_place", args: &["evaluate", "signal3.csv", "--channel", "az=seat:z", "--channel", "ay=seat:z"], code: 2, line: "option --channel: `az` and `ay` are both mapped to seat:z; one channel per location and axis" },
    Case { name: "evaluate_iso2631_5_no_seat_z", args: &["evaluate", "signal.csv", "--channel", "az=floor:z", "--iso2631-5"], code: 2, line: "option --iso2631-5: map the seat's vertical channel, e.g. --channel az=seat:z" },
    Case { name: "evaluate_start_age_alone", args: &["evaluate", "signal.csv", "--channel", "az=seat:z", "--start-age", "30"], code: 2, line: "the following required arguments were not provided:\n  --iso2631-5" },
    Case { name: "evaluate_exposure_years_zero", args: &["evaluate", "signal.csv", "--channel", "az=seat:z", "--iso2631-5", "--exposure-years", "0"], code: 2, line: "option --exposure-years: must be at least 1" },
    Case { name: "evaluate_days_per_year", args: &["evaluate", "signal.csv", "--channel", "az=seat:z", "--iso2631-5", "--days-per-year", "400"], code: 2, line: "option --days-per-year: must be more than 0 and at most 366, got 400" },
    Case { name: "evaluate_start_age_negative", args: &["evaluate", "signal.csv", "--channel", "az=seat:z", "--iso2631-5", "--start-age", "-5"], code: 2, line: "option --start-age: must be a number of years >= 0, got -5" },
    Case { name: "evaluate_working_life_too_long", args: &["evaluate", "signal.csv", "--channel", "az=seat:z", "--iso2631-5", "--start-age", "90", "--exposure-years", "40"], code: 2, line: "options --start-age and --exposure-years: at age 130 the male ultimate strength of Annex C falls to the static stress 0.25 MPa" },
    Case { name: "evaluate_iso2631_5_rate", args: &["evaluate", "signal_no_time.csv", "--channel", "az=seat:z", "--weighting", "az=Wf", "--sample-rate", "100", "--iso2631-5"], code: 2, line: "signal_no_time.csv: channel `az`: sample rate 100 Hz is too low for ISO 2631-5 (0.01 Hz to 80 Hz): at least 204.8 Hz is needed" },
    Case { name: "exposure_iso2631_5_with_day", args: &["exposure", "--day", "day.toml", "--iso2631-5"], code: 2, line: "option --iso2631-5: works on measured files given with --operation (a day file's simulated operations keep no record)" },
    Case { name: "compaction_no_channel", args: &["compaction", "signal.csv"], code: 2, line: "the following required arguments were not provided:\n  --channel <NAME>" },
    Case { name: "compaction_bad_frequency", args: &["compaction", "signal.csv", "--channel", "az", "--frequency", "-3"], code: 2, line: "option --frequency: must be a positive number of Hz, got -3" },
    Case { name: "compaction_channel_not_in_file", args: &["compaction", "signal.csv", "--channel", "ax"], code: 2, line: "option --channel: column `ax` is not in signal.csv (columns: az)" },
    Case { name: "compaction_above_nyquist", args: &["compaction", "signal.csv", "--channel", "az", "--frequency", "600"], code: 2, line: "signal.csv: channel `az`: option `frequency`: 1800 Hz (3 f) is not below the Nyquist frequency 500 Hz: sample at more than 3600 Hz" },
    Case { name: "compaction_angle_without_masses", args: &["compaction", "signal.csv", "--channel", "az", "--eccentric-angle", "az"], code: 2, line: "the following required arguments were not provided:\n  --drum-mass <KG>\n  --eccentric-moment <KG_M>\n  --static-load <N>" },
    Case { name: "compaction_negative_drum_mass", args: &["compaction", "signal.csv", "--channel", "az", "--eccentric-angle", "az", "--drum-mass", "-1", "--eccentric-moment", "3", "--static-load", "1e5"], code: 2, line: "option --drum-mass: must be a positive number of kg, got -1" },
    Case { name: "compaction_angle_not_increasing", args: &["compaction", "signal.csv", "--channel", "az", "--eccentric-angle", "az", "--drum-mass", "3000", "--eccentric-moment", "3", "--static-load", "1e5", "--frequency", "30"], code: 2, line: "signal.csv: channels `az`, `az`: option `eccentric-angle`: does not increase over the record: give the angle in the sense of rotation, rad" },
    Case { name: "compaction_start_past_end", args: &["compaction", "signal.csv", "--channel", "az", "--stats-start", "5"], code: 2, line: "signal.csv: 1000 samples at 1000 Hz end before --stats-start 5 s" },
    Case { name: "simulate_soil_contact_without_soil", args: &["simulate", "--vehicle", "car.toml", "--soil-contact", "unilateral"], code: 2, line: "--soil-contact: this vehicle has no elastoplastic_soil element" },
    Case { name: "simulate_soil_contact_unknown", args: &["simulate", "--soil-contact", "sideways"], code: 2, line: "invalid value 'sideways' for '--soil-contact <bilateral|unilateral>'" },
    Case { name: "evaluate_psd_unwritable", args: &["evaluate", "signal.csv", "--channel", "az=seat:z", "--psd", "car.toml/psd.csv"], code: 1, line: "option --psd: writing car.toml/psd.csv: Not a directory (os error 20)" },
    Case { name: "seat_test_unknown_class", args: &["seat-test", "--class", "EM10"], code: 2, line: "option --class: no input spectral class `EM10`; the classes are EM1, EM2, EM3, EM4, EM5, EM6, EM7, EM8, EM9" },
    Case { name: "seat_test_unknown_seat", args: &["seat-test", "--seat", "comfy"], code: 2, line: "<preset jiao2020>: unknown seat `comfy`; this vehicle has: linear, suspension, tuned" },
    Case { name: "seat_test_no_seat_connection", args: &["seat-test", "--vehicle", "car.toml"], code: 2, line: "option --connection: name the seat's connection (--connection); this vehicle has: `suspension`, `tyre`" },
    Case { name: "seat_test_unknown_connection", args: &["seat-test", "--vehicle", "car.toml", "--connection", "tire"], code: 2, line: "option --connection: no connection named `tire`; this vehicle has: `suspension`, `tyre`" },
    Case { name: "seat_test_zero_runs", args: &["seat-test", "--runs", "0"], code: 2, line: "option --runs: must be 1 to 100, got 0" },
    Case { name: "seat_test_negative_inert_mass", args: &["seat-test", "--inert-mass", "-1"], code: 2, line: "option --inert-mass: must be > 0 kg, got -1" },
    Case { name: "seat_friction_without_smoothing", args: &["seat-test", "--vehicle", "seat_friction.toml"], code: 2, line: "seat_friction.toml: connection[0] `seat suspension`.element: `friction_n` = 30 N needs a smoothing scale `friction_smoothing_m_per_s` (m/s, > 0; e.g. 0.01): Coulomb friction is smoothed as F_c*tanh(delta_dot/v_s)" },
    Case { name: "seat_negative_stroke", args: &["seat-test", "--seat", "suspension", "--set", r#"seats.variants.suspension.elements."seat suspension".stroke_m=-0.1"#], code: 2, line: r#"<preset jiao2020> with seats.variants.suspension.elements."seat suspension".stroke_m=-0.1: seats.variants.suspension.elements."seat suspension".element: `stroke_m` must be finite and > 0, got -0.1"# },
    Case { name: "seat_stop_overlaps_ride", args: &["seat-test", "--seat", "suspension", "--set", r#"seats.variants.suspension.elements."seat suspension".height_adjustment_m=0.06"#], code: 2, line: r#"<preset jiao2020> with seats.variants.suspension.elements."seat suspension".height_adjustment_m=0.06: seats.variants.suspension.elements."seat suspension".element: `height_adjustment_m` = 0.06 m puts an end stop at or past the ride position: |h| must be below stroke/2 = 0.05 m"# },
    Case { name: "seat_test_floor_no_floor_column", args: &["seat-test", "--floor", "signal.csv"], code: 2, line: "--floor: option --floor-channel: column `seat_floor_ddot_m_per_s2` is not in signal.csv (columns: az)" },
    Case { name: "seat_test_floor_unknown_channel", args: &["seat-test", "--floor", "signal.csv", "--floor-channel", "ax"], code: 2, line: "--floor: option --floor-channel: column `ax` is not in signal.csv (columns: az)" },
    Case { name: "seat_test_floor_too_short", args: &["seat-test", "--floor", "signal.csv", "--floor-channel", "az"], code: 2, line: "--floor signal.csv: the record is too short: 0.999 s (1000 samples at 1000 Hz); the floor test needs --settle 5 s plus at least 2 s of statistics" },
    Case { name: "seat_test_floor_irregular_time", args: &["seat-test", "--floor", "signal_irregular.csv", "--floor-channel", "az"], code: 2, line: "--floor: signal_irregular.csv: row 5, column `t`: time step 0.03 s (from the row before) differs from the typical step 0.01 s by more than 1 % (a gap or irregular sampling)" },
    Case { name: "seat_test_floor_negative_highpass", args: &["seat-test", "--floor", "signal.csv", "--floor-channel", "az", "--floor-highpass", "-1"], code: 2, line: "option --floor-highpass: must be >= 0 Hz and below the rate / 8 = 125 Hz, got -1" },
    Case { name: "simulate_perturbation_out_of_range", args: &["simulate", "--vehicle", "car.toml", "--initial-velocity-perturbation", "2", "--duration", "0.2", "--settle", "0.1", "--sample-rate", "256"], code: 2, line: "--initial-velocity-perturbation: must be a finite number of m/s (rad/s) within +-1, got 2" },
    Case { name: "simulate_unknown_seat", args: &["simulate", "--vehicle", "car.toml", "--seat", "comfy", "--duration", "0.2", "--settle", "0.1", "--sample-rate", "256"], code: 2, line: "car.toml: unknown seat `comfy`; this vehicle has: (no seat variants)" },
    Case { name: "simulate_unknown_control", args: &["simulate", "--control", "fuzzy", "--duration", "0.2", "--settle", "0.1", "--sample-rate", "256"], code: 2, line: "<preset jiao2020>: unknown control `fuzzy`; this vehicle has: passive, skyhook, groundhook, hybrid" },
    Case { name: "control_parameter_missing", args: &["simulate", "--control", "skyhook", "--duration", "0.2", "--settle", "0.1", "--sample-rate", "256"], code: 2, line: "<preset jiao2020>: controls.variants.skyhook.controllers[0] `front`.parameter: connection `cab mount 1 (front left)` has a `kelvin_voigt` element on mount `tri`, which has no `orifice_damping_n_s2_per_m2` (a `hydro_pneumatic` element's parameter)" },
    Case { name: "control_c_min_above_c_max", args: &["simulate", "--mount", "hpi", "--control", "skyhook", "--set", "controls.variants.skyhook.controllers.front.c_min_n_s2_per_m2=2e5", "--duration", "0.2", "--settle", "0.1", "--sample-rate", "256"], code: 2, line: "<preset jiao2020> with controls.variants.skyhook.controllers.front.c_min_n_s2_per_m2=200000.0: controls.variants.skyhook.controllers[0] `front`.c_min_n_s2_per_m2: c_min 200000 is greater than c_max 100000" },
    Case { name: "control_tau_zero", args: &["simulate", "--mount", "hpi", "--control", "skyhook", "--set", "controls.variants.skyhook.controllers.*.valve_time_constant_s=0", "--duration", "0.2", "--settle", "0.1", "--sample-rate", "256"], code: 2, line: "<preset jiao2020> with controls.variants.skyhook.controllers.*.valve_time_constant_s=0: controls.variants.skyhook.controllers[0] `front`.valve_time_constant_s: must be finite and > 0, got 0" },
    Case { name: "control_sensor_unknown_body", args: &["simulate", "--vehicle", "control_unknown_sensor.toml", "--control", "skyhook", "--duration", "0.2", "--settle", "0.1", "--sample-rate", "256"], code: 2, line: "control_unknown_sensor.toml: controls.variants.skyhook.controllers[0] `strut`.sensors.body: no body named `chassis`" },
    Case { name: "control_sensor_delay_negative", args: &["simulate", "--mount", "hpi", "--control", "skyhook", "--set", "controls.variants.skyhook.controllers.*.sensors.delay_s=-0.01", "--duration", "0.2", "--settle", "0.1", "--sample-rate", "256"], code: 2, line: "<preset jiao2020> with controls.variants.skyhook.controllers.*.sensors.delay_s=-0.01: controls.variants.skyhook.controllers[0] `front`.sensors.delay_s: must be finite and >= 0, got -0.01" },
    Case { name: "control_sensor_noise_negative", args: &["simulate", "--mount", "hpi", "--control", "skyhook", "--set", "controls.variants.skyhook.controllers.*.sensors.noise_rms_m_per_s=-0.1", "--duration", "0.2", "--settle", "0.1", "--sample-rate", "256"], code: 2, line: "<preset jiao2020> with controls.variants.skyhook.controllers.*.sensors.noise_rms_m_per_s=-0.1: controls.variants.skyhook.controllers[0] `front`.sensors.noise_rms_m_per_s: must be finite and >= 0, got -0.1" },
    Case { name: "control_sensor_noise_hold_zero", args: &["simulate", "--mount", "hpi", "--control", "skyhook", "--set", "controls.variants.skyhook.controllers.*.sensors.noise_hold_s=0", "--duration", "0.2", "--settle", "0.1", "--sample-rate", "256"], code: 2, line: "<preset jiao2020> with controls.variants.skyhook.controllers.*.sensors.noise_hold_s=0: controls.variants.skyhook.controllers[0] `front`.sensors.noise_hold_s: must be finite and > 0, got 0" },
    Case { name: "compare_unknown_control", args: &["compare", "--mount", "hpi", "--controls", "passive,fuzzy", "--duration", "0.2", "--settle", "0.1", "--sample-rate", "256"], code: 2, line: "--controls: <preset jiao2020>: unknown control `fuzzy`; this vehicle has: passive, skyhook, groundhook, hybrid" },
    Case { name: "terrain_missing_length", args: &["terrain", "--out", "t.csv"], code: 2, line: "the following required arguments were not provided:\n  --length <M>" },
    Case { name: "terrain_zero_length", args: &["terrain", "--length", "0", "--out", "t.csv"], code: 2, line: "--length: must be a positive number of metres, got 0" },
    Case { name: "terrain_nan_length", args: &["terrain", "--length", "nan", "--out", "t.csv"], code: 2, line: "--length: must be a positive number of metres, got NaN" },
    Case { name: "terrain_missing_out", args: &["terrain", "--length", "5"], code: 2, line: "the following required arguments were not provided:\n  --out <FILE>" },
    Case { name: "terrain_zero_spacing", args: &["terrain", "--length", "5", "--spacing", "0", "--out", "t.csv"], code: 2, line: "terrain spacing (--terrain-spacing / spacing_m): must be a positive number of metres, got 0" },
    Case { name: "terrain_spacing_conflict", args: &["terrain", "--length", "5", "--spacing", "0.01", "--terrain-spacing", "0.02", "--out", "t.csv"], code: 2, line: "the argument '--spacing <M>' cannot be used with '--terrain-spacing <M>'" },
    Case { name: "terrain_too_many_samples", args: &["terrain", "--length", "1e9", "--spacing", "0.001", "--out", "t.csv"], code: 2, line: "terrain range: 0 .. 1000000000 m at spacing 0.001 m needs 1000000000002 samples; the limit is 1073741824" },
    Case { name: "terrain_out_unwritable", args: &["terrain", "--length", "5", "--out", "car.toml/t.csv"], code: 1, line: "--out car.toml/t.csv: cannot write the profile: Not a directory (os error 20)" },
    Case { name: "terrain_bad_class", args: &["terrain", "--length", "5", "--terrain", "iso8608:", "--out", "t.csv"], code: 2, line: "--terrain: unknown ISO 8608 class `` in `iso8608:`; expected A..H" },
    Case { name: "modes_unknown_option", args: &["modes", "--duration", "1"], code: 2, line: "unexpected argument '--duration' found" },
    Case { name: "modes_missing_vehicle", args: &["modes", "--vehicle", "nope.toml"], code: 2, line: "nope.toml: cannot read vehicle file: No such file or directory (os error 2)" },
    Case { name: "frf_missing_out", args: &["frf"], code: 2, line: "the following required arguments were not provided:\n  --out <DIR>" },
    Case { name: "frf_out_unwritable", args: &["frf", "--out", "car.toml/frf", "--points", "8"], code: 1, line: "cannot create car.toml/frf: Not a directory (os error 20)" },
    Case { name: "frf_points_nan", args: &["frf", "--out", "o", "--f-max", "inf"], code: 2, line: "--f-max: must be finite and above --f-min (0.1 Hz), got inf" },
    Case { name: "preset_unknown_name", args: &["preset", "export", "nosuch"], code: 2, line: "preset export: unknown preset `nosuch`; built-in presets: jiao2020" },
    Case { name: "preset_missing_name", args: &["preset", "export"], code: 2, line: "the following required arguments were not provided:\n  <NAME>" },
    Case { name: "preset_unknown_subcommand", args: &["preset", "show"], code: 2, line: "unrecognized subcommand 'show'" },
    Case { name: "fmu_unknown_mount", args: &["fmu", "--vehicle", "car.toml", "--mount", "hpi", "--out", "car.fmu"], code: 2, line: "car.toml: unknown mount kind `hpi`; this vehicle has: passive, hydraulic" },
    Case { name: "fmu_unknown_control", args: &["fmu", "--mount", "hpi", "--control", "fuzzy", "--out", "hpi.fmu"], code: 2, line: "<preset jiao2020>: unknown control `fuzzy`; this vehicle has: passive, skyhook, groundhook, hybrid" },
    Case { name: "fmu_library_missing", args: &["fmu", "--vehicle", "car.toml", "--mount", "passive", "--library", "nope.so", "--out", "car.fmu"], code: 2, line: "--library nope.so: no such file" },
    Case { name: "fmu_mount_missing", args: &["fmu", "--out", "car.fmu"], code: 2, line: "the following required arguments were not provided:" },
    Case { name: "no_subcommand", args: &[], code: 2, line: "Ride vibration of construction machinery, and whole-body vibration to ISO 2631-1" },
    Case { name: "unknown_subcommand", args: &["run"], code: 2, line: "unrecognized subcommand 'run'" },
    // File readers (issue 31): columns named with or without their unit, rows of errors, --set values.
    Case { name: "evaluate_channel_ambiguous", args: &["evaluate", "signal_units.csv", "--channel", "az=seat:z"], code: 2, line: "option --channel: column `az` is ambiguous in signal_units.csv: it matches columns 2 `az [g]` and 3 `az [m/s^2]`; give the whole header text (columns: t [s], az [g], az [m/s^2])" },
    Case { name: "evaluate_channel_unit_not_in_file", args: &["evaluate", "signal_units.csv", "--channel", "az [mm/s^2]=seat:z"], code: 2, line: "option --channel: column `az [mm/s^2]` is not in signal_units.csv (columns: az [g], az [m/s^2])" },
    Case { name: "exposure_channel_ambiguous", args: &["exposure", "--operation", "a=signal_units.csv:2", "--channel", "az=seat:z"], code: 2, line: "option --channel: column `az` is ambiguous in signal_units.csv: it matches columns 2 `az [g]` and 3 `az [m/s^2]`; give the whole header text (columns: t [s], az [g], az [m/s^2])" },
    Case { name: "compaction_channel_ambiguous", args: &["compaction", "signal_units.csv", "--channel", "az"], code: 2, line: "option --channel: column `az` is ambiguous in signal_units.csv: it matches columns 2 `az [g]` and 3 `az [m/s^2]`; give the whole header text (columns: t [s], az [g], az [m/s^2])" },
    Case { name: "signal_time_gap_after_comment_crlf", args: &["evaluate", "signal_gap_crlf.csv", "--channel", "az=seat:z"], code: 2, line: "signal_gap_crlf.csv: row 7, column `t`: time step 0.03 s (from the row before) differs from the typical step 0.01 s by more than 1 % (a gap or irregular sampling)" },
    Case { name: "evaluate_static_stress_negative", args: &["evaluate", "signal.csv", "--channel", "az=seat:z", "--iso2631-5", "--static-stress", "-1"], code: 2, line: "option --static-stress: must be a number of MPa >= 0, got -1" },
    Case { name: "evaluate_static_stress_at_strength", args: &["evaluate", "signal.csv", "--channel", "az=seat:z", "--iso2631-5", "--static-stress", "5"], code: 2, line: "options --start-age, --exposure-years and --static-stress: at age 40 the male ultimate strength of Annex C falls to the static stress 5 MPa" },
    Case { name: "set_value_nan", args: &["simulate", "--vehicle", "car.toml", "--set", "connection.suspension.element.stiffness_n_per_m=nan", "--duration", "0.2", "--settle", "0.1", "--sample-rate", "256"], code: 2, line: "invalid value 'connection.suspension.element.stiffness_n_per_m=nan' for '--set <PATH=VALUE>': parameter path `connection.suspension.element.stiffness_n_per_m`: `nan` is not a finite number (NaN and infinities are refused)" },

    // Journals (study points)
    Case { name: "journal_line_not_a_point", args: &["study", "journal_bad_line/study.toml", "--out", "journal_bad_line", "--resume"], code: 2, line: "journal_bad_line/points.jsonl: line 3, column 77: not a point: expected `,` or `}` (a whole line, not a torn write; remove it and --resume runs its point again)" },
    Case { name: "journal_point_twice", args: &["study", "journal_twice/study.toml", "--out", "journal_twice", "--resume"], code: 2, line: "journal_twice/points.jsonl: line 3: point 0 again (first on line 1); remove both lines and --resume runs it again" },
    Case { name: "journal_other_study", args: &["study", "journal_other_study/study.toml", "--out", "journal_other_study", "--resume"], code: 2, line: "journal_other_study/points.jsonl: line 1: point 0 has other parameters than this study's point 0: another study's points" },
    Case { name: "journal_optimise_other_study", args: &["study", "journal_optimise_other/study.toml", "--out", "journal_optimise_other", "--resume"], code: 2, line: "journal_optimise_other/points.jsonl: recorded point 0 has other parameters than this study's point 0: another study's points" },
    Case { name: "journal_merge_point_in_two_shards", args: &["study", "merge", "journal_shard", "journal_shard"], code: 2, line: "merge: journal_shard/points.jsonl: line 1: point 0 is also in journal_shard/points.jsonl (line 1): a point is in two shards" },

    // Memory (docs/bad-input.md, "Memory")
    Case { name: "memory_run_buffers", args: &["simulate", "--max-memory-mb", "25", "--duration", "0.2", "--settle", "0.1", "--sample-rate", "256"], code: 2, line: "the run needs about 31.5 MB (terrain window 23.1 MB, the drum's compaction meter 8.4 MB); the limit is --max-memory-mb 25 MB. Raise --max-memory-mb" },
    Case { name: "memory_terrain_window", args: &["simulate", "--max-memory-mb", "20", "--duration", "0.2", "--settle", "0.1", "--sample-rate", "256"], code: 2, line: "terrain: its shaping filter of 131072 samples (at 0.01 m spacing) is generated in blocks of as many samples and needs about 23 MB, whatever the run's length; the limit is --max-memory-mb 20 MB. Raise N_MIN of --terrain-band, coarsen --terrain-spacing, or raise --max-memory-mb" },

    // Verdicts: the drum and the model (docs/bad-input.md).
    Case { name: "seat_spring_zero_names_the_seat", args: &["simulate", "--set", "connection.\"seat suspension\".element.stiffness_n_per_m=0", "--duration", "0.2", "--settle", "0.1", "--sample-rate", "256"], code: 1, line: "static equilibrium impossible: the stiffness is singular (no support for `z_s` of body `seat`)" },

    // Verdicts (issue 31): one rule for the daily exposure, the one `simulate` has.
    Case { name: "evaluate_exposure_too_long", args: &["evaluate", "signal.csv", "--channel", "az=seat:z", "--exposure-hours", "30"], code: 2, line: "option --exposure-hours: must be in (0, 24] h, got 30" },
    Case { name: "exposure_operation_too_long", args: &["exposure", "--operation", "a=signal.csv:30", "--channel", "az=seat:z"], code: 2, line: "option --operation `a=signal.csv:30`: must be in (0, 24] h, got 30" },

    // File readers, second audit (docs/bad-input.md, "File readers").
    Case { name: "study_endless_file", args: &["study", "/dev/zero"], code: 2, line: "/dev/zero: cannot read the study file: larger than 16 MiB; a study file is a few kB of TOML" },
    Case { name: "exposure_day_endless_file", args: &["exposure", "--day", "/dev/zero"], code: 2, line: "--day /dev/zero: cannot read: larger than 16 MiB; a day file is a few kB of TOML" },
    // A day file's reading options, checked by the one rule of `csv_input::ReadFields`.
    Case { name: "exposure_day_unit_unmapped", args: &["exposure", "--day", "day_unit_unmapped.toml"], code: 2, line: "day_unit_unmapped.toml: operation[0].units: `ax` is not one of the operation's channels" },
    Case { name: "exposure_day_unit_unknown", args: &["exposure", "--day", "day_unit_unknown.toml"], code: 2, line: "day_unit_unknown.toml: operation[0].units: unit `furlong` of `az` is not one of m/s^2, g, mm/s^2, cm/s^2, rad/s^2" },
    Case { name: "exposure_day_decimal_comma_with_comma", args: &["exposure", "--day", "day_comma_comma.toml"], code: 2, line: "day_comma_comma.toml: operation[0].decimal: the decimal comma and the delimiter `,` exclude each other" },
    Case { name: "signal_overflow_after_unit", args: &["evaluate", "signal_overflow.csv", "--channel", "az=seat:z"], code: 2, line: "signal_overflow.csv: row 3, column `az [g]`: `1e308` is not a finite number once converted to m/s^2 (x 9.80665)" },
    Case { name: "evaluate_rate_too_high_for_exact", args: &["evaluate", "signal_10mhz.csv", "--channel", "az=seat:z"], code: 2, line: "signal_10mhz.csv: channel `az`: sample rate 10000000 Hz is too high for the exact realisation of weighting Wk: its kernel would hold 268435456 samples (the limit, 16777216, is reached above 719377 Hz); check the time column's unit, or give --realisation iir" },
    // File readers and study files (second audit)
    Case { name: "signal_sample_too_large", args: &["evaluate", "signal_too_large.csv", "--channel", "az=seat:z"], code: 2, line: "signal_too_large.csv: row 3, column `az`: `1e200` is 1e200 m/s^2, beyond the 1e70 m/s^2 the statistics can hold (the VDV sums fourth powers); check the column's unit" },
    Case { name: "study_grid_too_large", args: &["study", "study_grid_too_large.toml"], code: 2, line: "study_grid_too_large.toml: parameter: the grid of the parameters' `values` has 10000000000000000 points; a study runs at most 1000000 (split it, or sample the ranges)" },
    Case { name: "settle_window_too_short", args: &["simulate", "--vehicle", "car.toml", "--duration", "1", "--settle", "0.999", "--sample-rate", "256"], code: 2, line: "--settle: the statistics window from 0.999 s to --duration (1 s) holds 1 samples at 256 Hz; the statistics need at least 4: start them earlier or run longer" },
    // fit (docs/fit.md)
    Case { name: "fit_channel_unknown_response", args: &["fit", "--vehicle", "car.toml", "--measured", "signal.csv", "--channel", "az=seat", "--param", "connection.suspension.element.stiffness_n_per_m=1e4:3e4", "--duration", "0.2", "--settle", "0.1", "--sample-rate", "256"], code: 2, line: "--channel `az=seat`: vehicle `car` has no response `seat` (its responses: body_heave)" },
    Case { name: "fit_param_unknown_path", args: &["fit", "--vehicle", "car.toml", "--measured", "signal.csv", "--channel", "az=body_heave", "--param", "connection.nope.element.stiffness_n_per_m=1:2", "--duration", "0.2", "--settle", "0.1", "--sample-rate", "256"], code: 2, line: "--param: parameter path `connection.nope.element.stiffness_n_per_m`: no key `nope` at `connection`; nearest: tyre, suspension" },
    Case { name: "fit_param_lo_not_below_hi", args: &["fit", "--vehicle", "car.toml", "--measured", "signal.csv", "--channel", "az=body_heave", "--param", "connection.suspension.element.stiffness_n_per_m=3e4:1e4", "--duration", "0.2", "--settle", "0.1", "--sample-rate", "256"], code: 2, line: "--param connection.suspension.element.stiffness_n_per_m=30000:10000: LO must be less than HI" },
    Case { name: "fit_band_lo_not_below_hi", args: &["fit", "--vehicle", "car.toml", "--measured", "signal.csv", "--channel", "az=body_heave", "--param", "connection.suspension.element.stiffness_n_per_m=1e4:3e4", "--band", "20:0.5", "--duration", "0.2", "--settle", "0.1", "--sample-rate", "256"], code: 2, line: "--band 20:0.5: LO must be less than HI" },
    Case { name: "fit_measured_too_short", args: &["fit", "--vehicle", "car.toml", "--measured", "signal.csv", "--channel", "az=body_heave", "--param", "connection.suspension.element.stiffness_n_per_m=1e4:3e4", "--duration", "2", "--settle", "1", "--sample-rate", "256"], code: 2, line: "--measured signal.csv: the measured record is 0.999 s long, shorter than the settle time plus the statistics window (1 s + 1 s = 2 s); shorten --duration or give a longer record" },
    Case { name: "fit_measured_decimal_unknown", args: &["fit", "--vehicle", "car.toml", "--measured", "signal.csv", "--channel", "az=body_heave", "--param", "connection.suspension.element.stiffness_n_per_m=1e4:3e4", "--measured-decimal", "dot", "--duration", "0.2", "--settle", "0.1", "--sample-rate", "256"], code: 2, line: "--measured-decimal: `dot` is not `point` or `comma`" },
    Case { name: "fit_measured_unit_unmapped_column", args: &["fit", "--vehicle", "car.toml", "--measured", "signal.csv", "--channel", "az=body_heave", "--param", "connection.suspension.element.stiffness_n_per_m=1e4:3e4", "--measured-unit", "ax=g", "--duration", "0.2", "--settle", "0.1", "--sample-rate", "256"], code: 2, line: "--measured-unit: `ax` is not a column mapped by a channel" },
];

/// The data folder copied to a fresh scratch directory, removed on drop.
struct Scratch(PathBuf);

impl Scratch {
    fn new() -> Scratch {
        let dir = std::env::temp_dir().join(format!("ridelab-catalogue-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).expect("create scratch dir");
        let data = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/bad-input");
        copy_dir(&data, &dir);
        Scratch(dir)
    }
}

/// Copies the files of `from` into `to`, and its folders (a study's --out
/// folder) with theirs.
fn copy_dir(from: &Path, to: &Path) {
    for e in std::fs::read_dir(from).expect("tests/data/bad-input") {
        let e = e.expect("dir entry");
        let target = to.join(e.file_name());
        if e.file_type().expect("file type").is_dir() {
            std::fs::create_dir_all(&target).expect("create fixture folder");
            copy_dir(&e.path(), &target);
        } else {
            std::fs::copy(e.path(), target).expect("copy fixture");
        }
    }
}

impl Drop for Scratch {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

fn check(dir: &Path, c: &Case) -> Result<(), String> {
    let o = Command::new(env!("CARGO_BIN_EXE_ridelab"))
        .args(c.args)
        .current_dir(dir)
        .output()
        .map_err(|e| format!("spawn: {e}"))?;
    let stderr = String::from_utf8_lossy(&o.stderr);
    let what = format!(
        "case {}: ridelab {}\n  exit {:?} (expected {})\n  stderr: {}",
        c.name,
        c.args.join(" "),
        o.status.code(),
        c.code,
        stderr.lines().take(3).collect::<Vec<_>>().join("\n          ")
    );
    if stderr.contains("panicked") {
        return Err(format!("panic: {what}"));
    }
    if o.status.code() != Some(c.code) {
        return Err(format!("exit code: {what}"));
    }
    // Without a subcommand clap prints the help (to stderr), not an `error:` line.
    let want = if c.name == "no_subcommand" { c.line.to_string() } else { format!("error: {}", c.line) };
    let got: Vec<&str> = stderr.lines().take(want.lines().count()).collect();
    if got.join("\n") != want {
        return Err(format!("message: expected `{want}`\n{what}"));
    }
    Ok(())
}

#[test]
fn every_catalogue_case_gives_its_message_and_exit_code() {
    let dir = Scratch::new();
    let failures: Vec<String> = CASES.iter().filter_map(|c| check(&dir.0, c).err()).collect();
    assert!(
        failures.is_empty(),
        "{} of {} cases failed:\n{}",
        failures.len(),
        CASES.len(),
        failures.join("\n\n")
    );
}

#[test]
fn case_names_are_unique_and_every_fixture_is_used() {
    let mut names: Vec<&str> = CASES.iter().map(|c| c.name).collect();
    names.sort_unstable();
    let n = names.len();
    names.dedup();
    assert_eq!(names.len(), n, "duplicate case names");
    let data = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/bad-input");
    for e in std::fs::read_dir(&data).unwrap() {
        let f = e.unwrap().file_name().to_string_lossy().into_owned();
        assert!(CASES.iter().any(|c| c.args.contains(&f.as_str())), "fixture {f} is used by no case");
    }
}
