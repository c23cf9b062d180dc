#!/bin/sh
# DDS Security material for ffteleop (Fast DDS builtin plugins PKI-DH,
# Access-Permissions, AES-GCM-GMAC):
#   DIR/ca.crt, ca.key              the identity and permissions CA
#   DIR/<role>.crt, <role>.key      one identity per role: master, slave,
#                                   device, view, netem
#   DIR/governance.p7s              every domain: join access control, no
#                                   unauthenticated participants, discovery,
#                                   liveliness and payloads encrypted
#   DIR/permissions-<role>.p7s      who may do what, where, signed by the CA:
#       master  on the master-side domain only: publishes ffteleop/command,
#               subscribes ffteleop/state and ffteleop/operator_force
#       device  on the master-side domain only: publishes
#               ffteleop/operator_force (a haptic-device driver,
#               docs/operator-sources.md), nothing else
#       slave   on the slave-side domain only: publishes ffteleop/state,
#               subscribes ffteleop/command
#       view    on both domains: subscribes ffteleop/command,
#               ffteleop/state and ffteleop/netem_stats, publishes nothing
#               (ffteleop-view, the status line of `ffteleop run`); always
#               made
#       netem   on the master-side domain: subscribes ffteleop/command,
#               publishes ffteleop/state and ffteleop/netem_stats (its
#               statistics); on the slave-side domain: subscribes
#               ffteleop/state, publishes ffteleop/command
# The netem identity belongs in test and lab PKIs only, never in a clinical
# deployment: the relay decrypts every sample and re-encrypts it, so its key
# can publish commands to the slave. Leave it out with --no-netem
# (docs/security.md).
# Extra NAMEs get an identity from the same CA and permissions that let them
# join both domains but use neither topic (tests: authenticated, not
# authorised). A NAME is 1-64 characters from A-Z a-z 0-9 _ . - (not first:
# _ . -) and not a role's or an output file's name (ca, master, slave, device,
# view, netem, governance, permissions-*, in any case).
# The private keys are readable by their owner only. Give each host only its
# role's key.
#
# Usage: deploy/security/make-pki.sh [options] DIR [EXTRA_NAME...]
#   --master-domain N   the master-side DDS domain (default 0)
#   --slave-domain M    the slave-side DDS domain (default 1; with --no-netem,
#                       the master-side domain)
#   --no-netem          no netem identity: master and slave on one domain
# The defaults match `ffteleop run` (slave side = master side + 1), e.g.
#   make-pki.sh --master-domain 70 --slave-domain 71 DIR
#   ffteleop run --domain 70 --secure DIR ...
# Exit status: 0 done, 1 openssl failed or is missing, 2 bad arguments.
set -eu
usage() { sed -n '2,/^[^#]/{/^#/s/^# \{0,1\}//p}' "$0"; }
die() { echo "make-pki.sh: $*" >&2; exit 2; }

MASTER_DOMAIN=0
SLAVE_DOMAIN=""
NETEM=1
DIR=""
EXTRAS=""
domain_id() { # domain_id OPTION VALUE: DDS domain ids 0-232 (Fast DDS's port mapping)
  case $2 in '' | *[!0-9]*) die "$1 $2: expected a DDS domain id from 0 to 232" ;; esac
  [ ${#2} -le 3 ] && [ "$2" -le 232 ] || die "$1 $2: expected a DDS domain id from 0 to 232"
  echo "$2" | sed 's/^0*\(.\)/\1/'
}
extra_name() { # extra_name NAME: refuse what would be unsafe in a subject, XML or a file name
  if ! printf '%s\n' "$1" | grep -Eq '^[A-Za-z0-9][A-Za-z0-9_.-]{0,63}$' ||
    [ "$(printf '%s' "$1" | wc -l)" -ne 0 ]; then
    die "extra name '$1': expected 1-64 characters from A-Z a-z 0-9 _ . - (not starting with _ . -)"
  fi
  lower=$(printf '%s' "$1" | tr 'A-Z' 'a-z')
  case $lower in
  ca | master | slave | device | view | netem | governance | permissions-*)
    die "extra name '$1': reserved (a role or an output file of its own)" ;;
  esac
  for e in $EXTRAS; do
    [ "$(printf '%s' "$e" | tr 'A-Z' 'a-z')" = "$lower" ] && die "extra name '$1': given twice"
  done
  EXTRAS="$EXTRAS $1"
}
while [ $# -gt 0 ]; do
  case $1 in
  -h | --help) usage; exit 0 ;;
  --master-domain) [ $# -ge 2 ] || die "--master-domain needs a value"
    MASTER_DOMAIN=$(domain_id "$1" "$2") || exit 2; shift 2 ;;
  --master-domain=*) MASTER_DOMAIN=$(domain_id --master-domain "${1#*=}") || exit 2; shift ;;
  --slave-domain) [ $# -ge 2 ] || die "--slave-domain needs a value"
    SLAVE_DOMAIN=$(domain_id "$1" "$2") || exit 2; shift 2 ;;
  --slave-domain=*) SLAVE_DOMAIN=$(domain_id --slave-domain "${1#*=}") || exit 2; shift ;;
  --no-netem) NETEM=0; shift ;;
  --) shift; break ;;
  -*) die "unknown option $1 (see --help)" ;;
  *) if [ -z "$DIR" ]; then DIR=$1; else extra_name "$1"; fi; shift ;;
  esac
done
for a in "$@"; do
  if [ -z "$DIR" ]; then DIR=$a; else extra_name "$a"; fi
