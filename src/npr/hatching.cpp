// Hatching placement (see hatching.h).

#include "hatching.h"

#include <algorithm>

namespace smurf::detail {

// Width factors that taper a polyline from `end` at both ends to 1 over the outer quarter of
// its length on each side (a pen put down and lifted).
std::vector<double> taperWidths(const std::vector<Vec3>& line, double end) {
  std::vector<double> arc(line.size(), 0.0);
  for (std::size_t i = 1; i < line.size(); ++i) arc[i] = arc[i - 1] + glm::length(line[i] - line[i - 1]);
  const double total = arc.empty() ? 0.0 : arc.back();
  std::vector<double> w(line.size(), 1.0);
  if (!(total > 0.0)) return w;
  for (std::size_t i = 0; i < line.size(); ++i) {
    const double fromEnd = std::min(arc[i], total - arc[i]) / (0.25 * total);
    w[i] = end + (1.0 - end) * std::min(1.0, fromEnd);
  }
  return w;
}

std::vector<std::pair<double, double>> jitteredPixels(int width, int height, double cell, detail::SplitMix64& rng) {
  std::vector<std::pair<double, double>> out;
  for (double y = 0.0; y < height; y += cell) {
    for (double x = 0.0; x < width; x += cell) {
      const double px = x + rng.uniform() * cell;
      out.emplace_back(px, y + rng.uniform() * cell);
    }
  }
  return out;
}

// The paper's stroke darkness: (1 - w) (1 - diffuse) + w (1 - facing); a two-sided
// surface is lit on whichever side faces the light.
double darkness(const Vec3& n, const Vec3& toEye, const LineArtOptions& o, double facing, bool twoSided) {
  const Vec3 l = o.tone.light == Vec3(0.0) ? toEye : glm::normalize(o.tone.light);
  const double nl = glm::dot(n, l);
  const double tone = twoSided ? std::fabs(nl) : std::max(0.0, nl);
  return (1.0 - o.tone.silhouetteWeight) * (1.0 - tone) + o.tone.silhouetteWeight * (1.0 - facing);
}

// One line from the two halves traced from its seed (backwards, forwards; both start there).
std::vector<Vec3> joinHalves(const std::vector<Vec3>& back, const std::vector<Vec3>& ahead) {
  std::vector<Vec3> line(back.rbegin(), back.rend());
  line.insert(line.end(), ahead.begin() + 1, ahead.end());
  return line;
}

// The drawn length of a stroke of `family` where the darkness is `dark`, the longest stroke
// being `longest` (0: none). The paper's rule: proportional to the darkness, cross strokes
// where it passes 1/2, short ones dropped. Tone matching draws full-length candidates
// wherever there is tone to match and lets matchTone cut them.
double drawnLength(LineFamily family, double dark, double longest, const LineArtOptions& o) {
  if (family == LineFamily::Min && (!o.hatching.crossHatching || dark < 0.5)) return 0.0;
  double length = family == LineFamily::Max ? longest * dark : longest * (dark - 0.5) * 2.0;
  const bool matching = o.tone.placement == HatchPlacement::ToneMatching;
  if (matching) length = dark > 0.0 ? longest : 0.0;
  if (!(length > 0.0) || (!matching && length < o.hatching.minFraction * longest)) return 0.0;
  return length;
}

}  // namespace smurf::detail
