#include "mpcde/detector/detector_module.hpp"

#include "mpcde/detection_list_t.hpp"
#include "mpcde/runtime/channels.hpp"
#include "mpcde/runtime/messages.hpp"

#include <cmath>

namespace mpcde::detector {
namespace {

// Depth images kept for pairing: half a second at 15 Hz.
constexpr std::size_t kDepthImagesKept = 8;

BoxDetectorConfig box_detector_config(const Params& p) {
  return BoxDetectorConfig{p.model_path, p.input_size, p.score_threshold, p.nms_iou, p.threads, p.engine};
}

bool usable(const camera_intrinsics_t& k) {
  return k.width > 0 && k.height > 0 && std::isfinite(k.fx) && k.fx > 0 && std::isfinite(k.fy) && k.fy > 0 &&
         std::isfinite(k.cx) && std::isfinite(k.cy);
}

void check_pose(const pose_t& pose) {
  if (!is_usable_pose(pose)) {
    throw BadInput("non-finite camera pose or non-unit orientation");
  }
}

detection_t to_message(const LocatedDrone& drone) {
  detection_t d{};
  d.box_min[0] = drone.box.u_min;
  d.box_min[1] = drone.box.v_min;
  d.box_max[0] = drone.box.u_max;
  d.box_max[1] = drone.box.v_max;
  d.score = drone.box.score;
  d.class_id = drone.box.class_id;
  d.depth_m = drone.depth_m;
  for (int i = 0; i < 3; ++i) {
    d.position[i] = drone.position[i];
    for (int j = 0; j < 3; ++j) d.position_covariance[3 * i + j] = drone.covariance(i, j);
  }
  return d;
}

}  // namespace

void Params::declare(ParamSet& p) {
  p.add("model_path", model_path, {},
        "ONNX detector with one output [1, 4 + classes, N] (YOLOv8 / YOLO11 export); default: the committed model");
  p.add("input_size", input_size, "px", 32, 4096, "side of the model's square, letterboxed input");
  p.add("score_threshold", score_threshold, "", 0, 1, "best class score a box needs");
  p.add("nms_iou", nms_iou, "", 0, 1, "a box overlapping a better one of its class more than this is dropped");
  p.add("engine", engine, {"portable", "opencv"},
        "portable: the same boxes on every x86-64 CPU (plain conv nets); opencv: OpenCV DNN, any operator, CPU-dependent");
  p.add("threads", threads, "", 0, 64, "OpenCV inference threads, one setting per process (0: all cores; engine opencv)");
  p.add("max_pair_gap_s", max_pair_gap_s, "s", 0, 1,
        "largest capture time difference of an RGB image and the depth image it is paired with");
  p.add("body_half_depth_m", localizer.body_half_depth_m, "m", 0, 1,
        "added along the ray to the depth, which hits the near side of the drone, not its centre");
  p.add("lateral_sigma_m", localizer.lateral_sigma_m, "m", 0, 10,
        "position standard deviation across the ray c + d k / f: c (box centre off the drone centre)");
  p.add("lateral_sigma_px", localizer.lateral_sigma_px, "px", 0, 100,
        "position standard deviation across the ray c + d k / f: k (box centre error)");
  p.add("depth_sigma_m", localizer.depth_sigma_m, "m", 0, 10, "position standard deviation along the ray a + b d^2: a");
  p.add("depth_sigma_per_m2", localizer.depth_sigma_per_m2, "1/m", 0, 10,
        "position standard deviation along the ray a + b d^2: b");
}

DetectorModule::DetectorModule(ModuleContext context, Params params)
    : Module("detector", context),
      params_(std::move(params)),
      boxes_(box_detector_config(params_)),
      depth_images_(kDepthImagesKept) {
  subscribe(channels::kDepth, &DetectorModule::on_depth);
  subscribe(channels::kRgb, &DetectorModule::on_rgb);
}

void DetectorModule::on_depth(const depth_image_t& msg) {
  const camera_intrinsics_t& k = msg.intrinsics;
  if (k.width <= 0 || k.height <= 0 || int64_t(k.width) * k.height != msg.num_pixels) {
    throw BadInput("depth image of " + std::to_string(k.width) + " x " + std::to_string(k.height) + " with " +
                   std::to_string(msg.num_pixels) + " pixels");
  }
  depth_images_.push(msg.utime, msg);
}

void DetectorModule::on_rgb(const rgb_image_t& msg) {
  const camera_intrinsics_t& k = msg.intrinsics;
  if (!usable(k)) throw BadInput("RGB image of zero size or with unusable intrinsics");
  if (msg.encoding != rgb_image_t::ENCODING_RGB8 && msg.encoding != rgb_image_t::ENCODING_BGR8) {
    throw BadInput("unknown RGB encoding " + std::to_string(msg.encoding));
  }
  if (int64_t(k.width) * k.height * 3 != msg.num_bytes) {
    throw BadInput("RGB image of " + std::to_string(k.width) + " x " + std::to_string(k.height) + " with " +
                   std::to_string(msg.num_bytes) + " bytes, not width * height * 3");
  }
  check_pose(msg.camera_pose);
  const depth_image_t* depth = depth_images_.nearest(msg.utime, seconds_to_utime(params_.max_pair_gap_s));
  if (!depth) {
    warn("no depth image within " + std::to_string(std::lround(params_.max_pair_gap_s * 1e3)) +
         " ms of the RGB image; frame skipped");
    return;
  }
  const std::vector<ImageBox> boxes =
      boxes_.detect({msg.data.data(), k.width, k.height, msg.encoding == rgb_image_t::ENCODING_BGR8});
  const std::vector<LocatedDrone> drones =
      locate_all(boxes, {k.width, k.height, k.fx, k.fy, k.cx, k.cy},
                 {depth->depth_m.data(), depth->intrinsics.width, depth->intrinsics.height},
                 to_isometry(msg.camera_pose), params_.localizer);

  detection_list_t out{};
  out.utime = msg.utime;
  out.camera_pose = msg.camera_pose;
  std::vector<detection_t> detections;
  for (const LocatedDrone& drone : drones) detections.push_back(to_message(drone));
  set_array(out.detections, out.num_detections, std::move(detections));
  publish(channels::kDetections, out);
}

}  // namespace mpcde::detector
