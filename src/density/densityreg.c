/*
   The density-update registry (-pic_density_update): the factor rho^{n+1}/rho^n by which the
   individual scheme advances a particle's density in a step, from the relative volume change
   tD = tau (U_{i+1/2} - U_{i-1/2}) / h_i of the particle's cell. The built-ins "exp" (the
   paper's (25)) and "volume" are evaluated inline in the cell loop of
   src/schemes/pic/euler.c; a registered one is a routine on the arrays of the owned cells,
   called once per step.
*/
#include "../picimpl.h"

PetscFunctionList PICDensityUpdateList              = NULL;
PetscBool         PICDensityUpdateRegisterAllCalled = PETSC_FALSE;

/*@C
   PICDensityUpdateRegister - adds a particle density update that -pic_density_update and
   PICSetDensityUpdateType() can choose

   Not Collective

   Input Parameters:
+  name - its name
-  create - routine that calls PICDensityUpdateSetFunction() (and PICDensityUpdateSetDestroy())

   Level: advanced

.seealso: PICDensityUpdateSetFunction(), PICSetDensityUpdateType()
@*/
PetscErrorCode PICDensityUpdateRegister(const char name[], PetscErrorCode (*create)(PIC))
{
  PetscFunctionBegin;
  PetscCall(PICInitializePackage());
  PetscCall(PetscFunctionListAdd(&PICDensityUpdateList, name, create));
  PetscFunctionReturn(0);
}

/* the built-ins: one file each (adding one is a file, its prototype here and its line below) */
PETSC_INTERN PetscErrorCode PICDensityUpdateCreate_Exp(PIC);
PETSC_INTERN PetscErrorCode PICDensityUpdateCreate_Volume(PIC);

PetscErrorCode PICDensityUpdateRegisterAll(void)
{
  PetscFunctionBegin;
  if (PICDensityUpdateRegisterAllCalled) PetscFunctionReturn(0);
  PICDensityUpdateRegisterAllCalled = PETSC_TRUE;
  PetscCall(PetscFunctionListAdd(&PICDensityUpdateList, "exp", PICDensityUpdateCreate_Exp));
  PetscCall(PetscFunctionListAdd(&PICDensityUpdateList, "volume", PICDensityUpdateCreate_Volume));
  PetscFunctionReturn(0);
}

/*@C
   PICSetDensityUpdateType - chooses the individual scheme's particle density update by its
   registered name

   Logically Collective; before PICSetUp()

   Input Parameters:
+  pic - the object
-  name - "exp" (exp(-tau div u), the paper's (25)), "volume" (1/(1 + tau div u), the ratio
          of the cell's volume before the step to after it) or a name registered with
          PICDensityUpdateRegister()

   Options Database Key:
.  -pic_density_update <name> - the density update

   Level: intermediate

.seealso: PICDensityUpdateRegister(), PICSetDensityUpdate()
@*/
PetscErrorCode PICSetDensityUpdateType(PIC pic, const char name[])
{
  PetscErrorCode (*create)(PIC) = NULL;

  PetscFunctionBegin;
  PetscValidHeaderSpecific(pic, PIC_CLASSID, 1);
  PetscValidCharPointer(name, 2);
  PetscCheck(!pic->setupcalled, PetscObjectComm((PetscObject)pic), PETSC_ERR_ORDER, "PICSetDensityUpdateType() must come before PICSetUp()");
  PetscCall(PICFunctionListFindOrError(pic, PICDensityUpdateList, "-pic_density_update", "density update", name, (void (**)(void)) & create));
  if (pic->dupd.destroy) PetscCall((*pic->dupd.destroy)(pic->dupd.ctx));
  PetscCall(PetscMemzero(&pic->dupd, sizeof(pic->dupd)));
  PetscCall(PetscStrncpy(pic->dupd.name, name, sizeof(pic->dupd.name)));
  pic->dupd.kind = PIC_DUPD_ARRAY;
  PetscCall((*create)(pic));
  PetscCheck(pic->dupd.kind != PIC_DUPD_ARRAY || pic->dupd.fn, PetscObjectComm((PetscObject)pic), PETSC_ERR_PLIB, "density update '%s' did not call PICDensityUpdateSetFunction()", name);
  PetscFunctionReturn(0);
}

