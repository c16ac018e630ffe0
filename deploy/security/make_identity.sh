#!/usr/bin/env bash
# Creates a PKI-DH identity signed by the CA in DIR, and its permissions
# signed by the same CA, for one role (docs/security.md):
#   plant       publishes measurement, descriptor, status, telemetry; reads command
#   controller  publishes command, controller_status; reads measurement,
#               descriptor, status, controller_status, control_request
#   operator    publishes control_request; reads controller_status,
#               measurement, descriptor, status, telemetry (hilnet control,
#               hilnet scope with steering)
#   monitor     reads every topic of the plant, publishes nothing
#   none        nothing at all (an identity the CA issued, without rights)
# The topics are those of one plant instance, which must be named: an
# identity good for every plant on the domain is never made by default
# (--instance '*' asks for one on purpose).
#   deploy/security/make_identity.sh DIR NAME ROLE --instance NAME
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
umask 077  # keys are never readable by others, not even for a moment
usage="usage: make_identity.sh DIR NAME plant|controller|operator|monitor|none --instance NAME"
dir="${1:?$usage}"
name="${2:?$usage}"
role="${3:?$usage}"
[ "$#" -eq 5 ] && [ "$4" = "--instance" ] || { echo "make_identity.sh: --instance NAME is required (the plant this identity may reach); $usage" >&2; exit 2; }
instance="$5"
# The name becomes file names and a certificate subject: nothing else may pass.
[[ "$name" =~ ^[A-Za-z0-9_-]{1,64}$ ]] || { echo "make_identity.sh: '$name': a name is [A-Za-z0-9_-]{1,64}" >&2; exit 2; }
[[ "$instance" = '*' || "$instance" =~ ^[A-Za-z0-9_-]{1,64}$ ]] || { echo "make_identity.sh: --instance '$instance': a name is [A-Za-z0-9_-]{1,64}" >&2; exit 2; }
t() { for topic in "$@"; do printf '<topic>hilnet/%s/%s</topic>' "$instance" "$topic"; done; }
case "$role" in
  plant)      publish=$(t measurement descriptor status telemetry); subscribe=$(t command) ;;
  controller) publish=$(t command controller_status)
              subscribe=$(t measurement descriptor status controller_status control_request) ;;
  operator)   publish=$(t control_request); subscribe=$(t controller_status measurement descriptor status telemetry) ;;
  monitor)    publish=""; subscribe=$(t measurement command descriptor status controller_status telemetry) ;;
  none)       publish=""; subscribe="" ;;
  *) echo "make_identity.sh: role '$role': expected plant, controller, operator, monitor or none" >&2; exit 2 ;;
esac
cd "$dir"
. "$here/private_dir.sh"
require_private_dir make_identity.sh "$dir"
[ -f ca.cert.pem ] || { echo "make_identity.sh: $dir/ca.cert.pem: no CA here (run make_ca.sh first)" >&2; exit 2; }
# A key that is already there is not ours to reuse or overwrite: someone may
# have planted it (readable by others) for openssl to fill in.
[ ! -e "$name.key.pem" ] && [ ! -L "$name.key.pem" ] || {
  echo "make_identity.sh: $dir/$name.key.pem already exists: refusing to write a key into it (remove it, or name another identity)" >&2; exit 2; }
openssl ecparam -name prime256v1 -genkey -noout -out "$name.key.pem" 2>/dev/null
openssl req -new -key "$name.key.pem" -subj "/CN=$name" -out "$name.csr.pem" 2>/dev/null
# A leaf for authentication only: not a CA, and no S/MIME signing (its
# extended key usage is clientAuth alone), so permissions it signed itself
# fail the smime_sign purpose check of the CA's verification (a grant-all
# signed with an identity's own key would otherwise chain to the CA).
printf 'basicConstraints=critical,CA:FALSE\nkeyUsage=critical,digitalSignature,keyAgreement\nextendedKeyUsage=clientAuth\n' > "$name.ext"
openssl x509 -req -in "$name.csr.pem" -CA ca.cert.pem -CAkey ca.key.pem -CAcreateserial -days 3650 -sha256 \
  -extfile "$name.ext" -out "$name.cert.pem" 2>/dev/null
rm -f "$name.ext"
chmod 644 "$name.cert.pem"
rm -f "$name.csr.pem"
rule=""
if [ -n "$publish$subscribe" ]; then
  rule="<allow_rule>
        <domains><id_range><min>0</min><max>230</max></id_range></domains>
        ${publish:+<publish><topics>$publish</topics></publish>}
        ${subscribe:+<subscribe><topics>$subscribe</topics></subscribe>}
      </allow_rule>"
fi
cat > "$name.permissions.xml" <<XML
<?xml version="1.0" encoding="utf-8"?>
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
     xsi:noNamespaceSchemaLocation="http://www.omg.org/spec/DDS-SECURITY/20170901/omg_shared_ca_permissions.xsd">
  <permissions>
    <grant name="$name">
      <subject_name>CN=$name</subject_name>
      <validity><not_before>2020-01-01T00:00:00</not_before><not_after>2099-01-01T00:00:00</not_after></validity>
      $rule
      <default>DENY</default>
    </grant>
  </permissions>
</dds>
XML
openssl smime -sign -in "$name.permissions.xml" -text -out "$name.permissions.p7s" -signer ca.cert.pem -inkey ca.key.pem 2>/dev/null
chmod 644 "$name.permissions.xml" "$name.permissions.p7s"
echo "$dir: identity $name ($role of ${instance})"
