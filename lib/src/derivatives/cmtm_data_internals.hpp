// The passes' access to CmtmData's private cache (private header, not installed).
#pragma once

#include <vector>

#include "cmtm/derivatives/cmtm_data.hpp"

namespace cmtm::detail {

struct CmtmDataInternals {
  // Packed copies for 1-DOF joints, contiguous so that the O(N^2) pair loop of torqueJacobian streams them:
  // [z (18): oZ_i's delta-q column | a (18): oSG_i | F (18): oF_i]. oZ_i's other
  // columns are shifts of z (dq: [0; z_0; z_1], ddq: [0; 0; z_0 / 2]) and oS_i = z_0. Unused for other joints.
  using Packed = Eigen::Matrix<double, 54, 1>;
  static std::vector<Packed>& packed(CmtmData& data) { return data.packed_; }
  static const std::vector<Packed>& packed(const CmtmData& data) { return data.packed_; }
};

}  // namespace cmtm::detail
