/* The grid of a PIC object: its options (the grid's part of PICSetFromOptions(), with the
   table of the grid's parameters and their ranges, and the face table file of -pic_grid_faces),
   and its DMDAs, vectors, ownership ranges and the per-cell arrays of the kernels (created at
   set-up and for every repartition); grid.c has the faces. */
#include "picimpl.h"
#include <ctype.h>
#include <math.h>

/* -pic_grid_faces FILE: rank 0 reads the face positions (white space separated, '#' starts a
   comment) and sends them; the table makes the grid stretched (PICSetGridFaces()) */
static PetscErrorCode GridReadFaceTable(PIC pic, PetscOptionItems *PetscOptionsObject)
{
  MPI_Comm    comm = PetscOptionsObject->comm;
  PetscInt    n = 0, cap = 1024;
  PetscReal  *f;
  PetscMPIInt rank;
  int         err = 0, line = 0;
  char        bad[64]                     = "";
  char        why[2 * PETSC_MAX_PATH_LEN] = ""; /* not a regular file, too large (fileio.c) */
  PetscBool   typeset;

  PetscFunctionBegin;
  /* the table makes the grid stretched (PICSetGridFaces()): another type asked for with it is
     a contradiction, not to be overridden quietly */
  PetscCall(PetscOptionsHasName(PetscOptionsObject->options, PetscOptionsObject->prefix, "-pic_grid", &typeset));
  PetscCheck(pic->gridtype == PIC_GRID_STRETCHED || (!typeset && pic->gridtype == PIC_GRID_UNIFORM), comm, PETSC_ERR_ARG_INCOMP, "-pic_grid %s with -pic_grid_faces '%s': the table is a stretched grid, give -pic_grid stretched", PICGridTypes[pic->gridtype], pic->grid.file);
  PetscCallMPI(MPI_Comm_rank(comm, &rank));
  PetscCall(PetscMalloc1(cap, &f));
  /* rank 0 reads the numbers (white space separated, '#' starts a comment) and sends them */
  if (!rank) {
    FILE *fp = NULL;
    char  buf[4096];
    err = PICFileOpenInput("-pic_grid_faces", pic->grid.file, PIC_FACES_MAX_BYTES, "a text file of the cells + 1 face positions", &fp, why, sizeof(why));
    if (err < 0) err = -2;
    while (fp && !err && fgets(buf, sizeof(buf), fp)) {
      char  *t, *save = NULL;
      size_t l = strlen(buf);
      line++;
      if (l == sizeof(buf) - 1 && buf[l - 1] != '\n' && !feof(fp)) {
        err = -3; /* a number could be cut in two at the buffer's end */
        break;
      }
      if ((t = strchr(buf, '#'))) *t = 0;
      for (t = strtok_r(buf, " \t\r\n,", &save); t; t = strtok_r(NULL, " \t\r\n,", &save)) {
        char  *end;
        double d = strtod(t, &end);
        if (*end || !isfinite(d)) {
          err = -1;
          PetscCall(PetscStrncpy(bad, t, sizeof(bad)));
          break;
        }
        if (n == cap) {
          PetscReal *g;
          PetscCall(PetscMalloc1(2 * cap, &g));
          PetscCall(PetscArraycpy(g, f, n));
          PetscCall(PetscFree(f));
          f = g;
          cap *= 2;
        }
        f[n++] = (PetscReal)d;
      }
    }
    if (fp) fclose(fp);
  }
  PetscCallMPI(MPI_Bcast(&err, 1, MPI_INT, 0, comm));
  PetscCallMPI(MPI_Bcast(&line, 1, MPI_INT, 0, comm));
  PetscCallMPI(MPI_Bcast(bad, sizeof(bad), MPI_CHAR, 0, comm));
  if (err == -2) PetscCallMPI(MPI_Bcast(why, sizeof(why), MPI_CHAR, 0, comm));
  PetscCheck(err != -2, comm, PETSC_ERR_FILE_OPEN, "%s", why);
  PetscCheck(err != -3, comm, PETSC_ERR_FILE_UNEXPECTED, "-pic_grid_faces '%s' line %d is longer than 4095 characters: give the face positions on shorter lines", pic->grid.file, line);
  PetscCheck(err <= 0, comm, PETSC_ERR_FILE_OPEN, "-pic_grid_faces '%s' cannot be read: %s", pic->grid.file, strerror(err));
  PetscCheck(!err, comm, PETSC_ERR_FILE_UNEXPECTED, "-pic_grid_faces '%s' line %d: '%s' is not a number (the file holds the face positions, white space separated)", pic->grid.file, line, bad);
  PetscCallMPI(MPI_Bcast(&n, 1, MPIU_INT, 0, comm));
  PetscCheck(n >= 3, comm, PETSC_ERR_FILE_UNEXPECTED, "-pic_grid_faces '%s' has %" PetscInt_FMT " face positions: need at least 3 (2 cells)", pic->grid.file, n);
  if (rank) {
    PetscCall(PetscFree(f));
    PetscCall(PetscMalloc1(n, &f));
  }
  PetscCallMPI(MPI_Bcast(f, (PetscMPIInt)n, MPIU_REAL, 0, comm));
  PetscCall(PICSetGridFaces(pic, n - 1, f));
  PetscCall(PetscFree(f));
  PetscFunctionReturn(0);
}

