/*
   Safe writes of picgas's HDF5 files: the output (io.c) and the checkpoints (checkpoint.c).

   A file is written through PETSc's HDF5 viewer under a temporary name of its own in the
   directory of the file it replaces, and renamed over it only when it is complete and on disk:

     target      the file named by the option, with its symbolic links followed (a link stays a
                 link: the file it points to is replaced). Anything that exists there and is not
                 a regular file (a device, a FIFO, a socket, a directory) is refused, at set-up
                 and again at write time, and is never renamed over.
     temporary   NAME.XXXXXX.tmp beside the target (mkstemps() on rank 0, the name broadcast;
                 mode 0666 less the umask, as a new file), so two runs writing the same file at
                 once never share one; fsync'ed before the rename, the directory after it.
     before      the write: the size of the file is estimated from its datasets (an upper bound
                 for picgas's own datasets: measured HDF5 overhead plus a margin). A file that
                 cannot fit under the file-size limit (getrlimit(RLIMIT_FSIZE)) or in the free
                 space (statvfs()) is refused before it is created, and the space of the whole
                 file is reserved once HDF5 has created it (fallocate(FALLOC_FL_KEEP_SIZE), given
                 back after the close), so that no write of it finds the disk full. This matters:
                 HDF5 1.10 cannot close a file once a metadata flush of it has failed, frees it
                 but keeps its id, and closes it again inside MPI_Finalize (a segmentation
                 fault). SIGXFSZ is ignored from set-up on: a file-size limit is an error (EFBIG).
     failure     of any part of the write, on any rank: the temporary is removed and the
                 previous file is left as it was. The ranks agree on the failure (a failing rank
                 waits at most PIC_FILE_AGREE_SECONDS for the others, which may be waiting in a
                 collective HDF5 call that it will not make: then it removes the temporary and
                 raises an error of its own, which the program turns into MPI_Abort), close what
                 the failed write left open in HDF5 and then the file itself, with its
                 descriptors pointed at a scratch file so that the last writes of the close
                 succeed, and report the cause in one line.
     cause       "no space left on device", "file too large (the file-size limit, ulimit -f, is
                 N bytes)", "disk quota exceeded", or what else failed: from HDF5's error stack
                 (an automatic error callback walks it; nothing is printed), the text Open MPI's
                 I/O layer prints (stderr is captured during the write, and passed on when the
                 write succeeds), errno, then statvfs() (no room for the rest of the file) and
                 the file-size limit (the temporary reached it). Open MPI's MPI-IO driver, which
                 PETSc's viewer uses even on one rank, reports a full disk to HDF5 as a short
                 write: HDF5's stack says only "file write failed".

   The temporaries in flight are kept in a process-wide table: PICRemoveTemporaryFiles() removes
   them on an error path that skips the clean-up here (an error raised on some ranks only, after
   which the program calls MPI_Abort); an atexit() handler does the same at exit().
*/
#if !defined(_GNU_SOURCE)
  #define _GNU_SOURCE /* fallocate() */
#endif
#include <petsc/private/viewerhdf5impl.h> /* first: before any HDF5 header */
#include "picimpl.h"
#include <errno.h>
#include <fcntl.h>
#include <dirent.h>
#include <signal.h>
#include <stdint.h>
#include <stdlib.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/statvfs.h>
#include <time.h>
#include <unistd.h>

/* how long a rank whose write failed waits for the others to notice (seconds) */
#define PIC_FILE_AGREE_SECONDS 30.0

/* ---------------------------------------------------------------------------------------- */
/* the temporaries in flight                                                                 */

#define PIC_MAX_TEMPS 8
static char                  PICTemps[PIC_MAX_TEMPS][PETSC_MAX_PATH_LEN];
static volatile sig_atomic_t PICTempUsed[PIC_MAX_TEMPS];
static PetscBool             PICTempAtexit = PETSC_FALSE;

/* async-signal-safe: only unlink() */
void PICRemoveTemporaryFilesSignalSafe(void)
{
  for (int i = 0; i < PIC_MAX_TEMPS; i++) {
    if (PICTempUsed[i]) {
      (void)unlink(PICTemps[i]);
      PICTempUsed[i] = 0;
    }
  }
}

static void PICRemoveTemporaryFilesAtExit(void)
{
  PICRemoveTemporaryFilesSignalSafe();
}

/*
   PICRemoveTemporaryFiles - removes every temporary file of a write in flight of this process
   (the output's or a checkpoint's). For an error path that leaves a write without its cleanup,
   e.g. before MPI_Abort(). Not collective.
*/
PetscErrorCode PICRemoveTemporaryFiles(void)
{
  PetscFunctionBegin;
  PICRemoveTemporaryFilesSignalSafe();
  PetscFunctionReturn(0);
}

static int TempRegister(const char path[])
{
  if (!PICTempAtexit) {
    (void)atexit(PICRemoveTemporaryFilesAtExit);
    PICTempAtexit = PETSC_TRUE;
  }
  for (int i = 0; i < PIC_MAX_TEMPS; i++) {
    if (!PICTempUsed[i]) {
      (void)snprintf(PICTemps[i], sizeof(PICTemps[i]), "%s", path);
      PICTempUsed[i] = 1;
      return i;
    }
  }
  return -1;
}

