#include "cmtm/gradient/cost.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "cmtm/core/error.hpp"
#include "cmtm/core/parse.hpp"
#include "cmtm/dynamics/reference_dynamics.hpp"
#include "cmtm/spatial/so3.hpp"

namespace cmtm {
namespace {

bool startsWithLetter(const std::string& s) { return !s.empty() && std::isalpha(static_cast<unsigned char>(s[0])); }

std::vector<double> parseNumbers(const std::string& list, const std::string& term) {
  std::vector<double> out;
  std::stringstream ss(list);
  std::string item;
  while (std::getline(ss, item, ',')) {
    const std::optional<double> x = parseDouble(item);
    if (!x) throw Error("cost term '" + term + "': '" + item + "' is not a number");
    out.push_back(*x);
  }
  return out;
}

int findJointLink(const Model& model, const std::string& name, const std::string& term) {
  const int i = model.findJoint(name);
  if (i < 0) throw Error("cost term '" + term + "': no joint named '" + name + "'");
  return i;
}

CostTerm parseTerm(const Model& model, std::string text) {
  CostTerm t;
  t.text = text;
  const size_t star = findLastUnquoted(text, '*');
  if (star != std::string::npos) {
    const std::vector<double> w = parseNumbers(text.substr(star + 1), t.text);
    if (w.size() != 1 || w[0] < 0) throw Error("cost term '" + t.text + "': weight must be one number >= 0");
    t.weight = w[0];
    text = text.substr(0, star);
  }
  const size_t c1 = findUnquoted(text, ':');
  const std::string kind = text.substr(0, c1);
  const std::string rest = c1 == std::string::npos ? "" : text.substr(c1 + 1);
  const auto frameAndNumbers = [&](size_t count) {
    const size_t c2 = findUnquoted(rest, ':');
    if (c2 == std::string::npos) throw Error("cost term '" + t.text + "': expected " + kind + ":FRAME:values");
    t.frame = model.frame(unquoteName(rest.substr(0, c2)));
    t.link = t.frame.link;
    const std::vector<double> v = parseNumbers(rest.substr(c2 + 1), t.text);
    if (v.size() != count)
      throw Error("cost term '" + t.text + "': expected " + std::to_string(count) + " numbers after the frame");
    return v;
  };
  if (kind == "torque" && rest.empty()) {
    t.kind = CostKind::Torque;
  } else if (kind == "torque") {
    t.kind = CostKind::TorqueJoint;
    t.link = findJointLink(model, unquoteName(rest), t.text);
    if (model.link(t.link).nv == 0) throw Error("cost term '" + t.text + "': joint is fixed");
  } else if (kind == "joint-force") {
    t.kind = CostKind::JointForce;
    t.link = findJointLink(model, unquoteName(rest), t.text);
  } else if (kind == "position") {
    t.kind = CostKind::Position;
    const auto v = frameAndNumbers(3);
    t.target3 = Vector3d(v[0], v[1], v[2]);
  } else if (kind == "orientation") {
    t.kind = CostKind::Orientation;
    const auto v = frameAndNumbers(3);
    t.target_rotation = rotationFromRpy(Vector3d(v[0], v[1], v[2]));
  } else if (kind == "velocity" || kind == "acceleration") {
    t.kind = kind == "velocity" ? CostKind::Velocity : CostKind::Acceleration;
    const auto v = frameAndNumbers(6);
    for (int k = 0; k < 6; ++k) t.target6[k] = v[static_cast<size_t>(k)];
  } else if (kind == "zmp") {
    t.kind = CostKind::Zmp;
    const std::vector<double> v = parseNumbers(rest, t.text);
    if (v.size() != 2 && v.size() != 3) throw Error("cost term '" + t.text + "': expected zmp:px,py[,h]");
    t.zmp_target = Eigen::Vector2d(v[0], v[1]);
    if (v.size() == 3) t.zmp_height = v[2];
  } else {
    throw Error("unknown cost term '" + t.text +
                "' (expected torque, torque:JOINT, joint-force:JOINT, position:FRAME:x,y,z, orientation:FRAME:r,p,y, "
                "velocity:FRAME:6 values, acceleration:FRAME:6 values, zmp:px,py[,h]; each optionally *W; or, as a cost "
                "of forward dynamics on its own, acceleration-fd[:JOINT])");
  }
  return t;
}

}  // namespace

void checkCostModel(const Model& model, const Cost& cost) {
  if (cost.model_fingerprint != 0 && cost.model_fingerprint != model.structureFingerprint())
    throw Error("cost '" + cost.text + "' was parsed on model '" + cost.model_name + "', not on '" + model.name() +
                "' (a cost holds its model's link indices: parse it again on this model)");
}

namespace {

// The terms of a cost's text: split on commas outside quoted names; a piece that does not start with a letter
// continues the previous term's number list. Throws on an unclosed quote and on empty terms.
std::vector<std::string> splitCostTerms(const std::string& text) {
  if (std::count(text.begin(), text.end(), '"') % 2 != 0)
    throw Error("cost '" + text + "': a quoted name has no closing quote (a quote inside a name is written \"\")");
  std::vector<std::string> pieces;
  for (size_t from = 0;;) {
    const size_t comma = findUnquoted(text, ',', from);
    const std::string item = text.substr(from, comma == std::string::npos ? std::string::npos : comma - from);
    if (item.empty()) throw Error("cost '" + text + "': empty term (a leading comma or two commas in a row)");
    if (startsWithLetter(item) || pieces.empty())
      pieces.push_back(item);
    else
      pieces.back() += "," + item;
    if (comma == std::string::npos) break;
    from = comma + 1;
  }
  return pieces;
}

// The joint the validation costs name: the first moving one from the middle of the link list, else the first.
std::string middleMovingJoint(const Model& model) {
  for (int i = model.numLinks() / 2; i < model.numLinks(); ++i)
    if (model.link(i).nv > 0) return model.link(i).joint_name;
  for (int i = 0; i < model.numLinks(); ++i)
    if (model.link(i).nv > 0) return model.link(i).joint_name;
  return std::string();
}

}  // namespace

Cost parseCost(const Model& model, const std::string& text) {
  Cost cost;
  cost.text = text;
  cost.model_fingerprint = model.structureFingerprint();
  cost.model_name = model.name();
  const std::vector<std::string> pieces = splitCostTerms(text);
  for (const std::string& p : pieces) cost.terms.push_back(parseTerm(model, p));
  if (cost.terms.empty()) throw Error("empty cost");
  return cost;
}

namespace {

bool isAccelerationFdTerm(const std::string& term) {
  const std::string kind = term.substr(0, std::min(findUnquoted(term, ':'), findLastUnquoted(term, '*')));
  return kind == "acceleration-fd";
}

}  // namespace

std::optional<VectorXd> parseAccelerationCost(const Model& model, const std::string& text) {
  const std::vector<std::string> terms = splitCostTerms(text);
  const size_t forward = static_cast<size_t>(std::count_if(terms.begin(), terms.end(), isAccelerationFdTerm));
  if (forward == 0) return std::nullopt;
  VectorXd weights = VectorXd::Zero(model.nv());
  for (const std::string& term : terms) {
    if (!isAccelerationFdTerm(term))
      throw Error("cost '" + text + "': term '" + term +
                  "' is a cost of the state (q, dq, ddq); acceleration-fd terms are costs of (q, dq, tau) and cannot "
                  "be mixed with it");
    std::string body = term;
    double weight = 1.0;
    const size_t star = findLastUnquoted(body, '*');
    if (star != std::string::npos) {
      const std::optional<double> w = parseDouble(body.substr(star + 1));
      if (!w || !std::isfinite(*w) || *w < 0)
        throw Error("cost term '" + term + "': weight must be one finite number >= 0");
      weight = *w;
      body = body.substr(0, star);
    }
    const size_t colon = findUnquoted(body, ':');
    if (colon == std::string::npos) {
      weights.array() += weight;
      continue;
    }
    const int link = findJointLink(model, unquoteName(body.substr(colon + 1)), term);
    const Link& L = model.link(link);
    if (L.nv == 0) throw Error("cost term '" + term + "': joint is fixed");
    weights.segment(L.v_index, L.nv).array() += weight;
  }
  return weights;
}

std::vector<std::string> validationAccelerationCosts(const Model& model) {
  const std::string joint = quoteName(middleMovingJoint(model));
  return {"acceleration-fd", "acceleration-fd:" + joint, "acceleration-fd*0.1,acceleration-fd:" + joint + "*2"};
}

std::vector<std::string> validationCosts(const Model& model) {
  const Link& last = model.link(model.numLinks() - 1);
  // Names quoted where they hold a separator (a link "x*2"): these specs are built here, not typed.
  const std::string frame = quoteName(model.frames().empty() ? last.name : model.frames().back().name);
  const std::string joint = quoteName(middleMovingJoint(model));
  const std::string last_link = quoteName(last.name);
  return {"torque",
          "torque:" + joint,
          "joint-force:" + joint,
          "position:" + frame + ":0.1,-0.2,0.3",
          "orientation:" + last_link + ":0.3,-0.1,0.7",
          "velocity:" + frame + ":0.1,0.2,-0.3,0.4,0.5,-0.6",
          "acceleration:" + last_link + ":1,-1,0.5,0.2,0.1,-0.3",
          "zmp:0.05,-0.02,0.01",
          "torque*0.01,zmp:0.05,-0.02*10,position:" + frame + ":0.1,0.2,0.3*3,joint-force:" + joint + "*0.5"};
}

CostSeeds::CostSeeds(const Model& model)
    : model_fingerprint(model.structureFingerprint()),
      g_x(static_cast<size_t>(model.numLinks())),
      g_v(g_x.size()),
      g_a(g_x.size()),
      g_f(g_x.size()),
      g_J(g_x.size()),
      g_tau(model.nv()) {
  clear();
}

void CostSeeds::clear() {
  for (auto* v : {&g_x, &g_v, &g_a, &g_f, &g_J})
    for (Vector6d& x : *v) x.setZero();
  g_tau.setZero();
  g_w.setZero();
  any_joint_force = any_wrench = false;
}

double evaluateCost(const Model& model, const CmtmData& data, const Cost& cost, CostSeeds& seeds) {
  checkCostModel(model, cost);
  model.requireOwnFingerprint(seeds.model_fingerprint, "CostSeeds");
  model.requireOwnFingerprint(data.model_fingerprint, "CmtmData");
  seeds.clear();
  double h = 0.0;
  for (const CostTerm& t : cost.terms) {
    const double w = t.weight;
    const size_t u = static_cast<size_t>(t.link);
    // Partials of a frame quantity map to its link: delta x_f = Ad(off)^-1 delta x_j, so g_j = X*(off) g_f.
    const auto toLink = [&](const Vector6d& gf) { return t.frame.offset.actForce(gf); };
    switch (t.kind) {
      case CostKind::Torque:
        h += 0.5 * w * data.tau.squaredNorm();
        seeds.g_tau += w * data.tau;
        break;
      case CostKind::TorqueJoint: {
        const Link& L = model.link(t.link);
        h += 0.5 * w * data.tau.segment(L.v_index, L.nv).squaredNorm();
        seeds.g_tau.segment(L.v_index, L.nv) += w * data.tau.segment(L.v_index, L.nv);
        break;
      }
      case CostKind::JointForce:
        h += 0.5 * w * data.fJ[u].squaredNorm();
        seeds.g_J[u] += w * data.fJ[u];
        seeds.any_joint_force = true;
        break;
      case CostKind::Position:
      case CostKind::Orientation:
      case CostKind::Velocity:
      case CostKind::Acceleration: {
        const Cmtm C = frameCmtm(data, t.frame);
        if (t.kind == CostKind::Position) {
          const Vector3d e = C.T.p - t.target3;
          h += 0.5 * w * e.squaredNorm();
          seeds.g_x[u] += pointPositionSeed(data.oXi[u].T.R, t.frame.offset.p, w * e);
        } else if (t.kind == CostKind::Orientation) {
          h += 0.5 * w * (C.T.R - t.target_rotation).squaredNorm();
          const Matrix3d B = C.T.R.transpose() * t.target_rotation;
          const Vector3d vee(B(2, 1) - B(1, 2), B(0, 2) - B(2, 0), B(1, 0) - B(0, 1));  // 2 vee(B)
          seeds.g_x[u] += toLink(w * stack<double>(Vector3d::Zero(), -vee));
        } else {
          const Vector6d e = (t.kind == CostKind::Velocity ? C.v : C.a) - t.target6;
          h += 0.5 * w * e.squaredNorm();
          (t.kind == CostKind::Velocity ? seeds.g_v : seeds.g_a)[u] += toLink(w * e);
        }
        break;
      }
      case CostKind::Zmp: {
        const double min_fz = zmpMinVerticalForce(model);
        const Eigen::Vector2d e = zmpOnPlane(data.fw, t.zmp_height, min_fz) - t.zmp_target;
        h += 0.5 * w * e.squaredNorm();
        seeds.g_w += zmpPartial(data.fw, t.zmp_height, min_fz).transpose() * (w * e);
        seeds.any_wrench = true;
        break;
      }
    }
  }
  return h;
}

}  // namespace cmtm
