#ifndef OPENMM_CPU_DENSITY_PASSES_H_
#define OPENMM_CPU_DENSITY_PASSES_H_

/* The vectorised pair loops of the CPU kernel, as plain functions on plain arrays (no OpenMM
 * or Lepton types), so that they can be compiled once per instruction set.  Everything is in
 * double precision. */

#include "internal/DensityTableLayout.h"
#include <algorithm>
#include <cstddef>
#include <cstdlib>
#include <memory>
#include <new>
#include <vector>
#if defined(__linux__)
#include <sys/mman.h>
#endif
#ifdef _WIN32
#include <malloc.h>
#endif

namespace DensityPlugin {
namespace CpuDensity {

/** The pair loops' short name for the checked tables' layout (internal/DensityTableLayout.h). */
typedef DensityTableLayout Tables;


/** Particle data in the neighbour list's order (System order for the canonical list). */
struct Particles {
    const double *x, *y, *z;  // positions: as given (canonical list), or shifted into the box the list was built in
    const double* m;          // density weights
    const int* type;          // compact type indices
    const double* shifts;     // 27 periodic image shifts (x, y, z, 0), added to particle i of a pair; 32-byte aligned
    const double* xyzm;       // the same positions and weights as (x, y, z, m) per particle, 32-byte aligned
    const double* box;        // canonical list in a periodic box: ReducedBox::values, each pair's minimum image; else NULL
    int dummy;                // the index of the particle that pads segments (N): never a neighbour
};

/**
 * A periodic box in OpenMM's reduced form for the minimum image of one pair:
 * values = (ax, bx, by, cx, cy, cz, 1/ax, 1/by, 1/cz).
 */
struct ReducedBox {
    double values[9];
};

// The nearest integer to u (ties to even) for |u| < 2^51, by adding and subtracting 1.5 * 2^52:
// plain additions, which every instruction set vectorises (SSE2 has no floor).
inline double nearestInteger(double u) {
    const double magic = 6755399441055744.0;
    return (u + magic) - magic;
}

/**
 * The minimum image of the separation (dx, dy, dz) in the reduced box b (ReducedBox::values),
 * c first, then b, then a, as the Reference kernel does: exact for pairs within a cutoff of at
 * most half the box widths.  The result depends only on the two particles' positions, never on
 * where the neighbour list was built, so the same positions give the same bits.
 */
inline void minimumImage(const double* __restrict b, double& dx, double& dy, double& dz) {
    const double nc = nearestInteger(dz * b[8]);
    dx -= nc * b[3];
    dy -= nc * b[4];
    dz -= nc * b[5];
    const double nb = nearestInteger(dy * b[7]);
    dx -= nb * b[1];
    dy -= nb * b[2];
    const double na = nearestInteger(dx * b[6]);
    dx -= na * b[0];
}

/**
 * A 64-byte aligned array of doubles (for whole-vector loads of table rows and particles).
 * Arrays of 4 MiB or more are aligned to 2 MiB and offered to the kernel as huge pages
 * (madvise; Linux's default "madvise" policy): the pair loops read and write them at random
 * (positions, forces of the neighbours), and with 4 KiB pages a large system's accesses miss
 * the TLB.  resize() keeps the common prefix and zeroes what is new, like std::vector.
 */
class AlignedDoubles {
public:
    void resize(size_t size) {
        if (size == count)
            return;
        const size_t bytes = std::max<size_t>(size, 1) * sizeof(double);
        const size_t alignment = (bytes >= HugeFrom ? HugePage : 64);
        const size_t rounded = (bytes + alignment - 1) / alignment * alignment;
        double* fresh = static_cast<double*>(allocate(alignment, rounded));
#ifdef MADV_HUGEPAGE
        if (alignment == HugePage)
            madvise(fresh, rounded, MADV_HUGEPAGE);
#endif
        const size_t kept = std::min(size, count);
        std::copy(start.get(), start.get() + kept, fresh);
        std::fill(fresh + kept, fresh + size, 0.0);
        start.reset(fresh);
        count = size;
        allocated = rounded;
    }
    double* data() {
        return start.get();
    }
    const double* data() const {
        return start.get();
    }
    double& operator[](size_t i) {
        return start.get()[i];
    }
    const double& operator[](size_t i) const {
        return start.get()[i];
    }
    size_t size() const {
        return count;
    }
    size_t capacityBytes() const {
        return allocated;
    }
private:
    static void* allocate(size_t alignment, size_t bytes) {
        void* memory = nullptr;
#ifdef _WIN32
        memory = _aligned_malloc(bytes, alignment);
#else
        if (posix_memalign(&memory, alignment, bytes) != 0)
            memory = nullptr;
#endif
        if (memory == nullptr)
            throw std::bad_alloc();
        return memory;
    }
    struct Free {
        void operator()(double* p) const {
#ifdef _WIN32
            _aligned_free(p);
#else
            std::free(p);
#endif
        }
    };
    static constexpr size_t HugePage = 2 << 20, HugeFrom = 4 << 20;
    std::unique_ptr<double, Free> start;
    size_t count = 0, allocated = 0;
};

/**
 * Neighbours start..end-1 (indices into the neighbour array) of particle i.  With shift >= 0
 * all are seen through that periodic image shift (an index into Particles::shifts) and the
 * entries are particle indices; with shift = MixedShifts each entry carries its own shift,
 * entry = j | (shift << ShiftBits) (one such segment replaces several for a particle near the
 * faces of the box).  end - start is a multiple of the loops' vector width
 * (PassFunctions::width): the list is padded with a dummy particle (index N, far away, weight 0).
 */
struct Segment {
    int i, shift, start, end;
};
const int MixedShifts = -1;
const int ShiftBits = 27;
const int IndexMask = (1 << ShiftBits) - 1;
/** The shift index of no shift. */
const int NoShift = 13;

/** A listed pair closer than rlo (and within the cutoff): the tables do not cover it. */
struct NearPair {
    int i, j, shift;
};

/**
 * The listed pairs within the cutoff now, segment by segment in the list's order, each segment
 * padded to a multiple of the vector width with the dummy.  neighbors is grown as needed and
 * never cleared or shrunk (entries past the last segment are unspecified).
 */
struct PairsWithin {
    std::vector<Segment> segments;
    std::vector<int> neighbors;
};

/**
 * Pass 1 over a thread's segments: for every listed pair with rlo <= r < rc add m_j f_ij(r) to
 * rho[i] and m_i f_ji(r) to rho[j].  Pairs with r < rlo (within the cutoff) are appended to near
 * for exact evaluation.  On the way it writes the pairs within the cutoff to within, for pass 2.
 * scratch holds at least 9 * (longest segment) doubles.
 *
 * Sums and lanes: rho_i is summed over the pairs within the cutoff in list order, vector lane
 * by lane as if those pairs alone were listed, and pass 2 runs on within: so the lane a pair
 * falls in, and with it the order of every vector sum, is the pair's rank among the pairs
 * within the cutoff, not its place in the list.  With the canonical list (System order,
 * neighbours sorted, each pair's image from its positions) the same positions therefore give
 * the same bits, whenever and from wherever the list was built.
 */
typedef void (*DensityPassFunction)(const Particles& particles, const Tables& tables, const Segment* segments,
                                    int numSegments, const int* neighbors, double* rho, double* scratch,
                                    std::vector<NearPair>& near, PairsWithin& within);
/**
 * Pass 2 over the same pairs: with dFdrho = F'(rho) of every particle, add the pair forces to
 * force (x, y, z and an unused fourth entry per particle) and, if virial is not NULL, each pair's virial r_ij (x) F_ij,
 * shared half and half, to virial (xx, yy, zz, xy, xz, yz per particle).  Returns the sum of
 * phi over the pairs.  Near pairs are skipped.
 */
typedef double (*ForcePassFunction)(const Particles& particles, const Tables& tables, const Segment* segments,
                                    int numSegments, const int* neighbors, const double* dFdrho, double* force,
                                    double* virial, double* scratch);

/**
 * For the neighbour-list build: write to out the j in [from, to), j != exclude, with
 * |(xi, yi, zi) - (x_j, y_j, z_j)|^2 < radius2, in increasing order; returns how many.
 * out has room for to - from entries.
 */
typedef int (*SelectFunction)(const double* x, const double* y, const double* z, int from, int to, double xi, double yi,
                              double zi, double radius2, int exclude, int* out);

struct PassFunctions {
    DensityPassFunction density;
    ForcePassFunction force;
    const char* name;
    int width;  // doubles per vector: segments must be padded to a multiple of it
    SelectFunction select;
};

PassFunctions passFunctionsGeneric();
PassFunctions passFunctionsAvx2();
PassFunctions passFunctionsAvx512();      // explicit AVX-512 loops for one type, else as below
PassFunctions passFunctionsAvx512Auto();  // compiler-vectorised AVX-512 loops only
/** The fastest variant this processor supports, or the one named by the environment variable
 * OPENMM_DENSITY_CPU_ISA (generic, avx2, avx512, avx512-auto) if it is supported. */
PassFunctions selectPassFunctions();

} // namespace CpuDensity
} // namespace DensityPlugin

#endif
