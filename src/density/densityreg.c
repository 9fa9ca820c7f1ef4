/*
   The density-update registry (-pic_density_update): the factor rho^{n+1}/rho^n by which the
   individual scheme advances a particle's density in a step, from the relative volume change
   tD = tau (U_{i+1/2} - U_{i-1/2}) / h_i of the particle's cell. The built-ins "exp" (the
   paper's (25)) and "volume" are evaluated inline in the cell loop of
   src/schemes/pic/euler.c, "jacobian" (the Jacobian of each particle's own move) there for
   linear interpolation and per particle in the particle pass otherwise; a registered one is a
   routine on the arrays of the owned cells, called once per step.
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
PETSC_INTERN PetscErrorCode PICDensityUpdateCreate_Jacobian(PIC);

PetscErrorCode PICDensityUpdateRegisterAll(void)
{
  PetscFunctionBegin;
  if (PICDensityUpdateRegisterAllCalled) PetscFunctionReturn(0);
  PICDensityUpdateRegisterAllCalled = PETSC_TRUE;
  PetscCall(PetscFunctionListAdd(&PICDensityUpdateList, "exp", PICDensityUpdateCreate_Exp));
  PetscCall(PetscFunctionListAdd(&PICDensityUpdateList, "volume", PICDensityUpdateCreate_Volume));
  PetscCall(PetscFunctionListAdd(&PICDensityUpdateList, "jacobian", PICDensityUpdateCreate_Jacobian));
  PetscFunctionReturn(0);
}

/*@C
   PICSetDensityUpdateType - chooses the individual scheme's particle density update by its
   registered name

   Logically Collective; before PICSetUp()

   Input Parameters:
+  pic - the object
-  name - "exp" (exp(-tau div u), the paper's (25)), "volume" (1/(1 + tau div u), the ratio
          of the cell's volume before the step to after it), "jacobian" (1/(1 + tau v'(x_k)),
          the Jacobian of the particle's own move with the interpolated velocity v; needs an
          interpolation that has a derivative) or a name registered with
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
  pic->dupdset   = PETSC_TRUE;
  PetscCall((*create)(pic));
  PetscCheck(pic->dupd.kind != PIC_DUPD_ARRAY || pic->dupd.fn, PetscObjectComm((PetscObject)pic), PETSC_ERR_PLIB, "density update '%s' did not call PICDensityUpdateSetFunction()", name);
  PetscFunctionReturn(0);
}

/* PICDensityUpdateSetFromOptions - the density update's option (-pic_density_update), inside
   PICSetFromOptions()'s block */
PetscErrorCode PICDensityUpdateSetFromOptions(PIC pic, PetscOptionItems *PetscOptionsObject)
{
  PetscBool set;

  PetscFunctionBegin;
  PetscCall(PICOptionsType(PetscOptionsObject, "-pic_density_update", "Individual scheme's particle density update: exp (the paper's exp(-tau div u) of (25)), volume (1/(1 + tau div u)), jacobian (1/(1 + tau v'(x_k)) of the particle's move) or a registered one", "PICSetDensityUpdateType", PICDensityUpdateList, pic->dupd.name, PICSetDensityUpdateType));
  PetscCall(PetscOptionsHasName(PetscOptionsObject->options, PetscOptionsObject->prefix, "-pic_density_update", &set));
  if (set) pic->dupdset = PETSC_TRUE; /* also when it names the current one */
  {
    PetscInt avg = pic->pavg;
    PetscCall(PICOptionsChoice(PetscOptionsObject, "-pic_pressure_average", "Individual scheme's cell pressure from the particle pressures: mass (the paper's (21)) or volume (weighted by the particle volumes m_k/rho_k)", "PICSetPressureAverage", PICPressureAverages, &avg));
    PetscCall(PetscOptionsHasName(PetscOptionsObject->options, PetscOptionsObject->prefix, "-pic_pressure_average", &set));
    if (set) PetscCall(PICSetPressureAverage(pic, (PICPressureAverage)avg));
  }
  {
    PetscInt ex = pic->exch;
    PetscCall(PICOptionsChoice(PetscOptionsObject, "-pic_energy_exchange", "Individual scheme's share of a cell's energy increment: mass (the same specific increment, the paper's (17)), volume (in proportion to the particle volume m_k/rho_k, the work p dV on each) or relax (volume, and where a shock compresses the cell the particles' pressures relaxed toward the cell's by the quadratic viscosity's share wq/(|p|+w) of the work)", "PICSetEnergyExchange", PICEnergyExchanges, &ex));
    PetscCall(PetscOptionsHasName(PetscOptionsObject->options, PetscOptionsObject->prefix, "-pic_energy_exchange", &set));
    if (set) PetscCall(PICSetEnergyExchange(pic, (PICEnergyExchange)ex));
  }
  PetscFunctionReturn(0);
}

