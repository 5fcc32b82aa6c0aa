"""A batch spec: a TOML file naming a job kind, its inputs and its outputs folder.

Read into frozen dataclasses; every bad key raises FaceError naming it (``[synthesize].views[1]``).
Relative paths are taken from the spec file's folder. The three kinds::

    job = "register"               # or "synthesize", "render"
    output = "registered"          # the outputs folder (made if missing)
    retries = 2                    # re-runs of an item whose worker died or that crashed

    [register]
    inputs = ["scans/*.obj", "scans/*.glb"]   # globs
    template = "ict"               # a built-in name, or a mesh / .hfp path
    preview_size = [256, 256]      # each of the front and profile views
    formats = ["obj"]              # the registered mesh besides the .hfp: obj, ply

    [synthesize]
    identities = 100               # N faces drawn from the face space
    seed = 0                       # identity i draws its weights from the seed sequence (seed, i)
    sigma = 1.0                    # standard deviations of the identity weights
    size = [256, 256]              # the picture in pixels
    expressions = ["rest", "smile"]             # expression-library names
    arkit = [{ name = "talk", samples = 3, ranges = { jawOpen = [0.0, 0.6] } }]   # ARKit weight ranges
    views = ["front", { name = "up", azimuth = 20, elevation = 15 }]             # presets or tables
    lighting = ["studio", { name = "side", lights = [[60, 10, 1.0]] }]
    distance = 700.0               # mm from the camera to the face; fov = 24.0 (degrees, vertical)

    [render]
    actors = ["builtin:ada", "faces/*.hfp"]
    takes = [{ name = "hello", text = "hello there" }, { name = "voice", audio = "voice.wav" },
             { name = "script", script = "take.txt" }, { name = "capture", arkit = "capture.csv" }]
    fps = 25.0
    size = [320, 240]
    gltf = false                   # also a .glb with the expressions as morph targets
"""
from __future__ import annotations

import glob
import tomllib
from dataclasses import dataclass, field
from pathlib import Path

from ..cameras import CAMERAS
from ..errors import FaceError
from ..files.reading import read_text_file

KINDS = ("register", "synthesize", "render")
LIGHTING = {   # (azimuth, elevation, intensity) scene lights, see FrameRenderer.set_lights
    "studio": None,   # the renderer's three-light kit
    "key": ((35.0, 25.0, 1.0), (-50.0, 0.0, 0.35)),
    "side": ((80.0, 10.0, 1.0),),
    "top": ((0.0, 70.0, 1.0), (0.0, -20.0, 0.2)),
}


@dataclass(frozen=True)
class View:
    """A camera direction (``facecore.cameras`` degrees) and its name in the item ids."""

    name: str
    azimuth: float
    elevation: float


@dataclass(frozen=True)
class Lighting:
    """lights : ((azimuth, elevation, intensity), ...) or None (the three-light kit)."""

    name: str
    lights: tuple | None


@dataclass(frozen=True)
class ArkitRange:
    """``samples`` ARKit weight sets, each weight uniform in its [low, high]."""

    name: str
    samples: int
    ranges: tuple   # ((ARKit name, low, high), ...) sorted by name


@dataclass(frozen=True)
class Take:
    """One of: text (typed speech), audio (a recording, lip-synced; text its transcript),
    script (a plain-text script file), arkit (a Live Link Face CSV)."""

    name: str
    text: str | None = None
    audio: str | None = None
    script: str | None = None
    arkit: str | None = None


@dataclass(frozen=True)
class RegisterSpec:
    """[register]: inputs (paths), template (built-in name or path), preview_size (w, h), formats."""

    inputs: tuple
    template: str = "ict"
    preview_size: tuple = (256, 256)
    formats: tuple = ("obj",)


@dataclass(frozen=True)
class SynthesizeSpec:
    """[synthesize]: see the module docstring; views (View,), lighting (Lighting,), arkit (ArkitRange,)."""

    identities: int
    seed: int = 0
    sigma: float = 1.0
    size: tuple = (256, 256)
    expressions: tuple = ("rest",)
    arkit: tuple = ()
    views: tuple = (View("front", 0.0, 0.0),)
    lighting: tuple = (Lighting("studio", None),)
    distance: float = 700.0
    fov: float = 24.0


@dataclass(frozen=True)
class RenderSpec:
    """[render]: actors (paths or builtin:NAME), takes (Take,), fps, size (w, h), gltf."""

    actors: tuple
    takes: tuple
    fps: float = 25.0
    size: tuple = (320, 240)
    gltf: bool = False


