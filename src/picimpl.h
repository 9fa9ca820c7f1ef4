/* Private header of picgas: what the library's own files share beyond the implementation header
   <picgas/private/picimpl.h> (installed, for plug-ins built out of the tree): the files, the
   run bounds, the option readers, the registries, the kernels' internal pieces. Not installed. */
#ifndef PICIMPL_H
#define PICIMPL_H

#include <picgas/private/picimpl.h>

/* What made a step fail in a cell (pic->badwhat); PICBadNames[] says it in words */
enum {
  PIC_BAD_ENERGY_NEGATIVE,
  PIC_BAD_ENERGY_NAN,
  PIC_BAD_VELOCITY_NAN,
  PIC_BAD_DENSITY,
  PIC_BAD_N
};
PETSC_INTERN const char *const PICBadNames[];

/* -- files (io.c, checkpoint.c, fileio.c): prototypes -- */
/* A safe write (fileio.c): PICFileOpen() checks the target (symbolic links followed; anything
   but a regular file refused), refuses a file that cannot fit (file-size limit, free space),
   creates a unique temporary NAME.XXXXXX.tmp beside the target and opens f->viewer on it; from
   there to PICFileClose() nothing is printed on an error. PICFileClose(f, ierr) takes this rank's
   result of the writes and either renames the complete, fsync'ed file over the target or removes
   the temporary; f->ok is the result on every rank, f->why (f->cause) the reason. Use:
     PetscCall(PICFileOpen(pic, opt, file, bytes, ndatasets, &f));
     ierr = PICFileWritable(&f) ? writes(f.viewer) : 0;
     PetscCall(PICFileClose(&f, ierr));
     if (!f.ok) { PICFileFailure(&f, subject, msg, len, &complete) ... } */
typedef struct {
  MPI_Comm    comm; /* a duplicate of the object's communicator */
  PetscMPIInt rank, size;
  const char *opt;                        /* the option naming the file, NULL: none */
  char        file[PETSC_MAX_PATH_LEN];   /* the name given */
  char        target[PETSC_MAX_PATH_LEN]; /* the file replaced: symbolic links followed */
  char        tmp[PETSC_MAX_PATH_LEN];    /* the temporary beside it */
  PetscBool   existed;                    /* the target was a regular file before */
  PetscBool   ok, openfailed, reserved;
  PetscViewer viewer;
  PetscInt64  bytes; /* the estimated size of the file, 0: not known */
  int         slot, cause;
  char        why[2048];   /* the cause in words: "no space left on device", ... */
  char        detail[256]; /* more about it: " (N bytes free, the file needs about M)" or "" */
  char        inner[512];  /* the first error message raised inside the writes */
  void       *priv;
} PICFile;
PETSC_INTERN PetscErrorCode PICFileSetUp(PIC);
PETSC_INTERN PetscErrorCode PICFileCheckWritable(PIC, const char[], const char[], char[], size_t);
PETSC_INTERN PetscErrorCode PICFileOpen(PIC, const char[], const char[], PetscInt64, PetscInt, PICFile *);
PETSC_INTERN PetscErrorCode PICFileClose(PICFile *, PetscErrorCode);
PETSC_INTERN PetscErrorCode PICFileFailure(PICFile *, const char[], char[], size_t, PetscBool *);
PETSC_INTERN PetscBool      PICFileSpaceRelated(PICFile *);
PETSC_INTERN PetscBool      PICFileSameDirectory(const char[], const char[], PetscBool);
PETSC_INTERN PetscErrorCode PICFileCheckViewerOptions(PIC);
PETSC_INTERN PetscErrorCode PICFileReadIntAttribute(MPI_Comm, const char[], const char[], PetscInt *, PetscBool *);
static inline PetscBool     PICFileWritable(PICFile *f)
{
  return (PetscBool)(f->ok && f->viewer && !f->openfailed);
}
/* removes the temporaries of the writes in flight of this process (an error path that skips
   PICFileClose(), e.g. before MPI_Abort()); the second one only calls unlink(): for a signal
   handler. Not collective. The first is exported from the library (PETSC_EXTERN, not in
   picgas.h) so that the program (src/cli/main.c) can call it. */
