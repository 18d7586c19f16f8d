#ifndef OPENMM_DENSITY_BLOCK_CANDIDATES_H_
#define OPENMM_DENSITY_BLOCK_CANDIDATES_H_

/* The host half of the GPU kernel's neighbour search: which blocks of 32 atoms may come within
 * the cutoff of each other before any atom has moved half a skin.  Built on the host when the
 * atoms are sorted (densityBlocks.cc prunes this list on the device every evaluation); an
 * O(N) cell search over the blocks' centres instead of testing all N^2/2 block pairs. */

#include "openmm/Vec3.h"
#include <utility>
#include <vector>

namespace DensityPlugin {

/** The box around one block's atoms: each atom at its image nearest the block's first atom. */
struct BlockBox {
    OpenMM::Vec3 center, halfWidth;
};

/** The boxes of consecutive blocks of blockSize atoms (box NULL: not periodic). */
void computeBlockBoxes(const std::vector<OpenMM::Vec3>& positions, int blockSize, const OpenMM::Vec3* box,
                       std::vector<BlockBox>& boxes);

/**
 * Whether two blocks' boxes may hold a pair closer than reach: the test findBlockPairs makes
 * on the device (densityBlocks.cc), here in double precision.
 */
bool blockBoxesNear(const BlockBox& x, const BlockBox& y, const OpenMM::Vec3* box, double reach);

/**
 * Every block pair (x <= y) for which blockBoxesNear holds, each once, self pairs included.
 * Blocks are binned by centre into cells; each block searches the cells within reach + twice
 * its own half width, and meets there the blocks no wider than itself, so that a few wide
 * blocks (atoms far apart in the sort order) cost a wider search of their own only.
 */
void findCandidateBlockPairs(const std::vector<BlockBox>& boxes, const OpenMM::Vec3* box, double reach,
                             std::vector<std::pair<int, int> >& pairs);

} // namespace DensityPlugin

#endif
