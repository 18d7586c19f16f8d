#ifndef OPENMM_DENSITY_EAM_POTENTIAL_H_
#define OPENMM_DENSITY_EAM_POTENTIAL_H_

/* openmm-density: embedded-atom-method potential files (LAMMPS / NIST formats) as a
 * CustomDensityForce.  Part of libOpenMMDensityEAM (openmmapi/eam/), the file readers kept
 * out of the core library libOpenMMDensity.
 * Licensed under the MIT licence (see LICENSE). */

#include "CustomDensityForce.h"
#include "internal/windowsExportDensityEAM.h"
#include <memory>
#include <string>
#include <vector>

namespace DensityPlugin {

/**
 * An embedded-atom-method (EAM) potential read from the tabulated file formats of LAMMPS
 * (and of the NIST Interatomic Potentials Repository):
 *
 *  - <b>funcfl</b> (<tt>.eam</tt>, DYNAMO single element, LAMMPS <tt>pair_style eam</tt>):
 *    F(rho), an effective charge Z(r) and rho(r).  The pair term is
 *    phi_ij(r) = 27.2 * 0.529 * Z_i(r) Z_j(r) / r (eV, r in Angstrom; the constants are
 *    LAMMPS' Hartree and Bohr); several funcfl files can be loaded, one element each, and
 *    their cross pairs use Z_i Z_j, with every table re-sampled onto one grid exactly as
 *    LAMMPS does (the largest spacings and ranges of the files in use).
 *  - <b>setfl</b> (<tt>.eam.alloy</tt>, LAMMPS <tt>pair_style eam/alloy</tt>): per element
 *    F(rho) and rho(r), and r*phi(r) for each pair of elements.
 *  - <b>Finnis-Sinclair</b> (<tt>.eam.fs</tt>, LAMMPS <tt>pair_style eam/fs</tt>): as setfl
 *    but with a density function for every ordered pair of elements.
 *
 * createForce() turns it into a CustomDensityForce whose particle types are the element
 * indices (getElements() order), with
 *     F_a(rho) = KJPerEV * F_a^file(rho)                 (kJ/mol; 1 eV = 96.485332123310018 kJ/mol)
 *     f_ab(r)  = rho_ab^file(10 r)                       (r in nm, 10 r in Angstrom)
 *     phi_ab(r) = KJPerEV * [r phi]_ab^file(10 r) / (10 r)
 * no self density, the file's cutoff, and by default the tables interpolated exactly as
 * LAMMPS interpolates them (LammpsSplineFunction, including LAMMPS' behaviour beyond the
 * tables), so that energies and forces agree with LAMMPS to round-off; OpenMM's natural
 * cubic splines (Continuous1DFunction) are the alternative.  Masses (daltons) come from
 * the file.  Per-atom energies as LAMMPS' compute pe/atom gives them for EAM come from
 * CustomDensityForce::getParticleEnergies(), per-atom virials (stresses) from
 * CustomDensityForce::getParticleVirials().
 *
 * Read errors throw an OpenMMException naming the file, the line and what was expected;
 * truncated tables, non-numeric entries and (funcfl) a header whose counts disagree with the
 * number of values in the file are errors.
 */
class OPENMM_EXPORT_DENSITY_EAM EAMPotential {
public:
    /** The file formats. */
    enum Format {
        Funcfl = 0,
        Setfl = 1,
        FinnisSinclair = 2
    };
    /** kJ/mol per eV: e N_A / 1000 with the exact SI values e = 1.602176634e-19 C and
     * N_A = 6.02214076e23 /mol, i.e. 96.485332123310018 (the nearest double). */
    static const double KJPerEV;
    /** Angstrom per nm. */
    static const double AngstromPerNm;

    /** An empty potential; add files with load(). */
    EAMPotential();
    EAMPotential(const EAMPotential& other);
    EAMPotential& operator=(const EAMPotential& other);
    ~EAMPotential();
    /** Read one file; the format follows from its name (see formatOfPath()). */
    explicit EAMPotential(const std::string& path);
    /** Read several funcfl files, one element each (like several LAMMPS pair_coeff lines). */
    explicit EAMPotential(const std::vector<std::string>& funcflPaths);

