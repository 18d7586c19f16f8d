/* openmm-density: XML serialization of CustomDensityForce.
 * Licensed under the MIT licence (see LICENSE).
 *
 * Layout of a serialized force (format version 1):
 *
 *   <Force type="CustomDensityForce" version="1" forceGroup=".." name=".." method=".."
 *          cutoff=".." includeSelfDensity="0|1">
 *     <EmbeddingFunctions> <Setting type=".." expression=".."/> ... </EmbeddingFunctions>
 *     <DensityFunctions>   <Setting typeI=".." typeJ=".." expression=".."/> ... </DensityFunctions>
 *     <PairFunctions>      <Setting typeI=".." typeJ=".." expression=".."/> ... </PairFunctions>
 *     <GlobalParameters>   <Parameter name=".." default=".."/> ... </GlobalParameters>
 *     <EnergyParameterDerivatives> <Parameter name=".."/> ... </EnergyParameterDerivatives>
 *     <Functions>          <Function name=".." type="Continuous1DFunction" ...> ... </Functions>
 *     <Particles>          <Particle type=".." m=".."/> ... </Particles>
 *   </Force>
 *
 * Types of -1 mean "every type", exactly as in the force's setters.  Doubles are written by
 * OpenMM's SerializationNode in shortest round-trip form, so they come back bit for bit. */

#include "CustomDensityForceProxy.h"
#include "CustomDensityForce.h"
#include "openmm/OpenMMException.h"
#include "openmm/TabulatedFunction.h"
#include "openmm/serialization/SerializationNode.h"
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <memory>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

using namespace DensityPlugin;
using namespace OpenMM;
using std::pair;
using std::string;
using std::vector;

namespace {

// Strict readers of this proxy's own attributes.  SerializationNode's getIntProperty and
// getDoubleProperty read a number's leading characters and ignore the rest ("1,5" -> 1,
// "0x10" -> 0, "NonbondedForce" -> false): an XML file edited by hand or damaged in transit
// would load as another force.  These read the whole value or refuse it, naming the element,
// the attribute and the value.
[[noreturn]] void refuse(const SerializationNode& node, const string& name, const string& text, const string& expected) {
    throw OpenMMException("CustomDensityForce deserialization: attribute " + name + "=\"" + text + "\" of <" + node.getName() +
                          "> is not " + expected);
}

int readInt(const SerializationNode& node, const string& name) {
    const string text = node.getStringProperty(name);
    size_t k = (!text.empty() && (text[0] == '-' || text[0] == '+') ? 1 : 0);
    bool digits = (k < text.size());
    for (size_t i = k; i < text.size(); i++)
        digits &= (text[i] >= '0' && text[i] <= '9');
    if (!digits)
        refuse(node, name, text, "an integer");
    errno = 0;
    long long value = std::strtoll(text.c_str(), NULL, 10);
    if (errno != 0 || value < std::numeric_limits<int>::min() || value > std::numeric_limits<int>::max())
        refuse(node, name, text, "an integer in the range of int");
    return (int) value;
}

int readInt(const SerializationNode& node, const string& name, int defaultValue) {
    return node.hasProperty(name) ? readInt(node, name) : defaultValue;
}

// A decimal number (as SerializationNode writes them: digits, '.', exponent), or inf / nan.
double readDouble(const SerializationNode& node, const string& name) {
    const string text = node.getStringProperty(name);
    bool allowed = !text.empty();
    for (char c : text)
        allowed &= (std::isdigit((unsigned char) c) || c == '.' || c == 'e' || c == 'E' || c == '-' || c == '+');
    char* end = NULL;
    double value = 0.0;
    if (allowed) {
        value = std::strtod(text.c_str(), &end);
        allowed = (end == text.c_str() + text.size());
    }
    if (!allowed) {
        string lower;
        for (char c : text)
            lower += (char) std::tolower((unsigned char) c);
        if (lower == "inf" || lower == "+inf" || lower == "infinity")
            return INFINITY;
        if (lower == "-inf" || lower == "-infinity")
            return -INFINITY;
        if (lower == "nan")
            return NAN;
        refuse(node, name, text, "a number");
    }
    return value;
}

bool readBool(const SerializationNode& node, const string& name) {
    const string text = node.getStringProperty(name);
    if (text == "1" || text == "true")
        return true;
    if (text == "0" || text == "false")
        return false;
    refuse(node, name, text, "a boolean (0, 1, true or false)");
    return false;
}

} // namespace

CustomDensityForceProxy::CustomDensityForceProxy() : SerializationProxy("CustomDensityForce") {
}

