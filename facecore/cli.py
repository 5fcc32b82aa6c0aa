"""The ``facecore`` command line: info, select, transform, generate, grid, morph, compose, rig,
animate, say, export-gltf, landmarks, normalize, batch.

A FILE is a mesh (OBJ, PLY, STL, OFF, GLB, GLTF, VTK, VTP), a project (.hfp) or ``builtin:NAME``.
Bad input prints one line ``facecore: error: ...`` and exits with status 2.
"""
from __future__ import annotations

import argparse
import dataclasses
import logging
import sys
from pathlib import Path

import numpy as np

from . import selection as sel
from .actor import Actor
from .animation import (
    Key,
    Script,
    Sound,
    auto_rig,
    script_from_json,
    speech_from_audio,
    speech_track,
    validate_rig,
)
from .animation.arkit import has_arkit_targets
from .animation.export import export_gltf, export_point_cache
from .animation.livelink import TRACK, import_arkit
from .animation.script import script_to_json
from .builtin import build_builtins, builtin_actor, builtin_actors
from .errors import FaceError
from .files.meshes import READ_FORMATS, WRITE_FORMATS, load_actor, save_actor
from .files.names import safe_stem
from .files.project import SUFFIX, Project, load_project, save_project
from .files.reading import read_text_file
from .generator import Conformation, generate_face
from .interpolation.grid import SPACINGS, default_start, generate_grid, grid_error
from .interpolation.grid_morph import compose_grid
from .interpolation.morph import Morph, compose
from .interpolation.planes import parallel_planes
from .operations import PARAMETERS, apply_transform
from .regions import SET_OPERATIONS, Region
from .selection import parse_anchor


class _Parser(argparse.ArgumentParser):
    def error(self, message):  # one line and status 2, like FaceError
        self.exit(2, f"facecore: error: {message}\n")


# reading inputs -------------------------------------------------------------------------------
def open_source(spec: str, actor_name: str | None = None) -> tuple[Project, Actor]:
    """The project and the chosen actor of FILE (a single mesh becomes a one-actor project)."""
    if spec.startswith("builtin:"):
        project = Project([builtin_actor(spec.split(":", 1)[1])])
    elif Path(spec).suffix.lower() == SUFFIX:
        project = load_project(spec)
    elif Path(spec).suffix.lower() in READ_FORMATS:
        project = Project([load_actor(spec)])
    else:
        raise FaceError(f"cannot open {spec!r}: give a mesh ({', '.join(READ_FORMATS)}), a {SUFFIX} project "
                        f"or builtin:NAME (built-ins: {', '.join(builtin_actors())})")
    if not project.actors:
        raise FaceError(f"{spec} holds no actor")
    if actor_name is None:
        return project, next(iter(project.actors.values()))
    if actor_name not in project.actors:
        raise FaceError(f"{spec} has no actor {actor_name!r} (it has: {', '.join(project.actors)})")
    return project, project.actors[actor_name]


def parse_vector(text: str, name: str) -> list[float]:
    """A comma-separated vector ``'x,y,z'`` as floats; FaceError naming the ``--flag`` otherwise."""
    parts = text.split(",")
    try:
        values = [float(p) for p in parts]
    except ValueError:
        values = []
    if len(values) != 3:
        raise FaceError(f"{name} must be three numbers x,y,z, got {text!r}")
    return values


# selection flags shared by select and transform ----------------------------------------------
def add_selection_flags(parser: argparse.ArgumentParser) -> None:
    """Add the region flags (--vertices, --box, --circle, ..., --combine) to ``parser``."""
    group = parser.add_argument_group("region (the selections are combined left to right with --combine)")
    group.add_argument("--vertices", metavar="SPEC", action="append", help="vertex numbers, e.g. '0-9,15'")
    group.add_argument("--box", nargs=6, type=float, action="append",
                       metavar=("XMIN", "XMAX", "YMIN", "YMAX", "ZMIN", "ZMAX"), help="a 3D box, inclusive")
    group.add_argument("--circle", nargs=2, action="append", metavar=("A", "B"),
                       help="percentage and angle on a circle about the axis A->B (vertex, landmark or x,y,z)")
    group.add_argument("--percent-range", nargs=2, type=float, default=(0.0, 1.0), metavar=("LO", "HI"),
                       help="--circle: bounds of s along A->B (0 at A, 1 at B)")
    group.add_argument("--angle-range", nargs=2, type=float, default=(0.0, 360.0), metavar=("LO", "HI"),
                       help="--circle: angle bounds in degrees (wraps when LO > HI)")
    group.add_argument("--hue", nargs=2, type=float, action="append", metavar=("HUE", "TOLERANCE"),
                       help="vertex colour hue within TOLERANCE degrees")
    group.add_argument("--sphere", nargs=2, action="append", metavar=("CENTER", "RADIUS"),
                       help="vertices within RADIUS of CENTER (vertex, landmark or x,y,z)")
    group.add_argument("--region", action="append", metavar="NAME", help="a named region of the actor")
    group.add_argument("--combine", default="union",
                       choices=list(SET_OPERATIONS),
                       help="how several selections combine (default union)")
    group.add_argument("--complement", action="store_true", help="take the complement of the result")


