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
 * overlap at a corner): the walk skips candidates whose boxes are apart now (findBlockPairs'
 * test), keeps the columns (atoms of block y) that may be within the cutoff of block x's box,
 * and skips each row (atom of block x) that is not within the cutoff of block y's box, so
 * that it computes distances for the pairs near both boxes only.
 * For the generated per-pair code every pair is an off-diagonal one (both halves, full share).
 */

/* Whether an atom at offset d (tile image) from a box's centre may be within the cutoff of the box. */
DEVICE bool densityOffsetNearBox(real4 d, real4 halfWidth, real4 boxSize) {
    return densityBoxesNear(make_real3(d.x, d.y, d.z), make_real3(halfWidth.x, halfWidth.y, halfWidth.z), boxSize);
}

/* A tile's start, both passes: its image shift (densityTileShift) and the atoms of block y
 * that may be within the cutoff of block x's box (every atom on a diagonal tile), in
 * increasing order: the columns worth walking.  Returns their number: 0 for a candidate
 * whose boxes are apart now (findBlockPairs' test). */
DEVICE int densityTileColumns(GLOBAL const real4* RESTRICT posq, int2 blocks, GLOBAL const real4* RESTRICT blockCenter,
        GLOBAL const real4* RESTRICT blockHalfWidth, real4* tileShift, int* columns, DENSITY_BOX_ARGS) {
    if (!densityBlockPairNear(blocks, blockCenter, blockHalfWidth, DENSITY_BOX_NAMES))
        return 0;
    const real4 shift = densityTileShift(blocks, blockCenter, blockHalfWidth, DENSITY_BOX_NAMES);
    *tileShift = shift;
    const real4 center = blockCenter[blocks.x], width = blockHalfWidth[blocks.x];
    int count = 0;
    for (int jj = 0; jj < DENSITY_TILE && blocks.y*DENSITY_TILE+jj < NUM_ATOMS; jj++)
        if (blocks.x == blocks.y ||
                densityOffsetNearBox(densityTileOffset(center, posq[blocks.y*DENSITY_TILE+jj], shift, DENSITY_BOX_NAMES), width, boxSize))
            columns[count++] = jj;
    return count;
}

/* Whether row i of a tile is worth walking: on a diagonal tile always (it also reports a
 * non-finite position there); otherwise if it may be within the cutoff of block y's box. */
DEVICE bool densityTileRow(int i, real4 posI, int2 blocks, real4 shift, GLOBAL const real4* RESTRICT blockCenter,
        GLOBAL const real4* RESTRICT blockHalfWidth, GLOBAL int* RESTRICT status, DENSITY_BOX_ARGS) {
    if (blocks.x != blocks.y)
        return densityOffsetNearBox(densityTileOffset(posI, blockCenter[blocks.y], shift, DENSITY_BOX_NAMES), blockHalfWidth[blocks.y],
                                    boxSize);
    if (!(REAL_IS_FINITE(posI.x) && REAL_IS_FINITE(posI.y) && REAL_IS_FINITE(posI.z)))
        DENSITY_ATOMIC_MIN(&status[STATUS_BAD_POSITION], i);
    return true;
}

