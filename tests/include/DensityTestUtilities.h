#ifndef OPENMM_DENSITY_TEST_UTILITIES_H_
#define OPENMM_DENSITY_TEST_UTILITIES_H_

/* Shared helpers of the C++ tests: plugin loading, assertions, the main() of a test. */

#include "DensityTestTolerances.h"
#include "openmm/OpenMMException.h"
#include "openmm/Platform.h"
#include "openmm/internal/AssertionUtilities.h"
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <exception>
#include <iostream>
#include <string>
#include <vector>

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

/**
 * The platform a platform test runs on, from its command line (as ctest calls it, see
 * tests/CMakeLists.txt):  TestX PLATFORM [PRECISION] [NAME=VALUE ...]
 * e.g. "TestFiniteDifferences Reference", "TestFiniteDifferences OpenCL single".  The
 * precision (the platform's "Precision" property) and any other properties become the
 * platform's default property values, so every Context the test creates on it gets them (as
 * OpenMM's own platform tests set their precision).  A platform that is not there fails.
 */
inline std::string platformFromArguments(int argc, char* argv[]) {
    loadDensityPlugins();
    if (argc < 2)
        throw OpenMM::OpenMMException(std::string("usage: ") + argv[0] + " PLATFORM [PRECISION] [PROPERTY=VALUE ...]");
    std::string name = argv[1];
    std::vector<std::string> available;
    for (int i = 0; i < OpenMM::Platform::getNumPlatforms(); i++)
        available.push_back(OpenMM::Platform::getPlatform(i).getName());
    if (std::find(available.begin(), available.end(), name) == available.end()) {
        std::string list;
        for (const std::string& a : available)
            list += " " + a;
        throw OpenMM::OpenMMException("platform " + name + " is not available (there are:" + list + ")");
    }
    OpenMM::Platform& platform = OpenMM::Platform::getPlatformByName(name);
    for (int k = 2; k < argc; k++) {
        std::string argument = argv[k];
        size_t equals = argument.find('=');
        std::string property = equals == std::string::npos ? "Precision" : argument.substr(0, equals);
        std::string value = equals == std::string::npos ? argument : argument.substr(equals + 1);
        const std::vector<std::string>& names = platform.getPropertyNames();
        if (std::find(names.begin(), names.end(), property) == names.end())
            throw OpenMM::OpenMMException("platform " + name + " has no property " + property);
        platform.setPropertyDefaultValue(property, value);
        std::cout << "platform " << name << ": " << property << " = " << value << std::endl;
    }
    return name;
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

/** main() of a platform test (tests/platforms/): body(platformName) on the platform its command
 * line names; prints "Done" or the failure, returns the exit status. */
#define DENSITY_PLATFORM_TEST_MAIN(body)                                       \
    int main(int argc, char* argv[]) {                                         \
        try {                                                                  \
            std::string platformName = DensityTest::platformFromArguments(argc, argv); \
            body(platformName);                                                \
        }                                                                      \
        catch (const std::exception& e) {                                      \
            std::cout << "exception: " << e.what() << std::endl;               \
            return 1;                                                          \
        }                                                                      \
        std::cout << "Done" << std::endl;                                      \
        return 0;                                                              \
    }

/** main() of a test that is not per platform: run body, print "Done" or the failure, return the exit status. */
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
