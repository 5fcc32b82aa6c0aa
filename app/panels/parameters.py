"""The parameters panel: one slider per facial-parameter procedure, the actor's basic parameters
and the rig check."""
from __future__ import annotations

from PySide6 import QtCore, QtWidgets

import facecore as fc

from ..widgets import set_tooltips, signals_blocked

SLIDER_STEPS = 200


class QtParametersPanel(QtWidgets.QWidget):
    """One slider per AMA procedure (range from ``fc.AMA_PROCEDURES``), the basic parameters,
    and the rig checker."""

    values_changed = QtCore.Signal(dict)
    define_requested = QtCore.Signal(str)        # a missing rig region or landmark to define
    error = QtCore.Signal(str)

    def __init__(self, document, parent=None):
        super().__init__(parent)
        self.setObjectName("parametersPanel")
        self.document = document
        self.sliders: dict[str, QtWidgets.QSlider] = {}
        self.spins: dict[str, QtWidgets.QDoubleSpinBox] = {}
        grid = QtWidgets.QGridLayout()
        grid.setColumnStretch(1, 1)
        for row, (name, (lo, hi)) in enumerate(fc.AMA_PROCEDURES.items()):
            label = QtWidgets.QLabel(name.replace("_", " ").lower())
            slider = QtWidgets.QSlider(QtCore.Qt.Horizontal)
            slider.setObjectName(f"param_{name}")
            slider.setRange(int(lo * SLIDER_STEPS), int(hi * SLIDER_STEPS))
            spin = QtWidgets.QDoubleSpinBox()
            spin.setRange(lo, hi)
            spin.setSingleStep(0.05)
            spin.setDecimals(2)
            spin.setKeyboardTracking(False)
            what = name.replace("_", " ").lower()
            slider.setToolTip(f"{what}: drag to see it on the face ({lo:g} to {hi:g})")
            spin.setToolTip(f"{what}, typed ({lo:g} to {hi:g})")
            grid.addWidget(label, row, 0)
            grid.addWidget(slider, row, 1)
            grid.addWidget(spin, row, 2)
            self.sliders[name], self.spins[name] = slider, spin
            slider.valueChanged.connect(lambda v, n=name: self._on_slider(n, v))
            spin.valueChanged.connect(lambda v, n=name: self._on_spin(n, v))
        sliders = QtWidgets.QWidget()
        sliders.setLayout(grid)
        reset = QtWidgets.QPushButton("Reset all to rest")
        reset.setToolTip("Every parameter back to 0: the face at rest")
        reset.clicked.connect(lambda: self.set_values({}))
        self.basic: dict[str, QtWidgets.QDoubleSpinBox] = {}
        basic_form = QtWidgets.QFormLayout()
        for name, (unit, what) in fc.BASIC_PARAMETERS.items():
            spin = QtWidgets.QDoubleSpinBox()
            spin.setObjectName(f"basic_{name}")
            spin.setRange(0.0, 1000.0)
            spin.setDecimals(2)
            spin.setSuffix(f" {'°' if unit == 'degrees' else unit}")
            spin.setKeyboardTracking(False)
            spin.setToolTip(what)
            spin.valueChanged.connect(lambda v, n=name: self._on_basic(n, v))
            basic_form.addRow(f"{name}:", spin)
            self.basic[name] = spin
        basic_box = QtWidgets.QGroupBox("Basic parameters of the actor")
        basic_box.setLayout(basic_form)
        self.rig_list = QtWidgets.QListWidget()
        self.rig_list.setObjectName("rigChecker")
        self.rig_list.setMinimumHeight(90)
        self.auto_rig_button = QtWidgets.QPushButton("Automatic rig")
        self.define_button = QtWidgets.QPushButton("Define with the selection tools")
        set_tooltips(self, {
            "auto_rig_button": "Estimate the landmarks and regions the parameters need (undoable)",
            "define_button": "Open the selection tools to make the missing region or landmark by hand",
            "rig_list": "What the parameters need from this actor, and what is missing",
        })
        rig_box = QtWidgets.QGroupBox("Rig check")
        rig_layout = QtWidgets.QVBoxLayout(rig_box)
        rig_layout.addWidget(self.rig_list)
        buttons = QtWidgets.QHBoxLayout()
        buttons.addWidget(self.auto_rig_button)
        buttons.addWidget(self.define_button)
        rig_layout.addLayout(buttons)
        content = QtWidgets.QWidget()
        layout = QtWidgets.QVBoxLayout(content)
        layout.addWidget(sliders)
        layout.addWidget(reset)
        layout.addWidget(basic_box)
        layout.addWidget(rig_box)
        layout.addStretch(1)
        scroll = QtWidgets.QScrollArea()
        scroll.setWidgetResizable(True)
        scroll.setWidget(content)
        outer = QtWidgets.QVBoxLayout(self)
        outer.setContentsMargins(0, 0, 0, 0)
        outer.addWidget(scroll)
        self.auto_rig_button.clicked.connect(self._auto_rig)
        self.define_button.clicked.connect(self._define)
        document.current_changed.connect(lambda name: self.refresh_actor())
        document.actor_changed.connect(lambda name: name == document.current and self.refresh_actor())
        self.refresh_actor()

    def values(self) -> dict:
        return {n: s.value() for n, s in self.spins.items() if s.value() != 0}

    def set_values(self, values: dict, emit: bool = True) -> None:
        for name, spin in self.spins.items():
            with signals_blocked(spin, self.sliders[name]):
                x = float(values.get(name, 0.0))
                spin.setValue(x)
                self.sliders[name].setValue(int(round(x * SLIDER_STEPS)))
        if emit:
            self.values_changed.emit(self.values())

    def _on_slider(self, name: str, position: int) -> None:
        with signals_blocked(self.spins[name]):
            self.spins[name].setValue(position / SLIDER_STEPS)
        self.values_changed.emit(self.values())

    def _on_spin(self, name: str, value: float) -> None:
        with signals_blocked(self.sliders[name]):
            self.sliders[name].setValue(int(round(value * SLIDER_STEPS)))
        self.values_changed.emit(self.values())

    def _on_basic(self, name: str, value: float) -> None:
        try:
            self.document.set_basic_parameter(name, value)
        except fc.FaceError as exc:
            self.error.emit(str(exc))

    def refresh_actor(self) -> None:
        actor = self.document.actor
        self.rig_list.clear()
        if actor is None:
            return
        basics = fc.basic_parameters(actor)
        for name, spin in self.basic.items():
            with signals_blocked(spin):
                spin.setValue(basics.get(name, 0.0))
        problems = fc.validate_rig(actor)
        for problem in problems:
            item = QtWidgets.QListWidgetItem(problem.message)
            item.setData(QtCore.Qt.UserRole, problem)
            self.rig_list.addItem(item)
        if not problems:
            self.rig_list.addItem("fully rigged")

    def _auto_rig(self) -> None:
        try:
            self.document.auto_rig()
        except fc.FaceError as exc:
            self.error.emit(str(exc))

    def _define(self) -> None:
        """Ask to define the chosen problem's landmark or region (else the first definable one)."""
        problems = [self.rig_list.item(i).data(QtCore.Qt.UserRole) for i in range(self.rig_list.count())]
        definable = [p for p in problems if p is not None and p.definable]
        item = self.rig_list.currentItem()
        chosen = item.data(QtCore.Qt.UserRole) if item is not None else None
        if chosen is None or not chosen.definable:
            chosen = definable[0] if definable else None
        self.define_requested.emit(chosen.name if chosen is not None else "")