/*
   The grid's parameters, each with its option and its range: a new parameter is one row
   (after the stretch, which comes first). GridSetParameter() is their setter, the one place
   where their ranges are checked.
*/
typedef struct {
  const char *opt, *text;
  size_t      offset; /* of the member in PICGridSettings */
  PetscBool   isint;  /* a PetscInt member, else a PetscReal */
  PetscReal   lo, hi; /* the range, lo < v < hi, or lo <= v (<= hi) where closed */
  PetscBool   loclosed, hiclosed;
  const char *allowed;
} GridParameter;

static const GridParameter GridParameters[] = {
  {"-pic_grid_stretch", "stretched grid: ratio h_{i+1}/h_i of neighbour widths (geometric progression), > 0", offsetof(PICGridSettings, stretch), PETSC_FALSE, 0, PETSC_INFINITY, PETSC_FALSE, PETSC_FALSE, "need a ratio of neighbour widths > 0"},
  {"-pic_grid_interval", "adaptive grid, and -pic_ppc_min/max: steps between regrids (resampling)", offsetof(PICGridSettings, interval), PETSC_TRUE, 1, PETSC_INFINITY, PETSC_TRUE, PETSC_FALSE, "need at least 1 step"},
  {"-pic_grid_alpha", "adaptive grid: weight of the relative gradients of density and pressure in the monitor function, >= 0", offsetof(PICGridSettings, alpha), PETSC_FALSE, 0, PETSC_INFINITY, PETSC_TRUE, PETSC_FALSE, "need >= 0 (0: a uniform grid)"},
  {"-pic_grid_ratio", "adaptive grid: largest ratio of neighbour widths, > 1", offsetof(PICGridSettings, ratio), PETSC_FALSE, 1, PETSC_INFINITY, PETSC_FALSE, PETSC_FALSE, "need a ratio of neighbour widths > 1"},
  {"-pic_grid_min_width", "adaptive grid: smallest width over the uniform width (xmax - xmin)/cells, 0 < f < 1", offsetof(PICGridSettings, minwidth), PETSC_FALSE, 0, 1, PETSC_FALSE, PETSC_FALSE, "need 0 < f < 1 (a fraction of the uniform width)"},
  {"-pic_grid_max_width", "adaptive grid: largest width over the uniform width (xmax - xmin)/cells, > 1", offsetof(PICGridSettings, maxwidth), PETSC_FALSE, 1, PETSC_INFINITY, PETSC_FALSE, PETSC_FALSE, "need > 1 (a multiple of the uniform width)"},
  {"-pic_grid_relax", "adaptive grid: fraction of the way to the new position each face moves per regrid, 0 < f <= 1", offsetof(PICGridSettings, relax), PETSC_FALSE, 0, 1, PETSC_FALSE, PETSC_TRUE, "need 0 < f <= 1"},
  {"-pic_grid_noise", "adaptive grid: relative jumps of density and pressure between neighbour cells below this times the mean of 1/(particle count) of the two cells are counting noise, not seen by the monitor, >= 0", offsetof(PICGridSettings, noise), PETSC_FALSE, 0, PETSC_INFINITY, PETSC_TRUE, PETSC_FALSE, "need >= 0"},
  /* at most 1000 passes: k passes of (1 2 1)/4 smooth over about sqrt(k/2) cells
     (1000: 22 cells), and each costs a pass over the cells at every regrid, so a value of 1e9
     took minutes of set-up for nothing a grid can show */
  {"-pic_grid_smooth", "adaptive grid: smoothing passes of the monitor function, 0 ... 1000", offsetof(PICGridSettings, smooth), PETSC_TRUE, 0, 1000, PETSC_TRUE, PETSC_TRUE, "need 0 <= passes <= 1000 (1000 passes smooth over about 22 cells)"},
};

