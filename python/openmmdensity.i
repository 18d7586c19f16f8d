/* SWIG interface of openmmdensity: the Python wrapper of DensityPlugin::CustomDensityForce.
 *
 * The C++ class is wrapped from its public header (CustomDensityForce.h); its Doxygen
 * comment becomes the class docstring (swig -doxygen), and every method's Python docstring
 * (signature first) is in openmmdensity_docstrings.i or the %extend block below.  What this
 * file adds:
 *   - CustomDensityForce is a subclass of openmm.Force (openmm_base.i, imported from
 *     Debian's openmm module), so System.addForce and XmlSerializer accept it;
 *   - C++ exceptions become openmm.OpenMMException with the C++ message;
 *   - getDensities() returns a numpy array, getParticleVirials() an (N, 6) numpy array,
 *     getParticleParameters() a (type, m) tuple, the *FunctionSettings() lists of tuples;
 *   - addTabulatedFunction() takes ownership of the Python object's C++ function;
 *   - getTabulatedFunction() returns the concrete openmm class (Continuous1DFunction...);
 *   - openmm.unit quantities are accepted for lengths and energies (see _units.py);
 *   - CustomDensityForce.cast() / .isinstance() for the plain openmm.Force objects that
 *     System.getForce() and XmlSerializer.deserialize() return; copy / deepcopy / pickle.
 */
%define OPENMMDENSITY_DOCSTRING
"Python wrapper of the openmm-density plugin: the CustomDensityForce class.

Use the package (``import openmmdensity``), not this module directly: the package also
loads the plugin's platform kernels into OpenMM."
%enddef
%module(package="openmmdensity", docstring=OPENMMDENSITY_DOCSTRING) openmmdensity

%feature("compactdefaultargs");

%include "std_string.i"
%include "typemaps.i"

%import(module="openmm.openmm") "openmm_base.i"

%pythonbegin %{
from openmm import openmm as _openmm_module
from . import _units
%}

%{
#define NPY_NO_DEPRECATED_API NPY_1_7_API_VERSION
#include <numpy/arrayobject.h>
#include <cstring>
#include <exception>
#include "CustomDensityForce.h"
#include "openmm/TabulatedFunction.h"

/* Raise openmm.OpenMMException (the class OpenMM's own module raises) with a message;
 * plain Exception if openmm has none. */
static void openmmdensity_raise(const char* message) {
    PyObject* exceptionType = NULL;
    PyObject* module = PyImport_ImportModule("openmm");
    if (module != NULL) {
        exceptionType = PyObject_GetAttrString(module, "OpenMMException");
        Py_DECREF(module);
    }
    if (exceptionType == NULL) {
        PyErr_Clear();
        exceptionType = PyExc_Exception;
        Py_INCREF(exceptionType);
    }
    // A message holding bytes that are not UTF-8 (text from a file, say) would make
    // PyErr_SetString raise a decoding error instead, with an empty message: show them as \xNN.
    PyObject* text = PyUnicode_DecodeUTF8(message, (Py_ssize_t) std::strlen(message), "backslashreplace");
    if (text == NULL) {
        PyErr_Clear();
        text = PyUnicode_FromString("openmmdensity: a C++ exception whose message could not be decoded");
    }
    PyErr_SetObject(exceptionType, text);
    Py_XDECREF(text);
    Py_DECREF(exceptionType);
}
%}

%init %{
    import_array();
%}

%exception {
    try {
        $action
    } catch (std::exception& e) {
        openmmdensity_raise(e.what());
        SWIG_fail;
    } catch (...) {
        openmmdensity_raise("openmmdensity: unknown C++ exception");
        SWIG_fail;
    }
}

/* ---- return-value conversions ---- */

%typemap(out) std::vector<double> {
    const std::vector<double>& values = $1;
    npy_intp n = (npy_intp) values.size();
    $result = PyArray_SimpleNew(1, &n, NPY_DOUBLE);
    if ($result == NULL)
        SWIG_fail;
    if (n > 0)
        std::memcpy(PyArray_DATA((PyArrayObject*) $result), values.data(), n*sizeof(double));
}

%typemap(out) std::vector<std::vector<double> > {
    const std::vector<std::vector<double> >& rows = $1;
    npy_intp dims[2];
    dims[0] = (npy_intp) rows.size();
    dims[1] = (rows.size() == 0 ? 6 : (npy_intp) rows[0].size());
    for (size_t i = 0; i < rows.size(); i++)
        if ((npy_intp) rows[i].size() != dims[1]) {
            PyErr_SetString(PyExc_RuntimeError, "openmmdensity: rows of unequal length");
            SWIG_fail;
        }
    $result = PyArray_SimpleNew(2, dims, NPY_DOUBLE);
    if ($result == NULL)
        SWIG_fail;
    double* data = (double*) PyArray_DATA((PyArrayObject*) $result);
    for (size_t i = 0; i < rows.size(); i++)
        for (npy_intp k = 0; k < dims[1]; k++)
            data[i*dims[1]+k] = rows[i][k];
}

