/* Private header of picgas: the PIC object and the kernels' shared data. Not installed. */
#ifndef PICIMPL_H
#define PICIMPL_H

#include <picgas.h>
#include <petsc/private/petscimpl.h>

/* Fields of the cell-state vector (one DMDA, dof = PIC_NF, cell-centred).
   U is the face velocity U_{i+1/2} of (10) on the right face of cell i. */
enum {
  PIC_F_M,   /* cell mass M_i (19) */
  PIC_F_RHO, /* rho_i = M_i/h (8) */
  PIC_F_U,   /* u_i (20) at the start of the step, after the step u_i^{n+1} */
  PIC_F_E,   /* specific internal energy e_i (22) */
  PIC_F_P,   /* pressure: classic p(rho_i, e_i), individual (21) */
  PIC_F_C,   /* sound speed */
  PIC_F_W,   /* artificial viscosity (13)-(15) */
  PIC_F_U1,  /* u_i^{n+1} of (6) */
  PIC_F_FL,  /* velocity of the left face that moves the particles (quadratic interpolation) */
  PIC_F_FR,  /* velocity of the right face that moves the particles */
  PIC_NF
};

/* Deposit accumulators (dof = PIC_NA), summed over the particles of a cell */
enum {
  PIC_A_M,   /* sum m */
  PIC_A_MU,  /* sum m u */
  PIC_A_MU2, /* sum m u^2 */
  PIC_A_ME,  /* sum m e */
  PIC_A_MP,  /* sum m rho_k e_k (individual scheme: (gamma-1) times this is sum m p_k) */
  PIC_A_MC,  /* compensation of the sum m (see PICStateFromAccumulators) */
  PIC_NA
};

/* What the particle pass needs of a cell; face is the right face j+1/2 of cell j */
typedef struct {
  PetscReal face; /* face velocity that moves particles */
  PetscReal u1;   /* new cell velocity */
  PetscReal de;   /* energy increment (17) */
  PetscReal a;    /* normalisation factor (18) */
  PetscReal b;    /* additive energy when all of a cell's particles floored to zero */
  PetscReal rho;  /* exp(-tau div u) (25) */
} PICCoef;

typedef struct {
  char         name[64];
  PICInitialFn initial;
  void        *initialctx;
  PICExactFn   exact;
  void        *exactctx;
  PetscErrorCode (*destroy)(void *);
  void *destroyctx;
  PetscErrorCode (*setfromoptions)(PIC, PetscOptionItems *, void *); /* the scene's own options */
  void *setfromoptionsctx;
} PICScene;

struct _n_PICCheckpointHeader; /* src/checkpoint.h */

/*
   A scheme: what one time step does, as an implementation in the manner of PETSc's TS types
   (src/ts/impls/<type>/): its create routine (registered with PICSchemeRegister()) fills
   pic->scheme.ops and puts its own state in pic->scheme.data. The core asks the scheme through
   these operations only. The particle method (src/schemes/pic/) is the built-in classic and
   individual schemes' (PICSchemeSetParticleMethod()); lagrange (src/schemes/lagrange/) is
   another. NULL means "nothing to do" unless said otherwise.
     setfromoptions  its options, inside PICSetFromOptions()'s options block
     check           at the start of set-up, before the grid: the settings it cannot use
     setup           after the grid exists: the first cell state in pic->state and the CFL bound
                     in pic->dtcfl (required)
     view            its lines of PICView()
     outputsize      adds the bytes and the number of its datasets of the HDF5 output
     viewhdf5        writes its datasets to the open HDF5 output
     trystep         one step of size dt; *ok = PETSC_FALSE (collectively, *bad = a cell) if the
                     step would fail, and then nothing has changed (required)
     finish          completes a successful trystep
     poststep        after step number step is complete: regrids, resampling, load balance
     tocells         brings pic->state up to date for output or access
     totals          total mass and energy, collective (required)
     checkpointprepare  the header's scheme attributes, its datasets' vectors and checksums, the
                     bytes and number of its datasets (NULL: the scheme writes no checkpoints)
     checkpointwrite its datasets into the open checkpoint
     checkpointrelease  frees what checkpointprepare made
     checkpointload  the state of a checkpoint (viewer and header of the file), instead of setup
     destroy         frees pic->scheme.data
*/
typedef struct {
  PetscErrorCode (*setfromoptions)(PIC, PetscOptionItems *);
  PetscErrorCode (*check)(PIC);
  PetscErrorCode (*setup)(PIC);
  PetscErrorCode (*view)(PIC, PetscViewer);
  PetscErrorCode (*outputsize)(PIC, PetscInt64 *, PetscInt *);
  PetscErrorCode (*viewhdf5)(PIC, PetscViewer);
  PetscErrorCode (*trystep)(PIC, PetscReal, PetscBool *, PetscInt *);
  PetscErrorCode (*finish)(PIC, PetscReal);
  PetscErrorCode (*poststep)(PIC, PetscInt);
  PetscErrorCode (*tocells)(PIC);
  PetscErrorCode (*totals)(PIC, PetscReal *, PetscReal *);
  PetscErrorCode (*checkpointprepare)(PIC, struct _n_PICCheckpointHeader *, PetscInt64 *, PetscInt *);
  PetscErrorCode (*checkpointwrite)(PIC, PetscViewer);
  PetscErrorCode (*checkpointrelease)(PIC);
  PetscErrorCode (*checkpointload)(PIC, PetscViewer, const struct _n_PICCheckpointHeader *);
  PetscErrorCode (*destroy)(PIC);
} PICSchemeOps;

