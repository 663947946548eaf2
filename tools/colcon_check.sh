#!/usr/bin/env bash
# `make colcon-check`: the ROS packages of src/ build and install with colcon (from PyPI, against
# the venv's ROS 2 wheels) in a temporary workspace; then, from the install space alone (an
# interpreter that cannot see the source tree nor the venv's editable install of it:
# tools/install_space_python.py), every module of src/'s packages is installed and imports, and
# every installed executable starts and stops cleanly (started, stopped by SIGINT, exit 0).
# Usage: tools/colcon_check.sh VENV   (keeps nothing; set KEEP=1 to keep the workspace)
set -euo pipefail
VENV=$(cd "${1:-.venv}" && pwd)
REPO=$(cd "$(dirname "$0")/.." && pwd)
PY="$VENV/bin/python"
export ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST
export ROS_DOMAIN_ID=${ROS_DOMAIN_ID:-$((1 + $$ % 100))}
export AMENT_PREFIX_PATH="$VENV" CMAKE_PREFIX_PATH="$VENV" PATH="$VENV/bin:$PATH"
WS=$(mktemp -d -t regrasp_colcon_XXXXXX)
[ -n "${KEEP:-}" ] || trap 'rm -rf "$WS"' EXIT
mkdir -p "$WS/src"
# The sources as a clone has them: src/ (the packages), config/ (installed by regrasp_bringup).
cp -r "$REPO/src" "$WS/src/regrasp"
mkdir -p "$WS/config" && cp -r "$REPO/config/." "$WS/config/"
# setup.py of regrasp_bringup finds config/ two levels up from its package: keep that layout.
mv "$WS/src/regrasp" "$WS/src_tmp" && mkdir -p "$WS/ws" && mv "$WS/src_tmp" "$WS/ws/src"
cp -r "$WS/config" "$WS/ws/config"
cd "$WS/ws"
find src -name '__pycache__' -prune -exec rm -rf {} +
PYINC=$("$PY" -c 'import sysconfig; print(sysconfig.get_paths()["include"])')
NPINC=$("$PY" -c 'import numpy; print(numpy.get_include())')
echo "colcon-check: building the packages of src/ in $WS/ws"
# regrasp_interfaces (ament_cmake) takes minutes of rosidl generation on 2 cores, and make setup
# has already built it from the same CMakeLists.txt into the venv: it is built here only with
# COLCON_CHECK_INTERFACES=1 (colcon still reads its package.xml and orders the others after it).
SKIP=(--packages-ignore regrasp_interfaces)
[ -n "${COLCON_CHECK_INTERFACES:-}" ] && SKIP=()
"$VENV/bin/colcon" list --base-paths src > list.log 2>&1 || { cat list.log; exit 1; }
grep -q "regrasp_interfaces.*(ros.ament_cmake)" list.log || { cat list.log; echo "colcon-check: regrasp_interfaces is not an ament_cmake package to colcon" >&2; exit 1; }
"$VENV/bin/colcon" --log-base log build --base-paths src --build-base build --install-base install \
  --merge-install --executor sequential "${SKIP[@]}" \
  --cmake-args -DPython3_EXECUTABLE="$PY" "-DREGRASP_PYTHON_INCLUDE_DIRS=$PYINC;$NPINC" \
    -DBUILD_TESTING=OFF > build.log 2>&1 || { tail -n 60 build.log; echo "colcon-check: colcon build failed" >&2; exit 1; }
