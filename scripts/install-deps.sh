#!/usr/bin/env bash
# Installs stairlab's dependencies from Debian 12 packages. Idempotent. `install-deps.sh run`:
# only what building and running the stairlab binary needs (`make run`); `deb`: that and
# dpkg-shlibdeps (`make deb`); no argument: the tests' and benchmarks' too (`make test`).
set -euo pipefail
packages=(
  cmake g++ make pkg-config git
  libbullet-dev libbullet-extras-dev   # physics (float64 libraries are used)
  libmujoco-dev                        # second physics engine (scene.engine: mujoco)
  libeigen3-dev                        # linear algebra
  liburdfdom-dev                       # URDF parsing
  libnlopt-cxx-dev                     # derivative-free gain tuning
  libsqlite3-dev sqlite3               # results database
  libyaml-cpp-dev                      # experiment and scene files
  libcli11-dev                         # command line
  python3-matplotlib                   # stairlab plot, stairlab report
  libpng-dev                           # stairlab filmstrip (PNG)
  libjs-three                          # stairlab replay (three.js inlined in the page)
)
if [ "${1:-all}" = deb ]; then
  packages+=(dpkg-dev)                   # make deb: CPack's dependency list from dpkg-shlibdeps
elif [ "${1:-all}" != run ]; then
  packages+=(
    libgtest-dev                         # tests
    libbenchmark-dev                     # benchmarks
    libalglib-dev                        # second QP solver, tests only
    slurmctld slurmd slurm-client munge  # tests/slurm: a single-node Slurm on localhost
    chromium                             # replay page tests (headless)
    dpkg-dev                             # tests/install/deb.sh (make deb, run by CI)
    clang-14 libclang-rt-14-dev          # fuzz/run.sh, fuzz/sanitize.sh: libFuzzer, ASan, UBSan
  )
fi
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  SUDO=""; [ "$(id -u)" -ne 0 ] && SUDO=sudo
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi
