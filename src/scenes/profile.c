/*
   profile - initial data from a file: the columns x, rho, u, p of a CSV or HDF5 file.

   Options:
+  -pic_profile FILE                 - the file: CSV (a header line naming the columns, then one
                                       row per point or cell, comma-separated) or HDF5 (.h5, .hdf5:
                                       one 1D dataset per column at the root)
-  -pic_profile_values point|average - what the numbers are, said explicitly (no default):
                                       point: values at the points x (columns x rho u p), the
                                       profile between them the linear interpolant;
                                       average: cell averages (columns x_left x_right rho u p,
                                       contiguous cells), the profile constant in each cell

   The domain is the file's, [first x, last x] (point) or [first x_left, last x_right] (average),
   unless -pic_domain sets one inside it. The ends are walls unless -pic_bc_left/-pic_bc_right say
   otherwise; the final time is -pic_ts_max_time (default 0.2); gamma 1.4 (-pic_gamma), 200
   cells, viscosity (0.5, 2), the EOS by -pic_eos. No exact solution (-pic_reference takes a
   picgas output). Every value is checked when the file is read: x strictly increasing, cells
   contiguous, rho > 0, p > 0, all finite; an error names the file, the row and the column.

   The particles take the profile's value at their positions (as every scene's); with averages on
   cells that are not the grid's, a grid cell that straddles two file cells gets their mix.

   Several materials (-pic_materials): a column "material" gives each row's material, by name
   (CSV) or by its index in -pic_materials (CSV or an integer HDF5 dataset /material). A point
   takes the material of the row nearest to it (point values) or of its cell (averages), and its
   pressure becomes an energy by that material's EOS.
*/
#include "../picimpl.h"
#include <ctype.h>
#include <errno.h>
#include <strings.h>
#include <petscviewerhdf5.h>

typedef enum {
  PROFILE_UNSET,
  PROFILE_POINT,
  PROFILE_AVERAGE
} ProfileKind;
static const char *const ProfileKinds[] = {"unset", "point", "average", "ProfileKind", "PROFILE_", NULL};

typedef struct {
  char        file[PETSC_MAX_PATH_LEN];
  ProfileKind kind;
  PetscInt    n;             /* points or cells */
  PetscReal  *x, *xr, *w[3]; /* x (point) or x_left, x_right (average); rho, u, p */
  PetscBool   domainset;     /* -pic_domain given: the profile must cover it */
  char (*mat)[32];           /* the material column as given (a name or an index), or NULL */
} ProfileCtx;

static PetscErrorCode ProfileFree(ProfileCtx *pc)
{
  PetscFunctionBegin;
  PetscCall(PetscFree(pc->x));
  PetscCall(PetscFree(pc->xr));
  for (int q = 0; q < 3; q++) PetscCall(PetscFree(pc->w[q]));
  PetscCall(PetscFree(pc->mat));
  pc->n = 0;
  PetscFunctionReturn(0);
}

/* the columns the kind needs, in this order: x rho u p, or x_left x_right rho u p */
static const char *const ColsPoint[] = {"x", "rho", "u", "p"}, *const ColsAverage[] = {"x_left", "x_right", "rho", "u", "p"};

/* the arrays of column c */
static PetscReal **ProfileColumn(ProfileCtx *pc, int c)
{
  if (pc->kind == PROFILE_POINT) return c == 0 ? &pc->x : &pc->w[c - 1];
  return c == 0 ? &pc->x : (c == 1 ? &pc->xr : &pc->w[c - 2]);
}

/* one CSV field: trimmed; returns the next field start (NULL at the end of the line) */
static char *NextField(char *s, char **field)
{
  char *e;
  while (*s == ' ' || *s == '\t') s++;
  *field = s;
  e      = strchr(s, ',');
  if (e) *e = 0;
  {
    char *t = s + strlen(s);
    while (t > s && isspace((unsigned char)t[-1])) *--t = 0;
  }
  return e ? e + 1 : NULL;
}