/* Sets the grid parameter p to v after checking its range (the message names the option) */
static PetscErrorCode GridSetParameter(PIC pic, const GridParameter *p, PetscReal v)
{
  char           *member = (char *)&pic->grid + p->offset;
  const PetscBool ok     = (PetscBool)((p->loclosed ? v >= p->lo : v > p->lo) && (p->hiclosed ? v <= p->hi : v < p->hi));

  PetscFunctionBegin;
  PetscCheck(!pic->setupcalled, PetscObjectComm((PetscObject)pic), PETSC_ERR_ORDER, "the grid's settings must come before PICSetUp()");
  if (!ok) {
    char opt[256], value[64];
    PetscCall(PICGetOptionName(pic, p->opt, opt, sizeof(opt)));
    if (p->isint) PetscCall(PetscSNPrintf(value, sizeof(value), "%" PetscInt_FMT, (PetscInt)v));
    else PetscCall(PetscSNPrintf(value, sizeof(value), "%g", (double)v));
    SETERRQ(PetscObjectComm((PetscObject)pic), PETSC_ERR_ARG_OUTOFRANGE, "%s %s is out of range: %s", opt, value, p->allowed);
  }
  if (p->isint) *(PetscInt *)member = (PetscInt)v;
  else *(PetscReal *)member = v;
  PetscFunctionReturn(0);
}

/* Reads the option of the grid parameter p and hands its value to GridSetParameter() */
static PetscErrorCode GridParameterFromOptions(PIC pic, PetscOptionItems *PetscOptionsObject, const GridParameter *p)
{
  const char *member = (const char *)&pic->grid + p->offset;
  PetscReal   v;

  PetscFunctionBegin;
  if (p->isint) {
    PetscInt i = *(const PetscInt *)member;
    PetscCall(PICOptionsInt(PetscOptionsObject, p->opt, p->text, "PICSetGridType", &i, NULL, p->allowed));
    v = (PetscReal)i;
  } else {
    v = *(const PetscReal *)member;
    PetscCall(PICOptionsReal(PetscOptionsObject, p->opt, p->text, "PICSetGridType", &v, NULL, p->allowed));
  }
  PetscCall(GridSetParameter(pic, p, v));
  PetscFunctionReturn(0);
}

