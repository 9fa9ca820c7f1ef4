/*
   picgas-embed: a small host program that links the installed picgas library, the way a larger
   code would. It

   - registers its own equation of state ("noble_abel", the covolume gas
     p = (gamma - 1) rho e / (1 - b rho), with its option -PREFIX_pic_eos_covolume b) and its own
     scene ("host_sod", Sod's tube with its option -PREFIX_pic_host_sod_left_pressure);
   - runs two independent PIC objects with the prefixes "left_" and "right_" (so
     -left_pic_ppc 50 -right_pic_scene water ...), by default "left" with the host's scene and
     EOS and "right" with the built-in water shock tube (stiffened gas);
   - drives them with its own time loop, a step of each in turn (PICStep()), or with PICSolve()
     (-embed_solve);
   - with -embed_split puts them on two sub-communicators (the first half of the ranks runs
     "left", the second "right"; with one rank it runs both);
   - watches every step with a monitor of its own (PICMonitorSet());
   - reads the results through the API (time, steps, totals, a cell field, the particle count)
     and prints one line per object,
       embed: object=left ranks=1 scene=host_sod eos=noble_abel scheme=individual steps=... ;
   - writes each object's HDF5 output where -embed_output_left / -embed_output_right say.

   Build it against an installed picgas:
     cmake -S examples/embed -B build-embed -DCMAKE_PREFIX_PATH=<prefix> && cmake --build build-embed
   or with pkg-config:
     mpicc examples/embed/host.c $(PKG_CONFIG_PATH=<prefix>/lib/pkgconfig pkg-config --cflags --libs picgas) -o picgas-embed

   picgas never calls PetscInitialize() nor exits: this program owns PETSc, and every picgas
   error comes back here as a PetscErrorCode.
*/
#include <picgas.h>

/* ---- the host's equation of state: Noble-Abel, p = (gamma - 1) rho e / (1 - b rho) ---------
   c^2 = gamma p / (rho (1 - b rho)); e = p (1 - b rho) / ((gamma - 1) rho). b = 0 is the ideal
   gas (then the same numbers as -pic_eos ideal with the classic scheme, bit for bit). */
typedef struct {
  PetscReal b;
} NobleAbel;

static PetscErrorCode NobleAbelCheck(const NobleAbel *na, PetscInt n, const PetscReal rho[])
{
  PetscFunctionBegin;
  for (PetscInt i = 0; i < n; i++) PetscCheck(na->b * rho[i] < 1, PETSC_COMM_SELF, PETSC_ERR_ARG_OUTOFRANGE, "noble_abel: density %g is beyond the close packing 1/b = %g", (double)rho[i], (double)(1.0 / na->b));
  PetscFunctionReturn(0);
}

static PetscErrorCode NobleAbelPressure(PIC pic, PetscInt n, const PetscReal rho[], const PetscReal e[], PetscReal p[], void *ctx)
{
  NobleAbel *na = (NobleAbel *)ctx;
  PetscReal  g;

  PetscFunctionBegin;
  PetscCall(PICGetGamma(pic, &g));
  PetscCall(NobleAbelCheck(na, n, rho));
  for (PetscInt i = 0; i < n; i++) p[i] = (g - 1.0) * rho[i] * e[i] / (1.0 - na->b * rho[i]);
  PetscFunctionReturn(0);
}

static PetscErrorCode NobleAbelSoundSpeed(PIC pic, PetscInt n, const PetscReal rho[], const PetscReal p[], PetscReal c[], void *ctx)
{
  NobleAbel *na = (NobleAbel *)ctx;
  PetscReal  g;

  PetscFunctionBegin;
  PetscCall(PICGetGamma(pic, &g));
  PetscCall(NobleAbelCheck(na, n, rho));
  for (PetscInt i = 0; i < n; i++) c[i] = PetscSqrtReal(PetscMax(g * p[i] / (rho[i] * (1.0 - na->b * rho[i])), 0.0));
  PetscFunctionReturn(0);
}

