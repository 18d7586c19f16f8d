#ifndef OPENMM_DENSITY_FUNCFL_RESAMPLING_H_
#define OPENMM_DENSITY_FUNCFL_RESAMPLING_H_

/* openmm-density: LAMMPS' re-sampling of funcfl tables onto one common grid.
 * Licensed under the MIT licence (see LICENSE). */

#include <vector>

namespace DensityPlugin {

/**
 * A funcfl table (spacing fileSpacing) re-sampled at x_m = m h, m = 0 .. points-1, by 4-point
 * Lagrange interpolation with the stencil held inside the table: what LAMMPS' pair_style eam
 * does when it puts several funcfl files onto one grid (file2array), to round-off.
 */
std::vector<double> resampleFuncflTable(const std::vector<double>& table, double fileSpacing, double h, int points);

} // namespace DensityPlugin

#endif
