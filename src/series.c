/*
   The time series of a run (-pic_output_series FILE): the grid fields and the particles at chosen
   steps, written into one HDF5 file as the run goes, in the openPMD standard's layout (version
   1.1.0, group-based iterations; docs/output.md), with an XDMF file beside it (FILE with .xdmf)
   so that ParaView and VisIt open the fields and the particles over time.

     /                              openPMD 1.1.0, basePath /data/%T/, meshesPath meshes/,
                                    particlesPath particles/, software picgas, picgas_status
                                    (running until the run ends, then complete, failed: ... or
                                    interrupted ...), picgas_units
     /data/<step>/                  time, dt, timeUnitSI; one group per iteration, named by step
     /data/<step>/meshes/rho u p e  the cell values (cell centres: position 0.5), with the
                                    record attributes (geometry cartesian, gridSpacing the mean
                                    cell width, gridGlobalOffset xmin, unitDimension, ...)
     /data/<step>/particles/gas/    position/x, positionOffset/x (constant 0), mass, velocity/x,
                                    internal_energy, density (individual densities only), id
                                    (uint64, with -pic_particle_ids)
     /data/<step>/particles/gas/particlePatches/  one patch per rank, in rank order: numParticles,
                                    numParticlesOffset (uint64), offset/x, extent/x (the rank's
                                    cells [xf[xs], xf[xs + xm]), widened by an ulp where a
                                    particle would lie outside)
     /data/<step>/picgas/faces      the cells+1 face positions (exact also on non-uniform grids)

   An iteration is written complete and the file flushed before the run goes on, so that what a
   stopped or killed run leaves is readable up to its last iteration; picgas_status says whether
   the run ended. A restart (-pic_restart) with the same series file continues it: iterations
   past the checkpoint's step are dropped first.

   The datasets go through PETSc's HDF5 viewer (VecView, collective); the attributes openPMD needs
   as arrays or as fixed types (unitDimension, axisLabels, openPMDextension as uint32) are written
   with HDF5 itself on the viewer's file (PetscViewerHDF5GetFileId()), since PETSc's attribute
   writer has scalars only. Attribute writes are collective in parallel HDF5: every rank makes the
   same calls with the same values.
*/
#include "picimpl.h"
#include <petscviewerhdf5.h>
#include <stdint.h>
#include <strings.h>
#include <time.h>

#define PIC_SERIES_MAX_TIMES 4096

struct _n_PICSeries {
  PetscViewer v;
  char        file[PETSC_MAX_PATH_LEN], xdmf[PETSC_MAX_PATH_LEN];
  PetscInt    interval;                    /* every this many steps (0: not by steps) */
  PetscReal   times[PIC_SERIES_MAX_TIMES]; /* the first step at or after each (increasing) */
  PetscInt    ntimes, nexttime;
  PetscInt    last;             /* the step of the last iteration written (-1: none) */
  PetscInt    nit, maxit, *its; /* the iterations in the file, for the XDMF file */
  PetscReal  *itt;
  PetscInt   *itn;            /* their particle counts */
  PetscBool  *itid;           /* their particles have ids (-pic_particle_ids) */
  PetscBool   ended, writing; /* writing: an iteration is being written (still set: its write failed) */
  PetscBool   exact;          /* -pic_output_exact_times: steps shortened to land on the times */
  PetscReal   landing;        /* the time the step being taken was shortened to end on (-1: none) */
};

/* -- HDF5 attributes (collective: the same call on every rank) -- */
#define PIC_H5CHECK(call, what) PetscCheck((call) >= 0, PETSC_COMM_SELF, PETSC_ERR_FILE_WRITE, "HDF5 could not write %s", what)

/* replaces attribute name of the object obj with data of type t in space s */
static PetscErrorCode AttrWrite(hid_t obj, const char name[], hid_t t, hid_t s, const void *data)
{
  hid_t a;

  PetscFunctionBegin;
  if (H5Aexists(obj, name) > 0) PIC_H5CHECK(H5Adelete(obj, name), name);
  a = H5Acreate2(obj, name, t, s, H5P_DEFAULT, H5P_DEFAULT);
  PIC_H5CHECK(a, name);
  PIC_H5CHECK(H5Awrite(a, t, data), name);
  PIC_H5CHECK(H5Aclose(a), name);
  PetscFunctionReturn(0);
}

/* a fixed-length string (openPMD's readers expect fixed-length ASCII) */
static PetscErrorCode AttrString(hid_t obj, const char name[], const char value[])
{
  hid_t  t, s;
  size_t n = strlen(value);

  PetscFunctionBegin;
  t = H5Tcopy(H5T_C_S1);
  PIC_H5CHECK(H5Tset_size(t, n ? n : 1), name);
  PIC_H5CHECK(H5Tset_strpad(t, H5T_STR_NULLPAD), name);
  s = H5Screate(H5S_SCALAR);
  PetscCall(AttrWrite(obj, name, t, s, n ? value : ""));
  H5Sclose(s);
  H5Tclose(t);
  PetscFunctionReturn(0);
}

/* n doubles (n = 0: a scalar) */
static PetscErrorCode AttrDoubles(hid_t obj, const char name[], PetscInt n, const double v[])
{
  hsize_t d = (hsize_t)n;
  hid_t   s = n ? H5Screate_simple(1, &d, NULL) : H5Screate(H5S_SCALAR);

  PetscFunctionBegin;
  PetscCall(AttrWrite(obj, name, H5T_NATIVE_DOUBLE, s, v));
  H5Sclose(s);
  PetscFunctionReturn(0);
}

static PetscErrorCode AttrDouble(hid_t obj, const char name[], double v)
{
  PetscFunctionBegin;
  PetscCall(AttrDoubles(obj, name, 0, &v));
  PetscFunctionReturn(0);
}

