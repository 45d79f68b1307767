from django import forms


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
        out = {}
        for n, line in enumerate(self.cleaned_data["params"].splitlines(), start=1):
            line = line.strip()
            if not line:
                continue
            prop, sep, value = line.partition("=")
            if not sep or not prop.strip() or not value.strip():
                raise forms.ValidationError(f"line {n}: expected PROPERTY=IRI, got {line!r}")
            out[prop.strip()] = value.strip()
        return out
