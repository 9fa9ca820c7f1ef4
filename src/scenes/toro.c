/*
   toro1 ... toro5 - the five Riemann problems with which E. F. Toro tests his schemes (Riemann
   Solvers and Numerical Methods for Fluid Dynamics, 3rd ed., Springer 2009: the tests of
   section 6.4 and of the later chapters, solved exactly as in section 4.3.3; tests 2, 3 and 4
   are tests 2, 3 and 5 of Table 4.1). Domain [0, 1], gamma 1.4, 200 cells, exact solution by
   PICRiemannSample():

$  toro1: L (1, 0.75, 1)                  R (0.125, 0, 0.1)            x0 0.3  t 0.2
$         Sod's problem with a sonic point in the left rarefaction (entropy fix test)
$  toro2: L (1, -2, 0.4)                  R (1, 2, 0.4)                x0 0.5  t 0.15
$         the "123 problem": two strong rarefactions and a near-vacuum between them
$  toro3: L (1, 0, 1000)                  R (1, 0, 0.01)               x0 0.5  t 0.012
$         the left half of Woodward and Colella's blast wave: a very strong shock
$  toro4: L (5.99924, 19.5975, 460.894)   R (5.99242, -6.19633, 46.0950) x0 0.4 t 0.035
$         collision of the two shocks of toro3 and its mirror image: three strong waves
$  toro5: L (1, -19.59745, 1000)          R (1, -19.59745, 0.01)       x0 0.8  t 0.012
$         toro3 in a frame moving with its contact: a strong shock and a stationary contact

   Star states (pressure, velocity, densities left and right of the contact), as computed by
   PICRiemannStar() and by an independent solver (toro2-toro4 as in Toro's Table 4.2):
   toro1 0.46629, 1.36091, 0.57987, 0.33970; toro2 0.00189, 0, 0.02185, 0.02185;
   toro3 460.894, 19.5975, 0.57506, 5.99924; toro4 1691.65, 8.68977, 14.2823, 31.0426;
   toro5 460.894, 0 (1.4e-6), 0.57506, 5.99924. No wave reaches an end by the final time.

   Ends: open, as in Toro's transmissive boundaries. An end through which the adjacent initial
   state flows in (toro1 and toro4 at the left, toro4 and toro5 at the right) is an inflow end
   that feeds in that state; the others are outflow ends. Particles that leave are gone, and
   nothing enters an outflow end, so an outflow end there would open a spurious rarefaction.

   Viscosity: (0.5, 2) for the tests with shocks. toro2 has no shock, only expansion, where the
   viscosity (14)-(15) is zero anyway: it is switched off there, so it acts neither on the
   particle noise nor at the initial jump in velocity (an expansion), and the rarefactions are
   computed as the scheme alone gives them.
*/
#include "shocktube.h"

typedef struct {
  PICPrimitive L, R;
  PetscReal    x0, tfinal, nu, mu;
} ToroTest;

static const ToroTest ToroTests[5] = {
  {{1.0, 0.75, 1.0}, {0.125, 0.0, 0.1}, 0.3, 0.2, 0.5, 2.0},
  {{1.0, -2.0, 0.4}, {1.0, 2.0, 0.4}, 0.5, 0.15, 0.0, 0.0},
  {{1.0, 0.0, 1000.0}, {1.0, 0.0, 0.01}, 0.5, 0.012, 0.5, 2.0},
  {{5.99924, 19.5975, 460.894}, {5.99242, -6.19633, 46.0950}, 0.4, 0.035, 0.5, 2.0},
  {{1.0, -19.59745, 1000.0}, {1.0, -19.59745, 0.01}, 0.8, 0.012, 0.5, 2.0}};

static PetscErrorCode ToroCreate(PIC pic, PetscInt k)
{
  const ToroTest *T     = &ToroTests[k];
  const PetscReal wl[3] = {T->L.rho, T->L.u, T->L.p}, wr[3] = {T->R.rho, T->R.u, T->R.p};
  const PICBCType left  = T->L.u > 0 ? PIC_BC_INFLOW : PIC_BC_OUTFLOW;
  const PICBCType right = T->R.u < 0 ? PIC_BC_INFLOW : PIC_BC_OUTFLOW;

  PetscFunctionBegin;
  PetscCall(PICSetDomain(pic, 0.0, 1.0));
  PetscCall(PICSetFinalTime(pic, T->tfinal));
  PetscCall(PICSetGamma(pic, 1.4));
  PetscCall(PICSetCells(pic, 200));
  PetscCall(PICSetViscosity(pic, T->nu, T->mu));
  PetscCall(PICSetInflowState(pic, 0, wl));
  PetscCall(PICSetInflowState(pic, 1, wr));
  PetscCall(PICSetBoundary(pic, left, right));
  PetscCall(PICSceneSetShockTube(pic, T->L, T->R, T->x0));
  PetscFunctionReturn(0);
}

PetscErrorCode PICSceneCreate_Toro1(PIC pic)
{
  PetscFunctionBegin;
  PetscCall(ToroCreate(pic, 0));
  PetscFunctionReturn(0);
}

PetscErrorCode PICSceneCreate_Toro2(PIC pic)
{
  PetscFunctionBegin;
  PetscCall(ToroCreate(pic, 1));
  PetscFunctionReturn(0);
}

PetscErrorCode PICSceneCreate_Toro3(PIC pic)
{
  PetscFunctionBegin;
  PetscCall(ToroCreate(pic, 2));
  PetscFunctionReturn(0);
}

PetscErrorCode PICSceneCreate_Toro4(PIC pic)
{
  PetscFunctionBegin;
  PetscCall(ToroCreate(pic, 3));
  PetscFunctionReturn(0);
}

PetscErrorCode PICSceneCreate_Toro5(PIC pic)
{
  PetscFunctionBegin;
  PetscCall(ToroCreate(pic, 4));
  PetscFunctionReturn(0);
}