/* the record attributes of openPMD: unitDimension (powers of L, M, T, I, theta, N, J) and
   timeOffset */
static PetscErrorCode AttrRecord(hid_t obj, const double dim[7])
{
  PetscFunctionBegin;
  PetscCall(AttrDoubles(obj, "unitDimension", 7, dim));
  PetscCall(AttrDouble(obj, "timeOffset", 0.0));
  PetscFunctionReturn(0);
}

/* opens the object at path of the viewer's file */
static PetscErrorCode ObjOpen(PetscViewer v, const char path[], hid_t *obj)
{
  hid_t f;

  PetscFunctionBegin;
  PetscCall(PetscViewerHDF5GetFileId(v, &f));
  *obj = H5Oopen(f, path, H5P_DEFAULT);
  PetscCheck(*obj >= 0, PETSC_COMM_SELF, PETSC_ERR_FILE_WRITE, "HDF5 could not open %s", path);
  PetscFunctionReturn(0);
}

/* unit dimensions (L, M, T, I, theta, N, J) of what the series holds, for a slab of unit cross
   section (the particle mass is a mass per area) */
static const double DimDensity[7] = {-3, 1, 0, 0, 0, 0, 0}, DimVelocity[7] = {1, 0, -1, 0, 0, 0, 0}, DimPressure[7] = {-1, 1, -2, 0, 0, 0, 0}, DimEnergy[7] = {2, 0, -2, 0, 0, 0, 0}, DimLength[7] = {1, 0, 0, 0, 0, 0, 0}, DimAreaMass[7] = {-2, 1, 0, 0, 0, 0, 0}, DimNone[7] = {0, 0, 0, 0, 0, 0, 0};

/* -- the iterations -- */

/* the root attributes of the series (status: picgas_status) */
static PetscErrorCode SeriesRootAttributes(PIC pic, PICSeries s, const char status[])
{
  hid_t        root;
  unsigned int ext      = 0;
  char         date[64] = "";
  time_t       now      = time(NULL);
  struct tm    tmv;
  const char  *version = NULL;

  PetscFunctionBegin;
  PetscCall(ObjOpen(s->v, "/", &root));
  PetscCall(AttrString(root, "openPMD", "1.1.0"));
  {
    hid_t sp = H5Screate(H5S_SCALAR);
    PetscCall(AttrWrite(root, "openPMDextension", H5T_NATIVE_UINT32, sp, &ext));
    H5Sclose(sp);
  }
  PetscCall(AttrString(root, "basePath", "/data/%T/"));
  PetscCall(AttrString(root, "meshesPath", "meshes/"));
  if (pic->sw) PetscCall(AttrString(root, "particlesPath", "particles/")); /* a scheme without particles (lagrange): no particlesPath */
  PetscCall(AttrString(root, "iterationEncoding", "groupBased"));
  PetscCall(AttrString(root, "iterationFormat", "/data/%T/"));
  PetscCall(AttrString(root, "software", "picgas"));
  PetscCall(PICGetVersion(&version));
  PetscCall(AttrString(root, "softwareVersion", version));
  PetscCall(AttrString(root, "author", "picgas"));
  if (localtime_r(&now, &tmv)) (void)strftime(date, sizeof(date), "%Y-%m-%d %H:%M:%S %z", &tmv);
  PetscCall(AttrString(root, "date", date));
  PetscCall(AttrString(root, "picgas_units", PIC_UNITS_NOTE));
  PetscCall(AttrString(root, "picgas_scene", pic->scene.name));
  PetscCall(AttrString(root, "picgas_scheme", pic->scheme.name));
  PetscCall(AttrString(root, "picgas_status", status));
  PIC_H5CHECK(H5Oclose(root), "/");
  PetscFunctionReturn(0);
}

/* the mesh record attributes of the dataset at path (a scalar mesh: record and component) */
static PetscErrorCode MeshAttributes(PIC pic, PetscViewer v, const char path[], const double dim[7])
{
  hid_t        obj = -1, t, sp;
  hsize_t      one = 1;
  const double h = (pic->xmax - pic->xmin) / pic->cells, x0 = pic->xmin, pos = 0.5;
  const char   label[] = "x";

  PetscFunctionBegin;
  PetscCall(ObjOpen(v, path, &obj));
  PetscCall(AttrString(obj, "geometry", "cartesian"));
  PetscCall(AttrString(obj, "dataOrder", "C"));
  t = H5Tcopy(H5T_C_S1);
  PIC_H5CHECK(H5Tset_size(t, 1), "axisLabels");
  sp = H5Screate_simple(1, &one, NULL);
  PetscCall(AttrWrite(obj, "axisLabels", t, sp, label));
  H5Sclose(sp);
  H5Tclose(t);
  PetscCall(AttrDoubles(obj, "gridSpacing", 1, &h));
  PetscCall(AttrDoubles(obj, "gridGlobalOffset", 1, &x0));
  PetscCall(AttrDouble(obj, "gridUnitSI", 1.0));
  PetscCall(AttrRecord(obj, dim));
  PetscCall(AttrDoubles(obj, "position", 1, &pos));
  PetscCall(AttrDouble(obj, "unitSI", 1.0));
  PIC_H5CHECK(H5Oclose(obj), path);
  PetscFunctionReturn(0);
}

/* a record's attributes on the object at path; component: unitSI on it too (a scalar record) */
static PetscErrorCode RecordAttributes(PetscViewer v, const char path[], const double dim[7], PetscBool component)
{
  hid_t obj = -1;

  PetscFunctionBegin;
  PetscCall(ObjOpen(v, path, &obj));
  PetscCall(AttrRecord(obj, dim));
  if (component) PetscCall(AttrDouble(obj, "unitSI", 1.0));
  PIC_H5CHECK(H5Oclose(obj), path);
  PetscFunctionReturn(0);
}