/* reads a CSV file (every rank reads it: initial profiles are small) */
static PetscErrorCode ProfileReadCSV(MPI_Comm comm, ProfileCtx *pc)
{
  const char *const *want = pc->kind == PROFILE_POINT ? ColsPoint : ColsAverage;
  const int          nw   = pc->kind == PROFILE_POINT ? 4 : 5;
  int                where[8], ncol = 0, wmat = -1;
  FILE              *fp;
  char               line[4096];
  PetscInt           row = 0, cap = 0, lineno = 0;

  PetscFunctionBegin;
  fp = fopen(pc->file, "r");
  PetscCheck(fp, comm, PETSC_ERR_FILE_OPEN, "-pic_profile %s: cannot open the file (%s)", pc->file, strerror(errno));
  {
    /* no NUL byte: the C strings of the lines below end at one, so a row that begins with it
       read as a blank line and was dropped without a word */
    char      buf[4096];
    size_t    n;
    long long at = 0;
    while ((n = fread(buf, 1, sizeof(buf), fp)) > 0) {
      const char *z = memchr(buf, 0, n);
      if (z) {
        fclose(fp);
        SETERRQ(comm, PETSC_ERR_FILE_UNEXPECTED, "-pic_profile %s: byte %lld is a NUL (a binary file?): give a CSV text file, or an HDF5 file named .h5", pc->file, at + (long long)(z - buf) + 1);
      }
      at += (long long)n;
    }
    rewind(fp);
  }
  /* the header: the names of the columns, in any order, each needed one once */
  for (int c = 0; c < nw; c++) where[c] = -1;
  while (fgets(line, sizeof(line), fp)) {
    lineno++;
    if (line[0] == '#' || strspn(line, " \t\r\n") == strlen(line)) continue;
    break;
  }
  if (feof(fp) && !lineno) {
    fclose(fp);
    SETERRQ(comm, PETSC_ERR_FILE_UNEXPECTED, "-pic_profile %s: the file is empty; need a header line (%s) and at least two rows", pc->file, pc->kind == PROFILE_POINT ? "x,rho,u,p" : "x_left,x_right,rho,u,p");
  }
  {
    char *s = line, *f;
    do {
      s = NextField(s, &f);
      for (int c = 0; c < nw; c++)
        if (!strcmp(f, want[c])) {
          if (where[c] >= 0) {
            fclose(fp);
            SETERRQ(comm, PETSC_ERR_FILE_UNEXPECTED, "-pic_profile %s line %" PetscInt_FMT ": the column %s appears twice", pc->file, lineno, want[c]);
          }
          where[c] = ncol;
        }
      if (!strcmp(f, "material")) {
        if (wmat >= 0) {
          fclose(fp);
          SETERRQ(comm, PETSC_ERR_FILE_UNEXPECTED, "-pic_profile %s line %" PetscInt_FMT ": the column material appears twice", pc->file, lineno);
        }
        wmat = ncol;
      }
      ncol++;
    } while (s);
    for (int c = 0; c < nw; c++)
      if (where[c] < 0) {
        fclose(fp);
        SETERRQ(comm, PETSC_ERR_FILE_UNEXPECTED, "-pic_profile %s line %" PetscInt_FMT ": no column %s in the header; -pic_profile_values %s needs the columns %s", pc->file, lineno, want[c], ProfileKinds[pc->kind], pc->kind == PROFILE_POINT ? "x,rho,u,p" : "x_left,x_right,rho,u,p");
      }
  }
  /* the rows */
  while (fgets(line, sizeof(line), fp)) {
    char     *s = line, *f;
    PetscReal v[8];
    int       got = 0, col = 0;
    lineno++;
    if (line[0] == '#' || strspn(line, " \t\r\n") == strlen(line)) continue;
    if (row == cap) {
      cap = PetscMax(64, 2 * cap);
      for (int c = 0; c < nw; c++) PetscCall(PetscRealloc(cap * sizeof(PetscReal), ProfileColumn(pc, c)));
      if (wmat >= 0) PetscCall(PetscRealloc(cap * sizeof(*pc->mat), &pc->mat));
    }
    do {
      s = NextField(s, &f);
      for (int c = 0; c < nw; c++)
        if (where[c] == col) {
          char *end;
          v[c] = strtod(f, &end);
          if (end == f || *end || !isfinite(v[c])) {
            fclose(fp);
            SETERRQ(comm, PETSC_ERR_FILE_UNEXPECTED, "-pic_profile %s line %" PetscInt_FMT ": column %s is '%s', not a finite number", pc->file, lineno, want[c], f);
          }
          got++;
        }
      if (col == wmat) {
        if (!f[0] || strlen(f) >= sizeof(pc->mat[0])) {
          fclose(fp);
          SETERRQ(comm, PETSC_ERR_FILE_UNEXPECTED, "-pic_profile %s line %" PetscInt_FMT ": column material is '%s': need a material's name or index", pc->file, lineno, f);
        }
        PetscCall(PetscStrncpy(pc->mat[row], f, sizeof(pc->mat[row])));
      }
      col++;
    } while (s);
    if (got != nw || col != ncol) {
      fclose(fp);
      SETERRQ(comm, PETSC_ERR_FILE_UNEXPECTED, "-pic_profile %s line %" PetscInt_FMT ": %d fields where the header has %d", pc->file, lineno, col, ncol);
    }
    for (int c = 0; c < nw; c++) (*ProfileColumn(pc, c))[row] = v[c];
    row++;
  }
  fclose(fp);
  pc->n = row;
  PetscFunctionReturn(0);
}

