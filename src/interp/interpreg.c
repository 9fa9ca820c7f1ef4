/*
   The registry of velocity interpolation kernels (-pic_interp).

   The particle pass (src/schemes/pic/pass.c, ParticleKernel()) is one fused loop over the particles,
   instantiated at compile time for each built-in kernel: "linear" and "quadratic" are kinds of
   that loop, not function pointers, and cost nothing to dispatch. A kernel registered from
   outside is a whole-pass routine (PICInterpolationSetKernel()): it is called once per step
   with the positions of all local particles and fills their velocities into a scratch array,
   which the fused loop then reads instead of interpolating itself. Never a call per particle.
*/
#include "../picimpl.h"

PetscFunctionList PICInterpList              = NULL;
PetscBool         PICInterpRegisterAllCalled = PETSC_FALSE;

/*@C
   PICInterpolationRegister - adds a velocity interpolation kernel that -pic_interp and
   PICSetInterpolationType() can choose

   Not Collective

   Input Parameters:
+  name - the kernel's name
-  create - routine that calls PICInterpolationSetKernel() (and PICInterpolationSetDestroy())

   Level: advanced

.seealso: PICInterpolationSetKernel(), PICGetFaceVelocities()
@*/
PetscErrorCode PICInterpolationRegister(const char name[], PetscErrorCode (*create)(PIC))
{
  PetscFunctionBegin;
  PetscCall(PICInitializePackage());
  PetscCall(PetscFunctionListAdd(&PICInterpList, name, create));
  PetscFunctionReturn(0);
}

/* the built-ins: one file each (adding one is a file, its prototype here and its line below) */
PETSC_INTERN PetscErrorCode PICInterpolationCreate_Linear(PIC);
PETSC_INTERN PetscErrorCode PICInterpolationCreate_Quadratic(PIC);

PetscErrorCode PICInterpolationRegisterAll(void)
{
  PetscFunctionBegin;
  if (PICInterpRegisterAllCalled) PetscFunctionReturn(0);
  PICInterpRegisterAllCalled = PETSC_TRUE;
  PetscCall(PetscFunctionListAdd(&PICInterpList, "linear", PICInterpolationCreate_Linear));
  PetscCall(PetscFunctionListAdd(&PICInterpList, "quadratic", PICInterpolationCreate_Quadratic));
  PetscFunctionReturn(0);
}

/*@C
   PICSetInterpolationType - chooses the interpolation of the face velocities to the particles
   by its registered name

   Logically Collective; before PICSetUp()

   Input Parameters:
+  pic - the object
-  name - "linear" (the two faces of the particle's cell), "quadratic" (a continuous parabola from the four nearest
          faces) or a name registered with PICInterpolationRegister()

   Options Database Key:
.  -pic_interp <name> - the kernel

   Level: beginner

.seealso: PICInterpolationRegister(), PICSetInterpolation()
@*/
PetscErrorCode PICSetInterpolationType(PIC pic, const char name[])
{
  PetscErrorCode (*create)(PIC) = NULL;

  PetscFunctionBegin;
  PetscValidHeaderSpecific(pic, PIC_CLASSID, 1);
  PetscValidCharPointer(name, 2);
  PetscCheck(!pic->setupcalled, PetscObjectComm((PetscObject)pic), PETSC_ERR_ORDER, "PICSetInterpolationType() must come before PICSetUp()");
  PetscCall(PICFunctionListFindOrError(pic, PICInterpList, "-pic_interp", "interpolation", name, (void (**)(void)) & create));
  if (pic->interp.destroy) PetscCall((*pic->interp.destroy)(pic->interp.ctx));
  PetscCall(PetscMemzero(&pic->interp, sizeof(pic->interp)));
  PetscCall(PetscStrncpy(pic->interp.name, name, sizeof(pic->interp.name)));
  pic->interp.kind = PIC_KERNEL_LINEAR;
  PetscCall((*create)(pic));
  PetscFunctionReturn(0);
}

/*
   PICInterpolationSetFromOptions - the interpolation's options, inside PICSetFromOptions()'s
   block: the kernel (-pic_interp) and the face velocity it interpolates (-pic_move_velocity)
*/
PetscErrorCode PICInterpolationSetFromOptions(PIC pic, PetscOptionItems *PetscOptionsObject)
{
  PetscInt move = pic->move;

  PetscFunctionBegin;
  PetscCall(PICOptionsType(PetscOptionsObject, "-pic_interp", "Interpolation of face velocities to particles", "PICSetInterpolationType", PICInterpList, pic->interp.name, PICSetInterpolationType));
  PetscCall(PICOptionsChoice(PetscOptionsObject, "-pic_move_velocity", "Face velocity that moves particles: (10) time average or new level", "PICSetFromOptions", PICMoveVelocities, &move));
  pic->move = (PICMoveVelocity)move;
  PetscFunctionReturn(0);
}

/*@C
   PICGetInterpolationType - the name of the interpolation kernel. Not Collective.

   Level: beginner
@*/
PetscErrorCode PICGetInterpolationType(PIC pic, const char *name[])
{
  PetscFunctionBegin;
  PetscValidHeaderSpecific(pic, PIC_CLASSID, 1);
  *name = pic->interp.name;
  PetscFunctionReturn(0);
}

