/*
   Several materials in one flow (-pic_materials NAME,NAME,...): each material has a name and its
   own stiffened-gas equation of state p = (gamma - 1) rho e - gamma p_inf (the ideal gas, or any
   registered EOS made with PICEOSSetStiffenedGas()), set per material with
   -pic_material_NAME_eos, -pic_material_NAME_gamma and -pic_material_NAME_eos_pinf. Each particle
   carries its material in the top byte of its DMSwarm pid (PIC_MATERIAL_SHIFT), so every path
   that moves, sorts, splits or sends a particle carries it as it carries the pid. A run without
   -pic_materials (mat.n = 0) has one gas, the object's -pic_eos and -pic_gamma, and none of this
   code runs in it. The lagrange scheme keeps one material per zone itself
   (src/schemes/lagrange/lagrange_materials.c, its materialtotals operation).

   The cell pressure of a mixed cell (PICMaterialsCellState()), from per-material sums over the
   cell's particles (M_m, sum m e, V_m = sum m/rho_k, sum m rho_k e_k):
   - individual particle densities: each particle's pressure is its own material's
     p_k = (gamma_m - 1) rho_k e_k - gamma_m pinf_m, and the cell pressure the average the run
     chose (-pic_pressure_average): by volume sum V_k p_k / sum V_k =
     sum_m ((gamma_m - 1) sum m e - gamma_m pinf_m V_m) / sum_m V_m, by mass
     sum_m ((gamma_m - 1) sum m rho e - gamma_m pinf_m M_m) / M;
   - the classic scheme has one cell density and energy and needs a mixture closure: pressure
     equilibrium. Each material m holds the internal energy E_m of its particles (the cell's
     velocity-spread energy (22) shared by mass) in a volume alpha_m h with one pressure p,
     (gamma_m - 1) E_m / (alpha_m h) = p + gamma_m pinf_m, and the volumes fill the cell:
     sum_m (gamma_m - 1) E_m / (p + gamma_m pinf_m) = h. The left side falls with p, so the
     root is unique; for ideal gases p = sum_m (gamma_m - 1) E_m / h directly.
   The sound speed of a mixed cell is Wood's, 1/(rho_i c^2) = sum_m alpha_m / (rho_m c_m^2), with
   alpha_m the volume fractions (V_m / sum V, or the equilibrium's) and rho_m c_m^2 =
   gamma_m (p_m + pinf_m), p_m the material's pressure in the cell.
*/
#include "picimpl.h"
#include <petscviewerhdf5.h>
#include <ctype.h>

const char *const PICMaterialsStrainTypes[] = {"uniform", "bulk", "PICMaterialsStrain", "PIC_STRAIN_", NULL};

/* a material's name: a letter, then letters, digits and '_', at most 31 characters, so that
   -pic_material_NAME_eos is an option name */
static PetscErrorCode CheckName(PIC pic, const char name[])
{
  size_t    len;
  PetscBool ok;

  PetscFunctionBegin;
  PetscCall(PetscStrlen(name, &len));
  ok = (PetscBool)(len > 0 && len < 32 && isalpha((unsigned char)name[0]));
  for (size_t i = 0; ok && i < len; i++) ok = (PetscBool)(isalnum((unsigned char)name[i]) || name[i] == '_');
  PetscCheck(ok, PetscObjectComm((PetscObject)pic), PETSC_ERR_ARG_WRONG, "material name '%s' is not allowed: a letter, then letters, digits or '_', at most 31 characters (it becomes part of the options -pic_material_NAME_*)", name);
  PetscFunctionReturn(0);
}

/* the names of the materials, sep between them (", " for messages, "," for the option's and the
   output's spelling) */
static void MaterialNamesSep(PIC pic, char buf[], size_t size, const char sep[])
{
  size_t len = 0;

  buf[0] = 0;
  for (PetscInt m = 0; m < pic->mat.n && len + 2 < size; m++) {
    (void)PetscSNPrintf(buf + len, size - len, "%s%s", m ? sep : "", pic->mat.name[m]);
    (void)PetscStrlen(buf, &len);
  }
}

static void MaterialNames(PIC pic, char buf[], size_t size)
{
  MaterialNamesSep(pic, buf, size, ", ");
}

/* Whether the registered EOS eos is a stiffened gas, and its p_inf: its create routine run on
   the object with the object's own EOS put aside */
static PetscErrorCode EOSKind(PIC pic, const char material[], const char eos[], PetscBool *stiff, PetscReal *pinf)
{
  PetscErrorCode (*create)(PIC) = NULL;
  PICEOS save;
  char   opt[96];

  PetscFunctionBegin;
  PetscCall(PetscSNPrintf(opt, sizeof(opt), "-pic_material_%s_eos", material));
  PetscCall(PICFunctionListFindOrError(pic, PICEOSList, opt, "equation of state", eos, (void (**)(void)) & create));
  save = pic->eos;
  PetscCall(PetscMemzero(&pic->eos, sizeof(pic->eos)));
  PetscCall((*create)(pic));
  *stiff = pic->eos.stiffened;
  *pinf  = pic->eos.pinf;
  if (pic->eos.destroy) PetscCall((*pic->eos.destroy)(pic->eos.ctx));
  pic->eos = save;
  PetscFunctionReturn(0);
}

/*@C
   PICSetMaterials - the materials of the flow, by name

   Logically Collective; before PICSetUp()

   Input Parameters:
+  pic - the object
.  n - their number: 0 (one gas, that of -pic_eos and -pic_gamma) or 2 to PIC_MAX_MATERIALS
-  names - their names: a letter, then letters, digits or '_' (at most 31 characters)

   Options Database Keys:
+  -pic_materials <a,b,...> - the names
.  -pic_material_NAME_eos <name> - the material's EOS (ideal, stiffened, or a registered stiffened gas)
.  -pic_material_NAME_gamma <g> - its gamma, > 1
-  -pic_material_NAME_eos_pinf <p> - its p_inf (a stiffened gas), >= 0

   Notes:
   A material named before keeps its EOS; a new one is an ideal gas with the object's gamma.
   The scene says which material fills which region (PICSceneSetMaterials()); the built-in
   scenes with several materials set them in their create routines.

   Level: intermediate

.seealso: PICMaterialSetEOS(), PICSceneSetMaterials(), PICGetMaterialMasses()
@*/
PetscErrorCode PICSetMaterials(PIC pic, PetscInt n, const char *const names[])
{
  PICMaterials old = pic->mat;

  PetscFunctionBegin;
  PetscValidHeaderSpecific(pic, PIC_CLASSID, 1);
  PetscCheck(!pic->setupcalled, PetscObjectComm((PetscObject)pic), PETSC_ERR_ORDER, "PICSetMaterials() must come before PICSetUp()");
  PetscCheck(n == 0 || (n >= 2 && n <= PIC_MAX_MATERIALS), PetscObjectComm((PetscObject)pic), PETSC_ERR_ARG_OUTOFRANGE, "-pic_materials: %" PetscInt_FMT " materials given: need 2 to %d (none: the one gas of -pic_eos and -pic_gamma)", n, PIC_MAX_MATERIALS);
  for (PetscInt m = 0; m < n; m++) {
    PetscCall(CheckName(pic, names[m]));
    for (PetscInt q = 0; q < m; q++) {
      PetscBool same;
      PetscCall(PetscStrcmp(names[m], names[q], &same));
      PetscCheck(!same, PetscObjectComm((PetscObject)pic), PETSC_ERR_ARG_WRONG, "-pic_materials: the name '%s' is given twice", names[m]);
    }
  }
  pic->mat.n = n;
  for (PetscInt m = 0; m < n; m++) {
    PetscInt had = -1;
    for (PetscInt q = 0; q < old.n && had < 0; q++) {
      PetscBool same;
      PetscCall(PetscStrcmp(names[m], old.name[q], &same));
      if (same) had = q;
    }
    PetscCall(PetscStrncpy(pic->mat.name[m], names[m], sizeof(pic->mat.name[m])));
    if (had >= 0) {
      PetscCall(PetscStrncpy(pic->mat.eos[m], old.eos[had], sizeof(pic->mat.eos[m])));
      pic->mat.gamma[m] = old.gamma[had];
      pic->mat.pinf[m]  = old.pinf[had];
    } else {
      PetscCall(PetscStrncpy(pic->mat.eos[m], "ideal", sizeof(pic->mat.eos[m])));
      pic->mat.gamma[m] = pic->gamma;
      pic->mat.pinf[m]  = 0;
    }
  }
  PetscFunctionReturn(0);
}

