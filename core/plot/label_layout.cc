#include "core/plot/label_layout.h"

#include <algorithm>
#include <cmath>

namespace balance::plot {

bool Box::Overlaps(const Box& o, double gap) const {
  return x < o.x + o.width + gap && o.x < x + width + gap && y < o.y + o.height + gap && o.y < y + height + gap;
}

bool Box::Inside(const Box& outer) const {
  return x >= outer.x && y >= outer.y && x + width <= outer.x + outer.width && y + height <= outer.y + outer.height;
}

namespace {

bool Free(const Box& b, const std::vector<Box>& taken, const Box& area, double gap) {
  if (!b.Inside(area)) return false;
  return std::none_of(taken.begin(), taken.end(), [&](const Box& t) { return b.Overlaps(t, gap); });
}

// The box of a label offset by `r` px from the anchor in direction k (0 = NE,
// then counter-clockwise), its near corner or edge centre facing the anchor.
Box Candidate(const LabelRequest& l, double r, int k) {
  static constexpr double kDx[] = {1, 0, -1, -1, -1, 0, 1, 1};
  static constexpr double kDy[] = {-1, -1, -1, 0, 1, 1, 1, 0};
  const double dx = kDx[k], dy = kDy[k];
  Box b{0, 0, l.width, l.height};
  b.x = dx > 0 ? l.anchor_x + r : dx < 0 ? l.anchor_x - r - l.width : l.anchor_x - l.width / 2;
  b.y = dy > 0 ? l.anchor_y + r : dy < 0 ? l.anchor_y - r - l.height : l.anchor_y - l.height / 2;
  return b;
}

}  // namespace

std::vector<Box> PlaceLabels(const std::vector<LabelRequest>& labels, const std::vector<Box>& obstacles,
                             const Box& area, double gap) {
  std::vector<Box> taken = obstacles, placed;
  for (const LabelRequest& l : labels) {
    bool found = false;
    Box best = Candidate(l, 5.0, 0);
    for (double r : {5.0, 10.0, 16.0, 24.0, 34.0, 46.0, 60.0}) {
      for (int k = 0; k < 8 && !found; ++k) {
        const Box b = Candidate(l, r, k);
        if (Free(b, taken, area, gap)) best = b, found = true;
      }
      if (found) break;
    }
    // Crowded: the free spot nearest the anchor on a 4 px raster of the area.
    double nearest = INFINITY;
    for (double y = area.y; !found && y + l.height <= area.y + area.height; y += 4.0) {
      for (double x = area.x; x + l.width <= area.x + area.width; x += 4.0) {
        const Box b{x, y, l.width, l.height};
        const double dist = std::hypot(x + l.width / 2 - l.anchor_x, y + l.height / 2 - l.anchor_y);
        if (dist < nearest && Free(b, taken, area, gap)) best = b, nearest = dist;
      }
    }
    taken.push_back(best);
    placed.push_back(best);
  }
  return placed;
}

}  // namespace balance::plot
