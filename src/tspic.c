/*
   TSPIC: a TS type whose step is one whole PIC step. It is a TS implementation rather than
   a right-hand side because the PIC step is not an ODE right-hand side: particles move and are
   re-binned. Using TS gives the options, monitors, -ts_view, max time/steps and TSAdapt's
   matching of the final time; the step size comes from TSADAPTCFL with the CFL bound of the
   new state (TSSetCFLTimeLocal), with safety 1 because -pic_cfl already is the Courant factor.

   A step whose Eulerian stage would make a cell energy negative is retried with half the step,
   up to -pic_ts_max_reject times, before any particle has changed.

   Bounded time. A run either makes progress or stops with one message that names the bound's
   option and the physical option to change; dt is never clamped (TSAdapt's own limits, 1e-20
   and 1e20 in PETSc, are 0 and the largest real here: a CFL bound below 1e-20 would otherwise
   be raised silently to an unstable step). Checked before every step (the first included) and
   every retry, all on values every rank agrees on, so a stop is collective:
     - the steps the run still needs: step + (t_final - t)/dt, with the dt of this step (the CFL
       bound of the state), may not exceed -pic_max_steps_needed (default 1e4 steps per cell,
       at least 1e5), unless -pic_ts_max_steps ends the run sooner. An explicit scheme needs about
       cells x (signal speed x t_final / length) / cfl steps: the largest runs of the study take
       about 60 steps per cell (blast wave, 3200 Lagrangian zones at CFL 0.125), and the estimate
       with the current dt runs ahead of the true count by up to 7x where the first steps are the
       shortest (Sedov: 90 per cell estimated). 1e4 per cell leaves a factor 20 over that; it
       stops -pic_cfl 1e-6, -pic_domain 0,1e-5 or a 1e9 Sedov blast at their first step (a
       small grid takes about 40 us per step: 1e5 steps are a few seconds), and -pic_cfl
       1e-308, -pic_domain 0,1e-300 or -pic_ts_max_time 1e300 as well;
     - the smallest step: no step and no halved retry below -pic_dt_min_fraction (default
       1e-12) times the final time; only a step that lands on the final time may be shorter.
       With the default step bound this stops retries at about 13 halvings below the shortest
       step the bound lets through; a step dt = 0, NaN or Inf is always a stop;
     - consecutive rejects: -pic_ts_max_reject (PETSc's option, default 10 here as there) is at
       most 60 halvings (a factor 1e18); a larger value is an out-of-range error at set-up.
   A stop after the first step goes through PICSolve()'s failed-step path: with -pic_output or
   checkpoints the last good state is written first. A signal (SIGINT, SIGTERM, SIGHUP) that
   arrives during the retries of a step stops the run after the current attempt, with the
   previous step's state (nothing has changed yet) written to the checkpoint.
*/
#include "picimpl.h"
#include <petsc/private/tsimpl.h>
#include <signal.h>

#define PIC_MAX_REJECT_CAP 60 /* halvings of one step: 2^-60 = 8.7e-19 */

/* The physical options that would lengthen dt or shorten the run, for the messages of the
   bounds: a tiny -pic_cfl, else the options that set the final time, the domain and the signal
   speeds that were given (a restart's come from its checkpoint), else the final time and the
   scene's states. speedonly: dt is 0 or NaN (the final time is not the cause). No communication. */
