#include "bus/dds/security.hpp"

#include <dds/dds.h>
#include <dlfcn.h>

#include <cstdlib>
#include <stdexcept>

#include "bus/dds/dds.hpp"

namespace hil::dds {

namespace {

std::string plugin(const std::string& dir, const char* name) {
  return dir.empty() ? std::string(name) : dir + "/lib" + name + ".so";
}

}  // namespace

std::string security_plugin_dir() {
  if (const char* env = std::getenv("HIL_DDS_SECURITY_LIBDIR"); env != nullptr && env[0] != '\0') return env;
  Dl_info info{};
  if (dladdr(reinterpret_cast<void*>(&dds_create_participant), &info) != 0 && info.dli_fname != nullptr) {
    const auto dir = std::filesystem::path(info.dli_fname).parent_path() / "libddsc0debian";
    if (std::filesystem::exists(dir / "libdds_security_auth.so")) return dir.string();
  }
  return "";
}

std::string plain_config() {
  const char* env = std::getenv("CYCLONEDDS_URI");
  return env != nullptr && env[0] != '\0' ? std::string(env) : std::string(kLoopbackConfig);
}

std::string security_config(const std::filesystem::path& dir_in, const std::string& identity) {
  std::error_code ec;
  const auto dir = std::filesystem::absolute(dir_in, ec);
  for (const std::string f : {std::string("identity_ca.pem"), std::string("permissions_ca.pem"),
                              std::string("governance.p7s"), identity + ".pem", identity + "_key.pem",
                              "permissions_" + identity + ".p7s"}) {
    if (!std::filesystem::is_regular_file(dir / f)) {
      throw std::runtime_error("secure mode: " + (dir / f).string() + " is missing (make the files of '" + identity +
                               "' with: scripts/dds-security " + dir.string() + " --nodes \"" + identity + " ...\")");
    }
  }
  const std::string d = "file:" + dir.string() + "/";
  const std::string lib = security_plugin_dir();
  return "<CycloneDDS><Domain Id=\"any\"><Security>"
         "<Authentication><Library path=\"" + plugin(lib, "dds_security_auth") +
         "\" initFunction=\"init_authentication\" finalizeFunction=\"finalize_authentication\"/>"
         "<IdentityCA>" + d + "identity_ca.pem</IdentityCA>"
         "<IdentityCertificate>" + d + identity + ".pem</IdentityCertificate>"
         "<PrivateKey>" + d + identity + "_key.pem</PrivateKey></Authentication>"
         "<AccessControl><Library path=\"" + plugin(lib, "dds_security_ac") +
         "\" initFunction=\"init_access_control\" finalizeFunction=\"finalize_access_control\"/>"
         "<PermissionsCA>" + d + "permissions_ca.pem</PermissionsCA>"
         "<Governance>" + d + "governance.p7s</Governance>"
         "<Permissions>" + d + "permissions_" + identity + ".p7s</Permissions></AccessControl>"
         "<Cryptographic><Library path=\"" + plugin(lib, "dds_security_crypto") +
         "\" initFunction=\"init_crypto\" finalizeFunction=\"finalize_crypto\"/></Cryptographic>"
         "</Security></Domain></CycloneDDS>";
}

std::string secure_uri(const std::filesystem::path& dir, const std::string& identity, const std::string& plain) {
  return plain + "," + security_config(dir, identity);
}

}  // namespace hil::dds
