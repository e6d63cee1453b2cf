"""Benchmark: Cortex-M4 cycles per ``asmc_control`` call beside library-only baselines.

Estimated, not timed: QEMU is not cycle-accurate, so the firmware of `verify.c.pil` is run
with an instruction trace and each executed instruction is charged its Cortex-M4 TRM cycle
count (`verify.c.m4_cycles`: profiles low / nominal / high, zero-wait memory). The baselines
(verify/c/pil_src/baseline.c) are measured the same way in the same run:

* ``asmc_handwritten``: the hand-written straight-line copy of the law (codegen/reference/), the
  baseline, built with the same flags;
* ``pil_baseline_sincos``: one ``sinf`` + ``cosf``, the least any heading law needs;
* ``pil_baseline_transcendentals``: the library calls the exact tanh law makes and nothing
  else (2 sinf, 2 cosf, atan2f, atanf, 2 tanhf, 4 powf): a lower bound for any implementation of the law.

Prints the table, the ratio to the lower bound, where the law's cycles go (newlib's libm by
function), the verdict against 2 us @ 168 MHz, and plots the per-call distribution.
"""
import argparse
import sys
from pathlib import Path

import numpy as np

from common.cli import run
from common.errors import UserError
from verify.c import m4_cycles, pil

PLOT = pil.ROOT / "build" / "pil_bench" / "m4_cycles.png"


def plot(costs, codes, path):
    """Histogram of nominal cycles per call, law (ASMC_OK calls) and baselines, budget marked."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    control = [c.cycles["nominal"] for c, code in zip([c for c in costs if c.function == "asmc_control"], codes)
               if code == 0]
    fig, ax = plt.subplots(figsize=(7, 3.5))
    bins = np.linspace(0, max(control) * 1.1, 60)
    ax.hist(control, bins=bins, label="asmc_control (ASMC_OK inputs)", alpha=0.8)
    hand = [c.cycles["nominal"] for c, code in zip([c for c in costs if c.function == "asmc_handwritten"], codes)
            if code == 0]
    if hand:
        ax.hist(hand, bins=bins, label="hand-written copy (ASMC_OK inputs)", alpha=0.6)
    for name, label in (("pil_baseline_transcendentals", "libm calls of the law only"),
                        ("pil_baseline_sincos", "sinf + cosf")):
        ax.hist([c.cycles["nominal"] for c in costs if c.function == name], bins=bins, label=label, alpha=0.8)
    budget = pil.BUDGET_S * pil.CLOCK_HZ
    ax.axvline(budget, color="k", ls="--", label=f"budget {budget:.0f} cycles (2 us @ 168 MHz)")
    ax.set_xlabel("Cortex-M4 cycles per call (nominal profile, estimated from the QEMU trace)")
    ax.set_ylabel("calls")
    ax.legend(fontsize=8)
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=120)
    plt.close(fig)


def main(argv=None):
    """``python -m verify.bench.m4 [--build DIR] [--plot PNG]``."""
    parser = argparse.ArgumentParser(prog="python -m verify.bench.m4", description=__doc__.split("\n")[0])
    parser.add_argument("--build", type=Path, default=pil.ROOT / "build" / "pil_bench")
    parser.add_argument("--plot", type=Path, default=PLOT)
    parser.add_argument("--timeout", type=float, default=120.0)
    args = parser.parse_args(argv)
    if not args.timeout > 0:
        raise UserError(f"--timeout must be > 0, got {args.timeout}")
    cases = pil.pil_inputs()
    print(f"building the PIL firmware ({len(cases)} inputs) and tracing it under QEMU ...", flush=True)
    b = pil.build(cases, args.build)
    eps, _ = pil.parse_output(pil.run_qemu(b.elf, args.timeout), len(cases))
    codes = [e[0] for e in pil.reference(cases, eps)]
    addresses, program, functions = pil.trace(b, args.timeout)
    costs = m4_cycles.call_costs(addresses, program, functions, [n for n in pil.TIMED if n in functions])
    summary = pil.summarize_cycles(costs, cases, codes)
    pil.print_cycles(summary)
    law = summary["asmc_control, wrapped headings"]["nominal"][0]
    floor = summary["pil_baseline_transcendentals"]["nominal"][0]
    sincos = summary["pil_baseline_sincos"]["nominal"][0]
    hand = summary.get("asmc_handwritten, wrapped headings")
    if hand is not None:
        print(f"  median generated asmc_control / hand-written straight-line copy (codegen/reference/): "
              f"{law / hand['nominal'][0]:.2f}x (aim: within 1.2x)")
    print(f"  median asmc_control / libm-calls-only baseline: {law / floor:.2f}x; / sinf+cosf: {law / sincos:.1f}x")
    budget = pil.BUDGET_S * pil.CLOCK_HZ
    print(f"  the library calls alone need {floor:.0f} cycles = {floor / budget:.1f}x the {budget:.0f}-cycle budget")
    libm = [n for n in ("sinf", "cosf", "atan2f", "atanf", "tanhf", "powf") if n in functions]
    per_call = m4_cycles.call_costs(addresses, program, functions, libm)
    print("  newlib libm, nominal cycles per call (median over every call in the run, callees included):")
    print("    " + ", ".join(f"{n} {np.median([c.cycles['nominal'] for c in per_call if c.function == n]):.0f}"
                             for n in libm if any(c.function == n for c in per_call)))
    spent = m4_cycles.self_cycles(addresses, program, functions, "asmc_control")
    total = sum(spent.values())
    print("  where asmc_control's cycles go (nominal, own instructions of each function, all calls):")
    for name, cyc in sorted(spent.items(), key=lambda kv: -kv[1])[:12]:
        print(f"    {name:28s} {100 * cyc / total:5.1f} %")
    plot(costs, codes, args.plot)
    print(f"  plot: {args.plot}")


if __name__ == "__main__":
    sys.exit(run(main))
