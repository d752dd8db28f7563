"""Writing MJCF elements: the one number format of every generated MJCF file.

Numbers are written with Python's shortest round-trip representation (``repr`` of the float, a
trailing ``.0`` dropped), so a value read back by MuJoCo or Pinocchio is the float that was
written, and files regenerate byte-identically.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET

import numpy as np


def mjcf_numbers(values: object) -> str:
    """Space-separated text of a number or an array of numbers."""
    arr = np.atleast_1d(np.asarray(values, dtype=float))
    return " ".join(repr(float(v)).removesuffix(".0") for v in arr)


def sub_element(parent: ET.Element, tag: str, **attrs: object) -> ET.Element:
    """A child ``<tag>`` of ``parent``; strings are written as given, numbers by
    :func:`mjcf_numbers`."""
    el = ET.SubElement(parent, tag)
    for k, v in attrs.items():
        el.set(k, v if isinstance(v, str) else mjcf_numbers(v))
    return el
