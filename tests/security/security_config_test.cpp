// The `dds.security` block: YAML loading and rules, {id} expansion, the Fast
// DDS properties it becomes, and start-up errors that name the key and path.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fstream>

#include "swarmsight/runtime/container.hpp"
#include "swarmsight/runtime/participant.hpp"
#include "test_support.hpp"

namespace swarmsight {
namespace {

using runtime::DdsConfig;
using runtime::SecurityConfig;
using ::testing::Contains;
using ::testing::HasSubstr;
using ::testing::Pair;

/// Six non-empty files for drone `id` under dir (contents do not matter here).
SecurityConfig files_in(const std::string& dir, uint32_t id) {
  const std::string d = dir + "/drone_" + std::to_string(id);
  std::system(("mkdir -p " + d).c_str());
  for (const char* f : {"ca.pem", "gov.p7s"}) std::ofstream(dir + "/" + f) << "x";
  for (const char* f : {"cert.pem", "key.pem", "perm.p7s"}) std::ofstream(d + "/" + f) << "x";
  SecurityConfig s;
  s.enabled = true;
  s.identity_ca = dir + "/ca.pem";
  s.permissions_ca = dir + "/ca.pem";
  s.governance = dir + "/gov.p7s";
  s.identity_certificate = dir + "/drone_{id}/cert.pem";
  s.private_key = dir + "/drone_{id}/key.pem";
  s.permissions = dir + "/drone_{id}/perm.p7s";
  return s;
}

TEST(SecurityConfig, LoadsFromTheDdsSecurityMap) {
  const auto cfg = params::load<DdsConfig>(YAML::Load(R"(
    transport: udp
    security:
      enabled: true
      identity_ca: sec/ca.cert.pem
      identity_certificate: sec/drone_{id}/cert.pem
      private_key: sec/drone_{id}/key.pem
      permissions_ca: sec/ca.cert.pem
      governance: sec/governance.p7s
      permissions: sec/drone_{id}/permissions.p7s
  )"),
                                           "c.yaml: dds");
  EXPECT_TRUE(cfg.security.enabled);
  EXPECT_EQ(cfg.security.identity_certificate, "sec/drone_{id}/cert.pem");
  EXPECT_EQ(cfg.security.governance, "sec/governance.p7s");
  EXPECT_FALSE(params::load<DdsConfig>(YAML::Load("{transport: udp}"), "dds").security.enabled) << "off by default";
}

TEST(SecurityConfig, UnknownKeysWrongTypesAndMissingPathsAreErrorsNamingThem) {
  EXPECT_THAT([] { params::load<DdsConfig>(YAML::Load("security: {enabled: true, identity: x}"), "c.yaml: dds"); },
              ::testing::ThrowsMessage<params::ParamError>(
                  HasSubstr("c.yaml: dds.security: unknown parameter 'identity' (known: enabled, governance")));
  EXPECT_THAT([] { params::load<DdsConfig>(YAML::Load("security: {enabled: maybe}"), "dds"); },
              ::testing::ThrowsMessage<params::ParamError>(HasSubstr("'enabled' = maybe has the wrong type")));
  EXPECT_THAT([] { params::load<DdsConfig>(YAML::Load("security: [1, 2]"), "dds"); },
              ::testing::ThrowsMessage<params::ParamError>(HasSubstr("'security' must be a YAML map")));
  EXPECT_THAT([] { params::load<DdsConfig>(YAML::Load("security: {enabled: true, identity_ca: a.pem}"), "dds"); },
              ::testing::ThrowsMessage<params::ParamError>(HasSubstr(
                  "parameter 'identity_certificate' = \"\" violates rule: a file path (required when enabled: true)")));
}

TEST(SecurityConfig, AMissingFileIsAnErrorNamingTheKeyAndTheExpandedPath) {
  const std::string dir = testing::temp_dir("security_missing");
  SecurityConfig s = files_in(dir, 5);
  s.identity_certificate = dir + "/drone_{id}/nope.pem";
  EXPECT_THAT([&] { runtime::security_properties(s, 5); },
              ::testing::ThrowsMessage<params::ParamError>(
                  HasSubstr("dds.security: parameter 'identity_certificate' = " + dir +
                            "/drone_5/nope.pem violates rule: a readable file (No such file or directory)")));
  s = files_in(dir, 5);
  std::ofstream(dir + "/gov.p7s", std::ios::trunc).close();
  EXPECT_THAT([&] { runtime::security_properties(s, 5); },
              ::testing::ThrowsMessage<params::ParamError>(HasSubstr("'governance' = " + dir + "/gov.p7s")));
  // The participant is not created either (same error, before Fast DDS sees it).
  DdsConfig cfg;
  cfg.security = files_in(dir, 6);
  cfg.security.private_key = "/nonexistent/key.pem";
  EXPECT_THAT(
      [&] {
        runtime::create_participant(cfg, "t", {6, false, "tool"});
      },
      ::testing::ThrowsMessage<params::ParamError>(HasSubstr("'private_key' = /nonexistent/key.pem")));
}

TEST(SecurityConfig, BecomesTheBuiltinPluginPropertiesWithFileUrisAndTheDroneId) {
  const std::string dir = testing::temp_dir("security_props");
  const auto props = runtime::security_properties(files_in(dir, 3), 3);
  EXPECT_THAT(props, Contains(Pair("dds.sec.auth.plugin", "builtin.PKI-DH")));
  EXPECT_THAT(props, Contains(Pair("dds.sec.access.plugin", "builtin.Access-Permissions")));
  EXPECT_THAT(props, Contains(Pair("dds.sec.crypto.plugin", "builtin.AES-GCM-GMAC")));
  EXPECT_THAT(
      props, Contains(Pair("dds.sec.auth.builtin.PKI-DH.identity_certificate", "file://" + dir + "/drone_3/cert.pem")));
  EXPECT_THAT(props, Contains(Pair("dds.sec.access.builtin.Access-Permissions.permissions",
                                   "file://" + dir + "/drone_3/perm.p7s")));
  EXPECT_THAT(props,
              Contains(Pair("dds.sec.access.builtin.Access-Permissions.governance", "file://" + dir + "/gov.p7s")));
  EXPECT_EQ(props.size(), 9u);

  // In the participant QoS only when enabled.
  DdsConfig cfg;
  cfg.security = files_in(dir, 3);
  const auto q = runtime::participant_qos(cfg, "drone_3", {3, true, "drone"});
  size_t sec = 0;
  for (const auto& p : q.properties().properties()) sec += p.name().rfind("dds.sec.", 0) == 0;
  EXPECT_EQ(sec, 9u);
  cfg.security.enabled = false;
  sec = 0;
  const auto plain = runtime::participant_qos(cfg, "drone_3", {3, true, "drone"});
  for (const auto& p : plain.properties().properties()) sec += p.name().rfind("dds.sec.", 0) == 0;
  EXPECT_EQ(sec, 0u);
}

TEST(SecurityConfig, GeneratedDocsListTheNestedKeys) {
  const std::string t = params::markdown_table<DdsConfig>();
  EXPECT_THAT(t, HasSubstr("| `security.enabled` | bool |"));
  EXPECT_THAT(t, HasSubstr("| `security.permissions` | string |"));
}

TEST(SecurityConfig, TheExampleConfigsLoad) {
  const std::string dir = testing::source_dir() + "/config/containers/";
  const auto c = runtime::ContainerConfig::from_file(dir + "secure_heartbeat.yaml", 2);
  EXPECT_TRUE(c.dds.security.enabled);
  EXPECT_EQ(c.dds.security.permissions, "out/security/drone_{id}/permissions.p7s");
  const auto r = params::load<runtime::DdsConfig>(YAML::LoadFile(dir + "secure_recorder.yaml")["dds"], "rec");
  EXPECT_EQ(r.security.identity_certificate, "out/security/recorder/cert.pem");
}

}  // namespace
}  // namespace swarmsight
