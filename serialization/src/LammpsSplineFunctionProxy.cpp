/* openmm-density: XML serialization of LammpsSplineFunction.
 * Licensed under the MIT licence (see LICENSE).
 *
 * Layout (format version 1), inside whatever node holds the function (a force's
 * <Functions> list writes <Function name=".." type="LammpsSplineFunction" .../>):
 *
 *   version="1" spacing=".." extrapolation="0 (Radial) | 1 (Embedding)" limit=".."
 *   description=".." values="v0 v1 v2 ..."
 *
 * The table is one space-separated string of 17-significant-digit numbers (EAM tables have
 * thousands of points; one child node per value would be several times larger); every
 * double comes back bit for bit.  The proxy registers itself when libOpenMMDensity loads. */

#include "LammpsSplineFunction.h"
#include "openmm/OpenMMException.h"
#include "openmm/serialization/SerializationNode.h"
#include "openmm/serialization/SerializationProxy.h"
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <sstream>
#include <string>
#include <typeinfo>
#include <vector>

using namespace DensityPlugin;
using namespace OpenMM;
using std::string;
using std::vector;

namespace {

class LammpsSplineFunctionProxy : public SerializationProxy {
public:
    static const int Version = 1;
    LammpsSplineFunctionProxy() : SerializationProxy("LammpsSplineFunction") {
    }
    void serialize(const void* object, SerializationNode& node) const override {
        const LammpsSplineFunction& function = *reinterpret_cast<const LammpsSplineFunction*>(object);
        node.setIntProperty("version", Version);
        node.setDoubleProperty("spacing", function.getSpacing());
        node.setIntProperty("extrapolation", (int) function.getExtrapolation());
        node.setDoubleProperty("limit", function.getLimit());
        node.setStringProperty("description", function.getDescription());
        string text;
        text.reserve(function.getValues().size() * 25);
        char buffer[40];
        for (double v : function.getValues()) {
            std::snprintf(buffer, sizeof(buffer), "%.17g ", v);
            text += buffer;
        }
        if (!text.empty())
            text.resize(text.size() - 1);
        node.setStringProperty("values", text);
    }
    void* deserialize(const SerializationNode& node) const override {
        if (!node.hasProperty("version"))
            throw OpenMMException("LammpsSplineFunction deserialization: the XML node has no 'version' property");
        int version = node.getIntProperty("version");
        if (version != Version) {
            std::stringstream message;
            message << "LammpsSplineFunction deserialization: unsupported version " << version
                    << " (this build reads version " << Version << ")";
            throw OpenMMException(message.str());
        }
        int extrapolation = node.getIntProperty("extrapolation");
        if (extrapolation != LammpsSplineFunction::Radial && extrapolation != LammpsSplineFunction::Embedding) {
            std::stringstream message;
            message << "LammpsSplineFunction deserialization: unknown extrapolation " << extrapolation;
            throw OpenMMException(message.str());
        }
        const string& text = node.getStringProperty("values");
        vector<double> values;
        const char* p = text.c_str();
        while (true) {
            while (*p == ' ')
                p++;
            if (*p == '\0')
                break;
            char* end;
            errno = 0;
            double v = std::strtod(p, &end);
            if (end == p || (*end != ' ' && *end != '\0'))
                throw OpenMMException("LammpsSplineFunction deserialization: value " + std::to_string(values.size()) +
                                      " of the table is not a number");
            values.push_back(v);
            p = end;
        }
        return new LammpsSplineFunction(values, node.getDoubleProperty("spacing"),
                                        (LammpsSplineFunction::Extrapolation) extrapolation, node.getDoubleProperty("limit"),
                                        node.getStringProperty("description", ""));
    }
};

struct RegisterLammpsSplineProxy {
    RegisterLammpsSplineProxy() {
        // Lives as long as the process, like OpenMM's own proxies.
        SerializationProxy::registerProxy(typeid(LammpsSplineFunction), new LammpsSplineFunctionProxy());
    }
};

RegisterLammpsSplineProxy registerLammpsSplineProxy;

} // namespace
