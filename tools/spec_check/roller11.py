#!/usr/bin/env python3
"""Independent Python re-computation of the ridelab 11-DOF roller preset.

Implements the preset's physics contract (docs/model-jiao2020.md states its
reading of the model specification) directly from the text, as an oracle for the Rust
engine's tests and as a peer baseline for benchmarks.

Requirements (install before use):
    python3 -m pip install --quiet numpy scipy

Examples:
    python3 roller11.py --equilibrium-all --json
    python3 roller11.py --modal --json
    python3 roller11.py --mount tri --duration 10 --settle 2 --json
    python3 roller11.py --make-terrain terrain_seed1.csv --length 60 --seed 1
    python3 roller11.py --mount hpi --duration 10 --settle 2 \
        --terrain-csv terrain_seed1.csv --json

State vector layout (first-order system, see `Model.state_names`):
    y[0:11]   q  = [z_s, z_c, z_ff, z_rf, z_d, phi_c, phi_rf,
                    theta_c, theta_ff, theta_rf, theta_d]
    y[11:22]  q' (same order)
    then internal element states:
      HPI / PI only: per cab mount 1..4 the pair (v_i, v_dot_i), interleaved
                     [v1, vd1, v2, vd2, v3, vd3, v4, vd4]
      soil halves:   s_kv left, s_kv right
      tyres:         u left, u right
"""

import argparse
import bisect
import json
import math
import sys
import time
import warnings

import numpy as np

G = 9.81

DOF_NAMES = ["z_s", "z_c", "z_ff", "z_rf", "z_d", "phi_c", "phi_rf",
             "theta_c", "theta_ff", "theta_rf", "theta_d"]
IDX = {n: i for i, n in enumerate(DOF_NAMES)}
NQ = 11

# body -> (z index, phi index or None, theta index or None)    [spec sec. 2]
BODY = {
    "s": (IDX["z_s"], None, None),
    "c": (IDX["z_c"], IDX["phi_c"], IDX["theta_c"]),
    "ff": (IDX["z_ff"], None, IDX["theta_ff"]),
    "rf": (IDX["z_rf"], IDX["phi_rf"], IDX["theta_rf"]),
    "d": (IDX["z_d"], None, IDX["theta_d"]),
}

# generalized masses in DOF order                                [spec sec. 2]
MASS = np.array([85.0, 891.0, 2822.0, 4464.0, 4378.0,
                 523.0, 1.2e4,
                 560.0, 1.9e3, 3.1e3, 3.0e3])
# gravity acts on the heave DOFs of every body (CG): Q_z = -m g
GRAV = np.zeros(NQ)
for _b in ("s", "c", "ff", "rf", "d"):
    GRAV[BODY[_b][0]] = -MASS[BODY[_b][0]] * G

# ---------------------------------------------------------------- sec. 3
# Connections: (name, upper, lower). A body point is (body, x, y); the
# ground is ("ground", side, x_c). The roll bushing is special ("roll").
CONNECTIONS = [
    ("seat", ("s", 0.0, 0.0), ("c", 0.383, 0.55)),
    ("mount1_FL", ("c", 0.1, 0.7), ("rf", 0.9, 0.7)),
    ("mount2_FR", ("c", 0.1, -0.68), ("rf", 0.9, -0.68)),
    ("mount3_RL", ("c", -0.524, 0.7), ("rf", 0.136, 0.7)),
    ("mount4_RR", ("c", -0.524, -0.68), ("rf", 0.136, -0.68)),
    ("drum_mount_L", ("ff", 0.0, 0.945), ("d", 0.0, 0.945)),
    ("drum_mount_R", ("ff", 0.0, -0.945), ("d", 0.0, -0.945)),
    ("joint_heave", ("ff", -0.6, 0.0), ("rf", 1.5, 0.0)),
    ("joint_roll", "roll", "roll"),
    ("soil_L", ("d", 0.0, 0.615), ("ground", "L", 2.1)),
    ("soil_R", ("d", 0.0, -0.615), ("ground", "R", 2.1)),
    ("tyre_L", ("rf", -0.76, 0.945), ("ground", "L", -0.76)),
    ("tyre_R", ("rf", -0.76, -0.945), ("ground", "R", -0.76)),
]
NC = len(CONNECTIONS)
C_SEAT, C_M1, C_M2, C_M3, C_M4, C_DL, C_DR, C_JH, C_JR, C_SL, C_SR, C_TL, C_TR = range(NC)
MOUNTS = [C_M1, C_M2, C_M3, C_M4]
FRONT = (C_M1, C_M2)

