#pragma once
// Telemetry lateness (the gateway's telemetry_late detector), judged against the device's peers.
//
// A device's answer to a SYNC is judged by how much later it completes than the fastest other
// device's answer to the same SYNC ("behind"). A loaded machine slows every device's answer
// alike; a fault on one device's frames (can_frame_delay, a congested transceiver) slows only
// its own. On a slow machine the devices answer one after another (the vcan tier's emulated VM:
// one device 25 ms behind the fastest at p50, 75 ms at p99), so each device's own usual
// behind is learnt (an average and a spread, from its first sets and every set not late, a set
// it answers first counting 0 behind), and a set is late when it is more than max(late_ns, 6 spreads,
// the caller's pace threshold) behind beyond that. In lockstep the gateway gives twice its
// usual tick period as the pace threshold: on the emulated VM (ticks of 65 ms at p50 with five
// devices, 226 ms at p99) one device ran 92.6 ms behind three sets in a row, unfaulted. A device that
// answers a SYNC first, or has no peer, is judged by the absolute rule the caller gives (a
// floor, or twice the slowest recent tick period). That rule alone hid a steady delay after one
// set: the delayed answers made the ticks slower, and the slower ticks raised the threshold.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace hil::can_gateway {

class LatenessJudge {
 public:
  /// `late_ns`: how far behind the fastest peer a set is late; `in_a_row`: late sets in a row that
  /// make a detection; `syncs`: SYNCs the run sends (reserved: no heap in the loop).
  LatenessJudge(std::size_t devices, std::size_t syncs, int64_t late_ns, int in_a_row)
      : late_ns_(late_ns), in_a_row_(in_a_row), run_(devices, 0), usual_(devices) {
    fastest_.reserve(syncs);
  }
  /// Sets behind a peer a device answers before it is judged: its usual behind is learnt.
  static constexpr int kLearnSets = 20;

  /// A SYNC left: its answers are judged from now on (SYNCs are numbered 0, 1, ... as sent).
  void on_sync() { fastest_.push_back(kNone); }

  struct Verdict {
    bool detection = false;  ///< this set completes a run of `in_a_row` late sets
    bool late = false;       ///< this set is late
    int64_t behind_ns = 0;   ///< [ns] behind the fastest peer's answer (0 if it has none)
  };

  /// Device `i`'s set answering SYNC `n` completed `hop_ns` after it; `absolute_late_ns` judges it
  /// when no other device has answered SYNC `n` yet. `pace_late_ns` raises the relative
  /// threshold above late_ns on a machine whose ticks are slow (lockstep: a set less than a
  /// couple of tick periods behind is the machine's jitter, not the device's; 0: none).
  Verdict on_answer(std::size_t i, uint64_t n, int64_t hop_ns, int64_t absolute_late_ns, int64_t pace_late_ns = 0) {
    Verdict v;
    if (i >= run_.size() || n >= fastest_.size()) return v;
    int64_t& fastest = fastest_[n];
    Usual& u = usual_[i];
    if (fastest == kNone) {  // first to answer: 0 behind, judged by the absolute rule
      v.late = hop_ns > absolute_late_ns;
      fastest = hop_ns;
    } else {
      v.behind_ns = std::max<int64_t>(0, hop_ns - fastest);
      if (u.sets >= kLearnSets) {
        v.late = static_cast<double>(v.behind_ns) - u.mean >
                 std::max({static_cast<double>(late_ns_), static_cast<double>(pace_late_ns), 6.0 * u.spread});
      }
      fastest = std::min(fastest, hop_ns);
    }
    // Every set not late teaches what is usual, a first answer too (0 behind): a device that
    // usually answers first would otherwise still be learning, unjudged, when delayed, and
    // learn the delay as its usual.
    if (!v.late) {
      const double b = static_cast<double>(v.behind_ns);
      const double a = u.sets < kLearnSets ? 1.0 / (u.sets + 1) : 1.0 / 16.0;
      u.spread += a * (std::abs(b - u.mean) - u.spread);
      u.mean += a * (b - u.mean);
      ++u.sets;
    }
    run_[i] = v.late ? run_[i] + 1 : 0;
    v.detection = run_[i] == in_a_row_;
    return v;
  }

  [[nodiscard]] int64_t late_ns() const noexcept { return late_ns_; }

 private:
  static constexpr int64_t kNone = -1;
  int64_t late_ns_;
  int in_a_row_;
  struct Usual {
    double mean = 0.0, spread = 0.0;  // [ns] of behind: average, mean absolute deviation
    int sets = 0;
  };
  std::vector<int> run_;           // late sets in a row, per device
  std::vector<Usual> usual_;       // per device
  std::vector<int64_t> fastest_;   // [ns] fastest answer to each SYNC so far (kNone: none yet)
};

/// Real time: which SYNC a set answers. Counting (the n-th complete set answers the n-th SYNC)
/// holds while no set is lost, but one lost set shifts every later one by a SYNC, and no
/// synchronous TPDO says which SYNC it answers (CiA 301 relies on the synchronous window,
/// 0x1007, for that). A set that completes after newer SYNCs left, lagging by the same number
/// of SYNCs `in_a_row` sets in a row, is a shift: the device answers every SYNC in time and the
/// count is what lags. A single late answer lags once; a device answering SYNCs queued while it
/// was stopped answers faster than they come, so its lag shrinks set by set.
class ShiftJudge {
 public:
  ShiftJudge(std::size_t devices, int in_a_row) : in_a_row_(in_a_row), lag_(devices, 0), run_(devices, 0) {}

  /// Device `i` completed a set while `lag` newer SYNCs than the one it answers by count had
  /// left. Returns the SYNCs to skip (the lost sets; 0: keep counting).
  uint64_t on_set(std::size_t i, uint64_t lag) {
    if (i >= run_.size()) return 0;
    if (lag == 0) {
      run_[i] = 0;
    } else {
      run_[i] = lag == lag_[i] ? run_[i] + 1 : 1;
    }
    lag_[i] = lag;
    if (run_[i] < in_a_row_) return 0;
    run_[i] = 0;
    lag_[i] = 0;
    return lag;
  }

 private:
  int in_a_row_;
  std::vector<uint64_t> lag_;
  std::vector<int> run_;
};

}  // namespace hil::can_gateway