def region_from_flags(args, actor: Actor) -> Region:
    """The region the selection flags describe on ``actor``, combined left to right."""
    regions: list[Region] = []
    for spec in args.vertices or []:
        regions.append(sel.select_vertices(actor, spec))
    for box in args.box or []:
        regions.append(sel.select_box(actor, *box))
    for a, b in args.circle or []:
        regions.append(sel.select_circle(actor, parse_anchor(a, actor), parse_anchor(b, actor),
                                         tuple(args.percent_range), tuple(args.angle_range)))
    for hue, tolerance in args.hue or []:
        regions.append(sel.select_hue(actor, hue, tolerance))
    for center, radius in args.sphere or []:
        try:
            radius = float(radius)
        except ValueError:
            raise FaceError(f"sphere radius must be a number, got {radius!r}") from None
        regions.append(sel.select_sphere(actor, parse_anchor(center, actor), radius))
    for name in args.region or []:
        regions.append(sel.select_region(actor, name))
    if not regions:
        raise FaceError("no region given: use --vertices, --box, --circle, --hue, --sphere or --region")
    result = regions[0]
    for other in regions[1:]:
        result = result.combine(other, args.combine)
    return ~result if args.complement else result


# commands ---------------------------------------------------------------------------------------
def cmd_info(args) -> int:
    """``facecore info``: print each actor's size, bounds, landmarks, regions and edit history."""
    project, _ = open_source(args.file)
    for actor in project.actors.values():
        lo, hi = actor.bounds()
        print(f"actor {actor.name!r}: {actor.n_vertices} vertices, {len(actor.faces)} triangles")
        print(f"  bounds: min {np.round(lo, 4).tolist()} max {np.round(hi, 4).tolist()}")
        print(f"  landmarks ({len(actor.landmarks)}): "
              + (", ".join(f"{k}={v}" for k, v in actor.landmarks.items()) or "none"))
        print(f"  regions ({len(actor.regions)}): "
              + (", ".join(f"{k} ({len(r)})" for k, r in actor.regions.items()) or "none"))
        if actor.history:
            print(f"  history: {len(actor.history)} edits: " + "; ".join(op.label for op in actor.history))
    return 0


def _write(project: Project, actor: Actor, output: str) -> None:
    suffix = Path(output).suffix.lower()
    if suffix == SUFFIX:
        save_project(project, output)
    elif suffix in WRITE_FORMATS:
        save_actor(actor, output)
    else:
        raise FaceError(f"cannot write {output!r}: use {SUFFIX} or a mesh format ({', '.join(WRITE_FORMATS)})")


def _replace_actor(project: Project, old: Actor, new: Actor) -> Project:
    return Project([new if a is old else a for a in project.actors.values()], project.extras)


def cmd_select(args) -> int:
    """``facecore select``: print the vertex numbers of a region, and save it if asked."""
    project, actor = open_source(args.file, args.actor)
    region = region_from_flags(args, actor)
    print(f"{len(region)} of {actor.n_vertices} vertices")
    print(sel.format_vertex_spec(region.indices))
    if args.output:
        if not args.name:
            raise FaceError("--output needs --name for the new region")
        regions = dict(actor.regions)
        regions[args.name] = region
        new = actor.replace(regions=regions)
        if Path(args.output).suffix.lower() != SUFFIX:
            raise FaceError(f"a region is saved in a project: give an output ending in {SUFFIX}")
        save_project(_replace_actor(project, actor, new), args.output)
    return 0