static PetscErrorCode ComponentAttributes(PetscViewer v, const char path[])
{
  hid_t obj = -1;

  PetscFunctionBegin;
  PetscCall(ObjOpen(v, path, &obj));
  PetscCall(AttrDouble(obj, "unitSI", 1.0));
  PIC_H5CHECK(H5Oclose(obj), path);
  PetscFunctionReturn(0);
}

/* a swarm field as the dataset name of the current group */
static PetscErrorCode ViewSwarmField(PIC pic, PetscViewer v, const char field[], const char name[])
{
  Vec            f;
  PetscErrorCode ierr;

  PetscFunctionBegin;
  PetscCall(DMSwarmCreateGlobalVectorFromField(pic->sw, field, &f));
  PetscCall(PetscObjectSetName((PetscObject)f, name));
  ierr = VecViewNative(f, v); /* a 1D dataset (a swarm Vec viewed plainly asks for a time step) */
  PetscCall(DMSwarmDestroyGlobalVectorFromField(pic->sw, field, &f));
  PetscCall(ierr);
  PetscFunctionReturn(0);
}

/* The particle patches of the iteration (openPMD 1.1.0, "particlePatches"): one per rank, in
   rank order as the particles are written, each the rank's cells. The patch must hold its
   particles, offset <= x < offset + extent; a particle is in the cell whose faces hold it, but
   the uniform grid locates by a multiply, so the bounds are widened to the particles' where
   round-off puts one outside. Collective. */
static PetscErrorCode WriteParticlePatches(PIC pic, PetscViewer v, const char g[])
{
  char        p[PETSC_MAX_PATH_LEN];
  PetscInt    n;
  PetscInt64  loc, off = 0;
  uint64_t    num, numoff;
  PetscReal  *x, lo = PICFace(pic, pic->xs), hi = PICFace(pic, pic->xs + pic->xm), xmax = -PETSC_MAX_REAL, ext;
  PetscMPIInt rank;

  PetscFunctionBegin;
  PetscCallMPI(MPI_Comm_rank(PetscObjectComm((PetscObject)pic), &rank));
  PetscCall(DMSwarmGetLocalSize(pic->sw, &n));
  PetscCall(DMSwarmGetField(pic->sw, DMSwarmPICField_coor, NULL, NULL, (void **)&x));
  for (PetscInt k = 0; k < n; k++) {
    lo   = PetscMin(lo, x[k]);
    xmax = PetscMax(xmax, x[k]);
  }
  PetscCall(DMSwarmRestoreField(pic->sw, DMSwarmPICField_coor, NULL, NULL, (void **)&x));
  /* offset + extent, rounded, at least the right face and beyond every particle */
  ext = PetscMax(hi, xmax) - lo;
  while (lo + ext < hi || lo + ext <= xmax) ext = nextafter(ext, PETSC_MAX_REAL);
  loc = n;
  PetscCallMPI(MPI_Exscan(&loc, &off, 1, MPIU_INT64, MPI_SUM, PetscObjectComm((PetscObject)pic)));
  if (!rank) off = 0; /* MPI_Exscan leaves rank 0's undefined */
  num    = (uint64_t)n;
  numoff = (uint64_t)off;
  PetscCall(PetscSNPrintf(p, sizeof(p), "%s/particlePatches/numParticles", g));
  PetscCall(PICViewerHDF5WriteSlices(v, p, PIC_H5_UINT64, 1, &num));
  PetscCall(RecordAttributes(v, p, DimNone, PETSC_TRUE));
  PetscCall(PetscSNPrintf(p, sizeof(p), "%s/particlePatches/numParticlesOffset", g));
  PetscCall(PICViewerHDF5WriteSlices(v, p, PIC_H5_UINT64, 1, &numoff));
  PetscCall(RecordAttributes(v, p, DimNone, PETSC_TRUE));
  {
    const char *const rec[2] = {"offset", "extent"};
    const double      val[2] = {(double)lo, (double)ext};
    for (PetscInt q = 0; q < 2; q++) {
      PetscCall(PetscSNPrintf(p, sizeof(p), "%s/particlePatches/%s/x", g, rec[q]));
      PetscCall(PICViewerHDF5WriteSlices(v, p, PIC_H5_DOUBLE, 1, &val[q]));
      PetscCall(ComponentAttributes(v, p));
      PetscCall(PetscSNPrintf(p, sizeof(p), "%s/particlePatches/%s", g, rec[q]));
      PetscCall(RecordAttributes(v, p, DimLength, PETSC_FALSE));
    }
  }
  PetscFunctionReturn(0);
}

