/*
   Exact solution of the Riemann problem for the 1D Euler equations of an ideal gas,
   p = (gamma - 1) rho e, vacuum included: E. F. Toro, "Riemann Solvers and Numerical Methods
   for Fluid Dynamics", chapter 4 (sections 4.2-4.6).

   A vacuum state has rho = 0 (and then p = 0; its u is ignored). A state with rho > 0, p = 0
   is a cold gas: its sound speed is zero and it can only be shocked or left alone.
*/
#include <petscsys.h>
#include <picgas.h>

#define RIEMANN_TOL     1e-14
#define RIEMANN_MAX_ITS 100

static PetscReal SoundSpeed(PetscReal g, PICPrimitive W)
{
  return W.rho > 0 ? PetscSqrtReal(g * W.p / W.rho) : 0;
}

static PetscErrorCode CheckInput(PetscReal g, PICPrimitive W, const char side[])
{
  PetscFunctionBegin;
  PetscCheck(!PetscIsInfOrNanReal(g) && g > 1, PETSC_COMM_SELF, PETSC_ERR_ARG_OUTOFRANGE, "gamma = %g is not allowed: it must be finite and > 1", (double)g);
  PetscCheck(!PetscIsInfOrNanReal(W.rho) && !PetscIsInfOrNanReal(W.u) && !PetscIsInfOrNanReal(W.p), PETSC_COMM_SELF, PETSC_ERR_ARG_OUTOFRANGE, "%s state (rho, u, p) = (%g, %g, %g) is not finite", side, (double)W.rho, (double)W.u, (double)W.p);
  PetscCheck(W.rho >= 0 && W.p >= 0, PETSC_COMM_SELF, PETSC_ERR_ARG_OUTOFRANGE, "%s state has rho = %g, p = %g: both must be >= 0", side, (double)W.rho, (double)W.p);
  PetscCheck(W.rho > 0 || W.p == 0, PETSC_COMM_SELF, PETSC_ERR_ARG_OUTOFRANGE, "%s state is a vacuum (rho = 0) with p = %g: a vacuum must have p = 0", side, (double)W.p);
  PetscFunctionReturn(0);
}

/* Toro (4.6)-(4.7), (4.37): f_K(p) and f_K'(p) for the wave facing state K */
static void PressureFunction(PetscReal g, PetscReal p, PICPrimitive K, PetscReal cK, PetscReal *f, PetscReal *df)
{
  if (p > K.p) { /* shock; sqrt(A/(p+B)) written so that it neither overflows nor underflows */
    const PetscReal B = (g - 1) / (g + 1) * K.p, q = PetscSqrtReal(2 / ((g + 1) * K.rho)) / PetscSqrtReal(p + B);

    *f  = (p - K.p) * q;
    *df = q * (1 - 0.5 * (p - K.p) / (p + B));
  } else { /* rarefaction, here K.p >= p >= 0 */
    const PetscReal r = K.p > 0 ? p / K.p : 1;

    *f  = 2 * cK / (g - 1) * (PetscPowReal(r, (g - 1) / (2 * g)) - 1);
    *df = PetscPowReal(r, -(g + 1) / (2 * g)) / (K.rho * cK);
  }
}

/* Toro sections 4.3 and 9.5: adaptive PVRS / two-rarefaction (ptr) / two-shock guess */
static PetscReal InitialGuess(PetscReal g, PICPrimitive L, PICPrimitive R, PetscReal cL, PetscReal cR, PetscReal ptr)
{
  const PetscReal du = R.u - L.u, pmin = PetscMin(L.p, R.p), pmax = PetscMax(L.p, R.p);
  const PetscReal AL = 2 / ((g + 1) * L.rho), AR = 2 / ((g + 1) * R.rho), G = (g - 1) / (g + 1);
  const PetscReal ppv = PetscMax(0, 0.5 * (L.p + R.p) - 0.125 * du * (L.rho + R.rho) * (cL + cR));
  PetscReal       p0, ph, gL, gR;

  if (pmax == 0) return PetscSqr(du / (PetscSqrtReal(AL) + PetscSqrtReal(AR))); /* two cold gases colliding: exact */
  if (pmin > 0 && pmax <= 2 * pmin && ppv >= pmin && ppv <= pmax) return ppv;
  if (pmin > 0 && ppv < pmin) return ptr;
  ph = PetscMax(ppv, pmin > 0 ? pmin : pmax); /* two shocks, linearised about ph */
  gL = PetscSqrtReal(AL / (ph + G * L.p));
  gR = PetscSqrtReal(AR / (ph + G * R.p));
  p0 = (gL * L.p + gR * R.p - du) / (gL + gR);
  return p0 > 0 ? p0 : 1e-6 * ph;
}