/*@ PICGetNumberOfMaterials - the number of materials, 0 for a run of one gas. Not Collective. Level: intermediate @*/
PetscErrorCode PICGetNumberOfMaterials(PIC pic, PetscInt *n)
{
  PetscFunctionBegin;
  PetscValidHeaderSpecific(pic, PIC_CLASSID, 1);
  *n = pic->mat.n;
  PetscFunctionReturn(0);
}

/*@C PICGetMaterialName - the name of material m (0 <= m < PICGetNumberOfMaterials()). Not Collective. Level: intermediate @*/
PetscErrorCode PICGetMaterialName(PIC pic, PetscInt m, const char *name[])
{
  PetscFunctionBegin;
  PetscValidHeaderSpecific(pic, PIC_CLASSID, 1);
  PetscCheck(m >= 0 && m < pic->mat.n, PETSC_COMM_SELF, PETSC_ERR_ARG_OUTOFRANGE, "material %" PetscInt_FMT " does not exist: the run has %" PetscInt_FMT " materials", m, pic->mat.n);
  *name = pic->mat.name[m];
  PetscFunctionReturn(0);
}

/*@C
   PICGetMaterialIndex - the index of the material called name; an error that lists the
   materials if there is none of that name. Not Collective.

   Level: intermediate
@*/
PetscErrorCode PICGetMaterialIndex(PIC pic, const char name[], PetscInt *m)
{
  char list[PIC_MAX_MATERIALS * 34];

  PetscFunctionBegin;
  PetscValidHeaderSpecific(pic, PIC_CLASSID, 1);
  for (PetscInt q = 0; q < pic->mat.n; q++) {
    PetscBool same;
    PetscCall(PetscStrcmp(name, pic->mat.name[q], &same));
    if (same) {
      *m = q;
      PetscFunctionReturn(0);
    }
  }
  MaterialNames(pic, list, sizeof(list));
  SETERRQ(PetscObjectComm((PetscObject)pic), PETSC_ERR_ARG_UNKNOWN_TYPE, "unknown material '%s': %s%s", name, pic->mat.n ? "the materials are " : "the run has no materials (-pic_materials)", list);
}

/*@C
   PICMaterialSetEOS - the equation of state of a material

   Logically Collective; before PICSetUp()

   Input Parameters:
+  pic - the object
.  name - the material's name
.  eos - a registered equation of state that is a stiffened gas: "ideal", "stiffened", or one
         whose create routine calls PICEOSSetStiffenedGas()
.  gamma - its gamma, > 1
-  pinf - its p_inf >= 0 (0 for "ideal"); PETSC_DEFAULT: the EOS's own

   Level: intermediate

.seealso: PICSetMaterials(), PICMaterialGetEOS()
@*/
PetscErrorCode PICMaterialSetEOS(PIC pic, const char name[], const char eos[], PetscReal gamma, PetscReal pinf)
{
  PetscInt  m;
  PetscBool stiff, ideal;
  PetscReal pinf0;

  PetscFunctionBegin;
  PetscValidHeaderSpecific(pic, PIC_CLASSID, 1);
  PetscCheck(!pic->setupcalled, PetscObjectComm((PetscObject)pic), PETSC_ERR_ORDER, "PICMaterialSetEOS() must come before PICSetUp()");
  PetscCall(PICGetMaterialIndex(pic, name, &m));
  PetscCall(EOSKind(pic, name, eos, &stiff, &pinf0));
  PetscCheck(stiff, PetscObjectComm((PetscObject)pic), PETSC_ERR_SUP, "-pic_material_%s_eos %s: a material's equation of state must be a stiffened gas (ideal, stiffened, or one registered with PICEOSSetStiffenedGas()); '%s' is made of array routines, which a mixed cell cannot average", name, eos, eos);
  if (pinf == (PetscReal)PETSC_DEFAULT) pinf = pinf0;
  PetscCall(PetscStrcmp(eos, "ideal", &ideal));
  PetscCheck(gamma > 1 && !PetscIsInfOrNanReal(gamma), PetscObjectComm((PetscObject)pic), PETSC_ERR_ARG_OUTOFRANGE, "-pic_material_%s_gamma %g is out of range: need a finite gamma > 1", name, (double)gamma);
  PetscCheck(pinf >= 0 && !PetscIsInfOrNanReal(pinf), PetscObjectComm((PetscObject)pic), PETSC_ERR_ARG_OUTOFRANGE, "-pic_material_%s_eos_pinf %g is out of range: need a finite p_inf >= 0", name, (double)pinf);
  PetscCheck(!ideal || pinf == 0, PetscObjectComm((PetscObject)pic), PETSC_ERR_ARG_INCOMP, "material '%s': the ideal gas has p_inf = 0, not %g (use -pic_material_%s_eos stiffened)", name, (double)pinf, name);
  PetscCall(PetscStrncpy(pic->mat.eos[m], eos, sizeof(pic->mat.eos[m])));
  pic->mat.gamma[m] = gamma;
  pic->mat.pinf[m]  = pinf;
  PetscFunctionReturn(0);
}

/*@C PICMaterialGetEOS - the EOS name, gamma and p_inf of material m (any may be NULL). Not Collective. Level: intermediate @*/
PetscErrorCode PICMaterialGetEOS(PIC pic, PetscInt m, const char *eos[], PetscReal *gamma, PetscReal *pinf)
{
  PetscFunctionBegin;
  PetscValidHeaderSpecific(pic, PIC_CLASSID, 1);
  PetscCheck(m >= 0 && m < pic->mat.n, PETSC_COMM_SELF, PETSC_ERR_ARG_OUTOFRANGE, "material %" PetscInt_FMT " does not exist: the run has %" PetscInt_FMT " materials", m, pic->mat.n);
  if (eos) *eos = pic->mat.eos[m];
  if (gamma) *gamma = pic->mat.gamma[m];
  if (pinf) *pinf = pic->mat.pinf[m];
  PetscFunctionReturn(0);
}

/*@C
   PICSceneSetMaterials - sets which material the scene puts where: fn(pic, n, x[], mat[], ctx)
   fills the index of the material (PICGetMaterialIndex()) at each of the n positions x[]

   Level: advanced

.seealso: PICSetMaterials(), PICSceneSetExactMaterials()
@*/
PetscErrorCode PICSceneSetMaterials(PIC pic, PICMaterialFn fn, void *ctx)
{
  PetscFunctionBegin;
  PetscValidHeaderSpecific(pic, PIC_CLASSID, 1);
  pic->scene.material    = fn;
  pic->scene.materialctx = ctx;
  PetscFunctionReturn(0);
}

/*@C
   PICSceneSetExactMaterials - the material of the scene's exact solution: fn(pic, t, n, x[],
   mat[], ctx) at time t (the reference's internal energies are taken with each position's EOS)

   Level: advanced

.seealso: PICSceneSetExact(), PICSceneSetMaterials()
@*/
PetscErrorCode PICSceneSetExactMaterials(PIC pic, PICExactMaterialFn fn, void *ctx)
{
  PetscFunctionBegin;
  PetscValidHeaderSpecific(pic, PIC_CLASSID, 1);
  pic->scene.exactmaterial    = fn;
  pic->scene.exactmaterialctx = ctx;
  PetscFunctionReturn(0);
}

