// A dual number x = a + e eps (eps^2 = 0): one forward-mode tangent carried through templated code. Dual<double>
// differentiates a pass along one direction; Dual<Dual<double>> along two (the second-order partials the
// rotation-vector joints need, docs/theory.md §15). Private to cmtm_core, which has no Ceres: the references use
// ceres::Jet instead, so that the two never share arithmetic.
//
// Comparisons read the value only (a branch is taken where the undifferentiated code takes it); sqrt at 0 has an
// infinite tangent, as the exact derivative has: the passes never take sqrt of a quantity that can be 0 (so3.hpp's
// series branch covers |phi| < 0.5).
#pragma once

#include <cmath>
#include <type_traits>

#include <Eigen/Core>

namespace cmtm {

template <class T>
struct Dual {
  T a = T(0);  // value
  T e = T(0);  // tangent
  Dual() = default;
  Dual(double x) : a(x) {}  // NOLINT: implicit, so that constants mix with duals as they do with doubles
  template <class U = T, class = std::enable_if_t<!std::is_same_v<U, double>>>
  Dual(const T& x) : a(x) {}  // NOLINT: the inner level of a nested dual
  Dual(const T& x, const T& t) : a(x), e(t) {}

  Dual& operator+=(const Dual& y) { a += y.a; e += y.e; return *this; }
  Dual& operator-=(const Dual& y) { a -= y.a; e -= y.e; return *this; }
  Dual& operator*=(const Dual& y) { return *this = *this * y; }
  Dual& operator/=(const Dual& y) { return *this = *this / y; }

  friend Dual operator+(const Dual& x, const Dual& y) { return {x.a + y.a, x.e + y.e}; }
  friend Dual operator-(const Dual& x, const Dual& y) { return {x.a - y.a, x.e - y.e}; }
  friend Dual operator-(const Dual& x) { return {-x.a, -x.e}; }
  friend Dual operator+(const Dual& x) { return x; }
  friend Dual operator*(const Dual& x, const Dual& y) { return {x.a * y.a, x.a * y.e + x.e * y.a}; }
  friend Dual operator/(const Dual& x, const Dual& y) {
    const T r = x.a / y.a;
    return {r, (x.e - r * y.e) / y.a};
  }
  friend bool operator<(const Dual& x, const Dual& y) { return x.a < y.a; }
  friend bool operator>(const Dual& x, const Dual& y) { return x.a > y.a; }
  friend bool operator<=(const Dual& x, const Dual& y) { return x.a <= y.a; }
  friend bool operator>=(const Dual& x, const Dual& y) { return x.a >= y.a; }
  friend bool operator==(const Dual& x, const Dual& y) { return x.a == y.a; }
  friend bool operator!=(const Dual& x, const Dual& y) { return x.a != y.a; }

  friend Dual sin(const Dual& x) {
    using std::cos;
    using std::sin;
    return {sin(x.a), cos(x.a) * x.e};
  }
  friend Dual cos(const Dual& x) {
    using std::cos;
    using std::sin;
    return {cos(x.a), -sin(x.a) * x.e};
  }
  friend Dual sqrt(const Dual& x) {
    using std::sqrt;
    const T r = sqrt(x.a);
    return {r, x.e / (T(2) * r)};
  }
  friend Dual abs(const Dual& x) { return x.a < T(0) ? -x : x; }
  friend bool isfinite(const Dual& x) {
    using std::isfinite;
    return isfinite(x.a) && isfinite(x.e);
  }
};

// The value of a double or of a dual, for code written once for double and duals.
inline double valueOf(double x) { return x; }
template <class T>
auto valueOf(const Dual<T>& x) { return valueOf(x.a); }


}  // namespace cmtm

namespace Eigen {
template <class T>
struct NumTraits<cmtm::Dual<T>> : NumTraits<double> {
  using Real = cmtm::Dual<T>;
  using NonInteger = cmtm::Dual<T>;
  using Nested = cmtm::Dual<T>;
  using Literal = cmtm::Dual<T>;
  enum {
    IsComplex = 0,
    IsInteger = 0,
    IsSigned = 1,
    RequireInitialization = 1,
    ReadCost = 2 * NumTraits<T>::ReadCost,
    AddCost = 2 * NumTraits<T>::AddCost,
    MulCost = 3 * NumTraits<T>::MulCost + NumTraits<T>::AddCost
  };
  static inline Real epsilon() { return Real(NumTraits<double>::epsilon()); }
  static inline Real dummy_precision() { return Real(NumTraits<double>::dummy_precision()); }
  static inline Real highest() { return Real(NumTraits<double>::highest()); }
  static inline Real lowest() { return Real(NumTraits<double>::lowest()); }
  static inline int digits10() { return NumTraits<double>::digits10(); }
};
}  // namespace Eigen
