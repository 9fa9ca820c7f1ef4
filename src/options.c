/*
   The options of the PIC object: PICSetFromOptions(), the one options block to which each part
   contributes its own set-from-options, and the readers that it and the parts use.

   Where a value is checked:
     - the readers (PICOptionsInt(), PICOptionsReal(), ...) check only what the text of an option
       can get wrong: a missing value, not a number, an integer beyond this build's PetscInt
       (read as 64-bit first), not finite, the wrong count of a list, a string too long;
     - the range of a value is checked once, by its setter (PICSetCFL(), PICSetCells(), the grid's
       parameter table in gridcreate.c, ...), which names the option; the options path hands the
       value to the setter, so that a bad value gets the same message from either path;
     - a check between values (periodic at one end, an inflow end without a state, more particles
       than a rank may hold) is made once, where the last of them is known.
*/
#include "picimpl.h"
#include <errno.h>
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

/* The option's name as the user writes it: -<prefix><opt without its dash> */
PetscErrorCode PICOptionName(const char pre[], const char opt[], char name[], size_t len)
{
  PetscFunctionBegin;
  PetscCall(PetscSNPrintf(name, len, "-%s%s", pre ? pre : "", opt[0] == '-' ? opt + 1 : opt));
  PetscFunctionReturn(0);
}

/* The name of the object's option opt ("-pic_cfl") with the object's prefix: the setters name
   the option of the value they refuse with it */
PetscErrorCode PICGetOptionName(PIC pic, const char opt[], char name[], size_t len)
{
  const char *pre;

  PetscFunctionBegin;
  PetscCall(PetscObjectGetOptionsPrefix((PetscObject)pic, &pre));
  PetscCall(PICOptionName(pre, opt, name, len));
  PetscFunctionReturn(0);
}

/*
   The readers of picgas's options. Every value goes through one of them, so that each kind of
   bad text gets one message that names the option:
     - an option given without a value (the last argument, "-pic_ppc ''", "-pic_cfl -pic_ppc 5")
       is an error, never ignored;
     - integers are read as 64-bit and checked against this build's PetscInt before PETSc's
       32-bit parsing sees them (which wraps 4294967299 to 3);
     - a real must be a finite number;
     - a list of numbers must have exactly its count ("-pic_domain 0,1,2" is an error);
     - a string may not be cut: a value longer than its buffer is an error.
   The range of the value is its setter's to check. allowed (NULL: the help text) says what is
   allowed, in the words of the setter's message.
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

/* An integer option that fits a PetscInt (the value's range is its setter's); *set (may be
   NULL) says whether it was given */
PetscErrorCode PICOptionsInt(PetscOptionItems *PetscOptionsObject, const char opt[], const char text[], const char man[], PetscInt *value, PetscBool *set, const char allowed[])
{
  const char *raw;

  PetscFunctionBegin;
  if (!allowed) allowed = text;
  PetscCall(PICOptionsGetValue(PetscOptionsObject, opt, allowed, &raw));
  if (set) *set = raw ? PETSC_TRUE : PETSC_FALSE;
  if (raw) PetscCall(PICCheckIntText(PetscOptionsObject->comm, PetscOptionsObject->prefix, opt, raw, PETSC_MIN_INT, PETSC_MAX_INT, allowed));
  PetscCall(PetscOptionsInt(opt, text, man, *value, value, NULL));
  PetscFunctionReturn(0);
}

