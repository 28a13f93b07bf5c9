"""The FMU of ``ridelab fmu`` in FMPy (docs/fmu.md).

- ``fmpy.validation.validate_fmu`` finds no problem in the preset's FMU;
- ``fmpy.simulate_fmu`` of the preset with ``--mount hpi`` on a profile
  file gives the samples of ``ridelab simulate`` on the same file (each
  response, the seat floor), within 0.1 % of each response's r.m.s. at
  every sample, and its r.m.s. within 0.1 %;
- an on-off skyhook written here in Python, reading the FMU's outputs and
  setting its c_h inputs at every communication point, gives the
  responses' r.m.s. of ``ridelab simulate --control skyhook`` within 1 %;
- stepped every 1/300 s (off the 512 Hz sample grid), the FMU is as
  accurate at the points both grids share (every 0.25 s) as ``ridelab
  simulate`` is at its samples (within twice its largest error against the
  run at rtol 1e-8);
- ``eccentric_on`` false from the start gives the samples of ``ridelab
  simulate --eccentric-moment 0`` within 1e-6 of each response's r.m.s.;
  switched off at a point off the grid, the samples before it are the
  run's with the eccentric on, bit for bit, and differ from it after;
- the FMU state: got at t1, stepped on to t2, set back and stepped to t2
  again, the outputs are the same, bit for bit.

The FMUs are written by the CLI binary (``RIDELAB_BIN``) with the shared
library next to it (``.ci/run`` builds both).
"""

import csv
import json
import tomllib

import numpy as np
import pytest

fmpy = pytest.importorskip("fmpy")
from fmpy import extract, read_model_description  # noqa: E402
from fmpy.fmi3 import FMU3Slave  # noqa: E402
from fmpy.validation import validate_fmu  # noqa: E402

FS_HZ = 512.0
DURATION_S = 12.0
SETTLE_S = 4.0
SPEED_M_PER_S = 0.83


@pytest.fixture(scope="module")
def work(tmp_path_factory):
    return tmp_path_factory.mktemp("fmu")


@pytest.fixture(scope="module")
def profile_csv(work):
    """A two-track profile (x_m,left_m,right_m) of seeded random sines,
    0.01 m spacing, covering the run and the machine's length behind it."""
    rng = np.random.default_rng(36)
    x = np.arange(-20.0, 40.0 + 1e-9, 0.01)
    tracks = []
    for _ in range(2):
        z = np.zeros_like(x)
        for wavelength in (6.0, 2.5, 1.1, 0.45):
            z += 0.004 * wavelength**0.5 * np.sin(2 * np.pi * x / wavelength + rng.uniform(0, 2 * np.pi))
        tracks.append(z)
    path = work / "profile.csv"
    with open(path, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["x_m", "left_m", "right_m"])
        for row in zip(x, *tracks):
            w.writerow([repr(float(v)) for v in row])
    return path


def write_fmu(cli, work, name, *flags):
    path = work / f"{name}.fmu"
    code, out, err = cli("fmu", "--mount", "hpi", *flags, "--out", path)
    assert code == 0, err
    assert "FMI 3.0 co-simulation" in out
    return path


@pytest.fixture(scope="module")
def hpi_fmu(cli, work):
    return write_fmu(cli, work, "hpi")


@pytest.fixture(scope="module")
def skyhook_fmu(cli, work):
    return write_fmu(cli, work, "hpi_skyhook", "--control", "skyhook")


def simulate_cli(cli, work, name, profile, *flags):
    """``ridelab simulate`` on the profile: its summary and its time series
    (written with --out: a run made once, as the FMU's is)."""
    out = work / name
    code, text, err = cli(
        "simulate", "--mount", "hpi", *flags, "--terrain-csv", profile,
        "--duration", DURATION_S, "--settle", SETTLE_S, "--speed", SPEED_M_PER_S,
        "--out", out, "--json",
    )
    assert code == 0, err
    with open(out / "timeseries.csv") as f:
        rows = list(csv.reader(f))
    series = {h: np.array([float(r[i]) for r in rows[1:]]) for i, h in enumerate(rows[0])}
    return json.loads(text), series


def window(t):
    return t >= SETTLE_S - 1e-9


