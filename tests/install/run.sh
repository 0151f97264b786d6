#!/usr/bin/env bash
# The installed stairlab runs without its source tree: `cmake --install` into a temporary prefix,
# then, from a directory outside the checkout, the installed binary must find its own assets,
# prefer an edited URDF beside the user's experiment, plot with its installed script and say
# which files it loaded. Usage: tests/install/run.sh BUILD_DIR
set -euo pipefail
build=$(cd "$1" && pwd)
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cmake --install "$build" --prefix "$work/prefix" > /dev/null
bin="$work/prefix/bin/stairlab"
share="$work/prefix/share/stairlab"
fail() { echo "install test: $*" >&2; exit 1; }
# The first line of a string, without a pipe: under pipefail, `echo "$out" | head -1` fails at
# random (bash writes the string a line at a time, and head exits after the first one).
first_line() { printf '%s' "${1%%$'\n'*}"; }

"$bin" --version | grep -Eq '^stairlab [0-9.]+ \(commit ([0-9a-f]{12}|unknown)' || fail "--version: $("$bin" --version)"

# A user's experiment outside the checkout, naming stairlab's assets.
mkdir -p "$work/user" && cd "$work/user"
printf 'name: user-flat\nrobot:\n  urdf: assets/hrp4/hrp4.urdf\nscene: assets/scenes/flat.yaml\ngait:\n  footsteps: flat\nsimulation:\n  duration_s: 0.2\n' > flat.yaml
out=$("$bin" run flat.yaml --trace trace.csv)
[[ $(first_line "$out") == *"loaded flat.yaml (robot $share/assets/hrp4/hrp4.urdf, scene $share/assets/scenes/flat.yaml)"* ]] \
  || fail "expected the installed assets: $(first_line "$out")"
"$bin" plot trace.csv --out plots > /dev/null || fail "plot with the installed script"
ls plots/*.png > /dev/null 2>&1 || fail "plot wrote no PNG"

# An edited copy of the URDF beside the experiment wins over the installed one.
mkdir -p assets/hrp4 && cp "$share/assets/hrp4/hrp4.urdf" assets/hrp4/hrp4.urdf
printf '<!-- edited by the user -->\n' >> assets/hrp4/hrp4.urdf
out=$("$bin" run flat.yaml)
[[ $(first_line "$out") == *"(robot $work/user/assets/hrp4/hrp4.urdf,"* ]] \
  || fail "expected the user's URDF: $(first_line "$out")"
echo "install test: the installed binary ran from $work/user with its own data and the user's URDF"
