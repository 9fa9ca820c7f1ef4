/*
   sedov - planar point blast (L. I. Sedov, Similarity and Dimensional Methods in Mechanics,
   1959, ch. IV; J. R. Kamm, F. X. Timmes, LA-UR-07-2849, 2007): cold gas rho0 = 1, u = 0 on
   [0, 1], gamma 1.4, the blast energy E0 = 1 per unit area given as internal energy to the
   gas in 0 <= x < w next to the rigid wall at x = 0 (w is one cell by default), a wall at
   x = 1 that the shock does not reach; final time 0.5, 400 cells, viscosity (0.5, 2).

   Options:
+  -pic_sedov_energy E0 - blast energy per unit area, > 0 (1)
-  -pic_sedov_width w   - width of the heated layer, 0 < w <= xmax - xmin (0: one cell, the
                          width found at set-up time)

   The background gas has e = 1e-10 E0/(rho0 (xmax - xmin)), so p = 4e-11: the shock is
   of Mach number about 1e5.

   Exact solution: the self-similar solution for the energy E0 released at the wall at t = 0,
   which is half of the symmetric planar blast of energy 2 E0. With xi = x/R(t), R = A t^(2/3),
   Rdot = (2/3) R/t, u = Rdot f(xi), rho = rho0 g(xi), p = rho0 Rdot^2 h(xi), the Euler
   equations become, with w = f - xi,

     w g' + g f' = 0,   w f' + h'/g = f/2,   w (h'/h - gamma g'/g) = 1   (isentropic particles)

   so f' = (h - w g f/2)/(gamma h - w^2 g), g' = -g f'/w, h' = g (f/2 - w f'), integrated from
   the strong-shock state f = h = 2/(gamma+1), g = (gamma+1)/(gamma-1) at xi = 1 to xi = 1e-5
   (RK4 in ln xi, 4000 steps; inward, the error in f grows like 1/xi towards the centre's
   f = xi/gamma, and is 1e-4 of f at 1e-5; nearer the wall f is linear in xi, g < 1e-12 is
   frozen, h is constant). The energy integral E0 = alpha rho0 R^3/t^2 with
   alpha = (4/9) int_0^1 (g f^2/2 + h/(gamma-1)) dxi fixes R(t) = (E0 t^2/(alpha rho0))^(1/3).
   For gamma 1.4, alpha = 0.538743 (xi0 = alpha^(-1/3) = 1.22896; 2 alpha = 1.07749 for the
   symmetric blast's energy). The same integration with the geometric terms gives 0.851072
   in spherical geometry, Kamm and Timmes' value. At t = 0.5 and E0 = 1 the shock is at
   x = 0.7742 (Rdot = 1.0323), with rho = 6, u = 0.8602, p = 0.8880 behind it, and at the
   wall rho -> 0, u = 0, p -> 0.325013 rho0 Rdot^2 = 0.3463. A staggered Lagrangian
   (von Neumann-Richtmyer) computation of this set-up with 1600 zones puts the density peak
   at x = 0.7746 and converges to this solution in L1.

   The initial layer of finite width w makes the early flow differ from the point blast; the
   difference decays as w/R. The solution assumes a cold background (p0 = 0).
*/
#include "../picimpl.h"

#define SEDOV_NT    4000
#define SEDOV_XIMIN 1e-5

typedef struct {
  PetscReal E0, width; /* options; width 0: one cell */
  PetscReal rho0;
  /* the similarity solution, tabulated at s_i = i ds, ds = ln(SEDOV_XIMIN)/SEDOV_NT, for tgamma */
  PetscReal tgamma, alpha, ds;
  PetscReal f[SEDOV_NT + 1], g[SEDOV_NT + 1], h[SEDOV_NT + 1];
} SedovCtx;

/* d(f, g, h, J)/ds at s = ln xi; J = int_xi^1 (g f^2/2 + h/(gamma-1)) dxi. ok = false where the
   integration leaves the standard solution (not a subsonic flow behind the shock) */
static void SedovRHS(PetscReal gamma, PetscReal s, const PetscReal y[4], PetscReal dy[4], PetscBool *ok)
{
  const PetscReal xi = PetscExpReal(s), f = y[0], g = y[1], h = y[2], w = f - xi, den = gamma * h - w * w * g;
  PetscReal       fp, gp, hp;

  if (!(w < 0 && den > 0 && g >= 0 && h > 0)) {
    *ok   = PETSC_FALSE;
    dy[0] = dy[1] = dy[2] = dy[3] = 0;
    return;
  }
  fp    = (h - 0.5 * w * g * f) / den;
  gp    = -g * fp / w;
  hp    = g * (0.5 * f - w * fp);
  dy[0] = xi * fp;
  dy[1] = xi * gp;
  dy[2] = xi * hp;
  dy[3] = -xi * (0.5 * g * f * f + h / (gamma - 1.0));
}

