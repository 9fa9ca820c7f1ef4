/* The options of the PIC object: PICSetFromOptions() and the readers it and the plug-ins use
   (one error message per kind of bad value, naming the option). */
#include "picimpl.h"
#include <petsc/private/tsimpl.h>
#include <errno.h>
#include <math.h>
#include <ctype.h>
#include <limits.h>
#include <strings.h>

/* prefix of the sub-objects: the object's prefix followed by "pic_" */
PetscErrorCode PICGetSubPrefix(PIC pic, char sub[], size_t len)
{
  const char *pre;

  PetscFunctionBegin;
  PetscCall(PetscObjectGetOptionsPrefix((PetscObject)pic, &pre));
  PetscCall(PetscSNPrintf(sub, len, "%spic_", pre ? pre : ""));
  PetscFunctionReturn(0);
}

/* Reads a choice among names, with an error that lists them on an unknown name. */
static PetscErrorCode PICOptionsChoice(PetscOptionItems *PetscOptionsObject, const char opt[], const char text[], const char man[], const char *const list[], PetscInt *value)
{
  char      buf[256], help[512];
  PetscBool set, match;
  PetscInt  n = 0;

  PetscFunctionBegin;
  while (list[n]) n++;
  n -= 2; /* a PETSc enum list ends with the type name, the prefix and NULL */
  {
    size_t len = 0;
    PetscCall(PetscSNPrintf(help, sizeof(help), "%s (one of:", text));
    for (PetscInt i = 0; i < n; i++) {
      PetscCall(PetscStrlen(help, &len));
      PetscCall(PetscSNPrintf(help + len, sizeof(help) - len, " %s", list[i]));
    }
    PetscCall(PetscStrlen(help, &len));
    PetscCall(PetscSNPrintf(help + len, sizeof(help) - len, ")"));
  }
  PetscCall(PICOptionsString(PetscOptionsObject, opt, help, man, list[*value], buf, sizeof(buf), &set, help));
  if (!set) PetscFunctionReturn(0);
  for (PetscInt i = 0; i < n; i++) {
    PetscCall(PetscStrcasecmp(buf, list[i], &match));
    if (match) {
      *value = i;
      PetscFunctionReturn(0);
    }
  }
  {
    char   choices[256] = "";
    size_t len;
    for (PetscInt i = 0; i < n; i++) {
      PetscCall(PetscStrlen(choices, &len));
      PetscCall(PetscSNPrintf(choices + len, sizeof(choices) - len, "%s%s", i ? ", " : "", list[i]));
    }
    SETERRQ(PetscObjectComm((PetscObject)PetscOptionsObject->object), PETSC_ERR_ARG_UNKNOWN_TYPE, "unknown value '%s' for %s: choose one of %s", buf, opt, choices);
  }
}

/*
   The readers of picgas's options. Every value goes through one of them, so that each kind of
   bad value gets one message that names the option:
     - an option given without a value (the last argument, "-pic_ppc ''", "-pic_cfl -pic_ppc 5")
       is an error, never ignored;
     - integers are read as 64-bit and range-checked before PETSc's 32-bit parsing sees them
       (which wraps 4294967299 to 3);
     - a list of numbers must have exactly its count ("-pic_domain 0,1,2" is an error);
     - a string may not be cut: a value longer than its buffer is an error.
*/

/* The value of option opt as given, NULL when the option is not set; an error when it is set
   without a value. what says what the value should be. */
PetscErrorCode PICOptionsGetValue(PetscOptionItems *PetscOptionsObject, const char opt[], const char what[], const char **value)
{
  PetscBool set;
  char      name[256];

  PetscFunctionBegin;
  *value = NULL;
  PetscCall(PetscOptionsFindPair(PetscOptionsObject->options, PetscOptionsObject->prefix, opt, value, &set));
  if (!set) {
    *value = NULL;
    PetscFunctionReturn(0);
  }
  PetscCall(PICOptionName(PetscOptionsObject->prefix, opt, name, sizeof(name)));
  PetscCheck(*value && (*value)[0], PetscOptionsObject->comm, PETSC_ERR_ARG_WRONG, "%s needs a value: %s", name, what);
  PetscFunctionReturn(0);
}

/* The option's name as the user writes it: -<prefix><opt without its dash> */
PetscErrorCode PICOptionName(const char pre[], const char opt[], char name[], size_t len)
{
  PetscFunctionBegin;
  PetscCall(PetscSNPrintf(name, len, "-%s%s", pre ? pre : "", opt[0] == '-' ? opt + 1 : opt));
  PetscFunctionReturn(0);
}

/* A decimal integer (optional sign, no other characters) that fits 64 bits */
static PetscBool PICParseInt64(const char text[], PetscInt64 *v)
{
  char     *end;
  long long l;

  errno = 0;
  while (isspace((unsigned char)*text)) text++;
  if (!isdigit((unsigned char)text[0]) && !((text[0] == '-' || text[0] == '+') && isdigit((unsigned char)text[1]))) return PETSC_FALSE;
  l = strtoll(text, &end, 10);
  while (isspace((unsigned char)*end)) end++;
  if (*end) return PETSC_FALSE;
  if (errno == ERANGE) l = text[0] == '-' ? LLONG_MIN : LLONG_MAX;
  *v = (PetscInt64)l;
  return PETSC_TRUE;
}

/* Checks the text of an integer option: a decimal integer in lo..hi (allowed says so in words) */
static PetscErrorCode PICCheckIntText(MPI_Comm comm, const char pre[], const char opt[], const char text[], PetscInt64 lo, PetscInt64 hi, const char allowed[])
{
  PetscInt64 v;
  char       name[256];

  PetscFunctionBegin;
  PetscCall(PICOptionName(pre, opt, name, sizeof(name)));
  PetscCheck(PICParseInt64(text, &v), comm, PETSC_ERR_ARG_WRONG, "%s '%s' is not an integer: %s", name, text, allowed);
  PetscCheck(v >= lo && v <= hi, comm, PETSC_ERR_ARG_OUTOFRANGE, "%s %s is out of range: %s", name, text, allowed);
  PetscFunctionReturn(0);
}

