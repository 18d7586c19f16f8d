/* openmm-density: reading EAM potential files (funcfl, setfl, Finnis-Sinclair) and making
 * a CustomDensityForce from them, with LAMMPS' conventions.
 * Licensed under the MIT licence (see LICENSE). */

#include "EAMPotential.h"
#include "LammpsSplineFunction.h"
#include "openmm/OpenMMException.h"
#include "openmm/TabulatedFunction.h"
#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <memory>
#include <set>
#include <sstream>

using namespace DensityPlugin;
using namespace OpenMM;
using std::string;
using std::vector;

const double EAMPotential::KJPerEV = 96.48533212;
const double EAMPotential::AngstromPerNm = 10.0;

namespace {

const char* const elementSymbols[] = {
    "H", "He", "Li", "Be", "B", "C", "N", "O", "F", "Ne", "Na", "Mg", "Al", "Si", "P", "S", "Cl", "Ar", "K", "Ca",
    "Sc", "Ti", "V", "Cr", "Mn", "Fe", "Co", "Ni", "Cu", "Zn", "Ga", "Ge", "As", "Se", "Br", "Kr", "Rb", "Sr", "Y",
    "Zr", "Nb", "Mo", "Tc", "Ru", "Rh", "Pd", "Ag", "Cd", "In", "Sn", "Sb", "Te", "I", "Xe", "Cs", "Ba", "La", "Ce",
    "Pr", "Nd", "Pm", "Sm", "Eu", "Gd", "Tb", "Dy", "Ho", "Er", "Tm", "Yb", "Lu", "Hf", "Ta", "W", "Re", "Os", "Ir",
    "Pt", "Au", "Hg", "Tl", "Pb", "Bi", "Po", "At", "Rn", "Fr", "Ra", "Ac", "Th", "Pa", "U", "Np", "Pu", "Am", "Cm",
    "Bk", "Cf", "Es", "Fm", "Md", "No", "Lr", "Rf", "Db", "Sg", "Bh", "Hs", "Mt", "Ds", "Rg", "Cn", "Nh", "Fl", "Mc",
    "Lv", "Ts", "Og"};

string symbolOf(int z) {
    if (z >= 1 && z <= (int) (sizeof(elementSymbols) / sizeof(elementSymbols[0])))
        return elementSymbols[z - 1];
    std::stringstream s;
    s << "Z" << z;
    return s.str();
}

bool endsWith(const string& s, const string& suffix) {
    return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

/**
 * Reads a potential file the way LAMMPS' potential file reader does: comment lines are
 * skipped whole; elsewhere text after '#' is ignored and blank lines are skipped; a header
 * line may continue onto the next lines until it has enough words; a table is read line
 * by line until it has its number of values (values beyond that on its last line are
 * ignored, as LAMMPS ignores them).  Every problem names the file, the line and what was
 * expected.
 */
class PotentialReader {
public:
    struct Word {
        string text;
        int line;
    };
    explicit PotentialReader(const string& path) : path(path), lineNumber(0) {
        input.open(path.c_str());
        if (!input)
            throw OpenMMException("EAM potential file '" + path + "': cannot open it for reading");
    }
    /** Skip one line (a comment line of the header). */
    void skipLine(const string& what) {
        string line;
        if (!std::getline(input, line))
            fail(lineNumber + 1, "the file ends where " + what + " was expected");
        lineNumber++;
    }
    /** The words of the next non-blank line, joined with following lines until there are at least count. */
    vector<Word> nextWords(int count, const string& what) {
        vector<Word> words;
        while ((int) words.size() < count || words.empty()) {
            std::stringstream s;
            s << "the file ends while reading " << what << " (expected " << count << " entries, found " << words.size() << ")";
            splitInto(nextLine(s.str()), words);
        }
        return words;
    }
    /** count numbers of a table, reading whole lines. */
    void nextTable(vector<double>& values, int count, const string& what) {
        values.clear();
        values.reserve(count);
        vector<Word> words;
        while ((int) values.size() < count) {
            std::stringstream s;
            s << "the file ends while reading " << what << ": expected " << count << " values, found " << values.size()
              << " (the table is truncated)";
            const string& line = nextLine(s.str());
            words.clear();
            splitInto(line, words);
            for (const Word& w : words) {
                if ((int) values.size() == count)
                    break;
                values.push_back(toDouble(w, "a number of " + what));
            }
        }
    }
    double toDouble(const Word& w, const string& what) const {
        const char* begin = w.text.c_str();
        char* end;
        errno = 0;
        double v = std::strtod(begin, &end);
        bool plain = true;
        for (char c : w.text)
            plain &= (std::isdigit((unsigned char) c) || c == '+' || c == '-' || c == '.' || c == 'e' || c == 'E');
        if (end == begin || *end != '\0' || !plain || !std::isfinite(v) || errno == ERANGE)
            fail(w.line, "expected " + what + ", found '" + w.text + "'");
        return v;
    }
    int toInt(const Word& w, const string& what) const {
        const char* begin = w.text.c_str();
        char* end;
        errno = 0;
        long v = std::strtol(begin, &end, 10);
        if (end == begin || *end != '\0' || errno == ERANGE || v > 1000000000L || v < -1000000000L)
            fail(w.line, "expected " + what + " (an integer), found '" + w.text + "'");
        return (int) v;
    }
    [[noreturn]] void fail(int line, const string& message) const {
        std::stringstream s;
        s << "EAM potential file '" << path << "', line " << line << ": " << message;
        throw OpenMMException(s.str());
    }
    int getLine() const {
        return lineNumber;
    }

private:
    /** The next line; at the end of the file, fail with the message given. */
    const string& nextLine(const string& endMessage) {
        if (!std::getline(input, current))
            fail(lineNumber + 1, endMessage);
        lineNumber++;
        return current;
    }
    void splitInto(const string& line, vector<Word>& words) const {
        string text = line.substr(0, line.find('#'));
        std::istringstream in(text);
        string w;
        while (in >> w)
            words.push_back(Word{w, lineNumber});
    }
    string path;
    std::ifstream input;
    string current;
    int lineNumber;
};

/** The grid line Nrho drho Nr dr cutoff of every format. */
void readGrid(PotentialReader& reader, int& nrho, double& drho, int& nr, double& dr, double& cutoff) {
    const string what = "the grid line 'Nrho drho Nr dr cutoff'";
    vector<PotentialReader::Word> w = reader.nextWords(5, what);
    nrho = reader.toInt(w[0], "Nrho in " + what);
    drho = reader.toDouble(w[1], "drho in " + what);
    nr = reader.toInt(w[2], "Nr in " + what);
    dr = reader.toDouble(w[3], "dr in " + what);
    cutoff = reader.toDouble(w[4], "the cutoff in " + what);
    std::stringstream problem;
    if (nrho < 5)
        problem << "Nrho must be at least 5, found " << nrho;
    else if (nr < 5)
        problem << "Nr must be at least 5, found " << nr;
    else if (!(drho > 0))
        problem << "drho must be positive, found " << drho;
    else if (!(dr > 0))
        problem << "dr must be positive, found " << dr;
    else if (!(cutoff > 0))
        problem << "the cutoff must be positive, found " << cutoff;
    if (!problem.str().empty())
        reader.fail(w[0].line, problem.str());
}

/** The element line Z mass [lattice-constant lattice-type]. */
void readElementLine(PotentialReader& reader, const string& element, int& z, double& mass, double& lattice, string& type) {
    const string what = "the element line 'Z mass lattice-constant lattice-type' of " + element;
    vector<PotentialReader::Word> w = reader.nextWords(2, what);
    z = reader.toInt(w[0], "the atomic number in " + what);
    mass = reader.toDouble(w[1], "the mass in " + what);
    lattice = 0;
    type = "";
    if (w.size() > 2) {
        char* end;
        double a = std::strtod(w[2].text.c_str(), &end);
        if (*end == '\0')
            lattice = a;
    }
    if (w.size() > 3)
        type = w[3].text;
    if (!(mass > 0))
        reader.fail(w[1].line, "the mass in " + what + " must be positive");
}

/**
 * LAMMPS' re-sampling of a funcfl table onto the common grid of several files: 4-point
 * Lagrange interpolation at x_m = m h (m = 0 .. points-1) of the file's table (spacing
 * fileSpacing), the stencil held inside the table.
 */
vector<double> resampleFuncfl(const vector<double>& table, double fileSpacing, double h, int points) {
    const double sixth = 1.0 / 6.0;
    int n = table.size();
    vector<double> out(points);
    for (int m = 0; m < points; m++) {
        double x = m * h;
        // 1-based position in the file's table and the stencil's second point k (1-based).
        double p = x / fileSpacing + 1.0;
        int k = static_cast<int>(p);
        k = std::max(std::min(k, n - 2), 2);
        p -= k;
        p = std::min(p, 2.0);
        double w1 = -sixth * p * (p - 1.0) * (p - 2.0);
        double w2 = 0.5 * (p * p - 1.0) * (p - 2.0);
        double w3 = -0.5 * p * (p + 1.0) * (p - 2.0);
        double w4 = sixth * p * (p * p - 1.0);
        out[m] = w1 * table[k - 2] + w2 * table[k - 1] + w3 * table[k] + w4 * table[k + 1];
    }
    return out;
}

string numberText(double x) {
    char buffer[40];
    std::snprintf(buffer, sizeof(buffer), "%.17g", x);
    return buffer;
}

string indexText(int i) {
    std::stringstream s;
    s << i;
    return s.str();
}

} // namespace

EAMPotential::EAMPotential() : format(Funcfl), loaded(false), nrho(0), nr(0), drho(0), dr(0), cutoff(0) {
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
    if (fileFormat != Funcfl && fileFormat != Setfl && fileFormat != FinnisSinclair)
        throw OpenMMException("EAMPotential: unknown file format");
    if (loaded && (fileFormat != Funcfl || format != Funcfl))
        throw OpenMMException("EAMPotential: cannot add '" + path + "' to a potential already read from '" + files[0] +
                              "'; only funcfl (.eam) files can be combined, one element each");
    if (fileFormat == Funcfl)
        readFuncfl(path, elementName);
    else
        readSetfl(path, fileFormat == FinnisSinclair);
    format = fileFormat;
    loaded = true;
    files.push_back(path);
    elementNames.clear();
    for (const Element& e : elements)
        elementNames.push_back(e.name);
}

void EAMPotential::readFuncfl(const string& path, const string& elementName) {
    PotentialReader reader(path);
    Element e;
    reader.skipLine("the comment line");
    readElementLine(reader, "the element", e.atomicNumber, e.mass, e.latticeConstant, e.latticeType);
    readGrid(reader, e.nrho, e.drho, e.nr, e.dr, e.cutoff);
    e.name = elementName.empty() ? symbolOf(e.atomicNumber) : elementName;
    for (const Element& other : elements)
        if (other.name == e.name)
            throw OpenMMException("EAMPotential: '" + path + "' is for element " + e.name +
                                  ", which an earlier file already gives; pass another element name to load()");
    reader.nextTable(e.F, e.nrho, "the embedding function F(rho)");
    reader.nextTable(e.Z, e.nr, "the effective charge Z(r)");
    reader.nextTable(e.rho, e.nr, "the density function rho(r)");
    elements.push_back(e);
}

void EAMPotential::readSetfl(const string& path, bool finnisSinclair) {
    PotentialReader reader(path);
    for (int i = 0; i < 3; i++)
        reader.skipLine("comment line " + indexText(i + 1));
    const string what = "the elements line 'N element1 ... elementN'";
    vector<PotentialReader::Word> w = reader.nextWords(1, what);
    int n = reader.toInt(w[0], "the number of elements in " + what);
    if (n < 1)
        reader.fail(w[0].line, "the number of elements must be at least 1, found " + w[0].text);
    if ((int) w.size() != n + 1) {
        std::stringstream s;
        s << "the elements line names " << w.size() - 1 << " elements but says there are " << n;
        reader.fail(w[0].line, s.str());
    }
    vector<Element> list(n);
    for (int i = 0; i < n; i++) {
        list[i].name = w[i + 1].text;
        for (int j = 0; j < i; j++)
            if (list[j].name == list[i].name)
                reader.fail(w[0].line, "element " + list[i].name + " is named twice");
    }
    readGrid(reader, nrho, drho, nr, dr, cutoff);
    F.assign(n, vector<double>());
    rho.assign(n, vector<vector<double> >(finnisSinclair ? n : 1));
    for (int i = 0; i < n; i++) {
        Element& e = list[i];
        readElementLine(reader, e.name, e.atomicNumber, e.mass, e.latticeConstant, e.latticeType);
        reader.nextTable(F[i], nrho, "the embedding function F(rho) of " + e.name);
        if (finnisSinclair)
            for (int j = 0; j < n; j++)
                reader.nextTable(rho[i][j], nr, "the density function rho(r) of " + e.name + " (for " + list[j].name + ")");
        else
            reader.nextTable(rho[i][0], nr, "the density function rho(r) of " + e.name);
        e.nrho = nrho;
        e.nr = nr;
        e.drho = drho;
        e.dr = dr;
        e.cutoff = cutoff;
    }
    rphi.assign(n, vector<vector<double> >(n));
    for (int i = 0; i < n; i++)
        for (int j = 0; j <= i; j++)
            reader.nextTable(rphi[i][j], nr, "the pair function r*phi(r) of " + list[i].name + "-" + list[j].name);
    elements = list;
}

EAMPotential::Format EAMPotential::getFormat() const {
    return format;
}

int EAMPotential::getNumElements() const {
    return elements.size();
}

const vector<string>& EAMPotential::getElements() const {
    return elementNames;
}

int EAMPotential::getElementIndex(const string& element) const {
    for (int i = 0; i < (int) elements.size(); i++)
        if (elements[i].name == element)
            return i;
    return -1;
}

double EAMPotential::getCutoff() const {
    if (!loaded)
        throw OpenMMException("EAMPotential: no potential file has been read");
    if (format != Funcfl)
        return cutoff / AngstromPerNm;
    double largest = 0;
    for (const Element& e : elements)
        largest = std::max(largest, e.cutoff);
    return largest / AngstromPerNm;
}

namespace {
void checkElement(int element, int count) {
    if (element < 0 || element >= count)
        throw OpenMMException("EAMPotential: element index " + indexText(element) + " out of range (the potential has " +
                              indexText(count) + " elements)");
}
} // namespace

double EAMPotential::getMass(int element) const {
    checkElement(element, elements.size());
    return elements[element].mass;
}

vector<double> EAMPotential::getMasses() const {
    vector<double> masses;
    for (const Element& e : elements)
        masses.push_back(e.mass);
    return masses;
}

int EAMPotential::getAtomicNumber(int element) const {
    checkElement(element, elements.size());
    return elements[element].atomicNumber;
}

double EAMPotential::getLatticeConstant(int element) const {
    checkElement(element, elements.size());
    return elements[element].latticeConstant;
}

const string& EAMPotential::getLatticeType(int element) const {
    checkElement(element, elements.size());
    return elements[element].latticeType;
}

const vector<string>& EAMPotential::getFiles() const {
    return files;
}

EAMPotential::Tables EAMPotential::getTables(const vector<int>& elementsInUse) const {
    if (!loaded)
        throw OpenMMException("EAMPotential: no potential file has been read");
    int n = elements.size();
    vector<bool> used(n, false);
    for (int a : elementsInUse) {
        checkElement(a, n);
        used[a] = true;
    }
    Tables t;
    t.embedding.assign(n, vector<double>());
    t.density.assign(n, vector<vector<double> >(n));
    t.rphi.assign(n, vector<vector<double> >(n));
    t.cutoff = getCutoff() * AngstromPerNm;
    if (format != Funcfl) {
        t.nrho = nrho;
        t.nr = nr;
        t.drho = drho;
        t.dr = dr;
        t.rhomax = (nrho - 1) * drho;
        for (int a = 0; a < n; a++) {
            if (!used[a])
                continue;
            t.embedding[a] = F[a];
            for (int b = 0; b < n; b++) {
                if (!used[b])
                    continue;
                // LAMMPS: the density at an atom of element a from one of element b is
                // the table of b (setfl), or the a-th table in the block of b (eam/fs).
                t.density[a][b] = format == FinnisSinclair ? rho[b][a] : rho[b][0];
                t.rphi[a][b] = a >= b ? rphi[a][b] : rphi[b][a];
            }
        }
        return t;
    }
    // funcfl: LAMMPS puts every file in use onto one grid, the largest spacings and ranges.
    double rmax = 0, rhomaxAll = 0;
    t.dr = t.drho = 0;
    for (int a = 0; a < n; a++) {
        if (!used[a])
            continue;
        const Element& e = elements[a];
        t.dr = std::max(t.dr, e.dr);
        t.drho = std::max(t.drho, e.drho);
        rmax = std::max(rmax, (e.nr - 1) * e.dr);
        rhomaxAll = std::max(rhomaxAll, (e.nrho - 1) * e.drho);
    }
    if (t.dr == 0)
        throw OpenMMException("EAMPotential: no elements in use");
    // LAMMPS' grid has this many points (note: one fewer than a single file's own table).
    t.nr = static_cast<int>(rmax / t.dr + 0.5);
    t.nrho = static_cast<int>(rhomaxAll / t.drho + 0.5);
    t.rhomax = rhomaxAll;
    if (t.nr < 5 || t.nrho < 5)
        throw OpenMMException("EAMPotential: the funcfl tables are too short to interpolate");
    vector<vector<double> > Z(n);
    for (int a = 0; a < n; a++) {
        if (!used[a])
            continue;
        const Element& e = elements[a];
        t.embedding[a] = resampleFuncfl(e.F, e.drho, t.drho, t.nrho);
        vector<double> density = resampleFuncfl(e.rho, e.dr, t.dr, t.nr);
        for (int b = 0; b < n; b++)
            if (used[b])
                t.density[b][a] = density;
        Z[a] = resampleFuncfl(e.Z, e.dr, t.dr, t.nr);
    }
    // r phi = 27.2 eV/Hartree * 0.529 Angstrom/Bohr * Z_i Z_j, with i the later file.
    for (int a = 0; a < n; a++)
        for (int b = 0; b <= a; b++) {
            if (!used[a] || !used[b])
                continue;
            vector<double> table(t.nr);
            for (int m = 0; m < t.nr; m++)
                table[m] = 27.2 * 0.529 * Z[a][m] * Z[b][m];
            t.rphi[a][b] = table;
            t.rphi[b][a] = table;
        }
    return t;
}

CustomDensityForce* EAMPotential::createForce(const vector<string>& elementOfEachAtom, bool lammpsInterpolation,
                                              CustomDensityForce::NonbondedMethod method) const {
    if (!loaded)
        throw OpenMMException("EAMPotential: no potential file has been read");
    vector<int> indices(elementOfEachAtom.size());
    for (int i = 0; i < (int) elementOfEachAtom.size(); i++) {
        indices[i] = getElementIndex(elementOfEachAtom[i]);
        if (indices[i] < 0) {
            std::stringstream s;
            s << "EAMPotential: particle " << i << " is of element '" << elementOfEachAtom[i]
              << "', which the potential does not have (it has:";
            for (const string& name : elementNames)
                s << " " << name;
            s << ")";
            throw OpenMMException(s.str());
        }
    }
    return createForceFromIndices(indices, lammpsInterpolation, method);
}

CustomDensityForce* EAMPotential::createForceFromIndices(const vector<int>& elementIndexOfEachAtom, bool lammpsInterpolation,
                                                         CustomDensityForce::NonbondedMethod method) const {
    if (!loaded)
        throw OpenMMException("EAMPotential: no potential file has been read");
    if (method != CustomDensityForce::CutoffPeriodic && method != CustomDensityForce::CutoffNonPeriodic)
        throw OpenMMException("EAMPotential: the nonbonded method must be CutoffPeriodic or CutoffNonPeriodic "
                              "(EAM tables end at the potential's cutoff)");
    if (elementIndexOfEachAtom.empty())
        throw OpenMMException("EAMPotential: no particles given");
    std::set<int> usedSet;
    for (int a : elementIndexOfEachAtom) {
        checkElement(a, elements.size());
        usedSet.insert(a);
    }
    vector<int> used(usedSet.begin(), usedSet.end());
    Tables t = getTables(used);
    const string kj = numberText(KJPerEV);
    const string toAngstrom = "(10*r)";

    std::unique_ptr<CustomDensityForce> force(new CustomDensityForce());
    force->setName("EAM");
    force->setNonbondedMethod(method);
    force->setCutoffDistance(t.cutoff / AngstromPerNm);
    force->setIncludeSelfDensity(false);

    // A table as a tabulated function of the force: LAMMPS' spline or OpenMM's.
    auto addTable = [&](const string& name, const vector<double>& values, double spacing, bool embedding,
                        const string& description) {
        TabulatedFunction* function;
        if (lammpsInterpolation)
            function = new LammpsSplineFunction(values, spacing,
                                                embedding ? LammpsSplineFunction::Embedding : LammpsSplineFunction::Radial,
                                                embedding ? t.rhomax : t.cutoff, description);
        else
            function = new Continuous1DFunction(values, 0.0, (values.size() - 1) * spacing);
        force->addTabulatedFunction(name, function);
    };

    bool perPairDensity = format == FinnisSinclair;
    for (int a : used) {
        const string& A = elements[a].name;
        string name = "eamF_" + indexText(a);
        addTable(name, t.embedding[a], t.drho, true, A + ": embedding energy F(rho) (eV)");
        if (lammpsInterpolation)
            force->setEmbeddingFunction(kj + "*" + name + "(rho)", a);
        else {
            // OpenMM's spline is zero outside its table: continue F linearly past its end.
            const vector<double>& f = t.embedding[a];
            int last = f.size() - 1;
            double end = last * t.drho;
            double slope = (f[last] - f[last - 1]) / t.drho;
            force->setEmbeddingFunction(kj + "*select(step(rho-" + numberText(end) + "), " + numberText(f[last]) + "+" +
                                            numberText(slope) + "*(rho-" + numberText(end) + "), " + name + "(rho))",
                                        a);
        }
        if (!perPairDensity) {
            string densityName = "eamRho_" + indexText(a);
            addTable(densityName, t.density[a][a], t.dr, false, A + ": density rho(r)");
        }
    }
    for (int a : used)
        for (int b : used) {
            string densityName;
            if (perPairDensity) {
                densityName = "eamRho_" + indexText(a) + "_" + indexText(b);
                addTable(densityName, t.density[a][b], t.dr, false,
                         elements[b].name + " at " + elements[a].name + ": density rho(r)");
            }
            else
                densityName = "eamRho_" + indexText(b);
            force->setDensityFunction(densityName + toAngstrom, a, b);
            if (b < a)
                continue;
            string pairName = "eamRPhi_" + indexText(a) + "_" + indexText(b);
            addTable(pairName, t.rphi[a][b], t.dr, false,
                     elements[a].name + "-" + elements[b].name + ": r*phi(r) (eV Angstrom)");
            force->setPairFunction(kj + "*" + pairName + toAngstrom + "/" + toAngstrom, a, b);
        }
    for (int a : elementIndexOfEachAtom)
        force->addParticle(a, 1.0);
    return force.release();
}

long long EAMPotential::getNumOutOfRange(const CustomDensityForce& force) {
    long long count = 0;
    for (int i = 0; i < force.getNumTabulatedFunctions(); i++) {
        const LammpsSplineFunction* f = dynamic_cast<const LammpsSplineFunction*>(&force.getTabulatedFunction(i));
        if (f != NULL)
            count += f->getNumOutOfRange();
    }
    return count;
}

void EAMPotential::resetOutOfRange(const CustomDensityForce& force) {
    for (int i = 0; i < force.getNumTabulatedFunctions(); i++) {
        const LammpsSplineFunction* f = dynamic_cast<const LammpsSplineFunction*>(&force.getTabulatedFunction(i));
        if (f != NULL)
            f->resetOutOfRangeCount();
    }
}
