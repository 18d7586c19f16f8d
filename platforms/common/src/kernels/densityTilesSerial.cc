/*
 * The two tile passes for devices that run a work group's threads one after another (OpenCL
 * on a CPU, e.g. PoCL): one thread per block x walks the tiles (x, y) of x's candidate block
 * pairs (blockPairs[blockPairStart[x] ...], y >= x, from the host) itself, each unordered
 * pair once, both halves at once: no barriers (which such a device pays for at every step of
 * the warp-style walk of densityPass.cc), and x's sums stay in private arrays until the last
 * of its tiles, so that each of its atoms costs one set of atomic adds per pass instead of
 * one per tile.  The same pair terms (densityPairs.cc) and fixed-point sums as those passes.
 *
 * Most atom pairs of an off-diagonal tile are beyond the cutoff (two blocks whose boxes
 * overlap at a corner).  With a cutoff, findTilePairsSerial lists each candidate tile's atom
 * pairs within cutoff + skin when the candidates are built (the evaluation that stores the
 * reference positions); until some atom has moved half the skin (findBlockBounds' check,
 * which rebuilds candidates and lists) every pair within the cutoff is on its tile's list,
 * so the walk computes distances for the listed pairs only: about (1 + skin/cutoff)^3 times
 * those inside the cutoff, with no per-row or per-column box tests.  Candidates whose boxes
 * are apart now (findBlockPairs' test) are skipped whole.  Without a cutoff there are no
 * lists: every pair of every tile.
 * For the generated per-pair code every pair is an off-diagonal one (both halves, full share).
 */

/* A listed pair: atom a of block x and atom b of block y as a*DENSITY_TILE+b (rows in order). */
#define DENSITY_PACK_PAIR(a, b) ((a)*DENSITY_TILE+(b))

#ifdef USE_CUTOFF
/* Whether an atom at offset d from a box's centre may be within reach of the box (widths
 * beyond half the box less the reach: always, as densityBoxesNear). */
DEVICE bool densityOffsetWithin(real4 d, real4 halfWidth, real4 boxSize, real reach) {
    const real dx = max((real) 0, fabs(d.x)-halfWidth.x);
    const real dy = max((real) 0, fabs(d.y)-halfWidth.y);
    const real dz = max((real) 0, fabs(d.z)-halfWidth.z);
    bool near = (dx*dx+dy*dy+dz*dz < reach*reach);
#ifdef USE_PERIODIC
    near = near || halfWidth.x > (real) 0.5*boxSize.x-reach || halfWidth.y > (real) 0.5*boxSize.y-reach ||
            halfWidth.z > (real) 0.5*boxSize.z-reach;
#endif
    return near;
}

/*
 * The squared distance of a pair at offset d (the walks' image, w: its square) at its nearest
 * image.  The wrapped offset is that image whenever the distance is at most half the box's
 * smallest width (the cutoff always is); the lists' reach (cutoff + skin) may be more, and
 * then a pair may be within it at a neighbouring image only: those are tried as well.
 */
DEVICE real densityListDistance2(real4 d, bool wrapExact, DENSITY_BOX_ARGS) {
    real best = d.w;
#ifdef USE_PERIODIC
    if (!wrapExact)
        for (int ia = -1; ia <= 1; ia++)
            for (int ib = -1; ib <= 1; ib++)
                for (int ic = -1; ic <= 1; ic++) {
                    const real ex = d.x+ia*boxVecX.x+ib*boxVecY.x+ic*boxVecZ.x;
                    const real ey = d.y+ib*boxVecY.y+ic*boxVecZ.y;
                    const real ez = d.z+ic*boxVecZ.z;
                    best = min(best, ex*ex+ey*ey+ez*ez);
                }
#endif
    return best;
}

