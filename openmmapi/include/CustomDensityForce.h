#ifndef OPENMM_CUSTOM_DENSITY_FORCE_H_
#define OPENMM_CUSTOM_DENSITY_FORCE_H_

/* openmm-density: a density-dependent many-body force for OpenMM.
 * Licensed under the MIT licence (see LICENSE). */

#include "openmm/Context.h"
#include "openmm/Force.h"
#include "openmm/TabulatedFunction.h"
#include "internal/windowsExportDensity.h"
#include <map>
#include <string>
#include <utility>
#include <vector>

namespace DensityPlugin {

/**
 * CustomDensityForce implements a density-dependent many-body energy
 *
 *     E = sum_i F_{t_i}(rho_i, m_i)  +  sum_{i<j} phi_{t_i t_j}(r_ij)
 *     rho_i = [self ? m_i f_{t_i t_i}(0) : 0] + sum_{j != i, r_ij < rc} m_j f_{t_i t_j}(r_ij)
 *
 * where t_i is a particle's integer type (species) and m_i its density weight.
 * This one form is both
 *
 *  - the embedded-atom method (EAM) of metals physics: F is the embedding energy,
 *    f the electron-density contribution of a neighbour and phi the pair potential
 *    (weights m = 1); and
 *  - inviscid smooth-particle hydrodynamics (SPH) with a specific internal energy
 *    e(rho): choose F = m e(rho), f = w(r) a smoothing kernel and m the particle
 *    masses.  W. G. Hoover (Physica A 260 (1998) 244) showed that the two give the
 *    same equations of motion.
 *
 * The three functions are algebraic expressions with the syntax of OpenMM's Custom*Force
 * classes (they are parsed and differentiated by Lepton, OpenMM's own expression library):
 *
 *  - the <b>embedding function</b> F may use the variables <tt>rho</tt> (the particle's
 *    density) and <tt>m</tt> (the particle's own weight);
 *  - the <b>density function</b> f and the <b>pair function</b> phi may use <tt>r</tt>,
 *    the distance between the two particles (nm).
 *
 * All three may use global parameters (addGlobalParameter(), changeable with
 * Context::setParameter()), tabulated functions (addTabulatedFunction()), OpenMM's
 * built-in functions, and eight built-in smoothing kernels, each normalised to unit
 * integral over the plane (2d) or space (3d) and zero for r >= h:
 *
 *  - <tt>lucy2d(r,h)</tt>, <tt>lucy3d(r,h)</tt>: Lucy's kernel (1 + 3q)(1 - q)^3, q = r/h
 *  - <tt>monaghan2d(r,h)</tt>, <tt>monaghan3d(r,h)</tt>: the cubic B-spline with support h
 *  - <tt>quartic2d(r,h)</tt>, <tt>quartic3d(r,h)</tt>: the embedded-atom weight (1 - q^2)^2
 *  - <tt>wendland2d(r,h)</tt>, <tt>wendland3d(r,h)</tt>: Wendland's C2 kernel
 *
 * Functions can be given for every type at once (type -1, the default) or for specific
 * types; a specific setting overrides the general one.  The density function is not
 * symmetric: f(typeI, typeJ) is the contribution of a particle of type typeJ to the
 * density at a particle of type typeI.  The pair function is symmetric.  A pair function
 * that is never set is zero.  Every type carried by a particle must have an embedding
 * function and a density function for every pair of types present.
 *
 * Energies are in kJ/mol, distances in nm; the density has whatever units the density
 * function gives it.  Forces are the exact negative gradient of E.
 */
class OPENMM_EXPORT_DENSITY CustomDensityForce : public OpenMM::Force {
public:
    /** How interactions are cut off and whether periodic boundary conditions apply. */
    enum NonbondedMethod {
        /** Every pair of particles interacts; no periodic boundary conditions. */
        NoCutoff = 0,
        /** Pairs farther apart than the cutoff do not interact; no periodic boundary conditions. */
        CutoffNonPeriodic = 1,
        /** Periodic boundary conditions (minimum image) with a cutoff of at most half the box. */
        CutoffPeriodic = 2
    };
    /** Create a CustomDensityForce with no particles and no functions. */
    CustomDensityForce();
    ~CustomDensityForce();

