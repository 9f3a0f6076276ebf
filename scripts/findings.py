#!/usr/bin/env python3
"""Writes docs/findings.md and docs/parameters.md from the studies' outputs.

The claims of the dissertation's chapters 3 to 8, its own figures and the rule
that decides each verdict are written by hand in docs/findings/claims.toml;
the parameters it states, with Sinew's values and where they are set, in
docs/findings/parameters.toml. Everything Sinew measured (means, p-values,
budgets) is read here from docs/results/*/ (summary.csv, comparison.md,
fins.md, tails.md, tails.csv), so the pages never drift from the outputs.

  scripts/findings.py                  # rewrite both pages
  scripts/findings.py --check          # exit 1 if a page or an output disagrees
  scripts/findings.py --check --sinew build/release/master/sinew
                                       # also check every audited value against
                                       # `sinew config` and the study plans
  scripts/findings.py --results DIR --out DIR   # another results tree (a scratch copy)

Standard library only (Python 3.11: tomllib).
"""

import argparse
import csv
import difflib
import math
import re
import subprocess
import sys
import tomllib
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
CLAIMS = ROOT / "docs/findings/claims.toml"
PARAMETERS = ROOT / "docs/findings/parameters.toml"
COMMAND = "scripts/findings.py"

AGREES, WEAKER, INCONCLUSIVE, DISAGREES, NOT_TESTED = (
    "agrees", "agrees weaker", "inconclusive", "disagrees", "not tested")
VERDICTS = [AGREES, WEAKER, INCONCLUSIVE, DISAGREES, NOT_TESTED]
STRENGTH = {AGREES: 3, WEAKER: 2, INCONCLUSIVE: 1, DISAGREES: 0}
ALPHA = 0.05
MAGNITUDE_BAND = (2 / 3, 3 / 2)      # a stated magnitude within this factor
CLOSE_BAND = (0.8, 1.25)             # ratio claims: agrees within this factor
BOUND_SHARES = (0.10, 0.25)          # near-bound claims: share of the gene's range
COUNT_SHARE_GAP = 0.15               # count claims: agrees weaker beyond this gap

SUMMARY_MEASURES = {
    "best_fitness": "best fitness",
    "best_connections": "connections",
    "best_hidden_nodes": "hidden nodes",
    "best_mean_torso_height": "torso height (m)",
    "last_mean_fitness": "final population mean fitness",
}
COMPARISON_COLUMNS = {"best fitness": "best_fitness", "connections": "best_connections",
                      "hidden nodes": "best_hidden_nodes"}


class FindingsError(Exception):
    pass


# ---------------------------------------------------------------- statistics
# The rank-sum test is Sinew's own (master/src/stats/Stats.cpp, as R's wilcox.test):
# exact without ties below 50 a side, else the normal approximation with the
# tie correction and a continuity correction of 0.5.

def midranks(values):
    order = sorted(range(len(values)), key=lambda i: values[i])
    ranks = [0.0] * len(values)
    tie_term = 0.0
    i = 0
    while i < len(order):
        j = i
        while j < len(order) and values[order[j]] == values[order[i]]:
            j += 1
        t = j - i
        tie_term += t * t * t - t
        for k in range(i, j):
            ranks[order[k]] = 0.5 * (i + 1 + j)
        i = j
    return ranks, tie_term


def normal_cdf(z):
    return 0.5 * math.erfc(-z / math.sqrt(2.0))


def rank_sum_p(a, b):
    n1, n2 = len(a), len(b)
    if n1 == 0 or n2 == 0:
        return 1.0
    ranks, tie_term = midranks(list(a) + list(b))
    w = sum(ranks[:n1]) - n1 * (n1 + 1) / 2
    if tie_term == 0 and n1 < 50 and n2 < 50:
        # f[i][j][u]: arrangements of i values of a and j of b with statistic u
        f = [[None] * (n2 + 1) for _ in range(n1 + 1)]
        for i in range(n1 + 1):
            for j in range(n2 + 1):
                if i == 0 or j == 0:
                    f[i][j] = [1.0] + [0.0] * (i * j)
                    continue
                row = [0.0] * (i * j + 1)
                for u in range(i * j + 1):
                    c = f[i][j - 1][u] if u < len(f[i][j - 1]) else 0.0
                    if u >= j and u - j < len(f[i - 1][j]):
                        c += f[i - 1][j][u - j]
                    row[u] = c
                f[i][j] = row
        counts = f[n1][n2]
        s = round(w)
        tail = sum(counts[s:]) if w > n1 * n2 / 2 else sum(counts[:s + 1])
        return min(1.0, 2.0 * tail / sum(counts))
    var = n1 * n2 / 12 * ((n1 + n2 + 1) - tie_term / ((n1 + n2) * (n1 + n2 - 1)))
    if var <= 0:
        return 1.0
    diff = w - n1 * n2 / 2
    diff -= 0.5 if diff > 0 else -0.5 if diff < 0 else 0.0
    z = diff / math.sqrt(var)
    return min(1.0, 2.0 * min(normal_cdf(z), 1.0 - normal_cdf(z)))


def rank_sum_min_p(n1, n2):
    return min(1.0, 2.0 / math.comb(n1 + n2, n1))


def holm(ps):
    order = sorted(range(len(ps)), key=lambda i: ps[i])
    adjusted = [0.0] * len(ps)
    running = 0.0
    for k, i in enumerate(order):
        running = max(running, min(1.0, (len(ps) - k) * ps[i]))
        adjusted[i] = running
    return adjusted