/*
 * When the candidates are new (the host runs it on the evaluation that stores the reference
 * positions, after findBlockBounds): for each candidate tile of block x, the pairs (a, b),
 * a < b on the diagonal tile, whose minimum-image distance (densityListDistance2) is below
 * DENSITY_LIST_REACH (cutoff + skin), into tilePairs[tilePairRange[tile].x ...] (.y of them).  Rows and columns
 * far from the other block's box are skipped first; the offsets are those of the walks
 * (densityTileOffset: one image shift for the tile where the blocks are narrow enough for
 * the reach).  Each tile reserves its part of tilePairs with one atomic add
 * (STATUS_TILE_PAIRS counts them all); one that does not fit in maxTilePairs sets
 * STATUS_LIST_OVERFLOW, and the host enlarges the array and evaluates again (every pass
 * skips an evaluation with the flag set).
 */
KERNEL void findTilePairsSerial(GLOBAL const real4* RESTRICT posq, GLOBAL const int2* RESTRICT blockPairs,
        GLOBAL const int* RESTRICT blockPairStart, GLOBAL const real4* RESTRICT blockCenter,
        GLOBAL const real4* RESTRICT blockHalfWidth, GLOBAL int2* RESTRICT tilePairRange, GLOBAL int* RESTRICT tilePairs,
        GLOBAL int* RESTRICT status, int maxTilePairs, DENSITY_BOX_ARGS) {
    const real reach = (real) DENSITY_LIST_REACH;
#ifdef USE_PERIODIC
    const bool wrapExact = (reach <= (real) 0.5*min(boxSize.x, min(boxSize.y, boxSize.z)));
#else
    const bool wrapExact = true;
#endif
    for (int x = GLOBAL_ID; x < NUM_BLOCKS; x += GLOBAL_SIZE) {
        for (int tile = blockPairStart[x]; tile < blockPairStart[x+1]; tile++) {
            const int2 blocks = blockPairs[tile];
            const bool sameBlock = (blocks.x == blocks.y);
            const real4 shift = densityTileShiftWithin(blocks, blockCenter, blockHalfWidth, reach, DENSITY_BOX_NAMES);
            const real4 centerX = blockCenter[blocks.x], widthX = blockHalfWidth[blocks.x];
            const real4 centerY = blockCenter[blocks.y], widthY = blockHalfWidth[blocks.y];
            int columns[DENSITY_TILE];
            int numColumns = 0;
            for (int b = 0; b < DENSITY_TILE && blocks.y*DENSITY_TILE+b < NUM_ATOMS; b++)
                if (sameBlock || densityOffsetWithin(densityTileOffset(centerX, posq[blocks.y*DENSITY_TILE+b], shift, DENSITY_BOX_NAMES),
                                                     widthX, boxSize, reach))
                    columns[numColumns++] = b;
            int found[DENSITY_TILE*DENSITY_TILE];
            int count = 0;
            for (int a = 0; a < DENSITY_TILE && numColumns > 0 && x*DENSITY_TILE+a < NUM_ATOMS; a++) {
                const real4 posI = posq[x*DENSITY_TILE+a];
                if (!sameBlock && !densityOffsetWithin(densityTileOffset(posI, centerY, shift, DENSITY_BOX_NAMES), widthY, boxSize, reach))
                    continue;
                for (int c = 0; c < numColumns; c++) {
                    const int b = columns[c];
                    if (sameBlock && b <= a)
                        continue;
                    const real4 d = densityTileOffset(posI, posq[blocks.y*DENSITY_TILE+b], shift, DENSITY_BOX_NAMES);
                    if (densityListDistance2(d, wrapExact, DENSITY_BOX_NAMES) < reach*reach)
                        found[count++] = DENSITY_PACK_PAIR(a, b);
                }
            }
            const int start = (count > 0 ? ATOMIC_ADD(&status[STATUS_TILE_PAIRS], count) : 0);
            if (start+count > maxTilePairs) {
                status[STATUS_LIST_OVERFLOW] = 1;
                continue;
            }
            for (int e = 0; e < count; e++)
                tilePairs[start+e] = found[e];
            tilePairRange[tile] = make_int2(start, count);
        }
    }
}
#endif

