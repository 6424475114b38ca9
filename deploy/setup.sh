#!/usr/bin/env bash
# Installs everything rimp needs to build and test: Debian packages, and the npm packages of
# tools/mcap-check and tools/bridge-check.
# Idempotent: quiet and quick when every package is present. Run as root or with sudo.
set -euo pipefail

packages=(
  build-essential cmake pkg-config
  libfastrtps-dev libfastcdr-dev fastddsgen fastdds-tools
  libeigen3-dev libfcl-dev libompl-dev
  libboost-filesystem-dev libboost-serialization-dev libboost-system-dev libboost-program-options-dev
  libspdlog-dev libcli11-dev libgtest-dev libyaml-cpp-dev libcairo2-dev nlohmann-json3-dev
  libwebsocketpp-dev libboost-dev
  spin
  openssl libssl-dev iproute2
)

# Optional extras for other scripts (e.g. deploy/fuzz.sh asks for clang).
read -r -a extra <<<"${RIMP_EXTRA_PACKAGES:-}"
packages+=("${extra[@]}")

# tools/mcap-check (run by tests/mcap) needs node and npm; any node >= 18 will do, so Debian's
# own is installed only where none is on the PATH (a machine may bring a newer one).
if ! command -v node >/dev/null || ! command -v npm >/dev/null; then
  packages+=(nodejs npm)
fi

missing=()
for p in "${packages[@]}"; do
  status=$(dpkg-query -W -f='${Status}' "$p" 2>/dev/null || true)
  [[ "$status" == "install ok installed" ]] || missing+=("$p")
done
if [[ ${#missing[@]} -gt 0 ]]; then
  echo "rimp setup: installing ${missing[*]}"
  sudo=""
  if [[ $(id -u) -ne 0 ]]; then
    command -v sudo >/dev/null || { echo "rimp setup: need root (or sudo) to install packages" >&2; exit 1; }
    sudo="sudo"
  fi
  export DEBIAN_FRONTEND=noninteractive
  $sudo apt-get update -qq
  $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
  echo "rimp setup: done"
fi

# The npm packages of the Foxglove cross-checks, pinned by their package-lock.json, into
# tools/<tool>/node_modules (git-ignored): tools/mcap-check (@mcap/core, omgidl-serialization)
# and tools/bridge-check (@foxglove/ws-protocol, ws, @foxglove/schemas, whose SceneUpdate schema
# the build embeds in `rimp bridge`). Installed again only when a lock file changed since the
# last install, so a second run is quiet and needs no network.
for name in mcap-check bridge-check; do
  tool="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)/tools/$name"
  stamp="$tool/node_modules/.rimp-installed-package-lock.json"
  if ! cmp -s "$tool/package-lock.json" "$stamp"; then
    echo "rimp setup: installing tools/$name (npm ci)"
    npm ci --prefix "$tool" --ignore-scripts --no-audit --no-fund --loglevel=error >/dev/null
    cp "$tool/package-lock.json" "$stamp"
  fi
done
