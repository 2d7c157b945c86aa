// Every message type survives encode -> decode -> encode byte for byte, refuses truncated input,
// and is covered here (the test counts the .lcm files).
#include "mpcde/runtime/messages.hpp"

#include "mpcde/camera_intrinsics_t.hpp"
#include "mpcde/procman_status_t.hpp"
#include "mpcde/depth_image_t.hpp"
#include "mpcde/detection_list_t.hpp"
#include "mpcde/drone_truth_t.hpp"
#include "mpcde/flight_command_t.hpp"
#include "mpcde/flight_setpoint_t.hpp"
#include "mpcde/local_map_t.hpp"
#include "mpcde/mission_v3_t.hpp"
#include "mpcde/module_status_t.hpp"
#include "mpcde/obstacle_t.hpp"
#include "mpcde/odometry_t.hpp"
#include "mpcde/offboard_state_t.hpp"
#include "mpcde/polynomial_trajectory_t.hpp"
#include "mpcde/pose_t.hpp"
#include "mpcde/process_status_t.hpp"
#include "mpcde/procman_order_t.hpp"
#include "mpcde/replan_request_t.hpp"
#include "mpcde/rgb_image_t.hpp"
#include "mpcde/shared_trajectory_t.hpp"
#include "mpcde/track_list_t.hpp"
#include "mpcde/world_obstacles_t.hpp"
#include "mpcde/world_truth_t.hpp"
#include "mpcde/yaw_plan_t.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <limits>
#include <set>

using namespace mpcde;

