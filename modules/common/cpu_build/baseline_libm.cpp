#include "mpcde/cpu_build/baseline_libm.hpp"

#include <sys/auxv.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <vector>

namespace mpcde::cpu_build {
namespace {

constexpr char kHwcaps[] = "glibc.cpu.hwcaps=";
constexpr const char* kMasks[] = {"-FMA", "-FMA4"};

std::vector<std::string> split(const std::string& text, char separator) {
  std::vector<std::string> parts;
  std::size_t begin = 0;
  while (true) {
    const std::size_t end = text.find(separator, begin);
    parts.push_back(text.substr(begin, end - begin));
    if (end == std::string::npos) return parts;
    begin = end + 1;
  }
}

std::string joined(const std::vector<std::string>& parts, char separator) {
  std::string text;
  for (std::size_t k = 0; k < parts.size(); ++k) text += (k ? std::string(1, separator) : "") + parts[k];
  return text;
}

}  // namespace

std::optional<std::string> tunables_for_baseline_libm(const char* current) {
  const std::string masks = std::string(kMasks[0]) + "," + kMasks[1];
  if (!current || !*current) return kHwcaps + masks;
  std::vector<std::string> tunables = split(current, ':');
  // glibc keeps the last value a tunable is given.
  for (auto it = tunables.rbegin(); it != tunables.rend(); ++it) {
    if (it->rfind(kHwcaps, 0) != 0) continue;
    std::vector<std::string> caps = split(it->substr(sizeof kHwcaps - 1), ',');
    bool added = false;
    for (const char* mask : kMasks) {
      bool present = false;
      for (const std::string& cap : caps) present = present || cap == mask;
      if (!present) caps.push_back(mask), added = true;
    }
    if (!added) return std::nullopt;
    *it = kHwcaps + joined(caps, ',');
    return joined(tunables, ':');
  }
  tunables.push_back(kHwcaps + masks);
  return joined(tunables, ':');
}

void use_baseline_libm(char** argv) {
  const std::optional<std::string> wanted = tunables_for_baseline_libm(std::getenv("GLIBC_TUNABLES"));
  // A set-user-ID program's tunables are not its caller's to set; glibc may drop them.
  if (!wanted || getauxval(AT_SECURE)) return;
  ::setenv("GLIBC_TUNABLES", wanted->c_str(), 1);
  ::execv("/proc/self/exe", argv);
  std::fprintf(stderr,
               "%s: could not restart on libm's baseline code (%s): its floating-point results may differ on "
               "another CPU\n",
               argv[0], std::strerror(errno));
}

}  // namespace mpcde::cpu_build
