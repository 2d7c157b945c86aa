// mpcde-foxglove-bridge --drones 1-6 [--world] [--images] [--base-port P] [--port 8765] [--address A]: the
// drones' buses, live, for Foxglove (foxglove.websocket.v1 on a WebSocket): connect Foxglove to
// ws://ADDRESS:PORT. It only listens on the buses, like lcm-spy: it never publishes onto one.
// Exits 2 on a bad command line or a bus or port it cannot open; SIGINT or SIGTERM end it.
#include "mpcde/cpu_build/baseline_libm.hpp"
#include "mpcde/logs/foxglove_bridge.hpp"
#include "mpcde/runtime/bus.hpp"
#include "mpcde/runtime/channels.hpp"

#include <CLI/CLI.hpp>
#include <lcm/lcm-cpp.hpp>
#include <websocketpp/config/asio_no_tls.hpp>
#include <websocketpp/server.hpp>

#include <poll.h>

#include <atomic>
#include <csignal>
#include <iostream>
#include <memory>
#include <mutex>
#include <thread>

namespace {

using Server = websocketpp::server<websocketpp::config::asio>;
using mpcde::logs::FoxgloveBridge;

constexpr const char* kSubprotocol = "foxglove.websocket.v1";

std::atomic<bool> stopping{false};


class Bridge {
 public:
  Bridge(Server& server, bool images) : server_(server), bridge_(images) {}

  void on_open(websocketpp::connection_hdl hdl) {
    std::lock_guard<std::mutex> lock(mutex_);
    const auto id = next_id_++;
    ids_[hdl] = id;
    handles_[id] = hdl;
    send(bridge_.on_open(id));
  }
  void on_close(websocketpp::connection_hdl hdl) {
    std::lock_guard<std::mutex> lock(mutex_);
    const auto it = ids_.find(hdl);
    if (it == ids_.end()) return;
    bridge_.on_close(it->second);
    handles_.erase(it->second);
    ids_.erase(it);
  }
  void on_message(websocketpp::connection_hdl hdl, Server::message_ptr msg) {
    std::lock_guard<std::mutex> lock(mutex_);
    const auto it = ids_.find(hdl);
    if (it == ids_.end() || msg->get_opcode() != websocketpp::frame::opcode::text) return;
    send(bridge_.on_client_text(it->second, msg->get_payload()));
  }
  void on_bus(const std::string& channel, const void* data, int size) {
    std::lock_guard<std::mutex> lock(mutex_);
    const auto* bytes = static_cast<const uint8_t*>(data);
    send(bridge_.on_bus_message(channel, {bytes, bytes + size}));
  }

 private:
  void send(const std::vector<FoxgloveBridge::Frame>& frames) {
    for (const auto& f : frames) {
      const auto it = handles_.find(f.to);
      if (it == handles_.end()) continue;
      websocketpp::lib::error_code ec;
      server_.send(it->second, f.payload,
                   f.binary ? websocketpp::frame::opcode::binary : websocketpp::frame::opcode::text, ec);
    }
  }

  Server& server_;
  std::mutex mutex_;
  FoxgloveBridge bridge_;
  FoxgloveBridge::Connection next_id_ = 1;
  std::map<websocketpp::connection_hdl, FoxgloveBridge::Connection, std::owner_less<websocketpp::connection_hdl>> ids_;
  std::map<FoxgloveBridge::Connection, websocketpp::connection_hdl> handles_;
};

// One bus listened to: its channels get PREFIX ("D2/", "WORLD/") as in a run log.
struct Listener {
  std::unique_ptr<lcm::LCM> lcm;
  std::string prefix;
  Bridge* bridge = nullptr;

  static void on_message(const lcm::ReceiveBuffer* rbuf, const std::string& channel, Listener* self) {
    self->bridge->on_bus(self->prefix + channel, rbuf->data, int(rbuf->data_size));
  }
};

}  // namespace

