/* The CPU kernel's cluster-pair loops compiled for avx2 (clusters of 4); see CpuClusterPassesImpl.h. */

#define CPU_CLUSTER_VARIANT clusterFunctionsAvx2
#define CPU_CLUSTER_VARIANT_NAME "avx2"
#define CPU_CLUSTER_WIDTH 4
#include "CpuClusterPassesImpl.h"