typedef struct {
  char         name[64];
  PICSchemeOps ops;
  void        *data; /* the implementation's own */
} PICScheme;

/*
   The particle method's data (pic->scheme.data of a scheme made with
   PICSchemeSetParticleMethod(); a scheme that extends the method puts this struct first in its
   own data). The checkpoint members hold what checkpointprepare made for checkpointwrite.
*/
typedef struct {
  PetscBool individual; /* particles carry their own density (25); cell pressure (21) */
  PetscInt  nfields;    /* particle fields stored and written: x m u e [rho] */
  /* the per-step lists and buffers of the pass (PICParticleStage) and the migration */
  struct {
    PetscInt    *removed, nremovedmax; /* particles that left through an open end */
    PetscInt    *leavers, nleaversmax; /* particles that move to a neighbour rank */
    PetscReal   *sendbuf[2], *recvbuf[2];
    PetscInt     sendmax[2], recvmax[2], nsend[2], nrecv[2];
    PetscMPIInt  nbr[2], nnbr; /* distinct neighbour ranks */
  } mig;
  /* per particle, grown on demand and kept: the velocities of a registered whole-pass kernel,
     the pressures of a registered EOS (the individual scheme's (21)) */
  PetscReal *vbuf, *pbuf;
  PetscInt   nvbuf, npbuf;
  struct {
    Vec  counts, starts;
    char hcounts[32], hstarts[32], hacc[32], hemin[32], hpart[5][32];
  } ck;
} PICParticleMethod;

static inline PICParticleMethod *PICGetParticleMethod(PIC);

/* The equation of state: a stiffened gas p = (gamma - 1) rho e - gamma pinf evaluated inline
   (ideal: pinf = 0), or array routines of a registered EOS */
typedef struct {
  char      name[64];
  PetscBool stiffened;
  PetscReal pinf;
  PICEOSFn  pressure, soundspeed, energy;
  void     *ctx;
  PetscErrorCode (*setfromoptions)(PIC, PetscOptionItems *, void *);
  PetscErrorCode (*view)(PIC, PetscViewer);     /* its line of PICView() */
  PetscErrorCode (*viewhdf5)(PIC, PetscViewer); /* its attributes in the output file, or NULL */
  PetscErrorCode (*destroy)(void *);
} PICEOS;

/* Velocity interpolation: one of the kernels fused into the particle pass, or a registered
   whole-pass routine that fills the particle method's vbuf before the pass */
typedef enum {
  PIC_KERNEL_LINEAR,
  PIC_KERNEL_QUADRATIC,
  PIC_KERNEL_ARRAY
} PICKernelKind;

typedef struct {
  char          name[64];
  PICKernelKind kind;
  PICInterpFn   fn;
  void         *ctx;
  PetscErrorCode (*destroy)(void *);
} PICInterp;

