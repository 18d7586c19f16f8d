/* The serialization proxy reads its own attributes strictly: a malformed number, boolean or
 * method is refused with a message naming the attribute and the value, never coerced
 * (m="1,5" is not 1, type="0x10" is not 0, includeSelfDensity="NonbondedForce" is not false).
 * Well-formed XML (as written, and with inf / nan where a double may hold them) still loads. */

#include "DensityTestUtilities.h"
#include "CustomDensityForce.h"
#include "openmm/System.h"
#include "openmm/serialization/XmlSerializer.h"
#include <iostream>
#include <memory>
#include <sstream>

using namespace DensityPlugin;
using namespace OpenMM;
using namespace std;

namespace {

string forceXml() {
    CustomDensityForce force;
    force.setEmbeddingFunction("a*rho^2");
    force.setDensityFunction("lucy3d(r,1)");
    force.setPairFunction("0.1*lucy3d(r,1)");
    force.addGlobalParameter("a", 0.5);
    force.setNonbondedMethod(CustomDensityForce::CutoffNonPeriodic);
    force.setCutoffDistance(1.0);
    force.addParticle(0, 1.5);
    force.addParticle(0, 2.0);
    stringstream out;
    XmlSerializer::serialize<Force>(&force, "Force", out);
    return out.str();
}

// The XML with the first occurrence of attribute="..." after `after` replaced.
string withAttribute(const string& xml, const string& attribute, const string& value, const string& after = "") {
    size_t from = (after.empty() ? 0 : xml.find(after));
    if (from == string::npos)
        throw OpenMMException("test: no " + after + " in the XML");
    size_t at = xml.find(" " + attribute + "=\"", from);
    if (at == string::npos)
        throw OpenMMException("test: no attribute " + attribute + " in the XML");
    size_t start = at + attribute.size() + 3, end = xml.find('"', start);
    return xml.substr(0, start) + value + xml.substr(end);
}

Force* read(const string& xml) {
    stringstream in(xml);
    return XmlSerializer::deserialize<Force>(in);
}

void refused(const string& xml, const string& attribute, const string& value) {
    DensityTest::assertThrowsWith([&]() { delete read(xml); }, attribute + "=\"" + value + "\"", attribute + "=\"" + value + "\"");
    cout << attribute << "=\"" << value << "\": refused" << endl;
}

void testMalformedRefused() {
    const string xml = forceXml();
    refused(withAttribute(xml, "m", "1,5", "<Particle "), "m", "1,5");
    refused(withAttribute(xml, "m", "0.5x", "<Particle "), "m", "0.5x");
    refused(withAttribute(xml, "m", "", "<Particle "), "m", "");
    refused(withAttribute(xml, "type", "0x10", "<Particle "), "type", "0x10");
    refused(withAttribute(xml, "type", "inf", "<Particle "), "type", "inf");
    refused(withAttribute(xml, "type", "1e3", "<Particle "), "type", "1e3");
    refused(withAttribute(xml, "type", "99999999999", "<Particle "), "type", "99999999999");
    refused(withAttribute(xml, "type", " 1", "<Particle "), "type", " 1");
    refused(withAttribute(xml, "includeSelfDensity", "NonbondedForce"), "includeSelfDensity", "NonbondedForce");
    refused(withAttribute(xml, "includeSelfDensity", "2"), "includeSelfDensity", "2");
    refused(withAttribute(xml, "method", "7"), "method", "7");
    refused(withAttribute(xml, "method", "CutoffPeriodic"), "method", "CutoffPeriodic");
    refused(withAttribute(xml, "method", "1.0"), "method", "1.0");
    refused(withAttribute(xml, "cutoff", "1.2nm"), "cutoff", "1.2nm");
    refused(withAttribute(xml, "forceGroup", "3a"), "forceGroup", "3a");
    refused(withAttribute(xml, "version", "1.5", "<Force"), "version", "1.5");
    refused(withAttribute(xml, "default", "0.5;", "<Parameter "), "default", "0.5;");
    refused(withAttribute(xml, "typeI", "-1.0", "<DensityFunctions"), "typeI", "-1.0");
}

void testWellFormedLoads() {
    const string xml = forceXml();
    unique_ptr<Force> plain(read(xml));
    CustomDensityForce& force = dynamic_cast<CustomDensityForce&>(*plain);
    int type;
    double m;
    force.getParticleParameters(0, type, m);
    ASSERT_EQUAL(0, type);
    ASSERT_EQUAL(1.5, m);
    ASSERT_EQUAL(CustomDensityForce::CutoffNonPeriodic, force.getNonbondedMethod());
    // Forms a number may legitimately take.
    unique_ptr<Force> other(read(withAttribute(withAttribute(xml, "m", "2.5e-1", "<Particle "), "cutoff", "1.25E+0")));
    CustomDensityForce& second = dynamic_cast<CustomDensityForce&>(*other);
    second.getParticleParameters(0, type, m);
    ASSERT_EQUAL(0.25, m);
    ASSERT_EQUAL(1.25, second.getCutoffDistance());
    unique_ptr<Force> third(read(withAttribute(withAttribute(xml, "type", "+3", "<Particle "), "includeSelfDensity", "true")));
    CustomDensityForce& thirdForce = dynamic_cast<CustomDensityForce&>(*third);
    thirdForce.getParticleParameters(0, type, m);
    ASSERT_EQUAL(3, type);
    ASSERT(thirdForce.getIncludeSelfDensity());
}

} // namespace

void runTests() {
    testMalformedRefused();
    testWellFormedLoads();
}

DENSITY_TEST_MAIN(runTests)
