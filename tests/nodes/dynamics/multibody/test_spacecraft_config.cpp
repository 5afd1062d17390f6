// Spacecraft schema beyond the rigid body: centre-of-mass offset, thrusters and the appendage
// tree. The shipped files load with the papers' numbers, and every malformed input gives one
// ConfigError line naming the file, the line and the key.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <numbers>
#include <regex>
#include <string>

#include "nodes/common/spacecraft.hpp"
#include "nodes/common/yaml_reader.hpp"
#include "tests/support/temp_dir.hpp"

using hil::config::ConfigError;
using hil::config::load_spacecraft;
using hil::config::SpacecraftModel;
using hil::config::ThrusterSpec;
using hil::test::TempDir;

namespace {

const char* kBase = R"(name: t
body:
  mass_kg: 100
  com_B_m: [0.01, 0, 0]
  inertia_kg_m2: [10, 11, 12]
wheels:
  - {name: rw_x, axis_B: [1, 0, 0], inertia_kg_m2: 0.01, max_torque_Nm: 0.1, max_speed_rad_s: 600}
thrusters:
  - {name: j1, position_B_m: [0, 1, 0], direction_B: [0, 0, -2], thrust_N: 1, min_on_time_s: 0.01, isp_s: 70}
  - {name: j2, torque_direction_B: [0, 0, 2], arm_m: 1.0, thrust_N: 0.5}
appendages:
  - name: boom
    parent: body
    mount_m: [1, 0, 0]
    mount_dcm_PM: [[0, 0, 1], [1, 0, 0], [0, 1, 0]]
    joints:
      - {name: j_a, axis: y, min_rad: -1, max_rad: 1, max_torque_Nm: 0.5}
      - {name: j_b, axis: [0, 0, 2]}
    mass_kg: 5
    com_m: [0, 0, 0.2]
    inertia_kg_m2: [0.1, 0.1, 0.05]
  - name: tip
    parent: boom
    mount_m: [0, 0, 0.5]
    joints: [{name: j_c, axis: -x}]
    mass_kg: 1
    com_m: [0, 0, 0.1]
    inertia_kg_m2: [0.01, 0.01, 0.005]
)";

// kBase with the n-th (0-based) occurrence of `from` replaced; returns the text and the
// 1-based line of the replacement.
struct Edited {
  std::string text;
  int line = 0;
};
Edited edit(const std::string& from, const std::string& to, int nth = 0) {
  std::string s = kBase;
  std::size_t at = s.find(from);
  for (int k = 0; k < nth && at != std::string::npos; ++k) at = s.find(from, at + 1);
  EXPECT_NE(at, std::string::npos) << from;
  if (at == std::string::npos) return {s, 0};
  s.replace(at, from.size(), to);
  const int line =
      1 + static_cast<int>(std::count(s.begin(), s.begin() + static_cast<long>(at), '\n'));
  return {s, line};
}

// Loads `text`; returns the error message (fails the test if it loads).
std::string error_of(const std::string& text) {
  TempDir dir;
  const auto file = dir.write("sc.yaml", text);
  try {
    (void)load_spacecraft(file);
  } catch (const ConfigError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find(file.string()), std::string::npos) << "names no file: " << msg;
    EXPECT_EQ(msg.find('\n'), std::string::npos) << "not one line: " << msg;
    return msg;
  }
  ADD_FAILURE() << "loaded without error";
  return {};
}

int line_in(const std::string& msg) {
  std::smatch m;
  static const std::regex kLine(R"(sc\.yaml:(\d+):)");
  return std::regex_search(msg, m, kLine) ? std::stoi(m[1].str()) : -1;
}

}  // namespace

