#include "nodes/can_gateway/device_bridge.hpp"

#include "nodes/common/yaml_reader.hpp"

#include <algorithm>

namespace hil::can_gateway {

namespace {

bool command_field(const std::string& name, uint8_t& out) {
  if (name == "torque_Nm") out = static_cast<uint8_t>(CommandField::torque_Nm);
  else if (name == "on_time_s") out = static_cast<uint8_t>(CommandField::on_time_s);
  else return false;
  return true;
}

bool telemetry_field(const std::string& name, uint8_t& out) {
  static const std::pair<const char*, TelemetryField> table[] = {
      {"speed_rad_s", TelemetryField::speed_rad_s}, {"torque_Nm", TelemetryField::torque_Nm},
      {"status", TelemetryField::status},           {"on_time_s", TelemetryField::on_time_s},
      {"cycles", TelemetryField::cycles},           {"angle_rad", TelemetryField::angle_rad},
      {"rate_rad_s", TelemetryField::rate_rad_s}};
  for (const auto& [n, f] : table) {
    if (name == n) {
      out = static_cast<uint8_t>(f);
      return true;
    }
  }
  return false;
}

}  // namespace

DeviceBridge::DeviceBridge(const config::GatewayDevice& device) : device_(&device) {
  const auto layouts = canopen::pdo_layouts_from_eds(device.profile.eds, device.node_id);
  const std::size_t channels = std::min(device.channels(), kMaxChannels);
  auto bind = [&](const std::vector<config::FieldBinding>& fields, canopen::PdoDirection dir,
                  bool is_command, std::vector<Frame>& out) {
    for (const auto& l : layouts) {
      if (l.direction != dir || !l.valid) continue;
      Frame fr{l, {}};
      for (const auto& b : fields) {
        uint8_t field = 0;
        if (!(is_command ? command_field(b.field, field) : telemetry_field(b.field, field))) {
          throw config::ConfigError(device.profile.file.string() + ": unknown field '" + b.field + "'");
        }
        const std::size_t n = b.per_channel ? channels : 1;
        for (std::size_t c = 0; c < n; ++c) {
          if (const auto* e = l.find(b.index, static_cast<uint8_t>(b.sub + c))) {
            fr.bound.push_back({*e, field, static_cast<uint8_t>(c), b.scale});
          }
        }
      }
      if (!fr.bound.empty()) out.push_back(std::move(fr));
    }
  };
  bind(device.profile.commands, canopen::PdoDirection::receive, true, rpdos_);
  bind(device.profile.telemetry, canopen::PdoDirection::transmit, false, tpdos_);
  if (tpdos_.size() > 32) throw config::ConfigError(device.profile.file.string() + ": more than 32 TPDOs");
  for (std::size_t i = 0; i < tpdos_.size(); ++i) {
    if (tpdos_[i].layout.transmission == 1) sync_mask_ |= 1u << i;
  }
  out_.reserve(rpdos_.size());
}

const std::vector<can_frame>& DeviceBridge::encode_commands(const ChannelCommands& c) noexcept {
  out_.clear();
  for (const auto& fr : rpdos_) {
    can_frame f = canopen::make_frame(fr.layout.cob_id, fr.layout.dlc);
    std::span<uint8_t, 8> data(f.data, 8);
    for (const auto& b : fr.bound) {
      const auto& src = b.field == static_cast<uint8_t>(CommandField::torque_Nm) ? c.torque_Nm : c.on_time_s;
      if (!canopen::encode_entry(b.entry, src[b.channel] / b.scale, data)) ++saturated_;
    }
    out_.push_back(f);
  }
  return out_;
}

bool DeviceBridge::owns(uint32_t id) const noexcept {
  return std::any_of(tpdos_.begin(), tpdos_.end(), [&](const Frame& f) { return f.layout.cob_id == id; });
}

bool DeviceBridge::on_tpdo(const can_frame& f) noexcept {
  if ((f.can_id & (CAN_EFF_FLAG | CAN_RTR_FLAG)) != 0) return false;
  for (std::size_t i = 0; i < tpdos_.size(); ++i) {
    const Frame& fr = tpdos_[i];
    if (fr.layout.cob_id != (f.can_id & CAN_SFF_MASK)) continue;
    if (f.can_dlc < fr.layout.dlc) return false;
    if ((sync_mask_ & (1u << i)) != 0 && (received_mask_ & (1u << i)) != 0) {
      // The previous SYNC's set never completed: a frame of it was lost.
      ++incomplete_;
      next_set();
    }
    for (const auto& b : fr.bound) {
      const auto v = canopen::decode_entry(b.entry, f);
      if (v) telemetry_.v[b.field][b.channel] = *v * b.scale;
    }
    received_mask_ |= 1u << i;
    return true;
  }
  return false;
}

std::vector<uint32_t> DeviceBridge::tpdo_ids() const {
  std::vector<uint32_t> ids;
  for (const auto& f : tpdos_) ids.push_back(f.layout.cob_id);
  return ids;
}

}  // namespace hil::can_gateway
