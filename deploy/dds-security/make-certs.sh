#!/usr/bin/env bash
# Makes the DDS Security files of a Furrow fleet (furrowd --dds-security DIR, furrow-agent
# --dds-security DIR) with the openssl command line:
#   identity_ca.cert.pem       identity CA (ECDSA prime256v1), signs every participant's identity
#   permissions_ca.cert.pem    permissions CA (ECDSA prime256v1), signs the two documents
#   furrowd.{cert,key}.pem     identity CN=furrowd
#   robot.<id>.{cert,key}.pem  identity CN=robot.<id>, one per robot id given
#   governance.xml / .p7s      the domain rules, and their S/MIME signed form that DDS reads
#   permissions.xml / .p7s     one grant per identity, and their S/MIME signed form
#   ca/*.key.pem               the CAs' private keys: keep them on the machine that makes certs
#   identity_ca.crl.pem        revoked identities, written by `furrowd robot revoke` (not here)
# A robot needs only the two CA certificates, the two .p7s documents and its own cert and key.
# `furrowd robot enroll ID` adds one robot to such a folder later, `furrowd robot revoke ID`
# removes one.
#
# Usage: make-certs.sh [--force] [--days N] DIR ROBOT_ID...
# A DIR that already holds these files is refused (exit 1) unless --force is given, which replaces
# all of them: every robot then needs its new files. Exit 2 on bad usage.
set -euo pipefail

usage() {
  echo "usage: $0 [--force] [--days N] DIR ROBOT_ID..." >&2
  echo "  --days N  validity of the identity certificates and of the grants (default 365)" >&2
  exit 2
}

force=0
days=365
while [ $# -gt 0 ]; do
  case "$1" in
    --force) force=1; shift ;;
    --days) [ $# -ge 2 ] || usage; days="$2"; shift 2 ;;
    --help|-h) usage ;;
    --*) echo "make-certs: unknown option $1" >&2; usage ;;
    *) break ;;
  esac
