#include "mpcde/analysis/path_deviation.hpp"

#include <gtest/gtest.h>

#include <random>

namespace mpcde::analysis {
namespace {

TEST(PathDeviation, DistancesToAPolylineMatchADenseSampling) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-5, 5);
  std::vector<Eigen::Vector3d> reference, path;
  for (int i = 0; i < 6; ++i) reference.emplace_back(u(rng), u(rng), u(rng));
  for (int i = 0; i < 50; ++i) path.emplace_back(u(rng), u(rng), u(rng));
  const std::vector<double> d = distances_to_polyline(reference, path);
  ASSERT_EQ(d.size(), path.size());
  for (std::size_t k = 0; k < path.size(); ++k) {
    // The oracle: the nearest of 20,000 points along each segment.
    double best = 1e9;
    for (std::size_t i = 1; i < reference.size(); ++i) {
      for (int j = 0; j <= 20000; ++j) {
        const Eigen::Vector3d q = reference[i - 1] + (reference[i] - reference[i - 1]) * (j / 20000.0);
        best = std::min(best, (q - path[k]).norm());
      }
    }
    EXPECT_NEAR(d[k], best, 1e-3);
    EXPECT_LE(d[k], best + 1e-12);
  }
}

TEST(PathDeviation, AParallelPathIsItsOffsetAway) {
  const std::vector<Eigen::Vector3d> reference = {{0, 0, 1}, {10, 0, 1}};
  const std::vector<Eigen::Vector3d> path = {{1, 0.3, 1}, {5, -0.3, 1}, {9, 0, 1.3}};
  const std::vector<double> d = distances_to_polyline(reference, path);
  EXPECT_NEAR(d[0], 0.3, 1e-12);
  EXPECT_NEAR(d[1], 0.3, 1e-12);
  EXPECT_NEAR(d[2], 0.3, 1e-12);
  EXPECT_NEAR(distances_to_polyline({{2, 2, 2}}, {{2, 2, 3}})[0], 1, 1e-12);  // one point
}

}  // namespace
}  // namespace mpcde::analysis
