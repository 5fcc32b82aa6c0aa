"""Real mouse drags on a QSlider's handle, for the dock tests."""
from PySide6 import QtCore, QtWidgets
from PySide6.QtTest import QTest


def handle_centre(slider: QtWidgets.QSlider) -> QtCore.QPoint:
    """Where the slider's handle is drawn, in the slider's own pixels."""
    option = QtWidgets.QStyleOptionSlider()
    slider.initStyleOption(option)
    rect = slider.style().subControlRect(QtWidgets.QStyle.CC_Slider, option, QtWidgets.QStyle.SC_SliderHandle, slider)
    return rect.center()


def drag_handle(document, slider: QtWidgets.QSlider, dx: int) -> list:
    """Press on the handle, move ``dx`` pixels right, release; returns the previews the document
    announced meanwhile (an actor while dragging, None once the drag ended)."""
    start = handle_centre(slider)
    previews = []
    document.preview_changed.connect(previews.append)
    QTest.mousePress(slider, QtCore.Qt.LeftButton, QtCore.Qt.NoModifier, start)
    QTest.mouseMove(slider, start + QtCore.QPoint(dx, 0))
    QTest.mouseRelease(slider, QtCore.Qt.LeftButton, QtCore.Qt.NoModifier, start + QtCore.QPoint(dx, 0))
    document.preview_changed.disconnect(previews.append)
    return previews
