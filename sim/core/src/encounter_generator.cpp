#include "mpcde/sim/encounter_generator.hpp"

#include "mpcde/sim/portable_random.hpp"

#include <Eigen/Core>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <map>
#include <optional>
#include <random>
#include <sstream>
#include <stdexcept>

namespace mpcde::sim {
namespace {

using Eigen::Vector2d;
using detail::uniform;
using detail::uniform01;

constexpr double kAltitude = 1.2;        // m, every start and goal
constexpr double kMinSeparation = 1.5;   // m, between any two starts and any two goals
constexpr double kWorldMargin = 3.0;     // m, from the layout to the world's bounds
constexpr double kForestMargin = 2.0;    // m, the forest reaches this far beyond the layout
constexpr int kMaxDraws = 1000;          // layouts drawn before a family gives up

struct Drone {
  Drone(Vector2d start_xy, Vector2d goal_xy) : start(start_xy), goal(goal_xy) {}
  Vector2d start, goal;
  std::optional<double> yaw;    // rad; default: towards the goal
  std::optional<double> speed;  // m/s, when not the scenario's
};

struct Wall {
  Vector2d center, size;
};

struct Layout {
  std::vector<Drone> drones;
  std::vector<Wall> walls;
  std::vector<std::pair<Vector2d, Vector2d>> clear_boxes;  // (min, max): no pillar there
  std::string notes;  // the drawn parameters, for the file's header
};

struct Draw {
  std::mt19937_64& rng;
  double speed;  // m/s, the family's speed limit
  double real(double lo, double hi) { return uniform(rng, lo, hi); }
  int integer(int lo, int hi) { return std::min(hi, lo + int(uniform01(rng) * (hi - lo + 1))); }
  bool chance(double p) { return uniform01(rng) < p; }
};

Vector2d along(double heading) { return {std::cos(heading), std::sin(heading)}; }
Vector2d left_of(double heading) { return {-std::sin(heading), std::cos(heading)}; }
double degrees(double rad) { return rad * 180 / M_PI; }

std::string fmt(const char* format, double a, double b = 0, double c = 0, double d = 0) {
  char text[160];
  std::snprintf(text, sizeof text, format, a, b, c, d);
  return text;
}

bool separated(const Layout& layout) {
  for (std::size_t i = 0; i < layout.drones.size(); ++i) {
    const Drone& a = layout.drones[i];
    if ((a.goal - a.start).norm() < 2.0) return false;
    for (std::size_t j = 0; j < i; ++j) {
      const Drone& b = layout.drones[j];
      if ((a.start - b.start).norm() < kMinSeparation || (a.goal - b.goal).norm() < kMinSeparation) {
        return false;
      }
    }
  }
  return true;
}

Layout crossing(Draw& draw) {
  Layout layout;
  const int n = draw.chance(0.6) ? 2 : 3;
  const double heading = draw.real(0, 2 * M_PI);
  const double first_before = draw.real(6, 9);  // m from the first drone's start to the crossing
  layout.notes = fmt("%.0f drones; first drone %.1f m before the crossing", n, first_before);
  for (int i = 0; i < n; ++i) {
    const double angle = i == 0 ? 0 : (draw.chance(0.5) ? 1 : -1) * draw.real(0, M_PI);
    const double offset_s = i == 0 ? 0 : draw.real(-1, 1);  // arrival at the crossing, s
    const double before = first_before + draw.speed * offset_s;
    const double after = draw.real(5, 8);
    const double h = heading + angle;
    layout.drones.push_back({-before * along(h), after * along(h)});
    if (i > 0) layout.notes += fmt("; drone %.0f at %.0f deg, %+.2f s", i + 1, degrees(angle), offset_s);
  }
  return layout;
}

Layout converging(Draw& draw) {
  Layout layout;
  const int n = draw.chance(0.6) ? 2 : 3;
  const double heading = draw.real(0, 2 * M_PI);
  const double length = draw.real(16, 22);
  const double gap = n == 2 ? draw.real(1.5, 4) : draw.real(1.5, 3);
  const double goal_gap = n == 2 ? draw.real(1.5, 4) : draw.real(1.5, 3);
  const bool staggered = draw.chance(0.5);
  layout.notes = fmt("%.0f drones, %.2f m apart, goals %.2f m apart, %.1f m ahead", n, gap, goal_gap, length) +
                 (staggered ? ", staggered" : ", abreast");
  for (int i = 0; i < n; ++i) {
    const double side = i - 0.5 * (n - 1);  // -0.5, 0.5 or -1, 0, 1
    const double back = staggered ? draw.real(0, 3) : 0.0;
    Drone d{-back * along(heading) + side * gap * left_of(heading),
            length * along(heading) - side * goal_gap * left_of(heading)};
    d.yaw = heading;  // facing the way, the others beside: outside the camera's view
    layout.drones.push_back(d);
  }
  return layout;
}

Layout overtaking(Draw& draw) {
  Layout layout;
  const double heading = draw.real(0, 2 * M_PI);
  const double length = draw.real(14, 20);   // the leader's way
  const double gap = draw.real(2, 4);        // m, the leader ahead of the follower
  const double lateral = draw.real(-0.6, 0.6);
  const double beyond = draw.real(2, 4);     // m, the follower's goal past the leader's
  const double factor = draw.real(0.35, 0.6);  // the leader's speed limit over the follower's
  layout.notes = fmt("leader %.2f m ahead, %.2f m to the side, at %.2f of the speed; follower's goal %.1f m beyond",
                     gap, lateral, factor, beyond);
  const Vector2d ahead = along(heading), side = left_of(heading);
  layout.drones.push_back({Vector2d::Zero(), (gap + length + beyond) * ahead});
  Drone leader{gap * ahead + lateral * side, (gap + length) * ahead + lateral * side};
  leader.speed = std::round(factor * draw.speed * 1000) / 1000;  // as the file gives it
  layout.drones.push_back(leader);
  return layout;
}

Layout corridor(Draw& draw) {
  Layout layout;
  const double length = draw.real(8, 14);
  const double width = draw.real(2.5, 4);
  const double approach = draw.real(2, 3.5);  // m from a corridor's end to a start
  const bool third = draw.chance(1.0 / 3);
  layout.notes = fmt("corridor %.1f m long, %.2f m wide; %.0f drones", length, width, third ? 3 : 2);
  const double half = 0.5 * length, wall = 0.3;
  for (const double side : {-1.0, 1.0}) {
    layout.walls.push_back({Vector2d(0, side * (0.5 * width + 0.5 * wall)), Vector2d(length, wall)});
  }
  layout.clear_boxes.push_back({Vector2d(-half, -0.5 * width), Vector2d(half, 0.5 * width)});
  const double end = half + approach;
  const double y1 = draw.real(-0.25, 0.25) * width, y2 = draw.real(-0.25, 0.25) * width;
  layout.drones.push_back({Vector2d(-end, y1), Vector2d(end, draw.real(-0.25, 0.25) * width)});
  layout.drones.push_back({Vector2d(end, y2), Vector2d(-end, draw.real(-0.25, 0.25) * width)});
  if (third) {
    // Behind the first, in the other half of the way.
    const double y = (y1 > 0 ? -1 : 1) * draw.real(0.1, 0.25) * width;
    layout.drones.push_back({Vector2d(-end - 2, y), Vector2d(end + 2, y)});
  }
  return layout;
}

Layout circle(Draw& draw) {
  Layout layout;
  const int n = draw.integer(4, 10);
  const double radius = draw.real(5.5, 8);
  const double phase = draw.real(0, 2 * M_PI);
  layout.notes = fmt("%.0f drones on a circle of %.2f m", n, radius);
  for (int i = 0; i < n; ++i) {
    const double a = phase + 2 * M_PI * i / n;
    layout.drones.push_back({radius * along(a), -radius * along(a)});
  }
  return layout;
}

Layout random_layout(Draw& draw) {
  Layout layout;
  const int n = draw.integer(2, 8);
  const double half = draw.real(5, 8);  // the forest square's half side
  layout.notes = fmt("%.0f drones on the edge of a %.1f m square", n, 2 * half);
  auto on_edge = [&] {
    const double s = draw.real(0, 8 * half);  // arc length round the square's perimeter
    const int side = std::min(3, int(s / (2 * half)));
    const double t = s - side * 2 * half - half;
    switch (side) {
      case 0: return Vector2d(t, -half);
      case 1: return Vector2d(half, t);
      case 2: return Vector2d(-t, half);
      default: return Vector2d(-half, -t);
    }
  };
  // The count stays; the points are redrawn until they are apart (a bounded number of times).
  for (int attempt = 0; attempt < 100; ++attempt) {
    layout.drones.clear();
    for (int i = 0; i < n; ++i) {
      const Vector2d start = on_edge();
      Vector2d goal = on_edge();
      // Across the forest: a goal at least 1.2 half sides away.
      for (int k = 0; k < 100 && (goal - start).norm() < 1.2 * half; ++k) goal = on_edge();
      layout.drones.emplace_back(start, goal);
    }
    if (separated(layout)) break;
  }
  return layout;
}

using Family = std::function<Layout(Draw&)>;

const std::vector<std::pair<std::string, Family>>& families() {
  static const std::vector<std::pair<std::string, Family>> list = {
      {"crossing", crossing}, {"converging", converging}, {"overtaking", overtaking},
      {"corridor", corridor}, {"circle", circle},         {"random", random_layout}};
  return list;
}

// The generator's state from the family and the seed: splitmix64 over an FNV-1a hash of the
// name, so that seed N of two families are unrelated draws.
uint64_t stream_seed(const std::string& family, uint64_t seed) {
  uint64_t h = 1469598103934665603ull;
  for (const unsigned char c : family) h = (h ^ c) * 1099511628211ull;
  uint64_t z = h + seed * 0x9e3779b97f4a7c15ull;
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
  return z ^ (z >> 31);
}

std::string point(const Vector2d& p, std::optional<double> z = std::nullopt) {
  return z ? fmt("[%.3f, %.3f, %.1f]", p.x(), p.y(), *z) : fmt("[%.3f, %.3f]", p.x(), p.y());
}

}  // namespace

const std::vector<std::string>& encounter_families() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> n;
    for (const auto& [name, family] : families()) n.push_back(name);
    return n;
  }();
  return names;
}