/* PICDensityRulesCheckUnused - the individual scheme's rules (the density update, the pressure
   average, the energy exchange) named for a scheme without particle densities (classic, lagrange,
   a registered one) would be ignored: an error at set-up instead; has: what the scheme has
   instead. Not on a restart: it continues the checkpoint's run, whose options are the defaults
   and were accepted when it was written. Collective. */
PetscErrorCode PICDensityRulesCheckUnused(PIC pic, const char has[])
{
  const char *const names[3] = {"-pic_density_update", "-pic_pressure_average", "-pic_energy_exchange"};
  const PetscBool   set[3]   = {pic->dupdset, pic->pavgset, pic->exchset};
  char              opt[256], sch[256];

  PetscFunctionBegin;
  if (pic->rs.file[0]) PetscFunctionReturn(0);
  PetscCall(PICGetOptionName(pic, "-pic_scheme", sch, sizeof(sch)));
  for (int q = 0; q < 3; q++) {
    PetscCall(PICGetOptionName(pic, names[q], opt, sizeof(opt)));
    PetscCheck(!set[q], PetscObjectComm((PetscObject)pic), PETSC_ERR_ARG_INCOMP, "%s is a rule of the individual scheme, whose particles carry their own densities: scheme '%s' has %s, so it would be ignored (use it with %s individual, or leave it out)", opt, pic->scheme.name, has, sch);
  }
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

/*@
   PICSetPressureAverage - how the individual scheme makes a cell's pressure from the pressures
   p_k of its particles

   Logically Collective; before PICSetUp()

   Input Parameters:
+  pic - the object
-  avg - PIC_PRESSURE_MASS, the mass average sum m_k p_k / sum m_k (the paper's (21), the
         default), or PIC_PRESSURE_VOLUME, the average sum V_k p_k / sum V_k weighted by the
         particles' own volumes V_k = m_k/rho_k

   Options Database Key:
.  -pic_pressure_average <mass,volume> - the rule

   Notes:
   For a stiffened gas (the ideal gas included) the volume average is (gamma - 1) sum m_k e_k /
   sum V_k - gamma pinf: the cell's internal energy over the volume its particles say they fill.
   The volume average needs a stiffened gas (ideal, stiffened); with a registered equation of
   state PICSetUp() refuses it.

   Level: intermediate

.seealso: PICSetDensityUpdateType(), PICGetParticleVolumes()
@*/
PetscErrorCode PICSetPressureAverage(PIC pic, PICPressureAverage avg)
{
  char opt[256];

  PetscFunctionBegin;
  PetscValidHeaderSpecific(pic, PIC_CLASSID, 1);
  PetscCheck(!pic->setupcalled, PetscObjectComm((PetscObject)pic), PETSC_ERR_ORDER, "settings must come before PICSetUp()");
  PetscCall(PICGetOptionName(pic, "-pic_pressure_average", opt, sizeof(opt)));
  PetscCheck(avg == PIC_PRESSURE_MASS || avg == PIC_PRESSURE_VOLUME, PetscObjectComm((PetscObject)pic), PETSC_ERR_ARG_OUTOFRANGE, "%s %d is out of range: PIC_PRESSURE_MASS (mass) or PIC_PRESSURE_VOLUME (volume)", opt, (int)avg);
  pic->pavg    = avg;
  pic->pavgset = PETSC_TRUE;
  PetscFunctionReturn(0);
}

/*@
   PICGetPressureAverage - the individual scheme's rule for the cell pressure. Not Collective.

   Level: intermediate

.seealso: PICSetPressureAverage()
@*/
PetscErrorCode PICGetPressureAverage(PIC pic, PICPressureAverage *avg)
{
  PetscFunctionBegin;
  PetscValidHeaderSpecific(pic, PIC_CLASSID, 1);
  PetscValidPointer(avg, 2);
  *avg = pic->pavg;
  PetscFunctionReturn(0);
}

/*@
   PICSetEnergyExchange - how the individual scheme shares a cell's internal energy increment
   among its particles

   Logically Collective; before PICSetUp()

   Input Parameters:
+  pic - the object
-  ex - PIC_EXCHANGE_MASS, the same specific increment de_i of (7) for every particle, then
        the normalisation (18) that gives the cell's energy with the spread (22) (the paper's),
        or PIC_EXCHANGE_VOLUME, the cell's whole change of internal energy Q_i - sum m_k e_k (the
        increment and the spread) shared in proportion to the particles' own volumes V_k =
        m_k/rho_k: e_k += (Q_i - sum m_k e_k) / (rho_k V_i) with V_i = sum V_k, the same energy
        per unit volume for every particle of the cell, as the work p dV done on each when they
        all move with the cell's velocity field (the cell's total is the same),
        or PIC_EXCHANGE_RELAX (the default), the volume share and, in the cells where the
        artificial viscosity works (w_i > 0), the particle energies relaxed toward the cell's one
        pressure by the viscous share theta_i = w_i/(|p_i| + w_i) of the work: e_k <- (1 - theta_i)
        e_k + theta_i eps_i/rho_k before the volume share, with eps_i = sum m_k e_k / V_i (the
        same rho_k e_k, so the same pressure, for every particle); the cell's energy, its
        pressure and the particle volumes are unchanged by it

   Notes:
   The volume and relax exchanges need the cell's particle volume V_i, which the deposit holds
   with the volume pressure average: they need -pic_pressure_average volume. Without viscosity
   (-pic_visc_type none) relax is volume.

   Options Database Key:
.  -pic_energy_exchange <mass,volume,relax> - the rule

   Level: intermediate

.seealso: PICSetPressureAverage(), PICSetDensityUpdateType()
@*/
PetscErrorCode PICSetEnergyExchange(PIC pic, PICEnergyExchange ex)
{
  char opt[256];

  PetscFunctionBegin;
  PetscValidHeaderSpecific(pic, PIC_CLASSID, 1);
  PetscCheck(!pic->setupcalled, PetscObjectComm((PetscObject)pic), PETSC_ERR_ORDER, "settings must come before PICSetUp()");
  PetscCall(PICGetOptionName(pic, "-pic_energy_exchange", opt, sizeof(opt)));
  PetscCheck(ex == PIC_EXCHANGE_MASS || ex == PIC_EXCHANGE_VOLUME || ex == PIC_EXCHANGE_RELAX, PetscObjectComm((PetscObject)pic), PETSC_ERR_ARG_OUTOFRANGE, "%s %d is out of range: PIC_EXCHANGE_MASS (mass), PIC_EXCHANGE_VOLUME (volume) or PIC_EXCHANGE_RELAX (relax)", opt, (int)ex);
  pic->exch    = ex;
  pic->exchset = PETSC_TRUE;
  PetscFunctionReturn(0);
}

/*@
   PICGetEnergyExchange - the individual scheme's rule for sharing a cell's energy increment. Not Collective.

   Level: intermediate

.seealso: PICSetEnergyExchange()
@*/
PetscErrorCode PICGetEnergyExchange(PIC pic, PICEnergyExchange *ex)
{
  PetscFunctionBegin;
  PetscValidHeaderSpecific(pic, PIC_CLASSID, 1);
  PetscValidPointer(ex, 2);
  *ex = pic->exch;
  PetscFunctionReturn(0);
}
