"""The names of a run's and a study's files, as master/run/RunFiles.hpp and
master/study/StudyFiles.hpp name them (README.md, "What a run writes";
docs/experiments.md): the one place the Python package spells them."""

# A run directory.
CONFIG = "config.yaml"
GENERATIONS = "generations.csv"
SPECIES = "species.csv"
TIMINGS = "timings.csv"
INDIVIDUALS = "individuals.csv"
FAILURES = "failures.csv"
CHAMPIONS = "champions"
BEST = "best.json"
CHECKPOINT = "checkpoint.pb"


def champion(generation):
    """champions/gen_NNNNN.json, relative to the run directory."""
    return f"{CHAMPIONS}/gen_{generation:05d}.json"


# A study directory; each run is DIR/TREATMENT/seed_N/.
PLAN = "plan.yaml"
SUMMARY = "summary.csv"
CURVES = "curves.csv"
COMPARISON = "comparison.md"
POOL = "pool.csv"


def study_run(treatment, seed):
    """A study's run directory, relative to the study directory."""
    return f"{treatment}/seed_{seed}"
