#include "mpcde/logs/mcap_export.hpp"

#include "mpcde/logs/foxglove_scene.hpp"
#include "mpcde/logs/log_reader.hpp"
#include "mpcde/logs/message_fields.hpp"

#include <map>

namespace mpcde::logs {

std::string mcap_topic(const std::string& channel) {
  if (const auto [drone, name] = drone_channel(channel); drone > 0) return "/drone" + std::to_string(drone) + "/" + name;
  if (const auto world = strip_prefix(channel, "WORLD")) return "/world/" + *world;
  return "/" + channel;
}

McapExportSummary export_mcap(const std::string& log_path, const std::string& mcap_path,
                              const mcap::WriterOptions& options) {
  LogReader reader(log_path);
  mcap::Writer writer(mcap_path, options);
  McapExportSummary summary;
  std::map<std::string, uint16_t> schemas;                       // type name -> schema id
  std::map<std::pair<std::string, std::string>, uint16_t> channels;  // channel, type -> channel id
  FoxgloveScene scene;
  std::map<std::string, uint16_t> scene_channels;  // topic -> channel id
  while (auto e = reader.next()) {
    const MessageType* type = find_type(e->data);
    const auto json = type ? type->to_json(e->data) : std::nullopt;
    if (!json) {
      ++summary.undecoded;
      continue;
    }
    auto schema = schemas.find(type->name);
    if (schema == schemas.end()) {
      schema = schemas.emplace(type->name, writer.add_schema("mpcde." + type->name, "jsonschema",
                                                             type->json_schema().dump())).first;
    }
    auto channel = channels.find({e->channel, type->name});
    if (channel == channels.end()) {
      channel = channels.emplace(std::pair(e->channel, type->name),
                                 writer.add_channel(schema->second, mcap_topic(e->channel), "json",
                                                    {{"lcm_channel", e->channel}}))
                    .first;
    }
    const uint64_t ns = e->utime > 0 ? uint64_t(e->utime) * 1000 : 0;
    writer.write(channel->second, ns, ns, json->dump());
    ++summary.messages;
    for (const SceneMessage& m : scene.on_message(e->utime, e->channel, e->data)) {
      auto scene_channel = scene_channels.find(m.topic);
      if (scene_channel == scene_channels.end()) {
        auto id = schemas.find(m.schema);
        if (id == schemas.end()) {
          id = schemas.emplace(m.schema, writer.add_schema(m.schema, "jsonschema", FoxgloveScene::schema_data(m.schema))).first;
        }
        scene_channel = scene_channels.emplace(m.topic, writer.add_channel(id->second, m.topic, "json")).first;
      }
      writer.write(scene_channel->second, ns, ns, m.message.dump());
      ++summary.messages;
    }
  }
  writer.close();
  summary.topics = channels.size() + scene_channels.size();
  summary.log_problem = reader.problem();
  return summary;
}

}  // namespace mpcde::logs
