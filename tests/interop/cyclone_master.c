// A master written against Cyclone DDS instead of Fast DDS (issue #7 item 6):
// types from our idl/ffteleop.idl by Cyclone's idlc, QoS as in
// deploy/dds/ffteleop_profiles.xml, and nothing of ours linked in. It
// publishes ffteleop/command at 1 kHz and takes ffteleop/state; if
// ffteleop-slave follows it, our wire contract is plain DDS.
//
//   cyclone_master --domain N [--seconds S] [--force F] [--match-timeout S] [--rt]
//
// Prints key=value lines (see usage()). Exit status: 0 when states arrived,
// 1 when none did (or nothing matched), 2 on bad arguments, 3 on DDS errors.
#define _POSIX_C_SOURCE 200809L

#include <errno.h>
#include <math.h>
#include <sched.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/mman.h>
#include <time.h>
#include <unistd.h>

#include "dds/dds.h"
#include "ffteleop.h"

// Used when CYCLONEDDS_URI is unset: Cyclone, like Fast DDS, would otherwise
// announce itself on every interface (docs/platform.md). lo carries no multicast
// (Cyclone would only warn and turn it off). Fixed participant indices give
// well-known unicast ports, which the Fast DDS loopback profile's initial
// peers (127.0.0.1, ids 0..9) reach; the peer list lets us reach it.
static const char kLoopbackConfig[] =
    "<General><Interfaces><NetworkInterface name=\"lo\"/></Interfaces>"
    "<AllowMulticast>false</AllowMulticast></General>"
    "<Discovery><ParticipantIndex>auto</ParticipantIndex>"
    "<MaxAutoParticipantIndex>9</MaxAutoParticipantIndex>"
    "<Peers><Peer address=\"127.0.0.1\"/></Peers></Discovery>";

enum { kBatch = 64 };
static const int64_t kPeriodNs = 1000000;  // 1 kHz, the slave's loop rate

static void usage(FILE* out) {
  fprintf(out,
          "Usage: cyclone_master --domain N [--seconds S] [--force F] [--match-timeout S]\n"
          "                      [--rt]\n"
          "\n"
          "A Cyclone DDS master for ffteleop-slave: waits until its ffteleop/command writer\n"
          "and ffteleop/state reader match the slave's, then for S seconds (default 5)\n"
          "publishes a ForceCommand every 1 ms (seq from 1, phase MOVE, a smooth ramp from\n"
          "0 to F newtons over 1 s, default 0.3, |F| <= 1) and takes every SlaveState.\n"
          "Keeps to loopback unless CYCLONEDDS_URI says otherwise. --match-timeout: how\n"
          "long to wait for the slave (default 10 s). --rt: SCHED_FIFO 80 and mlockall, as\n"
          "ffteleop-master --rt (the loop's jitter otherwise bunches commands).\n"
          "\n"
          "Prints key=value lines: matched, matched_after_ms, commands_sent, write_errors,\n"
          "states_received, states_active, states_safe_hold, states_fault, state_seq_gaps,\n"
          "first_state_status, last_state_status, max_command_seq_echoed, rtt_mean_us,\n"
          "rtt_max_us (now - echoed command stamp, includes the slave's 1 ms loop),\n"
          "state_deadline_misses.\n"
          "Exit status: 0 when states arrived, 1 when none did, 2 on bad arguments,\n"
          "3 on DDS errors.\n");
}

static int64_t clock_ns(clockid_t clock) {
  struct timespec t;
  clock_gettime(clock, &t);
  return (int64_t)t.tv_sec * 1000000000 + t.tv_nsec;
}

static void sleep_until(int64_t monotonic_ns) {
  struct timespec t = {(time_t)(monotonic_ns / 1000000000), (long)(monotonic_ns % 1000000000)};
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &t, NULL) == EINTR) {
  }
}

// Whole string as a finite number, or failure.
static int parse_double(const char* text, double* value) {
  char* end = NULL;
  errno = 0;
  *value = strtod(text, &end);
  return errno == 0 && end != text && *end == '\0' && isfinite(*value);
}

static const char* status_name(int status) {
  switch (status) {
    case ffteleop_msg_ACTIVE:
      return "ACTIVE";
    case ffteleop_msg_SAFE_HOLD:
      return "SAFE_HOLD";
    case ffteleop_msg_FAULT:
      return "FAULT";
    default:
      return "none";
  }
}