PETSC_INTERN void PICRemoveTemporaryFilesSignalSafe(void);
/* io.c: the final output of PICSolve(): PICWriteHDF5(pic, pic->output), and if that fails a
   checkpoint of the state (-pic_checkpoint_file if it is elsewhere, else
   $TMPDIR/picgas-rescue-RUNID.h5) and one error saying what failed, what was kept and where the
   state is. Collective. */
PETSC_INTERN PetscErrorCode PICWriteFinalOutput(PIC);
/* checkpoint.c: the checkpoint writer without its error (the result in f) */
PETSC_INTERN PetscErrorCode PICCheckpointWriteFile(PIC, const char[], const char[], PICFile *);
/* fileio.c: an input file opened without waiting (O_NONBLOCK, then fstat): 0 and *fp; an errno
   of the open (the caller words it); or -1 with the message in msg when it is not a regular
   file (a FIFO, a device, a directory) or larger than maxbytes (0: any size). Not collective. */
PETSC_INTERN int PICFileOpenInput(const char[], const char[], long long, const char[], FILE **, char[], size_t);
#define PIC_FACES_MAX_BYTES (1024LL * 1024 * 1024) /* the largest -pic_grid_faces table read */
/* series.c: the time series (-pic_output_series), openPMD layout, with an XDMF file beside it */
/* the units note of the output and the series (io.c, series.c) */
#define PIC_UNITS_NOTE "the scene's own units, dimensionless (unitSI = 1 in a series); a slab of unit cross section (densities per length = per volume, particle masses per area)"
/* monitor.c: the run's last step (the final time or the step limit) */
PETSC_INTERN PetscErrorCode PICMonitorIsLastStep(PIC, PetscInt, PetscReal, PetscBool *);
PETSC_INTERN PetscErrorCode PICSeriesSetFromOptions(PIC, PetscOptionItems *);
PETSC_INTERN PetscErrorCode PICSeriesSetUp(PIC);
PETSC_INTERN PetscErrorCode PICSeriesEnd(PIC, PetscErrorCode);
PETSC_INTERN PetscErrorCode PICSeriesDestroy(PIC);
PETSC_INTERN PetscErrorCode PICSeriesWriteXDMF(PIC);
PETSC_INTERN PetscErrorCode PICSeriesClipStep(PIC, PetscReal, PetscReal *, PetscBool *);
PETSC_INTERN void           PICSeriesLanded(PIC, PetscReal *);
PETSC_INTERN const char    *PICSeriesFile(PIC); /* -pic_output_series, NULL: none */
/* reference.c: the exact solution's cell averages on the grid (io.c writes them to /exact) */
PETSC_INTERN PetscErrorCode PICExactCellAverages(PIC, PetscBool *, Vec[4]);
/* history.c: the history records (-pic_history, -pic_history_csv, -pic_history_interval); the
   output's and the series' /history datasets */
PETSC_INTERN PetscErrorCode PICHistorySetFromOptions(PIC, PetscOptionItems *);
PETSC_INTERN PetscErrorCode PICHistorySetUp(PIC);
PETSC_INTERN const char    *PICHistoryCSVFile(PIC); /* -pic_history_csv, NULL or "": none */
PETSC_INTERN PetscErrorCode PICHistoryPrepareOutput(PIC, PetscInt64 *, PetscInt *);
PETSC_INTERN PetscErrorCode PICHistoryViewHDF5(PIC, PetscViewer, const char[]);
PETSC_INTERN PetscErrorCode PICHistoryViewSeries(PIC, PetscViewer);
PETSC_INTERN PetscErrorCode PICHistoryDestroy(PIC);
/* ... and across a restart: the checkpoint's /checkpoint/history (its columns, the records
   restored, the datasets written) */
PETSC_INTERN PetscErrorCode PICHistoryColumnNames(PetscBool, PetscInt *, const char *const **);
PETSC_INTERN PetscErrorCode PICHistoryRestore(PIC, PetscInt, PetscInt, PetscInt, const PetscReal[]);
PETSC_INTERN PetscErrorCode PICHistoryCheckpointPrepare(PIC, PetscInt64 *, PetscInt *);
PETSC_INTERN PetscErrorCode PICHistoryCheckpointWrite(PIC, PetscViewer);
/* -- end files -- */
/* -- run bounds and signals (tspic.c, signals.c): prototypes -- */
/* A cell is compressed, for the viscous signal speed of the time step (11), where its velocity
   jump D is below -PIC_COMPRESSION_EPS (|u| + c): above round-off, so that noise does not move
   the step, and low, because the step without the viscous speed is unstable at low Mach numbers
   and this is the amplitude at which a disturbance is stopped (docs/method.md, time step) */
