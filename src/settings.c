/* The PIC object's settings and queries: PICSet.../PICGet... of the scene, the grid, the
   particles, the gas, the ends, the output, and the state of a run.

   A setter is where its value's range is checked, once, for the options (src/options.c hands
   every value to its setter) and for a caller of the API alike; its message names the option of
   the value ("-pic_cfl 2 is out of range: need 0 < cfl < 1", with the object's prefix). */
#include "picimpl.h"

#define PIC_SETTER_CHECK(pic) \
  do { \
    PetscValidHeaderSpecific(pic, PIC_CLASSID, 1); \
    PetscCheck(!(pic)->setupcalled, PetscObjectComm((PetscObject)(pic)), PETSC_ERR_ORDER, "settings must come before PICSetUp()"); \
  } while (0)

/*@C PICGetScene - the name of the scene. Not Collective. Level: beginner @*/
PetscErrorCode PICGetScene(PIC pic, const char *name[])
{
  PetscFunctionBegin;
  PetscValidHeaderSpecific(pic, PIC_CLASSID, 1);
  *name = pic->scene.name;
  PetscFunctionReturn(0);
}

/*@ PICGetParticlesPerCell - initial particles per cell (-pic_ppc). Not Collective. Level: beginner @*/
PetscErrorCode PICGetParticlesPerCell(PIC pic, PetscInt *n)
{
  PetscFunctionBegin;
  PetscValidHeaderSpecific(pic, PIC_CLASSID, 1);
  *n = pic->ppc;
  PetscFunctionReturn(0);
}

/*@ PICGetCFL - the Courant factor (-pic_cfl). Not Collective. Level: beginner @*/
PetscErrorCode PICGetCFL(PIC pic, PetscReal *cfl)
{
  PetscFunctionBegin;
  PetscValidHeaderSpecific(pic, PIC_CLASSID, 1);
  *cfl = pic->cfl;
  PetscFunctionReturn(0);
}

/*@ PICGetFinalTime - the final time (the TS's, -pic_ts_max_time, once the options are read). Not Collective. Level: beginner @*/
PetscErrorCode PICGetFinalTime(PIC pic, PetscReal *t)
{
  PetscFunctionBegin;
  PetscValidHeaderSpecific(pic, PIC_CLASSID, 1);
  *t = pic->tfinal;
  if (pic->ts) PetscCall(TSGetMaxTime(pic->ts, t));
  PetscFunctionReturn(0);
}

/*@ PICGetNumberOfParticles - the global number of particles (0 for a scheme without particles). Collective. Level: intermediate @*/
PetscErrorCode PICGetNumberOfParticles(PIC pic, PetscInt *n)
{
  PetscFunctionBegin;
  PetscValidHeaderSpecific(pic, PIC_CLASSID, 1);
  *n = 0;
  if (pic->sw) PetscCall(DMSwarmGetSize(pic->sw, n));
  PetscFunctionReturn(0);
}

/* Total mass and energy by the scheme. Collective. */
PetscErrorCode PICComputeTotals(PIC pic, PetscReal *mass, PetscReal *energy)
{
  PetscFunctionBegin;
  PetscCall((*pic->scheme.ops.totals)(pic, mass, energy));
  PetscFunctionReturn(0);
}