def betainc(a, b, x):
    """Regularized incomplete beta I_x(a, b) (continued fraction, Lentz)."""
    if x <= 0:
        return 0.0
    if x >= 1:
        return 1.0
    if x > (a + 1) / (a + b + 2):
        return 1.0 - betainc(b, a, 1.0 - x)
    front = math.exp(math.lgamma(a + b) - math.lgamma(a) - math.lgamma(b)
                     + a * math.log(x) + b * math.log(1 - x)) / a
    tiny = 1e-300
    c, d = 1.0, 1.0 - (a + b) * x / (a + 1)
    d = 1.0 / (d if abs(d) > tiny else tiny)
    h = d
    for m in range(1, 500):
        for num in (m * (b - m) * x / ((a + 2 * m - 1) * (a + 2 * m)),
                    -(a + m) * (a + b + m) * x / ((a + 2 * m) * (a + 2 * m + 1))):
            d = 1.0 + num * d
            d = 1.0 / (d if abs(d) > tiny else tiny)
            c = 1.0 + num / c
            c = c if abs(c) > tiny else tiny
            h *= d * c
        if abs(d * c - 1.0) < 1e-14:
            break
    return front * h


def t_two_sided_p(t, df):
    return betainc(df / 2, 0.5, df / (df + t * t))


def welch_p(m1, s1, n1, m2, s2, n2):
    v1, v2 = s1 * s1 / n1, s2 * s2 / n2
    t = (m1 - m2) / math.sqrt(v1 + v2)
    df = (v1 + v2) ** 2 / (v1 * v1 / (n1 - 1) + v2 * v2 / (n2 - 1))
    return t_two_sided_p(t, df), t, df


def variance_ratio_p(s1, n1, s2, n2):
    """Two-sided F test of s1^2 / s2^2."""
    f = (s1 * s1) / (s2 * s2)
    d1, d2 = n1 - 1, n2 - 1
    upper = betainc(d2 / 2, d1 / 2, d2 / (d2 + d1 * f))  # P(F > f)
    return min(1.0, 2 * min(upper, 1 - upper)), f


def spearman(x, y):
    rx, _ = midranks(x)
    ry, _ = midranks(y)
    mx, my = sum(rx) / len(rx), sum(ry) / len(ry)
    sxy = sum((a - mx) * (b - my) for a, b in zip(rx, ry))
    sxx = sum((a - mx) ** 2 for a in rx)
    syy = sum((b - my) ** 2 for b in ry)
    rho = sxy / math.sqrt(sxx * syy)
    n = len(x)
    t = rho * math.sqrt((n - 2) / max(1e-300, 1 - rho * rho))
    return rho, t_two_sided_p(t, n - 2)


def fisher_p(k1, n1, k2, n2):
    """Two-sided Fisher exact test of k1/n1 against k2/n2."""
    total, successes = n1 + n2, k1 + k2

    def prob(k):
        return (math.comb(successes, k) * math.comb(total - successes, n1 - k)
                / math.comb(total, n1))
    observed = prob(k1)
    lo, hi = max(0, successes - n2), min(successes, n1)
    return min(1.0, sum(prob(k) for k in range(lo, hi + 1) if prob(k) <= observed * (1 + 1e-7)))


def mean(xs):
    return sum(xs) / len(xs)


