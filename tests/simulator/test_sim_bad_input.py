"""Bad input on the simulator's command line: one clear message naming the file (and the line where there
is one), exit status 3 as ``python -m planner`` has it, never a traceback, and nothing simulated.

Hostile XML (nested entities, an external entity or DTD) goes through the project's one safe parser, for
the semantic map and for an SRDL description alike: before, ``--environment billion-laughs.owl`` ran past
120 s and an external entity was read from disk."""

from __future__ import annotations

import json
import re
import subprocess
import sys
from pathlib import Path

import pytest
import rdflib

from simulator.cli import EXIT_BAD_INPUT, main
from simulator.errors import SemanticMapError
from simulator.kinematic_chains import robot_structure
from simulator.semantic_map import read_semantic_map
from simulator.srdl import CORE
from simulator.urdf_model import read_urdf

REPO = Path(__file__).resolve().parents[2]
PLAN = REPO / "tests" / "simulator" / "data" / "amigo-paper-plan.json"
RDF_HEAD = (
    '<rdf:RDF xmlns:rdf="http://www.w3.org/1999/02/22-rdf-syntax-ns#" '
    'xmlns:rdfs="http://www.w3.org/2000/01/rdf-schema#">'
)
LAUGHS = "\n".join(
    f' <!ENTITY lol{i} "{("&lol" + str(i - 1) + ";") * 10}">' if i else ' <!ENTITY lol0 "lol">' for i in range(10)
)
HOSTILE = {
    "billion-laughs": f'<?xml version="1.0"?>\n<!DOCTYPE rdf:RDF [\n{LAUGHS}\n]>\n{RDF_HEAD}\n'
    '<rdf:Description rdf:about="http://example.org/x"><rdfs:label>&lol9;</rdfs:label></rdf:Description>\n'
    "</rdf:RDF>\n",
    # quadratic blowup with nested internal entities: 15 s of CPU under plain rdflib
    "nested-entities": '<?xml version="1.0"?>\n<!DOCTYPE rdf:RDF [\n <!ENTITY a "' + "a" * 80 + '">\n'
    ' <!ENTITY b "' + "&a;" * 28 + '">\n <!ENTITY c "' + "&b;" * 28 + '">\n]>\n' + RDF_HEAD + "\n"
    '<rdf:Description rdf:about="http://example.org/x">\n<rdfs:comment>' + "&c;" * 23 + "</rdfs:comment>\n"
    "</rdf:Description></rdf:RDF>\n",
    "external-entity": '<?xml version="1.0"?>\n<!DOCTYPE rdf:RDF [<!ENTITY secret SYSTEM "SECRET_URI">]>\n'
    + RDF_HEAD
    + '\n<rdf:Description rdf:about="http://example.org/x"><rdfs:label>&secret;</rdfs:label>\n'
    "</rdf:Description></rdf:RDF>\n",
    "external-dtd": '<?xml version="1.0"?>\n<!DOCTYPE rdf:RDF SYSTEM "http://attacker.example/evil.dtd">\n'
    + RDF_HEAD
    + '\n<rdf:Description rdf:about="http://example.org/x"/></rdf:RDF>\n',
}
WHY = {
    "billion-laughs": "nested entities are refused",
    "nested-entities": "nested entities are refused",
    "external-entity": "external entities are never read",
    "external-dtd": "external DTDs are never fetched",
}


def hostile_file(tmp_path: Path, attack: str) -> tuple[Path, str]:
    """The attack as an ``.owl`` file, and a secret the external entity points at (never to be read)."""
    secret = tmp_path / "secret.txt"
    secret.write_text("TOP-SECRET-TOKEN")
    path = tmp_path / f"{attack}.owl"
    path.write_text(HOSTILE[attack].replace("SECRET_URI", secret.as_uri()))
    return path, "TOP-SECRET-TOKEN"


def run(capsys: pytest.CaptureFixture[str], *args: str) -> tuple[int, str, str]:
    """``python -m simulator ARGS`` in this process: an uncaught exception fails the test."""
    try:
        code = main(list(args))
    except SystemExit as exc:  # argparse's usage errors
        code = int(exc.code or 0)
    out, err = capsys.readouterr()
    return code, out, err


def located(path: Path) -> str:
    """A message that starts with the file and its line: ``FILE:LINE[:COLUMN]: ``."""
    return re.escape(str(path)) + r":\d+(:\d+)?: "


