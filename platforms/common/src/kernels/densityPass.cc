/*
 * The two tile passes for GPUs, one work group of DENSITY_TILE threads per tile (block pair).
 * Thread k holds atom k of block x; the atoms of block y sit in local memory.  On an
 * off-diagonal tile both halves of each pair are summed at once: at step s thread k meets
 * atom (k+s) mod 32 of block y, so no two threads touch the same y atom in a step and its
 * sums stay in local memory without atomics.  On a diagonal tile each thread sums its own
 * atom over the other 31 (every ordered pair once).  What a pair adds: densityPairs.cc.
 * The tiles are findBlockPairs' list (blockPairs; blockPairStart and the boxes are the
 * serial walk's, unused here: both walks take the same arguments).
 *
 *   pass 1, computeDensities: rho_i += m_j f_{t_i t_j}(r_ij), into rhoFixed;
 *   (computeEmbedding, densityEmbedding.cc: F(rho_i), F'(rho_i));
 *   pass 2, computeForces: dE/dr_ij (r_j - r_i)/r_ij on i and the opposite on j, phi into the
 *   energy buffer; with PER_PARTICLE_OUTPUT each atom also gets half of every pair's virial
 *   and of its phi.
 */

/* A tile's start, both passes: its blocks, thread k's atom i of x, the y atom jLoad it loads
 * into local memory, with the y atoms' weight and type (after everyone is done with the
 * last tile). */
#define DENSITY_WARP_LOAD_TILE \
        const int2 blocks = blockPairs[tile]; \
        const int i = blocks.x*DENSITY_TILE+k; \
        const int jLoad = blocks.y*DENSITY_TILE+k; \
        SYNC_THREADS; \
        posY[k] = posq[jLoad]; \
        weightY[k] = (jLoad < NUM_ATOMS ? particleWeight[jLoad] : 0); \
        typeY[k] = particleType[jLoad];

/* The atom of block y that thread k meets at a step of the walk. */
#define DENSITY_WARP_PARTNER(diagonal, k, step) ((diagonal) ? (step) : ((k)+(step)) & (DENSITY_TILE-1))

KERNEL void computeDensities(DENSITY_PASS_ARGS) {
    LOCAL real4 posY[DENSITY_TILE];
    LOCAL real weightY[DENSITY_TILE];
    LOCAL int typeY[DENSITY_TILE];
    LOCAL real rhoY[DENSITY_TILE];
    if (DENSITY_SKIP_EVALUATION(status, maxBlockPairs))
        return;  // the host rebuilds or enlarges the list and evaluates again
    const int numPairs = status[STATUS_NUM_BLOCK_PAIRS];
    const int k = LOCAL_ID;
    for (int tile = GROUP_ID; tile < numPairs; tile += NUM_GROUPS) {
        DENSITY_WARP_LOAD_TILE
        rhoY[k] = 0;
        SYNC_THREADS;
        const real4 posI = posq[i];
        const real weightI = (i < NUM_ATOMS ? particleWeight[i] : 0);
        const int typeI = particleType[i];
        real rhoI = 0;
        bool badValue = false;
        const bool diagonal = (blocks.x == blocks.y);
        if (diagonal && i < NUM_ATOMS && !(REAL_IS_FINITE(posI.x) && REAL_IS_FINITE(posI.y) && REAL_IS_FINITE(posI.z)))
            DENSITY_ATOMIC_MIN(&status[STATUS_BAD_POSITION], i);
        for (int step = 0; step < DENSITY_TILE; step++) {
            const int jj = DENSITY_WARP_PARTNER(diagonal, k, step);
            const real4 d = densityPairOffset(posI, posY[jj], DENSITY_BOX_NAMES);
            if (i < NUM_ATOMS && blocks.y*DENSITY_TILE+jj < NUM_ATOMS && (!diagonal || jj != k) && DENSITY_IN_RANGE(d.w)) {
                const real2 f = densityPairDensity(sqrt(d.w), typeI, typeY[jj], globals, status PARAMETER_NAMES);
                rhoI += weightY[jj]*f.x;
                if (!diagonal)
                    rhoY[jj] += weightI*f.y;
                badValue = badValue || !REAL_IS_FINITE(f.x) || !REAL_IS_FINITE(f.y);
            }
            if (!diagonal)
                SYNC_WARPS;
        }
        if (badValue || !DENSITY_RHO_IN_RANGE(rhoI))
            DENSITY_ATOMIC_MIN(&status[STATUS_BAD_DENSITY], i);
        SYNC_THREADS;
        if (!diagonal && jLoad < NUM_ATOMS && !DENSITY_RHO_IN_RANGE(rhoY[k]))
            DENSITY_ATOMIC_MIN(&status[STATUS_BAD_DENSITY], jLoad);
        if (i < NUM_ATOMS)
            ATOMIC_ADD(&rhoFixed[i], DENSITY_RHO_TO_FIXED(rhoI));
        if (!diagonal && jLoad < NUM_ATOMS)
            ATOMIC_ADD(&rhoFixed[jLoad], DENSITY_RHO_TO_FIXED(rhoY[k]));
    }
}

