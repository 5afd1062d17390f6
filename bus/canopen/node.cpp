#include "bus/canopen/node.hpp"

#include <cstdio>
#include <stdexcept>
#include <string>

namespace hil::canopen {

namespace {

std::size_t consumer_capacity(const ObjectDictionary& od) {
  const Object* o = od.find_object(0x1016);
  if (o == nullptr) return 1;
  const std::size_t n = od.subs_of(*o).size();
  return n > 1 ? n - 1 : 1;
}

void require(const ObjectDictionary& od, uint16_t index, uint8_t sub, DataType type,
             const char* what) {
  const SubObject* s = od.find(index, sub);
  if (s == nullptr || s->type() != type) {
    char buf[96];
    std::snprintf(buf, sizeof buf, "object 0x%04X sub-index %u (%s, %s) is required",
                  static_cast<unsigned>(index), static_cast<unsigned>(sub), what,
                  std::string(data_type_name(type)).c_str());
    throw std::invalid_argument(buf);
  }
}

// A COB-ID value that names an 11-bit identifier (bits 11..29 clear).
bool plain_11bit(uint32_t v) noexcept { return (v & 0x3FFFF800u) == 0; }

}  // namespace

Node::Node(ObjectDictionary od, const NodeConfig& config, NodeApplication* app)
    : od_(std::move(od)),
      node_id_(config.node_id),
      app_(app),
      tx_(config.tx_capacity),
      nmt_(config.node_id),
      hb_producer_(config.node_id),
      hb_consumer_(consumer_capacity(od_)),
      hb_events_(consumer_capacity(od_) * 2 + 4),
      sdo_(od_, config.node_id, config.sdo_timeout_ns),
      emcy_(od_, config.node_id),
      pdo_(od_, this) {
  if (!valid_node_id(node_id_)) {
    throw std::invalid_argument("node id " + std::to_string(node_id_) + " is not in 1..127");
  }
  require(od_, 0x1000, 0, DataType::unsigned32, "device type");
  require(od_, 0x1018, 1, DataType::unsigned32, "identity: vendor-ID");
  od_.freeze();
  sync_cob_ = od_.find(0x1005, 0);
  sync_period_ = od_.find(0x1006, 0);
  sync_overflow_ = od_.find(0x1019, 0);
  hb_time_ = od_.find(0x1017, 0);
  if (hb_time_ != nullptr && hb_time_->type() != DataType::unsigned16) {
    throw std::invalid_argument("object 0x1017 (producer heartbeat time) must be UNSIGNED16");
  }
  if (sync_cob_ != nullptr && sync_cob_->type() != DataType::unsigned32) {
    throw std::invalid_argument("object 0x1005 (COB-ID SYNC) must be UNSIGNED32");
  }
  if (const Object* o = od_.find_object(0x1016)) {
    for (const auto& s : od_.subs_of(*o)) {
      if (s.sub() != 0 && s.type() != DataType::unsigned32) {
        throw std::invalid_argument(
            "object 0x1016 (consumer heartbeat time): entries must be "
            "UNSIGNED32");
      }
    }
  }
  install_hooks();
}

void Node::install_hooks() {
  if (sync_cob_ != nullptr) {
    od_.set_write_hook(0x1005, [this](const WriteRequest& r) {
      const uint32_t v = detail::load_le(r.data);
      const uint32_t old = sync_cob_->as_u32();
      if (!plain_11bit(v)) return AbortCode::value_range;
      // The identifier may not change while this device generates SYNC with it.
      if ((v & kCobIdBit30) && (old & kCobIdBit30) && (v & CAN_SFF_MASK) != (old & CAN_SFF_MASK)) {
        return AbortCode::value_range;
      }
      return AbortCode::none;
    });
  }
  if (sync_overflow_ != nullptr) {
    od_.set_write_hook(0x1019, [this](const WriteRequest& r) {
      if (r.data.empty() || r.data[0] == 1 || r.data[0] > 240) return AbortCode::value_range;
      if (sync_period_ != nullptr && sync_period_->as_u32() != 0 &&
          r.data[0] != sync_overflow_->as_u32()) {
        return AbortCode::device_state;
      }
      return AbortCode::none;
    });
  }
  if (od_.find_object(0x1014) != nullptr) {
    od_.set_write_hook(0x1014, [this](const WriteRequest& r) {
      const uint32_t v = detail::load_le(r.data);
      const SubObject* cur = od_.find(0x1014, 0);
      const uint32_t old = cur != nullptr ? cur->as_u32() : 0;
      if (!plain_11bit(v)) return AbortCode::value_range;
      if (!(v & kCobIdInvalid) && !(old & kCobIdInvalid) &&
          (v & CAN_SFF_MASK) != (old & CAN_SFF_MASK)) {
        return AbortCode::value_range;
      }
      return AbortCode::none;
    });
  }
  if (hb_time_ != nullptr) {
    od_.set_write_hook(0x1017, [this](const WriteRequest& r) {
      hb_producer_.start(now_ns_, static_cast<uint16_t>(detail::load_le(r.data)));
      return AbortCode::none;
    });
  }
  if (const Object* o = od_.find_object(0x1016)) {
    const std::size_t n = od_.subs_of(*o).size();
    od_.set_write_hook(0x1016, [this, n](const WriteRequest& r) {
      if (r.sub == 0) return AbortCode::read_only;
      const uint32_t v = detail::load_le(r.data);
      const auto node = static_cast<uint8_t>((v >> 16) & 0xFF);
      const auto ms = static_cast<uint16_t>(v & 0xFFFF);
      if ((v & 0xFF000000u) != 0 || node > 127) return AbortCode::value_range;
      for (std::size_t i = 1; i < n; ++i) {
        if (i == r.sub) continue;
        const SubObject* other = od_.find(0x1016, static_cast<uint8_t>(i));
        if (other == nullptr) continue;
        const uint32_t ov = other->as_u32();
        if (node != 0 && ms != 0 && ((ov >> 16) & 0xFF) == node && (ov & 0xFFFF) != 0) {
          return AbortCode::value_range;
        }
      }
      const uint32_t old = od_.find(0x1016, r.sub)->as_u32();
      const auto old_node = static_cast<uint8_t>((old >> 16) & 0xFF);
      if (valid_node_id(old_node)) (void)hb_consumer_.set(old_node, 0, true);
      if (valid_node_id(node) && ms != 0 && !hb_consumer_.set(node, ms)) {
        return AbortCode::general;
      }
      return AbortCode::none;
    });
  }
}

uint32_t Node::sync_cob_id() const noexcept {
  return sync_cob_ != nullptr ? sync_cob_->as_u32() : kSyncCobIdDefault;
}

uint8_t Node::sync_overflow() const noexcept {
  return sync_overflow_ != nullptr ? static_cast<uint8_t>(sync_overflow_->as_u32()) : 0;
}

void Node::load_heartbeat_consumer() noexcept {
  hb_consumer_.clear();
  hb_events_.clear();
  const Object* o = od_.find_object(0x1016);
  if (o == nullptr) return;
  for (const auto& s : od_.subs_of(*o)) {
    if (s.sub() == 0) continue;
    const uint32_t v = s.as_u32();
    const auto node = static_cast<uint8_t>((v >> 16) & 0xFF);
    const auto ms = static_cast<uint16_t>(v & 0xFFFF);
    if (valid_node_id(node) && ms != 0) (void)hb_consumer_.set(node, ms);
  }
}

void Node::refresh_sync_producer(int64_t now_ns) noexcept {
  const uint32_t cob = sync_cob_id();
  const uint32_t period = sync_period_ != nullptr ? sync_period_->as_u32() : 0;
  sync_producer_.configure(cob, period, sync_overflow());
  const bool generate = (cob & kCobIdBit30) != 0 && period != 0;
  if (generate && !sync_producer_.running()) sync_producer_.start(now_ns);
  if (!generate && sync_producer_.running()) sync_producer_.stop();
}

void Node::reset(bool full, int64_t now_ns) noexcept {
  const NmtState from = nmt_.state();
  if (full) {
    od_.restore_defaults(0x0000, 0xFFFF);
    emcy_.reset();
  } else {
    od_.restore_defaults(0x1000, 0x1FFF);
    emcy_.refresh_register();
  }
  (void)pdo_.reset();
  sdo_.reset();
  const SubObject* rx = od_.find(0x1200, 1);
  const SubObject* tx = od_.find(0x1200, 2);
  if (rx != nullptr && tx != nullptr) {
    sdo_.set_cob_ids(rx->as_u32(), tx->as_u32());
  } else {
    sdo_.set_cob_ids(kSdoRxBase + node_id_, kSdoTxBase + node_id_);
  }
  load_heartbeat_consumer();
  sync_producer_.stop();
  if (app_ != nullptr) {
    app_->on_reset(full ? NmtCommand::reset_node : NmtCommand::reset_communication, now_ns);
  }
  // Boot-up: the node leaves initialising with the boot-up message.
  tx_.push(encode_heartbeat(node_id_, NmtState::initialising));
  ++counters_.boot_ups;
  nmt_.booted();
  hb_producer_.start(now_ns, hb_time_ != nullptr ? static_cast<uint16_t>(hb_time_->as_u32()) : 0);
  refresh_sync_producer(now_ns);
  if (app_ != nullptr) app_->on_state_change(from, nmt_.state(), now_ns);
}

void Node::boot(int64_t now_ns) noexcept {
  now_ns_ = now_ns;
  (void)nmt_.apply({NmtCommand::reset_node, node_id_});
  reset(true, now_ns);
}

void Node::apply_nmt(const NmtRequest& r, int64_t now_ns) noexcept {
  const NmtState from = nmt_.state();
  switch (nmt_.apply(r)) {
    case NmtAction::none:
      return;
    case NmtAction::reset_node:
      ++counters_.nmt_commands;
      reset(true, now_ns);
      return;
    case NmtAction::reset_communication:
      ++counters_.nmt_commands;
      reset(false, now_ns);
      return;
    case NmtAction::state_changed:
      ++counters_.nmt_commands;
      break;
  }
  const NmtState to = nmt_.state();
  if (to == NmtState::operational) pdo_.start(now_ns);
  if (to == NmtState::stopped) sdo_.reset();
  if (app_ != nullptr) app_->on_state_change(from, to, now_ns);
}

void Node::process_sync(uint8_t counter, int64_t now_ns) noexcept {
  ++counters_.syncs;
  const bool operational = allowed(Service::pdo);
  if (operational) pdo_.apply_sync(now_ns);
  if (app_ != nullptr) app_->on_sync(counter, now_ns);
  if (operational) pdo_.on_sync(counter, now_ns, tx_);
}

void Node::drain_heartbeat_events() noexcept {
  HeartbeatEvent e{};
  while (hb_events_.pop(e)) {
    if (e.kind == HeartbeatEventKind::timeout) {
      const uint8_t mfr[1] = {e.node_id};
      (void)emcy_.raise(emcy::kHeartbeat, emcy::kRegCommunication, mfr, e.t_ns,
                        allowed(Service::emcy), tx_);
    } else if (e.kind == HeartbeatEventKind::resumed || e.kind == HeartbeatEventKind::boot_up) {
      bool any = false;
      const Object* o = od_.find_object(0x1016);
      for (const auto& s : o != nullptr ? od_.subs_of(*o) : std::span<const SubObject>{}) {
        if (s.sub() != 0 &&
            hb_consumer_.timed_out(static_cast<uint8_t>((s.as_u32() >> 16) & 0xFF))) {
          any = true;
        }
      }
      if (!any && emcy_.active(emcy::kHeartbeat)) {
        (void)emcy_.clear(emcy::kHeartbeat, e.t_ns, allowed(Service::emcy), tx_);
      }
    }
    if (app_ != nullptr) app_->on_heartbeat_event(e);
  }
}

RxResult Node::on_frame(const can_frame& f, int64_t now_ns) noexcept {
  now_ns_ = now_ns;
  ++counters_.frames;
  if (nmt_.state() == NmtState::initialising) return RxResult::ignored;
  if ((f.can_id & (CAN_EFF_FLAG | CAN_ERR_FLAG)) != 0) return RxResult::ignored;
  const uint32_t id = f.can_id & CAN_SFF_MASK;

  if (id == kNmtCobId) {
    const auto r = decode_nmt(f);
    if (!r) {
      ++counters_.rejected;
      return RxResult::rejected;
    }
    apply_nmt(*r, now_ns);
    return RxResult::handled;
  }

  const uint32_t sync_cob = sync_cob_id();
  if (id == (sync_cob & CAN_SFF_MASK) && (sync_cob & kCobIdBit30) == 0) {
    if (!allowed(Service::sync)) {
      ++counters_.blocked;
      return RxResult::ignored;
    }
    const auto c = decode_sync(f, sync_cob);
    const uint8_t expected_dlc = sync_overflow() >= 2 ? 1 : 0;
    if (!c || f.can_dlc != expected_dlc) {
      ++counters_.rejected;
      ++counters_.sync_length_errors;
      const uint8_t mfr[1] = {f.can_dlc};
      (void)emcy_.raise(emcy::kSyncLength, emcy::kRegCommunication, mfr, now_ns,
                        allowed(Service::emcy), tx_);
      return RxResult::rejected;
    }
    if (emcy_.active(emcy::kSyncLength)) {
      (void)emcy_.clear(emcy::kSyncLength, now_ns, allowed(Service::emcy), tx_);
    }
    process_sync(*c, now_ns);
    return RxResult::handled;
  }

  if (id == sdo_.rx_cob_id()) {
    if (!allowed(Service::sdo)) {
      ++counters_.blocked;
      return RxResult::ignored;
    }
    const RxResult r = sdo_.on_frame(f, now_ns, tx_);
    if (r == RxResult::rejected) ++counters_.rejected;
    return r;
  }

  if (is_heartbeat_id(id)) {
    const RxResult r = hb_consumer_.on_frame(f, now_ns, hb_events_);
    if (r == RxResult::rejected) ++counters_.rejected;
    drain_heartbeat_events();
    return r;
  }

  if (allowed(Service::pdo)) {
    const RxResult r = pdo_.on_frame(f, now_ns);
    if (r == RxResult::rejected) ++counters_.rejected;
    return r;
  }
  return RxResult::ignored;
}

void Node::on_tick(int64_t now_ns) noexcept {
  now_ns_ = now_ns;
  if (nmt_.state() == NmtState::initialising) return;
  // 0x1017 written locally (no hook) takes effect here.
  const uint16_t hb_ms = hb_time_ != nullptr ? static_cast<uint16_t>(hb_time_->as_u32()) : 0;
  if (hb_ms != hb_producer_.period_ms()) hb_producer_.start(now_ns, hb_ms);
  if (hb_producer_.on_tick(now_ns, nmt_.state(), tx_)) ++counters_.heartbeats_sent;
  hb_consumer_.on_tick(now_ns, hb_events_);
  drain_heartbeat_events();
  if (allowed(Service::sdo)) sdo_.on_tick(now_ns, tx_);
  if (allowed(Service::sync)) {
    refresh_sync_producer(now_ns);
    if (sync_producer_.on_tick(now_ns, tx_)) process_sync(sync_producer_.last_counter(), now_ns);
  }
  if (allowed(Service::pdo)) pdo_.on_tick(now_ns, tx_);
  emcy_.on_tick(now_ns, allowed(Service::emcy), tx_);
}

bool Node::request_tpdo(unsigned n, int64_t now_ns) noexcept {
  now_ns_ = now_ns;
  if (!allowed(Service::pdo)) return false;
  return pdo_.request(n, now_ns, tx_);
}

bool Node::raise_emcy(uint16_t code, uint8_t register_bits, std::span<const uint8_t> mfr,
                      int64_t now_ns) noexcept {
  now_ns_ = now_ns;
  return emcy_.raise(code, register_bits, mfr, now_ns, allowed(Service::emcy), tx_);
}

bool Node::clear_emcy(uint16_t code, int64_t now_ns) noexcept {
  now_ns_ = now_ns;
  return emcy_.clear(code, now_ns, allowed(Service::emcy), tx_);
}

void Node::on_rpdo_applied(unsigned n, bool exact_length, int64_t now_ns) noexcept {
  if (exact_length) {
    for (const uint16_t code : {emcy::kPdoLength, emcy::kPdoLengthExceeded, emcy::kRpdoTimeout}) {
      if (emcy_.active(code)) (void)emcy_.clear(code, now_ns, allowed(Service::emcy), tx_);
    }
  }
  if (app_ != nullptr) app_->on_rpdo(n, now_ns);
}

void Node::on_pdo_error(uint16_t emcy_code, unsigned n, int64_t now_ns) noexcept {
  const uint8_t mfr[1] = {static_cast<uint8_t>(n)};
  (void)emcy_.raise(emcy_code, emcy::kRegCommunication, mfr, now_ns, allowed(Service::emcy), tx_);
}

uint32_t Node::device_type() const noexcept { return od_.get<uint32_t>(0x1000, 0).value_or(0); }

Identity Node::identity() const noexcept {
  Identity id;
  id.vendor_id = od_.get<uint32_t>(0x1018, 1).value_or(0);
  id.product_code = od_.get<uint32_t>(0x1018, 2).value_or(0);
  id.revision = od_.get<uint32_t>(0x1018, 3).value_or(0);
  id.serial = od_.get<uint32_t>(0x1018, 4).value_or(0);
  return id;
}

std::string_view Node::device_name() const noexcept {
  const SubObject* s = od_.find(0x1008, 0);
  if (s == nullptr) return {};
  const auto v = s->value();
  return {reinterpret_cast<const char*>(v.data()), v.size()};
}

}  // namespace hil::canopen
