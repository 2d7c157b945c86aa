#include "mpcde/logs/foxglove_bridge.hpp"

#include "mpcde/logs/mcap_export.hpp"
#include "mpcde/logs/message_fields.hpp"

namespace mpcde::logs {
namespace {

using Json = nlohmann::json;

constexpr uint8_t kMessageData = 1;  // the protocol's binary opcode for message data

void little(std::string& out, uint64_t v, int bytes) {
  for (int i = 0; i < bytes; ++i) out.push_back(char((v >> (8 * i)) & 0xff));
}

FoxgloveBridge::Frame status(FoxgloveBridge::Connection c, int level, const std::string& message) {
  return {c, false, Json{{"op", "status"}, {"level", level}, {"message", message}}.dump()};
}

}  // namespace

Json FoxgloveBridge::advertisement(const std::vector<const Channel*>& channels) {
  Json list = Json::array();
  for (const Channel* ch : channels) {
    list.push_back({{"id", ch->id}, {"topic", ch->topic}, {"encoding", "json"}, {"schemaName", ch->schema_name},
                    {"schema", ch->schema}, {"schemaEncoding", "jsonschema"}});
  }
  return {{"op", "advertise"}, {"channels", list}};
}

std::vector<FoxgloveBridge::Frame> FoxgloveBridge::on_open(Connection c) {
  clients_[c];
  std::vector<Frame> out;
  out.push_back({c, false, Json{{"op", "serverInfo"}, {"name", "mpcde-foxglove-bridge"}, {"capabilities", Json::array()},
                                {"supportedEncodings", {"json"}}, {"metadata", Json::object()}}
                               .dump()});
  std::vector<const Channel*> all;
  for (const auto& [topic, ch] : channels_) all.push_back(&ch);
  if (!all.empty()) out.push_back({c, false, advertisement(all).dump()});
  return out;
}

void FoxgloveBridge::on_close(Connection c) { clients_.erase(c); }

std::vector<FoxgloveBridge::Frame> FoxgloveBridge::on_client_text(Connection c, const std::string& text) {
  std::vector<Frame> out;
  auto& subscriptions = clients_[c];
  try {
    const Json msg = Json::parse(text);
    const std::string op = msg.at("op").get<std::string>();
    if (op == "subscribe") {
      for (const Json& s : msg.at("subscriptions")) {
        const uint32_t channel = s.at("channelId").get<uint32_t>();
        bool known = false;
        for (const auto& [topic, ch] : channels_) known |= ch.id == channel;
        if (!known) {
          out.push_back(status(c, 1, "no channel " + std::to_string(channel)));
          continue;
        }
        subscriptions[s.at("id").get<uint32_t>()] = channel;
      }
    } else if (op == "unsubscribe") {
      for (const Json& id : msg.at("subscriptionIds")) subscriptions.erase(id.get<uint32_t>());
    } else {
      out.push_back(status(c, 1, "'" + op + "' is not supported: this bridge only shows the buses"));
    }
  } catch (const Json::exception& e) {
    ++client_errors_;
    out.push_back(status(c, 2, std::string("malformed message: ") + e.what()));
  }
  return out;
}

uint32_t FoxgloveBridge::channel_for(const std::string& topic, const std::string& schema_name,
                                     const std::function<std::string()>& schema, std::vector<Frame>& out) {
  auto it = channels_.find(topic);
  if (it == channels_.end()) {
    it = channels_.emplace(topic, Channel{uint32_t(channels_.size() + 1), topic, schema_name, schema()}).first;
    const std::string ad = advertisement({&it->second}).dump();
    for (const auto& [c, subscriptions] : clients_) out.push_back({c, false, ad});
  }
  return it->second.id;
}

void FoxgloveBridge::publish(uint32_t channel, int64_t utime, const std::string& json, std::vector<Frame>& out) const {
  for (const auto& [c, subscriptions] : clients_) {
    for (const auto& [subscription, subscribed] : subscriptions) {
      if (subscribed != channel) continue;
      std::string frame(1, char(kMessageData));
      little(frame, subscription, 4);
      little(frame, uint64_t(std::max<int64_t>(utime, 0)) * 1000, 8);
      frame += json;
      out.push_back({c, true, std::move(frame)});
    }
  }
}

bool FoxgloveBridge::subscribed(uint32_t channel) const {
  for (const auto& [c, subscriptions] : clients_) {
    for (const auto& [subscription, subscribed] : subscriptions) {
      if (subscribed == channel) return true;
    }
  }
  return false;
}

std::vector<FoxgloveBridge::Frame> FoxgloveBridge::on_bus_message(const std::string& channel,
                                                                  const std::vector<uint8_t>& bytes) {
  std::vector<Frame> out;
  const MessageType* type = find_type(bytes);
  if (type && !images_ && (type->name == "rgb_image_t" || type->name == "depth_image_t")) return out;
  if (!type || bytes.size() < 16) {
    ++undecoded_;
    return out;
  }
  // Every mpcde type has its utime first, after the 8-byte fingerprint (big-endian, as LCM).
  int64_t utime = 0;
  for (std::size_t i = 8; i < 16; ++i) utime = int64_t(uint64_t(utime) << 8 | bytes[i]);
  const uint32_t id = channel_for(mcap_topic(channel), "mpcde." + type->name, [type] { return type->json_schema().dump(); }, out);
  if (subscribed(id)) {  // JSON only for a channel someone watches: it is most of the cost
    const auto json = type->to_json(bytes);
    if (!json) {
      ++undecoded_;
      return out;
    }
    publish(id, utime, json->dump(), out);
  }
  for (const SceneMessage& m : scene_.on_message(utime, channel, bytes)) {
    publish(channel_for(m.topic, m.schema, [&m] { return FoxgloveScene::schema_data(m.schema); }, out), utime,
            m.message.dump(), out);
  }
  return out;
}

}  // namespace mpcde::logs