/* Artificial viscosity: the standard (13)-(15), inline, or array routines */
typedef struct {
  char           name[64];
  PetscBool      standard;
  PICViscosityFn fn;
  void          *ctx;
  PetscErrorCode (*destroy)(void *);
} PICVisc;

/* The individual scheme's particle density update: a built-in evaluated inline in the cell
   loop (exp (25), volume), or an array routine of a registered one */
typedef enum {
  PIC_DUPD_EXP,
  PIC_DUPD_VOLUME,
  PIC_DUPD_ARRAY
} PICDensityKind;

typedef struct {
  char               name[64];
  char               description[128]; /* for PICView() */
  PICDensityKind     kind;
  PICDensityUpdateFn fn;
  void              *ctx;
  PetscErrorCode (*destroy)(void *);
} PICDensity;

typedef struct _PICMonitorLink {
  PICMonitorFn fn;
  void        *ctx;
  PetscErrorCode (*destroy)(void **);
} PICMonitorLink;
#define PIC_MAX_MONITORS 16

/* The grid's settings beyond the cell count (grid.c, gridcreate.c): the non-uniform grids, the
   adaptive grid's regrids */
typedef struct {
  PetscReal  stretch;         /* -pic_grid_stretch: h_{c+1}/h_c */
  char       file[PETSC_MAX_PATH_LEN]; /* -pic_grid_faces */
  PetscReal *userfaces;       /* faces given by PICSetGridFaces() or the file */
  PetscInt   nuserfaces;
  PetscInt   interval;        /* -pic_grid_interval: steps between regrids (adaptive) and resampling */
  PetscInt   smooth;          /* -pic_grid_smooth: smoothing passes of the monitor function */
  PetscReal  alpha;           /* -pic_grid_alpha: weight of the gradients in the monitor */
  PetscReal  ratio;           /* -pic_grid_ratio: largest width ratio of neighbour cells */
  PetscReal  minwidth;        /* -pic_grid_min_width: smallest width over the uniform width */
  PetscReal  maxwidth;        /* -pic_grid_max_width: largest width over the uniform width */
  PetscReal  noise;           /* -pic_grid_noise: relative jumps below this over ppc are noise */
  PetscReal  relax;           /* -pic_grid_relax: fraction of the way each face moves per regrid */
  PetscReal *work;            /* scratch of the regrid, 6 (N + 1) */
} PICGridSettings;

/* Per-cell scratch of the step's kernels over the ghosted range, made with the grid
   (gridcreate.c) and remade when the partition changes */
typedef struct {
  /* coefficients of the particle update (local index i - gxs, from -1: the quadratic
     interpolation reaches face xs-3/2, the left face of the ghost cell), one struct per cell so
     that the particle loop follows one pointer */
  PICCoef   *coefmem, *coef; /* coef = coefmem + 1 */
  PetscReal *ufc;   /* face velocity U of (10), face j+1/2 at index j - gxs */
  PetscReal *cs;    /* sum m max(e + de, 0) of flagged cells */
  PetscBool *cflag; /* cell needs the floor pass */
  /* the plugin paths (array EOS, viscosity and interpolation routines), grown on demand and
     kept: no allocation in a step once the sizes have settled */
  PetscReal *cbuf;        /* cell arrays, PIC_NCBUF of length ncbuf each */
  PetscInt   ncbuf;
  PetscReal *faces;       /* contiguous face velocities for a registered kernel */
  PetscReal *cellscratch; /* 3 gxm: D, w, s of a registered viscosity */
  PetscInt   nfaces;
} PICKernelScratch;

/* The open ends: per step, the work done on the gas through each end and the end face
   velocity; over the run, what came in (mass, energy; negative for what went out) */
typedef struct {
  PetscReal bwork[2], bvel[2];
  PetscReal inmass[2], inmassc[2], inenergy[2], inenergyc[2];
  PetscReal inshift[2]; /* distance of the next inflow particle beyond the end */
} PICEnds;