TEST(SpacecraftConfig, ValidFileLoads) {
  TempDir dir;
  const SpacecraftModel sc = load_spacecraft(dir.write("sc.yaml", kBase));
  EXPECT_DOUBLE_EQ(sc.com_B_m.x(), 0.01);
  ASSERT_EQ(sc.thrusters.size(), 2u);
  EXPECT_EQ(sc.thrusters[0].kind, ThrusterSpec::Kind::kForce);
  EXPECT_DOUBLE_EQ(sc.thrusters[0].direction_B.z(), -1.0);  // normalised
  EXPECT_DOUBLE_EQ(sc.thrusters[0].min_on_time_s, 0.01);
  EXPECT_DOUBLE_EQ(sc.thrusters[0].isp_s, 70.0);
  EXPECT_EQ(sc.thrusters[1].kind, ThrusterSpec::Kind::kCouple);
  EXPECT_DOUBLE_EQ(sc.thrusters[1].torque_direction_B.z(), 1.0);
  EXPECT_DOUBLE_EQ(sc.thrusters[1].min_on_time_s, 0.0);  // optional
  EXPECT_DOUBLE_EQ(sc.thrusters[1].isp_s, 0.0);          // not given
  EXPECT_EQ(sc.thruster_index("j2"), 1);
  // j1: r x F about the origin = (0, 1, 0) x (0, 0, -1) = (-1, 0, 0); about com_B_m the
  // arm changes: (r - c) x F = (-0.01, 1, 0) x (0, 0, -1) = (-1, -0.01, 0).
  EXPECT_TRUE(
      sc.thrusters[0].torque_B_Nm(Eigen::Vector3d::Zero()).isApprox(Eigen::Vector3d(-1, 0, 0)));
  EXPECT_TRUE(sc.thrusters[0].torque_B_Nm(sc.com_B_m).isApprox(Eigen::Vector3d(-1, -0.01, 0)));
  EXPECT_TRUE(sc.thrusters[1].torque_B_Nm(sc.com_B_m).isApprox(Eigen::Vector3d(0, 0, 0.5)));
  EXPECT_TRUE(sc.thrusters[1].force_B_N().isZero());
  EXPECT_EQ(sc.thrusters[1].nozzle_count(), 2);

  ASSERT_EQ(sc.appendages.size(), 2u);
  EXPECT_EQ(sc.appendages[0].parent_index, -1);
  EXPECT_EQ(sc.appendages[1].parent_index, 0);
  EXPECT_EQ(sc.appendages[1].first_joint, 2u);
  EXPECT_EQ(sc.joint_count(), 3u);
  EXPECT_EQ(sc.joint_index("j_c"), 2);
  EXPECT_EQ(sc.joint_index("nope"), -1);
  EXPECT_EQ(sc.appendage_index("tip"), 1);
  EXPECT_DOUBLE_EQ(sc.total_mass_kg(), 106.0);
  const auto& ja = sc.appendages[0].joints[0];
  EXPECT_TRUE(ja.axis.isApprox(Eigen::Vector3d::UnitY()));
  EXPECT_DOUBLE_EQ(ja.min_rad, -1.0);
  EXPECT_DOUBLE_EQ(ja.max_torque_Nm, 0.5);
  const auto& jb = sc.appendages[0].joints[1];
  EXPECT_TRUE(jb.axis.isApprox(Eigen::Vector3d::UnitZ()));  // normalised
  EXPECT_TRUE(std::isinf(jb.min_rad) && jb.min_rad < 0);    // no limit given
  EXPECT_TRUE(std::isinf(jb.max_torque_Nm));
  EXPECT_TRUE(sc.appendages[1].joints[0].axis.isApprox(-Eigen::Vector3d::UnitX()));
  EXPECT_TRUE(sc.appendages[1].mount_dcm_PM.isIdentity());
  Eigen::Matrix3d dcm;
  dcm << 0, 0, 1, 1, 0, 0, 0, 1, 0;
  EXPECT_TRUE(sc.appendages[0].mount_dcm_PM.isApprox(dcm));
}