done
[ $# -ge 2 ] || usage
[[ "$days" =~ ^[1-9][0-9]{0,4}$ ]] || { echo "make-certs: --days must be 1..99999" >&2; exit 2; }
dir="$1"
shift
robots=("$@")
# The rules of furrow's robot ids (dds/src/participant.cc ValidateRobotId): they go into
# partition names, where '*', '?' and '[' are wildcards, and into XML.
for id in "${robots[@]}"; do
  if ! [[ "$id" =~ ^[A-Za-z0-9._-]{1,64}$ ]]; then
    echo "make-certs: robot id '$id' may hold only letters, digits, '-', '_' and '.' (1 to 64)" >&2
    exit 2
  fi
done
command -v openssl >/dev/null || { echo "make-certs: the openssl command is missing" >&2; exit 1; }

mkdir -p "$dir"
if [ -e "$dir/identity_ca.cert.pem" ] || [ -e "$dir/permissions_ca.cert.pem" ] || [ -d "$dir/ca" ]; then
  if [ "$force" -ne 1 ]; then
    echo "make-certs: $dir already holds DDS security files; pass --force to replace all of them" >&2
    exit 1
  fi
  echo "make-certs: --force: replacing every DDS security file in $dir"
  rm -rf "$dir/ca"
  rm -f "$dir"/*.cert.pem "$dir"/*.key.pem "$dir"/*.crl.pem "$dir"/governance.xml \
    "$dir"/governance.p7s "$dir"/permissions.xml "$dir"/permissions.p7s
fi
mkdir -m 700 "$dir/ca"
umask 077  # private keys readable by their owner only
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT

new_key() {  # FILE: a fresh ECDSA prime256v1 private key
  openssl genpkey -algorithm EC -pkeyopt ec_paramgen_curve:prime256v1 -out "$1" 2>/dev/null
}

# A self-signed CA, valid 10 years. digitalSignature too: the permissions CA signs the documents
# itself, and Fast DDS's S/MIME check (OpenSSL's PKCS7_verify) refuses a signer without it.
new_ca() {  # NAME CN
  new_key "$dir/ca/$1.key.pem"
  openssl req -x509 -new -sha256 -key "$dir/ca/$1.key.pem" -subj "/CN=$2" -days 3650 \
    -addext "basicConstraints=critical,CA:TRUE" \
    -addext "keyUsage=critical,keyCertSign,cRLSign,digitalSignature" \
    -out "$dir/$1.cert.pem"
}

new_identity() {  # CN: key and certificate CN=<CN>, signed by the identity CA
  new_key "$dir/$1.key.pem"
  openssl req -new -sha256 -key "$dir/$1.key.pem" -subj "/CN=$1" -out "$tmp/$1.csr"
  printf '%s\n' "basicConstraints=critical,CA:FALSE" \
    "keyUsage=critical,digitalSignature,keyAgreement" >"$tmp/ext.cnf"
  openssl x509 -req -sha256 -in "$tmp/$1.csr" -CA "$dir/identity_ca.cert.pem" \
    -CAkey "$dir/ca/identity_ca.key.pem" -set_serial "0x$(openssl rand -hex 16)" -days "$days" \
    -extfile "$tmp/ext.cnf" -out "$dir/$1.cert.pem" 2>/dev/null
}

sign() {  # NAME: NAME.xml -> NAME.p7s, S/MIME signed by the permissions CA
  openssl smime -sign -text -in "$dir/$1.xml" -out "$dir/$1.p7s" \
    -signer "$dir/permissions_ca.cert.pem" -inkey "$dir/ca/permissions_ca.key.pem"
}

new_ca identity_ca "Furrow identity CA"
new_ca permissions_ca "Furrow permissions CA"
new_identity furrowd
for id in "${robots[@]}"; do new_identity "robot.$id"; done
# Certificates are public; the .p7s documents too (every participant sends its permissions).
chmod 644 "$dir"/*.cert.pem

# Every DDS domain furrow accepts (0..232), so that a fleet may move domains with the same files.
domains='<domains><id_range><min>0</min><max>232</max></id_range></domains>'

# Governance: only authenticated participants that hold a grant join; discovery, liveliness and
# every RTPS message are encrypted; every topic needs a grant to be read or written, and its
# data and metadata are encrypted.
cat >"$dir/governance.xml" <<EOF
<?xml version="1.0" encoding="UTF-8"?>
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
     xsi:noNamespaceSchemaLocation="http://www.omg.org/spec/DDS-SECURITY/20170901/omg_shared_ca_governance.xsd">
  <domain_access_rules>
    <domain_rule>
      $domains
      <allow_unauthenticated_participants>false</allow_unauthenticated_participants>
      <enable_join_access_control>true</enable_join_access_control>
      <discovery_protection_kind>ENCRYPT</discovery_protection_kind>
      <liveliness_protection_kind>ENCRYPT</liveliness_protection_kind>
      <rtps_protection_kind>ENCRYPT</rtps_protection_kind>
      <topic_access_rules>
        <topic_rule>
          <topic_expression>*</topic_expression>
          <enable_discovery_protection>true</enable_discovery_protection>
          <enable_liveliness_protection>true</enable_liveliness_protection>
          <enable_read_access_control>true</enable_read_access_control>
          <enable_write_access_control>true</enable_write_access_control>
          <metadata_protection_kind>ENCRYPT</metadata_protection_kind>
          <data_protection_kind>ENCRYPT</data_protection_kind>
        </topic_rule>
      </topic_access_rules>
    </domain_rule>
  </domain_access_rules>
</dds>
EOF

# Permissions: one grant per identity. Access Permissions checks every partition of a reader or
# writer against the <partitions> of the rule that names its topic, and the partition names are
# fnmatch patterns: furrowd's "robot.*" covers every robot's partition (and its own readers'
# literal "robot.*"); a robot's grant names only its own partition.
not_before="$(date -u -d '-1 day' +%Y-%m-%dT%H:%M:%S)"
not_after="$(date -u -d "+$days days" +%Y-%m-%dT%H:%M:%S)"
# `furrowd robot enroll` writes a robot's grant in this same form (dds/src/robot_certificates.cc).
grant() {  # NAME PARTITION PUBLISHED_TOPICS SUBSCRIBED_TOPICS
  local pub="" sub="" t
  for t in $3; do pub+="<topic>$t</topic>"; done
  for t in $4; do sub+="<topic>$t</topic>"; done
  cat <<EOF
    <grant name="$1">
      <subject_name>CN=$1</subject_name>
      <validity><not_before>$not_before</not_before><not_after>$not_after</not_after></validity>
      <allow_rule>
        $domains
        <publish><topics>$pub</topics><partitions><partition>$2</partition></partitions></publish>
        <subscribe><topics>$sub</topics><partitions><partition>$2</partition></partitions></subscribe>
      </allow_rule>
      <default>DENY</default>
    </grant>
EOF
}
orders="furrow/missions furrow/commands furrow/telemetry_acks"  # furrowd -> robot
reports="furrow/robot_state furrow/telemetry"                   # robot -> furrowd
{
  cat <<EOF
<?xml version="1.0" encoding="UTF-8"?>
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
     xsi:noNamespaceSchemaLocation="http://www.omg.org/spec/DDS-SECURITY/20170901/omg_shared_ca_permissions.xsd">
  <permissions>
EOF
  grant furrowd 'robot.*' "$orders" "$reports"
  for id in "${robots[@]}"; do grant "robot.$id" "robot.$id" "$reports" "$orders"; done
  cat <<EOF
  </permissions>
</dds>
EOF
} >"$dir/permissions.xml"
chmod 644 "$dir/governance.xml" "$dir/permissions.xml"

sign governance
sign permissions
chmod 644 "$dir/governance.p7s" "$dir/permissions.p7s"

# Check as the DDS plugins will: every identity chains to the identity CA, and both documents
# verify against the permissions CA.
for cert in "$dir"/furrowd.cert.pem "$dir"/robot.*.cert.pem; do
  openssl verify -CAfile "$dir/identity_ca.cert.pem" "$cert" >/dev/null
done
for doc in governance permissions; do
  openssl smime -verify -text -in "$dir/$doc.p7s" -CAfile "$dir/permissions_ca.cert.pem" \
    -out /dev/null 2>/dev/null || { echo "make-certs: $doc.p7s does not verify" >&2; exit 1; }
done
echo "make-certs: wrote $dir: identities furrowd$(printf ' robot.%s' "${robots[@]}"), valid $days days"
