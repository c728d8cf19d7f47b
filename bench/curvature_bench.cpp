// Curvature from sampled fields: for each kernel, the RMS and maximum error of k1, k2
// (normalised by max |k|) and the normal's angle error at points of the exact surface,
// for fields sampled at 32^3, 64^3 and 128^3, the observed convergence order, and the
// probe rate (value + gradient + Hessian + curvature) on one thread.
//
//   curvature_bench [points]   (default 20000)

#include <smurf/smurf.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <memory>
#include <random>

#ifdef SMURF_HAVE_TEEM
#include <teem/gage.h>
#include <teem/nrrd.h>
#endif

namespace {

using smurf::Vec3;

struct Field {
  const char* name;
  std::function<double(const Vec3&)> f;  // inside positive (density convention)
  std::function<Vec3(std::mt19937&)> surfacePoint;
  std::function<smurf::Curvature(const Vec3&)> exact;  // k1, k2 at a surface point
  std::function<Vec3(const Vec3&)> normal;
  std::function<Vec3(const Vec3&)> dir1;  // exact direction of k1 (none for the sphere)
};

Vec3 randomDirection(std::mt19937& rng) {
  std::normal_distribution<double> N;
  return glm::normalize(Vec3(N(rng), N(rng), N(rng)));
}

std::vector<Field> fields() {
  std::vector<Field> out;
  out.push_back({"sphere distance (r = 1)",
                 [](const Vec3& x) { return 1.0 - glm::length(x); },
                 [](std::mt19937& rng) { return randomDirection(rng); },
                 [](const Vec3&) { return smurf::Curvature{1.0, 1.0, {}, {}}; },
                 [](const Vec3& x) { return glm::normalize(x); },
                 nullptr});
  // The same sphere moved towards the +x face: its surface comes within 0.15 of the grid's
  // border (1.5 / 3 / 6 voxels at N = 32 / 64 / 128), where the kernels' border handling shows.
  const Vec3 off(0.35, 0.0, 0.0);
  out.push_back({"sphere near the border (r = 1, centre 0.35, 0, 0)",
                 [=](const Vec3& x) { return 1.0 - glm::length(x - off); },
                 [=](std::mt19937& rng) { return off + randomDirection(rng); },
                 [](const Vec3&) { return smurf::Curvature{1.0, 1.0, {}, {}}; },
                 [=](const Vec3& x) { return glm::normalize(x - off); },
                 nullptr});
  const double R = 1.0, r = 0.4;
  out.push_back({"torus distance (R = 1, r = 0.4)",
                 [=](const Vec3& x) { return r - std::hypot(std::hypot(x.x, x.y) - R, x.z); },
                 [=](std::mt19937& rng) {
                   std::uniform_real_distribution<double> A(0, 2 * 3.14159265358979);
                   const double t = A(rng), p = A(rng);
                   return Vec3((R + r * std::cos(p)) * std::cos(t), (R + r * std::cos(p)) * std::sin(t), r * std::sin(p));
                 },
                 [=](const Vec3& x) {
                   const double rho = std::hypot(x.x, x.y), cp = (rho - R) / r;
                   return smurf::Curvature{1.0 / r, cp / (R + r * cp), {}, {}};
                 },
                 [=](const Vec3& x) {
                   const double rho = std::hypot(x.x, x.y);
                   return glm::normalize(Vec3(x.x * (rho - R) / rho, x.y * (rho - R) / rho, x.z));
                 },
                 [=](const Vec3& x) {  // the meridian: k1 = 1 / r
                   const double th = std::atan2(x.y, x.x), ph = std::atan2(x.z, std::hypot(x.x, x.y) - R);
                   return Vec3(-std::sin(ph) * std::cos(th), -std::sin(ph) * std::sin(th), std::cos(ph));
                 }});
  const double a = 0.7, b = 1.0, c = 1.3;
  out.push_back({"ellipsoid polynomial (0.7, 1, 1.3)",
                 [=](const Vec3& x) { return 1.0 - (x.x * x.x / (a * a) + x.y * x.y / (b * b) + x.z * x.z / (c * c)); },
                 [=](std::mt19937& rng) {
                   const Vec3 u = randomDirection(rng);
                   return Vec3(a * u.x, b * u.y, c * u.z);
                 },
                 [=](const Vec3& x) {
                   const double a2 = a * a, b2 = b * b, c2 = c * c;
                   const double h = glm::length(Vec3(x.x / a2, x.y / b2, x.z / c2));
                   const double K = 1.0 / (a2 * b2 * c2 * std::pow(h, 4));
                   const double H = (a2 + b2 + c2 - glm::dot(x, x)) / (2 * a2 * b2 * c2 * h * h * h);
                   const double q = std::sqrt(std::max(0.0, H * H - K));
                   return smurf::Curvature{H + q, H - q, {}, {}};
                 },
                 [=](const Vec3& x) { return glm::normalize(Vec3(x.x / (a * a), x.y / (b * b), x.z / (c * c))); },
                 [=](const Vec3& x) {  // eigenvector of the exact shape operator
                   const Vec3 H[3] = {Vec3(2 / (a * a), 0, 0), Vec3(0, 2 / (b * b), 0), Vec3(0, 0, 2 / (c * c))};
                   return smurf::levelSetGeometry(Vec3(2 * x.x / (a * a), 2 * x.y / (b * b), 2 * x.z / (c * c)), H).curvature.dir1;
                 }});
  return out;
}

// The peer: teem's gage, probing the same samples with its kernels (optional target).
struct Probe {
  bool ok = false;
  smurf::Curvature k;
  Vec3 normal;
};
class Gage {
 public:
#ifdef SMURF_HAVE_TEEM
  // kernel 1: cubic B-spline, 2: Catmull-Rom, 3: cubic B-spline on samples prefiltered with
  // teem's nrrdKernelBSpline3ApproxInverse (the interpolating B-spline, as teem makes it).
  // (gage's tent / central-difference set has no second-derivative kernel of its own, so its
  // curvature is not comparable and is left out.)
  Gage(const smurf::SampledScalVolData& v, int kernel) : grid_(v.grid()) {
    samples_ = v.samples().toFloats();
    nin_ = nrrdNew();
    nrrdWrap_va(nin_, samples_.data(), nrrdTypeFloat, 3, size_t(grid_.size[0]), size_t(grid_.size[1]),
                size_t(grid_.size[2]));
    nrrdAxisInfoSet_va(nin_, nrrdAxisInfoSpacing, grid_.spacing.x, grid_.spacing.y, grid_.spacing.z);
    nrrdAxisInfoSet_va(nin_, nrrdAxisInfoCenter, nrrdCenterNode, nrrdCenterNode, nrrdCenterNode);
    if (kernel == 3) {  // the same number of samples along each axis, through the inverse kernel
      double none[NRRD_KERNEL_PARMS_NUM] = {0.0};
      NrrdResampleContext* rs = nrrdResampleContextNew();
      prefiltered_ = nrrdNew();
      bool bad = nrrdResampleDefaultCenterSet(rs, nrrdCenterNode) || nrrdResampleInputSet(rs, nin_) ||
                 nrrdResampleBoundarySet(rs, nrrdBoundaryBleed) || nrrdResampleTypeOutSet(rs, nrrdTypeFloat) ||
                 nrrdResampleRenormalizeSet(rs, AIR_FALSE);
      for (unsigned a = 0; a < 3 && !bad; ++a) {
        bad = nrrdResampleKernelSet(rs, a, nrrdKernelBSpline3ApproxInverse, none) ||
              nrrdResampleSamplesSet(rs, a, size_t(grid_.size[a])) || nrrdResampleRangeFullSet(rs, a);
      }
      bad = bad || nrrdResampleExecute(rs, prefiltered_);
      nrrdResampleContextNix(rs);
      if (bad) {
        char* err = biffGetDone(NRRD);
        std::fprintf(stderr, "teem prefilter: %s\n", err);
        free(err);
        return;
      }
      nrrdAxisInfoSet_va(prefiltered_, nrrdAxisInfoSpacing, grid_.spacing.x, grid_.spacing.y, grid_.spacing.z);
      kernel = 1;
    }
    ctx_ = gageContextNew();
    gageParmSet(ctx_, gageParmOrientationFromSpacing, AIR_TRUE);
    pvl_ = gagePerVolumeNew(ctx_, prefiltered_ ? prefiltered_ : nin_, gageKindScl);
    gagePerVolumeAttach(ctx_, pvl_);
    double parm[NRRD_KERNEL_PARMS_NUM] = {1.0, 0.0, 0.5};
    if (kernel == 0) {
      gageKernelSet(ctx_, gageKernel00, nrrdKernelTent, parm);
      gageKernelSet(ctx_, gageKernel11, nrrdKernelCentDiff, parm);
      gageKernelSet(ctx_, gageKernel22, nrrdKernelCentDiff, parm);
    } else if (kernel == 1) {
      gageKernelSet(ctx_, gageKernel00, nrrdKernelBSpline3, parm);
      gageKernelSet(ctx_, gageKernel11, nrrdKernelBSpline3D, parm);
      gageKernelSet(ctx_, gageKernel22, nrrdKernelBSpline3DD, parm);
    } else {
      gageKernelSet(ctx_, gageKernel00, nrrdKernelCatmullRom, parm);
      gageKernelSet(ctx_, gageKernel11, nrrdKernelCatmullRomD, parm);
      gageKernelSet(ctx_, gageKernel22, nrrdKernelCatmullRomDD, parm);
    }
    gageQueryItemOn(ctx_, pvl_, gageSclK1);
    gageQueryItemOn(ctx_, pvl_, gageSclK2);
    gageQueryItemOn(ctx_, pvl_, gageSclNormal);
    gageQueryItemOn(ctx_, pvl_, gageSclCurvDir1);
    ok_ = gageUpdate(ctx_) == 0;
    k1_ = gageAnswerPointer(ctx_, pvl_, gageSclK1);
    k2_ = gageAnswerPointer(ctx_, pvl_, gageSclK2);
    n_ = gageAnswerPointer(ctx_, pvl_, gageSclNormal);
    d1_ = gageAnswerPointer(ctx_, pvl_, gageSclCurvDir1);
  }
  ~Gage() {
    gageContextNix(ctx_);
    nrrdNix(nin_);
    if (prefiltered_) nrrdNuke(prefiltered_);
  }
  Probe probe(const Vec3& world) {
    Probe p;
    const Vec3 i = grid_.toIndex(world);
    if (!ok_ || gageProbeSpace(ctx_, i.x, i.y, i.z, AIR_TRUE, AIR_TRUE)) return p;
    // gage's normal points down the gradient (towards the inside of density data), and its
    // curvature is positive for a bright ball: the same as smurf's.
    p.ok = true;
    p.k = smurf::Curvature{k1_[0], k2_[0], Vec3(d1_[0], d1_[1], d1_[2]), {}};
    p.normal = -Vec3(n_[0], n_[1], n_[2]);
    return p;
  }
  static const char* name(int kernel) {
    return kernel == 0 ? "gage tent/cd" : kernel == 1 ? "gage bspline" : kernel == 2 ? "gage catmull-rom" : "gage bspl prefilt";
  }

