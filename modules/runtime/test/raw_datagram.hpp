// Test support: a datagram sent to a bus's group and port by a plain UDP socket, not by LCM.
#pragma once

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cstddef>

namespace mpcde::test {

inline void send_raw_datagram(int port, const void* data, std::size_t size,
                              const char* group = "239.255.76.67") {
  const int sender = socket(AF_INET, SOCK_DGRAM, 0);
  sockaddr_in to{};
  to.sin_family = AF_INET;
  to.sin_port = htons(uint16_t(port));
  inet_pton(AF_INET, group, &to.sin_addr);
  sendto(sender, data, size, 0, reinterpret_cast<const sockaddr*>(&to), sizeof to);
  close(sender);
}

}  // namespace mpcde::test