def cmd_transform(args) -> int:
    """``facecore transform``: apply one local transformation to a region and save."""
    project, actor = open_source(args.file, args.actor)
    region = region_from_flags(args, actor)
    params = {}
    kinds = PARAMETERS[args.transform]
    for name, kind in kinds.items():
        value = getattr(args, name)
        if value is None:
            continue
        if kind == "anchor":
            params[name] = parse_anchor(value, actor)
        elif kind == "vector":
            params[name] = parse_vector(value, f"--{name}")
        else:
            params[name] = value
    new = apply_transform(actor, args.transform, region, symmetric=args.symmetric, **params)
    moved = int(np.count_nonzero(np.any(new.points != actor.points, axis=1)))
    print(f"{args.transform}: {len(region)} vertices selected, {moved} moved")
    _write(_replace_actor(project, actor, new), new, args.output)
    return 0


def cmd_generate(args) -> int:
    """``facecore generate``: build a head from conformation parameters (mm) and save it."""
    params = {}
    for f in dataclasses.fields(Conformation):
        value = getattr(args, f.name)
        if value is not None:
            params[f.name] = value
    actor = generate_face(**params)
    print(f"generated {actor.name!r}: {actor.n_vertices} vertices, {len(actor.faces)} triangles")
    _write(Project([actor]), actor, args.output)
    return 0


def cmd_grid(args) -> int:
    """``facecore grid``: cut the face into profiles, print the grid's size and error, save it as a mesh."""
    _, actor = open_source(args.file, args.actor)
    region = "skin" if "skin" in actor.regions else None
    start = default_start(actor)
    planes = parallel_planes(actor, parse_vector(args.direction, "--direction"), args.planes)
    grid = generate_grid(actor, planes, args.points, start, spacing=args.spacing, region=region)
    error = grid_error(actor, grid, region=region)
    print(f"grid {grid.shape[0]} x {grid.shape[1]}: mean error {error['grid_to_face_mean']:.4g} / "
          f"{error['face_to_grid_mean']:.4g}, Hausdorff {error['hausdorff']:.4g}")
    save_actor(grid.to_actor(name=f"{actor.name} grid"), args.output)
    return 0


def _strip(text: str) -> list[float]:
    try:
        values = [float(x) for x in text.split(",") if x.strip()]
    except ValueError:
        values = []
    if not values:
        raise FaceError(f"--strip must be numbers like 0,0.25,0.5, got {text!r}")
    return values


def _output_folder(text: str) -> Path:
    """The folder -o names, made when missing; a file of that name is an error, not overwritten."""
    folder = Path(text)
    if folder.exists() and not folder.is_dir():
        raise FaceError(f"-o {text}: a file of that name exists; --strip writes one file per t into a folder")
    try:
        folder.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise FaceError(f"cannot make folder {text}: {exc.strerror or exc}") from None
    return folder


def cmd_morph(args) -> int:
    """``facecore morph``: the inbetween of two faces at t, saved."""
    _, a = open_source(args.a)
    _, b = open_source(args.b)
    logging.getLogger(__name__).info("preparing the morph of %s and %s", a.name, b.name)
    strip = _strip(args.strip) if args.strip else None
    folder = _output_folder(args.output) if strip else None   # before the work, not after
    if args.method == "dense":
        morph = Morph(a, b)
    else:
        morph = Morph(a, b, planes=args.planes, m=args.points, spacing=args.spacing, method=args.method)
    if strip:
        for t in strip:
            # actor names are the user's text: safe_stem keeps them inside the folder
            path = save_actor(morph.at(t), folder / f"{safe_stem(a.name)}-{safe_stem(b.name)}-{round(100 * t):03d}.ply")
            print(path)
    else:
        save_actor(morph.at(args.t), args.output)
    return 0


def cmd_compose(args) -> int:
    """``facecore compose``: a face made of parts of several faces, saved."""
    _, base = open_source(args.base)
    parts = {}
    for spec in args.part:
        name, _, source = spec.partition("=")
        if not name or not source:
            raise FaceError(f"--part must be NAME=FILE (e.g. nose=builtin:bruno), got {spec!r}")
        parts[name] = open_source(source)[1]
    if args.method == "dense":
        actor = compose(base, parts, feather=args.feather)
    else:
        actor = compose_grid(base, parts, feather=args.feather, planes=args.planes, m=args.points)
    save_actor(actor, args.output)
    print(f"composed {actor.name!r}")
    return 0


