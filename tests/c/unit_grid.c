/*
   Unit test of the grid's face placement (src/grid.c): the equidistribution of the adaptive
   grid, Equidistribute() (a static function: this file includes grid.c, and links the
   library's objects for the rest), and the faces that set-up builds for the stretched and
   adaptive grids, through the public calls.

   Equidistribute(N, X, w, hmin, hmax, r, ...) places new faces Y so that every new cell holds
   the same integral of the monitor w (piecewise constant on the cells of X), then limits the
   widths to [hmin, hmax] and neighbour ratios to r. Checked:
   - without active limits: the integral of w over each new cell, computed here by overlapping
     the two face sets, is the total / N (to 1e-9 relative); a constant monitor gives uniform
     faces whatever X is;
   - always: Y[0] = X[0] and Y[N] = X[N] exactly, the faces strictly increase;
   - with limits: every neighbour ratio is within r (to round-off) and the widths within
     [hmin, hmax] to the accuracy the fixed 32 rounds give, (1 - hmin N/L)^32 relative (the
     comment in grid.c); and the limits did act (the same monitor without them breaks them).
   Set-up: a stretched grid's widths are in the ratio -pic_grid_stretch; the adaptive grid of
   Sod's shock tube keeps -pic_grid_ratio and the width limits and is finest at the initial
   discontinuity; faces given with PICSetGridFaces() are the grid's faces.
*/
#include "grid.c"
#include "unit_check.h"

static unsigned long long rng = 0x2545F4914F6CDD1Dull;

static double Uniform01(void) /* xorshift64*, deterministic */
{
  rng ^= rng >> 12;
  rng ^= rng << 25;
  rng ^= rng >> 27;
  return (double)((rng * 2685821657736338717ull) >> 11) * (1.0 / 9007199254740992.0);
}

/* integral over [a, b] of w, piecewise constant on the cells of X[0..N] */
static PetscReal Integral(PetscInt N, const PetscReal X[], const PetscReal w[], PetscReal a, PetscReal b)
{
  PetscReal s = 0;
  for (PetscInt i = 0; i < N; i++) {
    const PetscReal lo = PetscMax(a, X[i]), hi = PetscMin(b, X[i + 1]);
    if (hi > lo) s += w[i] * (hi - lo);
  }
  return s;
}

typedef enum {
  X_UNIFORM,
  X_RANDOM
} XKind;

typedef enum {
  W_CONSTANT,
  W_RANDOM,
  W_STEP,
  W_SPIKE
} WKind;

typedef struct {
  const char *name;
  PetscInt    N;
  XKind       x;
  WKind       w;
  PetscReal   hmin, hmax, r; /* in units of L/N; r = 0: no limits (hmin 0, hmax L, r 1e30) */
} EquiCase;

/* clang-format off */
static const EquiCase equicases[] = {
  {"constant w, uniform X",           40, X_UNIFORM, W_CONSTANT, 0, 0, 0},
  {"constant w, random X",            40, X_RANDOM,  W_CONSTANT, 0, 0, 0},
  {"random w, uniform X",             64, X_UNIFORM, W_RANDOM,   0, 0, 0},
  {"random w, random X",              64, X_RANDOM,  W_RANDOM,   0, 0, 0},
  {"step w, random X",                50, X_RANDOM,  W_STEP,     0, 0, 0},
  {"spike w, uniform X",              33, X_UNIFORM, W_SPIKE,    0, 0, 0},
  {"step w, ratio 1.2, widths 1/4-4", 50, X_UNIFORM, W_STEP,     0.25, 4.0, 1.2},
  {"spike w, ratio 1.1, widths 1/5-3", 64, X_RANDOM, W_SPIKE,    0.2, 3.0, 1.1},
  {"random w, ratio 1.05",            64, X_RANDOM,  W_RANDOM,   0.1, 10.0, 1.05},
};
/* clang-format on */

static void Fill(const EquiCase *c, PetscReal X[], PetscReal w[])
{
  const PetscInt N = c->N;
  X[0]             = -0.7;
  for (PetscInt i = 0; i < N; i++) X[i + 1] = X[i] + (c->x == X_UNIFORM ? 2.0 / N : 0.2 + Uniform01());
  for (PetscInt i = 0; i < N; i++) {
    const PetscReal xc = 0.5 * (X[i] + X[i + 1]), t = (xc - X[0]) / (X[N] - X[0]);
    switch (c->w) {
    case W_CONSTANT: w[i] = 3.5; break;
    case W_RANDOM: w[i] = 1.0 + 99.0 * Uniform01(); break;
    case W_STEP: w[i] = t < 0.5 ? 1.0 : 1000.0; break;
    case W_SPIKE: w[i] = 1.0 + 500.0 * PetscExpReal(-PetscSqr((t - 0.3) / 0.02)); break;
    }
  }
}

