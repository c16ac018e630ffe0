// The security issue's must-shows, end to end (docs/security.md): a secured run
// attacked through the project's own tools and an attacker's participant
// (tests/security/intruder.cc), the same attacks on an open run, hostile
// scenario values, and controllers that die under the plant.
#include "run_helpers.h"

#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <sstream>
#include <thread>

namespace {

using namespace hilnet_it;
namespace fs = std::filesystem;

const std::string kSecurityScripts = std::string(HILNET_SOURCE_DIR) + "/deploy/security/";

// Domains of their own (1-200 are the runs' own picks, 230 the highest).
// What these tests ask is whether an attack changes the loop. The attacked
// runs are lockstep over secured DDS: the plant waits for each answer, so the
// trajectory does not depend on timing, and this VM's host stalls (up to
// 100 ms, docs/performance.md) cannot move it. "Changes nothing" is then
// exact: samples.csv equals, byte for byte, the same scenario run in process.
// (A real-time attacked run went to a pole face in CI when the host took the
// controller's CPU for longer than the unstable bearing tolerates.)
const std::string kLockstep = " --set mode=lockstep";

// The samples of `scenario` with `sets`, run in process: what an attacked
// lockstep run must reproduce.
std::string inprocess_samples(const std::string& scenario, const std::string& dir, const std::string& sets) {
  const Result r = run(kBin + "/hilnet run " + kScenarios + scenario + " --out " + dir + " --set mode=inprocess " + sets);
  EXPECT_EQ(r.exit_code, 0) << r.output;
  return file_text(dir + "/samples.csv");
}

// The intruder is a Fast DDS participant: the runs it attacks with an
// identity are on Fast DDS too (a secured run defaults to Cyclone DDS, whose
// handshake Fast DDS 2.9 fails, which would refuse it for another reason).
const std::string kOnTheIntrudersVendor = " --set transport=fastdds";

int test_domain() { return 201 + static_cast<int>(::getpid() % 10); }

nlohmann::json intruder(int domain, const std::string& attack, const std::string& files, const std::string& out) {
  const Result r = run(kBin + "/hilnet_intruder --domain " + std::to_string(domain) + " --attack " + attack +
                       " --wait-match 2.5 --duration 0.6 --out " + out + " " + files);
  EXPECT_EQ(r.exit_code, 0) << r.output;
  std::ifstream in(out);
  return in ? nlohmann::json::parse(in) : nlohmann::json::object();
}

// An identity's files as the intruder names them; permissions and governance
// from `perm_dir` (the run's own, or ones the attacker signed).
std::string identity_files(const std::string& dir, const std::string& name, const std::string& perm_dir) {
  return "--identity-ca " + dir + "/ca.cert.pem --cert " + dir + "/" + name + ".cert.pem --key " + dir + "/" + name +
         ".key.pem --permissions-ca " + perm_dir + "/ca.cert.pem --governance " + perm_dir +
         "/governance.p7s --permissions " + perm_dir + "/" + name + ".permissions.p7s";
}

nlohmann::json json_file(const std::string& path) {
  std::ifstream in(path);
  return in ? nlohmann::json::parse(in) : nlohmann::json::object();
}

// The run's CA issues a read-only identity (the monitor role): authenticated,
// may read every topic, may write none. Through hilnet control and the
// intruder it tries every write an attacker would.
TEST(Security, AnAuthenticatedIdentityWithoutWriteRightsChangesNothing) {
  const std::string dir = run_dir("secured");
  const int domain = test_domain();
  // Long enough in lockstep (about 1 s of wall time per emulated second
  // here under attack) that every attack below (about 6 s) finds the plant running.
  const std::string length = " --set duration_s=11";
  BackgroundRun bg("bearing_step.yaml", dir, "--set security=on" + kOnTheIntrudersVendor + " --set dds.domain_id=" + std::to_string(domain) + length + kLockstep);
  ASSERT_TRUE(bg.wait_started(1.0));
  const std::string sec = dir + "/security";
  ASSERT_EQ(run("bash " + kSecurityScripts + "make_identity.sh " + sec + " watcher monitor --instance bearing").exit_code, 0);
  const std::string as_watcher =
      " --domain " + std::to_string(domain) + " --security-dir " + sec + " --identity watcher" + " --transport fastdds";
  for (const std::string request : {"set bearing leadlag_3_12 gain=-25", "exit bearing leadlag_3_12", "standby bearing leadlag_3_12"}) {
    const Result r = run(kBin + "/hilnet control " + request + as_watcher);
    EXPECT_EQ(r.exit_code, 1) << r.output;
    EXPECT_NE(r.output.find("identity 'watcher' may not publish hilnet/bearing/control_request"), std::string::npos) << r.output;
  }
  const std::string files = identity_files(sec, "watcher", sec);
  for (const std::string attack : {"status", "measurement", "descriptor", "command"}) {
    const auto r = intruder(domain, attack, files, dir + "/intruder_" + attack + ".json");
    EXPECT_EQ(r["participant"], "created") << r.dump();  // authenticated: it joins
    EXPECT_EQ(r["writer"], "refused") << r.dump();       // but may not write
  }
  EXPECT_FALSE(fs::exists(dir + "/summary.json")) << "the run ended before the attacks did: they prove nothing";
  const auto s = bg.finish();
  EXPECT_TRUE(file_text(dir + "/samples.csv") == inprocess_samples("bearing_step.yaml", dir + "_reference", length))
      << "the attacked run's samples differ from the unattacked one's";
  EXPECT_FALSE(s["contact"].get<bool>());
  EXPECT_EQ(s["watchdog_trips"], 0);
  EXPECT_EQ(s["applied_commands_by_controller"].size(), 1u) << s["applied_commands_by_controller"].dump();
  EXPECT_TRUE(s["takeovers"].empty()) << s["takeovers"].dump();
  const auto c = json_file(dir + "/controller_stats.json");
  EXPECT_EQ(c["final_role"], "active");
  EXPECT_TRUE(c["requests"].empty()) << c["requests"].dump();
  EXPECT_EQ(c["plant_finished"], true);
}

// With permissions it signed itself (a CA of its own as the permissions CA,
// granting every topic) the intruder's own participant lets it write; the
// run's participants check the permissions against the run's CA and match
// none of its writers. A participant without security is not let in at all.
TEST(Security, TamperedPermissionsAndUnauthenticatedParticipantsCannotJoin) {
  const std::string dir = run_dir("tampered");
  const int domain = test_domain() + 10;
  // Long enough in lockstep for the attacks (about 17 s: three wait 2.5 s
  // each for a match in vain).
  const std::string length = " --set duration_s=24";
  BackgroundRun bg("bearing_step.yaml", dir, "--set security=on" + kOnTheIntrudersVendor + " --set dds.domain_id=" + std::to_string(domain) + length + kLockstep);
  ASSERT_TRUE(bg.wait_started(1.0));
  const std::string sec = dir + "/security", fake = dir + "/fake_ca";
  ASSERT_EQ(run("bash " + kSecurityScripts + "make_identity.sh " + sec + " watcher monitor --instance bearing").exit_code, 0);
  ASSERT_EQ(run("bash " + kSecurityScripts + "make_ca.sh " + fake).exit_code, 0);
  // Grant everything, and sign it and the governance with the fake CA.
  const std::string grant_all =
      "<allow_rule><domains><id_range><min>0</min><max>232</max></id_range></domains>"
      "<publish><topics><topic>*</topic></topics></publish><subscribe><topics><topic>*</topic></topics></subscribe></allow_rule><allow_rule>";
  ASSERT_EQ(run("sed 's|<allow_rule>|" + grant_all + "|' " + sec + "/watcher.permissions.xml > " + fake + "/watcher.permissions.xml").exit_code, 0);
  for (const std::string doc : {"watcher.permissions", "governance"}) {
    const std::string in = doc == "governance" ? sec + "/governance.xml" : fake + "/" + doc + ".xml";
    ASSERT_EQ(run("openssl smime -sign -in " + in + " -text -out " + fake + "/" + doc + ".p7s -signer " + fake +
                  "/ca.cert.pem -inkey " + fake + "/ca.key.pem").exit_code, 0);
  }
  // hilnet's own check refuses such files before Fast DDS sees them.
  for (const std::string f : {"watcher.cert.pem", "watcher.key.pem"}) fs::copy_file(sec + "/" + f, fake + "/" + f);
  const Result check = run(kBin + "/hilnet control list bearing --domain " + std::to_string(domain) + " --security-dir " +
                           fake + " --identity watcher");
  EXPECT_NE(check.exit_code, 0);
  EXPECT_NE(check.output.find("watcher.cert.pem: not a valid certificate of ca.cert.pem"), std::string::npos) << check.output;
  for (const std::string attack : {"command", "status"}) {
    const auto r = intruder(domain, attack, identity_files(sec, "watcher", fake), dir + "/tampered_" + attack + ".json");
    EXPECT_EQ(r["writer"], "created") << r.dump();  // its own participant believes the forged grant
    EXPECT_GT(r["published"].get<int>(), 0);
    EXPECT_EQ(r["matched_readers"], 0) << r.dump();  // nobody of the run listens
  }
  const auto open = intruder(domain, "command", "", dir + "/unauthenticated_command.json");
  EXPECT_EQ(open["writer"], "created");
  EXPECT_EQ(open["matched_readers"], 0) << open.dump();
  EXPECT_FALSE(fs::exists(dir + "/summary.json")) << "the run ended before the attacks did: they prove nothing";
  const auto s = bg.finish();
  EXPECT_TRUE(file_text(dir + "/samples.csv") == inprocess_samples("bearing_step.yaml", dir + "_reference", length))
      << "the attacked run's samples differ from the unattacked one's";
  EXPECT_FALSE(s["contact"].get<bool>());
  EXPECT_EQ(s["watchdog_trips"], 0);
  EXPECT_EQ(s["applied_commands_by_controller"].size(), 1u) << s["applied_commands_by_controller"].dump();
  EXPECT_GE(s["security_refusals"]["participants"].get<int>(), 1) << s["security_refusals"].dump();  // the unauthenticated one
  EXPECT_EQ(json_file(dir + "/controller_stats.json")["final_role"], "active");
}

// The counterpart: the same attacks on an open run. The parameter change and
// the forged commands take effect; forged status and measurements come from
// another participant than the plant's descriptor and are dropped, counted.
TEST(Security, WithoutSecurityTheSameAttacksTakeEffect) {
  const std::string dir = run_dir("open");
  const int domain = test_domain() + 20;
  // Long enough that the last attack still finds the plant running. The
  // watchdog waits 1 s, not 20 ms: once the destabilised rotor is on a face,
  // a host stall of this VM (80-100 ms, seen in a fresh-clone CI run) tripped
  // the 20 ms watchdog, the plant went safe, and the forged commands sent
  // after it, the attack this test shows working, were never applied.
  // The plant's own check of controller ids is off too: the forged commands
  // claim id 666, which no controller of the run has (the next test).
  BackgroundRun bg("bearing_step.yaml", dir,
                   "--set duration_s=20 --set watchdog.timeout_s=1 --set safety.accept_undeclared_controllers=true "
                   "--set dds.domain_id=" + std::to_string(domain));
  ASSERT_TRUE(bg.wait_started(1.0));
  for (const std::string attack : {"status", "measurement"}) {
    const auto r = intruder(domain, attack, "", dir + "/intruder_" + attack + ".json");
    EXPECT_GT(r["matched_readers"].get<int>(), 0) << r.dump();
  }
  const Result set = run(kBin + "/hilnet control set bearing leadlag_3_12 gain=-25 --domain " + std::to_string(domain));
  EXPECT_EQ(set.exit_code, 0) << set.output;
  EXPECT_NE(set.output.find("leadlag_3_12: set gain=-25: ok"), std::string::npos) << set.output;
  const auto cmd = intruder(domain, "command", "", dir + "/intruder_command.json");
  EXPECT_GT(cmd["matched_readers"].get<int>(), 0) << cmd.dump();
  const auto s = bg.finish();
  EXPECT_TRUE(s["contact"].get<bool>());  // the rotor went to a face
  EXPECT_GT(s["applied_commands_by_controller"].value("666", 0), 0) << s["applied_commands_by_controller"].dump();
  EXPECT_GE(s["security_refusals"]["foreign_samples"].get<int>(), 2) << s["security_refusals"].dump();
}

// Without security, the plant still takes commands only from the controller
// ids the run declares: the intruder's forged commands as controller 666 at
// the highest strength are counted as foreign and never applied (its
// counterpart, the check off, is the test above). An intruder claiming a
// declared id is not stopped by this: only origin authentication stops it.
TEST(Security, CommandsFromAControllerIdTheRunDoesNotDeclareAreNeverApplied) {
  const std::string dir = run_dir("undeclared_id");
  const int domain = test_domain() + 5;  // domains above 232 have no ports
  BackgroundRun bg("bearing_step.yaml", dir,
                   "--set duration_s=6 --set watchdog.timeout_s=1 --set dds.domain_id=" + std::to_string(domain));
  ASSERT_TRUE(bg.wait_started(1.0));
  const auto cmd = intruder(domain, "command", "", dir + "/intruder_command.json");
  EXPECT_GT(cmd["matched_readers"].get<int>(), 0) << cmd.dump();
  EXPECT_GT(cmd["published"].get<int>(), 0) << cmd.dump();
  EXPECT_FALSE(fs::exists(dir + "/summary.json")) << "the run ended before the attack did: it proves nothing";
  const auto s = bg.finish();
  EXPECT_GT(s["foreign_commands"].get<int>(), 0) << s.dump();
  EXPECT_EQ(s["applied_commands_by_controller"].value("666", 0), 0) << s["applied_commands_by_controller"].dump();
  EXPECT_FALSE(s["contact"].get<bool>());
  EXPECT_EQ(s["watchdog_trips"], 0);
}

// An attacker on the path (tests/security/rtps_forger.cc): no identity, no DDS,
// a packet socket on loopback. It learns the controller's command writer from
// the wire and sends raw RTPS as that writer, with the controller's own id
// (declared, so the plant's id check lets it by) and strength, for 1.5 s of a
// real-time run. What it does is the same whatever the run's protection; the
// plant's samples tell whether it was applied: a forged command carries 666
// in signals[3], which the plant records per sample.
struct Forgery {
  nlohmann::json forger, summary;
  long forged_rows = 0;  // samples whose applied command was the forger's
};

Forgery forge_against(const std::string& name, const std::string& attack, const std::string& sets) {
  const std::string dir = run_dir(name);
  // A 1 s watchdog: a host stall (up to 100 ms here) never trips it, the
  // poisoned loop (no command applied at all) always does.
  BackgroundRun bg("bearing_step.yaml", dir, "--set duration_s=5 --set watchdog.timeout_s=1 " + sets);
  EXPECT_TRUE(bg.wait_started(0.5));
  const Result r = run(kBin + "/hilnet_rtps_forger --attack " + attack + " --duration 1.5 --out " + dir + "/forger.json");
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_FALSE(fs::exists(dir + "/summary.json")) << "the run ended before the attack did: it proves nothing";
  Forgery f{json_file(dir + "/forger.json"), bg.finish()};
  for (const std::string& v : csv_column(dir + "/samples.csv", "controller_signal_3")) f.forged_rows += v == "666";
  EXPECT_EQ(f.forger["learnt"], true) << f.forger.dump();  // the attack itself worked on the wire
  return f;
}

// A secured run by default (Cyclone DDS, RTPS messages signed with origin
// authentication): the forged datagrams carry no MAC and are dropped below
// the API. Not one is applied, the loop holds.
TEST(Security, CommandsForgedFromThePathAsTheControllerAreNeverAppliedByDefault) {
  const Forgery f = forge_against("forged_default", "steer", "--set security=on");
  EXPECT_GT(f.forger["forged_sent"].get<int>(), 1000) << f.forger.dump();
  EXPECT_EQ(f.forged_rows, 0);
  EXPECT_FALSE(f.summary["contact"].get<bool>());
  EXPECT_EQ(f.summary["watchdog_trips"], 0);
}

// The counterpart: access control only (periodic: none, on the same vendor).
// The forged commands win the race to the plant, thousands are applied, and
// the rotor goes to a face.
TEST(Security, WithAccessControlOnlyTheCommandsForgedFromThePathSteerThePlant) {
  const Forgery f = forge_against("forged_access_only", "steer", "--set security=on --set security.protection.periodic=none");
  EXPECT_GT(f.forged_rows, 1000) << f.forger.dump();
  EXPECT_TRUE(f.summary["contact"].get<bool>());
}

// Three copies of the controller's own newest command, with a writer sequence
// number 2^40 ahead: harmless in what they say, but a best-effort reader that
// takes them drops every later real command of that writer as old. By
// default they are dropped unread and the loop goes on.
TEST(Security, APoisonedSequenceNumberFromThePathIsIgnoredByDefault) {
  const Forgery f = forge_against("poisoned_default", "poison", "--set security=on");
  EXPECT_EQ(f.forger["forged_sent"], 3) << f.forger.dump();
  EXPECT_EQ(f.summary["watchdog_trips"], 0);
  EXPECT_GT(f.summary["applied_commands_by_controller"].value("1", 0), 20000) << f.summary.dump();  // of 25000 samples
}

// The counterpart: with access control only the three datagrams stop the loop.
TEST(Security, WithAccessControlOnlyAPoisonedSequenceNumberStopsTheLoop) {
  const Forgery f = forge_against("poisoned_access_only", "poison", "--set security=on --set security.protection.periodic=none");
  EXPECT_EQ(f.summary["watchdog_trips"], 1);
  EXPECT_LT(f.summary["applied_commands_by_controller"].value("1", 0), 15000) << f.summary.dump();
}

// An identity of the run's CA signs a grant of everything with its own key.
// Its certificate chains to the CA, and Fast DDS 2.9.1 accepts such a
// signature from any certificate that chains (its remote check is the same
// function as its local one, shown here). The identities make_identity.sh
// issues may not sign S/MIME (extended key usage clientAuth only), so Fast
// DDS refuses it; the counterpart, a leaf without that restriction, is let in.
TEST(Security, AnIdentityCannotSignItsOwnPermissions) {
  const std::string dir = run_dir("self_signed");
  const std::string sec = dir + "/sec";
  fs::create_directories(dir);
  ASSERT_EQ(run("bash " + kSecurityScripts + "make_ca.sh " + sec).exit_code, 0);
  ASSERT_EQ(run("bash " + kSecurityScripts + "make_identity.sh " + sec + " watcher monitor --instance bearing").exit_code, 0);
  // The unrestricted counterpart, as a CA without make_identity.sh would issue it.
  ASSERT_EQ(run("cd " + sec + " && openssl ecparam -name prime256v1 -genkey -noout -out loose.key.pem && "
                "openssl req -new -key loose.key.pem -subj /CN=loose -out loose.csr.pem && "
                "openssl x509 -req -in loose.csr.pem -CA ca.cert.pem -CAkey ca.key.pem -CAcreateserial -days 10 -out loose.cert.pem").exit_code, 0);
  const std::string grant_all =
      "<allow_rule><domains><id_range><min>0</min><max>232</max></id_range></domains>"
      "<publish><topics><topic>*</topic></topics></publish><subscribe><topics><topic>*</topic></topics></subscribe></allow_rule><allow_rule>";
  for (const std::string who : {"watcher", "loose"}) {
    ASSERT_EQ(run("sed 's|<allow_rule>|" + grant_all + "|; s|CN=watcher|CN=" + who + "|' " + sec + "/watcher.permissions.xml > " +
                  dir + "/" + who + ".xml && openssl smime -sign -in " + dir + "/" + who + ".xml -text -out " + dir + "/" + who +
                  ".p7s -signer " + sec + "/" + who + ".cert.pem -inkey " + sec + "/" + who + ".key.pem").exit_code, 0);
  }
  auto files = [&](const std::string& who) {
    return "--identity-ca " + sec + "/ca.cert.pem --cert " + sec + "/" + who + ".cert.pem --key " + sec + "/" + who +
           ".key.pem --permissions-ca " + sec + "/ca.cert.pem --governance " + sec + "/governance.p7s --permissions " + dir +
           "/" + who + ".p7s";
  };
  const auto restricted = run(kBin + "/hilnet_intruder --domain 5 --attack command --duration 0.1 --out " + dir + "/w.json " + files("watcher"));
  EXPECT_EQ(json_file(dir + "/w.json")["participant"], "refused") << restricted.output;
  const auto loose = run(kBin + "/hilnet_intruder --domain 5 --attack command --duration 0.1 --out " + dir + "/l.json " + files("loose"));
  EXPECT_EQ(json_file(dir + "/l.json")["participant"], "created") << loose.output;
  EXPECT_EQ(json_file(dir + "/l.json")["writer"], "created") << loose.output;  // the forged grant holds
  // hilnet's own check wants the CA itself as the signer.
  fs::copy_file(dir + "/watcher.p7s", sec + "/watcher.permissions.p7s", fs::copy_options::overwrite_existing);
  const Result r = run(kBin + "/hilnet control list bearing --domain 5 --security-dir " + sec + " --identity watcher");
  EXPECT_NE(r.output.find("watcher.permissions.p7s: signature does not verify against ca.cert.pem"), std::string::npos) << r.output;
}

// Fail closed: a secured scenario with a tampered governance or a missing
// identity stops before anything starts, naming the file.
TEST(Security, UnusableSecurityFilesStopTheRunNamingTheFile) {
  const std::string dir = run_dir("failclosed");
  const std::string sec = dir + "/sec";
  fs::create_directories(dir);
  ASSERT_EQ(run("bash " + kSecurityScripts + "make_ca.sh " + sec).exit_code, 0);
  for (const std::string id : {"plant plant", "leadlag_3_12 controller"}) {
    ASSERT_EQ(run("bash " + kSecurityScripts + "make_identity.sh " + sec + " " + id + " --instance bearing").exit_code, 0);
  }
  // An identity for no named plant is refused in one line.
  const Result unnamed = run("bash " + kSecurityScripts + "make_identity.sh " + sec + " other controller");
  EXPECT_EQ(unnamed.exit_code, 2);
  EXPECT_NE(unnamed.output.find("--instance NAME is required"), std::string::npos) << unnamed.output;
  const std::string base = kBin + "/hilnet check " + kScenarios + "bearing_step.yaml --set security=on --set security.dir=" + sec;
  EXPECT_EQ(run(base).exit_code, 0) << run(base).output;
  // One byte of the signed governance changed.
  ASSERT_EQ(run("sed -i 's/<enable_read_access_control>true/<enable_read_access_control>fals/' " + sec + "/governance.p7s").exit_code, 0);
  Result r = run(base);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find(sec + "/governance.p7s: signature does not verify"), std::string::npos) << r.output;
  r = run(kBin + "/hilnet run " + kScenarios + "bearing_step.yaml --set security=on --set security.dir=" + sec + " --out " + dir + "/run");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_FALSE(fs::exists(dir + "/run/plant_server.log"));  // nothing started
  fs::remove(sec + "/leadlag_3_12.key.pem");
  // A CA's key already there is never written into (it may be planted)...
  const Result planted = run("bash " + kSecurityScripts + "make_ca.sh " + sec);
  EXPECT_EQ(planted.exit_code, 2);
  EXPECT_NE(planted.output.find(sec + "/ca.key.pem already exists: refusing to write a key into it"), std::string::npos)
      << planted.output;
  const Result identity_again = run("bash " + kSecurityScripts + "make_identity.sh " + sec + " plant plant --instance bearing");
  EXPECT_NE(identity_again.output.find(sec + "/plant.key.pem already exists"), std::string::npos) << identity_again.output;
  fs::remove(sec + "/ca.key.pem");  // ...so it is removed first
  ASSERT_EQ(run("bash " + kSecurityScripts + "make_ca.sh " + sec).exit_code, 0);  // a sound governance again
  r = run(base);
  EXPECT_EQ(r.exit_code, 2);
  // The CA was remade, so the old identities no longer verify: the first is named.
  EXPECT_NE(r.output.find(sec + "/plant.cert.pem: not a valid certificate of ca.cert.pem"), std::string::npos) << r.output;
  // Deployment: --write-config of a secured scenario without security.dir.
  r = run(kBin + "/hilnet check " + kScenarios + "bearing_step.yaml --set security=on --write-config " + dir + "/rc.json");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("security: on, but no security.dir"), std::string::npos) << r.output;
}

