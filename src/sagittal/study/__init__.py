"""Studies over many walks: ``sagittal sweep``.

A study (:mod:`~sagittal.study.study_config`) is a set of walks over any of
:class:`~sagittal.sim.walk_setup.WalkConfig`'s settings — a grid, or seeded random samples —
each point one :func:`~sagittal.sim.walk_setup.run_walk`. :mod:`~sagittal.study.sweep` runs them
on Dask into a study folder, resumably, one row per walk in Parquet
(:mod:`~sagittal.study.results`); :mod:`~sagittal.study.maps` draws the robustness maps and
:mod:`~sagittal.study.report` the page. The settings module needs neither Dask nor pyarrow (the
``study`` extra: ``pip install 'sagittal[study]'``); the others do.

A study folder::

    <folder>/
      .sagittal-study        the marker: a study folder, resumed by a re-run, never replaced
      study.toml             the study's settings as given (the last run's)
      results/part-*.parquet the table: one row per walk, appended as walks finish
      survival_map.png       survive / fall over two axes (per controller side by side)
      rms_map.png            the tracking error over two axes
      report.html            the page: settings, counts by status, the maps (embedded)
"""

from __future__ import annotations

__all__ = ["EXAMPLES", "example_text"]

#: The built-in example studies (``sagittal sweep --example NAME``).
EXAMPLES = ("push", "mismatch", "random_push")


def example_text(name: str) -> str:
    """The TOML text of built-in example study ``name`` (one of :data:`EXAMPLES`)."""
    from importlib.resources import files

    if name not in EXAMPLES:
        raise ValueError(f"no example study {name!r}; the examples are {', '.join(EXAMPLES)}")
    return (files("sagittal.study") / "examples" / f"{name}.toml").read_text(encoding="utf-8")
