"""Factories for tests of every area: users, and documents made through the real services
(so a factory-made document has revisions, entities and imports exactly like an uploaded one)."""

from __future__ import annotations

import factory
from django.contrib.auth import get_user_model

SRDL_CAP = "http://ias.cs.tum.edu/kb/srdl2-cap.owl#"

# A small SRDL-style robot description, as KnowRob writes them (Turtle here for brevity).
ROBOT_TTL = """@prefix owl: <http://www.w3.org/2002/07/owl#> .
@prefix rdfs: <http://www.w3.org/2000/01/rdf-schema#> .
@prefix srdl2-cap: <http://ias.cs.tum.edu/kb/srdl2-cap.owl#> .
@prefix srdl2-comp: <http://ias.cs.tum.edu/kb/srdl2-comp.owl#> .
@prefix knowrob: <http://ias.cs.tum.edu/kb/knowrob.owl#> .
@prefix tiago: <http://example.org/kb/tiago.owl#> .

<http://example.org/kb/tiago.owl> a owl:Ontology ;
    owl:imports <package://ias_knowledge_base/owl/knowrob.owl> .

tiago:Tiago a owl:Class ;
    rdfs:label "TIAGo mobile manipulator" ;
    rdfs:subClassOf knowrob:Robot ,
        [ a owl:Restriction ; owl:onProperty srdl2-cap:hasCapability ; owl:someValuesFrom srdl2-cap:move_base ] .

tiago:tiago-robot1 a owl:NamedIndividual , tiago:Tiago ;
    rdfs:label "tiago 1" .

tiago:tiago-arm a owl:NamedIndividual , srdl2-comp:ComponentComposition .
"""


class UserFactory(factory.django.DjangoModelFactory):
    class Meta:
        model = get_user_model()
        django_get_or_create = ("username",)
        skip_postgeneration_save = True

    username = factory.Sequence(lambda n: f"engineer{n}")
    email = factory.LazyAttribute(lambda u: f"{u.username}@example.org")
    password = factory.PostGenerationMethodCall("set_password", "correct horse battery")

    @factory.post_generation
    def _saved(obj, create, extracted, **kwargs):  # noqa: N805
        if create:
            obj.save()


def make_document(
    *, owner=None, slug="tiago", kind="robot", title="TIAGo", source=ROBOT_TTL, format=None, is_public=True, **kwargs
):
    from roboearth_web.knowledge.services import document_create

    owner = owner or UserFactory()
    return document_create(
        owner=owner, kind=kind, slug=slug, title=title, source=source, format=format, is_public=is_public, **kwargs
    )