/*@
   PICSetInterpolation - chooses a built-in kernel by number: PICSetInterpolationType() with
   PICInterpTypes[t] (kept for compatibility)

   Logically Collective

   Options Database Key:
.  -pic_interp <linear,quadratic> - the kernel

   Level: beginner
@*/
PetscErrorCode PICSetInterpolation(PIC pic, PICInterpType t)
{
  PetscFunctionBegin;
  PetscValidHeaderSpecific(pic, PIC_CLASSID, 1);
  PetscCheck(t >= PIC_INTERP_LINEAR && t <= PIC_INTERP_QUADRATIC, PetscObjectComm((PetscObject)pic), PETSC_ERR_ARG_OUTOFRANGE, "interpolation number %d is out of range: PIC_INTERP_LINEAR or PIC_INTERP_QUADRATIC", (int)t);
  PetscCall(PICSetInterpolationType(pic, PICInterpTypes[t]));
  PetscFunctionReturn(0);
}

/*@C
   PICInterpolationSetKernel - makes the interpolation a whole-pass routine; called by the
   create routine of a registered kernel

   Logically Collective

   Input Parameters:
+  pic - the object
.  fn - fn(pic, n, x[], v[], ctx): for each of the n local particles at the positions x[]
        (those at the start of the step, inside the owned cells) the velocity v[] that moves
        it, interpolated from the face velocities of PICGetFaceVelocities()
-  ctx - its context

   Notes:
   fn is called once per step. The velocity must keep every particle within one cell of where
   it starts (the step's CFL bound holds for the face velocities themselves); the rest of the
   particle pass (energy transfer (17)-(18), density (25), walls, deposit) is the library's.

   Level: advanced

.seealso: PICInterpolationRegister(), PICGetFaceVelocities()
@*/
PetscErrorCode PICInterpolationSetKernel(PIC pic, PICInterpFn fn, void *ctx)
{
  PetscFunctionBegin;
  PetscValidHeaderSpecific(pic, PIC_CLASSID, 1);
  PetscCheck(fn, PetscObjectComm((PetscObject)pic), PETSC_ERR_ARG_NULL, "PICInterpolationSetKernel() needs a routine");
  pic->interp.kind = PIC_KERNEL_ARRAY;
  pic->interp.fn   = fn;
  pic->interp.ctx  = ctx;
  PetscFunctionReturn(0);
}

/*@C
   PICInterpolationSetDerivative - gives a registered kernel its derivative: what
   -pic_density_update jacobian needs to advance each particle's density by the Jacobian of its
   own move; called by the create routine of a registered kernel, after
   PICInterpolationSetKernel()

   Logically Collective

   Input Parameters:
+  pic - the object
-  dfn - dfn(pic, n, x[], dv[], ctx): at the same positions as the kernel's routine, dv[] = dv/dx
         of the velocity it interpolates (with the kernel's context)

   Notes:
   Called once per step, right after the kernel's routine. A kernel without one refuses
   -pic_density_update jacobian at PICSetUp().

   Level: advanced

.seealso: PICInterpolationSetKernel(), PICSetDensityUpdateType()
@*/
PetscErrorCode PICInterpolationSetDerivative(PIC pic, PICInterpFn dfn)
{
  PetscFunctionBegin;
  PetscValidHeaderSpecific(pic, PIC_CLASSID, 1);
  PetscCheck(pic->interp.kind == PIC_KERNEL_ARRAY, PetscObjectComm((PetscObject)pic), PETSC_ERR_ORDER, "PICInterpolationSetDerivative() comes after PICInterpolationSetKernel(), in a registered kernel's create routine");
  pic->interp.dfn = dfn;
  PetscFunctionReturn(0);
}

/*@C
   PICInterpolationSetDestroy - sets the routine that frees the kernel's context. Logically Collective.

   Level: advanced
@*/
PetscErrorCode PICInterpolationSetDestroy(PIC pic, PetscErrorCode (*destroy)(void *))
{
  PetscFunctionBegin;
  PetscValidHeaderSpecific(pic, PIC_CLASSID, 1);
  pic->interp.destroy = destroy;
  PetscFunctionReturn(0);
}

/*@C
   PICGetFaceVelocities - the face velocities that move the particles in the current step, for
   a registered interpolation kernel

   Not Collective

   Output Parameters:
+  first - global number j of the first face j+1/2 (the right face of cell j): xs - 2 for a
           rank owning cells xs ... xs+xm-1
.  n - number of faces: xm + 3, i.e. the faces xs-3/2 ... xs+xm+1/2 (two beyond each end of
       the owned cells; beyond a wall they are the mirror images)
-  U - U[j - first] is the velocity of face j+1/2

   Notes:
   Valid while the kernel routine runs (the array belongs to the object).

   Level: advanced
@*/
PetscErrorCode PICGetFaceVelocities(PIC pic, PetscInt *first, PetscInt *n, const PetscReal *U[])
{
  PetscFunctionBegin;
  PetscValidHeaderSpecific(pic, PIC_CLASSID, 1);
  if (first) *first = pic->xs - 2;
  if (n) *n = pic->kern.nfaces;
  if (U) *U = pic->kern.faces;
  PetscFunctionReturn(0);
}

/* whether the kernel is a built-in of the particle pass (linear, quadratic), not a registered
   whole-pass routine: a scheme without particles accepts the built-ins only as a setting */
PetscErrorCode PICInterpolationIsBuiltin(PIC pic, PetscBool *flg)
{
  PetscFunctionBegin;
  *flg = (PetscBool)(pic->interp.kind != PIC_KERNEL_ARRAY);
  PetscFunctionReturn(0);
}
