/*
   picgas-vnr: the blast wave by a plain C von Neumann-Richtmyer code (no PETSc, no MPI), the
   baseline that bench/bench.py --lagrange ZONES runs beside picgas's lagrange scheme in the same run.

   The same scheme as src/schemes/lagrange/lagrange.c, written as a plain loop over arrays: a
   staggered Lagrangian grid, zone masses m_i, node velocities v and positions X, the viscosity
   w = 0.5 nu rho c (|D| - D) + 0.5 mu rho |D| (|D| - D), P = p + w, the predictor P^{n+1/2} at
   X + tau/2 v, e - tau/2 P D/m, then

     v' = v - tau (P_{i+1} - P_i) / ((m_i + m_{i+1})/2),  X' = X + tau (v + v')/2,
     e' = e - tau P_i (vbar_{i+1/2} - vbar_{i-1/2}) / m_i

   with walls at both ends (the end nodes never move). The ideal gas, gamma 1.4; the
   Woodward-Colella blast wave on [0, 1]: rho = 1, u = 0, p = 1000 below 0.1, 0.01 between, 100
   above 0.9, to t = 0.038.

   The time step (--rule): "picgas" is lagrange.c's, tau = CFL min dx / (c + s) with the viscous
   signal speed s = 2 (nu c + mu |D|) in compression (the grid moves with the gas: only the sound
   and the viscosity limit the step); "flow" adds |u| to the speed, as the PIC schemes' bound (11)
   does and lagrange.c's did before 2026-12-25; the last step lands on t = 0.038.

   Usage: picgas-vnr [--cells N] [--cfl C] [--nu NU] [--mu MU] [--rule picgas|flow]
                     [--out FILE]
   Defaults: 3200 cells, CFL 0.5, nu 0.5, mu 2 (picgas's for the blast wave: -pic_cfl 0.5
   -pic_visc_linear 0.5 -pic_visc_quadratic 2; with them picgas's lagrange scheme and this code
   take the same steps, 35585 at 3200 zones). One line on stdout:

     vnr: cells=N steps=S wall=SECONDS ns_per_zone_step=... energy_rel_change=...

   --out FILE writes "x rho u p" per zone (centre, density, zone velocity, pressure) as text.
   Exit status 0, or 1 on bad arguments or a failed step (negative energy or width).
*/
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

