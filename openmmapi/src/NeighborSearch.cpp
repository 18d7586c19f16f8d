/* Cell-list pair search shared by the platforms. */

#include "internal/NeighborSearch.h"
#include "openmm/OpenMMException.h"
#include <algorithm>
#include <sstream>

using namespace DensityPlugin;
using OpenMM::Vec3;
using std::vector;

void DensityPlugin::checkCutoffAgainstBox(double cutoff, const Vec3* box) {
    double smallest = std::min(box[0][0], std::min(box[1][1], box[2][2]));
    if (cutoff > 0.5 * smallest) {
        std::stringstream message;
        message << "CustomDensityForce: the cutoff distance (" << cutoff << " nm) is larger than half the periodic box ("
                << "box widths " << box[0][0] << ", " << box[1][1] << ", " << box[2][2] << " nm)";
        throw OpenMM::OpenMMException(message.str());
    }
}

void DensityPlugin::checkPositionsFinite(const vector<Vec3>& positions) {
    for (int i = 0; i < (int) positions.size(); i++)
        for (int k = 0; k < 3; k++)
            if (!std::isfinite(positions[i][k])) {
                std::stringstream message;
                message << "CustomDensityForce: particle " << i << " has a coordinate that is not finite (NaN or infinite); "
                        << "the simulation has probably blown up";
                throw OpenMM::OpenMMException(message.str());
            }
}

void DensityPlugin::chooseCells(const double* widths, double size, int numParticles, int* cells) {
    while (true) {
        double total = 1;
        for (int k = 0; k < 3; k++) {
            cells[k] = std::max(1, (int) std::min(std::floor(widths[k] / size), 1e6));
            total *= cells[k];
        }
        if (total <= 2.0 * numParticles + 8)
            return;
        size *= 1.25;
    }
}

void DensityPlugin::binParticles(const vector<Vec3>& positions, const Vec3* box, double size, CellBinning& binning) {
    int n = positions.size();
    binning.cellOfParticle.resize(n);
    binning.wrap.assign(box != NULL ? n : 0, Vec3());
    int* cells = binning.cells;
    if (n == 0) {
        cells[0] = cells[1] = cells[2] = 1;
        return;
    }
    if (box != NULL) {
        // Perpendicular widths of the box: V / |cross product of the other two vectors|.
        double volume = box[0][0] * box[1][1] * box[2][2];
        double widths[3] = {volume / std::sqrt(box[1].cross(box[2]).dot(box[1].cross(box[2]))),
                            volume / std::sqrt(box[0].cross(box[2]).dot(box[0].cross(box[2]))),
                            volume / std::sqrt(box[0].cross(box[1]).dot(box[0].cross(box[1])))};
        chooseCells(widths, size, n, cells);
        for (int i = 0; i < n; i++) {
            // Fractional coordinates in OpenMM's reduced (lower triangular) box.
            const Vec3& p = positions[i];
            double s[3];
            s[2] = p[2] / box[2][2];
            s[1] = (p[1] - s[2] * box[2][1]) / box[1][1];
            s[0] = (p[0] - s[1] * box[1][0] - s[2] * box[2][0]) / box[0][0];
            int index = 0;
            for (int k = 2; k >= 0; k--) {
                double image = std::floor(s[k]);
                binning.wrap[i] -= box[k] * image;
                int c = std::min(std::max((int) ((s[k] - image) * cells[k]), 0), cells[k] - 1);
                index = index * cells[k] + c;
            }
            binning.cellOfParticle[i] = index;
        }
        return;
    }
    Vec3 low = positions[0], high = positions[0];
    for (const Vec3& p : positions)
        for (int k = 0; k < 3; k++) {
            low[k] = std::min(low[k], p[k]);
            high[k] = std::max(high[k], p[k]);
        }
    double widths[3] = {high[0] - low[0], high[1] - low[1], high[2] - low[2]};
    chooseCells(widths, size, n, cells);
    for (int i = 0; i < n; i++) {
        int index = 0;
        for (int k = 2; k >= 0; k--) {
            double width = widths[k] / cells[k];
            int c = (width > 0 ? (int) ((positions[i][k] - low[k]) / width) : 0);
            c = std::min(std::max(c, 0), cells[k] - 1);
            index = index * cells[k] + c;
        }
        binning.cellOfParticle[i] = index;
    }
}

