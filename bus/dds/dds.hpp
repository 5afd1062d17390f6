#pragma once
/// @file dds.hpp
/// Thin C++ owners over Cyclone DDS's C API: participant, typed writer and reader, guard
/// condition and waitset.
///
/// Ownership: every class here is move-only and owns one (or a few) Cyclone entities, deleting
/// them on destruction (errors ignored). Deleting a participant deletes all of its children in
/// Cyclone, so a Writer/Reader/WaitSet that outlives its Participant holds dead handles: its
/// calls fail (counted, never crash) and its destructor is a no-op. Destroy them first anyway.
///
/// Errors: creation failures throw at set-up, never at run time:
///  - std::system_error (category dds_category(), code = the Cyclone retcode) whose what() names
///    what was being created, the retcode name and the dds_strretcode() text, e.g.
///    "create writer on topic SimClock: DDS_RETCODE_BAD_PARAMETER (Bad Parameter)".
/// Run-time operations (write, take, wait) are noexcept and report failures by return value and
/// counters.
///
/// Typed endpoints: Writer<Msg> / Reader<Msg> exchange the domain types of bus/dds/messages.hpp.
/// The wire types generated from idl/hil_msgs.idl are reached only through WireCodec<Msg>,
/// which bus/dds/topics.cpp defines; include "bus/dds/topics.hpp" to use the endpoints.
///
/// Threads: this layer starts none; Cyclone runs its own (receive, delivery, lease, timed events),
/// SCHED_FIFO when asked through ParticipantOptions (fifo_threads_refusal() probes with one
/// short-lived thread of its own).
/// A Writer or Reader object is used by one thread at a time (its counters are plain integers);
/// distinct objects may be used from distinct threads, Cyclone's C API is thread-safe.
///
/// Real-time note: Writer::write, Reader::take, Reader::read_latest, GuardCondition::trigger and
/// WaitSet::wait neither throw nor allocate in this layer (the sample is converted on the
/// stack). Cyclone itself manages serialised sample buffers internally; a reliable write may
/// block for up to QosProfile::max_blocking when a keep-all reader's history is full.

#include <dds/dds.h>

#include <chrono>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <system_error>
#include <vector>

#include "bus/dds/sequence_check.hpp"

namespace hil::dds {

/// Error category of Cyclone retcodes (negative dds_return_t). message() gives the retcode's
/// name and dds_strretcode() text, e.g. "DDS_RETCODE_BAD_PARAMETER (Bad Parameter)".
const std::error_category& dds_category() noexcept;

/// Name of a Cyclone retcode, e.g. "DDS_RETCODE_TIMEOUT"; "DDS_RETCODE_UNKNOWN" for others.
const char* retcode_name(dds_return_t rc) noexcept;

/// Throws std::system_error(rc, dds_category(), what) when rc < 0; returns rc otherwise.
/// @param rc    a Cyclone return code or entity handle
/// @param what  what was being done, e.g. "create writer on topic SimClock"
dds_return_t check(dds_return_t rc, std::string_view what);

/// Move-only owner of one Cyclone entity handle; dds_delete on destruction (errors ignored,
/// e.g. when a parent already deleted it). A handle <= 0 means "none".
class Entity {
 public:
  Entity() noexcept = default;
  explicit Entity(dds_entity_t handle) noexcept : handle_(handle) {}
  ~Entity() { reset(); }
  Entity(Entity&& other) noexcept : handle_(other.release()) {}
  Entity& operator=(Entity&& other) noexcept;
  Entity(const Entity&) = delete;
  Entity& operator=(const Entity&) = delete;

  dds_entity_t get() const noexcept { return handle_; }
  explicit operator bool() const noexcept { return handle_ > 0; }
  /// Deletes the owned entity (if any) and owns nothing.
  void reset() noexcept;
  /// Gives up ownership without deleting.
  dds_entity_t release() noexcept;

