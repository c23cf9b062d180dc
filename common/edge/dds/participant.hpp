// A DDS domain participant configured from the project's Fast DDS XML profiles
// (deploy/dds/ffteleop_profiles.xml). QoS lives in the profiles, not in code.
// Fast DDS types stay out of this header: callers see only standard types.
#pragma once

#include <memory>
#include <stdexcept>
#include <string>

#include "common/edge/dds/network_options.hpp"

namespace ffteleop::dds {

// Every failure to set up DDS (bad profile file, unknown profile, entity
// creation refused) is reported as a DdsError whose message names the cause.
class DdsError : public std::runtime_error {
 public:
  using runtime_error::runtime_error;
};

struct ParticipantOptions {
  int domain_id = 0;
  // Empty: default_profiles_file().
  std::string profiles_file;
  // Empty: the profile of network.discovery (participant_profile_for()).
  std::string participant_profile;
  // Participant name shown by DDS tools, e.g. "ffteleop-slave". Empty: the
  // profile's name.
  std::string name;
  // Interfaces, peers, discovery server and security, applied over the
  // profile (checked with find_problem(); a problem throws DdsError).
  NetworkOptions network;
};

// $FFTELEOP_DDS_PROFILES if set and not empty; else
// <dir of the executable>/../share/ffteleop/dds/ffteleop_profiles.xml if that
// file exists (an installed tree); else the source tree's
// deploy/dds/ffteleop_profiles.xml (a build tree).
std::string default_profiles_file();

namespace detail {
struct ParticipantCore;
}

// Owns the DomainParticipant, one publisher, one subscriber and the two topics
// `ffteleop/command` and `ffteleop/state`. Endpoints created on it share
// ownership of these entities, so a Participant may be destroyed before its
// endpoints: the DDS entities are deleted when the last of them goes.
class Participant {
 public:
  explicit Participant(const ParticipantOptions& options);
  ~Participant();
  Participant(const Participant&) = delete;
  Participant& operator=(const Participant&) = delete;

  int domain_id() const;
  const std::string& profiles_file() const;

  // For the endpoints in this library.
  const std::shared_ptr<detail::ParticipantCore>& core() const { return core_; }

 private:
  std::shared_ptr<detail::ParticipantCore> core_;
};

}  // namespace ffteleop::dds
