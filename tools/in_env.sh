#!/usr/bin/env bash
# Run one command inside the HUHR workspace environment (tools/env.sh):
#
#     tools/in_env.sh python -m pytest tests
#     tools/in_env.sh huhr demo
#
# With HUHR_FRESH_DOMAIN=1 it first takes a ROS_DOMAIN_ID in 1..100 that no other such command
# on this machine holds, so that concurrent test runs do not see each other (a global topic such
# as /clock from another run would drive this run's nodes). The domain is held by a lock file in
# ${HUHR_DOMAIN_LOCKS:-/tmp/huhr-ros-domains} (flock), taken before the command starts and kept
# by it and its children until they exit; it starts the search at a random domain.
set -eo pipefail
if [ "$#" -eq 0 ]; then
    echo "usage: $0 COMMAND [ARGS...]" >&2
    exit 2
fi
if [ "${HUHR_FRESH_DOMAIN:-0}" = 1 ]; then
    locks="${HUHR_DOMAIN_LOCKS:-/tmp/huhr-ros-domains}"
    mkdir -p "$locks"
    first=$(( (RANDOM ^ $$) % 100 ))
    ROS_DOMAIN_ID=""
    for i in $(seq 0 99); do
        d=$(( (first + i) % 100 + 1 ))
        exec 9>"$locks/$d.lock"
        if flock -n 9; then ROS_DOMAIN_ID=$d; break; fi
        exec 9>&-
    done
    if [ -z "$ROS_DOMAIN_ID" ]; then
        echo "$0: every ROS domain 1..100 is held by another HUHR run on this machine ($locks)" >&2
        exit 1
    fi
    export ROS_DOMAIN_ID
fi
# shellcheck source=tools/env.sh
. "$(dirname "${BASH_SOURCE[0]}")/env.sh"
exec "$@"