/* the particles of the iteration at base (/data/<step>/), *np their number */
static PetscErrorCode WriteParticles(PIC pic, PetscViewer v, const char base[], PetscInt *np)
{
  char      g[PETSC_MAX_PATH_LEN], p[PETSC_MAX_PATH_LEN];
  PetscInt  n;
  PetscBool indiv = PICGetParticleMethod(pic)->individual;

  PetscFunctionBegin;
  PetscCall(DMSwarmGetSize(pic->sw, &n));
  *np = n;
  PetscCall(PetscSNPrintf(g, sizeof(g), "%sparticles/gas", base));
  PetscCall(PetscSNPrintf(p, sizeof(p), "%s/position", g));
  PetscCall(PetscViewerHDF5PushGroup(v, p));
  PetscCall(ViewSwarmField(pic, v, DMSwarmPICField_coor, "x"));
  PetscCall(PetscViewerHDF5PopGroup(v));
  PetscCall(PetscSNPrintf(p, sizeof(p), "%s/velocity", g));
  PetscCall(PetscViewerHDF5PushGroup(v, p));
  PetscCall(ViewSwarmField(pic, v, "u", "x"));
  PetscCall(PetscViewerHDF5PopGroup(v));
  PetscCall(PetscViewerHDF5PushGroup(v, g));
  PetscCall(ViewSwarmField(pic, v, "m", "mass"));
  PetscCall(ViewSwarmField(pic, v, "e", "internal_energy"));
  if (indiv) PetscCall(ViewSwarmField(pic, v, "rho", "density"));
  PetscCall(PetscViewerHDF5PopGroup(v));
  if (pic->particleids) {
    /* uint64, as openPMD's id record (a Vec would make doubles of them) */
    PetscCall(PetscSNPrintf(p, sizeof(p), "%s/id", g));
    PetscCall(PICParticlesWriteIds(pic, v, p));
  }
  if (pic->mat.n >= 2) {
    /* several materials: each particle's index (int32), the names in the species' attribute */
    PetscCall(PetscSNPrintf(p, sizeof(p), "%s/material", g));
    PetscCall(PICMaterialsWriteParticles(pic, v, p));
  }
  PetscCall(WriteParticlePatches(pic, v, g));
  /* positionOffset: a constant record (a group with value and shape) */
  PetscCall(PetscSNPrintf(p, sizeof(p), "%s/positionOffset/x", g));
  PetscCall(PetscViewerHDF5WriteGroup(v, p));
  {
    hid_t    obj   = -1, sp;
    hsize_t  one   = 1;
    uint64_t shape = (uint64_t)n;
    PetscCall(ObjOpen(v, p, &obj));
    PetscCall(AttrDouble(obj, "value", 0.0));
    sp = H5Screate_simple(1, &one, NULL);
    PetscCall(AttrWrite(obj, "shape", H5T_NATIVE_UINT64, sp, &shape));
    H5Sclose(sp);
    PetscCall(AttrDouble(obj, "unitSI", 1.0));
    PIC_H5CHECK(H5Oclose(obj), p);
  }
  /* the records' attributes: a record with its component x, or a scalar record (the dataset) */
  {
    static const struct {
      const char   *name;
      const double *dim;
      PetscBool     scalar, has; /* has: written for this scheme (density: individual only) */
    } rec[] = {
      {"position", DimLength, PETSC_FALSE, PETSC_TRUE},
      {"positionOffset", DimLength, PETSC_FALSE, PETSC_TRUE},
      {"velocity", DimVelocity, PETSC_FALSE, PETSC_TRUE},
      {"mass", DimAreaMass, PETSC_TRUE, PETSC_TRUE},
      {"internal_energy", DimEnergy, PETSC_TRUE, PETSC_TRUE},
      {"density", DimDensity, PETSC_TRUE, PETSC_FALSE},
      {"id", DimNone, PETSC_TRUE, PETSC_FALSE},
      {"material", DimNone, PETSC_TRUE, PETSC_FALSE}};
    for (size_t r = 0; r < sizeof(rec) / sizeof(rec[0]); r++) {
      if (!rec[r].has && !(!strcmp(rec[r].name, "id") ? pic->particleids : (!strcmp(rec[r].name, "material") ? pic->mat.n >= 2 : indiv))) continue;
      PetscCall(PetscSNPrintf(p, sizeof(p), "%s/%s", g, rec[r].name));
      PetscCall(RecordAttributes(v, p, rec[r].dim, rec[r].scalar));
      if (rec[r].scalar || !strcmp(rec[r].name, "positionOffset")) continue; /* positionOffset/x has its unitSI */
      PetscCall(PetscSNPrintf(p, sizeof(p), "%s/%s/x", g, rec[r].name));
      PetscCall(ComponentAttributes(v, p));
    }
  }
  PetscFunctionReturn(0);
}

/* the list of the iterations in the file (for the XDMF file): one more, step at time t with np
   particles, with ids or not */
static PetscErrorCode SeriesListIteration(PICSeries s, PetscInt step, PetscReal t, PetscInt np, PetscBool id)
{
  PetscFunctionBegin;
  if (s->nit == s->maxit) {
    s->maxit = PetscMax(16, 2 * s->maxit);
    PetscCall(PetscRealloc(s->maxit * sizeof(PetscInt), &s->its));
    PetscCall(PetscRealloc(s->maxit * sizeof(PetscReal), &s->itt));
    PetscCall(PetscRealloc(s->maxit * sizeof(PetscInt), &s->itn));
    PetscCall(PetscRealloc(s->maxit * sizeof(PetscBool), &s->itid));
  }
  s->its[s->nit]  = step;
  s->itt[s->nit]  = t;
  s->itn[s->nit]  = np;
  s->itid[s->nit] = id;
  s->nit++;
  PetscFunctionReturn(0);
}