static PetscErrorCode NobleAbelEnergy(PIC pic, PetscInt n, const PetscReal rho[], const PetscReal p[], PetscReal e[], void *ctx)
{
  NobleAbel *na = (NobleAbel *)ctx;
  PetscReal  g;

  PetscFunctionBegin;
  PetscCall(PICGetGamma(pic, &g));
  PetscCall(NobleAbelCheck(na, n, rho));
  for (PetscInt i = 0; i < n; i++) e[i] = p[i] * (1.0 - na->b * rho[i]) / ((g - 1.0) * rho[i]);
  PetscFunctionReturn(0);
}

static PetscErrorCode NobleAbelOptions(PIC pic, PetscOptionItems *PetscOptionsObject, void *ctx)
{
  NobleAbel *na = (NobleAbel *)ctx;

  PetscFunctionBegin;
  PetscOptionsHeadBegin(PetscOptionsObject, "Noble-Abel equation of state (registered by picgas-embed)");
  PetscCall(PetscOptionsReal("-pic_eos_covolume", "covolume b of p = (gamma-1) rho e / (1 - b rho), >= 0", "", na->b, &na->b, NULL));
  PetscOptionsHeadEnd();
  PetscCheck(na->b >= 0, PETSC_COMM_SELF, PETSC_ERR_ARG_OUTOFRANGE, "-pic_eos_covolume %g is out of range: need b >= 0", (double)na->b);
  PetscFunctionReturn(0);
}

/* the destroy routine of the host's contexts (the EOS's and the scene's): plain PetscNew() */
static PetscErrorCode FreeContext(void *ctx)
{
  PetscFunctionBegin;
  PetscCall(PetscFree(ctx));
  PetscFunctionReturn(0);
}

static PetscErrorCode NobleAbelCreate(PIC pic)
{
  NobleAbel *na;

  PetscFunctionBegin;
  PetscCall(PetscNew(&na));
  na->b = 0.1;
  PetscCall(PICEOSSetFunctions(pic, NobleAbelPressure, NobleAbelSoundSpeed, NobleAbelEnergy, na));
  PetscCall(PICEOSSetSetFromOptions(pic, NobleAbelOptions));
  PetscCall(PICEOSSetDestroy(pic, FreeContext));
  PetscFunctionReturn(0);
}

/* ---- the host's scene: Sod's tube, the left pressure an option; states converted to energies
   by whatever EOS the object has ------------------------------------------------------------ */
typedef struct {
  PetscReal pleft;
} HostSod;

static PetscErrorCode HostSodInitial(PIC pic, PetscInt n, const PetscReal x[], PetscReal rho[], PetscReal u[], PetscReal e[], void *ctx)
{
  HostSod *hs = (HostSod *)ctx;

  PetscFunctionBegin;
  for (PetscInt k = 0; k < n; k++) {
    rho[k] = x[k] < 0.5 ? 1.0 : 0.125;
    u[k]   = 0.0;
    e[k]   = x[k] < 0.5 ? hs->pleft : 0.1; /* pressures, turned into energies: */
  }
  PetscCall(PICEOSComputeEnergy(pic, n, rho, e, e));
  PetscFunctionReturn(0);
}

static PetscErrorCode HostSodOptions(PIC pic, PetscOptionItems *PetscOptionsObject, void *ctx)
{
  HostSod *hs = (HostSod *)ctx;

  PetscFunctionBegin;
  PetscOptionsHeadBegin(PetscOptionsObject, "host_sod scene (registered by picgas-embed)");
  PetscCall(PetscOptionsReal("-pic_host_sod_left_pressure", "pressure of the left state, > 0", "", hs->pleft, &hs->pleft, NULL));
  PetscOptionsHeadEnd();
  PetscCheck(hs->pleft > 0, PETSC_COMM_SELF, PETSC_ERR_ARG_OUTOFRANGE, "-pic_host_sod_left_pressure %g is out of range: need > 0", (double)hs->pleft);
  PetscFunctionReturn(0);
}

