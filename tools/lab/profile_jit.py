#!/usr/bin/env python3
"""profile_jit.py - where lavapipe's JIT-compiled shaders spend their time, instruction by instruction.

perf sees llvmpipe's shader code only as anonymous executable memory ("[JIT]"), which is gone when the
process exits. This script runs a command under perf and gdb, stops it at a function you name (while the
pipelines still exist), copies every anonymous executable mapping out of the process, and then attributes
perf's samples to the JIT regions and to their instructions (objdump).

    tools/lab/profile_jit.py --break bxc::classify_rays -- build/bin/brixel bench proc:blob-256k \\
        --rays 1000000 --repeat 3 --no-peers --no-accuracy

(`bxc::classify_rays` runs right after `brixel bench`'s traces.) Prints the share of samples per JIT region
(one region holds one or a few pipelines: find the trace by its share when the traces dominate), then the
hottest instructions and 256-byte blocks of the top regions. perf attributes a stalled load's time to the
instructions just after it, so a load that misses the cache shows as a hot instruction right behind it.
Needs perf, gdb and objdump (Debian: linux-perf, gdb, binutils); writes into --work (default /tmp/brixel_jit).
"""
import argparse
import collections
import os
import shutil
import subprocess
import sys

GDB_DUMP = r'''
import gdb
for line in gdb.execute("info proc mappings", to_string=True).splitlines():
    f = line.split()
    # Anonymous executable mappings: start, end, size, offset, perms (no file name).
    if len(f) == 5 and f[0].startswith("0x") and "x" in f[4]:
        gdb.execute("dump binary memory %s/%s.bin %s %s" % (OUT, f[0][2:], f[0], f[1]))
'''


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--break", dest="brk", required=True, help="function to stop at (gdb breakpoint)")
    ap.add_argument("--work", default="/tmp/brixel_jit", help="scratch directory")
    ap.add_argument("--regions", type=int, default=1, help="regions to annotate")
    ap.add_argument("--top", type=int, default=25, help="instructions to list per region")
    ap.add_argument("command", nargs=argparse.REMAINDER, help="-- then the command to profile")
    a = ap.parse_args()
    cmd = a.command[1:] if a.command and a.command[0] == "--" else a.command
    if not cmd:
        ap.error("no command given")
    for tool in ("perf", "gdb", "objdump"):
        if not shutil.which(tool):
            sys.exit("profile_jit.py: %s not found" % tool)
    shutil.rmtree(a.work, ignore_errors=True)
    os.makedirs(a.work)
    script = os.path.join(a.work, "dump.py")
    with open(script, "w") as f:
        f.write("OUT = %r\n" % a.work + GDB_DUMP)
    data = os.path.join(a.work, "perf.data")
    gdb = ["gdb", "-batch", "-ex", "set pagination off", "-ex", "set breakpoint pending on", "-ex",
           "break " + a.brk, "-ex", "run", "-ex", "source " + script, "-ex", "kill", "--args"] + cmd
    with open(os.path.join(a.work, "run.log"), "w") as log:
        subprocess.run(["perf", "record", "-o", data, "--"] + gdb, stdout=log, stderr=subprocess.STDOUT,
                       check=True)
    regions = []
    for name in os.listdir(a.work):
        if name.endswith(".bin"):
            start = int(name[:-4], 16)
            regions.append((start, start + os.path.getsize(os.path.join(a.work, name)), name[:-4]))
    if not regions:
        sys.exit("profile_jit.py: the breakpoint was not reached (see %s/run.log)" % a.work)
    ips = subprocess.run(["perf", "script", "-i", data, "-F", "ip"], capture_output=True, text=True).stdout
    per_region = collections.Counter()
    per_ip = collections.defaultdict(collections.Counter)
    total = 0
    for line in ips.split():
        ip = int(line, 16)
        total += 1
        for start, end, name in regions:
            if start <= ip < end:
                per_region[name] += 1
                per_ip[name][ip] += 1
    print("samples: %d in all" % total)
    for name, n in per_region.most_common():
        print("  JIT region %s: %d samples, %.1f%%" % (name, n, 100.0 * n / total))
    for name, _ in per_region.most_common(a.regions):
        start = int(name, 16)
        asm = subprocess.run(["objdump", "-D", "-b", "binary", "-m", "i386:x86-64", "--adjust-vma=0x%x" % start,
                              os.path.join(a.work, name + ".bin")], capture_output=True, text=True).stdout
        text = {}
        for line in asm.splitlines():
            addr, _, rest = line.partition(":")
            try:
                text[int(addr.strip(), 16)] = rest.split("\t")[-1].strip()  # the instruction, no bytes
            except ValueError:
                pass
        counts = per_ip[name]
        n = sum(counts.values())
        print("\nregion %s: hottest instructions (share of the region's samples)" % name)
        for ip, k in counts.most_common(a.top):
            print("  %x %5.1f%%  %s" % (ip, 100.0 * k / n, text.get(ip, "?")))
        blocks = collections.Counter()
        for ip, k in counts.items():
            blocks[(ip - start) // 256] += k
        print("region %s: 256-byte blocks with at least 2%% of its samples" % name)
        for b, k in sorted(blocks.items()):
            if k >= 0.02 * n:
                print("  %x %5.1f%%" % (start + 256 * b, 100.0 * k / n))
        print("(disassemble a block: objdump -D -b binary -m i386:x86-64 --adjust-vma=0x%x %s/%s.bin)"
              % (start, a.work, name))


if __name__ == "__main__":
    main()