static void CheckEquidistribute(const EquiCase *c)
{
  const PetscInt N = c->N;
  PetscReal      X[129], w[128], W[129], h[129], Y[129], L, hu, hmin, hmax, r, total, rmax = 1, wmin = PETSC_MAX_REAL, wmax = 0;

  Fill(c, X, w);
  L    = X[N] - X[0];
  hu   = L / N;
  hmin = c->r > 0 ? c->hmin * hu : 0.0;
  hmax = c->r > 0 ? c->hmax * hu : 2 * L;
  r    = c->r > 0 ? c->r : 1e30;
  Equidistribute(N, X, w, hmin, hmax, r, W, h, Y);

  CHECK_MSG(Y[0] == X[0] && Y[N] == X[N], "%s: ends moved: Y[0] = %.17g (X[0] = %.17g), Y[N] = %.17g (X[N] = %.17g)", c->name, Y[0], X[0], Y[N], X[N]);
  for (PetscInt k = 0; k < N; k++) {
    CHECK_MSG(Y[k + 1] > Y[k], "%s: faces %d, %d do not increase: %.17g, %.17g", c->name, (int)k, (int)k + 1, Y[k], Y[k + 1]);
    wmin = PetscMin(wmin, Y[k + 1] - Y[k]);
    wmax = PetscMax(wmax, Y[k + 1] - Y[k]);
    if (k) rmax = PetscMax(rmax, PetscMax((Y[k + 1] - Y[k]) / (Y[k] - Y[k - 1]), (Y[k] - Y[k - 1]) / (Y[k + 1] - Y[k])));
  }
  total = Integral(N, X, w, X[0], X[N]);
  if (c->r == 0) {
    /* equidistribution: each new cell holds total/N of the monitor */
    for (PetscInt k = 0; k < N; k++) CHECK_REAL(Integral(N, X, w, Y[k], Y[k + 1]), total / N, 1e-9, 0.0);
    if (c->w == W_CONSTANT)
      for (PetscInt k = 0; k <= N; k++) CHECK_REAL(Y[k], X[0] + k * hu, 0.0, 1e-12 * L);
    if (c->w != W_CONSTANT) CHECK_MSG(wmax > 1.5 * wmin, "%s: the faces did not move with the monitor (widths %g .. %g)", c->name, (double)wmin, (double)wmax);
  } else {
    const PetscReal tol = PetscPowReal(1 - c->hmin, 32) + 1e-12; /* (1 - hmin N/L)^rounds */
    PetscReal       W2[129], h2[129], Y2[129], rfree = 1;
    CHECK_MSG(rmax <= r * (1 + 1e-9), "%s: neighbour width ratio %.15g exceeds %g", c->name, (double)rmax, (double)r);
    CHECK_MSG(wmin >= hmin * (1 - tol), "%s: narrowest width %.15g below the limit %.15g", c->name, (double)wmin, (double)hmin);
    CHECK_MSG(wmax <= hmax * (1 + tol), "%s: widest width %.15g above the limit %.15g", c->name, (double)wmax, (double)hmax);
    /* the same monitor without limits breaks the ratio: the limits did the work */
    Equidistribute(N, X, w, 0.0, 2 * L, 1e30, W2, h2, Y2);
    for (PetscInt k = 1; k < N; k++) rfree = PetscMax(rfree, PetscMax((Y2[k + 1] - Y2[k]) / (Y2[k] - Y2[k - 1]), (Y2[k] - Y2[k - 1]) / (Y2[k + 1] - Y2[k])));
    CHECK_MSG(rfree > r * 1.01, "%s: the unlimited faces keep the ratio already (%g): the case tests nothing", c->name, (double)rfree);
  }
}

/* A PIC on the Sod problem with the given options, set up */
static PetscErrorCode SetUpSod(PetscInt cells, const char *const opts[][2], PIC *pic)
{
  PetscFunctionBeginUser;
  PetscCall(PetscOptionsClear(NULL));
  for (PetscInt i = 0; opts[i][0]; i++) PetscCall(PetscOptionsSetValue(NULL, opts[i][0], opts[i][1]));
  PetscCall(PICCreate(PETSC_COMM_WORLD, pic));
  PetscCall(PICSetScene(*pic, "sod"));
  PetscCall(PICSetFromOptions(*pic));
  PetscCall(PICSetCells(*pic, cells));
  PetscCall(PICSetParticlesPerCell(*pic, 2));
  PetscCall(PICSetUp(*pic));
  PetscFunctionReturn(0);
}

