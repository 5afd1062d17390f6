#pragma once
/// @file schema.hpp
/// JSON Schema (draft 2020-12 subset: type, properties, items) of a recorded topic, derived from
/// a sample of its message as JSON: what MCAP viewers (Foxglove, PlotJuggler) read to name and
/// plot the fields of a "json" channel.
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>

namespace hil::record {

/// The schema of values shaped like `sample` (integers, numbers, booleans, strings, arrays of
/// one shape, objects), as text, titled `title`.
[[nodiscard]] std::string json_schema(const nlohmann::json& sample, std::string_view title);

}  // namespace hil::record
