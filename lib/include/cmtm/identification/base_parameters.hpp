// The identifiable (base) parameters of the base-link regressor and the condition number of the reduced regressor
// stacked over a trajectory's samples, with its gradient (paper §6.4; docs/theory.md §10).
//
// Reduction, once per model: Y_B stacked over random states, every column scaled by the inverse of its RMS value
// (so that kilograms, kg m and kg m^2 compare), then a column-pivoted QR: the first r pivots are the independent
// columns; the other columns are combinations of them, Y_2 = Y_1 beta, so Y_B phi = Y_1 (phi_1 + beta phi_2) and the
// base parameters are phi_B = K phi = phi_1 + beta phi_2. The pivot is the remaining column of largest norm; norms
// within a relative 1e-9 of it count as tied and the tie goes to the parameter first by (link name, parameter slot):
// the choice depends neither on the order of the links in the model nor on the linear-algebra library's rounding. The reduced regressor is Ybar = Y_1 diag(scale) (6 x r),
// with Ybar (diag(scale)^-1 phi_B) = Y_B phi; columns, scale and K stay fixed during an optimization.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <vector>

#include "cmtm/multibody/model.hpp"

namespace cmtm {

struct BaseParameters {
  std::vector<int> columns;     // the r independent columns of Y_B (indices into the 10 N parameters), pivot order
  VectorXd scale;               // r column scales: 1 / RMS of the column over the reduction's random states
  Eigen::MatrixXd combination;  // K (r x 10 N): phi_B = K phi
  int rank() const { return static_cast<int>(columns.size()); }
};

// A column-pivoted Householder QR of A (m x p) with deterministic pivots: at step k the remaining column norms are
// recomputed exactly and, among those within a relative 1e-9 of the largest, the column with the smallest
// tie_order[column] is taken. Stops when the largest remaining norm is not above `tolerance` times the first pivot's.
// Fills R (min(m, p) x p, upper triangular in pivot order; rows past `rank` hold the unreduced rest), pivots (the
// original column of each position) and rank.
struct PivotedQr {
  Eigen::MatrixXd R;
  std::vector<int> pivots;
  int rank = 0;
};
PivotedQr pivotedQr(const Eigen::Ref<const Eigen::MatrixXd>& A, const std::vector<int>& tie_order, double tolerance);

// Reduction from Y_B at `states` random states of `model` (seed `seed`); a column is independent when its pivot
// exceeds `tolerance` times the largest (relative to the scaled columns).
BaseParameters computeBaseParameters(const Model& model, int states = 60, std::uint64_t seed = 1, double tolerance = 1e-8);

// The same reduction of a given stacked regressor Y (rows x 10 N), ties broken by tie_order (one rank per column,
// smaller first; computeBaseParameters passes parameterTieOrder).
BaseParameters baseParametersFromRegressor(const Eigen::Ref<const Eigen::MatrixXd>& Y, const std::vector<int>& tie_order,
                                           double tolerance = 1e-8);

// The rank of every inertial parameter's column when sorted by (link name, parameter slot m, mcx, ..., Izz).
std::vector<int> parameterTieOrder(const Model& model);

// Ybar = Y_B(:, columns) diag(scale): 6 x r from 6 x 10 N (also for several samples stacked: 6K rows).
void reducedRegressor(const BaseParameters& base, const Eigen::Ref<const Eigen::MatrixXd>& Y, Eigen::Ref<Eigen::MatrixXd> Ybar);

// d kappa / d Ybar (rows x r) carried back to Y_B's 10 N columns: column columns[i] gets scale[i] times column i,
// the others zero (d kappa / d Y = d kappa / d Ybar P^T with P = E_1 diag(scale)).
void expandReducedGradient(const BaseParameters& base, const Eigen::Ref<const Eigen::MatrixXd>& dYbar,
                           Eigen::Ref<Eigen::MatrixXd> dY);

// kappa = sigma_1 / sigma_r of a tall matrix A (rows >= cols), and, if `gradient` is not null, d kappa / d A =
// (u_1 v_1^T - kappa u_r v_r^T) / sigma_r (simple extreme singular values; docs/theory.md §10). Also returns the
// singular values if asked (for reports: near-ties of sigma_r make the gradient jump).
double conditionNumber(const Eigen::Ref<const Eigen::MatrixXd>& A, Eigen::MatrixXd* gradient = nullptr,
                       VectorXd* singular_values = nullptr);

// The same kappa through a Householder QR of A and an SVD of its r x r factor R (the same singular values and right
// singular vectors): 25 ms against 79 ms for the SVD of a 2406 x 189 A, at the SVD's precision (the Gram matrix
// A^T A would be faster still but loses eps kappa^2: 4e-3 at kappa = 4e6, seen in the tests). Also the right
// singular vectors of the extreme singular values: with u_i = A v_i / sigma_i the gradient above is
// (A v_1 v_1^T / sigma_1 - kappa A v_r v_r^T / sigma_r) / sigma_r, row by row, so a sample's rows need only its own
// rows of A. Returns +inf if A is rank deficient to working precision. The workspace keeps the factorizations'
// storage between calls of the same size.
struct ExtremeSingularPairs {
  double sigma_max = 0, sigma_min = 0;
  VectorXd v_max, v_min;
};
// The storage conditionNumberByQr and the block functions below keep between calls of the same size: Eigen's QR
// factorizations, the bidiagonalization (an internal class of Eigen 3.4) and the inverse iteration's scratch;
// opaque here. Movable, not copyable.
class ConditionData {
 public:
  ConditionData();
  ~ConditionData();
  ConditionData(ConditionData&&) noexcept;
  ConditionData& operator=(ConditionData&&) noexcept;
  struct Storage;  // base_parameters.cpp
  Storage& storage() { return *storage_; }

 private:
  std::unique_ptr<Storage> storage_;
};
double conditionNumberByQr(const Eigen::Ref<const Eigen::MatrixXd>& A, ConditionData& workspace,
                           ExtremeSingularPairs& pairs);

// The same as a tall-skinny QR over row blocks A = [A_1; ...; A_B] (each with at least as many rows as columns):
// [R_1; ...; R_B] has A's singular values and right singular vectors, so the blocks can be factored in parallel.
// prepareBlocks(B, r) once (serially), factorBlock for every b (distinct b may run on different threads), then
// conditionNumberOfBlocks. The block count, not the thread count, fixes every rounding: fix it per problem size.
void prepareBlocks(int blocks, int columns, ConditionData& workspace);
void factorBlock(const Eigen::Ref<const Eigen::MatrixXd>& block, int b, ConditionData& workspace);
double conditionNumberOfBlocks(ConditionData& workspace, ExtremeSingularPairs& pairs);

}  // namespace cmtm
