// CmtmData: the data object of the CMTM method (Pinocchio's Model/Data split). One entry per link, in the model's
// parent-before-child order; every buffer is sized by the constructor, so the passes and getters of
// cmtm_derivatives.hpp never allocate. Hold one per model and thread: the passes write it, the getters only read it
// (they are safe to call from several threads on one CmtmData once the pass is done).
//
// Frame prefixes as in Pinocchio: `o` = world frame, `li` = parent frame lambda(i) of link i, no prefix = the body
// frame of link i itself. Formulas refer to docs/theory.md.
#pragma once

#include <vector>

#include "cmtm/multibody/joint_jet.hpp"
#include "cmtm/multibody/model.hpp"
#include "cmtm/spatial/cmtm_algebra.hpp"

namespace cmtm {

namespace detail {
struct CmtmDataInternals;  // the passes' access to the private cache below (src/derivatives/cmtm_data_internals.hpp)
}

struct CmtmData {
  explicit CmtmData(const Model& model);
  std::uint64_t model_fingerprint;  // the structureFingerprint() of the model it was made for (checked on use)

  // --- Filled by computeCmtmDynamics (the light pass, about one RNEA) ---
  std::vector<JointMotion<double>> joint;  // joint i, child frame: T_J(q_i), nu_i = S_i dq_i, nudot_i (§3.1-3.2)
  std::vector<JointJet> jet;               // S_i, Sdot_i, Sddot_i and the joint jet map Sbar_i (18 x 3 n_i) (§3.2);
                                           // revolute/prismatic: S_i only (Sdot = Sddot = 0, Sbar = diag(S, S, S/2));
                                           // tangent spherical/free: S_i only here, the jet by the derivatives pass
                                           // (a root free joint's never: its world jets oZ have a closed form, §7)
  std::vector<Cmtm> liXi;                  // CMTM of link i in its parent: (T_off,i T_J,i, nu_i, nudot_i) (§3.1)
  std::vector<Cmtm> oXi;                   // CMTM of link i in the world: (T_i, v_i, a_i), oXi[lambda(i)] liXi[i] (§3.1)
  std::vector<Vector6d> h;                 // momentum, frame i: M_i v_i (kept for DGC's inertial-force seeds, §6)
  std::vector<Vector6d> f;                 // inertial force incl. gravity, frame i: M_i (a_i - g_i) + v_i x* h_i (§4)
  std::vector<Vector6d> fJ;                // joint constraint force, frame i: f_i + sum_c iX_c^* fJ_c (§4)
  VectorXd tau;                            // joint torques S_i^T fJ_i (nv) (§4)
  Vector6d fw = Vector6d::Zero();          // external wrench, world frame, moment about the origin: sum_i X_i^* f_i (§4)

  // --- Filled by computeCmtmDerivatives (the Jacobian preparation, world-frame arrangement of §7) ---
  std::vector<Matrix6x18d> oW;    // composite operator on world jets: X_i^* I_i X_i^-1 = sum_{k in sub(i)} X_k^* M'_k X_k^-1 (§5.3, §7)
  std::vector<JointRowMap> oSG;   // oS_i^T (oW_i + bar(X_i^* fJ_i) E0) (n_i x 18): torque row operator on world
                                  // jets (§5.4, §7); the joint-force getter forms X_i^T (oW_i + bar(X_i^* fJ_i) E0)
  std::vector<JointJetMap> oZ;    // oXi_i Sbar_i (18 x 3 n_i): world jets of joint i's coordinates (§7)
  std::vector<JointForceMap> oF;  // oW_i oZ_i = X_i^* I_i Sbar_i (6 x 3 n_i): world force columns of joint i (§5.5)
  std::vector<JointSubspace> oS;  // X_i S_i (6 x n_i): world motion subspace of joint i (§7)
  std::vector<JointSquare> D;     // torque correction d(S_i(q)^T f)/dq_i at f = fJ_i (n_i x n_i) (§3.2)

 private:
  friend struct detail::CmtmDataInternals;
  // The composite of sub(i) in the world frame, summed leaf to root, from which oW_i is assembled (docs/theory.md §7,
  // "Composites in 28 numbers"): oW is linear in these, and its other entries vanish.
  struct WorldComposite {
    double m = 0;                          // mass
    Vector3d mc = Vector3d::Zero();        // first mass moment m c (c: COM, world)
    Matrix3d Io = Matrix3d::Zero();        // rotational inertia about the world origin
    Vector6d fw = Vector6d::Zero();        // inertial force incl. gravity, world: sum X^* f
    Vector3d hF = Vector3d::Zero();        // linear momentum, world: sum m (nu + w x c)
    Matrix3d C = Matrix3d::Zero();         // block (3:6, 9:12) of oW: the velocity coupling of the angular rows
  };
  std::vector<WorldComposite> composite_;
  // A cache of computeCmtmDerivatives for the O(N^2) part of torqueJacobian (oSG and oF of all joints stacked in
  // velocity order, so that a subtree's rows and columns are contiguous blocks); its layout is the passes' business.
  Eigen::MatrixXd row_operator_panels_, stacked_forces_;
};

}  // namespace cmtm
