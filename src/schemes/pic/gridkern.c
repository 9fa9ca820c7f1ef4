/*
   The cell loops of a PIC step (euler.c calls them; equation numbers of docs/method.md): the cell
   state from the deposit sums (19)-(22), the standard viscosity (13)-(15) with the CFL bound (11),
   the momentum equation (6), the face velocities (10), and the energy equation (7) with the
   transfer coefficients (17)-(18) and the density factor of the cell.

   Each is a loop over raw cell arrays without branches in its body: what differs between cells
   (an empty cell, a compression, a relaxed cell) is a selection between values computed for every
   cell, with a divisor of 1 where a cell does not need the quotient, so that the compiler can
   vectorise it (#pragma omp simd). The arithmetic of every cell that uses a value is the one of
   the scalar loops before, operation for operation (no reciprocal instead of a division, no fused
   multiply-add: the library is compiled with -ffp-contract=off), so the results are the same bit
   for bit on any instruction set: a minimum is exact in any order, and the first failed cell is
   the first flagged one.

   GCC 12 vectorises no loop that reads two or more fields of the cell state's 10-value cells
   (it needs a power-of-two stride for interleaved loads), so the loops read the state from field
   arrays, one contiguous array per field (pic->kern.fields, the fields M ... u_new of every local
   cell), which the loop that computes a field writes along with the state: StateBody() the field
   arrays from the deposit sums, PackBody() the state from them with the EOS, ViscTimeBody() w,
   MomentumBody() u_new, and euler.c the ghost cells after each exchange. Measured at 1600 x 10
   (callgrind, instructions per cell-step of the grid): 305 with the scalar loops, 232 with the
   fields copied into scratch arrays by the two loops with the most divisions, 157 with the field
   arrays (docs/performance.md).

   The loops over the options (the rules of the individual scheme, the density update, the
   energy exchange) are instantiated with those as constants. Like the particle pass they are
   compiled twice, for the baseline instruction set and for AVX2, and PICGridKernels() returns the
   copy of the instruction set the pass chose (PICParticlePassISA()).
*/
#include "../../picimpl.h"

/* the field f of cell j of a state array s0 whose cell 0 is the first owned one */
#define S(j, f) s0[(j)*PIC_NF + (f)]

/* the velocity jump D_i of the viscosity (13) across cell i from the masses m and velocities u of
   the cells i-1, i, i+1 */
static PIC_ALWAYS_INLINE PetscReal KJump(const PetscReal *restrict m, const PetscReal *restrict u, PetscInt i)
{
  return PICFaceVelocity(m[i], m[i + 1], u[i], u[i + 1]) - PICFaceVelocity(m[i - 1], m[i], u[i - 1], u[i]);
}

