/* Deserialization of a CustomDensityForce in a process that does NOT link libOpenMMDensity
 * (tests/CMakeLists.txt links this executable to OpenMM alone, and it includes none of our
 * headers).  Before the plugins are loaded no proxy for "CustomDensityForce" may exist;
 * after Platform::loadPluginsFromDirectory(OPENMM_DENSITY_PLUGIN_DIR) the proxy must be
 * registered (libOpenMMDensity comes in as a dependency of our kernel plugin), the embedded
 * System must deserialize, and a Reference Context must give the energy, forces and dE/dc of
 * an independent hand calculation.  If the proxy is not registered when the plugins load,
 * deserialization throws and the test fails.
 *
 * The System below (3 particles, 2 types, no cutoff, self density on) was written once by
 * XmlSerializer::serialize<System> from a program that built it through the C++ API:
 *   c = 0.5 (global, dE/dc requested); particles (type, m) = (0, 1), (0, 2), (1, 0.5)
 *   F_-1 = c*rho^2, F_1 = -m*sqrt(rho); f_-1,-1 = exp(-r), f_1,0 = 2*exp(-r/2);
 *   phi_-1,-1 = k(1)*r with k = Discrete1DFunction{0.2, 0.1}, phi_0,1 = 0.3/r. */

#include "DensityTestUtilities.h"
#include "openmm/Context.h"
#include "openmm/Force.h"
#include "openmm/Platform.h"
#include "openmm/State.h"
#include "openmm/System.h"
#include "openmm/VerletIntegrator.h"
#include "openmm/serialization/SerializationProxy.h"
#include "openmm/serialization/XmlSerializer.h"
#include <cmath>
#include <iostream>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

using namespace OpenMM;
using namespace std;

namespace {

const char* SystemXml = R"XML(<?xml version="1.0" ?>
<System openmmVersion="7.7" type="System" version="1">
	<PeriodicBoxVectors>
		<A x="2" y="0" z="0"/>
		<B x="0" y="2" z="0"/>
		<C x="0" y="0" z="2"/>
	</PeriodicBoxVectors>
	<Particles>
		<Particle mass="1"/>
		<Particle mass="2"/>
		<Particle mass="3"/>
	</Particles>
	<Constraints/>
	<Forces>
		<Force cutoff="1" forceGroup="2" includeSelfDensity="1" method="0" name="plugin-only check" type="CustomDensityForce" version="1">
			<EmbeddingFunctions>
				<Setting expression="c*rho^2" type="-1"/>
				<Setting expression="-m*sqrt(rho)" type="1"/>
			</EmbeddingFunctions>
			<DensityFunctions>
				<Setting expression="exp(-r)" typeI="-1" typeJ="-1"/>
				<Setting expression="2*exp(-r/2)" typeI="1" typeJ="0"/>
			</DensityFunctions>
			<PairFunctions>
				<Setting expression="k(1)*r" typeI="-1" typeJ="-1"/>
				<Setting expression="0.3/r" typeI="0" typeJ="1"/>
			</PairFunctions>
			<GlobalParameters>
				<Parameter default=".5" name="c"/>
			</GlobalParameters>
			<EnergyParameterDerivatives>
				<Parameter name="c"/>
			</EnergyParameterDerivatives>
			<Functions>
				<Function name="k" type="Discrete1DFunction" version="1">
					<Values>
						<Value v=".2"/>
						<Value v=".1"/>
					</Values>
				</Function>
			</Functions>
			<Particles>
				<Particle m="1" type="0"/>
				<Particle m="2" type="0"/>
				<Particle m=".5" type="1"/>
			</Particles>
		</Force>
	</Forces>
</System>
)XML";

const double Weights[3] = {1.0, 2.0, 0.5};

vector<Vec3> testPositions() {
    vector<Vec3> positions;
    positions.push_back(Vec3(0.0, 0.0, 0.0));
    positions.push_back(Vec3(0.5, 0.0, 0.0));
    positions.push_back(Vec3(0.1, 0.4, 0.3));
    return positions;
}

double distance(const Vec3& a, const Vec3& b) {
    Vec3 d = a - b;
    return sqrt(d.dot(d));
}

/** The densities of the three particles, written out term by term. */
void handDensities(const vector<Vec3>& p, double rho[3]) {
    double r01 = distance(p[0], p[1]), r02 = distance(p[0], p[2]), r12 = distance(p[1], p[2]);
    const double* m = Weights;
    // Self terms m_i f_{t_i t_i}(0): f_00(0) = f_11(0) = exp(0) = 1.
    // Particles 0 and 1 (type 0) see every neighbour through exp(-r) (no (0,1) override).
    rho[0] = m[0] * 1.0 + m[1] * exp(-r01) + m[2] * exp(-r02);
    rho[1] = m[1] * 1.0 + m[0] * exp(-r01) + m[2] * exp(-r12);
    // Particle 2 (type 1) sees type-0 neighbours through the (1,0) override 2*exp(-r/2).
    rho[2] = m[2] * 1.0 + m[0] * 2.0 * exp(-r02 / 2.0) + m[1] * 2.0 * exp(-r12 / 2.0);
}

