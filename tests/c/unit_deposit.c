/*
   Unit test of the deposit: particles to cell sums to the cell state (19)-(22), through the
   library (PICParticlesDeposit(), PICStateFromAccumulators(), the particle pass of PICStep())
   and the public PICGetCellField(), PICGetTotals().

   1. Hand-placed particles (one rank): eight particles with chosen x, m, u, e, rho on four cells
      (one empty; particles at xmin, at xmax, exactly on interior faces), deposited from
      scratch; every cell's M, rho = M/h_i, u = sum m u / M, e = (sum m e + (sum m u^2 -
      M u^2)/2)/M and p (classic: (gamma - 1) rho e; individual: (gamma - 1) sum m rho_k e_k / M)
      against values worked out by hand as fractions, on a uniform and on a non-uniform grid.
   2. After set-up and after steps (any number of ranks; ctest runs 1 and 2): the cell state of
      every cell against the same sums recomputed here from all particles (their cells found by
      a scan of the faces), and the totals: sum M_i = sum m_k, sum M_i u_i = sum m_k u_k,
      sum M_i (e_i + u_i^2/2) = sum m_k (e_k + u_k^2/2) = PICGetTotals(); for schemes, kernels,
      grids and scenes of a table.
*/
#include "picimpl.h"
#include "unit_check.h"

/* A PIC with the given options, set up */
static PetscErrorCode Make(const char *scene, PetscInt cells, PetscInt ppc, const char *opts, PIC *pic)
{
  PetscFunctionBeginUser;
  PetscCall(PetscOptionsClear(NULL));
  if (opts) PetscCall(PetscOptionsInsertString(NULL, opts));
  PetscCall(PICCreate(PETSC_COMM_WORLD, pic));
  PetscCall(PICSetScene(*pic, scene));
  PetscCall(PICSetFromOptions(*pic));
  if (cells > 0) PetscCall(PICSetCells(*pic, cells));
  PetscCall(PICSetParticlesPerCell(*pic, ppc));
  PetscFunctionReturn(0);
}

/* The cell field name of all cells on this rank's part: values of owned cells into v[global index], others 0 */
static PetscErrorCode CellField(PIC pic, const char *name, PetscInt N, PetscReal v[], PetscInt *lo, PetscInt *hi)
{
  Vec                F;
  const PetscScalar *a;

  PetscFunctionBeginUser;
  PetscCall(PICGetCellField(pic, name, &F));
  PetscCall(VecGetOwnershipRange(F, lo, hi));
  PetscCall(VecGetArrayRead(F, &a));
  for (PetscInt c = 0; c < N; c++) v[c] = 0;
  for (PetscInt c = *lo; c < *hi; c++) v[c] = PetscRealPart(a[c - *lo]);
  PetscCall(VecRestoreArrayRead(F, &a));
  PetscCall(VecDestroy(&F));
  PetscFunctionReturn(0);
}

/* ---------------------------------------------------------------- 1. hand-placed particles */
/* clang-format off */
static const struct {
  PetscReal x, m, u, e, rho;
} hand[8] = {
  {0.0,  1.0, 1.0,  1.0, 0.5}, /* at xmin: cell 0 */
  {0.1,  2.0, -1.0, 2.0, 1.5}, /* cell 0 */
  {0.25, 3.0, 2.0,  3.0, 1.0}, /* on the face 1/4: cell 1 */
  {0.3,  0.5, 0.0,  4.0, 2.0}, /* cell 1 */
  {0.75, 1.0, -2.0, 1.0, 1.0}, /* on the face 3/4: cell 3 (cell 2 stays empty) */
  {0.8,  1.0, 2.0,  1.0, 3.0}, /* cell 3 */
  {0.9,  2.0, 0.5,  0.5, 1.0}, /* cell 3 */
  {1.0,  1.0, 0.0,  2.0, 4.0}, /* at xmax: clamped into cell 3 */
};
/* clang-format on */

/* by hand: cell 0: M = 3, sum m u = -1, sum m u^2 = 3, sum m e = 5, sum m rho e = 6.5
            cell 1: M = 7/2, sum m u = 6, sum m u^2 = 12, sum m e = 11, sum m rho e = 13
            cell 3: M = 5, sum m u = 1, sum m u^2 = 17/2, sum m e = 5, sum m rho e = 13
   e = (sum m e + (sum m u^2 - (sum m u)^2/M)/2)/M: 19/9, 166/49, 0, 183/100 */