/* An integer option in lo..hi (and within this build's PetscInt); allowed says the range in words */
PetscErrorCode PICOptionsInt(PetscOptionItems *PetscOptionsObject, const char opt[], const char text[], const char man[], PetscInt *value, PetscInt64 lo, PetscInt64 hi, const char allowed[])
{
  const char *raw;

  PetscFunctionBegin;
  if (!allowed) allowed = text;
  PetscCall(PICOptionsGetValue(PetscOptionsObject, opt, allowed, &raw));
  if (raw) PetscCall(PICCheckIntText(PetscOptionsObject->comm, PetscOptionsObject->prefix, opt, raw, PetscMax(lo, (PetscInt64)PETSC_MIN_INT), PetscMin(hi, (PetscInt64)PETSC_MAX_INT), allowed));
  PetscCall(PetscOptionsInt(opt, text, man, *value, value, NULL));
  PetscFunctionReturn(0);
}

/* A real option; allowed says what is allowed (the caller checks the range) */
PetscErrorCode PICOptionsReal(PetscOptionItems *PetscOptionsObject, const char opt[], const char text[], const char man[], PetscReal *value, PetscBool *set, const char allowed[])
{
  const char *raw;

  PetscFunctionBegin;
  if (!allowed) allowed = text;
  PetscCall(PICOptionsGetValue(PetscOptionsObject, opt, allowed, &raw));
  if (set) *set = raw ? PETSC_TRUE : PETSC_FALSE;
  if (PetscOptionsReal(opt, text, man, *value, value, NULL)) SETERRQ(PetscOptionsObject->comm, PETSC_ERR_ARG_WRONG, "%s '%s' is not a number: %s", opt, raw ? raw : "", allowed);
  PetscCheck(!raw || !PetscIsInfOrNanReal(*value), PetscOptionsObject->comm, PETSC_ERR_ARG_OUTOFRANGE, "%s '%s' is not a finite number: %s", opt, raw, allowed);
  PetscFunctionReturn(0);
}

/* Exactly n numbers, separated by commas */
PetscErrorCode PICOptionsRealArray(PetscOptionItems *PetscOptionsObject, const char opt[], const char text[], const char man[], PetscReal v[], PetscInt n, PetscBool *set, const char allowed[])
{
  const char *raw;
  PetscInt    got = 1, m = n;
  PetscReal   w[16];

  PetscFunctionBegin;
  PetscCheck(n <= 16, PETSC_COMM_SELF, PETSC_ERR_PLIB, "PICOptionsRealArray() reads at most 16 numbers");
  PetscCall(PICOptionsGetValue(PetscOptionsObject, opt, allowed, &raw));
  *set = PETSC_FALSE;
  if (!raw) {
    /* listed by -help */
    PetscCall(PetscOptionsRealArray(opt, text, man, v, &m, NULL));
    PetscFunctionReturn(0);
  }
  for (const char *c = raw; *c; c++) got += *c == ',';
  PetscCheck(got == n, PetscOptionsObject->comm, PETSC_ERR_ARG_WRONG, "%s '%s' has %" PetscInt_FMT " number%s: need %s", opt, raw, got, got == 1 ? "" : "s", allowed);
  PetscCall(PetscArraycpy(w, v, n));
  if (PetscOptionsRealArray(opt, text, man, w, &m, set) || m != n) SETERRQ(PetscOptionsObject->comm, PETSC_ERR_ARG_WRONG, "%s '%s' is not %" PetscInt_FMT " numbers: %s", opt, raw, n, allowed);
  for (PetscInt i = 0; i < n; i++) PetscCheck(!PetscIsInfOrNanReal(w[i]), PetscOptionsObject->comm, PETSC_ERR_ARG_OUTOFRANGE, "%s '%s' is not %" PetscInt_FMT " finite numbers: %s", opt, raw, n, allowed);
  PetscCall(PetscArraycpy(v, w, n));
  PetscFunctionReturn(0);
}

/* A string option that must have a value, at most len - 1 characters (never cut) */
PetscErrorCode PICOptionsString(PetscOptionItems *PetscOptionsObject, const char opt[], const char text[], const char man[], const char def[], char buf[], size_t len, PetscBool *set, const char what[])
{
  const char *raw;
  size_t      l;

  PetscFunctionBegin;
  PetscCall(PICOptionsGetValue(PetscOptionsObject, opt, what, &raw));
  if (raw) {
    PetscCall(PetscStrlen(raw, &l));
    PetscCheck(l < len, PetscOptionsObject->comm, PETSC_ERR_ARG_OUTOFRANGE, "%s: the value is %zu characters long, at most %zu are allowed (%s)", opt, l, len - 1, what);
  }
  PetscCall(PetscOptionsString(opt, text, man, def, buf, len, set));
  PetscFunctionReturn(0);
}

/* A file name option: PICOptionsString() with at most PIC_PATH_MAX characters, so that every
   message that names the file says it whole */
PetscErrorCode PICOptionsPath(PetscOptionItems *PetscOptionsObject, const char opt[], const char text[], const char man[], const char def[], char buf[], size_t len, PetscBool *set, const char what[])
{
  PetscFunctionBegin;
  PetscCall(PICOptionsString(PetscOptionsObject, opt, text, man, def, buf, PetscMin(len, (size_t)PIC_PATH_MAX + 1), set, what));
  PetscFunctionReturn(0);
}

/* The options of PETSc's TS and DMDA under the object's prefix that picgas's time stepper and
   grid use. The TS runs one whole PIC step with the CFL bound as its step (tspic.c) and the DMDA
   holds the cells the faces were built for: any other -pic_ts_, -pic_da_ or -pic_dm_ option would
   be ignored, change the problem behind the faces' back (-pic_da_refine) or the time the
   errors refer to (-pic_ts_init_time, -pic_ts_time_span, -pic_ts_exact_final_time stepover), or
   crash inside PETSc (-pic_ts_rhs_jacobian_test_mult, -pic_ts_dmswarm_monitor_moments): each is
   refused, naming the ones that are read. */
