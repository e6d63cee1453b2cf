"""Cortex-M4 cycle estimate from an instruction trace under QEMU (QEMU itself is not cycle-accurate).

How: QEMU runs the firmware one instruction per translation block (``-singlestep``) and logs
every block it executes (``-d exec,nochain``), so the log is the exact sequence of executed
instruction addresses. Each address is looked up in the ELF's disassembly and charged the
cycle count the *Cortex-M4 Technical Reference Manual* r0p1 (ARM DDI 0439B) gives for it:
its instruction set summary with cycle counts (processor chapter) and the FPU instruction
table (e.g. VADD/VMUL 1, VFMA/VMLA 3, VDIV/VSQRT 14, VLDR 2, LDM/PUSH 1 + N).
Branches are charged 1 + P when taken (the next traced address is not the fall-through) and
1 when not, where P, the pipeline refill, is 1..3 cycles.

Three profiles bracket what the manual leaves open:

``low``
    P = 1, neighbouring loads/stores pipelined to 1 cycle, SDIV/UDIV 2 cycles.
``nominal``
    P = 2, every single load/store 2 cycles, SDIV/UDIV 12 cycles.
``high``
    P = 3, otherwise as nominal.

All three assume zero-wait-state memory (code and constants in SRAM/CCM, or hits in an
STM32F4's ART accelerator); flash wait-state misses, interrupts and bus contention come on
top. Instructions skipped inside an IT block are charged as if executed (conservative).
"""
import bisect
import re
import subprocess
from dataclasses import dataclass

PROFILES = {
    "low": {"P": 1, "load": 1, "store": 1, "div": 2},
    "nominal": {"P": 2, "load": 2, "store": 2, "div": 12},
    "high": {"P": 3, "load": 2, "store": 2, "div": 12},
}

_CONDITIONS = ("eq", "ne", "cs", "hs", "cc", "lo", "mi", "pl", "vs", "vc", "hi", "ls", "ge", "lt", "gt", "le", "al")
_BRANCHES = {"b", "bl", "blx", "bx"} | {"b" + c for c in _CONDITIONS}
_FPU_3 = {"vmla", "vmls", "vnmla", "vnmls", "vfma", "vfms", "vfnma", "vfnms"}
_FPU_14 = {"vdiv", "vsqrt"}
_LOADS = {"ldr", "ldrb", "ldrh", "ldrsb", "ldrsh", "ldrt", "ldrex", "ldrexb", "ldrexh"}
_STORES = {"str", "strb", "strh", "strt", "strex", "strexb", "strexh"}
_MULTI = {"push", "pop", "ldm", "ldmia", "ldmfd", "ldmdb", "stm", "stmia", "stmea", "stmdb", "stmfd"}
_VMULTI = {"vpush", "vpop", "vldm", "vldmia", "vldmdb", "vstm", "vstmia", "vstmdb"}
_KNOWN = (_BRANCHES | _FPU_3 | _FPU_14 | _LOADS | _STORES | _MULTI | _VMULTI
          | {"cbz", "cbnz", "tbb", "tbh", "ldrd", "strd", "vldr", "vstr", "vmov", "sdiv", "udiv"})
_TRACE_PC = re.compile(r"^Trace \d+: \S+ \[[0-9a-f]+/([0-9a-f]+)/")


@dataclass(frozen=True)
class Instruction:
    """One disassembled instruction: size in bytes, mnemonic, operand text."""

    size: int
    mnemonic: str
    operands: str


def disassemble(elf, objdump="arm-none-eabi-objdump"):
    """{address: Instruction} of every instruction in the ELF's code."""
    text = subprocess.run([objdump, "-d", str(elf)],
                          check=True, capture_output=True, text=True).stdout
    out = {}
    for line in text.splitlines():
        parsed = parse_line(line)
        if parsed:
            out[parsed[0]] = parsed[1]
    return out


def parse_line(line):
    """(address, Instruction) of one ``objdump -d`` instruction line, else None (data, labels)."""
    parts = line.split("\t")
    if len(parts) < 3 or not parts[0].endswith(":") or parts[2].startswith("."):
        return None
    try:
        address = int(parts[0][:-1], 16)
        raw = bytes.fromhex(parts[1].replace(" ", ""))
    except ValueError:
        return None
    operands = parts[3].split(";")[0].strip() if len(parts) > 3 else ""
    return address, Instruction(len(raw), parts[2], operands)


def symbols(elf, nm="arm-none-eabi-nm"):
    """{function name: (start address, size)} from the ELF symbol table."""
    text = subprocess.run([nm, "-S", "--defined-only", str(elf)], check=True, capture_output=True, text=True).stdout
    out = {}
    for line in text.splitlines():
        parts = line.split()
        if len(parts) == 4 and parts[2] in "tTwW":
            out[parts[3]] = (int(parts[0], 16) & ~1, int(parts[1], 16))
    return out


def trace_addresses(log_text):
    """Executed instruction addresses, in order, from a ``-singlestep -d exec,nochain`` log."""
    return [int(m.group(1), 16) for m in map(_TRACE_PC.match, log_text.splitlines()) if m]


def _register_count(operands):
    """Words moved by a register list like ``{r4, r5, lr}`` or ``{d8-d9}`` or ``{s16-s19}``."""
    m = re.search(r"\{([^}]*)\}", operands)
    if not m:
        return 1
    words = 0
    for item in m.group(1).split(","):
        item = item.strip()
        r = re.fullmatch(r"([rsd])(\d+)-[rsd](\d+)", item)
        width = 2 if item.startswith("d") else 1
        words += width * ((int(r.group(3)) - int(r.group(2)) + 1) if r else 1)
    return words


