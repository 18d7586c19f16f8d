/*
 * The force's own neighbour search: blocks of DENSITY_TILE consecutive atoms (in the force's
 * own spatial order, below), their bounding boxes, and the list of block pairs whose boxes
 * come closer than the cutoff.
 *
 * Why not OpenMM's NonbondedUtilities: its interaction list is shared by every force in the
 * System and must agree with them on cutoff and periodicity, so this force's result would
 * depend on which other forces are present (a NonbondedForce with another cutoff, a
 * non-periodic CustomNonbondedForce, or none at all).  Building its own blocks keeps the
 * force self-contained at the cost of one small extra pass.
 *
 * The search is in two stages, as a Verlet list with a skin: the host lists the candidate
 * block pairs within cutoff + skin when it sorts the atoms (DensityBlockCandidates.cpp, a cell
 * search: O(N)); every evaluation, findBlockPairs keeps those of them within the cutoff now.
 * The candidates hold until some atom has moved half the skin (findBlockBounds checks).
 */

/* The prune tests are padded by a relative 1e-5: a box test in float must not lose a pair
 * that the pair test itself (r^2 < CUTOFF_SQUARED, rounded the other way) keeps. */
#define DENSITY_PRUNE_CUTOFF_SQUARED ((real) (CUTOFF_SQUARED*1.00002))

/* Whether two boxes whose centres are d apart (wrapped) and whose half widths add up to
 * reach may hold a pair within the cutoff.  The wrapped offset is the one image with
 * |d_k| <= L_k/2 (L = ax, by, cz); every other image is at least L_k/2 away along some k,
 * so it is out of reach only if the two boxes together are narrower than L_k/2 - cutoff.
 * Wider boxes (atoms far apart in one block) are always near. */
DEVICE bool densityBoxesNear(real3 d, real3 reach, real4 boxSize) {
#ifdef USE_CUTOFF
    real dx = max((real) 0, fabs(d.x)-reach.x);
    real dy = max((real) 0, fabs(d.y)-reach.y);
    real dz = max((real) 0, fabs(d.z)-reach.z);
    bool near = (dx*dx+dy*dy+dz*dz < DENSITY_PRUNE_CUTOFF_SQUARED);
#ifdef USE_PERIODIC
    near = near || reach.x > (real) 0.5*boxSize.x-CUTOFF || reach.y > (real) 0.5*boxSize.y-CUTOFF ||
            reach.z > (real) 0.5*boxSize.z-CUTOFF;
#endif
    return near;
#else
    return true;
#endif
}

/* Whether the boxes of a block pair (x, y) may hold a pair within the cutoff now; a block
 * always meets itself. */
DEVICE bool densityBlockPairNear(int2 pair, GLOBAL const real4* RESTRICT blockCenter, GLOBAL const real4* RESTRICT blockHalfWidth,
        DENSITY_BOX_ARGS) {
    if (pair.x == pair.y)
        return true;
    real4 centerX = blockCenter[pair.x], widthX = blockHalfWidth[pair.x];
    real4 centerY = blockCenter[pair.y], widthY = blockHalfWidth[pair.y];
    real3 d = make_real3(centerY.x-centerX.x, centerY.y-centerX.y, centerY.z-centerX.z);
    DENSITY_WRAP(d)
    return densityBoxesNear(d, make_real3(widthX.x+widthY.x, widthX.y+widthY.y, widthX.z+widthY.z), boxSize);
}

/* The force's own atom order (a Morton order the host recomputes when it builds the
 * candidates): OpenMM sorts its atoms only for forces that use its neighbour list, so without
 * one the context's order may be the user's, in which 32 consecutive atoms can be anywhere.
 * Copied every evaluation. */
KERNEL void gatherPositions(GLOBAL const real4* RESTRICT posq, GLOBAL const int* RESTRICT sortedToDevice,
        GLOBAL real4* RESTRICT sortedPos, GLOBAL int* RESTRICT status) {
    // Reset here, a kernel before findBlockBounds, whose threads may set it in any order.
    if (GLOBAL_ID == 0) {
        status[STATUS_MOVED] = 0;
        status[STATUS_LIST_OVERFLOW] = 0;
    }
    for (int k = GLOBAL_ID; k < PADDED_NUM_ATOMS; k += GLOBAL_SIZE)
        sortedPos[k] = posq[sortedToDevice[k]];
}

/* One thread per block: the box around the block's atoms, each taken (and stored) at its
 * image nearest the block's first atom.  Right after the candidates were built (storeReference) the
 * positions are kept as the reference; later, an atom more than maxMove from it sets
 * STATUS_MOVED (reset by gatherPositions).  Thread 0 also resets the other status slots. */
