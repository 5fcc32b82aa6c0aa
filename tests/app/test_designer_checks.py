"""What a designer found broken on first use, driven through the real window (pytest-qt)."""
import pytest
from PySide6 import QtCore

import facecore as fc


def test_every_expression_thumbnail_answers_a_click(window, qtbot):
    """Thumbnails arrive after the list is laid out; the rows they made taller (E, O, MBP, ...)
    took no clicks, so a double-click there applied nothing."""
    window.set_workspace("animate")
    panel, parameters = window.expressions_panel, window.parameters_panel
    qtbot.waitUntil(lambda: not panel._pending and not panel._timer.isActive(), timeout=30000)
    view = panel.list
    library = fc.expression_library(window.document.actor)
    for name in ("E", "O", "MBP", "surprise", "blink"):
        item = view.findItems(name, QtCore.Qt.MatchExactly)[0]
        view.scrollToItem(item)
        centre = view.visualItemRect(item).center()
        qtbot.mouseClick(view.viewport(), QtCore.Qt.LeftButton, pos=centre)
        assert view.currentItem() is item, f"a click on {name!r} chose {view.currentItem() and view.currentItem().text()!r}"
        qtbot.mouseDClick(view.viewport(), QtCore.Qt.LeftButton, pos=centre)
        assert parameters.values() == pytest.approx(dict(library[name].parameters)), name

