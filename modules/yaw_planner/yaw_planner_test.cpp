#include "mpcde/yaw_planner/yaw_planner.hpp"

#include "mpcde/yaw_planner/test_support.hpp"
#include "mpcde/yaw_planner/yaw_math.hpp"

#include "mpcde/replan_request_t.hpp"
#include "mpcde/runtime/messages.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

using namespace mpcde;
using namespace mpcde::yaw_planner;
using namespace mpcde::yaw_planner::test_support;

namespace {

constexpr int64_t kNow = 10000000;
constexpr int64_t kCycle = 100000;  // 10 Hz
const Eigen::Vector3d kStart(0.05, 0.05, 1.05);

// 10 x 10 x 2 m round the drone with a floor: free where FREE(centre) holds, unknown elsewhere.
LocalMap field(const std::function<bool(const Eigen::Vector3d&)>& free) {
  return map_of(grid({-5, -5, 0}, {100, 100, 20}), [&](const Eigen::Vector3d& c) {
    if (c.z() < 0.1) return CellState::kOccupied;
    return free(c) ? CellState::kFree : CellState::kUnknown;
  });
}
LocalMap open_field() {
  return field([](const Eigen::Vector3d&) { return true; });
}
// Seen out to 2.5 m on the left (+y), fully on the right: the margin is generous (2.35 m of
// horizontal free distance) and there is something to explore on the left.
LocalMap unseen_left() {
  return field([](const Eigen::Vector3d& c) { return c.y() < 2.5; });
}
LocalMap narrow_corridor() {
  return field([](const Eigen::Vector3d& c) { return std::abs(c.y()) < 1.0; });
}

trajectory::PolynomialTrajectory forward(int64_t start = kNow) {
  return straight(kStart, {1, 0, 0}, 20, start);
}

PlannerInput input_at(int64_t now, const LocalMap* map, const trajectory::PolynomialTrajectory* t,
                      const neighbour_prediction::NeighbourPredictor* n = nullptr, double measured_yaw = 0) {
  PlannerInput in;
  in.now_utime = now;
  in.position = t ? t->at_utime(now).position : kStart;
  in.measured_yaw = measured_yaw;
  in.map = map;
  in.trajectory = t;
  in.neighbours = n;
  in.speed_limit_mps = 1.0;
  return in;
}

// The invariants of every plan: n + 1 samples in (-pi, pi], turns within the rate limit the
// short way round, rates that match the turns.
void expect_well_formed(const YawPlan& plan, const PlannerParams& params) {
  ASSERT_EQ(plan.yaw.size(), std::size_t(params.horizon_steps + 1));
  ASSERT_EQ(plan.yaw_rate.size(), plan.yaw.size());
  for (std::size_t k = 0; k < plan.yaw.size(); ++k) {
    EXPECT_GT(plan.yaw[k], -M_PI);
    EXPECT_LE(plan.yaw[k], M_PI);
    EXPECT_LE(std::abs(plan.yaw_rate[k]), params.max_yaw_rate_rad_s + 1e-9);
    if (k + 1 < plan.yaw.size()) {
      const double turn = yaw_difference(plan.yaw[k + 1], plan.yaw[k]);
      EXPECT_LE(std::abs(turn), params.max_step_rad() + 1e-9);
      EXPECT_NEAR(plan.yaw_rate[k] * params.step_s, turn, 1e-12);
    }
  }
  EXPECT_EQ(plan.yaw_rate.back(), 0);
}

// The watch on, with the tight-margin glance of 30 deg the watch is measured against.
PlannerParams watching_params() {
  PlannerParams params;
  params.tight_glance_rad = 30 * M_PI / 180;
  params.rules.enable_watching = true;
  return params;
}

}  // namespace

