/*
 * Definitions shared by the CustomDensityForce device programs (OpenMM's common compute
 * language: the same text compiles as OpenCL and as CUDA).
 *
 * Sums that many threads add to (rho_i, forces, per-particle virials) are 64-bit fixed-point
 * integers with 2^32 units per unit, as OpenMM's own force buffer: integer atomics are exact
 * and associative, so the result does not depend on the order the threads run in.
 */

#define DENSITY_FIXED_SCALE ((mixed) 4294967296.0)
/* Rounded to nearest (a plain cast truncates: a bias of half a unit per add). */
#define DENSITY_TO_FIXED(x) ((mm_ulong) ((mm_long) ((x)*DENSITY_FIXED_SCALE+((x) < 0 ? (mixed) -0.5 : (mixed) 0.5))))
#define DENSITY_FROM_FIXED(x) (((mixed) ((mm_long) (x)))/DENSITY_FIXED_SCALE)

/* rho_i has its own scale: 2^40 in double precision (resolution 1e-12, densities up to 8e6),
 * OpenMM's 2^32 otherwise (float pair terms are coarser than that anyway). */
#ifdef USE_DOUBLE_PRECISION
#define DENSITY_RHO_SCALE ((mixed) 1099511627776.0)
#else
#define DENSITY_RHO_SCALE DENSITY_FIXED_SCALE
#endif
#define DENSITY_RHO_TO_FIXED(x) ((mm_ulong) ((mm_long) ((x)*DENSITY_RHO_SCALE+((x) < 0 ? (mixed) -0.5 : (mixed) 0.5))))
#define DENSITY_RHO_FROM_FIXED(x) (((mixed) ((mm_long) (x)))/DENSITY_RHO_SCALE)
/* The |rho| the sums hold: 2^62 units, half their range, so that the parts of many tiles add
 * up without wrapping (4.2e6 in double precision, 1.1e9 otherwise).  A part or a total
 * beyond it is reported with the non-finite densities: a wrapped sum would be a silent,
 * wrong, finite density. */
#define DENSITY_RHO_LIMIT (((mixed) 4611686018427387904.0)/DENSITY_RHO_SCALE)
#define DENSITY_RHO_IN_RANGE(x) (fabs((mixed) (x)) < DENSITY_RHO_LIMIT)

/* Atoms per block and per side of a tile. */
#define DENSITY_TILE 32

/* The smallest particle index reported in a status slot (first non-finite value). */
#ifdef __CUDA_ARCH__
#define DENSITY_ATOMIC_MIN(dest, value) atomicMin(dest, value)
#else
#define DENSITY_ATOMIC_MIN(dest, value) atomic_min(dest, value)
#endif

/* Finiteness by the exponent bits: OpenMM compiles OpenCL with -cl-fast-relaxed-math,
 * under which isfinite() may be assumed true (or folded arbitrarily). */
#ifdef __CUDA_ARCH__
#define DENSITY_FLOAT_FINITE(x) ((__float_as_uint(x) & 0x7f800000U) != 0x7f800000U)
#define DENSITY_DOUBLE_FINITE(x) ((((unsigned long long) __double_as_longlong(x)) & 0x7ff0000000000000ULL) != 0x7ff0000000000000ULL)
#else
#define DENSITY_FLOAT_FINITE(x) ((as_uint(x) & 0x7f800000U) != 0x7f800000U)
#define DENSITY_DOUBLE_FINITE(x) ((as_ulong(x) & 0x7ff0000000000000UL) != 0x7ff0000000000000UL)
#endif
#ifdef USE_DOUBLE_PRECISION
#define REAL_IS_FINITE(x) DENSITY_DOUBLE_FINITE(x)
#else
#define REAL_IS_FINITE(x) DENSITY_FLOAT_FINITE(x)
#endif
#if defined(USE_DOUBLE_PRECISION) || defined(USE_MIXED_PRECISION)
#define MIXED_IS_FINITE(x) DENSITY_DOUBLE_FINITE(x)
#else
#define MIXED_IS_FINITE(x) DENSITY_FLOAT_FINITE(x)
#endif