/* The pairs a tile's walk goes through: its list with a cutoff, every pair without one. */
DEVICE int2 densityTileWalk(int tile, GLOBAL const int2* RESTRICT tilePairRange) {
#ifdef USE_CUTOFF
    return tilePairRange[tile];
#else
    return make_int2(0, DENSITY_TILE*DENSITY_TILE);
#endif
}

/* Pair e of a tile's walk as (a, b); without a cutoff (-1, -1) for pairs that do not exist
 * (past the last atom, or b <= a on the diagonal tile). */
DEVICE int2 densityTilePair(int e, int2 blocks, GLOBAL const int* RESTRICT tilePairs) {
#ifdef USE_CUTOFF
    const int packed = tilePairs[e];
#else
    const int packed = e;
#endif
    const int a = packed/DENSITY_TILE, b = packed-a*DENSITY_TILE;
#ifndef USE_CUTOFF
    if (blocks.x*DENSITY_TILE+a >= NUM_ATOMS || blocks.y*DENSITY_TILE+b >= NUM_ATOMS || (blocks.x == blocks.y && b <= a))
        return make_int2(-1, -1);
#endif
    return make_int2(a, b);
}

/* Reports a non-finite coordinate of block x's atoms (every distance test fails silently on one). */
DEVICE void densityCheckBlockPositions(int x, GLOBAL const real4* RESTRICT posq, GLOBAL int* RESTRICT status) {
    for (int k = 0; k < DENSITY_TILE && x*DENSITY_TILE+k < NUM_ATOMS; k++) {
        const real4 p = posq[x*DENSITY_TILE+k];
        if (!(REAL_IS_FINITE(p.x) && REAL_IS_FINITE(p.y) && REAL_IS_FINITE(p.z)))
            DENSITY_ATOMIC_MIN(&status[STATUS_BAD_POSITION], x*DENSITY_TILE+k);
    }
}