#define PIC_COMPRESSION_EPS 1e-14
#define PIC_STEPS_PER_CELL  1e4 /* the default bound on the steps a run may need, per cell */
#define PIC_STEPS_MIN       1e5 /* ... and at least this many */
/* A test hook in the middle of each output and checkpoint write (what: "output" or
   "checkpoint"), after the datasets and before the file is closed: with the hidden
   -pic_test_raise_in_write output|checkpoint|both it raises SIGTERM there (or the signal of
   -pic_test_raise_signal INT|TERM|HUP; only in the K-th checkpoint write with
   -pic_test_raise_in_write_count K; only on rank R with -pic_test_raise_rank R) (signals.c). */
PETSC_INTERN PetscErrorCode PICTestWriteHook(PIC, const char[]);
PETSC_INTERN PetscErrorCode PICBoundsSetFromOptions(PIC, PetscOptionItems *);
/* PICSolve()'s run with the signal handlers installed (signals.c): TSSolve(), a failed step or
   a signal, the final output */
PETSC_INTERN PetscErrorCode PICSolveRun(PIC);
/* after a failed attempt of a step (tspic.c): the signal flag agreed by every rank, 0: none */
PETSC_INTERN PetscErrorCode PICSignalAgreed(PIC, int *);
PETSC_INTERN PetscErrorCode PICTestRetryHook(PIC);
/* -- end run bounds and signals -- */
/* -- option checks (options.c, restart.c): prototypes -- */
/* The readers of picgas's options (options.c): a value that is missing, not a number, out of
   range (integers read as 64-bit), of the wrong count or too long is one error naming the option.
   allowed (NULL: the help text) says what is allowed. */
#define PIC_PATH_MAX 1000 /* longest file name accepted, so that every message says it whole */
PETSC_INTERN PetscErrorCode PICOptionName(const char[], const char[], char[], size_t);
PETSC_INTERN PetscErrorCode PICOptionsGetValue(PetscOptionItems *, const char[], const char[], const char **);
PETSC_INTERN PetscErrorCode PICOptionsInt(PetscOptionItems *, const char[], const char[], const char[], PetscInt *, PetscBool *, const char[]);
PETSC_INTERN PetscErrorCode PICOptionsReal(PetscOptionItems *, const char[], const char[], const char[], PetscReal *, PetscBool *, const char[]);
PETSC_INTERN PetscErrorCode PICOptionsRealArray(PetscOptionItems *, const char[], const char[], const char[], PetscReal[], PetscInt, PetscBool *, const char[]);
PETSC_INTERN PetscErrorCode PICOptionsString(PetscOptionItems *, const char[], const char[], const char[], const char[], char[], size_t, PetscBool *, const char[]);
PETSC_INTERN PetscErrorCode PICOptionsBool(PetscOptionItems *, const char[], const char[], const char[], PetscBool *, PetscBool *);
PETSC_INTERN PetscErrorCode PICOptionsPath(PetscOptionItems *, const char[], const char[], const char[], const char[], char[], size_t, PetscBool *, const char[]);
/* -- end option checks -- */

