"""The demo states of the workspaces that the screenshots show (``humanfactory --workspace``)."""
from __future__ import annotations

import facecore as fc
from facecore.resources import resources_folder


def demo_script() -> fc.Script:
    """The animate workspace's demo: speech over an emotion track, blinks and a head turn
    (resources/scripts/demo.txt)."""
    return fc.Script.from_text((resources_folder() / "scripts" / "demo.txt").read_text(encoding="utf-8"))


def show_demo(window, workspace: str) -> None:
    """Open a workspace of ``window`` (a QtMainWindow) as its screenshot shows it: the morph of
    the first two actors at 50 % with the strip, or the demo script at mid-script."""
    window.set_workspace(workspace)
    actors = list(window.document.project.actors)
    if workspace == "morph" and len(actors) >= 2:
        panel = window.morph_panel
        panel.a_combo.setCurrentText(actors[0])
        panel.b_combo.setCurrentText(actors[1])
        panel.prepare(wait=True)
        window.document.undo_stack.setClean()   # the prepared set-up is a step; the demo starts unmodified
        panel.slider.setValue(50)
        panel.strip_check.setChecked(True)
    elif workspace == "animate" and actors:
        window.document.set_script(demo_script(), "Demo script")
        window.document.undo_stack.setClean()
        window.script_panel.timeline.set_time(1.8)
        window.expressions_panel.list.setCurrentRow(10)
