/* The CPU kernel's cluster-pair structure: k-d clusters per thread, masks from the half list. */

#include "CpuClusterPairs.h"
#include <algorithm>
#include <cmath>

using namespace DensityPlugin;
using namespace DensityPlugin::CpuDensity;
using std::vector;

namespace {

// Split sorted indices [begin, end) into clusters of `width`: halve along the longest side of
// the bounding box, the first half a whole number of clusters, until one cluster is left.
void splitIntoClusters(int* begin, int* end, int width, const vector<double>& x, const vector<double>& y,
                       const vector<double>& z, vector<int>& out) {
    const long count = end - begin;
    if (count <= width) {
        out.insert(out.end(), begin, end);
        for (long k = count; k < width; k++)
            out.push_back(-1);  // padding
        return;
    }
    double low[3] = {INFINITY, INFINITY, INFINITY}, high[3] = {-INFINITY, -INFINITY, -INFINITY};
    for (int* k = begin; k < end; k++) {
        const double p[3] = {x[*k], y[*k], z[*k]};
        for (int c = 0; c < 3; c++) {
            low[c] = std::min(low[c], p[c]);
            high[c] = std::max(high[c], p[c]);
        }
    }
    int axis = 0;
    for (int c = 1; c < 3; c++)
        if (high[c] - low[c] > high[axis] - low[axis])
            axis = c;
    const vector<double>& coordinate = (axis == 0 ? x : (axis == 1 ? y : z));
    const long clusters = (count + width - 1) / width;
    int* middle = begin + ((clusters + 1) / 2) * width;
    // (ties broken by index: the same input gives the same clusters)
    std::nth_element(begin, middle, end, [&](int a, int b) {
        return coordinate[a] < coordinate[b] || (coordinate[a] == coordinate[b] && a < b);
    });
    splitIntoClusters(begin, middle, width, x, y, z, out);
    splitIntoClusters(middle, end, width, x, y, z, out);
}

} // namespace

void CpuClusterPairs::build(const CpuDensityNeighborList& list, const ClusterFunctions& chosen, ThreadTeam& team) {
    functions = chosen;
    width = chosen.width;
    numParticles = list.getNumParticles();
    shifts = list.getShifts();
    const int numThreads = list.getNumThreads();
    clusterBase.assign(numThreads + 1, 0);
    for (int t = 0; t < numThreads; t++)
        clusterBase[t + 1] = clusterBase[t] + (list.first(t + 1) - list.first(t) + width - 1) / width;
    numClusters = clusterBase[numThreads];
    const size_t slots = (size_t) numClusters * width;
    slotOf.assign(numParticles + 1, 0);
    sortedOf.assign(slots, numParticles);
    x.resize(slots);
    y.resize(slots);
    z.resize(slots);
    m.resize(slots);
    dFdrho.resize(slots);
    type.assign(slots, 0);
    threads.resize(numThreads);
    if (team.getSize() == numThreads) {
        team.run([&](int thread) { clusterThread(list, thread); });
        team.run([&](int thread) { pairThread(list, thread); });
    }
    else {
        for (int thread = 0; thread < numThreads; thread++)
            clusterThread(list, thread);
        for (int thread = 0; thread < numThreads; thread++)
            pairThread(list, thread);
    }
    slotOf[numParticles] = 0;  // (the dummy has no slot; it is never in a mask)
    built = true;
}

void CpuClusterPairs::clusterThread(const CpuDensityNeighborList& list, int thread) {
    const int begin = list.first(thread), end = list.first(thread + 1);
    vector<int> indices(end - begin), placed;
    for (int k = begin; k < end; k++)
        indices[k - begin] = k;
    placed.reserve((size_t) (clusterBase[thread + 1] - clusterBase[thread]) * width);
    splitIntoClusters(indices.data(), indices.data() + indices.size(), width, list.x, list.y, list.z, placed);
    const int first = clusterBase[thread] * width;
    for (size_t s = 0; s < placed.size(); s++) {
        const int k = placed[s];
        sortedOf[first + s] = (k < 0 ? numParticles : k);
        if (k >= 0)
            slotOf[k] = first + (int) s;
    }
}