KERNEL void findBlockBounds(GLOBAL real4* RESTRICT posq, GLOBAL real4* RESTRICT blockCenter,
        GLOBAL real4* RESTRICT blockHalfWidth, GLOBAL int* RESTRICT status, GLOBAL real4* RESTRICT referencePos,
        int storeReference, real maxMoveSquared, DENSITY_BOX_ARGS) {
    if (GLOBAL_ID == 0) {
        status[STATUS_NUM_BLOCK_PAIRS] = 0;
        status[STATUS_BAD_DENSITY] = STATUS_NONE;
        status[STATUS_BAD_EMBEDDING] = STATUS_NONE;
        status[STATUS_BAD_PAIR] = STATUS_NONE;
        status[STATUS_BAD_POSITION] = STATUS_NONE;
        status[STATUS_BAD_TABLE] = STATUS_NONE;
        status[STATUS_TILE_PAIRS] = 0;
        for (int slot = STATUS_SIZE; slot < NUM_STATUS_SLOTS; slot++)
            status[slot] = 0;
    }
    for (int block = GLOBAL_ID; block < NUM_BLOCKS; block += GLOBAL_SIZE) {
        int first = block*DENSITY_TILE;
        int last = min(first+DENSITY_TILE, NUM_ATOMS);
        real4 p0 = posq[first];
        real3 low = make_real3(p0.x, p0.y, p0.z);
        real3 high = low;
        bool moved = false;
        for (int i = first; i < last; i++) {
            real4 p = posq[i];
            real3 d = make_real3(p.x-p0.x, p.y-p0.y, p.z-p0.z);
            DENSITY_WRAP(d)
#ifdef USE_PERIODIC
            // Stored at this image: a tile of two narrow blocks then needs one image shift
            // for all its pairs (densityTileShiftWithin) instead of a wrap per pair.
            p = make_real4(p0.x+d.x, p0.y+d.y, p0.z+d.z, p.w);
            posq[i] = p;
#endif
            low = make_real3(min(low.x, p0.x+d.x), min(low.y, p0.y+d.y), min(low.z, p0.z+d.z));
            high = make_real3(max(high.x, p0.x+d.x), max(high.y, p0.y+d.y), max(high.z, p0.z+d.z));
            if (storeReference)
                referencePos[i] = p;
            else {
                real4 q = referencePos[i];
                real3 move = make_real3(p.x-q.x, p.y-q.y, p.z-q.z);
                DENSITY_WRAP(move)
                moved = moved || (move.x*move.x+move.y*move.y+move.z*move.z > maxMoveSquared);
            }
        }
        if (moved)
            status[STATUS_MOVED] = 1;
        blockCenter[block] = make_real4((real) 0.5*(low.x+high.x), (real) 0.5*(low.y+high.y), (real) 0.5*(low.z+high.z), 0);
        blockHalfWidth[block] = make_real4((real) 0.5*(high.x-low.x), (real) 0.5*(high.y-low.y), (real) 0.5*(high.z-low.z), 0);
    }
}

/* Of the candidate block pairs (x <= y, from the host), those whose boxes may hold a pair
 * closer than the cutoff now: the tiles of the GPU passes (densityPass.cc; the serial walk of
 * densityTilesSerial.cc makes the same test itself, block by block).  The list's order varies between runs; the sums are fixed
 * point, so the result does not.  A block always meets itself: this also brings every atom
 * to pass 1, which reports non-finite coordinates (they fail every distance test silently). */
KERNEL void findBlockPairs(GLOBAL const real4* RESTRICT blockCenter, GLOBAL const real4* RESTRICT blockHalfWidth,
        GLOBAL const int2* RESTRICT candidates, int numCandidates, GLOBAL int2* RESTRICT blockPairs,
        GLOBAL int* RESTRICT status, int maxBlockPairs, DENSITY_BOX_ARGS) {
    if (status[STATUS_MOVED] != 0)
        return;
    for (int c = GLOBAL_ID; c < numCandidates; c += GLOBAL_SIZE) {
        const int2 pair = candidates[c];
        if (densityBlockPairNear(pair, blockCenter, blockHalfWidth, DENSITY_BOX_NAMES)) {
            int index = ATOMIC_ADD(&status[STATUS_NUM_BLOCK_PAIRS], 1);
            if (index < maxBlockPairs)
                blockPairs[index] = pair;
        }
    }
}