/*@
   PICGetParticleVolumes - the geometric consistency of the particles' own volumes V_k =
   m_k/rho_k (schemes with individual particle densities): how well they fill the space they
   are in

   Collective; after PICSetUp() (between steps)

   Input Parameter:
.  pic - the object

   Output Parameters:
+  volume - the total particle volume sum m_k/rho_k (or NULL)
.  length - the length the gas fills: the total width of the cells that hold particles, the
            domain's length without vacuum (or NULL); volume/length - 1 is the global mismatch
.  mean - the mean over the cells with particles of |sum_{k in i} V_k / h_i - 1| (or NULL)
-  max - the largest of them (or NULL)

   Notes:
   The summary line (particle_volume_rel, volume_mismatch_mean, volume_mismatch_max), the
   output's root attributes and -pic_view report the same numbers. A scheme without particle
   densities (classic, lagrange) is an error (PETSC_ERR_ARG_WRONGSTATE).

   Level: intermediate

.seealso: PICSetDensityUpdateType(), PICSetPressureAverage()
@*/
PetscErrorCode PICGetParticleVolumes(PIC pic, PetscReal *volume, PetscReal *length, PetscReal *mean, PetscReal *max)
{
  PetscFunctionBegin;
  PetscValidHeaderSpecific(pic, PIC_CLASSID, 1);
  PetscCheck(pic->setupcalled, PetscObjectComm((PetscObject)pic), PETSC_ERR_ORDER, "PICGetParticleVolumes() needs PICSetUp() first");
  PetscCheck(pic->scheme.ops.volumes, PetscObjectComm((PetscObject)pic), PETSC_ERR_ARG_WRONGSTATE, "scheme '%s' has no particle densities, hence no particle volumes", pic->scheme.name);
  PetscCall((*pic->scheme.ops.volumes)(pic, volume, length, mean, max));
  PetscFunctionReturn(0);
}

/*@ PICSetDensityUpdate - the individual scheme's particle density factor by number: PIC_DENSITY_EXP, exp(-tau div u) of (25), PIC_DENSITY_VOLUME, 1/(1 + tau div u), or PIC_DENSITY_JACOBIAN, 1/(1 + tau v'(x_k)) (-pic_density_update); the built-ins of PICSetDensityUpdateType(), which takes their names. Not Collective. Level: intermediate @*/
PetscErrorCode PICSetDensityUpdate(PIC pic, PICDensityUpdate d)
{
  PetscFunctionBegin;
  PIC_SETTER_CHECK(pic);
  PetscCheck(d == PIC_DENSITY_EXP || d == PIC_DENSITY_VOLUME || d == PIC_DENSITY_JACOBIAN, PetscObjectComm((PetscObject)pic), PETSC_ERR_ARG_OUTOFRANGE, "density update %d is out of range: PIC_DENSITY_EXP, PIC_DENSITY_VOLUME or PIC_DENSITY_JACOBIAN", (int)d);
  PetscCall(PICSetDensityUpdateType(pic, PICDensityUpdates[d]));
  PetscFunctionReturn(0);
}

/*@ PICSetParticlesPerCell - initial particles per cell, 1 <= n <= PETSC_MAX_INT/8 (-pic_ppc). Level: beginner @*/
PetscErrorCode PICSetParticlesPerCell(PIC pic, PetscInt n)
{
  char opt[256];

  PetscFunctionBegin;
  PIC_SETTER_CHECK(pic);
  PetscCall(PICGetOptionName(pic, "-pic_ppc", opt, sizeof(opt)));
  PetscCheck(n >= 1 && n <= PETSC_MAX_INT / 8, PetscObjectComm((PetscObject)pic), PETSC_ERR_ARG_OUTOFRANGE, "%s %" PetscInt_FMT " is out of range: particles per cell must be at least 1 and at most %d", opt, n, (int)(PETSC_MAX_INT / 8));
  pic->ppc = n;
  PetscFunctionReturn(0);
}

/*@ PICSetCFL - Courant factor alpha of (11), 0 < alpha < 1 (-pic_cfl). Level: beginner @*/
PetscErrorCode PICSetCFL(PIC pic, PetscReal cfl)
{
  char opt[256];

  PetscFunctionBegin;
  PIC_SETTER_CHECK(pic);
  PetscCall(PICGetOptionName(pic, "-pic_cfl", opt, sizeof(opt)));
  PetscCheck(cfl > 0 && cfl < 1, PetscObjectComm((PetscObject)pic), PETSC_ERR_ARG_OUTOFRANGE, "%s %g is out of range: need 0 < cfl < 1", opt, (double)cfl);
  pic->cfl = cfl;
  PetscFunctionReturn(0);
}

