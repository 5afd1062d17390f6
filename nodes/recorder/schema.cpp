#include "nodes/recorder/schema.hpp"

namespace hil::record {

namespace {

nlohmann::ordered_json schema_of(const nlohmann::json& v) {
  switch (v.type()) {
    case nlohmann::json::value_t::boolean: return {{"type", "boolean"}};
    case nlohmann::json::value_t::number_integer:
    case nlohmann::json::value_t::number_unsigned: return {{"type", "integer"}};
    case nlohmann::json::value_t::number_float: return {{"type", "number"}};
    case nlohmann::json::value_t::string: return {{"type", "string"}};
    case nlohmann::json::value_t::array: {
      nlohmann::ordered_json s{{"type", "array"}};
      if (!v.empty()) s["items"] = schema_of(v.front());
      return s;
    }
    case nlohmann::json::value_t::object: {
      nlohmann::ordered_json props = nlohmann::ordered_json::object();
      for (const auto& [k, x] : v.items()) props[k] = schema_of(x);
      return {{"type", "object"}, {"properties", props}};
    }
    default: return nlohmann::ordered_json::object();  // null: any value
  }
}

}  // namespace

std::string json_schema(const nlohmann::json& sample, std::string_view title) {
  nlohmann::ordered_json s{{"$schema", "https://json-schema.org/draft/2020-12/schema"},
                           {"title", std::string(title)}};
  const nlohmann::ordered_json body = schema_of(sample);  // items() of a temporary would dangle
  for (const auto& [k, v] : body.items()) s[k] = v;
  return s.dump();
}

}  // namespace hil::record
