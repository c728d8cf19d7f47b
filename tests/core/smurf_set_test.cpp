#include <gtest/gtest.h>

#include <atomic>
#include <random>

#include "smurf/smurf.h"

namespace smurf {
namespace {

// Surfaces of four kinds, overlapping: the set must behave as their union.
std::shared_ptr<SmurfSet> mixedSet() {
  Grid g;
  g.size = {24, 24, 24};
  g.spacing = Vec3(0.1);
  g.origin = Vec3(-1.2, -1.2, -1.2);
  std::vector<float> s(g.sampleCount());
  for (int k = 0; k < 24; ++k)
    for (int j = 0; j < 24; ++j)
      for (int i = 0; i < 24; ++i) s[g.index(i, j, k)] = float(0.8 - glm::length(g.toWorld(Vec3(i, j, k))));
  auto ball = std::make_shared<SampledScalVolData>(g, std::move(s), "ball");
  return SmurfSet::create(std::vector<SmurfSet::Member>{
      {AnaSmurf::torus(1.0, 0.4), "torus"},
      {AnaSmurf::sphere(Vec3(0.5, 0.2, 0.1), 0.7), "sphere"},
      {AnaSmurf::parametricTorus(1.2, 0.2), "thin torus"},
      {IsoSmurf::create(ball, 0.0), "iso ball"}});
}

TEST(SmurfSet, MergedHitListIsTheSortedUnionOfTheMembers) {
  auto set = mixedSet();
  std::mt19937 rng(1);
  std::normal_distribution<double> N;
  int total = 0;
  for (int i = 0; i < 2000; ++i) {
    const Vec3 o = 3.0 * glm::normalize(Vec3(N(rng), N(rng), N(rng)));
    const Ray ray{o, glm::normalize(0.7 * Vec3(N(rng), N(rng), N(rng)) - o)};
    std::vector<std::pair<double, std::uint32_t>> expect;
    for (std::size_t m = 0; m < set->size(); ++m) {
      for (const Hit& h : set->member(m).hitList(ray)) expect.emplace_back(h.t, std::uint32_t(m));
    }
    std::sort(expect.begin(), expect.end());
    const HitList hits = set->hitList(ray);
    ASSERT_EQ(hits.size(), expect.size());
    for (std::size_t k = 0; k < hits.size(); ++k) {
      EXPECT_EQ(hits[k].t, expect[k].first);
      EXPECT_EQ(hits[k].member, expect[k].second);
      // The point, normal and curvature are the member's own.
      const SmurfPoint p = set->point(hits, k);
      const HitList own = set->member(hits[k].member).hitList(ray);
      const auto it = std::find_if(own.begin(), own.end(), [&](const Hit& h) { return h.t == hits[k].t; });
      ASSERT_NE(it, own.end());
      const SmurfPoint q = set->member(hits[k].member).point(own, std::size_t(it - own.begin()));
      EXPECT_EQ(p.position(), q.position());
      EXPECT_EQ(p.normal(), q.normal());
      EXPECT_EQ(p.curvature().k1, q.curvature().k1);
      EXPECT_EQ(set->memberOf(p), hits[k].member);
    }
    total += int(hits.size());
    const auto first = set->firstHit(ray);
    ASSERT_EQ(first.has_value(), !hits.empty());
    if (first) {
      EXPECT_EQ(first->hit().t, hits[0].t);
      EXPECT_EQ(first->hit().member, hits[0].member);
    }
  }
  EXPECT_GT(total, 2000);
}

// A member that counts the ray casts asked of it (the set itself keeps no counters).
class CountingSmurf : public Smurf {
 public:
  CountingSmurf(Key, std::shared_ptr<const Smurf> inner) : inner_(std::move(inner)) {}
  static std::shared_ptr<CountingSmurf> wrap(std::shared_ptr<const Smurf> inner) {
    return std::make_shared<CountingSmurf>(Key{}, std::move(inner));
  }
  Bounds bounds() const override { return inner_->bounds(); }
  mutable std::atomic<int> queries{0};

