#!/usr/bin/env python3
"""fw_report.py - size budget, worst-case stack and the manifest of the flashable images.

  fw_report.py image ...     size report (text/data/bss, flash = text + data, static RAM =
                             data + bss) against the budgets, and the worst-case stack from the
                             -fcallgraph-info=su call graphs (.ci files); exit 1 over budget
  fw_report.py manifest ...  merge per-image reports into $(BUILD)/manifest.json

Worst-case stack
  Nodes and stack sizes come from GCC's .ci files (VCG: node = function with "N bytes
  (static|dynamic|dynamic,bounded)", edge = call). Functions without a .ci node (libgcc
  helpers such as __aeabi_ldivmod) and calls the compiler cannot see (the naked fault
  trampoline's branch) come from the linked ELF's disassembly: the frame is estimated from the
  prologue (push/stmdb/vpush/sub sp) and the callees from bl/b.w to function symbols.
  The deepest chain from each entry point is the sum of the frames along the worst path.
  Unbounded: recursion (a cycle), indirect calls (__indirect_call in the .ci, blx/bx to a
  register in the disassembly), dynamic frames (alloca/VLA) - reported, and a failure unless
  --allow-unbounded.
  Interrupt nesting rule: worst case = thread chain (Reset_Handler -> main ...) + for every
  distinct preemption priority level among the handlers, the deepest handler chain at that
  level + one exception entry (--exception-frame bytes: the hardware-stacked frame plus the
  alignment word). Handlers at the same level cannot preempt each other, a more urgent level can
  preempt every less urgent one, so this is the deepest possible nesting. The total must fit
  the linker script's stack region (__stack_size__).

Python 3 standard library only.
"""

from __future__ import annotations

import argparse
import json
import os
import re
import subprocess
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import fwimage  # noqa: E402

STT_FUNC = 2

# ---------------------------------------------------------------------------------------------
# Sizes.


def section_sizes(blob: bytes, path: str) -> dict:
    text = data = bss = 0
    for s in fwimage.elf_sections(blob, path):
        if not s.flags & fwimage.SHF_ALLOC or s.size == 0:
            continue
        if s.type == fwimage.SHT_NOBITS:
            bss += s.size
        elif s.flags & fwimage.SHF_WRITE:
            data += s.size
        else:
            text += s.size
    return {"text": text, "data": data, "bss": bss, "flash": text + data, "ram": data + bss}


# ---------------------------------------------------------------------------------------------
# Call graph from .ci files.

NODE_RE = re.compile(r'node:\s*\{\s*title:\s*"([^"]*)"\s*label:\s*"([^"]*)"')
EDGE_RE = re.compile(r'edge:\s*\{\s*sourcename:\s*"([^"]*)"\s*targetname:\s*"([^"]*)"')
SIZE_RE = re.compile(r"(\d+) bytes \(([a-z,]+)\)")


class Func:
    def __init__(self, title: str):
        self.title = title
        self.name = title.split(":")[-1]
        self.size: int | None = None
        self.qual = ""
        self.source = ""  # "ci" or "disasm"
        self.callees: set[str] = set()
        self.indirect = False
        self.dynamic = False
        self.where = ""


def load_ci(ci_dir: str) -> dict[str, Func]:
    graph: dict[str, Func] = {}
    files = []
    for root, _, names in os.walk(ci_dir):
        files += [os.path.join(root, n) for n in names if n.endswith(".ci")]
    if not files:
        raise SystemExit(f"fw_report: no .ci files under {ci_dir} (build with -fcallgraph-info=su)")
    for path in sorted(files):
        with open(path, encoding="utf-8", errors="replace") as f:
            text = f.read()
        for title, label in NODE_RE.findall(text):
            fn = graph.setdefault(title, Func(title))
            m = SIZE_RE.search(label.replace("\\n", "\n"))
            if m:
                fn.size, fn.qual, fn.source = int(m.group(1)), m.group(2), "ci"
                fn.dynamic = "dynamic" in fn.qual and "bounded" not in fn.qual
                parts = label.split("\\n")
                fn.where = parts[1] if len(parts) > 1 else ""
        for src, dst in EDGE_RE.findall(text):
            graph.setdefault(src, Func(src))
            if dst == "__indirect_call":
                graph[src].indirect = True
            else:
                graph.setdefault(dst, Func(dst)).title = dst
                graph[src].callees.add(dst)
    return graph


# ---------------------------------------------------------------------------------------------
# Disassembly: frames and calls of the linked image.

