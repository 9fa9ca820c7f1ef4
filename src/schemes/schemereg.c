/* The scheme registry (-pic_scheme): PetscFunctionList of scheme constructors, in the manner of
   TSRegister(). A constructor fills pic->scheme.ops and pic->scheme.data (include/picgas/private/picimpl.h). */
#include "../picimpl.h"

PetscFunctionList PICSchemeList              = NULL;
PetscBool         PICSchemeRegisterAllCalled = PETSC_FALSE;

/*@C
   PICSchemeRegister - adds a scheme that -pic_scheme and PICSetSchemeType() can choose

   Not Collective

   Input Parameters:
+  name - the scheme's name
-  create - routine that fills the scheme's operations (PICSchemeOps of the private header
            include/picgas/private/picimpl.h: set-up, step, totals, checkpoint, ...) and its data
            (pic->scheme.data); a particle scheme calls PICSchemeSetParticleMethod()

   Notes:
   The built-in schemes are classic, individual (src/schemes/, the particle method of
   src/schemes/pic/) and lagrange (src/schemes/lagrange/).
   Adding one is one file with its create routine plus one line in PICSchemeRegisterAll().

   Level: advanced

.seealso: PICSetSchemeType(), PICEOSRegister(), PICSceneRegister()
@*/
PetscErrorCode PICSchemeRegister(const char name[], PetscErrorCode (*create)(PIC))
{
  PetscFunctionBegin;
  PetscCall(PICInitializePackage());
  PetscCall(PetscFunctionListAdd(&PICSchemeList, name, create));
  PetscFunctionReturn(0);
}

/* the built-ins: one file each (adding one is a file, its prototype here and its line below) */
PETSC_INTERN PetscErrorCode PICSchemeCreate_Classic(PIC);
PETSC_INTERN PetscErrorCode PICSchemeCreate_Individual(PIC);
PETSC_INTERN PetscErrorCode PICSchemeCreate_Lagrange(PIC);

/* Registers the built-in schemes; called once by PICInitializePackage(). */
PetscErrorCode PICSchemeRegisterAll(void)
{
  PetscFunctionBegin;
  if (PICSchemeRegisterAllCalled) PetscFunctionReturn(0);
  PICSchemeRegisterAllCalled = PETSC_TRUE;
  PetscCall(PetscFunctionListAdd(&PICSchemeList, "classic", PICSchemeCreate_Classic));
  PetscCall(PetscFunctionListAdd(&PICSchemeList, "individual", PICSchemeCreate_Individual));
  PetscCall(PetscFunctionListAdd(&PICSchemeList, "lagrange", PICSchemeCreate_Lagrange));
  PetscFunctionReturn(0);
}

/*@C
   PICSetSchemeType - chooses the scheme by its registered name

   Logically Collective; before PICSetUp()

   Input Parameters:
+  pic - the object
-  name - "classic" (Harlow: p_i = p(rho_i, e_i) from the cell), "individual" (particle
          densities, p_i an average of the particle pressures (21)), "lagrange" (no
          particles: the staggered Lagrangian reference scheme) or a name registered with
          PICSchemeRegister()

   Options Database Key:
.  -pic_scheme <name> - the scheme

   Level: beginner

.seealso: PICSchemeRegister(), PICGetSchemeType(), PICSetScheme()
@*/
PetscErrorCode PICSetSchemeType(PIC pic, const char name[])
{
  PetscErrorCode (*create)(PIC) = NULL;

  PetscFunctionBegin;
  PetscValidHeaderSpecific(pic, PIC_CLASSID, 1);
  PetscValidCharPointer(name, 2);
  PetscCheck(!pic->setupcalled, PetscObjectComm((PetscObject)pic), PETSC_ERR_ORDER, "PICSetSchemeType() must come before PICSetUp()");
  PetscCall(PICFunctionListFindOrError(pic, PICSchemeList, "-pic_scheme", "scheme", name, (void (**)(void)) & create));
  if (pic->scheme.ops.destroy) PetscCall((*pic->scheme.ops.destroy)(pic)); /* the previous scheme's data */
  PetscCall(PetscMemzero(&pic->scheme, sizeof(pic->scheme)));
  PetscCall(PetscStrncpy(pic->scheme.name, name, sizeof(pic->scheme.name)));
  PetscCall((*create)(pic));
  PetscCheck(pic->scheme.ops.trystep && pic->scheme.ops.totals && pic->scheme.ops.setup, PetscObjectComm((PetscObject)pic), PETSC_ERR_PLIB, "scheme '%s' did not set its set-up, step and totals operations", name);
  PetscFunctionReturn(0);
}

/*@C
   PICGetSchemeType - the name of the scheme

   Not Collective

   Output Parameter:
.  name - the registered name (do not free)

   Level: beginner
@*/
PetscErrorCode PICGetSchemeType(PIC pic, const char *name[])
{
  PetscFunctionBegin;
  PetscValidHeaderSpecific(pic, PIC_CLASSID, 1);
  *name = pic->scheme.name;
  PetscFunctionReturn(0);
}

/*@
   PICSetScheme - chooses a built-in scheme by number: PICSetSchemeType() with
   PICSchemeTypes[s] (kept for compatibility)

   Logically Collective

   Options Database Key:
.  -pic_scheme <classic,individual,lagrange> - the scheme

   Level: beginner
@*/
PetscErrorCode PICSetScheme(PIC pic, PICSchemeType s)
{
  PetscFunctionBegin;
  PetscValidHeaderSpecific(pic, PIC_CLASSID, 1);
  PetscCheck(s >= PIC_SCHEME_CLASSIC && s <= PIC_SCHEME_LAGRANGE, PetscObjectComm((PetscObject)pic), PETSC_ERR_ARG_OUTOFRANGE, "scheme number %d is out of range: PIC_SCHEME_CLASSIC, PIC_SCHEME_INDIVIDUAL or PIC_SCHEME_LAGRANGE", (int)s);
  PetscCall(PICSetSchemeType(pic, PICSchemeTypes[s]));
  PetscFunctionReturn(0);
}
