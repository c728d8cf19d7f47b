// The SMURF paper's Fig. 11: principal curvature lines on a sampled cylinder, traced with
// Smurf::step along dir1 and dir2, with linear (a) and cubic (b) reconstruction. With
// linear reconstruction the Hessian has no diagonal terms, so the directions are wrong and
// the lines wander; with the cubic B-spline they are circles and straight lines.
//
//   fig11_curvature_lines [output.png]

#include <smurf/smurf.h>

#include <iostream>

namespace {

using namespace smurf;

// Follows a line of curvature from p: steps of `h` along the principal direction `which`
// (1 or 2), keeping the direction of travel, drawing the projected polyline.
void traceLine(const Smurf& s, const Camera& cam, Image& img, SmurfPoint p, int which, double sign,
               const Vec3& color) {
  Vec3 travel(0.0);
  for (int i = 0; i < 120; ++i) {
    const Curvature k = p.curvature();
    Vec3 d = which == 1 ? k.dir1 : k.dir2;
    if (travel == Vec3(0.0)) {
      d *= sign;
    } else if (glm::dot(d, travel) < 0.0) {
      d = -d;  // principal directions have no sign: keep going the same way
    }
    const auto q = s.step(p, d, 0.4);
    if (!q) return;
    if (glm::dot(q->normal(), cam.forward()) > -0.05) return;  // turning away from the viewer
    const auto a = cam.project(p.position()), b = cam.project(q->position());
    if (a && b) img.drawLine(a->first, a->second, b->first, b->second, color, 1.5);
    travel = q->position() - p.position();
    p = *q;
  }
}

}  // namespace

int main(int argc, char** argv) try {
  // A cylinder density of radius 9 voxels around a tilted axis, so that the grid does not
  // line up with the lines of curvature.
  const Vec3 axis = glm::normalize(Vec3(0.2, 0.3, 1.0)), c(16.3, 15.8, 20.0);
  auto field = AnalyticScalVolData::create(
      [axis, c](const auto& p) {
        const auto dx = p.x - c.x, dy = p.y - c.y, dz = p.z - c.z;
        const auto along = dx * axis.x + dy * axis.y + dz * axis.z;
        return 9.0 - smurf::sqrt(sqr(dx - along * axis.x) + sqr(dy - along * axis.y) + sqr(dz - along * axis.z));
      },
      Bounds{Vec3(0.0), Vec3(32.0, 32.0, 40.0)}, "cylinder");
  Grid grid;
  grid.size = {33, 33, 41};
  auto samples = field->sampledOn(grid, "cylinder");
  IsoOptions linear, cubic;
  linear.kernel = Kernel::Trilinear;
  cubic.kernel = Kernel::BSplineInterpolating;
  const std::shared_ptr<Smurf> panels[] = {IsoSmurf::create(samples, 0.0, linear),
                                           IsoSmurf::create(samples, 0.0, cubic)};
  const char* labels[] = {"(a) linear", "(b) cubic"};

  const int w = 480, h = 480;
  const Camera camera(c + Vec3(85, -35, 10), c, axis, 32, w, h);
  RenderOptions shaded;
  shaded.mode = RenderMode::Shaded;
  Image figure(2 * w, h, Vec3(1.0));
  for (int i = 0; i < 2; ++i) {
    Image img = render(*panels[i], camera, shaded);
    for (int y = 60; y < h - 40; y += 70) {
      for (int x = 60; x < w - 40; x += 70) {
        const auto p = panels[i]->firstHit(camera.ray(x + 0.5, y + 0.5));
        if (!p) continue;
        for (double sign : {1.0, -1.0}) {
          traceLine(*panels[i], camera, img, *p, 1, sign, Vec3(0.75, 0.05, 0.1));
          traceLine(*panels[i], camera, img, *p, 2, sign, Vec3(0.05, 0.15, 0.7));
        }
      }
    }
    drawText(img, 12, 12, labels[i], Vec3(0.0), 2);
    figure.paste(img, i * w, 0);
  }
  writeImage(figure, argc > 1 ? argv[1] : "fig11_curvature_lines.png");
} catch (const smurf::Error& e) {
  std::cerr << "fig11_curvature_lines: " << e.what() << '\n';
  return 1;
}
