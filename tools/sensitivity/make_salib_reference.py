"""Reference Sobol indices from Python SALib, for ridelab's estimators.

Samples the Ishigami function (a = 7, b = 0.1) with SALib's Sobol sampler
(Saltelli's scheme, calc_second_order=False), analyses it with SALib, and
writes the outputs Y and SALib's S1 and ST to
crates/ridelab-study/tests/data/salib_ishigami.json. The Rust test
crates/ridelab-study/tests/salib_reference.rs feeds the same Y to ridelab's
estimators and holds them to SALib's values. The design's order is SALib's,
so the same Y means the same estimate.

Run:  pip install SALib==1.6.0 && python3 tools/sensitivity/make_salib_reference.py
"""

import json
import pathlib

import numpy as np
import SALib
from SALib.analyze import sobol as analyze
from SALib.sample import sobol as sample
from SALib.test_functions import Ishigami

problem = {"num_vars": 3, "names": ["x1", "x2", "x3"], "bounds": [[-np.pi, np.pi]] * 3}
N = 1024
X = sample.sample(problem, N, calc_second_order=False, seed=20261217)
Y = Ishigami.evaluate(X)
S = analyze.analyze(problem, Y, calc_second_order=False, num_resamples=100, seed=1)
out = {
    "source": "SALib %s: sample.sobol.sample(N=%d, calc_second_order=False, seed=20261217), "
    "test_functions.Ishigami, analyze.sobol.analyze(calc_second_order=False)" % (getattr(SALib, "__version__", "1.6.0"), N),
    "d": 3,
    "y": Y.tolist(),
    "S1": S["S1"].tolist(),
    "ST": S["ST"].tolist(),
    "S1_conf": S["S1_conf"].tolist(),
    "ST_conf": S["ST_conf"].tolist(),
}
path = pathlib.Path(__file__).resolve().parents[2] / "crates/ridelab-study/tests/data/salib_ishigami.json"
path.write_text(json.dumps(out) + "\n")
print("wrote", path, "S1", out["S1"], "ST", out["ST"])