std::string encounter_family_list() {
  std::string list;
  for (const std::string& name : encounter_families()) list += (list.empty() ? "" : ", ") + name;
  return list;
}

std::string generate_encounter(const std::string& family, uint64_t seed, double max_vel_mps) {
  const auto it = std::find_if(families().begin(), families().end(),
                               [&](const auto& f) { return f.first == family; });
  if (it == families().end()) {
    throw std::invalid_argument("unknown encounter family '" + family + "' (known: " +
                                encounter_family_list() + ")");
  }
  if (!(max_vel_mps > 0) || !std::isfinite(max_vel_mps)) {
    throw std::invalid_argument("the speed limit must be a positive number");
  }
  std::mt19937_64 rng(stream_seed(family, seed));
  Draw draw{rng, max_vel_mps};
  std::optional<Layout> layout;
  for (int k = 0; k < kMaxDraws && !layout; ++k) {
    Layout candidate = it->second(draw);
    if (separated(candidate)) layout = std::move(candidate);
  }
  if (!layout) throw std::runtime_error("encounter family '" + family + "' drew no separated layout");

  static const char* kForests[] = {"none", "sparse", "medium", "dense"};
  const std::string forest = kForests[seed % 4 == 0 ? 3 : seed % 4 - 1];

  Vector2d lo = layout->drones[0].start, hi = lo;
  double nominal = 0;  // s, the slowest straight flight
  for (Drone& d : layout->drones) {
    for (const Vector2d& p : {d.start, d.goal}) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
    if (!d.yaw) d.yaw = std::atan2(d.goal.y() - d.start.y(), d.goal.x() - d.start.x());
    nominal = std::max(nominal, (d.goal - d.start).norm() / d.speed.value_or(max_vel_mps));
  }
  for (const Wall& w : layout->walls) {
    lo = lo.cwiseMin(w.center - 0.5 * w.size), hi = hi.cwiseMax(w.center + 0.5 * w.size);
  }
  const Vector2d forest_lo = lo.array() - kForestMargin, forest_hi = hi.array() + kForestMargin;
  const Vector2d world_lo = lo.array() - kWorldMargin, world_hi = hi.array() + kWorldMargin;

  std::ostringstream y;
  y << "# Generated by `mpcde generate " << family << " --seed " << seed << " --max-vel "
    << fmt("%g", max_vel_mps) << "`: " << layout->notes << "; forest " << forest << ".\n";
  y << "name: " << family << "_seed" << seed << "\n"
    << "seed: " << seed << "\n"
    << "pilot: mpcde\n"
    << "duration_s: " << fmt("%.0f", std::ceil(2.5 * nominal + 10)) << "\n"
    << "goal_tolerance_m: 0.5\n"
    << "world:\n"
    << "  bounds: {min: " << point(world_lo, 0.0) << ", max: " << point(world_hi, 3.0) << "}\n";
  if (!layout->walls.empty()) {
    y << "  obstacles:\n";
    for (const Wall& w : layout->walls) {
      y << "    - {type: box, center: " << point(w.center) << ", size: " << point(w.size) << "}\n";
    }
  }
  if (forest != "none") {
    y << "  random_forest:\n"
      << "    preset: " << forest << "\n"
      << "    region: {min: " << point(forest_lo) << ", max: " << point(forest_hi) << "}\n";
    if (!layout->clear_boxes.empty()) {
      y << "    clear:\n";
      for (const auto& [a, b] : layout->clear_boxes) {
        y << "      - {min: " << point(a) << ", max: " << point(b) << "}\n";
      }
    }
  }
  y << "drones:\n";
  for (std::size_t i = 0; i < layout->drones.size(); ++i) {
    const Drone& d = layout->drones[i];
    y << "  - {id: " << i + 1 << ", start: " << point(d.start, kAltitude) << ", yaw: "
      << fmt("%.4f", *d.yaw) << ", goal: " << point(d.goal, kAltitude);
    if (d.speed) y << ", max_vel: " << fmt("%.3f", *d.speed);
    y << "}\n";
  }
  y << "vehicle: {radius: 0.15, max_vel: " << fmt("%g", max_vel_mps)
    << ", max_acc: 2.0, max_yaw_rate: 2.0}\n"
    << "camera: {hfov_deg: 85, vfov_deg: 58, width: 160, height: 120, max_range: 5.0, rate_hz: 15,\n"
    << "         rgb_rate_hz: 25, rgb_width: 320, rgb_height: 240}\n"
    << "comm: {model: denied}\n"
    << "latency_s: {detector: 0.045}\n";
  return y.str();
}

}  // namespace mpcde::sim