 private:
  dds_entity_t handle_ = 0;
};

/// Process-wide reference to an explicitly created Cyclone domain (see Participant). The last
/// reference to a domain deletes it. Internal to Participant; move-only.
class DomainRef {
 public:
  DomainRef() noexcept = default;
  /// Creates the domain with `config` (Cyclone's configuration string: XML and/or file URIs,
  /// comma separated) unless this process already holds it. `threads_priority` is the SCHED_FIFO
  /// priority `config` gives Cyclone's threads (0 = none), remembered with the domain.
  /// @throws std::system_error "create participant on domain <id> (<what>): ..." when Cyclone
  ///         refuses the domain (bad id, bad configuration).
  DomainRef(uint32_t domain_id, const std::string& config, int threads_priority, std::string_view what);
  ~DomainRef();
  DomainRef(DomainRef&& other) noexcept;
  DomainRef& operator=(DomainRef&& other) noexcept;
  DomainRef(const DomainRef&) = delete;
  DomainRef& operator=(const DomainRef&) = delete;

  /// The SCHED_FIFO priority of the held domain's threads (0 = Cyclone's default scheduling).
  int threads_priority() const noexcept { return threads_priority_; }
  /// True when the domain already existed in this process (its configuration was not `config`).
  bool existed() const noexcept { return existed_; }
  /// True when this reference holds a domain created through this class.
  bool held() const noexcept { return held_; }

 private:
  void release() noexcept;
  uint32_t domain_id_ = 0;
  bool held_ = false;
  bool existed_ = false;
  int threads_priority_ = 0;
};

/// The loopback-only Cyclone configuration used when CYCLONEDDS_URI is unset or empty
/// (same content as config/dds/loopback.xml): interface "lo", multicast for SPDP discovery only,
/// no participant index. Nothing leaves the host.
extern const char* const kLoopbackConfig;

/// The Cyclone threads (0.10.2 names) that realtime_threads_config() schedules: "recv" (receives
/// every packet and, with Cyclone's default synchronous delivery, hands samples to the readers),
/// "dq.user" / "dq.builtins" (delivery queues, used for asynchronous delivery and discovery),
/// "tev" (timed events: heartbeats, acknowledgements, retransmits). Not scheduled: "gc"
/// (deferred deletion, off the data path). Cyclone 0.10.2 accepts no settings for the dedicated
/// receive threads ("recvUC", "recvMC"), so the configuration turns them off
/// (Internal/MultipleReceiveThreads false) and "recv" receives everything.
inline constexpr const char* kRealtimeThreadNames[] = {"recv", "dq.user", "dq.builtins", "tev"};

/// A Cyclone configuration fragment (an XML document for every domain id) that runs the threads
/// of kRealtimeThreadNames with scheduling class "realtime" (SCHED_FIFO) at `priority` and turns
/// off the dedicated receive threads. Meant to be appended (", " list) to another configuration.
/// @throws std::invalid_argument unless 1 <= priority <= 99
std::string realtime_threads_config(int priority);

/// Whether this process may create threads with SCHED_FIFO at `priority`: a throwaway thread is
/// created exactly as Cyclone creates its configured threads (explicit scheduling, SCHED_FIFO,
/// that priority) and joined. Cyclone aborts the process when it cannot create a configured
/// thread, so ask this first. Returns "" when allowed, otherwise what was refused and why, e.g.
/// "SCHED_FIFO priority 75 for new threads refused (Operation not permitted)".
std::string fifo_threads_refusal(int priority);

/// How a Participant sets up its domain when it is the first in the process to use it.
struct ParticipantOptions {
  /// SCHED_FIFO priority (1..99) for Cyclone's own threads (kRealtimeThreadNames), added to the
  /// configuration in use as realtime_threads_config(); 0 = Cyclone's default scheduling. When
  /// the process may not use it (fifo_threads_refusal()) or Cyclone rejects the combined
  /// configuration, the participant is created with the plain configuration instead and
  /// Participant::threads_refused() says why.
  int threads_fifo_priority = 0;
  /// The participant's entity name (QoS entity_name), which discovery shows to other
  /// participants: `hil monitor topics` names the nodes of a bench by it. Empty: none.
  std::string name;
};

/// A domain participant.
///
/// If the environment variable CYCLONEDDS_URI is unset or empty, the domain is first created in
/// this process with kLoopbackConfig (dds_create_domain; shared by all Participants on that
/// domain in the process, deleted with the last of them). Otherwise Cyclone reads the
/// configuration CYCLONEDDS_URI names. With ParticipantOptions::threads_fifo_priority, the domain
/// is created explicitly with that configuration followed by realtime_threads_config() (Cyclone
/// merges the list in order), whether it comes from kLoopbackConfig or from CYCLONEDDS_URI.
/// The domain's configuration is fixed by the first Participant that creates it in the process.
class Participant {
 public:
  /// @param domain_id DDS domain id (0..232 with Cyclone's default port mapping)
  /// @throws std::system_error "create participant on domain <id> (loopback configuration): ..."
  ///         when the domain cannot be created (e.g. 500: its ports are out of range), or
  ///         "create participant on domain <id>: ..." (e.g. bad CYCLONEDDS_URI configuration).
  explicit Participant(uint32_t domain_id);
  /// As Participant(domain_id), with `options` for the domain's creation. Never fails because
  /// of the thread scheduling: see ParticipantOptions.
  Participant(uint32_t domain_id, const ParticipantOptions& options);

