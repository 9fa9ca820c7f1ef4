/*
   During a run: the signal handlers (SIGINT, SIGTERM, SIGHUP), the checkpoints after a step,
   PICSolve()'s run with its failed-step and signal paths and the final output, the options of
   the run bounds (tspic.c), and the hidden fault injection of the tests.

   Signals. While picgas catches signals (-pic_catch_signals, the default) the handlers are
   installed from the start of PICSolve() to after its final write, and only set a flag (a
   signal again while the first is being handled prints one line, then nothing: it never ends
   the program). The flag is looked at, by every rank together (a reduction), after each step
   (PICPostStep()), after each failed attempt of a step (the retries, tspic.c), after a periodic
   checkpoint and after the final output. So a signal at any moment leaves one of
     - the checkpoint of the last complete step (during the steps, their retries, or the
       checkpoint write a signal started): "continue with -pic_restart FILE";
     - the complete output (during or after the final write): nothing to continue;
   and the run then stops with one error line that says which, with a non-zero exit status.
*/
#include "picimpl.h"
#include <petsc/private/tsimpl.h>
#include <errno.h>
#include <signal.h>
#include <unistd.h>

const char *const PICBadNames[] = {"negative internal energy", "non-finite internal energy (NaN or Inf)", "non-finite velocity (NaN or Inf)", "density out of range (non-positive or non-finite)"};

/* ---------------------------------------------------------------------------------------- */
/* during the run: signals, checkpoints after a step, test faults                            */

/* the signals that stop a run with a checkpoint: interactive (INT, QUIT), from the system or a
   batch scheduler (TERM, HUP, the CPU-time limit XCPU, the warnings USR1 and USR2, ALRM) */
#define PIC_NSIG 8
static const int             PICSignals[PIC_NSIG] = {SIGINT, SIGTERM, SIGHUP, SIGQUIT, SIGXCPU, SIGUSR1, SIGUSR2, SIGALRM};
static struct sigaction      PICOld[PIC_NSIG];
static PetscBool             PICHandlersSet  = PETSC_FALSE;
static volatile sig_atomic_t PICSignalCaught = 0; /* the first signal, 0: none */
static volatile sig_atomic_t PICSignalAgain  = 0; /* signals after the first */
static volatile sig_atomic_t PICSignalPhase  = 0; /* 0 stepping, 1 writing a checkpoint, 2 the output */

/* async-signal-safe: the flag, and on the second signal one line by write(2) */
static void PICSignalHandler(int sig)
{
  static const char again[3][96] = {"picgas: signal received again: finishing the step and its checkpoint, then stopping\n", "picgas: signal received again: finishing the checkpoint, then stopping\n",
                                    "picgas: signal received again: finishing the output, then stopping\n"};
  const int         phase        = (int)PICSignalPhase;
  if (!PICSignalCaught) {
    PICSignalCaught = sig;
    return;
  }
  if (PICSignalAgain++ == 0) {
    const char *m = again[phase >= 0 && phase < 3 ? phase : 0];
    size_t      n = 0;
    while (m[n]) n++;
    if (write(STDERR_FILENO, m, n) < 0) PICSignalAgain = 1; /* nothing else to do */
  }
}

static const char *PICSignalName(int sig)
{
  static const char *names[PIC_NSIG] = {"SIGINT", "SIGTERM", "SIGHUP", "SIGQUIT", "SIGXCPU", "SIGUSR1", "SIGUSR2", "SIGALRM"};
  for (int i = 0; i < PIC_NSIG; i++)
    if (sig == PICSignals[i]) return names[i];
  return "a signal";
}

/* PICSignalAgreed - the signal caught on any rank (the largest number if several), 0: none, or
   signals not caught (-pic_catch_signals 0, or outside PICSolve()). Collective. */
PetscErrorCode PICSignalAgreed(PIC pic, int *sig)
{
  int         lsig = PICHandlersSet ? (int)PICSignalCaught : 0; /* PICStep() catches none */
  PetscMPIInt size;

  PetscFunctionBegin;
  *sig = 0;
  if (!pic->sig.catchsignals) PetscFunctionReturn(0);
  PetscCallMPI(MPI_Comm_size(PetscObjectComm((PetscObject)pic), &size));
  if (size > 1) PetscCallMPI(MPI_Allreduce(&lsig, sig, 1, MPI_INT, MPI_MAX, PetscObjectComm((PetscObject)pic)));
  else *sig = lsig;
  PetscFunctionReturn(0);
}

