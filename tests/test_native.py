"""regressor_ctrl._native: C++ output captured at the file descriptors, made messages."""

from __future__ import annotations

import os
import sys

from regressor_ctrl._native import exception_text, native_messages, native_output


def test_both_descriptors_are_captured_and_restored(capfd):
    print("python before", flush=True)
    with native_output() as out:
        os.write(1, b"Warning - from stdout\n")
        os.write(2, b"Error:   from stderr\n         at line 7 in /x/link.cpp\n")
    assert out.raw.startswith(b"Warning - from stdout\nError:   from stderr\n")
    assert out.messages == ["Warning - from stdout", "from stderr"]
    os.write(1, b"after\n")
    sys.stderr.write("err after\n")
    assert capfd.readouterr() == ("python before\nafter\n", "err after\n")


def test_console_bridge_levels_locations_duplicates_and_final_periods_are_dropped():
    text = (
        "Error:   Geometry tag contains no child element.\n"
        "         at line 294 in /project/urdfdom/urdf_parser/src/link.cpp\n"
        "Error:   Geometry tag contains no child element.\n\n"
        "WARNING: Nan, Inf or huge value in QACC at DOF 0...\n"
    )
    assert native_messages(text) == [
        "Geometry tag contains no child element",
        "Nan, Inf or huge value in QACC at DOF 0...",
    ]


def test_pinocchios_exception_header_is_dropped():
    exc = ValueError(
        "From file: /project/src/parsers/mjcf/mjcf-graph.cpp\\nin function: void f()\n"
        "at line: 726\nmessage:\nhfields are not supported yet\n"
    )
    assert exception_text(exc) == "hfields are not supported yet"
    assert exception_text(RuntimeError("  plain\n text ")) == "plain text"
