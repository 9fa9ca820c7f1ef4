/*
   During a run: the signal handlers (SIGINT, SIGTERM), the checkpoints after a step, and the
   hidden fault injection of the tests.
*/
#include "picimpl.h"
#include <petsc/private/tsimpl.h>
#include <errno.h>
#include <signal.h>
#include <unistd.h>

const char *const PICBadNames[] = {"negative internal energy", "non-finite internal energy (NaN or Inf)", "non-finite velocity (NaN or Inf)", "density out of range (non-positive or non-finite)"};

/* ---------------------------------------------------------------------------------------- */
/* during the run: signals, checkpoints after a step, test faults                            */

static volatile sig_atomic_t PICSignalCaught = 0;
static struct sigaction      PICOldInt, PICOldTerm;
static PetscBool             PICHandlersSet = PETSC_FALSE;

/* only sets the flag; SA_RESETHAND: a second signal has the default effect (ends the program) */
static void PICSignalHandler(int sig)
{
  PICSignalCaught = sig;
}

static PetscErrorCode PICPostStep(TS ts)
{
  PIC         pic;
  PetscInt    step;
  PetscReal   t;
  PetscBool   due = PETSC_FALSE;
  int         sig = 0, lsig;
  PetscMPIInt size;

  PetscFunctionBegin;
  PetscCall(TSGetApplicationContext(ts, &pic));
  if (pic->userpoststep) PetscCall((*pic->userpoststep)(ts));
  /* hidden test hook: slow steps, so that a test can signal a run in the middle */
  if (PetscUnlikely(pic->testfault.sleep > 0)) (void)usleep((useconds_t)(1e6 * pic->testfault.sleep));
  PetscCall(TSGetStepNumber(ts, &step));
  PetscCall(TSGetTime(ts, &t));
  if (pic->ckinterval > 0 && step % pic->ckinterval == 0) due = PETSC_TRUE;
  if (pic->cktime > 0 && t >= pic->cknext) {
    due         = PETSC_TRUE;
    pic->cknext = (PetscFloorReal(t / pic->cktime) + 1) * pic->cktime;
  }
  if (pic->catchsignals) {
    /* every rank stops after the same step, whichever rank got the signal */
    lsig = (int)PICSignalCaught;
    PetscCallMPI(MPI_Comm_size(PetscObjectComm((PetscObject)pic), &size));
    if (size > 1) PetscCallMPI(MPI_Allreduce(&lsig, &sig, 1, MPI_INT, MPI_MAX, PetscObjectComm((PetscObject)pic)));
    else sig = lsig;
  }
  if (due || sig) PetscCall(PICCheckpointWrite(pic, pic->ckfile));
  if (sig) {
    pic->signalled = sig;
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
  if (pic->ts->poststep != PICPostStep) pic->userpoststep = pic->ts->poststep;
  PetscCall(TSSetPostStep(pic->ts, PICPostStep));
  PetscCall(TSGetTime(pic->ts, &t));
  if (pic->cktime > 0) pic->cknext = (PetscFloorReal(t / pic->cktime) + 1) * pic->cktime;
  pic->signalled = 0;
  if (pic->catchsignals && !PICHandlersSet) {
    struct sigaction sa;
    memset(&sa, 0, sizeof(sa));
    sa.sa_handler = PICSignalHandler;
    sigemptyset(&sa.sa_mask);
    sa.sa_flags     = SA_RESETHAND | SA_RESTART;
    PICSignalCaught = 0;
    PetscCheck(!sigaction(SIGINT, &sa, &PICOldInt) && !sigaction(SIGTERM, &sa, &PICOldTerm), PETSC_COMM_SELF, PETSC_ERR_SYS, "cannot install the SIGINT/SIGTERM handlers: %s (run with -pic_catch_signals 0)", strerror(errno));
    PICHandlersSet = PETSC_TRUE;
  }
  PetscFunctionReturn(0);
}

/* PICSolveEnd - after TSSolve(), also when it failed: the previous signal handlers back */
PetscErrorCode PICSolveEnd(PIC pic)
{
  PetscFunctionBegin;
  if (PICHandlersSet) {
    (void)sigaction(SIGINT, &PICOldInt, NULL);
    (void)sigaction(SIGTERM, &PICOldTerm, NULL);
    PICHandlersSet = PETSC_FALSE;
  }
  PetscFunctionReturn(0);
}

/*
   PICTestFaultStep - the hidden fault injection of the tests, called after each attempt of a
   step (-pic_test_fault_step S, -pic_test_fault_kind nan|error|segv|exit, -pic_test_fault_rank R,
   -pic_test_fault_retries K; -pic_test_sleep S sleeps S seconds after each step, and
   -pic_test_kill_in_checkpoint K kills the program inside its K-th checkpoint write):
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
  if (PetscLikely(pic->testfault.kind == 0)) PetscFunctionReturn(0);
  PetscCall(TSGetStepNumber(pic->ts, &step));
  if (step != pic->testfault.step) PetscFunctionReturn(0);
  PetscCallMPI(MPI_Comm_rank(PetscObjectComm((PetscObject)pic), &rank));
  PetscCallMPI(MPI_Comm_size(PetscObjectComm((PetscObject)pic), &size));
  switch (pic->testfault.kind) {
  case 1: /* nan */
    if (reject < pic->testfault.retries) {
      const PetscMPIInt r = pic->testfault.rank >= 0 && pic->testfault.rank < size ? (PetscMPIInt)pic->testfault.rank : 0;
      *ok                 = PETSC_FALSE;
      *bad                = pic->ranges[r];
      pic->badwhat        = PIC_BAD_ENERGY_NAN;
    }
    break;
  case 2:
    PetscCheck(rank != pic->testfault.rank || reject > 0, PETSC_COMM_SELF, PETSC_ERR_USER, "fault injected on rank %d in step %" PetscInt_FMT " (-pic_test_fault_kind error)", rank, step);
    break;
  case 3:
    if (rank == pic->testfault.rank && !reject) (void)raise(SIGSEGV);
    break;
  case 4:
    if (rank == pic->testfault.rank && !reject) exit(3);
    break;
  }
  PetscFunctionReturn(0);
}

/* PICTestWriteHook - see picimpl.h (a no-op unless the hidden -pic_test_raise_in_write is given) */
PetscErrorCode PICTestWriteHook(PIC pic, const char what[])
{
  PetscFunctionBegin;
  PetscFunctionReturn(0);
}

/* PICBoundsSetFromOptions - the run bounds' options, read inside PICSetFromOptions()'s block (stub) */
PetscErrorCode PICBoundsSetFromOptions(PIC pic, PetscOptionItems *PetscOptionsObject)
{
  PetscFunctionBegin;
  PetscFunctionReturn(0);
}
