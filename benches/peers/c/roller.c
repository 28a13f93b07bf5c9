/* C peer: the 11-DOF roller's equations written out by hand, numbers from
 * the vehicle file via the generated params.h (gen_header.py), integrated
 * with dopri5.c (ridelab's scheme). Same state layout as ridelab:
 * y = [q (11), q_dot (11), internal states in connection order].
 *
 *   roller --terrain-csv road.csv --duration 60 [--speed 0.83]
 *          [--sample-rate 512] [--rtol 1e-6] [--atol 1e-9] [--fixed-step H]
 *          [--repeat N] [--out samples.csv] [--rhs-bench N_EVALS]
 *
 * Prints one JSON line (timing, counters): `wall_time_s` and `cpu_time_s`
 * are the integration with its sampling from the equilibrium state (best
 * of --repeat), the equilibrium timed apart (`equilibrium_*_time_s`); writes the response
 * accelerations at t_k = k/fs (m/s^2, rad/s^2) to --out. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "dopri5.h"
#include "params.h"

#define N 11
#if CAB_HPI
#define NE 12
#define S_SOIL 8
#else
#define NE 4
#define S_SOIL 0
#endif
#define NS (2 * N + NE)
enum { ZS, ZC, ZFF, ZRF, ZD, PHC, PHRF, THC, THFF, THRF, THD };

typedef struct {
  const double *x, *z[2];
  long n;
  double x0, dx;
  double speed;
  int loads_on;
} Model;

/* Linear interpolation of track tr at x: elevation (m) and slope (m/m), as
 * ridelab's Profile::elevation_and_slope (the segment fixed by the sample
 * positions; constant beyond the ends with slope 0). */
static inline void terrain(const Model *m, int tr, double x, double *z, double *dz) {
  long n = m->n, i;
  double f = (x - m->x0) / m->dx;
  i = f <= 0.0 ? 0 : (long)f;
  if (i > n - 2) i = n - 2;
  while (i > 0 && x < m->x[i]) i--;
  while (i + 2 < n && x >= m->x[i + 1]) i++;
  const double *zz = m->z[tr];
  double slope = (zz[i + 1] - zz[i]) / (m->x[i + 1] - m->x[i]);
  double xc = x < m->x[0] ? m->x[0] : (x > m->x[n - 1] ? m->x[n - 1] : x);
  *z = zz[i] + slope * (xc - m->x[i]);
  *dz = x == xc ? slope : 0.0;
}

/* Point displacements w = z - x*phi + y*theta of each body. */
#define W_CAB(v, X, Y) ((v)[ZC] + (-(X)) * (v)[PHC] + (Y) * (v)[THC])
#define W_FF(v, Y) ((v)[ZFF] + (Y) * (v)[THFF])
#define W_RF(v, X, Y) ((v)[ZRF] + (-(X)) * (v)[PHRF] + (Y) * (v)[THRF])
#define W_D(v, Y) ((v)[ZD] + (Y) * (v)[THD])
#define ADD_CAB(a, X, Y, F) ((a)[ZC] += (F), (a)[PHC] += (-(X)) * (F), (a)[THC] += (Y) * (F))
#define ADD_FF(a, Y, F) ((a)[ZFF] += (F), (a)[THFF] += (Y) * (F))
#define ADD_RF(a, X, Y, F) ((a)[ZRF] += (F), (a)[PHRF] += (-(X)) * (F), (a)[THRF] += (Y) * (F))
#define ADD_D(a, Y, F) ((a)[ZD] += (F), (a)[THD] += (Y) * (F))