PETSC_INTERN PetscLogEvent     PIC_Checkpoint, PIC_Restart;
PETSC_INTERN PetscLogEvent     PIC_Regrid, PIC_Resample;
PETSC_INTERN PetscLogEvent     PIC_Deposit, PIC_Euler, PIC_Particles, PIC_Migrate, PIC_Output, PIC_Setup, PIC_Sort, PIC_Balance, PIC_Wait;
PETSC_INTERN PetscLogStage     PIC_StageSolve, PIC_StageDeposit, PIC_StageEuler, PIC_StageParticles, PIC_StageMigrate, PIC_StageWait, PIC_StageBalance, PIC_StageRegrid, PIC_StageOutput;
PETSC_INTERN PetscFunctionList PICSceneList, PICSchemeList, PICEOSList, PICInterpList, PICViscosityList, PICDensityUpdateList;
PETSC_INTERN PetscBool         PICSceneRegisterAllCalled, PICSchemeRegisterAllCalled, PICEOSRegisterAllCalled, PICInterpRegisterAllCalled, PICViscosityRegisterAllCalled, PICDensityUpdateRegisterAllCalled;
PETSC_INTERN PetscErrorCode    PICSceneRegisterAll(void);
PETSC_INTERN PetscErrorCode    PICSchemeRegisterAll(void);
PETSC_INTERN PetscErrorCode    PICEOSRegisterAll(void);
PETSC_INTERN PetscErrorCode    PICInterpolationRegisterAll(void);
PETSC_INTERN PetscErrorCode    PICViscosityRegisterAll(void);
PETSC_INTERN PetscErrorCode    PICDensityUpdateRegisterAll(void);
/* finds name in list, or fails naming the option and listing the registered names */
PETSC_INTERN PetscErrorCode PICFunctionListFindOrError(PIC, PetscFunctionList, const char[], const char[], const char[], void (**)(void));

/* equations of state (src/eos/) */
PETSC_INTERN PetscErrorCode PICEOSReset(PIC);
/* materials.c: several materials */
PETSC_INTERN PetscErrorCode PICSumInRankOrder(MPI_Comm, PetscInt, const PetscReal[], PetscReal[], PetscReal[]); /* pic.c */
PETSC_INTERN PetscErrorCode PICMaterialsSetFromOptions(PIC, PetscOptionItems *);
PETSC_INTERN PetscErrorCode PICMaterialsCheck(PIC);
PETSC_INTERN PetscErrorCode PICSceneInitialState(PIC, PetscInt, const PetscReal[], PetscReal[], PetscReal[], PetscReal[], PetscInt[]);
PETSC_INTERN PetscErrorCode PICMaterialsEnergy(PIC, PetscInt, const PetscInt[], const PetscReal[], const PetscReal[], PetscReal[]);
PETSC_INTERN PetscErrorCode PICMaterialsEnergyDensity(PIC, PetscInt, const PetscInt[], const PetscReal[], const PetscReal[], PetscReal[]);
PETSC_INTERN PetscErrorCode PICMaterialsCellState(PIC, PetscReal *);
PETSC_INTERN PetscErrorCode PICMaterialsView(PIC, PetscViewer);
PETSC_INTERN PetscErrorCode PICMaterialsSpec(PIC, char[], size_t);
PETSC_INTERN PetscErrorCode PICMaterialsDestroy(PIC);
PETSC_INTERN PetscErrorCode PICMaterialsOutputSize(PIC, PetscInt64 *, PetscInt *);
PETSC_INTERN PetscErrorCode PICMaterialsViewHDF5(PIC, PetscViewer);
PETSC_INTERN PetscErrorCode PICMaterialsRecordInitial(PIC);
PETSC_INTERN PetscErrorCode PICMaterialsSummary(PIC, char[], size_t);
PETSC_INTERN PetscErrorCode PICMaterialsBoundaryMass(PIC, PetscReal[]);
PETSC_INTERN PetscErrorCode PICMaterialsWriteParticles(PIC, PetscViewer, const char[]);
PETSC_INTERN PetscErrorCode PICEOSPressureStrided(PIC, PetscInt, PetscInt, const PetscReal *, const PetscReal *, PetscReal *);
PETSC_INTERN PetscErrorCode PICEOSSoundSpeedStrided(PIC, PetscInt, PetscInt, const PetscReal *, const PetscReal *, PetscReal *);
PETSC_INTERN PetscErrorCode PICEOSEnergyStrided(PIC, PetscInt, PetscInt, const PetscReal *, const PetscReal *, PetscReal *);
PETSC_INTERN PetscErrorCode PICEOSEnergyDensityStrided(PIC, PetscInt, PetscInt, const PetscReal *, const PetscReal *, PetscReal *);
PETSC_INTERN PetscErrorCode PICEOSSoundSpeedOfEnergy(PIC, PetscInt, const PetscReal *, const PetscReal *, PetscReal *);
PETSC_INTERN PetscErrorCode PICEOSView(PIC, PetscViewer);
PETSC_INTERN PetscErrorCode PICEOSViewHDF5(PIC, PetscViewer);
/* interpolation (src/interp/) */
PETSC_INTERN PetscErrorCode PICInterpolationIsBuiltin(PIC, PetscBool *);
PETSC_INTERN PetscErrorCode PICGrowCellBuffers(PIC, PetscInt);
#define PIC_NCBUF 6
/* viscosity (src/viscosity/) */
PETSC_INTERN PetscErrorCode PICViscosityStrided(PIC, PetscInt, PetscInt, const PetscReal *, const PetscReal *, PetscInt, const PetscReal *, PetscReal *, PetscReal *);
/* density update (src/density/) */
PETSC_INTERN PetscErrorCode PICDensityUpdateFactors(PIC, PetscInt, const PetscReal *, PetscReal *);
/* monitors (monitor.c) */
PETSC_INTERN PetscErrorCode PICMonitorSetFromOptions(PIC);
PETSC_INTERN PetscErrorCode PICMonitorCall(PIC);
PETSC_INTERN PetscErrorCode PICMonitorDestroyAll(PIC);
PETSC_INTERN PetscErrorCode PICProgressSetFromOptions(PIC);