static PetscErrorCode SedovTabulate(PIC pic, SedovCtx *sc)
{
  PetscReal gamma, y[4], k1[4], k2[4], k3[4], k4[4], yt[4];
  PetscBool ok = PETSC_TRUE;

  PetscFunctionBegin;
  PetscCall(PICGetGamma(pic, &gamma));
  if (sc->tgamma == gamma) PetscFunctionReturn(0);
  sc->ds = PetscLogReal(SEDOV_XIMIN) / SEDOV_NT;
  y[0]   = 2.0 / (gamma + 1.0);
  y[1]   = (gamma + 1.0) / (gamma - 1.0);
  y[2]   = 2.0 / (gamma + 1.0);
  y[3]   = 0.0;
  for (PetscInt i = 0; i <= SEDOV_NT; i++) {
    const PetscReal s = i * sc->ds, ds = sc->ds;
    sc->f[i] = y[0];
    sc->g[i] = y[1];
    sc->h[i] = y[2];
    if (i == SEDOV_NT) break;
    SedovRHS(gamma, s, y, k1, &ok);
    for (PetscInt c = 0; c < 4; c++) yt[c] = y[c] + 0.5 * ds * k1[c];
    SedovRHS(gamma, s + 0.5 * ds, yt, k2, &ok);
    for (PetscInt c = 0; c < 4; c++) yt[c] = y[c] + 0.5 * ds * k2[c];
    SedovRHS(gamma, s + 0.5 * ds, yt, k3, &ok);
    for (PetscInt c = 0; c < 4; c++) yt[c] = y[c] + ds * k3[c];
    SedovRHS(gamma, s + ds, yt, k4, &ok);
    for (PetscInt c = 0; c < 4; c++) y[c] += ds / 6.0 * (k1[c] + 2.0 * k2[c] + 2.0 * k3[c] + k4[c]);
    PetscCheck(ok, PetscObjectComm((PetscObject)pic), PETSC_ERR_SUP, "no standard planar Sedov solution for -pic_gamma %g: the similarity integration failed at x/R = %g", (double)gamma, (double)PetscExpReal(s));
  }
  /* the rest of the energy integral, over 0 < xi < SEDOV_XIMIN, where h is constant, is negligible */
  sc->alpha  = 4.0 / 9.0 * (y[3] + SEDOV_XIMIN * y[2] / (gamma - 1.0));
  sc->tgamma = gamma;
  PetscFunctionReturn(0);
}

/* Background specific internal energy */
static PetscErrorCode SedovBackground(PIC pic, SedovCtx *sc, PetscReal *e0)
{
  PetscReal xmin, xmax;

  PetscFunctionBegin;
  PetscCall(PICGetDomain(pic, &xmin, &xmax));
  *e0 = 1e-10 * sc->E0 / (sc->rho0 * (xmax - xmin));
  PetscFunctionReturn(0);
}

static PetscErrorCode SedovInitial(PIC pic, PetscInt n, const PetscReal x[], PetscReal rho[], PetscReal u[], PetscReal e[], void *ctx)
{
  SedovCtx *sc = (SedovCtx *)ctx;
  PetscReal xmin, xmax, w = sc->width, eb = 0, h0;

  PetscFunctionBegin;
  PetscCall(PICGetDomain(pic, &xmin, &xmax));
  {
    /* the first cell's width (the grid may not be uniform); width 0 means one cell */
    const PetscReal *f;
    PetscInt         nc;
    PICGridType      type;
    PetscCall(PICGetGridType(pic, &type));
    PetscCall(PICGetGridFaces(pic, &nc, &f));
    if (type != PIC_GRID_UNIFORM && nc) h0 = f[1] - f[0];
    else PetscCall(PICGetCellWidth(pic, &h0));
    if (w == 0) w = h0;
  }
  PetscCheck(w > 0 && w <= xmax - xmin, PetscObjectComm((PetscObject)pic), PETSC_ERR_ARG_OUTOFRANGE, "-pic_sedov_width %g is out of range: need 0 < width <= xmax - xmin = %g (0: one cell)", (double)w, (double)(xmax - xmin));
  PetscCall(SedovBackground(pic, sc, &eb));
  PetscCall(SedovTabulate(pic, sc));
  {
    /* the heated layer must hold a sample point (a particle or zone): else no energy at all
       would enter and the run would silently be the background alone. Checked by the rank whose
       points start at the wall. */
    PetscReal first = PETSC_MAX_REAL;
    PetscBool hot   = PETSC_FALSE;
    for (PetscInt k = 0; k < n; k++) {
      rho[k] = sc->rho0;
      u[k]   = 0.0;
      e[k]   = eb + (x[k] - xmin < w ? sc->E0 / (sc->rho0 * w) : 0.0);
      first  = PetscMin(first, x[k] - xmin);
      if (x[k] - xmin < w) hot = PETSC_TRUE;
    }
    PetscCheck(hot || n == 0 || first >= h0, PETSC_COMM_SELF, PETSC_ERR_ARG_OUTOFRANGE, "-pic_sedov_width %g is narrower than the distance %g of the first particle from the wall: no particle would carry the blast energy; give a wider layer, or 0 for one cell", (double)w, (double)first);
  }
  PetscFunctionReturn(0);
}