/*
   The cell state of the n owned cells from their deposit sums (acc, stride PIC_NA) into the field
   arrays f (leading dimension ld; PackBody() writes the state itself); hiw the cells' inverse
   widths; scr scratch of 4 n. Empty cells get the zero state. Returns the number of empty cells.
   indiv, stiff, pvol: the individual scheme's pressure average (21) of the particles' pressures,
   for a stiffened gas, the volume average. GCC 12 vectorises no loop that loads the deposit's
   6-value cells (with 8 it does), so a first loop copies them into arrays, one per sum (the
   sums m e and MP into the field arrays, where the energy stage reads them too).
*/
static PIC_ALWAYS_INLINE PetscInt StateBody(PetscInt n, const PetscReal *restrict acc, PetscReal *restrict f, PetscInt ld, const PetscReal *restrict hiw, PetscReal gm1, PetscReal gpinf, const PetscBool indiv, const PetscBool stiff, const PetscBool pvol, PetscReal *restrict scr)
{
  PetscReal *restrict fm = f + PIC_F_M * ld, *restrict fr = f + PIC_F_RHO * ld, *restrict fu = f + PIC_F_U * ld, *restrict fe = f + PIC_F_E * ld;
  PetscReal *restrict fp = f + PIC_F_P * ld, *restrict fw = f + PIC_F_W * ld, *restrict fu1 = f + PIC_F_U1 * ld;
  PetscReal *restrict me = f + PIC_K_ME * ld, *restrict mp = f + PIC_K_MP * ld;
  PetscReal *restrict am = scr, *restrict amc = am + n, *restrict amu = amc + n, *restrict amu2 = amu + n;
  PetscInt nempty = 0;

  for (PetscInt i = 0; i < n; i++) {
    const PetscReal *restrict a = acc + i * PIC_NA;
    am[i]                       = a[PIC_A_M];
    amc[i]                      = a[PIC_A_MC];
    amu[i]                      = a[PIC_A_MU];
    amu2[i]                     = a[PIC_A_MU2];
    me[i]                       = a[PIC_A_ME];
    mp[i]                       = a[PIC_A_MP];
  }
#pragma omp simd reduction(+ \
                           : nempty)
  for (PetscInt i = 0; i < n; i++) {
    const PetscReal M   = am[i] + amc[i];
    const int       gas = M > 0;
    const PetscReal Md = gas ? M : 1.0, Vd = gas ? mp[i] : 1.0; /* divisors: 1 in an empty cell */
    const PetscReal u = amu[i] / Md;
    /* (22): the kinetic energy of the velocity spread inside the cell becomes internal energy.
       The spread sum m u^2 - M u^2 is >= 0; clip the round-off below zero. */
    const PetscReal spread = PetscMax(0.5 * (amu2[i] - amu[i] * u), 0.0);
    const PetscReal e      = (me[i] + spread) / Md;
    const PetscReal rho    = M * hiw[i]; /* (8): rho_i = M_i/h_i */
    /* (21): the mass average of the particle pressures; for a stiffened gas from the sum of
       m rho_k e_k, otherwise the deposit holds the sum of m p_k itself (pass.c); or their volume
       average sum V_k p_k / sum V_k, for a stiffened gas (gamma - 1) sum m_k e_k / sum V_k -
       gamma pinf with the deposit's sum V_k = m_k/rho_k */
    const PetscReal p = indiv ? (pvol ? gm1 * me[i] / Vd - gpinf : (stiff ? gm1 * mp[i] / Md - gpinf : mp[i] / Md)) : 0.0;
    fm[i]             = gas ? M : 0.0;
    fr[i]             = gas ? rho : 0.0;
    fu[i]             = gas ? u : 0.0;
    fe[i]             = gas ? e : 0.0;
    fp[i]             = gas ? p : 0.0;
    fw[i]             = 0;
    fu1[i]            = gas ? u : 0.0;
    nempty += !gas;
  }
  return nempty;
}

/*
   The state of the n owned cells (sg, stride PIC_NF) from the field arrays f that StateBody()
   wrote, with the equation of state: eos 2 a stiffened gas's pressure p(rho, e) and sound speed
   c(rho, p) (the classic scheme), 1 its sound speed only (the individual scheme's p is the
   particles' average), 0 none (a registered EOS has filled f's p and c), 3 none and the state's
   own c kept in gas cells (the materials' rules follow, materials.c). The formulas are those of
   the EOS's loops (src/eos/eosreg.c), operation for operation. Empty cells: the zero state.
*/
static PIC_ALWAYS_INLINE void PackBody(PetscInt n, PetscReal *restrict f, PetscInt ld, PetscReal *restrict sg, PetscReal g, PetscReal pinf, PetscReal gm1, PetscReal gpinf, const int eos)
{
  PetscReal *restrict fm = f + PIC_F_M * ld, *restrict fr = f + PIC_F_RHO * ld, *restrict fe = f + PIC_F_E * ld, *restrict fp = f + PIC_F_P * ld, *restrict fc = f + PIC_F_C * ld;

  if (eos == 1 || eos == 2) {
#pragma omp simd
    for (PetscInt i = 0; i < n; i++) {
      const PetscReal rho = fr[i];
      const int       gas = rho > 0;
      const PetscReal p   = eos == 2 ? (gas ? gm1 * rho * fe[i] - gpinf : 0.0) : fp[i];
      const PetscReal q = g * (p + pinf) / (gas ? rho : 1.0), sq = PetscSqrtReal(PetscMax(q, 0.0));
      fp[i] = p;
      fc[i] = gas ? sq : 0.0;
    }
  }
  for (PetscInt i = 0; i < n; i++) {
    PetscReal *restrict s = sg + i * PIC_NF;
    const int gas         = fm[i] > 0;
    for (int q = 0; q < PIC_NKF; q++) s[q] = f[q * ld + i];
    if (eos == 3) s[PIC_F_C] = gas ? s[PIC_F_C] : 0.0;
    s[PIC_F_FL] = gas ? s[PIC_F_FL] : 0.0;
    s[PIC_F_FR] = gas ? s[PIC_F_FR] : 0.0;
  }
}

