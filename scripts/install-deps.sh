#!/usr/bin/env bash
# scripts/install-deps.sh: install the Debian packages isohyp needs to build, test and
# benchmark, skipping those already installed. Run as root or with sudo available.
# slurm-wlm and munge: the single-node Slurm of scripts/slurm-local.sh that the tests of
# tests/cluster/ submit jobs to.
set -euo pipefail
# No ccache here: CI builds a clean clone with an empty cache, where it would only add its
# overhead; scripts/build.sh uses it when a developer has installed it.
PKGS=(build-essential cmake pkg-config clang libclang-rt-14-dev python3
      libproj-dev proj-bin proj-data libgdal-dev gdal-bin libgeos-dev libcgal-dev
      libcairo2-dev libxml2-dev python3-gdal openorienteering-mapper xvfb xdotool imagemagick
      libmicrohttpd-dev chromium time
      slurm-wlm slurmd slurmctld slurm-client munge)
missing=()
for p in "${PKGS[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
# node and npm: any installation will do (a NodeSource nodejs carries its own npm and
# conflicts with Debian's npm package); Debian's otherwise.
command -v node >/dev/null 2>&1 || missing+=(nodejs)
command -v npm >/dev/null 2>&1 || missing+=(npm)
[ ${#missing[@]} -eq 0 ] && exit 0
SUDO=""
[ "$(id -u)" -eq 0 ] || SUDO=sudo
echo "isohyp: installing Debian packages: ${missing[*]}" >&2
$SUDO apt-get update -q
DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -q --no-install-recommends "${missing[@]}"