/* reads an HDF5 file: a 1D dataset per column at the root */
static PetscErrorCode ProfileReadHDF5(MPI_Comm comm, ProfileCtx *pc)
{
  const char *const *want = pc->kind == PROFILE_POINT ? ColsPoint : ColsAverage;
  const int          nw   = pc->kind == PROFILE_POINT ? 4 : 5;
  PetscViewer        v;

  PetscFunctionBegin;
  {
    /* a regular file (a FIFO would block HDF5's open) that is HDF5 (else HDF5's open prints its
       error stack): checked first, with HDF5's messages off; every rank reads the same file */
    FILE       *fp = NULL;
    char        why[2 * PETSC_MAX_PATH_LEN];
    int         err = PICFileOpenInput("-pic_profile", pc->file, 0, "a CSV or HDF5 file", &fp, why, sizeof(why));
    H5E_auto2_t func;
    void       *data;
    htri_t      is;
    if (fp) (void)fclose(fp);
    PetscCheck(err >= 0, comm, PETSC_ERR_FILE_OPEN, "%s", why);
    PetscCheck(!err, comm, PETSC_ERR_FILE_OPEN, "cannot read -pic_profile '%s': %s", pc->file, strerror(err));
    H5Eget_auto2(H5E_DEFAULT, &func, &data);
    H5Eset_auto2(H5E_DEFAULT, NULL, NULL);
    is = H5Fis_hdf5(pc->file);
    H5Eset_auto2(H5E_DEFAULT, func, data);
    PetscCheck(is > 0, comm, PETSC_ERR_FILE_UNEXPECTED, "-pic_profile '%s' is not an HDF5 file (its name ends in .h5 or .hdf5): give an HDF5 file with a 1D dataset per column, or a CSV file", pc->file);
  }
  PetscCall(PetscViewerHDF5Open(PETSC_COMM_SELF, pc->file, FILE_MODE_READ, &v));
  for (int c = 0; c < nw; c++) {
    char             path[64];
    PetscBool        has;
    Vec              col;
    PetscInt         n;
    const PetscReal *a;
    PetscCall(PetscSNPrintf(path, sizeof(path), "/%s", want[c]));
    PetscCall(PetscViewerHDF5HasDataset(v, path, &has));
    if (!has) {
      PetscCall(PetscViewerDestroy(&v));
      SETERRQ(comm, PETSC_ERR_FILE_UNEXPECTED, "-pic_profile %s: no dataset /%s; -pic_profile_values %s needs the datasets %s at the root", pc->file, want[c], ProfileKinds[pc->kind], pc->kind == PROFILE_POINT ? "/x /rho /u /p" : "/x_left /x_right /rho /u /p");
    }
    PetscCall(VecCreate(PETSC_COMM_SELF, &col));
    PetscCall(PetscObjectSetName((PetscObject)col, path));
    PetscCall(VecLoad(col, v));
    PetscCall(VecGetSize(col, &n));
    if (c == 0) pc->n = n;
    if (n != pc->n) {
      PetscCall(VecDestroy(&col));
      PetscCall(PetscViewerDestroy(&v));
      SETERRQ(comm, PETSC_ERR_FILE_UNEXPECTED, "-pic_profile %s: /%s has %" PetscInt_FMT " values, /%s %" PetscInt_FMT ": every column needs the same number", pc->file, want[c], n, want[0], pc->n);
    }
    PetscCall(PetscMalloc1(PetscMax(n, 1), ProfileColumn(pc, c)));
    PetscCall(VecGetArrayRead(col, &a));
    PetscCall(PetscArraycpy(*ProfileColumn(pc, c), a, n));
    PetscCall(VecRestoreArrayRead(col, &a));
    PetscCall(VecDestroy(&col));
  }
  {
    /* the optional material column: indices (read as numbers, checked whole below) */
    PetscBool has;
    PetscCall(PetscViewerHDF5HasDataset(v, "/material", &has));
    if (has) {
      Vec              col;
      PetscInt         n;
      const PetscReal *a;
      PetscCall(VecCreate(PETSC_COMM_SELF, &col));
      PetscCall(PetscObjectSetName((PetscObject)col, "/material"));
      PetscCall(VecLoad(col, v));
      PetscCall(VecGetSize(col, &n));
      if (n != pc->n) {
        PetscCall(VecDestroy(&col));
        PetscCall(PetscViewerDestroy(&v));
        SETERRQ(comm, PETSC_ERR_FILE_UNEXPECTED, "-pic_profile %s: /material has %" PetscInt_FMT " values, /%s %" PetscInt_FMT ": every column needs the same number", pc->file, n, want[0], pc->n);
      }
      PetscCall(PetscMalloc1(PetscMax(n, 1), &pc->mat));
      PetscCall(VecGetArrayRead(col, &a));
      for (PetscInt i = 0; i < n; i++) {
        if (!(a[i] >= 0 && a[i] == PetscFloorReal(a[i]) && a[i] < 1e6)) {
          PetscCall(VecRestoreArrayRead(col, &a));
          PetscCall(VecDestroy(&col));
          PetscCall(PetscViewerDestroy(&v));
          SETERRQ(comm, PETSC_ERR_FILE_UNEXPECTED, "-pic_profile %s: /material[%" PetscInt_FMT "] = %g is not a material index (0, 1, ...)", pc->file, i, (double)a[i]);
        }
        PetscCall(PetscSNPrintf(pc->mat[i], sizeof(pc->mat[i]), "%d", (int)a[i]));
      }
      PetscCall(VecRestoreArrayRead(col, &a));
      PetscCall(VecDestroy(&col));
    }
  }
  PetscCall(PetscViewerDestroy(&v));
  PetscFunctionReturn(0);
}