/* -pic_materials and each material's EOS, inside PICSetFromOptions()'s block, after the gas's
   own options (PICEOSSetFromOptions()) */
PetscErrorCode PICMaterialsSetFromOptions(PIC pic, PetscOptionItems *PetscOptionsObject)
{
  char      buf[PIC_MAX_MATERIALS * 34], cur[PIC_MAX_MATERIALS * 34];
  PetscBool set;

  PetscFunctionBegin;
  MaterialNamesSep(pic, cur, sizeof(cur), ",");
  PetscCall(PICOptionsString(PetscOptionsObject, "-pic_materials", "Materials of the flow, names separated by commas (2 to 16; each with -pic_material_NAME_eos, _gamma, _eos_pinf); none: one gas (-pic_eos, -pic_gamma)", "PICSetMaterials", cur, buf, sizeof(buf), &set, "two to 16 names separated by commas"));
  if (set) {
    char       *names[PIC_MAX_MATERIALS + 1], *s = buf;
    PetscInt    n = 0;
    const char *c[PIC_MAX_MATERIALS];
    while (s && *s && n <= PIC_MAX_MATERIALS) {
      names[n++] = s;
      s          = strchr(s, ',');
      if (s) *s++ = 0;
    }
    for (PetscInt m = 0; m < PetscMin(n, PIC_MAX_MATERIALS); m++) c[m] = names[m];
    PetscCheck(n >= 2 && n <= PIC_MAX_MATERIALS, PetscOptionsObject->comm, PETSC_ERR_ARG_OUTOFRANGE, "-pic_materials '%s': %s%" PetscInt_FMT " names: need 2 to %d separated by commas", cur, n > PIC_MAX_MATERIALS ? "more than " : "", PetscMin(n, PIC_MAX_MATERIALS), PIC_MAX_MATERIALS);
    PetscCall(PICSetMaterials(pic, n, c));
  }
  if (pic->mat.n < 2) PetscFunctionReturn(0);
  PetscCall(PICOptionsNoteName(pic, "-pic_materials_strain"));
  {
    /* the project's choice reader: an empty value is an error (PetscOptionsEnum() took '' as no change) */
    PetscInt strain = (PetscInt)pic->mat.strain;
    PetscCall(PICOptionsChoice(PetscOptionsObject, "-pic_materials_strain", "individual densities: a mixed cell's volume change shared by its materials alike (uniform) or by their compressibility (bulk: material m's strain div u K_mix/K_m, K_m = rho_m c_m^2, Wood's K_mix)", "PICSetFromOptions", PICMaterialsStrainTypes, &strain));
    pic->mat.strain = (PICMaterialsStrain)strain;
  }
  PetscCall(PICOptionsNoteName(pic, "-pic_materials_relax"));
  PetscCall(PetscOptionsBool("-pic_materials_relax", "individual densities: bring the materials of a mixed cell to one pressure after each step, exchanging volume at that pressure", "PICSetFromOptions", pic->mat.relax, &pic->mat.relax, NULL));
  /* the one gas's options would be silently ignored */
  {
    const char *one[3] = {"-pic_gamma", "-pic_eos", "-pic_eos_pinf"};
    for (int q = 0; q < 3; q++) {
      PetscBool given;
      char      name[256];
      PetscCall(PetscOptionsHasName(PetscOptionsObject->options, PetscOptionsObject->prefix, one[q], &given));
      PetscCall(PICOptionName(PetscOptionsObject->prefix, one[q], name, sizeof(name)));
      PetscCheck(!given, PetscOptionsObject->comm, PETSC_ERR_ARG_INCOMP, "%s sets the one gas of a run without materials; this run has %" PetscInt_FMT " (%s, ...): use %s_%s%s", name, pic->mat.n, pic->mat.name[0], "-pic_material", pic->mat.name[0], q == 0 ? "_gamma" : (q == 1 ? "_eos" : "_eos_pinf"));
    }
  }
  for (PetscInt m = 0; m < pic->mat.n; m++) {
    char      opt[3][96], text[160], eos[64];
    PetscReal gamma = pic->mat.gamma[m], pinf = pic->mat.pinf[m];
    PetscBool eset, ideal;
    PetscCall(PetscSNPrintf(opt[0], sizeof(opt[0]), "-pic_material_%s_eos", pic->mat.name[m]));
    PetscCall(PetscSNPrintf(opt[1], sizeof(opt[1]), "-pic_material_%s_gamma", pic->mat.name[m]));
    PetscCall(PetscSNPrintf(opt[2], sizeof(opt[2]), "-pic_material_%s_eos_pinf", pic->mat.name[m]));
    PetscCall(PetscSNPrintf(text, sizeof(text), "Material %s", pic->mat.name[m]));
    PetscOptionsHeadBegin(PetscOptionsObject, text);
    {
      const char *raw;
      PetscCall(PICOptionsGetValue(PetscOptionsObject, opt[0], "the name of a registered equation of state (-help lists them)", &raw));
    }
    PetscCall(PetscOptionsFList(opt[0], "the material's equation of state (a stiffened gas)", "PICMaterialSetEOS", PICEOSList, pic->mat.eos[m], eos, sizeof(eos), &eset));
    if (!eset) PetscCall(PetscStrncpy(eos, pic->mat.eos[m], sizeof(eos)));
    else {
      /* another EOS: its own p_inf unless the option below gives one */
      PetscBool same, stiff;
      PetscCall(PetscStrcmp(eos, pic->mat.eos[m], &same));
      if (!same) {
        PetscCall(EOSKind(pic, pic->mat.name[m], eos, &stiff, &pinf));
        (void)stiff; /* PICMaterialSetEOS() refuses an EOS of array routines */
      }
    }
    PetscCall(PICOptionsReal(PetscOptionsObject, opt[1], "the material's gamma, > 1", "PICMaterialSetEOS", &gamma, NULL, NULL));
    PetscCall(PetscStrcmp(eos, "ideal", &ideal));
    if (!ideal) PetscCall(PICOptionsReal(PetscOptionsObject, opt[2], "the material's p_inf of p = (gamma - 1) rho e - gamma p_inf, >= 0", "PICMaterialSetEOS", &pinf, NULL, NULL));
    PetscOptionsHeadEnd();
    PetscCall(PICMaterialSetEOS(pic, pic->mat.name[m], eos, gamma, pinf));
  }
  PetscFunctionReturn(0);
}