def rms(a):
    return float(np.sqrt(np.mean(np.asarray(a) ** 2)))


def test_the_fmu_passes_fmpy_validation(hpi_fmu, skyhook_fmu):
    assert validate_fmu(str(hpi_fmu)) == []
    assert validate_fmu(str(skyhook_fmu)) == []


def test_the_fmu_in_fmpy_gives_the_samples_of_ridelab_simulate(cli, work, hpi_fmu, profile_csv):
    summary, series = simulate_cli(cli, work, "passive", profile_csv)
    responses = summary["responses"]
    result = fmpy.simulate_fmu(
        str(hpi_fmu),
        start_values={"terrain_csv": str(profile_csv), "speed_m_per_s": SPEED_M_PER_S},
        stop_time=DURATION_S,
        output_interval=1.0 / FS_HZ,
        output=[*responses, "seat_floor"],
    )
    t = result["time"]
    assert len(t) == len(series["time_s"])
    np.testing.assert_allclose(t, series["time_s"], rtol=0, atol=1e-9)
    w = window(t)
    for name, r in responses.items():
        unit = "rad" if r["unit"].startswith("rad") else "m"
        cli_samples = series[f"{r['dof']}_ddot_{unit}_per_s2"]
        scale = rms(cli_samples[w])
        worst = float(np.max(np.abs(result[name] - cli_samples)))
        print(f"{name}: largest sample difference {worst:.3e}, r.m.s. {scale:.6e}")
        assert worst <= 1e-3 * scale, f"{name}: largest difference {worst:e} against r.m.s. {scale:e}"
        assert abs(rms(result[name][w]) - r["rms"]) <= 1e-3 * r["rms"], name
    floor = summary["seat_floor"]["floor_aw_m_per_s2"]
    assert floor > 0
    assert np.all(np.isfinite(result["seat_floor"]))


def skyhook_limits(cli):
    """Each HPI mount's on-off skyhook limits (c_min, c_max), N s^2/m^2,
    read from the preset's own file (`ridelab preset export`)."""
    code, text, err = cli("preset", "export", "jiao2020")
    assert code == 0, err
    v = tomllib.loads(text)
    limits = {}
    for ctl in v["controls"]["variants"]["skyhook"]["controllers"]:
        assert ctl["law"]["kind"] == "on_off_skyhook"
        for conn in ctl["connections"]:
            limits[conn] = (ctl["c_min_n_s2_per_m2"], ctl["c_max_n_s2_per_m2"])
    return limits


def test_a_skyhook_in_python_through_fmpy_gives_the_run_of_control_skyhook(cli, work, skyhook_fmu, profile_csv):
    step_s = 1.0 / FS_HZ
    # The exponential integrator's step set to one sample interval, as the
    # reference's --step (a command set at a point acts from there at any step).
    summary, _ = simulate_cli(cli, work, "skyhook", profile_csv, "--control", "skyhook", "--step", step_s)
    limits = skyhook_limits(cli)
    md = read_model_description(str(skyhook_fmu))
    vr = {v.name: v.valueReference for v in md.modelVariables}
    unzipped = extract(str(skyhook_fmu))
    fmu = FMU3Slave(
        guid=md.guid,
        unzipDirectory=unzipped,
        modelIdentifier=md.coSimulation.modelIdentifier,
        instanceName="skyhook",
    )
    fmu.instantiate()
    fmu.setString([vr["terrain_csv"]], [str(profile_csv)])
    fmu.setFloat64([vr["speed_m_per_s"], vr["max_step_s"]], [SPEED_M_PER_S, step_s])
    fmu.enterInitializationMode(startTime=0.0, stopTime=DURATION_S)
    fmu.exitInitializationMode()
    mounts = list(limits)
    sensors = [vr[f"{m}.body_velocity"] for m in mounts] + [vr[f"{m}.deflection_rate"] for m in mounts]
    commands = [vr[f"{m}.orifice_damping_n_s2_per_m2"] for m in mounts]
    names = list(summary["responses"])
    outputs = [vr[n] for n in names]
    n = int(round(DURATION_S * FS_HZ))
    record = np.zeros((n + 1, len(names)))
    record[0] = fmu.getFloat64(outputs)
    for k in range(n):
        s = fmu.getFloat64(sensors)
        c = []
        for i, m in enumerate(mounts):
            v_body, v_rel = s[i], -s[len(mounts) + i]
            c_min, c_max = limits[m]
            # Karnopp's on-off skyhook: hard while v_body * v_rel > 0.
            c.append(c_max if v_body * v_rel > 0 else c_min)
        fmu.setFloat64(commands, c)
        fmu.doStep(currentCommunicationPoint=k * step_s, communicationStepSize=step_s)
        record[k + 1] = fmu.getFloat64(outputs)
    fmu.terminate()
    fmu.freeInstance()
    t = np.arange(n + 1) / FS_HZ
    w = window(t)
    for j, name in enumerate(names):
        expected = summary["responses"][name]["rms"]
        got = rms(record[w, j])
        print(f"{name}: skyhook r.m.s. in Python {got:.6e}, --control skyhook {expected:.6e} ({got / expected - 1:+.3%})")
        assert abs(got - expected) <= 1e-2 * expected, f"{name}: r.m.s. {got} against {expected}"