/* the checks of every value (row numbers from 1, the data rows) */
static PetscErrorCode ProfileCheck(MPI_Comm comm, ProfileCtx *pc)
{
  const char *what = pc->kind == PROFILE_POINT ? "point" : "cell";

  PetscFunctionBegin;
  PetscCheck(pc->n >= (pc->kind == PROFILE_POINT ? 2 : 1), comm, PETSC_ERR_FILE_UNEXPECTED, "-pic_profile %s: %" PetscInt_FMT " %ss; need at least %s", pc->file, pc->n, what, pc->kind == PROFILE_POINT ? "two points" : "one cell");
  for (PetscInt i = 0; i < pc->n; i++) {
    PetscCheck(isfinite(pc->x[i]) && (pc->kind == PROFILE_POINT || isfinite(pc->xr[i])), comm, PETSC_ERR_FILE_UNEXPECTED, "-pic_profile %s: %s %" PetscInt_FMT ": a position is not finite", pc->file, what, i + 1);
    PetscCheck(isfinite(pc->w[0][i]) && pc->w[0][i] > 0, comm, PETSC_ERR_FILE_UNEXPECTED, "-pic_profile %s: %s %" PetscInt_FMT ": rho = %g; need rho > 0", pc->file, what, i + 1, (double)pc->w[0][i]);
    PetscCheck(isfinite(pc->w[1][i]), comm, PETSC_ERR_FILE_UNEXPECTED, "-pic_profile %s: %s %" PetscInt_FMT ": u = %g is not finite", pc->file, what, i + 1, (double)pc->w[1][i]);
    PetscCheck(isfinite(pc->w[2][i]) && pc->w[2][i] > 0, comm, PETSC_ERR_FILE_UNEXPECTED, "-pic_profile %s: %s %" PetscInt_FMT ": p = %g; need p > 0", pc->file, what, i + 1, (double)pc->w[2][i]);
    if (pc->kind == PROFILE_POINT) PetscCheck(i == 0 || pc->x[i] > pc->x[i - 1], comm, PETSC_ERR_FILE_UNEXPECTED, "-pic_profile %s: point %" PetscInt_FMT ": x = %.17g is not above the point before (%.17g); x must increase strictly", pc->file, i + 1, (double)pc->x[i], (double)pc->x[i - 1]);
    else {
      PetscCheck(pc->xr[i] > pc->x[i], comm, PETSC_ERR_FILE_UNEXPECTED, "-pic_profile %s: cell %" PetscInt_FMT ": x_right = %.17g is not above x_left = %.17g", pc->file, i + 1, (double)pc->xr[i], (double)pc->x[i]);
      PetscCheck(i == 0 || pc->x[i] == pc->xr[i - 1], comm, PETSC_ERR_FILE_UNEXPECTED, "-pic_profile %s: cell %" PetscInt_FMT ": x_left = %.17g is not the x_right of the cell before (%.17g); the cells must be contiguous and in order", pc->file, i + 1, (double)pc->x[i], (double)pc->xr[i - 1]);
    }
  }
  PetscFunctionReturn(0);
}

