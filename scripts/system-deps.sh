#!/usr/bin/env bash
# Installs the Debian packages RoCS needs that PyPI cannot provide:
#   - libusb/libgl/libegl/libgomp: Open3D's wheel links against them (import fails without).
#     Open3D is only in the `open3d` and `test` extras (RoCS never imports it; the tests
#     read `rocs inspect`'s PLY files with it): ROCS_WITHOUT_OPEN3D=1 leaves them out;
#   - default-jre-headless: owlready2 runs the HermiT reasoner on Java;
#   - swi-prolog-nox: the semweb/rdf_db test loads our Turtle as KnowRob would;
#   - postgresql: the shared-store tests start their own server;
#   - ros-core and the rospy message packages: the live ROS backend and its test (roscore).
#   - postgresql: the shared-store tests start a throwaway server (initdb, pg_ctl).
#   - ros-core + python3-*-msgs: the live ROS backend (rospy) and its test's roscore.
#   - chromium + chromium-driver: the KB browser's test drives headless Chromium (selenium).
# As root it installs what is missing; otherwise it prints the exact apt line and fails,
# because a half-installed machine gives confusing errors much later.
set -euo pipefail
PKGS=(default-jre-headless swi-prolog-nox postgresql
      ros-core python3-rospy python3-sensor-msgs python3-std-msgs python3-geometry-msgs python3-trajectory-msgs
      chromium chromium-driver)
OPEN3D_PKGS=(libusb-1.0-0 libgl1 libegl1 libgomp1)
[ "${ROCS_WITHOUT_OPEN3D:-0}" = 1 ] || PKGS+=("${OPEN3D_PKGS[@]}")
missing=()
for p in "${PKGS[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
# A JRE counts as present when some java is on PATH (this machine ships OpenJDK outside apt).
if command -v java >/dev/null 2>&1; then
  missing=("${missing[@]/default-jre-headless}")
fi
missing=($(printf '%s\n' "${missing[@]}" | grep -v '^$' || true))
[ ${#missing[@]} -eq 0 ] && exit 0
if [ "$(id -u)" -ne 0 ]; then
  echo "RoCS needs these system packages. Run as root:" >&2
  echo "  apt-get update && apt-get install -y --no-install-recommends ${missing[*]}" >&2
  exit 1
fi
echo "installing system packages: ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
apt-get update -qq
apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