/* Status slots written on the device and read back once per evaluation. */
#define STATUS_NUM_BLOCK_PAIRS 0
#define STATUS_BAD_DENSITY 1
#define STATUS_BAD_EMBEDDING 2
#define STATUS_BAD_PAIR 3
#define STATUS_BAD_POSITION 4
#define STATUS_BAD_TABLE 5
/* Set when some atom moved more than half the skin since the candidate block pairs were
 * built: the host builds them again and repeats the evaluation. */
#define STATUS_MOVED 6
/* The serial walk's per-tile pair lists (densityTilesSerial.cc), on the evaluation that builds
 * them: the pairs listed (or wanted, when they did not fit), and whether they did not fit. */
#define STATUS_TILE_PAIRS 7
#define STATUS_LIST_OVERFLOW 8
#define STATUS_SIZE 9
#define STATUS_NONE 2147483647
/* Nothing of this evaluation may be added anywhere: the block-pair list or the tile pair
 * lists overflowed, or the candidates are stale.  Every pass checks it first. */
#define DENSITY_SKIP_EVALUATION(status, maxBlockPairs) \
    ((status)[STATUS_NUM_BLOCK_PAIRS] > (maxBlockPairs) || (status)[STATUS_MOVED] != 0 || (status)[STATUS_LIST_OVERFLOW] != 0)

/* From STATUS_SIZE on, two slots per table t: how many evaluations of an EAM table fell outside
 * the range its observer watches (STATUS_SIZE+2t: LAMMPS' "density above the table" count),
 * and one such argument as the bits of a float (STATUS_SIZE+2t+1), for the host to report. */
#ifdef __CUDA_ARCH__
#define DENSITY_FLOAT_BITS(x) __float_as_int(x)
#else
#define DENSITY_FLOAT_BITS(x) as_int(x)
#endif

#ifdef USE_PERIODIC
/* Minimum image of a displacement in OpenMM's reduced triclinic form (a along x, b in the
 * xy plane): subtracting c, then b, then a leaves each of |dz|, |dy|, |dx| at most half of
 * cz, by, ax, which is the nearest image whenever the cutoff is at most half of each. */
#define DENSITY_WRAP(d) { \
    real wrapC = floor((d).z*invBoxSize.z+(real) 0.5); \
    (d).x -= wrapC*boxVecZ.x; (d).y -= wrapC*boxVecZ.y; (d).z -= wrapC*boxVecZ.z; \
    real wrapB = floor((d).y*invBoxSize.y+(real) 0.5); \
    (d).x -= wrapB*boxVecY.x; (d).y -= wrapB*boxVecY.y; \
    real wrapA = floor((d).x*invBoxSize.x+(real) 0.5); \
    (d).x -= wrapA*boxVecX.x; }
#else
#define DENSITY_WRAP(d)
#endif

/* Every program takes the box (unused without periodic boundaries). */
#define DENSITY_BOX_ARGS real4 boxSize, real4 invBoxSize, real4 boxVecX, real4 boxVecY, real4 boxVecZ
#define DENSITY_BOX_NAMES boxSize, invBoxSize, boxVecX, boxVecY, boxVecZ

/* An EAM table (PiecewiseCubicFunction), as evaluatePiecewiseCubic in
 * openmmapi/include/internal/PiecewiseCubicFunction.h: interval k holds c0..c3 in the
 * fraction t of the interval; u = (x-origin)/dx + 1, m = int(u) held to [1, n],
 * t = min(u-m, 1); zero from zeroFrom on; linear growth beyond linearFrom.  Returns the value
 * (derivative = 0) or d/dx (derivative = 1). */
DEVICE mixed densityCubic(GLOBAL const mixed* RESTRICT c, int numIntervals, mixed origin, mixed inverseSpacing,
        mixed zeroFrom, mixed linearFrom, mixed x, int derivative) {
    if (!(x < zeroFrom))
        return 0;
    mixed u = (x-origin)*inverseSpacing+1;
    int m = (int) u;
    m = (m < 1 ? 1 : (m > numIntervals ? numIntervals : m));
    mixed t = u-m;
    t = (t < 1 ? t : (mixed) 1);
    GLOBAL const mixed* a = c+4*(m-1);
    mixed slope = (a[1]+t*(2*a[2]+3*t*a[3]))*inverseSpacing;
    if (derivative)
        return slope;
    mixed value = a[0]+t*(a[1]+t*(a[2]+t*a[3]));
    if (x > linearFrom)
        value += slope*(x-linearFrom);
    return value;
}
