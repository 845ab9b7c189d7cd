// Exit codes of cmtm-bench, which scripts can rely on.
#pragma once

namespace cmtm::cli {

inline constexpr int kExitSuccess = 0;
inline constexpr int kExitCheckFailed = 1;  // a validation or regression check failed
inline constexpr int kExitUsage = 2;        // bad command line or bad input (model, state, file)

}  // namespace cmtm::cli