/*
   PICGridSetFromOptions - the grid's options, inside PICSetFromOptions()'s block (after the
   cell count): -pic_grid, the stretch, the face table (-pic_grid_faces) and the adaptive grid's
   parameters, each handed to its setter
*/
PetscErrorCode PICGridSetFromOptions(PIC pic, PetscOptionItems *PetscOptionsObject)
{
  const size_t np   = sizeof(GridParameters) / sizeof(GridParameters[0]);
  PetscInt     type = pic->gridtype;
  PetscBool    set;

  PetscFunctionBegin;
  PetscCall(PICOptionsChoice(PetscOptionsObject, "-pic_grid", "Grid: uniform, stretched (-pic_grid_stretch or -pic_grid_faces) or adaptive (faces moved every -pic_grid_interval steps)", "PICSetGridType", PICGridTypes, &type));
  PetscCall(PICSetGridType(pic, (PICGridType)type));
  PetscCall(GridParameterFromOptions(pic, PetscOptionsObject, &GridParameters[0])); /* the stretch */
  /* the stretch with the cell count: the widest cell over the narrowest */
  PetscCheck((pic->cells - 1) * PetscAbsReal(PetscLogReal(pic->grid.stretch)) <= PetscLogReal(1e12), PetscOptionsObject->comm, PETSC_ERR_ARG_OUTOFRANGE, "-pic_grid_stretch %g is out of range for %" PetscInt_FMT " cells: the widest cell would be %g times the narrowest; at most 1e12", (double)pic->grid.stretch, pic->cells,
             (double)PetscPowReal(PetscMax(pic->grid.stretch, 1.0 / pic->grid.stretch), (PetscReal)(pic->cells - 1)));
  PetscCall(PICOptionsPath(PetscOptionsObject, "-pic_grid_faces", "stretched grid: a text file of the face positions, xmin first and xmax last, increasing", "PICSetGridFaces", pic->grid.file, pic->grid.file, sizeof(pic->grid.file), &set, "a text file of the cells + 1 face positions"));
  if (set && pic->grid.file[0]) PetscCall(GridReadFaceTable(pic, PetscOptionsObject));
  for (size_t q = 1; q < np; q++) PetscCall(GridParameterFromOptions(pic, PetscOptionsObject, &GridParameters[q]));
  /* a parameter of another grid type than this run's would be ignored: an error (the stretch is
     the stretched grid's, the rest the adaptive grid's; the interval is also the resampling's);
     not on a restart, whose options are the checkpoint's, accepted when it was written */
  for (size_t q = 0; q < np && !pic->rs.file[0]; q++) {
    const PICGridType need = q == 0 ? PIC_GRID_STRETCHED : PIC_GRID_ADAPTIVE;
    char              opt[256], gopt[256];
    if (!strcmp(GridParameters[q].opt, "-pic_grid_interval")) continue;
    PetscCall(PetscOptionsHasName(PetscOptionsObject->options, PetscOptionsObject->prefix, GridParameters[q].opt, &set));
    if (!set || pic->gridtype == need) continue;
    PetscCall(PICGetOptionName(pic, GridParameters[q].opt, opt, sizeof(opt)));
    PetscCall(PICGetOptionName(pic, "-pic_grid", gopt, sizeof(gopt)));
    SETERRQ(PetscOptionsObject->comm, PETSC_ERR_ARG_INCOMP, "%s is a parameter of %s %s, and this run's grid is %s: it would be ignored (give %s %s, or leave it out)", opt, gopt, PICGridTypes[need], PICGridTypes[pic->gridtype], gopt, PICGridTypes[need]);
  }
  PetscFunctionReturn(0);
}

/*
   The global cell vectors (state, deposit sums, minimum energies) are the owned part of their
   ghosted local vectors: VecPlaceArray() points the global vector at the local one's array past
   the left ghost cell (dof values per cell; the DMDA's local layout is the ghost cell, the owned
   cells, the ghost cell). A ghost update then only exchanges the two ghost cells
   (PICGhostExchange()), where DMGlobalToLocal() and DMLocalToGlobal() copy every owned cell
   through a VecScatter: at 10 particles per cell and 1600 cells the five scatters of a step took
   26 us, 16 ns per cell-step, more than the grid's arithmetic.
*/
PetscErrorCode PICVecAliasOwned(Vec g, Vec l, PetscInt dof)
{
  PetscScalar *a;

  PetscFunctionBegin;
  PetscCall(VecGetArray(l, &a));
  PetscCall(VecPlaceArray(g, a + dof));
  PetscCall(VecRestoreArray(l, &a));
  PetscFunctionReturn(0);
}

/* The global vector's own array back, with the values it had in the local one l (nothing if it
   was not aliased to l: a grid whose creation failed half-way) */
PetscErrorCode PICVecUnalias(Vec g, Vec l, PetscInt dof)
{
  const PetscScalar *a, *r, *la;
  PetscScalar       *b;
  PetscInt           n;

  PetscFunctionBegin;
  if (!g || !l) PetscFunctionReturn(0);
  PetscCall(VecGetLocalSize(g, &n));
  PetscCall(VecGetArrayRead(g, &r));
  a = r; /* the local vector's array, alive until PICGridDestroy() destroys it */
  PetscCall(VecRestoreArrayRead(g, &r));
  PetscCall(VecGetArrayRead(l, &r));
  la = r;
  PetscCall(VecRestoreArrayRead(l, &r));
  if (a != la + dof) PetscFunctionReturn(0);
  PetscCall(VecResetArray(g));
  PetscCall(VecGetArrayWrite(g, &b));
  PetscCall(PetscArraycpy(b, a, n));
  PetscCall(VecRestoreArrayWrite(g, &b));
  PetscFunctionReturn(0);
}

