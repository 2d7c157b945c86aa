// How far one run's paths lie from another's, drone by drone (`mpcde-log paths`): what a change
// that should not change the flight (a bridge, a build, a CPU) did to it.
#pragma once

#include <Eigen/Core>

#include <string>
#include <vector>

namespace mpcde::analysis {

// The distance from each point of PATH to the polyline through REFERENCE (at least one point).
std::vector<double> distances_to_polyline(const std::vector<Eigen::Vector3d>& reference,
                                          const std::vector<Eigen::Vector3d>& path);

struct PathDeviation {
  int id = 0;
  int samples = 0;       // the run's truth samples compared
  double median_m = 0, p95_m = 0, max_m = 0;
  // The same from the first sample at which the drone is within 0.1 m of the height the
  // reference starts at (a takeoff from the ground left out); samples 0 if it never is.
  int cruise_samples = 0;
  double cruise_median_m = 0, cruise_p95_m = 0, cruise_max_m = 0;
};

// Every drone in both runs' logs (RUN_DIR/run.lcmlog, WORLD/WORLD_TRUTH), ascending by id.
// Throws AnalysisError when a log cannot be read or holds no truth.
std::vector<PathDeviation> path_deviation(const std::string& reference_dir, const std::string& run_dir);

}  // namespace mpcde::analysis
