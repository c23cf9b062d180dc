#include "common/core/metrics/claims.hpp"

#include <cmath>
#include <cstdio>

#include "common/core/control/controller_registry.hpp"

namespace ffteleop {

const Metrics* ControllerMetrics::find(std::string_view controller) const {
  for (const NamedMetrics& r : runs) {
    if (r.controller == controller) return &r.metrics;
  }
  return nullptr;
}

void ControllerMetrics::put(std::string_view controller, const Metrics& metrics) {
  for (NamedMetrics& r : runs) {
    if (r.controller == controller) {
      r.metrics = metrics;
      return;
    }
  }
  // Registry order first, then unregistered names in the order they came.
  const auto rank = [](std::string_view name) {
    const auto entries = controller_registry().entries();
    for (std::size_t i = 0; i < entries.size(); ++i) {
      if (entries[i].name == name) return i;
    }
    return entries.size();
  };
  auto at = runs.begin();
  while (at != runs.end() && rank(at->controller) <= rank(controller)) ++at;
  runs.insert(at, {std::string(controller), metrics});
}

bool ControllerMetrics::all_finite() const {
  for (const NamedMetrics& r : runs) {
    if (!r.metrics.finite) return false;
  }
  return true;
}

std::string_view verdict_name(ClaimVerdict verdict) {
  switch (verdict) {
    case ClaimVerdict::kReproduced:
      return "reproduced";
    case ClaimVerdict::kDirectionOnly:
      return "direction only";
    case ClaimVerdict::kNotReproduced:
      return "not reproduced";
    case ClaimVerdict::kUndefined:
      return "undefined";
  }
  return "?";
}

namespace {

std::string format_value(const std::optional<double>& v, double scale, const char* unit) {
  if (!v) return "n/a";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.3g %s", *v * scale, unit);
  return buf;
}

enum class Comparison {
  kRatio,    // "X % less": the ratio C / other should be near paper_ratio
  kNoWorse,  // "as smooth as": C / other ≤ 1 + tolerance is enough
};

// A claim on the ratio C / other of one metric; lower is better for every metric
// compared here.
ClaimCheck ratio_claim(std::string claim, std::string metric, double paper_ratio,
                       const std::optional<double>& c, const std::optional<double>& other,
                       double scale, const char* unit, Comparison comparison = Comparison::kRatio) {
  ClaimCheck check;
  check.claim = std::move(claim);
  check.metric = std::move(metric);
  check.paper_value = paper_ratio;
  char paper[32];
  std::snprintf(paper, sizeof paper, "%.2f", paper_ratio);
  check.paper = comparison == Comparison::kNoWorse ? "≤ 1 (no rougher)"
                : paper_ratio == 1.0               ? "≈ 1 (comparable)"
                                                   : paper;
  check.note = "C " + format_value(c, scale, unit) + ", other " + format_value(other, scale, unit);
  if (!c || !other || *other == 0.0) {
    check.verdict = ClaimVerdict::kUndefined;
    if (!c) check.note += "; C has no value (e.g. never settles)";
    if (!other) check.note += "; the baseline has no value";
    return check;
  }
  const double ratio = *c / *other;
  check.measured = ratio;
  const bool holds = comparison == Comparison::kNoWorse
                         ? ratio <= paper_ratio + kRatioTolerance
                         : std::abs(ratio - paper_ratio) <= kRatioTolerance;
  if (holds) {
    check.verdict = ClaimVerdict::kReproduced;
  } else if (paper_ratio < 1.0 && ratio <= 1.0 - kMeaningfulImprovement) {
    check.verdict = ClaimVerdict::kDirectionOnly;
  } else {
    check.verdict = ClaimVerdict::kNotReproduced;
  }
  return check;
}

// Settling: a baseline that never settles while C does counts as C better.
ClaimCheck settling_claim(std::string claim, double paper_ratio, const Metrics& c,
                          const Metrics& other) {
  ClaimCheck check = ratio_claim(std::move(claim), "collision_settling_s", paper_ratio,
                                 c.collision_settling_s, other.collision_settling_s, 1.0, "s");
  if (c.collision_settling_s && !other.collision_settling_s) {
    check.verdict = ClaimVerdict::kDirectionOnly;
    check.note += "; C settles, the baseline does not";
  } else if (!c.collision_settling_s && c.contact_time_s) {
    // Never settling is the opposite of settling faster, not a missing number.
    check.verdict = ClaimVerdict::kNotReproduced;
    check.note += "; C never settles within the run";
  }
  return check;
}

}  // namespace

std::string claim_roles_text() {
  std::string out;
  for (const char* role : {"A", "B", "C"}) {
    const ControllerEntry* e = controller_for_role(role);
    if (!out.empty()) out += ", ";
    // Appended piece by piece: GCC 12 warns (-Wrestrict, bug 105651) on
    // "literal" + std::string here.
    out += role;
    out += ' ';
    if (e != nullptr) {
      out += '`';
      out += e->name;
      out += '`';
    } else {
      out += "(none registered)";
    }
  }
  return out;
}

bool has_paper_roles(const ControllerMetrics& m) {
  for (const char* role : {"A", "B", "C"}) {
    const ControllerEntry* e = controller_for_role(role);
    if (e == nullptr || m.find(e->name) == nullptr) return false;
  }
  return true;
}

std::vector<ClaimCheck> check_claims(const ControllerMetrics& runs) {
  // The paper's roles, resolved through the registry; if one was not run,
  // every claim is undefined, with a note saying which.
  struct Roles {
    Metrics direct, backstepping, tuning;
  } m;
  std::string missing;
  const auto role = [&](const char* r, Metrics& slot) {
    const ControllerEntry* e = controller_for_role(r);
    const Metrics* found = e ? runs.find(e->name) : nullptr;
    if (found) {
      slot = *found;
    } else {
      slot = Metrics{};
      missing += std::string(missing.empty() ? "" : ", ") + r +
                 (e ? " (`" + std::string(e->name) + "`) was not run" : " is not registered");
    }
  };
  role("A", m.direct);
  role("B", m.backstepping);
  role("C", m.tuning);
  std::vector<ClaimCheck> checks;

  ClaimCheck rise;
  rise.claim = "reaches v_des in about 1.5 s, faster than A and B";
  rise.metric = "rise_time_s";
  rise.paper = "C ≈ 1.5 s, C < A, C < B";
  rise.paper_value = 1.5;
  rise.measured = m.tuning.rise_time_s;
  rise.note = "A " + format_value(m.direct.rise_time_s, 1, "s") + ", B " +
              format_value(m.backstepping.rise_time_s, 1, "s") + ", C " +
              format_value(m.tuning.rise_time_s, 1, "s");
  if (!m.tuning.rise_time_s || !m.direct.rise_time_s || !m.backstepping.rise_time_s) {
    rise.verdict = ClaimVerdict::kUndefined;
  } else {
    const double c = *m.tuning.rise_time_s;
    const bool fastest = c < *m.direct.rise_time_s && c < *m.backstepping.rise_time_s;
    const bool near = std::abs(c - 1.5) <= 0.25;
    rise.verdict = fastest && near ? ClaimVerdict::kReproduced
                   : fastest       ? ClaimVerdict::kDirectionOnly
                                   : ClaimVerdict::kNotReproduced;
  }
  checks.push_back(rise);

  checks.push_back(ratio_claim("puncture overshoot 50% less than A", "puncture_overshoot_mps", 0.5,
                               m.tuning.puncture_overshoot_mps, m.direct.puncture_overshoot_mps,
                               1e3, "mm/s"));
  checks.push_back(ratio_claim("puncture overshoot 25% less than B", "puncture_overshoot_mps", 0.75,
                               m.tuning.puncture_overshoot_mps,
                               m.backstepping.puncture_overshoot_mps, 1e3, "mm/s"));
  checks.push_back(
      settling_claim("settling after collision 90% shorter than A", 0.1, m.tuning, m.direct));
  checks.push_back(
      settling_claim("settling after collision 70% shorter than B", 0.3, m.tuning, m.backstepping));
  checks.push_back(ratio_claim("impact force 60% less than A", "impact_force_n", 0.4,
                               m.tuning.impact_force_n, m.direct.impact_force_n, 1e3, "mN"));
  checks.push_back(ratio_claim("impact force comparable to B", "impact_force_n", 1.0,
                               m.tuning.impact_force_n, m.backstepping.impact_force_n, 1e3, "mN"));
  checks.push_back(ratio_claim("control signal as smooth as A", "control_tv_n", 1.0,
                               m.tuning.control_tv_n, m.direct.control_tv_n, 1e3, "mN",
                               Comparison::kNoWorse));
  checks.push_back(ratio_claim("control signal as smooth as B", "control_tv_n", 1.0,
                               m.tuning.control_tv_n, m.backstepping.control_tv_n, 1e3, "mN",
                               Comparison::kNoWorse));
  if (!missing.empty()) {
    for (ClaimCheck& c : checks) {
      c.verdict = ClaimVerdict::kUndefined;
      c.measured.reset();
      c.note = "no metrics for " + missing;
    }
  }
  return checks;
}

}  // namespace ffteleop