static void TempForget(int slot)
{
  if (slot >= 0 && slot < PIC_MAX_TEMPS) PICTempUsed[slot] = 0;
}

/* ---------------------------------------------------------------------------------------- */
/* targets                                                                                   */

static const char *KindName(mode_t m)
{
  if (S_ISCHR(m)) return "a character device";
  if (S_ISBLK(m)) return "a block device";
  if (S_ISFIFO(m)) return "a FIFO (named pipe)";
  if (S_ISSOCK(m)) return "a socket";
  if (S_ISDIR(m)) return "a directory";
  return "not a regular file";
}

static void DirName(const char path[], char dir[], size_t len)
{
  const char *slash = strrchr(path, '/');
  if (!slash) (void)snprintf(dir, len, ".");
  else if (slash == path) (void)snprintf(dir, len, "/");
  else (void)snprintf(dir, len, "%.*s", (int)(slash - path), path);
}

static const char *BaseName(const char path[])
{
  const char *slash = strrchr(path, '/');
  return slash ? slash + 1 : path;
}

/*
   Follows the symbolic links of file (a dangling one to the name it gives) to the path that a
   write replaces. Returns 0 and the target, whether it exists and its type, or an errno.
*/
static int ResolveTarget(const char file[], char target[], size_t len, PetscBool *islink, PetscBool *exists, mode_t *mode)
{
  char cur[PETSC_MAX_PATH_LEN];

  *islink = PETSC_FALSE;
  *exists = PETSC_FALSE;
  *mode   = 0;
  if (snprintf(cur, sizeof(cur), "%s", file) >= (int)sizeof(cur)) return ENAMETOOLONG;
  for (int hops = 0; hops < 40; hops++) {
    struct stat st;
    if (lstat(cur, &st)) {
      if (errno != ENOENT) return errno;
      break;
    }
    if (S_ISLNK(st.st_mode)) {
      char    link[PETSC_MAX_PATH_LEN], dir[PETSC_MAX_PATH_LEN];
      ssize_t n = readlink(cur, link, sizeof(link) - 1);
      if (n < 0) return errno;
      link[n]  = 0;
      *islink  = PETSC_TRUE;
      if (link[0] == '/' || !strchr(cur, '/')) (void)snprintf(cur, sizeof(cur), "%s", link);
      else {
        DirName(cur, dir, sizeof(dir));
        if (snprintf(cur, sizeof(cur), "%s/%s", dir, link) >= (int)sizeof(cur)) return ENAMETOOLONG;
      }
      if (hops == 39) return ELOOP;
      continue;
    }
    *exists = PETSC_TRUE;
    *mode   = st.st_mode;
    break;
  }
  if (snprintf(target, len, "%s", cur) >= (int)len) return ENAMETOOLONG;
  return 0;
}

/* "NAME.XXXXXX.tmp" in the directory of target (a long name: "picgas.XXXXXX.tmp") */
static int TempTemplate(const char target[], char tmp[], size_t len)
{
  char        dir[PETSC_MAX_PATH_LEN];
  const char *base = BaseName(target);
  DirName(target, dir, sizeof(dir));
  if (strlen(base) > 200) base = "picgas";
  if (snprintf(tmp, len, "%s/%s.XXXXXX.tmp", dir, base) >= (int)len) return ENAMETOOLONG;
  return 0;
}

/* creates a unique temporary beside target with the mode of a new file (0666 less the umask) */
static int TempCreate(const char target[], char tmp[], size_t len)
{
  int    fd, err;
  mode_t mask;

  if ((err = TempTemplate(target, tmp, len))) return err;
  fd = mkstemps(tmp, 4);
  if (fd < 0) return errno ? errno : EIO;
  mask = umask(0);
  (void)umask(mask);
  (void)fchmod(fd, 0666 & ~mask);
  (void)close(fd);
  return 0;
}

/*
   Rank 0's part of a target check: the target, or a message saying what is wrong (the file
   exists and is not a regular file; a path that cannot be resolved). opt NULL: no option.
*/
static void CheckTarget(const char opt[], const char file[], char target[], size_t len, PetscBool *existed, char msg[], size_t mlen)
{
  PetscBool islink, exists;
  mode_t    mode;
  int       err = ResolveTarget(file, target, len, &islink, &exists, &mode);

  msg[0]   = 0;
  *existed = PETSC_FALSE;
  if (err) {
    (void)snprintf(msg, mlen, "cannot write %s '%s': %s", opt ? opt : "the file", file, strerror(err));
    return;
  }
  if (exists && !S_ISREG(mode)) {
    const char *hint = opt && !strcmp(opt, "-pic_output") ? ": give a file name, or -pic_output none for no output" : ": give a file name";
    if (islink) (void)snprintf(msg, mlen, "%s '%s' is a symbolic link to '%s', %s, not a regular file%s", opt ? opt : "the file", file, target, KindName(mode), hint);
    else (void)snprintf(msg, mlen, "%s '%s' is %s, not a regular file%s", opt ? opt : "the file", file, KindName(mode), hint);
    return;
  }
  *existed = exists;
}

