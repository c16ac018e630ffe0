#include "transport/security_files.h"

#include <openssl/bio.h>
#include <openssl/err.h>
#include <openssl/pem.h>
#include <openssl/pkcs7.h>
#include <openssl/x509.h>
#include <openssl/x509_vfy.h>

#include <filesystem>
#include <memory>
#include <stdexcept>

namespace hilnet {

namespace {

template <typename T, void (*Free)(T*)>
struct Deleter {
  void operator()(T* p) const { Free(p); }
};
using Bio = std::unique_ptr<BIO, Deleter<BIO, BIO_free_all>>;
using X509Ptr = std::unique_ptr<X509, Deleter<X509, X509_free>>;
using Store = std::unique_ptr<X509_STORE, Deleter<X509_STORE, X509_STORE_free>>;
using StoreCtx = std::unique_ptr<X509_STORE_CTX, Deleter<X509_STORE_CTX, X509_STORE_CTX_free>>;
using Key = std::unique_ptr<EVP_PKEY, Deleter<EVP_PKEY, EVP_PKEY_free>>;
using Pkcs7 = std::unique_ptr<PKCS7, Deleter<PKCS7, PKCS7_free>>;

[[noreturn]] void fail(const std::string& file, const std::string& problem) {
  ERR_clear_error();
  throw std::runtime_error("security: " + file + ": " + problem);
}

Bio open(const std::string& file) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(file, ec)) fail(file, "missing (make it with deploy/security/make_ca.sh and make_identity.sh)");
  Bio bio(BIO_new_file(file.c_str(), "r"));
  if (!bio) fail(file, "cannot be read");
  return bio;
}

X509Ptr read_certificate(const std::string& file) {
  Bio bio = open(file);
  X509Ptr cert(PEM_read_bio_X509(bio.get(), nullptr, nullptr, nullptr));
  if (!cert) fail(file, "not a PEM certificate");
  return cert;
}

// A signed document (governance, permissions): signed by the CA itself. Not
// merely by a certificate that chains to it: an identity could then sign a
// grant of everything with its own key (Fast DDS 2.9.1 accepts such a chain;
// the identities make_identity.sh issues cannot sign S/MIME at all).
// Returns the document's text.
std::string verify_signed(const std::string& file, X509* ca_cert, X509_STORE* ca) {
  Bio bio = open(file);
  BIO* content_raw = nullptr;
  Pkcs7 p7(SMIME_read_PKCS7(bio.get(), &content_raw));
  Bio content(content_raw);
  if (!p7) fail(file, "not an S/MIME signed document");
  Bio out(BIO_new(BIO_s_mem()));
  struct FreeStack {
    void operator()(STACK_OF(X509) * s) const { sk_X509_free(s); }  // the certificates stay the caller's
  };
  std::unique_ptr<STACK_OF(X509), FreeStack> signers(sk_X509_new_null());
  if (!signers || sk_X509_push(signers.get(), ca_cert) <= 0) fail(file, "out of memory");
  if (PKCS7_verify(p7.get(), signers.get(), ca, content.get(), out.get(), PKCS7_TEXT | PKCS7_NOINTERN) != 1) {
    fail(file, "signature does not verify against ca.cert.pem (tampered, or not signed by the CA itself)");
  }
  char* text = nullptr;
  const long length = BIO_get_mem_data(out.get(), &text);
  return length > 0 ? std::string(text, static_cast<std::size_t>(length)) : std::string();
}

X509Ptr read_ca(const std::string& dir, Store& store) {
  const std::string ca_file = dir + "/ca.cert.pem";
  X509Ptr ca = read_certificate(ca_file);
  store.reset(X509_STORE_new());
  if (!store || X509_STORE_add_cert(store.get(), ca.get()) != 1) fail(ca_file, "cannot be used as a CA");
  return ca;
}

}  // namespace

void verify_security_files(const std::string& dir, const std::string& identity) {
  if (dir.empty()) throw std::runtime_error("security: on, but no security directory (security.dir) is given");
  if (identity.empty()) throw std::runtime_error("security: on, but no identity to use from " + dir);
  Store store;
  X509Ptr ca = read_ca(dir, store);

  const std::string cert_file = dir + "/" + identity + ".cert.pem";
  X509Ptr cert = read_certificate(cert_file);
  StoreCtx ctx(X509_STORE_CTX_new());
  if (!ctx || X509_STORE_CTX_init(ctx.get(), store.get(), cert.get(), nullptr) != 1 || X509_verify_cert(ctx.get()) != 1) {
    fail(cert_file, std::string("not a valid certificate of ca.cert.pem (") +
                        X509_verify_cert_error_string(X509_STORE_CTX_get_error(ctx.get())) + ")");
  }
  const std::string key_file = dir + "/" + identity + ".key.pem";
  {
    Bio bio = open(key_file);
    Key key(PEM_read_bio_PrivateKey(bio.get(), nullptr, nullptr, nullptr));
    if (!key) fail(key_file, "not a PEM private key");
    if (X509_check_private_key(cert.get(), key.get()) != 1) fail(key_file, "is not the key of " + identity + ".cert.pem");
  }
  verify_signed(dir + "/governance.p7s", ca.get(), store.get());
  verify_signed(dir + "/" + identity + ".permissions.p7s", ca.get(), store.get());
}

std::string verified_governance(const std::string& dir) {
  Store store;
  X509Ptr ca = read_ca(dir, store);
  return verify_signed(dir + "/governance.p7s", ca.get(), store.get());
}

}  // namespace hilnet
