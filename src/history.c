/*
   The history of a run (-pic_history, -pic_history_csv FILE, -pic_history_interval N), like
   Athena++'s .hst: after set-up (step 0, or the step restarted from), every N steps and at the
   last step, one record of the run's global quantities:

     step t dt                         the step, its time, the step just taken (0 at the first record)
     mass momentum kinetic internal    totals: the scheme's mass, sum m u, sum m u^2/2, sum m e
     energy                            the scheme's total energy (the one of the balance)
     mass_in energy_in                 what entered through the open ends so far (negative: left)
     mass_residual energy_residual     (Q - Q_initial - Q_in)/Q_initial
     rho_min rho_max u_min u_max       the extrema over the cells
     p_min p_max
     rho_particle_min                  the smallest particle density (individual densities only)

   A PIC monitor (PICMonitorSet()) installed at set-up. Every value is a global reduction, so the
   records are the same on every rank; rank 0's are written. Each rank keeps them in memory (one
   array grown by doubling: no allocation per step once it has room); with -pic_history the final
   output (PICWriteHDF5()) gets one 1D dataset per column under /history, the time series under
   /picgas/history; -pic_history_csv FILE writes them as CSV from rank 0 as the run goes, flushed
   after every record. An output written at a step that has no record yet (a run stopped early, a
   host's PICWriteHDF5()) records that step first, so the last record is the output's state.
   Reads the state only: it changes no result.

   Across a restart: a checkpoint holds the records so far under /checkpoint/history (one dataset
   per column, with checksums), ending with a record of the checkpoint's own step (made for the
   checkpoint if the schedule has none there: its dt is the length of the step before, which the
   record after it needs). A restart that keeps a history reads them back (restart_check.c checks
   them first), keeps the one of its step only if its own schedule has it (a multiple of its
   interval, or the only record), rewrites the CSV file with them and goes on, so that its records
   are those of the run without the stop.
*/
#include "fileio.h" /* first: the temporaries of the CSV file */
#include "checkpoint.h"
#include <errno.h>
#include <fcntl.h>
#include <unistd.h>

/* the columns, in order; the last only with particle densities */
static const char *const PICHistoryColumns[] = {"step", "t", "dt", "mass", "momentum", "kinetic", "internal", "energy", "mass_in", "energy_in", "mass_residual", "energy_residual", "rho_min", "rho_max", "u_min", "u_max", "p_min", "p_max", "rho_particle_min"};
#define PIC_HISTORY_MAXCOL ((PetscInt)PETSC_STATIC_ARRAY_LENGTH(PICHistoryColumns))

struct _n_PICHistory {
  PetscBool  keep;                    /* -pic_history: the records go into the HDF5 files */
  PetscInt   interval;                /* -pic_history_interval: every this many steps */
  char       csv[PETSC_MAX_PATH_LEN]; /* -pic_history_csv, "": none */
  FILE      *fp;                      /* the CSV file (rank 0) */
  PetscInt   ncol;                    /* columns of this run */
  PetscReal *rec;                     /* the records, ncol values each (kept also for the CSV only: checkpoints hold them) */
  PetscReal *gather;                  /* 6 per rank: the ranks' partial sums (allocated at set-up) */
  PetscInt   n, cap;                  /* records kept, room for */
  PetscInt   laststep;                /* step of the last record (-1: none) */
  PetscInt   curstep;                 /* step last seen by the monitor (-1: none) */
  PetscReal  tcur, dtcur;             /* its time and the length of the step that ended there */
  PetscBool  installed;
  PetscBool  restored; /* the records of a checkpoint are in rec (PICHistoryRestore()) */
  PetscInt   ckn;      /* records in the checkpoint being written (n, or n + 1 with its step's) */
  char       ckhex[PIC_HISTORY_MAXCOL][32];
};