%typemap(out) std::map<std::string, std::string> {
    const std::map<std::string, std::string>& values = $1;
    $result = PyDict_New();
    if ($result == NULL)
        SWIG_fail;
    for (const auto& entry : values) {
        PyObject* value = PyUnicode_FromString(entry.second.c_str());
        if (value == NULL || PyDict_SetItemString($result, entry.first.c_str(), value) != 0)
            SWIG_fail;
        Py_DECREF(value);
    }
}

%typemap(out) std::vector<std::pair<int, std::string> > {
    const std::vector<std::pair<int, std::string> >& settings = $1;
    $result = PyList_New(settings.size());
    if ($result == NULL)
        SWIG_fail;
    for (size_t i = 0; i < settings.size(); i++)
        PyList_SET_ITEM($result, i, Py_BuildValue("(is)", settings[i].first, settings[i].second.c_str()));
}

%typemap(out) std::vector<std::pair<std::pair<int, int>, std::string> > {
    const std::vector<std::pair<std::pair<int, int>, std::string> >& settings = $1;
    $result = PyList_New(settings.size());
    if ($result == NULL)
        SWIG_fail;
    for (size_t i = 0; i < settings.size(); i++)
        PyList_SET_ITEM($result, i, Py_BuildValue("((ii)s)", settings[i].first.first,
                                                  settings[i].first.second, settings[i].second.c_str()));
}

/* A tabulated function comes back as its concrete openmm class (the types are looked up
 * in openmm's own module at run time); it stays owned by the force. */