/*@ PICSetViscosity - linear nu and quadratic mu coefficients of (14)-(15), >= 0 (-pic_visc_linear, -pic_visc_quadratic). Level: beginner @*/
PetscErrorCode PICSetViscosity(PIC pic, PetscReal nu, PetscReal mu)
{
  char opt[2][256];

  PetscFunctionBegin;
  PIC_SETTER_CHECK(pic);
  PetscCall(PICGetOptionName(pic, "-pic_visc_linear", opt[0], sizeof(opt[0])));
  PetscCall(PICGetOptionName(pic, "-pic_visc_quadratic", opt[1], sizeof(opt[1])));
  PetscCheck(nu >= 0, PetscObjectComm((PetscObject)pic), PETSC_ERR_ARG_OUTOFRANGE, "%s %g is out of range: need >= 0", opt[0], (double)nu);
  PetscCheck(mu >= 0, PetscObjectComm((PetscObject)pic), PETSC_ERR_ARG_OUTOFRANGE, "%s %g is out of range: need >= 0", opt[1], (double)mu);
  pic->nu = nu;
  pic->mu = mu;
  PetscFunctionReturn(0);
}

/*@ PICSetGamma - ratio of specific heats, > 1 (-pic_gamma). Level: beginner @*/
PetscErrorCode PICSetGamma(PIC pic, PetscReal g)
{
  char opt[256];

  PetscFunctionBegin;
  PIC_SETTER_CHECK(pic);
  PetscCall(PICGetOptionName(pic, "-pic_gamma", opt, sizeof(opt)));
  PetscCheck(g > 1, PetscObjectComm((PetscObject)pic), PETSC_ERR_ARG_OUTOFRANGE, "%s %g is out of range: need gamma > 1", opt, (double)g);
  pic->gamma = g;
  PetscFunctionReturn(0);
}

/*@ PICGetGamma - ratio of specific heats. Not Collective. Level: beginner @*/
PetscErrorCode PICGetGamma(PIC pic, PetscReal *g)
{
  PetscFunctionBegin;
  PetscValidHeaderSpecific(pic, PIC_CLASSID, 1);
  *g = pic->gamma;
  PetscFunctionReturn(0);
}

/*@ PICSetDomain - the interval [xmin, xmax], xmin < xmax (-pic_domain); scenes call it. Level: intermediate @*/
PetscErrorCode PICSetDomain(PIC pic, PetscReal xmin, PetscReal xmax)
{
  char opt[256];

  PetscFunctionBegin;
  PIC_SETTER_CHECK(pic);
  PetscCall(PICGetOptionName(pic, "-pic_domain", opt, sizeof(opt)));
  PetscCheck(xmin < xmax, PetscObjectComm((PetscObject)pic), PETSC_ERR_ARG_OUTOFRANGE, "%s %g,%g is empty: need xmin < xmax", opt, (double)xmin, (double)xmax);
  pic->xmin = xmin;
  pic->xmax = xmax;
  PetscFunctionReturn(0);
}

/*@ PICSetCells - number of cells, >= 2 (-pic_da_grid_x; PICSetUp() checks that every rank gets one). Level: beginner @*/
PetscErrorCode PICSetCells(PIC pic, PetscInt n)
{
  char opt[256];

  PetscFunctionBegin;
  PIC_SETTER_CHECK(pic);
  PetscCall(PICGetOptionName(pic, "-pic_da_grid_x", opt, sizeof(opt)));
  PetscCheck(n >= 2, PetscObjectComm((PetscObject)pic), PETSC_ERR_ARG_OUTOFRANGE, "%s %" PetscInt_FMT " is out of range: need at least 2 cells", opt, n);
  pic->cells = n;
  PetscFunctionReturn(0);
}

/*@ PICSetFinalTime - the final time, > 0 (-pic_ts_max_time: PICSetFromOptions() hands the TS's to it). Level: beginner @*/
PetscErrorCode PICSetFinalTime(PIC pic, PetscReal t)
{
  char opt[256];

  PetscFunctionBegin;
  PIC_SETTER_CHECK(pic);
  PetscCall(PICGetOptionName(pic, "-pic_ts_max_time", opt, sizeof(opt)));
  PetscCheck(t > 0 && !PetscIsInfOrNanReal(t), PetscObjectComm((PetscObject)pic), PETSC_ERR_ARG_OUTOFRANGE, "%s %g is out of range: need a finite final time > 0", opt, (double)t);
  pic->tfinal = t;
  if (pic->ts) PetscCall(TSSetMaxTime(pic->ts, t));
  PetscFunctionReturn(0);
}

