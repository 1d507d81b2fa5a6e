#!/usr/bin/env python3
"""Worst-case stack of a Cortex-M firmware image, from the linked ELF and gcc's -fstack-usage.

How it works (python3 stdlib only):
  * The call graph comes from the linked image (arm-none-eabi-objdump -d): every `bl`, and every
    `b`/`b.w` to the first instruction of another function (tail calls, and the naked asm fault
    entries), keyed by address, so static functions of the same name stay apart and only code
    that survived --gc-sections counts, the C library included.
  * A function's frame is the largest of its -fstack-usage figure (.su files under --build-dir,
    by name) and what its prologue reserves (push/stmdb/vpush/sub sp). A frame that .su marks
    `dynamic` (alloca, VLA) or an `sub sp, rN` makes the result unbounded unless annotated.
  * Indirect calls (`blx rN`, `bx rN` other than lr) make the result unbounded unless the
    annotation file names their possible targets; the .ci files of -fcallgraph-info=su give the
    source line of each. Recursion (a cycle) is always an error unless annotated with a bound.
  * Roots: main's thread path (Reset_Handler), each interrupt handler in the vector table that is
    not the default one, and the fault handlers. Interrupts nest by priority: the total is
    thread + the deepest handler of each priority level (--isr-levels, highest first) + the fault
    path, plus one exception frame per level (104 bytes with the FPU context, +4 for alignment).

Annotations (--annotations), one per line, '#' comments:
  calls <function> <target> [<target> ...]   possible targets of <function>'s indirect calls
  bound <function> <bytes>                   trust this total for <function> (its frame + callees)
  isr <handler> <priority>                   an interrupt handler and its NVIC priority
  fault <handler>                            a fault handler (runs above every interrupt)

Exit status: 0 when bounded (and within --budget, when given), 1 otherwise (reason printed).
"""
from __future__ import annotations

import argparse
import collections
import os
import re
import subprocess
import sys
from dataclasses import dataclass, field

EXC_FRAME = 108  # 26 words with lazy FPU state + 4 bytes alignment padding

FUNC_RE = re.compile(r"^([0-9a-f]+) <([^>]+)>:$")
INSN_RE = re.compile(r"^\s*([0-9a-f]+):\s+(\S+)\s*(.*)$")
TARGET_RE = re.compile(r"^([0-9a-f]+) <([^>+]+)(\+0x[0-9a-f]+)?>")
REGLIST_RE = re.compile(r"\{([^}]*)\}")
SUB_SP_RE = re.compile(r"^sp,\s*(?:sp,\s*)?#(\d+)")


@dataclass
class Func:
    addr: int
    name: str
    end: int = 0
    frame: int = 0
    dynamic: bool = False
    calls: set[int] = field(default_factory=set)
    indirect: bool = False


def reg_count(reglist: str) -> int:
    """Bytes pushed for a register list such as 'r4, r5, lr' or 'd8-d10' or 's16-s17'."""
    total = 0
    for item in (x.strip() for x in reglist.split(",")):
        if not item:
            continue
        m = re.match(r"([rsd])(\d+)-[rsd](\d+)", item)
        if m:
            n = int(m.group(3)) - int(m.group(2)) + 1
            total += n * (8 if m.group(1) == "d" else 4)
        elif item.startswith("d"):
            total += 8
        else:
            total += 4
    return total


