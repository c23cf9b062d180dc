// Experiment files (idl/experiment.proto) and the sweep points they define.
//
// load_experiment() reads and checks a file; expand_points() turns it into
// the runs, one per combination of axis values and controller, each with its
// scenario and impairments resolved and validated, so that a bad value is
// reported (file:line:column, axis, value) before anything runs.
#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "common/core/control/controller_registry.hpp"
#include "common/core/scenario/scenario.hpp"
#include "lab/live/link_impairments.hpp"

namespace ffteleop {

struct AxisTarget {
  std::string field;  // scenario path, e.g. "link.forward_delay_s"
  double scale = 1.0;
};

struct SweepAxis {
  std::string name;  // column name and {name} placeholder
  std::vector<AxisTarget> targets;
  // A number axis: the values. An axis of words (`strings`): the words, and
  // `values` holds their positions 0, 1, ... (so a point's axis_values stays
  // numeric); axis_value_text() gives either as text.
  std::vector<double> values;
  std::vector<std::string> strings;
  std::string where;  // "file:line:column" of the axis, for errors

  bool is_text() const { return !strings.empty(); }
};

struct SweepPoint {
  std::size_t index = 0;              // position in expand_points()' order
  std::string controller = "tuning";  // a name in the controller registry
  std::vector<double> axis_values;    // one per axis, in the experiment's order
  Scenario scenario;
  std::optional<LinkImpairments> link;  // nullopt: the scenario's constant delays
  // Identifies the point across reruns: "tuning|round_trip_delay_s=0.2".
  std::string key;
  // 16 hex digits over everything that decides the run's result (the
  // resolved scenario, the specs, the controller, the program version): a
  // rerun reuses a finished point only when its digest is unchanged.
  std::string digest;
};

// A point of the file's `point` list (idl/experiment.proto): its controller
// and the number fields it sets, in order.
struct ExplicitPoint {
  std::string controller;
  std::vector<std::pair<std::string, double>> sets;  // field path, value
  std::string where;                                 // "file:line:column", for errors
};

struct Experiment {
  std::string name;
  std::string path;                      // the file it was read from
  std::string preset;                    // "paper" or "paper-calibrated"
  Scenario scenario;                     // the preset with the file's changes
  std::vector<std::string> controllers;  // registry names; none given: all, in registry order
  std::optional<std::string> forward;    // spec templates ({axis} placeholders)
  std::optional<std::string> backward;
  std::string forward_where, backward_where;
  std::vector<SweepAxis> axes;
  // Points one by one (no axes then): expand_points() gives these, in order,
  // instead of the grid.
  std::vector<ExplicitPoint> explicit_points;
  double divergence_speed_mps = 0.01;
  // expand_points() of the above, filled in by load_experiment(), which
  // resolves every point to check the file.
  std::vector<SweepPoint> points;
};

// Reads and checks `path`. Throws ConfigError "<path>:<line>:<column>: <field>
// ...: <reason>" for syntax errors, unknown fields and bad values, and for a
// sweep of more than `max_points` points (a million by default).
Experiment load_experiment(const std::string& path, std::size_t max_points = 1'000'000);

// Every point: axis combinations in order (the first axis slowest), each with
// every controller. Throws ConfigError naming the axis, its value and the
// field when a combination gives an invalid scenario or impairment spec.
std::vector<SweepPoint> expand_points(const Experiment& experiment);

// A point's digest (SweepPoint::digest) from its key, resolved scenario,
// impairments and the divergence speed, with the program version: what
// expand_points() gives each point, for points made elsewhere (ffteleop tune).
std::string point_digest(const std::string& key, const Scenario& scenario,
                         const std::optional<LinkImpairments>& link, double divergence_speed_mps);

// Marks every point as run by the idealized simulator (no safety path): its
// digest changes, so a results store never mixes idealized rows with rows of
// the default simulator, nor resumes one from the other.
void mark_idealized(Experiment& experiment);

// The shortest decimal that reads back as `value` ("0.2", "1000000", "-3.5").
std::string format_axis_value(double value);

// A point's value on `axis` as text: the word of an axis of strings, else
// format_axis_value(value).
std::string axis_value_text(const SweepAxis& axis, double value);

// The axis name that `--passivity` adds or replaces.
inline constexpr const char* kPassivityAxisName = "passivity";

// `ffteleop sweep --passivity A,B,...`: replaces the values of the axis that
// sets passivity.method (the only target it may have), or appends an axis
// "passivity" that does; then expands the points again. Throws ConfigError
// "--passivity: ..." for an empty list, a repeated name or a name that is not
// a registered link layer (common/core/link/link_layers.hpp).
void override_passivity_axis(Experiment& experiment, const std::vector<std::string>& methods,
                             std::size_t max_points = 1'000'000);

// The experiment file at `path` with the same change as
// override_passivity_axis(), in protobuf text format (the file's comments are
// not kept): what a sweep with --passivity keeps as OUT/experiment.pbtxt, so
// that `ffteleop report OUT` sees the same points.
std::string experiment_text_with_passivity(const std::string& path,
                                           const std::vector<std::string>& methods);

// The experiment file at `path` as a file of explicit points: its `tune`
// section and axes dropped, `name` set, `points` as its `point` list, in
// protobuf text format (comments not kept). What `ffteleop tune --slurm`
// submits for a round (docs/cluster.md §5); its points have the keys and
// digests of the tune's own evaluations.
std::string experiment_text_with_points(const std::string& path, const std::string& name,
                                        const std::vector<ExplicitPoint>& points);

// "{name}" in `text` replaced by the axis values; throws ConfigError (source
// `where`) for a placeholder that names no axis.
std::string substitute_axes(const std::string& text, const std::vector<SweepAxis>& axes,
                            const std::vector<double>& values, const std::string& where);

}  // namespace ffteleop
