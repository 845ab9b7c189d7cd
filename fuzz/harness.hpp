// Shared by the libFuzzer harnesses (fuzz/README.md): a reader may reject its input only with cmtm::Error, the
// exception the command line turns into "error: ..." and exit 2. Anything else escaping (std::out_of_range,
// nlohmann::json::type_error, std::bad_alloc) would have been "unexpected failure" there, so it aborts here and
// libFuzzer keeps the input as a finding, as it does for crashes, sanitizer reports and time-outs.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string>

#include "cmtm/core/error.hpp"

namespace cmtm::fuzz {

inline std::string text(const uint8_t* data, size_t size) { return std::string(reinterpret_cast<const char*>(data), size); }

template <class Read>
int guarded(Read&& read) {
  try {
    read();
  } catch (const cmtm::Error&) {
    // the documented rejection
  } catch (const std::exception& e) {
    std::fprintf(stderr, "fuzz: a reader threw a non-cmtm exception: %s\n", e.what());
    std::abort();
  }
  return 0;
}

}  // namespace cmtm::fuzz
