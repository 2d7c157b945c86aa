#include "mpcde/detector/box_detector.hpp"
#include "mpcde/eval/evaluation.hpp"
#include "mpcde/detector/localization.hpp"
#include "mpcde/eval/test_scene.hpp"
#include "mpcde/eval/scene_sampler.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <thread>

namespace mpcde::detector {
namespace {

BoxDetectorConfig committed() {
  BoxDetectorConfig config;
  config.model_path = committed_model_path();
  return config;
}

// The message of the std::runtime_error that constructing a detector with CONFIG throws.
std::string load_error(const BoxDetectorConfig& config) {
  try {
    BoxDetector detector(config);
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "(no error)";
}

const sim::DroneBox& only_drone(const sim::RgbFrame& frame) {
  EXPECT_EQ(frame.drones.size(), 1u);
  return frame.drones.at(0);
}

ImageBox box_of(const sim::DroneBox& b) {
  return {float(b.u_min), float(b.v_min), float(b.u_max), float(b.v_max), 1, 0};
}

TEST(BoxDetector, MissingUnreadableAndMisshapenModelsFailWithTheirName) {
  BoxDetectorConfig config = committed();
  config.model_path = "/nonexistent/model.onnx";
  EXPECT_EQ(load_error(config), "detector model '/nonexistent/model.onnx': no such file");

  const auto garbage = std::filesystem::temp_directory_path() / "mpcde_detector_garbage.onnx";
  std::ofstream(garbage) << "not a model";
  config.model_path = garbage.string();
  EXPECT_NE(load_error(config).find("'" + garbage.string() + "': not a readable ONNX model"), std::string::npos);

  config.model_path = MPCDE_DETECTOR_TEST_DATA "/wrong_layout.onnx";
  EXPECT_NE(load_error(config).find("output [1, 5, 40, 40] is not [1, 4 + classes, N]"), std::string::npos)
      << load_error(config);

  config = committed();
  config.input_size = 416;  // the committed model is exported for 320
  EXPECT_NE(load_error(config).find("does not run on a 416 x 416 input"), std::string::npos) << load_error(config);
  config.engine = "opencv";
  EXPECT_NE(load_error(config).find("does not run on a 416 x 416 input"), std::string::npos) << load_error(config);

  config = committed();
  config.engine = "tensorrt";
  EXPECT_EQ(load_error(config), "detector engine 'tensorrt' is neither portable nor opencv");
}

// The portable engine finds OpenCV's boxes: same boxes, same scores to their last digits.
TEST(BoxDetector, BothEnginesFindTheSameBoxesOnHeldOutScenes) {
  BoxDetector portable(committed());
  BoxDetectorConfig config = committed();
  config.engine = "opencv";
  BoxDetector opencv(config);
  const SceneSpec spec;
  int boxes_seen = 0;
  for (int k = 0; k < 40; ++k) {
    const sim::RgbFrame frame = render_rgb(spec, sample_scene(spec, 4242, k));
    const auto a = portable.detect({frame.rgb.data(), frame.width, frame.height});
    const auto b = opencv.detect({frame.rgb.data(), frame.width, frame.height});
    ASSERT_EQ(a.size(), b.size()) << "scene " << k;
    for (std::size_t i = 0; i < a.size(); ++i) {
      EXPECT_GT(iou(a[i], b[i]), 0.999) << "scene " << k;
      EXPECT_NEAR(a[i].score, b[i].score, 1e-5) << "scene " << k;
    }
    boxes_seen += int(a.size());
  }
  EXPECT_GT(boxes_seen, 30);
}

TEST(BoxDetector, CommittedModelFindsAndLocatesARenderedDrone) {
  const SceneSpec spec;
  const Scene scene = fixtures::one_drone_ahead();
  const sim::RgbFrame frame = render_rgb(spec, scene);
  const sim::DepthFrame depth = render_depth(spec, scene, 7);
  const sim::DroneBox& truth = only_drone(frame);

  BoxDetector detector(committed());
  EXPECT_EQ(detector.num_classes(), 1);
  const std::vector<ImageBox> boxes = detector.detect({frame.rgb.data(), frame.width, frame.height});
  ASSERT_EQ(boxes.size(), 1u);
  EXPECT_GT(iou(boxes[0], box_of(truth)), 0.5);
  EXPECT_EQ(boxes[0].class_id, 0);

  const sim::Intrinsics K = sim::intrinsics_of(spec.camera, frame.width, frame.height);
  const auto located = locate(boxes[0], {K.width, K.height, K.fx, K.fy, K.cx, K.cy},
                              {depth.depth_m.data(), depth.width, depth.height}, scene.camera_pose, {});
  ASSERT_TRUE(located);
  EXPECT_LT((located->position - scene.drones[0].pose.translation()).norm(), 0.3);

  // The same image in BGR order finds the same box.
  std::vector<uint8_t> bgr = frame.rgb;
  for (std::size_t k = 0; k < bgr.size(); k += 3) std::swap(bgr[k], bgr[k + 2]);
  const std::vector<ImageBox> again = detector.detect({bgr.data(), frame.width, frame.height, true});
  ASSERT_EQ(again.size(), 1u);
  EXPECT_NEAR(again[0].u_min, boxes[0].u_min, 1e-3);
  EXPECT_NEAR(again[0].score, boxes[0].score, 1e-5);
}

TEST(BoxDetector, LetterboxesOtherImageSizesIntoItsInput) {
  SceneSpec spec;
  spec.rgb_width = 640;  // scaled by one half into the 320 x 320 input
  spec.rgb_height = 480;
  const sim::RgbFrame frame = render_rgb(spec, fixtures::one_drone_ahead());
  BoxDetector detector(committed());
  const std::vector<ImageBox> boxes = detector.detect({frame.rgb.data(), frame.width, frame.height});
  ASSERT_EQ(boxes.size(), 1u);
  EXPECT_GT(iou(boxes[0], box_of(only_drone(frame))), 0.5);
}

// The portable engine's input keeps the letterbox's grey bands from frame to frame; images
// placed otherwise in turn (bands above and below, then beside, then above and below again) each
// give exactly what a detector that saw nothing before gives: every candidate box, down to faint
// ones all over the image. The fresh detector runs on a thread of its own: on this one it would
// share the first's input (nets of one model share a frame per thread).
TEST(BoxDetector, ImagesLetterboxedOtherwiseInTurnGiveWhatAFreshDetectorGives) {
  BoxDetectorConfig config = committed();
  config.score_threshold = 1e-4;
  config.nms_iou = 1;
  SceneSpec wide, tall;
  tall.rgb_width = 240;
  tall.rgb_height = 320;
  const sim::RgbFrame frames[] = {render_rgb(wide, fixtures::one_drone_ahead()),
                                  render_rgb(tall, fixtures::one_drone_ahead()),
                                  render_rgb(wide, sample_scene(wide, 4242, 3))};
  BoxDetector in_turn(config);
  int boxes_seen = 0;
  for (const sim::RgbFrame& frame : frames) {
    const auto got = in_turn.detect({frame.rgb.data(), frame.width, frame.height});
    std::vector<ImageBox> want;
    std::thread([&] { want = BoxDetector(config).detect({frame.rgb.data(), frame.width, frame.height}); }).join();
    ASSERT_EQ(got.size(), want.size()) << frame.width << " x " << frame.height;
    for (std::size_t i = 0; i < got.size(); ++i) {
      EXPECT_EQ(got[i].score, want[i].score);
      EXPECT_EQ(got[i].u_min, want[i].u_min);
      EXPECT_EQ(got[i].v_max, want[i].v_max);
    }
    boxes_seen += int(got.size());
  }
  EXPECT_GT(boxes_seen, 100);
}

// A small held-out set (a scene stream training never draws from): the bar.
TEST(BoxDetector, HeldOutPrecisionAndRecallOfNearDrones) {
  BoxDetector detector(committed());
  const EvaluationResult r = evaluate(detector, {}, SceneSpec{}, 4242, 100, {});
  EXPECT_GE(r.counted_drones, 80);
  EXPECT_GE(r.precision(), 0.95) << r.false_positives << " false positives";
  EXPECT_GE(r.recall(), 0.95) << r.false_negatives << " missed of " << r.counted_drones;
  EXPECT_LT(r.position_error_quantile(0.5), 0.15);
}

}  // namespace
}  // namespace mpcde::detector
