"""Worst-case stack of a function on the Cortex-M4 build: frames summed along its deepest call chain.

Frames come from GCC's ``-fstack-usage`` ``.su`` files for every function we compile (the
generated code and the wrapper), and, for precompiled library code (newlib's libm has no
``.su``), from its disassembly: every ``push``/``stmdb sp!``, ``vpush`` and ``sub sp, #n`` in
the function, summed (an upper bound when a function pushes on separate paths). Call edges
come from the linked ELF: ``bl`` and tail-call ``b`` to another function's start. An
indirect call (``blx rN``) or recursion makes the bound unknown, and is reported as such.
"""
import re
import subprocess
from dataclasses import dataclass, field
from pathlib import Path

from .m4_cycles import parse_line

_HEADER = re.compile(r"^([0-9a-f]+) <([^>]+)>:$")
_TARGET = re.compile(r"^[0-9a-f]+ <([^>+]+)>")


@dataclass
class Function:
    """A function of the linked ELF: its disassembly-derived frame and its callees."""

    name: str
    frame: int = 0
    calls: set = field(default_factory=set)
    indirect: bool = False


def _words(operands):
    m = re.search(r"\{([^}]*)\}", operands)
    total = 0
    for item in (m.group(1).split(",") if m else []):
        item = item.strip()
        r = re.fullmatch(r"([rsd])(\d+)-[rsd](\d+)", item)
        n = int(r.group(3)) - int(r.group(2)) + 1 if r else 1
        total += n * (2 if item.startswith("d") else 1)
    return total


def functions_of(elf, objdump="arm-none-eabi-objdump"):
    """{name: Function} for every function in the ELF's code."""
    text = subprocess.run([objdump, "-d", str(elf)], check=True, capture_output=True, text=True).stdout
    out, current = {}, None
    for line in text.splitlines():
        h = _HEADER.match(line)
        if h:
            current = out.setdefault(h.group(2), Function(h.group(2)))
            continue
        parsed = parse_line(line)
        if not parsed or current is None:
            continue
        mnemonic, ops = parsed[1].mnemonic.lower().split(".")[0], parsed[1].operands.lower()
        if mnemonic == "push" or (mnemonic == "stmdb" and ops.startswith("sp!")):
            current.frame += 4 * _words(ops)
        elif mnemonic == "vpush" or (mnemonic == "vstmdb" and ops.startswith("sp!")):
            current.frame += 4 * _words(ops)
        elif mnemonic in ("sub", "subw") and re.match(r"sp, (sp, )?#", ops):
            current.frame += int(re.search(r"#(\d+)", ops).group(1))
        elif mnemonic in ("bl", "b") or re.fullmatch(r"b(eq|ne|cs|cc|hs|lo|mi|pl|vs|vc|hi|ls|ge|lt|gt|le)", mnemonic):
            t = _TARGET.match(ops)
            if t and t.group(1) != current.name and (mnemonic == "bl" or "+" not in ops.split("<", 1)[1]):
                current.calls.add(t.group(1))
        elif mnemonic == "blx":
            current.indirect = True
    return out


def read_su(folder):
    """{function: (bytes, qualifier)} from every ``.su`` file under ``folder``."""
    out = {}
    for path in sorted(Path(folder).rglob("*.su")):
        for line in path.read_text().splitlines():
            where, size, qualifier = line.rsplit("\t", 2)
            out[where.rsplit(":", 1)[1]] = (int(size), qualifier)
    return out


@dataclass
class StackBound:
    """Deepest chain from a root: total bytes (None if unbounded), the chain and each frame's source."""

    total: int | None
    chain: list
    reason: str = ""


def worst_case(root, functions, su):
    """Worst-case stack bytes of ``root`` and everything it can call."""
    memo, active = {}, set()

    def frame(name):
        if name in su:
            size, qualifier = su[name]
            if qualifier.startswith("dynamic") and "bounded" not in qualifier:
                raise ValueError(f"{name} has a dynamic stack frame (.su says {qualifier})")
            return size, ".su"
        return functions[name].frame, "disassembly"

    def visit(name):
        if name in memo:
            return memo[name]
        if name in active:
            raise ValueError(f"recursion through {name}")
        if name not in functions:
            raise ValueError(f"{name} is called but not in the ELF")
        if functions[name].indirect:
            raise ValueError(f"{name} makes an indirect call")
        active.add(name)
        size, source = frame(name)
        best = (0, [])
        for callee in sorted(functions[name].calls):
            sub = visit(callee)
            if sub[0] > best[0]:
                best = sub
        active.discard(name)
        memo[name] = (size + best[0], [(name, size, source)] + best[1])
        return memo[name]

    try:
        total, chain = visit(root)
    except ValueError as err:
        return StackBound(None, [], str(err))
    return StackBound(total, chain)