static PetscErrorCode BoundsHint(PIC pic, TS ts, PetscBool speedonly, char hint[], size_t len)
{
  const char  *pre, *tpre;
  PetscOptions opts = ((PetscObject)pic)->options;
  PetscBool    has;
  size_t       l;
  char         speed[512] = "", tmp[256];

  PetscFunctionBegin;
  PetscCall(PetscObjectGetOptionsPrefix((PetscObject)pic, &pre));
  PetscCall(PetscObjectGetOptionsPrefix((PetscObject)ts, &tpre));
  hint[0] = 0;
  if (pic->cfl < 0.05) {
    PetscCall(PetscSNPrintf(hint, len, "raise -pic_cfl (now %g)", (double)pic->cfl));
    PetscFunctionReturn(0);
  }
  if (!speedonly) {
    PetscCall(PetscOptionsHasName(opts, tpre, "-ts_max_time", &has));
    if (has) PetscCall(PetscSNPrintf(hint, len, "shorten -%sts_max_time (now %g)", tpre ? tpre : "", (double)ts->max_time));
  }
  PetscCall(PetscOptionsHasName(opts, pre, "-pic_domain", &has));
  if (has) {
    PetscCall(PetscStrlen(hint, &l));
    PetscCall(PetscSNPrintf(hint + l, len - l, "%swiden -pic_domain (now %g,%g)", l ? ", " : "", (double)pic->xmin, (double)pic->xmax));
  }
  {
    /* the options of the states and speeds that were given, with their values where scalar */
    const char     *names[] = {"-pic_gamma", "-pic_visc_linear", "-pic_visc_quadratic", "-pic_eos_pinf", "-pic_inflow_left", "-pic_inflow_right"};
    const PetscReal vals[]  = {pic->gamma, pic->nu, pic->mu, pic->eos.pinf, 0, 0};
    for (size_t q = 0; q < sizeof(names) / sizeof(names[0]); q++) {
      PetscCall(PetscOptionsHasName(opts, pre, names[q], &has));
      if (!has) continue;
      if (q < 4) PetscCall(PetscSNPrintf(tmp, sizeof(tmp), "%s (now %g)", names[q], (double)vals[q]));
      else PetscCall(PetscSNPrintf(tmp, sizeof(tmp), "%s", names[q]));
      PetscCall(PetscStrlen(speed, &l));
      PetscCall(PetscSNPrintf(speed + l, sizeof(speed) - l, "%s%s", l ? ", " : "", tmp));
    }
    /* the scene's own options (-pic_<scene>_...) that were given */
    {
      char  *all, key[128];
      size_t kl;
      PetscCall(PetscOptionsGetAll(opts, &all));
      PetscCall(PetscSNPrintf(key, sizeof(key), "-%spic_%s_", pre ? pre : "", pic->scene.name));
      PetscCall(PetscStrlen(key, &kl));
      for (char *c = all; c && *c;) {
        char *end = c;
        while (*end && *end != ' ') end++;
        if (!strncmp(c, key, kl) && (size_t)(end - c) < sizeof(tmp)) {
          PetscCall(PetscStrncpy(tmp, c, (size_t)(end - c) + 1));
          PetscCall(PetscStrlen(speed, &l));
          PetscCall(PetscSNPrintf(speed + l, sizeof(speed) - l, "%s%s", l ? ", " : "", tmp));
        }
        c = *end ? end + 1 : end;
      }
      PetscCall(PetscFree(all));
    }
  }
  PetscCall(PetscStrlen(hint, &l));
  if (speed[0]) PetscCall(PetscSNPrintf(hint + l, len - l, "%schange %s", l ? ", " : "", speed));
  else if (!l) {
    if (speedonly) PetscCall(PetscSNPrintf(hint, len, "change the scene's states"));
    else PetscCall(PetscSNPrintf(hint, len, "shorten -%sts_max_time (now %g) or change the scene's states", tpre ? tpre : "", (double)ts->max_time));
  }
  PetscFunctionReturn(0);
}

/* -pic_ts_max_reject within 0..PIC_MAX_REJECT_CAP (the options read it as any 32-bit integer) */
static PetscErrorCode CheckMaxReject(TS ts)
{
  const char *tpre;

  PetscFunctionBegin;
  if (PetscLikely(ts->max_reject <= PIC_MAX_REJECT_CAP)) PetscFunctionReturn(0);
  PetscCall(PetscObjectGetOptionsPrefix((PetscObject)ts, &tpre));
  SETERRQ(PetscObjectComm((PetscObject)ts), PETSC_ERR_ARG_OUTOFRANGE, "-%sts_max_reject %" PetscInt_FMT " is out of range: need 0 to %d (halvings of a failing step; %d of them shorten it by a factor %.1e)", tpre ? tpre : "", ts->max_reject, PIC_MAX_REJECT_CAP, PIC_MAX_REJECT_CAP,
          (double)PetscPowReal(2.0, -PIC_MAX_REJECT_CAP));
}

