#!/usr/bin/env bash
# Installs the Debian packages cmtm-bench needs to build and test. Idempotent: does nothing when all are present.
set -euo pipefail

PACKAGES=(cmake g++ make libeigen3-dev liburdfdom-dev libceres-dev libbenchmark-dev
          nlohmann-json3-dev libgtest-dev libcli11-dev libfmt-dev)

missing=()
for pkg in "${PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$pkg" 2>/dev/null | grep -q "install ok installed" || missing+=("$pkg")
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "setup: all ${#PACKAGES[@]} packages present"
  exit 0
fi

SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
echo "setup: installing ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