 protected:
  void intersectAll(const Ray& ray, std::vector<Hit>& out) const override {
    ++queries;
    intersectAllOn(*inner_, ray, out);
  }
  std::optional<Hit> intersectFirst(const Ray& ray) const override {
    ++queries;
    return intersectFirstOn(*inner_, ray);
  }
  void evaluate(const SmurfPoint& p, Quantities wanted) const override { evaluateOn(*inner_, p, wanted); }
  std::optional<SmurfPoint> stepAlong(const SmurfPoint&, const Vec3&, double, double) const override { return std::nullopt; }

 private:
  std::shared_ptr<const Smurf> inner_;
};

TEST(SmurfSet, FirstHitAsksNoMemberMoreThanNeeded) {
  // Three spheres in a row along x, and one far off the ray.
  std::vector<std::shared_ptr<CountingSmurf>> m;
  for (const Vec3 c : {Vec3(0, 0, 0), Vec3(5, 0, 0), Vec3(10, 0, 0), Vec3(0, 50, 0)}) {
    m.push_back(CountingSmurf::wrap(AnaSmurf::sphere(c, 1.0)));
  }
  auto set = SmurfSet::create({{m[0], "a"}, {m[1], "b"}, {m[2], "c"}, {m[3], "off the ray"}});
  auto asked = [&] {
    std::vector<int> n;
    for (auto& s : m) n.push_back(s->queries.exchange(0));
    return n;
  };
  const Ray ray{Vec3(-5, 0.1, 0), Vec3(1, 0, 0)};
  const auto p = set->firstHit(ray);
  ASSERT_TRUE(p);
  EXPECT_EQ(asked(), (std::vector<int>{1, 0, 0, 0}));  // the nearest sphere settles it
  EXPECT_EQ(set->id(set->memberOf(*p)), "a");
  EXPECT_NEAR(p->normal().x, -1.0, 0.01);  // evaluated by the member through the wrapper
  // From inside b, a is behind: b answers, c is not asked.
  const auto q = set->firstHit(Ray{Vec3(5, 0, 0), Vec3(1, 0, 0)});
  ASSERT_TRUE(q);
  EXPECT_EQ(set->id(set->memberOf(*q)), "b");
  EXPECT_EQ(asked(), (std::vector<int>{0, 1, 0, 0}));
  // The full list asks every member whose bounds the ray meets, never the one off the ray.
  EXPECT_EQ(set->hitList(ray).size(), 6u);
  EXPECT_EQ(asked(), (std::vector<int>{1, 1, 1, 0}));
}

TEST(SmurfSet, StepWorksThroughTheSet) {
  auto set = mixedSet();
  const auto p = set->firstHit(Ray{Vec3(0.5, 0.2, 3.0), Vec3(0, 0, -1)});
  ASSERT_TRUE(p);
  EXPECT_EQ(set->id(set->memberOf(*p)), "sphere");
  const auto q = set->step(*p, Vec3(1, 0, 0), 0.3);
  ASSERT_TRUE(q);
  EXPECT_EQ(set->memberOf(*q), set->memberOf(*p));
  EXPECT_NEAR(glm::length(q->position() - Vec3(0.5, 0.2, 0.1)), 0.7, 1e-10);
  EXPECT_NEAR(glm::length(q->normal()), 1.0, 1e-12);
}

TEST(SmurfSet, BadMembers) {
  EXPECT_THROW(SmurfSet::create({{nullptr, "x"}}), InvalidArgument);
  EXPECT_THROW(SmurfSet::create({{AnaSmurf::torus(1, 0.4), "x"}, {AnaSmurf::torus(1, 0.4), "x"}}), InvalidArgument);
  auto inner = SmurfSet::create({{AnaSmurf::torus(1, 0.4), "t"}});
  EXPECT_THROW(SmurfSet::create({{inner, "nested"}}), InvalidArgument);
  EXPECT_EQ(SmurfSet::create({})->hitList(Ray{}).size(), 0u);
  EXPECT_FALSE(SmurfSet::create({})->pointAt(Vec3(0.0)));  // no surface: nothing near, no error
}

}  // namespace
}  // namespace smurf
