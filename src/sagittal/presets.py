"""Built-in bodies (re-exported from :mod:`sagittal.params.presets`): ``sg.presets.winter_subject()``."""

from sagittal.params.presets import DEFAULT_FRICTION, adult, winter_subject

__all__ = ["DEFAULT_FRICTION", "adult", "winter_subject"]
