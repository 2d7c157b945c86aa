# lcm-gen 1.3.1 decoders resize a variable array to the length read off the wire before checking
# that the buffer holds that many elements, so one corrupt length field allocates gigabytes or
# throws. An element takes at least its encoding with every variable array empty on the wire, so a
# length above the bytes left over that is impossible: insert that check before each resize (with
# one byte per element, a message of struct arrays allocated some 360 bytes per byte received).
# A string's length counts its terminating NUL, so it is at least 1; the decoders check only the
# upper end and then assign length - 1 characters, which for 0 or less throws std::length_error
# out of the subscriber (one 29-byte PROCMAN_ORDER ended a deputy and with it a drone): refuse
# those lengths too. And a string must be what its encoder writes: characters without a NUL, then
# the NUL. The encoders measure a string up to its first NUL but size the buffer by its length, so
# a decoded string with a NUL inside re-encodes short, and the message published after it is
# partly garbage; a missing terminator is a corrupt message too.
# Called with -DDIR=<folder of generated headers>.
file(GLOB headers ${DIR}/*.hpp)
set(min_wire_size [=[
#ifndef MPCDE_LCM_MIN_WIRE_SIZE
#define MPCDE_LCM_MIN_WIRE_SIZE
// Added by lcmtypes/bound_array_lengths.cmake: the fewest bytes an element of V takes on the wire.
#include <algorithm>
#include <cstring>
#include <string>
#include <type_traits>
#include <vector>
template <class T>
inline int mpcde_lcm_min_wire_size(const std::vector<T>&) {
  if constexpr (std::is_arithmetic_v<T>) {
    return int(sizeof(T));
  } else if constexpr (std::is_same_v<T, std::string>) {
    return 5;  // length and NUL
  } else {
    return std::max(1, T()._getEncodedSizeNoHash());
  }
}
// Whether the LENGTH bytes at BUF + AT are a string as encoded: no NUL, then the terminating NUL.
inline bool mpcde_lcm_encoded_string(const void* buf, int at, int length) {
  const char* s = static_cast<const char*>(buf) + at;
  return s[length - 1] == 0 && std::memchr(s, 0, std::size_t(length - 1)) == nullptr;
}
#endif
]=])
foreach(header ${headers})
  file(READ ${header} text)
  string(REPLACE "#include <lcm/lcm_coretypes.h>\n" "#include <lcm/lcm_coretypes.h>\n${min_wire_size}"
         text "${text}")
  string(REGEX REPLACE
    "([ ]*)this->([A-Za-z0-9_]+)\\.resize\\(this->([A-Za-z0-9_]+)\\);"
    "\\1if(this->\\3 < 0 || this->\\3 > (maxlen - pos) / mpcde_lcm_min_wire_size(this->\\2)) return -1;\n\\1this->\\2.resize(this->\\3);"
    text "${text}")
  string(REGEX REPLACE
    "if\\((__[A-Za-z0-9_]+_len__) > maxlen - pos\\) return -1;"
    "if(\\1 < 1 || \\1 > maxlen - pos || !mpcde_lcm_encoded_string(buf, offset + pos, \\1)) return -1;"
    text "${text}")
  file(WRITE ${header} "${text}")
endforeach()
