"""The errors of huhr_bag: every one is a ``BagError``, a HuhrError the ``huhr`` command reports as one line (exit 2)."""

from __future__ import annotations

from huhr_core.errors import HuhrError


class BagError(HuhrError):
    """A bag that is missing, unreadable or not what the tool needs, or a request a bag tool cannot do.

    The message names the path and the rule."""


class NotABagError(BagError):
    """The path is not a bag (``huhr bag doctor`` exits 2)."""


class MessageTypeError(BagError):
    """A message type that cannot be imported here."""


class RecorderParameterError(BagError):
    """A bad parameter of the recorder node: the recorder prints the message as one line and exits 2."""