# ---------------------------------------------------------------- sec. 4
SEAT_K, SEAT_C = 1.2e4, 1.2e2
DRUM_K, DRUM_C = 3.9e6, 2.9e3
JOINT_K, JOINT_C = 2.0e8, 2.0e5
JOINT_KR, JOINT_CR = 2.0e8, 1.0e5

TRI = {"front": dict(k=9.1e5, c=218.0), "rear": dict(k=1.2e5, c=29.0)}
HPI = {"front": dict(M=98.0, k_e=9.1e5, k_v=15.3e5, c_beta=12.4e3, c_h=20e3),
       "rear": dict(M=33.0, k_e=1.2e5, k_v=2.01e5, c_beta=10.7e3, c_h=4.5e3)}
C_AUX = 1.8e3
MOUNT_KINDS = ("tri", "pi", "hi", "ahi", "hpi")

# soil, per half                                                  [4.4]
K_SP, K_SE, C_SE = 141.5e6, 21.15e6, 18.55e3
# tyre on Bekker soil                                             [4.5]
K_T, C_T = 0.5e6, 4.0e3
N_B = 1.01
K_C, K_PHI, B_T, A_T = 0.06e3, 5880e3, 0.58, 0.2
K_B = A_T * (K_C / B_T + K_PHI)
# eccentric                                                       [4.6]
ME_E = 3.93

X_OFFSET = 0.76   # X = 0.76 + x_c + v t                          [sec. 6]


def mount_params(kind):
    """Per-mount parameters (list of 4 dicts) and whether mounts carry state.

    Every mount is written as the general law
        F = k*delta + c*delta' + c_h*|delta'|*delta' [+ k_v*(delta - v)]
    with, for the HPI/PI kinds, M v'' = k_v (delta - v) - c_beta |v'| v'.
    """
    out = []
    for i in MOUNTS:
        side = "front" if i in FRONT else "rear"
        if kind == "tri":
            p = dict(k=TRI[side]["k"], c=TRI[side]["c"], c_h=0.0)
        elif kind == "ahi":
            c = TRI[side]["c"] + (C_AUX if side == "rear" else 0.0)
            p = dict(k=TRI[side]["k"], c=c, c_h=0.0)
        elif kind == "hi":
            p = dict(k=TRI[side]["k"], c=TRI[side]["c"], c_h=HPI[side]["c_h"])
        elif kind in ("hpi", "pi"):
            h = HPI[side]
            p = dict(k=h["k_e"], c=0.0, c_h=(h["c_h"] if kind == "hpi" else 0.0),
                     M=h["M"], k_v=h["k_v"], c_beta=h["c_beta"])
        else:
            raise ValueError("unknown mount kind %r" % kind)
        out.append(p)
    return out, kind in ("hpi", "pi")


# ---------------------------------------------------------------- terrain
class FlatTerrain:
    name = "flat"

    def height(self, side, X):
        return np.zeros_like(np.asarray(X, dtype=float))

    def check_range(self, xmin, xmax):
        pass


class CsvTerrain:
    def __init__(self, path):
        self.name = path
        with open(path) as f:
            header = f.readline().strip().replace(" ", "")
            if header != "x_m,left_m,right_m":
                raise ValueError("terrain CSV header must be x_m,left_m,right_m, got %r" % header)
            data = np.loadtxt(f, delimiter=",", ndmin=2)
        self.x = np.ascontiguousarray(data[:, 0])
        self.tracks = {"L": np.ascontiguousarray(data[:, 1]),
                       "R": np.ascontiguousarray(data[:, 2])}
        if len(self.x) < 2 or np.any(np.diff(self.x) <= 0):
            raise ValueError("terrain CSV: x must be strictly increasing (>= 2 rows)")
        self._xl = self.x.tolist()
        self._hl = {s: h.tolist() for s, h in self.tracks.items()}

    def height_scalar(self, side, X):
        """Same linear interpolation as `height`, for one float X."""
        xl = self._xl
        if X < xl[0] or X > xl[-1]:
            raise ValueError("terrain X=%r outside CSV range [%g, %g]" % (X, xl[0], xl[-1]))
        k = bisect.bisect_right(xl, X) - 1
        if k >= len(xl) - 1:
            k = len(xl) - 2
        h = self._hl[side]
        x0, x1 = xl[k], xl[k + 1]
        return h[k] + (h[k + 1] - h[k]) * ((X - x0) / (x1 - x0))

    def check_range(self, xmin, xmax):
        if xmin < self.x[0] or xmax > self.x[-1]:
            raise ValueError("terrain CSV covers X in [%g, %g] but the run needs [%g, %g]"
                             % (self.x[0], self.x[-1], xmin, xmax))

    def height(self, side, X):
        X = np.asarray(X, dtype=float)
        if np.any(X < self.x[0]) or np.any(X > self.x[-1]):
            raise ValueError("terrain X=%r outside CSV range [%g, %g]"
                             % (X, self.x[0], self.x[-1]))
        return np.interp(X, self.x, self.tracks[side])