/* a checkpoint, with the second-signal message saying so */
static PetscErrorCode PICCheckpointWritePhase(PIC pic)
{
  PetscFunctionBegin;
  PICSignalPhase = 1;
  PetscCall(PICCheckpointWrite(pic, pic->ck.file));
  PICSignalPhase = 0;
  PetscFunctionReturn(0);
}

static PetscErrorCode PICPostStep(TS ts)
{
  PIC       pic;
  PetscInt  step;
  PetscReal t;
  PetscBool due = PETSC_FALSE;
  int       sig = 0;

  PetscFunctionBegin;
  PetscCall(TSGetApplicationContext(ts, &pic));
  if (pic->sig.userpoststep) PetscCall((*pic->sig.userpoststep)(ts));
  /* hidden test hook: slow steps, so that a test can signal a run in the middle */
  if (PetscUnlikely(pic->test.fault.sleep > 0)) (void)usleep((useconds_t)(1e6 * pic->test.fault.sleep));
  PetscCall(TSGetStepNumber(ts, &step));
  PetscCall(TSGetTime(ts, &t));
  if (pic->ck.interval > 0 && step % pic->ck.interval == 0) due = PETSC_TRUE;
  if (pic->ck.time > 0 && t >= pic->ck.next) {
    due          = PETSC_TRUE;
    pic->ck.next = (PetscFloorReal(t / pic->ck.time) + 1) * pic->ck.time;
  }
  /* every rank stops after the same step, whichever rank got the signal */
  PetscCall(PICSignalAgreed(pic, &sig));
  pic->bnd.sigwhere = 0;
  if (due || sig) PetscCall(PICCheckpointWritePhase(pic));
  if (due && !sig) {
    /* a signal during the periodic checkpoint: that checkpoint is the step's, stop on it */
    PetscCall(PICSignalAgreed(pic, &sig));
    if (sig) pic->bnd.sigwhere = 1;
  }
  if (sig) {
    pic->sig.signalled = sig;
    PetscCall(TSSetConvergedReason(ts, TS_CONVERGED_USER));
  }
  PetscFunctionReturn(0);
}

/* PICSolveBegin - before TSSolve(): the post-step (chained after one already set), the signal
   handlers, the next checkpoint time */
PetscErrorCode PICSolveBegin(PIC pic)
{
  PetscReal t;

  PetscFunctionBegin;
  if (pic->ts->poststep != PICPostStep) pic->sig.userpoststep = pic->ts->poststep;
  PetscCall(TSSetPostStep(pic->ts, PICPostStep));
  PetscCall(TSGetTime(pic->ts, &t));
  if (pic->ck.time > 0) pic->ck.next = (PetscFloorReal(t / pic->ck.time) + 1) * pic->ck.time;
  pic->sig.signalled = 0;
  pic->bnd.sigwhere  = 0;
  if (pic->sig.catchsignals && !PICHandlersSet) {
    struct sigaction sa;
    memset(&sa, 0, sizeof(sa));
    sa.sa_handler = PICSignalHandler;
    sigemptyset(&sa.sa_mask);
    for (int i = 0; i < PIC_NSIG; i++) sigaddset(&sa.sa_mask, PICSignals[i]); /* one handler at a time */
    /* no SA_RESETHAND: a second signal must not end the program */
    sa.sa_flags     = SA_RESTART;
    PICSignalCaught = 0;
    PICSignalAgain  = 0;
    PICSignalPhase  = 0;
    for (int i = 0; i < PIC_NSIG; i++) {
      if (sigaction(PICSignals[i], &sa, &PICOld[i])) {
        const int err = errno;
        for (int j = 0; j < i; j++) (void)sigaction(PICSignals[j], &PICOld[j], NULL);
        SETERRQ(PETSC_COMM_SELF, PETSC_ERR_SYS, "cannot install the %s handler: %s (run with -pic_catch_signals 0)", PICSignalName(PICSignals[i]), strerror(err));
      }
    }
    PICHandlersSet = PETSC_TRUE;
  }
  PetscFunctionReturn(0);
}

