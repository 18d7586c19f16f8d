#ifndef OPENMM_DENSITY_TEST_UTILITIES_H_
#define OPENMM_DENSITY_TEST_UTILITIES_H_

/* Shared helpers of the C++ tests: plugin loading, assertions, running a test body. */

#include "openmm/OpenMMException.h"
#include "openmm/Platform.h"
#include "openmm/internal/AssertionUtilities.h"
#include <cmath>
#include <cstdlib>
#include <exception>
#include <iostream>
#include <string>

namespace DensityTest {

/** Load our kernel plugins from the build tree (once per process). */
inline void loadDensityPlugins() {
    static bool loaded = false;
    if (!loaded) {
        // OpenMM's own plugins (CPU, OpenCL) first: C++ programs do not load them by themselves.
        OpenMM::Platform::loadPluginsFromDirectory(OpenMM::Platform::getDefaultPluginsDirectory());
        OpenMM::Platform::loadPluginsFromDirectory(OPENMM_DENSITY_PLUGIN_DIR);
        std::vector<std::string> failures = OpenMM::Platform::getPluginLoadFailures();
        for (const std::string& failure : failures)
            std::cerr << "plugin load failure: " << failure << std::endl;
        loaded = true;
    }
}

/** Platforms a test body runs on: Reference always, CPU when it exists, or the one named by
 * the environment variable OPENMM_DENSITY_TEST_PLATFORM. */
inline std::vector<std::string> testPlatforms() {
    loadDensityPlugins();
    const char* only = std::getenv("OPENMM_DENSITY_TEST_PLATFORM");
    if (only != NULL)
        return std::vector<std::string>(1, std::string(only));
    std::vector<std::string> names;
    for (int i = 0; i < OpenMM::Platform::getNumPlatforms(); i++) {
        std::string name = OpenMM::Platform::getPlatform(i).getName();
        if (name == "Reference" || name == "CPU")
            names.push_back(name);
    }
    return names;
}

/** Assert that running body throws an OpenMMException whose message contains text. */
template <class Body>
void assertThrowsWith(Body body, const std::string& text, const std::string& what) {
    try {
        body();
    }
    catch (const OpenMM::OpenMMException& e) {
        std::string message = e.what();
        if (message.find(text) == std::string::npos)
            throw OpenMM::OpenMMException("for " + what + " expected a message containing '" + text + "', got: " + message);
        return;
    }
    throw OpenMM::OpenMMException("for " + what + " expected an OpenMMException, none was thrown");
}

/** Relative difference, safe at zero. */
inline double relativeDifference(double a, double b) {
    double scale = std::max(std::fabs(a), std::fabs(b));
    return scale == 0 ? 0 : std::fabs(a - b) / scale;
}

} // namespace DensityTest

/** main() of a test: run body, print "Done" or the failure, return the exit status. */
#define DENSITY_TEST_MAIN(body)                                        \
    int main() {                                                       \
        try {                                                          \
            DensityTest::loadDensityPlugins();                         \
            body();                                                    \
        }                                                              \
        catch (const std::exception& e) {                              \
            std::cout << "exception: " << e.what() << std::endl;       \
            return 1;                                                  \
        }                                                              \
        std::cout << "Done" << std::endl;                              \
        return 0;                                                      \
    }

#endif
