/*
   TSPIC: a TS type whose step is one whole PIC step. It is a TS implementation rather than
   a right-hand side because the PIC step is not an ODE right-hand side: particles move and are
   re-binned. Using TS gives the options, monitors, -ts_view, max time/steps and TSAdapt's
   matching of the final time; the step size comes from TSADAPTCFL with the CFL bound of the
   new state (TSSetCFLTimeLocal), with safety 1 because -pic_cfl already is the Courant factor.

   A step whose Eulerian stage would make a cell energy negative is retried with half the step,
   up to -pic_ts_max_reject times, before any particle has changed.
*/
#include "picimpl.h"
#include <petsc/private/tsimpl.h>

static PetscErrorCode TSStep_PIC(TS ts)
{
  PIC       pic;
  PetscReal h = ts->time_step, next_h;
  PetscBool ok = PETSC_FALSE, accept;
  PetscInt  bad = -1;

  PetscFunctionBegin;
  PetscCall(TSGetApplicationContext(ts, &pic));
  /* TSAdapt matches the final time from the second step on; the first step is ours to clip */
  if (ts->exact_final_time == TS_EXACTFINALTIME_MATCHSTEP && ts->ptime + h > ts->max_time) h = ts->max_time - ts->ptime;
  for (PetscInt reject = 0;; reject++) {
    PetscCall((*pic->scheme.ops.trystep)(pic, h, &ok, &bad));
    PetscCall(PICTestFaultStep(pic, reject, &ok, &bad));
    if (ok) break;
    ts->reject++;
    pic->nretry++;
    PetscCall(PetscInfo(ts, "step %" PetscInt_FMT ": %s in cell %" PetscInt_FMT " with dt %g; retrying with dt %g\n", ts->steps, PICBadNames[pic->badwhat], bad, (double)h, (double)(0.5 * h)));
    /* said by -pic_ts_adapt_monitor, and by -pic_ts_monitor (or any other monitor) too */
    if (ts->adapt->monitor) PetscCall(PetscViewerASCIIPrintf(ts->adapt->monitor, "    TSPIC step %3" PetscInt_FMT " rejected: %s in cell %" PetscInt_FMT " at dt=%-10.3e, retry with dt=%-10.3e\n", ts->steps, PICBadNames[pic->badwhat], bad, (double)h, (double)(0.5 * h)));
    else if (ts->numbermonitors) PetscCall(PetscPrintf(PetscObjectComm((PetscObject)ts), "%" PetscInt_FMT " TS step rejected: %s in cell %" PetscInt_FMT " at dt %g, retried with dt %g\n", ts->steps, PICBadNames[pic->badwhat], bad, (double)h, (double)(0.5 * h)));
    if (reject >= ts->max_reject) {
      /* collective (ok is agreed by a reduction): PICSolve() may write the last good state */
      pic->stepfailed = PETSC_TRUE;
      SETERRQ(PetscObjectComm((PetscObject)ts), PETSC_ERR_NOT_CONVERGED, "step %" PetscInt_FMT " at t = %g: %s in cell %" PetscInt_FMT " after %" PetscInt_FMT " halvings of the time step (dt %g); raise -pic_visc_linear/-pic_visc_quadratic, lower -pic_cfl or raise -pic_ts_max_reject",
              ts->steps, (double)ts->ptime, PICBadNames[pic->badwhat], bad, ts->max_reject, (double)h);
    }
    h *= 0.5;
  }
  ts->time_step = h;
  if (pic->scheme.ops.finish) PetscCall((*pic->scheme.ops.finish)(pic, h)); /* a scheme without one (lagrange) counts its zone-steps itself */
  /* every -pic_balance_interval steps: repartition the cells by particle count; the local CFL
     bounds stay, so their minimum (the next step) is the same */
  if (pic->scheme.ops.particles) {
    /* every -pic_grid_interval steps: the adaptive grid's new faces, splitting and merging of
       particles; their new cell state and CFL bound */
    PetscCall(PICGridAdaptStep(pic, ts->steps + 1));
    PetscCall(PICBalanceStep(pic, ts->steps + 1));
  }
  if (pic->scheme.ops.tocells) pic->cellsstale = PETSC_TRUE;

  /* no TSAdapt candidates: TSADAPTCFL then takes the scheme's CFL coefficient as 1 */
  PetscCall(TSSetCFLTimeLocal(ts, pic->dtcfl));
  PetscCall(TSAdaptChoose(ts->adapt, ts, h, NULL, &next_h, &accept));
  ts->ptime += h;
  /* land exactly on the final time despite round-off in ptime + (max_time - ptime) */
  if (ts->exact_final_time == TS_EXACTFINALTIME_MATCHSTEP && PetscAbsReal(ts->ptime - ts->max_time) <= 4 * PETSC_MACHINE_EPSILON * PetscAbsReal(ts->max_time)) ts->ptime = ts->max_time;
  ts->time_step = next_h;
  PetscFunctionReturn(0);
}

static PetscErrorCode TSView_PIC(TS ts, PetscViewer viewer)
{
  PIC       pic;
  PetscBool iascii;

  PetscFunctionBegin;
  PetscCall(PetscObjectTypeCompare((PetscObject)viewer, PETSCVIEWERASCII, &iascii));
  PetscCall(TSGetApplicationContext(ts, &pic));
  if (iascii && pic) PetscCall(PetscViewerASCIIPrintf(viewer, "  PIC step: scheme %s, %s interpolation, CFL %g, retries so far %" PetscInt_FMT "\n", pic->scheme.name, pic->interp.name, (double)pic->cfl, pic->nretry));
  PetscFunctionReturn(0);
}

static PetscErrorCode TSSetUp_PIC(TS ts)
{
  PetscFunctionBegin;
  PetscFunctionReturn(0);
}

static PetscErrorCode TSReset_PIC(TS ts)
{
  PetscFunctionBegin;
  PetscFunctionReturn(0);
}

static PetscErrorCode TSDestroy_PIC(TS ts)
{
  PetscFunctionBegin;
  PetscFunctionReturn(0);
}

/*MC
   TSPIC - "pic": one particle-in-cell step of a PIC object per time step

   The PIC object owns the TS and sets itself as its application context. The default
   adaptor is TSADAPTCFL.

   Level: intermediate

.seealso: PICGetTS(), PICSolve()
M*/
PETSC_INTERN PetscErrorCode TSCreate_PIC(TS ts)
{
  PetscFunctionBegin;
  ts->ops->step               = TSStep_PIC;
  ts->ops->view               = TSView_PIC;
  ts->ops->setup              = TSSetUp_PIC;
  ts->ops->reset              = TSReset_PIC;
  ts->ops->destroy            = TSDestroy_PIC;
  ts->default_adapt_type      = TSADAPTCFL;
  ts->usessnes                = PETSC_FALSE;
  PetscFunctionReturn(0);
}