PETSC_INTERN PetscErrorCode PICSceneCreate_Blastwave(PIC);
PETSC_INTERN PetscErrorCode PICSceneCreate_Sod(PIC);
PETSC_INTERN PetscErrorCode PICSceneCreate_Vacuum(PIC);
PETSC_INTERN PetscErrorCode PICSceneCreate_Riemann(PIC);
PETSC_INTERN PetscErrorCode PICSceneCreate_Toro1(PIC);
PETSC_INTERN PetscErrorCode PICSceneCreate_Toro2(PIC);
PETSC_INTERN PetscErrorCode PICSceneCreate_Toro3(PIC);
PETSC_INTERN PetscErrorCode PICSceneCreate_Toro4(PIC);
PETSC_INTERN PetscErrorCode PICSceneCreate_Toro5(PIC);
PETSC_INTERN PetscErrorCode PICSceneCreate_Leblanc(PIC);
PETSC_INTERN PetscErrorCode PICSceneCreate_Noh(PIC);
PETSC_INTERN PetscErrorCode PICSceneCreate_Sedov(PIC);
PETSC_INTERN PetscErrorCode PICSceneCreate_ShuOsher(PIC);
PETSC_INTERN PetscErrorCode PICSceneCreate_Water(PIC);
PETSC_INTERN PetscErrorCode PICSceneCreate_Contact(PIC);
PETSC_INTERN PetscErrorCode PICSceneCreate_HeliumAir(PIC);
PETSC_INTERN PetscErrorCode PICSceneCreate_WaterAir(PIC);
PETSC_INTERN PetscErrorCode PICSceneCreate_HeliumSlab(PIC);
PETSC_INTERN PetscErrorCode PICSceneCreate_Profile(PIC);

/* ---- the particle method (src/schemes/pic/) ---- */
/* Spare room of the swarm beyond its particles: DMSwarm zeroes all of it on every change of the
   local size, so it is kept to a few cells' worth of particles (it was a tenth of the particles,
   zeroed twice per step: about 10 % of the particle pass's memory traffic) */
static inline PetscInt PICSwarmBuffer(PIC pic)
{
  return PetscMax(64, 4 * pic->ppc);
}

/* particle.c: the swarm (no particles yet) */
PETSC_INTERN PetscErrorCode PICParticlesCreateSwarm(PIC);
/* migrate.c */
PETSC_INTERN PetscErrorCode PICParticlesExchange(PIC, PICFields *, PetscInt);
PETSC_INTERN PetscErrorCode PICParticlesUnpack(PIC, PetscInt);
PETSC_INTERN PetscErrorCode PICParticlesCompact(PIC, PetscInt, const PetscInt[], PetscInt, const PetscInt[], PetscInt, PetscInt *);
PETSC_INTERN PetscErrorCode PICParticlesMoveToOwners(PIC);
/* sort.c */
PETSC_INTERN PetscErrorCode PICParticlesSort(PIC);
PETSC_INTERN PetscErrorCode PICParticlesSortIfNeeded(PIC);
/* particles per owned cell, cnt[i] of cell xs + i (every particle must be in an owned cell) */
PETSC_INTERN PetscErrorCode PICParticlesCountPerCell(PIC, PetscInt64[]);
/* resample.c: split and merge to keep the particles per cell within -pic_ppc_min/max */
PETSC_INTERN PetscErrorCode PICParticlesResample(PIC, PetscBool *);

