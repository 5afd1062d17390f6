#!/usr/bin/env bash
# Sets up a Debian 12 machine for the testbed, builds it, and runs something:
#   scripts/bootstrap.sh run    install packages, build, run the default scenario (embedded defaults)
#   scripts/bootstrap.sh test   install packages, build, run the whole test suite
#   scripts/bootstrap.sh build  install packages and build only
# Environment: BUILD_DIR (default: build), OUT_DIR (default: out/two_wheel_damping),
#              CTEST_ARGS (extra ctest arguments, e.g. "-L unit").
# Missing Debian packages are installed when run as root; otherwise the exact apt-get line is
# printed and the script stops.
set -euo pipefail

mode=${1:-}
case "$mode" in
  run|test|build) ;;
  -h|--help|"")
    sed -n '2,10p' "$0" | sed 's/^# \{0,1\}//'
    [ -n "$mode" ] && exit 0 || exit 2 ;;
  *) echo "bootstrap.sh: unknown mode '$mode' (use run, test or build)" >&2; exit 2 ;;
esac

root=$(cd "$(dirname "$0")/.." && pwd)
cd "$root"
build=${BUILD_DIR:-build}

# Debian packages the build, the tests and the README's commands need.
packages=(
  cmake ninja-build g++ pkg-config
  cyclonedds-dev cyclonedds-tools
  libeigen3-dev libspdlog-dev libfmt-dev libyaml-cpp-dev libcli11-dev nlohmann-json3-dev
  libgtest-dev libgmock-dev
  can-utils iproute2 gnuplot-nox openssl
  qemu-system-x86 busybox-static cpio xz-utils tshark
  python3-can rt-tests
  libcpp-httplib-dev nodejs chromium
)

missing=()
# Debian's nodejs has npm apart; a nodejs package that carries npm itself (NodeSource) conflicts
# with Debian's npm, so npm is asked for only when the command is missing.
command -v npm >/dev/null 2>&1 || missing+=(npm)
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done
if [ ${#missing[@]} -gt 0 ]; then
  if [ "$(id -u)" -ne 0 ]; then
    echo "bootstrap.sh: missing Debian packages. Install them with:" >&2
    echo "  sudo apt-get install -y ${missing[*]}" >&2
    exit 1
  fi
  echo "bootstrap.sh: installing ${missing[*]}" >&2
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -q
  apt-get install -y -q --no-install-recommends "${missing[@]}"
fi

cmake -S . -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo
cmake --build "$build" -j"$(nproc)"

case "$mode" in
  build) ;;
  run)
    out=${OUT_DIR:-out/two_wheel_damping}
    "$build/bin/hil" run config/scenarios/two_wheel_damping.yaml --out "$out"
    ;;
  test)
    # The browser test (Debian's chromium driven by playwright-core) and the recordings' check
    # with the MCAP reference reader (@mcap/core) run on Node.js; versions pinned in tests/js.
    npm ci --prefix tests/js --no-audit --no-fund --loglevel=error
    # shellcheck disable=SC2086
    ctest --test-dir "$build" --output-on-failure -j"$(nproc)" ${CTEST_ARGS:-}
    ;;
esac
