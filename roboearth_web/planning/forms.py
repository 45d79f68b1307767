from django import forms

from planner.deliberation.parameters import ParameterSyntaxError, parse_assignments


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

    def clean_params(self) -> dict[str, str]:
        try:
            return parse_assignments(self.cleaned_data["params"].splitlines())
        except ParameterSyntaxError as exc:
            raise forms.ValidationError(f"line {exc.position}: expected PROPERTY=IRI, got {exc.text!r}") from None
