/*
   picgas: the command-line program. Runs one scene to its final time and prints a one-line
   summary; all settings are PETSc options (-help lists them, -options_file reads a file).

     mpirun -n 2 picgas -options_file examples/blastwave.opts -pic_output blast.h5

   Errors print one line "picgas: error: ..." and exit with status 1. No partial output file
   is left: the output is written as FILE.tmp and renamed only when complete.
*/
#include <picgas.h>

static const char help[] = "picgas: particle-in-cell gas dynamics in 1D (Harlow's PIC with individual particle density)\n\n";

/* Prints the first message of an error once (rank 0 of the communicator it was raised on) and
   lets it return up the stack without PETSc's traceback. */
static MPI_Comm  errcomm;
static PetscBool errprinted = PETSC_FALSE;
static PetscErrorCode OneLineHandler(MPI_Comm comm, int line, const char *fun, const char *file, PetscErrorCode n, PetscErrorType p, const char *mess, void *ctx)
{
  if (!errprinted) {
    int rank = 0;
    errprinted = PETSC_TRUE;
    errcomm    = comm;
    if (comm != MPI_COMM_NULL) MPI_Comm_rank(comm, &rank);
    if (!rank) {
      if (mess && mess[0]) fprintf(stderr, "picgas: error: %s\n", mess);
      else {
        const char *text;
        PetscErrorMessage(n, &text, NULL);
        fprintf(stderr, "picgas: error: %s (in %s)\n", text ? text : "PETSc error", fun);
      }
      fflush(stderr);
    }
  }
  return n;
}

static PetscErrorCode Run(void)
{
  PIC pic;

  PetscFunctionBegin;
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
  char           out[PETSC_MAX_PATH_LEN] = "";
  PetscBool      flg;

  ierr = PetscInitialize(&argc, &argv, NULL, help);
  if (ierr) {
    fprintf(stderr, "picgas: error: PETSc initialisation failed (bad -options_file?)\n");
    return 1;
  }
  PetscPushErrorHandler(OneLineHandler, NULL);
  ierr = Run();
  if (ierr) {
    int size, esize = 0;
    MPI_Comm_size(PETSC_COMM_WORLD, &size);
    /* a partial output never stays behind */
    if (!PetscOptionsGetString(NULL, NULL, "-pic_output", out, sizeof(out), &flg) && flg && out[0]) {
      char tmp[PETSC_MAX_PATH_LEN + 32];
      snprintf(tmp, sizeof(tmp), "%s.tmp", out);
      (void)remove(tmp);
    }
    if (errcomm != MPI_COMM_NULL) MPI_Comm_size(errcomm, &esize);
    /* an error raised on every rank ends cleanly; one raised on some ranks only must not leave
       the others waiting in a collective call */
    if (size > 1 && esize != size) MPI_Abort(PETSC_COMM_WORLD, 1);
    PetscPopErrorHandler();
    (void)PetscFinalize();
    return 1;
  }
  ierr = PetscFinalize();
  return ierr ? 1 : 0;
}