/*@C PICSetOutputFile - HDF5 file written at the end of PICSolve(), "" for none (-pic_output). Level: beginner @*/
PetscErrorCode PICSetOutputFile(PIC pic, const char file[])
{
  PetscFunctionBegin;
  PetscValidHeaderSpecific(pic, PIC_CLASSID, 1);
  PetscCall(PetscStrncpy(pic->output, file ? file : "", sizeof(pic->output)));
  PetscFunctionReturn(0);
}

/*@
   PICSetBoundary - boundary conditions at the left and right end (-pic_bc_left, -pic_bc_right)

   Logically Collective

   Notes:
   PIC_BC_PERIODIC must be given at both ends; PIC_BC_INFLOW needs PICSetInflowState().

   Level: beginner
@*/
PetscErrorCode PICSetBoundary(PIC pic, PICBCType left, PICBCType right)
{
  char opt[2][256];

  PetscFunctionBegin;
  PIC_SETTER_CHECK(pic);
  PetscCall(PICGetOptionName(pic, "-pic_bc_left", opt[0], sizeof(opt[0])));
  PetscCall(PICGetOptionName(pic, "-pic_bc_right", opt[1], sizeof(opt[1])));
  PetscCheck(left >= PIC_BC_WALL && left <= PIC_BC_PERIODIC, PetscObjectComm((PetscObject)pic), PETSC_ERR_ARG_OUTOFRANGE, "%s %d is out of range: wall, outflow, inflow or periodic", opt[0], (int)left);
  PetscCheck(right >= PIC_BC_WALL && right <= PIC_BC_PERIODIC, PetscObjectComm((PetscObject)pic), PETSC_ERR_ARG_OUTOFRANGE, "%s %d is out of range: wall, outflow, inflow or periodic", opt[1], (int)right);
  PetscCheck((left == PIC_BC_PERIODIC) == (right == PIC_BC_PERIODIC), PetscObjectComm((PetscObject)pic), PETSC_ERR_ARG_INCOMP, "%s %s with %s %s: periodic must be set at both ends", opt[0], PICBCTypes[left], opt[1], PICBCTypes[right]);
  pic->bc[0] = left;
  pic->bc[1] = right;
  PetscFunctionReturn(0);
}

/*@
   PICSetInflowState - the state (rho, u, p) that enters through an inflow end
   (-pic_inflow_left, -pic_inflow_right)

   Logically Collective

   Input Parameters:
+  pic - the object
.  side - 0 for the left end, 1 for the right end
-  w - rho > 0, u, p >= 0

   Level: intermediate
@*/
PetscErrorCode PICSetInflowState(PIC pic, PetscInt side, const PetscReal w[])
{
  char opt[256];

  PetscFunctionBegin;
  PIC_SETTER_CHECK(pic);
  PetscCheck(side == 0 || side == 1, PetscObjectComm((PetscObject)pic), PETSC_ERR_ARG_OUTOFRANGE, "side %" PetscInt_FMT " is out of range: 0 (left) or 1 (right)", side);
  PetscCall(PICGetOptionName(pic, side ? "-pic_inflow_right" : "-pic_inflow_left", opt, sizeof(opt)));
  PetscCheck(w[0] > 0 && w[2] >= 0 && !PetscIsInfOrNanReal(w[1]), PetscObjectComm((PetscObject)pic), PETSC_ERR_ARG_OUTOFRANGE, "%s %g,%g,%g is out of range: need rho > 0, p >= 0 and a finite u", opt, (double)w[0], (double)w[1], (double)w[2]);
  PetscCall(PetscArraycpy(pic->inflow[side], w, 3));
  PetscFunctionReturn(0);
}