    /** Set the embedding function F(rho, m) for particles of one type (-1 = every type). */
    void setEmbeddingFunction(const std::string& expression, int type = -1);
    /** Get the embedding function that applies to a type ("" if none).  With type = -1,
     * the general one. */
    std::string getEmbeddingFunction(int type = -1) const;
    /** Set the density function f(r): the contribution of a particle of type typeJ to the
     * density at a particle of type typeI (-1 = any type). */
    void setDensityFunction(const std::string& expression, int typeI = -1, int typeJ = -1);
    /** Get the density function that applies to (typeI, typeJ) ("" if none). */
    std::string getDensityFunction(int typeI = -1, int typeJ = -1) const;
    /** Set the pair function phi(r) between particles of types typeI and typeJ (symmetric;
     * -1 = any type). */
    void setPairFunction(const std::string& expression, int typeI = -1, int typeJ = -1);
    /** Get the pair function that applies to (typeI, typeJ) ("" if none, meaning zero). */
    std::string getPairFunction(int typeI = -1, int typeJ = -1) const;

    /** The (type, expression) settings of the embedding function, general one (-1) included. */
    std::vector<std::pair<int, std::string> > getEmbeddingFunctionSettings() const;
    /** The ((typeI, typeJ), expression) settings of the density function. */
    std::vector<std::pair<std::pair<int, int>, std::string> > getDensityFunctionSettings() const;
    /** The ((typeI, typeJ), expression) settings of the pair function (typeI <= typeJ; -1, meaning any, second). */
    std::vector<std::pair<std::pair<int, int>, std::string> > getPairFunctionSettings() const;

    /** Add a global parameter that expressions may use.  @return its index */
    int addGlobalParameter(const std::string& name, double defaultValue);
    int getNumGlobalParameters() const;
    const std::string& getGlobalParameterName(int index) const;
    void setGlobalParameterName(int index, const std::string& name);
    double getGlobalParameterDefaultValue(int index) const;
    void setGlobalParameterDefaultValue(int index, double defaultValue);

    /** Request the derivative of the energy with respect to a global parameter; read it
     * with State::getEnergyParameterDerivatives(). */
    void addEnergyParameterDerivative(const std::string& name);
    int getNumEnergyParameterDerivatives() const;
    const std::string& getEnergyParameterDerivativeName(int index) const;

    /** Add a tabulated function that expressions may call by name.  The force takes
     * ownership of the function.  @return its index */
    int addTabulatedFunction(const std::string& name, OpenMM::TabulatedFunction* function);
    int getNumTabulatedFunctions() const;
    const OpenMM::TabulatedFunction& getTabulatedFunction(int index) const;
    OpenMM::TabulatedFunction& getTabulatedFunction(int index);
    const std::string& getTabulatedFunctionName(int index) const;

    /** Add a particle of a type (>= 0) with density weight m.  Call once per particle of
     * the System, in order.  @return its index */
    int addParticle(int type = 0, double m = 1.0);
    int getNumParticles() const;
    void getParticleParameters(int index, int& type, double& m) const;
    void setParticleParameters(int index, int type, double m);

    NonbondedMethod getNonbondedMethod() const;
    void setNonbondedMethod(NonbondedMethod method);
    /** The cutoff distance (nm); ignored with NoCutoff. */
    double getCutoffDistance() const;
    void setCutoffDistance(double distance);
    /** Whether rho_i includes the particle's own term m_i f_{t_i t_i}(0) (default true, the
     * SPH convention; EAM uses false). */
    bool getIncludeSelfDensity() const;
    void setIncludeSelfDensity(bool include);

