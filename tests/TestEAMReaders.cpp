/* The EAM file readers on files written here from analytic functions, so that every number
 * is known without LAMMPS: units (eV -> kJ/mol, Angstrom -> nm), which table is used at
 * which atom (setfl: the neighbour's density; Finnis-Sinclair: the ordered pair's, as
 * LAMMPS reads the file), funcfl's pair term 27.2*0.529 Z_i Z_j / r, masses; and the
 * errors: truncated tables, non-numeric entries, bytes that are not UTF-8, bad header lines,
 * funcfl counts that disagree with the tables, missing files, mixed formats, unknown
 * elements, each naming the file, the line and what was expected; and the exact kJ/mol per
 * eV. */

#include "DensityTestUtilities.h"
#include "CustomDensityForce.h"
#include "EAMPotential.h"
#include "openmm/Context.h"
#include "openmm/Platform.h"
#include "openmm/State.h"
#include "openmm/System.h"
#include "openmm/VerletIntegrator.h"
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <functional>
#include <memory>
#include <sstream>
#include <unistd.h>

using namespace DensityPlugin;
using namespace OpenMM;
using std::string;
using std::vector;

namespace {

const double kj = EAMPotential::KJPerEV;
const int NRHO = 2001, NR = 3001;
const double DRHO = 0.005, DR = 0.002, RC = 5.8;

// Analytic functions (eV, Angstrom), smooth at the cutoff.
double taper(double r) {
    return r < RC ? std::pow((RC - r) / RC, 4) : 0.0;
}
double embed(int a, double rho) {
    return -(1.0 + 0.4 * a) * std::sqrt(rho) + 0.05 * (1 + a) * rho * rho;
}
// Finnis-Sinclair: density an atom of element i gives one of element j.
double densityOf(int i, int j, double r) {
    return (0.8 + 0.3 * i) * (1.0 + 0.25 * j) * std::exp(-0.9 * r) * taper(r) * 20.0;
}
double pairPhi(int a, int b, double r) {
    double scale = 0.6 + 0.2 * (a + b);
    return scale * (std::exp(-2.0 * (r - 2.5)) - 2.0 * std::exp(-1.0 * (r - 2.5))) * taper(r);
}
double charge(int a, double r) {
    return (1.0 + 0.5 * a) * std::exp(-0.7 * r) * taper(r) * 3.0;
}

struct Scratch {
    string dir;
    Scratch() {
        char name[] = "/tmp/openmm-density-readers-XXXXXX";
        if (mkdtemp(name) == NULL)
            throw OpenMMException("cannot create a scratch directory");
        dir = name;
    }
    ~Scratch() {
        std::system(("rm -rf '" + dir + "'").c_str());
    }
};

/** Writes a table five numbers a line, remembering line numbers. */
struct Writer {
    std::ofstream out;
    int line = 0;
    explicit Writer(const string& path) : out(path.c_str()) {
        out.precision(17);
    }
    void text(const string& s) {
        out << s << "\n";
        line++;
    }
    // Returns the line of the table's first value.
    int table(const std::function<double(int)>& f, int n) {
        int first = line + 1;
        for (int k = 0; k < n; k++) {
            out << f(k) << ((k % 5 == 4 || k == n - 1) ? "\n" : " ");
            if (k % 5 == 4 || k == n - 1)
                line++;
        }
        return first;
    }
};

const char* names[] = {"Al", "Fe", "Ni"};
const double masses[] = {26.98, 55.845, 58.69};

/** A setfl (or Finnis-Sinclair) file of n elements; returns the line of each table start. */
vector<int> writeSetfl(const string& path, int n, bool fs) {
    Writer w(path);
    vector<int> starts;
    w.text("synthetic EAM potential for openmm-density tests");
    w.text("# analytic functions");
    w.text("third comment line");
    std::stringstream elements;
    elements << n;
    for (int a = 0; a < n; a++)
        elements << " " << names[a];
    w.text(elements.str());
    std::stringstream grid;
    grid.precision(17);
    grid << NRHO << " " << DRHO << " " << NR << " " << DR << " " << RC;
    w.text(grid.str());
    for (int a = 0; a < n; a++) {
        std::stringstream header;
        header << 13 + a << " " << masses[a] << " 4.05 fcc";
        w.text(header.str());
        starts.push_back(w.table([&](int k) { return embed(a, k * DRHO); }, NRHO));
        if (fs)
            for (int j = 0; j < n; j++)
                starts.push_back(w.table([&](int k) { return densityOf(a, j, k * DR); }, NR));
        else
            starts.push_back(w.table([&](int k) { return densityOf(a, 0, k * DR); }, NR));
    }
    for (int a = 0; a < n; a++)
        for (int b = 0; b <= a; b++)
            starts.push_back(w.table([&](int k) { return k * DR * pairPhi(a, b, k * DR); }, NR));
    return starts;
}

void writeFuncfl(const string& path, int a) {
    Writer w(path);
    w.text("synthetic funcfl file");
    std::stringstream header;
    header << 13 + 13 * a << " " << masses[a] << " 4.05 FCC";
    w.text(header.str());
    std::stringstream grid;
    grid.precision(17);
    grid << NRHO << " " << DRHO << " " << NR << " " << DR << " " << RC;
    w.text(grid.str());
    w.table([&](int k) { return embed(a, k * DRHO); }, NRHO);
    w.table([&](int k) { return charge(a, k * DR); }, NR);
    w.table([&](int k) { return densityOf(a, 0, k * DR); }, NR);
}

/** Energy (kJ/mol), forces and densities of atoms at positions (Angstrom) of given elements, non-periodic. */
struct Evaluation {
    double energy;
    vector<Vec3> forces;
    vector<double> densities;
};
Evaluation evaluate(const EAMPotential& potential, const vector<string>& elements, const vector<Vec3>& angstrom,
                    bool lammps = true) {
    System system;
    for (const string& e : elements)
        system.addParticle(potential.getMass(potential.getElementIndex(e)));
    CustomDensityForce* force = potential.createForce(elements, lammps, CustomDensityForce::CutoffNonPeriodic);
    system.addForce(force);
    VerletIntegrator integrator(0.001);
    Context context(system, integrator, Platform::getPlatformByName("Reference"));
    vector<Vec3> nm;
    for (const Vec3& p : angstrom)
        nm.push_back(p * 0.1);
    context.setPositions(nm);
    State state = context.getState(State::Energy | State::Forces);
    return Evaluation{state.getPotentialEnergy(), state.getForces(), force->getDensities(context)};
}

// Three atoms of elements ea, eb, ec in a bent chain (Angstrom).
const vector<Vec3> trimer = {Vec3(0, 0, 0), Vec3(2.6, 0.3, -0.2), Vec3(4.1, 2.2, 0.5)};

double distance(int i, int j) {
    Vec3 d = trimer[i] - trimer[j];
    return std::sqrt(d.dot(d));
}

void testSetfl(const string& path, bool fs) {
    EAMPotential p(path);
    ASSERT(p.getFormat() == (fs ? EAMPotential::FinnisSinclair : EAMPotential::Setfl));
    ASSERT_EQUAL(3, p.getNumElements());
    ASSERT(p.getElements()[1] == "Fe");
    ASSERT_EQUAL(1, p.getElementIndex("Fe"));
    ASSERT_EQUAL(-1, p.getElementIndex("Cu"));
    ASSERT_EQUAL_TOL(55.845, p.getMass(1), 1e-15);
    ASSERT_EQUAL_TOL(RC / 10, p.getCutoff(), 1e-15);
    ASSERT_EQUAL(14, p.getAtomicNumber(1));
    ASSERT(p.getLatticeType(0) == "fcc");

    vector<int> type = {2, 0, 1};
    vector<string> elements = {"Ni", "Al", "Fe"};
    // Expected densities: at atom i, sum over j of the density element t_j gives element t_i.
    vector<double> rho(3, 0.0);
    double energy = 0;
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++)
            if (i != j)
                rho[i] += densityOf(type[j], fs ? type[i] : 0, distance(i, j));
    for (int i = 0; i < 3; i++) {
        energy += embed(type[i], rho[i]);
        for (int j = i + 1; j < 3; j++)
            energy += pairPhi(type[i], type[j], distance(i, j));
    }
    Evaluation e = evaluate(p, elements, trimer);
    for (int i = 0; i < 3; i++)
        ASSERT_EQUAL_TOL(rho[i], e.densities[i], 1e-9);
    ASSERT_EQUAL_TOL(energy * kj, e.energy, 1e-9);
    // Forces: central differences of the analytic energy (eV/Angstrom -> kJ/mol/nm).
    const double h = 1e-5;
    for (int i = 0; i < 3; i++)
        for (int k = 0; k < 3; k++) {
            auto analytic = [&](double shift) {
                vector<Vec3> moved = trimer;
                moved[i][k] += shift;
                double total = 0;
                for (int a = 0; a < 3; a++) {
                    double r = 0;
                    for (int b = 0; b < 3; b++)
                        if (a != b) {
                            Vec3 d = moved[a] - moved[b];
                            r += densityOf(type[b], fs ? type[a] : 0, std::sqrt(d.dot(d)));
                        }
                    total += embed(type[a], r);
                    for (int b = a + 1; b < 3; b++) {
                        Vec3 d = moved[a] - moved[b];
                        total += pairPhi(type[a], type[b], std::sqrt(d.dot(d)));
                    }
                }
                return total;
            };
            double force = -(analytic(h) - analytic(-h)) / (2 * h) * kj * 10;
            ASSERT_EQUAL_TOL(force, e.forces[i][k], 1e-6);
        }
    // OpenMM's own splines of the same tables agree to interpolation accuracy.
    Evaluation c = evaluate(p, elements, trimer, false);
    ASSERT_EQUAL_TOL(energy * kj, c.energy, 1e-6);
}