/* The particles' lasting ids (DMSwarm's pid field; the counters are the method's ids): below
   2^53, so that they are exact as the doubles of a checkpoint. Main ids (the particles of the
   set-up and the pieces of splits) are [0, 2^51), the particles entering at the left end
   [2^51, 2^52), at the right end [2^52, 2^53). */
#define PIC_ID_LEFT  ((PetscInt64)1 << 51)
#define PIC_ID_RIGHT ((PetscInt64)1 << 52)
#define PIC_ID_END   ((PetscInt64)1 << 53)

/* The pid of a particle with the id given: the material (top byte) kept with several
   materials, nothing else kept with one gas (a restart's pids are not initialised) */
static inline PetscInt64 PICParticleWithId(PIC pic, PetscInt64 pid, PetscInt64 id)
{
  return (pic->mat.n >= 2 ? (pid & ~PIC_ID_MASK) : 0) | id;
}
/* particle.c: every particle's id in the global order of position (the set-up, or a restart from
   a checkpoint without ids); the particles are not moved. Collective. */
PETSC_INTERN PetscErrorCode PICParticlesNumberIds(PIC);
/* io.c: n values of this rank at its place (MPI_Exscan of n) in the 1D dataset path of the
   open HDF5 viewer (collective MPI-IO, as PETSc's own VecView): the unsigned 64-bit ids and
   counts of the output and the series, or doubles. Collective. */
typedef enum {
  PIC_H5_UINT64,
  PIC_H5_DOUBLE,
  PIC_H5_INT32 /* from int (a particle's material) */
} PICH5Type;
PETSC_INTERN PetscErrorCode PICViewerHDF5WriteSlices(PetscViewer, const char[], PICH5Type, PetscInt, const void *);
PETSC_INTERN PetscErrorCode PICParticlesWriteIds(PIC, PetscViewer, const char[]); /* schemes/pic/particle.c */

/*
   The velocity of face j+1/2 (10) from the masses M0, M1 and velocities v0, v1 of cells j, j+1:
   the average (9)-(10) between two gas cells; a face between a gas cell and an empty one is a
   free surface that moves with the gas beside it; between two empty cells it is at rest. Written
   as selections between values (no branch), so that the cell loops vectorise (gridkern.c).
*/
static PIC_ALWAYS_INLINE PetscReal PICFaceVelocity(PetscReal M0, PetscReal M1, PetscReal v0, PetscReal v1)
{
  const int       g0 = M0 > 0, g1 = M1 > 0;
  const PetscReal mean = 0.5 * (v0 + v1), one = g0 ? v0 : (g1 ? v1 : 0.0);
  return (g0 & g1) ? mean : one;
}

/* gridkern.c: the cell loops of a step (euler.c), vectorised, one copy per instruction set of
   the particle pass. state: the cell state from the deposit sums (mode: 1 individual, 2
   stiffened, 4 volume average; returns the empty cells) into the field arrays; pack: the state
   from them, with a stiffened gas's EOS (eos: 2 p and c, 1 c, 0 none, 3 none and c kept); visctime: the standard viscosity and the
   CFL bound; momentum: u^{n+1}; faces: the work and move faces; energy: (7) and the coefficients
   (mode: 1 volume exchange, 2 relax, 4 standard viscosity; fac: 0 factor 1, 1 volume ratio, 2
   dfac; returns the first failed cell, n if none). Arrays at the first owned cell; the loops
   read the cell state from its field arrays pic->kern.fields (f, leading dimension ld = gxm:
   field q of owned cell i at f[q ld + i]), which they write along with the state; visctime
   and energy use the scratch pic->kern.cellscratch (14 gxm). */
