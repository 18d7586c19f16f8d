/* Fuzz target: the XML of a System holding a CustomDensityForce, deserialized by OpenMM's
 * XmlSerializer (our proxy reads the force) and, if it loads, evaluated on the Reference and
 * CPU platforms.  The input's lines replace, in order, the attribute values inside the
 * force's element of a valid System's XML (characters that would break the XML itself are
 * dropped): OpenMM 7.7's own XML reader (irrXML) crashes on some malformed documents (found by
 * an earlier version of this target, which fed it raw bytes), which is outside this plugin;
 * this way every input reaches our proxy, with arbitrary attribute values. */

#include "FuzzCommon.h"
#include "CustomDensityForce.h"
#include "openmm/TabulatedFunction.h"
#include "openmm/serialization/XmlSerializer.h"
#include <cstddef>
#include <cstdint>
#include <memory>
#include <sstream>

using namespace DensityPlugin;
using namespace OpenMM;

namespace {

std::string templateXml() {
    System system;
    for (int i = 0; i < 6; i++)
        system.addParticle(1.0);
    system.setDefaultPeriodicBoxVectors(Vec3(2, 0, 0), Vec3(0, 2, 0), Vec3(0, 0, 2));
    CustomDensityForce* f = new CustomDensityForce();
    f->addGlobalParameter("a", 0.3);
    f->addEnergyParameterDerivative("a");
    f->setEmbeddingFunction("a*rho^2", 0);
    f->setEmbeddingFunction("-sqrt(rho+1)", 1);
    f->setDensityFunction("tab(r)");
    f->setDensityFunction("2*lucy3d(r,0.8)", 1, 0);
    f->setPairFunction("disc(floor(r*4))", 0, 1);
    f->setPairFunction("step(0.5-r)*(0.5-r)^2");
    f->addTabulatedFunction("tab", new Continuous1DFunction({1.0, 0.6, 0.3, 0.1, 0.0}, 0.0, 0.8));
    f->addTabulatedFunction("disc", new Discrete1DFunction({1, 2, 3, 4, 5}));
    f->setNonbondedMethod(CustomDensityForce::CutoffPeriodic);
    f->setCutoffDistance(0.8);
    for (int i = 0; i < 6; i++)
        f->addParticle(i % 2, 1.0 + 0.25 * i);
    system.addForce(f);
    std::stringstream out;
    XmlSerializer::serialize<System>(&system, "System", out);
    return out.str();
}

} // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    if (size > 4000)
        return 0;
    DensityFuzz::loadPlugins();
    static const std::string base = templateXml();
    std::vector<std::string> lines(1);
    for (size_t i = 0; i < size; i++) {
        char c = (char) data[i];
        if (c == '\n')
            lines.push_back("");
        else if (c != '<' && c != '>' && c != '"' && c != '&' && c != 0)
            lines.back() += c;
    }
    // Replace attribute values within the force's element, in order.
    std::string xml;
    size_t at = base.find("<Force "), end = base.find("</Force>");
    xml = base.substr(0, at);
    size_t line = 0;
    while (at < end) {
        size_t open = base.find("=\"", at);
        if (open == std::string::npos || open > end)
            break;
        size_t close = base.find('"', open + 2);
        xml += base.substr(at, open + 2 - at);
        xml += (line < lines.size() && !(lines.size() == 1 && lines[0].empty()) ? lines[line] : base.substr(open + 2, close - open - 2));
        line++;
        at = close;
    }
    xml += base.substr(at);
    std::unique_ptr<System> system;
    try {
        std::stringstream in(xml);
        system.reset(XmlSerializer::deserialize<System>(in));
    }
    catch (const OpenMMException&) {
        return 0;
    }
    if (system == nullptr || system->getNumParticles() == 0 || system->getNumParticles() > 64)
        return 0;
    std::vector<Vec3> positions;
    for (int i = 0; i < system->getNumParticles(); i++)
        positions.push_back(Vec3(0.23 * (i % 4), 0.27 * ((i / 4) % 4), 0.29 * (i / 16)));
    // Tables for one input in 8, chosen by a hash of the input (not by its size, which most
    // mutations keep, and the choice with it: a slow table build was then mutated again and again).
    unsigned hash = 2166136261u;  // FNV-1a
    for (size_t i = 0; i < size; i++)
        hash = (hash ^ data[i]) * 16777619u;
    DensityFuzz::evaluateEverywhere(*system, positions, hash % 8 == 0);
    return 0;
}
