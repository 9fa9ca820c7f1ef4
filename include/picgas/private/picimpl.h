/*
   picgas's implementation header, installed as <picgas/private/picimpl.h> as PETSc installs
   its petsc/private/tsimpl.h and the others: the PIC object, the operations of a scheme and
   the data of the particle method, the cell and particle layouts, the inline helpers of the
   kernels, and the pieces a particle scheme is built from. A plug-in built out of the tree
   (examples/plugin-scheme/) includes it; the public API is <picgas.h> alone. What is here may
   change between versions of picgas, as PETSc's private headers do. Self-contained: it
   compiles on its own in a plug-in.
*/
#ifndef PICGAS_PRIVATE_PICIMPL_H
#define PICGAS_PRIVATE_PICIMPL_H

#include <picgas.h>
#include <math.h>
#include <petsc/private/petscimpl.h>

/* Fields of the cell-state vector (one DMDA, dof = PIC_NF, cell-centred).
   U is the face velocity U_{i+1/2} of (10) on the right face of cell i. */
enum {
  PIC_F_M,   /* cell mass M_i (19) */
  PIC_F_RHO, /* rho_i = M_i/h (8) */
  PIC_F_U,   /* u_i (20) at the start of the step, after the step u_i^{n+1} */
  PIC_F_E,   /* specific internal energy e_i (22) */
  PIC_F_P,   /* pressure: classic p(rho_i, e_i), individual an average of the particles' (21) */
  PIC_F_C,   /* sound speed */
  PIC_F_W,   /* artificial viscosity (13)-(15) */
  PIC_F_U1,  /* u_i^{n+1} of (6) */
  PIC_F_FL,  /* velocity of the left face that moves the particles (quadratic interpolation) */
  PIC_F_FR,  /* velocity of the right face that moves the particles */
  PIC_NF
};
#define PIC_NKF  (PIC_F_U1 + 1) /* the fields M ... U1 that the cell loops keep in field arrays too */
#define PIC_K_ME (PIC_NKF)      /* and two of the deposit's sums, PIC_A_ME and PIC_A_MP */
#define PIC_K_MP (PIC_NKF + 1)
#define PIC_NK   (PIC_NKF + 2)

/* Deposit accumulators (dof = PIC_NA), summed over the particles of a cell */
enum {
  PIC_A_M,   /* sum m */
  PIC_A_MU,  /* sum m u */
  PIC_A_MU2, /* sum m u^2 */
  PIC_A_ME,  /* sum m e */
  PIC_A_MP,  /* individual scheme: sum m rho_k e_k ((gamma-1) times this is sum m p_k) for a
                stiffened gas, sum m p_k for another EOS; sum m_k/rho_k, the particles' volume,
                with -pic_pressure_average volume */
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
  PetscReal dev;  /* -pic_energy_exchange volume, relax: the particle's increment times rho_k */
  PetscReal keep; /* -pic_energy_exchange volume, relax: the factor of the particle's own energy,
                     1 - theta_i (1 but where relax relaxes) */
} PICCoef;

typedef struct {
  char               name[64];
  PICInitialFn       initial;
  void              *initialctx;
  PICMaterialFn      material; /* the material at each position (several materials), or NULL */
  void              *materialctx;
  PICExactMaterialFn exactmaterial; /* the material of the exact solution at (x, t), or NULL */
  void              *exactmaterialctx;
  PICExactFn         exact;
  void              *exactctx;
  PetscErrorCode (*destroy)(void *);
  void *destroyctx;
  PetscErrorCode (*setfromoptions)(PIC, PetscOptionItems *, void *); /* the scene's own options */
  void *setfromoptionsctx;
} PICScene;

/* The root attributes of a checkpoint (the table of names is src/checkpoint.c's
   PICCheckpointAttributesOf()): what the scheme's checkpoint operations read and, in
   checkpointprepare, fill. particles_scheme, individual, particles (written by
   PICParticlesCheckpointPrepare()) and lagxl, lagvl (by lagrange's) are the built-in schemes'
   attributes, kept in every checkpoint so that the format stays one list of attributes. */
