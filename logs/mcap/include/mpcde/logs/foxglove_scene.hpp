// A run's 3-D view in Foxglove's well-known schemas (https://docs.foxglove.dev/docs/sdk/schemas),
// made from its log's messages, for `mpcde-log mcap` (and the live bridge to come):
//   /tf            foxglove.FrameTransforms  world -> droneN (WORLD_TRUTH, the true pose) and
//                                            world -> droneN_camera (DETECTIONS' camera pose)
//   /world/scene   foxglove.SceneUpdate      the obstacles, each drone's body and camera cone
//                                            (again each second: a viewer that joins late or
//                                            seeks sees them)
//   /droneN/scene  foxglove.SceneUpdate      its trajectory (TRAJECTORY) and its tracks
//                                            (TRACKS: each position's 2-sigma ellipsoid)
//   /droneN/map    foxglove.PointCloud       its local map's occupied cells (LOCAL_MAP: live,
//                                            or in a run logged with log.maps)
//   /world/metrics mpcde.swarm_metrics       per drone (truth): distance to the nearest other
//                                            drone, yaw, arrived, collided: for plots
#pragma once

#include <nlohmann/json.hpp>

#include <cstdint>
#include <map>
#include <string>
#include <vector>

namespace mpcde::logs {

struct SceneMessage {
  std::string topic;
  std::string schema;  // e.g. "foxglove.SceneUpdate"
  nlohmann::ordered_json message;
};

class FoxgloveScene {
 public:
  // The schema of /world/metrics (ours, not Foxglove's).
  static const char* const kMetricsSchema;
  // The JSON Schema text of a scene message's schema: ours in full; Foxglove knows its own by
  // name, so for them the data only names it again.
  static std::string schema_data(const std::string& schema_name);

  // The scene messages the log message on CHANNEL (a run log's prefixed name, D2/TRACKS) makes;
  // none for a channel the scene does not draw or a message that does not decode.
  std::vector<SceneMessage> on_message(int64_t utime, const std::string& channel, const std::vector<uint8_t>& bytes);

 private:
  static constexpr int64_t kRedrawUs = 1000000;
  // Whether DRONE's entity in DRAWN (utime last drawn) is due again.
  static bool due(std::map<int, int64_t>& drawn, int drone, int64_t utime);
  std::map<int, int64_t> bodies_drawn_, cones_drawn_;
};

}  // namespace mpcde::logs