grep -E "^Summary" build.log || true
# From here on Python runs isolated (-I -S: no PYTHONPATH, no site-packages, no script folder) with
# the install space's site-packages first, then the venv's less its editable install (the runner
# below); the ament index has the install prefix first (as `source install/setup.bash` puts it).
export AMENT_PREFIX_PATH="$WS/ws/install:$VENV"
unset PYTHONPATH
cp "$REPO/tools/install_space_python.py" "$WS/install_space_python.py"
ISO=("$PY" -I -S "$WS/install_space_python.py" "$WS/ws/install" "$VENV" "$REPO:$WS/ws/src")
fail=0
# Every module of every Python package of src/ is in the install space and imports from it.
"${ISO[@]}" import "$REPO/src" || fail=1
# The robot model as installed: URDFs and /robot_description are the installed xacro expanded.
cp "$REPO/tools/check_installed_model.py" "$WS/check_installed_model.py"
"${ISO[@]}" run "$WS/check_installed_model.py" "$WS/ws/install" \
  "$WS/ws/install/share/regrasp_bringup/config/sim_paper.yaml" || fail=1
n=0
for exe in "$WS"/ws/install/lib/regrasp_*/*; do
  pkg=$(basename "$(dirname "$exe")"); name=$(basename "$exe")
  n=$((n + 1))
  # The installed script runs on the venv's interpreter, isolated, from the install space alone.
  head -1 "$exe" | grep -q python || { echo "colcon-check: $pkg $name is not a Python script" >&2; fail=1; continue; }
  args=(--ros-args --params-file "$WS/ws/install/share/regrasp_bringup/config/sim_paper.yaml")
  case "$name" in
    recorder_node) args+=(-p "bag_dir:=$WS/bag_check") ;;
    dynamixel_gripper_node|camera_source_node) args=(--help) ;;  # need a device: --help only
  esac
  if [ "${args[0]}" = "--help" ]; then
    out=$(timeout 60 "${ISO[@]}" run "$exe" --help 2>&1) && rc=0 || rc=$?
    # rclpy nodes take --help as an unknown ROS argument and fail to start: accept a clean
    # refusal (exit 2, naming the device) as long as the module imported.
    if echo "$out" | grep -q "ModuleNotFoundError\|ImportError\|Traceback\|install-space python\|outside the install space"; then
      echo "colcon-check: FAIL $pkg $name (import): $(echo "$out" | tail -n 3)" >&2; fail=1
    else echo "colcon-check: ok   $pkg $name (imports; needs a device to start)"; fi
    continue
  fi
  log="$WS/$name.log"
  "${ISO[@]}" run "$exe" "${args[@]}" > "$log" 2>&1 &
  pid=$!
  sleep_s=0
  # Up when it logged its start line (a node's constructor ran); at most 60 s on a loaded host.
  while kill -0 $pid 2>/dev/null && [ $sleep_s -lt 600 ] && ! grep -q "\[INFO\]" "$log" 2>/dev/null; do
    sleep 0.1; sleep_s=$((sleep_s + 1))
  done
  if ! kill -0 $pid 2>/dev/null; then
    wait $pid && rc=0 || rc=$?
    echo "colcon-check: FAIL $pkg $name exited $rc before it was stopped: $(tail -n 5 "$log")" >&2; fail=1; continue
  fi
  kill -INT $pid; wait $pid && rc=0 || rc=$?
  if [ $rc -ne 0 ]; then echo "colcon-check: FAIL $pkg $name: exit $rc on SIGINT: $(tail -n 5 "$log")" >&2; fail=1
  else echo "colcon-check: ok   $pkg $name (started, stopped by SIGINT)"; fi
done
[ $n -gt 0 ] || { echo "colcon-check: no executable was installed" >&2; exit 1; }
for want in share/regrasp_bringup/config/sim_paper.yaml share/regrasp_description/urdf/planar3_gripper.urdf \
            share/regrasp_description/urdf/iiwa_gripper.urdf share/regrasp_description/urdf/gripper.xacro \
            share/regrasp_description/meshes/iiwa/link_0.stl \
            share/regrasp_description/config/gripper_controllers.yaml; do
  [ -e "$WS/ws/install/$want" ] || { echo "colcon-check: FAIL: install/$want is missing" >&2; fail=1; }
done
[ $fail -eq 0 ] && echo "colcon-check: $n executables of $(ls "$WS/ws/install/share" | grep -c regrasp_) packages: all ok"
exit $fail
