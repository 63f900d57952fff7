"""Isolation: runs on different ROS domain IDs, localhost-only discovery, never see each
other's topics. Two publishers on two domains; `huhr topics` on each lists its own topic only."""

from __future__ import annotations

import json
import os
import random
import subprocess
import sys
import time
from pathlib import Path

PUBLISHER = Path(__file__).resolve().parent / "roundtrip_publisher.py"
SPEC = json.dumps({"frame_id": "base_link", "stamp": [1, 2], "thrust": [0.0] * 8, "saturated": [False] * 8,
                   "requested": [0.0] * 6, "unallocated": [0.0] * 6})


def _env(domain: int) -> dict[str, str]:
    return dict(os.environ, ROS_DOMAIN_ID=str(domain), ROS_AUTOMATIC_DISCOVERY_RANGE="LOCALHOST")


def _start(topic: str, domain: int) -> subprocess.Popen:
    proc = subprocess.Popen([sys.executable, str(PUBLISHER), topic, SPEC, "60"], stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                            text=True, env=_env(domain))
    deadline = time.monotonic() + 60
    assert proc.stdout is not None
    while time.monotonic() < deadline:
        line = proc.stdout.readline()
        if "READY" in line:
            return proc
        if not line and proc.poll() is not None:
            break
    proc.kill()
    raise AssertionError(f"publisher on domain {domain} did not start")


def test_two_domains_do_not_see_each_other() -> None:
    a, b = random.sample(range(150, 230), 2)
    topic_a, topic_b = f"/isolation_a_{a}", f"/isolation_b_{b}"
    pubs = [_start(topic_a, a), _start(topic_b, b)]
    try:
        for domain, own, foreign in ((a, topic_a, topic_b), (b, topic_b, topic_a)):
            seen = ""
            for _ in range(5):  # endpoint discovery can lag on a loaded machine: look again until our own topic shows
                proc = subprocess.run([sys.executable, "-m", "huhr_bringup.cli", "topics", "--window", "0.5"], capture_output=True,
                                      text=True, timeout=120, env=_env(domain))
                assert proc.returncode == 0, proc.stderr
                seen += proc.stdout
                if own in proc.stdout:
                    break
            assert own in seen, seen
            assert foreign not in seen, seen  # never, in any look
    finally:
        for p in pubs:
            p.kill()
            p.wait(timeout=10)