static const PetscReal handM[4] = {3.0, 3.5, 0.0, 5.0}, handU[4] = {-1.0 / 3.0, 12.0 / 7.0, 0.0, 0.2};
static const PetscReal handE[4] = {19.0 / 9.0, 166.0 / 49.0, 0.0, 1.83}, handMRE[4] = {6.5, 13.0, 0.0, 13.0};

static PetscErrorCode TestHand(PetscBool individual, PetscBool uniform)
{
  const PetscReal faces[5] = {0.0, 0.25, 0.6, 0.75, 1.0}; /* the non-uniform grid: widths 1/4, 0.35, 0.15, 1/4 */
  const PetscReal gamma    = 1.4;
  PIC             pic;
  PICFields       f;
  DM              sw;
  PetscInt        n, lo, hi;
  PetscReal       M[4], rho[4], u[4], e[4], p[4], mass, energy;
  char            what[64];
  const long      failed0 = unit_failed;

  PetscFunctionBeginUser;
  PetscCall(PetscSNPrintf(what, sizeof(what), "%s, %s grid", individual ? "individual" : "classic", uniform ? "uniform" : "non-uniform"));
  PetscCall(Make("sod", 4, 2, individual ? "-pic_scheme individual -pic_pressure_average mass -pic_energy_exchange mass" : "-pic_scheme classic", &pic));
  if (!uniform) PetscCall(PICSetGridFaces(pic, 4, faces));
  PetscCall(PICSetUp(pic));
  PetscCall(PICGetSwarm(pic, &sw));
  PetscCall(DMSwarmGetLocalSize(sw, &n));
  CHECK_INT(n, 8);
  PetscCall(PICParticlesGetFields(pic, &f));
  CHECK(individual == (f.rho != NULL));
  for (PetscInt k = 0; k < 8 && k < n; k++) {
    f.x[k] = hand[k].x;
    f.m[k] = hand[k].m;
    f.u[k] = hand[k].u;
    f.e[k] = hand[k].e;
    if (f.rho) f.rho[k] = hand[k].rho;
  }
  PetscCall(PICParticlesRestoreFields(pic, &f));
  PetscCall(PICParticlesDeposit(pic));
  PetscCall(PICStateFromAccumulators(pic));
  PetscCall(CellField(pic, "M", 4, M, &lo, &hi));
  PetscCall(CellField(pic, "rho", 4, rho, &lo, &hi));
  PetscCall(CellField(pic, "u", 4, u, &lo, &hi));
  PetscCall(CellField(pic, "e", 4, e, &lo, &hi));
  PetscCall(CellField(pic, "p", 4, p, &lo, &hi));
  for (PetscInt c = 0; c < 4; c++) {
    const PetscReal hc = uniform ? 0.25 : faces[c + 1] - faces[c], eps = 4 * PETSC_MACHINE_EPSILON;
    CHECK_REAL(M[c], handM[c], eps, 0.0);
    CHECK_REAL(rho[c], handM[c] / hc, eps, 0.0);
    CHECK_REAL(u[c], handU[c], eps, 0.0);
    CHECK_REAL(e[c], handE[c], eps, 0.0);
    if (individual) CHECK_REAL(p[c], handM[c] > 0 ? (gamma - 1) * handMRE[c] / handM[c] : 0.0, eps, 0.0);
    else CHECK_REAL(p[c], (gamma - 1) * (handM[c] / hc) * handE[c], 2 * eps, 0.0);
  }
  PetscCall(PICGetTotals(pic, &mass, &energy));
  CHECK_REAL(mass, 11.5, 0.0, 0.0); /* exact */
  CHECK_REAL(energy, 32.75, PETSC_MACHINE_EPSILON, 0.0);
  {
    /* the deposit conserves energy: the cells hold the particles' total */
    PetscReal cellenergy = 0;
    for (PetscInt c = 0; c < 4; c++) cellenergy += M[c] * (e[c] + 0.5 * u[c] * u[c]);
    CHECK_REAL(cellenergy, 32.75, 8 * PETSC_MACHINE_EPSILON, 0.0);
  }
  if (unit_failed > failed0) PetscCall(PetscPrintf(PETSC_COMM_SELF, "  (in the hand-placed deposit, %s)\n", what));
  PetscCall(PICDestroy(&pic));
  PetscFunctionReturn(0);
}

/* ------------------------------------------------- 2. the state of a run against its particles */
typedef struct {
  const char *name, *scene;
  PetscInt    cells, ppc, steps;
  const char *opts;
} RunCase;