/*
   The standard viscosity (13)-(15) w of the n owned cells into the ghosted state (s0: its first
   owned cell), and their CFL bound (11) with the viscous signal speed: w acts as a diffusion of
   momentum with coefficient (nu c + mu |D|) h in compression, whose explicit limit is
   tau <= h / (2 (nu c + mu |D|)); the sum of speeds bounds both at once. Compression is D below a
   threshold just above round-off (PIC_COMPRESSION_EPS, picimpl.h): the bound must not jump on a D
   of 1e-15 that differs between rank counts, and at low Mach numbers the step without the viscous
   speed is unstable, so a disturbance grows until its D crosses the threshold.
*/
static PIC_ALWAYS_INLINE PetscReal ViscTimeBody(PetscInt n, PetscReal *restrict s0, PetscReal *restrict f, PetscInt ld, const PetscReal *restrict hw, PetscReal nu, PetscReal mu, PetscReal cfl, PetscReal *restrict b)
{
  /* the field arrays: M, u of the cells -1 .. n, rho, c of 0 .. n-1; out: w, the bounds b */
  const PetscReal *restrict m = f + PIC_F_M * ld, *restrict u = f + PIC_F_U * ld, *restrict r = f + PIC_F_RHO * ld, *restrict c = f + PIC_F_C * ld;
  PetscReal *restrict w = f + PIC_F_W * ld;
  PetscReal dt          = PETSC_MAX_REAL;

#pragma omp simd
  for (PetscInt i = 0; i < n; i++) {
    const PetscReal D    = KJump(m, u, i);
    const PetscReal au   = PetscAbsReal(u[i]);
    const PetscReal visc = D < -PIC_COMPRESSION_EPS * (au + c[i]) ? 2.0 * (nu * c[i] + mu * PetscAbsReal(D)) : 0.0;
    const PetscReal sp   = au + c[i] + visc;
    const int       use  = (m[i] > 0) & (sp > 0);
    const PetscReal bnd  = cfl * hw[i] / (use ? sp : 1.0);
    w[i]                 = PICViscosityLinear(nu, r[i], c[i], D) + PICViscosityQuadratic(mu, r[i], D);
    b[i]                 = use ? bnd : PETSC_MAX_REAL;
  }
  for (PetscInt i = 0; i < n; i++) {
    S(i, PIC_F_W) = w[i];
    dt            = PetscMin(dt, b[i]); /* a minimum: exact in any order */
  }
  return dt;
}

/* (6): u^{n+1} of the n owned cells into sg (stride PIC_NF) and the field array, from the field
   arrays of the cells -1 .. n, with the face pressures (9) (zero on a free surface) */
