#include "rimp/dds/security.hpp"

#include "rimp/dds/node.hpp"

#include <openssl/bio.h>
#include <openssl/err.h>
#include <openssl/pem.h>
#include <openssl/pkcs7.h>
#include <openssl/x509.h>

#include <unistd.h>

#include <fstream>
#include <map>
#include <memory>

namespace rimp::dds {
namespace {

// OpenSSL objects freed on every path.
struct BioFree { void operator()(BIO* b) const { BIO_free(b); } };
struct X509Free { void operator()(X509* x) const { X509_free(x); } };
struct KeyFree { void operator()(EVP_PKEY* k) const { EVP_PKEY_free(k); } };
struct Pkcs7Free { void operator()(PKCS7* p) const { PKCS7_free(p); } };
struct StackFree { void operator()(STACK_OF(X509)* s) const { sk_X509_free(s); } };
using Bio = std::unique_ptr<BIO, BioFree>;
using Cert = std::unique_ptr<X509, X509Free>;
using Key = std::unique_ptr<EVP_PKEY, KeyFree>;

// The reason OpenSSL gave last, or a fallback; clears OpenSSL's error queue.
std::string opensslReason(const std::string& fallback) {
  std::string reason;
  while (const unsigned long e = ERR_get_error()) {
    char buf[256];
    ERR_error_string_n(e, buf, sizeof buf);
    reason = buf;
  }
  return reason.empty() ? fallback : reason;
}

[[noreturn]] void fail(const std::string& file, const std::string& why) {
  throw DdsError("secure profile: " + file + ": " + why);
}

Bio openFile(const std::string& file) {
  if (::access(file.c_str(), F_OK) != 0) {
    fail(file, "missing (make a PKI with deploy/security/make_pki.sh DIR and point RIMP_SECURITY_DIR at DIR)");
  }
  if (::access(file.c_str(), R_OK) != 0) fail(file, "not readable by this user");
  Bio bio(BIO_new_file(file.c_str(), "r"));
  if (!bio) fail(file, "cannot be opened: " + opensslReason("unknown error"));
  return bio;
}

Cert readCertificate(const std::string& file) {
  Bio bio = openFile(file);
  Cert cert(PEM_read_bio_X509(bio.get(), nullptr, nullptr, nullptr));
  if (!cert) fail(file, "not a PEM certificate (" + opensslReason("no certificate found") + ")");
  return cert;
}

std::string subjectOf(X509* cert) {
  Bio mem(BIO_new(BIO_s_mem()));
  X509_NAME_print_ex(mem.get(), X509_get_subject_name(cert), 0, XN_FLAG_RFC2253);
  char* data = nullptr;
  const long n = BIO_get_mem_data(mem.get(), &data);
  return std::string(data, static_cast<std::size_t>(n));
}

// The S/MIME document's content once its signature verifies against the CA, the way Fast DDS
// verifies it (text content, the CA as the only signer, no chain).
std::string verifiedContent(const std::string& file, X509* ca) {
  Bio in = openFile(file);
  BIO* raw_content = nullptr;
  std::unique_ptr<PKCS7, Pkcs7Free> p7(SMIME_read_PKCS7(in.get(), &raw_content));
  Bio content(raw_content);
  if (!p7) fail(file, "not an S/MIME signed document (" + opensslReason("unreadable") + ")");
  std::unique_ptr<STACK_OF(X509), StackFree> signers(sk_X509_new_null());
  sk_X509_push(signers.get(), ca);
  Bio out(BIO_new(BIO_s_mem()));
  if (PKCS7_verify(p7.get(), signers.get(), nullptr, content.get(), out.get(),
                   PKCS7_TEXT | PKCS7_NOVERIFY | PKCS7_NOINTERN) != 1) {
    fail(file, "its signature does not verify against the CA certificate: the document was changed after "
               "it was signed, or signed by another CA (" + opensslReason("verification failed") + ")");
  }
  char* data = nullptr;
  const long n = BIO_get_mem_data(out.get(), &data);
  return std::string(data, static_cast<std::size_t>(n));
}

}  // namespace

std::string securityIdentityFor(const std::string& node_name, const std::string& explicit_identity) {
  if (!explicit_identity.empty()) return explicit_identity;
  static const std::map<std::string, std::string> kByNode{
      {"rimp-sim", "sim"},           {"rimp-reactive", "reactive"}, {"rimp-symbolic", "symbolic"},
      {"rimp-informative", "informative"}, {"rimp-record", "record"}, {"rimp-monitor", "observer"},
      {"rimp-wait", "observer"},     {"rimp-echo", "observer"},     {"rimp-topics", "observer"},
      {"rimp-pub", "observer"}};
  const auto it = kByNode.find(node_name);
  return it == kByNode.end() ? std::string() : it->second;
}

SecurityFiles securityFiles(const std::string& dir, const std::string& identity) {
  SecurityFiles f;
  f.identity = identity;
  f.ca = dir + "/ca.pem";
  f.governance = dir + "/governance.smime";
  f.certificate = dir + "/" + identity + "/cert.pem";
  f.private_key = dir + "/" + identity + "/key.pem";
  f.permissions = dir + "/" + identity + "/permissions.smime";
  return f;
}

void checkSecurityFiles(const SecurityFiles& f) {
  ERR_clear_error();
  const Cert ca = readCertificate(f.ca);
  const Cert cert = readCertificate(f.certificate);
  {
    Key ca_key(X509_get_pubkey(ca.get()));
    if (!ca_key || X509_verify(cert.get(), ca_key.get()) != 1) {
      fail(f.certificate, "not signed by the CA " + f.ca + " (" + opensslReason("signature mismatch") + ")");
    }
  }
  if (X509_cmp_current_time(X509_get0_notBefore(cert.get())) >= 0) fail(f.certificate, "not valid yet");
  if (X509_cmp_current_time(X509_get0_notAfter(cert.get())) <= 0) fail(f.certificate, "expired");
  {
    Bio bio = openFile(f.private_key);
    Key key(PEM_read_bio_PrivateKey(bio.get(), nullptr, nullptr, nullptr));
    if (!key) fail(f.private_key, "not a PEM private key (" + opensslReason("no key found") + ")");
    if (X509_check_private_key(cert.get(), key.get()) != 1) {
      fail(f.private_key, "not the key of " + f.certificate);
    }
  }
  const std::string governance = verifiedContent(f.governance, ca.get());
  if (governance.find("<domain_access_rules>") == std::string::npos) {
    fail(f.governance, "signed, but holds no <domain_access_rules>");
  }
  const std::string permissions = verifiedContent(f.permissions, ca.get());
  const std::string subject = subjectOf(cert.get());
  if (permissions.find("<subject_name>" + subject + "</subject_name>") == std::string::npos) {
    fail(f.permissions, "grants nothing to " + subject + ", the subject of " + f.certificate);
  }
  ERR_clear_error();
}

}  // namespace rimp::dds
