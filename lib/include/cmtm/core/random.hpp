// Seeded random numbers with a fixed algorithm (mt19937_64 and our own mapping to [0,1)), so the same seed gives
// the same models and states with any standard library.
#pragma once

#include <cstdint>
#include <random>

#include "cmtm/spatial/spatial_algebra.hpp"

namespace cmtm {

class Rng {
 public:
  explicit Rng(std::uint64_t seed) : engine_(seed) {}
  double uniform() { return static_cast<double>(engine_() >> 11) * (1.0 / 9007199254740992.0); }
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }
  int integer(int lo, int hi) { return lo + static_cast<int>(uniform() * (hi - lo + 1)); }  // in [lo, hi]
  Vector3d vector3(double lo, double hi) { return Vector3d(uniform(lo, hi), uniform(lo, hi), uniform(lo, hi)); }
  Vector3d unitVector();
  Matrix3d rotation();  // uniformly distributed rotation
  Eigen::Vector4d quaternion();  // uniformly distributed unit quaternion [qx,qy,qz,qw]

 private:
  std::mt19937_64 engine_;
};

}  // namespace cmtm
