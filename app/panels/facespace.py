"""The Face space dock: ICT's first identity modes as sliders, a random face from a seed, Reset.

Works on any actor of ICT's mesh (ict, nora, omar, the random faces). A slider adds its mode
to the actor's points (what it has beyond the modes, sculpted edits, stays); a drag previews
live and its release is one undo step, as is every Random face and Reset.
"""
from __future__ import annotations

import numpy as np
from PySide6 import QtCore, QtWidgets

import facecore as fc
from facecore import ict
from facecore.actor import frozen

from ..commands import ReplaceActorCommand
from ..widgets import signals_blocked

N_SLIDERS = 12
STEPS = 10          # slider steps per standard deviation
SIGMAS = 3.0


class QtFaceSpacePanel(QtWidgets.QWidget):
    """Sliders from -3 sigma to +3 sigma for the first ``N_SLIDERS`` modes, Random face, Reset."""

    error = QtCore.Signal(str)

    def __init__(self, document, parent=None):
        super().__init__(parent)
        self.setObjectName("faceSpacePanel")
        self.document = document
        self._space: fc.FaceSpace | None = None
        self._drag: tuple[fc.Actor, np.ndarray] | None = None   # the actor and weights a drag started from
        self.weights = np.zeros(N_SLIDERS)
        self.note = QtWidgets.QLabel()
        self.note.setWordWrap(True)
        grid = QtWidgets.QGridLayout()
        grid.setColumnStretch(1, 1)
        self.sliders: list[QtWidgets.QSlider] = []
        self.values: list[QtWidgets.QLabel] = []
        for k in range(N_SLIDERS):
            slider = QtWidgets.QSlider(QtCore.Qt.Horizontal)
            slider.setObjectName(f"mode_{k}")
            slider.setRange(int(-SIGMAS * STEPS), int(SIGMAS * STEPS))
            slider.setToolTip(f"Identity mode {k + 1} of ICT's face space, in standard deviations (-3 to +3): "
                              "drag to reshape the face (one undo step per drag)")
            value = QtWidgets.QLabel("+0.0σ")
            value.setMinimumWidth(44)
            grid.addWidget(QtWidgets.QLabel(f"mode {k + 1}"), k, 0)
            grid.addWidget(slider, k, 1)
            grid.addWidget(value, k, 2)
            slider.sliderPressed.connect(lambda k=k: self._on_pressed(k))
            slider.valueChanged.connect(lambda v, k=k: self._on_slider_changed(k, v))
            slider.sliderReleased.connect(lambda k=k: self._on_released(k))
            self.sliders.append(slider)
            self.values.append(value)
        self.seed = QtWidgets.QSpinBox()
        self.seed.setObjectName("faceSeed")
        self.seed.setRange(0, 999999)
        self.seed.setPrefix("seed ")
        self.seed.setKeyboardTracking(False)
        self.seed.setToolTip("The seed of the random face; type one to see its face again")
        self.seed.valueChanged.connect(lambda value: self.face_of_seed())
        self.random_button = QtWidgets.QPushButton("Random face")
        self.random_button.setObjectName("randomFace")
        self.random_button.setToolTip("A random face of ICT's face space (its seed shown beside; undoable)")
        self.random_button.clicked.connect(self.random_face)
        self.reset_button = QtWidgets.QPushButton("Reset")
        self.reset_button.setObjectName("resetFace")
        self.reset_button.setToolTip("Back to the mean face (ICT's neutral head; undoable)")
        self.reset_button.clicked.connect(self.reset)
        row = QtWidgets.QHBoxLayout()
        row.addWidget(self.random_button)
        row.addWidget(self.seed)
        row.addWidget(self.reset_button)
        layout = QtWidgets.QVBoxLayout(self)
        layout.addWidget(self.note)
        layout.addLayout(grid)
        layout.addLayout(row)
        layout.addStretch(1)
        document.current_changed.connect(lambda name: self.refresh())
        document.actor_changed.connect(lambda name: name == document.current and self.refresh())
        self.refresh()

    # model ----------------------------------------------------------------------------------
    @property
    def space(self) -> fc.FaceSpace:
        if self._space is None:
            self._space = fc.FaceSpace()
        return self._space

    def _usable(self) -> bool:
        actor = self.document.actor
        return actor is not None and actor.n_vertices == ict.N_VERTICES and \
            np.array_equal(actor.faces, self.space.mean.faces)

    def refresh(self) -> None:
        """Sliders from the current actor's fitted weights (signals blocked: no edit)."""
        usable = self._usable()
        for widget in (*self.sliders, self.random_button, self.reset_button, self.seed):
            widget.setEnabled(usable)
        if not usable:
            self.note.setText("The face space works on faces of ICT's mesh (ict, nora, omar): choose one.")
            return
        self.note.setText(f"ICT's identity modes ({self.space.n_modes} shipped; the first {N_SLIDERS} here).")
        self.weights = self.space.fit(self.document.actor)[:N_SLIDERS]
        for k, slider in enumerate(self.sliders):
            with signals_blocked(slider):
                slider.setValue(int(round(self.weights[k] * STEPS)))
            self._show_value(k)

    def _show_value(self, k: int) -> None:
        self.values[k].setText(f"{self.sliders[k].value() / STEPS:+.1f}σ")

    def _moved(self, actor: fc.Actor, k: int, delta: float) -> np.ndarray:
        """(V, 3) the actor's points with mode k moved by ``delta`` sigma."""
        return np.asarray(actor.points) + delta * ict.identity_modes()[k].astype(np.float64)

    def _commit(self, before: fc.Actor, points: np.ndarray, text: str) -> None:
        after = before.evolve(points=frozen(points))
        self.document.undo_stack.push(ReplaceActorCommand(self.document, before, after, text))

    # slider gestures --------------------------------------------------------------------------
    def _on_pressed(self, k: int) -> None:
        self._drag = (self.document.actor, self.weights.copy())

    def _on_slider_changed(self, k: int, value: int) -> None:
        self._show_value(k)
        if not self._usable():
            return
        if self.sliders[k].isSliderDown() and self._drag is not None:   # preview the drag live
            actor, weights = self._drag
            self.document.preview_changed.emit(self._moved(actor, k, value / STEPS - weights[k]))
            return
        # a click on the groove, a key or the wheel: one step each
        actor = self.document.actor
        self._commit(actor, self._moved(actor, k, value / STEPS - self.weights[k]), f"Face space: mode {k + 1}")

    def _on_released(self, k: int) -> None:
        if self._drag is None:
            return
        actor, weights = self._drag
        self._drag = None
        delta = self.sliders[k].value() / STEPS - weights[k]
        self.document.preview_changed.emit(None)
        if delta:
            self._commit(actor, self._moved(actor, k, delta), f"Face space: mode {k + 1}")

    # buttons -------------------------------------------------------------------------------
    def random_face(self) -> None:
        """A new random face: the next seed, shown in the seed box (one undo step)."""
        with signals_blocked(self.seed):
            self.seed.setValue(self.seed.value() + 1)
        self.face_of_seed()

    def face_of_seed(self) -> None:
        """The face of the seed in the box (one undo step); typing a seed shows its face."""
        if not self._usable():
            return
        seed = self.seed.value()
        points = self.space.points(self.space.sample_weights(seed))
        self._commit(self.document.actor, points, f"Random face (seed {seed})")

    def reset(self) -> None:
        """Back to the mean face (one undo step)."""
        if self._usable():
            self._commit(self.document.actor, np.array(self.space.mean.points), "Reset to the mean face")