FUNC_LABEL_RE = re.compile(r"^([0-9a-f]+) <([^>]+)>:$")
INSN_RE = re.compile(r"^\s*([0-9a-f]+):\s+(?:[0-9a-f]{4,8}\s)+\s*([a-z][a-z0-9.]*)\s*(.*)$")
REGLIST_RE = re.compile(r"\{([^}]*)\}")
TARGET_RE = re.compile(r"<([^>+]+)>")


def _reglist_count(text: str) -> tuple[int, int]:
    """(core registers, FP bytes) of a register list like {r4, r5, lr} or {d8-d9}."""
    m = REGLIST_RE.search(text)
    if not m:
        return 0, 0
    core, fp = 0, 0
    for item in m.group(1).split(","):
        item = item.strip()
        r = re.match(r"([rsd])(\d+)\s*-\s*[rsd](\d+)", item)
        if r:
            n = int(r.group(3)) - int(r.group(2)) + 1
            kind = r.group(1)
        else:
            kind = item[0] if item[:1] in "sd" and item[1:2].isdigit() else "r"
            n = 1
        if kind == "d":
            fp += 8 * n
        elif kind == "s":
            fp += 4 * n
        else:
            core += n
    return core, fp


def parse_disasm(text: str) -> dict[str, dict]:
    """ELF function name -> {"frame", "calls", "indirect", "dynamic"} from objdump -d."""
    funcs: dict[str, dict] = {}
    cur = None
    for line in text.splitlines():
        m = FUNC_LABEL_RE.match(line)
        if m:
            cur = funcs.setdefault(m.group(2), {"addr": int(m.group(1), 16), "frame": 0,
                                                "calls": set(), "indirect": False,
                                                "dynamic": False})
            continue
        if cur is None:
            continue
        m = INSN_RE.match(line)
        if not m:
            continue
        mnem, ops = m.group(2), m.group(3)
        base = mnem.split(".")[0]
        if base == "push" or (base in ("stmdb", "stmfd") and ops.startswith("sp!")):
            core, _ = _reglist_count(ops)
            cur["frame"] += 4 * core
        elif base in ("vpush",) or (base in ("vstmdb",) and ops.startswith("sp!")):
            _, fp = _reglist_count(ops)
            cur["frame"] += fp
        elif base in ("sub", "subw") and re.match(r"sp,\s*(sp,\s*)?#", ops):
            n = re.search(r"#(\d+)", ops)
            if n:
                cur["frame"] += int(n.group(1))
        elif base in ("sub", "subw") and re.match(r"sp,\s*(sp,\s*)?r\d", ops):
            cur["dynamic"] = True
        elif base in ("str", "strd", "strh", "strb", "vstr") and re.search(
                r"\[sp,\s*#-(\d+)\]!", ops):
            # pre-indexed store with write-back below sp (libgcc: strd ip, lr, [sp, #-16]!)
            cur["frame"] += int(re.search(r"\[sp,\s*#-(\d+)\]!", ops).group(1))
        elif base in ("bl", "blx", "b") or mnem in ("b.w", "b.n"):
            t = TARGET_RE.search(ops)
            if base == "blx" and not t:
                cur["indirect"] = True
            elif t and "+" not in ops.split("<", 1)[-1].split(">", 1)[0]:
                cur["calls"].add(t.group(1))
        elif base == "bx" and not ops.startswith("lr"):
            cur["indirect"] = True
    return funcs


def elf_function_names(blob: bytes, path: str) -> dict[int, list[str]]:
    """address (Thumb bit cleared) -> function symbol names."""
    out: dict[int, list[str]] = {}
    for name, (value, _size, info) in fwimage.elf_symbols(blob, path).items():
        if info & 0xF == STT_FUNC:
            out.setdefault(value & ~1, []).append(name)
    return out