/* Pass 1: rho_i += m_j f_{t_i t_j}(r_ij) and rho_j += m_i f_{t_j t_i}(r_ij), into rhoFixed. */
KERNEL void computeDensitiesSerial(DENSITY_PASS_ARGS) {
    if (DENSITY_SKIP_EVALUATION(status, maxBlockPairs))
        return;
    for (int x = GLOBAL_ID; x < NUM_BLOCKS; x += GLOBAL_SIZE) {
        real rhoX[DENSITY_TILE];
        for (int k = 0; k < DENSITY_TILE; k++)
            rhoX[k] = 0;
        int badAtom = STATUS_NONE;
        for (int tile = blockPairStart[x]; tile < blockPairStart[x+1]; tile++) {
            const int2 blocks = blockPairs[tile];
            const bool sameBlock = (blocks.x == blocks.y);
            real4 shift;
            int columns[DENSITY_TILE];
            const int numColumns = densityTileColumns(posq, blocks, blockCenter, blockHalfWidth, &shift, columns, DENSITY_BOX_NAMES);
            real rhoY[DENSITY_TILE];
            for (int c = 0; c < numColumns; c++)
                rhoY[columns[c]] = 0;
            for (int k = 0; k < DENSITY_TILE && numColumns > 0 && x*DENSITY_TILE+k < NUM_ATOMS; k++) {
                const int i = x*DENSITY_TILE+k;
                const real4 posI = posq[i];
                if (!densityTileRow(i, posI, blocks, shift, blockCenter, blockHalfWidth, status, DENSITY_BOX_NAMES))
                    continue;
                const real weightI = particleWeight[i];
                const int typeI = particleType[i];
                real rhoI = 0;
                for (int c = (sameBlock ? k+1 : 0); c < numColumns; c++) {
                    const int j = blocks.y*DENSITY_TILE+columns[c];
                    const real4 d = densityTileOffset(posI, posq[j], shift, DENSITY_BOX_NAMES);
                    if (!DENSITY_IN_RANGE(d.w))
                        continue;
                    const real2 f = densityPairDensity(sqrt(d.w), typeI, particleType[j], globals, status PARAMETER_NAMES);
                    rhoI += particleWeight[j]*f.x;
                    rhoY[columns[c]] += weightI*f.y;
                    if (!REAL_IS_FINITE(f.x) || !REAL_IS_FINITE(f.y))
                        badAtom = min(badAtom, i);
                }
                rhoX[k] += rhoI;
            }
            // Block y's sums: its own atomic adds, or x's private sums on the diagonal tile.
            for (int c = 0; c < numColumns; c++) {
                const int jj = columns[c];
                if (sameBlock)
                    rhoX[jj] += rhoY[jj];
                else {
                    if (!DENSITY_RHO_IN_RANGE(rhoY[jj]))
                        badAtom = min(badAtom, blocks.y*DENSITY_TILE+jj);
                    if (rhoY[jj] != 0)
                        ATOMIC_ADD(&rhoFixed[blocks.y*DENSITY_TILE+jj], DENSITY_RHO_TO_FIXED(rhoY[jj]));
                }
            }
        }
        for (int k = 0; k < DENSITY_TILE && x*DENSITY_TILE+k < NUM_ATOMS; k++) {
            if (!DENSITY_RHO_IN_RANGE(rhoX[k]))
                badAtom = min(badAtom, x*DENSITY_TILE+k);
            if (rhoX[k] != 0)
                ATOMIC_ADD(&rhoFixed[x*DENSITY_TILE+k], DENSITY_RHO_TO_FIXED(rhoX[k]));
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
        // Index 0..31: block x's atoms (until its last tile); 32..63: the current tile's y atoms.
        real3 force[2*DENSITY_TILE], virialDiagonal[2*DENSITY_TILE], virialOffDiagonal[2*DENSITY_TILE];
        real pairEnergy[2*DENSITY_TILE];
        for (int k = 0; k < DENSITY_TILE; k++) {
            force[k] = virialDiagonal[k] = virialOffDiagonal[k] = make_real3(0, 0, 0);
            pairEnergy[k] = 0;
        }
        int badAtom = STATUS_NONE;
        for (int tile = blockPairStart[x]; tile < blockPairStart[x+1]; tile++) {
            const int2 blocks = blockPairs[tile];
            const bool sameBlock = (blocks.x == blocks.y);
            real4 shift;
            // On the diagonal tile the y atoms are x's own: their sums go straight there.
            const int ySlot = (sameBlock ? 0 : DENSITY_TILE);
            int columns[DENSITY_TILE];
            const int numColumns = densityTileColumns(posq, blocks, blockCenter, blockHalfWidth, &shift, columns, DENSITY_BOX_NAMES);
            for (int c = 0; c < numColumns && !sameBlock; c++) {
                const int slot = DENSITY_TILE+columns[c];
                force[slot] = virialDiagonal[slot] = virialOffDiagonal[slot] = make_real3(0, 0, 0);
                pairEnergy[slot] = 0;
            }
            for (int k = 0; k < DENSITY_TILE && numColumns > 0 && x*DENSITY_TILE+k < NUM_ATOMS; k++) {
                const int i = x*DENSITY_TILE+k;
                const real4 posI = posq[i];
                if (!densityTileRow(i, posI, blocks, shift, blockCenter, blockHalfWidth, status, DENSITY_BOX_NAMES))
                    continue;
                const real weightI = particleWeight[i];
                const int typeI = particleType[i];
                const real dFdrhoI = dFdrho[i];
                for (int c = (sameBlock ? k+1 : 0); c < numColumns; c++) {
                    const int slot = ySlot+columns[c];
                    const int j = blocks.y*DENSITY_TILE+columns[c];
                    const real4 d = densityTileOffset(posI, posq[j], shift, DENSITY_BOX_NAMES);
                    if (!DENSITY_IN_RANGE(d.w))
                        continue;
                    const real r = sqrt(d.w);
                    const real2 term = densityPairForce(r, typeI, particleType[j], weightI, particleWeight[j], dFdrhoI, dFdrho[j],
                                                        false, 1, globals, status, energyDerivs PARAMETER_NAMES);
                    if (!REAL_IS_FINITE(term.x) || !REAL_IS_FINITE(term.y))
                        badAtom = min(badAtom, i);
                    energy += term.y;
                    const real scale = (r > 0 ? term.x/r : (real) 0);
                    const real3 f = make_real3(scale*d.x, scale*d.y, scale*d.z);
                    force[k] += f;
                    force[slot] -= f;
#ifdef PER_PARTICLE_OUTPUT
                    const real3 diagonalPart = densityHalfVirialDiagonal(scale, d), offDiagonalPart = densityHalfVirialOffDiagonal(scale, d);
                    virialDiagonal[k] += diagonalPart;
                    virialOffDiagonal[k] += offDiagonalPart;
                    virialDiagonal[slot] += diagonalPart;
                    virialOffDiagonal[slot] += offDiagonalPart;
                    pairEnergy[k] += (real) 0.5*term.y;
                    pairEnergy[slot] += (real) 0.5*term.y;
#endif
                }
            }
            for (int c = 0; c < numColumns && !sameBlock; c++) {
                const int slot = DENSITY_TILE+columns[c];
                densityAddAtomResults(blocks.y*DENSITY_TILE+columns[c], force[slot], virialDiagonal[slot], virialOffDiagonal[slot],
                                      pairEnergy[slot], forceBuffer, sortedToDevice, virialFixed, pairEnergyFixed);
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