void testFuncfl(const string& first, const string& second) {
    EAMPotential p(vector<string>{first, second});
    ASSERT(p.getFormat() == EAMPotential::Funcfl);
    ASSERT(p.getElements()[0] == "Al" && p.getElements()[1] == "Fe");  // Z = 13 and 26
    ASSERT_EQUAL_TOL(0.58, p.getCutoff(), 1e-15);
    // Two atoms at r: E = F_a(rho_b(r)) + F_b(rho_a(r)) + 27.2*0.529 Z_a Z_b / r.
    double r = 2.7;
    vector<Vec3> dimer = {Vec3(0, 0, 0), Vec3(r, 0, 0)};
    Evaluation e = evaluate(p, {"Al", "Fe"}, dimer);
    double expected = embed(0, densityOf(1, 0, r)) + embed(1, densityOf(0, 0, r)) + 27.2 * 0.529 * charge(0, r) * charge(1, r) / r;
    // (Interpolation error of sqrt(rho) at this grid: about 1e-9 relative.)
    ASSERT_EQUAL_TOL(expected * kj, e.energy, 1e-8);
    ASSERT_EQUAL_TOL(densityOf(1, 0, r), e.densities[0], 1e-9);
}

string readAll(const string& path) {
    std::ifstream in(path.c_str());
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
}