/* the iteration of the current step, complete, then the file flushed */
static PetscErrorCode WriteIteration(PIC pic, PICSeries s)
{
  static const char *const names[4] = {"rho", "u", "p", "e"};
  const double            *dims[4]  = {DimDensity, DimVelocity, DimPressure, DimEnergy};
  char                     base[64], path[PETSC_MAX_PATH_LEN];
  PetscReal                t, dt;
  PetscInt                 step, np = 0;
  hid_t                    f, it;

  PetscFunctionBegin;
  PetscCall(PetscLogEventBegin(PIC_Output, pic, 0, 0, 0));
  s->writing = PETSC_TRUE;
  PetscCall(PICUpdateCells(pic));
  PetscCall(PICGetTime(pic, &t, &step));
  PetscCall(TSGetTimeStep(pic->ts, &dt));
  PetscCall(PetscSNPrintf(base, sizeof(base), "/data/%" PetscInt_FMT "/", step));
  PetscCall(PetscSNPrintf(path, sizeof(path), "%smeshes", base));
  PetscCall(PetscViewerHDF5PushGroup(s->v, path));
  for (PetscInt q = 0; q < 4; q++) {
    Vec c;
    PetscCall(PICGetCellField(pic, names[q], &c));
    PetscCall(VecView(c, s->v));
    PetscCall(VecDestroy(&c));
  }
  PetscCall(PetscViewerHDF5PopGroup(s->v));
  for (PetscInt q = 0; q < 4; q++) {
    PetscCall(PetscSNPrintf(path, sizeof(path), "%smeshes/%s", base, names[q]));
    PetscCall(MeshAttributes(pic, s->v, path, dims[q]));
  }
  {
    Vec faces;
    PetscCall(PetscSNPrintf(path, sizeof(path), "%spicgas", base));
    PetscCall(PetscViewerHDF5PushGroup(s->v, path));
    PetscCall(PICGridGetFacesVec(pic, &faces));
    PetscCall(VecView(faces, s->v));
    PetscCall(VecDestroy(&faces));
    PetscCall(PetscViewerHDF5PopGroup(s->v));
  }
  if (pic->sw) PetscCall(WriteParticles(pic, s->v, base, &np));
  PetscCall(ObjOpen(s->v, base, &it));
  PetscCall(AttrDouble(it, "time", (double)t));
  PetscCall(AttrDouble(it, "dt", (double)dt));
  PetscCall(AttrDouble(it, "timeUnitSI", 1.0));
  PIC_H5CHECK(H5Oclose(it), base);
  PetscCall(PetscViewerHDF5GetFileId(s->v, &f));
  PIC_H5CHECK(H5Fflush(f, H5F_SCOPE_GLOBAL), "the series (flush)");
  PetscCall(SeriesListIteration(s, step, t, np, (PetscBool)(pic->sw && pic->particleids)));
  s->last = step;
  PetscCall(PICSeriesWriteXDMF(pic));
  s->writing = PETSC_FALSE;
  PetscCall(PetscLogEventEnd(PIC_Output, pic, 0, 0, 0));
  PetscFunctionReturn(0);
}

/* -- the XDMF file beside the series (rank 0; written whole under a temporary name, renamed) -- */
PetscErrorCode PICSeriesWriteXDMF(PIC pic)
{
  PICSeries   s = pic->series;
  PetscMPIInt rank;
  char        tmp[PETSC_MAX_PATH_LEN + 16];
  const char *h5 = strrchr(s->file, '/') ? strrchr(s->file, '/') + 1 : s->file; /* beside it */
  FILE       *fp;
  PetscInt    N = pic->cells;
  PetscReal   w = (pic->xmax - pic->xmin) / pic->cells; /* the thickness in y and z: a cell width */

  PetscFunctionBegin;
  PetscCallMPI(MPI_Comm_rank(PetscObjectComm((PetscObject)pic), &rank));
  if (rank) PetscFunctionReturn(0);
  PetscCall(PetscSNPrintf(tmp, sizeof(tmp), "%s.tmp", s->xdmf));
  fp = fopen(tmp, "w");
  PetscCheck(fp, PETSC_COMM_SELF, PETSC_ERR_FILE_OPEN, "cannot write the XDMF file %s of -pic_output_series", tmp);
  fprintf(fp, "<?xml version=\"1.0\" ?>\n<!DOCTYPE Xdmf SYSTEM \"Xdmf.dtd\" []>\n<Xdmf Version=\"2.0\">\n <Domain>\n");
  fprintf(fp, "  <Grid Name=\"cells\" GridType=\"Collection\" CollectionType=\"Temporal\">\n");
  for (PetscInt i = 0; i < s->nit; i++) {
    const PetscInt it = s->its[i];
    fprintf(fp, "   <Grid Name=\"cells_%" PetscInt_FMT "\" GridType=\"Uniform\">\n    <Time Value=\"%.17g\"/>\n", it, (double)s->itt[i]);
    fprintf(fp, "    <Topology TopologyType=\"3DRectMesh\" Dimensions=\"2 2 %" PetscInt_FMT "\"/>\n", N + 1); /* one cell thick in y and z, so that the cells are cells */
    fprintf(fp, "    <Geometry GeometryType=\"VXVYVZ\">\n");
    fprintf(fp, "     <DataItem Dimensions=\"%" PetscInt_FMT "\" NumberType=\"Float\" Precision=\"8\" Format=\"HDF\">%s:/data/%" PetscInt_FMT "/picgas/faces</DataItem>\n", N + 1, h5, it);
    fprintf(fp, "     <DataItem Dimensions=\"2\" NumberType=\"Float\" Precision=\"8\" Format=\"XML\">0 %g</DataItem>\n", (double)w);
    fprintf(fp, "     <DataItem Dimensions=\"2\" NumberType=\"Float\" Precision=\"8\" Format=\"XML\">0 %g</DataItem>\n    </Geometry>\n", (double)w);
    for (PetscInt q = 0; q < 4; q++) {
      static const char *const names[4] = {"rho", "u", "p", "e"};
      fprintf(fp, "    <Attribute Name=\"%s\" AttributeType=\"Scalar\" Center=\"Cell\">\n", names[q]);
      fprintf(fp, "     <DataItem Dimensions=\"1 1 %" PetscInt_FMT "\" NumberType=\"Float\" Precision=\"8\" Format=\"HDF\">%s:/data/%" PetscInt_FMT "/meshes/%s</DataItem>\n    </Attribute>\n", N, h5, it, names[q]);
    }
    fprintf(fp, "   </Grid>\n");
  }
  fprintf(fp, "  </Grid>\n");
  if (pic->sw) {
    const PetscBool indiv = PICGetParticleMethod(pic)->individual;
    fprintf(fp, "  <Grid Name=\"particles\" GridType=\"Collection\" CollectionType=\"Temporal\">\n");
    for (PetscInt i = 0; i < s->nit; i++) {
      const PetscInt it = s->its[i], n = s->itn[i];
      fprintf(fp, "   <Grid Name=\"particles_%" PetscInt_FMT "\" GridType=\"Uniform\">\n    <Time Value=\"%.17g\"/>\n", it, (double)s->itt[i]);
      fprintf(fp, "    <Topology TopologyType=\"Polyvertex\" NumberOfElements=\"%" PetscInt_FMT "\"/>\n    <Geometry GeometryType=\"X_Y_Z\">\n", n);
      fprintf(fp, "     <DataItem Dimensions=\"%" PetscInt_FMT "\" NumberType=\"Float\" Precision=\"8\" Format=\"HDF\">%s:/data/%" PetscInt_FMT "/particles/gas/position/x</DataItem>\n", n, h5, it);
      for (int c = 0; c < 2; c++) fprintf(fp, "     <DataItem ItemType=\"Function\" Function=\"0 * $0\" Dimensions=\"%" PetscInt_FMT "\">\n      <DataItem Dimensions=\"%" PetscInt_FMT "\" NumberType=\"Float\" Precision=\"8\" Format=\"HDF\">%s:/data/%" PetscInt_FMT "/particles/gas/position/x</DataItem>\n     </DataItem>\n", n, n, h5, it);
      fprintf(fp, "    </Geometry>\n");
      {
        static const char *const pn[4] = {"velocity/x", "mass", "internal_energy", "density"}, *const an[4] = {"u", "m", "e", "rho"};
        for (int q = 0; q < (indiv ? 4 : 3); q++) fprintf(fp, "    <Attribute Name=\"%s\" AttributeType=\"Scalar\" Center=\"Node\">\n     <DataItem Dimensions=\"%" PetscInt_FMT "\" NumberType=\"Float\" Precision=\"8\" Format=\"HDF\">%s:/data/%" PetscInt_FMT "/particles/gas/%s</DataItem>\n    </Attribute>\n", an[q], n, h5, it, pn[q]);
        if (s->itid[i]) fprintf(fp, "    <Attribute Name=\"id\" AttributeType=\"Scalar\" Center=\"Node\">\n     <DataItem Dimensions=\"%" PetscInt_FMT "\" NumberType=\"UInt\" Precision=\"8\" Format=\"HDF\">%s:/data/%" PetscInt_FMT "/particles/gas/id</DataItem>\n    </Attribute>\n", n, h5, it);
        if (pic->mat.n >= 2) fprintf(fp, "    <Attribute Name=\"material\" AttributeType=\"Scalar\" Center=\"Node\">\n     <DataItem Dimensions=\"%" PetscInt_FMT "\" NumberType=\"Int\" Precision=\"4\" Format=\"HDF\">%s:/data/%" PetscInt_FMT "/particles/gas/material</DataItem>\n    </Attribute>\n", n, h5, it);
      }
      fprintf(fp, "   </Grid>\n");
    }
    fprintf(fp, "  </Grid>\n");
  }
  fprintf(fp, " </Domain>\n</Xdmf>\n");
  PetscCheck(!ferror(fp) && !fclose(fp), PETSC_COMM_SELF, PETSC_ERR_FILE_WRITE, "cannot write the XDMF file %s of -pic_output_series", tmp);
  PetscCheck(!rename(tmp, s->xdmf), PETSC_COMM_SELF, PETSC_ERR_FILE_WRITE, "cannot rename %s to %s", tmp, s->xdmf);
  PetscFunctionReturn(0);
}

