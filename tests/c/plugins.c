/*
   Plug-ins registered from outside the library, through the public API only, each a second
   implementation of something built in, so that the tests can check that the plug-in path (the
   array routines called once per pass) gives the built-in's numbers; and one that differs, so
   that the checks are not vacuous. Used by tests/test_plugins.py.

     picgas-test-plugins [-pic_... options]

   Registered:
     -pic_eos stiffened_arrays      the stiffened gas as three array routines (a general EOS to
                                    the library), p_inf from -pic_eos_arrays_pinf
     -pic_interp linear_arrays      linear interpolation as a whole-pass kernel
     -pic_interp cell_average       the cell's mean face velocity (U_{i-1/2} + U_{i+1/2})/2 for
                                    every particle of cell i (a different kernel, without a
                                    derivative: it refuses -pic_density_update jacobian)
     -pic_interp quadratic_faces    the continuous quadratic written out with Lagrange parabolas
                                    on the grid's faces (an independent check of the built-in
                                    quadratic on non-uniform grids), with its derivative
     -pic_visc_type standard_arrays the standard viscosity (13)-(15) as an array routine
     -pic_scheme harlow             the particle method without particle densities, i.e. classic
     -pic_density_update volume_arrays  the density update "volume" 1/(1 + tau div u) as an
                                    array routine
*/
#include <picgas.h>

/* ---------------- equation of state: p = (gamma - 1) rho e - gamma pinf on arrays ---------- */
typedef struct {
  PetscReal pinf;
} StiffCtx;

static PetscErrorCode StiffPressure(PIC pic, PetscInt n, const PetscReal rho[], const PetscReal e[], PetscReal p[], void *ctx)
{
  StiffCtx *sc = (StiffCtx *)ctx;
  PetscReal g;

  PetscFunctionBegin;
  PetscCall(PICGetGamma(pic, &g));
  for (PetscInt i = 0; i < n; i++) {
    PetscCheck(rho[i] > 0, PETSC_COMM_SELF, PETSC_ERR_PLIB, "the library called the EOS with rho = %g", (double)rho[i]);
    p[i] = (g - 1.0) * rho[i] * e[i] - g * sc->pinf;
  }
  PetscFunctionReturn(0);
}

static PetscErrorCode StiffSoundSpeed(PIC pic, PetscInt n, const PetscReal rho[], const PetscReal p[], PetscReal c[], void *ctx)
{
  StiffCtx *sc = (StiffCtx *)ctx;
  PetscReal g;

  PetscFunctionBegin;
  PetscCall(PICGetGamma(pic, &g));
  for (PetscInt i = 0; i < n; i++) c[i] = PetscSqrtReal(PetscMax(g * (p[i] + sc->pinf) / rho[i], 0.0));
  PetscFunctionReturn(0);
}

static PetscErrorCode StiffEnergy(PIC pic, PetscInt n, const PetscReal rho[], const PetscReal p[], PetscReal e[], void *ctx)
{
  StiffCtx *sc = (StiffCtx *)ctx;
  PetscReal g;

  PetscFunctionBegin;
  PetscCall(PICGetGamma(pic, &g));
  for (PetscInt i = 0; i < n; i++) e[i] = (p[i] + g * sc->pinf) / ((g - 1.0) * rho[i]);
  PetscFunctionReturn(0);
}

static PetscErrorCode StiffOptions(PIC pic, PetscOptionItems *PetscOptionsObject, void *ctx)
{
  StiffCtx *sc = (StiffCtx *)ctx;

  PetscFunctionBegin;
  PetscOptionsHeadBegin(PetscOptionsObject, "Stiffened gas on arrays (test plug-in)");
  PetscCall(PetscOptionsReal("-pic_eos_arrays_pinf", "p_inf", "", sc->pinf, &sc->pinf, NULL));
  PetscOptionsHeadEnd();
  PetscCheck(sc->pinf >= 0, PETSC_COMM_SELF, PETSC_ERR_ARG_OUTOFRANGE, "-pic_eos_arrays_pinf %g is out of range: need >= 0", (double)sc->pinf);
  PetscFunctionReturn(0);
}

