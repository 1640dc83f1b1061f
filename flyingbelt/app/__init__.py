"""The installer's app: the paper's configuration GUI as a web page (Voilà).

The logic is plain Python, one concept per module, testable without a browser:
``session`` (the board), ``calibration`` (stopwatch trials or a log → modes), ``stabilise``
(modes → shaper), ``coefficients`` (the uploaded and the previous file), ``sources`` (frames),
``camera`` (centre, home, region, range, live tracking), ``behaviour`` (idle, deadband,
limits), ``monitor`` (what happened lately), ``settings`` (the TOML files), ``installation``
(all of it together), ``live`` (background loops), ``server`` (Voilà), ``browser`` (headless
Chromium for the tests). ``flyingbelt.app.ui`` lays the widgets out;
``notebooks/08_installer.ipynb`` shows them, and ``flyingbelt app`` serves that notebook.
"""

from flyingbelt.app.fields import FieldError

__all__ = ["FieldError"]
