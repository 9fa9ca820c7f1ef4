/* The PIC object: package registration, life cycle, options, set-up, solve, view. */
#include "picimpl.h"
#include <petsc/private/tsimpl.h>
#include <errno.h>
#include <signal.h>
#include <sys/stat.h>
#include <sys/resource.h>

PetscClassId      PIC_CLASSID;
PetscLogEvent     PIC_Regrid, PIC_Resample;
PetscLogEvent     PIC_Deposit, PIC_Euler, PIC_Particles, PIC_Migrate, PIC_Output, PIC_Setup, PIC_Sort, PIC_Balance, PIC_Wait;
PetscLogStage     PIC_StageSolve, PIC_StageDeposit, PIC_StageEuler, PIC_StageParticles, PIC_StageMigrate, PIC_StageWait, PIC_StageBalance, PIC_StageRegrid, PIC_StageOutput;
static PetscBool  PICPackageInitialized = PETSC_FALSE;

const char *const PICSchemeTypes[]    = {"classic", "individual", "lagrange", "PICSchemeType", "PIC_SCHEME_", NULL};
const char *const PICBCTypes[]        = {"wall", "outflow", "inflow", "periodic", "PICBCType", "PIC_BC_", NULL};
const char *const PICInterpTypes[]    = {"linear", "quadratic", "PICInterpType", "PIC_INTERP_", NULL};
const char *const PICMoveVelocities[] = {"average", "new", "PICMoveVelocity", "PIC_MOVE_", NULL};
const char *const PICGridTypes[]      = {"uniform", "stretched", "adaptive", "PICGridType", "PIC_GRID_", NULL};
const char *const PICDensityUpdates[] = {"exp", "volume", "PICDensityUpdate", "PIC_DENSITY_", NULL};

/*@C
   PICFinalizePackage - frees the registries; called by PetscFinalize()

   Level: developer
@*/
PetscErrorCode PICFinalizePackage(void)
{
  PetscFunctionBegin;
  PetscCall(PetscFunctionListDestroy(&PICSceneList));
  PetscCall(PetscFunctionListDestroy(&PICSchemeList));
  PetscCall(PetscFunctionListDestroy(&PICEOSList));
  PetscCall(PetscFunctionListDestroy(&PICInterpList));
  PetscCall(PetscFunctionListDestroy(&PICViscosityList));
  PetscCall(PetscFunctionListDestroy(&PICDensityUpdateList));
  PICSceneRegisterAllCalled     = PETSC_FALSE;
  PICSchemeRegisterAllCalled    = PETSC_FALSE;
  PICEOSRegisterAllCalled       = PETSC_FALSE;
  PICInterpRegisterAllCalled    = PETSC_FALSE;
  PICViscosityRegisterAllCalled = PETSC_FALSE;
  PICDensityUpdateRegisterAllCalled = PETSC_FALSE;
  PICPackageInitialized     = PETSC_FALSE;
  PetscFunctionReturn(0);
}