def cmd_rig(args) -> int:
    """``facecore rig``: report what the actor's rig lacks; with --output, save it auto-rigged."""
    project, actor = open_source(args.file, args.actor)
    problems = validate_rig(actor)
    for problem in problems:
        print(f"{actor.name}: {problem.message}")
    if not problems:
        print(f"{actor.name}: fully rigged")
    if args.output:
        rigged = auto_rig(actor)
        _write(_replace_actor(project, actor, rigged), rigged, args.output)
        print(f"wrote {args.output} with an automatic rig ({len(validate_rig(rigged))} notes left)")
    return 0


def _size_arg(text: str) -> tuple[int, int]:
    w, x, h = text.lower().partition("x")
    if not x or not w.isdigit() or not h.isdigit():
        raise FaceError(f"--size must be WIDTHxHEIGHT (e.g. 640x480), got {text!r}")
    return int(w), int(h)


def _script_arg(project: Project, spec: str | None):
    """--script FILE (plain text), or the project's script of that name, or its only one."""
    stored = project.extras.get("scripts", {}) if isinstance(project.extras, dict) else {}
    if spec and Path(spec).exists():
        return Script.from_text(read_text_file(spec, "script"))
    if spec:
        if spec not in stored:
            raise FaceError(f"no script file or project script {spec!r} (the project has: "
                            f"{', '.join(stored) or 'none'})")
        return script_from_json(stored[spec])
    if len(stored) == 1:
        return script_from_json(next(iter(stored.values())))
    raise FaceError("give --script FILE (or the name of one of the project's scripts)")


def _render_args(parser) -> None:
    parser.add_argument("-o", "--output", required=True, help="out.mp4, out.gif or frames.png (a PNG sequence)")
    parser.add_argument("--fps", type=float, default=25.0, help="frames per second of the video (default 25)")
    parser.add_argument("--size", default="640x480", help="WIDTHxHEIGHT of each view")
    parser.add_argument("--views", default="front", help="comma-separated camera presets: front, three-quarter, "
                        "profile (the actor's left side), left, right")
    parser.add_argument("--partner", help="a second actor: the script's 'actor' track keys l between the two")


def _render(args, actor: Actor, script) -> None:
    from .rendering import render  # loads VTK: only the commands that render pay for it

    partner = open_source(args.partner)[1] if args.partner else None
    path = render(actor, script, args.output, fps=args.fps, size=_size_arg(args.size),
                  views=[v.strip() for v in args.views.split(",") if v.strip()], partner=partner,
                  progress=not args.quiet)
    print(path)


def cmd_animate(args) -> int:
    """``facecore animate``: render a project's script to a video."""
    project, actor = open_source(args.project, args.actor)
    _render(args, actor, _script_arg(project, args.script))
    return 0


def cmd_say(args) -> int:
    """``facecore say``: lip-sync a text or a recording and render it."""
    _, actor = open_source(args.actor)
    sounds = ()
    if args.audio:
        # the voice starts 0.2 s in, like typed speech, so the face is seen at rest first
        sound = Sound.from_file(args.audio, start=0.2)
        keys = speech_from_audio(sound, args.text or args.text_option, start=sound.start)
        sounds = (sound,)
    elif args.text or args.text_option:
        keys = speech_track(args.text or args.text_option, start=0.2, rate=args.rate)
    else:
        raise FaceError("say needs TEXT, or --audio VOICE (with --text TRANSCRIPT to align it)")
    tracks = {"speech": keys}
    if args.emotion:
        end = tracks["speech"][-1].time
        tracks["emotion"] = [Key(0.0, args.emotion, "ease", intensity=0.6), Key(end + 0.4, args.emotion, intensity=0.6)]
    tracks["eyes"] = [Key(t, name, "ease") for t, name in ((0.0, "rest"), (0.9, "rest"), (1.0, "blink"), (1.1, "rest"))]
    _render(args, actor, Script(tracks, sounds=sounds))
    return 0