// Each case: the edit, the expected words, the key path the message must name. The line must
// be the line of the edited text.
TEST(SpacecraftConfig, ErrorsNameFileLineAndKey) {
  struct Case {
    Edited e;
    const char* expect;
    const char* key;
  };
  const Case cases[] = {
      {edit("parent: boom", "parent: nosuch"), "unknown parent 'nosuch' (known: body, boom, tip)",
       "appendages[1].parent"},
      {edit("parent: body", "parent: tip"), "cycle in the appendage tree: boom -> tip -> boom",
       "appendages[0].parent"},
      {edit("parent: boom", "parent: tip"), "cycle in the appendage tree: tip -> tip",
       "appendages[1].parent"},
      {edit("axis: y", "axis: w"), "unknown axis 'w'", "appendages[0].joints[0].axis"},
      {edit("axis: y", "axis: {a: 1}"), "unknown axis", "appendages[0].joints[0].axis"},
      {edit("axis: [0, 0, 2]", "axis: [0, 0, 0]"), "joint axis must be non-zero",
       "appendages[0].joints[1].axis"},
      {edit("inertia_kg_m2: [0.1, 0.1, 0.05]", "inertia_kg_m2: [0.1, -0.1, 0.05]"),
       "positive definite", "appendages[0].inertia_kg_m2"},
      {edit("inertia_kg_m2: [0.01, 0.01, 0.005]", "inertia_kg_m2: [0.01, 0.01, 0.05]"),
       "triangle inequality", "appendages[1].inertia_kg_m2"},
      {edit("inertia_kg_m2: [0.1, 0.1, 0.05]",
            "inertia_kg_m2: [[0.1, 0.01, 0], [0, 0.1, 0], [0, 0, 0.05]]"),
       "symmetric", "appendages[0].inertia_kg_m2"},
      {edit("mass_kg: 5", "mass_kg: 0"), "must be > 0", "appendages[0].mass_kg"},
      {edit("min_rad: -1, max_rad: 1", "min_rad: 1, max_rad: -1"), "min_rad must be < max_rad",
       "appendages[0].joints[0]"},
      {edit("max_torque_Nm: 0.5", "max_torque_Nm: 0"), "must be > 0",
       "appendages[0].joints[0].max_torque_Nm"},
      {edit("mount_dcm_PM: [[0, 0, 1], [1, 0, 0], [0, 1, 0]]",
            "mount_dcm_PM: [[0, 0, 1], [0, 1, 0], [1, 0, 0]]"),
       "proper rotation", "appendages[0].mount_dcm_PM"},
      {edit("mount_dcm_PM: [[0, 0, 1], [1, 0, 0], [0, 1, 0]]",
            "mount_dcm_PM: [[0, 0, 1], [1, 0.1, 0], [0, 1, 0]]"),
       "proper rotation", "appendages[0].mount_dcm_PM"},
      {edit("mount_dcm_PM: [[0, 0, 1], [1, 0, 0], [0, 1, 0]]", "mount_dcm_PM: [1, 1, 1]"),
       "expected three rows of three numbers", "appendages[0].mount_dcm_PM"},
      {edit("name: j_c", "name: j_a"), "duplicate joint name 'j_a'",
       "appendages[1].joints[0].name"},
      {edit("name: tip", "name: boom"), "duplicate appendage name 'boom'", "appendages[1].name"},
      {edit("name: tip", "name: body"), "names the central body", "appendages[1].name"},
      {edit("joints: [{name: j_c, axis: -x}]", "joints: []"), "at least one joint",
       "appendages[1].joints"},
      {edit("axis: [0, 0, 2]", "axis: [0, -3, 0]"), "parallel to the previous joint's axis",
       "appendages[0].joints[1].axis"},
      {edit("joints: [{name: j_c, axis: -x}]",
            "joints: [{name: q0, axis: x}, {name: q1, axis: y}, {name: q2, axis: z}, {name: q3, "
            "axis: x}]"),
       "at most 3 joints per appendage", "appendages[1].joints"},
      {edit("mass_kg: 1\n", "mass: 1\n"), "unknown key", "appendages[1].mass"},
      {edit("mount_m: [0, 0, 0.5]", "mount_m: [0, 0.5]"), "expected a sequence of 3 numbers",
       "appendages[1].mount_m"},
      {edit("com_B_m: [0.01, 0, 0]", "com_B_m: 0.01"), "expected a sequence of 3 numbers",
       "body.com_B_m"},
      {edit("direction_B: [0, 0, -2]", "direction_B: [0, 0, -2], arm_m: 1"), "gives both forms",
       "thrusters[0]"},
      {edit("torque_direction_B: [0, 0, 2], arm_m: 1.0, ", ""), "gives neither form",
       "thrusters[1]"},
      {edit("position_B_m: [0, 1, 0], ", ""), "missing required key 'thrusters[0].position_B_m'",
       ""},
      {edit("direction_B: [0, 0, -2]", "direction_B: [0, 0, 0]"),
       "thrust direction must be non-zero", "thrusters[0].direction_B"},
      {edit("torque_direction_B: [0, 0, 2]", "torque_direction_B: [0, 0, 0]"),
       "torque direction must be non-zero", "thrusters[1].torque_direction_B"},
      {edit("thrust_N: 1", "thrust_N: 0"), "must be > 0", "thrusters[0].thrust_N"},
      {edit("min_on_time_s: 0.01", "min_on_time_s: -0.01"), "must be >= 0",
       "thrusters[0].min_on_time_s"},
      {edit("isp_s: 70", "isp_s: 0"), "must be > 0", "thrusters[0].isp_s"},
      {edit("arm_m: 1.0", "arm_m: -1"), "must be > 0", "thrusters[1].arm_m"},
      {edit("name: j2", "name: j1"), "duplicate thruster name 'j1'", "thrusters[1].name"},
      {edit("thrust_N: 0.5}", "thrust_N: 0.5, nozzle: 2}"), "unknown key", "thrusters[1].nozzle"},
  };
  for (const auto& c : cases) {
    const std::string msg = error_of(c.e.text);
    EXPECT_NE(msg.find(c.expect), std::string::npos) << msg;
    if (*c.key) {
      EXPECT_NE(msg.find(std::string("key '") + c.key + "'"), std::string::npos) << msg;
    }
    EXPECT_EQ(line_in(msg), c.e.line) << msg;
  }
}