static PIC_ALWAYS_INLINE void MomentumBody(PetscInt n, PetscReal *restrict f, PetscInt ld, PetscReal *restrict sg, PetscReal tau)
{
  const PetscReal *restrict m = f + PIC_F_M * ld, *restrict u = f + PIC_F_U * ld, *restrict p = f + PIC_F_P * ld, *restrict w = f + PIC_F_W * ld;
  PetscReal *restrict u1 = f + PIC_F_U1 * ld;

#pragma omp simd
  for (PetscInt i = 0; i < n; i++) {
    const PetscReal M = m[i], Ml = m[i - 1], Mr = m[i + 1];
    const PetscReal Md = M > 0 ? M : 1.0;
    const PetscReal P = p[i] + w[i], Pl = p[i - 1] + w[i - 1], Pr = p[i + 1] + w[i + 1];
    const PetscReal hl = 0.5 * (Pl + P), hr = 0.5 * (P + Pr);
    const PetscReal fl = Ml > 0 ? (M > 0 ? hl : 0.0) : 0.0, fr = Mr > 0 ? (M > 0 ? hr : 0.0) : 0.0;
    const PetscReal v = u[i] - tau * (fr - fl) / Md;
    u1[i]             = M > 0 ? v : 0.0;
  }
  for (PetscInt i = 0; i < n; i++) sg[i * PIC_NF + PIC_F_U1] = u1[i];
}

/* (10) on the n + 1 faces from the left face of the first owned cell, from the field arrays of
   the cells -1 .. n: the work faces U (time averaged velocities), the move faces cf[].face (of
   the time average, avg, or of u^{n+1}) and their copy mf; U, cf and mf at the left face of the
   first owned cell */
static PIC_ALWAYS_INLINE void FacesBody(PetscInt n, const PetscReal *restrict f, PetscInt ld, PetscReal *restrict U, PICCoef *restrict cf, PetscReal *restrict mf, const PetscBool avg)
{
  const PetscReal *restrict m = f + PIC_F_M * ld, *restrict u = f + PIC_F_U * ld, *restrict u1 = f + PIC_F_U1 * ld;

#pragma omp simd
  for (PetscInt j = -1; j < n; j++) {
    const PetscReal a0 = u[j] + u1[j], a1 = u[j + 1] + u1[j + 1];
    const PetscReal M0 = m[j], M1 = m[j + 1];
    const PetscReal v0 = avg ? 0.5 * a0 : u1[j], v1 = avg ? 0.5 * a1 : u1[j + 1];
    U[j]  = PICFaceVelocity(M0, M1, 0.5 * a0, 0.5 * a1);
    mf[j] = PICFaceVelocity(M0, M1, v0, v1);
  }
  for (PetscInt j = -1; j < n; j++) cf[j].face = mf[j];
}

