/*
   Unit test of the cell search of src/picimpl.h: PICCellOf() (uniform grid), PICCellOfFaces()
   (bisection on a face table) and PICCellOfFacesNear() (a guess first, then bisection).

   The definition they must meet, written out here as a brute-force scan: on faces
   xf[0] < ... < xf[N] the cell of x is the c with xf[c] <= x < xf[c+1], clamped to 0 .. N-1
   (x below xf[0] is in cell 0, x at or beyond xf[N] in cell N - 1). Checked on uniform,
   geometrically stretched, random (widths from 1e-6 to 1) and one-ulp-wide cell tables, and on
   1 and 2 cells, for random points, every face exactly, the doubles next to every face, the
   ends and points outside; the guess version for every kind of guess (right, neighbours, far,
   outside 0 .. N-1). PICCellOf() must give floor((x - xmin)/h) clamped: the scan's cell except
   within round-off of a face, where it may be either neighbour.
*/
#include "picimpl.h"
#include "unit_check.h"

static unsigned long long rng = 0x9E3779B97F4A7C15ull;

static double Uniform01(void) /* xorshift64*, deterministic */
{
  rng ^= rng >> 12;
  rng ^= rng << 25;
  rng ^= rng >> 27;
  return (double)((rng * 2685821657736338717ull) >> 11) * (1.0 / 9007199254740992.0);
}

static PetscInt Brute(PetscReal x, const PetscReal *xf, PetscInt N)
{
  PetscInt c = 0;
  for (PetscInt k = 0; k < N; k++)
    if (xf[k] <= x) c = k;
  return c;
}

/* The points to try on a table: random ones over the table and a tenth beyond each end, the
   faces, the doubles next to them, far outside */
static PetscInt Points(const PetscReal *xf, PetscInt N, PetscInt nrand, PetscReal *x)
{
  const PetscReal L = xf[N] - xf[0];
  PetscInt        n = 0;

  for (PetscInt i = 0; i < nrand; i++) x[n++] = xf[0] - 0.1 * L + 1.2 * L * Uniform01();
  for (PetscInt c = 0; c <= N; c++) {
    x[n++] = xf[c];
    x[n++] = nextafter(xf[c], -INFINITY);
    x[n++] = nextafter(xf[c], INFINITY);
  }
  x[n++] = xf[0] - 10 * L;
  x[n++] = xf[N] + 10 * L;
  x[n++] = -INFINITY;
  x[n++] = INFINITY;
  return n;
}

static void CheckTable(const char *name, const PetscReal *xf, PetscInt N)
{
  const PetscInt nrand = 2000;
  PetscReal     *x     = (PetscReal *)malloc(sizeof(PetscReal) * (nrand + 3 * (N + 1) + 4));
  const PetscInt n     = Points(xf, N, nrand, x);
  long           bad = 0, badnear = 0;

  for (PetscInt c = 0; c < N; c++) CHECK_MSG(xf[c] < xf[c + 1], "%s: faces %d, %d not increasing", name, (int)c, (int)c + 1);
  for (PetscInt i = 0; i < n; i++) {
    const PetscInt want = Brute(x[i], xf, N), got = PICCellOfFaces(x[i], xf, N);
    const PetscInt guesses[] = {-5, -1, 0, 1, want - 2, want - 1, want, want + 1, want + 2, N / 2, N - 2, N - 1, N, N + 3, (PetscInt)(Uniform01() * N)};
    if (got != want) {
      if (bad++ < 5) CHECK_MSG(got == want, "%s: PICCellOfFaces(%.17g) = %d, the scan gives %d", name, x[i], (int)got, (int)want);
    }
    for (size_t j = 0; j < sizeof(guesses) / sizeof(guesses[0]); j++) {
      const PetscInt gn = PICCellOfFacesNear(x[i], xf, N, guesses[j]);
      if (gn != want && badnear++ < 5) CHECK_MSG(gn == want, "%s: PICCellOfFacesNear(%.17g, guess %d) = %d, the scan gives %d", name, x[i], (int)guesses[j], (int)gn, (int)want);
    }
  }
  CHECK_MSG(bad == 0 && badnear == 0, "%s: %ld points in the wrong cell by bisection, %ld by the guess", name, bad, badnear);
  /* the faces themselves and the ends, explicitly */
  for (PetscInt c = 0; c < N; c++) CHECK_INT(PICCellOfFaces(xf[c], xf, N), c);
  CHECK_INT(PICCellOfFaces(xf[N], xf, N), N - 1);
  CHECK_INT(PICCellOfFaces(nextafter(xf[0], -INFINITY), xf, N), 0);
  if (N > 1) CHECK_INT(PICCellOfFaces(nextafter(xf[1], -INFINITY), xf, N), 0);
  CHECK_INT(PICCellOfFaces(nextafter(xf[N], -INFINITY), xf, N), N - 1);
  free(x);
}

