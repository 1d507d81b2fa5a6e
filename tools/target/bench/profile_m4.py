#!/usr/bin/env python3
"""Per-function instruction profile of one benchmark of the M4 bench image (QEMU).

Runs bench_m4.elf under qemu-system-arm with one instruction per translation block
(-singlestep -d exec,nochain), so QEMU logs every executed guest instruction with its PC, and
attributes each instruction to the ELF symbol that contains it. Only the instructions executed
inside bench_<NAME> (the benchmark's noipa wrapper: the warm call and the BENCH_REPS timed
calls) are counted; figures are per call. "self" is the instructions in the function itself,
"incl" adds its callees (a call is a jump to a symbol's first instruction; a return is the PC
coming back into a function already on the stack).

The log goes through a FIFO (the whole run is ~40 M instructions, 4 GB of text), nothing is
stored. Deterministic: the same image gives the same counts.

Usage: profile_m4.py [--elf build/cortex-m4f-tests/target_images/bench_m4.elf] [--bench cycle]
                     [--top 40]
"""
import argparse
import bisect
import collections
import os
import subprocess
import sys
import tempfile


# The harness functions the wrapper returns to (bench_m4.c: time_reps, and main for the warm call;
# the wrapper may tail-call its fixture, which then returns there directly).
HARNESS = {"time_reps", "main"}


def symbols(elf):
    """Sorted (start, end, name) of the ELF's function symbols (Thumb bit cleared)."""
    out = subprocess.run(["arm-none-eabi-nm", "-S", "--defined-only", elf], check=True,
                         capture_output=True, text=True).stdout
    syms = []
    for line in out.splitlines():
        parts = line.split()
        if len(parts) == 4 and parts[2] in "tTwW":
            start = int(parts[0], 16) & ~1
            syms.append((start, start + int(parts[1], 16), parts[3]))
    syms.sort()
    return syms


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--elf", default="build/cortex-m4f-tests/target_images/bench_m4.elf")
    ap.add_argument("--bench", default="cycle")
    ap.add_argument("--top", type=int, default=40)
    args = ap.parse_args()
    syms = symbols(args.elf)
    starts = [s[0] for s in syms]
    entry = {s[0]: s[2] for s in syms}
    wrapper = "bench_" + args.bench
    tail = " " + wrapper + "\n"

    def name_of(pc):
        i = bisect.bisect_right(starts, pc) - 1
        if i >= 0 and pc < max(syms[i][1], syms[i][0] + 2):
            return syms[i][2]
        return "?%08x" % pc

    tmp = tempfile.mkdtemp()
    fifo = os.path.join(tmp, "exec.log")
    os.mkfifo(fifo)
    qemu = subprocess.Popen(
        ["qemu-system-arm", "-M", "netduinoplus2", "-nographic", "-monitor", "none",
         "-singlestep", "-d", "exec,nochain", "-D", fifo,
         "-semihosting-config", "enable=on,target=native", "-kernel", args.elf],
        stdout=subprocess.DEVNULL)
    selfc = collections.Counter()
    incl = collections.Counter()
    edges = collections.Counter()  # (caller, callee): instructions of callee under caller
    calls = 0
    total = 0
    stack = []  # function names, outermost (the wrapper) first, while inside the wrapper
    cache = {}
    with open(fifo, "r", errors="replace") as log:
        for line in log:
            if not stack:
                # Outside the benchmark: QEMU ends each line with the symbol's name, a cheap
                # test before parsing the PC.
                if not line.endswith(tail) or not line.startswith("Trace"):
                    continue
                b = line.find("[")
                pc = int(line[b + 10:b + 18], 16)
                if entry.get(pc) != wrapper:
                    continue
                stack.append(wrapper)
                calls += 1
            else:
                if not line.startswith("Trace"):
                    continue
                b = line.find("[")
                pc = int(line[b + 10:b + 18], 16)
            fn = cache.get(pc)
            if fn is None:
                fn = cache[pc] = name_of(pc)
            if fn != stack[-1]:
                if pc in entry:  # a call (or a tail call) to fn's first instruction
                    stack.append(fn)
                elif fn in stack:  # a return into a caller
                    while stack[-1] != fn:
                        stack.pop()
                elif fn in HARNESS:  # back in the harness: the call is over
                    stack.clear()
                    continue
                else:  # a jump into another function's body (shared tail code)
                    stack.append(fn)
            if not stack:
                continue
            total += 1
            selfc[fn] += 1
            for f in set(stack):
                incl[f] += 1
            for k in range(1, len(stack)):
                edges[(stack[k - 1], stack[k])] += 1
    qemu.wait()
    os.unlink(fifo)
    os.rmdir(tmp)
    if calls == 0:
        sys.exit("profile_m4: %s never ran" % wrapper)
    print("profile of %s: %d calls, %.0f instructions per call" % (wrapper, calls, total / calls))
    print("%10s %10s  function" % ("self", "incl"))
    for fn, n in selfc.most_common(args.top):
        print("%10.0f %10.0f  %s" % (n / calls, incl[fn] / calls, fn))
    print("-- inclusive, top:")
    for fn, n in incl.most_common(args.top):
        print("%10.0f  %s" % (n / calls, fn))
    print("-- calls (caller -> callee, the callee's inclusive instructions there):")
    for (a, b), n in edges.most_common(3 * args.top):
        print("%10.0f  %s -> %s" % (n / calls, a, b))


if __name__ == "__main__":
    main()