/*@ PICGetDomain - the interval [xmin, xmax]. Not Collective. Level: beginner @*/
PetscErrorCode PICGetDomain(PIC pic, PetscReal *xmin, PetscReal *xmax)
{
  PetscFunctionBegin;
  PetscValidHeaderSpecific(pic, PIC_CLASSID, 1);
  if (xmin) *xmin = pic->xmin;
  if (xmax) *xmax = pic->xmax;
  PetscFunctionReturn(0);
}

/*@ PICGetViscosity - linear and quadratic viscosity coefficients. Not Collective. Level: beginner @*/
PetscErrorCode PICGetViscosity(PIC pic, PetscReal *nu, PetscReal *mu)
{
  PetscFunctionBegin;
  PetscValidHeaderSpecific(pic, PIC_CLASSID, 1);
  if (nu) *nu = pic->nu;
  if (mu) *mu = pic->mu;
  PetscFunctionReturn(0);
}

/*@ PICGetCells - number of cells (the value after PICSetFromOptions(); final after PICSetUp()). Not Collective. Level: beginner @*/
PetscErrorCode PICGetCells(PIC pic, PetscInt *n)
{
  PetscFunctionBegin;
  PetscValidHeaderSpecific(pic, PIC_CLASSID, 1);
  *n = pic->cells;
  PetscFunctionReturn(0);
}

/*@ PICGetCellWidth - the uniform cell width h = (xmax - xmin)/cells (the mean width on a non-uniform grid: PICGetGridFaces() gives the faces). Not Collective. Level: beginner @*/
PetscErrorCode PICGetCellWidth(PIC pic, PetscReal *h)
{
  PetscFunctionBegin;
  PetscValidHeaderSpecific(pic, PIC_CLASSID, 1);
  *h = (pic->xmax - pic->xmin) / pic->cells;
  PetscFunctionReturn(0);
}

/*@C
   PICSetReference - the reference of the L1 errors in the summary and the output: "exact" (the
   scene's exact solution, the default where there is one), "none", or a picgas HDF5 output at
   the same final time, remapped conservatively to this grid (-pic_reference)

   Logically Collective

   Level: intermediate
@*/
PetscErrorCode PICSetReference(PIC pic, const char ref[])
{
  PetscFunctionBegin;
  PetscValidHeaderSpecific(pic, PIC_CLASSID, 1);
  PetscCall(PetscStrncpy(pic->reference, ref ? ref : "none", sizeof(pic->reference)));
  pic->refdefault = PETSC_FALSE;
  PetscFunctionReturn(0);
}

/*@ PICGetTS - the time stepper (type TSPIC, options prefix "pic_" after the object's; created by PICSetFromOptions()). Not Collective. Level: intermediate @*/
PetscErrorCode PICGetTS(PIC pic, TS *ts)
{
  PetscFunctionBegin;
  PetscValidHeaderSpecific(pic, PIC_CLASSID, 1);
  *ts = pic->ts;
  PetscFunctionReturn(0);
}

/*@
   PICSetLoadBalance - every interval steps compare the ranks' particle counts and, if the
   fullest rank holds more than threshold times the mean, repartition the cells by particle
   count (a new grid DM and cell-state Vec, the particles sent to their new owners); the state
   does not change, the results equal an unbalanced run to round-off

   Logically Collective

   Input Parameters:
+  pic - the object
.  interval - steps between the checks, 0 for no load balancing (default 20)
-  threshold - >= 1 (default 1.03)

   Options Database Keys:
+  -pic_balance_interval <20> - the interval
-  -pic_balance_threshold <1.03> - the threshold

   Notes:
   A repartition replaces the objects that PICGetGridDM() and PICGetCellState() return: get them
   again after each step rather than keeping them.

   Level: intermediate

.seealso: PICGetLoadBalance(), PICStep()
@*/
PetscErrorCode PICSetLoadBalance(PIC pic, PetscInt interval, PetscReal threshold)
{
  char opt[2][256];

  PetscFunctionBegin;
  PetscValidHeaderSpecific(pic, PIC_CLASSID, 1);
  PetscCall(PICGetOptionName(pic, "-pic_balance_interval", opt[0], sizeof(opt[0])));
  PetscCall(PICGetOptionName(pic, "-pic_balance_threshold", opt[1], sizeof(opt[1])));
  PetscCheck(interval >= 0, PetscObjectComm((PetscObject)pic), PETSC_ERR_ARG_OUTOFRANGE, "%s %" PetscInt_FMT " is out of range: need >= 0 steps (0: no load balancing)", opt[0], interval);
  PetscCheck(threshold >= 1, PetscObjectComm((PetscObject)pic), PETSC_ERR_ARG_OUTOFRANGE, "%s %g is out of range: need >= 1 (the fullest rank's particles over the mean)", opt[1], (double)threshold);
  pic->bal.interval  = interval;
  pic->bal.threshold = threshold;
  PetscFunctionReturn(0);
}

