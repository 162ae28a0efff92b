// Robot enrollment and revocation with libcrypto (OpenSSL 3): the certificate, the grant and its
// S/MIME signature, and the revocation list, as make-certs.sh makes them with the openssl tool.
#include "dds/robot_certificates.h"

#include <fcntl.h>
#include <openssl/bn.h>
#include <openssl/err.h>
#include <openssl/evp.h>
#include <openssl/pem.h>
#include <openssl/pkcs7.h>
#include <openssl/rand.h>
#include <openssl/x509.h>
#include <openssl/x509v3.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <memory>
#include <sstream>
#include <string_view>
#include <vector>

#include "dds_common.h"

namespace furrow::fleet {
namespace {

template <auto Free>
struct Deleter {
  template <typename T>
  void operator()(T* p) const {
    Free(p);
  }
};
using BioPtr = std::unique_ptr<BIO, Deleter<BIO_free_all>>;
using X509Ptr = std::unique_ptr<X509, Deleter<X509_free>>;
using CrlPtr = std::unique_ptr<X509_CRL, Deleter<X509_CRL_free>>;
using KeyPtr = std::unique_ptr<EVP_PKEY, Deleter<EVP_PKEY_free>>;
using Pkcs7Ptr = std::unique_ptr<PKCS7, Deleter<PKCS7_free>>;
using IntegerPtr = std::unique_ptr<ASN1_INTEGER, Deleter<ASN1_INTEGER_free>>;
using TimePtr = std::unique_ptr<ASN1_TIME, Deleter<ASN1_TIME_free>>;
using NamePtr = std::unique_ptr<X509_NAME, Deleter<X509_NAME_free>>;
using ExtensionPtr = std::unique_ptr<X509_EXTENSION, Deleter<X509_EXTENSION_free>>;

constexpr char kIdentityCaCert[] = "identity_ca.cert.pem";
constexpr char kIdentityCaKey[] = "ca/identity_ca.key.pem";
constexpr char kPermissionsCaCert[] = "permissions_ca.cert.pem";
constexpr char kPermissionsCaKey[] = "ca/permissions_ca.key.pem";
constexpr char kPermissionsXml[] = "permissions.xml";
constexpr char kPermissionsP7s[] = "permissions.p7s";
constexpr char kGrantsEnd[] = "  </permissions>";
// Grants start valid a day early, as make-certs.sh's: a robot whose clock is slightly behind
// must not see its new grant as not yet valid.
constexpr long kBackdateS = 24 * 3600;
constexpr int kSerialBytes = 16;

Status OpenSslError(const std::string& what) {
  const unsigned long code = ERR_get_error();
  ERR_clear_error();
  char text[256] = "unknown error";
  if (code != 0) ERR_error_string_n(code, text, sizeof text);
  return Status::Internal(what + ": " + text);
}

std::string Path(const std::string& dir, const std::string& name) {
  return (std::filesystem::path(dir) / name).string();
}

StatusOr<std::string> ReadFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return Status::NotFound("cannot read " + path);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

// Writes `path` whole or not at all: a temporary file in the same folder, renamed over it.
Status WriteFile(const std::string& path, const std::string& content, mode_t mode) {
  const std::string temporary = path + ".tmp";
  ::unlink(temporary.c_str());
  const int fd = ::open(temporary.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, mode);
  if (fd < 0) return Status::Internal("cannot create " + temporary + ": " + std::strerror(errno));
  ::fchmod(fd, mode);  // the mode whatever the umask (furrowd's is 0077): certificates are public
  size_t written = 0;
  while (written < content.size()) {
    const ssize_t n = ::write(fd, content.data() + written, content.size() - written);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) break;
    written += static_cast<size_t>(n);
  }
  const bool complete = written == content.size() && ::fsync(fd) == 0;
  ::close(fd);
  if (!complete || ::rename(temporary.c_str(), path.c_str()) != 0) {
    const std::string error = std::strerror(errno);
    ::unlink(temporary.c_str());
    return Status::Internal("cannot write " + path + ": " + error);
  }
  return Status::Ok();
}

BioPtr MemoryOf(const std::string& text) {
  return BioPtr(BIO_new_mem_buf(text.data(), static_cast<int>(text.size())));
}

std::string TextOf(BIO* bio) {
  char* data = nullptr;
  const long size = BIO_get_mem_data(bio, &data);
  return std::string(data, static_cast<size_t>(size));
}

// A PEM object of `path`; kNotFound when the file is missing, kInvalidArgument when it holds
// no such object.
template <typename Ptr, typename Read>
StatusOr<Ptr> LoadPem(const std::string& path, const char* what, Read read) {
  StatusOr<std::string> text = ReadFile(path);
  if (!text.ok()) return text.status();
  BioPtr bio = MemoryOf(*text);
  Ptr object(read(bio.get(), nullptr, nullptr, nullptr));
  if (!object) {
    ERR_clear_error();
    return Status::InvalidArgument(path + " is not a PEM " + what);
  }
  return object;
}

StatusOr<X509Ptr> LoadCert(const std::string& path) {
  return LoadPem<X509Ptr>(path, "certificate", PEM_read_bio_X509);
}

// The CA material of one of the folder's two CAs.
struct Ca {
  X509Ptr cert;
  KeyPtr key;
};

StatusOr<Ca> LoadCa(const std::string& dir, const char* cert_name, const char* key_name) {
  Ca ca;
  StatusOr<X509Ptr> cert = LoadCert(Path(dir, cert_name));
  StatusOr<KeyPtr> key =
      LoadPem<KeyPtr>(Path(dir, key_name), "private key", PEM_read_bio_PrivateKey);
  for (const Status& st : {cert.status(), key.status()}) {
    if (!st.ok()) {
      return Status::InvalidArgument("DDS security folder " + dir + ": " + st.message() +
                                     " (a folder made by deploy/dds-security/make-certs.sh "
                                     "holds both CAs and their keys in ca/)");
    }
  }
  ca.cert = std::move(cert).value();
  ca.key = std::move(key).value();
  if (X509_check_private_key(ca.cert.get(), ca.key.get()) != 1) {
    ERR_clear_error();
    return Status::InvalidArgument("DDS security folder " + dir + ": " + key_name +
                                   " is not the key of " + cert_name);
  }
  return ca;
}

std::string IsoTime(const ASN1_TIME* time) {
  struct tm parts {};
  if (ASN1_TIME_to_tm(time, &parts) != 1) return "";
  char text[32];
  std::strftime(text, sizeof text, "%Y-%m-%dT%H:%M:%SZ", &parts);
  return text;
}

// "YYYY-MM-DDTHH:MM:SS" UTC, the form of the grants' validity.
std::string GrantTime(std::time_t at) {
  struct tm parts {};
  gmtime_r(&at, &parts);
  char text[32];
  std::strftime(text, sizeof text, "%Y-%m-%dT%H:%M:%S", &parts);
  return text;
}

StatusOr<std::string> PemOf(int (*write)(BIO*, const void*), const void* object) {
  BioPtr bio(BIO_new(BIO_s_mem()));
  if (!bio || write(bio.get(), object) != 1) return OpenSslError("cannot encode PEM");
  return TextOf(bio.get());
}

int WriteCert(BIO* bio, const void* cert) {
  return PEM_write_bio_X509(bio, static_cast<const X509*>(cert));
}
int WriteCrl(BIO* bio, const void* crl) {
  return PEM_write_bio_X509_CRL(bio, static_cast<const X509_CRL*>(crl));
}
int WriteKey(BIO* bio, const void* key) {
  return PEM_write_bio_PrivateKey(bio, static_cast<const EVP_PKEY*>(key), nullptr, nullptr, 0,
                                  nullptr, nullptr);
}

StatusOr<IntegerPtr> RandomSerial() {
  unsigned char bytes[kSerialBytes];
  if (RAND_bytes(bytes, sizeof bytes) != 1) return OpenSslError("no random serial");
  bytes[0] &= 0x7f;  // a positive INTEGER
  bytes[0] |= 0x40;  // and always kSerialBytes long
  std::unique_ptr<BIGNUM, Deleter<BN_free>> number(BN_bin2bn(bytes, sizeof bytes, nullptr));
  IntegerPtr serial(number ? BN_to_ASN1_INTEGER(number.get(), nullptr) : nullptr);
  if (!serial) return OpenSslError("no random serial");
  return serial;
}

Status AddExtension(X509* cert, X509V3_CTX* context, int nid, const char* value) {
  ExtensionPtr extension(X509V3_EXT_conf_nid(nullptr, context, nid, value));
  if (!extension || X509_add_ext(cert, extension.get(), -1) != 1) {
    return OpenSslError(std::string("cannot add extension ") + value);
  }
  return Status::Ok();
}

// An identity certificate CN=<identity> for `key`, as make-certs.sh's new_identity makes one.
StatusOr<X509Ptr> IssueIdentity(const Ca& ca, const std::string& identity, EVP_PKEY* key,
                                int days) {
  X509Ptr cert(X509_new());
  NamePtr subject(X509_NAME_new());
  StatusOr<IntegerPtr> serial = RandomSerial();
  if (!serial.ok()) return serial.status();
  if (!cert || !subject || X509_set_version(cert.get(), 2) != 1 ||
      X509_set_serialNumber(cert.get(), serial->get()) != 1 ||
      X509_set_issuer_name(cert.get(), X509_get_subject_name(ca.cert.get())) != 1 ||
      X509_NAME_add_entry_by_txt(subject.get(), "CN", MBSTRING_ASC,
                                 reinterpret_cast<const unsigned char*>(identity.c_str()), -1, -1,
                                 0) != 1 ||
      X509_set_subject_name(cert.get(), subject.get()) != 1 ||
      X509_gmtime_adj(X509_getm_notBefore(cert.get()), 0) == nullptr ||
      X509_time_adj_ex(X509_getm_notAfter(cert.get()), days, 0, nullptr) == nullptr ||
      X509_set_pubkey(cert.get(), key) != 1) {
    return OpenSslError("cannot build the certificate of " + identity);
  }
  X509V3_CTX context;
  X509V3_set_ctx_nodb(&context);
  X509V3_set_ctx(&context, ca.cert.get(), cert.get(), nullptr, nullptr, 0);
  for (auto [nid, value] : {std::pair{NID_basic_constraints, "critical,CA:FALSE"},
                            std::pair{NID_key_usage, "critical,digitalSignature,keyAgreement"}}) {
    if (Status st = AddExtension(cert.get(), &context, nid, value); !st.ok()) return st;
  }
  if (X509_sign(cert.get(), ca.key.get(), EVP_sha256()) <= 0) {
    return OpenSslError("cannot sign the certificate of " + identity);
  }
  return cert;
}

// The grant of robot `robot_id`: what make-certs.sh's grant() writes for a robot (the two must
// change together; the topic names here are the fleet link's own).
std::string RobotGrant(const std::string& robot_id, int days) {
  const std::string identity = internal::RobotPartition(robot_id);
  const std::time_t now = std::time(nullptr);
  auto topics = [](std::initializer_list<const char*> names) {
    std::string xml = "<topics>";
    for (const char* name : names) xml += std::string("<topic>") + name + "</topic>";
    return xml + "</topics>";
  };
  const std::string partitions = "<partitions><partition>" + identity + "</partition></partitions>";
  std::ostringstream grant;
  grant << "    <grant name=\"" << identity << "\">\n"
        << "      <subject_name>CN=" << identity << "</subject_name>\n"
        << "      <validity><not_before>" << GrantTime(now - kBackdateS)
        << "</not_before><not_after>" << GrantTime(now + std::time_t{days} * 24 * 3600)
        << "</not_after></validity>\n"
        << "      <allow_rule>\n"
        << "        <domains><id_range><min>0</min><max>232</max></id_range></domains>\n"
        << "        <publish>" << topics({internal::kStateTopic, internal::kTelemetryTopic})
        << partitions << "</publish>\n"
        << "        <subscribe>"
        << topics({internal::kMissionTopic, internal::kCommandTopic, internal::kAckTopic})
        << partitions << "</subscribe>\n"
        << "      </allow_rule>\n"
        << "      <default>DENY</default>\n"
        << "    </grant>\n";
  return grant.str();
}

// Where the grant of `identity` is in `xml`: [begin, end) covering its whole lines, or npos.
std::pair<size_t, size_t> FindGrant(const std::string& xml, const std::string& identity) {
  const size_t open = xml.find("<grant name=\"" + identity + "\">");
  if (open == std::string::npos) return {std::string::npos, std::string::npos};
  const std::string close = "</grant>\n";
  const size_t end = xml.find(close, open);
  if (end == std::string::npos) return {std::string::npos, std::string::npos};
  const size_t line = xml.rfind('\n', open);
  return {line == std::string::npos ? 0 : line + 1, end + close.size()};
}

std::string WithoutGrant(std::string xml, const std::string& identity) {
  auto [begin, end] = FindGrant(xml, identity);
  if (begin != std::string::npos) xml.erase(begin, end - begin);
  return xml;
}

// permissions.xml S/MIME signed by the permissions CA, as `openssl smime -sign -text` does.
StatusOr<std::string> SignPermissions(const Ca& ca, const std::string& xml) {
  constexpr int kFlags = PKCS7_DETACHED | PKCS7_TEXT | PKCS7_STREAM;
  BioPtr in = MemoryOf(xml);
  Pkcs7Ptr signature(PKCS7_sign(ca.cert.get(), ca.key.get(), nullptr, in.get(), kFlags));
  BioPtr out(BIO_new(BIO_s_mem()));
  if (!signature || !out || SMIME_write_PKCS7(out.get(), signature.get(), in.get(), kFlags) != 1) {
    return OpenSslError("cannot sign " + std::string(kPermissionsXml));
  }
  return TextOf(out.get());
}

Status WritePermissions(const std::string& dir, const Ca& ca, const std::string& xml) {
  StatusOr<std::string> signed_xml = SignPermissions(ca, xml);
  if (!signed_xml.ok()) return signed_xml.status();
  if (Status st = WriteFile(Path(dir, kPermissionsXml), xml, 0644); !st.ok()) return st;
  return WriteFile(Path(dir, kPermissionsP7s), *signed_xml, 0644);
}

// The identity CA's revocation list with `serial` added (the list is made when there is none).
StatusOr<CrlPtr> CrlWith(const std::string& dir, const Ca& ca, const ASN1_INTEGER* serial) {
  CrlPtr crl(X509_CRL_new());
  TimePtr now(ASN1_TIME_adj(nullptr, std::time(nullptr), 0, 0));
  TimePtr this_update(ASN1_TIME_adj(nullptr, std::time(nullptr), 0, -kBackdateS));
  if (!crl || !now || !this_update || X509_CRL_set_version(crl.get(), 1) != 1 ||
      X509_CRL_set_issuer_name(crl.get(), X509_get_subject_name(ca.cert.get())) != 1 ||
      X509_CRL_set1_lastUpdate(crl.get(), this_update.get()) != 1 ||
      // Valid as long as the CA: an expired list would make every certificate fail.
      X509_CRL_set1_nextUpdate(crl.get(), X509_get0_notAfter(ca.cert.get())) != 1) {
    return OpenSslError("cannot build the revocation list");
  }
  std::vector<X509_REVOKED*> revoked;
  StatusOr<CrlPtr> old =
      LoadPem<CrlPtr>(Path(dir, kIdentityCrlFile), "revocation list", PEM_read_bio_X509_CRL);
  if (old.ok()) {
    KeyPtr ca_public(X509_get_pubkey(ca.cert.get()));
    if (X509_CRL_verify(old->get(), ca_public.get()) != 1) {
      ERR_clear_error();
      return Status::InvalidArgument(Path(dir, kIdentityCrlFile) +
                                     " is not signed by the folder's identity CA");
    }
    STACK_OF(X509_REVOKED)* entries = X509_CRL_get_REVOKED(old->get());
    for (int i = 0; i < sk_X509_REVOKED_num(entries); ++i) {
      X509_REVOKED* entry = sk_X509_REVOKED_value(entries, i);
      if (ASN1_INTEGER_cmp(X509_REVOKED_get0_serialNumber(entry), serial) == 0) continue;
      revoked.push_back(X509_REVOKED_dup(entry));
    }
  } else if (old.status().code() != StatusCode::kNotFound) {
    return old.status();
  }
  X509_REVOKED* entry = X509_REVOKED_new();
  IntegerPtr entry_serial(ASN1_INTEGER_dup(serial));  // the setter takes a mutable one (copies)
  if (entry == nullptr || !entry_serial ||
      X509_REVOKED_set_serialNumber(entry, entry_serial.get()) != 1 ||
      X509_REVOKED_set_revocationDate(entry, now.get()) != 1) {
    X509_REVOKED_free(entry);
    entry = nullptr;
  }
  revoked.push_back(entry);
  bool complete = true;
  for (X509_REVOKED* r : revoked) {  // the list owns each entry added
    complete = complete && r != nullptr && X509_CRL_add0_revoked(crl.get(), r) == 1;
    if (!complete) X509_REVOKED_free(r);
  }
  if (!complete || X509_CRL_sort(crl.get()) != 1 ||
      X509_CRL_sign(crl.get(), ca.key.get(), EVP_sha256()) <= 0) {
    return OpenSslError("cannot sign the revocation list");
  }
  return crl;
}

std::string SerialHex(const ASN1_INTEGER* serial) {
  std::unique_ptr<BIGNUM, Deleter<BN_free>> number(ASN1_INTEGER_to_BN(serial, nullptr));
  char* hex = number ? BN_bn2hex(number.get()) : nullptr;
  std::string text = hex == nullptr ? "" : hex;
  OPENSSL_free(hex);
  return text;
}

// Puts the certificate of `identity` on the revocation list; returns its serial.
StatusOr<std::string> RevokeCertificate(const std::string& dir, const Ca& identity_ca,
                                        const std::string& identity) {
  StatusOr<X509Ptr> cert = LoadCert(Path(dir, identity + ".cert.pem"));
  if (!cert.ok()) return cert.status();
  const ASN1_INTEGER* serial = X509_get0_serialNumber(cert->get());
  StatusOr<CrlPtr> crl = CrlWith(dir, identity_ca, serial);
  if (!crl.ok()) return crl.status();
  StatusOr<std::string> pem = PemOf(WriteCrl, crl->get());
  if (!pem.ok()) return pem.status();
  if (Status st = WriteFile(Path(dir, kIdentityCrlFile), *pem, 0644); !st.ok()) return st;
  return SerialHex(serial);
}

struct FolderCas {
  Ca identity;
  Ca permissions;
  std::string permissions_xml;
};

StatusOr<FolderCas> LoadFolder(const std::string& dir) {
  StatusOr<Ca> identity = LoadCa(dir, kIdentityCaCert, kIdentityCaKey);
  if (!identity.ok()) return identity.status();
  StatusOr<Ca> permissions = LoadCa(dir, kPermissionsCaCert, kPermissionsCaKey);
  if (!permissions.ok()) return permissions.status();
  StatusOr<std::string> xml = ReadFile(Path(dir, kPermissionsXml));
  if (!xml.ok() || xml->find(kGrantsEnd) == std::string::npos) {
    return Status::InvalidArgument("DDS security folder " + dir + ": no " + kPermissionsXml +
                                   " of deploy/dds-security/make-certs.sh's form");
  }
  return FolderCas{std::move(identity).value(), std::move(permissions).value(),
                   std::move(xml).value()};
}

}  // namespace