void writeText(const string& path, const string& text) {
    std::ofstream out(path.c_str());
    out << text;
}

// Replace the first token of a given (1-based) line.
string replaceFirstToken(const string& text, int line, const string& token) {
    std::istringstream in(text);
    std::stringstream out;
    string l;
    int n = 0;
    while (std::getline(in, l)) {
        n++;
        if (n == line) {
            std::istringstream words(l);
            string first, rest;
            words >> first;
            std::getline(words, rest);
            l = token + rest;
        }
        out << l << "\n";
    }
    return out.str();
}

string keepLines(const string& text, int count) {
    std::istringstream in(text);
    std::stringstream out;
    string l;
    for (int n = 0; n < count && std::getline(in, l); n++)
        out << l << "\n";
    return out.str();
}

void testErrors(const Scratch& s, const string& setfl, const vector<int>& starts) {
    string text = readAll(setfl);
    int lines = std::count(text.begin(), text.end(), '\n');
    string bad = s.dir + "/bad.eam.alloy";

    // Truncated: the last pair table stops two lines short.
    writeText(bad, keepLines(text, lines - 2));
    std::stringstream where;
    where << "'" << bad << "', line " << lines - 1;
    DensityTest::assertThrowsWith([&]() { EAMPotential p(bad); }, where.str(), "a truncated file (line)");
    DensityTest::assertThrowsWith([&]() { EAMPotential p(bad); }, "r*phi(r) of Ni-Ni: expected 3001 values, found 2995",
                                  "a truncated file (what)");

    // A non-numeric entry in the embedding table of Fe (the third table of the file).
    int line = starts[2] + 7;
    writeText(bad, replaceFirstToken(text, line, "0.5q"));
    where.str("");
    where << "line " << line << ": expected a number of the embedding function F(rho) of Fe, found '0.5q'";
    DensityTest::assertThrowsWith([&]() { EAMPotential p(bad); }, where.str(), "a non-numeric entry");
    // Fortran's D exponents are not numbers for LAMMPS either.
    writeText(bad, replaceFirstToken(text, line, "1.0D-03"));
    DensityTest::assertThrowsWith([&]() { EAMPotential p(bad); }, "found '1.0D-03'", "a Fortran exponent");

    // Header errors.
    writeText(bad, replaceFirstToken(text, 4, "2"));
    DensityTest::assertThrowsWith([&]() { EAMPotential p(bad); }, "line 4: the elements line names 3 elements but says there are 2",
                                  "a wrong element count");
    std::string gridBroken = text;
    {
        std::istringstream in(text);
        std::stringstream out;
        string l;
        int n = 0;
        while (std::getline(in, l)) {
            if (++n == 5)
                l = "2001 0.005 abc 0.002 5.8";
            out << l << "\n";
        }
        gridBroken = out.str();
    }
    writeText(bad, gridBroken);
    DensityTest::assertThrowsWith([&]() { EAMPotential p(bad); }, "line 5: expected Nr in the grid line 'Nrho drho Nr dr cutoff' (an integer), found 'abc'",
                                  "a non-integer Nr");
    writeText(bad, replaceFirstToken(text, 5, "3"));
    DensityTest::assertThrowsWith([&]() { EAMPotential p(bad); }, "line 5: Nrho must be at least 5", "a tiny table");
    writeText(bad, keepLines(text, 3));
    DensityTest::assertThrowsWith([&]() { EAMPotential p(bad); }, "the file ends while reading the elements line", "an empty file");
    writeText(bad, "");
    DensityTest::assertThrowsWith([&]() { EAMPotential p(bad); }, "line 1: the file ends where comment line 1 was expected",
                                  "an empty file");

    // Files and formats.
    DensityTest::assertThrowsWith([&]() { EAMPotential p(s.dir + "/missing.eam"); }, "cannot open", "a missing file");
    EAMPotential funcfl(s.dir + "/a.eam");
    DensityTest::assertThrowsWith([&]() { funcfl.load(setfl); }, "only funcfl (.eam) files can be combined", "mixed formats");
    DensityTest::assertThrowsWith([&]() { funcfl.load(s.dir + "/a.eam"); }, "already gives", "the same element twice");
    funcfl.load(s.dir + "/a.eam", "Al2");  // under another name it is fine
    ASSERT(funcfl.getElements()[1] == "Al2");
    EAMPotential alloy(setfl);
    DensityTest::assertThrowsWith([&]() { alloy.createForce({"Al", "Cu"}); }, "particle 1 is of element 'Cu', which the potential does not have (it has: Al Fe Ni)",
                                  "an unknown element");
    DensityTest::assertThrowsWith([&]() { alloy.createForce({"Al"}, true, CustomDensityForce::NoCutoff); }, "CutoffPeriodic or CutoffNonPeriodic",
                                  "NoCutoff");
    DensityTest::assertThrowsWith([&]() { EAMPotential().createForce({"Al"}); }, "no potential file has been read", "an empty potential");

    // A byte that is not UTF-8 is shown escaped (Python could not show the message otherwise).
    writeText(bad, replaceFirstToken(text, line, "0.5\xff"));
    DensityTest::assertThrowsWith([&]() { EAMPotential p(bad); }, "found '0.5\\xff'", "a byte that is not UTF-8");
}

