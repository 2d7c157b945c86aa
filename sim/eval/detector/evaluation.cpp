#include "mpcde/eval/evaluation.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace mpcde::detector {
namespace {

ImageBox box_of(const sim::DroneBox& b) {
  return ImageBox{float(b.u_min), float(b.v_min), float(b.u_max), float(b.v_max), 1, 0};
}

bool counted(const sim::DroneBox& b, const EvaluationCriteria& c) {
  return b.distance_m <= c.max_distance_m && b.u_max - b.u_min >= c.min_width_px && !mostly_hidden(b);
}

}  // namespace

double EvaluationResult::precision() const {
  const int claimed = true_positives + false_positives;
  return claimed ? double(true_positives) / claimed : 1.0;
}

double EvaluationResult::recall() const {
  return counted_drones ? double(true_positives) / counted_drones : 1.0;
}

double EvaluationResult::position_error_quantile(double q) const {
  if (position_errors_m.empty()) return std::numeric_limits<double>::quiet_NaN();
  std::vector<double> sorted = position_errors_m;
  const auto k = sorted.begin() + std::ptrdiff_t(std::clamp(q, 0.0, 1.0) * double(sorted.size() - 1) + 0.5);
  std::nth_element(sorted.begin(), k, sorted.end());
  return *k;
}

void score_frame(const std::vector<LocatedDrone>& detections, const sim::RgbFrame& frame, const Scene& scene,
                 const EvaluationCriteria& criteria, EvaluationResult& result) {
  ++result.frames;
  std::vector<bool> is_counted, matched(frame.drones.size(), false);
  for (const sim::DroneBox& b : frame.drones) is_counted.push_back(counted(b, criteria));
  for (const LocatedDrone& detection : detections) {
    int best = -1;
    double best_iou = criteria.match_iou, ignore_overlap = 0;
    for (std::size_t k = 0; k < frame.drones.size(); ++k) {
      const double overlap = iou(detection.box, box_of(frame.drones[k]));
      if (!is_counted[k]) {
        ignore_overlap = std::max(ignore_overlap, overlap);
      } else if (!matched[k] && overlap >= best_iou) {
        best = int(k);
        best_iou = overlap;
      }
    }
    if (best >= 0) {
      matched[best] = true;
      ++result.true_positives;
      const Eigen::Vector3d truth = body_of(scene, frame.drones[best]).pose.translation();
      result.position_errors_m.push_back((detection.position - truth).norm());
    } else if (ignore_overlap < criteria.ignore_iou) {
      ++result.false_positives;
    }
  }
  for (std::size_t k = 0; k < frame.drones.size(); ++k) {
    if (!is_counted[k]) continue;
    ++result.counted_drones;
    if (!matched[k]) ++result.false_negatives;
  }
}

EvaluationResult evaluate(BoxDetector& detector, const LocalizerConfig& localizer, const SceneSpec& spec,
                          uint64_t seed, int images, const EvaluationCriteria& criteria) {
  const sim::Intrinsics K = sim::intrinsics_of(spec.camera, spec.rgb_width, spec.rgb_height);
  const PinholeIntrinsics rgb{K.width, K.height, K.fx, K.fy, K.cx, K.cy};
  EvaluationResult result;
  for (int i = 0; i < images; ++i) {
    const Scene scene = sample_scene(spec, seed, i);
    const sim::RgbFrame frame = render_rgb(spec, scene);
    const sim::DepthFrame depth = render_depth(spec, scene, seed ^ uint64_t(i));
    const std::vector<ImageBox> boxes = detector.detect({frame.rgb.data(), frame.width, frame.height});
    const std::vector<LocatedDrone> located =
        locate_all(boxes, rgb, {depth.depth_m.data(), depth.width, depth.height}, scene.camera_pose, localizer);
    score_frame(located, frame, scene, criteria, result);
  }
  return result;
}

}  // namespace mpcde::detector