/* PICSolveEnd - at the end of PICSolve(), after its final write, also when it failed: the
   previous signal handlers back */
PetscErrorCode PICSolveEnd(PIC pic)
{
  PetscFunctionBegin;
  if (PICHandlersSet) {
    for (int i = 0; i < PIC_NSIG; i++) (void)sigaction(PICSignals[i], &PICOld[i], NULL);
    PICHandlersSet = PETSC_FALSE;
  }
  PetscFunctionReturn(0);
}

/*
   PICSolveRun - PICSolve() between PICSolveBegin() and PICSolveEnd(): TSSolve(), then
     - a step that failed for good (also a run bound, tspic.c): the last good state is written
       to the output (complete, with the reason in its status attribute) and to the checkpoint
       when asked for, then the failure is reported saying where that state is;
     - a signal during the retries of a step: the state is the last step's (nothing changed):
       it is written to the checkpoint, and the message says where;
     - a signal after a step (PICPostStep() wrote the checkpoint of that step): the message;
     - else the final output; a signal seen after it (it arrived during the write or after the
       last step) stops the run with the output complete, and says so. Without -pic_output such
       a signal leaves the checkpoint of the final state.
   Any other error may have been raised on some ranks only: it is passed on with no collective
   call (the program ends the others, see src/cli/main.c). Collective.
*/
PetscErrorCode PICSolveRun(PIC pic)
{
  MPI_Comm       comm = PetscObjectComm((PetscObject)pic);
  PetscLogDouble t0, t1;
  PetscErrorCode ierr;
  PetscReal      t;
  PetscInt       step;
  int            sig;

  PetscFunctionBegin;
  PetscCall(PetscTime(&t0));
  PetscCall(PetscStrncpy(pic->status, "complete", sizeof(pic->status)));
  pic->stepfailed = PETSC_FALSE;
  pic->diag.wall0 = t0; /* the checkpoints' wall time so far: wall + (now - wall0) */
  PetscCall(PetscLogStagePush(PIC_StageSolve));
  ierr = TSSolve(pic->ts, NULL); /* the solution is pic->state, which a repartition replaces */
  PetscCall(PetscLogStagePop());
  if (ierr && pic->sig.signalled) {
    /* collective: the flag was agreed by a reduction in the retries */
    PetscCall(PICGetTime(pic, &t, &step));
    PetscCall(PetscSNPrintf(pic->status, sizeof(pic->status), "interrupted by signal %d", pic->sig.signalled));
    PetscCall(PICCheckpointWritePhase(pic));
    SETERRQ(comm, PETSC_ERR_SIG, "interrupted by %s while retrying a failed step after step %" PetscInt_FMT " (t = %g): the checkpoint is in %s; continue with -pic_restart %s", PICSignalName(pic->sig.signalled), step, (double)t, pic->ck.file, pic->ck.file);
  }
  if (ierr) {
    /* a step that fails for good leaves the last good state in place: write it (complete,
       with the reason in its status attribute), then report the failure */
    char *specific = NULL, msg[768], where[2 * PETSC_MAX_PATH_LEN + 64] = "";

    if (!pic->stepfailed) PetscCall(ierr);
    (void)PetscErrorMessage(ierr, NULL, &specific);
    PetscCall(PetscStrncpy(msg, specific ? specific : "time step failed", sizeof(msg)));
    PetscCall(PetscSNPrintf(pic->status, sizeof(pic->status), "failed: %s", msg));
    PetscCall(PICGetTime(pic, &t, &step));
    if (!pic->output[0] && !pic->ck.requested) SETERRQ(comm, ierr, "%s", msg);
    PetscCall(PICUpdateCells(pic));
    if (pic->output[0]) {
      PICSignalPhase = 2;
      PetscCall(PICWriteHDF5(pic, pic->output));
      PICSignalPhase = 0;
    }
    if (pic->ck.requested) PetscCall(PICCheckpointWritePhase(pic));
    if (pic->output[0] && pic->ck.requested) PetscCall(PetscSNPrintf(where, sizeof(where), "%s and in the checkpoint %s", pic->output, pic->ck.file));
    else if (pic->output[0]) PetscCall(PetscSNPrintf(where, sizeof(where), "%s", pic->output));
    else PetscCall(PetscSNPrintf(where, sizeof(where), "the checkpoint %s", pic->ck.file));
    SETERRQ(comm, ierr, "%s; the last good state (step %" PetscInt_FMT ", t = %g) is in %s", msg, step, (double)t, where);
  }
  PetscCall(PetscTime(&t1));
  pic->diag.wall += t1 - t0;
  pic->diag.wall0 = 0;
  PetscCall(PICGetTime(pic, &t, &step));
  if (pic->sig.signalled) {
    PetscCall(PetscSNPrintf(pic->status, sizeof(pic->status), "interrupted by signal %d", pic->sig.signalled));
    SETERRQ(comm, PETSC_ERR_SIG, "interrupted by %s %safter step %" PetscInt_FMT " (t = %g): the checkpoint is in %s; continue with -pic_restart %s", PICSignalName(pic->sig.signalled), pic->bnd.sigwhere == 1 ? "while writing the checkpoint " : "", step, (double)t, pic->ck.file, pic->ck.file);
  }
  PetscCall(PICUpdateCells(pic));
  {
    TSConvergedReason reason;
    PetscCall(TSGetConvergedReason(pic->ts, &reason));
    PetscCheck(reason >= 0, comm, PETSC_ERR_NOT_CONVERGED, "time stepping failed: %s", TSConvergedReasons[reason]);
  }
  if (pic->output[0]) {
    PICSignalPhase = 2;
    PetscCall(PICWriteFinalOutput(pic)); /* on failure: a rescue checkpoint and one error (io.c) */
    PICSignalPhase = 0;
    PetscCall(PICSignalAgreed(pic, &sig));
    PetscCheck(!sig, comm, PETSC_ERR_SIG, "interrupted by %s while writing the output after step %" PetscInt_FMT " (t = %g): the output '%s' is complete", PICSignalName(sig), step, (double)t, pic->output);
  } else {
    PetscCall(PICSignalAgreed(pic, &sig));
    if (sig) {
      PetscCall(PICCheckpointWritePhase(pic));
      SETERRQ(comm, PETSC_ERR_SIG, "interrupted by %s after the last step %" PetscInt_FMT " (t = %g), with no -pic_output: the checkpoint is in %s; continue with -pic_restart %s", PICSignalName(sig), step, (double)t, pic->ck.file, pic->ck.file);
    }
  }
  PetscFunctionReturn(0);
}

