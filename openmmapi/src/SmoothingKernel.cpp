/* The eight built-in smoothing kernels: profile S(q), q = r/h, times C / h^d. */

#include "internal/SmoothingKernel.h"
#include "openmm/OpenMMException.h"
#include <cmath>
#include <cstdio>

using namespace DensityPlugin;

namespace {
const double PI = 3.14159265358979323846;
}

SmoothingKernel::SmoothingKernel(Shape shape, int dimensions) : shape(shape), dimensions(dimensions) {
    if (dimensions != 2 && dimensions != 3)
        throw OpenMM::OpenMMException("SmoothingKernel: dimensions must be 2 or 3");
}

const std::vector<std::string>& SmoothingKernel::names() {
    static const std::vector<std::string> all = {"lucy2d", "lucy3d", "monaghan2d", "monaghan3d",
                                                 "quartic2d", "quartic3d", "wendland2d", "wendland3d"};
    return all;
}

SmoothingKernel SmoothingKernel::byName(const std::string& name) {
    const Shape shapes[] = {Lucy, Lucy, Monaghan, Monaghan, Quartic, Quartic, Wendland, Wendland};
    for (int i = 0; i < (int) names().size(); i++)
        if (names()[i] == name)
            return SmoothingKernel(shapes[i], 2 + i % 2);
    throw OpenMM::OpenMMException("SmoothingKernel: unknown kernel '" + name + "'");
}

std::string SmoothingKernel::name() const {
    return names()[2 * (int) shape + dimensions - 2];
}

double SmoothingKernel::normalisation(double h) const {
    // C such that the integral of C S(r/h) / h^d over the plane / space is 1.
    static const double constants[4][2] = {
        {5.0 / PI, 105.0 / (16.0 * PI)},      // Lucy
        {40.0 / (7.0 * PI), 8.0 / PI},        // Monaghan
        {3.0 / PI, 105.0 / (32.0 * PI)},      // Quartic
        {7.0 / PI, 21.0 / (2.0 * PI)}};       // Wendland
    double c = constants[shape][dimensions - 2];
    return dimensions == 2 ? c / (h * h) : c / (h * h * h);
}

double SmoothingKernel::shapeValue(double q) const {
    if (q >= 1.0)
        return 0.0;
    double u = 1.0 - q;
    switch (shape) {
    case Lucy:
        return (1.0 + 3.0 * q) * u * u * u;
    case Monaghan:
        return q < 0.5 ? 1.0 - 6.0 * q * q + 6.0 * q * q * q : 2.0 * u * u * u;
    case Quartic:
        return (1.0 - q * q) * (1.0 - q * q);
    case Wendland:
        return u * u * u * u * (1.0 + 4.0 * q);
    }
    return 0.0;
}

double SmoothingKernel::shapeDerivative(double q) const {
    if (q >= 1.0)
        return 0.0;
    double u = 1.0 - q;
    switch (shape) {
    case Lucy:
        return -12.0 * q * u * u;
    case Monaghan:
        return q < 0.5 ? -12.0 * q + 18.0 * q * q : -6.0 * u * u;
    case Quartic:
        return -4.0 * q * (1.0 - q * q);
    case Wendland:
        return -20.0 * q * u * u * u;
    }
    return 0.0;
}

double SmoothingKernel::value(double r, double h) const {
    return normalisation(h) * shapeValue(r / h);
}

double SmoothingKernel::derivativeR(double r, double h) const {
    return normalisation(h) * shapeDerivative(r / h) / h;
}

double SmoothingKernel::derivativeH(double r, double h) const {
    // w = C h^-d S(r/h)  =>  dw/dh = -(C h^-d / h) [d S(q) + q S'(q)]
    double q = r / h;
    return -normalisation(h) / h * (dimensions * shapeValue(q) + q * shapeDerivative(q));
}

std::string SmoothingKernel::expression() const {
    // C / h^d times the profile in q = r/h, zero for q >= 1 (as value() computes it).
    static const char* profiles[4] = {
        "(1+3*(r/h))*(1-r/h)^3",                                                       // Lucy
        "select(step(r/h-0.5), 2*(1-r/h)^3, 1-6*(r/h)^2+6*(r/h)^3)",                   // Monaghan
        "(1-(r/h)^2)^2",                                                               // Quartic
        "(1-r/h)^4*(1+4*(r/h))"};                                                      // Wendland
    char text[400];
    std::snprintf(text, sizeof(text), "select(step(r/h-1), 0, (%.17g/(%s))*(%s))", normalisation(1.0),
                  dimensions == 2 ? "h*h" : "h*h*h", profiles[shape]);
    return text;
}
