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
#include <petsc/private/tsimpl.h>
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

/* Notes the name opt ("-pic_cfl", without the object's prefix) as one that a part of the run
   reads: the candidates of "did you mean" (PICCheckOptionsLeft()) */
PetscErrorCode PICOptionsNoteName(PIC pic, const char opt[])
{
  PetscBool same;

  PetscFunctionBegin;
  for (PetscInt i = 0; i < pic->nknownopts; i++) {
    PetscCall(PetscStrcmp(pic->knownopts[i], opt, &same));
    if (same) PetscFunctionReturn(0);
  }
  if (pic->nknownopts == pic->maxknownopts) {
    PetscInt n = pic->maxknownopts ? 2 * pic->maxknownopts : 128;
    PetscCall(PetscRealloc(n * sizeof(char *), &pic->knownopts));
    pic->maxknownopts = n;
  }
  PetscCall(PetscStrallocpy(opt, &pic->knownopts[pic->nknownopts++]));
  PetscFunctionReturn(0);
}

/* The value of option opt as given, NULL when the option is not set; an error when it is set
   without a value. what says what the value should be. */
PetscErrorCode PICOptionsGetValue(PetscOptionItems *PetscOptionsObject, const char opt[], const char what[], const char **value)
{
  PetscBool set;
  char      name[256];

  PetscFunctionBegin;
  *value = NULL;
  if (PetscOptionsObject->object && PetscOptionsObject->object->classid == PIC_CLASSID) PetscCall(PICOptionsNoteName((PIC)PetscOptionsObject->object, opt));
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

/* A boolean option: no value (true), or 1/0, true/false, yes/no, on/off in any case; another
   value is refused naming the option (PETSc's reader would not name it). *set (may be NULL) says
   whether it was given. */
PetscErrorCode PICOptionsBool(PetscOptionItems *PetscOptionsObject, const char opt[], const char text[], const char man[], PetscBool *value, PetscBool *set)
{
  static const char *words[] = {"1", "0", "true", "false", "yes", "no", "on", "off"};
  const char        *raw;
  PetscBool          given, known = PETSC_FALSE;
  char               name[256];

  PetscFunctionBegin;
  if (PetscOptionsObject->object && PetscOptionsObject->object->classid == PIC_CLASSID) PetscCall(PICOptionsNoteName((PIC)PetscOptionsObject->object, opt));
  PetscCall(PetscOptionsFindPair(PetscOptionsObject->options, PetscOptionsObject->prefix, opt, &raw, &given));
  if (given && raw && raw[0]) {
    for (size_t i = 0; i < PETSC_STATIC_ARRAY_LENGTH(words) && !known; i++) PetscCall(PetscStrcasecmp(raw, words[i], &known));
    PetscCall(PICOptionName(PetscOptionsObject->prefix, opt, name, sizeof(name)));
    PetscCheck(known, PetscOptionsObject->comm, PETSC_ERR_ARG_WRONG, "%s %s: give 1 or 0 (true/false, yes/no, on/off), or no value for 1", name, raw);
  }
  PetscCall(PetscOptionsBool(opt, text, man, *value, value, set));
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
    /* listed by -help with all its n values (PetscOptionsRealArray() would show the first only:
       it takes the count of an option not given as 0) */
    if (PetscOptionsObject->printhelp && PetscOptionsObject->count == 1 && !PetscOptionsObject->alreadyprinted) {
      PetscCall((*PetscHelpPrintf)(PetscOptionsObject->comm, "  -%s%s <", PetscOptionsObject->prefix ? PetscOptionsObject->prefix : "", opt + 1));
      for (PetscInt i = 0; i < n; i++) PetscCall((*PetscHelpPrintf)(PetscOptionsObject->comm, "%s%g", i ? "," : "", (double)v[i]));
      PetscCall((*PetscHelpPrintf)(PetscOptionsObject->comm, ">: %s (%s)\n", text, man));
    }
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

/* -help while PETSc's own set-from-options of the objects picgas owns run (its TS, with the
   SNES and KSP TSSetOptionsPrefix() makes, the DMDAs and the swarm at set-up): muted. They would list every option of a
   general TS and DMDA (700 lines, the DMDA's cell count twice, a time span of garbage), of
   which picgas's explicit step reads a few; PICPETScOptionsView() lists those. Nested calls
   nest. PICHelpUnmute() comes also after an error of the call between (then the error is
   returned). */
static int       PICHelpMuted;     /* nesting depth */
static PetscBool PICHelpHidden;    /* -help was taken out of the database */
static char      PICHelpValue[64]; /* its value ("intro", or none) */
static PetscBool PICHelpHadValue;

/* PETSc reads -help through PetscOptionsHasHelp(), also where it lists the types of a family
   (PetscOptionsFList()): the option is taken out of the default database and put back */
PetscErrorCode PICHelpMute(void)
{
  PetscBool   help;
  const char *value;

  PetscFunctionBegin;
  if (PICHelpMuted++) PetscFunctionReturn(0);
  PetscCall(PetscOptionsHasHelp(NULL, &help));
  PICHelpHidden = help;
  if (!help) PetscFunctionReturn(0);
  PetscCall(PetscOptionsFindPair(NULL, NULL, "-help", &value, NULL));
  PICHelpHadValue = (PetscBool)(value && value[0]);
  PetscCall(PetscStrncpy(PICHelpValue, PICHelpHadValue ? value : "", sizeof(PICHelpValue)));
  PetscCall(PetscOptionsClearValue(NULL, "-help"));
  PetscFunctionReturn(0);
}

PetscErrorCode PICHelpUnmute(void)
{
  PetscFunctionBegin;
  if (!PICHelpMuted || --PICHelpMuted) PetscFunctionReturn(0);
  if (PICHelpHidden) PetscCall(PetscOptionsSetValue(NULL, "-help", PICHelpHadValue ? PICHelpValue : NULL));
  PICHelpHidden = PETSC_FALSE;
  PetscFunctionReturn(0);
}

/* The options of PETSc's TS and DMDA under the object's prefix that picgas's time stepper and
   grid use. The TS runs one whole PIC step with the CFL bound as its step (tspic.c) and the DMDA
   holds the cells the faces were built for: any other -pic_ts_, -pic_da_ or -pic_dm_ option would
   be ignored, change the problem behind the faces' back (-pic_da_refine) or the time the
   errors refer to (-pic_ts_init_time, -pic_ts_time_span, -pic_ts_exact_final_time stepover), or
   crash inside PETSc (-pic_ts_rhs_jacobian_test_mult, -pic_ts_dmswarm_monitor_moments): each is
   refused, naming the ones that are read. */
/* clang-format off */
static const struct {
  const char *name, *value, *help; /* value: how -help shows it (a format: the number read) */
} PICPETScOptions[] = {
  {"ts_max_time",         "<%g>",     "final time; the last step is shortened to land on it (TSSetMaxTime)"},
  {"ts_max_steps",        "<%.0f>",     "stop after this many steps (TSSetMaxSteps)"},
  {"ts_max_reject",       "<%.0f>",     "halvings of a failing step before the run stops, 0 to 60 (TSSetMaxStepRejections)"},
  {"ts_monitor",          "[viewer]", "one line per step: step, dt, time (TSMonitorDefault)"},
  {"ts_monitor_frequency", "<%.0f>",    "the monitor lines (-pic_ts_monitor, -pic_monitor_totals, -pic_monitor_extrema) every N steps and at the last"},
  {"ts_adapt_monitor",    "[viewer]", "the step size chosen, and each retried step (TSAdaptSetMonitor)"},
  {"ts_adapt_dt_min",     "<%g>",     "smallest time step TSAdapt may choose: above the CFL bound the run stops (TSAdaptSetStepLimits)"},
  {"ts_adapt_dt_max",     "<%g>",     "largest time step (TSAdaptSetStepLimits)"},
  {"ts_view",             "[viewer]", "the time stepper at the end of the run (TSView)"},
  {"ts_view_pre",         "[viewer]", "the time stepper before the run (TSView)"},
  {"ts_type",             "<pic>",    "only pic: one PIC step per time step"},
  {"ts_exact_final_time", "<matchstep>", "only matchstep: the run lands on the final time"},
  {"ts_adapt_type",       "<cfl>",    "only cfl: the step is the CFL bound of the state (-pic_cfl)"},
  {"da_grid_x",           NULL,       NULL}, /* the object's own (PICSetCells()), listed in its block */
  {"da_processors_x",     "<ranks>",  "ranks along x, the number of ranks (DMDASetNumProcs)"},
  {"da_overlap",          "<0>",      "overlap of the ranks' cells (DMDASetOverlap)"},
  {"da_view",             "[viewer]", "the grid's DMDA after set-up (DMView)"},
  {"dm_view",             "[viewer]", "the grid's DM after set-up (DMView)"},
};
/* clang-format on */

/* -help: the options of PETSc's TS and DMDA that picgas reads (the others are refused), with the
   current values of the TS's */
PetscErrorCode PICPETScOptionsView(PIC pic)
{
  MPI_Comm  comm = PetscObjectComm((PetscObject)pic);
  char      sub[256];
  PetscBool help;
  TSAdapt   adapt;
  PetscReal dtmin, dtmax, tmax;
  PetscInt  maxsteps;

  PetscFunctionBegin;
  PetscCall(PetscOptionsHasHelp(((PetscObject)pic)->options, &help));
  if (!help) PetscFunctionReturn(0);
  PetscCall(PICGetSubPrefix(pic, sub, sizeof(sub)));
  PetscCall(TSGetAdapt(pic->ts, &adapt));
  PetscCall(TSAdaptGetStepLimits(adapt, &dtmin, &dtmax));
  PetscCall(TSGetMaxTime(pic->ts, &tmax));
  PetscCall(TSGetMaxSteps(pic->ts, &maxsteps));
  PetscCall((*PetscHelpPrintf)(comm, "----------------------------------------\nTime stepper (TS) and grid (DMDA) options that picgas reads (its TS and DMDA take no other):\n"));
  for (size_t q = 0; q < sizeof(PICPETScOptions) / sizeof(PICPETScOptions[0]); q++) {
    const char *name = PICPETScOptions[q].name;
    double      v    = 0;
    char        value[64];
    if (!PICPETScOptions[q].help) continue;
    if (!strcmp(name, "ts_max_time")) v = (double)tmax;
    else if (!strcmp(name, "ts_max_steps")) v = (double)maxsteps;
    else if (!strcmp(name, "ts_max_reject")) v = (double)pic->ts->max_reject;
    else if (!strcmp(name, "ts_monitor_frequency")) v = (double)PetscMax(pic->ts->monitorFrequency, 1); /* 0 and 1: every step */
    else if (!strcmp(name, "ts_adapt_dt_min")) v = (double)dtmin;
    else if (!strcmp(name, "ts_adapt_dt_max")) v = (double)dtmax;
    PetscCall(PetscSNPrintf(value, sizeof(value), PICPETScOptions[q].value, v));
    PetscCall((*PetscHelpPrintf)(comm, "  -%s%s %s: %s\n", sub, name, value, PICPETScOptions[q].help));
  }
  PetscFunctionReturn(0);
}

static PetscInt PICEditDistance(const char *, const char *);

/* The PETSc option picgas reads nearest to nm ("ts_max_tme"), within 2 edits, or NULL */
static const char *PICNearestPETScOption(const char nm[])
{
  const char *best  = NULL;
  PetscInt    bestd = 3;

  for (size_t q = 0; q < sizeof(PICPETScOptions) / sizeof(PICPETScOptions[0]); q++) {
    PetscInt d = PICEditDistance(nm, PICPETScOptions[q].name);
    if (d < bestd) {
      bestd = d;
      best  = PICPETScOptions[q].name;
    }
  }
  return best;
}

static PetscErrorCode PICCheckPETScOptionNames(PIC pic, const char sub[])
{
  static const struct {
    const char *family, *what;
  } fam[] = {
    {"ts_", "time stepper (one PIC step, its dt the CFL bound)"},
    {"da_", "grid"},
    {"dm_", "grid"},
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
      for (size_t k = 0; k < sizeof(PICPETScOptions) / sizeof(PICPETScOptions[0]); k++)
        if (!strcasecmp(nm, PICPETScOptions[k].name)) found = PETSC_TRUE;
      (void)PetscSNPrintf(bad, sizeof(bad), "-%s%s", sub, nm);
      if (!found) {
        kind = 1;
        for (size_t k = 0; k < sizeof(PICPETScOptions) / sizeof(PICPETScOptions[0]); k++) {
          size_t l = strlen(list);
          if (strncmp(PICPETScOptions[k].name, fam[f].family, lf)) continue;
          (void)PetscSNPrintf(list + l, sizeof(list) - l, "%s-%s%s", l ? ", " : "", sub, PICPETScOptions[k].name);
        }
        (void)PetscSNPrintf(badval, sizeof(badval), "%s", fam[f].what);
      } else {
        /* the options whose value picgas fixes: another value, or none, is refused here with the
           reason (PETSc said "Unknown TS type: bogus", or took an empty value as no change) */
        static const struct {
          const char *name, *value, *why;
          PetscBool   anycase; /* an enum of PETSc's (any case), else a type name */
        } fixed[] = {
          {"ts_type", TSPIC, "it must be 'pic': the PIC step is not an ODE right-hand side", PETSC_FALSE},
          {"ts_adapt_type", TSADAPTCFL, "it must be 'cfl': the step is the CFL bound of the state (set -pic_cfl)", PETSC_FALSE},
          {"ts_exact_final_time", "matchstep", "the run lands on the final time (matchstep), which the errors and the summary refer to", PETSC_TRUE},
        };
        for (size_t q = 0; q < sizeof(fixed) / sizeof(fixed[0]) && !kind; q++) {
          const char *v = values[i] ? values[i] : "";
          if (strcasecmp(nm, fixed[q].name) || !(v[0] ? (fixed[q].anycase ? strcasecmp(v, fixed[q].value) : strcmp(v, fixed[q].value)) : 1)) continue;
          kind = 2;
          (void)PetscSNPrintf(badval, sizeof(badval), "%s: %s", v[0] ? v : "needs a value", fixed[q].why);
        }
      }
    }
  }
  PetscCall(PetscOptionsLeftRestore(((PetscObject)pic)->options, &n, &names, &values));
  if (kind == 1) {
    const char *near = PICNearestPETScOption(bad + 1 + lsub);
    PetscCheck(!near, comm, PETSC_ERR_ARG_WRONG, "%s is not used by picgas's %s: did you mean -%s%s? (the options of it that are read are %s)", bad, badval, sub, near, list);
  }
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
    {"-ts_monitor_frequency", PETSC_TRUE, 1, PETSC_MAX_INT, "an integer, the steps between monitor lines, N >= 1"},
    {"-ts_adapt_dt_max", PETSC_FALSE, 1, 0, "a finite number, the largest time step, > 0"},
    {"-ts_adapt_dt_min", PETSC_FALSE, 0, 0, "a finite number, the smallest time step, >= 0"},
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
    /* a real: finite (1e400 reads as inf) and, for the step limits, in range (lo 1: > 0, else >= 0);
       the final time's range is PICSetFinalTime()'s */
    PetscCheck(PICIsFinite(r), comm, PETSC_ERR_ARG_OUTOFRANGE, "-%s%s '%s' is out of range: need %s", sub, opts[q].name + 1, raw, opts[q].what);
    if (strcmp(opts[q].name, "-ts_max_time")) PetscCheck(opts[q].lo ? r > 0 : r >= 0, comm, PETSC_ERR_ARG_OUTOFRANGE, "-%s%s '%s' is out of range: need %s", sub, opts[q].name + 1, raw, opts[q].what);
  }
  {
    /* the DMDA's layout is picgas's own (every rank along x, its ghost cells exchanged by
       picgas): values that ask for another one were range-checked and then ignored */
    PetscInt    v;
    PetscBool   set;
    PetscMPIInt size;
    PetscCallMPI(MPI_Comm_size(comm, &size));
    PetscCall(PetscOptionsGetInt(((PetscObject)pic)->options, sub, "-da_processors_x", &v, &set));
    PetscCheck(!set || v == size, comm, PETSC_ERR_ARG_OUTOFRANGE, "-%sda_processors_x %" PetscInt_FMT " is out of range: the grid is split along x over all the ranks, so it must be the number of ranks, %d (or left out)", sub, v, size);
    PetscCall(PetscOptionsGetInt(((PetscObject)pic)->options, sub, "-da_overlap", &v, &set));
    PetscCheck(!set || v == 0, comm, PETSC_ERR_ARG_OUTOFRANGE, "-%sda_overlap %" PetscInt_FMT " is out of range: the ranks' cells do not overlap (picgas exchanges its own ghost cells), so it must be 0 (or left out)", sub, v);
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
  /* every particle has its id whether or not it is written, so that the run is the same */
  PetscCall(PICOptionsBool(PetscOptionsObject, "-pic_particle_ids", "write each particle's lasting id (the same on any number of ranks, kept through migration, splits and restarts) as /particles/id of the output, the id record of the series and in the checkpoints", "PICSetFromOptions", &pic->particleids, NULL));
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
  {
    PetscErrorCode ierr;
    PetscCall(PICHelpMute()); /* it makes the SNES and its KSP */
    ierr = TSSetOptionsPrefix(pic->ts, sub);
    PetscCall(PICHelpUnmute());
    PetscCall(ierr);
  }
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
  {
    PetscErrorCode ierr;
    PetscCall(PICHelpMute()); /* PICPETScOptionsView() lists what picgas reads */
    ierr = TSSetFromOptions(pic->ts);
    PetscCall(PICHelpUnmute());
    PetscCall(ierr);
  }
  PetscCall(PICTSMonitorFrequencySet(pic->ts)); /* -pic_ts_monitor_frequency */
  PetscCall(PICPETScOptionsView(pic));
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
  PetscCall(PICMaterialsSetFromOptions(pic, PetscOptionsObject));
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
  PetscCall(PetscOptionsBool("-pic_check_options", "Refuse the options that reach nothing (a typo, another scene's, -ts_* without -pic_) at set-up", "PICSetCheckOptions", pic->checkoptions, &pic->checkoptions, NULL));
  PetscOptionsEnd();
  pic->setfromoptionscalled = PETSC_TRUE;

  PetscCall(PICFileCheckViewerOptions(pic)); /* before TSSetFromOptions() opens -pic_ts_monitor's file */
  PetscCall(PICTSSetFromOptions(pic));
  PetscFunctionReturn(0);
}

/* The edit distance of a and b (optimal string alignment: insertions, deletions, substitutions
   and transpositions of neighbours count 1), or a large number for long names */
static PetscInt PICEditDistance(const char *a, const char *b)
{
  PetscInt d[3][65], la = (PetscInt)strlen(a), lb = (PetscInt)strlen(b);

  if (la > 64 || lb > 64) return PETSC_MAX_INT;
  for (PetscInt j = 0; j <= lb; j++) d[0][j] = j;
  for (PetscInt i = 1; i <= la; i++) {
    PetscInt *cur = d[i % 3], *prev = d[(i + 2) % 3], *prev2 = d[(i + 1) % 3];
    cur[0] = i;
    for (PetscInt j = 1; j <= lb; j++) {
      const PetscInt cost = a[i - 1] != b[j - 1];
      cur[j]              = PetscMin(PetscMin(prev[j] + 1, cur[j - 1] + 1), prev[j - 1] + cost);
      if (i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1]) cur[j] = PetscMin(cur[j], prev2[j - 2] + 1);
    }
  }
  return d[la % 3][lb];
}