/*@C
   PICInitializePackage - registers the PIC class, its log events and stages, the TS type
   "pic" and the built-in scenes, schemes, equations of state, interpolation kernels and
   viscosities; called by PICCreate() and the register calls, safe to call more than once.
   It does not initialize PETSc: the host program does (PetscInitialize()).

   Level: developer
@*/
PetscErrorCode PICInitializePackage(void)
{
  PetscFunctionBegin;
  if (PICPackageInitialized) PetscFunctionReturn(0);
  PICPackageInitialized = PETSC_TRUE;
  PetscCall(PetscClassIdRegister("PIC gas dynamics", &PIC_CLASSID));
  PetscCall(PetscLogEventRegister("PICSetUp", PIC_CLASSID, &PIC_Setup));
  PetscCall(PetscLogEventRegister("PICDeposit", PIC_CLASSID, &PIC_Deposit));
  PetscCall(PetscLogEventRegister("PICEulerStage", PIC_CLASSID, &PIC_Euler));
  PetscCall(PetscLogEventRegister("PICParticles", PIC_CLASSID, &PIC_Particles));
  PetscCall(PetscLogEventRegister("PICMigrate", PIC_CLASSID, &PIC_Migrate));
  PetscCall(PetscLogEventRegister("PICSort", PIC_CLASSID, &PIC_Sort));
  PetscCall(PetscLogEventRegister("PICBalance", PIC_CLASSID, &PIC_Balance));
  PetscCall(PetscLogEventRegister("PICWait", PIC_CLASSID, &PIC_Wait));
  PetscCall(PetscLogEventRegister("PICRegrid", PIC_CLASSID, &PIC_Regrid));
  PetscCall(PetscLogEventRegister("PICResample", PIC_CLASSID, &PIC_Resample));
  PetscCall(PetscLogEventRegister("PICOutput", PIC_CLASSID, &PIC_Output));
  PetscCall(PetscLogEventRegister("PICCheckpoint", PIC_CLASSID, &PIC_Checkpoint));
  PetscCall(PetscLogEventRegister("PICRestart", PIC_CLASSID, &PIC_Restart));
  PetscCall(PetscLogStageRegister("PIC solve", &PIC_StageSolve));
  PetscCall(PetscLogStageRegister("PIC deposit", &PIC_StageDeposit));
  PetscCall(PetscLogStageRegister("PIC Euler", &PIC_StageEuler));
  PetscCall(PetscLogStageRegister("PIC particles", &PIC_StageParticles));
  PetscCall(PetscLogStageRegister("PIC migrate", &PIC_StageMigrate));
  PetscCall(PetscLogStageRegister("PIC wait", &PIC_StageWait));
  PetscCall(PetscLogStageRegister("PIC balance", &PIC_StageBalance));
  PetscCall(PetscLogStageRegister("PIC regrid", &PIC_StageRegrid));
  PetscCall(PetscLogStageRegister("PIC output", &PIC_StageOutput));
  PetscCall(TSRegister(TSPIC, TSCreate_PIC));
  PetscCall(PICSceneRegisterAll());
  PetscCall(PICSchemeRegisterAll());
  PetscCall(PICEOSRegisterAll());
  PetscCall(PICInterpolationRegisterAll());
  PetscCall(PICViscosityRegisterAll());
  PetscCall(PICDensityUpdateRegisterAll());
  PetscCall(PetscRegisterFinalize(PICFinalizePackage));
  PetscFunctionReturn(0);
}

static PetscErrorCode PICSetDefaults(PIC pic)
{
  PetscFunctionBegin;
  pic->xmin   = 0.0;
  pic->xmax   = 1.0;
  pic->tfinal = 1.0;
  pic->gamma  = 1.4;
  pic->cells  = 100;
  pic->nu     = 0.0;
  pic->mu     = 0.0;
  pic->bc[0] = pic->bc[1] = PIC_BC_WALL;
  PetscCall(PetscMemzero(pic->inflow, sizeof(pic->inflow)));
  /* gamma is the scene's, and so is the equation of state */
  PetscCall(PICSetEOSType(pic, "ideal"));
  PetscFunctionReturn(0);
}

/* The registered names of a list, "a, b, c" */
static PetscErrorCode PICFunctionListNames(PetscFunctionList list, char names[], size_t len)
{
  const char **all;
  int          n;
  size_t       l;

  PetscFunctionBegin;
  names[0] = 0;
  PetscCall(PetscFunctionListGet(list, &all, &n));
  for (int i = 0; i < n && all[i]; i++) {
    PetscCall(PetscStrlen(names, &l));
    PetscCall(PetscSNPrintf(names + l, len - l, "%s%s", i ? ", " : "", all[i]));
  }
  PetscCall(PetscFree(all));
  PetscFunctionReturn(0);
}

/* Finds a registered name, or fails with "unknown <what> 'x' for -<prefix>pic_opt: choose one
   of <the registered names>" */
