// Collision-free placement of point labels: each label goes to the nearest
// free spot around its anchor (8 directions at growing distances, then a
// scan of the whole area), so no two labels overlap and none covers a mark.
#pragma once

#include <vector>

namespace balance::plot {

/// An axis-aligned box in px (y down, as in SVG).
struct Box {
  double x = 0, y = 0, width = 0, height = 0;
  /// True when the boxes share interior area, or come closer than `gap`.
  bool Overlaps(const Box& other, double gap = 0.0) const;
  bool Inside(const Box& outer) const;
};

/// A label of `width` x `height` px to place near (anchor_x, anchor_y).
struct LabelRequest {
  double anchor_x = 0, anchor_y = 0, width = 0, height = 0;
};

/// One box per request, in request order: inside `area`, apart by at least
/// `gap` px from each other and from every obstacle (the marks). When the
/// area cannot hold a label anywhere, that label overlaps (area too small).
std::vector<Box> PlaceLabels(const std::vector<LabelRequest>& labels, const std::vector<Box>& obstacles,
                             const Box& area, double gap = 2.0);

}  // namespace balance::plot
