/*
   Monitors of a PIC object, in the manner of TSMonitorSet(): routines called after set-up
   (step 0) and after every step, by PICSolve() and PICStep(). They are called from one TS
   monitor that the object installs on its TS, so -pic_ts_monitor and the PIC monitors see the
   same steps. The built-in ones are switched on by options (with an optional PETSc viewer, e.g.
   -pic_monitor_totals ascii:totals.txt).
*/
#include "picimpl.h"

/*@C
   PICMonitorSet - adds a routine called after set-up and after every step

   Logically Collective

   Input Parameters:
+  pic - the object
.  fn - fn(pic, step, time, ctx); may use every PICGet...() routine (collective ones are
        called on every rank of the object)
.  ctx - its context
-  destroy - frees ctx when the monitors are cancelled or the object destroyed (may be NULL),
             e.g. PetscViewerAndFormatDestroy()

   Options Database Keys:
+  -pic_monitor_totals [viewer] - PICMonitorTotals()
-  -pic_monitor_extrema [viewer] - PICMonitorExtrema()

   Notes:
   Each step is given to the monitors once, also when PICStep() and PICSolve() are mixed.

   Level: intermediate

.seealso: PICMonitorCancel(), PICMonitorTotals(), PICStep()
@*/
PetscErrorCode PICMonitorSet(PIC pic, PICMonitorFn fn, void *ctx, PetscErrorCode (*destroy)(void **))
{
  PetscFunctionBegin;
  PetscValidHeaderSpecific(pic, PIC_CLASSID, 1);
  PetscCheck(fn, PetscObjectComm((PetscObject)pic), PETSC_ERR_ARG_NULL, "PICMonitorSet() needs a routine");
  PetscCheck(pic->nmonitors < PIC_MAX_MONITORS, PetscObjectComm((PetscObject)pic), PETSC_ERR_ARG_OUTOFRANGE, "too many monitors: at most %d (PICMonitorCancel() removes them)", PIC_MAX_MONITORS);
  pic->monitor[pic->nmonitors].fn      = fn;
  pic->monitor[pic->nmonitors].ctx     = ctx;
  pic->monitor[pic->nmonitors].destroy = destroy;
  pic->nmonitors++;
  PetscFunctionReturn(0);
}

PetscErrorCode PICMonitorDestroyAll(PIC pic)
{
  PetscFunctionBegin;
  for (PetscInt i = 0; i < pic->nmonitors; i++)
    if (pic->monitor[i].destroy) PetscCall((*pic->monitor[i].destroy)(&pic->monitor[i].ctx));
  pic->nmonitors = 0;
  PetscFunctionReturn(0);
}

/*@
   PICMonitorCancel - removes every monitor (and frees their contexts)

   Logically Collective

   Level: intermediate
@*/
PetscErrorCode PICMonitorCancel(PIC pic)
{
  PetscFunctionBegin;
  PetscValidHeaderSpecific(pic, PIC_CLASSID, 1);
  PetscCall(PICMonitorDestroyAll(pic));
  PetscFunctionReturn(0);
}

/* Calls the monitors with the current step, once per step */
PetscErrorCode PICMonitorCall(PIC pic)
{
  PetscReal t;
  PetscInt  step;

  PetscFunctionBegin;
  PetscCall(TSGetTime(pic->ts, &t));
  PetscCall(TSGetStepNumber(pic->ts, &step));
  if (step == pic->lastmonitored) PetscFunctionReturn(0);
  pic->lastmonitored = step;
  for (PetscInt i = 0; i < pic->nmonitors; i++) {
    /* the built-in monitors of the options at -pic_ts_monitor_frequency; a host's at every step */
    if ((pic->monitor[i].fn == PICMonitorTotals || pic->monitor[i].fn == PICMonitorExtrema) && !PICTSMonitorDue(pic->ts, step)) continue;
    PetscCall((*pic->monitor[i].fn)(pic, step, t, pic->monitor[i].ctx));
  }
  PetscFunctionReturn(0);
}

/* Whether the state after step (at t) is the run's last: the final time reached (to round-off;
   TSStep_PIC() lands on it exactly) or the step limit. The monitors that always record the last
   step (series.c, history.c, progress.c) ask this. */
PetscErrorCode PICMonitorIsLastStep(PIC pic, PetscInt step, PetscReal t, PetscBool *last)
{
  PetscReal tf;
  PetscInt  maxsteps;

  PetscFunctionBegin;
  PetscCall(TSGetMaxTime(pic->ts, &tf));
  PetscCall(TSGetMaxSteps(pic->ts, &maxsteps));
  *last = (PetscBool)(t >= tf * (1 - 1e-14) || step >= maxsteps);
  PetscFunctionReturn(0);
}

