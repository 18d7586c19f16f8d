#ifndef OPENMM_DENSITY_NEIGHBOR_SEARCH_H_
#define OPENMM_DENSITY_NEIGHBOR_SEARCH_H_

/* Finding the interacting pairs: cell binning for periodic (rectangular or triclinic, OpenMM's
 * reduced form) and non-periodic systems, shared by every platform (the CPU kernel's Verlet
 * list bins through it too), and the Reference kernel's O(N) pair search on it. */

#include "internal/windowsExportDensity.h"
#include "openmm/Vec3.h"
#include <cmath>
#include <vector>

namespace DensityPlugin {

/** One interacting pair: i < j, displacement d = r_i - r_j (minimum image) and distance r. */
struct NeighborPair {
    int i, j;
    OpenMM::Vec3 d;
    double r;
};

/**
 * The minimum-image displacement for a periodic box in OpenMM's reduced form
 * (a = (ax,0,0), b = (bx,by,0), c = (cx,cy,cz)); exact when the cutoff is at most half
 * of ax, by and cz.
 */
inline OpenMM::Vec3 minimumImage(OpenMM::Vec3 d, const OpenMM::Vec3* box) {
    d -= box[2] * std::floor(d[2] / box[2][2] + 0.5);
    d -= box[1] * std::floor(d[1] / box[1][1] + 0.5);
    d -= box[0] * std::floor(d[0] / box[0][0] + 0.5);
    return d;
}

/** Particles binned into a grid of cells. */
struct CellBinning {
    int cells[3];                      // cells along each axis
    std::vector<int> cellOfParticle;   // (cz * cells[1] + cy) * cells[0] + cx of each particle
    std::vector<OpenMM::Vec3> wrap;    // periodic: the lattice vector that brings each particle into the box
};

/**
 * The number of cells along each axis of a region with these widths: no cell narrower than
 * size, but never many more cells than particles (a few stray particles far away must not make
 * the grid huge): the size grows by 1.25 until there are at most 2 N + 8 cells.
 */
OPENMM_EXPORT_DENSITY void chooseCells(const double* widths, double size, int numParticles, int* cells);

/**
 * Bin particles into cells at least size wide.  Periodic (box not NULL): cells of the box,
 * particles wrapped into it (fractional coordinates in the reduced box; the perpendicular widths
 * of a triclinic box decide the number of cells).  Non-periodic: cells of the bounding box.
 */
OPENMM_EXPORT_DENSITY void binParticles(const std::vector<OpenMM::Vec3>& positions, const OpenMM::Vec3* box, double size,
                                        CellBinning& binning);

/**
 * The particles grouped by cell (a counting sort): those of cell c are
 * order[cellStart[c]] .. order[cellStart[c+1]-1], in increasing index.
 */
OPENMM_EXPORT_DENSITY void groupByCell(const CellBinning& binning, std::vector<int>& cellStart, std::vector<int>& order);

/** Throw an OpenMMException unless cutoff <= half of each box width (ax, by, cz). */
OPENMM_EXPORT_DENSITY void checkCutoffAgainstBox(double cutoff, const OpenMM::Vec3* box);

/** Throw an OpenMMException naming the first particle with a non-finite coordinate. */
OPENMM_EXPORT_DENSITY void checkPositionsFinite(const std::vector<OpenMM::Vec3>& positions);

/**
 * Every pair i < j closer than cutoff (all pairs when cutoff <= 0), through a cell list of
 * cells no smaller than the cutoff: O(N) for a bounded density.  box is NULL for a
 * non-periodic system.  The pairs come in cell order, each exactly once.
 */
OPENMM_EXPORT_DENSITY void findNeighborPairs(const std::vector<OpenMM::Vec3>& positions, const OpenMM::Vec3* box,
                                             double cutoff, std::vector<NeighborPair>& pairs);

} // namespace DensityPlugin

#endif