/* The uniform grid: floor((x - xmin)/h) clamped, i.e. the scan's cell on the faces xmin + c h
   except within round-off of a face */
static void CheckUniform(PetscReal xmin, PetscReal xmax, PetscInt N)
{
  const PetscReal h = (xmax - xmin) / N, hinv = 1.0 / h;
  PetscReal      *xf  = (PetscReal *)malloc(sizeof(PetscReal) * (N + 1));
  long            bad = 0, near = 0;

  for (PetscInt c = 0; c <= N; c++) xf[c] = xmin + c * h;
  for (PetscInt i = 0; i < 20000; i++) {
    const PetscReal x    = xmin - 0.5 * (xmax - xmin) + 2.0 * (xmax - xmin) * Uniform01();
    const PetscInt  want = Brute(x, xf, N), got = PICCellOf(x, xmin, hinv, N);
    const PetscReal s = (x - xmin) * hinv;
    /* round-off: s within a few ulps of an integer */
    if (PetscAbsReal(s - round(s)) < 1e-12 * (1.0 + PetscAbsReal(s))) {
      near++;
      if (!(got == want || got == want - 1 || got == want + 1)) bad++;
    } else if (got != want) {
      if (bad++ < 5) CHECK_MSG(got == want, "uniform [%g, %g] N = %d: PICCellOf(%.17g) = %d, the scan gives %d", xmin, xmax, (int)N, x, (int)got, (int)want);
    }
  }
  CHECK_MSG(bad == 0, "uniform [%g, %g] N = %d: %ld points in a wrong cell (%ld near a face)", xmin, xmax, (int)N, bad, near);
  for (PetscInt c = 0; c < N; c++) {
    const PetscReal mid = xmin + (c + 0.5) * h; /* cell centres, and points just inside the faces */
    CHECK_INT(PICCellOf(mid, xmin, hinv, N), c);
    CHECK_INT(PICCellOf(xmin + (c + 1e-9) * h, xmin, hinv, N), c);
    CHECK_INT(PICCellOf(xmin + (c + 1 - 1e-9) * h, xmin, hinv, N), c);
  }
  CHECK_INT(PICCellOf(xmin, xmin, hinv, N), 0);
  CHECK_INT(PICCellOf(xmax, xmin, hinv, N), N - 1);
  CHECK_INT(PICCellOf(nextafter(xmin, -INFINITY), xmin, hinv, N), 0);
  CHECK_INT(PICCellOf(xmin - 0.4 * (xmax - xmin), xmin, hinv, N), 0);
  CHECK_INT(PICCellOf(xmax + 0.4 * (xmax - xmin), xmin, hinv, N), N - 1);
  CheckTable("uniform table", xf, N);
  free(xf);
}

int main(int argc, char **argv)
{
  int status;

  PetscCall(PetscInitialize(&argc, &argv, NULL, "unit test: cell search\n"));
  CheckUniform(0.0, 1.0, 100);
  CheckUniform(-1.3, 2.1, 37);
  CheckUniform(-1e3, -9.9e2, 7);
  CheckUniform(0.0, 1.0, 1);
  {
    /* geometric widths h0 r^c, r = 1.1 */
    const PetscInt N = 50;
    PetscReal      xf[51], s = 0, w = 1;
    for (PetscInt c = 0; c < N; c++, w *= 1.1) s += w;
    xf[0] = 0;
    w     = 1;
    for (PetscInt c = 0; c < N; c++, w *= 1.1) xf[c + 1] = xf[c] + w / s;
    CheckTable("stretched 1.1", xf, N);
  }
  {
    /* random widths, log-uniform in [1e-6, 1] */
    const PetscInt N = 200;
    PetscReal      xf[201];
    xf[0] = -0.5;
    for (PetscInt c = 0; c < N; c++) xf[c + 1] = xf[c] + PetscPowReal(10.0, -6.0 * Uniform01());
    CheckTable("random widths", xf, N);
  }
  {
    /* cells one ulp wide between ordinary ones */
    const PetscInt N = 9;
    PetscReal      xf[10];
    xf[0] = 0.25;
    for (PetscInt c = 0; c < N; c++) xf[c + 1] = c % 3 == 1 ? nextafter(xf[c], INFINITY) : xf[c] + 0.125;
    CheckTable("one-ulp cells", xf, N);
  }
  {
    const PetscReal one[2] = {-1.0, 1.0}, two[3] = {0.0, 1e-3, 1.0};
    CheckTable("one cell", one, 1);
    CheckTable("two cells", two, 2);
  }
  status = UnitSummary("unit_cellsearch", PETSC_COMM_WORLD);
  PetscCall(PetscFinalize());
  return status;
}