/*
   PICFileCheckWritable - at set-up: file (named by option opt) is not something other than a
   regular file, also through symbolic links, and a temporary can be created (and is removed) in
   the directory of its target. Returns the target (symbolic links followed) in target[] when
   target is not NULL. Collective.
*/
PetscErrorCode PICFileCheckWritable(PIC pic, const char opt[], const char file[], char target[], size_t len)
{
  MPI_Comm    comm = PetscObjectComm((PetscObject)pic);
  PetscMPIInt rank;
  char        msg[3 * PETSC_MAX_PATH_LEN] = "", tgt[PETSC_MAX_PATH_LEN] = "";

  PetscFunctionBegin;
  PetscCallMPI(MPI_Comm_rank(comm, &rank));
  if (!rank) {
    PetscBool existed;
    CheckTarget(opt, file, tgt, sizeof(tgt), &existed, msg, sizeof(msg));
    if (!msg[0]) {
      char tmp[PETSC_MAX_PATH_LEN];
      int  err = TempCreate(tgt, tmp, sizeof(tmp));
      if (err) (void)snprintf(msg, sizeof(msg), "cannot write %s '%s': %s", opt, file, strerror(err));
      else (void)unlink(tmp);
    }
  }
  PetscCallMPI(MPI_Bcast(msg, sizeof(msg), MPI_CHAR, 0, comm));
  PetscCheck(!msg[0], comm, PETSC_ERR_FILE_OPEN, "%s", msg);
  if (target) {
    PetscCallMPI(MPI_Bcast(tgt, sizeof(tgt), MPI_CHAR, 0, comm));
    PetscCall(PetscStrncpy(target, tgt, len));
  }
  PetscFunctionReturn(0);
}

/* ---------------------------------------------------------------------------------------- */
/* set-up: the run id, SIGXFSZ                                                               */