StatusOr<EnrolledRobot> EnrollRobot(const std::string& security_dir, const std::string& robot_id,
                                    const EnrollOptions& options) {
  if (Status st = internal::ValidateRobotId(robot_id); !st.ok()) return st;
  if (options.days < 1 || options.days > kMaxEnrollDays) {
    return Status::InvalidArgument("--days must be in 1.." + std::to_string(kMaxEnrollDays));
  }
  StatusOr<FolderCas> folder = LoadFolder(security_dir);
  if (!folder.ok()) return folder.status();
  EnrolledRobot enrolled;
  enrolled.identity = internal::RobotPartition(robot_id);
  const std::string cert_path = Path(security_dir, enrolled.identity + ".cert.pem");
  std::error_code ec;
  const bool has_cert = std::filesystem::exists(cert_path, ec);
  const bool has_grant =
      FindGrant(folder->permissions_xml, enrolled.identity).first != std::string::npos;
  if ((has_cert || has_grant) && !options.force) {
    return Status::InvalidArgument("robot " + robot_id + " is already enrolled in " + security_dir +
                                   " (" +
                                   (has_cert ? enrolled.identity + ".cert.pem" : "its grant") +
                                   "); --force revokes that certificate and issues a new one");
  }
  if (has_cert) {
    StatusOr<std::string> serial =
        RevokeCertificate(security_dir, folder->identity, enrolled.identity);
    if (!serial.ok()) return serial.status();
    enrolled.replaced = true;
  }

  KeyPtr key(EVP_PKEY_Q_keygen(nullptr, nullptr, "EC", "P-256"));
  if (!key) return OpenSslError("cannot make an ECDSA P-256 key");
  StatusOr<X509Ptr> cert =
      IssueIdentity(folder->identity, enrolled.identity, key.get(), options.days);
  if (!cert.ok()) return cert.status();
  StatusOr<std::string> key_pem = PemOf(WriteKey, key.get());
  StatusOr<std::string> cert_pem = PemOf(WriteCert, cert->get());
  if (!key_pem.ok()) return key_pem.status();
  if (!cert_pem.ok()) return cert_pem.status();
  std::string xml = WithoutGrant(folder->permissions_xml, enrolled.identity);
  xml.insert(xml.find(kGrantsEnd), RobotGrant(robot_id, options.days));
  // The grant before the certificate: a robot with a certificate but no grant would be refused.
  if (Status st = WritePermissions(security_dir, folder->permissions, xml); !st.ok()) return st;
  if (Status st = WriteFile(Path(security_dir, enrolled.identity + ".key.pem"), *key_pem, 0600);
      !st.ok()) {
    return st;
  }
  if (Status st = WriteFile(cert_path, *cert_pem, 0644); !st.ok()) return st;
  enrolled.not_after = IsoTime(X509_get0_notAfter(cert->get()));
  return enrolled;
}