/* The known name nearest to nm ("pic_ppcc": without the prefix and the dash), if near enough to
   be a typo of it: at most 1 edit in a name of up to 8 characters after pic_, 2 up to 16, else 3 */
static const char *PICNearestOption(PIC pic, const char nm[])
{
  static const char *others[] = {"-pic_scene", "-pic_view", "-pic_catch_signals", "-pic_lagrange_predictor", "-pic_monitor_totals", "-pic_monitor_extrema", "-pic_check_options", NULL};
  const char        *best     = NULL;
  PetscInt           bestd = PETSC_MAX_INT, len = (PetscInt)strlen(nm) - 4;
  const PetscInt     limit = len <= 8 ? 1 : (len <= 16 ? 2 : 3);
  static char        ts[64];

  for (PetscInt i = 0; i < pic->nknownopts; i++) {
    PetscInt d = PICEditDistance(nm, pic->knownopts[i] + 1);
    if (d < bestd) {
      bestd = d;
      best  = pic->knownopts[i];
    }
  }
  for (PetscInt i = 0; others[i]; i++) {
    PetscInt d = PICEditDistance(nm, others[i] + 1);
    if (d < bestd) {
      bestd = d;
      best  = others[i];
    }
  }
  for (size_t q = 0; q < sizeof(PICPETScOptions) / sizeof(PICPETScOptions[0]); q++) {
    char     name[64];
    PetscInt d;
    (void)PetscSNPrintf(name, sizeof(name), "pic_%s", PICPETScOptions[q].name);
    d = PICEditDistance(nm, name);
    if (d < bestd) {
      bestd = d;
      (void)PetscSNPrintf(ts, sizeof(ts), "-%s", name);
      best = ts;
    }
  }
  return bestd <= limit ? best : NULL;
}

