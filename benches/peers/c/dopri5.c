/* DOPRI5 as ridelab runs it; see dopri5.h. Coefficients: Dormand & Prince,
 * J. Comp. Appl. Math. 6 (1980); controller and continuous extension after
 * Hairer, Norsett, Wanner, Solving ODEs I, sec. II.4-II.6. */
#include "dopri5.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#define C2 (1.0 / 5.0)
#define C3 (3.0 / 10.0)
#define C4 (4.0 / 5.0)
#define C5 (8.0 / 9.0)
#define A21 (1.0 / 5.0)
#define A31 (3.0 / 40.0)
#define A32 (9.0 / 40.0)
#define A41 (44.0 / 45.0)
#define A42 (-56.0 / 15.0)
#define A43 (32.0 / 9.0)
#define A51 (19372.0 / 6561.0)
#define A52 (-25360.0 / 2187.0)
#define A53 (64448.0 / 6561.0)
#define A54 (-212.0 / 729.0)
#define A61 (9017.0 / 3168.0)
#define A62 (-355.0 / 33.0)
#define A63 (46732.0 / 5247.0)
#define A64 (49.0 / 176.0)
#define A65 (-5103.0 / 18656.0)
#define A71 (35.0 / 384.0)
#define A73 (500.0 / 1113.0)
#define A74 (125.0 / 192.0)
#define A75 (-2187.0 / 6784.0)
#define A76 (11.0 / 84.0)
#define E1 (71.0 / 57600.0)
#define E3 (-71.0 / 16695.0)
#define E4 (71.0 / 1920.0)
#define E5 (-17253.0 / 339200.0)
#define E6 (22.0 / 525.0)
#define E7 (-1.0 / 40.0)
#define D1 (-12715105075.0 / 11282082432.0)
#define D3 (87487479700.0 / 32700410799.0)
#define D4 (-10690763975.0 / 1880347072.0)
#define D5 (701980252875.0 / 199316789632.0)
#define D6 (-1453857185.0 / 822651844.0)
#define D7 (69997945.0 / 29380423.0)

static double initial_step(int n, const double *y, const double *f0, double rtol, double atol, double span) {
  double dy = 0.0, df = 0.0;
  for (int i = 0; i < n; i++) {
    double sc = atol + rtol * fabs(y[i]);
    dy += (y[i] / sc) * (y[i] / sc);
    df += (f0[i] / sc) * (f0[i] / sc);
  }
  double nn = n > 0 ? (double)n : 1.0;
  dy = sqrt(dy / nn);
  df = sqrt(df / nn);
  double h = (dy < 1e-5 || df < 1e-5) ? 1e-6 : 0.01 * dy / df;
  h = fmin(h, fmax(span, 1e-12));
  return fmin(h, 1e-3);
}