/* the profile's value at x: point: linear between the points; average: the cell's */
static PetscErrorCode ProfileInitial(PIC pic, PetscInt n, const PetscReal x[], PetscReal rho[], PetscReal u[], PetscReal e[], void *ctx)
{
  ProfileCtx *pc = (ProfileCtx *)ctx;
  PetscReal   xmin, xmax;

  PetscFunctionBegin;
  PetscCheck(pc->n, PetscObjectComm((PetscObject)pic), PETSC_ERR_ARG_WRONGSTATE, "-pic_scene profile needs -pic_profile FILE and -pic_profile_values point|average");
  PetscCall(PICGetDomain(pic, &xmin, &xmax));
  {
    const PetscReal lo = pc->x[0], hi = pc->kind == PROFILE_POINT ? pc->x[pc->n - 1] : pc->xr[pc->n - 1];
    PetscCheck(xmin >= lo && xmax <= hi, PetscObjectComm((PetscObject)pic), PETSC_ERR_ARG_OUTOFRANGE, "-pic_profile %s covers [%g, %g], the domain is [%g, %g] (-pic_domain): the profile must cover the domain", pc->file, (double)lo, (double)hi, (double)xmin, (double)xmax);
  }
  for (PetscInt k = 0; k < n; k++) {
    /* the point interval [x_j, x_j+1] (j < n - 1) or the cell [x_left_j, x_right_j) of x[k]: the
       last j whose left end is <= x[k] (the first at or left of the domain's start) */
    const PetscInt m  = pc->kind == PROFILE_POINT ? pc->n - 1 : pc->n;
    PetscInt       lo = 0, hi = m - 1;
    while (lo < hi) {
      const PetscInt mid = (lo + hi + 1) / 2;
      if (pc->x[mid] <= x[k]) lo = mid;
      else hi = mid - 1;
    }
    if (pc->kind == PROFILE_POINT) {
      const PetscInt  j = lo;
      const PetscReal s = (x[k] - pc->x[j]) / (pc->x[j + 1] - pc->x[j]);
      rho[k]            = pc->w[0][j] + s * (pc->w[0][j + 1] - pc->w[0][j]);
      u[k]              = pc->w[1][j] + s * (pc->w[1][j + 1] - pc->w[1][j]);
      e[k]              = pc->w[2][j] + s * (pc->w[2][j + 1] - pc->w[2][j]); /* the pressure, turned into e below */
    } else {
      rho[k] = pc->w[0][lo];
      u[k]   = pc->w[1][lo];
      e[k]   = pc->w[2][lo];
    }
  }
  PetscCall(PICEOSComputeEnergy(pic, n, rho, e, e));
  PetscFunctionReturn(0);
}

