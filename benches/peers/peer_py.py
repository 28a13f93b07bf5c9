"""Python peer: the vehicle file's equations integrated by scipy's solve_ivp.

    python peer_py.py --vehicle roller.toml --mount hpi --terrain-csv road.csv \
        --duration 10 --method RK45 --rhs numba --rtol 1e-6 --atol 1e-9 \
        --sample-rate 512 --speed 0.83 --out samples.csv

The model is compiled generically from the vehicle file (vehicle_model.py):
bodies, connections and element laws, state y = [q, q_dot, internal], the
terrain point of a ground end at track_start_m + x + v t with linear
interpolation of the CSV, static equilibrium (Newton, loads off, terrain
frozen at t = 0, velocities zero) as the initial state. Two right-hand
sides with the same equations: `numpy` (vectorised over connections) and
`numba` (@njit loops over the flat arrays). Writes the response
accelerations sampled at t_k = k/fs (m/s^2, rad/s^2) as CSV and prints a
JSON line with the timing and solver counters on stdout.
"""

import argparse
import json
import sys
import time

import numpy as np
from scipy.integrate import solve_ivp, RK45, DOP853, LSODA, Radau

from vehicle_model import KV, HPI, SOIL, TYRE, Model, read_terrain


# ---------------------------------------------------------------- numpy RHS
class NumpyRhs:
    """Vectorised numpy right-hand side over the connection arrays."""

    def __init__(self, md, X, Z, speed, loads_on=True):
        self.md, self.X, self.Z, self.v, self.loads_on = md, X, Z, speed, loads_on
        self.n = md.n
        self.ter = np.nonzero(md.lo_terrain == 1)[0]
        self.ter_x = md.track_start_m + md.lo_x[self.ter]
        self.ter_track = md.lo_track[self.ter]
        self.lin = np.nonzero(md.kind == KV)[0]
        self.hpi = np.nonzero(md.kind == HPI)[0]
        self.soil = np.nonzero(md.kind == SOIL)[0]
        self.tyre = np.nonzero(md.kind == TYRE)[0]
        P = md.par
        self.lin_k, self.lin_c, self.lin_ch = P[self.lin, 0], P[self.lin, 1], P[self.lin, 2]
        self.h_M, self.h_ke, self.h_kv, self.h_cb, self.h_beta, self.h_ch = (P[self.hpi, j] for j in range(6))
        self.h_o = md.soff[self.hpi]
        self.h_beta2 = bool(np.all(self.h_beta == 2.0))
        self.s_ksp, self.s_kse, self.s_cse, self.s_uni = (P[self.soil, j] for j in range(4))
        self.s_o = md.soff[self.soil]
        self.t_kt, self.t_ct, self.t_n, self.t_kb = (P[self.tyre, j] for j in range(4))
        self.t_o = md.soff[self.tyre]

    def terrain(self, t, xs_off, tracks):
        X, Z = self.X, self.Z
        xs = xs_off + self.v * t
        i = np.clip(np.searchsorted(X, xs, side="right") - 1, 0, len(X) - 2)
        x0, x1 = X[i], X[i + 1]
        z0, z1 = Z[tracks, i], Z[tracks, i + 1]
        slope = (z1 - z0) / (x1 - x0)
        xc = np.clip(xs, X[0], X[-1])
        return z0 + slope * (xc - x0), np.where(xs == xc, slope, 0.0) * self.v

    def __call__(self, t, y):
        md, n = self.md, self.n
        q, qd, e = y[:n], y[n:2 * n], y[2 * n:]
        wu = (md.up_coef * q[md.up_idx]).sum(1)
        wud = (md.up_coef * qd[md.up_idx]).sum(1)
        wl = (md.lo_coef * q[md.lo_idx]).sum(1)
        wld = (md.lo_coef * qd[md.lo_idx]).sum(1)
        if len(self.ter):
            z, zd = self.terrain(t, self.ter_x, self.ter_track)
            wl[self.ter], wld[self.ter] = z, zd
        delta, dd = wl - wu, wld - wud
        f = np.empty(md.nc)
        de = np.empty(md.m)
        L = self.lin
        f[L] = self.lin_k * delta[L] + self.lin_c * dd[L] + self.lin_ch * np.abs(dd[L]) * dd[L]
        H = self.hpi
        if len(H):
            o = self.h_o
            v, vd = e[o], e[o + 1]
            visc = self.h_kv * (delta[H] - v)
            if self.h_beta2:
                loss = self.h_cb * np.abs(vd) * vd
            else:
                loss = self.h_cb * np.abs(vd) ** self.h_beta * np.sign(vd)
            de[o] = vd
            de[o + 1] = (visc - loss) / self.h_M
            f[H] = self.h_ke * delta[H] + visc + self.h_ch * np.abs(dd[H]) * dd[H]
        S = self.soil
        if len(S):
            s = e[self.s_o]
            fs = self.s_ksp * (delta[S] - s)
            fs = np.where((self.s_uni > 0) & (fs < 0.0), 0.0, fs)
            de[self.s_o] = (fs - self.s_kse * s) / self.s_cse
            f[S] = fs
        T = self.tyre
        if len(T):
            u = e[self.t_o]
            sink = wl[T] - u
            ft = np.where(sink > 0.0, self.t_kb * np.maximum(sink, 0.0) ** self.t_n, 0.0)
            de[self.t_o] = wud[T] + (ft - self.t_kt * (u - wu[T])) / self.t_ct
            f[T] = ft
        acc = md.gravity_q + md.Gu @ f - md.Gl @ f
        if self.loads_on and len(md.load_me):
            w = md.load_w
            acc = acc + md.Gload @ (md.load_me * w * w * np.sin(w * t + md.load_phase))
        acc *= md.inv_mass
        return np.concatenate((qd, acc, de))


