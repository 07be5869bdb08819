"""Write the corpus of broken inputs (``tests/broken_inputs/cases/`` and ``cases.json``).

Every file a user hands gaitstack, broken the ways people and tools break them: manifests (encodings,
nesting, non-finite numbers, cross-field nonsense, paths that are not files), motion clips (BVH,
ASF/AMC, DeepMimic), occupancy maps (YAML and PGM), primitive folders and robot folders. Each case is
one CLI call; ``tests/test_broken_inputs.py`` runs them all and asserts exit 0 or 2, one paragraph,
no traceback, and nothing non-finite written by a run that exits 0.

All content is made here (no third-party data). Re-run after adding a case:

    uv run python tests/broken_inputs/make_corpus.py
"""

from __future__ import annotations

import io
import json
import shutil
import textwrap
from pathlib import Path

HERE = Path(__file__).resolve().parent
CASES = HERE / "cases"

# ---------------------------------------------------------------------------------------------- base files

MANIFEST = textwrap.dedent("""\
    name = "broken-input"
    seed = 0

    [robot]
    name = "a1"

    [controller]
    name = "pd-hold"

    [task]
    name = "stand"
    params = { duration = 0.2 }
    """)

MPC_MANIFEST = textwrap.dedent("""\
    name = "broken-mpc"
    [robot]
    name = "a1"
    [controller]
    name = "convex-mpc"
    params = { gait = "trot" }
    [task]
    name = "track-velocity"
    params = { duration = 0.2, stand_time = 0.1, command = [0.0, 0.0, 0.0] }
    """)

NAVIGATE_MANIFEST = textwrap.dedent("""\
    name = "broken-map"
    [robot]
    name = "a1"
    params = { base_position = [0.5, 0.5] }
    [world]
    terrain = [{ name = "flat" }, { name = "occupancy-map", params = { map = "MAP", scale = 1.0, wall_height = 0.3 } }]
    [controller]
    name = "convex-mpc"
    params = { gait = "trot" }
    [task]
    name = "navigate"
    params = { map = "MAP", goal = [1.5, 1.5], duration = 0.2, robot_radius = 0.2 }
    """)

PRIMITIVE_MANIFEST = textwrap.dedent("""\
    name = "broken-primitive"
    [robot]
    name = "aliengo"
    [controller]
    name = "primitive"
    params = { name = "FOLDER" }
    [task]
    name = "track-velocity"
    params = { duration = 0.3, stand_time = 0.1, command = [0.5, 0.0, 0.0] }
    [run]
    physics_dt = 0.005
    control_dt = 0.02
    """)

BVH = textwrap.dedent("""\
    HIERARCHY
    ROOT hips
    {
      OFFSET 0 0 0
      CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation
      JOINT knee
      {
        OFFSET 0 -40 0
        CHANNELS 3 Zrotation Xrotation Yrotation
        End Site
        {
          OFFSET 0 -40 0
        }
      }
    }
    MOTION
    Frames: 3
    Frame Time: 0.05
    0 90 0 0 0 0 0 0 0
    5 90 0 0 0 0 45 0 0
    10 90 0 0 0 0 90 0 0
    """)

ASF = textwrap.dedent("""\
    :version 1.10
    :name corpus
    :units
      mass 1.0
      length 1.0
      angle deg
    :root
      order TX TY TZ RX RY RZ
      axis XYZ
      position 0 0 0
      orientation 0 0 0
    :bonedata
      begin
        id 1
        name femur
        direction 0 -1 0
        length 15.748031
        axis 0 0 0 XYZ
        dof rx ry rz
      end
      begin
        id 2
        name tibia
        direction 0 -1 0
        length 15.748031
        axis 0 0 0 XYZ
        dof rx
      end
    :hierarchy
      begin
        root femur
        femur tibia
      end
    """)

AMC = textwrap.dedent("""\
    :FULLY-SPECIFIED
    :DEGREES
    1
    root 0 31.496062 0 0 0 0
    femur 0 0 0
    tibia 0
    2
    root 0 31.496062 0 0 0 0
    femur 0 0 90
    tibia 0
    """)

# a two-joint DeepMimic character made for the corpus (the format of DeepMimic's character files)
CHARACTER = {
    "Skeleton": {
        "Joints": [
            {"ID": 0, "Name": "root", "Type": "none", "Parent": -1, "AttachX": 0, "AttachY": 0, "AttachZ": 0},
            {"ID": 1, "Name": "knee", "Type": "spherical", "Parent": 0, "AttachX": 0, "AttachY": -0.4, "AttachZ": 0},
            {"ID": 2, "Name": "ankle", "Type": "revolute", "Parent": 1, "AttachX": 0, "AttachY": -0.4, "AttachZ": 0},
        ]
    }
}
DEEPMIMIC_FRAMES = [
    [0.05, 0.0, 0.9, 0.0, 1, 0, 0, 0, 1, 0, 0, 0, 0.0],
    [0.05, 0.05, 0.9, 0.0, 1, 0, 0, 0, 0.9962, 0, 0, 0.0872, 0.1],
    [0.0, 0.10, 0.9, 0.0, 1, 0, 0, 0, 0.9848, 0, 0, 0.1736, 0.2],
]


