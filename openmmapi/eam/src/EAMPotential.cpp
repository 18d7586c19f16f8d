/* openmm-density: EAMPotential, the potential files read (EAMFileReaders.h) and what they give.
 * The tables for a set of elements are in EAMTables.cpp, the force built from them in
 * EAMForceBuilder.cpp.
 * Licensed under the MIT licence (see LICENSE). */

#include "EAMPotential.h"
#include "EAMFileContents.h"
#include "EAMFileReaders.h"
#include "EAMForceBuilder.h"
#include "EAMHeaderLines.h"
#include "openmm/OpenMMException.h"
#include <algorithm>
#include <set>
#include <sstream>

using namespace DensityPlugin;
using OpenMM::OpenMMException;
using std::string;
using std::vector;

// e N_A / 1000 with the exact SI values e = 1.602176634e-19 C, N_A = 6.02214076e23 /mol
// (2019 redefinition): 96.48533212331001... kJ/mol, written out to the nearest double.
const double EAMPotential::KJPerEV = 96.485332123310018;
const double EAMPotential::AngstromPerNm = 10.0;

namespace {

bool endsWith(const string& s, const string& suffix) {
    return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

void checkElement(int element, int count) {
    if (element < 0 || element >= count)
        throw OpenMMException("EAMPotential: element index " + indexText(element) + " out of range (the potential has " +
                              indexText(count) + " elements)");
}

} // namespace

EAMPotential::EAMPotential() : contents(new Contents()) {
}

EAMPotential::EAMPotential(const EAMPotential& other) : contents(new Contents(*other.contents)) {
}

EAMPotential& EAMPotential::operator=(const EAMPotential& other) {
    if (this != &other)
        contents.reset(new Contents(*other.contents));
    return *this;
}

EAMPotential::~EAMPotential() {
}

EAMPotential::EAMPotential(const string& path) : EAMPotential() {
    load(path);
}

EAMPotential::EAMPotential(const vector<string>& funcflPaths) : EAMPotential() {
    if (funcflPaths.empty())
        throw OpenMMException("EAMPotential: no files given");
    for (const string& path : funcflPaths)
        load(path, Funcfl);
}

EAMPotential::Format EAMPotential::formatOfPath(const string& path) {
    if (endsWith(path, ".eam.fs") || endsWith(path, ".fs"))
        return FinnisSinclair;
    if (endsWith(path, ".eam.alloy") || endsWith(path, ".alloy") || endsWith(path, ".setfl"))
        return Setfl;
    return Funcfl;
}

void EAMPotential::load(const string& path, const string& elementName) {
    load(path, formatOfPath(path), elementName);
}

void EAMPotential::load(const string& path, Format fileFormat, const string& elementName) {
    Contents& c = *contents;
    if (fileFormat != Funcfl && fileFormat != Setfl && fileFormat != FinnisSinclair)
        throw OpenMMException("EAMPotential: unknown file format");
    if (c.loaded && (fileFormat != Funcfl || c.format != Funcfl))
        throw OpenMMException("EAMPotential: cannot add '" + path + "' to a potential already read from '" + c.files[0] +
                              "'; only funcfl (.eam) files can be combined, one element each");
    if (fileFormat == Funcfl) {
        FuncflFile file = readFuncflFile(path, elementName);
        for (const EAMElement& other : c.elements)
            if (other.name == file.element.name)
                throw OpenMMException("EAMPotential: '" + path + "' is for element " + file.element.name +
                                      ", which an earlier file already gives; pass another element name to load()");
        c.elements.push_back(file.element);
        c.funcfl.push_back(file);
    }
    else {
        c.setfl = fileFormat == Setfl ? readSetflFile(path) : readFinnisSinclairFile(path);
        c.elements = c.setfl.elements;
    }
    c.format = fileFormat;
    c.loaded = true;
    c.files.push_back(path);
    c.elementNames.clear();
    for (const EAMElement& e : c.elements)
        c.elementNames.push_back(e.name);
}

EAMPotential::Format EAMPotential::getFormat() const {
    return contents->format;
}

int EAMPotential::getNumElements() const {
    return contents->elements.size();
}

const vector<string>& EAMPotential::getElements() const {
    return contents->elementNames;
}

int EAMPotential::getElementIndex(const string& element) const {
    const vector<string>& names = contents->elementNames;
    auto found = std::find(names.begin(), names.end(), element);
    return found == names.end() ? -1 : (int) (found - names.begin());
}

double EAMPotential::getCutoff() const {
    if (!contents->loaded)
        throw OpenMMException("EAMPotential: no potential file has been read");
    if (contents->format != Funcfl)
        return contents->setfl.grid.cutoff / AngstromPerNm;
    double largest = 0;
    for (const FuncflFile& f : contents->funcfl)
        largest = std::max(largest, f.grid.cutoff);
    return largest / AngstromPerNm;
}

double EAMPotential::getMass(int element) const {
    checkElement(element, contents->elements.size());
    return contents->elements[element].mass;
}

vector<double> EAMPotential::getMasses() const {
    vector<double> masses;
    for (const EAMElement& e : contents->elements)
        masses.push_back(e.mass);
    return masses;
}

int EAMPotential::getAtomicNumber(int element) const {
    checkElement(element, contents->elements.size());
    return contents->elements[element].atomicNumber;
}

double EAMPotential::getLatticeConstant(int element) const {
    checkElement(element, contents->elements.size());
    return contents->elements[element].latticeConstant;
}

const string& EAMPotential::getLatticeType(int element) const {
    checkElement(element, contents->elements.size());
    return contents->elements[element].latticeType;
}

const vector<string>& EAMPotential::getFiles() const {
    return contents->files;
}

CustomDensityForce* EAMPotential::createForce(const vector<string>& elementOfEachAtom, bool lammpsInterpolation,
                                              CustomDensityForce::NonbondedMethod method) const {
    if (!contents->loaded)
        throw OpenMMException("EAMPotential: no potential file has been read");
    vector<int> indices(elementOfEachAtom.size());
    for (int i = 0; i < (int) elementOfEachAtom.size(); i++) {
        indices[i] = getElementIndex(elementOfEachAtom[i]);
        if (indices[i] < 0) {
            std::stringstream s;
            s << "EAMPotential: particle " << i << " is of element '" << elementOfEachAtom[i]
              << "', which the potential does not have (it has:";
            for (const string& name : contents->elementNames)
                s << " " << name;
            s << ")";
            throw OpenMMException(s.str());
        }
    }
    return createForceFromIndices(indices, lammpsInterpolation, method);
}

CustomDensityForce* EAMPotential::createForceFromIndices(const vector<int>& elementIndexOfEachAtom, bool lammpsInterpolation,
                                                         CustomDensityForce::NonbondedMethod method) const {
    if (!contents->loaded)
        throw OpenMMException("EAMPotential: no potential file has been read");
    if (method != CustomDensityForce::CutoffPeriodic && method != CustomDensityForce::CutoffNonPeriodic)
        throw OpenMMException("EAMPotential: the nonbonded method must be CutoffPeriodic or CutoffNonPeriodic "
                              "(EAM tables end at the potential's cutoff)");
    if (elementIndexOfEachAtom.empty())
        throw OpenMMException("EAMPotential: no particles given");
    std::set<int> usedSet;
    for (int a : elementIndexOfEachAtom) {
        checkElement(a, contents->elements.size());
        usedSet.insert(a);
    }
    EAMForceRequest request;
    request.elementNames = contents->elementNames;
    request.elementsInUse.assign(usedSet.begin(), usedSet.end());
    request.elementOfEachAtom = elementIndexOfEachAtom;
    request.perPairDensity = contents->format == FinnisSinclair;
    request.lammpsInterpolation = lammpsInterpolation;
    request.method = method;
    return buildEAMForce(getTables(request.elementsInUse), request);
}
