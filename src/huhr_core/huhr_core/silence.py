"""When a sensor sample ends a silence that a controller's watchdog can see.

A controller node judges an input *silent at step t* when its newest sample stamped before t is
older than ``safety.watchdog_timeout`` (huhr_ros.watchdog). When an input comes back after a
dropout, its first sample (stamped s) decides whether the input is silent at the next step
s + period, but only if the node has it when it handles that step. In lockstep, the next step
starts with the ``/clock`` tick s + period, which DDS may deliver before the sample: DDS orders
the samples of one topic, not those of two topics. So a lockstep driver (the sim bridge) and
``huhr replay`` wait until every reader has acknowledged such a sample before they send the
next tick. :func:`ends_silence` says which samples need it. Pure Python.
"""

from __future__ import annotations


def ends_silence(previous_ns: int | None, stamp_ns: int, period_ns: int, timeout_ns: int) -> bool:
    """Whether a sample stamped ``stamp_ns``, after one stamped ``previous_ns`` (None: the first),
    decides the input's silence at the next step: without it, the input would be silent there.

    The first sample of an input never does (an input never seen is not judged)."""
    return previous_ns is not None and (stamp_ns + period_ns) - previous_ns > timeout_ns