typedef struct _n_PICCheckpointHeader {
  char      scene[64], scheme[64], interp[64], move[32], bcl[32], bcr[32], eos[64];
  char      dupd[64], pavg[32], exch[32]; /* format 4 on: the individual scheme's rules ("": not recorded) */
  PetscInt  version, cells, ppc, ranks, step, reject, retries, particles_scheme, individual, gridtype, regrids;
  long      particles, psteps, floors, splits, merges;
  PetscReal gamma, cfl, nu, mu, xmin, xmax, inflow[2][3];
  PetscReal time, dt, tmax, mass0, energy0, inm[2][2], ine[2][2], inshift[2], wall, lagxl, lagvl, pinf;
} PICCheckpointHeader;

/* A checkpoint file being checked before a restart, on rank 0 (src/restart_check.c): what a
   scheme's checkpointcheck operation gives to PICCheckpointCheckDataset() and the others */
typedef struct _n_PICCheckpointFile *PICCheckpointFile;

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
     materialtotals  each material's mass and energy on this rank (PICGetMaterialTotals()), as
                     compensated sums added to loc[4 m] + loc[4 m + 1] (mass) and loc[4 m + 2] +
                     loc[4 m + 3] (energy), not collective; NULL: the materials are the
                     particles' (the top byte of their pid), or the scheme has none
     volumes         the geometric consistency of the particles' own volumes m_k/rho_k, collective
                     (PICGetParticleVolumes()); NULL: the scheme has no particle densities
     checkpointprepare  the header's scheme attributes, its datasets' vectors and checksums, the
                     bytes and number of its datasets (NULL: the scheme writes no checkpoints)
     checkpointwrite its datasets into the open checkpoint
     checkpointrelease  frees what checkpointprepare made
     checkpointcheck the scheme's datasets of a restart's checkpoint, before anything is loaded:
                     on rank 0 alone (no communication), once the file's format, attributes and
                     faces are checked and the settings found to be this run's (the scheme's
                     name too), with the file's header; each dataset checked with
                     PICCheckpointCheckDataset() (size, checksum, values in range), its own
                     rules reported with PICCheckpointFileDamaged(). It returns 0 also for a
                     damaged file: the first problem found is the error of the restart, on every
                     rank. NULL: no check of the scheme's datasets beyond the load's own.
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
  PetscErrorCode (*volumes)(PIC, PetscReal *, PetscReal *, PetscReal *, PetscReal *);
  PetscErrorCode (*checkpointprepare)(PIC, struct _n_PICCheckpointHeader *, PetscInt64 *, PetscInt *);
  PetscErrorCode (*checkpointwrite)(PIC, PetscViewer);
  PetscErrorCode (*checkpointrelease)(PIC);
  PetscErrorCode (*checkpointcheck)(PIC, PICCheckpointFile, const struct _n_PICCheckpointHeader *);
  PetscErrorCode (*checkpointload)(PIC, PetscViewer, const struct _n_PICCheckpointHeader *);
  PetscErrorCode (*destroy)(PIC);
  PetscErrorCode (*materialtotals)(PIC, PetscReal *); /* last: the plug-ins built before it keep their layout */
} PICSchemeOps;

typedef struct {
  char         name[64];
  PICSchemeOps ops;
  void        *data; /* the implementation's own */
} PICScheme;

/* How PICCheckpointCheckDataset() checks the values of a dataset */
typedef enum {
  PIC_CHECKPOINT_RANGE_NONE,     /* not looked at: its size and checksum only */
  PIC_CHECKPOINT_RANGE_CLOSED,   /* lo <= v <= hi (a NaN is out of range) */
  PIC_CHECKPOINT_RANGE_OPEN_LOW, /* lo < v <= hi */
  PIC_CHECKPOINT_RANGE_WHOLE     /* lo <= v <= hi and v a whole number (counts, ids) */
} PICCheckpointRange;