/* clang-format off */
static const RunCase runcases[] = {
  {"sod, classic, linear",                  "sod",       24, 5, 3, "-pic_scheme classic -pic_interp linear"},
  {"sod, individual, quadratic",            "sod",       24, 5, 3, "-pic_scheme individual -pic_pressure_average mass -pic_energy_exchange mass -pic_interp quadratic"},
  {"noh (inflow end), classic, stretched",  "noh",       30, 4, 3, "-pic_scheme classic -pic_grid stretched -pic_grid_stretch 1.04"},
  {"noh, individual, quadratic, stretched", "noh",       30, 4, 3, "-pic_scheme individual -pic_pressure_average mass -pic_energy_exchange mass -pic_interp quadratic -pic_grid stretched -pic_grid_stretch 0.97"},
  {"shu-osher, adaptive, regrid each step", "shuosher",  32, 4, 3, "-pic_scheme classic -pic_grid adaptive -pic_grid_interval 1"},
  {"vacuum (empty cells), individual",      "vacuum",    24, 4, 3, "-pic_scheme individual -pic_pressure_average mass -pic_energy_exchange mass"},
  {"blast wave, classic, quadratic",        "blastwave", 32, 3, 3, "-pic_scheme classic -pic_interp quadratic"},
};
/* clang-format on */

/* sum m, m u, m u^2, m e, m rho e and a scale of one cell */
typedef long double CellSums[6];

/* The cell sums of all particles of all ranks, accumulated in long double; c of each particle
   by a scan of the faces (xf[c] <= x < xf[c+1], the ends clamped) */
static PetscErrorCode ParticleSums(PIC pic, PetscInt N, const PetscReal *xf, CellSums *S, long double tot[4])
{
  PICFields   f;
  DM          sw;
  PetscInt    n;
  CellSums   *loc;
  long double ltot[4] = {0, 0, 0, 0};
  PetscReal   g;

  PetscFunctionBeginUser;
  PetscCall(PICGetGamma(pic, &g));
  PetscCall(PetscCalloc1(N, &loc));
  PetscCall(PICGetSwarm(pic, &sw));
  PetscCall(DMSwarmGetLocalSize(sw, &n));
  PetscCall(PICParticlesGetFields(pic, &f));
  for (PetscInt k = 0; k < n; k++) {
    const long double m = f.m[k], u = f.u[k], e = f.e[k];
    PetscInt          c = 0;
    while (c < N - 1 && xf[c + 1] <= f.x[k]) c++;
    loc[c][0] += m;
    loc[c][1] += m * u;
    loc[c][2] += m * u * u;
    loc[c][3] += m * e;
    loc[c][4] += f.rho ? m * f.rho[k] * e : 0;
    loc[c][5] += m * (fabsl(u) + e + u * u); /* a scale of the cell's sums, for the tolerances */
    ltot[0] += m;
    ltot[1] += m * u;
    ltot[2] += m * (e + 0.5L * u * u);
    ltot[3] += m * fabsl(u);
  }
  PetscCall(PICParticlesRestoreFields(pic, &f));
  PetscCallMPI(MPI_Allreduce(loc, S, 6 * N, MPI_LONG_DOUBLE, MPI_SUM, PetscObjectComm((PetscObject)pic)));
  PetscCallMPI(MPI_Allreduce(ltot, tot, 4, MPI_LONG_DOUBLE, MPI_SUM, PetscObjectComm((PetscObject)pic)));
  PetscCall(PetscFree(loc));
  PetscFunctionReturn(0);
}

