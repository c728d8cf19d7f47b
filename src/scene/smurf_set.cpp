#include "smurf/scene/smurf_set.h"

#include <algorithm>
#include <limits>
#include <set>

#include "smurf/core/error.h"

namespace smurf {

SmurfSet::SmurfSet(std::vector<Member> members) : members_(std::move(members)) {
  std::set<std::string> ids;
  for (std::size_t i = 0; i < members_.size(); ++i) {
    if (!members_[i].surface) {
      throw InvalidArgument("SmurfSet: member " + std::to_string(i) + " ('" + members_[i].id +
                            "') is null");
    }
    if (dynamic_cast<const SmurfSet*>(members_[i].surface.get())) {
      throw InvalidArgument("SmurfSet: member '" + members_[i].id +
                            "' is itself a SmurfSet; nested sets are not supported, add its "
                            "members instead");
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
  std::vector<Hit> hits;  // Smurf::hitList sorts the merged list (by t, then member)
  for (std::size_t i = 0; i < members_.size(); ++i) {
    if (!memberBounds_[i].clip(ray)) continue;  // the ray misses this member entirely
    ++queries_;
    hits.clear();
    intersectAllOn(*members_[i].surface, ray, hits);
    for (Hit h : hits) {
      h.member = std::uint32_t(i);
      out.push_back(h);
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
    ++queries_;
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

std::optional<SmurfPoint> SmurfSet::stepAlong(const SmurfPoint& from, const Vec3& tangent,
                                              double distance) const {
  const std::size_t m = memberOf(from);
  auto q = stepAlongOn(*members_[m].surface, from, tangent, distance);
  if (!q) return std::nullopt;
  if (&from.surface() != this) return q;  // a member's own point stays the member's
  Hit h = q->hit();
  h.member = std::uint32_t(m);
  return SmurfPoint(*this, q->position(), h);
}

}  // namespace smurf