std::string single_line_error(const Result& r) {
  EXPECT_EQ(std::count(r.output.begin(), r.output.end(), '\n'), 1) << r.output;
  return r.output;
}

// The protection of the measurements and commands is the governance's: a
// security.dir made with make_ca.sh --periodic none, given to a scenario that
// names rtps_origin, is refused in one line naming both (before, the run
// went ahead on none). The counterpart, the same directory with none named,
// is taken; naming nothing, the run takes the governance's kind and says it
// in summary.json.
TEST(Security, ASecurityDirWhoseGovernanceProtectsOtherwiseThanTheScenarioNamesIsRefused) {
  const std::string dir = run_dir("governed");
  const std::string sec = dir + "/sec";
  fs::create_directories(dir);
  ASSERT_EQ(run("bash " + kSecurityScripts + "make_ca.sh " + sec + " --periodic none").exit_code, 0);
  for (const std::string id : {"plant plant", "leadlag_3_12 controller"}) {
    ASSERT_EQ(run("bash " + kSecurityScripts + "make_identity.sh " + sec + " " + id + " --instance bearing").exit_code, 0);
  }
  const std::string check = kBin + "/hilnet check " + kScenarios + "bearing_step_lockstep.yaml --set security=on --set security.dir=" + sec;
  const std::string refused = single_line_error(run(check + " --set security.protection.periodic=rtps_origin"));
  EXPECT_NE(refused.find("security.protection.periodic: rtps_origin, but " + sec +
                         "/governance.p7s protects the measurements and commands with none"),
            std::string::npos)
      << refused;
  const Result named = run(check + " --set security.protection.periodic=none");
  EXPECT_EQ(named.exit_code, 0) << named.output;
  const Result r = run(kBin + "/hilnet run " + kScenarios + "bearing_step_lockstep.yaml --set duration_s=0.2 --set security=on --set security.dir=" +
                       sec + " --outputs summary --out " + dir + "/run");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(json_file(dir + "/run/summary.json")["security_periodic"], "none");
  EXPECT_EQ(json_file(dir + "/run/run_config.json")["security"]["protection"]["periodic"], "none");
}

