"""The error hierarchy: every user-facing error is a BiDemoSynError naming what was expected."""

import pytest


def test_a_bad_setting_is_a_config_error_and_still_a_value_error():
    from bidemosyn.align import AlignParams
    from bidemosyn.errors import BiDemoSynError, ConfigError
    from bidemosyn.synthesize import SynthesisConfig

    for make, setting in ((lambda: AlignParams(lam=3.0), "lam"), (lambda: SynthesisConfig(points=4), "points")):
        with pytest.raises(ConfigError) as info:
            make()
        assert isinstance(info.value, ValueError) and isinstance(info.value, BiDemoSynError)
        assert info.value.setting == setting and setting in str(info.value)
