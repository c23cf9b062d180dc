#!/bin/sh
# DDS Security material for ffteleop (Fast DDS builtin plugins PKI-DH,
# Access-Permissions, AES-GCM-GMAC):
#   DIR/ca.crt, ca.key              the identity and permissions CA
#   DIR/<role>.crt, <role>.key      one identity per role: master, slave, netem
#   DIR/governance.p7s              every domain: join access control, no
#                                   unauthenticated participants, discovery,
#                                   liveliness and payloads encrypted
#   DIR/permissions-<role>.p7s      who may do what, signed by the CA:
#       master  publishes ffteleop/command, subscribes ffteleop/state
#       slave   publishes ffteleop/state,   subscribes ffteleop/command
#       netem   both, on both topics (it relays them)
# Extra NAMEs get an identity from the same CA and permissions that let them
# join the domains but use neither topic (tests: authenticated, not authorised).
# The private keys are readable by their owner only. Give each host only its
# role's key.
#
# Usage: deploy/security/make-pki.sh DIR [EXTRA_NAME...]
#   then: ffteleop-slave --secure DIR ..., ffteleop run --secure DIR ...
set -eu
if [ $# -lt 1 ] || [ "$1" = "-h" ] || [ "$1" = "--help" ]; then
  sed -n '2,21p' "$0" | sed 's/^# \{0,1\}//'
  [ $# -ge 1 ] && exit 0
  exit 2
fi
DIR=$1
shift
command -v openssl >/dev/null || { echo "make-pki.sh: openssl is not installed" >&2; exit 1; }
mkdir -p "$DIR"
umask 077
ORG="O=ffteleop, C=CH"
DAYS=3650
# DDS Security's validity window, in the permissions (UTC, no zone).
NOT_BEFORE=$(date -u +%Y-%m-%dT%H:%M:%S)
NOT_AFTER=$(date -u -d "+$DAYS days" +%Y-%m-%dT%H:%M:%S)
DOMAINS="<domains><id_range><min>0</min><max>232</max></id_range></domains>"

# subject_of NAME -> "/C=CH/O=ffteleop/CN=NAME": Fast DDS 2.9 reads the
# subject in RFC 2253 order (last RDN first), "CN=NAME,O=ffteleop,C=CH", and
# compares it with the permissions' subject_name in that order; any other
# order fails participant creation with only "initialization error".
subject_of() { echo "/C=CH/O=ffteleop/CN=$1"; }

openssl ecparam -name prime256v1 -genkey -noout -out "$DIR/ca.key"
openssl req -x509 -new -key "$DIR/ca.key" -sha256 -days "$DAYS" \
  -subj "$(subject_of "ffteleop CA")" -out "$DIR/ca.crt"

identity() { # identity NAME
  openssl ecparam -name prime256v1 -genkey -noout -out "$DIR/$1.key"
  openssl req -new -key "$DIR/$1.key" -subj "$(subject_of "$1")" -out "$DIR/$1.csr"
  openssl x509 -req -in "$DIR/$1.csr" -CA "$DIR/ca.crt" -CAkey "$DIR/ca.key" \
    -CAcreateserial -sha256 -days "$DAYS" -out "$DIR/$1.crt" 2>/dev/null
  rm -f "$DIR/$1.csr"
}

sign() { # sign FILE.xml -> FILE.p7s (S/MIME, clear text, by the CA)
  openssl smime -sign -text -in "$1" -out "${1%.xml}.p7s" \
    -signer "$DIR/ca.crt" -inkey "$DIR/ca.key"
}

cat >"$DIR/governance.xml" <<XML
<?xml version="1.0" encoding="UTF-8"?>
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
     xsi:noNamespaceSchemaLocation="http://www.omg.org/spec/DDS-SECURITY/20170901/omg_shared_ca_governance.xsd">
  <domain_access_rules>
    <domain_rule>
      $DOMAINS
      <allow_unauthenticated_participants>false</allow_unauthenticated_participants>
      <enable_join_access_control>true</enable_join_access_control>
      <discovery_protection_kind>ENCRYPT</discovery_protection_kind>
      <liveliness_protection_kind>ENCRYPT</liveliness_protection_kind>
      <rtps_protection_kind>NONE</rtps_protection_kind>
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
sign "$DIR/governance.xml"

permissions() { # permissions NAME PUBLISH_TOPICS SUBSCRIBE_TOPICS (space-separated; "" for none)
  rules=""
  if [ -n "$2$3" ]; then
    pub=""; sub=""
    for t in $2; do pub="$pub<topic>$t</topic>"; done
    for t in $3; do sub="$sub<topic>$t</topic>"; done
    rules="<allow_rule>$DOMAINS"
    [ -n "$pub" ] && rules="$rules<publish><topics>$pub</topics></publish>"
    [ -n "$sub" ] && rules="$rules<subscribe><topics>$sub</topics></subscribe>"
    rules="$rules</allow_rule>"
  fi
  cat >"$DIR/permissions-$1.xml" <<XML
<?xml version="1.0" encoding="UTF-8"?>
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
     xsi:noNamespaceSchemaLocation="http://www.omg.org/spec/DDS-SECURITY/20170901/omg_shared_ca_permissions.xsd">
  <permissions>
    <grant name="$1">
      <subject_name>CN=$1, $ORG</subject_name>
      <validity><not_before>$NOT_BEFORE</not_before><not_after>$NOT_AFTER</not_after></validity>
      $rules
      <default>DENY</default>
    </grant>
  </permissions>
</dds>
XML
  sign "$DIR/permissions-$1.xml"
}

identity master
identity slave
identity netem
permissions master "ffteleop/command" "ffteleop/state"
permissions slave "ffteleop/state" "ffteleop/command"
permissions netem "ffteleop/command ffteleop/state" "ffteleop/command ffteleop/state"
for extra in "$@"; do
  identity "$extra"
  # May join the domains (a rule must name a topic), not use ffteleop's topics.
  permissions "$extra" "ffteleop/unused" ""
done
rm -f "$DIR/ca.srl"
# Certificates, governance and permissions are public; keys stay private.
chmod 644 "$DIR"/*.crt "$DIR"/*.p7s "$DIR"/*.xml
echo "make-pki.sh: wrote $DIR (roles: master slave netem${*:+; no permissions: $*})"