/** funcfl: a grid line whose counts disagree with the tables is refused, not read shifted. */
void testFuncflCounts(const Scratch& s) {
    string good = readAll(s.dir + "/a.eam");
    string bad = s.dir + "/shifted.eam";
    // Nrho 5 too small: the tables would be read shifted (four values at the end of a line skipped, one left over).
    std::stringstream grid;
    grid.precision(17);
    grid << NRHO - 5 << " " << DRHO << " " << NR << " " << DR << " " << RC;
    std::istringstream in(good);
    std::stringstream out;
    string l;
    for (int n = 1; std::getline(in, l); n++)
        out << (n == 3 ? grid.str() : l) << "\n";
    writeText(bad, out.str());
    DensityTest::assertThrowsWith([&]() { EAMPotential p(bad); },
                                  "gives Nrho = 1996 and Nr = 3001, so 7998 table values (F, then Z and rho), but the file holds 5 more",
                                  "a funcfl Nrho smaller than its table");
    DensityTest::assertThrowsWith([&]() { EAMPotential p(bad); }, "the counts disagree with the tables", "a funcfl count (what)");
    // Nrho 2 too small: one value of F's last full line would be skipped, one is left at the end.
    grid.str("");
    grid << NRHO - 2 << " " << DRHO << " " << NR << " " << DR << " " << RC;
    std::istringstream in2(good);
    out.str("");
    for (int n = 1; std::getline(in2, l); n++)
        out << (n == 3 ? grid.str() : l) << "\n";
    writeText(bad, out.str());
    DensityTest::assertThrowsWith([&]() { EAMPotential p(bad); }, "holds 2 more (1 at the ends of tables' last lines)",
                                  "a funcfl Nrho two smaller than its table");
    // Too large: the last table is truncated.
    writeText(bad, replaceFirstToken(good, 3, "2006"));
    DensityTest::assertThrowsWith([&]() { EAMPotential p(bad); }, "the table is truncated", "a funcfl Nrho larger than its table");
}

