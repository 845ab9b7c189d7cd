// Progress lines for long runs: written to stderr only when stderr is a terminal, so logs and files stay clean.
#pragma once

#include <cstdio>
#include <fmt/core.h>
#include <unistd.h>

namespace cmtm::cli {

inline bool progressEnabled() { return ::isatty(STDERR_FILENO) == 1; }

template <class... Args>
void progress(fmt::format_string<Args...> format, Args&&... args) {
  if (!progressEnabled()) return;
  fmt::print(stderr, "\r\033[K{}", fmt::format(format, std::forward<Args>(args)...));
  std::fflush(stderr);
}

// Ends a progress line (clears it).
inline void progressDone() {
  if (progressEnabled()) fmt::print(stderr, "\r\033[K");
}

}  // namespace cmtm::cli