/* At the start of set-up: what a run with several materials needs and cannot do yet */
PetscErrorCode PICMaterialsCheck(PIC pic)
{
  MPI_Comm comm = PetscObjectComm((PetscObject)pic);

  PetscFunctionBegin;
  if (pic->mat.n < 2) PetscFunctionReturn(0);
  PetscCheck(pic->scene.material, comm, PETSC_ERR_ARG_WRONGSTATE, "scene '%s' does not say where its materials are (PICSceneSetMaterials()): -pic_materials needs a scene with materials (helium_air, water_air, helium_slab, contact, riemann with -pic_riemann_materials, profile with a material column)", pic->scene.name);
  PetscCheck(pic->eos.stiffened, comm, PETSC_ERR_SUP, "-pic_eos %s with -pic_materials: the run's own EOS must be a stiffened gas (each material has its own, -pic_material_NAME_eos)", pic->eos.name);
  {
    /* the material that enters at an open end: the scene's at that end */
    const PetscReal xe[2] = {pic->xmin, pic->xmax};
    for (PetscInt side = 0; side < 2; side++) {
      PetscCall((*pic->scene.material)(pic, 1, &xe[side], &pic->mat.inflow[side], pic->scene.materialctx));
      PetscCheck(pic->mat.inflow[side] >= 0 && pic->mat.inflow[side] < pic->mat.n, comm, PETSC_ERR_USER_INPUT, "scene '%s' gave material %" PetscInt_FMT " at x = %g: the run has %" PetscInt_FMT " materials", pic->scene.name, pic->mat.inflow[side], (double)xe[side], pic->mat.n);
    }
  }
  PetscCall(PetscArrayzero(pic->mat.inmass, 2 * PIC_MAX_MATERIALS));
  PetscCheck(pic->mat.strain == PIC_STRAIN_UNIFORM || (PICGetParticleMethod(pic) && PICGetParticleMethod(pic)->individual), comm, PETSC_ERR_ARG_INCOMP, "-pic_materials_strain %s needs particle densities (-pic_scheme individual): scheme '%s' has none to share a mixed cell's volume change by", PICMaterialsStrainTypes[pic->mat.strain], pic->scheme.name);
  if (pic->exch == PIC_EXCHANGE_RELAX) {
    /* relax drives the particles of a cell toward one energy per volume, which is one pressure
       only for one EOS */
    PetscCheck(!pic->exchset, comm, PETSC_ERR_SUP, "-pic_energy_exchange relax with -pic_materials: its relaxation toward one energy per volume is one pressure only for one EOS; use volume or mass");
    pic->exch = PIC_EXCHANGE_VOLUME;
  }
  PetscFunctionReturn(0);
}

/* The scene's initial state at n positions (rho, u, e), with the material of each in mat (when
   mat is not NULL and the run has materials, else 0): the scene's initial-state routine converts
   each position's pressure with that material's EOS (PICEOSComputeEnergy()) */
PetscErrorCode PICSceneInitialState(PIC pic, PetscInt n, const PetscReal x[], PetscReal rho[], PetscReal u[], PetscReal e[], PetscInt mat[])
{
  PetscInt *own = NULL, *mk = mat;

  PetscFunctionBegin;
  if (pic->mat.n >= 2) {
    if (!mk) PetscCall(PetscMalloc1(n, &own));
    if (!mk) mk = own;
    PetscCall((*pic->scene.material)(pic, n, x, mk, pic->scene.materialctx));
    for (PetscInt k = 0; k < n; k++) PetscCheck(mk[k] >= 0 && mk[k] < pic->mat.n, PETSC_COMM_SELF, PETSC_ERR_USER_INPUT, "scene '%s' gave material %" PetscInt_FMT " at x = %g: the run has %" PetscInt_FMT " materials", pic->scene.name, mk[k], (double)x[k], pic->mat.n);
    pic->mat.point  = mk;
    pic->mat.npoint = n;
  } else if (mk)
    for (PetscInt k = 0; k < n; k++) mk[k] = 0;
  {
    PetscErrorCode ierr = (*pic->scene.initial)(pic, n, x, rho, u, e, pic->scene.initialctx);
    pic->mat.point      = NULL;
    pic->mat.npoint     = 0;
    PetscCall(PetscFree(own));
    PetscCall(ierr);
  }
  PetscFunctionReturn(0);
}

/* e = e(rho, p) of n states, each by its material's EOS (the stiffened gas's formula) */
PetscErrorCode PICMaterialsEnergy(PIC pic, PetscInt n, const PetscInt mat[], const PetscReal rho[], const PetscReal p[], PetscReal e[])
{
  PetscFunctionBegin;
  for (PetscInt k = 0; k < n; k++) {
    const PetscInt  m   = mat[k];
    const PetscReal gm1 = pic->mat.gamma[m] - 1.0, gpinf = pic->mat.gamma[m] * pic->mat.pinf[m];
    e[k] = rho[k] > 0 ? (p[k] + gpinf) / (gm1 * rho[k]) : 0.0;
  }
  PetscFunctionReturn(0);
}

/* rho e = (p + gamma pinf)/(gamma - 1) of n states by their materials' EOS */
PetscErrorCode PICMaterialsEnergyDensity(PIC pic, PetscInt n, const PetscInt mat[], const PetscReal rho[], const PetscReal p[], PetscReal re[])
{
  PetscFunctionBegin;
  for (PetscInt k = 0; k < n; k++) {
    const PetscInt m = mat[k];
    re[k]            = rho[k] > 0 ? (p[k] + pic->mat.gamma[m] * pic->mat.pinf[m]) / (pic->mat.gamma[m] - 1.0) : 0.0;
  }
  PetscFunctionReturn(0);
}

/* The pressure equilibrium of the classic scheme's mixed cell: the p with
   sum_m a_m / (p + b_m) = h, a_m = (gamma_m - 1) E_m >= 0, b_m = gamma_m pinf_m, over the
   materials with a_m > 0. The left side is convex and falls with p on p > -min b_m: Newton's
   iterates from p_hi = sum a_m / h (at or right of the root) go left of the root once and then
   rise to it monotonically; a step below the pole is halved toward it. */
static PetscReal PressureEquilibrium(PetscInt n, const PetscReal a[], const PetscReal b[], PetscReal h)
{
  PetscReal asum = 0, bmin = PETSC_MAX_REAL, p;
  PetscInt  used = 0, single = -1;

  for (PetscInt m = 0; m < n; m++)
    if (a[m] > 0) {
      asum += a[m];
      bmin = PetscMin(bmin, b[m]);
      used++;
      single = m;
    }
  if (!used) return 0.0;
  if (used == 1) return a[single] / h - b[single];
  if (bmin == 0) {
    PetscBool allzero = PETSC_TRUE;
    for (PetscInt m = 0; m < n; m++)
      if (a[m] > 0 && b[m] != 0) allzero = PETSC_FALSE;
    if (allzero) return asum / h; /* ideal gases: the sum of the partial pressures */
  }
  p = asum / h;
  for (int it = 0; it < 200; it++) {
    PetscReal g = -h, dg = 0, pn;
    for (PetscInt m = 0; m < n; m++)
      if (a[m] > 0) {
        const PetscReal q = 1.0 / (p + b[m]);
        g += a[m] * q;
        dg -= a[m] * q * q;
      }
    pn = p - g / dg;
    if (!(pn > -bmin)) pn = 0.5 * (p - bmin);
    if (PetscAbsReal(pn - p) <= 1e-15 * (PetscAbsReal(pn) + bmin)) return pn;
    p = pn;
  }
  return p;
}

/* The per-material sums of the owned cells, S[4 (i nm + m) + q]: M, sum m e, V = sum m/rho_k,
   sum m rho_k e_k */
static PetscErrorCode MaterialSums(PIC pic, PetscReal *S)
{
  const PetscInt    nm = pic->mat.n, xm = pic->xm, xs = pic->xs;
  PetscInt          n;
  PICFields         f;
  const PetscInt64 *pid;

  PetscFunctionBegin;
  PetscCall(PetscArrayzero(S, 4 * xm * nm));
  PetscCall(DMSwarmGetLocalSize(pic->sw, &n));
  PetscCall(PICParticlesGetFields(pic, &f));
  PetscCall(DMSwarmGetField(pic->sw, DMSwarmField_pid, NULL, NULL, (void **)&pid));
  for (PetscInt k = 0, g = 0; k < n; k++) {
    const PetscInt c = (g = PICCellOfGridNear(pic, f.x[k], g)) - xs, m = PICParticleMaterial(pid[k]);
    PetscReal     *s;
    PetscCheck(c >= 0 && c < xm && m < nm, PETSC_COMM_SELF, PETSC_ERR_PLIB, "particle %" PetscInt_FMT " at x = %g (material %" PetscInt_FMT ") is not in a cell of this rank", k, (double)f.x[k], m);
    s = S + 4 * (c * nm + m);
    s[0] += f.m[k];
    s[1] += f.m[k] * f.e[k];
    if (f.rho) {
      s[2] += f.m[k] / f.rho[k];
      s[3] += f.m[k] * f.rho[k] * f.e[k];
    }
  }
  PetscCall(DMSwarmRestoreField(pic->sw, DMSwarmField_pid, NULL, NULL, (void **)&pid));
  PetscCall(PICParticlesRestoreFields(pic, &f));
  PetscFunctionReturn(0);
}