namespace {

std::set<std::string> covered;

// Encodes MSG, decodes it into a fresh T, re-encodes, and compares the bytes.
template <class T>
T round_trip(const T& msg) {
  covered.insert(T::getTypeName());
  std::vector<uint8_t> bytes(msg.getEncodedSize());
  EXPECT_EQ(msg.encode(bytes.data(), 0, int(bytes.size())), int(bytes.size()));
  T decoded;
  EXPECT_EQ(decoded.decode(bytes.data(), 0, int(bytes.size())), int(bytes.size()));
  std::vector<uint8_t> again(decoded.getEncodedSize());
  decoded.encode(again.data(), 0, int(again.size()));
  EXPECT_EQ(bytes, again) << T::getTypeName();
  T truncated;
  EXPECT_LT(truncated.decode(bytes.data(), 0, int(bytes.size()) - 1), 0) << T::getTypeName();
  return decoded;
}

// A nested type is encoded without the fingerprint; check it through its own codec.
template <class T>
T nested_round_trip(const T& msg) {
  covered.insert(T::getTypeName());
  std::vector<uint8_t> bytes(msg._getEncodedSizeNoHash());
  msg._encodeNoHash(bytes.data(), 0, int(bytes.size()));
  T decoded;
  EXPECT_EQ(decoded._decodeNoHash(bytes.data(), 0, int(bytes.size())), int(bytes.size()));
  std::vector<uint8_t> again(bytes.size());
  decoded._encodeNoHash(again.data(), 0, int(again.size()));
  EXPECT_EQ(bytes, again) << T::getTypeName();
  return decoded;
}

pose_t sample_pose() { return make_pose({1.0, -2.0, 1.2}, Eigen::Quaterniond(0.9, 0.1, 0.2, 0.3)); }

camera_intrinsics_t sample_intrinsics() {
  camera_intrinsics_t k{};
  k.width = 4;
  k.height = 2;
  k.fx = k.fy = 87.3;
  k.cx = 2.0;
  k.cy = 1.0;
  return k;
}

polynomial_trajectory_t sample_trajectory() {
  polynomial_trajectory_t traj{};
  traj.utime = 11;
  traj.start_utime = 12;
  traj.trajectory_id = 13;
  std::vector<trajectory_piece_t> pieces(2);
  for (int p = 0; p < 2; ++p) {
    pieces[p].duration_s = 0.5 + p;
    for (int a = 0; a < 3; ++a) {
      for (int j = 0; j < 6; ++j) pieces[p].coefficients[a][j] = p + 0.1 * a + 0.01 * j;
    }
  }
  set_array(traj.pieces, traj.num_pieces, pieces);
  return traj;
}

void sensor_types() {
  nested_round_trip(sample_pose());
  nested_round_trip(sample_intrinsics());

  depth_image_t depth{};
  depth.utime = 1;
  depth.intrinsics = sample_intrinsics();
  depth.camera_pose = sample_pose();
  depth.min_range_m = 0.3f;
  depth.max_range_m = 5.0f;
  set_array(depth.depth_m, depth.num_pixels, {0.5f, 1.0f, 0.0f, 4.9f, 2.0f, 3.0f, 1.5f, 2.5f});
  EXPECT_FLOAT_EQ(round_trip(depth).depth_m[3], 4.9f);

  rgb_image_t rgb{};
  rgb.utime = 2;
  rgb.intrinsics = sample_intrinsics();
  rgb.camera_pose = sample_pose();
  rgb.encoding = rgb_image_t::ENCODING_RGB8;
  set_array(rgb.data, rgb.num_bytes, std::vector<uint8_t>(24, 200));
  EXPECT_EQ(round_trip(rgb).data.size(), 24u);

  odometry_t odom{};
  odom.utime = 3;
  odom.pose = sample_pose();
  odom.velocity[0] = 0.7;
  odom.position_covariance[8] = 0.01;
  EXPECT_DOUBLE_EQ(round_trip(odom).pose.position[2], 1.2);
}

void perception_types() {
  local_map_t map{};
  map.utime = 4;
  map.resolution_m = 0.1;
  map.size[0] = 2;
  map.size[1] = 2;
  map.size[2] = 1;
  set_array(map.run_length, map.num_runs, {1, 3});
  map.run_state = {local_map_t::CELL_OCCUPIED, local_map_t::CELL_FREE};
  EXPECT_EQ(round_trip(map).run_state[0], local_map_t::CELL_OCCUPIED);

  detection_t det{};
  det.box_min[0] = 10;
  det.box_max[1] = 40;
  det.score = 0.9f;
  det.position[1] = 3.0;
  det.position_covariance[4] = 0.02;
  detection_list_t dets{};
  dets.utime = 5;
  dets.camera_pose = sample_pose();
  set_array(dets.detections, dets.num_detections, {det, det});
  EXPECT_DOUBLE_EQ(round_trip(dets).detections[1].position[1], 3.0);
  nested_round_trip(det);

  track_t track{};
  track.id = 7;
  track.status = track_t::STATUS_UNSEEN;
  track.covariance[35] = 0.5;
  track.last_seen_utime = 99;
  track_list_t tracks{};
  tracks.utime = 6;
  set_array(tracks.tracks, tracks.num_tracks, {track});
  EXPECT_EQ(round_trip(tracks).tracks[0].status, track_t::STATUS_UNSEEN);
  nested_round_trip(track);
}

void planning_types() {
  yaw_plan_t plan{};
  plan.utime = 7;
  plan.mode = yaw_plan_t::MODE_EXPLORING;
  plan.step_s = 0.1;
  set_array(plan.yaw, plan.num_steps, {0.0, 0.1, 0.2});
  plan.yaw_rate = {1.0, 1.0, 1.0};
  EXPECT_DOUBLE_EQ(round_trip(plan).yaw[2], 0.2);

  replan_request_t request{};
  request.utime = 8;
  request.reasons = replan_request_t::REASON_SAFETY_MARGIN | replan_request_t::REASON_NEIGHBOUR_CLOSE;
  EXPECT_EQ(round_trip(request).reasons, 3);

  const polynomial_trajectory_t traj = sample_trajectory();
  EXPECT_DOUBLE_EQ(round_trip(traj).pieces[1].coefficients[2][5], 1.25);
  nested_round_trip(traj.pieces[0]);

  shared_trajectory_t shared{};
  shared.utime = 9;
  shared.sender_id = 4;
  shared.trajectory = traj;
  EXPECT_EQ(round_trip(shared).trajectory.num_pieces, 2);

  flight_setpoint_t setpoint{};
  setpoint.utime = 10;
  setpoint.jerk[2] = -0.5;
  setpoint.yaw = 3.1;
  setpoint.mode = flight_setpoint_t::MODE_BRAKE;
  EXPECT_DOUBLE_EQ(round_trip(setpoint).jerk[2], -0.5);

  mission_v3_t mission{};
  mission.utime = 11;
  mission.goal[0] = 10.0;
  mission.max_velocity_mps = 1.0;
  mission.has_geofence = true;
  mission.geofence_min[1] = -9.5;
  mission.geofence_max[2] = 3.0;
  const mission_v3_t back = round_trip(mission);
  EXPECT_DOUBLE_EQ(back.goal[0], 10.0);
  EXPECT_TRUE(back.has_geofence);
  EXPECT_DOUBLE_EQ(back.geofence_min[1], -9.5);
  EXPECT_DOUBLE_EQ(back.geofence_max[2], 3.0);
}

void supervision_and_world_types() {
  module_status_t status{};
  status.utime = 11;
  status.module = "depth_mapper";
  status.messages_rejected = 3;
  status.last_error = "DEPTH: wrong size";
  EXPECT_EQ(round_trip(status).last_error, "DEPTH: wrong size");

  process_status_t proc{};
  proc.name = "tracker";
  proc.group = "perception";
  proc.state = process_status_t::STATE_BACKOFF;
  proc.exit_code = -9;
  proc.rss_bytes = 1 << 20;
  procman_status_t deputy{};
  deputy.utime = 12;
  deputy.deputy = "drone1";
  set_array(deputy.commands, deputy.num_commands, {proc});
  EXPECT_EQ(round_trip(deputy).commands[0].exit_code, -9);
  nested_round_trip(proc);

  procman_order_t order{};
  order.utime = 13;
  order.action = procman_order_t::ACTION_RESTART;
  order.target = "perception";
  EXPECT_EQ(round_trip(order).target, "perception");

  drone_truth_t drone{};
  drone.id = 2;
  drone.pose = sample_pose();
  drone.collided = true;
  world_truth_t truth{};
  truth.utime = 14;
  set_array(truth.drones, truth.num_drones, {drone});
  EXPECT_TRUE(round_trip(truth).drones[0].collided);
  nested_round_trip(drone);

  obstacle_t pillar{};
  pillar.shape = obstacle_t::SHAPE_CYLINDER;
  pillar.z_max = 3.0;
  pillar.radius = 0.3;
  obstacle_t wall{};
  wall.shape = obstacle_t::SHAPE_POLYGON;
  set_array(wall.vertex_x, wall.num_vertices, {0.0, 1.0, 1.0});
  wall.vertex_y = {0.0, 0.0, 1.0};
  world_obstacles_t world{};
  world.utime = 15;
  world.bounds_max[2] = 3.0;
  set_array(world.obstacles, world.num_obstacles, {pillar, wall});
  EXPECT_EQ(round_trip(world).obstacles[1].num_vertices, 3);
  nested_round_trip(wall);

  offboard_state_t state{};
  state.utime = 16;
  state.state = "hold";
  state.reason = "the planner's setpoints are stale";
  state.vehicle_armed = true;
  state.vehicle_custom_mode = 6 << 16;
  state.battery_percent = -1;
  const offboard_state_t state_back = round_trip(state);
  EXPECT_EQ(state_back.reason, state.reason);
  EXPECT_EQ(state_back.vehicle_custom_mode, 6 << 16);
  EXPECT_EQ(state_back.battery_percent, -1);

  flight_command_t land{};
  land.utime = 17;
  land.command = flight_command_t::COMMAND_LAND;
  EXPECT_EQ(round_trip(land).command, flight_command_t::COMMAND_LAND);
}

}  // namespace