PetscErrorCode PICFunctionListFindOrError(PIC pic, PetscFunctionList list, const char opt[], const char what[], const char name[], void (**fn)(void))
{
  PetscFunctionBegin;
  PetscCall(PetscFunctionListFind(list, name, fn));
  if (!*fn) {
    char        choices[1024];
    const char *pre;
    PetscCall(PICFunctionListNames(list, choices, sizeof(choices)));
    PetscCall(PetscObjectGetOptionsPrefix((PetscObject)pic, &pre));
    SETERRQ(PetscObjectComm((PetscObject)pic), PETSC_ERR_ARG_UNKNOWN_TYPE, "unknown %s '%s' for -%s%s: choose one of %s", what, name, pre ? pre : "", opt + 1, choices);
  }
  PetscFunctionReturn(0);
}

/*@
   PICCreate - creates a PIC gas dynamics solver

   Collective

   Input Parameter:
.  comm - the communicator; the grid is split over its ranks

   Output Parameter:
.  pic - the new object

   Level: beginner

.seealso: PICSetFromOptions(), PICSetUp(), PICSolve(), PICDestroy()
@*/
PetscErrorCode PICCreate(MPI_Comm comm, PIC *pic)
{
  PIC p;

  PetscFunctionBegin;
  PetscValidPointer(pic, 2);
  PetscCall(PICInitializePackage());
  PetscCall(PetscHeaderCreate(p, PIC_CLASSID, "PIC", "Particle-in-cell gas dynamics", "PIC", comm, PICDestroy, PICView));
  p->move          = PIC_MOVE_AVERAGE;
  p->ppc           = 100;
  p->cfl           = 0.5;
  p->density       = PIC_DENSITY_EXP;
  p->lastmonitored = -1;
  PetscCall(PICSetSchemeType(p, "individual"));
  PetscCall(PICSetInterpolationType(p, "linear"));
  PetscCall(PICSetViscosityType(p, "standard"));
  PetscCall(PICSetDensityUpdateType(p, "exp"));
  p->restartstep   = -1;
  p->sortthreshold = 1.0 / 256;
  p->balinterval   = 20;
  p->balthreshold  = 1.03;
  p->gridtype      = PIC_GRID_UNIFORM;
  p->gridstretch   = 1.0;
  p->gridinterval  = 20;
  p->gridsmooth    = 2;
  p->gridalpha     = 1.0;
  p->gridratio     = 1.2;
  p->gridminwidth  = 0.5;
  p->gridmaxwidth  = 2.0;
  p->gridrelax     = 0.3;
  p->gridnoise     = 4.0;
  PetscCall(PICSetDefaults(p));
  *pic = p;
  PetscFunctionReturn(0);
}

/*@
   PICDestroy - destroys a PIC object and everything it owns

   Collective

   Input Parameter:
.  pic - the object, set to NULL on return

   Level: beginner
@*/
PetscErrorCode PICDestroy(PIC *pic)
{
  PIC p;

  PetscFunctionBegin;
  if (!*pic) PetscFunctionReturn(0);
  p = *pic;
  PetscValidHeaderSpecific(p, PIC_CLASSID, 1);
  if (--((PetscObject)p)->refct > 0) {
    *pic = NULL;
    PetscFunctionReturn(0);
  }
  if (p->scene.destroy) PetscCall((*p->scene.destroy)(p->scene.destroyctx));
  if (p->scheme.ops.destroy) PetscCall((*p->scheme.ops.destroy)(p));
  PetscCall(PICEOSReset(p));
  if (p->interp.destroy) PetscCall((*p->interp.destroy)(p->interp.ctx));
  if (p->visc.destroy) PetscCall((*p->visc.destroy)(p->visc.ctx));
  if (p->dupd.destroy) PetscCall((*p->dupd.destroy)(p->dupd.ctx));
  PetscCall(PICMonitorDestroyAll(p));
  PetscCall(PetscFree(p->cbuf));
  PetscCall(TSDestroy(&p->ts));
  PetscCall(DMDestroy(&p->sw));
  PetscCall(PICGridDestroy(p));
  PetscCall(PICGridFreeFaces(p));
  PetscCall(PetscFree(p->userfaces));
  PetscCall(PetscHeaderDestroy(pic));
  PetscFunctionReturn(0);
}