def _base(head):
    """The mnemonic without a condition suffix an IT block adds (``vldreq`` -> ``vldr``)."""
    if head in _KNOWN or head[-2:] not in _CONDITIONS or len(head) < 4:
        return head
    return head[:-2] if head[:-2] in _KNOWN | {"mov", "add", "sub", "vadd", "vsub", "vmul", "vneg", "vabs"} else head


def cycles(instruction, taken, profile):
    """Cycles of one executed instruction under a profile (see the module docstring)."""
    p = PROFILES[profile]
    mnemonic = instruction.mnemonic.lower()
    head = _base(mnemonic.split(".")[0])
    ops = instruction.operands.lower()
    writes_pc = bool(re.match(r"pc\b", ops)) or ("pc" in ops and "{" in ops
                                                  and head in ("pop", "ldm", "ldmia", "ldmfd"))
    if head in _BRANCHES or head in ("cbz", "cbnz"):
        return 1 + (p["P"] if taken else 0)
    if head in ("tbb", "tbh"):
        return 2 + p["P"]
    if head in _MULTI:
        return 1 + _register_count(ops) + (p["P"] if writes_pc else 0)
    if head in _VMULTI:
        return 1 + _register_count(ops)
    if head in ("ldrd", "strd"):
        return 3
    if head in _LOADS:
        return p["load"] + (p["P"] if writes_pc else 0)
    if head in _STORES:
        return p["store"]
    if head in ("vldr", "vstr"):
        return 2
    if head in _FPU_14:
        return 14
    if head in _FPU_3:
        return 3
    if head == "vmov" and ops.count(",") >= 2:
        return 2  # two core registers <-> a double or two singles
    if head in ("sdiv", "udiv"):
        return p["div"]
    if writes_pc and head in ("mov", "add"):
        return 1 + p["P"]
    return 1


@dataclass
class CallCost:
    """Executed instructions and cycles (per profile) of one call, callees included."""

    function: str
    instructions: int
    cycles: dict


def call_costs(addresses, program, functions, names):
    """Cost of every call to each function in ``names``, in trace order.

    A call starts at the function's first instruction, entered from a 4-byte ``bl`` at
    address A, and ends when execution reaches A + 4; everything executed in between
    (library callees too) belongs to the call.
    """
    starts = {functions[n][0]: n for n in names}
    cost = {}  # (address, taken) -> cycles per profile: the same at every execution of the instruction
    out = []
    i = 0
    while i < len(addresses):
        name = starts.get(addresses[i])
        if name is None or i == 0:
            i += 1
            continue
        caller = program.get(addresses[i - 1])
        if caller is None or caller.mnemonic.split(".")[0] != "bl":
            i += 1
            continue
        ret = addresses[i - 1] + caller.size
        j = i
        totals = dict.fromkeys(PROFILES, 0)
        while j < len(addresses) and addresses[j] != ret:
            ins = program[addresses[j]]
            nxt = addresses[j + 1] if j + 1 < len(addresses) else None
            taken = nxt is not None and nxt != addresses[j] + ins.size
            key = (addresses[j], taken)
            if key not in cost:
                cost[key] = [(prof, cycles(ins, taken, prof)) for prof in PROFILES]
            for prof, c in cost[key]:
                totals[prof] += c
            j += 1
        if j == len(addresses):
            raise RuntimeError(f"trace ended inside a call to {name}")
        out.append(CallCost(name, j - i, totals))
        i = j
    return out


def self_cycles(addresses, program, functions, root, profile="nominal"):
    """{function: cycles spent in its own instructions} over every call of ``root``.

    Shows where a call's time goes (which library routine), callees counted separately.
    """
    spans = sorted((start, start + max(size, 1), name) for name, (start, size) in functions.items())
    starts = [s for s, _, _ in spans]
    out = {}
    inside = None
    root_start = functions[root][0]
    for i, pc in enumerate(addresses):
        if inside is None:
            caller = program.get(addresses[i - 1]) if i else None
            if pc == root_start and caller is not None and caller.mnemonic.split(".")[0] == "bl":
                inside = addresses[i - 1] + caller.size
            else:
                continue
        if pc == inside:
            inside = None
            continue
        k = bisect.bisect_right(starts, pc) - 1
        name = spans[k][2] if k >= 0 and pc < spans[k][1] else "?"
        ins = program[pc]
        nxt = addresses[i + 1] if i + 1 < len(addresses) else None
        out[name] = out.get(name, 0) + cycles(ins, nxt is not None and nxt != pc + ins.size, profile)
    return out


def non_control_jumps(addresses, program):
    """Count of trace steps where an instruction that cannot jump is not followed by its successor.

    Zero for a true one-instruction-per-block trace; anything else means QEMU logged whole
    blocks and instruction counts would be too low.
    """
    bad = 0
    for pc, nxt in zip(addresses, addresses[1:]):
        ins = program.get(pc)
        if ins is None:
            bad += 1
            continue
        head = _base(ins.mnemonic.lower().split(".")[0])
        ops = ins.operands.lower()
        jumps = (head in _BRANCHES or head in ("cbz", "cbnz", "tbb", "tbh", "bkpt", "svc")
                 or ops.startswith("pc") or (head in _MULTI and "pc" in ops))
        if nxt != pc + ins.size and not jumps:
            bad += 1
    return bad