// A shared machine: an --out another user can write, or owns, is refused
// before anything is written, so a key planted there (0666, for the run's CA
// to be written into and read by anyone) stays empty. The run's own private
// directory is taken again and again, each run's keys fresh and 0600.
TEST(SharedMachine, AnOutOthersCanWriteOrOwnIsRefusedAndItsPlantedKeyStaysEmpty) {
  const std::string dir = run_dir("shared_out");
  const std::string open = dir + "/open", theirs = dir + "/theirs", mine = dir + "/mine";
  fs::create_directories(open + "/security");
  fs::create_directories(theirs);
  fs::permissions(open, fs::perms::all);
  std::ofstream(open + "/security/ca.key.pem").close();
  fs::permissions(open + "/security/ca.key.pem", fs::perms::owner_read | fs::perms::owner_write | fs::perms::group_read |
                                                     fs::perms::group_write | fs::perms::others_read | fs::perms::others_write);
  ASSERT_EQ(::chown(theirs.c_str(), 65534, 65534), 0);  // nobody's
  const std::string run_it = kBin + "/hilnet run " + kScenarios + "bearing_step_lockstep.yaml --set duration_s=0.2 --set security=on --outputs summary --out ";
  const std::string refused_open = single_line_error(run(run_it + open));
  EXPECT_NE(refused_open.find("--out " + open + ": writable by group or others (mode 777)"), std::string::npos) << refused_open;
  EXPECT_EQ(fs::file_size(open + "/security/ca.key.pem"), 0u);
  EXPECT_FALSE(fs::exists(open + "/run_config.json"));
  // The counterpart: the key command make_ca.sh runs, without the check in
  // front of it, fills the planted file and leaves it readable by anyone.
  const std::string copy = dir + "/open_copy";
  fs::create_directories(copy);
  fs::copy_file(open + "/security/ca.key.pem", copy + "/ca.key.pem");
  fs::permissions(copy + "/ca.key.pem", fs::status(open + "/security/ca.key.pem").permissions());  // 0666, whatever the umask
  ASSERT_EQ(run("cd " + copy + " && openssl ecparam -name prime256v1 -genkey -noout -out ca.key.pem").exit_code, 0);
  EXPECT_GT(fs::file_size(copy + "/ca.key.pem"), 0u);
  EXPECT_TRUE((fs::status(copy + "/ca.key.pem").permissions() & fs::perms::others_read) != fs::perms::none)
      << "the planted key did not stay readable by others: the attack the check stops is not shown";
  const std::string refused_theirs = single_line_error(run(run_it + theirs));
  EXPECT_NE(refused_theirs.find("--out " + theirs + ": owned by uid 65534, not by this user"), std::string::npos) << refused_theirs;
  EXPECT_TRUE(fs::is_empty(theirs));
  // Made private after the fact, it still holds what was planted: a link
  // where the run writes its configuration.
  const std::string planted = dir + "/planted";
  fs::create_directories(planted);
  fs::create_symlink(dir + "/victim", planted + "/run_config.json");
  const std::string refused_link = single_line_error(run(run_it + planted));
  EXPECT_NE(refused_link.find(planted + "/run_config.json is a symbolic link"), std::string::npos) << refused_link;
  EXPECT_FALSE(fs::exists(dir + "/victim"));
  // The key scripts keep the same rule for the directory they write.
  const Result in_open = run("bash " + kSecurityScripts + "make_identity.sh " + open + " x monitor --instance bearing");
  EXPECT_EQ(in_open.exit_code, 2);
  EXPECT_NE(in_open.output.find("writable by group or others"), std::string::npos) << in_open.output;
  for (int i = 0; i < 2; ++i) {
    const Result r = run(run_it + mine);
    ASSERT_EQ(r.exit_code, 0) << r.output;
    EXPECT_EQ(fs::status(mine).permissions() & fs::perms::all, fs::perms::owner_all);
    EXPECT_EQ(fs::status(mine + "/security/ca.key.pem").permissions() & fs::perms::all,
              fs::perms::owner_read | fs::perms::owner_write);
  }
}

