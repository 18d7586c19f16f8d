/* Layout stand-in for asmjit, used only with OpenMM installs that were built with Lepton's JIT
 * but ship no asmjit headers (PyPI's OpenMM 8 wheels).
 *
 * Why: lepton/CompiledExpression.h, under LEPTON_USE_JIT, ends the class with an
 * asmjit::JitRuntime held by value.  Compiled without LEPTON_USE_JIT, the class looks smaller to
 * us than it is inside libOpenMM, and every CompiledExpression we hold (a member, a vector
 * element, the value returned by createCompiledExpression()) would be overrun by the library.
 *
 * Why a stand-in is enough: our code never touches the JIT members.  Every constructor, the
 * destructor and the assignment of CompiledExpression are compiled inside libOpenMM, so only
 * sizeof(CompiledExpression) as seen here matters, and it only has to be at least the
 * library's: JitRuntime here reserves far more than asmjit's needs (about 24 bytes in OpenMM
 * 8.6.1), with malloc's alignment.  tests/TestOpenMMVersion.cpp checks that the library writes
 * nothing past sizeof(CompiledExpression).
 *
 * The x86 / ARM names appear only in private member-function declarations of
 * CompiledExpression, which we never call: declarations suffice.
 */
#ifndef OPENMM_DENSITY_ASMJIT_LAYOUT_STANDIN_H_
#define OPENMM_DENSITY_ASMJIT_LAYOUT_STANDIN_H_

namespace asmjit {

class JitRuntime {
    alignas(16) unsigned char reservedForLibOpenMM[512];
};

namespace x86 {
class Compiler;
class Xmm;
} // namespace x86

namespace a64 {
class Compiler;
} // namespace a64

namespace arm {
class Vec;
} // namespace arm

} // namespace asmjit

#endif