/*
   PICGhostExchange - the ghost cells of a local array l of dof values per cell (index 0 the left
   ghost, 1..xm the owned cells, xm+1 the right ghost) with the neighbour ranks pic->gnbr (the
   other end of a periodic domain; MPI_PROC_NULL at a non-periodic end, whose ghost is the
   boundary's, FillBoundaries() of euler.c): INSERT fills the ghosts from the neighbours' edge
   cells, ADD and MIN fold the ghosts into them (the deposits of particles that crossed into a
   neighbour's cell). Two MPI_Sendrecv of dof values each; on one rank only the periodic ends,
   copied. The small replacement of DMGlobalToLocal/DMLocalToGlobal that copy all cells (see
   PICVecAliasOwned()). A cell gets one contribution, which gives PETSc's sum bit for bit (a rank of
   one cell gets two, added in the order left, right). Collective.
*/
PetscErrorCode PICGhostExchange(PIC pic, PetscReal *l, PetscInt dof, PICGhostMode mode)
{
  MPI_Comm       comm = PetscObjectComm((PetscObject)pic);
  const PetscInt xm   = pic->xm;
  PetscReal      in[2][PIC_NF + PIC_NA];
  PetscMPIInt    self, n;

  PetscFunctionBegin;
  PetscCheck(dof <= PIC_NF + PIC_NA, PETSC_COMM_SELF, PETSC_ERR_ARG_SIZ, "ghost exchange of %" PetscInt_FMT " values per cell: at most %d", dof, PIC_NF + PIC_NA);
  PetscCall(PetscMPIIntCast(dof, &n));
  if (pic->gnbr[0] == MPI_PROC_NULL && pic->gnbr[1] == MPI_PROC_NULL) PetscFunctionReturn(0); /* one rank, no periodic ends */
  PetscCallMPI(MPI_Comm_rank(comm, &self));
  if (mode == PIC_GHOST_INSERT) {
    /* my first owned cell is the left neighbour's right ghost, my last the right one's left */
    if (pic->gnbr[0] == self && pic->gnbr[1] == self) {
      PetscCall(PetscArraycpy(l + (xm + 1) * dof, l + dof, dof));
      PetscCall(PetscArraycpy(l, l + xm * dof, dof));
    } else {
      PetscCallMPI(MPI_Sendrecv(l + dof, n, MPIU_REAL, pic->gnbr[0], 0, l + (xm + 1) * dof, n, MPIU_REAL, pic->gnbr[1], 0, comm, MPI_STATUS_IGNORE));
      PetscCallMPI(MPI_Sendrecv(l + xm * dof, n, MPIU_REAL, pic->gnbr[1], 1, l, n, MPIU_REAL, pic->gnbr[0], 1, comm, MPI_STATUS_IGNORE));
    }
    PetscFunctionReturn(0);
  }
  /* my left ghost belongs to the left neighbour's last cell, my right ghost to the right one's first */
  if (pic->gnbr[0] == self && pic->gnbr[1] == self) {
    PetscCall(PetscArraycpy(in[0], l + (xm + 1) * dof, dof));
    PetscCall(PetscArraycpy(in[1], l, dof));
  } else {
    PetscCallMPI(MPI_Sendrecv(l, n, MPIU_REAL, pic->gnbr[0], 2, in[1], n, MPIU_REAL, pic->gnbr[1], 2, comm, MPI_STATUS_IGNORE));
    PetscCallMPI(MPI_Sendrecv(l + (xm + 1) * dof, n, MPIU_REAL, pic->gnbr[1], 3, in[0], n, MPIU_REAL, pic->gnbr[0], 3, comm, MPI_STATUS_IGNORE));
  }
  for (PetscInt side = 0; side < 2; side++) {
    PetscReal *c = l + (side ? xm : 1) * dof; /* the owned edge cell the neighbour's ghost belongs to */
    if (pic->gnbr[side] == MPI_PROC_NULL) continue;
    for (PetscInt q = 0; q < dof; q++) c[q] = mode == PIC_GHOST_ADD ? c[q] + in[side][q] : PetscMin(c[q], in[side][q]);
  }
  PetscFunctionReturn(0);
}