typedef struct {
  PetscInt (*state)(PetscInt, const PetscReal *, PetscReal *, PetscInt, const PetscReal *, PetscReal, PetscReal, int, PetscReal *);
  void (*pack)(PetscInt, PetscReal *, PetscInt, PetscReal *, PetscReal, PetscReal, int);
  PetscReal (*visctime)(PetscInt, PetscReal *, PetscReal *, PetscInt, const PetscReal *, PetscReal, PetscReal, PetscReal, PetscReal *);
  void (*momentum)(PetscInt, PetscReal *, PetscInt, PetscReal *, PetscReal);
  void (*faces)(PetscInt, const PetscReal *, PetscInt, PetscReal *, PICCoef *, PetscReal *, PetscBool);
  PetscInt (*energy)(PetscInt, const PetscReal *, PetscInt, const PetscReal *, const PetscReal *, PICCoef *, const PetscReal *, PetscBool *, PetscReal *, const PetscReal *, const PetscReal *, PetscReal, PetscReal, int, int, PetscReal *);
} PICGridKernelTable;
PETSC_INTERN const PICGridKernelTable *PICGridKernels(PIC);

/* pic.c: the grid and its vectors; balance.c: load balancing by repartition of the cells */
PETSC_INTERN PetscErrorCode PICGridCreate(PIC, const PetscInt[]);
PETSC_INTERN PetscErrorCode PICGetSubPrefix(PIC, char[], size_t);
PETSC_INTERN PetscErrorCode PICGridDestroy(PIC);
/* gridcreate.c: the ghost cells of a local array of dof values per cell (state, deposit sums) */
typedef enum {
  PIC_GHOST_INSERT, /* the neighbours' edge cells into the ghost cells */
  PIC_GHOST_ADD,    /* the ghost cells added into the neighbours' edge cells */
  PIC_GHOST_MIN     /* the ghost cells' minimum with the neighbours' edge cells */
} PICGhostMode;
PETSC_INTERN PetscErrorCode PICGhostExchange(PIC, PetscReal *, PetscInt, PICGhostMode);
PETSC_INTERN PetscErrorCode PICVecAliasOwned(Vec, Vec, PetscInt);
PETSC_INTERN PetscErrorCode PICVecUnalias(Vec, Vec, PetscInt);
PETSC_INTERN PetscErrorCode PICRepartition(PIC, const PetscInt[]);
PETSC_INTERN PetscErrorCode PICComputeTotals(PIC, PetscReal *, PetscReal *);
PETSC_INTERN PetscErrorCode PICUpdateCells(PIC);

/* checkpoints and restarts: restart_check.c (the options and the file checked), restart.c (the
   load), checkpoint.c (the write), signals.c (PICSolveBegin/End) */
PETSC_INTERN PetscErrorCode PICRestartSetFromOptions(PIC);
PETSC_INTERN PetscErrorCode PICCheckpointSetFromOptions(PIC, PetscOptionItems *);
PETSC_INTERN PetscErrorCode PICCheckpointCheckWritable(PIC);
PETSC_INTERN PetscErrorCode PICRestartLoad(PIC);
PETSC_INTERN PetscErrorCode PICRestartSetTS(PIC);
PETSC_INTERN PetscErrorCode PICCheckpointWrite(PIC, const char[]);
PETSC_INTERN PetscErrorCode PICSolveBegin(PIC);
PETSC_INTERN PetscErrorCode PICSolveEnd(PIC);
PETSC_INTERN PetscErrorCode PICTestFaultStep(PIC, PetscInt, PetscBool *, PetscInt *);

/* A particle packed for another rank: x m u e [rho] and DMSwarm's 64-bit id in the bits of a
   real; PICPackWidth() reals each */
static inline PetscInt PICPackWidth(PIC pic)
{
  return PICGetParticleMethod(pic)->nfields + 1;
}

static inline void PICParticlePack(const PICFields *f, const PetscInt64 *pid, PetscInt k, PetscReal *b)
{
  const PetscInt w = f->rho ? 6 : 5;
  b[0]             = f->x[k];
  b[1]             = f->m[k];
  b[2]             = f->u[k];
  b[3]             = f->e[k];
  if (f->rho) b[4] = f->rho[k];
  memcpy(&b[w - 1], &pid[k], sizeof(PetscReal));
}

static inline void PICParticleUnpack(const PetscReal *b, PICFields *f, PetscInt64 *pid, PetscInt k)
{
  const PetscInt w = f->rho ? 6 : 5;
  f->x[k]          = b[0];
  f->m[k]          = b[1];
  f->u[k]          = b[2];
  f->e[k]          = b[3];
  if (f->rho) f->rho[k] = b[4];
  memcpy(&pid[k], &b[w - 1], sizeof(PetscReal));
}

