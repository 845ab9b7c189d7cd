// Error type of the library: every rejected input (file, model field, state) is reported as cmtm::Error
// with a message that names where the problem is, e.g. "arm.urdf: joint 'elbow': missing <limit>".
#pragma once

#include <stdexcept>
#include <string>

namespace cmtm {

class Error : public std::runtime_error {
 public:
  explicit Error(const std::string& message) : std::runtime_error(message) {}
};

// Prefixes `context` ("file.json", "link 'x'") to an error message: "context: message".
[[noreturn]] void rethrowWithContext(const std::string& context, const Error& inner);

}  // namespace cmtm
