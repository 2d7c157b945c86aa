#include "mpcde/runtime/bus.hpp"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cstdlib>
#include <cstring>

namespace mpcde {
namespace {

const char* kRouteFix =
    "multicast must stay on this host: run (as root) "
    "'ip link set lo multicast on; ip route add 224.0.0.0/4 dev lo'";

}  // namespace

std::string BusLayout::drone_url(int drone_id) const {
  if (drone_id < 1 || drone_id > 250) {
    throw BusError("drone id " + std::to_string(drone_id) + " out of range [1, 250]");
  }
  return "udpm://" + group + ":" + std::to_string(base_port + drone_id) + "?ttl=0";
}

std::string BusLayout::world_url() const {
  return "udpm://" + group + ":" + std::to_string(base_port) + "?ttl=0";
}

std::string resolve_bus_url(const std::optional<std::string>& cli_url) {
  if (cli_url && !cli_url->empty()) return *cli_url;
  const char* env = std::getenv("LCM_DEFAULT_URL");
  if (env && *env) return env;
  throw BusError("no bus given: pass --lcm-url or set LCM_DEFAULT_URL (procman sets it)");
}

void check_multicast_route(const std::string& url) {
  const std::string prefix = "udpm://";
  if (url.rfind(prefix, 0) != 0) return;
  const std::string rest = url.substr(prefix.size());
  const auto colon = rest.find(':');
  const std::string group = rest.substr(0, colon);
  const int port = colon == std::string::npos ? 7667 : std::atoi(rest.c_str() + colon + 1);
  if (rest.find("ttl=0") == std::string::npos) {
    throw BusError(url + ": a drone bus must have ttl=0 so that nothing leaves the host");
  }

  sockaddr_in dest{};
  dest.sin_family = AF_INET;
  dest.sin_port = htons(uint16_t(port));
  if (inet_pton(AF_INET, group.c_str(), &dest.sin_addr) != 1) {
    throw BusError(url + ": '" + group + "' is not an IPv4 multicast group");
  }
  const int fd = socket(AF_INET, SOCK_DGRAM, 0);
  if (fd < 0) throw BusError(url + ": cannot open a UDP socket: " + std::strerror(errno));
  // connect() on a UDP socket only looks the route up; the source address it picks tells
  // which interface the group's traffic would leave by.
  const int rc = connect(fd, reinterpret_cast<sockaddr*>(&dest), sizeof dest);
  const int err = errno;
  sockaddr_in source{};
  socklen_t len = sizeof source;
  if (rc == 0) getsockname(fd, reinterpret_cast<sockaddr*>(&source), &len);
  close(fd);
  if (rc != 0) throw BusError(url + ": no route for multicast (" + std::strerror(err) + "); " + kRouteFix);
  if ((ntohl(source.sin_addr.s_addr) >> 24) != 127) {
    char text[INET_ADDRSTRLEN] = {};
    inet_ntop(AF_INET, &source.sin_addr, text, sizeof text);
    throw BusError(url + ": multicast would leave by the interface of " + std::string(text) +
                   ", not loopback; " + kRouteFix);
  }
}

Bus::Bus(const std::string& url) : url_(url), lcm_(std::make_unique<lcm::LCM>(url)) {
  if (!lcm_->good()) throw BusError("cannot open LCM bus '" + url + "'");
}

int Bus::drain() {
  int handled = 0;
  while (lcm_->handleTimeout(0) > 0) ++handled;
  return handled;
}

bool Bus::handle_one(int timeout_ms) { return lcm_->handleTimeout(timeout_ms) > 0; }

}  // namespace mpcde
