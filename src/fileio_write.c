/* Opening, closing and failing a safe write (see fileio.c) */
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
  PICFileCaptureEnd(p);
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
  PetscCall(PetscPushErrorHandler(PICFileQuietErrorHandler, f));
  p->pushed = PETSC_TRUE;
  if (H5Eget_auto2(H5E_DEFAULT, &p->oldfunc, &p->olddata) >= 0 && H5Eset_auto2(H5E_DEFAULT, PICFileH5AutoCB, &p->rec) >= 0) p->h5set = PETSC_TRUE;
  PICFileCaptureBegin(p);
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
  PICFileDiagnoseLocal(f, Priv(f));
  if (f->tmp[0] && truncate(f->tmp, 0)) { /* gone already */
  }
}

/* removes the temporary (every rank: ENOENT is fine) and forgets it */
static void TempRemove(PICFile *f)
{
  if (f->tmp[0]) (void)unlink(f->tmp);
  PICFileTempForget(f->slot);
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
  MPI_Comm       comm                        = PetscObjectComm((PetscObject)pic);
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
    PICFileCheckTarget(opt, file, f->target, sizeof(f->target), &existed, msg, sizeof(msg));
    f->existed = existed;
    if (msg[0]) cause = CAUSE_KIND;
    if (!cause && f->bytes > 0) {
      long long lim = PICFileFileSizeLimit(), avail = pic->test.nospacecheck ? -1 : PICFileFreeSpace(f->target);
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
      int err = PICFileTempCreate(f->target, f->tmp, sizeof(f->tmp));
      if (err) {
        cause = PICFileCauseOfErrno(err) ? PICFileCauseOfErrno(err) : CAUSE_ERRNO;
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
  f->slot = PICFileTempRegister(f->tmp);
  f->ok   = PETSC_TRUE;
  PetscCall(QuietBegin(f));
  ierr = PetscViewerHDF5Open(comm, f->tmp, FILE_MODE_WRITE, &f->viewer);
  if (ierr) f->openfailed = PETSC_TRUE; /* the viewer, if one was made, stays for the clean-up */
  if (!f->openfailed && f->bytes > 0 && !pic->test.nospacecheck) {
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
      if (res[0] && !PICFileCauseOfErrno(res[0])) res[0] = 0; /* not supported here: no reservation */
    }
    PetscCallMPI(MPI_Bcast(res, 2, MPI_INT, 0, f->comm));
    f->reserved = (PetscBool)res[1];
    if (res[0]) {
      f->openfailed = PETSC_TRUE;
      f->cause      = PICFileCauseOfErrno(res[0]);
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
  PetscCall(PICFileShareCause(f));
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
  PetscCall(PICFileAgree(f, local, &global, &timedout));
  if (global) {
    PetscCall(Failed(f, (PetscBool)local, timedout));
    goto done;
  }
  PetscCall(QuietBegin(f));
  ierr2 = CloseFile(f, &local);
  PetscCall(QuietEnd(f));
  PetscCall(ierr2);
  PetscCall(PICFileAgree(f, local, &global, &timedout));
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
      PICFileDirName(f->target, dir, sizeof(dir));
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
    (void)snprintf(f->why, sizeof(f->why), "%s '%.1024s' became %s during the write: it was not replaced", f->opt ? f->opt : "the file", f->file, PICFileKindName((mode_t)-err));
    f->ok = PETSC_FALSE;
    TempRemove(f);
  } else if (err) {
    f->cause = PICFileCauseOfErrno(err) ? PICFileCauseOfErrno(err) : CAUSE_ERRNO;
    (void)snprintf(f->why, sizeof(f->why), "%s", f->cause == CAUSE_NOSPC ? "no space left on device" : (f->cause == CAUSE_FBIG ? "file too large" : (f->cause == CAUSE_QUOTA ? "disk quota exceeded" : strerror(err))));
    f->ok = PETSC_FALSE;
    TempRemove(f);
  } else {
    PICFileTempForget(f->slot);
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

  PICFileDirName(a, da, sizeof(da));
  PICFileDirName(b, db, sizeof(db));
  if (stat(da, &sa) || stat(db, &sb)) return PETSC_FALSE;
  if (space) return (PetscBool)(sa.st_dev == sb.st_dev);
  return (PetscBool)(sa.st_dev == sb.st_dev && sa.st_ino == sb.st_ino);
}