def deepmimic_text(frames: list[list] | None = None, loop: str = "wrap") -> str:
    """A DeepMimic motion file's text: one frame per line, as DeepMimic writes them."""
    frames = DEEPMIMIC_FRAMES if frames is None else frames
    rows = ",\n".join("[" + ", ".join(_number(v) for v in row) + "]" for row in frames)
    return '{\n"Loop": "' + loop + '",\n"Frames":\n[\n' + rows + "\n]\n}\n"


def _number(v) -> str:
    if isinstance(v, float) and v != v:
        return "NaN"
    if v == float("inf"):
        return "Infinity"
    return json.dumps(v)


def pgm(rows: int = 40, cols: int = 40, *, header: str | None = None, body: bytes | None = None) -> bytes:
    """A binary PGM (P5) of a walled room: 254 free, 0 occupied."""
    pixels = bytearray([254] * rows * cols)
    for c in range(cols):
        pixels[c] = pixels[(rows - 1) * cols + c] = 0
    for r in range(rows):
        pixels[r * cols] = pixels[r * cols + cols - 1] = 0
    head = header if header is not None else f"P5\n{cols} {rows}\n255\n"
    return head.encode() + (bytes(pixels) if body is None else body)


MAP_YAML = (
    "image: room.pgm\nresolution: 0.05\norigin: [0.0, 0.0, 0.0]\nnegate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n"
)

# ---------------------------------------------------------------------------------------------- the cases

cases: list[dict] = []


def case(case_id: str, argv: list[str], files: dict[str, str | bytes], note: str, **extra) -> None:
    """One CLI call on files written under ``cases/<case_id>/``. In ``argv``, ``{case}`` is that folder
    and ``{out}`` a fresh output folder."""
    folder = CASES / case_id
    folder.mkdir(parents=True)
    for name, content in files.items():
        path = folder / name
        path.parent.mkdir(parents=True, exist_ok=True)
        if isinstance(content, bytes):
            path.write_bytes(content)
        else:
            path.write_text(content, encoding="utf-8", newline="\n")
    cases.append({"id": case_id, "argv": argv, "note": note, **extra})


def manifest_case(case_id: str, text: str | bytes, note: str, *, commands=("run", "validate"), extra_argv=()) -> None:
    for command in commands:
        argv = [command, "{case}/m.toml", *extra_argv] + (["--out", "{out}", "-q"] if command == "run" else [])
        case(f"{case_id}-{command}" if len(commands) > 1 else case_id, argv, {"m.toml": text}, note)


