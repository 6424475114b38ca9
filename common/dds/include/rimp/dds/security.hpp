// The secure profile's files (DDS Security: PKI-DH authentication, AES-GCM-GMAC crypto,
// Access-Permissions), as deploy/security/make_pki.sh lays them out:
//   DIR/ca.pem, DIR/governance.smime, DIR/<identity>/{cert.pem,key.pem,permissions.smime}
// Fast DDS's own refusal of a bad file is one line in its log and a null participant; these
// checks run first so the process says which file is wrong and why.
#pragma once

#include <string>

namespace rimp::dds {

struct SecurityFiles {
  std::string identity;
  std::string ca;           // identity CA and permissions CA
  std::string governance;   // signed governance document
  std::string certificate;  // the identity's certificate, signed by the CA
  std::string private_key;  // the identity's key
  std::string permissions;  // the identity's signed permissions
};

/// The identity a node uses: `explicit_identity` (RIMP_SECURITY_IDENTITY) when not empty,
/// else by node name: rimp-sim -> sim, rimp-reactive -> reactive, rimp-symbolic -> symbolic,
/// rimp-informative -> informative, rimp-record -> record, the rimp CLI's other tools
/// (rimp-monitor, -wait, -echo, -topics, -pub) -> observer. Empty for any other name.
std::string securityIdentityFor(const std::string& node_name, const std::string& explicit_identity);

SecurityFiles securityFiles(const std::string& dir, const std::string& identity);

/// Throws DdsError naming the file and what is wrong with it: missing or unreadable, not PEM,
/// a certificate not signed by the CA or out of its validity, a key that is not the
/// certificate's, a document whose S/MIME signature does not verify against the CA (changed
/// after signing, or signed by another CA), permissions that grant nothing to the certificate's
/// subject.
void checkSecurityFiles(const SecurityFiles& files);

}  // namespace rimp::dds
