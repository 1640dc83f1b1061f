"""The installer's app: the paper's configuration GUI as a web page (Voilà).

The logic is plain Python, one concept per module, testable without a browser:
``session`` (the board), ``calibration`` (stopwatch trials or a log → modes), ``stabilise``
(modes → shaper → upload), ``camera`` (source, centre, home, region, live tracking),
``behaviour`` (idle, deadband, limits), ``monitor`` (what happened lately), ``settings`` (the
TOML files). ``flyingbelt.app.ui`` lays the widgets out; ``notebooks/08_installer.ipynb`` shows
them, and ``flyingbelt app`` serves that notebook.
"""

from flyingbelt.app.fields import FieldError

__all__ = ["FieldError"]