/*@ PICGetLoadBalance - the load balancer's interval and threshold (PICSetLoadBalance()). Not Collective. Level: intermediate @*/
PetscErrorCode PICGetLoadBalance(PIC pic, PetscInt *interval, PetscReal *threshold)
{
  PetscFunctionBegin;
  PetscValidHeaderSpecific(pic, PIC_CLASSID, 1);
  if (interval) *interval = pic->bal.interval;
  if (threshold) *threshold = pic->bal.threshold;
  PetscFunctionReturn(0);
}

/*
   PICSetSortThreshold - re-sort a rank's particles by cell when the out-of-order runs of one
   particle pass reach this fraction of its particles, >= 0 (0: never; -pic_sort_threshold).
   Internal: its only caller is the options.
*/
PetscErrorCode PICSetSortThreshold(PIC pic, PetscReal f)
{
  char opt[256];

  PetscFunctionBegin;
  PIC_SETTER_CHECK(pic);
  PetscCall(PICGetOptionName(pic, "-pic_sort_threshold", opt, sizeof(opt)));
  PetscCheck(f >= 0, PetscObjectComm((PetscObject)pic), PETSC_ERR_ARG_OUTOFRANGE, "%s %g is out of range: need >= 0 (0: never re-sort)", opt, (double)f);
  pic->sortthreshold = f;
  PetscFunctionReturn(0);
}

/*
   PICSetParticleLimits - every -pic_grid_interval steps split the particles of the cells with
   fewer than min, merge pairs in the cells with more than max (0: off; -pic_ppc_min,
   -pic_ppc_max); max >= 2 max(min, 1), so that a merge cannot undo a split. Internal: its only
   caller is the options.
*/
PetscErrorCode PICSetParticleLimits(PIC pic, PetscInt min, PetscInt max)
{
  char opt[2][256];

  PetscFunctionBegin;
  PIC_SETTER_CHECK(pic);
  PetscCall(PICGetOptionName(pic, "-pic_ppc_min", opt[0], sizeof(opt[0])));
  PetscCall(PICGetOptionName(pic, "-pic_ppc_max", opt[1], sizeof(opt[1])));
  PetscCheck(min >= 0 && min <= PETSC_MAX_INT / 16, PetscObjectComm((PetscObject)pic), PETSC_ERR_ARG_OUTOFRANGE, "%s %" PetscInt_FMT " is out of range: need >= 0 and at most %d (0: no splitting)", opt[0], min, (int)(PETSC_MAX_INT / 16));
  PetscCheck(max >= 0, PetscObjectComm((PetscObject)pic), PETSC_ERR_ARG_OUTOFRANGE, "%s %" PetscInt_FMT " is out of range: need >= 0 (0: no merging)", opt[1], max);
  PetscCheck(!max || max >= 2 * PetscMax(min, 1), PetscObjectComm((PetscObject)pic), PETSC_ERR_ARG_OUTOFRANGE, "%s %" PetscInt_FMT " is out of range: need at least twice %s (%" PetscInt_FMT "), so that a merge cannot undo a split", opt[1], max, opt[0], min);
  pic->ppcmin = min;
  pic->ppcmax = max;
  PetscFunctionReturn(0);
}

