// UTF-8 validity, for every text that becomes a name of a model (URDF and JSON readers, ModelBuilder).
#pragma once

#include <cstddef>
#include <string>

namespace cmtm {

// The offset of the first byte that breaks UTF-8 (a stray continuation byte, a truncated or overlong sequence, a
// NUL), or npos. tinyxml trusts a lead byte's length: a 4-byte lead at the end of the text made it read past the
// end of the buffer (found by fuzz_urdf; fixtures/fuzz/fuzz_urdf/).
inline size_t firstInvalidUtf8(const std::string& text) {
  const auto* s = reinterpret_cast<const unsigned char*>(text.data());
  const size_t n = text.size();
  for (size_t i = 0; i < n;) {
    const unsigned char c = s[i];
    if (c == 0) return i;
    size_t len = c < 0x80 ? 1 : (c >> 5) == 0x6 ? 2 : (c >> 4) == 0xE ? 3 : (c >> 3) == 0x1E ? 4 : 0;
    if (len == 0 || (len == 2 && c < 0xC2) || (len == 4 && c > 0xF4) || i + len > n) return i;
    for (size_t k = 1; k < len; ++k)
      if ((s[i + k] >> 6) != 0x2) return i;
    if (len == 3 && ((c == 0xE0 && s[i + 1] < 0xA0) || (c == 0xED && s[i + 1] >= 0xA0))) return i;  // overlong, surrogate
    if (len == 4 && ((c == 0xF0 && s[i + 1] < 0x90) || (c == 0xF4 && s[i + 1] >= 0x90))) return i;  // overlong, > U+10FFFF
    i += len;
  }
  return std::string::npos;
}

}  // namespace cmtm
