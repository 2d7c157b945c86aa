#include "mpcde/depth_mapper/occupancy_window.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <map>

using namespace mpcde::depth_mapper;
namespace local_map = mpcde::local_map;

namespace {

OccupancyWindow small_window() {
  WindowShape shape;
  shape.xy_m = 4.0;  // 40 x 40 cells centred on the origin
  shape.lowest_z_m = 0.0;
  shape.highest_z_m = 2.0;
  return OccupancyWindow(shape, OccupancyModel{});
}

local_map::CellState state_at(const OccupancyWindow& w, const Eigen::Vector3d& p) {
  return w.state(w.geometry().cell_of(p));
}

}  // namespace

TEST(OccupancyWindow, CellsAreCentredOnTheLatticeAndTheWindowOnTheVehicle) {
  OccupancyWindow w = small_window();
  const local_map::GridGeometry& g = w.geometry();
  EXPECT_EQ(g.size, Eigen::Vector3i(40, 40, 21));  // z centres 0.0, 0.1, ..., 2.0
  EXPECT_TRUE(g.centre_of({20, 20, 0}).isApprox(Eigen::Vector3d(0, 0, 0)));
  w.centre_on({3.02, -1.07, 1.5});
  EXPECT_TRUE(w.geometry().centre_of({20, 20, 10}).isApprox(Eigen::Vector3d(3.0, -1.1, 1.0)));
  EXPECT_THROW(OccupancyWindow(WindowShape{}, OccupancyModel{0.4, 0.4}), std::invalid_argument);
  WindowShape huge;
  huge.xy_m = 1e9;
  EXPECT_THROW(OccupancyWindow(huge, OccupancyModel{}), std::invalid_argument);
}

TEST(OccupancyWindow, RaysClearTheWayAndReturnsMarkTheirCell) {
  OccupancyWindow w = small_window();
  const Eigen::Vector3d origin(0, 0, 1);
  const std::vector<Eigen::Vector3f> hits = {{1.5f, 0.0f, 1.0f}};
  w.integrate(origin, hits, {});
  EXPECT_EQ(state_at(w, {1.5, 0, 1}), local_map::CellState::kOccupied);  // one hit is enough
  EXPECT_EQ(state_at(w, {0.7, 0, 1}), local_map::CellState::kUnknown);   // one miss is not (p 0.4 > 0.3)
  w.integrate(origin, hits, {});
  w.integrate(origin, hits, {});
  EXPECT_EQ(state_at(w, {0.7, 0, 1}), local_map::CellState::kFree);
  EXPECT_EQ(state_at(w, {0.0, 0, 1}), local_map::CellState::kFree);      // the camera's own cell too
  EXPECT_EQ(state_at(w, {1.7, 0, 1}), local_map::CellState::kUnknown);   // behind the return
  EXPECT_EQ(state_at(w, {0.7, 0.3, 1}), local_map::CellState::kUnknown); // beside the ray
}

TEST(OccupancyWindow, AReturnWinsOverRaysThroughItsCellInTheSameFrame) {
  OccupancyWindow w = small_window();
  // The second ray passes through the first return's cell.
  const std::vector<Eigen::Vector3f> hits = {{1.0f, 0.0f, 1.0f}, {1.8f, 0.0f, 1.0f}};
  for (int frame = 0; frame < 5; ++frame) w.integrate({0, 0, 1}, hits, {});
  EXPECT_EQ(state_at(w, {1.0, 0, 1}), local_map::CellState::kOccupied);
  EXPECT_EQ(state_at(w, {1.8, 0, 1}), local_map::CellState::kOccupied);
  EXPECT_EQ(state_at(w, {1.4, 0, 1}), local_map::CellState::kFree);
}

TEST(OccupancyWindow, GhostsClearAndNoReturnRaysNeverEraseObstacles) {
  OccupancyWindow w = small_window();
  w.integrate({0, 0, 1}, {{1.0f, 0.0f, 1.0f}}, {});
  ASSERT_EQ(state_at(w, {1.0, 0, 1}), local_map::CellState::kOccupied);
  // A no-return ray through it: the cell may be a surface too near for the sensor.
  for (int frame = 0; frame < 5; ++frame) w.integrate({0, 0, 1}, {}, {{1.5f, 0.0f, 1.0f}});
  EXPECT_EQ(state_at(w, {1.0, 0, 1}), local_map::CellState::kOccupied);
  EXPECT_EQ(state_at(w, {1.5, 0, 1}), local_map::CellState::kFree);      // the end of a no-return ray is free
  // Returns behind it clear a ghost after a few frames.
  for (int frame = 0; frame < 3; ++frame) w.integrate({0, 0, 1}, {{1.8f, 0.0f, 1.0f}}, {});
  EXPECT_NE(state_at(w, {1.0, 0, 1}), local_map::CellState::kOccupied);
}

