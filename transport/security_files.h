// The DDS-Security artefacts one participant needs, checked before the DDS
// vendor sees them, so that a missing or tampered file stops a process with one
// line naming it (Fast DDS and Cyclone DDS say only that the participant was
// not created).
// Not real-time safe.
#pragma once

#include <string>

namespace hilnet {

// Throws std::runtime_error "security: FILE: PROBLEM" for the first of
// DIR/ca.cert.pem, DIR/governance.p7s, DIR/IDENTITY.{cert,key}.pem and
// DIR/IDENTITY.permissions.p7s that is missing, unreadable, not signed by
// the CA (certificate, governance, permissions) or not the certificate's key.
void verify_security_files(const std::string& dir, const std::string& identity);

// DIR/governance.p7s's text, once its signature verifies against
// DIR/ca.cert.pem (throws as above otherwise).
std::string verified_governance(const std::string& dir);

}  // namespace hilnet
