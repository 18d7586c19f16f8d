/* The CPU kernel's pair loops compiled for plain x86-64 (or the build's default target); see CpuDensityPassesImpl.h. */

#define CPU_DENSITY_VARIANT passFunctionsGeneric
#define CPU_DENSITY_VARIANT_NAME "generic"
#define CPU_DENSITY_VARIANT_WIDTH 2
#include "CpuDensityPassesImpl.h"
