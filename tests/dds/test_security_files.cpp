// The secure profile's pre-flight checks (security.hpp) on PKIs made by make_pki.sh: each
// broken file is named with the reason, before Fast DDS sees it.
#include "rimp/dds/node.hpp"
#include "rimp/dds/security.hpp"

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

namespace rd = rimp::dds;

namespace {

std::string makePki(const std::string& name) {
  const std::string dir = ::testing::TempDir() + "/rimp-pki-unit-" + name;
  std::filesystem::remove_all(dir);
  const std::string cmd = "/bin/bash " RIMP_SOURCE_DIR "/deploy/security/make_pki.sh " + dir + " >/dev/null";
  EXPECT_EQ(std::system(cmd.c_str()), 0) << cmd;
  return dir;
}

// The message of the check's refusal ("" when it passes).
std::string refusal(const rd::SecurityFiles& files) {
  try {
    rd::checkSecurityFiles(files);
    return "";
  } catch (const rd::DdsError& e) {
    return e.what();
  }
}

}  // namespace

TEST(SecurityFiles, EveryIdentityOfAFreshPkiPasses) {
  const std::string pki = makePki("fresh");
  for (const char* id : {"sim", "reactive", "symbolic", "informative", "record", "observer"}) {
    EXPECT_EQ(refusal(rd::securityFiles(pki, id)), "") << id;
  }
}

TEST(SecurityFiles, EachBrokenFileIsNamedWithTheReason) {
  const std::string pki = makePki("broken");
  const std::string other = makePki("other");
  const auto sim = rd::securityFiles(pki, "sim");
  namespace fs = std::filesystem;
  const auto check = [&](const std::string& file, const std::string& reason) {
    const std::string what = refusal(sim);
    EXPECT_NE(what.find(file), std::string::npos) << what;
    EXPECT_NE(what.find(reason), std::string::npos) << what;
  };
  {  // another identity's key
    fs::copy_file(sim.private_key, pki + "/key.bak");
    fs::copy_file(pki + "/reactive/key.pem", sim.private_key, fs::copy_options::overwrite_existing);
    check(sim.private_key, "not the key of");
    fs::rename(pki + "/key.bak", sim.private_key);
  }
  {  // a certificate of another CA
    fs::copy_file(sim.certificate, pki + "/cert.bak");
    fs::copy_file(other + "/sim/cert.pem", sim.certificate, fs::copy_options::overwrite_existing);
    check(sim.certificate, "not signed by the CA");
    fs::rename(pki + "/cert.bak", sim.certificate);
  }
  {  // another identity's (valid, signed) permissions
    fs::copy_file(sim.permissions, pki + "/perm.bak");
    fs::copy_file(pki + "/reactive/permissions.smime", sim.permissions, fs::copy_options::overwrite_existing);
    check(sim.permissions, "grants nothing to CN=rimp-sim,O=rimp");
    fs::rename(pki + "/perm.bak", sim.permissions);
  }
  {  // governance changed after signing
    fs::copy_file(sim.governance, pki + "/gov.bak");
    std::ifstream in(sim.governance);
    std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    in.close();
    text.replace(text.find("<allow_unauthenticated_participants>false"), 41, "<allow_unauthenticated_participants>true ");
    std::ofstream(sim.governance) << text;
    check(sim.governance, "signature does not verify");
    fs::rename(pki + "/gov.bak", sim.governance);
  }
  {  // a missing file says how to make one
    fs::rename(sim.ca, pki + "/ca.bak");
    check(sim.ca, "make_pki.sh");
    fs::rename(pki + "/ca.bak", sim.ca);
  }
  EXPECT_EQ(refusal(sim), "");  // all restored
}

TEST(SecurityFiles, IdentityFollowsTheNodeNameUnlessGiven) {
  EXPECT_EQ(rd::securityIdentityFor("rimp-sim", ""), "sim");
  EXPECT_EQ(rd::securityIdentityFor("rimp-reactive", ""), "reactive");
  EXPECT_EQ(rd::securityIdentityFor("rimp-record", ""), "record");
  EXPECT_EQ(rd::securityIdentityFor("rimp-echo", ""), "observer");
  EXPECT_EQ(rd::securityIdentityFor("rimp-pub", ""), "observer");
  EXPECT_EQ(rd::securityIdentityFor("test-node", ""), "");
  EXPECT_EQ(rd::securityIdentityFor("test-node", "sim"), "sim");
}

TEST(SecurityFiles, TheSecureProfileWithoutAPkiFolderIsAClearError) {
  setenv("RIMP_DDS_PROFILE", "secure", 1);
  unsetenv("RIMP_SECURITY_DIR");
  try {
    rd::DdsSettings::fromEnvironment();
    ADD_FAILURE() << "secure without RIMP_SECURITY_DIR accepted";
  } catch (const rd::DdsError& e) {
    EXPECT_NE(std::string(e.what()).find("RIMP_SECURITY_DIR"), std::string::npos) << e.what();
  }
  setenv("RIMP_SECURITY_DIR", "/tmp/x", 1);
  EXPECT_TRUE(rd::DdsSettings::fromEnvironment().secure);
  EXPECT_EQ(rd::DdsSettings::fromEnvironment().transportProfile(), "loopback");
  setenv("RIMP_DDS_PROFILE", "lan", 1);
  setenv("RIMP_DDS_SECURITY", "yes", 1);
  EXPECT_THROW(rd::DdsSettings::fromEnvironment(), rd::DdsError);
  setenv("RIMP_DDS_SECURITY", "1", 1);
  EXPECT_TRUE(rd::DdsSettings::fromEnvironment().secure);
  EXPECT_EQ(rd::DdsSettings::fromEnvironment().transportProfile(), "lan");
  unsetenv("RIMP_DDS_SECURITY");
  unsetenv("RIMP_SECURITY_DIR");
  unsetenv("RIMP_DDS_PROFILE");
}