/* -- when to write -- */

/* whether the state after step (at t) is an iteration of the series */
static PetscBool SeriesWants(PIC pic, PICSeries s, PetscInt step, PetscReal t, PetscBool last)
{
  if (step == s->last) return PETSC_FALSE;
  if (step == 0 || last) return PETSC_TRUE;
  if (s->interval > 0 && step % s->interval == 0) return PETSC_TRUE;
  if (s->nexttime < s->ntimes && t >= s->times[s->nexttime]) return PETSC_TRUE;
  return PETSC_FALSE;
}

/* the PIC monitor of the series */
static PetscErrorCode SeriesMonitor(PIC pic, PetscInt step, PetscReal t, void *ctx)
{
  PICSeries s = (PICSeries)ctx;
  PetscBool last;

  PetscFunctionBegin;
  PetscCall(PICMonitorIsLastStep(pic, step, t, &last));
  if (SeriesWants(pic, s, step, t, last)) PetscCall(WriteIteration(pic, s));
  while (s->nexttime < s->ntimes && t >= s->times[s->nexttime]) s->nexttime++;
  PetscFunctionReturn(0);
}

/* the names of the iterations under /data, by H5Literate */
typedef struct {
  PetscInt n, max, *steps;
} ItList;

static herr_t CollectIteration(hid_t g, const char *name, const H5L_info_t *info, void *ctx)
{
  ItList *l = (ItList *)ctx;
  char   *end;
  long    v = strtol(name, &end, 10);

  (void)g;
  (void)info;
  if (*end || v < 0) return 0;
  if (l->n == l->max) {
    l->max   = PetscMax(16, 2 * l->max);
    l->steps = (PetscInt *)realloc(l->steps, (size_t)l->max * sizeof(PetscInt));
    if (!l->steps) return -1;
  }
  l->steps[l->n++] = (PetscInt)v;
  return 0;
}

/* a restart continues the series: the iterations up to the checkpoint's step are kept (and
   listed for the XDMF file), the later ones dropped */
