/* Migration of the particles: the exchange with the neighbour ranks after the particle pass,
   and the removal of particles from the swarm with room for the arrivals */
#include "../../picimpl.h"

static PetscErrorCode GrowBuffer(PetscReal **buf, PetscInt *max, PetscInt need)
{
  PetscFunctionBegin;
  if (need <= *max) PetscFunctionReturn(0);
  PetscCall(PetscFree(*buf));
  *max = PetscMax(need, 2 * *max);
  PetscCall(PetscMalloc1(*max, buf));
  PetscFunctionReturn(0);
}

/*
   Particle exchange with the neighbour ranks, in place of DMSwarmMigrate(): the particle pass
   lists the particles that crossed into a ghost cell, and a particle moves less than a cell per
   step, so it goes to the left or right neighbour. DMSwarmMigrate() would scan every particle
   three times and build its communication pattern with collective calls on each call (about
   1 ms per call at 2 x 200 000 particles, as long as the particle pass itself); this sends two
   messages per neighbour and touches only the particles that move.

   Part one, with the fields accessed: pack the leavers and exchange. Part two (PICParticlesUnpack()),
   after the leavers have been removed: append what arrived.
*/
PetscErrorCode PICParticlesExchange(PIC pic, PICFields *f, PetscInt nleave)
{
  const PetscInt w = PICPackWidth(pic), n = nleave;
  MPI_Comm       comm = PetscObjectComm((PetscObject)pic);
  MPI_Request    req[8];
  PetscInt       nreq = 0;
  PetscInt64    *pid;
  PetscDataType  type;

  PetscFunctionBegin;
  PetscCall(DMSwarmGetField(pic->sw, DMSwarmField_pid, NULL, &type, (void **)&pid));
  PetscCheck(type == PETSC_INT64, PETSC_COMM_SELF, PETSC_ERR_SUP, "DMSwarm's id field is not a 64-bit integer");
  for (PetscInt q = 0; q < PICMig(pic)->nnbr; q++) PICMig(pic)->nsend[q] = 0;
  for (PetscInt q = 0; q < PICMig(pic)->nnbr; q++) PetscCall(GrowBuffer(&PICMig(pic)->sendbuf[q], &PICMig(pic)->sendmax[q], w * n));
  for (PetscInt j = 0; j < n; j++) {
    const PetscInt k = PICMig(pic)->leavers[j], c = PICCellOfGrid(pic, f->x[k]);
    PetscInt       q = (c < pic->ranges[PICMig(pic)->nbr[0]] || c >= pic->ranges[PICMig(pic)->nbr[0] + 1]) ? 1 : 0;
    PetscReal     *b;
    PetscCheck(q < PICMig(pic)->nnbr && c >= pic->ranges[PICMig(pic)->nbr[q]] && c < pic->ranges[PICMig(pic)->nbr[q] + 1], PETSC_COMM_SELF, PETSC_ERR_PLIB, "particle %" PetscInt_FMT " in cell %" PetscInt_FMT " left for a rank that is not a neighbour", k, c);
    b = PICMig(pic)->sendbuf[q] + w * PICMig(pic)->nsend[q]++;
    PICParticlePack(f, pid, k, b);
  }
  PetscCall(DMSwarmRestoreField(pic->sw, DMSwarmField_pid, NULL, NULL, (void **)&pid));
  /* counts, then the particles; nonblocking, so a periodic ring cannot deadlock */
  for (PetscInt q = 0; q < PICMig(pic)->nnbr; q++) {
    PetscCallMPI(MPI_Irecv(&PICMig(pic)->nrecv[q], 1, MPIU_INT, PICMig(pic)->nbr[q], 71, comm, &req[nreq++]));
    PetscCallMPI(MPI_Isend(&PICMig(pic)->nsend[q], 1, MPIU_INT, PICMig(pic)->nbr[q], 71, comm, &req[nreq++]));
  }
  /* the first point where a rank meets its neighbours after the particle pass: the time spent
     here is mostly waiting for a neighbour whose pass took longer (load imbalance), logged
     apart from the migration itself */
  PetscCall(PetscLogStagePush(PIC_StageWait));
  PetscCall(PetscLogEventBegin(PIC_Wait, 0, 0, 0, 0));
  PetscCallMPI(MPI_Waitall(nreq, req, MPI_STATUSES_IGNORE));
  PetscCall(PetscLogEventEnd(PIC_Wait, 0, 0, 0, 0));
  PetscCall(PetscLogStagePop());
  nreq = 0;
  for (PetscInt q = 0; q < PICMig(pic)->nnbr; q++) {
    PetscCall(GrowBuffer(&PICMig(pic)->recvbuf[q], &PICMig(pic)->recvmax[q], w * PICMig(pic)->nrecv[q]));
    PetscCallMPI(MPI_Irecv(PICMig(pic)->recvbuf[q], (PetscMPIInt)(w * PICMig(pic)->nrecv[q]), MPIU_REAL, PICMig(pic)->nbr[q], 72, comm, &req[nreq++]));
    PetscCallMPI(MPI_Isend(PICMig(pic)->sendbuf[q], (PetscMPIInt)(w * PICMig(pic)->nsend[q]), MPIU_REAL, PICMig(pic)->nbr[q], 72, comm, &req[nreq++]));
  }
  PetscCallMPI(MPI_Waitall(nreq, req, MPI_STATUSES_IGNORE));
  PetscFunctionReturn(0);
}