/** E = c rho0^2 + c rho1^2 - m2 sqrt(rho2) + k(1) r01 + 0.3/r02 + 0.3/r12, with k(1) = 0.1. */
double handEnergy(const vector<Vec3>& p, double c) {
    double rho[3];
    handDensities(p, rho);
    double r01 = distance(p[0], p[1]), r02 = distance(p[0], p[2]), r12 = distance(p[1], p[2]);
    double embedding = c * rho[0] * rho[0] + c * rho[1] * rho[1] - Weights[2] * sqrt(rho[2]);
    double pairs = 0.1 * r01 + 0.3 / r02 + 0.3 / r12;
    return embedding + pairs;
}

/** The text from "<Force " to the matching "</Force>" of a serialized System. */
string forceElement(const string& xml) {
    size_t start = xml.find("<Force ");
    size_t end = xml.find("</Force>");
    if (start == string::npos || end == string::npos || end < start)
        throw OpenMMException("no <Force> element in the serialized System");
    return xml.substr(start, end - start);
}

void checkNoProxyBeforeLoading() {
    bool found = true;
    try {
        SerializationProxy::getProxy(string("CustomDensityForce"));
    }
    catch (const OpenMMException&) {
        found = false;
    }
    if (found)
        throw OpenMMException("a CustomDensityForce proxy exists before any plugin was loaded: "
                              "this executable must not link libOpenMMDensity");
}

void testDeserializeAndCompute() {
    // Registered by loading the plugins, nothing else.
    ASSERT_EQUAL(string("CustomDensityForce"), SerializationProxy::getProxy(string("CustomDensityForce")).getTypeName());

    stringstream input(SystemXml);
    unique_ptr<System> system(XmlSerializer::deserialize<System>(input));
    ASSERT_EQUAL(3, system->getNumParticles());
    ASSERT_EQUAL(1, system->getNumForces());
    ASSERT_EQUAL(string("plugin-only check"), system->getForce(0).getName());
    ASSERT_EQUAL(2, system->getForce(0).getForceGroup());
    ASSERT(!system->usesPeriodicBoundaryConditions());

    // Writing it out again in this process reproduces the force's element (only that part:
    // the System element records OpenMM's version).
    stringstream output;
    XmlSerializer::serialize<System>(system.get(), "System", output);
    ASSERT_EQUAL(forceElement(SystemXml), forceElement(output.str()));

    VerletIntegrator integrator(0.001);
    Context context(*system, integrator, Platform::getPlatformByName("Reference"));
    vector<Vec3> positions = testPositions();
    context.setPositions(positions);
    State state = context.getState(State::Energy | State::Forces | State::ParameterDerivatives);

    double c = 0.5;
    double expected = handEnergy(positions, c);
    cout << "energy " << state.getPotentialEnergy() << " hand " << expected << endl;
    ASSERT_EQUAL_TOL(expected, state.getPotentialEnergy(), 1e-10);
    // All of it is in force group 2.
    ASSERT_EQUAL_TOL(expected, context.getState(State::Energy, false, 1 << 2).getPotentialEnergy(), 1e-10);

    // dE/dc = rho0^2 + rho1^2.
    double rho[3];
    handDensities(positions, rho);
    ASSERT_EQUAL_TOL(rho[0] * rho[0] + rho[1] * rho[1], state.getEnergyParameterDerivatives().at("c"), 1e-10);

    // Forces against central differences of the hand energy.
    const double h = 1e-5;
    for (int i = 0; i < 3; i++) {
        Vec3 expectedForce;
        for (int k = 0; k < 3; k++) {
            vector<Vec3> plus = positions, minus = positions;
            plus[i][k] += h;
            minus[i][k] -= h;
            expectedForce[k] = -(handEnergy(plus, c) - handEnergy(minus, c)) / (2 * h);
        }
        ASSERT_EQUAL_VEC(expectedForce, state.getForces()[i], 1e-6);
    }

    // A changed global parameter reaches the deserialized force.
    context.setParameter("c", 0.8);
    ASSERT_EQUAL_TOL(handEnergy(positions, 0.8), context.getState(State::Energy).getPotentialEnergy(), 1e-10);
}

} // namespace

int main() {
    try {
        checkNoProxyBeforeLoading();
        DensityTest::loadDensityPlugins();
        testDeserializeAndCompute();
    }
    catch (const std::exception& e) {
        cout << "exception: " << e.what() << endl;
        return 1;
    }
    cout << "Done" << endl;
    return 0;
}