/* The pressure P at which the materials of a mixed cell (energies E_m = sum m e, volumes V_m)
   are in equilibrium after exchanging volume at that pressure: material m takes the volume
   V_m' = (gamma_m - 1)(E_m + P V_m) / (gamma_m (P + pinf_m)) (its energy E_m - P (V_m' - V_m)
   at the pressure P), and the volumes fill the cell's, sum V_m' = sum V_m. The left side falls
   with P (each material's p_m > -pinf_m, i.e. E_m > pinf_m V_m) on P > -min pinf_m, from +inf
   to sum (gamma_m - 1) V_m / gamma_m < V: one root, found by Newton's method kept inside the
   bracket (bisection where a step leaves it). Returns PETSC_FALSE if the cell is not fit for it
   (a material at p_m <= -pinf_m). */
static PetscBool RelaxPressure(PetscInt nm, const PetscReal *g, const PetscReal *pinf, const PetscReal *E, const PetscReal *Vm, PetscReal p0, PetscReal *P)
{
  PetscReal V = 0, lo = -PETSC_MAX_REAL, hi = PETSC_MAX_REAL, x = p0;

  for (PetscInt m = 0; m < nm; m++) {
    if (!(Vm[m] > 0)) continue;
    if (!(E[m] > pinf[m] * Vm[m])) return PETSC_FALSE;
    V += Vm[m];
    lo = PetscMax(lo, -pinf[m]);
  }
  for (int it = 0; it < 100; it++) {
    PetscReal f = -V, df = 0, xn;
    for (PetscInt m = 0; m < nm; m++) {
      if (!(Vm[m] > 0)) continue;
      {
        const PetscReal q = 1.0 / (x + pinf[m]), a = (g[m] - 1.0) / g[m];
        f += a * (E[m] + x * Vm[m]) * q;
        df += a * (Vm[m] * pinf[m] - E[m]) * q * q;
      }
    }
    if (f > 0) lo = PetscMax(lo, x);
    else hi = PetscMin(hi, x);
    xn = x - f / df;
    if (!(xn > lo && xn < hi)) xn = hi < PETSC_MAX_REAL ? 0.5 * (lo + hi) : x + 2.0 * (PetscAbsReal(x) + 1.0);
    if (PetscAbsReal(xn - x) <= 1e-15 * PetscMax(PetscAbsReal(xn), 1e-300) || (hi - lo) <= 1e-15 * PetscAbsReal(hi)) {
      *P = xn;
      return PETSC_TRUE;
    }
    x = xn;
  }
  *P = x;
  return PETSC_TRUE;
}

/*
   -pic_materials_relax (individual densities): the materials of a mixed cell brought to one
   pressure after each step by exchanging volume at that pressure (RelaxPressure()): the cell's
   volume and energy stay, each material's particles are compressed or expanded alike
   (rho_k <- rho_k / s_m, s_m = V_m'/V_m) and do the work P (s_m - 1) V_k (e_k <- e_k -
   P (s_m - 1)/rho_k). The particles of a cell move with one velocity field, so their densities
   change by one factor; in a mixed cell that compresses the soft material as much as the stiff
   one, and their pressures part: at the water-air interface the water expanded with the air
   and went into tension (p = -0.1 where the exact p* is 0.014). The relaxation is the
   infinite-rate limit of the pressure relaxation of two-phase models (Saurel and Abgrall). The
   smallest rho_k e_k of the relaxed cells lowers the deposit's minimum (the energy floor's
   test). A cell where a material's new volume or a particle's energy would not be positive is
   left as it is. Off by default: measured, it lowers
   helium_air's L1 errors by 1 % (rho) to 4 % (u, p), raises water_air's density error by 4 %
   and does not lift its negative pressures (p_min -0.128 against -0.100); docs/materials.md.
*/
/* the factors (s_m, P) of cell c in the fractions' room fac: every material's s_m = 1, the cell
   is left as it is by ApplyMixedCellFactors() */
static inline void LeaveCellAsIs(PetscReal *fac, PetscInt c, PetscInt nm)
{
  for (PetscInt m = 0; m < nm; m++) fac[2 * (c * nm + m)] = 1.0;
}

static PetscErrorCode ApplyMixedCellFactors(PIC, PetscReal *);

static PetscErrorCode RelaxMixedCells(PIC pic, PetscReal *S)
{
  const PetscInt nm = pic->mat.n, xm = pic->xm;
  PetscReal     *fac = pic->mat.frac; /* the fractions' room: (s_m, P) per cell and material */
  PetscInt       nr  = 0;

  PetscFunctionBegin;
  for (PetscInt i = 0; i < xm; i++) {
    const PetscReal *s = S + 4 * i * nm;
    PetscReal        E[PIC_MAX_MATERIALS], Vm[PIC_MAX_MATERIALS], V = 0, num = 0, P;
    PetscInt         present = 0;
    for (PetscInt m = 0; m < nm; m++) {
      fac[2 * (i * nm + m)] = 1.0;
      E[m]                  = s[4 * m + 1];
      Vm[m]                 = s[4 * m] > 0 ? s[4 * m + 2] : 0.0;
      present += Vm[m] > 0;
      V += Vm[m];
      num += (pic->mat.gamma[m] - 1.0) * E[m] - pic->mat.gamma[m] * pic->mat.pinf[m] * Vm[m];
    }
    if (present < 2 || !RelaxPressure(nm, pic->mat.gamma, pic->mat.pinf, E, Vm, num / V, &P)) continue;
    {
      /* every material's new volume positive and finite, else the cell is left as it is */
      PetscBool ok = PETSC_TRUE;
      for (PetscInt m = 0; m < nm && ok; m++) {
        if (!(Vm[m] > 0)) continue;
        const PetscReal sm        = (pic->mat.gamma[m] - 1.0) * (E[m] + P * Vm[m]) / (pic->mat.gamma[m] * (P + pic->mat.pinf[m])) / Vm[m];
        ok                        = (PetscBool)(sm > 0 && PICIsFinite(sm));
        fac[2 * (i * nm + m)]     = sm;
        fac[2 * (i * nm + m) + 1] = P;
      }
      if (!ok) {
        LeaveCellAsIs(fac, i, nm);
        continue;
      }
    }
    nr++;
  }
  if (nr) PetscCall(ApplyMixedCellFactors(pic, S));
  PetscFunctionReturn(0);
}

