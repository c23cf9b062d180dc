#include "common/edge/cli/scenario_options.hpp"

#include <cctype>
#include <map>
#include <sstream>

#include "common/core/link/link_layers.hpp"
#include "common/edge/config/scenario_io.hpp"

namespace ffteleop {

namespace po = boost::program_options;

void ScenarioOptions::add_to(po::options_description& options) {
  options.add_options()("preset", po::value(&preset)->default_value(preset),
                        "base scenario: paper (literal reference) or paper-calibrated")(
      "config", po::value(&config_path),
      "scenario file (protobuf text format) merged over the preset")(
      "passivity", po::value(&passivity)->value_name("METHOD"),
      ("passivity layer on the link (docs/passivity.md): " + link_layers().joined_names(", ") +
       "; the same as --set passivity.method=METHOD")
          .c_str())("set", po::value(&overrides)->composing(),
                    "override one field, PATH=VALUE as --print-config names it (repeatable)")(
      "print-config", po::bool_switch(&print_config), "print the effective scenario and exit");
}

Scenario ScenarioOptions::resolve() const {
  Scenario scenario = preset_scenario(preset);
  if (!config_path.empty()) scenario = load_scenario_file(config_path, scenario);
  std::vector<std::string> all = overrides;
  if (!passivity.empty()) {
    // Registry names are lower case; the flag also takes TDPA, WAVE, NONE.
    std::string method = passivity;
    for (char& c : method) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    all.insert(all.begin(), "passivity.method=" + method);
  }
  apply_overrides(scenario, all);  // validated once, so related fields can change together
  return scenario;
}

namespace {

// Flattens a text-format dump into "path.to.field" -> value, so that two
// scenarios can be compared field by field without a hand-kept field list.
std::map<std::string, std::string> flatten(const std::string& text) {
  std::map<std::string, std::string> fields;
  std::vector<std::string> path;
  std::map<std::string, int> repeat_index;
  std::istringstream lines(text);
  for (std::string line; std::getline(lines, line);) {
    const auto begin = line.find_first_not_of(' ');
    if (begin == std::string::npos) continue;
    line = line.substr(begin);
    if (line == "}") {
      path.pop_back();
      continue;
    }
    std::string prefix;
    for (const std::string& p : path) prefix += p + ".";
    if (line.size() > 2 && line.substr(line.size() - 2) == " {") {
      std::string name = line.substr(0, line.size() - 2);
      const int index = repeat_index[prefix + name]++;
      path.push_back(index > 0 ? name + "[" + std::to_string(index) + "]" : name);
      continue;
    }
    const auto colon = line.find(": ");
    if (colon == std::string::npos) continue;
    fields[prefix + line.substr(0, colon)] = line.substr(colon + 2);
  }
  return fields;
}

}  // namespace

std::vector<std::string> scenario_differences(const Scenario& reference, const Scenario& scenario) {
  const auto a = flatten(to_text(reference));
  const auto b = flatten(to_text(scenario));
  std::vector<std::string> changes;
  for (const auto& [field, value] : b) {
    if (field == "name") continue;
    const auto it = a.find(field);
    const std::string old_value = it == a.end() ? "(unset)" : it->second;
    if (old_value != value) changes.push_back(field + ": " + old_value + " -> " + value);
  }
  return changes;
}

}  // namespace ffteleop