static PetscErrorCode StiffDestroy(void *ctx)
{
  PetscFunctionBegin;
  PetscCall(PetscFree(ctx));
  PetscFunctionReturn(0);
}

static PetscErrorCode StiffCreate(PIC pic)
{
  StiffCtx *sc;

  PetscFunctionBegin;
  PetscCall(PetscNew(&sc));
  PetscCall(PICEOSSetFunctions(pic, StiffPressure, StiffSoundSpeed, StiffEnergy, sc));
  PetscCall(PICEOSSetSetFromOptions(pic, StiffOptions));
  PetscCall(PICEOSSetDestroy(pic, StiffDestroy));
  PetscFunctionReturn(0);
}

/* ---------------- interpolation kernels ---------------------------------------------------- */
/* the face velocities of the particle's cell c: U[c - first - 1] (left), U[c - first] (right);
   s - c is the particle's fraction of its cell (on a non-uniform grid from the faces) */
static PetscErrorCode CellOf(PIC pic, PetscReal x, PetscReal *s, PetscInt *c)
{
  PetscReal   xmin, xmax, h;
  PetscInt    N;
  PICGridType type;

  PetscFunctionBegin;
  PetscCall(PICGetDomain(pic, &xmin, &xmax));
  PetscCall(PICGetCellWidth(pic, &h));
  PetscCall(PICGetCells(pic, &N));
  PetscCall(PICGetGridType(pic, &type));
  if (type == PIC_GRID_UNIFORM) {
    *s = (x - xmin) * (1.0 / h);
    *c = (PetscInt)*s;
    *c = *c < 0 ? 0 : (*c >= N ? N - 1 : *c);
  } else {
    const PetscReal *f;
    PetscInt         lo = 0, hi = N - 1;
    PetscCall(PICGetGridFaces(pic, NULL, &f));
    while (lo < hi) {
      const PetscInt mid = (lo + hi + 1) / 2;
      if (f[mid] <= x) lo = mid;
      else hi = mid - 1;
    }
    *c = lo;
    *s = lo + (x - f[lo]) / (f[lo + 1] - f[lo]);
  }
  PetscFunctionReturn(0);
}

/*
   The continuous quadratic interpolation written out independently of the library, on any
   grid: in cell c with faces a < b (c -/+ 1/2) and the outer faces a' (c - 3/2) and b'
   (c + 3/2), the parabola through (a, U_l) and (b, U_r) whose value at the centre m is the mean
   of the Lagrange parabolas through a', a, b and a, b, b' evaluated at m. Ghost faces beyond a
   wall mirror the end cells. Used by tests/test_plugins.py to check the built-in kernel on
   non-uniform grids.
*/
static PetscReal Lagrange3(PetscReal x, const PetscReal p[3], const PetscReal v[3])
{
  PetscReal r = 0;
  for (int i = 0; i < 3; i++) {
    PetscReal w = 1;
    for (int j = 0; j < 3; j++)
      if (j != i) w *= (x - p[j]) / (p[i] - p[j]);
    r += w * v[i];
  }
  return r;
}

/* d/dx of Lagrange3() */
static PetscReal Lagrange3Derivative(PetscReal x, const PetscReal p[3], const PetscReal v[3])
{
  PetscReal r = 0;
  for (int i = 0; i < 3; i++) {
    PetscReal den = 1, num = 0;
    for (int j = 0; j < 3; j++)
      if (j != i) den *= p[i] - p[j];
    for (int j = 0; j < 3; j++) {
      PetscReal t = 1;
      if (j == i) continue;
      for (int q = 0; q < 3; q++)
        if (q != i && q != j) t *= x - p[q];
      num += t;
    }
    r += num / den * v[i];
  }
  return r;
}