int dopri5_integrate(int n, ode_rhs f, void *ctx, double t0, double *y, double t_end, double dt_sample,
                     const dopri5_options *opt, ode_observe obs, void *octx, dopri5_stats *st) {
  memset(st, 0, sizeof *st);
  if (!(dt_sample > 0.0) || !(t_end >= t0)) return -1;
  double *w = calloc((size_t)n * 16, sizeof(double));
  if (!w) return -1;
  double *k1 = w, *k2 = w + n, *k3 = w + 2 * n, *k4 = w + 3 * n, *k5 = w + 4 * n, *k6 = w + 5 * n,
         *k7 = w + 6 * n, *yt = w + 7 * n, *yn = w + 8 * n, *r0 = w + 9 * n, *r1 = w + 10 * n,
         *r2 = w + 11 * n, *r3 = w + 12 * n, *r4 = w + 13 * n, *yi = w + 14 * n;
  int rc = 0;
  uint64_t ks = 0;
  double t = t0;
  if (obs && obs(octx, t0, y)) { rc = -5; goto done; }
  ks = 1;
  f(ctx, t, y, k1);
  st->rhs_evaluations++;
  double h, rtol = 0.0, atol = 0.0;
  int fixed = opt->fixed;
  if (fixed) {
    h = opt->h_fixed;
    if (!(h > 0.0)) { rc = -1; goto done; }
  } else {
    rtol = opt->rtol;
    atol = opt->atol;
    if (!(rtol > 0.0 && atol > 0.0)) { rc = -1; goto done; }
    h = initial_step(n, y, k1, rtol, atol, t_end - t0);
  }
  h = fmin(h, opt->max_step);
  double facold = 1e-4;
  int reject = 0;
  while (t < t_end) {
    if (st->steps >= opt->max_steps) { rc = -2; goto done; }
    int last = t + h >= t_end - 1e-12 * fmax(fabs(t_end), 1.0);
    if (last) h = t_end - t;
    if (h < 1e-14 * fmax(fabs(t), 1.0)) { rc = -3; goto done; }
    st->steps++;
    for (int i = 0; i < n; i++) yt[i] = y[i] + h * A21 * k1[i];
    f(ctx, t + C2 * h, yt, k2);
    for (int i = 0; i < n; i++) yt[i] = y[i] + h * (A31 * k1[i] + A32 * k2[i]);
    f(ctx, t + C3 * h, yt, k3);
    for (int i = 0; i < n; i++) yt[i] = y[i] + h * (A41 * k1[i] + A42 * k2[i] + A43 * k3[i]);
    f(ctx, t + C4 * h, yt, k4);
    for (int i = 0; i < n; i++) yt[i] = y[i] + h * (A51 * k1[i] + A52 * k2[i] + A53 * k3[i] + A54 * k4[i]);
    f(ctx, t + C5 * h, yt, k5);
    for (int i = 0; i < n; i++)
      yt[i] = y[i] + h * (A61 * k1[i] + A62 * k2[i] + A63 * k3[i] + A64 * k4[i] + A65 * k5[i]);
    f(ctx, t + h, yt, k6);
    for (int i = 0; i < n; i++)
      yn[i] = y[i] + h * (A71 * k1[i] + A73 * k3[i] + A74 * k4[i] + A75 * k5[i] + A76 * k6[i]);
    f(ctx, t + h, yn, k7);
    st->rhs_evaluations += 6;
    double err = 0.0;
    if (!fixed) {
      double sum = 0.0;
      for (int i = 0; i < n; i++) {
        double e = h * (E1 * k1[i] + E3 * k3[i] + E4 * k4[i] + E5 * k5[i] + E6 * k6[i] + E7 * k7[i]);
        double sc = atol + rtol * fmax(fabs(y[i]), fabs(yn[i]));
        sum += (e / sc) * (e / sc);
      }
      err = sqrt(sum / (double)n);
      if (!isfinite(err)) {
        st->rejected++;
        h *= 0.1;
        reject = 1;
        continue;
      }
    }
    if (err <= 1.0) {
      for (int i = 0; i < n; i++) {
        double dy = yn[i] - y[i];
        double bspl = h * k1[i] - dy;
        r0[i] = y[i];
        r1[i] = dy;
        r2[i] = bspl;
        r3[i] = dy - h * k7[i] - bspl;
        r4[i] = h * (D1 * k1[i] + D3 * k3[i] + D4 * k4[i] + D5 * k5[i] + D6 * k6[i] + D7 * k7[i]);
      }
      double t_new = last ? t_end : t + h;
      for (;;) {
        double ts = t0 + (double)ks * dt_sample;
        if (!(ts <= t_new + 1e-9 * dt_sample && ts <= t_end + 1e-9 * dt_sample)) break;
        double th = (ts - t) / h;
        th = th < 0.0 ? 0.0 : (th > 1.0 ? 1.0 : th);
        double t1 = 1.0 - th;
        for (int i = 0; i < n; i++) yi[i] = r0[i] + th * (r1[i] + t1 * (r2[i] + th * (r3[i] + t1 * r4[i])));
        if (obs && obs(octx, ts, yi)) { rc = -5; goto done; }
        ks++;
      }
      memcpy(y, yn, sizeof(double) * (size_t)n);
      double *tmp = k1;
      k1 = k7;
      k7 = tmp;
      t = t_new;
      st->accepted++;
      for (int i = 0; i < n; i++)
        if (!isfinite(y[i]) || fabs(y[i]) > opt->blow_up) { rc = -4; goto done; }
      if (!fixed) {
        double fac11 = pow(err, 0.2 - 0.04 * 0.75);
        double fac = fac11 / pow(facold, 0.04) / 0.9;
        fac = fac < 0.1 ? 0.1 : (fac > 5.0 ? 5.0 : fac);
        facold = fmax(err, 1e-4);
        double hnew = fmin(h / fac, opt->max_step);
        if (reject) hnew = fmin(hnew, h);
        reject = 0;
        h = hnew;
      }
    } else {
      st->rejected++;
      double fac11 = pow(err, 0.2 - 0.04 * 0.75);
      h /= fmin(fac11 / 0.9, 10.0);
      reject = 1;
    }
  }
done:
  free(w);
  return rc;
}