/** 1 eV in kJ/mol: e N_A / 1000 with the exact SI values, to the nearest double. */
void testUnitConstant() {
    // 1.602176634 * 6.02214076 = 9.648533212331001 84 (exact), so e N_A / 1000 = 96.4853321233100184.
    ASSERT(EAMPotential::KJPerEV == 96.485332123310018);
    long double exact = 96.4853321233100184L;
    double below = std::nextafter(EAMPotential::KJPerEV, 0.0), above = std::nextafter(EAMPotential::KJPerEV, 200.0);
    ASSERT(std::fabs((long double) EAMPotential::KJPerEV - exact) <= std::fabs((long double) below - exact));
    ASSERT(std::fabs((long double) EAMPotential::KJPerEV - exact) <= std::fabs((long double) above - exact));
    // The value used before (96.48533212) is 3.4e-11 relative off: far more than round-off.
    ASSERT(std::fabs(96.48533212 / EAMPotential::KJPerEV - 1) > 3e-11);
}

void run() {
    Scratch s;
    string setfl = s.dir + "/synthetic.eam.alloy";
    string fs = s.dir + "/synthetic.eam.fs";
    vector<int> starts = writeSetfl(setfl, 3, false);
    writeSetfl(fs, 3, true);
    writeFuncfl(s.dir + "/a.eam", 0);
    writeFuncfl(s.dir + "/b.eam", 1);
    ASSERT(EAMPotential::formatOfPath(setfl) == EAMPotential::Setfl);
    ASSERT(EAMPotential::formatOfPath(fs) == EAMPotential::FinnisSinclair);
    ASSERT(EAMPotential::formatOfPath(s.dir + "/a.eam") == EAMPotential::Funcfl);
    testSetfl(setfl, false);
    testSetfl(fs, true);
    testFuncfl(s.dir + "/a.eam", s.dir + "/b.eam");
    testErrors(s, setfl, starts);
    testFuncflCounts(s);
    testUnitConstant();
}

} // namespace

DENSITY_TEST_MAIN(run)
