#include "bus/canopen/master.hpp"

#include <stdexcept>
#include <string>

namespace hil::canopen {

Master::Master(const MasterConfig& config)
    : config_(config),
      tx_(config.tx_capacity),
      events_(config.event_capacity),
      consumer_(config.max_slaves),
      hb_events_(config.max_slaves * 2 + 4),
      heartbeat_(config.node_id) {
  if (config.heartbeat_ms != 0 && !valid_node_id(config.node_id)) {
    throw std::invalid_argument("CANopen master: heartbeat needs a node id in 1..127, got " +
                                std::to_string(config.node_id));
  }
  sync_.configure(config.sync_cob_id, config.sync_period_us, config.sync_overflow);
  clients_.reserve(config.max_slaves);
  reported_.reserve(config.max_slaves);
}

void Master::add_slave(uint8_t node_id, uint16_t heartbeat_consumer_ms) {
  consumer_.add(node_id, heartbeat_consumer_ms);  // validates id, duplicates and room
  clients_.push_back(
      std::make_unique<SdoClient>(node_id, config_.sdo_buffer_bytes, config_.sdo_timeout_ns));
  reported_.push_back(0);
}

void Master::start(int64_t now_ns) noexcept {
  if (config_.heartbeat_ms != 0) heartbeat_.start(now_ns, config_.heartbeat_ms);
  if (config_.sync_period_us != 0) sync_.start(now_ns);
}

void Master::send_nmt(NmtCommand command, uint8_t node_id) noexcept {
  tx_.push(encode_nmt(command, node_id));
}

SdoClient* Master::sdo(uint8_t node_id) noexcept {
  for (auto& c : clients_) {
    if (c->server_node_id() == node_id) return c.get();
  }
  return nullptr;
}

void Master::forward_heartbeat_events() noexcept {
  HeartbeatEvent e{};
  while (hb_events_.pop(e)) {
    MasterEvent m;
    m.kind = MasterEventKind::heartbeat;
    m.node_id = e.node_id;
    m.t_ns = e.t_ns;
    m.heartbeat = e;
    events_.push(m);
  }
}

void Master::report_sdo(std::size_t i, int64_t now_ns) noexcept {
  const SdoResult& r = clients_[i]->result();
  if (r.sequence == reported_[i]) return;
  reported_[i] = r.sequence;
  MasterEvent m;
  m.kind = MasterEventKind::sdo_finished;
  m.node_id = clients_[i]->server_node_id();
  m.t_ns = now_ns;
  m.sdo = r;
  events_.push(m);
}

RxResult Master::on_frame(const can_frame& f, int64_t now_ns) noexcept {
  if ((f.can_id & (CAN_EFF_FLAG | CAN_ERR_FLAG)) != 0) return RxResult::ignored;
  const uint32_t id = f.can_id & CAN_SFF_MASK;
  if (is_heartbeat_id(id)) {
    const RxResult r = consumer_.on_frame(f, now_ns, hb_events_);
    if (r == RxResult::rejected) ++rejected_;
    forward_heartbeat_events();
    return r;
  }
  if (id > kEmcyBase && id <= kEmcyBase + 127 &&
      sdo(static_cast<uint8_t>(id - kEmcyBase)) != nullptr) {
    const auto e = decode_emcy(f);
    if (!e) {
      ++rejected_;
      return RxResult::rejected;
    }
    MasterEvent m;
    m.kind = MasterEventKind::emcy;
    m.node_id = e->node_id;
    m.t_ns = now_ns;
    m.emcy = *e;
    events_.push(m);
    return RxResult::handled;
  }
  if (id > kSdoTxBase && id <= kSdoTxBase + 127) {
    for (std::size_t i = 0; i < clients_.size(); ++i) {
      const RxResult r = clients_[i]->on_frame(f, now_ns, tx_);
      if (r == RxResult::ignored) continue;
      if (r == RxResult::rejected) ++rejected_;
      report_sdo(i, now_ns);
      return r;
    }
  }
  return RxResult::ignored;
}

void Master::on_tick(int64_t now_ns) noexcept {
  consumer_.on_tick(now_ns, hb_events_);
  forward_heartbeat_events();
  for (std::size_t i = 0; i < clients_.size(); ++i) {
    clients_[i]->on_tick(now_ns, tx_);
    report_sdo(i, now_ns);
  }
  (void)sync_.on_tick(now_ns, tx_);
  (void)heartbeat_.on_tick(now_ns, NmtState::operational, tx_);
}

}  // namespace hil::canopen