@dataclass(frozen=True)
class Spec:
    """A whole batch spec; ``job`` is the kind's own spec (RegisterSpec, ...)."""

    kind: str
    output: Path
    job: object
    retries: int = 2
    source: Path | None = field(default=None, compare=False)


# reading --------------------------------------------------------------------------------------
def load_spec(path) -> Spec:
    """Read and check the TOML spec at ``path``."""
    path = Path(path)
    text = read_text_file(path, "the batch spec")   # a regular file, bounded, UTF-8: else FaceError
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise FaceError(f"{path} is not valid TOML: {exc}") from None
    return parse_spec(data, path.resolve().parent, source=path)


def parse_spec(data: dict, folder=".", source: Path | None = None) -> Spec:
    """The Spec of a TOML table ``data``; relative paths are from ``folder``."""
    folder = Path(folder)
    if not isinstance(data, dict):
        raise FaceError("a batch spec is a TOML table")
    kind = data.get("job")
    if kind not in KINDS:
        raise FaceError(f"job must be one of {', '.join(KINDS)}, got {kind!r}")
    _known(data, {"job", "output", "retries", kind}, "the spec")
    output = data.get("output")
    if not isinstance(output, str) or not output:
        raise FaceError(f"output must be a folder name, got {output!r}")
    retries = data.get("retries", 2)
    if not isinstance(retries, int) or isinstance(retries, bool) or not 0 <= retries <= 10:
        raise FaceError(f"retries must be a whole number from 0 to 10, got {retries!r}")
    table = data.get(kind)
    if not isinstance(table, dict):
        raise FaceError(f"the spec needs a [{kind}] table")
    job = {"register": _register, "synthesize": _synthesize, "render": _render}[kind](table, folder)
    return Spec(kind, _path(output, folder), job, retries, source)


def _known(table: dict, keys: set, where: str) -> None:
    unknown = sorted(set(table) - keys)
    if unknown:
        raise FaceError(f"unknown key {unknown[0]!r} in {where} (the keys are {', '.join(sorted(keys))})")


def _path(text: str, folder: Path) -> Path:
    p = Path(text).expanduser()
    return p if p.is_absolute() else folder / p


def _strings(value, key: str) -> tuple:
    if isinstance(value, str):
        value = [value]
    if not isinstance(value, list) or not value or not all(isinstance(v, str) and v for v in value):
        raise FaceError(f"{key} must be a string or a non-empty list of strings, got {value!r}")
    return tuple(value)


def _int(value, key: str, low: int, high: int) -> int:
    if not isinstance(value, int) or isinstance(value, bool) or not low <= value <= high:
        raise FaceError(f"{key} must be a whole number from {low} to {high}, got {value!r}")
    return value


def _float(value, key: str, low: float, high: float) -> float:
    if not isinstance(value, (int, float)) or isinstance(value, bool) or not low <= value <= high:
        raise FaceError(f"{key} must be a number from {low:g} to {high:g}, got {value!r}")
    return float(value)


def _size(value, key: str) -> tuple:
    if (not isinstance(value, list) or len(value) != 2
            or not all(isinstance(v, int) and not isinstance(v, bool) and 16 <= v <= 8192 for v in value)):
        raise FaceError(f"{key} must be [width, height] in pixels (16 to 8192), got {value!r}")
    return (value[0] + value[0] % 2, value[1] + value[1] % 2)   # the renderer makes sizes even


def _name(value, key: str) -> str:
    if not isinstance(value, str) or not value or not all(c.isalnum() or c in "_.-" for c in value):
        raise FaceError(f"{key} must be a name of letters, digits, '_', '-' or '.', got {value!r}")
    return value


def _globbed(patterns: tuple, folder: Path, key: str) -> tuple:
    """The files the globs match, sorted, each once (builtin:NAME kept as it is)."""
    found = []
    for k, pattern in enumerate(patterns):
        if pattern.startswith("builtin:"):
            found.append(pattern)
            continue
        matches = sorted(glob.glob(str(_path(pattern, folder)), recursive=True))
        if not matches:
            raise FaceError(f"{key}[{k}] = {pattern!r} matches no file")
        found.extend(str(Path(m).resolve()) for m in matches if Path(m).is_file())
    return tuple(dict.fromkeys(found))