static PetscErrorCode SeriesContinue(PIC pic, PICSeries s)
{
  hid_t    f, g;
  ItList   l = {0, 0, NULL};
  PetscInt step;
  hsize_t  idx = 0;

  PetscFunctionBegin;
  PetscCall(PICGetTime(pic, NULL, &step));
  PetscCall(PetscViewerHDF5GetFileId(s->v, &f));
  if (H5Lexists(f, "/data", H5P_DEFAULT) <= 0) PetscFunctionReturn(0);
  g = H5Gopen2(f, "/data", H5P_DEFAULT);
  PIC_H5CHECK(g, "/data");
  PIC_H5CHECK(H5Literate(g, H5_INDEX_NAME, H5_ITER_NATIVE, &idx, CollectIteration, &l), "the iterations of the series");
  PetscCall(PetscSortInt(l.n, l.steps));
  for (PetscInt i = 0; i < l.n; i++) {
    char name[32];
    PetscCall(PetscSNPrintf(name, sizeof(name), "%" PetscInt_FMT, l.steps[i]));
    if (l.steps[i] > step) {
      PIC_H5CHECK(H5Ldelete(g, name, H5P_DEFAULT), "an iteration past the checkpoint");
      continue;
    }
    {
      hid_t     it = H5Gopen2(g, name, H5P_DEFAULT), a;
      double    t  = 0;
      PetscInt  np = 0;
      PetscBool id = PETSC_FALSE;
      char      px[64];
      PIC_H5CHECK(it, name);
      if (H5Aexists(it, "time") > 0) {
        a = H5Aopen(it, "time", H5P_DEFAULT);
        PIC_H5CHECK(H5Aread(a, H5T_NATIVE_DOUBLE, &t), "time");
        H5Aclose(a);
      }
      PetscCall(PetscSNPrintf(px, sizeof(px), "particles/gas/position/x"));
      if (H5Lexists(it, "particles", H5P_DEFAULT) > 0 && H5Lexists(it, "particles/gas", H5P_DEFAULT) > 0 && H5Lexists(it, "particles/gas/position", H5P_DEFAULT) > 0 && H5Lexists(it, px, H5P_DEFAULT) > 0) {
        hid_t   d = H5Dopen2(it, px, H5P_DEFAULT), sp = H5Dget_space(d);
        hsize_t nn = 0;
        H5Sget_simple_extent_dims(sp, &nn, NULL);
        np = (PetscInt)nn;
        H5Sclose(sp);
        H5Dclose(d);
        id = (PetscBool)(H5Lexists(it, "particles/gas/id", H5P_DEFAULT) > 0);
      }
      H5Gclose(it);
      PetscCall(SeriesListIteration(s, l.steps[i], t, np, id));
      s->last = l.steps[i];
    }
  }
  free(l.steps);
  H5Gclose(g);
  PetscFunctionReturn(0);
}

/* -- the public face -- */

/* the options of the series, in PICSetFromOptions()'s block */
PetscErrorCode PICSeriesSetFromOptions(PIC pic, PetscOptionItems *PetscOptionsObject)
{
  char      file[PETSC_MAX_PATH_LEN] = "", text[4096] = "";
  PetscBool set, tset, exact = PETSC_FALSE, eset;
  PetscInt  interval = 0;

  PetscFunctionBegin;
  PetscCall(PICOptionsPath(PetscOptionsObject, "-pic_output_series", "HDF5 file (openPMD layout) with the fields and particles at chosen steps, an XDMF file beside it", "PICSetFromOptions", pic->series ? pic->series->file : "", file, sizeof(file), &set, "an HDF5 file name"));
  PetscCall(PICOptionsInt(PetscOptionsObject, "-pic_output_interval", "write an iteration of the series every this many steps (0: only by -pic_output_times, the first and the last step)", "PICSetFromOptions", &interval, NULL, "need >= 0 steps"));
  PetscCall(PICOptionsString(PetscOptionsObject, "-pic_output_times", "write an iteration of the series at the first step at or after each of these times t1,t2,...", "PICSetFromOptions", "", text, sizeof(text), &tset, "increasing times t1,t2,..."));
  PetscCall(PetscOptionsBool("-pic_output_exact_times", "shorten the steps that would pass a time of -pic_output_times so that they end on it (changes the steps, so the numerics, only when asked)", "PICSetFromOptions", exact, &exact, &eset));
  PetscCheck(interval >= 0, PetscOptionsObject->comm, PETSC_ERR_ARG_OUTOFRANGE, "-pic_output_interval %" PetscInt_FMT " is out of range: need >= 0 steps (0: none)", interval);
  PetscCheck(!exact || tset, PetscOptionsObject->comm, PETSC_ERR_ARG_WRONGSTATE, "-pic_output_exact_times needs -pic_output_times t1,t2,... (the times to land on)");
  if (!set || !file[0] || !strcasecmp(file, "none")) {
    PetscCheck(!tset && !interval && !exact, PetscOptionsObject->comm, PETSC_ERR_ARG_WRONGSTATE, "-pic_output_interval, -pic_output_times and -pic_output_exact_times need -pic_output_series FILE");
    PetscFunctionReturn(0);
  }
  if (!pic->series) PetscCall(PetscNew(&pic->series));
  {
    PICSeries s = pic->series;
    size_t    n;
    PetscCall(PetscStrncpy(s->file, file, sizeof(s->file)));
    n = strlen(file);
    if (n > 3 && !strcmp(file + n - 3, ".h5")) n -= 3;
    PetscCheck(n + 6 < sizeof(s->xdmf), PetscOptionsObject->comm, PETSC_ERR_ARG_OUTOFRANGE, "-pic_output_series %s: the name is too long", file);
    PetscCall(PetscSNPrintf(s->xdmf, sizeof(s->xdmf), "%.*s.xdmf", (int)n, file));
    s->interval = interval;
    s->ntimes   = 0;
    s->last     = -1;
    s->exact    = exact;
    s->landing  = -1;
    if (tset && text[0]) {
      char *p = text;
      while (*p) {
        char  *end;
        double v = strtod(p, &end);
        PetscCheck(end != p && (*end == ',' || !*end) && isfinite(v), PetscOptionsObject->comm, PETSC_ERR_ARG_WRONG, "-pic_output_times %s: '%s' is not a number; need increasing times t1,t2,... >= 0", text, p);
        PetscCheck(v >= 0 && (!s->ntimes || v > s->times[s->ntimes - 1]), PetscOptionsObject->comm, PETSC_ERR_ARG_OUTOFRANGE, "-pic_output_times %s: %g is out of order; need increasing times t1,t2,... >= 0", text, v);
        PetscCheck(s->ntimes < PIC_SERIES_MAX_TIMES, PetscOptionsObject->comm, PETSC_ERR_ARG_OUTOFRANGE, "-pic_output_times: at most %d times", PIC_SERIES_MAX_TIMES);
        s->times[s->ntimes++] = v;
        p                     = *end ? end + 1 : end;
      }
    }
  }
  PetscFunctionReturn(0);
}