TEST(SpacecraftConfig, CapacityLimits) {
  {
    std::string joints;
    // Enough appendages of 3 joints each to pass kMaxJoints (3 joints in kBase already).
    std::string more;
    for (std::size_t i = 0; 3 + 3 * i <= hil::config::kMaxJoints; ++i) {
      more += "  - {name: x" + std::to_string(i) +
              ", parent: body, mount_m: [0, 0, 0], "
              "mass_kg: 1, com_m: [0, 0, 0], inertia_kg_m2: [1, 1, 1], joints: [";
      for (int k = 0; k < 3; ++k) {
        more += "{name: q" + std::to_string(3 * i + static_cast<std::size_t>(k)) +
                ", axis: " + "xyz"[k] + "}, ";
      }
      more += "]}\n";
    }
    const std::string msg = error_of(std::string(kBase) + more);
    EXPECT_NE(msg.find("at most " + std::to_string(hil::config::kMaxJoints) + " joints"),
              std::string::npos)
        << msg;
  }
  {
    std::string thrusters = "thrusters:\n";
    for (std::size_t i = 0; i <= hil::config::kMaxThrusters; ++i) {
      thrusters += "  - {name: t" + std::to_string(i) +
                   ", torque_direction_B: [1, 0, 0], "
                   "arm_m: 1, thrust_N: 1}\n";
    }
    std::string text = kBase;
    const auto from = text.find("thrusters:");
    const auto to = text.find("appendages:");
    text.replace(from, to - from, thrusters);
    const std::string msg = error_of(text);
    EXPECT_NE(msg.find("at most " + std::to_string(hil::config::kMaxThrusters) + " thrusters"),
              std::string::npos)
        << msg;
    EXPECT_NE(msg.find("key 'thrusters'"), std::string::npos) << msg;
  }
}

