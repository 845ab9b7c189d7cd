#include "cmtm/core/error.hpp"

namespace cmtm {

void rethrowWithContext(const std::string& context, const Error& inner) {
  throw Error(context + ": " + inner.what());
}

}  // namespace cmtm
