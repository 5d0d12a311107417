"""JSON Schema of every LCM type, generated from the .lcm files, and LCM messages as JSON.

    python -m tools.trial.lcm_jsonschema [--lcm-dir DIR] [--type NAME] [--out DIR]

One generator for all types: it parses the LCM type language of `lcmtypes/*.lcm` (package,
struct, primitive and struct-typed members, fixed and variable array dimensions, constants,
comments) and turns each struct into a JSON Schema (draft 2020-12). A field added to a .lcm file
is in the schema and in the JSON of every message at the next export, with nothing else to
change; nothing here names a field of our types.

The schemas are written so that the MCAP viewers' JSON Schema readers accept them (Foxglove's and
Lichtblick's `parseJsonSchema` take one "type" string per field, arrays of primitives or objects,
and throw on anything else, e.g. an array of arrays, `["number", "null"]` or a `$ref`):

- integers (int8_t .. int64_t, byte) are "integer" with their range; float and double "number";
  boolean "boolean"; string "string"; a member of another struct type is that struct's schema,
  inlined (no `$ref`).
- An array is "array"; a fixed dimension gives minItems = maxItems; a variable one (sized by
  another field) says so in its description.
- A multi-dimensional array `double x[2][3]` is an array of objects, each holding the next
  dimension in `row`: `x[i][j]` is `x[i].row[j]` (a viewer's message path `x[1].row[2]`),
  because the viewers' readers take no array of arrays.
- JSON has no NaN or infinity: a non-finite float is written as null. Such a message does not
  validate against its schema (null is not a number); `to_json` counts them so that the exporter
  can say where they were (no shipped scenario produces one).

The messages come from the lcm-gen Python classes (tools/trial/lcmtypes.py); `to_json` reads
each field the .lcm file declares from the decoded message.
"""
from __future__ import annotations

import argparse
import json
import re
import sys
from dataclasses import dataclass, field
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
LCM_DIR = ROOT / "lcmtypes"

INT_RANGES = {"int8_t": (-2**7, 2**7 - 1), "int16_t": (-2**15, 2**15 - 1),
              "int32_t": (-2**31, 2**31 - 1), "int64_t": (-2**63, 2**63 - 1),
              "byte": (0, 255)}
FLOATS = ("float", "double")
PRIMITIVES = set(INT_RANGES) | set(FLOATS) | {"boolean", "string"}
ROW = "row"  # the key of an inner dimension (see the module docstring)


class LcmSyntaxError(ValueError):
    """A .lcm file this generator cannot read; the message names the file and line."""


@dataclass
class Member:
    type: str            # a primitive, or the full name "package.struct" of a struct type
    name: str
    dims: list           # per dimension an int (fixed) or the name of the sizing field
    description: str = ""


@dataclass
class Struct:
    package: str
    name: str
    members: list[Member] = field(default_factory=list)
    constants: dict = field(default_factory=dict)
    description: str = ""
    source: str = ""

    @property
    def full_name(self) -> str:
        return f"{self.package}.{self.name}" if self.package else self.name


_TOKEN = re.compile(r"\s*(?:([A-Za-z_][A-Za-z0-9_.]*)|(-?[0-9][0-9A-Za-z_.+-]*)|(\S))")


def _code_and_comments(text: str) -> list[tuple[int, str, str]]:
    """(line number, code, trailing // comment) per line, /* */ comments removed."""
    text = re.sub(r"/\*.*?\*/", lambda m: "\n" * m.group(0).count("\n"), text, flags=re.S)
    out = []
    for n, line in enumerate(text.splitlines(), 1):
        code, _, comment = line.partition("//")
        out.append((n, code, comment.strip()))
    return out


