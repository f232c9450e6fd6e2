#!/usr/bin/env bash
# Makes DDS Security credentials for a swarm with openssl (docs/security.md):
#
#   scripts/make_security.sh OUT_DIR [--drones "1 2 3 4"] [--tools "recorder sim"] [--domains MIN-MAX]
#                                    [--ca-name NAME] [--days N]
#
#   OUT_DIR/ca.key.pem, ca.cert.pem       one CA, both identity CA and permissions CA
#                                         (ECDSA prime256v1, like Fast DDS's examples)
#   OUT_DIR/governance.xml, governance.p7s  domain rule: join access control, discovery,
#                                         liveliness and RTPS protection ENCRYPT; every topic
#                                         (rt/swarm/*, rt/drone_*/..., the rest) ENCRYPT
#   OUT_DIR/<name>/key.pem, cert.pem      identity of drone_<id> (CN=drone_<id>) or tool <name>
#   OUT_DIR/<name>/permissions.xml, .p7s  its grant: a drone publishes rt/swarm/*, its own
#                                         rt/drone_<id>/* and ros_discovery_info, subscribes to
#                                         everything; a tool
#                                         (recorder, simulator) publishes and subscribes to everything
#
# The .p7s files are S/MIME documents signed by the permissions CA with
# `openssl smime -sign -text`, the format Fast DDS's builtin.Access-Permissions
# plugin verifies. Idempotent: an existing CA and existing keys/certificates are
# kept (re-running adds missing identities and re-signs the XML, so a changed
# drone list or domain range takes effect); delete OUT_DIR to start over.
set -euo pipefail

usage() {
  sed -n '2,4p' "$0" | sed 's/^# \{0,1\}//'
  exit 2
}

out=""
drones="1 2 3 4"
tools=""
domains="0-232"
ca_name="swarmsight CA"
days=3650
while (($#)); do
  case "$1" in
    --drones) drones="${2:?--drones needs a list}"; shift 2 ;;
    --tools) tools="${2:?--tools needs a list}"; shift 2 ;;
    --domains) domains="${2:?--domains needs MIN-MAX}"; shift 2 ;;
    --ca-name) ca_name="${2:?--ca-name needs a name}"; shift 2 ;;
    --days) days="${2:?--days needs a number}"; shift 2 ;;
    -h|--help) usage ;;
    -*) echo "make_security.sh: unknown option $1" >&2; usage ;;
    *) [[ -z "$out" ]] || { echo "make_security.sh: one OUT_DIR only" >&2; usage; }; out="$1"; shift ;;
  esac
done
[[ -n "$out" ]] || usage
command -v openssl >/dev/null || { echo "make_security.sh: openssl not found (apt-get install openssl)" >&2; exit 1; }
[[ "$domains" =~ ^([0-9]+)-([0-9]+)$ ]] || { echo "make_security.sh: --domains must be MIN-MAX, got $domains" >&2; exit 2; }
dmin="${BASH_REMATCH[1]}"; dmax="${BASH_REMATCH[2]}"
for id in $drones; do
  [[ "$id" =~ ^[0-9]+$ ]] || { echo "make_security.sh: drone id must be an integer, got '$id'" >&2; exit 2; }
done
for t in $tools; do
  [[ "$t" =~ ^[A-Za-z][A-Za-z0-9_]*$ ]] || { echo "make_security.sh: tool name must be [A-Za-z][A-Za-z0-9_]*, got '$t'" >&2; exit 2; }
done

# Topic expressions are globs for Fast DDS ("*"), never for this shell.
set -f

mkdir -p "$out"
umask 077  # private keys readable by the owner only
cd "$out"

# ---- CA (identity CA = permissions CA) --------------------------------------
if [[ ! -s ca.key.pem || ! -s ca.cert.pem ]]; then
  openssl ecparam -name prime256v1 -genkey -noout -out ca.key.pem
  openssl req -x509 -new -key ca.key.pem -sha256 -days "$days" -subj "/C=XX/O=swarmsight/CN=${ca_name}" \
    -addext "basicConstraints=critical,CA:TRUE" -addext "keyUsage=critical,keyCertSign,cRLSign,digitalSignature" \
    -out ca.cert.pem 2>/dev/null
  echo "[make_security] new CA: $(openssl x509 -in ca.cert.pem -noout -subject -nameopt RFC2253)"
fi
chmod 644 ca.cert.pem

# The CA signs the S/MIME documents itself, so its keyUsage has digitalSignature
# (PKCS7_verify checks the signer for the S/MIME signing purpose).
sign() {  # sign XML -> S/MIME (clear text, the XML stays readable)
  openssl smime -sign -text -in "$1" -out "$2" -signer ca.cert.pem -inkey ca.key.pem
  chmod 644 "$1" "$2"
}

# A day of slack before now: drones' clocks are not synchronised to the second.
now="$(date -u -d '-1 day' +%Y-%m-%dT%H:%M:%S)"
not_after="$(date -u -d "+${days} days" +%Y-%m-%dT%H:%M:%S)"