/*
   The volume exchange of the mixed cells (RelaxMixedCells(), PartitionMixedCells()): the
   factors (s_m, P) per cell and material in the fractions' room, s_m = 1 where a material is
   left as it is. Each particle of material m is compressed or expanded by s_m (rho_k <-
   rho_k / s_m) and does the work P (s_m - 1) m_k/rho_k (e_k <- e_k - P (s_m - 1)/rho_k); with
   sum_m s_m V_m = sum_m V_m the cell's volume and energy stay (to round-off). A cell where a
   particle's energy would go negative is left as it is. The smallest
   rho_k e_k of the changed cells lowers the deposit's minimum (the energy floor's test); the
   sums S are recomputed.
*/
static PetscErrorCode ApplyMixedCellFactors(PIC pic, PetscReal *S)
{
  const PetscInt    nm = pic->mat.n, xs = pic->xs;
  PetscReal        *fac = pic->mat.frac, *emin;
  PetscInt          n;
  PICFields         f;
  const PetscInt64 *pid;

  PetscFunctionBegin;
  PetscCall(DMSwarmGetLocalSize(pic->sw, &n));
  PetscCall(PICParticlesGetFields(pic, &f));
  PetscCall(DMSwarmGetField(pic->sw, DMSwarmField_pid, NULL, NULL, (void **)&pid));
  /* a cell where a particle's energy would go negative is left as it is (a floor would break
     the energy's conservation; with it, water_air lost 2.4e-4 of its energy at 25 cells) */
  for (PetscInt k = 0, g = 0; k < n; k++) {
    const PetscInt  c = (g = PICCellOfGridNear(pic, f.x[k], g)) - xs, m = PICParticleMaterial(pid[k]);
    const PetscReal sm = fac[2 * (c * nm + m)];
    if (sm != 1.0 && !(f.e[k] - fac[2 * (c * nm + m) + 1] * (sm - 1.0) / f.rho[k] >= 0)) {
      LeaveCellAsIs(fac, c, nm);
    }
  }
  PetscCall(VecGetArray(pic->emin, &emin));
  for (PetscInt k = 0, g = 0; k < n; k++) {
    const PetscInt  c = (g = PICCellOfGridNear(pic, f.x[k], g)) - xs, m = PICParticleMaterial(pid[k]);
    const PetscReal sm = fac[2 * (c * nm + m)];
    if (sm == 1.0) continue;
    f.e[k]   = f.e[k] - fac[2 * (c * nm + m) + 1] * (sm - 1.0) / f.rho[k];
    f.rho[k] = f.rho[k] / sm;
    emin[c]  = PetscMin(emin[c], PICExchangeByVolume(pic) ? f.rho[k] * f.e[k] : f.e[k]);
  }
  PetscCall(VecRestoreArray(pic->emin, &emin));
  PetscCall(DMSwarmRestoreField(pic->sw, DMSwarmField_pid, NULL, NULL, (void **)&pid));
  PetscCall(PICParticlesRestoreFields(pic, &f));
  PetscCall(MaterialSums(pic, S));
  PetscFunctionReturn(0);
}

/*
   -pic_materials_strain bulk (individual densities): the volume change of a mixed cell in the
   step just taken partitioned among its materials by their compressibility. The particle pass
   gives every particle of a cell the cell's one density factor, so each material's volume
   changed by the cell's 1 + d (d = tau div u, 1 + d = 1/f with f the cell's density factor):
   the stiff water as much as the soft air. The ALE mixed-cell rule gives material m the strain
   d_m = d K_mix / K_m, K_m = rho_m c_m^2 = gamma_m (p_m + pinf_m) its bulk modulus in the cell,
   1/K_mix = sum_m alpha_m / K_m (Wood's, alpha_m = V_m / V): sum_m alpha_m d_m = d, so the
   volumes still fill the cell, and materials at one pressure stay at one pressure to first
   order. Applied after the step as the exchange s_m = (1 + d_m)/(1 + d) of ApplyMixedCellFactors()
   at the cell's pressure P (sum_m s_m V_m = V: the volume and the energy stay); d = 0 (a contact
   at rest in the cell's frame) leaves the cell as it is. A cell with a material at K_m <= 0 is
   left as it is.
*/
static PetscErrorCode PartitionMixedCells(PIC pic, PetscReal *S)
{
  const PetscInt nm = pic->mat.n, xm = pic->xm, xs = pic->xs, gxs = pic->gxs;
  const PICCoef *cf  = pic->kern.coef;
  PetscReal     *fac = pic->mat.frac;
  PetscInt       nr  = 0;

  PetscFunctionBegin;
  for (PetscInt i = 0; i < xm; i++) {
    const PetscReal *s = S + 4 * i * nm;
    const PetscReal  f = cf[i + xs - gxs].rho;
    PetscReal        K[PIC_MAX_MATERIALS], V = 0, num = 0, kmixinv = 0, d;
    PetscInt         present = 0;
    PetscBool        ok      = PETSC_TRUE;
    for (PetscInt m = 0; m < nm; m++) {
      const PetscReal Vm = s[4 * m] > 0 ? s[4 * m + 2] : 0.0, gm1 = pic->mat.gamma[m] - 1.0, gpinf = pic->mat.gamma[m] * pic->mat.pinf[m];
      fac[2 * (i * nm + m)] = 1.0;
      K[m]                  = 0;
      if (!(Vm > 0)) continue;
      present++;
      V += Vm;
      num += gm1 * s[4 * m + 1] - gpinf * Vm;
      K[m] = pic->mat.gamma[m] * ((gm1 * s[4 * m + 1] - gpinf * Vm) / Vm + pic->mat.pinf[m]);
      if (!(K[m] > 0) || !PICIsFinite(K[m])) ok = PETSC_FALSE;
    }
    if (present < 2 || !ok || !(f > 0) || f == 1.0) continue;
    d = 1.0 / f - 1.0;
    for (PetscInt m = 0; m < nm; m++)
      if (K[m] > 0) kmixinv += s[4 * m + 2] / (V * K[m]);
    for (PetscInt m = 0; m < nm && ok; m++) {
      if (!(K[m] > 0)) continue;
      const PetscReal sm        = (1.0 + d / (K[m] * kmixinv)) * f;
      ok                        = (PetscBool)(sm > 0 && PICIsFinite(sm));
      fac[2 * (i * nm + m)]     = sm;
      fac[2 * (i * nm + m) + 1] = num / V;
    }
    if (!ok) {
      LeaveCellAsIs(fac, i, nm);
      continue;
    }
    nr++;
  }
  if (nr) PetscCall(ApplyMixedCellFactors(pic, S));
  PetscFunctionReturn(0);
}

