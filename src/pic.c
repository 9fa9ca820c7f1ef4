/* The PIC object: package registration, life cycle, set-up, solve (view.c: viewing; settings.c: setters and getters; gridcreate.c: the grid). */
#include "picimpl.h"
#include <petsc/private/tsimpl.h>
#include <errno.h>
#include <signal.h>
#include <sys/stat.h>
#include "picgas_version.h"

#if PICGAS_VERSION_MAJOR != PICGAS_CMAKE_VERSION_MAJOR || PICGAS_VERSION_MINOR != PICGAS_CMAKE_VERSION_MINOR
  #error "PICGAS_VERSION_MAJOR/MINOR of include/picgas.h differ from the project version of CMakeLists.txt"
#endif

PetscClassId     PIC_CLASSID;
PetscLogEvent    PIC_Regrid, PIC_Resample;
PetscLogEvent    PIC_Deposit, PIC_Euler, PIC_Particles, PIC_Migrate, PIC_Output, PIC_Setup, PIC_Sort, PIC_Balance, PIC_Wait;
PetscLogStage    PIC_StageSolve, PIC_StageDeposit, PIC_StageEuler, PIC_StageParticles, PIC_StageMigrate, PIC_StageWait, PIC_StageBalance, PIC_StageRegrid, PIC_StageOutput;
static PetscBool PICPackageInitialized = PETSC_FALSE;

const char *const PICSchemeTypes[]      = {"classic", "individual", "lagrange", "PICSchemeType", "PIC_SCHEME_", NULL};
const char *const PICBCTypes[]          = {"wall", "outflow", "inflow", "periodic", "PICBCType", "PIC_BC_", NULL};
const char *const PICInterpTypes[]      = {"linear", "quadratic", "PICInterpType", "PIC_INTERP_", NULL};
const char *const PICMoveVelocities[]   = {"average", "new", "PICMoveVelocity", "PIC_MOVE_", NULL};
const char *const PICGridTypes[]        = {"uniform", "stretched", "adaptive", "PICGridType", "PIC_GRID_", NULL};
const char *const PICDensityUpdates[]   = {"exp", "volume", "jacobian", "PICDensityUpdate", "PIC_DENSITY_", NULL};
const char *const PICPressureAverages[] = {"mass", "volume", "PICPressureAverage", "PIC_PRESSURE_", NULL};
const char *const PICEnergyExchanges[]  = {"mass", "volume", "relax", "PICEnergyExchange", "PIC_EXCHANGE_", NULL};

/*@C
   PICGetVersion - the version of the picgas library: "picgas X.Y.Z", followed where it was built
   from a git checkout by what git describe said of the source at configure time, e.g.
   "picgas 0.2.0 (git 15ef361-dirty)"

   Not Collective

   Output Parameter:
.  version - a static string (do not free it)

   Options Database Key:
.  -version - the picgas program prints it, then PETSc's version, and does not run

   Level: beginner

.seealso: PetscGetVersion()
@*/
PetscErrorCode PICGetVersion(const char **version)
{
  static const char text[] = "picgas " PICGAS_CMAKE_VERSION;
  static const char full[] = "picgas " PICGAS_CMAKE_VERSION " (git " PICGAS_GIT_DESCRIBE ")";

  PetscFunctionBegin;
  PetscValidPointer(version, 1);
  *version = PICGAS_GIT_DESCRIBE[0] ? full : text;
  PetscFunctionReturn(0);
}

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
  PICSceneRegisterAllCalled         = PETSC_FALSE;
  PICSchemeRegisterAllCalled        = PETSC_FALSE;
  PICEOSRegisterAllCalled           = PETSC_FALSE;
  PICInterpRegisterAllCalled        = PETSC_FALSE;
  PICViscosityRegisterAllCalled     = PETSC_FALSE;
  PICDensityUpdateRegisterAllCalled = PETSC_FALSE;
  PICPackageInitialized             = PETSC_FALSE;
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
  /* gamma is the scene's, and so are the equation of state and the materials */
  PetscCall(PICSetEOSType(pic, "ideal"));
  PetscCall(PICSetMaterials(pic, 0, NULL));
  PetscFunctionReturn(0);
}

