"""The one rule for class and instance names, applied at every door that lets a name in.

A class name is ASCII: a letter, then letters, digits, ``_`` or ``-``, at most
:data:`MAX_NAME_LENGTH` characters (``metal_box``, ``to_go_cup``). An instance name is
``<class>_<number>`` and an observation name ``<class>_<number>_<repetition>``, the numbers
ASCII digits without leading zeros. Everything a name reaches (clingo terms, IRIs, CSV,
Markdown, a terminal) then takes it without surprises; the exporters still escape, for
stores written before this rule.

Refusing instead of folding is the point: Python's ``int`` reads ``'١'`` (ARABIC-INDIC
DIGIT ONE) as 1, which silently merged ``zz_١_1`` with ``zz_1``.
"""

from __future__ import annotations

import re
import unicodedata

from rocs.core.errors import RocsError

MAX_NAME_LENGTH = 64
# The store's name columns hold 255 characters; an instance name adds "_<number>".
_CLASS = re.compile(r"[A-Za-z][A-Za-z0-9_\-]*", re.ASCII)
_NUMBER = re.compile(r"[1-9][0-9]*", re.ASCII)

RULE = f"a letter, then ASCII letters, digits, '_' or '-', at most {MAX_NAME_LENGTH} characters"


def describe_char(char: str) -> str:
    """``'\\x00' (U+0000 NULL)``: a character as a reader can see it, whatever it is."""
    name = unicodedata.name(char, None) or {"\x00": "NULL"}.get(char) or unicodedata.category(char)
    return f"{char!r} (U+{ord(char):04X} {name})"


def _offending(name: str) -> str:
    for char in name:
        if not (char.isascii() and (char.isalnum() or char in "_-")):
            return describe_char(char)
    return ""


def check_class_name(name: str, where: str = "class name") -> str:
    """Return ``name`` when it follows the rule, else raise a :class:`RocsError` saying
    which character or what is wrong; ``where`` names the door (``"size.csv:4"``)."""
    if not isinstance(name, str):
        raise RocsError(f"{where}: expected a name, got {type(name).__name__}")
    if not name:
        raise RocsError(f"{where}: empty class name; a class name is {RULE}")
    if len(name) > MAX_NAME_LENGTH:
        raise RocsError(f"{where}: class name {shorten(name)} has {len(name)} characters, more than {MAX_NAME_LENGTH}")
    if not _CLASS.fullmatch(name):
        bad = _offending(name)
        what = f"contains {bad}" if bad else "does not start with a letter"
        raise RocsError(f"{where}: class name {shorten(name)} {what}; a class name is {RULE}")
    return name


def check_number(text: str, what: str, where: str, maximum: int) -> int:
    """An instance or repetition number: ASCII digits, no leading zero, 1..``maximum``."""
    if not _NUMBER.fullmatch(text):
        bad = _offending(text)
        if bad:
            raise RocsError(f"{where}: {what} {shorten(text)} contains {bad}; numbers are ASCII digits 0-9")
        raise RocsError(f"{where}: {what} {shorten(text)} is not a number from 1 without leading zeros")
    # The length test first: int() of a million digits is itself slow.
    if len(text) > len(str(maximum)) or int(text) > maximum:
        raise RocsError(f"{where}: {what} {shorten(text)} is above the limit {maximum} (see `limits` in the configuration)")
    return int(text)


def split_instance(name: str, where: str, max_number: int) -> tuple[str, int]:
    """``metal_box_3`` as ``("metal_box", 3)``, checked; raise naming ``where``."""
    cls, sep, number = name.rpartition("_")
    if not sep:
        raise RocsError(f"{where}: instance name {shorten(name)} is not <class>_<number>")
    check_class_name(cls, where)
    return cls, check_number(number, "instance number", where, max_number)


def check_instance_name(name: str, where: str = "instance name", max_number: int = 10**9) -> str:
    split_instance(name, where, max_number)
    return name


def check_names(names: list[str], option: str, *, instances_allowed: bool = True) -> list[str]:
    """Names given on a command line (``--classes``, ``--available``): each a class or,
    when allowed, an instance; a name given twice is an error rather than work done twice."""
    seen: set[str] = set()
    for name in names:
        if instances_allowed and _looks_like_instance(name):
            check_instance_name(name, option)
        else:
            check_class_name(name, option)
        if name in seen:
            raise RocsError(f"{option}: {name} is listed twice")
        seen.add(name)
    return names


def _looks_like_instance(name: str) -> bool:
    head, sep, tail = name.rpartition("_")
    return bool(sep and head and tail and tail.isascii() and tail.isdigit())


def shorten(text: str, limit: int = 60) -> str:
    """``repr`` of ``text`` cut to ``limit`` characters: a message about a huge value must
    not itself be huge, and repr shows control characters as escapes."""
    if len(text) <= limit:
        return repr(text)
    return repr(text[:limit]) + f"... ({len(text)} characters)"


_CONTROL = re.compile(r"[\x00-\x08\x0b-\x1f\x7f-\x9f\u2028\u2029\u202a-\u202e\u2066-\u2069]")


def escape_controls(text: str) -> str:
    """``text`` with control characters (and the bidirectional overrides) as ``\\xNN`` /
    ``\\uNNNN`` escapes, so printing it cannot move a terminal's cursor, change its
    colours or reorder what it shows. Newlines and tabs are kept."""
    return _CONTROL.sub(lambda m: f"\\x{ord(m[0]):02x}" if ord(m[0]) < 0x100 else f"\\u{ord(m[0]):04x}", text)