/* the columns' values of the current state into v[] (collective) */
static PetscErrorCode HistoryCompute(PIC pic, PICHistory h, PetscReal v[])
{
  MPI_Comm  comm = PetscObjectComm((PetscObject)pic);
  PetscReal t, mass, energy, in[2], loc[3] = {0, 0, 0}, cmp[3] = {0, 0, 0}, glob[3], lo[3], hi[3];
  PetscInt  step, field[3] = {PIC_F_RHO, PIC_F_U, PIC_F_P};

  PetscFunctionBegin;
  PetscCall(PICGetTime(pic, &t, &step));
  PetscCall(PICComputeTotals(pic, &mass, &energy));
  PetscCall(PICGetBoundaryTotals(pic, &in[0], &in[1]));
  PetscCall(PICUpdateCells(pic));
  if (pic->sw) {
    /* the particles' momentum, kinetic and internal energy (compensated sums) */
    PetscReal *m, *u, *e;
    PetscInt   n;
    PetscCall(DMSwarmGetLocalSize(pic->sw, &n));
    PetscCall(DMSwarmGetField(pic->sw, "m", NULL, NULL, (void **)&m));
    PetscCall(DMSwarmGetField(pic->sw, "u", NULL, NULL, (void **)&u));
    PetscCall(DMSwarmGetField(pic->sw, "e", NULL, NULL, (void **)&e));
    for (PetscInt k = 0; k < n; k++) {
      PICNeumaierAdd(&loc[0], &cmp[0], m[k] * u[k]);
      PICNeumaierAdd(&loc[1], &cmp[1], 0.5 * m[k] * u[k] * u[k]);
      PICNeumaierAdd(&loc[2], &cmp[2], m[k] * e[k]);
    }
    PetscCall(DMSwarmRestoreField(pic->sw, "e", NULL, NULL, (void **)&e));
    PetscCall(DMSwarmRestoreField(pic->sw, "u", NULL, NULL, (void **)&u));
    PetscCall(DMSwarmRestoreField(pic->sw, "m", NULL, NULL, (void **)&m));
  } else {
    /* a scheme without particles: the cells' M_i u_i, M_i u_i^2/2, M_i e_i */
    const PetscReal *s;
    PetscCall(VecGetArrayRead(pic->state, &s));
    for (PetscInt i = 0; i < pic->xm; i++) {
      const PetscReal *c = s + PIC_NF * i;
      PICNeumaierAdd(&loc[0], &cmp[0], c[PIC_F_M] * c[PIC_F_U]);
      PICNeumaierAdd(&loc[1], &cmp[1], 0.5 * c[PIC_F_M] * c[PIC_F_U] * c[PIC_F_U]);
      PICNeumaierAdd(&loc[2], &cmp[2], c[PIC_F_M] * c[PIC_F_E]);
    }
    PetscCall(VecRestoreArrayRead(pic->state, &s));
  }
  {
    /* each rank's sums with their compensations, added in rank order with compensation too (as
       the scheme's totals are): the result does not depend on how the particles are split over
       the ranks unless the sum is within round-off of a tie, so a restart on another rank count
       continues the records of the run it came from */
    PetscReal part[6];
    for (PetscInt q = 0; q < 3; q++) {
      part[2 * q]     = loc[q];
      part[2 * q + 1] = cmp[q];
    }
    PetscCall(PICSumInRankOrder(comm, 3, part, glob, h->gather)); /* the gather buffer made at set-up: none per step */
  }
  for (PetscInt q = 0; q < 3; q++) {
    PetscCall(VecStrideMin(pic->state, field[q], NULL, &lo[q]));
    PetscCall(VecStrideMax(pic->state, field[q], NULL, &hi[q]));
  }
  v[0]  = (PetscReal)step;
  v[1]  = t;
  v[2]  = step == h->curstep ? h->dtcur : 0;
  v[3]  = mass;
  v[4]  = glob[0];
  v[5]  = glob[1];
  v[6]  = glob[2];
  v[7]  = energy;
  v[8]  = in[0];
  v[9]  = in[1];
  v[10] = (mass - pic->diag.mass0 - in[0]) / pic->diag.mass0;
  v[11] = (energy - pic->diag.energy0 - in[1]) / pic->diag.energy0;
  for (PetscInt q = 0; q < 3; q++) {
    v[12 + 2 * q] = lo[q];
    v[13 + 2 * q] = hi[q];
  }
  if (h->ncol > 18) {
    PetscReal *rho, rmin = PETSC_MAX_REAL;
    PetscInt   n;
    PetscCall(DMSwarmGetLocalSize(pic->sw, &n));
    PetscCall(DMSwarmGetField(pic->sw, "rho", NULL, NULL, (void **)&rho));
    for (PetscInt k = 0; k < n; k++) rmin = PetscMin(rmin, rho[k]);
    PetscCall(DMSwarmRestoreField(pic->sw, "rho", NULL, NULL, (void **)&rho));
    PetscCall(MPIU_Allreduce(&rmin, &v[18], 1, MPIU_REAL, MPIU_MIN, comm));
  }
  PetscFunctionReturn(0);
}

