/* Why a write failed: HDF5's error stack, what Open MPI prints, errno, free space and the
   file-size limit; the ranks' agreement on a failure (see fileio.c) */
#if !defined(_GNU_SOURCE)
  #define _GNU_SOURCE /* fallocate() */
#endif
#include "fileio.h"
#include <errno.h>
#include <fcntl.h>
#include <dirent.h>
#include <signal.h>
#include <stdint.h>
#include <stdlib.h>
#include <sys/resource.h>
#include <sys/statvfs.h>
#include <time.h>
#include <unistd.h>

/* ---------------------------------------------------------------------------------------- */
/* causes                                                                                    */

int PICFileCauseOfErrno(int e)
{
  if (e == ENOSPC) return CAUSE_NOSPC;
  if (e == EFBIG) return CAUSE_FBIG;
#if defined(EDQUOT)
  if (e == EDQUOT) return CAUSE_QUOTA;
#endif
  return 0;
}

/* a cause named in a text (HDF5's error descriptions, what Open MPI printed): 0 if none */
static int CauseOfText(const char s[])
{
  static const struct {
    const char *text;
    int         cause;
  } pat[] = {
    {"No space left on device", CAUSE_NOSPC},
    {"errno = 28,", CAUSE_NOSPC},
    {"MPI_ERR_NO_SPACE", CAUSE_NOSPC},
    {"ENOSPC", CAUSE_NOSPC},
    {"File too large", CAUSE_FBIG},
    {"errno = 27,", CAUSE_FBIG},
    {"EFBIG", CAUSE_FBIG},
    {"Disk quota exceeded", CAUSE_QUOTA},
    {"errno = 122,", CAUSE_QUOTA},
    {"MPI_ERR_QUOTA", CAUSE_QUOTA},
    {"EDQUOT", CAUSE_QUOTA},
  };
  if (!s || !s[0]) return 0;
  for (size_t i = 0; i < sizeof(pat) / sizeof(pat[0]); i++)
    if (strstr(s, pat[i].text)) return pat[i].cause;
  return 0;
}

static herr_t H5WalkCB(unsigned n, const H5E_error2_t *e, void *ctx)
{
  PICH5Record *r = (PICH5Record *)ctx;
  int          c = CauseOfText(e->desc);
  if (c && !r->cause) r->cause = c;
  /* walking downwards, the last one is the innermost: the first failure's is kept */
  if (r->nfail == 1) (void)snprintf(r->first, sizeof(r->first), "%s in %s()", e->desc ? e->desc : "error", e->func_name ? e->func_name : "?");
  return 0;
}

/* HDF5's automatic error function during picgas's writes: records the cause, prints nothing */
herr_t PICFileH5AutoCB(hid_t estack, void *ctx)
{
  PICH5Record *r = (PICH5Record *)ctx;
  int          e = errno;
  r->nfail++;
  if (!r->err && PICFileCauseOfErrno(e)) r->err = e;
  (void)H5Ewalk2(estack, H5E_WALK_DOWNWARD, H5WalkCB, ctx);
  errno = e;
  return 0;
}

PetscErrorCode PICFileQuietErrorHandler(MPI_Comm comm, int line, const char *fun, const char *file, PetscErrorCode n, PetscErrorType p, const char *mess, void *ctx)
{
  PICFile *f = (PICFile *)ctx;
  if (p == PETSC_ERROR_INITIAL && !f->inner[0]) (void)snprintf(f->inner, sizeof(f->inner), "%s", mess && mess[0] ? mess : "error");
  return n;
}

/* stderr into a non-blocking pipe during the write: Open MPI's I/O layer prints its own line
   on a failed write (and HDF5 would print its stack); the text is looked at and passed on to
   the real stderr if the write succeeds */
void PICFileCaptureBegin(PICFilePriv *p)
{
  p->savedfd    = -1;
  p->errpipe[0] = p->errpipe[1] = -1;
  if (pipe(p->errpipe)) return;
  (void)fcntl(p->errpipe[0], F_SETFL, O_NONBLOCK);
  (void)fcntl(p->errpipe[1], F_SETFL, O_NONBLOCK);
  (void)fflush(stderr);
  p->savedfd = dup(2);
  if (p->savedfd < 0 || dup2(p->errpipe[1], 2) < 0) {
    if (p->savedfd >= 0) (void)close(p->savedfd);
    (void)close(p->errpipe[0]);
    (void)close(p->errpipe[1]);
    p->savedfd = p->errpipe[0] = p->errpipe[1] = -1;
  }
}

/* ends the capture; the text is added to p->captured (what fits) */
void PICFileCaptureEnd(PICFilePriv *p)
{
  size_t  used = strlen(p->captured);
  ssize_t n;
  char    drain[4096];

  if (p->savedfd < 0) return;
  (void)fflush(stderr);
  (void)dup2(p->savedfd, 2);
  (void)close(p->savedfd);
  (void)close(p->errpipe[1]);
  if (used + 1 < sizeof(p->captured) && (n = read(p->errpipe[0], p->captured + used, sizeof(p->captured) - 1 - used)) > 0) p->captured[used + n] = 0;
  while (read(p->errpipe[0], drain, sizeof(drain)) > 0) {}
  (void)close(p->errpipe[0]);
  p->savedfd = p->errpipe[0] = p->errpipe[1] = -1;
}