/* Before a step (its first try h): the bounds of the comment above. Collective (h, the time and
   the options are the same on every rank); a stop after the first step is a failed step. */
static PetscErrorCode CheckStepBounds(PIC pic, TS ts, PetscReal h, PetscBool landing)
{
  MPI_Comm        comm = PetscObjectComm((PetscObject)ts);
  const PetscReal t = ts->ptime, tf = ts->max_time;
  /* lands on the final time, or (landing) on an output time of -pic_output_exact_times */
  const PetscBool last = (PetscBool)(landing || t + h >= tf - 4 * PETSC_MACHINE_EPSILON * PetscAbsReal(tf));
  char            hint[1024];
  PetscReal       need;
  /* the signal speed that gives the CFL bound h on the mean cell width */
  const PetscReal S = pic->cfl * ((pic->xmax - pic->xmin) / pic->cells) / h;

  PetscFunctionBegin;
  PetscCall(CheckMaxReject(ts));
  if (PetscUnlikely(PetscIsInfOrNanReal(h) || h <= 0)) {
    pic->stepfailed = (PetscBool)(ts->steps > 0);
    PetscCall(BoundsHint(pic, ts, PETSC_TRUE, hint, sizeof(hint)));
    SETERRQ(comm, PETSC_ERR_FP, "step %" PetscInt_FMT " at t = %g: the time step dt = %g is not a positive number (%s): %s", ts->steps, (double)t, (double)h,
            PetscIsNanReal(h) ? "the fastest signal speed of the state is not a number" : (h == 0 ? "the fastest signal speed |u| + c of the state overflows" : (h < 0 ? "a cell of negative width" : "the CFL bound is infinite")), hint);
  }
  /* TSAdapt raised the step above the CFL bound (more than its 1% to land on the final time) */
  if (PetscUnlikely(pic->bnd.hcfl > 0 && h > 1.01 * pic->bnd.hcfl * (1 + 1e-12))) {
    const char *tpre;
    PetscCall(PetscObjectGetOptionsPrefix((PetscObject)ts, &tpre));
    pic->stepfailed = (PetscBool)(ts->steps > 0);
    SETERRQ(comm, PETSC_ERR_ARG_OUTOFRANGE, "step %" PetscInt_FMT " at t = %g: the time step %g is above the CFL bound %g of the state, so the step would be unstable: lower -%sts_adapt_dt_min (now %g)", ts->steps, (double)t, (double)h, (double)pic->bnd.hcfl, tpre ? tpre : "", (double)ts->adapt->dt_min);
  }
  /* the steps still needed at this dt, unless -pic_ts_max_steps ends the run sooner */
  need = ts->steps + (tf - t) / h;
  if (PetscUnlikely(PetscMin(need, (PetscReal)ts->max_steps) > pic->bnd.maxsteps && !last)) {
    char about[64];
    pic->stepfailed = (PetscBool)(ts->steps > 0);
    PetscCall(BoundsHint(pic, ts, PETSC_FALSE, hint, sizeof(hint)));
    if (PetscIsInfOrNanReal(need) || need > 1e300) PetscCall(PetscStrncpy(about, "more than 1e+300", sizeof(about)));
    else PetscCall(PetscSNPrintf(about, sizeof(about), "about %.3g", (double)need));
    SETERRQ(comm, PETSC_ERR_NOT_CONVERGED, "step %" PetscInt_FMT " at t = %g: dt = %g (fastest signal speed %.3g) would need %s steps to reach the final time %g, more than -pic_max_steps_needed %g: %s, or raise -pic_max_steps_needed", ts->steps, (double)t, (double)h, (double)S, about, (double)tf,
            (double)pic->bnd.maxsteps, hint);
  }
  if (PetscUnlikely(h < pic->bnd.dtminfrac * tf && !last)) {
    pic->stepfailed = (PetscBool)(ts->steps > 0);
    PetscCall(BoundsHint(pic, ts, PETSC_FALSE, hint, sizeof(hint)));
    SETERRQ(comm, PETSC_ERR_NOT_CONVERGED, "step %" PetscInt_FMT " at t = %g: dt = %g (fastest signal speed %.3g) is below -pic_dt_min_fraction %g of the final time %g: %s, or lower -pic_dt_min_fraction", ts->steps, (double)t, (double)h, (double)S, (double)pic->bnd.dtminfrac, (double)tf, hint);
  }
  PetscFunctionReturn(0);
}