/*@C
   PICSetOptionsPrefix - sets the prefix put before the "pic_" of every option of this object

   Logically Collective

   Input Parameters:
+  pic - the object
-  prefix - e.g. "left_" for options -left_pic_cfl, -left_pic_ts_max_time, ...

   Level: intermediate
@*/
PetscErrorCode PICSetOptionsPrefix(PIC pic, const char prefix[])
{
  PetscFunctionBegin;
  PetscValidHeaderSpecific(pic, PIC_CLASSID, 1);
  PetscCall(PetscObjectSetOptionsPrefix((PetscObject)pic, prefix));
  PetscFunctionReturn(0);
}

/*@C
   PICSetScene - chooses the scene (initial state, domain, final time, gamma, viscosity and
   cell-count defaults) by its registered name

   Collective

   Input Parameters:
+  pic - the object
-  name - "blastwave", "sod", "vacuum" or a name registered with PICSceneRegister()

   Options Database Key:
.  -pic_scene <name> - the scene

   Notes:
   Resets the scene defaults; set other parameters after this call.

   Level: beginner
@*/
PetscErrorCode PICSetScene(PIC pic, const char name[])
{
  PetscErrorCode (*create)(PIC) = NULL;

  PetscFunctionBegin;
  PetscValidHeaderSpecific(pic, PIC_CLASSID, 1);
  PetscCheck(!pic->setupcalled, PetscObjectComm((PetscObject)pic), PETSC_ERR_ORDER, "PICSetScene() must come before PICSetUp()");
  PetscCall(PetscFunctionListFind(PICSceneList, name, &create));
  if (!create) {
    char choices[1024];
    PetscCall(PICFunctionListNames(PICSceneList, choices, sizeof(choices)));
    SETERRQ(PetscObjectComm((PetscObject)pic), PETSC_ERR_ARG_UNKNOWN_TYPE, "unknown scene '%s' for -pic_scene: choose one of %s", name, choices);
  }
  if (pic->scene.destroy) PetscCall((*pic->scene.destroy)(pic->scene.destroyctx));
  PetscCall(PetscMemzero(&pic->scene, sizeof(pic->scene)));
  PetscCall(PetscStrncpy(pic->scene.name, name, sizeof(pic->scene.name)));
  PetscCall(PICSetDefaults(pic));
  PetscCall((*create)(pic));
  PetscCheck(pic->scene.initial, PetscObjectComm((PetscObject)pic), PETSC_ERR_PLIB, "scene '%s' set no initial state (PICSceneSetInitial())", name);
  PetscFunctionReturn(0);
}

/* At set-up (fileio.c): the run id, SIGXFSZ ignored, and the output can be created (a
   temporary is created and removed beside it) and is a regular file if it exists (symbolic
   links followed), so that a bad path fails before the run, not after it. */
static PetscErrorCode PICCheckOutputWritable(PIC pic)
{
  PetscFunctionBegin;
  PetscCall(PICFileSetUp(pic));
  if (pic->output[0]) PetscCall(PICFileCheckWritable(pic, "-pic_output", pic->output, NULL, 0));
  PetscFunctionReturn(0);
}

/* the TS's monitor that calls the PIC's monitors (PICMonitorSet()) */
static PetscErrorCode PICTSMonitor(TS ts, PetscInt step, PetscReal t, Vec u, void *ctx)
{
  PetscFunctionBegin;
  PetscCall(PICMonitorCall((PIC)ctx));
  PetscFunctionReturn(0);
}

