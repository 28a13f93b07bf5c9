"""Generic compilation of a ridelab vehicle file (TOML) into flat arrays.

Written from the vehicle-file documentation (docs/vehicle-file.md) and the
element laws of crates/ridelab-model/src/elements/: it knows nothing of the
roller preset. Used by the Python peer (peer_py.py) and by the C peer's
header generator (gen_header.py), so both read the numbers from the file.

Units: SI throughout (m, kg, s, N, rad). State layout as ridelab:
y = [q (n DOFs), q_dot (n), internal element states (m) in connection order].
"""

import csv
import math
import tomllib

import numpy as np

# Element codes of the flat arrays; params in PAR columns as listed.
KV = 0  # kelvin_voigt / torsional_kelvin_voigt / hydraulic_mount: k, c, c_h
HPI = 1  # hydro_pneumatic: M, k_e, k_v, c_beta, beta, c_h
SOIL = 2  # elastoplastic_soil: k_sp, k_se, c_se, unilateral (0/1)
TYRE = 3  # bekker_tyre: k_t, c_t, n, K_B = A*(k_c/b + k_phi)
N_STATES = {KV: 0, HPI: 2, SOIL: 1, TYRE: 1}
KIND_NAMES = {
    "kelvin_voigt": KV,
    "torsional_kelvin_voigt": KV,
    "hydraulic_mount": KV,
    "hydro_pneumatic": HPI,
    "elastoplastic_soil": SOIL,
    "bekker_tyre": TYRE,
}


def element_params(el):
    """(code, params[6]) of one element table."""
    kind = el["kind"]
    if kind == "kelvin_voigt":
        return KV, [el["stiffness_n_per_m"], el["damping_n_s_per_m"], 0.0, 0, 0, 0]
    if kind == "torsional_kelvin_voigt":
        return KV, [el["stiffness_n_m_per_rad"], el["damping_n_m_s_per_rad"], 0.0, 0, 0, 0]
    if kind == "hydraulic_mount":
        return KV, [el["stiffness_n_per_m"], el["damping_n_s_per_m"], el["orifice_damping_n_s2_per_m2"], 0, 0, 0]
    if kind == "hydro_pneumatic":
        return HPI, [
            el["surge_mass_kg"],
            el["static_stiffness_n_per_m"],
            el["viscous_stiffness_n_per_m"],
            el["surge_damping"],
            el.get("surge_damping_exponent", 2.0),
            el["orifice_damping_n_s2_per_m2"],
        ]
    if kind == "elastoplastic_soil":
        return SOIL, [
            el["plastic_stiffness_n_per_m"],
            el["elastic_stiffness_n_per_m"],
            el["elastic_damping_n_s_per_m"],
            1.0 if el.get("unilateral", False) else 0.0,
            0,
            0,
        ]
    if kind == "bekker_tyre":
        kb = el["contact_area_m2"] * (el["cohesive_modulus"] / el["contact_width_m"] + el["frictional_modulus"])
        return TYRE, [el["tyre_stiffness_n_per_m"], el["tyre_damping_n_s_per_m"], el["sinkage_exponent"], kb, 0, 0]
    raise ValueError(f"unknown element kind {kind!r}")


