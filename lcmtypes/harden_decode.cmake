# Post-processes lcm-gen's C++ headers (run by lcmtypes/CMakeLists.txt after lcm-gen).
#
# Debian's LCM 1.3.1 decoders size each variable-length array from the count field before
# checking that the buffer holds it: a corrupt count allocates gigabytes, and in
# __double_decode_array `int total_size = sizeof(double) * elements` overflows for counts
# of 2^28..2^29, so the bounds check passes and the decoder reads far past the buffer
# (SIGSEGV, found by tests/robustness). Every array element takes at least one byte of the
# encoding, so a count larger than the bytes left cannot be valid: reject it before resize.
#
# Decoding into a reused object (ms::Node decodes every message of a channel into the same
# one, issue 15.2): lcm-gen resizes a primitive array only `if (count)`, so a count of 0
# would leave the previous message's elements in place (and ms::validate would reject the
# size mismatch). Clear the array when the count is 0: a no-op on a fresh object.
file(GLOB headers "${DIR}/*.hpp")
foreach(h ${headers})
  file(READ "${h}" orig)
  string(REGEX REPLACE
    "if\\(this->([A-Za-z0-9_]+)\\) [{]\n([ ]*)this->([A-Za-z0-9_]+)\\.resize\\(this->([A-Za-z0-9_]+)\\);"
    "if(!this->\\4) this->\\3.clear();  // motionstack: reused object\n    if(this->\\1) {\n\\2this->\\3.resize(this->\\4);"
    text "${orig}")
  string(REGEX REPLACE
    "this->([A-Za-z0-9_]+)\\.resize\\(this->([A-Za-z0-9_]+)\\);"
    "if (this->\\2 < 0 || this->\\2 > maxlen - pos) return -1;  // motionstack: count guard\n        this->\\1.resize(this->\\2);"
    patched "${text}")
  if(NOT patched STREQUAL orig)
    file(WRITE "${h}" "${patched}")
  endif()
endforeach()
