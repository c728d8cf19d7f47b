// The public API cannot be misused into a crash: lifetimes, provenance, flags, undefined
// quantities, and what docs/conventions.md promises about threads. Every case here crashed,
// read out of bounds or compiled to a wrong answer before API 1.0; under AddressSanitizer
// (the sanitize job of .ci/run) a regression shows as a report, not as luck.

#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <thread>
#include <vector>

#include "smurf/smurf.h"

namespace smurf {
namespace {

bool mentions(const std::exception& e, const std::string& what) {
  return std::string(e.what()).find(what) != std::string::npos;
}

TEST(Lifetime, PointOfATemporarySurfaceKeepsItAlive) {
  // The surface's only shared_ptr is a temporary, destroyed at the end of the statement.
  const auto p = AnaSmurf::sphere(Vec3(0.0), 1.0)->firstHit(Ray{Vec3(0, 0, -3), Vec3(0, 0, 1)});
  ASSERT_TRUE(p);
  EXPECT_NEAR(p->normal().z, -1.0, 1e-15);
  EXPECT_NEAR(p->curvature().k1, 1.0, 1e-12);
  EXPECT_EQ(p->surfacePtr().use_count(), 1);  // the point alone owns it now
}

TEST(Lifetime, HitListOfATemporarySurfaceKeepsItAlive) {
  const HitList hits = AnaSmurf::torus(1.0, 0.4)->hitList(Ray{Vec3(-3, 0, 0), Vec3(1, 0, 0)});
  ASSERT_EQ(hits.size(), 4u);
  ASSERT_NE(hits.surface(), nullptr);
  const SmurfPoint p = hits.surface()->point(hits, 3);
  EXPECT_NEAR(p.position().x, 1.4, 1e-12);
  EXPECT_NEAR(p.normal().x, 1.0, 1e-12);
  // A copy of a point made from the list keeps the surface too.
  std::optional<SmurfPoint> copy;
  {
    const HitList moved = hits;
    copy = moved.surface()->point(moved, 0);
  }
  EXPECT_NEAR(copy->curvature().k2, 1.0 / 1.4, 1e-12);
}

TEST(Provenance, PointRefusesAnotherSurfacesHitList) {
  const auto a = PolySmurf::fromMesh(reference::icosphere(3).mesh, "small ball");
  const auto b = PolySmurf::fromMesh(reference::torus(24, 12).mesh, "ring");
  const Ray ray{Vec3(-5, 0.01, 0.02), Vec3(1, 0, 0)};
  const HitList fromA = a->hitList(ray);
  ASSERT_FALSE(fromA.empty());
  try {
    b->point(fromA, 0);
    FAIL() << "another mesh's hit list was accepted";
  } catch (const InvalidArgument& e) {
    EXPECT_TRUE(mentions(e, "'small ball'") && mentions(e, "'ring'")) << e.what();
  }
  EXPECT_THROW(AnaSmurf::sphere(Vec3(0.0), 1.0)->point(fromA, 0), InvalidArgument);
  EXPECT_THROW(a->point(HitList(), 0), InvalidArgument);  // out of range before provenance
  // step() refuses another surface's point, naming both.
  const auto p = a->point(fromA, 0);
  try {
    b->step(p, Vec3(0, 1, 0), 0.1);
    FAIL();
  } catch (const InvalidArgument& e) {
    EXPECT_TRUE(mentions(e, "'small ball'") && mentions(e, "'ring'")) << e.what();
  }
}

TEST(Provenance, SetTakesItsMembersListsAndPoints) {
  const auto ball = AnaSmurf::sphere(Vec3(0.0), 1.0);
  const auto set = SmurfSet::create({{ball, "ball"}, {AnaSmurf::sphere(Vec3(5, 0, 0), 1.0), "other"}});
  const Ray ray{Vec3(-3, 0, 0), Vec3(1, 0, 0)};
  const HitList own = ball->hitList(ray);
  const SmurfPoint p = set->point(own, 0);  // answered by the member
  EXPECT_EQ(&p.surface(), ball.get());
  EXPECT_EQ(set->memberOf(p), 0u);
  EXPECT_TRUE(set->step(p, Vec3(0, 1, 0), 0.1));
  EXPECT_TRUE(set->owns(*ball));
  EXPECT_FALSE(ball->owns(*set));
  // ...but not a stranger's.
  EXPECT_THROW(set->point(AnaSmurf::sphere(Vec3(0.0), 1.0)->hitList(ray), 0), InvalidArgument);
  // And a member does not take the set's list.
  EXPECT_THROW(ball->point(set->hitList(ray), 0), InvalidArgument);
}

// A surface of one's own that a user made on the stack instead of with std::make_shared.
class PlaneZ : public Smurf {
 public:
  Bounds bounds() const override { return Bounds{Vec3(-1.0), Vec3(1.0)}; }
  std::string describe() const override { return "test plane"; }

