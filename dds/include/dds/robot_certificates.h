// Robot certificates in a DDS Security folder (the layout of deploy/dds-security/make-certs.sh):
// enroll one robot, revoke one, and read a certificate's expiry, with the folder's CA keys.
//
// Contract:
//  - EnrollRobot() writes DIR/robot.<id>.key.pem (0600) and DIR/robot.<id>.cert.pem (CN=
//    robot.<id>, ECDSA P-256, signed by the identity CA, valid `days`), adds the robot's grant
//    (its own partition robot.<id>, the same topics as make-certs.sh) to DIR/permissions.xml and
//    re-signs DIR/permissions.p7s with the permissions CA. No other robot's key or certificate
//    changes, and the grants already signed stay valid, so other robots keep their copies.
//    kInvalidArgument: a bad robot id or `days`, a folder without the CA files, or a robot that
//    already has a certificate or grant (unless `force`: the old certificate is then revoked as
//    by RevokeRobot before the new one is written).
//  - RevokeRobot() adds the robot's certificate serial to the identity CA's revocation list
//    DIR/identity_ca.crl.pem (made on first use, signed by the identity CA, valid until the CA
//    expires), removes its grant and re-signs permissions.p7s, and deletes its key and
//    certificate. A participant given the list (CreateParticipant passes it when the file
//    exists) refuses that certificate in the PKI-DH handshake, so the robot cannot authenticate
//    even with the copies it kept; sessions authenticated before stay up until the participant
//    is recreated (FleetLink::Reload). kInvalidArgument: a bad robot id; kNotFound: no
//    certificate for the robot in the folder (nothing to revoke).
//  - RobotCertificateNotAfter() is the expiry of DIR/robot.<id>.cert.pem as ISO 8601 UTC
//    ("2027-03-01T12:00:00Z"); kNotFound when the file is missing, kInvalidArgument when it is
//    not a PEM certificate.
//  - Every file is replaced by rename, so a reader never sees half a file; a failure part-way
//    leaves the files already replaced (each consistent on its own) and says which step failed.
//  - Not thread-safe against another process changing the same folder at once.
#pragma once

#include <string>

#include "engine/status.h"

namespace furrow::fleet {

inline constexpr char kIdentityCrlFile[] = "identity_ca.crl.pem";
inline constexpr int kMaxEnrollDays = 99999;  // as make-certs.sh --days

struct EnrollOptions {
  int days = 365;  // validity of the certificate and of the grant, as make-certs.sh --days
  bool force = false;
};

struct EnrolledRobot {
  std::string identity;   // "robot.<id>"
  std::string not_after;  // ISO 8601 UTC
  bool replaced = false;  // force: an earlier certificate was revoked
};

StatusOr<EnrolledRobot> EnrollRobot(const std::string& security_dir, const std::string& robot_id,
                                    const EnrollOptions& options = {});

struct RevokedRobot {
  std::string identity;    // "robot.<id>"
  std::string serial_hex;  // the serial now on the revocation list
};

StatusOr<RevokedRobot> RevokeRobot(const std::string& security_dir, const std::string& robot_id);

StatusOr<std::string> RobotCertificateNotAfter(const std::string& security_dir,
                                               const std::string& robot_id);

}  // namespace furrow::fleet