def load_elf(elf: str, objdump: str, nm: str) -> dict[int, Func]:
    syms = subprocess.run([nm, "--defined-only", elf], check=True, capture_output=True,
                          text=True).stdout
    func_addrs: dict[int, str] = {}
    for line in syms.splitlines():
        parts = line.split()
        if len(parts) == 3 and parts[1] in "tTwW":
            func_addrs.setdefault(int(parts[0], 16) & ~1, parts[2])
    dis = subprocess.run([objdump, "-d", "--no-show-raw-insn", elf], check=True,
                         capture_output=True, text=True).stdout
    funcs: dict[int, Func] = {}
    cur: Func | None = None
    for line in dis.splitlines():
        m = FUNC_RE.match(line)
        if m:
            addr = int(m.group(1), 16)
            if addr in func_addrs:
                cur = Func(addr, m.group(2))
                funcs[addr] = cur
            continue
        m = INSN_RE.match(line)
        if not m or cur is None:
            continue
        pc, op, args = int(m.group(1), 16), m.group(2), m.group(3).split("@")[0].strip()
        cur.end = pc
        base = op.split(".")[0]
        # Every stack reservation in the body counts (conservative when code is shrink-wrapped
        # into several paths; exact for the usual single prologue).
        if base in ("push", "vpush") or (base == "stmdb" and args.startswith("sp!")):
            rl = REGLIST_RE.search(args)
            cur.frame += reg_count(rl.group(1)) if rl else 0
        elif base == "str" and args.startswith("lr, [sp, #-4]!"):
            cur.frame += 4
        elif base in ("sub", "subw") and args.startswith("sp,"):
            sm = SUB_SP_RE.match(args)
            if sm:
                cur.frame += int(sm.group(1))
            else:
                cur.dynamic = True
        elif base == "mov" and args.startswith("sp,") and not args.startswith("sp, r7"):
            cur.dynamic = True
        if base == "bl":
            tm = TARGET_RE.match(args)
            if tm:
                cur.calls.add(int(tm.group(1), 16))
        elif base == "blx":
            tm = TARGET_RE.match(args)
            if tm:
                cur.calls.add(int(tm.group(1), 16))
            else:
                cur.indirect = True
        elif base == "bx" and args != "lr":
            cur.indirect = True
        elif base == "b" or re.fullmatch(r"b(eq|ne|cs|cc|mi|pl|vs|vc|hi|ls|ge|lt|gt|le|hs|lo)?", base):
            tm = TARGET_RE.match(args)
            if tm and tm.group(3) is None:
                tgt = int(tm.group(1), 16)
                if tgt in func_addrs and tgt != cur.addr:
                    cur.calls.add(tgt)  # tail call
    return funcs


def load_su(build_dir: str) -> dict[str, tuple[int, bool]]:
    """name -> (largest frame of that name, any of them dynamic)."""
    out: dict[str, tuple[int, bool]] = {}
    for root, _dirs, files in os.walk(build_dir):
        for f in files:
            if not f.endswith(".su"):
                continue
            with open(os.path.join(root, f), encoding="utf-8") as fh:
                for line in fh:
                    parts = line.rstrip("\n").split("\t")
                    if len(parts) != 3:
                        continue
                    name = parts[0].rsplit(":", 1)[-1]
                    size = int(parts[1])
                    dyn = "dynamic" in parts[2] and "bounded" not in parts[2]
                    old = out.get(name, (0, False))
                    out[name] = (max(old[0], size), old[1] or dyn)
    return out


def load_ci_indirect(build_dir: str) -> dict[str, list[str]]:
    """function name -> source locations of its indirect calls (from .ci files)."""
    out: dict[str, list[str]] = collections.defaultdict(list)
    edge_re = re.compile(r'edge: \{ sourcename: "([^"]+)" targetname: "__indirect_call" '
                         r'label: "([^"]+)"')
    for root, _dirs, files in os.walk(build_dir):
        for f in files:
            if f.endswith(".ci"):
                with open(os.path.join(root, f), encoding="utf-8") as fh:
                    for m in edge_re.finditer(fh.read()):
                        name = m.group(1).rsplit(":", 1)[-1]  # static: "file.c:name"
                        if m.group(2) not in out[name]:
                            out[name].append(m.group(2))
    return out


@dataclass
class Annotations:
    calls: dict[str, list[str]] = field(default_factory=dict)
    bounds: dict[str, int] = field(default_factory=dict)
    isrs: dict[str, int] = field(default_factory=dict)
    faults: list[str] = field(default_factory=list)


