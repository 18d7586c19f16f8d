/*
 * Pass 1, the densities: rho_i += m_j f_{t_i t_j}(r_ij) over the block pairs, one work
 * group of DENSITY_TILE threads per tile.  Thread k holds atom k of block x; the atoms of
 * block y sit in local memory.  On an off-diagonal tile both halves of each pair are
 * summed at once: at step s thread k meets atom (k+s) mod 32 of block y, so no two threads
 * touch the same y atom in a step and its sum stays in local memory without atomics.  On a
 * diagonal tile each thread sums its own atom over the other 31 (every ordered pair once).
 * The totals go into the fixed-point array rhoFixed with one atomic add per atom and tile.
 */
KERNEL void computeDensities(GLOBAL const real4* RESTRICT posq, GLOBAL const int* RESTRICT particleType,
        GLOBAL const real* RESTRICT particleWeight, GLOBAL const int2* RESTRICT blockPairs,
        GLOBAL int* RESTRICT status, int maxBlockPairs, GLOBAL mm_ulong* RESTRICT rhoFixed,
        GLOBAL const real* RESTRICT globals, DENSITY_BOX_ARGS PARAMETER_ARGS) {
    LOCAL real4 posY[DENSITY_TILE];
    LOCAL real weightY[DENSITY_TILE];
    LOCAL int typeY[DENSITY_TILE];
    LOCAL real rhoY[DENSITY_TILE];
    const int numPairs = status[STATUS_NUM_BLOCK_PAIRS];
    if (numPairs > maxBlockPairs)
        return;  // the list overflowed: the host enlarges it and evaluates again
    const int k = LOCAL_ID;
    for (int tile = GROUP_ID; tile < numPairs; tile += NUM_GROUPS) {
        const int2 blocks = blockPairs[tile];
        const int i = blocks.x*DENSITY_TILE+k;
        const int jLoad = blocks.y*DENSITY_TILE+k;
        SYNC_THREADS;
        posY[k] = posq[jLoad];
        weightY[k] = (jLoad < NUM_ATOMS ? particleWeight[jLoad] : 0);
        typeY[k] = particleType[jLoad];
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
            const int jj = (diagonal ? step : (k+step) & (DENSITY_TILE-1));
            const int j = blocks.y*DENSITY_TILE+jj;
            const real4 posJ = posY[jj];
            real3 d = make_real3(posJ.x-posI.x, posJ.y-posI.y, posJ.z-posI.z);
            DENSITY_WRAP(d)
            const real r2 = d.x*d.x+d.y*d.y+d.z*d.z;
            bool include = (i < NUM_ATOMS && j < NUM_ATOMS && (!diagonal || jj != k));
#ifdef USE_CUTOFF
            include = include && r2 < CUTOFF_SQUARED;
#endif
            if (include) {
                const real r = sqrt(r2);
                const int typeJ = typeY[jj];
                real fij = 0, fji = 0;
                COMPUTE_DENSITY
                rhoI += weightY[jj]*fij;
                if (!diagonal)
                    rhoY[jj] += weightI*fji;
                badValue = badValue || !REAL_IS_FINITE(fij) || !REAL_IS_FINITE(fji);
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