/* Star state; *vacuum is PETSC_TRUE (and *ps = 0) for the three vacuum cases of Toro 4.6 */
static PetscErrorCode StarState(PetscReal g, PICPrimitive L, PICPrimitive R, PetscReal *ps, PetscReal *us, PetscBool *vacuum)
{
  const PetscReal cL = SoundSpeed(g, L), cR = SoundSpeed(g, R), du = R.u - L.u, z = (g - 1) / (2 * g);
  PetscReal       p, pn, fL, fR, dfL, dfR, f, roundoff, change = 1, ptr = 0;
  PetscInt        it;
  PetscBool       done;

  PetscFunctionBegin;
  *ps     = 0;
  *vacuum = PETSC_TRUE;
  if (L.rho == 0 && R.rho == 0) *us = 0;
  else if (R.rho == 0) *us = L.u + 2 * cL / (g - 1);                                                     /* front of the gas on the left */
  else if (L.rho == 0) *us = R.u - 2 * cR / (g - 1);                                                     /* front of the gas on the right */
  else if (2 * (cL + cR) / (g - 1) <= du) *us = 0.5 * (L.u + 2 * cL / (g - 1) + R.u - 2 * cR / (g - 1)); /* generated vacuum */
  else *vacuum = PETSC_FALSE;
  if (*vacuum) PetscFunctionReturn(0);

  if (L.p > 0 && R.p > 0) {                                                                       /* two-rarefaction solution (Toro 4.3), exact if it is <= min(pL, pR) */
    const PetscReal yL = (cL + cR - 0.5 * (g - 1) * du) / (cL + cR * PetscPowReal(L.p / R.p, z)); /* (ptr / pL)^z */

    ptr = L.p * PetscPowReal(yL, 1 / z);
    if (ptr <= PetscMin(L.p, R.p)) { /* u* from yL, yR stays exact when ptr underflows */
      *ps = ptr;
      *us = 0.5 * (L.u + R.u) + (cL * (1 - yL) - cR * (1 - yL * PetscPowReal(L.p / R.p, z))) / (g - 1);
      PetscFunctionReturn(0);
    }
  }
  p = InitialGuess(g, L, R, cL, cR, ptr);
  for (it = 0, done = PETSC_FALSE; it < RIEMANN_MAX_ITS && !done; it++) {
    PressureFunction(g, p, L, cL, &fL, &dfL);
    PressureFunction(g, p, R, cR, &fR, &dfR);
    f  = fL + fR + du;
    pn = p - f / (dfL + dfR);
    /* f is increasing and concave in p, so an overshoot below 0 comes from p > p*: then take the
       Newton step in y = p^z instead, in which the rarefaction branches are linear */
    if (pn <= 0) pn = p * PetscPowReal(PetscMax(1 - z * f / (p * (dfL + dfR)), 1e-3), 1 / z);
    change = 2 * PetscAbsReal(pn - p) / (pn + p);
    /* stop on the relative change, when the residual is at round-off level and cannot improve, or
       when p* underflows (then p* = 0 to double precision, while u* is still accurate) */
    roundoff = 8 * PETSC_MACHINE_EPSILON * (PetscAbsReal(fL) + PetscAbsReal(fR) + PetscAbsReal(du) + 2 * (cL + cR) / (g - 1));
    done     = (PetscBool)(!PetscIsInfOrNanReal(f) && (change <= RIEMANN_TOL || pn == 0 || PetscAbsReal(f) <= roundoff));
    p        = pn;
  }
  PetscCheck(done, PETSC_COMM_SELF, PETSC_ERR_NOT_CONVERGED, "Newton iteration for the star pressure did not converge in %d iterations (last p = %g, relative change %g) for L = (%g, %g, %g), R = (%g, %g, %g)", RIEMANN_MAX_ITS, (double)p, (double)change, (double)L.rho, (double)L.u, (double)L.p, (double)R.rho, (double)R.u, (double)R.p);
  PressureFunction(g, p, L, cL, &fL, &dfL);
  PressureFunction(g, p, R, cR, &fR, &dfR);
  *ps = p;
  /* u* from a cold side if there is one: exact even when p* underflows, as it can only then */
  *us = L.p == 0 ? L.u - fL : (R.p == 0 ? R.u + fR : 0.5 * (L.u + R.u) + 0.5 * (fR - fL));
  PetscFunctionReturn(0);
}

