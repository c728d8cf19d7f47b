// The C++ side of the Python module's bit-for-bit test (test_cpp_agreement.py): the hit lists
// of rays read from stdin ("ox oy oz dx dy dz" per line, hexadecimal floats allowed), one line
// per ray: the number of hits, then t and member of each, t as a hexadecimal float.
//   reference_hits torus | icosphere | iso  < rays
//   reference_hits icosphere-mesh            (the mesh's vertices and faces, for Python)

#include <cstdio>
#include <cstring>
#include <memory>

#include "smurf/smurf.h"

namespace {

// The volume of test_cpp_agreement.py: f = x^2 + y^2 + z^2 on a 17^3 grid, spacing 0.25 from
// -2 (every sample exact in binary), iso-value 1, Catmull-Rom.
std::shared_ptr<smurf::Smurf> isoSphere() {
  smurf::Grid g;
  g.size = {17, 17, 17};
  g.spacing = smurf::Vec3(0.25);
  g.origin = smurf::Vec3(-2.0);
  std::vector<float> v;
  for (int k = 0; k < 17; ++k)
    for (int j = 0; j < 17; ++j)
      for (int i = 0; i < 17; ++i) {
        const smurf::Vec3 x = g.toWorld(smurf::Vec3(i, j, k));
        v.push_back(float(glm::dot(x, x)));
      }
  smurf::IsoOptions o;
  o.kernel = smurf::Kernel::CatmullRom;
  return smurf::IsoSmurf::create(std::make_shared<smurf::SampledScalVolData>(g, std::move(v), "r2"), 1.0, o);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: reference_hits torus|icosphere|iso|icosphere-mesh < rays\n");
    return 2;
  }
  const smurf::TriangleMesh ico = smurf::reference::icosphere(3).mesh;
  if (std::strcmp(argv[1], "icosphere-mesh") == 0) {
    std::printf("%zu %zu\n", ico.positions.size(), ico.triangles.size());
    for (const auto& p : ico.positions) std::printf("%a %a %a\n", p.x, p.y, p.z);
    for (const auto& t : ico.triangles) std::printf("%u %u %u\n", t[0], t[1], t[2]);
    return 0;
  }
  std::shared_ptr<smurf::Smurf> s;
  if (std::strcmp(argv[1], "torus") == 0) s = smurf::AnaSmurf::torus(2.0, 0.5);
  else if (std::strcmp(argv[1], "icosphere") == 0) s = smurf::PolySmurf::fromMesh(ico, "icosphere");
  else if (std::strcmp(argv[1], "iso") == 0) s = isoSphere();
  else return 2;
  double o[3], d[3];
  while (std::scanf("%la %la %la %la %la %la", &o[0], &o[1], &o[2], &d[0], &d[1], &d[2]) == 6) {
    const smurf::HitList list = s->hitList(smurf::Ray{smurf::Vec3(o[0], o[1], o[2]), smurf::Vec3(d[0], d[1], d[2])});
    std::printf("%zu", list.size());
    for (const smurf::Hit& h : list) std::printf(" %a %u", h.t, h.member);
    std::printf("\n");
  }
  return 0;
}