/* What a run counts and measures (the summary, the output's attributes, the checkpoint) */
typedef struct {
  PetscReal      mass0, energy0; /* the totals at the start */
  PetscLogDouble wall0, wall;
  PetscInt64     particlesteps;
  PetscInt       nfloor, nretry, nempty;
  PetscInt64     nsrcruns, ndstruns; /* source-cell and destination-run changes of the particle pass */
  PetscInt       nsort;              /* local re-sorts of the particles (PICParticlesSort()) */
  PetscInt       nbalance;           /* repartitions done */
  PetscInt       nregrid;            /* regrids done */
  PetscInt64     nsplit, nmerge;     /* particles split and merges done (over all ranks) */
} PICDiagnostics;

/* Checkpoints (checkpoint.c, signals.c) */
typedef struct {
  char      file[PETSC_MAX_PATH_LEN]; /* -pic_checkpoint_file */
  PetscBool requested;                /* a -pic_checkpoint_* option was given */
  PetscInt  interval;                 /* -pic_checkpoint_interval (steps), 0: off */
  PetscReal time, next;               /* -pic_checkpoint_time (simulated time), 0: off; next multiple */
  PetscInt  count;                    /* checkpoints written by this process */
} PICCheckpointSettings;

/* A restart (restart.c) */
typedef struct {
  char     file[PETSC_MAX_PATH_LEN]; /* -pic_restart */
  PetscInt step;                     /* step of the checkpoint restarted from, -1: none */
  struct {
    PetscReal time, dt;
    PetscInt  step, reject;
  } ts;                 /* the TS state of the checkpoint restarted from */
  char notice[1024];    /* the settings a restart changed (allowed ones), said once */
} PICRestartState;

/* Signals (signals.c) */
typedef struct {
  PetscBool catchsignals;             /* -pic_catch_signals */
  int       signalled;                /* the signal that stopped the run, 0: none */
  PetscErrorCode (*userpoststep)(TS); /* a post-step set on the TS before PICSolve() */
} PICSignalState;

/* The hidden test hooks (-pic_test_*) that inject faults */
typedef struct {
  struct {
    PetscInt  step, rank, retries, kind, killck; /* -pic_test_fault_* */
    PetscReal sleep;                             /* -pic_test_sleep: seconds after each step */
  } fault;
  struct {
    PetscInt write;               /* -pic_test_raise_in_write: 1 output, 2 checkpoint, 3 both, 0 off */
    PetscInt count;               /* -pic_test_raise_in_write_count K: only in the K-th checkpoint write */
    PetscInt retry;               /* -pic_test_raise_in_retry K: in the K-th retry of the run */
    PetscInt rank;                /* -pic_test_raise_rank R: only rank R raises (-1: every rank) */
    int      sig;                 /* -pic_test_raise_signal INT|TERM|HUP */
    PetscInt ncheckpoint, nretry; /* checkpoint writes and retries seen by the hooks so far */
  } raise;
  PetscBool nospacecheck; /* -pic_test_no_space_check: no size check before a write */
} PICTestHooks;

struct _p_PIC {
  PETSCHEADER(int);
  /* settings */
  PICScene        scene;
  PICScheme       scheme;
  PICEOS          eos;
  PICInterp       interp;
  PICVisc         visc;
  PICMoveVelocity move;
  PICDensity      dupd;    /* the individual scheme's density update (src/density/) */
  PetscInt        ppc, cells;
  PetscReal       cfl, nu, mu, gamma;
  PetscReal       xmin, xmax, tfinal;
  PICBCType       bc[2];        /* left, right */
  PetscReal       inflow[2][3]; /* rho, u, p entering at the left and right end */
  PetscReal       inflowe[2], inflowc[2]; /* their specific internal energy and sound speed (set-up) */
  char            output[PETSC_MAX_PATH_LEN];
  char            reference[PETSC_MAX_PATH_LEN]; /* "exact", "none" or a picgas HDF5 file */
  PetscBool       refdefault;                    /* reference chosen by default, not by the user */
  PetscReal       reftime;                       /* the time of a reference file */
  char            status[1024];                  /* "complete", or why the run stopped */
  PetscBool       setfromoptionscalled;
  PetscInt        ppcmin, ppcmax;  /* -pic_ppc_min, -pic_ppc_max: split below, merge above (0: off) */
  PetscReal       sortthreshold;   /* -pic_sort_threshold */
  struct {
    PetscInt  interval;  /* -pic_balance_interval: steps between balance checks, 0: off */
    PetscReal threshold; /* -pic_balance_threshold: max/mean particles per rank that triggers */
  } bal;