/*
   PICGridCreate - the grid: the cell-state DMDA with ownership lx[] (NULL: PETSc's split and the
   -pic_da_ options, at set-up), its companions of one field, of the accumulators and of the
   minimum particle energy, their vectors, the ownership ranges and the per-cell arrays of the
   kernels. PICSetUp() calls it once, the load balancer for every repartition (after
   PICGridDestroy()). Collective.
*/
PetscErrorCode PICGridCreate(PIC pic, const PetscInt lx[])
{
  MPI_Comm        comm = PetscObjectComm((PetscObject)pic);
  PetscMPIInt     size;
  const PetscInt *own;
  PetscInt        M;
  char            sub[256];

  PetscFunctionBegin;
  PetscCallMPI(MPI_Comm_size(comm, &size));
  if (!lx) {
    /* a cell per rank at least: the check of the cell count (PICSetCells(), a face table) with
       the communicator, before PETSc's DMDA would refuse it */
    char opt[256];
    PetscCall(PICGetOptionName(pic, "-pic_da_grid_x", opt, sizeof(opt)));
    PetscCheck(pic->cells >= size, comm, PETSC_ERR_ARG_OUTOFRANGE, "%s %" PetscInt_FMT " is out of range for %d ranks: need at least one cell per rank%s", opt, pic->cells, size, pic->grid.nuserfaces ? " (the cells of the face table)" : "");
  }
  PetscCall(PICGetSubPrefix(pic, sub, sizeof(sub)));
  /* stencil width 1, so that a rank may own a single cell; the faces i-3/2 and i+3/2 of the
     quadratic interpolation come through an exchange of the cells' face values */
  PetscCall(DMDACreate1d(comm, pic->bc[0] == PIC_BC_PERIODIC ? DM_BOUNDARY_PERIODIC : DM_BOUNDARY_GHOSTED, pic->cells, PIC_NF, 1, lx, &pic->da));
  PetscCall(DMSetOptionsPrefix(pic->da, sub));
  if (!lx) PetscCall(DMSetFromOptions(pic->da));
  PetscCall(DMSetUp(pic->da));
  PetscCall(DMDAGetInfo(pic->da, NULL, &M, NULL, NULL, NULL, NULL, NULL, NULL, NULL, NULL, NULL, NULL, NULL));
  PetscCheck(!pic->xf || M == pic->cells, comm, PETSC_ERR_PLIB, "the grid changed its cell count from %" PetscInt_FMT " to %" PetscInt_FMT, pic->cells, M);
  pic->cells = M;
  /* the faces, once: a repartition keeps them */
  if (!pic->xf) PetscCall(PICGridBuildFaces(pic));
  PetscCall(DMDASetFieldName(pic->da, PIC_F_M, "M"));
  PetscCall(DMDASetFieldName(pic->da, PIC_F_RHO, "rho"));
  PetscCall(DMDASetFieldName(pic->da, PIC_F_U, "u"));
  PetscCall(DMDASetFieldName(pic->da, PIC_F_E, "e"));
  PetscCall(DMDASetFieldName(pic->da, PIC_F_P, "p"));
  PetscCall(DMDASetFieldName(pic->da, PIC_F_C, "c"));
  PetscCall(DMDASetFieldName(pic->da, PIC_F_W, "w"));
  PetscCall(DMDASetFieldName(pic->da, PIC_F_U1, "u_new"));
  PetscCall(DMDASetFieldName(pic->da, PIC_F_FL, "face_left"));
  PetscCall(DMDASetFieldName(pic->da, PIC_F_FR, "face_right"));
  PetscCall(DMDAGetCorners(pic->da, &pic->xs, NULL, NULL, &pic->xm, NULL, NULL));
  PetscCall(DMDAGetGhostCorners(pic->da, &pic->gxs, NULL, NULL, &pic->gxm, NULL, NULL));
  PetscCheck(pic->gxs == pic->xs - 1 && pic->gxm == pic->xm + 2, PETSC_COMM_SELF, PETSC_ERR_PLIB, "unexpected ghost layout of the DMDA");
  PetscCall(PICGridSetCoordinates(pic)); /* the cell centres */
  PetscCall(DMDAGetOwnershipRanges(pic->da, &own, NULL, NULL));
  PetscCall(PetscMalloc1(size + 1, &pic->ranges));
  pic->ranges[0] = 0;
  for (PetscMPIInt r = 0; r < size; r++) pic->ranges[r + 1] = pic->ranges[r] + own[r];
  PetscCall(DMDACreateCompatibleDMDA(pic->da, 1, &pic->da1));
  PetscCall(DMDACreateCompatibleDMDA(pic->da, PIC_NA, &pic->daacc));
  PetscCall(DMDACreateCompatibleDMDA(pic->da, 1, &pic->damin));
  PetscCall(DMCreateGlobalVector(pic->da, &pic->state));
  PetscCall(PetscObjectSetName((PetscObject)pic->state, "state"));
  PetscCall(DMCreateLocalVector(pic->da, &pic->lstate));
  PetscCall(DMCreateGlobalVector(pic->daacc, &pic->acc));
  PetscCall(DMCreateLocalVector(pic->daacc, &pic->lacc));
  PetscCall(DMCreateGlobalVector(pic->damin, &pic->emin));
  PetscCall(DMCreateLocalVector(pic->damin, &pic->lemin));
  PetscCall(PICVecAliasOwned(pic->state, pic->lstate, PIC_NF));
  PetscCall(PICVecAliasOwned(pic->acc, pic->lacc, PIC_NA));
  PetscCall(PICVecAliasOwned(pic->emin, pic->lemin, 1));
  {
    PetscMPIInt     rank;
    const PetscBool per = (PetscBool)(pic->bc[0] == PIC_BC_PERIODIC);
    PetscCallMPI(MPI_Comm_rank(comm, &rank));
    pic->gnbr[0] = rank > 0 ? rank - 1 : (per ? size - 1 : MPI_PROC_NULL);
    pic->gnbr[1] = rank < size - 1 ? rank + 1 : (per ? 0 : MPI_PROC_NULL);
  }
  {
    const PetscInt n = pic->gxm;
    PetscCall(PetscCalloc4(n + 1, &pic->kern.coefmem, n, &pic->kern.ufc, n, &pic->kern.cs, n, &pic->kern.cflag));
    pic->kern.coef = pic->kern.coefmem + 1;
  }
  /* room for the face velocities of a registered interpolation kernel */
  pic->kern.nfaces = pic->gxm + 1;
  PetscCall(PetscCalloc1(pic->kern.nfaces, &pic->kern.faces));
  PetscCall(PetscCalloc1(14 * pic->gxm, &pic->kern.cellscratch));
  PetscCall(PetscCalloc1(PIC_NK * pic->gxm, &pic->kern.fields));
  PetscFunctionReturn(0);
}