/* Solution at speed S = x/t on the left of the contact (Toro 4.5); with vacuum the left gas
   ends in a rarefaction whose tail is the vacuum front uL + 2cL/(g-1) (Toro 4.6) */
static void SampleLeft(PetscReal g, PICPrimitive L, PetscReal ps, PetscReal us, PetscBool vacuum, PetscReal S, PICPrimitive *W)
{
  const PetscReal cL = SoundSpeed(g, L), G = (g - 1) / (g + 1), r = L.p > 0 ? ps / L.p : 1;
  PetscReal       stail, sfan;

  if (L.rho == 0) { /* vacuum state */
    W->rho = W->u = W->p = 0;
    return;
  }
  if (!vacuum && ps > L.p) { /* shock, speed from the mass flux Q_L = sqrt((p* + B_L)/A_L) */
    const PetscReal SL = L.u - PetscSqrtReal(0.5 * (g + 1) * L.rho * (ps + G * L.p)) / L.rho;

    if (S < SL) *W = L;
    else {
      W->rho = L.rho * (ps + G * L.p) / (G * ps + L.p);
      W->u   = us;
      W->p   = ps;
    }
    return;
  }
  stail = vacuum ? L.u + 2 * cL / (g - 1) : us - cL * PetscPowReal(r, (g - 1) / (2 * g));
  if (S < L.u - cL) *W = L;
  else if (S < stail) { /* inside the fan, Toro (4.56) */
    sfan   = 2 / (g + 1) + G / cL * (L.u - S);
    W->rho = L.rho * PetscPowReal(sfan, 2 / (g - 1));
    W->u   = 2 / (g + 1) * (cL + 0.5 * (g - 1) * L.u + S);
    W->p   = L.p * PetscPowReal(sfan, 2 * g / (g - 1));
  } else if (vacuum) W->rho = W->u = W->p = 0;
  else {
    W->rho = L.rho * PetscPowReal(r, 1 / g);
    W->u   = us;
    W->p   = ps;
  }
}

/*@
   PICRiemannStar - star-region pressure and velocity of the exact Riemann problem for an ideal gas

   Not collective

   Input Parameters:
+  gamma - ratio of specific heats, > 1
.  L     - left state (rho, u, p), rho >= 0, p >= 0, p = 0 if rho = 0
-  R     - right state, same conditions

   Output Parameters:
+  pstar - pressure between the two nonlinear waves
-  ustar - velocity of the contact

   Notes:
   When both waves are rarefactions the closed form is used. Otherwise Newton's method on Toro's
   pressure function (4.5) from the adaptive PVRS / two-rarefaction / two-shock guess, to a
   relative change of 1e-14 (or a residual at round-off level), at most 100 iterations;
   PETSC_ERR_NOT_CONVERGED otherwise. Close to vacuum p* is ill-conditioned and may underflow
   to 0; ustar stays accurate. In the vacuum cases pstar = 0 and ustar is the
   speed of the vacuum front: uL + 2cL/(gamma-1) for a right vacuum, uR - 2cR/(gamma-1) for a left
   vacuum, the average of the two fronts for vacuum generated in the middle
   (2cL/(gamma-1) + 2cR/(gamma-1) <= uR - uL), and 0 if both states are vacuum.

   Level: intermediate

.seealso: `PICRiemannSample()`
@*/
PetscErrorCode PICRiemannStar(PetscReal gamma, PICPrimitive L, PICPrimitive R, PetscReal *pstar, PetscReal *ustar)
{
  PetscBool vacuum;

  PetscFunctionBegin;
  PetscCheck(pstar && ustar, PETSC_COMM_SELF, PETSC_ERR_ARG_NULL, "pstar and ustar must not be NULL");
  PetscCall(CheckInput(gamma, L, "Left"));
  PetscCall(CheckInput(gamma, R, "Right"));
  PetscCall(StarState(gamma, L, R, pstar, ustar, &vacuum));
  PetscFunctionReturn(0);
}

