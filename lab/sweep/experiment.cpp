#include "lab/sweep/experiment.hpp"

#include <google/protobuf/text_format.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <set>

#include "common/core/link/link_layers.hpp"
#include "common/edge/config/scenario_io.hpp"
#include "common/edge/config/scenario_proto.hpp"
#include "ffteleop/version.hpp"
#include "idl/experiment.pb.h"
#include "lab/sweep/file_locations.hpp"

namespace ffteleop {

namespace pb = google::protobuf;

namespace {

constexpr std::size_t kMaxAxisValues = 10'000;

// Column names of the results that an axis must not shadow.
const std::set<std::string>& reserved_names() {
  static const std::set<std::string> names = {"index",    "key",     "digest",   "controller",
                                              "diverged", "forward", "backward", "scenario"};
  return names;
}

[[noreturn]] void fail(const std::string& where, const std::string& message) {
  throw ConfigError(where + ": " + message);
}

bool is_axis_name(const std::string& name) {
  if (name.empty() || name.size() > 64 || name[0] < 'a' || name[0] > 'z') return false;
  for (const char c : name) {
    if (!((c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_')) return false;
  }
  return true;
}

bool is_experiment_name(const std::string& name) {
  if (name.empty() || name.size() > 64 || name == "." || name == "..") return false;
  for (const char c : name) {
    if (!((c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '-' ||
          c == '_' || c == '.')) {
      return false;
    }
  }
  return true;
}

std::vector<double> range_values(const config::Range& range, const std::string& where) {
  if (!range.has_from() || !range.has_to() || !range.has_step()) {
    fail(where, "range needs from, to and step");
  }
  const double from = range.from(), to = range.to(), step = range.step();
  if (!std::isfinite(from) || !std::isfinite(to) || !std::isfinite(step)) {
    fail(where, "range from/to/step must be finite");
  }
  if (to < from) {
    fail(where, "range to = " + format_axis_value(to) + ": must be >= from (" +
                    format_axis_value(from) + ")");
  }
  if (step <= 0) fail(where, "range step = " + format_axis_value(step) + ": must be > 0");
  const double count = std::floor((to - from) / step + 1e-6) + 1;
  if (count > static_cast<double>(kMaxAxisValues)) {
    fail(where, "range gives " + format_axis_value(count) + " values: at most " +
                    std::to_string(kMaxAxisValues));
  }
  std::vector<double> values;
  for (std::size_t i = 0; i < static_cast<std::size_t>(count); ++i) {
    // from + i·step, not a running sum: 0.1 + 0.1 + 0.1 drifts.
    double v = from + static_cast<double>(i) * step;
    if (std::abs(v) < step * 1e-9) v = 0.0;  // no "-0" or 1e-17 in the results
    values.push_back(std::min(v, to));
  }
  return values;
}

// Placeholder names in a spec template; throws on an unmatched brace.
std::vector<std::string> placeholders(const std::string& text, const std::string& where) {
  std::vector<std::string> names;
  std::size_t pos = 0;
  while ((pos = text.find_first_of("{}", pos)) != std::string::npos) {
    if (text[pos] == '}') fail(where, "'}' at column " + std::to_string(pos + 1) + " without '{'");
    const std::size_t end = text.find('}', pos);
    if (end == std::string::npos) {
      fail(where, "'{' at column " + std::to_string(pos + 1) + " is not closed");
    }
    names.push_back(text.substr(pos + 1, end - pos - 1));
    pos = end + 1;
  }
  return names;
}

std::uint64_t fnv1a(std::uint64_t hash, const std::string& text) {
  for (const char c : text) {
    hash ^= static_cast<unsigned char>(c);
    hash *= 1099511628211ULL;
  }
  return hash ^ 0xff;  // separates "ab"+"c" from "a"+"bc"
}

std::string strip_source(const std::string& message, const std::string& source) {
  const std::string prefix = source + ": ";
  return message.starts_with(prefix) ? message.substr(prefix.size()) : message;
}

}  // namespace

std::string point_digest(const std::string& key, const Scenario& scenario,
                         const std::optional<LinkImpairments>& link, double divergence_speed_mps) {
  std::uint64_t hash = 14695981039346656037ULL;
  hash = fnv1a(hash, kVersion);
  hash = fnv1a(hash, key);
  hash = fnv1a(hash, to_text(scenario));
  hash = fnv1a(hash, link ? link->forward.text : "-");
  hash = fnv1a(hash, link ? link->backward.text : "-");
  hash = fnv1a(hash, format_axis_value(divergence_speed_mps));
  char digest[17];
  std::snprintf(digest, sizeof digest, "%016llx", static_cast<unsigned long long>(hash));
  return digest;
}

void mark_idealized(Experiment& experiment) {
  for (SweepPoint& p : experiment.points) {
    const std::uint64_t hash = fnv1a(std::stoull(p.digest, nullptr, 16), "idealized");
    char digest[17];
    std::snprintf(digest, sizeof digest, "%016llx", static_cast<unsigned long long>(hash));
    p.digest = digest;
  }
}

std::string format_axis_value(double value) {
  char buf[400];
  const auto result = std::to_chars(buf, buf + sizeof buf, value, std::chars_format::fixed);
  if (result.ec != std::errc()) return std::to_string(value);
  std::string text(buf, result.ptr);
  if (text == "-0") text = "0";
  return text;
}

std::string axis_value_text(const SweepAxis& axis, double value) {
  if (!axis.is_text()) return format_axis_value(value);
  const auto i = static_cast<std::size_t>(value);
  return i < axis.strings.size() ? axis.strings[i] : format_axis_value(value);
}

std::string substitute_axes(const std::string& text, const std::vector<SweepAxis>& axes,
                            const std::vector<double>& values, const std::string& where) {
  std::string out;
  std::size_t pos = 0;
  for (;;) {
    const std::size_t open = text.find('{', pos);
    if (open == std::string::npos) break;
    const std::size_t close = text.find('}', open);
    if (close == std::string::npos) {
      fail(where, "'{' at column " + std::to_string(open + 1) + " is not closed");
    }
    const std::string name = text.substr(open + 1, close - open - 1);
    std::size_t i = 0;
    while (i < axes.size() && axes[i].name != name) ++i;
    if (i == axes.size()) fail(where, "{" + name + "}: no axis of that name");
    out += text.substr(pos, open - pos) + axis_value_text(axes[i], values[i]);
    pos = close + 1;
  }
  return out + text.substr(pos);
}

Experiment load_experiment(const std::string& path, std::size_t max_points) {
  config::Experiment proto;
  FileLocations where(path, config::Experiment::descriptor());
  read_text_format_file(path, proto, where.tree());

  Experiment e;
  e.path = path;
  e.name = proto.has_name() ? proto.name() : std::filesystem::path(path).stem().string();
  if (!is_experiment_name(e.name)) {
    fail(where.at({{"name", -1}}),
         "name = \"" + e.name + "\": letters, digits, '-', '_' and '.' only, 1 to 64 of them");
  }

  e.preset = proto.has_preset() ? proto.preset() : "paper";
  Scenario base;
  try {
    base = preset_scenario(e.preset);
  } catch (const ConfigError& error) {
    fail(where.at({{"preset", -1}}), strip_source(error.what(), "preset"));
  }
  e.scenario = merge_scenario(proto.scenario(), base, path, where.nested("scenario"));

  for (int i = 0; i < proto.controllers_size(); ++i) {
    const std::string& name = proto.controllers(i);
    if (controller_registry().find(name) == nullptr) {
      fail(where.at({{"controllers", i}}),
           "controllers = \"" + name + "\": " + controller_registry().unknown_name_message(name));
    }
    for (const std::string& seen : e.controllers) {
      if (seen == name) {
        fail(where.at({{"controllers", i}}), "controllers = \"" + name + "\": given twice");
      }
    }
    e.controllers.push_back(name);
  }
  if (e.controllers.empty()) {
    e.controllers = controller_registry().names();
  }

  std::set<std::string> targeted_fields;
  std::size_t points = e.controllers.size();
  for (int i = 0; i < proto.axis_size(); ++i) {
    const config::Axis& a = proto.axis(i);
    const bool text = a.strings_size() > 0;
    SweepAxis axis;
    axis.where = where.at({{"axis", i}});
    axis.name = a.name();
    if (!is_axis_name(axis.name)) {
      fail(where.at({{"axis", i}, {"name", -1}}),
           "axis name = \"" + axis.name +
               "\": a lower-case letter, then lower-case letters, digits and '_' (at most 64)");
    }
    if (reserved_names().count(axis.name) != 0) {
      fail(where.at({{"axis", i}, {"name", -1}}),
           "axis name = \"" + axis.name + "\": reserved for a result column");
    }
    for (const SweepAxis& other : e.axes) {
      if (other.name == axis.name) {
        fail(where.at({{"axis", i}, {"name", -1}}),
             "axis name = \"" + axis.name + "\": given twice");
      }
    }
    for (int j = 0; j < a.set_size(); ++j) {
      const config::Target& t = a.set(j);
      const std::string at = where.at({{"axis", i}, {"set", j}});
      const auto chain = find_field_path(t.field());
      if (chain.empty()) {
        fail(at,
             "axis " + axis.name + " set field = \"" + t.field() + "\": no such scenario field");
      }
      const auto type = chain.back()->cpp_type();
      if (text) {
        if (type != pb::FieldDescriptor::CPPTYPE_STRING &&
            type != pb::FieldDescriptor::CPPTYPE_ENUM) {
          fail(at, "axis " + axis.name + " set field = \"" + t.field() +
                       "\": not a text field (an axis of strings sets text fields only)");
        }
        if (t.has_scale()) {
          fail(at, "axis " + axis.name + " set scale: an axis of strings takes no scale");
        }
      } else if (type != pb::FieldDescriptor::CPPTYPE_DOUBLE &&
                 type != pb::FieldDescriptor::CPPTYPE_FLOAT &&
                 type != pb::FieldDescriptor::CPPTYPE_INT32 &&
                 type != pb::FieldDescriptor::CPPTYPE_INT64) {
        fail(at, "axis " + axis.name + " set field = \"" + t.field() + "\": not a number field");
      }
      if (!targeted_fields.insert(t.field()).second) {
        fail(at, "axis " + axis.name + " set field = \"" + t.field() +
                     "\": already set by another axis or target");
      }
      const double scale = t.has_scale() ? t.scale() : 1.0;
      if (!std::isfinite(scale) || scale == 0.0) {
        fail(at, "axis " + axis.name + " set scale = " + format_axis_value(scale) +
                     ": must be finite and non-zero");
      }
      axis.targets.push_back({t.field(), scale});
    }
    if ((a.values_size() > 0) + a.has_range() + text > 1) {
      fail(axis.where, "axis " + axis.name + ": give values, range or strings, only one of them");
    }
    if (text) {
      if (a.strings_size() > static_cast<int>(kMaxAxisValues)) {
        fail(axis.where,
             "axis " + axis.name + ": at most " + std::to_string(kMaxAxisValues) + " values");
      }
      for (int j = 0; j < a.strings_size(); ++j) {
        const std::string& word = a.strings(j);
        const std::string at = where.at({{"axis", i}, {"strings", j}});
        for (const std::string& seen : axis.strings) {
          if (seen == word)
            fail(at, "axis " + axis.name + " strings = \"" + word + "\": given twice");
        }
        // Each word must be a valid value of every field it sets (for
        // passivity.method: a name in the link_layers() registry).
        std::vector<std::string> assignments;
        for (const AxisTarget& target : axis.targets)
          assignments.push_back(target.field + "=" + word);
        Scenario probe = e.scenario;
        try {
          apply_overrides(probe, assignments);
        } catch (const ConfigError& error) {
          fail(at, "axis " + axis.name + " strings = \"" + word +
                       "\": " + strip_source(error.what(), "--set"));
        }
        axis.strings.push_back(word);
        axis.values.push_back(static_cast<double>(j));
      }
    } else if (a.has_range()) {
      axis.values = range_values(a.range(), where.at({{"axis", i}, {"range", -1}}));
    } else {
      for (int j = 0; j < a.values_size(); ++j) {
        if (!std::isfinite(a.values(j))) {
          fail(where.at({{"axis", i}, {"values", j}}),
               "axis " + axis.name + " values: must be finite");
        }
        axis.values.push_back(a.values(j));
      }
      if (axis.values.empty()) fail(axis.where, "axis " + axis.name + ": no values and no range");
      if (axis.values.size() > kMaxAxisValues) {
        fail(axis.where,
             "axis " + axis.name + ": at most " + std::to_string(kMaxAxisValues) + " values");
      }
    }
    points *= axis.values.size();
    if (points > max_points) {
      fail(axis.where, "the sweep would have more than " + std::to_string(max_points) + " points");
    }
    e.axes.push_back(std::move(axis));
  }

  if (proto.point_size() > 0 && proto.axis_size() > 0) {
    fail(where.at({{"point", 0}}), "point: a file gives axes or points, not both");
  }
  if (static_cast<std::size_t>(proto.point_size()) > max_points) {
    fail(where.at({{"point", 0}}),
         "the file would have more than " + std::to_string(max_points) + " points");
  }
  for (int i = 0; i < proto.point_size(); ++i) {
    const config::Point& p = proto.point(i);
    ExplicitPoint point;
    point.where = where.at({{"point", i}});
    point.controller = p.controller();
    if (std::find(e.controllers.begin(), e.controllers.end(), point.controller) ==
        e.controllers.end()) {
      fail(where.at({{"point", i}, {"controller", -1}}),
           "point controller = \"" + point.controller + "\": not one of the file's controllers");
    }
    for (int j = 0; j < p.set_size(); ++j) {
      const config::PointSet& ps = p.set(j);
      const std::string at = where.at({{"point", i}, {"set", j}});
      const auto chain = find_field_path(ps.field());
      if (chain.empty())
        fail(at, "point set field = \"" + ps.field() + "\": no such scenario field");
      const auto type = chain.back()->cpp_type();
      if (type != pb::FieldDescriptor::CPPTYPE_DOUBLE &&
          type != pb::FieldDescriptor::CPPTYPE_FLOAT &&
          type != pb::FieldDescriptor::CPPTYPE_INT32 &&
          type != pb::FieldDescriptor::CPPTYPE_INT64) {
        fail(at, "point set field = \"" + ps.field() + "\": not a number field");
      }
      for (const auto& [field, value] : point.sets) {
        if (field == ps.field()) fail(at, "point set field = \"" + ps.field() + "\": given twice");
      }
      if (!std::isfinite(ps.value())) fail(at, "point set value: must be finite");
      point.sets.emplace_back(ps.field(), ps.value());
    }
    e.explicit_points.push_back(std::move(point));
  }

  std::set<std::string> used;
  if (proto.has_forward()) {
    e.forward = proto.forward();
    e.forward_where = where.at({{"forward", -1}});
  }
  if (proto.has_backward()) {
    e.backward = proto.backward();
    e.backward_where = where.at({{"backward", -1}});
  }
  for (const auto& [spec, at] :
       {std::pair{e.forward, e.forward_where}, std::pair{e.backward, e.backward_where}}) {
    if (!spec) continue;
    for (const std::string& name : placeholders(*spec, at)) {
      bool known = false;
      for (const SweepAxis& axis : e.axes) known = known || axis.name == name;
      if (!known) fail(at, "{" + name + "}: no axis of that name");
      used.insert(name);
    }
  }
  for (const SweepAxis& axis : e.axes) {
    if (axis.targets.empty() && used.count(axis.name) == 0) {
      fail(axis.where, "axis " + axis.name + " changes nothing: give it `set` targets or use {" +
                           axis.name + "} in forward or backward");
    }
  }

  const double v_des = std::abs(e.scenario.operator_model.desired_velocity_mps);
  e.divergence_speed_mps = v_des > 0 ? 10.0 * v_des : 0.01;
  if (proto.has_divergence_speed_mps()) {
    e.divergence_speed_mps = proto.divergence_speed_mps();
    if (!std::isfinite(e.divergence_speed_mps) || e.divergence_speed_mps <= 0) {
      fail(where.at({{"divergence_speed_mps", -1}}),
           "divergence_speed_mps = " + format_axis_value(e.divergence_speed_mps) + ": must be > 0");
    }
  }
  // Every point resolves, or the file is refused now rather than mid-sweep.
  e.points = expand_points(e);
  return e;
}

void override_passivity_axis(Experiment& e, const std::vector<std::string>& methods,
                             std::size_t max_points) {
  constexpr const char* kField = "passivity.method";
  if (!e.explicit_points.empty()) {
    fail("--passivity", "a file of points (`point`) has no axes to add one to");
  }
  if (methods.empty()) {
    fail("--passivity", "no method given (registered: " + link_layers().joined_names() + ")");
  }
  SweepAxis axis;
  for (const std::string& name : methods) {
    if (link_layers().find(name) == nullptr) {
      fail("--passivity", link_layers().unknown_name_message(name));
    }
    for (const std::string& seen : axis.strings) {
      if (seen == name) fail("--passivity", "'" + name + "': given twice");
    }
    axis.values.push_back(static_cast<double>(axis.strings.size()));
    axis.strings.push_back(name);
  }
  SweepAxis* existing = nullptr;
  for (SweepAxis& a : e.axes) {
    for (const AxisTarget& t : a.targets) {
      if (t.field == kField) existing = &a;
    }
  }
  if (existing != nullptr) {
    if (existing->targets.size() != 1 || !existing->is_text()) {
      fail(existing->where,
           "axis " + existing->name +
               " sets passivity.method with other fields or numbers: --passivity "
               "can replace only an axis of strings that sets passivity.method alone");
    }
    existing->strings = axis.strings;
    existing->values = axis.values;
  } else {
    for (const SweepAxis& a : e.axes) {
      if (a.name == kPassivityAxisName) {
        fail(a.where,
             std::string("axis ") + kPassivityAxisName +
                 " exists and does not set passivity.method: --passivity cannot add its axis");
      }
    }
    axis.name = kPassivityAxisName;
    axis.targets.push_back({kField, 1.0});
    axis.where = "--passivity";
    e.axes.push_back(std::move(axis));
  }
  std::size_t points = e.controllers.size();
  for (const SweepAxis& a : e.axes) points *= a.values.size();
  if (points > max_points) {
    fail("--passivity", "the sweep would have more than " + std::to_string(max_points) + " points");
  }
  e.points = expand_points(e);
}

std::string experiment_text_with_passivity(const std::string& path,
                                           const std::vector<std::string>& methods) {
  config::Experiment proto;
  read_text_format_file(path, proto);
  config::Axis* axis = nullptr;
  for (config::Axis& a : *proto.mutable_axis()) {
    for (const config::Target& t : a.set()) {
      if (t.field() == "passivity.method") axis = &a;
    }
  }
  if (axis == nullptr) {
    axis = proto.add_axis();
    axis->set_name(kPassivityAxisName);
    axis->add_set()->set_field("passivity.method");
  }
  axis->clear_strings();
  for (const std::string& m : methods) axis->add_strings(m);
  pb::TextFormat::Printer printer;
  printer.SetUseUtf8StringEscaping(true);
  std::string text;
  printer.PrintToString(proto, &text);
  return text;
}

namespace {

// The `point` list: each keyed and resolved as ffteleop tune's evaluations
// are (lab/tune/tune_spec.cpp tune_point), so their digests are the same.
std::vector<SweepPoint> expand_explicit_points(const Experiment& e) {
  std::vector<SweepPoint> points;
  std::set<std::string> keys;
  for (const ExplicitPoint& x : e.explicit_points) {
    SweepPoint p;
    p.index = points.size();
    p.controller = x.controller;
    p.scenario = e.scenario;
    p.key = x.controller;
    std::vector<std::string> assignments;
    for (const auto& [field, value] : x.sets) {
      const std::string text = format_axis_value(value);
      assignments.push_back(field + "=" + text);
      p.key += "|" + field + "=" + text;
    }
    if (!keys.insert(p.key).second) fail(x.where, "point " + p.key + ": given twice");
    try {
      apply_overrides(p.scenario, assignments);
    } catch (const ConfigError& error) {
      fail(x.where, "point " + p.key + ": " + strip_source(error.what(), "--set"));
    }
    if (e.forward || e.backward) {
      try {
        p.link = link_impairments(p.scenario, e.forward, e.backward);
      } catch (const ConfigError& error) {
        fail(x.where, "point " + p.key + ": impairments: " + error.what());
      }
    }
    p.digest = point_digest(p.key, p.scenario, p.link, e.divergence_speed_mps);
    points.push_back(std::move(p));
  }
  return points;
}

}  // namespace

std::string experiment_text_with_points(const std::string& path, const std::string& name,
                                        const std::vector<ExplicitPoint>& points) {
  config::Experiment proto;
  read_text_format_file(path, proto);
  proto.clear_tune();
  proto.clear_axis();
  proto.clear_point();
  proto.set_name(name);
  for (const ExplicitPoint& x : points) {
    config::Point* p = proto.add_point();
    p->set_controller(x.controller);
    for (const auto& [field, value] : x.sets) {
      config::PointSet* set = p->add_set();
      set->set_field(field);
      set->set_value(value);
    }
  }
  pb::TextFormat::Printer printer;
  printer.SetUseUtf8StringEscaping(true);
  std::string text;
  printer.PrintToString(proto, &text);
  return text;
}

std::vector<SweepPoint> expand_points(const Experiment& e) {
  if (!e.explicit_points.empty()) return expand_explicit_points(e);
  std::vector<SweepPoint> points;
  std::vector<std::size_t> at(e.axes.size(), 0);  // odometer over the axes
  for (;;) {
    std::vector<double> values;
    std::string description;
    std::vector<std::string> assignments;
    for (std::size_t i = 0; i < e.axes.size(); ++i) {
      const SweepAxis& axis = e.axes[i];
      values.push_back(axis.values[at[i]]);
      description += "|" + axis.name + "=" + axis_value_text(axis, values.back());
      for (const AxisTarget& t : axis.targets) {
        assignments.push_back(
            t.field + "=" +
            (axis.is_text() ? axis.strings[at[i]] : format_axis_value(values.back() * t.scale)));
      }
    }
    auto where_axes = [&] {
      return description.empty() ? std::string() : " at " + description.substr(1);
    };
    Scenario scenario = e.scenario;
    try {
      apply_overrides(scenario, assignments);
    } catch (const ConfigError& error) {
      // The problem names a field first: point at the axis that sets it.
      const std::string message = strip_source(error.what(), "--set");
      std::string where = e.path;
      for (const SweepAxis& axis : e.axes) {
        for (const AxisTarget& t : axis.targets) {
          if (message.starts_with(t.field) && where == e.path) where = axis.where;
        }
      }
      fail(where, "sweep point" + where_axes() + ": " + message);
    }
    std::optional<LinkImpairments> link;
    if (e.forward || e.backward) {
      std::optional<std::string> forward, backward;
      if (e.forward) forward = substitute_axes(*e.forward, e.axes, values, e.forward_where);
      if (e.backward) backward = substitute_axes(*e.backward, e.axes, values, e.backward_where);
      try {
        link = link_impairments(scenario, forward, backward);
      } catch (const ConfigError& error) {
        std::string message = error.what();
        const bool forward_bad = message.starts_with("--netem-forward");
        const std::string where = forward_bad ? e.forward_where : e.backward_where;
        message = strip_source(strip_source(message, "--netem-forward"), "--netem-backward");
        fail(where.empty() ? e.path : where, std::string(forward_bad ? "forward" : "backward") +
                                                 " '" +
                                                 (forward_bad ? forward : backward).value_or("") +
                                                 "'" + where_axes() + ": " + message);
      }
    }
    for (const std::string& name : e.controllers) {
      SweepPoint p;
      p.index = points.size();
      p.controller = name;
      p.axis_values = values;
      p.scenario = scenario;
      p.link = link;
      p.key = name + description;
      p.digest = point_digest(p.key, scenario, link, e.divergence_speed_mps);
      points.push_back(std::move(p));
    }
    std::size_t i = e.axes.size();
    while (i > 0 && ++at[i - 1] == e.axes[i - 1].values.size()) at[--i] = 0;
    if (i == 0) break;
  }
  return points;
}

}  // namespace ffteleop
