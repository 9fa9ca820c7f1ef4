/*
   The artificial-viscosity registry (-pic_visc_type). The built-in "standard" viscosity
   (13)-(15) is evaluated inline in the cell loops of src/schemes/pic/euler.c and src/schemes/lagrange/lagrange.c; a registered one
   is a routine on the arrays of the gas cells of a pass, called once per pass.
*/
#include "../picimpl.h"

PetscFunctionList PICViscosityList              = NULL;
PetscBool         PICViscosityRegisterAllCalled = PETSC_FALSE;

/*@C
   PICViscosityRegister - adds an artificial viscosity that -pic_visc_type and
   PICSetViscosityType() can choose

   Not Collective

   Input Parameters:
+  name - its name
-  create - routine that calls PICViscositySetFunction() (and PICViscositySetDestroy())

   Level: advanced

.seealso: PICViscositySetFunction(), PICSetViscosity()
@*/
PetscErrorCode PICViscosityRegister(const char name[], PetscErrorCode (*create)(PIC))
{
  PetscFunctionBegin;
  PetscCall(PICInitializePackage());
  PetscCall(PetscFunctionListAdd(&PICViscosityList, name, create));
  PetscFunctionReturn(0);
}

/* the built-ins: one file each (adding one is a file, its prototype here and its line below) */
PETSC_INTERN PetscErrorCode PICViscosityCreate_Standard(PIC);
PETSC_INTERN PetscErrorCode PICViscosityCreate_None(PIC);

PetscErrorCode PICViscosityRegisterAll(void)
{
  PetscFunctionBegin;
  if (PICViscosityRegisterAllCalled) PetscFunctionReturn(0);
  PICViscosityRegisterAllCalled = PETSC_TRUE;
  PetscCall(PetscFunctionListAdd(&PICViscosityList, "standard", PICViscosityCreate_Standard));
  PetscCall(PetscFunctionListAdd(&PICViscosityList, "none", PICViscosityCreate_None));
  PetscFunctionReturn(0);
}

/*@C
   PICSetViscosityType - chooses the artificial viscosity by its registered name

   Logically Collective; before PICSetUp()

   Input Parameters:
+  pic - the object
-  name - "standard" ((13)-(15): w = 0.5 nu rho c (|D| - D) + 0.5 mu rho |D| (|D| - D), with
          -pic_visc_linear nu and -pic_visc_quadratic mu), "none" or a name registered with
          PICViscosityRegister()

   Options Database Key:
.  -pic_visc_type <name> - the viscosity

   Level: intermediate

.seealso: PICViscosityRegister(), PICSetViscosity()
@*/
PetscErrorCode PICSetViscosityType(PIC pic, const char name[])
{
  PetscErrorCode (*create)(PIC) = NULL;

  PetscFunctionBegin;
  PetscValidHeaderSpecific(pic, PIC_CLASSID, 1);
  PetscValidCharPointer(name, 2);
  PetscCheck(!pic->setupcalled, PetscObjectComm((PetscObject)pic), PETSC_ERR_ORDER, "PICSetViscosityType() must come before PICSetUp()");
  PetscCall(PICFunctionListFindOrError(pic, PICViscosityList, "-pic_visc_type", "viscosity", name, (void (**)(void)) & create));
  if (pic->visc.destroy) PetscCall((*pic->visc.destroy)(pic->visc.ctx));
  PetscCall(PetscMemzero(&pic->visc, sizeof(pic->visc)));
  PetscCall(PetscStrncpy(pic->visc.name, name, sizeof(pic->visc.name)));
  PetscCall((*create)(pic));
  PetscCheck(pic->visc.standard || pic->visc.fn, PetscObjectComm((PetscObject)pic), PETSC_ERR_PLIB, "viscosity '%s' did not call PICViscositySetFunction()", name);
  PetscFunctionReturn(0);
}

/*
   PICViscositySetFromOptions - the viscosity's options, inside PICSetFromOptions()'s block: the
   coefficients (-pic_visc_linear, -pic_visc_quadratic; PICSetViscosity() checks them) and the
   type (-pic_visc_type)
*/
PetscErrorCode PICViscositySetFromOptions(PIC pic, PetscOptionItems *PetscOptionsObject)
{
  PetscReal nu = pic->nu, mu = pic->mu;
  PetscBool setnu, setmu;

  PetscFunctionBegin;
  PetscCall(PICOptionsReal(PetscOptionsObject, "-pic_visc_linear", "linear artificial viscosity coefficient nu of (14), >= 0", "PICSetViscosity", &nu, &setnu, NULL));
  PetscCall(PICOptionsReal(PetscOptionsObject, "-pic_visc_quadratic", "quadratic artificial viscosity coefficient mu of (15), >= 0", "PICSetViscosity", &mu, &setmu, NULL));
  if (setnu || setmu) PetscCall(PICSetViscosity(pic, nu, mu));
  PetscCall(PICOptionsType(PetscOptionsObject, "-pic_visc_type", "Artificial viscosity", "PICSetViscosityType", PICViscosityList, pic->visc.name, PICSetViscosityType));
  PetscFunctionReturn(0);
}

