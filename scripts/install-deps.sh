#!/bin/sh
# Install the Debian packages listed in scripts/deps.txt that are missing.
# As root this runs apt-get directly, otherwise through sudo when it exists;
# failing both it prints the exact command to run and stops.
set -eu
here=$(cd "$(dirname "$0")" && pwd)
list="$here/deps.txt"
[ -n "${1:-}" ] && list="$1"

missing=""
for pkg in $(sed -e 's/#.*//' "$list"); do
	if ! dpkg-query -W -f='${Status}' "$pkg" 2>/dev/null | grep -q "install ok installed"; then
		missing="$missing $pkg"
	fi
done
[ -z "$missing" ] && exit 0

echo "fruitcool: missing Debian packages:$missing" >&2
if [ "$(id -u)" -eq 0 ]; then
	apt_get="apt-get"
elif command -v sudo >/dev/null 2>&1 && sudo -n true 2>/dev/null; then
	apt_get="sudo apt-get"
else
	echo "fruitcool: run this, then try again:" >&2
	echo "  sudo apt-get install -y$missing" >&2
	exit 1
fi
export DEBIAN_FRONTEND=noninteractive
# The package lists may be stale or absent on a fresh machine.
$apt_get update -qq >&2 || true
$apt_get install -y -qq --no-install-recommends $missing >&2