@pytest.mark.parametrize("attack", sorted(HOSTILE))
def test_hostile_environment_is_refused_by_the_command_line(attack, tmp_path):
    path, secret = hostile_file(tmp_path, attack)
    done = subprocess.run(
        [sys.executable, "-m", "simulator", "run", "--environment", str(path), "--robot", "amigo", "--plan", str(PLAN)],
        cwd=REPO,
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert done.returncode == EXIT_BAD_INPUT, done.stderr
    assert re.search(located(path) + "cannot read the semantic map", done.stderr), done.stderr
    assert "unsafe XML refused" in done.stderr and WHY[attack] in done.stderr
    assert "Traceback" not in done.stderr and secret not in done.stdout + done.stderr


@pytest.mark.parametrize("attack", sorted(HOSTILE))
def test_hostile_srdl_given_as_robot_is_refused(attack, tmp_path, paper_world, capsys):
    path, secret = hostile_file(tmp_path, attack)
    code, out, err = run(capsys, "run", "--environment", str(paper_world), "--robot", str(path), "--plan", str(PLAN))
    assert code == EXIT_BAD_INPUT
    assert re.search(located(path) + "cannot read the SRDL description", err), err
    assert WHY[attack] in err and secret not in out + err


def test_the_semantic_map_reader_itself_refuses_hostile_xml(tmp_path):
    path, _ = hostile_file(tmp_path, "nested-entities")
    with pytest.raises(SemanticMapError, match="nested entities are refused"):
        read_semantic_map(path)


def test_missing_and_non_owl_environments_are_bad_input(tmp_path, capsys):
    code, _, err = run(
        capsys, "run", "--environment", str(tmp_path / "nope.owl"), "--robot", "amigo", "--plan", str(PLAN)
    )
    assert code == EXIT_BAD_INPUT and "nope.owl: semantic map file not found" in err
    text = tmp_path / "notes.owl"
    text.write_text("Remember to buy milk.\n")
    code, _, err = run(capsys, "run", "--environment", str(text), "--robot", "amigo", "--plan", str(PLAN))
    assert code == EXIT_BAD_INPUT and re.search(located(text) + "cannot read the semantic map", err), err
    image = tmp_path / "map.owl"
    image.write_bytes(b"\x89PNG\r\n\x1a\n\x00\x00\x00\rIHDR\x00\x00\x02\x00")
    code, _, err = run(capsys, "run", "--environment", str(image), "--robot", "amigo", "--plan", str(PLAN))
    assert code == EXIT_BAD_INPUT and re.search(re.escape(str(image)) + r"(:\d+)*: cannot read the semantic map", err)


def test_an_owl_file_that_is_no_semantic_map_is_bad_input(repo, capsys):
    robot = repo / "fixtures" / "robots" / "amigo.owl"
    code, _, err = run(capsys, "run", "--environment", str(robot), "--robot", "amigo", "--plan", str(PLAN))
    assert code == EXIT_BAD_INPUT and "is not a region" in err


def test_a_non_finite_pose_is_an_error_that_names_the_object(tmp_path):
    ttl = tmp_path / "map.ttl"
    ttl.write_text(
        "@prefix k: <http://ias.cs.tum.edu/kb/knowrob.owl#> .\n@prefix w: <http://example.org/w#> .\n"
        "@prefix xsd: <http://www.w3.org/2001/XMLSchema#> .\n"
        "w:cup a k:Cup . w:p a k:SemanticMapPerception ; k:objectActedOn w:cup ; k:eventOccursAt w:m .\n"
        'w:m a k:RotationMatrix3D ; k:m00 "NaN"^^xsd:float .\n'
    )
    with pytest.raises(SemanticMapError, match=r"pose .* of cup, m00: nan is not a finite number"):
        read_semantic_map(ttl)


@pytest.mark.parametrize(
    "content, message",
    [
        (b"\x00\x01\xfe\xff binary", "not a text file"),
        (b"Dear robot, please fetch me a drink.\n", "not a plan (JSON or SHOP's notation)"),
        (b'{"plans": [{"steps": [["!move-to", "amigo-robot1"]]', "line 1: invalid JSON"),
        (b'{"plans": 5}', '"plans" is 5; expected a list of plans'),
        (b'[{"name": "!grasp", "args": 5}]', "step 1 is {'args': 5, 'name': '!grasp'}"),
        (b"[" * 100_000 + b"]" * 100_000, "nests lists or objects too deeply"),
        (b"", "the plan file is empty"),
    ],
    ids=["binary", "prose", "broken-json", "plans-not-a-list", "args-not-a-list", "deep-json", "empty"],
)
def test_a_plan_file_that_is_not_a_plan_is_bad_input(content, message, tmp_path, paper_world, capsys):
    plan = tmp_path / "plan.txt"
    plan.write_bytes(content)
    code, _, err = run(capsys, "run", "--environment", str(paper_world), "--robot", "amigo", "--plan", str(plan))
    assert code == EXIT_BAD_INPUT and str(plan) in err and message in err, err


def test_a_deeply_nested_shop_plan_is_bad_input(tmp_path, paper_world):
    plan = tmp_path / "plan.shop"
    plan.write_text("(" * 100_000 + "(!park-arm amigo-arm-left) 1.0" + ")" * 100_000)
    done = subprocess.run(
        [sys.executable, "-m", "simulator", "run", "--environment", str(paper_world), "--robot", "amigo"]
        + ["--plan", str(plan)],
        cwd=REPO,
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert done.returncode == EXIT_BAD_INPUT, done.stderr
    assert str(plan) in done.stderr and "Traceback" not in done.stderr


def test_a_utf16_plan_file_with_a_byte_order_mark_is_read(tmp_path, paper_world, capsys):
    plan = tmp_path / "plan.json"
    plan.write_bytes(json.dumps([["!frobnicate", "amigo-arm-left"]]).encode("utf-16"))
    code, _, err = run(capsys, "run", "--environment", str(paper_world), "--robot", "amigo", "--plan", str(plan))
    assert code == EXIT_BAD_INPUT and "unknown operator !frobnicate" in err  # read, then refused for its content


def test_an_srdl_that_names_no_arm_of_the_robot_is_bad_input(repo, tmp_path, paper_world, capsys):
    srdl = rdflib.Graph().parse(repo / "fixtures" / "robots" / "amigo.owl", format="xml")
    srdl.remove((None, rdflib.RDF.type, CORE.Arm))  # an SRDL written before arms were typed core:Arm
    stale = tmp_path / "amigo-stale.owl"
    srdl.serialize(stale, format="xml")
    code, _, err = run(capsys, "run", "--environment", str(paper_world), "--robot", str(stale), "--plan", str(PLAN))
    assert code == EXIT_BAD_INPUT
    assert f"{stale}: describes amigo-robot1 but not its arm(s) amigo-arm-left, amigo-arm-right" in err


def test_knowrobs_own_amigo_srdl_is_no_simulated_platform(corpus, paper_world, capsys):
    knowrob = corpus / "owl" / "flavoi_roboearth__re_ontology_owl_amigo.owl"
    code, _, err = run(capsys, "run", "--environment", str(paper_world), "--robot", str(knowrob), "--plan", str(PLAN))
    assert code == EXIT_BAD_INPUT
    assert "no robot individual of a simulated platform (found amigorobot1; expected one of" in err


def test_usage_errors_and_an_unwritable_replay_are_bad_input_before_anything_runs(tmp_path, paper_world, capsys):
    base = ["run", "--environment", str(paper_world), "--robot", "amigo", "--plan", str(PLAN)]
    code, _, err = run(capsys, *base, "--time-limit", "soon")
    assert code == EXIT_BAD_INPUT and "'soon' is not a number of seconds" in err
    code, _, err = run(capsys, "run", "--robot", "amigo")
    assert code == EXIT_BAD_INPUT and "required" in err
    code, out, err = run(capsys, *base, "--record", str(tmp_path / "no-such-folder" / "r.html"))
    assert code == EXIT_BAD_INPUT and "no-such-folder does not exist; cannot write the replay there" in err
    assert out == "" and "step 1 of" not in err  # refused before the first step


@pytest.mark.parametrize(
    "urdf, message",
    [
        (
            '<robot name="x"><link name="a"/><link name="b"/><joint name="j" type="revolute"><parent link="a"/>'
            '<child link="b"/><limit lower="abc" upper="1"/></joint></robot>',
            "joint 'j': <limit lower='abc'> is not a number",
        ),
        (
            '<robot name="x"><link name="a"/><link name="b"/><joint name="j" type="fixed"><parent link="a"/>'
            '<child link="b"/></joint><joint name="k" type="fixed"><parent link="b"/><child link="a"/></joint></robot>',
            "exactly one root link",
        ),
        ('<robot name="x"><link/></robot>', 'a <link> has no name="..."'),
        (
            '<robot name="x"><link name="a"/><link name="b"/><joint name="j" type="hinge"><parent link="a"/>'
            '<child link="b"/></joint></robot>',
            "joint 'j' has type 'hinge'",
        ),
    ],
    ids=["bad-limit", "loop", "unnamed-link", "unknown-joint-type"],
)
def test_urdf2srdl_refuses_a_urdf_that_is_not_a_tree_of_named_parts(urdf, message, tmp_path, capsys):
    path = tmp_path / "robot.urdf"
    path.write_text(urdf)
    code, _, err = run(capsys, "urdf2srdl", str(path), "-o", str(tmp_path / "robot.owl"))
    assert code == EXIT_BAD_INPUT and f"{path}: " in err and message in err, err


def test_urdf2srdl_refuses_an_output_folder_that_does_not_exist(repo, tmp_path, capsys):
    out = tmp_path / "missing" / "amigo.owl"
    code, _, err = run(capsys, "urdf2srdl", str(repo / "simulator" / "models" / "amigo.urdf"), "-o", str(out))
    assert code == EXIT_BAD_INPUT and f"{out}: folder {out.parent} does not exist" in err


def test_a_long_serial_chain_is_read_without_recursion(tmp_path):
    """Arm inference walks the tree iteratively: a 3000-link chain (recursion stopped at ~1000 before)."""
    n = 3000
    links = "".join(f'<link name="l{i}"/>' for i in range(n + 1))
    joints = "".join(
        f'<joint name="j{i}" type="revolute"><parent link="l{i}"/><child link="l{i + 1}"/>'
        '<limit lower="-1" upper="1"/></joint>'
        for i in range(n)
    )
    path = tmp_path / "snake.urdf"
    path.write_text(f'<robot name="snake">{links}{joints}</robot>')
    (arm,) = robot_structure(read_urdf(path)).arms
    assert (arm.base_link, arm.tip_link, len(arm.joints)) == ("l0", f"l{n}", n)