/* room for at least n records (doubling: no allocation per step once there is room) */
static PetscErrorCode HistoryReserve(PICHistory h, PetscInt n)
{
  PetscFunctionBegin;
  if (n <= h->cap) PetscFunctionReturn(0);
  h->cap = PetscMax(256, 2 * h->cap);
  while (h->cap < n) h->cap *= 2;
  PetscCall(PetscRealloc((size_t)h->cap * h->ncol * sizeof(PetscReal), &h->rec));
  PetscFunctionReturn(0);
}

/* one line of the CSV file; %.17g: the values read back are the doubles of the datasets, bit
   for bit */
static void HistoryCSVLine(FILE *fp, PetscInt ncol, const PetscReal v[])
{
  fprintf(fp, "%" PetscInt_FMT, (PetscInt)v[0]);
  for (PetscInt c = 1; c < ncol; c++) fprintf(fp, ",%.17g", (double)v[c]);
  fprintf(fp, "\n");
}

/* one record of the current state: kept, and a line of the CSV file (collective) */
static PetscErrorCode HistoryRecord(PIC pic, PICHistory h)
{
  PetscReal *v;
  PetscInt   step;

  PetscFunctionBegin;
  PetscCall(PICGetTime(pic, NULL, &step));
  PetscCall(HistoryReserve(h, h->n + 1));
  v = h->rec + h->n * h->ncol;
  PetscCall(HistoryCompute(pic, h, v));
  h->laststep = step;
  h->n++;
  if (h->csv[0]) {
    /* rank 0 writes; a failed write (a full disk) stops the run on every rank */
    PetscBool ok  = PETSC_TRUE;
    int       err = 0;
    if (h->fp) {
      HistoryCSVLine(h->fp, h->ncol, v);
      if (ferror(h->fp) || fflush(h->fp)) {
        ok  = PETSC_FALSE;
        err = errno;
      }
    }
    PetscCallMPI(MPI_Bcast(&ok, 1, MPIU_BOOL, 0, PetscObjectComm((PetscObject)pic)));
    PetscCheck(ok, PetscObjectComm((PetscObject)pic), PETSC_ERR_FILE_WRITE, "cannot write -pic_history_csv '%s'%s%s", h->csv, err ? ": " : "", err ? strerror(err) : "");
  }
  PetscFunctionReturn(0);
}

/* the PIC monitor: the first step it sees, every interval-th step, the last step */
static PetscErrorCode HistoryMonitor(PIC pic, PetscInt step, PetscReal t, void *ctx)
{
  PICHistory h = (PICHistory)ctx;
  PetscBool  last;

  PetscFunctionBegin;
  if (step != h->curstep) {
    h->dtcur   = h->curstep < 0 ? 0 : t - h->tcur;
    h->tcur    = t;
    h->curstep = step;
  }
  PetscCall(PICMonitorIsLastStep(pic, step, t, &last));
  if (step != h->laststep && (h->laststep < 0 || step % h->interval == 0 || last)) PetscCall(HistoryRecord(pic, h));
  PetscFunctionReturn(0);
}