/*@
   PICSetUp - builds the grid, the particles, the first deposit and the first time step

   Collective

   Level: beginner
@*/
PetscErrorCode PICSetUp(PIC pic)
{
  MPI_Comm comm;

  PetscFunctionBegin;
  PetscValidHeaderSpecific(pic, PIC_CLASSID, 1);
  if (pic->setupcalled) PetscFunctionReturn(0);
  if (!pic->setfromoptionscalled) PetscCall(PICSetFromOptions(pic));
  comm = PetscObjectComm((PetscObject)pic);
  PetscCall(PetscLogEventBegin(PIC_Setup, pic, 0, 0, 0));
  PetscCall(PICCheckOutputWritable(pic));
  if (pic->scheme.ops.check) PetscCall((*pic->scheme.ops.check)(pic)); /* what the scheme cannot use; its memory */
  PetscCall(PICCheckpointCheckWritable(pic));
  PetscCall(PICReferenceCheck(pic));

  PetscCall(PICGridCreate(pic, NULL));

  /* the inflow states' energies and sound speeds, by the EOS */
  for (PetscInt side = 0; side < 2; side++) {
    pic->inflowe[side] = pic->inflowc[side] = 0;
    if (pic->inflow[side][0] > 0) {
      PetscCall(PICEOSEnergyStrided(pic, 1, 1, &pic->inflow[side][0], &pic->inflow[side][2], &pic->inflowe[side]));
      PetscCall(PICEOSSoundSpeedStrided(pic, 1, 1, &pic->inflow[side][0], &pic->inflow[side][2], &pic->inflowc[side]));
    }
  }
  /* the inflow column's first particle beyond each end */
  for (PetscInt side = 0; side < 2; side++) pic->inshift[side] = 0.5 * pic->hw[side ? pic->cells - 1 : 0] / pic->ppc;
  if (pic->restart[0]) PetscCall(PICRestartLoad(pic)); /* the state and the run's totals of a checkpoint */
  else {
    PetscCall((*pic->scheme.ops.setup)(pic));
    PetscCall(PICComputeTotals(pic, &pic->mass0, &pic->energy0));
  }

  PetscCall(TSSetDM(pic->ts, pic->da));
  PetscCall(TSSetSolution(pic->ts, pic->state));
  {
    PetscReal dt;
    PetscCall(MPIU_Allreduce(&pic->dtcfl, &dt, 1, MPIU_REAL, MPIU_MIN, comm));
    PetscCheck(dt < PETSC_MAX_REAL, comm, PETSC_ERR_ARG_WRONGSTATE, "scene '%s' has no gas: every cell is empty", pic->scene.name);
    PetscCall(TSSetTimeStep(pic->ts, dt));
  }
  PetscCall(PICRestartSetTS(pic));
  PetscCall(TSSetUp(pic->ts));
  PetscCall(TSMonitorSet(pic->ts, PICTSMonitor, pic, NULL));
  pic->setupcalled = PETSC_TRUE;
  PetscCall(PetscObjectChangeTypeName((PetscObject)pic, pic->scheme.name));
  PetscCall(PICMonitorSetFromOptions(pic));
  PetscCall(PetscLogEventEnd(PIC_Setup, pic, 0, 0, 0));
  PetscCall(PICViewFromOptions(pic, NULL, "-pic_view"));
  PetscFunctionReturn(0);
}

/* Brings pic->state up to date (a scheme without particles keeps its own state, e.g. the
   Lagrangian zones, and remaps it to the grid only when asked). Collective. */
PetscErrorCode PICUpdateCells(PIC pic)
{
  PetscFunctionBegin;
  if (pic->cellsstale && pic->scheme.ops.tocells) PetscCall((*pic->scheme.ops.tocells)(pic));
  pic->cellsstale = PETSC_FALSE;
  PetscFunctionReturn(0);
}

