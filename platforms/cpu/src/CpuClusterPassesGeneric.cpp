/* The CPU kernel's cluster-pair loops compiled for generic (clusters of 4); see CpuClusterPassesImpl.h. */

#define CPU_CLUSTER_VARIANT clusterFunctionsGeneric
#define CPU_CLUSTER_VARIANT_NAME "generic"
#define CPU_CLUSTER_WIDTH 4
#include "CpuClusterPassesImpl.h"
