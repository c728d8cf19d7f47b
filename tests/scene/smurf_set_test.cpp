#include <gtest/gtest.h>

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
  auto ball = std::make_shared<ScalVolData>(g, std::move(s), "ball");
  return std::make_shared<SmurfSet>(std::vector<SmurfSet::Member>{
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

TEST(SmurfSet, FirstHitAsksNoMemberMoreThanNeeded) {
  // Three spheres in a row along x, and one far off the ray.
  SmurfSet set({{AnaSmurf::sphere(Vec3(0, 0, 0), 1.0), "a"},
                {AnaSmurf::sphere(Vec3(5, 0, 0), 1.0), "b"},
                {AnaSmurf::sphere(Vec3(10, 0, 0), 1.0), "c"},
                {AnaSmurf::sphere(Vec3(0, 50, 0), 1.0), "off the ray"}});
  const Ray ray{Vec3(-5, 0.1, 0), Vec3(1, 0, 0)};
  const auto before = set.memberQueries();
  const auto p = set.firstHit(ray);
  ASSERT_TRUE(p);
  EXPECT_EQ(set.memberQueries() - before, 1u);  // the nearest sphere settles it
  EXPECT_EQ(set.id(set.memberOf(*p)), "a");
  // From inside b, a is behind: b answers, c is not asked.
  const auto q0 = set.memberQueries();
  const auto q = set.firstHit(Ray{Vec3(5, 0, 0), Vec3(1, 0, 0)});
  ASSERT_TRUE(q);
  EXPECT_EQ(set.id(set.memberOf(*q)), "b");
  EXPECT_EQ(set.memberQueries() - q0, 1u);
  // The full list asks every member whose bounds the ray meets, never the one off the ray.
  const auto h0 = set.memberQueries();
  EXPECT_EQ(set.hitList(ray).size(), 6u);
  EXPECT_EQ(set.memberQueries() - h0, 3u);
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
  EXPECT_THROW(SmurfSet({{nullptr, "x"}}), InvalidArgument);
  EXPECT_THROW(SmurfSet({{AnaSmurf::torus(1, 0.4), "x"}, {AnaSmurf::torus(1, 0.4), "x"}}), InvalidArgument);
  auto inner = std::make_shared<SmurfSet>(std::vector<SmurfSet::Member>{{AnaSmurf::torus(1, 0.4), "t"}});
  EXPECT_THROW(SmurfSet({{inner, "nested"}}), InvalidArgument);
  EXPECT_EQ(SmurfSet({}).hitList(Ray{}).size(), 0u);
}

TEST(Transparent, CompositingOfKnownLayers) {
  // Two planes facing the camera at z = 0 and z = -1; head-on rays see |n . d| = 1.
  auto front = AnaSmurf::implicit([](const auto& p) { return p.z + 0.0 * p.x; }, Bounds{Vec3(-2, -2, -0.5), Vec3(2, 2, 0.5)});
  auto back = AnaSmurf::implicit([](const auto& p) { return p.z + 1.0 + 0.0 * p.x; }, Bounds{Vec3(-2, -2, -1.5), Vec3(2, 2, -0.5)});
  SmurfSet set({{front, "front"}, {back, "back"}});
  const Camera cam(Vec3(0, 0, 10), Vec3(0.0), Vec3(0, 1, 0), 1.0, 3, 3);
  RenderOptions o;
  o.mode = RenderMode::Transparent;
  o.background = Vec3(0.0, 0.0, 1.0);
  o.materials = {Material{Vec3(1, 0, 0), 0.25}, Material{Vec3(0, 1, 0), 0.5}};
  const Image img = render(set, cam, o);
  // shade = 0.2 + 0.8 |n . d| = 1 for head-on rays (to float precision of the image).
  const Vec3 expect = 0.25 * Vec3(1, 0, 0) + 0.75 * 0.5 * Vec3(0, 1, 0) + 0.75 * 0.5 * Vec3(0, 0, 1);
  EXPECT_LT(glm::length(img.at(1, 1) - expect), 1e-5);
  // Opaque front layer hides everything behind it.
  o.materials[0].opacity = 1.0;
  EXPECT_LT(glm::length(render(set, cam, o).at(1, 1) - Vec3(1, 0, 0)), 1e-5);
  // Curvature-modulated opacity: a plane has no curvature, so it vanishes.
  o.materials[0].modulation = OpacityModulation::MaxAbsCurvature;
  const Vec3 only = 0.5 * Vec3(0, 1, 0) + 0.5 * Vec3(0, 0, 1);
  EXPECT_LT(glm::length(render(set, cam, o).at(1, 1) - only), 1e-5);
  o.materials[0].opacity = 2.0;
  EXPECT_THROW(render(set, cam, o), InvalidArgument);
}

}  // namespace
}  // namespace smurf