/* the row of x[k]: the interval's (point values: of the nearest of its two points) or the cell's */
static PetscInt ProfileRow(const ProfileCtx *pc, PetscReal x)
{
  const PetscInt m  = pc->kind == PROFILE_POINT ? pc->n - 1 : pc->n;
  PetscInt       lo = 0, hi = m - 1;
  while (lo < hi) {
    const PetscInt mid = (lo + hi + 1) / 2;
    if (pc->x[mid] <= x) lo = mid;
    else hi = mid - 1;
  }
  if (pc->kind == PROFILE_POINT && x - pc->x[lo] > pc->x[lo + 1] - x) lo++;
  return lo;
}

/* the materials of the points: each row's by name or index */
static PetscErrorCode ProfileMaterials(PIC pic, PetscInt n, const PetscReal x[], PetscInt mat[], void *ctx)
{
  ProfileCtx *pc = (ProfileCtx *)ctx;
  PetscInt    nm, last = -1, lastm = 0;

  PetscFunctionBegin;
  PetscCall(PICGetNumberOfMaterials(pic, &nm));
  for (PetscInt k = 0; k < n; k++) {
    const PetscInt r = ProfileRow(pc, x[k]);
    if (r != last) {
      char *end;
      long  idx = strtol(pc->mat[r], &end, 10);
      if (!*end && end != pc->mat[r]) {
        PetscCheck(idx >= 0 && idx < nm, PETSC_COMM_SELF, PETSC_ERR_FILE_UNEXPECTED, "-pic_profile %s: row %" PetscInt_FMT " has material %ld: the run has %" PetscInt_FMT " materials (-pic_materials), indices 0 to %" PetscInt_FMT, pc->file, r + 1, idx, nm, nm - 1);
        lastm = (PetscInt)idx;
      } else PetscCall(PICGetMaterialIndex(pic, pc->mat[r], &lastm));
      last = r;
    }
    mat[k] = lastm;
  }
  PetscFunctionReturn(0);
}

static PetscErrorCode ProfileDestroy(void *ctx)
{
  PetscFunctionBegin;
  PetscCall(ProfileFree((ProfileCtx *)ctx));
  PetscCall(PetscFree(ctx));
  PetscFunctionReturn(0);
}

