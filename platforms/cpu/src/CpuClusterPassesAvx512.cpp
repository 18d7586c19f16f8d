/* The CPU kernel's cluster-pair loops compiled for avx512 (clusters of 8); see CpuClusterPassesImpl.h. */

#define CPU_CLUSTER_VARIANT clusterFunctionsAvx512
#define CPU_CLUSTER_VARIANT_NAME "avx512"
#define CPU_CLUSTER_WIDTH 8
#include "CpuClusterPassesImpl.h"
