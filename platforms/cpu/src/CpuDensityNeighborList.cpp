/* The CPU kernel's Verlet list: cell binning, sorting, per-thread half lists with shifts. */

#include "CpuDensityNeighborList.h"
#include "internal/NeighborSearch.h"
#include "openmm/OpenMMException.h"
#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

using namespace DensityPlugin;
using namespace DensityPlugin::CpuDensity;
using OpenMM::ThreadPool;
using OpenMM::Vec3;
using std::vector;

namespace {

// Index of the image shift -(m0 a + m1 b + m2 c), m in {-1, 0, 1}^3; NoShift (13) is none.
inline int shiftIndex(int m0, int m1, int m2) {
    return NoShift + m0 + 3 * m1 + 9 * m2;
}

// The 13 cell offsets of a half stencil: each unordered pair of neighbouring cells once.
struct Offset {
    int x, y, z;
};
const Offset forwardOffsets[13] = {{1, 0, 0},  {-1, 1, 0}, {0, 1, 0},  {1, 1, 0},  {-1, -1, 1}, {0, -1, 1}, {1, -1, 1},
                                   {-1, 0, 1}, {0, 0, 1},  {1, 0, 1},  {-1, 1, 1}, {0, 1, 1},   {1, 1, 1}};

// Append to a thread's list the segment of particle i: its count neighbours js seen through
// shift, padded with the dummy to a multiple of padding.
void appendSegment(CpuDensityNeighborList::ThreadList& list, int i, int shift, const int* js, int count, int padding, int dummy) {
    for (int k = 0; k < count; k++) {
        list.low = std::min(list.low, js[k]);
        list.high = std::max(list.high, js[k] + 1);
    }
    const int start = list.neighbors.size();
    list.neighbors.insert(list.neighbors.end(), js, js + count);
    while ((list.neighbors.size() - start) % padding != 0) {
        list.neighbors.push_back(dummy);
        list.high = dummy + 1;
    }
    const int stop = list.neighbors.size();
    list.segments.push_back(Segment{i, shift, start, stop});
    list.longestSegment = std::max(list.longestSegment, stop - start);
}

} // namespace

void CpuDensityNeighborList::sortIntoCells(const vector<Vec3>& positions, const Vec3* box, double radius, bool allPairs) {
    int n = positions.size();
    CellBinning binning;
    if (allPairs || n == 0) {
        binning.cells[0] = binning.cells[1] = binning.cells[2] = 1;
        binning.cellOfParticle.assign(n, 0);
    }
    else
        binParticles(positions, box, radius, binning);  // the binning every platform shares
    for (int k = 0; k < 3; k++)
        cells[k] = binning.cells[k];
    const vector<int>& cellOfParticle = binning.cellOfParticle;
    vector<Vec3> wrap(binning.wrap);
    wrap.resize(n, Vec3());
    // Cells in Morton (Z-curve) order, so that neighbouring cells, and the particles of a
    // neighbourhood, sit close together in memory; then a counting sort by that order.
    int numCells = cells[0] * cells[1] * cells[2];
    vector<std::pair<unsigned long long, int> > codes(numCells);
    for (int c = 0; c < numCells; c++) {
        unsigned long long code = 0;
        int coordinate[3] = {c % cells[0], (c / cells[0]) % cells[1], c / (cells[0] * cells[1])};
        for (int bit = 0; bit < 21; bit++)
            for (int k = 0; k < 3; k++)
                code |= (unsigned long long) ((coordinate[k] >> bit) & 1) << (3 * bit + k);
        codes[c] = std::make_pair(code, c);
    }
    std::sort(codes.begin(), codes.end());
    cellRank.resize(numCells);
    for (int r = 0; r < numCells; r++)
        cellRank[codes[r].second] = r;
    cellStart.assign(numCells + 1, 0);
    for (int i = 0; i < n; i++)
        cellStart[cellRank[cellOfParticle[i]] + 1]++;
    for (int c = 0; c < numCells; c++)
        cellStart[c + 1] += cellStart[c];
    vector<int> fill(cellStart.begin(), cellStart.end() - 1);
    order.resize(n);
    cellOf.resize(n);
    wrapX.resize(n);
    wrapY.resize(n);
    wrapZ.resize(n);
    for (int i = 0; i < n; i++) {
        int k = fill[cellRank[cellOfParticle[i]]]++;
        order[k] = i;
        cellOf[k] = cellOfParticle[i];
        wrapX[k] = wrap[i][0];
        wrapY[k] = wrap[i][1];
        wrapZ[k] = wrap[i][2];
    }
}

