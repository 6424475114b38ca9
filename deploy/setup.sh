#!/usr/bin/env bash
# Installs everything rimp needs to build and test, from Debian packages only.
# Idempotent: quiet and quick when every package is present. Run as root or with sudo.
set -euo pipefail

packages=(
  build-essential cmake pkg-config
  libfastrtps-dev libfastcdr-dev fastddsgen fastdds-tools
  libeigen3-dev libfcl-dev libompl-dev
  libboost-filesystem-dev libboost-serialization-dev libboost-system-dev libboost-program-options-dev
  libspdlog-dev libgtest-dev libyaml-cpp-dev libcairo2-dev nlohmann-json3-dev
  spin
)

# Optional extras for other scripts (e.g. deploy/fuzz.sh asks for clang).
read -r -a extra <<<"${RIMP_EXTRA_PACKAGES:-}"
packages+=("${extra[@]}")

missing=()
for p in "${packages[@]}"; do
  status=$(dpkg-query -W -f='${Status}' "$p" 2>/dev/null || true)
  [[ "$status" == "install ok installed" ]] || missing+=("$p")
done
[[ ${#missing[@]} -eq 0 ]] && exit 0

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
