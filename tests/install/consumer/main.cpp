// Reads a constant emission grid through the installed molten::grid and checks a line integral
// with attenuation against its closed form. Usage: consumer GRID.vdb VALUE
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <exception>

#include "molten/grid/emission_field.h"
#include "molten/grid/vdb_io.h"

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: consumer GRID.vdb VALUE\n");
    return 2;
  }
  try {
    const double value = std::atof(argv[2]);
    molten::initializeVdb();
    const float sigma = 0.5f;  // attenuation per world unit
    molten::EmissionParams params;
    params.sigmaA = molten::Rgb(sigma);
    const molten::EmissionField field(molten::readGrid(argv[1], "emission"), params);

    // A diagonal between voxel centres of the grid's interior, where trilinear interpolation
    // of a constant grid is that constant: E = value · (1 − exp(−σ·ℓ)) / σ.
    const double length = 2 * std::sqrt(3.0);
    const molten::Segment segment{
        {0.5, 0.5, 0.5}, {1 / std::sqrt(3.0), 1 / std::sqrt(3.0), 1 / std::sqrt(3.0)}, length};
    const molten::Rgb integral = field.integrate(segment, molten::LineIntegrator{});
    const double expected = value * (1 - std::exp(-sigma * length)) / sigma;
    std::printf("integral %.7g %.7g %.7g, closed form %.7g\n", integral.r, integral.g, integral.b,
                expected);
    for (const float channel : {integral.r, integral.g, integral.b}) {
      if (std::abs(channel - expected) > 1e-5 * expected) return 1;
    }
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "consumer: %s\n", e.what());
    return 1;
  }
}
