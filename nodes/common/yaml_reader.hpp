#pragma once
/// @file yaml_reader.hpp
/// Checked access to YAML configuration: every malformed input becomes a ConfigError whose
/// message names the file, the line and the dotted key path, e.g.
///   config/scenarios/x.yaml:12: key 'initial_state.omega_BN_B_deg_s': expected a sequence of
///   3 numbers, got a string
/// Set-up only (throws); never used on a real-time path.

#include <yaml-cpp/yaml.h>

#include <Eigen/Core>
#include <filesystem>
#include <optional>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

namespace hil::config {

/// Bad configuration or user input, detected at start-up.
class ConfigError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// A YAML node together with where it came from (file and dotted key path).
class YamlReader {
 public:
  /// Parses a file. Throws ConfigError when it cannot be read or parsed ("FILE: cannot open",
  /// "FILE:LINE: YAML syntax error: ...") or when the top level is not a mapping.
  static YamlReader load_file(const std::filesystem::path& file);

  YamlReader(YAML::Node node, std::filesystem::path file, std::string path);

  [[nodiscard]] bool has(const std::string& key) const;
  /// Child mapping entry; throws "missing required key" when absent.
  [[nodiscard]] YamlReader at(const std::string& key) const;
  /// Child mapping entry or std::nullopt.
  [[nodiscard]] std::optional<YamlReader> find(const std::string& key) const;
  /// Elements of a sequence; throws when this node is not a sequence.
  [[nodiscard]] std::vector<YamlReader> elements() const;

  [[nodiscard]] bool is_map() const { return node_.IsMap(); }
  [[nodiscard]] bool is_sequence() const { return node_.IsSequence(); }
  [[nodiscard]] bool is_scalar() const { return node_.IsScalar(); }

  [[nodiscard]] std::string as_string() const;
  [[nodiscard]] double as_double() const;
  [[nodiscard]] int64_t as_int() const;
  [[nodiscard]] bool as_bool() const;
  [[nodiscard]] std::vector<double> as_doubles(std::size_t expected_size = 0) const;
  [[nodiscard]] Eigen::Vector3d as_vector3() const;
  /// A 3x3 matrix given as three rows of three numbers, or as a diagonal of three numbers
  /// when allow_diagonal is true.
  [[nodiscard]] Eigen::Matrix3d as_matrix3(bool allow_diagonal = true) const;

  // Typed access of a child with a default when absent.
  [[nodiscard]] std::string get_string(const std::string& key) const { return at(key).as_string(); }
  [[nodiscard]] double get_double(const std::string& key) const { return at(key).as_double(); }
  [[nodiscard]] std::string get_string(const std::string& key, const std::string& def) const;
  [[nodiscard]] double get_double(const std::string& key, double def) const;
  [[nodiscard]] int64_t get_int(const std::string& key, int64_t def) const;
  [[nodiscard]] bool get_bool(const std::string& key, bool def) const;

  /// Throws when the mapping has a key not in `allowed` (catches typos such as 'duraton_s').
  void check_keys(const std::set<std::string>& allowed) const;

  /// An error about this node: "FILE:LINE: key 'PATH': WHAT".
  [[nodiscard]] ConfigError error(const std::string& what) const;

  [[nodiscard]] const std::filesystem::path& file() const { return file_; }
  [[nodiscard]] const std::string& path() const { return path_; }
  [[nodiscard]] int line() const { return node_.Mark().line + 1; }
  [[nodiscard]] const YAML::Node& node() const { return node_; }

 private:
  [[nodiscard]] std::string child_path(const std::string& key) const;
  [[nodiscard]] std::string kind() const;

  YAML::Node node_;
  std::filesystem::path file_;
  std::string path_;
};

}  // namespace hil::config