static const char *SignalName(int sig)
{
  return sig == SIGINT ? "SIGINT" : (sig == SIGTERM ? "SIGTERM" : (sig == SIGHUP ? "SIGHUP" : "a signal"));
}

static PetscErrorCode TSStep_PIC(TS ts)
{
  PIC       pic;
  PetscReal h   = ts->time_step, next_h, hcfl;
  PetscBool ok  = PETSC_FALSE, accept, landing;
  PetscInt  bad = -1;
  int       sig = 0;

  PetscFunctionBegin;
  PetscCall(TSGetApplicationContext(ts, &pic));
  /* TSAdapt matches the final time from the second step on; the first step is ours to clip */
  if (ts->exact_final_time == TS_EXACTFINALTIME_MATCHSTEP && ts->ptime + h > ts->max_time) h = ts->max_time - ts->ptime;
  PetscCall(PICSeriesClipStep(pic, ts->ptime, &h, &landing)); /* -pic_output_exact_times */
  PetscCall(CheckStepBounds(pic, ts, h, landing));
  for (PetscInt reject = 0;; reject++) {
    PetscCall((*pic->scheme.ops.trystep)(pic, h, &ok, &bad));
    PetscCall(PICTestFaultStep(pic, reject, &ok, &bad));
    if (ok) break;
    ts->reject++;
    pic->diag.nretry++;
    PetscCall(PetscInfo(ts, "step %" PetscInt_FMT ": %s in cell %" PetscInt_FMT " with dt %g; retrying with dt %g\n", ts->steps, PICBadNames[pic->badwhat], bad, (double)h, (double)(0.5 * h)));
    /* said by -pic_ts_adapt_monitor, and by -pic_ts_monitor (or any other monitor) too */
    if (ts->adapt->monitor) PetscCall(PetscViewerASCIIPrintf(ts->adapt->monitor, "    TSPIC step %3" PetscInt_FMT " rejected: %s in cell %" PetscInt_FMT " at dt=%-10.3e, retry with dt=%-10.3e\n", ts->steps, PICBadNames[pic->badwhat], bad, (double)h, (double)(0.5 * h)));
    else if (ts->numbermonitors) PetscCall(PetscPrintf(PetscObjectComm((PetscObject)ts), "%" PetscInt_FMT " TS step rejected: %s in cell %" PetscInt_FMT " at dt %g, retried with dt %g\n", ts->steps, PICBadNames[pic->badwhat], bad, (double)h, (double)(0.5 * h)));
    /* a signal stops the run after this attempt, on every rank: nothing has changed since the
       last step, whose state PICSolve() writes to the checkpoint */
    PetscCall(PICTestRetryHook(pic));
    PetscCall(PICSignalAgreed(pic, &sig));
    if (sig) {
      pic->sig.signalled = sig;
      SETERRQ(PetscObjectComm((PetscObject)ts), PETSC_ERR_SIG, "interrupted by %s while retrying a failed step after step %" PetscInt_FMT " (t = %g)", SignalName(sig), ts->steps, (double)ts->ptime);
    }
    if (reject >= ts->max_reject) {
      /* collective (ok is agreed by a reduction): PICSolve() may write the last good state */
      pic->stepfailed = PETSC_TRUE;
      SETERRQ(PetscObjectComm((PetscObject)ts), PETSC_ERR_NOT_CONVERGED, "step %" PetscInt_FMT " at t = %g: %s in cell %" PetscInt_FMT " after %" PetscInt_FMT " halvings of the time step (dt %g); raise -pic_visc_linear/-pic_visc_quadratic, lower -pic_cfl%s",
              ts->steps, (double)ts->ptime, PICBadNames[pic->badwhat], bad, ts->max_reject, (double)h, ts->max_reject < PIC_MAX_REJECT_CAP ? " or raise -pic_ts_max_reject" : "");
    }
    if (0.5 * h < pic->bnd.dtminfrac * ts->max_time) {
      pic->stepfailed = PETSC_TRUE;
      SETERRQ(PetscObjectComm((PetscObject)ts), PETSC_ERR_NOT_CONVERGED, "step %" PetscInt_FMT " at t = %g: %s in cell %" PetscInt_FMT " after %" PetscInt_FMT " halvings of the time step (dt %g): another would go below -pic_dt_min_fraction %g of the final time %g; raise -pic_visc_linear/-pic_visc_quadratic, lower -pic_cfl or lower -pic_dt_min_fraction",
              ts->steps, (double)ts->ptime, PICBadNames[pic->badwhat], bad, reject, (double)h, (double)pic->bnd.dtminfrac, (double)ts->max_time);
    }
    h *= 0.5;
  }
  ts->time_step = h;
  if (pic->scheme.ops.finish) PetscCall((*pic->scheme.ops.finish)(pic, h)); /* a scheme without one (lagrange) counts its zone-steps itself */
  /* the scheme's work after a complete step (the particle method: regrids, resampling, load
     balance) */
  if (pic->scheme.ops.poststep) PetscCall((*pic->scheme.ops.poststep)(pic, ts->steps + 1));
  if (pic->scheme.ops.tocells) pic->cellsstale = PETSC_TRUE;

  /* no TSAdapt candidates: TSADAPTCFL then takes the scheme's CFL coefficient as 1. The
     reduction of the CFL bound is the one TSADAPTCFL would make (it keeps the result). */
  PetscCall(TSSetCFLTimeLocal(ts, pic->dtcfl));
  PetscCall(TSGetCFLTime(ts, &hcfl));
  pic->bnd.hcfl = hcfl;
  /* a bound of 0 or NaN is not a step: the next step stops on it (TSAdapt would raise a PETSc
     error that names nothing) */
  if (PetscUnlikely(PetscIsInfOrNanReal(hcfl) || hcfl <= 0)) next_h = hcfl;
  else PetscCall(TSAdaptChoose(ts->adapt, ts, h, NULL, &next_h, &accept));
  ts->ptime += h;
  PICSeriesLanded(pic, &ts->ptime); /* exactly on an output time it was shortened to end on */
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
  if (iascii && pic) PetscCall(PetscViewerASCIIPrintf(viewer, "  PIC step: scheme %s, %s interpolation, CFL %g, retries so far %" PetscInt_FMT "\n", pic->scheme.name, pic->interp.name, (double)pic->cfl, pic->diag.nretry));
  if (iascii && pic) PetscCall(PetscViewerASCIIPrintf(viewer, "  PIC bounds: at most %g steps needed (-pic_max_steps_needed), no step below %g of the final time (-pic_dt_min_fraction)\n", (double)pic->bnd.maxsteps, (double)pic->bnd.dtminfrac));
  PetscFunctionReturn(0);
}