bool CpuDensityNeighborList::neighborCell(int cx, int cy, int cz, int ox, int oy, int oz, bool periodic, int& rank,
                                          int& shift) const {
    int c[3] = {cx + ox, cy + oy, cz + oz}, m[3] = {0, 0, 0};
    for (int k = 0; k < 3; k++) {
        m[k] = (c[k] < 0 ? -1 : (c[k] >= cells[k] ? 1 : 0));
        c[k] -= m[k] * cells[k];
        if (m[k] != 0 && !periodic)
            return false;
    }
    rank = cellRank[(c[2] * cells[1] + c[1]) * cells[0] + c[0]];
    shift = shiftIndex(m[0], m[1], m[2]);
    return true;
}

void CpuDensityNeighborList::buildThread(int thread, const Vec3* box, double radius, bool allPairs, const PassFunctions& passes) {
    const int padding = passes.width;
    ThreadList& list = lists[thread];
    list.segments.clear();
    list.neighbors.clear();
    list.longestSegment = 0;
    int begin = first(thread), end = first(thread + 1);
    list.low = begin;
    list.high = end;
    if (allPairs) {
        allPairRows(thread, list);
        return;
    }
    bool periodic = (box != NULL);
    double radius2 = radius * radius;
    // Candidates of particle i: the later particles of its own cell, then the particles of the
    // 13 forward cells, each seen through the image shift that brings it next to i's cell.
    // The cells' ranges and shifts are found once per cell, not once per particle.
    struct Range {
        int from, to, shift;
    };
    Range ranges[14];
    int numRanges = 0, currentCell = -1;
    vector<int> byShift[27];  // the neighbours found for i, per shift (sized to never overflow)
    int found[27], used[27], numUsed;
    for (int k = 0; k < 27; k++)
        found[k] = 0;
    for (int i = begin; i < end; i++) {
        int cell = cellOf[i];
        if (cell != currentCell) {
            currentCell = cell;
            numRanges = 0;
            int capacity[27] = {0};
            int cx = cell % cells[0], cy = (cell / cells[0]) % cells[1], cz = cell / (cells[0] * cells[1]);
            for (int o = -1; o < 13; o++) {
                int other = cellRank[cell], shift = NoShift;
                if (o >= 0 && !neighborCell(cx, cy, cz, forwardOffsets[o].x, forwardOffsets[o].y, forwardOffsets[o].z, periodic,
                                            other, shift))
                    continue;
                Range range{cellStart[other], cellStart[other + 1], shift};
                if (range.to <= range.from)
                    continue;
                ranges[numRanges++] = range;
                capacity[range.shift] += range.to - range.from;
            }
            for (int k = 0; k < 27; k++)
                if ((int) byShift[k].size() < capacity[k])
                    byShift[k].resize(capacity[k]);
        }
        numUsed = 0;
        for (int q = 0; q < numRanges; q++) {
            const Range& range = ranges[q];
            // (ranges[0] is i's own cell, never skipped: its candidates are the particles after i.)
            const int from = (q == 0 ? i + 1 : range.from);
            if (range.to <= from)
                continue;
            const double* sh = shifts + 3 * range.shift;
            int count = passes.select(x.data(), y.data(), z.data(), from, range.to, x[i] + sh[0], y[i] + sh[1], z[i] + sh[2],
                                      radius2, i, byShift[range.shift].data() + found[range.shift]);
            if (found[range.shift] == 0 && count > 0)
                used[numUsed++] = range.shift;
            found[range.shift] += count;
        }
        std::sort(used, used + numUsed);
        const int dummy = order.size();
        for (int u = 0; u < numUsed; u++) {
            const int shift = used[u];
            appendSegment(list, i, shift, byShift[shift].data(), found[shift], padding, dummy);
            found[shift] = 0;
        }
    }
}

void CpuDensityNeighborList::allPairRows(int thread, ThreadList& list) const {
    // Row i has n - 1 - i pairs: split the triangle into equal areas.
    int n = order.size();
    auto row = [&](int t) { return t == numThreads ? n : (int) (n - n * std::sqrt(1.0 - (double) t / numThreads)); };
    list.rowBegin = row(thread);
    list.rowEnd = row(thread + 1);
    list.low = list.rowBegin;
    list.high = n;
}

void CpuDensityNeighborList::useSystemOrder() {
    // The canonical form: the cell order and the wrapped positions serve the search only.
    const int n = order.size();
    searchOrder = order;
    searchRank.resize(n);
    searchX.resize(n);
    searchY.resize(n);
    searchZ.resize(n);
    largestCell = 0;
    for (int c = 0; c + 1 < (int) cellStart.size(); c++)
        largestCell = std::max(largestCell, cellStart[c + 1] - cellStart[c]);
    for (int k = 0; k < n; k++) {
        searchRank[order[k]] = k;
        searchX[k] = x[k];
        searchY[k] = y[k];
        searchZ[k] = z[k];
    }
    for (int i = 0; i < n; i++)
        order[i] = i;
    std::fill(wrapX.begin(), wrapX.end(), 0.0);
    std::fill(wrapY.begin(), wrapY.end(), 0.0);
    std::fill(wrapZ.begin(), wrapZ.end(), 0.0);
}

