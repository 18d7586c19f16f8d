/* Hoover's two-dimensional SPH drop, relaxed with damped dynamics.
 *
 * A hexagonal patch of 217 particles (n = 8 shells around a centre particle) on a
 * triangular lattice of number density 1 is given small random displacements and left to
 * relax under the smooth-particle energy
 *
 *     E = sum_i (rho_i - 1)^2 / 2  +  sum_{i<j} w(r_ij; h = 1),
 *     rho_i = sum_j w(r_ij; h = 5)        (Lucy's 2D kernel, self term included)
 *
 * with a friction force -gamma m v.  The drop pulls itself round: SPH has an artificial
 * surface tension (W. G. Hoover, Physica A 260 (1998) 244).  Units are reduced: nm for
 * length, kJ/mol for energy, amu for mass.
 *
 *     drop2d [--platform NAME] [--time T] [--quiet]
 *
 * The program checks what it can check about its own result (energy decreases under
 * friction; the energy splits exactly into sum_i F(rho_i) from getDensities() and an
 * independent pair sum; the motion stays in the plane) and exits non-zero if a check fails.
 */

#include "CustomDensityForce.h"
#include "OpenMM.h"
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <iostream>
#include <random>
#include <string>
#include <vector>

using namespace OpenMM;
using DensityPlugin::CustomDensityForce;

namespace {

/** Load OpenMM's own platform plugins, then ours from the first folder that has them:
 * $OPENMM_DENSITY_PLUGIN_DIR, the build tree, the install folder. */
void loadPlugins() {
    Platform::loadPluginsFromDirectory(Platform::getDefaultPluginsDirectory());
    std::vector<std::string> folders;
    const char* fromEnvironment = std::getenv("OPENMM_DENSITY_PLUGIN_DIR");
    if (fromEnvironment != NULL && fromEnvironment[0] != '\0')
        folders.push_back(fromEnvironment);
#ifdef OPENMM_DENSITY_PLUGIN_DIR
    folders.push_back(OPENMM_DENSITY_PLUGIN_DIR);
#endif
#ifdef OPENMM_DENSITY_INSTALLED_PLUGIN_DIR
    folders.push_back(OPENMM_DENSITY_INSTALLED_PLUGIN_DIR);
#endif
    for (const std::string& folder : folders) {
        std::vector<std::string> loaded = Platform::loadPluginsFromDirectory(folder);
        if (!loaded.empty()) {
            std::printf("loaded %d openmm-density plugin(s) from %s\n", (int) loaded.size(), folder.c_str());
            return;
        }
    }
    std::printf("warning: no openmm-density plugins found (looked in");
    for (const std::string& folder : folders)
        std::printf(" %s", folder.c_str());
    std::printf(")\n");
    for (const std::string& failure : Platform::getPluginLoadFailures())
        std::printf("  plugin load failure: %s\n", failure.c_str());
}

/** A hexagonal patch of the triangular lattice with spacing a: 1 + 3n(n+1) points. */
std::vector<Vec3> hexagonalPatch(int n, double a) {
    std::vector<Vec3> points;
    for (int j = -n; j <= n; j++)
        for (int i = -n; i <= n; i++)
            if (std::abs(i + j) <= n)
                points.push_back(Vec3((i + 0.5 * j) * a, j * 0.5 * std::sqrt(3.0) * a, 0.0));
    return points;
}

struct Energies {
    double potential, kinetic;
};

Energies energies(Context& context) {
    State state = context.getState(State::Energy, false, 1 << 0);
    Energies e = {state.getPotentialEnergy(), state.getKineticEnergy()};
    return e;
}

} // namespace

