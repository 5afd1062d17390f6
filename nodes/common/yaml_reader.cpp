#include "nodes/common/yaml_reader.hpp"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>

namespace hil::config {

YamlReader YamlReader::load_file(const std::filesystem::path& file) {
  std::ifstream in(file);
  if (!in) throw ConfigError(file.string() + ": cannot open file");
  YAML::Node root;
  try {
    root = YAML::Load(in);
  } catch (const YAML::Exception& e) {
    throw ConfigError(file.string() + ":" + std::to_string(e.mark.line + 1) +
                      ": YAML syntax error: " + e.msg);
  }
  YamlReader r(root, file, "");
  if (!root.IsMap()) throw r.error("expected a mapping at the top level, got " + r.kind());
  return r;
}

YamlReader::YamlReader(YAML::Node node, std::filesystem::path file, std::string path)
    : node_(std::move(node)), file_(std::move(file)), path_(std::move(path)) {}

std::string YamlReader::child_path(const std::string& key) const {
  return path_.empty() ? key : path_ + "." + key;
}

std::string YamlReader::kind() const {
  switch (node_.Type()) {
    case YAML::NodeType::Map: return "a mapping";
    case YAML::NodeType::Sequence: return "a sequence";
    case YAML::NodeType::Null: return "nothing (null)";
    case YAML::NodeType::Undefined: return "nothing";
    case YAML::NodeType::Scalar: {
      const std::string& s = node_.Scalar();
      char* end = nullptr;
      std::strtod(s.c_str(), &end);
      if (!s.empty() && end && *end == '\0') return "the number " + s;
      return "the string '" + s + "'";
    }
  }
  return "something else";
}

ConfigError YamlReader::error(const std::string& what) const {
  std::ostringstream os;
  os << file_.string();
  if (node_.IsDefined() && node_.Mark().line >= 0) os << ":" << line();
  os << ": ";
  if (!path_.empty()) os << "key '" << path_ << "': ";
  os << what;
  return ConfigError(os.str());
}

bool YamlReader::has(const std::string& key) const {
  return node_.IsMap() && node_[key].IsDefined();
}

YamlReader YamlReader::at(const std::string& key) const {
  if (!node_.IsMap()) throw error("expected a mapping, got " + kind());
  YAML::Node child = node_[key];
  if (!child.IsDefined()) {
    // Point at the parent mapping's line: the child has no position of its own.
    std::ostringstream os;
    os << file_.string() << ":" << line() << ": missing required key '" << child_path(key) << "'";
    throw ConfigError(os.str());
  }
  return YamlReader(child, file_, child_path(key));
}

std::optional<YamlReader> YamlReader::find(const std::string& key) const {
  if (!has(key)) return std::nullopt;
  return at(key);
}

std::vector<YamlReader> YamlReader::elements() const {
  if (!node_.IsSequence()) throw error("expected a sequence, got " + kind());
  std::vector<YamlReader> out;
  out.reserve(node_.size());
  for (std::size_t i = 0; i < node_.size(); ++i) {
    out.emplace_back(node_[i], file_, path_ + "[" + std::to_string(i) + "]");
  }
  return out;
}

std::string YamlReader::as_string() const {
  if (!node_.IsScalar()) throw error("expected a string, got " + kind());
  return node_.Scalar();
}

double YamlReader::as_double() const {
  if (!node_.IsScalar()) throw error("expected a number, got " + kind());
  const std::string& s = node_.Scalar();
  char* end = nullptr;
  const double v = std::strtod(s.c_str(), &end);
  if (s.empty() || end == nullptr || *end != '\0') throw error("expected a number, got " + kind());
  if (!std::isfinite(v)) throw error("expected a finite number, got '" + s + "'");
  return v;
}

int64_t YamlReader::as_int() const {
  if (!node_.IsScalar()) throw error("expected an integer, got " + kind());
  const std::string& s = node_.Scalar();
  char* end = nullptr;
  errno = 0;
  const long long v = std::strtoll(s.c_str(), &end, 0);  // base 0: accepts 0x11 for node ids
  if (s.empty() || end == nullptr || *end != '\0' || errno != 0) {
    throw error("expected an integer, got " + kind());
  }
  return static_cast<int64_t>(v);
}

bool YamlReader::as_bool() const {
  if (!node_.IsScalar()) throw error("expected true or false, got " + kind());
  const std::string& s = node_.Scalar();
  if (s == "true" || s == "True" || s == "yes" || s == "on") return true;
  if (s == "false" || s == "False" || s == "no" || s == "off") return false;
  throw error("expected true or false, got " + kind());
}

std::vector<double> YamlReader::as_doubles(std::size_t expected_size) const {
  const std::string want =
      expected_size ? "a sequence of " + std::to_string(expected_size) + " numbers"
                    : "a sequence of numbers";
  if (!node_.IsSequence()) throw error("expected " + want + ", got " + kind());
  if (expected_size && node_.size() != expected_size) {
    throw error("expected " + want + ", got " + std::to_string(node_.size()) + " elements");
  }
  std::vector<double> out;
  for (const auto& e : elements()) out.push_back(e.as_double());
  return out;
}

Eigen::Vector3d YamlReader::as_vector3() const {
  const auto v = as_doubles(3);
  return {v[0], v[1], v[2]};
}

Eigen::Matrix3d YamlReader::as_matrix3(bool allow_diagonal) const {
  if (!node_.IsSequence() || node_.size() != 3) {
    throw error(std::string("expected three rows of three numbers") +
                (allow_diagonal ? " or a diagonal of three numbers" : "") + ", got " + kind());
  }
  Eigen::Matrix3d m = Eigen::Matrix3d::Zero();
  if (node_[0].IsScalar()) {
    if (!allow_diagonal) throw error("expected three rows of three numbers");
    m.diagonal() = as_vector3();
    return m;
  }
  const auto rows = elements();
  for (int r = 0; r < 3; ++r) m.row(r) = rows[static_cast<std::size_t>(r)].as_vector3().transpose();
  return m;
}

std::string YamlReader::get_string(const std::string& key, const std::string& def) const {
  return has(key) ? at(key).as_string() : def;
}
double YamlReader::get_double(const std::string& key, double def) const {
  return has(key) ? at(key).as_double() : def;
}
int64_t YamlReader::get_int(const std::string& key, int64_t def) const {
  return has(key) ? at(key).as_int() : def;
}
bool YamlReader::get_bool(const std::string& key, bool def) const {
  return has(key) ? at(key).as_bool() : def;
}

void YamlReader::check_keys(const std::set<std::string>& allowed) const {
  if (!node_.IsMap()) throw error("expected a mapping, got " + kind());
  for (const auto& kv : node_) {
    const std::string key = kv.first.as<std::string>();
    if (!allowed.count(key)) {
      std::string list;
      for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
      YamlReader child(kv.first, file_, child_path(key));
      throw child.error("unknown key (allowed here: " + list + ")");
    }
  }
}

}  // namespace hil::config