  /* grid */
  DM        da, da1;       /* cell state (dof PIC_NF); one field (for output) */
  DM        daacc;         /* deposit accumulators (dof PIC_NA) */
  DM        damin;         /* minimum particle energy per cell (dof 1) */
  Vec       state, lstate; /* global and ghosted local cell state */
  Vec       acc, lacc;     /* global and local accumulators */
  Vec       emin, lemin;
  PetscReal h;                /* the uniform grid's width; (xmax - xmin)/cells on any grid */
  PetscInt  xs, xm, gxs, gxm; /* owned and ghosted cell ranges */
  PetscInt *ranges;           /* ownership: rank r owns cells [ranges[r], ranges[r+1]) */

  /* the faces (grid.c), the same on every rank and independent of the partition: cell c is
     [xf[c], xf[c+1]) for c = 0 .. N-1, and c = -2, -1, N, N+1 are the ghost cells beyond the
     ends (mirrored, or wrapped when periodic). On a uniform grid hw[c] = h and hiw[c] = 1/h
     exactly, so the cell loops give the same bits as with h itself. */
  PICGridType     gridtype;
  PetscBool       uniform;          /* equal cells: particles are located by one multiply */
  PetscReal       hinv;             /* 1/h */
  PetscReal      *xfmem, *xf;       /* N + 5 faces, xf = xfmem + 2 */
  PetscReal      *hwmem, *hw, *hiw; /* widths and inverse widths of cells -2 .. N+1 */
  PetscReal      *qw;               /* cells 0 .. N-1: 4 weights each of the quadratic kernel's centre term */
  PICGridSettings grid;

  PICKernelScratch kern;

  /* monitors */
  PICMonitorLink monitor[PIC_MAX_MONITORS];
  PetscInt       nmonitors;
  PetscInt       lastmonitored; /* step last given to the monitors (-1: none) */

  /* particles */
  DM       sw;
  PetscInt nlocal;

  /* time stepping */
  TS        ts;
  PetscReal dtcfl; /* local CFL bound of the current state */

  PICEnds        ends;
  PICDiagnostics diag;
  PetscBool      setupcalled;
  PetscBool      cellsstale; /* pic->state is behind the scheme's own state (PICUpdateCells()) */

  /* reliability: checkpoints, restart, signals, failed steps, test faults */
  PICCheckpointSettings ck;
  PICRestartState       rs;
  PICSignalState            sig;
  PetscBool             stepfailed; /* a step failed for good (collectively) */
  PetscInt              badwhat;    /* what failed in the cell of the failed step (PIC_BAD_*) */
  PICTestHooks          test;
  char                  runid[20];  /* 16 hex digits drawn at set-up: which run wrote a file (attribute run_id) */
  struct {
    PetscReal maxsteps;    /* -pic_max_steps_needed: most steps a run may need (at the current dt) */
    PetscBool maxstepsset; /* -pic_max_steps_needed was given (else 1e4 per cell, at least 1e5) */
    PetscReal dtminfrac;   /* -pic_dt_min_fraction: no step (nor retry) below this times the final time */
    PetscReal hcfl;        /* the CFL bound of the state after the last step (global), < 0: unknown */
    PetscInt  sigwhere;    /* where the signal that stopped the run was seen: 0 after a step, 1 during
                              the periodic checkpoint write after it */
  } bnd; /* run bounds (tspic.c, signals.c) */
};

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
  const char *opt;                          /* the option naming the file, NULL: none */
  char        file[PETSC_MAX_PATH_LEN];     /* the name given */
  char        target[PETSC_MAX_PATH_LEN];   /* the file replaced: symbolic links followed */
  char        tmp[PETSC_MAX_PATH_LEN];      /* the temporary beside it */
  PetscBool   existed;                      /* the target was a regular file before */
  PetscBool   ok, openfailed, reserved;
  PetscViewer viewer;
  PetscInt64  bytes; /* the estimated size of the file, 0: not known */
  int         slot, cause;
  char        why[2048];  /* the cause in words: "no space left on device", ... */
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
PETSC_INTERN PetscErrorCode PICFileReadIntAttribute(MPI_Comm, const char[], const char[], PetscInt *, PetscBool *);
static inline PetscBool PICFileWritable(PICFile *f)
{
  return (PetscBool)(f->ok && f->viewer && !f->openfailed);
}
/* removes the temporaries of the writes in flight of this process (an error path that skips
   PICFileClose(), e.g. before MPI_Abort()); the second one only calls unlink(): for a signal
   handler. Not collective. The first is exported from the library (PETSC_EXTERN, not in
   picgas.h) so that the program (src/cli/main.c) can call it. */
