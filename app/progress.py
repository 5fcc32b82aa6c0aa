"""The progress dialog of a long background job (preparing a morph, composing, turning one actor
into another): shown at once, a busy bar until the work reports a fraction, then a percentage,
and a Cancel that reaches the work itself (facecore's ``cancel=``)."""
from __future__ import annotations

from PySide6 import QtCore, QtWidgets


class ProgressRelay(QtCore.QObject):
    """Carries a job's progress from its thread to the GUI thread (a signal emitted in another
    thread is queued to this object, which lives on the GUI thread): pass ``advanced.emit`` as
    facecore's ``progress=``."""

    advanced = QtCore.Signal(float)   # the fraction done, 0 to 1


def open_progress(parent: QtWidgets.QWidget, label: str, on_cancel) -> QtWidgets.QProgressDialog:
    """A window-modal progress dialog, busy until ``show_fraction``, shown before the job starts
    (once the worker runs, the dialog's own delay timer came seconds late); its Cancel calls
    ``on_cancel``. The caller closes it when the result is in (``close_progress``)."""
    dialog = QtWidgets.QProgressDialog(label, "Cancel", 0, 0, parent)
    dialog.setWindowModality(QtCore.Qt.WindowModal)
    dialog.setMinimumDuration(0)
    dialog.setAutoClose(False)   # closed when the result is in, not when the bar is full
    dialog.setAutoReset(False)
    dialog.canceled.connect(on_cancel)
    dialog.show()
    QtWidgets.QApplication.processEvents(QtCore.QEventLoop.ExcludeUserInputEvents)
    return dialog


def show_fraction(dialog: QtWidgets.QProgressDialog | None, fraction: float) -> None:
    """The dialog's bar from busy to a percentage once the work reports one (None: no dialog)."""
    if dialog is None:
        return
    if dialog.maximum() == 0:
        dialog.setRange(0, 100)
    dialog.setValue(round(100 * min(max(fraction, 0.0), 1.0)))


def close_progress(dialog: QtWidgets.QProgressDialog | None) -> None:
    """Close the dialog without its Cancel firing (QProgressDialog emits canceled on close)."""
    if dialog is not None:
        dialog.canceled.disconnect()
        dialog.close()
