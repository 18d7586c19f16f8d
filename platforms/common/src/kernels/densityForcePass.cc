/*
 * Pass 2, the forces: over the same tiles as pass 1,
 *     dE/dr_ij = F'(rho_i) m_j f'_ij(r) + F'(rho_j) m_i f'_ji(r) + phi'_ij(r),
 * force on i = dE/dr_ij (r_j - r_i)/r_ij, and the opposite on j; the pair energy phi goes to
 * the energy buffer.  The tile walk is pass 1's (see densityPass.cc).  Forces go into
 * OpenMM's fixed-point force buffer (x, y, z planes of PADDED_NUM_ATOMS each, at the
 * context's index sortedToDevice[i] of our sorted atom i).
 * With PER_PARTICLE_OUTPUT (getParticleVirials, getParticleEnergies) each atom also gets
 * half of every pair's virial d (x) F and half of its phi, in fixed point.
 */
KERNEL void computeForces(GLOBAL const real4* RESTRICT posq, GLOBAL const int* RESTRICT particleType,
        GLOBAL const real* RESTRICT particleWeight, GLOBAL const int2* RESTRICT blockPairs,
        GLOBAL int* RESTRICT status, int maxBlockPairs, GLOBAL const real* RESTRICT dFdrho,
        GLOBAL mm_ulong* RESTRICT forceBuffer, GLOBAL const int* RESTRICT sortedToDevice, GLOBAL mixed* RESTRICT energyBuffer,
        GLOBAL mm_ulong* RESTRICT virialFixed, GLOBAL mm_ulong* RESTRICT pairEnergyFixed,
        GLOBAL const real* RESTRICT globals, DENSITY_BOX_ARGS ENERGY_DERIV_ARGS PARAMETER_ARGS) {
    LOCAL real4 posY[DENSITY_TILE];
    LOCAL real weightY[DENSITY_TILE];
    LOCAL int typeY[DENSITY_TILE];
    LOCAL real dFdrhoY[DENSITY_TILE];
    LOCAL real3 forceY[DENSITY_TILE];
#ifdef PER_PARTICLE_OUTPUT
    LOCAL real virialY[6*DENSITY_TILE];
    LOCAL real pairEnergyY[DENSITY_TILE];
#endif
    const int numPairs = status[STATUS_NUM_BLOCK_PAIRS];
    if (numPairs > maxBlockPairs)
        return;
    const int k = LOCAL_ID;
    mixed energy = 0;
    INIT_ENERGY_DERIVS
    for (int tile = GROUP_ID; tile < numPairs; tile += NUM_GROUPS) {
        const int2 blocks = blockPairs[tile];
        const int i = blocks.x*DENSITY_TILE+k;
        const int jLoad = blocks.y*DENSITY_TILE+k;
        SYNC_THREADS;
        posY[k] = posq[jLoad];
        weightY[k] = (jLoad < NUM_ATOMS ? particleWeight[jLoad] : 0);
        typeY[k] = particleType[jLoad];
        dFdrhoY[k] = (jLoad < NUM_ATOMS ? dFdrho[jLoad] : 0);
        forceY[k] = make_real3(0, 0, 0);
#ifdef PER_PARTICLE_OUTPUT
        for (int c = 0; c < 6; c++)
            virialY[6*k+c] = 0;
        pairEnergyY[k] = 0;
        real virialI[6] = {0, 0, 0, 0, 0, 0};
        real pairEnergyI = 0;
#endif
        SYNC_THREADS;
        const real4 posI = posq[i];
        const real weightI = (i < NUM_ATOMS ? particleWeight[i] : 0);
        const int typeI = particleType[i];
        const real dFdrhoI = (i < NUM_ATOMS ? dFdrho[i] : 0);
        real3 forceI = make_real3(0, 0, 0);
        bool badValue = false;
        const bool diagonal = (blocks.x == blocks.y);
        // Each ordered pair of a diagonal tile is met twice (from i and from j): half weight.
        const real pairShare = (diagonal ? (real) 0.5 : (real) 1);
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
                const real weightJ = weightY[jj];
                const real dFdrhoJ = dFdrhoY[jj];
                real dfij = 0, dfji = 0, phi = 0, dphi = 0;
                COMPUTE_PAIR
                const real dEdr = dFdrhoI*weightJ*dfij + dFdrhoJ*weightI*dfji + dphi;
                badValue = badValue || !REAL_IS_FINITE(dEdr) || !REAL_IS_FINITE(phi);
                energy += pairShare*phi;
                ACCUMULATE_ENERGY_DERIVS
                // Coincident atoms: no direction, no force (as the Reference kernel).
                const real scale = (r > 0 ? dEdr/r : (real) 0);
                const real3 f = make_real3(scale*d.x, scale*d.y, scale*d.z);
                forceI.x += f.x; forceI.y += f.y; forceI.z += f.z;
                if (!diagonal) {
                    forceY[jj].x -= f.x; forceY[jj].y -= f.y; forceY[jj].z -= f.z;
                }
#ifdef PER_PARTICLE_OUTPUT
                // Virial d (x) F_i = -scale d (x) d, half to each atom.
                const real w[6] = {d.x*d.x, d.y*d.y, d.z*d.z, d.x*d.y, d.x*d.z, d.y*d.z};
                for (int c = 0; c < 6; c++)
                    virialI[c] -= (real) 0.5*scale*w[c];
                pairEnergyI += (real) 0.5*phi;
                if (!diagonal) {
                    for (int c = 0; c < 6; c++)
                        virialY[6*jj+c] -= (real) 0.5*scale*w[c];
                    pairEnergyY[jj] += (real) 0.5*phi;
                }
#endif
            }
            if (!diagonal)
                SYNC_WARPS;
        }
        if (badValue)
            DENSITY_ATOMIC_MIN(&status[STATUS_BAD_PAIR], i);
        SYNC_THREADS;
        if (i < NUM_ATOMS) {
            ATOMIC_ADD(&forceBuffer[sortedToDevice[i]], DENSITY_TO_FIXED(forceI.x));
            ATOMIC_ADD(&forceBuffer[sortedToDevice[i]+PADDED_NUM_ATOMS], DENSITY_TO_FIXED(forceI.y));
            ATOMIC_ADD(&forceBuffer[sortedToDevice[i]+2*PADDED_NUM_ATOMS], DENSITY_TO_FIXED(forceI.z));
#ifdef PER_PARTICLE_OUTPUT
            for (int c = 0; c < 6; c++)
                ATOMIC_ADD(&virialFixed[6*i+c], DENSITY_TO_FIXED(virialI[c]));
            ATOMIC_ADD(&pairEnergyFixed[i], DENSITY_TO_FIXED(pairEnergyI));
#endif
        }
        if (!diagonal && jLoad < NUM_ATOMS) {
            ATOMIC_ADD(&forceBuffer[sortedToDevice[jLoad]], DENSITY_TO_FIXED(forceY[k].x));
            ATOMIC_ADD(&forceBuffer[sortedToDevice[jLoad]+PADDED_NUM_ATOMS], DENSITY_TO_FIXED(forceY[k].y));
            ATOMIC_ADD(&forceBuffer[sortedToDevice[jLoad]+2*PADDED_NUM_ATOMS], DENSITY_TO_FIXED(forceY[k].z));
#ifdef PER_PARTICLE_OUTPUT
            for (int c = 0; c < 6; c++)
                ATOMIC_ADD(&virialFixed[6*jLoad+c], DENSITY_TO_FIXED(virialY[6*k+c]));
            ATOMIC_ADD(&pairEnergyFixed[jLoad], DENSITY_TO_FIXED(pairEnergyY[k]));
#endif
        }
    }
    energyBuffer[GLOBAL_ID] += energy;
    SAVE_ENERGY_DERIVS
}
