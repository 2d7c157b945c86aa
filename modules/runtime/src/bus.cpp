#include "mpcde/runtime/bus.hpp"

#include "mpcde/runtime/channels.hpp"

#include <algorithm>

#include <spdlog/spdlog.h>

#include <arpa/inet.h>
#include <net/if.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>

namespace mpcde {
namespace {

const std::string kUdpm = "udpm://";

// A udpm URL, "udpm://GROUP[:PORT][?OPTION&...]", cut where LCM cuts it.
struct UdpmParts {
  std::string group;
  std::string port;                         // the digits as written; "" when the URL has none
  std::size_t port_at = std::string::npos;  // where they begin in the URL
  std::vector<std::string> options;
};

UdpmParts split_udpm(const std::string& url) {
  UdpmParts parts;
  const std::size_t start = kUdpm.size(), query = url.find('?', start);
  const std::size_t colon = url.find(':', start);
  const bool has_port = colon != std::string::npos && colon < query;
  parts.group = url.substr(start, (has_port ? colon : query) - start);
  if (has_port) {
    parts.port_at = colon + 1;
    parts.port = url.substr(colon + 1, query == std::string::npos ? query : query - colon - 1);
  }
  std::stringstream options(query == std::string::npos ? "" : url.substr(query + 1));
  for (std::string option; std::getline(options, option, '&');) parts.options.push_back(option);
  return parts;
}

// The port a udpm URL names; throws unless it names one in digits.
int port_of(const std::string& url, const UdpmParts& parts) {
  if (parts.port_at == std::string::npos) throw BusError(url + ": no port");
  const std::string& digits = parts.port;
  if (digits.empty() || digits.size() > 5 ||
      !std::all_of(digits.begin(), digits.end(), [](char c) { return c >= '0' && c <= '9'; })) {
    throw BusError(url + ": '" + digits + "' is not a port");
  }
  return std::stoi(digits);
}

const char* kRouteFix =
    "multicast must stay on this host: run (as root) "
    "'ip link set lo multicast on; ip route add 224.0.0.0/4 dev lo'";

// The interface of the most specific IPv4 route to ADDRESS (network byte order), from
// /proc/net/route, whose fields print addresses as the host-order reading of those bytes.
std::string route_interface(uint32_t address) {
  std::ifstream routes("/proc/net/route");
  std::string line, best;
  std::getline(routes, line);  // header
  int best_bits = -1;
  while (std::getline(routes, line)) {
    std::istringstream fields(line);
    std::string iface, dest_hex, gateway_hex, flags_hex, refcnt, use, metric, mask_hex;
    fields >> iface >> dest_hex >> gateway_hex >> flags_hex >> refcnt >> use >> metric >> mask_hex;
    const uint32_t dest = uint32_t(std::stoul(dest_hex, nullptr, 16));
    const uint32_t mask = uint32_t(std::stoul(mask_hex, nullptr, 16));
    const int bits = __builtin_popcount(mask);
    if ((address & mask) == dest && bits > best_bits) {
      best_bits = bits;
      best = iface;
    }
  }
  return best;
}

unsigned interface_flags(const std::string& iface) {
  std::ifstream in("/sys/class/net/" + iface + "/flags");
  std::string hex;
  in >> hex;
  return hex.empty() ? 0u : unsigned(std::stoul(hex, nullptr, 16));
}

// Direct reading takes up to this many datagrams per system call, each up to the largest UDP
// payload (LCM's fragments are nearly that).
constexpr int kBatch = 8;
constexpr std::size_t kDatagramCapacity = 65536;

// A udpm URL's group, port and receive buffer size (0: the kernel's), as LCM reads them.
struct UdpmAddress {
  in_addr group{};
  int port = 7667;
  int receive_buffer = 0;
};

UdpmAddress parse_udpm(const std::string& url) {
  UdpmAddress a;
  const UdpmParts parts = split_udpm(url);
  if (inet_pton(AF_INET, parts.group.empty() ? "239.255.76.67" : parts.group.c_str(), &a.group) != 1) {
    throw BusError(url + ": '" + parts.group + "' is not an IPv4 group");
  }
  if (parts.port_at != std::string::npos) a.port = port_of(url, parts);
  try {
    for (const std::string& option : parts.options) {
      if (option.rfind("recv_buf_size=", 0) == 0) a.receive_buffer = std::stoi(option.substr(14));
    }
  } catch (const std::logic_error&) {
    throw BusError(url + ": recv_buf_size is not a number");
  }
  if (a.port < 1 || a.port > 65535) throw BusError(url + ": port out of range");
  return a;
}

}  // namespace

// A socket joined to one port of the bus, as LCM's receive thread would open it, and what its
// datagrams have carried so far.
struct Bus::Receiver {
  explicit Receiver(const std::string& url) : url(url) {
    const UdpmAddress a = parse_udpm(url);
    fd = socket(AF_INET, SOCK_DGRAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
    if (fd < 0) throw BusError(url + ": socket: " + std::strerror(errno));
    const int one = 1;
    sockaddr_in address{};
    address.sin_family = AF_INET;
    address.sin_addr.s_addr = htonl(INADDR_ANY);
    address.sin_port = htons(uint16_t(a.port));
    ip_mreq membership{};
    membership.imr_multiaddr = a.group;
    membership.imr_interface.s_addr = htonl(INADDR_ANY);
    const bool ok =
        setsockopt(fd, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one) == 0 &&
        (a.receive_buffer <= 0 ||
         setsockopt(fd, SOL_SOCKET, SO_RCVBUF, &a.receive_buffer, sizeof a.receive_buffer) == 0) &&
        bind(fd, reinterpret_cast<const sockaddr*>(&address), sizeof address) == 0 &&
        setsockopt(fd, IPPROTO_IP, IP_ADD_MEMBERSHIP, &membership, sizeof membership) == 0;
    if (!ok) {
      const std::string why = std::strerror(errno);
      close(fd);
      throw BusError(url + ": cannot listen: " + why);
    }
  }
  ~Receiver() { close(fd); }
  Receiver(const Receiver&) = delete;
  Receiver& operator=(const Receiver&) = delete;

  std::string url;
  int fd = -1;
  lcm_wire::Reassembler wire;
};

std::vector<int> parse_drone_list(const std::string& text) {
  std::vector<int> ids;
  std::size_t begin = 0;
  while (begin <= text.size()) {
    const std::size_t comma = std::min(text.find(',', begin), text.size());
    const std::string part = text.substr(begin, comma - begin);
    const std::size_t dash = part.find('-');
    int first = 0, last = 0;
    try {
      std::size_t used = 0;
      first = std::stoi(part.substr(0, dash), &used);
      if (used != (dash == std::string::npos ? part.size() : dash)) throw std::invalid_argument(part);
      last = first;
      if (dash != std::string::npos) {
        last = std::stoi(part.substr(dash + 1), &used);
        if (used != part.size() - dash - 1) throw std::invalid_argument(part);
      }
    } catch (const std::logic_error&) {
      throw BusError("'" + text + "' is not a list of drone ids like 1-6 or 1,3,5");
    }
    if (first < 1 || last > 250 || first > last) {
      throw BusError("'" + part + "' is not a range of drone ids in 1..250");
    }
    for (int id = first; id <= last; ++id) {
      if (std::find(ids.begin(), ids.end(), id) == ids.end()) ids.push_back(id);
    }
    begin = comma + 1;
  }
  return ids;
}

std::string BusLayout::drone_url(int drone_id) const {
  if (drone_id < 1 || drone_id > 250) {
    throw BusError("drone id " + std::to_string(drone_id) + " out of range [1, 250]");
  }
  return kUdpm + group + ":" + std::to_string(base_port + drone_id) + "?ttl=0";
}

std::string BusLayout::world_url() const {
  return kUdpm + group + ":" + std::to_string(base_port) + "?ttl=0";
}

std::string resolve_bus_url(const std::optional<std::string>& cli_url) {
  if (cli_url && !cli_url->empty()) return *cli_url;
  const char* env = std::getenv("LCM_DEFAULT_URL");
  if (env && *env) return env;
  throw BusError("no bus given: pass --lcm-url or set LCM_DEFAULT_URL (procman sets it)");
}

void check_multicast_route(const std::string& url) {
  if (url.rfind(kUdpm, 0) != 0) return;
  const UdpmParts parts = split_udpm(url);
  const std::string& group = parts.group;
  // Exactly one ttl option, exactly "0": a mere "ttl=0" somewhere let "ttl=0x1" (LCM reads 1)
  // and "ttl=0&ttl=1" through.
  int ttl_options = 0;
  bool ttl_zero = false;
  for (const std::string& option : parts.options) {
    if (option.rfind("ttl=", 0) != 0) continue;
    ++ttl_options;
    ttl_zero = option == "ttl=0";
  }
  if (ttl_options != 1 || !ttl_zero) {
    throw BusError(url + ": a drone bus must have ttl=0 (once, and exactly 0) so that nothing "
                         "leaves the host");
  }

  in_addr address{};
  if (inet_pton(AF_INET, group.c_str(), &address) != 1 || (ntohl(address.s_addr) >> 28) != 0xE) {
    throw BusError(url + ": '" + group + "' is not an IPv4 multicast group");
  }
  const std::string iface = route_interface(address.s_addr);
  if (iface.empty()) throw BusError(url + ": no route for multicast; " + kRouteFix);
  const unsigned flags = interface_flags(iface);
  if (!(flags & IFF_LOOPBACK)) {
    throw BusError(url + ": multicast would leave by interface '" + iface + "', not loopback; " +
                   kRouteFix);
  }
  if (!(flags & IFF_MULTICAST)) {
    throw BusError(url + ": the loopback interface has multicast off; " + kRouteFix);
  }
}

std::string stream_url(const std::string& url, int port_offset) {
  if (url.rfind(kUdpm, 0) != 0) return url;
  const UdpmParts parts = split_udpm(url);
  const int port = port_of(url, parts) + port_offset;
  if (port > 65535) {
    throw BusError(url + ": its streams' ports would pass 65535 (the last is " +
                   std::to_string(port) + ")");
  }
  const std::size_t end = parts.port_at + parts.port.size();  // the query, if any
  std::string out = url.substr(0, parts.port_at) + std::to_string(port) + url.substr(end);
  // A stream's messages are hundreds of kilobytes in 64 kB datagrams: the kernel's default receive
  // buffer (208 kB) overflows whenever the reading thread is one image late. Asking for more than
  // net.core.rmem_max would make LCM warn, and the kernel would grant only that.
  constexpr long kWanted = 4l << 20;
  static const long most = [] {
    long limit = 0;
    std::ifstream("/proc/sys/net/core/rmem_max") >> limit;
    return limit;
  }();
  if (most > 0 && out.find("recv_buf_size=") == std::string::npos) {
    out += (end == url.size() ? "?" : "&") + ("recv_buf_size=" + std::to_string(std::min(most, kWanted)));
  }
  return out;
}

Bus::Bus(const std::string& url, Reading reading)
    : url_(url), lcm_(std::make_unique<lcm::LCM>(url)), has_streams_(url.rfind(kUdpm, 0) == 0),
      direct_(has_streams_ && reading == Reading::kDirect) {
  if (!lcm_->good()) throw BusError("cannot open LCM bus '" + url + "'");
  // Directly read, LCM must never start receiving: asking an instance for its descriptor would.
  if (!direct_) listened_.push_back(lcm_.get());
  // A port the streams cannot have is an error now, not at the first image.
  for (const channels::ChannelSpec* stream : channels::streams()) {
    if (has_streams_) stream_url(url, stream->port_offset);
  }
}

lcm::LCM* Bus::stream_of(const std::string& channel) {
  if (!has_streams_) return nullptr;
  const channels::ChannelSpec* spec = channels::find(channel);
  if (!spec || spec->port_offset == 0) return nullptr;
  std::unique_ptr<lcm::LCM>& stream = streams_[spec->port_offset];
  if (!stream) {
    const std::string url = stream_url(url_, spec->port_offset);
    auto opened = std::make_unique<lcm::LCM>(url);
    if (!opened->good()) throw BusError("cannot open the " + channel + " stream's bus '" + url + "'");
    stream = std::move(opened);
  }
  return stream.get();
}

lcm::LCM& Bus::publisher_of(const std::string& channel) {
  lcm::LCM* stream = stream_of(channel);
  return stream ? *stream : *lcm_;
}

std::vector<lcm::LCM*> Bus::listeners_of(const std::string& channel) {
  lcm::LCM* stream = stream_of(channel);
  if (!stream) return {lcm_.get()};
  if (std::find(listened_.begin(), listened_.end(), stream) == listened_.end()) {
    listened_.push_back(stream);
  }
  return {lcm_.get(), stream};
}

Bus::~Bus() = default;

int Bus::subscribe(const std::string& channel, Handler handler) {
  const int id = next_subscription_++;
  if (direct_) {
    listen_directly(0);
    const channels::ChannelSpec* spec = channels::find(channel);
    if (spec && spec->port_offset != 0) listen_directly(spec->port_offset);
    subscribers_[id] = Subscriber{channel, std::move(handler)};
    return id;
  }
  Subscriber& subscriber = subscribers_[id] = Subscriber{channel, std::move(handler)};
  auto deliver = [](const lcm::ReceiveBuffer* buffer, const std::string& on, Subscriber* s) {
    s->handler(on, buffer->data, int(buffer->data_size));
  };
  for (lcm::LCM* l : listeners_of(channel)) {
    lcm_subscriptions_[id].emplace_back(l, l->subscribeFunction(channel, +deliver, &subscriber));
  }
  return id;
}

void Bus::unsubscribe(int subscription) {
  if (const auto it = lcm_subscriptions_.find(subscription); it != lcm_subscriptions_.end()) {
    for (const auto& [l, s] : it->second) l->unsubscribe(s);
    lcm_subscriptions_.erase(it);
  }
  subscribers_.erase(subscription);
}

int64_t Bus::malformed_datagrams() const {
  int64_t n = 0;
  for (const auto& r : receivers_) n += r->wire.malformed();
  return n;
}

void Bus::listen_directly(int port_offset) {
  const std::string url = port_offset == 0 ? url_ : stream_url(url_, port_offset);
  for (const auto& r : receivers_) {
    if (r->url == url) return;
  }
  receivers_.push_back(std::make_unique<Receiver>(url));
  receiver_fds_.push_back({receivers_.back()->fd, POLLIN, 0});
  datagrams_.resize(kBatch * kDatagramCapacity);
}

int Bus::read_datagrams(Receiver& r, int* handled) {
  mmsghdr headers[kBatch];
  iovec parts[kBatch];
  sockaddr_in senders[kBatch];
  int received = 0;
  for (;;) {
    for (int k = 0; k < kBatch; ++k) {
      parts[k] = {datagrams_.data() + k * kDatagramCapacity, kDatagramCapacity};
      headers[k] = {};
      headers[k].msg_hdr.msg_iov = &parts[k];
      headers[k].msg_hdr.msg_iovlen = 1;
      headers[k].msg_hdr.msg_name = &senders[k];
      headers[k].msg_hdr.msg_namelen = sizeof senders[k];
    }
    const int n = recvmmsg(r.fd, headers, kBatch, MSG_DONTWAIT, nullptr);
    if (n <= 0) return received;  // nothing more now (or an error poll will report again)
    received += n;
    for (int k = 0; k < n; ++k) {
      const int64_t refused = r.wire.malformed();
      const uint64_t sender = uint64_t(ntohl(senders[k].sin_addr.s_addr)) << 16 | ntohs(senders[k].sin_port);
      lcm_wire::MessageView message;
      const bool whole = !(headers[k].msg_hdr.msg_flags & MSG_TRUNC) &&
                         r.wire.add(static_cast<const uint8_t*>(parts[k].iov_base), headers[k].msg_len,
                                    sender, &message);
      if (r.wire.malformed() > refused) {
        last_refusal_ = r.url + ": " + r.wire.last_problem();
        const int64_t count = malformed_datagrams();
        if (count <= 10 || count % 100 == 0) spdlog::warn("datagram refused: {} (#{})", last_refusal_, count);
      }
      if (!whole) continue;
      for (auto& [id, subscriber] : subscribers_) {
        if (subscriber.channel != message.channel) continue;
        subscriber.handler(message.channel, message.data, int(message.size));
        ++*handled;
      }
    }
    if (n < kBatch) return received;
  }
}

int Bus::drain() {
  if (direct_) {
    int handled = 0;
    for (bool any = true; any;) {
      any = false;
      for (const auto& r : receivers_) any |= read_datagrams(*r, &handled) > 0;
    }
    return handled;
  }
  int handled = 0;
  // Round the ports until none has a message (a handler may publish on any); one port drains
  // in one round.
  for (;;) {
    int round = 0;
    for (lcm::LCM* l : listened_) {
      while (l->handleTimeout(0) > 0) ++round;
    }
    handled += round;
    if (round == 0 || listened_.size() == 1) return handled;
  }
}

bool Bus::handle_one(int timeout_ms) {
  if (direct_) {
    // Datagrams of channels nobody here reads wake the poll too: wait on until one is read.
    // (Wall time: the process shell's wait, as poll's own timeout is.)
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::milliseconds(timeout_ms);
    for (;;) {
      const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(
          deadline - std::chrono::steady_clock::now());
      if (poll(receiver_fds_.data(), nfds_t(receiver_fds_.size()), int(std::max<int64_t>(0, left.count()))) <= 0) {
        return false;
      }
      int handled = 0;
      for (std::size_t i = 0; i < receiver_fds_.size(); ++i) {
        if (receiver_fds_[i].revents) read_datagrams(*receivers_[i], &handled);
      }
      if (handled > 0) return true;
      if (left.count() <= 0) return false;
    }
  }
  if (listened_.size() == 1) return lcm_->handleTimeout(timeout_ms) > 0;
  std::vector<pollfd> fds;
  for (lcm::LCM* l : listened_) fds.push_back({l->getFileno(), POLLIN, 0});
  if (poll(fds.data(), nfds_t(fds.size()), timeout_ms) <= 0) return false;
  // The first ready port after the one handled last, so that a busy port does not keep the
  // others waiting.
  for (std::size_t k = 1; k <= fds.size(); ++k) {
    const std::size_t i = (last_handled_ + k) % fds.size();
    if (!fds[i].revents) continue;
    last_handled_ = i;
    // Ready, so handle() does not wait: handleTimeout(0) would ask the kernel again first.
    return listened_[i]->handle() == 0;
  }
  return false;
}

void Bus::publish_deferred(const std::string& channel, std::vector<uint8_t> bytes,
                           int64_t release_utime) {
  deferred_.emplace(std::make_pair(release_utime, deferred_sequence_++),
                    std::make_pair(channel, std::move(bytes)));
}

int Bus::release_due(int64_t utime) {
  int released = 0;
  while (has_due(utime)) {
    // Taken out first: a publication that throws does not stay due.
    const auto message = deferred_.extract(deferred_.begin());
    const auto& [channel, bytes] = message.mapped();
    publisher_of(channel).publish(channel, bytes.data(), unsigned(bytes.size()));
    ++released;
  }
  return released;
}

}  // namespace mpcde