void CpuClusterPairs::pairThread(const CpuDensityNeighborList& list, int thread) {
    const CpuDensityNeighborList::ThreadList& half = list.getThreadLists()[thread];
    ThreadClusters& out = threads[thread];
    out.pairs.clear();
    const int firstCluster = clusterBase[thread], numOwn = clusterBase[thread + 1] - firstCluster;
    // The thread's segments grouped by the cluster of their particle i (counting sort).
    vector<int> start(numOwn + 1, 0), bySegment(half.segments.size());
    for (const Segment& segment : half.segments)
        start[slotOf[segment.i] / width - firstCluster + 1]++;
    for (int c = 0; c < numOwn; c++)
        start[c + 1] += start[c];
    vector<int> fill(start.begin(), start.end() - 1);
    for (size_t s = 0; s < half.segments.size(); s++)
        bySegment[fill[slotOf[half.segments[s].i] / width - firstCluster]++] = s;
    // Per i-cluster: the pairs found so far, found again through (j-cluster -> its first entry,
    // then a chain over entries of the same j-cluster with other shifts).
    vector<int> stamp(numClusters, -1), head(numClusters, -1), next;
    vector<ClusterPair> entries;
    int lowCluster = numClusters, highCluster = -1;
    for (int c = 0; c < numOwn; c++) {
        const int I = firstCluster + c;
        entries.clear();
        next.clear();
        for (int s = start[c]; s < start[c + 1]; s++) {
            const Segment& segment = half.segments[bySegment[s]];
            const int li = slotOf[segment.i] % width;
            for (int k = segment.start; k < segment.end; k++) {
                int j = half.neighbors[k], shift = segment.shift;
                if (segment.shift == MixedShifts) {
                    shift = j >> ShiftBits;
                    j &= IndexMask;
                }
                if (j >= numParticles)
                    continue;  // the dummy that pads segments
                const int J = slotOf[j] / width, lj = slotOf[j] % width;
                int e = (stamp[J] == I ? head[J] : -1);
                while (e >= 0 && entries[e].shift != shift)
                    e = next[e];
                if (e < 0) {
                    e = entries.size();
                    entries.push_back(ClusterPair{I, J, shift, 0});
                    next.push_back(stamp[J] == I ? head[J] : -1);
                    head[J] = e;
                    stamp[J] = I;
                }
                entries[e].mask |= (uint64_t) 1 << (li * width + lj);
            }
        }
        std::sort(entries.begin(), entries.end(), [](const ClusterPair& a, const ClusterPair& b) {
            return a.j < b.j || (a.j == b.j && a.shift < b.shift);
        });
        for (const ClusterPair& pair : entries) {
            lowCluster = std::min(lowCluster, std::min(pair.i, pair.j));
            highCluster = std::max(highCluster, std::max(pair.i, pair.j));
        }
        out.pairs.insert(out.pairs.end(), entries.begin(), entries.end());
    }
    out.slotLow = (highCluster < 0 ? 0 : lowCluster * width);
    out.slotHigh = (highCluster < 0 ? 0 : (highCluster + 1) * width);
    const size_t slots = (size_t) numClusters * width;
    out.rho.resize(slots);
    out.fx.resize(slots);
    out.fy.resize(slots);
    out.fz.resize(slots);
}

void CpuClusterPairs::setParticles(const vector<double>& sortedWeight, const vector<int>& sortedType) {
    for (size_t s = 0; s < sortedOf.size(); s++) {
        const int k = sortedOf[s];
        m[s] = (k < numParticles ? sortedWeight[k] : 0.0);
        type[s] = (k < numParticles ? sortedType[k] : 0);
        dFdrho[s] = 0.0;
    }
}

void CpuClusterPairs::copyPositions(const CpuDensityNeighborList& list, int thread, int numThreads) {
    // (Padding slots take the dummy's position N: far from everything.)
    const size_t slots = sortedOf.size();
    const size_t from = slots * thread / numThreads, to = slots * (thread + 1) / numThreads;
    for (size_t s = from; s < to; s++) {
        const int k = sortedOf[s];
        x[s] = list.x[k];
        y[s] = list.y[k];
        z[s] = list.z[k];
    }
}

ClusterParticles CpuClusterPairs::view() const {
    return ClusterParticles{x.data(), y.data(), z.data(), m.data(), dFdrho.data(), type.data(), sortedOf.data(), shifts};
}

void CpuClusterPairs::densityPass(int thread, const Tables& tables, double* rho, vector<NearPair>& near) {
    ThreadClusters& data = threads[thread];
    std::fill(data.rho.data() + data.slotLow, data.rho.data() + data.slotHigh, 0.0);
    data.lanesWithinCutoff = functions.density(view(), tables, data.pairs.data(), data.pairs.size(), data.rho.data(), near);
    for (int s = data.slotLow; s < data.slotHigh; s++) {
        const int k = sortedOf[s];
        if (k < numParticles)
            rho[k] += data.rho[s];
    }
}

double CpuClusterPairs::forcePass(int thread, const Tables& tables, double* force) {
    ThreadClusters& data = threads[thread];
    std::fill(data.fx.data() + data.slotLow, data.fx.data() + data.slotHigh, 0.0);
    std::fill(data.fy.data() + data.slotLow, data.fy.data() + data.slotHigh, 0.0);
    std::fill(data.fz.data() + data.slotLow, data.fz.data() + data.slotHigh, 0.0);
    const double energy =
        functions.force(view(), tables, data.pairs.data(), data.pairs.size(), data.fx.data(), data.fy.data(), data.fz.data());
    for (int s = data.slotLow; s < data.slotHigh; s++) {
        const int k = sortedOf[s];
        if (k < numParticles) {
            force[4 * k] += data.fx[s];
            force[4 * k + 1] += data.fy[s];
            force[4 * k + 2] += data.fz[s];
        }
    }
    return energy;
}

size_t CpuClusterPairs::getMemoryBytes() const {
    size_t bytes = (slotOf.capacity() + sortedOf.capacity() + type.capacity() + clusterBase.capacity()) * sizeof(int);
    bytes += x.capacityBytes() + y.capacityBytes() + z.capacityBytes() + m.capacityBytes() + dFdrho.capacityBytes();
    for (const ThreadClusters& data : threads)
        bytes += data.pairs.capacity() * sizeof(ClusterPair) + data.rho.capacityBytes() + data.fx.capacityBytes() +
                 data.fy.capacityBytes() + data.fz.capacityBytes();
    return bytes;
}
