#pragma once
// Internal: a stream surface's points x(s, t) and dx/ds without integrating from the seed curve
// for each one (StreamSmurf's refined hits).
//
// The surface is cut into strips in s, halved where needed (a binary tree, built lazily: each
// strip by the first thread that needs it, while others build other strips). A strip [a, b]
// integrates the streamlines of degree + 1 Chebyshev-Lobatto points in s once, keeping their
// accepted states (t, x, v and dv/dt = J v); x(s, t) is the polynomial through those
// streamlines' points at t (barycentric), each point the quintic Hermite interpolant of its
// streamline's states around t (of the integration's own order), and dx/ds the derivative of
// that polynomial. Two more streamlines between the nodes, where the interpolation error peaks,
// carry the flow map's derivative along and check the strip: it answers for the times up to the
// first of their states where x is off by more than kValueTolerance of the integration's
// tolerance, and not past the end of any of its streamlines. Its dx/ds counts as checked
// (Point::tangentChecked, for normals) up to the first state where dx/ds is off by more than
// kTangentTolerance relative: the derivative of the interpolant amplifies the integration's
// noise by the degree squared over the strip's width, so narrow strips answer for x, not for
// normals. The degree is the lowest of kDegrees that answers as long as the highest (their
// points are nested: degree 4 adds two streamlines to degree 2's three, degree 8 four more), so
// that a surface smooth in s costs three streamlines a point; a strip's halves start one degree
// below its own. Later times go to the halves, down to kMaxDepth (kDepthPastEnds for times none
// of a strip's streamlines reaches); beyond, or where no strip answers, at() is empty and the
// caller integrates from the seed.
//
// Which strip answers for (s, t) depends on (s, t) alone, never on which strips other
// threads built first: the answers are the same on any number of threads.

#include <array>
#include <atomic>
#include <cstddef>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <vector>

#include "smurf/stream/streamline.h"

namespace smurf::detail {

class FlowPatches {
 public:
  static constexpr int kDegrees[] = {2, 4, 8};
  static constexpr int kDegree = 8;  // the highest
  static constexpr int kMaxDepth = 12;
  // From this depth on a strip is halved only for times that one of its streamlines reaches:
  // the streamline of an s between them almost surely stops before too, which the caller's
  // integration then finds out.
  static constexpr int kDepthPastEnds = 6;
  // Of the integration's tolerance (IntegrationOptions::tolerance of the field's diagonal):
  // a strip's checks must agree with its interpolant to this.
  static constexpr double kValueTolerance = 1.0;
  static constexpr double kTangentTolerance = 2e-9;

  struct Point {
    Vec3 x, dxds;
    bool tangentChecked = false;  // dx/ds held to kTangentTolerance at the checks (for normals)
  };

  FlowPatches(const VectVolData& field, std::function<Vec3(double)> seed, double maxTime,
              const IntegrationOptions& options);
  ~FlowPatches();
  FlowPatches(const FlowPatches&) = delete;
  FlowPatches& operator=(const FlowPatches&) = delete;

  /// x(s, t) and dx/ds from the strip that answers for (s, t), or empty (integrate instead).
  std::optional<Point> at(double s, double t) const;

  /// Streamlines integrated, strips built and the bytes of the streamlines' states kept so far.
  std::size_t linesIntegrated() const;
  std::size_t stripsBuilt() const;
  std::size_t bytesKept() const;

 private:
  struct State {
    double t;
    Vec3 x, v, a;  // a = dv/dt = J v
  };
  struct Line {
    std::vector<State> states;  // empty where the seed point lies outside the domain
    double end = -1.0;          // the last time reached
    Vec3 at(double t) const;    // x(t), between the states
  };
  struct Strip {
    double a, b;
    int depth;
    int level = 0;                                 // the degree: kDegrees[level]
    std::array<const Line*, kDegree + 1> nodes{};  // the first kDegrees[level] + 1
    double good = -1.0;                            // answers for t <= good
    double tangent = -1.0;                         // and its dx/ds for t <= tangent (<= good)
    double reach = -1.0;                           // the last time any of its streamlines reaches
    // The halves, built on first use: one thread builds each (under its mutex), others wait
    // for that one only.
    mutable std::atomic<const Strip*> half[2] = {nullptr, nullptr};
    mutable std::unique_ptr<const Strip> owned[2];
    mutable std::mutex building[2];
  };

  const Strip* child(const Strip* parent, int side) const;  // built on first use
  // The degrees tried start at kDegrees[firstLevel].
  std::unique_ptr<const Strip> build(double a, double b, int depth, int firstLevel) const;
  const Line* line(double s) const;  // integrated on first use (by one thread, or two at once)
  Point evaluate(const Strip& strip, double s, double t) const;

  const VectVolData& field_;
  std::function<Vec3(double)> seed_;
  double maxTime_;
  IntegrationOptions options_;
  double valueTolerance_;  // world length
  // For each degree: the Chebyshev-Lobatto points on [-1, 1] (increasing), their barycentric
  // weights and the differentiation matrix.
  struct Grid {
    std::array<double, kDegree + 1> nodes, weights;
    std::array<std::array<double, kDegree + 1>, kDegree + 1> diff;
  };
  std::array<Grid, 3> grids_;

  mutable std::mutex linesMutex_;  // held only to look lines_ up or add to it
  mutable std::map<double, std::unique_ptr<const Line>> lines_;
  mutable std::mutex rootMutex_;
  mutable std::unique_ptr<const Strip> root_;
  mutable std::atomic<const Strip*> rootReady_{nullptr};
  mutable std::atomic<std::size_t> integrated_{0}, strips_{0};
};

}  // namespace smurf::detail