/*@C
   PICMonitorTotals - prints the step, time, time step and the relative balance residuals of
   total mass and energy, (Q - Q_initial - Q_in)/Q_initial (as in the summary line; between
   walls Q_in = 0), one line per step:
$     pic step 12 time 0.0123 dt 0.00102 mass_rel_change 0.000e+00 energy_rel_change 1.2e-16

   Collective

   Input Parameters:
+  pic - the object
.  step, t - step number and time
-  vf - a PetscViewerAndFormat (ASCII)

   Options Database Key:
.  -pic_monitor_totals [ascii[:file]] - switches it on

   Level: intermediate
@*/
PetscErrorCode PICMonitorTotals(PIC pic, PetscInt step, PetscReal t, void *vf)
{
  PetscViewer viewer = ((PetscViewerAndFormat *)vf)->viewer;
  PetscReal   mass, energy, in[2], dt;

  PetscFunctionBegin;
  PetscCall(PICComputeTotals(pic, &mass, &energy));
  PetscCall(PICGetBoundaryTotals(pic, &in[0], &in[1]));
  PetscCall(TSGetTimeStep(pic->ts, &dt));
  PetscCall(PetscViewerPushFormat(viewer, ((PetscViewerAndFormat *)vf)->format));
  PetscCall(PetscViewerASCIIPrintf(viewer, "%spic step %" PetscInt_FMT " time %.10g dt %.6e mass_rel_change %.3e energy_rel_change %.3e\n", ((PetscObject)pic)->prefix ? ((PetscObject)pic)->prefix : "", step, (double)t, (double)dt, (double)((mass - pic->diag.mass0 - in[0]) / pic->diag.mass0),
                                   (double)((energy - pic->diag.energy0 - in[1]) / pic->diag.energy0)));
  PetscCall(PetscViewerPopFormat(viewer));
  PetscFunctionReturn(0);
}

/*@C
   PICMonitorExtrema - prints the minimum and maximum over the cells of density, velocity and
   pressure, one line per step:
$     pic step 12 time 0.0123 rho 0.125 1 u 0 0.927 p 0.1 1

   Collective

   Options Database Key:
.  -pic_monitor_extrema [ascii[:file]] - switches it on

   Level: intermediate
@*/
PetscErrorCode PICMonitorExtrema(PIC pic, PetscInt step, PetscReal t, void *vf)
{
  PetscViewer viewer = ((PetscViewerAndFormat *)vf)->viewer;
  PetscReal   lo[3], hi[3];
  PetscInt    field[3] = {PIC_F_RHO, PIC_F_U, PIC_F_P};

  PetscFunctionBegin;
  PetscCall(PICUpdateCells(pic));
  for (PetscInt q = 0; q < 3; q++) {
    PetscCall(VecStrideMin(pic->state, field[q], NULL, &lo[q]));
    PetscCall(VecStrideMax(pic->state, field[q], NULL, &hi[q]));
  }
  PetscCall(PetscViewerPushFormat(viewer, ((PetscViewerAndFormat *)vf)->format));
  PetscCall(PetscViewerASCIIPrintf(viewer, "%spic step %" PetscInt_FMT " time %.10g rho %.6e %.6e u %.6e %.6e p %.6e %.6e\n", ((PetscObject)pic)->prefix ? ((PetscObject)pic)->prefix : "", step, (double)t, (double)lo[0], (double)hi[0], (double)lo[1], (double)hi[1], (double)lo[2], (double)hi[2]));
  PetscCall(PetscViewerPopFormat(viewer));
  PetscFunctionReturn(0);
}

/* The built-in monitors from the options (at set-up, once) */
PetscErrorCode PICMonitorSetFromOptions(PIC pic)
{
  const char  *opt[2]  = {"-pic_monitor_totals", "-pic_monitor_extrema"};
  const char  *text[2] = {"Monitor the mass and energy balance after every step", "Monitor the extrema of rho, u, p after every step"};
  const char  *man[2]  = {"PICMonitorTotals", "PICMonitorExtrema"};
  PICMonitorFn fn[2]   = {PICMonitorTotals, PICMonitorExtrema};

  PetscFunctionBegin;
  PetscObjectOptionsBegin((PetscObject)pic);
  for (PetscInt q = 0; q < 2; q++) {
    PetscViewer       viewer;
    PetscViewerFormat format;
    PetscBool         set;
    PetscCall(PetscOptionsViewer(opt[q], text[q], man[q], &viewer, &format, &set));
    if (set) {
      PetscViewerAndFormat *vf;
      PetscCall(PetscViewerAndFormatCreate(viewer, format, &vf));
      PetscCall(PetscObjectDereference((PetscObject)viewer));
      PetscCall(PICMonitorSet(pic, fn[q], vf, (PetscErrorCode(*)(void **))PetscViewerAndFormatDestroy));
    }
  }
  PetscOptionsEnd();
  PetscFunctionReturn(0);
}