// An appendage may name a parent defined later in the file.
TEST(SpacecraftConfig, ParentMayComeLater) {
  std::string text = kBase;
  const auto boom = text.find("  - name: boom");
  const auto tip = text.find("  - name: tip");
  const std::string boom_block = text.substr(boom, tip - boom);
  const std::string tip_block = text.substr(tip);
  text = text.substr(0, boom) + tip_block + boom_block;
  TempDir dir;
  const SpacecraftModel sc = load_spacecraft(dir.write("sc.yaml", text));
  ASSERT_EQ(sc.appendages.size(), 2u);
  EXPECT_EQ(sc.appendages[0].name, "tip");
  EXPECT_EQ(sc.appendages[0].parent_index, 1);
  EXPECT_EQ(sc.appendages[0].first_joint, 0u);  // numbering follows the file
  EXPECT_EQ(sc.joint_index("j_a"), 1);
}

TEST(SpacecraftConfig, ShippedFilesLoad) {
  for (const auto& entry :
       std::filesystem::directory_iterator(hil::test::source_path("config/spacecraft"))) {
    if (entry.path().extension() != ".yaml") continue;
    SCOPED_TRACE(entry.path().string());
    EXPECT_NO_THROW((void)load_spacecraft(entry.path()));
  }
}

// Seed 000 section 3, exactly; the gimbal frames as the paper defines them.
TEST(SpacecraftConfig, GouLiThreeBodyHasThePapersNumbers) {
  const SpacecraftModel sc =
      load_spacecraft(hil::test::source_path("config/spacecraft/gou_li_three_body.yaml"));
  EXPECT_EQ(sc.mass_kg, 597.0);
  EXPECT_EQ(sc.com_B_m, Eigen::Vector3d(-0.0886, -0.0004, -0.0030));
  Eigen::Matrix3d Ic;
  Ic << 150.4, 7.3, 5.7, 7.3, 154.1, 3.7, 5.7, 3.7, 159.1;
  EXPECT_EQ(sc.inertia_B_kg_m2, Ic);
  ASSERT_EQ(sc.appendages.size(), 2u);
  const auto& ax = sc.appendages[static_cast<std::size_t>(sc.appendage_index("antenna_x"))];
  const auto& az = sc.appendages[static_cast<std::size_t>(sc.appendage_index("antenna_z"))];
  EXPECT_EQ(ax.mount_m, Eigen::Vector3d(0.8004, 0.0023, -0.9460));
  EXPECT_EQ(az.mount_m, Eigen::Vector3d(0.8004, 0.0023, 0.9340));
  for (const auto* a : {&ax, &az}) {
    EXPECT_EQ(a->parent_index, -1);
    EXPECT_EQ(a->mass_kg, 17.5);
    EXPECT_EQ(a->com_m, Eigen::Vector3d(0.0117, 0.0031, 0.140));
    EXPECT_EQ(a->inertia_kg_m2, Eigen::Vector3d(1.4, 1.4, 0.7).asDiagonal().toDenseMatrix());
    ASSERT_EQ(a->joints.size(), 2u);
  }
  // epsilon_ax^0: z along OX, x along OY.
  EXPECT_EQ(ax.mount_dcm_PM * Eigen::Vector3d::UnitZ(), Eigen::Vector3d::UnitX());
  EXPECT_EQ(ax.mount_dcm_PM * Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitY());
  EXPECT_TRUE(az.mount_dcm_PM.isIdentity());
  // 2(beta_x) then 1(alpha_x); 1(alpha_z) then 2(beta_z).
  EXPECT_EQ(ax.joints[0].name, "beta_x");
  EXPECT_EQ(ax.joints[0].axis, Eigen::Vector3d::UnitY());
  EXPECT_EQ(ax.joints[1].name, "alpha_x");
  EXPECT_EQ(ax.joints[1].axis, Eigen::Vector3d::UnitX());
  EXPECT_EQ(az.joints[0].name, "alpha_z");
  EXPECT_EQ(az.joints[0].axis, Eigen::Vector3d::UnitX());
  EXPECT_EQ(az.joints[1].name, "beta_z");
  EXPECT_EQ(az.joints[1].axis, Eigen::Vector3d::UnitY());
  EXPECT_EQ(sc.wheels.size(), 3u);
  EXPECT_GE(sc.wheel_index("rw_z"), 0);
}

