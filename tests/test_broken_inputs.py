"""The corpus of broken inputs (``tests/broken_inputs``, written by its ``make_corpus.py``): every case,
run through the CLI as a user types it, exits 0 or 2 with one paragraph and no traceback, and a case
that exits 0 writes nothing non-finite."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import numpy as np
import pytest

CORPUS = Path(__file__).resolve().parent / "broken_inputs"
CASES = json.loads((CORPUS / "cases.json").read_text())


def test_the_corpus_is_what_its_generator_writes(tmp_path, monkeypatch):
    """cases.json and the case folders are the generator's output (edit make_corpus.py, not the files)."""
    import importlib.util

    spec = importlib.util.spec_from_file_location("make_corpus", CORPUS / "make_corpus.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    monkeypatch.setattr(module, "HERE", tmp_path)
    monkeypatch.setattr(module, "CASES", tmp_path / "cases")
    module.main()
    assert (tmp_path / "cases.json").read_text() == (CORPUS / "cases.json").read_text()
    written = sorted(p.relative_to(tmp_path / "cases") for p in (tmp_path / "cases").rglob("*") if p.is_file())
    committed = sorted(p.relative_to(CORPUS / "cases") for p in (CORPUS / "cases").rglob("*") if p.is_file())
    assert written == committed
    for rel in written:
        assert (tmp_path / "cases" / rel).read_bytes() == (CORPUS / "cases" / rel).read_bytes(), rel
    assert len(CASES) >= 157


def _prepare(spec: dict, tmp_path: Path) -> tuple[Path, Path]:
    """A copy of the case's folder in ``tmp_path`` (cases never write into the repository), with
    ``{case}`` in its manifests pointing at the copy and a primitive's missing files taken from the
    packaged library entry; returns (case folder, out folder)."""
    folder = tmp_path / "case"
    shutil.copytree(CORPUS / "cases" / spec["id"], folder)
    if spec.get("manifest_paths"):
        for manifest in folder.glob("*.toml"):
            manifest.write_text(manifest.read_text().replace("{case}", str(folder)))
    if "primitive_from" in spec:
        from gaitstack_primitives.gait_library import find_primitive

        source = find_primitive(spec["primitive_from"]).folder
        (folder / "prim").mkdir(exist_ok=True)
        for name, how in spec["primitive_files"].items():
            if how == "FROM_LIBRARY":
                shutil.copy(source / name, folder / "prim" / name)
            else:  # EDIT:key=value or EDIT:-key, applied to the library's primitive.json
                meta = json.loads((source / name).read_text())
                edit = how.removeprefix("EDIT:")
                if edit.startswith("-"):
                    meta.pop(edit[1:])
                else:
                    key, value = edit.split("=", 1)
                    meta[key] = float(value) if value == "NaN" else value
                (folder / "prim" / name).write_text(json.dumps(meta))
    return folder, tmp_path / "out"


def _assert_finite_outputs(out: Path) -> None:
    for path in out.rglob("*") if out.exists() else []:
        if path.suffix == ".json":
            text = path.read_text()
            assert "NaN" not in text and "Infinity" not in text, path
        elif path.suffix == ".npz":
            with np.load(path) as data:
                for key in data.files:
                    if np.issubdtype(data[key].dtype, np.floating):
                        assert np.all(np.isfinite(data[key])), (path, key)


@pytest.mark.parametrize("spec", CASES, ids=[c["id"] for c in CASES])
def test_broken_input_is_refused_in_one_paragraph(spec, tmp_path, capsys, gaitstack_register_plugin):
    import gaitstack
    from gaitstack.cli import main

    folder, out = _prepare(spec, tmp_path)
    if spec["argv"][0] in ("retarget", "plan"):
        out.mkdir()
    if "robot_folder" in spec:
        robot = folder / spec["robot_folder"]

        class CorpusRobot:
            @gaitstack.hookimpl
            def gaitstack_robots(self):
                yield gaitstack.RobotSpec(spec["robot_name"], "broken-input corpus robot", robot)

        gaitstack_register_plugin(CorpusRobot(), "corpus-robot")
    argv = [a.replace("{case}", str(folder)).replace("{out}", str(out)) for a in spec["argv"]]
    code = main(argv)
    captured = capsys.readouterr()
    err = captured.err.strip()
    assert "Traceback" not in captured.out + captured.err, f"{spec['note']}\n{captured.err[-3000:]}"
    assert code in (0, 2), f"{spec['note']}: exit {code}\n{err[-2000:]}"
    if code == 2:
        message = err[err.rfind("error:") :] if "error:" in err else err
        assert message.startswith("error:"), f"{spec['note']}: {err[-2000:]}"
        assert "\n\n" not in message, f"{spec['note']}: more than one paragraph:\n{message}"
        assert len(message) < 1500, f"{spec['note']}: a paragraph of {len(message)} characters"
    else:
        _assert_finite_outputs(out)
