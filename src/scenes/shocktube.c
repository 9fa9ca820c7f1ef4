/* Shared by the shock-tube scenes: a Riemann problem (left and right states, discontinuity at
   x0) with its exact solution from PICRiemannSample(). */
#include "shocktube.h"

static PetscErrorCode ShockTubeInitial(PIC pic, PetscInt n, const PetscReal x[], PetscReal rho[], PetscReal u[], PetscReal e[], void *ctx)
{
  PICShockTube *st = (PICShockTube *)ctx;
  PetscReal     g;

  PetscFunctionBegin;
  PetscCall(PICGetGamma(pic, &g));
  for (PetscInt k = 0; k < n; k++) {
    const PICPrimitive *w = x[k] < st->x0 ? &st->L : &st->R;
    rho[k]                = w->rho;
    u[k]                  = w->rho > 0 ? w->u : 0.0;
    e[k]                  = w->rho > 0 ? w->p / ((g - 1.0) * w->rho) : 0.0;
  }
  PetscFunctionReturn(0);
}

static PetscErrorCode ShockTubeExact(PIC pic, PetscReal t, PetscInt n, const PetscReal x[], PetscReal rho[], PetscReal u[], PetscReal p[], void *ctx)
{
  PICShockTube *st = (PICShockTube *)ctx;
  PetscReal     g;

  PetscFunctionBegin;
  PetscCall(PICGetGamma(pic, &g));
  PetscCall(PICRiemannSample(g, st->L, st->R, st->x0, t, n, x, rho, u, p));
  PetscFunctionReturn(0);
}

static PetscErrorCode ShockTubeDestroy(void *ctx)
{
  PetscFunctionBegin;
  PetscCall(PetscFree(ctx));
  PetscFunctionReturn(0);
}

PetscErrorCode PICSceneSetShockTube(PIC pic, PICPrimitive L, PICPrimitive R, PetscReal x0)
{
  PICShockTube *st;

  PetscFunctionBegin;
  PetscCall(PetscNew(&st));
  st->L  = L;
  st->R  = R;
  st->x0 = x0;
  PetscCall(PICSceneSetInitial(pic, ShockTubeInitial, st));
  PetscCall(PICSceneSetExact(pic, ShockTubeExact, st));
  PetscCall(PICSceneSetDestroy(pic, ShockTubeDestroy));
  PetscFunctionReturn(0);
}
