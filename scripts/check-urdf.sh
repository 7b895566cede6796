#!/usr/bin/env bash
# The shipped URDF is plain URDF: urdfdom's `check_urdf` (the parser ROS and Pinocchio use) must
# read it with no error or warning. `check_urdf` exits 0 even when it drops a shape it cannot
# parse, so its output is checked too. Installs liburdfdom-tools with apt-get where it can (CI
# runs as root on Debian); where it cannot, says "skipped: ..." and passes.
# Usage: scripts/check-urdf.sh [FILE]   (default: assets/leg.urdf)
set -euo pipefail
cd "$(dirname "$0")/.."
urdf=${1:-assets/leg.urdf}

skip() {
  echo "skipped: check_urdf of $urdf: $1"
  exit 0
}

if ! command -v check_urdf >/dev/null; then
  command -v apt-get >/dev/null || skip "no check_urdf, and no apt-get to install liburdfdom-tools"
  [ "$(id -u)" = 0 ] || skip "no check_urdf, and not root to apt-get install liburdfdom-tools"
  export DEBIAN_FRONTEND=noninteractive
  log=$(mktemp)
  apt=(apt-get -qq -o DPkg::Lock::Timeout=300)
  # A fresh machine may have no package lists yet: update once if the first try fails.
  if ! "${apt[@]}" install -y --no-install-recommends liburdfdom-tools >"$log" 2>&1; then
    "${apt[@]}" update >>"$log" 2>&1 || true
    "${apt[@]}" install -y --no-install-recommends liburdfdom-tools >>"$log" 2>&1 ||
      skip "apt-get could not install liburdfdom-tools ($(tail -n 1 "$log"))"
  fi
  rm -f "$log"
fi

if ! out=$(check_urdf "$urdf" 2>&1); then
  printf '%s\n' "$out"
  echo "check_urdf: $urdf does not parse" >&2
  exit 1
fi
if grep -qiE '^[[:space:]]*(error|warning)' <<<"$out" || ! grep -q 'Successfully Parsed XML' <<<"$out"; then
  printf '%s\n' "$out"
  echo "check_urdf: $urdf parses only with errors or warnings (above)" >&2
  exit 1
fi
echo "check_urdf: $urdf parses with no error or warning"