/* PICGridDestroy - frees what PICGridCreate() made. Collective. */
PetscErrorCode PICGridDestroy(PIC pic)
{
  PetscFunctionBegin;
  /* a global vector may outlive the grid (the repartition copies it, the time stepper holds the
     state): it gets its own array back, with the values */
  PetscCall(PICVecUnalias(pic->state, pic->lstate, PIC_NF));
  PetscCall(PICVecUnalias(pic->acc, pic->lacc, PIC_NA));
  PetscCall(PICVecUnalias(pic->emin, pic->lemin, 1));
  PetscCall(VecDestroy(&pic->state));
  PetscCall(VecDestroy(&pic->lstate));
  PetscCall(VecDestroy(&pic->acc));
  PetscCall(VecDestroy(&pic->lacc));
  PetscCall(VecDestroy(&pic->emin));
  PetscCall(VecDestroy(&pic->lemin));
  PetscCall(DMDestroy(&pic->da));
  PetscCall(DMDestroy(&pic->da1));
  PetscCall(DMDestroy(&pic->daacc));
  PetscCall(DMDestroy(&pic->damin));
  PetscCall(PetscFree(pic->ranges));
  PetscCall(PetscFree4(pic->kern.coefmem, pic->kern.ufc, pic->kern.cs, pic->kern.cflag));
  pic->kern.coef = NULL;
  PetscCall(PetscFree(pic->kern.faces));
  PetscCall(PetscFree(pic->kern.cellscratch));
  PetscCall(PetscFree(pic->kern.fields));
  PetscFunctionReturn(0);
}
