#include "mpcde/mavlink/link.hpp"

#include <arpa/inet.h>
#include <fcntl.h>
#include <netdb.h>
#include <sys/socket.h>
#include <termios.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <deque>
#include <map>
#include <stdexcept>

namespace mpcde::mavlink {
namespace {

std::string errno_text() { return std::strerror(errno); }

class UdpLink : public Link {
 public:
  UdpLink(const std::string& host, uint16_t port, std::string url) : url_(std::move(url)) {
    fd_ = ::socket(AF_INET, SOCK_DGRAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
    if (fd_ < 0) throw std::runtime_error(url_ + ": socket: " + errno_text());
    sockaddr_in local{};
    local.sin_family = AF_INET;
    local.sin_addr.s_addr = htonl(INADDR_ANY);
    if (host.empty()) {
      local.sin_port = htons(port);  // listen (a port another process holds fails to bind); the peer is whoever speaks
    } else {
      addrinfo hints{};
      hints.ai_family = AF_INET;
      hints.ai_socktype = SOCK_DGRAM;
      addrinfo* found = nullptr;
      if (const int rc = ::getaddrinfo(host.c_str(), nullptr, &hints, &found); rc != 0 || !found) {
        ::close(fd_);
        throw std::runtime_error(url_ + ": cannot resolve " + host + ": " + gai_strerror(rc));
      }
      peer_ = *reinterpret_cast<sockaddr_in*>(found->ai_addr);
      peer_.sin_port = htons(port);
      has_peer_ = true;
      ::freeaddrinfo(found);
    }
    if (::bind(fd_, reinterpret_cast<sockaddr*>(&local), sizeof local) != 0) {
      const std::string why = errno_text();
      ::close(fd_);
      throw std::runtime_error(url_ + ": bind: " + why);
    }
  }
  ~UdpLink() override { ::close(fd_); }

  bool send(const std::vector<uint8_t>& bytes) override {
    if (!has_peer_) {
      ++send_failures_;
      return false;
    }
    const ssize_t n = ::sendto(fd_, bytes.data(), bytes.size(), 0, reinterpret_cast<const sockaddr*>(&peer_),
                               sizeof peer_);
    if (n != ssize_t(bytes.size())) {
      ++send_failures_;
      return false;
    }
    return true;
  }

  std::vector<uint8_t> receive() override {
    std::vector<uint8_t> out;
    uint8_t datagram[65536];
    for (;;) {
      sockaddr_in from{};
      socklen_t from_length = sizeof from;
      const ssize_t n = ::recvfrom(fd_, datagram, sizeof datagram, 0, reinterpret_cast<sockaddr*>(&from), &from_length);
      if (n < 0) break;  // EAGAIN: nothing more now (an error, too, ends this read)
      if (listening()) {
        peer_ = from;  // answer whoever spoke last
        has_peer_ = true;
      } else if (from.sin_addr.s_addr != peer_.sin_addr.s_addr || from.sin_port != peer_.sin_port) {
        ++foreign_datagrams_;  // not the vehicle: ignored
        continue;
      }
      out.insert(out.end(), datagram, datagram + n);
    }
    return out;
  }

  int fd() const override { return fd_; }
  std::string describe() const override { return url_; }

 private:
  bool listening() const { return url_.find("udp://:") == 0; }

  std::string url_;
  int fd_ = -1;
  sockaddr_in peer_{};
  bool has_peer_ = false;
  int64_t foreign_datagrams_ = 0;
};

speed_t baud_constant(long baud, const std::string& url) {
  static const std::map<long, speed_t> rates = {
      {9600, B9600},     {19200, B19200},   {38400, B38400},   {57600, B57600},     {115200, B115200},
      {230400, B230400}, {460800, B460800}, {500000, B500000}, {921600, B921600},   {1000000, B1000000},
      {1500000, B1500000}, {2000000, B2000000}, {3000000, B3000000}};
  const auto it = rates.find(baud);
  if (it == rates.end()) throw std::invalid_argument(url + ": unsupported baud rate " + std::to_string(baud));
  return it->second;
}

class SerialLink : public Link {
 public:
  SerialLink(const std::string& device, long baud, std::string url) : url_(std::move(url)) {
    const speed_t speed = baud_constant(baud, url_);
    fd_ = ::open(device.c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
    if (fd_ < 0) throw std::runtime_error(url_ + ": open " + device + ": " + errno_text());
    termios tio{};
    if (::tcgetattr(fd_, &tio) == 0) {  // a tty: raw 8N1 at the rate; a pipe or file: as it is
      ::cfmakeraw(&tio);
      tio.c_cflag |= CLOCAL | CREAD;
      tio.c_cflag &= ~CRTSCTS;
      ::cfsetispeed(&tio, speed);
      ::cfsetospeed(&tio, speed);
      if (::tcsetattr(fd_, TCSANOW, &tio) != 0) {
        const std::string why = errno_text();
        ::close(fd_);
        throw std::runtime_error(url_ + ": cannot set the line up: " + why);
      }
    }
  }
  ~SerialLink() override { ::close(fd_); }

  bool send(const std::vector<uint8_t>& bytes) override {
    std::size_t done = 0;
    while (done < bytes.size()) {
      const ssize_t n = ::write(fd_, bytes.data() + done, bytes.size() - done);
      if (n <= 0) {
        ++send_failures_;  // a full line drops the rest: the next setpoint replaces it
        return false;
      }
      done += std::size_t(n);
    }
    return true;
  }

  std::vector<uint8_t> receive() override {
    std::vector<uint8_t> out;
    uint8_t chunk[4096];
    for (;;) {
      const ssize_t n = ::read(fd_, chunk, sizeof chunk);
      if (n <= 0) break;
      out.insert(out.end(), chunk, chunk + n);
    }
    return out;
  }

  int fd() const override { return fd_; }
  std::string describe() const override { return url_; }

 private:
  std::string url_;
  int fd_ = -1;
};

struct MemoryPipe {
  std::deque<uint8_t> to_a, to_b;
};

class MemoryLink : public Link {
 public:
  MemoryLink(std::shared_ptr<MemoryPipe> pipe, bool is_a) : pipe_(std::move(pipe)), is_a_(is_a) {}
  bool send(const std::vector<uint8_t>& bytes) override {
    auto& q = is_a_ ? pipe_->to_b : pipe_->to_a;
    q.insert(q.end(), bytes.begin(), bytes.end());
    return true;
  }
  std::vector<uint8_t> receive() override {
    auto& q = is_a_ ? pipe_->to_a : pipe_->to_b;
    std::vector<uint8_t> out(q.begin(), q.end());
    q.clear();
    return out;
  }
  std::string describe() const override { return "memory"; }