// Quintic smoothstep from 0 to amplitude over ramp_s, then constant: force and
// both derivatives continuous, so force_dot/ddot are the exact derivatives.
static void ramp(double t_s, double ramp_s, double amplitude, ffteleop_msg_ForceCommand* c) {
  const double u = t_s >= ramp_s ? 1.0 : t_s / ramp_s;
  c->force_n = amplitude * u * u * u * (10.0 - 15.0 * u + 6.0 * u * u);
  if (u >= 1.0) {
    c->force_dot_nps = 0.0;
    c->force_ddot_nps2 = 0.0;
    return;
  }
  c->force_dot_nps = amplitude * 30.0 * u * u * (1.0 - u) * (1.0 - u) / ramp_s;
  c->force_ddot_nps2 = amplitude * 60.0 * u * (1.0 - u) * (1.0 - 2.0 * u) / (ramp_s * ramp_s);
}

// The four stream endpoints of ffteleop_profiles.xml share this QoS. Matching
// rules (offered vs requested): reliability and durability equal, deadline
// 10 ms offered <= 10 ms requested, liveliness AUTOMATIC with lease 50 ms
// offered <= 50 ms requested. Fast DDS's liveliness announcement period has
// no Cyclone setting (Cyclone asserts by itself within the lease). History is
// local to each side, not matched: the writer keeps 1 as in the profile, the
// reader 64 (like ffteleop-netem's) so that states_received counts what came
// over the wire, not what our polling loop's jitter let KEEP_LAST 1 overwrite.
// Cyclone's defaults (writer RELIABLE, deadline and lease infinite) must not
// stay: an infinite offered deadline or lease fails a 10 ms / 50 ms request.
// XCDR1 only: with XCDR2 on either side Fast DDS 2.9 matches but no data
// flows (docs/platform.md).
static dds_qos_t* stream_qos(int32_t depth) {
  dds_qos_t* qos = dds_create_qos();
  dds_qset_reliability(qos, DDS_RELIABILITY_BEST_EFFORT, 0);
  dds_qset_durability(qos, DDS_DURABILITY_VOLATILE);
  dds_qset_history(qos, DDS_HISTORY_KEEP_LAST, depth);
  dds_qset_deadline(qos, DDS_MSECS(10));
  dds_qset_liveliness(qos, DDS_LIVELINESS_AUTOMATIC, DDS_MSECS(50));
  const dds_data_representation_id_t xcdr1[] = {DDS_DATA_REPRESENTATION_XCDR1};
  dds_qset_data_representation(qos, 1, xcdr1);
  return qos;
}

struct Options {
  long domain;
  double seconds;
  double force_n;
  double match_timeout_s;
  int rt;
};

// 1: run, 0: --help printed, -1: bad arguments (reason printed).
static int parse_options(int argc, char** argv, struct Options* o) {
  o->domain = -1;
  o->seconds = 5.0;
  o->force_n = 0.3;
  o->match_timeout_s = 10.0;
  o->rt = 0;
  for (int i = 1; i < argc; ++i) {
    const char* flag = argv[i];
    if (strcmp(flag, "--help") == 0 || strcmp(flag, "-h") == 0) {
      usage(stdout);
      return 0;
    }
    if (strcmp(flag, "--rt") == 0) {
      o->rt = 1;
      continue;
    }
    if (i + 1 >= argc) {
      fprintf(stderr, "cyclone_master: %s: expected a value after it (see --help)\n", flag);
      return -1;
    }
    const char* value = argv[++i];
    double number = 0.0;
    if (!parse_double(value, &number)) {
      fprintf(stderr, "cyclone_master: %s %s: expected a number\n", flag, value);
      return -1;
    }
    if (strcmp(flag, "--domain") == 0) {
      // DDS domain ids 0..232 keep the RTPS ports below 65536.
      if (number != floor(number) || number < 0 || number > 232) {
        fprintf(stderr, "cyclone_master: --domain %s: expected an integer 0..232\n", value);
        return -1;
      }
      o->domain = (long)number;
    } else if (strcmp(flag, "--seconds") == 0) {
      if (number <= 0 || number > 3600) {
        fprintf(stderr, "cyclone_master: --seconds %s: expected 0 < S <= 3600\n", value);
        return -1;
      }
      o->seconds = number;
    } else if (strcmp(flag, "--force") == 0) {
      // The slave rejects |force| > 1 N as out of range (SafetyParams).
      if (fabs(number) > 1.0) {
        fprintf(stderr, "cyclone_master: --force %s: expected |F| <= 1 newton\n", value);
        return -1;
      }
      o->force_n = number;
    } else if (strcmp(flag, "--match-timeout") == 0) {
      if (number <= 0 || number > 600) {
        fprintf(stderr, "cyclone_master: --match-timeout %s: expected 0 < S <= 600\n", value);
        return -1;
      }
      o->match_timeout_s = number;
    } else {
      fprintf(stderr, "cyclone_master: unknown option %s (see --help)\n", flag);
      return -1;
    }
  }
  if (o->domain < 0) {
    fprintf(stderr, "cyclone_master: --domain N is required (see --help)\n");
    return -1;
  }
  return 1;
}

