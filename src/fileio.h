/* Private header of the safe writes (fileio.c: targets and temporaries; fileio_cause.c: why a
   write failed; fileio_write.c: opening, closing and failing a write). See fileio.c. */
#pragma once
#include <petsc/private/viewerhdf5impl.h> /* first: before any HDF5 header */
#include "picimpl.h"
#include <sys/stat.h>

/* how long a rank whose write failed waits for the others to notice (seconds) */
#define PIC_FILE_AGREE_SECONDS 30.0

/* cause codes in order of precedence (the ranks agree on the largest) */
enum {
  CAUSE_NONE,
  CAUSE_OTHER,
  CAUSE_ERRNO, /* another errno: cause->err */
  CAUSE_KIND,  /* the target is no longer a regular file */
  CAUSE_QUOTA,
  CAUSE_FBIG,
  CAUSE_NOSPC
};

typedef struct {
  int  cause;      /* from the texts or errno */
  int  err;        /* errno seen by the first failed HDF5 call */
  char first[256]; /* the innermost description of the first failed HDF5 call */
  int  nfail;      /* failed HDF5 calls */
} PICH5Record;
/* the state of a write that the struct of picimpl.h does not show (HDF5 types) */
typedef struct {
  PICH5Record rec;
  H5E_auto2_t oldfunc;
  void       *olddata;
  PetscBool   h5set;
  int         errpipe[2], savedfd; /* stderr captured: pipe, the real stderr */
  PetscBool   pushed;
  char        captured[4096]; /* what was printed on stderr during the write */
} PICFilePriv;

PETSC_INTERN int            PICFileTempRegister(const char path[]);
PETSC_INTERN void           PICFileTempForget(int slot);
PETSC_INTERN const char    *PICFileKindName(mode_t m);
PETSC_INTERN void           PICFileDirName(const char path[], char dir[], size_t len);
PETSC_INTERN int            PICFileTempCreate(const char target[], char tmp[], size_t len);
PETSC_INTERN void           PICFileCheckTarget(const char opt[], const char file[], char target[], size_t len, PetscBool *existed, char msg[], size_t mlen);
PETSC_INTERN int            PICFileCauseOfErrno(int e);
PETSC_INTERN herr_t         PICFileH5AutoCB(hid_t estack, void *ctx);
PETSC_INTERN PetscErrorCode PICFileQuietErrorHandler(MPI_Comm comm, int line, const char *fun, const char *file, PetscErrorCode n, PetscErrorType p, const char *mess, void *ctx);
PETSC_INTERN void           PICFileCaptureBegin(PICFilePriv *p);
PETSC_INTERN void           PICFileCaptureEnd(PICFilePriv *p);
PETSC_INTERN long long      PICFileFreeSpace(const char path[]);
PETSC_INTERN long long      PICFileFileSizeLimit(void);
PETSC_INTERN void           PICFileDiagnoseLocal(PICFile *f, PICFilePriv *p);
PETSC_INTERN PetscErrorCode PICFileAgree(PICFile *f, int local, int *global, PetscBool *timedout);
PETSC_INTERN PetscErrorCode PICFileShareCause(PICFile *f);