/* Writes the particles received from the neighbours (their deposits were summed already) into
   the slots [first, first + their number), made by PICParticlesCompact(). */
PetscErrorCode PICParticlesUnpack(PIC pic, PetscInt first)
{
  const PetscInt w     = PICPackWidth(pic);
  PetscInt       total = 0, *rank;
  PetscInt64    *pid;
  PetscMPIInt    r;
  PICFields      f;

  PetscFunctionBegin;
  for (PetscInt q = 0; q < PICMig(pic)->nnbr; q++) total += PICMig(pic)->nrecv[q];
  if (!total) PetscFunctionReturn(0);
  PetscCallMPI(MPI_Comm_rank(PetscObjectComm((PetscObject)pic), &r));
  PetscCall(PICParticlesGetFields(pic, &f));
  PetscCall(DMSwarmGetField(pic->sw, DMSwarmField_pid, NULL, NULL, (void **)&pid));
  PetscCall(DMSwarmGetField(pic->sw, DMSwarmField_rank, NULL, NULL, (void **)&rank));
  for (PetscInt q = 0, k = first; q < PICMig(pic)->nnbr; q++) {
    for (PetscInt j = 0; j < PICMig(pic)->nrecv[q]; j++, k++) {
      PICParticleUnpack(PICMig(pic)->recvbuf[q] + w * j, &f, pid, k);
      rank[k] = r;
    }
  }
  PetscCall(DMSwarmRestoreField(pic->sw, DMSwarmField_rank, NULL, NULL, (void **)&rank));
  PetscCall(DMSwarmRestoreField(pic->sw, DMSwarmField_pid, NULL, NULL, (void **)&pid));
  PetscCall(PICParticlesRestoreFields(pic, &f));
  PetscFunctionReturn(0);
}