/* the options, in PICSetFromOptions()'s block */
PetscErrorCode PICHistorySetFromOptions(PIC pic, PetscOptionItems *PetscOptionsObject)
{
  static const char *words[] = {"1", "0", "true", "false", "yes", "no", "on", "off"};
  MPI_Comm           comm    = PetscOptionsObject->comm;
  PICHistory         h       = pic->history;
  PetscBool          keep = h ? h->keep : PETSC_FALSE, cset, iset, known = PETSC_FALSE;
  PetscInt           interval                = h ? h->interval : 1;
  char               csv[PETSC_MAX_PATH_LEN] = "", name[256];
  const char        *raw;

  PetscFunctionBegin;
  /* a value PETSc's boolean reader would refuse without naming the option, refused naming it */
  PetscCall(PetscOptionsFindPair(PetscOptionsObject->options, PetscOptionsObject->prefix, "-pic_history", &raw, &cset));
  if (cset && raw && raw[0]) {
    for (size_t i = 0; i < PETSC_STATIC_ARRAY_LENGTH(words) && !known; i++) PetscCall(PetscStrcasecmp(raw, words[i], &known));
    PetscCall(PICOptionName(PetscOptionsObject->prefix, "-pic_history", name, sizeof(name)));
    PetscCheck(known, comm, PETSC_ERR_ARG_WRONG, "%s %s: give 1 or 0 (true/false, yes/no, on/off), or no value for 1", name, raw);
  }
  PetscCall(PetscOptionsBool("-pic_history", "Keep a record of the run's totals and extrema every -pic_history_interval steps; the outputs get them under /history", "PICSetFromOptions", keep, &keep, NULL));
  PetscCall(PICOptionsPath(PetscOptionsObject, "-pic_history_csv", "CSV file of the history records, written as the run goes (none: no file)", "PICSetFromOptions", h ? h->csv : "", csv, sizeof(csv), &cset, "a file name, or none for no file"));
  if (cset) {
    /* as -pic_output none: the word, not a file named "none" (a restart's way to drop the
       checkpoint's CSV file) */
    PetscBool none;
    PetscCall(PetscStrcasecmp(csv, "none", &none));
    if (none) csv[0] = 0;
  }
  PetscCall(PICOptionsInt(PetscOptionsObject, "-pic_history_interval", "a history record every this many steps (and the first and the last step)", "PICSetFromOptions", &interval, &iset, "need >= 1 steps"));
  PetscCall(PICOptionName(PetscOptionsObject->prefix, "-pic_history_interval", name, sizeof(name)));
  PetscCheck(interval >= 1, comm, PETSC_ERR_ARG_OUTOFRANGE, "%s %" PetscInt_FMT " is out of range: need >= 1 steps", name, interval);
  if (!cset) PetscCall(PetscStrncpy(csv, h ? h->csv : "", sizeof(csv)));
  if (!keep && !csv[0]) {
    /* a restart has the checkpoint's options below its own: its -pic_history_interval may be
       the checkpoint run's, left over when the restart turns the history off */
    PetscCheck(!iset || pic->rs.file[0], comm, PETSC_ERR_ARG_WRONGSTATE, "%s needs -pic_history or -pic_history_csv FILE", name);
    PetscCall(PICHistoryDestroy(pic));
    PetscFunctionReturn(0);
  }
  if (!pic->history) PetscCall(PetscNew(&pic->history));
  h           = pic->history;
  h->keep     = keep;
  h->interval = interval;
  PetscCall(PetscStrncpy(h->csv, csv, sizeof(h->csv)));
  PetscFunctionReturn(0);
}

/* The columns of a history: ncol of names (the particle densities' last column only with
   them). For the restart's check of a checkpoint's records (restart_check.c). */
PetscErrorCode PICHistoryColumnNames(PetscBool particledensity, PetscInt *ncol, const char *const **names)
{
  PetscFunctionBegin;
  *ncol  = particledensity ? PIC_HISTORY_MAXCOL : PIC_HISTORY_MAXCOL - 1;
  *names = PICHistoryColumns;
  PetscFunctionReturn(0);
}

/* Rank 0: the CSV file written anew, with its header and the records so far (a restart's), under
   a temporary name of its own beside its target (symbolic links followed, as the other files are
   written: fileio.c), synced and renamed over the target, then kept open for the run's records:
   the file holds one run's records, never the end of another's. 0 or an errno. */
