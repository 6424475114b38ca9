#!/usr/bin/env bash
# Makes everything the secure DDS profile needs, with openssl, in the folder given:
#   DIR/ca.pem                  the CA certificate (identity CA and permissions CA of DDS Security)
#   DIR/ca/key.pem              its private key (only needed to sign more; keep it off other hosts)
#   DIR/governance.xml, .smime  the domain's rules, signed by the CA (S/MIME, as Fast DDS reads it)
#   DIR/<identity>/cert.pem, key.pem, permissions.xml, permissions.smime   one per identity
# Identities (a process picks its own by its node name, see common/dds): sim, reactive,
# symbolic, informative (the four processes), record (rimp record: reads all, writes only its
# NodeStatus), observer (rimp monitor, wait, echo, topics, pub: read all, write only a NodeStatus).
# Keys are made fresh on every call and never belong in the repository.
#
# usage: deploy/security/make_pki.sh DIR [--days N]
set -euo pipefail
usage() { sed -n '2,15p' "${BASH_SOURCE[0]}" | sed 's/^# \{0,1\}//' >&2; exit 2; }
[[ $# -ge 1 && "$1" != -* ]] || usage
dir=$1; shift
days=3650
while [[ $# -gt 0 ]]; do
  case "$1" in
    --days) [[ $# -ge 2 && "$2" =~ ^[1-9][0-9]{0,4}$ ]] || { echo "make_pki: --days needs a positive integer (at most 99999)" >&2; exit 2; }; days=$2; shift 2 ;;
    *) echo "make_pki: unknown argument '$1'" >&2; usage ;;
  esac
done
command -v openssl >/dev/null || { echo "make_pki: openssl is missing (deploy/setup.sh installs it)" >&2; exit 1; }
if [[ -e "$dir/ca.pem" ]]; then
  echo "make_pki: $dir already holds a PKI (ca.pem); give an empty or new folder" >&2; exit 2
fi
umask 077
mkdir -p "$dir/ca"
dir=$(cd "$dir" && pwd)
log="$dir/make_pki.log"
: >"$log"
ssl() { openssl "$@" >>"$log" 2>&1 || { echo "make_pki: openssl $1 failed (see $log)" >&2; exit 1; }; }

# ECDSA P-256 throughout: Fast DDS's PKI-DH and Access-Permissions plugins accept
# ecdsa-with-SHA256 signatures for the CA.
ssl req -x509 -newkey ec -pkeyopt ec_paramgen_curve:prime256v1 -nodes -sha256 -days "$days" \
    -keyout "$dir/ca/key.pem" -out "$dir/ca.pem" -subj "/O=rimp/CN=rimp CA"

# DDS domain ids rimp accepts (RIMP_DOMAIN_ID).
domains='<domains><id_range><min>0</min><max>232</max></id_range></domains>'

# Governance: nobody joins unauthenticated; discovery, liveliness, RTPS messages, metadata and
# payload of every topic encrypted (AES-GCM); every read and write needs a permission.
cat >"$dir/governance.xml" <<XML
<?xml version="1.0" encoding="UTF-8"?>
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
     xsi:noNamespaceSchemaLocation="http://www.omg.org/spec/DDS-Security/20170801/omg_shared_ca_governance.xsd">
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
XML
ssl smime -sign -text -in "$dir/governance.xml" -out "$dir/governance.smime" \
    -signer "$dir/ca.pem" -inkey "$dir/ca/key.pem"

# Who writes what: ARCHITECTURE.md's topic table (DDS topic names). Everyone may read every
# rimp topic; a process without a publish rule for a topic cannot create a writer on it.
status=rt/rimp/node/status
declare -A publish=(
  [sim]="rt/rimp/sensor/bundle rt/rimp/robot/state rt/rimp/sensor/scan rt/rimp/sensor/objects rt/rimp/sensor/obstacles rt/rimp/sim/clock rt/rimp/robot/gripper_result $status"
  [reactive]="rt/rimp/robot/cmd_vel rt/rimp/robot/gripper rt/rimp/plan/request rt/rimp/belief rt/rimp/map rt/rimp/task/result $status"
  [symbolic]="rt/rimp/task/action rt/rimp/task/status $status"
  [informative]="rt/rimp/plan/waypoints $status"
  [record]="$status"
  [observer]="$status"  # rimp monitor reports its own status (and its rejection counts)
)
not_before=$(date -u -d '-1 day' +%Y-%m-%dT%H:%M:%S)
not_after=$(date -u -d "+$days days" +%Y-%m-%dT%H:%M:%S)
for id in sim reactive symbolic informative record observer; do
  mkdir -p "$dir/$id"
  subject="/O=rimp/CN=rimp-$id"
  ssl req -new -newkey ec -pkeyopt ec_paramgen_curve:prime256v1 -nodes -sha256 \
      -keyout "$dir/$id/key.pem" -out "$dir/$id/request.csr" -subj "$subject"
  ssl x509 -req -sha256 -days "$days" -in "$dir/$id/request.csr" -CA "$dir/ca.pem" -CAkey "$dir/ca/key.pem" \
      -set_serial "0x$(openssl rand -hex 16)" -out "$dir/$id/cert.pem"
  rm -f "$dir/$id/request.csr"
  topics=""
  for t in ${publish[$id]}; do topics+="<topic>$t</topic>"; done
  rules=""
  [[ -n "$topics" ]] && rules+="<publish><topics>$topics</topics></publish>"
  rules+="<subscribe><topics><topic>rt/rimp/*</topic></topics></subscribe>"
  cat >"$dir/$id/permissions.xml" <<XML
<?xml version="1.0" encoding="UTF-8"?>
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
     xsi:noNamespaceSchemaLocation="http://www.omg.org/spec/DDS-Security/20170801/omg_shared_ca_permissions.xsd">
  <permissions>
    <grant name="rimp-$id">
      <subject_name>CN=rimp-$id,O=rimp</subject_name>
      <validity><not_before>$not_before</not_before><not_after>$not_after</not_after></validity>
      <allow_rule>
        $domains
        $rules
      </allow_rule>
      <default>DENY</default>
    </grant>
  </permissions>
</dds>
XML
  ssl smime -sign -text -in "$dir/$id/permissions.xml" -out "$dir/$id/permissions.smime" \
      -signer "$dir/ca.pem" -inkey "$dir/ca/key.pem"
done
# Readable by the user only (umask above); certificates and signed documents are not secret,
# but the keys are.
echo "make_pki: CA, governance and 6 identities in $dir"
