#pragma once
/// @file topics.hpp
/// The spacecraft bus topics: which domain message travels on which topic, with which QoS.
///
/// Include this header (not the generated IDL header) to use Writer<Msg> / Reader<Msg> with the
/// domain types of bus/dds/messages.hpp:
///
///   hil::dds::Participant p(domain);
///   hil::dds::Writer<hil::msg::SimClock> clock(p);          // topic "SimClock", stream QoS
///   if (!clock.write(sample)) { /* counted in clock.failures() */ }
///
/// | topic          | type                | key   | default QoS     |
/// |----------------|---------------------|-------|-----------------|
/// | SimClock       | msg::SimClock       | -     | stream()        |
/// | TruthState     | msg::TruthState     | -     | stream()        |
/// | GyroSample     | msg::GyroSample     | -     | stream()        |
/// | WheelCommand   | msg::WheelCommand   | -     | stream()        |
/// | WheelTelemetry | msg::WheelTelemetry | wheel | stream()        |
/// | WheelEffect    | msg::WheelEffect    | wheel | stream()        |
/// | NodeHealth     | msg::NodeHealth     | node  | state()         |
/// | AttitudeSample | msg::AttitudeSample | -     | stream()        |
/// | EncoderSample  | msg::EncoderSample  | -     | stream()        |
/// | ThrusterCommand| msg::ThrusterCommand| -     | stream()        |
/// | ThrusterEffect | msg::ThrusterEffect | thruster | stream()     |
/// | ThrusterTelemetry | msg::ThrusterTelemetry | thruster | stream() |
/// | GimbalCommand  | msg::GimbalCommand  | -     | stream()        |
/// | GimbalEffect   | msg::GimbalEffect   | joint | stream()        |
/// | GimbalTelemetry| msg::GimbalTelemetry| joint | stream()        |
/// | DeviceHealth   | msg::DeviceHealth   | device| state()         |
/// | BusStats       | msg::BusStats       | bus   | state()         |
/// | TimingStats    | msg::TimingStats    | node, path | state()    |
/// | FaultEvent     | msg::FaultEvent     | -     | event()         |
/// | FaultCommand   | msg::FaultCommand   | -     | event()         |
///
/// Conversion to the wire (topics.cpp): every field is copied; wheel arrays are copied whole
/// (all kMaxWheels entries, whatever the count); text is truncated to its bound with a NUL
/// always kept (node: 31 characters, message: 95); a NodeState outside the enumeration goes on
/// the wire as NodeState::error, and so does an unknown wire value coming back.

#include "bus/dds/dds.hpp"
#include "bus/dds/messages.hpp"

namespace hil::dds {

/// Every topic of the spacecraft bus: X(type, default QoS profile). The topic name is the type name.
#define HIL_DDS_TOPICS(X)                 \
  X(SimClock, stream)                     \
  X(TruthState, stream)                   \
  X(GyroSample, stream)                   \
  X(AttitudeSample, stream)               \
  X(EncoderSample, stream)                \
  X(WheelCommand, stream)                 \
  X(WheelTelemetry, stream)               \
  X(WheelEffect, stream)                  \
  X(ThrusterCommand, stream)              \
  X(ThrusterEffect, stream)               \
  X(ThrusterTelemetry, stream)            \
  X(GimbalCommand, stream)                \
  X(GimbalEffect, stream)                 \
  X(GimbalTelemetry, stream)              \
  X(DeviceHealth, state)                  \
  X(BusStats, state)                      \
  X(TimingStats, state)                   \
  X(FaultEvent, event)                    \
  X(FaultCommand, event)                  \
  X(NodeHealth, state)

#define HIL_DDS_TOPIC_TRAITS(T, QOS)                                       \
  template <>                                                              \
  struct TopicTraits<msg::T> {                                             \
    static constexpr const char* name = #T;                                \
    static QosProfile default_qos() { return QosProfile::QOS(); }          \
  };                                                                       \
  extern template struct WireCodec<msg::T>;
HIL_DDS_TOPICS(HIL_DDS_TOPIC_TRAITS)
#undef HIL_DDS_TOPIC_TRAITS

}  // namespace hil::dds
