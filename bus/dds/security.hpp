#pragma once
/// @file security.hpp
/// Secure mode: a participant's Cyclone DDS Security configuration, from a directory that
/// scripts/dds-security made (docs/dds-security.md).
///
/// The directory holds, by name, what every identity needs: identity_ca.pem,
/// permissions_ca.pem, governance.p7s, and per identity NODE.pem, NODE_key.pem and
/// permissions_NODE.p7s. The configuration is composed here from those names, so the directory
/// may be moved or mounted anywhere (a container's /opt/hil/certs) after it was made.

#include <filesystem>
#include <string>

namespace hil::dds {

/// The `<Security>` configuration fragment of `identity` (e.g. "adcs") for the files in `dir`
/// (made absolute). Throws std::runtime_error naming the first missing file and the command
/// that makes it.
[[nodiscard]] std::string security_config(const std::filesystem::path& dir, const std::string& identity);

/// What a process that joins with `identity` gets as CYCLONEDDS_URI: its plain configuration
/// (CYCLONEDDS_URI of this process if set, else kLoopbackConfig) followed by
/// security_config(dir, identity). Throws as security_config.
[[nodiscard]] std::string secure_uri(const std::filesystem::path& dir, const std::string& identity,
                                     const std::string& plain);

/// The plain configuration of this process: CYCLONEDDS_URI if set and not empty, else
/// kLoopbackConfig.
[[nodiscard]] std::string plain_config();

/// Where Cyclone's security plugins are: HIL_DDS_SECURITY_LIBDIR if set, else the
/// libddsc0debian directory beside the loaded libddsc (Debian's layout), else "" (Cyclone then
/// loads them by bare name from the default library path).
[[nodiscard]] std::string security_plugin_dir();

}  // namespace hil::dds