 private:
  smurf::Grid grid_;
  std::vector<float> samples_;
  Nrrd* nin_ = nullptr;
  Nrrd* prefiltered_ = nullptr;  // kernel 3's prefiltered samples (teem's own copy)
  gageContext* ctx_ = nullptr;
  gagePerVolume* pvl_ = nullptr;
  bool ok_ = false;
  const double *k1_ = nullptr, *k2_ = nullptr, *n_ = nullptr, *d1_ = nullptr;
#endif
};

}  // namespace

int main(int argc, char** argv) {
  const int points = argc > 1 ? std::atoi(argv[1]) : 20000;
  const smurf::Kernel kernels[] = {smurf::Kernel::Trilinear, smurf::Kernel::CatmullRom,
                                   smurf::Kernel::BSpline, smurf::Kernel::BSplineInterpolating};
#ifdef SMURF_HAVE_TEEM
  const bool haveGage = true;
#else
  const bool haveGage = false;
  std::printf("(teem's gage not found at build time: the peer rows are left out)\n");
#endif
  std::printf("curvature at %d exact surface points; errors: k RMS and max / max|k|, normal angle (deg),\n"
              "dir1 angle (deg, mod 180, where k1 - k2 > 0.05 max|k|); order of the k RMS\n", points);
  for (const Field& field : fields()) {
    std::printf("\n%s, sampled on [-1.5, 1.5]^3\n", field.name);
    std::printf("%-16s %5s %11s %11s %11s %11s %11s %8s %12s\n", "kernel", "N", "k RMS", "k max", "normal RMS",
                "normal max", "dir1 RMS", "order", "probes/s");
    std::mt19937 rng(7);
    std::vector<Vec3> pts(points);
    for (Vec3& p : pts) p = field.surfacePoint(rng);
    double kmax = 0;
    for (const Vec3& p : pts) {
      const auto k = field.exact(p);
      kmax = std::max({kmax, std::fabs(k.k1), std::fabs(k.k2)});
    }
    // Rows: our four kernels, then gage's B-spline, Catmull-Rom and prefiltered B-spline (when
    // built with teem).
    const int rows = 4 + (haveGage ? 3 : 0);
    for (int row = 0; row < rows; ++row) {
      const bool peer = row >= 4;
      const smurf::Kernel kernel = peer ? smurf::Kernel::Trilinear : kernels[row];
      double previous = 0;
      for (int n : {32, 64, 128}) {
        smurf::Grid g;
        g.size = {n, n, n};
        g.spacing = Vec3(3.0 / (n - 1));
        g.origin = Vec3(-1.5);
        std::vector<float> s(g.sampleCount());
        for (int k = 0; k < n; ++k)
          for (int j = 0; j < n; ++j)
            for (int i = 0; i < n; ++i) s[g.index(i, j, k)] = float(field.f(g.toWorld(Vec3(i, j, k))));
        const smurf::SampledScalVolData v(g, std::move(s), field.name);
        v.coefficients(kernel);  // build the prefilter outside the timing
#ifdef SMURF_HAVE_TEEM
        std::unique_ptr<Gage> gage = peer ? std::make_unique<Gage>(v, row - 3) : nullptr;
#endif
        // Timed: the probes alone (value, gradient, Hessian, curvature, normal) into a buffer.
        std::vector<Probe> out(pts.size());
        const auto t0 = std::chrono::steady_clock::now();
        for (std::size_t q = 0; q < pts.size(); ++q) {
          if (!peer) {
            const smurf::FieldSample f = v.evaluate(pts[q], kernel);
            const Vec3 H[3] = {-f.hessian[0], -f.hessian[1], -f.hessian[2]};
            const auto geo = smurf::levelSetGeometry(-f.gradient, H);
            out[q] = Probe{true, geo.curvature, geo.normal};
          } else {
#ifdef SMURF_HAVE_TEEM
            out[q] = gage->probe(pts[q]);
#endif
          }
        }
        const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        // Untimed: the errors against the closed forms.
        double se = 0, me = 0, sa = 0, ma = 0, sd = 0;
        long used = 0, dirs = 0;
        for (std::size_t q = 0; q < pts.size(); ++q) {
          if (!out[q].ok) continue;
          const Vec3& p = pts[q];
          const smurf::Curvature& k = out[q].k;
          const auto ex = field.exact(p);
          const double e = std::max(std::fabs(k.k1 - ex.k1), std::fabs(k.k2 - ex.k2)) / kmax;
          se += e * e;
          me = std::max(me, e);
          const double ang = std::acos(std::clamp(glm::dot(out[q].normal, field.normal(p)), -1.0, 1.0)) * 180 / 3.14159265358979;
          sa += ang * ang;
          ma = std::max(ma, ang);
          if (field.dir1 && ex.k1 - ex.k2 > 0.05 * kmax) {  // directions are defined
            const double dd = std::acos(std::min(1.0, std::fabs(glm::dot(glm::normalize(k.dir1), field.dir1(p))))) * 180 / 3.14159265358979;
            sd += dd * dd;
            ++dirs;
          }
          ++used;
        }
        const double rms = std::sqrt(se / std::max(1L, used));
        char order[16] = "";
        if (previous > 0) std::snprintf(order, sizeof order, "%.2f", std::log2(previous / rms));
#ifdef SMURF_HAVE_TEEM
        const char* label = peer ? Gage::name(row - 3) : smurf::kernelName(kernel);
#else
        const char* label = smurf::kernelName(kernel);
#endif
        char dir[16] = "-";
        if (dirs) std::snprintf(dir, sizeof dir, "%.2e", std::sqrt(sd / dirs));
        std::printf("%-16s %5d %11.2e %11.2e %11.2e %11.2e %11s %8s %12.0f\n", label, n, rms, me,
                    std::sqrt(sa / std::max(1L, used)), ma, dir, order, used / secs);
        previous = rms;
      }
    }
  }
  return 0;
}