# ---------------------------------------------------------------- numba RHS
def make_numba_rhs(md, X, Z, speed, loads_on=True):
    """A numba-compiled RHS over packed flat arrays; returns f(t, y)."""
    from numba import njit

    nc = md.nc
    iconn = np.zeros((nc, 10), dtype=np.int64)
    fconn = np.zeros((nc, 13))
    iconn[:, 0:3], iconn[:, 3:6] = md.up_idx, md.lo_idx
    iconn[:, 6], iconn[:, 7], iconn[:, 8], iconn[:, 9] = md.lo_terrain, md.lo_track, md.kind, md.soff
    fconn[:, 0:3], fconn[:, 3:6], fconn[:, 6], fconn[:, 7:13] = md.up_coef, md.lo_coef, md.lo_x, md.par
    nl = len(md.load_me)
    iload = np.ascontiguousarray(md.load_idx)
    fload = np.zeros((nl, 6))
    fload[:, 0:3], fload[:, 3], fload[:, 4], fload[:, 5] = md.load_coef, md.load_me, md.load_w, md.load_phase
    n, ts = md.n, md.track_start_m
    inv_mass, grav = md.inv_mass.copy(), md.gravity_q.copy()
    lon = 1 if loads_on else 0

    @njit(cache=False, fastmath=False)
    def rhs(t, y, n, iconn, fconn, iload, fload, inv_mass, grav, X, Z, ts, v, lon):
        dy = np.empty(y.shape[0])
        e0 = 2 * n
        for i in range(n):
            dy[i] = y[n + i]
            dy[n + i] = grav[i]
        nx = X.shape[0]
        for c in range(iconn.shape[0]):
            wu = 0.0
            wud = 0.0
            for k in range(3):
                wu += fconn[c, k] * y[iconn[c, k]]
                wud += fconn[c, k] * y[n + iconn[c, k]]
            if iconn[c, 6] == 1:
                x = ts + fconn[c, 6] + v * t
                tr = iconn[c, 7]
                i = np.searchsorted(X, x, side="right") - 1
                if i < 0:
                    i = 0
                if i > nx - 2:
                    i = nx - 2
                slope = (Z[tr, i + 1] - Z[tr, i]) / (X[i + 1] - X[i])
                xc = min(max(x, X[0]), X[nx - 1])
                wl = Z[tr, i] + slope * (xc - X[i])
                wld = slope * v if x == xc else 0.0
            else:
                wl = 0.0
                wld = 0.0
                for k in range(3):
                    wl += fconn[c, 3 + k] * y[iconn[c, 3 + k]]
                    wld += fconn[c, 3 + k] * y[n + iconn[c, 3 + k]]
            d = wl - wu
            dd = wld - wud
            kind = iconn[c, 8]
            o = e0 + iconn[c, 9]
            p0, p1, p2, p3, p4, p5 = fconn[c, 7], fconn[c, 8], fconn[c, 9], fconn[c, 10], fconn[c, 11], fconn[c, 12]
            if kind == 0:
                f = p0 * d + p1 * dd + p2 * abs(dd) * dd
            elif kind == 1:
                vv = y[o]
                vd = y[o + 1]
                visc = p2 * (d - vv)
                if p4 == 2.0:
                    loss = p3 * abs(vd) * vd
                else:
                    loss = p3 * abs(vd) ** p4 * np.sign(vd)
                dy[o] = vd
                dy[o + 1] = (visc - loss) / p0
                f = p1 * d + visc + p5 * abs(dd) * dd
            elif kind == 2:
                s = y[o]
                f = p0 * (d - s)
                if p3 > 0.0 and f < 0.0:
                    f = 0.0
                dy[o] = (f - p1 * s) / p2
            else:
                u = y[o]
                sink = wl - u
                f = p3 * sink ** p2 if sink > 0.0 else 0.0
                dy[o] = wud + (f - p0 * (u - wu)) / p1
            for k in range(3):
                dy[n + iconn[c, k]] += fconn[c, k] * f
            if iconn[c, 6] == 0:
                for k in range(3):
                    dy[n + iconn[c, 3 + k]] -= fconn[c, 3 + k] * f
        if lon == 1:
            for li in range(iload.shape[0]):
                w = fload[li, 4]
                fl = fload[li, 3] * w * w * np.sin(w * t + fload[li, 5])
                for k in range(3):
                    dy[n + iload[li, k]] += fload[li, k] * fl
        for i in range(n):
            dy[n + i] *= inv_mass[i]
        return dy

    Xc, Zc = np.ascontiguousarray(X), np.ascontiguousarray(Z)
    args = (n, iconn, fconn, iload, fload, inv_mass, grav, Xc, Zc, ts, float(speed), lon)
    rhs(0.0, np.zeros(md.n_state), *args)  # compile outside the timed region

    def f(t, y):
        return rhs(t, y, *args)

    return f


