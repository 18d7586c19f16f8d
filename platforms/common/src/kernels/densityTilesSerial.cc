/*
 * The two tile passes for devices that run a work group's threads one after another (OpenCL
 * on a CPU, e.g. PoCL): one thread per tile walks its 32x32 pairs itself, each unordered pair
 * once, both halves at once, the y atoms' sums in private arrays: no barriers (which such a
 * device pays for at every step of the warp-style walk of densityPass.cc and
 * densityForcePass.cc).  The same tiles, per-pair code and fixed-point sums as those passes.
 * For the generated per-pair code every pair is an off-diagonal one (both halves, full share).
 */
KERNEL void computeDensitiesSerial(GLOBAL const real4* RESTRICT posq, GLOBAL const int* RESTRICT particleType,
        GLOBAL const real* RESTRICT particleWeight, GLOBAL const int2* RESTRICT blockPairs,
        GLOBAL int* RESTRICT status, int maxBlockPairs, GLOBAL mm_ulong* RESTRICT rhoFixed,
        GLOBAL const real* RESTRICT globals, DENSITY_BOX_ARGS PARAMETER_ARGS) {
    const int numPairs = status[STATUS_NUM_BLOCK_PAIRS];
    if (numPairs > maxBlockPairs)
        return;
    for (int tile = GLOBAL_ID; tile < numPairs; tile += GLOBAL_SIZE) {
        const int2 blocks = blockPairs[tile];
        const bool sameBlock = (blocks.x == blocks.y);
        real rhoY[DENSITY_TILE];
        for (int jj = 0; jj < DENSITY_TILE; jj++)
            rhoY[jj] = 0;
        bool badValue = false;
        for (int k = 0; k < DENSITY_TILE; k++) {
            const int i = blocks.x*DENSITY_TILE+k;
            if (i >= NUM_ATOMS)
                break;
            const real4 posI = posq[i];
            const real weightI = particleWeight[i];
            const int typeI = particleType[i];
            if (sameBlock && !(REAL_IS_FINITE(posI.x) && REAL_IS_FINITE(posI.y) && REAL_IS_FINITE(posI.z)))
                DENSITY_ATOMIC_MIN(&status[STATUS_BAD_POSITION], i);
            real rhoI = 0;
            for (int jj = (sameBlock ? k+1 : 0); jj < DENSITY_TILE; jj++) {
                const int j = blocks.y*DENSITY_TILE+jj;
                if (j >= NUM_ATOMS)
                    break;
                const real4 posJ = posq[j];
                real3 d = make_real3(posJ.x-posI.x, posJ.y-posI.y, posJ.z-posI.z);
                DENSITY_WRAP(d)
                const real r2 = d.x*d.x+d.y*d.y+d.z*d.z;
#ifdef USE_CUTOFF
                if (!(r2 < CUTOFF_SQUARED))
                    continue;
#endif
                const real r = sqrt(r2);
                const int typeJ = particleType[j];
                real fij = 0, fji = 0;
                COMPUTE_DENSITY
                rhoI += particleWeight[j]*fij;
                rhoY[jj] += weightI*fji;
                badValue = badValue || !REAL_IS_FINITE(fij) || !REAL_IS_FINITE(fji);
            }
            if (badValue || !DENSITY_RHO_IN_RANGE(rhoI))
                DENSITY_ATOMIC_MIN(&status[STATUS_BAD_DENSITY], i);
            ATOMIC_ADD(&rhoFixed[i], DENSITY_RHO_TO_FIXED(rhoI));
        }
        for (int jj = 0; jj < DENSITY_TILE; jj++) {
            const int j = blocks.y*DENSITY_TILE+jj;
            if (j < NUM_ATOMS && !DENSITY_RHO_IN_RANGE(rhoY[jj]))
                DENSITY_ATOMIC_MIN(&status[STATUS_BAD_DENSITY], j);
            if (j < NUM_ATOMS && rhoY[jj] != 0)
                ATOMIC_ADD(&rhoFixed[j], DENSITY_RHO_TO_FIXED(rhoY[jj]));
        }
    }
}

