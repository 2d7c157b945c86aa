#include "mpcde/cpu_build/baseline_libm.hpp"

#include <sys/auxv.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <vector>

namespace mpcde::cpu_build {
namespace {

constexpr char kHwcapsPrefix[] = "glibc.cpu.hwcaps=";
// glibc takes its FMA builds where the CPU has FMA (with AVX2) or AMD's FMA4.
const std::vector<std::string> kMasks = {"-FMA", "-FMA4"};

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
  if (!current || !*current) return kHwcapsPrefix + joined(kMasks, ',');
  std::vector<std::string> tunables = split(current, ':');
  // glibc keeps the last value a tunable is given.
  for (auto it = tunables.rbegin(); it != tunables.rend(); ++it) {
    if (it->rfind(kHwcapsPrefix, 0) != 0) continue;
    std::vector<std::string> caps = split(it->substr(sizeof kHwcapsPrefix - 1), ',');
    bool added = false;
    for (const std::string& mask : kMasks) {
      if (std::find(caps.begin(), caps.end(), mask) == caps.end()) caps.push_back(mask), added = true;
    }
    if (!added) return std::nullopt;
    *it = kHwcapsPrefix + joined(caps, ',');
    return joined(tunables, ':');
  }
  tunables.push_back(kHwcapsPrefix + joined(kMasks, ','));
  return joined(tunables, ':');
}

void use_baseline_libm(char** argv) {
  const char* current = std::getenv("GLIBC_TUNABLES");
  const std::optional<std::string> wanted = tunables_for_baseline_libm(current);
  if (!wanted) return;
  auto warn = [&](const std::string& why) {
    std::fprintf(stderr, "%s: %s: its floating-point results may differ on another CPU\n", argv[0], why.c_str());
  };
  // glibc drops the tunables of a set-user-ID program: restarting would never end.
  if (getauxval(AT_SECURE)) return warn("runs set-user-ID, where glibc takes no GLIBC_TUNABLES");
  // Started as `ld.so PROGRAM`, the process's executable is the loader (which has no loader of
  // its own): /proc/self/exe would start the loader alone.
  if (getauxval(AT_BASE) == 0) return warn("started through the dynamic loader, it cannot restart itself");
  const std::optional<std::string> before = current ? std::optional<std::string>(current) : std::nullopt;
  ::setenv("GLIBC_TUNABLES", wanted->c_str(), 1);
  ::execv("/proc/self/exe", argv);
  const int error = errno;
  // This process still runs the CPU's own builds: its children must not take it for restarted.
  if (before) {
    ::setenv("GLIBC_TUNABLES", before->c_str(), 1);
  } else {
    ::unsetenv("GLIBC_TUNABLES");
  }
  warn(std::string("could not restart on libm's baseline code (") + std::strerror(error) + ")");
}

}  // namespace mpcde::cpu_build