void CustomDensityForceProxy::serialize(const void* object, SerializationNode& node) const {
    const CustomDensityForce& force = *reinterpret_cast<const CustomDensityForce*>(object);
    node.setIntProperty("version", Version);
    node.setIntProperty("forceGroup", force.getForceGroup());
    node.setStringProperty("name", force.getName());
    node.setIntProperty("method", (int) force.getNonbondedMethod());
    node.setDoubleProperty("cutoff", force.getCutoffDistance());
    node.setBoolProperty("includeSelfDensity", force.getIncludeSelfDensity());

    SerializationNode& embedding = node.createChildNode("EmbeddingFunctions");
    for (const pair<int, string>& setting : force.getEmbeddingFunctionSettings())
        embedding.createChildNode("Setting").setIntProperty("type", setting.first).setStringProperty("expression", setting.second);
    SerializationNode& density = node.createChildNode("DensityFunctions");
    for (const pair<pair<int, int>, string>& setting : force.getDensityFunctionSettings())
        density.createChildNode("Setting").setIntProperty("typeI", setting.first.first)
            .setIntProperty("typeJ", setting.first.second).setStringProperty("expression", setting.second);
    SerializationNode& pairs = node.createChildNode("PairFunctions");
    for (const pair<pair<int, int>, string>& setting : force.getPairFunctionSettings())
        pairs.createChildNode("Setting").setIntProperty("typeI", setting.first.first)
            .setIntProperty("typeJ", setting.first.second).setStringProperty("expression", setting.second);

    SerializationNode& globals = node.createChildNode("GlobalParameters");
    for (int i = 0; i < force.getNumGlobalParameters(); i++)
        globals.createChildNode("Parameter").setStringProperty("name", force.getGlobalParameterName(i))
            .setDoubleProperty("default", force.getGlobalParameterDefaultValue(i));
    SerializationNode& derivatives = node.createChildNode("EnergyParameterDerivatives");
    for (int i = 0; i < force.getNumEnergyParameterDerivatives(); i++)
        derivatives.createChildNode("Parameter").setStringProperty("name", force.getEnergyParameterDerivativeName(i));

    // Each tabulated function is written by OpenMM's own proxy for its class (which adds
    // the "type" property used to pick the proxy again when reading).
    SerializationNode& functions = node.createChildNode("Functions");
    for (int i = 0; i < force.getNumTabulatedFunctions(); i++)
        functions.createChildNode("Function", &force.getTabulatedFunction(i)).setStringProperty("name", force.getTabulatedFunctionName(i));

    SerializationNode& particles = node.createChildNode("Particles");
    for (int i = 0; i < force.getNumParticles(); i++) {
        int type;
        double m;
        force.getParticleParameters(i, type, m);
        particles.createChildNode("Particle").setIntProperty("type", type).setDoubleProperty("m", m);
    }
}

void* CustomDensityForceProxy::deserialize(const SerializationNode& node) const {
    if (!node.hasProperty("version"))
        throw OpenMMException("CustomDensityForce deserialization: the XML node has no 'version' property");
    int version = readInt(node, "version");
    if (version != Version) {
        std::stringstream message;
        message << "CustomDensityForce deserialization: unsupported version " << version
                << " of the serialized format (this build of openmm-density reads version " << Version << ")";
        throw OpenMMException(message.str());
    }
    std::unique_ptr<CustomDensityForce> force(new CustomDensityForce());
    force->setForceGroup(readInt(node, "forceGroup", 0));
    force->setName(node.getStringProperty("name", force->getName()));
    int method = readInt(node, "method");
    if (method != CustomDensityForce::NoCutoff && method != CustomDensityForce::CutoffNonPeriodic && method != CustomDensityForce::CutoffPeriodic)
        refuse(node, "method", node.getStringProperty("method"), "a nonbonded method (0 NoCutoff, 1 CutoffNonPeriodic, 2 CutoffPeriodic)");
    force->setNonbondedMethod((CustomDensityForce::NonbondedMethod) method);
    force->setCutoffDistance(readDouble(node, "cutoff"));
    force->setIncludeSelfDensity(readBool(node, "includeSelfDensity"));

    for (const SerializationNode& setting : node.getChildNode("EmbeddingFunctions").getChildren())
        force->setEmbeddingFunction(setting.getStringProperty("expression"), readInt(setting, "type"));
    for (const SerializationNode& setting : node.getChildNode("DensityFunctions").getChildren())
        force->setDensityFunction(setting.getStringProperty("expression"), readInt(setting, "typeI"), readInt(setting, "typeJ"));
    for (const SerializationNode& setting : node.getChildNode("PairFunctions").getChildren())
        force->setPairFunction(setting.getStringProperty("expression"), readInt(setting, "typeI"), readInt(setting, "typeJ"));

    for (const SerializationNode& parameter : node.getChildNode("GlobalParameters").getChildren())
        force->addGlobalParameter(parameter.getStringProperty("name"), readDouble(parameter, "default"));
    for (const SerializationNode& parameter : node.getChildNode("EnergyParameterDerivatives").getChildren())
        force->addEnergyParameterDerivative(parameter.getStringProperty("name"));

    for (const SerializationNode& function : node.getChildNode("Functions").getChildren()) {
        string name = function.getStringProperty("name");
        std::unique_ptr<TabulatedFunction> decoded(function.decodeObject<TabulatedFunction>());
        force->addTabulatedFunction(name, decoded.get());
        decoded.release();  // the force owns it now
    }

    for (const SerializationNode& particle : node.getChildNode("Particles").getChildren())
        force->addParticle(readInt(particle, "type"), readDouble(particle, "m"));
    return force.release();
}