/*@
   PICSolve - runs to the final time (or step limit) of the TS and writes -pic_output

   Collective

   Notes:
   Continues from where PICStep() left the object, if it was stepped before. A step that fails
   for good (a cell energy stays negative after -pic_ts_max_reject halvings, or a run bound of
   src/tspic.c: more than -pic_max_steps_needed steps needed, a step below -pic_dt_min_fraction
   of the final time) returns an error; with -pic_output the last good state is written first,
   with the reason in its status attribute.

   While signals are caught (-pic_catch_signals, the default), SIGINT, SIGTERM and SIGHUP are
   caught from the start to after the final write: the run stops after the step (or the attempt
   of a step) it is in and writes the checkpoint, or finishes the output it is writing, and
   returns an error that says which file holds what (src/signals.c).

   Level: beginner

.seealso: PICStep(), PICSetUp(), PICMonitorSet()
@*/
PetscErrorCode PICSolve(PIC pic)
{
  PetscErrorCode ierr;

  PetscFunctionBegin;
  PetscValidHeaderSpecific(pic, PIC_CLASSID, 1);
  PetscCall(PICSetUp(pic));
  PetscCall(PICSolveBegin(pic)); /* checkpoints after steps; the signal handlers */
  ierr = PICSolveRun(pic);       /* TSSolve(), a failed step or a signal, the final output */
  PetscCall(PICSolveEnd(pic));   /* the previous handlers back, also after an error */
  PetscCall(ierr);
  PetscFunctionReturn(0);
}

/*@
   PICStep - advances the object by one time step: the CFL-bounded step (11), shortened to
   land on the final time, retried with half the step where a cell energy would go negative

   Collective

   Input Parameter:
.  pic - the object (set up by this call if it is not yet)

   Notes:
   For a host code that drives the time loop itself, e.g.
$     PetscCall(PICGetFinalTime(pic, &tf));
$     for (PetscCall(PICGetTime(pic, &t, NULL)); t < tf; PetscCall(PICGetTime(pic, &t, NULL))) PetscCall(PICStep(pic));
   The monitors (PICMonitorSet(), -pic_monitor_*, -pic_ts_monitor) are called after the step
   (and before the first). It is an error to step beyond the final time or the step limit
   (-pic_ts_max_steps). PICStep() writes no output: call PICWriteHDF5() when wanted. The run
   bounds of PICSolve() apply to each step (src/tspic.c): a step that would leave more than
   -pic_max_steps_needed steps to the final time, or a dt (or halved retry) below
   -pic_dt_min_fraction of the final time, is an error that names the option to change; the
   state is then the one before the step. PICStep() installs no signal handlers.

   Level: beginner

.seealso: PICSolve(), PICGetTime(), PICGetFinalTime()
@*/
PetscErrorCode PICStep(PIC pic)
{
  PetscReal      t, tmax;
  PetscInt       step, maxsteps;
  PetscLogDouble t0, t1;

  PetscFunctionBegin;
  PetscValidHeaderSpecific(pic, PIC_CLASSID, 1);
  PetscCall(PICSetUp(pic));
  PetscCall(TSGetTime(pic->ts, &t));
  PetscCall(TSGetStepNumber(pic->ts, &step));
  PetscCall(TSGetMaxTime(pic->ts, &tmax));
  PetscCall(TSGetMaxSteps(pic->ts, &maxsteps));
  PetscCheck(t < tmax, PetscObjectComm((PetscObject)pic), PETSC_ERR_ARG_WRONGSTATE, "PICStep(): the object is at its final time %g already (step %" PetscInt_FMT "); set a later one with -pic_ts_max_time or TSSetMaxTime() on PICGetTS()", (double)tmax, step);
  PetscCheck(step < maxsteps, PetscObjectComm((PetscObject)pic), PETSC_ERR_ARG_WRONGSTATE, "PICStep(): the object has taken its %" PetscInt_FMT " steps (-pic_ts_max_steps) already", maxsteps);
  PetscCall(PetscTime(&t0));
  PetscCall(PetscStrncpy(pic->status, "complete", sizeof(pic->status)));
  pic->stepfailed = PETSC_FALSE;
  PetscCall(PetscLogStagePush(PIC_StageSolve));
  if (!step) PetscCall(TSMonitor(pic->ts, 0, t, pic->state));
  PetscCall(TSStep(pic->ts)); /* TSStep_PIC() shortens the step to land on the final time */
  PetscCall(TSGetTime(pic->ts, &t));
  PetscCall(TSGetStepNumber(pic->ts, &step));
  PetscCall(TSMonitor(pic->ts, step, t, pic->state));
  PetscCall(PetscLogStagePop());
  PetscCall(PetscTime(&t1));
  pic->wall += t1 - t0;
  PetscFunctionReturn(0);
}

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