static PetscErrorCode PICCheckPETScOptionNames(PIC pic, const char sub[])
{
  static const char *ts[] = {"max_time", "max_steps", "max_reject", "monitor", "view", "view_pre", "adapt_monitor", "adapt_dt_max", "adapt_dt_min", "type", "exact_final_time", "adapt_type", NULL};
  static const char *da[] = {"grid_x", "processors_x", "overlap", "view", NULL};
  static const char *dm[] = {"view", NULL};
  static const struct {
    const char  *family, *what;
    const char **ok;
  } fam[] = {
    {"ts_", "time stepper (one PIC step, its dt the CFL bound)", ts},
    {"da_", "grid", da},
    {"dm_", "grid", dm},
  };
  MPI_Comm  comm = PetscObjectComm((PetscObject)pic);
  size_t    lsub = strlen(sub);
  PetscInt  n;
  char    **names, **values, bad[256] = "", badval[256] = "", list[512] = "";
  int       kind = 0; /* 1: not read, 2: a value other than picgas's */
  PetscFunctionBegin;
  PetscCall(PetscOptionsLeftGet(((PetscObject)pic)->options, &n, &names, &values));
  for (PetscInt i = 0; i < n && !kind; i++) {
    const char *nm = names[i][0] == '-' ? names[i] + 1 : names[i];
    if (strncasecmp(nm, sub, lsub)) continue;
    nm += lsub;
    for (size_t f = 0; f < sizeof(fam) / sizeof(fam[0]) && !kind; f++) {
      const size_t lf = strlen(fam[f].family);
      PetscBool    found = PETSC_FALSE;
      if (strncasecmp(nm, fam[f].family, lf)) continue;
      for (PetscInt k = 0; fam[f].ok[k]; k++)
        if (!strcasecmp(nm + lf, fam[f].ok[k])) found = PETSC_TRUE;
      (void)PetscSNPrintf(bad, sizeof(bad), "-%s%s", sub, nm);
      if (!found) {
        kind = 1;
        for (PetscInt k = 0; fam[f].ok[k]; k++) {
          size_t l = strlen(list);
          (void)PetscSNPrintf(list + l, sizeof(list) - l, "%s-%s%s%s", k ? ", " : "", sub, fam[f].family, fam[f].ok[k]);
        }
        (void)PetscSNPrintf(badval, sizeof(badval), "%s", fam[f].what);
      } else if (!strcasecmp(nm, "ts_exact_final_time") && values[i] && strcasecmp(values[i], "matchstep")) {
        kind = 2;
        (void)PetscSNPrintf(badval, sizeof(badval), "%s: the run lands on the final time (matchstep), which the errors and the summary refer to", values[i]);
      } else if (!strcasecmp(nm, "ts_adapt_type") && values[i] && strcasecmp(values[i], "cfl")) {
        kind = 2;
        (void)PetscSNPrintf(badval, sizeof(badval), "%s: the step is the CFL bound of the state (cfl; set -pic_cfl)", values[i]);
      }
    }
  }
  PetscCall(PetscOptionsLeftRestore(((PetscObject)pic)->options, &n, &names, &values));
  PetscCheck(kind != 1, comm, PETSC_ERR_ARG_WRONG, "%s is not used by picgas's %s: the options of it that are read are %s", bad, badval, list);
  PetscCheck(kind != 2, comm, PETSC_ERR_ARG_WRONG, "%s %s", bad, badval);
  PetscFunctionReturn(0);
}

/* The options PETSc's TS and DMDA read themselves under the object's prefix (pic_): their values
   are checked here first, so that an error names the option and an integer is never wrapped to
   32 bits by PETSc's parser (4294967306 steps would be 10). */
static PetscErrorCode PICCheckPETScOptions(PIC pic, const char sub[])
{
  static const struct {
    const char *name;
    PetscBool   isint;
    PetscInt64  lo, hi;
    const char *what;
  } opts[] = {
    {"-ts_max_time", PETSC_FALSE, 0, 0, "a number (the final time, > 0)"},
    {"-ts_dt", PETSC_FALSE, 0, 0, "a number (the first time step; the CFL bound replaces it)"},
    {"-ts_max_steps", PETSC_TRUE, 0, PETSC_MAX_INT, "an integer, the most steps, 0 <= N <= 2147483647"},
    {"-ts_max_reject", PETSC_TRUE, 0, 60, "an integer, halvings of a failing step, 0 <= N <= 60"},
    {"-ts_max_snes_failures", PETSC_TRUE, -1, PETSC_MAX_INT, "an integer, >= -1"},
    {"-da_grid_x", PETSC_TRUE, 2, PETSC_MAX_INT, "an integer, the number of cells, 2 <= N <= 2147483647"},
    {"-da_refine", PETSC_TRUE, 0, 30, "an integer, 0 <= N <= 30 refinements"},
    {"-da_refine_x", PETSC_TRUE, 1, 1024, "an integer, the refinement factor, 1 <= N <= 1024"},
    {"-da_overlap", PETSC_TRUE, 0, PETSC_MAX_INT, "an integer, >= 0"},
    {"-da_processors_x", PETSC_TRUE, 1, PETSC_MAX_INT, "an integer, the number of ranks along x"},
  };
  MPI_Comm comm = PetscObjectComm((PetscObject)pic);

  PetscFunctionBegin;
  PetscCall(PICCheckPETScOptionNames(pic, sub));
  for (size_t q = 0; q < sizeof(opts) / sizeof(opts[0]); q++) {
    const char    *raw;
    PetscBool      set;
    PetscErrorCode ierr;
    PetscReal      r;
    PetscCall(PetscOptionsFindPair(((PetscObject)pic)->options, sub, opts[q].name, &raw, &set));
    if (!set) continue;
    PetscCheck(raw && raw[0], comm, PETSC_ERR_ARG_WRONG, "-%s%s needs a value: %s", sub, opts[q].name + 1, opts[q].what);
    if (opts[q].isint) {
      PetscCall(PICCheckIntText(comm, sub, opts[q].name, raw, opts[q].lo, opts[q].hi, opts[q].what));
      continue;
    }
    /* parsed quietly: only the message below is reported */
    PetscCall(PetscPushErrorHandler(PetscReturnErrorHandler, NULL));
    ierr = PetscOptionsStringToReal(raw, &r);
    PetscCall(PetscPopErrorHandler());
    PetscCheck(!ierr, comm, PETSC_ERR_ARG_WRONG, "-%s%s '%s' is not %s", sub, opts[q].name + 1, raw, opts[q].what);
  }
  PetscFunctionReturn(0);
}

