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
  // The draws in a fixed order, z first (what GCC's right-to-left argument evaluation gave: the committed models
  // keep their numbers); arguments of one call are evaluated in an unspecified order, and clang's left-to-right
  // order gave other models for the same seed.
  Vector3d vector3(double lo, double hi) {
    const double z = uniform(lo, hi), y = uniform(lo, hi), x = uniform(lo, hi);
    return Vector3d(x, y, z);
  }
  Vector3d unitVector();
  Matrix3d rotation();  // uniformly distributed rotation
  Eigen::Vector4d quaternion();  // uniformly distributed unit quaternion [qx,qy,qz,qw]

 private:
  std::mt19937_64 engine_;
};

}  // namespace cmtm
