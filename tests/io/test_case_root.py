"""The [root] table (docs/case-files.md): keys into ModelOptions.root, bad values as one-line CaseErrors."""

import pytest

import samtb
from samtb.common.errors import CaseError
from samtb.io.case import case_from_dict, read_toml
from samtb.model.root import RootCondition
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]


def base():
    return read_toml(REPO / "examples" / "articulated_blade.toml")


def test_root_table_reaches_the_model():
    case = case_from_dict(base())
    assert case.options.root == RootCondition("hinged", 500.0, 20.0)
    model = samtb.build_model(case.beam, case.hub, case.options)
    assert model.psi_root is not None and model.damped
    data = base()
    del data["root"]
    assert case_from_dict(data).options.root == RootCondition()


@pytest.mark.parametrize("root,model,key", [
    (dict(kind="pinned"), {}, "root.kind"),
    (dict(kind="hinged", stiffness=-1.0), {}, "root.stiffness"),
    (dict(kind="hinged", damping=float("inf")), {}, "root.damping"),
    (dict(kind="hinged", spring=1.0), {}, "root.spring"),
    (dict(kind="clamped", stiffness=5.0), {}, "root.stiffness"),
    (dict(kind="hinged"), dict(basis="paper", theory="timoshenko"), "root.kind"),
    (dict(kind="hinged", damping=1.0), dict(theory="timoshenko"), "root.damping"),
])
def test_bad_root_values_name_the_key(root, model, key):
    data = base()
    data["root"] = root
    data["model"].update(model)
    with pytest.raises(CaseError) as err:
        case_from_dict(data)
    assert err.value.key == key and "\n" not in str(err.value)