/*@ PICGetGridDM - the DMDA of the cell state (fields M rho u e p c w u_new); replaced when the load balancer repartitions (PICSetLoadBalance()), so get it again after a step. Not Collective. Level: intermediate @*/
PetscErrorCode PICGetGridDM(PIC pic, DM *da)
{
  PetscFunctionBegin;
  PetscValidHeaderSpecific(pic, PIC_CLASSID, 1);
  *da = pic->da;
  PetscFunctionReturn(0);
}

/*@ PICGetSwarm - the DMSwarm of the particles (fields DMSwarmPIC_coor m u e [rho]). Not Collective. Level: intermediate @*/
PetscErrorCode PICGetSwarm(PIC pic, DM *sw)
{
  PetscFunctionBegin;
  PetscValidHeaderSpecific(pic, PIC_CLASSID, 1);
  *sw = pic->sw;
  PetscFunctionReturn(0);
}

/*@ PICGetTime - current time and step number. Not Collective. Level: beginner @*/
PetscErrorCode PICGetTime(PIC pic, PetscReal *t, PetscInt *step)
{
  PetscFunctionBegin;
  PetscValidHeaderSpecific(pic, PIC_CLASSID, 1);
  if (t) PetscCall(TSGetTime(pic->ts, t));
  if (step) PetscCall(TSGetStepNumber(pic->ts, step));
  PetscFunctionReturn(0);
}

/*@ PICGetTotals - current total mass and total energy (internal plus kinetic) of all particles. Collective. Level: beginner @*/
PetscErrorCode PICGetTotals(PIC pic, PetscReal *mass, PetscReal *energy)
{
  PetscFunctionBegin;
  PetscValidHeaderSpecific(pic, PIC_CLASSID, 1);
  PetscCall(PICComputeTotals(pic, mass, energy));
  PetscFunctionReturn(0);
}

/*@ PICGetInitialTotals - total mass and energy after set-up. Not Collective. Level: beginner @*/
PetscErrorCode PICGetInitialTotals(PIC pic, PetscReal *mass, PetscReal *energy)
{
  PetscFunctionBegin;
  PetscValidHeaderSpecific(pic, PIC_CLASSID, 1);
  if (mass) *mass = pic->diag.mass0;
  if (energy) *energy = pic->diag.energy0;
  PetscFunctionReturn(0);
}

/*@C
   PICGetCellField - a new global Vec (one value per cell, on the DMDA with dof 1) holding one
   field of the cell state: "M", "rho", "u", "e", "p", "c", "w", "u_new"

   Collective; destroy the Vec with VecDestroy()

   Level: intermediate
@*/
PetscErrorCode PICGetCellField(PIC pic, const char name[], Vec *v)
{
  const char *const names[PIC_NF] = {"M", "rho", "u", "e", "p", "c", "w", "u_new", "face_left", "face_right"};
  PetscBool         match;

  PetscFunctionBegin;
  PetscValidHeaderSpecific(pic, PIC_CLASSID, 1);
  PetscCheck(pic->setupcalled, PetscObjectComm((PetscObject)pic), PETSC_ERR_ORDER, "PICGetCellField() needs PICSetUp() first");
  PetscCall(PICUpdateCells(pic));
  for (PetscInt f = 0; f < PIC_NF; f++) {
    PetscCall(PetscStrcmp(name, names[f], &match));
    if (!match) continue;
    PetscCall(DMCreateGlobalVector(pic->da1, v));
    PetscCall(PetscObjectSetName((PetscObject)*v, name));
    PetscCall(VecStrideGather(pic->state, f, *v, INSERT_VALUES));
    PetscFunctionReturn(0);
  }
  SETERRQ(PetscObjectComm((PetscObject)pic), PETSC_ERR_ARG_UNKNOWN_TYPE, "unknown cell field '%s': choose one of M, rho, u, e, p, c, w, u_new, face_left, face_right", name);
}

