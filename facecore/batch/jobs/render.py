"""``render``: takes x actors, each an MP4 (with the take's sound when it has a recording) and
optionally a GLB with the expressions as morph targets and the take as its animation.

A take is typed speech (``text``), a voice recording lip-synced (``audio``, ``text`` its
transcript), a plain-text script file (``script``) or a Live Link Face capture (``arkit``).
Outputs: ``ID.mp4`` and ``ID.glb``, ID = actor-take. The video is written to a temporary name
and renamed when complete (``facecore.rendering``), the GLB atomically.
"""
from __future__ import annotations

from pathlib import Path

from ..items import Item, safe_name
from ..spec import Spec


def plan(spec: Spec) -> list[Item]:
    """One item per actor x take, its id actor-take; the take's files and the actor's are inputs."""
    items = []
    for actor in spec.job.actors:
        stem = safe_name(actor.removeprefix("builtin:") if actor.startswith("builtin:") else Path(actor).stem)
        for take in spec.job.takes:
            inputs = tuple(p for p in (take.audio, take.script, take.arkit) if p) + ("data:expressions",)
            if actor.startswith("builtin:"):
                inputs = (f"data:{actor}",) + inputs       # the built-in's resources (see batch.data)
            elif Path(actor).suffix.lower() == ".hfp":
                inputs = (actor,) + inputs
            else:
                inputs = (actor, "data:landmarks") + inputs   # a mesh is normalised: its face found
            items.append(Item(f"{stem}-{take.name}", {"actor": actor, "take": take.__dict__, "fps": spec.job.fps,
                                                       "size": list(spec.job.size), "gltf": spec.job.gltf}, inputs))
    return items


def shared(spec: Spec) -> dict:
    """Nothing: each take opens its own actor (they differ from item to item)."""
    return {}


def open_actor(source: str):
    """The actor of builtin:NAME, a project (its first actor) or a mesh (normalised)."""
    from ...builtin import builtin_actor
    from ...files.meshes import load_actor
    from ...files.project import SUFFIX, load_project

    if source.startswith("builtin:"):
        return builtin_actor(source.removeprefix("builtin:"))
    if Path(source).suffix.lower() == SUFFIX:
        project = load_project(source)
        return next(iter(project.actors.values()))
    return load_actor(source, normalize=True)


def take_script(take: dict, actor):
    """The Script of a take on ``actor`` (the blink and speech timing of ``facecore say``)."""
    from ...animation import Key, Script, Sound, speech_from_audio, speech_track
    from ...animation.livelink import import_arkit
    from ...files.reading import read_text_file

    if take.get("script"):
        return Script.from_text(read_text_file(take["script"], "script"))
    if take.get("arkit"):
        return import_arkit(take["arkit"], actor)
    sounds = ()
    if take.get("audio"):
        sound = Sound.from_file(take["audio"], start=0.2)
        keys = speech_from_audio(sound, take.get("text"), start=sound.start)
        sounds = (sound,)
    else:
        keys = speech_track(take["text"], start=0.2)
    eyes = [Key(t, name, "ease") for t, name in ((0.0, "rest"), (0.9, "rest"), (1.0, "blink"), (1.1, "rest"))]
    return Script({"speech": keys, "eyes": eyes}, sounds=sounds)


def run(item: Item, shared: dict, output: Path) -> dict:
    """Render one take on one actor into ID.mp4 (and ID.glb)."""
    from ... import render
    from ...animation.export import export_gltf
    from ..worker import renderer

    p = item.params
    actor = open_actor(p["actor"])
    script = take_script(p["take"], actor)
    output.mkdir(parents=True, exist_ok=True)
    outputs = [f"{item.id}.mp4"]
    # this worker's render context at the job's size (``worker.renderer``), shown the take's actor
    view = renderer(f"render:{p['actor']}", actor, p["size"])
    render(actor, script, output / outputs[0], fps=p["fps"], progress=False, renderer=view)
    if p["gltf"]:
        export_gltf(actor, output / f"{item.id}.glb", script, fps=p["fps"])
        outputs.append(f"{item.id}.glb")
    return {"outputs": outputs, "thumbnail": None,
            "metrics": {"duration_s": round(float(script.duration), 3), "sound": bool(getattr(script, "sounds", ()))}}
