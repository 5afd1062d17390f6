#pragma once
/// @file valve_device.hpp
/// The emulated thruster-valve device: one CAN node drives up to 8 valves. Its protocol
/// (bus/devices/thruster_valve_pdo.hpp): the latest on-time commands are applied at the next
/// SYNC, once (a command is one firing), and every SYNC is answered with the on-times really
/// delivered. Valve model: a commanded on-time below the valve's minimum on-time is not fired
/// (the valve cannot open for less), one above the SYNC period is cut to the period.
/// Passive: no I/O, no clock, no allocation.

#include <linux/can.h>

#include <array>
#include <cstdint>

#include "bus/devices/thruster_valve_pdo.hpp"

namespace hil::thruster_driver {

struct Valve {
  double thrust_N = 1.0;        ///< [N] nominal thrust while open
  double min_on_time_s = 0.0;   ///< [s] shortest opening the valve can make
  double isp_s = 0.0;           ///< [s] specific impulse for propellant accounting; 0 = unknown
  int nozzles = 1;              ///< nozzles the valve opens together (2 for a balanced couple)
};

struct DeviceParams {
  uint8_t node_id = 1;
  std::size_t valve_count = 1;  ///< 1..8
  std::array<Valve, devices::valve::kMaxValves> valves{};
  double period_s = 0.1;        ///< [s] SYNC period: the longest a valve stays open per command
};

struct DeviceCounters {
  uint64_t syncs = 0;
  uint64_t commands = 0;   ///< RPDOs accepted
  uint64_t rejected = 0;   ///< malformed frames for this node
  uint64_t below_min = 0;  ///< commands dropped for being shorter than the minimum on-time
  uint64_t clipped = 0;    ///< commands cut to the SYNC period
  std::array<uint32_t, devices::valve::kMaxValves> cycles{};  ///< openings per valve
  double impulse_Ns = 0.0;     ///< [N s] total delivered, all nozzles
  double propellant_kg = 0.0;  ///< [kg] used: impulse / (Isp g0), where Isp is known
};

class ThrusterValveDevice {
 public:
  explicit ThrusterValveDevice(const DeviceParams& p) : p_(p) {}

  enum class FrameKind { ignored, command, sync, rejected };
  FrameKind on_frame(const can_frame& f, uint8_t* sync_counter) noexcept;

  /// At a SYNC: turns the pending commands into delivered on-times [s] (then clears them).
  const std::array<double, devices::valve::kMaxValves>& fire() noexcept;

  /// The TPDOs answering this SYNC (pdo 0: valves 0-3; pdo 1: valves 4-7).
  [[nodiscard]] can_frame telemetry(int pdo) const noexcept;
  [[nodiscard]] int pdo_count() const noexcept { return p_.valve_count > 4 ? 2 : 1; }

  [[nodiscard]] const DeviceCounters& counters() const noexcept { return counters_; }
  [[nodiscard]] const DeviceParams& params() const noexcept { return p_; }

 private:
  DeviceParams p_;
  DeviceCounters counters_;
  std::array<double, devices::valve::kMaxValves> pending_{};
  std::array<double, devices::valve::kMaxValves> delivered_{};
};

}  // namespace hil::thruster_driver