/*@
   PICGetCellState - the cell state: a global Vec on the grid DM (PICGetGridDM()) with dof
   10 per cell, fields M rho u e p c w u_new face_left face_right (named with
   DMDASetFieldName()), up to date with the last step

   Collective (it may remap a scheme's own state onto the grid)

   Output Parameter:
.  state - the object's Vec (do not destroy; read only; replaced when the load balancer
           repartitions the cells, see PICSetLoadBalance(), so get it again after a step)

   Level: intermediate

.seealso: PICGetCellField(), PICGetGridDM()
@*/
PetscErrorCode PICGetCellState(PIC pic, Vec *state)
{
  PetscFunctionBegin;
  PetscValidHeaderSpecific(pic, PIC_CLASSID, 1);
  PetscCheck(pic->setupcalled, PetscObjectComm((PetscObject)pic), PETSC_ERR_ORDER, "PICGetCellState() needs PICSetUp() first");
  PetscCall(PICUpdateCells(pic));
  *state = pic->state;
  PetscFunctionReturn(0);
}

/*@
   PICGetBoundaryTotals - mass and energy that have entered through the open ends since set-up
   (negative for what left): particles in minus particles out, plus the work of the pressure
   at the end faces; zero on a closed domain. Conservation reads
   mass = mass_initial + mass_in, energy = energy_initial + energy_in.

   Collective

   Level: intermediate
@*/
PetscErrorCode PICGetBoundaryTotals(PIC pic, PetscReal *mass_in, PetscReal *energy_in)
{
  PetscReal loc[2], glob[2];

  PetscFunctionBegin;
  PetscValidHeaderSpecific(pic, PIC_CLASSID, 1);
  loc[0] = (pic->ends.inmass[0] + pic->ends.inmassc[0]) + (pic->ends.inmass[1] + pic->ends.inmassc[1]);
  loc[1] = (pic->ends.inenergy[0] + pic->ends.inenergyc[0]) + (pic->ends.inenergy[1] + pic->ends.inenergyc[1]);
  PetscCall(MPIU_Allreduce(loc, glob, 2, MPIU_REAL, MPIU_SUM, PetscObjectComm((PetscObject)pic)));
  if (mass_in) *mass_in = glob[0];
  if (energy_in) *energy_in = glob[1];
  PetscFunctionReturn(0);
}

/*@
   PICSetCheckOptions - whether PICSetUp() refuses the options that reached nothing: an option
   under the object's prefix and pic_ that no part of the run read (a typo, with "did you mean"
   the nearest known name, or an option of another scene or scheme), one of the families of the
   objects the PIC owns without its pic_ (-ts_, -da_, -dm_, -vec_, -snes_, -ksp_: they reach
   nothing), and one written with two dashes

   Logically Collective

   Input Parameters:
+  pic - the object
-  check - PETSC_TRUE (the default) or PETSC_FALSE

   Options Database Key:
.  -pic_check_options <true> - the same

   Notes:
   PETSc's own options read at the end of the run (-log_view, -viewer_*, -malloc_*,
   -options_left, -info, -fp_trap, ...) are in none of these families and always allowed. A host
   whose own TS, DM or solvers (without a prefix) read their options only after PICSetUp(), or
   that sets options for a PIC object it creates later, turns the check off.

   Level: intermediate

.seealso: PICSetUp(), PICSetFromOptions()
@*/
PetscErrorCode PICSetCheckOptions(PIC pic, PetscBool check)
{
  PetscFunctionBegin;
  PetscValidHeaderSpecific(pic, PIC_CLASSID, 1);
  pic->checkoptions = check;
  PetscFunctionReturn(0);
}

/*@
   PICGetCheckOptions - whether PICSetUp() refuses the options that reached nothing

   Not Collective

   Level: intermediate

.seealso: PICSetCheckOptions()
@*/
PetscErrorCode PICGetCheckOptions(PIC pic, PetscBool *check)
{
  PetscFunctionBegin;
  PetscValidHeaderSpecific(pic, PIC_CLASSID, 1);
  PetscValidBoolPointer(check, 2);
  *check = pic->checkoptions;
  PetscFunctionReturn(0);
}
