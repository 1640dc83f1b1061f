"""What every tab uses: a message next to a field, and callbacks that never show a traceback."""

from __future__ import annotations

import functools
import html
import logging

import ipywidgets as w

from flyingbelt.app.fields import FieldError
from flyingbelt.app.session import BoardError

log = logging.getLogger("flyingbelt.app")
COLORS = {"ok": "#1a7f37", "error": "#c62828", "info": "#555"}
EXPECTED = (FieldError, BoardError, ValueError, OSError, RuntimeError)


class Message(w.HTML):
    """A one-line message: ``ok`` (green), ``error`` (red), ``info`` (grey)."""

    def show(self, text: str, kind: str = "info") -> None:
        self.value = (f'<span class="fb-msg-{kind}" style="color:{COLORS[kind]}">'
                      f"{html.escape(text)}</span>") if text else ""


def message(cls: str) -> Message:
    m = Message()
    m.add_class(cls)
    return m


def guarded(msg: Message, ok_text: str | None = None):
    """Decorate a callback: an expected problem becomes ``msg``'s red text, anything else too
    (with the details in the server's log), never a traceback on the page."""

    def deco(fn):
        @functools.wraps(fn)
        def run(*args, **kwargs):
            try:
                out = fn(*args, **kwargs)
            except EXPECTED as e:
                msg.show(str(e), "error")
                return None
            except Exception as e:
                log.exception("callback %s", fn.__name__)
                msg.show(f"unexpected problem ({type(e).__name__}): {e}", "error")
                return None
            if ok_text is not None:
                msg.show(ok_text, "ok")
            return out

        return run

    return deco


def labelled(label: str, widget: w.Widget, msg: Message | None = None) -> w.HBox:
    lab = w.Label(label, layout=w.Layout(width="190px"))
    return w.HBox([lab, widget, *([msg] if msg is not None else [])])


def number_field(name: str, label: str, value: float, setter, cls: str, step=None):
    """A FloatText whose every change goes through ``setter(name, value)``; for a refused value
    its reason is shown next to the field, and the saved value stays."""
    box = w.FloatText(value=value, step=step, layout=w.Layout(width="120px"))
    box.add_class(cls)
    msg = message(f"{cls}-msg")
    state = {"good": value}

    def changed(change):
        if change["new"] == state["good"]:
            return
        try:
            setter(name, change["new"])
        except EXPECTED as e:
            msg.show(f"{e} (the saved value {state['good']:g} stays)", "error")
            return
        state["good"] = change["new"]
        msg.show("saved", "ok")

    box.observe(changed, "value")
    return labelled(label, box, msg), box