/* A real option, a finite number; *set (may be NULL) says whether it was given */
PetscErrorCode PICOptionsReal(PetscOptionItems *PetscOptionsObject, const char opt[], const char text[], const char man[], PetscReal *value, PetscBool *set, const char allowed[])
{
  const char *raw;
  char        name[256];

  PetscFunctionBegin;
  if (!allowed) allowed = text;
  PetscCall(PICOptionsGetValue(PetscOptionsObject, opt, allowed, &raw));
  PetscCall(PICOptionName(PetscOptionsObject->prefix, opt, name, sizeof(name)));
  if (set) *set = raw ? PETSC_TRUE : PETSC_FALSE;
  if (PetscOptionsReal(opt, text, man, *value, value, NULL)) SETERRQ(PetscOptionsObject->comm, PETSC_ERR_ARG_WRONG, "%s '%s' is not a number: %s", name, raw ? raw : "", allowed);
  PetscCheck(!raw || !PetscIsInfOrNanReal(*value), PetscOptionsObject->comm, PETSC_ERR_ARG_OUTOFRANGE, "%s '%s' is not a finite number: %s", name, raw, allowed);
  PetscFunctionReturn(0);
}

/* Exactly n finite numbers, separated by commas */
PetscErrorCode PICOptionsRealArray(PetscOptionItems *PetscOptionsObject, const char opt[], const char text[], const char man[], PetscReal v[], PetscInt n, PetscBool *set, const char allowed[])
{
  const char *raw;
  PetscInt    got = 1, m = n;
  PetscReal   w[16];
  char        name[256];

  PetscFunctionBegin;
  PetscCheck(n <= 16, PETSC_COMM_SELF, PETSC_ERR_PLIB, "PICOptionsRealArray() reads at most 16 numbers");
  PetscCall(PICOptionsGetValue(PetscOptionsObject, opt, allowed, &raw));
  *set = PETSC_FALSE;
  if (!raw) {
    /* listed by -help */
    PetscCall(PetscOptionsRealArray(opt, text, man, v, &m, NULL));
    PetscFunctionReturn(0);
  }
  PetscCall(PICOptionName(PetscOptionsObject->prefix, opt, name, sizeof(name)));
  for (const char *c = raw; *c; c++) got += *c == ',';
  PetscCheck(got == n, PetscOptionsObject->comm, PETSC_ERR_ARG_WRONG, "%s '%s' has %" PetscInt_FMT " number%s: need %s", name, raw, got, got == 1 ? "" : "s", allowed);
  PetscCall(PetscArraycpy(w, v, n));
  if (PetscOptionsRealArray(opt, text, man, w, &m, set) || m != n) SETERRQ(PetscOptionsObject->comm, PETSC_ERR_ARG_WRONG, "%s '%s' is not %" PetscInt_FMT " numbers: %s", name, raw, n, allowed);
  for (PetscInt i = 0; i < n; i++) PetscCheck(!PetscIsInfOrNanReal(w[i]), PetscOptionsObject->comm, PETSC_ERR_ARG_OUTOFRANGE, "%s '%s' is not %" PetscInt_FMT " finite numbers: %s", name, raw, n, allowed);
  PetscCall(PetscArraycpy(v, w, n));
  PetscFunctionReturn(0);
}