TEST(YawPlanner, TheMissionsLimitsMustBePositiveAndFinite) {
  YawPlanner planner{PlannerParams{}};
  EXPECT_THROW(planner.set_limits(0, 0.7), std::invalid_argument);
  EXPECT_THROW(planner.set_limits(2, -0.7), std::invalid_argument);
  EXPECT_THROW(planner.set_limits(std::nan(""), 0.7), std::invalid_argument);
  EXPECT_THROW(planner.set_limits(2, INFINITY), std::invalid_argument);
  EXPECT_EQ(planner.set_limits(1.5, 0.9), "");
  EXPECT_EQ(planner.params().max_yaw_rate_rad_s, 1.5);
  EXPECT_EQ(planner.params().swarm_clearance_m, 0.9);
  EXPECT_NEAR(planner.params().switching_threshold_s(), 1.2 * M_PI / 1.5, 1e-12);
  // 0.8 rad/s over 0.1 s is 0.08 rad, under the 64-yaw lattice's 0.098: the planner says so.
  EXPECT_NE(planner.set_limits(0.8, 0.7).find("raise candidate_yaws to at least 79"), std::string::npos);
}

TEST(YawPlanner, TrackingTurnsToTheHeadingAtTheRateLimit) {
  const LocalMap map = narrow_corridor();
  const auto t = forward();
  YawPlanner planner{PlannerParams{}};
  const YawPlan plan = planner.plan(input_at(kNow, &map, &t, nullptr, 1.0));
  expect_well_formed(plan, planner.params());
  EXPECT_EQ(plan.mode, Mode::kTracking);
  for (int k = 0; k <= 12; ++k) EXPECT_NEAR(plan.yaw[k], std::max(0.0, 1.0 - 0.2 * k), 1e-12);
  EXPECT_NEAR(plan.safety_margin_s, 0.85, 1e-6);
  EXPECT_TRUE(plan.replan_reasons & replan_request_t::REASON_SAFETY_MARGIN);
}

TEST(YawPlanner, ExploringTurnsTowardsUnseenSpace) {
  const LocalMap map = unseen_left();
  const auto t = forward();
  YawPlanner planner{PlannerParams{}};
  const YawPlan plan = planner.plan(input_at(kNow, &map, &t));
  expect_well_formed(plan, planner.params());
  EXPECT_EQ(plan.mode, Mode::kExploring);
  EXPECT_GT(plan.decision_margin_s, planner.params().switching_threshold_s() + 0.1);
  EXPECT_EQ(plan.replan_reasons, 0);
  // It sweeps left as fast as it may, and stops where, at about 107 deg, the sector's far edge
  // passes the last unseen cells in range (4.5 m at 150 deg is 2.25 m left, short of 2.5).
  for (int k = 1; k <= 12; ++k) {
    const double turn = yaw_difference(plan.yaw[k], plan.yaw[k - 1]);
    EXPECT_GE(turn, 0);
    if (k <= 8) {
      EXPECT_GT(turn, 0.19);
    }
  }
  EXPECT_NEAR(plan.yaw.back(), 107 * M_PI / 180, 0.1);
}

TEST(YawPlanner, ExploringLooksForNeighboursNotSeenWithinTheHoldTime) {
  const LocalMap map = open_field();  // nothing to explore: only the neighbour counts
  const auto t = forward();
  const Eigen::Vector3d where = kStart + 3 * Eigen::Vector3d(std::cos(1.75), std::sin(1.75), 0);
  const neighbour_prediction::NeighbourPredictor neighbours(track_list(
      kNow, {track(7, track_t::STATUS_UNSEEN, where, Eigen::Vector3d::Zero(), kNow - 1000000)}));
  YawPlanner planner{PlannerParams{}};
  const YawPlan plan = planner.plan(input_at(kNow, &map, &t, &neighbours));
  expect_well_formed(plan, planner.params());
  EXPECT_EQ(plan.mode, Mode::kExploring);
  const CameraModel camera;
  EXPECT_TRUE(
      in_view(camera, sight(camera, t.at_utime(kNow + 1200000).position, where), plan.yaw.back()));
  EXPECT_FALSE(in_view(camera, sight(camera, kStart, where), plan.yaw.front()));
}