  dds_entity_t handle() const noexcept { return participant_.get(); }
  uint32_t domain_id() const noexcept { return domain_id_; }
  /// SCHED_FIFO priority Cyclone's threads of this domain run at; 0 = Cyclone's default
  /// scheduling (none asked, refused, or the domain existed before without it).
  int threads_fifo_priority() const noexcept { return domain_.threads_priority(); }
  /// Why the requested thread scheduling is not in effect; empty when it is or none was asked.
  const std::string& threads_refused() const noexcept { return threads_refused_; }
  /// Cuts this process's domain off the network for `duration` (Cyclone's deaf-mute switch:
  /// every incoming packet ignored, every outgoing one dropped, both undone by Cyclone itself
  /// when the time is up). Readers and writers of other processes see it as a node gone silent:
  /// deadlines missed, liveliness lost, then regained. Returns the DDS retcode.
  dds_return_t cut_off(std::chrono::nanoseconds duration) const noexcept;

 private:
  uint32_t domain_id_;
  std::string threads_refused_;
  DomainRef domain_;  // released after the participant is deleted (declaration order)
  Entity participant_;
};

enum class Reliability { best_effort, reliable };
enum class Durability { volatile_, transient_local };

/// The QoS policies set explicitly on both writers and readers (Cyclone's defaults differ
/// between them, e.g. reliability). Also set on both sides, fixed: liveliness automatic,
/// shared ownership, destination order by reception timestamp, zero latency
/// budget. Topic entities use Cyclone's default topic QoS.
///
/// Transient-local: the writer keeps `depth` samples per instance for reliable repair, but
/// hands a late-joining reader only the newest `late_joiner_depth` of them (Cyclone takes that
/// from the durability-service history, which is set from this field).
struct QosProfile {
  Reliability reliability = Reliability::reliable;
  Durability durability = Durability::volatile_;
  bool keep_all = false;  ///< history KEEP_ALL (else KEEP_LAST depth)
  int32_t depth = 1;      ///< history depth for keep-last (>= 1)
  std::chrono::nanoseconds deadline = std::chrono::nanoseconds::max();    ///< max() = infinite
  std::chrono::nanoseconds max_blocking{std::chrono::milliseconds(100)};  ///< reliable writes
  int32_t late_joiner_depth = 1;  ///< transient-local: samples/instance a late joiner gets
  /// Liveliness AUTOMATIC with this lease; max() = infinite. A writer offering a finite lease is
  /// seen "not alive" by readers requesting one once its participant has sent nothing for it.
  std::chrono::nanoseconds liveliness_lease = std::chrono::nanoseconds::max();

