/* The CPU kernel's pair loops compiled for avx2; see CpuDensityPassesImpl.h. */

#define CPU_DENSITY_VARIANT passFunctionsAvx2
#define CPU_DENSITY_VARIANT_NAME "avx2"
#define CPU_DENSITY_VARIANT_WIDTH 4
#include "CpuDensityPassesImpl.h"