int main(int argc, char* argv[]) {
    std::string platformName;
    double totalTime = 200.0;
    bool quiet = false;
    for (int i = 1; i < argc; i++) {
        if (std::strcmp(argv[i], "--platform") == 0 && i + 1 < argc)
            platformName = argv[++i];
        else if (std::strcmp(argv[i], "--time") == 0 && i + 1 < argc)
            totalTime = std::atof(argv[++i]);
        else if (std::strcmp(argv[i], "--quiet") == 0)
            quiet = true;
        else {
            std::fprintf(stderr, "usage: %s [--platform NAME] [--time T] [--quiet]\n", argv[0]);
            return 2;
        }
    }
    try {
        loadPlugins();

        // ---- the drop ----
        const int shells = 8;
        const double a = std::sqrt(2.0 / std::sqrt(3.0));  // triangular lattice of number density 1
        const double h = 5.0, hPair = 1.0;
        const double gamma = 0.1, dt = 0.05;
        std::vector<Vec3> positions = hexagonalPatch(shells, a);
        const int numParticles = (int) positions.size();   // 1 + 3n(n+1) = 217
        std::mt19937 random(1998);
        for (Vec3& p : positions)
            for (int k = 0; k < 2; k++)
                p[k] += 0.05 * a * (2.0 * (random() / 4294967296.0) - 1.0);

        System system;
        CustomDensityForce* force = new CustomDensityForce();
        force->setEmbeddingFunction("0.5*(rho-1)^2");
        force->setDensityFunction("lucy2d(r,5)");
        force->setPairFunction("lucy2d(r,1)");
        force->setNonbondedMethod(CustomDensityForce::CutoffNonPeriodic);
        force->setCutoffDistance(h);
        force->setIncludeSelfDensity(true);
        force->setForceGroup(0);
        // The pair part alone, written out by hand with OpenMM's CustomNonbondedForce, in a
        // group of its own that the integrator never asks for: it only splits the energy.
        CustomNonbondedForce* pairCheck = new CustomNonbondedForce("c*(1+3*r)*(1-r)^3; c=5/3.141592653589793");
        pairCheck->setNonbondedMethod(CustomNonbondedForce::CutoffNonPeriodic);
        pairCheck->setCutoffDistance(hPair);
        pairCheck->setForceGroup(1);
        for (int i = 0; i < numParticles; i++) {
            system.addParticle(1.0);
            force->addParticle();
            pairCheck->addParticle(std::vector<double>());
        }
        system.addForce(force);
        system.addForce(pairCheck);

        // Velocity Verlet with exact friction half-steps, forces of group 0 only, z held at 0.
        CustomIntegrator integrator(dt);
        integrator.addGlobalVariable("gamma", gamma);
        integrator.addPerDofVariable("mask", 0.0);
        integrator.addComputePerDof("v", "mask*(v*exp(-0.5*gamma*dt) + 0.5*dt*f0/m)");
        integrator.addComputePerDof("x", "x + dt*v");
        integrator.addComputePerDof("v", "mask*(v + 0.5*dt*f0/m)*exp(-0.5*gamma*dt)");

        Context* contextPointer;
        if (platformName.empty())
            contextPointer = new Context(system, integrator);
        else
            contextPointer = new Context(system, integrator, Platform::getPlatformByName(platformName));
        Context& context = *contextPointer;
        context.setPositions(positions);
        integrator.setPerDofVariableByName("mask", std::vector<Vec3>(numParticles, Vec3(1, 1, 0)));

        std::printf("Hoover's 2D SPH drop: N = %d, lattice spacing %.4f, h = %g, pair h = %g, "
                    "gamma = %g, dt = %g, t = %g, platform %s\n",
                    numParticles, a, h, hPair, gamma, dt, totalTime, context.getPlatform().getName().c_str());
        const Energies initial = energies(context);
        const double initialTotal = initial.potential + initial.kinetic;
        const int totalSteps = (int) std::lround(totalTime / dt);
        const int reports = 10;
        std::printf("%8s %12s %14s %14s\n", "time", "steps", "PE/N", "KE/N");
        std::printf("%8.1f %12d %14.8f %14.3e\n", 0.0, 0, initial.potential / numParticles, initial.kinetic / numParticles);
        auto start = std::chrono::steady_clock::now();
        int done = 0;
        bool decreasing = true;
        double previousTotal = initialTotal;
        for (int r = 1; r <= reports; r++) {
            int target = (int) ((long long) totalSteps * r / reports);
            integrator.step(target - done);
            done = target;
            Energies e = energies(context);
            double total = e.potential + e.kinetic;
            if (total > previousTotal + 1e-9 * std::fabs(previousTotal))
                decreasing = false;
            previousTotal = total;
            if (!quiet)
                std::printf("%8.1f %12d %14.8f %14.3e\n", done * dt, done, e.potential / numParticles, e.kinetic / numParticles);
        }
        double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();

        // ---- result ----
        State state = context.getState(State::Positions | State::Energy, false, 1 << 0);
        const double total = state.getPotentialEnergy();
        const double kinetic = state.getKineticEnergy();
        const double pairPart = context.getState(State::Energy, false, 1 << 1).getPotentialEnergy();
        std::vector<double> rho = force->getDensities(context);
        double manyBody = 0.0;
        for (double value : rho)
            manyBody += 0.5 * (value - 1.0) * (value - 1.0);
        const std::vector<Vec3>& x = state.getPositions();
        Vec3 centre;
        double maxZ = 0.0;
        for (const Vec3& p : x) {
            centre += p / numParticles;
            maxZ = std::max(maxZ, std::fabs(p[2]));
        }
        double gyration2 = 0.0, centreRho = 0.0, nearest = 1e300;
        for (int i = 0; i < numParticles; i++) {
            Vec3 d = x[i] - centre;
            gyration2 += d.dot(d) / numParticles;
            double dist = std::sqrt(d.dot(d));
            if (dist < nearest) {
                nearest = dist;
                centreRho = rho[i];
            }
        }
        const double rhoMin = *std::min_element(rho.begin(), rho.end());
        const double rhoMax = *std::max_element(rho.begin(), rho.end());
        std::printf("\nFinal state after t = %g (%d steps, %.1f s):\n", done * dt, done, seconds);
        std::printf("  potential energy per particle  %.8f\n", total / numParticles);
        std::printf("    many-body  sum F(rho_i)/N    %.8f   (from getDensities)\n", manyBody / numParticles);
        std::printf("    pair       sum phi(r_ij)/N   %.8f   (CustomNonbondedForce, h = 1)\n", pairPart / numParticles);
        std::printf("  kinetic energy per particle    %.3e\n", kinetic / numParticles);
        std::printf("  density: centre %.5f, min %.5f, max %.5f\n", centreRho, rhoMin, rhoMax);
        std::printf("  radius of the equivalent uniform disc sqrt(2) R_g = %.4f (area/pi at density 1: %.4f)\n",
                    std::sqrt(2.0 * gyration2), std::sqrt(numParticles / M_PI));

        // ---- checks ----
        bool ok = true;
        const double splitError = std::fabs(total - (manyBody + pairPart)) / numParticles;
        if (splitError > 1e-6) {
            std::printf("CHECK FAILED: E != sum F(rho_i) + pair sum (difference %.3e per particle)\n", splitError);
            ok = false;
        }
        if (!(total + kinetic < initialTotal) || !decreasing) {
            std::printf("CHECK FAILED: the energy did not decrease steadily under friction (%.8f -> %.8f per particle)\n",
                        initialTotal / numParticles, (total + kinetic) / numParticles);
            ok = false;
        }
        if (maxZ != 0.0) {
            std::printf("CHECK FAILED: particles left the plane (max |z| = %.3e)\n", maxZ);
            ok = false;
        }
        if (!std::isfinite(total) || !std::isfinite(kinetic)) {
            std::printf("CHECK FAILED: energy is not finite\n");
            ok = false;
        }
        std::printf("%s\n", ok ? "All checks passed." : "Some checks FAILED.");
        delete contextPointer;
        return ok ? 0 : 1;
    }
    catch (const std::exception& e) {
        std::printf("error: %s\n", e.what());
        return 1;
    }
}