def cmd_export_gltf(args) -> int:
    """``facecore export-gltf``: write the actor (and its script as morph targets) as glTF."""
    project, actor = open_source(args.file, args.actor)
    script = _script_arg(project, args.script) if (args.script or args.point_cache) else None
    if script is None and isinstance(project.extras, dict) and len(project.extras.get("scripts", {})) == 1:
        script = _script_arg(project, None)
    print(export_gltf(actor, args.output, script, fps=args.fps))
    if args.point_cache:
        print(export_point_cache(actor, script, args.point_cache, fps=args.fps))
    return 0


def cmd_landmarks(args) -> int:
    """``facecore landmarks``: detect the face's landmarks and print or save them."""
    import json

    from .face import detect_landmarks
    from .face.mediapipe import GROUPS
    from .face.picture import save_landmark_picture

    _, actor = open_source(args.file, args.actor)
    found = detect_landmarks(actor, args.view)
    marks = found.rig_landmarks(actor)
    print(f"face found looking {found.view}: presence {found.presence:.3f}, {int(found.on_face.sum())} of 468 "
          f"points on the face, interocular {found.interocular():.4g} (file units)")
    for name in ("right_eye_outer", "left_eye_outer", "nose_tip", "mouth_right", "mouth_left", "chin"):
        x, y, z = actor.points[marks[name]]
        print(f"  {name:16s} vertex {marks[name]:6d}  ({x:.4g}, {y:.4g}, {z:.4g})")
    if args.json:
        from .files.atomic import atomic_write

        record = {
            "view": found.view, "presence": found.presence, "interocular": found.interocular(),
            "points": found.points.tolist(), "triangles": found.triangles.tolist(),
            "barycentric": found.barycentric.tolist(), "vertices": found.vertices.tolist(),
            "confidence": found.confidence.tolist(), "on_face": found.on_face.tolist(), "iris": found.iris.tolist(),
            "multipie_68": found.multipie_68().tolist(), "landmarks": marks,
            "groups": {name: index.tolist() for name, index in GROUPS.items()},
        }
        atomic_write(Path(args.json), json.dumps(record, indent=1).encode())
        print(f"wrote {args.json}")
    if args.picture:
        save_landmark_picture(actor, found, args.picture, args.size)
        print(f"wrote {args.picture}")
    return 0


def cmd_normalize(args) -> int:
    """``facecore normalize``: bring the face into the standard frame, in millimetres."""
    from .face import crop_head, normalize_face

    project, actor = open_source(args.file, args.actor)
    source = actor
    if args.head:
        actor, vertices = crop_head(actor)
        print(f"head and neck: {actor.n_vertices} of {source.n_vertices} vertices")
    new, similarity = normalize_face(actor, unit=args.unit)
    print(similarity.describe())
    lo, hi = new.bounds()
    print(f"bounds (mm): {np.round(lo, 1).tolist()} to {np.round(hi, 1).tolist()}")
    if args.head:
        project = Project([new])
    else:
        project = _replace_actor(project, source, new)
    _write(project, new, args.output)
    print(f"wrote {args.output}")
    return 0


def cmd_build_builtins(args) -> int:
    """``facecore build-builtins``: regenerate the built-in faces into a folder."""
    for path in build_builtins(args.folder, ict_source=args.ict, lee_source=args.lee, keep_ict_rig=args.keep_ict_rig):
        print(path)
    return 0


def cmd_import_arkit(args) -> int:
    """``facecore import-arkit``: turn an ARKit capture (CSV) into a script for an actor."""
    spec = args.actor
    if spec in builtin_actors():
        spec = f"builtin:{spec}"
    project, actor = open_source(spec, args.actor_name)
    script = import_arkit(args.capture, actor, fps=args.fps)
    keys = script.tracks[TRACK]
    out = Project([actor], {"scripts": {args.name: script_to_json(script)}})
    save_project(out, args.output)
    print(f"{args.output}: {len(keys)} frames, {script.duration:.2f} s on {actor.name} "
          f"({'its ARKit targets' if has_arkit_targets(actor.targets) else 'the AMA procedures'})")
    return 0