/*
   Removes the particles of two ascending index lists (those that left the domain, those sent to
   a neighbour) and makes room for nadd more at the end, whose first index is returned in first.

   The holes are filled as DMSwarmRemovePointAtIndex() from the highest index down fills them
   (each gets the current last particle, so the particles keep the order they had before), but on
   the raw arrays of every field of the swarm and with one change of the swarm's size.
   DMSwarmRemovePointAtIndex() zeroes the swarm's whole spare buffer and may reallocate every
   field on every call.
*/
PetscErrorCode PICParticlesCompact(PIC pic, PetscInt na, const PetscInt a[], PetscInt nb, const PetscInt b[], PetscInt nadd, PetscInt *first)
{
  PetscInt n, L;

  PetscFunctionBegin;
  PetscCall(DMSwarmGetLocalSize(pic->sw, &n));
  L = n;
  if (na || nb) {
    PICFields   f;
    PetscInt64 *pid;
    PetscInt   *rank;
    PetscCall(PICParticlesGetFields(pic, &f));
    PetscCall(DMSwarmGetField(pic->sw, DMSwarmField_pid, NULL, NULL, (void **)&pid));
    PetscCall(DMSwarmGetField(pic->sw, DMSwarmField_rank, NULL, NULL, (void **)&rank));
    for (PetscInt i = na - 1, j = nb - 1; i >= 0 || j >= 0;) {
      const PetscInt ia = i >= 0 ? a[i] : -1, ib = j >= 0 ? b[j] : -1, idx = ia > ib ? ia : ib;
      if (ia > ib) i--;
      else j--;
      PetscCheck(idx >= 0 && idx < L, PETSC_COMM_SELF, PETSC_ERR_PLIB, "particle %" PetscInt_FMT " to remove is not among the %" PetscInt_FMT " left", idx, L);
      L--;
      if (idx == L) continue;
      PICParticleCopy(&f, pid, L, &f, pid, idx);
      rank[idx] = rank[L];
    }
    PetscCall(DMSwarmRestoreField(pic->sw, DMSwarmField_rank, NULL, NULL, (void **)&rank));
    PetscCall(DMSwarmRestoreField(pic->sw, DMSwarmField_pid, NULL, NULL, (void **)&pid));
    PetscCall(PICParticlesRestoreFields(pic, &f));
  }
  if (L + nadd != n) PetscCall(DMSwarmSetLocalSizes(pic->sw, L + nadd, PICSwarmBuffer(pic)));
  *first = L;
  PetscFunctionReturn(0);
}

/* The rank that owns cell c in the partition ranges[0..size] */
static inline PetscMPIInt OwnerOf(const PetscInt ranges[], PetscMPIInt size, PetscInt c)
{
  PetscMPIInt lo = 0, hi = size - 1;
  while (lo < hi) {
    const PetscMPIInt mid = (lo + hi + 1) / 2;
    if (ranges[mid] <= c) lo = mid;
    else hi = mid - 1;
  }
  return lo;
}

