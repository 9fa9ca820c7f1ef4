/* Viewing a PIC object: its configuration (PICView, PICViewFromOptions) and the one-line
   summary of a run (PICPrintSummary) */
#include "picimpl.h"
#include <sys/resource.h>

/*@C
   PICView - prints the configuration: scene, scheme, grid, particles and their fields

   Collective

   Level: beginner
@*/
PetscErrorCode PICView(PIC pic, PetscViewer viewer)
{
  PetscBool iascii;

  PetscFunctionBegin;
  PetscValidHeaderSpecific(pic, PIC_CLASSID, 1);
  if (!viewer) PetscCall(PetscViewerASCIIGetStdout(PetscObjectComm((PetscObject)pic), &viewer));
  PetscCall(PetscObjectTypeCompare((PetscObject)viewer, PETSCVIEWERASCII, &iascii));
  if (!iascii) PetscFunctionReturn(0);
  PetscCall(PetscObjectPrintClassNamePrefixType((PetscObject)pic, viewer));
  PetscCall(PetscViewerASCIIPushTab(viewer));
  {
    PetscReal tmax = pic->tfinal;
    if (pic->ts) PetscCall(TSGetMaxTime(pic->ts, &tmax));
    PetscCall(PetscViewerASCIIPrintf(viewer, "scene %s on [%g, %g], final time %g, gamma %g, ends %s and %s\n", pic->scene.name, (double)pic->xmin, (double)pic->xmax, (double)tmax, (double)pic->gamma, PICBCTypes[pic->bc[0]], PICBCTypes[pic->bc[1]]));
  }
  PetscCall(PICEOSView(pic, viewer));
  PetscCall(PICMaterialsView(pic, viewer));
  PetscCall(PetscViewerASCIIPrintf(viewer, "viscosity %s, linear %g quadratic %g\n", pic->visc.name, (double)pic->nu, (double)pic->mu));
  if (pic->scheme.ops.view) PetscCall((*pic->scheme.ops.view)(pic, viewer));
  else PetscCall(PetscViewerASCIIPrintf(viewer, "scheme %s, %" PetscInt_FMT " cells, CFL %g\n", pic->scheme.name, pic->cells, (double)pic->cfl));
  if (pic->ts) PetscCall(TSView(pic->ts, viewer));
  PetscCall(PetscViewerASCIIPopTab(viewer));
  PetscFunctionReturn(0);
}

/*@C
   PICViewFromOptions - views the object if the named option is given

   Collective

   Level: intermediate
@*/
PetscErrorCode PICViewFromOptions(PIC pic, PetscObject obj, const char name[])
{
  PetscFunctionBegin;
  PetscValidHeaderSpecific(pic, PIC_CLASSID, 1);
  PetscCall(PetscObjectViewFromOptions((PetscObject)pic, obj, name));
  PetscFunctionReturn(0);
}

