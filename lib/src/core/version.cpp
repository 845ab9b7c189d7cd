#include "cmtm/core/version.hpp"

#include "cmtm_git_revision.hpp"

namespace cmtm {

const char* version() { return CMTM_VERSION; }
const char* gitRevision() { return CMTM_GIT_REVISION; }
const char* compilerDescription() { return CMTM_COMPILER; }
const char* buildType() { return CMTM_BUILD_TYPE; }

}  // namespace cmtm