/*
   Global sums of n compensated sums (pairs[2 q] the rank's sum, pairs[2 q + 1] its compensation,
   PICNeumaierAdd()): every rank's pairs gathered and added in rank order with compensation, into
   out[q]; the same bits on any rank count in practice, since the order does not depend on how the
   values are split over the ranks (unless a sum is within round-off of a tie). gather: room for
   2 n times the ranks (a caller in the step keeps one), or NULL (then allocated here). Collective.
*/
PetscErrorCode PICSumInRankOrder(MPI_Comm comm, PetscInt n, const PetscReal pairs[], PetscReal out[], PetscReal gather[])
{
  PetscReal  *all = gather;
  PetscMPIInt size, cnt;

  PetscFunctionBegin;
  PetscCallMPI(MPI_Comm_size(comm, &size));
  PetscCall(PetscMPIIntCast(2 * n, &cnt));
  if (!gather) PetscCall(PetscMalloc1(2 * n * (size_t)size, &all));
  PetscCallMPI(MPI_Allgather(pairs, cnt, MPIU_REAL, all, cnt, MPIU_REAL, comm));
  for (PetscInt q = 0; q < n; q++) {
    PetscReal s = 0, c = 0;
    for (PetscMPIInt r = 0; r < size; r++) {
      PICNeumaierAdd(&s, &c, all[2 * n * r + 2 * q]);
      PICNeumaierAdd(&s, &c, all[2 * n * r + 2 * q + 1]);
    }
    out[q] = s + c;
  }
  if (!gather) PetscCall(PetscFree(all));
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
  p->lastmonitored = -1;
  p->checkoptions  = PETSC_TRUE;
  PetscCall(PICSetSchemeType(p, "individual"));
  PetscCall(PICSetInterpolationType(p, "linear"));
  PetscCall(PICSetViscosityType(p, "standard"));
  /* the individual scheme's rules: the consistent ones (docs/method.md); the paper's are exp,
     mass, mass */
  PetscCall(PICSetDensityUpdateType(p, "jacobian"));
  p->pavg          = PIC_PRESSURE_VOLUME;
  p->exch          = PIC_EXCHANGE_RELAX;
  p->dupdset       = PETSC_FALSE;
  p->rs.step       = -1;
  p->sortthreshold = 1.0 / 256;
  p->bal.interval  = 20;
  p->bal.threshold = 1.03;
  p->gridtype      = PIC_GRID_UNIFORM;
  p->grid.stretch  = 1.0;
  p->grid.interval = 20;
  p->grid.smooth   = 2;
  p->grid.alpha    = 1.0;
  p->grid.ratio    = 1.2;
  p->grid.minwidth = 0.5;
  p->grid.maxwidth = 2.0;
  p->grid.relax    = 0.3;
  p->grid.noise    = 4.0;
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
  PetscCall(PICMaterialsDestroy(p));
  if (p->interp.destroy) PetscCall((*p->interp.destroy)(p->interp.ctx));
  if (p->visc.destroy) PetscCall((*p->visc.destroy)(p->visc.ctx));
  if (p->dupd.destroy) PetscCall((*p->dupd.destroy)(p->dupd.ctx));
  PetscCall(PICSeriesDestroy(p));
  PetscCall(PICHistoryDestroy(p));
  PetscCall(PICMonitorDestroyAll(p));
  PetscCall(PetscFree(p->kern.cbuf));
  PetscCall(TSDestroy(&p->ts));
  PetscCall(DMDestroy(&p->sw));
  PetscCall(PICGridDestroy(p));
  PetscCall(PICGridFreeFaces(p));
  PetscCall(PetscFree(p->grid.userfaces));
  for (PetscInt i = 0; i < p->nknownopts; i++) PetscCall(PetscFree(p->knownopts[i]));
  PetscCall(PetscFree(p->knownopts));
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
  MPI_Comm       comm;
  PetscErrorCode ierr;

  PetscFunctionBegin;
  PetscValidHeaderSpecific(pic, PIC_CLASSID, 1);
  if (pic->setupcalled) PetscFunctionReturn(0);
  if (!pic->setfromoptionscalled) PetscCall(PICSetFromOptions(pic));
  comm = PetscObjectComm((PetscObject)pic);
  PetscCall(PetscLogEventBegin(PIC_Setup, pic, 0, 0, 0));
  PetscCall(PICCheckOutputWritable(pic));
  PetscCall(PICMaterialsCheck(pic));                                   /* before the scheme's check: it may change the energy exchange */
  if (pic->scheme.ops.check) PetscCall((*pic->scheme.ops.check)(pic)); /* what the scheme cannot use; its memory */
  PetscCall(PICCheckpointCheckWritable(pic));
  PetscCall(PICReferenceCheck(pic));

  /* the DMDAs and the swarm: PETSc's -help listing of them muted (PICHelpMute()) */
  PetscCall(PICHelpMute());
  ierr = PICGridCreate(pic, NULL);
  PetscCall(PICHelpUnmute());
  PetscCall(ierr);

  /* the inflow states' energies and sound speeds, by the EOS */
  for (PetscInt side = 0; side < 2; side++) {
    pic->inflowe[side] = pic->inflowc[side] = 0;
    if (pic->inflow[side][0] > 0) {
      PetscCall(PICEOSEnergyStrided(pic, 1, 1, &pic->inflow[side][0], &pic->inflow[side][2], &pic->inflowe[side]));
      PetscCall(PICEOSSoundSpeedStrided(pic, 1, 1, &pic->inflow[side][0], &pic->inflow[side][2], &pic->inflowc[side]));
      if (pic->mat.n >= 2) {
        /* the end's material's EOS (PICMaterialsCheck() found it) */
        const PetscInt  m = pic->mat.inflow[side];
        const PetscReal g = pic->mat.gamma[m], pinf = pic->mat.pinf[m], r = pic->inflow[side][0], p = pic->inflow[side][2];
        pic->inflowe[side] = (p + g * pinf) / ((g - 1.0) * r);
        pic->inflowc[side] = PetscSqrtReal(PetscMax(g * (p + pinf) / r, 0.0));
      }
    }
  }
  /* the inflow column's first particle beyond each end */
  for (PetscInt side = 0; side < 2; side++) pic->ends.inshift[side] = 0.5 * pic->hw[side ? pic->cells - 1 : 0] / pic->ppc;
  if (pic->rs.file[0]) {
    PetscCall(PICRestartLoad(pic));            /* the state and the run's totals of a checkpoint */
    PetscCall(PICMaterialsRecordInitial(pic)); /* closed ends: each material's mass as at the start */
  } else {
    PetscCall(PICHelpMute());
    ierr = (*pic->scheme.ops.setup)(pic);
    PetscCall(PICHelpUnmute());
    PetscCall(ierr);
    PetscCall(PICComputeTotals(pic, &pic->diag.mass0, &pic->diag.energy0));
    PetscCall(PICMaterialsRecordInitial(pic));
  }
  {
    /* a registered scheme without particles that did not refuse the option itself */
    char name[256];
    PetscCall(PICGetOptionName(pic, "-pic_particle_ids", name, sizeof(name)));
    PetscCheck(!pic->particleids || pic->sw, comm, PETSC_ERR_ARG_INCOMP, "%s writes the particles' ids: scheme '%s' has no particles (use it with a particle scheme: classic or individual)", name, pic->scheme.name);
    if (!pic->sw) PetscCall(PICDensityRulesCheckUnused(pic, "no particles"));
  }
  for (PetscInt side = 0; side < 2; side++) {
    /* an inflow state given for an end that is not an inflow end (the scene has chosen the ends
       by now) would be ignored: an error (not on a restart: its options are the checkpoint's) */
    const char *iopt = side ? "-pic_inflow_right" : "-pic_inflow_left", *bopt = side ? "-pic_bc_right" : "-pic_bc_left";
    char        iname[256], bname[256];
    PetscBool   set;
    PetscCall(PetscOptionsHasName(((PetscObject)pic)->options, ((PetscObject)pic)->prefix, iopt, &set));
    if (!set || pic->bc[side] == PIC_BC_INFLOW || pic->rs.file[0]) continue;
    PetscCall(PICGetOptionName(pic, iopt, iname, sizeof(iname)));
    PetscCall(PICGetOptionName(pic, bopt, bname, sizeof(bname)));
    SETERRQ(comm, PETSC_ERR_ARG_INCOMP, "%s is the state that enters at an inflow end, and the %s end of this run is %s: it would be ignored (give %s inflow, or leave it out)", iname, side ? "right" : "left", PICBCTypes[pic->bc[side]], bname);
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
  PetscCall(PICSeriesSetUp(pic));            /* its first iteration at the first monitor call, step 0 */
  PetscCall(PICHistorySetUp(pic));           /* -pic_history, -pic_history_csv (src/history.c) */
  PetscCall(PICProgressSetFromOptions(pic)); /* -pic_progress (src/progress.c) */
  PetscCall(PetscLogEventEnd(PIC_Setup, pic, 0, 0, 0));
  PetscCall(PICViewFromOptions(pic, NULL, "-pic_view"));
  /* before the first step: an option that reached nothing is an error (-pic_check_options) */
  PetscCall(PICCheckOptionsLeft(pic));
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
  PetscCall(PICSolveBegin(pic));      /* checkpoints after steps; the signal handlers */
  ierr = PICSolveRun(pic);            /* TSSolve(), a failed step or a signal, the final output */
  PetscCall(PICSolveEnd(pic));        /* the previous handlers back, also after an error */
  PetscCall(PICSeriesEnd(pic, ierr)); /* the series: its last state, the run's status (also after an error) */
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
  pic->diag.wall += t1 - t0;
  PetscFunctionReturn(0);
}
