#!/usr/bin/env python3
"""fw_check_nofloat.py - fail if a firmware ELF contains any floating point.

Two independent checks, both must be clean:
  1. instructions: `objdump -d` of every executable section; any VFP/NEON mnemonic (v*, the
     pre-UAL f* forms such as fldmiad/fmrx, or a coprocessor instruction on p10/p11) fails;
  2. symbols: the symbol table (`nm`); any soft-float helper fails: __aeabi_f*/__aeabi_d*
     (arithmetic, compare, conversions), __aeabi_[u]i2f/d, __aeabi_[u]l2f/d, __aeabi_cf*/cd*,
     __*sf2/__*sf3/__*df2/__*df3/__*tf*, __fix*, __float*, __extend*, __trunc*, and the libm
     float/double entry points (sqrtf, sinf, ...).
The fixed-point images (Cortex-M3, AJC_BACKEND_FIXED) must pass; the float image of the M4F
fails by design, which the tests use to show that the checker can fail.

Exit 0 clean, 1 floating point found, 2 tool error. Python 3 standard library only.
"""

from __future__ import annotations

import argparse
import re
import shutil
import subprocess
import sys

# objdump -d line: "  8001a4:\tee67 7a27 \tvmul.f32\ts15, s14, s15"
INSN_RE = re.compile(r"^\s*([0-9a-f]+):\s+(?:[0-9a-f]{2,8}\s)+\s*([a-z][a-z0-9.]*)(.*)$")
FUNC_RE = re.compile(r"^([0-9a-f]+) <([^>]+)>:$")
FP_MNEMONIC_RE = re.compile(
    r"^(v[a-z]+[0-9a-z.]*"                      # UAL VFP/NEON: vadd.f32, vldr, vmov, vmrs ...
    r"|fld[a-z0-9]*|fst[a-z0-9]*"               # pre-UAL loads/stores: fldmiad, fsts ...
    r"|fmrx|fmxr|fmrs|fmsr|fmdrr|fmrrd|fmdhr|fmdlr|fmrdh|fmrdl|fmstat"
    r"|fcpy[sd]|fabs[sd]|fneg[sd]|fsqrt[sd]|fadd[sd]|fsub[sd]|fmul[sd]|fdiv[sd]|fnmul[sd]"
    r"|fmac[sd]|fnmac[sd]|fmsc[sd]|fnmsc[sd]|fcmpe?z?[sd]|fsito[sd]|fuito[sd]|fto[us]iz?[sd]"
    r"|fcvt[sd][sd])$")
COPROC_RE = re.compile(r"^(mcr|mrc|mcrr|mrrc|ldc|stc|cdp)2?l?$")
COPROC_FP_OPERAND_RE = re.compile(r"\bp1[01]\b")

SOFTFLOAT_SYM_RE = re.compile(
    r"^(__aeabi_(f|d)[a-z0-9]+"                # __aeabi_fadd, __aeabi_dmul, __aeabi_f2d ...
    r"|__aeabi_u?[il]2[fd]|__aeabi_u?l2[fd]"   # int/long -> float/double
    r"|__aeabi_c[fd][a-z0-9]*"                 # __aeabi_cfcmple, __aeabi_cdrcmple ...
    r"|__[a-z]+[sdtx]f[23]"                    # __addsf3, __muldf3, __eqsf2, __gtdf2 ...
    r"|__fix[a-z0-9]*|__float[a-z0-9]*"        # __fixsfsi, __floatsisf, __floatundidf ...
    r"|__extend[a-z0-9]*|__trunc[a-z0-9]*"     # __extendsfdf2, __truncdfsf2
    r"|__(gnu_)?[fh]2[hf][a-z0-9_]*"           # half-precision conversions
    r"|__unord[sd]f2|__aeabi_[fd]cmpun"
    r"|(sqrt|sin|cos|tan|asin|acos|atan|atan2|exp|log|log10|pow|fabs|floor|ceil|fmod|round"
    r"|lrint|rint|hypot|sinh|cosh|tanh)f?)$")


def run(tool: str, args: list[str]) -> str:
    r = subprocess.run([tool, *args], capture_output=True, text=True)
    if r.returncode != 0:
        raise RuntimeError(f"{tool} {' '.join(args)} failed: {r.stderr.strip()}")
    return r.stdout


def find_fp_instructions(disasm: str) -> list[tuple[str, str, str]]:
    """(address, function, instruction) of every floating-point instruction."""
    hits = []
    func = "?"
    for line in disasm.splitlines():
        m = FUNC_RE.match(line)
        if m:
            func = m.group(2)
            continue
        m = INSN_RE.match(line)
        if not m:
            continue
        addr, mnem, rest = m.group(1), m.group(2), m.group(3)
        base = mnem.split(".")[0]
        if FP_MNEMONIC_RE.match(mnem) or FP_MNEMONIC_RE.match(base):
            hits.append((addr, func, (mnem + rest).strip()))
        elif COPROC_RE.match(base) and COPROC_FP_OPERAND_RE.search(rest):
            hits.append((addr, func, (mnem + rest).strip()))
    return hits


def find_softfloat_symbols(nm_out: str) -> list[str]:
    found = []
    for line in nm_out.splitlines():
        parts = line.split()
        if not parts:
            continue
        name = parts[-1]
        if SOFTFLOAT_SYM_RE.match(name):
            found.append(name)
    return sorted(set(found))


def check_elf(elf: str, objdump: str, nm: str, limit: int) -> tuple[bool, list[str]]:
    insns = find_fp_instructions(run(objdump, ["-d", elf]))
    syms = find_softfloat_symbols(run(nm, [elf]))
    lines = []
    if insns:
        lines.append(f"{elf}: {len(insns)} floating-point instruction(s):")
        for addr, func, text in insns[:limit]:
            lines.append(f"  0x{addr} <{func}>: {text}")
        if len(insns) > limit:
            lines.append(f"  ... {len(insns) - limit} more")
    if syms:
        lines.append(f"{elf}: {len(syms)} soft-float/libm symbol(s): {', '.join(syms[:limit])}"
                     + (" ..." if len(syms) > limit else ""))
    return not insns and not syms, lines


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(
        prog="fw_check_nofloat.py",
        description="Fail if an ELF contains any floating-point instruction (VFP/NEON in "
                    "objdump -d) or any soft-float helper / libm float symbol (nm).")
    p.add_argument("elfs", nargs="+", metavar="ELF")
    p.add_argument("--objdump", default=shutil.which("arm-none-eabi-objdump") or "objdump")
    p.add_argument("--nm", default=shutil.which("arm-none-eabi-nm") or "nm")
    p.add_argument("--limit", type=int, default=20, help="offenders listed per kind (20)")
    p.add_argument("-q", "--quiet", action="store_true", help="print nothing when clean")
    args = p.parse_args(argv)
    rc = 0
    for elf in args.elfs:
        try:
            ok, lines = check_elf(elf, args.objdump, args.nm, args.limit)
        except (OSError, RuntimeError) as e:
            print(f"fw_check_nofloat: error: {e}", file=sys.stderr)
            return 2
        if ok:
            if not args.quiet:
                print(f"fw_check_nofloat: {elf}: OK, no floating-point instruction or "
                      f"soft-float symbol")
        else:
            rc = 1
            print("fw_check_nofloat: FAIL", file=sys.stderr)
            for line in lines:
                print(line, file=sys.stderr)
    return rc


if __name__ == "__main__":
    sys.exit(main())
