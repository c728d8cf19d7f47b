#include "smurf/core/smurf_set.h"

#include <algorithm>
#include <limits>
#include <set>

#include "smurf/core/error.h"

namespace smurf {

std::shared_ptr<SmurfSet> SmurfSet::create(std::vector<Member> members) {
  return std::make_shared<SmurfSet>(Key{}, std::move(members));
}

SmurfSet::SmurfSet(Key, std::vector<Member> members) : members_(std::move(members)) {
  std::set<std::string> ids;
  for (std::size_t i = 0; i < members_.size(); ++i) {
    if (!members_[i].surface) {
      throw InvalidArgument("SmurfSet: member " + std::to_string(i) + " ('" + members_[i].id +
                            "') is null");
    }
    if (dynamic_cast<const SmurfSet*>(members_[i].surface.get())) {
      throw InvalidArgument("SmurfSet: member '" + members_[i].id +
                            "' is itself a SmurfSet; sets do not nest (a hit names one member), "
                            "add its members instead");
    }
    if (!ids.insert(members_[i].id).second) {
      throw InvalidArgument("SmurfSet: the id '" + members_[i].id + "' is used twice");
    }
    memberBounds_.push_back(members_[i].surface->bounds());
    bounds_ = bounds_.merged(memberBounds_.back());
  }
}

std::size_t SmurfSet::memberOf(const SmurfPoint& p) const {
  if (&p.surface() == this) return p.hit().member;
  for (std::size_t i = 0; i < members_.size(); ++i) {
    if (members_[i].surface.get() == &p.surface()) return i;
  }
  throw InvalidArgument("SmurfSet::memberOf: the point belongs to no member of this set");
}

bool SmurfSet::owns(const Smurf& surface) const {
  if (&surface == this) return true;
  return std::any_of(members_.begin(), members_.end(),
                     [&](const Member& m) { return m.surface.get() == &surface; });
}

void SmurfSet::intersectAll(const Ray& ray, std::vector<Hit>& out) const {
  // Each member's hits, sorted, then a k-way merge by (t, member) through a heap of the
  // lists' heads (members whose bounds the ray misses are not asked at all).
  std::vector<std::vector<Hit>> lists;
  for (std::size_t i = 0; i < members_.size(); ++i) {
    if (!memberBounds_[i].clip(ray)) continue;  // the ray misses this member entirely
    std::vector<Hit> hits;
    intersectAllOn(*members_[i].surface, ray, hits);
    for (Hit& h : hits) h.member = std::uint32_t(i);
    std::sort(hits.begin(), hits.end(), [](const Hit& a, const Hit& b) { return a.t < b.t; });
    if (!hits.empty()) lists.push_back(std::move(hits));
  }
  using Head = std::pair<std::size_t, std::size_t>;  // (list, position)
  auto later = [&](const Head& a, const Head& b) {
    const Hit &x = lists[a.first][a.second], &y = lists[b.first][b.second];
    return x.t > y.t || (x.t == y.t && x.member > y.member);
  };
  std::vector<Head> heap;
  for (std::size_t l = 0; l < lists.size(); ++l) heap.emplace_back(l, 0);
  std::make_heap(heap.begin(), heap.end(), later);
  while (!heap.empty()) {
    std::pop_heap(heap.begin(), heap.end(), later);
    Head& h = heap.back();
    out.push_back(lists[h.first][h.second]);
    if (++h.second < lists[h.first].size()) {
      std::push_heap(heap.begin(), heap.end(), later);
    } else {
      heap.pop_back();
    }
  }
}

std::optional<Hit> SmurfSet::intersectFirst(const Ray& ray) const {
  // Members in the order the ray enters their bounds; none entered after the best hit so
  // far can hold a nearer one.
  std::vector<std::pair<double, std::size_t>> order;
  for (std::size_t i = 0; i < members_.size(); ++i) {
    if (const auto r = memberBounds_[i].clip(ray)) order.emplace_back(r->first, i);
  }
  std::sort(order.begin(), order.end());
  std::optional<Hit> best;
  for (const auto& [entry, i] : order) {
    if (best && entry > best->t) break;
    if (auto h = intersectFirstOn(*members_[i].surface, ray)) {
      h->member = std::uint32_t(i);
      if (!best || h->t < best->t || (h->t == best->t && h->member < best->member)) best = h;
    }
  }
  return best;
}

void SmurfSet::evaluate(const SmurfPoint& p, Quantities wanted) const {
  evaluateOn(*members_.at(p.hit().member).surface, p, wanted);
}

std::optional<SmurfPoint> SmurfSet::stepAlong(const SmurfPoint& from, const Vec3& tangent, double distance,
                                              double tolerance) const {
  const std::size_t m = memberOf(from);
  auto q = stepAlongOn(*members_[m].surface, from, tangent, distance, tolerance);
  if (!q) return std::nullopt;
  if (&from.surface() != this) return q;  // a member's own point stays the member's
  Hit h = q->hit();
  h.member = std::uint32_t(m);
  return makePoint(from, q->position(), h);
}

CurvatureField SmurfSet::scaledCurvature(double scale) const {
  std::vector<CurvatureField> fields;
  bool any = false;
  for (const Member& m : members_) {
    fields.push_back(m.surface->curvatureAtScale(scale));
    any = any || bool(fields.back());
  }
  if (!any) return {};
  return [set = std::static_pointer_cast<const SmurfSet>(self()), fields = std::move(fields)](const SmurfPoint& p) {
    const CurvatureField& field = fields[set->memberOf(p)];
    return field ? field(p) : p.curvature();
  };
}

}  // namespace smurf
