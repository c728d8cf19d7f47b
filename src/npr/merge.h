#pragma once
// Joining stroke fragments that continue one another (internal): outlines come out of
// visibility cuts and contour chaining in pieces whose ends nearly meet.

#include <vector>

#include "smurf/npr/line_art.h"

namespace smurf::detail {

// Joins strokes of the same kind whose ends lie within `gap` pixels of each other and whose
// directions there (over the last `gap` * 2 pixels) continue one another, turning by less
// than `maxTurnDegrees`: nearest pairs first, each end joined once, a chain that comes back to
// its start closed. The merged stroke's points, world points and widths follow the chain
// (pieces reversed where needed). Strokes are otherwise kept in their order.
// The turn outlines are joined across (OutlineOptions::joinGap).
constexpr double kJoinTurn = 60.0;

void mergeFragments(std::vector<Stroke>& strokes, double gap, double maxTurnDegrees);

// Every path's outlines end here: pieces joined (mergeFragments with o.joinGap and kJoinTurn),
// then left out are the kinds `o` does not ask for (silhouettes, boundaries), outlines shorter
// than o.minLength and loops (ends within o.joinGap of each other) shorter than
// o.minLoopLength.
void finishOutlines(std::vector<Stroke>& strokes, const OutlineOptions& o);

// Along one chain of outline points the kind can flicker (where the nearer side faces the view
// at about OutlineOptions::grazing): one outline would be cut into dashes, and the dashes
// shorter than minLength dropped. A run of one kind shorter than `minRun` pixels (its length
// counted from the previous run's last point) takes the kind of its longer neighbour, the
// shortest run first, until every run is at least that long or the chain is one run.
void smoothKinds(const std::vector<std::pair<double, double>>& points, std::vector<StrokeKind>& kinds, double minRun);

}  // namespace smurf::detail