static double now(void)
{
  struct timespec t;
  clock_gettime(CLOCK_MONOTONIC, &t);
  return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

int main(int argc, char **argv)
{
  long        n   = 3200;
  double      cfl = 0.5, nu = 0.5, mu = 2.0, tf = 0.038;
  const char *out  = NULL;
  int         flow = 0;
  for (int a = 1; a < argc; a++) {
    if (!strcmp(argv[a], "--cells") && a + 1 < argc) n = atol(argv[++a]);
    else if (!strcmp(argv[a], "--cfl") && a + 1 < argc) cfl = atof(argv[++a]);
    else if (!strcmp(argv[a], "--nu") && a + 1 < argc) nu = atof(argv[++a]);
    else if (!strcmp(argv[a], "--mu") && a + 1 < argc) mu = atof(argv[++a]);
    else if (!strcmp(argv[a], "--out") && a + 1 < argc) out = argv[++a];
    else if (!strcmp(argv[a], "--rule") && a + 1 < argc) {
      a++;
      if (!strcmp(argv[a], "picgas")) flow = 0;
      else if (!strcmp(argv[a], "flow")) flow = 1;
      else {
        fprintf(stderr, "picgas-vnr: unknown --rule '%s': choose picgas or flow\n", argv[a]);
        return 1;
      }
    } else {
      fprintf(stderr, "usage: picgas-vnr [--cells N] [--cfl C] [--nu NU] [--mu MU] [--rule picgas|flow] [--out FILE]\n");
      return 1;
    }
  }
  if (n < 2 || !(cfl > 0 && cfl <= 1) || !(nu >= 0) || !(mu >= 0)) {
    fprintf(stderr, "picgas-vnr: need --cells >= 2, 0 < --cfl <= 1, --nu >= 0, --mu >= 0\n");
    return 1;
  }
  const double g = 1.4, h = 1.0 / (double)n;
  /* zones 0..n-1; node j is the right node of zone j, node -1 (X[0] here) the left wall:
     X and v have n + 1 entries, index j + 1 for node j */
  double *m = malloc(n * sizeof *m), *e = malloc(n * sizeof *e), *P = malloc(n * sizeof *P), *c = malloc(n * sizeof *c);
  double *X = malloc((n + 1) * sizeof *X), *v = malloc((n + 1) * sizeof *v), *v1 = malloc((n + 1) * sizeof *v1);
  if (!m || !e || !P || !c || !X || !v || !v1) {
    fprintf(stderr, "picgas-vnr: out of memory\n");
    return 1;
  }
  for (long j = 0; j <= n; j++) {
    X[j] = (double)j * h;
    v[j] = 0;
  }
  for (long i = 0; i < n; i++) {
    const double xc = (i + 0.5) * h, p = xc < 0.1 ? 1000.0 : (xc < 0.9 ? 0.01 : 100.0);
    m[i] = h;
    e[i] = p / ((g - 1.0) * 1.0);
  }
  double E0 = 0;
  for (long i = 0; i < n; i++) E0 += m[i] * e[i];

  const double t0    = now();
  double       t     = 0;
  long         steps = 0;
  while (t < tf * (1 - 1e-14)) {
    /* P = p + w, c and the time step from the state at t */
    double dt = 1e300;
    for (long i = 0; i < n; i++) {
      const double dx = X[i + 1] - X[i], rho = m[i] / dx, p = (g - 1.0) * rho * e[i], cc = sqrt(g * p / rho), D = v[i + 1] - v[i];
      const double q = fabs(D) - D, w = 0.5 * nu * rho * cc * q + 0.5 * mu * rho * fabs(D) * q;
      const double sp = (flow ? fabs(0.5 * (v[i + 1] + v[i])) : 0.0) + cc + (D < 0 ? 2.0 * (nu * cc + mu * fabs(D)) : 0.0);
      P[i]            = p + w;
      c[i]            = cc;
      if (sp > 0 && cfl * dx / sp < dt) dt = cfl * dx / sp;
    }
    if (t + dt > tf) dt = tf - t;
    /* the predictor: P at X + tau/2 v, e - tau/2 P D / m, the viscosity with D^n */
    for (long i = 0; i < n; i++) {
      const double D = v[i + 1] - v[i], dx = (X[i + 1] + 0.5 * dt * v[i + 1]) - (X[i] + 0.5 * dt * v[i]);
      const double eh = e[i] - 0.5 * dt * P[i] * D / m[i];
      if (!(eh >= 0 && dx > 0)) {
        fprintf(stderr, "picgas-vnr: step %ld failed in zone %ld\n", steps, i);
        return 1;
      }
      const double rho = m[i] / dx, p = (g - 1.0) * rho * eh, cc = sqrt(g * p / rho), q = fabs(D) - D;
      P[i] = p + 0.5 * nu * rho * cc * q + 0.5 * mu * rho * fabs(D) * q;
    }
    /* nodes: the walls stay, the inner nodes by the pressure jump */
    v1[0] = 0;
    v1[n] = 0;
    for (long j = 1; j < n; j++) v1[j] = v[j] - dt * (P[j] - P[j - 1]) / (0.5 * (m[j - 1] + m[j]));
    for (long i = 0; i < n; i++) {
      const double vl = 0.5 * (v[i] + v1[i]), vr = 0.5 * (v[i + 1] + v1[i + 1]);
      e[i] -= dt * P[i] * (vr - vl) / m[i];
      if (!(e[i] >= 0)) {
        fprintf(stderr, "picgas-vnr: step %ld failed in zone %ld\n", steps, i);
        return 1;
      }
    }
    for (long j = 0; j <= n; j++) {
      X[j] += dt * 0.5 * (v[j] + v1[j]);
      v[j] = v1[j];
    }
    t += dt;
    steps++;
  }
  const double wall = now() - t0;
  double       E    = 0;
  for (long i = 0; i < n; i++) E += m[i] * e[i];
  for (long j = 1; j < n; j++) E += 0.25 * (m[j - 1] + m[j]) * v[j] * v[j];
  printf("vnr: cells=%ld steps=%ld wall=%.4f ns_per_zone_step=%.2f energy_rel_change=%.3e\n", n, steps, wall, 1e9 * wall / ((double)n * (double)steps), (E - E0) / E0);
  if (out) {
    FILE *f = fopen(out, "w");
    if (!f) {
      fprintf(stderr, "picgas-vnr: cannot write %s\n", out);
      return 1;
    }
    for (long i = 0; i < n; i++) {
      const double dx = X[i + 1] - X[i], rho = m[i] / dx;
      fprintf(f, "%.17g %.17g %.17g %.17g\n", 0.5 * (X[i] + X[i + 1]), rho, 0.5 * (v[i] + v[i + 1]), (g - 1.0) * rho * e[i]);
    }
    if (fclose(f)) {
      fprintf(stderr, "picgas-vnr: cannot write %s\n", out);
      return 1;
    }
  }
  free(m);
  free(e);
  free(P);
  free(c);
  free(X);
  free(v);
  free(v1);
  return 0;
}
