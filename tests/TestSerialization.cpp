/* Serialization of CustomDensityForce: every setting survives an XML round trip, a
 * serialized System computes the same energy, forces and parameter derivative as the
 * original, and a node of an unknown format version is refused. */

#include "CustomDensityForce.h"
#include "CustomDensityForceProxy.h"
#include "DensityTestUtilities.h"
#include "openmm/Context.h"
#include "openmm/Platform.h"
#include "openmm/State.h"
#include "openmm/System.h"
#include "openmm/TabulatedFunction.h"
#include "openmm/VerletIntegrator.h"
#include "openmm/serialization/SerializationNode.h"
#include "openmm/serialization/SerializationProxy.h"
#include "openmm/serialization/XmlSerializer.h"
#include <cmath>
#include <iostream>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

using namespace DensityPlugin;
using namespace OpenMM;
using namespace std;

namespace {

const int NumParticles = 10;
const double BoxSize = 2.6;

/** A force with every setting away from its default. */
CustomDensityForce* createForce() {
    CustomDensityForce* force = new CustomDensityForce();
    force->setForceGroup(3);
    force->setName("metal and fluid");
    force->setNonbondedMethod(CustomDensityForce::CutoffPeriodic);
    force->setCutoffDistance(1.2);
    force->setIncludeSelfDensity(false);
    force->addGlobalParameter("eps", 0.3);
    force->addGlobalParameter("sigma", 0.27);
    force->addEnergyParameterDerivative("eps");
    // Embedding: a general one and a type-1 override that uses m and a Discrete1DFunction.
    force->setEmbeddingFunction("-eps*sqrt(1+rho)");
    force->setEmbeddingFunction("0.5*m*rho^2 + d(1)*rho", 1);
    // Density: general, plus an asymmetric (0,1) override.
    force->setDensityFunction("exp(-2*r)");
    force->setDensityFunction("(1-r/1.2)^2", 0, 1);
    // Pair: (0,0) uses globals, (0,1) a Continuous1DFunction, (1,1) a polynomial.
    force->setPairFunction("eps*(sigma/r)^6", 0, 0);
    force->setPairFunction("g(r)", 0, 1);
    force->setPairFunction("0.05*(r-1.2)^2", 1, 1);
    vector<double> gValues(13);
    for (int i = 0; i < (int) gValues.size(); i++)
        gValues[i] = 0.2 * cos(0.7 * i) / (1.0 + i);
    gValues.back() = gValues.front();  // periodic (non-default), so the ends must agree
    force->addTabulatedFunction("g", new Continuous1DFunction(gValues, 0.0, 1.2, true));
    vector<double> dValues;
    dValues.push_back(0.1);
    dValues.push_back(0.7);
    dValues.push_back(-0.2);
    force->addTabulatedFunction("d", new Discrete1DFunction(dValues));
    for (int i = 0; i < NumParticles; i++)
        force->addParticle(i % 3 == 0 ? 1 : 0, 0.5 + 0.125 * i);
    return force;
}

void assertSameTabulatedFunction(const TabulatedFunction& a, const TabulatedFunction& b) {
    // (getPeriodic() is compared for continuous functions only: OpenMM 7.7's Discrete*Function
    // constructors leave the flag uninitialised.)
    const Continuous1DFunction* ca = dynamic_cast<const Continuous1DFunction*>(&a);
    const Discrete1DFunction* da = dynamic_cast<const Discrete1DFunction*>(&a);
    if (ca != NULL) {
        const Continuous1DFunction* cb = dynamic_cast<const Continuous1DFunction*>(&b);
        ASSERT(cb != NULL);
        vector<double> va, vb;
        double mina, maxa, minb, maxb;
        ASSERT(*ca == *cb);
        ASSERT_EQUAL(ca->getPeriodic(), cb->getPeriodic());
        ca->getFunctionParameters(va, mina, maxa);
        cb->getFunctionParameters(vb, minb, maxb);
        ASSERT_EQUAL(va.size(), vb.size());
        for (int i = 0; i < (int) va.size(); i++)
            ASSERT_EQUAL(va[i], vb[i]);
        ASSERT_EQUAL(mina, minb);
        ASSERT_EQUAL(maxa, maxb);
    }
    else if (da != NULL) {
        const Discrete1DFunction* db = dynamic_cast<const Discrete1DFunction*>(&b);
        ASSERT(db != NULL);
        vector<double> va, vb;
        ASSERT(*da == *db);
        da->getFunctionParameters(va);
        db->getFunctionParameters(vb);
        ASSERT_EQUAL(va.size(), vb.size());
        for (int i = 0; i < (int) va.size(); i++)
            ASSERT_EQUAL(va[i], vb[i]);
    }
    else
        throw OpenMMException("unexpected tabulated function class in the test");
}

/** Assert that two forces agree in every setting (exactly: doubles round-trip bit for bit). */
void assertSameForce(const CustomDensityForce& a, const CustomDensityForce& b) {
    ASSERT_EQUAL(a.getForceGroup(), b.getForceGroup());
    ASSERT_EQUAL(a.getName(), b.getName());
    ASSERT_EQUAL(a.getNonbondedMethod(), b.getNonbondedMethod());
    ASSERT_EQUAL(a.getCutoffDistance(), b.getCutoffDistance());
    ASSERT_EQUAL(a.getIncludeSelfDensity(), b.getIncludeSelfDensity());
    ASSERT_EQUAL(a.usesPeriodicBoundaryConditions(), b.usesPeriodicBoundaryConditions());

    vector<pair<int, string> > ea = a.getEmbeddingFunctionSettings(), eb = b.getEmbeddingFunctionSettings();
    ASSERT_EQUAL(ea.size(), eb.size());
    for (int i = 0; i < (int) ea.size(); i++) {
        ASSERT_EQUAL(ea[i].first, eb[i].first);
        ASSERT_EQUAL(ea[i].second, eb[i].second);
    }
    vector<pair<pair<int, int>, string> > da = a.getDensityFunctionSettings(), db = b.getDensityFunctionSettings();
    ASSERT_EQUAL(da.size(), db.size());
    for (int i = 0; i < (int) da.size(); i++) {
        ASSERT_EQUAL(da[i].first.first, db[i].first.first);
        ASSERT_EQUAL(da[i].first.second, db[i].first.second);
        ASSERT_EQUAL(da[i].second, db[i].second);
    }
    vector<pair<pair<int, int>, string> > pa = a.getPairFunctionSettings(), pb = b.getPairFunctionSettings();
    ASSERT_EQUAL(pa.size(), pb.size());
    for (int i = 0; i < (int) pa.size(); i++) {
        ASSERT_EQUAL(pa[i].first.first, pb[i].first.first);
        ASSERT_EQUAL(pa[i].first.second, pb[i].first.second);
        ASSERT_EQUAL(pa[i].second, pb[i].second);
    }
    // The looked-up functions agree too (wildcards resolved the same way).
    for (int t = -1; t < 3; t++) {
        ASSERT_EQUAL(a.getEmbeddingFunction(t), b.getEmbeddingFunction(t));
        for (int u = -1; u < 3; u++) {
            ASSERT_EQUAL(a.getDensityFunction(t, u), b.getDensityFunction(t, u));
            ASSERT_EQUAL(a.getPairFunction(t, u), b.getPairFunction(t, u));
        }
    }

    ASSERT_EQUAL(a.getNumGlobalParameters(), b.getNumGlobalParameters());
    for (int i = 0; i < a.getNumGlobalParameters(); i++) {
        ASSERT_EQUAL(a.getGlobalParameterName(i), b.getGlobalParameterName(i));
        ASSERT_EQUAL(a.getGlobalParameterDefaultValue(i), b.getGlobalParameterDefaultValue(i));
    }
    ASSERT_EQUAL(a.getNumEnergyParameterDerivatives(), b.getNumEnergyParameterDerivatives());
    for (int i = 0; i < a.getNumEnergyParameterDerivatives(); i++)
        ASSERT_EQUAL(a.getEnergyParameterDerivativeName(i), b.getEnergyParameterDerivativeName(i));
    ASSERT_EQUAL(a.getNumTabulatedFunctions(), b.getNumTabulatedFunctions());
    for (int i = 0; i < a.getNumTabulatedFunctions(); i++) {
        ASSERT_EQUAL(a.getTabulatedFunctionName(i), b.getTabulatedFunctionName(i));
        assertSameTabulatedFunction(a.getTabulatedFunction(i), b.getTabulatedFunction(i));
    }
    ASSERT_EQUAL(a.getNumParticles(), b.getNumParticles());
    for (int i = 0; i < a.getNumParticles(); i++) {
        int typeA, typeB;
        double mA, mB;
        a.getParticleParameters(i, typeA, mA);
        b.getParticleParameters(i, typeB, mB);
        ASSERT_EQUAL(typeA, typeB);
        ASSERT_EQUAL(mA, mB);
    }
}

/** Every setting survives XmlSerializer::serialize<Force> / deserialize<Force>. */
void testForceRoundTrip() {
    unique_ptr<CustomDensityForce> force(createForce());
    // The test is only meaningful if the settings really are away from the defaults.
    CustomDensityForce defaults;
    ASSERT(force->getForceGroup() != defaults.getForceGroup());
    ASSERT(force->getName() != defaults.getName());
    ASSERT(force->getNonbondedMethod() != defaults.getNonbondedMethod());
    ASSERT(force->getCutoffDistance() != defaults.getCutoffDistance());
    ASSERT(force->getIncludeSelfDensity() != defaults.getIncludeSelfDensity());
    ASSERT_EQUAL(2, (int) force->getEmbeddingFunctionSettings().size());
    ASSERT_EQUAL(2, (int) force->getDensityFunctionSettings().size());
    ASSERT_EQUAL(3, (int) force->getPairFunctionSettings().size());
    ASSERT(force->getTabulatedFunction(0).getPeriodic());

    stringstream buffer;
    XmlSerializer::serialize<Force>(force.get(), "Force", buffer);
    string xml = buffer.str();
    ASSERT(xml.find("type=\"CustomDensityForce\"") != string::npos);
    unique_ptr<Force> copy(XmlSerializer::deserialize<Force>(buffer));
    CustomDensityForce* copyForce = dynamic_cast<CustomDensityForce*>(copy.get());
    ASSERT(copyForce != NULL);
    assertSameForce(*force, *copyForce);
    ASSERT_EQUAL(string("metal and fluid"), copyForce->getName());
    ASSERT_EQUAL(3, copyForce->getForceGroup());
    ASSERT_EQUAL(CustomDensityForce::CutoffPeriodic, copyForce->getNonbondedMethod());
    ASSERT_EQUAL(1.2, copyForce->getCutoffDistance());
    ASSERT_EQUAL(false, copyForce->getIncludeSelfDensity());
    ASSERT_EQUAL(string("0.5*m*rho^2 + d(1)*rho"), copyForce->getEmbeddingFunction(1));
    ASSERT_EQUAL(string("(1-r/1.2)^2"), copyForce->getDensityFunction(0, 1));
    ASSERT_EQUAL(string("exp(-2*r)"), copyForce->getDensityFunction(1, 0));
    ASSERT_EQUAL(string("g(r)"), copyForce->getPairFunction(1, 0));

    // Serializing the copy gives the same document again.
    stringstream buffer2;
    XmlSerializer::serialize<Force>(copyForce, "Force", buffer2);
    ASSERT_EQUAL(xml, buffer2.str());

    // XmlSerializer::clone goes through the proxy without XML text.
    unique_ptr<CustomDensityForce> cloned(XmlSerializer::clone<CustomDensityForce>(*force));
    assertSameForce(*force, *cloned);

    // A force left at its defaults round-trips to the defaults.
    stringstream buffer3;
    XmlSerializer::serialize<Force>(&defaults, "Force", buffer3);
    unique_ptr<Force> defaultsCopy(XmlSerializer::deserialize<Force>(buffer3));
    CustomDensityForce* defaultsCopyForce = dynamic_cast<CustomDensityForce*>(defaultsCopy.get());
    ASSERT(defaultsCopyForce != NULL);
    assertSameForce(defaults, *defaultsCopyForce);
    ASSERT_EQUAL(string("CustomDensityForce"), defaultsCopyForce->getName());
    ASSERT_EQUAL(true, defaultsCopyForce->getIncludeSelfDensity());
    ASSERT_EQUAL(CustomDensityForce::NoCutoff, defaultsCopyForce->getNonbondedMethod());
}

/** Registration is idempotent and the proxy carries the documented type name. */
void testRegistration() {
    registerCustomDensitySerializationProxies();
    registerCustomDensitySerializationProxies();
    const SerializationProxy& byType = SerializationProxy::getProxy(typeid(CustomDensityForce));
    const SerializationProxy& byName = SerializationProxy::getProxy(string("CustomDensityForce"));
    ASSERT(&byType == &byName);
    ASSERT_EQUAL(string("CustomDensityForce"), byName.getTypeName());
    ASSERT(dynamic_cast<const CustomDensityForceProxy*>(&byName) != NULL);
}

/** A copy of node with its "version" property replaced.  Built anew: setting a property that
 * a node already has replaces it in OpenMM 7.7 but is ignored in 8.x (the first value stays). */
SerializationNode withVersion(const SerializationNode& node, int version) {
    SerializationNode copy;
    copy.setName(node.getName());
    for (const pair<const string, string>& property : node.getProperties())
        if (property.first != "version")
            copy.setStringProperty(property.first, property.second);
    copy.setIntProperty("version", version);
    copy.getChildren() = node.getChildren();
    return copy;
}

/** A node of another format version, or without one, is refused with a clear message. */
void testVersionCheck() {
    unique_ptr<CustomDensityForce> force(createForce());
    const SerializationProxy& proxy = SerializationProxy::getProxy(string("CustomDensityForce"));
    SerializationNode node;
    node.setName("Force");
    proxy.serialize(force.get(), node);
    ASSERT_EQUAL(1, node.getIntProperty("version"));
    SerializationNode version2 = withVersion(node, 2);
    ASSERT_EQUAL(2, version2.getIntProperty("version"));
    DensityTest::assertThrowsWith([&]() { delete reinterpret_cast<CustomDensityForce*>(proxy.deserialize(version2)); },
                                  "unsupported version 2", "version 2 node");
    SerializationNode version0 = withVersion(node, 0);
    ASSERT_EQUAL(0, version0.getIntProperty("version"));
    DensityTest::assertThrowsWith([&]() { delete reinterpret_cast<CustomDensityForce*>(proxy.deserialize(version0)); },
                                  "unsupported version 0", "version 0 node");
    // The copy is complete: with version 1 it deserializes.
    delete reinterpret_cast<CustomDensityForce*>(proxy.deserialize(withVersion(node, 1)));

    // The same through XML text: edit the root element's version attribute.
    stringstream buffer;
    XmlSerializer::serialize<Force>(force.get(), "Force", buffer);
    string xml = buffer.str();
    size_t rootStart = xml.find("<Force ");
    ASSERT(rootStart != string::npos);
    size_t rootEnd = xml.find('>', rootStart);
    size_t version = xml.find("version=\"1\"", rootStart);
    ASSERT(version != string::npos && version < rootEnd);
    xml.replace(version, string("version=\"1\"").size(), "version=\"7\"");
    stringstream edited(xml);
    DensityTest::assertThrowsWith([&]() { delete XmlSerializer::deserialize<Force>(edited); },
                                  "unsupported version 7", "XML of version 7");
}

/** A deterministic, well-separated configuration in the periodic box. */
vector<Vec3> positions() {
    vector<Vec3> result;
    unsigned int state = 12345;
    while ((int) result.size() < NumParticles) {
        Vec3 candidate;
        for (int k = 0; k < 3; k++) {
            state = 1103515245u * state + 12345u;
            candidate[k] = BoxSize * ((state >> 8) & 0xffff) / 65536.0;
        }
        bool farEnough = true;
        for (const Vec3& p : result) {
            Vec3 d = candidate - p;
            for (int k = 0; k < 3; k++)
                d[k] -= BoxSize * floor(d[k] / BoxSize + 0.5);
            if (sqrt(d.dot(d)) < 0.35)
                farEnough = false;
        }
        if (farEnough)
            result.push_back(candidate);
    }
    return result;
}

/** A serialized System computes exactly what the original does. */
void testSystemRoundTrip() {
    System system;
    system.setDefaultPeriodicBoxVectors(Vec3(BoxSize, 0, 0), Vec3(0, BoxSize, 0), Vec3(0, 0, BoxSize));
    for (int i = 0; i < NumParticles; i++)
        system.addParticle(1.0 + i);
    system.addForce(createForce());

    stringstream buffer;
    XmlSerializer::serialize<System>(&system, "System", buffer);
    unique_ptr<System> copy(XmlSerializer::deserialize<System>(buffer));
    ASSERT_EQUAL(1, copy->getNumForces());
    CustomDensityForce* copyForce = dynamic_cast<CustomDensityForce*>(&copy->getForce(0));
    ASSERT(copyForce != NULL);
    assertSameForce(dynamic_cast<const CustomDensityForce&>(system.getForce(0)), *copyForce);

    vector<Vec3> pos = positions();
    VerletIntegrator integrator1(0.001), integrator2(0.001);
    Platform& platform = Platform::getPlatformByName("Reference");
    Context context1(system, integrator1, platform);
    Context context2(*copy, integrator2, platform);
    context1.setPositions(pos);
    context2.setPositions(pos);
    int types = State::Energy | State::Forces | State::ParameterDerivatives;
    State state1 = context1.getState(types);
    State state2 = context2.getState(types);
    double e1 = state1.getPotentialEnergy(), e2 = state2.getPotentialEnergy();
    cout << "energy original " << e1 << " copy " << e2 << endl;
    // The force must actually do something for the comparison to mean anything.
    ASSERT(fabs(e1) > 1e-3);
    ASSERT_EQUAL_TOL(e1, e2, 1e-12);
    double maxForce = 0;
    for (int i = 0; i < NumParticles; i++) {
        ASSERT_EQUAL_VEC(state1.getForces()[i], state2.getForces()[i], 1e-12);
        maxForce = max(maxForce, sqrt(state1.getForces()[i].dot(state1.getForces()[i])));
    }
    ASSERT(maxForce > 1e-3);
    double d1 = state1.getEnergyParameterDerivatives().at("eps");
    double d2 = state2.getEnergyParameterDerivatives().at("eps");
    ASSERT(fabs(d1) > 1e-6);
    ASSERT_EQUAL_TOL(d1, d2, 1e-12);

    // The force group survived: group 3 alone has all the energy, group 0 none.
    ASSERT_EQUAL_TOL(e1, context2.getState(State::Energy, false, 1 << 3).getPotentialEnergy(), 1e-12);
    ASSERT_EQUAL_TOL(0.0, context2.getState(State::Energy, false, 1 << 0).getPotentialEnergy(), 1e-12);

    // Densities of the two contexts agree as well.
    const CustomDensityForce& original = dynamic_cast<const CustomDensityForce&>(system.getForce(0));
    vector<double> rho1 = original.getDensities(context1);
    vector<double> rho2 = copyForce->getDensities(context2);
    ASSERT_EQUAL(rho1.size(), rho2.size());
    for (int i = 0; i < (int) rho1.size(); i++)
        ASSERT_EQUAL_TOL(rho1[i], rho2[i], 1e-12);

    // A global parameter changed in both contexts keeps them in step.
    context1.setParameter("sigma", 0.31);
    context2.setParameter("sigma", 0.31);
    double e1b = context1.getState(State::Energy).getPotentialEnergy();
    double e2b = context2.getState(State::Energy).getPotentialEnergy();
    ASSERT(fabs(e1b - e1) > 1e-9);
    ASSERT_EQUAL_TOL(e1b, e2b, 1e-12);
}

void runTests() {
    testRegistration();
    testForceRoundTrip();
    testVersionCheck();
    testSystemRoundTrip();
}

} // namespace

DENSITY_TEST_MAIN(runTests)