static PetscErrorCode HostSodCreate(PIC pic)
{
  HostSod *hs;

  PetscFunctionBegin;
  PetscCall(PetscNew(&hs));
  hs->pleft = 1.0;
  PetscCall(PICSetDomain(pic, 0.0, 1.0));
  PetscCall(PICSetFinalTime(pic, 0.2));
  PetscCall(PICSetGamma(pic, 1.4));
  PetscCall(PICSetCells(pic, 200));
  PetscCall(PICSetViscosity(pic, 0.5, 2.0));
  PetscCall(PICSceneSetInitial(pic, HostSodInitial, hs));
  PetscCall(PICSceneSetSetFromOptions(pic, HostSodOptions, hs));
  PetscCall(PICSceneSetDestroy(pic, FreeContext));
  PetscFunctionReturn(0);
}

/* ---- a monitor of the host: counts the calls and checks that they come once per step ------- */
typedef struct {
  PetscInt  calls, last;
  PetscReal tlast;
} Watch;

static PetscErrorCode WatchStep(PIC pic, PetscInt step, PetscReal t, void *ctx)
{
  Watch *w = (Watch *)ctx;

  PetscFunctionBegin;
  PetscCheck(step == w->last + 1 && t >= w->tlast, PetscObjectComm((PetscObject)pic), PETSC_ERR_PLIB, "monitor called for step %" PetscInt_FMT " at t = %g after step %" PetscInt_FMT " at t = %g", step, (double)t, w->last, (double)w->tlast);
  w->calls++;
  w->last  = step;
  w->tlast = t;
  PetscFunctionReturn(0);
}

/* ---- one object: created on comm with its prefix, the host's defaults, then its options ---- */
static PetscErrorCode ObjectCreate(MPI_Comm comm, const char prefix[], Watch *w, PIC *pic)
{
  PetscBool left;

  PetscFunctionBegin;
  PetscCall(PetscStrcmp(prefix, "left_", &left));
  PetscCall(PICCreate(comm, pic));
  PetscCall(PICSetOptionsPrefix(*pic, prefix));
  /* the host's choices; -left_pic_... / -right_pic_... override them */
  if (left) {
    PetscCall(PICSetScene(*pic, "host_sod"));
    PetscCall(PICSetEOSType(*pic, "noble_abel"));
  } else PetscCall(PICSetScene(*pic, "water"));
  PetscCall(PICSetParticlesPerCell(*pic, 50));
  PetscCall(PICSetFromOptions(*pic));
  PetscCall(PICSetUp(*pic));
  w->calls = 0;
  w->last  = -1;
  w->tlast = -1;
  PetscCall(PICMonitorSet(*pic, WatchStep, w, NULL));
  PetscFunctionReturn(0);
}

/* ---- what the host reads back through the API -------------------------------------------- */
static PetscErrorCode ObjectReport(PIC pic, const char name[], const Watch *w, const char output[])
{
  PetscReal   t, mass, energy, mass0, energy0, rmin, rmax;
  PetscInt    steps, np;
  PetscMPIInt size;
  const char *scene, *eos, *scheme;
  Vec         rho;
  MPI_Comm    comm = PetscObjectComm((PetscObject)pic);

  PetscFunctionBegin;
  PetscCallMPI(MPI_Comm_size(comm, &size));
  PetscCall(PICGetTime(pic, &t, &steps));
  PetscCall(PICGetTotals(pic, &mass, &energy));
  PetscCall(PICGetInitialTotals(pic, &mass0, &energy0));
  PetscCall(PICGetCellField(pic, "rho", &rho));
  PetscCall(VecMin(rho, NULL, &rmin));
  PetscCall(VecMax(rho, NULL, &rmax));
  PetscCall(VecDestroy(&rho));
  PetscCall(PICGetNumberOfParticles(pic, &np));
  PetscCall(PICGetScene(pic, &scene));
  PetscCall(PICGetEOSType(pic, &eos));
  PetscCall(PICGetSchemeType(pic, &scheme));
  PetscCall(PetscPrintf(comm, "embed: object=%s ranks=%d scene=%s eos=%s scheme=%s steps=%" PetscInt_FMT " time=%.10g particles=%" PetscInt_FMT " mass_change=%.3e energy_change=%.3e rho_min=%.10g rho_max=%.10g monitor_calls=%" PetscInt_FMT "\n", name, size, scene, eos, scheme, steps,
                        (double)t, np, (double)((mass - mass0) / mass0), (double)((energy - energy0) / energy0), (double)rmin, (double)rmax, w->calls));
  if (output[0]) PetscCall(PICWriteHDF5(pic, output));
  PetscFunctionReturn(0);
}