TEST(OccupancyWindow, ScrollingKeepsTheCellsThatStayInside) {
  OccupancyWindow w = small_window();
  w.integrate({0, 0, 1}, {{1.5f, 0.5f, 1.0f}, {-1.5f, -0.5f, 1.0f}}, {});
  w.centre_on({0.8, 0.3, 1.0});  // moves the window by (8, 3) cells
  EXPECT_EQ(state_at(w, {1.5, 0.5, 1}), local_map::CellState::kOccupied);
  EXPECT_EQ(state_at(w, {-1.5, -0.5, 1}), local_map::CellState::kUnknown);  // scrolled out
  w.centre_on({0, 0, 1});  // and back: what left is gone for good
  EXPECT_EQ(state_at(w, {1.5, 0.5, 1}), local_map::CellState::kOccupied);
  EXPECT_EQ(state_at(w, {-1.5, -0.5, 1}), local_map::CellState::kUnknown);
  w.centre_on({100, 0, 1});  // a jump beyond the window forgets everything
  w.centre_on({0, 0, 1});
  EXPECT_EQ(state_at(w, {1.5, 0.5, 1}), local_map::CellState::kUnknown);
}

TEST(OccupancyWindow, RaysFromOutsideTheWindowUpdateOnlyTheCellsInside) {
  OccupancyWindow w = small_window();
  for (int frame = 0; frame < 3; ++frame) w.integrate({-5, 0, 1}, {{5.0f, 0.0f, 1.0f}}, {});
  EXPECT_EQ(state_at(w, {0, 0, 1}), local_map::CellState::kFree);
  EXPECT_EQ(state_at(w, {1.9, 0, 1}), local_map::CellState::kFree);
  const std::vector<local_map::CellState> states = w.states();
  EXPECT_EQ(std::count(states.begin(), states.end(), local_map::CellState::kOccupied), 0);
}

TEST(OccupancyWindow, ScrollingMovesEveryCellWhereverTheWindowGoes) {
  OccupancyWindow w = small_window();
  // Many rays of many lengths: cells free, occupied and unknown all over the window.
  std::vector<Eigen::Vector3f> hits;
  for (int k = 0; k < 300; ++k) {
    const double a = 0.37 * k, r = 0.4 + 0.006 * k;
    hits.emplace_back(float(r * std::cos(a)), float(r * std::sin(a)), float(0.2 + 0.005 * k));
  }
  for (int frame = 0; frame < 3; ++frame) w.integrate({0, 0, 1}, hits, {});  // three misses: free
  const local_map::GridGeometry& g = w.geometry();
  // Each cell's state, by its world centre, before and after every move; the centre's lattice
  // coordinates are whole numbers, so they tell one cell from another exactly.
  auto world_states = [&] {
    std::map<std::array<long, 3>, local_map::CellState> out;
    for (int k = 0; k < g.size.z(); ++k) {
      for (int j = 0; j < g.size.y(); ++j) {
        for (int i = 0; i < g.size.x(); ++i) {
          const Eigen::Vector3d c = g.centre_of({i, j, k}) / g.resolution;
          out[{std::lround(c.x()), std::lround(c.y()), std::lround(c.z())}] = w.state({i, j, k});
        }
      }
    }
    return out;
  };
  auto before = world_states();
  ASSERT_GT(std::count_if(before.begin(), before.end(), [](const auto& e) { return e.second == local_map::CellState::kOccupied; }), 50);
  ASSERT_GT(std::count_if(before.begin(), before.end(), [](const auto& e) { return e.second == local_map::CellState::kFree; }), 50);
  const Eigen::Vector2d moves[] = {{0.3, 0}, {-0.7, 0}, {0, 0.5}, {0, -0.9}, {0.4, 0.6},
                                   {-0.5, 0.2}, {0.8, -1.1}, {-3.6, 0.1}, {0.2, 3.8}, {-1.3, -1.7}};
  Eigen::Vector2d at(0, 0);
  for (const Eigen::Vector2d& move : moves) {
    at += move;
    w.centre_on({at.x(), at.y(), 1});
    const auto after = world_states();
    for (const auto& [cell, state] : after) {
      const auto it = before.find(cell);
      const local_map::CellState expected = it == before.end() ? local_map::CellState::kUnknown : it->second;
      ASSERT_EQ(state, expected) << "cell " << cell[0] << ", " << cell[1] << ", " << cell[2] << " after moving to "
                                 << at.transpose();
    }
    before = after;
  }
}