 protected:
  void intersectAll(const Ray& ray, std::vector<Hit>& out) const override {
    if (ray.direction.z == 0.0) return;
    const double t = -ray.origin.z / ray.direction.z;
    if (t > ray.tMin && t < ray.tMax) out.push_back(Hit{t});
  }
  void evaluate(const SmurfPoint& p, Quantities wanted) const override {
    if (wanted.contains(Quantity::Position)) setPosition(p, rayPoint(p));
    if (wanted.contains(Quantity::Normal)) setNormal(p, Vec3(0, 0, 1));
    if (wanted.contains(Quantity::Curvature)) setCurvature(p, Curvature{0.0, 0.0, Vec3(1, 0, 0), Vec3(0, 1, 0), true, true});
  }
  std::optional<SmurfPoint> stepAlong(const SmurfPoint&, const Vec3&, double, double) const override { return std::nullopt; }
};

TEST(Lifetime, SurfaceNotOwnedBySharedPtrIsRefused) {
  const PlaneZ onStack;
  const Ray ray{Vec3(0, 0, 1), Vec3(0, 0, -1)};
  try {
    onStack.firstHit(ray);
    FAIL();
  } catch (const InvalidArgument& e) {
    EXPECT_TRUE(mentions(e, "test plane") && mentions(e, "shared_ptr")) << e.what();
  }
  EXPECT_THROW(onStack.hitList(ray), InvalidArgument);
  // Made with make_shared, the same class works, pointAt included (the default search).
  const auto shared = std::make_shared<PlaneZ>();
  EXPECT_EQ(shared->hitList(ray).size(), 1u);
  const auto q = shared->pointAt(Vec3(0.3, 0.2, 1e-9));
  ASSERT_TRUE(q);
  EXPECT_EQ(q->position(), Vec3(0.3, 0.2, 0.0));
  EXPECT_FALSE(shared->pointAt(Vec3(0.3, 0.2, 0.01)));
}

// Data types that cannot be misused: grid calls exist only on sampled data (issue 15: sample()
// on an analytic field read past an empty grid).
template <class T>
concept HasGridSamples = requires(const T& v) { v.sample(0, 0, 0); v.grid(); v.samples(); };
static_assert(HasGridSamples<SampledScalVolData>);
static_assert(!HasGridSamples<AnalyticScalVolData> && !HasGridSamples<ScalVolData>);

TEST(DataTypes, OneInterfaceDefinedForBothKinds) {
  const auto analytic = AnalyticScalVolData::create([](const auto& p) { return 1.0 - (sqr(p.x) + sqr(p.y) + sqr(p.z)); },
                                                    Bounds{Vec3(-2.0), Vec3(2.0)}, "ball");
  Grid g;
  g.size = {9, 9, 9};
  g.spacing = Vec3(0.5);
  g.origin = Vec3(-2.0);
  const std::shared_ptr<const ScalVolData> sampled = analytic->sampledOn(g, "ball sampled");
  const std::shared_ptr<const ScalVolData> exact = analytic;
  for (const auto* f : {exact.get(), sampled.get()}) {
    // Half way between samples 0.5 apart the trilinear value is off by h^2 / 4 = 0.0625; its
    // gradient there is the exact one (a quadratic's central difference).
    EXPECT_NEAR(f->value(Vec3(0.25, 0.0, 0.0)), 0.9375, 0.063) << f->name();
    EXPECT_NEAR(f->evaluate(Vec3(0.25, 0.0, 0.0)).gradient.x, -0.5, 1e-12) << f->name();
    EXPECT_EQ(f->bounds().lo, Vec3(-2.0)) << f->name();
  }
  EXPECT_TRUE(sampled->asSampled() && !sampled->asAnalytic());
  EXPECT_TRUE(exact->asAnalytic() && !exact->asSampled());
  EXPECT_EQ(sampled->asSampled()->sample(4, 4, 4), 1.0f);
}

TEST(Quantities, FlagsCombineAndPrefetchFillsThem) {
  static_assert((Quantity::Normal | Quantity::Curvature).contains(Quantity::Curvature));
  static_assert(!(Quantity::Normal | Quantity::Curvature).contains(Quantity::Position));
  static_assert(Quantities().empty() && Quantities::all().contains(Quantity::Position));
  static_assert((Quantities::all().without(Quantity::Normal | Quantity::Position)) == Quantities(Quantity::Curvature));
  const auto p = AnaSmurf::torus(1.0, 0.4)->firstHit(Ray{Vec3(-3, 0, 0.1), Vec3(1, 0, 0)});
  ASSERT_TRUE(p);
  EXPECT_FALSE(p->has(Quantity::Normal));
  p->prefetch(Quantity::Normal | Quantity::Curvature);
  EXPECT_TRUE(p->has(Quantity::Position) && p->has(Quantity::Normal) && p->has(Quantity::Curvature));
  // SmurfPoint stays a small value: shared ownership did not make it larger than the 360
  // bytes of the raw-pointer version.
  EXPECT_LE(sizeof(SmurfPoint), 360u);
}

TEST(Undefined, DegenerateParameterisationHasNoNormalAndNoCurvature) {
  // x(u, v) = (u, 0, 0): every point is singular (xu x xv = 0).
  const auto line = AnaSmurf::parametric(
      [](const auto& u, const auto& v) {
        using T = std::decay_t<decltype(u)>;
        return Vec3T<T>{u, v * 0.0, v * 0.0};
      },
      ParamDomain{}, {}, "degenerate");
  const auto points = line->parameterGrid(4);
  ASSERT_FALSE(points.empty());
  for (const SmurfPoint& p : points) {
    EXPECT_FALSE(p.normalDefined());
    EXPECT_TRUE(std::isnan(p.normal().x));
    const Curvature k = p.curvature();
    EXPECT_FALSE(k.defined);
    EXPECT_TRUE(std::isnan(k.k1) && std::isnan(k.k2) && std::isnan(k.dir1.x));
    EXPECT_FALSE(line->step(p, Vec3(1, 0, 0), 0.1));  // no tangent plane, no surface curve
  }
}

TEST(Undefined, LevelSetWithoutGradientAndUmbilics) {
  const Vec3 H[3] = {Vec3(2, 0, 0), Vec3(0, 2, 0), Vec3(0, 0, 2)};
  const LevelSetGeometry none = levelSetGeometry(Vec3(0.0), H);
  EXPECT_FALSE(none.curvature.defined);
  EXPECT_TRUE(std::isnan(none.normal.x) && std::isnan(none.curvature.k1));
  EXPECT_TRUE(std::isnan(levelSetNormal(Vec3(0.0)).z));
  // The sphere is umbilic everywhere; the torus nowhere.
  const auto sphere = AnaSmurf::sphere(Vec3(0.0), 2.0)->firstHit(Ray{Vec3(-5, 0.3, 0.2), Vec3(1, 0, 0)});
  ASSERT_TRUE(sphere);
  EXPECT_TRUE(sphere->curvature().defined);
  EXPECT_TRUE(sphere->curvature().umbilic);
  const auto torus = AnaSmurf::torus(1.0, 0.4)->firstHit(Ray{Vec3(-3, 0.1, 0.2), Vec3(1, 0, 0)});
  ASSERT_TRUE(torus);
  EXPECT_FALSE(torus->curvature().umbilic);
  EXPECT_TRUE(curvatureFromShapeOperator(Vec3(1, 0, 0), Vec3(0, 1, 0), 0.0, 0.0, 0.0).umbilic);  // flat
}

TEST(PointAt, FindsThePointOfEachFamilyAndRefusesPointsOffIt) {
  const auto torus = AnaSmurf::torus(1.0, 0.4);
  const auto ptorus = AnaSmurf::parametricTorus(1.0, 0.4);
  const auto mesh = PolySmurf::fromMesh(reference::icosphere(4).mesh, "ball");
  const Vec3 onTorus(1.4 * std::cos(0.3), 1.4 * std::sin(0.3), 0.0);
  for (const Smurf* s : {static_cast<const Smurf*>(torus.get()), static_cast<const Smurf*>(ptorus.get())}) {
    const auto p = s->pointAt(onTorus + 1e-8 * glm::normalize(onTorus));  // just off it, along the normal
    ASSERT_TRUE(p) << s->describe();
    EXPECT_LT(glm::length(p->position() - onTorus), 1e-12) << s->describe();
    EXPECT_NEAR(glm::dot(p->normal(), glm::normalize(onTorus)), 1.0, 1e-12) << s->describe();
    EXPECT_NEAR(p->curvature().k1, 1.0 / 0.4, 1e-9) << s->describe();
    EXPECT_FALSE(s->pointAt(onTorus * 1.01)) << s->describe();
    EXPECT_TRUE(s->pointAt(onTorus * 1.01, 0.02)) << s->describe();
  }
  // A vertex of the mesh, as a user's own copy of the mesh would give it.
  const Vec3 v = mesh->mesh().positions[17];
  const auto q = mesh->pointAt(v);
  ASSERT_TRUE(q);
  EXPECT_LT(glm::length(q->position() - v), 1e-12);
  EXPECT_GT(glm::dot(q->normal(), v), 0.99);
  EXPECT_THROW(torus->pointAt(Vec3(std::nan(""), 0, 0)), InvalidArgument);
  EXPECT_THROW(torus->pointAt(onTorus, 0.0), InvalidArgument);
  EXPECT_THROW(torus->pointAt(onTorus, -1.0), InvalidArgument);
}

// A lease answers as the surface does; its points and lists keep the surface alive, and
// count their references on the lease, not on the surface's own control block.
TEST(Lifetime, LeasePointsKeepTheSurfaceAliveAndCountOnTheLease) {
  std::optional<SmurfPoint> kept;
  std::optional<SmurfPoint> stepped;
  {
    auto torus = AnaSmurf::torus(1.0, 0.4);
    const Ray ray{Vec3(-3, 0.05, 0.1), Vec3(1, 0, 0)};
    const SurfaceLease lease(*torus);
    EXPECT_EQ(torus.use_count(), 2);  // the caller's and the lease's
    std::vector<SmurfPoint> points;
    for (int i = 0; i < 10; ++i) points.push_back(*lease.firstHit(ray));
    const HitList list = lease.hitList(ray);
    const std::vector<Ray> rays(5, ray);
    std::vector<std::optional<SmurfPoint>> batch(rays.size());
    std::vector<HitList> lists(rays.size());
    lease.firstHits(rays, batch);
    lease.hitLists(rays, lists);
    EXPECT_EQ(torus.use_count(), 2);  // points and lists later, batches too: still only the lease
    EXPECT_EQ(batch[4]->hit().t, points[0].hit().t);
    EXPECT_EQ(lists[2].size(), list.size());
    EXPECT_EQ(points[0].hit().t, torus->firstHit(ray)->hit().t);
    EXPECT_EQ(list.size(), torus->hitList(ray).size());
    EXPECT_EQ(list.surface(), torus.get());
    EXPECT_EQ(&torus->point(list, 1).surface(), torus.get());
    kept = points[3];
    stepped = torus->step(points[4], Vec3(0, 0, 1), 0.1);  // a step shares its source's lease
    ASSERT_TRUE(stepped);
    EXPECT_EQ(torus.use_count(), 2);
  }
  // Surface, lease and list are gone; the points still hold it.
  EXPECT_NEAR(kept->normal().x, -1.0, 0.05);  // the ray meets the tube 0.1 off its equator
  EXPECT_NEAR(glm::length(stepped->normal()), 1.0, 1e-12);
  const PlaneZ onStack;
  EXPECT_THROW(SurfaceLease{onStack}, InvalidArgument);
}

// docs/conventions.md: every const query of a surface is safe from many threads at once,
// lazily built surface caches included (a mesh's vertex curvature on first use). Each thread
// gets the same answers, bit for bit, as one thread alone.
TEST(Threads, SharedSurfacesAnswerManyThreadsAsOne) {
  Grid g;
  g.size = {20, 20, 20};
  g.spacing = Vec3(0.12);
  g.origin = Vec3(-1.14);
  std::vector<float> samples(g.sampleCount());
  for (int k = 0; k < 20; ++k)
    for (int j = 0; j < 20; ++j)
      for (int i = 0; i < 20; ++i) samples[g.index(i, j, k)] = float(1.0 - glm::length(g.toWorld(Vec3(i, j, k))));
  const auto volume = std::make_shared<SampledScalVolData>(g, std::move(samples), "ball");
  std::vector<std::shared_ptr<const Smurf>> surfaces = {
      AnaSmurf::torus(1.0, 0.4), AnaSmurf::parametricTorus(1.0, 0.4),
      PolySmurf::fromMesh(reference::torus(40, 20, 1.0, 0.4).mesh, "torus mesh"),
      IsoSmurf::create(volume, 0.5)};
  surfaces.push_back(SmurfSet::create({{surfaces[0], "a"}, {surfaces[2], "b"}}));
  auto rays = [] {
    std::vector<Ray> r;
    for (int i = 0; i < 60; ++i) r.push_back(Ray{Vec3(-3, 0.02 * i - 0.6, 0.013 * i - 0.4), glm::normalize(Vec3(1, 0.01 * i, -0.005 * i))});
    return r;
  }();
  auto answers = [&](const Smurf& s) {
    std::vector<double> out;
    for (const Ray& ray : rays) {
      const HitList hits = s.hitList(ray);
      for (std::size_t i = 0; i < hits.size(); ++i) {
        const SmurfPoint p = s.point(hits, i);
        const Curvature k = p.curvature();
        out.insert(out.end(), {hits[i].t, p.normal().x, p.normal().y, k.k1, k.k2, k.dir1.x});
        if (const auto q = s.step(p, Vec3(0, 0, 1), 0.05)) out.push_back(q->position().z);
      }
    }
    return out;
  };
  // The threads start first, so the mesh's curvature is built under contention.
  std::vector<std::vector<std::vector<double>>> got(4);
  std::vector<std::thread> threads;
  for (int t = 0; t < 4; ++t) {
    threads.emplace_back([&, t] {
      for (const auto& s : surfaces) got[t].push_back(answers(*s));
    });
  }
  for (auto& th : threads) th.join();
  for (std::size_t s = 0; s < surfaces.size(); ++s) {
    const std::vector<double> alone = answers(*surfaces[s]);
    EXPECT_GT(alone.size(), 100u) << surfaces[s]->describe();
    for (int t = 0; t < 4; ++t) EXPECT_EQ(got[t][s], alone) << surfaces[s]->describe() << ", thread " << t;
  }
}

}  // namespace
}  // namespace smurf