void DensityPlugin::groupByCell(const CellBinning& binning, vector<int>& cellStart, vector<int>& order) {
    int n = binning.cellOfParticle.size();
    int numCells = binning.cells[0] * binning.cells[1] * binning.cells[2];
    cellStart.assign(numCells + 1, 0);
    order.resize(n);
    for (int i = 0; i < n; i++)
        cellStart[binning.cellOfParticle[i] + 1]++;
    for (int c = 0; c < numCells; c++)
        cellStart[c + 1] += cellStart[c];
    vector<int> fill(cellStart.begin(), cellStart.end() - 1);
    for (int i = 0; i < n; i++)
        order[fill[binning.cellOfParticle[i]]++] = i;
}

namespace {

void allPairs(const vector<Vec3>& positions, vector<NeighborPair>& pairs) {
    int n = positions.size();
    for (int i = 0; i < n; i++)
        for (int j = i + 1; j < n; j++) {
            Vec3 d = positions[i] - positions[j];
            pairs.push_back(NeighborPair{i, j, d, std::sqrt(d.dot(d))});
        }
}

} // namespace

void DensityPlugin::findNeighborPairs(const vector<Vec3>& positions, const Vec3* box, double cutoff, vector<NeighborPair>& pairs) {
    pairs.clear();
    int n = positions.size();
    if (n < 2)
        return;
    if (cutoff <= 0) {
        allPairs(positions, pairs);
        return;
    }
    bool periodic = (box != NULL);
    CellBinning grid;
    binParticles(positions, box, cutoff, grid);
    const int* dims = grid.cells;
    int numCells = dims[0] * dims[1] * dims[2];

    vector<int> cellStart, order;
    groupByCell(grid, cellStart, order);

    double cutoff2 = cutoff * cutoff;
    vector<int> neighbors;
    for (int cell = 0; cell < numCells; cell++) {
        if (cellStart[cell] == cellStart[cell + 1])
            continue;
        int cx = cell % dims[0], cy = (cell / dims[0]) % dims[1], cz = cell / (dims[0] * dims[1]);
        // The distinct neighbouring cells with index >= this one (fewer than 27 when an
        // axis has fewer than three cells), so that each pair of cells is visited once.
        neighbors.clear();
        for (int oz = -1; oz <= 1; oz++)
            for (int oy = -1; oy <= 1; oy++)
                for (int ox = -1; ox <= 1; ox++) {
                    int c[3] = {cx + ox, cy + oy, cz + oz};
                    bool inside = true;
                    for (int k = 0; k < 3; k++) {
                        if (periodic)
                            c[k] = (c[k] + dims[k]) % dims[k];
                        else if (c[k] < 0 || c[k] >= dims[k])
                            inside = false;
                    }
                    if (!inside)
                        continue;
                    int other = (c[2] * dims[1] + c[1]) * dims[0] + c[0];
                    if (other >= cell && std::find(neighbors.begin(), neighbors.end(), other) == neighbors.end())
                        neighbors.push_back(other);
                }
        for (int other : neighbors)
            for (int a = cellStart[cell]; a < cellStart[cell + 1]; a++) {
                int first = (other == cell ? a + 1 : cellStart[other]);
                for (int b = first; b < cellStart[other + 1]; b++) {
                    int i = order[a], j = order[b];
                    if (i > j)
                        std::swap(i, j);
                    Vec3 d = positions[i] - positions[j];
                    if (periodic)
                        d = minimumImage(d, box);
                    double r2 = d.dot(d);
                    if (r2 < cutoff2)
                        pairs.push_back(NeighborPair{i, j, d, std::sqrt(r2)});
                }
            }
    }
}