def test_the_fmu_stepped_off_the_sample_grid_is_as_accurate_as_ridelab_simulate(cli, work, hpi_fmu, profile_csv):
    summary, series = simulate_cli(cli, work, "passive_offgrid", profile_csv)
    # The converged reference: the same run at rtol 1e-8.
    _, tight = simulate_cli(cli, work, "passive_tight", profile_csv, "--rtol", 1e-8, "--atol", 1e-11)
    responses = summary["responses"]
    result = fmpy.simulate_fmu(
        str(hpi_fmu),
        start_values={"terrain_csv": str(profile_csv), "speed_m_per_s": SPEED_M_PER_S},
        stop_time=DURATION_S,
        output_interval=1.0 / 300.0,
        output=list(responses),
    )
    t = result["time"]
    # The points both grids share: multiples of 0.25 s (75 points of 1/300 s, 128 samples).
    shared = [i for i in range(len(t)) if i % 75 == 0]
    assert len(shared) == int(DURATION_S / 0.25) + 1
    samples = [int(round(t[i] * FS_HZ)) for i in shared]
    np.testing.assert_allclose(t[shared], series["time_s"][samples], rtol=0, atol=1e-9)
    w = window(series["time_s"])
    for name, r in responses.items():
        unit = "rad" if r["unit"].startswith("rad") else "m"
        column = f"{r['dof']}_ddot_{unit}_per_s2"
        reference = tight[column]
        scale = rms(reference[w])
        # The standalone run's own error, at every one of its samples.
        own = float(np.max(np.abs(series[column] - reference))) / scale
        worst = float(np.max(np.abs(result[name][shared] - reference[samples]))) / scale
        print(f"{name}: stepped every 1/300 s, error at the shared points {worst:.3e} of the r.m.s.; ridelab simulate's own {own:.3e}")
        assert worst <= 2.0 * own, f"{name}: error {worst:e} against the standalone run's {own:e}"


def slave(fmu_path, name):
    md = read_model_description(str(fmu_path))
    vr = {v.name: v.valueReference for v in md.modelVariables}
    fmu = FMU3Slave(
        guid=md.guid,
        unzipDirectory=extract(str(fmu_path)),
        modelIdentifier=md.coSimulation.modelIdentifier,
        instanceName=name,
    )
    return fmu, vr


