#include "mpcde/detector/detector_module.hpp"
#include "mpcde/eval/test_scene.hpp"

#include "mpcde/detection_list_t.hpp"
#include "mpcde/runtime/channels.hpp"
#include "mpcde/runtime/messages.hpp"

#include "mpcde/test_support/command.hpp"

#include <gtest/gtest.h>


using namespace mpcde;
using namespace mpcde::detector;

namespace {

camera_intrinsics_t intrinsics_message(const sim::Intrinsics& K) {
  return {K.width, K.height, K.fx, K.fy, K.cx, K.cy};
}

rgb_image_t rgb_message(int64_t utime, const SceneSpec& spec, const Scene& scene) {
  rgb_image_t msg{};
  msg.utime = utime;
  msg.intrinsics = intrinsics_message(sim::intrinsics_of(spec.camera, spec.rgb_width, spec.rgb_height));
  msg.camera_pose = to_pose(scene.camera_pose);
  msg.encoding = rgb_image_t::ENCODING_RGB8;
  set_array(msg.data, msg.num_bytes, render_rgb(spec, scene).rgb);
  return msg;
}

depth_image_t depth_message(int64_t utime, const SceneSpec& spec, const Scene& scene) {
  depth_image_t msg{};
  msg.utime = utime;
  msg.intrinsics = intrinsics_message(sim::intrinsics_of(spec.camera));
  msg.camera_pose = to_pose(scene.camera_pose);
  msg.min_range_m = float(spec.camera.min_range_m);
  msg.max_range_m = float(spec.camera.max_range_m);
  set_array(msg.depth_m, msg.num_pixels, render_depth(spec, scene, 11).depth_m);
  return msg;
}

template <class Msg>
void send(Bus& bus, const char* channel, const Msg& msg) {
  bus.lcm().publish(channel, &msg);
}

struct DetectionsHeard {
  std::vector<detection_list_t> lists;
  void on(const lcm::ReceiveBuffer*, const std::string&, const detection_list_t* msg) { lists.push_back(*msg); }
};

struct Fixture {
  SceneSpec spec;
  Scene scene = fixtures::one_drone_ahead();
  Bus bus{"memq://"};
  DetectorModule detector{{bus, 1}, Params{}};
  DetectionsHeard heard;
  Fixture() { bus.lcm().subscribe(channels::kDetections, &DetectionsHeard::on, &heard); }
};

}  // namespace

TEST(DetectorModule, PublishesTheLocatedDroneOfAPairedFrame) {
  Fixture f;
  send(f.bus, channels::kDepth, depth_message(1'000'000, f.spec, f.scene));
  send(f.bus, channels::kDepth, depth_message(1'066'000, f.spec, f.scene));
  send(f.bus, channels::kRgb, rgb_message(1'040'000, f.spec, f.scene));
  f.bus.drain();
  EXPECT_EQ(f.detector.status().messages_rejected, 0);
  ASSERT_EQ(f.heard.lists.size(), 1u);
  const detection_list_t& list = f.heard.lists[0];
  EXPECT_EQ(list.utime, 1'040'000);  // the image's capture time
  EXPECT_NEAR((to_isometry(list.camera_pose).translation() - f.scene.camera_pose.translation()).norm(), 0, 1e-9);
  ASSERT_EQ(list.num_detections, 1);
  const detection_t& d = list.detections[0];
  const Eigen::Vector3d position(d.position[0], d.position[1], d.position[2]);
  EXPECT_LT((position - f.scene.drones[0].pose.translation()).norm(), 0.3);
  EXPECT_GT(d.score, 0.5f);
  EXPECT_GT(d.depth_m, 2.0f);
  const Eigen::Matrix3d covariance = Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(d.position_covariance);
  EXPECT_TRUE(covariance.isApprox(covariance.transpose()));
  EXPECT_GT(covariance.determinant(), 0);
}

TEST(DetectorModule, MalformedImagesAreRejectedAndCounted) {
  Fixture f;
  send(f.bus, channels::kDepth, depth_message(1'000'000, f.spec, f.scene));
  const rgb_image_t good = rgb_message(1'000'000, f.spec, f.scene);

  rgb_image_t short_data = good;
  set_array(short_data.data, short_data.num_bytes, std::vector<uint8_t>(good.data.begin(), good.data.end() - 3));
  rgb_image_t unknown_encoding = good;
  unknown_encoding.encoding = 7;
  rgb_image_t zero_size = good;
  zero_size.intrinsics.width = zero_size.intrinsics.height = 0;
  set_array(zero_size.data, zero_size.num_bytes, {});
  depth_image_t wrong_depth = depth_message(1'000'000, f.spec, f.scene);
  wrong_depth.intrinsics.width = 80;

  for (const rgb_image_t* bad : {&short_data, &unknown_encoding, &zero_size}) send(f.bus, channels::kRgb, *bad);
  send(f.bus, channels::kDepth, wrong_depth);
  f.bus.drain();
  EXPECT_EQ(f.detector.status().messages_rejected, 4);
  EXPECT_NE(f.detector.status().last_error.find("DEPTH: depth image of 80 x 120 with 19200 pixels"),
            std::string::npos)
      << f.detector.status().last_error;
  EXPECT_TRUE(f.heard.lists.empty());

  send(f.bus, channels::kRgb, good);  // still working
  f.bus.drain();
  EXPECT_EQ(f.heard.lists.size(), 1u);
}

TEST(DetectorModule, AnImageWithoutADepthImageNearItIsSkippedWithAWarning) {
  Fixture f;
  send(f.bus, channels::kDepth, depth_message(1'000'000, f.spec, f.scene));
  send(f.bus, channels::kRgb, rgb_message(1'080'000, f.spec, f.scene));  // 80 ms later
  f.bus.drain();
  EXPECT_TRUE(f.heard.lists.empty());
  EXPECT_EQ(f.detector.status().warnings, 1);
  EXPECT_EQ(f.detector.status().messages_rejected, 0);
}

TEST(DetectorModule, ABadModelFailsAtStart) {
  Bus bus("memq://");
  Params params;
  params.model_path = "/nonexistent.onnx";
  EXPECT_THROW(DetectorModule({bus, 1}, params), std::runtime_error);

  // The process prints the reason and exits 2.
  const auto [exit_code, output] = mpcde::testing::run_command(
      std::string(MPCDE_DETECTOR_BIN) + " --drone 1 --lcm-url memq:// --set model_path=/nonexistent.onnx");
  EXPECT_EQ(exit_code, 2);
  EXPECT_NE(output.find("detector: detector model '/nonexistent.onnx': no such file"), std::string::npos) << output;
}
