"""The subset of YAML that mpscreep scene files use.

``scene.yaml`` (and the ``scene`` attribute of every HDF5 file) is written by serde_yaml:
block mappings and sequences, plain and quoted scalars. Hand-written scenes (configs/*.yaml)
add comments and flow collections (``[0, 0]``, ``{factor: 1.0}``). This reader handles
exactly that: anchors, tags and multi-document streams are not supported. Scalars follow
YAML 1.2's core schema (``1e-9`` is a float, as serde_yaml writes it; ``yes`` is a string).

    from mpspost.yamlsub import load_yaml
    scene = load_yaml(open("runs/case/scene.yaml").read())
"""

from __future__ import annotations

import json
import math
import re


class YamlError(ValueError):
    """Text outside the supported subset, or malformed."""


def load_yaml(text: str):
    """Parses YAML text of the supported subset into dicts, lists and scalars."""
    return _Reader(text).parse()


_INT = re.compile(r"[-+]?(0|[1-9][0-9_]*)$")
_FLOAT = re.compile(r"[-+]?(\.[0-9]+|[0-9][0-9_]*(\.[0-9_]*)?)([eE][-+]?[0-9]+)?$")


def _scalar(tok: str):
    """A plain or quoted scalar: null, bool, int, float (also .inf, .nan) or string."""
    s = tok.strip()
    if s == "" or s in ("~", "null", "Null", "NULL"):
        return None
    if s in ("true", "True", "TRUE"):
        return True
    if s in ("false", "False", "FALSE"):
        return False
    if s[0] == "'" and s[-1] == "'" and len(s) >= 2:
        return s[1:-1].replace("''", "'")
    if s[0] == '"' and s[-1] == '"' and len(s) >= 2:
        try:
            return json.loads(s)
        except ValueError:
            return s[1:-1]
    if _INT.match(s):
        return int(s.replace("_", ""))
    if _FLOAT.match(s):
        return float(s.replace("_", ""))
    low = s.lower()
    if low in (".inf", "+.inf"):
        return math.inf
    if low == "-.inf":
        return -math.inf
    if low == ".nan":
        return math.nan
    return s


def _strip_comment(s: str) -> str:
    """Removes a ` #` comment outside quotes."""
    quote = None
    for i, ch in enumerate(s):
        if quote:
            if ch == quote:
                quote = None
        elif ch in "'\"":
            if i == 0 or s[i - 1] in " [{,:":
                quote = ch
        elif ch == "#" and (i == 0 or s[i - 1] in " \t"):
            return s[:i].rstrip()
    return s.rstrip()


def _split_key(s: str):
    """Splits `key: value` at the first `:` followed by a space or the end, outside quotes
    and brackets. Returns (key, rest) or None."""
    quote, depth = None, 0
    for i, ch in enumerate(s):
        if quote:
            if ch == quote:
                quote = None
            continue
        if ch in "'\"":
            quote = ch
        elif ch in "[{":
            depth += 1
        elif ch in "]}":
            depth -= 1
        elif ch == ":" and depth == 0 and (i + 1 == len(s) or s[i + 1] in " \t"):
            return _scalar(s[:i]) if s[:i].strip()[:1] in "'\"" else s[:i].strip(), s[i + 1:].strip()
    return None


class _Flow:
    """Parser of a flow collection: [a, b], {k: v}, nested."""

    def __init__(self, s: str):
        self.s, self.i = s, 0

    def ws(self):
        while self.i < len(self.s) and self.s[self.i] in " \t\n":
            self.i += 1

    def value(self):
        self.ws()
        if self.i >= len(self.s):
            raise YamlError("unexpected end of a flow collection")
        ch = self.s[self.i]
        if ch == "[":
            self.i += 1
            out = []
            self.ws()
            if self.s[self.i:self.i + 1] == "]":
                self.i += 1
                return out
            while True:
                out.append(self.value())
                self.ws()
                ch = self.s[self.i:self.i + 1]
                self.i += 1
                if ch == "]":
                    return out
                if ch != ",":
                    raise YamlError(f"expected , or ] in {self.s!r}")
        if ch == "{":
            self.i += 1
            out = {}
            self.ws()
            if self.s[self.i:self.i + 1] == "}":
                self.i += 1
                return out
            while True:
                key = self.atom(stop=":,}")
                self.ws()
                if self.s[self.i:self.i + 1] != ":":
                    raise YamlError(f"expected : in {self.s!r}")
                self.i += 1
                out[key] = self.value()
                self.ws()
                ch = self.s[self.i:self.i + 1]
                self.i += 1
                if ch == "}":
                    return out
                if ch != ",":
                    raise YamlError(f"expected , or }} in {self.s!r}")
        return self.atom(stop=",]}")

    def atom(self, stop):
        self.ws()
        start = self.i
        if self.s[self.i:self.i + 1] in ("'", '"'):
            q = self.s[self.i]
            self.i += 1
            while self.i < len(self.s):
                if self.s[self.i] == q:
                    if q == "'" and self.s[self.i + 1:self.i + 2] == "'":
                        self.i += 2
                        continue
                    if q == '"' and self.s[self.i - 1] == "\\":
                        self.i += 1
                        continue
                    break
                self.i += 1
            self.i += 1
            return _scalar(self.s[start:self.i])
        while self.i < len(self.s) and self.s[self.i] not in stop:
            if self.s[self.i] == ":" and ":" in stop and (self.i + 1 >= len(self.s) or self.s[self.i + 1] in " \t"):
                break
            self.i += 1
        return _scalar(self.s[start:self.i])


