// Internal to ffteleop_dds: the Fast DDS entities behind a Participant.
#pragma once

#include <cstdint>
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <mutex>
#include <string>

namespace ffteleop::dds::detail {

inline constexpr const char* kCommandTopic = "ffteleop/command";
inline constexpr const char* kStateTopic = "ffteleop/state";
// docs/operator-sources.md: created on first use (operator_force_topic()),
// so that a participant that never reads or writes it needs no grant for it
// under DDS Security.
inline constexpr const char* kOperatorForceTopic = "ffteleop/operator_force";
// ffteleop-netem's statistics (idl/ffteleop.idl, NetemStats): created on first
// use too, for the same reason.
inline constexpr const char* kNetemStatsTopic = "ffteleop/netem_stats";

// Shared by the Participant and its endpoints (each holds a shared_ptr), so
// whichever is destroyed last deletes the DDS entities, never twice and never
// while a DataWriter or DataReader still uses them.
struct ParticipantCore {
  ParticipantCore() = default;
  ~ParticipantCore();
  ParticipantCore(const ParticipantCore&) = delete;
  ParticipantCore& operator=(const ParticipantCore&) = delete;

  std::string profiles_file;
  int domain_id = 0;
  std::int32_t participant_id = -1;  // RTPS participant id, held in this process
  eprosima::fastdds::dds::DomainParticipant* participant = nullptr;
  eprosima::fastdds::dds::Publisher* publisher = nullptr;
  eprosima::fastdds::dds::Subscriber* subscriber = nullptr;
  eprosima::fastdds::dds::Topic* command_topic = nullptr;
  eprosima::fastdds::dds::Topic* state_topic = nullptr;
  eprosima::fastdds::dds::Topic* operator_force_topic = nullptr;  // see kOperatorForceTopic
  std::mutex operator_force_topic_mutex;
  eprosima::fastdds::dds::Topic* netem_stats_topic = nullptr;  // see kNetemStatsTopic
  std::mutex netem_stats_topic_mutex;
};

// The ffteleop/operator_force topic of `core`, its type registered and the
// topic created on the first call; throws DdsError if Fast DDS refuses.
eprosima::fastdds::dds::Topic* operator_force_topic(ParticipantCore& core);
// The same for ffteleop/netem_stats.
eprosima::fastdds::dds::Topic* netem_stats_topic(ParticipantCore& core);

}  // namespace ffteleop::dds::detail
