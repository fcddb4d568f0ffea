#!/usr/bin/env python3
"""Checks docs/scene.schema.json and the example scenes in docs/examples/.

Usage: python3 tests/check_scene_schema.py REPOSITORY_ROOT

1. The schema itself is a valid JSON Schema (Draft 2020-12).
2. Every docs/examples/*.scene.json is valid against it (one line per file).
3. Deliberately broken scenes, built here from the minimal example, are rejected: an unknown key,
   a wrong type, missing objects, a sample rate outside its enum, and a few more the C++ reader
   (synthesis/scene.cpp) refuses. A schema that accepted them could not fail this test.

Exit status 0 when all of this holds, 1 otherwise (each problem is named). Needs Debian's
python3-jsonschema.
"""
import copy
import glob
import json
import os
import sys

try:
    import jsonschema
except ImportError:
    print("check_scene_schema: python3-jsonschema is missing (apt-get install -y python3-jsonschema)")
    sys.exit(1)


def broken_scenes(minimal):
    """(description, scene) pairs that the schema must reject."""
    cases = []

    def case(what, edit):
        s = copy.deepcopy(minimal)
        edit(s)
        cases.append((what, s))

    case("unknown root key 'listner'", lambda s: s.update(listner={"position": [0, 0, 1]}))
    case("unknown object key 'colour'", lambda s: s["objects"][0].update(colour="red"))
    case("wrong type: duration as a string", lambda s: s.update(duration="3 s"))
    case("wrong type: thickness as a string", lambda s: s["objects"][0].update(thickness="0.5 mm"))
    case("missing objects", lambda s: s.pop("objects"))
    case("empty objects", lambda s: s.update(objects=[]))
    case("sample_rate 22050 (not 44100, 48000 or 96000)", lambda s: s.update(sample_rate=22050))
    case("neither impacts nor drops", lambda s: s.pop("impacts"))
    case("both listener and listeners", lambda s: s.update(listener={"position": [0, -1, 0]}))
    case("three listeners", lambda s: s.update(listeners=[{"position": [0, -1, 0]}] * 3))
    case("shell without thickness", lambda s: s["objects"][0].pop("thickness"))
    case("thickness in millimetres (0.5)", lambda s: s["objects"][0].update(thickness=0.5))
    case("mesh and modes together", lambda s: s["objects"][0].update(modes="can.modes.h5"))
    case("unknown generator parameter", lambda s: s["objects"][0]["mesh"].update(depth=0.05))
    case("impact with vertex and position", lambda s: s["impacts"][0].update(vertex=3))
    case("impact with speed and impulse", lambda s: s["impacts"][0].update(impulse=0.01))
    case("negative impact time", lambda s: s["impacts"][0].update(time=-0.1))
    case("effects.nonlinear 'yes'", lambda s: s["objects"][0].update(effects={"nonlinear": "yes"}))
    case("solid with a thickness", lambda s: s["objects"][0].update(kind="solid"))
    case("v1 object with a pose", lambda s: s.update(objects=[{"name": "can", "modes": "can.modes.h5",
                                                                "pose": {"position": [0, 0, 0]}}]))
    return cases


def main():
    if len(sys.argv) != 2:
        print("usage: check_scene_schema.py REPOSITORY_ROOT")
        return 1
    root = sys.argv[1]
    failures = []
    schema_path = os.path.join(root, "docs", "scene.schema.json")
    try:
        with open(schema_path, encoding="utf-8") as f:
            schema = json.load(f)
        jsonschema.Draft202012Validator.check_schema(schema)
        print(f"ok      {schema_path}: a valid Draft 2020-12 schema")
    except (OSError, ValueError, jsonschema.exceptions.SchemaError) as e:
        print(f"FAILED  {schema_path}: {e}")
        return 1
    validator = jsonschema.Draft202012Validator(schema)

    examples = sorted(glob.glob(os.path.join(root, "docs", "examples", "*.scene.json")))
    if not examples:
        failures.append("no docs/examples/*.scene.json found")
    minimal = None
    for path in examples:
        name = os.path.relpath(path, root)
        try:
            with open(path, encoding="utf-8") as f:
                scene = json.load(f)
        except (OSError, ValueError) as e:
            print(f"FAILED  {name}: not readable JSON ({e})")
            failures.append(name)
            continue
        errors = sorted(validator.iter_errors(scene), key=lambda e: list(e.absolute_path))
        if errors:
            e = errors[0]
            where = "/" + "/".join(str(p) for p in e.absolute_path)
            print(f"FAILED  {name}: {where}: {e.message}")
            failures.append(name)
        else:
            print(f"ok      {name}")
        if os.path.basename(path) == "minimal.scene.json":
            minimal = scene

    if minimal is None:
        failures.append("docs/examples/minimal.scene.json is missing: the broken scenes are built from it")
    else:
        for what, scene in broken_scenes(minimal):
            if validator.is_valid(scene):
                print(f"FAILED  broken scene accepted: {what}")
                failures.append(f"broken scene accepted: {what}")
            else:
                print(f"ok      broken scene rejected: {what}")

    if failures:
        print(f"check_scene_schema: {len(failures)} problem(s): " + "; ".join(failures))
        return 1
    print("check_scene_schema: all checks passed")
    return 0


if __name__ == "__main__":
    sys.exit(main())
