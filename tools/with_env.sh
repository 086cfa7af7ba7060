#!/usr/bin/env bash
# Run one command inside the workspace environment: `bash tools/with_env.sh CMD ARGS...`
set -eo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
# shellcheck source=../env.sh
source "$here/env.sh"
exec "$@"