  /// Real-time streams: reliable, keep-last 32, transient-local (late joiners get the newest
  /// sample), infinite deadline, 100 ms max blocking.
  static QosProfile stream();
  /// Latest-value state (health): reliable, keep-last 1, transient-local, 100 ms.
  static QosProfile state();
  /// Events: reliable, keep-all, volatile, 100 ms.
  static QosProfile event();
};

/// Per-message topic description: `name` (default topic name) and `default_qos()`.
/// Specialised for every domain message in bus/dds/topics.hpp.
template <class Msg>
struct TopicTraits;

/// What came with a sample besides its data.
struct SampleMeta {
  bool valid = false;        ///< it carried data (not a dispose/unregister notification)
  int64_t source_ns = 0;     ///< writer's source timestamp (dds_time(), CLOCK_REALTIME ns)
  uint64_t writer = 0;       ///< publication handle of the writer
  uint32_t seq = 0;          ///< the writer's write count when it wrote this sample (1, 2, ...)
};

/// Conversion between a domain message and its generated wire type. Declared here, defined and
/// explicitly instantiated for every domain message in bus/dds/topics.cpp (the only translation
/// unit that sees the generated header). All functions: no allocation, no exceptions.
template <class Msg>
struct WireCodec {
  /// The idlc topic descriptor of the wire type.
  static const dds_topic_descriptor_t* descriptor() noexcept;
  /// Zeroes a wire sample, converts `m` into it, stamps `seq` and dds_write()s it. Returns the
  /// retcode.
  static dds_return_t write(dds_entity_t writer, const Msg& m, uint32_t seq) noexcept;
  /// dds_take() of at most one sample into a stack wire sample. Returns the number of samples
  /// taken (0 or 1) or a negative retcode; `meta.valid` tells whether it carried data (false
  /// for dispose/unregister notifications); `out` is written only when it did.
  static dds_return_t take(dds_entity_t reader, Msg& out, SampleMeta& meta) noexcept;
};

/// What a reader knows about its writers' timeliness, as DDS reports it.
struct ReaderWatch {
  uint32_t deadline_missed = 0;  ///< requested-deadline-missed total (instances x periods)
  int32_t writers_alive = 0;     ///< liveliness-changed alive_count
  int32_t writers_not_alive = 0; ///< liveliness-changed not_alive_count (matched, lease expired)
  uint32_t writers_matched = 0;  ///< subscription-matched current_count
};

namespace detail {
ReaderWatch reader_watch(dds_entity_t reader) noexcept;
/// Creates a topic entity (a new one per call; Cyclone shares the underlying topic by name and
/// type) and a writer/reader on it with `qos`. Throw std::system_error naming the topic.
Entity create_topic(Participant& p, const dds_topic_descriptor_t* desc, std::string_view name);
Entity create_writer(Participant& p, const Entity& topic, const QosProfile& qos,
                     std::string_view name);
Entity create_reader(Participant& p, const Entity& topic, const QosProfile& qos,
                     std::string_view name);
uint32_t matched_readers(dds_entity_t writer) noexcept;
uint32_t matched_writers(dds_entity_t reader) noexcept;
uint64_t lost_samples(dds_entity_t reader) noexcept;
/// Polls `count()` every millisecond until it reaches `n` or `timeout` passes (set-up only).
bool wait_matched(dds_entity_t entity, bool writer, uint32_t n, std::chrono::nanoseconds timeout);
}  // namespace detail

/// Typed writer of domain message Msg on its topic.
template <class Msg>
class Writer {
 public:
  /// Creates the topic entity and the writer, with every QoS policy of `qos` set explicitly.
  /// @throws std::system_error "create topic <name>: ..." / "create writer on topic <name>: ..."
  explicit Writer(Participant& p, const QosProfile& qos = TopicTraits<Msg>::default_qos(),
                  std::string_view topic_name = TopicTraits<Msg>::name)
      : topic_(detail::create_topic(p, WireCodec<Msg>::descriptor(), topic_name)),
        writer_(detail::create_writer(p, topic_, qos, topic_name)) {}

