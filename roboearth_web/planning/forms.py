import re

from django import forms

from planner.deliberation.parameters import ParameterSyntaxError, parse_assignments

from .services import PlanRequestError, parse_use

PARAM_PREFIX = "param_"
NO_ROBOT = "no robot in the knowledge base you may read can execute this recipe (its capabilities do not match)"


class PlanRequestForm(forms.Form):
    """A plan request. Given ``options`` (``selectors.plan_form_options`` for the recipe), the robot, the
    environment and each typed parameter of the recipe are select lists: the robots whose capabilities
    match, the maps, and per map the candidates the recipe's types allow, each by its label."""

    task = forms.CharField(label="Task (recipe class IRI)", max_length=2000)
    robot = forms.CharField(label="Robot (individual IRI)", max_length=2000)
    environment = forms.CharField(label="Environment (semantic map IRI)", max_length=2000)
    params = forms.CharField(
        label="Parameters",
        required=False,
        widget=forms.Textarea(attrs={"rows": 2}),
        help_text="optional, one PROPERTY=IRI per line, e.g. knowrob:objectActedOn=world:coke1",
    )
    use = forms.CharField(
        label="Documents to read",
        required=False,
        widget=forms.Textarea(attrs={"rows": 2}),
        help_text="optional, when several documents define an IRI: one ROLE=SLUG per line, e.g. robot=amigo "
        "(roles: task, robot, environment, annotation; annotation=SLUG SLUG ... replaces the default "
        "of every annotation document you may read)",
    )

    def __init__(self, *args, options: dict | None = None, **kwargs) -> None:
        super().__init__(*args, **kwargs)
        self.options = options
        self.parameter_props: dict[str, str] = {}  # field name -> property IRI
        self.parameter_candidates: dict[str, dict[str, set[str]]] = {}  # field name -> map -> candidate IRIs
        if options:
            self._offer(options)

    def _offer(self, options: dict) -> None:
        self.fields["task"].widget = forms.HiddenInput()
        able = [r for r in options["robots"] if r["executable"]]
        if able:
            self.fields["robot"] = _select(
                "Robot",
                [("", "— choose a robot —"), *((r["iri"], r["label"]) for r in able)],
                "the robots whose capabilities match the recipe",
                "Choose the robot that is to do the task.",
            )
        else:
            self.fields["robot"].help_text = NO_ROBOT
        env_labels = {e["iri"]: e["label"] for e in options["environments"]}
        if env_labels:
            self.fields["environment"] = _select(
                "Environment",
                [("", "— choose a map —"), *env_labels.items()],
                "the semantic maps of the knowledge base",
                "Choose the semantic map the robot is to do the task in.",
            )
        specs: dict[str, dict] = {}
        for env, env_specs in options["parameters"].items():
            for spec in env_specs:
                name = PARAM_PREFIX + re.sub(r"\W", "_", spec["name"])
                specs.setdefault(name, spec)
                self.parameter_props[name] = spec["property"]
                self.parameter_candidates.setdefault(name, {})[env] = {c["iri"] for c in spec["candidates"]}
        for name, spec in sorted(specs.items()):
            groups = []
            for env, label in env_labels.items():
                cands = [s for s in options["parameters"].get(env, []) if s["property"] == spec["property"]]
                entries = [(c["iri"], c["label"] or c["symbol"]) for s in cands for c in s["candidates"]]
                if entries:
                    groups.append((label, entries))
            types = " and ".join(t.rsplit("#", 1)[-1] for t in spec["types"])
            actions = ", ".join(a.rsplit("#", 1)[-1] for a in spec["actions"])
            self.fields[name] = _select(
                f"{spec['name']} (a {types})",
                [("", "— inferred when the map has exactly one —"), *groups],
                f"the {types} the recipe's steps {actions} need",
                None,
            )
        self.fields["params"].label = "Other parameters"
        # the order people fill it in: robot, map, the recipe's parameters, then the rest
        order = ["task", "robot", "environment", *sorted(specs), "params", "use"]
        self.order_fields(order)

    def clean_params(self) -> dict[str, str]:
        try:
            return parse_assignments(self.cleaned_data["params"].splitlines())
        except ParameterSyntaxError as exc:
            raise forms.ValidationError(
                f"line {exc.position}: write one parameter per line as PROPERTY=IRI, not {exc.text!r}"
            ) from None

    def clean_use(self) -> dict:
        try:
            return parse_use(self.cleaned_data["use"].splitlines())
        except PlanRequestError as exc:
            raise forms.ValidationError(str(exc)) from None

    def clean(self) -> dict:
        data = super().clean()
        env = data.get("environment")
        chosen = {}
        for name, prop in self.parameter_props.items():
            value = data.get(name)
            if not value:
                continue
            if env and value not in self.parameter_candidates[name].get(env, set()):
                self.add_error(name, "That value is not in the map you chose; choose one listed under that map.")
                continue
            chosen[prop] = value
        if "params" in data:
            data["params"] = {**chosen, **data["params"]}
        return data

    def request_kwargs(self) -> dict:
        """The plan request the form describes, as keyword arguments of the planning services."""
        data = self.cleaned_data
        return {
            "task_iri": data["task"],
            "robot_iri": data["robot"],
            "environment_iri": data["environment"],
            "params": data["params"],
            "use": data["use"],
        }

    def explain(self, exc: Exception) -> str:
        """A refused request in the words of this page: the capability verdict first when it was reached,
        and what to choose in the form instead of command-line options."""
        text = site_wording(str(exc))
        report = getattr(exc.__cause__, "report", None)
        if report is not None and report.executable:
            return (
                f"The robot can execute this recipe (its capabilities match), but it cannot be planned as asked: {text}"
            )
        if report is not None:
            return f"The robot cannot execute this recipe: {text}"
        return text


def _select(label: str, choices: list, help_text: str, required: str | None) -> forms.CharField:
    """A select list that still accepts a value it does not list (a robot that cannot, an IRI typed by a
    script): the planning service checks it and says what is wrong, with the value named."""
    return forms.CharField(
        label=label,
        required=required is not None,
        max_length=2000,
        widget=forms.Select(choices=choices),
        help_text=help_text,
        error_messages={"required": required or "This field is required."},
    )


def site_wording(text: str) -> str:
    """The deliberation layer's messages name its command line (``pass --param toLocation=IRI``); on the
    site the same choice is made in the plan form."""
    text = re.sub(r"pass --param ([\w:-]+)=IRI", r"choose a value for \1 in the form", text)
    text = re.sub(r"--param ([\w:-]+)=(\S+)", r"\1 = \2", text)
    text = text.replace("(--start REGION, the parameter core:robotStartRegion)", "(the parameter robotStartRegion)")
    return text
