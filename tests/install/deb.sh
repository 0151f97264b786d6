#!/usr/bin/env bash
# The Debian package (`make deb`, CPack) installs and runs: dpkg -i, then the installed
# /usr/bin/stairlab climbs one flat step from a directory outside the checkout with the packaged
# data, then the package is removed. Needs root (dpkg); CI runs it (.ci/run).
set -euo pipefail
cd "$(dirname "$0")/../.."
make deb > /dev/null   # reuses build/ (the binary the tests ran), reconfigured without the tests
debs=(build/stairlab_*.deb)
deb=${debs[0]}
if dpkg-query -W -f='${Status}' stairlab 2>/dev/null | grep -q "install ok installed"; then
  echo "deb test: a stairlab package is already installed; not replacing it" >&2
  exit 1
fi
DEBIAN_FRONTEND=noninteractive apt-get install -y -qq "./$deb" > /dev/null
trap 'dpkg -r stairlab > /dev/null' EXIT
work=$(mktemp -d)
cd "$work"
/usr/bin/stairlab --version
out=$(/usr/bin/stairlab run /usr/share/stairlab/experiments/flat-walk.yaml simulation.duration_s=1.0)
# No `echo "$out" | head` here: under pipefail it fails at random (bash writes the string a line
# at a time, and head exits after the lines it wants).
first=${out%%$'\n'*}
echo "$first"
[[ $first == *"(robot /usr/share/stairlab/assets/hrp4/hrp4.urdf,"* ]] || { echo "deb test: not the packaged URDF: $first" >&2; exit 1; }
rm -rf "$work"
echo "deb test: $(basename "$deb") installed, ran from outside the checkout, removed"
