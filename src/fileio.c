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

int PICFileTempRegister(const char path[])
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

void PICFileTempForget(int slot)
{
  if (slot >= 0 && slot < PIC_MAX_TEMPS) PICTempUsed[slot] = 0;
}

/* ---------------------------------------------------------------------------------------- */
/* targets                                                                                   */

const char *PICFileKindName(mode_t m)
{
  if (S_ISCHR(m)) return "a character device";
  if (S_ISBLK(m)) return "a block device";
  if (S_ISFIFO(m)) return "a FIFO (named pipe)";
  if (S_ISSOCK(m)) return "a socket";
  if (S_ISDIR(m)) return "a directory";
  return "not a regular file";
}

void PICFileDirName(const char path[], char dir[], size_t len)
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
      link[n] = 0;
      *islink = PETSC_TRUE;
      if (link[0] == '/' || !strchr(cur, '/')) (void)snprintf(cur, sizeof(cur), "%s", link);
      else {
        PICFileDirName(cur, dir, sizeof(dir));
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
  PICFileDirName(target, dir, sizeof(dir));
  if (strlen(base) > 200) base = "picgas";
  if (snprintf(tmp, len, "%s/%s.XXXXXX.tmp", dir, base) >= (int)len) return ENAMETOOLONG;
  return 0;
}