def manifests() -> None:
    m = MANIFEST
    manifest_case("manifest-latin1", ("# gr\xfcn\n" + m).encode("latin-1"), "Latin-1 bytes in a comment")
    manifest_case("manifest-utf16", m.encode("utf-16"), "UTF-16 with a BOM")
    manifest_case("manifest-utf8-bom", "\ufeff" + m, "UTF-8 with a BOM (accepted or named)")
    manifest_case("manifest-binary", bytes(range(256)) * 4, "binary garbage")
    manifest_case("manifest-empty", "", "an empty file")
    manifest_case("manifest-nul", m.replace("broken-input", "broken\x00input"), "a NUL character")
    manifest_case("manifest-deep-array", "x = " + "[" * 3_000 + "]" * 3_000 + "\n" + m, "3000 nested arrays")
    manifest_case("manifest-deep-table", "x = " + "{a = " * 3_000 + "1" + "}" * 3_000 + "\n" + m, "nested tables")
    manifest_case("manifest-long-name", m.replace('"broken-input"', '"' + "n" * 300 + '"'), "a 300-character name")
    manifest_case("manifest-name-slash", m.replace('"broken-input"', '"../escape"'), "a name with a path in it")
    manifest_case("manifest-duplicate-key", m + "seed = 1\n", "a key given twice")
    manifest_case("manifest-unterminated", m.replace('"pd-hold"', '"pd-hold'), "an unterminated string")
    manifest_case("manifest-no-robot", m.replace('[robot]\nname = "a1"\n', ""), "no [robot] table")
    manifest_case("manifest-unknown-key", m + "[run]\nphysics_dtt = 0.002\n", "a misspelt key")
    manifest_case("manifest-wrong-type", m.replace("duration = 0.2", 'duration = "long"'), "a string for a number")
    for name, value in (("inf", "inf"), ("nan", "nan"), ("neg", "-1.0"), ("zero", "0.0"), ("huge", "1e308")):
        manifest_case(
            f"manifest-duration-{name}", m.replace("duration = 0.2", f"duration = {value}"), f"duration {value}"
        )
    for name, value in (("inf", "inf"), ("nan", "nan")):
        manifest_case(
            f"manifest-base-yaw-{name}",
            m.replace('name = "a1"\n', f'name = "a1"\nparams = {{ base_yaw = {value} }}\n', 1),
            f"base_yaw {value}",
        )
    manifest_case(
        "manifest-base-position-nan",
        m.replace('name = "a1"\n', 'name = "a1"\nparams = { base_position = [nan, 0.0] }\n', 1),
        "base position NaN",
    )
    manifest_case("manifest-seed-29-digits", m.replace("seed = 0", "seed = " + "9" * 29), "a 29-digit seed")
    manifest_case("manifest-seed-negative", m.replace("seed = 0", "seed = -5"), "a negative seed")
    manifest_case("manifest-seed-float", m.replace("seed = 0", "seed = 1.5"), "a fractional seed")
    manifest_case(
        "manifest-step-ratio", m + "[run]\nphysics_dt = 0.002\ncontrol_dt = 0.005\n", "control_dt not a multiple"
    )
    manifest_case("manifest-physics-dt-zero", m + "[run]\nphysics_dt = 0.0\n", "a zero physics step")
    manifest_case("manifest-physics-dt-inf", m + "[run]\nphysics_dt = inf\n", "an infinite physics step")
    manifest_case("manifest-video-size-zero", m + "[run]\nvideo_size = [0, 480]\n", "a zero-width video")
    manifest_case(
        "manifest-heightfield-size-negative",
        m + '[world]\nterrain = [{ name = "heightfield", params = { size = [-8.0, 8.0] } }]\n',
        "a heightfield of negative size",
    )
    manifest_case("manifest-unknown-robot", m.replace('name = "a1"', 'name = "a2"'), "an unknown robot")
    manifest_case("manifest-unknown-controller", m.replace('"pd-hold"', '"pd-hld"'), "an unknown controller")
    manifest_case("manifest-unknown-terrain", m + '[world]\nterrain = [{ name = "lava" }]\n', "an unknown terrain")
    for name, size in (("inf", "[0.4, 0.4, inf]"), ("negative", "[0.4, -0.4, 0.3]"), ("zero", "[0.0, 0.4, 0.3]")):
        manifest_case(
            f"manifest-box-size-{name}",
            m + f'[world]\nterrain = [{{ name = "flat" }}, {{ name = "box", params = {{ size = {size} }} }}]\n',
            f"a box of size {size}",
        )
    manifest_case(
        "manifest-friction-negative",
        m + '[world]\nterrain = [{ name = "flat", params = { friction = -1.0 } }]\n',
        "negative friction",
    )
    manifest_case(
        "manifest-push-nan",
        MPC_MANIFEST.replace(
            "command = [0.0, 0.0, 0.0] }",
            "command = [0.0, 0.0, 0.0], pushes = [{ time = 0.1, impulse = [nan, 0.0, 0.0] }] }",
        ),
        "a push with a NaN impulse",
    )
    mpc = MPC_MANIFEST
    mpc_params = 'params = { gait = "trot" }'
    for name, params in (
        ("f-min-above-f-max", 'params = { gait = "trot", f_min = 200.0, f_max = 10.0 }'),
        ("mu-huge", 'params = { gait = "trot", mu = 1e12 }'),
        ("mu-zero", 'params = { gait = "trot", mu = 0.0 }'),
        ("weights-inf", 'params = { gait = "trot", horizon = 10, q_weights = [inf, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1] }'),
        ("horizon-zero", 'params = { gait = "trot", horizon = 0 }'),
        ("unknown-gait", 'params = { gait = "moonwalk" }'),
    ):
        manifest_case(f"mpc-{name}", mpc.replace(mpc_params, params), f"convex-mpc {name}")
    # the run folder and the command line
    case(
        "out-is-a-file",
        ["run", "{case}/m.toml", "--out", "{case}/a-file", "-q"],
        {"m.toml": m, "a-file": "x"},
        "--out on a file",
    )
    case(
        "out-unwritable",
        ["run", "{case}/m.toml", "--out", "/proc/gaitstack-out", "-q"],
        {"m.toml": m},
        "--out where nothing can be written",
    )
    case(
        "out-not-a-run-folder",
        ["run", "{case}/m.toml", "--out", "{case}", "-q"],
        {"m.toml": m},
        "--out on a folder of other files",
    )
    case(
        "manifest-is-a-folder",
        ["run", "{case}", "--out", "{out}", "-q"],
        {"m.toml": m},
        "a folder given as the manifest",
    )
    case(
        "manifest-missing", ["run", "{case}/nothing.toml", "--out", "{out}", "-q"], {"m.toml": m}, "a missing manifest"
    )
    case("manifest-dev-zero", ["validate", "/dev/zero"], {"m.toml": m}, "/dev/zero as the manifest")
    case(
        "set-without-equals",
        ["run", "{case}/m.toml", "--set", "task.params.duration", "--out", "{out}", "-q"],
        {"m.toml": m},
        "--set without =",
    )
    case(
        "set-unknown-key",
        ["run", "{case}/m.toml", "--set", "task.params.durration=1", "--out", "{out}", "-q"],
        {"m.toml": m},
        "--set on a misspelt key",
    )
    case("set-inf", ["validate", "{case}/m.toml", "--set", "task.params.duration=inf"], {"m.toml": m}, "--set to inf")