/*
   PICTestFaultStep - the hidden fault injection of the tests, called after each attempt of a
   step (-pic_test_fault_step S, -pic_test_fault_kind nan|error|segv|exit, -pic_test_fault_rank R,
   -pic_test_fault_retries K; -pic_test_sleep S sleeps S seconds after each step, and after each
   injected nan, and -pic_test_kill_in_checkpoint K kills the program inside its K-th checkpoint
   write):
     nan    the first K attempts of step S fail as if cell (first cell of rank R) had a NaN
            energy, on every rank (as a real failure is agreed by a reduction)
     error  rank R alone raises a PETSc error in step S (the others go on to the next
            collective call)
     segv   rank R alone dies of SIGSEGV in step S
     exit   rank R alone exits (status 3) in step S without MPI_Finalize
*/
PetscErrorCode PICTestFaultStep(PIC pic, PetscInt reject, PetscBool *ok, PetscInt *bad)
{
  PetscInt    step;
  PetscMPIInt rank, size;

  PetscFunctionBegin;
  if (PetscLikely(pic->test.fault.kind == 0)) PetscFunctionReturn(0);
  PetscCall(TSGetStepNumber(pic->ts, &step));
  if (step != pic->test.fault.step) PetscFunctionReturn(0);
  PetscCallMPI(MPI_Comm_rank(PetscObjectComm((PetscObject)pic), &rank));
  PetscCallMPI(MPI_Comm_size(PetscObjectComm((PetscObject)pic), &size));
  switch (pic->test.fault.kind) {
  case 1: /* nan */
    if (reject < pic->test.fault.retries) {
      const PetscMPIInt r = pic->test.fault.rank >= 0 && pic->test.fault.rank < size ? (PetscMPIInt)pic->test.fault.rank : 0;
      *ok                 = PETSC_FALSE;
      *bad                = pic->ranges[r];
      pic->badwhat        = PIC_BAD_ENERGY_NAN;
      /* slow retries, so that a test can signal a run inside them */
      if (pic->test.fault.sleep > 0) (void)usleep((useconds_t)(1e6 * pic->test.fault.sleep));
    }
    break;
  case 2:
    PetscCheck(rank != pic->test.fault.rank || reject > 0, PETSC_COMM_SELF, PETSC_ERR_USER, "fault injected on rank %d in step %" PetscInt_FMT " (-pic_test_fault_kind error)", rank, step);
    break;
  case 3:
    if (rank == pic->test.fault.rank && !reject) (void)raise(SIGSEGV);
    break;
  case 4:
    if (rank == pic->test.fault.rank && !reject) exit(3);
    break;
  }
  PetscFunctionReturn(0);
}

