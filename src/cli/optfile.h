#ifndef PICGAS_CLI_OPTFILE_H
#define PICGAS_CLI_OPTFILE_H
#include <stddef.h>
#include <sys/types.h>

/* the longest message CLICheckOptionSources() writes (two file names and a line of the file) */
#define CLI_OPTIONS_MESSAGE_LEN 32768

/* Checks every source of options that PetscInitialize() reads, in its order and with its
   grammar: the files read by default (~/.petscrc, ./.petscrc, ./petscrc; not with -skip_petscrc),
   the PETSC_OPTIONS environment variable, the command line, and every -options_file and
   -options_file_yaml they name, recursively. Returns 0 when PETSc can read them all, otherwise 1
   with a one-line message in msg (no "picgas: error: " and no newline). Reads nothing on a
   failure that PETSc would not see either; PETSc reads the files again afterwards. Not
   collective: call it on the rank that PETSc reads the files on (rank 0). */
int CLICheckOptionSources(int argc, char **argv, char *msg, size_t len);

/* After CLICheckOptionSources(), on the same rank: the name (as given) of the options file it
   read that is the file of device dev and inode ino, or NULL; *opt (opt may be NULL) the option
   that named it ("-options_file", ...), NULL for one read by default (.petscrc). */
const char *CLIOptionsFileRead(dev_t dev, ino_t ino, const char **opt);

#endif
