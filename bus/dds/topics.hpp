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
///
/// Conversion to the wire (topics.cpp): every field is copied; wheel arrays are copied whole
/// (all kMaxWheels entries, whatever the count); text is truncated to its bound with a NUL
/// always kept (node: 31 characters, message: 95); a NodeState outside the enumeration goes on
/// the wire as NodeState::error, and so does an unknown wire value coming back.

#include "bus/dds/dds.hpp"
#include "bus/dds/messages.hpp"

namespace hil::dds {

template <>
struct TopicTraits<msg::SimClock> {
  static constexpr const char* name = "SimClock";
  static QosProfile default_qos() { return QosProfile::stream(); }
};

template <>
struct TopicTraits<msg::TruthState> {
  static constexpr const char* name = "TruthState";
  static QosProfile default_qos() { return QosProfile::stream(); }
};

template <>
struct TopicTraits<msg::GyroSample> {
  static constexpr const char* name = "GyroSample";
  static QosProfile default_qos() { return QosProfile::stream(); }
};

template <>
struct TopicTraits<msg::WheelCommand> {
  static constexpr const char* name = "WheelCommand";
  static QosProfile default_qos() { return QosProfile::stream(); }
};

template <>
struct TopicTraits<msg::WheelTelemetry> {
  static constexpr const char* name = "WheelTelemetry";
  static QosProfile default_qos() { return QosProfile::stream(); }
};

template <>
struct TopicTraits<msg::WheelEffect> {
  static constexpr const char* name = "WheelEffect";
  static QosProfile default_qos() { return QosProfile::stream(); }
};

template <>
struct TopicTraits<msg::NodeHealth> {
  static constexpr const char* name = "NodeHealth";
  static QosProfile default_qos() { return QosProfile::state(); }
};

// The codecs are compiled once, in topics.cpp.
extern template struct WireCodec<msg::SimClock>;
extern template struct WireCodec<msg::TruthState>;
extern template struct WireCodec<msg::GyroSample>;
extern template struct WireCodec<msg::WheelCommand>;
extern template struct WireCodec<msg::WheelTelemetry>;
extern template struct WireCodec<msg::WheelEffect>;
extern template struct WireCodec<msg::NodeHealth>;

}  // namespace hil::dds