/* at set-up, once the first state exists: checks the file, opens it (a restart: appends and drops
   what follows the checkpoint), installs the monitor that writes the iterations */
PetscErrorCode PICSeriesSetUp(PIC pic)
{
  PICSeries s = pic->series;
  PetscBool exists, append;

  PetscFunctionBegin;
  if (!s || s->v) PetscFunctionReturn(0);
  PetscCall(PICFileCheckWritable(pic, "-pic_output_series", s->file, NULL, 0));
  PetscCall(PetscTestFile(s->file, 'r', &exists));
  append = (PetscBool)(exists && pic->rs.file[0]);
  PetscCall(PetscViewerHDF5Open(PetscObjectComm((PetscObject)pic), s->file, append ? FILE_MODE_APPEND : FILE_MODE_WRITE, &s->v));
  if (append) PetscCall(SeriesContinue(pic, s));
  PetscCall(SeriesRootAttributes(pic, s, "running"));
  {
    /* times already passed (a restart) are done */
    PetscReal t;
    PetscCall(PICGetTime(pic, &t, NULL));
    while (s->nexttime < s->ntimes && t > s->times[s->nexttime]) s->nexttime++;
  }
  PetscCall(PICMonitorSet(pic, SeriesMonitor, s, NULL));
  PetscFunctionReturn(0);
}

/* at the end of PICSolve() (also after a failure or a signal; ierr: PICSolveRun()'s result): the
   last state as an iteration if it is not one yet, the run's status, the file closed */
PetscErrorCode PICSeriesEnd(PIC pic, PetscErrorCode ierr)
{
  PICSeries s = pic->series;
  char      status[sizeof(pic->status) + 64];

  PetscFunctionBegin;
  if (!s || !s->v || s->ended) PetscFunctionReturn(0);
  s->ended = PETSC_TRUE;
  if (!s->writing) {
    PetscInt step;
    PetscCall(PICGetTime(pic, NULL, &step));
    if (step != s->last) PetscCall(WriteIteration(pic, s));
  }
  if (s->writing) PetscCall(PetscStrncpy(status, "failed: an iteration of the series could not be written", sizeof(status)));
  else if (ierr && (!pic->status[0] || !strcmp(pic->status, "complete"))) {
    /* an error that is not a failed step (those set the status): a run bound, a signal, ... */
    char *specific = NULL;
    (void)PetscErrorMessage(ierr, NULL, &specific);
    PetscCall(PetscSNPrintf(status, sizeof(status), "failed: %s", specific && specific[0] ? specific : "the run stopped with an error"));
  } else PetscCall(PetscStrncpy(status, pic->status[0] ? pic->status : "complete", sizeof(status)));
  if (!s->writing) PetscCall(PICHistoryViewSeries(pic, s->v)); /* /picgas/history (src/history.c) */
  PetscCall(SeriesRootAttributes(pic, s, status));
  PetscCall(PetscViewerDestroy(&s->v));
  PetscFunctionReturn(0);
}

/* -pic_output_exact_times: before a step from t, the step h shortened to end on the next output
   time if it would pass it (*landing: it was); TSStep_PIC() (tspic.c) calls it */
PetscErrorCode PICSeriesClipStep(PIC pic, PetscReal t, PetscReal *h, PetscBool *landing)
{
  PICSeries s = pic->series;

  PetscFunctionBegin;
  *landing = PETSC_FALSE;
  if (!s || !s->exact || s->nexttime >= s->ntimes) PetscFunctionReturn(0);
  s->landing = -1;
  {
    const PetscReal tn = s->times[s->nexttime];
    if (tn > t && t + *h > tn) {
      *h         = tn - t;
      *landing   = PETSC_TRUE;
      s->landing = tn;
    }
  }
  PetscFunctionReturn(0);
}

/* after the step: the time set to the output time the step was shortened to end on, despite the
   round-off of t + (tn - t) (as the final time is) */
void PICSeriesLanded(PIC pic, PetscReal *t)
{
  PICSeries s = pic->series;

  if (!s || s->landing < 0) return;
  if (PetscAbsReal(*t - s->landing) <= 4 * PETSC_MACHINE_EPSILON * PetscAbsReal(s->landing)) *t = s->landing;
  s->landing = -1;
}

/* PICDestroy(): the file closed (a host that stepped the object itself: its status then) */
PetscErrorCode PICSeriesDestroy(PIC pic)
{
  PICSeries s = pic->series;

  PetscFunctionBegin;
  if (!s) PetscFunctionReturn(0);
  if (s->v) {
    PetscCall(SeriesRootAttributes(pic, s, pic->status[0] ? pic->status : "stopped"));
    PetscCall(PetscViewerDestroy(&s->v));
  }
  PetscCall(PetscFree(s->its));
  PetscCall(PetscFree(s->itt));
  PetscCall(PetscFree(s->itn));
  PetscCall(PetscFree(s->itid));
  PetscCall(PetscFree(pic->series));
  PetscFunctionReturn(0);
}

/* the series' file, NULL without a series */
const char *PICSeriesFile(PIC pic)
{
  return pic->series ? pic->series->file : NULL;
}