/*@
   PICCheckpointCheckDataset - checks one dataset of a checkpoint before a restart: there, a
   1D or 2D array of doubles of its own (not a link), of n values, whose values match the
   checksum written with it, each in the range asked for: for a scheme's checkpointcheck
   operation

   Not Collective (rank 0, in the checkpointcheck operation)

   Input Parameters:
+  f - the checkpoint file being checked
.  name - the dataset's path, such as "/checkpoint/zones"
.  n - the number of values it must have
.  range - PIC_CHECKPOINT_RANGE_NONE, _CLOSED (lo <= v <= hi), _OPEN_LOW (lo < v <= hi) or
           _WHOLE (lo <= v <= hi, a whole number)
.  lo - the lower bound (-PETSC_MAX_REAL: none, but a NaN or an infinity is still refused)
-  hi - the upper bound

   Output Parameter:
.  keep - the n values (NULL: not kept), for checks of the scheme's own

   Notes:
   The first problem found (of this dataset or an earlier one) is the file's: the routine does
   nothing once there is one, and a problem is not an error code. PICCheckpointFileIsDamaged()
   tells whether there is one. HDF5 is not needed by the caller.

   Level: developer

.seealso: PICCheckpointFileDamaged(), PICCheckpointFileIsDamaged(), PICSchemeOps
@*/
PETSC_EXTERN PetscErrorCode PICCheckpointCheckDataset(PICCheckpointFile, const char[], PetscInt64, PICCheckpointRange, PetscReal, PetscReal, PetscReal[]);

/*@C
   PICCheckpointFileDamaged - reports a problem of a checkpoint found by a scheme's own rules
   (values that do not fit together): the restart stops with "-pic_restart 'FILE' is damaged: "
   and the message

   Not Collective (rank 0, in the checkpointcheck operation)

   Input Parameters:
+  f - the checkpoint file being checked
-  format - the message, printf() style, and its arguments

   Notes:
   Nothing happens if the file has a problem already (the first one is reported).

   Level: developer

.seealso: PICCheckpointCheckDataset(), PICCheckpointFileIsDamaged()
@*/
PETSC_EXTERN PetscErrorCode PICCheckpointFileDamaged(PICCheckpointFile, const char[], ...) PETSC_ATTRIBUTE_FORMAT(2, 3);

/*@C
   PICCheckpointFileHasDataset - whether the checkpoint has a dataset (or any object) at a path:
   for the datasets a checkpoint holds only with some settings (the particle ids of
   -pic_particle_ids) or from some version on

   Not Collective (rank 0, in the checkpointcheck operation)

   Input Parameters:
+  f - the checkpoint file being checked
-  name - the path, such as "/particles/id"

   Output Parameter:
.  has - PETSC_TRUE if the path exists

   Level: developer

.seealso: PICCheckpointCheckDataset()
@*/
PETSC_EXTERN PetscErrorCode PICCheckpointFileHasDataset(PICCheckpointFile, const char[], PetscBool *);

/*@
   PICCheckpointFileIsDamaged - whether a problem of the checkpoint was found so far

   Not Collective (rank 0, in the checkpointcheck operation)

   Input Parameter:
.  f - the checkpoint file being checked

   Output Parameter:
.  damaged - PETSC_TRUE once a problem was found (the values kept since are not to be used)

   Level: developer

.seealso: PICCheckpointCheckDataset(), PICCheckpointFileDamaged()
@*/
PETSC_EXTERN PetscErrorCode PICCheckpointFileIsDamaged(PICCheckpointFile, PetscBool *);

