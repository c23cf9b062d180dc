// The far side's cumulative energy as a port hears it (docs/passivity.md,
// "Energy on the wire"). Each side sends the energy it has put into the
// channel since it started, a number that never decreases; a lost, late or
// duplicated sample then only delays the information, so the largest value
// heard is kept. A peer is one stream (a restarted master or slave is a new
// one, docs/reliability.md "Command streams"): on a new peer the budget
// starts again from the first value heard from it, and so does what this
// port has given out, since energy exchanged with an earlier peer is none of
// the new one's business.
#pragma once

#include <algorithm>
#include <cstdint>

namespace ffteleop {

class PeerEnergy {
 public:
  // One accepted sample of `stream_id` carrying `energy_j`; `local_out_j` is
  // what this port has given out so far (its baseline if the peer is new).
  // `sample_share_j`: the part of `energy_j` this very sample carries in (a
  // wave's own ½w²·dt), which a new peer's budget starts with; 0 when it is
  // not known, which only makes the budget smaller.
  void receive(std::uint64_t stream_id, double energy_j, double local_out_j,
               double sample_share_j = 0.0) {
    if (!paired_ || stream_id != stream_id_) {
      paired_ = true;
      stream_id_ = stream_id;
      base_j_ = energy_j - sample_share_j;
      newest_j_ = energy_j;
      local_out_base_j_ = local_out_j;
      return;
    }
    newest_j_ = std::max(newest_j_, energy_j);
  }

  bool paired() const { return paired_; }
  // Energy the peer has put in since the pairing, as heard so far.
  double peer_in_j() const { return paired_ ? newest_j_ - base_j_ : 0.0; }
  // Budget left for this port: the peer's input since the pairing minus what
  // this port has given out since then.
  double budget_j(double local_out_j) const {
    return peer_in_j() - (local_out_j - (paired_ ? local_out_base_j_ : 0.0));
  }

 private:
  bool paired_ = false;
  std::uint64_t stream_id_ = 0;
  double base_j_ = 0.0;
  double newest_j_ = 0.0;
  double local_out_base_j_ = 0.0;
};

}  // namespace ffteleop