StatusOr<RevokedRobot> RevokeRobot(const std::string& security_dir, const std::string& robot_id) {
  if (Status st = internal::ValidateRobotId(robot_id); !st.ok()) return st;
  StatusOr<FolderCas> folder = LoadFolder(security_dir);
  if (!folder.ok()) return folder.status();
  RevokedRobot revoked;
  revoked.identity = internal::RobotPartition(robot_id);
  const std::string cert_path = Path(security_dir, revoked.identity + ".cert.pem");
  std::error_code ec;
  if (!std::filesystem::exists(cert_path, ec)) {
    return Status::NotFound("robot " + robot_id + " has no certificate in " + security_dir + " (" +
                            revoked.identity + ".cert.pem): nothing to revoke");
  }
  // The revocation list first: it is what refuses the robot's own copies.
  StatusOr<std::string> serial =
      RevokeCertificate(security_dir, folder->identity, revoked.identity);
  if (!serial.ok()) return serial.status();
  revoked.serial_hex = *serial;
  const std::string xml = WithoutGrant(folder->permissions_xml, revoked.identity);
  if (Status st = WritePermissions(security_dir, folder->permissions, xml); !st.ok()) return st;
  std::filesystem::remove(Path(security_dir, revoked.identity + ".key.pem"), ec);
  std::filesystem::remove(cert_path, ec);
  if (ec) return Status::Internal("cannot delete " + cert_path + ": " + ec.message());
  return revoked;
}

StatusOr<std::string> RobotCertificateNotAfter(const std::string& security_dir,
                                               const std::string& robot_id) {
  if (Status st = internal::ValidateRobotId(robot_id); !st.ok()) return st;
  StatusOr<X509Ptr> cert =
      LoadCert(Path(security_dir, internal::RobotPartition(robot_id) + ".cert.pem"));
  if (!cert.ok()) return cert.status();
  return IsoTime(X509_get0_notAfter(cert->get()));
}

}  // namespace furrow::fleet
