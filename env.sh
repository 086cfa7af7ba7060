# Put the built workspace into the current shell:   source env.sh
# (after `make build`, `make run` or `make test` has created .venv and install/).
# Then any node starts by hand, on both set-ups:
#   ros2 run quad_sim sim_node --ros-args --params-file config/hover.yaml
# `ros2` is the stock install's own, or with the wheels the workspace's
# (.venv/bin/ros2 -> tools/ros2_wheel; README "Using the nodes by hand").
_hover_root="$(cd "$(dirname "${BASH_SOURCE[0]:-$0}")" && pwd)"
if [ ! -d "$_hover_root/.venv" ] || [ ! -f "$_hover_root/install/setup.bash" ]; then
    echo "env.sh: run 'make build' in $_hover_root first" >&2
    return 1 2>/dev/null || exit 1
fi
# shellcheck disable=SC1091
source "$_hover_root/.venv/bin/activate"
if [ "${ROS_DISTRO:-}" != "jazzy" ]; then
    # ROS 2 from wheels: the venv itself is the underlay prefix.
    export AMENT_PREFIX_PATH="$VIRTUAL_ENV${AMENT_PREFIX_PATH:+:$AMENT_PREFIX_PATH}"
    export ROS_DISTRO=jazzy
    export ROS_VERSION=2
    export ROS_PYTHON_VERSION=3
fi
# shellcheck disable=SC1091
COLCON_TRACE= source "$_hover_root/install/setup.bash" 2>/dev/null
# Safe default: discovery stays on this host unless the caller opened it up.
export ROS_AUTOMATIC_DISCOVERY_RANGE="${ROS_AUTOMATIC_DISCOVERY_RANGE:-LOCALHOST}"
# Executables of the workspace on PATH too (sim_node --ros-args ...).
for _pkg in quad_sim fuzzy_hover_control; do
    case ":$PATH:" in *":$_hover_root/install/$_pkg/lib/$_pkg:"*) ;;
        *) PATH="$_hover_root/install/$_pkg/lib/$_pkg:$PATH" ;; esac
done
export PATH
unset _hover_root _pkg