def make_terrain(path, length=60.0, seed=1, dx=0.02):
    """Deterministic smooth two-track test profile: a sum of sines with
    seeded phases (numpy default_rng(seed)); wavelengths 0.25 m .. 16 m,
    amplitude growing with wavelength (rough ISO-like slope). Not an ISO 8608
    realisation - only a shared, reproducible input for cross-checks."""
    rng = np.random.default_rng(seed)
    n = int(round(length / dx))
    x = np.arange(n + 1) * dx
    wavelengths = np.array([16.0, 9.0, 5.0, 2.9, 1.7, 1.0, 0.6, 0.38, 0.25])
    cols = []
    for _track in ("L", "R"):
        lam = wavelengths * rng.uniform(0.9, 1.1, size=wavelengths.size)
        amp = 0.012 * (lam / 16.0) ** 0.9
        ph = rng.uniform(0.0, 2 * np.pi, size=wavelengths.size)
        h = np.zeros_like(x)
        for a, l, p in zip(amp, lam, ph):
            h += a * (np.sin(2 * np.pi * x / l + p) - np.sin(p))  # h(0) = 0
        cols.append(h)
    with open(path, "w") as f:
        f.write("x_m,left_m,right_m\n")
        for k in range(n + 1):
            f.write("%.2f,%.12e,%.12e\n" % (k * dx, cols[0][k], cols[1][k]))
    return path