static int HistoryWriteCSV(PICHistory h, const char target[])
{
  char  tmp[PETSC_MAX_PATH_LEN];
  int   err, slot = -1;
  FILE *fp = NULL;

  err = PICFileTempCreate(target, tmp, sizeof(tmp));
  if (err) return err;
  slot = PICFileTempRegister(tmp); /* removed if the program ends before the rename */
  fp   = fopen(tmp, "w");
  if (!fp) err = errno ? errno : EIO;
  if (fp) {
    for (PetscInt c = 0; c < h->ncol; c++) fprintf(fp, "%s%s", c ? "," : "", PICHistoryColumns[c]);
    fprintf(fp, "\n");
    for (PetscInt r = 0; r < h->n; r++) HistoryCSVLine(fp, h->ncol, h->rec + r * h->ncol);
    if (ferror(fp) || fflush(fp) || fsync(fileno(fp))) err = errno ? errno : EIO;
  }
  if (!err && rename(tmp, target)) err = errno ? errno : EIO;
  if (!err) {
    char dir[PETSC_MAX_PATH_LEN];
    int  fd;
    PICFileDirName(target, dir, sizeof(dir));
    fd = open(dir, O_RDONLY);
    if (fd >= 0) {
      (void)fsync(fd);
      (void)close(fd);
    }
    h->fp = fp;
  } else {
    if (fp) (void)fclose(fp);
    (void)unlink(tmp);
  }
  PICFileTempForget(slot);
  return err;
}

/* at set-up, once the first state exists (a restart's records restored): the CSV file checked
   and written with its header and those records (rank 0), the monitor installed */
PetscErrorCode PICHistorySetUp(PIC pic)
{
  MPI_Comm    comm = PetscObjectComm((PetscObject)pic);
  PICHistory  h    = pic->history;
  PetscMPIInt rank, size;
  PetscInt    ncol;
  int         err = 0;

  PetscFunctionBegin;
  if (!h || h->installed) PetscFunctionReturn(0);
  PetscCallMPI(MPI_Comm_rank(comm, &rank));
  PetscCallMPI(MPI_Comm_size(comm, &size));
  ncol = (pic->sw && PICGetParticleMethod(pic)->individual) ? PIC_HISTORY_MAXCOL : PIC_HISTORY_MAXCOL - 1;
  if (h->restored) {
    PetscCheck(h->ncol == ncol, comm, PETSC_ERR_FILE_UNEXPECTED, "-pic_restart '%s': its history has %" PetscInt_FMT " columns, this run's %" PetscInt_FMT ": restart with the checkpoint's scheme", pic->rs.file, h->ncol, ncol);
  } else {
    h->ncol     = ncol;
    h->laststep = h->curstep = -1;
  }
  PetscCall(PetscMalloc1(6 * (size_t)size, &h->gather));
  if (h->csv[0]) {
    char target[PETSC_MAX_PATH_LEN];
    PetscCall(PICFileCheckWritable(pic, "-pic_history_csv", h->csv, target, sizeof(target)));
    if (!rank) err = HistoryWriteCSV(h, target);
    PetscCallMPI(MPI_Bcast(&err, 1, MPI_INT, 0, comm));
    PetscCheck(!err, comm, PETSC_ERR_FILE_OPEN, "cannot write -pic_history_csv '%s': %s", h->csv, strerror(err));
  }
  PetscCall(PICMonitorSet(pic, HistoryMonitor, h, NULL));
  h->installed = PETSC_TRUE;
  PetscFunctionReturn(0);
}

/* before an output is written (collective): a record of the current state if it has none yet;
   the size of the datasets (bytes) and their number added to *bytes and *nd */
PetscErrorCode PICHistoryPrepareOutput(PIC pic, PetscInt64 *bytes, PetscInt *nd)
{
  PICHistory h = pic->history;
  PetscInt   step;

  PetscFunctionBegin;
  if (!h || !h->installed) PetscFunctionReturn(0);
  PetscCall(PICGetTime(pic, NULL, &step));
  if (step != h->laststep) PetscCall(HistoryRecord(pic, h));
  if (!h->keep) PetscFunctionReturn(0);
  if (bytes) *bytes += 8 * (PetscInt64)h->n * h->ncol;
  if (nd) *nd += h->ncol;
  PetscFunctionReturn(0);
}

/* the kept records as one 1D dataset per column under group (an existing group of that name is
   replaced); rank 0's values, through a Vec whose entries are all on rank 0. Collective. */