    /** The density rho_i of every particle in the Context's current state. */
    std::vector<double> getDensities(OpenMM::Context& context) const;
    /**
     * Each particle's share of this force's virial tensor W = sum over pairs of
     * r_ij (x) F_ij (kJ/mol), split equally between the two particles of a pair, as six
     * components (xx, yy, zz, xy, xz, yz).  For a non-periodic system the sum over
     * particles equals sum_i r_i (x) F_i; the pressure of a periodic box is
     * P = (2 KE + trace W) / (d V) in d dimensions.
     */
    std::vector<std::vector<double> > getParticleVirials(OpenMM::Context& context) const;
    /**
     * Each particle's share of this force's energy (kJ/mol): E_i = F(rho_i) + 1/2 sum_j phi_ij,
     * the per-atom energy of EAM codes such as LAMMPS.  The shares sum to the energy.
     */
    std::vector<double> getParticleEnergies(OpenMM::Context& context) const;
    /**
     * How the platform's kernel evaluates this force in a Context, as "key" -> "value" text:
     * always "platform" and "kernel" (which of our kernels runs: "reference", "cpu" or
     * "common", the GPU kernel); the Reference kernel adds "particles", "pairs" (interacting pairs of
     * the last evaluation), "types" and "functions" (distinct expressions); the CPU kernel
     * adds "isa" (the pair loops' instruction set), "threads", "tabulated" ("1" when f and phi
     * come from its checked tables), "tables" (their grid and largest error), "listBuilds",
     * "tableBuilds", "memoryBytes", "listEntries", "listPadding", "listSegments",
     * "longestSegment", "exactPairs", "embedding0"... (the F tables per type) and, when
     * tabulated, "intervals", "rlo", "errorRatio", "exactIntervals".  Every kernel adds
     * "tableEvaluationsOutOfRange" (getNumTableEvaluationsOutOfRange()) and, when it is not 0,
     * "firstOutOfRangeArgument" and "firstOutOfRangeTable" (the first such argument and its
     * table's description).  For diagnostics and benchmarks; the keys may grow.  Safe to call
     * from several threads for different Contexts.
     */
    std::map<std::string, std::string> getKernelDiagnostics(OpenMM::Context& context) const;
    /**
     * How many evaluations of an EAM embedding table (a LammpsSplineFunction with Embedding
     * extrapolation) this Context's kernel made outside the table, at densities below 0 or
     * above rho_max, which the table continues as LAMMPS does, since the Context was made or
     * the count reset.  The count is the Context's own: other Contexts on the same force count
     * apart.  Each evaluation of the force (a State with energy or forces, an integration step,
     * getDensities(), getParticleVirials(), getParticleEnergies()) evaluates each particle's F
     * once, so it counts the particles whose density is outside the table, on every platform.
     * The first case prints one warning on stderr.
     */
    long long getNumTableEvaluationsOutOfRange(OpenMM::Context& context) const;
    /** Set the Context's count of getNumTableEvaluationsOutOfRange() to 0 (and re-arm its warning). */
    void resetTableEvaluationsOutOfRange(OpenMM::Context& context) const;
    /** Copy particle parameters (types, weights) into a Context after changing them here. */
    void updateParametersInContext(OpenMM::Context& context);
    bool usesPeriodicBoundaryConditions() const override;

protected:
    OpenMM::ForceImpl* createImpl() const override;

private:
    struct ParticleInfo {
        int type;
        double m;
    };
    struct GlobalParameterInfo {
        std::string name;
        double defaultValue;
    };
    struct FunctionInfo {
        std::string name;
        OpenMM::TabulatedFunction* function;
    };
    std::map<int, std::string> embeddingFunctions;
    std::map<std::pair<int, int>, std::string> densityFunctions;
    std::map<std::pair<int, int>, std::string> pairFunctions;
    std::vector<ParticleInfo> particles;
    std::vector<GlobalParameterInfo> globalParameters;
    std::vector<std::string> energyParameterDerivatives;
    std::vector<FunctionInfo> functions;
    NonbondedMethod method;
    double cutoff;
    bool includeSelf;
};

} // namespace DensityPlugin

#endif