TEST(MessageRoundTrip, SensorTypes) { sensor_types(); }
TEST(MessageRoundTrip, PerceptionTypes) { perception_types(); }
TEST(MessageRoundTrip, PlanningTypes) { planning_types(); }
TEST(MessageRoundTrip, SupervisionAndWorldTypes) { supervision_and_world_types(); }

TEST(MessageRoundTrip, EveryLcmFileIsCovered) {
  // ctest runs each test in its own process: run every group here too, then compare.
  sensor_types();
  perception_types();
  planning_types();
  supervision_and_world_types();
  std::set<std::string> declared;
  for (const auto& entry : std::filesystem::directory_iterator(MPCDE_LCMTYPES_DIR)) {
    if (entry.path().extension() == ".lcm") declared.insert(entry.path().stem().string());
  }
  EXPECT_EQ(declared, covered);
}

namespace {

// The shape of code that met the aliasing trap: decode into a value-initialised message and read
// a double. Without -fno-strict-aliasing, g++ -O2 returns the 0 the message held before decode().
__attribute__((noinline)) double decoded_z(const std::vector<uint8_t>& bytes) {
  flight_setpoint_t msg{};
  if (msg.decode(bytes.data(), 0, int(bytes.size())) < 0) return -1;
  return msg.position[2];
}

}  // namespace

TEST(MessageDecode, DecodedDoublesSurviveTheOptimiser) {
  flight_setpoint_t setpoint{};
  setpoint.position[2] = 1.5;
  std::vector<uint8_t> bytes(setpoint.getEncodedSize());
  setpoint.encode(bytes.data(), 0, int(bytes.size()));
  EXPECT_DOUBLE_EQ(decoded_z(bytes), 1.5);
}