/*
   The pressure and sound speed of the owned cells of a run with several materials, into the
   cell state sg (stride PIC_NF; its M, rho, e computed already), from per-material sums over
   the cell's particles: after a step all of a rank's particles are in its own cells (the pass
   deposited them, the exchange sent them to their owners). With individual densities and
   -pic_materials_relax the mixed cells are first brought to one pressure (RelaxMixedCells()).
   Keeps the sums and the mass and volume fractions for the output. Not collective.
*/
PetscErrorCode PICMaterialsCellState(PIC pic, PetscReal *sg)
{
  const PetscInt  nm = pic->mat.n, xm = pic->xm, xs = pic->xs;
  const PetscBool indiv = PICGetParticleMethod(pic)->individual, pvol = (PetscBool)(pic->pavg == PIC_PRESSURE_VOLUME);
  PetscReal      *S;

  PetscFunctionBegin;
  if (pic->mat.nsums < xm * nm) {
    PetscCall(PetscFree2(pic->mat.sums, pic->mat.frac));
    pic->mat.nsums = xm * nm;
    PetscCall(PetscMalloc2(4 * pic->mat.nsums, &pic->mat.sums, 2 * pic->mat.nsums, &pic->mat.frac));
  }
  S = pic->mat.sums;
  PetscCall(MaterialSums(pic, S));
  if (indiv && pic->mat.strain == PIC_STRAIN_BULK && pic->mat.stepped) PetscCall(PartitionMixedCells(pic, S));
  pic->mat.stepped = PETSC_FALSE;
  if (indiv && pic->mat.relax) {
    PetscCall(RelaxMixedCells(pic, S));
  }
  for (PetscInt i = 0; i < xm; i++) {
    PetscReal *restrict st = sg + i * PIC_NF, *restrict fr = pic->mat.frac + 2 * i * nm;
    const PetscReal *restrict s = S + 4 * i * nm;
    const PetscReal M = st[PIC_F_M], h = pic->hw[xs + i];
    PetscReal       p = 0, kmixinv = 0, vol[PIC_MAX_MATERIALS], a[PIC_MAX_MATERIALS], b[PIC_MAX_MATERIALS], V = 0;
    PetscBool       soft = PETSC_FALSE;
    if (!(M > 0)) {
      st[PIC_F_P] = st[PIC_F_C] = 0;
      for (PetscInt m = 0; m < nm; m++) fr[2 * m] = fr[2 * m + 1] = 0;
      continue;
    }
    if (indiv) {
      PetscReal num = 0;
      for (PetscInt m = 0; m < nm; m++) {
        const PetscReal gm1 = pic->mat.gamma[m] - 1.0, gpinf = pic->mat.gamma[m] * pic->mat.pinf[m];
        num += pvol ? gm1 * s[4 * m + 1] - gpinf * s[4 * m + 2] : gm1 * s[4 * m + 3] - gpinf * s[4 * m];
        vol[m] = s[4 * m + 2];
        V += vol[m];
      }
      p = pvol ? num / V : num / M;
    } else {
      /* the cell's internal energy M e (with the velocity spread (22)) shared by the materials'
         own energies, the spread by mass */
      PetscReal Esum = 0;
      for (PetscInt m = 0; m < nm; m++) Esum += s[4 * m + 1];
      for (PetscInt m = 0; m < nm; m++) {
        const PetscReal E = s[4 * m + 1] + (M * st[PIC_F_E] - Esum) * s[4 * m] / M;
        a[m]              = (pic->mat.gamma[m] - 1.0) * PetscMax(E, 0.0);
        b[m]              = pic->mat.gamma[m] * pic->mat.pinf[m];
      }
      p = PressureEquilibrium(nm, a, b, h);
      for (PetscInt m = 0; m < nm; m++) {
        vol[m] = a[m] > 0 ? a[m] / (p + b[m]) : 0.0;
        V += vol[m];
      }
    }
    PetscReal Msum = 0; /* the materials' masses (a pure cell's fraction exactly 1) */
    for (PetscInt m = 0; m < nm; m++) Msum += s[4 * m];
    for (PetscInt m = 0; m < nm; m++) {
      const PetscReal Mm = s[4 * m];
      fr[2 * m]          = Msum > 0 ? Mm / Msum : 0.0;
      fr[2 * m + 1]      = V > 0 ? vol[m] / V : 0.0;
      if (Mm > 0 && vol[m] > 0) {
        /* the material's own pressure in its volume: the particles' average (individual), the
           equilibrium one (classic); its stiffness rho_m c_m^2 = gamma_m (p_m + pinf_m) */
        const PetscReal gm1 = pic->mat.gamma[m] - 1.0, gpinf = pic->mat.gamma[m] * pic->mat.pinf[m];
        const PetscReal pm = indiv ? (pvol ? (gm1 * s[4 * m + 1] - gpinf * vol[m]) / vol[m] : (gm1 * s[4 * m + 3] - gpinf * Mm) / Mm) : p;
        const PetscReal K  = pic->mat.gamma[m] * (pm + pic->mat.pinf[m]);
        if (!(K > 0)) soft = PETSC_TRUE;
        else kmixinv += fr[2 * m + 1] / K;
      }
    }
    st[PIC_F_P] = p;
    /* Wood's sound speed of the mixture, 1/(rho c^2) = sum_m alpha_m / (rho_m c_m^2): the speed
       of a wave that keeps the materials of the cell at one pressure and one velocity, as the
       cell does. The largest of the materials' own speeds instead gives the light material's
       speed with the heavy one's density, an acoustic impedance rho_i c_i (of the linear
       viscosity) a thousand times too large at an air-helium contact: the light neighbour
       cells then become unstable (measured on the contact scene). A pure cell gets its
       material's c^2 = gamma (p + pinf)/rho_i, as with one gas. */
    st[PIC_F_C] = (!soft && kmixinv > 0) ? PetscSqrtReal(1.0 / (st[PIC_F_RHO] * kmixinv)) : 0.0;
  }
  PetscFunctionReturn(0);
}

/*@
   PICGetMaterialTotals - the total mass and energy (internal and kinetic) of each material
   (PICGetNumberOfMaterials() values each). The masses are conserved exactly: a particle keeps
   its material and its mass, a split halves it exactly and a merge joins particles of one
   material only. The energies are not each conserved: the materials do work on each other.

   Collective

   Output Parameters:
+  mass - the masses (may be NULL)
-  energy - the energies (may be NULL)

   Level: intermediate
@*/
PetscErrorCode PICGetMaterialTotals(PIC pic, PetscReal mass[], PetscReal energy[])
{
  PetscReal         loc[4 * PIC_MAX_MATERIALS] = {0}, tot[2 * PIC_MAX_MATERIALS];
  PetscInt          n, nm = PetscMax(pic->mat.n, 1);
  PICFields         f;
  const PetscInt64 *pid;
  MPI_Comm          comm = PetscObjectComm((PetscObject)pic);

  PetscFunctionBegin;
  PetscValidHeaderSpecific(pic, PIC_CLASSID, 1);
  PetscCheck(pic->sw || pic->scheme.ops.materialtotals, comm, PETSC_ERR_ORDER, "PICGetMaterialTotals() needs the particles of a particle scheme, or a scheme that carries materials (lagrange), after PICSetUp()");
  if (!pic->sw) PetscCall((*pic->scheme.ops.materialtotals)(pic, loc)); /* the scheme's own (lagrange's zones) */
  else {
    PetscCall(DMSwarmGetLocalSize(pic->sw, &n));
    PetscCall(PICParticlesGetFields(pic, &f));
    PetscCall(DMSwarmGetField(pic->sw, DMSwarmField_pid, NULL, NULL, (void **)&pid));
    for (PetscInt k = 0; k < n; k++) {
      const PetscInt q = pic->mat.n >= 2 ? PICParticleMaterial(pid[k]) : 0;
      PICNeumaierAdd(&loc[4 * q], &loc[4 * q + 1], f.m[k]);
      PICNeumaierAdd(&loc[4 * q + 2], &loc[4 * q + 3], f.m[k] * (f.e[k] + 0.5 * f.u[k] * f.u[k]));
    }
    PetscCall(DMSwarmRestoreField(pic->sw, DMSwarmField_pid, NULL, NULL, (void **)&pid));
    PetscCall(PICParticlesRestoreFields(pic, &f));
  }
  /* the compensated sums of every rank, added in rank order, as PICParticlesTotals() */
  PetscCall(PICSumInRankOrder(comm, 2 * nm, loc, tot, NULL));
  for (PetscInt q = 0; q < nm; q++) {
    if (mass) mass[q] = tot[2 * q];
    if (energy) energy[q] = tot[2 * q + 1];
  }
  PetscFunctionReturn(0);
}

/* The net mass of each material that came in through the open ends (collective): the ranks'
   compensated sums added in rank order */
PetscErrorCode PICMaterialsBoundaryMass(PIC pic, PetscReal in[])
{
  PetscFunctionBegin;
  PetscCall(PICSumInRankOrder(PetscObjectComm((PetscObject)pic), pic->mat.n, pic->mat.inmass, in, NULL));
  PetscFunctionReturn(0);
}

/* At the start of a run (set-up or restart): each material's mass, for the summary's balance */
PetscErrorCode PICMaterialsRecordInitial(PIC pic)
{
  PetscFunctionBegin;
  if (pic->mat.n < 2 || (!pic->sw && !pic->scheme.ops.materialtotals)) PetscFunctionReturn(0);
  PetscCall(PICGetMaterialTotals(pic, pic->mat.mass0, NULL));
  PetscCall(PetscArrayzero(pic->mat.inmass, 2 * PIC_MAX_MATERIALS)); /* a restart's balance: from its start */
  PetscFunctionReturn(0);
}