static PetscErrorCode SedovExact(PIC pic, PetscReal t, PetscInt n, const PetscReal x[], PetscReal rho[], PetscReal u[], PetscReal p[], void *ctx)
{
  SedovCtx *sc = (SedovCtx *)ctx;
  PetscReal gamma, xmin, eb = 0, R, Rdot, pinf;
  PetscBool stiff;

  PetscFunctionBegin;
  PetscCall(PICEOSGetStiffenedGas(pic, &stiff, &gamma, &pinf));
  PetscCheck(stiff && pinf == 0, PetscObjectComm((PetscObject)pic), PETSC_ERR_SUP, "scene 'sedov': the similarity solution is the ideal gas's; use -pic_eos ideal, or -pic_reference none");
  PetscCall(PICGetDomain(pic, &xmin, NULL));
  PetscCall(SedovBackground(pic, sc, &eb));
  PetscCall(SedovTabulate(pic, sc));
  R    = t > 0 ? PetscCbrtReal(sc->E0 * t * t / (sc->alpha * sc->rho0)) : 0.0;
  Rdot = t > 0 ? 2.0 / 3.0 * R / t : 0.0;
  for (PetscInt k = 0; k < n; k++) {
    const PetscReal xi = R > 0 ? (x[k] - xmin) / R : 2.0;
    PetscReal       f, g, h;

    if (xi >= 1.0) {
      rho[k] = sc->rho0;
      u[k]   = 0.0;
      p[k]   = (gamma - 1.0) * sc->rho0 * eb;
      continue;
    }
    if (xi <= SEDOV_XIMIN) { /* the centre: f linear in xi, g -> 0, h constant */
      f = sc->f[SEDOV_NT] * PetscMax(xi, 0.0) / SEDOV_XIMIN;
      g = sc->g[SEDOV_NT];
      h = sc->h[SEDOV_NT];
    } else {
      const PetscReal q = PetscLogReal(xi) / sc->ds;
      const PetscInt  i = PetscMin((PetscInt)q, SEDOV_NT - 1);
      const PetscReal a = q - i;
      f                 = (1 - a) * sc->f[i] + a * sc->f[i + 1];
      g                 = (1 - a) * sc->g[i] + a * sc->g[i + 1];
      h                 = (1 - a) * sc->h[i] + a * sc->h[i + 1];
    }
    rho[k] = sc->rho0 * g;
    u[k]   = Rdot * f;
    p[k]   = sc->rho0 * Rdot * Rdot * h;
  }
  PetscFunctionReturn(0);
}

static PetscErrorCode SedovDestroy(void *ctx)
{
  PetscFunctionBegin;
  PetscCall(PetscFree(ctx));
  PetscFunctionReturn(0);
}

static PetscErrorCode SedovSetFromOptions(PIC pic, PetscOptionItems *PetscOptionsObject, void *ctx)
{
  SedovCtx *sc = (SedovCtx *)ctx;

  PetscFunctionBegin;
  PetscOptionsHeadBegin(PetscOptionsObject, "Planar Sedov blast scene options");
  PetscCall(PICOptionsReal(PetscOptionsObject, "-pic_sedov_energy", "Blast energy E0 per unit area, > 0", "PICSetScene", &sc->E0, NULL, "a finite energy > 0"));
  PetscCheck(sc->E0 > 0, PetscOptionsObject->comm, PETSC_ERR_ARG_OUTOFRANGE, "-pic_sedov_energy %g is out of range: need a finite energy > 0", (double)sc->E0);
  /* the width is checked at set-up, against the domain and the first cell (SedovInitial()) */
  PetscCall(PICOptionsReal(PetscOptionsObject, "-pic_sedov_width", "Width of the heated layer at the wall, 0 < w <= xmax - xmin (0: one cell)", "PICSetScene", &sc->width, NULL, "0 < width <= xmax - xmin (0: one cell)"));
  PetscOptionsHeadEnd();
  PetscFunctionReturn(0);
}

PetscErrorCode PICSceneCreate_Sedov(PIC pic)
{
  SedovCtx *sc;

  PetscFunctionBegin;
  PetscCall(PetscNew(&sc));
  sc->E0    = 1.0;
  sc->width = 0.0;
  sc->rho0  = 1.0;
  PetscCall(PICSetDomain(pic, 0.0, 1.0));
  PetscCall(PICSetFinalTime(pic, 0.5));
  PetscCall(PICSetGamma(pic, 1.4));
  PetscCall(PICSetCells(pic, 400));
  PetscCall(PICSetViscosity(pic, 0.5, 2.0));
  PetscCall(PICSetBoundary(pic, PIC_BC_WALL, PIC_BC_WALL));
  PetscCall(PICSceneSetInitial(pic, SedovInitial, sc));
  PetscCall(PICSceneSetExact(pic, SedovExact, sc));
  PetscCall(PICSceneSetDestroy(pic, SedovDestroy));
  PetscCall(PICSceneSetSetFromOptions(pic, SedovSetFromOptions, sc));
  PetscFunctionReturn(0);
}
