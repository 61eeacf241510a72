"""The one twin check (pipeline/sensing/setup.py twin_plant), shared by the control stage's plant=twin and the fusion
and identify stages: a rig without the seed's load cells is one line naming the caller's key."""
import pandas as pd
import pytest

from pipeline.engine.config import compose_group, compose_typed
from pipeline.errors import ConfigError
from pipeline.rig.families import rig_from_dict
from pipeline.sensing.setup import twin_plant, twin_setup


@pytest.fixture(scope="module")
def ipanema():
    """IPAnema 2: eight cables, no upper/lower groups."""
    return rig_from_dict(compose_group("rig", "ipanema_2"))


def test_the_twin_check_names_the_callers_key(ipanema, tmp_path):
    sensors = compose_typed("sensors", "hardware")
    with pytest.raises(ConfigError) as err:
        twin_plant(ipanema, None, sensors, {}, {}, tmp_path / "metrics.json", "plant.kind: twin", "use plant=ideal")
    msg = str(err.value)
    assert msg.startswith("plant.kind: twin needs the seed's hardware") and msg.endswith("use plant=ideal")
    assert f"rig {ipanema.name} has 8 cables" in msg and "\n" not in msg
    with pytest.raises(ConfigError) as err:
        twin_setup(ipanema, sensors, {}, {}, tmp_path / "metrics.json", pd.DataFrame(), tmp_path / "t.parquet")
    assert str(err.value).startswith("rig: the fusion experiment (sensors=hardware) needs the seed's hardware")
