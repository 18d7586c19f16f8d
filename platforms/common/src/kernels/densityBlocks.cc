/*
 * The force's own neighbour search: blocks of DENSITY_TILE consecutive atoms (in the force's
 * own spatial order, below), their bounding
 * boxes, and the list of block pairs whose boxes come closer than the cutoff.
 *
 * Why not OpenMM's NonbondedUtilities: its interaction list is shared by every force in the
 * System and must agree with them on cutoff and periodicity, so this force's result would
 * depend on which other forces are present (a NonbondedForce with another cutoff, a
 * non-periodic CustomNonbondedForce, or none at all).  Building its own blocks keeps the
 * force self-contained at the cost of one small extra pass.
 */

/* The force's own atom order (a Morton order the host recomputes now and then): OpenMM sorts
 * its atoms only for forces that use its neighbour list, so without one the context's order
 * may be the user's, in which 32 consecutive atoms can be anywhere.  Copied every evaluation. */
KERNEL void gatherPositions(GLOBAL const real4* RESTRICT posq, GLOBAL const int* RESTRICT sortedToDevice,
        GLOBAL real4* RESTRICT sortedPos) {
    for (int k = GLOBAL_ID; k < PADDED_NUM_ATOMS; k += GLOBAL_SIZE)
        sortedPos[k] = posq[sortedToDevice[k]];
}

/* One thread per block: the box around the block's atoms, each taken at its image nearest
 * the block's first atom.  Thread 0 also resets the status slots for this evaluation. */
KERNEL void findBlockBounds(GLOBAL const real4* RESTRICT posq, GLOBAL real4* RESTRICT blockCenter,
        GLOBAL real4* RESTRICT blockHalfWidth, GLOBAL int* RESTRICT status, DENSITY_BOX_ARGS) {
    if (GLOBAL_ID == 0) {
        status[STATUS_NUM_BLOCK_PAIRS] = 0;
        status[STATUS_BAD_DENSITY] = STATUS_NONE;
        status[STATUS_BAD_EMBEDDING] = STATUS_NONE;
        status[STATUS_BAD_PAIR] = STATUS_NONE;
        status[STATUS_BAD_POSITION] = STATUS_NONE;
        status[STATUS_BAD_TABLE] = STATUS_NONE;
        for (int slot = STATUS_SIZE; slot < NUM_STATUS_SLOTS; slot++)
            status[slot] = 0;
    }
    for (int block = GLOBAL_ID; block < NUM_BLOCKS; block += GLOBAL_SIZE) {
        int first = block*DENSITY_TILE;
        int last = min(first+DENSITY_TILE, NUM_ATOMS);
        real4 p0 = posq[first];
        real3 low = make_real3(p0.x, p0.y, p0.z);
        real3 high = low;
        for (int i = first+1; i < last; i++) {
            real4 p = posq[i];
            real3 d = make_real3(p.x-p0.x, p.y-p0.y, p.z-p0.z);
            DENSITY_WRAP(d)
            low = make_real3(min(low.x, p0.x+d.x), min(low.y, p0.y+d.y), min(low.z, p0.z+d.z));
            high = make_real3(max(high.x, p0.x+d.x), max(high.y, p0.y+d.y), max(high.z, p0.z+d.z));
        }
        blockCenter[block] = make_real4((real) 0.5*(low.x+high.x), (real) 0.5*(low.y+high.y), (real) 0.5*(low.z+high.z), 0);
        blockHalfWidth[block] = make_real4((real) 0.5*(high.x-low.x), (real) 0.5*(high.y-low.y), (real) 0.5*(high.z-low.z), 0);
    }
}

/* Block pairs (x <= y) whose boxes may hold a pair closer than the cutoff.  One work group
 * per first block x, its threads over the second block y.  The list's order varies between
 * runs; the sums are fixed point, so the result does not. */
KERNEL void findBlockPairs(GLOBAL const real4* RESTRICT blockCenter, GLOBAL const real4* RESTRICT blockHalfWidth,
        GLOBAL int2* RESTRICT blockPairs, GLOBAL int* RESTRICT status, int maxBlockPairs, DENSITY_BOX_ARGS) {
    for (int x = GROUP_ID; x < NUM_BLOCKS; x += NUM_GROUPS) {
        real4 centerX = blockCenter[x];
        real4 widthX = blockHalfWidth[x];
        for (int y = x+LOCAL_ID; y < NUM_BLOCKS; y += LOCAL_SIZE) {
            // A block always meets itself: this also brings every atom to pass 1, which
            // reports non-finite coordinates (they fail every distance test silently).
            bool near = true;
#ifdef USE_CUTOFF
            if (y != x) {
                real4 centerY = blockCenter[y];
                real4 widthY = blockHalfWidth[y];
                real3 d = make_real3(centerY.x-centerX.x, centerY.y-centerX.y, centerY.z-centerX.z);
                DENSITY_WRAP(d)
                real3 reach = make_real3(widthX.x+widthY.x, widthX.y+widthY.y, widthX.z+widthY.z);
                real dx = max((real) 0, fabs(d.x)-reach.x);
                real dy = max((real) 0, fabs(d.y)-reach.y);
                real dz = max((real) 0, fabs(d.z)-reach.z);
                near = (dx*dx+dy*dy+dz*dz < CUTOFF_SQUARED);
#ifdef USE_PERIODIC
                // The wrapped centre offset is the one image with |d_k| <= L_k/2 (L = ax, by, cz);
                // every other image is at least L_k/2 away along some k, so it is out of reach
                // only if the two boxes together are narrower than L_k/2 - cutoff.  Wider boxes
                // (atoms far apart in one block) are always listed.
                near = near || reach.x > (real) 0.5*boxSize.x-CUTOFF || reach.y > (real) 0.5*boxSize.y-CUTOFF ||
                        reach.z > (real) 0.5*boxSize.z-CUTOFF;
#endif
            }
#endif
            if (near) {
                int index = ATOMIC_ADD(&status[STATUS_NUM_BLOCK_PAIRS], 1);
                if (index < maxBlockPairs)
                    blockPairs[index] = make_int2(x, y);
            }
        }
    }
}