# ---------------------------------------------------------------- model
class Model:
    def __init__(self, mount="tri", terrain=None, speed=0.83, drum_frequency=35.0,
                 eccentric=True):
        self.mount = mount
        self.terrain = terrain if terrain is not None else FlatTerrain()
        self.speed = float(speed)
        self.omega = 2.0 * math.pi * float(drum_frequency)
        self.eccentric = bool(eccentric)
        self.mp, self.has_v = mount_params(mount)

        # kinematic rows: delta_i = A[i] . q + (terrain term);  w = z - x phi + y theta
        A = np.zeros((NC, NQ))
        # generalized force matrix, built independently from the force rule
        # (+F on upper, -F on lower; Q_z = F, Q_phi = -x F, Q_theta = y F)
        Q = np.zeros((NQ, NC))
        self.ground = {}   # connection index -> (side, x_c)
        for i, (_name, up, lo) in enumerate(CONNECTIONS):
            if up == "roll":
                # rotational: delta = theta_rf - theta_ff, +M on ff, -M on rf
                A[i, IDX["theta_rf"]] += 1.0
                A[i, IDX["theta_ff"]] -= 1.0
                Q[IDX["theta_ff"], i] += 1.0
                Q[IDX["theta_rf"], i] -= 1.0
                continue
            for pt, sgn_w, sgn_f in ((lo, +1.0, -1.0), (up, -1.0, +1.0)):
                if pt[0] == "ground":
                    self.ground[i] = (pt[1], pt[2])
                    continue
                b, x, y = pt
                iz, iphi, ith = BODY[b]
                A[i, iz] += sgn_w * 1.0
                Q[iz, i] += sgn_f * 1.0
                if iphi is not None:
                    A[i, iphi] += sgn_w * (-x)
                    Q[iphi, i] += sgn_f * (-x)
                if ith is not None:
                    A[i, ith] += sgn_w * y
                    Q[ith, i] += sgn_f * y
        assert np.array_equal(Q, -A.T), "force rule inconsistent with kinematics"
        self.A = A
        self.Qm = Q

        # linear part (k, c) per connection; nonlinear elements get 0 here
        self.k_lin = np.zeros(NC)
        self.c_lin = np.zeros(NC)
        self.ch = np.zeros(NC)
        for i, (k, c) in ((C_SEAT, (SEAT_K, SEAT_C)), (C_DL, (DRUM_K, DRUM_C)),
                          (C_DR, (DRUM_K, DRUM_C)), (C_JH, (JOINT_K, JOINT_C)),
                          (C_JR, (JOINT_KR, JOINT_CR))):
            self.k_lin[i], self.c_lin[i] = k, c
        for j, i in enumerate(MOUNTS):
            p = self.mp[j]
            self.k_lin[i] = p["k"]
            self.c_lin[i] = p["c"]
            self.ch[i] = p["c_h"]
        self.mounts = np.array(MOUNTS)
        if self.has_v:
            self.kv = np.array([p["k_v"] for p in self.mp])
            self.Mv = np.array([p["M"] for p in self.mp])
            self.cbeta = np.array([p["c_beta"] for p in self.mp])

        # state layout
        self.i_v = 2 * NQ
        self.n_v = 8 if self.has_v else 0
        self.i_s = self.i_v + self.n_v
        self.i_u = self.i_s + 2
        self.n = self.i_u + 2
        self.ground_idx = np.array([C_SL, C_SR, C_TL, C_TR])
        self.ground_side = [self.ground[i][0] for i in self.ground_idx]
        self.ground_xc = np.array([self.ground[i][1] for i in self.ground_idx])
        # sparse rows of A for the scalar fast path (same matrix, same algebra)
        self._rows = [[(j, float(A[i, j])) for j in range(NQ) if A[i, j] != 0.0] for i in range(NC)]
        self._xc = self.ground_xc.tolist()
        self._kl = self.k_lin.tolist()
        self._cl = self.c_lin.tolist()
        self._ch = self.ch.tolist()
        self._mass = MASS.tolist()
        self._grav = GRAV.tolist()
        self._ecc_amp = ME_E * self.omega ** 2

    def state_names(self):
        names = DOF_NAMES + [n + "_dot" for n in DOF_NAMES]
        if self.has_v:
            for j in range(4):
                names += ["v%d" % (j + 1), "v%d_dot" % (j + 1)]
        names += ["s_kv_L", "s_kv_R", "u_L", "u_R"]
        return names

    def track_X(self, t):
        t = np.asarray(t, dtype=float)
        return X_OFFSET + self.ground_xc[:, None] + self.speed * np.atleast_1d(t)[None, :]

    def road(self, t):
        """Terrain heights r at the 4 ground contacts, shape (4, len(t))."""
        X = self.track_X(t)
        return np.vstack([self.terrain.height(s, X[j]) for j, s in enumerate(self.ground_side)])

    def rhs_fast(self, t, y):
        """Scalar (1-D) RHS used by the integrator; identical equations to
        `rhs` (checked against it in `self_test`)."""
        yl = y.tolist()
        q = yl[:NQ]
        qd = yl[NQ:2 * NQ]
        rows = self._rows
        d = [0.0] * NC
        dd = [0.0] * NC
        for i in range(NC):
            s = 0.0
            sd = 0.0
            for j, a in rows[i]:
                s += a * q[j]
                sd += a * qd[j]
            d[i] = s
            dd[i] = sd
        if isinstance(self.terrain, FlatTerrain):
            rSL = rSR = rTL = rTR = 0.0
        else:
            hs = self.terrain.height_scalar
            Xd = X_OFFSET + self._xc[0] + self.speed * t
            Xt = X_OFFSET + self._xc[2] + self.speed * t
            rSL = hs(self.ground_side[0], Xd)
            rSR = hs(self.ground_side[1], X_OFFSET + self._xc[1] + self.speed * t)
            rTL = hs(self.ground_side[2], Xt)
            rTR = hs(self.ground_side[3], X_OFFSET + self._xc[3] + self.speed * t)
        d[C_SL] += rSL
        d[C_SR] += rSR
        d[C_TL] += rTL
        d[C_TR] += rTR
        kl, cl, ch = self._kl, self._cl, self._ch
        F = [kl[i] * d[i] + cl[i] * dd[i] for i in range(NC)]
        out = [0.0] * self.n
        out[:NQ] = qd
        for jm, i in enumerate(MOUNTS):
            F[i] += ch[i] * abs(dd[i]) * dd[i]
        if self.has_v:
            iv = self.i_v
            for jm, i in enumerate(MOUNTS):
                v = yl[iv + 2 * jm]
                vd = yl[iv + 2 * jm + 1]
                spring = self.kv[jm] * (d[i] - v)
                F[i] += spring
                out[iv + 2 * jm] = vd
                out[iv + 2 * jm + 1] = (spring - self.cbeta[jm] * abs(vd) * vd) / self.Mv[jm]
        i_s = self.i_s
        for k, i in enumerate((C_SL, C_SR)):
            skv = yl[i_s + k]
            fsp = K_SP * (d[i] - skv)
            F[i] = fsp
            out[i_s + k] = (fsp - K_SE * skv) / C_SE
        i_u = self.i_u
        for k, (i, rt) in enumerate(((C_TL, rTL), (C_TR, rTR))):
            u = yl[i_u + k]
            w = rt - d[i]          # d = r - w for a ground-lower connection
            wd = -dd[i]
            sink = rt - u
            fs = K_B * sink ** N_B if sink > 0.0 else 0.0
            F[i] = fs
            out[i_u + k] = wd + (fs - K_T * (u - w)) / C_T
        Qg = list(self._grav)
        for i in range(NC):
            Fi = F[i]
            for j, a in rows[i]:
                Qg[j] -= a * Fi          # Q = -A^T F
        if self.eccentric:
            Qg[IDX["z_d"]] += self._ecc_amp * math.sin(self.omega * t)
        mass = self._mass
        for j in range(NQ):
            out[NQ + j] = Qg[j] / mass[j]
        return np.array(out)

    def rhs(self, t, y, eccentric=None, return_forces=False):
        """First-order RHS. y: (n,) or (n, k); t: scalar or (k,)."""
        if eccentric is None:
            eccentric = self.eccentric
        y = np.asarray(y, dtype=float)
        one = y.ndim == 1
        Y = y.reshape(self.n, -1)
        kcol = Y.shape[1]
        q = Y[:NQ]
        qd = Y[NQ:2 * NQ]
        r = self.road(t)                       # (4, k or 1)
        if r.shape[1] != kcol:
            r = np.broadcast_to(r, (4, kcol))

        delta = self.A @ q                     # body part of w_L - w_U
        ddot = self.A @ qd
        delta[self.ground_idx] += r            # ground lower points: + r

        F = self.k_lin[:, None] * delta + self.c_lin[:, None] * ddot
        m = self.mounts
        F[m] += self.ch[m, None] * np.abs(ddot[m]) * ddot[m]

        dY = np.empty_like(Y)
        dY[:NQ] = qd
        if self.has_v:
            v = Y[self.i_v:self.i_v + 8:2]
            vd = Y[self.i_v + 1:self.i_v + 8:2]
            spring = self.kv[:, None] * (delta[m] - v)
            F[m] += spring
            dY[self.i_v:self.i_v + 8:2] = vd
            dY[self.i_v + 1:self.i_v + 8:2] = (spring - self.cbeta[:, None] * np.abs(vd) * vd) / self.Mv[:, None]

        # soil halves: Delta = r - w_drum = delta; F = k_sp (Delta - s_kv)
        skv = Y[self.i_s:self.i_s + 2]
        Fsp = K_SP * (delta[[C_SL, C_SR]] - skv)
        F[[C_SL, C_SR]] = Fsp
        dY[self.i_s:self.i_s + 2] = (Fsp - K_SE * skv) / C_SE

        # tyres: massless node u; s = r - u; F = F_soil(s)
        u = Y[self.i_u:self.i_u + 2]
        rt = r[2:4]
        w_t = -(self.A[[C_TL, C_TR]] @ q)       # w of the tyre points
        wd_t = -(self.A[[C_TL, C_TR]] @ qd)
        sink = rt - u
        Fs = K_B * np.maximum(sink, 0.0) ** N_B
        F[[C_TL, C_TR]] = Fs
        dY[self.i_u:self.i_u + 2] = wd_t + (Fs - K_T * (u - w_t)) / C_T

        Qgen = self.Qm @ F + GRAV[:, None]
        if eccentric:
            tt = np.broadcast_to(np.atleast_1d(np.asarray(t, dtype=float)), (kcol,))
            Qgen[IDX["z_d"]] += ME_E * self.omega ** 2 * np.sin(self.omega * tt)
        dY[NQ:2 * NQ] = Qgen / MASS[:, None]
        out = dY[:, 0] if one else dY
        if return_forces:
            return out, (F[:, 0] if one else F), (delta[:, 0] if one else delta)
        return out

    # ------------------------------------------------------------ sec. 5
    def fd_jacobian(self, t, y, eccentric, rel=1e-6, abs_q=1e-7, abs_v=1e-7):
        n = self.n
        h = np.empty(n)
        for j in range(n):
            base = abs_v if NQ <= j < 2 * NQ or (self.has_v and self.i_v <= j < self.i_s and (j - self.i_v) % 2 == 1) else abs_q
            h[j] = max(rel * abs(y[j]), base)
        Yp = y[:, None] + np.diag(h)
        Ym = y[:, None] - np.diag(h)
        fp = self.rhs(np.full(n, t), Yp, eccentric=eccentric)
        fm = self.rhs(np.full(n, t), Ym, eccentric=eccentric)
        return (fp - fm) / (2 * h[None, :])

    def initial_guess(self):
        y = np.zeros(self.n)
        r = self.road(0.0)[:, 0]
        y[IDX["z_s"]] = y[IDX["z_c"]] = y[IDX["z_rf"]] = y[IDX["z_ff"]] = y[IDX["z_d"]] = -0.01
        y[self.i_u:self.i_u + 2] = r[2:4] - 0.01
        return y

    def equilibrium(self, tol=1e-15, maxit=60):
        y = self.initial_guess()
        hist = []
        for it in range(maxit):
            f = self.rhs(0.0, y, eccentric=False)
            J = self.fd_jacobian(0.0, y, eccentric=False)
            dy = np.linalg.solve(J, -f)
            # damped step if it would make a tyre lose contact
            lam = 1.0
            r = self.road(0.0)[:, 0]
            while True:
                yn = y + lam * dy
                if np.all(r[2:4] - yn[self.i_u:self.i_u + 2] > 0) or lam < 1e-6:
                    break
                lam *= 0.5
            y = yn
            step = np.max(np.abs(lam * dy) / np.maximum(np.abs(y), 1e-3))
            hist.append(float(step))
            if step < tol or (it > 3 and step < 1e-13 and hist[-2] <= 1e-13):
                break
        # two polishing iterations (Newton at convergence is harmless)
        for _ in range(2):
            f = self.rhs(0.0, y, eccentric=False)
            J = self.fd_jacobian(0.0, y, eccentric=False)
            y = y + np.linalg.solve(J, -f)
        y[NQ:2 * NQ] = 0.0   # velocities are exactly zero at rest
        if self.has_v:
            y[self.i_v + 1:self.i_s:2] = 0.0
        f = self.rhs(0.0, y, eccentric=False)
        return y, dict(iterations=len(hist) + 2, step_history=hist,
                       residual_inf=float(np.max(np.abs(f))))

    # ------------------------------------------------------------ sec. 9
    def modal(self, y0):
        J = self.fd_jacobian(0.0, y0, eccentric=False)
        lam = np.linalg.eigvals(J)
        osc = lam[lam.imag > 0]
        osc = osc[np.argsort(np.abs(osc))]
        real = np.sort(lam[np.abs(lam.imag) == 0].real)
        modes = [dict(freq_hz=float(abs(l) / (2 * np.pi)),
                      damped_freq_hz=float(l.imag / (2 * np.pi)),
                      damping_ratio=float(-l.real / abs(l)),
                      re=float(l.real), im=float(l.imag)) for l in osc]
        return modes, [float(x) for x in real]


