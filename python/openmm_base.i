/* Declarations of the OpenMM classes that openmmdensity's interface refers to.
 *
 * Debian's python3-openmm ships its compiled module but not OpenMM's SWIG interface files,
 * so this file declares, by hand, just enough of those classes for SWIG to know their
 * names and the class hierarchy.  It is pulled in with
 *     %import(module="openmm.openmm") "openmm_base.i"
 * which generates no wrappers for these classes: at run time the types are shared with
 * openmm's own module (same SWIG runtime), so CustomDensityForce is a real subclass of
 * openmm.Force, and openmm.Context / openmm.TabulatedFunction objects can be passed in.
 */
namespace OpenMM {

class Context;
class System;

class Force {
public:
    virtual ~Force();
    int getForceGroup() const;
    void setForceGroup(int group);
    virtual bool usesPeriodicBoundaryConditions() const;
};

class TabulatedFunction {
public:
    virtual ~TabulatedFunction();
};

} // namespace OpenMM
