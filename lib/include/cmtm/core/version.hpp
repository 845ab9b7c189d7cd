// Library version and build facts, recorded in every report.
#pragma once

namespace cmtm {

const char* version();
const char* gitRevision();
const char* compilerDescription();  // compiler id, version and flags
const char* buildType();

}  // namespace cmtm