 private:
  std::shared_ptr<MemoryPipe> pipe_;
  bool is_a_;
};

long parse_number(const std::string& text, long lo, long hi, const std::string& what, const std::string& url) {
  std::size_t used = 0;
  long value = 0;
  try {
    value = std::stol(text, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (text.empty() || used != text.size() || value < lo || value > hi) {
    throw std::invalid_argument(url + ": " + what + " '" + text + "' is not a number in [" + std::to_string(lo) +
                                ", " + std::to_string(hi) + "]");
  }
  return value;
}

std::unique_ptr<Link> open_serial(const std::string& spec, const std::string& url) {
  std::string device = spec;
  long baud = 921600;
  if (const auto colon = spec.rfind(':'); colon != std::string::npos) {
    device = spec.substr(0, colon);
    baud = parse_number(spec.substr(colon + 1), 1, 100000000, "baud rate", url);
  }
  if (device.empty()) throw std::invalid_argument(url + ": no serial device");
  return std::make_unique<SerialLink>(device, baud, url);
}

}  // namespace

std::unique_ptr<Link> open_link(const std::string& url) {
  const std::string udp = "udp://";
  if (url.rfind(udp, 0) == 0) {
    const std::string rest = url.substr(udp.size());
    const auto colon = rest.rfind(':');
    if (colon == std::string::npos) throw std::invalid_argument(url + ": expected udp://HOST:PORT or udp://:PORT");
    const long port = parse_number(rest.substr(colon + 1), 1, 65535, "port", url);
    return std::make_unique<UdpLink>(rest.substr(0, colon), uint16_t(port), url);
  }
  if (url.rfind("serial:", 0) == 0) return open_serial(url.substr(7), url);
  if (url.rfind("/dev/", 0) == 0) return open_serial(url, url);
  throw std::invalid_argument("'" + url + "': a MAVLink link is udp://HOST:PORT, udp://:PORT or serial:DEVICE[:BAUD]");
}

std::pair<std::unique_ptr<Link>, std::unique_ptr<Link>> memory_link_pair() {
  auto pipe = std::make_shared<MemoryPipe>();
  return {std::make_unique<MemoryLink>(pipe, true), std::make_unique<MemoryLink>(pipe, false)};
}

}  // namespace mpcde::mavlink