static PetscErrorCode ProfileSetFromOptions(PIC pic, PetscOptionItems *PetscOptionsObject, void *ctx)
{
  ProfileCtx *pc                       = (ProfileCtx *)ctx;
  char        file[PETSC_MAX_PATH_LEN] = "", kind[32] = "";
  PetscBool   fset, kset, dset;

  PetscFunctionBegin;
  PetscOptionsHeadBegin(PetscOptionsObject, "Profile scene options");
  PetscCall(PICOptionsPath(PetscOptionsObject, "-pic_profile", "The initial profile: a CSV or HDF5 file with the columns x,rho,u,p (point values) or x_left,x_right,rho,u,p (cell averages)", "PICSetScene", pc->file, file, sizeof(file), &fset, "a CSV or HDF5 file"));
  PetscCall(PICOptionsString(PetscOptionsObject, "-pic_profile_values", "What the profile's numbers are: point (values at x, linear between) or average (cell averages on [x_left, x_right))", "PICSetScene", pc->kind ? ProfileKinds[pc->kind] : "", kind, sizeof(kind), &kset, "point or average"));
  PetscOptionsHeadEnd();
  PetscCall(PetscOptionsHasName(PetscOptionsObject->options, PetscOptionsObject->prefix, "-pic_domain", &dset));
  PetscCheck(fset && file[0], PetscOptionsObject->comm, PETSC_ERR_ARG_WRONGSTATE, "-pic_scene profile needs -pic_profile FILE (a CSV or HDF5 file with the columns x,rho,u,p or x_left,x_right,rho,u,p)");
  PetscCheck(kset && kind[0], PetscOptionsObject->comm, PETSC_ERR_ARG_WRONGSTATE, "-pic_scene profile needs -pic_profile_values point|average: say whether the numbers of %s are point values or cell averages", file);
  if (!strcasecmp(kind, "point")) pc->kind = PROFILE_POINT;
  else if (!strcasecmp(kind, "average")) pc->kind = PROFILE_AVERAGE;
  else SETERRQ(PetscOptionsObject->comm, PETSC_ERR_ARG_UNKNOWN_TYPE, "unknown value '%s' for -pic_profile_values: choose one of point, average", kind);
  PetscCall(ProfileFree(pc));
  PetscCall(PetscStrncpy(pc->file, file, sizeof(pc->file)));
  {
    PetscBool readable;
    size_t    n = strlen(file);
    PetscCall(PetscTestFile(file, 'r', &readable));
    PetscCheck(readable, PetscOptionsObject->comm, PETSC_ERR_FILE_OPEN, "-pic_profile %s: no such readable file", file);
    if ((n > 3 && !strcasecmp(file + n - 3, ".h5")) || (n > 5 && !strcasecmp(file + n - 5, ".hdf5"))) PetscCall(ProfileReadHDF5(PetscOptionsObject->comm, pc));
    else PetscCall(ProfileReadCSV(PetscOptionsObject->comm, pc));
  }
  PetscCall(ProfileCheck(PetscOptionsObject->comm, pc));
  {
    PetscInt nm;
    PetscCall(PICGetNumberOfMaterials(pic, &nm));
    PetscCheck(!pc->mat || nm >= 2, PetscOptionsObject->comm, PETSC_ERR_ARG_WRONGSTATE, "-pic_profile %s has a material column: name the materials with -pic_materials (and their EOS with -pic_material_NAME_eos, _gamma, _eos_pinf)", file);
    PetscCheck(pc->mat || nm < 2, PetscOptionsObject->comm, PETSC_ERR_ARG_WRONGSTATE, "-pic_materials with -pic_scene profile: %s needs a column material (each row's material, by name or index)", file);
    PetscCall(PICSceneSetMaterials(pic, pc->mat ? ProfileMaterials : NULL, pc));
  }
  /* the file's domain, unless -pic_domain chose one (then checked against the profile at set-up) */
  if (!dset) PetscCall(PICSetDomain(pic, pc->x[0], pc->kind == PROFILE_POINT ? pc->x[pc->n - 1] : pc->xr[pc->n - 1]));
  PetscFunctionReturn(0);
}

PetscErrorCode PICSceneCreate_Profile(PIC pic)
{
  ProfileCtx *pc;

  PetscFunctionBegin;
  PetscCall(PetscNew(&pc));
  PetscCall(PICSetFinalTime(pic, 0.2));
  PetscCall(PICSetGamma(pic, 1.4));
  PetscCall(PICSetCells(pic, 200));
  PetscCall(PICSetViscosity(pic, 0.5, 2.0));
  PetscCall(PICSetBoundary(pic, PIC_BC_WALL, PIC_BC_WALL));
  PetscCall(PICSceneSetInitial(pic, ProfileInitial, pc));
  PetscCall(PICSceneSetDestroy(pic, ProfileDestroy));
  PetscCall(PICSceneSetSetFromOptions(pic, ProfileSetFromOptions, pc));
  PetscFunctionReturn(0);
}
