/* openmm-density: LAMMPS' re-sampling of funcfl tables onto one common grid.
 * Licensed under the MIT licence (see LICENSE). */

#include "FuncflResampling.h"
#include <algorithm>

std::vector<double> DensityPlugin::resampleFuncflTable(const std::vector<double>& table, double fileSpacing, double h,
                                                       int points) {
    const double sixth = 1.0 / 6.0;
    int n = table.size();
    std::vector<double> out(points);
    for (int m = 0; m < points; m++) {
        double x = m * h;
        // 1-based position in the file's table and the stencil's second point k (1-based).
        double p = x / fileSpacing + 1.0;
        // Clamped to [2, n - 2] before the conversion to int (undefined out of int's range: a
        // file spacing far smaller than the grid's).
        int k = (!(p >= 2.0) ? 2 : (p >= n - 2 ? n - 2 : static_cast<int>(p)));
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
