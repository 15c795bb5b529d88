"""Scale of one diagram: load, compile and a short simulation for 1k, 10k and 100k blocks.

Two generated diagrams, each built through the Python API and read from a YAML file:

- chain: a Sine, then first-order lags 1/(0.1 s + 1) in series, ending in a Scope;
- tree:  Sine leaves summed pairwise by Sum('++') blocks up to one root, which feeds an
  Integrator and a Scope (a binary tree: every Sum has two inputs).

For each it prints the wall time of building (API) or loading (file), of compile(), and
of a short run (rk4, dt = 1 ms, 10 steps), and each divided by the number of blocks in
µs: when that per-block cost stays flat from 1k to 100k blocks, the work is linear.
Ratios only, no asserts (wall times depend on the machine).

    python benchmarks/scale.py [--sizes 1000,10000,100000] [--quick] [--diagrams chain,tree]
                               [--via api,yaml]
"""

from __future__ import annotations

import argparse
import os
import tempfile
import time

import blocks
from blocksim import Diagram, load, simulate


def chain_api(n: int) -> Diagram:
    d = Diagram("chain")
    d.add("src", blocks.Sine(frequency=1.0))
    prev = "src"
    for i in range(n - 2):
        d.add(f"lag{i}", blocks.TransferFunction([1.0], [0.1, 1.0]))
        d.connect(prev, f"lag{i}")
        prev = f"lag{i}"
    d.add("scope", blocks.Scope())
    d.connect(prev, "scope")
    return d


def chain_yaml(n: int) -> str:
    lines = ["name: chain", "blocks:", "  src: {type: Sine, frequency: 1.0}"]
    lines += [f"  lag{i}: {{type: TransferFunction, num: [1.0], den: [0.1, 1.0]}}"
              for i in range(n - 2)]
    lines += ["  scope: {type: Scope}", "connections:"]
    prev = "src"
    for i in range(n - 2):
        lines.append(f"  - {prev} -> lag{i}")
        prev = f"lag{i}"
    lines.append(f"  - {prev} -> scope")
    return "\n".join(lines) + "\n"


def _tree_plan(n: int):
    """(leaves, sums) of a binary tree of about n blocks: sums[k] = (name, in1, in2)."""
    leaves = max(2, (n - 1) // 2)
    level = [f"s{i}" for i in range(leaves)]
    sums, k = [], 0
    while len(level) > 1:
        nxt = []
        for j in range(0, len(level) - 1, 2):
            name = f"a{k}"
            k += 1
            sums.append((name, level[j], level[j + 1]))
            nxt.append(name)
        if len(level) % 2:
            nxt.append(level[-1])
        level = nxt
    return [f"s{i}" for i in range(leaves)], sums, level[0]


def tree_api(n: int) -> Diagram:
    leaves, sums, root = _tree_plan(n)
    d = Diagram("tree")
    for i, name in enumerate(leaves):
        d.add(name, blocks.Sine(frequency=1.0 + i % 7))
    for name, a, b in sums:
        d.add(name, blocks.Sum("++"))
        d.connect(a, f"{name}.in1")
        d.connect(b, f"{name}.in2")
    d.add("x", blocks.Integrator())
    d.add("scope", blocks.Scope())
    d.connect(root, "x")
    d.connect("x", "scope")
    return d


def tree_yaml(n: int) -> str:
    leaves, sums, root = _tree_plan(n)
    lines = ["name: tree", "blocks:"]
    lines += [f"  {name}: {{type: Sine, frequency: {1.0 + i % 7}}}" for i, name in enumerate(leaves)]
    lines += [f"  {name}: {{type: Sum, signs: '++'}}" for name, _, _ in sums]
    lines += ["  x: {type: Integrator}", "  scope: {type: Scope}", "connections:"]
    for name, a, b in sums:
        lines += [f"  - {a} -> {name}.in1", f"  - {b} -> {name}.in2"]
    lines += [f"  - {root} -> x", "  - x -> scope"]
    return "\n".join(lines) + "\n"


def timed(fn):
    start = time.perf_counter()
    value = fn()
    return time.perf_counter() - start, value


def measure(kind: str, via: str, n: int, folder: str):
    if via == "api":
        build = chain_api if kind == "chain" else tree_api
        t_load, diagram = timed(lambda: build(n))
    else:
        path = os.path.join(folder, f"{kind}_{n}.yaml")
        with open(path, "w", encoding="utf-8") as f:
            f.write((chain_yaml if kind == "chain" else tree_yaml)(n))
        t_load, diagram = timed(lambda: load(path))
    t_compile, model = timed(diagram.compile)
    t_sim, _ = timed(lambda: simulate(model, t_final=0.01, solver="rk4", dt=1e-3))
    return len(model.blocks), t_load, t_compile, t_sim


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", default="1000,10000,100000",
                        help="comma-separated block counts (default 1000,10000,100000)")
    parser.add_argument("--quick", action="store_true", help="sizes 1000 and 10000 only")
    parser.add_argument("--diagrams", default="chain,tree", help="chain, tree or both")
    parser.add_argument("--via", default="api,yaml", help="api, yaml or both")
    args = parser.parse_args(argv)
    sizes = [1000, 10000] if args.quick else [int(s) for s in args.sizes.split(",")]
    head = (f"{'diagram':8s} {'via':5s} {'blocks':>7s} {'load s':>8s} {'compile s':>9s} "
            f"{'sim s':>7s} {'load µs/blk':>11s} {'compile µs/blk':>14s} {'sim µs/blk':>10s}")
    print(head)
    print("-" * len(head))
    with tempfile.TemporaryDirectory() as folder:
        for kind in args.diagrams.split(","):
            for via in args.via.split(","):
                for n in sizes:
                    nb, tl, tc, ts = measure(kind, via, n, folder)
                    print(f"{kind:8s} {via:5s} {nb:7d} {tl:8.2f} {tc:9.2f} {ts:7.2f} "
                          f"{tl / nb * 1e6:11.1f} {tc / nb * 1e6:14.1f} {ts / nb * 1e6:10.1f}",
                          flush=True)
    print("\nload: building through the API, or load() of the YAML file (parse included);"
          "\nsim: simulate() for 10 rk4 steps of 1 ms, every signal logged. A flat µs/blk"
          " column from 1k to 100k blocks means linear work.")


if __name__ == "__main__":
    main()
