"""The site simulates a robot on its real model (issue 13): a robot document whose SRDL names its URDF
(``core:urdfModel``, as ``urdf2srdl`` writes it; the demo robots do) runs on that URDF from the corpus'
robots folder, meshes and all; the simulation page says which model ran, and the live view gets the
real robot's links. A simulate request may ask for the faster stand-in ("box"); a name the corpus does
not have falls back to the stand-in, and says so; an unknown model is refused."""

from __future__ import annotations

import base64
import re

import pytest
import umsgpack
from django.urls import reverse

from roboearth_web.knowledge.corpus import robots_dir
from roboearth_web.planning.services import (
    PlanRequestError,
    plan_run_create,
    simulation_job_create,
    simulation_robot,
    simulation_run_create,
)
from tests.paper import COB, KB, TASK, WORLD

pytestmark = pytest.mark.django_db(transaction=True)  # on_commit runs at once, as in a request
TO_BED = {"toLocation": KB + "paper-world.owl#bed1-top"}


@pytest.fixture
def cob_run(paper_documents, owner):
    run = plan_run_create(task_iri=TASK, robot_iri=COB, environment_iri=WORLD, params=TO_BED, user=owner)
    assert run.executable
    return run


class Collected:
    """What a live viewer receives (the scene, the frames), kept for the test."""

    def __init__(self) -> None:
        self.scenes: list[list[bytes]] = []
        self.frames: list[dict] = []

    def callbacks(self) -> dict:
        return {"scene_callback": self.scenes.append, "frame_callback": self.frames.append, "frame_rate": 10.0}

    def close(self) -> None:
        pass


def test_the_demo_robot_names_its_urdf_and_runs_on_it(cob_run):
    urdf = robots_dir() / "cob3-4" / "cob3-4.urdf"
    assert simulation_robot(cob_run, "urdf") == urdf
    assert simulation_robot(cob_run, "box") == "cob3-4-robot1"
    with pytest.raises(PlanRequestError, match="model must be one of urdf, box"):
        simulation_robot(cob_run, "gazebo")


def test_a_simulation_on_the_real_model_says_so_and_streams_its_links(cob_run, owner, client):
    live = Collected()
    sim = simulation_run_create(plan_run=cob_run, user=owner, model="urdf", live=live)
    assert sim.success, sim.report.get("failed_step")
    assert sim.report["model"] == "cob3-4 from cob3-4.urdf (its own links and meshes)"
    # the live view gets the real robot: its laser scanner links (the stand-in has none), its base
    (scene,) = live.scenes
    paths = {umsgpack.unpackb(c).get("path", "") for c in scene}
    assert any(p.endswith("/cob3-4/base_laser_front_link") for p in paths)
    assert live.frames and all("cob3-4/base" in f["poses"] for f in live.frames[:3])
    client.force_login(owner)
    page = client.get(reverse("planning:simulation-detail", args=[sim.pk])).content.decode()
    assert '<dd id="sim-model">cob3-4 from cob3-4.urdf (its own links and meshes)</dd>' in page
    # the replay shows the real model too: its scene commands (msgpack, base64 in the page) place the laser scanner
    block = sim.replay_html.split("var commands = [", 1)[1].split("];", 1)[0]
    commands = [umsgpack.unpackb(base64.b64decode(c)) for c in re.findall(r'"([A-Za-z0-9+/=]+)"', block)]
    assert any(str(c.get("path", "")).endswith("/cob3-4/base_laser_front_link") for c in commands)


def test_the_stand_in_is_asked_for_or_taken_when_the_corpus_lacks_the_urdf(cob_run, owner, tmp_path, monkeypatch):
    sim = simulation_run_create(plan_run=cob_run, user=owner, model="box")
    assert sim.success and "from cob3-4.urdf" not in sim.report["model"]
    # a corpus whose robots folder does not have the URDF the document names: the stand-in, by name
    monkeypatch.setattr("roboearth_web.knowledge.corpus.robots_dir", lambda: tmp_path)
    assert simulation_robot(cob_run, "urdf") == "cob3-4-robot1"


def test_the_simulate_form_and_the_api_pass_the_model_and_refuse_others(cob_run, owner, client):
    client.force_login(owner)
    page = client.get(reverse("planning:run-detail", args=[cob_run.pk])).content.decode()
    assert 'name="model"' in page and 'value="urdf"' in page and 'value="box"' in page
    job = simulation_job_create(plan_run=cob_run, user=owner, model="urdf")
    assert job.params["model"] == "urdf"
    with pytest.raises(PlanRequestError, match="model must be one of"):
        simulation_job_create(plan_run=cob_run, user=owner, model="gazebo")
    answer = client.post(
        reverse("api:plan-simulate", args=[cob_run.pk]), {"model": "gazebo"}, content_type="application/json"
    )
    assert answer.status_code == 400 and "model" in answer.json()
    answer = client.post(
        reverse("api:plan-simulate", args=[cob_run.pk]), {"model": "box"}, content_type="application/json"
    )
    assert answer.status_code == 202, answer.content
    from roboearth_web.jobs.models import Job

    assert Job.objects.get(pk=answer.json()["id"]).params["model"] == "box"