  /// Publishes one sample. False on failure (e.g. DDS_RETCODE_TIMEOUT after max_blocking when
  /// a reliable keep-all reader is full), counted in failures() with last_error().
  /// Real-time: no allocation in this layer, no exceptions.
  [[nodiscard]] bool write(const Msg& m) noexcept {
    const dds_return_t rc = WireCodec<Msg>::write(writer_.get(), m, ++attempts_);
    if (rc < 0) {
      ++failures_;
      last_error_ = rc;
      return false;
    }
    ++written_;
    return true;
  }

  /// Readers currently matched (publication-matched status, current_count); 0 on error.
  uint32_t matched() const noexcept { return detail::matched_readers(writer_.get()); }
  /// Waits (polling, set-up only) until at least `n` readers are matched; false on timeout.
  bool wait_matched(uint32_t n, std::chrono::nanoseconds timeout) const {
    return detail::wait_matched(writer_.get(), true, n, timeout);
  }
  uint64_t written() const noexcept { return written_; }
  uint64_t failures() const noexcept { return failures_; }
  /// Retcode of the most recent failed write (0 if none).
  dds_return_t last_error() const noexcept { return last_error_; }
  dds_entity_t handle() const noexcept { return writer_.get(); }

 private:
  Entity topic_;  // deleted after the writer (reverse declaration order)
  Entity writer_;
  uint32_t attempts_ = 0;  // stamped as seq: a failed write leaves a gap readers can count
  uint64_t written_ = 0;
  uint64_t failures_ = 0;
  dds_return_t last_error_ = 0;
};

/// Typed reader of domain message Msg on its topic.
template <class Msg>
class Reader {
 public:
  /// Creates the topic entity and the reader, with every QoS policy of `qos` set explicitly.
  /// @throws std::system_error "create topic <name>: ..." / "create reader on topic <name>: ..."
  explicit Reader(Participant& p, const QosProfile& qos = TopicTraits<Msg>::default_qos(),
                  std::string_view topic_name = TopicTraits<Msg>::name)
      : topic_(detail::create_topic(p, WireCodec<Msg>::descriptor(), topic_name)),
        reader_(detail::create_reader(p, topic_, qos, topic_name)) {}

  /// Takes ONE sample with data if any (oldest first; across instances in Cyclone's order).
  /// Dispose/unregister notifications met on the way are taken and skipped. False when nothing
  /// with data is available or on error; `out` is untouched then.
  /// Real-time: no allocation in this layer, no blocking, no exceptions.
  [[nodiscard]] bool take(Msg& out) noexcept {
    for (;;) {
      if (WireCodec<Msg>::take(reader_.get(), out, meta_) <= 0) return false;
      if (meta_.valid) {
        ++taken_;
        last_hop_ns_ = dds_time() - meta_.source_ns;
        sequence_.on_sample(meta_.writer, meta_.seq);
        return true;
      }
    }
  }

  /// Takes everything available and leaves the last sample with data in `out` (for unkeyed
  /// latest-value use; on keyed topics that is the last in Cyclone's order, not per instance).
  /// False when nothing with data was available. Real-time: as take().
  [[nodiscard]] bool read_latest(Msg& out) noexcept {
    bool got = false;
    while (take(out)) got = true;
    return got;
  }