# ---------------------------------------------------------------- equilibrium
def initial_guess(md, X, Z):
    """q = 0, velocities 0, element states from each element's rest guess."""
    y = np.zeros(md.n_state)
    for c in range(md.nc):
        if md.lo_terrain[c]:
            x = md.track_start_m + md.lo_x[c]
            wl = float(np.interp(x, X, Z[md.lo_track[c]]))
        else:
            wl = 0.0
        o = 2 * md.n + md.soff[c]
        p = md.par[c]
        if md.kind[c] == HPI:
            y[o], y[o + 1] = wl, 0.0
        elif md.kind[c] == SOIL:
            y[o] = 0.0 if (p[3] > 0 and wl < 0) else p[0] * wl / (p[0] + p[1])
        elif md.kind[c] == TYRE:
            y[o] = min(p[3] * wl / (p[0] + p[3]), wl - 1e-4)
    return y


def equilibrium(md, X, Z, rhs_static):
    """Damped Newton on f(0, y) = 0 with a central-difference Jacobian."""
    y = initial_guess(md, X, Z)
    for it in range(100):
        f0 = rhs_static(0.0, y)
        J = np.empty((md.n_state, md.n_state))
        for j in range(md.n_state):
            h = 1e-6 * max(abs(y[j]), 1e-3)
            yp, ym = y.copy(), y.copy()
            yp[j] += h
            ym[j] -= h
            J[:, j] = (rhs_static(0.0, yp) - rhs_static(0.0, ym)) / (2 * h)
        step = np.linalg.solve(J, -f0)
        lam = 1.0
        while lam > 1e-6:
            trial = y + lam * step
            if np.linalg.norm(np.linalg.solve(J, -rhs_static(0.0, trial))) <= (1 - lam / 4) * np.linalg.norm(step) \
                    or np.linalg.norm(step) < 1e-12:
                break
            lam *= 0.5
        y = trial
        if np.linalg.norm(step) <= 1e-13 * (1 + np.linalg.norm(y)):
            return y, it + 1
    raise RuntimeError("equilibrium did not converge")


