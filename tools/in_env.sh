#!/usr/bin/env bash
# Run one command inside the HUHR workspace environment (tools/env.sh):
#
#     tools/in_env.sh python -m pytest tests
#     tools/in_env.sh huhr demo
#
# With HUHR_FRESH_DOMAIN=1 it first picks a random ROS_DOMAIN_ID in 1..100,
# so that concurrent test runs on one machine do not see each other.
set -eo pipefail
if [ "$#" -eq 0 ]; then
    echo "usage: $0 COMMAND [ARGS...]" >&2
    exit 2
fi
if [ "${HUHR_FRESH_DOMAIN:-0}" = 1 ]; then
    ROS_DOMAIN_ID=$(( (RANDOM ^ $$) % 100 + 1 ))
    export ROS_DOMAIN_ID
fi
# shellcheck source=tools/env.sh
. "$(dirname "${BASH_SOURCE[0]}")/env.sh"
exec "$@"
