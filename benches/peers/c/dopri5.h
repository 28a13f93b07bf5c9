/* Dormand-Prince 5(4) with Hairer's PI step control and dense output: the
 * scheme ridelab uses (crates/ridelab-model/src/solver/dopri5.rs), same
 * tableau, controller constants, error norm, initial step and sampling.
 * Kept apart from the model so that a second scheme can sit beside it. */
#ifndef PEER_DOPRI5_H
#define PEER_DOPRI5_H

#include <stdint.h>

/* dy = f(t, y); must not allocate. */
typedef void (*ode_rhs)(void *ctx, double t, const double *y, double *dy);
/* Called at every sample time t_k = t0 + k*dt with the dense-output state;
 * non-zero return stops the integration. */
typedef int (*ode_observe)(void *ctx, double t, const double *y);

typedef struct {
  uint64_t steps, accepted, rejected, rhs_evaluations;
} dopri5_stats;

typedef struct {
  int fixed;          /* 1: constant step h_fixed (s); 0: adaptive */
  double rtol, atol;  /* adaptive tolerances (atol in state units) */
  double h_fixed;     /* s */
  double max_step;    /* s; INFINITY for unbounded */
  uint64_t max_steps; /* step budget */
  double blow_up;     /* |y_i| above this is divergence */
} dopri5_options;

/* Integrates from (t0, y) to t_end; y holds the final state on return.
 * Returns 0 on success, a negative code on failure (-1 bad options,
 * -2 step limit, -3 step underflow, -4 divergence, -5 observer stop). */
int dopri5_integrate(int n, ode_rhs f, void *ctx, double t0, double *y, double t_end, double dt_sample,
                     const dopri5_options *opt, ode_observe obs, void *octx, dopri5_stats *st);

#endif