/*
   PICParticlesMoveToOwners - the particles to the owners of their cells in the partition
   pic->ranges (after a repartition, or a restart on another number of ranks): counts by
   MPI_Alltoall, the particles by MPI_Alltoallv, packed as the neighbour exchange packs them.
   DMSwarmMigrate() would remove each sent particle on its own, and DMSwarm zeroes the
   swarm's spare buffer on every removal. The particles that stay keep their order; those that
   arrive are appended in the order of their old ranks, so the array is three sorted pieces.
   Collective.
*/
PetscErrorCode PICParticlesMoveToOwners(PIC pic)
{
  MPI_Comm       comm = PetscObjectComm((PetscObject)pic);
  const PetscInt w    = PICPackWidth(pic);
  PetscMPIInt    size, rank, *scnt, *rcnt, *sdsp, *rdsp, *dst;
  PetscInt       n, nsend = 0, nrecv = 0, *sent, *pos, first, *rk;
  PetscReal     *sbuf, *rbuf, *fx;
  PetscInt64    *pid;
  PICFields      f;

  PetscFunctionBegin;
  PetscCallMPI(MPI_Comm_size(comm, &size));
  PetscCallMPI(MPI_Comm_rank(comm, &rank));
  PetscCall(DMSwarmGetLocalSize(pic->sw, &n));
  PetscCall(PetscCalloc4(size, &scnt, size, &rcnt, size + 1, &sdsp, size + 1, &rdsp));
  PetscCall(PetscMalloc3(size, &pos, PetscMax(1, n), &sent, PetscMax(1, n), &dst));
  /* one pass over the positions: the particles that leave, and where to */
  PetscCall(DMSwarmGetField(pic->sw, DMSwarmPICField_coor, NULL, NULL, (void **)&fx));
  for (PetscInt k = 0; k < n; k++) {
    const PetscInt c = PICCellOfGrid(pic, fx[k]);
    if (c >= pic->xs && c < pic->xs + pic->xm) continue;
    dst[nsend] = OwnerOf(pic->ranges, size, c);
    scnt[dst[nsend]]++;
    sent[nsend++] = k;
  }
  PetscCall(DMSwarmRestoreField(pic->sw, DMSwarmPICField_coor, NULL, NULL, (void **)&fx));
  PetscCallMPI(MPI_Alltoall(scnt, 1, MPI_INT, rcnt, 1, MPI_INT, comm));
  for (PetscMPIInt r = 0; r < size; r++) {
    PetscCheck((PetscInt64)sdsp[r] + (PetscInt64)w * scnt[r] < PETSC_MPI_INT_MAX && (PetscInt64)rdsp[r] + (PetscInt64)w * rcnt[r] < PETSC_MPI_INT_MAX, PETSC_COMM_SELF, PETSC_ERR_SUP, "a repartition moves more than 2^31 values to or from one rank; use more ranks");
    sdsp[r + 1] = sdsp[r] + w * scnt[r];
    rdsp[r + 1] = rdsp[r] + w * rcnt[r];
    nrecv += rcnt[r];
    scnt[r] *= w;
    rcnt[r] *= w;
  }
  PetscCall(PetscMalloc2(PetscMax(1, (PetscInt)sdsp[size]), &sbuf, PetscMax(1, (PetscInt)rdsp[size]), &rbuf));
  for (PetscMPIInt r = 0; r < size; r++) pos[r] = sdsp[r];
  PetscCall(PICParticlesGetFields(pic, &f));
  PetscCall(DMSwarmGetField(pic->sw, DMSwarmField_pid, NULL, NULL, (void **)&pid));
  for (PetscInt j = 0; j < nsend; j++) {
    PICParticlePack(&f, pid, sent[j], sbuf + pos[dst[j]]);
    pos[dst[j]] += w;
  }
  PetscCall(DMSwarmRestoreField(pic->sw, DMSwarmField_pid, NULL, NULL, (void **)&pid));
  PetscCall(PICParticlesRestoreFields(pic, &f));
  PetscCallMPI(MPI_Alltoallv(sbuf, scnt, sdsp, MPIU_REAL, rbuf, rcnt, rdsp, MPIU_REAL, comm));
  PetscCall(PICParticlesCompact(pic, nsend, sent, 0, NULL, nrecv, &first));
  PetscCall(PICParticlesGetFields(pic, &f));
  PetscCall(DMSwarmGetField(pic->sw, DMSwarmField_pid, NULL, NULL, (void **)&pid));
  PetscCall(DMSwarmGetField(pic->sw, DMSwarmField_rank, NULL, NULL, (void **)&rk));
  for (PetscInt j = 0; j < nrecv; j++) {
    PICParticleUnpack(rbuf + w * j, &f, pid, first + j);
    rk[first + j] = rank;
  }
  PetscCall(DMSwarmRestoreField(pic->sw, DMSwarmField_rank, NULL, NULL, (void **)&rk));
  PetscCall(DMSwarmRestoreField(pic->sw, DMSwarmField_pid, NULL, NULL, (void **)&pid));
  PetscCall(PICParticlesRestoreFields(pic, &f));
  PetscCall(PetscFree2(sbuf, rbuf));
  PetscCall(PetscFree3(pos, sent, dst));
  PetscCall(PetscFree4(scnt, rcnt, sdsp, rdsp));
  PetscFunctionReturn(0);
}