%typemap(out) OpenMM::TabulatedFunction& {
    OpenMM::TabulatedFunction* function = $1;
    void* pointer = function;
    swig_type_info* type = NULL;
#define OPENMMDENSITY_TRY_TYPE(NAME) \
    if (type == NULL && dynamic_cast<OpenMM::NAME*>(function) != NULL) { \
        type = SWIG_TypeQuery("OpenMM::" #NAME " *"); \
        pointer = dynamic_cast<OpenMM::NAME*>(function); \
    }
    OPENMMDENSITY_TRY_TYPE(Continuous1DFunction)
    OPENMMDENSITY_TRY_TYPE(Continuous2DFunction)
    OPENMMDENSITY_TRY_TYPE(Continuous3DFunction)
    OPENMMDENSITY_TRY_TYPE(Discrete1DFunction)
    OPENMMDENSITY_TRY_TYPE(Discrete2DFunction)
    OPENMMDENSITY_TRY_TYPE(Discrete3DFunction)
#undef OPENMMDENSITY_TRY_TYPE
    if (type == NULL) {
        type = $descriptor(OpenMM::TabulatedFunction*);
        pointer = function;
    }
    $result = SWIG_NewPointerObj(pointer, type, 0);
}

%apply int& OUTPUT { int& type };
%apply double& OUTPUT { double& m };

/* ---- what is not wrapped, or wrapped by hand ---- */
%ignore DensityPlugin::CustomDensityForce::getTabulatedFunction(int) const;
%ignore DensityPlugin::CustomDensityForce::createImpl;

#define OPENMM_EXPORT_DENSITY
#define OPENMM_EXPORT

/* ---- methods given a Python front end (units, ownership, tuples) ----
 * The C++ methods keep a leading underscore; the Python methods of the same name are
 * defined in the %extend block below. */
%rename(_setCutoffDistance) DensityPlugin::CustomDensityForce::setCutoffDistance;
%rename(_getCutoffDistance) DensityPlugin::CustomDensityForce::getCutoffDistance;
%rename(_addGlobalParameter) DensityPlugin::CustomDensityForce::addGlobalParameter;
%rename(_setGlobalParameterDefaultValue) DensityPlugin::CustomDensityForce::setGlobalParameterDefaultValue;
%rename(_addParticle) DensityPlugin::CustomDensityForce::addParticle;
%rename(_setParticleParameters) DensityPlugin::CustomDensityForce::setParticleParameters;
%rename(_getParticleParameters) DensityPlugin::CustomDensityForce::getParticleParameters;
%rename(_setNonbondedMethod) DensityPlugin::CustomDensityForce::setNonbondedMethod;
%rename(_addTabulatedFunction) DensityPlugin::CustomDensityForce::addTabulatedFunction;
%rename(_getTabulatedFunction) DensityPlugin::CustomDensityForce::getTabulatedFunction;

%include "openmmdensity_docstrings.i"

%include "CustomDensityForce.h"

%extend DensityPlugin::CustomDensityForce {
    static DensityPlugin::CustomDensityForce* _cast(OpenMM::Force* force) {
        return dynamic_cast<DensityPlugin::CustomDensityForce*>(force);
    }
    static bool _isinstance(OpenMM::Force* force) {
        return dynamic_cast<DensityPlugin::CustomDensityForce*>(force) != NULL;
    }

    %pythoncode %{
    def setCutoffDistance(self, distance):
        """setCutoffDistance(self, distance)

        Set the cutoff distance: a number in nm, or an openmm.unit length Quantity (e.g.
        1.2*unit.nanometer).  Ignored with NoCutoff.  A Quantity that is not a length raises
        TypeError."""
        return self._setCutoffDistance(_units.length_value(distance, "the cutoff distance"))

    def getCutoffDistance(self):
        """getCutoffDistance(self) -> Quantity
        The cutoff distance as an openmm.unit length in nm (as OpenMM's own forces return
        theirs); ignored with NoCutoff."""
        return _units.nanometers(self._getCutoffDistance())

    def addGlobalParameter(self, name, defaultValue):
        """addGlobalParameter(self, name, defaultValue) -> int

        Add a global parameter that the expressions may use, changeable later with
        Context.setParameter(name, value).  defaultValue is a plain number or an openmm.unit
        Quantity, which is converted to OpenMM's MD unit system (nm, ps, amu, kJ/mol).
        Returns the parameter's index."""
        value = _units.md_value(defaultValue, "the default value of global parameter %r" % (name,))
        return self._addGlobalParameter(name, value)

    def setGlobalParameterDefaultValue(self, index, defaultValue):
        """setGlobalParameterDefaultValue(self, index, defaultValue)

        Change the default value of a global parameter: a number, or a Quantity converted to
        OpenMM's MD unit system."""
        value = _units.md_value(defaultValue, "the default value of global parameter %d" % (index,))
        return self._setGlobalParameterDefaultValue(index, value)

    def addParticle(self, type=0, m=1.0):
        """addParticle(self, type=0, m=1.0) -> int

        Add a particle of a type (an integer >= 0) with density weight m (for SPH, the
        particle's mass; for EAM, 1).  Call once per particle of the System, in order.  m is
        a number or an openmm.unit Quantity (converted to OpenMM's MD unit system, e.g. amu).
        Returns the particle's index."""
        return self._addParticle(_units.type_value(type), _units.md_value(m, "the particle weight m"))

    def getParticleParameters(self, index):
        """getParticleParameters(self, index) -> (type, m)

        The type (int) and density weight m (float) of the particle with this index."""
        type, m = self._getParticleParameters(index)
        return int(type), float(m)

    def setParticleParameters(self, index, type, m):
        """setParticleParameters(self, index, type, m)

        Change the type and density weight of a particle; call updateParametersInContext to
        copy the change into an existing Context.  m is a number or a Quantity (converted to
        OpenMM's MD unit system)."""
        return self._setParticleParameters(index, _units.type_value(type),
                                           _units.md_value(m, "the particle weight m"))

    def setNonbondedMethod(self, method):
        """setNonbondedMethod(self, method)

        CustomDensityForce.NoCutoff (every pair interacts), CustomDensityForce.CutoffNonPeriodic
        (pairs beyond the cutoff do not interact) or CustomDensityForce.CutoffPeriodic
        (periodic boundary conditions, minimum image, cutoff at most half the box)."""
        return self._setNonbondedMethod(_units.nonbonded_method_value(method))

    def addTabulatedFunction(self, name, function):
        """addTabulatedFunction(self, name, function) -> int

        Add a tabulated function (openmm.Continuous1DFunction, Discrete1DFunction, ...) that
        the expressions may call by name.  The force takes ownership of the C++ function: the
        Python object stays readable, but is deleted together with the force and cannot be
        added to a second force.  Returns the function's index."""
        if not isinstance(function, _openmm_module.TabulatedFunction):
            raise TypeError("addTabulatedFunction: %r is not an openmm.TabulatedFunction" % (function,))
        if not function.thisown:
            raise ValueError("addTabulatedFunction: this %s does not own its C++ object (was it "
                             "already added to a force?)" % type(function).__name__)
        index = self._addTabulatedFunction(name, function)
        function.thisown = False
        _units.keep_alive(function, self)
        return index

    def getTabulatedFunction(self, index):
        """getTabulatedFunction(self, index) -> openmm.TabulatedFunction

        The tabulated function with this index, as its concrete class (e.g.
        openmm.Continuous1DFunction).  It belongs to the force."""
        function = self._getTabulatedFunction(index)
        _units.keep_alive(function, self)
        return function

    @staticmethod
    def cast(force):
        """cast(force) -> CustomDensityForce

        The CustomDensityForce behind a plain openmm.Force, as returned by System.getForce()
        or XmlSerializer.deserialize().  No copy is made: the result is the same C++ object
        (if `force` owned it, the result now owns it).  Raises TypeError if `force` is not a
        CustomDensityForce."""
        if isinstance(force, CustomDensityForce):
            return force
        if not isinstance(force, _openmm_module.Force):
            raise TypeError("CustomDensityForce.cast: %r is not an openmm.Force" % (force,))
        result = _openmmdensity.CustomDensityForce__cast(force)
        if result is None:
            raise TypeError("CustomDensityForce.cast: the force is a %s, not a CustomDensityForce"
                            % _units.force_class_name(force))
        if force.thisown:
            force.thisown = False
            result.thisown = True
        else:
            # The C++ object belongs to something else (a System): keep that alive as long as
            # the result (the wrapper `force` holds its System, see _keep_system_alive).
            result._openmmdensity_owner = force
        return result

    @staticmethod
    def isinstance(force):
        """isinstance(force) -> bool

        Whether an openmm.Force (e.g. from System.getForce()) is a CustomDensityForce."""
        if not isinstance(force, _openmm_module.Force):
            return False
        return bool(_openmmdensity.CustomDensityForce__isinstance(force))

    def __copy__(self):
        """An independent copy (through XmlSerializer.clone), owned by Python."""
        return CustomDensityForce.cast(_openmm_module.XmlSerializer.clone(self))

    def __deepcopy__(self, memo):
        """An independent copy (through XmlSerializer.clone), owned by Python."""
        return self.__copy__()

    def __getstate__(self):
        """Pickle support: the force's XML (openmm.XmlSerializer)."""
        return _openmm_module.XmlSerializer.serialize(self)

    def __setstate__(self, state):
        """Pickle support: rebuild the force from its XML."""
        restored = CustomDensityForce.cast(_openmm_module.XmlSerializer.deserialize(state))
        restored.thisown = False
        self.this = restored.this
        self.thisown = True

    def __repr__(self):
        methods = {0: "NoCutoff", 1: "CutoffNonPeriodic", 2: "CutoffPeriodic"}
        text = "<openmmdensity.CustomDensityForce: %d particles, %s" % (
            self.getNumParticles(), methods.get(self.getNonbondedMethod(), "?"))
        if self.getNonbondedMethod() != 0:
            text += ", cutoff %g nm" % self._getCutoffDistance()
        return text + ">"
    %}
}

%pythoncode %{
def _keep_system_alive():
    # openmm.System.getForce returns a wrapper that does not keep its System alive, so in
    # CustomDensityForce.cast(XmlSerializer.deserialize(xml).getForce(0)) the temporary
    # System, and the force with it, is freed before cast() even runs: no cast can rescue
    # that (test_reliability.py runs it).  So getForce gives a CustomDensityForce's wrapper a
    # reference to its System (and cast() keeps that wrapper); every other force comes back
    # exactly as OpenMM returns it.
    system_class = _openmm_module.System
    original = system_class.getForce
    if getattr(original, "_openmmdensity_keeps_system", False):
        return

    def getForce(self, *args):
        force = original(self, *args)
        if _openmmdensity.CustomDensityForce__isinstance(force):
            force._openmmdensity_owner = self
        return force

    getForce.__doc__ = original.__doc__
    getForce._openmmdensity_keeps_system = True
    system_class.getForce = getForce


_keep_system_alive()


def _deprecated(old, new):
    import warnings
    warnings.warn("openmmdensity.%s is deprecated and will be removed: use %s" % (old, new),
                  DeprecationWarning, stacklevel=3)


def isCustomDensityForce(force):
    """Deprecated: use CustomDensityForce.isinstance(force)."""
    _deprecated("isCustomDensityForce(force)", "CustomDensityForce.isinstance(force)")
    return CustomDensityForce.isinstance(force)


def asCustomDensityForce(force):
    """Deprecated: use CustomDensityForce.cast(force), the one way to cast."""
    _deprecated("asCustomDensityForce(force)", "CustomDensityForce.cast(force)")
    return CustomDensityForce.cast(force)


def findCustomDensityForces(system):
    """Every CustomDensityForce of an openmm.System, in order, as CustomDensityForce objects
    (CustomDensityForce.cast of each; they remain owned by the System)."""
    return [CustomDensityForce.cast(system.getForce(i)) for i in range(system.getNumForces())
            if CustomDensityForce.isinstance(system.getForce(i))]
%}

/* EAM potential files and LAMMPS-exact tables (EAMPotential, LammpsSplineFunction). */
%include "eam.i"