static PetscErrorCode CheckAgainstParticles(PIC pic, const char *what)
{
  PetscInt         N, lo, hi, empty = 0;
  const PetscReal *xf;
  PetscReal       *M, *u, *e, *p, g, mass, energy, lsum[3] = {0, 0, 0}, sum[3];
  CellSums        *S;
  long double      tot[4];
  const char      *scheme;
  PetscBool        individual;
  const long       failed0 = unit_failed;

  PetscFunctionBeginUser;
  PetscCall(PICGetGridFaces(pic, &N, &xf));
  PetscCall(PICGetGamma(pic, &g));
  PetscCall(PICGetSchemeType(pic, &scheme));
  PetscCall(PetscStrcmp(scheme, "individual", &individual));
  PetscCall(PetscMalloc5(N, &S, N, &M, N, &u, N, &e, N, &p));
  PetscCall(ParticleSums(pic, N, xf, S, tot));
  PetscCall(CellField(pic, "M", N, M, &lo, &hi));
  PetscCall(CellField(pic, "u", N, u, &lo, &hi));
  PetscCall(CellField(pic, "e", N, e, &lo, &hi));
  PetscCall(CellField(pic, "p", N, p, &lo, &hi));
  for (PetscInt c = lo; c < hi; c++) {
    const long double Mh = S[c][0];
    if (Mh == 0) {
      empty++;
      CHECK_MSG(M[c] == 0 && u[c] == 0 && e[c] == 0, "%s: cell %d has no particles but M = %g, u = %g, e = %g", what, (int)c, (double)M[c], (double)u[c], (double)e[c]);
      continue;
    }
    {
      const long double uh = S[c][1] / Mh, eh = (S[c][3] + 0.5L * (S[c][2] - S[c][1] * uh)) / Mh, scale = S[c][5] / Mh;
      CHECK_REAL(M[c], (double)Mh, 2 * PETSC_MACHINE_EPSILON, 0.0);
      CHECK_REAL(u[c], (double)uh, 0.0, 1e-13 * (double)scale);
      CHECK_REAL(e[c], (double)eh, 1e-13, 1e-13 * (double)scale);
      if (individual) CHECK_REAL(p[c], (double)((g - 1) * S[c][4] / Mh), 1e-13, 0.0);
    }
    lsum[0] += M[c];
    lsum[1] += M[c] * u[c];
    lsum[2] += M[c] * (e[c] + 0.5 * u[c] * u[c]);
  }
  PetscCallMPI(MPI_Allreduce(lsum, sum, 3, MPIU_REAL, MPIU_SUM, PetscObjectComm((PetscObject)pic)));
  PetscCall(PICGetTotals(pic, &mass, &energy));
  CHECK_REAL(mass, (double)tot[0], 2 * PETSC_MACHINE_EPSILON, 0.0);
  CHECK_REAL(energy, (double)tot[2], 1e-14, 0.0);
  CHECK_REAL(sum[0], (double)tot[0], 1e-14, 0.0);
  CHECK_REAL(sum[1], (double)tot[1], 0.0, 1e-13 * (double)tot[3]);
  CHECK_REAL(sum[2], (double)tot[2], 1e-13, 0.0);
  if (unit_failed > failed0) PetscCall(PetscPrintf(PETSC_COMM_SELF, "  (in %s: %d cells, %d empty on this rank)\n", what, (int)N, (int)empty));
  PetscCall(PetscFree5(S, M, u, e, p));
  PetscFunctionReturn(0);
}

static PetscErrorCode TestRuns(void)
{
  PetscFunctionBeginUser;
  for (size_t k = 0; k < sizeof(runcases) / sizeof(runcases[0]); k++) {
    const RunCase *rc = &runcases[k];
    PIC            pic;
    char           what[160];
    PetscCall(Make(rc->scene, rc->cells, rc->ppc, rc->opts, &pic));
    PetscCall(PICSetUp(pic));
    PetscCall(PetscSNPrintf(what, sizeof(what), "%s, after set-up", rc->name));
    PetscCall(CheckAgainstParticles(pic, what));
    for (PetscInt s = 1; s <= rc->steps; s++) {
      PetscCall(PICStep(pic));
      PetscCall(PetscSNPrintf(what, sizeof(what), "%s, after step %d", rc->name, (int)s));
      PetscCall(CheckAgainstParticles(pic, what));
    }
    PetscCall(PICDestroy(&pic));
  }
  PetscFunctionReturn(0);
}

int main(int argc, char **argv)
{
  int         status;
  PetscMPIInt size;

  PetscCall(PetscInitialize(&argc, &argv, NULL, "unit test: the deposit\n"));
  PetscCallMPI(MPI_Comm_size(PETSC_COMM_WORLD, &size));
  if (size == 1) { /* the hand-placed particles are all on one rank */
    PetscCall(TestHand(PETSC_FALSE, PETSC_TRUE));
    PetscCall(TestHand(PETSC_TRUE, PETSC_TRUE));
    PetscCall(TestHand(PETSC_FALSE, PETSC_FALSE));
    PetscCall(TestHand(PETSC_TRUE, PETSC_FALSE));
  }
  PetscCall(TestRuns());
  status = UnitSummary("unit_deposit", PETSC_COMM_WORLD);
  PetscCall(PetscFinalize());
  return status;
}
