// Refactors move behaviour, they do not change it: lockstep runs are
// deterministic, so the samples of these runs must stay byte for byte what
// they were when tests/golden/samples_sha256.txt was written. A change that
// means to change the samples (a model, a law) rewrites that file and says
// so in its commit; everything else must leave it alone.
#include "run_helpers.h"

#include <openssl/sha.h>

#include <fstream>
#include <iomanip>

namespace {

using namespace hilnet_it;

std::string sha256_of(const std::string& text) {
  unsigned char digest[SHA256_DIGEST_LENGTH];
  SHA256(reinterpret_cast<const unsigned char*>(text.data()), text.size(), digest);
  std::ostringstream os;
  for (unsigned char b : digest) os << std::hex << std::setw(2) << std::setfill('0') << static_cast<int>(b);
  return os.str();
}

struct Golden {
  std::string scenario, sets, sha256;
};

// Lines "SCENARIO SHA256 [--set k=v ...]"; '#' starts a comment.
std::vector<Golden> goldens() {
  std::vector<Golden> out;
  std::ifstream in(std::string(HILNET_SOURCE_DIR) + "/tests/golden/samples_sha256.txt");
  for (std::string line; std::getline(in, line);) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream words(line);
    Golden g;
    words >> g.scenario >> g.sha256;
    std::getline(words, g.sets);
    out.push_back(g);
  }
  return out;
}

TEST(GoldenSamples, LockstepRunsAreByteForByteWhatTheyWere) {
  const auto all = goldens();
  ASSERT_GE(all.size(), 6u);
  int i = 0;
  for (const auto& g : all) {
    const std::string dir = run_dir("golden_" + std::to_string(i++));
    hilnet_run(g.scenario, dir, g.sets);
    EXPECT_EQ(sha256_of(file_text(dir + "/samples.csv")), g.sha256) << g.scenario << g.sets;
  }
}

}  // namespace
