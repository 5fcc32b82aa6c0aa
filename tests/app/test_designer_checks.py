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



def test_the_expressions_buttons_are_in_view_at_1280_by_800(window, qtbot):
    """The dock scrolls, but Apply, Blend and the rest sat below its fold: the list kept 180 px
    for itself where the dock has about 200."""
    window.resize(1280, 800)
    window.set_workspace("animate")
    qtbot.wait(50)
    panel = window.expressions_panel
    for button in (panel.apply_button, panel.new_button, panel.rename_button, panel.delete_button,
                   panel.blend_button):
        assert button.visibleRegion().boundingRect().size() == button.size(), button.text()
    assert panel.list.viewport().height() >= 80   # still a row of thumbnails


def test_play_on_an_empty_script_says_what_to_do(window, qtbot):
    window.set_workspace("animate")
    panel = window.script_panel
    assert panel.script().duration == 0
    qtbot.mouseClick(panel.play_button, QtCore.Qt.LeftButton)
    assert not panel.playing and panel.play_button.text() == "Play"
    assert "the script is empty" in window.statusBar().currentMessage()