KERNEL void computeForces(FORCE_PASS_ARGS) {
    LOCAL real4 posY[DENSITY_TILE];
    LOCAL real weightY[DENSITY_TILE];
    LOCAL int typeY[DENSITY_TILE];
    LOCAL real dFdrhoY[DENSITY_TILE];
    LOCAL real3 forceY[DENSITY_TILE];
    LOCAL real3 virialDiagonalY[DENSITY_TILE];
    LOCAL real3 virialOffDiagonalY[DENSITY_TILE];
    LOCAL real pairEnergyY[DENSITY_TILE];
    if (DENSITY_SKIP_EVALUATION(status, maxBlockPairs))
        return;
    const int numPairs = status[STATUS_NUM_BLOCK_PAIRS];
    const int k = LOCAL_ID;
    mixed energy = 0;
    INIT_ENERGY_DERIVS
    for (int tile = GROUP_ID; tile < numPairs; tile += NUM_GROUPS) {
        DENSITY_WARP_LOAD_TILE
        dFdrhoY[k] = (jLoad < NUM_ATOMS ? dFdrho[jLoad] : 0);
        forceY[k] = make_real3(0, 0, 0);
        virialDiagonalY[k] = make_real3(0, 0, 0);
        virialOffDiagonalY[k] = make_real3(0, 0, 0);
        pairEnergyY[k] = 0;
        SYNC_THREADS;
        const real4 posI = posq[i];
        const real weightI = (i < NUM_ATOMS ? particleWeight[i] : 0);
        const int typeI = particleType[i];
        const real dFdrhoI = (i < NUM_ATOMS ? dFdrho[i] : 0);
        real3 forceI = make_real3(0, 0, 0), virialDiagonalI = make_real3(0, 0, 0), virialOffDiagonalI = make_real3(0, 0, 0);
        real pairEnergyI = 0;
        bool badValue = false;
        const bool diagonal = (blocks.x == blocks.y);
        // Each ordered pair of a diagonal tile is met twice (from i and from j): half weight.
        const real pairShare = (diagonal ? (real) 0.5 : (real) 1);
        for (int step = 0; step < DENSITY_TILE; step++) {
            const int jj = DENSITY_WARP_PARTNER(diagonal, k, step);
            const real4 d = densityPairOffset(posI, posY[jj], DENSITY_BOX_NAMES);
            if (i < NUM_ATOMS && blocks.y*DENSITY_TILE+jj < NUM_ATOMS && (!diagonal || jj != k) && DENSITY_IN_RANGE(d.w)) {
                const real r = sqrt(d.w);
                const real2 term = densityPairForce(r, typeI, typeY[jj], weightI, weightY[jj], dFdrhoI, dFdrhoY[jj], diagonal,
                                                    pairShare, globals, status, energyDerivs PARAMETER_NAMES);
                badValue = badValue || !REAL_IS_FINITE(term.x) || !REAL_IS_FINITE(term.y);
                energy += pairShare*term.y;
                // Coincident atoms: no direction, no force (as the Reference kernel).
                const real scale = (r > 0 ? term.x/r : (real) 0);
                const real3 f = make_real3(scale*d.x, scale*d.y, scale*d.z);
                forceI += f;
#ifdef PER_PARTICLE_OUTPUT
                virialDiagonalI += densityHalfVirialDiagonal(scale, d);
                virialOffDiagonalI += densityHalfVirialOffDiagonal(scale, d);
                pairEnergyI += (real) 0.5*term.y;
#endif
                if (!diagonal) {
                    forceY[jj] -= f;
#ifdef PER_PARTICLE_OUTPUT
                    virialDiagonalY[jj] += densityHalfVirialDiagonal(scale, d);
                    virialOffDiagonalY[jj] += densityHalfVirialOffDiagonal(scale, d);
                    pairEnergyY[jj] += (real) 0.5*term.y;
#endif
                }
            }
            if (!diagonal)
                SYNC_WARPS;
        }
        if (badValue)
            DENSITY_ATOMIC_MIN(&status[STATUS_BAD_PAIR], i);
        SYNC_THREADS;
        if (i < NUM_ATOMS)
            densityAddAtomResults(i, forceI, virialDiagonalI, virialOffDiagonalI, pairEnergyI, forceBuffer, sortedToDevice,
                                  virialFixed, pairEnergyFixed);
        if (!diagonal && jLoad < NUM_ATOMS)
            densityAddAtomResults(jLoad, forceY[k], virialDiagonalY[k], virialOffDiagonalY[k], pairEnergyY[k], forceBuffer,
                                  sortedToDevice, virialFixed, pairEnergyFixed);
    }
    energyBuffer[GLOBAL_ID] += energy;
    SAVE_ENERGY_DERIVS
}
