// The registration point: the method registry of this build, with the entries of every peer compiled in. The one
// file outside the adapters that knows which peers exist (registration.cpp).
#pragma once

#include "method_registry.hpp"

namespace cmtm::methods {

// Our methods, the references, then each peer's, in display order; built on the first call.
const MethodRegistry& methodRegistry();

}  // namespace cmtm::methods
