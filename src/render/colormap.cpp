#include "smurf/render/colormap.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>

namespace smurf {
namespace {

// Moreland (2009), "Diverging Color Maps for Scientific Visualization": the cool-warm map
// sampled at nine points (8-bit sRGB), linearly interpolated in between.
constexpr std::array<std::array<double, 3>, 9> kCoolWarm = {{{59, 76, 192},
                                                             {98, 130, 234},
                                                             {141, 176, 254},
                                                             {184, 208, 249},
                                                             {221, 221, 221},
                                                             {245, 196, 173},
                                                             {244, 154, 123},
                                                             {222, 96, 77},
                                                             {180, 4, 38}}};

struct Glyph {
  char c;
  std::array<const char*, 7> rows;
};

// A 5x7 pixel font with just the characters legends need.
constexpr Glyph kFont[] = {
    {'0', {" ### ", "#   #", "#  ##", "# # #", "##  #", "#   #", " ### "}},
    {'1', {"  #  ", " ##  ", "  #  ", "  #  ", "  #  ", "  #  ", " ### "}},
    {'2', {" ### ", "#   #", "    #", "   # ", "  #  ", " #   ", "#####"}},
    {'3', {"#####", "   # ", "  #  ", "   # ", "    #", "#   #", " ### "}},
    {'4', {"   # ", "  ## ", " # # ", "#  # ", "#####", "   # ", "   # "}},
    {'5', {"#####", "#    ", "#### ", "    #", "    #", "#   #", " ### "}},
    {'6', {"  ## ", " #   ", "#    ", "#### ", "#   #", "#   #", " ### "}},
    {'7', {"#####", "    #", "   # ", "  #  ", " #   ", " #   ", " #   "}},
    {'8', {" ### ", "#   #", "#   #", " ### ", "#   #", "#   #", " ### "}},
    {'9', {" ### ", "#   #", "#   #", " ####", "    #", "   # ", " ##  "}},
    {'.', {"     ", "     ", "     ", "     ", "     ", " ##  ", " ##  "}},
    {'-', {"     ", "     ", "     ", "#####", "     ", "     ", "     "}},
    {'+', {"     ", "  #  ", "  #  ", "#####", "  #  ", "  #  ", "     "}},
    {'a', {"     ", "     ", " ### ", "    #", " ####", "#   #", " ####"}},
    {'c', {"     ", "     ", " ### ", "#    ", "#    ", "#   #", " ### "}},
    {'e', {"     ", "     ", " ### ", "#   #", "#####", "#    ", " ### "}},
    {'g', {"     ", " ####", "#   #", "#   #", " ####", "    #", " ### "}},
    {'i', {"  #  ", "     ", " ##  ", "  #  ", "  #  ", "  #  ", " ### "}},
    {'k', {"#    ", "#    ", "#  # ", "# #  ", "##   ", "# #  ", "#  # "}},
    {'m', {"     ", "     ", "## # ", "# # #", "# # #", "#   #", "#   #"}},
    {'n', {"     ", "     ", "# ## ", "##  #", "#   #", "#   #", "#   #"}},
    {'r', {"     ", "     ", "# ## ", "##  #", "#    ", "#    ", "#    "}},
    {'s', {"     ", "     ", " ####", "#    ", " ### ", "    #", "#### "}},
    {'t', {"  #  ", "  #  ", "#####", "  #  ", "  #  ", "  #  ", "   ##"}},
    {'u', {"     ", "     ", "#   #", "#   #", "#   #", "#  ##", " ## #"}},
    {'v', {"     ", "     ", "#   #", "#   #", "#   #", " # # ", "  #  "}},
    {'b', {"#    ", "#    ", "# ## ", "##  #", "#   #", "#   #", "#### "}},
    {'d', {"    #", "    #", " ## #", "#  ##", "#   #", "#   #", " ####"}},
    {'f', {"  ## ", " #  #", " #   ", "###  ", " #   ", " #   ", " #   "}},
    {'h', {"#    ", "#    ", "# ## ", "##  #", "#   #", "#   #", "#   #"}},
    {'l', {" ##  ", "  #  ", "  #  ", "  #  ", "  #  ", "  #  ", " ### "}},
    {'o', {"     ", "     ", " ### ", "#   #", "#   #", "#   #", " ### "}},
    {'p', {"     ", "     ", "#### ", "#   #", "#### ", "#    ", "#    "}},
    {'w', {"     ", "     ", "#   #", "#   #", "# # #", "# # #", " # # "}},
    {'x', {"     ", "     ", "#   #", " # # ", "  #  ", " # # ", "#   #"}},
    {'y', {"     ", "     ", "#   #", "#   #", " ####", "    #", " ### "}},
    {'(', {"   # ", "  #  ", " #   ", " #   ", " #   ", "  #  ", "   # "}},
    {')', {" #   ", "  #  ", "   # ", "   # ", "   # ", "  #  ", " #   "}},
    {':', {"     ", " ##  ", " ##  ", "     ", " ##  ", " ##  ", "     "}},
};

const Glyph* glyph(char c) {
  for (const Glyph& g : kFont) {
    if (g.c == c) return &g;
  }
  return nullptr;
}

void fillRect(Image& image, int x0, int y0, int x1, int y1, const Vec3& color) {
  for (int y = std::max(0, y0); y < std::min(image.height(), y1); ++y) {
    for (int x = std::max(0, x0); x < std::min(image.width(), x1); ++x) image.set(x, y, color);
  }
}

std::string label(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3g", v);
  return buf;
}

}  // namespace

Vec3 divergingColor(double s) {
  if (std::isnan(s)) return Vec3(0.5);
  const double u = (std::clamp(s, -1.0, 1.0) + 1.0) * 0.5 * (kCoolWarm.size() - 1);
  const int i = std::min(int(u), int(kCoolWarm.size()) - 2);
  const double f = u - i;
  Vec3 c;
  for (int k = 0; k < 3; ++k) c[k] = ((1.0 - f) * kCoolWarm[i][k] + f * kCoolWarm[i + 1][k]) / 255.0;
  return c;
}

Vec3 sequentialColor(double s) {
  // Five stops along a blue - teal - green - yellow ramp of rising lightness (after the
  // perceptual scales of matplotlib's default, approximated here by hand).
  static constexpr double kStops[5][3] = {
      {0.27, 0.00, 0.33}, {0.23, 0.32, 0.55}, {0.13, 0.57, 0.55}, {0.37, 0.79, 0.38}, {0.99, 0.91, 0.14}};
  if (std::isnan(s)) return Vec3(0.5);
  const double u = std::clamp(s, 0.0, 1.0) * 4.0;
  const int i = std::min(int(u), 3);
  const double f = u - i;
  return Vec3((1 - f) * kStops[i][0] + f * kStops[i + 1][0], (1 - f) * kStops[i][1] + f * kStops[i + 1][1],
              (1 - f) * kStops[i][2] + f * kStops[i + 1][2]);
}

void drawText(Image& image, int x, int y, const std::string& text, const Vec3& color, int scale) {
  for (char ch : text) {
    if (const Glyph* g = glyph(ch)) {
      for (int r = 0; r < 7; ++r) {
        for (int c = 0; c < 5; ++c) {
          if (g->rows[r][c] == '#') {
            fillRect(image, x + c * scale, y + r * scale, x + (c + 1) * scale, y + (r + 1) * scale,
                     color);
          }
        }
      }
    }
    x += 6 * scale;
  }
}

void drawDivergingLegend(Image& image, double limit, const std::string& title) {
  const int scale = image.width() >= 400 ? 2 : 1;
  const int textH = 7 * scale, margin = 4 * scale;
  const int barH = 6 * scale;
  const int x0 = image.width() / 8, x1 = image.width() - image.width() / 8;
  const int yText = image.height() - margin - textH;
  const int yBar = yText - margin - barH;
  if (yBar < 0 || x1 - x0 < 10) return;  // too small an image for a legend
  fillRect(image, 0, yBar - margin - textH - margin, image.width(), image.height(), Vec3(1.0));
  for (int x = x0; x < x1; ++x) {
    const double s = 2.0 * (x - x0) / double(x1 - x0 - 1) - 1.0;
    fillRect(image, x, yBar, x + 1, yBar + barH, divergingColor(s));
  }
  const Vec3 ink(0.0);
  const auto width = [scale](const std::string& t) { return int(t.size()) * 6 * scale; };
  const std::string lo = label(-limit);
  std::string hi = "+";
  hi += label(limit);
  drawText(image, x0 - width(lo) / 2, yText, lo, ink, scale);
  drawText(image, (x0 + x1) / 2 - width("0") / 2, yText, "0", ink, scale);
  drawText(image, x1 - width(hi) / 2, yText, hi, ink, scale);
  drawText(image, (image.width() - width(title)) / 2, yBar - margin - textH, title, ink, scale);
}

}  // namespace smurf