namespace {

// Every string of MSG (given by its text, each distinct) with its length field set to each value
// a decoder must refuse: decode() returns an error and throws nothing.
template <class T>
void refuses_bad_string_lengths(const T& msg, const std::vector<std::string>& strings) {
  std::vector<uint8_t> bytes(msg.getEncodedSize());
  msg.encode(bytes.data(), 0, int(bytes.size()));
  for (const std::string& text : strings) {
    // On the wire: a big-endian int32 length (the text and its NUL), then the text.
    const auto at = std::search(bytes.begin(), bytes.end(), text.begin(), text.end());
    ASSERT_NE(at, bytes.end()) << text;
    const std::size_t length_at = std::size_t(at - bytes.begin()) - 4;
    for (const int32_t bad : {0, -1, -1000, std::numeric_limits<int32_t>::min(), int32_t(bytes.size())}) {
      std::vector<uint8_t> corrupt = bytes;
      for (int b = 0; b < 4; ++b) corrupt[length_at + b] = uint8_t(uint32_t(bad) >> (24 - 8 * b));
      T decoded;
      int result = 0;
      EXPECT_NO_THROW(result = decoded.decode(corrupt.data(), 0, int(corrupt.size())))
          << T::getTypeName() << " '" << text << "' length " << bad;
      EXPECT_LT(result, 0) << T::getTypeName() << " '" << text << "' length " << bad;
    }
  }
}

}  // namespace

// lcm-gen checked a string's length against the bytes left only; 0 or less made the decoder
// throw std::length_error out of LCM's typed subscriber (a 29-byte PROCMAN_ORDER ended a deputy).
TEST(MessageDecode, StringLengthsBelowOneOrBeyondTheBufferAreRefused) {
  procman_order_t order{};
  order.deputy = "drone1";
  order.target = "perception";
  refuses_bad_string_lengths(order, {"drone1", "perception"});

  process_status_t proc{};
  proc.name = "tracker";
  proc.group = "sensing";
  procman_status_t deputy{};
  deputy.deputy = "drone2";
  set_array(deputy.commands, deputy.num_commands, {proc});
  refuses_bad_string_lengths(deputy, {"drone2", "tracker", "sensing"});

  module_status_t status{};
  status.module = "depth_mapper";
  status.last_error = "DEPTH: wrong size";
  refuses_bad_string_lengths(status, {"depth_mapper", "DEPTH: wrong size"});
}

// A string must be as its encoder writes it: characters without a NUL, then the NUL. With a NUL
// inside, the decoded message re-encoded short (the encoders stop at the first NUL but size the
// buffer by the length), so what a module published after it was partly garbage; found by
// fuzz_decode.
TEST(MessageDecode, StringsWithANulInsideOrNoTerminatorAreRefused) {
  module_status_t status{};
  status.module = "depth_mapper";
  status.last_error = "DEPTH: wrong size";
  std::vector<uint8_t> bytes(status.getEncodedSize());
  status.encode(bytes.data(), 0, int(bytes.size()));
  const std::string text = "depth_mapper";
  const std::size_t at =
      std::size_t(std::search(bytes.begin(), bytes.end(), text.begin(), text.end()) - bytes.begin());
  module_status_t decoded;
  ASSERT_EQ(decoded.decode(bytes.data(), 0, int(bytes.size())), int(bytes.size()));

  std::vector<uint8_t> nul_inside = bytes;
  nul_inside[at + 5] = 0;  // "depth\0mapper"
  EXPECT_LT(decoded.decode(nul_inside.data(), 0, int(nul_inside.size())), 0);

  std::vector<uint8_t> unterminated = bytes;
  unterminated[at + text.size()] = 'x';
  EXPECT_LT(decoded.decode(unterminated.data(), 0, int(unterminated.size())), 0);
}

// A count of struct elements is refused before anything is allocated when the bytes left could
// not hold that many elements, each at least its encoding with its own arrays empty: one byte
// per element let a 1 kB list allocate some 360 kB.
TEST(MessageDecode, ACountTheBytesLeftCannotHoldAllocatesNothing) {
  track_list_t tracks{};
  tracks.utime = 1;
  set_array(tracks.tracks, tracks.num_tracks, std::vector<track_t>(3));
  std::vector<uint8_t> bytes(tracks.getEncodedSize());
  tracks.encode(bytes.data(), 0, int(bytes.size()));
  const int element = track_t()._getEncodedSizeNoHash();
  ASSERT_GT(element, 8);
  // The count sits after the fingerprint and utime; the bytes left hold 3 elements exactly.
  const std::size_t count_at = 8 + 8;
  const int left = int(bytes.size() - count_at - 4);
  ASSERT_EQ(left, 3 * element);
  for (const int32_t count : {4, left / 8, left}) {
    std::vector<uint8_t> corrupt = bytes;
    for (int b = 0; b < 4; ++b) corrupt[count_at + b] = uint8_t(uint32_t(count) >> (24 - 8 * b));
    track_list_t decoded;
    EXPECT_LT(decoded.decode(corrupt.data(), 0, int(corrupt.size())), 0) << count;
    EXPECT_EQ(decoded.tracks.capacity(), 0u) << count << " elements allocated from a corrupt count";
  }
  track_list_t decoded;
  EXPECT_EQ(decoded.decode(bytes.data(), 0, int(bytes.size())), int(bytes.size()));
  EXPECT_EQ(decoded.tracks.size(), 3u);
}
