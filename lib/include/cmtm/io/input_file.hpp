// The one gate every input file passes (models, states, scenarios, control points, baselines): only a regular file,
// an anonymous pipe (`<(cat f)`, `cat f | cmtm-bench ... -`) or "-" for standard input is read, each read once and
// never more than kMaxInputFileBytes. Named pipes (FIFOs, which block until some writer opens them), devices
// (/dev/zero, /dev/urandom, also through a symbolic link), sockets and directories are refused by name before any
// byte is read; so is a regular file over the bound (a 2 GB sparse file), from its size alone.
#pragma once

#include <cstddef>
#include <string>

namespace cmtm {

// 64 MiB: the largest model shipped (Talos' URDF) is 0.1 MiB, a scenario a few KiB.
constexpr std::size_t kMaxInputFileBytes = std::size_t{64} << 20;

// The whole text of `path` ("-" = standard input, which may be read once per process). Throws cmtm::Error
// "PATH: ..." naming `what` ("URDF", "state", "scenario") and the reason when the file is missing, not a regular
// file or pipe, larger than kMaxInputFileBytes, or unreadable.
std::string readInputFile(const std::string& path, const std::string& what);

}  // namespace cmtm
