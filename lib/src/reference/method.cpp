#include "cmtm/reference/method.hpp"

#include "cmtm/core/error.hpp"
#include "cmtm/reference/autodiff.hpp"
#include "cmtm/reference/finite_difference.hpp"

namespace cmtm {

const char* toString(Method m) {
  switch (m) {
    case Method::Cmtm: return "cmtm";
    case Method::FiniteDifference: return "fd";
    case Method::Autodiff: return "autodiff";
    case Method::Suleiman: return "suleiman";
  }
  return "unknown";
}

Method parseMethod(const std::string& name) {
  if (name == "cmtm") return Method::Cmtm;
  if (name == "fd") return Method::FiniteDifference;
  if (name == "autodiff") return Method::Autodiff;
  if (name == "suleiman") return Method::Suleiman;
  throw Error("unknown method '" + name + "' (expected cmtm, fd, autodiff or suleiman)");
}

JacobianResult evaluateJacobian(const Model& model, const State& state, const Quantity& q, Method method) {
  switch (method) {
    case Method::FiniteDifference: return finiteDifferenceJacobian(model, state, q);
    case Method::Autodiff: return autodiffJacobian(model, state, q);
    case Method::Suleiman: return suleimanJacobian(model, state, q);
    case Method::Cmtm: break;
  }
  CmtmData ws(model);
  return cmtmJacobian(model, state, q, ws);
}

}  // namespace cmtm