KERNEL void computeForcesSerial(GLOBAL const real4* RESTRICT posq, GLOBAL const int* RESTRICT particleType,
        GLOBAL const real* RESTRICT particleWeight, GLOBAL const int2* RESTRICT blockPairs,
        GLOBAL int* RESTRICT status, int maxBlockPairs, GLOBAL const real* RESTRICT dFdrho,
        GLOBAL mm_ulong* RESTRICT forceBuffer, GLOBAL const int* RESTRICT sortedToDevice, GLOBAL mixed* RESTRICT energyBuffer,
        GLOBAL mm_ulong* RESTRICT virialFixed, GLOBAL mm_ulong* RESTRICT pairEnergyFixed,
        GLOBAL const real* RESTRICT globals, DENSITY_BOX_ARGS ENERGY_DERIV_ARGS PARAMETER_ARGS) {
    const int numPairs = status[STATUS_NUM_BLOCK_PAIRS];
    if (numPairs > maxBlockPairs)
        return;
    mixed energy = 0;
    INIT_ENERGY_DERIVS
    const bool diagonal = false;     // for the generated code: both halves of every pair
    const real pairShare = 1;
    for (int tile = GLOBAL_ID; tile < numPairs; tile += GLOBAL_SIZE) {
        const int2 blocks = blockPairs[tile];
        const bool sameBlock = (blocks.x == blocks.y);
        real3 forceY[DENSITY_TILE];
        for (int jj = 0; jj < DENSITY_TILE; jj++)
            forceY[jj] = make_real3(0, 0, 0);
#ifdef PER_PARTICLE_OUTPUT
        real virialY[6*DENSITY_TILE];
        real pairEnergyY[DENSITY_TILE];
        for (int jj = 0; jj < DENSITY_TILE; jj++) {
            for (int c = 0; c < 6; c++)
                virialY[6*jj+c] = 0;
            pairEnergyY[jj] = 0;
        }
#endif
        bool badValue = false;
        for (int k = 0; k < DENSITY_TILE; k++) {
            const int i = blocks.x*DENSITY_TILE+k;
            if (i >= NUM_ATOMS)
                break;
            const real4 posI = posq[i];
            const real weightI = particleWeight[i];
            const int typeI = particleType[i];
            const real dFdrhoI = dFdrho[i];
            real3 forceI = make_real3(0, 0, 0);
#ifdef PER_PARTICLE_OUTPUT
            real virialI[6] = {0, 0, 0, 0, 0, 0};
            real pairEnergyI = 0;
#endif
            for (int jj = (sameBlock ? k+1 : 0); jj < DENSITY_TILE; jj++) {
                const int j = blocks.y*DENSITY_TILE+jj;
                if (j >= NUM_ATOMS)
                    break;
                const real4 posJ = posq[j];
                real3 d = make_real3(posJ.x-posI.x, posJ.y-posI.y, posJ.z-posI.z);
                DENSITY_WRAP(d)
                const real r2 = d.x*d.x+d.y*d.y+d.z*d.z;
#ifdef USE_CUTOFF
                if (!(r2 < CUTOFF_SQUARED))
                    continue;
#endif
                const real r = sqrt(r2);
                const int typeJ = particleType[j];
                const real weightJ = particleWeight[j];
                const real dFdrhoJ = dFdrho[j];
                real dfij = 0, dfji = 0, phi = 0, dphi = 0;
                COMPUTE_PAIR
                const real dEdr = dFdrhoI*weightJ*dfij + dFdrhoJ*weightI*dfji + dphi;
                badValue = badValue || !REAL_IS_FINITE(dEdr) || !REAL_IS_FINITE(phi);
                energy += phi;
                ACCUMULATE_ENERGY_DERIVS
                const real scale = (r > 0 ? dEdr/r : (real) 0);
                forceI.x += scale*d.x; forceI.y += scale*d.y; forceI.z += scale*d.z;
                forceY[jj].x -= scale*d.x; forceY[jj].y -= scale*d.y; forceY[jj].z -= scale*d.z;
#ifdef PER_PARTICLE_OUTPUT
                const real w[6] = {d.x*d.x, d.y*d.y, d.z*d.z, d.x*d.y, d.x*d.z, d.y*d.z};
                for (int c = 0; c < 6; c++) {
                    virialI[c] -= (real) 0.5*scale*w[c];
                    virialY[6*jj+c] -= (real) 0.5*scale*w[c];
                }
                pairEnergyI += (real) 0.5*phi;
                pairEnergyY[jj] += (real) 0.5*phi;
#endif
            }
            if (badValue)
                DENSITY_ATOMIC_MIN(&status[STATUS_BAD_PAIR], i);
            ATOMIC_ADD(&forceBuffer[sortedToDevice[i]], DENSITY_TO_FIXED(forceI.x));
            ATOMIC_ADD(&forceBuffer[sortedToDevice[i]+PADDED_NUM_ATOMS], DENSITY_TO_FIXED(forceI.y));
            ATOMIC_ADD(&forceBuffer[sortedToDevice[i]+2*PADDED_NUM_ATOMS], DENSITY_TO_FIXED(forceI.z));
#ifdef PER_PARTICLE_OUTPUT
            for (int c = 0; c < 6; c++)
                ATOMIC_ADD(&virialFixed[6*i+c], DENSITY_TO_FIXED(virialI[c]));
            ATOMIC_ADD(&pairEnergyFixed[i], DENSITY_TO_FIXED(pairEnergyI));
#endif
        }
        for (int jj = 0; jj < DENSITY_TILE; jj++) {
            const int j = blocks.y*DENSITY_TILE+jj;
            if (j >= NUM_ATOMS)
                break;
            ATOMIC_ADD(&forceBuffer[sortedToDevice[j]], DENSITY_TO_FIXED(forceY[jj].x));
            ATOMIC_ADD(&forceBuffer[sortedToDevice[j]+PADDED_NUM_ATOMS], DENSITY_TO_FIXED(forceY[jj].y));
            ATOMIC_ADD(&forceBuffer[sortedToDevice[j]+2*PADDED_NUM_ATOMS], DENSITY_TO_FIXED(forceY[jj].z));
#ifdef PER_PARTICLE_OUTPUT
            for (int c = 0; c < 6; c++)
                ATOMIC_ADD(&virialFixed[6*j+c], DENSITY_TO_FIXED(virialY[6*jj+c]));
            ATOMIC_ADD(&pairEnergyFixed[j], DENSITY_TO_FIXED(pairEnergyY[jj]));
#endif
        }
    }
    energyBuffer[GLOBAL_ID] += energy;
    SAVE_ENERGY_DERIVS
}
