/*
 * What one atom pair contributes, shared by both tile walks (densityPass.cc for GPUs,
 * densityTilesSerial.cc for CPU devices): the walks decide which pairs meet, these say what
 * each meeting adds.  COMPUTE_DENSITY, COMPUTE_PAIR and ACCUMULATE_PAIR_DERIVS are the
 * model's generated code (CommonCalcCustomDensityForceKernel::generateSource).
 */

/* The arguments of the tile passes, the same for both walks (the host gives the warp walk
 * findBlockPairs' tiles as blockPairs, the serial walk the candidates grouped by first block,
 * blockPairStart, and their pair lists, tilePairRange and tilePairs; each walk ignores what it
 * does not use). */
#define DENSITY_TILE_ARGS GLOBAL const real4* RESTRICT posq, GLOBAL const int* RESTRICT particleType, \
        GLOBAL const real* RESTRICT particleWeight, GLOBAL const int2* RESTRICT blockPairs, GLOBAL const int* RESTRICT blockPairStart, \
        GLOBAL const real4* RESTRICT blockCenter, GLOBAL const real4* RESTRICT blockHalfWidth, \
        GLOBAL const int2* RESTRICT tilePairRange, GLOBAL const int* RESTRICT tilePairs, \
        GLOBAL int* RESTRICT status, int maxBlockPairs
#define DENSITY_PASS_ARGS DENSITY_TILE_ARGS, GLOBAL mm_ulong* RESTRICT rhoFixed, GLOBAL const real* RESTRICT globals, \
        DENSITY_BOX_ARGS PARAMETER_ARGS
#define FORCE_PASS_ARGS DENSITY_TILE_ARGS, GLOBAL const real* RESTRICT dFdrho, GLOBAL mm_ulong* RESTRICT forceBuffer, \
        GLOBAL const int* RESTRICT sortedToDevice, GLOBAL mixed* RESTRICT energyBuffer, GLOBAL mm_ulong* RESTRICT virialFixed, \
        GLOBAL mm_ulong* RESTRICT pairEnergyFixed, GLOBAL const real* RESTRICT globals, DENSITY_BOX_ARGS ENERGY_DERIV_ARGS PARAMETER_ARGS

/* The minimum-image offset r_j - r_i (x, y, z) and its square (w). */
DEVICE real4 densityPairOffset(real4 posI, real4 posJ, DENSITY_BOX_ARGS) {
    real3 d = make_real3(posJ.x-posI.x, posJ.y-posI.y, posJ.z-posI.z);
    DENSITY_WRAP(d)
    return make_real4(d.x, d.y, d.z, d.x*d.x+d.y*d.y+d.z*d.z);
}

/* The image shift of a tile (x, y), xyz, and whether it holds for every pair of the tile
 * within reach (w = 1): the wrapped offset of the two boxes' centres less the plain one.  For
 * two blocks narrow enough for the reach (see densityBoxesNear) the only image at which any
 * of their atoms can be within it is this one, so r_j + shift - r_i is the minimum image of
 * every such pair (findBlockBounds stores each block's atoms at one image); wider blocks wrap
 * pair by pair.  The walks' reach is the cutoff, the pair lists' cutoff + skin.
 * Without periodic boundaries: no shift, always. */
DEVICE real4 densityTileShiftWithin(int2 blocks, GLOBAL const real4* RESTRICT blockCenter, GLOBAL const real4* RESTRICT blockHalfWidth,
        real reach, DENSITY_BOX_ARGS) {
#ifdef USE_PERIODIC
    const real4 centerX = blockCenter[blocks.x], centerY = blockCenter[blocks.y];
    const real4 widthX = blockHalfWidth[blocks.x], widthY = blockHalfWidth[blocks.y];
    const real3 plain = make_real3(centerY.x-centerX.x, centerY.y-centerX.y, centerY.z-centerX.z);
    real3 d = plain;
    DENSITY_WRAP(d)
    const bool narrow = !(widthX.x+widthY.x > (real) 0.5*boxSize.x-reach || widthX.y+widthY.y > (real) 0.5*boxSize.y-reach ||
                          widthX.z+widthY.z > (real) 0.5*boxSize.z-reach);
    return make_real4(d.x-plain.x, d.y-plain.y, d.z-plain.z, narrow ? 1 : 0);
#else
    return make_real4(0, 0, 0, 1);
#endif
}

/* The cutoff where there is one (the walks' reach). */
#ifdef USE_CUTOFF
#define DENSITY_WALK_REACH ((real) CUTOFF)
#else
#define DENSITY_WALK_REACH ((real) 0)
#endif