PetscErrorCode PICHistoryViewHDF5(PIC pic, PetscViewer v, const char group[])
{
  PICHistory  h    = pic->history;
  MPI_Comm    comm = PetscObjectComm((PetscObject)pic);
  PetscMPIInt rank;
  hid_t       f;
  Vec         col;

  PetscFunctionBegin;
  if (!h || !h->keep || !h->n) PetscFunctionReturn(0);
  PetscCallMPI(MPI_Comm_rank(comm, &rank));
  PetscCall(PetscViewerHDF5GetFileId(v, &f));
  {
    /* a restart's series holds the history of the run before it: replaced by this one */
    char   path[PETSC_MAX_PATH_LEN];
    htri_t exists = 1;
    PetscCall(PetscStrncpy(path, group, sizeof(path)));
    /* level by level: H5Lexists() needs the parents to exist */
    for (char *p = path + 1; exists > 0 && p;) {
      p = strchr(p, '/');
      if (p) *p = 0;
      exists = H5Lexists(f, path, H5P_DEFAULT);
      PetscCheck(exists >= 0, PETSC_COMM_SELF, PETSC_ERR_FILE_WRITE, "HDF5 could not look up %s", path);
      if (p) *p++ = '/';
    }
    if (exists > 0) PetscCheck(H5Ldelete(f, group, H5P_DEFAULT) >= 0, PETSC_COMM_SELF, PETSC_ERR_FILE_WRITE, "HDF5 could not replace %s", group);
  }
  PetscCall(VecCreateMPI(comm, rank ? 0 : h->n, PETSC_DETERMINE, &col));
  PetscCall(PetscViewerHDF5PushGroup(v, group));
  for (PetscInt c = 0; c < h->ncol; c++) {
    PetscScalar *a;
    PetscCall(VecGetArray(col, &a));
    if (!rank)
      for (PetscInt r = 0; r < h->n; r++) a[r] = h->rec[r * h->ncol + c];
    PetscCall(VecRestoreArray(col, &a));
    PetscCall(PetscObjectSetName((PetscObject)col, PICHistoryColumns[c]));
    PetscCall(VecView(col, v));
  }
  PetscCall(PetscViewerHDF5PopGroup(v));
  PetscCall(VecDestroy(&col));
  PetscFunctionReturn(0);
}

/* at the end of the time series (collective): the current state recorded, the records under
   /picgas/history of the series file */
PetscErrorCode PICHistoryViewSeries(PIC pic, PetscViewer v)
{
  PetscFunctionBegin;
  PetscCall(PICHistoryPrepareOutput(pic, NULL, NULL));
  PetscCall(PICHistoryViewHDF5(pic, v, "/picgas/history"));
  PetscFunctionReturn(0);
}

/*
   PICHistoryRestore - a restart's records (restart.c, after restart_check.c checked them): the n
   records of ncol values of the checkpoint at step, record by record, the last of that step. The
   one of the checkpoint's step stays only if this run's schedule has it (step a multiple of
   -pic_history_interval, which the restart may change, or the only record): else the run without
   the stop has none there. The monitor continues from that step with the length of the step
   before it (the last record's dt). n = 0 (a checkpoint without records: written without the
   history options or by an older picgas): the history starts at the checkpoint's step, as a
   history added by the restart does. Collective (no communication).
*/
PetscErrorCode PICHistoryRestore(PIC pic, PetscInt step, PetscInt n, PetscInt ncol, const PetscReal rec[])
{
  PICHistory h = pic->history;
  PetscInt   keep;

  PetscFunctionBegin;
  if (!h) PetscFunctionReturn(0);
  if (!n) {
    PetscCall(PetscInfo(pic, "-pic_restart %s holds no history records (written without -pic_history and -pic_history_csv, or by an older picgas): the history starts at its step %" PetscInt_FMT "\n", pic->rs.file, step));
    PetscFunctionReturn(0);
  }
  keep    = (n > 1 && step % h->interval) ? n - 1 : n;
  h->ncol = ncol;
  PetscCall(HistoryReserve(h, keep + 1));
  PetscCall(PetscArraycpy(h->rec, rec, keep * ncol));
  h->n        = keep;
  h->laststep = (PetscInt)h->rec[(keep - 1) * ncol];
  h->curstep  = step;
  h->tcur     = rec[(n - 1) * ncol + 1];
  h->dtcur    = rec[(n - 1) * ncol + 2];
  h->restored = PETSC_TRUE;
  PetscCall(PetscInfo(pic, "history: %" PetscInt_FMT " records of -pic_restart %s kept, steps %" PetscInt_FMT " to %" PetscInt_FMT "%s\n", keep, pic->rs.file, (PetscInt)h->rec[0], h->laststep, keep < n ? " (the record of its step is not on this run's -pic_history_interval)" : ""));
  PetscFunctionReturn(0);
}