static PetscErrorCode TSSetUp_PIC(TS ts)
{
  PetscFunctionBegin;
  PetscCall(CheckMaxReject(ts)); /* before anything runs */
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

/* -pic_ts_monitor_frequency N. PETSc 3.18 reads it (ts->monitorFrequency) but its default
   monitor (-pic_ts_monitor) prints every step all the same: the monitor lines of the options
   (-pic_ts_monitor, -pic_monitor_totals, -pic_monitor_extrema) are due at every N-th step and at
   the last one (TSStep() has set the reason then), monitors of a host's every step. */
PetscBool PICTSMonitorDue(TS ts, PetscInt step)
{
  return (PetscBool)(ts->monitorFrequency <= 1 || step % ts->monitorFrequency == 0 || ts->reason != TS_CONVERGED_ITERATING);
}

static PetscErrorCode TSMonitorDefault_PIC(TS ts, PetscInt step, PetscReal t, Vec u, void *vf)
{
  PetscFunctionBegin;
  if (PICTSMonitorDue(ts, step)) PetscCall(TSMonitorDefault(ts, step, t, u, (PetscViewerAndFormat *)vf));
  PetscFunctionReturn(0);
}

/* After TSSetFromOptions(): PETSc's default monitor replaced by TSMonitorDefault_PIC, once (a
   second TSSetFromOptions() adds the default monitor again: that copy is dropped, as TSMonitorSet()
   drops a monitor identical to one it has) */
PetscErrorCode PICTSMonitorFrequencySet(TS ts)
{
  PetscErrorCode (*const deflt)(TS, PetscInt, PetscReal, Vec, void *) = (PetscErrorCode(*)(TS, PetscInt, PetscReal, Vec, void *))TSMonitorDefault;

  PetscFunctionBegin;
  for (PetscInt i = 0; i < ts->numbermonitors; i++) {
    PetscBool identical = PETSC_FALSE;
    if (ts->monitor[i] != deflt) continue;
    for (PetscInt j = 0; j < ts->numbermonitors && !identical; j++)
      if (ts->monitor[j] == TSMonitorDefault_PIC) PetscCall(PetscMonitorCompare((PetscErrorCode(*)(void))(void (*)(void))deflt, ts->monitorcontext[i], ts->monitordestroy[i], (PetscErrorCode(*)(void))(void (*)(void))deflt, ts->monitorcontext[j], ts->monitordestroy[j], &identical));
    if (!identical) {
      ts->monitor[i] = TSMonitorDefault_PIC;
      continue;
    }
    if (ts->monitordestroy[i]) PetscCall((*ts->monitordestroy[i])(&ts->monitorcontext[i]));
    for (PetscInt k = i; k + 1 < ts->numbermonitors; k++) {
      ts->monitor[k]        = ts->monitor[k + 1];
      ts->monitorcontext[k] = ts->monitorcontext[k + 1];
      ts->monitordestroy[k] = ts->monitordestroy[k + 1];
    }
    ts->numbermonitors--;
    i--;
  }
  PetscFunctionReturn(0);
}

/*MC
   TSPIC - "pic": one particle-in-cell step of a PIC object per time step

   The PIC object owns the TS and sets itself as its application context. The default
   adaptor is TSADAPTCFL, with no step limits (-ts_adapt_dt_min 0, -ts_adapt_dt_max the largest
   real) unless given: the CFL bound is never raised or cut silently.

   Level: intermediate

.seealso: PICGetTS(), PICSolve()
M*/
PETSC_INTERN PetscErrorCode TSCreate_PIC(TS ts)
{
  TSAdapt adapt;

  PetscFunctionBegin;
  ts->ops->step          = TSStep_PIC;
  ts->ops->view          = TSView_PIC;
  ts->ops->setup         = TSSetUp_PIC;
  ts->ops->reset         = TSReset_PIC;
  ts->ops->destroy       = TSDestroy_PIC;
  ts->default_adapt_type = TSADAPTCFL;
  ts->usessnes           = PETSC_FALSE;
  PetscCall(TSGetAdapt(ts, &adapt));
  PetscCall(TSAdaptSetStepLimits(adapt, 0.0, PETSC_MAX_REAL));
  PetscFunctionReturn(0);
}