/* PICDensityUpdateSetFromOptions - the density update's option (-pic_density_update), inside
   PICSetFromOptions()'s block */
PetscErrorCode PICDensityUpdateSetFromOptions(PIC pic, PetscOptionItems *PetscOptionsObject)
{
  PetscFunctionBegin;
  PetscCall(PICOptionsType(PetscOptionsObject, "-pic_density_update", "Individual scheme's particle density update: exp (exp(-tau div u) of (25)), volume (1/(1 + tau div u)) or a registered one", "PICSetDensityUpdateType", PICDensityUpdateList, pic->dupd.name, PICSetDensityUpdateType));
  PetscFunctionReturn(0);
}

/*@C
   PICGetDensityUpdateType - the name of the particle density update. Not Collective.

   Level: intermediate
@*/
PetscErrorCode PICGetDensityUpdateType(PIC pic, const char *name[])
{
  PetscFunctionBegin;
  PetscValidHeaderSpecific(pic, PIC_CLASSID, 1);
  *name = pic->dupd.name;
  PetscFunctionReturn(0);
}

/*@C
   PICDensityUpdateSetFunction - defines the particle density update by a routine on arrays;
   called by the create routine of a registered density update

   Logically Collective

   Input Parameters:
+  pic - the object
.  fn - fn(pic, n, tD[], f[], ctx): for the n owned cells of a step, from the relative volume
        change tD = tau (U_{i+1/2} - U_{i-1/2}) / h_i of the cell (its move face velocities), the
        factor f > 0 by which the densities of the cell's particles are multiplied (a factor
        that is not positive or not finite fails the step, which is retried with a smaller tau)
.  description - one line for PICView() (copied), or NULL
-  ctx - its context

   Level: advanced

.seealso: PICDensityUpdateRegister()
@*/
PetscErrorCode PICDensityUpdateSetFunction(PIC pic, PICDensityUpdateFn fn, const char description[], void *ctx)
{
  PetscFunctionBegin;
  PetscValidHeaderSpecific(pic, PIC_CLASSID, 1);
  PetscCheck(fn, PetscObjectComm((PetscObject)pic), PETSC_ERR_ARG_NULL, "PICDensityUpdateSetFunction() needs a routine");
  pic->dupd.kind = PIC_DUPD_ARRAY;
  pic->dupd.fn   = fn;
  pic->dupd.ctx  = ctx;
  PetscCall(PetscStrncpy(pic->dupd.description, description ? description : "a registered routine on arrays", sizeof(pic->dupd.description)));
  PetscFunctionReturn(0);
}

/*@C
   PICDensityUpdateSetDestroy - sets the routine that frees the density update's context. Logically Collective.

   Level: advanced
@*/
PetscErrorCode PICDensityUpdateSetDestroy(PIC pic, PetscErrorCode (*destroy)(void *))
{
  PetscFunctionBegin;
  PetscValidHeaderSpecific(pic, PIC_CLASSID, 1);
  pic->dupd.destroy = destroy;
  PetscFunctionReturn(0);
}

/* The factors f[] of n cells from their tD[] by a registered routine (not for the built-ins,
   which the cell loop evaluates inline) */
PetscErrorCode PICDensityUpdateFactors(PIC pic, PetscInt n, const PetscReal *tD, PetscReal *f)
{
  PetscFunctionBegin;
  PetscCheck(pic->dupd.kind == PIC_DUPD_ARRAY, PETSC_COMM_SELF, PETSC_ERR_PLIB, "density update '%s' is a built-in, evaluated inline", pic->dupd.name);
  if (n) PetscCall((*pic->dupd.fn)(pic, n, tD, f, pic->dupd.ctx));
  PetscFunctionReturn(0);
}