TEST(YawPlanner, ObservingTurnsToTheNeighboursTheShortWayAcrossPi) {
  const LocalMap map = open_field();
  const auto hover = straight(kStart, Eigen::Vector3d::Zero(), 20, kNow);
  auto behind = [](double bearing) -> Eigen::Vector3d {
    return kStart + 2 * Eigen::Vector3d(std::cos(bearing), std::sin(bearing), 0);
  };
  const neighbour_prediction::NeighbourPredictor neighbours(
      track_list(kNow, {track(1, track_t::STATUS_ACTIVE, behind(179 * M_PI / 180),
                              Eigen::Vector3d::Zero(), kNow - 100000),
                        track(2, track_t::STATUS_ACTIVE, behind(-179 * M_PI / 180),
                              Eigen::Vector3d::Zero(), kNow - 100000)}));
  YawPlanner planner{PlannerParams{}};
  const YawPlan plan = planner.plan(input_at(kNow, &map, &hover, &neighbours, -2.0));
  expect_well_formed(plan, planner.params());
  EXPECT_EQ(plan.mode, Mode::kObserving);
  // From -2.0 rad the short way to pi is down through -pi: 1.14 rad, six steps.
  EXPECT_LT(plan.yaw[1], -2.0);
  EXPECT_NEAR(std::abs(plan.yaw.back()), M_PI, 1e-9);
}

TEST(YawPlanner, TurnsBackWhenClearanceShrinks) {
  const LocalMap wide = unseen_left(), narrow = narrow_corridor();
  const auto t = forward();
  YawPlanner planner{PlannerParams{}};
  std::optional<YawPlan> previous;
  double largest_turn_away = 0;
  for (int cycle = 0; cycle < 30; ++cycle) {
    const int64_t now = kNow + cycle * kCycle;
    const LocalMap& map = cycle < 10 ? wide : narrow;
    // The camera follows the command.
    const double measured = previous ? *previous->yaw_at(now) : 0.0;
    const YawPlan plan = planner.plan(input_at(now, &map, &t, nullptr, measured));
    expect_well_formed(plan, planner.params());
    if (previous) {
      EXPECT_NEAR(plan.yaw.front(), *previous->yaw_at(now), 1e-9);  // continuous
    }
    EXPECT_EQ(plan.mode, cycle < 10 ? Mode::kExploring : Mode::kTracking) << cycle;
    if (cycle < 10) largest_turn_away = std::max(largest_turn_away, std::abs(plan.yaw.front()));
    previous = plan;
  }
  EXPECT_GT(largest_turn_away, 1.0);
  EXPECT_NEAR(previous->yaw.front(), 0, 1e-9);  // back on the heading
}

TEST(YawPlanner, UnderATightMarginItGlancesNoFartherThanAllowed) {
  // The narrow corridor holds the margin tight; a neighbour last seen a second ago stands 2 m
  // away, 50 deg right of the heading: outside the 85 deg image while the camera faces ahead.
  const LocalMap map = narrow_corridor();
  const auto t = forward();
  const double bearing = -50 * M_PI / 180;
  const Eigen::Vector3d where = kStart + 2 * Eigen::Vector3d(std::cos(bearing), std::sin(bearing), 0);
  const neighbour_prediction::NeighbourPredictor neighbours(track_list(
      kNow, {track(7, track_t::STATUS_UNSEEN, where, Eigen::Vector3d::Zero(), kNow - 1000000)}));
  auto plan_with = [&](double glance_rad, PlannerKind kind) {
    PlannerParams params;
    params.tight_glance_rad = glance_rad;
    params.rules.kind = kind;
    YawPlanner planner{params};
    const YawPlan plan = planner.plan(input_at(kNow, &map, &t, &neighbours));
    expect_well_formed(plan, planner.params());
    EXPECT_EQ(plan.mode, Mode::kTracking);
    EXPECT_LT(plan.decision_margin_s, params.switching_threshold_s());
    return plan;
  };
  const double glance = 30 * M_PI / 180;
  const YawPlan glancing = plan_with(glance, PlannerKind::kMpcde);
  const CameraModel camera;
  double rightmost = 0;
  for (double yaw : glancing.yaw) {
    EXPECT_LE(std::abs(yaw), glance + 1e-9);  // the way ahead stays in the image
    rightmost = std::min(rightmost, yaw);
  }
  EXPECT_TRUE(in_view(camera, sight(camera, kStart, where), rightmost));
  // The paper's tracking, and the heading-locked ablation whatever the glance: straight ahead.
  for (double yaw : plan_with(0, PlannerKind::kMpcde).yaw) EXPECT_EQ(yaw, 0);
  for (double yaw : plan_with(glance, PlannerKind::kHeading).yaw) EXPECT_EQ(yaw, 0);
  // Without a map there is no margin to judge: straight ahead too.
  PlannerParams params;
  params.tight_glance_rad = glance;
  YawPlanner blind{params};
  for (double yaw : blind.plan(input_at(kNow, nullptr, &t, &neighbours)).yaw) EXPECT_EQ(yaw, 0);
  // A glance as wide as half the image would lose the way ahead.
  params.tight_glance_rad = 0.5 * params.camera.horizontal_fov_rad;
  EXPECT_THROW(YawPlanner{params}, std::invalid_argument);
}

