"""What the C++ libraries print: captured at the file descriptors, turned into messages.

urdfdom (through console_bridge), Pinocchio's MJCF parser, coal's assimp mesh loader and
MuJoCo write their diagnostics straight to the process's file descriptors 1 and 2 (C++
``std::cout`` / ``stderr``), not into the exceptions they raise: without a redirect the
text lands on the user's terminal, out of order with Python's output, and the exception
says only "cannot parse". :func:`native_output` points both descriptors at a temporary
file around a C++ call (``os.dup2``) and restores them afterwards; the loaders put what
was captured into their error (:class:`~regressor_ctrl.exceptions.UrdfError`,
:class:`~regressor_ctrl.exceptions.MjcfError`) or, for a file that was accepted, into one
:class:`~regressor_ctrl.exceptions.NativeMessageWarning`.
"""

from __future__ import annotations

import contextlib
import os
import sys
import tempfile
from collections.abc import Iterator

__all__ = ["NativeOutput", "exception_text", "native_messages", "native_output"]


class NativeOutput:
    """The bytes C++ code wrote to the redirected descriptors (filled on exit)."""

    def __init__(self) -> None:
        self.raw = b""

    @property
    def text(self) -> str:
        """The captured bytes as text (undecodable bytes replaced)."""
        return self.raw.decode("utf-8", "replace")

    @property
    def messages(self) -> list[str]:
        """:func:`native_messages` of :attr:`text`."""
        return native_messages(self.text)


@contextlib.contextmanager
def native_output(fds: tuple[int, ...] = (1, 2)) -> Iterator[NativeOutput]:
    """Capture what is written to the file descriptors ``fds`` meanwhile.

    Python's own ``sys.stdout`` / ``sys.stderr`` are flushed before and after, so their
    buffered text is not captured. Without usable descriptors (an embedded interpreter)
    nothing is captured and the body runs unchanged.

    Yields
    ------
    NativeOutput
        Its :attr:`~NativeOutput.raw` holds the captured bytes once the block is left.
    """
    captured = NativeOutput()
    for stream in (sys.stdout, sys.stderr):
        with contextlib.suppress(Exception):
            stream.flush()
    saved: list[tuple[int, int]] = []
    try:
        for fd in fds:
            saved.append((fd, os.dup(fd)))
    except (OSError, ValueError):
        for _, copy in saved:
            os.close(copy)
        yield captured
        return
    try:
        with tempfile.TemporaryFile() as tmp:
            for fd, _ in saved:
                os.dup2(tmp.fileno(), fd)
            try:
                yield captured
            finally:
                for stream in (sys.stdout, sys.stderr):
                    with contextlib.suppress(Exception):
                        stream.flush()
                for fd, copy in saved:
                    os.dup2(copy, fd)
                tmp.seek(0)
                captured.raw = tmp.read()
    finally:
        for _, copy in saved:
            os.close(copy)


#: Prefixes of the lines console_bridge writes (urdfdom's reasons).
_LEVELS = ("Error:", "Warning:", "Info:", "Debug:", "WARNING:", "ERROR:")


def native_messages(text: str) -> list[str]:
    """Return the distinct messages of captured C++ output, in order, without locations.

    console_bridge writes ``Error:   <reason>`` then ``at line N in <file>.cpp``: the
    reason is kept, its level prefix and the location dropped. Other non-empty lines
    (Pinocchio's ``Warning - Only texture with files are supported``, MuJoCo's
    ``WARNING: ...``) are kept as written.
    """
    out: list[str] = []
    for line in text.splitlines():
        line = " ".join(line.split())
        if not line or (line.startswith("at line ") and " in " in line):
            continue
        for level in _LEVELS:
            if line.startswith(level):
                line = line[len(level) :].strip()
                break
        if line.endswith(".") and not line.endswith(".."):
            line = line[:-1]
        if line and line not in out:
            out.append(line)
    return out


def exception_text(exc: BaseException) -> str:
    """Return a C++ exception's message without Pinocchio's location header, one line.

    Pinocchio and coal format their exceptions as ``From file: ... in function: ... at
    line: ... message: <text>``; the ``<text>`` is returned (with its ``Hint:`` lines).
    Other exceptions give their text with the whitespace collapsed.
    """
    text = str(exc).strip()
    if "message:" in text and text.startswith("From file:"):
        text = text.split("message:", 1)[1]
    return " ".join(text.split())