def merge_graph(graph: dict[str, Func], disasm: dict[str, dict],
                funcs_by_addr: dict[int, list[str]]) -> dict[str, str]:
    """Adds disassembly-only functions and edges to graph. Returns ELF name -> graph title."""
    by_name: dict[str, list[str]] = {}
    for title, fn in graph.items():
        by_name.setdefault(fn.name, []).append(title)

    def title_for(elf_name: str) -> str:
        cands = by_name.get(elf_name, [])
        sized = [t for t in cands if graph[t].size is not None]
        if sized:
            # Two static functions of the same name in different files: take the larger frame.
            return max(sized, key=lambda t: graph[t].size or 0)
        if cands:
            return cands[0]
        return elf_name

    elf_to_title: dict[str, str] = {}
    for name, d in disasm.items():
        t = title_for(name)
        elf_to_title[name] = t
        fn = graph.setdefault(t, Func(t))
        if fn.size is None:
            fn.size, fn.qual, fn.source = d["frame"], "disasm", "disasm"
            fn.dynamic = d["dynamic"]
            fn.indirect = fn.indirect or d["indirect"]
    # Aliases (weak handler names at the address of Default_Handler, ...) map to the function
    # objdump labelled at that address.
    addr_title = {d["addr"]: elf_to_title[n] for n, d in disasm.items()}
    for addr, names in funcs_by_addr.items():
        for n in names:
            if n not in elf_to_title and addr in addr_title:
                elf_to_title[n] = addr_title[addr]
    for name, d in disasm.items():
        fn = graph[elf_to_title[name]]
        for c in d["calls"]:
            ct = elf_to_title.get(c) or title_for(c)
            if ct != fn.title:
                fn.callees.add(ct)
    return elf_to_title


def deepest(graph: dict[str, Func], root: str, present: set[str],
            dropped: set[str]) -> tuple[int, list[str], list[str]]:
    """(bytes, path, problems) of the deepest chain from root. Call edges of the .ci graph to
    functions that are not in the linked image (the compiler later expanded the call inline,
    e.g. a division by a constant) are skipped and collected in `dropped`."""
    memo: dict[str, tuple[int, list[str]]] = {}
    problems: list[str] = []
    onstack: list[str] = []

    def visit(t: str) -> tuple[int, list[str]]:
        if t in memo:
            return memo[t]
        if t in onstack:
            cyc = onstack[onstack.index(t):] + [t]
            problems.append("recursion: " + " -> ".join(graph[x].name for x in cyc))
            return 0, [t]
        fn = graph.get(t)
        if fn is None or fn.size is None:
            problems.append(f"unknown stack size: {t}")
            return 0, [t]
        if fn.indirect:
            problems.append(f"indirect call in {fn.name}")
        if fn.dynamic:
            problems.append(f"dynamic stack frame in {fn.name}")
        onstack.append(t)
        best, best_path = 0, []
        for c in sorted(fn.callees):
            if c not in present:
                dropped.add(graph[c].name if c in graph else c)
                continue
            n, p = visit(c)
            if n > best:
                best, best_path = n, p
        onstack.pop()
        memo[t] = (fn.size + best, [t] + best_path)
        return memo[t]

    total, path = visit(root)
    return total, path, sorted(set(problems))


def resolve_entry(name: str, elf_to_title: dict[str, str], funcs_by_addr: dict[int, list[str]],
                  symbols: dict) -> str | None:
    if name in elf_to_title:
        return elf_to_title[name]
    sym = symbols.get(name)
    if sym is None:
        return None
    for alias in funcs_by_addr.get(sym[0] & ~1, []):
        if alias in elf_to_title:
            return elf_to_title[alias]
    return None


# ---------------------------------------------------------------------------------------------
# Commands.


def fmt_path(graph: dict[str, Func], path: list[str]) -> str:
    return " > ".join(f"{graph[t].name}({graph[t].size})" for t in path)


