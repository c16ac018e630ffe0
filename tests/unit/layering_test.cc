// The folders are the architecture (docs/architecture.md): what may include
// what. A library below never reaches up: plant_server, controller_client,
// sensors and transport include nothing of deploy/ (the CLI), run/ or
// analysis/, except each process's main.cc, which reads its run
// configuration through run/; plant_server and controller_client are peers
// and include nothing of each other.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <regex>
#include <set>
#include <string>
#include <vector>

namespace {

namespace fs = std::filesystem;

struct Rule {
  std::string folder;                  // files under it
  std::vector<std::string> forbidden;  // may not include these folders
  std::vector<std::string> except;     // file names exempt (the process mains)
};

// "FILE: includes HEADER" for every include that breaks a rule (once, if it breaks several).
std::vector<std::string> violations(const fs::path& root, const std::vector<Rule>& rules) {
  std::set<std::string> found;
  const std::regex include(R"re(^\s*#\s*include\s*"([^"]+)")re");
  for (const Rule& rule : rules) {
    if (!fs::exists(root / rule.folder)) continue;
    for (const auto& entry : fs::recursive_directory_iterator(root / rule.folder)) {
      const std::string ext = entry.path().extension().string();
      if (!entry.is_regular_file() || (ext != ".h" && ext != ".cc")) continue;
      const std::string name = entry.path().filename().string();
      if (std::find(rule.except.begin(), rule.except.end(), name) != rule.except.end()) continue;
      std::ifstream in(entry.path());
      std::smatch m;
      for (std::string line; std::getline(in, line);) {
        if (!std::regex_search(line, m, include)) continue;
        for (const std::string& f : rule.forbidden) {
          if (m[1].str().rfind(f + "/", 0) == 0) found.insert(fs::relative(entry.path(), root).string() + ": includes " + m[1].str());
        }
      }
    }
  }
  return {found.begin(), found.end()};
}

const std::vector<Rule> kRules = {
    {"common", {"sensors", "transport", "plant_server", "controller_client", "run", "analysis", "deploy"}, {}},
    {"sensors", {"transport", "plant_server", "controller_client", "run", "analysis", "deploy"}, {}},
    {"transport", {"plant_server", "controller_client", "run", "analysis", "deploy"}, {}},
    {"plant_server", {"controller_client", "run", "analysis", "deploy"}, {"main.cc"}},
    {"plant_server", {"controller_client", "analysis", "deploy"}, {}},
    {"controller_client", {"plant_server", "run", "analysis", "deploy"}, {"main.cc"}},
    {"controller_client", {"plant_server", "analysis", "deploy"}, {}},
    {"run", {"analysis", "deploy"}, {}},
    {"analysis", {"deploy"}, {}},
};

TEST(Layering, NoFolderIncludesAFolderAboveItOrItsPeer) {
  const auto found = violations(HILNET_SOURCE_DIR, kRules);
  std::string all;
  for (const auto& v : found) all += v + "\n";
  EXPECT_TRUE(found.empty()) << all;
}

// The counterpart: the same check finds a violation when there is one.
TEST(Layering, TheCheckFindsAPlantFileThatIncludesTheController) {
  const fs::path root = fs::temp_directory_path() / ("hilnet_layering_" + std::to_string(::getpid()));
  fs::create_directories(root / "plant_server");
  std::ofstream(root / "plant_server" / "bad.cc") << "#include \"plant_server/ok.h\"\n  #include \"controller_client/reference.h\"\n";
  std::ofstream(root / "plant_server" / "main.cc") << "#include \"run/run_config.h\"\n";
  const auto found = violations(root, kRules);
  fs::remove_all(root);
  ASSERT_EQ(found.size(), 1u);
  EXPECT_EQ(found[0], "plant_server/bad.cc: includes controller_client/reference.h");
}

}  // namespace