/*
   The particle method's data: pic->scheme.data of a particle scheme, made by
   PICParticleMethodCreate() (PICSchemeSetParticleMethod() for the built-ins). A scheme that
   extends the method puts this struct first in its own data, so that PICGetParticleMethod()
   and the pieces find it. The checkpoint members hold what checkpointprepare made for
   checkpointwrite.
*/
typedef struct {
  PetscBool individual; /* particles carry their own density; cell pressure from theirs */
  PetscInt  nfields;    /* particle fields stored and written: x m u e [rho] */
  /* the per-step lists and buffers of the pass (PICParticleStage) and the migration */
  struct {
    PetscInt   *removed, nremovedmax; /* particles that left through an open end */
    PetscInt   *leavers, nleaversmax; /* particles that move to a neighbour rank */
    PetscReal  *sendbuf[2], *recvbuf[2];
    PetscInt    sendmax[2], recvmax[2], nsend[2], nrecv[2];
    PetscMPIInt nbr[2], nnbr; /* distinct neighbour ranks */
  } mig;
  /* per particle, grown on demand and kept: the velocities of a registered whole-pass kernel,
     the pressures of a registered EOS (the individual scheme's (21)) */
  PetscReal *vbuf, *pbuf;
  PetscInt   nvbuf, npbuf;
  PetscReal *dvbuf;  /* the derivatives of vbuf's velocities (-pic_density_update jacobian), nvbuf */
  PetscBool  vready; /* vbuf (and dvbuf) hold this step's values, made by PICEulerStage() */
  /* a velocity blend of the pass (a FLIP/PIC plug-in, examples/plugin-scheme/): with
     velocityblend the pass sets u_k <- u1_i + alpha_i (u_k - u_i) instead of u_k <- u1_i (PIC),
     from blend[2 l] = alpha_i and blend[2 l + 1] = u_i of each owned cell i (l = i - gxs). The
     scheme fills blend (nblend reals, PetscMalloc()ed, freed with the method's data) and the
     energy correction of the normalisation (18) after PICEulerStage(). */
  PetscBool  velocityblend;
  PetscReal *blend;
  PetscInt   nblend;
  struct {
    Vec  counts, starts, idcounters;
    char hcounts[32], hstarts[32], hacc[32], hemin[32], hpart[5][32], hid[32], hidcounters[32], hmat[32];
  } ck;
  /* the particles' lasting ids (DMSwarm's pid field, written with -pic_particle_ids; the id
     spaces are src/picimpl.h's PIC_ID_*): next, the next main id, the same on every rank; inflow,
     the ids given so far at the left and right end, counted by the rank of that end */
  struct {
    PetscInt64 next, inflow[2];
  } ids;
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

/* Several materials (src/materials.c): their names and stiffened-gas EOS (the ideal gas:
   pinf = 0). n = 0: one gas, the object's eos and gamma (no material anywhere). A particle's
   material is the top byte of its DMSwarm pid (PICParticleMaterial()), so that every path that
   moves a particle carries it without a field of its own; the low PIC_ID_BITS bits are its id. */
#define PIC_MATERIAL_SHIFT 56
#define PIC_ID_BITS        53
#define PIC_ID_MASK        ((((PetscInt64)1) << PIC_ID_BITS) - 1)
/* -pic_materials_strain: how a mixed cell's volume change is shared by its materials (individual densities) */
typedef enum {
  PIC_STRAIN_UNIFORM,
  PIC_STRAIN_BULK
} PICMaterialsStrain;
PETSC_EXTERN const char *const PICMaterialsStrainTypes[];

typedef struct {
  PetscInt  n;
  char      name[PIC_MAX_MATERIALS][32];
  char      eos[PIC_MAX_MATERIALS][64];
  PetscReal gamma[PIC_MAX_MATERIALS], pinf[PIC_MAX_MATERIALS];
  /* during a scene's initial-state call: the materials of its n points (PICEOSComputeEnergy()) */
  const PetscInt *point;
  PetscInt        npoint;
  /* per owned cell and material (PICMaterialsCellState()): M, sum m e, V = sum m/rho (particle
     densities), sum m rho e; then the mass and volume fractions */
  PetscReal         *sums, *frac;
  PetscInt           nsums;
  PetscReal          mass0[PIC_MAX_MATERIALS];      /* each material's mass at the start of the run */
  PetscBool          relax;                         /* -pic_materials_relax: mixed cells to one pressure (individual) */
  PetscInt           inflow[2];                     /* the material entering at each open end (the scene's there) */
  PetscReal          inmass[2 * PIC_MAX_MATERIALS]; /* this rank's mass in (+) and out (-) through the open ends, compensated */
  PICMaterialsStrain strain;                        /* -pic_materials_strain: a mixed cell's volume change shared alike or by compressibility */
  PetscBool          stepped;                       /* a particle step since the last cell state (the partition acts once per step) */
} PICMaterials;

/* The material of a particle from its DMSwarm pid */
static inline PetscInt PICParticleMaterial(PetscInt64 pid)
{
  return (PetscInt)((pid >> PIC_MATERIAL_SHIFT) & 0xff);
}

/* The id of a particle from its DMSwarm pid */
static inline PetscInt64 PICParticleId(PetscInt64 pid)
{
  return pid & PIC_ID_MASK;
}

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
  PICInterpFn   dfn; /* the registered kernel's derivative dv/dx, or NULL (PICInterpolationSetDerivative()) */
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
   loop (exp (25), volume), per particle in the pass (jacobian, but in the cell loop for linear
   interpolation), or an array routine of a registered one */
typedef enum {
  PIC_DUPD_EXP,
  PIC_DUPD_VOLUME,
  PIC_DUPD_ARRAY,
  PIC_DUPD_JACOBIAN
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
  PetscReal  stretch;                  /* -pic_grid_stretch: h_{c+1}/h_c */
  char       file[PETSC_MAX_PATH_LEN]; /* -pic_grid_faces */
  PetscReal *userfaces;                /* faces given by PICSetGridFaces() or the file */
  PetscInt   nuserfaces;
  PetscInt   interval; /* -pic_grid_interval: steps between regrids (adaptive) and resampling */
  PetscInt   smooth;   /* -pic_grid_smooth: smoothing passes of the monitor function */
  PetscReal  alpha;    /* -pic_grid_alpha: weight of the gradients in the monitor */
  PetscReal  ratio;    /* -pic_grid_ratio: largest width ratio of neighbour cells */
  PetscReal  minwidth; /* -pic_grid_min_width: smallest width over the uniform width */
  PetscReal  maxwidth; /* -pic_grid_max_width: largest width over the uniform width */
  PetscReal  noise;    /* -pic_grid_noise: relative jumps below this over ppc are noise */
  PetscReal  relax;    /* -pic_grid_relax: fraction of the way each face moves per regrid */
  PetscReal *work;     /* scratch of the regrid, 6 (N + 1) */
} PICGridSettings;

/* Per-cell scratch of the step's kernels over the ghosted range, made with the grid
   (gridcreate.c) and remade when the partition changes */
typedef struct {
  /* coefficients of the particle update (local index i - gxs, from -1: the quadratic
     interpolation reaches face xs-3/2, the left face of the ghost cell), one struct per cell so
     that the particle loop follows one pointer */
  PICCoef   *coefmem, *coef; /* coef = coefmem + 1 */
  PetscReal *ufc;            /* face velocity U of (10), face j+1/2 at index j - gxs */
  PetscReal *cs;             /* sum m max(e + de, 0) of flagged cells */
  PetscBool *cflag;          /* cell needs the floor pass */
  /* the plugin paths (array EOS, viscosity and interpolation routines), grown on demand and
     kept: no allocation in a step once the sizes have settled */
  PetscReal *cbuf; /* cell arrays, PIC_NCBUF of length ncbuf each */
  PetscInt   ncbuf;
  PetscReal *faces;       /* contiguous face velocities for a registered kernel */
  PetscReal *cellscratch; /* 14 gxm: D, w, s of a registered viscosity; the density factors; the cell loops' bounds, move faces and deposit sums (gridkern.c) */
  PetscReal *fields;      /* PIC_NK gxm: the fields M ... u_new of the local cell state and the deposit's sums m e and MP, one array each (field q of local cell l at q gxm + l), which the cell loops read (gridkern.c) */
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
  } ts;              /* the TS state of the checkpoint restarted from */
  char notice[1024]; /* the settings a restart changed (allowed ones), said once */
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

/* the time series of a run (src/series.c), opaque here */
typedef struct _n_PICSeries *PICSeries;
/* the history of a run (src/history.c), opaque here */
typedef struct _n_PICHistory *PICHistory;

struct _p_PIC {
  PETSCHEADER(int);
  /* settings */
  PICScene           scene;
  PICScheme          scheme;
  PICEOS             eos;
  PICMaterials       mat; /* several materials (mat.n >= 2), or one gas (mat.n = 0) */
  PICInterp          interp;
  PICVisc            visc;
  PICMoveVelocity    move;
  PICDensity         dupd;                      /* the individual scheme's density update (src/density/) */
  PICPressureAverage pavg;                      /* the individual scheme's cell pressure from its particles' (21) */
  PICEnergyExchange  exch;                      /* the individual scheme's share of the cell's energy increment (17) */
  PetscBool          dupdset, pavgset, exchset; /* chosen by the user (else defaults that adapt: set-up, restart) */
  PetscInt           ppc, cells;
  PetscReal          cfl, nu, mu, gamma;
  PetscReal          xmin, xmax, tfinal;
  PICBCType          bc[2];                  /* left, right */
  PetscReal          inflow[2][3];           /* rho, u, p entering at the left and right end */
  PetscReal          inflowe[2], inflowc[2]; /* their specific internal energy and sound speed (set-up) */
  char               output[PETSC_MAX_PATH_LEN];
  PICSeries          series;                        /* -pic_output_series (src/series.c); NULL: none */
  PICHistory         history;                       /* -pic_history, -pic_history_csv (src/history.c); NULL: none */
  char               reference[PETSC_MAX_PATH_LEN]; /* "exact", "none" or a picgas HDF5 file */
  PetscBool          refdefault;                    /* reference chosen by default, not by the user */
  PetscReal          reftime;                       /* the time of a reference file */
  char               status[1024];                  /* "complete", or why the run stopped */
  PetscBool          setfromoptionscalled;
  PetscInt           ppcmin, ppcmax; /* -pic_ppc_min, -pic_ppc_max: split below, merge above (0: off) */
  PetscReal          sortthreshold;  /* -pic_sort_threshold */
  PetscBool          particleids;    /* -pic_particle_ids: the particles' ids in the outputs and checkpoints */
  struct {
    PetscInt  interval;  /* -pic_balance_interval: steps between balance checks, 0: off */
    PetscReal threshold; /* -pic_balance_threshold: max/mean particles per rank that triggers */
  } bal;

  /* grid */
  DM          da, da1;       /* cell state (dof PIC_NF); one field (for output) */
  DM          daacc;         /* deposit accumulators (dof PIC_NA) */
  DM          damin;         /* minimum particle energy per cell (dof 1) */
  Vec         state, lstate; /* global and ghosted local cell state */
  Vec         acc, lacc;     /* global and local accumulators */
  Vec         emin, lemin;
  PetscReal   h;                /* the uniform grid's width; (xmax - xmin)/cells on any grid */
  PetscInt    xs, xm, gxs, gxm; /* owned and ghosted cell ranges */
  PetscInt   *ranges;           /* ownership: rank r owns cells [ranges[r], ranges[r+1]) */
  PetscMPIInt gnbr[2];          /* the ranks of the cells left and right of the owned ones (MPI_PROC_NULL: an end) */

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
  PetscBool      checkoptions; /* -pic_check_options: refuse options that reach nothing (PICSetUp()) */
  char         **knownopts;    /* the names the options readers were asked for, for "did you mean" */
  PetscInt       nknownopts, maxknownopts;
  PetscBool      cellsstale; /* pic->state is behind the scheme's own state (PICUpdateCells()) */

  /* reliability: checkpoints, restart, signals, failed steps, test faults */
  PICCheckpointSettings ck;
  PICRestartState       rs;
  PICSignalState        sig;
  PetscBool             stepfailed; /* a step failed for good (collectively) */
  PetscInt              badwhat;    /* what failed in the cell of the failed step (PIC_BAD_*) */
  PICTestHooks          test;
  char                  runid[20]; /* 16 hex digits drawn at set-up: which run wrote a file (attribute run_id) */
  struct {
    PetscReal maxsteps;    /* -pic_max_steps_needed: most steps a run may need (at the current dt) */
    PetscBool maxstepsset; /* -pic_max_steps_needed was given (else 1e4 per cell, at least 1e5) */
    PetscReal dtminfrac;   /* -pic_dt_min_fraction: no step (nor retry) below this times the final time */
    PetscReal hcfl;        /* the CFL bound of the state after the last step (global), < 0: unknown */
    PetscInt  sigwhere;    /* where the signal that stopped the run was seen: 0 after a step, 1 during
                              the periodic checkpoint write after it */
  } bnd;                   /* run bounds (tspic.c, signals.c) */
};

/* Kernels specialised by compile-time flags must be inlined into each call site */
#if defined(__GNUC__)
  #define PIC_ALWAYS_INLINE inline __attribute__((always_inline))
#else
  #define PIC_ALWAYS_INLINE inline
#endif

/* Not infinite and not NaN: PETSc 3.18's PetscIsInfOrNanReal() calls two library functions (they
   must survive -ffast-math in PETSc's own build), a call per test in the cell loops; picgas is
   built without -ffinite-math-only, so C99's isfinite() is exact and inline */
static inline PetscBool PICIsFinite(PetscReal v)
{
  return isfinite(v) ? PETSC_TRUE : PETSC_FALSE;
}

/* The two parts of the standard artificial viscosity (13)-(15) of a gas cell with velocity jump D
   (zero in expansion, D >= 0): the linear nu rho c |D| and the quadratic mu rho D^2 of a
   compression. Every user of the standard viscosity (the cell loops of euler.c, viscreg.c, the
   relax exchange's shock share) forms w from these, in this order. */
static inline PetscReal PICViscosityLinear(PetscReal nu, PetscReal rho, PetscReal c, PetscReal D)
{
  return 0.5 * nu * rho * c * (PetscAbsReal(D) - D);
}

static inline PetscReal PICViscosityQuadratic(PetscReal mu, PetscReal rho, PetscReal D)
{
  return 0.5 * mu * rho * PetscAbsReal(D) * (PetscAbsReal(D) - D);
}

/* Cell of a position on the uniform grid from s = (x - xmin)/h: its integer part, clamped to
   the domain (PICCellOf(); the particle pass has s already) */
static inline PetscInt PICCellOfScaled(PetscReal s, PetscInt ncells)
{
  PetscInt c = (PetscInt)s;
  return c < 0 ? 0 : (c >= ncells ? ncells - 1 : c);
}

/* Cell of a position on the uniform grid: floor((x - xmin)/h), clamped to the domain */
static inline PetscInt PICCellOf(PetscReal x, PetscReal xmin, PetscReal hinv, PetscInt ncells)
{
  return PICCellOfScaled((x - xmin) * hinv, ncells);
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

/* ---- the particle method (src/schemes/pic/) ---- */
static inline PICParticleMethod *PICGetParticleMethod(PIC pic)
{
  return (PICParticleMethod *)pic->scheme.data;
}

/* the particle method's migration lists and buffers */
#define PICMig(pic) (&PICGetParticleMethod(pic)->mig)

/* The energy exchange shares by particle volume (volume, relax): e_k += dev_i/rho_k, the deposit's
   floor sum holds min rho_k e_k */
static inline PetscBool PICExchangeByVolume(PIC pic)
{
  return (PetscBool)(pic->exch == PIC_EXCHANGE_VOLUME || pic->exch == PIC_EXCHANGE_RELAX);
}

/* Neumaier's compensated sum: the totals are then independent of the particle order (and of
   the rank count) to the last bit in practice, so "mass is conserved exactly" is checkable. */
static inline void PICNeumaierAdd(PetscReal *s, PetscReal *c, PetscReal v)
{
  const PetscReal t = *s + v;
  if (PetscAbsReal(*s) >= PetscAbsReal(v)) *c += (*s - t) + v;
  else *c += (v - t) + *s;
  *s = t;
}

/* The particle fields of the swarm (rho NULL without the individual scheme) */
typedef struct {
  PetscReal *x, *m, *u, *e, *rho;
} PICFields;

/* the pieces a particle scheme is built from, with their manual pages */
#include <picgas/private/particleimpl.h>

#endif
