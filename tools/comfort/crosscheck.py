#!/usr/bin/env python3
"""Independent cross-check of `ridelab evaluate` against numpy/scipy.

1. Builds the ISO 8041-1 weightings from their filter parameters with scipy.signal.freqs
   and compares |W| at the one-third-octave centres with the Rust crate's analog
   definition through the CLI (sine records, exact realisation, a_w = A |W| / sqrt 2).
2. Compares the CLI's Welch PSD (--psd) with scipy.signal.welch on the same record.

Run from the repository root: python3 tools/comfort/crosscheck.py
Installs numpy and scipy with pip if they are missing. Exit code 1 on any mismatch.
"""
import json
import math
import os
import subprocess
import sys
import tempfile

try:
    import numpy as np
    from scipy import signal
except ImportError:
    subprocess.check_call([sys.executable, "-m", "pip", "install", "--quiet", "numpy", "scipy"])
    import numpy as np
    from scipy import signal

TWO_PI = 2.0 * math.pi
# f1, f2, f3, f4, Q4, f5, Q5, f6, Q6, K  (None: stage absent / infinite)
PARAMS = {
    "Wk": (0.4, 100.0, 12.5, 12.5, 0.63, 2.37, 0.91, 3.35, 0.91, 1.0),
    "Wd": (0.4, 100.0, 2.0, 2.0, 0.63, None, None, None, None, 1.0),
    "Wc": (0.4, 100.0, 8.0, 8.0, 0.63, None, None, None, None, 1.0),
    "We": (0.4, 100.0, 1.0, 1.0, 0.63, None, None, None, None, 1.0),
    "Wj": (0.4, 100.0, None, None, None, 3.75, 0.91, 5.32, 0.91, 1.0),
    "Wb": (0.4, 100.0, 16.0, 16.0, 0.55, 2.5, 0.90, 4.0, 0.95, 1.024),
}


def weighting(name, f_hz):
    f1, f2, f3, f4, q4, f5, q5, f6, q6, k = PARAMS[name]
    w = TWO_PI * np.asarray(f_hz, dtype=float)
    q1 = 1.0 / math.sqrt(2.0)
    w1, w2 = TWO_PI * f1, TWO_PI * f2
    h = np.full(w.shape, k, dtype=complex)
    for b, a in [
        ([1.0, 0.0, 0.0], [1.0, w1 / q1, w1 * w1]),
        ([w2 * w2], [1.0, w2 / q1, w2 * w2]),
    ]:
        h *= signal.freqs(b, a, worN=w)[1]
    if f4 is not None:
        w4 = TWO_PI * f4
        b = [w4 * w4 / (TWO_PI * f3), w4 * w4] if f3 is not None else [w4 * w4]
        h *= signal.freqs(b, [1.0, w4 / q4, w4 * w4], worN=w)[1]
    if f5 is not None:
        w5, w6 = TWO_PI * f5, TWO_PI * f6
        h *= signal.freqs([1.0, w5 / q5, w5 * w5], [1.0, w6 / q6, w6 * w6], worN=w)[1]
    return np.abs(h)


def run_cli(path, *extra):
    cmd = ["cargo", "run", "-q", "-p", "ridelab-cli", "--", "evaluate", path, *extra]
    return subprocess.run(cmd, check=True, capture_output=True, text=True).stdout


def main():
    fs = 512.0
    t = np.arange(int(40 * fs)) / fs
    failures = []
    with tempfile.TemporaryDirectory() as tmp:
        path = os.path.join(tmp, "sines.csv")
        freqs = [0.5, 1.0, 2.0, 4.0, 8.0, 16.0, 31.5, 63.0, 80.0]
        cols = {f"s{i}": 1.3 * np.sin(TWO_PI * f * t) for i, f in enumerate(freqs)}
        rng = np.random.default_rng(5)
        cols["noise"] = rng.standard_normal(t.size)
        with open(path, "w") as fh:
            fh.write("t," + ",".join(cols) + "\n")
            for k in range(t.size):
                fh.write(f"{t[k]:.9f}," + ",".join(f"{cols[c][k]:.9e}" for c in cols) + "\n")
        for name in PARAMS:
            args = [f"--channel=s{i}=seat:z" for i in range(len(freqs))]
            args += [f"--weighting=s{i}={name}" for i in range(len(freqs))]
            out = json.loads(run_cli(path, *args, "--stats-start", "15", "--json"))
            expected = 1.3 * weighting(name, freqs) / math.sqrt(2.0)
            for i, f in enumerate(freqs):
                got = out["channels"][f"s{i}"]["weighted_rms"]
                rel = got / expected[i] - 1.0
                if abs(rel) > 0.005:
                    failures.append(f"{name} {f} Hz: {got} vs {expected[i]} ({100 * rel:+.3f} %)")
        psd_path = os.path.join(tmp, "psd.csv")
        run_cli(path, "--channel", "noise=seat:z", "--psd", psd_path)
        data = np.loadtxt(psd_path, delimiter=",", skiprows=1)
        f_ref, p_ref = signal.welch(cols["noise"], fs=fs, window="hann", nperseg=4096, noverlap=2048,
                                    detrend="constant", scaling="density")
        if not np.allclose(data[:, 0], f_ref) or not np.allclose(data[:, 1], p_ref, rtol=1e-9, atol=0):
            failures.append(f"Welch PSD differs from scipy: max rel {np.max(np.abs(data[:, 1] / p_ref - 1)):.3e}")
    if failures:
        print("\n".join(failures))
        sys.exit(1)
    print("crosscheck: 54 weighted sines and the Welch PSD agree with scipy")


if __name__ == "__main__":
    main()