def _register(table: dict, folder: Path) -> RegisterSpec:
    _known(table, {"inputs", "template", "preview_size", "formats"}, "[register]")
    if "inputs" not in table:
        raise FaceError("[register] needs inputs (a glob or a list of globs)")
    inputs = _globbed(_strings(table["inputs"], "[register].inputs"), folder, "[register].inputs")
    template = table.get("template", "ict")
    if not isinstance(template, str) or not template:
        raise FaceError(f"[register].template must be a built-in name or a mesh path, got {template!r}")
    from ..builtin import builtin_actors

    if template not in builtin_actors():
        template = str(_path(template.removeprefix("builtin:"), folder)) if not template.startswith("builtin:") \
            else template.removeprefix("builtin:")
    formats = _strings(table.get("formats", ["obj"]), "[register].formats")
    bad = [f for f in formats if f not in ("obj", "ply")]
    if bad:
        raise FaceError(f"[register].formats: {bad[0]!r} is not obj or ply")
    return RegisterSpec(inputs, template, _size(table.get("preview_size", [256, 256]), "[register].preview_size"),
                        formats)


def _view(value, key: str) -> View:
    if isinstance(value, str):
        if value not in CAMERAS:
            raise FaceError(f"{key} = {value!r} is not a camera preset ({', '.join(CAMERAS)}) or a table")
        return View(value, CAMERAS[value].azimuth, CAMERAS[value].elevation)
    if not isinstance(value, dict):
        raise FaceError(f"{key} must be a preset name or a table {{ name, azimuth, elevation }}, got {value!r}")
    _known(value, {"name", "azimuth", "elevation"}, key)
    return View(_name(value.get("name"), f"{key}.name"), _float(value.get("azimuth", 0.0), f"{key}.azimuth", -180, 180),
                _float(value.get("elevation", 0.0), f"{key}.elevation", -80, 80))


def _lighting(value, key: str) -> Lighting:
    if isinstance(value, str):
        if value not in LIGHTING:
            raise FaceError(f"{key} = {value!r} is not a lighting preset ({', '.join(LIGHTING)}) or a table")
        return Lighting(value, LIGHTING[value])
    if not isinstance(value, dict):
        raise FaceError(f"{key} must be a preset name or a table {{ name, lights }}, got {value!r}")
    _known(value, {"name", "lights"}, key)
    lights = value.get("lights")
    if not isinstance(lights, list) or not lights:
        raise FaceError(f"{key}.lights must be a list of [azimuth, elevation, intensity], got {lights!r}")
    out = []
    for k, light in enumerate(lights):
        if not isinstance(light, list) or len(light) != 3:
            raise FaceError(f"{key}.lights[{k}] must be [azimuth, elevation, intensity], got {light!r}")
        out.append((_float(light[0], f"{key}.lights[{k}][0]", -180, 180), _float(light[1], f"{key}.lights[{k}][1]", -90, 90),
                    _float(light[2], f"{key}.lights[{k}][2]", 0, 10)))
    return Lighting(_name(value.get("name"), f"{key}.name"), tuple(out))


def _arkit(value, key: str) -> ArkitRange:
    from ..animation.arkit import ARKIT_BLENDSHAPES

    if not isinstance(value, dict):
        raise FaceError(f"{key} must be a table {{ name, samples, ranges }}, got {value!r}")
    _known(value, {"name", "samples", "ranges"}, key)
    ranges = value.get("ranges")
    if not isinstance(ranges, dict) or not ranges:
        raise FaceError(f"{key}.ranges must be a table {{ ARKit name = [low, high] }}, got {ranges!r}")
    out = []
    for name in sorted(ranges):
        if name not in ARKIT_BLENDSHAPES:
            raise FaceError(f"{key}.ranges: {name!r} is not one of the 52 ARKit blendshapes")
        pair = ranges[name]
        if not isinstance(pair, list) or len(pair) != 2:
            raise FaceError(f"{key}.ranges.{name} must be [low, high], got {pair!r}")
        lo, hi = _float(pair[0], f"{key}.ranges.{name}[0]", 0, 1), _float(pair[1], f"{key}.ranges.{name}[1]", 0, 1)
        if lo > hi:
            raise FaceError(f"{key}.ranges.{name} must have low <= high, got {pair!r}")
        out.append((name, lo, hi))
    return ArkitRange(_name(value.get("name"), f"{key}.name"), _int(value.get("samples", 1), f"{key}.samples", 1, 100000),
                      tuple(out))


def _list(table: dict, key: str, default: list, where: str) -> list:
    value = table.get(key, default)
    if not isinstance(value, list):
        raise FaceError(f"{where}.{key} must be a list, got {value!r}")
    return value


