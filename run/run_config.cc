#include "run/run_config.h"

#include <openssl/evp.h>

#include <fstream>
#include <iterator>

namespace hilnet {

std::string sha256_hex(const std::string& text) {
  unsigned char digest[EVP_MAX_MD_SIZE];
  unsigned int length = 0;
  if (EVP_Digest(text.data(), text.size(), digest, &length, EVP_sha256(), nullptr) != 1) {
    throw std::runtime_error("SHA-256 failed (OpenSSL)");
  }
  static const char* kHex = "0123456789abcdef";
  std::string hex;
  for (unsigned int i = 0; i < length; ++i) {
    hex += kHex[digest[i] >> 4];
    hex += kHex[digest[i] & 15];
  }
  return hex;
}

Scenario load_run_config(const std::string& path, const std::string& expected_sha256) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error(path + ": cannot open file");
  const std::string text{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
  if (!expected_sha256.empty() && sha256_hex(text) != expected_sha256) {
    throw std::runtime_error(path + ": not the configuration hilnet run wrote (its SHA-256 differs): refusing to run it");
  }
  return parse_scenario(nlohmann::json::parse(text), path);
}

}  // namespace hilnet
