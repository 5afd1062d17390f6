// DDS Security of the spacecraft bus on real secured Cyclone domains (ids 180..189, one per test
// case so test processes running in parallel do not meet). At start the certificates, the
// governance and the per-node permissions are made with scripts/dds-security into a temporary
// directory. Every participant is its own process (security_peer), configured like a node:
// CYCLONEDDS_URI = loopback configuration [+ the node's security fragment].
// Each negative result is checked against a positive control in the same test.
#include <gtest/gtest.h>
#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

extern char** environ;

namespace {

namespace fs = std::filesystem;

const std::string kSourceDir = HIL_SOURCE_DIR;
const std::string kPeer = HIL_SECURITY_PEER;
const std::string kPlainConfig = "file://" + kSourceDir + "/config/dds/loopback.xml";

std::string slurp(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

void spit(const fs::path& p, const std::string& text) {
  std::ofstream out(p);
  out << text;
}

std::string replace_all(std::string s, const std::string& from, const std::string& to) {
  for (size_t at = s.find(from); at != std::string::npos; at = s.find(from, at + to.size())) {
    s.replace(at, from.size(), to);
  }
  return s;
}

/// What a finished peer process left: exit status (-1: killed / not run), stdout, stderr.
struct Outcome {
  int status = -1;
  std::string out;
  std::string err;

  /// Number after `key` on the line starting with it ("received 10 matched_max 1"), or -1.
  long value(const std::string& key) const {
    const std::regex re("(^|\n)" + key + " (-?[0-9]+)");
    std::smatch m;
    return std::regex_search(out, m, re) ? std::stol(m[2]) : -1;
  }
  /// Samples a subscriber took from publishers of marker base `b` (0 when none).
  long from_base(int b) const {
    const long v = value("base " + std::to_string(b));
    return v < 0 ? 0 : v;
  }
  /// "received N matched_max W": the W.
  long matched_max() const {
    const std::regex re("received -?[0-9]+ matched_max ([0-9]+)");
    std::smatch m;
    return std::regex_search(out, m, re) ? std::stol(m[1]) : -1;
  }
  /// "published N matched M": the M.
  long matched() const {
    const std::regex re("published [0-9]+ matched ([0-9]+)");
    std::smatch m;
    return std::regex_search(out, m, re) ? std::stol(m[1]) : -1;
  }
  std::string describe() const { return "status " + std::to_string(status) + "\nstdout:\n" + out + "stderr:\n" + err; }
};

/// One security_peer child process.
class Peer {
 public:
  Peer(const fs::path& dir, std::vector<std::string> args) {
    static int serial = 0;
    const std::string stem = "peer" + std::to_string(++serial);
    out_ = dir / (stem + ".out");
    err_ = dir / (stem + ".err");
    std::vector<std::string> argv{kPeer};
    argv.insert(argv.end(), args.begin(), args.end());
    std::vector<char*> cargv;
    for (auto& a : argv) cargv.push_back(a.data());
    cargv.push_back(nullptr);
    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    posix_spawn_file_actions_addopen(&fa, 1, out_.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    posix_spawn_file_actions_addopen(&fa, 2, err_.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (posix_spawn(&pid_, kPeer.c_str(), &fa, nullptr, cargv.data(), environ) != 0) pid_ = -1;
    posix_spawn_file_actions_destroy(&fa);
  }
  ~Peer() {
    if (pid_ > 0) {
      ::kill(pid_, SIGKILL);
      (void)wait();
    }
  }
  Peer(const Peer&) = delete;
  Peer& operator=(const Peer&) = delete;

  Outcome wait() {
    Outcome o;
    if (pid_ > 0) {
      int ws = 0;
      if (::waitpid(pid_, &ws, 0) == pid_ && WIFEXITED(ws)) o.status = WEXITSTATUS(ws);
      pid_ = -1;
    }
    o.out = slurp(out_);
    o.err = slurp(err_);
    return o;
  }

 private:
  pid_t pid_ = -1;
  fs::path out_, err_;
};

constexpr int kRefused = 3;             // security_peer: writer/reader refused by access control
constexpr int kParticipantRefused = 4;  // security_peer: participant refused

class DdsSecurity : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    char tmpl[] = "/tmp/hil-dds-security-XXXXXX";
    if (::mkdtemp(tmpl) == nullptr) {
      setup_error_ = "mkdtemp failed";
      return;
    }
    dir_ = tmpl;
    const std::string cmd = "'" + kSourceDir + "/scripts/dds-security' '" + dir_.string() +
                            "' --days 2 --nodes 'adcs can-gateway sensors dynamics hil fault-injector'"
                            " >'" + (dir_ / "make.log").string() + "' 2>&1";
    const int rc = std::system(cmd.c_str());
    if (rc != 0) setup_error_ = "scripts/dds-security failed (" + std::to_string(rc) + "):\n" + slurp(dir_ / "make.log");
  }
  static void TearDownTestSuite() {
    std::error_code ec;
    if (!dir_.empty() && std::getenv("HIL_KEEP_SECURITY_DIR") == nullptr) fs::remove_all(dir_, ec);
  }
  void SetUp() override { ASSERT_TRUE(setup_error_.empty()) << setup_error_; }

  static std::string secured(const std::string& node) {
    return kPlainConfig + ",file://" + (dir_ / ("cyclonedds_" + node + ".xml")).string();
  }

  /// Starts a peer: mode, config URI, domain, then extra options.
  static std::unique_ptr<Peer> start(const std::string& mode, const std::string& config, int domain,
                                     std::vector<std::string> extra = {}) {
    std::vector<std::string> args{mode, "--config", config, "--domain", std::to_string(domain)};
    args.insert(args.end(), extra.begin(), extra.end());
    return std::make_unique<Peer>(dir_, args);
  }

  /// Runs "publish --seconds 0": creates the writer and quits.
  static Outcome try_writer(const std::string& config, int domain, const std::string& topic) {
    return start("publish", config, domain, {"--topic", topic, "--seconds", "0"})->wait();
  }

  static inline fs::path dir_;
  static inline std::string setup_error_;
};

// Positive baseline: adcs -> can-gateway WheelCommand on an authenticated, encrypted domain.
TEST_F(DdsSecurity, SecuredAdcsWheelCommandReachesSecuredGateway) {
  const int domain = 180;
  auto sub = start("subscribe", secured("can-gateway"), domain, {"--topic", "WheelCommand", "--seconds", "20", "--count", "10"});
  auto pub = start("publish", secured("adcs"), domain, {"--topic", "WheelCommand", "--seconds", "6", "--base", "1"});
  const Outcome s = sub->wait();
  const Outcome p = pub->wait();
  ASSERT_EQ(p.status, 0) << p.describe();
  ASSERT_EQ(s.status, 0) << s.describe();
  EXPECT_EQ(s.value("received"), 10) << s.describe();
  EXPECT_EQ(s.from_base(1), 10) << s.describe();
  EXPECT_EQ(s.matched_max(), 1) << s.describe();
  EXPECT_EQ(p.matched(), 1) << p.describe();
}

// A participant without security (plain loopback configuration) neither matches nor is heard,
// and hears nothing, while a secured writer on the same domain and topic is heard.
TEST_F(DdsSecurity, UnsecuredParticipantIsNeitherMatchedNorHeard) {
  const int domain = 181;
  auto sub = start("subscribe", secured("can-gateway"), domain, {"--topic", "WheelCommand", "--seconds", "8"});
  auto plain_sub = start("subscribe", kPlainConfig, domain, {"--topic", "WheelCommand", "--seconds", "8"});
  auto plain_pub = start("publish", kPlainConfig, domain, {"--topic", "WheelCommand", "--seconds", "7", "--base", "2"});
  auto pub = start("publish", secured("adcs"), domain, {"--topic", "WheelCommand", "--seconds", "7", "--base", "1"});
  const Outcome s = sub->wait();
  const Outcome ps = plain_sub->wait();
  const Outcome pp = plain_pub->wait();
  const Outcome p = pub->wait();
  ASSERT_EQ(s.status, 0) << s.describe();
  ASSERT_EQ(ps.status, 0) << ps.describe();
  ASSERT_EQ(pp.status, 0) << pp.describe();
  ASSERT_EQ(p.status, 0) << p.describe();
  EXPECT_GT(s.from_base(1), 0) << "positive control: the secured writer must be heard\n" << s.describe();
  EXPECT_EQ(s.from_base(2), 0) << "the unsecured writer was heard\n" << s.describe();
  EXPECT_EQ(s.matched_max(), 1) << "the secured reader matched more than the secured writer\n" << s.describe();
  EXPECT_GT(pp.value("published"), 0) << pp.describe();
  EXPECT_EQ(pp.matched(), 1) << "the plain writer should match only the plain reader\n" << pp.describe();
  EXPECT_EQ(ps.from_base(1), 0) << "the unsecured reader heard the secured writer\n" << ps.describe();
  EXPECT_GT(ps.from_base(2), 0) << "positive control: plain to plain must work\n" << ps.describe();
}

// Only adcs may create writers of the actuator commands; every node may read them, and the other
// nodes may publish their own topics.
TEST_F(DdsSecurity, OnlyAdcsMayPublishActuatorCommands) {
  const int domain = 182;
  for (const char* topic : {"WheelCommand", "ThrusterCommand", "GimbalCommand"}) {
    const Outcome ok = try_writer(secured("adcs"), domain, topic);
    EXPECT_EQ(ok.status, 0) << "adcs on " << topic << "\n" << ok.describe();
    for (const char* node : {"sensors", "dynamics", "can-gateway", "hil", "fault-injector"}) {
      const Outcome no = try_writer(secured(node), domain, topic);
      EXPECT_EQ(no.status, kRefused) << node << " on " << topic << "\n" << no.describe();
      EXPECT_NE(no.err.find("DDS_RETCODE_NOT_ALLOWED_BY_SECURITY"), std::string::npos) << no.describe();
    }
    const Outcome reader = start("subscribe", secured("sensors"), domain, {"--topic", topic, "--seconds", "0"})->wait();
    EXPECT_EQ(reader.status, 0) << "sensors may subscribe to " << topic << "\n" << reader.describe();
  }
  const Outcome own = try_writer(secured("sensors"), domain, "GyroSample");
  EXPECT_EQ(own.status, 0) << "sensors may publish GyroSample\n" << own.describe();
}

// sensors' WheelCommand writer is refused, so a reader hears adcs only.
TEST_F(DdsSecurity, RefusedWheelCommandWriterIsNeverHeard) {
  const int domain = 183;
  auto sub = start("subscribe", secured("can-gateway"), domain, {"--topic", "WheelCommand", "--seconds", "7"});
  auto rogue = start("publish", secured("sensors"), domain, {"--topic", "WheelCommand", "--seconds", "6", "--base", "2"});
  auto pub = start("publish", secured("adcs"), domain, {"--topic", "WheelCommand", "--seconds", "6", "--base", "1"});
  const Outcome s = sub->wait();
  const Outcome r = rogue->wait();
  const Outcome p = pub->wait();
  EXPECT_EQ(r.status, kRefused) << r.describe();
  ASSERT_EQ(p.status, 0) << p.describe();
  ASSERT_EQ(s.status, 0) << s.describe();
  EXPECT_GT(s.from_base(1), 0) << s.describe();
  EXPECT_EQ(s.from_base(2), 0) << s.describe();
  EXPECT_EQ(s.matched_max(), 1) << s.describe();
}

// FaultCommand: the injectors (hil, fault-injector) may publish it, adcs and the others may not.
TEST_F(DdsSecurity, OnlyTheInjectorMayPublishFaultCommands) {
  const int domain = 184;
  auto sub = start("subscribe", secured("can-gateway"), domain, {"--topic", "FaultCommand", "--seconds", "8"});
  auto hil = start("publish", secured("hil"), domain, {"--topic", "FaultCommand", "--seconds", "6", "--base", "1"});
  auto injector = start("publish", secured("fault-injector"), domain, {"--topic", "FaultCommand", "--seconds", "6", "--base", "3"});
  auto adcs = start("publish", secured("adcs"), domain, {"--topic", "FaultCommand", "--seconds", "6", "--base", "2"});
  const Outcome s = sub->wait();
  const Outcome h = hil->wait();
  const Outcome i = injector->wait();
  const Outcome a = adcs->wait();
  ASSERT_EQ(h.status, 0) << h.describe();
  ASSERT_EQ(i.status, 0) << i.describe();
  EXPECT_EQ(a.status, kRefused) << a.describe();
  EXPECT_NE(a.err.find("DDS_RETCODE_NOT_ALLOWED_BY_SECURITY"), std::string::npos) << a.describe();
  ASSERT_EQ(s.status, 0) << s.describe();
  EXPECT_GT(s.from_base(1), 0) << s.describe();
  EXPECT_GT(s.from_base(3), 0) << s.describe();
  EXPECT_EQ(s.from_base(2), 0) << s.describe();
  EXPECT_EQ(s.matched_max(), 2) << s.describe();
  for (const char* node : {"sensors", "dynamics", "can-gateway"}) {
    const Outcome no = try_writer(secured(node), domain, "FaultCommand");
    EXPECT_EQ(no.status, kRefused) << node << "\n" << no.describe();
  }
}

// A permissions document that was altered after signing, one that is not signed, one signed by
// another CA and another node's (signed) grant all keep the participant out, with a message
// that says why; the untouched document lets it in.
TEST_F(DdsSecurity, TamperedOrUnsignedPermissionsAreRefused) {
  const int domain = 185;
  const std::string fragment = slurp(dir_ / "cyclonedds_sensors.xml");
  const std::string p7s = (dir_ / "permissions_sensors.p7s").string();
  auto variant = [&](const std::string& name, const std::string& permissions_uri_path) {
    const fs::path cfg = dir_ / ("cyclonedds_sensors_" + name + ".xml");
    spit(cfg, replace_all(fragment, "file:" + p7s, "file:" + permissions_uri_path));
    return kPlainConfig + ",file://" + cfg.string();
  };

  const Outcome good = start("participant", secured("sensors"), domain)->wait();
  ASSERT_EQ(good.status, 0) << "positive control\n" << good.describe();

  // Altered after signing: WheelCommand is no longer in the deny_rule.
  const std::string signed_text = slurp(p7s);
  const std::string altered = replace_all(signed_text, "<topic>WheelCommand</topic>", "<topic>WheelCommandX</topic>");
  ASSERT_NE(altered, signed_text);
  spit(dir_ / "permissions_sensors_altered.p7s", altered);
  const Outcome a = start("participant", variant("altered", (dir_ / "permissions_sensors_altered.p7s").string()), domain)->wait();
  EXPECT_EQ(a.status, kParticipantRefused) << a.describe();
  EXPECT_NE(a.err.find("validating local permissions"), std::string::npos) << a.describe();
  EXPECT_NE(a.err.find("signature failure"), std::string::npos) << a.describe();

  // Not signed at all: the bare XML.
  const Outcome u = start("participant", variant("unsigned", (dir_ / "permissions_sensors.xml").string()), domain)->wait();
  EXPECT_EQ(u.status, kParticipantRefused) << u.describe();
  EXPECT_NE(u.err.find("validating local permissions"), std::string::npos) << u.describe();
  EXPECT_NE(u.err.find("Failed to parse PKCS7 SMIME document"), std::string::npos) << u.describe();

  // Signed by the identity CA instead of the permissions CA.
  const fs::path other = dir_ / "permissions_sensors_otherca.p7s";
  const std::string sign = "openssl smime -sign -text -in '" + (dir_ / "permissions_sensors.xml").string() + "' -out '" +
                           other.string() + "' -signer '" + (dir_ / "identity_ca.pem").string() + "' -inkey '" +
                           (dir_ / "identity_ca_key.pem").string() + "' 2>/dev/null";
  ASSERT_EQ(std::system(sign.c_str()), 0);
  const Outcome o = start("participant", variant("otherca", other.string()), domain)->wait();
  EXPECT_EQ(o.status, kParticipantRefused) << o.describe();
  EXPECT_NE(o.err.find("validating local permissions"), std::string::npos) << o.describe();
  EXPECT_NE(o.err.find("certificate verify error"), std::string::npos) << o.describe();

  // A valid, signed grant for another subject (CN=adcs) with sensors' certificate.
  const Outcome s = start("participant", variant("adcsgrant", (dir_ / "permissions_adcs.p7s").string()), domain)->wait();
  EXPECT_EQ(s.status, kParticipantRefused) << s.describe();
  EXPECT_NE(s.err.find("Subject name is invalid"), std::string::npos) << s.describe();
}

}  // namespace
