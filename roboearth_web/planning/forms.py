from django import forms

from planner.deliberation.parameters import ParameterSyntaxError, parse_assignments

from .services import PlanRequestError, parse_use


class PlanRequestForm(forms.Form):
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

    def clean_params(self) -> dict[str, str]:
        try:
            return parse_assignments(self.cleaned_data["params"].splitlines())
        except ParameterSyntaxError as exc:
            raise forms.ValidationError(f"line {exc.position}: expected PROPERTY=IRI, got {exc.text!r}") from None

    def clean_use(self) -> dict:
        try:
            return parse_use(self.cleaned_data["use"].splitlines())
        except PlanRequestError as exc:
            raise forms.ValidationError(str(exc)) from None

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