def _unique(items: tuple, key: str) -> tuple:
    names = [item.name if hasattr(item, "name") else item for item in items]
    dup = sorted({n for n in names if names.count(n) > 1})
    if dup:
        raise FaceError(f"{key} names {dup[0]!r} twice: item ids would collide")
    return items


def _synthesize(table: dict, folder: Path) -> SynthesizeSpec:
    w = "[synthesize]"
    _known(table, {"identities", "seed", "sigma", "size", "expressions", "arkit", "views", "lighting", "distance", "fov"}, w)
    if "identities" not in table:
        raise FaceError(f"{w} needs identities (how many faces to draw)")
    from ..animation.expression import expression_library

    library = expression_library()
    expressions = tuple(_list(table, "expressions", ["rest"] if "arkit" not in table else [], w))
    for k, name in enumerate(expressions):
        if name not in library:
            raise FaceError(f"{w}.expressions[{k}] = {name!r} is not in the expression library "
                            f"({', '.join(library)})")
    arkit = tuple(_arkit(v, f"{w}.arkit[{k}]") for k, v in enumerate(_list(table, "arkit", [], w)))
    if not expressions and not arkit:
        raise FaceError(f"{w} needs expressions or arkit ranges")
    _unique(expressions + arkit, f"{w}.expressions and arkit")
    views = _unique(tuple(_view(v, f"{w}.views[{k}]") for k, v in enumerate(_list(table, "views", ["front"], w))),
                    f"{w}.views")
    lighting = _unique(tuple(_lighting(v, f"{w}.lighting[{k}]")
                             for k, v in enumerate(_list(table, "lighting", ["studio"], w))), f"{w}.lighting")
    if not views or not lighting:
        raise FaceError(f"{w}.views and {w}.lighting must not be empty")
    return SynthesizeSpec(
        identities=_int(table["identities"], f"{w}.identities", 1, 10_000_000),
        seed=_int(table.get("seed", 0), f"{w}.seed", 0, 2**63 - 1),
        sigma=_float(table.get("sigma", 1.0), f"{w}.sigma", 0.0, 5.0),
        size=_size(table.get("size", [256, 256]), f"{w}.size"),
        expressions=expressions, arkit=arkit, views=views, lighting=lighting,
        distance=_float(table.get("distance", 700.0), f"{w}.distance", 100.0, 10000.0),
        fov=_float(table.get("fov", 24.0), f"{w}.fov", 1.0, 120.0))


def _take(value, key: str, folder: Path) -> Take:
    if not isinstance(value, dict):
        raise FaceError(f"{key} must be a table {{ name, text | audio | script | arkit }}, got {value!r}")
    _known(value, {"name", "text", "audio", "script", "arkit"}, key)
    sources = [k for k in ("audio", "script", "arkit") if k in value]
    if len(sources) > 1 or (not sources and "text" not in value):
        raise FaceError(f"{key} needs one of text, audio, script or arkit")
    fields = {}
    for k in ("text", "audio", "script", "arkit"):
        if k in value:
            if not isinstance(value[k], str) or not value[k]:
                raise FaceError(f"{key}.{k} must be a string, got {value[k]!r}")
            fields[k] = value[k] if k == "text" else str(_path(value[k], folder))
            if k != "text" and not Path(fields[k]).is_file():
                raise FaceError(f"{key}.{k}: no file {fields[k]}")
    return Take(_name(value.get("name"), f"{key}.name"), **fields)


def _render(table: dict, folder: Path) -> RenderSpec:
    w = "[render]"
    _known(table, {"actors", "takes", "fps", "size", "gltf"}, w)
    if "actors" not in table or "takes" not in table:
        raise FaceError(f"{w} needs actors (globs or builtin:NAME) and takes")
    actors = _globbed(_strings(table["actors"], f"{w}.actors"), folder, f"{w}.actors")
    takes = _unique(tuple(_take(v, f"{w}.takes[{k}]", folder) for k, v in enumerate(_list(table, "takes", [], w))),
                    f"{w}.takes")
    if not takes:
        raise FaceError(f"{w}.takes must not be empty")
    gltf = table.get("gltf", False)
    if not isinstance(gltf, bool):
        raise FaceError(f"{w}.gltf must be true or false, got {gltf!r}")
    return RenderSpec(actors, takes, _float(table.get("fps", 25.0), f"{w}.fps", 1.0, 240.0),
                      _size(table.get("size", [320, 240]), f"{w}.size"), gltf)