def cmd_batch(args) -> int:
    """facecore batch: run a spec; status 1 when some item failed."""
    from .batch import load_spec
    from .batch.runner import run   # loads dask: only this command pays for it

    spec = load_spec(args.spec)
    if args.workers is not None and args.workers < 1:
        raise FaceError(f"--workers must be at least 1, got {args.workers}")
    summary = run(spec, scheduler=args.scheduler, workers=args.workers, resume=args.resume, dry_run=args.dry_run,
                  progress=not args.quiet)
    todo = summary.planned - summary.skipped
    if args.dry_run:
        print(f"{spec.kind}: {summary.planned} items, {summary.skipped} already done, {todo} to run -> {spec.output}")
        return 0
    print(f"{spec.kind}: {summary.done} done, {summary.failed} failed, {summary.skipped} skipped (already done) "
          f"of {summary.planned} in {summary.seconds:.1f} s -> {spec.output}")
    if summary.report:
        print(f"report: {summary.report}")
    return 1 if summary.failed else 0


def build_parser() -> argparse.ArgumentParser:
    """The ``facecore`` argument parser, one subcommand per ``cmd_*`` function."""
    parser = _Parser(prog="facecore", description="Human Factory's face model from the command line.")
    parser.add_argument("--verbose", action="store_true", help="log progress")
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)
    parser.subcommands = sub.choices   # {name: its parser}, filled in below (the tests read it)

    info = sub.add_parser("info", help="vertices, faces, bounds, landmarks and regions of FILE")
    info.add_argument("file", help="mesh, .hfp project or builtin:NAME")
    info.set_defaults(run=cmd_info)

    select = sub.add_parser("select", help="print (or save in a project) a region of FILE")
    select.add_argument("file")
    select.add_argument("--actor", help="which actor of a project (default: the first)")
    add_selection_flags(select)
    select.add_argument("--name", help="name of the region to save")
    select.add_argument("-o", "--output", help="write the actor with the new region to this .hfp")
    select.set_defaults(run=cmd_select)

    transform = sub.add_parser("transform", help="apply one local transformation to a region of FILE")
    transform.add_argument("file")
    transform.add_argument("transform", choices=[t for t in PARAMETERS if t != "similarity"])
    transform.add_argument("--actor", help="which actor of a project (default: the first)")
    add_selection_flags(transform)
    params = transform.add_argument_group("parameters (anchors: vertex number, landmark name or x,y,z)")
    params.add_argument("--reference", help="percentage_to_vertex: the vertex R")
    params.add_argument("--a", help="guided_translation: guide start A")
    params.add_argument("--b", help="guided_translation: guide end B")
    params.add_argument("--percent", type=float, help="percentage_to_vertex, guided_translation: 0..1")
    params.add_argument("--origin", help="scale_to_plane: a point of the plane")
    params.add_argument("--normal", help="scale_to_plane: the plane's normal x,y,z")
    params.add_argument("--factor", type=float, help="scale_to_plane: 1 = identity, 0 = flatten")
    params.add_argument("--translation", help="variable_translation: x,y,z")
    params.add_argument("--variation", type=float, help="variable_translation: 0..1")
    params.add_argument("--acceleration", type=float, help="variable_translation: <0 decelerate, >0 accelerate")
    params.add_argument("--center", help="variable_translation: falloff centre (default: region centroid)")
    transform.add_argument("--symmetric", action="store_true", help="also apply the mirrored edit")
    transform.add_argument("-o", "--output", required=True, help="mesh file or .hfp project (keeps history)")
    transform.set_defaults(run=cmd_transform)

    generate = sub.add_parser("generate", help="a new face from conformation parameters")
    for f in dataclasses.fields(Conformation):
        flag = "--" + f.name.replace("_", "-")
        if isinstance(f.default, tuple):
            generate.add_argument(flag, dest=f.name, type=lambda t: tuple(parse_vector(t, "colour")),
                                  help=f"RGB r,g,b in [0,1] (default {','.join(map(str, f.default))})")
        else:
            generate.add_argument(flag, dest=f.name, type=type(f.default), help=f"default {f.default}")
    generate.add_argument("-o", "--output", required=True, help="mesh file or .hfp project")
    generate.set_defaults(run=cmd_generate)

    grid = sub.add_parser("grid", help="slice a face into profiles and resample them into a grid")
    grid.add_argument("file")
    grid.add_argument("--actor", help="which actor of a project (default: the first)")
    grid.add_argument("--planes", type=int, default=60, help="number of parallel planes (default 60)")
    grid.add_argument("--points", type=int, default=120, help="points per profile (default 120)")
    grid.add_argument("--direction", default="0,1,0", help="the planes' normal x,y,z (default 0,1,0)")
    grid.add_argument("--spacing", choices=list(SPACINGS), default="normalized",
                      help="how the points are spread along each profile (default normalized)")
    grid.add_argument("-o", "--output", required=True, help="the grid surface (OBJ, PLY or GLB)")
    grid.set_defaults(run=cmd_grid)

    morph = sub.add_parser("morph", help="an inbetween of two faces (any topologies)")
    morph.add_argument("a")
    morph.add_argument("b")
    morph.add_argument("--t", type=float, default=0.5, help="0 = A, 1 = B (default 0.5)")
    morph.add_argument("--strip", help="several t, e.g. 0,0.2,0.4,0.5: one file each into the -o folder")
    morph.add_argument("--method", choices=Morph.METHODS, default="dense",
                       help="dense: every vertex of A registered onto B (full resolution, the default); grid: "
                            "the design's profiles and grids; nricp: A's grid fitted onto B")
    morph.add_argument("--planes", type=int, default=80, help="grid methods: planes")
    morph.add_argument("--points", type=int, default=120, help="grid methods: points per profile")
    morph.add_argument("--spacing", choices=list(SPACINGS), default="normalized", help="grid methods: spacing")
    morph.add_argument("-o", "--output", required=True, help="a mesh file, or a folder with --strip")
    morph.set_defaults(run=cmd_morph)

    compose = sub.add_parser("compose", help="a face from parts of several faces")
    compose.add_argument("base")
    compose.add_argument("--part", action="append", required=True, metavar="NAME=FILE",
                         help="a band (forehead, brows, eyes, nose, upper_lip, chin, neck) or region from FILE")
    compose.add_argument("--feather", type=float, default=2.0,
                         help="seam width (default 2): rings of vertices (dense) or grid cells (grid)")
    compose.add_argument("--method", choices=("dense", "grid"), default="dense", help="how parts are registered")
    compose.add_argument("--planes", type=int, default=80, help="grid method: planes")
    compose.add_argument("--points", type=int, default=120, help="grid method: points per profile")
    compose.add_argument("-o", "--output", required=True)
    compose.set_defaults(run=cmd_compose)

    rig = sub.add_parser("rig", help="check FILE's animation rig; with -o, write it with an automatic rig")
    rig.add_argument("file")
    rig.add_argument("--actor", help="which actor of a project")
    rig.add_argument("-o", "--output", help="write the rigged actor (a .hfp keeps the rig)")
    rig.set_defaults(run=cmd_rig)

    animate = sub.add_parser("animate", help="render a script played by an actor into a video")
    animate.add_argument("project", help="a project, mesh or builtin:NAME")
    animate.add_argument("--actor", help="which actor of a project")
    animate.add_argument("--script", help="a plain-text script file, or the name of a project script")
    _render_args(animate)
    animate.add_argument("--quiet", action="store_true", help="no progress bar")
    animate.set_defaults(run=cmd_animate)

    say = sub.add_parser("say", help="render an actor saying TEXT, or lip-synced to a voice recording")
    say.add_argument("actor", help="a project, mesh or builtin:NAME")
    say.add_argument("text", nargs="?", help="what to say (with --audio: the transcript, optional)")
    say.add_argument("--audio", help="a voice recording (WAV, FLAC, OGG, MP3): the mouth follows it and "
                     "the video carries it")
    say.add_argument("--text", dest="text_option", help="the recording's transcript: aligned, more exact "
                     "than recognition")
    say.add_argument("--rate", type=float, default=12.0, help="phonemes a second (typed text)")
    say.add_argument("--emotion", help="an expression held while speaking (e.g. smile)")
    _render_args(say)
    say.add_argument("--quiet", action="store_true", help="no progress bar")
    say.set_defaults(run=cmd_say)

    gltf = sub.add_parser("export-gltf", help="write FILE as a GLB with its expressions as morph targets")
    gltf.add_argument("file")
    gltf.add_argument("--actor", help="which actor of a project")
    gltf.add_argument("--script", help="a script (file or project script) to export as a weights animation")
    gltf.add_argument("--fps", type=float, default=25.0, help="samples per second of the animation (default 25)")
    gltf.add_argument("--point-cache", help="also write the script's exact frames: out.pc2 or a folder for OBJs")
    gltf.add_argument("-o", "--output", required=True, help="out.glb")
    gltf.set_defaults(run=cmd_export_gltf)

    marks = sub.add_parser("landmarks", help="detect the 468 MediaPipe face landmarks on FILE")
    marks.add_argument("file")
    marks.add_argument("--actor", help="which actor of a project")
    marks.add_argument("--view", choices=["+Z", "-Z", "+X", "-X", "+Y", "-Y"],
                       help="look for the face in this axis view only (default: +Z, then all six)")
    marks.add_argument("--json", metavar="OUT", help="write every point, its triangle and the groups as JSON")
    marks.add_argument("--picture", metavar="OUT.png", help="draw the points on a render of the face")
    marks.add_argument("--size", type=int, default=768, help="--picture: its side in pixels")
    marks.set_defaults(run=cmd_landmarks)

    normalize = sub.add_parser("normalize", help="bring the face of FILE into the project frame, in mm")
    normalize.add_argument("file")
    normalize.add_argument("--actor", help="which actor of a project")
    normalize.add_argument("--unit", choices=["mm", "cm", "dm", "m", "inch"],
                           help="the file's unit (default: found from the distance between the eyes)")
    normalize.add_argument("--head", action="store_true", help="keep only the head and neck (a whole body)")
    normalize.add_argument("-o", "--output", required=True, help="a mesh, or a .hfp that keeps the step in its history")
    normalize.set_defaults(run=cmd_normalize)

    builtins = sub.add_parser("build-builtins", help="regenerate resources/actors/*.hfp (and resources/ict/)")
    builtins.add_argument("--folder", help="where to write (default: resources/actors)")
    builtins.add_argument("--ict", help="ICT-FaceKit's folder (ict_facekit_shapes.npz, generic_neutral_mesh.obj, "
                                        "LICENSE): also build ict and resources/ict/")
    builtins.add_argument("--lee", help="the Lee Perry-Smith GLB or its folder: also build lee")
    builtins.add_argument("--keep-ict-rig", action="store_true",
                          help="with --ict: repaint the folder's ict.hfp (colours, baked light), keeping its rig")

    arkit = sub.add_parser("import-arkit", help="a Live Link Face CSV as a script on an actor, saved in a project")
    arkit.add_argument("capture", help="the CSV (Timecode, BlendShapeCount, the 52 ARKit curves, head and eyes)")
    arkit.add_argument("--actor", required=True, help="a built-in name (ict), builtin:NAME, a mesh or a project")
    arkit.add_argument("--actor-name", help="which actor of a project")
    arkit.add_argument("--fps", type=float, default=60.0, help="the capture's frame rate (timecode frames)")
    arkit.add_argument("--name", default="capture", help="the script's name in the project")
    arkit.add_argument("-o", "--output", required=True, help="out.hfp")
    arkit.set_defaults(run=cmd_import_arkit)
    builtins.set_defaults(run=cmd_build_builtins)

    batch = sub.add_parser("batch", help="run a batch spec (register scans, synthesize a dataset, render takes) on Dask")
    batch.add_argument("spec", help="the TOML spec (see facecore/batch/spec.py)")
    batch.add_argument("--scheduler", metavar="ADDRESS", help="a running Dask scheduler, e.g. tcp://10.0.0.5:8786 "
                       "(default: a local cluster)")
    batch.add_argument("--workers", type=int, help="local worker processes (default: one per core)")
    batch.add_argument("--resume", action="store_true", help="skip the items the manifest records as done")
    batch.add_argument("--dry-run", action="store_true", help="count the items to run, run none")
    batch.add_argument("--quiet", action="store_true", help="no progress bar")
    batch.set_defaults(run=cmd_batch)
    return parser


def _error(message: str) -> int:
    # one line, whatever the message holds
    print("facecore: error: " + " ".join(message.split()), file=sys.stderr)
    return 2


def main(argv=None) -> int:
    """Run the command line; returns the exit status (FaceError: its message and status 2)."""
    parser = build_parser()
    args = parser.parse_args(argv)
    logging.basicConfig(level=logging.INFO if args.verbose else logging.WARNING, format="%(message)s")
    try:
        return args.run(args)
    except FaceError as exc:
        return _error(str(exc))
    except OSError as exc:   # an output that cannot be written, named by the OS
        where = f"{exc.filename}: " if exc.filename else ""
        return _error(f"{where}{exc.strerror or exc}")
    except MemoryError:
        return _error("out of memory: the input is too large for this machine")
    except KeyboardInterrupt:
        print("facecore: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
