"""The installer app's widgets (ipywidgets): one tab per step, in the paper's order, and a Stop
button above them on every tab. ``InstallerApp().show()`` is all the notebook does."""

from flyingbelt.app.ui.app import InstallerApp

__all__ = ["InstallerApp"]