/*
   (7), the transfer coefficients (17)-(18) and the density factor of the n owned cells (the first
   at index 0 of s0, acc, emin, U, cf, cflag, cs, hiw, dfac; U[i] and cf[i].face are the right face
   of cell i). Returns the first cell that fails the step (a negative or non-finite energy, a
   non-finite velocity or density factor), n if none. The constants: exvol the volume exchange,
   relax its relaxation where a shock runs through the cell (standard: the share of the standard
   viscosity's quadratic part), fac the density factor: 0 none here (1, or exp(-tau D) set by the
   caller), 1 the cell's volume ratio 1/(1 + tau D), 2 a registered update's factors dfac.
*/
static PIC_ALWAYS_INLINE PetscInt EnergyBody(PetscInt n, const PetscReal *restrict f, PetscInt ld, const PetscReal *restrict emin, const PetscReal *restrict U, PICCoef *restrict cf, const PetscReal *restrict fc, PetscBool *restrict cflag, PetscReal *restrict cs, const PetscReal *restrict hiw, const PetscReal *restrict dfac, PetscReal tau, PetscReal mu, const PetscBool exvol, const PetscBool relax, const PetscBool standard, const int fac, PetscReal *restrict scr)
{
  /* the field arrays (M and u of the cells -1 .. n, the rest and the deposit's sums m e and MP
     of the cells 0 .. n-1), the move faces fc (-1 .. n-1); bcf: the failed cells */
  const PetscReal *restrict m = f + PIC_F_M * ld, *restrict u = f + PIC_F_U * ld, *restrict e = f + PIC_F_E * ld, *restrict p = f + PIC_F_P * ld;
  const PetscReal *restrict w = f + PIC_F_W * ld, *restrict v1 = f + PIC_F_U1 * ld, *restrict r = f + PIC_F_RHO * ld;
  const PetscReal *restrict me = f + PIC_K_ME * ld, *restrict vv = f + PIC_K_MP * ld;
  PetscReal *restrict bcf = scr;
  PetscInt bad            = n;
  int      nbad           = 0;
#pragma omp simd reduction(| \
                           : nbad)
  for (PetscInt i = 0; i < n; i++) {
    const PetscReal M   = m[i];
    const int       gas = M > 0;
    const PetscReal Md  = gas ? M : 1.0;
    const PetscReal dU  = U[i] - U[i - 1];
    const PetscReal e1  = e[i] - tau * (p[i] + w[i]) * dU / Md;
    const PetscReal de  = e1 - e[i];
    const PetscReal Q   = M * e1;
    const PetscReal ME = me[i], Vd = gas ? vv[i] : 1.0; /* sum m_k e_k; V_i with the volume average */
    PetscReal       S_ = ME + M * de, dev = exvol ? (Q - ME) / Vd : de, keep = 1.0, rho = 1.0;
    /* -pic_energy_exchange volume: the cell's whole change of internal energy, the increment (7)
       and the spread (22), Q - sum m_k e_k, shared in proportion to the particles' own volumes:
       particle k gets dev/rho_k with dev = (Q - sum m_k e_k)/V_i (the deposit's MP is
       V_i = sum m_k/rho_k then), which sums to Q over the cell, so that the normalisation (18)
       is 1 (but where the floor acts) */
    if (relax) {
      /* -pic_energy_exchange relax: where a shock runs through the cell, its particles' own
         pressures are not resolved there. The shock's share of the work on the cell,
         theta = wq/(|p| + w) with wq the quadratic part mu rho D^2 of the viscosity (15) (the
         part that scales with the jump; the linear part works in smooth compressions and at
         contacts too, where relaxing would conduct heat across the contact), relaxes their
         energies toward one pressure, the cell's: e_k <- (1 - theta) e_k + theta eps_i/rho_k
         with eps_i = sum m_k e_k / V_i the cell's energy per unit volume (rho_k e_k = eps_i is
         the one pressure (gamma-1) eps_i - gamma pinf for every particle). A registered
         viscosity has no such split: all of its w counts. It moves energy between the
         particles of the cell only, so the cell's total, its pressure and the particle volumes
         are those of the volume exchange; with it particle k gets keep e_k + dev/rho_k,
         keep = 1 - theta */
      const PetscReal D     = KJump(m, u, i);
      const PetscReal wq    = standard ? PICViscosityQuadratic(mu, r[i], D) : w[i];
      const int       rel   = gas & (w[i] > 0);
      const PetscReal theta = wq / (rel ? PetscAbsReal(p[i]) + w[i] : 1.0);
      keep                  = rel ? 1.0 - theta : 1.0;
      dev                   = rel ? dev + theta * ME / Vd : dev;
    }
    /* the cell's volume ratio before the step to after it: the particles move with these face
       velocities, so that is the density change of the gas they carry (the jacobian update's
       factor with linear interpolation) */
    if (fac == 1) rho = 1.0 / (1.0 + tau * (fc[i] - fc[i - 1]) * hiw[i]);
    if (fac == 2) rho = dfac[i];
    {
      const int bc = !(e1 >= 0) | !isfinite(e1) | !isfinite(v1[i]) | !(rho > 0) | !isfinite(rho);
      /* the floor is needed where a particle could go negative: e_k + de < 0, or with the volume
         exchange keep rho_k e_k + dev < 0 (emin holds the smallest rho_k e_k then; keep >= 0) */
      const int flag = gas & (emin[i] * keep + dev < 0);
      if (exvol) S_ = Q; /* the sum of m_k (e_k + dev/rho_k) */
      {
        const PetscReal a = S_ > 0 ? Q / (S_ > 0 ? S_ : 1.0) : 0.0, b = ((S_ > 0) & !flag) ? 0.0 : e1;
        cf[i].u1   = gas ? v1[i] : 0.0;
        cf[i].de   = gas ? de : 0.0;
        cf[i].dev  = gas ? dev : 0.0;
        cf[i].keep = gas ? keep : 1.0;
        cf[i].rho  = gas ? rho : 1.0;
        cf[i].a    = (gas & !flag) ? a : (gas ? cf[i].a : 0.0); /* a flagged cell's: the floor pass */
        cf[i].b    = gas ? b : 0.0;                             /* a flagged cell's e1, for the floor pass */
      }
      cflag[i] = flag ? PETSC_TRUE : PETSC_FALSE;
      cs[i]    = 0;
      bcf[i]   = (gas & bc) ? 1.0 : 0.0; /* the failed cells */
      nbad |= gas & bc;
    }
  }
  if (nbad)
    for (PetscInt i = 0; i < n; i++)
      if (bcf[i] != 0) {
        bad = i;
        break;
      }
  return bad;
}
#undef S

