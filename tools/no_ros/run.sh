#!/usr/bin/env bash
# Run one command on a Python without ROS: `bash tools/no_ros/run.sh CMD ARGS...`
# (inside the workspace environment: rclpy and the interface packages cannot be imported).
set -eo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
export PYTHONPATH="$here${PYTHONPATH:+:$PYTHONPATH}"
exec "$@"