// Code a run loads is opened once and checked by that descriptor: a law
// library that group or others may write (anyone could change what runs) is
// refused, naming it; the same file made 0644 is loaded.
TEST(SharedMachine, ALawLibraryOthersCanWriteIsNotLoaded) {
  const std::string dir = run_dir("shared_library");
  fs::create_directories(dir);
  const std::string library = dir + "/law.so";
  fs::copy_file(std::string(HILNET_LIB_DIR) + "/libhilnet_allocating_law.so", library);
  std::ofstream(dir + "/law.yaml") << "type: plugin\nname: copied\nsample_rate_hz: 5000\nlibrary: " << library
                                   << "\nparams:\n  allocate: none\n";
  const std::string check = kBin + "/hilnet check " + kScenarios + "bearing_step.yaml --set controller=" + dir + "/law.yaml";
  fs::permissions(library, fs::perms::all);
  const std::string refused = single_line_error(run(check));
  EXPECT_NE(refused.find(library + ": writable by group or others"), std::string::npos) << refused;
  fs::permissions(library, fs::perms::owner_all | fs::perms::group_read | fs::perms::group_exec | fs::perms::others_read |
                               fs::perms::others_exec);
  const Result loaded = run(check);
  EXPECT_EQ(loaded.exit_code, 0) << loaded.output;
}

