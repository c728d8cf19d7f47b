// The SMURF paper's Fig. 10: Gaussian curvature of a sampled analytic quadric with linear
// (a) and cubic (b) reconstruction against the analytic function (c), side by side on one
// colour scale.
//
//   fig10_gaussian_curvature [output.png]

#include <smurf/smurf.h>

#include <iostream>

int main(int argc, char** argv) try {
  using namespace smurf;
  // An ellipsoid density with semi-axes (0.7, 1, 1.3): inside positive.
  auto field = AnalyticScalVolData::create(
      [](const auto& p) { return 1.0 - (sqr(p.x) / 0.49 + sqr(p.y) + sqr(p.z) / 1.69); },
      Bounds{Vec3(-1.5), Vec3(1.5)}, "quadric");
  Grid grid;
  grid.size = {24, 24, 24};  // coarse, so that the reconstructions differ visibly
  grid.spacing = Vec3(3.0 / 23);
  grid.origin = Vec3(-1.5);
  auto samples = field->sampledOn(grid, "quadric 24^3");

  IsoOptions linear, cubic;
  linear.kernel = Kernel::Trilinear;
  cubic.kernel = Kernel::CatmullRom;
  const std::shared_ptr<Smurf> panels[] = {IsoSmurf::create(samples, 0.0, linear),
                                           IsoSmurf::create(samples, 0.0, cubic),
                                           IsoSmurf::create(field, 0.0)};
  const char* labels[] = {"(a) linear", "(b) cubic", "(c) analytic"};

  const int w = 400, h = 400;
  const Camera camera = Camera::framing(Bounds{Vec3(-0.75, -1.05, -1.35), Vec3(0.75, 1.05, 1.35)},
                                        Vec3(-1, -0.7, -0.5), Vec3(0, 0, 1), 30, w, h);
  RenderOptions options;
  options.mode = RenderMode::Curvature;
  options.measure = CurvatureMeasure::Gaussian;
  options.curvatureLimit = 3.5;  // the analytic maximum is c^2 / (a^2 b^2) = 3.45
  options.legend = false;
  Image figure(3 * w, h + 60, Vec3(1.0));
  for (int i = 0; i < 3; ++i) {
    figure.paste(render(*panels[i], camera, options), i * w, 0);
    drawText(figure, i * w + 12, 12, labels[i], Vec3(0.0), 2);
  }
  drawDivergingLegend(figure, options.curvatureLimit, "gaussian curvature");
  writeImage(figure, argc > 1 ? argv[1] : "fig10_gaussian_curvature.png");
} catch (const smurf::Error& e) {
  std::cerr << "fig10_gaussian_curvature: " << e.what() << '\n';
  return 1;
}
