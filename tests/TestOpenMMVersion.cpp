/* Which OpenMM this build runs against, and whether our view of its classes matches it.
 *
 * 1. Platform::getOpenMMVersion() of the libOpenMM loaded at run time must be the version
 *    CMake found when it configured this build (OPENMM_DENSITY_OPENMM_VERSION, asked from the
 *    library then): a test binary picking up another OpenMM (Debian's 7.7 instead of the
 *    wheel's 8.6.1, or the reverse) fails here instead of passing silently.
 * 2. OpenMM's own platforms come from the same install: the CPU platform is there.
 * 3. Lepton::CompiledExpression as compiled here must be at least as large as libOpenMM's:
 *    its constructors run inside the library, and if the library writes past
 *    sizeof(CompiledExpression) every CompiledExpression we hold is overrun (PyPI's wheels are
 *    built with Lepton's JIT but ship no asmjit headers; see cmake/lepton-jit-layout).
 */

#include "DensityTestUtilities.h"
#include "internal/OpenMMVersionCompat.h"
#include "lepton/CompiledExpression.h"
#include "lepton/ParsedExpression.h"
#include "lepton/Parser.h"
#include "openmm/Platform.h"
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <dlfcn.h>
#include <iostream>
#include <new>
#include <string>
#include <vector>

using namespace OpenMM;
using namespace std;

static string libraryOf(const void* address) {
    Dl_info info;
    if (dladdr(address, &info) == 0 || info.dli_fname == NULL)
        return "(unknown)";
    return info.dli_fname;
}

static void testVersionIsTheConfiguredOne() {
    const string running = Platform::getOpenMMVersion();
    const string configured = OPENMM_DENSITY_OPENMM_VERSION;
    cout << "OpenMM " << running << " from " << libraryOf((const void*) &Platform::getOpenMMVersion)
         << " (configured for " << configured << ")" << endl;
    if (running != configured)
        throw OpenMMException("this build was configured for OpenMM " + configured +
                              " but runs against OpenMM " + running);
    // The compat header's switch agrees with the library's own version.
    const string majorMinor = to_string(OPENMM_DENSITY_OPENMM_VERSION_MAJOR) + "." +
                              to_string(OPENMM_DENSITY_OPENMM_VERSION_MINOR);
    if (running.compare(0, majorMinor.size(), majorMinor) != 0)
        throw OpenMMException("OPENMM_DENSITY_OPENMM_VERSION_MAJOR/MINOR (" + majorMinor +
                              ") disagree with the library's version " + running);
}

static void testOpenMMPlatformsFromTheSameInstall() {
    Platform& cpu = Platform::getPlatformByName("CPU");     // throws if OpenMM's CPU plugin is missing
    ASSERT_EQUAL(string("CPU"), cpu.getName());
    Platform& reference = Platform::getPlatformByName("Reference");
    ASSERT_EQUAL(string("Reference"), reference.getName());
}

/* Construct CompiledExpressions (inside libOpenMM) in buffers filled with a pattern, and
 * look for bytes changed past sizeof(CompiledExpression).  The default constructor comes first,
 * in a buffer: any CompiledExpression on our stack would already be overrun if the sizes disagree. */
static void assertUntouchedPastOurSize(const vector<unsigned char>& buffer, unsigned char pattern, const string& what) {
    for (size_t i = sizeof(Lepton::CompiledExpression); i < buffer.size(); i++)
        if (buffer[i] != pattern)
            throw OpenMMException("libOpenMM's " + what + " writes byte " + to_string(i) + " of a CompiledExpression, "
                                  "whose size as compiled here is " + to_string(sizeof(Lepton::CompiledExpression)) +
                                  ": the Lepton JIT setting (LEPTON_USE_JIT, cmake/lepton-jit-layout) does not match the library's");
}

static void testCompiledExpressionFitsOurLayout() {
    const size_t bufferSize = sizeof(Lepton::CompiledExpression) + 4096;
    const unsigned char patterns[] = {0x00, 0xff, 0x5a};
    for (unsigned char pattern : patterns) {
        vector<unsigned char> buffer(bufferSize, pattern);
        Lepton::CompiledExpression* empty = new (buffer.data()) Lepton::CompiledExpression();
        assertUntouchedPastOurSize(buffer, pattern, "default constructor");
        empty->~CompiledExpression();
    }
    Lepton::ParsedExpression parsed = Lepton::Parser::parse("x*x+sin(y)+2");
    Lepton::CompiledExpression source = parsed.createCompiledExpression();
    for (unsigned char pattern : patterns) {
        vector<unsigned char> copyBuffer(bufferSize, pattern), assignBuffer(bufferSize, pattern);
        Lepton::CompiledExpression* copy = new (copyBuffer.data()) Lepton::CompiledExpression(source);
        assertUntouchedPastOurSize(copyBuffer, pattern, "copy constructor");
        copy->getVariableReference("x") = 3.0;
        copy->getVariableReference("y") = 0.5;
        ASSERT_EQUAL_TOL(9.0 + sin(0.5) + 2.0, copy->evaluate(), 1e-14);
        Lepton::CompiledExpression* assigned = new (assignBuffer.data()) Lepton::CompiledExpression();
        *assigned = *copy;     // (assignment recompiles: variables start again at 0)
        assertUntouchedPastOurSize(assignBuffer, pattern, "assignment");
        assigned->getVariableReference("x") = 1.5;
        ASSERT_EQUAL_TOL(2.25 + 2.0, assigned->evaluate(), 1e-14);
        copy->~CompiledExpression();
        assigned->~CompiledExpression();
    }
    // And a vector of them, as the model holds its derivatives.
    vector<Lepton::CompiledExpression> many(5, source);
    for (int i = 0; i < 5; i++) {
        many[i].getVariableReference("x") = i;
        many[i].getVariableReference("y") = 0.0;
    }
    for (int i = 0; i < 5; i++)
        ASSERT_EQUAL_TOL(i * i + 2.0, many[i].evaluate(), 1e-14);
}

static void run() {
    testVersionIsTheConfiguredOne();
    testOpenMMPlatformsFromTheSameInstall();
    testCompiledExpressionFitsOurLayout();
}

DENSITY_TEST_MAIN(run)
