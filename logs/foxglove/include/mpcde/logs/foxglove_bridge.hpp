// The Foxglove WebSocket protocol (foxglove.websocket.v1) as a live view of the drones' buses,
// without its sockets: which channels to advertise for a message seen on a bus, and the frames
// to send to which subscriptions. mpcde-foxglove-bridge puts it on a WebSocket server; the
// topics and schemas are those of `mpcde-log mcap`, so one Foxglove layout serves both.
#pragma once

#include "mpcde/logs/foxglove_scene.hpp"

#include <nlohmann/json.hpp>

#include <cstdint>
#include <functional>
#include <map>
#include <string>
#include <vector>

namespace mpcde::logs {

class FoxgloveBridge {
 public:
  using Connection = uint64_t;  // the server's handle of a client

  // IMAGES: also the camera images (RGB, DEPTH), which as JSON cost the bridge far more than
  // everything else together; off, they are not advertised.
  explicit FoxgloveBridge(bool images = false) : images_(images) {}

  // What to send: text frames (JSON) and binary frames, each to one client.
  struct Frame {
    Connection to;
    bool binary;
    std::string payload;
  };

  // A client connected: the server's info, then every channel advertised so far.
  std::vector<Frame> on_open(Connection c);
  void on_close(Connection c);
  // A text frame from a client (subscribe, unsubscribe; anything else gets a status message):
  // never throws on a malformed one.
  std::vector<Frame> on_client_text(Connection c, const std::string& text);
  // A message on a bus, its channel prefixed as in a run log (D2/TRACKS, WORLD/WORLD_TRUTH):
  // advertisements of new channels to every client, then the message and the 3-D view it
  // makes to every subscriber.
  std::vector<Frame> on_bus_message(const std::string& channel, const std::vector<uint8_t>& bytes);

  uint64_t undecoded() const { return undecoded_; }
  uint64_t client_errors() const { return client_errors_; }

 private:
  struct Channel {
    uint32_t id;
    std::string topic, schema_name, schema;
  };
  // TOPIC's channel id; a new one is advertised, its schema made by SCHEMA (once per topic).
  uint32_t channel_for(const std::string& topic, const std::string& schema_name,
                       const std::function<std::string()>& schema, std::vector<Frame>& out);
  void publish(uint32_t channel, int64_t utime, const std::string& json, std::vector<Frame>& out) const;
  bool subscribed(uint32_t channel) const;
  static nlohmann::json advertisement(const std::vector<const Channel*>& channels);

  std::map<std::string, Channel> channels_;                     // by topic
  std::map<Connection, std::map<uint32_t, uint32_t>> clients_;  // subscription id -> channel id
  FoxgloveScene scene_;
  bool images_;
  uint64_t undecoded_ = 0, client_errors_ = 0;
};

}  // namespace mpcde::logs
