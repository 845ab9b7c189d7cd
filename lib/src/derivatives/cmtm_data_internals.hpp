// The passes' access to CmtmData's private cache (private header, not installed).
#pragma once

#include <vector>

#include "cmtm/derivatives/cmtm_data.hpp"

namespace cmtm::detail {

struct CmtmDataInternals {
  using WorldComposite = CmtmData::WorldComposite;
  static std::vector<WorldComposite>& composites(CmtmData& data) { return data.composite_; }
  // Every joint's torque row operator oSG_i stacked in velocity order, in panels of two rows: entry k of row r
  // (r = v_i + row of oSG_i) is panel r / 2, element 2 k + r % 2 (36 x ceil(nv / 2), column-major), so that
  // two consecutive rows of a subtree are 36 contiguous doubles.
  // Offset of row r's first entry in the panel store; its entry k is at offset + 2 k.
  static constexpr int panelRowOffset(int r) { return (r / 2) * 36 + (r & 1); }
  static Eigen::MatrixXd& rowOperatorPanels(CmtmData& data) { return data.row_operator_panels_; }
  static const Eigen::MatrixXd& rowOperatorPanels(const CmtmData& data) { return data.row_operator_panels_; }
  // Every joint's world force columns oF_i transposed and stacked in the Jacobian's column layout: row k nv + v_i + c
  // is column k n_i + c of oF_i (3 nv x 6, column-major: the transpose of the wrench Jacobian of §5.5).
  static Eigen::MatrixXd& stackedForces(CmtmData& data) { return data.stacked_forces_; }
  static const Eigen::MatrixXd& stackedForces(const CmtmData& data) { return data.stacked_forces_; }
};

}  // namespace cmtm::detail