/*
   The options that reached nothing, after the set-up (PICSetUp(), unless -pic_check_options 0
   or PICSetCheckOptions()): an option under the object's prefix and pic_ that nothing has read
   is a typo (with "did you mean" the nearest name a part of the run reads) or belongs to another
   scene or scheme: refused rather than run without it. So is an option of the objects picgas
   owns without its pic_ (-ts_max_steps, -da_grid_x: they reach nothing), and one written with
   two dashes. PETSc reads a few TS and DM viewing options only at the end of TSSolve(): they are
   looked up here first. PETSc's own late-read options (-log_view, -malloc_*, -viewer_*,
   -options_left, -info, -fp_trap, ...) are in none of these families. Not with -help (the run
   does not go on).
*/
PetscErrorCode PICCheckOptionsLeft(PIC pic)
{
  const char  *late[] = {"-pic_ts_view", "-pic_ts_view_pre", "-pic_ts_view_solution", "-pic_ts_convergence_estimate", "-pic_ts_convergence_temporal", "-pic_ts_trajectory_type", "-pic_dm_view", "-pic_vec_view", "-pic_view"};
  PetscOptions opts   = ((PetscObject)pic)->options;
  MPI_Comm     comm   = PetscObjectComm((PetscObject)pic);
  const char  *pre;
  char         sub[256];
  size_t       lpre, lsub;
  PetscInt     n;
  char       **names, **values;
  PetscBool    has;

  PetscFunctionBegin;
  PetscCall(PetscOptionsHasHelp(opts, &has));
  if (!pic->checkoptions || has) PetscFunctionReturn(0);
  PetscCall(PetscObjectGetOptionsPrefix((PetscObject)pic, &pre));
  PetscCall(PICGetSubPrefix(pic, sub, sizeof(sub)));
  lpre = pre ? strlen(pre) : 0;
  lsub = strlen(sub);
  for (size_t i = 0; i < sizeof(late) / sizeof(late[0]); i++) PetscCall(PetscOptionsHasName(opts, pre, late[i], &has));
  PetscCall(PetscOptionsLeftGet(opts, &n, &names, &values));
  for (PetscInt i = 0; i < n; i++) {
    /* PETSc keeps the names without their dash: "--pic_cfl" is kept as "-pic_cfl" */
    const PetscBool twodashes                            = (PetscBool)(names[i][0] == '-');
    const char     *nm                                   = twodashes ? names[i] + 1 : names[i];
    char            msg[2 * PETSC_MAX_OPTION_NAME + 512] = "";
    /* the options of the objects picgas owns all start with <prefix>pic_ (its TS, DMDA,
       vectors): without it they reach nothing */
    const struct {
      const char *pre, *what;
    } owned[] = {
      /* clang-format off */
      {"ts_",   "the time stepper's"},
      {"da_",   "the grid's (DMDA)"},
      {"dm_",   "the grid's (DM)"},
      {"vec_",  "the vectors'"},
      {"snes_", "the solvers'"},
      {"ksp_",  "the solvers'"}
      /* clang-format on */
    };
    if (twodashes && (!lpre || !strncmp(nm, pre, lpre) || !strncmp(nm, sub, lsub))) PetscCall(PetscSNPrintf(msg, sizeof(msg), "--%s: options take one dash: -%s", nm, nm));
    else if (twodashes) continue;
    else if (!strncmp(nm, sub, lsub)) {
      const char *near = PICNearestOption(pic, nm + lpre);
      /* a name picgas knows (-pic_lagrange_predictor in a PIC run) is its own nearest name: not a typo */
      if (near && !strcmp(near + 1, nm + lpre)) PetscCall(PetscSNPrintf(msg, sizeof(msg), "option -%s is not read by this run: it belongs to another scene or scheme; -help lists the options this run reads", nm));
      else if (near) PetscCall(PetscSNPrintf(msg, sizeof(msg), "unknown option -%s: did you mean -%s%s? (no part of this run reads -%s; -help lists the options)", nm, pre ? pre : "", near + 1, nm));
      else PetscCall(PetscSNPrintf(msg, sizeof(msg), "unknown option -%s: no part of this run (scene, scheme, grid, time stepper) reads it; -help lists the options", nm));
    } else
      for (size_t k = 0; k < sizeof(owned) / sizeof(owned[0]) && !msg[0]; k++)
        if (!strncmp(nm, owned[k].pre, strlen(owned[k].pre))) PetscCall(PetscSNPrintf(msg, sizeof(msg), "-%s: %s options start with -%s: did you mean -%s%s?", nm, owned[k].what ? owned[k].what : "these", sub, sub, nm)); /* never NULL: GCC -O1 with the sanitizers cannot tell */
    if (msg[0]) {
      PetscCall(PetscOptionsLeftRestore(opts, &n, &names, &values));
      SETERRQ(comm, PETSC_ERR_ARG_WRONG, "%s", msg);
    }
  }
  PetscCall(PetscOptionsLeftRestore(opts, &n, &names, &values));
  PetscFunctionReturn(0);
}