# ---- governance ----------------------------------------------------------------
topic_rule() {
  cat <<EOF
        <topic_rule>
          <topic_expression>$1</topic_expression>
          <enable_discovery_protection>true</enable_discovery_protection>
          <enable_liveliness_protection>true</enable_liveliness_protection>
          <enable_read_access_control>true</enable_read_access_control>
          <enable_write_access_control>true</enable_write_access_control>
          <metadata_protection_kind>ENCRYPT</metadata_protection_kind>
          <data_protection_kind>ENCRYPT</data_protection_kind>
        </topic_rule>
EOF
}
{
  cat <<EOF
<?xml version="1.0" encoding="UTF-8"?>
<!-- swarmsight DDS Security governance (scripts/make_security.sh). Signed copy: governance.p7s -->
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
     xsi:noNamespaceSchemaLocation="http://www.omg.org/spec/DDS-SECURITY/20170901/omg_shared_ca_governance.xsd">
  <domain_access_rules>
    <domain_rule>
      <domains><id_range><min>${dmin}</min><max>${dmax}</max></id_range></domains>
      <allow_unauthenticated_participants>false</allow_unauthenticated_participants>
      <enable_join_access_control>true</enable_join_access_control>
      <discovery_protection_kind>ENCRYPT</discovery_protection_kind>
      <liveliness_protection_kind>ENCRYPT</liveliness_protection_kind>
      <rtps_protection_kind>ENCRYPT</rtps_protection_kind>
      <topic_access_rules>
EOF
  # First match wins: the swarm topics, the per-drone topics, then everything else.
  topic_rule "rt/swarm/*"
  topic_rule "rt/drone_*"
  topic_rule "*"
  cat <<EOF
      </topic_access_rules>
    </domain_rule>
  </domain_access_rules>
</dds>
EOF
} > governance.xml
sign governance.xml governance.p7s

# ---- identities and permissions -------------------------------------------------
identity() {  # name, publish topics, subscribe topics
  local name="$1" pub="$2" sub="$3"
  mkdir -p "$name"
  if [[ ! -s "$name/key.pem" || ! -s "$name/cert.pem" ]] ||
     ! openssl verify -CAfile ca.cert.pem "$name/cert.pem" >/dev/null 2>&1; then
    openssl ecparam -name prime256v1 -genkey -noout -out "$name/key.pem"
    openssl req -new -key "$name/key.pem" -sha256 -subj "/C=XX/O=swarmsight/CN=${name}" -out "$name/csr.pem"
    printf 'basicConstraints=critical,CA:FALSE\nkeyUsage=critical,digitalSignature,keyAgreement\n' > "$name/ext.cnf"
    openssl x509 -req -in "$name/csr.pem" -CA ca.cert.pem -CAkey ca.key.pem -CAcreateserial -days "$days" \
      -sha256 -extfile "$name/ext.cnf" -out "$name/cert.pem" 2>/dev/null
    rm -f "$name/csr.pem" "$name/ext.cnf"
  fi
  chmod 644 "$name/cert.pem"
  # The grant names the certificate's subject exactly as Fast DDS prints it (RFC 2253).
  local subject
  subject="$(openssl x509 -in "$name/cert.pem" -noout -subject -nameopt RFC2253 | sed 's/^subject=//')"
  {
    cat <<EOF
<?xml version="1.0" encoding="UTF-8"?>
<!-- swarmsight DDS Security permissions of ${name} (scripts/make_security.sh). Signed copy: permissions.p7s -->
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
     xsi:noNamespaceSchemaLocation="http://www.omg.org/spec/DDS-SECURITY/20170901/omg_shared_ca_permissions.xsd">
  <permissions>
    <grant name="${name}">
      <subject_name>${subject}</subject_name>
      <validity><not_before>${now}</not_before><not_after>${not_after}</not_after></validity>
      <allow_rule>
        <domains><id_range><min>${dmin}</min><max>${dmax}</max></id_range></domains>
        <publish><topics>
EOF
    for t in $pub; do echo "          <topic>$t</topic>"; done
    cat <<EOF
        </topics></publish>
        <subscribe><topics>
EOF
    for t in $sub; do echo "          <topic>$t</topic>"; done
    cat <<EOF
        </topics></subscribe>
      </allow_rule>
      <default>DENY</default>
    </grant>
  </permissions>
</dds>
EOF
  } > "$name/permissions.xml"
  sign "$name/permissions.xml" "$name/permissions.p7s"
}

for id in $drones; do
  # A drone writes the swarm topics, its own namespace, the ROS 2 graph
  # information (ros_discovery_info) and what every ROS 2 node writes: its log
  # (/rosout), parameter changes (/parameter_events), the frame tree (/tf,
  # /tf_static) and the replies of its own nodes' parameter services
  # (rr/drone_<id>/...); it reads everything (the simulator's /clock and ground
  # truth, other drones' odometry for viz, parameter requests). The shared
  # topics (/tf, /rosout, ...) are written by every drone: a drone's grant
  # cannot keep it from writing another drone's frames there (docs/security.md).
  identity "drone_${id}" "rt/swarm/* rt/drone_${id}/* ros_discovery_info rt/rosout rt/parameter_events rt/tf rt/tf_static rr/drone_${id}/*" "*"
done
for t in $tools; do
  identity "$t" "*" "*"
done
echo "[make_security] credentials in $(pwd): CA, governance, $(echo $drones | wc -w) drone(s)$( [[ -n "$tools" ]] && echo ", tools: $tools")"