static uint64_t SplitMix(uint64_t z)
{
  z += 0x9e3779b97f4a7c15ULL;
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

/*
   PICFileSetUp - at set-up: ignores SIGXFSZ (a file-size limit makes a write fail with EFBIG
   instead of ending the program) and draws the run id (16 hex digits from /dev/urandom, the
   time and the process id on rank 0, the same on every rank), unless the object has one;
   reads the hidden -pic_test_no_space_check. Collective.
*/
PetscErrorCode PICFileSetUp(PIC pic)
{
  MPI_Comm    comm = PetscObjectComm((PetscObject)pic);
  PetscMPIInt rank;

  PetscFunctionBegin;
  (void)signal(SIGXFSZ, SIG_IGN);
  {
    /* hidden test option: no size check before a write, so that the tests reach the failures
       inside HDF5's writes */
    const char *pre;
    PetscCall(PetscObjectGetOptionsPrefix((PetscObject)pic, &pre));
    PetscCall(PetscOptionsGetBool(((PetscObject)pic)->options, pre, "-pic_test_no_space_check", &pic->testnospacecheck, NULL));
  }
  if (pic->runid[0]) PetscFunctionReturn(0);
  PetscCallMPI(MPI_Comm_rank(comm, &rank));
  if (!rank) {
    uint64_t        r = 0, z;
    struct timespec ts = {0, 0};
    int             fd = open("/dev/urandom", O_RDONLY);
    if (fd >= 0) {
      if (read(fd, &r, sizeof(r)) != (ssize_t)sizeof(r)) r = 0;
      (void)close(fd);
    }
    (void)clock_gettime(CLOCK_REALTIME, &ts);
    z = SplitMix(r ^ SplitMix((uint64_t)ts.tv_sec * 1000000000ULL + (uint64_t)ts.tv_nsec) ^ SplitMix(((uint64_t)getpid() << 20) ^ (uint64_t)(uintptr_t)&r));
    (void)snprintf(pic->runid, sizeof(pic->runid), "%016llx", (unsigned long long)z);
  }
  PetscCallMPI(MPI_Bcast(pic->runid, sizeof(pic->runid), MPI_CHAR, 0, comm));
  PetscFunctionReturn(0);
}

/* ---------------------------------------------------------------------------------------- */
/* causes                                                                                    */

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

static int CauseOfErrno(int e)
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

typedef struct {
  int  cause;       /* from the texts or errno */
  int  err;         /* errno seen by the first failed HDF5 call */
  char first[256];  /* the innermost description of the first failed HDF5 call */
  int  nfail;       /* failed HDF5 calls */
} PICH5Record;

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
static herr_t H5AutoCB(hid_t estack, void *ctx)
{
  PICH5Record *r = (PICH5Record *)ctx;
  int          e = errno;
  r->nfail++;
  if (!r->err && CauseOfErrno(e)) r->err = e;
  (void)H5Ewalk2(estack, H5E_WALK_DOWNWARD, H5WalkCB, ctx);
  errno = e;
  return 0;
}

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

static PetscErrorCode QuietErrorHandler(MPI_Comm comm, int line, const char *fun, const char *file, PetscErrorCode n, PetscErrorType p, const char *mess, void *ctx)
{
  PICFile *f = (PICFile *)ctx;
  if (p == PETSC_ERROR_INITIAL && !f->inner[0]) (void)snprintf(f->inner, sizeof(f->inner), "%s", mess && mess[0] ? mess : "error");
  return n;
}

/* stderr into a non-blocking pipe during the write: Open MPI's I/O layer prints its own line
   on a failed write (and HDF5 would print its stack); the text is looked at and passed on to
   the real stderr if the write succeeds */
static void CaptureBegin(PICFilePriv *p)
{
  p->savedfd = -1;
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
static void CaptureEnd(PICFilePriv *p)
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
  while (read(p->errpipe[0], drain, sizeof(drain)) > 0) { }
  (void)close(p->errpipe[0]);
  p->savedfd = p->errpipe[0] = p->errpipe[1] = -1;
}

/* free space for this process in the file system of path (bytes), -1 if unknown */
static long long FreeSpace(const char path[])
{
  struct statvfs sv;
  char           dir[PETSC_MAX_PATH_LEN];
  DirName(path, dir, sizeof(dir));
  if (statvfs(dir, &sv)) return -1;
  return (long long)(geteuid() == 0 ? sv.f_bfree : sv.f_bavail) * (long long)sv.f_frsize;
}

static long long FileSizeLimit(void)
{
  struct rlimit rl;
  if (getrlimit(RLIMIT_FSIZE, &rl) || rl.rlim_cur == RLIM_INFINITY) return -1;
  return (long long)rl.rlim_cur;
}

/* the cause of a failure seen by this rank, from what was recorded, errno, the file system and
   the file-size limit; called before the temporary is truncated */
static void DiagnoseLocal(PICFile *f, PICFilePriv *p)
{
  const char *captured = p->captured;
  int       c = 0;
  long long lim, avail, size = 0;
  struct stat st;

  if (f->cause) return; /* already known (e.g. refused before the write) */
  if (!stat(f->tmp, &st)) size = (long long)st.st_size;
  c = CauseOfText(captured);
  if (!c) c = p->rec.cause;
  if (!c) c = CauseOfText(f->inner);
  if (!c) c = CauseOfErrno(p->rec.err);
  lim = FileSizeLimit();
  if (!c && lim >= 0 && (size >= lim - 65536 || f->bytes > lim)) c = CAUSE_FBIG;
  avail = FreeSpace(f->tmp[0] ? f->tmp : f->target);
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

static PetscErrorCode Agree(PICFile *f, int local, int *global, PetscBool *timedout)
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
static PetscErrorCode ShareCause(PICFile *f)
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

/* ---------------------------------------------------------------------------------------- */
/* the write                                                                                 */

static PetscErrorCode GetFileId(PICFile *f, hid_t *fid)
{
  PetscBool isv;

  PetscFunctionBegin;
  *fid = -1;
  if (!f->viewer) PetscFunctionReturn(0);
  PetscCall(PetscObjectTypeCompare((PetscObject)f->viewer, PETSCVIEWERHDF5, &isv));
  if (isv) {
    PetscViewer_HDF5 *h = (PetscViewer_HDF5 *)f->viewer->data;
    if (h && h->file_id > 0 && H5Iis_valid(h->file_id) > 0) *fid = h->file_id;
  }
  PetscFunctionReturn(0);
}

/* the viewer without its file (closed by the caller, or never opened) */
static PetscErrorCode ForgetFileAndDestroy(PICFile *f)
{
  PetscBool isv;

  PetscFunctionBegin;
  if (!f->viewer) PetscFunctionReturn(0);
  PetscCall(PetscObjectTypeCompare((PetscObject)f->viewer, PETSCVIEWERHDF5, &isv));
  if (isv && f->viewer->data) ((PetscViewer_HDF5 *)f->viewer->data)->file_id = 0;
  PetscCall(PetscViewerDestroy(&f->viewer));
  PetscFunctionReturn(0);
}

/* closes every object of the file that a failed write left open (so that the file can close) */
static void CloseOpenObjects(hid_t fid)
{
  const unsigned types = H5F_OBJ_DATASET | H5F_OBJ_GROUP | H5F_OBJ_DATATYPE | H5F_OBJ_ATTR | H5F_OBJ_LOCAL;
  ssize_t        n     = H5Fget_obj_count(fid, types);
  hid_t         *ids;

  if (n <= 0 || !(ids = (hid_t *)malloc((size_t)n * sizeof(hid_t)))) return;
  n = H5Fget_obj_ids(fid, types, (size_t)n, ids);
  for (ssize_t i = 0; i < n; i++) {
    switch (H5Iget_type(ids[i])) {
    case H5I_DATASET: (void)H5Dclose(ids[i]); break;
    case H5I_GROUP: (void)H5Gclose(ids[i]); break;
    case H5I_DATATYPE: (void)H5Tclose(ids[i]); break;
    case H5I_ATTR: (void)H5Aclose(ids[i]); break;
    default: break;
    }
  }
  free(ids);
}

static PICFilePriv *Priv(PICFile *f)
{
  return (PICFilePriv *)f->priv;
}

/* leaves the quiet mode of the write: PETSc's and HDF5's error handlers back, stderr back
   (what was printed kept in the private part) */
static PetscErrorCode QuietEnd(PICFile *f)
{
  PICFilePriv *p = Priv(f);

  PetscFunctionBegin;
  if (!p) PetscFunctionReturn(0);
  CaptureEnd(p);
  if (p->h5set) {
    (void)H5Eset_auto2(H5E_DEFAULT, p->oldfunc, p->olddata);
    p->h5set = PETSC_FALSE;
  }
  if (p->pushed) {
    PetscCall(PetscPopErrorHandler());
    p->pushed = PETSC_FALSE;
  }
  PetscFunctionReturn(0);
}

static PetscErrorCode QuietBegin(PICFile *f)
{
  PICFilePriv *p = Priv(f);

  PetscFunctionBegin;
  if (p->pushed) PetscFunctionReturn(0);
  PetscCall(PetscPushErrorHandler(QuietErrorHandler, f));
  p->pushed = PETSC_TRUE;
  if (H5Eget_auto2(H5E_DEFAULT, &p->oldfunc, &p->olddata) >= 0 && H5Eset_auto2(H5E_DEFAULT, H5AutoCB, &p->rec) >= 0) p->h5set = PETSC_TRUE;
  CaptureBegin(p);
  PetscFunctionReturn(0);
}

/* an unlinked scratch file where nothing is short of space: /dev/shm, TMPDIR, /tmp */
static int ScratchFile(void)
{
  const char *dirs[3];
  dirs[0] = "/dev/shm";
  dirs[1] = getenv("TMPDIR");
  dirs[2] = "/tmp";
  for (int i = 0; i < 3; i++) {
    char path[PETSC_MAX_PATH_LEN];
    int  fd;
    if (!dirs[i] || !dirs[i][0]) continue;
    if (snprintf(path, sizeof(path), "%s/.picgas-scratch-XXXXXX", dirs[i]) >= (int)sizeof(path)) continue;
    if ((fd = mkstemp(path)) >= 0) {
      (void)unlink(path);
      return fd;
    }
  }
  return -1;
}

/*
   Points this process's descriptors of the temporary (those of the MPI-IO layer, found in
   /proc/self/fd by device and inode) at an unlinked scratch file, so that HDF5 can close the
   failed file: its last metadata writes and the size it sets go there (sparse), not to the full
   disk. HDF5 1.10 frees a file whose close fails but keeps its id, and closes it again inside
   MPI_Finalize: a segmentation fault. Linux only (elsewhere: nothing).
*/
static void RedirectToScratch(const char tmp[])
{
  struct stat    st;
  DIR           *d;
  struct dirent *e;
  int            scratch = -1;

  if (!tmp[0] || stat(tmp, &st) || !(d = opendir("/proc/self/fd"))) return;
  while ((e = readdir(d))) {
    struct stat fs;
    int         fd;
    if (e->d_name[0] < '0' || e->d_name[0] > '9') continue;
    fd = atoi(e->d_name);
    if (fd == dirfd(d) || fstat(fd, &fs) || fs.st_dev != st.st_dev || fs.st_ino != st.st_ino) continue;
    if (scratch < 0 && (scratch = ScratchFile()) < 0) break;
    (void)dup2(scratch, fd);
  }
  (void)closedir(d);
  if (scratch >= 0) (void)close(scratch);
}

/* this rank has seen its write fail: the cause, and the temporary emptied (room for HDF5 to
   close the file on a full disk) */
static void LocalFailure(PICFile *f)
{
  DiagnoseLocal(f, Priv(f));
  if (f->tmp[0] && truncate(f->tmp, 0)) { /* gone already */ }
}

/* removes the temporary (every rank: ENOENT is fine) and forgets it */
static void TempRemove(PICFile *f)
{
  if (f->tmp[0]) (void)unlink(f->tmp);
  TempForget(f->slot);
  f->slot = -1;
}

/*
   PICFileOpen - begins the safe write of file (named by option opt, NULL for none) with
   ndatasets datasets of bytes bytes in all (0: not known): checks the target again, refuses a
   file that cannot fit under the file-size limit or in the free space, creates the temporary,
   opens PETSc's HDF5 viewer on it in f->viewer and reserves the file's space (the hidden
   -pic_test_no_space_check: no free-space check and no reservation, so that a test reaches a
   full disk inside HDF5's writes). From here to PICFileClose() errors print nothing (HDF5's stack, PETSc's trace, Open
   MPI's messages are recorded): give the result of the writes to PICFileClose(), which must be
   called in any case. f->ok (the same on every rank) is false if the write was refused.
   Collective.
*/
PetscErrorCode PICFileOpen(PIC pic, const char opt[], const char file[], PetscInt64 bytes, PetscInt ndatasets, PICFile *f)
{
  MPI_Comm       comm = PetscObjectComm((PetscObject)pic);
  char           msg[3 * PETSC_MAX_PATH_LEN] = "";
  int            cause                       = 0;
  PetscErrorCode ierr;

  PetscFunctionBegin;
  PetscCall(PetscMemzero(f, sizeof(*f)));
  f->comm = MPI_COMM_NULL;
  f->slot = -1;
  f->opt  = opt;
  /* HDF5's own: superblock, groups, object headers and chunk indices, attributes */
  f->bytes = bytes > 0 ? bytes + 8192 + 2560 * ndatasets : 0; /* measured: 6-12 KiB + 2.3 KiB per dataset */
  PetscCall(PetscStrncpy(f->file, file, sizeof(f->file)));
  PetscCall(PetscNew((PICFilePriv **)&f->priv));
  Priv(f)->savedfd = -1;
  PetscCallMPI(MPI_Comm_rank(comm, &f->rank));
  PetscCallMPI(MPI_Comm_size(comm, &f->size));
  PetscCallMPI(MPI_Comm_dup(comm, &f->comm));
  if (!pic->runid[0]) PetscCall(PICFileSetUp(pic));
  if (!f->rank) {
    PetscBool existed;
    CheckTarget(opt, file, f->target, sizeof(f->target), &existed, msg, sizeof(msg));
    f->existed = existed;
    if (msg[0]) cause = CAUSE_KIND;
    if (!cause && f->bytes > 0) {
      long long lim = FileSizeLimit(), avail = pic->testnospacecheck ? -1 : FreeSpace(f->target);
      if (lim >= 0 && f->bytes > lim) {
        cause = CAUSE_FBIG;
        (void)snprintf(msg, sizeof(msg), "file too large (the file-size limit, ulimit -f, is %lld bytes)", lim);
        (void)snprintf(f->detail, sizeof(f->detail), " (the file needs about %lld bytes)", (long long)f->bytes);
      } else if (avail >= 0 && f->bytes > avail) {
        cause = CAUSE_NOSPC;
        (void)snprintf(msg, sizeof(msg), "no space left on device");
        (void)snprintf(f->detail, sizeof(f->detail), " (%lld bytes free, the file needs about %lld)", avail, (long long)f->bytes);
      }
    }
    if (!cause) {
      int err = TempCreate(f->target, f->tmp, sizeof(f->tmp));
      if (err) {
        cause = CauseOfErrno(err) ? CauseOfErrno(err) : CAUSE_ERRNO;
        (void)snprintf(msg, sizeof(msg), "%s", cause == CAUSE_NOSPC ? "no space left on device" : (cause == CAUSE_QUOTA ? "disk quota exceeded" : (cause == CAUSE_FBIG ? "file too large" : strerror(err))));
        f->tmp[0] = 0;
      }
    }
  }
  {
    int buf[2] = {cause, f->existed};
    PetscCallMPI(MPI_Bcast(buf, 2, MPI_INT, 0, f->comm));
    cause      = buf[0];
    f->existed = (PetscBool)buf[1];
  }
  PetscCallMPI(MPI_Bcast(f->target, sizeof(f->target), MPI_CHAR, 0, f->comm));
  if (cause) {
    PetscCallMPI(MPI_Bcast(msg, sizeof(msg), MPI_CHAR, 0, f->comm));
    PetscCallMPI(MPI_Bcast(f->detail, sizeof(f->detail), MPI_CHAR, 0, f->comm));
    f->cause = cause;
    PetscCall(PetscStrncpy(f->why, msg, sizeof(f->why)));
    f->ok = PETSC_FALSE;
    PetscFunctionReturn(0);
  }
  PetscCallMPI(MPI_Bcast(f->tmp, sizeof(f->tmp), MPI_CHAR, 0, f->comm));
  f->slot = TempRegister(f->tmp);
  f->ok   = PETSC_TRUE;
  PetscCall(QuietBegin(f));
  ierr = PetscViewerHDF5Open(comm, f->tmp, FILE_MODE_WRITE, &f->viewer);
  if (ierr) f->openfailed = PETSC_TRUE; /* the viewer, if one was made, stays for the clean-up */
  if (!f->openfailed && f->bytes > 0 && !pic->testnospacecheck) {
    /* the space of the whole file reserved (beyond its end: the size stays HDF5's), so that no
       write of it, above all no metadata flush, finds the disk full: HDF5 1.10 cannot close a
       file after a failed flush */
    int res[2] = {0, 0};
    if (!f->rank) {
      int fd = open(f->tmp, O_WRONLY);
      if (fd < 0) res[0] = errno ? errno : EIO;
      else {
        if (fallocate(fd, FALLOC_FL_KEEP_SIZE, 0, (off_t)f->bytes)) res[0] = errno ? errno : EIO;
        else res[1] = 1;
        (void)close(fd);
      }
      if (res[0] && !CauseOfErrno(res[0])) res[0] = 0; /* not supported here: no reservation */
    }
    PetscCallMPI(MPI_Bcast(res, 2, MPI_INT, 0, f->comm));
    f->reserved = (PetscBool)res[1];
    if (res[0]) {
      f->openfailed = PETSC_TRUE;
      f->cause      = CauseOfErrno(res[0]);
      PetscCall(PetscStrncpy(f->why, f->cause == CAUSE_NOSPC ? "no space left on device" : (f->cause == CAUSE_QUOTA ? "disk quota exceeded" : "file too large"), sizeof(f->why)));
      PetscCall(PetscSNPrintf(f->detail, sizeof(f->detail), " (the file needs about %lld bytes)", (long long)f->bytes));
    }
  }
  PetscFunctionReturn(0);
}

/* the file of a failed write closed: what is open of it first, its descriptors pointed at a
   scratch file; then the viewer (in quiet mode) */
static PetscErrorCode CloseFailedFile(PICFile *f)
{
  hid_t fid = -1;

  PetscFunctionBegin;
  PetscCall(GetFileId(f, &fid));
  if (fid >= 0) {
    CloseOpenObjects(fid);
    RedirectToScratch(f->tmp);
    (void)H5Fclose(fid);
  }
  PetscCall(ForgetFileAndDestroy(f));
  PetscFunctionReturn(0);
}

/*
   After a failure that the ranks agree on (local: this rank's own): the cause, the file closed
   (collectively), the temporary removed, the cause of the rank with the strongest one on every
   rank. A rank whose write failed and that did not see the others agree (timedout) removes the
   temporary and raises an error of its own.
*/
static PetscErrorCode Failed(PICFile *f, PetscBool local, PetscBool timedout)
{
  PetscErrorCode ierr = 0;

  PetscFunctionBegin;
  if (local) LocalFailure(f);
  if (timedout) {
    char msg[sizeof(f->why) + 2 * PETSC_MAX_PATH_LEN];
    TempRemove(f);
    (void)snprintf(msg, sizeof(msg), "%s writing %s%s'%s'%s (on rank %d; the other ranks did not finish the write)", f->why, f->opt ? f->opt : "", f->opt ? " " : "", f->file, f->detail, f->rank);
    SETERRQ(PETSC_COMM_SELF, PETSC_ERR_FILE_WRITE, "%s", msg);
  }
  if (f->viewer) {
    PetscCall(QuietBegin(f)); /* the clean-up's own failures print nothing either */
    ierr = CloseFailedFile(f);
    PetscCall(QuietEnd(f));
  }
  TempRemove(f);
  PetscCall(ierr);
  if (!local) f->cause = CAUSE_NONE;
  PetscCall(ShareCause(f));
  f->ok = PETSC_FALSE;
  PetscFunctionReturn(0);
}

/* this rank's part of the end of a good write: the metadata flushed (a failed flush can be
   cleaned up, a failed close cannot: HDF5 1.10 keeps a dangling file id) */
static PetscErrorCode FlushFile(PICFile *f, int *local)
{
  hid_t fid = -1;

  PetscFunctionBegin;
  PetscCall(GetFileId(f, &fid));
  if (fid < 0 || H5Fflush(fid, H5F_SCOPE_GLOBAL) < 0) *local = 1;
  PetscFunctionReturn(0);
}

/* then closed */
static PetscErrorCode CloseFile(PICFile *f, int *local)
{
  hid_t fid = -1;

  PetscFunctionBegin;
  PetscCall(GetFileId(f, &fid));
  if (H5Fclose(fid) < 0) *local = 1;
  PetscCall(ForgetFileAndDestroy(f));
  PetscFunctionReturn(0);
}

/*
   PICFileClose - ends the write begun by PICFileOpen(): ierr is this rank's result of the writes
   into f->viewer. On success everywhere the file is flushed, closed, fsync'ed and renamed over
   the target (the directory fsync'ed); on a failure anywhere the temporary is removed and the
   target left as it was, with the cause in f->why (f->cause). f->ok is the result, the same on
   every rank. Returns an error only for what is not the file's (MPI), or on a rank whose write
   failed when the others did not come to the agreement in time (an error on that rank alone:
   the program ends the job). Collective.
*/
PetscErrorCode PICFileClose(PICFile *f, PetscErrorCode ierr)
{
  int            local = 0, global = 0, err = 0;
  PetscBool      timedout;
  PetscErrorCode ierr2 = 0;

  PetscFunctionBegin;
  if (!f->priv) PetscFunctionReturn(0);
  if (!f->ok) goto done; /* refused in PICFileOpen(): nothing was created */
  if (f->openfailed || ierr) local = 1;
  if (!local) ierr2 = FlushFile(f, &local);
  PetscCall(QuietEnd(f));
  PetscCall(ierr2);
  PetscCall(Agree(f, local, &global, &timedout));
  if (global) {
    PetscCall(Failed(f, (PetscBool)local, timedout));
    goto done;
  }
  PetscCall(QuietBegin(f));
  ierr2 = CloseFile(f, &local);
  PetscCall(QuietEnd(f));
  PetscCall(ierr2);
  PetscCall(Agree(f, local, &global, &timedout));
  if (global) {
    PetscCall(Failed(f, (PetscBool)local, timedout));
    goto done;
  }
  /* what was printed during a good write is passed on */
  if (Priv(f)->captured[0]) (void)fputs(Priv(f)->captured, stderr);
  /* on disk, then renamed over the target, the rename on disk too */
  if (!f->rank) {
    int         fd;
    struct stat st;
    if (!stat(f->tmp, &st)) PetscCall(PetscInfo(NULL, "%s: %lld bytes (%lld estimated)\n", f->file, (long long)st.st_size, (long long)f->bytes));
    if (f->reserved && !stat(f->tmp, &st)) {
      /* the reservation beyond the end given back: a truncation that shrinks the file does */
      if (!truncate(f->tmp, st.st_size + 1) && truncate(f->tmp, st.st_size)) err = errno ? errno : EIO;
    }
    fd = err ? -1 : open(f->tmp, O_RDONLY);
    if (!err && (fd < 0 || fsync(fd))) err = errno ? errno : EIO;
    if (fd >= 0) (void)close(fd);
    if (!err && !lstat(f->target, &st) && !S_ISREG(st.st_mode)) err = -(int)(st.st_mode & S_IFMT); /* it changed during the write */
    if (!err && rename(f->tmp, f->target)) err = errno ? errno : EIO;
    if (!err) {
      char dir[PETSC_MAX_PATH_LEN];
      DirName(f->target, dir, sizeof(dir));
      fd = open(dir, O_RDONLY);
      if (fd >= 0) {
        (void)fsync(fd);
        (void)close(fd);
      }
    }
  }
  PetscCallMPI(MPI_Bcast(&err, 1, MPI_INT, 0, f->comm));
  if (err < 0) {
    f->cause = CAUSE_KIND;
    (void)snprintf(f->why, sizeof(f->why), "%s '%.1024s' became %s during the write: it was not replaced", f->opt ? f->opt : "the file", f->file, KindName((mode_t)-err));
    f->ok = PETSC_FALSE;
    TempRemove(f);
  } else if (err) {
    f->cause = CauseOfErrno(err) ? CauseOfErrno(err) : CAUSE_ERRNO;
    (void)snprintf(f->why, sizeof(f->why), "%s", f->cause == CAUSE_NOSPC ? "no space left on device" : (f->cause == CAUSE_FBIG ? "file too large" : (f->cause == CAUSE_QUOTA ? "disk quota exceeded" : strerror(err))));
    f->ok = PETSC_FALSE;
    TempRemove(f);
  } else {
    TempForget(f->slot);
    f->slot = -1;
  }
done:
  if (f->viewer) PetscCall(ForgetFileAndDestroy(f));
  if (f->comm != MPI_COMM_NULL) PetscCallMPI(MPI_Comm_free(&f->comm));
  PetscCall(PetscFree(f->priv));
  PetscFunctionReturn(0);
}

/*
   PICFileFailure - the first part of the one-line message of a failed write: "<cause> writing
   <subject>" ("no space left on device writing -pic_output 'out.h5'"), or "cannot write
   <subject>: <what>" when the cause is not a full disk, a file-size limit or a quota; or the
   whole message (*complete) when the target is not a regular file.
*/
PetscErrorCode PICFileFailure(PICFile *f, const char subject[], char msg[], size_t len, PetscBool *complete)
{
  PetscFunctionBegin;
  *complete = (PetscBool)(f->cause == CAUSE_KIND);
  switch (f->cause) {
  case CAUSE_NOSPC:
  case CAUSE_FBIG:
  case CAUSE_QUOTA: PetscCall(PetscSNPrintf(msg, len, "%s writing %s%s", f->why, subject, f->detail)); break;
  case CAUSE_KIND: PetscCall(PetscSNPrintf(msg, len, "%s", f->why)); break;
  default: PetscCall(PetscSNPrintf(msg, len, "cannot write %s: %s", subject, f->why));
  }
  PetscFunctionReturn(0);
}

/* PICFileSpaceRelated - the failure was a full disk or a quota (another file on the same file
   system would fail too) */
PetscBool PICFileSpaceRelated(PICFile *f)
{
  return (PetscBool)(f->cause == CAUSE_NOSPC || f->cause == CAUSE_QUOTA);
}

/*
   PICFileReadIntAttribute - rank 0 reads the integer root attribute name of the HDF5 file file
   (*has false if the file, the attribute or an integer is not there), for every rank. Collective.
*/
PetscErrorCode PICFileReadIntAttribute(MPI_Comm comm, const char file[], const char name[], PetscInt *val, PetscBool *has)
{
  PetscMPIInt rank;
  int         buf[2] = {0, 0};

  PetscFunctionBegin;
  PetscCallMPI(MPI_Comm_rank(comm, &rank));
  if (!rank) {
    H5E_auto2_t func;
    void       *data;
    hid_t       fid;
    (void)H5Eget_auto2(H5E_DEFAULT, &func, &data);
    (void)H5Eset_auto2(H5E_DEFAULT, NULL, NULL);
    if (H5Fis_hdf5(file) > 0 && (fid = H5Fopen(file, H5F_ACC_RDONLY, H5P_DEFAULT)) >= 0) {
      if (H5Aexists(fid, name) > 0) {
        hid_t a = H5Aopen(fid, name, H5P_DEFAULT);
        int   v;
        if (a >= 0 && H5Aread(a, H5T_NATIVE_INT, &v) >= 0) {
          buf[0] = 1;
          buf[1] = v;
        }
        if (a >= 0) (void)H5Aclose(a);
      }
      (void)H5Fclose(fid);
    }
    (void)H5Eset_auto2(H5E_DEFAULT, func, data);
  }
  PetscCallMPI(MPI_Bcast(buf, 2, MPI_INT, 0, comm));
  *has = (PetscBool)buf[0];
  *val = buf[1];
  PetscFunctionReturn(0);
}

/* PICFileSameDirectory - whether the targets a and b are in the same directory, or (space)
   on the same file system. Not collective (call on every rank with the same arguments). */
PetscBool PICFileSameDirectory(const char a[], const char b[], PetscBool space)
{
  char        da[PETSC_MAX_PATH_LEN], db[PETSC_MAX_PATH_LEN];
  struct stat sa, sb;

  DirName(a, da, sizeof(da));
  DirName(b, db, sizeof(db));
  if (stat(da, &sa) || stat(db, &sb)) return PETSC_FALSE;
  if (space) return (PetscBool)(sa.st_dev == sb.st_dev);
  return (PetscBool)(sa.st_dev == sb.st_dev && sa.st_ino == sb.st_ino);
}
