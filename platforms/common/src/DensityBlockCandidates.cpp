/* Candidate block pairs for the GPU kernel: an O(N) cell search over the blocks' centres. */

#include "DensityBlockCandidates.h"
#include "internal/NeighborSearch.h"
#include <algorithm>
#include <cmath>

using namespace DensityPlugin;
using OpenMM::Vec3;
using std::pair;
using std::vector;

namespace {

/** The device's DENSITY_WRAP (densityCommon.cc): c, then b, then a. */
Vec3 wrap(Vec3 d, const Vec3* box) {
    return box != NULL ? minimumImage(d, box) : d;
}

double norm(const Vec3& v) {
    return std::sqrt(v.dot(v));
}

} // namespace

void DensityPlugin::computeBlockBoxes(const vector<Vec3>& positions, int blockSize, const Vec3* box, vector<BlockBox>& boxes) {
    int n = positions.size();
    boxes.resize((n + blockSize - 1) / blockSize);
    for (int b = 0; b < (int) boxes.size(); b++) {
        const Vec3& p0 = positions[b * blockSize];
        Vec3 low = p0, high = p0;
        for (int i = b * blockSize + 1; i < std::min(n, (b + 1) * blockSize); i++) {
            Vec3 p = p0 + wrap(positions[i] - p0, box);
            for (int k = 0; k < 3; k++) {
                low[k] = std::min(low[k], p[k]);
                high[k] = std::max(high[k], p[k]);
            }
        }
        boxes[b].center = (low + high) * 0.5;
        boxes[b].halfWidth = (high - low) * 0.5;
    }
}

bool DensityPlugin::blockBoxesNear(const BlockBox& x, const BlockBox& y, const Vec3* box, double reach) {
    Vec3 d = wrap(y.center - x.center, box);
    double distance2 = 0;
    for (int k = 0; k < 3; k++) {
        double width = x.halfWidth[k] + y.halfWidth[k];
        double gap = std::max(0.0, std::fabs(d[k]) - width);
        distance2 += gap * gap;
        // Boxes wider than half the box less the reach may meet at another image (see
        // findBlockPairs): always listed.
        if (box != NULL && width > 0.5 * box[k][k] - reach)
            return true;
    }
    return distance2 < reach * reach;
}

void DensityPlugin::findCandidateBlockPairs(const vector<BlockBox>& boxes, const Vec3* box, double reach,
                                            vector<pair<int, int> >& pairs) {
    pairs.clear();
    int numBlocks = boxes.size();
    if (numBlocks == 0)
        return;
    // A block's size: the length of its half-width vector.  Non-finite blocks (a particle with
    // a NaN coordinate) meet only themselves; the density pass reports them.
    vector<double> size(numBlocks);
    vector<Vec3> centers(numBlocks);
    vector<bool> finite(numBlocks);
    for (int b = 0; b < numBlocks; b++) {
        size[b] = norm(boxes[b].halfWidth);
        finite[b] = std::isfinite(size[b]) && std::isfinite(boxes[b].center.dot(boxes[b].center));
        centers[b] = finite[b] ? boxes[b].center : Vec3();
    }
    // Cells as wide as a typical pair of blocks needs (reach + 2 median sizes): such blocks
    // search their 27 neighbouring cells only.
    vector<double> sorted(size.begin(), size.end());
    std::nth_element(sorted.begin(), sorted.begin() + numBlocks / 2, sorted.end());
    double typical = std::isfinite(sorted[numBlocks / 2]) ? sorted[numBlocks / 2] : 0.0;
    CellBinning grid;
    binParticles(centers, box, reach + 2 * typical, grid);
    const int* dims = grid.cells;
    // Each cell's width along each axis (periodic: the box's perpendicular width per cell;
    // a centre's distance < s moves its cell by at most ceil(s / width) along that axis).
    double cellWidth[3];
    if (box != NULL) {
        double volume = box[0][0] * box[1][1] * box[2][2];
        Vec3 cross[3] = {box[1].cross(box[2]), box[0].cross(box[2]), box[0].cross(box[1])};
        for (int k = 0; k < 3; k++)
            cellWidth[k] = volume / norm(cross[k]) / dims[k];
    }
    else {
        for (int k = 0; k < 3; k++) {
            double low = centers[0][k], high = centers[0][k];
            for (const Vec3& c : centers) {
                low = std::min(low, c[k]);
                high = std::max(high, c[k]);
            }
            cellWidth[k] = (high - low) / dims[k];
        }
    }
    vector<int> cellStart, order;
    groupByCell(grid, cellStart, order);

    // The pair (x, y) is met from the larger of the two (size, then index): its search reaches
    // reach + 2 size(x) >= reach + size(x) + size(y), beyond which two centres cannot be
    // if some pair of points of their boxes is closer than reach.
    auto larger = [&](int x, int y) { return size[x] > size[y] || (size[x] == size[y] && x > y); };
    vector<int> range[3];
    for (int x = 0; x < numBlocks; x++) {
        pairs.push_back(std::make_pair(x, x));
        if (!finite[x])
            continue;
        int cell = grid.cellOfParticle[x];
        int home[3] = {cell % dims[0], (cell / dims[0]) % dims[1], cell / (dims[0] * dims[1])};
        double radius = reach + 2 * size[x];
        // A block this wide may meet any other at some image (blockBoxesNear lists such pairs
        // wherever they are): it searches every cell.
        bool everywhere = (box != NULL && radius > 0.5 * std::min(box[0][0], std::min(box[1][1], box[2][2])));
        for (int k = 0; k < 3; k++) {
            range[k].clear();
            int m = (int) std::min<double>(dims[k], cellWidth[k] > 0 ? std::ceil(radius / cellWidth[k]) : dims[k]);
            if (everywhere || (box != NULL && 2 * m + 1 >= dims[k]))
                for (int c = 0; c < dims[k]; c++)
                    range[k].push_back(c);  // the whole axis, each cell once
            else if (box != NULL)
                for (int c = home[k] - m; c <= home[k] + m; c++)
                    range[k].push_back((c + dims[k]) % dims[k]);
            else
                for (int c = std::max(0, home[k] - m); c <= std::min(dims[k] - 1, home[k] + m); c++)
                    range[k].push_back(c);
        }
        for (int cz : range[2])
            for (int cy : range[1])
                for (int cx : range[0]) {
                    int other = (cz * dims[1] + cy) * dims[0] + cx;
                    for (int a = cellStart[other]; a < cellStart[other + 1]; a++) {
                        int y = order[a];
                        if (finite[y] && larger(x, y) && blockBoxesNear(boxes[x], boxes[y], box, reach))
                            pairs.push_back(std::make_pair(std::min(x, y), std::max(x, y)));
                    }
                }
    }
}