static void rhs(void *ctx, double t, const double *y, double *dy) {
  const Model *m = ctx;
  const double *q = y, *qd = y + N, *e = y + 2 * N;
  double *acc = dy + N, *de = dy + 2 * N;
  for (int i = 0; i < N; i++) dy[i] = qd[i];
  acc[ZS] = -MASS_Z_S * GRAVITY;
  acc[ZC] = -MASS_Z_C * GRAVITY;
  acc[ZFF] = -MASS_Z_FF * GRAVITY;
  acc[ZRF] = -MASS_Z_RF * GRAVITY;
  acc[ZD] = -MASS_Z_D * GRAVITY;
  for (int i = 5; i < N; i++) acc[i] = 0.0;
  double d, dd, f;
  /* 0: seat suspension, seat (z) on the cab. */
  d = W_CAB(q, C0_LX, C0_LY) - q[ZS];
  dd = W_CAB(qd, C0_LX, C0_LY) - qd[ZS];
  f = C0_P0 * d + C0_P1 * dd;
  acc[ZS] += f;
  ADD_CAB(acc, C0_LX, C0_LY, -f);
  /* 1-4: cab mounts, cab on the rear frame. */
#if CAB_HPI
#define MOUNT(I, S)                                                                  \
  d = W_RF(q, C##I##_LX, C##I##_LY) - W_CAB(q, C##I##_UX, C##I##_UY);                \
  dd = W_RF(qd, C##I##_LX, C##I##_LY) - W_CAB(qd, C##I##_UX, C##I##_UY);             \
  {                                                                                  \
    double visc = C##I##_P2 * (d - e[S]);                                            \
    double loss = C##I##_P3 * fabs(e[S + 1]) * e[S + 1];                             \
    de[S] = e[S + 1];                                                                \
    de[S + 1] = (visc - loss) / C##I##_P0;                                           \
    f = C##I##_P1 * d + visc + C##I##_P5 * fabs(dd) * dd;                            \
  }                                                                                  \
  ADD_CAB(acc, C##I##_UX, C##I##_UY, f);                                             \
  ADD_RF(acc, C##I##_LX, C##I##_LY, -f);
#else
#define MOUNT(I, S)                                                                  \
  d = W_RF(q, C##I##_LX, C##I##_LY) - W_CAB(q, C##I##_UX, C##I##_UY);                \
  dd = W_RF(qd, C##I##_LX, C##I##_LY) - W_CAB(qd, C##I##_UX, C##I##_UY);             \
  f = C##I##_P0 * d + C##I##_P1 * dd + C##I##_P2 * fabs(dd) * dd;                    \
  ADD_CAB(acc, C##I##_UX, C##I##_UY, f);                                             \
  ADD_RF(acc, C##I##_LX, C##I##_LY, -f);
#endif
  MOUNT(1, 0)
  MOUNT(2, 2)
  MOUNT(3, 4)
  MOUNT(4, 6)
  /* 5, 6: drum mounts, front frame on the drum. */
  d = W_D(q, C5_LY) - W_FF(q, C5_UY);
  dd = W_D(qd, C5_LY) - W_FF(qd, C5_UY);
  f = C5_P0 * d + C5_P1 * dd;
  ADD_FF(acc, C5_UY, f);
  ADD_D(acc, C5_LY, -f);
  d = W_D(q, C6_LY) - W_FF(q, C6_UY);
  dd = W_D(qd, C6_LY) - W_FF(qd, C6_UY);
  f = C6_P0 * d + C6_P1 * dd;
  ADD_FF(acc, C6_UY, f);
  ADD_D(acc, C6_LY, -f);
  /* 7: articulation joint, vertical; 8: its roll stiffness. */
  d = W_RF(q, C7_LX, C7_LY) - W_FF(q, C7_UY);
  dd = W_RF(qd, C7_LX, C7_LY) - W_FF(qd, C7_UY);
  f = C7_P0 * d + C7_P1 * dd;
  ADD_FF(acc, C7_UY, f);
  ADD_RF(acc, C7_LX, C7_LY, -f);
  d = q[THRF] - q[THFF];
  dd = qd[THRF] - qd[THFF];
  f = C8_P0 * d + C8_P1 * dd;
  acc[THFF] += f;
  acc[THRF] -= f;
  /* 9, 10: elastoplastic soil under the drum halves (terrain ends). */
  double zr, dzr;
#define SOIL(I, TR, S)                                                                 \
  terrain(m, TR, TRACK_START + C##I##_LX + m->speed * t, &zr, &dzr);                   \
  d = zr - W_D(q, C##I##_UY);                                                          \
  f = C##I##_P0 * (d - e[S]);                                                          \
  if (C##I##_P3 > 0.0 && f < 0.0) f = 0.0;                                             \
  de[S] = (f - C##I##_P1 * e[S]) / C##I##_P2;                                          \
  ADD_D(acc, C##I##_UY, f);
  SOIL(9, 0, S_SOIL)
  SOIL(10, 1, S_SOIL + 1)
  /* 11, 12: Bekker tyres on the rear frame (massless node u). */
#define TYRE(I, TR, S)                                                                 \
  terrain(m, TR, TRACK_START + C##I##_LX + m->speed * t, &zr, &dzr);                   \
  {                                                                                    \
    double wu = W_RF(q, C##I##_UX, C##I##_UY), sink = zr - e[S];                       \
    f = sink > 0.0 ? C##I##_P3 * pow(sink, C##I##_P2) : 0.0;                           \
    de[S] = W_RF(qd, C##I##_UX, C##I##_UY) + (f - C##I##_P0 * (e[S] - wu)) / C##I##_P1; \
  }                                                                                    \
  ADD_RF(acc, C##I##_UX, C##I##_UY, f);
  TYRE(11, 0, S_SOIL + 2)
  TYRE(12, 1, S_SOIL + 3)
  (void)dzr;
  if (m->loads_on) {
    const double w = 2.0 * M_PI * ECC_F;
    acc[ZD] += ECC_ME * w * w * sin(w * t + ECC_PHASE);
  }
  acc[ZS] *= 1.0 / MASS_Z_S;
  acc[ZC] *= 1.0 / MASS_Z_C;
  acc[ZFF] *= 1.0 / MASS_Z_FF;
  acc[ZRF] *= 1.0 / MASS_Z_RF;
  acc[ZD] *= 1.0 / MASS_Z_D;
  acc[PHC] *= 1.0 / MASS_PHI_C;
  acc[PHRF] *= 1.0 / MASS_PHI_RF;
  acc[THC] *= 1.0 / MASS_THETA_C;
  acc[THFF] *= 1.0 / MASS_THETA_FF;
  acc[THRF] *= 1.0 / MASS_THETA_RF;
  acc[THD] *= 1.0 / MASS_THETA_D;
}

/* ---------------------------------------------------------- equilibrium */
static int lu_solve(double *a, double *b, int n) {
  for (int k = 0; k < n; k++) {
    int p = k;
    for (int i = k + 1; i < n; i++)
      if (fabs(a[i * n + k]) > fabs(a[p * n + k])) p = i;
    if (a[p * n + k] == 0.0) return -1;
    if (p != k) {
      for (int j = 0; j < n; j++) {
        double t = a[k * n + j];
        a[k * n + j] = a[p * n + j];
        a[p * n + j] = t;
      }
      double t = b[k];
      b[k] = b[p];
      b[p] = t;
    }
    for (int i = k + 1; i < n; i++) {
      double l = a[i * n + k] / a[k * n + k];
      a[i * n + k] = l;
      for (int j = k + 1; j < n; j++) a[i * n + j] -= l * a[k * n + j];
      b[i] -= l * b[k];
    }
  }
  for (int i = n - 1; i >= 0; i--) {
    double s = b[i];
    for (int j = i + 1; j < n; j++) s -= a[i * n + j] * b[j];
    b[i] = s / a[i * n + i];
  }
  return 0;
}

static double norm(const double *v, int n) {
  double s = 0.0;
  for (int i = 0; i < n; i++) s += v[i] * v[i];
  return sqrt(s);
}

/* Newton on f(0, y) = 0 (terrain frozen, speed 0, loads off), central
 * differences, natural monotonicity damping; start as ridelab's guess. */
static int equilibrium(const Model *m0, double *y) {
  Model m = *m0;
  m.speed = 0.0;
  m.loads_on = 0;
  memset(y, 0, sizeof(double) * NS);
  double *e = y + 2 * N, zl, zr, dz;
  terrain(&m, 0, TRACK_START + C9_LX, &zl, &dz);
  terrain(&m, 1, TRACK_START + C10_LX, &zr, &dz);
  e[S_SOIL] = C9_P0 * zl / (C9_P0 + C9_P1);
  e[S_SOIL + 1] = C10_P0 * zr / (C10_P0 + C10_P1);
  terrain(&m, 0, TRACK_START + C11_LX, &zl, &dz);
  terrain(&m, 1, TRACK_START + C12_LX, &zr, &dz);
  e[S_SOIL + 2] = fmin(C11_P3 * zl / (C11_P0 + C11_P3), zl - 1e-4);
  e[S_SOIL + 3] = fmin(C12_P3 * zr / (C12_P0 + C12_P3), zr - 1e-4);
  static double J[NS * NS], Jc[NS * NS];
  double f[NS], fp[NS], fm[NS], yp[NS], step[NS], nx[NS], trial[NS];
  for (int it = 0; it < 100; it++) {
    rhs(&m, 0.0, y, f);
    memcpy(yp, y, sizeof yp);
    for (int j = 0; j < NS; j++) {
      double h = 1e-6 * fmax(fabs(y[j]), 1e-3);
      yp[j] = y[j] + h;
      rhs(&m, 0.0, yp, fp);
      yp[j] = y[j] - h;
      rhs(&m, 0.0, yp, fm);
      yp[j] = y[j];
      for (int i = 0; i < NS; i++) J[i * NS + j] = (fp[i] - fm[i]) / (2.0 * h);
    }
    for (int i = 0; i < NS; i++) step[i] = -f[i];
    memcpy(Jc, J, sizeof J);
    if (lu_solve(Jc, step, NS)) return -1;
    double n0 = norm(step, NS);
    if (n0 <= 1e-13 * (1.0 + norm(y, NS))) {
      for (int i = 0; i < NS; i++) y[i] += step[i];
      return it + 1;
    }
    double lam = 1.0;
    int ok = 0;
    while (lam > 1e-6) {
      for (int i = 0; i < NS; i++) trial[i] = y[i] + lam * step[i];
      rhs(&m, 0.0, trial, fp);
      for (int i = 0; i < NS; i++) nx[i] = -fp[i];
      memcpy(Jc, J, sizeof J);
      if (lu_solve(Jc, nx, NS)) return -1;
      if (norm(nx, NS) <= (1.0 - lam / 4.0) * n0 || norm(nx, NS) < 1e-12) {
        ok = 1;
        break;
      }
      lam *= 0.5;
    }
    if (!ok) return -1;
    memcpy(y, trial, sizeof trial);
  }
  return -1;
}

/* ---------------------------------------------------------- driver */
typedef struct {
  const Model *m;
  double *buf; /* N_RESP per sample */
  long k, cap;
  double dy[NS];
} Sampler;

static int observe(void *ctx, double t, const double *y) {
  Sampler *s = ctx;
  rhs((void *)s->m, t, y, s->dy);
  if (s->k >= s->cap) return 1;
  for (int r = 0; r < N_RESP; r++) s->buf[s->k * N_RESP + r] = s->dy[N + RESP_IDX[r]];
  s->k++;
  return 0;
}

static int read_csv(const char *path, Model *m) {
  FILE *fp = fopen(path, "r");
  if (!fp) return -1;
  char line[512];
  if (!fgets(line, sizeof line, fp) || strncmp(line, "x_m,left_m,right_m", 18) != 0) {
    fclose(fp);
    return -2;
  }
  long cap = 1 << 16, n = 0;
  double *x = malloc(cap * sizeof(double)), *l = malloc(cap * sizeof(double)), *r = malloc(cap * sizeof(double));
  while (fgets(line, sizeof line, fp)) {
    char *p = line, *q;
    if (n == cap) {
      cap *= 2;
      x = realloc(x, cap * sizeof(double));
      l = realloc(l, cap * sizeof(double));
      r = realloc(r, cap * sizeof(double));
    }
    x[n] = strtod(p, &q);
    if (q == p) break;
    l[n] = strtod(q + 1, &p);
    r[n] = strtod(p + 1, &q);
    n++;
  }
  fclose(fp);
  if (n < 2) return -3;
  m->x = x;
  m->z[0] = l;
  m->z[1] = r;
  m->n = n;
  m->x0 = x[0];
  m->dx = (x[n - 1] - x[0]) / (double)(n - 1);
  return 0;
}

static double cpu_now(void) {
  struct timespec ts;
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

static double now(void) {
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

int main(int argc, char **argv) {
  const char *csv = NULL, *out = NULL;
  double T = 60.0, v = 0.83, fs = 512.0, rtol = 1e-6, atol = 1e-9, hfix = 0.0;
  int repeat = 1;
  long rhs_bench = 0;
  for (int i = 1; i + 1 < argc; i += 2) {
    const char *k = argv[i], *a = argv[i + 1];
    if (!strcmp(k, "--terrain-csv")) csv = a;
    else if (!strcmp(k, "--duration")) T = atof(a);
    else if (!strcmp(k, "--speed")) v = atof(a);
    else if (!strcmp(k, "--sample-rate")) fs = atof(a);
    else if (!strcmp(k, "--rtol")) rtol = atof(a);
    else if (!strcmp(k, "--atol")) atol = atof(a);
    else if (!strcmp(k, "--fixed-step")) hfix = atof(a);
    else if (!strcmp(k, "--repeat")) repeat = atoi(a);
    else if (!strcmp(k, "--out")) out = a;
    else if (!strcmp(k, "--rhs-bench")) rhs_bench = strtol(a, NULL, 10);
    else {
      fprintf(stderr, "unknown option %s\n", k);
      return 2;
    }
  }
  Model m = {0};
  if (!csv || read_csv(csv, &m)) {
    fprintf(stderr, "need a readable --terrain-csv (x_m,left_m,right_m)\n");
    return 2;
  }
  m.speed = v;
  m.loads_on = 1;
  double lo = TRACK_START + fmin(C11_LX, C9_LX), hi = TRACK_START + fmax(C9_LX, C11_LX) + v * T;
  if (lo < m.x[0] || hi > m.x[m.n - 1]) {
    fprintf(stderr, "terrain covers %g..%g m, the run needs %g..%g m\n", m.x[0], m.x[m.n - 1], lo, hi);
    return 2;
  }
  double y0[NS], y[NS];
  double eq_t0 = now(), eq_c0 = cpu_now();
  int iters = equilibrium(&m, y0);
  double eq_wall = now() - eq_t0, eq_cpu = cpu_now() - eq_c0;
  if (iters < 0) {
    fprintf(stderr, "equilibrium did not converge\n");
    return 1;
  }
  if (rhs_bench > 0) {
    /* Time one RHS evaluation at the equilibrium state (as the engine bench). */
    double dy[NS], best_ns = INFINITY, sink = 0.0;
    for (int r = 0; r < 5; r++) {
      double t0 = now();
      for (long i = 0; i < rhs_bench; i++) {
        rhs(&m, 1.234 + 1e-12 * (double)(i & 1), y0, dy);
        sink += dy[N];
      }
      double per = (now() - t0) / (double)rhs_bench * 1e9;
      if (per < best_ns) best_ns = per;
    }
    printf("{\"rhs_ns\": %.1f, \"sink\": %g}\n", best_ns, sink);
    return 0;
  }
  long ns = (long)floor(T * fs + 1e-9) + 1;
  Sampler s = {&m, malloc(sizeof(double) * N_RESP * ns), 0, ns, {0}};
  dopri5_options o = {hfix > 0.0, rtol, atol, hfix, INFINITY, 100000000ULL, 1e9};
  dopri5_stats st;
  double best = INFINITY, best_cpu = INFINITY;
  int rc = 0;
  for (int r = 0; r < repeat; r++) {
    memcpy(y, y0, sizeof y);
    s.k = 0;
    double t0 = now(), c0 = cpu_now();
    rc = dopri5_integrate(NS, rhs, &m, 0.0, y, T, 1.0 / fs, &o, observe, &s, &st);
    double w = now() - t0, c = cpu_now() - c0;
    if (w < best) best = w;
    if (c < best_cpu) best_cpu = c;
    if (rc) break;
  }
  if (rc) {
    fprintf(stderr, "dopri5 failed with code %d\n", rc);
    return 1;
  }
  if (out) {
    FILE *fp = fopen(out, "w");
    if (!fp) return 1;
    fprintf(fp, "t");
    for (int r = 0; r < N_RESP; r++) fprintf(fp, ",%s", RESP_NAME[r]);
    fprintf(fp, "\n");
    for (long k = 0; k < s.k; k++) {
      fprintf(fp, "%.17g", (double)k * (1.0 / fs));
      for (int r = 0; r < N_RESP; r++) fprintf(fp, ",%.17g", s.buf[k * N_RESP + r]);
      fprintf(fp, "\n");
    }
    fclose(fp);
  }
  printf("{\"peer\": \"c\", \"method\": \"%s\", \"rtol\": %g, \"atol\": %g, \"duration_s\": %g, "
         "\"steps\": %llu, \"rejected\": %llu, \"rhs_evaluations\": %llu, \"wall_time_s\": %.6f, \"cpu_time_s\": %.6f, "
         "\"repeats\": %d, \"equilibrium_iterations\": %d, \"equilibrium_wall_time_s\": %.6f, "
         "\"equilibrium_cpu_time_s\": %.6f, \"z_s_eq\": %.17g}\n",
         hfix > 0 ? "DOPRI5-fixed" : "DOPRI5", rtol, atol, T, (unsigned long long)st.steps,
         (unsigned long long)st.rejected, (unsigned long long)st.rhs_evaluations, best, best_cpu, repeat, iters, eq_wall,
         eq_cpu, y0[0]);
  return 0;
}