// Names that become file names, DDS names and process arguments.
TEST(HostileInput, InjectionAndTraversalValuesAreRefusedAndNothingRuns) {
  const std::string marker = "/tmp/hilnet_INJECTED_" + std::to_string(::getpid());
  const std::string dir = run_dir("hostile");
  fs::remove(marker);
  struct Case {
    std::string scenario, set, key;  // key: how the error names it
  };
  const std::vector<Case> cases = {
      {"bearing_step.yaml", "controller_client.name=x'; touch " + marker + "; echo '", "controller_client.name"},
      {"bearing_step.yaml", "controller_client.name=../../escaped", "controller_client.name"},
      {"bearing_step.yaml", "controller_client.name=plant", "controller_client.name"},
      {"bearing_step.yaml", "instance=a/b", "instance"},
      {"bearing_failover.yaml", "extra_controllers.0.name=$(touch " + marker + ")", "extra_controllers[0].name"},
      {"bearing_netns.yaml", "hosts.plant.netns=x;touch " + marker, "hosts.plant.netns"},
  };
  for (const auto& c : cases) {
    for (const std::string command : {"check", "run"}) {
      // The value reaches hilnet as one argument, as a user's shell would pass it.
      std::string quoted = c.set;
      for (std::size_t at = 0; (at = quoted.find('\'', at)) != std::string::npos; at += 4) quoted.replace(at, 1, "'\\''");
      const Result r = run(kBin + "/hilnet " + command + " " + kScenarios + c.scenario + (command == "run" ? " --out " + dir : "") +
                           " --set '" + quoted + "'");
      EXPECT_EQ(r.exit_code, 2) << c.set << ": " << r.output;
      EXPECT_NE(single_line_error(r).find(c.key + ": "), std::string::npos) << r.output;
    }
  }
  EXPECT_FALSE(fs::exists(marker));
  EXPECT_FALSE(fs::exists(fs::path(dir).parent_path().parent_path() / "escaped.key.pem"));
  EXPECT_FALSE(fs::exists(dir + "/plant_server.log"));
}

