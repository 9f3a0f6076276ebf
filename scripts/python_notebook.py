#!/usr/bin/env python3
"""Writes docs/python-study.ipynb, the Python package's notebook
(docs/python.md): it opens the committed chapter 6 study, plots the fitness
figure of the dissertation's section 6.4.5 with matplotlib, and re-evaluates a
champion, with its outputs. The cells are executed here, in order, in one
namespace with docs/ as the working directory, as Jupyter would run them, so
the notebook needs no Jupyter to be made; open it in any.

    PYTHONPATH=build/release/python /usr/bin/python3 scripts/python_notebook.py          # write
    PYTHONPATH=build/release/python /usr/bin/python3 scripts/python_notebook.py --check  # ctest

--check executes the cells again and fails unless every text output equals
the committed notebook's (the figures' PNG bytes may differ by matplotlib
version and are not compared), so the committed outputs stay the package's.
"""

import ast
import base64
import contextlib
import io
import json
import os
import pathlib
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

ROOT = pathlib.Path(__file__).resolve().parents[1]
NOTEBOOK = ROOT / "docs" / "python-study.ipynb"

CELLS = [
    ("markdown", """# Sinew from Python: a study, a figure, a champion

This notebook uses the `sinew` package (`docs/python.md`) on the reduced chapter 6 study
committed in `docs/results/chapter6-reduced/` (the DMM against NEAT on the sinusoid,
`docs/study-chapter6.md`). Run it with the build tree's package on the path, from `docs/`:
`PYTHONPATH=../build/release/python jupyter notebook python-study.ipynb`. Its outputs are
written by `scripts/python_notebook.py`, which executes the cells."""),
    ("code", """import sinew
import matplotlib.pyplot as plt

study = sinew.open_study("results/chapter6-reduced")
study.summary.groupby("treatment")[["best_fitness", "best_mean_torso_height"]].agg(["mean", "std"])"""),
    ("markdown", """## The fitness figure of section 6.4.5

The dissertation compares the treatments by the best and the mean fitness of each generation,
averaged over the replicates; `curves.csv` holds both with their 95% confidence
half-widths."""),
    ("code", """fig, ax = plt.subplots(figsize=(7, 4))
for treatment, curve in study.curves.groupby("treatment"):
    g = curve["generation"]
    line, = ax.plot(g, curve["best_fitness_mean"], label=f"{treatment}: best (95% CI)")
    ax.fill_between(g, curve["best_fitness_mean"] - curve["best_fitness_ci95"],
                    curve["best_fitness_mean"] + curve["best_fitness_ci95"],
                    color=line.get_color(), alpha=0.2)
    ax.plot(g, curve["mean_fitness_mean"], linestyle="--", color=line.get_color(),
            label=f"{treatment}: mean")
ax.set_xlabel("generation")
ax.set_ylabel("distance in 5 s (m)")
ax.set_title("Chapter 6, reduced: DMM (GA) against NEAT on the sinusoid")
ax.legend()
plt.show()"""),
    ("code", """last = study.curves[study.curves.generation == study.curves.generation.max()]
last[["treatment", "generation", "replicates", "best_fitness_mean", "mean_fitness_mean"]]"""),
    ("markdown", """## Re-evaluating a champion

`sinew.evaluate` runs one evaluation in this process through the worker's own path, so a
champion gives its recorded fitness bit for bit. The study's run directories are not
committed; this is the golden chapter 6 champion of the test suite (the default chapter 6
config, genome 42, seed 42)."""),
    ("code", """champion = sinew.Champion("../tests/python/data/chapter6_golden.champion.json")
e = sinew.evaluate({"name": "chapter6"}, champion, trace=True)
print(f"recorded {champion.fitness!r}, evaluated {e.fitness!r}, identical: {e.fitness == champion.fitness}")
print(e.outcome, {name: round(value, 4) for name, value in e.metrics.items()})"""),
    ("code", """ax = e.trace.plot(x="time", y=["torso_x", "torso_y", "torso_z"], figsize=(7, 3))
ax.set_ylabel("m")
ax.set_title("The champion's torso, step by step (trace=True)")
plt.show()"""),
]


def run_cell(source, namespace):
    """Executes one cell; returns its outputs in nbformat 4."""
    outputs = []
    tree = ast.parse(source)
    last = tree.body.pop() if tree.body and isinstance(tree.body[-1], ast.Expr) else None
    stdout = io.StringIO()
    shown = []
    real_show = plt.show

    def show(*_, **__):
        for number in plt.get_fignums():
            buffer = io.BytesIO()
            plt.figure(number).savefig(buffer, format="png", dpi=80, bbox_inches="tight")
            shown.append(base64.b64encode(buffer.getvalue()).decode())
        plt.close("all")

    plt.show = show
    try:
        with contextlib.redirect_stdout(stdout):
            exec(compile(tree, "<cell>", "exec"), namespace)
            value = eval(compile(ast.Expression(last.value), "<cell>", "eval"),
                         namespace) if last else None
    finally:
        plt.show = real_show
    if stdout.getvalue():
        outputs.append({"output_type": "stream", "name": "stdout",
                        "text": stdout.getvalue().splitlines(keepends=True)})
    for png in shown:
        outputs.append({"output_type": "display_data", "metadata": {},
                        "data": {"image/png": png, "text/plain": ["<Figure>"]}})
    if value is not None:
        data = {"text/plain": repr(value).splitlines(keepends=True)}
        if hasattr(value, "_repr_html_"):
            data["text/html"] = value._repr_html_().splitlines(keepends=True)
        outputs.append({"output_type": "execute_result", "metadata": {}, "data": data,
                        "execution_count": None})
    return outputs


def build():
    os.chdir(ROOT / "docs")
    namespace = {"__name__": "__main__"}
    cells = []
    count = 0
    for kind, source in CELLS:
        cell = {"cell_type": kind, "metadata": {}, "source": source.splitlines(keepends=True)}
        if kind == "code":
            count += 1
            cell["execution_count"] = count
            cell["outputs"] = run_cell(source, namespace)
            for o in cell["outputs"]:
                if o["output_type"] == "execute_result":
                    o["execution_count"] = count
        cells.append(cell)
    return {"cells": cells, "metadata": {
        "kernelspec": {"display_name": "Python 3", "language": "python", "name": "python3"},
        "language_info": {"name": "python"}}, "nbformat": 4, "nbformat_minor": 5}


def texts(notebook):
    """Every cell's source and text outputs, figures left out."""
    out = []
    for cell in notebook["cells"]:
        out.append(("source", "".join(cell["source"])))
        for o in cell.get("outputs", []):
            if o["output_type"] == "stream":
                out.append(("stream", "".join(o["text"])))
            elif "data" in o:
                out.append(("data", "".join(o["data"].get("text/plain", []))))
    return out


def main():
    notebook = build()
    if "--check" in sys.argv[1:]:
        committed = json.loads(NOTEBOOK.read_text())
        if texts(committed) != texts(notebook):
            for a, b in zip(texts(committed), texts(notebook)):
                if a != b:
                    print(f"python_notebook: {NOTEBOOK.name} has\n{a[1]}\nbut the cells give\n{b[1]}")
                    break
            print(f"python_notebook: {NOTEBOOK} is not current: run scripts/python_notebook.py",
                  file=sys.stderr)
            return 1
        print(f"python_notebook: {NOTEBOOK.name}'s outputs are the cells' "
              f"({len(texts(notebook))} sources and outputs)")
        return 0
    NOTEBOOK.write_text(json.dumps(notebook, indent=1) + "\n")
    print(f"python_notebook: wrote {NOTEBOOK}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