/* The summary's words of the materials: each one's relative mass change (exact: 0) and energy */
PetscErrorCode PICMaterialsSummary(PIC pic, char buf[], size_t size)
{
  PetscReal mass[PIC_MAX_MATERIALS], energy[PIC_MAX_MATERIALS], in[PIC_MAX_MATERIALS];
  size_t    len;

  PetscFunctionBegin;
  buf[0] = 0;
  if (pic->mat.n < 2 || (!pic->sw && !pic->scheme.ops.materialtotals)) PetscFunctionReturn(0);
  PetscCall(PICGetMaterialTotals(pic, mass, energy));
  PetscCall(PICMaterialsBoundaryMass(pic, in));
  for (PetscInt m = 0; m < pic->mat.n; m++) {
    PetscCall(PetscStrlen(buf, &len));
    PetscCall(PetscSNPrintf(buf + len, size - len, " mass_rel_change_%s=%.3e energy_%s=%.6e", pic->mat.name[m], pic->mat.mass0[m] > 0 ? (double)((mass[m] - pic->mat.mass0[m] - in[m]) / pic->mat.mass0[m]) : 0.0, pic->mat.name[m], (double)energy[m]));
  }
  PetscFunctionReturn(0);
}

/* The materials' lines of PICView() */
PetscErrorCode PICMaterialsView(PIC pic, PetscViewer viewer)
{
  PetscFunctionBegin;
  if (pic->mat.n < 2) PetscFunctionReturn(0);
  PetscCall(PetscViewerASCIIPrintf(viewer, "%" PetscInt_FMT " materials, a mixed cell's pressure %s:\n", pic->mat.n, pic->scheme.ops.materialtotals ? "the volume average of its zones' (each zone one material)" : (PICGetParticleMethod(pic) && PICGetParticleMethod(pic)->individual ? "the average of its particles' own" : "by pressure equilibrium of its materials")));
  for (PetscInt m = 0; m < pic->mat.n; m++) PetscCall(PetscViewerASCIIPrintf(viewer, "  material %" PetscInt_FMT " %s: %s gas, gamma %g, p_inf %g\n", m, pic->mat.name[m], pic->mat.eos[m], (double)pic->mat.gamma[m], (double)pic->mat.pinf[m]));
  PetscFunctionReturn(0);
}

/* The materials in one string, "name:eos:gamma:pinf,..." (%.17g), for the output's and the
   checkpoint's attribute "materials" ("" with one gas) */
PetscErrorCode PICMaterialsSpec(PIC pic, char buf[], size_t size)
{
  size_t len = 0;

  PetscFunctionBegin;
  buf[0] = 0;
  for (PetscInt m = 0; m < pic->mat.n; m++) {
    PetscCall(PetscSNPrintf(buf + len, size - len, "%s%s:%s:%.17g:%.17g", m ? "," : "", pic->mat.name[m], pic->mat.eos[m], (double)pic->mat.gamma[m], (double)pic->mat.pinf[m]));
    PetscCall(PetscStrlen(buf, &len));
  }
  PetscFunctionReturn(0);
}

PetscErrorCode PICMaterialsDestroy(PIC pic)
{
  PetscFunctionBegin;
  PetscCall(PetscFree2(pic->mat.sums, pic->mat.frac));
  pic->mat.nsums = 0;
  PetscFunctionReturn(0);
}

/* The bytes and number of the datasets the materials add to the output */
PetscErrorCode PICMaterialsOutputSize(PIC pic, PetscInt64 *bytes, PetscInt *nd)
{
  PetscInt np = 0;

  PetscFunctionBegin;
  if (pic->mat.n < 2) PetscFunctionReturn(0);
  if (pic->sw) PetscCall(DMSwarmGetSize(pic->sw, &np));
  *nd += 2 * pic->mat.n + 1;
  *bytes += 8 * (PetscInt64)2 * pic->mat.n * pic->cells + (PetscInt64)sizeof(PetscInt) * np + 256 * pic->mat.n;
  PetscFunctionReturn(0);
}

/*
   The materials in the output (collective): the attributes materials (the names, in the order
   of their indices) and material_eos (PICMaterialsSpec()), mass_NAME (each material's total),
   /grid/mass_fraction_NAME and /grid/volume_fraction_NAME (the mass and volume fractions of each
   cell: the particle volumes' with individual densities, the pressure equilibrium's with the
   classic scheme), and /particles/material (each particle's index, in the order of
   /particles/x)
*/
PetscErrorCode PICMaterialsViewHDF5(PIC pic, PetscViewer v)
{
  char      names[PIC_MAX_MATERIALS * 34], spec[PIC_MAX_MATERIALS * 128];
  PetscReal mass[PIC_MAX_MATERIALS];

  PetscFunctionBegin;
  if (pic->mat.n < 2) PetscFunctionReturn(0);
  MaterialNamesSep(pic, names, sizeof(names), ",");
  PetscCall(PICMaterialsSpec(pic, spec, sizeof(spec)));
  PetscCall(PetscViewerHDF5WriteAttribute(v, "/", "materials", PETSC_STRING, names));
  PetscCall(PetscViewerHDF5WriteAttribute(v, "/", "material_eos", PETSC_STRING, spec));
  if (!pic->sw && !pic->scheme.ops.materialtotals) PetscFunctionReturn(0);
  PetscCall(PICGetMaterialTotals(pic, mass, NULL));
  for (PetscInt m = 0; m < pic->mat.n; m++) {
    char attr[64];
    PetscCall(PetscSNPrintf(attr, sizeof(attr), "mass_%s", pic->mat.name[m]));
    PetscCall(PetscViewerHDF5WriteAttribute(v, "/", attr, PETSC_REAL, &mass[m]));
  }
  PetscCall(PetscViewerHDF5PushGroup(v, "/grid"));
  for (PetscInt q = 0; q < 2; q++)
    for (PetscInt m = 0; m < pic->mat.n; m++) {
      Vec            f;
      PetscReal     *a;
      char           name[64];
      PetscErrorCode ierr;
      PetscCall(DMCreateGlobalVector(pic->da1, &f));
      PetscCall(PetscSNPrintf(name, sizeof(name), "%s_fraction_%s", q ? "volume" : "mass", pic->mat.name[m]));
      PetscCall(PetscObjectSetName((PetscObject)f, name));
      PetscCall(VecGetArray(f, &a));
      for (PetscInt i = 0; i < pic->xm; i++) a[i] = pic->mat.frac ? pic->mat.frac[2 * (i * pic->mat.n + m) + q] : 0.0;
      PetscCall(VecRestoreArray(f, &a));
      ierr = VecView(f, v);
      PetscCall(VecDestroy(&f));
      PetscCall(ierr);
    }
  PetscCall(PetscViewerHDF5PopGroup(v));
  if (!pic->sw) PetscFunctionReturn(0); /* lagrange: its zones' materials are its /zones/material */
  PetscCall(PICMaterialsWriteParticles(pic, v, "/particles/material"));
  PetscFunctionReturn(0);
}

/* Each particle's material index as the dataset path of the open viewer: 32-bit integers in the
   order of the particle fields, rank by rank (a Vec would make doubles). Collective. */
PetscErrorCode PICMaterialsWriteParticles(PIC pic, PetscViewer v, const char path[])
{
  PetscInt          n;
  int              *idx;
  const PetscInt64 *pid;
  PetscErrorCode    ierr;

  PetscFunctionBegin;
  PetscCall(DMSwarmGetLocalSize(pic->sw, &n));
  PetscCall(PetscMalloc1(PetscMax(n, 1), &idx));
  PetscCall(DMSwarmGetField(pic->sw, DMSwarmField_pid, NULL, NULL, (void **)&pid));
  for (PetscInt k = 0; k < n; k++) idx[k] = (int)PICParticleMaterial(pid[k]);
  PetscCall(DMSwarmRestoreField(pic->sw, DMSwarmField_pid, NULL, NULL, (void **)&pid));
  ierr = PICViewerHDF5WriteSlices(v, path, PIC_H5_INT32, n, idx);
  PetscCall(PetscFree(idx));
  PetscCall(ierr);
  PetscFunctionReturn(0);
}
