/* The CPU kernel's cluster-pair loops compiled for avx512, with clusters of 4: clusters of 8
 * filled fewer of their lanes and ran slower (benchmarks/README.md); see CpuClusterPassesImpl.h. */

#define CPU_CLUSTER_VARIANT clusterFunctionsAvx512
#define CPU_CLUSTER_VARIANT_NAME "avx512"
#define CPU_CLUSTER_WIDTH 4
#include "CpuClusterPassesImpl.h"