// An output directory whose quote and newlines would end the quoted path of
// a gnuplot script and start a command of its own. Plots are drawn by scripts
// that name their files relative to the run directory, so the name is never
// part of a script.
struct HostileOutDir {
  std::string path, marker;
};
HostileOutDir hostile_out_dir(const std::string& name) {
  const std::string base = run_dir(name);
  fs::create_directories(base);
  return {base + "/run'\nsystem('touch " + base + "/marker')\n'", base + "/marker"};
}

TEST(HostileInput, AnOutputDirectoryNamedLikeAGnuplotCommandGetsItsPlotsAndRunsNothing) {
  const HostileOutDir d = hostile_out_dir("hostile_out");
  // The name reaches hilnet through the environment: one argument, as a
  // user's shell would pass "$OUT".
  ::setenv("HILNET_TEST_OUT", d.path.c_str(), 1);
  const Result r = run(kBin + "/hilnet run " + kScenarios +
                       "bearing_step_lockstep.yaml --out \"$HILNET_TEST_OUT\" --set mode=inprocess --set duration_s=0.1 --outputs all");
  ::unsetenv("HILNET_TEST_OUT");
  EXPECT_EQ(r.exit_code, 0) << r.output;
  const auto s = nlohmann::json::parse(std::ifstream(d.path + "/summary.json"));
  EXPECT_GE(s["plots"].size(), 5u) << s["plots"].dump();
  for (const auto& png : s["plots"]) EXPECT_TRUE(fs::exists(d.path + "/" + png.get<std::string>())) << png;
  EXPECT_FALSE(fs::exists(d.marker));
}