# ---------------------------------------------------------------- driver
METHODS = {"RK45": RK45, "DOP853": DOP853, "LSODA": LSODA, "Radau": Radau}


def counting(cls):
    """The scipy solver class with a counter of accepted steps."""

    class Counting(cls):
        steps = 0

        def _step_impl(self):
            Counting.steps += 1
            return super()._step_impl()

    Counting.__name__ = cls.__name__
    return Counting


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--vehicle", required=True, help="vehicle TOML (ridelab preset export)")
    ap.add_argument("--mount", default=None, help="mount kind (a [mounts.variants] key)")
    ap.add_argument("--terrain-csv", required=True, help="terrain CSV x_m,left_m,right_m (m)")
    ap.add_argument("--duration", type=float, default=10.0, help="simulated time, s")
    ap.add_argument("--speed", type=float, default=0.83, help="travel speed, m/s")
    ap.add_argument("--sample-rate", type=float, default=512.0, help="output sample rate, Hz")
    ap.add_argument("--method", default="RK45", choices=sorted(METHODS))
    ap.add_argument("--rhs", default="numba", choices=["numpy", "numba"])
    ap.add_argument("--rtol", type=float, default=1e-6)
    ap.add_argument("--atol", type=float, default=1e-9)
    ap.add_argument("--out", required=True, help="CSV of sampled response accelerations")
    a = ap.parse_args(argv)

    md = Model(a.vehicle, a.mount)
    X, Z = read_terrain(a.terrain_csv)
    need_hi = md.track_start_m + md.lo_x[md.lo_terrain == 1].max() + a.speed * a.duration
    need_lo = md.track_start_m + md.lo_x[md.lo_terrain == 1].min()
    if need_lo < X[0] or need_hi > X[-1]:
        sys.exit(f"terrain covers {X[0]}..{X[-1]} m, the run needs {need_lo}..{need_hi} m")
    static = NumpyRhs(md, X, Z, 0.0, loads_on=False)
    y0, iters = equilibrium(md, X, Z, static)
    if a.rhs == "numpy":
        fun = NumpyRhs(md, X, Z, a.speed)
    else:
        fun = make_numba_rhs(md, X, Z, a.speed)
    ns = int(np.floor(a.duration * a.sample_rate + 1e-9)) + 1
    t_eval = np.arange(ns) * (1.0 / a.sample_rate)
    t_eval[-1] = min(t_eval[-1], a.duration)
    cls = counting(METHODS[a.method])
    t0 = time.perf_counter()
    c0 = time.process_time()
    sol = solve_ivp(fun, (0.0, a.duration), y0, method=cls, t_eval=t_eval, rtol=a.rtol, atol=a.atol)
    wall = time.perf_counter() - t0
    cpu = time.process_time() - c0
    if not sol.success:
        sys.exit(f"solve_ivp failed: {sol.message}")
    # Accelerations from the equations of motion at the sampled states.
    idx = [r[1] for r in md.responses]
    acc = np.empty((len(t_eval), len(idx)))
    for k in range(len(t_eval)):
        acc[k] = fun(t_eval[k], sol.y[:, k])[md.n + np.array(idx)]
    with open(a.out, "w") as fh:
        fh.write("t," + ",".join(r[0] for r in md.responses) + "\n")
        for k in range(len(t_eval)):
            fh.write(repr(float(t_eval[k])) + "," + ",".join(repr(float(v)) for v in acc[k]) + "\n")
    print(json.dumps({
        "peer": f"python-{a.rhs}", "method": a.method, "rtol": a.rtol, "atol": a.atol,
        "duration_s": a.duration, "steps": cls.steps, "rhs_evaluations": int(sol.nfev),
        "jacobians": int(sol.njev), "lu": int(sol.nlu), "wall_time_s": wall, "cpu_time_s": cpu,
        "equilibrium_iterations": iters, "equilibrium": dict(zip(md.dof_names, map(float, y0[:md.n]))),
    }))


if __name__ == "__main__":
    main()