/*@
   PICRiemannSample - the exact self-similar solution of a Riemann problem at given points and time

   Not collective

   Input Parameters:
+  gamma - ratio of specific heats, > 1
.  L     - state for x < x0 at t = 0 (rho >= 0, p >= 0, p = 0 if rho = 0)
.  R     - state for x >= x0 at t = 0
.  x0    - initial position of the discontinuity
.  t     - time, >= 0
.  n     - number of points, >= 0
-  x     - the points

   Output Parameters:
+  rho - density at x[]
.  u   - velocity at x[]
-  p   - pressure at x[]

   Notes:
   At t = 0 the initial state is returned: L for x < x0, R for x >= x0. Points in vacuum get
   rho = u = p = 0 (the velocity of a vacuum is undefined; 0 is returned). See PICRiemannStar()
   for the star state and the vacuum cases.

   Level: intermediate

.seealso: `PICRiemannStar()`
@*/
PetscErrorCode PICRiemannSample(PetscReal gamma, PICPrimitive L, PICPrimitive R, PetscReal x0, PetscReal t, PetscInt n, const PetscReal x[], PetscReal rho[], PetscReal u[], PetscReal p[])
{
  PetscReal    ps, us;
  PetscBool    vacuum;
  PICPrimitive W, Lm = {R.rho, -R.u, R.p}; /* the right side, mirrored x -> -x */

  PetscFunctionBegin;
  PetscCall(CheckInput(gamma, L, "Left"));
  PetscCall(CheckInput(gamma, R, "Right"));
  PetscCheck(!PetscIsInfOrNanReal(x0), PETSC_COMM_SELF, PETSC_ERR_ARG_OUTOFRANGE, "x0 = %g must be finite", (double)x0);
  PetscCheck(!PetscIsInfOrNanReal(t) && t >= 0, PETSC_COMM_SELF, PETSC_ERR_ARG_OUTOFRANGE, "t = %g is not allowed: it must be finite and >= 0", (double)t);
  PetscCheck(n >= 0, PETSC_COMM_SELF, PETSC_ERR_ARG_OUTOFRANGE, "n = %" PetscInt_FMT " points: it must be >= 0", n);
  PetscCheck(n == 0 || (x && rho && u && p), PETSC_COMM_SELF, PETSC_ERR_ARG_NULL, "x, rho, u and p must not be NULL when n > 0");
  PetscCall(StarState(gamma, L, R, &ps, &us, &vacuum));
  for (PetscInt i = 0; i < n; i++) {
    PetscCheck(!PetscIsInfOrNanReal(x[i]), PETSC_COMM_SELF, PETSC_ERR_ARG_OUTOFRANGE, "x[%" PetscInt_FMT "] = %g must be finite", i, (double)x[i]);
    if (t == 0) W = x[i] < x0 ? L : R;
    else {
      const PetscReal S = (x[i] - x0) / t;

      if (S < us) SampleLeft(gamma, L, ps, us, vacuum, S, &W);
      else {
        SampleLeft(gamma, Lm, ps, -us, vacuum, -S, &W);
        W.u = -W.u;
      }
    }
    if (W.rho == 0) W.u = 0; /* vacuum */
    rho[i] = W.rho;
    u[i]   = W.u;
    p[i]   = W.p;
  }
  PetscFunctionReturn(0);
}