/* free space for this process in the file system of path (bytes), -1 if unknown */
long long PICFileFreeSpace(const char path[])
{
  struct statvfs sv;
  char           dir[PETSC_MAX_PATH_LEN];
  PICFileDirName(path, dir, sizeof(dir));
  if (statvfs(dir, &sv)) return -1;
  return (long long)(geteuid() == 0 ? sv.f_bfree : sv.f_bavail) * (long long)sv.f_frsize;
}

long long PICFileFileSizeLimit(void)
{
  struct rlimit rl;
  if (getrlimit(RLIMIT_FSIZE, &rl) || rl.rlim_cur == RLIM_INFINITY) return -1;
  return (long long)rl.rlim_cur;
}

/* the cause of a failure seen by this rank, from what was recorded, errno, the file system and
   the file-size limit; called before the temporary is truncated */
void PICFileDiagnoseLocal(PICFile *f, PICFilePriv *p)
{
  const char *captured = p->captured;
  int         c        = 0;
  long long   lim, avail, size = 0;
  struct stat st;

  if (f->cause) return; /* already known (e.g. refused before the write) */
  if (!stat(f->tmp, &st)) size = (long long)st.st_size;
  c = CauseOfText(captured);
  if (!c) c = p->rec.cause;
  if (!c) c = CauseOfText(f->inner);
  if (!c) c = PICFileCauseOfErrno(p->rec.err);
  lim = PICFileFileSizeLimit();
  if (!c && lim >= 0 && (size >= lim - 65536 || f->bytes > lim)) c = CAUSE_FBIG;
  avail = PICFileFreeSpace(f->tmp[0] ? f->tmp : f->target);
  if (!c && avail >= 0 && avail < PetscMax(65536, f->bytes - size)) c = CAUSE_NOSPC;
  f->cause = c ? c : CAUSE_OTHER;
  switch (f->cause) {
  case CAUSE_NOSPC: (void)snprintf(f->why, sizeof(f->why), "no space left on device"); break;
  case CAUSE_QUOTA: (void)snprintf(f->why, sizeof(f->why), "disk quota exceeded"); break;
  case CAUSE_FBIG:
    if (lim >= 0) (void)snprintf(f->why, sizeof(f->why), "file too large (the file-size limit, ulimit -f, is %lld bytes)", lim);
    else (void)snprintf(f->why, sizeof(f->why), "file too large");
    break;
  default:
    if (p->rec.first[0]) (void)snprintf(f->why, sizeof(f->why), "HDF5 error (%s)", p->rec.first);
    else if (f->inner[0]) (void)snprintf(f->why, sizeof(f->why), "%s", f->inner);
    else (void)snprintf(f->why, sizeof(f->why), "write error");
  }
}

/* ---------------------------------------------------------------------------------------- */
/* agreement                                                                                 */

/*
   The largest of the ranks' cause codes. A rank that has failed waits at most
   PIC_FILE_AGREE_SECONDS (another rank may be waiting in a collective HDF5 call that this rank
   will not make): then *timedout. The others wait as long as it takes.
*/
static int PICAgreeIn, PICAgreeOut; /* not on the stack: a request given up on may still write */

PetscErrorCode PICFileAgree(PICFile *f, int local, int *global, PetscBool *timedout)
{
  MPI_Request req;
  int         flag = 0;
  double      t0;
  long        polls = 0;

  PetscFunctionBegin;
  *timedout = PETSC_FALSE;
  if (f->size == 1) {
    *global = local;
    PetscFunctionReturn(0);
  }
  PICAgreeIn = local;
  PetscCallMPI(MPI_Iallreduce(&PICAgreeIn, &PICAgreeOut, 1, MPI_INT, MPI_MAX, f->comm, &req));
  if (!local) {
    PetscCallMPI(MPI_Wait(&req, MPI_STATUS_IGNORE));
    *global = PICAgreeOut;
    PetscFunctionReturn(0);
  }
  t0 = MPI_Wtime();
  while (!flag) {
    PetscCallMPI(MPI_Test(&req, &flag, MPI_STATUS_IGNORE));
    if (flag) break;
    if (MPI_Wtime() - t0 > PIC_FILE_AGREE_SECONDS) {
      *timedout = PETSC_TRUE;
      *global   = local;
      PetscFunctionReturn(0);
    }
    if (++polls > 1000) (void)usleep(1000);
  }
  *global = PICAgreeOut;
  PetscFunctionReturn(0);
}

/* after a failure that every rank knows of: the cause (on every rank) of the rank with the
   largest cause code */
PetscErrorCode PICFileShareCause(PICFile *f)
{
  struct {
    int code, rank;
  } in, out;

  PetscFunctionBegin;
  if (f->size == 1) PetscFunctionReturn(0);
  in.code = f->cause;
  in.rank = f->rank;
  PetscCallMPI(MPI_Allreduce(&in, &out, 1, MPI_2INT, MPI_MAXLOC, f->comm));
  PetscCallMPI(MPI_Bcast(f->why, sizeof(f->why), MPI_CHAR, out.rank, f->comm));
  PetscCallMPI(MPI_Bcast(f->detail, sizeof(f->detail), MPI_CHAR, out.rank, f->comm));
  f->cause = out.code;
  PetscFunctionReturn(0);
}