static PetscErrorCode TestSetUpFaces(void)
{
  PIC              pic;
  PetscInt         n;
  const PetscReal *xf;
  PetscReal        xmin, xmax;

  PetscFunctionBeginUser;
  {
    const char *const opts[][2] = {{"-pic_grid", "stretched"}, {"-pic_grid_stretch", "1.05"}, {NULL, NULL}};
    PetscCall(SetUpSod(40, opts, &pic));
    PetscCall(PICGetGridFaces(pic, &n, &xf));
    PetscCall(PICGetDomain(pic, &xmin, &xmax));
    CHECK_INT(n, 40);
    CHECK(xf[0] == xmin && xf[n] == xmax);
    for (PetscInt c = 1; c < n; c++) CHECK_REAL((xf[c + 1] - xf[c]) / (xf[c] - xf[c - 1]), 1.05, 1e-10, 0.0);
    PetscCall(PICDestroy(&pic));
  }
  {
    const PetscReal ratio = 1.1, minw = 0.25, maxw = 4.0;
    /* -pic_grid_noise 0: with 2 particles per cell the default would take Sod's jumps for counting noise */
    const char *const opts[][2] = {{"-pic_grid", "adaptive"}, {"-pic_grid_ratio", "1.1"}, {"-pic_grid_min_width", "0.25"}, {"-pic_grid_max_width", "4"}, {"-pic_grid_noise", "0"}, {NULL, NULL}};
    PetscReal         hu, wmin = PETSC_MAX_REAL, wmax = 0, rmax = 1;
    PetscInt          cmin = -1, c05;
    PetscCall(SetUpSod(64, opts, &pic));
    PetscCall(PICGetGridFaces(pic, &n, &xf));
    PetscCall(PICGetDomain(pic, &xmin, &xmax));
    hu = (xmax - xmin) / n;
    CHECK(xf[0] == xmin && xf[n] == xmax);
    for (PetscInt c = 0; c < n; c++) {
      const PetscReal wc = xf[c + 1] - xf[c];
      CHECK_MSG(wc > 0, "adaptive: face %d at %g not right of face %d at %g", (int)c + 1, (double)xf[c + 1], (int)c, (double)xf[c]);
      if (wc < wmin) {
        wmin = wc;
        cmin = c;
      }
      wmax = PetscMax(wmax, wc);
      if (c) rmax = PetscMax(rmax, PetscMax(wc / (xf[c] - xf[c - 1]), (xf[c] - xf[c - 1]) / wc));
    }
    c05 = PICCellOfFaces(0.5, xf, n); /* Sod's discontinuity */
    CHECK_MSG(rmax <= ratio * (1 + 1e-9), "adaptive: neighbour ratio %.15g above -pic_grid_ratio %g", (double)rmax, (double)ratio);
    CHECK_MSG(wmin >= minw * hu * (1 - 1e-3) && wmax <= maxw * hu * (1 + 1e-3), "adaptive: widths %g .. %g outside [%g, %g]", (double)wmin, (double)wmax, (double)(minw * hu), (double)(maxw * hu));
    CHECK_MSG(wmin < 0.9 * hu && PetscAbsInt(cmin - c05) <= 1, "adaptive: the narrowest cell %d (width %g of the uniform %g) is not at the discontinuity (cell %d)", (int)cmin, (double)wmin, (double)hu, (int)c05);
    CHECK_MSG(xf[1] - xf[0] > hu && xf[n] - xf[n - 1] > hu, "adaptive: the end cells (%g, %g) are not wider than uniform (%g)", (double)(xf[1] - xf[0]), (double)(xf[n] - xf[n - 1]), (double)hu);
    PetscCall(PICDestroy(&pic));
  }
  {
    /* a table of faces is taken as it is */
    PetscReal f[9] = {0.0, 0.05, 0.1, 0.2, 0.35, 0.5, 0.7, 0.85, 1.0};
    PetscCall(PetscOptionsClear(NULL));
    PetscCall(PICCreate(PETSC_COMM_WORLD, &pic));
    PetscCall(PICSetScene(pic, "sod"));
    PetscCall(PICSetFromOptions(pic));
    PetscCall(PICSetGridFaces(pic, 8, f));
    PetscCall(PICSetParticlesPerCell(pic, 2));
    PetscCall(PICSetUp(pic));
    PetscCall(PICGetGridFaces(pic, &n, &xf));
    CHECK_INT(n, 8);
    for (PetscInt c = 0; c <= 8 && n == 8; c++) CHECK(xf[c] == f[c]);
    PetscCall(PICDestroy(&pic));
  }
  PetscFunctionReturn(0);
}

int main(int argc, char **argv)
{
  int status;

  PetscCall(PetscInitialize(&argc, &argv, NULL, "unit test: face placement of the grid\n"));
  for (size_t k = 0; k < sizeof(equicases) / sizeof(equicases[0]); k++) CheckEquidistribute(&equicases[k]);
  PetscCall(TestSetUpFaces());
  status = UnitSummary("unit_grid", PETSC_COMM_WORLD);
  PetscCall(PetscFinalize());
  return status;
}
