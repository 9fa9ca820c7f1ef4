/*
   -pic_progress: one line on standard error, rewritten in place (carriage return) a few times a
   second, with the step, the time, the percentage of the final time and an estimate of the wall
   time left,
$     progress: step 1234 t 0.0123 32.4% left 0:00:12
   and ended with a newline when the run reaches its final time or its step limit (or, if it
   stops before, when the object's monitors are destroyed). A PIC monitor (PICMonitorSet()) that
   reads only the clock, the TS's step and time and its bounds: it changes no result. Only rank 0
   of the object prints. On by default when standard error is a terminal.
*/
#include "picimpl.h"
#include <unistd.h>

/* at most one line per PIC_PROGRESS_INTERVAL seconds of wall time (and the first and the last) */
#define PIC_PROGRESS_INTERVAL 0.25

typedef struct {
  PetscBool      started, open; /* the first call seen; a line printed and not yet ended */
  PetscLogDouble wall0, last;   /* wall time at the first call, of the last line printed */
  PetscReal      t0;            /* time at the first call (a restart starts later than 0) */
  PetscInt       step0;         /* step at the first call */
  size_t         len;           /* length of the last line printed, to blank a longer one */
  char           prefix[64];
} PICProgress;

/* "h:mm:ss", or "?" without an estimate */
static PetscErrorCode PICProgressFormatLeft(PetscBool known, PetscLogDouble s, char buf[], size_t n)
{
  PetscFunctionBegin;
  if (!known || !(s >= 0) || s > 1e9) {
    PetscCall(PetscSNPrintf(buf, n, "?"));
  } else {
    long long r = (long long)(s + 0.5);
    PetscCall(PetscSNPrintf(buf, n, "%lld:%02lld:%02lld", r / 3600, (r / 60) % 60, r % 60));
  }
  PetscFunctionReturn(0);
}

static PetscErrorCode PICProgressMonitor(PIC pic, PetscInt step, PetscReal t, void *vctx)
{
  PICProgress   *ctx = (PICProgress *)vctx;
  PetscLogDouble now, elapsed, left = 0;
  PetscReal      tmax, frac = 0;
  PetscInt       maxsteps;
  PetscBool      last, known = PETSC_FALSE;
  char           line[256], lefts[32];
  size_t         len;

  PetscFunctionBegin;
  PetscCall(PetscTime(&now));
  PetscCall(TSGetMaxTime(pic->ts, &tmax));
  PetscCall(TSGetMaxSteps(pic->ts, &maxsteps));
  if (!ctx->started) {
    ctx->started = PETSC_TRUE;
    ctx->wall0   = now;
    ctx->t0      = t;
    ctx->step0   = step;
  }
  PetscCall(PICMonitorIsLastStep(pic, step, t, &last));
  if (!last && ctx->open && now - ctx->last < PIC_PROGRESS_INTERVAL) PetscFunctionReturn(0);
  ctx->last = now;
  /* the fraction of the run done: of the time to the final time, or of the steps to the step
     limit when that comes first */
  if (tmax > ctx->t0) frac = (t - ctx->t0) / (tmax - ctx->t0);
  if (maxsteps > ctx->step0 && maxsteps < PETSC_MAX_INT) frac = PetscMax(frac, (PetscReal)(step - ctx->step0) / (PetscReal)(maxsteps - ctx->step0));
  elapsed = now - ctx->wall0;
  if (last) {
    known = PETSC_TRUE;
    left  = 0;
  } else if (frac > 0 && elapsed > 0) {
    known = PETSC_TRUE;
    left  = elapsed * (1 - frac) / frac;
  }
  PetscCall(PICProgressFormatLeft(known, left, lefts, sizeof(lefts)));
  {
    /* the percentage cut (not rounded) to a tenth, so that 100.0 % is shown at the end only */
    const PetscReal pct = t >= tmax ? 100.0 : (tmax > 0 ? PetscFloorReal(1000 * t / tmax) / 10 : 0);
    PetscCall(PetscSNPrintf(line, sizeof(line), "%sprogress: step %" PetscInt_FMT " t %.6g %.1f%% left %s", ctx->prefix, step, (double)t, (double)pct, lefts));
  }
  PetscCall(PetscStrlen(line, &len));
  /* blanks over the rest of a longer previous line */
  PetscCall(PetscFPrintf(PETSC_COMM_SELF, PETSC_STDERR, "\r%s%*s%s", line, (int)(ctx->len > len ? ctx->len - len : 0), "", last ? "\n" : ""));
  ctx->len  = last ? 0 : len;
  ctx->open = (PetscBool)!last;
  PetscFunctionReturn(0);
}

/* ends a line left open by a run that stopped before its end (an error, a signal, a host that
   stepped part of the way) */
static PetscErrorCode PICProgressDestroy(void **vctx)
{
  PICProgress *ctx = (PICProgress *)*vctx;

  PetscFunctionBegin;
  if (ctx && ctx->open) PetscCall(PetscFPrintf(PETSC_COMM_SELF, PETSC_STDERR, "\n"));
  PetscCall(PetscFree(*vctx));
  PetscFunctionReturn(0);
}

/* -pic_progress <bool> (at set-up, once): the monitor on rank 0 of the object */
PetscErrorCode PICProgressSetFromOptions(PIC pic)
{
  static const char *words[] = {"1", "0", "true", "false", "yes", "no", "on", "off"};
  MPI_Comm           comm    = PetscObjectComm((PetscObject)pic);
  PetscMPIInt        rank;
  PetscBool          on, set, known = PETSC_FALSE;
  const char        *prefix;
  char               value[64];

  PetscFunctionBegin;
  PetscCallMPI(MPI_Comm_rank(comm, &rank));
  PetscCall(PetscObjectGetOptionsPrefix((PetscObject)pic, &prefix));
  /* a value PETSc would refuse without naming the option, refused naming it */
  PetscCall(PetscOptionsGetString(((PetscObject)pic)->options, prefix, "-pic_progress", value, sizeof(value), &set));
  if (set && value[0]) {
    for (size_t i = 0; i < PETSC_STATIC_ARRAY_LENGTH(words) && !known; i++) PetscCall(PetscStrcasecmp(value, words[i], &known));
    PetscCheck(known, comm, PETSC_ERR_ARG_WRONG, "-%spic_progress %s: give 1 or 0 (true/false, yes/no, on/off), or no value for 1", prefix ? prefix : "", value);
  }
  /* the default: standard error is a terminal (rank 0's; only rank 0 prints) */
  on = (PetscBool)(rank == 0 && isatty(STDERR_FILENO));
  /* a block of its own, so that -help lists it (PETSc lists an object's first block only) */
  PetscOptionsBegin(comm, prefix, "Progress line", "PIC");
  PetscCall(PetscOptionsBool("-pic_progress", "One line on stderr, updated in place: step, time, percent of the final time, wall time left (default: on when stderr is a terminal)", "PICSolve", on, &on, NULL));
  PetscOptionsEnd();
  if (rank == 0 && on) {
    PICProgress *ctx;
    PetscCall(PetscNew(&ctx));
    if (prefix) PetscCall(PetscStrncpy(ctx->prefix, prefix, sizeof(ctx->prefix)));
    PetscCall(PICMonitorSet(pic, PICProgressMonitor, ctx, PICProgressDestroy));
  }
  PetscFunctionReturn(0);
}