/* the hooks raise the test signal on rank -pic_test_raise_rank (every rank if not given) */
static PetscErrorCode PICTestRaise(PIC pic)
{
  PetscMPIInt rank;

  PetscFunctionBegin;
  PetscCallMPI(MPI_Comm_rank(PetscObjectComm((PetscObject)pic), &rank));
  if (pic->test.raise.rank < 0 || pic->test.raise.rank == rank) (void)raise(pic->test.raise.sig);
  PetscFunctionReturn(0);
}

/* PICTestWriteHook - see picimpl.h (a no-op unless the hidden -pic_test_raise_in_write is given):
   what "output" raises with -pic_test_raise_in_write output|both, "checkpoint" with
   checkpoint|both in every checkpoint write or only in the K-th (-pic_test_raise_in_write_count K) */
PetscErrorCode PICTestWriteHook(PIC pic, const char what[])
{
  PetscBool isout, isck;

  PetscFunctionBegin;
  if (PetscLikely(!pic->test.raise.write)) PetscFunctionReturn(0);
  PetscCall(PetscStrcmp(what, "output", &isout));
  PetscCall(PetscStrcmp(what, "checkpoint", &isck));
  if (isout && (pic->test.raise.write & 1)) PetscCall(PICTestRaise(pic));
  if (isck) {
    pic->test.raise.ncheckpoint++;
    if ((pic->test.raise.write & 2) && (pic->test.raise.count <= 0 || pic->test.raise.ncheckpoint == pic->test.raise.count)) PetscCall(PICTestRaise(pic));
  }
  PetscFunctionReturn(0);
}

/* PICTestRetryHook - after each failed attempt of a step: the hidden -pic_test_raise_in_retry K
   raises the test signal in the K-th retry of the run */
PetscErrorCode PICTestRetryHook(PIC pic)
{
  PetscFunctionBegin;
  if (PetscLikely(pic->test.raise.retry <= 0)) PetscFunctionReturn(0);
  if (++pic->test.raise.nretry == pic->test.raise.retry) PetscCall(PICTestRaise(pic));
  PetscFunctionReturn(0);
}