/*
   PICHistoryCheckpointPrepare - before a checkpoint of the current step is written (collective):
   the record the monitor makes at this step if it is due (the checkpoint after a step comes
   before the step's monitors), then, if the last record is not of this step, one of its state
   for the checkpoint only (not kept: the schedule has none here), so that the checkpoint's
   records end at its step with the step's length; the checksums of the columns (every rank has
   the same records); their size and number added to *bytes and *nd.
*/
PetscErrorCode PICHistoryCheckpointPrepare(PIC pic, PetscInt64 *bytes, PetscInt *nd)
{
  PICHistory h = pic->history;
  PetscReal  t;
  PetscInt   step;

  PetscFunctionBegin;
  if (!h) PetscFunctionReturn(0);
  h->ckn = 0;
  if (!h->installed) PetscFunctionReturn(0);
  PetscCall(PICGetTime(pic, &t, &step));
  PetscCall(HistoryMonitor(pic, step, t, h));
  PetscCall(HistoryReserve(h, h->n + 1));
  h->ckn = h->n;
  if (h->laststep != step) PetscCall(HistoryCompute(pic, h, h->rec + h->ckn++ * h->ncol));
  for (PetscInt c = 0; c < h->ncol; c++) {
    uint64_t sum = 0;
    for (PetscInt r = 0; r < h->ckn; r++) sum = ChecksumAdd(sum, &h->rec[r * h->ncol + c], 1, r);
    PetscCall(PetscSNPrintf(h->ckhex[c], sizeof(h->ckhex[c]), "%016llx", (unsigned long long)sum));
  }
  *bytes += 8 * (PetscInt64)h->ckn * h->ncol;
  *nd += h->ncol;
  PetscFunctionReturn(0);
}

/* PICHistoryCheckpointWrite - the records of PICHistoryCheckpointPrepare() into the open
   checkpoint: /checkpoint/history/<column>, rank 0's values, each with its checksum. Collective. */
PetscErrorCode PICHistoryCheckpointWrite(PIC pic, PetscViewer v)
{
  PICHistory  h    = pic->history;
  MPI_Comm    comm = PetscObjectComm((PetscObject)pic);
  PetscMPIInt rank;
  Vec         col;

  PetscFunctionBegin;
  if (!h || !h->ckn) PetscFunctionReturn(0);
  PetscCallMPI(MPI_Comm_rank(comm, &rank));
  PetscCall(VecCreateMPI(comm, rank ? 0 : h->ckn, PETSC_DETERMINE, &col));
  for (PetscInt c = 0; c < h->ncol; c++) {
    PetscScalar *a;
    PetscCall(VecGetArray(col, &a));
    if (!rank)
      for (PetscInt r = 0; r < h->ckn; r++) a[r] = h->rec[r * h->ncol + c];
    PetscCall(VecRestoreArray(col, &a));
    PetscCall(ViewWithChecksum(v, col, "/checkpoint/history", PICHistoryColumns[c], PETSC_FALSE, h->ckhex[c]));
  }
  PetscCall(VecDestroy(&col));
  PetscFunctionReturn(0);
}

/* PICDestroy() (and options that switch it off): the CSV file closed, the records freed */
PetscErrorCode PICHistoryDestroy(PIC pic)
{
  PICHistory h = pic->history;

  PetscFunctionBegin;
  if (!h) PetscFunctionReturn(0);
  if (h->fp) (void)fclose(h->fp);
  PetscCall(PetscFree(h->rec));
  PetscCall(PetscFree(h->gather));
  PetscCall(PetscFree(pic->history));
  PetscFunctionReturn(0);
}

/* the history's CSV file ("": none), NULL without a history */
const char *PICHistoryCSVFile(PIC pic)
{
  return pic->history ? pic->history->csv : NULL;
}
