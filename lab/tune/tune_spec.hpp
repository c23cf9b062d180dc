// Reading the `tune` section of an experiment file (idl/experiment.proto,
// docs/tuning.md §2): every parameter, objective, constraint and search
// setting checked before anything runs, errors located as the experiment's
// are ("file:line:column: field = value: reason").
#pragma once

#include <string>
#include <vector>

#include "lab/sweep/experiment.hpp"
#include "lab/tune/tune_model.hpp"

namespace ffteleop {

struct TuneExperiment {
  Experiment experiment;  // the base: scenario, controllers, impairments
  tune::TuneSpec spec;
};

// Throws ConfigError for a bad file (see load_experiment) or a bad tune
// section: no section, an axis, bad bounds (from >= to, LOG with from <= 0, a
// bound the field refuses), an unknown path or one given twice, an empty
// objective, an unknown metric, claims_distance without the controllers
// playing A, B and C, an unknown algorithm.
TuneExperiment load_tune(const std::string& path);

// The evaluation's scenario for `controller` (the base with the parameters
// that apply to it) and its point; throws ConfigError when the values break
// a scenario rule (then nothing can run). `key`: "tuning|backstepping.g1=2.5".
SweepPoint tune_point(const TuneExperiment& t, const std::string& controller,
                      const std::vector<double>& values);

// The same point as a `point` entry of a file of points (idl/experiment.proto):
// the parameters that apply to `controller`, in the file's order. Such a file
// gives it tune_point()'s key and digest (ffteleop tune --slurm, docs/cluster.md §5).
ExplicitPoint tune_explicit_point(const TuneExperiment& t, const std::string& controller,
                                  const std::vector<double>& values);

// "backstepping.g1=2.5, simulation.duration_s=1.7".
std::string describe_values(const std::vector<tune::Param>& params,
                            const std::vector<double>& values);

}  // namespace ffteleop
