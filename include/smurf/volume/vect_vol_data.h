#pragma once
/// @file
/// VectVolData: a vector field v(x) (a flow), sampled on a regular grid or given as a
/// callable, with a clear "outside the domain" answer.

#include <array>
#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "smurf/core/bounds.h"
#include "smurf/math/functions.h"
#include "smurf/math/jet.h"
#include "smurf/volume/grid.h"

namespace smurf {

/// The type-erased evaluators of an analytic vector field. A template callable
/// `[](const auto& p) { return Vec3T<T>{...}; }` fills both (fromTemplate; the Jacobian is
/// then exact, by automatic differentiation); an opaque one only `value` (central
/// differences, step 1e-6 of the domain's size).
struct VectorFunction {
  std::function<Vec3(const Vec3&)> value;
  /// The value and first partials (a first-order jet: VectorSample's Jacobian, without the
  /// second derivatives' work).
  std::function<Vec3T<Jet<3, double, 1>>(const Vec3T<Jet<3, double, 1>>&)> jet;

  template <class F>
  static VectorFunction fromTemplate(F f) {
    VectorFunction fn;
    fn.value = [f](const Vec3& p) {
      const Vec3T<double> r = f(Vec3T<double>{p.x, p.y, p.z});
      return Vec3(r.x, r.y, r.z);
    };
    fn.jet = [f](const Vec3T<Jet<3, double, 1>>& p) { return Vec3T<Jet<3, double, 1>>(f(p)); };
    return fn;
  }
};

/// v and its Jacobian J[i][j] = d v_i / d x_j at a point (world units).
struct VectorSample {
  Vec3 value{0.0};
  std::array<Vec3, 3> jacobian{Vec3(0.0), Vec3(0.0), Vec3(0.0)};  ///< rows
};

class SampledVectVolData;
class AnalyticVectVolData;

/// A vector field v(x) over a domain: the common interface of sampled data
/// (SampledVectVolData, on a regular or curvilinear grid: the SMURF paper's case 3) and
/// analytic dynamical systems (AnalyticVectVolData, case 4). Every call here is defined for
/// both. Outside the domain (the grid's cells, or the analytic domain box) the field is
/// undefined: value() and sample() are empty there, which the integrators report as leaving
/// the domain.
///
/// Immutable after construction and safe for concurrent readers.
class VectVolData {
 public:
  virtual ~VectVolData();
  VectVolData(const VectVolData&) = delete;
  VectVolData& operator=(const VectVolData&) = delete;

  /// Analytic data from a template callable `f(const Vec3T<T>&) -> Vec3T<T>` on `domain`.
  template <class F>
  static std::shared_ptr<AnalyticVectVolData> analytic(F f, const Bounds& domain, std::string name);
  /// Analytic data from an opaque callable (derivatives by central differences).
  static std::shared_ptr<AnalyticVectVolData> fromOpaque(std::function<Vec3(const Vec3&)> f,
                                                         const Bounds& domain, std::string name);
  /// Ready-made analytic flows by name (see builtinNames()); InvalidArgument listing the
  /// names otherwise:
  /// - "abc": the Arnold-Beltrami-Childress flow (A = sqrt 3, B = sqrt 2, C = 1) on the
  ///   periodic cell [0, 2 pi]^3;
  /// - "lorenz": the Lorenz system (sigma 10, rho 28, beta 8/3) on [-30, 30]^2 x [-5, 60];
  /// - "screw": v = (-y, x, 0.2) on [-2, 2]^2 x [-1, 3] (a radial seed line sweeps a
  ///   helicoid);
  /// - "saddle": the linear field v = (x, -y, 0.3) on [-3, 3]^2 x [-1, 2].
  static std::shared_ptr<AnalyticVectVolData> builtin(const std::string& name);
  static std::vector<std::string> builtinNames();

  const std::string& name() const { return name_; }
  /// The domain's box: the samples' box or the analytic domain.
  const Bounds& bounds() const { return bounds_; }
  /// True inside bounds() (a curvilinear grid's cells may cover less: value() decides).
  bool contains(const Vec3& x) const;
  /// The largest finite sample magnitude (sampled data), or the largest |v| at the centre and
  /// corners of the domain (analytic): the speed scale of default integration steps.
  double maxSpeed() const { return maxSpeed_; }
  /// v(x); empty outside the domain (or where an analytic field is not finite).
  virtual std::optional<Vec3> value(const Vec3& x) const = 0;
  /// v(x) and its Jacobian; empty outside the domain.
  virtual std::optional<VectorSample> sample(const Vec3& x) const = 0;
  /// The cell holding x (its first grid point's index (i, j, k), as sample() chooses it) of a
  /// sampled field, whose trilinear reconstruction is smooth inside a cell and only continuous
  /// across its faces; Dormand-Prince integration ends its steps at the faces (streamline.h).
  /// Empty for an analytic field (smooth everywhere) and outside the domain.
  virtual std::optional<std::array<int, 3>> cellOf(const Vec3& x) const;