def test_eccentric_on_as_an_input_switches_the_eccentric(cli, work, hpi_fmu, profile_csv):
    summary_on, series_on = simulate_cli(cli, work, "eccentric_on", profile_csv)
    summary_off, series_off = simulate_cli(cli, work, "eccentric_off", profile_csv, "--eccentric-moment", 0)
    names = list(summary_on["responses"])
    columns = []
    for name in names:
        r = summary_on["responses"][name]
        unit = "rad" if r["unit"].startswith("rad") else "m"
        columns.append(f"{r['dof']}_ddot_{unit}_per_s2")
    # Off from the start (its start value false): the run without the
    # eccentric's moment, up to round-off (a gate of 0 on the exact
    # rotation states against a zero coupling in the linear part).
    result = fmpy.simulate_fmu(
        str(hpi_fmu),
        start_values={"terrain_csv": str(profile_csv), "speed_m_per_s": SPEED_M_PER_S, "eccentric_on": False},
        stop_time=DURATION_S,
        output_interval=1.0 / FS_HZ,
        output=names,
    )
    w = window(series_off["time_s"])
    for name, column in zip(names, columns):
        scale = rms(series_off[column][w])
        worst = float(np.max(np.abs(result[name] - series_off[column])))
        print(f"{name}: eccentric_on false from the start against --eccentric-moment 0: {worst / scale:.3e} of the r.m.s.")
        assert worst <= 1e-6 * scale, f"{name}: {worst:e} against r.m.s. {scale:e}"
    # Switched off at a point off the grid: the run with the eccentric up
    # to there, bit for bit, and another from there on (the drum's 35 Hz
    # gone from the cab: 2.6 % of the seat's r.m.s., 116 % of the pitch's).
    t_off = 6.0 + 0.37 / FS_HZ
    fmu, vr = slave(hpi_fmu, "eccentric")
    fmu.instantiate()
    fmu.setString([vr["terrain_csv"]], [str(profile_csv)])
    fmu.setFloat64([vr["speed_m_per_s"]], [SPEED_M_PER_S])
    fmu.enterInitializationMode(startTime=0.0, stopTime=DURATION_S)
    fmu.exitInitializationMode()
    outputs = [vr[n] for n in names]
    h = 1.0 / FS_HZ
    n = int(round(DURATION_S * FS_HZ))
    record = np.zeros((n + 1, len(names)))
    record[0] = fmu.getFloat64(outputs)
    t = 0.0
    for k in range(n):
        if t < t_off < (k + 1) * h:
            fmu.doStep(currentCommunicationPoint=t, communicationStepSize=t_off - t)
            t = t_off
            fmu.setBoolean([vr["eccentric_on"]], [False])
        fmu.doStep(currentCommunicationPoint=t, communicationStepSize=(k + 1) * h - t)
        t = (k + 1) * h
        record[k + 1] = fmu.getFloat64(outputs)
    fmu.terminate()
    fmu.freeInstance()
    times = np.arange(n + 1) / FS_HZ
    before, after = times < t_off, times > t_off
    for j, (name, column) in enumerate(zip(names, columns)):
        np.testing.assert_array_equal(record[before, j], series_on[column][before], err_msg=name)
        changed = rms(record[after, j] - series_on[column][after]) / rms(series_on[column][after])
        print(f"{name}: switched off at {t_off} s, differs from the run with the eccentric by {changed:.3%} of its r.m.s. after")
        # Far above the integrator's error (1e-4 to 3e-3 of the r.m.s. at a sample).
        assert changed > 0.01, f"{name}: the switch changed the run by {changed:.3%} only"


def test_the_fmu_state_set_back_in_fmpy_gives_the_same_outputs_bit_for_bit(skyhook_fmu, profile_csv):
    fmu, vr = slave(skyhook_fmu, "state")
    fmu.instantiate()
    fmu.setString([vr["terrain_csv"]], [str(profile_csv)])
    fmu.setFloat64([vr["speed_m_per_s"]], [SPEED_M_PER_S])
    fmu.enterInitializationMode(startTime=0.0, stopTime=4.0)
    fmu.exitInitializationMode()
    m = "cab mount 1 (front left)"
    command = vr[f"{m}.orifice_damping_n_s2_per_m2"]
    outputs = [v for name, v in vr.items() if name.endswith(".deflection") or name == "seat_heave"]
    h = 1.0 / 300.0

    def steps(k0, k1):
        out = []
        for k in range(k0, k1):
            fmu.setFloat64([command], [4e3 if k % 5 else 1e5])
            fmu.doStep(currentCommunicationPoint=k * h, communicationStepSize=h)
            out.append(fmu.getFloat64(outputs))
        return np.array(out)

    steps(0, 300)
    state = fmu.getFMUState()
    first = steps(300, 600)
    fmu.setFMUState(state)
    again = steps(300, 600)
    fmu.freeFMUState(state)
    fmu.terminate()
    fmu.freeInstance()
    np.testing.assert_array_equal(again, first)