/* The entry points of one instruction set: the bodies above with their constants */
#define PIC_GRID_ENTRIES(SUF, ATTR) \
  ATTR static PetscInt State##SUF(PetscInt n, const PetscReal *acc, PetscReal *f, PetscInt ld, const PetscReal *hiw, PetscReal gm1, PetscReal gpinf, int mode, PetscReal *scr) \
  { \
    switch (mode) { \
    case 0: \
    case 2: \
    case 4: \
    case 6: \
      return StateBody(n, acc, f, ld, hiw, gm1, gpinf, PETSC_FALSE, PETSC_FALSE, PETSC_FALSE, scr); \
    case 1: \
      return StateBody(n, acc, f, ld, hiw, gm1, gpinf, PETSC_TRUE, PETSC_FALSE, PETSC_FALSE, scr); \
    case 3: \
      return StateBody(n, acc, f, ld, hiw, gm1, gpinf, PETSC_TRUE, PETSC_TRUE, PETSC_FALSE, scr); \
    default: \
      return StateBody(n, acc, f, ld, hiw, gm1, gpinf, PETSC_TRUE, PETSC_FALSE, PETSC_TRUE, scr); \
    } \
  } \
  ATTR static void Pack##SUF(PetscInt n, PetscReal *f, PetscInt ld, PetscReal *sg, PetscReal g, PetscReal pinf, int eos) \
  { \
    const PetscReal gm1 = g - 1.0, gpinf = g * pinf; \
    switch (eos) { \
    case 1: \
      PackBody(n, f, ld, sg, g, pinf, gm1, gpinf, 1); \
      break; \
    case 2: \
      PackBody(n, f, ld, sg, g, pinf, gm1, gpinf, 2); \
      break; \
    case 3: \
      PackBody(n, f, ld, sg, g, pinf, gm1, gpinf, 3); \
      break; \
    default: \
      PackBody(n, f, ld, sg, g, pinf, gm1, gpinf, 0); \
    } \
  } \
  ATTR static PetscReal ViscTime##SUF(PetscInt n, PetscReal *s0, PetscReal *f, PetscInt ld, const PetscReal *hw, PetscReal nu, PetscReal mu, PetscReal cfl, PetscReal *scr) \
  { \
    return ViscTimeBody(n, s0, f, ld, hw, nu, mu, cfl, scr); \
  } \
  ATTR static void Momentum##SUF(PetscInt n, PetscReal *f, PetscInt ld, PetscReal *sg, PetscReal tau) \
  { \
    MomentumBody(n, f, ld, sg, tau); \
  } \
  ATTR static void Faces##SUF(PetscInt n, const PetscReal *f, PetscInt ld, PetscReal *U, PICCoef *cf, PetscReal *mf, PetscBool avg) \
  { \
    if (avg) FacesBody(n, f, ld, U, cf, mf, PETSC_TRUE); \
    else FacesBody(n, f, ld, U, cf, mf, PETSC_FALSE); \
  } \
  ATTR static PetscInt Energy##SUF(PetscInt n, const PetscReal *f, PetscInt ld, const PetscReal *emin, const PetscReal *U, PICCoef *cf, const PetscReal *mf, PetscBool *cflag, PetscReal *cs, const PetscReal *hiw, const PetscReal *dfac, PetscReal tau, PetscReal mu, int mode, int fac, PetscReal *scr) \
  { \
    const PetscBool exvol = (PetscBool)(mode & 1), relax = (PetscBool)(mode & 2), standard = (PetscBool)(mode & 4); \
    if (!exvol) { \
      if (fac == 1) return EnergyBody(n, f, ld, emin, U, cf, mf, cflag, cs, hiw, dfac, tau, mu, PETSC_FALSE, PETSC_FALSE, PETSC_FALSE, 1, scr); \
      if (fac == 2) return EnergyBody(n, f, ld, emin, U, cf, mf, cflag, cs, hiw, dfac, tau, mu, PETSC_FALSE, PETSC_FALSE, PETSC_FALSE, 2, scr); \
      return EnergyBody(n, f, ld, emin, U, cf, mf, cflag, cs, hiw, dfac, tau, mu, PETSC_FALSE, PETSC_FALSE, PETSC_FALSE, 0, scr); \
    } \
    if (!relax) { \
      if (fac == 1) return EnergyBody(n, f, ld, emin, U, cf, mf, cflag, cs, hiw, dfac, tau, mu, PETSC_TRUE, PETSC_FALSE, PETSC_FALSE, 1, scr); \
      if (fac == 2) return EnergyBody(n, f, ld, emin, U, cf, mf, cflag, cs, hiw, dfac, tau, mu, PETSC_TRUE, PETSC_FALSE, PETSC_FALSE, 2, scr); \
      return EnergyBody(n, f, ld, emin, U, cf, mf, cflag, cs, hiw, dfac, tau, mu, PETSC_TRUE, PETSC_FALSE, PETSC_FALSE, 0, scr); \
    } \
    if (standard) { \
      if (fac == 1) return EnergyBody(n, f, ld, emin, U, cf, mf, cflag, cs, hiw, dfac, tau, mu, PETSC_TRUE, PETSC_TRUE, PETSC_TRUE, 1, scr); \
      if (fac == 2) return EnergyBody(n, f, ld, emin, U, cf, mf, cflag, cs, hiw, dfac, tau, mu, PETSC_TRUE, PETSC_TRUE, PETSC_TRUE, 2, scr); \
      return EnergyBody(n, f, ld, emin, U, cf, mf, cflag, cs, hiw, dfac, tau, mu, PETSC_TRUE, PETSC_TRUE, PETSC_TRUE, 0, scr); \
    } \
    if (fac == 1) return EnergyBody(n, f, ld, emin, U, cf, mf, cflag, cs, hiw, dfac, tau, mu, PETSC_TRUE, PETSC_TRUE, PETSC_FALSE, 1, scr); \
    if (fac == 2) return EnergyBody(n, f, ld, emin, U, cf, mf, cflag, cs, hiw, dfac, tau, mu, PETSC_TRUE, PETSC_TRUE, PETSC_FALSE, 2, scr); \
    return EnergyBody(n, f, ld, emin, U, cf, mf, cflag, cs, hiw, dfac, tau, mu, PETSC_TRUE, PETSC_TRUE, PETSC_FALSE, 0, scr); \
  } \
  static const PICGridKernelTable GridKernels##SUF = {State##SUF, Pack##SUF, ViscTime##SUF, Momentum##SUF, Faces##SUF, Energy##SUF};

PIC_GRID_ENTRIES(Baseline, )
#if defined(PICGAS_AVX2_CLONE)
PIC_GRID_ENTRIES(AVX2, __attribute__((target("avx2"))))
#endif
#undef PIC_GRID_ENTRIES

/* The cell loops of the instruction set of the particle pass (chosen at set-up, PICParticlePassISA()) */
const PICGridKernelTable *PICGridKernels(PIC pic)
{
  const char *isa = NULL;

  (void)PICParticlePassISA(pic, &isa); /* chosen (and checked) at set-up already: cannot fail here */
#if defined(PICGAS_AVX2_CLONE)
  if (isa && !strcmp(isa, "avx2")) return &GridKernelsAVX2;
#endif
  return &GridKernelsBaseline;
}