  /// Writers currently matched (subscription-matched status, current_count); 0 on error.
  uint32_t matched() const noexcept { return detail::matched_writers(reader_.get()); }
  /// Waits (polling, set-up only) until at least `n` writers are matched; false on timeout.
  bool wait_matched(uint32_t n, std::chrono::nanoseconds timeout) const {
    return detail::wait_matched(reader_.get(), false, n, timeout);
  }
  uint64_t taken() const noexcept { return taken_; }
  /// The DDS hop of the sample take() returned last: from the writer's write (its source
  /// timestamp) to this take [ns]. Includes the wait until the reading thread got to it.
  /// Both ends use CLOCK_REALTIME: across hosts it is only as good as their clock sync.
  int64_t last_hop_ns() const noexcept { return last_hop_ns_; }
  /// Source timestamp, writer and sequence number of the sample take() returned last.
  const SampleMeta& last_meta() const noexcept { return meta_; }
  /// Gaps in the writers' sequence numbers of the samples taken (see SequenceCheck).
  const SequenceCheck& sequence() const noexcept { return sequence_; }
  /// Samples DDS reported lost or rejected on this reader (sample-lost + sample-rejected).
  uint64_t lost() const noexcept { return detail::lost_samples(reader_.get()); }
  /// Requested-deadline and liveliness status (see ReaderWatch). Real-time: no allocation.
  ReaderWatch watch() const noexcept { return detail::reader_watch(reader_.get()); }
  dds_entity_t handle() const noexcept { return reader_.get(); }

 private:
  Entity topic_;  // deleted after the reader (reverse declaration order)
  Entity reader_;
  uint64_t taken_ = 0;
  int64_t last_hop_ns_ = 0;
  SampleMeta meta_;
  SequenceCheck sequence_;
};

/// A guard condition: a flag another thread (or a signal-safe path) raises to wake a WaitSet.
/// Level-triggered: stays triggered until reset().
class GuardCondition {
 public:
  /// @throws std::system_error "create guard condition: ..."
  explicit GuardCondition(Participant& p);
  /// Raises the flag. Real-time: no allocation, no exceptions.
  void trigger() noexcept;
  /// Lowers the flag.
  void reset() noexcept;
  /// Reads and lowers the flag; true if it was raised.
  bool take_triggered() noexcept;
  dds_entity_t handle() const noexcept { return guard_.get(); }

 private:
  Entity guard_;
};

/// A waitset over readers (data available) and guard conditions.
class WaitSet {
 public:
  /// @throws std::system_error "create waitset: ..."
  explicit WaitSet(Participant& p);

  /// Wakes wait() while `r` holds samples not yet read (a read condition on the reader; level
  /// triggered, so take everything you want before waiting again). The attach argument reported
  /// by wait(span) is r.handle(). The read condition lives until this WaitSet or the reader dies.
  /// @throws std::system_error "attach reader to waitset: ..."
  template <class Msg>
  void attach(Reader<Msg>& r) {
    attach_reader(r.handle());
  }
  /// Wakes wait() while `g` is triggered; its attach argument is g.handle().
  /// @throws std::system_error "attach guard condition to waitset: ..."
  void attach(GuardCondition& g);

  /// Blocks until something attached is triggered or `timeout` passes (max() = forever).
  /// @return number of triggered entities, 0 on timeout, < 0 (a retcode) on error.
  /// Real-time: no allocation, no exceptions (it blocks, by design).
  int wait(std::chrono::nanoseconds timeout) noexcept;
  /// As wait(timeout), also storing up to triggered.size() attach arguments (entity handles of
  /// the triggered readers / guard conditions) in `triggered`.
  int wait(std::span<dds_attach_t> triggered, std::chrono::nanoseconds timeout) noexcept;

  dds_entity_t handle() const noexcept { return waitset_.get(); }

 private:
  void attach_reader(dds_entity_t reader);
  Entity waitset_;
  std::vector<Entity> conditions_;  // read conditions we created; deleted before the waitset
};

/// Converts a C++ duration to a Cyclone relative time (max() → DDS_INFINITY, negative → 0).
dds_duration_t to_duration(std::chrono::nanoseconds d) noexcept;

}  // namespace hil::dds
