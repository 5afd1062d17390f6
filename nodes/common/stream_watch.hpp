#pragma once
/// @file stream_watch.hpp
/// DDS deadline and liveliness as fault detection, for the streams a node depends on.
///
/// A watched stream's writer offers, and its watching readers request, the same timeliness QoS
/// (watched_qos): readers that do not watch (the recorder, `hil monitor`, tests) request none and
/// stay compatible. StreamWatch polls each watched reader's requested-deadline-missed and
/// liveliness-changed status and turns their changes into one event per episode:
///
/// | change | when | event kind |
/// |---|---|---|
/// | deadline missed | no sample for the deadline (real time only) | `dds_deadline_missed` |
/// | flowing again | a sample after a missed deadline | `dds_stream_back` |
/// | liveliness lost | the stream had a live writer and now has none (its process silent for the lease, or gone) | `dds_liveliness_lost` |
/// | liveliness back | a live writer again | `dds_liveliness_back` |
///
/// Deadlines are watched in real time only: in lockstep, one silent node stops sim time and every
/// stream of the stack misses its deadline at once, which names nobody; liveliness still names
/// the silent node (the others keep asserting theirs).

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "bus/dds/dds.hpp"
#include "nodes/common/scenario.hpp"

namespace hil::node {

/// The liveliness lease of watched streams [wall time].
inline constexpr std::chrono::milliseconds kWatchedLease{2000};

/// The deadline of watched streams in a real-time run: five control periods of wall time, at
/// least 0.5 s; max() (none) in lockstep.
[[nodiscard]] std::chrono::nanoseconds watched_deadline(const config::Scenario& sc);

/// `base` with the watched streams' liveliness lease, and their deadline when `with_deadline`
/// (a stream that flows by itself; not one that answers another node's commands).
[[nodiscard]] dds::QosProfile watched_qos(dds::QosProfile base, const config::Scenario& sc, bool with_deadline);

class StreamWatch {
 public:
  enum class Change : uint8_t { deadline_missed, stream_back, liveliness_lost, liveliness_back };
  /// The event kind of a change (table above).
  [[nodiscard]] static const char* kind(Change c) noexcept;

  struct Stream {
    std::string topic;
    std::string publisher;  ///< the node that writes it (events name it as their target)
    std::function<dds::ReaderWatch()> status;
    std::function<uint64_t()> taken;
    uint32_t deadline_seen = 0;
    bool silent = false;      ///< a deadline missed, no sample since
    bool seen_alive = false;  ///< had a live writer once
    bool dead = false;        ///< liveliness lost, not back
    uint64_t taken_at_alarm = 0;
    int64_t silent_since_ns = 0;  ///< when the current deadline episode began (monotonic)
    int64_t dead_since_ns = 0;    ///< when the current liveliness episode began (monotonic)
  };

  /// Watches `reader` (it must outlive this). Set-up only.
  template <class Msg>
  void add(const dds::Reader<Msg>& reader, std::string topic, std::string publisher) {
    Stream s;
    s.topic = std::move(topic);
    s.publisher = std::move(publisher);
    s.status = [&reader] { return reader.watch(); };
    s.taken = [&reader] { return reader.taken(); };
    streams_.push_back(std::move(s));
  }

  /// Polls every stream; calls on_change(change, stream, seconds) for each change, where
  /// seconds is how long the episode that ended lasted (0 for the start of one). Nothing after
  /// stop(). Real-time: no allocation here (on_change may allocate under heap::Pause).
  template <class F>
  void poll(int64_t now_ns, F&& on_change) {
    if (stopped_) return;
    for (auto& s : streams_) {
      const dds::ReaderWatch w = s.status();
      const uint64_t taken = s.taken();
      if (w.deadline_missed > s.deadline_seen && !s.silent) {
        s.silent = true;
        s.taken_at_alarm = taken;
        s.silent_since_ns = now_ns;
        on_change(Change::deadline_missed, s, 0.0);
      } else if (s.silent && taken > s.taken_at_alarm) {
        s.silent = false;
        on_change(Change::stream_back, s, static_cast<double>(now_ns - s.silent_since_ns) * 1e-9);
      }
      s.deadline_seen = w.deadline_missed;
      if (w.writers_alive > 0) {
        if (s.dead) {
          s.dead = false;
          on_change(Change::liveliness_back, s, static_cast<double>(now_ns - s.dead_since_ns) * 1e-9);
        }
        s.seen_alive = true;
      } else if (s.seen_alive && !s.dead) {
        s.dead = true;
        s.dead_since_ns = now_ns;
        on_change(Change::liveliness_lost, s, 0.0);
      }
    }
  }
  /// No more events (the run's end: streams stop one by one as the stack goes down).
  void stop() noexcept { stopped_ = true; }
  [[nodiscard]] const std::vector<Stream>& streams() const noexcept { return streams_; }

 private:
  std::vector<Stream> streams_;
  bool stopped_ = false;
};

}  // namespace hil::node