def clips() -> None:
    def retarget(case_id: str, files: dict, clip: str, note: str, skeleton: str | None = None) -> None:
        argv = ["retarget", "{case}/" + clip, "--out", "{out}/ref.npz", "--method", "joint-map"]
        if skeleton:
            argv += ["--skeleton", "{case}/" + skeleton]
        case(case_id, argv, files, note)

    b = BVH
    bvh_cases = {
        "nan": b.replace("5 90 0 0 0 0 45", "nan 90 0 0 0 0 45"),
        "inf": b.replace("5 90 0 0 0 0 45", "inf 90 0 0 0 0 45"),
        "huge": b.replace("5 90 0 0 0 0 45", "1e308 90 0 0 0 0 45"),
        "words": b.replace("5 90 0 0 0 0 45", "five 90 0 0 0 0 45"),
        "frame-time-zero": b.replace("Frame Time: 0.05", "Frame Time: 0"),
        "frame-time-negative": b.replace("Frame Time: 0.05", "Frame Time: -0.01"),
        "frame-time-nan": b.replace("Frame Time: 0.05", "Frame Time: nan"),
        "frame-time-missing": b.replace("Frame Time: 0.05\n", ""),
        "zero-frames": b.split("Frames:")[0] + "Frames: 0\nFrame Time: 0.05\n",
        "one-frame": b.split("Frames:")[0] + "Frames: 1\nFrame Time: 0.05\n0 90 0 0 0 0 0 0 0\n",
        "frame-count-high": b.replace("Frames: 3", "Frames: 30"),
        "frame-count-words": b.replace("Frames: 3", "Frames: three"),
        "unbalanced-close": b.replace("}\nMOTION", "}\n}\nMOTION"),
        "unbalanced-open": b.replace("}\nMOTION", "MOTION", 1),
        "bad-offset": b.replace("OFFSET 0 -40 0", "OFFSET 0 x", 1),
        "short-offset": b.replace("OFFSET 0 -40 0", "OFFSET 0", 1),
        "bad-channels-count": b.replace("CHANNELS 3 Zrotation", "CHANNELS three Zrotation"),
        "channels-mismatch": b.replace("CHANNELS 3 Zrotation Xrotation Yrotation", "CHANNELS 3 Zrotation Xrotation"),
        "unknown-channel": b.replace("CHANNELS 3 Zrotation", "CHANNELS 3 Wrotation"),
        "short-frame": b.replace("5 90 0 0 0 0 45 0 0", "5 90 0 0 0 0 45 0"),
        "long-frame": b.replace("5 90 0 0 0 0 45 0 0", "5 90 0 0 0 0 45 0 0 7"),
        "no-motion": b.split("MOTION")[0],
        "no-hierarchy": "MOTION" + b.split("MOTION")[1],
        "empty": "",
        "no-root": b.replace("ROOT hips", "JOINT hips"),
        "duplicate-joint": b.replace("JOINT knee", "JOINT hips"),
    }
    for name, text in bvh_cases.items():
        retarget(f"bvh-{name}", {"clip.bvh": text}, "clip.bvh", f"BVH: {name}")
    retarget("bvh-binary", {"clip.bvh": bytes(range(256)) * 8}, "clip.bvh", "BVH: binary bytes")
    retarget(
        "bvh-latin1",
        {"clip.bvh": ("# Bewegung f\xfcr Tests\n" + b).encode("latin-1")},
        "clip.bvh",
        "BVH: Latin-1 comment",
    )
    retarget("bvh-utf16", {"clip.bvh": b.encode("utf-16")}, "clip.bvh", "BVH: UTF-16")
    retarget("bvh-crlf", {"clip.bvh": b.replace("\n", "\r\n").encode()}, "clip.bvh", "BVH: Windows line ends")
    retarget("bvh-truncated", {"clip.bvh": b[: len(b) // 2]}, "clip.bvh", "BVH: cut in half")
    retarget("clip-unknown-format", {"clip.fbx": "Kaydara FBX Binary"}, "clip.fbx", "an unsupported format")
    retarget("clip-missing", {"readme.txt": "no clip here"}, "nothing.bvh", "a missing clip")
    case(
        "clip-is-a-folder",
        ["retarget", "{case}/folder.bvh", "--out", "{out}/ref.npz"],
        {"folder.bvh/x": "x"},
        "a folder named like a clip",
    )

    asf_cases = {
        "asf-bad-direction": (ASF.replace("direction 0 -1 0", "direction 0 minus 0", 1), AMC),
        "asf-short-direction": (ASF.replace("direction 0 -1 0", "direction 0", 1), AMC),
        "asf-bad-length": (ASF.replace("length 15.748031", "length long", 1), AMC),
        "asf-nan-length": (ASF.replace("length 15.748031", "length nan", 1), AMC),
        "asf-zero-units": (ASF.replace("length 1.0", "length 0"), AMC),
        "asf-bad-units": (ASF.replace("length 1.0", "length inch"), AMC),
        "asf-bad-axis": (ASF.replace("axis 0 0 0 XYZ", "axis 0 0 XYZ", 1), AMC),
        "asf-bad-orientation": (ASF.replace("orientation 0 0 0", "orientation a b c"), AMC),
        "asf-hierarchy-unknown-bone": (ASF.replace("femur tibia", "femur fibula"), AMC),
        "asf-bone-without-name": (ASF.replace("    name femur\n", ""), AMC),
        "asf-empty": ("", AMC),
        "amc-unknown-bone": (ASF, AMC.replace("tibia 0\n2", "fibula 0\n2")),
        "amc-words": (ASF, AMC.replace("femur 0 0 90", "femur 0 0 ninety")),
        "amc-nan": (ASF, AMC.replace("femur 0 0 90", "femur 0 0 nan")),
        "amc-too-few": (ASF, AMC.replace("femur 0 0 90", "femur 0 0")),
        "amc-data-before-frame": (ASF, AMC.replace(":DEGREES\n1\n", ":DEGREES\n")),
        "amc-no-frames": (ASF, ":FULLY-SPECIFIED\n:DEGREES\n"),
        "amc-one-frame": (ASF, AMC.split("2\n")[0]),
        "amc-binary": (ASF, bytes(range(256)) * 4),
    }
    for name, (asf, amc) in asf_cases.items():
        retarget(name, {"clip.asf": asf, "clip.amc": amc}, "clip.amc", f"ASF/AMC: {name}", skeleton="clip.asf")
    retarget("amc-without-asf", {"clip.amc": AMC}, "clip.amc", "AMC with no skeleton")

    character = json.dumps(CHARACTER, indent=1)
    f = [list(row) for row in DEEPMIMIC_FRAMES]

    def frames_with(k: int, j: int, v) -> list[list]:
        rows = [list(row) for row in f]
        rows[k][j] = v
        return rows

    zero_quaternion = [list(row) for row in f]
    zero_quaternion[1][8:12] = [0, 0, 0, 0]
    zero_root_quaternion = [list(row) for row in f]
    zero_root_quaternion[2][4:8] = [0, 0, 0, 0]
    deepmimic_cases = {
        "nan": deepmimic_text(frames_with(1, 2, float("nan"))),
        "inf": deepmimic_text(frames_with(1, 2, float("inf"))),
        "zero-quaternion": deepmimic_text(zero_quaternion),
        "zero-root-quaternion": deepmimic_text(zero_root_quaternion),
        "zero-dt": deepmimic_text(frames_with(0, 0, 0.0)),
        "negative-dt": deepmimic_text(frames_with(1, 0, -0.05)),
        "string-value": deepmimic_text(frames_with(1, 3, "x")),
        "short-frame": deepmimic_text([f[0], f[1][:-1], f[2]]),
        "wrong-width": deepmimic_text([row[:-1] for row in f]),
        "one-frame": deepmimic_text(f[:1]),
        "no-frames": deepmimic_text([]),
        "top-level-list": "[1, 2, 3]\n",
        "top-level-number": "42\n",
        "frames-not-a-list": '{"Loop": "wrap", "Frames": 7}\n',
        "no-frames-key": '{"Loop": "wrap"}\n',
        "unbalanced": deepmimic_text() + "}\n",
        "truncated": deepmimic_text()[:60],
        "empty": "",
    }
    for name, text in deepmimic_cases.items():
        retarget(
            f"deepmimic-{name}",
            {"walk.txt": text, "character.txt": character},
            "walk.txt",
            f"DeepMimic: {name}",
            skeleton="character.txt",
        )
    retarget(
        "deepmimic-binary",
        {"walk.txt": bytes(range(256)) * 4, "character.txt": character},
        "walk.txt",
        "DeepMimic: binary",
        skeleton="character.txt",
    )
    retarget(
        "deepmimic-bad-character",
        {"walk.txt": deepmimic_text(), "character.txt": "[]"},
        "walk.txt",
        "DeepMimic: a character that is a list",
        skeleton="character.txt",
    )
    retarget("deepmimic-character-missing", {"walk.txt": deepmimic_text()}, "walk.txt", "DeepMimic: no character file")
    retarget(
        "deepmimic-character-bad-parent",
        {"walk.txt": deepmimic_text(), "character.txt": character.replace('"Parent": 1', '"Parent": 9')},
        "walk.txt",
        "DeepMimic: a parent that is not a joint",
        skeleton="character.txt",
    )


def maps() -> None:
    room = pgm()

    def plan(case_id: str, files: dict, note: str, *extra: str) -> None:
        case(
            case_id,
            ["plan", "{case}/room.yaml", "--start", "0.5,0.5", "--goal", "1.5,1.5", "--out", "{out}", *extra],
            files,
            note,
        )

    y = MAP_YAML
    yaml_cases = {
        "resolution-word": y.replace("resolution: 0.05", "resolution: fine"),
        "resolution-nan": y.replace("resolution: 0.05", "resolution: .nan"),
        "resolution-inf": y.replace("resolution: 0.05", "resolution: .inf"),
        "resolution-zero": y.replace("resolution: 0.05", "resolution: 0"),
        "resolution-negative": y.replace("resolution: 0.05", "resolution: -0.05"),
        "resolution-missing": y.replace("resolution: 0.05\n", ""),
        "origin-word": y.replace("origin: [0.0, 0.0, 0.0]", "origin: here"),
        "origin-nan": y.replace("origin: [0.0, 0.0, 0.0]", "origin: [.nan, 0.0, 0.0]"),
        "origin-short": y.replace("origin: [0.0, 0.0, 0.0]", "origin: [0.0]"),
        "negate-word": y.replace("negate: 0", "negate: maybe"),
        "negate-two": y.replace("negate: 0", "negate: 2"),
        "threshold-list": y.replace("occupied_thresh: 0.65", "occupied_thresh: [0.65]"),
        "thresholds-swapped": y.replace("occupied_thresh: 0.65", "occupied_thresh: 0.1"),
        "threshold-above-one": y.replace("occupied_thresh: 0.65", "occupied_thresh: 1.5"),
        "mode-unknown": y + "mode: fancy\n",
        "image-missing-key": y.replace("image: room.pgm\n", ""),
        "image-absent": y.replace("room.pgm", "absent.pgm"),
        "image-absolute-elsewhere": y.replace("room.pgm", "/nonexistent/room.pgm"),
        "yaml-list": "- 1\n- 2\n",
        "yaml-syntax": y + "resolution: [\n",
        "yaml-empty": "",
        "yaml-tab-indent": y + "extra:\n\t- 1\n",
        "yaml-anchor-bomb": 'a: &a ["x","x","x","x","x","x","x","x","x"]\nb: &b [*a,*a,*a,*a,*a,*a,*a,*a,*a]\nc: &c [*b,*b,*b,*b,*b,*b,*b,*b,*b]\nd: &d [*c,*c,*c,*c,*c,*c,*c,*c,*c]\ne: &e [*d,*d,*d,*d,*d,*d,*d,*d,*d]\n'
        + y,
    }
    for name, text in yaml_cases.items():
        plan(f"map-{name}", {"room.yaml": text, "room.pgm": room}, f"map YAML: {name}")
    plan(
        "map-yaml-latin1",
        {"room.yaml": ("# Lagerhalle f\xfcr Tests\n" + y).encode("latin-1"), "room.pgm": room},
        "map YAML: Latin-1",
    )
    plan("map-yaml-binary", {"room.yaml": bytes(range(256)) * 4, "room.pgm": room}, "map YAML: binary")
    pgm_cases = {
        "pgm-empty": b"",
        "pgm-garbage": bytes(range(256)) * 4,
        "pgm-truncated": room[: len(room) // 2],
        "pgm-header-only": b"P5\n40 40\n255\n",
        "pgm-bad-size": pgm(header="P5\n-40 40\n255\n"),
        "pgm-text-named-pgm": b"this is not an image\n",
    }
    for name, data in pgm_cases.items():
        plan(f"map-{name}", {"room.yaml": y, "room.pgm": data}, f"map image: {name}")
    plan("map-scale-zero", {"room.yaml": y, "room.pgm": room}, "--scale 0", "--scale", "0")
    plan("map-scale-nan", {"room.yaml": y, "room.pgm": room}, "--scale nan", "--scale", "nan")
    plan("map-radius-inf", {"room.yaml": y, "room.pgm": room}, "--radius inf", "--radius", "inf")
    case(
        "map-start-outside",
        ["plan", "{case}/room.yaml", "--start", "50,50", "--goal", "1.5,1.5", "--out", "{out}"],
        {"room.yaml": y, "room.pgm": room},
        "a start off the map",
    )
    case(
        "map-start-word",
        ["plan", "{case}/room.yaml", "--start", "left,up", "--goal", "1.5,1.5", "--out", "{out}"],
        {"room.yaml": y, "room.pgm": room},
        "a start that is not numbers",
    )
    case(
        "map-goal-nan",
        ["plan", "{case}/room.yaml", "--start", "0.5,0.5", "--goal", "nan,1", "--out", "{out}"],
        {"room.yaml": y, "room.pgm": room},
        "a NaN goal",
    )
    case(
        "map-goal-in-wall",
        ["plan", "{case}/room.yaml", "--start", "0.5,0.5", "--goal", "0.0,0.0", "--out", "{out}"],
        {"room.yaml": y, "room.pgm": room},
        "a goal in the wall",
    )
    # the same bad maps through a manifest (terrain and task both read them)
    for name in ("resolution-nan", "origin-word", "image-absent"):
        text = NAVIGATE_MANIFEST.replace("MAP", "{case}/room.yaml")
        for command in ("validate", "run"):
            argv = [command, "{case}/m.toml"] + (["--out", "{out}", "-q"] if command == "run" else [])
            case(
                f"navigate-{name}-{command}",
                argv,
                {"room.yaml": yaml_cases[name], "room.pgm": room, "m.toml": text},
                f"navigate: map {name}",
                manifest_paths=True,
            )


def primitives() -> None:
    """Broken copies of the packaged aliengo trot (its policy.onnx is copied in at test time)."""
    meta = {"broken": True}
    recipes = {
        "primitive-missing-onnx": {"primitive.json": "FROM_LIBRARY"},
        "primitive-empty-onnx": {"policy.onnx": b"", "primitive.json": "FROM_LIBRARY"},
        "primitive-garbage-onnx": {"policy.onnx": b"\x00\xff" * 100, "primitive.json": "FROM_LIBRARY"},
        "primitive-text-onnx": {"policy.onnx": "not a model\n", "primitive.json": "FROM_LIBRARY"},
        "primitive-bad-json": {"policy.onnx": "FROM_LIBRARY", "primitive.json": '{"name": "x",'},
        "primitive-empty-json": {"policy.onnx": "FROM_LIBRARY", "primitive.json": ""},
        "primitive-latin1-json": {
            "policy.onnx": "FROM_LIBRARY",
            "primitive.json": '{"name": "Sch\xfctt"}'.encode("latin-1"),
        },
        "primitive-json-list": {"policy.onnx": "FROM_LIBRARY", "primitive.json": "[1, 2]"},
        "primitive-missing-json": {"policy.onnx": "FROM_LIBRARY"},
        "primitive-json-other-robot": {"policy.onnx": "FROM_LIBRARY", "primitive.json": "EDIT:robot=a1"},
        "primitive-json-without-action": {"policy.onnx": "FROM_LIBRARY", "primitive.json": "EDIT:-action"},
        "primitive-json-control-dt-word": {"policy.onnx": "FROM_LIBRARY", "primitive.json": "EDIT:control_dt=fast"},
        "primitive-json-control-dt-nan": {"policy.onnx": "FROM_LIBRARY", "primitive.json": "EDIT:control_dt=NaN"},
        "primitive-json-observation-unknown": {
            "policy.onnx": "FROM_LIBRARY",
            "primitive.json": "EDIT:observation=telepathy",
        },
    }
    del meta
    for name, files in recipes.items():
        placeholders = {
            k: v for k, v in files.items() if isinstance(v, str) and (v == "FROM_LIBRARY" or v.startswith("EDIT:"))
        }
        real = {f"prim/{k}": v for k, v in files.items() if k not in placeholders}
        real["m.toml"] = PRIMITIVE_MANIFEST.replace("FOLDER", "{case}/prim")
        for command in ("run", "eval", "validate"):
            argv = [command, "{case}/m.toml"]
            argv += {"run": ["--out", "{out}", "-q"], "eval": ["--out", "{out}", "--episodes", "1"], "validate": []}[
                command
            ]
            case(
                f"{name}-{command}",
                argv,
                dict(real),
                f"primitive folder: {name}",
                primitive_from="aliengo-trot-gated",
                primitive_files=placeholders,
                manifest_paths=True,
            )
    case(
        "primitive-folder-missing",
        ["run", "{case}/m.toml", "--out", "{out}", "-q"],
        {"m.toml": PRIMITIVE_MANIFEST.replace("FOLDER", "{case}/nothing")},
        "a primitive folder that does not exist",
        manifest_paths=True,
    )


TESTBOT_XML = textwrap.dedent("""\
    <mujoco model="corpusbot">
      <worldbody>
        <body name="base" pos="0 0 0.3">
          <freejoint/>
          <geom type="box" size="0.2 0.1 0.05" mass="5"/>
          <body name="leg" pos="0 0 -0.05">
            <joint name="hip" type="hinge" axis="0 1 0" range="-1 1"/>
            <geom type="capsule" fromto="0 0 0 0 0 -0.2" size="0.02" mass="0.5"/>
          </body>
        </body>
      </worldbody>
      <actuator>
        <motor name="hip" joint="hip" ctrlrange="-20 20"/>
      </actuator>
    </mujoco>
    """)

ROBOT_TOML = textwrap.dedent("""\
    name = "corpusbot"
    mjcf = "corpusbot.xml"
    summary = "a one-legged box of the broken-input corpus"
    base_body = "base"
    nominal_base_height = 0.3
    leg_length = 0.2
    [joint_groups]
    legs = ["hip"]
    [feet]
    [poses]
    stand = { legs = [0.0] }
    [pd]
    kp = 20.0
    kd = 0.5
    [torque_limits]
    legs = [20.0]
    [fall]
    min_base_height = 0.05
    max_tilt = 1.5
    """)


def robots() -> None:
    robot_manifest = MANIFEST.replace('"a1"', '"corpusbot"')
    r = ROBOT_TOML
    robot_cases = {
        "robot-kp-nan": {"robot.toml": r.replace("kp = 20.0", "kp = nan")},
        "robot-kp-negative": {"robot.toml": r.replace("kp = 20.0", "kp = -20.0")},
        "robot-kd-inf": {"robot.toml": r.replace("kd = 0.5", "kd = inf")},
        "robot-pose-nan": {"robot.toml": r.replace("stand = { legs = [0.0] }", "stand = { legs = [nan] }")},
        "robot-pose-wrong-length": {
            "robot.toml": r.replace("stand = { legs = [0.0] }", "stand = { legs = [0.0, 1.0] }")
        },
        "robot-no-stand": {"robot.toml": r.replace("stand = ", "sit = ")},
        "robot-unknown-joint": {"robot.toml": r.replace('legs = ["hip"]', 'legs = ["knee"]')},
        "robot-toml-syntax": {"robot.toml": r.replace("kp = 20.0", "kp = ")},
        "robot-toml-binary": {"robot.toml": bytes(range(256)) * 2},
        "robot-toml-missing": {},
        "robot-mjcf-missing": {"robot.toml": r.replace("corpusbot.xml", "absent.xml")},
        "robot-mjcf-broken": {"robot.toml": r, "corpusbot.xml": TESTBOT_XML[:120]},
        "robot-mjcf-binary": {"robot.toml": r, "corpusbot.xml": bytes(range(256)) * 2},
        "robot-mjcf-bad-mass": {"robot.toml": r, "corpusbot.xml": TESTBOT_XML.replace('mass="5"', 'mass="-5"')},
        "robot-base-body-unknown": {"robot.toml": r.replace('base_body = "base"', 'base_body = "torso"')},
    }
    for name, files in robot_cases.items():
        files = {f"robot/{k}": v for k, v in files.items()}
        files.setdefault("robot/corpusbot.xml", TESTBOT_XML)
        files["robot/README.md"] = "# corpusbot\nA broken robot folder of the broken-input corpus.\n"
        files["m.toml"] = robot_manifest
        for command in ("run", "validate"):
            argv = [command, "{case}/m.toml"] + (["--out", "{out}", "-q"] if command == "run" else [])
            case(f"{name}-{command}", argv, files, f"robot: {name}", robot_folder="robot", robot_name="corpusbot")


def main() -> None:
    if CASES.exists():
        shutil.rmtree(CASES)
    manifests()
    clips()
    maps()
    primitives()
    robots()
    ids = [c["id"] for c in cases]
    assert len(ids) == len(set(ids)), "case ids must be unique"
    buffer = io.StringIO()
    json.dump(cases, buffer, indent=1)
    (HERE / "cases.json").write_text(buffer.getvalue() + "\n")
    print(f"{len(cases)} cases in {CASES}")


if __name__ == "__main__":
    main()
