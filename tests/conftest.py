import os

os.environ.setdefault("MPLBACKEND", "Agg")
# reports drawn in this process only (the plot worker has its own tests)
os.environ.setdefault("PACKFATIGUE_PLOT_WORKERS", "0")

from hypothesis import HealthCheck, settings  # noqa: E402

# "ci" draws the same examples on every run (a CI run can then only fail
# for a change, never for the luck of the draw); "thorough" explores anew
settings.register_profile(
    "ci", deadline=None, max_examples=150, derandomize=True,
    suppress_health_check=[HealthCheck.too_slow],
)
settings.register_profile(
    "thorough", deadline=None, max_examples=2000, suppress_health_check=[HealthCheck.too_slow]
)
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "ci"))