/*@ PICSetDensityUpdate - the individual scheme's particle density factor: PIC_DENSITY_EXP, exp(-tau div u) of (25), or PIC_DENSITY_VOLUME, 1/(1 + tau div u) (-pic_density_update); the built-ins of PICSetDensityUpdateType(). Not Collective. Level: intermediate @*/
PetscErrorCode PICSetDensityUpdate(PIC pic, PICDensityUpdate d)
{
  PetscFunctionBegin;
  PIC_SETTER_CHECK(pic);
  PetscCheck(d == PIC_DENSITY_EXP || d == PIC_DENSITY_VOLUME, PetscObjectComm((PetscObject)pic), PETSC_ERR_ARG_OUTOFRANGE, "density update %d is out of range: PIC_DENSITY_EXP or PIC_DENSITY_VOLUME", (int)d);
  PetscCall(PICSetDensityUpdateType(pic, PICDensityUpdates[d]));
  PetscFunctionReturn(0);
}

/*@ PICSetParticlesPerCell - initial particles per cell, >= 1 (-pic_ppc). Level: beginner @*/
PetscErrorCode PICSetParticlesPerCell(PIC pic, PetscInt n)
{
  PetscFunctionBegin;
  PIC_SETTER_CHECK(pic);
  PetscCheck(n >= 1, PetscObjectComm((PetscObject)pic), PETSC_ERR_ARG_OUTOFRANGE, "particles per cell %" PetscInt_FMT " is out of range: need at least 1", n);
  pic->ppc = n;
  PetscFunctionReturn(0);
}

/*@ PICSetCFL - Courant factor alpha of (11), 0 < alpha < 1 (-pic_cfl). Level: beginner @*/
PetscErrorCode PICSetCFL(PIC pic, PetscReal cfl)
{
  PetscFunctionBegin;
  PIC_SETTER_CHECK(pic);
  PetscCheck(cfl > 0 && cfl < 1, PetscObjectComm((PetscObject)pic), PETSC_ERR_ARG_OUTOFRANGE, "CFL %g is out of range: need 0 < cfl < 1", (double)cfl);
  pic->cfl = cfl;
  PetscFunctionReturn(0);
}

/*@ PICSetViscosity - linear nu and quadratic mu coefficients of (14)-(15), >= 0 (-pic_visc_linear, -pic_visc_quadratic). Level: beginner @*/
PetscErrorCode PICSetViscosity(PIC pic, PetscReal nu, PetscReal mu)
{
  PetscFunctionBegin;
  PIC_SETTER_CHECK(pic);
  PetscCheck(nu >= 0 && mu >= 0, PetscObjectComm((PetscObject)pic), PETSC_ERR_ARG_OUTOFRANGE, "viscosity coefficients %g, %g are out of range: need >= 0", (double)nu, (double)mu);
  pic->nu = nu;
  pic->mu = mu;
  PetscFunctionReturn(0);
}