/* r_j - r_i in a tile with that shift (xyz) and its square (w). */
DEVICE real4 densityTileOffset(real4 posI, real4 posJ, real4 shift, DENSITY_BOX_ARGS) {
    real3 d = make_real3(posJ.x+shift.x-posI.x, posJ.y+shift.y-posI.y, posJ.z+shift.z-posI.z);
#ifdef USE_PERIODIC
    if (shift.w == 0)
        DENSITY_WRAP(d)
#endif
    return make_real4(d.x, d.y, d.z, d.x*d.x+d.y*d.y+d.z*d.z);
}

/* Whether a pair at squared distance r2 interacts. */
#ifdef USE_CUTOFF
#define DENSITY_IN_RANGE(r2) ((r2) < CUTOFF_SQUARED)
#else
#define DENSITY_IN_RANGE(r2) true
#endif

/* Pass 1: (f_{ti tj}(r), f_{tj ti}(r)), what j adds to rho_i per unit m_j and i to rho_j per
 * unit m_i. */
DEVICE real2 densityPairDensity(real r, int typeI, int typeJ, GLOBAL const real* RESTRICT globals,
        GLOBAL int* RESTRICT status PARAMETER_ARGS) {
    real fij = 0, fji = 0;
    COMPUTE_DENSITY
    return make_real2(fij, fji);
}

/* Pass 2: (dE/dr, phi) of the pair, dE/dr = F'(rho_i) m_j f'_ij + F'(rho_j) m_i f'_ji + phi';
 * the energy-parameter derivatives go into energyDerivs (pairShare of phi's; none of the
 * f_ji part on a diagonal tile, whose walk meets each ordered pair from its own i). */
DEVICE real2 densityPairForce(real r, int typeI, int typeJ, real weightI, real weightJ, real dFdrhoI, real dFdrhoJ,
        bool diagonal, real pairShare, GLOBAL const real* RESTRICT globals, GLOBAL int* RESTRICT status,
        mixed* energyDerivs PARAMETER_ARGS) {
    real dfij = 0, dfji = 0, phi = 0, dphi = 0;
    COMPUTE_PAIR
    ACCUMULATE_PAIR_DERIVS
    return make_real2(dFdrhoI*weightJ*dfij + dFdrhoJ*weightI*dfji + dphi, phi);
}

/* Half of a pair's virial d (x) F_i = -(dE/dr / r) d (x) d: the diagonal (xx, yy, zz) and the
 * off-diagonal part (xy, xz, yz), as each atom of the pair gets it. */
DEVICE real3 densityHalfVirialDiagonal(real scale, real4 d) {
    return make_real3((real) -0.5*scale*d.x*d.x, (real) -0.5*scale*d.y*d.y, (real) -0.5*scale*d.z*d.z);
}
DEVICE real3 densityHalfVirialOffDiagonal(real scale, real4 d) {
    return make_real3((real) -0.5*scale*d.x*d.y, (real) -0.5*scale*d.x*d.z, (real) -0.5*scale*d.y*d.z);
}

/* One atom's share of a tile's results into the fixed-point sums: its force into OpenMM's
 * force buffer (x, y, z planes of PADDED_NUM_ATOMS, at the context's index of our sorted
 * atom), with PER_PARTICLE_OUTPUT its virial and pair energy too. */
DEVICE void densityAddAtomResults(int i, real3 force, real3 virialDiagonal, real3 virialOffDiagonal, real pairEnergy,
        GLOBAL mm_ulong* RESTRICT forceBuffer, GLOBAL const int* RESTRICT sortedToDevice,
        GLOBAL mm_ulong* RESTRICT virialFixed, GLOBAL mm_ulong* RESTRICT pairEnergyFixed) {
    const int index = sortedToDevice[i];
    ATOMIC_ADD(&forceBuffer[index], DENSITY_TO_FIXED(force.x));
    ATOMIC_ADD(&forceBuffer[index+PADDED_NUM_ATOMS], DENSITY_TO_FIXED(force.y));
    ATOMIC_ADD(&forceBuffer[index+2*PADDED_NUM_ATOMS], DENSITY_TO_FIXED(force.z));
#ifdef PER_PARTICLE_OUTPUT
    ATOMIC_ADD(&virialFixed[6*i], DENSITY_TO_FIXED(virialDiagonal.x));
    ATOMIC_ADD(&virialFixed[6*i+1], DENSITY_TO_FIXED(virialDiagonal.y));
    ATOMIC_ADD(&virialFixed[6*i+2], DENSITY_TO_FIXED(virialDiagonal.z));
    ATOMIC_ADD(&virialFixed[6*i+3], DENSITY_TO_FIXED(virialOffDiagonal.x));
    ATOMIC_ADD(&virialFixed[6*i+4], DENSITY_TO_FIXED(virialOffDiagonal.y));
    ATOMIC_ADD(&virialFixed[6*i+5], DENSITY_TO_FIXED(virialOffDiagonal.z));
    ATOMIC_ADD(&pairEnergyFixed[i], DENSITY_TO_FIXED(pairEnergy));
#endif
}
