/* SWIG declarations of the EAM support: DensityPlugin::EAMPotential (LAMMPS / NIST
 * potential files) and DensityPlugin::LammpsSplineFunction (LAMMPS' table interpolation).
 *
 * Pulled into openmmdensity.i with one line, after CustomDensityForce is wrapped:
 *     %include "eam.i"
 * The classes are declared here by hand (a subset of EAMPotential.h and
 * LammpsSplineFunction.h) so that only what Python needs is wrapped; the pure-Python front
 * end is openmmdensity/eam.py (EAMPotential there wraps _EAMPotential here). */

%{
#include "EAMPotential.h"
#include "LammpsSplineFunction.h"
#include <string>
#include <vector>
%}

/* Python sequence of str -> std::vector<std::string>; std::vector<std::string> -> list of str. */
%typemap(in) const std::vector<std::string>& (std::vector<std::string> temp) {
    PyObject* sequence = PySequence_Fast($input, "expected a sequence of strings");
    if (sequence == NULL)
        SWIG_fail;
    Py_ssize_t n = PySequence_Fast_GET_SIZE(sequence);
    for (Py_ssize_t i = 0; i < n; i++) {
        PyObject* item = PySequence_Fast_GET_ITEM(sequence, i);
        if (!PyUnicode_Check(item)) {
            Py_DECREF(sequence);
            PyErr_SetString(PyExc_TypeError, "expected a sequence of strings");
            SWIG_fail;
        }
        // surrogateescape: names read from a file that are not UTF-8 come back as they were read.
        PyObject* bytes = PyUnicode_AsEncodedString(item, "utf-8", "surrogateescape");
        if (bytes == NULL) {
            Py_DECREF(sequence);
            SWIG_fail;
        }
        temp.push_back(std::string(PyBytes_AS_STRING(bytes), PyBytes_GET_SIZE(bytes)));
        Py_DECREF(bytes);
    }
    Py_DECREF(sequence);
    $1 = &temp;
}
%typemap(typecheck, precedence=SWIG_TYPECHECK_STRING_ARRAY) const std::vector<std::string>& {
    $1 = PySequence_Check($input) && !PyUnicode_Check($input) ? 1 : 0;
}
%typemap(out) const std::vector<std::string>& {
    const std::vector<std::string>& names = *$1;
    $result = PyList_New(names.size());
    if ($result == NULL)
        SWIG_fail;
    for (size_t i = 0; i < names.size(); i++) {
        // Names from a file may hold bytes that are not UTF-8 (kept by surrogateescape).
        PyObject* name = PyUnicode_DecodeUTF8(names[i].data(), (Py_ssize_t) names[i].size(), "surrogateescape");
        if (name == NULL) {
            Py_DECREF($result);
            SWIG_fail;
        }
        PyList_SET_ITEM($result, i, name);
    }
}
/* Python sequence of numbers -> std::vector<double> (tables). */
%typemap(in) const std::vector<double>& (std::vector<double> temp) {
    PyObject* sequence = PySequence_Fast($input, "expected a sequence of numbers");
    if (sequence == NULL)
        SWIG_fail;
    Py_ssize_t n = PySequence_Fast_GET_SIZE(sequence);
    for (Py_ssize_t i = 0; i < n; i++) {
        double v = PyFloat_AsDouble(PySequence_Fast_GET_ITEM(sequence, i));
        if (v == -1.0 && PyErr_Occurred()) {
            Py_DECREF(sequence);
            SWIG_fail;
        }
        temp.push_back(v);
    }
    Py_DECREF(sequence);
    $1 = &temp;
}
%typemap(typecheck, precedence=SWIG_TYPECHECK_DOUBLE_ARRAY) const std::vector<double>& {
    $1 = PySequence_Check($input) && !PyUnicode_Check($input) ? 1 : 0;
}
%typemap(out) const std::vector<double>& {
    const std::vector<double>& values = *$1;
    npy_intp n = (npy_intp) values.size();
    $result = PyArray_SimpleNew(1, &n, NPY_DOUBLE);
    if ($result == NULL)
        SWIG_fail;
    if (n > 0)
        std::memcpy(PyArray_DATA((PyArrayObject*) $result), values.data(), n*sizeof(double));
}

%newobject DensityPlugin::EAMPotential::createForce;

%rename(_EAMPotential) DensityPlugin::EAMPotential;

namespace DensityPlugin {

class EAMPotential {
public:
    enum Format {
        Funcfl = 0,
        Setfl = 1,
        FinnisSinclair = 2
    };
    static const double KJPerEV;
    static const double AngstromPerNm;
    EAMPotential();
    static Format formatOfPath(const std::string& path);
    void load(const std::string& path, const std::string& elementName = "");
    void load(const std::string& path, Format format, const std::string& elementName = "");
    Format getFormat() const;
    int getNumElements() const;
    const std::vector<std::string>& getElements() const;
    int getElementIndex(const std::string& element) const;
    double getCutoff() const;
    double getMass(int element) const;
    std::vector<double> getMasses() const;
    int getAtomicNumber(int element) const;
    double getLatticeConstant(int element) const;
    const std::string& getLatticeType(int element) const;
    const std::vector<std::string>& getFiles() const;
    CustomDensityForce* createForce(const std::vector<std::string>& elementOfEachAtom, bool lammpsInterpolation = true,
                                    CustomDensityForce::NonbondedMethod method = CustomDensityForce::CutoffPeriodic) const;
};

class LammpsSplineFunction : public OpenMM::TabulatedFunction {
public:
    enum Extrapolation {
        Radial = 0,
        Embedding = 1
    };
    LammpsSplineFunction(const std::vector<double>& values, double spacing, Extrapolation extrapolation,
                         double limit, const std::string& description = "");
    const std::vector<double>& getValues() const;
    double getSpacing() const;
    Extrapolation getExtrapolation() const;
    double getLimit() const;
    const std::string& getDescription() const;
    double evaluateDerivative(double x) const;
    double evaluateSecondDerivative(double x) const;
    bool endsShortOfLimit() const;
};

} // namespace DensityPlugin

%extend DensityPlugin::LammpsSplineFunction {
    /* The value at x (the C++ evaluate() with its derivative output left out). */
    double value(double x) const {
        return self->evaluate(x);
    }
    /* The LammpsSplineFunction behind a TabulatedFunction returned by
     * CustomDensityForce.getTabulatedFunction(), or None. */
    static DensityPlugin::LammpsSplineFunction* cast(OpenMM::TabulatedFunction* function) {
        return dynamic_cast<DensityPlugin::LammpsSplineFunction*>(function);
    }
}