/* Pass 1: rho_i += m_j f_{t_i t_j}(r_ij) and rho_j += m_i f_{t_j t_i}(r_ij), into rhoFixed. */
KERNEL void computeDensitiesSerial(DENSITY_PASS_ARGS) {
    if (DENSITY_SKIP_EVALUATION(status, maxBlockPairs))
        return;
    for (int x = GLOBAL_ID; x < NUM_BLOCKS; x += GLOBAL_SIZE) {
        densityCheckBlockPositions(x, posq, status);
        // Index 0..31: block x's atoms (until its last tile); 32..63: the current tile's y
        // atoms, zero between tiles.
        real rho[2*DENSITY_TILE];
        for (int k = 0; k < 2*DENSITY_TILE; k++)
            rho[k] = 0;
        int badAtom = STATUS_NONE;
        for (int tile = blockPairStart[x]; tile < blockPairStart[x+1]; tile++) {
            const int2 blocks = blockPairs[tile];
            if (!densityBlockPairNear(blocks, blockCenter, blockHalfWidth, DENSITY_BOX_NAMES))
                continue;
            const bool sameBlock = (blocks.x == blocks.y);
            // On the diagonal tile the y atoms are x's own: their sums go straight there.
            const int ySlot = (sameBlock ? 0 : DENSITY_TILE);
            const real4 shift = densityTileShiftWithin(blocks, blockCenter, blockHalfWidth, DENSITY_WALK_REACH, DENSITY_BOX_NAMES);
            const int2 walk = densityTileWalk(tile, tilePairRange);
            unsigned int touched = 0;  // the y atoms with a sum to add
            // The pairs come row by row: the row's atom and its sum in registers until the row ends.
            int row = -1;
            real4 posI = make_real4(0, 0, 0, 0);
            real weightI = 0, rhoI = 0;
            int typeI = 0;
            for (int e = walk.x; e < walk.x+walk.y; e++) {
                const int2 ab = densityTilePair(e, blocks, tilePairs);
                if (ab.x < 0)
                    continue;
                if (ab.x != row) {
                    if (row >= 0)
                        rho[row] += rhoI;
                    row = ab.x;
                    rhoI = 0;
                    posI = posq[x*DENSITY_TILE+row];
                    weightI = particleWeight[x*DENSITY_TILE+row];
                    typeI = particleType[x*DENSITY_TILE+row];
                }
                const int j = blocks.y*DENSITY_TILE+ab.y;
                const real4 d = densityTileOffset(posI, posq[j], shift, DENSITY_BOX_NAMES);
                if (!DENSITY_IN_RANGE(d.w))
                    continue;
                const real2 f = densityPairDensity(sqrt(d.w), typeI, particleType[j], globals, status PARAMETER_NAMES);
                rhoI += particleWeight[j]*f.x;
                rho[ySlot+ab.y] += weightI*f.y;
                touched |= 1u << ab.y;
                if (!REAL_IS_FINITE(f.x) || !REAL_IS_FINITE(f.y))
                    badAtom = min(badAtom, x*DENSITY_TILE+row);
            }
            if (row >= 0)
                rho[row] += rhoI;
            for (int b = 0; b < DENSITY_TILE && !sameBlock; b++)
                if ((touched >> b) & 1) {
                    const int slot = DENSITY_TILE+b;
                    if (!DENSITY_RHO_IN_RANGE(rho[slot]))
                        badAtom = min(badAtom, blocks.y*DENSITY_TILE+b);
                    ATOMIC_ADD(&rhoFixed[blocks.y*DENSITY_TILE+b], DENSITY_RHO_TO_FIXED(rho[slot]));
                    rho[slot] = 0;
                }
        }
        for (int k = 0; k < DENSITY_TILE && x*DENSITY_TILE+k < NUM_ATOMS; k++) {
            if (!DENSITY_RHO_IN_RANGE(rho[k]))
                badAtom = min(badAtom, x*DENSITY_TILE+k);
            if (rho[k] != 0)
                ATOMIC_ADD(&rhoFixed[x*DENSITY_TILE+k], DENSITY_RHO_TO_FIXED(rho[k]));
        }
        if (badAtom != STATUS_NONE)
            DENSITY_ATOMIC_MIN(&status[STATUS_BAD_DENSITY], badAtom);
    }
}

/* Pass 2: the pair forces (dE/dr_ij from densityPairForce) on both atoms, phi into the energy
 * buffer; with PER_PARTICLE_OUTPUT half of each pair's virial and phi to each atom. */