PETSC_INTERN void           PICRemoveTemporaryFilesSignalSafe(void);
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
/* -- end files -- */
/* -- run bounds and signals (tspic.c, signals.c): prototypes -- */
#define PIC_STEPS_PER_CELL 1e4 /* the default bound on the steps a run may need, per cell */
#define PIC_STEPS_MIN      1e5 /* ... and at least this many */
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
PETSC_INTERN PetscErrorCode PICOptionsInt(PetscOptionItems *, const char[], const char[], const char[], PetscInt *, PetscInt64, PetscInt64, const char[]);
PETSC_INTERN PetscErrorCode PICOptionsReal(PetscOptionItems *, const char[], const char[], const char[], PetscReal *, PetscBool *, const char[]);
PETSC_INTERN PetscErrorCode PICOptionsRealArray(PetscOptionItems *, const char[], const char[], const char[], PetscReal[], PetscInt, PetscBool *, const char[]);
PETSC_INTERN PetscErrorCode PICOptionsString(PetscOptionItems *, const char[], const char[], const char[], const char[], char[], size_t, PetscBool *, const char[]);
PETSC_INTERN PetscErrorCode PICOptionsPath(PetscOptionItems *, const char[], const char[], const char[], const char[], char[], size_t, PetscBool *, const char[]);
PETSC_INTERN PetscErrorCode PICCheckMemory(PIC, PetscInt);
/* -- end option checks -- */

PETSC_INTERN PetscLogEvent PIC_Checkpoint, PIC_Restart;
PETSC_INTERN PetscLogEvent PIC_Regrid, PIC_Resample;
PETSC_INTERN PetscLogEvent PIC_Deposit, PIC_Euler, PIC_Particles, PIC_Migrate, PIC_Output, PIC_Setup, PIC_Sort, PIC_Balance, PIC_Wait;
PETSC_INTERN PetscLogStage PIC_StageSolve, PIC_StageDeposit, PIC_StageEuler, PIC_StageParticles, PIC_StageMigrate, PIC_StageWait, PIC_StageBalance, PIC_StageRegrid, PIC_StageOutput;
PETSC_INTERN PetscFunctionList PICSceneList, PICSchemeList, PICEOSList, PICInterpList, PICViscosityList, PICDensityUpdateList;
PETSC_INTERN PetscBool         PICSceneRegisterAllCalled, PICSchemeRegisterAllCalled, PICEOSRegisterAllCalled, PICInterpRegisterAllCalled, PICViscosityRegisterAllCalled, PICDensityUpdateRegisterAllCalled;
PETSC_INTERN PetscErrorCode    PICSceneRegisterAll(void);
PETSC_INTERN PetscErrorCode    PICSchemeRegisterAll(void);
PETSC_INTERN PetscErrorCode    PICEOSRegisterAll(void);
PETSC_INTERN PetscErrorCode    PICInterpolationRegisterAll(void);
PETSC_INTERN PetscErrorCode    PICViscosityRegisterAll(void);
PETSC_INTERN PetscErrorCode    PICDensityUpdateRegisterAll(void);
/* finds name in list, or fails naming the option and listing the registered names */
PETSC_INTERN PetscErrorCode    PICFunctionListFindOrError(PIC, PetscFunctionList, const char[], const char[], const char[], void (**)(void));

/* equations of state (src/eos/) */
PETSC_INTERN PetscErrorCode PICEOSReset(PIC);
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

/* ---- the particle method (src/schemes/pic/) ---- */
static inline PICParticleMethod *PICGetParticleMethod(PIC pic)
{
  return (PICParticleMethod *)pic->scheme.data;
}

