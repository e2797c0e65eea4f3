#!/usr/bin/env bash
# A TEST public key infrastructure for DDS Security (deploy/MULTIHOST.md): a CA that
# is both identity CA and permissions CA, one identity (key + certificate) per
# participant name, and the signed governance and permissions documents Cyclone's
# access control plugin reads. Keys are unencrypted and the CA key sits beside the
# certificates: fine for tests and trials, NOT for a real cell (keep a real CA key
# offline; see MULTIHOST.md).
#
#   make-test-ca.sh OUTDIR [NAME...]
# NAME: participant identities (default: twin perception controller planner web
# tools). Writes into OUTDIR:
#   ca.cert.pem ca.key.pem                 the CA (EC P-256, self-signed, 1 year)
#   NAME.cert.pem NAME.key.pem             identity of NAME, subject CN=NAME,O=heed
#   governance.xml  governance.p7s         rules of every domain 0-230: no
#                                          unauthenticated participant, join access
#                                          control, discovery, liveliness and data
#                                          encrypted, read and write access control
#   permissions.xml permissions.p7s        one grant per NAME: publish and subscribe
#                                          every topic on domains 0-230 (the DDS Security maximum)
# The .p7s files are S/MIME (openssl smime -sign -text), signed by the CA, as the
# DDS Security specification asks. Use with deploy/dds/secure.xml:
#   HEED_DDS_SECURITY_DIR=OUTDIR HEED_DDS_IDENTITY=NAME heed-... --dds-config deploy/dds/secure.xml
# Running it again into the same OUTDIR replaces everything.
# HEED_CA_SUBJECT overrides the CA's subject (tests make a second, rogue CA with it).
set -euo pipefail
out="${1:?usage: make-test-ca.sh OUTDIR [NAME...]}"
shift
names=("$@")
[ ${#names[@]} -gt 0 ] || names=(twin perception controller planner web tools)
command -v openssl >/dev/null || { echo "make-test-ca.sh: openssl is missing (apt-get install openssl)" >&2; exit 1; }
mkdir -p "$out"
cd "$out"
ca_subject="${HEED_CA_SUBJECT:-/C=EU/O=heed/CN=heed test CA}"
openssl_q() { openssl "$@" 2>/dev/null; }

# The CA.
openssl_q ecparam -name prime256v1 -genkey -noout -out ca.key.pem
openssl_q req -new -x509 -key ca.key.pem -out ca.cert.pem -days 365 -subj "$ca_subject" \
  -addext "basicConstraints=critical,CA:TRUE" -addext "keyUsage=critical,digitalSignature,keyCertSign,cRLSign"

# One identity per name, signed by the CA.
serial=1000
for n in "${names[@]}"; do
  case "$n" in *[!A-Za-z0-9_-]*|"") echo "make-test-ca.sh: bad name '$n' (letters, digits, _ and - only)" >&2; exit 2 ;; esac
  serial=$((serial + 1))
  openssl_q ecparam -name prime256v1 -genkey -noout -out "$n.key.pem"
  openssl_q req -new -key "$n.key.pem" -out "$n.csr.pem" -subj "/C=EU/O=heed/CN=$n"
  openssl_q x509 -req -in "$n.csr.pem" -CA ca.cert.pem -CAkey ca.key.pem -set_serial "$serial" \
    -days 365 -out "$n.cert.pem"
  rm -f "$n.csr.pem"
  chmod 600 "$n.key.pem"
done
chmod 600 ca.key.pem

# Governance: the same rules on every domain heed may use.
cat > governance.xml <<'XML'
<?xml version="1.0" encoding="UTF-8"?>
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
     xsi:noNamespaceSchemaLocation="http://www.omg.org/spec/DDS-SECURITY/20170901/omg_shared_ca_governance.xsd">
  <domain_access_rules>
    <domain_rule>
      <domains><id_range><min>0</min><max>230</max></id_range></domains>
      <allow_unauthenticated_participants>false</allow_unauthenticated_participants>
      <enable_join_access_control>true</enable_join_access_control>
      <discovery_protection_kind>ENCRYPT</discovery_protection_kind>
      <liveliness_protection_kind>ENCRYPT</liveliness_protection_kind>
      <rtps_protection_kind>SIGN</rtps_protection_kind>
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
XML

# Permissions: one grant per identity, valid from yesterday for a year.
not_before="$(date -u -d '1 day ago' +%Y-%m-%dT%H:%M:%S)"
not_after="$(date -u -d '365 days' +%Y-%m-%dT%H:%M:%S)"
{
  cat <<'XML'
<?xml version="1.0" encoding="UTF-8"?>
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
     xsi:noNamespaceSchemaLocation="http://www.omg.org/spec/DDS-SECURITY/20170901/omg_shared_ca_permissions.xsd">
  <permissions>
XML
  for n in "${names[@]}"; do
    cat <<XML
    <grant name="heed_$n">
      <subject_name>C=EU,O=heed,CN=$n</subject_name>
      <validity><not_before>$not_before</not_before><not_after>$not_after</not_after></validity>
      <allow_rule>
        <domains><id_range><min>0</min><max>230</max></id_range></domains>
        <publish><topics><topic>*</topic></topics></publish>
        <subscribe><topics><topic>*</topic></topics></subscribe>
      </allow_rule>
      <default>DENY</default>
    </grant>
XML
  done
  cat <<'XML'
  </permissions>
</dds>
XML
} > permissions.xml

for doc in governance permissions; do
  openssl_q smime -sign -in "$doc.xml" -text -out "$doc.p7s" -signer ca.cert.pem -inkey ca.key.pem
done
echo "make-test-ca.sh: CA, ${#names[@]} identities (${names[*]}), governance.p7s, permissions.p7s in $(pwd)"