/* creates a unique temporary beside target with the mode of a new file (0666 less the umask) */
int PICFileTempCreate(const char target[], char tmp[], size_t len)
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
void PICFileCheckTarget(const char opt[], const char file[], char target[], size_t len, PetscBool *existed, char msg[], size_t mlen)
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
    if (islink) (void)snprintf(msg, mlen, "%s '%s' is a symbolic link to '%s', %s, not a regular file%s", opt ? opt : "the file", file, target, PICFileKindName(mode), hint);
    else (void)snprintf(msg, mlen, "%s '%s' is %s, not a regular file%s", opt ? opt : "the file", file, PICFileKindName(mode), hint);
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
    PICFileCheckTarget(opt, file, tgt, sizeof(tgt), &existed, msg, sizeof(msg));
    if (!msg[0]) {
      char tmp[PETSC_MAX_PATH_LEN];
      int  err = PICFileTempCreate(tgt, tmp, sizeof(tmp));
      /* a symbolic link: the file it points to is the one written, name it */
      if (err && strcmp(tgt, file)) (void)snprintf(msg, sizeof(msg), "cannot write %s '%s' (a symbolic link to '%s'): %s", opt, file, tgt, strerror(err));
      else if (err) (void)snprintf(msg, sizeof(msg), "cannot write %s '%s': %s", opt, file, strerror(err));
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
/* input files                                                                               */

/*
   PICFileOpenInput - opens the input file (named by option opt) for reading without waiting:
   O_NONBLOCK, so that a FIFO does not block the open, then fstat(): anything but a regular file
   (a FIFO, a device such as /dev/zero, a socket, a directory) is refused, and so is a file of
   more than maxbytes bytes (0: no limit). Returns 0 and *fp (blocking again), an errno of the
   open (*fp NULL, msg empty: the caller words it), or -1 with the whole message in msg
   ("-pic_grid_faces 'ff' is a FIFO (named pipe), not a regular file: give ALLOWED"). Not
   collective.
*/
int PICFileOpenInput(const char opt[], const char file[], long long maxbytes, const char allowed[], FILE **fp, char msg[], size_t mlen)
{
  struct stat st;
  int         fd, fl;

  *fp    = NULL;
  msg[0] = 0;
  fd     = open(file, O_RDONLY | O_NONBLOCK | O_NOCTTY | O_CLOEXEC);
  if (fd < 0) return errno ? errno : EIO;
  if (fstat(fd, &st)) {
    int e = errno ? errno : EIO;
    (void)close(fd);
    return e;
  }
  if (!S_ISREG(st.st_mode)) {
    (void)close(fd);
    (void)snprintf(msg, mlen, "%s '%s' is %s, not a regular file: give %s", opt, file, PICFileKindName(st.st_mode), allowed);
    return -1;
  }
  if (maxbytes > 0 && (long long)st.st_size > maxbytes) {
    (void)close(fd);
    (void)snprintf(msg, mlen, "%s '%s' is %.1f MiB: at most %.0f MiB (is it the right file?); give %s", opt, file, (double)st.st_size / 1048576.0, (double)maxbytes / 1048576.0, allowed);
    return -1;
  }
  if ((fl = fcntl(fd, F_GETFL)) != -1) (void)fcntl(fd, F_SETFL, fl & ~O_NONBLOCK);
  if (!(*fp = fdopen(fd, "r"))) {
    int e = errno ? errno : EIO;
    (void)close(fd);
    return e;
  }
  return 0;
}

/* a file that a run writes (an output, a checkpoint, a monitor's file), by the option naming it */
typedef struct {
  const char *opt;
  char        file[PETSC_MAX_PATH_LEN];
} PICNamedFile;

/* the file of a viewer option's value "TYPE:FILE[:FORMAT[:MODE]]" with a TYPE that writes a
   file (ascii, binary, hdf5, vtk), or "" */
static void ViewerFile(const char value[], char file[], size_t len)
{
  const char *types[] = {"ascii:", "binary:", "hdf5:", "vtk:"};
  file[0]             = 0;
  for (int i = 0; i < 4; i++) {
    size_t n = strlen(types[i]);
    if (!strncmp(value, types[i], n)) {
      const char *f = value + n, *end = strchr(f, ':');
      size_t      k = end ? (size_t)(end - f) : strlen(f);
      if (k < len) {
        memcpy(file, f, k);
        file[k] = 0;
      }
      return;
    }
  }
}

/* the options of viewers that a run may open on a file, "TYPE:FILE[:FORMAT]" */
static const char *const ViewerOptions[] = {"-pic_monitor_totals", "-pic_monitor_extrema", "-pic_ts_monitor", "-pic_ts_adapt_monitor", "-pic_view", "-pic_ts_view"};

/*
   PICFileCheckViewerOptions - before any viewer of the options is opened (PETSc opens
   -pic_ts_monitor's in TSSetFromOptions()): the file of a viewer option must not be a FIFO
   (opening it for writing waits for a reader, for ever if there is none, and a signal cannot
   end that wait, as the handlers only set a flag), a block device, a directory or a socket. A
   character device (/dev/null, a terminal) and the standard output or error as a path
   (/dev/stdout in a pipeline) are fine. Collective.
*/
PetscErrorCode PICFileCheckViewerOptions(PIC pic)
{
  MPI_Comm    comm = PetscObjectComm((PetscObject)pic);
  PetscMPIInt rank;
  char        msg[3 * PETSC_MAX_PATH_LEN] = "";
  const char *pre;

  PetscFunctionBegin;
  PetscCallMPI(MPI_Comm_rank(comm, &rank));
  PetscCall(PetscObjectGetOptionsPrefix((PetscObject)pic, &pre));
  for (size_t v = 0; !rank && v < sizeof(ViewerOptions) / sizeof(ViewerOptions[0]) && !msg[0]; v++) {
    char        value[PETSC_MAX_PATH_LEN + 64] = "", file[PETSC_MAX_PATH_LEN];
    PetscBool   set;
    struct stat st;
    PetscCall(PetscOptionsGetString(((PetscObject)pic)->options, pre, ViewerOptions[v], value, sizeof(value), &set));
    if (!set) continue;
    ViewerFile(value, file, sizeof(file));
    if (!file[0] || stat(file, &st)) continue; /* no file, or a new one */
    if (S_ISFIFO(st.st_mode)) {
      /* the standard output or error (/dev/stdout in a pipeline) is open already; another FIFO
         would make the open wait for a reader (probing it with a non-blocking open would end
         the input of a reader there is) */
      struct stat so;
      PetscBool   std = PETSC_FALSE;
      for (int fd = 1; fd <= 2; fd++)
        if (!fstat(fd, &so) && so.st_dev == st.st_dev && so.st_ino == st.st_ino) std = PETSC_TRUE;
      if (!std) (void)snprintf(msg, sizeof(msg), "%s '%s' is a FIFO (named pipe): opening it would wait for a reader; give a regular file, or no file for the standard output", ViewerOptions[v], file);
    } else if (S_ISBLK(st.st_mode) || S_ISDIR(st.st_mode) || S_ISSOCK(st.st_mode)) {
      (void)snprintf(msg, sizeof(msg), "%s '%s' is %s: give a file name (or no file: the viewer writes to the standard output)", ViewerOptions[v], file, PICFileKindName(st.st_mode));
    }
  }
  PetscCallMPI(MPI_Bcast(msg, sizeof(msg), MPI_CHAR, 0, comm));
  PetscCheck(!msg[0], comm, PETSC_ERR_FILE_OPEN, "%s", msg);
  PetscFunctionReturn(0);
}

#define PIC_MAX_WRITTEN 10 /* the output, the checkpoint, the series, the history's CSV file, six viewers */

/* the files the run writes, by the options naming them (rank 0): the output, the checkpoint
   file (when asked for), the time series, the history's CSV file and the viewers' files */
static PetscErrorCode WrittenFiles(PIC pic, PICNamedFile out[PIC_MAX_WRITTEN], int *nout)
{
  const char *pre, *f;
  int         n = 0;

  PetscFunctionBegin;
  PetscCall(PetscObjectGetOptionsPrefix((PetscObject)pic, &pre));
  if (pic->output[0]) {
    out[n].opt = "-pic_output";
    PetscCall(PetscStrncpy(out[n++].file, pic->output, sizeof(out[0].file)));
  }
  if (pic->ck.requested && pic->ck.file[0]) {
    out[n].opt = "-pic_checkpoint_file";
    PetscCall(PetscStrncpy(out[n++].file, pic->ck.file, sizeof(out[0].file)));
  }
  if ((f = PICSeriesFile(pic)) && f[0]) {
    out[n].opt = "-pic_output_series";
    PetscCall(PetscStrncpy(out[n++].file, f, sizeof(out[0].file)));
  }
  if ((f = PICHistoryCSVFile(pic)) && f[0]) {
    out[n].opt = "-pic_history_csv";
    PetscCall(PetscStrncpy(out[n++].file, f, sizeof(out[0].file)));
  }
  for (size_t v = 0; v < sizeof(ViewerOptions) / sizeof(ViewerOptions[0]) && n < PIC_MAX_WRITTEN; v++) {
    char      value[PETSC_MAX_PATH_LEN + 64] = "";
    PetscBool set;
    PetscCall(PetscOptionsGetString(((PetscObject)pic)->options, pre, ViewerOptions[v], value, sizeof(value), &set));
    if (!set) continue;
    ViewerFile(value, out[n].file, sizeof(out[0].file));
    if (out[n].file[0]) out[n++].opt = ViewerOptions[v];
  }
  *nout = n;
  PetscFunctionReturn(0);
}

/*
   At set-up: no two of the files a run writes are the same file, as one would replace the other
   without a word: the files of WrittenFiles(), each by the name given or the file it leads to
   (symbolic links followed, the same name in the same directory); two monitors too, as each
   opens the file on its own and they overwrite each other's lines. Refused in one line naming
   both options. Collective.
*/
static PetscErrorCode CheckOutputsDistinct(PIC pic)
{
  MPI_Comm     comm = PetscObjectComm((PetscObject)pic);
  PetscMPIInt  rank;
  char         msg[3 * PETSC_MAX_PATH_LEN] = "";
  PICNamedFile out[PIC_MAX_WRITTEN];
  char         tgt[PIC_MAX_WRITTEN][PETSC_MAX_PATH_LEN];
  int          nout = 0;

  PetscFunctionBegin;
  PetscCallMPI(MPI_Comm_rank(comm, &rank));
  if (rank) goto agree;
  PetscCall(WrittenFiles(pic, out, &nout));
  for (int o = 0; o < nout; o++) {
    PetscBool existed;
    char      m[8];
    PICFileCheckTarget(NULL, out[o].file, tgt[o], sizeof(tgt[o]), &existed, m, sizeof(m));
    if (m[0]) tgt[o][0] = 0; /* unresolvable or not a regular file: the file's own check says so */
  }
  for (int o = 0; o < nout && !msg[0]; o++)
    for (int q = o + 1; q < nout && !msg[0]; q++) {
      struct stat     so, sq;
      const PetscBool samename = (PetscBool)!strcmp(out[o].file, out[q].file); /* even where its directory is missing */
      if (!samename && (!tgt[o][0] || !tgt[q][0] || strcmp(BaseName(tgt[o]), BaseName(tgt[q])) || !PICFileSameDirectory(tgt[o], tgt[q], PETSC_FALSE))) continue;
      if (!stat(out[o].file, &so) && S_ISCHR(so.st_mode) && !stat(out[q].file, &sq) && S_ISCHR(sq.st_mode)) continue; /* /dev/null twice */
      (void)snprintf(msg, sizeof(msg), "%s '%s' is also the %s file%s%s%s: one would replace the other; give them different names", out[q].opt, out[q].file, out[o].opt, strcmp(out[o].file, out[q].file) ? " '" : "", strcmp(out[o].file, out[q].file) ? out[o].file : "",
                     strcmp(out[o].file, out[q].file) ? "' (the same file through a symbolic link or another path)" : "");
    }
agree:
  PetscCallMPI(MPI_Bcast(msg, sizeof(msg), MPI_CHAR, 0, comm));
  PetscCheck(!msg[0], comm, PETSC_ERR_ARG_INCOMP, "%s", msg);
  PetscFunctionReturn(0);
}

/*
   At set-up: no file that the run writes is one that it reads. The files of WrittenFiles() (the
   output, the checkpoint file, the series, the history's CSV file, the viewers' files) are compared,
   by device and inode of the files their names lead to (symbolic links followed), with the
   reference, the face table and the restart file (a checkpoint file that is the restart file is
   allowed: a run continues its own checkpoint). Refused in one line naming both options and the
   file. Collective.
*/
static PetscErrorCode CheckInputsNotWritten(PIC pic)
{
  MPI_Comm     comm = PetscObjectComm((PetscObject)pic);
  PetscMPIInt  rank;
  char         msg[4 * PETSC_MAX_PATH_LEN] = "";
  PICNamedFile out[PIC_MAX_WRITTEN], in[3];
  int          nout = 0, nin = 0;

  PetscFunctionBegin;
  PetscCallMPI(MPI_Comm_rank(comm, &rank));
  if (rank) goto agree;
  PetscCall(WrittenFiles(pic, out, &nout));
  if (pic->reference[0] && strcmp(pic->reference, "exact") && strcmp(pic->reference, "none")) {
    in[nin].opt = "-pic_reference";
    PetscCall(PetscStrncpy(in[nin++].file, pic->reference, sizeof(in[0].file)));
  }
  if (pic->grid.file[0]) {
    in[nin].opt = "-pic_grid_faces";
    PetscCall(PetscStrncpy(in[nin++].file, pic->grid.file, sizeof(in[0].file)));
  }
  if (pic->rs.file[0]) {
    in[nin].opt = "-pic_restart";
    PetscCall(PetscStrncpy(in[nin++].file, pic->rs.file, sizeof(in[0].file)));
  }
  for (int o = 0; o < nout && !msg[0]; o++) {
    struct stat so;
    if (stat(out[o].file, &so)) continue; /* not there (yet): nothing read is replaced */
    for (int i = 0; i < nin && !msg[0]; i++) {
      struct stat si;
      if (!strcmp(in[i].opt, "-pic_restart") && !strcmp(out[o].opt, "-pic_checkpoint_file")) continue;
      if (stat(in[i].file, &si) || si.st_dev != so.st_dev || si.st_ino != so.st_ino) continue;
      (void)snprintf(msg, sizeof(msg), "%s '%s' is also the %s file%s%s%s: a run never writes over a file it reads; give %s another name", out[o].opt, out[o].file, in[i].opt, strcmp(in[i].file, out[o].file) ? " '" : "", strcmp(in[i].file, out[o].file) ? in[i].file : "",
                     strcmp(in[i].file, out[o].file) ? "' (the same file through a symbolic link or another path)" : "", out[o].opt);
    }
  }
agree:
  PetscCallMPI(MPI_Bcast(msg, sizeof(msg), MPI_CHAR, 0, comm));
  PetscCheck(!msg[0], comm, PETSC_ERR_ARG_INCOMP, "%s", msg);
  PetscFunctionReturn(0);
}

/*@C
   PICGetOutputFile - the HDF5 file written at the end of PICSolve() (-pic_output), "" for none

   Not Collective

   Level: beginner
@*/
PetscErrorCode PICGetOutputFile(PIC pic, const char *file[])
{
  PetscFunctionBegin;
  PetscValidHeaderSpecific(pic, PIC_CLASSID, 1);
  *file = pic->output;
  PetscFunctionReturn(0);
}

/*@C
   PICGetCheckpointFile - the checkpoint file (-pic_checkpoint_file), and whether checkpoints
   were asked for (a -pic_checkpoint_* option; requested may be NULL). Without them, after
   PICSetUp(), the file of a checkpoint on a signal is picgas-checkpoint-RUNID.h5.

   Not Collective

   Level: intermediate
@*/
PetscErrorCode PICGetCheckpointFile(PIC pic, const char *file[], PetscBool *requested)
{
  PetscFunctionBegin;
  PetscValidHeaderSpecific(pic, PIC_CLASSID, 1);
  *file = pic->ck.file;
  if (requested) *requested = pic->ck.requested;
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
   reads the hidden -pic_test_no_space_check. Before PICSetUp() is done, also: no file the run
   writes is one it reads (CheckInputsNotWritten()), and without a -pic_checkpoint_* option the
   checkpoint that a signal makes is picgas-checkpoint-RUNID.h5, a name of this run's own, so
   that it never replaces another run's checkpoint. Collective.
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
    PetscCall(PetscOptionsGetBool(((PetscObject)pic)->options, pre, "-pic_test_no_space_check", &pic->test.nospacecheck, NULL));
  }
  if (!pic->setupcalled) {
    PetscCall(CheckInputsNotWritten(pic));
    PetscCall(CheckOutputsDistinct(pic));
  }
  if (pic->runid[0]) goto ckname;
  PetscCallMPI(MPI_Comm_rank(comm, &rank));
  if (!rank) {
    uint64_t        r  = 0, z;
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
ckname:
  if (!pic->ck.requested && !pic->setupcalled) PetscCall(PetscSNPrintf(pic->ck.file, sizeof(pic->ck.file), "picgas-checkpoint-%s.h5", pic->runid));
  PetscFunctionReturn(0);
}