def equilibrium_report(model, y):
    _, F, delta = model.rhs(0.0, y, eccentric=False, return_forces=True)
    eq = {n: float(y[i]) for i, n in enumerate(DOF_NAMES)}
    internal = {}
    names = model.state_names()
    for i in range(2 * NQ, model.n):
        internal[names[i]] = float(y[i])
    forces = {CONNECTIONS[i][0]: float(F[i]) for i in range(NC)}
    return eq, internal, forces


SPEC_TRI_EQ = {
    "z_s": -0.0877123, "z_c": -0.0254276, "z_ff": -0.00879578, "z_rf": -0.0336104,
    "z_d": -0.00250126, "phi_c": -0.0194651, "phi_rf": -0.0164717,
    "theta_c": -4.58911e-4, "theta_ff": -8.69055e-5, "theta_rf": -8.89227e-5,
    "theta_d": -2.89861e-5,
    "s_kv_L": 2.19152e-3, "s_kv_R": 2.16051e-3, "u_L": -0.0142016, "u_R": -0.0141503,
}
SPEC_TRI_MODES = [1.76, 1.89, 2.24, 4.55, 5.07, 7.27, 8.42, 13.8, 16.3]


def compare_tri_equilibrium(y_report):
    eq, internal = y_report
    rows = []
    allv = dict(eq)
    allv.update(internal)
    for k, ref in SPEC_TRI_EQ.items():
        mine = allv[k]
        rows.append(dict(name=k, spec=ref, python=mine, rel_diff=abs(mine - ref) / abs(ref)))
    return rows


