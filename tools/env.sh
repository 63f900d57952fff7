# shellcheck shell=bash
# HUHR workspace environment. Source it from bash (not through a pipe):
#
#     . tools/env.sh
#
# Puts .venv first on PATH, makes the venv the underlying ament/CMake prefix
# (the ROS 2 Jazzy wheels install there), overlays the colcon install/ space
# if it has been built, and sets loopback-only ROS discovery and offscreen
# MuJoCo rendering. Existing ROS_DOMAIN_ID / RMW_IMPLEMENTATION / MUJOCO_GL
# values are kept; `make test` picks a random ROS_DOMAIN_ID before sourcing.

_huhr_root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
HUHR_ROOT="$_huhr_root"
HUHR_VENV="${HUHR_VENV:-$_huhr_root/.venv}"
export HUHR_ROOT HUHR_VENV

if [ ! -x "$HUHR_VENV/bin/python" ]; then
    echo "tools/env.sh: no venv at $HUHR_VENV; run 'make setup' first" >&2
    unset _huhr_root
    return 1 2>/dev/null || exit 1
fi

_huhr_prepend() {  # _huhr_prepend VAR DIR: put DIR first in the colon list VAR, once
    local var="$1" dir="$2" cur
    cur="${!var-}"
    case ":$cur:" in
        *":$dir:"*) ;;
        *) export "$var=$dir${cur:+:$cur}" ;;
    esac
}

export VIRTUAL_ENV="$HUHR_VENV"
_huhr_prepend PATH "$HUHR_VENV/bin"
_huhr_prepend AMENT_PREFIX_PATH "$HUHR_VENV"
_huhr_prepend CMAKE_PREFIX_PATH "$HUHR_VENV"

if [ -f "$_huhr_root/install/setup.bash" ]; then
    # colcon's setup script; it prepends install/<pkg> to PYTHONPATH, LD_LIBRARY_PATH, ...
    # shellcheck disable=SC1091
    . "$_huhr_root/install/setup.bash"
fi
# The operator command `huhr` (console script of huhr_bringup) lands in
# lib/huhr_bringup when setup.cfg follows the ROS convention (for `ros2 run`).
if [ -d "$_huhr_root/install/huhr_bringup/lib/huhr_bringup" ]; then
    _huhr_prepend PATH "$_huhr_root/install/huhr_bringup/lib/huhr_bringup"
fi

export RMW_IMPLEMENTATION="${RMW_IMPLEMENTATION:-rmw_fastrtps_cpp}"
export ROS_AUTOMATIC_DISCOVERY_RANGE="${ROS_AUTOMATIC_DISCOVERY_RANGE:-LOCALHOST}"
export ROS_DOMAIN_ID="${ROS_DOMAIN_ID:-0}"
# The wheels are ROS 2 Jazzy; an apt install's setup.bash sets the same (the recorder writes it as ros_distro).
export ROS_DISTRO="${ROS_DISTRO:-jazzy}"
export MUJOCO_GL="${MUJOCO_GL:-osmesa}"
export PYOPENGL_PLATFORM="${PYOPENGL_PLATFORM:-osmesa}"

unset -f _huhr_prepend
unset _huhr_root
