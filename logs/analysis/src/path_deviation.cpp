#include "mpcde/analysis/path_deviation.hpp"

#include "mpcde/analysis/run_analysis.hpp"
#include "mpcde/logs/log_reader.hpp"
#include "mpcde/world_truth_t.hpp"

#include <algorithm>
#include <cmath>
#include <map>

namespace mpcde::analysis {
namespace {

constexpr double kCruiseHeightToleranceM = 0.1;

double point_to_segment(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  const Eigen::Vector3d ab = b - a;
  const double len2 = ab.squaredNorm();
  const double t = len2 > 0 ? std::clamp((p - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
  return (a + t * ab - p).norm();
}

// Each drone's truth positions in log order.
std::map<int, std::vector<Eigen::Vector3d>> paths_of(const std::string& run_dir) {
  const std::string path = run_dir + "/run.lcmlog";
  logs::LogReader reader(path);
  std::map<int, std::vector<Eigen::Vector3d>> paths;
  while (auto e = reader.next()) {
    if (e->channel != "WORLD/WORLD_TRUTH") continue;
    world_truth_t msg;
    if (msg.decode(e->data.data(), 0, int(e->data.size())) < 0) continue;
    for (const drone_truth_t& d : msg.drones) {
      const Eigen::Vector3d p(d.pose.position[0], d.pose.position[1], d.pose.position[2]);
      if (p.allFinite()) paths[d.id].push_back(p);
    }
  }
  if (paths.empty()) throw AnalysisError(path + ": no WORLD/WORLD_TRUTH" + (reader.problem().empty() ? "" : " (" + reader.problem() + ")"));
  return paths;
}

void summarise(std::vector<double> d, int& samples, double& median, double& p95, double& max) {
  samples = int(d.size());
  if (d.empty()) return;
  std::sort(d.begin(), d.end());
  auto at = [&](double q) { return d[std::size_t(std::lround(q * double(d.size() - 1)))]; };
  median = at(0.5);
  p95 = at(0.95);
  max = d.back();
}

}  // namespace

std::vector<double> distances_to_polyline(const std::vector<Eigen::Vector3d>& reference,
                                          const std::vector<Eigen::Vector3d>& path) {
  std::vector<double> out;
  out.reserve(path.size());
  for (const Eigen::Vector3d& p : path) {
    double best = (p - reference.front()).norm();
    for (std::size_t i = 1; i < reference.size(); ++i) best = std::min(best, point_to_segment(p, reference[i - 1], reference[i]));
    out.push_back(best);
  }
  return out;
}

std::vector<PathDeviation> path_deviation(const std::string& reference_dir, const std::string& run_dir) {
  const auto reference = paths_of(reference_dir);
  const auto run = paths_of(run_dir);
  std::vector<PathDeviation> out;
  for (const auto& [id, path] : run) {
    const auto ref = reference.find(id);
    if (ref == reference.end()) continue;
    PathDeviation dev;
    dev.id = id;
    const std::vector<double> d = distances_to_polyline(ref->second, path);
    summarise(d, dev.samples, dev.median_m, dev.p95_m, dev.max_m);
    const double start_height = ref->second.front().z();
    const auto cruise = std::find_if(path.begin(), path.end(), [&](const Eigen::Vector3d& p) {
      return p.z() >= start_height - kCruiseHeightToleranceM;
    });
    summarise(std::vector<double>(d.begin() + (cruise - path.begin()), d.end()), dev.cruise_samples,
              dev.cruise_median_m, dev.cruise_p95_m, dev.cruise_max_m);
    out.push_back(dev);
  }
  return out;
}

}  // namespace mpcde::analysis