struct Stats {
  uint64_t received, active, safe_hold, fault, seq_gaps, last_seq, max_command_seq;
  int first_status, last_status;
  double rtt_sum_us, rtt_max_us;
  uint64_t rtt_count;
};

// Takes every state that arrived (non-blocking) into the statistics.
static int take_states(dds_entity_t reader, struct Stats* s) {
  ffteleop_msg_SlaveState samples[kBatch];
  void* pointers[kBatch];
  dds_sample_info_t infos[kBatch];
  for (int i = 0; i < kBatch; ++i) pointers[i] = &samples[i];
  for (;;) {
    const dds_return_t n = dds_take(reader, pointers, infos, kBatch, kBatch);
    if (n < 0) return (int)n;
    const int64_t now_ns = clock_ns(CLOCK_REALTIME);
    for (int i = 0; i < n; ++i) {
      if (!infos[i].valid_data) continue;
      const ffteleop_msg_SlaveState* st = &samples[i];
      if (s->received > 0 && st->seq > s->last_seq + 1) s->seq_gaps += st->seq - s->last_seq - 1;
      if (st->seq > s->last_seq) s->last_seq = st->seq;
      if (s->received == 0) s->first_status = (int)st->status;
      s->last_status = (int)st->status;
      ++s->received;
      s->active += st->status == ffteleop_msg_ACTIVE;
      s->safe_hold += st->status == ffteleop_msg_SAFE_HOLD;
      s->fault += st->status == ffteleop_msg_FAULT;
      if (st->command_seq > s->max_command_seq) s->max_command_seq = st->command_seq;
      if (st->command_seq > 0) {
        const double rtt_us = (double)(now_ns - st->command_stamp_ns) * 1e-3;
        s->rtt_sum_us += rtt_us;
        if (rtt_us > s->rtt_max_us) s->rtt_max_us = rtt_us;
        ++s->rtt_count;
      }
    }
    if (n < kBatch) return 0;
  }
}

static int matched(dds_entity_t writer, dds_entity_t reader) {
  dds_publication_matched_status_t pub;
  dds_subscription_matched_status_t sub;
  if (dds_get_publication_matched_status(writer, &pub) < 0 ||
      dds_get_subscription_matched_status(reader, &sub) < 0) {
    return 0;
  }
  return pub.current_count > 0 && sub.current_count > 0;
}

static int dds_failed(const char* what, dds_return_t rc) {
  fprintf(stderr, "cyclone_master: %s: %s\n", what, dds_strretcode(rc));
  dds_delete(DDS_CYCLONEDDS_HANDLE);
  return 3;
}

// Before any DDS thread exists, so that Cyclone's threads inherit it, as
// Fast DDS's do in ffteleop-master --rt.
static void apply_rt(void) {
  if (mlockall(MCL_CURRENT | MCL_FUTURE) != 0) {
    fprintf(stderr, "cyclone_master: warning: mlockall failed (%s)\n", strerror(errno));
  }
  struct sched_param param = {.sched_priority = 80};
  if (sched_setscheduler(0, SCHED_FIFO, &param) != 0) {
    fprintf(stderr, "cyclone_master: warning: SCHED_FIFO not permitted (%s)\n", strerror(errno));
  }
}

