#include "reports/methods_table.hpp"

#include <fmt/core.h>

#include "registration.hpp"

namespace cmtm::cli {

using methods::BenchMethod;

namespace {

nlohmann::json methodJson(const BenchMethod& m) {
  nlohmann::json figures = nlohmann::json::object();
  for (int f = methods::kFirstFigure; f < methods::kFirstFigure + methods::kFigures; ++f)
    if (m.inFigure(f)) figures[std::to_string(f)] = {{"expected_order", m.order[static_cast<size_t>(f - methods::kFirstFigure)]}};
  nlohmann::json offers = nlohmann::json::array();
  if (methods::isTimed(m)) offers.push_back("timing");
  if (m.jacobian) offers.push_back("jacobian");
  if (m.gradient) offers.push_back("gradient");
  nlohmann::json j = {{"name", m.name},
                      {"computes", methods::toString(m.computes)},
                      {"provider", m.provider},
                      {"summary", m.summary},
                      {"label", m.style.label},
                      {"color", m.style.color},
                      {"marker", m.style.marker},
                      {"tolerance_class", methods::toString(m.tolerance)},
                      {"tolerance", methods::toleranceValue(m.tolerance)},
                      {"ratio_band", m.ratio_band},
                      {"figures", figures},
                      {"offers", offers},
                      {"aliases", m.aliases}};
  if (!m.validation_pair.empty()) j["validation_pair"] = m.validation_pair;
  return j;
}

}  // namespace

nlohmann::json methodsJson(const std::vector<const BenchMethod*>& list) {
  nlohmann::json a = nlohmann::json::array();
  for (const BenchMethod* m : list) a.push_back(methodJson(*m));
  return nlohmann::json{{"methods", a}};
}

nlohmann::json registryJson() {
  const methods::MethodRegistry& r = methods::methodRegistry();
  std::vector<const BenchMethod*> all;
  for (const BenchMethod& m : r.methods()) all.push_back(&m);
  nlohmann::json j = methodsJson(all);
  nlohmann::json peers = nlohmann::json::array();
  for (const peer::PeerInfo& p : r.peers()) peers.push_back({{"name", p.name}, {"version", p.version}});
  j["peers"] = peers;
  j["unavailable"] = r.unavailable();
  return j;
}

std::string methodsText() {
  const methods::MethodRegistry& r = methods::methodRegistry();
  std::string s = fmt::format("{:<18} {:<10} {:<25} {:<8} {:<18} {}\n", "method", "provider", "computes", "figures",
                              "offers", "summary");
  for (const BenchMethod& m : r.methods()) {
    std::string figures, offers;
    for (int f = methods::kFirstFigure; f < methods::kFirstFigure + methods::kFigures; ++f)
      if (m.inFigure(f)) figures += (figures.empty() ? "" : ",") + std::to_string(f);
    if (m.jacobian) offers += "eval";
    if (m.gradient) offers += std::string(offers.empty() ? "" : ",") + "grad";
    for (const std::string& a : m.aliases) offers += " (alias " + a + ")";
    s += fmt::format("{:<18} {:<10} {:<25} {:<8} {:<18} {}\n", m.name, m.provider, methods::toString(m.computes),
                     figures.empty() ? "-" : figures, offers.empty() ? "-" : offers, m.summary);
  }
  for (const peer::PeerInfo& p : r.peers()) s += fmt::format("peer {} {}\n", p.name, p.version);
  for (const std::string& u : r.unavailable()) s += "peer " + u + "\n";
  return s;
}

}  // namespace cmtm::cli