  /// The sampled data behind this field, or null for analytic data.
  virtual const SampledVectVolData* asSampled() const { return nullptr; }
  /// The analytic data behind this field, or null for sampled data.
  virtual const AnalyticVectVolData* asAnalytic() const { return nullptr; }

 protected:
  explicit VectVolData(std::string name) : name_(std::move(name)) {}
  Bounds bounds_;
  std::string name_;
  double maxSpeed_ = 0.0;
};

/// A vector field sampled on a regular or a curvilinear grid, reconstructed trilinearly.
class SampledVectVolData final : public VectVolData {
 public:
  /// Regular grid: three floats per grid point (x fastest, then y, then z). Throws
  /// InvalidArgument for a bad grid, a count that does not match or a non-finite sample.
  SampledVectVolData(const Grid& grid, std::vector<float> samples, std::string name);
  /// Curvilinear grid: `dims` points per axis (each >= 2), their world positions `nodes` (i
  /// fastest) and three floats per point. Cells are the hexahedra of neighbouring nodes,
  /// mapped trilinearly from computational space; the field is interpolated trilinearly in
  /// computational space. Throws InvalidArgument for counts that do not match or non-finite
  /// input.
  SampledVectVolData(const std::array<int, 3>& dims, std::vector<Vec3> nodes, std::vector<float> samples,
                     std::string name);
  ~SampledVectVolData() override;

  std::optional<Vec3> value(const Vec3& x) const override;
  std::optional<VectorSample> sample(const Vec3& x) const override;
  std::optional<std::array<int, 3>> cellOf(const Vec3& x) const override;
  /// The trilinear reconstruction of `cell` (an index cellOf gives) at x, extended beyond the
  /// cell's faces: what the stages of an integration step inside that cell evaluate. On a
  /// curvilinear grid x is mapped into the cell by inverting the cell's own trilinear map
  /// (extended likewise). Empty outside the domain (for a curvilinear grid: beyond a face of
  /// the grid's boundary, or where the cell's map cannot be inverted at x) and for a cell that
  /// is not the grid's.
  std::optional<VectorSample> sampleInCell(const Vec3& x, const std::array<int, 3>& cell) const;
  const SampledVectVolData* asSampled() const override { return this; }

  bool isCurvilinear() const { return !nodes_.empty(); }
  /// Points per axis (both kinds); spacing and origin for the regular kind only.
  const Grid& grid() const { return grid_; }
  /// World positions of a curvilinear grid's points (empty for a regular grid).
  const std::vector<Vec3>& nodes() const { return nodes_; }
  /// The continuous grid index (i + xi, j + eta, k + zeta) of a world position: for a
  /// curvilinear grid by Newton's method on the trilinear map of a cell, walking from the
  /// cell this thread found last and, failing that, from the cells a coarse spatial index
  /// lists for the position; for a regular grid directly. A point more than 1e-12 of a cell
  /// (about Newton's precision) from a face belongs to the cell on its side, whichever cell
  /// the walk starts from; one nearer may be given to either. Empty outside the grid.
  std::optional<Vec3> locate(const Vec3& x) const;
  /// The cell of a continuous grid index that locate() gives: cellOf(x) is cellAt(*locate(x)).
  std::array<int, 3> cellAt(const Vec3& index) const;
  /// The world position of a continuous grid index (the forward map; clamped to the grid).
  Vec3 toWorld(const Vec3& index) const;
  const std::vector<float>& samples() const { return samples_; }

 private:
  std::optional<Vec3> regularIndex(const Vec3& x) const;
  std::optional<VectorSample> trilinearSample(const std::array<int, 3>& c, const std::array<double, 3>& f) const;
  bool aligned_ = true;  // grid_.axisAligned(), kept for the regular grid's queries
  glm::dmat3 indexFromWorld_{1.0};
  struct Locator;
  bool solveInCell(std::size_t cell, const Vec3& x, Vec3& xi) const;
  void cellCorners(std::size_t cell, Vec3 (&corner)[8]) const;
  std::size_t cellIndex(const std::array<int, 3>& c) const;  // (i, j, k) -> the cells' running index
  Grid grid_;
  std::vector<float> samples_;
  std::vector<Vec3> nodes_;
  std::shared_ptr<const Locator> locator_;
};

/// An analytic vector field (a dynamical system) on a finite box.
class AnalyticVectVolData final : public VectVolData {
 public:
  /// Throws InvalidArgument for a missing function, a bad domain or a field that is not
  /// finite at the domain's centre.
  AnalyticVectVolData(VectorFunction f, const Bounds& domain, std::string name);
  ~AnalyticVectVolData() override;

  std::optional<Vec3> value(const Vec3& x) const override;
  std::optional<VectorSample> sample(const Vec3& x) const override;
  const AnalyticVectVolData* asAnalytic() const override { return this; }
  const VectorFunction& function() const { return f_; }

 private:
  VectorFunction f_;
};

template <class F>
std::shared_ptr<AnalyticVectVolData> VectVolData::analytic(F f, const Bounds& domain, std::string name) {
  return std::make_shared<AnalyticVectVolData>(VectorFunction::fromTemplate(std::move(f)), domain, std::move(name));
}

}  // namespace smurf