// The counterpart: the same name in a script that quotes the path, as
// hilnet's scripts did, runs its command.
TEST(HostileInput, TheSameDirectoryInAScriptThatQuotesThePathRunsItsCommand) {
  const HostileOutDir d = hostile_out_dir("hostile_out_quoted");
  fs::create_directories(d.path);
  const std::string script = fs::path(d.marker).parent_path().string() + "/plots.gp";
  std::ofstream(script) << "set terminal pngcairo\nset output '" << d.path << "/position.png'\n";
  const Result r = run("gnuplot " + script);
  EXPECT_TRUE(fs::exists(d.marker)) << r.output;
}

TEST(HostileInput, AliasBombsHugeFilesAndLogsThatCannotFitGetOneLine) {
  const std::string dir = run_dir("bomb");
  fs::create_directories(dir);
  // Nine levels of ten aliases: 10^9 nodes from about a kilobyte.
  std::ofstream bomb(dir + "/bomb.yaml");
  bomb << "a0: &a0 [x, x, x, x, x, x, x, x, x, x]\n";
  for (int i = 1; i <= 9; ++i) {
    bomb << "a" << i << ": &a" << i << " [";
    for (int j = 0; j < 10; ++j) bomb << (j ? ", " : "") << "*a" << i - 1;
    bomb << "]\n";
  }
  bomb.close();
  Result r = run(kBin + "/hilnet check " + dir + "/bomb.yaml");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(single_line_error(r).find("expands to more than"), std::string::npos) << r.output;

  std::ofstream huge(dir + "/huge.yaml");
  huge << "scenario: huge\n# " << std::string(1u << 20, 'x') << "\n";
  huge.close();
  r = run(kBin + "/hilnet check " + dir + "/huge.yaml");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(single_line_error(r).find("larger than the 1 MiB"), std::string::npos) << r.output;

  // One long scalar aliased within aliases: few nodes, gigabytes of text.
  std::ofstream text_bomb(dir + "/text_bomb.yaml");
  text_bomb << "s0: &s0 " << std::string(100000, 'x') << "\n";
  for (int i = 1; i <= 5; ++i) {
    text_bomb << "s" << i << ": &s" << i << " [";
    for (int j = 0; j < 10; ++j) text_bomb << (j ? ", " : "") << "*s" << i - 1;
    text_bomb << "]\n";
  }
  text_bomb.close();
  r = run(kBin + "/hilnet check " + dir + "/text_bomb.yaml");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(single_line_error(r).find("MiB of text"), std::string::npos) << r.output;

  r = run(kBin + "/hilnet check " + dir + "/huge.yaml");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(single_line_error(r).find("larger than the 1 MiB"), std::string::npos) << r.output;

  r = run(kBin + "/hilnet check " + kScenarios + "bearing_step.yaml --set duration_s=3600");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(single_line_error(r).find("duration_s: 3600 s at 5000 Hz logs 18000000 samples"), std::string::npos) << r.output;
  // The ring log fits, and says so.
  r = run(kBin + "/hilnet check " + kScenarios + "bearing_step.yaml --set duration_s=3600 --set log.keep_last_s=60");
  EXPECT_EQ(r.exit_code, 0) << r.output;
}