def _inline(value: str):
    """The value after `key:` or `- ` on one line: a flow collection or a scalar."""
    if value[:1] in "[{":
        f = _Flow(value)
        v = f.value()
        f.ws()
        if f.i != len(value):
            raise YamlError(f"trailing text after a flow collection: {value!r}")
        return v
    return _scalar(value)


class _Reader:
    """Block-structure reader: one logical line at a time, by indentation."""

    def __init__(self, text: str):
        self.lines = []  # (indent, content, raw)
        for raw in text.splitlines():
            if "\t" in raw[: len(raw) - len(raw.lstrip())]:
                raise YamlError("tabs are not allowed for indentation")
            content = _strip_comment(raw)
            if not content.strip() or content.strip() in ("---", "..."):
                self.lines.append((None, "", raw))
                continue
            indent = len(content) - len(content.lstrip(" "))
            self.lines.append((indent, content.strip(), raw))
        self.i = 0

    def parse(self):
        self.skip()
        if self.i >= len(self.lines):
            return None
        indent = self.lines[self.i][0]
        v = self.block(indent)
        self.skip()
        if self.i < len(self.lines):
            raise YamlError(f"unexpected indentation at line {self.i + 1}: {self.lines[self.i][2]!r}")
        return v

    def skip(self):
        while self.i < len(self.lines) and self.lines[self.i][0] is None:
            self.i += 1

    def peek(self):
        self.skip()
        return self.lines[self.i] if self.i < len(self.lines) else (None, "", "")

    def block(self, indent):
        ind, content, _ = self.peek()
        if content == "-" or content.startswith("- "):
            return self.sequence(indent)
        if _split_key(content) is not None:
            return self.mapping(indent)
        # A lone scalar (or flow collection) spanning the block.
        self.i += 1
        return _inline(content)

    def sequence(self, indent):
        out = []
        while True:
            ind, content, raw = self.peek()
            if ind != indent or not (content == "-" or content.startswith("- ")):
                return out
            rest = content[1:].lstrip(" ")
            if not rest:
                self.i += 1
                nind, _, _ = self.peek()
                if nind is not None and nind > indent:
                    out.append(self.block(nind))
                else:
                    out.append(None)
                continue
            # Re-read the rest of the line as a block at its own column.
            col = indent + (len(content) - len(rest))
            self.lines[self.i] = (col, rest, raw)
            out.append(self.block(col))

    def mapping(self, indent):
        out = {}
        while True:
            ind, content, raw = self.peek()
            if ind != indent:
                return out
            kv = _split_key(content)
            if kv is None:
                if content == "-" or content.startswith("- "):
                    return out
                raise YamlError(f"expected `key: value` at line {self.i + 1}: {raw!r}")
            key, value = kv
            self.i += 1
            if value in ("|", "|-", "|+", ">", ">-", ">+"):
                out[key] = self.block_scalar(indent, value)
            elif value:
                out[key] = _inline(value)
            else:
                nind, ncontent, _ = self.peek()
                if nind is not None and nind > indent:
                    out[key] = self.block(nind)
                elif nind == indent and (ncontent == "-" or ncontent.startswith("- ")):
                    out[key] = self.sequence(indent)
                else:
                    out[key] = None

    def block_scalar(self, indent, style):
        parts = []
        body_indent = None
        while self.i < len(self.lines):
            ind, _, raw = self.lines[self.i]
            if raw.strip() == "":
                parts.append("")
                self.i += 1
                continue
            lead = len(raw) - len(raw.lstrip(" "))
            if lead <= indent:
                break
            if body_indent is None:
                body_indent = lead
            parts.append(raw[body_indent:])
            self.i += 1
        while parts and parts[-1] == "":
            parts.pop()
        text = "\n".join(parts) if style[0] == "|" else " ".join(parts)
        return text if style.endswith("-") else text + "\n"