TEST(YawPlanner, TheWatchLooksAsideOftenEnoughForANeighbourAtTheSpeedLimit) {
  // Ten seconds down the narrow corridor at 1 m/s (the margin tight all the way), the camera
  // flying each plan as the flight bridge does. With the watch the camera looks aside, at most
  // watch.max_offset_rad off the heading, so that no bearing out to 90 degrees either side goes
  // unseen for longer than a neighbour at 1 m/s needs to cross the camera's range to C_s, less
  // the lead, plus a turn there and the dwell; without it (the paper's tracking and the glances
  // within 30 degrees) the flanks are never seen.
  const LocalMap map = narrow_corridor();
  const auto t = forward();
  auto fly = [&](bool watching) {
    PlannerParams params;
    params.tight_glance_rad = 30 * M_PI / 180;
    params.rules.enable_watching = watching;
    YawPlanner planner{params};
    const CameraModel camera;
    double yaw = 0, longest_unseen_s = 0;
    std::vector<double> last_seen_s(2, 0.0);  // 90 degrees left and right
    int watching_cycles = 0, cycles = 0;
    for (int64_t now = kNow; now < kNow + 10000000; now += kCycle) {
      const YawPlan plan = planner.plan(input_at(now, &map, &t, nullptr, yaw));
      expect_well_formed(plan, params);
      EXPECT_LT(plan.decision_margin_s, params.switching_threshold_s());
      for (double y : plan.yaw) EXPECT_LE(std::abs(y), params.watch.max_offset_rad + 1e-9);
      watching_cycles += plan.mode == Mode::kWatching;
      ++cycles;
      yaw = *plan.yaw_at(now + kCycle);
      const double t_s = utime_to_seconds(now + kCycle - kNow);
      for (int side = 0; side < 2; ++side) {
        const double bearing = (side ? -1 : 1) * M_PI / 2;
        if (std::abs(yaw_difference(bearing, yaw)) <= 0.5 * camera.horizontal_fov_rad) {
          last_seen_s[side] = t_s;
        }
        longest_unseen_s = std::max(longest_unseen_s, t_s - last_seen_s[side]);
      }
    }
    return std::pair{longest_unseen_s, double(watching_cycles) / cycles};
  };
  const auto [unseen_with, share_with] = fly(true);
  const PlannerParams defaults;
  const double limit = (defaults.camera.range_m - defaults.swarm_clearance_m) / 1.0 -
                       defaults.watch.lead_s + defaults.watch.max_offset_rad /
                       defaults.max_yaw_rate_rad_s + defaults.watch.dwell_s + 0.2;
  EXPECT_LT(unseen_with, limit);
  EXPECT_GT(share_with, 0);
  EXPECT_LT(share_with, 0.7);  // the camera is back on the way ahead between looks
  const auto [unseen_without, share_without] = fly(false);
  EXPECT_GT(unseen_without, 9.5);
  EXPECT_EQ(share_without, 0);
}