// Processes whose command line contains `text` (the pattern's first letter
// in brackets, so that the shell running pgrep does not match itself).
std::vector<int> pids_of(const std::string& text) {
  const Result r = run("pgrep -f '[" + text.substr(0, 1) + "]" + text.substr(1) + "'");
  std::vector<int> pids;
  std::istringstream in(r.output);
  for (int pid; in >> pid;) pids.push_back(pid);
  return pids;
}

std::vector<std::string> shm_entries() {
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator("/dev/shm")) names.push_back(e.path().filename().string());
  return names;
}

// kill -9 from outside the run, not a scheduled fault: the plant trips its
// watchdog, finishes its run and the report is written.
TEST(DeadPeer, AControllerKilledFromOutsideLeavesTheRunToItsEnd) {
  const std::string dir = run_dir("killed_outside");
  BackgroundRun bg("bearing_step.yaml", dir, "");
  ASSERT_TRUE(bg.wait_started(2.5));
  const auto pids = pids_of("controller_client --config " + dir + "/run_config.json");
  ASSERT_EQ(pids.size(), 1u);
  ::kill(pids[0], SIGKILL);
  const auto s = bg.finish();
  ASSERT_FALSE(s.empty()) << "no summary.json";
  EXPECT_EQ(s["watchdog_trips"], 1);
  EXPECT_GT(s["watchdog_trip_s"].get<double>(), 2.0);
  EXPECT_EQ(s["samples"], s["samples_planned"]);
  ASSERT_EQ(s["controllers_lost"].size(), 1u);
  EXPECT_EQ(s["controllers_lost"][0]["exit_code"], -SIGKILL);
}

// A shadow SIGKILLed in lockstep, where measurements are reliable and queued
// for every reader: its dead reader never acknowledges again, and the plant
// and its owner go on as if it were not there. The counterpart is the queue
// that waits for every reader (KEEP_ALL): 1024 samples after the kill each
// write would block and fail, the owner would hear nothing, and the watchdog
// would trip within about a second of emulated time.
TEST(DeadPeer, AShadowKilledInLockstepHoldsNobodyBack) {
  // On both vendors: a reliable writer must not wait for a reader that will
  // never acknowledge (its participant's lease outlasts the run).
  for (const std::string transport : {"fastdds", "cyclonedds"}) {
    const std::string dir = run_dir("shadow_killed_" + transport);
    BackgroundRun bg("bearing_swap_upgrade_run.yaml", dir,
                     "--set duration_s=6 --set swaps.0.at_s=5.9 --set transport=" + transport);
    ASSERT_TRUE(bg.wait_started(1.0)) << transport;
    const auto shadow = pids_of("controller_client --config " + dir + "/run_config.json --out " + dir + " --domain [0-9]* --slot 1");
    ASSERT_EQ(shadow.size(), 1u) << transport;
    ::kill(shadow[0], SIGKILL);
    const auto s = bg.finish();
    ASSERT_FALSE(s.empty()) << transport << ": no summary.json";
    EXPECT_EQ(s["samples"], s["samples_planned"]) << transport;
    // The swap to the dead shadow at 5.9 s finds nobody: the owner keeps the plant throughout.
    const double trip_s = s["watchdog_trip_s"].get<double>();
    EXPECT_TRUE(trip_s < 0 || trip_s > 5.9) << transport << ": the watchdog tripped at " << trip_s << " s";
    EXPECT_EQ(s["applied_commands_by_controller"].value("1", 0), 30000) << transport << s["applied_commands_by_controller"].dump();
    EXPECT_FALSE(s["contact"].get<bool>()) << transport;
  }
}

// Both controllers of a plant SIGKILLed: the plant outlives them, and nothing
// of the run is left in /dev/shm or running.
TEST(DeadPeer, TwoKilledControllersLeaveNoSharedMemoryAndNoProcess) {
  const std::string dir = run_dir("two_killed");
  const auto shm_before = shm_entries();
  BackgroundRun bg("bearing_failover.yaml", dir, "--set duration_s=3 --set faults.kill_controller_at_s=-1");
  ASSERT_TRUE(bg.wait_started(1.0));
  const auto pids = pids_of("controller_client --config " + dir + "/run_config.json");
  ASSERT_EQ(pids.size(), 2u);
  ::kill(pids[0], SIGKILL);
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  ::kill(pids[1], SIGKILL);
  const auto s = bg.finish();
  ASSERT_FALSE(s.empty()) << "no summary.json";
  EXPECT_EQ(s["samples"], s["samples_planned"]);
  EXPECT_EQ(s["watchdog_trips"], 1);
  EXPECT_EQ(s["controllers_lost"].size(), 2u);
  EXPECT_EQ(s["shm_leftovers"], 0);
  EXPECT_EQ(shm_entries(), shm_before);
  EXPECT_TRUE(pids_of(dir + "/run_config.json").empty());
}

}  // namespace