    /** The format a file name implies: *.eam.fs -> FinnisSinclair, *.eam.alloy or *.setfl ->
     * Setfl, otherwise (*.eam, *.funcfl) Funcfl. */
    static Format formatOfPath(const std::string& path);
    /**
     * Read a file (format from its name).  Setfl and Finnis-Sinclair files hold the whole
     * potential; funcfl files add one element each, named elementName or, by default, the
     * chemical symbol of the atomic number on the file's second line.  Formats cannot be
     * mixed.
     */
    void load(const std::string& path, const std::string& elementName = "");
    /** Read a file of the given format. */
    void load(const std::string& path, Format format, const std::string& elementName = "");

    Format getFormat() const;
    int getNumElements() const;
    /** The element names, in file order: the particle types of createForce(). */
    const std::vector<std::string>& getElements() const;
    /** The index of an element, or -1. */
    int getElementIndex(const std::string& element) const;
    /** The cutoff (nm): the file's, or the largest of the funcfl files' as LAMMPS takes it. */
    double getCutoff() const;
    /** The mass of an element (daltons = g/mol), as given by the file. */
    double getMass(int element) const;
    std::vector<double> getMasses() const;
    /** Atomic number, lattice constant (Angstrom) and lattice type given by the file for an element. */
    int getAtomicNumber(int element) const;
    double getLatticeConstant(int element) const;
    const std::string& getLatticeType(int element) const;
    /** The files read, in order. */
    const std::vector<std::string>& getFiles() const;

    /**
     * A CustomDensityForce for particles of the given elements (one name per particle,
     * e.g. "Cu"; names as in getElements()).  Only elements present get functions; the
     * caller owns the force.
     * @param elementOfEachAtom    the element of every particle, in System order
     * @param lammpsInterpolation  true: LAMMPS' own interpolation (LammpsSplineFunction);
     *                             false: OpenMM's Continuous1DFunction, with F continued
     *                             linearly beyond the table (slope of its last interval)
     * @param method               CutoffPeriodic (default) or CutoffNonPeriodic (NoCutoff is
     *                             refused: EAM tables end at the cutoff)
     */
    CustomDensityForce* createForce(const std::vector<std::string>& elementOfEachAtom, bool lammpsInterpolation = true,
                                    CustomDensityForce::NonbondedMethod method = CustomDensityForce::CutoffPeriodic) const;
    /** As createForce(vector<string>, ...) with element indices instead of names. */
    CustomDensityForce* createForceFromIndices(const std::vector<int>& elementIndexOfEachAtom, bool lammpsInterpolation = true,
                                               CustomDensityForce::NonbondedMethod method = CustomDensityForce::CutoffPeriodic) const;

    /** The tables in LAMMPS' form for a set of elements (what createForce() uses), eV and
     * Angstrom; for funcfl the grid depends on which elements are in use. */
    struct Tables {
        int nrho, nr;
        double drho, dr, rhomax, cutoff;
        /** embedding[a]: F_a at rho = k drho. */
        std::vector<std::vector<double> > embedding;
        /** density[a][b]: the density a particle of element b gives one of element a, at r = k dr. */
        std::vector<std::vector<std::vector<double> > > density;
        /** rphi[a][b]: r * phi_ab(r) at r = k dr (eV Angstrom), symmetric. */
        std::vector<std::vector<std::vector<double> > > rphi;
    };
    /** The tables for the given element indices (entries for other elements are left empty). */
    Tables getTables(const std::vector<int>& elementsInUse) const;

private:
    /** What the files gave (EAMFileContents.h): the elements and their tables. */
    struct Contents;
    std::unique_ptr<Contents> contents;
};

// getNumTableEvaluationsOutOfRange(force) and resetTableEvaluationsOutOfRange(force), which read
// counts kept inside the force's tables and shared by every Context, are gone: the counts are
// per Context now, CustomDensityForce::getNumTableEvaluationsOutOfRange(context) and
// resetTableEvaluationsOutOfRange(context) (Python: openmmdensity.eam.numOutOfRange(context, force)).

} // namespace DensityPlugin

#endif
