#!/usr/bin/env bash
# Creates a local certificate authority for one plant's DDS-Security domain,
# and its signed governance document (docs/security.md):
#   - only authenticated participants join (PKI-DH with this CA), and every
#     hilnet topic is read- and write-protected: a participant reads or writes
#     a topic only if its signed permissions say so (make_identity.sh ROLE);
#   - the rare topics (descriptor, plant status, controller status, control
#     requests) are encrypted and their submessages signed;
#   - the periodic topics (measurement, command) get PERIODIC protection:
#     none (access control only), origin (each submessage signed with origin
#     authentication: one AES-GMAC per receiver, with a key only that
#     receiver holds), rtps_origin (each whole RTPS message signed so), sign
#     (AES-GMAC of the payload, one key every reader holds) or encrypt
#     (AES-GCM of the payload);
#   - any other topic is denied to everyone.
#   deploy/security/make_ca.sh DIR [--periodic none|origin|rtps_origin|sign|encrypt]
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
umask 077  # the CA's key is never readable by others, not even for a moment
usage="usage: make_ca.sh DIR [--periodic none|origin|rtps_origin|sign|encrypt]"
dir="${1:?$usage}"
# The secured default (docs/security.md): what stops a forger on Cyclone DDS.
# hilnet run passes a scenario's own choice.
periodic=rtps_origin
if [ "$#" -ge 2 ]; then
  [ "$2" = "--periodic" ] && [ "$#" -eq 3 ] || { echo "make_ca.sh: $usage" >&2; exit 2; }
  periodic="$3"
fi
# PERIODIC's data (payload) kind, metadata (submessage) kind and RTPS (whole
# message) kind.
periodic_data=NONE periodic_metadata=NONE rtps_kind=NONE
case "$periodic" in
  none) ;;
  origin) periodic_metadata=SIGN_WITH_ORIGIN_AUTHENTICATION ;;
  rtps_origin) rtps_kind=SIGN_WITH_ORIGIN_AUTHENTICATION ;;
  sign) periodic_data=SIGN ;;
  encrypt) periodic_data=ENCRYPT ;;
  *) echo "make_ca.sh: --periodic $periodic: expected none, origin, rtps_origin, sign or encrypt" >&2; exit 2 ;;
esac
mkdir -p "$dir"
cd "$dir"
. "$here/private_dir.sh"
require_private_dir make_ca.sh "$dir"
# A key that is already there is not ours to reuse or overwrite: someone may
# have planted it (readable by others) for openssl to fill in.
[ ! -e ca.key.pem ] && [ ! -L ca.key.pem ] || {
  echo "make_ca.sh: $dir/ca.key.pem already exists: refusing to write a key into it (a new CA goes into a new directory)" >&2; exit 2; }
openssl ecparam -name prime256v1 -genkey -noout -out ca.key.pem 2>/dev/null
openssl req -x509 -new -key ca.key.pem -sha256 -days 3650 -subj "/CN=hilnet local CA/O=hilnet" -out ca.cert.pem 2>/dev/null
chmod 644 ca.cert.pem

# One topic rule: TOPIC, data (payload) protection, metadata (submessage) protection.
topic_rule() {
  cat <<XML
        <topic_rule>
          <topic_expression>$1</topic_expression>
          <enable_discovery_protection>false</enable_discovery_protection>
          <enable_liveliness_protection>false</enable_liveliness_protection>
          <enable_read_access_control>true</enable_read_access_control>
          <enable_write_access_control>true</enable_write_access_control>
          <metadata_protection_kind>$3</metadata_protection_kind>
          <data_protection_kind>$2</data_protection_kind>
        </topic_rule>
XML
}
{
  cat <<XML
<?xml version="1.0" encoding="utf-8"?>
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
     xsi:noNamespaceSchemaLocation="http://www.omg.org/spec/DDS-SECURITY/20170901/omg_shared_ca_governance.xsd">
  <domain_access_rules>
    <domain_rule>
      <domains><id_range><min>0</min><max>230</max></id_range></domains>
      <allow_unauthenticated_participants>false</allow_unauthenticated_participants>
      <enable_join_access_control>true</enable_join_access_control>
      <discovery_protection_kind>NONE</discovery_protection_kind>
      <liveliness_protection_kind>NONE</liveliness_protection_kind>
      <rtps_protection_kind>$rtps_kind</rtps_protection_kind>
      <topic_access_rules>
XML
  topic_rule 'hilnet/*/measurement' "$periodic_data" "$periodic_metadata"
  topic_rule 'hilnet/*/command' "$periodic_data" "$periodic_metadata"
  topic_rule 'hilnet/*' ENCRYPT SIGN_WITH_ORIGIN_AUTHENTICATION
  topic_rule '*' NONE NONE
  cat <<'XML'
      </topic_access_rules>
    </domain_rule>
  </domain_access_rules>
</dds>
XML
} > governance.xml
openssl smime -sign -in governance.xml -text -out governance.p7s -signer ca.cert.pem -inkey ca.key.pem 2>/dev/null
chmod 644 governance.xml governance.p7s
echo "$dir: CA and governance (periodic topics: $periodic)"