/* A string option that must have a value, at most len - 1 characters (never cut) */
PetscErrorCode PICOptionsString(PetscOptionItems *PetscOptionsObject, const char opt[], const char text[], const char man[], const char def[], char buf[], size_t len, PetscBool *set, const char what[])
{
  const char *raw;
  size_t      l;
  char        name[256];

  PetscFunctionBegin;
  PetscCall(PICOptionsGetValue(PetscOptionsObject, opt, what, &raw));
  if (raw) {
    PetscCall(PICOptionName(PetscOptionsObject->prefix, opt, name, sizeof(name)));
    PetscCall(PetscStrlen(raw, &l));
    PetscCheck(l < len, PetscOptionsObject->comm, PETSC_ERR_ARG_OUTOFRANGE, "%s: the value is %zu characters long, at most %zu are allowed (%s)", name, l, len - 1, what);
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

/* The names of a PETSc enum list (which ends with the type name, the prefix and NULL), ", "
   between them, into buf: the choices a message lists */
PetscErrorCode PICEnumNames(const char *const list[], char buf[], size_t size)
{
  PetscInt n = 0;

  PetscFunctionBegin;
  while (list[n]) n++;
  buf[0] = 0;
  for (PetscInt i = 0; i < n - 2; i++) {
    size_t len;
    PetscCall(PetscStrlen(buf, &len));
    PetscCall(PetscSNPrintf(buf + len, size - len, "%s%s", i ? ", " : "", list[i]));
  }
  PetscFunctionReturn(0);
}

/* A choice among the names of a PETSc enum list, with an error that lists them on an unknown
   name */
PetscErrorCode PICOptionsChoice(PetscOptionItems *PetscOptionsObject, const char opt[], const char text[], const char man[], const char *const list[], PetscInt *value)
{
  char      buf[256], help[512], name[256];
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
    char choices[256];
    PetscCall(PICEnumNames(list, choices, sizeof(choices)));
    PetscCall(PICOptionName(PetscOptionsObject->prefix, opt, name, sizeof(name)));
    SETERRQ(PetscOptionsObject->comm, PETSC_ERR_ARG_UNKNOWN_TYPE, "unknown value '%s' for %s: choose one of %s", buf, name, choices);
  }
}

/* A registered type chosen by name with PetscOptionsFList (so -help lists the registered
   names); an unknown name fails in the setter, listing them. The setter runs only if the name
   changes, so that a type's settings made by the scene (e.g. p_inf of the stiffened gas)
   survive the option naming the same type. */
PetscErrorCode PICOptionsType(PetscOptionItems *PetscOptionsObject, const char opt[], const char text[], const char man[], PetscFunctionList list, const char current[], PetscErrorCode (*setter)(PIC, const char[]))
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
  MPI_Comm comm = PetscObjectComm((PetscObject)pic);
  size_t   lsub = strlen(sub);
  PetscInt n;
  char   **names, **values, bad[256] = "", badval[256] = "", list[512] = "";
  int      kind = 0; /* 1: not read, 2: a value other than picgas's */
  PetscFunctionBegin;
  PetscCall(PetscOptionsLeftGet(((PetscObject)pic)->options, &n, &names, &values));
  for (PetscInt i = 0; i < n && !kind; i++) {
    const char *nm = names[i][0] == '-' ? names[i] + 1 : names[i];
    if (strncasecmp(nm, sub, lsub)) continue;
    nm += lsub;
    for (size_t f = 0; f < sizeof(fam) / sizeof(fam[0]) && !kind; f++) {
      const size_t lf    = strlen(fam[f].family);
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

/* The options PETSc's TS and DMDA read themselves under the object's prefix (pic_), those that
   PICCheckPETScOptionNames() lets through: their values are checked here first, so that an error
   names the option and an integer is never wrapped to 32 bits by PETSc's parser (4294967306
   steps would be 10). These values have no setter of picgas's (PETSc reads them), so their
   ranges are checked here, once; the final time goes through PICSetFinalTime() after the TS has
   read it. -pic_da_grid_x is the object's own option (PICSetCells()). */
static PetscErrorCode PICCheckPETScOptions(PIC pic, const char sub[])
{
  static const struct {
    const char *name;
    PetscBool   isint;
    PetscInt64  lo, hi;
    const char *what;
  } opts[] = {
    {"-ts_max_time", PETSC_FALSE, 0, 0, "a number (the final time, > 0)"},
    {"-ts_max_steps", PETSC_TRUE, 0, PETSC_MAX_INT, "an integer, the most steps, 0 <= N <= 2147483647"},
    {"-ts_max_reject", PETSC_TRUE, 0, 60, "an integer, halvings of a failing step, 0 <= N <= 60"},
    {"-ts_adapt_dt_max", PETSC_FALSE, 0, 0, "a number (the largest time step)"},
    {"-ts_adapt_dt_min", PETSC_FALSE, 0, 0, "a number (the smallest time step)"},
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

/* The particles and the cells (-pic_ppc, -pic_da_grid_x), and whether a rank can hold them */
static PetscErrorCode PICParticlesSetFromOptions(PIC pic, PetscOptionItems *PetscOptionsObject)
{
  PetscInt    ppc = pic->ppc, cells = pic->cells;
  PetscMPIInt size;

  PetscFunctionBegin;
  PetscCall(PICOptionsInt(PetscOptionsObject, "-pic_ppc", "particles per cell, at least 1", "PICSetParticlesPerCell", &ppc, NULL, "particles per cell must be at least 1 and at most 268435455"));
  PetscCall(PICSetParticlesPerCell(pic, ppc));
  PetscCall(PICOptionsInt(PetscOptionsObject, "-pic_da_grid_x", "number of cells, at least 2 and at least the number of ranks", "PICSetCells", &cells, NULL, "need at least 2 cells (and at most 2147483647)"));
  PetscCall(PICSetCells(pic, cells));
  /* with 32-bit indices a rank's particle count must fit (with room for those that arrive) */
  PetscCallMPI(MPI_Comm_size(PetscOptionsObject->comm, &size));
  PetscCheck((PetscInt64)pic->cells * pic->ppc <= (PetscInt64)size * (PETSC_MAX_INT / 8), PetscOptionsObject->comm, PETSC_ERR_ARG_OUTOFRANGE, "-pic_da_grid_x %" PetscInt_FMT " with -pic_ppc %" PetscInt_FMT " is %lld particles: too many for %d ranks (at most %d per rank with this build's 32-bit indices)", pic->cells, pic->ppc,
             (long long)pic->cells * pic->ppc, size, (int)(PETSC_MAX_INT / 8));
  PetscFunctionReturn(0);
}

/* The particles' split and merge limits (after the grid: every -pic_grid_interval steps) */
static PetscErrorCode PICResampleSetFromOptions(PIC pic, PetscOptionItems *PetscOptionsObject)
{
  PetscInt lo = pic->ppcmin, hi = pic->ppcmax;

  PetscFunctionBegin;
  PetscCall(PICOptionsInt(PetscOptionsObject, "-pic_ppc_min", "split particles of cells with fewer than this many (every -pic_grid_interval steps; 0: never)", "PICSetFromOptions", &lo, NULL, "need >= 0 and at most 134217727 (0: no splitting)"));
  PetscCall(PICOptionsInt(PetscOptionsObject, "-pic_ppc_max", "merge particles of cells with more than this many (every -pic_grid_interval steps; 0: never)", "PICSetFromOptions", &hi, NULL, "need >= 0 (0: no merging)"));
  PetscCall(PICSetParticleLimits(pic, lo, hi));
  PetscFunctionReturn(0);
}

/* The ends: -pic_bc_left/right and the inflow states; an inflow end needs a state */
static PetscErrorCode PICEndsSetFromOptions(PIC pic, PetscOptionItems *PetscOptionsObject)
{
  const char *opt[2] = {"-pic_bc_left", "-pic_bc_right"}, *iopt[2] = {"-pic_inflow_left", "-pic_inflow_right"};
  PetscInt    bc[2];
  PetscBool   bcset = PETSC_FALSE;

  PetscFunctionBegin;
  for (PetscInt side = 0; side < 2; side++) {
    PetscReal w[3];
    PetscBool set;
    bc[side] = pic->bc[side];
    PetscCall(PICOptionsChoice(PetscOptionsObject, opt[side], side ? "Boundary condition at the right end" : "Boundary condition at the left end", "PICSetBoundary", PICBCTypes, &bc[side]));
    if (bc[side] != (PetscInt)pic->bc[side]) bcset = PETSC_TRUE;
    PetscCall(PetscArraycpy(w, pic->inflow[side], 3));
    PetscCall(PICOptionsRealArray(PetscOptionsObject, iopt[side], "Inflow state rho,u,p at this end (with -pic_bc_* inflow)", "PICSetInflowState", w, 3, &set, "three numbers rho,u,p with rho > 0, p >= 0"));
    if (set) PetscCall(PICSetInflowState(pic, side, w));
  }
  if (bcset) PetscCall(PICSetBoundary(pic, (PICBCType)bc[0], (PICBCType)bc[1]));
  for (PetscInt side = 0; side < 2; side++) {
    char name[256], iname[256];
    PetscCall(PICGetOptionName(pic, opt[side], name, sizeof(name)));
    PetscCall(PICGetOptionName(pic, iopt[side], iname, sizeof(iname)));
    PetscCheck(pic->bc[side] != PIC_BC_INFLOW || pic->inflow[side][0] > 0, PetscOptionsObject->comm, PETSC_ERR_ARG_WRONGSTATE, "%s inflow needs a state: give %s rho,u,p with rho > 0", name, iname);
  }
  PetscFunctionReturn(0);
}

/* The files: the output and the reference of the L1 errors; -pic_view */
static PetscErrorCode PICFilesSetFromOptions(PIC pic, PetscOptionItems *PetscOptionsObject)
{
  PetscBool none, set;

  PetscFunctionBegin;
  PetscCall(PICOptionsPath(PetscOptionsObject, "-pic_output", "HDF5 file written at the end of the run (none: no output)", "PICSetOutputFile", pic->output, pic->output, sizeof(pic->output), NULL, "an HDF5 file name, or none for no output"));
  PetscCall(PetscStrcasecmp(pic->output, "none", &none));
  if (none) pic->output[0] = 0; /* as -pic_reference none: the word, not a file named "none" */
  if (!pic->reference[0]) {
    PetscCall(PetscStrncpy(pic->reference, pic->scene.exact ? "exact" : "none", sizeof(pic->reference)));
    pic->refdefault = PETSC_TRUE;
  }
  PetscCall(PICOptionsPath(PetscOptionsObject, "-pic_reference", "Reference for the L1 errors: exact, none or a picgas HDF5 file at the same time", "PICSetReference", pic->reference, pic->reference, sizeof(pic->reference), &set, "exact, none or a picgas HDF5 output at the same time"));
  if (set) pic->refdefault = PETSC_FALSE;
  PetscCall(PetscOptionsName("-pic_view", "View the object after set-up", "PICView", NULL));
  PetscFunctionReturn(0);
}

/* The particles' order and the load balance across the ranks */
static PetscErrorCode PICBalanceSetFromOptions(PIC pic, PetscOptionItems *PetscOptionsObject)
{
  PetscReal sort = pic->sortthreshold, threshold = pic->bal.threshold;
  PetscInt  interval = pic->bal.interval;
  PetscBool set;

  PetscFunctionBegin;
  PetscCall(PICOptionsReal(PetscOptionsObject, "-pic_sort_threshold", "re-sort a rank's particles by cell when the out-of-order runs of one particle pass reach this fraction of its particles (0: never)", "PICSetFromOptions", &sort, &set, NULL));
  if (set) PetscCall(PICSetSortThreshold(pic, sort));
  PetscCall(PICOptionsInt(PetscOptionsObject, "-pic_balance_interval", "every this many steps, repartition the cells by particle count if the ranks are out of balance (0: never)", "PICSetLoadBalance", &interval, NULL, "need >= 0 steps (0: no load balancing)"));
  PetscCall(PICOptionsReal(PetscOptionsObject, "-pic_balance_threshold", "repartition when the most particles on a rank exceed the mean by this factor", "PICSetLoadBalance", &threshold, NULL, NULL));
  PetscCall(PICSetLoadBalance(pic, interval, threshold));
  PetscFunctionReturn(0);
}

/* The time stepper: a TSPIC under the object's sub-prefix, with the final time of the scene, the
   CFL adaptor and PETSc's own options (checked first by PICCheckPETScOptions(); the final time
   the TS read goes through its setter) */
static PetscErrorCode PICTSSetFromOptions(PIC pic)
{
  MPI_Comm  comm = PetscObjectComm((PetscObject)pic);
  char      sub[256];
  PetscBool flg;
  PetscReal tmax;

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
  PetscCheck(flg, comm, PETSC_ERR_ARG_WRONG, "-%sts_type must be '%s': the PIC step is not an ODE right-hand side", sub, TSPIC);
  PetscCall(TSGetMaxTime(pic->ts, &tmax));
  PetscCall(PICSetFinalTime(pic, tmax));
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
   One options block: each part reads its own options in it (the scene, the interpolation, the
   density update, the grid, the viscosity, the gas and its EOS, the scheme, the checkpoints, the
   run bounds) and hands every value to its setter, which checks it. The scene's create routine
   runs first (when -pic_scene names another scene), so that the other options override its
   defaults. -pic_restart is read before the block: the checkpoint's options are the defaults of
   all the others. PETSc's TS reads its options after the block (TSSetFromOptions()), the DMDA
   at set-up; the monitors open their viewers at set-up.

   Level: beginner
@*/
PetscErrorCode PICSetFromOptions(PIC pic)
{
  PetscFunctionBegin;
  PetscValidHeaderSpecific(pic, PIC_CLASSID, 1);
  /* -pic_restart first: the checkpoint's options are the defaults of everything below */
  PetscCall(PICRestartSetFromOptions(pic));
  PetscObjectOptionsBegin((PetscObject)pic);
  PetscCall(PICSceneSetFromOptions(pic, PetscOptionsObject));
  PetscCall(PICOptionsType(PetscOptionsObject, "-pic_scheme", "Scheme: classic p(rho_i,e_i), individual particle densities, or lagrange", "PICSetSchemeType", PICSchemeList, pic->scheme.name, PICSetSchemeType));
  PetscCall(PICInterpolationSetFromOptions(pic, PetscOptionsObject));
  PetscCall(PICDensityUpdateSetFromOptions(pic, PetscOptionsObject));
  PetscCall(PICParticlesSetFromOptions(pic, PetscOptionsObject));
  PetscCall(PICGridSetFromOptions(pic, PetscOptionsObject));
  PetscCall(PICResampleSetFromOptions(pic, PetscOptionsObject));
  {
    PetscReal cfl = pic->cfl;
    PetscBool set;
    PetscCall(PICOptionsReal(PetscOptionsObject, "-pic_cfl", "Courant factor alpha of (11), 0 < alpha < 1", "PICSetCFL", &cfl, &set, NULL));
    if (set) PetscCall(PICSetCFL(pic, cfl));
  }
  PetscCall(PICViscositySetFromOptions(pic, PetscOptionsObject));
  PetscCall(PICEOSSetFromOptions(pic, PetscOptionsObject));
  {
    PetscReal dom[2] = {pic->xmin, pic->xmax};
    PetscBool set;
    PetscCall(PICOptionsRealArray(PetscOptionsObject, "-pic_domain", "Domain xmin,xmax", "PICSetDomain", dom, 2, &set, "two numbers xmin,xmax with xmin < xmax"));
    if (set) PetscCall(PICSetDomain(pic, dom[0], dom[1]));
  }
  PetscCall(PICEndsSetFromOptions(pic, PetscOptionsObject));
  /* after the ends: a scene with open ends keeps the ends the options chose (riemann) */
  if (pic->scene.setfromoptions) PetscCall((*pic->scene.setfromoptions)(pic, PetscOptionsObject, pic->scene.setfromoptionsctx));
  PetscCall(PICFilesSetFromOptions(pic, PetscOptionsObject));
  PetscCall(PICSeriesSetFromOptions(pic, PetscOptionsObject));
  PetscCall(PICHistorySetFromOptions(pic, PetscOptionsObject));
  PetscCall(PICBalanceSetFromOptions(pic, PetscOptionsObject));
  if (pic->scheme.ops.setfromoptions) PetscCall((*pic->scheme.ops.setfromoptions)(pic, PetscOptionsObject));
  PetscCall(PICCheckpointSetFromOptions(pic, PetscOptionsObject));
  PetscCall(PICBoundsSetFromOptions(pic, PetscOptionsObject));
  PetscOptionsEnd();
  pic->setfromoptionscalled = PETSC_TRUE;

  PetscCall(PICTSSetFromOptions(pic));
  PetscFunctionReturn(0);
}