class Model:
    """A vehicle file compiled for one mount kind (flat numpy arrays)."""

    def __init__(self, path, mount=None):
        with open(path, "rb") as fh:
            doc = tomllib.load(fh)
        self.doc = doc
        veh = doc["vehicle"]
        g = veh.get("gravity_m_per_s2", 9.81)
        self.track_start_m = veh.get("track_start_m", 0.0)
        bodies = doc["body"]
        dofs = []  # (name, body index, axis)
        for bi, b in enumerate(bodies):
            for axis, key in enumerate(("z", "pitch", "roll")):
                if key in b.get("dofs", {}):
                    dofs.append((b["dofs"][key], bi, axis))
        order = veh.get("dof_order", [])
        if order:
            pos = {name: i for i, name in enumerate(order)}
            dofs.sort(key=lambda d: pos[d[0]])
        self.dof_names = [d[0] for d in dofs]
        index = {(d[1], d[2]): i for i, d in enumerate(dofs)}
        body_index = {b["name"]: i for i, b in enumerate(bodies)}
        n = len(dofs)
        self.n = n
        mass = np.array([[b["mass_kg"], b.get("pitch_inertia_kg_m2", 0.0), b.get("roll_inertia_kg_m2", 0.0)][d[2]]
                         for d, b in ((d, bodies[d[1]]) for d in dofs)])
        self.mass = mass
        self.inv_mass = 1.0 / mass
        self.gravity_q = np.array([-m * g if d[2] == 0 else 0.0 for d, m in zip(dofs, mass)])

        def point_row(bi, x, y):
            row = []
            for axis, c in ((0, 1.0), (1, -x), (2, y)):
                if (bi, axis) in index and (c != 0.0 or axis == 0):
                    row.append((index[(bi, axis)], c))
            return row

        def end_row(e):
            if "body" in e:
                bi = body_index[e["body"]]
                if "rotation" in e:
                    return ("body", [(index[(bi, 1 if e["rotation"] == "pitch" else 2)], 1.0)])
                return ("body", point_row(bi, e.get("x_m", 0.0), e.get("y_m", 0.0)))
            return ("terrain", (e["track"], e.get("x_m", 0.0)))

        replace = {}
        mounts = doc.get("mounts", {})
        if mount is not None and mount != mounts.get("default"):
            variants = mounts.get("variants", {})
            if mount not in variants:
                raise ValueError(f"mount kind {mount!r} not in the file (have {sorted(variants)})")
            replace = variants[mount].get("elements", {})
        self.mount = mount
        conns = doc["connection"]
        nc = len(conns)
        self.conn_names = [c["name"] for c in conns]
        self.up_idx = np.zeros((nc, 3), dtype=np.int64)
        self.up_coef = np.zeros((nc, 3))
        self.lo_idx = np.zeros((nc, 3), dtype=np.int64)
        self.lo_coef = np.zeros((nc, 3))
        self.lo_terrain = np.zeros(nc, dtype=np.int64)  # 1: terrain end
        self.lo_track = np.zeros(nc, dtype=np.int64)  # 0 left, 1 right
        self.lo_x = np.zeros(nc)
        self.kind = np.zeros(nc, dtype=np.int64)
        self.par = np.zeros((nc, 6))
        self.soff = np.zeros(nc, dtype=np.int64)
        self.kind_names = []
        m = 0
        for ci, c in enumerate(conns):
            el = replace.get(c["name"], c["element"])
            self.kind_names.append(el["kind"])
            code, p = element_params(el)
            self.kind[ci] = code
            self.par[ci] = p
            self.soff[ci] = m
            m += N_STATES[code]
            _, up = end_row(c["upper"])
            for k, (i, cf) in enumerate(up):
                self.up_idx[ci, k], self.up_coef[ci, k] = i, cf
            lk, lo = end_row(c["lower"])
            if lk == "body":
                for k, (i, cf) in enumerate(lo):
                    self.lo_idx[ci, k], self.lo_coef[ci, k] = i, cf
            else:
                self.lo_terrain[ci] = 1
                self.lo_track[ci] = 0 if lo[0] == "left" else 1
                self.lo_x[ci] = lo[1]
        self.nc = nc
        self.m = m
        self.n_state = 2 * n + m
        # Loads: rotating eccentrics, F = m_e e w^2 sin(w t + phase).
        loads = doc.get("load", [])
        self.load_idx = np.zeros((len(loads), 3), dtype=np.int64)
        self.load_coef = np.zeros((len(loads), 3))
        self.load_me = np.zeros(len(loads))
        self.load_w = np.zeros(len(loads))
        self.load_phase = np.zeros(len(loads))
        for li, ld in enumerate(loads):
            row = point_row(body_index[ld["body"]], ld.get("x_m", 0.0), ld.get("y_m", 0.0))
            for k, (i, cf) in enumerate(row):
                self.load_idx[li, k], self.load_coef[li, k] = i, cf
            law = ld["law"]
            self.load_me[li] = law["eccentric_moment_kg_m"]
            self.load_w[li] = 2.0 * math.pi * law["frequency_hz"]
            self.load_phase[li] = law.get("phase_rad", 0.0)
        # Responses: (name, DOF index, weighting).
        self.responses = []
        for r in doc.get("response", []):
            if r.get("quantity", "acceleration") != "acceleration":
                continue
            self.responses.append((r["name"], self.dof_names.index(r["dof"]), r.get("weighting")))
        # Dense scatter matrices (generalized force = Gu f - Gl f).
        self.Gu = np.zeros((n, nc))
        self.Gl = np.zeros((n, nc))
        for ci in range(nc):
            for k in range(3):
                self.Gu[self.up_idx[ci, k], ci] += self.up_coef[ci, k]
                self.Gl[self.lo_idx[ci, k], ci] += self.lo_coef[ci, k]
        self.Gload = np.zeros((n, len(loads)))
        for li in range(len(loads)):
            for k in range(3):
                self.Gload[self.load_idx[li, k], li] += self.load_coef[li, k]


def read_terrain(path):
    """Terrain CSV `x_m,left_m,right_m` (metres) -> (x, z[2, N])."""
    with open(path, newline="") as fh:
        rd = csv.reader(fh)
        head = [h.strip() for h in next(rd)]
        if head != ["x_m", "left_m", "right_m"]:
            raise ValueError(f"{path}: header {head}, expected x_m,left_m,right_m")
        rows = [[float(v) for v in r] for r in rd if r]
    a = np.array(rows)
    return np.ascontiguousarray(a[:, 0]), np.ascontiguousarray(a[:, 1:].T)