/*@C
   PICGetViscosityType - the name of the artificial viscosity. Not Collective.

   Level: intermediate
@*/
PetscErrorCode PICGetViscosityType(PIC pic, const char *name[])
{
  PetscFunctionBegin;
  PetscValidHeaderSpecific(pic, PIC_CLASSID, 1);
  *name = pic->visc.name;
  PetscFunctionReturn(0);
}

/*@C
   PICViscositySetFunction - defines the artificial viscosity by a routine on arrays; called by
   the create routine of a registered viscosity

   Logically Collective

   Input Parameters:
+  pic - the object
.  fn - fn(pic, n, rho[], c[], D[], w[], s[], ctx): for the n gas cells of a pass, from the
        density, the sound speed and the velocity jump across the cell D (D < 0 in
        compression), the viscous pressure w (added to p in (6)-(7)) and a signal speed s of
        the viscous terms, added to |u| + c in the time-step bound (11) of cells in compression
        (the standard one's is 2 (nu c + mu |D|), the explicit limit of the momentum diffusion
        it causes); PICGetViscosity() gives nu and mu
-  ctx - its context

   Level: advanced

.seealso: PICViscosityRegister()
@*/
PetscErrorCode PICViscositySetFunction(PIC pic, PICViscosityFn fn, void *ctx)
{
  PetscFunctionBegin;
  PetscValidHeaderSpecific(pic, PIC_CLASSID, 1);
  PetscCheck(fn, PetscObjectComm((PetscObject)pic), PETSC_ERR_ARG_NULL, "PICViscositySetFunction() needs a routine");
  pic->visc.standard = PETSC_FALSE;
  pic->visc.fn       = fn;
  pic->visc.ctx      = ctx;
  PetscFunctionReturn(0);
}

/*@C
   PICViscositySetDestroy - sets the routine that frees the viscosity's context. Logically Collective.

   Level: advanced
@*/
PetscErrorCode PICViscositySetDestroy(PIC pic, PetscErrorCode (*destroy)(void *))
{
  PetscFunctionBegin;
  PetscValidHeaderSpecific(pic, PIC_CLASSID, 1);
  pic->visc.destroy = destroy;
  PetscFunctionReturn(0);
}

/* The standard viscosity of n cells, strides st (rho, c) and sd (D, w, s); called with the literal
   strides 1 for contiguous arrays (the lagrange scheme's zones), which the compiler then vectorises
   (the same operations, so the same bits) */
static PIC_ALWAYS_INLINE void StandardViscosity(PetscReal nu, PetscReal mu, PetscInt n, PetscInt st, const PetscReal *rho, const PetscReal *c, PetscInt sd, const PetscReal *D, PetscReal *w, PetscReal *s)
{
  for (PetscInt i = 0; i < n; i++) {
    const PetscReal r = rho[i * st], cc = c[i * st], d = D[i * sd];
    w[i * sd] = r > 0 ? PICViscosityLinear(nu, r, cc, d) + PICViscosityQuadratic(mu, r, d) : 0.0;
    s[i * sd] = r > 0 ? 2.0 * (nu * cc + mu * PetscAbsReal(d)) : 0.0;
  }
}

/* w and s of n cells: rho and c with stride st, D, w and s with stride sd; cells with rho <= 0
   get w = s = 0 */
PetscErrorCode PICViscosityStrided(PIC pic, PetscInt n, PetscInt st, const PetscReal *rho, const PetscReal *c, PetscInt sd, const PetscReal *D, PetscReal *w, PetscReal *s)
{
  PetscFunctionBegin;
  if (pic->visc.standard) {
    if (st == 1 && sd == 1) StandardViscosity(pic->nu, pic->mu, n, 1, rho, c, 1, D, w, s);
    else StandardViscosity(pic->nu, pic->mu, n, st, rho, c, sd, D, w, s);
  } else {
    PetscReal *gr, *gc, *gd, *gw, *gs;
    PetscInt   m = 0;
    PetscCall(PICGrowCellBuffers(pic, n));
    gr = pic->kern.cbuf;
    gc = gr + pic->kern.ncbuf;
    gd = gc + pic->kern.ncbuf;
    gw = gd + pic->kern.ncbuf;
    gs = gw + pic->kern.ncbuf;
    for (PetscInt i = 0; i < n; i++)
      if (rho[i * st] > 0) {
        gr[m]   = rho[i * st];
        gc[m]   = c[i * st];
        gd[m++] = D[i * sd];
      }
    if (m) PetscCall((*pic->visc.fn)(pic, m, gr, gc, gd, gw, gs, pic->visc.ctx));
    m = 0;
    for (PetscInt i = 0; i < n; i++) {
      const PetscBool gas = (PetscBool)(rho[i * st] > 0);
      w[i * sd]           = gas ? gw[m] : 0.0;
      s[i * sd]           = gas ? gs[m] : 0.0;
      m += gas;
    }
  }
  PetscFunctionReturn(0);
}
