# lcm-gen 1.3.1 decoders resize a variable array to the length read off the wire before checking
# that the buffer holds that many elements, so one corrupt length field allocates gigabytes or
# throws. Every element takes at least one byte, so a length above the bytes left is impossible:
# insert that check before each resize. A string's length counts its terminating NUL, so it is at
# least 1; the decoders check only the upper end and then assign length - 1 characters, which for
# 0 or less throws std::length_error out of the subscriber (one 29-byte PROCMAN_ORDER ended a
# deputy and with it a drone): refuse those lengths too.
# Called with -DDIR=<folder of generated headers>.
file(GLOB headers ${DIR}/*.hpp)
foreach(header ${headers})
  file(READ ${header} text)
  string(REGEX REPLACE
    "([ ]*)this->([A-Za-z0-9_]+)\\.resize\\(this->([A-Za-z0-9_]+)\\);"
    "\\1if(this->\\3 < 0 || this->\\3 > maxlen - pos) return -1;\n\\1this->\\2.resize(this->\\3);"
    text "${text}")
  string(REGEX REPLACE
    "if\\((__[A-Za-z0-9_]+_len__) > maxlen - pos\\) return -1;"
    "if(\\1 < 1 || \\1 > maxlen - pos) return -1;"
    text "${text}")
  file(WRITE ${header} "${text}")
endforeach()