int main(int argc, char** argv) {
  mpcde::cpu_build::use_baseline_libm(argv);
  CLI::App app{"the drones' buses, live, for Foxglove (foxglove.websocket.v1)", "mpcde-foxglove-bridge"};
  std::string drones_text;
  bool world = false;
  int base_port = mpcde::BusLayout{}.base_port, port = 8765;
  std::string address = "127.0.0.1";
  app.add_option("--drones", drones_text, "the drones whose buses to show (1-6, 1,3,5)")->required();
  app.add_flag("--world", world, "also the simulator's world bus (truth, obstacles: the 3-D view's world)");
  bool images = false;
  app.add_flag("--images", images, "also the camera images (RGB, DEPTH: costly as JSON)");
  app.add_option("--base-port", base_port, "the world bus's port; drone N's is this + N (default 7670)")
      ->check(CLI::Range(1, 65535 - 250));
  app.add_option("--port", port, "WebSocket port (default 8765, Foxglove's)")->check(CLI::Range(1, 65535));
  app.add_option("--address", address, "address to listen on (default 127.0.0.1)");
  CLI11_PARSE(app, argc, argv);

  std::vector<Listener> listeners;
  try {
    mpcde::BusLayout layout;
    layout.base_port = base_port;
    std::vector<std::pair<std::string, std::string>> buses;  // url, prefix
    for (int id : mpcde::parse_drone_list(drones_text)) {
      const std::string prefix = "D" + std::to_string(id) + "/";
      buses.emplace_back(layout.drone_url(id), prefix);
      for (const mpcde::channels::ChannelSpec* stream : mpcde::channels::streams()) {
        if (images || !mpcde::channels::image_channel(stream->name)) {
          buses.emplace_back(mpcde::stream_url(layout.drone_url(id), stream->port_offset), prefix);
        }
      }
    }
    if (world) buses.emplace_back(layout.world_url(), "WORLD/");
    for (const auto& [url, prefix] : buses) {
      mpcde::check_multicast_route(url);
      Listener l{std::make_unique<lcm::LCM>(url), prefix, nullptr};
      if (!l.lcm->good()) throw mpcde::BusError("cannot open the bus " + url);
      listeners.push_back(std::move(l));
    }
  } catch (const std::exception& e) {
    std::cerr << "mpcde-foxglove-bridge: " << e.what() << "\n";
    return 2;
  }

  Server server;
  server.clear_access_channels(websocketpp::log::alevel::all);
  server.clear_error_channels(websocketpp::log::elevel::all);
  Bridge bridge(server, images);
  server.set_validate_handler([&server](websocketpp::connection_hdl hdl) {
    // Foxglove asks for the protocol by its subprotocol name; a client that does not is refused.
    const auto con = server.get_con_from_hdl(hdl);
    for (const std::string& p : con->get_requested_subprotocols()) {
      if (p == kSubprotocol) {
        con->select_subprotocol(kSubprotocol);
        return true;
      }
    }
    return false;
  });
  server.set_open_handler([&bridge](websocketpp::connection_hdl h) { bridge.on_open(h); });
  server.set_close_handler([&bridge](websocketpp::connection_hdl h) { bridge.on_close(h); });
  server.set_message_handler([&bridge](websocketpp::connection_hdl h, Server::message_ptr m) { bridge.on_message(h, m); });
  try {
    server.init_asio();
    server.set_reuse_addr(true);
    server.listen(websocketpp::lib::asio::ip::tcp::endpoint(websocketpp::lib::asio::ip::make_address(address),
                                                           uint16_t(port)));
    server.start_accept();
  } catch (const std::exception& e) {
    std::cerr << "mpcde-foxglove-bridge: cannot listen on " << address << ":" << port << ": " << e.what() << "\n";
    return 2;
  }
  for (Listener& l : listeners) {  // the vector holds still from here on: L is the context
    l.bridge = &bridge;
    l.lcm->subscribeFunction(".*", &Listener::on_message, &l);
  }
  std::signal(SIGINT, [](int) { stopping = true; });
  std::signal(SIGTERM, [](int) { stopping = true; });
  std::thread websocket([&server] { server.run(); });
  std::cerr << "mpcde-foxglove-bridge: ws://" << address << ":" << port << " (" << listeners.size() << " buses)\n";
  while (!stopping) {
    std::vector<pollfd> fds;
    for (Listener& l : listeners) fds.push_back({l.lcm->getFileno(), POLLIN, 0});
    if (poll(fds.data(), fds.size(), 200) <= 0) continue;
    for (std::size_t i = 0; i < fds.size(); ++i) {
      if (fds[i].revents & POLLIN) listeners[i].lcm->handle();
    }
  }
  server.stop_listening();
  server.stop();
  websocket.join();
  return 0;
}