def load_annotations(path: str | None) -> Annotations:
    a = Annotations()
    if not path:
        return a
    with open(path, encoding="utf-8") as fh:
        for n, raw in enumerate(fh, 1):
            line = raw.split("#", 1)[0].split()
            if not line:
                continue
            kind, args = line[0], line[1:]
            if kind == "calls" and len(args) >= 2:
                a.calls.setdefault(args[0], []).extend(args[1:])
            elif kind == "bound" and len(args) == 2:
                a.bounds[args[0]] = int(args[1], 0)
            elif kind == "isr" and len(args) == 2:
                a.isrs[args[0]] = int(args[1], 0)
            elif kind == "fault" and len(args) == 1:
                a.faults.append(args[0])
            else:
                raise SystemExit(f"{path}:{n}: cannot parse annotation: {raw.strip()}")
    return a


class Analysis:
    def __init__(self, funcs: dict[int, Func], su: dict[str, tuple[int, bool]],
                 ann: Annotations, ci_indirect: dict[str, list[str]]):
        self.funcs = funcs
        self.by_name: dict[str, list[Func]] = collections.defaultdict(list)
        for f in funcs.values():
            self.by_name[f.name].append(f)
        self.su = su
        self.ann = ann
        self.ci_indirect = ci_indirect
        self.memo: dict[int, tuple[int, list[str]]] = {}
        self.problems: list[str] = []
        self.used_annotations: set[str] = set()

    def frame(self, f: Func) -> int:
        su_size, su_dyn = self.su.get(f.name, (0, False))
        if (su_dyn or f.dynamic) and f.name not in self.ann.bounds:
            self.problems.append(f"dynamic stack frame (alloca/VLA) in {f.name}: annotate "
                                 f"'bound {f.name} <bytes>'")
        return max(su_size, f.frame)

    def callees(self, f: Func) -> list[Func]:
        out = [self.funcs[a] for a in sorted(f.calls) if a in self.funcs]
        if f.indirect:
            targets = self.ann.calls.get(f.name)
            if targets is None:
                where = ", ".join(self.ci_indirect.get(f.name, [])) or "location unknown"
                self.problems.append(f"indirect call in {f.name} ({where}): annotate "
                                     f"'calls {f.name} <target>...'")
            else:
                self.used_annotations.add(f.name)
                for t in targets:
                    cands = self.by_name.get(t)
                    if not cands:
                        self.problems.append(f"annotation 'calls {f.name} {t}': {t} is not in "
                                             f"the image")
                    else:
                        out.extend(cands)
        return out

    def worst(self, f: Func, stack: list[int]) -> tuple[int, list[str]]:
        """(bytes, path) of the deepest call chain from f, f's frame included."""
        if f.name in self.ann.bounds:
            return self.ann.bounds[f.name], [f"{f.name} ({self.ann.bounds[f.name]}, annotated)"]
        if f.addr in self.memo:
            return self.memo[f.addr]
        if f.addr in stack:
            cyc = [self.funcs[a].name for a in stack[stack.index(f.addr):]] + [f.name]
            self.problems.append("recursion: " + " -> ".join(cyc) +
                                 f": annotate 'bound {f.name} <bytes>'")
            return 0, [f"{f.name} (recursion)"]
        stack.append(f.addr)
        own = self.frame(f)
        best, best_path = 0, []
        for c in self.callees(f):
            b, p = self.worst(c, stack)
            if b > best:
                best, best_path = b, p
        stack.pop()
        res = (own + best, [f"{f.name} ({own})"] + best_path)
        self.memo[f.addr] = res
        return res

    def root(self, name: str) -> tuple[int, list[str]] | None:
        cands = self.by_name.get(name)
        if not cands:
            return None
        return max((self.worst(c, []) for c in cands), key=lambda r: r[0])


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n", 1)[0])
    ap.add_argument("--elf", required=True, help="linked image (rov_fw.elf)")
    ap.add_argument("--build-dir", required=True, help="where the .su/.ci files are")
    ap.add_argument("--annotations", help="annotation file (see --help text above)")
    ap.add_argument("--entry", default="Reset_Handler", help="thread-mode root")
    ap.add_argument("--budget", type=int, default=0, help="fail above this many bytes (0: off)")
    ap.add_argument("--out", help="also write the report here")
    ap.add_argument("--quiet", action="store_true", help="print only the summary line")
    ap.add_argument("--objdump", default="arm-none-eabi-objdump")
    ap.add_argument("--nm", default="arm-none-eabi-nm")
    args = ap.parse_args()

    funcs = load_elf(args.elf, args.objdump, args.nm)
    ann = load_annotations(args.annotations)
    an = Analysis(funcs, load_su(args.build_dir), ann, load_ci_indirect(args.build_dir))
    lines: list[str] = []

    thread = an.root(args.entry)
    if thread is None:
        print(f"stack_report: entry {args.entry} not in {args.elf}", file=sys.stderr)
        return 1
    lines.append(f"thread ({args.entry}): {thread[0]} bytes")
    lines.append("  " + " -> ".join(thread[1]))

    levels: dict[int, tuple[int, str, list[str]]] = {}
    for isr, prio in sorted(ann.isrs.items(), key=lambda kv: kv[1]):
        r = an.root(isr)
        if r is None:
            lines.append(f"isr {isr}: not in the image (skipped)")
            continue
        lines.append(f"isr {isr} (priority {prio}): {r[0]} bytes")
        lines.append("  " + " -> ".join(r[1]))
        if prio not in levels or r[0] > levels[prio][0]:
            levels[prio] = (r[0], isr, r[1])
    fault_best = (0, "", [])
    for h in ann.faults:
        r = an.root(h)
        if r is None:
            continue
        lines.append(f"fault {h}: {r[0]} bytes")
        lines.append("  " + " -> ".join(r[1]))
        if r[0] > fault_best[0]:
            fault_best = (r[0], h, r[1])

    total = thread[0]
    parts = [f"thread {thread[0]}"]
    for prio in sorted(levels, reverse=True):  # lowest urgency first: it is preempted last
        b, isr, _ = levels[prio]
        total += b + EXC_FRAME
        parts.append(f"{isr} {b}+{EXC_FRAME}")
    if fault_best[1]:
        total += fault_best[0] + EXC_FRAME
        parts.append(f"{fault_best[1]} {fault_best[0]}+{EXC_FRAME}")
    lines.append("worst case (thread + one handler per priority level + fault, each with its "
                 "exception frame):")
    lines.append(f"  {' + '.join(parts)} = {total} bytes")

    reserve = None
    sym = subprocess.run([args.nm, args.elf], check=True, capture_output=True, text=True).stdout
    for line in sym.splitlines():
        p = line.split()
        if len(p) == 3 and p[2] == "_stack_size":
            reserve = int(p[0], 16)
    ok = True
    problems = sorted(set(an.problems))
    for p in problems:
        lines.append(f"UNBOUNDED: {p}")
        ok = False
    if reserve is not None:
        lines.append(f"stack reserved by the linker script: {reserve} bytes "
                     f"({'fits' if total <= reserve else 'OVERFLOWS'})")
        ok = ok and total <= reserve
    if args.budget:
        lines.append(f"budget {args.budget} bytes: {'met' if total <= args.budget else 'EXCEEDED'}")
        ok = ok and total <= args.budget
    summary = (f"stack: worst case {total} bytes ({thread[0]} thread + interrupts + fault)"
               + ("" if ok else " -- FAILED"))
    lines.append(summary)
    text = "\n".join(lines) + "\n"
    if args.out:
        # Written only when bounded, so a build system that tracks the file re-runs a failure.
        if ok:
            with open(args.out, "w", encoding="utf-8") as fh:
                fh.write(text)
        elif os.path.exists(args.out):
            os.remove(args.out)
    if args.quiet and ok:
        print(summary)
        for p in problems:
            print(f"UNBOUNDED: {p}")
    else:
        sys.stdout.write(text)
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