/* -pic_grid_faces FILE: rank 0 reads the face positions (white space separated, '#' starts a
   comment) and sends them; the table makes the grid stretched (PICSetGridFaces()) */
static PetscErrorCode PICReadFaceTable(PetscOptionItems *PetscOptionsObject, PIC pic)
{
  MPI_Comm comm = PetscOptionsObject->comm;

  PetscFunctionBegin;
  PetscInt    n = 0, cap = 1024;
  PetscReal  *f;
  PetscMPIInt rank;
  int         err = 0, line = 0;
  char        bad[64] = "";
  PetscBool   typeset;
  /* the table makes the grid stretched (PICSetGridFaces()): another type asked for with it is
     a contradiction, not to be overridden quietly */
  PetscCall(PetscOptionsHasName(PetscOptionsObject->options, PetscOptionsObject->prefix, "-pic_grid", &typeset));
  PetscCheck(pic->gridtype == PIC_GRID_STRETCHED || (!typeset && pic->gridtype == PIC_GRID_UNIFORM), comm, PETSC_ERR_ARG_INCOMP, "-pic_grid %s with -pic_grid_faces '%s': the table is a stretched grid, give -pic_grid stretched", PICGridTypes[pic->gridtype], pic->grid.file);
  PetscCallMPI(MPI_Comm_rank(comm, &rank));
  PetscCall(PetscMalloc1(cap, &f));
  /* rank 0 reads the numbers (white space separated, '#' starts a comment) and sends them */
  char why[2 * PETSC_MAX_PATH_LEN] = ""; /* not a regular file, too large (fileio.c) */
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
        char *end;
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

/* The grid's options: -pic_grid and its parameters, -pic_ppc_min/max */
static PetscErrorCode PICGridOptions(PetscOptionItems *PetscOptionsObject, PIC pic)
{
  MPI_Comm  comm = PetscOptionsObject->comm;
  PetscInt  v    = pic->gridtype;
  PetscBool set;

  PetscFunctionBegin;
  PetscCall(PICOptionsChoice(PetscOptionsObject, "-pic_grid", "Grid: uniform, stretched (-pic_grid_stretch or -pic_grid_faces) or adaptive (faces moved every -pic_grid_interval steps)", "PICSetGridType", PICGridTypes, &v));
  pic->gridtype = (PICGridType)v;
  PetscCall(PICOptionsReal(PetscOptionsObject, "-pic_grid_stretch", "stretched grid: ratio h_{i+1}/h_i of neighbour widths (geometric progression), > 0", "PICSetGridType", &pic->grid.stretch, NULL, NULL));
  PetscCheck(pic->grid.stretch > 0, comm, PETSC_ERR_ARG_OUTOFRANGE, "-pic_grid_stretch %g is out of range: need a ratio of neighbour widths > 0", (double)pic->grid.stretch);
  PetscCheck((pic->cells - 1) * PetscAbsReal(PetscLogReal(pic->grid.stretch)) <= PetscLogReal(1e12), comm, PETSC_ERR_ARG_OUTOFRANGE, "-pic_grid_stretch %g is out of range for %" PetscInt_FMT " cells: the widest cell would be %g times the narrowest; at most 1e12", (double)pic->grid.stretch, pic->cells,
             (double)PetscPowReal(PetscMax(pic->grid.stretch, 1.0 / pic->grid.stretch), (PetscReal)(pic->cells - 1)));
  PetscCall(PICOptionsPath(PetscOptionsObject, "-pic_grid_faces", "stretched grid: a text file of the face positions, xmin first and xmax last, increasing", "PICSetGridFaces", pic->grid.file, pic->grid.file, sizeof(pic->grid.file), &set, "a text file of the cells + 1 face positions"));
  if (set && pic->grid.file[0]) PetscCall(PICReadFaceTable(PetscOptionsObject, pic));
  PetscCall(PICOptionsInt(PetscOptionsObject, "-pic_grid_interval", "adaptive grid, and -pic_ppc_min/max: steps between regrids (resampling)", "PICSetGridType", &pic->grid.interval, 1, PETSC_MAX_INT, "need at least 1 step"));
  PetscCheck(pic->grid.interval >= 1, comm, PETSC_ERR_ARG_OUTOFRANGE, "-pic_grid_interval %" PetscInt_FMT " is out of range: need at least 1 step", pic->grid.interval);
  PetscCall(PICOptionsReal(PetscOptionsObject, "-pic_grid_alpha", "adaptive grid: weight of the relative gradients of density and pressure in the monitor function, >= 0", "PICSetGridType", &pic->grid.alpha, NULL, NULL));
  PetscCheck(pic->grid.alpha >= 0, comm, PETSC_ERR_ARG_OUTOFRANGE, "-pic_grid_alpha %g is out of range: need >= 0 (0: a uniform grid)", (double)pic->grid.alpha);
  PetscCall(PICOptionsReal(PetscOptionsObject, "-pic_grid_ratio", "adaptive grid: largest ratio of neighbour widths, > 1", "PICSetGridType", &pic->grid.ratio, NULL, NULL));
  PetscCheck(pic->grid.ratio > 1, comm, PETSC_ERR_ARG_OUTOFRANGE, "-pic_grid_ratio %g is out of range: need a ratio of neighbour widths > 1", (double)pic->grid.ratio);
  PetscCall(PICOptionsReal(PetscOptionsObject, "-pic_grid_min_width", "adaptive grid: smallest width over the uniform width (xmax - xmin)/cells, 0 < f < 1", "PICSetGridType", &pic->grid.minwidth, NULL, NULL));
  PetscCheck(pic->grid.minwidth > 0 && pic->grid.minwidth < 1, comm, PETSC_ERR_ARG_OUTOFRANGE, "-pic_grid_min_width %g is out of range: need 0 < f < 1 (a fraction of the uniform width)", (double)pic->grid.minwidth);
  PetscCall(PICOptionsReal(PetscOptionsObject, "-pic_grid_max_width", "adaptive grid: largest width over the uniform width (xmax - xmin)/cells, > 1", "PICSetGridType", &pic->grid.maxwidth, NULL, NULL));
  PetscCheck(pic->grid.maxwidth > 1, comm, PETSC_ERR_ARG_OUTOFRANGE, "-pic_grid_max_width %g is out of range: need > 1 (a multiple of the uniform width)", (double)pic->grid.maxwidth);
  PetscCall(PICOptionsReal(PetscOptionsObject, "-pic_grid_relax", "adaptive grid: fraction of the way to the new position each face moves per regrid, 0 < f <= 1", "PICSetGridType", &pic->grid.relax, NULL, NULL));
  PetscCheck(pic->grid.relax > 0 && pic->grid.relax <= 1, comm, PETSC_ERR_ARG_OUTOFRANGE, "-pic_grid_relax %g is out of range: need 0 < f <= 1", (double)pic->grid.relax);
  PetscCall(PICOptionsReal(PetscOptionsObject, "-pic_grid_noise", "adaptive grid: relative jumps of density and pressure between neighbour cells below this times the mean of 1/(particle count) of the two cells are counting noise, not seen by the monitor, >= 0", "PICSetGridType", &pic->grid.noise, NULL, NULL));
  PetscCheck(pic->grid.noise >= 0, comm, PETSC_ERR_ARG_OUTOFRANGE, "-pic_grid_noise %g is out of range: need >= 0", (double)pic->grid.noise);
  PetscCall(PICOptionsInt(PetscOptionsObject, "-pic_grid_smooth", "adaptive grid: smoothing passes of the monitor function, >= 0", "PICSetGridType", &pic->grid.smooth, 0, PETSC_MAX_INT, "need >= 0 passes"));
  PetscCheck(pic->grid.smooth >= 0, comm, PETSC_ERR_ARG_OUTOFRANGE, "-pic_grid_smooth %" PetscInt_FMT " is out of range: need >= 0 passes", pic->grid.smooth);
  PetscCall(PICOptionsInt(PetscOptionsObject, "-pic_ppc_min", "split particles of cells with fewer than this many (every -pic_grid_interval steps; 0: never)", "PICSetFromOptions", &pic->ppcmin, 0, PETSC_MAX_INT / 16, "need >= 0 and at most 134217727 (0: no splitting)"));
  PetscCall(PICOptionsInt(PetscOptionsObject, "-pic_ppc_max", "merge particles of cells with more than this many (every -pic_grid_interval steps; 0: never)", "PICSetFromOptions", &pic->ppcmax, 0, PETSC_MAX_INT, "need >= 0 (0: no merging)"));
  PetscCheck(pic->ppcmin >= 0, comm, PETSC_ERR_ARG_OUTOFRANGE, "-pic_ppc_min %" PetscInt_FMT " is out of range: need >= 0 (0: no splitting)", pic->ppcmin);
  PetscCheck(pic->ppcmax >= 0, comm, PETSC_ERR_ARG_OUTOFRANGE, "-pic_ppc_max %" PetscInt_FMT " is out of range: need >= 0 (0: no merging)", pic->ppcmax);
  PetscCheck(!pic->ppcmax || pic->ppcmax >= 2 * PetscMax(pic->ppcmin, 1), comm, PETSC_ERR_ARG_OUTOFRANGE, "-pic_ppc_max %" PetscInt_FMT " is out of range: need at least twice -pic_ppc_min (%" PetscInt_FMT "), so that a merge cannot undo a split", pic->ppcmax, pic->ppcmin);
  PetscFunctionReturn(0);
}

/* A registered type chosen by name with PetscOptionsFList (so -help lists the registered
   names); an unknown name fails, listing them. The setter runs only if the name changes, so
   that a type's settings made by the scene (e.g. p_inf of the stiffened gas) survive the option
   naming the same type. */
static PetscErrorCode PICOptionsType(PetscOptionItems *PetscOptionsObject, const char opt[], const char text[], const char man[], PetscFunctionList list, const char current[], PetscErrorCode (*setter)(PIC, const char[]))
{
  char      buf[256];
  PetscBool set, same;
  PIC       pic = (PIC)PetscOptionsObject->object;

  PetscFunctionBegin;
  {
    const char *raw;
    PetscCall(PICOptionsGetValue(PetscOptionsObject, opt, "the name of a registered type (-help lists them)", &raw));
  }
  PetscCall(PetscOptionsFList(opt, text, man, list, current, buf, sizeof(buf), &set));
  if (!set) PetscFunctionReturn(0);
  PetscCall(PetscStrcmp(buf, current, &same));
  if (!same) PetscCall((*setter)(pic, buf));
  PetscFunctionReturn(0);
}

/* The ends: -pic_bc_left/right and the inflow states, and the checks between them */
static PetscErrorCode PICEndsOptions(PetscOptionItems *PetscOptionsObject, PIC pic)
{
  MPI_Comm comm = PetscOptionsObject->comm;
  PetscInt v;

  PetscFunctionBegin;
  for (PetscInt side = 0; side < 2; side++) {
    const char *opt[2] = {"-pic_bc_left", "-pic_bc_right"}, *iopt[2] = {"-pic_inflow_left", "-pic_inflow_right"};
    PetscReal   w[4];
    PetscInt    n = 3;
    PetscBool   set;
    v = pic->bc[side];
    PetscCall(PICOptionsChoice(PetscOptionsObject, opt[side], side ? "Boundary condition at the right end" : "Boundary condition at the left end", "PICSetBoundary", PICBCTypes, &v));
    pic->bc[side] = (PICBCType)v;
    PetscCall(PetscArraycpy(w, pic->inflow[side], 3));
    /* read one more than allowed, to tell "too many" from "three" */
    PetscCall(PICOptionsRealArray(PetscOptionsObject, iopt[side], "Inflow state rho,u,p at this end (with -pic_bc_* inflow)", "PICSetInflowState", w, n, &set, "three numbers rho,u,p with rho > 0, p >= 0"));
    if (set) {
      PetscCheck(w[0] > 0 && w[2] >= 0 && !PetscIsInfOrNanReal(w[1]), comm, PETSC_ERR_ARG_OUTOFRANGE, "%s %g,%g,%g is out of range: need rho > 0, p >= 0 and a finite u", iopt[side], (double)w[0], (double)w[1], (double)w[2]);
      PetscCall(PICSetInflowState(pic, side, w));
    }
  }
  PetscCheck((pic->bc[0] == PIC_BC_PERIODIC) == (pic->bc[1] == PIC_BC_PERIODIC), comm, PETSC_ERR_ARG_INCOMP, "-pic_bc_left %s with -pic_bc_right %s: periodic must be set at both ends", PICBCTypes[pic->bc[0]], PICBCTypes[pic->bc[1]]);
  for (PetscInt side = 0; side < 2; side++)
    PetscCheck(pic->bc[side] != PIC_BC_INFLOW || pic->inflow[side][0] > 0, comm, PETSC_ERR_ARG_WRONGSTATE, "%s inflow needs a state: give %s rho,u,p with rho > 0", side ? "-pic_bc_right" : "-pic_bc_left", side ? "-pic_inflow_right" : "-pic_inflow_left");
  PetscFunctionReturn(0);
}

/* The time stepper: a TSPIC under the object's sub-prefix, with the final time of the scene, the
   CFL adaptor and PETSc's own options (checked first by PICCheckPETScOptions()) */
static PetscErrorCode PICTSSetFromOptions(PIC pic)
{
  MPI_Comm  comm = PetscObjectComm((PetscObject)pic);
  char      sub[256];
  PetscBool flg;

  PetscFunctionBegin;
  /* the grid and the time stepper read their own options under the same prefix */
  PetscCall(PICGetSubPrefix(pic, sub, sizeof(sub)));
  if (!pic->ts) {
    PetscCall(TSCreate(comm, &pic->ts));
    PetscCall(TSSetType(pic->ts, TSPIC));
  }
  PetscCall(TSSetOptionsPrefix(pic->ts, sub));
  PetscCall(TSSetApplicationContext(pic->ts, pic));
  PetscCall(TSSetMaxTime(pic->ts, pic->tfinal));
  PetscCall(TSSetExactFinalTime(pic->ts, TS_EXACTFINALTIME_MATCHSTEP));
  {
    TSAdapt adapt;
    PetscCall(TSGetAdapt(pic->ts, &adapt));
    PetscCall(TSAdaptSetType(adapt, TSADAPTCFL));
    PetscCall(TSAdaptSetAlwaysAccept(adapt, PETSC_TRUE));
    PetscCall(TSAdaptSetSafety(adapt, 1.0, 1.0));
  }
  PetscCall(PICCheckPETScOptions(pic, sub));
  PetscCall(TSSetFromOptions(pic->ts));
  PetscCall(PetscObjectTypeCompare((PetscObject)pic->ts, TSPIC, &flg));
  PetscCheck(flg, comm, PETSC_ERR_ARG_WRONG, "-pic_ts_type must be '%s': the PIC step is not an ODE right-hand side", TSPIC);
  {
    PetscReal tmax;
    PetscInt  smax;
    PetscCall(TSGetMaxTime(pic->ts, &tmax));
    PetscCall(TSGetMaxSteps(pic->ts, &smax));
    PetscCheck(tmax > 0 && !PetscIsInfOrNanReal(tmax), comm, PETSC_ERR_ARG_OUTOFRANGE, "-%sts_max_time %g is out of range: need a finite final time > 0", sub, (double)tmax);
    PetscCheck(smax >= 0, comm, PETSC_ERR_ARG_OUTOFRANGE, "-%sts_max_steps %" PetscInt_FMT " is out of range: need >= 0", sub, smax);
    PetscCheck(pic->ts->max_reject >= 0, comm, PETSC_ERR_ARG_OUTOFRANGE, "-%sts_max_reject %" PetscInt_FMT " is out of range: need >= 0 (halvings of a failing step)", sub, pic->ts->max_reject);
  }
  PetscFunctionReturn(0);
}

/*@
   PICSetFromOptions - reads the options of the object (all start with -pic_, after the
   object's prefix) and of its grid DMDA and TS

   Collective

   Options Database Keys:
+  -pic_scene <blastwave>  - scene (PICSceneRegister())
.  -pic_scheme <individual> - classic, individual, lagrange (PICSchemeRegister())
.  -pic_interp <linear>    - linear or quadratic (PICInterpolationRegister())
.  -pic_eos <ideal>        - ideal or stiffened (PICEOSRegister()); -pic_eos_pinf for stiffened
.  -pic_visc_type <standard> - standard or none (PICViscosityRegister())
.  -pic_move_velocity <average> - average or new
.  -pic_density_update <exp> - the individual scheme's density factor: exp (the paper's (25)) or volume
.  -pic_ppc <100>          - particles per cell
.  -pic_da_grid_x <N>      - cells
.  -pic_cfl <0.5>          - Courant factor alpha in (11), 0 < alpha < 1
.  -pic_visc_linear <nu>   - linear viscosity coefficient (14)
.  -pic_visc_quadratic <mu> - quadratic viscosity coefficient (15)
.  -pic_gamma <g>          - ratio of specific heats
.  -pic_output <file.h5>   - HDF5 output at the end of PICSolve()
.  -pic_monitor_totals [viewer] - mass and energy balance after every step (PICMonitorTotals())
.  -pic_monitor_extrema [viewer] - extrema of rho, u, p after every step (PICMonitorExtrema())
-  -pic_view               - view the object after set-up

   Notes:
   The scene's create routine runs first (when -pic_scene names another scene), so that the
   other options override its defaults. A registered type's own options (the scene's, the
   EOS's) are read in the same block.

   Level: beginner
@*/
PetscErrorCode PICSetFromOptions(PIC pic)
{
  char        scene[64];
  PetscBool   flg;
  PetscInt    v;
  PetscMPIInt size;
  MPI_Comm    comm;

  PetscFunctionBegin;
  PetscValidHeaderSpecific(pic, PIC_CLASSID, 1);
  comm = PetscObjectComm((PetscObject)pic);
  PetscCallMPI(MPI_Comm_size(comm, &size));
  /* -pic_restart first: the checkpoint's options are the defaults of everything below */
  PetscCall(PICRestartSetFromOptions(pic));
  PetscObjectOptionsBegin((PetscObject)pic);
  {
    const char *raw;
    PetscCall(PICOptionsGetValue(PetscOptionsObject, "-pic_scene", "the name of a scene (-help lists them)", &raw));
  }
  PetscCall(PetscOptionsFList("-pic_scene", "Scene: initial state, domain, final time, defaults", "PICSetScene", PICSceneList, pic->scene.name[0] ? pic->scene.name : "blastwave", scene, sizeof(scene), &flg));
  if (flg || !pic->scene.name[0]) PetscCall(PICSetScene(pic, flg ? scene : "blastwave"));
  PetscCall(PICOptionsType(PetscOptionsObject, "-pic_scheme", "Scheme: classic p(rho_i,e_i), individual particle densities, or lagrange", "PICSetSchemeType", PICSchemeList, pic->scheme.name, PICSetSchemeType));
  PetscCall(PICOptionsType(PetscOptionsObject, "-pic_interp", "Interpolation of face velocities to particles", "PICSetInterpolationType", PICInterpList, pic->interp.name, PICSetInterpolationType));
  v = pic->move;
  PetscCall(PICOptionsChoice(PetscOptionsObject, "-pic_move_velocity", "Face velocity that moves particles: (10) time average or new level", "PICSetFromOptions", PICMoveVelocities, &v));
  pic->move = (PICMoveVelocity)v;
  PetscCall(PICOptionsType(PetscOptionsObject, "-pic_density_update", "Individual scheme's particle density update: exp (exp(-tau div u) of (25)), volume (1/(1 + tau div u)) or a registered one", "PICSetDensityUpdateType", PICDensityUpdateList, pic->dupd.name, PICSetDensityUpdateType));
  PetscCall(PICOptionsInt(PetscOptionsObject, "-pic_ppc", "particles per cell, at least 1", "PICSetParticlesPerCell", &pic->ppc, 1, PETSC_MAX_INT / 8, "particles per cell must be at least 1 and at most 268435455"));
  PetscCheck(pic->ppc >= 1, comm, PETSC_ERR_ARG_OUTOFRANGE, "-pic_ppc %" PetscInt_FMT " is out of range: particles per cell must be at least 1", pic->ppc);
  PetscCheck(pic->ppc <= PETSC_MAX_INT / 8, comm, PETSC_ERR_ARG_OUTOFRANGE, "-pic_ppc %" PetscInt_FMT " is out of range: at most %d particles per cell", pic->ppc, (int)(PETSC_MAX_INT / 8));
  PetscCall(PICOptionsInt(PetscOptionsObject, "-pic_da_grid_x", "number of cells, at least 2 and at least the number of ranks", "PICSetCells", &pic->cells, 2, PETSC_MAX_INT, "need at least 2 cells (and at most 2147483647)"));
  PetscCheck(pic->cells >= 2, comm, PETSC_ERR_ARG_OUTOFRANGE, "-pic_da_grid_x %" PetscInt_FMT " is out of range: need at least 2 cells", pic->cells);
  PetscCheck(pic->cells >= size, comm, PETSC_ERR_ARG_OUTOFRANGE, "-pic_da_grid_x %" PetscInt_FMT " is out of range: need at least one cell per rank (%d ranks)", pic->cells, size);
  /* with 32-bit indices a rank's particle count must fit (with room for those that arrive) */
  PetscCheck((PetscInt64)pic->cells * pic->ppc <= (PetscInt64)size * (PETSC_MAX_INT / 8), comm, PETSC_ERR_ARG_OUTOFRANGE, "-pic_da_grid_x %" PetscInt_FMT " with -pic_ppc %" PetscInt_FMT " is %lld particles: too many for %d ranks (at most %d per rank with this build's 32-bit indices)", pic->cells, pic->ppc,
             (long long)pic->cells * pic->ppc, size, (int)(PETSC_MAX_INT / 8));
  PetscCall(PICGridOptions(PetscOptionsObject, pic));
  PetscCall(PICOptionsReal(PetscOptionsObject, "-pic_cfl", "Courant factor alpha of (11), 0 < alpha < 1", "PICSetCFL", &pic->cfl, NULL, NULL));
  PetscCheck(pic->cfl > 0 && pic->cfl < 1, comm, PETSC_ERR_ARG_OUTOFRANGE, "-pic_cfl %g is out of range: need 0 < cfl < 1", (double)pic->cfl);
  PetscCall(PICOptionsReal(PetscOptionsObject, "-pic_visc_linear", "linear artificial viscosity coefficient nu of (14), >= 0", "PICSetViscosity", &pic->nu, NULL, NULL));
  PetscCall(PICOptionsReal(PetscOptionsObject, "-pic_visc_quadratic", "quadratic artificial viscosity coefficient mu of (15), >= 0", "PICSetViscosity", &pic->mu, NULL, NULL));
  PetscCheck(pic->nu >= 0, comm, PETSC_ERR_ARG_OUTOFRANGE, "-pic_visc_linear %g is out of range: need >= 0", (double)pic->nu);
  PetscCheck(pic->mu >= 0, comm, PETSC_ERR_ARG_OUTOFRANGE, "-pic_visc_quadratic %g is out of range: need >= 0", (double)pic->mu);
  PetscCall(PICOptionsType(PetscOptionsObject, "-pic_visc_type", "Artificial viscosity", "PICSetViscosityType", PICViscosityList, pic->visc.name, PICSetViscosityType));
  PetscCall(PICOptionsReal(PetscOptionsObject, "-pic_gamma", "ratio of specific heats of the ideal and stiffened gas, > 1", "PICSetGamma", &pic->gamma, NULL, NULL));
  PetscCheck(pic->gamma > 1, comm, PETSC_ERR_ARG_OUTOFRANGE, "-pic_gamma %g is out of range: need gamma > 1", (double)pic->gamma);
  PetscCall(PICOptionsType(PetscOptionsObject, "-pic_eos", "Equation of state", "PICSetEOSType", PICEOSList, pic->eos.name, PICSetEOSType));
  if (pic->eos.setfromoptions) PetscCall((*pic->eos.setfromoptions)(pic, PetscOptionsObject, pic->eos.ctx));
  {
    PetscReal dom[2] = {pic->xmin, pic->xmax};
    PetscInt  n      = 2;
    PetscBool set;
    PetscCall(PICOptionsRealArray(PetscOptionsObject, "-pic_domain", "Domain xmin,xmax", "PICSetDomain", dom, n, &set, "two numbers xmin,xmax with xmin < xmax"));
    PetscCheck(!set || dom[0] < dom[1], comm, PETSC_ERR_ARG_OUTOFRANGE, "-pic_domain %g,%g is empty: need xmin < xmax", (double)dom[0], (double)dom[1]);
    pic->xmin = dom[0];
    pic->xmax = dom[1];
  }
  PetscCall(PICEndsOptions(PetscOptionsObject, pic));
  if (pic->scene.setfromoptions) PetscCall((*pic->scene.setfromoptions)(pic, PetscOptionsObject, pic->scene.setfromoptionsctx));
  PetscCall(PICOptionsPath(PetscOptionsObject, "-pic_output", "HDF5 file written at the end of the run (none: no output)", "PICSetOutputFile", pic->output, pic->output, sizeof(pic->output), NULL, "an HDF5 file name, or none for no output"));
  {
    PetscBool none;
    PetscCall(PetscStrcasecmp(pic->output, "none", &none));
    if (none) pic->output[0] = 0; /* as -pic_reference none: the word, not a file named "none" */
  }
  if (!pic->reference[0]) {
    PetscCall(PetscStrncpy(pic->reference, pic->scene.exact ? "exact" : "none", sizeof(pic->reference)));
    pic->refdefault = PETSC_TRUE;
  }
  {
    PetscBool set;
    PetscCall(PICOptionsPath(PetscOptionsObject, "-pic_reference", "Reference for the L1 errors: exact, none or a picgas HDF5 file at the same time", "PICSetReference", pic->reference, pic->reference, sizeof(pic->reference), &set, "exact, none or a picgas HDF5 output at the same time"));
    if (set) pic->refdefault = PETSC_FALSE;
  }
  PetscCall(PetscOptionsName("-pic_view", "View the object after set-up", "PICView", NULL));
  PetscCall(PICOptionsReal(PetscOptionsObject, "-pic_sort_threshold", "re-sort a rank's particles by cell when the out-of-order runs of one particle pass reach this fraction of its particles (0: never)", "PICSetFromOptions", &pic->sortthreshold, NULL, NULL));
  PetscCheck(pic->sortthreshold >= 0, comm, PETSC_ERR_ARG_OUTOFRANGE, "-pic_sort_threshold %g is out of range: need >= 0 (0: never re-sort)", (double)pic->sortthreshold);
  PetscCall(PICOptionsInt(PetscOptionsObject, "-pic_balance_interval", "every this many steps, repartition the cells by particle count if the ranks are out of balance (0: never)", "PICSetLoadBalance", &pic->bal.interval, 0, PETSC_MAX_INT, "need >= 0 steps (0: no load balancing)"));
  PetscCheck(pic->bal.interval >= 0, comm, PETSC_ERR_ARG_OUTOFRANGE, "-pic_balance_interval %" PetscInt_FMT " is out of range: need >= 0 steps (0: no load balancing)", pic->bal.interval);
  PetscCall(PICOptionsReal(PetscOptionsObject, "-pic_balance_threshold", "repartition when the most particles on a rank exceed the mean by this factor", "PICSetLoadBalance", &pic->bal.threshold, NULL, NULL));
  PetscCheck(pic->bal.threshold >= 1, comm, PETSC_ERR_ARG_OUTOFRANGE, "-pic_balance_threshold %g is out of range: need >= 1 (the largest rank's particles over the mean)", (double)pic->bal.threshold);
  if (pic->scheme.ops.setfromoptions) PetscCall((*pic->scheme.ops.setfromoptions)(pic, PetscOptionsObject));
  PetscCall(PICCheckpointSetFromOptions(pic, PetscOptionsObject));
  PetscCall(PICBoundsSetFromOptions(pic, PetscOptionsObject));
  PetscOptionsEnd();
  pic->setfromoptionscalled = PETSC_TRUE;

  PetscCall(PICTSSetFromOptions(pic));
  PetscFunctionReturn(0);
}