# ------------------------------------------------------------ simulation
def simulate(model, duration, settle, fs=512.0, method="DOP853", rtol=1e-12, atol=1e-14,
             first_step=None, max_step=np.inf):
    from scipy.integrate import solve_ivp
    nsamp = int(round(duration * fs))
    if abs(nsamp / fs - duration) > 1e-12:
        raise ValueError("duration must be a multiple of 1/fs")
    X0 = model.track_X(0.0)
    X1 = model.track_X(duration)
    model.terrain.check_range(float(X0.min()), float(X1.max()))
    y0, eqinfo = model.equilibrium()
    t_k = np.arange(nsamp + 1) / fs
    t_k[-1] = duration
    kw = dict(method=method, rtol=rtol, atol=atol, dense_output=True, max_step=max_step)
    if first_step:
        kw["first_step"] = first_step
    if method in ("Radau", "BDF", "LSODA"):
        kw["jac"] = lambda t, y: model.fd_jacobian(t, y, eccentric=model.eccentric)
    w0 = time.perf_counter()
    # explicit trial stages beyond the stability limit can overflow; the
    # solver rejects those steps, so silence the floating-point warnings
    warnings.filterwarnings("ignore", category=RuntimeWarning)
    sol = solve_ivp(model.rhs_fast, (0.0, duration), y0, **kw)
    wall = time.perf_counter() - w0
    if not sol.success:
        raise RuntimeError("solve_ivp failed: %s" % sol.message)
    Y = sol.sol(t_k)
    Y[:, 0] = y0             # exact initial state at t = 0
    dY = model.rhs(t_k, Y)
    acc = dict(z_s=dY[NQ + IDX["z_s"]], phi_c=dY[NQ + IDX["phi_c"]],
               theta_c=dY[NQ + IDX["theta_c"]])
    sel = (t_k >= settle) & (t_k <= duration)
    rms = {k: float(np.sqrt(np.mean(a[sel] ** 2))) for k, a in acc.items()}
    # soil half forces (diagnostic; spec 4.4 quotes approx. -13 kN .. +87 kN)
    _, F, _ = model.rhs(t_k, Y, return_forces=True)
    diag = dict(
        soil_L_force_min=float(F[C_SL, sel].min()), soil_L_force_max=float(F[C_SL, sel].max()),
        soil_R_force_min=float(F[C_SR, sel].min()), soil_R_force_max=float(F[C_SR, sel].max()),
        tyre_L_force_min=float(F[C_TL, sel].min()), tyre_R_force_min=float(F[C_TR, sel].min()),
        z_d_peak_to_peak=float(np.ptp(Y[IDX["z_d"], sel])),
        z_s_std=float(np.std(Y[IDX["z_s"], sel])),
    )
    stats = dict(method=method, rtol=rtol, atol=atol, nfev=int(sol.nfev), njev=int(sol.njev),
                 nlu=int(sol.nlu), steps=int(len(sol.t) - 1), status=int(sol.status),
                 message=str(sol.message), wall_time_s=wall)
    return dict(rms=rms, n_samples_used=int(sel.sum()), samples_total=int(nsamp + 1),
                solver=stats, diagnostics=diag, equilibrium_info=eqinfo,
                final_state={n: float(v) for n, v in zip(model.state_names(), Y[:, -1])},
                ), (t_k, Y, acc)