/* the kernel's velocity (deriv false) or its derivative dv/dx (deriv true) */
static PetscErrorCode QuadraticFacesEval(PIC pic, PetscInt n, const PetscReal x[], PetscReal v[], PetscBool deriv)
{
  const PetscReal *U, *f;
  PetscInt         first, nf, N;

  PetscFunctionBegin;
  PetscCall(PICGetFaceVelocities(pic, &first, &nf, &U));
  PetscCall(PICGetGridFaces(pic, &N, &f));
  for (PetscInt k = 0; k < n; k++) {
    PetscReal s, pos[4], val[4], m, lm, rm, xi;
    PetscInt  c, j;
    PetscCall(CellOf(pic, x[k], &s, &c));
    j = c - first;
    PetscCheck(j >= 2 && j + 1 < nf, PETSC_COMM_SELF, PETSC_ERR_PLIB, "particle at %g: faces outside the local ones", (double)x[k]);
    pos[0] = c >= 1 ? f[c - 1] : f[0] - (f[1] - f[0]); /* a wall's mirror image */
    pos[1] = f[c];
    pos[2] = f[c + 1];
    pos[3] = c + 2 <= N ? f[c + 2] : f[N] + (f[N] - f[N - 1]);
    for (int q = 0; q < 4; q++) val[q] = U[j - 2 + q];
    m  = 0.5 * (pos[1] + pos[2]);
    lm = Lagrange3(m, pos, val);
    rm = Lagrange3(m, pos + 1, val + 1);
    {
      /* the parabola through (a, U_l), (m, (lm + rm)/2), (b, U_r) at x */
      const PetscReal p3[3] = {pos[1], m, pos[2]}, v3[3] = {val[1], 0.5 * (lm + rm), val[2]};
      xi   = s - c;
      v[k] = deriv ? Lagrange3Derivative(pos[1] + xi * (pos[2] - pos[1]), p3, v3) : Lagrange3(pos[1] + xi * (pos[2] - pos[1]), p3, v3);
    }
  }
  PetscFunctionReturn(0);
}

static PetscErrorCode QuadraticFaces(PIC pic, PetscInt n, const PetscReal x[], PetscReal v[], void *ctx)
{
  PetscFunctionBegin;
  PetscCall(QuadraticFacesEval(pic, n, x, v, PETSC_FALSE));
  PetscFunctionReturn(0);
}

/* its derivative, for -pic_density_update jacobian */
static PetscErrorCode QuadraticFacesDerivative(PIC pic, PetscInt n, const PetscReal x[], PetscReal dv[], void *ctx)
{
  PetscFunctionBegin;
  PetscCall(QuadraticFacesEval(pic, n, x, dv, PETSC_TRUE));
  PetscFunctionReturn(0);
}

static PetscErrorCode QuadraticFacesCreate(PIC pic)
{
  PetscFunctionBegin;
  PetscCall(PICInterpolationSetKernel(pic, QuadraticFaces, NULL));
  PetscCall(PICInterpolationSetDerivative(pic, QuadraticFacesDerivative));
  PetscFunctionReturn(0);
}

static PetscErrorCode LinearArrays(PIC pic, PetscInt n, const PetscReal x[], PetscReal v[], void *ctx)
{
  const PetscReal *U;
  PetscInt         first, nf;

  PetscFunctionBegin;
  PetscCall(PICGetFaceVelocities(pic, &first, &nf, &U));
  for (PetscInt k = 0; k < n; k++) {
    PetscReal s;
    PetscInt  c, j;
    PetscCall(CellOf(pic, x[k], &s, &c));
    j = c - first; /* right face of cell c */
    PetscCheck(j >= 1 && j < nf, PETSC_COMM_SELF, PETSC_ERR_PLIB, "particle at %g: face %" PetscInt_FMT " outside the %" PetscInt_FMT " local faces", (double)x[k], j, nf);
    v[k] = U[j - 1] + (U[j] - U[j - 1]) * (s - c);
  }
  PetscFunctionReturn(0);
}

static PetscErrorCode CellAverage(PIC pic, PetscInt n, const PetscReal x[], PetscReal v[], void *ctx)
{
  const PetscReal *U;
  PetscInt         first;

  PetscFunctionBegin;
  PetscCall(PICGetFaceVelocities(pic, &first, NULL, &U));
  for (PetscInt k = 0; k < n; k++) {
    PetscReal s;
    PetscInt  c;
    PetscCall(CellOf(pic, x[k], &s, &c));
    v[k] = 0.5 * (U[c - first - 1] + U[c - first]);
  }
  PetscFunctionReturn(0);
}

