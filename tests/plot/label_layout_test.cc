// Label placement: for crowded anchors (many labels within a few px) every
// box lies inside the area, apart from every other box and every obstacle,
// checked pairwise by brute force.
#include <gtest/gtest.h>

#include <random>

#include "core/plot/label_layout.h"

namespace balance::plot {
namespace {

TEST(PlaceLabelsTest, CrowdedLabelsNeverOverlapEachOtherOrTheMarks) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> jitter(-6, 6);
  const Box area{40, 30, 500, 300};
  for (int trial = 0; trial < 50; ++trial) {
    std::vector<LabelRequest> labels;
    std::vector<Box> marks;
    for (int i = 0; i < 12; ++i) {
      const double x = 290 + jitter(rng), y = 180 + jitter(rng);
      labels.push_back({x, y, 30.0 + 4 * i, 16.5});
      marks.push_back({x - 6, y - 6, 12, 12});
    }
    const std::vector<Box> boxes = PlaceLabels(labels, marks, area, 2.0);
    ASSERT_EQ(boxes.size(), labels.size());
    for (size_t i = 0; i < boxes.size(); ++i) {
      EXPECT_TRUE(boxes[i].Inside(area)) << i;
      for (const Box& m : marks) EXPECT_FALSE(boxes[i].Overlaps(m)) << i;
      for (size_t j = 0; j < i; ++j) EXPECT_FALSE(boxes[i].Overlaps(boxes[j])) << i << " " << j;
    }
  }
}

TEST(PlaceLabelsTest, AFreeLabelSitsNextToItsAnchor) {
  const std::vector<Box> boxes = PlaceLabels({{100, 100, 40, 16}}, {}, {0, 0, 400, 300});
  ASSERT_EQ(boxes.size(), 1u);
  // First candidate: north-east, 5 px off the anchor.
  EXPECT_DOUBLE_EQ(boxes[0].x, 105);
  EXPECT_DOUBLE_EQ(boxes[0].y, 100 - 5 - 16);
}

TEST(BoxTest, OverlapIsInteriorOrWithinTheGap) {
  const Box a{0, 0, 10, 10};
  EXPECT_TRUE(a.Overlaps({5, 5, 10, 10}));
  EXPECT_FALSE(a.Overlaps({10, 0, 5, 5}));       // touching edges only
  EXPECT_TRUE(a.Overlaps({11, 0, 5, 5}, 2.0));   // closer than the gap
  EXPECT_FALSE(a.Overlaps({13, 0, 5, 5}, 2.0));
}

}  // namespace
}  // namespace balance::plot
