#include "nodes/can_gateway/master_link.hpp"

#include <cstdio>
#include <ctime>

namespace hil::can_gateway {

namespace {
int64_t now_ns() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}
}  // namespace

MasterLink::MasterLink(can::Channel& channel, canopen::Master& master, std::function<void(int)> idle)
    : channel_(channel), master_(master), idle_(std::move(idle)) {}

void MasterLink::flush_locked() {
  can_frame f{};
  while (master_.tx().pop(f)) {
    if (channel_.send(f) == can::Status::ok) {
      ++frames_sent_;
    } else {
      ++send_failures_;
    }
  }
}

canopen::RxResult MasterLink::feed(const can_frame& f, int64_t t) {
  std::lock_guard lock(mutex_);
  const auto r = master_.on_frame(f, t);
  flush_locked();
  return r;
}

void MasterLink::service(int64_t t) {
  std::lock_guard lock(mutex_);
  master_.on_tick(t);
  flush_locked();
}

void MasterLink::send_nmt(canopen::NmtCommand c, uint8_t node_id, int64_t /*now_ns*/) {
  std::lock_guard lock(mutex_);
  master_.send_nmt(c, node_id);
  flush_locked();
}

bool MasterLink::pop_event(canopen::MasterEvent& out) {
  std::lock_guard lock(mutex_);
  return master_.events().pop(out);
}

std::optional<int64_t> MasterLink::last_heard_ns(uint8_t node_id) {
  std::lock_guard lock(mutex_);
  return master_.slave_last_heard_ns(node_id);
}

std::optional<canopen::NmtState> MasterLink::state(uint8_t node_id) {
  std::lock_guard lock(mutex_);
  return master_.slave_state(node_id);
}

SdoReply MasterLink::wait_sdo(uint8_t node_id, uint32_t before, int timeout_ms) {
  const int64_t deadline = now_ns() + static_cast<int64_t>(timeout_ms) * 1'000'000;
  for (;;) {
    {
      std::lock_guard lock(mutex_);
      master_.on_tick(now_ns());
      flush_locked();
      canopen::SdoClient* c = master_.sdo(node_id);
      const auto& r = c->result();
      if (!c->busy() && r.sequence != before) {
        SdoReply out;
        char buf[160];
        switch (r.outcome) {
          case canopen::SdoOutcome::success:
            out.ok = true;
            out.data.assign(c->data().begin(), c->data().end());
            return out;
          case canopen::SdoOutcome::server_abort:
          case canopen::SdoOutcome::client_abort:
          case canopen::SdoOutcome::timeout:
            std::snprintf(buf, sizeof buf, "%s 0x%08X: %s",
                          r.outcome == canopen::SdoOutcome::server_abort   ? "device aborted the SDO transfer with"
                          : r.outcome == canopen::SdoOutcome::timeout ? "no SDO answer in time, aborted with"
                                                                      : "SDO transfer aborted locally with",
                          static_cast<unsigned>(r.code), std::string(canopen::abort_text(r.code)).c_str());
            out.error = buf;
            return out;
          case canopen::SdoOutcome::none:
            break;
        }
      }
    }
    if (now_ns() > deadline) {
      std::lock_guard lock(mutex_);
      master_.sdo(node_id)->abort(canopen::AbortCode::timeout, master_.tx());
      flush_locked();
      return {false, "no SDO answer from node " + std::to_string(node_id) + " within " +
                         std::to_string(timeout_ms) + " ms", {}};
    }
    idle_(1);
  }
}

SdoReply MasterLink::upload(uint8_t node_id, uint16_t index, uint8_t sub, int timeout_ms) {
  uint32_t before = 0;
  {
    std::lock_guard lock(mutex_);
    canopen::SdoClient* c = master_.sdo(node_id);
    if (c == nullptr) return {false, "node " + std::to_string(node_id) + " is not configured", {}};
    before = c->result().sequence;
    if (!c->start_upload(index, sub, now_ns(), master_.tx())) return {false, "SDO client busy", {}};
    flush_locked();
  }
  return wait_sdo(node_id, before, timeout_ms);
}

SdoReply MasterLink::download(uint8_t node_id, uint16_t index, uint8_t sub,
                              const std::vector<uint8_t>& data, int timeout_ms) {
  uint32_t before = 0;
  {
    std::lock_guard lock(mutex_);
    canopen::SdoClient* c = master_.sdo(node_id);
    if (c == nullptr) return {false, "node " + std::to_string(node_id) + " is not configured", {}};
    before = c->result().sequence;
    if (!c->start_download(index, sub, data, now_ns(), master_.tx())) {
      return {false, "SDO client busy or value too long", {}};
    }
    flush_locked();
  }
  return wait_sdo(node_id, before, timeout_ms);
}

}  // namespace hil::can_gateway
