/*
   picgas-plugin-scheme: a host program that registers the particle schemes of this directory
   (myindividual.c, flip.c), built against an installed picgas, and then runs like the picgas
   program: every setting from the options (-pic_scheme myindividual, -pic_scheme flip
   -pic_flip_alpha 0.5, -pic_scene, -pic_output, -pic_restart, ...), one summary line, exit
   status 0; an error is one line "picgas-plugin-scheme: error: ..." and status 1.

     mpirun -n 2 ./picgas-plugin-scheme -pic_scene blastwave -pic_scheme flip -pic_flip_alpha 0.5
*/
#include <picgas.h>
#include "plugin.h"

static const char help[] = "picgas with two particle schemes of its host: myindividual, flip\n\n";

/* the message of the first error raised (not the traceback frames above it) */
static char errmsg[4096];

static PetscErrorCode RecordError(MPI_Comm comm, int line, const char *fun, const char *file, PetscErrorCode n, PetscErrorType p, const char *mess, void *ctx)
{
  if (p == PETSC_ERROR_INITIAL) snprintf(errmsg, sizeof(errmsg), "%s", mess && mess[0] ? mess : "PETSc error");
  return n;
}

static PetscErrorCode Run(void)
{
  PIC pic;

  PetscFunctionBeginUser;
  PetscCall(PICSchemeRegister("myindividual", SchemeCreate_MyIndividual));
  PetscCall(PICSchemeRegister("flip", SchemeCreate_Flip));
  PetscCall(PICCreate(PETSC_COMM_WORLD, &pic));
  PetscCall(PICSetFromOptions(pic));
  PetscCall(PICSetUp(pic));
  PetscCall(PICSolve(pic));
  PetscCall(PICPrintSummary(pic, NULL));
  PetscCall(PICDestroy(&pic));
  PetscFunctionReturn(0);
}

int main(int argc, char **argv)
{
  PetscErrorCode ierr;
  PetscMPIInt    rank;

  ierr = PetscInitialize(&argc, &argv, NULL, help);
  if (ierr) return 1;
  ierr = PetscPushErrorHandler(RecordError, NULL);
  if (!ierr) ierr = Run();
  if (ierr) {
    /* the errors of a run's settings are raised on every rank: rank 0 says it */
    (void)MPI_Comm_rank(PETSC_COMM_WORLD, &rank);
    if (!rank) fprintf(stderr, "picgas-plugin-scheme: error: %s\n", errmsg[0] ? errmsg : "unknown error");
    (void)PICRemoveTemporaryFiles();
    (void)PetscFinalize();
    return 1;
  }
  ierr = PetscFinalize();
  return ierr ? 1 : 0;
}