int main(int argc, char **argv)
{
  const char *name[2] = {"left", "right"}, *prefix[2] = {"left_", "right_"};
  const char *outopt[2]                     = {"-embed_output_left", "-embed_output_right"};
  char        output[2][PETSC_MAX_PATH_LEN] = {"", ""};
  PIC         pic[2]                        = {NULL, NULL};
  Watch       watch[2];
  PetscBool   split = PETSC_FALSE, solve = PETSC_FALSE, mine[2] = {PETSC_TRUE, PETSC_TRUE};
  PetscMPIInt rank, size;
  MPI_Comm    comm, sub = MPI_COMM_NULL;

  PetscCall(PetscInitialize(&argc, &argv, NULL, "picgas-embed: a host program with two PIC objects, its own EOS and scene\n"));
  PetscCall(PICEOSRegister("noble_abel", NobleAbelCreate));
  PetscCall(PICSceneRegister("host_sod", HostSodCreate));
  PetscCall(PetscOptionsGetBool(NULL, NULL, "-embed_split", &split, NULL));
  PetscCall(PetscOptionsGetBool(NULL, NULL, "-embed_solve", &solve, NULL));
  for (PetscInt q = 0; q < 2; q++) PetscCall(PetscOptionsGetString(NULL, NULL, outopt[q], output[q], sizeof(output[q]), NULL));
  comm = PETSC_COMM_WORLD; /* set by PetscInitialize() */
  PetscCallMPI(MPI_Comm_rank(PETSC_COMM_WORLD, &rank));
  PetscCallMPI(MPI_Comm_size(PETSC_COMM_WORLD, &size));
  if (split && size > 1) {
    const int color = rank < size / 2 ? 0 : 1;
    PetscCallMPI(MPI_Comm_split(PETSC_COMM_WORLD, color, rank, &sub));
    comm         = sub;
    mine[!color] = PETSC_FALSE;
  }
  for (PetscInt q = 0; q < 2; q++)
    if (mine[q]) PetscCall(ObjectCreate(comm, prefix[q], &watch[q], &pic[q]));

  if (solve) {
    for (PetscInt q = 0; q < 2; q++)
      if (mine[q]) PetscCall(PICSolve(pic[q]));
  } else {
    /* the host's own time loop: one step of each object in turn until both are done */
    PetscBool done[2] = {(PetscBool)!mine[0], (PetscBool)!mine[1]};
    while (!done[0] || !done[1]) {
      for (PetscInt q = 0; q < 2; q++) {
        TS                ts;
        TSConvergedReason reason;
        if (done[q]) continue;
        PetscCall(PICStep(pic[q]));
        /* the TS says when the final time (or -PREFIX_pic_ts_max_steps) is reached */
        PetscCall(PICGetTS(pic[q], &ts));
        PetscCall(TSGetConvergedReason(ts, &reason));
        done[q] = (PetscBool)(reason != TS_CONVERGED_ITERATING);
      }
    }
  }
  for (PetscInt q = 0; q < 2; q++)
    if (mine[q]) PetscCall(ObjectReport(pic[q], name[q], &watch[q], output[q]));
  for (PetscInt q = 0; q < 2; q++) PetscCall(PICDestroy(&pic[q]));
  if (sub != MPI_COMM_NULL) PetscCallMPI(MPI_Comm_free(&sub));
  PetscCall(PetscFinalize());
  return 0;
}