/* the particle method's migration lists and buffers */
#define PICMig(pic) (&PICGetParticleMethod(pic)->mig)

/* Neumaier's compensated sum: the totals are then independent of the particle order (and of
   the rank count) to the last bit in practice, so "mass is conserved exactly" is checkable. */
static inline void PICNeumaierAdd(PetscReal *s, PetscReal *c, PetscReal v)
{
  const PetscReal t = *s + v;
  if (PetscAbsReal(*s) >= PetscAbsReal(v)) *c += (*s - t) + v;
  else *c += (v - t) + *s;
  *s = t;
}

/* Spare room of the swarm beyond its particles: DMSwarm zeroes all of it on every change of the
   local size, so it is kept to a few cells' worth of particles (it was a tenth of the particles,
   zeroed twice per step: about 10 % of the particle pass's memory traffic) */
static inline PetscInt PICSwarmBuffer(PIC pic)
{
  return PetscMax(64, 4 * pic->ppc);
}

/* The particle fields of the swarm (rho NULL without the individual scheme) */
typedef struct {
  PetscReal *x, *m, *u, *e, *rho;
} PICFields;
PETSC_INTERN PetscErrorCode PICParticlesGetFields(PIC, PICFields *);
PETSC_INTERN PetscErrorCode PICParticlesRestoreFields(PIC, PICFields *);
/* particle.c: the swarm (no particles yet), the scene's particles */
PETSC_INTERN PetscErrorCode PICParticlesCreateSwarm(PIC);
PETSC_INTERN PetscErrorCode PICParticlesCreate(PIC);
PETSC_INTERN PetscErrorCode PICParticlesTotals(PIC, PetscReal *, PetscReal *);
/* the method's per-step buffers (neighbours, leavers, removed particles), before setup or load */
PETSC_INTERN PetscErrorCode PICParticleMethodBuffers(PIC);
/* pass.c: the deposit from scratch, the ghost sums, the particle pass of a step */
PETSC_INTERN PetscErrorCode PICParticlesDeposit(PIC);
PETSC_INTERN PetscErrorCode PICParticlesReduce(PIC);
PETSC_INTERN PetscErrorCode PICParticleStage(PIC, PetscReal);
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
/* euler.c: the Eulerian stage, the cell state from the deposit */
PETSC_INTERN PetscErrorCode PICStateFromAccumulators(PIC);
PETSC_INTERN PetscErrorCode PICStateGhostUpdate(PIC);
PETSC_INTERN PetscErrorCode PICEulerStage(PIC, PetscReal, PetscBool *, PetscInt *);
/* checkpoint.c: the particles in a checkpoint */
PETSC_INTERN PetscErrorCode PICParticlesCheckpointPrepare(PIC, struct _n_PICCheckpointHeader *, PetscInt64 *, PetscInt *);
PETSC_INTERN PetscErrorCode PICParticlesCheckpointWrite(PIC, PetscViewer);
PETSC_INTERN PetscErrorCode PICParticlesCheckpointRelease(PIC);
PETSC_INTERN PetscErrorCode PICParticlesCheckpointLoad(PIC, PetscViewer, const struct _n_PICCheckpointHeader *);

/* pic.c: the grid and its vectors; balance.c: load balancing by repartition of the cells */
PETSC_INTERN PetscErrorCode PICGridCreate(PIC, const PetscInt[]);
PETSC_INTERN PetscErrorCode PICGetSubPrefix(PIC, char[], size_t);
PETSC_INTERN PetscErrorCode PICGridDestroy(PIC);
PETSC_INTERN PetscErrorCode PICRepartition(PIC, const PetscInt[]);
PETSC_INTERN PetscErrorCode PICBalanceStep(PIC, PetscInt);
PETSC_INTERN PetscErrorCode PICComputeTotals(PIC, PetscReal *, PetscReal *);
PETSC_INTERN PetscErrorCode PICUpdateCells(PIC);

/* checkpoint.c */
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

/* src/schemes/lagrange/: the dof of a checkpoint's /checkpoint/zones (restart.c's file check) */
PETSC_INTERN PetscInt PICLagrangeZoneDof(void);

