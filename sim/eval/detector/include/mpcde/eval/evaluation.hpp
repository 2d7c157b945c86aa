// Held-out evaluation on simulator renders. Counted drones are those the issue asks for: within
// max_distance_m, at least min_width_px wide and not mostly hidden. A detection is a true positive
// when it matches an unmatched counted drone at IoU >= match_iou (best score first), ignored when it
// instead overlaps an uncounted drone (far, small or hidden) at IoU >= ignore_iou, and a false
// positive otherwise; an unmatched counted drone is a false negative.
#pragma once

#include "mpcde/detector/box_detector.hpp"
#include "mpcde/detector/localization.hpp"
#include "mpcde/eval/scene_sampler.hpp"

#include <cstdint>
#include <vector>

namespace mpcde::detector {

struct EvaluationCriteria {
  double max_distance_m = 5.0;
  double min_width_px = 20;
  double match_iou = 0.5;
  double ignore_iou = 0.3;
};

struct EvaluationResult {
  int frames = 0;
  int counted_drones = 0;
  int true_positives = 0, false_positives = 0, false_negatives = 0;
  std::vector<double> position_errors_m;  // of the true positives, against the drone centre

  double precision() const;
  double recall() const;
  // The Q-quantile (0..1) of the position errors; NaN without any.
  double position_error_quantile(double q) const;
};

// Scores the detections of one frame (best first, as BoxDetector returns them) against its truth.
void score_frame(const std::vector<LocatedDrone>& detections, const sim::RgbFrame& frame, const Scene& scene,
                 const EvaluationCriteria& criteria, EvaluationResult& result);

// Renders IMAGES scenes of stream SEED (RGB and depth), detects and locates the drones in each as
// the module does, and scores them.
EvaluationResult evaluate(BoxDetector& detector, const LocalizerConfig& localizer, const SceneSpec& spec,
                          uint64_t seed, int images, const EvaluationCriteria& criteria);

}  // namespace mpcde::detector