done
[ -n "$DIR" ] || { usage >&2; exit 2; }
if [ -z "$SLAVE_DOMAIN" ]; then
  if [ $NETEM -eq 1 ]; then SLAVE_DOMAIN=$((MASTER_DOMAIN + 1)); else SLAVE_DOMAIN=$MASTER_DOMAIN; fi
  [ "$SLAVE_DOMAIN" -le 232 ] || die "--master-domain 232 needs --slave-domain (232 + 1 is no domain)"
fi
if [ $NETEM -eq 1 ] && [ "$MASTER_DOMAIN" -eq "$SLAVE_DOMAIN" ]; then
  die "--master-domain and --slave-domain are both $MASTER_DOMAIN: netem would hold every right" \
    "on that domain (use --no-netem for master and slave on one domain)"
fi
if [ $NETEM -eq 0 ] && [ "$MASTER_DOMAIN" -ne "$SLAVE_DOMAIN" ]; then
  die "--no-netem with --master-domain $MASTER_DOMAIN and --slave-domain $SLAVE_DOMAIN:" \
    "without netem, master and slave must share one domain"
fi

command -v openssl >/dev/null || { echo "make-pki.sh: openssl is not installed" >&2; exit 1; }
mkdir -p "$DIR"
umask 077
ORG="O=ffteleop, C=CH"
DAYS=3650
# DDS Security's validity window, in the permissions (UTC, no zone).
NOT_BEFORE=$(date -u +%Y-%m-%dT%H:%M:%S)
NOT_AFTER=$(date -u -d "+$DAYS days" +%Y-%m-%dT%H:%M:%S)
# Governance covers every domain; the permissions say who may join which.
ALL_DOMAINS="<domains><id_range><min>0</min><max>232</max></id_range></domains>"
domains() { # domains ID... -> <domains><id>..</id>...</domains>
  out="<domains>"
  for d in "$@"; do out="$out<id>$d</id>"; done
  echo "$out</domains>"
}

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
      $ALL_DOMAINS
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

# rule DOMAINS PUBLISH_TOPICS SUBSCRIBE_TOPICS (space-separated; "" for none)
rule() {
  r="<allow_rule>$1"
  pub=""; sub=""
  for t in $2; do pub="$pub<topic>$t</topic>"; done
  for t in $3; do sub="$sub<topic>$t</topic>"; done
  [ -n "$pub" ] && r="$r<publish><topics>$pub</topics></publish>"
  [ -n "$sub" ] && r="$r<subscribe><topics>$sub</topics></subscribe>"
  echo "$r</allow_rule>"
}

permissions() { # permissions NAME RULES
  cat >"$DIR/permissions-$1.xml" <<XML
<?xml version="1.0" encoding="UTF-8"?>
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
     xsi:noNamespaceSchemaLocation="http://www.omg.org/spec/DDS-SECURITY/20170901/omg_shared_ca_permissions.xsd">
  <permissions>
    <grant name="$1">
      <subject_name>CN=$1, $ORG</subject_name>
      <validity><not_before>$NOT_BEFORE</not_before><not_after>$NOT_AFTER</not_after></validity>
      $2
      <default>DENY</default>
    </grant>
  </permissions>
</dds>
XML
  sign "$DIR/permissions-$1.xml"
}

COMMAND=ffteleop/command
STATE=ffteleop/state
OPERATOR_FORCE=ffteleop/operator_force
NETEM_STATS=ffteleop/netem_stats
# A PKI made again in the same DIR must not keep an old netem identity.
rm -f "$DIR/netem.crt" "$DIR/netem.key" "$DIR/permissions-netem.xml" "$DIR/permissions-netem.p7s"
identity master
identity slave
identity device
permissions master "$(rule "$(domains "$MASTER_DOMAIN")" "$COMMAND" "$STATE $OPERATOR_FORCE")"
permissions slave "$(rule "$(domains "$SLAVE_DOMAIN")" "$STATE" "$COMMAND")"
permissions device "$(rule "$(domains "$MASTER_DOMAIN")" "$OPERATOR_FORCE" "")"
identity view
# Reads what a viewer shows, on every domain of the PKI; writes nothing.
permissions view "$(rule "$(domains $(printf '%s\n' "$MASTER_DOMAIN" "$SLAVE_DOMAIN" |
  sort -un))" "" "$COMMAND $STATE $NETEM_STATS")"
roles="master slave device view"
if [ $NETEM -eq 1 ]; then
  identity netem
  # Each side's rights only: it reads what arrives on a side and writes what
  # it forwards there.
  permissions netem "$(rule "$(domains "$MASTER_DOMAIN")" "$STATE $NETEM_STATS" "$COMMAND")$(rule \
    "$(domains "$SLAVE_DOMAIN")" "$COMMAND" "$STATE")"
  roles="$roles netem"
fi
for extra in $EXTRAS; do
  identity "$extra"
  # May join the domains (a rule must name a topic), not use ffteleop's topics.
  permissions "$extra" "$(rule "$(domains $(printf '%s\n' "$MASTER_DOMAIN" "$SLAVE_DOMAIN" |
    sort -un))" "ffteleop/unused" "")"
done
rm -f "$DIR/ca.srl"
# Certificates, governance and permissions are public; keys stay private.
chmod 644 "$DIR"/*.crt "$DIR"/*.p7s "$DIR"/*.xml
echo "make-pki.sh: wrote $DIR (roles: $roles; master domain $MASTER_DOMAIN, slave domain" \
  "$SLAVE_DOMAIN${EXTRAS:+; no permissions:$EXTRAS})"
