#!/usr/bin/env bash
# Installs the Debian packages listed in toolchain/packages.txt that are missing.
# Idempotent and silent when everything is there; runs `apt-get update` only when it has to
# install something. Needs root (or sudo) only in that case.
set -euo pipefail

here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
list="${here}/packages.txt"
check_only=0
[[ "${1:-}" == "--check" ]] && check_only=1   # report what is missing, install nothing

is_installed() {  # package name
  [[ "$(dpkg-query -W -f='${db:Status-Status}' "$1" 2>/dev/null || true)" == "installed" ]]
}

missing=()
while read -r pkg check _; do
  [[ -z "${pkg}" || "${pkg}" == \#* ]] && continue
  if [[ "${check:-}" == cmd:* ]] && command -v "${check#cmd:}" >/dev/null 2>&1; then
    continue
  fi
  is_installed "${pkg}" || missing+=("${pkg}")
done < "${list}"

if [[ ${#missing[@]} -eq 0 ]]; then
  exit 0
fi

if [[ ${check_only} -eq 1 ]]; then
  echo "setup-host: missing: ${missing[*]}"
  exit 1
fi
echo "setup-host: installing missing Debian packages: ${missing[*]}"
if ! command -v apt-get >/dev/null 2>&1; then
  echo "setup-host: apt-get not found; install these packages by hand: ${missing[*]}" >&2
  exit 1
fi
sudo_cmd=()
if [[ "$(id -u)" -ne 0 ]]; then
  if command -v sudo >/dev/null 2>&1; then
    sudo_cmd=(sudo)
  else
    echo "setup-host: not root and no sudo; install these packages as root: ${missing[*]}" >&2
    exit 1
  fi
fi
export DEBIAN_FRONTEND=noninteractive
"${sudo_cmd[@]}" apt-get update -qq
"${sudo_cmd[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
echo "setup-host: done"