void CpuDensityNeighborList::buildCanonicalThread(int thread, const Vec3* box, double radius, const PassFunctions& passes) {
    const int padding = passes.width;
    const int dummy = order.size();
    ThreadList& list = lists[thread];
    list.segments.clear();
    list.neighbors.clear();
    list.longestSegment = 0;
    const int begin = first(thread), end = first(thread + 1);
    list.low = begin;
    list.high = end;
    const bool periodic = (box != NULL);
    const double radius2 = radius * radius;
    vector<int> candidates(std::max(largestCell, 1)), found;
    for (int i = begin; i < end; i++) {
        // Every neighbour of i through the 27 cells around its own (each seen through the image
        // that brings it next to i's cell), kept if the pair is i's by the index rule.
        const int k = searchRank[i], cell = cellOf[k];
        const int cx = cell % cells[0], cy = (cell / cells[0]) % cells[1], cz = cell / (cells[0] * cells[1]);
        found.clear();
        for (int oz = -1; oz <= 1; oz++)
            for (int oy = -1; oy <= 1; oy++)
                for (int ox = -1; ox <= 1; ox++) {
                    int other, shift;
                    if (!neighborCell(cx, cy, cz, ox, oy, oz, periodic, other, shift))
                        continue;
                    const int from = cellStart[other], to = cellStart[other + 1];
                    if (to <= from)
                        continue;
                    const double* sh = shifts + 3 * shift;
                    const int count = passes.select(searchX.data(), searchY.data(), searchZ.data(), from, to, searchX[k] + sh[0],
                                                    searchY[k] + sh[1], searchZ[k] + sh[2], radius2, k, candidates.data());
                    for (int q = 0; q < count; q++) {
                        const int j = searchOrder[candidates[q]];
                        const bool mine = ((i < j) == (((i + j) & 1) != 0));
                        if (j != i && mine)
                            found.push_back(j);
                    }
                }
        if (found.empty())
            continue;
        // Sorted, and each neighbour once (in a small box two images of a neighbour may both be
        // within the radius; the pair loops take the nearest).
        std::sort(found.begin(), found.end());
        found.erase(std::unique(found.begin(), found.end()), found.end());
        appendSegment(list, i, NoShift, found.data(), found.size(), padding, dummy);
    }
}

void CpuDensityNeighborList::build(const vector<Vec3>& positions, const Vec3* box, double radius, bool allPairs,
                                   const PassFunctions& passes, ThreadTeam& threads) {
    numThreads = threads.getSize();
    sortIntoCells(positions, box, radius, allPairs);
    for (int m2 = -1; m2 <= 1; m2++)
        for (int m1 = -1; m1 <= 1; m1++)
            for (int m0 = -1; m0 <= 1; m0++) {
                Vec3 s;
                if (box != NULL)
                    s = -(box[0] * m0 + box[1] * m1 + box[2] * m2);
                double* out = shifts + 3 * shiftIndex(m0, m1, m2);
                out[0] = s[0];
                out[1] = s[1];
                out[2] = s[2];
            }
    int n = positions.size();
    x.resize(n + 1);
    y.resize(n + 1);
    z.resize(n + 1);
    if (xyzm.size() != 4 * (size_t) (n + 1)) {
        xyzm.resize(4 * (n + 1));
        for (size_t k = 0; k < xyzm.size(); k++)
            xyzm[k] = 0.0;
    }
    copyPositions(positions, threads);
    if (canonical && !allPairs) {
        useSystemOrder();
        copyPositions(positions, threads);  // as given, in System order
        if (box != NULL) {
            // The pair loops' nearest integers (minimumImage) hold for |d / width| < 2^51.
            const double widest = 1e12;
            for (int k = 0; k < n; k++)
                if (!(std::fabs(z[k]) < widest * box[2][2] && std::fabs(y[k]) < widest * box[1][1] &&
                      std::fabs(x[k]) < widest * box[0][0]))
                    throw OpenMM::OpenMMException("CustomDensityForce: particle " + std::to_string(k) +
                                                  " is more than 1e12 box lengths from the periodic box; wrap the positions into the box");
        }
    }
    // Particle n is the dummy that pads segments: far from everything, so never within the
    // cutoff.  A fixed "far" point (say 1e30) is not: a particle may sit there.  So it goes
    // beyond twice the largest coordinate, which no particle reaches while the list is valid
    // (each moves less than skin / 2 < radius).
    double largest = 0.0;
    for (int k = 0; k < n; k++)
        largest = std::max(largest, std::max(std::fabs(x[k]), std::max(std::fabs(y[k]), std::fabs(z[k]))));
    const double far = std::min(2.0 * largest + 4.0 * radius + 1.0, std::numeric_limits<double>::max());
    x[n] = y[n] = z[n] = far;
    for (int k = 0; k < 3; k++)
        xyzm[4 * n + k] = far;
    lists.resize(numThreads);
    if (canonical && !allPairs)
        threads.run([&](int thread) { buildCanonicalThread(thread, box, radius, passes); });
    else
        threads.run([&](int thread) { buildThread(thread, box, radius, allPairs, passes); });
    builtPositions = positions;
    builtPeriodic = (box != NULL);
    for (int k = 0; k < 3; k++)
        builtBox[k] = (box != NULL ? box[k] : Vec3());
    built = true;
}