def cmd_image(args) -> int:
    with open(args.elf, "rb") as f:
        blob = f.read()
    sizes = section_sizes(blob, args.elf)
    symbols = fwimage.elf_symbols(blob, args.elf)
    stack_reserved = symbols.get("__stack_size__", (0, 0, 0))[0]

    graph = load_ci(args.ci_dir)
    dis = subprocess.run([args.objdump, "-d", args.elf], capture_output=True, text=True)
    if dis.returncode != 0:
        print(f"fw_report: objdump failed: {dis.stderr.strip()}", file=sys.stderr)
        return 2
    disasm = parse_disasm(dis.stdout)
    funcs_by_addr = elf_function_names(blob, args.elf)
    elf_to_title = merge_graph(graph, disasm, funcs_by_addr)
    present = set(elf_to_title.values())

    entries = [(args.entry, None)]
    for spec in args.isr:
        name, _, prio = spec.rpartition(":")
        if not name:
            raise SystemExit(f"fw_report: --isr wants NAME:PRIORITY, got {spec!r}")
        entries.append((name, int(prio)))

    rows, problems = [], []
    dropped: set[str] = set()
    for name, prio in entries:
        title = resolve_entry(name, elf_to_title, funcs_by_addr, symbols)
        if title is None:
            problems.append(f"entry point {name} not in the image")
            continue
        total, path, probs = deepest(graph, title, present, dropped)
        problems += [f"{name}: {p}" for p in probs]
        rows.append({"entry": name, "priority": prio, "function": graph[title].name,
                     "chain_bytes": total, "path": [graph[t].name for t in path],
                     "path_text": fmt_path(graph, path)})

    thread = next((r for r in rows if r["priority"] is None), None)
    levels: dict[int, dict] = {}
    for r in rows:
        if r["priority"] is None:
            continue
        if r["priority"] not in levels or r["chain_bytes"] > levels[r["priority"]]["chain_bytes"]:
            levels[r["priority"]] = r
    worst = (thread["chain_bytes"] if thread else 0) + sum(
        r["chain_bytes"] + args.exception_frame for r in levels.values())

    fails = []
    if sizes["flash"] > args.flash_budget:
        fails.append(f"flash {sizes['flash']} B > budget {args.flash_budget} B")
    if sizes["ram"] > args.ram_budget:
        fails.append(f"static RAM {sizes['ram']} B > budget {args.ram_budget} B")
    if stack_reserved and worst > stack_reserved:
        fails.append(f"worst-case stack {worst} B > stack region {stack_reserved} B")
    if problems and not args.allow_unbounded:
        fails.append("unbounded stack: " + "; ".join(problems))

    def pct(a: int, b: int) -> str:
        return f"{100.0 * a / b:5.1f}%" if b else "  n/a"

    print(f"== {args.name}: {args.board}, {args.cpu}, {args.backend} backend ==")
    print(f"size   text {sizes['text']:6d}  data {sizes['data']:5d}  bss {sizes['bss']:5d}   "
          f"flash (text+data) {sizes['flash']:6d} / {args.flash_budget} B "
          f"({pct(sizes['flash'], args.flash_budget)})   static RAM (data+bss) {sizes['ram']:5d} "
          f"/ {args.ram_budget} B ({pct(sizes['ram'], args.ram_budget)})")
    print("stack  worst-case chain per entry point (bytes; frames from -fstack-usage, "
          "libgcc from the disassembly):")
    for r in rows:
        level = "thread" if r["priority"] is None else f"prio {r['priority']:>2}"
        extra = "" if r["priority"] is None else f" + {args.exception_frame} entry"
        alias = "" if r["function"] == r["entry"] else f" (= {r['function']})"
        print(f"  {r['entry']:<20s} {level:<8s} {r['chain_bytes']:5d}{extra}{alias}")
        print(f"      {r['path_text']}")
    parts = ([str(thread["chain_bytes"])] if thread else []) + [
        f"({levels[p]['chain_bytes']}+{args.exception_frame})"
        for p in sorted(levels, reverse=True)]
    print(f"  worst case = thread + one handler per priority level = {' + '.join(parts)} = "
          f"{worst} B of {stack_reserved} B stack region ({pct(worst, stack_reserved)})")
    print("  unbounded: " + ("; ".join(problems) if problems else
                             "none (no recursion, no indirect calls, no dynamic frames)"))
    if dropped:
        print("  calls in the .ci graph to functions not in the linked image (expanded inline "
              "by the compiler, ignored): " + ", ".join(sorted(dropped)))

    img = fwimage.load_image(args.elf)
    hs = fwimage.header_summary(img)
    h = hs.get("header", {})
    rel = os.path.relpath(os.path.abspath(args.elf), os.path.abspath(args.build))
    stem = os.path.splitext(rel)[0]
    report = {
        "name": args.name,
        "path": stem + ".bin",
        "elf": rel,
        "hex": stem + ".hex",
        "target": {"board": args.board, "cpu": args.cpu},
        "backend": args.backend,
        "backend_id": h.get("backend"),
        "role": args.role,
        "flash_bytes": sizes["flash"],
        "ram_bytes": sizes["ram"],
        "sizes": sizes,
        "budgets": {"flash_bytes": args.flash_budget, "ram_bytes": args.ram_budget,
                    "stack_bytes": stack_reserved},
        "stack_worst_bytes": worst,
        "stack": {"rule": "thread chain + per priority level (deepest handler + exception entry)",
                  "exception_frame_bytes": args.exception_frame, "entries": rows,
                  "unbounded": problems, "not_linked_callees": sorted(dropped)},
        "crc32": h.get("crc32"),
        "length": h.get("image_length"),
        "firmware_version": h.get("firmware_version"),
        "git_sha1": h.get("git_sha1"),
        "git_dirty": h.get("git_dirty"),
        "git_unknown": h.get("git_unknown"),
        "image_valid": hs.get("valid"),
        "budget_ok": not fails,
    }
    if args.json:
        os.makedirs(os.path.dirname(os.path.abspath(args.json)), exist_ok=True)
        with open(args.json, "w") as f:
            json.dump(report, f, indent=2)
            f.write("\n")
    if not hs.get("valid"):
        fails.append("image does not verify: " + "; ".join(hs.get("messages", [])))
    if fails:
        for msg in fails:
            print(f"fw_report: FAIL {args.name}: {msg}", file=sys.stderr)
        return 1
    print("  budgets OK")
    return 0