/*@ PICSetGamma - ratio of specific heats, > 1 (-pic_gamma). Level: beginner @*/
PetscErrorCode PICSetGamma(PIC pic, PetscReal g)
{
  PetscFunctionBegin;
  PIC_SETTER_CHECK(pic);
  PetscCheck(g > 1, PetscObjectComm((PetscObject)pic), PETSC_ERR_ARG_OUTOFRANGE, "gamma %g is out of range: need gamma > 1", (double)g);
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

/*@ PICSetDomain - the interval [xmin, xmax], xmin < xmax; scenes call it. Level: intermediate @*/
PetscErrorCode PICSetDomain(PIC pic, PetscReal xmin, PetscReal xmax)
{
  PetscFunctionBegin;
  PIC_SETTER_CHECK(pic);
  PetscCheck(xmin < xmax, PetscObjectComm((PetscObject)pic), PETSC_ERR_ARG_OUTOFRANGE, "domain [%g, %g] is empty: need xmin < xmax", (double)xmin, (double)xmax);
  pic->xmin = xmin;
  pic->xmax = xmax;
  PetscFunctionReturn(0);
}

/*@ PICSetCells - number of cells, >= 2 (-pic_da_grid_x). Level: beginner @*/
PetscErrorCode PICSetCells(PIC pic, PetscInt n)
{
  PetscFunctionBegin;
  PIC_SETTER_CHECK(pic);
  PetscCheck(n >= 2, PetscObjectComm((PetscObject)pic), PETSC_ERR_ARG_OUTOFRANGE, "%" PetscInt_FMT " cells is out of range: need at least 2", n);
  pic->cells = n;
  PetscFunctionReturn(0);
}

/*@ PICSetFinalTime - default final time (-pic_ts_max_time overrides it). Level: beginner @*/
PetscErrorCode PICSetFinalTime(PIC pic, PetscReal t)
{
  PetscFunctionBegin;
  PIC_SETTER_CHECK(pic);
  PetscCheck(t > 0, PetscObjectComm((PetscObject)pic), PETSC_ERR_ARG_OUTOFRANGE, "final time %g is out of range: need > 0", (double)t);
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
  PetscFunctionBegin;
  PIC_SETTER_CHECK(pic);
  PetscCheck((left == PIC_BC_PERIODIC) == (right == PIC_BC_PERIODIC), PetscObjectComm((PetscObject)pic), PETSC_ERR_ARG_INCOMP, "boundaries %s and %s: periodic must be set at both ends", PICBCTypes[left], PICBCTypes[right]);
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
  PetscFunctionBegin;
  PIC_SETTER_CHECK(pic);
  PetscCheck(side == 0 || side == 1, PetscObjectComm((PetscObject)pic), PETSC_ERR_ARG_OUTOFRANGE, "side %" PetscInt_FMT " is out of range: 0 (left) or 1 (right)", side);
  PetscCheck(w[0] > 0 && w[2] >= 0 && !PetscIsInfOrNanReal(w[1]), PetscObjectComm((PetscObject)pic), PETSC_ERR_ARG_OUTOFRANGE, "inflow state %g,%g,%g is out of range: need rho > 0, p >= 0, finite u", (double)w[0], (double)w[1], (double)w[2]);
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
  PetscFunctionBegin;
  PetscValidHeaderSpecific(pic, PIC_CLASSID, 1);
  PetscCheck(interval >= 0, PetscObjectComm((PetscObject)pic), PETSC_ERR_ARG_OUTOFRANGE, "load balance interval %" PetscInt_FMT " is out of range: need >= 0 steps (0: no load balancing)", interval);
  PetscCheck(threshold >= 1, PetscObjectComm((PetscObject)pic), PETSC_ERR_ARG_OUTOFRANGE, "load balance threshold %g is out of range: need >= 1 (the fullest rank's particles over the mean)", (double)threshold);
  pic->balinterval  = interval;
  pic->balthreshold = threshold;
  PetscFunctionReturn(0);
}

/*@ PICGetLoadBalance - the load balancer's interval and threshold (PICSetLoadBalance()). Not Collective. Level: intermediate @*/
PetscErrorCode PICGetLoadBalance(PIC pic, PetscInt *interval, PetscReal *threshold)
{
  PetscFunctionBegin;
  PetscValidHeaderSpecific(pic, PIC_CLASSID, 1);
  if (interval) *interval = pic->balinterval;
  if (threshold) *threshold = pic->balthreshold;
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
  if (mass) *mass = pic->mass0;
  if (energy) *energy = pic->energy0;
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
  loc[0] = (pic->inmass[0] + pic->inmassc[0]) + (pic->inmass[1] + pic->inmassc[1]);
  loc[1] = (pic->inenergy[0] + pic->inenergyc[0]) + (pic->inenergy[1] + pic->inenergyc[1]);
  PetscCall(MPIU_Allreduce(loc, glob, 2, MPIU_REAL, MPIU_SUM, PetscObjectComm((PetscObject)pic)));
  if (mass_in) *mass_in = glob[0];
  if (energy_in) *energy_in = glob[1];
  PetscFunctionReturn(0);
}