KERNEL void computeForcesSerial(FORCE_PASS_ARGS) {
    if (DENSITY_SKIP_EVALUATION(status, maxBlockPairs))
        return;
    mixed energy = 0;
    INIT_ENERGY_DERIVS
    for (int x = GLOBAL_ID; x < NUM_BLOCKS; x += GLOBAL_SIZE) {
        // Index 0..31: block x's atoms (until its last tile); 32..63: the current tile's y
        // atoms, zero between tiles.
        real3 force[2*DENSITY_TILE], virialDiagonal[2*DENSITY_TILE], virialOffDiagonal[2*DENSITY_TILE];
        real pairEnergy[2*DENSITY_TILE];
        for (int k = 0; k < 2*DENSITY_TILE; k++) {
            force[k] = virialDiagonal[k] = virialOffDiagonal[k] = make_real3(0, 0, 0);
            pairEnergy[k] = 0;
        }
        int badAtom = STATUS_NONE;
        for (int tile = blockPairStart[x]; tile < blockPairStart[x+1]; tile++) {
            const int2 blocks = blockPairs[tile];
            if (!densityBlockPairNear(blocks, blockCenter, blockHalfWidth, DENSITY_BOX_NAMES))
                continue;
            const bool sameBlock = (blocks.x == blocks.y);
            const int ySlot = (sameBlock ? 0 : DENSITY_TILE);
            const real4 shift = densityTileShiftWithin(blocks, blockCenter, blockHalfWidth, DENSITY_WALK_REACH, DENSITY_BOX_NAMES);
            const int2 walk = densityTileWalk(tile, tilePairRange);
            unsigned int touched = 0;
            // The pairs come row by row: the row's atom and its force in registers until the row ends.
            int row = -1;
            real4 posI = make_real4(0, 0, 0, 0);
            real weightI = 0, dFdrhoI = 0;
            int typeI = 0;
            real3 forceI = make_real3(0, 0, 0);
            for (int e = walk.x; e < walk.x+walk.y; e++) {
                const int2 ab = densityTilePair(e, blocks, tilePairs);
                if (ab.x < 0)
                    continue;
                if (ab.x != row) {
                    if (row >= 0)
                        force[row] += forceI;
                    row = ab.x;
                    forceI = make_real3(0, 0, 0);
                    posI = posq[x*DENSITY_TILE+row];
                    weightI = particleWeight[x*DENSITY_TILE+row];
                    typeI = particleType[x*DENSITY_TILE+row];
                    dFdrhoI = dFdrho[x*DENSITY_TILE+row];
                }
                const int j = blocks.y*DENSITY_TILE+ab.y;
                const int slot = ySlot+ab.y;
                const real4 d = densityTileOffset(posI, posq[j], shift, DENSITY_BOX_NAMES);
                if (!DENSITY_IN_RANGE(d.w))
                    continue;
                const real r = sqrt(d.w);
                const real2 term = densityPairForce(r, typeI, particleType[j], weightI, particleWeight[j], dFdrhoI, dFdrho[j], false, 1,
                                                    globals, status, energyDerivs PARAMETER_NAMES);
                if (!REAL_IS_FINITE(term.x) || !REAL_IS_FINITE(term.y))
                    badAtom = min(badAtom, x*DENSITY_TILE+row);
                energy += term.y;
                const real scale = (r > 0 ? term.x/r : (real) 0);
                const real3 f = make_real3(scale*d.x, scale*d.y, scale*d.z);
                forceI += f;
                force[slot] -= f;
                touched |= 1u << ab.y;
#ifdef PER_PARTICLE_OUTPUT
                const real3 diagonalPart = densityHalfVirialDiagonal(scale, d), offDiagonalPart = densityHalfVirialOffDiagonal(scale, d);
                virialDiagonal[ab.x] += diagonalPart;
                virialOffDiagonal[ab.x] += offDiagonalPart;
                virialDiagonal[slot] += diagonalPart;
                virialOffDiagonal[slot] += offDiagonalPart;
                pairEnergy[ab.x] += (real) 0.5*term.y;
                pairEnergy[slot] += (real) 0.5*term.y;
#endif
            }
            if (row >= 0)
                force[row] += forceI;
            for (int b = 0; b < DENSITY_TILE && !sameBlock; b++)
                if ((touched >> b) & 1) {
                    const int slot = DENSITY_TILE+b;
                    densityAddAtomResults(blocks.y*DENSITY_TILE+b, force[slot], virialDiagonal[slot], virialOffDiagonal[slot],
                                          pairEnergy[slot], forceBuffer, sortedToDevice, virialFixed, pairEnergyFixed);
                    force[slot] = virialDiagonal[slot] = virialOffDiagonal[slot] = make_real3(0, 0, 0);
                    pairEnergy[slot] = 0;
                }
        }
        for (int k = 0; k < DENSITY_TILE && x*DENSITY_TILE+k < NUM_ATOMS; k++)
            densityAddAtomResults(x*DENSITY_TILE+k, force[k], virialDiagonal[k], virialOffDiagonal[k], pairEnergy[k], forceBuffer,
                                  sortedToDevice, virialFixed, pairEnergyFixed);
        if (badAtom != STATUS_NONE)
            DENSITY_ATOMIC_MIN(&status[STATUS_BAD_PAIR], badAtom);
    }
    energyBuffer[GLOBAL_ID] += energy;
    SAVE_ENERGY_DERIVS
}