def cmd_manifest(args) -> int:
    images = []
    for path in args.reports:
        with open(path) as f:
            r = json.load(f)
        images.append({
            "name": r["name"],
            "path": r["path"],
            "elf": r["elf"],
            "hex": r["hex"],
            "target": r["target"],
            "backend": r["backend"],
            "backend_id": r["backend_id"],
            "role": r.get("role", "application"),
            "flash_bytes": r["flash_bytes"],
            "ram_bytes": r["ram_bytes"],
            "stack_worst_bytes": r["stack_worst_bytes"],
            "stack_reserved_bytes": r["budgets"]["stack_bytes"],
            "crc32": r["crc32"],
            "length": r["length"],
            "firmware_version": r["firmware_version"],
            "git_sha1": r["git_sha1"],
            "git_dirty": r["git_dirty"],
            "git_unknown": r["git_unknown"],
        })
    manifest = {"format": 1, "images": images}
    with open(args.out, "w") as f:
        json.dump(manifest, f, indent=2)
        f.write("\n")
    print(f"manifest: {args.out}")
    for i in images:
        print(f"  {i['path']:<32s} {i['target']['board']:<12s} {i['backend']:<6s} "
              f"flash {i['flash_bytes']:6d}  RAM {i['ram_bytes']:5d}  stack "
              f"{i['stack_worst_bytes']:5d}  CRC {i['crc32']}  v{i['firmware_version']}  "
              f"git {str(i['git_sha1'])[:12]}")
    return 0


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="fw_report.py", description=__doc__.split("\n\n")[0],
                                formatter_class=argparse.RawDescriptionHelpFormatter,
                                epilog=__doc__.split("\n\n", 1)[1])
    sub = p.add_subparsers(dest="cmd", required=True, metavar="COMMAND")

    i = sub.add_parser("image", help="size and stack report of one image (fails over budget)",
                       description="Size report and worst-case stack of one image.")
    i.add_argument("--elf", required=True, help="the linked (stamped) image")
    i.add_argument("--ci-dir", required=True, help="directory tree holding the image's .ci files")
    i.add_argument("--name", required=True)
    i.add_argument("--board", required=True)
    i.add_argument("--cpu", required=True)
    i.add_argument("--backend", required=True,
                   help="numeric backend of the image (of a bootloader: of the applications it "
                        "accepts)")
    i.add_argument("--role", choices=("application", "bootloader"), default="application",
                   help="application (in the app slot) or bootloader (sector 0)")
    i.add_argument("--objdump", default="arm-none-eabi-objdump")
    i.add_argument("--entry", default="Reset_Handler", help="thread-mode entry point")
    i.add_argument("--isr", action="append", default=[], metavar="NAME:PRIO",
                   help="interrupt/exception handler and its preemption priority (repeat)")
    i.add_argument("--exception-frame", type=int, default=108,
                   help="bytes one exception entry pushes incl. alignment (default 108: "
                        "Cortex-M4F FP frame)")
    i.add_argument("--flash-budget", type=int, default=32768)
    i.add_argument("--ram-budget", type=int, default=8192)
    i.add_argument("--allow-unbounded", action="store_true",
                   help="report recursion/indirect calls without failing")
    i.add_argument("--build", default=".", help="BUILD directory (paths are relative to it)")
    i.add_argument("--json", help="write the report here")
    i.set_defaults(func=cmd_image)

    m = sub.add_parser("manifest", help="merge image reports into manifest.json",
                       description="Write the manifest of every image built.")
    m.add_argument("reports", nargs="+", help="per-image JSON reports (fw_report.py image --json)")
    m.add_argument("--build", default=".")
    m.add_argument("--out", required=True)
    m.set_defaults(func=cmd_manifest)

    args = p.parse_args(argv)
    return args.func(args)


if __name__ == "__main__":
    sys.exit(main())