/*
   PICBoundsSetFromOptions - the options of the run bounds (see src/tspic.c), read inside
   PICSetFromOptions()'s options block, and the hidden options of the signal tests (no help text):
     -pic_test_raise_in_write output|checkpoint|both, -pic_test_raise_in_write_count K,
     -pic_test_raise_in_retry K, -pic_test_raise_signal INT|TERM|HUP, -pic_test_raise_rank R
*/
PetscErrorCode PICBoundsSetFromOptions(PIC pic, PetscOptionItems *PetscOptionsObject)
{
  MPI_Comm    comm = PetscObjectComm((PetscObject)pic);
  const char *pre;
  char        buf[32];
  PetscBool   set;

  PetscFunctionBegin;
  if (pic->bnd.maxsteps <= 0) pic->bnd.dtminfrac = 1e-12;
  /* the default is PIC_STEPS_PER_CELL steps per cell, at least PIC_STEPS_MIN: a run that needs
     more is a wrong input (tspic.c), and the bound must follow the grid it is set for */
  if (!pic->bnd.maxstepsset) pic->bnd.maxsteps = PetscMax(PIC_STEPS_MIN, PIC_STEPS_PER_CELL * (PetscReal)pic->cells);
  pic->bnd.hcfl = -1;
  PetscCall(PICOptionsReal(PetscOptionsObject, "-pic_max_steps_needed", "Stop a run (with a message) that would need more than this many steps to reach the final time at its current time step, >= 1 (default 10000 per cell, at least 100000)", "PICSolve", &pic->bnd.maxsteps, &set, "a number of steps >= 1"));
  if (set) pic->bnd.maxstepsset = PETSC_TRUE;
  PetscCheck(pic->bnd.maxsteps >= 1, comm, PETSC_ERR_ARG_OUTOFRANGE, "-pic_max_steps_needed %g is out of range: need a finite number of steps >= 1", (double)pic->bnd.maxsteps);
  PetscCall(PICOptionsReal(PetscOptionsObject, "-pic_dt_min_fraction", "Stop a run (with a message) whose time step, or a halved retry, would go below this fraction of the final time, 0 <= f < 1 (0: no floor; dt = 0 always stops)", "PICSolve", &pic->bnd.dtminfrac, NULL, "a fraction 0 <= f < 1"));
  PetscCheck(pic->bnd.dtminfrac >= 0 && pic->bnd.dtminfrac < 1, comm, PETSC_ERR_ARG_OUTOFRANGE, "-pic_dt_min_fraction %g is out of range: need 0 <= f < 1 (a fraction of the final time; 0: no floor)", (double)pic->bnd.dtminfrac);

  PetscCall(PetscObjectGetOptionsPrefix((PetscObject)pic, &pre));
  pic->test.raise.write = pic->test.raise.count = pic->test.raise.retry = 0;
  pic->test.raise.ncheckpoint = pic->test.raise.nretry = 0;
  pic->test.raise.rank                                 = -1;
  pic->test.raise.sig                                  = SIGTERM;
  PetscCall(PetscOptionsGetString(PetscOptionsObject->options, pre, "-pic_test_raise_in_write", buf, sizeof(buf), &set));
  if (set) {
    const char *kinds[] = {"output", "checkpoint", "both"};
    for (PetscInt k = 0; k < 3; k++)
      if (!strcmp(buf, kinds[k])) pic->test.raise.write = k + 1;
    PetscCheck(pic->test.raise.write, comm, PETSC_ERR_ARG_UNKNOWN_TYPE, "unknown value '%s' for -pic_test_raise_in_write: choose one of output, checkpoint, both", buf);
  }
  PetscCall(PetscOptionsGetInt(PetscOptionsObject->options, pre, "-pic_test_raise_in_write_count", &pic->test.raise.count, NULL));
  PetscCall(PetscOptionsGetInt(PetscOptionsObject->options, pre, "-pic_test_raise_in_retry", &pic->test.raise.retry, NULL));
  PetscCall(PetscOptionsGetInt(PetscOptionsObject->options, pre, "-pic_test_raise_rank", &pic->test.raise.rank, NULL));
  PetscCall(PetscOptionsGetString(PetscOptionsObject->options, pre, "-pic_test_raise_signal", buf, sizeof(buf), &set));
  if (set) {
    const char *names[] = {"INT", "TERM", "HUP"};
    const int   sigs[]  = {SIGINT, SIGTERM, SIGHUP};
    const char *b       = strncmp(buf, "SIG", 3) ? buf : buf + 3;
    pic->test.raise.sig = 0;
    for (PetscInt k = 0; k < 3; k++)
      if (!strcmp(b, names[k])) pic->test.raise.sig = sigs[k];
    PetscCheck(pic->test.raise.sig, comm, PETSC_ERR_ARG_UNKNOWN_TYPE, "unknown value '%s' for -pic_test_raise_signal: choose one of INT, TERM, HUP", buf);
  }
  PetscFunctionReturn(0);
}
