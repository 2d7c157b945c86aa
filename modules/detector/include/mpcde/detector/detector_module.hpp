// The detector's LCM shell: pairs each RGB image with the nearest depth image, finds the drones
// in it and publishes their boxes and world positions.
#pragma once

#include "mpcde/detector/box_detector.hpp"
#include "mpcde/detector/localization.hpp"
#include "mpcde/detector/nearest_in_time.hpp"

#include "mpcde/depth_image_t.hpp"
#include "mpcde/rgb_image_t.hpp"
#include "mpcde/runtime/module.hpp"
#include "mpcde/runtime/params.hpp"

#include <string>

namespace mpcde::detector {

struct Params {
  std::string model_path = committed_model_path();
  int input_size = 320;
  double score_threshold = 0.5;
  double nms_iou = 0.5;
  int threads = 1;
  std::string engine = BoxDetectorConfig{}.engine;
  double max_pair_gap_s = 0.07;  // one period of 15 Hz depth (67 ms), and a little more
  LocalizerConfig localizer;
  void declare(ParamSet& p);
};

class DetectorModule : public Module {
 public:
  using Params = detector::Params;
  // Loads the model: throws std::runtime_error when it cannot be used (see BoxDetector).
  DetectorModule(ModuleContext context, Params params);

 private:
  void on_depth(const depth_image_t& msg);
  void on_rgb(const rgb_image_t& msg);

  Params params_;
  BoxDetector boxes_;
  NearestInTime<depth_image_t> depth_images_;
};

}  // namespace mpcde::detector
