#!/usr/bin/env bash
# Creates a PKI-DH identity signed by the CA in DIR, and its permissions
# signed by the same CA. A controller may publish commands only if listed
# with --commands; any identity may read, and publish the other topics.
#   deploy/security/make_identity.sh DIR NAME [--commands]
set -euo pipefail
dir="${1:?usage: make_identity.sh DIR NAME [--commands]}"
name="${2:?usage: make_identity.sh DIR NAME [--commands]}"
commands="${3:-}"
cd "$dir"
[ -f ca.cert.pem ] || { echo "make_identity.sh: $dir/ca.cert.pem: no CA here (run make_ca.sh first)" >&2; exit 2; }
openssl ecparam -name prime256v1 -genkey -noout -out "$name.key.pem" 2>/dev/null
openssl req -new -key "$name.key.pem" -subj "/CN=$name" -out "$name.csr.pem" 2>/dev/null
openssl x509 -req -in "$name.csr.pem" -CA ca.cert.pem -CAkey ca.key.pem -CAcreateserial -days 3650 -sha256 \
  -out "$name.cert.pem" 2>/dev/null
rm -f "$name.csr.pem"
publish_commands=""
[ "$commands" = "--commands" ] && publish_commands="<topic>hilnet/*/command</topic>"
cat > "$name.permissions.xml" <<XML
<?xml version="1.0" encoding="utf-8"?>
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
     xsi:noNamespaceSchemaLocation="http://www.omg.org/spec/DDS-SECURITY/20170901/omg_shared_ca_permissions.xsd">
  <permissions>
    <grant name="$name">
      <subject_name>CN=$name</subject_name>
      <validity><not_before>2020-01-01T00:00:00</not_before><not_after>2099-01-01T00:00:00</not_after></validity>
      <allow_rule>
        <domains><id_range><min>0</min><max>232</max></id_range></domains>
        <publish><topics>$publish_commands<topic>hilnet/*/measurement</topic><topic>hilnet/*/descriptor</topic><topic>hilnet/*/status</topic><topic>hilnet/*/controller_status</topic><topic>hilnet/*/control_request</topic></topics></publish>
        <subscribe><topics><topic>*</topic></topics></subscribe>
      </allow_rule>
      <default>DENY</default>
    </grant>
  </permissions>
</dds>
XML
openssl smime -sign -in "$name.permissions.xml" -text -out "$name.permissions.p7s" -signer ca.cert.pem -inkey ca.key.pem 2>/dev/null
echo "$dir: identity $name${commands:+ (may publish commands)}"