TEST(YawPlanner, WithTheBoundALookLeavesTheWayAheadOutOfTheImageOnlyAsLongAsTheMarginAllows) {
  // Down the narrow corridor (tight margin) with the watch, the camera flying each plan. With
  // watch.bound_by_margin no plan turns farther off the heading than the angle that keeps the
  // way ahead in the image plus what the camera can turn out and back, after the dwell, in the
  // plan's decision margin; without the bound looks go past that, to watch.max_offset_rad.
  const LocalMap map = narrow_corridor();
  const auto t = forward();
  auto widest_excess = [&](bool bound) {
    PlannerParams params = watching_params();
    params.watch.bound_by_margin = bound;
    YawPlanner planner{params};
    const double ahead_in_view = 0.5 * params.camera.horizontal_fov_rad - 5 * M_PI / 180;
    double yaw = 0, excess = -M_PI;
    int watching = 0;
    for (int64_t now = kNow; now < kNow + 8000000; now += kCycle) {
      const YawPlan plan = planner.plan(input_at(now, &map, &t, nullptr, yaw));
      expect_well_formed(plan, params);
      const double allowed = std::min(
          params.watch.max_offset_rad,
          ahead_in_view + 0.5 * params.max_yaw_rate_rad_s *
                              std::max(0.0, plan.decision_margin_s - params.watch.dwell_s));
      if (plan.mode == Mode::kWatching) {
        ++watching;
        for (double y : plan.yaw) excess = std::max(excess, std::abs(y) - allowed);  // heading 0
      }
      yaw = *plan.yaw_at(now + kCycle);
    }
    EXPECT_GT(watching, 0) << "bound " << bound;
    return excess;
  };
  EXPECT_LE(widest_excess(true), 1e-9);
  EXPECT_GT(widest_excess(false), 5 * M_PI / 180);
}

TEST(YawPlanner, ANeighbourTheDroneKnowsOfComesBeforeBearingsThatMayHoldOne) {
  // Down the narrow corridor (tight margin) until the watch's first sweep is done, to a cycle
  // at which a bearing comes due again. Then a tracked neighbour 1 m
  // away: seen just now 20 deg left, it keeps the camera on the way ahead, as the glance
  // observes it (an empty bearing's worst case is later than what this neighbour can do); lost
  // from view a second ago 80 deg left, out of the 30 deg glance's sight, the watch looks at it.
  // And no look loses a near neighbour in view.
  const LocalMap map = narrow_corridor();
  const auto t = forward();
  const PlannerParams params = watching_params();
  // The first cycle after 3 s at which, without neighbours, a bearing comes due.
  YawPlanner warm{params};
  double yaw = 0, due_look = 0;
  int64_t then = kNow;
  for (;; then += kCycle) {
    YawPlanner trial = warm;
    const YawPlan alone = trial.plan(input_at(then, &map, &t, nullptr, yaw));
    if (then >= kNow + 3000000 && alone.mode == Mode::kWatching) {
      due_look = alone.yaw.back();
      break;
    }
    yaw = *warm.plan(input_at(then, &map, &t, nullptr, yaw)).yaw_at(then + kCycle);
    ASSERT_LT(then, kNow + 6000000);
  }
  auto plan_with = [&](double bearing, int64_t last_seen_age, double distance = 1.0) {
    YawPlanner planner = warm;
    const Eigen::Vector3d here = t.at_utime(then).position;
    const neighbour_prediction::NeighbourPredictor neighbours(track_list(
        then, {track(7, track_t::STATUS_ACTIVE,
                     here + distance * Eigen::Vector3d(std::cos(bearing), std::sin(bearing), 0),
                     Eigen::Vector3d::Zero(), then - last_seen_age)}));
    const YawPlan plan = planner.plan(input_at(then, &map, &t, &neighbours, yaw));
    expect_well_formed(plan, params);
    return plan;
  };
  EXPECT_EQ(plan_with(20 * M_PI / 180, 0).mode, Mode::kTracking);
  const YawPlan looking = plan_with(80 * M_PI / 180, 1000000);
  EXPECT_EQ(looking.mode, Mode::kWatching);
  EXPECT_GT(looking.yaw.back(), params.tight_glance_rad + 0.1);
  EXPECT_LE(looking.yaw.back(), params.watch.max_offset_rad + 1e-9);
  // A neighbour in view 40 deg to the other side of the due look: 2 m away it could be within
  // C_s in under watch.known_lead_s, and the look (60 deg the other way) would lose it, so the
  // camera stays (the demo's seed 1 collided when it did not); 4 m away it could not, and the
  // drone looks.
  ASSERT_GT(std::abs(due_look), params.tight_glance_rad);
  const double other_side = (due_look > 0 ? -1 : 1) * 40 * M_PI / 180;
  EXPECT_NE(plan_with(other_side, 0, 2.0).mode, Mode::kWatching);
  EXPECT_EQ(plan_with(other_side, 0, 4.0).mode, Mode::kWatching);
}