def median(xs):
    s = sorted(xs)
    n = len(s)
    return s[n // 2] if n % 2 else 0.5 * (s[n // 2 - 1] + s[n // 2])


# ------------------------------------------------------------------ formatting

def num(x):
    """3 significant figures, thousands with commas."""
    if x is None:
        return "n/a"
    if x == 0:
        return "0"
    if abs(x) >= 1000:
        return f"{round(x):,}"
    if abs(x) >= 100:
        return f"{x:.0f}"
    digits = 2 - int(math.floor(math.log10(abs(x))))
    s = f"{x:.{digits}f}"
    return s.rstrip("0").rstrip(".") if "." in s else s


def pval(p):
    if p is None:
        return "n/a"
    if p < 1e-15:
        return "< 1e-15"
    if p < 0.001:
        return f"{p:.1e}"
    return num(p)


def pct(x):
    if x >= 0.1:
        return f"{100 * x:.0f}%"
    if x >= 0.01:
        return f"{100 * x:.1f}%"
    return f"{100 * x:.2f}%"


def cell(text):
    return str(text).replace("|", "\\|").replace("\n", " ")


# ------------------------------------------------------------------- outputs

def read_csv(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def md_tables(text):
    """Every markdown table in text: a list of (header, rows), rows as lists of cells."""
    tables, current = [], None
    for line in text.splitlines():
        line = line.strip()
        if line.startswith("|") and line.endswith("|"):
            cells = [c.strip() for c in line[1:-1].split("|")]
            if current is None:
                current = (cells, [])
                tables.append(current)
            elif all(re.fullmatch(r":?-+:?", c) for c in cells):
                continue
            else:
                current[1].append(cells)
        else:
            current = None
    return tables


class Study:
    """One study folder: summary.csv and comparison.md (and any analyses beside them)."""

    def __init__(self, name, path, population, dissertation, labels=None):
        self.name, self.path = name, path
        self.labels = labels or {}
        self.population = population
        self.dissertation = dissertation  # population, generations, replicates
        summary = path / "summary.csv"
        if not summary.exists():
            raise FindingsError(f"{summary}: missing")
        self.rows = read_csv(summary)
        self.treatments = {}
        for r in self.rows:
            self.treatments.setdefault(r["treatment"], []).append(r)
        for rows in self.treatments.values():
            rows.sort(key=lambda r: int(r["replicate"]))
        self.pairs, self.comparison = [], {}
        comparison = path / "comparison.md"
        if comparison.exists():
            for header, rows in md_tables(comparison.read_text()):
                if header and header[0] == "treatments":
                    for cells in rows:
                        a, b = cells[0].split(" vs ")
                        self.pairs.append((a, b))
                        self.comparison[(a, b)] = {
                            COMPARISON_COLUMNS[h]: float(c) for h, c in zip(header, cells)
                            if h in COMPARISON_COLUMNS and c != "n/a"}
                elif header and header[0] == "treatment":
                    self.comparison_summary = {cells[0]: dict(zip(header, cells)) for cells in rows}

    def label(self, t):
        """A treatment's name on the page (a sweep's suffix, -j12, dropped)."""
        return self.labels.get(re.sub(r"-j\d+$", "", t), t)

    def values(self, treatment, measure):
        if treatment not in self.treatments:
            raise FindingsError(f"{self.path}/summary.csv: no treatment {treatment!r}")
        return [float(r[measure]) for r in self.treatments[treatment]]

    def generations(self, treatment):
        return max(int(r["generations"]) for r in self.treatments[treatment])

    def replicates(self, treatment):
        return len(self.treatments[treatment])

    def budget(self, treatments):
        gens = max(self.generations(t) for t in treatments)
        reps = max(self.replicates(t) for t in treatments)
        d = self.dissertation
        share = (self.population * gens * reps) / (d["population"] * d["generations"] * d["replicates"])
        return gens, reps, share

    def budget_text(self, treatments):
        gens, reps, share = self.budget(treatments)
        return f"{self.population} x {gens} x {reps} ({pct(share)})"

    def holm_p(self, a, b, measure):
        """Holm-adjusted p of a pair over the study's pairs (comparison.md's family):
        read from comparison.md where it has the column, else computed the same way."""
        key = (a, b) if (a, b) in self.comparison else (b, a) if (b, a) in self.comparison else None
        if key is None:
            return None
        if measure in self.comparison[key]:
            return self.comparison[key][measure]
        family = self.family(key)
        raw = [rank_sum_p(self.values(x, measure), self.values(y, measure)) for x, y in family]
        return holm(raw)[family.index(key)]

    def family(self, key):
        # comparison.md adjusts over every pair it lists (a sweep's pairs share one family)
        return self.pairs

    def consistency_errors(self):
        """comparison.md's p-values and means recomputed from summary.csv."""
        errors = []
        for measure in COMPARISON_COLUMNS.values():
            pairs = [k for k in self.pairs if measure in self.comparison[k]]
            if not pairs:
                continue
            raw = [rank_sum_p(self.values(a, measure), self.values(b, measure)) for a, b in self.pairs]
            adjusted = holm(raw)
            for (a, b), p in zip(self.pairs, adjusted):
                if measure not in self.comparison[(a, b)]:
                    continue
                printed = self.comparison[(a, b)][measure]
                if not close_printed(p, printed):
                    errors.append(f"{self.path}/comparison.md: {a} vs {b} {measure} p is {printed}, "
                                  f"summary.csv gives {pval(p)}")
        for t, cells in getattr(self, "comparison_summary", {}).items():
            if t not in self.treatments or "best fitness mean" not in cells:
                continue
            m = mean(self.values(t, "best_fitness"))
            if not close_printed(m, float(cells["best fitness mean"])):
                errors.append(f"{self.path}/comparison.md: {t} best fitness mean is "
                              f"{cells['best fitness mean']}, summary.csv gives {m:.6g}")
            if "runs" in cells and int(cells["runs"]) != self.replicates(t):
                errors.append(f"{self.path}/comparison.md: {t} has {cells['runs']} runs, "
                              f"summary.csv {self.replicates(t)}")
        return errors


def close_printed(x, printed):
    """x rounds to printed (written with 3 or 4 significant figures)."""
    if printed == 0:
        return abs(x) < 1e-12
    return abs(x - printed) <= 0.0051 * abs(printed) + 1e-15


def parse_fins(path):
    """fins.md: the champions' table {row: {treatment: (mean, sd)}}, the runs per
    treatment, and the section 4.3 table {label: {dissertation, here, test}}."""
    champions, runs, section = {}, {}, {}
    for header, rows in md_tables(path.read_text()):
        if header[0].startswith("champions"):
            for cells in rows:
                label = cells[0]
                if label == "runs":
                    runs = {h: int(c) for h, c in zip(header[1:], cells[1:]) if c}
                    continue
                champions[label] = {}
                for h, c in zip(header[1:], cells[1:]):
                    m = re.fullmatch(r"([-\d.]+) \(([-\d.]+)\)", c)
                    if m:
                        champions[label][h] = (float(m.group(1)), float(m.group(2)))
        elif header[0].startswith("section"):
            for cells in rows:
                section[cells[0]] = dict(zip(["label", "dissertation", "here", "test"], cells))
    return champions, runs, section


def parse_tails(path):
    rows, ps = {}, {}
    text = path.read_text()
    for header, table in md_tables(text):
        for cells in table:
            rows[cells[0]] = dict(zip(header[1:], cells[1:]))
    m = re.search(r"top against rest: (.*)\.", text)
    if m:
        for part in m.group(1).split(", "):
            name, value = part.rsplit(" ", 1)
            ps[name] = float(value)
    return rows, ps


def first_p(text):
    m = re.search(r"p\s*([=<])\s*([0-9.eE+-]+)", text)
    if not m:
        raise FindingsError(f"no p-value in {text!r}")
    return float(m.group(2)), m.group(1) == "<"


def count_cell(text):
    m = re.fullmatch(r"(\d+)(?: \((\d+)%\))?", text.strip())
    if not m:
        raise FindingsError(f"not a count: {text!r}")
    return int(m.group(1))


# -------------------------------------------------------------------- verdicts

def direction_verdict(direction_ok, p, p_holm):
    """A claimed difference (A above B, or simply a difference)."""
    if p >= ALPHA:
        return INCONCLUSIVE
    if not direction_ok:
        return DISAGREES
    return AGREES if (p_holm if p_holm is not None else p) < ALPHA else WEAKER


def same_verdict(p, p_holm, replicates, dissertation_replicates):
    """A claimed absence of difference."""
    if p >= ALPHA:
        return AGREES if replicates >= dissertation_replicates else WEAKER
    if (p_holm if p_holm is not None else p) >= ALPHA:
        return INCONCLUSIVE
    return DISAGREES


def demote(verdict):
    return WEAKER if verdict == AGREES else verdict


def in_band(ratio, band):
    return band[0] <= ratio <= band[1]


class Row:
    def __init__(self, claim, chapter):
        self.id = claim["id"]
        self.chapter = chapter
        self.where = claim.get("where", "")
        self.claim = claim.get("claim", "")
        self.dissertation = claim.get("dissertation", "")
        self.note = claim.get("note", "")
        self.role = claim.get("role", "primary")  # primary, secondary, variant
        self.sinew = ""
        self.budget = ""
        self.test = ""
        self.verdict = NOT_TESTED
        self.sources = []
        self.study = claim.get("study", "")


class Findings:
    def __init__(self, results, claims):
        self.results = results
        self.claims = claims
        self.studies = {}
        for name, s in claims["studies"].items():
            self.studies[name] = Study(name, results / name, s["population"], s["dissertation"],
                                       s.get("labels"))
        self.quote_errors = []

    # -- one claim
    def evaluate(self, claim, chapter):
        row = Row(claim, chapter)
        kind = claim["kind"]
        source = claim.get("source", "summary")
        study = self.studies.get(claim.get("study", ""))
        if kind == "not_tested":
            row.sinew = claim.get("reason", "")
            row.verdict = NOT_TESTED
            return row
        if study is not None and source != "page":
            row.sources.append(f"docs/results/{study.name}/" + {
                "summary": "summary.csv", "fins": "fins.md", "tails": "tails.md",
                "tails_csv": "tails.csv"}[source])
        handler = getattr(self, f"_{source}")
        handler(row, claim, study)
        return row

    def _summary(self, row, claim, study):
        kind, measure = claim["kind"], claim.get("measure", "best_fitness")
        unit = claim.get("unit", "")
        if kind == "at_least":
            t = claim["a"]
            xs = study.values(t, measure)
            row.budget = study.budget_text([t])
            self.at_least(row, xs, claim["threshold"], f"{study.label(t)} {SUMMARY_MEASURES[measure]}")
            return
        a = claim["a"]
        bs = claim["b"] if isinstance(claim["b"], list) else [claim["b"]]
        row.budget = study.budget_text([a] + bs)
        parts, tests, verdicts = [], [], []
        xa = study.values(a, measure)
        for b in bs:
            xb = study.values(b, measure)
            p = rank_sum_p(xa, xb)
            ph = study.holm_p(a, b, measure)
            ma, mb = mean(xa), mean(xb)
            if len(bs) == 1:
                parts.append(f"{study.label(a)} {num(ma)}{unit} against {study.label(b)} {num(mb)}{unit}")
            else:
                parts.append(f"against {study.label(b)} {num(mb)}{unit}")
            complete = min(xa) > max(xb) or max(xa) < min(xb)
            tests.append(("" if len(bs) == 1 else f"{study.label(b)}: ")
                         + f"p = {pval(p)}" + (f", Holm {pval(ph)}" if ph is not None else "")
                         + (" (every run apart)" if complete else ""))
            if kind == "greater":
                v = direction_verdict(ma > mb, p, ph)
                if "dissertation_ratio" in claim and not in_band(
                        (ma / mb) / claim["dissertation_ratio"], MAGNITUDE_BAND):
                    v = demote(v)
            elif kind == "differ":
                v = direction_verdict(True, p, ph)
            elif kind == "same":
                v = same_verdict(p, ph, min(len(xa), len(xb)), study.dissertation["replicates"])
            else:
                raise FindingsError(f"{row.id}: kind {kind} needs another source")
            verdicts.append(v)
        head = f"{study.label(a)} {num(mean(xa))}{unit} " if len(bs) > 1 else ""
        row.sinew = f"{SUMMARY_MEASURES[measure]}, mean: " + head + "; ".join(parts)
        row.test = "rank-sum " + "; ".join(tests)
        row.verdict = min(verdicts, key=lambda v: STRENGTH[v])

    def at_least(self, row, xs, threshold, what):
        k = sum(1 for x in xs if x >= threshold)
        m = mean(xs)
        row.sinew = f"{what}: " + ", ".join(num(x) for x in xs) + f" (mean {num(m)})"
        row.test = f"{k} of {len(xs)} at least {num(threshold)}"
        if k == len(xs):
            row.verdict = AGREES
        elif m >= threshold:
            row.verdict = WEAKER
        elif k > 0:
            row.verdict = INCONCLUSIVE
        else:
            row.verdict = DISAGREES

    def _fins(self, row, claim, study):
        champions, runs, section = parse_fins(study.path / "fins.md")
        kind = claim["kind"]
        row.budget = study.budget_text(list(study.treatments))
        if "row" in claim:  # the section 4.3 table: its own figures and test
            r = section.get(claim["row"])
            if r is None:
                raise FindingsError(f"{row.id}: fins.md has no row {claim['row']!r}")
            row.sinew = r["here"]
            p, below = first_p(r["test"])
            row.test = r["test"] + " (`sinew fins`)"
            if kind == "regression":
                m = re.search(r"f = ([-\d.]+) ([-+]) ([\d.]+) A ([-+]) ([\d.]+) A\^2, R\^2 = ([\d.]+)", r["here"])
                c1 = float(m.group(3)) * (-1 if m.group(2) == "-" else 1)
                c2 = float(m.group(5)) * (-1 if m.group(4) == "-" else 1)
                r2 = float(m.group(6))
                area = mean([champions["fin area (cm^2)"][t][0] for t in claim["area_from"]])
                slope = c1 + 2 * c2 * area
                row.test += f"; slope at the mean area {num(area)} cm^2: {slope:+.3f} Hz per cm^2"
                v = direction_verdict(slope < 0, p, None)
                if not in_band(r2 / claim["dissertation_r2"], MAGNITUDE_BAND):
                    v = demote(v)
                row.verdict = v
                return
            m = re.search(r"([-\d.]+) against ([-\d.]+)", r["here"])
            first, second = float(m.group(1)), float(m.group(2))
            if kind == "less":
                v = direction_verdict(first < second, p, None)
            elif kind == "greater":
                v = direction_verdict(first > second, p, None)
            elif kind == "differ":
                v = direction_verdict(True, p, None)
            else:
                raise FindingsError(f"{row.id}: kind {kind} with a fins.md section row")
            if "dissertation_ratio" in claim and v in (AGREES, WEAKER):
                ratio = first / second
                row.test += f"; ratio {num(ratio)} against the dissertation's {num(claim['dissertation_ratio'])}"
                if not in_band(ratio / claim["dissertation_ratio"], MAGNITUDE_BAND):
                    v = demote(v)
            row.verdict = v
            return
        # the champions' table: mean (sd) per treatment, n = the runs row
        measure = champions[claim["measure"]]
        if kind == "near_bound":
            t = claim["a"]
            m, sd = measure[t]
            lo, hi = claim["range"]
            bound = hi if claim["bound"] == "max" else lo
            share = abs(m - bound) / (hi - lo)
            row.sinew = f"{claim['measure']}, {study.label(t)}: {num(m)} (sd {num(sd)}), range {num(lo)} to {num(hi)}"
            row.test = f"mean {pct(share)} of the range from the {claim['bound']}imum"
            row.verdict = AGREES if share <= BOUND_SHARES[0] else WEAKER if share <= BOUND_SHARES[1] else DISAGREES
            return
        a, b = claim["a"], claim["b"]
        if kind == "ratio":
            bs = b if isinstance(b, list) else [b]
            ma = measure[a][0]
            mb = mean([measure[x][0] for x in bs])
            row.sinew = (f"{claim['measure']}, mean: {study.label(a)} {num(ma)} against "
                         + " and ".join(f"{study.label(x)} {num(measure[x][0])}" for x in bs)
                         + (f" (their mean {num(mb)})" if len(bs) > 1 else ""))
            self.ratio(row, ma / mb, claim["dissertation_ratio"])
            return
        measure_b = champions[claim.get("measure_b", claim["measure"])]
        (ma, sa), (mb, sb) = measure[a], measure_b[b]
        na, nb = runs[a], runs[b]
        name_b = claim.get("measure_b", claim["measure"])
        row.sinew = (f"{claim['measure']}: {study.label(a)} {num(ma)} (sd {num(sa)}) against "
                     + (f"{name_b}: " if name_b != claim["measure"] else "")
                     + f"{study.label(b)} {num(mb)} (sd {num(sb)})")
        if kind == "more_variable":
            p, f = variance_ratio_p(sa, na, sb, nb)
            row.test = f"F test of the variances, F({na - 1}, {nb - 1}) = {num(f)}, p = {pval(p)} (from fins.md's sd)"
            row.verdict = direction_verdict(sa > sb, p, None)
            return
        p, t, df = welch_p(ma, sa, na, mb, sb, nb)
        row.test = f"Welch t({num(df)}) = {num(t)}, p = {pval(p)} (from fins.md's mean and sd)"
        if kind == "same":
            row.verdict = same_verdict(p, None, min(na, nb), study.dissertation["replicates"])
        elif kind == "greater":
            row.verdict = direction_verdict(ma > mb, p, None)
        else:
            raise FindingsError(f"{row.id}: kind {kind} with fins.md's champions")

    def ratio(self, row, ratio, expected):
        factor = ratio / expected
        row.test = f"ratio {num(ratio)} against {num(expected)}: x{num(factor)}"
        row.verdict = (AGREES if in_band(factor, CLOSE_BAND) else
                       WEAKER if in_band(factor, MAGNITUDE_BAND) else DISAGREES)

    def _tails(self, row, claim, study):
        rows, ps = parse_tails(study.path / "tails.md")
        kind = claim["kind"]
        row.budget = study.budget_text([claim.get("treatment", "evolved-tail")])
        n_top, n_rest = count_cell(rows["individuals"]["top"]), count_cell(rows["individuals"]["rest"])
        if kind == "most":
            k = sum(count_cell(rows[label]["top"]) for label in claim["rows"])
            share = k / n_top
            row.sinew = f"top 10%: {k} of {n_top} ({pct(share)})"
            row.test = f"share {pct(share)} against at least {pct(claim['min_share'])}"
            row.verdict = AGREES if share >= claim["min_share"] else DISAGREES
            return
        if kind == "some":
            k = count_cell(rows[claim["row"]]["top"])
            row.sinew = f"top 10%: {k} of {n_top}"
            row.test = "at least one"
            row.verdict = AGREES if k > 0 else DISAGREES
            return
        if kind == "less":
            top, rest = rows[claim["row"]]["top"], rows[claim["row"]]["rest"]
            p = ps[claim["p"]]
            row.sinew = f"{claim['row']}: top 10% {top} against the rest {rest}"
            row.test = f"rank-sum p = {pval(p)} (`sinew tails`)"
            row.verdict = direction_verdict(float(top) < float(rest), p, None)
            return
        raise FindingsError(f"{row.id}: kind {kind} with tails.md")

    def _tails_csv(self, row, claim, study):
        data = read_csv(study.path / "tails.csv")
        row.budget = study.budget_text([claim.get("treatment", "evolved-tail")])
        kind = claim["kind"]
        if kind == "no_correlation":
            x = [float(r[claim["x"]]) for r in data]
            y = [float(r[claim["y"]]) for r in data]
            rho, p = spearman(x, y)
            row.sinew = f"Spearman's rho {num(rho)} over the {len(x)} final individuals"
            row.test = f"p = {pval(p)} (t approximation, computed from tails.csv)"
            row.verdict = AGREES if p >= ALPHA else DISAGREES
            return
        if kind == "ratio":
            best = {}
            for r in data:
                if r["run"] not in best or float(r["fitness"]) > float(best[r["run"]]["fitness"]):
                    best[r["run"]] = r
            values = [float(best[k][claim["measure"]]) for k in sorted(best)]
            value = median(values) / claim["reference"]
            row.sinew = (f"each run's best: " + ", ".join(num(v) for v in values)
                         + f" body lengths; median over {num(claim['reference'])}: {num(value)}")
            self.ratio(row, value, claim["dissertation_ratio"])
            return
        raise FindingsError(f"{row.id}: kind {kind} with tails.csv")

    def _page(self, row, claim, study):
        page = ROOT / claim["page"] if "page" in claim else None
        row.sources.append(claim["page"] + " (prose)")
        text = " ".join(page.read_text().split())
        for q in claim["quote"]:
            if " ".join(q.split()) not in text:
                self.quote_errors.append(f"{row.id}: {claim['page']} no longer says {q!r}")
        row.budget = claim.get("budget", study.budget_text(claim.get("treatments", list(study.treatments)))
                               if study else "")
        row.sinew = claim["figure"]
        kind = claim["kind"]
        if kind == "at_least":
            self.at_least(row, claim["values"], claim["threshold"], claim["figure"])
            row.sinew = claim["figure"]
            return
        if kind == "ratio":
            self.ratio(row, claim["value"], claim["dissertation_ratio"])
            return
        if kind == "most":
            k, n = claim["k"], claim["n"]
            row.test = f"{k} of {n} ({pct(k / n)}) against at least {pct(claim['min_share'])}"
            row.verdict = AGREES if k / n >= claim["min_share"] else DISAGREES
            return
        if kind == "count":
            k, n = claim["k"], claim["n"]
            kd, nd = claim["dissertation_k"], claim["dissertation_n"]
            p = fisher_p(k, n, kd, nd)
            gap = abs(k / n - kd / nd)
            row.test = f"{k} of {n} against {kd} of {nd}: Fisher's exact p = {pval(p)}"
            row.verdict = DISAGREES if p < ALPHA else WEAKER if gap > COUNT_SHARE_GAP else AGREES
            return
        if kind in ("greater", "same"):
            p, ph = claim["p"], claim.get("p_holm")
            row.test = f"rank-sum p = {pval(p)}" + (f", Holm {pval(ph)}" if ph is not None else "") + " (as the page gives it)"
            if kind == "greater":
                row.verdict = direction_verdict(claim["direction_ok"], p, ph)
            else:
                row.verdict = same_verdict(p, ph, claim["replicates"], study.dissertation["replicates"])
            return
        raise FindingsError(f"{row.id}: kind {kind} from a page")

    # -- the worm's table 8.2, cell by cell
    def table82(self, spec):
        rows = []
        study = self.studies[spec["study"]]
        for group in spec["group"]:
            for c in group["cells"]:
                j = c["joints"]
                s, t = group["pair"]
                expect = c["expect"]
                claim = {"id": f"8.{group['code']}.{j}", "where": f"table 8.2, {group['figure']}",
                         "study": spec["study"], "measure": group["measure"], "role": "primary",
                         "note": c.get("note", "")}
                pair_text = f"{study.label(s)} and {study.label(t)}"
                if expect == "same":
                    claim.update(kind="same", a=f"{s}-j{j}", b=f"{t}-j{j}",
                                 claim=f"{j} joints, {group['what']}: {pair_text} alike")
                elif expect == "differ":
                    claim.update(kind="differ", a=f"{s}-j{j}", b=f"{t}-j{j}",
                                 claim=f"{j} joints, {group['what']}: {pair_text} differ")
                else:
                    hi, lo = expect.split(">")
                    claim.update(kind="greater", a=f"{hi}-j{j}", b=f"{lo}-j{j}",
                                 claim=f"{j} joints, {group['what']}: {study.label(hi)} above {study.label(lo)}")
                claim["dissertation"] = f"p = {c['p']}" + (f"; {c['why']}" if "why" in c else "")
                rows.append(self.evaluate(claim, 8))
        return rows

    def all_rows(self):
        chapters = {}
        for chapter in self.claims["chapter"]:
            n = chapter["number"]
            rows = [self.evaluate(c, n) for c in chapter.get("claim", [])]
            if n == 8 and "table82" in self.claims:
                rows += self.table82(self.claims["table82"])
            chapters[n] = (chapter, rows)
        return chapters


# ------------------------------------------------------------- budget follow-ups

def expect_text(expect, label):
    if expect in ("same", "differ"):
        return "alike" if expect == "same" else "differ"
    hi, lo = expect.split(">")
    return f"{label(hi)} above {label(lo)}"


def budget_sections(findings, results):
    out = []
    for b in findings.claims.get("budget", []):
        folder = results / b["folder"]
        levels = sorted((p for p in folder.glob("g*") if re.fullmatch(r"g\d+", p.name)
                         and (p / "summary.csv").exists()),
                        key=lambda p: int(p.name[1:])) if folder.exists() else []
        out.append(f"### {b['title']} (finding {b['finding']})")
        out.append("")
        if not levels:
            out.append(f"No budget follow-up is committed yet: `scripts/budget-studies.sh {b['script_name']}` "
                       f"writes them to `docs/results/{b['folder']}`, a folder per budget, and this section then "
                       f"gives each one's figures.")
            out.append("")
            continue
        for group in b["group"]:
            studies = [Study(f"{b['folder']}/{p.name}", p, b["population"], b["dissertation"],
                             b.get("labels")) for p in levels]
            label = studies[0].label
            header = ["generations", "evaluations (share)"] + \
                [f"{label(t)} mean best" for t in group["treatments"]]
            for (x, y), expect in zip(group["pairs"], group["expect"]):
                header += [f"gap {label(x)} - {label(y)}", "p (Holm)", f"verdict ({expect_text(expect, label)})"]
            if group.get("label"):
                out.append(f"**{group['label']}**")
                out.append("")
            out.append("| " + " | ".join(header) + " |")
            out.append("| " + " | ".join("---" for _ in header) + " |")
            for s in studies:
                gens, reps, share = s.budget(group["treatments"])
                cells = [f"{gens:,}", f"{s.population} x {gens:,} x {reps} ({pct(share)})"]
                cells += [num(mean(s.values(t, "best_fitness"))) for t in group["treatments"]]
                for (x, y), expect in zip(group["pairs"], group["expect"]):
                    xa, xb = s.values(x, "best_fitness"), s.values(y, "best_fitness")
                    p, ph = rank_sum_p(xa, xb), s.holm_p(x, y, "best_fitness")
                    if expect == "same":
                        v = same_verdict(p, ph, min(len(xa), len(xb)), s.dissertation["replicates"])
                    elif expect == "differ":
                        v = direction_verdict(True, p, ph)
                    else:
                        hi, lo = expect.split(">")
                        v = direction_verdict(mean(s.values(hi, "best_fitness")) >
                                              mean(s.values(lo, "best_fitness")), p, ph)
                    cells += [f"{mean(xa) - mean(xb):+.3f}", f"{pval(p)} ({pval(ph)})", v]
                out.append("| " + " | ".join(cells) + " |")
            out.append("")
        if (folder / "report.html").exists():
            out.append(f"The gap and p of every pair against generations, charted: "
                       f"`docs/results/{b['folder']}/report.html` (`sinew report docs/results/{b['folder']}`).")
            out.append("")
    return out


# -------------------------------------------------------------------- the page

def verdict_counts(rows):
    counts = {v: 0 for v in VERDICTS}
    for r in rows:
        counts[r.verdict] += 1
    return counts


def used_by(chapters, study):
    ids = [r.id for _, rows in chapters.values() for r in rows if r.study == study]
    if not ids:
        return "none"
    if len(ids) > 6:
        return f"{ids[0]} to {ids[-1]} ({len(ids)} rows)"
    return ", ".join(ids)


def render_findings(findings):
    c = findings.claims
    chapters = findings.all_rows()
    lines = [
        "# Findings: does Sinew reproduce the dissertation?",
        "",
        "<!-- Written by scripts/findings.py from docs/findings/claims.toml and docs/results/; "
        "do not edit by hand. -->",
        "",
        c["intro"].strip(),
        "",
        "Regenerate this page (and `docs/parameters.md`) after any study's outputs change:",
        "",
        "```sh",
        COMMAND,
        "```",
        "",
        "`scripts/findings.py --check` (the ctest test `FindingsPageMatchesStudies`) fails when a "
        "committed output and this page disagree, or when a study's `comparison.md` does not "
        "follow from its `summary.csv`.",
        "",
        "## What the verdicts mean",
        "",
        c["rules"].strip(),
        "",
        "## Verdicts per chapter",
        "",
        "Primary rows only; secondary rows (another reading of a primary claim) and variants "
        "(a Sinew setup the dissertation did not run) are listed apart. Chapter 8's rows are "
        "table 8.2's cells at the four joint counts the study ran.",
        "",
        "| chapter | " + " | ".join(VERDICTS) + " | secondary and variant rows |",
        "| --- | " + " | ".join("---" for _ in VERDICTS) + " | --- |",
    ]
    totals = {v: 0 for v in VERDICTS}
    for n, (chapter, rows) in chapters.items():
        primary = [r for r in rows if r.role == "primary"]
        others = [r for r in rows if r.role != "primary"]
        counts = verdict_counts(primary)
        for v in VERDICTS:
            totals[v] += counts[v]
        extra = ", ".join(f"{r.id} {r.verdict}" for r in others) or "none"
        lines.append(f"| {n}: {chapter['title']} | " + " | ".join(str(counts[v]) for v in VERDICTS)
                     + f" | {extra} |")
    lines.append("| all | " + " | ".join(str(totals[v]) for v in VERDICTS) + " | |")
    lines += ["", "## The studies", "",
              "Each row's budget is population x generations x replicates of the treatments it "
              "compares, and in brackets its share of the dissertation's evaluations for the "
              "same treatments (generations and replicates are read from `summary.csv`).", "",
              "| study | chapter | page | treatments | population x generations x replicates | "
              "evaluations | share of the dissertation's | the dissertation's | rows |",
              "| --- | --- | --- | --- | --- | --- | --- | --- | --- |"]
    for name, s in findings.studies.items():
        meta = c["studies"][name]
        ts = list(s.treatments)
        gens, reps, share = s.budget(ts)
        d = s.dissertation
        evals = s.population * sum(s.generations(t) * s.replicates(t) for t in ts)
        lines.append(f"| `docs/results/{name}/` | {meta['chapter']} | `{meta['page']}` | "
                     f"{', '.join(ts)} | {s.population} x {gens:,} x {reps} | {evals:,} | {pct(share)} | "
                     f"{d['population']} x {d['generations']:,} x {d['replicates']} | "
                     f"{used_by(chapters, name)} |")
    lines.append("")
    if c.get("studies_note"):
        lines += [c["studies_note"].strip(), ""]
    prose = []
    for n, (chapter, rows) in chapters.items():
        lines += [f"## Chapter {n}: {chapter['title']}", ""]
        if chapter.get("intro"):
            lines += [chapter["intro"].strip(), ""]
        lines += ["| id | where | claim | the dissertation | Sinew | budget | test | verdict |",
                  "| --- | --- | --- | --- | --- | --- | --- | --- |"]
        for r in rows:
            ident = r.id + ("" if r.role == "primary" else f" ({r.role})")
            lines.append("| " + " | ".join(cell(x) for x in [
                ident, r.where, r.claim, r.dissertation, r.sinew, r.budget, r.test,
                f"**{r.verdict}**"]) + " |")
            if any("(prose)" in s for s in r.sources):
                prose.append(r)
        lines.append("")
        notes = [r for r in rows if r.note]
        if notes:
            lines += ["Notes:", ""]
            for r in notes:
                lines.append(f"- **{r.id}**: {r.note.strip()}")
            lines.append("")
        sources = sorted({s for r in rows for s in r.sources if "(prose)" not in s})
        if sources:
            lines += ["Sources: " + ", ".join(f"`{s}`" for s in sources) + ".", ""]
    lines += ["## Budget follow-ups", "", c["budget_intro"].strip(), ""]
    lines += budget_sections(findings, findings.results)
    lines += ["## Figures that only a study page gives", "",
              "These rows take their figure from a study page's prose, not from an output file; "
              "`--check` makes sure the page still says it.", "",
              "| id | page | figure |", "| --- | --- | --- |"]
    for r in prose:
        page = next(s for s in r.sources if "(prose)" in s).replace(" (prose)", "")
        lines.append(f"| {r.id} | `{page}` | {cell(r.sinew)} |")
    lines.append("")
    return "\n".join(lines), chapters


# ------------------------------------------------------------ parameter audit

def render_parameters(params):
    lines = [
        "# Parameter audit: the dissertation's settings against Sinew's",
        "",
        "<!-- Written by scripts/findings.py from docs/findings/parameters.toml; "
        "do not edit by hand. -->",
        "",
        params["intro"].strip(),
        "",
    ]
    for chapter in params["chapter"]:
        lines += [f"## Chapter {chapter['number']}: {chapter['title']}", ""]
        if chapter.get("intro"):
            lines += [chapter["intro"].strip(), ""]
        lines += ["| parameter | the dissertation | Sinew | where Sinew sets it | reduced study | "
                  "same? | note, or why it differs |",
                  "| --- | --- | --- | --- | --- | --- | --- |"]
        for p in chapter["param"]:
            where = p.get("where", "")
            if p.get("config"):
                key = p.get("key", "")
                where = f"`{p['config']}`" + (f", `{key}`" if key else "") + \
                    (" (default)" if p.get("default") else "") + (f"; {where}" if where else "")
            same = {"yes": "yes", "no": "**no**", "unstated": "not stated"}[p["same"]]
            lines.append("| " + " | ".join(cell(x) for x in [
                p["name"], p["dissertation"], p["sinew"], where, p.get("study", ""), same,
                p.get("why", "")]) + " |")
        lines.append("")
    return "\n".join(lines)


def parse_resolved(text):
    """`sinew config` output (block YAML, 2-space indents) as {dotted.key: value}."""
    values, stack = {}, []
    for line in text.splitlines():
        if not line.strip() or line.lstrip().startswith("#"):
            continue
        indent = (len(line) - len(line.lstrip())) // 2
        key, _, value = line.strip().partition(":")
        stack = stack[:indent] + [key]
        if value.strip():
            values[".".join(stack)] = value.strip().strip('"')
    return values


def same_value(a, b):
    try:
        return math.isclose(float(a), float(b), rel_tol=1e-9)
    except ValueError:
        return a == b


def check_parameters(params, sinew):
    errors, cache = [], {}
    for chapter in params["chapter"]:
        for p in chapter["param"]:
            if sinew and p.get("config") and p.get("key") and "value" in p:
                cfg = p["config"]
                if cfg not in cache:
                    out = subprocess.run([sinew, "config", str(ROOT / cfg)], capture_output=True,
                                         text=True)
                    if out.returncode != 0:
                        errors.append(f"sinew config {cfg}: {out.stderr.strip()}")
                        cache[cfg] = {}
                        continue
                    cache[cfg] = parse_resolved(out.stdout)
                got = cache[cfg].get(p["key"])
                if got is None or not same_value(got, p["value"]):
                    errors.append(f"parameters.toml: {cfg} {p['key']} is {got}, the audit says {p['value']}")
            for path, needle in p.get("study_check", []):
                text = (ROOT / path).read_text()
                if needle not in text:
                    errors.append(f"parameters.toml: {path} no longer contains {needle!r} ({p['name']})")
    return errors


# ------------------------------------------------------------------------ main

def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--check", action="store_true", help="compare with the committed pages; write nothing")
    ap.add_argument("--results", type=Path, default=ROOT / "docs/results", help="the studies' folders")
    ap.add_argument("--out", type=Path, default=ROOT / "docs", help="where findings.md and parameters.md go")
    ap.add_argument("--sinew", help="a built sinew: check the audit's values with `sinew config`")
    args = ap.parse_args()
    try:
        with open(CLAIMS, "rb") as f:
            claims = tomllib.load(f)
        with open(PARAMETERS, "rb") as f:
            params = tomllib.load(f)
        findings = Findings(args.results, claims)
        page, _ = render_findings(findings)
        audit = render_parameters(params)
        errors = list(findings.quote_errors)
        for s in findings.studies.values():
            errors += s.consistency_errors()
        for b in claims.get("budget", []):
            for p in sorted((args.results / b["folder"]).glob("g*")):
                if (p / "summary.csv").exists():
                    errors += Study(p.name, p, b["population"], b["dissertation"]).consistency_errors()
    except (FindingsError, OSError, KeyError, tomllib.TOMLDecodeError) as e:
        print(f"findings: {e}", file=sys.stderr)
        return 1
    outputs = {args.out / "findings.md": page + "\n", args.out / "parameters.md": audit + "\n"}
    if args.check:
        errors += check_parameters(params, args.sinew)
        for path, text in outputs.items():
            old = path.read_text() if path.exists() else ""
            if old != text:
                diff = list(difflib.unified_diff(old.splitlines(), text.splitlines(),
                                                 str(path), "regenerated", lineterm="", n=0))
                errors.append(f"{path} is not what {COMMAND} writes from the outputs "
                              f"(run it and commit); the difference:\n" + "\n".join(diff[:60]))
        for e in errors:
            print(f"findings: {e}", file=sys.stderr)
        if errors:
            print(f"findings: {len(errors)} problem(s)", file=sys.stderr)
            return 1
        print("findings: docs/findings.md and docs/parameters.md match the studies' outputs")
        return 0
    for e in errors:
        print(f"findings: warning: {e}", file=sys.stderr)
    for path, text in outputs.items():
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(text)
        print(f"findings: wrote {path}")
    return 1 if errors else 0


if __name__ == "__main__":
    sys.exit(main())