/* grid.c: the faces of the grid */
PETSC_INTERN PetscErrorCode PICGridBuildFaces(PIC);
PETSC_INTERN PetscErrorCode PICGridSetFacesInternal(PIC, const PetscReal[]);
PETSC_INTERN PetscErrorCode PICGridSetCoordinates(PIC);
PETSC_INTERN PetscErrorCode PICGridGetFacesVec(PIC, Vec *);
PETSC_INTERN PetscErrorCode PICGridSetFacesFromVec(PIC, Vec);
PETSC_INTERN PetscErrorCode PICGridFreeFaces(PIC);
PETSC_INTERN PetscErrorCode PICGridAdaptStep(PIC, PetscInt);

/* reference.c */
PETSC_INTERN PetscErrorCode PICReferenceCheck(PIC);

/* tspic.c */
#define TSPIC "pic"
PETSC_INTERN PetscErrorCode TSCreate_PIC(TS);

/* Kernels specialised by compile-time flags must be inlined into each call site */
#if defined(__GNUC__)
  #define PIC_ALWAYS_INLINE inline __attribute__((always_inline))
#else
  #define PIC_ALWAYS_INLINE inline
#endif

/* Cell of a position on the uniform grid: floor((x - xmin)/h), clamped to the domain */
static inline PetscInt PICCellOf(PetscReal x, PetscReal xmin, PetscReal hinv, PetscInt ncells)
{
  PetscInt c = (PetscInt)((x - xmin) * hinv);
  return c < 0 ? 0 : (c >= ncells ? ncells - 1 : c);
}

/* Cell of a position on the face table xf[0..N]: the c with xf[c] <= x < xf[c+1], clamped to
   the domain. The comparison with the faces themselves is the definition of a cell on a
   non-uniform grid: the particle pass tests the same inequalities, so a particle is in the
   same cell for every part of the code. */
static inline PetscInt PICCellOfFaces(PetscReal x, const PetscReal *xf, PetscInt ncells)
{
  PetscInt lo = 0, hi = ncells - 1;
  while (lo < hi) {
    const PetscInt mid = (lo + hi + 1) / 2;
    if (xf[mid] <= x) lo = mid;
    else hi = mid - 1;
  }
  return lo;
}

/* PICCellOfFaces() with a guess g (the previous particle's cell, or the cell a particle moved
   from): g and its neighbours are tried first, then bisection; the result is the same. */
static inline PetscInt PICCellOfFacesNear(PetscReal x, const PetscReal *xf, PetscInt ncells, PetscInt g)
{
  if (g >= 0 && g < ncells) {
    if (x >= xf[g]) {
      if (g == ncells - 1 || x < xf[g + 1]) return g;
      if (g + 1 == ncells - 1 || x < xf[g + 2]) return g + 1;
    } else {
      if (g == 0) return 0;
      if (x >= xf[g - 1]) return g - 1;
    }
  }
  return PICCellOfFaces(x, xf, ncells);
}

/* Cell of a position on the grid of pic */
static inline PetscInt PICCellOfGrid(PIC pic, PetscReal x)
{
  return pic->uniform ? PICCellOf(x, pic->xmin, pic->hinv, pic->cells) : PICCellOfFaces(x, pic->xf, pic->cells);
}

/* The same with a guess (see PICCellOfFacesNear()) */
static inline PetscInt PICCellOfGridNear(PIC pic, PetscReal x, PetscInt g)
{
  return pic->uniform ? PICCellOf(x, pic->xmin, pic->hinv, pic->cells) : PICCellOfFacesNear(x, pic->xf, pic->cells, g);
}

/* Face c (the left face of cell c, c = -2 .. N+2): on the uniform grid xmin + c h */
static inline PetscReal PICFace(PIC pic, PetscInt c)
{
  return pic->uniform ? pic->xmin + c * pic->h : pic->xf[c];
}

/* The point a fraction t of the way through cell c (c may be a ghost cell): on the uniform
   grid as xmin + (c + t) h, the formula of the uniform code */
static inline PetscReal PICCellPoint(PIC pic, PetscInt c, PetscReal t)
{
  return pic->uniform ? pic->xmin + (c + t) * pic->h : pic->xf[c] + t * pic->hw[c];
}

#endif
