/*
 * Between the passes, one thread per atom: rho_i from its fixed-point sum (plus the self
 * term m_i f_{tt}(0) where the force includes it), then F_t(rho_i, m_i) and F'_t(rho_i).
 * This runs in the context's "mixed" type (double in mixed and double precision): F is
 * often a large number minus a large number (EAM), and there are only N of these.
 * A non-finite rho, F or F' records the smallest such atom index for the host to report.
 */
KERNEL void computeEmbedding(GLOBAL const int* RESTRICT particleType, GLOBAL const real* RESTRICT particleWeight,
        GLOBAL const mm_ulong* RESTRICT rhoFixed, GLOBAL mixed* RESTRICT rhoOut, GLOBAL real* RESTRICT dFdrhoOut,
        GLOBAL int* RESTRICT status, int maxBlockPairs, GLOBAL mixed* RESTRICT energyBuffer,
        GLOBAL mixed* RESTRICT energyOut, GLOBAL const real* RESTRICT globals
        ENERGY_DERIV_ARGS PARAMETER_ARGS) {
    if (DENSITY_SKIP_EVALUATION(status, maxBlockPairs))
        return;
    mixed energy = 0;
    INIT_ENERGY_DERIVS
    for (int i = GLOBAL_ID; i < NUM_ATOMS; i += GLOBAL_SIZE) {
        const int typeI = particleType[i];
        const mixed m = particleWeight[i];
        mixed rho = DENSITY_RHO_FROM_FIXED(rhoFixed[i]);
        mixed selfDensity = 0;
#ifdef INCLUDE_SELF
        COMPUTE_SELF_DENSITY
        rho += m*selfDensity;
#endif
        mixed F = 0, dFdrho = 0;
        COMPUTE_EMBEDDING
        if (!MIXED_IS_FINITE(rho) || !DENSITY_RHO_IN_RANGE(rho))
            DENSITY_ATOMIC_MIN(&status[STATUS_BAD_DENSITY], i);
        else if (!MIXED_IS_FINITE(F) || !MIXED_IS_FINITE(dFdrho))
            DENSITY_ATOMIC_MIN(&status[STATUS_BAD_EMBEDDING], i);
        rhoOut[i] = rho;
        dFdrhoOut[i] = (real) dFdrho;
#ifdef PER_PARTICLE_ENERGY
        energyOut[i] = F;
#endif
        energy += F;
        ACCUMULATE_EMBEDDING_DERIVS
    }
    energyBuffer[GLOBAL_ID] += energy;
    SAVE_ENERGY_DERIVS
}