def parse(text: str, source: str = "<lcm>") -> list[Struct]:
    """The structs of one .lcm file."""
    lines = _code_and_comments(text)
    tokens: list[tuple[int, str]] = []   # (line, token)
    comment_of: dict[int, str] = {}
    header: list[str] = []
    seen_code = False
    for n, code, comment in lines:
        if comment:
            comment_of[n] = comment
            if not seen_code and not code.strip():
                header.append(comment)
        pos = 0
        while pos < len(code):
            m = _TOKEN.match(code, pos)
            if not m or m.end() == pos:
                break
            pos = m.end()
            tok = m.group(1) or m.group(2) or m.group(3)
            if tok:
                tokens.append((n, tok))
                seen_code = True

    def described(last_line: int) -> str:
        """The comment on a member's line and the comment-only lines right below it."""
        parts = [comment_of[last_line]] if last_line in comment_of else []
        k = last_line + 1
        while k <= len(lines) and not lines[k - 1][1].strip() and k in comment_of:
            parts.append(comment_of[k])
            k += 1
        return " ".join(parts)

    i = 0

    def expect(what: str | None = None) -> tuple[int, str]:
        nonlocal i
        if i >= len(tokens):
            raise LcmSyntaxError(f"{source}: unexpected end of file"
                                 + (f", expected '{what}'" if what else ""))
        n, t = tokens[i]
        if what is not None and t != what:
            raise LcmSyntaxError(f"{source}:{n}: expected '{what}', found '{t}'")
        i += 1
        return n, t

    package = ""
    structs: list[Struct] = []
    while i < len(tokens):
        n, t = expect()
        if t == "package":
            _, package = expect()
            expect(";")
        elif t == "struct":
            _, name = expect()
            s = Struct(package, name, description=" ".join(header), source=source)
            expect("{")
            while tokens[i][1] != "}" if i < len(tokens) else False:
                _members(s, expect, lambda: tokens[i][1] if i < len(tokens) else "",
                         described, source, package)
            expect("}")
            structs.append(s)
        else:
            raise LcmSyntaxError(f"{source}:{n}: '{t}' is not supported here (expected "
                                 "'package' or 'struct')")
    return structs


def _members(s: Struct, expect, peek, described, source: str, package: str) -> None:
    """One member declaration (`type a[n], b;` or `const type A = 1, B = 2;`) into s."""
    n, t = expect()
    if t == "const":
        _, ctype = expect()
        while True:
            _, cname = expect()
            expect("=")
            _, value = expect()
            s.constants[cname] = {"type": ctype, "value": value}
            _, sep = expect()
            if sep == ";":
                return
            if sep != ",":
                raise LcmSyntaxError(f"{source}:{n}: expected ',' or ';' after constant {cname}")
    mtype = t
    if mtype not in PRIMITIVES and "." not in mtype:
        mtype = f"{package}.{mtype}" if package else mtype
    while True:
        ln, name = expect()
        if not re.fullmatch(r"[A-Za-z_][A-Za-z0-9_]*", name):
            raise LcmSyntaxError(f"{source}:{ln}: '{name}' is not a member name")
        dims: list = []
        while peek() == "[":
            expect("[")
            _, d = expect()
            dims.append(int(d) if d.isdigit() else d)
            expect("]")
        last, sep = expect()
        s.members.append(Member(mtype, name, dims, described(last)))
        if sep == ";":
            return
        if sep != ",":
            raise LcmSyntaxError(f"{source}:{last}: expected ',' or ';' after member {name}, "
                                 f"found '{sep}'")


def load_types(lcm_dir: Path = LCM_DIR) -> dict[str, Struct]:
    """Every struct of every .lcm file in lcm_dir, by full name (package.name)."""
    files = sorted(Path(lcm_dir).glob("*.lcm"))
    if not files:
        raise LcmSyntaxError(f"{lcm_dir}: no .lcm files")
    out: dict[str, Struct] = {}
    for f in files:
        for s in parse(f.read_text(), str(f)):
            out[s.full_name] = s
    for s in out.values():  # every member's struct type must be known
        for m in s.members:
            if m.type not in PRIMITIVES and m.type not in out:
                raise LcmSyntaxError(f"{s.source}: {s.name}.{m.name}: unknown type {m.type}")
            for d in m.dims:
                if isinstance(d, str) and d not in {x.name for x in s.members}:
                    raise LcmSyntaxError(f"{s.source}: {s.name}.{m.name}: dimension {d} is "
                                         "not a member")
    return out


def _scalar_schema(t: str, types: dict[str, Struct]) -> dict:
    if t in INT_RANGES:
        lo, hi = INT_RANGES[t]
        return {"type": "integer", "minimum": lo, "maximum": hi}
    if t in FLOATS:
        return {"type": "number"}
    if t == "boolean":
        return {"type": "boolean"}
    if t == "string":
        return {"type": "string"}
    return _object_schema(types[t], types)