/*@C
   PICPrintSummary - prints the one-line summary of a finished run: scene, scheme, cells,
   particles per cell, ranks, steps, final time, wall time, particle-steps per second, relative
   change of total mass and energy, and the L1 density error where the scene has an exact
   solution

   Collective

   Level: beginner
@*/
PetscErrorCode PICPrintSummary(PIC pic, PetscViewer viewer)
{
  PetscReal   t, mass, energy, err[4], in[2];
  PetscInt    steps;
  PetscInt64  ps;
  PetscMPIInt size;
  PetscBool   has;
  char        errstr[512 + 128 * PIC_MAX_MATERIALS] = "", rss[256] = "";

  PetscFunctionBegin;
  PetscValidHeaderSpecific(pic, PIC_CLASSID, 1);
  if (!viewer) PetscCall(PetscViewerASCIIGetStdout(PetscObjectComm((PetscObject)pic), &viewer));
  PetscCallMPI(MPI_Comm_size(PetscObjectComm((PetscObject)pic), &size));
  PetscCall(PICGetTime(pic, &t, &steps));
  PetscCall(PICComputeTotals(pic, &mass, &energy));
  PetscCall(PICComputeErrors(pic, &has, err));
  PetscCallMPI(MPI_Allreduce(&pic->diag.particlesteps, &ps, 1, MPIU_INT64, MPI_SUM, PetscObjectComm((PetscObject)pic)));
  if (has) PetscCall(PetscSNPrintf(errstr, sizeof(errstr), " l1_rho=%.6e l1_u=%.6e l1_p=%.6e l1_e=%.6e", (double)err[0], (double)err[1], (double)err[2], (double)err[3]));
  PetscCall(PICGetBoundaryTotals(pic, &in[0], &in[1]));
  if (pic->rs.step >= 0) {
    size_t len;
    PetscCall(PetscStrlen(errstr, &len));
    PetscCall(PetscSNPrintf(errstr + len, sizeof(errstr) - len, " restart_step=%" PetscInt_FMT, pic->rs.step));
  }
  if (pic->bc[0] == PIC_BC_OUTFLOW || pic->bc[0] == PIC_BC_INFLOW || pic->bc[1] == PIC_BC_OUTFLOW || pic->bc[1] == PIC_BC_INFLOW) {
    size_t len;
    PetscCall(PetscStrlen(errstr, &len));
    PetscCall(PetscSNPrintf(errstr + len, sizeof(errstr) - len, " mass_in=%.6e energy_in=%.6e", (double)in[0], (double)in[1]));
  }
  {
    /* peak resident memory of the process (ru_maxrss is in KiB on Linux), the largest rank's */
    struct rusage ru;
    double        mine = 0, most;
    if (!getrusage(RUSAGE_SELF, &ru)) mine = (double)ru.ru_maxrss / 1024.0;
    PetscCallMPI(MPI_Allreduce(&mine, &most, 1, MPI_DOUBLE, MPI_MAX, PetscObjectComm((PetscObject)pic)));
    PetscCall(PetscSNPrintf(rss, sizeof(rss), " peak_rss_mb=%.1f", most));
  }
  if (pic->sw && size > 1) {
    /* the particles of the fullest rank over the mean, now */
    PetscInt   n;
    PetscInt64 loc, most, sum;
    size_t     len;
    PetscCall(DMSwarmGetLocalSize(pic->sw, &n));
    loc = n;
    PetscCall(MPIU_Allreduce(&loc, &most, 1, MPIU_INT64, MPI_MAX, PetscObjectComm((PetscObject)pic)));
    PetscCall(MPIU_Allreduce(&loc, &sum, 1, MPIU_INT64, MPI_SUM, PetscObjectComm((PetscObject)pic)));
    PetscCall(PetscStrlen(rss, &len));
    PetscCall(PetscSNPrintf(rss + len, sizeof(rss) - len, " imbalance=%.3f", sum > 0 ? (double)most * size / (double)sum : 1.0));
  }
  if (pic->diag.nbalance) {
    size_t len;
    PetscCall(PetscStrlen(rss, &len));
    PetscCall(PetscSNPrintf(rss + len, sizeof(rss) - len, " repartitions=%" PetscInt_FMT, pic->diag.nbalance));
  }
  {
    PetscInt loc = pic->diag.nsort, sum;
    size_t   len;
    PetscCall(MPIU_Allreduce(&loc, &sum, 1, MPIU_INT, MPI_SUM, PetscObjectComm((PetscObject)pic)));
    PetscCall(PetscStrlen(rss, &len));
    if (sum) PetscCall(PetscSNPrintf(rss + len, sizeof(rss) - len, " sorts=%" PetscInt_FMT, sum));
  }
  if (pic->gridtype != PIC_GRID_UNIFORM || pic->diag.nsplit || pic->diag.nmerge) {
    size_t len;
    PetscCall(PetscStrlen(rss, &len));
    PetscCall(PetscSNPrintf(rss + len, sizeof(rss) - len, " grid=%s", PICGridTypes[pic->gridtype]));
    if (pic->diag.nregrid) {
      PetscCall(PetscStrlen(rss, &len));
      PetscCall(PetscSNPrintf(rss + len, sizeof(rss) - len, " regrids=%" PetscInt_FMT, pic->diag.nregrid));
    }
    if (pic->diag.nsplit || pic->diag.nmerge) {
      PetscCall(PetscStrlen(rss, &len));
      PetscCall(PetscSNPrintf(rss + len, sizeof(rss) - len, " splits=%" PetscInt64_FMT " merges=%" PetscInt64_FMT, pic->diag.nsplit, pic->diag.nmerge));
    }
  }
  if (pic->scheme.ops.volumes) {
    /* the particles' own volumes against the space they fill (PICGetParticleVolumes()) */
    PetscReal V, L, mean, max;
    size_t    len;
    PetscCall((*pic->scheme.ops.volumes)(pic, &V, &L, &mean, &max));
    PetscCall(PetscStrlen(errstr, &len));
    PetscCall(PetscSNPrintf(errstr + len, sizeof(errstr) - len, " particle_volume_rel=%.3e volume_mismatch_mean=%.3e volume_mismatch_max=%.3e", L > 0 ? (double)(V / L - 1.0) : 0.0, (double)mean, (double)max));
  }
  {
    /* several materials: each one's mass balance and energy */
    char   mat[64 * PIC_MAX_MATERIALS + 64];
    size_t len;
    PetscCall(PICMaterialsSummary(pic, mat, sizeof(mat)));
    PetscCall(PetscStrlen(errstr, &len));
    PetscCall(PetscSNPrintf(errstr + len, sizeof(errstr) - len, "%s", mat));
  }
  PetscCall(PetscViewerASCIIPrintf(viewer, "picgas: scene=%s scheme=%s interp=%s cells=%" PetscInt_FMT " ppc=%" PetscInt_FMT " ranks=%d steps=%" PetscInt_FMT " time=%.10g wall=%.4f particle_steps_per_s=%.4e%s mass_rel_change=%.3e energy_rel_change=%.3e retries=%" PetscInt_FMT "%s\n",
                                   pic->scene.name, pic->scheme.name, pic->sw ? pic->interp.name : "none", pic->cells, pic->sw ? pic->ppc : 0, size, /* a scheme without particles: interp=none ppc=0 */ steps, (double)t, (double)pic->diag.wall, pic->diag.wall > 0 ? (double)ps / pic->diag.wall : 0.0, rss,
                                   (double)((mass - pic->diag.mass0 - in[0]) / pic->diag.mass0), (double)((energy - pic->diag.energy0 - in[1]) / pic->diag.energy0), pic->diag.nretry, errstr));
  PetscFunctionReturn(0);
}