static PetscErrorCode LinearArraysCreate(PIC pic)
{
  PetscFunctionBegin;
  PetscCall(PICInterpolationSetKernel(pic, LinearArrays, NULL));
  PetscFunctionReturn(0);
}

static PetscErrorCode CellAverageCreate(PIC pic)
{
  PetscFunctionBegin;
  PetscCall(PICInterpolationSetKernel(pic, CellAverage, NULL));
  PetscFunctionReturn(0);
}

/* ---------------- viscosity ---------------------------------------------------------------- */
static PetscErrorCode StandardArrays(PIC pic, PetscInt n, const PetscReal rho[], const PetscReal c[], const PetscReal D[], PetscReal w[], PetscReal s[], void *ctx)
{
  PetscReal nu, mu;

  PetscFunctionBegin;
  PetscCall(PICGetViscosity(pic, &nu, &mu));
  for (PetscInt i = 0; i < n; i++) {
    const PetscReal q = PetscAbsReal(D[i]) - D[i];
    w[i]              = 0.5 * nu * rho[i] * c[i] * q + 0.5 * mu * rho[i] * PetscAbsReal(D[i]) * q;
    s[i]              = 2.0 * (nu * c[i] + mu * PetscAbsReal(D[i]));
  }
  PetscFunctionReturn(0);
}

static PetscErrorCode StandardArraysCreate(PIC pic)
{
  PetscFunctionBegin;
  PetscCall(PICViscositySetFunction(pic, StandardArrays, NULL));
  PetscFunctionReturn(0);
}

/* ---------------- density update: 1/(1 + tD) on arrays --------------------------------------- */
static PetscErrorCode VolumeArrays(PIC pic, PetscInt n, const PetscReal tD[], PetscReal f[], void *ctx)
{
  PetscFunctionBegin;
  for (PetscInt i = 0; i < n; i++) f[i] = 1.0 / (1.0 + tD[i]);
  PetscFunctionReturn(0);
}

static PetscErrorCode VolumeArraysCreate(PIC pic)
{
  PetscFunctionBegin;
  PetscCall(PICDensityUpdateSetFunction(pic, VolumeArrays, "1/(1 + tau div u) on arrays (a plug-in)", NULL));
  PetscFunctionReturn(0);
}

/* ---------------- scheme ------------------------------------------------------------------- */
static PetscErrorCode HarlowCreate(PIC pic)
{
  PetscFunctionBegin;
  PetscCall(PICSchemeSetParticleMethod(pic, PETSC_FALSE));
  PetscFunctionReturn(0);
}

int main(int argc, char **argv)
{
  PIC       pic;
  PetscBool help;

  PetscCall(PetscInitialize(&argc, &argv, NULL, "picgas test: plug-ins registered by the host program\n"));
  PetscCall(PICEOSRegister("stiffened_arrays", StiffCreate));
  PetscCall(PICInterpolationRegister("linear_arrays", LinearArraysCreate));
  PetscCall(PICInterpolationRegister("cell_average", CellAverageCreate));
  PetscCall(PICInterpolationRegister("quadratic_faces", QuadraticFacesCreate));
  PetscCall(PICViscosityRegister("standard_arrays", StandardArraysCreate));
  PetscCall(PICSchemeRegister("harlow", HarlowCreate));
  PetscCall(PICDensityUpdateRegister("volume_arrays", VolumeArraysCreate));
  PetscCall(PICCreate(PETSC_COMM_WORLD, &pic));
  PetscCall(PICSetFromOptions(pic));
  PetscCall(PICSetUp(pic));
  PetscCall(PetscOptionsHasHelp(NULL, &help));
  if (!help) {
    PetscCall(PICSolve(pic));
    PetscCall(PICPrintSummary(pic, NULL));
  }
  PetscCall(PICDestroy(&pic));
  PetscCall(PetscFinalize());
  return 0;
}