// Seed 001 section 3: the single jet on +y gives a torque along -x (about the centre of mass).
TEST(SpacecraftConfig, ZhangHaoJetTorqueIsAlongMinusX) {
  const SpacecraftModel sc =
      load_spacecraft(hil::test::source_path("config/spacecraft/zhang_hao_two_wheel_one_jet.yaml"));
  ASSERT_EQ(sc.wheels.size(), 2u);
  EXPECT_EQ(sc.wheels[0].axis_B, Eigen::Vector3d::UnitX());
  EXPECT_EQ(sc.wheels[1].axis_B, Eigen::Vector3d::UnitY());
  ASSERT_EQ(sc.thrusters.size(), 1u);
  const auto& jet = sc.thrusters[0];
  EXPECT_GT(jet.position_B_m.y(), 0.0);
  EXPECT_EQ(jet.position_B_m.x(), 0.0);
  EXPECT_EQ(jet.position_B_m.z(), 0.0);
  const Eigen::Vector3d tau = jet.torque_B_Nm(sc.com_B_m);
  EXPECT_LT(tau.x(), 0.0);
  EXPECT_NEAR(tau.normalized().dot(-Eigen::Vector3d::UnitX()), 1.0, 1e-15);
  // The plausibility argument of the file: 1 deg/s about z plus 1 N m s in the x-y wheels is
  // about the 1.33 N m s the paper removes.
  const double Hz = (sc.inertia_B_kg_m2 * Eigen::Vector3d(0, 0, std::numbers::pi / 180)).norm();
  EXPECT_NEAR(std::hypot(Hz, 1.0), 1.33, 0.01);
}

// The six-jet baseline: pure torques along +-x, +-y, +-z, equal to the single jet's torque.
TEST(SpacecraftConfig, ZhangHaoSixJetsArePureTorques) {
  const SpacecraftModel one =
      load_spacecraft(hil::test::source_path("config/spacecraft/zhang_hao_two_wheel_one_jet.yaml"));
  const SpacecraftModel six =
      load_spacecraft(hil::test::source_path("config/spacecraft/zhang_hao_six_jet.yaml"));
  EXPECT_EQ(six.inertia_B_kg_m2, one.inertia_B_kg_m2);
  EXPECT_EQ(six.mass_kg, one.mass_kg);
  ASSERT_EQ(six.thrusters.size(), 6u);
  const double tau_one = one.thrusters[0].torque_B_Nm(one.com_B_m).norm();
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (const auto& t : six.thrusters) {
    EXPECT_EQ(t.kind, ThrusterSpec::Kind::kCouple);
    EXPECT_TRUE(t.force_B_N().isZero());
    const Eigen::Vector3d tau = t.torque_B_Nm(Eigen::Vector3d(0.3, -0.2, 0.1));  // any point
    EXPECT_NEAR(tau.norm(), tau_one, 1e-12);
    EXPECT_NEAR(tau.cwiseAbs().maxCoeff(), tau.norm(), 1e-15);  // along one body axis
    sum += tau;
  }
  EXPECT_LT(sum.norm(), 1e-15);  // +x, -x, +y, -y, +z, -z
}
