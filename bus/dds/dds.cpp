#include "bus/dds/dds.hpp"

#include <pthread.h>
#include <sched.h>

#include <cstdlib>
#include <cstring>
#include <map>
#include <memory>
#include <mutex>
#include <stdexcept>
#include <string>
#include <thread>
#include <utility>

namespace hil::dds {

namespace {

class DdsCategory final : public std::error_category {
 public:
  const char* name() const noexcept override { return "dds"; }
  std::string message(int ev) const override {
    return std::string(retcode_name(ev)) + " (" + dds_strretcode(ev) + ")";
  }
};

struct QosDeleter {
  void operator()(dds_qos_t* q) const noexcept { dds_delete_qos(q); }
};
using QosPtr = std::unique_ptr<dds_qos_t, QosDeleter>;

QosPtr make_qos(const QosProfile& p) {
  QosPtr q(dds_create_qos());
  if (!q) throw std::runtime_error("create QoS: out of memory");
  dds_qset_reliability(q.get(),
                       p.reliability == Reliability::reliable ? DDS_RELIABILITY_RELIABLE
                                                              : DDS_RELIABILITY_BEST_EFFORT,
                       to_duration(p.max_blocking));
  dds_qset_durability(q.get(), p.durability == Durability::transient_local
                                   ? DDS_DURABILITY_TRANSIENT_LOCAL
                                   : DDS_DURABILITY_VOLATILE);
  if (p.keep_all) {
    dds_qset_history(q.get(), DDS_HISTORY_KEEP_ALL, 0);
  } else {
    dds_qset_history(q.get(), DDS_HISTORY_KEEP_LAST, p.depth);
  }
  // Cyclone sizes the history a transient-local writer replays to late joiners from the
  // durability-service history, not from the writer's own history.
  dds_qset_durability_service(q.get(), 0, DDS_HISTORY_KEEP_LAST, p.late_joiner_depth,
                              DDS_LENGTH_UNLIMITED, DDS_LENGTH_UNLIMITED, DDS_LENGTH_UNLIMITED);
  dds_qset_deadline(q.get(), to_duration(p.deadline));
  dds_qset_liveliness(q.get(), DDS_LIVELINESS_AUTOMATIC, to_duration(p.liveliness_lease));
  dds_qset_ownership(q.get(), DDS_OWNERSHIP_SHARED);
  dds_qset_destination_order(q.get(), DDS_DESTINATIONORDER_BY_RECEPTION_TIMESTAMP);
  dds_qset_latency_budget(q.get(), 0);
  return q;
}

// Explicitly created domains of this process.
struct DomainEntry {
  dds_entity_t handle = 0;
  int holders = 0;           // DomainRefs holding it
  int threads_priority = 0;  // SCHED_FIFO priority its configuration gave Cyclone's threads
};
struct DomainRegistry {
  std::mutex mutex;
  std::map<uint32_t, DomainEntry> domains;
};

DomainRegistry& registry() {
  static DomainRegistry r;
  return r;
}

const char* env_config() {
  const char* uri = std::getenv("CYCLONEDDS_URI");
  return uri != nullptr && uri[0] != '\0' ? uri : nullptr;
}

void* probe_thread(void*) { return nullptr; }

}  // namespace

const char* const kLoopbackConfig =
    "<CycloneDDS><Domain Id=\"any\"><General><Interfaces>"
    "<NetworkInterface name=\"lo\" multicast=\"true\"/></Interfaces>"
    "<AllowMulticast>spdp</AllowMulticast></General>"
    "<Discovery><ParticipantIndex>none</ParticipantIndex></Discovery></Domain></CycloneDDS>";

const char* retcode_name(dds_return_t rc) noexcept {
  // Indexed by -rc for DDS_RETCODE_OK (0) .. DDS_RETCODE_NOT_ALLOWED_BY_SECURITY (-13).
  static constexpr const char* kNames[] = {"DDS_RETCODE_OK",
                                           "DDS_RETCODE_ERROR",
                                           "DDS_RETCODE_UNSUPPORTED",
                                           "DDS_RETCODE_BAD_PARAMETER",
                                           "DDS_RETCODE_PRECONDITION_NOT_MET",
                                           "DDS_RETCODE_OUT_OF_RESOURCES",
                                           "DDS_RETCODE_NOT_ENABLED",
                                           "DDS_RETCODE_IMMUTABLE_POLICY",
                                           "DDS_RETCODE_INCONSISTENT_POLICY",
                                           "DDS_RETCODE_ALREADY_DELETED",
                                           "DDS_RETCODE_TIMEOUT",
                                           "DDS_RETCODE_NO_DATA",
                                           "DDS_RETCODE_ILLEGAL_OPERATION",
                                           "DDS_RETCODE_NOT_ALLOWED_BY_SECURITY"};
  static_assert(DDS_RETCODE_NOT_ALLOWED_BY_SECURITY == -13 && DDS_RETCODE_TIMEOUT == -10);
  if (rc > 0 || rc < DDS_RETCODE_NOT_ALLOWED_BY_SECURITY) return "DDS_RETCODE_UNKNOWN";
  return kNames[-rc];
}

const std::error_category& dds_category() noexcept {
  static const DdsCategory category;
  return category;
}

dds_return_t check(dds_return_t rc, std::string_view what) {
  if (rc < 0) throw std::system_error(rc, dds_category(), std::string(what));
  return rc;
}

dds_duration_t to_duration(std::chrono::nanoseconds d) noexcept {
  if (d == std::chrono::nanoseconds::max()) return DDS_INFINITY;
  if (d.count() < 0) return 0;
  return static_cast<dds_duration_t>(d.count());
}

// ---------------------------------------------------------------------------------------------
// Entity

Entity& Entity::operator=(Entity&& other) noexcept {
  if (this != &other) {
    reset();
    handle_ = other.release();
  }
  return *this;
}

void Entity::reset() noexcept {
  if (handle_ > 0) (void)dds_delete(handle_);
  handle_ = 0;
}

dds_entity_t Entity::release() noexcept {
  const dds_entity_t h = handle_;
  handle_ = 0;
  return h;
}

// ---------------------------------------------------------------------------------------------
// DomainRef / Participant

DomainRef::DomainRef(uint32_t domain_id, const std::string& config, int threads_priority,
                     std::string_view what)
    : domain_id_(domain_id) {
  auto& r = registry();
  const std::lock_guard lock(r.mutex);
  if (auto it = r.domains.find(domain_id); it != r.domains.end()) {
    ++it->second.holders;
    held_ = true;
    existed_ = true;
    threads_priority_ = it->second.threads_priority;
    return;
  }
  const dds_entity_t d = dds_create_domain(domain_id, config.c_str());
  if (d == DDS_RETCODE_PRECONDITION_NOT_MET) {  // created outside this class: use it as is
    existed_ = true;
    return;
  }
  check(d, "create participant on domain " + std::to_string(domain_id) + " (" + std::string(what) + ")");
  r.domains.emplace(domain_id, DomainEntry{d, 1, threads_priority});
  held_ = true;
  threads_priority_ = threads_priority;
}

DomainRef::~DomainRef() { release(); }

DomainRef::DomainRef(DomainRef&& other) noexcept
    : domain_id_(other.domain_id_),
      held_(std::exchange(other.held_, false)),
      existed_(other.existed_),
      threads_priority_(std::exchange(other.threads_priority_, 0)) {}

DomainRef& DomainRef::operator=(DomainRef&& other) noexcept {
  if (this != &other) {
    release();
    domain_id_ = other.domain_id_;
    held_ = std::exchange(other.held_, false);
    existed_ = other.existed_;
    threads_priority_ = std::exchange(other.threads_priority_, 0);
  }
  return *this;
}

void DomainRef::release() noexcept {
  if (!held_) return;
  held_ = false;
  threads_priority_ = 0;
  auto& r = registry();
  const std::lock_guard lock(r.mutex);
  auto it = r.domains.find(domain_id_);
  if (it == r.domains.end()) return;
  if (--it->second.holders == 0) {
    (void)dds_delete(it->second.handle);
    r.domains.erase(it);
  }
}

std::string realtime_threads_config(int priority) {
  if (priority < 1 || priority > 99) {
    throw std::invalid_argument("Cyclone thread priority " + std::to_string(priority) +
                                ": must be 1..99 (SCHED_FIFO)");
  }
  std::string xml =
      "<CycloneDDS><Domain Id=\"any\"><Internal><MultipleReceiveThreads>false"
      "</MultipleReceiveThreads></Internal><Threads>";
  for (const char* name : kRealtimeThreadNames) {
    xml += std::string("<Thread Name=\"") + name +
           "\"><Scheduling><Class>realtime</Class><Priority>" + std::to_string(priority) +
           "</Priority></Scheduling></Thread>";
  }
  xml += "</Threads></Domain></CycloneDDS>";
  return xml;
}

std::string fifo_threads_refusal(int priority) {
  const std::string what = "SCHED_FIFO priority " + std::to_string(priority) + " for new threads";
  const int lo = sched_get_priority_min(SCHED_FIFO);
  const int hi = sched_get_priority_max(SCHED_FIFO);
  if (priority < lo || priority > hi) {
    return what + " refused (outside " + std::to_string(lo) + ".." + std::to_string(hi) + ")";
  }
  pthread_attr_t attr;
  if (const int rc = pthread_attr_init(&attr); rc != 0) {
    return what + " not probed (pthread_attr_init: " + std::strerror(rc) + ")";
  }
  sched_param param{};
  param.sched_priority = priority;
  int rc = pthread_attr_setinheritsched(&attr, PTHREAD_EXPLICIT_SCHED);
  if (rc == 0) rc = pthread_attr_setschedpolicy(&attr, SCHED_FIFO);
  if (rc == 0) rc = pthread_attr_setschedparam(&attr, &param);
  pthread_t probe{};
  if (rc == 0) rc = pthread_create(&probe, &attr, probe_thread, nullptr);
  (void)pthread_attr_destroy(&attr);
  if (rc != 0) return what + " refused (" + std::strerror(rc) + ")";
  (void)pthread_join(probe, nullptr);
  return {};
}

Participant::Participant(uint32_t domain_id) : Participant(domain_id, ParticipantOptions{}) {}

Participant::Participant(uint32_t domain_id, const ParticipantOptions& options)
    : domain_id_(domain_id) {
  const char* env = env_config();
  std::string threads;  // configuration fragment for Cyclone's threads, "" = none
  if (const int prio = options.threads_fifo_priority; prio != 0) {
    threads_refused_ = fifo_threads_refusal(prio);
    if (threads_refused_.empty()) threads = realtime_threads_config(prio);
  }
  const std::string plain = env != nullptr ? std::string(env) : std::string(kLoopbackConfig);
  const char* plain_what = env != nullptr ? "CYCLONEDDS_URI configuration" : "loopback configuration";
  if (!threads.empty()) {
    try {
      domain_ = DomainRef(domain_id, plain + "," + threads, options.threads_fifo_priority,
                          std::string(plain_what) + " with real-time threads");
    } catch (const std::system_error& e) {
      // Cyclone rejected the combination (e.g. the user's configuration clashes with it):
      // go on with the plain configuration, which throws if it is bad by itself.
      threads_refused_ = std::string("Cyclone rejected the real-time thread configuration (") +
                         e.what() + ")";
    }
    if (domain_.existed() && domain_.threads_priority() != options.threads_fifo_priority) {
      const int had = domain_.threads_priority();
      threads_refused_ = "domain " + std::to_string(domain_id) +
                         " already existed in this process with " +
                         (had > 0 ? "SCHED_FIFO " + std::to_string(had) + " threads"
                                  : std::string("default thread scheduling"));
    }
  }
  if (!domain_.held() && !domain_.existed() && env == nullptr) {
    domain_ = DomainRef(domain_id, plain, 0, plain_what);
  }
  dds_qos_t* qos = nullptr;
  if (!options.name.empty()) {
    qos = dds_create_qos();
    dds_qset_entity_name(qos, options.name.c_str());
  }
  const dds_entity_t pp = dds_create_participant(domain_id, qos, nullptr);
  if (qos != nullptr) dds_delete_qos(qos);
  participant_ = Entity(static_cast<dds_entity_t>(check(pp, "create participant on domain " + std::to_string(domain_id))));
}

dds_return_t Participant::cut_off(std::chrono::nanoseconds duration) const noexcept {
  return dds_domain_set_deafmute(participant_.get(), true, true, to_duration(duration));
}

// ---------------------------------------------------------------------------------------------
// Topics, writers, readers

QosProfile QosProfile::stream() {
  return {Reliability::reliable,           Durability::transient_local,    false, 32,
          std::chrono::nanoseconds::max(), std::chrono::milliseconds(100), 1};
}

QosProfile QosProfile::state() {
  return {Reliability::reliable,           Durability::transient_local,    false, 1,
          std::chrono::nanoseconds::max(), std::chrono::milliseconds(100), 1};
}

QosProfile QosProfile::event() {
  return {Reliability::reliable,           Durability::volatile_,          true, 1,
          std::chrono::nanoseconds::max(), std::chrono::milliseconds(100), 1};
}

namespace detail {

Entity create_topic(Participant& p, const dds_topic_descriptor_t* desc, std::string_view name) {
  const std::string n(name);
  return Entity(
      check(dds_create_topic(p.handle(), desc, n.c_str(), nullptr, nullptr), "create topic " + n));
}

Entity create_writer(Participant& p, const Entity& topic, const QosProfile& qos,
                     std::string_view name) {
  const QosPtr q = make_qos(qos);
  return Entity(check(dds_create_writer(p.handle(), topic.get(), q.get(), nullptr),
                      "create writer on topic " + std::string(name)));
}

Entity create_reader(Participant& p, const Entity& topic, const QosProfile& qos,
                     std::string_view name) {
  const QosPtr q = make_qos(qos);
  return Entity(check(dds_create_reader(p.handle(), topic.get(), q.get(), nullptr),
                      "create reader on topic " + std::string(name)));
}

uint32_t matched_readers(dds_entity_t writer) noexcept {
  dds_publication_matched_status_t st{};
  if (dds_get_publication_matched_status(writer, &st) < 0) return 0;
  return st.current_count;
}

uint32_t matched_writers(dds_entity_t reader) noexcept {
  dds_subscription_matched_status_t st{};
  if (dds_get_subscription_matched_status(reader, &st) < 0) return 0;
  return st.current_count;
}

ReaderWatch reader_watch(dds_entity_t reader) noexcept {
  ReaderWatch w;
  dds_requested_deadline_missed_status_t d{};
  if (dds_get_requested_deadline_missed_status(reader, &d) >= 0) w.deadline_missed = d.total_count;
  dds_liveliness_changed_status_t l{};
  if (dds_get_liveliness_changed_status(reader, &l) >= 0) {
    w.writers_alive = static_cast<int32_t>(l.alive_count);
    w.writers_not_alive = static_cast<int32_t>(l.not_alive_count);
  }
  w.writers_matched = matched_writers(reader);
  return w;
}

uint64_t lost_samples(dds_entity_t reader) noexcept {
  dds_sample_lost_status_t lost{};
  dds_sample_rejected_status_t rejected{};
  uint64_t n = 0;
  if (dds_get_sample_lost_status(reader, &lost) >= 0) n += lost.total_count;
  if (dds_get_sample_rejected_status(reader, &rejected) >= 0) n += rejected.total_count;
  return n;
}

bool wait_matched(dds_entity_t entity, bool writer, uint32_t n, std::chrono::nanoseconds timeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  for (;;) {
    const uint32_t m = writer ? matched_readers(entity) : matched_writers(entity);
    if (m >= n) return true;
    if (std::chrono::steady_clock::now() >= deadline) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
}

}  // namespace detail

// ---------------------------------------------------------------------------------------------
// GuardCondition / WaitSet

GuardCondition::GuardCondition(Participant& p)
    : guard_(check(dds_create_guardcondition(p.handle()), "create guard condition")) {}

void GuardCondition::trigger() noexcept { (void)dds_set_guardcondition(guard_.get(), true); }

void GuardCondition::reset() noexcept { (void)dds_set_guardcondition(guard_.get(), false); }

bool GuardCondition::take_triggered() noexcept {
  bool triggered = false;
  if (dds_take_guardcondition(guard_.get(), &triggered) < 0) return false;
  return triggered;
}

WaitSet::WaitSet(Participant& p)
    : waitset_(check(dds_create_waitset(p.handle()), "create waitset")) {}

void WaitSet::attach_reader(dds_entity_t reader) {
  Entity cond(
      check(dds_create_readcondition(
                reader, DDS_NOT_READ_SAMPLE_STATE | DDS_ANY_VIEW_STATE | DDS_ANY_INSTANCE_STATE),
            "attach reader to waitset (create read condition)"));
  check(dds_waitset_attach(waitset_.get(), cond.get(), static_cast<dds_attach_t>(reader)),
        "attach reader to waitset");
  conditions_.push_back(std::move(cond));
}

void WaitSet::attach(GuardCondition& g) {
  check(dds_waitset_attach(waitset_.get(), g.handle(), static_cast<dds_attach_t>(g.handle())),
        "attach guard condition to waitset");
}

int WaitSet::wait(std::chrono::nanoseconds timeout) noexcept {
  return static_cast<int>(dds_waitset_wait(waitset_.get(), nullptr, 0, to_duration(timeout)));
}

int WaitSet::wait(std::span<dds_attach_t> triggered, std::chrono::nanoseconds timeout) noexcept {
  return static_cast<int>(
      dds_waitset_wait(waitset_.get(), triggered.data(), triggered.size(), to_duration(timeout)));
}

}  // namespace hil::dds