void CpuDensityNeighborList::updateThread(const vector<Vec3>& positions, int thread, double& largest, bool& finite) {
    int n = positions.size();
    bool sameSize = isCurrent(n);
    int begin = (int) ((long long) n * thread / numThreads), end = (int) ((long long) n * (thread + 1) / numThreads);
    double most = 0.0;
    bool ok = true;
    double* aos = xyzm.data();
    for (int k = begin; k < end; k++) {
        // In sorted order when the list exists (copying on the way), else in System order.
        int i = (sameSize ? order[k] : k);
        const Vec3& p = positions[i];
        ok &= std::isfinite(p[0]) && std::isfinite(p[1]) && std::isfinite(p[2]);
        if (sameSize) {
            Vec3 d = p - builtPositions[i];
            most = std::max(most, d.dot(d));
            x[k] = aos[4 * k] = p[0] + wrapX[k];
            y[k] = aos[4 * k + 1] = p[1] + wrapY[k];
            z[k] = aos[4 * k + 2] = p[2] + wrapZ[k];
        }
    }
    largest = most;
    finite = ok;
}

bool CpuDensityNeighborList::stillValid(int numParticles, const Vec3* box, double skin, const vector<double>& largest) const {
    if (!isCurrent(numParticles) || builtPeriodic != (box != NULL))
        return false;
    if (box != NULL)
        for (int k = 0; k < 3; k++)
            if (!(box[k] == builtBox[k]))
                return false;
    double limit = 0.25 * skin * skin;
    for (double d : largest)
        if (!(d <= limit))
            return false;
    return true;
}

bool CpuDensityNeighborList::update(const vector<Vec3>& positions, const Vec3* box, double skin, ThreadTeam& threads,
                                    bool& allFinite) {
    // (A team of another size than the list's makes the list invalid: built for other threads.)
    if (threads.getSize() != numThreads) {
        built = false;
        numThreads = threads.getSize();
    }
    vector<double> largest(numThreads, 0.0);
    vector<char> finite(numThreads, 1);
    threads.run([&](int thread) {
        bool ok;
        updateThread(positions, thread, largest[thread], ok);
        finite[thread] = ok;
    });
    allFinite = std::find(finite.begin(), finite.end(), 0) == finite.end();
    return stillValid(positions.size(), box, skin, largest);
}

void CpuDensityNeighborList::copyPositions(const vector<Vec3>& positions, ThreadTeam& threads) {
    int n = order.size(), numThreads = threads.getSize();
    threads.run([&](int thread) {
        int begin = (int) ((long long) n * thread / numThreads), end = (int) ((long long) n * (thread + 1) / numThreads);
        double* aos = xyzm.data();
        for (int k = begin; k < end; k++) {
            const Vec3& p = positions[order[k]];
            x[k] = aos[4 * k] = p[0] + wrapX[k];
            y[k] = aos[4 * k + 1] = p[1] + wrapY[k];
            z[k] = aos[4 * k + 2] = p[2] + wrapZ[k];
        }
    });
}

void CpuDensityNeighborList::setWeights(const vector<double>& sortedWeights) {
    for (size_t k = 0; k < sortedWeights.size(); k++)
        xyzm[4 * k + 3] = sortedWeights[k];
}

size_t CpuDensityNeighborList::getMemoryBytes() const {
    size_t bytes = (x.capacity() + y.capacity() + z.capacity() + wrapX.capacity() + wrapY.capacity() + wrapZ.capacity()) * sizeof(double);
    bytes += (order.capacity() + cellOf.capacity() + cellStart.capacity() + cellRank.capacity()) * sizeof(int);
    bytes += builtPositions.capacity() * sizeof(Vec3) + xyzm.capacityBytes();
    bytes += (searchX.capacity() + searchY.capacity() + searchZ.capacity()) * sizeof(double) +
             (searchOrder.capacity() + searchRank.capacity()) * sizeof(int);
    for (const ThreadList& list : lists)
        bytes += list.segments.capacity() * sizeof(Segment) + list.neighbors.capacity() * sizeof(int);
    return bytes;
}