TEST(YawPlanner, WithoutEmptyBearingsTheWatchLooksOnlyAtKnownNeighbours) {
  // Down the narrow corridor (tight margin) with no neighbour: the camera never watches. With a
  // track lost from view a second ago 80 deg left, 1 m away, it looks there.
  const LocalMap map = narrow_corridor();
  const auto t = forward();
  PlannerParams params = watching_params();
  params.watch.empty_bearings = false;
  YawPlanner planner{params};
  double yaw = 0;
  int64_t now = kNow;
  for (; now < kNow + 5000000; now += kCycle) {
    const YawPlan plan = planner.plan(input_at(now, &map, &t, nullptr, yaw));
    expect_well_formed(plan, params);
    EXPECT_NE(plan.mode, Mode::kWatching);
    yaw = *plan.yaw_at(now + kCycle);
  }
  const Eigen::Vector3d here = t.at_utime(now).position;
  const double bearing = 80 * M_PI / 180;
  const Eigen::Vector3d beside = here + Eigen::Vector3d(std::cos(bearing), std::sin(bearing), 0);
  const neighbour_prediction::NeighbourPredictor lost(track_list(
      now, {track(7, track_t::STATUS_UNSEEN, beside, Eigen::Vector3d::Zero(), now - 1000000)}));
  const YawPlan looking = planner.plan(input_at(now, &map, &t, &lost, yaw));
  expect_well_formed(looking, params);
  EXPECT_EQ(looking.mode, Mode::kWatching);
  EXPECT_GT(looking.yaw.back(), params.tight_glance_rad + 0.1);
  EXPECT_LE(looking.yaw.back(), params.watch.max_offset_rad + 1e-9);
}

TEST(YawPlanner, WithoutATrajectoryItHoldsTheYaw) {
  const LocalMap map = open_field();
  YawPlanner planner{PlannerParams{}};
  const YawPlan plan = planner.plan(input_at(kNow, &map, nullptr, nullptr, 2.5));
  expect_well_formed(plan, planner.params());
  EXPECT_EQ(plan.mode, Mode::kTracking);
  for (double y : plan.yaw) EXPECT_EQ(y, 2.5);
  EXPECT_EQ(plan.safety_margin_s, 0);
  EXPECT_EQ(plan.replan_reasons, 0);
}

TEST(YawPlanner, NoMapMeansNoMarginAndUntrustedInputMeansTracking) {
  const LocalMap map = open_field();
  const auto t = forward();
  YawPlanner planner{PlannerParams{}};
  const YawPlan blind = planner.plan(input_at(kNow, nullptr, &t));
  EXPECT_EQ(blind.mode, Mode::kTracking);
  EXPECT_EQ(blind.safety_margin_s, 0);
  EXPECT_TRUE(blind.replan_reasons & replan_request_t::REASON_SAFETY_MARGIN);
  PlannerInput untrusted = input_at(kNow + kCycle, &map, &t);
  untrusted.force_tracking = true;
  EXPECT_EQ(planner.plan(untrusted).mode, Mode::kTracking);
  EXPECT_EQ(planner.plan(input_at(kNow + 2 * kCycle, &map, &t)).mode, Mode::kExploring);
}

TEST(YawPlanner, CloseNeighbourAsksForAReplan) {
  const LocalMap map = open_field();
  const auto t = forward();
  const neighbour_prediction::NeighbourPredictor neighbours(
      track_list(kNow, {track(3, track_t::STATUS_ACTIVE, kStart + Eigen::Vector3d(0.5, 0, 0),
                              Eigen::Vector3d::Zero(), kNow)}));
  YawPlanner planner{PlannerParams{}};
  const YawPlan plan = planner.plan(input_at(kNow, &map, &t, &neighbours));
  EXPECT_EQ(plan.replan_reasons, replan_request_t::REASON_NEIGHBOUR_CLOSE);
  EXPECT_NEAR(plan.nearest_neighbour_m, 0.5, 1e-9);
  EXPECT_EQ(plan.mode, Mode::kObserving);
}