def self_test(csv_path=None, n=200, seed=0):
    """Consistency checks of the implementation itself (not of the spec):
    scalar vs vectorised RHS, Q = -A^T (asserted in Model), equilibrium
    residual, and terrain interpolation paths."""
    rng = np.random.default_rng(seed)
    report = {}
    terrains = [("flat", FlatTerrain())]
    if csv_path:
        terrains.append((csv_path, CsvTerrain(csv_path)))
    ok = True
    for tname, ter in terrains:
        for kind in MOUNT_KINDS:
            m = Model(kind, ter)
            y, info = m.equilibrium()
            scale = np.r_[np.full(NQ, 1e-3), np.full(NQ, 0.1), np.full(m.n - 2 * NQ, 1e-3)]
            worst = 0.0
            for k in range(n):
                yy = y + rng.normal(size=y.size) * scale
                t = rng.uniform(0.0, 10.0) if k else 0.0
                a = m.rhs(t, yy)
                b = m.rhs_fast(t, yy)
                worst = max(worst, float(np.max(np.abs(a - b) / (np.abs(a) + 1e-3))))
            good = worst < 1e-9 and info["residual_inf"] < 1e-10
            ok &= good
            report["%s/%s" % (tname, kind)] = dict(rhs_scalar_vs_vector=worst,
                                                   equilibrium_residual=info["residual_inf"], ok=good)
    if csv_path:
        ter = CsvTerrain(csv_path)
        X = rng.uniform(ter.x[0], ter.x[-1], size=1000)
        d = max(abs(ter.height_scalar("L", x) - float(ter.height("L", x))) for x in X)
        report["terrain_interp_scalar_vs_numpy"] = d
        ok &= d < 1e-15
        try:
            ter.height_scalar("L", ter.x[-1] + 1e-9)
            ok = False
        except ValueError:
            report["terrain_out_of_range_is_error"] = True
    report["ok"] = bool(ok)
    return report


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--mount", default="tri", choices=MOUNT_KINDS)
    ap.add_argument("--duration", type=float, default=60.0)
    ap.add_argument("--settle", type=float, default=None,
                    help="start of statistics window (default 5 s, or 0 if duration <= 5 s)")
    ap.add_argument("--speed", type=float, default=0.83)
    ap.add_argument("--drum-frequency", type=float, default=35.0)
    ap.add_argument("--no-eccentric", action="store_true")
    ap.add_argument("--terrain-csv", default=None)
    ap.add_argument("--fs", type=float, default=512.0)
    ap.add_argument("--method", default="DOP853")
    ap.add_argument("--rtol", type=float, default=1e-12)
    ap.add_argument("--atol", type=float, default=1e-14)
    ap.add_argument("--json", action="store_true", help="JSON on stdout")
    ap.add_argument("--equilibrium-only", action="store_true")
    ap.add_argument("--equilibrium-all", action="store_true",
                    help="equilibria of all five mount kinds (+ TRI spec comparison)")
    ap.add_argument("--modal", action="store_true", help="TRI linearisation about equilibrium")
    ap.add_argument("--save-samples", default=None, help="write t, accelerations to .npz")
    ap.add_argument("--self-test", action="store_true",
                    help="internal consistency checks (use with --terrain-csv to include CSV paths)")
    ap.add_argument("--make-terrain", default=None, metavar="FILE")
    ap.add_argument("--length", type=float, default=60.0)
    ap.add_argument("--seed", type=int, default=1)
    a = ap.parse_args(argv)

    if a.make_terrain:
        make_terrain(a.make_terrain, a.length, a.seed)
        print(json.dumps(dict(terrain_csv=a.make_terrain, length=a.length, seed=a.seed, dx=0.02)))
        return 0

    if a.self_test:
        rep = self_test(a.terrain_csv)
        print(json.dumps(rep, indent=1))
        return 0 if rep["ok"] else 1

    terrain = CsvTerrain(a.terrain_csv) if a.terrain_csv else FlatTerrain()
    out = dict(spec="roller-11dof.md", terrain=(a.terrain_csv or "flat"))

    if a.equilibrium_all or a.modal:
        res = {}
        for kind in MOUNT_KINDS:
            m = Model(kind, terrain, a.speed, a.drum_frequency, eccentric=False)
            y, info = m.equilibrium()
            eq, internal, forces = equilibrium_report(m, y)
            res[kind] = dict(equilibrium=eq, internal=internal, static_forces=forces,
                             newton=dict(iterations=info["iterations"], residual_inf=info["residual_inf"]))
            if kind == "tri" and a.terrain_csv is None:
                res[kind]["spec_comparison"] = compare_tri_equilibrium((eq, internal))
                res[kind]["spec_max_rel_diff"] = max(r["rel_diff"] for r in res[kind]["spec_comparison"])
            if kind == "tri" and a.modal:
                modes, real = m.modal(y)
                res[kind]["modes"] = modes
                res[kind]["real_eigenvalues"] = real
                res[kind]["spec_modes_hz"] = SPEC_TRI_MODES
        out["equilibria"] = res
        if a.json:
            print(json.dumps(out, indent=1))
        else:
            rows = res["tri"].get("spec_comparison", [])
            for r in rows:
                print("%-10s spec % .6e  python % .9e  rel %.2e" % (r["name"], r["spec"], r["python"], r["rel_diff"]))
            for mo in res["tri"].get("modes", []):
                print("mode %8.4f Hz  zeta %.4f" % (mo["freq_hz"], mo["damping_ratio"]))
        return 0

    settle = a.settle if a.settle is not None else (5.0 if a.duration > 5.0 else 0.0)
    m = Model(a.mount, terrain, a.speed, a.drum_frequency, eccentric=not a.no_eccentric)
    y0, info = m.equilibrium()
    eq, internal, forces = equilibrium_report(m, y0)
    out.update(mount=a.mount, duration=a.duration, settle=settle, speed=a.speed,
               drum_frequency=a.drum_frequency, eccentric=not a.no_eccentric, fs=a.fs,
               equilibrium=eq, internal_static=internal, static_forces=forces)
    if True:   # linearisation about this mount kind's equilibrium (eccentric off)
        modes, real = m.modal(y0)
        out["modes_hz"] = [mo["freq_hz"] for mo in modes]
        out["modes_damping_ratio"] = [mo["damping_ratio"] for mo in modes]
    if not a.equilibrium_only:
        w0 = time.perf_counter()
        res, (t_k, Y, acc) = simulate(m, a.duration, settle, a.fs, a.method, a.rtol, a.atol)
        res["wall_time_total_s"] = time.perf_counter() - w0
        out.update(res)
        if a.save_samples:
            np.savez(a.save_samples, t=t_k, **{"a_" + k: v for k, v in acc.items()})
    if a.json:
        print(json.dumps(out, indent=1))
    else:
        for k in ("rms", "solver"):
            if k in out:
                print(k, out[k])
    return 0


if __name__ == "__main__":
    sys.exit(main())
