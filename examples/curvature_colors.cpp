// Curvature-coloured renderings: mean curvature of the tangle cube and Gaussian curvature
// of the torus on a diverging colour scale with a legend.
//
//   curvature_colors [output-folder]

#include <smurf/smurf.h>

#include <filesystem>
#include <iostream>

int main(int argc, char** argv) try {
  const std::filesystem::path dir = argc > 1 ? argv[1] : ".";
  smurf::RenderOptions options;
  options.mode = smurf::RenderMode::Curvature;

  auto tangle = smurf::AnaSmurf::tangleCube();
  options.measure = smurf::CurvatureMeasure::Mean;
  smurf::writeImage(smurf::render(*tangle, smurf::Camera::framing(tangle->bounds(), {-1, -1.3, -0.8},
                                                                  {0, 0, 1}, 30, 640, 640),
                                  options),
                    dir / "tanglecube_mean_curvature.png");

  auto torus = smurf::AnaSmurf::torus(1.0, 0.4);
  options.measure = smurf::CurvatureMeasure::Gaussian;
  smurf::writeImage(smurf::render(*torus, smurf::Camera::framing(torus->bounds(), {-1, -0.6, -1.1},
                                                                 {0, 0, 1}, 30, 640, 480),
                                  options),
                    dir / "torus_gaussian_curvature.png");
} catch (const smurf::Error& e) {
  std::cerr << "curvature_colors: " << e.what() << '\n';
  return 1;
}