TEST(YawPlanner, BaselinesIgnoreTheSafetyMargin) {
  const LocalMap narrow = narrow_corridor(), wide = unseen_left();
  const auto t = forward();
  PlannerParams zhou;
  zhou.rules.kind = PlannerKind::kZhou;
  YawPlanner zhou_planner(zhou);
  const YawPlan explored = zhou_planner.plan(input_at(kNow, &narrow, &t));
  EXPECT_EQ(explored.mode, Mode::kExploring);
  EXPECT_TRUE(explored.replan_reasons & replan_request_t::REASON_SAFETY_MARGIN);  // same requests
  PlannerParams heading;
  heading.rules.kind = PlannerKind::kHeading;
  YawPlanner heading_planner(heading);
  EXPECT_EQ(heading_planner.plan(input_at(kNow, &wide, &t)).mode, Mode::kTracking);
}

TEST(YawPlanner, EveryPlanKeepsTheRateLimitAndWrapsInEveryMode) {
  std::mt19937 rng(42);
  std::uniform_real_distribution<double> u(0, 1);
  // Maps of 0.5 m blocks, each free, unknown or occupied, with the drone's surroundings free
  // sometimes wide, sometimes narrow.
  std::vector<LocalMap> maps;
  for (int m = 0; m < 4; ++m) {
    std::vector<int> blocks(400);
    for (int& b : blocks) b = u(rng) < 0.6 ? 0 : (u(rng) < 0.7 ? 1 : 2);
    const double clear = 1.0 + m;
    maps.push_back(map_of(grid({-5, -5, 0}, {100, 100, 20}), [&](const Eigen::Vector3d& c) {
      if (c.z() < 0.1) return CellState::kOccupied;
      if (std::abs(c.y()) < clear && c.x() > -1) return CellState::kFree;
      const int block = blocks[int((c.x() + 5) / 0.5) + 20 * int((c.y() + 5) / 0.5)];
      return block == 0 ? CellState::kFree
                        : (block == 1 ? CellState::kUnknown : CellState::kOccupied);
    }));
  }
  std::vector<PlannerParams> variants(6);
  variants[1].rules.kind = PlannerKind::kZhou;
  variants[2].rules.kind = PlannerKind::kHeading;
  variants[3].rules.enable_tracking = false;
  variants[4].rules.enable_exploring = false;
  variants[5].rules.enable_observing = false;
  int modes_seen[3] = {0, 0, 0};
  for (const PlannerParams& params : variants) {
    YawPlanner planner(params);
    std::optional<YawPlan> previous;
    for (int cycle = 0; cycle < 40; ++cycle) {
      const int64_t now = kNow + cycle * kCycle;
      const double heading = 2 * M_PI * u(rng) - M_PI;
      const double speed = u(rng) < 0.2 ? 0.0 : 0.5 + u(rng);
      const auto t =
          straight(kStart, speed * Eigen::Vector3d(std::cos(heading), std::sin(heading), 0), 5,
                   now - kCycle);
      std::vector<track_t> tracks;
      for (int k = int(4 * u(rng)); k > 0; --k) {
        const double b = 2 * M_PI * u(rng);
        tracks.push_back(
            track(k, u(rng) < 0.5 ? track_t::STATUS_ACTIVE : track_t::STATUS_UNSEEN,
                  kStart + (0.3 + 4 * u(rng)) * Eigen::Vector3d(std::cos(b), std::sin(b), 0),
                  Eigen::Vector3d(u(rng) - 0.5, u(rng) - 0.5, 0), now - int64_t(1e6 * u(rng))));
      }
      const neighbour_prediction::NeighbourPredictor neighbours(track_list(now, tracks));
      const double measured = previous ? *previous->yaw_at(now) : 2 * M_PI * u(rng) - M_PI;
      const YawPlan plan =
          planner.plan(input_at(now, &maps[cycle % maps.size()], &t, &neighbours, measured));
      expect_well_formed(plan, params);
      if (previous) {
        EXPECT_NEAR(yaw_difference(plan.yaw.front(), *previous->yaw_at(now)), 0, 1e-9);
      }
      if (params.rules.kind == PlannerKind::kHeading) {
        EXPECT_EQ(plan.mode, Mode::kTracking);
      }
      if (params.rules.kind == PlannerKind::kZhou) {
        EXPECT_EQ(plan.mode, Mode::kExploring);
      }
      ++modes_seen[int(plan.mode)];
      previous = plan;
    }
  }
  for (int count : modes_seen) EXPECT_GT(count, 0);
}