def _member_schema(m: Member, types: dict[str, Struct]) -> dict:
    sch = _scalar_schema(m.type, types)
    for k, d in reversed(list(enumerate(m.dims))):
        arr: dict = {"type": "array", "items": sch}
        if isinstance(d, int):
            arr["minItems"] = arr["maxItems"] = d
        else:
            arr["description"] = f"{d} entries"
        if k > 0:  # an inner dimension: an object holding it (no arrays of arrays)
            arr = {"type": "object", "properties": {ROW: arr}, "required": [ROW],
                   "additionalProperties": False}
        sch = arr
    desc = m.description
    if m.type in FLOATS:
        desc = (desc + " " if desc else "") + "(null: not finite in the LCM message)"
    if len(m.dims) > 1:
        desc += (" " if desc else "") + f"[{']['.join(str(d) for d in m.dims)}]: " + \
            f"element [i][j] is [i].{ROW}[j]"
    if desc:
        sch = dict(sch, description=desc)
    return sch


def _object_schema(s: Struct, types: dict[str, Struct]) -> dict:
    return {"type": "object", "title": s.full_name,
            **({"description": s.description} if s.description else {}),
            "properties": {m.name: _member_schema(m, types) for m in s.members},
            "required": [m.name for m in s.members], "additionalProperties": False}


def schema(s: Struct, types: dict[str, Struct]) -> dict:
    """The JSON Schema document of struct s."""
    return {"$schema": "https://json-schema.org/draft/2020-12/schema",
            "$comment": f"generated from {Path(s.source).name} by tools/trial/lcm_jsonschema.py",
            **_object_schema(s, types)}


class JsonEncoder:
    """LCM message -> JSON-ready dict, per the struct's declaration; counts non-finite floats
    (written as null) per field. One converter per member is built once per struct, so a
    500 Hz state channel costs a list comprehension per array."""

    def __init__(self, types: dict[str, Struct]):
        self.types = types
        self.nonfinite: dict[str, int] = {}
        self._compiled: dict[str, list] = {}

    def encode(self, msg, s: Struct) -> dict:
        conv = self._compiled.get(s.full_name)
        if conv is None:
            conv = self._compiled[s.full_name] = [(m.name, self._member(m, s.full_name))
                                                  for m in s.members]
        return {name: f(getattr(msg, name)) for name, f in conv}

    def _scalar(self, t: str, path: str):
        if t in FLOATS:
            def f(v, path=path):
                v = float(v)
                if v - v == 0.0:  # finite (inf - inf and nan - nan are nan)
                    return v
                self.nonfinite[path] = self.nonfinite.get(path, 0) + 1
                return None
            return f
        if t in INT_RANGES:
            return int
        if t == "boolean":
            return bool
        if t == "string":
            return lambda v: v if isinstance(v, str) else bytes(v).decode("utf-8", "replace")
        sub = self.types[t]
        return lambda v: self.encode(v, sub)

    def _member(self, m: Member, owner: str):
        f = self._scalar(m.type, f"{owner}.{m.name}")
        for depth in reversed(range(len(m.dims))):
            inner = f
            if depth + 1 < len(m.dims):  # this level holds an inner dimension: wrap it
                f = (lambda inner: lambda v: [{ROW: inner(x)} for x in v])(inner)
            else:
                f = (lambda inner: lambda v: [inner(x) for x in v])(inner)
        return f


def main(argv: list[str] | None = None) -> int:
    doc = __doc__.split("\n\n")
    ap = argparse.ArgumentParser(prog="python -m tools.trial.lcm_jsonschema",
                                 description=doc[1],
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--lcm-dir", type=Path, default=LCM_DIR,
                    help=f"folder of .lcm files (default {LCM_DIR.relative_to(ROOT)})")
    ap.add_argument("--type", metavar="NAME", help="one type (e.g. wallbrace.alpha_t)")
    ap.add_argument("--out", type=Path, metavar="DIR",
                    help="write NAME.schema.json per type into DIR instead of printing")
    args = ap.parse_args(argv)
    try:
        types = load_types(args.lcm_dir)
    except (OSError, LcmSyntaxError) as e:
        print(f"lcm_jsonschema: {e}", file=sys.stderr)
        return 2
    names = sorted(types)
    if args.type:
        if args.type not in types:
            print(f"lcm_jsonschema: --type {args.type}: no such type; known: "
                  + ", ".join(names), file=sys.stderr)
            return 2
        names = [args.type]
    docs = {n: schema(types[n], types) for n in names}
    if args.out:
        args.out.mkdir(parents=True, exist_ok=True)
        for n, d in docs.items():
            (args.out / f"{n}.schema.json").write_text(json.dumps(d, indent=2) + "\n")
        print(f"{len(docs)} schemas in {args.out}")
    else:
        print(json.dumps(docs if len(docs) > 1 else docs[names[0]], indent=2))
    return 0


if __name__ == "__main__":
    sys.exit(main())