static int run(const struct Options* o) {
  if (o->rt) apply_rt();
  const char* uri = getenv("CYCLONEDDS_URI");
  const dds_domainid_t domain = (dds_domainid_t)o->domain;
  if (uri == NULL || uri[0] == '\0') {
    const dds_entity_t d = dds_create_domain(domain, kLoopbackConfig);
    if (d < 0) return dds_failed("cannot create the loopback domain", d);
  }
  const dds_entity_t participant = dds_create_participant(domain, NULL, NULL);
  if (participant < 0) return dds_failed("cannot create the participant", participant);

  // Same names as common/edge/dds (participant_core.hpp); idlc gives the same type names.
  dds_qos_t* writer_qos = stream_qos(1);
  dds_qos_t* reader_qos = stream_qos(kBatch);
  const dds_entity_t command_topic = dds_create_topic(participant, &ffteleop_msg_ForceCommand_desc,
                                                      "ffteleop/command", NULL, NULL);
  const dds_entity_t state_topic =
      dds_create_topic(participant, &ffteleop_msg_SlaveState_desc, "ffteleop/state", NULL, NULL);
  const dds_entity_t writer = dds_create_writer(participant, command_topic, writer_qos, NULL);
  const dds_entity_t reader = dds_create_reader(participant, state_topic, reader_qos, NULL);
  dds_delete_qos(writer_qos);
  dds_delete_qos(reader_qos);
  if (command_topic < 0) return dds_failed("ffteleop/command topic", command_topic);
  if (state_topic < 0) return dds_failed("ffteleop/state topic", state_topic);
  if (writer < 0) return dds_failed("ffteleop/command writer", writer);
  if (reader < 0) return dds_failed("ffteleop/state reader", reader);

  // Commands start only once the slave's reader sees our writer, so seq 1 is
  // the first it can get; states before that are dropped.
  struct Stats s;
  memset(&s, 0, sizeof s);
  s.first_status = s.last_status = -1;
  const int64_t start_ns = clock_ns(CLOCK_MONOTONIC);
  const int64_t match_deadline_ns = start_ns + (int64_t)(o->match_timeout_s * 1e9);
  int is_matched = 0;
  while (!(is_matched = matched(writer, reader)) && clock_ns(CLOCK_MONOTONIC) < match_deadline_ns) {
    sleep_until(clock_ns(CLOCK_MONOTONIC) + 10 * kPeriodNs);
  }
  const int64_t matched_ns = clock_ns(CLOCK_MONOTONIC);
  printf("matched=%d\nmatched_after_ms=%.0f\n", is_matched, (double)(matched_ns - start_ns) * 1e-6);
  if (!is_matched) {
    fprintf(stderr, "cyclone_master: no ffteleop-slave matched on domain %ld within %g s\n",
            o->domain, o->match_timeout_s);
    dds_delete(DDS_CYCLONEDDS_HANDLE);
    return 1;
  }
  take_states(reader, &s);
  memset(&s, 0, sizeof s);
  s.first_status = s.last_status = -1;

  const uint64_t total = (uint64_t)llround(o->seconds * 1000.0);
  uint64_t sent = 0, write_errors = 0;
  int64_t next_ns = clock_ns(CLOCK_MONOTONIC);
  // This incarnation's stream id (any value but 0): the slave keys seq on it.
  const uint64_t stream_id = (((uint64_t)getpid() << 32) ^ (uint64_t)clock_ns(CLOCK_REALTIME)) | 1u;
  for (uint64_t seq = 1; seq <= total; ++seq) {
    sleep_until(next_ns);
    next_ns += kPeriodNs;
    ffteleop_msg_ForceCommand c;
    memset(&c, 0, sizeof c);
    c.seq = seq;
    c.stamp_ns = clock_ns(CLOCK_REALTIME);
    ramp((double)(seq - 1) * 1e-3, 1.0, o->force_n, &c);
    c.phase = ffteleop_msg_MOVE;
    c.stream_id = stream_id;
    // The passivity layer's fields (docs/passivity.md, "Energy on the wire"):
    // this master runs none, so 0, as ffteleop-master with --passivity none.
    c.energy_in_j = 0.0;
    c.wave_sqrt_w = 0.0;
    if (dds_write(writer, &c) < 0) {
      ++write_errors;
    } else {
      ++sent;
    }
    const int rc = take_states(reader, &s);
    if (rc < 0) return dds_failed("take ffteleop/state", rc);
  }
  // The echo of the last commands is one slave period away.
  sleep_until(next_ns + 2 * kPeriodNs);
  take_states(reader, &s);

  printf("commands_sent=%llu\nwrite_errors=%llu\n", (unsigned long long)sent,
         (unsigned long long)write_errors);
  printf("states_received=%llu\nstates_active=%llu\nstates_safe_hold=%llu\nstates_fault=%llu\n",
         (unsigned long long)s.received, (unsigned long long)s.active,
         (unsigned long long)s.safe_hold, (unsigned long long)s.fault);
  printf("state_seq_gaps=%llu\n", (unsigned long long)s.seq_gaps);
  printf("first_state_status=%s\nlast_state_status=%s\n", status_name(s.first_status),
         status_name(s.last_status));
  printf("max_command_seq_echoed=%llu\n", (unsigned long long)s.max_command_seq);
  printf("rtt_mean_us=%.0f\nrtt_max_us=%.0f\n",
         s.rtt_count > 0 ? s.rtt_sum_us / (double)s.rtt_count : 0.0, s.rtt_max_us);
  // Cyclone's side of the state deadline (counted from the first sample).
  dds_requested_deadline_missed_status_t missed;
  memset(&missed, 0, sizeof missed);
  dds_get_requested_deadline_missed_status(reader, &missed);
  printf("state_deadline_misses=%u\n", missed.total_count);
  dds_delete(DDS_CYCLONEDDS_HANDLE);
  return s.received > 0 ? 0 : 1;
}

int main(int argc, char** argv) {
  struct Options o;
  const int parsed = parse_options(argc, argv, &o);
  if (parsed <= 0) return parsed == 0 ? 0 : 2;
  setvbuf(stdout, NULL, _IOLBF, 0);
  return run(&o);
}
