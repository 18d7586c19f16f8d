#ifndef OPENMM_DENSITY_CUDA_COMPUTE_PRELUDE_H_
#define OPENMM_DENSITY_CUDA_COMPUTE_PRELUDE_H_

/* What OpenMM's CUDA platform puts in front of a common-compute program before NVRTC compiles
 * it, written for TestCudaSource (which compiles the GPU kernel's sources as CUDA on a machine
 * without a GPU).  Learnt from the CUDA context's behaviour (CudaContext::compileProgram and
 * its common/vector headers): the precision's typedefs and USE_*_PRECISION, the common-API
 * macros (KERNEL, GLOBAL, LOCAL, ATOMIC_ADD, SYNC_WARPS, ...), mm_long/mm_ulong, and the
 * vector constructors and arithmetic operators that OpenCL has built in and CUDA lacks.
 * Only what that context defines belongs here: a name defined here and not there would hide
 * an error the test exists to catch. */

#include <string>

namespace DensityTest {

/** The prelude for "single", "mixed" or "double". */
inline std::string cudaComputePrelude(const std::string& precision) {
    bool useDouble = (precision == "double");
    bool mixedDouble = (precision != "single");
    std::string real = useDouble ? "double" : "float";
    std::string mixed = mixedDouble ? "double" : "float";
    std::string text;
    if (useDouble)
        text += "#define USE_DOUBLE_PRECISION\n";
    if (precision == "mixed")
        text += "#define USE_MIXED_PRECISION\n";
    for (const char* n : {"", "2", "3", "4"}) {
        text += "typedef " + real + n + " real" + n + ";\n";
        text += "typedef " + mixed + n + " mixed" + n + ";\n";
    }
    for (const char* n : {"2", "3", "4"}) {
        text += "#define make_real" + std::string(n) + " make_" + real + n + "\n";
        text += "#define make_mixed" + std::string(n) + " make_" + mixed + n + "\n";
    }
    // The math names the context defines per precision.
    const char* functions[][2] = {{"SQRT", "sqrt"}, {"RSQRT", "rsqrt"}, {"EXP", "exp"}, {"LOG", "log"}, {"POW", "pow"},
                                  {"COS", "cos"}, {"SIN", "sin"}, {"TAN", "tan"}, {"ACOS", "acos"}, {"ASIN", "asin"},
                                  {"ATAN", "atan"}, {"ERF", "erf"}, {"ERFC", "erfc"}};
    for (auto& f : functions)
        text += std::string("#define ") + f[0] + " " + f[1] + (useDouble ? "" : "f") + "\n";
    text += std::string("#define RECIP(x) (") + (useDouble ? "1.0" : "1.0f") + "/(x))\n";
    text += R"PRELUDE(
#define KERNEL extern "C" __global__
#define DEVICE __device__
#define LOCAL __shared__
#define LOCAL_ARG
#define GLOBAL
#define RESTRICT __restrict__
#define LOCAL_ID threadIdx.x
#define LOCAL_SIZE blockDim.x
#define GLOBAL_ID (blockIdx.x*blockDim.x+threadIdx.x)
#define GLOBAL_SIZE (blockDim.x*gridDim.x)
#define GROUP_ID blockIdx.x
#define NUM_GROUPS gridDim.x
#define SYNC_THREADS __syncthreads();
#define SYNC_WARPS __syncwarp();
#define MEM_FENCE __threadfence_block();
#define ATOMIC_ADD(dest, value) atomicAdd(dest, value)
#define SUPPORTS_64_BIT_ATOMICS 1
#define SUPPORTS_DOUBLE_PRECISION 1
#define FLT_MAX 3.40282347e+38f
typedef long long mm_long;
typedef unsigned long long mm_ulong;
)PRELUDE";
    // Component-wise arithmetic of the float and double vectors (OpenCL has it built in):
    // vector op vector, vector op scalar, scalar op vector, op=, and unary minus.
    for (std::string scalar : {"float", "double"})
        for (std::string parts : {"xy", "xyz", "xyzw"}) {
            std::string vector = scalar + std::to_string(parts.size());
            // make_<vector>(a.x op b.x, ...): each side a vector's component or a scalar.
            auto components = [&](const std::string& a, bool aVector, const std::string& op, const std::string& b, bool bVector) {
                std::string list;
                for (char c : parts) {
                    std::string left = aVector ? a + "." + c : a, right = bVector ? b + "." + c : b;
                    list += (list.empty() ? "" : ", ") + left + op + right;
                }
                return "make_" + vector + "(" + list + ")";
            };
            std::string head = "inline __device__ " + vector + " operator";
            text += head + "-(" + vector + " a) { return " + components("", false, "-", "a", true) + "; }\n";
            for (std::string op : {"+", "-", "*", "/"}) {
                text += head + op + "(" + vector + " a, " + vector + " b) { return " + components("a", true, op, "b", true) + "; }\n";
                text += head + op + "(" + vector + " a, " + scalar + " b) { return " + components("a", true, op, "b", false) + "; }\n";
                text += head + op + "(" + scalar + " a, " + vector + " b) { return " + components("a", false, op, "b", true) + "; }\n";
                text += "inline __device__ void operator" + op + "=(" + vector + "& a, " + vector + " b) { a = a" + op + "b; }\n";
                text += "inline __device__ void operator" + op + "=(" + vector + "& a, " + scalar + " b) { a = a" + op + "b; }\n";
            }
        }
    return text;
}

} // namespace DensityTest

#endif
