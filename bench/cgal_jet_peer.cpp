// The CGAL peer: what a user would write with CGAL's jet fitting on a mesh (see the header).
#include "cgal_jet_peer.h"

#include <CGAL/Monge_via_jet_fitting.h>
#include <CGAL/Simple_cartesian.h>

std::vector<smurf::Curvature> cgalJet(const smurf::PolySmurf& surface, int degree, int rings) {
  using Kernel = CGAL::Simple_cartesian<double>;
  using Fitting = CGAL::Monge_via_jet_fitting<Kernel>;
  const auto& mesh = surface.mesh();
  const auto& topo = surface.topology();
  std::vector<smurf::Curvature> out(mesh.positions.size());
  std::vector<std::uint32_t> ring, mark(mesh.positions.size(), 0);
  std::vector<Kernel::Point_3> points;
  Fitting fit;
  for (std::uint32_t v = 0; v < mesh.positions.size(); ++v) {
    topo.kRing(v, rings, ring, mark, v + 1);
    points.clear();
    for (std::uint32_t w : ring) {
      const smurf::Vec3& p = mesh.positions[w];
      points.emplace_back(p.x, p.y, p.z);
    }
    const std::size_t needed = std::size_t((degree + 1) * (degree + 2) / 2);
    if (points.size() < needed) continue;  // CGAL's precondition: as many points as coefficients
    Fitting::Monge_form m = fit(points.begin(), points.end(), std::size_t(degree), 2);
    const smurf::Vec3 n = surface.vertexNormals()[v];
    m.comply_wrt_given_normal(Kernel::Vector_3(n.x, n.y, n.z));
    // CGAL's curvature is positive where the surface bends towards its normal: smurf's sign
    // is the opposite, so CGAL's minimum is smurf's maximum.
    const auto d1 = m.minimal_principal_direction(), d2 = m.maximal_principal_direction();
    out[v].k1 = -m.principal_curvatures(1);
    out[v].k2 = -m.principal_curvatures(0);
    out[v].dir1 = smurf::Vec3(d1.x(), d1.y(), d1.z());
    out[v].dir2 = smurf::Vec3(d2.x(), d2.y(), d2.z());
  }
  return out;
}