/* Particle k of (s, spid) into place o of (d, dpid) */
static inline void PICParticleCopy(const PICFields *s, const PetscInt64 *spid, PetscInt k, PICFields *d, PetscInt64 *dpid, PetscInt o)
{
  d->x[o] = s->x[k];
  d->m[o] = s->m[k];
  d->u[o] = s->u[k];
  d->e[o] = s->e[k];
  if (s->rho) d->rho[o] = s->rho[k];
  dpid[o] = spid[k];
}

/* grid.c: the faces of the grid */
PETSC_INTERN PetscErrorCode PICGridBuildFaces(PIC);
PETSC_INTERN PetscErrorCode PICGridSetFacesInternal(PIC, const PetscReal[]);
PETSC_INTERN PetscErrorCode PICGridSetCoordinates(PIC);
PETSC_INTERN PetscErrorCode PICGridGetFacesVec(PIC, Vec *);
PETSC_INTERN PetscErrorCode PICGridSetFacesFromVec(PIC, Vec);
PETSC_INTERN PetscErrorCode PICGridFreeFaces(PIC);

/* reference.c */
PETSC_INTERN PetscErrorCode PICReferenceCheck(PIC);

/* tspic.c */
#define TSPIC "pic"
PETSC_INTERN PetscErrorCode TSCreate_PIC(TS);
PETSC_INTERN PetscErrorCode PICTSMonitorFrequencySet(TS);
PETSC_INTERN PetscErrorCode PICHelpMute(void);
PETSC_INTERN PetscErrorCode PICHelpUnmute(void);
PETSC_INTERN PetscErrorCode PICPETScOptionsView(PIC);
PETSC_INTERN PetscErrorCode PICCheckOptionsLeft(PIC);
PETSC_INTERN PetscErrorCode PICOptionsNoteName(PIC, const char[]);
PETSC_INTERN PetscBool      PICTSMonitorDue(TS, PetscInt);

/* -- options (helper options) -- */
/* options.c: the object's option name opt with its prefix (for the setters' messages); a choice
   among a PETSc enum list's names, and those names for a message; a registered type by name (its
   setter runs if it changes) */
PETSC_INTERN PetscErrorCode PICGetOptionName(PIC, const char[], char[], size_t);
PETSC_INTERN PetscErrorCode PICOptionsChoice(PetscOptionItems *, const char[], const char[], const char[], const char *const[], PetscInt *);
PETSC_INTERN PetscErrorCode PICEnumNames(const char *const[], char[], size_t);
PETSC_INTERN PetscErrorCode PICOptionsType(PetscOptionItems *, const char[], const char[], const char[], PetscFunctionList, const char[], PetscErrorCode (*)(PIC, const char[]));
/* the parts' set-from-options, called inside PICSetFromOptions()'s one options block */
PETSC_INTERN PetscErrorCode PICSceneSetFromOptions(PIC, PetscOptionItems *);         /* scenes/scenereg.c */
PETSC_INTERN PetscErrorCode PICInterpolationSetFromOptions(PIC, PetscOptionItems *); /* interp/interpreg.c */
PETSC_INTERN PetscErrorCode PICDensityUpdateSetFromOptions(PIC, PetscOptionItems *); /* density/densityreg.c */
PETSC_INTERN PetscErrorCode PICDensityRulesCheckUnused(PIC, const char[]);           /* density/densityreg.c */
PETSC_INTERN PetscErrorCode PICGridSetFromOptions(PIC, PetscOptionItems *);          /* gridcreate.c */
PETSC_INTERN PetscErrorCode PICViscositySetFromOptions(PIC, PetscOptionItems *);     /* viscosity/viscreg.c */
PETSC_INTERN PetscErrorCode PICEOSSetFromOptions(PIC, PetscOptionItems *);           /* eos/eosreg.c */
/* settings.c: setters without a public prototype (their only caller is the options) */
PETSC_INTERN PetscErrorCode PICSetSortThreshold(PIC, PetscReal);
PETSC_INTERN PetscErrorCode PICSetParticleLimits(PIC, PetscInt, PetscInt);
/* -- end options -- */

#endif
