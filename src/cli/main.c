/*
   picgas: the command-line program. Runs one scene to its final time and prints a one-line
   summary; all settings are PETSc options (-help lists them, -options_file reads a file).

     mpirun -n 2 picgas -options_file examples/blastwave.opts -pic_output blast.h5

   Errors print one line "picgas: error: ..." and exit with status 1. No partial output file
   is left: the output is written as FILE.tmp and renamed only when complete.
*/
#include <picgas.h>
#include <errno.h>
#include <sys/stat.h>

static const char help[] = "picgas: particle-in-cell gas dynamics in 1D (Harlow's PIC with individual particle density)\n\n";

/* Keeps the message of the most recent error raised (not the traceback frames above it), so
   that a routine which catches an error and raises a clearer one is the one reported. main()
   prints it once: on rank 0 of the communicator it was raised on. */
static MPI_Comm errcomm = MPI_COMM_NULL;
static char     errmsg[1024];
static PetscErrorCode RecordError(MPI_Comm comm, int line, const char *fun, const char *file, PetscErrorCode n, PetscErrorType p, const char *mess, void *ctx)
{
  if (p == PETSC_ERROR_INITIAL) {
    errcomm = comm;
    if (mess && mess[0]) snprintf(errmsg, sizeof(errmsg), "%s", mess);
    else {
      const char *text = NULL;
      PetscErrorMessage(n, &text, NULL);
      snprintf(errmsg, sizeof(errmsg), "%s (in %s)", text ? text : "PETSc error", fun);
    }
  }
  return n;
}

/* PetscInitialize() reports an unreadable -options_file with a full traceback before any
   handler can be pushed; check the files first so the user gets one clear line. */
static int CheckOptionsFiles(int argc, char **argv)
{
  for (int i = 1; i < argc; i++) {
    if (strcmp(argv[i], "-options_file") && strcmp(argv[i], "-options_file_yaml")) continue;
    if (i + 1 >= argc) {
      fprintf(stderr, "picgas: error: %s needs a file name\n", argv[i]);
      return 1;
    }
    {
      struct stat st;
      FILE       *fp = fopen(argv[i + 1], "r");
      if (!fp) {
        fprintf(stderr, "picgas: error: cannot read %s '%s': %s (give a file of options, one per line)\n", argv[i], argv[i + 1], strerror(errno));
        return 1;
      }
      if (fstat(fileno(fp), &st) || !S_ISREG(st.st_mode)) {
        fprintf(stderr, "picgas: error: cannot read %s '%s': not a regular file (give a file of options, one per line)\n", argv[i], argv[i + 1]);
        fclose(fp);
        return 1;
      }
      fclose(fp);
    }
  }
  return 0;
}

/* A -pic_ option that nothing has read by the end of the set-up is a typo or belongs to another
   scene or scheme: refuse it rather than run without it. PETSc reads a few TS viewing options
   only at the end of TSSolve(); they are looked up here first. */
static PetscErrorCode CheckUnusedOptions(void)
{
  const char *late[] = {"-pic_ts_view", "-pic_ts_view_pre", "-pic_ts_view_solution", "-pic_ts_convergence_estimate", "-pic_ts_convergence_temporal", "-pic_ts_trajectory_type", "-pic_dm_view", "-pic_vec_view"};
  PetscInt    n;
  char      **names, **values;
  PetscBool   has;

  PetscFunctionBegin;
  for (size_t i = 0; i < sizeof(late) / sizeof(late[0]); i++) PetscCall(PetscOptionsHasName(NULL, NULL, late[i], &has));
  PetscCall(PetscOptionsLeftGet(NULL, &n, &names, &values));
  for (PetscInt i = 0; i < n; i++) {
    const char *nm = names[i][0] == '-' ? names[i] + 1 : names[i];
    if (strncmp(nm, "pic_", 4)) continue;
    {
      char msg[512];
      PetscCall(PetscSNPrintf(msg, sizeof(msg), "unknown option -%s: no part of this run (scene, scheme, grid, time stepper) reads it; -help lists the options", nm));
      PetscCall(PetscOptionsLeftRestore(NULL, &n, &names, &values));
      SETERRQ(PETSC_COMM_WORLD, PETSC_ERR_ARG_WRONG, "%s", msg);
    }
  }
  PetscCall(PetscOptionsLeftRestore(NULL, &n, &names, &values));
  PetscFunctionReturn(0);
}

static PetscErrorCode Run(void)
{
  PIC       pic;
  PetscBool help;

  PetscFunctionBegin;
  PetscCall(PICCreate(PETSC_COMM_WORLD, &pic));
  PetscCall(PICSetFromOptions(pic));
  PetscCall(PICSetUp(pic));
  PetscCall(PetscOptionsHasHelp(NULL, &help));
  if (!help) PetscCall(CheckUnusedOptions());
  if (help) {
    /* every option has been listed by now (the grid's by PICSetUp()) */
    PetscCall(PetscPrintf(PETSC_COMM_WORLD, "picgas: -help given: options listed above, not running\n"));
    PetscCall(PICDestroy(&pic));
    PetscFunctionReturn(0);
  }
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

  if (CheckOptionsFiles(argc, argv)) return 1;
  ierr = PetscInitialize(&argc, &argv, NULL, help);
  if (ierr) {
    fprintf(stderr, "picgas: error: PETSc initialisation failed\n");
    return 1;
  }
  PetscPushErrorHandler(RecordError, NULL);
  ierr = Run();
  if (ierr) {
    int size, esize = 0, erank = 0;
    MPI_Comm_size(PETSC_COMM_WORLD, &size);
    if (errcomm != MPI_COMM_NULL) MPI_Comm_rank(errcomm, &erank);
    if (!erank) {
      fprintf(stderr, "picgas: error: %s\n", errmsg[0] ? errmsg : "unknown error");
      fflush(stderr);
    }
    /* a partial output or checkpoint never stays behind (the complete ones do) */
    if (!PetscOptionsGetString(NULL, NULL, "-pic_output", out, sizeof(out), &flg) && flg && out[0]) {
      char tmp[PETSC_MAX_PATH_LEN + 32];
      snprintf(tmp, sizeof(tmp), "%s.tmp", out);
      (void)remove(tmp);
    }
    snprintf(out, sizeof(out), "picgas-checkpoint.h5");
    if (!PetscOptionsGetString(NULL, NULL, "-pic_checkpoint_file", out, sizeof(out), &flg) && out[0]) {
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
